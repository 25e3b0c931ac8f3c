/* test_miniyaml.c - drivers/vision/miniyaml.c: the files OpenCV and Kalibr write, comments,
 * CRLF, and every error class (one-line reason with the 1-based line number). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "miniyaml.h"

static mdq_yaml_doc doc;
static char err[256];

static int parse(const char *text)
{
    err[0] = 0;
    return mdq_yaml_parse(text, strlen(text), &doc, err, sizeof err);
}

/* text must be refused, the reason one line starting "line N:" and containing `what` */
static void refused(const char *text, int line, const char *what)
{
    char want[32];
    if (parse(text) == 0) fail_msg("accepted: %s", text);
    snprintf(want, sizeof want, "line %d: ", line);
    if (strncmp(err, want, strlen(want)) != 0 || !strstr(err, what) || strchr(err, '\n'))
        fail_msg("for %s\nreason '%s', want '%s...%s'", text, err, want, what);
    assert_int_equal(doc.nentries, 0);
}

static void opencv_written(void **state)
{
    (void)state;
    const char *t = "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n"
                    "   dt: d\n   data: [ 9.0e+02, 0., 6.4e+02, 0., 9.0e+02, 3.6e+02, 0., 0., 1. ]\n"
                    "distortion_coefficients: !!opencv-matrix\n   rows: 5\n   cols: 1\n   dt: d\n"
                    "   data: [ -8.0000000000000002e-02, 5.0000000000000003e-02,\n"
                    "       5.0000000000000001e-04, -2.9999999999999997e-04, 0. ]\n"
                    "image_width: 1280\nimage_height: 720\n"
                    "calibration_time: \"Thu 01 Jan 1970 00:00:00 UTC\"\n";
    assert_int_equal(parse(t), 0);
    assert_int_equal(doc.nentries, 5);
    const mdq_yaml_entry *m = mdq_yaml_get(&doc, "camera_matrix");
    assert_non_null(m);
    assert_int_equal(m->kind, MDQ_YAML_MATRIX);
    assert_int_equal(m->line, 3);
    assert_int_equal(m->rows, 3);
    assert_int_equal(m->cols, 3);
    assert_int_equal(m->dt, 'd');
    assert_int_equal(m->count, 9);
    const double *v = mdq_yaml_values(&doc, m);
    const double K[9] = {900, 0, 640, 0, 900, 360, 0, 0, 1};
    for (int i = 0; i < 9; i++) assert_true(v[i] == K[i]);
    const mdq_yaml_entry *d = mdq_yaml_get(&doc, "distortion_coefficients");
    assert_non_null(d);
    assert_int_equal(d->rows, 5);
    assert_int_equal(d->cols, 1);
    assert_int_equal(d->count, 5);
    v = mdq_yaml_values(&doc, d);
    assert_true(v[0] == -0.08 && v[1] == 0.05 && v[2] == 0.0005 && v[3] == -0.0003 && v[4] == 0);
    const mdq_yaml_entry *w = mdq_yaml_get(&doc, "image_width");
    assert_non_null(w);
    assert_int_equal(w->kind, MDQ_YAML_SCALAR);
    assert_true(w->is_number && !w->quoted && w->number == 1280);
    assert_null(mdq_yaml_values(&doc, w));
    const mdq_yaml_entry *c = mdq_yaml_get(&doc, "calibration_time");
    assert_true(c && c->quoted && !c->is_number);
    assert_string_equal(c->text, "Thu 01 Jan 1970 00:00:00 UTC");
    assert_null(mdq_yaml_get(&doc, "missing"));

    /* dt f: rounded to float as OpenCV does; dt i: integers; 0x0 matrix; data first */
    t = "%YAML 1.2\na: !!opencv-matrix\n  dt: f\n  rows: 1\n  cols: 2\n  data: [ 0.1, 2 ]\n"
        "b: !!opencv-matrix\n  rows: 1\n  cols: 1\n  dt: i\n  data: [ 2.5 ]\n"
        "c: !!opencv-matrix\n  data: []\n  rows: 0\n  cols: 0\n  dt: d\n";
    assert_int_equal(parse(t), 0);
    v = mdq_yaml_values(&doc, mdq_yaml_get(&doc, "a"));
    assert_true(v[0] == (double)0.1f && v[1] == 2);
    v = mdq_yaml_values(&doc, mdq_yaml_get(&doc, "b"));
    assert_true(v[0] == 2);
    assert_int_equal(mdq_yaml_get(&doc, "c")->count, 0);
}

/* What OpenCV's calibration sample writes: extra scalars, per-view matrices larger than
   any mdq reads (checked, not kept) and an !!opencv-nd-matrix of image points (tests/data). */
