// board.cpp - board model, intrinsics and board pose on OpenCV; the contract is in board.h.
#include "board.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {

mdq_board_status fail(mdq_board_status s, char *err, size_t errlen, const char *fmt, ...)
{
    if (err && errlen) {
        va_list ap;
        va_start(ap, fmt);
        std::vsnprintf(err, errlen, fmt, ap);
        va_end(ap);
        for (char *p = err; *p; p++) // one line: OpenCV messages carry newlines
            if (*p == '\n' || *p == '\r') *p = ' ';
    }
    return s;
}

bool readable(const char *path) // before OpenCV, which logs its own errors to stderr
{
    std::FILE *f = std::fopen(path, "r");
    if (!f) return false;
    std::fclose(f);
    return true;
}

bool read_int(const cv::FileNode &n, int *v)
{
    if (n.empty() || !(n.isInt() || n.isReal())) return false;
    double d = static_cast<double>(n);
    if (!std::isfinite(d) || d != std::floor(d) || std::fabs(d) > 1e9) return false;
    *v = static_cast<int>(d);
    return true;
}

bool read_real(const cv::FileNode &n, double *v)
{
    if (n.empty() || !(n.isInt() || n.isReal())) return false;
    *v = static_cast<double>(n);
    return std::isfinite(*v);
}

bool read_string(const cv::FileNode &n, std::string *s)
{
    if (n.empty() || !n.isString()) return false;
    *s = static_cast<std::string>(n);
    return true;
}

void rvec_to_q(const cv::Mat &rvec, double q[4])
{
    cv::Mat R;
    cv::Rodrigues(rvec, R);
    double r[9];
    for (int i = 0; i < 9; i++) r[i] = R.at<double>(i / 3, i % 3);
    // Shepperd's method
    double tr = r[0] + r[4] + r[8];
    double w, x, y, z;
    if (tr > 0) {
        double s = std::sqrt(tr + 1.0) * 2;
        w = 0.25 * s; x = (r[7] - r[5]) / s; y = (r[2] - r[6]) / s; z = (r[3] - r[1]) / s;
    } else if (r[0] > r[4] && r[0] > r[8]) {
        double s = std::sqrt(1.0 + r[0] - r[4] - r[8]) * 2;
        w = (r[7] - r[5]) / s; x = 0.25 * s; y = (r[1] + r[3]) / s; z = (r[2] + r[6]) / s;
    } else if (r[4] > r[8]) {
        double s = std::sqrt(1.0 + r[4] - r[0] - r[8]) * 2;
        w = (r[2] - r[6]) / s; x = (r[1] + r[3]) / s; y = 0.25 * s; z = (r[5] + r[7]) / s;
    } else {
        double s = std::sqrt(1.0 + r[8] - r[0] - r[4]) * 2;
        w = (r[3] - r[1]) / s; x = (r[2] + r[6]) / s; y = (r[5] + r[7]) / s; z = 0.25 * s;
    }
    double n = std::sqrt(w * w + x * x + y * y + z * z);
    if (w < 0) n = -n;
    q[0] = w / n; q[1] = x / n; q[2] = y / n; q[3] = z / n;
}

cv::Mat q_to_rvec(const double q[4])
{
    double w = q[0], x = q[1], y = q[2], z = q[3];
    double n = std::sqrt(w * w + x * x + y * y + z * z);
    w /= n; x /= n; y /= n; z /= n;
    cv::Mat R = (cv::Mat_<double>(3, 3) << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z),
                 2 * (x * z + w * y), 2 * (x * y + w * z), 1 - 2 * (x * x + z * z),
                 2 * (y * z - w * x), 2 * (x * z - w * y), 2 * (y * z + w * x),
                 1 - 2 * (x * x + y * y));
    cv::Mat rvec;
    cv::Rodrigues(R, rvec);
    return rvec;
}

cv::Mat camera_matrix(const mdq_intrinsics *K)
{
    cv::Mat M(3, 3, CV_64F);
    for (int i = 0; i < 9; i++) M.at<double>(i / 3, i % 3) = K->K[i];
    return M;
}

cv::Mat dist_coeffs(const mdq_intrinsics *K)
{
    if (K->ndist <= 0) return cv::Mat();
    cv::Mat D(1, K->ndist, CV_64F);
    for (int i = 0; i < K->ndist; i++) D.at<double>(0, i) = K->dist[i];
    return D;
}

