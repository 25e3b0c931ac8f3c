/* test_mdqpy.c - python/mdqpy.c, the C entry point of `import mdq`, on its own (so ASan,
   UBSan and valgrind see its heap use): options refused, bad samples named by index, the
   judge's JSON for good, too few and degenerate samples, labels, mdqpy_free(NULL). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "mdqpy.h"
#include "synth.h"

#define N 12

static double qe[N][4], te[N][3], qc[N][4], tc[N][3];

/* N stations of an eye-to-hand cell with a known X, small noise; quaternions and
   translations as a CSV row holds them. */
static void cell(void)
{
    double X[8], Y[8];
    rand_pose(M_PI, 1000.0, X);
    rand_pose(M_PI, 200.0, Y);
    for (int i = 0; i < N; i++) {
        double E[8], C[8];
        rand_pose(M_PI, 800.0, E);
        camera_of(MDQ_EYE_TO_HAND, X, Y, E, C);
        add_noise(C, 1e-3, 0.2);
        mdq_dq_rotation(E, qe[i]);
        mdq_dq_translation(E, te[i]);
        mdq_dq_rotation(C, qc[i]);
        mdq_dq_translation(C, tc[i]);
    }
}

static int run(const char *setup, const char *method, const char *outliers, double thr,
               const char *units, long n, const long *lines, char **json, char *err)
{
    return mdqpy_calibrate(setup, method, 0, outliers, thr, units, units, 0, 0, n, &qe[0][0],
                           &te[0][0], &qc[0][0], &tc[0][0], lines, json, err, 256);
}

static void test_options_refused(void **state)
{
    (void)state;
    char *json = (char *)1, err[256];
    cell();
    assert_int_equal(run("eye_to_hand", "refined", "auto", 4, "mm", N, NULL, &json, err), -2);
    assert_null(json);
    assert_non_null(strstr(err, "unknown setup 'eye_to_hand'"));
    assert_int_equal(run(NULL, "refined", "auto", 4, "mm", N, NULL, &json, err), -2);
    assert_int_equal(run("eye-to-hand", "opencv", "auto", 4, "mm", N, NULL, &json, err), -2);
    assert_int_equal(run("eye-to-hand", "mdq", "maybe", 4, "mm", N, NULL, &json, err), -2);
    assert_int_equal(run("eye-to-hand", "mdq", "off", 0.5, "mm", N, NULL, &json, err), -2);
    assert_int_equal(run("eye-to-hand", "mdq", "off", NAN, "mm", N, NULL, &json, err), -2);
    assert_int_equal(run("eye-to-hand", "mdq", "off", 4, "inch", N, NULL, &json, err), -2);
    assert_non_null(strstr(err, "unknown units 'inch'"));
    assert_int_equal(run("eye-to-hand", "mdq", "off", 4, "mm", -1, NULL, &json, err), -2);
    assert_int_equal(mdqpy_calibrate("eye-to-hand", "mdq", 1001, "off", 4, "mm", "mm", 0, 0, N,
                                     &qe[0][0], &te[0][0], &qc[0][0], &tc[0][0], NULL, &json,
                                     err, sizeof err), -2);
    assert_int_equal(mdqpy_calibrate("eye-to-hand", "mdq", 0, "off", 4, "mm", "mm", 0, 0, N,
                                     NULL, NULL, NULL, NULL, NULL, &json, err, sizeof err), -2);
    assert_int_equal(mdqpy_calibrate("eye-to-hand", "mdq", 0, "off", 4, "mm", "mm", 0, 0, N,
                                     &qe[0][0], &te[0][0], &qc[0][0], &tc[0][0], NULL, NULL,
                                     NULL, 0), -2);
    mdqpy_free(NULL);
}

static void test_bad_sample_named(void **state)
{
    (void)state;
    char *json = (char *)1, err[256];
    cell();
    te[4][1] = NAN;
    assert_int_equal(run("eye-to-hand", "refined", "auto", 4, "mm", N, NULL, &json, err), -1);
    assert_null(json);
    assert_string_equal(err, "sample 4: robot pose: an input or computed value is NaN or Inf");
    cell();
    qc[7][0] = qc[7][1] = qc[7][2] = qc[7][3] = 0.0;
    assert_int_equal(run("eye-to-hand", "mdq", "auto", 4, "mm", N, NULL, &json, err), -1);
    assert_non_null(strstr(err, "sample 7: camera pose: "));
}

static void test_good_and_labels(void **state)
{
    (void)state;
    char *json = NULL, err[256];
    long lines[N];
    for (int i = 0; i < N; i++) lines[i] = 100 + i;
    cell();
    for (int m = 0; m < 2; m++) {
        const char *method = m ? "mdq" : "refined";
        assert_int_equal(run("eye-to-hand", method, "auto", 4, "mm", N, lines, &json, err), 0);
        assert_non_null(json);
        assert_non_null(strstr(json, "\"status\": \"ok\""));
        assert_non_null(strstr(json, "\"transform\": \"T_robot_cam\""));
        assert_non_null(strstr(json, m ? "\"method\": \"mdq\"" : "\"method\": \"refined\""));
        if (!m) assert_non_null(strstr(json, "{\"line\": 111, "));
        assert_int_equal(json[0], '{');
        assert_int_equal(json[strlen(json) - 2], '}');
        mdqpy_free(json);
    }
    /* metres: the translations read as m are 1000x larger: the same judge, mm out */
    assert_int_equal(run("eye-to-hand", "refined", "off", 4, "m", N, NULL, &json, err), 3);
    assert_non_null(strstr(json, "\"units_in\": \"m\""));
    assert_non_null(strstr(json, "\"status\": \"inconsistent\""));
    assert_non_null(strstr(err, "millimetres read as metres"));
    mdqpy_free(json);
}

static void test_no_transform(void **state)
{
    (void)state;
    char *json = NULL, err[256];
    cell();
    assert_int_equal(run("eye-in-hand", "refined", "auto", 4, "mm", 2, NULL, &json, err), 1);
    assert_non_null(strstr(json, "\"status\": \"too-few\""));
    assert_non_null(strstr(json, "\"dual_quaternion\": null"));
    assert_string_equal(err, "too few samples: 2, at least 3 are needed");
    mdqpy_free(json);
    assert_int_equal(run("eye-to-hand", "mdq", "auto", 4, "mm", 0, NULL, &json, err), 1);
    mdqpy_free(json);
    for (int i = 0; i < N; i++) {   /* no rotation at all */
        qe[i][0] = qc[i][0] = 1.0;
        qe[i][1] = qe[i][2] = qe[i][3] = qc[i][1] = qc[i][2] = qc[i][3] = 0.0;
    }
    assert_int_equal(run("eye-to-hand", "refined", "auto", 4, "mm", N, NULL, &json, err), 1);
    assert_non_null(strstr(json, "\"status\": \"degenerate\""));
    mdqpy_free(json);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_options_refused),
        cmocka_unit_test(test_bad_sample_named),
        cmocka_unit_test(test_good_and_labels),
        cmocka_unit_test(test_no_transform),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
