// reproj_sim.h - stations with known X for the reprojection method's test and bench
// (drivers/vision/reproj.h): eye-to-hand or eye-in-hand cells, boards at a chosen distance
// and tilt, corners either projected with Gaussian pixel noise or detected on rendered images
// (drivers/vision/tagrender + the detector, as mdq-detect runs it). Header-only.
#ifndef MDQ_REPROJ_SIM_H
#define MDQ_REPROJ_SIM_H

#include "board.h"
#include "kalibrgrid.h"
#include "mdq.h"
#include "reproj.h"
#include "tagdetect.h"
#include "tagrender.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstring>
#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace rsim {

// The cells' board (tests/data/reproj_board.yaml) and camera (examples/camera_1280x720.yaml)
// of the source tree src: 0, or -1 with the reason in err.
inline int load_scene(const char *src, mdq_board *b, mdq_intrinsics *K, char *err, size_t cap)
{
    const std::string dir(src);
    if (mdq_board_load((dir + "/tests/data/reproj_board.yaml").c_str(), b, err, cap) ||
        mdq_board_intrinsics_load((dir + "/examples/camera_1280x720.yaml").c_str(), K, err, cap))
        return -1;
    return 0;
}

struct Pose {
    cv::Matx33d R = cv::Matx33d::eye();
    cv::Vec3d t;  // mm
    Pose operator*(const Pose &b) const { return {R * b.R, R * b.t + t}; }
    Pose inv() const { return {R.t(), -(R.t() * t)}; }
};

inline Pose make(cv::Vec3d rvec, cv::Vec3d t)
{
    Pose p;
    cv::Rodrigues(rvec, p.R);
    p.t = t;
    return p;
}

inline void to_dq(const Pose &p, double x[8])
{
    double R[9], t[3] = {p.t[0], p.t[1], p.t[2]};
    for (int i = 0; i < 9; i++) R[i] = p.R.val[i];
    mdq_dq_from_rt(R, t, x);
}

inline Pose of_dq(const double x[8])
{
    double R[9], t[3];
    mdq_dq_to_rt(x, R, t);
    Pose p;
    for (int i = 0; i < 9; i++) p.R.val[i] = R[i];
    p.t = cv::Vec3d(t[0], t[1], t[2]);
    return p;
}

// rotation (rad) and translation (mm) error of X against the truth
inline void x_error(const double X[8], const Pose &T, double *rot, double *tr)
{
    Pose e = of_dq(X);
    // angle from the antisymmetric part and the trace (cv::Rodrigues returns 0 below
    // 1e-5 rad)
    cv::Matx33d D = T.R.t() * e.R;
    cv::Vec3d v(D(2, 1) - D(1, 2), D(0, 2) - D(2, 0), D(1, 0) - D(0, 1));
    *rot = std::atan2(cv::norm(v) / 2, (D(0, 0) + D(1, 1) + D(2, 2) - 1) / 2);
    *tr = cv::norm(e.t - T.t);
}

struct Station {
    double E[8];                 // T_robot_ee, mm
    Pose C;                      // true T_cam_target, mm
    std::vector<mdq_board_tag_obs> tags;  // observed corners (distorted px)
    bool pose_ok = false;
    double Cm[8];                // measured T_cam_target (PnP), mm
    bool has_cov = false;        // cov below set (board.h POSE COVARIANCE of the PnP pose)
    double cov[21];              // its upper triangle, rad / mm (mdq_refine_add_cov's order)
    double dist_mm = 0;          // depth of the board centre in the camera (mm)
};

struct Cell {
    mdq_setup setup = MDQ_EYE_TO_HAND;
    Pose X, Y;
    std::vector<Station> st;
};

