// mdq-verify - checks a calibration on an image it did not see: the board's corners
// predicted from the robot pose, X and Y, drawn over the image next to the detected ones,
// the error in px and mm at the board, and whether it is within what the calibration's
// error bars and noise predict (docs/mdq-verify.md).
//
// usage: mdq-verify --calibration X.json --intrinsics CAM.yaml --board BOARD.yaml
//                   --robot-pose "x y z qw qx qy qz" [--out OVERLAY.png] [--json OUT] IMAGE
//        mdq-verify ... --robot ROBOT.csv --camera-images DIR  (one line per image)
//
// Exit: 0 every image consistent, 3 one is not, 1 bad input (a file unreadable, the board
// not found, a calibration without Y or sigma, the robot pose not showing the board), 2
// usage error. One line on stdout per image; every refusal one line on stderr.
#include "board.h"
#include "csv.h"
#include "kalibrgrid.h"
#include "opt.h"
#include "opt_std.h"
#include "plan_cell.h"
#include "tagdetect.h"
#include "tagrender.h"
#include "verify_cal.h"
#include "verify_model.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#define PROG "mdq-verify"

namespace
{

enum { EXIT_CONSISTENT = 0, EXIT_BAD = 1, EXIT_USAGE = 2, EXIT_INCONSISTENT = 3 };

struct Options {
    std::string calibration, intrinsics, board, robot_pose, out, json, robot, images, corners;
    std::string setup, camera;
    double false_alarm = 1e-3;
    std::vector<std::string> inputs;
};

int usage_error(const std::string &msg)
{
    std::fprintf(stderr, PROG ": %s (see " PROG " --help)\n", msg.c_str());
    return EXIT_USAGE;
}

int opt_rate(const opt *e, const char *v, char *why, size_t n)
{
    char *end;
    double d = std::strtod(v, &end);
    if (!*v || *end || !(d > 0 && d < 0.5))
        return std::snprintf(why, n, "--%s must be in (0, 0.5)", e->name), 1;
    *static_cast<double *>(e->dest) = d;
    return 0;
}

const char head[] =
    "usage: " PROG " --calibration X.json --intrinsics CAM.yaml --board BOARD.yaml\n"
    "                  --robot-pose \"x y z qw qx qy qz\" [--out OVERLAY.png] [--json OUT] IMAGE\n"
    "       " PROG " ... --robot ROBOT.csv --camera-images DIR [--out DIR] [--json OUT]\n"
    "Draws the board's corners predicted from the robot pose and the calibration (X, Y)\n"
    "over the image next to the detected ones, prints the error in px and mm at the board\n"
    "and tests it against what the calibration's error bars and noise predict.\n";
const char tail[] = "Exit: 0 consistent, 3 not consistent, 1 bad input, 2 usage error.\n"
                    "The rule and the JSON fields: docs/mdq-verify.md.\n";

int check_options(const Options &o)
{
    if (o.calibration.empty()) return usage_error("--calibration X.json is required");
    if (o.intrinsics.empty()) return usage_error("--intrinsics FILE is required");
    if (o.board.empty()) return usage_error("--board FILE is required");
    if (!o.setup.empty() && o.setup != "eye-to-hand" && o.setup != "eye-in-hand")
        return usage_error("--setup must be eye-to-hand or eye-in-hand");
    bool many = !o.robot.empty() || !o.images.empty();
    if (many) {
        if (o.robot.empty() || o.images.empty())
            return usage_error("--robot and --camera-images go together");
        if (!o.robot_pose.empty() || !o.inputs.empty())
            return usage_error("--robot/--camera-images and --robot-pose IMAGE are exclusive");
        return 0;
    }
    if (o.robot_pose.empty()) return usage_error("--robot-pose \"x y z qw qx qy qz\" is required");
    if (o.inputs.size() != 1) return usage_error("give exactly one IMAGE");
    return 0;
}

// 0 run, 1 help printed, 2 usage error (printed).
int parse_args(int argc, char **argv, Options *o)
{
    opt rate = opt_entry("false-alarm", OPT_CUSTOM, &o->false_alarm, opt_rate, "P",
                         "false-alarm rate of the test (default 0.001; --camera-images:\n"
                         "for the whole set, P / images per image)");
    opt help = OPT_END;
    help.name = "help";
    help.short_name = 'h';
    help.kind = OPT_HELP;
    help.help = "this text";
    const opt table[] = {
        opt_entry("calibration", OPT_CUSTOM, &o->calibration, opt_text, "X.json",
                  "mdq-calibrate's JSON (or mdqd's --result): X, Y_dual_quaternion,\n"
                  "sigma_rotation_rad, sigma_translation_mm"),
        opt_entry("intrinsics", OPT_CUSTOM, &o->intrinsics, opt_text, "FILE",
                  "OpenCV FileStorage YAML of the camera (as mdq-detect)"),
        opt_entry("board", OPT_CUSTOM, &o->board, opt_text, "FILE",
                  "board YAML (drivers/vision/board.h)"),
        opt_entry("robot-pose", OPT_CUSTOM, &o->robot_pose, opt_text, "POSE",
                  "T_robot_ee of the image: \"x y z qw qx qy qz\" (mm)"),
        opt_entry("robot", OPT_CUSTOM, &o->robot, opt_text, "CSV",
                  "many images: image,stamp_us,robot_x..robot_qz (mm; as\n"
                  "mdq-calibrate's --robot), one row per image"),
        opt_entry("camera-images", OPT_CUSTOM, &o->images, opt_text, "DIR",
                  "the images of --robot's rows (its image column's file name,\n"
                  "else STAMP_US.png / .jpg)"),
        opt_entry("out", OPT_CUSTOM, &o->out, opt_text, "PNG|DIR",
                  "write the overlay (--camera-images: a directory, one PNG each)"),
        opt_entry("json", OPT_CUSTOM, &o->json, opt_text, "OUT",
                  "write the result as JSON ('-' = stdout)"),
        opt_entry("corners", OPT_CUSTOM, &o->corners, opt_text, "CSV",
                  "write every corner: image,tag_id,corner,predicted_u_px,\n"
                  "predicted_v_px,detected_u_px,detected_v_px,error_px,error_mm"),
        opt_entry("setup", OPT_CUSTOM, &o->setup, opt_text, "SETUP",
                  "refuse a calibration of another setup (eye-to-hand, eye-in-hand)"),
        opt_entry("camera", OPT_CUSTOM, &o->camera, opt_text, "NAME",
                  "mdqd's --result: the calibration of camera NAME (default: the first)"),
        rate,
        help,
        OPT_END};
    opt input = opt_entry("IMAGE", OPT_CUSTOM, &o->inputs, opt_input, nullptr, nullptr);
    const opt_table t = {head, table, 24, tail, 0, &input};
    opt_error e;
    switch (opt_parse(&t, argc, argv, nullptr, &e)) {
    case OPT_OK: break;
    case OPT_HELP_REQUESTED: opt_usage(&t, stdout); return 1;
    default: return usage_error(opt_error_reason(e));
    }
    return check_options(*o);
}

struct Context {
    Options opt;
    mdq_board board;
    mdq_intrinsics K;
    mdq::TagDetector det;
    mdq_board_pose_options popt;
    mdq::VerifyCal cal;
    std::string setup;
};

// One image's outcome.
struct Check {
    std::string image, why; // why: the bad-input reason ("" when checked)
    mdq::VerifyResult res;
    std::vector<mdq::VerifyCorner> corners;
    double pose_rotation_deg = NAN, pose_translation_mm = NAN;
    int tags = 0;
    std::vector<std::string> warnings;
};

int fail(const std::string &msg)
{
    std::fprintf(stderr, PROG ": %s\n", msg.c_str());
    return EXIT_BAD;
}

int setup(Context &cx)
{
    const Options &o = cx.opt;
    char err[512];
    if (mdq_board_intrinsics_load(o.intrinsics.c_str(), &cx.K, err, sizeof err) != MDQ_BOARD_OK)
        return fail(err);
    if (mdq_board_load(o.board.c_str(), &cx.board, err, sizeof err) != MDQ_BOARD_OK)
        return fail(err);
    mdq::DetectOptions dopt;
    dopt.black_border = cx.board.black_border;
    std::string e;
    if (!cx.det.init(cx.board.family, dopt, &e)) return fail(o.board + ": " + e);
    mdq_board_pose_options_default(&cx.popt);
    if (!mdq::verify_load_calibration(o.calibration, o.camera, o.setup, &cx.cal, &cx.setup, &e))
        return fail(e);
    return 0;
}

// The detector's variance of a corner (px^2 per coordinate): its pose fit's corner sigma,
// and for a tag the blur bias of the two edges that meet at it (board.h EDGE BIAS).
double corner_var(const Context &cx, const mdq::TagObs &t, int k, double sigma_px)
{
    double v = sigma_px * sigma_px;
    if (mdq_board_corners_per_id(&cx.board) == 4) {
        double a = mdq::edge_bias_px(t.cell_across_px[(k + 3) % 4], t.refined),
               b = mdq::edge_bias_px(t.cell_across_px[k], t.refined);
        v += 0.5 * (a * a + b * b);
    }
    return v;
}

// The board in gray as mdq-detect finds it: the corners of the tags its pose used.
bool detect(Context &cx, const cv::Mat &gray, Check *c, mdq_board_pose *pose)
{
    std::string why;
    std::vector<mdq::TagObs> obs = mdq::detect_board_tags(cx.det, cx.board, gray, cx.K, &why);
    for (mdq::TagObs &o : obs) cx.det.refine(gray, cx.K, &o);
    if (obs.empty()) return c->why = "board not found: " + why, false;
    std::vector<int> used;
    char err[256];
    mdq_board_status st = mdq::board_pose(cx.board, cx.K, obs, true, true, &cx.popt, pose, &used,
                                          err, sizeof err);
    if (st != MDQ_BOARD_OK)
        return c->why = std::string("board not found: ") + mdq_board_status_name(st) + ": " + err,
               false;
    double sigma = pose->has_cov ? pose->sigma_px : cx.popt.cov_sigma_floor_px;
    for (const mdq::TagObs &t : obs) {
        double obj[4][3];
        if (std::find(used.begin(), used.end(), t.id) == used.end() ||
            mdq_board_tag_corners(&cx.board, t.id, obj) != MDQ_BOARD_OK)
            continue;
        for (int k = 0; k < mdq_board_corners_per_id(&cx.board); k++) {
            mdq::VerifyCorner vc;
            vc.id = t.id;
            vc.corner = k;
            for (int a = 0; a < 3; a++) vc.board_m[a] = cx.cal.camera_scale * obj[k][a];
            vc.detected_px[0] = t.corners[k][0];
            vc.detected_px[1] = t.corners[k][1];
            vc.det_var_px2 = corner_var(cx, t, k, sigma);
            c->corners.push_back(vc);
        }
    }
    c->tags = static_cast<int>(used.size());
    return true;
}

// Angle (deg) and distance (mm) between the detected and the predicted board poses (the
// detected translation times the calibration's camera scale s).
void pose_difference(const mdq_board_pose &p, const mdq::VerifyResult &r, double s, Check *c)
{
    cv::Matx33d A = mdq::R_from_q(p.q), B = mdq::R_from_q(r.q_cam_board);
    double cs = std::max(
        -1.0,
        std::min(1.0, ((A.t() * B).val[0] + (A.t() * B).val[4] + (A.t() * B).val[8] - 1) / 2));
    c->pose_rotation_deg = std::acos(cs) * 180 / M_PI;
    double d = 0;
    for (int k = 0; k < 3; k++) d += std::pow((s * p.t[k] - r.t_cam_board_m[k]) * 1000, 2);
    c->pose_translation_mm = std::sqrt(d);
}

void cross(cv::Mat &img, cv::Point p, int arm, const cv::Scalar &col)
{
    cv::line(img, p - cv::Point(arm, 0), p + cv::Point(arm, 0), col, 1, cv::LINE_8);
    cv::line(img, p - cv::Point(0, arm), p + cv::Point(0, arm), col, 1, cv::LINE_8);
}

// The overlay: error vectors (yellow), detected corners (green circles, radius
// MARK_RADIUS), predicted corners (red crosses), the result in the top-left corner.
constexpr int MARK_RADIUS = 5;
bool draw(const cv::Mat &gray, const Check &c, const std::string &path)
{
    cv::Mat img;
    cv::cvtColor(gray, img, cv::COLOR_GRAY2BGR);
    auto pt = [](const double p[2]) {
        return cv::Point(static_cast<int>(std::lround(p[0])), static_cast<int>(std::lround(p[1])));
    };
    for (const mdq::VerifyCorner &v : c.corners)
        cv::line(img, pt(v.detected_px), pt(v.predicted_px), cv::Scalar(0, 255, 255), 1,
                 cv::LINE_8);
    for (const mdq::VerifyCorner &v : c.corners)
        cv::circle(img, pt(v.detected_px), MARK_RADIUS, cv::Scalar(0, 255, 0), 1, cv::LINE_8);
    for (const mdq::VerifyCorner &v : c.corners)
        cross(img, pt(v.predicted_px), 3, cv::Scalar(0, 0, 255));
    char b[200];
    std::snprintf(b, sizeof b, "%s: rms %.3f px (bound %.3f), max %.3f px, rms %.3f mm",
                  c.res.consistent ? "consistent" : "NOT consistent", c.res.rms_px,
                  c.res.threshold_px, c.res.max_px, c.res.rms_mm);
    cv::rectangle(img, cv::Rect(0, 0, img.cols, 44), cv::Scalar(0, 0, 0), cv::FILLED);
    cv::putText(img, b, cv::Point(8, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                c.res.consistent ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
    cv::putText(img, "green o: detected   red +: predicted (robot pose, X, Y)", cv::Point(8, 38),
                cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    try {
        return cv::imwrite(path, img);
    } catch (const cv::Exception &) { // no encoder for the name's extension
        return false;
    }
}

// One image at robot pose E; out = the overlay's path ("" = none).
void check_image(Context &cx, const std::string &path, const double E[8], double false_alarm,
                 const std::string &out, Check *c)
{
    c->image = path;
    struct stat st;
    if (stat(path.c_str(), &st) != 0) return void(c->why = std::strerror(errno));
    cv::Mat gray = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (gray.empty()) return void(c->why = "cannot read image");
    if (gray.cols != cx.K.width || gray.rows != cx.K.height) {
        char b[160];
        std::snprintf(b, sizeof b,
                      "image is %dx%d but the intrinsics are for %dx%d: another camera?", gray.cols,
                      gray.rows, cx.K.width, cx.K.height);
        return void(c->why = b);
    }
    mdq_board_pose pose;
    if (!detect(cx, gray, c, &pose)) return;
    std::string err;
    if (!mdq::verify_evaluate(cx.cal, cx.K, E, false_alarm, &c->corners, &c->res, &err))
        return void(c->why = err);
    pose_difference(pose, c->res, cx.cal.camera_scale, c);
    if (c->res.outside > 0)
        c->warnings.push_back(std::to_string(c->res.outside) +
                              " predicted corner(s) outside the image: the robot pose may be "
                              "outside the calibrated workspace");
    if (!out.empty() && !draw(gray, *c, out))
        c->why = out + ": cannot write the overlay (a directory that exists, a .png or .jpg name?)";
}

void print_line(const Check &c)
{
    if (!c.why.empty()) {
        std::fprintf(stderr, PROG ": %s: %s\n", c.image.c_str(), c.why.c_str());
        return;
    }
    const mdq::VerifyResult &r = c.res;
    std::printf("%s: %s: rms %.3f px (predicted %.3f, bound %.3f), max %.3f px, "
                "rms %.3f mm at the board, board %.3f deg / %.3f mm from the prediction, "
                "%d corners\n",
                c.image.c_str(), r.consistent ? "consistent" : "NOT consistent", r.rms_px,
                r.predicted_rms_px, r.threshold_px, r.max_px, r.rms_mm, c.pose_rotation_deg,
                c.pose_translation_mm, r.corners);
    std::fflush(stdout);
    for (const std::string &w : c.warnings)
        std::fprintf(stderr, PROG ": %s: warning: %s\n", c.image.c_str(), w.c_str());
}

// ------------------------------------------------------------------------ JSON ----------

void jnum(FILE *f, const char *key, double v, bool comma = true)
{
    if (std::isfinite(v)) std::fprintf(f, "\"%s\": %.17g", key, v);
    else std::fprintf(f, "\"%s\": null", key);
    if (comma) std::fputs(", ", f);
}

void jstr(FILE *f, const std::string &s)
{
    std::fputc('"', f);
    for (char ch : s) {
        if (ch == '"' || ch == '\\') std::fprintf(f, "\\%c", ch);
        else if (static_cast<unsigned char>(ch) < 0x20) std::fprintf(f, "\\u%04x", ch);
        else std::fputc(ch, f);
    }
    std::fputc('"', f);
}

// The fields of one image (or of the pooled set), without braces.
void json_fields(FILE *f, const mdq::VerifyResult &r, bool consistent, int corners)
{
    jnum(f, "rms_px", r.rms_px);
    jnum(f, "max_px", r.max_px);
    jnum(f, "rms_mm", r.rms_mm);
    jnum(f, "max_mm", r.max_mm);
    jnum(f, "predicted_rms_px", r.predicted_rms_px);
    jnum(f, "threshold_px", r.threshold_px);
    jnum(f, "false_alarm", r.false_alarm);
    std::fprintf(f, "\"consistent\": %s, \"corners\": %d", consistent ? "true" : "false", corners);
}

void json_image(FILE *f, const Check &c)
{
    std::fputs("{\"image\": ", f);
    jstr(f, c.image);
    if (!c.why.empty()) {
        std::fputs(", \"error\": ", f);
        jstr(f, c.why);
        std::fputs("}", f);
        return;
    }
    std::fputs(", ", f);
    json_fields(f, c.res, c.res.consistent, c.res.corners);
    std::fprintf(f, ", \"tags\": %d, ", c.tags);
    jnum(f, "dof", c.res.dof);
    jnum(f, "pose_rotation_deg", c.pose_rotation_deg);
    jnum(f, "pose_translation_mm", c.pose_translation_mm, false);
    std::fputs(", \"warnings\": [", f);
    for (size_t i = 0; i < c.warnings.size(); i++) {
        if (i) std::fputs(", ", f);
        jstr(f, c.warnings[i]);
    }
    std::fputs("]}", f);
}

// Single image: its object. Many: the pooled fields and "images".
bool write_json(const Context &cx, const std::vector<Check> &checks, bool many)
{
    const std::string &p = cx.opt.json;
    FILE *f = p == "-" ? stdout : std::fopen(p.c_str(), "w");
    if (!f) return false;
    if (!many) {
        json_image(f, checks[0]);
        std::fputc('\n', f);
    } else {
        mdq::VerifyResult pool;
        double ss = 0, ssm = 0, tr = 0;
        int n = 0;
        bool all = true;
        for (const Check &c : checks) {
            if (!c.why.empty()) {
                all = false;
                continue;
            }
            n += c.res.corners;
            ss += c.res.rms_px * c.res.rms_px * c.res.corners;
            ssm += c.res.rms_mm * c.res.rms_mm * c.res.corners;
            tr += c.res.trace_S_px2;
            pool.max_px = std::max(pool.max_px, c.res.max_px);
            pool.max_mm = std::max(pool.max_mm, c.res.max_mm);
            all = all && c.res.consistent;
        }
        pool.rms_px = n ? std::sqrt(ss / n) : NAN;
        pool.rms_mm = n ? std::sqrt(ssm / n) : NAN;
        pool.predicted_rms_px = n ? std::sqrt(tr / n) : NAN;
        pool.threshold_px = NAN;
        pool.false_alarm = cx.opt.false_alarm;
        std::fputs("{", f);
        json_fields(f, pool, all, n);
        std::fputs(", \"images\": [\n", f);
        for (size_t i = 0; i < checks.size(); i++) {
            std::fputs("  ", f);
            json_image(f, checks[i]);
            std::fputs(i + 1 < checks.size() ? ",\n" : "\n", f);
        }
        std::fputs("]}\n", f);
    }
    return p == "-" ? std::fflush(f) == 0 : std::fclose(f) == 0;
}

bool write_corners(const std::string &path, const std::vector<Check> &checks)
{
    FILE *f = path == "-" ? stdout : std::fopen(path.c_str(), "w");
    if (!f) return false;
    std::fputs("image,tag_id,corner,predicted_u_px,predicted_v_px,detected_u_px,detected_v_px,"
               "error_px,error_mm\n",
               f);
    for (const Check &c : checks)
        for (const mdq::VerifyCorner &v : c.corners)
            std::fprintf(f, "%s,%d,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f\n", c.image.c_str(), v.id,
                         v.corner, v.predicted_px[0], v.predicted_px[1], v.detected_px[0],
                         v.detected_px[1], v.error_px, v.error_mm);
    return path == "-" ? std::fflush(f) == 0 : std::fclose(f) == 0;
}

// ----------------------------------------------------------------- the robot CSV -------

struct Row {
    std::string image;
    double E[8];
};

std::string basename_of(const std::string &p)
{
    size_t s = p.find_last_of('/');
    return s == std::string::npos ? p : p.substr(s + 1);
}

// The image of a row in dir: its image column's file name, else STAMP_US.png / .jpg.
std::string image_path(const std::string &dir, const std::string &image, const std::string &stamp)
{
    std::string d = dir.empty() || dir.back() == '/' ? dir : dir + "/";
    struct stat st;
    if (!image.empty()) return d + basename_of(image);
    for (const char *ext : {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff"})
        if (stat((d + stamp + ext).c_str(), &st) == 0) return d + stamp + ext;
    return d + stamp + ".png";
}

// The rows of --robot; false + *err (one line) when it cannot be read.
bool read_robot(const Options &o, std::vector<Row> *rows, std::string *err)
{
    FILE *fp = std::fopen(o.robot.c_str(), "r");
    if (!fp) return *err = o.robot + ": " + std::strerror(errno), false;
    mdq_csv_reader r;
    bool ok = mdq_csv_open(&r, fp) == 0;
    static const char *const names[7] = {"robot_x",  "robot_y",  "robot_z", "robot_qw",
                                         "robot_qx", "robot_qy", "robot_qz"};
    int col[7], ci = ok ? mdq_csv_column(&r, "image") : -1,
                cs = ok ? mdq_csv_column(&r, "stamp_us") : -1;
    for (int k = 0; ok && k < 7; k++)
        if ((col[k] = mdq_csv_column(&r, names[k])) < 0)
            ok = (*err = o.robot + ": no column " + names[k], false);
    if (ok && ci < 0 && cs < 0) ok = (*err = o.robot + ": no image or stamp_us column", false);
    int got = 0;
    while (ok && (got = mdq_csv_next(&r)) == 1) {
        double v[7];
        for (int k = 0; ok && k < 7; k++)
            if (mdq_csv_double(&r, col[k], &v[k]) != 0)
                ok = (*err = o.robot + ":" + std::to_string(mdq_csv_line(&r)) + ": " + names[k] +
                             ": not a number",
                      false);
        Row row;
        if (ok && mdq_dq_from_qt(v + 3, v, row.E) != MDQ_OK)
            ok = (*err = o.robot + ":" + std::to_string(mdq_csv_line(&r)) +
                         ": the quaternion is not a unit one",
                  false);
        if (!ok) break;
        row.image = image_path(o.images, ci >= 0 ? mdq_csv_field(&r, ci) : "",
                               cs >= 0 ? mdq_csv_field(&r, cs) : "");
        rows->push_back(row);
    }
    if (ok && got < 0) ok = (*err = o.robot + ": " + mdq_csv_error(&r), false);
    if (!ok && err->empty()) *err = o.robot + ": " + mdq_csv_error(&r);
    if (ok && rows->empty()) ok = (*err = o.robot + ": no rows", false);
    mdq_csv_close(&r);
    std::fclose(fp);
    return ok;
}

// "x y z qw qx qy qz" with a unit quaternion (to 1e-3).
bool parse_pose(const std::string &s, double E[8], std::string *err)
{
    double q[4], x[3];
    char extra;
    if (std::sscanf(s.c_str(), "%lf %lf %lf %lf %lf %lf %lf %c", &x[0], &x[1], &x[2], &q[0], &q[1],
                    &q[2], &q[3], &extra) != 7)
        return *err = "--robot-pose '" + s + "': want \"x y z qw qx qy qz\" (mm)", false;
    double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(std::fabs(n - 1) <= 1e-3))
        return *err = "--robot-pose: the quaternion's norm is " + std::to_string(n) + ", not 1",
               false;
    if (mdq_plan_parse_pose7(s.c_str(), E) != 0)
        return *err = "--robot-pose '" + s + "': want \"x y z qw qx qy qz\" (mm)", false;
    return true;
}

std::string overlay_path(const Options &o, const std::string &image, bool many)
{
    if (o.out.empty() || !many) return o.out;
    std::string b = basename_of(image);
    size_t dot = b.find_last_of('.');
    return o.out + "/" + (dot == std::string::npos ? b : b.substr(0, dot)) + ".png";
}

int run(Context &cx)
{
    const Options &o = cx.opt;
    bool many = !o.robot.empty();
    std::vector<Row> rows(1);
    std::string err;
    if (many && (rows.clear(), !read_robot(o, &rows, &err))) return fail(err);
    if (!many && !parse_pose(o.robot_pose, rows[0].E, &err)) return fail(err);
    if (!many) rows[0].image = o.inputs[0];
    if (many && !o.out.empty() && mkdir(o.out.c_str(), 0777) != 0 && errno != EEXIST)
        return fail(o.out + ": cannot create directory: " + std::strerror(errno));
    double alpha = o.false_alarm / static_cast<double>(rows.size()); // Bonferroni
    std::vector<Check> checks(rows.size());
    int bad = 0, inconsistent = 0;
    for (size_t i = 0; i < rows.size(); i++) {
        check_image(cx, rows[i].image, rows[i].E, alpha, overlay_path(o, rows[i].image, many),
                    &checks[i]);
        print_line(checks[i]);
        bad += !checks[i].why.empty();
        inconsistent += checks[i].why.empty() && !checks[i].res.consistent;
    }
    if (!o.json.empty() && !write_json(cx, checks, many))
        return fail(o.json + ": cannot write: " + std::strerror(errno));
    if (!o.corners.empty() && !write_corners(o.corners, checks))
        return fail(o.corners + ": cannot write: " + std::strerror(errno));
    if (many)
        std::printf("%zu image(s): %zu consistent, %d not, %d not checked\n", rows.size(),
                    rows.size() - inconsistent - bad, inconsistent, bad);
    return bad ? EXIT_BAD : inconsistent ? EXIT_INCONSISTENT : EXIT_CONSISTENT;
}

} // namespace

int main(int argc, char **argv)
{
    Context cx;
    int rc = parse_args(argc, argv, &cx.opt);
    if (rc) return rc == 1 ? 0 : EXIT_USAGE;
    if (setup(cx) != 0) return EXIT_BAD;
    return run(cx);
}
