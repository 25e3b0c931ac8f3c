/* test_emit_watch_model.c - what mdq-emit --watch and --channel MDQ_STATUS make of the
 * messages (tools/emit_watch.h): status growth and the report, bad status_t, the sigma
 * history and trend, the observability shown, the guidance hook. The terminal side is
 * tested under tmux by test_emit_watch.sh. The .c is included for its static functions. */
#include "../tools/emit_watch.c"

#include <mdq_calibration_axis_t.h>

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

static int enc_status(unsigned char *buf, int cap, int64_t utime, int n, const char **names,
                      const int64_t *counts)
{
    mdq_status_t m;
    memset(&m, 0, sizeof m);
    m.utime = utime;
    m.received = 100;
    m.accepted = 7;
    m.nreasons = n;
    m.reasons = (char **)names;
    m.reason_counts = (int64_t *)counts;
    for (int i = 0; i < n; i++) m.rejected += counts[i];
    m.clock_offset_valid = 1;
    m.clock_offset_us = -1500;
    m.ncalibrations = 2;
    int len = mdq_status_t_encoded_size(&m);
    assert_true(len <= cap);
    assert_int_equal(mdq_status_t_encode(buf, 0, len, &m), len);
    return len;
}

static int enc_cal(unsigned char *buf, int cap, int64_t utime, const char *cam, int group,
                   const char *status, int samples, double sigma_rad, int pose)
{
    mdq_calibration_t m;
    memset(&m, 0, sizeof m);
    m.utime = utime;
    m.camera = (char *)cam;
    m.group = (int16_t)group;
    m.setup = (char *)"eye-to-hand";
    m.status = (char *)status;
    m.samples = samples;
    if (pose) m.dq[0] = 1, m.dq[5] = 50; /* identity rotation, 100 mm along x */
    m.sigma_rotation_rad = sigma_rad;
    m.sigma_translation_mm = sigma_rad < 0 ? -1 : 0.2;
    m.residual_rotation_rad = pose ? 1e-4 : -1;
    m.residual_translation_mm = pose ? 0.05 : -1;
    int len = mdq_calibration_t_encoded_size(&m);
    assert_true(len <= cap);
    assert_int_equal(mdq_calibration_t_encode(buf, 0, len, &m), len);
    return len;
}

static char *report(int fmt)
{
    char *out = NULL;
    size_t n = 0;
    FILE *f = open_memstream(&out, &n);
    assert_non_null(f);
    assert_int_equal(emit_status_print(f, fmt, "MDQ_STATUS"), 0);
    fclose(f);
    return out;
}

static int frame_has(const char *s)
{
    for (int i = 0; i < nlines; i++)
        if (strstr(lines[i], s)) return 1;
    return 0;
}

static void test_status_growth_and_report(void **state)
{
    (void)state;
    unsigned char buf[1024];
    const char *names[3] = {"moving", "gap", "frame"};
    int64_t a[3] = {3, 0, 0}, b[3] = {5, 1, 0};
    assert_int_equal(emit_status_count(), 0);
    assert_int_equal(emit_status_print(stdout, 0, "X"), -1); /* nothing taken yet */
    assert_int_equal(emit_status_take(buf, enc_status(buf, sizeof buf, 1000000, 3, names, a)), 1);
    assert_string_equal(growth, ""); /* the first message is the baseline */
    assert_int_equal(emit_status_take(buf, enc_status(buf, sizeof buf, 2000000, 3, names, b)), 1);
    assert_string_equal(growth, "moving +2, gap +1");
    assert_true(growth_utime == 2000000);
    char *t = report(0);
    assert_non_null(strstr(t, "the newest of 2 messages"));
    assert_non_null(strstr(t, "\n    moving           5\n    gap              1\n"));
    assert_non_null(strstr(t, "(1 other reason: 0)"));
    assert_non_null(strstr(t, "7 samples accepted into a calibration, 6 rejected"));
    assert_non_null(strstr(t, "(1.0 s before): moving +2, gap +1"));
    assert_non_null(strstr(t, "not per camera"));
    free(t);
    t = report(1);
    assert_non_null(strstr(t, "\"reasons\": {\"moving\": 5, \"gap\": 1, \"frame\": 0}"));
    assert_non_null(strstr(t, "\"since_previous\": {\"moving\": 2, \"gap\": 1}"));
    assert_non_null(strstr(t, "\"clock_offset_us\": -1500"));
    free(t);
    /* an older message does not replace the newest */
    int64_t c[3] = {1, 0, 0};
    assert_int_equal(emit_status_take(buf, enc_status(buf, sizeof buf, 500000, 3, names, c)), 1);
    assert_true(st_new.utime == 2000000 && count_of(&st_new, "moving") == 5);
    /* the view: totals largest first, the last growth */
    build_frame("MDQ_CALIBRATION", 0);
    assert_true(frame_has("rejected by reason (totals): moving 5, gap 1"));
    assert_true(frame_has("last rejections (") && frame_has("): moving +2, gap +1"));
}

