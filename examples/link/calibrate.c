/*
 * calibrate.c - the smallest program on an INSTALLED libmdq (make install / mdq-dev):
 * X = T_robot_cam (eye-to-hand) from a CSV of paired poses, as mdq-calibrate computes it
 * (the refined estimate, its default, and the paper's closed form, --method mdq).
 *
 *   cc $(pkg-config --cflags mdq) calibrate.c -o calibrate $(pkg-config --libs mdq)
 *   ./calibrate [--units m] FILE.csv
 *
 * CSV: the columns robot_x,robot_y,robot_z,robot_qw,robot_qx,robot_qy,robot_qz (T_robot_ee)
 * and cam_x,cam_y,cam_z,cam_qw,cam_qx,cam_qy,cam_qz (T_cam_target), any order, '#' comment
 * lines. Lengths are converted to mm like the tools do. Prints two lines,
 *   refined w x y z w' x' y' z'
 *   mdq     w x y z w' x' y' z'
 * (X as a unit dual quaternion, mm). Exit 1 with one line on stderr on bad input.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <mdq/mdq.h>

#define MAX_ROWS 4096
#define NCOL 14

static const char *const wanted[NCOL] = {
    "robot_x", "robot_y", "robot_z", "robot_qw", "robot_qx", "robot_qy", "robot_qz",
    "cam_x",   "cam_y",   "cam_z",   "cam_qw",   "cam_qx",   "cam_qy",   "cam_qz"};

static mdq_refine_sample storage[MAX_ROWS];  /* the refinement's buffer is the caller's */
static mdq_refine_detail detail[MAX_ROWS];

static void print_dq(const char *label, const double dq[8])
{
    printf("%s", label);
    for (int k = 0; k < 8; k++) printf(" %.17g", dq[k]);
    printf("\n");
}

int main(int argc, char **argv)
{
    double scale = 1.0;  /* input length unit -> mm */
    const char *path = NULL;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--units") == 0 && i + 1 < argc) {
            const char *u = argv[++i];
            if (strcmp(u, "m") == 0) scale = 1000.0;
            else if (strcmp(u, "mm") != 0) {
                fprintf(stderr, "calibrate: unknown --units '%s' (mm or m)\n", u);
                return 1;
            }
        } else path = argv[i];
    }
    FILE *f = path ? fopen(path, "r") : NULL;
    if (!f) {
        fprintf(stderr, "calibrate: usage: calibrate [--units m] FILE.csv (cannot open '%s')\n",
                path ? path : "");
        return 1;
    }
    mdq_he_state st;  /* caller-owned, fixed size, O(1) per sample */
    mdq_he_init(&st, MDQ_EYE_TO_HAND);
    mdq_refine_buffer buf;
    mdq_refine_init(&buf, MDQ_EYE_TO_HAND, storage, MAX_ROWS);

    char line[8192];
    int col[NCOL], have_header = 0;
    long lineno = 0;
    while (fgets(line, sizeof line, f)) {
        lineno++;
        line[strcspn(line, "\r\n")] = 0;
        if (line[0] == '#' || line[0] == 0) continue;
        char *fields[256];
        int n = 0;
        for (char *p = line; n < 256;) {
            fields[n++] = p;
            char *c = strchr(p, ',');
            if (!c) break;
            *c = 0;
            p = c + 1;
        }
        if (!have_header) {
            for (int k = 0; k < NCOL; k++) {
                col[k] = -1;
                for (int j = 0; j < n; j++)
                    if (strcmp(fields[j], wanted[k]) == 0) col[k] = j;
                if (col[k] < 0) {
                    fprintf(stderr, "calibrate: %s:%ld: no column %s\n", path, lineno, wanted[k]);
                    return 1;
                }
            }
            have_header = 1;
            continue;
        }
        double v[NCOL];
        for (int k = 0; k < NCOL; k++) {
            char *end;
            v[k] = col[k] < n ? strtod(fields[col[k]], &end) : 0.0;
            if (col[k] >= n || end == fields[col[k]] || *end) {
                fprintf(stderr, "calibrate: %s:%ld: bad %s\n", path, lineno, wanted[k]);
                return 1;
            }
        }
        double t_robot[3] = {v[0] * scale, v[1] * scale, v[2] * scale};
        double t_cam[3] = {v[7] * scale, v[8] * scale, v[9] * scale};
        double T_robot_ee[8], T_cam_target[8];
        mdq_status s = mdq_dq_from_qt(&v[3], t_robot, T_robot_ee);
        if (s == MDQ_OK) s = mdq_dq_from_qt(&v[10], t_cam, T_cam_target);
        if (s == MDQ_OK) s = mdq_he_add_sample(&st, T_robot_ee, T_cam_target);
        if (s == MDQ_OK) s = mdq_refine_add(&buf, T_robot_ee, T_cam_target);
        if (s != MDQ_OK) {
            fprintf(stderr, "calibrate: %s:%ld: %s\n", path, lineno, mdq_status_str(s));
            return 1;
        }
    }
    fclose(f);

    mdq_refine_result rr;
    mdq_status s = mdq_refine_solve(&buf, NULL, &rr, detail);  /* NULL: default options */
    if (s != MDQ_OK) {
        fprintf(stderr, "calibrate: %s: refined: %s\n", path, mdq_status_str(s));
        return 1;
    }
    mdq_he_result he;
    if ((s = mdq_he_solve(&st, NULL, &he)) != MDQ_OK) {
        fprintf(stderr, "calibrate: %s: closed form: %s\n", path, mdq_status_str(s));
        return 1;
    }
    print_dq("refined", rr.X);
    print_dq("mdq", he.dq);
    return 0;
}
