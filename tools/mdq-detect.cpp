// mdq-detect - AprilTag board poses from images or a camera -> CSV and/or LCM.
//
// usage: mdq-detect --intrinsics FILE --board FILE [--csv OUT] [--publish-url URL]
//                   [--camera NAME] [--debug-dir DIR] [options] (DIR | IMAGE...)
//        mdq-detect ... --video DEVICE|URL --rate HZ [--max-frames N]
//
// Per image: AprilTag detection (libapriltag), edge-based corner refinement and exact
// undistortion of the corners (drivers/vision/tagdetect.h), one PnP over every visible board
// corner refined by Levenberg-Marquardt (board.h; single tag: IPPE-square, both solutions
// compared before refinement, refused when ambiguous, the winner refined), RMS reprojection
// error.
//
// CSV (one row per image with a pose): image,stamp_us,cam_x,cam_y,cam_z,cam_qw,cam_qx,cam_qy,
// cam_qz,reprojection_px,tags,cov_00,cov_01,..,cov_05,cov_11,..,cov_55 -- T_cam_target in
// millimetres, quaternion w >= 0, the RMS reprojection error in (undistorted) pixels, the
// number of tags used, and the pose's 6x6 covariance as its 21 upper-triangle entries
// (board.h POSE COVARIANCE: rotation x y z rad, then translation x y z mm, R = Exp(dtheta)
// R_hat, t = t_hat + dt in the camera frame; empty when the pose has none). `image` is the
// path as given (video: the frame number); stamp_us is the file name's stem when that is an
// integer (a logger's microsecond time stamp), else the file's modification time (video:
// the wall clock at capture). scripts/join-csv pairs these rows with a robot CSV for
// mdq-calibrate.
//
// CORNERS (--corners OUT): one row per corner that went into a pose:
// image,stamp_us,tag_id,corner,u_px,v_px -- the refined corner in distorted pixels as in the
// image (OpenCV's convention: pixel centres on integers), corner 0-3 in the board model's
// order (board.h CORNER ORDER); `image` and stamp_us as in the CSV. mdq-calibrate --method
// reprojection fits X, Y to these.
//
// LCM (--publish-url): mdq.tag_detections_t on MDQ_TAG_DETECTIONS for every image with
// tags (refined corners, distorted pixels as in the image) and mdq.target_pose_t on
// MDQ_TARGET_POSE for every pose (position_mm, orientation w x y z, reprojection_px), and
// beside it mdq.target_pose_cov_t on MDQ_TARGET_POSE_COV (same utime and pose, cov[21]).
//
// Exit: 0 when at least one pose came out, 1 when none did (or a file could not be read /
// written), 2 usage error. Every image without a pose gets one line on stderr, saying what
// was seen (e.g. "no_tags: tags 16-35 seen, board has ids 0-15: wrong --board?").
#include "board.h"
#include "opt.h"
#include "opt_std.h"
#include "kalibrgrid.h"
#include "tagdetect.h"
#include "tagrender.h"

#include <lcm/lcm.h>
#include <mdq_tag_detections_t.h>
#include <mdq_target_pose_cov_t.h>
#include <mdq_target_pose_t.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#define PROG "mdq-detect"

namespace
{

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int)
{
    g_stop = 1;
}

int usage_error(const std::string &msg)
{
    std::fprintf(stderr, PROG ": %s (see " PROG " --help)\n", msg.c_str());
    return 2;
}

struct Options {
    std::string intrinsics, board, csv, url, camera = "camera", debug_dir, video, corners;
    double rate = 0;
    long max_frames = -1;
    float decimate = 2;
    int threads = 2;
    bool refine = true, quiet = false;
    double max_ambiguity = -1, max_rms = -1, ambiguity_floor = -1;
    std::vector<std::string> inputs;
};

bool parse_double(const char *s, double *v)
{
    char *end;
    errno = 0;
    *v = std::strtod(s, &end);
    return *s && !*end && errno == 0 && std::isfinite(*v);
}

// ------------------------------------------------------------------ the option table ----