static void opencv_calibration_output(void **state)
{
    (void)state;
    FILE *f = fopen(MDQ_TEST_DATA "/opencv_calibration_output.yml", "rb");
    assert_non_null(f);
    static char text[1 << 16];
    size_t n = fread(text, 1, sizeof text, f);
    fclose(f);
    assert_true(n > 1000 && n < sizeof text);
    char err[256] = "";
    int r = mdq_yaml_parse(text, n, &doc, err, sizeof err);
    if (r != 0) print_message("%s\n", err);
    assert_int_equal(r, 0);
    const mdq_yaml_entry *m = mdq_yaml_get(&doc, "camera_matrix");
    assert_non_null(m);
    assert_int_equal(m->kind, MDQ_YAML_MATRIX);
    assert_float_equal(mdq_yaml_values(&doc, m)[2], 640.0, 0.0);
    const mdq_yaml_entry *pv = mdq_yaml_get(&doc, "per_view_reprojection_errors");
    assert_non_null(pv);
    assert_int_equal(pv->count, 30);
    assert_non_null(mdq_yaml_values(&doc, pv));            /* 30 values: kept */
    const mdq_yaml_entry *ex = mdq_yaml_get(&doc, "extrinsic_parameters");
    assert_non_null(ex);
    assert_int_equal(ex->rows * ex->cols, 360);
    assert_int_equal(ex->count, 360);
    assert_null(mdq_yaml_values(&doc, ex));                /* 360 > MDQ_YAML_MAX_LIST */
    const mdq_yaml_entry *ip = mdq_yaml_get(&doc, "image_points");
    assert_non_null(ip);
    assert_int_equal(ip->kind, MDQ_YAML_OTHER);
    assert_null(mdq_yaml_values(&doc, ip));
    /* a large matrix is still checked: rows*cols must match its data */
    static const char bad[] = "big: !!opencv-matrix\n   rows: 60\n   cols: 6\n   dt: d\n"
                              "   data: [ 1, 2, 3 ]\n";
    assert_int_equal(mdq_yaml_parse(bad, sizeof bad - 1, &doc, err, sizeof err), -1);
    static const char badnd[] = "nd: !!opencv-nd-matrix\n   sizes: [ 2, 2 ]\n   data: [ 1 ]\n";
    assert_int_equal(mdq_yaml_parse(badnd, sizeof badnd - 1, &doc, err, sizeof err), -1);
}

static void kalibr_aprilgrid(void **state)
{
    (void)state;
    const char *t = "target_type: 'aprilgrid' #gridtype\ntagCols: 6               #number of apriltags\n"
                    "tagRows: 6\ntagSize: 0.088           #size of apriltag, edge to edge [m]\n"
                    "tagSpacing: 0.3          #ratio of space between tags to tagSize\n"
                    "family: \"tag36h11\"\nfirstId: 0\nname: it''s\nq: 'it''s'\n";
    assert_int_equal(parse(t), 0);
    const mdq_yaml_entry *e = mdq_yaml_get(&doc, "target_type");
    assert_true(e && e->quoted && !e->is_number);
    assert_string_equal(e->text, "aprilgrid");
    e = mdq_yaml_get(&doc, "tagCols");
    assert_true(e && e->is_number && e->number == 6);
    e = mdq_yaml_get(&doc, "tagSize");
    assert_true(e && e->is_number && e->number == 0.088);
    e = mdq_yaml_get(&doc, "tagSpacing");
    assert_true(e && e->is_number && e->number == 0.3);
    assert_string_equal(mdq_yaml_get(&doc, "family")->text, "tag36h11");
    assert_string_equal(mdq_yaml_get(&doc, "name")->text, "it''s");
    assert_string_equal(mdq_yaml_get(&doc, "q")->text, "it's");
    e = mdq_yaml_get(&doc, "firstId");
    assert_int_equal(e->line, 7);
}