// Board pose in the camera: centre at distance d (mm) on a ray within the central part of
// the view, tilted by `tilt` rad about a random in-plane axis, rolled randomly.
inline Pose board_pose(const mdq_board &b, const mdq_intrinsics &K, double d, double tilt,
                       std::mt19937_64 &rng)
{
    std::uniform_real_distribution<double> U(-1, 1);
    double p = b.tag_size * (1 + b.tag_spacing) * 1000;
    cv::Vec3d cb(((b.cols - 1) * p + b.tag_size * 1000) / 2,
                 ((b.rows - 1) * p + b.tag_size * 1000) / 2, 0);
    double az = M_PI * U(rng);
    cv::Matx33d Rt, Rr;
    cv::Rodrigues(cv::Vec3d(std::cos(az), std::sin(az), 0) * tilt, Rt);
    cv::Rodrigues(cv::Vec3d(0, 0, 1.2 * U(rng)), Rr);
    cv::Matx33d R = Rt * Rr;
    double fx = K.K[0], fy = K.K[4];
    cv::Vec3d c(0.15 * U(rng) * K.width / fx * d, 0.15 * U(rng) * K.height / fy * d, d);
    return {R, c - R * cb};
}

// Projected corners with Gaussian noise sigma_px; tags with a corner within 4 px of the
// border or behind the camera are not seen.
inline void project_corners(const mdq_board &b, const mdq_intrinsics &K, Station *s,
                            double sigma_px, std::mt19937_64 &rng)
{
    std::normal_distribution<double> N(0, 1);
    double q[4], R[9], t[3];
    for (int i = 0; i < 9; i++) R[i] = s->C.R.val[i];
    mdq_q_from_matrix(R, q);
    for (int i = 0; i < 3; i++) t[i] = s->C.t[i] / 1000;
    s->tags.clear();
    for (int id = b.first_id; id < b.first_id + mdq_board_ntags(&b); id++) {
        double obj[4][3], px[4][2], z[4];
        mdq_board_tag_corners(&b, id, obj);
        mdq_board_project(&K, q, t, obj, 4, px, z);
        bool in = true;
        for (int k = 0; k < 4; k++)
            in = in && z[k] > 0 && px[k][0] > 4 && px[k][1] > 4 && px[k][0] < K.width - 5 &&
                 px[k][1] < K.height - 5;
        if (!in) continue;
        mdq_board_tag_obs o;
        o.id = id;
        for (int k = 0; k < 4; k++)
            for (int a = 0; a < 2; a++) o.corners[k][a] = px[k][a] + sigma_px * N(rng);
        s->tags.push_back(o);
    }
}

