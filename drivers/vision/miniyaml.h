/*
 * miniyaml.h - a small, bounded, non-recursive reader for the flat YAML subset mdq's board and
 * intrinsics files use (drivers/vision/board.h). C99; the caller owns all memory; no global
 * state; every loop advances through the input, so the cost is linear in its length.
 *
 * Accepted:
 *   - optional UTF-8 BOM; optional first line "%YAML:1.x" or "%YAML 1.x" (x one digit)
 *   - optional "---" document start on a line by itself (before any key), optional "..."
 *     document end (after it only blank or comment lines)
 *   - "#" comments: full-line, or after a value when preceded by a space or tab (outside quotes)
 *   - LF or CRLF line ends
 *   - top-level "key: value" (key [A-Za-z_][A-Za-z0-9_.-]*, at column 0), value one of
 *       plain scalar (number or bare word), 'single' ('' escapes ') or "double" quoted
 *       (\" \\ \/ escapes) on one line;
 *       "[ v, v, ... ]" flow list of numbers (may span lines): kind MDQ_YAML_LIST, rows 1;
 *       "!!opencv-matrix" with indented children (same indentation, spaces only)
 *       rows: N, cols: N (0..MDQ_YAML_MAX_DIM), dt: d|f|i, data: [ v, ... ] (may span
 *       lines), each once: kind MDQ_YAML_MATRIX; data converted as OpenCV does for dt
 *       (f: to float, i: rounded). A matrix of more than MDQ_YAML_MAX_LIST values (what
 *       OpenCV's calibration writes per view) is checked but not kept: first = -1;
 *       "!!opencv-nd-matrix" with sizes: [..], dt: any scalar, data: [..] likewise
 *       (kind MDQ_YAML_OTHER, nothing kept), so OpenCV calibration output loads
 * Refused with a one-line reason "line N: ..." (N 1-based): anything else, e.g. anchors,
 * aliases, other tags, block sequences, nested mappings, flow maps, tabs in indentation,
 * duplicate keys, unterminated quotes or lists, non-finite or out-of-range numbers,
 * rows*cols != number of data values, control characters or NUL, more than
 * MDQ_YAML_MAX_BYTES of input, MDQ_YAML_MAX_ENTRIES keys or MDQ_YAML_MAX_VALUES numbers.
 */
#ifndef MDQ_MINIYAML_H
#define MDQ_MINIYAML_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define MDQ_YAML_MAX_BYTES (1u << 20)
#define MDQ_YAML_MAX_KEY 64        /* key length < */
#define MDQ_YAML_MAX_TEXT 128      /* scalar length < */
#define MDQ_YAML_MAX_ENTRIES 64
#define MDQ_YAML_MAX_SIDE 16       /* side of a matrix that is kept (MAX_LIST values) */
#define MDQ_YAML_MAX_DIM 1000000   /* matrix rows, cols <= (larger ones are not kept) */
#define MDQ_YAML_MAX_LIST (MDQ_YAML_MAX_SIDE * MDQ_YAML_MAX_SIDE) /* numbers per list <= */
#define MDQ_YAML_MAX_VALUES 1024   /* numbers per document <= */

typedef enum { MDQ_YAML_SCALAR = 1, MDQ_YAML_LIST, MDQ_YAML_MATRIX, MDQ_YAML_OTHER } mdq_yaml_kind;

typedef struct {
    mdq_yaml_kind kind;
    int line;                      /* 1-based line of the key */
    char key[MDQ_YAML_MAX_KEY];
    /* MDQ_YAML_SCALAR */
    char text[MDQ_YAML_MAX_TEXT];  /* unquoted, unescaped, NUL-terminated */
    int quoted;                    /* 1: 'single' or "double" quoted (always a string) */
    int is_number;                 /* plain scalar that is a finite number */
    double number;
    /* MDQ_YAML_LIST, MDQ_YAML_MATRIX: values[first .. first + count) of the document */
    int rows, cols;                /* LIST: 1 x count */
    char dt;                       /* MATRIX: 'd', 'f' or 'i'; LIST: 0 */
    int first, count;
} mdq_yaml_entry;

typedef struct {
    int nentries, nvalues;
    mdq_yaml_entry entries[MDQ_YAML_MAX_ENTRIES];
    double values[MDQ_YAML_MAX_VALUES];
} mdq_yaml_doc;

/* Parse text[0..len) (need not be NUL-terminated) into *doc. 0 on success; -1 on error with
   "line N: reason" (one line) in err[errlen] when err != NULL. */
int mdq_yaml_parse(const char *text, size_t len, mdq_yaml_doc *doc, char *err, size_t errlen);

/* The entry with this key, or NULL. */
const mdq_yaml_entry *mdq_yaml_get(const mdq_yaml_doc *doc, const char *key);

/* The numbers of a LIST or MATRIX entry (row-major); NULL for a scalar, an OTHER entry or
   a matrix too large to keep (first = -1). */
const double *mdq_yaml_values(const mdq_yaml_doc *doc, const mdq_yaml_entry *e);

/* The index in known[0..nknown) of the name closest to key (edit distance, case-insensitive),
   or -1 when none is close enough to suggest (distance > max(2, strlen(key) / 3)). */
int mdq_yaml_closest(const char *key, const char *const *known, int nknown);

/* Every key of doc must be in known[0..nknown) or in ignored[0..nignored) (keys another
   program's files carry, read and ignored). 0 when they all are; -1 otherwise, with
   "line N: KEY: unknown key; did you mean K?" (or "...; known keys: a, b, ...") for the first
   unknown key in err[errlen] when err != NULL. */
int mdq_yaml_check_keys(const mdq_yaml_doc *doc, const char *const *known, int nknown,
                        const char *const *ignored, int nignored, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif /* MDQ_MINIYAML_H */