// What the table writes before it is copied into Options (ints and doubles: opt.h's kinds).
struct Parsed {
    double rate = 0, max_frames = -1, decimate = 2, threads = 2;
    double max_ambiguity = -1, max_rms = -1, ambiguity_floor = -1;
    int no_refine = 0, quiet = 0;
};

constexpr double V_POS = 5e-324; // the smallest positive double: [V_POS, hi] is (0, hi]

// A number (parse_double) in [lo, hi]; the refusal is the entry's bad text.
int opt_number(const opt *e, const char *v, char *why, size_t n)
{
    double d;
    if (!parse_double(v, &d))
        return std::snprintf(why, n, "option --%s: '%s' is not a number", e->name, v), 1;
    if (!(d >= e->lo && d <= e->hi)) return std::snprintf(why, n, "%s", e->bad), 1;
    *static_cast<double *>(e->dest) = d;
    return 0;
}

// The same, a whole number.
int opt_whole(const opt *e, const char *v, char *why, size_t n)
{
    double d;
    if (parse_double(v, &d) && d != std::floor(d)) return std::snprintf(why, n, "%s", e->bad), 1;
    return opt_number(e, v, why, n);
}

opt text(const char *name, std::string *dest, const char *metavar, const char *help)
{
    return opt_entry(name, OPT_CUSTOM, dest, opt_text, metavar, help);
}

opt number(const char *name, double *dest, double lo, double hi, bool whole, const char *bad,
           const char *metavar, const char *help)
{
    opt o = opt_entry(name, OPT_CUSTOM, dest, whole ? opt_whole : opt_number, metavar, help);
    o.lo = lo;
    o.hi = hi;
    o.bad = bad;
    return o;
}

opt help_entry()
{
    opt o = opt_entry("help", OPT_HELP, nullptr, nullptr, nullptr, "this text");
    o.short_name = 'h';
    return o;
}

const char det_head[] = "usage: " PROG
                        " --intrinsics FILE --board FILE [options] (DIR | IMAGE...)\n"
                        "       " PROG
                        " --intrinsics FILE --board FILE [options] --video DEVICE|URL --rate HZ\n";
const char det_tail[] =
    "CSV columns: image,stamp_us,cam_x,cam_y,cam_z,cam_qw,cam_qx,cam_qy,cam_qz,"
    "reprojection_px,tags,cov_00..cov_55 (21 upper-triangle entries of the pose\n"
    "covariance: rotation x y z rad, translation x y z mm, camera frame; docs/vision.md)\n";

// The options that only make sense together; 0 or 2 (line printed).
int check_options(const Options *o)
{
    if (o->intrinsics.empty()) return usage_error("--intrinsics FILE is required"), 2;
    if (o->board.empty()) return usage_error("--board FILE is required"), 2;
    if (o->video.empty() && o->inputs.empty())
        return usage_error("give a directory or image files, or --video"), 2;
    if (!o->video.empty() && !o->inputs.empty())
        return usage_error("--video and image files are exclusive"), 2;
    if (!o->video.empty() && !(o->rate > 0)) return usage_error("--video needs --rate HZ"), 2;
    if (!o->corners.empty() && o->corners == o->csv)
        return usage_error("--corners and --csv name the same file"), 2;
    return 0;
}

