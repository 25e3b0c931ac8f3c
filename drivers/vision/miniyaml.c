/* miniyaml.c - bounded flat-YAML reader; the accepted subset is in miniyaml.h. */
#include "miniyaml.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { ST_BODY, ST_MATRIX, ST_LIST, ST_END };
enum { F_ROWS = 1, F_COLS = 2, F_DT = 4, F_DATA = 8, F_SIZES = 16 };
/* list states: after '[', after a value, after ',' */
enum { L_OPEN, L_VALUE, L_COMMA };

typedef struct {
    const char *s;
    mdq_yaml_doc *doc;
    char *err;
    size_t errlen;
    int state;
    int doc_started, content; /* "---" seen; a key seen */
    mdq_yaml_entry *cur;      /* matrix or list being read */
    int child_indent, fields; /* matrix children */
    int list_state, list_in_matrix, list_line;
    int skip; /* the current list is checked but not stored */
    int nd;   /* the current entry is an !!opencv-nd-matrix */
} parser;

static int fail(parser *p, int line, const char *fmt, ...)
{
    if (p->err && p->errlen) {
        int n = line > 0 ? snprintf(p->err, p->errlen, "line %d: ", line) : 0;
        if (n >= 0 && (size_t)n < p->errlen) {
            va_list ap;
            va_start(ap, fmt);
            vsnprintf(p->err + n, p->errlen - (size_t)n, fmt, ap);
            va_end(ap);
        }
        for (char *c = p->err; *c; c++)
            if (*c == '\n' || *c == '\r') *c = ' ';
    }
    return -1;
}

static int is_ws(char c)
{
    return c == ' ' || c == '\t';
}

/* The rest of [i, e) is blank or a comment ('#' after whitespace, or at `start`). */
static int tail_ok(const char *s, size_t i, size_t e, size_t start)
{
    while (i < e && is_ws(s[i])) i++;
    return i == e || (s[i] == '#' && (i == start || is_ws(s[i - 1])));
}

static int lower_eq(const char *s, size_t n, const char *w)
{
    size_t k = 0;
    for (; k < n && w[k]; k++) {
        char c = s[k];
        if (c >= 'A' && c <= 'Z') c = (char)(c - 'A' + 'a');
        if (c != w[k]) return 0;
    }
    return k == n && w[k] == 0;
}

/* 1: a finite number in *v; 0: not a number; -1: a non-finite or out-of-range number. */
static int parse_number(const char *s, size_t n, double *v)
{
    size_t i = 0, digits = 0;
    if (n == 0) return 0;
    if (s[0] == '+' || s[0] == '-') i = 1;
    if (lower_eq(s + i, n - i, ".inf") || lower_eq(s + i, n - i, ".nan") ||
        lower_eq(s + i, n - i, "inf") || lower_eq(s + i, n - i, "nan") ||
        lower_eq(s + i, n - i, "infinity"))
        return -1;
    while (i < n && s[i] >= '0' && s[i] <= '9') i++, digits++;
    if (i < n && s[i] == '.') {
        i++;
        while (i < n && s[i] >= '0' && s[i] <= '9') i++, digits++;
    }
    if (digits == 0) return 0;
    if (i < n && (s[i] == 'e' || s[i] == 'E')) {
        size_t ed = 0;
        i++;
        if (i < n && (s[i] == '+' || s[i] == '-')) i++;
        while (i < n && s[i] >= '0' && s[i] <= '9') i++, ed++;
        if (ed == 0) return 0;
    }
    if (i != n) return 0;
    char buf[64];
    if (n >= sizeof buf) return -1;
    memcpy(buf, s, n);
    buf[n] = 0;
    char *end = NULL;
    double d = strtod(buf, &end);
    if (end != buf + n || !isfinite(d)) return -1;
    *v = d;
    return 1;
}

static const mdq_yaml_entry *find(const mdq_yaml_doc *doc, const char *key)
{
    for (int k = 0; k < doc->nentries; k++)
        if (strcmp(doc->entries[k].key, key) == 0) return &doc->entries[k];
    return NULL;
}

