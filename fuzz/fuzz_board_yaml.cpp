// fuzz_board_yaml.cpp - mdq_board_load (drivers/vision/board.cpp, miniyaml.c) on any file
// content; a board that loads must give consistent tag corners.
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "board.h"
#include "fuzz_yaml.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 1 << 16) return 0;
    const char *path = fuzz_yaml_file(data, size);
    mdq_board b;
    char err[512] = ""; // untouched on success: the one-line check below reads it
    if (mdq_board_load(path, &b, err, sizeof err) == MDQ_BOARD_OK) {
        int n = mdq_board_ntags(&b);
        if (n < 1 || n > MDQ_BOARD_MAX_TAGS) std::abort();
        double obj[4][3];
        if (mdq_board_tag_corners(&b, b.first_id, obj) != MDQ_BOARD_OK) std::abort();
        if (mdq_board_tag_corners(&b, b.first_id + n - 1, obj) != MDQ_BOARD_OK) std::abort();
        if (mdq_board_tag_corners(&b, b.first_id + n, obj) == MDQ_BOARD_OK) std::abort();
        for (auto &p : obj)
            for (double v : p)
                if (!std::isfinite(v)) std::abort();
    }
    for (const char *p = err; *p; p++)
        if (*p == '\n') std::abort(); // errors are one line
    return 0;
}
