/* test_drift_calfile.c - the stored-calibration reader (drivers/result/calfile.h) on the files
   the tools write (tests/golden: mdq-calibrate --format json, mdqd --result), and each refusal
   with its one-line reason: not found, not JSON, too deep, no X, no such camera, no sigma,
   unusable status, another setup, other units. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "calfile.h"
#include "mdq.h"

#ifndef MDQ_SRC
#error MDQ_SRC: the source tree
#endif

static res_calfile c;
static char err[256];

/* the JSON document of a golden file (after its "--- stdout" line for .txt ones) */
static char *golden(const char *name, size_t *len)
{
    char path[512];
    snprintf(path, sizeof path, "%s/tests/golden/%s", MDQ_SRC, name);
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    static char buf[1 << 20];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = 0;
    char *s = strstr(buf, "--- stdout\n");
    s = s ? s + 11 : buf;
    char *e = strstr(s, "--- stderr");
    if (e) *e = 0;
    *len = strlen(s);
    while (*len && (s[*len - 1] == '\n' || s[*len - 1] == ' ')) s[--*len] = 0;
    return s;
}

static void one_line(void)
{
    assert_true(err[0] != 0);
    assert_null(strchr(err, '\n'));
}

static void test_calibrate_json(void **st)
{
    (void)st;
    size_t n;
    char *s = golden("cal-jhu-fmt-json.txt", &n);
    assert_int_equal(res_calfile_parse(s, n, "jhu.json", NULL, &c, err, sizeof err), 0);
    assert_string_equal(c.setup, "eye-to-hand");
    assert_true(c.have_setup && c.setup_id == MDQ_EYE_TO_HAND);
    assert_string_equal(c.status, "weak"); /* the camera-scale check: jhu's 0.64 % */
    assert_string_equal(c.robot_units, "m");
    assert_true(fabs(c.X[4] - -66.559055732380216) < 1e-9);
    assert_true(c.have_y && fabs(c.Y[0] - 0.010597672736946048) < 1e-12);
    assert_true(c.have_sigma && fabs(c.sigma_translation_mm - 2.6944254896551358) < 1e-12);
    assert_true(c.have_noise && fabs(c.noise_rotation_rad - 0.021512657714478519) < 1e-15);
    assert_true(c.robot_noise_translation_mm == 0.0 && c.covariance_factor == 1.0);
    assert_int_equal(c.samples, 42);
    assert_false(c.have_cov_x);
    assert_int_equal(c.camera[0], 0);
    /* usable for eye-to-hand in m, not for eye-in-hand nor in mm */
    assert_int_equal(res_calfile_check_reference(&c, "r", MDQ_EYE_TO_HAND, "m", "m", err, sizeof err), 0);
    assert_int_equal(res_calfile_check_reference(&c, "r", MDQ_EYE_IN_HAND, "m", "m", err, sizeof err), -1);
    one_line();
    assert_non_null(strstr(err, "is eye-to-hand, not eye-in-hand"));
    assert_int_equal(res_calfile_check_reference(&c, "r", MDQ_EYE_TO_HAND, "mm", "m", err, sizeof err), -1);
    assert_non_null(strstr(err, "units m / m (robot / camera), not mm / m"));
}

static void test_mdqd_result(void **st)
{
    (void)st;
    char path[512];
    snprintf(path, sizeof path, "%s/tests/golden/mdqd-demo.result.json", MDQ_SRC);
    assert_int_equal(res_calfile_read(path, "ca_2", &c, err, sizeof err), 0);
    assert_string_equal(c.camera, "ca_2");
    assert_true(c.have_sigma && c.have_y && c.have_noise);
    double first = c.X[0];
    assert_int_equal(res_calfile_read(path, NULL, &c, err, sizeof err), 0);
    assert_string_equal(c.camera, "ca_1");
    assert_int_equal(c.group, 1);
    assert_true(c.robot_noise_translation_mm > 0 && c.covariance_scale > 0);
    assert_true(first != c.X[0]);
    assert_int_equal(res_calfile_read(path, "ca_9", &c, err, sizeof err), -1);
    one_line();
    assert_non_null(strstr(err, "no calibration for camera \"ca_9\""));
}

static void refused(const char *text, const char *camera, const char *why)
{
    err[0] = 0;
    assert_int_equal(res_calfile_parse(text, strlen(text), "f", camera, &c, err, sizeof err), -1);
    one_line();
    if (!strstr(err, why)) fail_msg("\"%s\" does not say \"%s\"", err, why);
    assert_false(c.have_sigma); /* nothing half-read */
}

#define XQ "\"dual_quaternion\": [1, 0, 0, 0, 0, 0, 0, 0]"

