/* check.h - the CHECK counter of the C++ image tests (test_detect_render, test_detect_single,
   test_detect_cov): CHECK(cond, fmt, ...) counts a pass or prints the failure with its
   numbers; main prints "P passed, F failed" and returns g_fail != 0. */
#ifndef MDQ_TESTS_CHECK_H
#define MDQ_TESTS_CHECK_H

#include <cstdio>

static int g_pass = 0, g_fail = 0;
#define CHECK(cond, ...)                                                                   \
    do {                                                                                   \
        if (cond) g_pass++;                                                                \
        else {                                                                             \
            g_fail++;                                                                      \
            std::printf("FAIL %s:%d: %s: ", __FILE__, __LINE__, #cond);                   \
            std::printf(__VA_ARGS__);                                                      \
            std::printf("\n");                                                             \
        }                                                                                  \
    } while (0)

#endif
