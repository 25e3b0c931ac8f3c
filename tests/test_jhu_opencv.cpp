// test_jhu_opencv.cpp - libmdq against OpenCV 4.6 cv::calibrateHandEye (Park) on the JHU data.
//
// usage: test_jhu_opencv path/to/jhu_pairs.csv
// 1. Exact synthetic eye-to-hand data (Eigen maths, independent of libmdq): both our X and
//    OpenCV Park's must equal the truth. This pins the OpenCV convention used below:
//    "gripper2base" = T_ee_base (the INVERSE robot pose), "target2cam" = T_cam_tag, and
//    the output "cam2gripper" is then T_base_cam.
// 2. JHU pairs: the AX = XB residual over all pairs i < j (A = E_i E_j^-1, B = C_i C_j^-1,
//    rotation angle and translation norm of (A X)^-1 (X B)), RMS. The O(1) absolute path
//    must not be worse than Park's in rotation and within 0.1 % in translation; the paper's
//    all-pairs motion rows must be no worse in both. Tsai, Daniilidis: printed only.
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "csv.h"
#include "mdq.h"

using Pose = Eigen::Matrix4d;
using RowMajor4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;

static int failures = 0;
#define CHECK(cond, ...)                                                                      \
    do {                                                                                      \
        if (!(cond)) {                                                                        \
            std::printf("FAIL %s:%d: %s: ", __FILE__, __LINE__, #cond);                       \
            std::printf(__VA_ARGS__);                                                         \
            std::printf("\n");                                                                \
            failures++;                                                                       \
        }                                                                                     \
    } while (0)

static Pose pose_of(const Eigen::Quaterniond &q, const Eigen::Vector3d &t)
{
    Pose T = Pose::Identity();
    T.topLeftCorner<3, 3>() = q.normalized().toRotationMatrix();
    T.topRightCorner<3, 1>() = t;
    return T;
}

static Pose inv(const Pose &T)
{
    Pose I = Pose::Identity();
    I.topLeftCorner<3, 3>() = T.topLeftCorner<3, 3>().transpose();
    I.topRightCorner<3, 1>() = -I.topLeftCorner<3, 3>() * T.topRightCorner<3, 1>();
    return I;
}

static double rot_angle(const Pose &T)
{
    return Eigen::AngleAxisd(Eigen::Matrix3d(T.topLeftCorner<3, 3>())).angle();
}

// X = T_robot_cam through libmdq, the same calls as mdq-calibrate.
// pairs = true: instead, every pair i < j as a motion (mdq_he_add_motion), the paper's
// relative-motion rows exactly; its real rows equal the absolute path's.
static bool solve_mdq(const std::vector<Pose> &E, const std::vector<Pose> &C, Pose &X,
                      bool pairs = false)
{
    mdq_he_state st;
    std::vector<std::vector<double>> es, cs;
    mdq_he_init(&st, MDQ_EYE_TO_HAND);
    for (size_t i = 0; i < E.size(); i++) {
        double e[8], c[8];
        for (int k = 0; k < 2; k++) {
            const Pose &T = k == 0 ? E[i] : C[i];
            Eigen::Quaterniond q(Eigen::Matrix3d(T.topLeftCorner<3, 3>()));
            double qv[4] = {q.w(), q.x(), q.y(), q.z()}, t[3] = {T(0, 3), T(1, 3), T(2, 3)};
            if (mdq_dq_from_qt(qv, t, k == 0 ? e : c) != MDQ_OK) return false;
        }
        es.emplace_back(e, e + 8);
        cs.emplace_back(c, c + 8);
        if (!pairs && mdq_he_add_sample(&st, e, c) != MDQ_OK) return false;
    }
    for (size_t i = 0; pairs && i < es.size(); i++)
        for (size_t j = i + 1; j < es.size(); j++) {
            double A[8], B[8];
            if (mdq_he_motion_from_samples(MDQ_EYE_TO_HAND, es[i].data(), cs[i].data(),
                                           es[j].data(), cs[j].data(), A, B) != MDQ_OK ||
                mdq_he_add_motion(&st, A, B) != MDQ_OK)
                return false;
        }
    mdq_he_result res;
    mdq_status s = mdq_he_solve(&st, nullptr, &res);
    if (s != MDQ_OK) {
        std::printf("mdq_he_solve: %s\n", mdq_status_str(s));
        return false;
    }
    RowMajor4 T;
    if (mdq_dq_to_matrix4(res.dq, T.data()) != MDQ_OK) return false;
    X = T;
    return true;
}

// X = T_robot_cam through OpenCV for an eye-to-hand setup (see the banner).
static Pose solve_opencv(const std::vector<Pose> &E, const std::vector<Pose> &C,
                         cv::HandEyeCalibrationMethod method)
{
    std::vector<cv::Mat> R_g2b, t_g2b, R_t2c, t_t2c;
    for (size_t i = 0; i < E.size(); i++) {
        Pose T_ee_base = inv(E[i]);
        cv::Mat Rg, tg, Rc, tc;   // fresh Mats: eigen2cv writes into existing buffers
        cv::eigen2cv(Eigen::Matrix3d(T_ee_base.topLeftCorner<3, 3>()), Rg);
        cv::eigen2cv(Eigen::Vector3d(T_ee_base.topRightCorner<3, 1>()), tg);
        cv::eigen2cv(Eigen::Matrix3d(C[i].topLeftCorner<3, 3>()), Rc);
        cv::eigen2cv(Eigen::Vector3d(C[i].topRightCorner<3, 1>()), tc);
        R_g2b.push_back(Rg);
        t_g2b.push_back(tg);
        R_t2c.push_back(Rc);
        t_t2c.push_back(tc);
    }
    cv::Mat R, t;
    cv::calibrateHandEye(R_g2b, t_g2b, R_t2c, t_t2c, R, t, method);
    Eigen::Matrix3d Re;
    Eigen::Vector3d te;
    cv::cv2eigen(R, Re);
    cv::cv2eigen(t, te);
    Pose X = Pose::Identity();
    X.topLeftCorner<3, 3>() = Re;
    X.topRightCorner<3, 1>() = te;
    return X;
}

struct Rms {
    double rot_rad, trans_mm;   // RMS
    double rot_mean_rad;        // mean angle, for reference (the data README's ~3.7 deg)
};

static Rms residual(const std::vector<Pose> &E, const std::vector<Pose> &C, const Pose &X)
{
    double sr = 0, st = 0, sa = 0;
    long n = 0;
    for (size_t i = 0; i < E.size(); i++)
        for (size_t j = i + 1; j < E.size(); j++) {
            Pose A = E[i] * inv(E[j]), B = C[i] * inv(C[j]);
            Pose D = inv(A * X) * (X * B);
            double a = rot_angle(D), t = D.topRightCorner<3, 1>().norm();
            sa += a;
            sr += a * a;
            st += t * t;
            n++;
        }
    return {std::sqrt(sr / n), std::sqrt(st / n), sa / n};
}

static void compare_to_truth(const char *name, const Pose &X, const Pose &truth, double tol_rad,
                             double tol_mm)
{
    double da = rot_angle(inv(truth) * X);
    double dt = (X.topRightCorner<3, 1>() - truth.topRightCorner<3, 1>()).norm();
    std::printf("synthetic %-10s rotation error %.3e rad, translation error %.3e mm\n", name, da,
                dt);
    CHECK(da < tol_rad, "%s rotation error %.3g rad", name, da);
    CHECK(dt < tol_mm, "%s translation error %.3g mm", name, dt);
}

static void synthetic()
{
    std::mt19937_64 rng(12345);
    std::uniform_real_distribution<double> u(-1, 1);
    auto rand_vec = [&](double s) { return Eigen::Vector3d(s * u(rng), s * u(rng), s * u(rng)); };
    const Pose X = pose_of(Eigen::Quaterniond(0.3, -0.5, 0.7, 0.2), {1200.5, -340.25, 987.0});
    const Pose Y = pose_of(Eigen::Quaterniond(-0.1, 0.8, 0.3, -0.4), {-55.0, 210.75, 44.5});
    std::vector<Pose> E, C;
    for (int i = 0; i < 15; i++) {
        // rotations up to 80 degrees from a common orientation: relative angles up to 160
        Eigen::Vector3d axis = rand_vec(1).normalized();
        Eigen::Quaterniond q(Eigen::AngleAxisd(80.0 * M_PI / 180 * std::fabs(u(rng)), axis));
        E.push_back(pose_of(q * Eigen::Quaterniond(0.9, 0.1, -0.3, 0.2), rand_vec(2000)));
        C.push_back(inv(X) * E.back() * Y);   // E_i Y = X C_i
    }
    Pose ours, park = solve_opencv(E, C, cv::CALIB_HAND_EYE_PARK);
    CHECK(solve_mdq(E, C, ours), "libmdq solve failed on exact data");
    compare_to_truth("mdq", ours, X, 1e-9, 1e-6);
    compare_to_truth("park", park, X, 1e-6, 1e-3);
}

static bool read_pairs(const char *path, std::vector<Pose> &E, std::vector<Pose> &C)
{
    FILE *f = std::fopen(path, "r");
    if (!f) {
        std::printf("cannot open %s\n", path);
        return false;
    }
    static const char *const names[14] = {
        "robot_x", "robot_y", "robot_z", "robot_qw", "robot_qx", "robot_qy", "robot_qz",
        "cam_x",   "cam_y",   "cam_z",   "cam_qw",   "cam_qx",   "cam_qy",   "cam_qz"};
    mdq_csv_reader r;
    bool ok = mdq_csv_open(&r, f) == 0;
    int col[14];
    for (int k = 0; ok && k < 14; k++) ok = (col[k] = mdq_csv_column(&r, names[k])) >= 0;
    int got;
    while (ok && (got = mdq_csv_next(&r)) == 1) {
        double v[14];
        for (int k = 0; k < 14 && ok; k++) ok = mdq_csv_double(&r, col[k], &v[k]) == 0;
        // file in metres, everything here in mm like the tool
        E.push_back(pose_of({v[3], v[4], v[5], v[6]}, 1000 * Eigen::Vector3d(v[0], v[1], v[2])));
        C.push_back(pose_of({v[10], v[11], v[12], v[13]}, 1000 * Eigen::Vector3d(v[7], v[8], v[9])));
    }
    if (!ok || got < 0) std::printf("%s:%ld: %s\n", path, mdq_csv_line(&r), mdq_csv_error(&r));
    mdq_csv_close(&r);
    std::fclose(f);
    return ok && got == 0;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        std::printf("usage: %s jhu_pairs.csv\n", argv[0]);
        return 2;
    }
    synthetic();

    std::vector<Pose> E, C;
    if (!read_pairs(argv[1], E, C)) return 1;
    CHECK(E.size() == 42, "%zu pairs", E.size());
    Pose ours;
    CHECK(solve_mdq(E, C, ours), "libmdq solve failed on the JHU data");
    const struct {
        const char *name;
        cv::HandEyeCalibrationMethod method;
    } others[] = {{"park", cv::CALIB_HAND_EYE_PARK},
                  {"tsai", cv::CALIB_HAND_EYE_TSAI},
                  {"daniilidis", cv::CALIB_HAND_EYE_DANIILIDIS}};
    Pose ours_pairs;
    CHECK(solve_mdq(E, C, ours_pairs, true), "libmdq all-pairs motion solve failed");
    Rms r_ours = residual(E, C, ours), r_pairs = residual(E, C, ours_pairs), r_park{};
    std::printf("JHU, %zu pairs, AX-XB over all %zu pairs i<j, RMS:\n", E.size(),
                E.size() * (E.size() - 1) / 2);
    std::printf("  %-10s rotation %.6f deg (%.9f rad, mean %.3f deg), translation %.4f mm\n",
                "mdq", r_ours.rot_rad * 180 / M_PI, r_ours.rot_rad,
                r_ours.rot_mean_rad * 180 / M_PI, r_ours.trans_mm);
    std::printf("  %-10s rotation %.6f deg (%.9f rad, mean %.3f deg), translation %.4f mm\n",
                "mdq-pairs", r_pairs.rot_rad * 180 / M_PI, r_pairs.rot_rad,
                r_pairs.rot_mean_rad * 180 / M_PI, r_pairs.trans_mm);
    for (const auto &o : others) {
        Pose X = solve_opencv(E, C, o.method);
        Rms r = residual(E, C, X);
        if (o.method == cv::CALIB_HAND_EYE_PARK) r_park = r;
        std::printf("  %-10s rotation %.6f deg (%.9f rad, mean %.3f deg), translation %.4f mm;"
                    " X differs from ours by %.3f deg, %.2f mm\n",
                    o.name, r.rot_rad * 180 / M_PI, r.rot_rad, r.rot_mean_rad * 180 / M_PI,
                    r.trans_mm,
                    rot_angle(inv(ours) * X) * 180 / M_PI,
                    (X.topRightCorner<3, 1>() - ours.topRightCorner<3, 1>()).norm());
    }
    CHECK(r_ours.rot_rad <= r_park.rot_rad * (1 + 1e-9), "rotation RMS %.9g > Park %.9g",
          r_ours.rot_rad, r_park.rot_rad);
    // The O(1) absolute path's dual rows carry the pair's unit factors (mdq.h), which on
    // these noisy tags costs 0.02 % of translation RMS against Park: bound it at 0.1 %.
    CHECK(r_ours.trans_mm <= r_park.trans_mm * 1.001, "translation RMS %.6g > 1.001 * Park %.6g",
          r_ours.trans_mm, r_park.trans_mm);
    // The paper's own rows over all pairs (motions near 180 degrees included: the sign
    // failure of OpenCV 4.6's Tsai and Daniilidis) are no worse than Park in both.
    CHECK(r_pairs.rot_rad <= r_park.rot_rad * (1 + 1e-9), "pairs rotation RMS %.9g > Park %.9g",
          r_pairs.rot_rad, r_park.rot_rad);
    CHECK(r_pairs.trans_mm <= r_park.trans_mm * (1 + 1e-9),
          "pairs translation RMS %.9g > Park %.9g", r_pairs.trans_mm, r_park.trans_mm);
    std::printf("%s\n", failures ? "FAILED" : "all checks passed");
    return failures ? 1 : 0;
}
