/*
 * gen_pairs - exact synthetic mdq-calibrate input with a known X and Y (test helper).
 *
 * Deliberately independent of libmdq: its own 4x4 matrix and quaternion code, so a
 * convention error in the library cannot cancel out in the tests.
 *   eye-to-hand: X = T_robot_cam, Y = T_ee_target,   T_cam_target,i = X^-1 T_robot_ee,i Y
 *   eye-in-hand: X = T_ee_cam,    Y = T_robot_target, T_cam_target,i = X^-1 T_robot_ee,i^-1 Y
 * Stations: uniformly random rotations (relative angles up to 180 degrees) plus two stations
 * 179.9 and 179.999 degrees from the first; translations uniform in [-2, 2] m per axis.
 *
 * usage: gen_pairs [--setup eye-to-hand|eye-in-hand] [--n N] [--seed S] [--units mm|m]
 *                  [--euler] [--degenerate] [--stamp] [--X qw,qx,qy,qz,x,y,z]
 *                  [--Y qw,qx,qy,qz,x,y,z]
 *   X, Y: quaternion (normalised here) and translation in mm. --euler writes
 *   robot_rx_deg..rz_deg (R = Rz*Ry*Rx) instead of robot_q*. --degenerate turns every robot
 *   rotation about the z axis only. Columns are written in a shuffled order with an extra
 *   unknown column "note". CSV on stdout.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

static uint64_t rng_state = 0x9E3779B97F4A7C15ull;

static double uniform01(void) /* splitmix64 */
{
    uint64_t z = (rng_state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (double)(z >> 11) / 9007199254740992.0;
}

/* T[16] row-major rigid transform from quaternion {w,x,y,z} (normalised) and t. */
static void pose_from_qt(const double q_in[4], const double t[3], double T[16])
{
    double n = sqrt(q_in[0] * q_in[0] + q_in[1] * q_in[1] + q_in[2] * q_in[2] + q_in[3] * q_in[3]);
    double w = q_in[0] / n, x = q_in[1] / n, y = q_in[2] / n, z = q_in[3] / n;
    double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                   2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                   2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)};
    memset(T, 0, 16 * sizeof *T);
    for (int r = 0; r < 3; r++) {
        for (int c = 0; c < 3; c++) T[4 * r + c] = R[3 * r + c];
        T[4 * r + 3] = t[r];
    }
    T[15] = 1;
}

static void mul4(const double A[16], const double B[16], double C[16])
{
    double tmp[16];
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) {
            double s = 0;
            for (int k = 0; k < 4; k++) s += A[4 * r + k] * B[4 * k + c];
            tmp[4 * r + c] = s;
        }
    memcpy(C, tmp, sizeof tmp);
}

static void inv4(const double T[16], double I[16]) /* rigid: [R' | -R't] */
{
    double tmp[16] = {0};
    for (int r = 0; r < 3; r++) {
        for (int c = 0; c < 3; c++) tmp[4 * r + c] = T[4 * c + r];
        tmp[4 * r + 3] = -(T[r] * T[3] + T[4 + r] * T[7] + T[8 + r] * T[11]);
    }
    tmp[15] = 1;
    memcpy(I, tmp, sizeof tmp);
}

/* Unit quaternion (w >= 0) of the rotation block, Shepperd's method (largest pivot). */
static void quat_of(const double T[16], double q[4])
{
    double m00 = T[0], m11 = T[5], m22 = T[10], tr = m00 + m11 + m22;
    if (tr >= m00 && tr >= m11 && tr >= m22) {
        double s = 2 * sqrt(1 + tr);
        q[0] = s / 4;
        q[1] = (T[9] - T[6]) / s;
        q[2] = (T[2] - T[8]) / s;
        q[3] = (T[4] - T[1]) / s;
    } else if (m00 >= m11 && m00 >= m22) {
        double s = 2 * sqrt(1 + m00 - m11 - m22);
        q[0] = (T[9] - T[6]) / s;
        q[1] = s / 4;
        q[2] = (T[1] + T[4]) / s;
        q[3] = (T[2] + T[8]) / s;
    } else if (m11 >= m22) {
        double s = 2 * sqrt(1 + m11 - m00 - m22);
        q[0] = (T[2] - T[8]) / s;
        q[1] = (T[1] + T[4]) / s;
        q[2] = s / 4;
        q[3] = (T[6] + T[9]) / s;
    } else {
        double s = 2 * sqrt(1 + m22 - m00 - m11);
        q[0] = (T[4] - T[1]) / s;
        q[1] = (T[2] + T[8]) / s;
        q[2] = (T[6] + T[9]) / s;
        q[3] = s / 4;
    }
    if (q[0] < 0)
        for (int k = 0; k < 4; k++) q[k] = -q[k];
}

/* Angles of R = Rz(rz) Ry(ry) Rx(rx), degrees; atan2 throughout, accurate everywhere. */
static void euler_zyx_deg(const double T[16], double e[3])
{
    e[0] = atan2(T[9], T[10]) * 180 / PI;
    e[1] = atan2(-T[8], hypot(T[9], T[10])) * 180 / PI;
    e[2] = atan2(T[4], T[0]) * 180 / PI;
}

static void random_quat(double q[4]) /* uniform on SO(3) (Shoemake) */
{
    double u1 = uniform01(), u2 = 2 * PI * uniform01(), u3 = 2 * PI * uniform01();
    double a = sqrt(1 - u1), b = sqrt(u1);
    q[0] = a * sin(u2);
    q[1] = a * cos(u2);
    q[2] = b * sin(u3);
    q[3] = b * cos(u3);
}

