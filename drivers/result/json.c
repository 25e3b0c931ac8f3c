/* json.c - JSON writing helpers; the contract is in json.h. */
#include "json.h"

#include <math.h>

int res_json_all_finite(const double *v, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i])) return 0;
    return 1;
}

int res_json_number(FILE *f, double v)
{
    if (!isfinite(v)) {
        fputs("null", f);
        return -1;
    }
    return fprintf(f, "%.17g", v) < 0 ? -1 : 0;
}

int res_json_string(FILE *f, const char *s)
{
    int rc = 0;
    if (fputc('"', f) == EOF) rc = -1;
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        int w;
        switch (*p) {
        case '"': w = fputs("\\\"", f); break;
        case '\\': w = fputs("\\\\", f); break;
        case '\n': w = fputs("\\n", f); break;
        case '\r': w = fputs("\\r", f); break;
        case '\t': w = fputs("\\t", f); break;
        default: w = *p < 0x20 ? fprintf(f, "\\u%04x", *p) : fputc(*p, f);
        }
        if (w < 0) rc = -1;
    }
    if (fputc('"', f) == EOF) rc = -1;
    return rc;
}

int res_json_array(FILE *f, const double *v, int n)
{
    int rc = fputc('[', f) == EOF ? -1 : 0;
    for (int i = 0; i < n; i++) {
        if (i > 0 && fputs(", ", f) < 0) rc = -1;
        if (res_json_number(f, v[i]) < 0) rc = -1;
    }
    if (fputc(']', f) == EOF) rc = -1;
    return rc;
}
