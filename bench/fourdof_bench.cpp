// fourdof_bench.cpp - four-axis robots (SCARA, delta): mdq_refine_solve_4dof against an
// independent pose-level maximum-likelihood solve (Eigen Gauss-Newton with the same component
// fixed) and OpenCV's five calibrateHandEye methods, on simulated cells: both setups, the
// rotation axis at base z and tilted 12 deg, 10 / 20 / 30 stations.
//
//   mdq-fourdof-bench [--quick] [--trials N] [--seed S] [--out FILE.md]
//
// Each trial: stations turning only about the axis (tool angle +-90 deg, x/y +-150 mm, z
// +-50 mm, delta +-20 mm), exact robot poses, camera poses C_i = X^-1 E_i Y (eye-to-hand) or
// X^-1 E_i^-1 Y (eye-in-hand) times exp(noise), noise N(0, 0.001 rad) and N(0, 0.2 mm) per
// axis in the camera frame. mdq: --fix-axis at the true X component along the axis (eye-to-hand
// a, base frame; eye-in-hand the tool axis R_ee^T a, ee frame), and (eye-in-hand) --touch at
// 0.3 mm noise. The reference: Gauss-Newton on the absolute-pose residuals (Log(R_p^T R_m),
// R_p^T (t_m - t_p)) / sigma with X's along-axis translation removed from the parameters
// (11 parameters, numeric Jacobian), started at the truth. OpenCV has no gauge: its error is
// given in full and in the observable part (X's translation error perpendicular to the axis).
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

extern "C" {
#include "mdq.h"
}
#include "bench_pose.h"
#include "ocv_handeye.h"

using Eigen::AngleAxisd;
using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Quaterniond;
using Eigen::Vector3d;
using Eigen::VectorXd;

static const double PI = 3.14159265358979323846, DEG = PI / 180.0;
static const double SIG_R = 0.001, SIG_T = 0.2, SIG_TOUCH = 0.3;

static Matrix3d Exp(const Vector3d &w)
{
    double a = w.norm();
    return a < 1e-300 ? Matrix3d::Identity() : AngleAxisd(a, w / a).toRotationMatrix();
}
static Vector3d Log(const Matrix3d &R)
{
    AngleAxisd aa(R);
    return aa.angle() * aa.axis();
}
static double rot_err_deg(const Matrix3d &A, const Matrix3d &B)
{
    return AngleAxisd(A.transpose() * B).angle() / DEG;
}

struct Cell {
    mdq_setup setup;
    int delta;
    double tilt_deg;
    int n;
};

struct Data {
    mdq_setup setup;
    std::vector<Isometry3d> E, C;
    Isometry3d X, Y;
    Vector3d axis; // base frame, largest component positive
    Vector3d d;    // X's unobservable direction: e2h axis (base), eih tool axis (ee frame)
    double fix_value;
};

static Isometry3d look_at(const Vector3d &C, const Vector3d &P)
{
    Vector3d z = (P - C).normalized(), x = z.cross(Vector3d::UnitZ()).normalized();
    Matrix3d R;
    R.col(0) = x;
    R.col(1) = z.cross(x);
    R.col(2) = z;
    return make(R, C);
}

