// verify_cal.cpp - mdq-verify's calibration (verify_cal.h), read by drivers/result/calfile.h.
#include "verify_cal.h"

#include "calfile.h"

#include <cmath>

namespace mdq
{

namespace
{

// An isotropic 6x6 (phi, rho) covariance whose rotation and translation parts have RMS
// magnitudes sigma_rad and sigma_mm (refine.h: sigma = sqrt(trace) of each block).
void iso_cov(double sigma_rad, double sigma_mm, double cov[6][6])
{
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++) cov[i][j] = 0;
    for (int i = 0; i < 3; i++) {
        cov[i][i] = sigma_rad * sigma_rad / 3;
        cov[3 + i][3 + i] = sigma_mm * sigma_mm / 3;
    }
}

// The noise of one station (docs/mdq-verify.md "The rule"): a weighted fit (the samples
// carried covariances) splits it into the robot's term and a factor k on the camera's, an
// unweighted one states it whole (camera included).
void noise_model(const res_calfile &c, VerifyCal *cal)
{
    bool weighted = c.covariance_scale > 0;
    cal->det_factor = weighted && c.covariance_factor >= 1 ? c.covariance_factor : 1;
    if (weighted) {
        cal->station_rad = c.robot_noise_rotation_rad;
        cal->station_mm = c.robot_noise_translation_mm;
    } else if (c.have_noise) {
        cal->station_rad = c.noise_rotation_rad;
        cal->station_mm = c.noise_translation_mm;
    }
}

} // namespace

bool verify_load_calibration(const std::string &path, const std::string &camera,
                             const std::string &want_setup, VerifyCal *cal, std::string *setup,
                             std::string *err)
{
    res_calfile c;
    char e[512];
    if (res_calfile_read(path.c_str(), camera.c_str(), &c, e, sizeof e) != 0)
        return *err = e, false;
    mdq_setup s = c.have_setup ? c.setup_id : MDQ_EYE_TO_HAND;
    if (!want_setup.empty()) s = want_setup == "eye-in-hand" ? MDQ_EYE_IN_HAND : MDQ_EYE_TO_HAND;
    if (res_calfile_check_reference(&c, path.c_str(), s, nullptr, nullptr, e, sizeof e) != 0)
        return *err = e, false;
    if (!c.have_y)
        return *err = path + ": no unit \"Y_dual_quaternion\": mdq-verify needs the board's pose "
                             "Y (an mdq-calibrate result of the refined method)",
               false;
    for (int k = 0; k < 8; k++) {
        cal->X[k] = c.X[k];
        cal->Y[k] = c.Y[k];
    }
    if (c.have_cov_x)
        for (int i = 0; i < 36; i++) cal->cov_X[i / 6][i % 6] = c.cov_X[i];
    else iso_cov(c.sigma_rotation_rad, c.sigma_translation_mm, cal->cov_X);
    // Y's error bars are not in the file: taken as X's (docs/mdq-verify.md "The rule").
    iso_cov(c.sigma_rotation_rad, c.sigma_translation_mm, cal->cov_Y);
    noise_model(c, cal);
    cal->camera_scale = c.camera_scale;
    cal->eye_in_hand = s == MDQ_EYE_IN_HAND;
    *setup = s == MDQ_EYE_IN_HAND ? "eye-in-hand" : "eye-to-hand";
    return true;
}

} // namespace mdq
