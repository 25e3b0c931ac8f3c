/* fuzz_mdqd_target.c - MDQ_TARGET_POSE handler (mdqd_on_target) and its covariance's
   (MDQ_TARGET_POSE_COV, mdqd_on_target_cov) on raw bytes: each input goes to both
   (the corpus holds both types; the other handler refuses it on the wire or fingerprint). */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static mdqd *settle, *interp;
    if (!settle) {
        settle = fuzz_daemon(MDQD_PAIR_SETTLE, 1);
        interp = fuzz_daemon(MDQD_PAIR_INTERPOLATE, 0);
    }
    if (size > 1 << 20) return 0;
    mdqd_on_target_cov(&settle->in, data, (int)size);
    mdqd_on_target(&settle->in, data, (int)size);
    mdqd_on_target(&interp->in, data, (int)size);
    mdqd_on_target_cov(&interp->in, data, (int)size);
    if (interp->pair.nqueue > MDQD_QUEUE / 2) mdqd_flush(interp);
    return 0;
}
