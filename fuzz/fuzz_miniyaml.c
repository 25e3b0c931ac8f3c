/* fuzz_miniyaml.c - mdq_yaml_parse (drivers/vision/miniyaml.c) directly on any bytes: it must
 * end (no hang), stay in bounds, and a document it accepts must be self-consistent. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "miniyaml.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static mdq_yaml_doc doc; /* 24 KB: off the stack; libFuzzer runs one input at a time */
    char err[160];
    if (size > 1 << 16) return 0;
    int r = mdq_yaml_parse((const char *)data, size, &doc, err, sizeof err);
    if (r != 0) {
        if (!err[0] || strchr(err, '\n') || strchr(err, '\r')) abort();
        if (doc.nentries != 0) abort();
        return 0;
    }
    if (doc.nentries < 0 || doc.nentries > MDQ_YAML_MAX_ENTRIES) abort();
    if (doc.nvalues < 0 || doc.nvalues > MDQ_YAML_MAX_VALUES) abort();
    for (int i = 0; i < doc.nentries; i++) {
        const mdq_yaml_entry *e = &doc.entries[i];
        if (mdq_yaml_get(&doc, e->key) != e) abort(); /* keys are unique */
        if (e->line < 1 || memchr(e->key, 0, sizeof e->key) == NULL) abort();
        if (e->kind == MDQ_YAML_SCALAR) {
            if (memchr(e->text, 0, sizeof e->text) == NULL) abort();
            if (e->is_number && (e->quoted || !isfinite(e->number))) abort();
            if (mdq_yaml_values(&doc, e) != NULL) abort();
        } else if (e->kind == MDQ_YAML_MATRIX && e->first < 0) {
            /* checked, not kept (miniyaml.h: more than MDQ_YAML_MAX_LIST values) */
            if ((long)e->rows * e->cols != e->count || e->count <= MDQ_YAML_MAX_LIST ||
                mdq_yaml_values(&doc, e) != NULL)
                abort();
        } else if (e->kind == MDQ_YAML_LIST || e->kind == MDQ_YAML_MATRIX) {
            if (e->rows * e->cols != e->count || e->first < 0 || e->count < 0 ||
                e->count > MDQ_YAML_MAX_LIST || e->first + e->count > doc.nvalues)
                abort();
            /* a kept matrix: at most MDQ_YAML_MAX_LIST values (a side may be longer than
               MDQ_YAML_MAX_SIDE when the other is short, e.g. 0 x 33 or 1 x 20) */
            if (e->kind == MDQ_YAML_MATRIX && e->dt != 'd' && e->dt != 'f' && e->dt != 'i')
                abort();
            const double *v = mdq_yaml_values(&doc, e);
            for (int k = 0; k < e->count; k++)
                if (!isfinite(v[k])) abort();
        } else {
            abort();
        }
    }
    return 0;
}
