// mdq-board - render the printable AprilTag board that mdq-detect expects.
//
// usage: mdq-board --board FILE [--png OUT.png] [--pdf OUT.pdf] [--dpi DPI]
//                  [--paper a4|a3|letter|tabloid|auto]
//
// The tags are drawn from libapriltag's own code bits (drivers/vision/tagrender.h) in the
// layout of drivers/vision/board.h (mdq, or Kalibr's aprilgrid with `layout: kalibr` or a
// "kalibr:FILE" board path). Without --paper the page is the board with a white margin,
// nothing else (as before). With --paper the page is that paper size, checked to hold the
// board, and carries a 100 mm scale bar, the board's name (the YAML's `name`, else the
// file name), layout, family, tag size and spacing, first and last ids, the origin's axes
// and "print at 100 %" (tagrender.h "sheets"). PNG: fills by pixel centre at DPI (default
// 300) with the DPI stored in the file (pHYs); tag edges within half a pixel; grey without
// --paper, colour (the axes) with it. PDF: vector, a page exactly the paper's size, exact
// at any printer resolution (print at 100 % / "actual size").
// Both files are written to temporaries and renamed only when both are complete: on any
// error nothing is left behind. Prints the paper size and what to measure.
// Exit: 0 ok, 1 bad board, board too big for the paper or write error, 2 usage error.
#include "board.h"
#include "opt.h"
#include "opt_std.h"
#include "tagrender.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <unistd.h>

#define PROG "mdq-board"

static int usage_error(const std::string &m)
{
    std::fprintf(stderr, PROG ": %s (see " PROG " --help)\n", m.c_str());
    return 2;
}

static std::string paper_list()
{
    int n = 0;
    const mdq::PaperSize *p = mdq::paper_sizes(&n);
    std::string s;
    for (int i = 0; i < n; i++) s += std::string(i ? ", " : "") + p[i].name;
    return s + " or auto";
}

// The file's name without directories and extension: the sheet's title by default.
static std::string stem(const std::string &path)
{
    std::string s = path.substr(
        path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1);
    size_t dot = s.find_last_of('.');
    return dot == std::string::npos || dot == 0 ? s : s.substr(0, dot);
}

static bool write_bytes(const std::string &path, const std::vector<uint8_t> &bytes)
{
    FILE *f = std::fopen(path.c_str(), "wb");
    bool ok = f && std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
    if (f) ok = (std::fclose(f) == 0) && ok;
    return ok;
}

// ------------------------------------------------------------------ options -------------

struct Options {
    std::string board_path, png, pdf, paper;
    bool paper_given = false;
    double dpi = 300;
};

static int opt_paper(const opt *e, const char *v, char *why, size_t n)
{
    Options *o = static_cast<Options *>(e->dest);
    o->paper = v;
    o->paper_given = true;
    int np = 0;
    const mdq::PaperSize *p = mdq::paper_sizes(&np);
    bool known = o->paper == "auto";
    for (int k = 0; k < np; k++) known = known || o->paper == p[k].name;
    if (known) return 0;
    std::snprintf(why, n, "--paper must be %s, not '%s'", paper_list().c_str(), v);
    return 1;
}

static opt dpi_entry(double *dest)
{
    opt o = opt_entry("dpi", OPT_DOUBLE, dest, nullptr, "DPI", "PNG resolution, 50..2400");
    o.lo = 50;
    o.hi = 2400;
    o.bad = "--dpi must be a number in 50..2400";
    return o;
}

static opt help_entry()
{
    opt o = opt_entry("help", OPT_HELP, nullptr, nullptr, nullptr, nullptr);
    o.short_name = 'h';
    return o;
}

// 0 run, 1 help printed, 2 usage error printed.
static int parse_args(int argc, char **argv, Options *o)
{
    const opt table[] = {
        opt_entry("board", OPT_CUSTOM, &o->board_path, opt_text, "FILE",
                  "aprilgrid YAML (drivers/vision/board.h; layout: mdq or kalibr),\n"
                  "or kalibr:FILE for a Kalibr target YAML as Kalibr writes it"),
        opt_entry("png", OPT_CUSTOM, &o->png, opt_text, "OUT",
                  "PNG at --dpi (default 300), DPI stored in the file"),
        opt_entry("pdf", OPT_CUSTOM, &o->pdf, opt_text, "OUT",
                  "vector PDF, page = paper size; print at 100 % (actual size)"),
        dpi_entry(&o->dpi),
        opt_entry("paper", OPT_CUSTOM, o, opt_paper, "P",
                  "a page of that size with a 100 mm scale bar, the board's name,\n"
                  "family, tag size, spacing, ids and axes; refused when the board\n"
                  "does not fit; auto = the smallest that fits (letter, a4,\n"
                  "tabloid, a3). Without it: the board alone with a white margin"),
        help_entry(),
        OPT_END};
    const opt_table t = {"usage: " PROG
                         " --board FILE [--png OUT.png] [--pdf OUT.pdf] [--dpi DPI]\n"
                         "                 [--paper a4|a3|letter|tabloid|auto]\n",
                         table,
                         16,
                         nullptr,
                         0,
                         nullptr};
    opt_error e;
    switch (opt_parse(&t, argc, argv, nullptr, &e)) {
    case OPT_OK: break;
    case OPT_HELP_REQUESTED: opt_usage(&t, stdout); return 1;
    default: return usage_error(opt_error_reason(e));
    }
    if (o->board_path.empty()) return usage_error("--board FILE is required");
    if (!o->png.empty() && o->png == o->pdf)
        return usage_error("--png and --pdf name the same file");
    return 0;
}

