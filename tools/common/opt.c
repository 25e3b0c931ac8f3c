/* opt.c - the option-table parser and --help printer (contract in opt.h). */
#include "opt.h"

#include <errno.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* The entry "--name" (name_len characters after "--") or "-c" names, or NULL. */
static const opt *find(const opt *opts, const char *arg, size_t *name_len)
{
    if (arg[0] != '-') return NULL;
    if (arg[1] != '-') {
        for (const opt *o = opts; o->name; o++)
            if (o->short_name && arg[1] == o->short_name && arg[2] == 0) {
                *name_len = 0;
                return o;
            }
        return NULL;
    }
    size_t n = strcspn(arg + 2, "=");
    for (const opt *o = opts; o->name; o++)
        if (strlen(o->name) == n && strncmp(arg + 2, o->name, n) == 0) {
            *name_len = n;
            return o;
        }
    return NULL;
}

static int in_range(const opt *o, double v)
{
    return !(o->lo <= o->hi) || (v >= o->lo && v <= o->hi);
}

/* Parses value into o->dest; 0, or -1 with the reason in why. */
static int take(const opt *o, const char *value, char *why, size_t n)
{
    char *end = NULL;
    int bad = 0;
    errno = 0;
    switch (o->kind) {
    case OPT_INT: {
        long v = strtol(value, &end, 10);
        bad = errno || end == value || *end || !in_range(o, (double)v);
        if (!bad) *(long *)o->dest = v;
        break;
    }
    case OPT_INT64: {
        long long v = strtoll(value, &end, 10);
        bad = errno || end == value || *end || !in_range(o, (double)v);
        if (!bad) *(int64_t *)o->dest = (int64_t)v;
        break;
    }
    case OPT_DOUBLE: {
        double v = strtod(value, &end);
        bad = errno || end == value || *end || !in_range(o, v);
        if (!bad) *(double *)o->dest = v;
        break;
    }
    case OPT_STRING: *(const char **)o->dest = value; break;
    case OPT_ENUM: {
        int k = 0;
        while (o->choices[k] && strcmp(o->choices[k], value) != 0) k++;
        bad = !o->choices[k];
        if (!bad) *(int *)o->dest = k;
        break;
    }
    case OPT_CUSTOM: why[0] = 0; return o->fn(o, value, why, n) != 0 ? -1 : 0;
    default: break;
    }
    if (bad) snprintf(why, n, o->bad ? o->bad : "bad value '%s'", value);
    return bad ? -1 : 0;
}

static opt_status stop(opt_error *e, opt_status s, int index, const char *arg, const opt *o,
                       const char *value)
{
    e->status = s;
    e->index = index;
    e->arg = arg;
    e->opt = o;
    e->value = value;
    return s;
}

opt_status opt_parse(const opt_table *t, int argc, char **argv, int *first_positional,
                     opt_error *err)
{
    opt_error scratch = {OPT_OK, 0, NULL, NULL, NULL, {0}};
    opt_error *e = err ? err : &scratch;
    memset(e, 0, sizeof *e);
    int i;
    for (i = 1; i < argc; i++) {
        const char *arg = argv[i];
        int is_option = (arg[0] == '-' && (arg[1] || !(t->flags & OPT_DASH_IS_POSITIONAL))) ||
                        (t->flags & OPT_POSITIONAL_IS_OPTION);
        if (!is_option && t->positional) {
            if (take(t->positional, arg, e->why, sizeof e->why) != 0)
                return stop(e, OPT_E_BAD_VALUE, i, arg, t->positional, arg);
            continue;
        }
        if (!is_option && (t->flags & OPT_STOP)) break;
        if (!is_option) return stop(e, OPT_E_POSITIONAL, i, arg, NULL, NULL);
        size_t n = 0;
        const opt *o = find(t->opts, arg, &n);
        int eq = o && arg[1] == '-' && arg[2 + n] == '=';
        int wants = o && o->kind != OPT_FLAG && o->kind != OPT_HELP;
        if (o && eq && (!wants || !(t->flags & OPT_EQUALS))) o = NULL;
        if (!o) {
            if ((t->flags & OPT_UNKNOWN_NEEDS_VALUE) && i + 1 >= argc)
                return stop(e, OPT_E_NO_VALUE, i, arg, NULL, NULL);
            return stop(e, OPT_E_UNKNOWN, i, arg, NULL, NULL);
        }
        if (o->kind == OPT_HELP) {
            stop(e, OPT_HELP_REQUESTED, i++, arg, o, NULL);
            break;
        }
        if (o->kind == OPT_FLAG) {
            *(int *)o->dest = o->lo != 0 ? (int)o->lo : 1;
            continue;
        }
        const char *value = eq ? arg + 3 + n : i + 1 < argc ? argv[++i] : NULL;
        if (!value) return stop(e, OPT_E_NO_VALUE, i, arg, o, NULL);
        if (take(o, value, e->why, sizeof e->why) != 0)
            return stop(e, OPT_E_BAD_VALUE, eq ? i : i - 1, arg, o, value);
    }
    if (first_positional) *first_positional = i;
    return e->status;
}

/* "  " + the entry's column text, padded to col, then its help lines. */
static void usage_row(const opt *o, int col, FILE *f)
{
    int w;
    if (o->usage) w = fprintf(f, "  %s", o->usage);
    else if (o->metavar) w = fprintf(f, "  --%s %s", o->name, o->metavar);
    else w = fprintf(f, "  --%s", o->name);
    fprintf(f, "%*s", w < col ? col - w : 2, "");
    for (const char *p = o->help; *p; p++) {
        fputc(*p, f);
        if (*p == '\n' && p[1]) fprintf(f, "%*s", col, "");
    }
    if (!*o->help || o->help[strlen(o->help) - 1] != '\n') fputc('\n', f);
}

opt opt_entry(const char *name, opt_kind kind, void *dest, opt_fn fn, const char *metavar,
              const char *help)
{
    opt o = OPT_END;
    o.name = name;
    o.kind = kind;
    o.dest = dest;
    o.fn = fn;
    o.metavar = metavar;
    o.help = help;
    return o;
}

void opt_usage(const opt_table *t, FILE *f)
{
    if (t->head) fputs(t->head, f);
    for (const opt *o = t->opts; o->name; o++) {
        if (!o->help) continue;
        if (t->col > 0) usage_row(o, t->col, f);
        else fputs(o->help, f);
    }
    if (t->tail) fputs(t->tail, f);
}
