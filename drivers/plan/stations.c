/* stations.c - the stations CSV reader (contract: stations.h). */
#define _POSIX_C_SOURCE 200809L
#include "stations.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mdq.h"

static char *trim(char *p)
{
    while (*p == ' ' || *p == '\t') p++;
    size_t n = strlen(p);
    while (n && (p[n - 1] == ' ' || p[n - 1] == '\t' || p[n - 1] == '\r')) p[--n] = 0;
    return p;
}

static int split(char *l, char *fld[MDQ_STATIONS_COLS])
{
    int nf = 0;
    for (char *p = l; nf < MDQ_STATIONS_COLS;) {
        char *cm = strchr(p, ',');
        if (cm) *cm = 0;
        fld[nf++] = trim(p);
        if (!cm) break;
        p = cm + 1;
    }
    return nf;
}

mdq_stations_status mdq_stations_read_csv(const char *path, double (*E)[8], int *station, int max,
                                          int *count, int *line_out, const char **why_out)
{
    static const char *const want[8] = {"robot_x",  "robot_y",  "robot_z",  "robot_qw",
                                        "robot_qx", "robot_qy", "robot_qz", "station"};
    *count = 0;
    if (line_out) *line_out = 0;
    if (why_out) *why_out = NULL;
    FILE *f = fopen(path, "r");
    if (!f) return MDQ_STATIONS_E_OPEN;
    char line[MDQ_STATIONS_LINE + 2], *fld[MDQ_STATIONS_COLS];
    int col[8] = {-1, -1, -1, -1, -1, -1, -1, -1}, header = 0, ln = 0, n = 0, full = 0;
    const char *why = NULL;
    while (!why && fgets(line, sizeof line, f)) {
        ln++;
        if (!strchr(line, '\n') && !feof(f)) {
            why = "line too long";
            break;
        }
        line[strcspn(line, "\n")] = 0;
        char *l = trim(line);
        if (!*l || *l == '#') continue;
        int nf = split(l, fld);
        if (!header) {
            header = 1;
            for (int j = 0; j < nf; j++)
                for (int w = 0; w < 8; w++)
                    if (!strcmp(fld[j], want[w])) col[w] = j;
            for (int w = 0; w < 7 && !why; w++)
                if (col[w] < 0) why = "header has no robot_x..robot_qz column (mdq-plan --out-csv)";
            continue;
        }
        if (n == max) {
            full = 1;
            why = "more stations than the reader was given room for";
            break;
        }
        double v[8];
        for (int w = 0; w < 8 && !why; w++) {
            char *e;
            if (col[w] < 0) {
                v[w] = n + 1;
                continue;
            }
            if (col[w] >= nf) {
                why = "missing field";
                break;
            }
            v[w] = strtod(fld[col[w]], &e);
            if (e == fld[col[w]] || *e || !isfinite(v[w])) why = "not a number";
        }
        if (why) break;
        if (!(v[7] >= 1 && v[7] <= 1e9 && v[7] == floor(v[7]))) {
            why = "station must be a number >= 1";
            break;
        }
        if (mdq_dq_from_qt(v + 3, v, E[n]) != MDQ_OK) {
            why = "robot_qw..qz not a unit quaternion";
            break;
        }
        if (station) station[n] = (int)v[7];
        n++;
    }
    if (!why && ferror(f)) why = "read error";
    fclose(f);
    if (!why && n == 0) {
        ln = 0;
        why = header ? "no stations" : "empty (no header)";
    }
    if (why) {
        if (line_out) *line_out = ln;
        if (why_out) *why_out = why;
        return full ? MDQ_STATIONS_E_FULL : MDQ_STATIONS_E_BAD;
    }
    *count = n;
    return MDQ_STATIONS_OK;
}
