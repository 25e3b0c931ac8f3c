/*
 * stations.h - the stations CSV of mdq-plan --out-csv, read back by mdqd (--plan, plan: in
 * the config; drivers/mdqd/guidance.c) and mdq-sim --stations (tools/mdq-sim.c). One reader,
 * so that a file one of them takes the other takes too. The writer is mdq_plan_write_csv
 * (tools/plan_cell.h); the format is documented in docs/plan.md.
 *
 * Format: a header line naming the columns, then one station per line. Columns by name:
 * robot_x, robot_y, robot_z (mm) and robot_qw, robot_qx, robot_qy, robot_qz (a unit
 * quaternion, the conventions of lib/mdq.h) are required; station (a whole number >= 1) is
 * optional (1, 2, ... by row when absent); other columns (mdq-plan's robot_rx_deg ...) are
 * ignored. Fields are trimmed of spaces and tabs, a CR before the LF is dropped, and blank
 * lines and lines starting with '#' are skipped. At most MDQ_STATIONS_LINE characters a line
 * and MDQ_STATIONS_COLS fields looked at.
 *
 * Everything is caller-owned; nothing is kept past the call. C99 over libmdq.
 */
#ifndef MDQ_STATIONS_H
#define MDQ_STATIONS_H

#ifdef __cplusplus
extern "C" {
#endif

#define MDQ_STATIONS_LINE 1024   /* longest line read */
#define MDQ_STATIONS_COLS 32     /* fields per line looked at */

typedef enum {
    MDQ_STATIONS_OK = 0,
    MDQ_STATIONS_E_OPEN,   /* the file cannot be opened (the caller says whose plan it was) */
    MDQ_STATIONS_E_FULL,   /* more than max stations; *line is the first one over (the caller
                              names its limit) */
    MDQ_STATIONS_E_BAD     /* not a stations CSV: a reason in *why, at *line (0: the whole
                              file, e.g. "no stations") */
} mdq_stations_status;

/* Read the stations CSV at path: T_robot_ee[i] (mm) and station[i] (nullable) of each row,
   i < *n <= max. On failure the arrays may be partly written and *n is 0; *line (1-based, 0
   when the reason is about the whole file) and *why (a static string) say why. line and why
   are nullable. */
mdq_stations_status mdq_stations_read_csv(const char *path, double (*T_robot_ee)[8], int *station,
                                          int max, int *n, int *line, const char **why);

#ifdef __cplusplus
}
#endif
#endif