// 0 run, 1 help, 2 usage error (printed).
int parse_args(int argc, char **argv, Options *o)
{
    Parsed p;
    const opt table[] = {
        text("intrinsics", &o->intrinsics, "FILE",
             "OpenCV FileStorage YAML: camera_matrix, distortion_coefficients,\n"
             "image_width, image_height"),
        text("board", &o->board, "FILE",
             "aprilgrid YAML (drivers/vision/board.h; print it with mdq-board)"),
        text("csv", &o->csv, "OUT", "write board poses (mm) to OUT ('-' = stdout)"),
        text("corners", &o->corners, "OUT",
             "write the corners used, one per row (image,stamp_us,tag_id,\n"
             "corner,u_px,v_px; distorted pixels) for --method reprojection"),
        text("publish-url", &o->url, "URL",
             "publish tag_detections_t / target_pose_t (+ target_pose_cov_t)\nover LCM"),
        text("camera", &o->camera, "NAME", "camera name in the LCM messages (default 'camera')"),
        text("debug-dir", &o->debug_dir, "DIR",
             "write each image with corners and board axes drawn"),
        text("video", &o->video, "DEV|URL",
             "read a camera (device index) or stream/URL with VideoCapture"),
        number("rate", &p.rate, V_POS, 1000, false, "--rate must be in (0, 1000] Hz", "HZ",
               "frames processed per second with --video (required there)"),
        number("max-frames", &p.max_frames, 1, HUGE_VAL, true,
               "--max-frames must be a positive integer", "N",
               "stop after N processed frames (--video)"),
        number("decimate", &p.decimate, 1, 8, false, "--decimate must be in [1, 8]", "D",
               "AprilTag quad_decimate (default 2; docs/vision.md)"),
        number("threads", &p.threads, 1, 64, true, "--threads must be an integer in 1..64", "N",
               "AprilTag threads (default 2)"),
        opt_entry("no-refine", OPT_FLAG, &p.no_refine, nullptr, nullptr,
                  "AprilTag's corners as they are (no edge refinement)"),
        number("max-ambiguity", &p.max_ambiguity, V_POS, 1, false,
               "--max-ambiguity must be in (0, 1]", "R",
               "single tag: refuse when best/second RMS of the two IPPE\n"
               "solutions > R (default 0.5; board.h SINGLE-TAG AMBIGUITY)"),
        number("ambiguity-floor", &p.ambiguity_floor, 0, 10, false,
               "--ambiguity-floor must be in [0, 10] px", "PX",
               "single tag: the best RMS counts as at least PX in that\n"
               "ratio (corner noise floor; default 0.12, 0 = plain ratio)"),
        number("max-rms", &p.max_rms, V_POS, HUGE_VAL, false, "--max-rms must be > 0", "PX",
               "refuse a pose whose RMS reprojection error exceeds PX (default 2)"),
        opt_entry("quiet", OPT_FLAG, &p.quiet, nullptr, nullptr,
                  "no per-image lines for images with a pose, no summary"),
        help_entry(),
        OPT_END};
    opt input = opt_entry("IMAGE", OPT_CUSTOM, &o->inputs, opt_input, nullptr, nullptr);
    const opt_table t = {det_head, table, 23, det_tail, OPT_DASH_IS_POSITIONAL, &input};
    opt_error e;
    switch (opt_parse(&t, argc, argv, nullptr, &e)) {
    case OPT_OK: break;
    case OPT_HELP_REQUESTED: opt_usage(&t, stdout); return 1;
    default: return usage_error(opt_error_reason(e));
    }
    o->rate = p.rate;
    o->max_frames = static_cast<long>(p.max_frames);
    o->decimate = static_cast<float>(p.decimate);
    o->threads = static_cast<int>(p.threads);
    o->max_ambiguity = p.max_ambiguity;
    o->max_rms = p.max_rms;
    o->ambiguity_floor = p.ambiguity_floor;
    o->refine = !p.no_refine;
    o->quiet = p.quiet != 0;
    return check_options(o);
}

bool has_image_ext(const std::string &name)
{
    static const char *const exts[] = {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm",
                                       ".ppm", ".pbm", ".webp", ".jp2", ".exr", ".hdr",  ".pnm"};
    std::string l = name;
    for (char &c : l) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    for (const char *e : exts) {
        size_t n = std::strlen(e);
        if (l.size() > n && l.compare(l.size() - n, n, e) == 0) return true;
    }
    return false;
}

