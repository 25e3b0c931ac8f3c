/* csv.c - streaming CSV reader; the contract is in csv.h. */
#include "csv.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

static int fail(mdq_csv_reader *r, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->err, sizeof r->err, fmt, ap);
    va_end(ap);
    return -1;
}

/* Reads one line into r->buf without its LF / CRLF. 1 = line, 0 = EOF, -1 = error. */
static int read_line(mdq_csv_reader *r)
{
    size_t len = 0;
    if (r->cap == 0) {
        r->buf = malloc(256);
        if (!r->buf) return fail(r, "out of memory");
        r->cap = 256;
    }
    for (;;) {
        if (!fgets(r->buf + len, (int)(r->cap - len), r->fp)) {
            if (ferror(r->fp)) return fail(r, "read error: %s", strerror(errno));
            if (len == 0) return 0;
            break; /* last line without a newline */
        }
        len += strlen(r->buf + len);
        if (len > 0 && r->buf[len - 1] == '\n') break;
        if (len + 1 < r->cap) continue; /* EOF right after a partial line */
        char *grown = realloc(r->buf, r->cap * 2);
        if (!grown) return fail(r, "out of memory");
        r->buf = grown;
        r->cap *= 2;
    }
    r->line++;
    while (len > 0 && (r->buf[len - 1] == '\n' || r->buf[len - 1] == '\r')) r->buf[--len] = 0;
    return 1;
}

static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t') s++;
    char *e = s + strlen(s);
    while (e > s && (e[-1] == ' ' || e[-1] == '\t')) *--e = 0;
    return s;
}

/* Reads the next line that is neither blank nor a '#' comment. */
static int next_content_line(mdq_csv_reader *r)
{
    for (;;) {
        int rc = read_line(r);
        if (rc <= 0) return rc;
        const char *s = r->buf;
        while (*s == ' ' || *s == '\t') s++;
        if (*s != 0 && *s != '#') return 1;
    }
}

/* Splits s in place at ',' into trimmed fields; returns the count or -1 when > max. */
static int split(char *s, const char **fields, int max)
{
    int n = 0;
    for (;;) {
        char *comma = strchr(s, ',');
        if (comma) *comma = 0;
        if (n == max) return -1;
        fields[n++] = trim(s);
        if (!comma) return n;
        s = comma + 1;
    }
}

int mdq_csv_open(mdq_csv_reader *r, FILE *fp)
{
    memset(r, 0, sizeof *r);
    r->fp = fp;
    int rc = next_content_line(r);
    if (rc < 0) return -1;
    if (rc == 0) {
        r->line = 0;
        return fail(r, "empty file: no header row");
    }
    r->header = malloc(strlen(r->buf) + 1);
    if (!r->header) return fail(r, "out of memory");
    strcpy(r->header, r->buf);
    r->n_cols = split(r->header, r->names, MDQ_CSV_MAX_COLS);
    if (r->n_cols < 0) return fail(r, "header has more than %d columns", MDQ_CSV_MAX_COLS);
    for (int i = 0; i < r->n_cols; i++) {
        if (r->names[i][0] == 0) return fail(r, "header column %d has no name", i + 1);
        for (int j = 0; j < i; j++)
            if (strcmp(r->names[i], r->names[j]) == 0)
                return fail(r, "duplicate column '%s' in header", r->names[i]);
    }
    return 0;
}

int mdq_csv_column(const mdq_csv_reader *r, const char *name)
{
    for (int i = 0; i < r->n_cols; i++)
        if (strcmp(r->names[i], name) == 0) return i;
    return -1;
}

int mdq_csv_next(mdq_csv_reader *r)
{
    int rc = next_content_line(r);
    if (rc <= 0) {
        r->n_fields = 0;
        return rc;
    }
    r->n_fields = split(r->buf, r->fields, r->n_cols);
    if (r->n_fields < 0) return fail(r, "row has more fields than the header's %d", r->n_cols);
    if (r->n_fields != r->n_cols)
        return fail(r, "row has %d fields, header has %d", r->n_fields, r->n_cols);
    return 1;
}

const char *mdq_csv_field(const mdq_csv_reader *r, int col)
{
    return (col >= 0 && col < r->n_fields) ? r->fields[col] : "";
}

int mdq_csv_double(mdq_csv_reader *r, int col, double *dest)
{
    const char *s = mdq_csv_field(r, col);
    const char *name = (col >= 0 && col < r->n_cols) ? r->names[col] : "?";
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (*s == 0) return fail(r, "column '%s' is empty", name);
    if (*end != 0) return fail(r, "column '%s': '%s' is not a number", name, s);
    if (errno == ERANGE && isinf(v)) return fail(r, "column '%s': '%s' overflows", name, s);
    if (!isfinite(v)) return fail(r, "column '%s': '%s' is not finite", name, s);
    *dest = v; /* underflow to ~0 is accepted */
    return 0;
}

int mdq_csv_int64(mdq_csv_reader *r, int col, int64_t *dest)
{
    const char *s = mdq_csv_field(r, col);
    const char *name = (col >= 0 && col < r->n_cols) ? r->names[col] : "?";
    char *end;
    errno = 0;
    long long v = strtoll(s, &end, 10);
    if (*s == 0) return fail(r, "column '%s' is empty", name);
    if (*end != 0) return fail(r, "column '%s': '%s' is not an integer", name, s);
    if (errno == ERANGE) /* long long is 64-bit on every target we build */
        return fail(r, "column '%s': '%s' is out of range", name, s);
    *dest = (int64_t)v;
    return 0;
}

int mdq_csv_cov_columns(mdq_csv_reader *r, int idx[MDQ_CSV_COV_N])
{
    char name[16], miss[16] = "";
    int found = 0;
    for (int i = 0, k = 0; i < 6; i++)
        for (int j = i; j < 6; j++, k++) {
            snprintf(name, sizeof name, "cov_%d%d", i, j);
            idx[k] = mdq_csv_column(r, name);
            if (idx[k] >= 0) found++;
            else if (!miss[0]) strcpy(miss, name);
        }
    if (found == 0) return 0;
    if (found == MDQ_CSV_COV_N) return 1;
    return fail(r, "header has %d of the 21 covariance columns cov_00..cov_55 but no '%s'", found,
                miss);
}

int mdq_csv_cov(mdq_csv_reader *r, const int idx[MDQ_CSV_COV_N], double k_len,
                double cov[MDQ_CSV_COV_N])
{
    int empty = 0;
    for (int k = 0; k < MDQ_CSV_COV_N; k++) empty += *mdq_csv_field(r, idx[k]) == 0;
    if (empty == MDQ_CSV_COV_N) return 0;
    for (int i = 0, k = 0; i < 6; i++)
        for (int j = i; j < 6; j++, k++) {
            if (mdq_csv_double(r, idx[k], &cov[k]) != 0) return -1;
            cov[k] *= (i >= 3 ? k_len : 1.0) * (j >= 3 ? k_len : 1.0);
        }
    return 1;
}

const char *mdq_csv_error(const mdq_csv_reader *r)
{
    return r->err;
}
long mdq_csv_line(const mdq_csv_reader *r)
{
    return r->line;
}

void mdq_csv_close(mdq_csv_reader *r)
{
    free(r->buf);
    free(r->header);
    r->buf = r->header = NULL;
    r->cap = 0;
}