/* Read a key at [i, e) up to ':' + blank; *vi = start of the value. */
static int read_key(parser *p, int line, size_t i, size_t e, char *key, size_t *vi)
{
    const char *s = p->s;
    char c = s[i];
    if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_')) {
        if (c == '-' && (i + 1 == e || is_ws(s[i + 1])))
            return fail(p, line, "block sequences ('- item') are not supported");
        if (c == '&' || c == '*') return fail(p, line, "anchors and aliases are not supported");
        if (c == '?') return fail(p, line, "complex keys ('?') are not supported");
        if (c == '[' || c == '{')
            return fail(p, line, "top-level flow collections are not supported");
        if (c == '\'' || c == '"') return fail(p, line, "quoted keys are not supported");
        if (c == '!') return fail(p, line, "tags are only supported as !!opencv-matrix values");
        return fail(p, line, "expected 'key: value'");
    }
    size_t k = 0;
    while (i < e && ((s[i] >= 'A' && s[i] <= 'Z') || (s[i] >= 'a' && s[i] <= 'z') ||
                     (s[i] >= '0' && s[i] <= '9') || s[i] == '_' || s[i] == '-' || s[i] == '.')) {
        if (k + 1 >= MDQ_YAML_MAX_KEY)
            return fail(p, line, "key longer than %d characters", MDQ_YAML_MAX_KEY - 1);
        key[k++] = s[i++];
    }
    key[k] = 0;
    while (i < e && is_ws(s[i])) i++;
    if (i == e || s[i] != ':') return fail(p, line, "expected ':' after key '%s'", key);
    i++;
    if (i < e && !is_ws(s[i])) return fail(p, line, "expected a space after '%s:'", key);
    while (i < e && is_ws(s[i])) i++;
    if (i == e || s[i] == '#')
        return fail(p, line, "%s: missing value (nested mappings are not supported)", key);
    *vi = i;
    return 0;
}

/* A scalar value at [i, e) into entry x. */
static int read_scalar(parser *p, int line, size_t i, size_t e, mdq_yaml_entry *x)
{
    const char *s = p->s;
    size_t n = 0, start = i;
    char q = s[i];
    x->kind = MDQ_YAML_SCALAR;
    if (q == '\'' || q == '"') {
        int closed = 0;
        i++;
        while (i < e) {
            char c = s[i];
            if (q == '\'' && c == '\'') {
                if (i + 1 < e && s[i + 1] == '\'') i++;
                else {
                    closed = 1;
                    i++;
                    break;
                }
            } else if (q == '"' && c == '"') {
                closed = 1;
                i++;
                break;
            } else if (q == '"' && c == '\\') {
                if (i + 1 >= e) break;
                c = s[i + 1];
                if (c != '"' && c != '\\' && c != '/')
                    return fail(p, line, "%s: unsupported escape '\\%c' in a quoted string", x->key,
                                c);
                i++;
            }
            if (n + 1 >= MDQ_YAML_MAX_TEXT)
                return fail(p, line, "%s: value longer than %d characters", x->key,
                            MDQ_YAML_MAX_TEXT - 1);
            x->text[n++] = s[i++];
        }
        if (!closed) return fail(p, line, "%s: unterminated quoted string", x->key);
        x->text[n] = 0;
        x->quoted = 1;
        if (!tail_ok(s, i, e, (size_t)-1) || (i < e && s[i] == '#'))
            return fail(p, line, "%s: unexpected text after the quoted string", x->key);
        return 0;
    }
    if (strchr("&*!|>@`%{}],?", q) || (q == '-' && (i + 1 == e || is_ws(s[i + 1])))) {
        if (q == '&' || q == '*')
            return fail(p, line, "%s: anchors and aliases are not supported", x->key);
        if (q == '!')
            return fail(p, line, "%s: tags other than !!opencv-matrix are not supported", x->key);
        if (q == '|' || q == '>')
            return fail(p, line, "%s: block scalars are not supported", x->key);
        if (q == '{') return fail(p, line, "%s: flow mappings are not supported", x->key);
        if (q == '-') return fail(p, line, "%s: block sequences are not supported", x->key);
        return fail(p, line, "%s: a value cannot start with '%c'", x->key, q);
    }
    size_t end = i;
    while (end < e && !(s[end] == '#' && is_ws(s[end - 1]))) end++;
    while (end > i && is_ws(s[end - 1])) end--;
    for (size_t k = i; k < end; k++)
        if (s[k] == ':' && (k + 1 == end || is_ws(s[k + 1])))
            return fail(p, line, "%s: nested mappings are not supported", x->key);
    if (end - start >= MDQ_YAML_MAX_TEXT)
        return fail(p, line, "%s: value longer than %d characters", x->key, MDQ_YAML_MAX_TEXT - 1);
    memcpy(x->text, s + i, end - i);
    x->text[end - i] = 0;
    int r = parse_number(s + i, end - i, &x->number);
    if (r < 0) return fail(p, line, "%s: non-finite or out-of-range number '%s'", x->key, x->text);
    x->is_number = r;
    return 0;
}

