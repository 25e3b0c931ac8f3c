/* fuzz_csv.c - the CSV reader (tools/common/csv.c) and mdq-calibrate's row parsing: the
   program is included with main renamed, so find_columns / read_row are the real ones, and
   every accepted row goes into mdq_he_add_sample, then mdq_he_solve (both setups; the first
   byte picks mm or m). The input is read through fmemopen, like a file. */
#define main mdq_calibrate_main
#include "../tools/mdq-calibrate.c"
#undef main

#include <math.h>
#include <stdint.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void run(const uint8_t *data, size_t size, mdq_setup setup, double scale)
{
    FILE *in = fmemopen((void *)data, size, "r");
    if (!in) return;
    mdq_csv_reader r;
    mdq_he_state st;
    columns c;
    char why[256];
    const char *err = NULL;
    mdq_he_init(&st, setup);
    if (mdq_csv_open(&r, in) != 0) err = mdq_csv_error(&r);
    else err = find_columns(&r, &c, why, sizeof why);
    while (!err) {
        double e[8], t[8];
        int got = mdq_csv_next(&r);
        if (got <= 0) break;
        if (read_row(&r, &c, scale, e, t, why, sizeof why) != NULL) break;
        if (mdq_he_add_sample(&st, e, t) != MDQ_OK) break;
    }
    if (!err) {
        mdq_he_result res;
        if (mdq_he_solve(&st, NULL, &res) == MDQ_OK) {
            /* a solved X is a finite unit dual quaternion: never a wrong-shaped number */
            double n = 0;
            for (int i = 0; i < 8; i++)
                if (!isfinite(res.dq[i])) abort();
            for (int i = 0; i < 4; i++) n += res.dq[i] * res.dq[i];
            if (fabs(n - 1) > 1e-6) abort();
        }
    }
    mdq_csv_close(&r);
    fclose(in);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size == 0 || size > 1 << 16) return 0;
    double scale = (data[0] & 1) ? 1000.0 : 1.0;
    run(data, size, MDQ_EYE_TO_HAND, scale);
    run(data, size, MDQ_EYE_IN_HAND, scale);
    return 0;
}
