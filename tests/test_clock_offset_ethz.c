/* test_clock_offset_ethz.c - mdqd's clock-offset estimate on real, unsynchronised streams.
 *
 * Data: ethz_robot_arm_real (shared/data/README.md): hand in base (~50 Hz) and the target
 * seen by the IR camera (~30 Hz), eye-in-hand, CSV t,x,y,z,qx,qy,qz,qw (metres, scalar last).
 * Estimate robot time = camera time + offset by correlating angular-speed profiles
 * (mdqd_estimate_clock_offset), pair every camera pose with the hand pose interpolated at
 * its (shifted) time, calibrate with libmdq (eye-in-hand) with and without the offset, and
 * require the residual with the estimated offset to be lower than with none.
 *   usage: test_clock_offset_ethz DATA_DIR
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pairing.h"

#define MAXN 20000

typedef struct {
    int n;
    int64_t t[MAXN];
    double q[MAXN][4];
    double x[MAXN][8];
} stream;

static int load(const char *path, stream *s)
{
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    char line[512];
    s->n = 0;
    while (fgets(line, sizeof line, f) && s->n < MAXN) {
        double t, x, y, z, qx, qy, qz, qw;
        if (sscanf(line, "%lf , %lf , %lf , %lf , %lf , %lf , %lf , %lf", &t, &x, &y, &z, &qx,
                   &qy, &qz, &qw) != 8)
            continue;
        double q[4] = {qw, qx, qy, qz}, tr[3] = {x * 1000, y * 1000, z * 1000};
        if (mdq_q_normalize(q, q) != MDQ_OK || mdq_dq_from_qt(q, tr, s->x[s->n]) != MDQ_OK) continue;
        s->t[s->n] = (int64_t)llround(t * 1e6);
        if (s->n > 0 && s->t[s->n] <= s->t[s->n - 1]) continue;
        memcpy(s->q[s->n], q, sizeof q);
        s->n++;
    }
    fclose(f);
    return s->n > 10 ? 0 : -1;
}

static int robot_at(const stream *r, int64_t t, double dq[8])
{
    int lo = 0, hi = r->n;
    while (lo < hi) {
        int m = (lo + hi) / 2;
        if (r->t[m] < t) lo = m + 1;
        else hi = m;
    }
    if (lo == 0 || lo == r->n) return -1;
    int64_t a = r->t[lo - 1], b = r->t[lo];
    if (b - a > 100000) return -1;
    if (mdq_pair_interp(r->x[lo - 1], r->x[lo], (double)(t - a) / (double)(b - a), dq) != MDQ_OK)
        memcpy(dq, r->x[lo - 1], 8 * sizeof(double));
    return 0;
}

/* residual of an eye-in-hand calibration with camera poses shifted by offset */
static int calibrate(const stream *r, const stream *c, int invert_cam, int64_t offset,
                     mdq_he_result *res)
{
    static mdq_he_state st;
    mdq_he_init(&st, MDQ_EYE_IN_HAND);
    int n = 0;
    for (int i = 0; i < c->n; i += 3) {
        double ee[8], cam[8];
        if (robot_at(r, c->t[i] + offset, ee) != 0) continue;
        if (invert_cam) mdq_dq_inv(c->x[i], cam);
        else memcpy(cam, c->x[i], sizeof cam);
        if (mdq_he_add_sample(&st, ee, cam) == MDQ_OK) n++;
    }
    return mdq_he_solve(&st, NULL, res) == MDQ_OK ? n : -1;
}

static stream robot, cam;

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: test_clock_offset_ethz DATA_DIR\n");
        return 2;
    }
    char p1[1024], p2[1024];
    snprintf(p1, sizeof p1, "%s/robot_arm_complete_bag_color_and_ir_base_link_sr300_hinge.csv", argv[1]);
    snprintf(p2, sizeof p2, "%s/robot_arm_complete_bag_color_and_ir_target_ir.csv", argv[1]);
    if (load(p1, &robot) != 0 || load(p2, &cam) != 0) {
        fprintf(stderr, "test_clock_offset_ethz: cannot read %s or %s\n", p1, p2);
        return 1;
    }
    int64_t off;
    double corr;
    int64_t t0 = robot.t[0] < cam.t[0] ? robot.t[0] : cam.t[0];
    int64_t t1 = robot.t[robot.n - 1] > cam.t[cam.n - 1] ? robot.t[robot.n - 1] : cam.t[cam.n - 1];
    long need = 0;
    double *scratch = NULL;
    if (mdq_pair_clock_scratch_len(t1 - t0, 2000000, 5000, &need) == MDQ_OK)
        scratch = malloc((size_t)need * sizeof *scratch);
    if (!scratch ||
        mdqd_estimate_clock_offset(robot.t, (const double(*)[4])robot.q, robot.n, cam.t,
                                   (const double(*)[4])cam.q, cam.n, 2000000, 5000, scratch,
                                   need, &off, &corr) != 0) {
        free(scratch);
        fprintf(stderr, "test_clock_offset_ethz: no offset estimate\n");
        return 1;
    }
    free(scratch);
    printf("%d hand poses, %d camera poses; estimated offset robot = camera %+.1f ms "
           "(correlation %.3f)\n", robot.n, cam.n, off / 1000.0, corr);
    /* direction of the camera poses: the one that closes the eye-in-hand chain better */
    mdq_he_result r0[2], r1[2];
    int n0[2], n1[2];
    for (int inv = 0; inv < 2; inv++) {
        n0[inv] = calibrate(&robot, &cam, inv, 0, &r0[inv]);
        n1[inv] = calibrate(&robot, &cam, inv, off, &r1[inv]);
    }
    int inv = (n1[1] > 0 && (n1[0] < 0 || r1[1].residual < r1[0].residual)) ? 1 : 0;
    if (n0[inv] < 0 || n1[inv] < 0) {
        fprintf(stderr, "test_clock_offset_ethz: calibration failed\n");
        return 1;
    }
    printf("camera poses used as %s\n", inv ? "T_target_cam (inverted)" : "T_cam_target");
    printf("offset 0:        %d samples, residual %.4f (rotation %.5f rad, translation %.3f mm)\n",
           n0[inv], r0[inv].residual, r0[inv].residual_rotation_rad, r0[inv].residual_translation);
    printf("offset %+.1f ms: %d samples, residual %.4f (rotation %.5f rad, translation %.3f mm)\n",
           off / 1000.0, n1[inv], r1[inv].residual, r1[inv].residual_rotation_rad,
           r1[inv].residual_translation);
    if (!(r1[inv].residual < r0[inv].residual)) {
        fprintf(stderr, "test_clock_offset_ethz: residual with the offset is not lower\n");
        return 1;
    }
    /* and the estimate sits at (near) the residual's minimum over offsets */
    double best = HUGE_VAL;
    int64_t best_off = 0;
    for (int64_t o = off - 100000; o <= off + 100000; o += 10000) {
        mdq_he_result r;
        if (calibrate(&robot, &cam, inv, o, &r) > 0 && r.residual < best) {
            best = r.residual;
            best_off = o;
        }
    }
    printf("residual scan +-100 ms around the estimate: minimum at %+.1f ms\n", best_off / 1000.0);
    return 0;
}
