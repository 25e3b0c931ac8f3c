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
    std::string s = path.substr(path.find_last_of('/') == std::string::npos
                                    ? 0
                                    : path.find_last_of('/') + 1);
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

int main(int argc, char **argv)
{
    std::string board_path, png, pdf, paper;
    bool paper_given = false;
    double dpi = 300;
    for (int i = 1; i < argc; i++) {
        std::string a = argv[i];
        if (a == "--help" || a == "-h") {
            std::puts(
                "usage: " PROG " --board FILE [--png OUT.png] [--pdf OUT.pdf] [--dpi DPI]\n"
                "                 [--paper a4|a3|letter|tabloid|auto]\n"
                "  --board FILE  aprilgrid YAML (drivers/vision/board.h; layout: mdq or kalibr),\n"
                "                or kalibr:FILE for a Kalibr target YAML as Kalibr writes it\n"
                "  --png OUT     PNG at --dpi (default 300), DPI stored in the file\n"
                "  --pdf OUT     vector PDF, page = paper size; print at 100 % (actual size)\n"
                "  --dpi DPI     PNG resolution, 50..2400\n"
                "  --paper P     a page of that size with a 100 mm scale bar, the board's name,\n"
                "                family, tag size, spacing, ids and axes; refused when the board\n"
                "                does not fit; auto = the smallest that fits (letter, a4,\n"
                "                tabloid, a3). Without it: the board alone with a white margin");
            return 0;
        }
        if (a != "--board" && a != "--png" && a != "--pdf" && a != "--dpi" && a != "--paper")
            return usage_error((a[0] == '-' ? "unknown option '" : "unexpected argument '") + a +
                               "'");
        if (i + 1 >= argc) return usage_error("option " + a + " needs a value");
        const char *v = argv[++i];
        if (a == "--board") board_path = v;
        else if (a == "--png") png = v;
        else if (a == "--pdf") pdf = v;
        else if (a == "--paper") {
            paper = v;
            paper_given = true;
            int n = 0;
            const mdq::PaperSize *p = mdq::paper_sizes(&n);
            bool known = paper == "auto";
            for (int k = 0; k < n; k++) known = known || paper == p[k].name;
            if (!known) return usage_error("--paper must be " + paper_list() + ", not '" + paper + "'");
        } else {
            char *end;
            errno = 0;
            dpi = std::strtod(v, &end);
            if (!*v || *end || errno || !(dpi >= 50 && dpi <= 2400))
                return usage_error("--dpi must be a number in 50..2400");
        }
    }
    if (board_path.empty()) return usage_error("--board FILE is required");
    if (png.empty() && pdf.empty()) return usage_error("give --png and/or --pdf");
    if (!png.empty() && png == pdf) return usage_error("--png and --pdf name the same file");

    char err[256];
    mdq_board board;
    if (mdq_board_load(board_path.c_str(), &board, err, sizeof err) != MDQ_BOARD_OK) {
        std::fprintf(stderr, PROG ": %s\n", err);
        return 1;
    }
    mdq::BoardPattern pat;
    std::string e;
    if (!pat.init(board, &e)) {
        std::fprintf(stderr, PROG ": %s: %s\n", board_path.c_str(), e.c_str());
        return 1;
    }
    std::string title = board.name[0] ? board.name : stem(board_path);
    mdq::Sheet sheet;
    if (!mdq::make_sheet(pat, paper_given ? paper : "", title, &sheet, &e)) {
        std::fprintf(stderr, PROG ": %s: %s\n", board_path.c_str(), e.c_str());
        return 1;
    }

    // Everything to temporaries first; renamed into place only when all are complete.
    std::vector<std::string> tmp;
    auto cleanup = [&]() {
        for (const auto &t : tmp) std::remove(t.c_str());
    };
    std::string png_tmp = png + ".tmp" + std::to_string(getpid());
    std::string pdf_tmp = pdf + ".tmp" + std::to_string(getpid());
    std::string png_note;
    if (!png.empty()) {
        double px = sheet.width_m * dpi / 0.0254 * sheet.height_m * dpi / 0.0254;
        if (px > 4e8) {
            std::fprintf(stderr, PROG ": PNG would be %.0f Mpixels; lower --dpi\n", px / 1e6);
            return 1;
        }
        cv::Mat img;
        if (paper_given) {
            img = mdq::render_sheet_image(sheet, dpi);
        } else {
            cv::Point2d origin;
            img = mdq::render_board_image(pat, dpi, &origin);
        }
        std::vector<uint8_t> bytes;
        tmp.push_back(png_tmp);
        if (!mdq::encode_png_with_dpi(img, dpi, &bytes, &e) || !write_bytes(png_tmp, bytes)) {
            std::fprintf(stderr, PROG ": %s: cannot write\n", png.c_str());
            cleanup();
            return 1;
        }
        char b[160];
        std::snprintf(b, sizeof b, "%s: %dx%d px at %g dpi\n", png.c_str(), img.cols, img.rows,
                      dpi);
        png_note = b;
    }
    if (!pdf.empty()) {
        tmp.push_back(pdf_tmp);
        if (!mdq::write_sheet_pdf(sheet, pdf_tmp, &e)) {
            std::fprintf(stderr, PROG ": %s: cannot write\n", pdf.c_str());
            cleanup();
            return 1;
        }
    }
    if ((!png.empty() && std::rename(png_tmp.c_str(), png.c_str()) != 0) ||
        (!pdf.empty() && std::rename(pdf_tmp.c_str(), pdf.c_str()) != 0)) {
        std::fprintf(stderr, PROG ": cannot rename into place: %s\n", std::strerror(errno));
        cleanup();
        if (!png.empty()) std::remove(png.c_str());
        return 1;
    }
    std::fputs(png_note.c_str(), stdout);
    if (!pdf.empty())
        std::printf("%s: vector PDF, print at 100 %% (actual size, no scaling)\n", pdf.c_str());
    double W = sheet.width_m * 1000, H = sheet.height_m * 1000;
    std::printf("%s%s%.1f x %.1f mm%s; %s layout, %dx%d %s tags, ids %d..%d, black square "
                "%.2f mm, pitch %.2f mm: measure the print and fix tagSize if it differs\n",
                paper_given ? sheet.paper.c_str() : "paper", paper_given ? " (" : " ", W, H,
                paper_given ? (sheet.landscape ? ", landscape)" : ", portrait)") : "",
                mdq_board_layout_name(board.layout), board.cols, board.rows, board.family,
                board.first_id, board.first_id + board.cols * board.rows - 1,
                board.tag_size * 1000, board.tag_size * (1 + board.tag_spacing) * 1000);
    std::printf("board origin (%s) at %.2f mm from the left and %.2f mm from the top edge\n",
                board.layout == MDQ_BOARD_LAYOUT_KALIBR
                    ? "bottom-left corner of tag 0, x right, y up"
                    : "top-left corner of the first tag, x right, y down",
                sheet.board_origin[0] * 1000, sheet.board_origin[1] * 1000);
    return 0;
}
