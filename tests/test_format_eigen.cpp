// test_format_eigen.cpp - drivers/result/format.c against Eigen: the URDF rpy
// convention and the ROS quaternion order, parsed back from the printed text, on 1000
// random rotations plus gimbal-lock (pitch = +-90 deg) and near-lock cases; the matrix,
// yaml-free formats and fs100 (within its rounding) likewise. An independent conversion:
// Eigen builds R = AngleAxis(yaw, Z) * AngleAxis(pitch, Y) * AngleAxis(roll, X) from the
// URDF text and Quaterniond(w, x, y, z) from the ROS x y z w; neither goes through libmdq.
#include <Eigen/Geometry>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

#include "format.h"

static int failures = 0, checks = 0;

static void check(bool ok, const char *what, int i, double err)
{
    checks++;
    if (!ok) {
        if (failures < 20) std::printf("FAIL %s (case %d): error %.3g\n", what, i, err);
        failures++;
    }
}

static std::string fmt(res_fmt f, const res_fmt_result &r)
{
    char *s = nullptr, why[300];
    if (res_fmt_string(f, &r, &s, why, sizeof why) != 0) {
        std::printf("FAIL res_fmt_string %s: %s\n", res_fmt_name(f), why);
        failures++;
        return "";
    }
    std::string out(s);
    std::free(s);
    return out;
}

// The number after `key` (e.g. "--qx "), or NaN.
static double after(const std::string &s, const std::string &key, size_t from = 0)
{
    size_t p = s.find(key, from);
    if (p == std::string::npos) return NAN;
    return std::strtod(s.c_str() + p + key.size(), nullptr);
}

static void three(const std::string &s, const std::string &key, double v[3])
{
    size_t p = s.find(key);
    v[0] = v[1] = v[2] = NAN;
    if (p == std::string::npos) return;
    const char *c = s.c_str() + p + key.size();
    char *e;
    for (int k = 0; k < 3; k++) {
        v[k] = std::strtod(c, &e);
        c = e;
    }
}

