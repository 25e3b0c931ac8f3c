// scale_bench.cpp - the camera scale (lib/refine.h "camera scale", drivers/result/judge_scale.h)
// on simulated misprinted boards: every camera translation is t_true / p for a board printed
// at p (97-103 %). Cells as in the accuracy grid (X, Y random with translations U[-300, 300]
// mm, stations = a base pose times rotations U[0, spread] and translations U[-400, 400] mm,
// camera noise C <- C Exp(n_r), t + n_t). Per cell, over trials:
//   - mdq --scale estimate (mdq_refine_solve_scale): RMS error of X against an independent
//     pose-level maximum-likelihood solve that KNOWS the true scale and noise (Eigen LM,
//     numeric Jacobian, started at the truth); goal ratio <= 1.10, with its bootstrap error;
//   - the Cramer-Rao bound of that ratio: X's translation covariance from the Fisher
//     information of the same pose-level model at the truth, s free (Schur complement of s)
//     against s known, over fresh geometries of the cell (--bound-draws G, default 400): what
//     no estimator that does not know p can beat; and the same LM with s free (mdq vs it);
//   - honesty: RMS (s - p) / sigma_s and RMS |err_t| / sigma_t in 0.7-1.4, the share of
//     trials with |s - p| <= sigma_s (68 %);
//   - the judge's --scale check (res_judge_run): weak (on the scale) on >= 95 % of the 98.5 %
//     prints at N >= 15, on <= 1 % of the correct prints (p = 1);
//   - the cost of the free scale at N = 20 (solve vs solve_scale vs the check's judge).
// --recheck T2: every cell over 1.10 (and every 15th cell) again with T2 fresh trials; the
// goals use those numbers. Writes a markdown section (--out FILE, else stdout). --trials T
// (default 40), --seed S (the grid's first seed).
#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

extern "C" {
#include "judge.h"
#include "mdq.h"
}

