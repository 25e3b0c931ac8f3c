// bench.cpp - accuracy and speed of mdq against OpenCV's calibrateHandEye and an independent
// maximum-likelihood reference (Eigen's unsupported Levenberg-Marquardt), in one run.
//
//   mdq-bench [--quick] [--out docs] [--work build/bench] [--jhu examples/jhu_pairs.csv]
//             [--calibrate build/bin/mdq-calibrate]
//   mdq-bench --speed 10,20,50 [--repeat 5]   (only the speed case: refined vs OpenCV Park)
//   mdq-bench --speed 20 --profile 10          (mdq_refine_solve alone in a loop, for perf)
//
// Writes OUT/benchmarks.md (every number measured in this run), WORK/*.dat and WORK/*.gp
// (gnuplot scripts that draw OUT/bench/*.png; bench/bench.mk runs them).
#include <Eigen/Dense>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <sys/resource.h>
#include <sys/wait.h>
#include <spawn.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>
#include <string>
#include <vector>

#include "mdq.h"
#include "bench_pose.h"
#include "ocv_handeye.h"

extern char **environ;

using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

// ----------------------------------------------------------------- utilities --

struct Rng {
    uint64_t s;
    explicit Rng(uint64_t seed) : s(seed ? seed : 1) {}
    double u() {
        s ^= s << 13; s ^= s >> 7; s ^= s << 17;
        return (double)(s >> 11) / 9007199254740992.0;
    }
    double sym() { return 2.0 * u() - 1.0; }
    double g() { double a = u() + 1e-300, b = u(); return std::sqrt(-2.0 * std::log(a)) * std::cos(2.0 * M_PI * b); }
    Vector3d axis() {
        Vector3d a;
        do { a = Vector3d(sym(), sym(), sym()); } while (a.norm() < 0.1 || a.norm() > 1.0);
        return a.normalized();
    }
};

static Matrix3d expso3(const Vector3d &w)
{
    double th = w.norm();
    if (th < 1e-300) return Matrix3d::Identity();
    return Eigen::AngleAxisd(th, w / th).toRotationMatrix();
}
static Vector3d logso3(const Matrix3d &R)
{
    Eigen::AngleAxisd aa(R);
    return aa.angle() * aa.axis();
}
static double now_s()
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
template <class F> static double time_per(F f, double min_s = 0.2, int min_reps = 1)
{
    int reps = 0;
    double t0 = now_s(), t;
    do { f(); reps++; t = now_s(); } while (t - t0 < min_s || reps < min_reps);
    return (t - t0) / reps;
}

// --------------------------------------------------------------------- data --

struct Data {
    mdq_setup setup;
    std::vector<Isometry3d> E, C;
    Isometry3d X, Y;
    double unit_mm;       // millimetres per caller unit (1 for mm, 1000 for m)
    double sr, st;        // true camera noise: rad, caller's unit (per axis)
};

static Isometry3d predicted(mdq_setup s, const Isometry3d &X, const Isometry3d &Y, const Isometry3d &E)
{
    return s == MDQ_EYE_TO_HAND ? Isometry3d(X.inverse() * E * Y) : Isometry3d(X.inverse() * E.inverse() * Y);
}

// Stations: base pose times rotations of angle U[0, spread] about random axes, translations
// U[-400, 400] mm per axis. X, Y: random rotation, translation U[-300, 300] mm per axis.
// Camera noise: C <- C (Exp(n_r), 0), t <- t + n_t, Gaussian per axis (sr rad, st_mm mm).
static Data gen(Rng &rng, mdq_setup setup, int n, double spread, double sr, double st_mm, double unit_mm)
{
    Data d;
    d.setup = setup;
    d.unit_mm = unit_mm;
    d.sr = sr;
    d.st = st_mm / unit_mm;
    double L = 1.0 / unit_mm;
    auto rpose = [&](double ang, double tr) {
        return make(expso3(rng.axis() * ang), Vector3d(rng.sym(), rng.sym(), rng.sym()) * tr * L);
    };
    d.X = rpose(M_PI * rng.u(), 300.0);
    d.Y = rpose(M_PI * rng.u(), 300.0);
    Isometry3d E0 = rpose(M_PI * rng.u(), 500.0);
    for (int i = 0; i < n; i++) {
        Isometry3d E = E0 * rpose(spread * rng.u(), 400.0);
        Isometry3d C = predicted(setup, d.X, d.Y, E);
        Vector3d nr(rng.g(), rng.g(), rng.g()), nt(rng.g(), rng.g(), rng.g());
        C = make(C.linear() * expso3(nr * sr), C.translation() + nt * d.st);
        d.E.push_back(E);
        d.C.push_back(C);
    }
    return d;
}

// ----------------------------------------------------------------- methods --

enum { M_PAPER, M_ALG1, M_REFINED, M_TSAI, M_PARK, M_HORAUD, M_ANDREFF, M_DANII, M_ML, M_COUNT };
static const char *mname[M_COUNT] = {"mdq two-stage (paper)", "mdq closed form + Alg.1",
                                     "mdq refined", "OpenCV Tsai", "OpenCV Park", "OpenCV Horaud",
                                     "OpenCV Andreff", "OpenCV Daniilidis", "ML reference (Eigen LM)"};
static const char *mshort[M_COUNT] = {"paper", "alg1", "refined", "tsai", "park", "horaud",
                                      "andreff", "daniilidis", "mlref"};
// OpenCV's five methods (bench/ocv_handeye.h); a failed one gives NaN.
static Isometry3d run_cv(const OcvHandEyeIn &in, int k)
{
    Isometry3d X;
    X.matrix().setConstant(NAN);
    ocv_handeye(in, k, X);
    return X;
}

static bool run_closed(const Data &d, int max_it, Isometry3d &X)
{
    mdq_he_state st;
    mdq_he_init(&st, d.setup);
    double e[8], c[8];
    for (size_t i = 0; i < d.E.size(); i++) {
        to_dq(d.E[i], e);
        to_dq(d.C[i], c);
        if (mdq_he_add_sample(&st, e, c) != MDQ_OK) return false;
    }
    mdq_he_options o;
    mdq_he_options_default(&o);
    o.max_iterations = max_it;
    mdq_he_result r;
    if (mdq_he_solve(&st, &o, &r) != MDQ_OK) return false;
    X = from_dq(r.dq);
    return true;
}

static thread_local std::vector<mdq_refine_sample> g_store(2000);
static thread_local std::vector<mdq_refine_detail> g_detail(2000);

static mdq_status run_refined(const Data &d, Isometry3d &X, mdq_refine_result *out = nullptr)
{
    mdq_refine_buffer b;
    mdq_refine_init(&b, d.setup, g_store.data(), (int32_t)g_store.size());
    double e[8], c[8];
    for (size_t i = 0; i < d.E.size(); i++) {
        to_dq(d.E[i], e);
        to_dq(d.C[i], c);
        mdq_refine_add(&b, e, c);
    }
    mdq_refine_result r;
    mdq_status s = mdq_refine_solve(&b, nullptr, &r, g_detail.data());
    if (s == MDQ_OK) X = from_dq(r.X);
    if (out) *out = r;
    return s;
}

