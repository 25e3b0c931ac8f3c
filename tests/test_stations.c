/* test_stations.c - the stations CSV reader shared by mdqd --plan and mdq-sim --stations
   (drivers/plan/stations.h): what it takes (mdq-plan's own file, comments, spaces, CRLF, no
   station column) and each refusal with its line. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "mdq.h"
#include "stations.h"

#define H "station,robot_x,robot_y,robot_z,robot_qw,robot_qx,robot_qy,robot_qz,robot_rx_deg,robot_ry_deg,robot_rz_deg\n"

static char path[64];
static double E[4][8];
static int station[4];

static const char *put(const char *text)
{
    snprintf(path, sizeof path, "/tmp/test_stations_%d.csv", (int)getpid());
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
    return path;
}

static void expect_bad(const char *text, int max, mdq_stations_status want, int want_line,
                       const char *want_why)
{
    int n = -1, line = -1;
    const char *why = NULL;
    assert_int_equal(mdq_stations_read_csv(put(text), E, station, max, &n, &line, &why), want);
    assert_int_equal(n, 0);
    assert_int_equal(line, want_line);
    assert_non_null(why);
    if (want_why) assert_string_equal(why, want_why);
    unlink(path);
}

/* mdq-plan's own CSV: every pose and station number back (quaternion columns, not angles) */
static void test_mdq_plan_file(void **s)
{
    (void)s;
    int n = 0, line = -1;
    const char *why = "x";
    put(H "1,679.604,468.661,681.546,0.5,0.5,0.5,0.5,-98.4,22.7,-100.4\n"
          "2,631.033,338.625,708.374,1.0,0.0,0.0,0.0,0,0,0\n");
    assert_int_equal(mdq_stations_read_csv(path, E, station, 4, &n, &line, &why), MDQ_STATIONS_OK);
    assert_int_equal(n, 2);
    assert_int_equal(line, 0);
    assert_null(why);
    double t[3], q[4];
    mdq_dq_translation(E[0], t);
    mdq_dq_rotation(E[0], q);
    assert_true(fabs(t[0] - 679.604) < 1e-9 && fabs(t[1] - 468.661) < 1e-9 && fabs(t[2] - 681.546) < 1e-9);
    assert_true(fabs(q[0] - 0.5) < 1e-15 && fabs(q[3] - 0.5) < 1e-15);
    mdq_dq_translation(E[1], t);
    assert_true(fabs(t[1] - 338.625) < 1e-9);
    assert_int_equal(station[0], 1);
    assert_int_equal(station[1], 2);
    unlink(path);
}

/* hand-edited files: comments, blank lines, spaces, CRLF, columns in another order, no station
   column (numbered by row), and station nullable */
static void test_lenient(void **s)
{
    (void)s;
    int n = 0;
    put("# planned by hand\r\n\r\n robot_qw , robot_qx,robot_qy,robot_qz,robot_x,robot_y,robot_z\r\n"
        "# the first\r\n 1, 0, 0, 0 ,10,20,30 \r\n\t0,1,0,0,40,50,60\r\n");
    assert_int_equal(mdq_stations_read_csv(path, E, station, 4, &n, NULL, NULL), MDQ_STATIONS_OK);
    assert_int_equal(n, 2);
    assert_int_equal(station[0], 1);
    assert_int_equal(station[1], 2);
    double t[3];
    mdq_dq_translation(E[1], t);
    assert_true(fabs(t[0] - 40) < 1e-12 && fabs(t[2] - 60) < 1e-12);
    assert_int_equal(mdq_stations_read_csv(path, E, NULL, 4, &n, NULL, NULL), MDQ_STATIONS_OK);
    assert_int_equal(n, 2);
    unlink(path);
}

static void test_refusals(void **s)
{
    (void)s;
    int n = -1;
    assert_int_equal(mdq_stations_read_csv("/nonexistent/stations.csv", E, station, 4, &n, NULL, NULL),
                     MDQ_STATIONS_E_OPEN);
    assert_int_equal(n, 0);
    expect_bad("", 4, MDQ_STATIONS_E_BAD, 0, "empty (no header)");
    expect_bad("# only a comment\n\n", 4, MDQ_STATIONS_E_BAD, 0, "empty (no header)");
    expect_bad(H, 4, MDQ_STATIONS_E_BAD, 0, "no stations");
    expect_bad("station,robot_x,robot_y,robot_z\n1,1,2,3\n", 4, MDQ_STATIONS_E_BAD, 1,
               "header has no robot_x..robot_qz column (mdq-plan --out-csv)");
    expect_bad(H "1,1,2,3,1,0,0,0,0,0,0\n2,1,2,3,1,0,0\n", 4, MDQ_STATIONS_E_BAD, 3, "missing field");
    expect_bad(H "1,1,x,3,1,0,0,0,0,0,0\n", 4, MDQ_STATIONS_E_BAD, 2, "not a number");
    expect_bad(H "1,1,2,3 mm,1,0,0,0,0,0,0\n", 4, MDQ_STATIONS_E_BAD, 2, "not a number");
    expect_bad(H "1,1,inf,3,1,0,0,0,0,0,0\n", 4, MDQ_STATIONS_E_BAD, 2, "not a number");
    expect_bad(H "0,1,2,3,1,0,0,0,0,0,0\n", 4, MDQ_STATIONS_E_BAD, 2, "station must be a number >= 1");
    expect_bad(H "1.5,1,2,3,1,0,0,0,0,0,0\n", 4, MDQ_STATIONS_E_BAD, 2, "station must be a number >= 1");
    expect_bad(H "1,1,2,3,2,0,0,0,0,0,0\n", 4, MDQ_STATIONS_E_BAD, 2, "robot_qw..qz not a unit quaternion");
    expect_bad(H "1,1,2,3,1,0,0,0,0,0,0\n2,1,2,3,1,0,0,0,0,0,0\n3,1,2,3,1,0,0,0,0,0,0\n", 2,
               MDQ_STATIONS_E_FULL, 4, NULL);
    /* a station row padded past MDQ_STATIONS_LINE characters (trailing spaces would be trimmed) */
    char lng[sizeof H + MDQ_STATIONS_LINE + 64];
    int k = snprintf(lng, sizeof lng, H "1,1,2,3,1,0,0,0,0,0,0");
    memset(lng + k, ' ', MDQ_STATIONS_LINE);
    strcpy(lng + k + MDQ_STATIONS_LINE, "\n");
    expect_bad(lng, 4, MDQ_STATIONS_E_BAD, 2, "line too long");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mdq_plan_file),
        cmocka_unit_test(test_lenient),
        cmocka_unit_test(test_refusals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
