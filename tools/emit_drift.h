/* emit_drift.h - mdq-emit's view of mdqd's drift_t (MDQ_DRIFT, mdqd --reference): the newest
   per (camera, group); printed after the guidance in text and as "drift" in --json / --yaml
   (nothing at all when no drift_t was received, so logs without a reference read as before),
   and in --watch. */
#ifndef EMIT_DRIFT_H
#define EMIT_DRIFT_H

#include <stdint.h>
#include <stdio.h>

#include <lcm/lcm.h>

#include "emit_table.h"

typedef struct {
    emit_key key; /* camera, group, utime (emit_table.h) */
    char state[16], reference[256];
    int64_t samples, change_sample, detected_sample;
    double rotation_deg, translation_mm, statistic, threshold;
} emit_drift;

/* Subscribe to MDQ_DRIFT on lcm. */
void emit_drift_subscribe(lcm_t *lcm);
/* The entries received (n of them); bad messages counted in *nbad. */
const emit_drift *emit_drift_entries(int *n, int *nbad);
/* One text line per entry ("drift ca_1 (group 1): drift since sample 12 ..."). */
void emit_drift_print_text(FILE *f);
/* "  \"drift\": [...],\n" (JSON, yaml 0) or "drift:\n  - ..." (YAML); nothing when none. */
void emit_drift_print_struct(FILE *f, int yaml);
/* The one-line text of an entry into buf (for --watch). */
void emit_drift_line(const emit_drift *e, char *buf, size_t n);

#endif
