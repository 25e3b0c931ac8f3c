/*
 * verify_model.h - mdq-verify's prediction and its consistency rule: the board corners a
 *                  calibration predicts for a robot pose, their covariance, and the test of
 *                  the detected corners against them (docs/mdq-verify.md "The rule").
 *                  C++17 on OpenCV (drivers/vision's board model); no I/O.
 *
 * FRAMES AND UNITS: lib/mdq.h's. X = T_robot_cam (eye-to-hand) or T_ee_cam (eye-in-hand),
 * Y = T_ee_target or T_robot_target, E = T_robot_ee, all unit dual quaternions in mm. The
 * predicted board pose is lib/refine.h's model:
 *     eye-to-hand  C = X^-1 E Y          eye-in-hand  C = X^-1 E^-1 Y      (C = T_cam_board)
 * PERTURBATIONS (docs/lib/refine.md's, all on the right): a pose T = (R, t) becomes
 * (R Exp(phi), t + R rho), phi rad, rho mm. cov_X, cov_Y are over (phi, rho) of X and Y;
 * the station noise is a perturbation of C itself (refine's per-sample residual), per axis.
 * PIXELS: distorted, OpenCV's convention (mdq-detect's --corners).
 */
#ifndef MDQ_VERIFY_MODEL_H
#define MDQ_VERIFY_MODEL_H

#include "board.h"

#include <string>
#include <vector>

namespace mdq
{

/* What a calibration says about itself, as the rule uses it (tools/verify_cal.h fills it). */
struct VerifyCal {
    bool eye_in_hand = false;
    double X[8] = {1, 0, 0, 0, 0, 0, 0, 0};
    double Y[8] = {1, 0, 0, 0, 0, 0, 0, 0};
    double cov_X[6][6] = {}; /* (phi rad, rho mm) of X */
    double cov_Y[6][6] = {}; /* the same of Y */
    double station_rad = 0;  /* per-axis std of a station's C, rad */
    double station_mm = 0;   /* and mm */
    double det_factor = 1;   /* k (>= 1) on the detector's corner variance */
    double camera_scale = 1; /* s the calibration read camera translations with (calfile.h):
                                the board's corners are s times the board file's */
};

/* One detected corner: its board point and where the detector put it. */
struct VerifyCorner {
    int id = 0, corner = 0;     /* board id, corner 0-3 (board.h CORNER ORDER) */
    double board_m[3] = {};     /* board frame, m */
    double detected_px[2] = {}; /* distorted pixels */
    double det_var_px2 = 0;     /* detector variance per coordinate, px^2 */
    /* outputs of verify_evaluate */
    double predicted_px[2] = {};
    double error_px = 0; /* |detected - predicted| */
    double error_mm = 0; /* at the board: the detected pixel's ray on the
                                        predicted board plane vs the corner, mm; NaN when
                                        the ray misses the plane */
};

/* The test's outcome (docs/mdq-verify.md "The rule"). */
struct VerifyResult {
    int corners = 0;
    double rms_px = 0, max_px = 0; /* over the corners */
    double rms_mm = 0, max_mm = 0;
    double predicted_rms_px = 0; /* sqrt(tr(S) / N): the RMS the model expects */
    double dof = 0;              /* nu of the scaled chi-square (Satterthwaite) */
    double threshold_px = 0;     /* the bound on rms_px at the false-alarm rate */
    double false_alarm = 0;      /* the rate the bound was set for */
    bool consistent = false;
    int outside = 0;                      /* predicted corners outside the image */
    double q_cam_board[4] = {1, 0, 0, 0}; /* the predicted board pose */
    double t_cam_board_m[3] = {};
    double trace_S_px2 = 0; /* tr(S), px^2: for pooling several images */
};

/* Predicted T_cam_board (q {w,x,y,z}, w >= 0, t in m) for robot pose E; false when a pose
   is not a unit dual quaternion. */
bool verify_predict(const VerifyCal &cal, const double E[8], double q[4], double t_m[3]);

/* Predicts every corner, propagates cal's covariances to their pixels (central differences
   through the projection with K's distortion) and tests the errors at `false_alarm` (0, 0.5).
   false + *err (one line) when a predicted corner is behind the camera (z <= 0) or no
   corner is given; *res is filled otherwise. */
bool verify_evaluate(const VerifyCal &cal, const mdq_intrinsics &K, const double E[8],
                     double false_alarm, std::vector<VerifyCorner> *corners, VerifyResult *res,
                     std::string *err);

/* The p-quantile (0 < p < 1) of a chi-square with nu > 0 degrees of freedom (not whole
   numbers too): bisection on the regularised incomplete gamma function. */
double verify_chi2_quantile(double nu, double p);
/* P(chi-square(nu) > x), x >= 0. */
double verify_chi2_tail(double nu, double x);

} // namespace mdq

#endif /* MDQ_VERIFY_MODEL_H */
