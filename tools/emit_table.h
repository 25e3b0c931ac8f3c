/* emit_table.h - mdq-emit's tables of the newest message per (camera, group): guidance_t,
   drift_t and calibration_axis_t keep one row per calibration through this one lookup. */
#ifndef EMIT_TABLE_H
#define EMIT_TABLE_H

#include <stddef.h>
#include <stdint.h>

#define EMIT_CAMERA_MAX 256 /* a camera name's bytes incl. NUL (mdqd's MDQD_STRING_MAX) */

/* The first member of every row. */
typedef struct {
    char camera[EMIT_CAMERA_MAX];
    int group;
    int64_t utime;
} emit_key;

/* rows: max structs of row_size bytes, each starting with an emit_key; n in use. */
typedef struct {
    void *rows;
    size_t row_size;
    int max, n;
} emit_table;

/* The row a message of (camera, group, utime) fills: its calibration's row when utime is
   not older than the row's, or a new row (zeroed) while there is room; the key is set. NULL:
   drop the message (older than the row, the table full, or camera too long). */
void *emit_table_take(emit_table *t, const char *camera, int group, int64_t utime);
/* Row i (0 <= i < n). */
void *emit_table_row(const emit_table *t, int i);
/* The row of (camera, group), or NULL. */
void *emit_table_find(const emit_table *t, const char *camera, int group);

#endif
