/*
 * json.h - small JSON writing helpers for drivers/result, mdqd and the tools.
 *
 * Numbers are written with %.17g (round-trips every double). JSON has no NaN or Inf:
 * res_json_number writes `null` for them and returns -1, so a caller that must never emit
 * a bad value checks res_json_all_finite first. Strings are written quoted with '"', '\\'
 * and control characters escaped; other bytes (UTF-8) pass through.
 * Every writer returns 0 on success, -1 on a non-finite value or a write error.
 */
#ifndef RES_JSON_H
#define RES_JSON_H

#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* 1 when all n values are finite, else 0. */
int res_json_all_finite(const double *v, int n);

int res_json_number(FILE *f, double v);
int res_json_string(FILE *f, const char *s);
/* [v0, v1, ...] on one line. */
int res_json_array(FILE *f, const double *v, int n);

#ifdef __cplusplus
}
#endif
#endif /* RES_JSON_H */