static Data make_data(const Cell &c, std::mt19937_64 &g)
{
    std::normal_distribution<double> N01(0, 1);
    std::uniform_real_distribution<double> U(-1, 1);
    Data d;
    d.setup = c.setup;
    double up = c.delta ? -1 : 1, zspan = c.delta ? 20 : 50;
    Matrix3d down = AngleAxisd(PI, Vector3d::UnitX()).toRotationMatrix();
    Isometry3d tilt = make(AngleAxisd(c.tilt_deg * DEG, Vector3d::UnitX()).toRotationMatrix(),
                           Vector3d::Zero());
    Vector3d P(450, 300, c.delta ? -800 : 200);
    Isometry3d X0, Y0;
    if (c.setup == MDQ_EYE_TO_HAND) {
        X0 = look_at(P + Vector3d(-150, 60, up * 750), P);
        Matrix3d Ry = AngleAxisd(25 * DEG, Vector3d(0.15, -0.1, 1).normalized()).toRotationMatrix();
        Y0 = make(c.delta ? Matrix3d(Ry * down) : Ry, Vector3d(20, -35, c.delta ? 40 : 60));
        d.X = tilt * X0;
        d.Y = Y0;
    } else {
        X0 = make(AngleAxisd(10 * DEG, Vector3d(0.1, 0.05, 1).normalized()).toRotationMatrix(),
                  Vector3d(30, 10, 80));
        Y0 = make(down * AngleAxisd(20 * DEG, Vector3d::UnitZ()).toRotationMatrix(),
                  Vector3d(350, 250, c.delta ? -1500 : 0));
        d.X = X0;
        d.Y = tilt * Y0;
        P.z() = c.delta ? -800 : 600;
    }
    for (int i = 0; i < c.n; i++) {
        Matrix3d R = AngleAxisd(U(g) * 90 * DEG, Vector3d::UnitZ()).toRotationMatrix() * down;
        Vector3d p = P + Vector3d(U(g) * 150, U(g) * 150, U(g) * zspan);
        if (c.setup == MDQ_EYE_TO_HAND) p -= R * Y0.translation(); // the board near P
        Isometry3d E = tilt * make(R, p);
        Isometry3d Ct = c.setup == MDQ_EYE_TO_HAND ? Isometry3d(d.X.inverse() * E * d.Y)
                                                   : Isometry3d(d.X.inverse() * E.inverse() * d.Y);
        Vector3d nr(N01(g), N01(g), N01(g)), nt(N01(g), N01(g), N01(g));
        Isometry3d Cm = make(Ct.linear() * Exp(SIG_R * nr), Ct.translation() + Ct.linear() * (SIG_T * nt));
        d.E.push_back(E);
        d.C.push_back(Cm);
    }
    d.axis = tilt.linear() * Vector3d::UnitZ();
    int big = 0;
    for (int k = 1; k < 3; k++)
        if (std::fabs(d.axis[k]) > std::fabs(d.axis[big])) big = k;
    if (d.axis[big] < 0) d.axis = -d.axis;
    d.d = c.setup == MDQ_EYE_TO_HAND ? d.axis : Vector3d(d.E[0].linear().transpose() * d.axis);
    d.fix_value = d.d.dot(d.X.translation());
    return d;
}

// ---------------------------------------------------------------- the reference ----
// Parameters: X's rotation (3, right), X's translation in the plane perpendicular to d (2),
// Y's rotation (3, right), Y's translation (3). Residuals 6 per sample, whitened.
struct Ref {
    const Data *d;
    Matrix3d B; // columns 0, 1: the plane perpendicular to d
    Isometry3d X0, Y0;
    void pose(const VectorXd &p, Isometry3d &X, Isometry3d &Y) const
    {
        X = make(X0.linear() * Exp(p.segment<3>(0)),
                 X0.translation() + B.col(0) * p[3] + B.col(1) * p[4]);
        Y = make(Y0.linear() * Exp(p.segment<3>(5)), Y0.translation() + p.segment<3>(8));
    }
    VectorXd residual(const VectorXd &p) const
    {
        Isometry3d X, Y;
        pose(p, X, Y);
        VectorXd r(6 * d->E.size());
        for (size_t i = 0; i < d->E.size(); i++) {
            Isometry3d Cp = d->setup == MDQ_EYE_TO_HAND ? Isometry3d(X.inverse() * d->E[i] * Y)
                                                        : Isometry3d(X.inverse() * d->E[i].inverse() * Y);
            r.segment<3>(6 * i) = Log(Cp.linear().transpose() * d->C[i].linear()) / SIG_R;
            r.segment<3>(6 * i + 3) =
                Cp.linear().transpose() * (d->C[i].translation() - Cp.translation()) / SIG_T;
        }
        return r;
    }
};

