/*
 * csv.h - small streaming CSV reader for the mdq tools.
 *
 * Format     first non-comment, non-blank line is the header naming the columns (order
 *            free; the caller looks up the names it needs, others are ignored). Fields are
 *            separated by ',' and trimmed of spaces and tabs; no quoting. Lines whose first
 *            non-blank character is '#', and blank lines, are skipped anywhere. LF or CRLF.
 * Streaming  one line is held at a time: memory grows with the longest line, never with the
 *            number of rows.
 * Errors     every function returning int gives 0 on success, -1 on error; the reason is in
 *            mdq_csv_error() and the 1-based line number of the offending line in
 *            mdq_csv_line() (0 when the error is not about a line, e.g. an empty file).
 * Ownership  the caller owns the FILE and closes it; mdq_csv_close frees the reader's buffer.
 */
#ifndef MDQ_CSV_H
#define MDQ_CSV_H

#include <stdint.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

#define MDQ_CSV_MAX_COLS 64   /* columns in the header (and fields in a row) */

typedef struct {
    FILE *fp;
    long line;                        /* 1-based number of the line last read, 0 before */
    char *buf;                        /* current line, split in place */
    size_t cap;
    int n_cols;                       /* header columns */
    char *header;                     /* copy of the header line, split in place */
    const char *names[MDQ_CSV_MAX_COLS];
    int n_fields;                     /* fields of the current row (== n_cols) */
    const char *fields[MDQ_CSV_MAX_COLS];
    char err[256];
} mdq_csv_reader;

/* Start reading fp: reads up to and including the header. Errors: empty file (no header),
   too many columns, empty or duplicate column name, out of memory. The reader must be
   closed with mdq_csv_close even when this fails. */
int mdq_csv_open(mdq_csv_reader *r, FILE *fp);

/* Index of the column named `name`, or -1 when the header has none. */
int mdq_csv_column(const mdq_csv_reader *r, const char *name);

/* Next data row: 1 when a row was read, 0 at end of file, -1 on error (a read error, or a
   row whose field count differs from the header's). */
int mdq_csv_next(mdq_csv_reader *r);

/* Field `col` of the current row as text (trimmed). */
const char *mdq_csv_field(const mdq_csv_reader *r, int col);

/* Field `col` as a finite double: the whole field must be a number for strtod (no empty
   field, no trailing text, no NaN or Inf, no overflow). */
int mdq_csv_double(mdq_csv_reader *r, int col, double *dest);

/* Field `col` as a decimal integer (strtoll, whole field, within int64). */
int mdq_csv_int64(mdq_csv_reader *r, int col, int64_t *dest);

const char *mdq_csv_error(const mdq_csv_reader *r);
long mdq_csv_line(const mdq_csv_reader *r);

void mdq_csv_close(mdq_csv_reader *r);

#ifdef __cplusplus
}
#endif
#endif /* MDQ_CSV_H */
