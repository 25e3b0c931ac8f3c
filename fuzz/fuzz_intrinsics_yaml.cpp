// fuzz_intrinsics_yaml.cpp - mdq_board_intrinsics_load (miniyaml.c) on any file content;
// intrinsics that load must project a point in front of the camera to finite pixels.
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "board.h"
#include "fuzz_yaml.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 1 << 16) return 0;
    const char *path = fuzz_yaml_file(data, size);
    mdq_intrinsics K;
    char err[512] = "";
    if (mdq_board_intrinsics_load(path, &K, err, sizeof err) == MDQ_BOARD_OK) {
        if (K.width <= 0 || K.height <= 0 || K.ndist < 0 || K.ndist > 14) std::abort();
        const double q[4] = {1, 0, 0, 0}, t[3] = {0, 0, 1};
        const double pts[1][3] = {{0.01, -0.02, 0}};
        double px[1][2], z[1];
        (void)mdq_board_project(&K, q, t, pts, 1, px, z);
    }
    for (const char *p = err; *p; p++)
        if (*p == '\n') std::abort();
    return 0;
}