/* Continue the flow list of p->cur over [i, e) of a line starting at `start`. */
static int read_list(parser *p, int line, size_t i, size_t e, size_t start)
{
    const char *s = p->s;
    mdq_yaml_entry *x = p->cur;
    while (i < e) {
        char c = s[i];
        if (is_ws(c)) {
            i++;
            continue;
        }
        if (c == '#') {
            if (i == start || is_ws(s[i - 1])) return 0; /* comment to the end of the line */
            return fail(p, line, "%s: expected a number in the list", x->key);
        }
        if (c == ']') {
            if (p->list_state == L_COMMA) return fail(p, line, "%s: empty list element", x->key);
            i++;
            if (!tail_ok(s, i, e, (size_t)-1) || (i < e && s[i] == '#' && !is_ws(s[i - 1])))
                return fail(p, line, "%s: unexpected text after ']'", x->key);
            if (p->list_in_matrix) {
                p->state = ST_MATRIX;
            } else {
                x->rows = 1;
                x->cols = x->count;
                p->state = ST_BODY;
            }
            return 0;
        }
        if (c == ',') {
            if (p->list_state != L_VALUE) return fail(p, line, "%s: empty list element", x->key);
            p->list_state = L_COMMA;
            i++;
            continue;
        }
        if (c == '[' || c == '{' || c == '}')
            return fail(p, line, "%s: nested flow collections are not supported", x->key);
        if (p->list_state == L_VALUE) return fail(p, line, "%s: expected ',' or ']'", x->key);
        size_t j = i;
        while (j < e && !is_ws(s[j]) && s[j] != ',' && s[j] != '[' && s[j] != ']' && s[j] != '{' &&
               s[j] != '}')
            j++;
        double v = 0;
        int r = parse_number(s + i, j - i, &v);
        if (r < 0)
            return fail(p, line, "%s: non-finite or out-of-range number in the list", x->key);
        if (r == 0) return fail(p, line, "%s: list elements must be numbers", x->key);
        if (!p->skip) {
            if (x->count >= MDQ_YAML_MAX_LIST)
                return fail(p, line, "%s: more than %d numbers", x->key, MDQ_YAML_MAX_LIST);
            if (p->doc->nvalues >= MDQ_YAML_MAX_VALUES)
                return fail(p, line, "more than %d numbers in the file", MDQ_YAML_MAX_VALUES);
            p->doc->values[p->doc->nvalues++] = v;
        }
        if (x->count < (int)MDQ_YAML_MAX_BYTES) x->count++; /* a 1 MiB file has fewer numbers */
        p->list_state = L_VALUE;
        i = j;
    }
    return 0;
}

static int start_list(parser *p, int line, size_t i, size_t e, size_t start, int in_matrix)
{
    p->state = ST_LIST;
    p->list_state = L_OPEN;
    p->list_in_matrix = in_matrix;
    p->list_line = line;
    /* values mdq does not read are checked, not kept: an nd-matrix, or a matrix larger than
       MDQ_YAML_MAX_LIST (calibration output's per-view data) */
    p->skip = p->nd || (in_matrix && p->cur->rows >= 0 && p->cur->cols >= 0 &&
                        (long)p->cur->rows * p->cur->cols > MDQ_YAML_MAX_LIST);
    p->cur->first = p->skip ? -1 : p->doc->nvalues;
    p->cur->count = 0;
    return read_list(p, line, i + 1, e, start);
}

static int finish_matrix(parser *p)
{
    mdq_yaml_entry *x = p->cur;
    if (p->nd) { /* not read by mdq: the syntax was checked, nothing is kept */
        if ((p->fields & (F_SIZES | F_DT | F_DATA)) != (F_SIZES | F_DT | F_DATA))
            return fail(p, x->line, "%s: !!opencv-nd-matrix needs sizes, dt and data", x->key);
        p->state = ST_BODY;
        return 0;
    }
    if ((p->fields & (F_ROWS | F_COLS | F_DT | F_DATA)) != (F_ROWS | F_COLS | F_DT | F_DATA))
        return fail(p, x->line, "%s: !!opencv-matrix needs rows, cols, dt and data", x->key);
    if (x->rows * x->cols != x->count)
        return fail(p, x->line, "%s: rows*cols = %d but data has %d values", x->key,
                    x->rows * x->cols, x->count);
    if (x->first < 0) { /* kept out of the document (too large to be one mdq reads) */
        p->state = ST_BODY;
        return 0;
    }
    double *v = p->doc->values + x->first;
    for (int k = 0; k < x->count; k++) {
        if (x->dt == 'f') {
            if (fabs(v[k]) > 3.4028234663852886e38)
                return fail(p, x->line, "%s: value out of range for dt f", x->key);
            v[k] = (double)(float)v[k];
        } else if (x->dt == 'i') {
            if (!(fabs(v[k]) < 2147483647.5))
                return fail(p, x->line, "%s: value out of range for dt i", x->key);
            v[k] = nearbyint(v[k]);
        }
    }
    p->state = ST_BODY;
    return 0;
}