// Corners from a rendered image through the detector (mdq-detect's path).
struct Renderer {
    mdq::BoardPattern pat;
    mdq::TagDetector det;
    int jpeg_quality = 0;   // > 0: each image goes through a JPEG round trip at this quality
    bool init(const mdq_board &b)
    {
        std::string e;
        mdq::DetectOptions o;
        o.black_border = b.black_border;
        return pat.init(b, &e) && det.init(b.family, o, &e);
    }
    void corners(const mdq_board &b, const mdq_intrinsics &K, Station *s, uint64_t seed)
    {
        double q[4], R[9], t[3];
        for (int i = 0; i < 9; i++) R[i] = s->C.R.val[i];
        mdq_q_from_matrix(R, q);
        for (int i = 0; i < 3; i++) t[i] = s->C.t[i] / 1000;
        mdq::CameraRenderOptions ro;
        ro.seed = seed;
        // render only around the board (the rest is background): bounding box of the
        // board's outline with a margin
        {
            double p = b.tag_size * (1 + b.tag_spacing);
            double W = (b.cols - 1) * p + b.tag_size, H = (b.rows - 1) * p + b.tag_size;
            double m = b.tag_size;
            double pts[4][3] = {{-m, -m, 0}, {W + m, -m, 0}, {W + m, H + m, 0}, {-m, H + m, 0}};
            double px[4][2], z[4];
            mdq_board_project(&K, q, t, pts, 4, px, z);
            double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
            bool front = true;
            for (int k = 0; k < 4; k++) {
                front = front && z[k] > 0;
                x0 = std::min(x0, px[k][0]);
                x1 = std::max(x1, px[k][0]);
                y0 = std::min(y0, px[k][1]);
                y1 = std::max(y1, px[k][1]);
            }
            if (front) {
                cv::Rect r(static_cast<int>(std::max(0.0, x0 - 8)), static_cast<int>(std::max(0.0, y0 - 8)), 0, 0);
                r.width = static_cast<int>(std::min<double>(K.width, x1 + 8)) - r.x;
                r.height = static_cast<int>(std::min<double>(K.height, y1 + 8)) - r.y;
                if (r.width > 0 && r.height > 0) ro.roi = r;
            }
        }
        cv::Mat img = mdq::render_camera_image(pat, K, q, t, ro);
        if (jpeg_quality > 0) {
            std::vector<uchar> buf;
            cv::imencode(".jpg", img, buf, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality});
            img = cv::imdecode(buf, cv::IMREAD_UNCHANGED);
        }
        std::vector<mdq::TagObs> obs = mdq::detect_board_tags(det, b, img, K);
        for (mdq::TagObs &o : obs) det.refine(img, K, &o);
        s->tags.clear();
        mdq_board_pose pose;
        std::vector<int> used;
        char err[256];
        if (mdq::board_pose(b, K, obs, true, true, nullptr, &pose, &used, err, sizeof err) !=
            MDQ_BOARD_OK)
            return;
        for (const mdq::TagObs &o : obs) {
            if (std::find(used.begin(), used.end(), o.id) == used.end()) continue;
            mdq_board_tag_obs t2;
            t2.id = o.id;
            std::memcpy(t2.corners, o.corners, sizeof t2.corners);
            s->tags.push_back(t2);
        }
        s->pose_ok = true;
        double tm[3] = {pose.t[0] * 1000, pose.t[1] * 1000, pose.t[2] * 1000};
        mdq_dq_from_qt(pose.q, tm, s->Cm);
        s->has_cov = pose.has_cov != 0;
        if (s->has_cov) mdq_board_cov_upper(pose.cov, s->cov);
    }
};

// The station's PnP pose from its corners (as mdq-detect's CSV would carry it).
inline void measure_pose(const mdq_board &b, const mdq_intrinsics &K, Station *s)
{
    mdq_board_pose pose;
    char err[256];
    s->pose_ok = !s->tags.empty() &&
                 mdq_board_estimate_pose(&b, &K, s->tags.data(), static_cast<int>(s->tags.size()),
                                         nullptr, &pose, err, sizeof err) == MDQ_BOARD_OK;
    s->has_cov = false;
    if (!s->pose_ok) return;
    double tm[3] = {pose.t[0] * 1000, pose.t[1] * 1000, pose.t[2] * 1000};
    mdq_dq_from_qt(pose.q, tm, s->Cm);
    s->has_cov = pose.has_cov != 0;
    if (s->has_cov) mdq_board_cov_upper(pose.cov, s->cov);
}