namespace
{

using Eigen::Matrix3d;
using Eigen::Vector3d;

struct Rng {
    uint64_t s;
    double u() // [0, 1)
    {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        return (double)(s >> 11) / 9007199254740992.0;
    }
    double g()
    {
        double a = u() + 1e-300, b = u();
        return std::sqrt(-2.0 * std::log(a)) * std::cos(2.0 * M_PI * b);
    }
    Vector3d axis()
    {
        Vector3d a;
        do a = Vector3d(2 * u() - 1, 2 * u() - 1, 2 * u() - 1);
        while (a.norm() < 0.1 || a.norm() > 1.0);
        return a.normalized();
    }
};

struct Pose {
    Matrix3d R = Matrix3d::Identity();
    Vector3d t = Vector3d::Zero();
    Pose operator*(const Pose &b) const
    {
        return {R * b.R, R * b.t + t};
    }
    Pose inv() const
    {
        return {R.transpose(), -(R.transpose() * t)};
    }
};

Pose rand_pose(Rng &r, double max_angle, double max_t)
{
    Vector3d t(max_t * (2 * r.u() - 1), max_t * (2 * r.u() - 1), max_t * (2 * r.u() - 1));
    Vector3d a = r.axis();
    return {Eigen::AngleAxisd(max_angle * r.u(), a).toRotationMatrix(), t};
}

Matrix3d expm(const Vector3d &w)
{
    double th = w.norm();
    return th < 1e-15 ? Matrix3d::Identity() : Eigen::AngleAxisd(th, w / th).toRotationMatrix();
}

Vector3d logm(const Matrix3d &R)
{
    Eigen::AngleAxisd aa(R);
    return aa.angle() * aa.axis();
}

void to_dq(const Pose &p, double x[8])
{
    Eigen::Quaterniond q(p.R);
    double qq[4] = {q.w(), q.x(), q.y(), q.z()}, t[3] = {p.t[0], p.t[1], p.t[2]};
    mdq_dq_from_qt(qq, t, x);
}

Pose from_dq(const double x[8])
{
    double q[4], t[3];
    mdq_dq_rotation(x, q);
    mdq_dq_translation(x, t);
    Pose p;
    p.R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
    p.t = Vector3d(t[0], t[1], t[2]);
    return p;
}

struct Sample {
    Pose A, C; // A = E (eye-in-hand) or E^-1; C = T_cam_target as measured
};

// The pose-level residual of sample i at (x, y, sc): r = (log(R_D) / sr, t_D / st) with
// D = y^-1 A x C and the camera translation read as sc t_C. At the truth (sc = p) r is exactly
// N(0, I) for the bench's noise (C <- C Exp(n_r), t + n_t, then / p), so J^T J of r is the
// Fisher information.
void pose_resid(const std::vector<Sample> &S, const Pose &x, const Pose &y, double sc, double sr,
                double st, Eigen::VectorXd &r)
{
    const int n = (int)S.size();
    r.resize(6 * n);
    for (int i = 0; i < n; i++) {
        Pose C = S[i].C;
        C.t *= sc;
        Pose D = y.inv() * S[i].A * x * C;
        r.segment<3>(6 * i) = logm(D.R) / sr;
        r.segment<3>(6 * i + 3) = D.t / st;
    }
}

// Parameters: X (rotation, translation), Y (rotation, translation), both on the right
// (R <- R Exp(d_r), t <- t + R d_t), then s.
Pose step_pose(const Pose &p, const Eigen::VectorXd &d, int o)
{
    Pose q = p;
    q.R = p.R * expm(d.segment<3>(o));
    q.t = p.t + p.R * d.segment<3>(o + 3);
    return q;
}

// The independent reference: ML of X, Y with the camera translations read as s t_C (s the
// true print), weights the true noise; LM with a numeric Jacobian from the truth.
// free = 1: s is a 13th parameter (the bound any free-scale estimator pays), started at s.
void ml_reference(const std::vector<Sample> &S, double &s, double sr, double st, Pose &X, Pose &Y,
                  int free = 0)
{
    const int n = (int)S.size(), m = 6 * n, np = free ? 13 : 12;
    Eigen::VectorXd r, r2, d(np);
    pose_resid(S, X, Y, s, sr, st, r);
    double f = r.squaredNorm(), lambda = 1e-4;
    for (int it = 0; it < 100; it++) {
        Eigen::MatrixXd J(m, np);
        for (int k = 0; k < np; k++) {
            Eigen::VectorXd e = Eigen::VectorXd::Zero(np);
            double h = k == 12 ? 1e-7 : k % 6 < 3 ? 1e-7 : 1e-5;
            e[k] = h;
            pose_resid(S, step_pose(X, e, 0), step_pose(Y, e, 6), free ? s + e[np - 1] : s, sr, st,
                       r2);
            J.col(k) = (r2 - r) / h;
        }
        Eigen::MatrixXd H = J.transpose() * J;
        Eigen::VectorXd g = J.transpose() * r;
        bool moved = false;
        for (int tries = 0; tries < 10 && !moved; tries++) {
            Eigen::MatrixXd A = H;
            A.diagonal() *= 1.0 + lambda;
            d = -A.ldlt().solve(g);
            Pose Xn = step_pose(X, d, 0), Yn = step_pose(Y, d, 6);
            double sn = free ? s + d[np - 1] : s;
            pose_resid(S, Xn, Yn, sn, sr, st, r2);
            double fn = r2.squaredNorm();
            if (fn < f) {
                moved = true;
                double gain = (f - fn) / f;
                X = Xn;
                Y = Yn;
                s = sn;
                r = r2;
                f = fn;
                lambda = std::max(lambda * 0.1, 1e-12);
                if (gain < 1e-12) it = 100;
            } else {
                lambda *= 10.0;
            }
        }
        if (!moved) break;
    }
}

// The Cramer-Rao bound at the truth: S0 = the noise-free samples (camera translations / p),
// X, Y true, s = p. J by central differences, F = J^T J (13 x 13). tk, tf = trace of X's
// translation covariance (mm^2) with s known (F's 12 x 12 block inverted) and with s free
// (F inverted: the Schur complement of s); vs = s's variance with s free.
struct Bound {
    double tk, tf, vs;
};

Bound crb(const std::vector<Sample> &S0, const Pose &X, const Pose &Y, double p, double sr,
          double st)
{
    const int m = 6 * (int)S0.size();
    Eigen::MatrixXd J(m, 13);
    Eigen::VectorXd rp, rm;
    for (int k = 0; k < 13; k++) {
        Eigen::VectorXd e = Eigen::VectorXd::Zero(13);
        double h = k == 12 ? 1e-6 * p : k % 6 < 3 ? 1e-6 : 1e-4;
        e[k] = h;
        pose_resid(S0, step_pose(X, e, 0), step_pose(Y, e, 6), p + e[12], sr, st, rp);
        e[k] = -h;
        pose_resid(S0, step_pose(X, e, 0), step_pose(Y, e, 6), p + e[12], sr, st, rm);
        J.col(k) = (rp - rm) / (2.0 * h);
    }
    Eigen::MatrixXd F = J.transpose() * J;
    Eigen::MatrixXd Ck = F.topLeftCorner(12, 12).inverse(), Cf = F.inverse();
    return {Ck.block<3, 3>(3, 3).trace(), Cf.block<3, 3>(3, 3).trace(), Cf(12, 12)};
}

double rot_err(const Pose &a, const Pose &b)
{
    return logm(a.R.transpose() * b.R).norm();
}

struct Cell {
    mdq_setup setup;
    int n;
    double p, sr, st, spread;
};

// One trial's numbers (errors of X squared: rad^2, mm^2).
struct Trial {
    double est_r2, est_t2, ml_r2, ml_t2, mlf_t2, fix_t2;
    Bound b;               // the CRB at this trial's truth
    double zs, zt2, sig_s; // (s - p) / sigma_s, (|err_t| / sigma_t)^2, mdq's sigma_s
    int weak_scale;        // the judge's --scale check called it weak on the scale
};

struct CellRun {
    std::vector<Trial> t;
    int fail = 0;
};

// One trial's truth and stations; S = as measured, S0 = noise-free (both with t / p).
struct Scene {
    Pose X, Y;
    std::vector<Sample> S, S0;
    std::vector<Pose> E;
};

void draw_scene(const Cell &c, Rng &rng, Scene &sc)
{
    sc.X = rand_pose(rng, M_PI, 300.0);
    sc.Y = rand_pose(rng, M_PI, 300.0);
    Pose E0 = rand_pose(rng, M_PI, 500.0);
    sc.S.resize(c.n);
    sc.S0.resize(c.n);
    sc.E.resize(c.n);
    for (int i = 0; i < c.n; i++) {
        Pose E = E0 * rand_pose(rng, c.spread, 400.0);
        Pose A = c.setup == MDQ_EYE_IN_HAND ? E : E.inv();
        Pose C = sc.X.inv() * A.inv() * sc.Y, C0 = C; // Y = A X C
        Vector3d w(c.sr * rng.g(), c.sr * rng.g(), c.sr * rng.g());
        C.R = C.R * expm(w);
        C.t += Vector3d(c.st * rng.g(), c.st * rng.g(), c.st * rng.g());
        C.t /= c.p; // the misprint
        C0.t /= c.p;
        sc.S[i] = {A, C};
        sc.S0[i] = {A, C0};
        sc.E[i] = E;
    }
}

void run_cell(const Cell &c, int trials, uint64_t seed, CellRun &out)
{
    Rng rng{seed};
    std::vector<mdq_refine_sample> store(c.n);
    std::vector<mdq_refine_detail> det(c.n);
    res_judgement *j = (res_judgement *)std::malloc(sizeof *j);
    Scene sn;
    for (int k = 0; k < trials; k++) {
        draw_scene(c, rng, sn);
        const Pose &X = sn.X, &Y = sn.Y;
        mdq_refine_buffer buf;
        mdq_he_state hs;
        mdq_refine_init(&buf, c.setup, store.data(), c.n);
        mdq_he_init(&hs, c.setup);
        for (int i = 0; i < c.n; i++) {
            double e[8], cq[8];
            to_dq(sn.E[i], e);
            to_dq(sn.S[i].C, cq);
            mdq_refine_add(&buf, e, cq);
            mdq_he_add_sample(&hs, e, cq);
        }
        mdq_refine_result res, fix;
        mdq_refine_scale_result sc;
        if (mdq_refine_solve_scale(&buf, nullptr, &res, det.data(), &sc) != MDQ_OK ||
            !res.sigma_valid || mdq_refine_solve(&buf, nullptr, &fix, det.data()) != MDQ_OK) {
            out.fail++;
            continue;
        }
        Pose Xe = from_dq(res.X), Xf = from_dq(fix.X), Xm = X, Ym = Y, Xmf = X, Ymf = Y;
        double p = c.p, pf = c.p;
        ml_reference(sn.S, p, c.sr, c.st, Xm, Ym);
        ml_reference(sn.S, pf, c.sr, c.st, Xmf, Ymf, 1);
        Trial t;
        t.est_r2 = std::pow(rot_err(Xe, X), 2);
        t.est_t2 = (Xe.t - X.t).squaredNorm();
        t.ml_r2 = std::pow(rot_err(Xm, X), 2);
        t.ml_t2 = (Xm.t - X.t).squaredNorm();
        t.mlf_t2 = (Xmf.t - X.t).squaredNorm();
        t.fix_t2 = (Xf.t - X.t).squaredNorm();
        t.b = crb(sn.S0, X, Y, c.p, c.sr, c.st);
        t.zs = (res.camera_scale - c.p) / res.camera_scale_sigma;
        t.zt2 = t.est_t2 / (res.sigma_translation * res.sigma_translation);
        t.sig_s = res.camera_scale_sigma;
        // the judge's default check, the one path mdq-calibrate and mdqd take
        res_judge_options o;
        res_judge_options_default(&o);
        o.setup = c.setup;
        t.weak_scale = j && res_judge_run(&o, &hs, &buf, det.data(), j) == 0 &&
                       j->status == RES_JUDGE_WEAK &&
                       std::strncmp(j->message, "camera translations", 19) == 0;
        out.t.push_back(t);
    }
    std::free(j);
}

// The cell's bound over its geometry distribution: sqrt(sum tf / sum tk) over `draws` fresh
// truths and stations (no solve: the CRB only). Also s's RMS bound sigma (*sig_s).
double expected_bound(const Cell &c, int draws, uint64_t seed, double *sig_s)
{
    Rng rng{seed};
    Scene sn;
    double tk = 0, tf = 0, vs = 0;
    for (int k = 0; k < draws; k++) {
        draw_scene(c, rng, sn);
        Bound b = crb(sn.S0, sn.X, sn.Y, c.p, c.sr, c.st);
        tk += b.tk;
        tf += b.tf;
        vs += b.vs;
    }
    *sig_s = std::sqrt(vs / draws);
    return std::sqrt(tf / tk);
}

// sqrt(sum a / sum b) over the trials idx (all when idx is empty).
double ratio(const std::vector<Trial> &t, double Trial::*a, double Trial::*b,
             const std::vector<int> &idx = {})
{
    double sa = 0, sb = 0;
    if (idx.empty())
        for (const Trial &x : t) sa += x.*a, sb += x.*b;
    else
        for (int i : idx) sa += t[i].*a, sb += t[i].*b;
    return std::sqrt(sa / sb);
}

// Bootstrap standard error of ratio(t, a, b): 400 resamples of the trials with replacement.
double ratio_se(const std::vector<Trial> &t, double Trial::*a, double Trial::*b)
{
    Rng rng{0xB007ull + t.size()};
    const int B = 400, n = (int)t.size();
    std::vector<int> idx(n);
    double m = 0, m2 = 0;
    for (int k = 0; k < B; k++) {
        for (int i = 0; i < n; i++) idx[i] = std::min(n - 1, (int)(rng.u() * n));
        double r = ratio(t, a, b, idx);
        m += r;
        m2 += r * r;
    }
    m /= B;
    return std::sqrt(std::max(0.0, m2 / B - m * m));
}

// A cell's summary.
struct Sum {
    int m;
    double r, r_se, rf, rf_se, bound, ml_eff, qs, qt, in1, in2, weak, sig_ratio;
};

Sum summarize(const CellRun &cr)
{
    const std::vector<Trial> &t = cr.t;
    Sum s{};
    s.m = (int)t.size();
    if (s.m < 2) return s;
    double tk = 0, tf = 0, ml = 0, qs = 0, qt = 0, in1 = 0, in2 = 0, wk = 0, ss = 0, sb = 0;
    for (const Trial &x : t) {
        tk += x.b.tk;
        tf += x.b.tf;
        ml += x.ml_t2;
        qs += x.zs * x.zs;
        qt += x.zt2;
        in1 += std::fabs(x.zs) <= 1.0;
        in2 += std::fabs(x.zs) <= 2.0;
        wk += x.weak_scale;
        ss += x.sig_s * x.sig_s;
        sb += x.b.vs;
    }
    s.r = ratio(t, &Trial::est_t2, &Trial::ml_t2);
    s.r_se = ratio_se(t, &Trial::est_t2, &Trial::ml_t2);
    s.rf = ratio(t, &Trial::est_t2, &Trial::mlf_t2);
    s.rf_se = ratio_se(t, &Trial::est_t2, &Trial::mlf_t2);
    s.bound = std::sqrt(tf / tk);
    s.ml_eff = std::sqrt(ml / tk);
    s.qs = std::sqrt(qs / s.m);
    s.qt = std::sqrt(qt / s.m);
    s.in1 = in1 / s.m;
    s.in2 = in2 / s.m;
    s.weak = wk / s.m;
    s.sig_ratio = std::sqrt(ss / sb);
    return s;
}

double rms(const std::vector<Trial> &t, double Trial::*a)
{
    double v = 0;
    for (const Trial &x : t) v += x.*a;
    return std::sqrt(v / std::max<size_t>(t.size(), 1));
}

double now_us()
{
    return std::chrono::duration<double, std::micro>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

// Median time (us) of the solve, the free-scale solve and the judge's check at N = 20.
void cost(FILE *f)
{
    Rng rng{0xC0FFEEull};
    const int n = 20, reps = 41;
    std::vector<mdq_refine_sample> store(n);
    std::vector<mdq_refine_detail> det(n);
    mdq_refine_buffer buf;
    mdq_he_state hs;
    mdq_refine_init(&buf, MDQ_EYE_TO_HAND, store.data(), n);
    mdq_he_init(&hs, MDQ_EYE_TO_HAND);
    Pose X = rand_pose(rng, M_PI, 300.0), Y = rand_pose(rng, M_PI, 300.0),
         E0 = rand_pose(rng, M_PI, 500.0);
    for (int i = 0; i < n; i++) {
        Pose E = E0 * rand_pose(rng, 1.0, 400.0), C = X.inv() * E * Y;
        C.R = C.R * expm(Vector3d(0.005 * rng.g(), 0.005 * rng.g(), 0.005 * rng.g()));
        C.t += Vector3d(0.5 * rng.g(), 0.5 * rng.g(), 0.5 * rng.g());
        double e[8], cq[8];
        to_dq(E, e);
        to_dq(C, cq);
        mdq_refine_add(&buf, e, cq);
        mdq_he_add_sample(&hs, e, cq);
    }
    std::vector<double> t[4];
    mdq_refine_result res;
    mdq_refine_scale_result sc;
    res_judgement *j = (res_judgement *)std::malloc(sizeof *j);
    for (int r = 0; r < reps; r++) {
        double t0 = now_us();
        mdq_refine_solve(&buf, nullptr, &res, det.data());
        double t1 = now_us();
        mdq_refine_scale(&buf, nullptr, &res, det.data(), &sc);
        double t2 = now_us();
        mdq_refine_solve_scale(&buf, nullptr, &res, det.data(), &sc);
        double t3 = now_us();
        res_judge_options o;
        res_judge_options_default(&o);
        o.scale = r % 2 ? RES_JUDGE_SCALE_CHECK : RES_JUDGE_SCALE_FIXED;
        res_judge_run(&o, &hs, &buf, det.data(), j);
        double t4 = now_us();
        t[0].push_back(t1 - t0);
        t[1].push_back(t2 - t1);
        t[2].push_back(t3 - t2);
        t[3].push_back((r % 2 ? 1 : -1) * (t4 - t3));
    }
    std::free(j);
    auto med = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        return v[v.size() / 2];
    };
    std::vector<double> chk, fixd;
    for (double v : t[3]) (v > 0 ? chk : fixd).push_back(std::fabs(v));
    std::fprintf(f,
                 "Cost at N = 20 (eye-to-hand, 0.005 rad / 0.5 mm, a correct print; median of %d): "
                 "`mdq_refine_solve` %.0f us, `mdq_refine_scale` (the check's one step) %.0f us, "
                 "`mdq_refine_solve_scale` %.0f us (%.1fx the solve); the judge with `--scale "
                 "check` %.0f us vs `fixed` %.0f us (+%.0f %%).\n\n",
                 reps, med(t[0]), med(t[1]), med(t[2]), med(t[2]) / med(t[0]), med(chk), med(fixd),
                 100.0 * (med(chk) / med(fixd) - 1.0));
}


const char *setup_name(mdq_setup s)
{
    return s == MDQ_EYE_IN_HAND ? "eye-in-hand" : "eye-to-hand";
}

std::string cell_name(const Cell &c)
{
    char b[96];
    std::snprintf(b, sizeof b, "%s, %.1f %%, N = %d, %g rad / %g mm", setup_name(c.setup),
                  100.0 * c.p, c.n, c.sr, c.st);
    return b;
}

struct Opts {
    int trials = 40, recheck = 0, draws = 400;
    uint64_t seed = 0x9E3779B97F4A7C15ull;
    const char *out = nullptr;
};

// A whole decimal integer in [lo, 1e7] (else -1).
long int_arg(const char *v, long lo)
{
    char *end = nullptr;
    long x = std::strtol(v, &end, 10);
    return end != v && *end == '\0' && x >= lo && x <= 10000000 ? x : -1;
}

int parse(int argc, char **argv, Opts &o)
{
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : nullptr;
        if (!v) return -1;
        if (!std::strcmp(a, "--trials")) o.trials = (int)int_arg(v, 2);
        else if (!std::strcmp(a, "--recheck")) o.recheck = (int)int_arg(v, 0);
        else if (!std::strcmp(a, "--bound-draws")) o.draws = (int)int_arg(v, 1);
        else if (!std::strcmp(a, "--seed")) o.seed = std::strtoull(v, nullptr, 0);
        else if (!std::strcmp(a, "--out")) o.out = v;
        else return -1;
        i++;
    }
    return o.trials >= 2 && o.recheck >= 0 && o.draws >= 1 ? 0 : -2;
}

} // namespace