/* An indented child line of the matrix p->cur. */
static int matrix_child(parser *p, int line, size_t i, size_t e, size_t start)
{
    const char *s = p->s;
    mdq_yaml_entry *x = p->cur;
    char key[MDQ_YAML_MAX_KEY];
    size_t vi = 0;
    if (read_key(p, line, i, e, key, &vi)) return -1;
    int f = strcmp(key, "dt") == 0 ? F_DT : strcmp(key, "data") == 0 ? F_DATA : 0;
    if (!p->nd && !f) f = strcmp(key, "rows") == 0 ? F_ROWS : strcmp(key, "cols") == 0 ? F_COLS : 0;
    if (p->nd && !f && strcmp(key, "sizes") == 0) f = F_SIZES;
    if (!f)
        return fail(p, line, "%s: unknown matrix field '%s' (nested mappings are not supported)",
                    x->key, key);
    if (p->fields & f) return fail(p, line, "%s: duplicate field '%s'", x->key, key);
    p->fields |= f;
    if (f == F_DATA || f == F_SIZES) {
        if (s[vi] != '[') return fail(p, line, "%s: %s must be a [ ... ] list", x->key, key);
        return start_list(p, line, vi, e, start, 1);
    }
    mdq_yaml_entry tmp;
    memset(&tmp, 0, sizeof tmp);
    snprintf(tmp.key, sizeof tmp.key, "%s", x->key);
    if (read_scalar(p, line, vi, e, &tmp)) return -1;
    if (f == F_DT && p->nd) return 0; /* e.g. "2f": any scalar, not read */
    if (f == F_DT) {
        if (tmp.quoted || tmp.text[1] != 0 ||
            (tmp.text[0] != 'd' && tmp.text[0] != 'f' && tmp.text[0] != 'i'))
            return fail(p, line, "%s: dt must be d, f or i", x->key);
        x->dt = tmp.text[0];
        return 0;
    }
    if (tmp.quoted || !tmp.is_number || tmp.number != floor(tmp.number) || tmp.number < 0 ||
        tmp.number > MDQ_YAML_MAX_DIM)
        return fail(p, line, "%s: %s must be an integer in 0..%d", x->key, key, MDQ_YAML_MAX_DIM);
    if (f == F_ROWS) x->rows = (int)tmp.number;
    else x->cols = (int)tmp.number;
    return 0;
}

static int top_key(parser *p, int line, size_t i, size_t e, size_t start)
{
    const char *s = p->s;
    mdq_yaml_doc *doc = p->doc;
    char key[MDQ_YAML_MAX_KEY];
    size_t vi = 0;
    if (read_key(p, line, i, e, key, &vi)) return -1;
    if (find(doc, key)) return fail(p, line, "duplicate key '%s'", key);
    if (doc->nentries >= MDQ_YAML_MAX_ENTRIES)
        return fail(p, line, "more than %d keys", MDQ_YAML_MAX_ENTRIES);
    mdq_yaml_entry *x = &doc->entries[doc->nentries++];
    memset(x, 0, sizeof *x);
    memcpy(x->key, key, sizeof key);
    x->line = line;
    p->content = 1;
    p->cur = x;
    p->skip = p->nd = 0;
    static const char tag[] = "!!opencv-matrix", ndtag[] = "!!opencv-nd-matrix";
    if (s[vi] == '!' && (size_t)(e - vi) >= sizeof ndtag - 1 &&
        memcmp(s + vi, ndtag, sizeof ndtag - 1) == 0 &&
        tail_ok(s, vi + sizeof ndtag - 1, e, (size_t)-1) &&
        !(vi + sizeof ndtag - 1 < e && s[vi + sizeof ndtag - 1] == '#')) {
        x->kind = MDQ_YAML_OTHER; /* checked, not kept: mdq reads no nd-matrix */
        x->first = -1;
        p->nd = 1;
        p->state = ST_MATRIX;
        p->child_indent = 0;
        p->fields = 0;
        return 0;
    }
    if (s[vi] == '!') {
        if ((size_t)(e - vi) >= sizeof tag - 1 && memcmp(s + vi, tag, sizeof tag - 1) == 0 &&
            tail_ok(s, vi + sizeof tag - 1, e, (size_t)-1) &&
            !(vi + sizeof tag - 1 < e && s[vi + sizeof tag - 1] == '#')) {
            x->kind = MDQ_YAML_MATRIX;
            x->rows = x->cols = -1;
            x->first = doc->nvalues;
            p->state = ST_MATRIX;
            p->child_indent = 0;
            p->fields = 0;
            return 0;
        }
        return fail(p, line, "%s: tags other than !!opencv-matrix are not supported", key);
    }
    if (s[vi] == '[') {
        x->kind = MDQ_YAML_LIST;
        return start_list(p, line, vi, e, start, 0);
    }
    return read_scalar(p, line, vi, e, x);
}

