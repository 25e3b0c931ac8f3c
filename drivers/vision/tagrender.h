/*
 * tagrender.h - AprilTag board patterns from the family's own bits: the printable board
 *               (mdq-board) and synthetic camera images of it (tests, bench_detect).
 *               C++17 on OpenCV and libapriltag; the board model is board.h's.
 *
 * TAG CELLS: a family's tag is total_width x total_width cells; the black square the
 * detector finds (board.h's tagSize) is the central width_at_border x width_at_border
 * cells, so one cell is tagSize / width_at_border metres. Cell (cx, cy), cx right, cy
 * down, counted from the top-left of the total_width grid, is
 *     white  when code bit i is 1 for the i with (bit_x[i], bit_y[i]) =
 *            (cx - b, cy - b), b = (total_width - width_at_border) / 2 (MSB first: bit i
 *            is (code >> (nbits - 1 - i)) & 1),
 *     white  on the ring just outside the black square (reversed_border families: the
 *            outermost ring of the black square itself),
 *     black  otherwise inside the total_width grid,
 * exactly as apriltag_to_image() draws it (a test checks the two agree). A family made with
 * a wider black border (family_create(name, black_border), board.h's blackTagBorder) has
 * width_at_border and total_width grown by 2*(black_border - 1) and every bit moved in by
 * black_border - 1 cells: the same code, a thicker black ring, which libapriltag detects
 * like any family. Outside every tag's grid the board is white paper, except layout kalibr's
 * corner squares (board.h). Tags are upright (the family's canonical orientation), tag
 * (row, col) has id firstId + row*tagCols + col (board.h's layouts: row 0 at the top for
 * mdq, at the bottom for kalibr).
 *
 * UNITS: board-plane points in metres in the board frame of board.h (layout mdq: origin at
 * the top-left outer corner of tag firstId's black square, x right, y down; kalibr:
 * Kalibr's target frame, origin at tag 0's bottom-left corner, x right, y up).
 * SHEET coordinates (the printed page): metres from the page's top-left corner, x right,
 * y down, whatever the layout.
 *
 * PIXELS: OpenCV's convention everywhere: pixel (u, v) is centred on integer (u, v) and
 * covers [u - 1/2, u + 1/2] x [v - 1/2, v + 1/2].
 *
 * Errors: functions return false and fill *err with a one-line reason. No global state.
 */
#ifndef MDQ_TAGRENDER_H
#define MDQ_TAGRENDER_H

#include "board.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

struct apriltag_family;

namespace mdq {

class GridPattern;   /* grids.h: board.h's POINT GRIDS, which BoardPattern also draws */

/* Creates the libapriltag family called `name` (tag36h11, tag25h9, tag16h5, tagCircle21h7,
   tagCircle49h12, tagCustom48h12, tagStandard41h12, tagStandard52h13); NULL when unknown.
   black_border > 1 widens the black border to that many cells (TAG CELLS above; classic
   families only: NULL for reversed-border ones); 0 or 1 is the family as shipped.
   Free with family_destroy (same name). The caller owns the family. */
apriltag_family *family_create(const std::string &name, int black_border = 0);
void family_destroy(const std::string &name, apriltag_family *fam);
/* The cells of code `id` of fam (TAG CELLS above): total_width^2 values, row-major, 1 white,
   0 black. false when id >= ncodes. */
bool tag_cells(const apriltag_family *fam, int id, std::vector<uint8_t> *out);
/* Comma-separated list of the names family_create knows. */
const char *family_names();

/* One board's cell pattern, sampled at board-plane points. */
class BoardPattern {
public:
    /* Fails (false, *err) when the family is unknown, an id is past the family's ncodes, or
       neighbouring tags' cell grids would overlap (tagSpacing too small for the family).
       A POINT GRID board (board.h) is drawn by grids.h's GridPattern with one square of
       white paper around its squares (extent = the squares); cell() is then not used. */
    bool init(const mdq_board &board, std::string *err);

