/* fuzz_common.h - shared set-up of the libFuzzer targets (fuzz/README.md).
 * The daemon targets feed raw bytes to the same entry points the LCM handlers call
 * (mdqd_on_pose / _detections / _target: wire check, lcm-gen decode, validation), on one
 * daemon that lives for the whole run, so state built by earlier inputs (robot ring, image
 * queue, stations, clock history) is exercised too, as in a long-running daemon. */
#ifndef MDQ_FUZZ_COMMON_H
#define MDQ_FUZZ_COMMON_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "daemon.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* The repo root (scripts/fuzz exports MDQ_FUZZ_ROOT) for the example intrinsics / board. */
static const char *fuzz_root(void)
{
    const char *r = getenv("MDQ_FUZZ_ROOT");
    return r ? r : ".";
}

/* One daemon like examples/mdqd.yaml: ca_1 on group 1 (eye-to-hand) and ca_2 on group 2
   (eye-in-hand), both with the sim board and intrinsics; `pairing`, clock offset auto when
   clock_auto. Nothing is published (pub NULL), no journal. Exits on a set-up failure. */
static mdqd *fuzz_daemon(int pairing, int clock_auto)
{
    mdqd_config c;
    char err[1024];
    mdqd_config_default(&c);
    c.pairing = pairing;
    c.clock_auto = clock_auto;
    const char *names[2] = {"ca_1", "ca_2"};
    for (int i = 0; i < 2; i++) {
        mdqd_camera_cfg *cc = &c.cameras[c.ncameras++];
        memset(cc, 0, sizeof *cc);
        snprintf(cc->name, sizeof cc->name, "%s", names[i]);
        cc->group = i + 1;
        cc->setup = i == 0 ? MDQ_EYE_TO_HAND : MDQ_EYE_IN_HAND;
        snprintf(cc->intrinsics, sizeof cc->intrinsics, "%s/examples/sim_camera.yaml", fuzz_root());
        snprintf(cc->board, sizeof cc->board, "%s/examples/sim_board.yaml", fuzz_root());
    }
    mdqd *d = calloc(1, sizeof *d);
    if (!d || mdqd_init(d, &c, NULL, err, sizeof err) != 0) {
        fprintf(stderr, "fuzz: daemon set-up failed: %s\n", d ? err : "out of memory");
        exit(1);
    }
    d->core.quiet = 1;
    return d;
}

#endif
