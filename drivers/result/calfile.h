/*
 * calfile.h - the one reader of a stored calibration: mdq-calibrate's JSON (--format json)
 * or mdqd's --result (an array of such objects, one per calibration, each with "camera" and
 * "group"). Used by mdq-plan (--guess-x-json), mdq-calibrate --reference and mdqd
 * --reference. C99 over libmdq.
 *
 * Bounded: at most RES_CALFILE_MAX_BYTES of input, nesting at most RES_CALFILE_MAX_DEPTH;
 * the whole document is checked to be JSON (RFC 8259 grammar; no comments, no trailing
 * commas) before any member is read, so a truncated or corrupted file is refused, never
 * half-read. Every refusal returns -1 with a one-line reason in err (no newline).
 *
 * Members read (of the chosen object; absent or null members leave have_* 0):
 *   setup, status, message, units_in / robot_units / cam_units, camera, group,
 *   dual_quaternion (X, unit, mm; required), Y_dual_quaternion,
 *   sigma_rotation_rad, sigma_translation_mm, cov_X (36 numbers, when a writer prints it),
 *   noise_rotation_rad, noise_translation_mm, robot_noise_rotation_rad,
 *   robot_noise_translation_mm, covariance_factor, covariance_scale,
 *   repeat_factor_rotation, repeat_factor_translation, samples, scale_mode + camera_scale.
 *
 * The camera scale: a calibration made with --scale estimate read its camera translations
 * as s t_cam; everything that tests new camera poses against it applies the same s through
 * res_calfile_camera_pose (mdq-calibrate --reference, mdqd's drift test) or, on the board
 * model, camera_scale itself (mdq-verify: the board's corners s times the nominal ones).
 */
#ifndef RES_CALFILE_H
#define RES_CALFILE_H

#include <stddef.h>

#include "drift.h"
#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RES_CALFILE_MAX_BYTES (1u << 22) /* 4 MiB: a --result of many calibrations */
#define RES_CALFILE_MAX_DEPTH 32
#define RES_CALFILE_TEXT 64 /* string members are cut to this - 1 bytes */

typedef struct {
    char setup[RES_CALFILE_TEXT]; /* "eye-to-hand" / "eye-in-hand"; "" when absent */
    int have_setup;               /* 1: setup parsed into setup_id */
    mdq_setup setup_id;
    char status[RES_CALFILE_TEXT];       /* "ok", "weak", ...; "" when absent */
    char robot_units[16], cam_units[16]; /* as written; "" when absent */
    char camera[RES_CALFILE_TEXT];       /* mdqd --result; "" otherwise */
    int group;                           /* mdqd --result; 0 otherwise */
    double X[8];                         /* unit, normalised, translation in mm */
    double Y[8];                         /* have_y */
    int have_y;
    double sigma_rotation_rad, sigma_translation_mm; /* have_sigma: both finite, >= 0 */
    int have_sigma;
    double cov_X[36]; /* have_cov_x: (phi_x rad, rho_x mm), row-major */
    int have_cov_x;
    double noise_rotation_rad, noise_translation_mm; /* have_noise: both finite, > 0 */
    int have_noise;
    double robot_noise_rotation_rad, robot_noise_translation_mm; /* 0 when null */
    double covariance_factor;                                    /* 1 when null */
    double covariance_scale;                                     /* 0 when null */
    double repeat_factor_rotation, repeat_factor_translation;    /* 1 when null */
    int samples;                                                 /* -1 when absent */
    double camera_scale; /* s on the camera translations X was solved with: camera_scale of a
                            "scale_mode": "estimate" result; 1 otherwise (absent, null,
                            check's measurement beside an X at s = 1) */
} res_calfile;

/* Parse text[0..len) (need not be NUL-terminated). camera NULL or "": the object itself, or
   the first element of an array; else the element whose "camera" is camera (an object
   without "camera" is accepted for any camera). name labels err ("FILE"). 0, or -1 with
   "name: reason" in err: not JSON (line N), nested too deep, no such camera, no unit
   "dual_quaternion". */
int res_calfile_parse(const char *text, size_t len, const char *name, const char *camera,
                      res_calfile *out, char *err, size_t errlen);

/* res_calfile_parse of the file at path: also "cannot open", "larger than N bytes". */
int res_calfile_read(const char *path, const char *camera, res_calfile *out, char *err,
                     size_t errlen);

/* Whether c can serve as a reference for new data: status "ok" or "weak", sigma, noise model
   and Y present, the setup (when c has one) equal to setup, the input units (when non-NULL
   and c has them) equal to robot_units / cam_units. 0, or -1 with "name: reason" in err:
   "a reference without sigma", "status S is not usable", "is eye-in-hand, not eye-to-hand",
   "units m / m, not mm / mm". */
int res_calfile_check_reference(const res_calfile *c, const char *name, mdq_setup setup,
                                const char *robot_units, const char *cam_units, char *err,
                                size_t errlen);

/* T_cam_target as a calibration with camera_scale (res_calfile.camera_scale) read it: its
   translation times camera_scale (the one place the stored scale is applied to camera
   poses). MDQ_OK, MDQ_E_NULL, MDQ_E_RANGE (camera_scale not > 0), or the pose's error. */
mdq_status res_calfile_camera_pose(double camera_scale, const double T_cam_target[8],
                                   double out[8]);

/* The drift test's reference (lib/drift.h) of a checked c: X, Y, cov_X (c's, else from
   sigma; cov_Y from sigma), the noise model, covariance_factor and robot_noise_* squared.
   MDQ_OK or mdq_drift_reference_from_sigma's error. */
mdq_status res_calfile_drift_reference(const res_calfile *c, mdq_setup setup,
                                       mdq_drift_reference *dest);

#ifdef __cplusplus
}
#endif
#endif /* RES_CALFILE_H */