// Expands directories (their image files, sorted by name); files stay in the given order.
bool expand_inputs(const std::vector<std::string> &in, std::vector<std::string> *out)
{
    for (const std::string &p : in) {
        struct stat st;
        if (stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
            DIR *d = opendir(p.c_str());
            if (!d) {
                std::fprintf(stderr, PROG ": %s: cannot read directory: %s\n", p.c_str(),
                             std::strerror(errno));
                return false;
            }
            std::vector<std::string> names;
            while (struct dirent *e = readdir(d))
                if (e->d_name[0] != '.' && has_image_ext(e->d_name)) names.push_back(e->d_name);
            closedir(d);
            std::sort(names.begin(), names.end());
            std::string base = p;
            if (!base.empty() && base.back() != '/') base += '/';
            for (const auto &n : names) out->push_back(base + n);
            if (names.empty())
                std::fprintf(stderr, PROG ": %s: no image files in directory\n", p.c_str());
        } else {
            out->push_back(p);
        }
    }
    return true;
}

std::string basename_of(const std::string &p)
{
    size_t s = p.find_last_of('/');
    return s == std::string::npos ? p : p.substr(s + 1);
}

int64_t stamp_of_file(const std::string &path)
{
    std::string b = basename_of(path);
    size_t dot = b.find('.');
    std::string stem = b.substr(0, dot);
    if (!stem.empty() && stem.size() <= 18 &&
        std::all_of(stem.begin(), stem.end(), [](char c) { return c >= '0' && c <= '9'; }))
        return std::strtoll(stem.c_str(), nullptr, 10);
    struct stat st;
    if (stat(path.c_str(), &st) != 0) return 0;
    return static_cast<int64_t>(st.st_mtim.tv_sec) * 1000000 + st.st_mtim.tv_nsec / 1000;
}

int64_t now_us()
{
    return std::chrono::duration_cast<std::chrono::microseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
}

// CSV fields are not quoted (tools/common/csv.h): commas and line breaks become '_'.
std::string csv_safe(const std::string &s)
{
    std::string r = s;
    for (char &c : r)
        if (c == ',' || c == '\n' || c == '\r') c = '_';
    return r;
}

struct Context {
    Options opt;
    mdq_board board;
    mdq_intrinsics K;
    mdq::TagDetector det;
    mdq_board_pose_options popt;
    FILE *csv = nullptr;
    FILE *corners = nullptr; // --corners
    lcm_t *lcm = nullptr;
    long ok = 0, failed = 0;
};

void draw_debug(const Context &cx, const cv::Mat &gray, const std::vector<mdq::TagObs> &obs,
                const std::vector<int> &used, const mdq_board_pose *pose, const std::string &status,
                const std::string &path)
{
    cv::Mat img;
    cv::cvtColor(gray, img, cv::COLOR_GRAY2BGR);
    for (const mdq::TagObs &o : obs) {
        bool in = std::find(used.begin(), used.end(), o.id) != used.end();
        cv::Scalar col = in ? cv::Scalar(0, 200, 0) : cv::Scalar(0, 0, 255);
        for (int j = 0; j < 4; j++) {
            cv::Point2d a(o.corners[j][0], o.corners[j][1]),
                b(o.corners[(j + 1) % 4][0], o.corners[(j + 1) % 4][1]);
            cv::line(img, a, b, col, 1, cv::LINE_AA);
            cv::circle(img, a, 3, j == 0 ? cv::Scalar(255, 0, 255) : col, 1, cv::LINE_AA);
        }
        cv::putText(img, std::to_string(o.id), cv::Point2d(o.center[0] - 6, o.center[1] + 4),
                    cv::FONT_HERSHEY_SIMPLEX, 0.4, col, 1, cv::LINE_AA);
    }
    if (pose) {
        cv::Mat Km(3, 3, CV_64F, const_cast<double *>(cx.K.K));
        cv::Mat D(1, cx.K.ndist, CV_64F, const_cast<double *>(cx.K.dist));
        const double *q = pose->q;
        double w = q[0], x = q[1], y = q[2], z = q[3];
        cv::Matx33d R(1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                      2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                      2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y));
        cv::Vec3d rvec;
        cv::Rodrigues(R, rvec);
        cv::Vec3d tvec(pose->t[0], pose->t[1], pose->t[2]);
        double len = cx.board.tag_size * (1 + cx.board.tag_spacing) *
                     std::max(1, std::min(cx.board.cols, cx.board.rows) / 2);
        cv::drawFrameAxes(img, Km, cx.K.ndist ? D : cv::Mat(), rvec, tvec, static_cast<float>(len),
                          2);
    }
    cv::putText(img, status, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.55,
                cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
    if (!cv::imwrite(path, img))
        std::fprintf(stderr, PROG ": %s: cannot write debug image\n", path.c_str());
}

