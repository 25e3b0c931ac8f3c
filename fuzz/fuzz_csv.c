/* fuzz_csv.c - the CSV reader (tools/common/csv.c) and mdq-calibrate's row parsing: the
   program is included with main renamed, so find_columns / read_row are the real ones, and
   every accepted row goes into mdq_he_add_sample and a refine buffer, then mdq_he_solve and
   the whole judge (res_judge_run: closed form, refinement, convention diagnosis) as
   mdq-calibrate runs it (both setups; bits of the first byte pick the units of each side and
   the --invert-* flags). The input is read through fmemopen, like a file. */
#define main mdq_calibrate_main
#include "../tools/mdq-calibrate.c"
#undef main

#include <math.h>
#include <stdint.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define FUZZ_SAMPLES 64

static mdq_refine_sample storage[FUZZ_SAMPLES];
static mdq_refine_detail detail[FUZZ_SAMPLES];
static res_judgement judgement;

static void fuzz_run(const uint8_t *data, size_t size, const options *o)
{
    FILE *in = fmemopen((void *)data, size, "r");
    if (!in) return;
    mdq_csv_reader r;
    mdq_he_state st;
    mdq_refine_buffer buf;
    columns c;
    char why[256];
    const char *err = NULL;
    mdq_he_init(&st, o->setup);
    mdq_refine_init(&buf, o->setup, storage, FUZZ_SAMPLES);
    if (mdq_csv_open(&r, in) != 0) err = mdq_csv_error(&r);
    else err = find_columns(&r, &c, why, sizeof why);
    while (!err && buf.n < FUZZ_SAMPLES) {
        double e[8], t[8];
        int got = mdq_csv_next(&r);
        if (got <= 0) break;
        if (read_row(&r, &c, o, e, t, why, sizeof why) != NULL) break;
        if (mdq_he_add_sample(&st, e, t) != MDQ_OK) break;
        if (mdq_refine_add(&buf, e, t) != MDQ_OK) abort();   /* the same checks */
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
        res_judge_options jo;
        res_judge_options_default(&jo);
        jo.setup = o->setup;
        jo.robot_units = o->robot_units;
        jo.cam_units = o->cam_units;
        jo.invert_robot = o->invert_robot;
        jo.invert_cam = o->invert_cam;
        if (res_judge_run(&jo, &st, buf.n > 0 ? &buf : NULL, detail, &judgement) != 0) abort();
        if (judgement.message[0] == 0) abort();              /* every verdict says why */
        if (res_judge_usable(judgement.status) && !judgement.have_x) abort();
        if (judgement.have_x)
            for (int i = 0; i < 8; i++)
                if (!isfinite(judgement.X[i])) abort();
    }
    mdq_csv_close(&r);
    fclose(in);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size == 0 || size > 1 << 16) return 0;
    options o;
    memset(&o, 0, sizeof o);
    o.robot_scale = (data[0] & 1) ? 1000.0 : 1.0;
    o.cam_scale = (data[0] & 2) ? 1000.0 : 1.0;
    o.robot_units = (data[0] & 1) ? "m" : "mm";
    o.cam_units = (data[0] & 2) ? "m" : "mm";
    o.invert_robot = (data[0] >> 2) & 1;
    o.invert_cam = (data[0] >> 3) & 1;
    o.setup = MDQ_EYE_TO_HAND;
    fuzz_run(data, size, &o);
    o.setup = MDQ_EYE_IN_HAND;
    fuzz_run(data, size, &o);
    return 0;
}