// ------------------------------------------------------------------ the sheet -----------

// The board, its pattern and the sheet; 0 or 1 (line printed).
static int load(const Options &o, mdq_board *board, mdq::BoardPattern *pat, mdq::Sheet *sheet)
{
    char err[256];
    if (mdq_board_load(o.board_path.c_str(), board, err, sizeof err) != MDQ_BOARD_OK) {
        std::fprintf(stderr, PROG ": %s\n", err);
        return 1;
    }
    std::string e;
    if (!pat->init(*board, &e)) {
        std::fprintf(stderr, PROG ": %s: %s\n", o.board_path.c_str(), e.c_str());
        return 1;
    }
    std::string title = board->name[0] ? board->name : stem(o.board_path);
    if (!mdq::make_sheet(*pat, o.paper_given ? o.paper : "", title, sheet, &e)) {
        std::fprintf(stderr, PROG ": %s: %s\n", o.board_path.c_str(), e.c_str());
        return 1;
    }
    return 0;
}

// --png into its temporary (pushed on tmp), the line to print into note; 0 or 1.
static int render_png(const Options &o, const mdq::BoardPattern &pat, const mdq::Sheet &sheet,
                      const std::string &png_tmp, std::vector<std::string> *tmp, std::string *note)
{
    double px = sheet.width_m * o.dpi / 0.0254 * sheet.height_m * o.dpi / 0.0254;
    if (px > 4e8) {
        std::fprintf(stderr, PROG ": PNG would be %.0f Mpixels; lower --dpi\n", px / 1e6);
        return 1;
    }
    cv::Mat img;
    if (o.paper_given) {
        img = mdq::render_sheet_image(sheet, o.dpi);
    } else {
        cv::Point2d origin;
        img = mdq::render_board_image(pat, o.dpi, &origin);
    }
    std::vector<uint8_t> bytes;
    std::string e;
    tmp->push_back(png_tmp);
    if (!mdq::encode_png_with_dpi(img, o.dpi, &bytes, &e) || !write_bytes(png_tmp, bytes)) {
        std::fprintf(stderr, PROG ": %s: cannot write\n", o.png.c_str());
        return 1;
    }
    char b[160];
    std::snprintf(b, sizeof b, "%s: %dx%d px at %g dpi\n", o.png.c_str(), img.cols, img.rows,
                  o.dpi);
    *note = b;
    return 0;
}

// print_summary for a point grid (board.h POINT GRIDS): its points are corners or circles,
// not tags, and the key to fix is the target type's own.
static void print_grid_summary(const Options &o, const mdq_board &b, const mdq::Sheet &sheet)
{
    const int last = b.cols * b.rows - 1;
    std::printf("%s%s%.1f x %.1f mm%s; ", o.paper_given ? sheet.paper.c_str() : "paper",
                o.paper_given ? " (" : " ", sheet.width_m * 1000, sheet.height_m * 1000,
                o.paper_given ? (sheet.landscape ? ", landscape)" : ", portrait)") : "");
    const char *origin;
    if (b.target_type == MDQ_BOARD_CIRCLEGRID) {
        std::printf("%s circle grid, %dx%d circles, ids 0..%d, spacing %.2f mm, circle diameter "
                    "%.2f mm: measure the print and fix spacingMeters if it differs\n",
                    b.asymmetric_grid ? "asymmetric" : "symmetric", b.cols, b.rows, last,
                    b.col_spacing_m * 1000, MDQ_BOARD_CIRCLE_DIAMETER * b.col_spacing_m * 1000);
        origin = "the centre of the top-left circle, x right, y down";
    } else if (b.target_type == MDQ_BOARD_CHARUCO) {
        std::printf("charuco, %dx%d squares, %dx%d inner corners, ids 0..%d, square %.2f mm, "
                    "marker %.2f mm (%s): measure the print and fix squareSize and markerSize if "
                    "they differ\n",
                    b.cols + 1, b.rows + 1, b.cols, b.rows, last, b.col_spacing_m * 1000,
                    b.marker_size_m * 1000, b.dictionary);
        origin = "the top-left corner of the squares, x right, y down";
    } else {
        std::printf("checkerboard, %dx%d squares, %dx%d inner corners, ids 0..%d, square %.2f x "
                    "%.2f mm: measure the print and fix colSpacingMeters / rowSpacingMeters if "
                    "they differ\n",
                    b.cols + 1, b.rows + 1, b.cols, b.rows, last, b.col_spacing_m * 1000,
                    b.row_spacing_m * 1000);
        origin = "the inner corner of the top-left black square, x right, y down";
    }
    std::printf("board origin (%s) at %.2f mm from the left and %.2f mm from the top edge\n",
                origin, sheet.board_origin[0] * 1000, sheet.board_origin[1] * 1000);
}