double rms_of(const std::vector<cv::Point3d> &obj, const std::vector<cv::Point2d> &img,
              const cv::Mat &rvec, const cv::Mat &tvec, const cv::Mat &Km, const cv::Mat &D)
{
    std::vector<cv::Point2d> proj;
    cv::projectPoints(obj, rvec, tvec, Km, D, proj);
    double s = 0;
    for (size_t i = 0; i < img.size(); i++) {
        double dx = proj[i].x - img[i].x, dy = proj[i].y - img[i].y;
        s += dx * dx + dy * dy;
    }
    return std::sqrt(s / static_cast<double>(img.size()));
}

bool finite_pose(const cv::Mat &rvec, const cv::Mat &tvec)
{
    for (int i = 0; i < 3; i++)
        if (!std::isfinite(rvec.at<double>(i)) || !std::isfinite(tvec.at<double>(i)))
            return false;
    return tvec.at<double>(2) > 0;
}

} // namespace

extern "C" {

const char *mdq_board_status_name(mdq_board_status s)
{
    switch (s) {
    case MDQ_BOARD_OK: return "ok";
    case MDQ_BOARD_E_ARG: return "bad_argument";
    case MDQ_BOARD_E_IO: return "io";
    case MDQ_BOARD_E_PARSE: return "parse";
    case MDQ_BOARD_E_NO_TAGS: return "no_tags";
    case MDQ_BOARD_E_AMBIGUOUS: return "ambiguous";
    case MDQ_BOARD_E_PNP: return "pnp_failed";
    case MDQ_BOARD_E_REPROJ: return "reprojection";
    }
    return "unknown";
}

mdq_board_status mdq_board_load(const char *path, mdq_board *board, char *err, size_t errlen)
{
    if (!path || !board) return fail(MDQ_BOARD_E_ARG, err, errlen, "board: NULL argument");
    try {
        if (!readable(path))
            return fail(MDQ_BOARD_E_IO, err, errlen, "%s: cannot open board file", path);
        cv::FileStorage fs(path, cv::FileStorage::READ);
        if (!fs.isOpened())
            return fail(MDQ_BOARD_E_IO, err, errlen, "%s: cannot open board file", path);
        cv::FileNode root = fs.root();
        std::string type;
        if (!read_string(root["target_type"], &type) || type != "aprilgrid")
            return fail(MDQ_BOARD_E_PARSE, err, errlen,
                        "%s: target_type must be aprilgrid", path);
        mdq_board b;
        std::memset(&b, 0, sizeof b);
        if (!read_int(root["tagCols"], &b.cols) || b.cols < 1 || b.cols > MDQ_BOARD_MAX_SIDE)
            return fail(MDQ_BOARD_E_PARSE, err, errlen, "%s: tagCols missing or not in 1..%d",
                        path, MDQ_BOARD_MAX_SIDE);
        if (!read_int(root["tagRows"], &b.rows) || b.rows < 1 || b.rows > MDQ_BOARD_MAX_SIDE)
            return fail(MDQ_BOARD_E_PARSE, err, errlen, "%s: tagRows missing or not in 1..%d",
                        path, MDQ_BOARD_MAX_SIDE);
        if (!read_real(root["tagSize"], &b.tag_size) || !(b.tag_size > 0) || b.tag_size > 10)
            return fail(MDQ_BOARD_E_PARSE, err, errlen,
                        "%s: tagSize missing or not in (0, 10] m", path);
        if (!read_real(root["tagSpacing"], &b.tag_spacing) || b.tag_spacing < 0 ||
            b.tag_spacing > 10)
            return fail(MDQ_BOARD_E_PARSE, err, errlen,
                        "%s: tagSpacing missing or not in [0, 10]", path);
        b.first_id = 0;
        if (!root["firstId"].empty() &&
            (!read_int(root["firstId"], &b.first_id) || b.first_id < 0 || b.first_id > 1000000))
            return fail(MDQ_BOARD_E_PARSE, err, errlen, "%s: firstId not an id >= 0", path);
        std::string fam = "tag36h11";
        if (!root["family"].empty() && !read_string(root["family"], &fam))
            return fail(MDQ_BOARD_E_PARSE, err, errlen, "%s: family not a string", path);
        if (fam.empty() || fam.size() >= MDQ_BOARD_FAMILY_LEN)
            return fail(MDQ_BOARD_E_PARSE, err, errlen, "%s: family name length", path);
        std::snprintf(b.family, sizeof b.family, "%s", fam.c_str());
        *board = b;
        return MDQ_BOARD_OK;
    } catch (const cv::Exception &e) {
        return fail(MDQ_BOARD_E_PARSE, err, errlen, "%s: not valid YAML (%s)", path,
                    e.msg.c_str());
    } catch (...) {
        return fail(MDQ_BOARD_E_PARSE, err, errlen, "%s: not valid YAML", path);
    }
}

mdq_board_status mdq_board_intrinsics_load(const char *path, mdq_intrinsics *K, char *err,
                                           size_t errlen)
{
    if (!path || !K) return fail(MDQ_BOARD_E_ARG, err, errlen, "intrinsics: NULL argument");
    try {
        if (!readable(path))
            return fail(MDQ_BOARD_E_IO, err, errlen, "%s: cannot open intrinsics file", path);
        cv::FileStorage fs(path, cv::FileStorage::READ);
        if (!fs.isOpened())
            return fail(MDQ_BOARD_E_IO, err, errlen, "%s: cannot open intrinsics file", path);
        mdq_intrinsics k;
        std::memset(&k, 0, sizeof k);
        cv::Mat M, D;
        fs["camera_matrix"] >> M;
        if (M.rows != 3 || M.cols != 3 || M.channels() != 1)
            return fail(MDQ_BOARD_E_PARSE, err, errlen, "%s: camera_matrix must be 3x3", path);
        M.convertTo(M, CV_64F);
        for (int i = 0; i < 9; i++) {
            k.K[i] = M.at<double>(i / 3, i % 3);
            if (!std::isfinite(k.K[i]))
                return fail(MDQ_BOARD_E_PARSE, err, errlen, "%s: camera_matrix not finite", path);
        }
        if (!(k.K[0] > 0) || !(k.K[4] > 0) || k.K[3] != 0 || k.K[6] != 0 || k.K[7] != 0 ||
            k.K[8] != 1)
            return fail(MDQ_BOARD_E_PARSE, err, errlen,
                        "%s: camera_matrix is not [fx s cx; 0 fy cy; 0 0 1] with f > 0", path);
        if (!fs["distortion_coefficients"].empty()) {
            fs["distortion_coefficients"] >> D;
            if (!D.empty()) {
                if (D.channels() != 1 || (D.rows != 1 && D.cols != 1))
                    return fail(MDQ_BOARD_E_PARSE, err, errlen,
                                "%s: distortion_coefficients must be a vector", path);
                D.convertTo(D, CV_64F);
                int n = static_cast<int>(D.total());
                if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
                    return fail(MDQ_BOARD_E_PARSE, err, errlen,
                                "%s: distortion_coefficients must have 4, 5, 8, 12 or 14 values",
                                path);
                k.ndist = n;
                for (int i = 0; i < n; i++) {
                    k.dist[i] = D.at<double>(i);
                    if (!std::isfinite(k.dist[i]))
                        return fail(MDQ_BOARD_E_PARSE, err, errlen,
                                    "%s: distortion_coefficients not finite", path);
                }
            }
        }
        if (!read_int(fs["image_width"], &k.width) || k.width <= 0 || k.width > 100000 ||
            !read_int(fs["image_height"], &k.height) || k.height <= 0 || k.height > 100000)
            return fail(MDQ_BOARD_E_PARSE, err, errlen,
                        "%s: image_width / image_height missing or not positive", path);
        *K = k;
        return MDQ_BOARD_OK;
    } catch (const cv::Exception &e) {
        return fail(MDQ_BOARD_E_PARSE, err, errlen, "%s: not valid YAML (%s)", path,
                    e.msg.c_str());
    } catch (...) {
        return fail(MDQ_BOARD_E_PARSE, err, errlen, "%s: not valid YAML", path);
    }
}

int mdq_board_ntags(const mdq_board *board)
{
    return board ? board->cols * board->rows : 0;
}

mdq_board_status mdq_board_tag_corners(const mdq_board *board, int id, double obj[4][3])
{
    if (!board || !obj) return MDQ_BOARD_E_ARG;
    long k = static_cast<long>(id) - board->first_id;
    if (k < 0 || k >= static_cast<long>(board->cols) * board->rows) return MDQ_BOARD_E_ARG;
    int row = static_cast<int>(k / board->cols), col = static_cast<int>(k % board->cols);
    double p = board->tag_size * (1.0 + board->tag_spacing), s = board->tag_size;
    double x0 = col * p, y0 = row * p;
    const double c[4][2] = {{x0, y0 + s}, {x0 + s, y0 + s}, {x0 + s, y0}, {x0, y0}};
    for (int i = 0; i < 4; i++) {
        obj[i][0] = c[i][0];
        obj[i][1] = c[i][1];
        obj[i][2] = 0.0;
    }
    return MDQ_BOARD_OK;
}

mdq_board_status mdq_board_project(const mdq_intrinsics *K, const double q_cam_board[4],
                                   const double t_cam_board[3], const double (*pts)[3], int n,
                                   double (*px)[2], double *z_cam)
{
    if (!K || !q_cam_board || !t_cam_board || !pts || !px || n < 0) return MDQ_BOARD_E_ARG;
    if (n == 0) return MDQ_BOARD_OK;
    try {
        std::vector<cv::Point3d> obj(static_cast<size_t>(n));
        for (int i = 0; i < n; i++) obj[i] = cv::Point3d(pts[i][0], pts[i][1], pts[i][2]);
        cv::Mat rvec = q_to_rvec(q_cam_board);
        cv::Mat tvec = (cv::Mat_<double>(3, 1) << t_cam_board[0], t_cam_board[1], t_cam_board[2]);
        std::vector<cv::Point2d> out;
        cv::projectPoints(obj, rvec, tvec, camera_matrix(K), dist_coeffs(K), out);
        cv::Mat R;
        cv::Rodrigues(rvec, R);
        for (int i = 0; i < n; i++) {
            px[i][0] = out[i].x;
            px[i][1] = out[i].y;
            if (z_cam) {
                z_cam[i] = R.at<double>(2, 0) * pts[i][0] + R.at<double>(2, 1) * pts[i][1] +
                           R.at<double>(2, 2) * pts[i][2] + t_cam_board[2];
            }
        }
        return MDQ_BOARD_OK;
    } catch (...) {
        return MDQ_BOARD_E_PNP;
    }
}

void mdq_board_pose_options_default(mdq_board_pose_options *opt)
{
    if (!opt) return;
    opt->max_ambiguity = 0.6;
    opt->max_rms_px = 2.0;
    opt->skip_refine = 0;
}

mdq_board_status mdq_board_estimate_pose(const mdq_board *board, const mdq_intrinsics *K,
                                         const mdq_board_tag_obs *obs, int nobs,
                                         const mdq_board_pose_options *opt_in,
                                         mdq_board_pose *pose, char *err, size_t errlen)
{
    if (!board || !K || (!obs && nobs > 0) || nobs < 0 || !pose)
        return fail(MDQ_BOARD_E_ARG, err, errlen, "board pose: bad argument");
    mdq_board_pose_options opt;
    if (opt_in) opt = *opt_in;
    else mdq_board_pose_options_default(&opt);

    try {
        std::vector<cv::Point3d> obj;
        std::vector<cv::Point2d> img;
        std::vector<int> used;
        for (int i = 0; i < nobs; i++) {
            double c[4][3];
            if (mdq_board_tag_corners(board, obs[i].id, c) != MDQ_BOARD_OK) continue;
            bool dup = false;
            for (int u : used) dup = dup || u == obs[i].id;
            if (dup) continue;
            bool finite = true;
            for (int j = 0; j < 4; j++)
                finite = finite && std::isfinite(obs[i].corners[j][0]) &&
                         std::isfinite(obs[i].corners[j][1]);
            if (!finite) continue;
            used.push_back(obs[i].id);
            for (int j = 0; j < 4; j++) {
                obj.emplace_back(c[j][0], c[j][1], c[j][2]);
                img.emplace_back(obs[i].corners[j][0], obs[i].corners[j][1]);
            }
        }
        if (used.empty())
            return fail(MDQ_BOARD_E_NO_TAGS, err, errlen, "no detected tag is on the board");

        cv::Mat Km = camera_matrix(K), D = dist_coeffs(K);
        cv::Mat rvec, tvec;
        mdq_board_pose p;
        std::memset(&p, 0, sizeof p);
        p.ntags = static_cast<int>(used.size());

        if (used.size() == 1) {
            // IPPE-square wants the tag-centred square; the board frame is a translation away.
            double s = board->tag_size;
            cv::Point3d centre(obj[3].x + s / 2, obj[3].y + s / 2, 0);
            std::vector<cv::Point3d> sq;
            for (const auto &o : obj) sq.emplace_back(o.x - centre.x, o.y - centre.y, 0);
            std::vector<cv::Mat> rv, tv;
            cv::Mat errs;
            int nsol = cv::solvePnPGeneric(sq, img, Km, D, rv, tv, false,
                                           cv::SOLVEPNP_IPPE_SQUARE, cv::noArray(),
                                           cv::noArray(), errs);
            if (nsol < 1)
                return fail(MDQ_BOARD_E_PNP, err, errlen, "IPPE-square found no solution");
            for (int k = 0; k < nsol && !opt.skip_refine; k++)
                cv::solvePnPRefineLM(sq, img, Km, D, rv[k], tv[k]);
            double e[2] = {rms_of(sq, img, rv[0], tv[0], Km, D),
                           nsol > 1 ? rms_of(sq, img, rv[1], tv[1], Km, D) : HUGE_VAL};
            int best = (nsol > 1 && e[1] < e[0]) ? 1 : 0, other = nsol > 1 ? 1 - best : best;
            p.ambiguity = (nsol > 1 && e[1 - best] > 0) ? e[best] / e[1 - best] : 0.0;
            if (nsol > 1 && !(e[1 - best] > 0)) p.ambiguity = 1.0;
            // Back to the board frame: t_board = t_centre - R * centre.
            auto to_board = [&](const cv::Mat &r, const cv::Mat &t, double q[4], double tt[3]) {
                cv::Mat R;
                cv::Rodrigues(r, R);
                cv::Mat c = (cv::Mat_<double>(3, 1) << centre.x, centre.y, 0.0);
                cv::Mat tb = t - R * c;
                rvec_to_q(r, q);
                for (int i = 0; i < 3; i++) tt[i] = tb.at<double>(i);
            };
            if (!finite_pose(rv[best], tv[best]))
                return fail(MDQ_BOARD_E_PNP, err, errlen, "single-tag pose not finite");
            to_board(rv[best], tv[best], p.q, p.t);
            to_board(rv[other], tv[other], p.alt_q, p.alt_t);
            p.rms_px = e[best];
            if (p.ambiguity > opt.max_ambiguity)
                return fail(MDQ_BOARD_E_AMBIGUOUS, err, errlen,
                            "single tag %d: ambiguous pose (ratio %.2f > %.2f)", used[0],
                            p.ambiguity, opt.max_ambiguity);
        } else {
            if (!cv::solvePnP(obj, img, Km, D, rvec, tvec, false, cv::SOLVEPNP_IPPE))
                return fail(MDQ_BOARD_E_PNP, err, errlen, "solvePnP (IPPE) failed");
            if (!opt.skip_refine) cv::solvePnPRefineLM(obj, img, Km, D, rvec, tvec);
            if (!finite_pose(rvec, tvec))
                return fail(MDQ_BOARD_E_PNP, err, errlen, "board pose not finite or behind");
            rvec_to_q(rvec, p.q);
            for (int i = 0; i < 3; i++) p.t[i] = tvec.at<double>(i);
            std::memcpy(p.alt_q, p.q, sizeof p.q);
            std::memcpy(p.alt_t, p.t, sizeof p.t);
            p.rms_px = rms_of(obj, img, rvec, tvec, Km, D);
            p.ambiguity = 0;
        }
        if (!std::isfinite(p.rms_px) || p.rms_px > opt.max_rms_px)
            return fail(MDQ_BOARD_E_REPROJ, err, errlen, "reprojection RMS %.3g px > %.3g px",
                        p.rms_px, opt.max_rms_px);
        *pose = p;
        return MDQ_BOARD_OK;
    } catch (const cv::Exception &e) {
        return fail(MDQ_BOARD_E_PNP, err, errlen, "OpenCV: %s", e.msg.c_str());
    } catch (...) {
        return fail(MDQ_BOARD_E_PNP, err, errlen, "board pose failed");
    }
}

} // extern "C"
