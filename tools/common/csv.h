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

/* Pose covariance columns: cov_00 cov_01 .. cov_05 cov_11 .. cov_55, the 21
   upper-triangle entries (i <= j, row by row) of a pose's 6x6 covariance (rotation x y z
   rad, then translation x y z; mdq-detect's CSV, libmdq's mdq_refine_add_cov). */
#define MDQ_CSV_COV_N 21

/* Looks the 21 columns up into idx: 1 when all are present, 0 when none is, -1 (error: the
   first missing name) when only some are. */
int mdq_csv_cov_columns(mdq_csv_reader *r, int idx[MDQ_CSV_COV_N]);

/* The current row's covariance into cov: 1 when read, 0 when all 21 fields are empty (the
   row has none; mdq-detect leaves them empty), -1 on error (some empty, or one not a finite
   number). k_len scales the translation block (cov_ij, i, j >= 3, by k_len^2; the mixed
   block, i < 3 <= j, by k_len) for a unit change of the translations. */
int mdq_csv_cov(mdq_csv_reader *r, const int idx[MDQ_CSV_COV_N], double k_len,
                double cov[MDQ_CSV_COV_N]);

const char *mdq_csv_error(const mdq_csv_reader *r);
long mdq_csv_line(const mdq_csv_reader *r);

void mdq_csv_close(mdq_csv_reader *r);

#ifdef __cplusplus
}
#endif
#endif /* MDQ_CSV_H */