// A cell: X, Y fixed per setup, n stations at distances in [dmin, dmax] mm and tilts in
// [0, tmax] rad. Robot poses from the chain (mdq.h): eye-to-hand E = X C Y^-1, eye-in-hand
// E = Y C^-1 X^-1.
inline Cell make_cell(mdq_setup setup, const mdq_board &b, const mdq_intrinsics &K, int n,
                      double dmin, double dmax, double tmax, std::mt19937_64 &rng)
{
    std::uniform_real_distribution<double> U(0, 1);
    Cell c;
    c.setup = setup;
    if (setup == MDQ_EYE_TO_HAND) {
        c.X = make(cv::Vec3d(0.3, 2.9, 0.1), cv::Vec3d(1200, 150, 600));
        c.Y = make(cv::Vec3d(0.1, -0.2, 0.05), cv::Vec3d(-150, -150, 80));
    } else {
        c.X = make(cv::Vec3d(0.05, 0.1, 1.5), cv::Vec3d(40, -60, 90));
        c.Y = make(cv::Vec3d(0.2, 3.0, 0.3), cv::Vec3d(900, 100, -50));
    }
    for (int i = 0; i < n; i++) {
        Station s;
        s.C = board_pose(b, K, dmin + (dmax - dmin) * U(rng), tmax * U(rng), rng);
        {   // the drawn distance: depth of the board centre (board_pose)
            double p = b.tag_size * (1 + b.tag_spacing) * 1000;
            cv::Vec3d cb(((b.cols - 1) * p + b.tag_size * 1000) / 2,
                         ((b.rows - 1) * p + b.tag_size * 1000) / 2, 0);
            s.dist_mm = (s.C.R * cb + s.C.t)[2];
        }
        Pose E = setup == MDQ_EYE_TO_HAND ? c.X * s.C * c.Y.inv() : c.Y * s.C.inv() * c.X.inv();
        to_dq(E, s.E);
        c.st.push_back(s);
    }
    return c;
}

// refined (mdq_refine_solve) on the stations with a pose; 0 on success.
inline int refine(const Cell &c, mdq_refine_result *rr)
{
    std::vector<mdq_refine_sample> store(c.st.size());
    std::vector<mdq_refine_detail> det(c.st.size());
    mdq_refine_buffer buf;
    mdq_refine_init(&buf, c.setup, store.data(), static_cast<int32_t>(store.size()));
    for (const Station &s : c.st)
        if (s.pose_ok) mdq_refine_add(&buf, s.E, s.Cm);
    return mdq_refine_solve(&buf, nullptr, rr, det.data()) == MDQ_OK ? 0 : -1;
}

// weighted refined (mdq_refine_add_cov with each station's pose covariance; a station
// without one is added plain, which makes the solve the unweighted one: lib/mdq.h
// "Weighted samples"); 0 on success. *n_cov (nullable): stations with a covariance.
inline int refine_cov(const Cell &c, mdq_refine_result *rr, int *n_cov = nullptr)
{
    std::vector<mdq_refine_sample> store(c.st.size());
    std::vector<mdq_refine_detail> det(c.st.size());
    mdq_refine_buffer buf;
    mdq_refine_init(&buf, c.setup, store.data(), static_cast<int32_t>(store.size()));
    int nc = 0;
    for (const Station &s : c.st) {
        if (!s.pose_ok) continue;
        if (s.has_cov && mdq_refine_add_cov(&buf, s.E, s.Cm, s.cov) == MDQ_OK) nc++;
        else mdq_refine_add(&buf, s.E, s.Cm);
    }
    if (n_cov) *n_cov = nc;
    return mdq_refine_solve(&buf, nullptr, rr, det.data()) == MDQ_OK ? 0 : -1;
}

// the corners of the stations with a pose as mdq_reproj_obs (station = index among them)
inline void corners_of(const mdq_board &b, const Cell &c, std::vector<mdq_reproj_obs> *obs,
                       std::vector<double> *E)
{
    obs->clear();
    E->clear();
    for (const Station &s : c.st) {
        if (!s.pose_ok) continue;
        int si = static_cast<int>(E->size() / 8);
        E->insert(E->end(), s.E, s.E + 8);
        for (const mdq_board_tag_obs &t : s.tags) {
            double obj[4][3];
            mdq_board_tag_corners(&b, t.id, obj);
            for (int k = 0; k < 4; k++) {
                mdq_reproj_obs o;
                o.station = si;
                o.tag = t.id;
                for (int a = 0; a < 3; a++) o.obj[a] = obj[k][a] * 1000;
                o.px[0] = t.corners[k][0];
                o.px[1] = t.corners[k][1];
                obs->push_back(o);
            }
        }
    }
}

}  // namespace rsim

#endif