static void comments_crlf_markers(void **state)
{
    (void)state;
    const char *t = "\xEF\xBB\xBF%YAML:1.0 # directive\r\n# full line\r\n---   # start\r\n\r\n"
                    "family: tag36h11 # after a value\r\nurl: a#b\r\n"
                    "m: !!opencv-matrix # a matrix\r\n   rows: 2 # r\r\n\r\n   # inside\r\n   cols: 2\r\n"
                    "   dt: d\r\n   data: [ 1, # one\r\n   2,\r\n# col 0\r\n  3, 4 ] # end\r\n"
                    "l: [ 1.5, -2e-3 ]\r\n...\r\n# after the end\r\n";
    assert_int_equal(parse(t), 0);
    assert_string_equal(mdq_yaml_get(&doc, "family")->text, "tag36h11");
    assert_string_equal(mdq_yaml_get(&doc, "url")->text, "a#b");
    const mdq_yaml_entry *m = mdq_yaml_get(&doc, "m");
    assert_int_equal(m->count, 4);
    assert_true(mdq_yaml_values(&doc, m)[3] == 4);
    const mdq_yaml_entry *l = mdq_yaml_get(&doc, "l");
    assert_int_equal(l->kind, MDQ_YAML_LIST);
    assert_int_equal(l->line, 17);
    assert_true(l->rows == 1 && l->cols == 2 && l->count == 2);
    assert_true(mdq_yaml_values(&doc, l)[1] == -2e-3);
    /* empty and comment-only inputs are empty documents; text need not end in NUL */
    assert_int_equal(parse(""), 0);
    assert_int_equal(doc.nentries, 0);
    assert_int_equal(parse("# nothing\n---\n"), 0);
    assert_int_equal(mdq_yaml_parse("a: 1b: 2", 4, &doc, err, sizeof err), 0);
    assert_true(mdq_yaml_get(&doc, "a")->number == 1);
    assert_int_equal(mdq_yaml_parse(NULL, 0, &doc, NULL, 0), 0);
    assert_int_equal(mdq_yaml_parse("a: 1", 4, NULL, err, sizeof err), -1);
}

static void errors(void **state)
{
    (void)state;
    /* directives and document markers */
    refused("%YAML:1.0madx\n", 1, "directive");
    refused("%YAML:2.0\n", 1, "directive");
    refused("%TAG ! tag:x\n", 1, "directive");
    refused("a: 1\n%YAML:1.0\n", 2, "first line");
    refused("a: 1\n- %YA%YAML\n", 2, "block sequence");
    refused("--- !!map\na: 1\n", 1, "by itself");
    refused("a: 1\n---\nb: 2\n", 2, "one document");
    refused("---\n---\n", 2, "one document");
    refused("a: 1\n...\nb: 2\n", 3, "after the document end");
    /* structure */
    refused("a: &x 1\nb: *x\n", 1, "anchors");
    refused("&x a: 1\n", 1, "anchors");
    refused("a: !!str 1\n", 1, "tags");
    refused("- 1\n- 2\n", 1, "block sequences");
    refused("a:\n  - 1\n", 1, "missing value");
    refused("a: 1\n  b: 2\n", 2, "indentation");
    refused("a: b: c\n", 1, "nested");
    refused("a: {b: 1}\n", 1, "flow mappings");
    refused("a: |\n  x\n", 1, "block scalars");
    refused("{a: 1}\n", 1, "flow collections");
    refused("'a': 1\n", 1, "quoted keys");
    refused("tagRo", 1, "expected ':'");
    refused("a:1\n", 1, "space");
    refused("m: !!opencv-matrix\n\trows: 1\n", 2, "tabs");
    refused("a: 1\na: 2\n", 2, "duplicate key 'a'");
    refused("a: [ [1] ]\n", 1, "nested flow");
    /* quotes and lists */
    refused("a: 'open\n", 1, "unterminated quoted");
    refused("a: \"open\\\"\n", 1, "unterminated quoted");
    refused("a: \"x\\n\"\n", 1, "escape");
    refused("a: 'x' y\n", 1, "after the quoted");
    refused("x: 1\na: [ 1, 2,\n 3\n", 2, "unterminated [ list");
    refused("a: [ 1, , 2 ]\n", 1, "empty list element");
    refused("a: [ 1, ]\n", 1, "empty list element");
    refused("a: [ 1 2 ]\n", 1, "expected ','");
    refused("a: [ 1, x ]\n", 1, "must be numbers");
    refused("a: [ 1 ] x\n", 1, "after ']'");
    /* numbers */
    refused("a: .nan\n", 1, "non-finite");
    refused("a: -.inf\n", 1, "non-finite");
    refused("a: 1e999\n", 1, "non-finite");
    refused("a: [ 1, nan ]\n", 1, "non-finite");
    refused("m: !!opencv-matrix\n  rows: 1\n  cols: 1\n  dt: f\n  data: [ 1e300 ]\n", 1, "dt f");
    refused("m: !!opencv-matrix\n  rows: 1\n  cols: 1\n  dt: i\n  data: [ 3e9 ]\n", 1, "dt i");
    /* matrices */
    refused("%YAML:1.0\n---\nm: !!opencv-matrix\n   rows: 2\n   cols: 2\n   dt: d\n   data: [ 1, 2, 3 ]\n",
            3, "m: rows*cols = 4 but data has 3");
    refused("m: !!opencv-matrix\n  rows: 99999999\n", 2, "m: rows must be an integer in 0..1000000");
    refused("m: !!opencv-matrix\n  rows: 1\n  cols: 1000001\n", 3, "cols must be");
    refused("m: !!opencv-matrix\n  rows: 1.5\n", 2, "rows must be");
    refused("m: !!opencv-matrix\n  rows: 1\n  cols: 1\n  dt: u\n", 4, "dt must be");
    refused("m: !!opencv-matrix\n  rows: 1\n  cols: 1\n  data: [ 1 ]\n", 1, "needs rows, cols, dt and data");
    refused("m: !!opencv-matrix\nn: 1\n", 1, "needs rows");
    refused("m: !!opencv-matrix\n  rows: 1\n  rows: 1\n", 3, "duplicate field");
    refused("m: !!opencv-matrix\n  rows: 1\n  extra: 1\n", 3, "unknown matrix field");
    refused("m: !!opencv-matrix\n  rows: 1\n    cols: 1\n", 3, "inconsistent indentation");
    refused("m: !!opencv-matrix\n  data: 1\n", 2, "[ ... ] list");
    /* bytes */
    refused("a: 1\nb: \x01\n", 2, "control character");
    refused("a: 1\rb: 2\n", 1, "control character");
    assert_int_equal(mdq_yaml_parse("a: 1\n\0", 6, &doc, err, sizeof err), -1);
    assert_non_null(strstr(err, "line 2: NUL"));
    static char big[MDQ_YAML_MAX_BYTES + 2];
    memset(big, '#', sizeof big);
    assert_int_equal(mdq_yaml_parse(big, sizeof big, &doc, err, sizeof err), -1);
    assert_non_null(strstr(err, "larger than"));
    /* limits: key and text length, number of keys, numbers per list */
    char t[4096];
    memset(t, 'k', 100);
    memcpy(t + 100, ": 1\n", 5);
    refused(t, 1, "key longer");
    memcpy(t, "a: ", 3);
    memset(t + 3, 'v', 200);
    t[203] = 0;
    refused(t, 1, "value longer");
    size_t n = 0;
    for (int i = 0; i <= MDQ_YAML_MAX_ENTRIES; i++) n += (size_t)sprintf(t + n, "k%d: %d\n", i, i);
    refused(t, MDQ_YAML_MAX_ENTRIES + 1, "more than 64 keys");
    n = (size_t)sprintf(t, "a: [");
    for (int i = 0; i <= MDQ_YAML_MAX_LIST; i++) n += (size_t)sprintf(t + n, "%d, ", i);
    sprintf(t + n, "0 ]\n");
    refused(t, 1, "more than 256 numbers");
    /* a small err buffer is cut, still NUL-terminated; NULL err is fine */
    char small[8];
    assert_int_equal(mdq_yaml_parse("a: [", 4, &doc, small, sizeof small), -1);
    assert_int_equal(strlen(small), 7);
    assert_int_equal(mdq_yaml_parse("a: [", 4, &doc, NULL, 0), -1);
}