/* q = q0 * (a rotation of deg degrees about a random axis) */
static void turn(const double q0[4], double deg, double q[4])
{
    double ax[4], h = deg * PI / 360, r[4];
    random_quat(ax);
    double an = sqrt(ax[1] * ax[1] + ax[2] * ax[2] + ax[3] * ax[3]);
    r[0] = cos(h);
    for (int k = 1; k < 4; k++) r[k] = sin(h) * ax[k] / an;
    q[0] = q0[0] * r[0] - q0[1] * r[1] - q0[2] * r[2] - q0[3] * r[3];
    q[1] = q0[0] * r[1] + q0[1] * r[0] + q0[2] * r[3] - q0[3] * r[2];
    q[2] = q0[0] * r[2] - q0[1] * r[3] + q0[2] * r[0] + q0[3] * r[1];
    q[3] = q0[0] * r[3] + q0[1] * r[2] - q0[2] * r[1] + q0[3] * r[0];
}

static int parse7(const char *s, double v[7])
{
    char *end;
    for (int k = 0; k < 7; k++) {
        v[k] = strtod(s, &end);
        if (end == s || (k < 6 ? *end != ',' : *end != 0)) return -1;
        s = end + 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    int eye_in_hand = 0, n = 12, euler = 0, degenerate = 0, stamp = 0;
    double max_angle = 0; /* --max-angle DEG: every station within DEG/2 of the first */
    double scale = 1.0; /* mm -> output unit */
    double X7[7] = {0.3, -0.5, 0.7, 0.2, 120.5, -340.25, 987.125};
    double Y7[7] = {-0.1, 0.8, 0.3, -0.4, -55.0, 210.75, 44.5};
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--euler")) euler = 1;
        else if (!strcmp(a, "--degenerate")) degenerate = 1;
        else if (!strcmp(a, "--stamp")) stamp = 1;
        else if (v && !strcmp(a, "--setup")) eye_in_hand = !strcmp(argv[++i], "eye-in-hand");
        else if (v && !strcmp(a, "--n")) n = atoi(argv[++i]);
        else if (v && !strcmp(a, "--max-angle")) max_angle = atof(argv[++i]);
        else if (v && !strcmp(a, "--seed")) rng_state ^= strtoull(argv[++i], NULL, 10);
        else if (v && !strcmp(a, "--units")) scale = strcmp(argv[++i], "m") ? 1.0 : 1e-3;
        else if (v && !strcmp(a, "--X") && !parse7(argv[++i], X7)) continue;
        else if (v && !strcmp(a, "--Y") && !parse7(argv[++i], Y7)) continue;
        else {
            fprintf(stderr, "gen_pairs: bad argument '%s'\n", a);
            return 2;
        }
    }
    double X[16], Y[16], Xinv[16];
    pose_from_qt(X7, X7 + 4, X);
    pose_from_qt(Y7, Y7 + 4, Y);
    inv4(X, Xinv);

    printf("# gen_pairs: %s, %d stations, translations in %s%s\n",
           eye_in_hand ? "eye-in-hand" : "eye-to-hand", n, scale == 1.0 ? "mm" : "m",
           degenerate ? ", rotations about z only" : "");
    printf("cam_qz,robot_z,note,cam_x,%s,robot_x,cam_qw,cam_y,cam_qx,robot_y,cam_z,cam_qy%s\n",
           euler ? "robot_rz_deg,robot_rx_deg,robot_ry_deg"
                 : "robot_qy,robot_qw,robot_qz,robot_qx",
           stamp ? ",stamp_us" : "");
    double q0[4] = {1, 0, 0, 0};
    for (int i = 0; i < n; i++) {
        double q[4], t[3], E[16], C[16], tmp[16];
        if (degenerate) {
            double h = PI * (2 * uniform01() - 1) / 2; /* half of an angle in (-pi, pi) */
            q[0] = cos(h); q[1] = 0; q[2] = 0; q[3] = sin(h);
        } else if (max_angle > 0 && i > 0) {
            /* the first station turned by up to max_angle/2: every relative rotation is then
               under max_angle */
            turn(q0, max_angle / 2 * uniform01(), q);
        } else if (i == 1 || i == 2) {
            turn(q0, i == 1 ? 179.9 : 179.999, q); /* ~180 degrees from the first station */
        } else {
            random_quat(q);
        }
        if (i == 0) memcpy(q0, q, sizeof q0);
        for (int k = 0; k < 3; k++) t[k] = 4000 * uniform01() - 2000;
        pose_from_qt(q, t, E); /* T_robot_ee */
        if (eye_in_hand) {
            inv4(E, tmp);
            mul4(Xinv, tmp, tmp);
        } else {
            mul4(Xinv, E, tmp);
        }
        mul4(tmp, Y, C); /* T_cam_target */

        double qe[4], qc[4], e[3];
        quat_of(E, qe);
        quat_of(C, qc);
        euler_zyx_deg(E, e);
        /* same order as the header */
        printf("%.17g,%.17g,station%d,%.17g,", qc[3], E[11] * scale, i, C[3] * scale);
        if (euler) printf("%.17g,%.17g,%.17g,", e[2], e[0], e[1]);
        else printf("%.17g,%.17g,%.17g,%.17g,", qe[2], qe[0], qe[3], qe[1]);
        printf("%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", E[3] * scale, qc[0], C[7] * scale,
               qc[1], E[7] * scale, C[11] * scale, qc[2]);
        if (stamp) printf(",%lld", 1700000000000000LL + 100000LL * i);
        printf("\n");
    }
    return ferror(stdout) ? 1 : 0;
}