static void test_status_bad(void **state)
{
    (void)state;
    unsigned char buf[1024];
    const char *names[1] = {"moving"};
    int64_t neg[1] = {-4};
    int n0 = emit_status_count();
    int len = enc_status(buf, sizeof buf, 3000000, 1, names, neg);
    assert_int_equal(emit_status_take(buf, len), 0);       /* negative count */
    int64_t ok[1] = {1};
    len = enc_status(buf, sizeof buf, 3000000, 1, names, ok);
    assert_int_equal(emit_status_take(buf, len - 1), 0);   /* truncated */
    buf[0] ^= 1;
    assert_int_equal(emit_status_take(buf, len), 0);       /* wrong fingerprint */
    len = enc_cal(buf, sizeof buf, 1, "ca_1", 1, "ok", 3, -1, 1);
    assert_int_equal(emit_status_take(buf, len), 0);       /* a calibration_t */
    assert_int_equal(emit_status_take(buf, 0), 0);
    /* a huge string length or count is refused before the decode mallocs it */
    len = enc_status(buf, sizeof buf, 3000000, 1, names, ok);
    buf[8 + 40 + 4] = 0x7f;                                  /* reasons[0] length */
    assert_int_equal(emit_status_take(buf, len), 0);
    len = enc_status(buf, sizeof buf, 3000000, 1, names, ok);
    buf[8 + 40] = 0x7f;                                      /* nreasons */
    assert_int_equal(emit_status_take(buf, len), 0);
    len = enc_status(buf, sizeof buf, 3000000, 1, names, ok);
    buf[8 + 40 + 4 + 4 + 6] = 'x';                           /* "moving" loses its NUL */
    assert_int_equal(emit_status_take(buf, len), 0);
    len = enc_status(buf, sizeof buf, 3000000, 1, names, ok); /* and intact it is taken */
    assert_int_equal(emit_status_take(buf, len), 1);
    n0++;
    assert_int_equal(emit_status_count(), n0);
}

static void test_sigma_history_and_trend(void **state)
{
    (void)state;
    unsigned char buf[1024];
    int len = enc_cal(buf, sizeof buf, 10, "cam_s", 1, "too-few", 2, -1, 0);
    assert_int_equal(take_calibration(buf, len), 1);
    wentry *e = find_entry("cam_s", 1, 0);
    assert_non_null(e);
    assert_int_equal(e->nhist, 0);
    char obs[64];
    assert_string_equal(observability(e, obs, sizeof obs), "unknown, too few (status)");
    for (int s = 3; s <= 10; s++) { /* sigma 1/s degrees, each sample count twice */
        double rad = (1.0 / s) / 57.29577951308232;
        len = enc_cal(buf, sizeof buf, 100 * s, "cam_s", 1, "ok", s, rad, 1);
        assert_int_equal(take_calibration(buf, len), 1);
        len = enc_cal(buf, sizeof buf, 100 * s + 1, "cam_s", 1, "ok", s, rad, 1);
        assert_int_equal(take_calibration(buf, len), 1);
    }
    assert_int_equal(e->nhist, EMIT_WATCH_SIGMA_HISTORY); /* one per sample count, last 6 */
    assert_true(fabs(e->hist_deg[0] - 1.0 / 5) < 1e-12);
    assert_true(fabs(e->hist_deg[EMIT_WATCH_SIGMA_HISTORY - 1] - 1.0 / 10) < 1e-12);
    assert_string_equal(trend(e), "falling");
    assert_string_equal(observability(e, obs, sizeof obs), "observable (status)");
    /* an older message does not replace the newest */
    len = enc_cal(buf, sizeof buf, 5, "cam_s", 1, "degenerate", 1, -1, 0);
    assert_int_equal(take_calibration(buf, len), 1);
    assert_string_equal(e->status, "ok");
    assert_int_equal(e->samples, 10);
    build_frame("MDQ_CALIBRATION", 1);
    assert_true(frame_has("sigma rot deg (oldest..newest): 0.2000 0.1667 0.1429 0.1250 0.1111 "
                          "0.1000  falling"));
    assert_true(frame_has("T_robot_cam translation mm: 100.00 0.00 0.00  sigma 0.2 mm"));
    assert_true(frame_has("log ended"));
    /* rising */
    len = enc_cal(buf, sizeof buf, 2000, "cam_s", 1, "ok", 11, 0.5 / 57.29577951308232, 1);
    assert_int_equal(take_calibration(buf, len), 1);
    assert_string_equal(trend(e), "RISING");
    len = enc_cal(buf, sizeof buf, 3000, "cam_s", 1, "degenerate", 12, -1, 0);
    assert_int_equal(take_calibration(buf, len), 1);
    assert_string_equal(observability(e, obs, sizeof obs), "NOT observable (status)");
}