static int first_line_directive(parser *p, size_t i, size_t e)
{
    const char *s = p->s;
    if (e - i >= 9 && memcmp(s + i, "%YAML", 5) == 0 && (s[i + 5] == ':' || s[i + 5] == ' ') &&
        s[i + 6] == '1' && s[i + 7] == '.' && s[i + 8] >= '0' && s[i + 8] <= '9' &&
        tail_ok(s, i + 9, e, (size_t)-1) && !(i + 9 < e && s[i + 9] == '#'))
        return 0;
    return fail(p, 1, "only a '%%YAML:1.x' or '%%YAML 1.x' directive is supported");
}

static int do_line(parser *p, int line, size_t b, size_t e)
{
    const char *s = p->s;
    for (size_t k = b; k < e; k++) {
        unsigned char c = (unsigned char)s[k];
        if (c == 0) return fail(p, line, "NUL byte");
        if ((c < 0x20 && c != '\t') || c == 0x7f)
            return fail(p, line, "control character 0x%02x", c);
    }
    if (line == 1 && e - b >= 3 && memcmp(s + b, "\xEF\xBB\xBF", 3) == 0) b += 3;
    size_t i = b;
    int tab = 0;
    while (i < e && is_ws(s[i])) {
        if (s[i] == '\t') tab = 1;
        i++;
    }
    if (i == e || (s[i] == '#' && (i == b || is_ws(s[i - 1])))) return 0; /* blank, comment */
    if (line == 1 && i == b && s[i] == '%') return first_line_directive(p, i, e);
    if (s[i] == '%') return fail(p, line, "directives ('%%') only on the first line");
    if (p->state == ST_LIST) return read_list(p, line, i, e, b);
    if (tab) return fail(p, line, "tabs in indentation");
    if (p->state == ST_END) return fail(p, line, "content after the document end '...'");
    size_t indent = i - b;
    if (indent > 0) {
        if (p->state != ST_MATRIX)
            return fail(p, line, "unexpected indentation (nested mappings are not supported)");
        if (p->child_indent == 0) p->child_indent = (int)indent;
        else if ((size_t)p->child_indent != indent)
            return fail(p, line, "%s: inconsistent indentation", p->cur->key);
        return matrix_child(p, line, i, e, b);
    }
    if (p->state == ST_MATRIX && finish_matrix(p)) return -1;
    if (e - i >= 3 && memcmp(s + i, "---", 3) == 0 && (e - i == 3 || is_ws(s[i + 3]))) {
        if (!tail_ok(s, i + 3, e, (size_t)-1))
            return fail(p, line, "'---' must be on a line by itself");
        if (p->doc_started || p->content)
            return fail(p, line, "only one document, '---' before the first key");
        p->doc_started = 1;
        return 0;
    }
    if (e - i >= 3 && memcmp(s + i, "...", 3) == 0 && (e - i == 3 || is_ws(s[i + 3]))) {
        if (!tail_ok(s, i + 3, e, (size_t)-1))
            return fail(p, line, "'...' must be on a line by itself");
        p->state = ST_END;
        return 0;
    }
    return top_key(p, line, i, e, b);
}

