// mdq-board - render the printable AprilTag board that mdq-detect expects.
//
// usage: mdq-board --board FILE [--png OUT.png] [--pdf OUT.pdf] [--dpi DPI]
//
// The tags are drawn from libapriltag's own code bits (drivers/vision/tagrender.h) in the
// layout of drivers/vision/board.h, on white paper with a margin. PNG: binary pixels at DPI
// (default 300) with the DPI stored in the file (pHYs); tag edges within half a pixel.
// PDF: vector rectangles on a page exactly the paper's size, exact at any printer
// resolution (print at 100 % / "actual size"). Prints the paper size and what to measure.
// Exit: 0 ok, 1 bad board or write error, 2 usage error.
#include "board.h"
#include "tagrender.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#define PROG "mdq-board"

static int usage_error(const std::string &m)
{
    std::fprintf(stderr, PROG ": %s (see " PROG " --help)\n", m.c_str());
    return 2;
}

int main(int argc, char **argv)
{
    std::string board_path, png, pdf;
    double dpi = 300;
    for (int i = 1; i < argc; i++) {
        std::string a = argv[i];
        if (a == "--help" || a == "-h") {
            std::puts("usage: " PROG " --board FILE [--png OUT.png] [--pdf OUT.pdf] [--dpi DPI]\n"
                      "  --board FILE  aprilgrid YAML (drivers/vision/board.h)\n"
                      "  --png OUT     binary PNG at --dpi (default 300), DPI stored in the file\n"
                      "  --pdf OUT     vector PDF, page = paper size; print at actual size\n"
                      "  --dpi DPI     PNG resolution, 50..2400");
            return 0;
        }
        if (a != "--board" && a != "--png" && a != "--pdf" && a != "--dpi")
            return usage_error((a[0] == '-' ? "unknown option '" : "unexpected argument '") + a +
                               "'");
        if (i + 1 >= argc) return usage_error("option " + a + " needs a value");
        const char *v = argv[++i];
        if (a == "--board") board_path = v;
        else if (a == "--png") png = v;
        else if (a == "--pdf") pdf = v;
        else {
            char *end;
            errno = 0;
            dpi = std::strtod(v, &end);
            if (!*v || *end || errno || !(dpi >= 50 && dpi <= 2400))
                return usage_error("--dpi must be a number in 50..2400");
        }
    }
    if (board_path.empty()) return usage_error("--board FILE is required");
    if (png.empty() && pdf.empty()) return usage_error("give --png and/or --pdf");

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
    if (!png.empty()) {
        cv::Point2d origin;
        cv::Mat img = mdq::render_board_image(pat, dpi, &origin);
        if (static_cast<double>(img.cols) * img.rows > 4e8) {
            std::fprintf(stderr, PROG ": PNG would be %dx%d pixels; lower --dpi\n", img.cols,
                         img.rows);
            return 1;
        }
        std::vector<uint8_t> bytes;
        if (!mdq::encode_png_with_dpi(img, dpi, &bytes, &e)) {
            std::fprintf(stderr, PROG ": %s: %s\n", png.c_str(), e.c_str());
            return 1;
        }
        FILE *f = std::fopen(png.c_str(), "wb");
        bool ok = f && std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
        if (f) ok = (std::fclose(f) == 0) && ok;
        if (!ok) {
            std::fprintf(stderr, PROG ": %s: cannot write\n", png.c_str());
            return 1;
        }
        std::printf("%s: %dx%d px at %g dpi\n", png.c_str(), img.cols, img.rows, dpi);
    }
    if (!pdf.empty()) {
        if (!mdq::write_board_pdf(pat, pdf, &e)) {
            std::fprintf(stderr, PROG ": %s\n", e.c_str());
            return 1;
        }
        std::printf("%s: vector PDF, print at actual size (no scaling)\n", pdf.c_str());
    }
    double W = (pat.paper_max[0] - pat.paper_min[0]) * 1000;
    double H = (pat.paper_max[1] - pat.paper_min[1]) * 1000;
    std::printf("paper %.1f x %.1f mm; %dx%d %s tags, ids %d..%d, black square %.2f mm, pitch "
                "%.2f mm: measure the print and fix tagSize if it differs\n",
                W, H, board.cols, board.rows, board.family, board.first_id,
                board.first_id + board.cols * board.rows - 1, board.tag_size * 1000,
                board.tag_size * (1 + board.tag_spacing) * 1000);
    return 0;
}
