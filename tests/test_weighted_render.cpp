// test_weighted_render - weighted vs unweighted refinement on a mixed-distance RENDERED set
// with truth (on images): eye-to-hand cells of 10 stations, the 0.45 m board at
// 0.4-2.0 m and tilts 0-60 deg, each image rendered (blur 0.7 px, noise 1.5 grey levels)
// and run through the detector as mdq-detect runs it, so every pose carries the detector's
// OWN covariance (board.h POSE COVARIANCE). Per cell: refined = mdq_refine_solve on the PnP
// poses (mdq_refine_add, estimated common variances), weighted = the same poses through
// mdq_refine_add_cov. Checks:
//   1. every pose has a covariance and every weighted solve used them (weighted = 1);
//   2. in aggregate (RMS over the cells) the weighted X error is below the unweighted one,
//      for the rotation and for the translation;
//   3. the weighted sigma is sane: RMS over the cells of err / sigma in 0.4-2.0 for both
//      (the bench's goal band is 0.7-1.4 over many more cells; 4 cells only bound it
//      loosely), and cov_scale finite and positive.
// usage: test_weighted_render [cells (default 4)]
#include "check.h"
#include "reproj_sim.h"

#include <cstdlib>

#ifndef MDQ_SOURCE_DIR
#define MDQ_SOURCE_DIR "."
#endif

using namespace rsim;

int main(int argc, char **argv)
{
    mdq_board board;
    mdq_intrinsics K;
    char err[256];
    if (load_scene(MDQ_SOURCE_DIR, &board, &K, err, sizeof err)) {
        std::printf("FAIL: %s\n", err);
        return 1;
    }
    const int cells = argc > 1 ? std::atoi(argv[1]) : 4;
    Renderer R;
    CHECK(R.init(board), "renderer");
    std::mt19937_64 rng(14);
    double u_r2 = 0, u_t2 = 0, w_r2 = 0, w_t2 = 0, zr2 = 0, zt2 = 0;
    int n = 0, poses = 0, with_cov = 0;
    for (int k = 0; k < cells; k++) {
        Cell c = make_cell(MDQ_EYE_TO_HAND, board, K, 10, 400, 2000, 60 * M_PI / 180, rng);
        for (size_t i = 0; i < c.st.size(); i++) {
            R.corners(board, K, &c.st[i], 7000 + 100 * k + i);
            poses += c.st[i].pose_ok;
            with_cov += c.st[i].pose_ok && c.st[i].has_cov;
        }
        mdq_refine_result ru, rw;
        int ncov = 0;
        if (refine(c, &ru) != 0 || refine_cov(c, &rw, &ncov) != 0) {
            CHECK(false, "cell %d: a solve failed", k);
            continue;
        }
        CHECK(rw.weighted == 1, "cell %d: the weighted solve did not use the covariances (%d "
              "of the poses had one)", k, ncov);
        CHECK(ru.weighted == 0, "cell %d: the plain solve says weighted", k);
        CHECK(rw.sigma_valid && ru.sigma_valid, "cell %d: no sigma", k);
        CHECK(std::isfinite(rw.cov_scale) && rw.cov_scale > 0, "cell %d: cov_scale %g", k,
              rw.cov_scale);
        if (!rw.sigma_valid || !ru.sigma_valid) continue;
        double ur, ut, wr, wt;
        x_error(ru.X, c.X, &ur, &ut);
        x_error(rw.X, c.X, &wr, &wt);
        std::printf("  cell %d: unweighted %.5f deg %.4f mm, weighted %.5f deg %.4f mm (sigma "
                    "%.5f deg %.4f mm), cov_scale %.2f\n", k, ur * 180 / M_PI, ut,
                    wr * 180 / M_PI, wt, rw.sigma_rotation_rad * 180 / M_PI,
                    rw.sigma_translation, rw.cov_scale);
        u_r2 += ur * ur;
        u_t2 += ut * ut;
        w_r2 += wr * wr;
        w_t2 += wt * wt;
        zr2 += wr * wr / (rw.sigma_rotation_rad * rw.sigma_rotation_rad);
        zt2 += wt * wt / (rw.sigma_translation * rw.sigma_translation);
        n++;
    }
    CHECK(poses > 0 && with_cov == poses, "%d of %d poses carry a covariance", with_cov, poses);
    CHECK(n == cells, "%d of %d cells solved", n, cells);
    if (n > 0) {
        double ratio_r = std::sqrt(w_r2 / u_r2), ratio_t = std::sqrt(w_t2 / u_t2);
        double zr = std::sqrt(zr2 / n), zt = std::sqrt(zt2 / n);
        std::printf("%d cells, %d poses: RMS X error unweighted %.5f deg %.4f mm, weighted "
                    "%.5f deg %.4f mm (ratio %.2f, %.2f); weighted RMS err/sigma %.2f, %.2f\n",
                    n, poses, std::sqrt(u_r2 / n) * 180 / M_PI, std::sqrt(u_t2 / n),
                    std::sqrt(w_r2 / n) * 180 / M_PI, std::sqrt(w_t2 / n), ratio_r, ratio_t,
                    zr, zt);
        CHECK(ratio_r < 1, "weighted rotation error not below the unweighted (ratio %.2f)",
              ratio_r);
        CHECK(ratio_t < 1, "weighted translation error not below the unweighted (ratio %.2f)",
              ratio_t);
        CHECK(zr >= 0.4 && zr <= 2.0, "weighted RMS err/sigma rotation %.2f outside 0.4-2.0", zr);
        CHECK(zt >= 0.4 && zt <= 2.0, "weighted RMS err/sigma translation %.2f outside 0.4-2.0",
              zt);
    }
    std::printf("test_weighted_render: %d passed, %d failed\n", g_pass, g_fail);
    return g_fail != 0;
}