int main(int argc, char **argv)
{
    Opts op;
    int pr = parse(argc, argv, op);
    if (pr == -1) {
        std::fprintf(stderr, "usage: mdq-scale-bench [--trials T] [--recheck T2] "
                             "[--bound-draws G] [--seed S] [--out FILE]\n");
        return 2;
    }
    if (pr == -2) {
        std::fprintf(stderr, "mdq-scale-bench: --trials must be >= 2, --recheck >= 0, "
                             "--bound-draws >= 1\n");
        return 2;
    }
    FILE *f = op.out ? std::fopen(op.out, "w") : stdout;
    if (!f) {
        std::fprintf(stderr, "mdq-scale-bench: cannot write %s\n", op.out);
        return 1;
    }
    const double prints[] = {0.97, 0.985, 1.0, 1.015, 1.03};
    const int ns[] = {10, 15, 20, 50};
    const double noise[][2] = {{0.001, 0.1}, {0.005, 0.5}, {0.01, 1.0}};
    const mdq_setup setups[] = {MDQ_EYE_TO_HAND, MDQ_EYE_IN_HAND};
    std::vector<Cell> cells;
    for (mdq_setup su : setups)
        for (double p : prints)
            for (int n : ns)
                for (auto &nz : noise) cells.push_back({su, n, p, nz[0], nz[1], 1.0});
    const int nc = (int)cells.size();
    std::vector<Sum> sum(nc), re(nc);
    std::vector<double> eb(nc), eb_sig(nc);
    std::vector<CellRun> runs(nc);
    long fails = 0;
    uint64_t seed = op.seed;
    for (int i = 0; i < nc; i++) {
        run_cell(cells[i], op.trials, seed += 0x1234567ull, runs[i]);
        fails += runs[i].fail;
        sum[i] = summarize(runs[i]);
        eb[i] = expected_bound(cells[i], op.draws, seed ^ 0xB0B0ull, &eb_sig[i]);
    }
    std::fprintf(f,
                 "\n## Camera scale: boards printed at 97-103 %% (build/bin/mdq-scale-bench)\n\n");
    std::fprintf(
        f,
        "Camera translations t_true / p for a print p; cells as in the accuracy grid (spread 1 "
        "rad), %d trials per cell. `est` = `--scale estimate` (`mdq_refine_solve_scale`), `ML` = "
        "an independent Eigen LM that knows p and the noise, `ML free s` = the same LM with s a "
        "13th parameter, `fixed` = s = 1. Errors of X: RMS rotation (mrad) / translation (mm). "
        "`est/ML` = RMS translation error of `est` over `ML`'s, +- its bootstrap standard error "
        "over the cell's trials. `bound` = the Cramer-Rao bound of that ratio, sqrt(sum tr "
        "C_free / sum tr C_known) of X's translation from the Fisher information of the "
        "pose-level model at the truth (s free: its Schur complement), over %d fresh geometries "
        "of the cell: no estimator that does not know p has a smaller expected ratio. `q_s`, "
        "`q_t` = RMS (s - p)/sigma_s, |err_t|/sigma_t of `est`; `in 1 sigma` = share of trials "
        "with |s - p| <= sigma_s (68 %% for an honest sigma). `weak` = share of trials the "
        "judge's default `--scale check` calls weak on the scale.\n\n",
        op.trials, op.draws);
    std::fprintf(f, "| setup | p | N | noise (rad / mm) | est | ML | est/ML (t) | bound | "
                    "est/ML free s (t) | fixed (t) | q_s | q_t | in 1 sigma | weak |\n"
                    "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (int i = 0; i < nc; i++) {
        const Cell &c = cells[i];
        const Sum &s = sum[i];
        if (s.m < 2) continue;
        const std::vector<Trial> &t = runs[i].t;
        std::fprintf(f,
                     "| %s | %.3f | %d | %g / %g | %.3g / %.3g | %.3g / %.3g | %.3f +- %.3f | %.3f "
                     "| %.3f | %.3g | %.2f | %.2f | %.0f %% | %.0f %% |\n",
                     setup_name(c.setup), c.p, c.n, c.sr, c.st, 1e3 * rms(t, &Trial::est_r2),
                     rms(t, &Trial::est_t2), 1e3 * rms(t, &Trial::ml_r2), rms(t, &Trial::ml_t2),
                     s.r, s.r_se, eb[i], s.rf, rms(t, &Trial::fix_t2), s.qs, s.qt, 100.0 * s.in1,
                     100.0 * s.weak);
    }
    std::fprintf(f, "\nFailed trials (no solve or no error bars): %ld.\n\n", fails);
    // the noise of a cell's ratio at this trial count
    std::vector<double> ses;
    for (const Sum &s : sum) ses.push_back(s.r_se);
    std::sort(ses.begin(), ses.end());
    std::fprintf(f,
                 "Noise of `est/ML` at %d trials: bootstrap standard error median %.3f, largest "
                 "%.3f; the largest ratio of %d cells is biased upwards by this noise.\n\n",
                 op.trials, ses[ses.size() / 2], ses.back(), nc);
    // cells over 1.10 (and every 15th cell) again with more, fresh trials
    std::vector<int> rc;
    for (int i = 0; i < nc; i++)
        if (op.recheck >= 2 && (sum[i].r > 1.10 || i % 15 == 7)) rc.push_back(i);
    double dev = 0; // largest |est/ML - bound (trials)| / se among the re-measured cells
    if (!rc.empty()) {
        std::fprintf(f,
                     "Re-measured with %d fresh trials (another seed): every cell over 1.10 above "
                     "and every 15th cell. `bound (trials)` = the bound on these trials' own "
                     "geometries, `bound` = the grid's (%d geometries); `ML / CRB` = RMS error "
                     "of `ML` over sqrt(mean tr C_known) (1 = the ML reaches the bound); "
                     "`sigma_s / CRB` = RMS of mdq's sigma_s over the bound's.\n\n"
                     "| cell | at %d | est/ML (t) | bound (trials) | bound | est/ML free s (t) | "
                     "ML / CRB | q_s | q_t | in 1 / 2 sigma | sigma_s / CRB |\n"
                     "|---|---|---|---|---|---|---|---|---|---|---|\n",
                     op.recheck, op.draws, op.trials);
        for (int i : rc) {
            CellRun cr;
            run_cell(cells[i], op.recheck, seed += 0x1234567ull, cr);
            fails += cr.fail;
            re[i] = summarize(cr);
            const Sum &s = re[i];
            if (s.m < 2) continue;
            dev = std::max(dev, std::fabs(s.r - s.bound) / std::max(s.r_se, 1e-9));
            std::fprintf(f,
                         "| %s | %.3f | %.3f +- %.3f | %.3f | %.3f | %.3f +- %.3f | %.3f | %.2f | "
                         "%.2f | %.0f / %.0f %% | %.3f |\n",
                         cell_name(cells[i]).c_str(), sum[i].r, s.r, s.r_se, s.bound, eb[i], s.rf,
                         s.rf_se, s.ml_eff, s.qs, s.qt, 100.0 * s.in1, 100.0 * s.in2, s.sig_ratio);
        }
        std::fprintf(
            f, "\nFailed re-measured trials are counted in the line above: %ld in all.\n\n", fails);
    }
    cost(f);
    // goals: a re-measured cell counts with its re-measured numbers
    int wr = 0, wb = 0, wf = 0, over = 0;
    double q_lo = 9, q_hi = 0, min_weak985 = 1, in1 = 0, in2 = 0, nall = 0, c_lo = 1, c_hi = 0;
    long weak1 = 0, n1 = 0;
    auto fin = [&](int i) -> const Sum & { return re[i].m >= 2 ? re[i] : sum[i]; };
    for (int i = 0; i < nc; i++) {
        const Sum &s = fin(i);
        if (s.m < 2) continue;
        over += sum[i].r > 1.10;
        if (s.r > fin(wr).r) wr = i;
        if (s.rf > fin(wf).rf) wf = i;
        if (eb[i] > eb[wb]) wb = i;
        q_lo = std::min({q_lo, s.qs, s.qt});
        q_hi = std::max({q_hi, s.qs, s.qt});
        c_lo = std::min(c_lo, s.in1);
        c_hi = std::max(c_hi, s.in1);
        in1 += s.in1 * s.m;
        in2 += s.in2 * s.m;
        nall += s.m;
        if (cells[i].p == 0.985 && cells[i].n >= 15) min_weak985 = std::min(min_weak985, s.weak);
        if (cells[i].p == 1.0) {
            weak1 += std::lround(s.weak * s.m);
            n1 += s.m;
        }
    }
    const Sum &W = fin(wr), &F = fin(wf);
    std::fprintf(f,
                 "| goal | measured | status |\n|---|---|---|\n"
                 "| `--scale estimate` RMS error of X <= 1.10x the ML that knows the scale | "
                 "worst %.3f +- %.3f (%s, %d trials; its bound %.3f); %d of %d cells over 1.10 "
                 "at %d trials%s; the bound (no free-scale estimator does better): worst %.3f "
                 "(%s); mdq against the ML with the scale free: worst %.3f +- %.3f | %s |\n",
                 W.r, W.r_se, cell_name(cells[wr]).c_str(), W.m, eb[wr], over, nc, op.trials,
                 rc.empty() ? "" : ", each re-measured", eb[wb], cell_name(cells[wb]).c_str(), F.rf,
                 F.rf_se, W.r <= 1.10 ? "met" : "**NOT met**");
    // an RMS over T trials of an honest z has noise 1/sqrt(2T); a share has sqrt(p(1-p)/T)
    std::fprintf(
        f,
        "| sigma honest: RMS (s - p)/sigma_s and |err_t|/sigma_t in 0.7-1.4 | %.2f-%.2f "
        "(noise of one cell's RMS at %d trials: +-%.2f) | %s |\n"
        "| camera_scale within its sigma of the truth (an honest sigma: 68.3 %% of "
        "trials, +-5 %%; 95.4 %% within 2 sigma) | %.1f %% / %.1f %% of %.0f trials (+-%.1f %%); "
        "cells %.0f-%.0f %% (+-%.0f %% at %d trials) | %s |\n"
        "| check: weak on >= 95 %% of the 98.5 %% prints at N >= 15 | least %.0f %% | %s |\n"
        "| check: weak on <= 1 %% of correct prints | %.2f %% (%ld of %ld trials) | "
        "%s |\n",
        q_lo, q_hi, op.trials, 1.0 / std::sqrt(2.0 * op.trials),
        q_lo >= 0.7 && q_hi <= 1.4 ? "met" : "**NOT met**", 100.0 * in1 / nall, 100.0 * in2 / nall,
        nall, 100.0 * std::sqrt(0.683 * 0.317 / nall), 100.0 * c_lo, 100.0 * c_hi,
        100.0 * std::sqrt(0.683 * 0.317 / op.trials), op.trials,
        std::fabs(in1 / nall - 0.683) <= 0.05 ? "met" : "**NOT met**", 100.0 * min_weak985,
        min_weak985 >= 0.95 ? "met" : "**NOT met**", 100.0 * weak1 / std::max(n1, 1L), weak1, n1,
        weak1 <= 0.01 * n1 ? "met" : "**NOT met**");
    int nb = 0; // cells whose bound exceeds 1.10: no estimator meets the goal there
    for (int i = 0; i < nc; i++) nb += eb[i] > 1.10;
    std::fprintf(f,
                 "\nReading the goals: at %d trials a cell's `est/ML` carries a standard error of "
                 "%.3f (median; largest %.3f), so among %d cells some can land over 1.10 by "
                 "noise alone (%d here). What the free scale costs is the bound: the Cramer-Rao "
                 "bound of the ratio (the Fisher information at the truth with s free against s "
                 "known), at most %.3f (%s). ",
                 op.trials, ses[ses.size() / 2], ses.back(), nc, over, eb[wb],
                 cell_name(cells[wb]).c_str());
    if (nb)
        std::fprintf(f,
                     "It exceeds 1.10 in %d cells: no estimator that does not know the "
                     "print meets the goal there. ",
                     nb);
    else std::fprintf(f, "It is under 1.10 in every cell: the goal is reachable. ");
    // mdq at the bound: z = (est/ML - bound) / se over the grid is N(0, 1)
    double zm = 0, z2 = 0;
    for (int i = 0; i < nc; i++) {
        double z = (sum[i].r - eb[i]) / std::max(sum[i].r_se, 1e-9);
        zm += z / nc;
        z2 += z * z / nc;
    }
    std::fprintf(f,
                 "Over the grid, (est/ML - bound) / its standard error has mean %.2f and SD "
                 "%.2f (0 and 1 when mdq's expected ratio is the bound). Against the ML with the "
                 "scale free, mdq's ratio is at most %.3f +- %.3f; ",
                 zm, std::sqrt(std::max(0.0, z2 - zm * zm)), F.rf, F.rf_se);
    if (rc.empty()) std::fprintf(f, "`--recheck T2` re-measures the cells over 1.10. ");
    else
        std::fprintf(f,
                     "the %d re-measured cells (%d trials) lie within %.1f standard errors of the "
                     "bound on their own trials. ",
                     (int)rc.size(), op.recheck, dev);
    std::fprintf(f, "`--scale check` keeps X at s = 1, so a correct print costs nothing in "
                    "accuracy. The long sweep: `mdq-scale-bench --trials 400` (every cell at "
                    "+-0.01).\n");
    if (op.out) std::fclose(f);
    return 0;
}