static Isometry3d reference(const Data &d, double *chi2_per_dof)
{
    Ref f;
    f.d = &d;
    Vector3d a = d.d.normalized(), e = std::fabs(a.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
    f.B.col(0) = a.cross(e).normalized();
    f.B.col(1) = a.cross(f.B.col(0));
    f.B.col(2) = a;
    f.X0 = d.X; // the truth: its along-d component is the fixed value
    f.Y0 = d.Y;
    VectorXd p = VectorXd::Zero(11);
    for (int it = 0; it < 30; it++) {
        VectorXd r = f.residual(p);
        MatrixXd J(r.size(), 11);
        for (int k = 0; k < 11; k++) {
            VectorXd q = p;
            q[k] += 1e-6;
            VectorXd rp = f.residual(q);
            q[k] -= 2e-6;
            J.col(k) = (rp - f.residual(q)) / 2e-6;
        }
        VectorXd step = (J.transpose() * J).ldlt().solve(-J.transpose() * r);
        p += step;
        if (step.norm() < 1e-10) break;
        // rebase so that the rotation updates stay small
        Isometry3d X, Y;
        f.pose(p, X, Y);
        f.X0 = X;
        f.Y0 = Y;
        p.setZero();
    }
    Isometry3d X, Y;
    f.pose(p, X, Y);
    *chi2_per_dof = f.residual(p).squaredNorm() / (6.0 * d.E.size() - 11.0);
    return X;
}

// ---------------------------------------------------------------- mdq and OpenCV ----
static std::vector<mdq_refine_sample> g_store(64);
static std::vector<mdq_refine_detail> g_detail(64);

static mdq_status run_mdq(const Data &d, const mdq_refine_gauge &gauge, mdq_refine_result &r)
{
    mdq_refine_buffer b;
    mdq_refine_init(&b, d.setup, g_store.data(), (int32_t)g_store.size());
    double e[8], c[8];
    for (size_t i = 0; i < d.E.size(); i++) {
        to_dq(d.E[i], e);
        to_dq(d.C[i], c);
        mdq_refine_add(&b, e, c);
    }
    memset(&r, 0, sizeof r);
    return mdq_refine_solve_4dof(&b, nullptr, &gauge, &r, g_detail.data());
}


// ---------------------------------------------------------------- statistics ----
struct Acc {
    double s = 0;
    int n = 0, fail = 0;
    void add(double v)
    {
        if (std::isfinite(v)) s += v * v, n++;
        else fail++;
    }
    double rms() const { return n ? std::sqrt(s / n) : NAN; }
};

struct Row {
    Cell c;
    Acc mdq_r, mdq_t, ref_r, ref_t, z_r, z_t;          // --fix-axis
    Acc tch_r, tch_t, tz_r, tz_t, tch_along;           // --touch (eye-in-hand)
    Acc cv_r[5], cv_obs[5], cv_full[5];
    int mdq_fail = 0, touch_fail = 0, trials = 0;
    double chi2 = 0; // the reference's chi-square per dof, summed over trials
    const char *mdq_why = "";
};

static void trial(Row &w, std::mt19937_64 &g)
{
    Data d = make_data(w.c, g);
    Vector3d a = d.d.normalized();
    auto perp = [&](const Vector3d &e) { return (e - a * a.dot(e)).norm(); };
    double chi2 = 0;
    Isometry3d R = reference(d, &chi2);
    w.chi2 += chi2;
    w.trials++;
    w.ref_r.add(rot_err_deg(R.linear(), d.X.linear()));
    w.ref_t.add((R.translation() - d.X.translation()).norm());
    mdq_refine_gauge gauge = {MDQ_REFINE_FIX_X_AXIS, d.fix_value, {0, 0, 0}, 0};
    mdq_refine_result r;
    mdq_status s = run_mdq(d, gauge, r);
    if (s == MDQ_OK) {
        Isometry3d X = from_dq(r.X);
        double er = rot_err_deg(X.linear(), d.X.linear()), et = (X.translation() - d.X.translation()).norm();
        w.mdq_r.add(er);
        w.mdq_t.add(et);
        w.z_r.add(er * DEG / r.sigma_rotation_rad);
        w.z_t.add(et / r.sigma_translation);
    } else {
        w.mdq_fail++;
        w.mdq_why = mdq_status_name(s);
    }
    if (d.setup == MDQ_EYE_IN_HAND) {
        std::normal_distribution<double> N01(0, 1);
        mdq_refine_gauge tg = {MDQ_REFINE_FIX_TOUCH, 0, {0, 0, 0}, SIG_TOUCH};
        for (int k = 0; k < 3; k++) tg.touch[k] = d.Y.translation()[k] + SIG_TOUCH * N01(g);
        if (run_mdq(d, tg, r) == MDQ_OK) {
            Isometry3d X = from_dq(r.X);
            Vector3d e = X.translation() - d.X.translation();
            double er = rot_err_deg(X.linear(), d.X.linear());
            w.tch_r.add(er);
            w.tch_t.add(e.norm());
            w.tz_r.add(er * DEG / r.sigma_rotation_rad);
            w.tz_t.add(e.norm() / r.sigma_translation);
            w.tch_along.add(a.dot(e));
        } else {
            w.touch_fail++;
        }
    }
    OcvHandEyeIn in = ocv_handeye_inputs(d.E, d.C, d.setup == MDQ_EYE_TO_HAND);
    for (int k = 0; k < OCV_HANDEYE_METHODS; k++) {
        Isometry3d X;
        if (!ocv_handeye(in, k, X)) {
            w.cv_r[k].add(NAN);
            w.cv_obs[k].add(NAN);
            w.cv_full[k].add(NAN);
            continue;
        }
        Vector3d e = X.translation() - d.X.translation();
        w.cv_r[k].add(rot_err_deg(X.linear(), d.X.linear()));
        w.cv_obs[k].add(perp(e));
        w.cv_full[k].add(e.norm());
    }
}

// ---------------------------------------------------------------- output ----
static std::string f2(double a, double b, const char *fmt = "%.3g / %.3g")
{
    char s[64];
    snprintf(s, sizeof s, fmt, a, b);
    return s;
}

static void row_md(FILE *f, const Row &w)
{
    fprintf(f, "| %s | %s | %g | %d | ", w.c.delta ? "delta" : "SCARA",
            w.c.setup == MDQ_EYE_TO_HAND ? "eye-to-hand" : "eye-in-hand", w.c.tilt_deg, w.c.n);
    if (w.mdq_r.n)
        fprintf(f, "%s | %s | %s | %s | ", f2(w.mdq_r.rms(), w.mdq_t.rms(), "%.4f / %.4f").c_str(),
                f2(w.ref_r.rms(), w.ref_t.rms(), "%.4f / %.4f").c_str(),
                f2(w.mdq_r.rms() / w.ref_r.rms(), w.mdq_t.rms() / w.ref_t.rms(), "%.3f / %.3f").c_str(),
                f2(w.z_r.rms(), w.z_t.rms(), "%.2f / %.2f").c_str());
    else
        fprintf(f, "failed (%s) | %s | - | - | ", w.mdq_why,
                f2(w.ref_r.rms(), w.ref_t.rms(), "%.4f / %.4f").c_str());
    if (w.c.setup == MDQ_EYE_TO_HAND) fprintf(f, "- | ");
    else if (w.tch_t.n)
        fprintf(f, "%.4f / %.3f, %.2f / %.2f, %.3f | ", w.tch_r.rms(), w.tch_t.rms(), w.tz_r.rms(),
                w.tz_t.rms(), w.tch_along.rms());
    else fprintf(f, "failed | ");
    for (int k = 0; k < 5; k++) {
        if (w.cv_r[k].n) fprintf(f, "%.3g, %.3g / %.3g", w.cv_r[k].rms(), w.cv_obs[k].rms(), w.cv_full[k].rms());
        else fprintf(f, "failed");
        if (w.cv_r[k].fail) fprintf(f, " (%d failed)", w.cv_r[k].fail);
        fprintf(f, k < 4 ? " | " : " |\n");
    }
}

struct Goals {
    double ratio_max = 0, z_lo = 1e9, z_hi = 0, tz_lo = 1e9, tz_hi = 0, along_lo = 1e9, along_hi = 0;
    int rows = 0, failed = 0;
};

static void goals_of(const std::vector<Row> &rows, Goals &g)
{
    for (const Row &w : rows) {
        g.rows++;
        if (!w.mdq_r.n || w.mdq_fail) {
            g.failed++;
            continue;
        }
        g.ratio_max = std::fmax(g.ratio_max, std::fmax(w.mdq_r.rms() / w.ref_r.rms(), w.mdq_t.rms() / w.ref_t.rms()));
        for (double z : {w.z_r.rms(), w.z_t.rms()}) g.z_lo = std::fmin(g.z_lo, z), g.z_hi = std::fmax(g.z_hi, z);
        if (w.c.setup != MDQ_EYE_IN_HAND || !w.tch_t.n) continue;
        for (double z : {w.tz_r.rms(), w.tz_t.rms()}) g.tz_lo = std::fmin(g.tz_lo, z), g.tz_hi = std::fmax(g.tz_hi, z);
        g.along_lo = std::fmin(g.along_lo, w.tch_along.rms());
        g.along_hi = std::fmax(g.along_hi, w.tch_along.rms());
    }
}

static void write_md(FILE *f, const std::vector<Row> &rows, int trials, unsigned long long seed,
                     const char *cmd)
{
    Goals g;
    goals_of(rows, g);
    double c2 = 0, c2lo = 1e9, c2hi = 0;
    for (const Row &w : rows) {
        double m = w.chi2 / w.trials;
        c2 += m / rows.size();
        c2lo = std::fmin(c2lo, m);
        c2hi = std::fmax(c2hi, m);
    }
    bool ok_all = g.failed == 0;
    auto met = [&](bool b) { return ok_all && b ? "met" : "NOT met"; };
    fprintf(f, "\n## Four-axis robots: SCARA and delta cells (bench/fourdof_bench.cpp)\n\n");
    fprintf(f, "`%s` (%d trials per cell, seed %llu). Simulated cells whose robot rotations all "
               "share one axis (tool angle +-90 deg, x/y +-150 mm, z +-50 mm, delta +-20 mm), the "
               "axis at base z or tilted 12 deg; exact robot poses, camera poses with N(0, %g rad) "
               "and N(0, %g mm) per axis. mdq = `mdq_refine_solve_4dof` with X's along-axis "
               "translation fixed at its true value (`--fix-axis X=`, sigma 0); ML reference = an "
               "independent Eigen Gauss-Newton on the absolute-pose residuals with that component "
               "removed from the parameters. `--touch` (eye-in-hand): Y's origin touched with "
               "N(0, %g mm) per axis, `--touch-sigma-mm %g`. OpenCV's `calibrateHandEye` has no "
               "gauge: rotation error, then translation error in the observable part "
               "(perpendicular to the axis) / in full. Errors: RMS over trials, deg / mm. The "
               "reference's chi-square per dof at its minimum: mean %.3f over the cells "
               "(%.3f-%.3f), as a maximum-likelihood fit under the true noise should be.\n\n",
            cmd, trials, seed, SIG_R, SIG_T, SIG_TOUCH, SIG_TOUCH, c2, c2lo, c2hi);
    fprintf(f, "| goal | measured | |\n|---|---|---|\n");
    if (g.failed == g.rows) {
        fprintf(f, "| every goal below | no mdq result: mdq_refine_solve_4dof failed in all %d "
                   "cells (%s) | NOT met |\n\n",
                g.rows, rows.empty() ? "" : rows[0].mdq_why);
        goto table;
    }
    fprintf(f, "| mdq's RMS error of X within 1.10x of the ML reference (--fix-axis at the truth) | "
               "max ratio %.3f over %d cells (%d failed) | %s |\n",
            g.ratio_max, g.rows, g.failed, met(g.ratio_max <= 1.10));
    fprintf(f, "| RMS(error / sigma) in 0.7-1.4 (--fix-axis) | %.2f-%.2f | %s |\n", g.z_lo, g.z_hi,
            met(g.z_lo >= 0.7 && g.z_hi <= 1.4));
    fprintf(f, "| --touch at %g mm: RMS(error / sigma) in 0.7-1.4 | %.2f-%.2f | %s |\n", SIG_TOUCH,
            g.tz_lo, g.tz_hi, met(g.tz_lo >= 0.7 && g.tz_hi <= 1.4));
    fprintf(f, "| --touch: X's along-axis error at the touch's level (0.5-1.5x of %g mm) | "
               "RMS %.3f-%.3f mm | %s |\n\n",
            SIG_TOUCH, g.along_lo, g.along_hi,
            met(g.along_lo >= 0.5 * SIG_TOUCH && g.along_hi <= 1.5 * SIG_TOUCH));
table:
    fprintf(f, "| robot | setup | tilt deg | N | mdq --fix-axis deg / mm | ML reference deg / mm | "
               "ratio | RMS(e/sigma) rot / trans | --touch deg / mm, RMS(e/sigma), along-axis mm |");
    for (int k = 0; k < 5; k++) fprintf(f, " OpenCV %s deg, obs / full mm |", ocv_handeye_name[k]);
    fprintf(f, "\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const Row &w : rows) row_md(f, w);
}

int main(int argc, char **argv)
{
    int trials = 100;
    unsigned long long seed = 1;
    const char *out = nullptr;
    std::string cmd = "build/bin/mdq-fourdof-bench";
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--quick")) trials = 20;
        else if (!strcmp(argv[i], "--trials") && i + 1 < argc) trials = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--seed") && i + 1 < argc) seed = strtoull(argv[++i], nullptr, 10);
        else if (!strcmp(argv[i], "--out") && i + 1 < argc) out = argv[++i];
        else {
            fprintf(stderr, "usage: mdq-fourdof-bench [--quick] [--trials N] [--seed S] [--out FILE.md]\n");
            return 2;
        }
        if (strcmp(argv[i], "--out") && strcmp(argv[i - 1], "--out")) cmd += std::string(" ") + argv[i];
    }
    if (trials < 1) {
        fprintf(stderr, "mdq-fourdof-bench: --trials: at least 1\n");
        return 2;
    }
    std::vector<Row> rows;
    for (int delta = 0; delta < 2; delta++)
        for (mdq_setup s : {MDQ_EYE_TO_HAND, MDQ_EYE_IN_HAND})
            for (double tilt : {0.0, 12.0})
                for (int n : {10, 20, 30}) {
                    Row w;
                    w.c = {s, delta, tilt, n};
                    std::mt19937_64 g(seed * 1000003ULL + rows.size());
                    for (int t = 0; t < trials; t++) trial(w, g);
                    rows.push_back(w);
                }
    FILE *f = out ? fopen(out, "w") : stdout;
    if (!f) {
        fprintf(stderr, "mdq-fourdof-bench: %s: cannot write\n", out);
        return 1;
    }
    write_md(f, rows, trials, seed, cmd.c_str());
    if (out && fclose(f) != 0) return 1;
    return 0;
}