int mdq_yaml_parse(const char *text, size_t len, mdq_yaml_doc *doc, char *err, size_t errlen)
{
    parser p;
    memset(&p, 0, sizeof p);
    p.s = text;
    p.doc = doc;
    p.err = err;
    p.errlen = errlen;
    p.state = ST_BODY;
    if (err && errlen) err[0] = 0;
    if (!doc || (!text && len)) return fail(&p, 0, "NULL argument");
    doc->nentries = doc->nvalues = 0;
    if (len > MDQ_YAML_MAX_BYTES) return fail(&p, 0, "larger than %u bytes", MDQ_YAML_MAX_BYTES);
    size_t pos = 0;
    int line = 0;
    while (pos < len) { /* one line per pass; pos strictly increases */
        line++;
        size_t e = pos;
        while (e < len && text[e] != '\n') e++;
        size_t next = e < len ? e + 1 : e, end = e;
        if (end > pos && text[end - 1] == '\r') end--;
        if (do_line(&p, line, pos, end)) {
            doc->nentries = doc->nvalues = 0;
            return -1;
        }
        pos = next;
    }
    int r = 0;
    if (p.state == ST_LIST) r = fail(&p, p.list_line, "%s: unterminated [ list", p.cur->key);
    else if (p.state == ST_MATRIX) r = finish_matrix(&p);
    if (r) doc->nentries = doc->nvalues = 0;
    return r;
}

const mdq_yaml_entry *mdq_yaml_get(const mdq_yaml_doc *doc, const char *key)
{
    if (!doc || !key) return NULL;
    return find(doc, key);
}

const double *mdq_yaml_values(const mdq_yaml_doc *doc, const mdq_yaml_entry *e)
{
    if (!doc || !e || (e->kind != MDQ_YAML_LIST && e->kind != MDQ_YAML_MATRIX) || e->first < 0)
        return NULL;
    return doc->values + e->first;
}

static int lower(int ch)
{
    return (ch >= 'A' && ch <= 'Z') ? ch - 'A' + 'a' : ch;
}

/* Levenshtein distance of a and b (both shorter than MDQ_YAML_MAX_KEY), case-insensitive. */
static int edit_distance(const char *a, const char *b)
{
    int row[MDQ_YAML_MAX_KEY + 1];
    size_t na = strlen(a), nb = strlen(b);
    if (na >= MDQ_YAML_MAX_KEY || nb >= MDQ_YAML_MAX_KEY) return MDQ_YAML_MAX_KEY;
    for (size_t j = 0; j <= nb; j++) row[j] = (int)j;
    for (size_t i = 1; i <= na; i++) {
        int diag = row[0];
        row[0] = (int)i;
        for (size_t j = 1; j <= nb; j++) {
            int up = row[j];
            int best = diag + (lower((unsigned char)a[i - 1]) != lower((unsigned char)b[j - 1]));
            if (up + 1 < best) best = up + 1;
            if (row[j - 1] + 1 < best) best = row[j - 1] + 1;
            row[j] = best;
            diag = up;
        }
    }
    return row[nb];
}

int mdq_yaml_closest(const char *key, const char *const *known, int nknown)
{
    if (!key || !known) return -1;
    int best = -1, best_d = MDQ_YAML_MAX_KEY;
    for (int i = 0; i < nknown; i++) {
        int d = edit_distance(key, known[i]);
        if (d < best_d) {
            best_d = d;
            best = i;
        }
    }
    int limit = (int)strlen(key) / 3;
    if (limit < 2) limit = 2;
    return best_d <= limit ? best : -1;
}

static int listed(const char *key, const char *const *names, int n)
{
    for (int i = 0; names && i < n; i++)
        if (strcmp(key, names[i]) == 0) return 1;
    return 0;
}

int mdq_yaml_check_keys(const mdq_yaml_doc *doc, const char *const *known, int nknown,
                        const char *const *ignored, int nignored, char *err, size_t errlen)
{
    if (!doc || !known) return -1;
    for (int e = 0; e < doc->nentries; e++) {
        const mdq_yaml_entry *en = &doc->entries[e];
        if (listed(en->key, known, nknown) || listed(en->key, ignored, nignored)) continue;
        if (err && errlen) {
            int c = mdq_yaml_closest(en->key, known, nknown);
            if (c >= 0) {
                snprintf(err, errlen, "line %d: %s: unknown key; did you mean %s?", en->line,
                         en->key, known[c]);
            } else {
                size_t used = (size_t)snprintf(
                    err, errlen, "line %d: %s: unknown key; known keys:", en->line, en->key);
                for (int i = 0; i < nknown && used < errlen; i++)
                    used += (size_t)snprintf(err + used, errlen - used, "%s %s", i ? "," : "",
                                             known[i]);
            }
        }
        return -1;
    }
    return 0;
}
