/* test_mdqpy.c - python/mdqpy.c, the C entry point of `import mdq`, on its own (so ASan,
   UBSan and valgrind see its heap use): options refused, bad samples named by index, the
   judge's JSON for good, too few and degenerate samples, labels, mdqpy_free(NULL); the
   four-axis options (mdqpy_calibrate_4dof). */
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

/* N stations of a four-axis eye-in-hand cell: every robot rotation about base z (the tool
   pointing down), x/y/z travel; the board's true origin in the base frame into origin. */
static void cell_4dof(double origin[3])
{
    double X[8], Y[8], z[3] = {0, 0, 1}, xa[3] = {1, 0, 0}, flip[8], t0[3] = {0, 0, 0};
    double tx[3] = {30, -20, 80}, ty[3] = {400, 50, -300};
    pose(xa, M_PI, t0, flip);
    rand_pose(0.2, 0.0, X);
    double Xr[8];
    memcpy(Xr, X, sizeof Xr);
    mdq_dq_from_qt(Xr, tx, X);
    rand_pose(M_PI, 0.0, Y);
    double Yr[8];
    memcpy(Yr, Y, sizeof Yr);
    mdq_dq_from_qt(Yr, ty, Y);
    memcpy(origin, ty, sizeof ty);
    for (int i = 0; i < N; i++) {
        double Rz[8], E[8], C[8], t[3] = {400 + 200 * srand1(), 200 * srand1(), 100 * srand1()};
        pose(z, 1.5 * srand1(), t, Rz);
        mul(Rz, flip, E);
        camera_of(MDQ_EYE_IN_HAND, X, Y, E, C);
        add_noise(C, 1e-4, 0.05);
        mdq_dq_rotation(E, qe[i]);
        mdq_dq_translation(E, te[i]);
        mdq_dq_rotation(C, qc[i]);
        mdq_dq_translation(C, tc[i]);
    }
}

static int run_4dof(const char *setup, const char *method, int dof, const char *fix,
                    double fix_sigma, const char *touch, double touch_sigma, char **json,
                    char *err)
{
    return mdqpy_calibrate_4dof(setup, method, 0, "auto", 4, "mm", "mm", 0, 0, N, &qe[0][0],
                                &te[0][0], &qc[0][0], &tc[0][0], NULL, dof, fix, fix_sigma,
                                touch, touch_sigma, json, err, 256);
}

/* mdqpy_calibrate_4dof: partial without a measurement, ok with a touch or a fix, the
   measurement on six-axis data refused by the judge (failed), usage errors refused. */
static void test_four_axis(void **state)
{
    (void)state;
    char *json = NULL, err[256], touch[128];
    double o[3];
    cell_4dof(o);
    assert_int_equal(run_4dof("eye-in-hand", "refined", 0, NULL, NAN, NULL, NAN, &json, err), 3);
    assert_non_null(strstr(json, "\"status\": \"partial\""));
    assert_non_null(strstr(json, "\"dof\": 4"));
    assert_non_null(strstr(json, "\"fixed_by\": null"));
    assert_non_null(strstr(err, "not observable"));
    mdqpy_free(json);
    snprintf(touch, sizeof touch, "%.17g %.17g %.17g", o[0] + 0.2, o[1], o[2] - 0.1);
    assert_int_equal(run_4dof("eye-in-hand", "refined", 4, NULL, NAN, touch, 0.3, &json, err), 0);
    assert_non_null(strstr(json, "\"status\": \"ok\""));
    assert_non_null(strstr(json, "\"fixed_by\": \"touch\""));
    assert_non_null(strstr(json, "\"fixed_sigma_mm\": 0.29999999999999999"));
    mdqpy_free(json);
    assert_int_equal(run_4dof("eye-in-hand", "refined", 0, "Y=12.5", NAN, NULL, NAN, &json, err),
                     0);
    assert_non_null(strstr(json, "\"fixed_by\": \"fix-axis\""));
    assert_non_null(strstr(json, "\"fixed_value_mm\": 12.5"));
    /* the held-out error of a four-axis fit (its gauge row kept): every station, a number
       per sample */
    assert_non_null(strstr(json, "\"holdout_stations\": 12,"));
    assert_null(strstr(json, "\"holdout_rotation_deg\": null"));
    assert_null(strstr(json, "\"holdout_rms_mm\": null"));
    mdqpy_free(json);
    /* usage errors: no JSON */
    const struct {
        const char *setup, *method, *fix, *touch, *want;
        int dof;
        double fs, ts;
    } bad[] = {
        {"eye-to-hand", "refined", NULL, "1 2 3", "touch is for eye-in-hand", 0, NAN, NAN},
        {"eye-in-hand", "refined", "Z=3", NULL, "bad fix_axis: 'Z=3'", 0, NAN, NAN},
        {"eye-in-hand", "refined", NULL, "1 2", "bad touch: '1 2'", 0, NAN, NAN},
        {"eye-in-hand", "refined", "X=1", "1 2 3", "not both", 0, NAN, NAN},
        {"eye-in-hand", "refined", NULL, NULL, "bad dof", 5, NAN, NAN},
        {"eye-in-hand", "refined", "X=1", NULL, "not with dof=6", 6, NAN, NAN},
        {"eye-in-hand", "mdq", NULL, NULL, "need method", 4, NAN, NAN},
        {"eye-in-hand", "refined", "X=1", NULL, "bad fix_axis_sigma_mm", 0, -1, NAN},
        {"eye-in-hand", "refined", NULL, NULL, "fix_axis_sigma_mm goes with", 0, 1, NAN},
        {"eye-in-hand", "refined", "X=1", NULL, "touch_sigma_mm goes with", 0, NAN, 1},
        {"eye-in-hand", "refined", NULL, "1 2 3", "bad touch_sigma_mm", 0, NAN, INFINITY},
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        json = (char *)1;
        assert_int_equal(run_4dof(bad[k].setup, bad[k].method, bad[k].dof, bad[k].fix, bad[k].fs,
                                  bad[k].touch, bad[k].ts, &json, err),
                         -2);
        assert_null(json);
        if (!strstr(err, bad[k].want)) fail_msg("case %zu: '%s' not in '%s'", k, bad[k].want, err);
    }
    /* six-axis data with a measurement: the judge refuses it (failed, no X) */
    cell();
    assert_int_equal(run_4dof("eye-to-hand", "refined", 0, "X=3", NAN, NULL, NAN, &json, err), 1);
    assert_non_null(strstr(json, "\"status\": \"failed\""));
    assert_non_null(strstr(json, "\"dual_quaternion\": null"));
    assert_non_null(strstr(err, "more than one axis"));
    mdqpy_free(json);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_options_refused),
        cmocka_unit_test(test_bad_sample_named),
        cmocka_unit_test(test_good_and_labels),
        cmocka_unit_test(test_no_transform),
        cmocka_unit_test(test_four_axis),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
