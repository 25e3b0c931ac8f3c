/* test_csv.c - unit tests of the streaming CSV reader (tools/common/csv.c). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "csv.h"

/* A read-only stream holding `text` (tmpfile is C99; fmemopen is not). */
static FILE *stream_of(const char *text)
{
    FILE *f = tmpfile();
    assert_non_null(f);
    assert_int_equal(fwrite(text, 1, strlen(text), f), strlen(text));
    rewind(f);
    return f;
}

typedef struct {
    FILE *f;
    mdq_csv_reader r;
} fixture;

static void open_text(fixture *fx, const char *text, int expect_rc)
{
    fx->f = stream_of(text);
    assert_int_equal(mdq_csv_open(&fx->r, fx->f), expect_rc);
}

static void done(fixture *fx)
{
    mdq_csv_close(&fx->r);
    fclose(fx->f);
}

static void test_header_order_and_unknown_columns(void **state)
{
    (void)state;
    fixture fx;
    open_text(&fx, "b, a ,extra\n2.5,-1e3,hello\n", 0);
    assert_int_equal(fx.r.n_cols, 3);
    assert_int_equal(mdq_csv_column(&fx.r, "a"), 1);
    assert_int_equal(mdq_csv_column(&fx.r, "b"), 0);
    assert_int_equal(mdq_csv_column(&fx.r, "extra"), 2);
    assert_int_equal(mdq_csv_column(&fx.r, "missing"), -1);
    assert_int_equal(mdq_csv_next(&fx.r), 1);
    double a = 0, b = 0;
    assert_int_equal(mdq_csv_double(&fx.r, mdq_csv_column(&fx.r, "a"), &a), 0);
    assert_int_equal(mdq_csv_double(&fx.r, mdq_csv_column(&fx.r, "b"), &b), 0);
    assert_true(a == -1000.0);
    assert_true(b == 2.5);
    assert_string_equal(mdq_csv_field(&fx.r, 2), "hello"); /* not a number, never asked */
    assert_int_equal(mdq_csv_line(&fx.r), 2);
    assert_int_equal(mdq_csv_next(&fx.r), 0);
    done(&fx);
}

static void test_comments_blank_lines_crlf(void **state)
{
    (void)state;
    fixture fx;
    open_text(&fx, "# a comment\r\n\r\n  # indented comment\nx,y\r\n1,2\r\n\n   \n#c\n3,4", 0);
    assert_int_equal(mdq_csv_line(&fx.r), 4);           /* header on line 4 */
    assert_string_equal(fx.r.names[1], "y");            /* no '\r' left on the last name */
    double x, y;
    assert_int_equal(mdq_csv_next(&fx.r), 1);
    assert_int_equal(mdq_csv_line(&fx.r), 5);
    assert_int_equal(mdq_csv_double(&fx.r, 1, &y), 0); /* "2\r" would fail strtod's check */
    assert_true(y == 2.0);
    assert_int_equal(mdq_csv_next(&fx.r), 1);           /* last line has no newline */
    assert_int_equal(mdq_csv_line(&fx.r), 9);
    assert_int_equal(mdq_csv_double(&fx.r, 0, &x), 0);
    assert_int_equal(mdq_csv_double(&fx.r, 1, &y), 0);
    assert_true(x == 3.0 && y == 4.0);
    assert_int_equal(mdq_csv_next(&fx.r), 0);
    done(&fx);
}

static void test_short_and_long_rows(void **state)
{
    (void)state;
    fixture fx;
    open_text(&fx, "a,b,c\n1,2,3\n# note\n4,5\n", 0);
    assert_int_equal(mdq_csv_next(&fx.r), 1);
    assert_int_equal(mdq_csv_next(&fx.r), -1);
    assert_int_equal(mdq_csv_line(&fx.r), 4);
    assert_non_null(strstr(mdq_csv_error(&fx.r), "2 fields"));
    done(&fx);

    open_text(&fx, "a,b\n1,2,3\n", 0);
    assert_int_equal(mdq_csv_next(&fx.r), -1);
    assert_int_equal(mdq_csv_line(&fx.r), 2);
    done(&fx);

    open_text(&fx, "a,b\n1,2,\n", 0); /* a trailing comma is a third (empty) field */
    assert_int_equal(mdq_csv_next(&fx.r), -1);
    done(&fx);
}

