// ocv_handeye.cpp - OpenCV's cv::calibrateHandEye on mdq's pose pairs (contract:
// ocv_handeye.h).
#include "ocv_handeye.h"

#include <opencv2/calib3d.hpp>

const char *const ocv_handeye_name[OCV_HANDEYE_METHODS] = {"Tsai", "Park", "Horaud", "Andreff",
                                                           "Daniilidis"};

static const cv::HandEyeCalibrationMethod methods[OCV_HANDEYE_METHODS] = {
    cv::CALIB_HAND_EYE_TSAI, cv::CALIB_HAND_EYE_PARK, cv::CALIB_HAND_EYE_HORAUD,
    cv::CALIB_HAND_EYE_ANDREFF, cv::CALIB_HAND_EYE_DANIILIDIS};

static cv::Mat cvmat(const Eigen::Matrix3d &R)
{
    cv::Mat m(3, 3, CV_64F);
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) m.at<double>(r, c) = R(r, c);
    return m;
}

static cv::Mat cvvec(const Eigen::Vector3d &t)
{
    cv::Mat m(3, 1, CV_64F);
    for (int r = 0; r < 3; r++) m.at<double>(r, 0) = t[r];
    return m;
}

OcvHandEyeIn ocv_handeye_inputs(const std::vector<Eigen::Isometry3d> &E,
                                const std::vector<Eigen::Isometry3d> &C, bool eye_to_hand)
{
    OcvHandEyeIn in;
    for (size_t i = 0; i < E.size(); i++) {
        Eigen::Isometry3d G = eye_to_hand ? E[i].inverse() : E[i];
        in.Rg.push_back(cvmat(G.linear()));
        in.tg.push_back(cvvec(G.translation()));
        in.Rc.push_back(cvmat(C[i].linear()));
        in.tc.push_back(cvvec(C[i].translation()));
    }
    return in;
}

bool ocv_handeye(const OcvHandEyeIn &in, int k, Eigen::Isometry3d &X)
{
    cv::Mat R, t;
    try {
        cv::calibrateHandEye(in.Rg, in.tg, in.Rc, in.tc, R, t, methods[k]);
    } catch (const cv::Exception &) {
        return false;
    }
    if (R.empty() || t.empty()) return false;
    Eigen::Matrix3d M;
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) M(r, c) = R.at<double>(r, c);
    X = Eigen::Isometry3d::Identity();
    X.linear() = M;
    X.translation() = Eigen::Vector3d(t.at<double>(0), t.at<double>(1), t.at<double>(2));
    return M.allFinite() && X.translation().allFinite();
}
