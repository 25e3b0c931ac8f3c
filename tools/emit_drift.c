/* emit_drift.c - mdq-emit's drift_t view (contract: emit_drift.h). */
#include "emit_drift.h"

#include <string.h>

#include "json.h"
#include "mdq_drift_t.h"
#include "wire.h"

#define MAX_DRIFT 16

static emit_drift entries[MAX_DRIFT];
static emit_table table = {entries, sizeof entries[0], MAX_DRIFT, 0};
static int nbad_drift;

static void handler(const lcm_recv_buf_t *rb, const char *ch, void *u)
{
    (void)ch;
    (void)u;
    mdq_drift_t m;
    if (mdqd_wire_drift(rb->data, (int)rb->data_size) != 0 || /* no half-way decode */
        mdq_drift_t_decode(rb->data, 0, (int)rb->data_size, &m) != (int)rb->data_size) {
        nbad_drift++;
        return;
    }
    emit_drift *e = emit_table_take(&table, m.camera, m.group, m.utime);
    if (e) {
        snprintf(e->state, sizeof e->state, "%s", m.state);
        snprintf(e->reference, sizeof e->reference, "%s", m.reference);
        e->samples = m.samples;
        e->change_sample = m.change_sample;
        e->detected_sample = m.detected_sample;
        e->rotation_deg = m.rotation_deg;
        e->translation_mm = m.translation_mm;
        e->statistic = m.statistic;
        e->threshold = m.threshold;
    }
    mdq_drift_t_decode_cleanup(&m);
}

void emit_drift_subscribe(lcm_t *lcm)
{
    lcm_subscribe(lcm, "MDQ_DRIFT", handler, NULL);
}

const emit_drift *emit_drift_entries(int *n, int *nbad)
{
    *n = table.n;
    if (nbad) *nbad = nbad_drift;
    return entries;
}

void emit_drift_line(const emit_drift *e, char *buf, size_t n)
{
    if (!strcmp(e->state, "drift"))
        snprintf(buf, n,
                 "drift %s (group %d): DRIFT since sample %lld (detected at %lld): X moved "
                 "%.3g deg / %.3g mm (statistic %.3g > %.3g; reference %s)",
                 e->key.camera, e->key.group, (long long)e->change_sample,
                 (long long)e->detected_sample, e->rotation_deg, e->translation_mm, e->statistic,
                 e->threshold, e->reference);
    else
        snprintf(buf, n,
                 "drift %s (group %d): consistent with %s over %lld samples (statistic %.3g of "
                 "%.3g)",
                 e->key.camera, e->key.group, e->reference, (long long)e->samples, e->statistic,
                 e->threshold);
}

void emit_drift_print_text(FILE *f)
{
    char line[512];
    for (int i = 0; i < table.n; i++) {
        emit_drift_line(&entries[i], line, sizeof line);
        fprintf(f, "%s\n", line);
    }
}

void emit_drift_print_struct(FILE *f, int yaml)
{
    if (!table.n) return;
    fputs(yaml ? "drift:\n" : "  \"drift\": [", f);
    for (int i = 0; i < table.n; i++) {
        const emit_drift *e = &entries[i];
        int d = !strcmp(e->state, "drift");
        const char *sep = yaml ? "\n    " : ", ", *kq = yaml ? "" : "\"";
        fputs(yaml ? "  - camera: " : i ? ",\n    {\"camera\": " : "\n    {\"camera\": ", f);
        res_json_string(f, e->key.camera);
        fprintf(f, "%s%sgroup%s: %d%s%sstate%s: ", sep, kq, kq, e->key.group, sep, kq, kq);
        res_json_string(f, e->state);
        fprintf(f, "%s%sreference%s: ", sep, kq, kq);
        res_json_string(f, e->reference);
        fprintf(f, "%s%sutime%s: %lld%s%ssamples%s: %lld", sep, kq, kq, (long long)e->key.utime,
                sep, kq, kq, (long long)e->samples);
        if (d)
            fprintf(f, "%s%schange_sample%s: %lld%s%sdetected_sample%s: %lld", sep, kq, kq,
                    (long long)e->change_sample, sep, kq, kq, (long long)e->detected_sample);
        else
            fprintf(f, "%s%schange_sample%s: null%s%sdetected_sample%s: null", sep, kq, kq, sep, kq,
                    kq);
        fprintf(f, "%s%srotation_deg%s: ", sep, kq, kq);
        res_json_number(f, e->rotation_deg);
        fprintf(f, "%s%stranslation_mm%s: ", sep, kq, kq);
        res_json_number(f, e->translation_mm);
        fprintf(f, "%s%sstatistic%s: ", sep, kq, kq);
        res_json_number(f, e->statistic);
        fprintf(f, "%s%sthreshold%s: ", sep, kq, kq);
        res_json_number(f, e->threshold);
        fputs(yaml ? "\n" : "}", f);
    }
    if (!yaml) fputs("\n  ],\n", f);
}