static void test_refusals(void **st)
{
    (void)st;
    assert_int_equal(res_calfile_read("/nonexistent/x.json", NULL, &c, err, sizeof err), -1);
    assert_non_null(strstr(err, "cannot open"));
    refused("", NULL, "not JSON (line 1)");
    refused("{\"a\": 1,\n \"b\": }", NULL, "not JSON (line 2)");
    refused("{" XQ ", \"sigma_rotation_rad\": 1,}", NULL, "not JSON");
    refused("{" XQ "} x", NULL, "not JSON");
    refused("{\"s\": \"\\q\"}", NULL, "not JSON");
    refused("[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]", NULL,
            "nested deeper than 32");
    refused("{\"sigma_rotation_rad\": 1}", NULL, "no unit \"dual_quaternion\"");
    refused("{\"dual_quaternion\": [1, 0, 0, 0, 0, 0, 0]}", NULL, "no unit");
    refused("{\"dual_quaternion\": [2, 0, 0, 0, 0, 0, 0, 0]}", NULL, "no unit");
    refused("{\"camera\": \"a\", " XQ "}", "b", "is for camera \"a\", not \"b\"");
    refused("[]", NULL, "no calibration object");
    refused("7", NULL, "not a JSON object or array");
    /* a reference without sigma, with an unusable status */
    const char *nos = "{\"setup\": \"eye-to-hand\", \"status\": \"ok\", " XQ
                      ", \"Y_dual_quaternion\": [1, 0, 0, 0, 0, 0, 0, 0], \"sigma_rotation_rad\": null,"
                      " \"sigma_translation_mm\": null, \"noise_rotation_rad\": 0.001,"
                      " \"noise_translation_mm\": 0.1}";
    assert_int_equal(res_calfile_parse(nos, strlen(nos), "f", NULL, &c, err, sizeof err), 0);
    assert_false(c.have_sigma);
    assert_int_equal(res_calfile_check_reference(&c, "f", MDQ_EYE_TO_HAND, NULL, NULL, err, sizeof err), -1);
    one_line();
    assert_non_null(strstr(err, "f: a reference without sigma"));
    const char *bad = "{\"status\": \"ambiguous\", " XQ "}";
    assert_int_equal(res_calfile_parse(bad, strlen(bad), "f", NULL, &c, err, sizeof err), 0);
    assert_int_equal(res_calfile_check_reference(&c, "f", MDQ_EYE_TO_HAND, NULL, NULL, err, sizeof err), -1);
    assert_non_null(strstr(err, "status \"ambiguous\" is not usable"));
}

/* The camera scale: camera_scale of a "scale_mode": "estimate" result, else 1 (absent, null,
   check's measurement, not > 0); res_calfile_camera_pose scales a pose's translation only. */
static void test_camera_scale(void **st)
{
    (void)st;
    static const struct {
        const char *members;
        double want;
    } cases[] = {
        {"\"scale_mode\": \"estimate\", \"camera_scale\": 0.985", 0.985},
        {"\"scale_mode\": \"check\", \"camera_scale\": 0.985", 1.0},
        {"\"scale_mode\": \"fixed\", \"camera_scale\": null", 1.0},
        {"\"scale_mode\": \"estimate\", \"camera_scale\": null", 1.0},
        {"\"scale_mode\": \"estimate\", \"camera_scale\": -2", 1.0},
        {"\"camera_scale\": 0.985", 1.0},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        char text[256];
        snprintf(text, sizeof text, "{" XQ ", %s}", cases[k].members);
        assert_int_equal(res_calfile_parse(text, strlen(text), "f", NULL, &c, err, sizeof err), 0);
        assert_true(fabs(c.camera_scale - cases[k].want) < 1e-15);
    }
    const double q[4] = {0.5, 0.5, 0.5, 0.5}, t[3] = {100.0, -20.0, 900.0};
    double T[8], S[8], qs[4], ts[3];
    assert_int_equal(mdq_dq_from_qt(q, t, T), MDQ_OK);
    assert_int_equal(res_calfile_camera_pose(0.985, T, S), MDQ_OK);
    assert_int_equal(mdq_dq_rotation(S, qs), MDQ_OK);
    assert_int_equal(mdq_dq_translation(S, ts), MDQ_OK);
    for (int i = 0; i < 3; i++) assert_true(fabs(ts[i] - 0.985 * t[i]) < 1e-9);
    for (int i = 0; i < 4; i++) assert_true(fabs(qs[i] - q[i]) < 1e-12);
    assert_int_equal(res_calfile_camera_pose(0.0, T, S), MDQ_E_RANGE);
    assert_int_equal(res_calfile_camera_pose(1.0, NULL, S), MDQ_E_NULL);
}

/* every prefix of a real file: refused with a reason or read, never out of bounds */
static void test_truncations(void **st)
{
    (void)st;
    size_t n;
    char *s = golden("cal-jhu-fmt-json.txt", &n);
    static char cut[1 << 20];
    int read = 0;
    for (size_t k = 0; k < n; k += 7) {
        memcpy(cut, s, k); /* not NUL-terminated beyond k: the parser must stop at k */
        memset(cut + k, '}', 8);
        err[0] = 0;
        int r = res_calfile_parse(cut, k, "f", NULL, &c, err, sizeof err);
        if (r == 0) read++;
        else one_line();
    }
    assert_int_equal(read, 0); /* only the whole document is JSON */
    assert_int_equal(res_calfile_parse(s, n, "f", NULL, &c, err, sizeof err), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_calibrate_json),
        cmocka_unit_test(test_mdqd_result),
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_truncations),
        cmocka_unit_test(test_camera_scale),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
