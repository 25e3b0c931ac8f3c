/* fuzz_mdqd_detections.c - MDQ_TAG_DETECTIONS handler (mdqd_on_detections) on raw bytes:
   wire check, decode, per-tag validation, board pose (PnP) when an image is processed. */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static mdqd *settle, *interp;
    if (!settle) {
        settle = fuzz_daemon(MDQD_PAIR_SETTLE, 1);
        interp = fuzz_daemon(MDQD_PAIR_INTERPOLATE, 0);
    }
    if (size > 1 << 20) return 0;
    mdqd_on_detections(&settle->in, data, (int)size);
    mdqd_on_detections(&interp->in, data, (int)size);
    if (settle->pair.nqueue > MDQD_QUEUE / 2) mdqd_flush(settle);
    return 0;
}
