/* test_reproj_live.c - mdqd --method reprojection's corner store (drivers/mdqd/reproj_live.h):
 * which calibrations fit corners, a settle station's mean pixels, the tag cap, and the
 * journal's sample_corners_t records (attached to their stored sample; bad ones dropped). */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <mdq_sample_corners_t.h>

#include "daemon.h"

static mdqd *make(int method_reprojection, int with_board)
{
    mdqd_config cfg;
    char err[512];
    mdqd_config_default(&cfg);
    cfg.method_reprojection = method_reprojection;
    assert_int_equal(mdqd_config_add_camera(&cfg, "cam:1:eye-to-hand", err, sizeof err), 0);
    if (with_board) {
        snprintf(cfg.cameras[0].intrinsics, MDQD_PATH_LEN, "%s/examples/camera_1280x720.yaml",
                 MDQ_SOURCE_DIR);
        snprintf(cfg.cameras[0].board, MDQD_PATH_LEN, "%s/examples/board_6x6.yaml",
                 MDQ_SOURCE_DIR);
    }
    mdqd *d = calloc(1, sizeof *d);
    assert_non_null(d);
    d->core.quiet = 1;
    assert_int_equal(mdqd_init(d, &cfg, NULL, err, sizeof err), 0);
    return d;
}

static void tag(mdq_board_tag_obs *t, int id, double u, double v)
{
    t->id = id;
    for (int c = 0; c < 4; c++) {
        t->corners[c][0] = u + 10 * c;
        t->corners[c][1] = v + 5 * c;
    }
}

static void which_calibrations(void **state)
{
    (void)state;
    mdqd *d = make(1, 1);
    assert_int_equal(d->cal.rp.c[0].on, 1);
    free(d);
    d = make(1, 0); /* target_pose_t only: refined, and why */
    assert_int_equal(d->cal.rp.c[0].on, 0);
    assert_non_null(strstr(d->cal.rp.c[0].why, "no intrinsics and board"));
    free(d);
    d = make(0, 1); /* refined: nothing kept */
    assert_int_equal(d->cal.rp.c[0].on, 0);
    mdq_board_tag_obs t[1];
    tag(&t[0], 0, 100, 100);
    mdqd_reproj_pending_image(&d->cal, 0, t, 1, 5);
    assert_int_equal(d->cal.rp.pending_calib, -1);
    free(d);
}

static void settle_mean(void **state)
{
    (void)state;
    mdqd *d = make(1, 1);
    mdq_board_tag_obs a[2], b[2];
    tag(&a[0], 3, 100.0, 200.0);
    tag(&a[1], 4, 300.0, 400.0);
    tag(&b[0], 4, 301.0, 402.0); /* tag 4 again, moved */
    tag(&b[1], 7, 500.0, 600.0); /* tag 7 only in the second image */
    mdqd_reproj_station_add(&d->cal, 0, a, 2, 1);
    mdqd_reproj_station_add(&d->cal, 0, b, 2, 0);
    mdqd_reproj_pending_station(&d->cal, 0, 42);
    const mdqd_corners *p = &d->cal.rp.pending;
    assert_int_equal(d->cal.rp.pending_calib, 0);
    assert_int_equal(p->images, 2);
    assert_int_equal(p->ntags, 3);
    assert_int_equal(p->tags[0].id, 3);
    assert_true(p->tags[0].corners[1][0] == 110.0 && p->tags[0].corners[1][1] == 205.0);
    assert_int_equal(p->tags[1].id, 4); /* per (tag, corner): the mean over its images */
    assert_true(p->tags[1].corners[2][0] == 320.5 && p->tags[1].corners[2][1] == 411.0);
    assert_int_equal(p->tags[2].id, 7);
    assert_true(p->tags[2].corners[0][0] == 500.0 && p->tags[2].corners[3][1] == 615.0);
    /* a new station starts from nothing */
    mdqd_reproj_station_add(&d->cal, 0, b, 1, 1);
    mdqd_reproj_pending_station(&d->cal, 0, 43);
    assert_int_equal(p->ntags, 1);
    assert_int_equal(p->images, 1);
    assert_true(p->tags[0].corners[0][0] == 301.0);
    free(d);
}

