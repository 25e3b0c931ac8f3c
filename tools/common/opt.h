/*
 * opt.h - one option table per program: opt_parse reads the command line from it and
 * opt_usage prints the --help text (and so the man page, which help2man makes from --help).
 *
 * Table      an array of opt, ended by an entry with name NULL (OPT_END). Each entry names
 *            one option ("--name", and "-c" when short_name is set), the kind of its value,
 *            where the value goes, and the text that documents it in --help.
 * Parsing    left to right; the first error stops it. An option's value is the next
 *            argument (taken even when it starts with '-'), or with OPT_EQUALS also the text
 *            after '=' in "--name=value". A later value overrides an earlier one.
 * Kinds      OPT_FLAG      dest int, set to 1 (to (int)lo when lo is nonzero)
 *            OPT_HELP      --help: opt_parse returns OPT_HELP_REQUESTED (print opt_usage to
 *                          stdout, exit 0)
 *            OPT_INT       dest long; OPT_INT64 dest int64_t; OPT_DOUBLE dest double: the
 *                          whole value is the number (strtol / strtoll base 10, strtod; no
 *                          overflow), in [lo, hi] when lo <= hi
 *            OPT_STRING    dest const char *, pointing into argv
 *            OPT_ENUM      dest int, set to the index of the value in choices (NULL-ended,
 *                          exact match)
 *            OPT_CUSTOM    fn(entry, value, why, n) parses the value itself (dest is whatever
 *                          fn takes); nonzero = refused, with the reason in why
 *            A refused value's reason is the entry's bad text with %s = the value (a printf
 *            format taking one string), or fn's.
 * Positional an argument that is no option: with positional set, its value goes there as that
 *            entry's kind (a later one overrides, a custom fn may collect); with OPT_STOP it ends the options
 *            (*first_positional is its index); with OPT_POSITIONAL_IS_OPTION it is read as an
 *            unknown option name; otherwise OPT_E_POSITIONAL. "-" alone is an option (an
 *            unknown one) unless OPT_DASH_IS_POSITIONAL.
 * Usage      opt_usage prints head, then each entry's help, then tail. With col > 0 an
 *            entry is one column row: "  " + its usage text (default "--name METAVAR",
 *            metavar NULL: "--name"), padded to col (2 spaces when it reaches col), its
 *            help, each '\n' in the help followed by col spaces. With col 0 the help is
 *            printed as it is (for synopsis-style texts: each entry holds its own words and
 *            line breaks).
 *            An entry with help NULL is not listed (another entry's text names it).
 * Ownership  the table and its strings are the caller's (static); nothing is allocated.
 */
#ifndef MDQ_OPT_H
#define MDQ_OPT_H

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    OPT_FLAG,
    OPT_HELP,
    OPT_INT,
    OPT_INT64,
    OPT_DOUBLE,
    OPT_STRING,
    OPT_ENUM,
    OPT_CUSTOM
} opt_kind;

typedef struct opt opt;

/* OPT_CUSTOM: parse value for entry o (o->dest, o->lo, o->hi are the parser's to use);
   0 = taken, nonzero = refused with a one-line reason (no program name) in why[n]. */
typedef int (*opt_fn)(const opt *o, const char *value, char *why, size_t n);

struct opt {
    const char *name;            /* long name without "--"; NULL ends the table */
    char short_name;             /* "-c", or 0 */
    opt_kind kind;
    void *dest;                  /* see Kinds */
    double lo, hi;               /* OPT_INT, OPT_INT64, OPT_DOUBLE: range when lo <= hi */
    const char *const *choices;  /* OPT_ENUM */
    opt_fn fn;                   /* OPT_CUSTOM */
    const char *bad;             /* refused value: printf format, one %s = the value */
    const char *metavar;         /* --help: "--name METAVAR" */
    const char *usage;           /* --help: the column text instead of "--name METAVAR" */
    const char *help;            /* --help text, NULL = not listed */
};

#define OPT_END {NULL, 0, OPT_FLAG, NULL, 0, 0, NULL, NULL, NULL, NULL, NULL, NULL}

enum {
    OPT_EQUALS = 1,              /* "--name=value" as well as "--name value" */
    OPT_UNKNOWN_NEEDS_VALUE = 2, /* an unknown option as the last argument is OPT_E_NO_VALUE */
    OPT_POSITIONAL_IS_OPTION = 4,/* a non-option argument is read as an (unknown) option */
    OPT_STOP = 8,                /* the first non-option argument ends the options */
    OPT_DASH_IS_POSITIONAL = 16  /* "-" alone is a non-option argument (stdin), not unknown */
};

typedef struct {
    const char *head;            /* --help: printed first, as it is */
    const opt *opts;             /* ended by OPT_END */
    int col;                     /* --help: column of the help texts, 0 = verbatim */
    const char *tail;            /* --help: printed last, as it is (NULL = nothing) */
    unsigned flags;              /* OPT_EQUALS | OPT_UNKNOWN_NEEDS_VALUE | ... */
    const opt *positional;       /* where a non-option argument goes (NULL: see flags) */
} opt_table;

typedef enum {
    OPT_OK = 0,
    OPT_HELP_REQUESTED,          /* --help (or its short form) was given */
    OPT_E_UNKNOWN,               /* arg is no option of the table */
    OPT_E_NO_VALUE,              /* arg (entry opt, or an unknown option) is last: no value */
    OPT_E_BAD_VALUE,             /* opt refused value; why says why */
    OPT_E_POSITIONAL             /* arg is not an option and the table takes none */
} opt_status;

/* What stopped opt_parse: the argument (and its index), the entry (NULL when unknown), the value, the
   reason (OPT_E_BAD_VALUE). */
typedef struct {
    opt_status status;
    int index;                   /* argv index of arg */
    const char *arg;
    const opt *opt;
    const char *value;
    char why[512];
} opt_error;

/* One table entry: name, kind, dest, fn (OPT_CUSTOM, else NULL), metavar and help; every
   other field as in OPT_END (set them on the result). */
opt opt_entry(const char *name, opt_kind kind, void *dest, opt_fn fn, const char *metavar,
              const char *help);

/* Reads argv[1..argc-1] into the table's destinations (defaults are the caller's: set them
   before). *first_positional (nullable) = index of the first argument not read (argc when
   all were). err (nullable) says what stopped it. */
opt_status opt_parse(const opt_table *t, int argc, char **argv, int *first_positional,
                     opt_error *err);

/* The --help text of t on f (see Usage). */
void opt_usage(const opt_table *t, FILE *f);

#ifdef __cplusplus
}
#endif

#endif
