/* fourdof_cell.h - a simulated four-axis cell (SCARA, delta) for the CMocka tests
 * (test_refine_4dof.c, test_scale_4dof.c). Include after synth.h, with CAP defined.
 * R_ee,i = Rot(a, theta_i) R_tilt R_down (the tool pointing down, the axis a = R_tilt z tilted
 * by `tilt` rad about x), translations over the robot's work space (SCARA: +-300 mm in x, y,
 * +-150 mm in z, theta +-150 deg; delta: +-250 mm, +-30 mm, +-90 deg; xy, zf: factors on the
 * x/y and z spans), X, Y random (eye-to-hand: the camera above the cell looking down). The
 * camera translations divided by the print scale P (a board printed at P looks 1/P
 * farther; P = 1: untouched), then camera noise sr rad, st mm per axis. Also a and the tool
 * axis R_base^T a. */
#ifndef MDQ_TESTS_FOURDOF_CELL_H
#define MDQ_TESTS_FOURDOF_CELL_H

typedef enum { SCARA, DELTA } robot_kind;

typedef struct {
    double X[8], Y[8], E[CAP][8], C[CAP][8], a[3], tool[3];
} cell;

typedef struct {
    double sr, st;  /* camera noise per axis, rad / mm */
    double P;       /* print scale */
    double xy, zf;  /* factors on the x/y and z travel */
} cell_opts;

static void make_cell_opts(cell *c, mdq_setup setup, robot_kind kind, int n, double tilt,
                           cell_opts o)
{
    const double ex[3] = {1, 0, 0}, z[3] = {0, 0, 0};
    double down[8], tl[8], base[8];
    double span_xy = o.xy * (kind == SCARA ? 300.0 : 250.0);
    double span_z = o.zf * (kind == SCARA ? 150.0 : 30.0);
    double span_th = kind == SCARA ? 150.0 * M_PI / 180.0 : 0.5 * M_PI;
    rand_pose(M_PI, 300.0, c->X);
    rand_pose(M_PI, 300.0, c->Y);
    if (setup == MDQ_EYE_TO_HAND) { /* the camera above the cell, the board on the tool */
        const double tx[3] = {100.0 * srand1(), 100.0 * srand1(), 900.0};
        double q[4] = {0, 1, 0, 0}; /* looking down */
        assert_int_equal(mdq_dq_from_qt(q, tx, c->X), MDQ_OK);
    }
    pose(ex, M_PI, z, down);
    pose(ex, tilt, z, tl);
    mul(tl, down, base);
    c->a[0] = 0.0;
    c->a[1] = -sin(tilt);
    c->a[2] = cos(tilt);
    double qb[4], Rb[9];
    mdq_dq_rotation(base, qb);
    assert_int_equal(mdq_q_to_matrix(qb, Rb), MDQ_OK);
    for (int k = 0; k < 3; k++) /* R_base^T a */
        c->tool[k] = Rb[k] * c->a[0] + Rb[3 + k] * c->a[1] + Rb[6 + k] * c->a[2];
    for (int i = 0; i < n; i++) {
        double t[3] = {span_xy * srand1(), span_xy * srand1(), 400.0 + span_z * srand1()};
        double r[8], e[8];
        pose(c->a, span_th * srand1(), t, r);
        mul(r, base, e);
        memcpy(c->E[i], e, sizeof e);
        camera_of(setup, c->X, c->Y, c->E[i], c->C[i]);
        if (o.P != 1.0) {
            double q[4], tc[3];
            mdq_dq_rotation(c->C[i], q);
            mdq_dq_translation(c->C[i], tc);
            for (int k = 0; k < 3; k++) tc[k] /= o.P;
            assert_int_equal(mdq_dq_from_qt(q, tc, c->C[i]), MDQ_OK);
        }
        add_noise(c->C[i], o.sr, o.st);
    }
}

#endif