int main()
{
    std::mt19937_64 rng(12);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    const double deg = M_PI / 180.0;
    double worst_urdf = 0, worst_ros = 0, worst_fs = 0;
    const int N = 1000;
    for (int i = 0; i < N + 40; i++) {
        Eigen::Quaterniond q;
        if (i < N) {
            q = Eigen::Quaterniond::UnitRandom();
        } else {   // gimbal lock (pitch = +-90 deg exactly) and near it
            double yaw = 180 * U(rng) * deg, roll = 180 * U(rng) * deg;
            double off = i % 4 == 0 ? 0 : i % 4 == 1 ? 1e-9 : i % 4 == 2 ? 1e-7 : 1e-4;
            double pitch = (i % 8 < 4 ? 90 : -90) * deg * (1 - off);
            q = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
        }
        q.normalize();
        Eigen::Vector3d t_mm(2000 * U(rng), 2000 * U(rng), 2000 * U(rng));
        double qv[4] = {q.w(), q.x(), q.y(), q.z()}, tv[3] = {t_mm.x(), t_mm.y(), t_mm.z()}, X[8];
        if (mdq_dq_from_qt(qv, tv, X) != MDQ_OK) {
            std::printf("FAIL mdq_dq_from_qt\n");
            return 1;
        }
        res_fmt_result r;
        res_fmt_result_init(&r, i % 2 ? MDQ_EYE_IN_HAND : MDQ_EYE_TO_HAND, X);
        const Eigen::Matrix3d R = q.toRotationMatrix();

        // URDF: xyz metres, rpy with R = Rz(yaw) Ry(pitch) Rx(roll)
        std::string u = fmt(RES_FMT_URDF, r);
        double xyz[3], rpy[3];
        three(u, "xyz=\"", xyz);
        three(u, "rpy=\"", rpy);
        Eigen::Matrix3d Ru = (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) *
                              Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
                              Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
                                 .toRotationMatrix();
        double eu = (Ru - R).cwiseAbs().maxCoeff();
        double et = (Eigen::Vector3d(xyz[0], xyz[1], xyz[2]) * 1000 - t_mm).cwiseAbs().maxCoeff();
        worst_urdf = std::fmax(worst_urdf, eu);
        check(eu < 1e-9, "urdf rpy -> R", i, eu);
        check(et < 1e-9, "urdf xyz", i, et);
        check(std::fabs(rpy[1]) <= M_PI / 2 + 1e-12 && std::fabs(rpy[0]) <= M_PI + 1e-12 &&
                  std::fabs(rpy[2]) <= M_PI + 1e-12, "urdf rpy ranges", i, rpy[1]);

        // ROS 2: --qx --qy --qz --qw is x y z w, --x --y --z metres
        std::string s = fmt(RES_FMT_ROS2, r);
        size_t line = s.find("ros2 run tf2_ros static_transform_publisher");
        check(line != std::string::npos, "ros2 line", i, 0);
        Eigen::Quaterniond qr(after(s, "--qw ", line), after(s, "--qx ", line),
                              after(s, "--qy ", line), after(s, "--qz ", line));
        double er = (qr.toRotationMatrix() - R).cwiseAbs().maxCoeff();
        double qn = std::fabs(qr.norm() - 1);
        Eigen::Vector3d tr(after(s, "--x ", line), after(s, "--y ", line), after(s, "--z ", line));
        double etr = (tr * 1000 - t_mm).cwiseAbs().maxCoeff();
        worst_ros = std::fmax(worst_ros, er);
        check(er < 1e-9 && qn < 1e-12, "ros2 quaternion x y z w -> R", i, er);
        check(etr < 1e-9, "ros2 translation", i, etr);
        check(qr.w() >= 0, "ros2 qw >= 0", i, qr.w());
        check(s.find(i % 2 ? "--frame-id tool0 --child-frame-id camera_link"
                           : "--frame-id base_link --child-frame-id camera_link") !=
                  std::string::npos, "ros2 default frames", i, 0);

        // matrix (mm and m)
        for (int m = 0; m < 2; m++) {
            r.units_out_m = m;
            std::string mx = fmt(RES_FMT_MATRIX, r);
            const char *c = mx.c_str();
            while (*c == '#') c = std::strchr(c, '\n') + 1;
            Eigen::Matrix4d T;
            char *e;
            for (int k = 0; k < 16; k++) {
                T(k / 4, k % 4) = std::strtod(c, &e);
                c = e;
            }
            double em = (T.block<3, 3>(0, 0) - R).cwiseAbs().maxCoeff();
            double emt = (T.block<3, 1>(0, 3) * (m ? 1000.0 : 1.0) - t_mm).cwiseAbs().maxCoeff();
            check(em < 1e-9 && emt < 1e-9 && T(3, 3) == 1 && T(3, 0) == 0, "matrix", i,
                  std::fmax(em, emt));
        }
        r.units_out_m = 0;

        // fs100: 3 decimals mm, 4 decimals deg, R = Rz Ry Rx
        std::string f = fmt(RES_FMT_FS100, r);
        double fx = after(f, "\nX "), fy = after(f, "\nY "), fz = after(f, "\nZ ");
        double frx = after(f, "\nRx "), fry = after(f, "\nRy "), frz = after(f, "\nRz ");
        Eigen::Matrix3d Rf = (Eigen::AngleAxisd(frz * deg, Eigen::Vector3d::UnitZ()) *
                              Eigen::AngleAxisd(fry * deg, Eigen::Vector3d::UnitY()) *
                              Eigen::AngleAxisd(frx * deg, Eigen::Vector3d::UnitX()))
                                 .toRotationMatrix();
        double ef = (Rf - R).cwiseAbs().maxCoeff();
        double eft = (Eigen::Vector3d(fx, fy, fz) - t_mm).cwiseAbs().maxCoeff();
        worst_fs = std::fmax(worst_fs, ef);
        // rounding: 0.5e-4 deg per angle -> at most 3 * 0.5e-4 deg in any entry of R
        check(ef < 3 * 0.5e-4 * deg + 1e-12, "fs100 angles within rounding", i, ef);
        check(eft <= 0.0005 + 1e-9, "fs100 xyz within rounding", i, eft);
    }
    // refusals write nothing
    {
        double X[8] = {1, 0, 0, 0, 0, 0, 0, 0};
        res_fmt_result r;
        res_fmt_result_init(&r, MDQ_EYE_TO_HAND, X);
        char *s = nullptr, why[300] = "";
        r.status = "ambiguous";
        check(res_fmt_string(RES_FMT_ROS2, &r, &s, why, sizeof why) == -1 && !s && why[0],
              "ambiguous refused", 0, 0);
        r.status = "weak";
        r.child_frame = "camera link";
        check(res_fmt_string(RES_FMT_URDF, &r, &s, why, sizeof why) == -1 && !s,
              "frame with a space refused", 0, 0);
        r.child_frame = "cam\"era";
        check(res_fmt_string(RES_FMT_YAML, &r, &s, why, sizeof why) == -1 && !s,
              "frame with a quote refused", 0, 0);
        r.child_frame = "camera_link";
        check(res_fmt_string(RES_FMT_JSON, &r, &s, why, sizeof why) == -1 && !s,
              "json refused by the formatter", 0, 0);
        X[0] = 2;
        res_fmt_result_init(&r, MDQ_EYE_TO_HAND, X);
        check(res_fmt_string(RES_FMT_MATRIX, &r, &s, why, sizeof why) == -1 && !s,
              "non-unit X refused", 0, 0);
        double big[8] = {1, 0, 0, 0, 0, 2e6, 0, 0};   // 4000 m
        res_fmt_result_init(&r, MDQ_EYE_TO_HAND, big);
        check(res_fmt_string(RES_FMT_FS100, &r, &s, why, sizeof why) == -1 && !s,
              "fs100 out of range refused", 0, 0);
    }
    // tiny values: YAML 1.1 (PyYAML) reads "1e-07" as a string, so every exponent form
    // carries a '.' ("1.0e-07"); zero is "0.0", never "-0"
    {
        double q[4] = {1, 1e-7, 0, -0.0}, t[3] = {1e-6, -0.0, 2}, X[8];
        mdq_dq_from_qt(q, t, X);
        res_fmt_result r;
        res_fmt_result_init(&r, MDQ_EYE_TO_HAND, X);
        std::string y = fmt(RES_FMT_YAML, r) + fmt(RES_FMT_EASY_HANDEYE, r);
        int bad = 0, exps = 0;
        for (size_t p = y.find("e-"); p != std::string::npos; p = y.find("e-", p + 1)) {
            size_t b = y.find_last_of(" [,", p);
            std::string tok = y.substr(b + 1, p - b - 1);
            if (tok.empty() || !std::isdigit((unsigned char)tok.back())) continue;
            exps++;
            if (tok.find('.') == std::string::npos) bad++;
        }
        check(exps > 0 && bad == 0, "exponent numbers carry a '.'", 0, bad);
        check(y.find(" -0.0") == std::string::npos && y.find("[-0.0") == std::string::npos,
              "no negative zero", 0, 0);
    }
    std::printf("%d checks, %d failures; worst R error: urdf %.3g, ros2 %.3g, fs100 %.3g "
                "(rounding bound %.3g)\n", checks, failures, worst_urdf, worst_ros, worst_fs,
                3 * 0.5e-4 * deg);
    return failures ? 1 : 0;
}