void publish(Context &cx, int64_t stamp, const std::vector<mdq::TagObs> &obs,
             const mdq_board_pose *pose)
{
    if (!cx.lcm) return;
    if (!obs.empty()) {
        std::vector<mdq_tag_detection_t> d(obs.size());
        for (size_t i = 0; i < obs.size(); i++) {
            d[i].id = obs[i].id;
            d[i].hamming = obs[i].hamming;
            d[i].decision_margin = obs[i].decision_margin;
            std::memcpy(d[i].corners, obs[i].corners, sizeof d[i].corners);
            d[i].center[0] = obs[i].center[0];
            d[i].center[1] = obs[i].center[1];
        }
        mdq_tag_detections_t m;
        m.utime = stamp;
        m.camera = const_cast<char *>(cx.opt.camera.c_str());
        m.family = cx.board.family;
        m.ndetections = static_cast<int32_t>(d.size());
        m.detections = d.data();
        if (mdq_tag_detections_t_publish(cx.lcm, "MDQ_TAG_DETECTIONS", &m) != 0)
            std::fprintf(stderr, PROG ": LCM publish of tag_detections_t failed\n");
    }
    if (pose) {
        mdq_target_pose_t m;
        m.utime = stamp;
        m.camera = const_cast<char *>(cx.opt.camera.c_str());
        for (int i = 0; i < 3; i++) m.position_mm[i] = pose->t[i] * 1000.0;
        for (int i = 0; i < 4; i++) m.orientation[i] = pose->q[i];
        m.reprojection_px = pose->rms_px;
        if (mdq_target_pose_t_publish(cx.lcm, "MDQ_TARGET_POSE", &m) != 0)
            std::fprintf(stderr, PROG ": LCM publish of target_pose_t failed\n");
        if (pose->has_cov) {
            mdq_target_pose_cov_t c;
            c.utime = stamp;
            c.camera = m.camera;
            std::memcpy(c.position_mm, m.position_mm, sizeof c.position_mm);
            std::memcpy(c.orientation, m.orientation, sizeof c.orientation);
            mdq_board_cov_upper(pose->cov, c.cov);
            c.sigma_px = pose->sigma_px;
            if (mdq_target_pose_cov_t_publish(cx.lcm, "MDQ_TARGET_POSE_COV", &c) != 0)
                std::fprintf(stderr, PROG ": LCM publish of target_pose_cov_t failed\n");
        }
    }
}