static void test_usable_without_pose_is_bad(void **state)
{
    (void)state;
    unsigned char buf[1024];
    int len = enc_cal(buf, sizeof buf, 10, "cam_b", 1, "ok", 5, 0.001, 0);
    assert_int_equal(take_calibration(buf, len), -1);
    assert_null(find_entry("cam_b", 1, 0));
}

static void test_guidance_hook(void **state)
{
    (void)state;
    unsigned char buf[1024];
    int len = enc_cal(buf, sizeof buf, 10, "cam_g", 2, "weak", 4, -1, 1);
    assert_int_equal(take_calibration(buf, len), 1);
    wentry *e = find_entry("cam_g", 2, 0);
    char obs[64];
    assert_string_equal(observability(e, obs, sizeof obs), "weak (status)");
    build_frame("MDQ_CALIBRATION", 0);
    assert_true(frame_has("weak (status)"));
    const double z[3] = {0, 0, 1};
    emit_watch_set_guidance("cam_g", 2, "weak: rotate more", z);
    assert_string_equal(observability(e, obs, sizeof obs), "weak: rotate more");
    build_frame("MDQ_CALIBRATION", 0);
    assert_true(frame_has("weak: rotate more") && frame_has("0.00 0.00 1.00"));
    const double nan3[3] = {NAN, 0, 0};
    emit_watch_set_guidance("cam_g", 2, "observable", nan3); /* a non-finite axis: none */
    assert_int_equal(e->have_axis, 0);
}

static int enc_guide(unsigned char *buf, int cap, int64_t utime, const char *cam, int group,
                     const char *source, int visited, int next_station)
{
    mdq_guidance_t m;
    memset(&m, 0, sizeof m);
    m.utime = utime;
    m.camera = (char *)cam;
    m.group = (int16_t)group;
    m.setup = (char *)"eye-to-hand";
    m.samples = visited;
    m.sigma_rotation_rad = 0.0004;      /* 0.0229 deg */
    m.sigma_translation_mm = 0.25;
    m.noise_estimated = 1;
    m.next_source = (char *)source;
    m.plan_stations = 8;
    m.plan_visited = visited;
    m.next_station = next_station;
    m.next_sigma_rotation_rad = m.next_sigma_translation_mm = -1;
    if (next_station) {
        const double q[4] = {0, 0, 0, 1}, t[3] = {600, 500, 480}; /* 180 deg about z */
        mdq_dq_from_qt(q, t, m.next_robot_dq);
        m.rotate_axis[1] = 0.6;
        m.rotate_axis[2] = 0.8;
        m.rotate_angle_rad = 0.5;
        m.next_sigma_rotation_rad = 0.0003;
        m.next_sigma_translation_mm = 0.18;
    }
    int len = mdq_guidance_t_encoded_size(&m);
    assert_true(len <= cap);
    assert_int_equal(mdq_guidance_t_encode(buf, 0, len, &m), len);
    return len;
}

/* guidance_t as emit_watch_run's handler gets it: the observability and axis columns come
   from it (not the status), the next station under the row; older messages are ignored */