static void test_strict_numbers(void **state)
{
    (void)state;
    static const char *const bad[] = {"1.5x", "abc", "", "nan", "NaN", "inf", "-Infinity",
                                      "1e999", "1 2", "0x", "--1"};
    for (size_t k = 0; k < sizeof bad / sizeof *bad; k++) {
        char text[64];
        fixture fx;
        snprintf(text, sizeof text, "v,w\n# c\n%s,7\n", bad[k]);
        open_text(&fx, text, 0);
        assert_int_equal(mdq_csv_next(&fx.r), 1);
        double v = 42;
        assert_int_equal(mdq_csv_double(&fx.r, 0, &v), -1);
        assert_true(v == 42);                           /* untouched on error */
        assert_int_equal(mdq_csv_line(&fx.r), 3);
        assert_non_null(strstr(mdq_csv_error(&fx.r), "'v'"));
        done(&fx);
    }
    fixture fx;
    open_text(&fx, "v,w,s\n 1e-3 ,-0,1700000000000000\n", 0);
    assert_int_equal(mdq_csv_next(&fx.r), 1);
    double v, w;
    int64_t s;
    assert_int_equal(mdq_csv_double(&fx.r, 0, &v), 0);
    assert_int_equal(mdq_csv_double(&fx.r, 1, &w), 0);
    assert_int_equal(mdq_csv_int64(&fx.r, 2, &s), 0);
    assert_true(v == 1e-3 && w == 0.0);
    assert_true(s == INT64_C(1700000000000000));
    assert_int_equal(mdq_csv_int64(&fx.r, 0, &s), -1);  /* "1e-3" is not an integer */
    done(&fx);
}

static void test_empty_and_header_only(void **state)
{
    (void)state;
    fixture fx;
    open_text(&fx, "", -1);
    assert_int_equal(mdq_csv_line(&fx.r), 0);
    assert_non_null(strstr(mdq_csv_error(&fx.r), "empty"));
    done(&fx);

    open_text(&fx, "# only comments\n\n", -1);
    done(&fx);

    open_text(&fx, "a,b\n# nothing else\n", 0);
    assert_int_equal(mdq_csv_next(&fx.r), 0);
    done(&fx);
}

static void test_bad_headers(void **state)
{
    (void)state;
    fixture fx;
    open_text(&fx, "#\na,b,a\n1,2,3\n", -1);
    assert_int_equal(mdq_csv_line(&fx.r), 2);
    assert_non_null(strstr(mdq_csv_error(&fx.r), "duplicate"));
    done(&fx);

    open_text(&fx, "a,,b\n", -1);
    done(&fx);
}

static void test_long_lines_and_many_rows(void **state)
{
    (void)state;
    /* a 4000-character field forces the line buffer to grow */
    static char text[8192];
    strcpy(text, "name,v\n");
    size_t n = strlen(text);
    memset(text + n, 'z', 4000);
    strcpy(text + n + 4000, ",3.25\n");
    fixture fx;
    open_text(&fx, text, 0);
    assert_int_equal(mdq_csv_next(&fx.r), 1);
    assert_int_equal(strlen(mdq_csv_field(&fx.r, 0)), 4000);
    double v;
    assert_int_equal(mdq_csv_double(&fx.r, 1, &v), 0);
    assert_true(v == 3.25);
    done(&fx);

    /* 200 000 rows: every one is read and the buffer does not grow with the row count */
    FILE *f = tmpfile();
    assert_non_null(f);
    fputs("i,x\n", f);
    for (int i = 0; i < 200000; i++) fprintf(f, "%d,%d.5\n", i, i);
    rewind(f);
    mdq_csv_reader r;
    assert_int_equal(mdq_csv_open(&r, f), 0);
    size_t cap = r.cap;
    long rows = 0;
    double sum = 0;
    while (mdq_csv_next(&r) == 1) {
        assert_int_equal(mdq_csv_double(&r, 1, &v), 0);
        sum += v;
        rows++;
    }
    assert_int_equal(rows, 200000);
    assert_true(sum == 200000.0 * 199999.0 / 2 + 0.5 * 200000);
    assert_int_equal(mdq_csv_line(&r), 200001);
    assert_int_equal(r.cap, cap);
    mdq_csv_close(&r);
    fclose(f);
}