// One image: detection, pose, outputs. `name` labels it in messages and the CSV.
void process(Context &cx, const cv::Mat &gray, const std::string &name, int64_t stamp,
             const std::string &debug_name)
{
    std::string why;
    std::vector<mdq::TagObs> obs;
    std::vector<int> used;
    mdq_board_pose pose;
    bool have_pose = false;
    if (gray.cols != cx.K.width || gray.rows != cx.K.height) {
        char b[160];
        std::snprintf(b, sizeof b, "image is %dx%d but the intrinsics are for %dx%d", gray.cols,
                      gray.rows, cx.K.width, cx.K.height);
        why = b;
    } else {
        std::string none_why; // why nothing usable was found (kalibrgrid.h)
        obs = mdq::detect_board_tags(cx.det, cx.board, gray, cx.K, &none_why);
        std::vector<int> off_board; // detected ids the board does not have
        for (mdq::TagObs &o : obs) {
            double c[4][3];
            if (mdq_board_tag_corners(&cx.board, o.id, c) != MDQ_BOARD_OK)
                off_board.push_back(o.id);
            if (cx.opt.refine) cx.det.refine(gray, cx.K, &o);
        }
        if (obs.empty()) {
            why = none_why;
        } else {
            char err[256];
            mdq_board_status st = mdq::board_pose(cx.board, cx.K, obs, true, true, &cx.popt, &pose,
                                                  &used, err, sizeof err);
            if (st == MDQ_BOARD_OK) {
                have_pose = true;
            } else {
                why = std::string(mdq_board_status_name(st)) + ": " + err;
                if (st == MDQ_BOARD_E_NO_TAGS) {
                    why += ": wrong --board?";
                } else if (2 * off_board.size() > obs.size()) { // most seen are not on it
                    char ids[160];
                    mdq_board_format_ids(off_board.data(), static_cast<int>(off_board.size()), ids,
                                         sizeof ids);
                    why += std::string(" (also seen: ") +
                           (off_board.size() == 1 ? "tag " : "tags ") + ids +
                           ", not on the board: wrong --board?)";
                }
            }
        }
    }
    char status[400];
    if (have_pose) {
        cx.ok++;
        if (pose.ntags == 1)
            std::snprintf(status, sizeof status,
                          "1 tag, rms %.3f px, ambiguity %.2f (other solution %.3f px)",
                          pose.rms_px, pose.ambiguity, pose.alt_rms_px);
        else std::snprintf(status, sizeof status, "%d tags, rms %.3f px", pose.ntags, pose.rms_px);
        if (!cx.opt.quiet) std::fprintf(stderr, PROG ": %s: %s\n", name.c_str(), status);
        if (cx.csv) {
            std::fprintf(cx.csv, "%s,%lld,%.6f,%.6f,%.6f,%.9f,%.9f,%.9f,%.9f,%.4f,%d",
                         csv_safe(name).c_str(), static_cast<long long>(stamp), pose.t[0] * 1000,
                         pose.t[1] * 1000, pose.t[2] * 1000, pose.q[0], pose.q[1], pose.q[2],
                         pose.q[3], pose.rms_px, pose.ntags);
            double up[MDQ_BOARD_COV_UPPER];
            mdq_board_cov_upper(pose.cov, up);
            for (int i = 0; i < MDQ_BOARD_COV_UPPER; i++) {
                if (pose.has_cov) std::fprintf(cx.csv, ",%.9g", up[i]);
                else std::fputc(',', cx.csv);
            }
            std::fputc('\n', cx.csv);
            std::fflush(cx.csv);
        }
        if (cx.corners) {
            for (const mdq::TagObs &t : obs) {
                if (std::find(used.begin(), used.end(), t.id) == used.end()) continue;
                for (int k = 0; k < mdq_board_corners_per_id(&cx.board); k++)
                    std::fprintf(cx.corners, "%s,%lld,%d,%d,%.4f,%.4f\n", csv_safe(name).c_str(),
                                 static_cast<long long>(stamp), t.id, k, t.corners[k][0],
                                 t.corners[k][1]);
            }
            std::fflush(cx.corners);
        }
    } else {
        cx.failed++;
        std::fprintf(stderr, PROG ": %s: %s\n", name.c_str(), why.c_str());
        std::snprintf(status, sizeof status, "no pose: %s", why.c_str());
    }
    publish(cx, stamp, obs, have_pose ? &pose : nullptr);
    if (!cx.opt.debug_dir.empty() && !gray.empty())
        draw_debug(cx, gray, obs, used, have_pose ? &pose : nullptr, status,
                   cx.opt.debug_dir + "/" + debug_name);
}