    /* Reflectance at board point (x, y) m: 0 black, 1 white (paper). Points outside the
       paper (see paper_min/paper_max) return `outside`. */
    double sample(double x, double y, double outside) const;
    /* Cell value of tag `k` (0..ntags-1, row-major) at cell (cx, cy): 0 black, 1 white. */
    int cell(int k, int cx, int cy) const;
    /* Every black area of the board as board-frame rectangles [x0, x1) x [y0, y1) (m):
       one per horizontal run of black cells, and layout kalibr's corner squares. */
    struct Rect { double x0, y0, x1, y1; };
    std::vector<Rect> black_rects() const;
    /* Board frame y points up the page (layout kalibr). */
    bool y_up() const { return board_.layout == MDQ_BOARD_LAYOUT_KALIBR; }

    const mdq_board &board() const { return board_; }
    int total_width() const { return total_; }
    int width_at_border() const { return wab_; }
    double cell_m() const { return cell_; }
    /* Paper rectangle (m, board frame): the tags plus `margin` on every side; margin is
       the larger of the gap between tags and two cells beyond the tag grid's edge
       (kalibr: beyond the corner squares). */
    double paper_min[2] = {0, 0}, paper_max[2] = {0, 0};
    /* The printed board (m, board frame): the black squares with the white ring around
       each tag the detector needs (mdq), or out to the corner squares (kalibr). Nothing
       else may be drawn in it. */
    double extent_min[2] = {0, 0}, extent_max[2] = {0, 0};

private:
    mdq_board board_{};
    int total_ = 0, wab_ = 0;
    double cell_ = 0, pitch_ = 0;
    std::vector<uint8_t> cells_;     /* ntags * total * total, 1 = white */
    std::shared_ptr<const GridPattern> grid_;   /* POINT GRIDS */
};

/* Printable board: paper_min..paper_max at `dpi`, each pixel the board value at its
   centre (binary: black 0, white 255). The tag edges fall within half a pixel of their
   true place; *origin_px receives the pixel coordinates of the board origin. */
cv::Mat render_board_image(const BoardPattern &pat, double dpi, cv::Point2d *origin_px);

/* PNG bytes of img with a pHYs chunk saying `dpi`, so printers keep the scale. */
bool encode_png_with_dpi(const cv::Mat &img, double dpi, std::vector<uint8_t> *png,
                         std::string *err);

/* Vector PDF of the board (one page, the paper rectangle exactly, one filled rectangle per
   run of black cells, so the print is exact at any printer resolution), hand-written. */
bool write_board_pdf(const BoardPattern &pat, const std::string &path, std::string *err);

/* ------------------------------------------------------------------ sheets ----------
 * A printable page: the board on a standard paper size with what a person needs to print
 * and use it (mdq-board --paper). Layout, in millimetres on the page: a printer margin of
 * MDQ_SHEET_MARGIN_MM on every side; a header (the "print at 100 %" line); the board's
 * extent with MDQ_SHEET_AXES_MM of white around it, where the origin's x and y axes are
 * drawn as arrows (red x, green y) beside the origin corner; a footer with a 100 mm scale
 * bar (10 mm ticks) and the board's name, layout, family, tag size and spacing, the first
 * and last ids and where the origin is. The board needs
 *     width  <= paper width  - 2*(MARGIN + AXES)
 *     height <= paper height - 2*(MARGIN + AXES) - HEADER - FOOTER
 * in portrait or landscape (portrait first). */
#define MDQ_SHEET_MARGIN_MM 10.0
#define MDQ_SHEET_AXES_MM 10.0
#define MDQ_SHEET_HEADER_MM 12.0
#define MDQ_SHEET_FOOTER_MM 30.0

struct PaperSize {
    const char *name;       /* a4, a3, letter, tabloid */
    double width_mm, height_mm;  /* portrait */
};
/* The known papers, smallest area first (letter, a4, tabloid, a3); *n their number. */
const PaperSize *paper_sizes(int *n);

struct SheetItem {
    enum Kind { FILL, LINE, POLY, TEXT } kind = FILL;
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0; /* FILL: [x0, x1) x [y0, y1); LINE: ends;
                                               TEXT: start of the baseline (sheet m) */
    std::vector<cv::Point2d> pts;          /* POLY: a filled convex polygon (sheet m) */
    double width_m = 0;                    /* LINE: stroke width */
    double size_m = 0;                     /* TEXT: font size (em) */
    uint8_t rgb[3] = {0, 0, 0};
    std::string text;                      /* TEXT: printable ASCII */
    bool bold = false;                     /* TEXT: Helvetica-Bold */
};

struct Sheet {
    std::string paper;              /* "a4" ... or "" (the board's own paper, no notes) */
    bool landscape = false;
    double width_m = 0, height_m = 0;
    double board_origin[2] = {0, 0};/* sheet position of the board frame's origin (m) */
    std::vector<SheetItem> items;   /* drawn in order on white */
};

/* The page for `paper` ("a4", "a3", "letter", "tabloid", "auto" = the smallest that fits,
   "" = the board's own paper rectangle with no notes, as render_board_image). `title` is
   printed as the board's name. false + *err (one line, saying what would fit) when the
   paper is unknown or the board does not fit it. */
bool make_sheet(const BoardPattern &pat, const std::string &paper, const std::string &title,
                Sheet *sheet, std::string *err);
/* The sheet at `dpi` as an 8-bit BGR image; fills by pixel centre (as render_board_image),
   lines and text anti-aliased. */
cv::Mat render_sheet_image(const Sheet &sheet, double dpi);
/* The sheet as a one-page vector PDF (Helvetica text), written to `path`. */
bool write_sheet_pdf(const Sheet &sheet, const std::string &path, std::string *err);

/* Synthetic camera image of the board. */
struct CameraRenderOptions {
    int supersample = 4;        /* ss x ss point samples per pixel (box filter) */
    double blur_sigma_px = 0.7; /* Gaussian optics blur after sampling; 0 = none */
    double noise_sigma = 1.5;   /* Gaussian sensor noise, grey levels (0..255); 0 = none */
    double black = 30, white = 220, background = 110;  /* grey levels */
    uint64_t seed = 1;          /* noise seed */
    cv::Rect roi;               /* pixels to render (clipped to the image); empty = all.
                                   Outside it every pixel is `background` before blur and
                                   noise (which cover the whole image): a speed-up for
                                   callers that know where the paper falls */
};

/* Renders T_cam_board (q {w,x,y,z}, t m) through K (with its distortion) by inverse
   mapping every sample through the camera model onto the board plane. Returns an 8-bit
   grey image of K.width x K.height. */
cv::Mat render_camera_image(const BoardPattern &pat, const mdq_intrinsics &K,
                            const double q_cam_board[4], const double t_cam_board[3],
                            const CameraRenderOptions &opt);

/* Rotation matrix of a unit quaternion {w, x, y, z} (Hamilton). */
cv::Matx33d R_from_q(const double q[4]);

/* The error of an estimated board pose in the parameters of its covariance (board.h POSE
   COVARIANCE): e[0..2] = Log(R_true R_hat^T) (rad), e[3..5] = t_true - t_hat (t in m, e in
   mm), so that R_true = Exp(e) R_hat, t_true = t_hat + dt. */
void pose_error6(const double q_true[4], const double t_true[3], const double q_hat[4],
                 const double t_hat[3], double e[6]);

/* The pixels the paper can cover, for CameraRenderOptions.roi: the bounding box of its
   projected outline (T_cam_board q {w,x,y,z}, t m; 32 points per edge) plus 3 px, clipped to
   the image; the whole image (an empty rect) when a point is behind the camera. Exact for a
   camera whose radial distortion is monotonic over the image (the outline then bounds the
   paper's image). */
cv::Rect paper_roi(const BoardPattern &pat, const mdq_intrinsics &K, const double q_cam_board[4],
                   const double t_cam_board[3]);

/* Normalised camera coordinates (x, y) whose distorted projection is the pixel (u, v)
   (OpenCV model of K, up to 14 coefficients not supported: k1 k2 p1 p2 k3 k4 k5 k6 only).
   Iterates to 1e-12 or 50 steps. */
void undistort_exact(const mdq_intrinsics &K, double u, double v, double *x, double *y);

}  // namespace mdq

#endif /* MDQ_TAGRENDER_H */