// Y from X: chordal mean of Y_i (eye-to-hand E^-1 X C, eye-in-hand E X C), mean translation.
static Isometry3d y_from_x(const Data &d, const Isometry3d &X)
{
    Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
    Vector3d t = Vector3d::Zero();
    for (size_t i = 0; i < d.E.size(); i++) {
        Isometry3d A = d.setup == MDQ_EYE_TO_HAND ? d.E[i].inverse() : d.E[i];
        Isometry3d Yi = A * X * d.C[i];
        Quaterniond q(Yi.linear());
        Eigen::Vector4d v(q.w(), q.x(), q.y(), q.z());
        M += v * v.transpose();
        t += Yi.translation() / (double)d.E.size();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(M);
    Eigen::Vector4d v = es.eigenvectors().col(3);
    return make(Quaterniond(v[0], v[1], v[2], v[3]).normalized().toRotationMatrix(), t);
}

// The ML reference: the same absolute-pose cost, written independently with absolute
// rotation-vector parameters and numerical derivatives, weighted with the TRUE noise.
struct MlFunctor {
    typedef double Scalar;
    enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
    typedef Eigen::VectorXd InputType;
    typedef Eigen::VectorXd ValueType;
    typedef Eigen::MatrixXd JacobianType;
    const Data *d;
    double wr, wt;
    int inputs() const { return 12; }
    int values() const { return 6 * (int)d->E.size(); }
    static void unpack(const Eigen::VectorXd &x, Isometry3d &X, Isometry3d &Y)
    {
        X = make(expso3(x.segment<3>(0)), x.segment<3>(3));
        Y = make(expso3(x.segment<3>(6)), x.segment<3>(9));
    }
    int operator()(const Eigen::VectorXd &x, Eigen::VectorXd &f) const
    {
        Isometry3d X, Y;
        unpack(x, X, Y);
        for (size_t i = 0; i < d->E.size(); i++) {
            Isometry3d P = predicted(d->setup, X, Y, d->E[i]);
            f.segment<3>(6 * i) = wr * logso3(P.linear().transpose() * d->C[i].linear());
            f.segment<3>(6 * i + 3) = wt * (d->C[i].translation() - P.translation());
        }
        return 0;
    }
};

static double ml_from(const Data &d, const Isometry3d &X0, Isometry3d &X)
{
    MlFunctor fn;
    fn.d = &d;
    double sr = d.sr > 0 ? d.sr : 1e-3, st = d.st > 0 ? d.st : 0.1 / d.unit_mm;
    fn.wr = 1.0 / sr;
    fn.wt = 1.0 / st;
    Isometry3d Y0 = y_from_x(d, X0);
    Eigen::VectorXd x(12);
    x.segment<3>(0) = logso3(X0.linear());
    x.segment<3>(3) = X0.translation();
    x.segment<3>(6) = logso3(Y0.linear());
    x.segment<3>(9) = Y0.translation();
    Eigen::NumericalDiff<MlFunctor> nd(fn);
    Eigen::LevenbergMarquardt<Eigen::NumericalDiff<MlFunctor>> lm(nd);
    lm.parameters.ftol = 1e-15;
    lm.parameters.xtol = 1e-15;
    lm.parameters.maxfev = 4000;
    lm.minimize(x);
    Eigen::VectorXd f(fn.values());
    fn(x, f);
    Isometry3d Y;
    MlFunctor::unpack(x, X, Y);
    return f.squaredNorm();
}

// Independent starts: OpenCV Park, Daniilidis and Andreff; the lowest finite cost wins
// (Daniilidis sometimes returns NaN).
static Isometry3d run_ml(const Data &d, const OcvHandEyeIn &in)
{
    Isometry3d best = Isometry3d::Identity(), X;
    double bc = HUGE_VAL;
    for (int k : {1, 4, 3}) {
        Isometry3d X0 = run_cv(in, k);
        if (!X0.matrix().allFinite()) continue;
        double c = ml_from(d, X0, X);
        if (std::isfinite(c) && c < bc && X.matrix().allFinite()) { bc = c; best = X; }
    }
    if (!std::isfinite(bc)) best.matrix().setConstant(NAN);
    return best;
}

static void err(const Isometry3d &T, const Isometry3d &E, double unit_mm, double &er, double &et)
{
    er = Eigen::AngleAxisd(T.linear().transpose() * E.linear()).angle();
    et = (T.translation() - E.translation()).norm() * unit_mm;
}

// All methods on one data set: rotation (rad) and translation (mm) errors.
static void all_methods(const Data &d, double er[M_COUNT], double et[M_COUNT])
{
    Isometry3d X;
    OcvHandEyeIn in = ocv_handeye_inputs(d.E, d.C, d.setup == MDQ_EYE_TO_HAND);
    for (int m = 0; m < M_COUNT; m++) {
        bool ok = true;
        switch (m) {
        case M_PAPER: ok = run_closed(d, 0, X); break;
        case M_ALG1: ok = run_closed(d, 20, X); break;
        case M_REFINED: ok = run_refined(d, X) == MDQ_OK; break;
        case M_ML: X = run_ml(d, in); break;
        default: X = run_cv(in, m - M_TSAI); break;
        }
        if (ok) err(d.X, X, d.unit_mm, er[m], et[m]);
        else er[m] = et[m] = NAN;
    }
}

// ------------------------------------------------------------------ report --

static std::string fmt(const char *f, ...) __attribute__((format(printf, 1, 2)));
static std::string fmt(const char *f, ...)
{
    char b[512];
    va_list ap;
    va_start(ap, f);
    vsnprintf(b, sizeof b, f, ap);
    va_end(ap);
    return b;
}

static std::string g_load_start = "unknown";   // /proc/loadavg, read when main starts

static std::string load_average()
{
    FILE *f = fopen("/proc/loadavg", "r");
    char buf[64] = "";
    if (f) {
        if (!fgets(buf, sizeof buf, f)) buf[0] = 0;
        fclose(f);
    }
    std::string s(buf);
    size_t sp = s.find(' ');
    return sp == std::string::npos ? std::string("unknown") : s.substr(0, sp);
}

static std::string machine()
{
    std::ifstream f("/proc/cpuinfo");
    std::string line, model = "unknown CPU";
    int n = 0;
    while (std::getline(f, line)) {
        if (line.rfind("model name", 0) == 0 && model == "unknown CPU") model = line.substr(line.find(':') + 2);
        if (line.rfind("processor", 0) == 0) n++;
    }
    return fmt("%s, %d logical CPUs", model.c_str(), n);
}

struct Acc {
    double sr[M_COUNT] = {0}, st[M_COUNT] = {0};
    int n[M_COUNT] = {0}, fail[M_COUNT] = {0};
    void add(const double er[M_COUNT], const double et[M_COUNT])
    {
        for (int m = 0; m < M_COUNT; m++) {
            if (!std::isfinite(er[m]) || !std::isfinite(et[m])) { fail[m]++; continue; }
            sr[m] += er[m] * er[m];
            st[m] += et[m] * et[m];
            n[m]++;
        }
    }
    double r(int m) const { return n[m] ? std::sqrt(sr[m] / n[m]) : NAN; }
    double t(int m) const { return n[m] ? std::sqrt(st[m] / n[m]) : NAN; }
};

// `--speed N[,N..] [--repeat R]`: only the speed case (its data, its timings) at each N, R
// times, with the medians: the refined adds + solve, the solve alone and OpenCV Park, measured
// in the same run (a loaded machine: compare medians of repeats, not single numbers).
static int speed_only(const std::string &list, int reps, double profile_s)
{
    Rng r3(99);
    Data d = gen(r3, MDQ_EYE_TO_HAND, 1000, 1.0, 0.005, 0.5, 1.0);
    std::vector<double> e(8 * 1000), c(8 * 1000);
    for (int i = 0; i < 1000; i++) { to_dq(d.E[i], &e[8 * i]); to_dq(d.C[i], &c[8 * i]); }
    std::vector<int> ns;
    for (size_t p = 0; p < list.size();) {
        size_t q = list.find(',', p);
        if (q == std::string::npos) q = list.size();
        int n = atoi(list.substr(p, q - p).c_str());
        if (n < 3 || n > 1000) { fprintf(stderr, "mdq-bench: --speed: N in 3..1000\n"); return 2; }
        ns.push_back(n);
        p = q + 1;
    }
    auto median = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        size_t m = v.size();
        return m % 2 ? v[m / 2] : 0.5 * (v[m / 2 - 1] + v[m / 2]);
    };
    printf("load average %s\n", load_average().c_str());
    for (int n : ns) {
        Data dn = d;
        dn.E.resize(n);
        dn.C.resize(n);
        OcvHandEyeIn in = ocv_handeye_inputs(dn.E, dn.C, dn.setup == MDQ_EYE_TO_HAND);
        mdq_refine_buffer b;
        mdq_refine_result res;
        // wall (as the full bench) and this process's CPU time (clock(): other load slows it less)
        std::vector<double> tot, sol, park, ctot, cpark;
        auto cpu_per = [](auto f, double min_s) {
            int calls = 0;
            clock_t c0 = clock();
            double w = time_per([&] { f(); calls++; }, min_s);
            return std::make_pair(w, (double)(clock() - c0) / CLOCKS_PER_SEC / calls);
        };
        if (profile_s > 0.0) { // a loop of solves alone, for `perf record`
            mdq_refine_init(&b, MDQ_EYE_TO_HAND, g_store.data(), n);
            for (int i = 0; i < n; i++) mdq_refine_add(&b, &e[8 * i], &c[8 * i]);
            int calls = 0;
            clock_t c0 = clock();
            double t = time_per([&] { mdq_refine_solve(&b, nullptr, &res, g_detail.data()); calls++; }, profile_s);
            double cpu = (double)(clock() - c0) / CLOCKS_PER_SEC / calls;
            printf("N %d: solve %.4f ms wall, %.4f ms CPU (profile loop)\n", n, t * 1e3, cpu * 1e3);
            continue;
        }
        for (int k = 0; k < reps; k++) {
            auto t = cpu_per([&] {
                mdq_refine_init(&b, MDQ_EYE_TO_HAND, g_store.data(), n);
                for (int i = 0; i < n; i++) mdq_refine_add(&b, &e[8 * i], &c[8 * i]);
                mdq_refine_solve(&b, nullptr, &res, g_detail.data());
            }, 0.2);
            tot.push_back(t.first);
            ctot.push_back(t.second);
            sol.push_back(time_per([&] { mdq_refine_solve(&b, nullptr, &res, g_detail.data()); }));
            auto p = cpu_per([&] { run_cv(in, 1); }, 0.2);
            park.push_back(p.first);
            cpark.push_back(p.second);
            printf("N %d rep %d: refined adds+solve %.4f ms (CPU %.4f), solve %.4f ms, Park %.4f ms "
                   "(CPU %.4f), %.1fx (CPU %.1fx)\n",
                   n, k, tot.back() * 1e3, ctot.back() * 1e3, sol.back() * 1e3, park.back() * 1e3,
                   cpark.back() * 1e3, park.back() / tot.back(), cpark.back() / ctot.back());
        }
        std::vector<double> ratio, cratio;
        for (int k = 0; k < reps; k++) {
            ratio.push_back(park[k] / tot[k]);
            cratio.push_back(cpark[k] / ctot[k]);
        }
        printf("N %d median of %d: refined adds+solve %.4f ms (CPU %.4f), solve %.4f ms, Park %.4f ms "
               "(CPU %.4f); Park / refined %.1fx wall, %.1fx CPU (medians of the per-repeat ratios); "
               "iterations %d, reweights %d\n",
               n, reps, median(tot) * 1e3, median(ctot) * 1e3, median(sol) * 1e3, median(park) * 1e3,
               median(cpark) * 1e3, median(ratio), median(cratio), res.iterations, res.reweights);
    }
    return 0;
}