// Camera, board, detector and pose options into cx; 0 or 1 (line printed).
int setup(Context &cx)
{
    const Options &o = cx.opt;
    char err[256];
    if (mdq_board_intrinsics_load(o.intrinsics.c_str(), &cx.K, err, sizeof err) != MDQ_BOARD_OK) {
        std::fprintf(stderr, PROG ": %s\n", err);
        return 1;
    }
    if (mdq_board_load(o.board.c_str(), &cx.board, err, sizeof err) != MDQ_BOARD_OK) {
        std::fprintf(stderr, PROG ": %s\n", err);
        return 1;
    }
    mdq::DetectOptions dopt;
    dopt.quad_decimate = o.decimate;
    dopt.nthreads = o.threads;
    dopt.refine = o.refine;
    dopt.black_border = cx.board.black_border; // Kalibr boards: 2-cell borders (board.h)
    std::string e;
    if (!cx.det.init(cx.board.family, dopt, &e)) {
        std::fprintf(stderr, PROG ": %s: %s\n", o.board.c_str(), e.c_str());
        return 1;
    }
    if (o.csv.empty() && o.url.empty() && o.debug_dir.empty() && o.corners.empty() && !o.quiet)
        std::fprintf(stderr, PROG ": note: no --csv, --publish-url or --debug-dir: poses are "
                                  "only counted\n");
    mdq_board_pose_options_default(&cx.popt);
    if (o.max_ambiguity > 0) cx.popt.max_ambiguity = o.max_ambiguity;
    if (o.max_rms > 0) cx.popt.max_rms_px = o.max_rms;
    if (o.ambiguity_floor >= 0) cx.popt.ambiguity_floor_px = o.ambiguity_floor;

    return 0;
}

// --debug-dir, --publish-url, --csv and --corners opened (with their headers); 0 or 1.
int open_outputs(Context &cx)
{
    const Options &o = cx.opt;
    if (!o.debug_dir.empty()) {
        struct stat st;
        if (stat(o.debug_dir.c_str(), &st) != 0 && mkdir(o.debug_dir.c_str(), 0777) != 0) {
            std::fprintf(stderr, PROG ": %s: cannot create directory: %s\n", o.debug_dir.c_str(),
                         std::strerror(errno));
            return 1;
        }
    }
    if (!o.url.empty()) {
        cx.lcm = lcm_create(o.url.c_str());
        if (!cx.lcm) {
            std::fprintf(stderr, PROG ": cannot open LCM at '%s'\n", o.url.c_str());
            return 1;
        }
    }
    if (!o.csv.empty()) {
        cx.csv = o.csv == "-" ? stdout : std::fopen(o.csv.c_str(), "w");
        if (!cx.csv) {
            std::fprintf(stderr, PROG ": %s: cannot open for writing: %s\n", o.csv.c_str(),
                         std::strerror(errno));
            if (cx.lcm) lcm_destroy(cx.lcm);
            return 1;
        }
        std::fputs("image,stamp_us,cam_x,cam_y,cam_z,cam_qw,cam_qx,cam_qy,cam_qz,"
                   "reprojection_px,tags",
                   cx.csv);
        for (int i = 0; i < 6; i++) // board.h POSE COVARIANCE, upper triangle
            for (int j = i; j < 6; j++) std::fprintf(cx.csv, ",cov_%d%d", i, j);
        std::fputc('\n', cx.csv);
    }

    if (!o.corners.empty()) {
        cx.corners = o.corners == "-" ? stdout : std::fopen(o.corners.c_str(), "w");
        if (!cx.corners) {
            std::fprintf(stderr, PROG ": %s: cannot open for writing: %s\n", o.corners.c_str(),
                         std::strerror(errno));
            if (cx.csv && cx.csv != stdout) std::fclose(cx.csv);
            if (cx.lcm) lcm_destroy(cx.lcm);
            return 1;
        }
        std::fputs("image,stamp_us,tag_id,corner,u_px,v_px\n", cx.corners);
    }

    return 0;
}

// The images of the command line (files or directories); 0 or 1.
int run_images(Context &cx)
{
    const Options &o = cx.opt;
    std::vector<std::string> files;
    if (!expand_inputs(o.inputs, &files)) return 1;
    for (const std::string &f : files) {
        struct stat st;
        if (stat(f.c_str(), &st) != 0) { // before OpenCV, which logs its own warning line
            cx.failed++;
            std::fprintf(stderr, PROG ": %s: %s\n", f.c_str(), std::strerror(errno));
            continue;
        }
        cv::Mat gray = cv::imread(f, cv::IMREAD_GRAYSCALE);
        if (gray.empty()) {
            cx.failed++;
            std::fprintf(stderr, PROG ": %s: cannot read image\n", f.c_str());
            continue;
        }
        std::string b = basename_of(f);
        size_t dot = b.find_last_of('.');
        process(cx, gray, f, stamp_of_file(f),
                (dot == std::string::npos ? b : b.substr(0, dot)) + ".png");
    }
    return 0;
}