static void tag_cap(void **state)
{
    (void)state;
    mdqd *d = make(1, 1);
    static mdq_board_tag_obs t[MDQD_REPROJ_TAGS + 36];
    for (int i = 0; i < MDQD_REPROJ_TAGS + 36; i++) tag(&t[i], i, i, i);
    mdqd_reproj_pending_image(&d->cal, 0, t, MDQD_REPROJ_TAGS + 36, 9);
    assert_int_equal(d->cal.rp.pending.ntags, MDQD_REPROJ_TAGS); /* the first ones */
    assert_int_equal(d->cal.rp.pending.tags[MDQD_REPROJ_TAGS - 1].id, MDQD_REPROJ_TAGS - 1);
    mdqd_reproj_station_add(&d->cal, 0, t, MDQD_REPROJ_TAGS + 36, 1);
    mdqd_reproj_pending_station(&d->cal, 0, 10);
    assert_int_equal(d->cal.rp.pending.ntags, MDQD_REPROJ_TAGS);
    free(d);
}

/* One sample_corners_t for cam/1/eye-to-hand at utime with tags id0, id0 + 1, ... */
static int record(unsigned char *buf, int cap, int64_t utime, int ntags, int id0, double px)
{
    int32_t ids[80];
    double v[80][8], *rows[80];
    for (int t = 0; t < ntags; t++) {
        ids[t] = id0 + t;
        for (int j = 0; j < 8; j++) v[t][j] = px + j;
        rows[t] = v[t];
    }
    mdq_sample_corners_t m = {utime, "cam", 1, "eye-to-hand", 1, ntags, ids, rows};
    int n = mdq_sample_corners_t_encoded_size(&m);
    assert_true(n <= cap);
    return mdq_sample_corners_t_encode(buf, 0, n, &m);
}

/* Replays record(utime, ntags, id0, px); returns the tags then stored for the first sample. */
static int replay(mdqd *d, int64_t utime, int ntags, int id0, double px)
{
    unsigned char buf[MDQD_CORNERS_MAX_DATA];
    int n = record(buf, sizeof buf, utime, ntags, id0, px);
    mdqd_reproj_replay(&d->cal, buf, n);
    return d->cal.rp.slot[0][0].ntags;
}

static void journal_records(void **state)
{
    (void)state;
    mdqd *d = make(1, 1);
    const double robot[8] = {1, 0, 0, 0, 0, 50, 60, 70};
    const double target[8] = {1, 0, 0, 0, 0, -5, 3, 400};
    const int64_t u = 1700000000000000LL;
    assert_int_equal(mdqd_accept(&d->cal, 0, u, u, robot, target, 1, NULL, 1), 0);
    assert_int_equal(d->cal.calib[0].rbuf.n, 1);
    assert_int_equal(d->cal.rp.slot[0][0].ntags, 0); /* its record follows in a journal */
    unsigned char buf[MDQD_CORNERS_MAX_DATA];
    int n = record(buf, sizeof buf, u, 3, 0, 100.0);
    mdqd_reproj_replay(&d->cal, buf, n);
    assert_int_equal(d->cal.rp.slot[0][0].ntags, 3);
    assert_int_equal(d->cal.rp.slot[0][0].tags[2].id, 2);
    assert_true(d->cal.rp.slot[0][0].tags[1].corners[3][1] == 107.0);
    /* another utime: no stored sample, nothing changes */
    n = record(buf, sizeof buf, u + 1, 2, 0, 1.0);
    mdqd_reproj_replay(&d->cal, buf, n);
    assert_int_equal(d->cal.rp.slot[0][0].ntags, 3);
    assert_true(d->cal.rp.slot[0][0].tags[0].corners[0][0] == 100.0);
    /* truncated, or more tags than the cap: refused before decoding */
    n = record(buf, sizeof buf, u, 3, 0, 1.0);
    mdqd_reproj_replay(&d->cal, buf, n - 1);
    assert_true(d->cal.rp.slot[0][0].tags[0].corners[0][0] == 100.0);
    n = record(buf, sizeof buf, u, MDQD_REPROJ_TAGS + 1, 0, 1.0);
    assert_int_equal(mdqd_wire_sample_corners(buf, n, MDQD_REPROJ_TAGS), -1);
    mdqd_reproj_replay(&d->cal, buf, n);
    assert_true(d->cal.rp.slot[0][0].tags[0].corners[0][0] == 100.0);
    /* a NaN or a huge pixel, a tag that is not on the board: the station has no corners
       (never half a record) */
    assert_int_equal(replay(d, u, 2, 0, NAN), 0);
    assert_int_equal(replay(d, u, 3, 0, 100.0), 3);
    assert_int_equal(replay(d, u, 2, 0, 1e300), 0);
    assert_int_equal(replay(d, u, 3, 0, 100.0), 3);
    assert_int_equal(replay(d, u, 2, 35, 1.0), 0);
    free(d);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(which_calibrations),
        cmocka_unit_test(settle_mean),
        cmocka_unit_test(tag_cap),
        cmocka_unit_test(journal_records),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
