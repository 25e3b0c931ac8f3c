/* fuzz_mdqd_pose.c - FS100_POSE handler (mdqd_on_pose) on raw bytes, fed to two daemons
   (settle, and interpolate with the clock offset auto) that see every input. */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static mdqd *settle, *interp;
    if (!settle) {
        settle = fuzz_daemon(MDQD_PAIR_SETTLE, 0);
        interp = fuzz_daemon(MDQD_PAIR_INTERPOLATE, 1);
    }
    if (size > 1 << 20) return 0;
    mdqd_on_pose(&settle->in, data, (int)size);
    mdqd_on_pose(&interp->in, data, (int)size);
    return 0;
}