static void test_guidance_message(void **state)
{
    (void)state;
    unsigned char buf[2048];
    lcm_recv_buf_t rb;
    memset(&rb, 0, sizeof rb);
    rb.data = buf;
    int len = enc_cal(buf, sizeof buf, 10, "cam_p", 1, "ok", 5, 0.001, 1);
    rb.data_size = (uint32_t)len;
    on_message(&rb, "MDQ_CALIBRATION", NULL);
    wentry *e = find_entry("cam_p", 1, 0);
    assert_non_null(e);
    char obs[64];
    assert_string_equal(observability(e, obs, sizeof obs), "observable (status)");
    int bad0 = nbad_msgs;
    rb.data_size = (uint32_t)enc_guide(buf, sizeof buf, 20, "cam_p", 1, "plan", 5, 6);
    on_message(&rb, "MDQ_GUIDANCE", NULL);
    assert_int_equal(nbad_msgs, bad0);               /* a guidance_t is not a bad message */
    assert_string_equal(observability(e, obs, sizeof obs), "sigma 0.0229 deg 0.250 mm");
    assert_int_equal(e->have_axis, 1);
    build_frame("MDQ_CALIBRATION", 0);
    assert_true(frame_has("sigma 0.0229 deg 0.250 mm  0.00 0.60 0.80"));
    assert_true(frame_has("next: plan station 6 (plan: 5 of 8 visited) -> 600.0 500.0 480.0 mm; "
                          "sigma after 0.0172 deg 0.180 mm"));
    for (int i = 0; i < nlines; i++)   /* cam_p's row: not the status-derived stand-in */
        if (!strncmp(lines[i], "cam_p ", 6)) assert_null(strstr(lines[i], "(status)"));
    /* an older guidance_t changes nothing */
    rb.data_size = (uint32_t)enc_guide(buf, sizeof buf, 15, "cam_p", 1, "plan-complete", 8, 0);
    on_message(&rb, "MDQ_GUIDANCE", NULL);
    assert_int_equal(e->have_axis, 1);
    /* the plan done: no axis, "plan complete" */
    rb.data_size = (uint32_t)enc_guide(buf, sizeof buf, 30, "cam_p", 1, "plan-complete", 8, 0);
    on_message(&rb, "MDQ_GUIDANCE", NULL);
    assert_int_equal(e->have_axis, 0);
    build_frame("MDQ_CALIBRATION", 0);
    assert_true(frame_has("plan complete: 8 of 8 stations visited"));
    assert_false(frame_has("next: plan station"));
    /* a guidance_t cut short is a bad message, not a guidance */
    rb.data_size = (uint32_t)enc_guide(buf, sizeof buf, 40, "cam_p", 1, "plan", 5, 6) - 3;
    on_message(&rb, "MDQ_GUIDANCE", NULL);
    assert_int_equal(nbad_msgs, bad0 + 1);
    assert_int_equal(e->have_axis, 0);
}

/* a four-axis calibration: --watch shows its calibration_axis_t under its row */
static void test_four_axis_line(void **state)
{
    (void)state;
    unsigned char buf[2048];
    lcm_recv_buf_t rb;
    memset(&rb, 0, sizeof rb);
    rb.data = buf;
    rb.data_size = (uint32_t)enc_cal(buf, sizeof buf, 10, "cam_4", 1, "ok", 9, 0.001, 1);
    on_message(&rb, "MDQ_CALIBRATION", NULL);
    build_frame("MDQ_CALIBRATION", 0);
    assert_false(frame_has("four-axis"));
    mdq_calibration_axis_t m;
    memset(&m, 0, sizeof m);
    m.utime = 10;
    m.camera = (char *)"cam_4";
    m.group = 1;
    m.setup = (char *)"eye-to-hand";
    m.dof = 4;
    m.solved = 1;
    m.rotation_axis[2] = 1;
    m.rotation_axis_sigma_rad = -1;
    m.unobservable = m.fixed_component = (char *)"X translation along rotation_axis";
    m.fixed_by = (char *)"fix-axis";
    m.x_axis_component_mm = m.fixed_value_mm = 842;
    int len = mdq_calibration_axis_t_encoded_size(&m);
    assert_true(len <= (int)sizeof buf);
    assert_int_equal(mdq_calibration_axis_t_encode(buf, 0, len, &m), len);
    assert_int_equal(emit_axis_take(buf, len), 1);
    build_frame("MDQ_CALIBRATION", 0);
    assert_true(frame_has("  four-axis: rotation axis [0.0000 0.0000 1.0000] (base frame); X "
                          "translation along rotation_axis 842.000 mm, fixed by fix-axis"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_status_growth_and_report),
        cmocka_unit_test(test_status_bad),
        cmocka_unit_test(test_sigma_history_and_trend),
        cmocka_unit_test(test_usable_without_pose_is_bad),
        cmocka_unit_test(test_guidance_hook),
        cmocka_unit_test(test_guidance_message),
        cmocka_unit_test(test_four_axis_line),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
