// test_reproj - the reprojection method (drivers/vision/reproj.h) on stations
// with known X: boards at 0.4-2.0 m, tilts 0-60 deg, N = 8-12 per cell.
//   1. projected corners with Gaussian noise (many cells, fast): RMS over cells of
//      err / sigma in 0.7-1.4 for the rotation and the translation of X, both setups, and
//      RMS error below refined's (mdq_refine_solve on the PnP poses of the same corners);
//   2. rendered images through the detector (mdq-detect's path): error below refined's,
//      RMS err / sigma reported and in 0.5-1.4 (see the CHECK), every cell on the tag +
//      station rule (reproj.h Error bars) with a station term > 0 in most;
//   3. a station with a wrong robot pose is flagged; 2 % of the corners 15 px off are left
//      out and X stays within its error bar; a 1-tag station and a station without corners
//      are flagged, not fatal;
//   4. --refine-intrinsics: fx off by 0.5 % is recovered when the stations constrain it;
//   5. (in 1.) the tag part alone (sigma_*_sandwich) is present and calibrated too, every
//      cell is on the tag + station rule and its sigma is within 10 % of the iid rule's
//      on average (independent corners: the two rules agree).
// usage: test_reproj [rendered cells (default 6)]
#include "reproj_sim.h"

#include <cstdio>
#include <cstdlib>

#ifndef MDQ_SOURCE_DIR
#define MDQ_SOURCE_DIR "."
#endif

static int failures = 0;
#define CHECK(c, ...)                                                                 \
    do {                                                                              \
        if (!(c)) {                                                                   \
            std::printf("FAIL %s:%d: ", __FILE__, __LINE__);                          \
            std::printf(__VA_ARGS__);                                                 \
            std::printf("\n");                                                        \
            failures++;                                                               \
        }                                                                             \
    } while (0)

using namespace rsim;

