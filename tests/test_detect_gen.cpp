// test_detect_gen - rendered images of known robot stations for the end-to-end test.
//
// Eye-to-hand: the camera is fixed (X = T_robot_cam), the board rides on the flange
// (Y = T_ee_target), T_cam_target_i = X^-1 T_robot_ee_i Y. Writes into OUTDIR:
//   <stamp_us>.png        the camera image of station i (stamp_us = 1000000 + 100000 i)
//   robot.csv             image,stamp_us,robot_x..robot_z (mm),robot_qw..robot_qz
//   truth.txt             X as "qw qx qy qz x_mm y_mm z_mm"
// usage: test_detect_gen BOARD.yaml INTRINSICS.yaml OUTDIR N [SEED [DMIN_M DMAX_M]]
//   DMIN_M DMAX_M: the board centre's distance range (default 0.5 0.8 m; uniform)
#include "board.h"
#include "tagrender.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

namespace {

struct Pose {
    cv::Matx33d R;
    cv::Vec3d t;  // m
    Pose operator*(const Pose &b) const { return {R * b.R, R * b.t + t}; }
    Pose inv() const { return {R.t(), -(R.t() * t)}; }
};

Pose make(cv::Vec3d rvec, cv::Vec3d t)
{
    Pose p;
    cv::Rodrigues(rvec, p.R);
    p.t = t;
    return p;
}

void q_of(const cv::Matx33d &R, double q[4])
{
    cv::Vec3d r;
    cv::Rodrigues(R, r);
    double a = cv::norm(r);
    cv::Vec3d ax = a > 1e-15 ? r / a : cv::Vec3d(1, 0, 0);
    q[0] = std::cos(a / 2);
    for (int i = 0; i < 3; i++) q[i + 1] = ax[i] * std::sin(a / 2);
}

}  // namespace

int main(int argc, char **argv)
{
    if (argc < 5) {
        std::fprintf(stderr, "usage: test_detect_gen BOARD INTRINSICS OUTDIR N [SEED [DMIN_M DMAX_M]]\n");
        return 2;
    }
    char err[256];
    mdq_board b;
    mdq_intrinsics K;
    if (mdq_board_load(argv[1], &b, err, sizeof err) ||
        mdq_board_intrinsics_load(argv[2], &K, err, sizeof err)) {
        std::fprintf(stderr, "test_detect_gen: %s\n", err);
        return 1;
    }
    std::string out = argv[3];
    int n = std::atoi(argv[4]);
    std::mt19937_64 rng(argc > 5 ? std::atoi(argv[5]) : 3);
    double dmin = argc > 7 ? std::atof(argv[6]) : 0.5, dmax = argc > 7 ? std::atof(argv[7]) : 0.8;
    if (!(dmin > 0.1 && dmax >= dmin && dmax < 10)) {
        std::fprintf(stderr, "test_detect_gen: distances must satisfy 0.1 < DMIN <= DMAX < 10 m\n");
        return 2;
    }
    std::uniform_real_distribution<double> U(-1, 1);
    mdq::BoardPattern pat;
    std::string e;
    if (!pat.init(b, &e)) return 1;

    // Camera 1.2 m in front of the robot looking back at it; board 80 mm off the flange.
    Pose X = make(cv::Vec3d(0.3, 2.9, 0.1), cv::Vec3d(1.2, 0.15, 0.6));
    Pose Y = make(cv::Vec3d(0.1, -0.2, 0.05), cv::Vec3d(-0.15, -0.15, 0.08));
    double p = b.tag_size * (1 + b.tag_spacing);
    cv::Vec3d cb((b.cols - 1) * p / 2 + b.tag_size / 2, (b.rows - 1) * p / 2 + b.tag_size / 2, 0);

    FILE *csv = std::fopen((out + "/robot.csv").c_str(), "w");
    if (!csv) return 1;
    std::fprintf(csv, "image,stamp_us,robot_x,robot_y,robot_z,robot_qw,robot_qx,robot_qy,robot_qz\n");
    for (int i = 0; i < n; i++) {
        // Board in view: centre at DMIN..DMAX m, tilted up to 35 deg about a random axis.
        double d = dmin + (dmax - dmin) * (0.5 + 0.5 * U(rng));
        double tilt = 35 * M_PI / 180 * (0.3 + 0.7 * (0.5 + 0.5 * U(rng))), az = M_PI * U(rng);
        cv::Vec3d rv = cv::Vec3d(std::cos(az), std::sin(az), 0) * tilt + cv::Vec3d(0, 0, 0.5 * U(rng));
        cv::Matx33d R;
        cv::Rodrigues(rv, R);
        cv::Vec3d C(0.04 * U(rng), 0.03 * U(rng), d);
        Pose T_cam_target{R, C - R * cb};
        Pose T_robot_ee = X * T_cam_target * Y.inv();
        double q[4], qe[4], t[3];
        q_of(T_cam_target.R, q);
        for (int k = 0; k < 3; k++) t[k] = T_cam_target.t[k];
        mdq::CameraRenderOptions ro;
        ro.seed = 100 + i;
        cv::Mat img = mdq::render_camera_image(pat, K, q, t, ro);
        long long stamp = 1000000 + 100000LL * i;
        std::string name = out + "/" + std::to_string(stamp) + ".png";
        if (!cv::imwrite(name, img)) return 1;
        q_of(T_robot_ee.R, qe);
        std::fprintf(csv, "%s,%lld,%.6f,%.6f,%.6f,%.12f,%.12f,%.12f,%.12f\n", name.c_str(), stamp,
                     T_robot_ee.t[0] * 1000, T_robot_ee.t[1] * 1000, T_robot_ee.t[2] * 1000, qe[0],
                     qe[1], qe[2], qe[3]);
    }
    std::fclose(csv);
    double qx[4];
    q_of(X.R, qx);
    FILE *tf = std::fopen((out + "/truth.txt").c_str(), "w");
    if (!tf) return 1;
    std::fprintf(tf, "%.12f %.12f %.12f %.12f %.6f %.6f %.6f\n", qx[0], qx[1], qx[2], qx[3],
                 X.t[0] * 1000, X.t[1] * 1000, X.t[2] * 1000);
    std::fclose(tf);
    return 0;
}