static void closest_and_unknown_keys(void **state)
{
    (void)state;
    const char *known[] = {"layout", "tagSize", "tagSpacing"};
    assert_int_equal(mdq_yaml_closest("layuot", known, 3), 0);
    assert_int_equal(mdq_yaml_closest("TagSize", known, 3), 1);   /* case-insensitive */
    assert_int_equal(mdq_yaml_closest("tagspaceing", known, 3), 2);
    assert_int_equal(mdq_yaml_closest("zzzz", known, 3), -1);     /* nothing close */
    assert_int_equal(mdq_yaml_closest("layout", NULL, 0), -1);
    assert_int_equal(parse("layout: mdq\ntagSize: 0.04\nextra: 1\n"), 0);
    const char *ignored[] = {"extra"};
    char e[256];
    assert_int_equal(mdq_yaml_check_keys(&doc, known, 3, ignored, 1, e, sizeof e), 0);
    assert_int_equal(mdq_yaml_check_keys(&doc, known, 3, NULL, 0, e, sizeof e), -1);
    assert_string_equal(e, "line 3: extra: unknown key; known keys: layout, tagSize, tagSpacing");
    assert_int_equal(parse("tagSise: 0.04\n"), 0);
    assert_int_equal(mdq_yaml_check_keys(&doc, known, 3, NULL, 0, e, 40), -1);
    assert_string_equal(e, "line 1: tagSise: unknown key; did you m");  /* truncated, NUL-ended */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(closest_and_unknown_keys),
        cmocka_unit_test(opencv_written),
        cmocka_unit_test(opencv_calibration_output),
        cmocka_unit_test(kalibr_aprilgrid),
        cmocka_unit_test(comments_crlf_markers),
        cmocka_unit_test(errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