namespace {

mdq_board board;
mdq_intrinsics K;

struct Acc {
    double ref_r2 = 0, ref_t2 = 0, rep_r2 = 0, rep_t2 = 0, zr2 = 0, zt2 = 0;
    double swr2 = 0, swt2 = 0;  // err / the diagnostic tag-clustered sandwich's sigma
    int n = 0, n_sw = 0, n_rule = 0, n_tau = 0;  // cells; on the tag + station rule; tau^2 > 0
    double iid_ratio = 0;       // sum of sigma_translation / sigma_translation_iid
    void print(const char *what) const
    {
        std::printf("%-34s cells %3d  RMS err X refined %.5f deg %.4f mm, reprojection %.5f "
                    "deg %.4f mm; RMS err/sigma rot %.2f trans %.2f\n", what, n,
                    std::sqrt(ref_r2 / n) * 180 / M_PI, std::sqrt(ref_t2 / n),
                    std::sqrt(rep_r2 / n) * 180 / M_PI, std::sqrt(rep_t2 / n),
                    std::sqrt(zr2 / n), std::sqrt(zt2 / n));
    }
};

// refined then reprojection on a cell; false when a solve failed
bool solve(const Cell &c, const mdq_reproj_options *opt, mdq_refine_result *rr,
           mdq_reproj_result *res, std::vector<mdq_reproj_station> *st,
           const mdq_intrinsics *Kin = nullptr)
{
    if (refine(c, rr) != 0) return false;
    std::vector<mdq_reproj_obs> obs;
    std::vector<double> E;
    corners_of(board, c, &obs, &E);
    st->resize(E.size() / 8);
    char err[256];
    int rc = mdq_reproj_solve(c.setup, reinterpret_cast<const double(*)[8]>(E.data()),
                              static_cast<int>(E.size() / 8), Kin ? Kin : &K, obs.data(),
                              static_cast<int>(obs.size()), rr->X, rr->Y, opt, res, st->data(),
                              err, sizeof err);
    if (rc != 0) std::printf("reproj: %s\n", err);
    return rc == 0;
}

void accumulate(Acc *a, const Cell &c, const mdq_refine_result &rr, const mdq_reproj_result &res)
{
    double er, et, fr, ft;
    x_error(rr.X, c.X, &fr, &ft);
    x_error(res.X, c.X, &er, &et);
    a->ref_r2 += fr * fr;
    a->ref_t2 += ft * ft;
    a->rep_r2 += er * er;
    a->rep_t2 += et * et;
    a->zr2 += er * er / (res.sigma_rotation_rad * res.sigma_rotation_rad);
    a->zt2 += et * et / (res.sigma_translation * res.sigma_translation);
    a->n_rule += res.sigma_rule == 1 && std::isfinite(res.station_effect) &&
                 res.station_effect >= 0;
    a->n_tau += res.sigma_rule == 1 && res.station_effect > 0;
    a->iid_ratio += res.sigma_translation / res.sigma_translation_iid;
    if (std::isfinite(res.sigma_rotation_rad_sandwich)) {
        a->swr2 += er * er / (res.sigma_rotation_rad_sandwich * res.sigma_rotation_rad_sandwich);
        a->swt2 += et * et / (res.sigma_translation_sandwich * res.sigma_translation_sandwich);
        a->n_sw++;
    }
    a->n++;
}

void test_projected(mdq_setup setup, int cells, unsigned seed)
{
    std::mt19937_64 rng(seed);
    Acc a;
    for (int k = 0; k < cells; k++) {
        int n = 8 + static_cast<int>(k % 5);
        Cell c = make_cell(setup, board, K, n, 400, 2000, 60 * M_PI / 180, rng);
        for (Station &s : c.st) {
            project_corners(board, K, &s, 0.3, rng);
            measure_pose(board, K, &s);
        }
        mdq_refine_result rr;
        mdq_reproj_result res;
        std::vector<mdq_reproj_station> st;
        if (!solve(c, nullptr, &rr, &res, &st)) {
            CHECK(false, "cell %d: solve failed", k);
            continue;
        }
        CHECK(res.sigma_valid, "cell %d: no sigma", k);
        CHECK(res.n_outliers == 0, "cell %d: %d stations flagged on clean data", k,
              res.n_outliers);
        if (res.sigma_valid) accumulate(&a, c, rr, res);
    }
    a.print(setup == MDQ_EYE_TO_HAND ? "projected 0.3 px, eye-to-hand" : "projected 0.3 px, eye-in-hand");
    double zr = std::sqrt(a.zr2 / a.n), zt = std::sqrt(a.zt2 / a.n);
    CHECK(zr >= 0.7 && zr <= 1.4, "RMS err/sigma rotation %.2f not in 0.7-1.4", zr);
    CHECK(zt >= 0.7 && zt <= 1.4, "RMS err/sigma translation %.2f not in 0.7-1.4", zt);
    CHECK(a.rep_r2 < a.ref_r2 && a.rep_t2 < a.ref_t2, "reprojection not better than refined");
    // the diagnostic sandwich (reproj.h Error bars) on independent corners: every cell has
    // enough (station, tag) clusters, and it is calibrated too
    double sr = std::sqrt(a.swr2 / std::max(1, a.n_sw)), stt = std::sqrt(a.swt2 / std::max(1, a.n_sw));
    std::printf("  sandwich: %d cells, RMS err/sigma rot %.2f trans %.2f\n", a.n_sw, sr, stt);
    CHECK(a.n_sw == a.n, "sandwich sigma missing in %d of %d cells", a.n - a.n_sw, a.n);
    CHECK(sr >= 0.7 && sr <= 1.4 && stt >= 0.7 && stt <= 1.4,
          "sandwich RMS err/sigma rot %.2f trans %.2f not in 0.7-1.4", sr, stt);
    double ratio = a.iid_ratio / std::max(1, a.n);
    std::printf("  tag + station rule in %d of %d cells (station term > 0 in %d); sigma / iid "
                "sigma (translation) %.3f on average\n", a.n_rule, a.n, a.n_tau, ratio);
    CHECK(a.n_rule == a.n, "tag + station rule in %d of %d cells", a.n_rule, a.n);
    CHECK(ratio > 0.9 && ratio < 1.1, "sigma / iid sigma %.3f on independent corners", ratio);
}

void test_rendered(int cells)
{
    Renderer R;
    CHECK(R.init(board), "renderer");
    std::mt19937_64 rng(11);
    Acc a;
    int images = 0, posed = 0;
    for (int k = 0; k < cells; k++) {
        int n = 8 + (k % 2) * 4;
        Cell c = make_cell(MDQ_EYE_TO_HAND, board, K, n, 400, 2000, 60 * M_PI / 180, rng);
        for (size_t i = 0; i < c.st.size(); i++) {
            R.corners(board, K, &c.st[i], 1000 * k + i);
            images++;
            posed += c.st[i].pose_ok;
        }
        mdq_refine_result rr;
        mdq_reproj_result res;
        std::vector<mdq_reproj_station> st;
        if (!solve(c, nullptr, &rr, &res, &st) || !res.sigma_valid) {
            CHECK(false, "rendered cell %d: solve failed", k);
            continue;
        }
        accumulate(&a, c, rr, res);
        double er, et;
        x_error(res.X, c.X, &er, &et);
        std::printf("  rendered cell %d: N %d, sigma_px %.3f, err %.2e rad (sigma %.2e) %.4f mm "
                    "(sigma %.4f), %d corners rejected, %d stations flagged\n", k, n,
                    res.sigma_px, er, res.sigma_rotation_rad, et, res.sigma_translation,
                    res.n_corners_rejected, res.n_outliers);
    }
    std::printf("rendered: %d images, %d with a pose\n", images, posed);
    a.print("rendered, eye-to-hand");
    double zr = std::sqrt(a.zr2 / a.n), zt = std::sqrt(a.zt2 / a.n);
    CHECK(a.rep_r2 < a.ref_r2 && a.rep_t2 < a.ref_t2, "rendered: reprojection not better than "
          "refined");
    // rendered corner errors are not iid (blur and the edge fit correlate a tag's corners,
    // and part of the error is common to an image): the tag + station rule (reproj.h Error
    // bars; the bench's 24 cells: RMS err/sigma 0.96-1.09 rotation, 1.02-1.27 translation;
    // these 6 cells: 0.66 rotation, 0.98 translation, where the iid rule gave ~0.5 and
    // ~0.7). The upper bound is the goal's; the lower one catches error bars grossly too
    // wide (6 cells: an RMS over 6 values is itself uncertain by ~30 %).
    CHECK(zr <= 1.4 && zt <= 1.4 && zr >= 0.5 && zt >= 0.5,
          "rendered: RMS err/sigma rot %.2f trans %.2f outside 0.5-1.4", zr, zt);
    std::printf("rendered: tag + station rule in %d of %d cells, station term > 0 in %d\n",
                a.n_rule, a.n, a.n_tau);
    CHECK(a.n_rule == a.n && 2 * a.n_tau > a.n, "rendered: tag + station rule in %d of %d "
          "cells, station term > 0 in %d", a.n_rule, a.n, a.n_tau);
}

void test_outliers()
{
    std::mt19937_64 rng(5);
    Cell c = make_cell(MDQ_EYE_TO_HAND, board, K, 10, 500, 1500, 45 * M_PI / 180, rng);
    for (Station &s : c.st) {
        project_corners(board, K, &s, 0.3, rng);
        measure_pose(board, K, &s);
    }
    // station 3: the robot pose 4 mm and 0.5 deg off (a moved board / wrong pairing)
    {
        Pose E = of_dq(c.st[3].E) * make(cv::Vec3d(0.0087, 0, 0), cv::Vec3d(4, 0, 0));
        to_dq(E, c.st[3].E);
    }
    // 2 % of the corners 15 px off
    std::uniform_int_distribution<int> pick(0, 1000000);
    int moved = 0;
    for (Station &s : c.st)
        for (mdq_board_tag_obs &t : s.tags)
            for (int k = 0; k < 4; k++)
                if (pick(rng) % 50 == 0) {
                    t.corners[k][0] += 15;
                    moved++;
                }
    // station 7: one tag only; station 8: no corners
    c.st[7].tags.resize(1);
    c.st[8].tags.clear();
    mdq_refine_result rr;
    mdq_reproj_result res;
    std::vector<mdq_reproj_station> st;
    CHECK(solve(c, nullptr, &rr, &res, &st), "outlier cell: solve failed");
    CHECK(st[3].outlier && std::string(st[3].reason) == "outlier", "wrong station not flagged");
    CHECK(st[7].outlier && std::string(st[7].reason) == "fewer than 2 tags", "1-tag station: %s",
          st[7].reason);
    CHECK(st[8].outlier && std::string(st[8].reason) == "no corners", "empty station: %s",
          st[8].reason);
    int others = 0;
    for (int i = 0; i < 10; i++) others += (i != 3 && i != 7 && i != 8) && st[i].outlier;
    CHECK(others == 0, "%d good stations flagged", others);
    CHECK(res.n_corners_rejected >= moved / 2, "only %d of %d moved corners rejected",
          res.n_corners_rejected, moved);
    double er, et;
    x_error(res.X, c.X, &er, &et);
    std::printf("outliers: %d corners moved, %d rejected; station 3 rms %.2f px flagged; X err "
                "%.5f deg (sigma %.5f) %.4f mm (sigma %.4f)\n", moved, res.n_corners_rejected,
                st[3].rms_px, er * 180 / M_PI, res.sigma_rotation_rad * 180 / M_PI, et,
                res.sigma_translation);
    CHECK(er < 3.5 * res.sigma_rotation_rad && et < 3.5 * res.sigma_translation,
          "X off by more than 3.5 sigma with outliers");
}

void test_intrinsics()
{
    std::mt19937_64 rng(9);
    Cell c = make_cell(MDQ_EYE_TO_HAND, board, K, 12, 400, 2000, 60 * M_PI / 180, rng);
    for (Station &s : c.st) {
        project_corners(board, K, &s, 0.3, rng);
        measure_pose(board, K, &s);
    }
    mdq_intrinsics Kw = K;
    Kw.K[0] *= 1.005;
    Kw.K[4] *= 1.005;
    mdq_reproj_options o;
    mdq_reproj_options_default(&o);
    o.refine_intrinsics = 1;
    mdq_refine_result rr;
    mdq_reproj_result res, fixed;
    std::vector<mdq_reproj_station> st;
    CHECK(solve(c, &o, &rr, &res, &st, &Kw), "intrinsics: solve failed");
    CHECK(solve(c, nullptr, &rr, &fixed, &st, &Kw), "intrinsics: fixed solve failed");
    double er, et, fr, ft;
    x_error(res.X, c.X, &er, &et);
    x_error(fixed.X, c.X, &fr, &ft);
    std::printf("intrinsics: fx %.3f (true %.3f, given %.3f), refined=%d; X err %.4f mm (with "
                "the wrong fx fixed: %.4f mm) %s\n", res.K[0], K.K[0], Kw.K[0],
                res.intrinsics_refined, et, ft, res.warning);
    CHECK(res.intrinsics_refined, "intrinsics not refined: %s", res.warning);
    CHECK(std::fabs(res.K[0] - K.K[0]) < 0.2 * std::fabs(Kw.K[0] - K.K[0]),
          "fx not recovered");
    CHECK(et < ft, "refined intrinsics did not help X");
    // the fast projection (k1 k2 p1 p2 k3) against cv::projectPoints: the same coefficients
    // as 8 (k4..k6 = 0) take the OpenCV path and must give the same X
    {
        mdq_intrinsics K8 = K;
        K8.ndist = 8;
        for (int d = 5; d < 8; d++) K8.dist[d] = 0;
        mdq_reproj_result r5, r8;
        CHECK(solve(c, nullptr, &rr, &r5, &st) && solve(c, nullptr, &rr, &r8, &st, &K8),
              "ndist 5 / 8 solves");
        double dr, dt;
        x_error(r8.X, of_dq(r5.X), &dr, &dt);
        std::printf("fast vs OpenCV projection: X differs by %.2e rad %.2e mm\n", dr, dt);
        CHECK(dr < 1e-9 && dt < 1e-6, "fast projection disagrees with cv::projectPoints");
    }
    // four far stations, little tilt: f and depth trade off
    std::mt19937_64 rng2(4);
    Cell w = make_cell(MDQ_EYE_TO_HAND, board, K, 4, 1900, 2000, 15 * M_PI / 180, rng2);
    for (Station &s : w.st) {
        project_corners(board, K, &s, 0.3, rng2);
        measure_pose(board, K, &s);
    }
    mdq_reproj_result rw;
    bool wok = solve(w, &o, &rr, &rw, &st, &Kw);
    CHECK(wok, "weak set: solve failed");
    if (wok) {
        std::printf("intrinsics, weak set: refined=%d warning: %s\n", rw.intrinsics_refined,
                    rw.warning);
        CHECK(rw.intrinsics_refined || rw.warning[0], "no warning for unconstrained intrinsics");
    }
}

}  // namespace

int main(int argc, char **argv)
{
    char err[256];
    if (load_scene(MDQ_SOURCE_DIR, &board, &K, err, sizeof err)) {
        std::printf("FAIL: %s\n", err);
        return 1;
    }
    int rendered = argc > 1 ? std::atoi(argv[1]) : 6;
    test_projected(MDQ_EYE_TO_HAND, 40, 1);
    test_projected(MDQ_EYE_IN_HAND, 40, 2);
    test_outliers();
    test_intrinsics();
    if (rendered > 0) test_rendered(rendered);
    if (failures) {
        std::printf("test_reproj: %d failure(s)\n", failures);
        return 1;
    }
    std::printf("test_reproj: ok\n");
    return 0;
}
