/* emit_table.c - the newest message per (camera, group) (contract: emit_table.h). */
#include "emit_table.h"

#include <stdio.h>
#include <string.h>

void *emit_table_row(const emit_table *t, int i)
{
    return (char *)t->rows + (size_t)i * t->row_size;
}

void *emit_table_find(const emit_table *t, const char *camera, int group)
{
    for (int i = 0; i < t->n; i++) {
        emit_key *k = emit_table_row(t, i);
        if (k->group == group && !strcmp(k->camera, camera)) return k;
    }
    return NULL;
}

void *emit_table_take(emit_table *t, const char *camera, int group, int64_t utime)
{
    if (strlen(camera) >= EMIT_CAMERA_MAX) return NULL;
    emit_key *k = emit_table_find(t, camera, group);
    if (!k) {
        if (t->n >= t->max) return NULL;
        k = emit_table_row(t, t->n++);
        memset(k, 0, t->row_size);
        snprintf(k->camera, sizeof k->camera, "%s", camera);
        k->group = group;
    } else if (utime < k->utime) {
        return NULL;
    }
    k->utime = utime;
    return k;
}