/* cov_00..cov_55: all or none of the columns, a row's fields all or none, the
   translation block scaled by k^2 and the mixed block by k. */
static void test_cov_columns(void **state)
{
    (void)state;
    char text[2048], *p = text;
    int idx[MDQ_CSV_COV_N];
    double cov[MDQ_CSV_COV_N];
    p += sprintf(p, "x");
    for (int i = 0; i < 6; i++)
        for (int j = i; j < 6; j++) p += sprintf(p, ",cov_%d%d", i, j);
    p += sprintf(p, "\n1");                    /* row 1: cov_ij = 10 i + j + 1 */
    for (int i = 0; i < 6; i++)
        for (int j = i; j < 6; j++) p += sprintf(p, ",%d", 10 * i + j + 1);
    p += sprintf(p, "\n2");                    /* row 2: all empty */
    for (int k = 0; k < MDQ_CSV_COV_N; k++) p += sprintf(p, ",");
    p += sprintf(p, "\n3,1");                  /* row 3: one given, the rest empty */
    for (int k = 1; k < MDQ_CSV_COV_N; k++) p += sprintf(p, ",");
    sprintf(p, "\n");
    fixture fx;
    open_text(&fx, text, 0);
    assert_int_equal(mdq_csv_cov_columns(&fx.r, idx), 1);
    assert_int_equal(mdq_csv_next(&fx.r), 1);
    assert_int_equal(mdq_csv_cov(&fx.r, idx, 10.0, cov), 1);
    for (int i = 0, k = 0; i < 6; i++)
        for (int j = i; j < 6; j++, k++)
            assert_true(cov[k] == (10 * i + j + 1) * (i >= 3 ? 10.0 : 1.0) * (j >= 3 ? 10.0 : 1.0));
    assert_int_equal(mdq_csv_next(&fx.r), 1);
    assert_int_equal(mdq_csv_cov(&fx.r, idx, 1.0, cov), 0);
    assert_int_equal(mdq_csv_next(&fx.r), 1);
    assert_int_equal(mdq_csv_cov(&fx.r, idx, 1.0, cov), -1);
    assert_non_null(strstr(mdq_csv_error(&fx.r), "cov_01"));
    done(&fx);
    open_text(&fx, "x,y\n1,2\n", 0);
    assert_int_equal(mdq_csv_cov_columns(&fx.r, idx), 0);
    done(&fx);
    open_text(&fx, "x,cov_00,cov_01\n1,2,3\n", 0);
    assert_int_equal(mdq_csv_cov_columns(&fx.r, idx), -1);
    assert_non_null(strstr(mdq_csv_error(&fx.r), "'cov_02'"));
    done(&fx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_header_order_and_unknown_columns),
        cmocka_unit_test(test_comments_blank_lines_crlf),
        cmocka_unit_test(test_short_and_long_rows),
        cmocka_unit_test(test_strict_numbers),
        cmocka_unit_test(test_empty_and_header_only),
        cmocka_unit_test(test_bad_headers),
        cmocka_unit_test(test_long_lines_and_many_rows),
        cmocka_unit_test(test_cov_columns),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
