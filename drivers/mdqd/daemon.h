/*
 * daemon.h - the whole state of mdqd (daemon.c; internal: main.c and the tests see it
 * through mdqd.h, white-box tests include this). One sub-struct per layer, each layer's
 * functions take their own:
 *   ingest (ingest.h) -> pairing (pairing.h) -> calibration (calib.h) -> journal
 *   (journal.h, storage) -> core (core.h)
 * Memory: fixed sizes throughout (config.h bounds); nothing grows with the stream and mdqd
 * allocates nothing after mdqd_create. Below it, lcm-gen's decode allocates each message's
 * strings and arrays (freed by its _decode_cleanup before the handler returns), and the
 * board pose (OpenCV) and LCM's publish allocate internally.
 */
#ifndef MDQD_DAEMON_H
#define MDQD_DAEMON_H

#include "mdqd.h"
#include "core.h"
#include "journal.h"
#include "calib.h"
#include "pairing.h"
#include "ingest.h"

struct mdqd {
    mdqd_core core;
    mdqd_journal journal;
    mdqd_cal cal;
    mdqd_pair pair;
    mdqd_ingest in;
    unsigned char msg[MDQD_MAX_MESSAGE]; /* mdqd_replay_log: the event being read */
};

#endif /* MDQD_DAEMON_H */