int main(int argc, char **argv)
{
    g_load_start = load_average();
    bool quick = false;
    std::string out = "docs", work = "build/bench", jhu = "examples/jhu_pairs.csv",
                jhu_alt = "../shared/data/jhu_camodocal_example/pairs.csv", calib, speed_list;
    int repeat = 5;
    double profile_s = 0.0;
    for (int i = 1; i < argc; i++) {
        std::string a = argv[i];
        if (a == "--quick") quick = true;
        else if (a == "--out" && i + 1 < argc) out = argv[++i];
        else if (a == "--work" && i + 1 < argc) work = argv[++i];
        else if (a == "--jhu" && i + 1 < argc) jhu = argv[++i];
        else if (a == "--calibrate" && i + 1 < argc) calib = argv[++i];
        else if (a == "--speed" && i + 1 < argc) speed_list = argv[++i];
        else if (a == "--repeat" && i + 1 < argc) repeat = std::max(1, atoi(argv[++i]));
        else if (a == "--profile" && i + 1 < argc) profile_s = atof(argv[++i]);
        else { fprintf(stderr, "usage: %s [--quick] [--out DIR] [--work DIR] [--jhu CSV] [--calibrate BIN] [--speed N,.. [--repeat R] [--profile SECONDS]]\n", argv[0]); return 2; }
    }
    if (!speed_list.empty()) return speed_only(speed_list, repeat, profile_s);
    double t_start = now_s();
    std::ostringstream md;
    time_t tt = time(nullptr);
    char date[64];
    strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S %Z", localtime(&tt));
    md << "# mdq benchmarks\n\n"
       << "Generated by `make bench` (`bench/bench.cpp`); every number below was measured in this run.\n\n"
       << "- Machine: " << machine() << " (load average at the start: " << g_load_start
       << "; other work on the machine slows the timings)\n- Date: " << date << "\n- OpenCV " << CV_VERSION
       << ", Eigen " << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION << "." << EIGEN_MINOR_VERSION
       << ", mdq " << MDQ_VERSION << (quick ? " (QUICK run: fewer trials)" : "") << "\n\n";
    md << "Methods: `mdq two-stage (paper)` = `mdq_he_solve` with `max_iterations = 0` (the paper's "
          "steps 1-2 on the O(1) all-pairs accumulator); `mdq closed form + Alg.1` = `mdq_he_solve` "
          "with `max_iterations = 20` (the O(1) closed form with Algorithm 1, which is off by default); `mdq refined` = `mdq_refine_solve` "
          "(maximum likelihood, estimated variances, outlier rejection); OpenCV 4.6 "
          "`cv::calibrateHandEye` (eye-to-hand: inverted robot poses); `ML reference` = the same "
          "absolute-pose cost written independently in the benchmark (absolute rotation-vector "
          "parameters, numerical derivatives, Eigen `unsupported/NonLinearOptimization` LM, "
          "weighted with the TRUE noise, started from OpenCV Park, Daniilidis and Andreff, lowest cost kept).\n\n"
          "Synthetic data: stations = a random base pose times rotations of angle U[0, spread] about "
          "random axes and translations U[-400, 400] mm per axis; X, Y random rotation and "
          "translation U[-300, 300] mm per axis; noise on the camera poses only: C <- C Exp(n_r), "
          "t <- t + n_t, Gaussian per axis. Errors: rotation = angle of X_true^-1 X_est (rad), "
          "translation = |t_est - t_true| in mm (metre runs converted to mm).\n\n";

    // memory: the closed form does not grow with N (in-process maxrss around 200 000 adds)
    long rss0, rss1;   // measured first, while this process is small
    {
        struct rusage ru;
        getrusage(RUSAGE_SELF, &ru);
        rss0 = ru.ru_maxrss;
        Rng r4(5);
        mdq_he_state st;
        mdq_he_init(&st, MDQ_EYE_IN_HAND);
        Data d = gen(r4, MDQ_EYE_IN_HAND, 1, 1.0, 0, 0, 1.0);
        for (int i = 0; i < 200000; i++) {
            Isometry3d E = d.E[0] * make(expso3(r4.axis() * r4.u()), Vector3d(r4.sym(), r4.sym(), r4.sym()) * 300);
            double e[8], c[8];
            to_dq(E, e);
            to_dq(predicted(MDQ_EYE_IN_HAND, d.X, d.Y, E), c);
            mdq_he_add_sample(&st, e, c);
        }
        getrusage(RUSAGE_SELF, &ru);
        rss1 = ru.ru_maxrss;
    }
    long calib_rss = -1;
    if (!calib.empty() && access(calib.c_str(), X_OK) == 0) {
        std::string csv = work + "/big200k.csv";
        FILE *f = fopen(csv.c_str(), "w");
        if (f) {
            fprintf(f, "robot_x,robot_y,robot_z,robot_qw,robot_qx,robot_qy,robot_qz,cam_x,cam_y,cam_z,cam_qw,cam_qx,cam_qy,cam_qz\n");
            Rng r5(6);
            Data d = gen(r5, MDQ_EYE_TO_HAND, 1, 1.0, 0, 0, 1.0);
            for (int i = 0; i < 200000; i++) {
                Isometry3d E = make(expso3(r5.axis() * r5.u() * 1.5), Vector3d(r5.sym(), r5.sym(), r5.sym()) * 400);
                Isometry3d C = predicted(MDQ_EYE_TO_HAND, d.X, d.Y, E);
                Quaterniond qe(E.linear()), qc(C.linear());
                fprintf(f, "%.9f,%.9f,%.9f,%.12f,%.12f,%.12f,%.12f,%.9f,%.9f,%.9f,%.12f,%.12f,%.12f,%.12f\n",
                        E.translation()[0], E.translation()[1], E.translation()[2], qe.w(), qe.x(), qe.y(), qe.z(),
                        C.translation()[0], C.translation()[1], C.translation()[2], qc.w(), qc.x(), qc.y(), qc.z());
            }
            fclose(f);
            std::string outj = work + "/big200k.json";
            const char *args[] = {calib.c_str(), "--method", "mdq", "--input", csv.c_str(), "--output",
                                  outj.c_str(), nullptr};
            pid_t pid;
            if (posix_spawn(&pid, calib.c_str(), nullptr, nullptr, (char *const *)args, environ) == 0) {
                int status;
                struct rusage ru;
                if (wait4(pid, &status, 0, &ru) == pid && WIFEXITED(status) && WEXITSTATUS(status) == 0)
                    calib_rss = ru.ru_maxrss;
            }
            unlink(csv.c_str());
        }
    }

    // ------------------------------------------------------------- grid --
    const double noise_r[5] = {0, 0.001, 0.005, 0.01, 0.02}, noise_t[5] = {0, 0.1, 0.5, 1, 2};
    const double spreads[3] = {0.3, 0.8, 1.5};
    const int Ns[4] = {5, 10, 20, 50};
    const int trials = quick ? 6 : 25;
    struct Point { int setup, unit, noise, spread, n; Acc a; };
    std::vector<Point> grid;
    for (int s = 0; s < 2; s++)
        for (int u = 0; u < 2; u++)
            for (int k = 0; k < 5; k++)
                for (int sp = 0; sp < 3; sp++)
                    for (int ni = 0; ni < 4; ni++) grid.push_back(Point{s, u, k, sp, Ns[ni], Acc()});
    {   // two worker threads over the points (the speed section below runs alone)
        auto work_on = [&](int w) {
            for (size_t i = w; i < grid.size(); i += 2) {
                Point &p = grid[i];
                Rng rng(1000003ull * (i + 1));
                // small N: more trials, so every point's RMS rests on >= 500 station errors
                int nt = p.n >= 20 ? trials : trials * 20 / p.n;
                for (int t = 0; t < nt; t++) {
                    Data d = gen(rng, (mdq_setup)p.setup, p.n, spreads[p.spread], noise_r[p.noise],
                                 noise_t[p.noise], p.unit ? 1000.0 : 1.0);
                    double er[M_COUNT], et[M_COUNT];
                    all_methods(d, er, et);
                    p.a.add(er, et);
                }
            }
        };
        std::thread th(work_on, 1);
        work_on(0);
        th.join();
    }
    fprintf(stderr, "grid done in %.1f s\n", now_s() - t_start);

    // goals over the grid
    double worst_ml_r = 0, worst_ml_t = 0, worst_cv_r = 0, worst_cv_t = 0, zero_r = 0, zero_t = 0;
    int n_ml_fail = 0, n_cv_fail = 0, n_noisy = 0;
    std::string worst_ml_at, worst_cv_at;
    auto label = [&](const Point &p) {
        return fmt("%s, %s, noise %g rad/%g mm, spread %g, N=%d", p.setup ? "eye-in-hand" : "eye-to-hand",
                   p.unit ? "m" : "mm", noise_r[p.noise], noise_t[p.noise], spreads[p.spread], p.n);
    };
    for (const Point &p : grid) {
        if (p.noise == 0) {
            for (int m = 0; m < M_COUNT; m++)
                if (m <= M_REFINED) { zero_r = std::max(zero_r, p.a.r(m)); zero_t = std::max(zero_t, p.a.t(m)); }
            continue;
        }
        n_noisy++;
        double qr = p.a.r(M_REFINED) / p.a.r(M_ML), qt = p.a.t(M_REFINED) / p.a.t(M_ML);
        if (qr > 1.10 || qt > 1.10) n_ml_fail++;
        if (std::max(qr, qt) > std::max(worst_ml_r, worst_ml_t)) worst_ml_at = label(p);
        worst_ml_r = std::max(worst_ml_r, qr);
        worst_ml_t = std::max(worst_ml_t, qt);
        double br = 1e300, bt = 1e300;
        for (int m = M_TSAI; m <= M_DANII; m++) { br = std::min(br, p.a.r(m)); bt = std::min(bt, p.a.t(m)); }
        double cr = p.a.r(M_REFINED) / br, ct = p.a.t(M_REFINED) / bt;
        if (cr > 1.0 || ct > 1.0) n_cv_fail++;
        if (std::max(cr, ct) > std::max(worst_cv_r, worst_cv_t)) worst_cv_at = label(p);
        worst_cv_r = std::max(worst_cv_r, cr);
        worst_cv_t = std::max(worst_cv_t, ct);
    }

    int fails[M_COUNT] = {0};
    for (const Point &p : grid)
        for (int m = 0; m < M_COUNT; m++) fails[m] += p.a.fail[m];

    // --------------------------------------------------- OpenCV protocol --
    // calib3d test_calibration_hand_eye.cpp: 10 poses, eye-in-hand, metres; cam2gripper angle
    // 10-50 deg, t 0.05-0.5 random sign; target2base 5-85 deg, 0.5-3.5; gripper2base 5-45 deg,
    // 0.5-1.5; noise: target2cam rvec += N(0, 0.002), t += N(0, 0.005). (Its gripper noise is
    // written into a copy that is never used, so robot poses are exact there, and here.)
    // Tolerances: no noise 1e-8 (rvec, tvec); noise rvec 2e-2 (Tsai/Park/Horaud) or 1e-2
    // (Andreff/Daniilidis), tvec 5e-2. 100 tests each.
    double cvp_max_r[2][M_COUNT] = {{0}}, cvp_max_t[2][M_COUNT] = {{0}};
    Acc cvp[2];
    {
        Rng r2(777);
        auto gp = [&](double a0, double a1, double t0, double t1) {
            Vector3d ax(r2.sym(), r2.sym(), r2.sym());
            double th = (a0 + (a1 - a0) * r2.u()) * (r2.sym() > 0 ? 1 : -1);
            Vector3d t;
            for (int k = 0; k < 3; k++) t[k] = (t0 + (t1 - t0) * r2.u()) * (r2.sym() > 0 ? 1 : -1);
            return make(expso3(th * ax), t);   // rvec = theta * axis, axis NOT normalised (as OpenCV)
        };
        const double D = M_PI / 180.0;
        for (int noise = 0; noise < 2; noise++)
            for (int t = 0; t < 100; t++) {
                Data d;
                d.setup = MDQ_EYE_IN_HAND;
                d.unit_mm = 1000.0;
                d.sr = noise ? 0.002 : 0;
                d.st = noise ? 0.005 : 0;
                d.X = gp(10 * D, 50 * D, 0.05, 0.5);
                Isometry3d T_target2base = gp(5 * D, 85 * D, 0.5, 3.5);
                d.Y = T_target2base;
                for (int i = 0; i < 10; i++) {
                    Isometry3d G = gp(5 * D, 45 * D, 0.5, 1.5);
                    Isometry3d C = d.X.inverse() * G.inverse() * T_target2base;
                    if (noise) {
                        Vector3d rv = logso3(C.linear());
                        for (int k = 0; k < 3; k++) rv[k] += 0.002 * r2.g();
                        Vector3d tv = C.translation();
                        for (int k = 0; k < 3; k++) tv[k] += 0.005 * r2.g();
                        C = make(expso3(rv), tv);
                    }
                    d.E.push_back(G);
                    d.C.push_back(C);
                }
                double er[M_COUNT], et[M_COUNT];
                all_methods(d, er, et);
                for (int m = 0; m < M_COUNT; m++) {
                    // OpenCV's metric: |rvec_true - rvec_est| and |t_true - t_est| in metres
                    cvp_max_r[noise][m] = std::max(cvp_max_r[noise][m], er[m]);
                    cvp_max_t[noise][m] = std::max(cvp_max_t[noise][m], et[m] / 1000.0);
                }
                cvp[noise].add(er, et);
            }
    }
    fprintf(stderr, "opencv protocol done at %.1f s\n", now_s() - t_start);

    // ------------------------------------------------------------ speed --
    struct Speed { int n; double cf_total, ref_total, ref_solve, diag, cv[5], ml; };
    std::vector<Speed> speed;
    double ns_add_he, ns_add_ref, us_solve_cf, us_solve_paper;
    {
        Rng r3(99);
        Data d = gen(r3, MDQ_EYE_TO_HAND, 1000, 1.0, 0.005, 0.5, 1.0);
        std::vector<double> e(8 * 1000), c(8 * 1000);
        for (int i = 0; i < 1000; i++) { to_dq(d.E[i], &e[8 * i]); to_dq(d.C[i], &c[8 * i]); }
        mdq_he_state st;
        mdq_he_init(&st, MDQ_EYE_TO_HAND);
        const int reps = 1000000;
        double t0 = now_s();
        for (int k = 0; k < reps; k++) mdq_he_add_sample(&st, &e[8 * (k % 1000)], &c[8 * (k % 1000)]);
        ns_add_he = (now_s() - t0) / reps * 1e9;
        mdq_refine_buffer b;
        t0 = now_s();
        int rr = 0;
        for (int k = 0; k < 200; k++) {
            mdq_refine_init(&b, MDQ_EYE_TO_HAND, g_store.data(), 1000);
            for (int i = 0; i < 1000; i++, rr++) mdq_refine_add(&b, &e[8 * i], &c[8 * i]);
        }
        ns_add_ref = (now_s() - t0) / rr * 1e9;
        mdq_he_result hr;
        mdq_he_options o;
        mdq_he_options_default(&o);
        us_solve_cf = time_per([&] { mdq_he_solve(&st, &o, &hr); }) * 1e6;
        o.max_iterations = 0;
        us_solve_paper = time_per([&] { mdq_he_solve(&st, &o, &hr); }) * 1e6;
        for (int n : {20, 100, 1000}) {
            Speed s;
            s.n = n;
            Data dn = d;
            dn.E.resize(n);
            dn.C.resize(n);
            s.cf_total = time_per([&] {
                mdq_he_state s2;
                mdq_he_init(&s2, MDQ_EYE_TO_HAND);
                for (int i = 0; i < n; i++) mdq_he_add_sample(&s2, &e[8 * i], &c[8 * i]);
                mdq_he_solve(&s2, nullptr, &hr);
            });
            mdq_refine_result res;
            s.ref_total = time_per([&] {
                mdq_refine_init(&b, MDQ_EYE_TO_HAND, g_store.data(), n);
                for (int i = 0; i < n; i++) mdq_refine_add(&b, &e[8 * i], &c[8 * i]);
                mdq_refine_solve(&b, nullptr, &res, g_detail.data());
            });
            s.ref_solve = time_per([&] { mdq_refine_solve(&b, nullptr, &res, g_detail.data()); });
            mdq_diagnosis dg;
            s.diag = time_per([&] { mdq_he_diagnose(&b, &dg); });
            OcvHandEyeIn in = ocv_handeye_inputs(dn.E, dn.C, dn.setup == MDQ_EYE_TO_HAND);
            for (int k = 0; k < 5; k++) s.cv[k] = time_per([&] { run_cv(in, k); });
            s.ml = time_per([&] { run_ml(dn, in); }, 0.2, 1);
            speed.push_back(s);
        }
    }
    fprintf(stderr, "speed done at %.1f s\n", now_s() - t_start);

    // ------------------------------------------------- paper simulation --
    // Its Section 3: camera-to-robot translation norms 50..500 mm; angle noise U(-0.01, 0.01)
    // rad per rotation-vector component of the camera poses (no translation noise); with and
    // without noise. Eye-to-hand, N = 20 stations, spread 1.0 rad, 50 trials per norm.
    const int pm[5] = {M_PAPER, M_ALG1, M_REFINED, M_PARK, M_DANII};
    std::vector<std::vector<Acc>> paper(2, std::vector<Acc>(10));
    {
        Rng r6(2022);
        for (int noise = 0; noise < 2; noise++)
            for (int k = 0; k < 10; k++) {
                double norm = 50.0 * (k + 1);
                for (int t = 0; t < (quick ? 10 : 50); t++) {
                    Data d = gen(r6, MDQ_EYE_TO_HAND, 20, 1.0, 0, 0, 1.0);
                    d.X.translation() = r6.axis() * norm;
                    for (size_t i = 0; i < d.E.size(); i++) {
                        Isometry3d C = predicted(d.setup, d.X, d.Y, d.E[i]);
                        if (noise) {
                            Vector3d rv = logso3(C.linear());
                            for (int j = 0; j < 3; j++) rv[j] += 0.01 * r6.sym();
                            C.linear() = expso3(rv);
                        }
                        d.C[i] = C;
                    }
                    d.sr = noise ? 0.01 / std::sqrt(3.0) : 0;
                    d.st = 0;
                    double er[M_COUNT], et[M_COUNT];
                    all_methods(d, er, et);
                    paper[noise][k].add(er, et);
                }
            }
    }
    fprintf(stderr, "paper simulation done at %.1f s\n", now_s() - t_start);

    // -------------------------------------------------------- real data --
    struct Real { double rr[M_COUNT], rt[M_COUNT]; bool ok = false; mdq_refine_result ref; int n = 0; std::string src; } real;
    {
        Data d;
        d.setup = MDQ_EYE_TO_HAND;
        d.unit_mm = 1000.0;
        d.sr = 0.002;      // for the ML reference's weights only (a guess: ~0.1 deg, 1 mm)
        d.st = 0.001;
        std::ifstream f(jhu);
        std::string line;
        if (f) {
            real.src = jhu;
            while (std::getline(f, line)) {
                if (line.empty() || line[0] == '#' || line[0] == 'i') continue;
                std::vector<double> v;
                std::stringstream ss(line);
                std::string tok;
                while (std::getline(ss, tok, ',')) v.push_back(atof(tok.c_str()));
                if (v.size() < 15) continue;
                d.E.push_back(make(Quaterniond(v[4], v[5], v[6], v[7]).normalized().toRotationMatrix(), Vector3d(v[1], v[2], v[3])));
                d.C.push_back(make(Quaterniond(v[11], v[12], v[13], v[14]).normalized().toRotationMatrix(), Vector3d(v[8], v[9], v[10])));
            }
        } else {
            std::ifstream g(jhu_alt);
            real.src = jhu_alt;
            while (std::getline(g, line)) {
                if (line.empty() || line[0] == '#') continue;
                std::vector<double> v;
                std::stringstream ss(line);
                std::string tok;
                while (std::getline(ss, tok, ',')) v.push_back(atof(tok.c_str()));
                if (v.size() < 33) continue;
                Eigen::Matrix4d A, B;
                for (int k = 0; k < 16; k++) { A(k / 4, k % 4) = v[1 + k]; B(k / 4, k % 4) = v[17 + k]; }
                Eigen::JacobiSVD<Matrix3d> sa(A.block<3, 3>(0, 0), Eigen::ComputeFullU | Eigen::ComputeFullV),
                    sb(B.block<3, 3>(0, 0), Eigen::ComputeFullU | Eigen::ComputeFullV);
                d.E.push_back(make(sa.matrixU() * sa.matrixV().transpose(), A.block<3, 1>(0, 3)));
                d.C.push_back(make(sb.matrixU() * sb.matrixV().transpose(), B.block<3, 1>(0, 3)));
            }
        }
        real.n = (int)d.E.size();
        if (real.n >= 3) {
            OcvHandEyeIn in = ocv_handeye_inputs(d.E, d.C, d.setup == MDQ_EYE_TO_HAND);
            for (int m = 0; m < M_COUNT; m++) {
                Isometry3d X;
                bool ok = true;
                if (m == M_PAPER) ok = run_closed(d, 0, X);
                else if (m == M_ALG1) ok = run_closed(d, 20, X);
                else if (m == M_REFINED) ok = run_refined(d, X, &real.ref) == MDQ_OK;
                else if (m == M_ML) X = run_ml(d, in);
                else X = run_cv(in, m - M_TSAI);
                if (!ok) { real.rr[m] = real.rt[m] = NAN; continue; }
                Isometry3d Y = y_from_x(d, X);
                double sr = 0, st = 0;
                for (int i = 0; i < real.n; i++) {
                    Isometry3d P = predicted(d.setup, X, Y, d.E[i]);
                    double a, b;
                    err(P, d.C[i], 1000.0, a, b);
                    sr += a * a;
                    st += b * b;
                }
                real.rr[m] = std::sqrt(sr / real.n);
                real.rt[m] = std::sqrt(st / real.n);
            }
            real.ok = true;
        }
    }

    // ------------------------------------------------------------ write --
    const Speed *s20 = nullptr, *s100 = nullptr;
    for (const Speed &s : speed) { if (s.n == 20) s20 = &s; if (s.n == 100) s100 = &s; }
    auto yes = [](bool b) { return b ? "**met**" : "**NOT met**"; };
    md << "## Goals at a glance\n\n| goal | measured | status |\n|---|---|---|\n";
    md << fmt("| refined RMS <= 1.10 x ML reference at every noisy grid point | worst ratio rotation %.3f, translation %.3f (at %s); %d of %d points exceed | %s |\n",
              worst_ml_r, worst_ml_t, worst_ml_at.c_str(), n_ml_fail, n_noisy, yes(n_ml_fail == 0));
    md << fmt("| refined never worse than the best OpenCV method | worst ratio refined / best OpenCV: rotation %.3f, translation %.3f (at %s); %d of %d points worse | %s |\n",
              worst_cv_r, worst_cv_t, worst_cv_at.c_str(), n_cv_fail, n_noisy, yes(n_cv_fail == 0));
    md << fmt("| zero noise: mdq methods <= 1e-9 rad, <= 1e-6 mm | worst RMS %.2e rad, %.2e mm | %s |\n", zero_r, zero_t,
              yes(zero_r <= 1e-9 && zero_t <= 1e-6));
    md << fmt("| <= 200 ns per sample added | %.0f ns (closed-form accumulator), %.0f ns (refine buffer) | %s |\n",
              ns_add_he, ns_add_ref, yes(ns_add_he <= 200 && ns_add_ref <= 200));
    md << fmt("| <= 5 us per closed-form solve | %.2f us (with Algorithm 1), %.2f us (two-stage) | %s |\n", us_solve_cf,
              us_solve_paper, yes(us_solve_cf <= 5));
    if (s20 && s100) {
        md << fmt("| <= 1 ms refined solve at N = 100 | %.3f ms (solve), %.3f ms (adds + solve) | %s |\n",
                  s100->ref_solve * 1e3, s100->ref_total * 1e3, yes(s100->ref_total <= 1e-3));
        md << fmt("| convention check (`mdq_he_diagnose`) <= 3x the refined solve at N = 100 | %.3f ms = %.2fx the refined solve | %s |\n",
                  s100->diag * 1e3, s100->diag / s100->ref_solve, yes(s100->diag <= 3 * s100->ref_solve));
        md << fmt("| closed form >= 100x faster than OpenCV Park at N = 20 | %.1fx (N adds + solve vs one calibrateHandEye call) | %s |\n",
                  s20->cv[1] / s20->cf_total, yes(s20->cv[1] / s20->cf_total >= 100));
        md << fmt("| refined >= 10x faster than OpenCV Park at N = 20 | %.1fx (N adds + solve) | %s |\n",
                  s20->cv[1] / s20->ref_total, yes(s20->cv[1] / s20->ref_total >= 10));
    }
    md << fmt("| closed-form memory flat in N | state %zu bytes; maxrss %ld kB before and %ld kB after 200 000 adds in-process%s | %s |\n\n",
              sizeof(mdq_he_state), rss0, rss1,
              calib_rss > 0 ? fmt("; `mdq-calibrate --method mdq` on a 200 000-row CSV: maxrss %ld kB (Linux carries the "
                                  "spawning process's peak, %ld kB here, into the child's maxrss, so this is an upper bound)",
                                  calib_rss, rss1).c_str() : "",
              yes(rss1 - rss0 < 1024));

    md << "Failed runs over the whole grid (NaN or error status, excluded from the RMS):";
    for (int m = 0; m < M_COUNT; m++) md << fmt(" %s %d%s", mshort[m], fails[m], m + 1 < M_COUNT ? "," : ".\n\n");
    // noise table at spread 0.8, N = 20, both setups, mm
    md << "## Error vs noise (spread 0.8 rad, N = 20, mm units)\n\nRMS over " << trials
       << " trials per point; rotation in mrad, translation in mm.\n\n";
    for (int s = 0; s < 2; s++) {
        md << "### " << (s ? "eye-in-hand" : "eye-to-hand") << "\n\n| noise (rad / mm) |";
        for (int m = 0; m < M_COUNT; m++) md << " " << mshort[m] << " |";
        md << "\n|---|";
        for (int m = 0; m < M_COUNT; m++) md << "---|";
        md << "\n";
        for (const Point &p : grid)
            if (p.setup == s && p.unit == 0 && p.spread == 1 && p.n == 20) {
                md << fmt("| %g / %g |", noise_r[p.noise], noise_t[p.noise]);
                for (int m = 0; m < M_COUNT; m++) md << fmt(" %.3g / %.3g |", p.a.r(m) * 1e3, p.a.t(m));
                md << "\n";
            }
        md << "\n![rotation error vs noise](bench/noise_rot_" << (s ? "eih" : "eth") << ".png) "
           << "![translation error vs noise](bench/noise_trans_" << (s ? "eih" : "eth") << ".png)\n\n";
    }

    md << "## OpenCV's own test protocol (calib3d `test_calibration_hand_eye.cpp`)\n\n"
          "10 poses, eye-in-hand, metres, 100 tests each without and with noise (camera rvec + N(0, 0.002), "
          "t + N(0, 0.005 m); the gripper noise in that test is written into an unused copy, so robot poses are exact, "
          "as here). OpenCV's tolerances: no noise 1e-8; noise rvec 2e-2 (Tsai, Park, Horaud) / 1e-2 (Andreff, "
          "Daniilidis), tvec 5e-2 m. Max and RMS over the 100 tests.\n\n"
          "| method | max rot, no noise (rad) | max t, no noise (m) | max rot, noise (rad) | max t, noise (m) | RMS rot, noise | RMS t, noise (m) | within 1e-2 / 5e-2 |\n|---|---|---|---|---|---|---|---|\n";
    for (int m = 0; m < M_COUNT; m++)
        md << fmt("| %s | %.2e | %.2e | %.2e | %.2e | %.2e | %.2e | %s |\n", mname[m], cvp_max_r[0][m], cvp_max_t[0][m],
                  cvp_max_r[1][m], cvp_max_t[1][m], cvp[1].r(m), cvp[1].t(m) / 1000.0,
                  (cvp_max_r[0][m] <= 1e-8 && cvp_max_t[0][m] <= 1e-8 && cvp_max_r[1][m] <= 1e-2 && cvp_max_t[1][m] <= 5e-2) ? "yes" : "no");
    md << "\n";

    md << "## Speed\n\n"
       << fmt("- Sample add: %.1f ns (`mdq_he_add_sample`, O(1) accumulator), %.1f ns (`mdq_refine_add`).\n", ns_add_he, ns_add_ref)
       << fmt("- Closed-form solve (N-independent): %.3f us with Algorithm 1, %.3f us two-stage only.\n", us_solve_cf, us_solve_paper)
       << fmt("- Sizes: `mdq_he_state` %zu bytes (any N); `mdq_refine_sample` %zu bytes per buffered sample; "
              "`mdq_refine_buffer` %zu bytes; `mdq_refine_detail` %zu bytes per sample.\n\n",
              sizeof(mdq_he_state), sizeof(mdq_refine_sample), sizeof(mdq_refine_buffer), sizeof(mdq_refine_detail))
       << "Same inputs for every method (eye-to-hand, noise 0.005 rad / 0.5 mm, spread 1 rad). mdq times include "
          "adding the N samples; OpenCV times are one `calibrateHandEye` call on prepared `cv::Mat` vectors.\n\n"
          "| N | mdq closed form (us) | mdq refined (ms) | refined solve only (ms) | convention check (ms) | Tsai (us) | Park (us) | Horaud (us) | Andreff (us) | Daniilidis (us) | ML ref (ms) |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const Speed &s : speed)
        md << fmt("| %d | %.2f | %.3f | %.3f | %.3f | %.1f | %.1f | %.1f | %.1f | %.1f | %.2f |\n", s.n, s.cf_total * 1e6,
                  s.ref_total * 1e3, s.ref_solve * 1e3, s.diag * 1e3, s.cv[0] * 1e6, s.cv[1] * 1e6, s.cv[2] * 1e6, s.cv[3] * 1e6,
                  s.cv[4] * 1e6, s.ml * 1e3);
    md << "\nSpeed-up of mdq over each OpenCV method (OpenCV time / mdq time):\n\n"
          "| N | mdq | Tsai | Park | Horaud | Andreff | Daniilidis |\n|---|---|---|---|---|---|---|\n";
    for (const Speed &s : speed)
        for (int w = 0; w < 2; w++) {
            double t = w ? s.ref_total : s.cf_total;
            md << fmt("| %d | %s | %.1fx | %.1fx | %.1fx | %.1fx | %.1fx |\n", s.n, w ? "refined" : "closed form",
                      s.cv[0] / t, s.cv[1] / t, s.cv[2] / t, s.cv[3] / t, s.cv[4] / t);
        }
    md << "\n";

    md << "## The paper's simulation (its Section 3)\n\n"
          "Eye-to-hand, N = 20 stations (spread 1 rad), X's translation norm swept 50-500 mm (random direction), "
          "angle noise U(-0.01, 0.01) rad on each rotation-vector component of the camera poses, no translation "
          "noise; " << (quick ? 10 : 50) << " trials per norm. The paper's reported bounds (0.33 / 0.36 mm, "
          "0.02 / 0.025 rad) are drawn as lines. RMS errors (rotation mrad / translation mm):\n\n| norm (mm) |";
    for (int m : pm) md << " " << mshort[m] << " no noise | " << mshort[m] << " noise |";
    md << "\n|---|";
    for (int i = 0; i < 10; i++) md << "---|";
    md << "\n";
    for (int k = 0; k < 10; k++) {
        md << fmt("| %d |", 50 * (k + 1));
        for (int m : pm)
            md << fmt(" %.2g / %.2g | %.3g / %.3g |", paper[0][k].r(m) * 1e3, paper[0][k].t(m), paper[1][k].r(m) * 1e3, paper[1][k].t(m));
        md << "\n";
    }
    md << "\n![paper simulation: translation](bench/paper_trans.png) ![paper simulation: rotation](bench/paper_rot.png)\n\n";

    md << "## Real data: the 42 jhu pairs\n\n";
    if (real.ok) {
        md << "Source `" << real.src << "` (" << real.n << " pairs, eye-to-hand, metres). Residuals of the absolute "
              "model C_i vs X^-1 E_i Y with each method's X and Y = chordal mean of E_i^-1 X C_i (RMS over the pairs).\n\n"
              "| method | RMS rotation residual (mrad) | RMS translation residual (mm) |\n|---|---|---|\n";
        for (int m = 0; m < M_COUNT; m++) md << fmt("| %s | %.3f | %.3f |\n", mname[m], real.rr[m] * 1e3, real.rt[m]);
        md << fmt("\nRefined: sigma_rotation %.3g mrad, sigma_translation %.3g mm (expected RMS error of X); "
                  "noise per axis %.3g mrad, %.3g mm; %d inliers, %d outliers flagged; observability: %s.\n"
                  "(The ML reference row uses assumed weights 2 mrad / 1 mm: there is no truth for real data.)\n\n",
                  real.ref.sigma_rotation_rad * 1e3, real.ref.sigma_translation * 1e3, real.ref.noise_rotation_rad * 1e3,
                  real.ref.noise_translation * 1e3, real.ref.n_inliers, real.ref.n_outliers, real.ref.message);
    } else {
        md << "Not found (" << jhu << ", " << jhu_alt << ").\n\n";
    }

    md << "## Full grid\n\nEvery grid point: RMS rotation error (mrad) / translation error (mm) over " << trials
       << " trials for N >= 20, " << trials * 2 << " for N = 10 and " << trials * 4 << " for N = 5. `best CV` = the best OpenCV method per column; ratios are refined / ML reference.\n\n"
          "| setup | unit | noise | spread | N | paper | alg1 | refined | ML ref | best CV | ratio rot | ratio t |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const Point &p : grid) {
        double br = 1e300, bt = 1e300;
        for (int m = M_TSAI; m <= M_DANII; m++) { br = std::min(br, p.a.r(m)); bt = std::min(bt, p.a.t(m)); }
        md << fmt("| %s | %s | %g/%g | %g | %d | %.3g / %.3g | %.3g / %.3g | %.3g / %.3g | %.3g / %.3g | %.3g / %.3g | %.3f | %.3f |\n",
                  p.setup ? "EIH" : "ETH", p.unit ? "m" : "mm", noise_r[p.noise], noise_t[p.noise], spreads[p.spread], p.n,
                  p.a.r(M_PAPER) * 1e3, p.a.t(M_PAPER), p.a.r(M_ALG1) * 1e3, p.a.t(M_ALG1), p.a.r(M_REFINED) * 1e3,
                  p.a.t(M_REFINED), p.a.r(M_ML) * 1e3, p.a.t(M_ML), br * 1e3, bt,
                  p.a.r(M_REFINED) / p.a.r(M_ML), p.a.t(M_REFINED) / p.a.t(M_ML));
    }
    md << fmt("\nTotal benchmark time: %.1f s.\n", now_s() - t_start);

    // ------------------------------------------------------------ plots --
    for (int s = 0; s < 2; s++) {
        std::string tag = s ? "eih" : "eth";
        std::ofstream dat(work + "/noise_" + tag + ".dat");
        dat << "# noise_rad";
        for (int m = 0; m < M_COUNT; m++) dat << " " << mshort[m] << "_rot " << mshort[m] << "_t";
        dat << "\n";
        for (const Point &p : grid)
            if (p.setup == s && p.unit == 0 && p.spread == 1 && p.n == 20 && p.noise > 0) {
                dat << noise_r[p.noise];
                for (int m = 0; m < M_COUNT; m++) dat << " " << p.a.r(m) << " " << p.a.t(m);
                dat << "\n";
            }
        for (int w = 0; w < 2; w++) {
            std::ofstream gp(work + "/noise_" + (w ? "trans_" : "rot_") + tag + ".gp");
            gp << "set terminal pngcairo size 800,560\nset output '" << out << "/bench/noise_" << (w ? "trans_" : "rot_") << tag
               << ".png'\nset logscale xy\nset key left top\nset grid\nset xlabel 'camera rotation noise (rad per axis; translation noise = 100 mm/rad x that)'\n"
               << "set ylabel '" << (w ? "RMS translation error (mm)" : "RMS rotation error (rad)") << "'\nset title '"
               << (s ? "eye-in-hand" : "eye-to-hand") << ", spread 0.8 rad, N = 20'\nplot ";
            for (int m = 0; m < M_COUNT; m++)
                gp << (m ? ", " : "") << "'" << work << "/noise_" << tag << ".dat' using 1:" << (2 + 2 * m + w)
                   << " with linespoints title '" << mname[m] << "'";
            gp << "\n";
        }
    }
    {
        std::ofstream dat(work + "/paper.dat");
        dat << "# norm";
        for (int m : pm) dat << " " << mshort[m] << "_rot0 " << mshort[m] << "_t0 " << mshort[m] << "_rot " << mshort[m] << "_t";
        dat << "\n";
        for (int k = 0; k < 10; k++) {
            dat << 50 * (k + 1);
            for (int m : pm) dat << " " << paper[0][k].r(m) << " " << paper[0][k].t(m) << " " << paper[1][k].r(m) << " " << paper[1][k].t(m);
            dat << "\n";
        }
        for (int w = 0; w < 2; w++) {
            std::ofstream gp(work + (w ? "/paper_trans.gp" : "/paper_rot.gp"));
            gp << "set terminal pngcairo size 800,560\nset output '" << out << (w ? "/bench/paper_trans.png" : "/bench/paper_rot.png")
               << "'\nset key left top\nset grid\nset xlabel 'norm of the camera-to-robot translation (mm)'\nset ylabel '"
               << (w ? "RMS translation error (mm)" : "RMS rotation error (rad)") << "'\nset title 'paper simulation: angle noise U(-0.01, 0.01) rad'\nplot ";
            for (int j = 0; j < 5; j++)
                gp << (j ? ", " : "") << "'" << work << "/paper.dat' using 1:" << (2 + 4 * j + 2 + w)
                   << " with linespoints title '" << mname[pm[j]] << "'";
            if (w) gp << ", 0.33 with lines dt 2 lw 2 title 'paper bound 0.33 mm', 0.36 with lines dt 3 lw 2 title 'paper bound 0.36 mm'\n";
            else gp << ", 0.02 with lines dt 2 lw 2 title 'paper bound 0.02 rad', 0.025 with lines dt 3 lw 2 title 'paper bound 0.025 rad'\n";
        }
    }

    std::ofstream f(out + "/benchmarks.md");
    f << md.str();
    fprintf(stderr, "wrote %s/benchmarks.md in %.1f s\n", out.c_str(), now_s() - t_start);
    return 0;
}