// What was written and what to measure, on stdout.
static void print_summary(const Options &o, const mdq_board &board, const mdq::Sheet &sheet,
                          const std::string &png_note)
{
    std::fputs(png_note.c_str(), stdout);
    if (!o.pdf.empty())
        std::printf("%s: vector PDF, print at 100 %% (actual size, no scaling)\n", o.pdf.c_str());
    double W = sheet.width_m * 1000, H = sheet.height_m * 1000;
    if (board.target_type != MDQ_BOARD_APRILGRID) {
        print_grid_summary(o, board, sheet);
        return;
    }
    std::printf("%s%s%.1f x %.1f mm%s; %s layout, %dx%d %s tags, ids %d..%d, black square "
                "%.2f mm, pitch %.2f mm: measure the print and fix tagSize if it differs\n",
                o.paper_given ? sheet.paper.c_str() : "paper", o.paper_given ? " (" : " ", W, H,
                o.paper_given ? (sheet.landscape ? ", landscape)" : ", portrait)") : "",
                mdq_board_layout_name(board.layout), board.cols, board.rows, board.family,
                board.first_id, board.first_id + board.cols * board.rows - 1, board.tag_size * 1000,
                board.tag_size * (1 + board.tag_spacing) * 1000);
    std::printf("board origin (%s) at %.2f mm from the left and %.2f mm from the top edge\n",
                board.layout == MDQ_BOARD_LAYOUT_KALIBR
                    ? "bottom-left corner of tag 0, x right, y up"
                    : "top-left corner of the first tag, x right, y down",
                sheet.board_origin[0] * 1000, sheet.board_origin[1] * 1000);
}

int main(int argc, char **argv)
{
    Options o;
    int rc = parse_args(argc, argv, &o);
    if (rc) return rc == 1 ? 0 : rc;
    mdq_board board;
    mdq::BoardPattern pat;
    mdq::Sheet sheet;
    if (load(o, &board, &pat, &sheet) != 0) return 1;
    if (o.png.empty() && o.pdf.empty()) { // the board the detector expects, nothing written
        print_summary(o, board, sheet, "");
        return 0;
    }

    // Everything to temporaries first; renamed into place only when all are complete.
    std::vector<std::string> tmp;
    auto cleanup = [&]() {
        for (const auto &t : tmp) std::remove(t.c_str());
    };
    std::string png_tmp = o.png + ".tmp" + std::to_string(getpid());
    std::string pdf_tmp = o.pdf + ".tmp" + std::to_string(getpid());
    std::string png_note, e;
    if (!o.png.empty() && render_png(o, pat, sheet, png_tmp, &tmp, &png_note) != 0) {
        cleanup();
        return 1;
    }
    if (!o.pdf.empty()) {
        tmp.push_back(pdf_tmp);
        if (!mdq::write_sheet_pdf(sheet, pdf_tmp, &e)) {
            std::fprintf(stderr, PROG ": %s: cannot write\n", o.pdf.c_str());
            cleanup();
            return 1;
        }
    }
    if ((!o.png.empty() && std::rename(png_tmp.c_str(), o.png.c_str()) != 0) ||
        (!o.pdf.empty() && std::rename(pdf_tmp.c_str(), o.pdf.c_str()) != 0)) {
        std::fprintf(stderr, PROG ": cannot rename into place: %s\n", std::strerror(errno));
        cleanup();
        if (!o.png.empty()) std::remove(o.png.c_str());
        return 1;
    }
    print_summary(o, board, sheet, png_note);
    return 0;
}
