/* plan.h - how well stations would fix X before any is visited, and which to visit. A
 * station is its predicted T_cam_target, with per-axis camera noise (rad, caller's unit)
 * in the target frame; parameters (phi_x, rho_x, phi_y, rho_y) as in refine.h. Model:
 * docs/lib/plan.md. */
#ifndef MDQ_PLAN_H
#define MDQ_PLAN_H

#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MDQ_PLAN_NP 12   /* parameters: phi_x, rho_x, phi_y, rho_y (3 each) */

/* info (12x12 row-major, caller-initialised, e.g. zero or a prior) += J_i^T W_i J_i of one
   station with predicted T_cam_target (unit, checked) and per-axis noise sigmas (> 0).
   Errors: MDQ_E_NULL, MDQ_E_NONFINITE, MDQ_E_RANGE, MDQ_E_NOT_UNIT; info unchanged then. */
mdq_status mdq_plan_info_add(const double T_cam_target[8], double sigma_rotation_rad,
                             double sigma_translation, double info[MDQ_PLAN_NP * MDQ_PLAN_NP]);
    /* stack: 1336 B */

typedef struct {
    double info_X[36];          /* X's marginal information (phi_x, rho_x), 6x6 row-major */
    double cov_X[36];           /* its inverse */
    double sigma_rotation_rad;  /* sqrt(trace of cov_X's rotation block), rad */
    double sigma_translation;   /* sqrt(trace of its translation block), caller's unit */
    double logdet_info_X;       /* log det info_X: the D-optimal criterion */
} mdq_plan_sigma;

/* X's marginal error bars (Y a nuisance: info_X = the Schur complement of the Y block) from
   a 12x12 information. MDQ_E_DEGENERATE when the Y block or info_X is not positive
   definite (X not observable from these stations; e.g. < 3 stations, or all rotations
   about one axis). */
mdq_status mdq_plan_x_sigma(const double info[MDQ_PLAN_NP * MDQ_PLAN_NP], mdq_plan_sigma *out);
    /* stack: 1096 B */

/* Which criterion mdq_plan_select maximises over the chosen stations' information:
     MDQ_PLAN_D_OPTIMAL  log det info_X (unit-invariant: no weighting of rad against mm);
     MDQ_PLAN_A_OPTIMAL  -(sigma_rotation_rad^2 / scale_rotation_rad^2 + sigma_translation^2 /
                         scale_translation^2): the expected squared error itself. */
typedef enum { MDQ_PLAN_D_OPTIMAL = 0, MDQ_PLAN_A_OPTIMAL = 1 } mdq_plan_criterion;

typedef struct {
    mdq_plan_criterion criterion;  /* default MDQ_PLAN_D_OPTIMAL */
    int max_passes;                /* exchange passes after the greedy start (10, >= 0) */
    double scale_rotation_rad;     /* A-optimal weights (1e-3 rad, 1.0 length unit), > 0 */
    double scale_translation;
} mdq_plan_select_options;

mdq_status mdq_plan_select_options_default(mdq_plan_select_options *opt); /* stack: 8 B */

/* Choose n of m candidates (T_cam_target[m], sigmas[m]) maximising the criterion of
   info0 (a prior, e.g. tiny * I) + their information: greedy, then <= max_passes exchange
   passes; opt NULL: defaults. Out: chosen[n] distinct indices, *score (nullable).
   Time ~ m n (1 + max_passes) x 2000 flops. Errors: MDQ_E_NULL, MDQ_E_RANGE (n < 1,
   n > m, options), MDQ_E_DEGENERATE (no candidate gives a finite score). */
mdq_status mdq_plan_select(const double (*T_cam_target)[8], const double *sigma_rotation_rad,
                           const double *sigma_translation, int m, int n,
                           const double info0[MDQ_PLAN_NP * MDQ_PLAN_NP],
                           const mdq_plan_select_options *opt, int *chosen, double *score);
    /* stack: 5616 B */

/* Visit order of n robot poses (T_robot_ee) starting at `start`: nearest neighbour, then
   2-opt on the open path, cost |dt| + mm_per_rad * rotation angle (a stand-in for joint
   motion: no kinematics is known). order[n] receives a permutation of 0..n-1.
   mdq_plan_path_length: that cost of start -> poses in `order` (NULL: 0..n-1). */
mdq_status mdq_plan_order(const double start[8], const double (*T_robot_ee)[8], int n,
                          double mm_per_rad, int *order); /* stack: 800 B */
mdq_status mdq_plan_path_length(const double start[8], const double (*T_robot_ee)[8],
                                const int *order, int n, double mm_per_rad, double *cost);
    /* stack: 720 B */

/* Factors (rotation, translation) of mdq's detector's board-pose error at distance_mm,
   relative to its error at 0.5 m, for a board of tag_size_mm seen at focal_px: the default
   noise model of a station (table and scaling: docs/lib/plan.md); a caller may replace it
   with its own measurements. */
mdq_status mdq_plan_vision_noise_scale(double distance_mm, double tag_size_mm, double focal_px,
                                       double *scale_rotation, double *scale_translation);
    /* stack: 352 B */

#ifdef __cplusplus
}
#endif
#endif /* MDQ_PLAN_H */