// --video: frames at --rate until the source ends, --max-frames or a signal; 0 or 1.
int run_video(Context &cx)
{
    const Options &o = cx.opt;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    cv::VideoCapture cap;
    bool is_index = std::all_of(o.video.begin(), o.video.end(),
                                [](char c) { return c >= '0' && c <= '9'; });
    if (is_index) cap.open(std::atoi(o.video.c_str()));
    else cap.open(o.video);
    if (!cap.isOpened()) {
        std::fprintf(stderr, PROG ": %s: cannot open video source\n", o.video.c_str());
        if (cx.csv && cx.csv != stdout) std::fclose(cx.csv);
        if (cx.lcm) lcm_destroy(cx.lcm);
        return 1;
    }
    const auto period = std::chrono::duration<double>(1.0 / o.rate);
    auto next = std::chrono::steady_clock::now();
    long frame = 0;
    cv::Mat img, gray;
    // Live sources are read continuously (so frames are fresh); one frame per period
    // is processed. Files and image sequences are processed frame by frame.
    bool live = is_index || o.video.find("://") != std::string::npos;
    while (!g_stop && (o.max_frames < 0 || frame < o.max_frames)) {
        if (live) {
            if (!cap.grab()) break;
            if (std::chrono::steady_clock::now() < next) continue;
            if (!cap.retrieve(img)) break;
        } else {
            std::this_thread::sleep_until(next);
            if (!cap.read(img)) break;
        }
        int64_t stamp = now_us();
        next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
        if (img.channels() == 3) cv::cvtColor(img, gray, cv::COLOR_BGR2GRAY);
        else if (img.channels() == 4) cv::cvtColor(img, gray, cv::COLOR_BGRA2GRAY);
        else gray = img;
        if (gray.depth() != CV_8U) gray.convertTo(gray, CV_8U);
        char nm[32];
        std::snprintf(nm, sizeof nm, "%ld", frame);
        char dn[48];
        std::snprintf(dn, sizeof dn, "frame_%06ld.png", frame);
        process(cx, gray, nm, stamp, dn);
        frame++;
    }
    return 0;
}

// Closes the outputs and prints the summary; the exit code.
int finish(Context &cx)
{
    const Options &o = cx.opt;
    int bad = 0;
    if (cx.csv && cx.csv != stdout) bad = std::fclose(cx.csv) != 0;
    else if (cx.csv) bad = std::fflush(cx.csv) != 0;
    if (bad) std::fprintf(stderr, PROG ": %s: write error\n", o.csv.c_str());
    if (cx.corners) {
        int cbad = cx.corners != stdout ? std::fclose(cx.corners) != 0
                                        : std::fflush(cx.corners) != 0;
        if (cbad) std::fprintf(stderr, PROG ": %s: write error\n", o.corners.c_str());
        bad = bad || cbad;
    }
    if (cx.lcm) lcm_destroy(cx.lcm);
    if (!o.quiet || cx.ok == 0)
        std::fprintf(stderr, PROG ": %ld image(s) with a pose, %ld without\n", cx.ok, cx.failed);
    return (cx.ok > 0 && !bad) ? 0 : 1;
}

} // namespace

int main(int argc, char **argv)
{
    Context cx;
    int rc = parse_args(argc, argv, &cx.opt);
    if (rc) return rc == 1 ? 0 : 2;
    if (setup(cx) != 0 || open_outputs(cx) != 0) return 1;
    if ((cx.opt.video.empty() ? run_images(cx) : run_video(cx)) != 0) return 1;
    return finish(cx);
}
