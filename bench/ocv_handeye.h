// ocv_handeye.h - OpenCV's cv::calibrateHandEye on mdq's pose pairs, for the benches that
// compare against it (mdq-bench, mdq-fourdof-bench).
//
// Inputs     E: robot poses T_robot_ee, C: camera poses T_cam_target (pairs, same order).
//            Eye-in-hand: gripper2base = E, target2cam = C, the result cam2gripper = X.
//            Eye-to-hand: E^-1 is passed as gripper2base; the result is then T_robot_cam = X.
// Methods    k = 0..4: Tsai, Park, Horaud, Andreff, Daniilidis (ocv_handeye_name).
#ifndef MDQ_BENCH_OCV_HANDEYE_H
#define MDQ_BENCH_OCV_HANDEYE_H

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <vector>

enum { OCV_HANDEYE_METHODS = 5 };
extern const char *const ocv_handeye_name[OCV_HANDEYE_METHODS];

// OpenCV's input vectors, built once so that a timed loop measures calibrateHandEye alone.
struct OcvHandEyeIn {
    std::vector<cv::Mat> Rg, tg, Rc, tc;
};
OcvHandEyeIn ocv_handeye_inputs(const std::vector<Eigen::Isometry3d> &E,
                                const std::vector<Eigen::Isometry3d> &C, bool eye_to_hand);

// X of method k. false when OpenCV throws or returns no result (X untouched), or when X is
// not finite (X holds it: Daniilidis sometimes returns NaN).
bool ocv_handeye(const OcvHandEyeIn &in, int k, Eigen::Isometry3d &X);

#endif
