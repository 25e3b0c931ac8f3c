/* test_emit_axis.c - mdq-emit's calibration_axis_t view (tools/emit_axis.h) and the newest-
 * per-(camera, group) table it shares with guidance_t and drift_t (tools/emit_table.h): what
 * a message becomes (the text line, the JSON / YAML members), which messages are dropped
 * (older, undecodable, dof not 4, a solved axis not unit), the table's limits. The .c is
 * included for its static handler. */
#define _POSIX_C_SOURCE 200809L
#include "../tools/emit_axis.c"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <cmocka.h>

static mdq_calibration_axis_t msg(int64_t utime, const char *cam, const char *fixed_by)
{
    mdq_calibration_axis_t m;
    memset(&m, 0, sizeof m);
    m.utime = utime;
    m.camera = (char *)cam;
    m.group = 1;
    m.setup = (char *)"eye-in-hand";
    m.dof = 4;
    m.solved = 1;
    m.rotation_axis[1] = 0.6;
    m.rotation_axis[2] = 0.8;
    m.rotation_axis_sigma_rad = 0.001;
    m.tool_axis[2] = -1;
    m.unobservable = (char *)"X translation along the tool axis";
    m.fixed_by = (char *)fixed_by;
    m.fixed_component = (char *)"Y translation along rotation_axis"; /* touch / Y=, or the
                                                                         convention 0 */
    m.fixed_value_mm = fixed_by[0] ? 123.0 : 0.0;
    m.fixed_sigma_mm = fixed_by[0] ? 0.5 : -1;
    m.x_axis_component_mm = 41.5;
    m.y_axis_component_mm = 123.0;
    m.touch_disagreement_mm = !strcmp(fixed_by, "touch") ? 0.25 : -1;
    m.touch_disagreement_sigma_mm = !strcmp(fixed_by, "touch") ? 0.7 : -1;
    return m;
}

/* encodes m (cut to len - cut bytes; poke >= 0: that byte set to 0x7f) and hands it to the
   handler */
static void feed_poked(const mdq_calibration_axis_t *m, int cut, int poke)
{
    unsigned char buf[2048];
    int len = mdq_calibration_axis_t_encoded_size(m);
    assert_true(len <= (int)sizeof buf);
    assert_int_equal(mdq_calibration_axis_t_encode(buf, 0, len, m), len);
    if (poke >= 0) buf[poke] = 0x7f;
    lcm_recv_buf_t rb;
    memset(&rb, 0, sizeof rb);
    rb.data = buf;
    rb.data_size = (uint32_t)(len - cut);
    handler(&rb, AXIS_CHANNEL, NULL);
}

static void feed(const mdq_calibration_axis_t *m, int cut)
{
    feed_poked(m, cut, -1);
}

static char *members(const emit_axis *e, int yaml)
{
    char *out = NULL;
    size_t n = 0;
    FILE *f = open_memstream(&out, &n);
    assert_non_null(f);
    emit_axis_write_members(f, e, yaml, "  ");
    fclose(f);
    return out;
}

static void test_touch_line_and_members(void **st)
{
    (void)st;
    mdq_calibration_axis_t m = msg(100, "cam_t", "touch");
    feed(&m, 0);
    const emit_axis *e = emit_axis_find("cam_t", 1);
    assert_non_null(e);
    assert_null(emit_axis_find("cam_t", 2));
    char line[512];
    emit_axis_line(e, line, sizeof line);
    assert_string_equal(line, "four-axis: rotation axis [0.0000 0.6000 0.8000] (base frame, sigma "
                              "0.0573 deg); X translation along the tool axis 41.500 mm, fixed by "
                              "touch (Y translation along rotation_axis 123.000 mm)");
    char *j = members(e, 0);
    assert_non_null(strstr(j, ",\n  \"dof\": 4"));
    assert_non_null(strstr(j, "\"fixed_by\": \"touch\""));
    assert_non_null(strstr(j, "\"fixed_sigma_mm\": 0.5"));
    assert_non_null(strstr(j, "\"touch_disagreement_mm\": 0.25"));
    assert_non_null(strstr(j, "\"touch_disagreement_sigma_mm\": 0.69999999999999996"));
    free(j);
    char *y = members(e, 1);
    assert_non_null(strstr(y, "  dof: 4\n  rotation_axis: [0, 0.59999999999999998, "));
    assert_non_null(strstr(y, "  fixed_by: \"touch\"\n"));
    free(y);
}

static void test_fix_axis_and_partial(void **st)
{
    (void)st;
    mdq_calibration_axis_t m = msg(100, "cam_f", "fix-axis");
    m.fixed_component = m.unobservable; /* X=MM: the unobservable component itself */
    m.fixed_value_mm = 41.5;
    feed(&m, 0);
    char line[512];
    emit_axis_line(emit_axis_find("cam_f", 1), line, sizeof line);
    assert_non_null(
        strstr(line, "; X translation along the tool axis 41.500 mm, fixed by fix-axis"));
    assert_null(strstr(line, "fix-axis ("));
    m = msg(200, "cam_f", ""); /* a newer message: the measurement taken out */
    feed(&m, 0);
    emit_axis_line(emit_axis_find("cam_f", 1), line, sizeof line);
    assert_non_null(strstr(line, "X translation along the tool axis not fixed (a guess: partial)"));
    char *j = members(emit_axis_find("cam_f", 1), 0);
    assert_non_null(strstr(j, "\"fixed_by\": null"));
    assert_non_null(strstr(j, "\"fixed_sigma_mm\": null"));
    assert_non_null(strstr(j, "\"touch_disagreement_mm\": null"));
    free(j);
    m = msg(150, "cam_f", "fix-axis"); /* older than the row: dropped */
    feed(&m, 0);
    emit_axis_line(emit_axis_find("cam_f", 1), line, sizeof line);
    assert_non_null(strstr(line, "not fixed"));
}

static void test_unsolved(void **st)
{
    (void)st;
    mdq_calibration_axis_t m = msg(5, "cam_u", "");
    m.solved = 0;
    memset(m.rotation_axis, 0, sizeof m.rotation_axis);
    m.unobservable = m.fixed_component = (char *)"";
    feed(&m, 0);
    const emit_axis *e = emit_axis_find("cam_u", 1);
    assert_non_null(e);
    char line[256];
    emit_axis_line(e, line, sizeof line);
    assert_string_equal(line, "four-axis: no rotation axis estimated yet");
    char *j = members(e, 0);
    assert_non_null(strstr(j, "\"dof\": 4"));
    assert_non_null(strstr(j, "\"rotation_axis\": null"));
    assert_non_null(strstr(j, "\"unobservable\": null"));
    assert_non_null(strstr(j, "\"x_axis_component_mm\": null"));
    free(j);
}

static void test_bad_messages_dropped(void **st)
{
    (void)st;
    int bad0 = emit_axis_nbad();
    mdq_calibration_axis_t m = msg(1, "cam_b", "touch");
    m.dof = 6; /* not four-axis */
    feed(&m, 0);
    m = msg(1, "cam_b", "touch");
    m.rotation_axis[2] = 0.9; /* solved, not unit */
    feed(&m, 0);
    m = msg(1, "cam_b", "touch");
    m.rotation_axis[0] = NAN;
    feed(&m, 0);
    m = msg(1, "cam_b", "touch");
    feed(&m, 3);              /* truncated */
    feed(&m, -1);             /* a byte too many */
    feed_poked(&m, 0, 8 + 8); /* the camera's length (after fingerprint, utime) huge: refused
                                 before the decode allocates it */
    assert_int_equal(emit_axis_nbad() - bad0, 6);
    assert_null(emit_axis_find("cam_b", 1));
}

typedef struct {
    emit_key key;
    int value;
} row;

static void test_table(void **st)
{
    (void)st;
    row rows[2];
    emit_table t = {rows, sizeof rows[0], 2, 0};
    row *r = emit_table_take(&t, "a", 1, 10);
    assert_non_null(r);
    assert_int_equal(r->value, 0); /* a new row is zeroed */
    r->value = 1;
    assert_ptr_equal(emit_table_take(&t, "a", 1, 10), r); /* the same time: replaces */
    assert_null(emit_table_take(&t, "a", 1, 9));          /* older: dropped */
    assert_int_equal((int)r->key.utime, 10);
    row *b = emit_table_take(&t, "a", 2, 5); /* another group: another row */
    assert_true(b && b != r);
    assert_null(emit_table_take(&t, "c", 1, 50)); /* full */
    assert_ptr_equal(emit_table_find(&t, "a", 2), b);
    assert_null(emit_table_find(&t, "c", 1));
    char longname[EMIT_CAMERA_MAX + 1];
    memset(longname, 'x', sizeof longname - 1);
    longname[EMIT_CAMERA_MAX] = 0;
    t.n = 0;
    assert_null(emit_table_take(&t, longname, 1, 1)); /* too long for a row */
    assert_int_equal(t.n, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_touch_line_and_members),
        cmocka_unit_test(test_fix_axis_and_partial),
        cmocka_unit_test(test_unsolved),
        cmocka_unit_test(test_bad_messages_dropped),
        cmocka_unit_test(test_table),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
