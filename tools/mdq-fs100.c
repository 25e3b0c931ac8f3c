/*
 * mdq-fs100 - FS100 (DX200, YRC1000) bridge: reads the Cartesian base-frame position of
 * each control group and the controller status over HSES (UDP) and publishes
 * mdq.fs100_pose_t on LCM, stamped on receipt.
 *
 *   mdq-fs100 --controller HOST[:PORT] [--rate HZ] [--groups 1,2] [--max-groups N]
 *             [--publish-url URL] [--channel NAME] [--timeout-ms MS] [--retries N] [--stats S]
 *   mdq-fs100 --controller HOST --upload-job FILE.JBI [--replace] [--file-port PORT]
 *
 * --upload-job writes the job file to the controller over HSES file control (UDP, port
 * --file-port, default 10041) and exits: fs100_upload.h.
 *
 * Behaviour of the bridge:
 *  - every cycle (1/rate): one status read (0x72), then one position read (0x75,
 *    instance 100 + group) per group; each position reply that validates is published
 *    with running = status bit (1 / 0), or -1 when this cycle's status read failed.
 *    The status is controller-wide (a job is running), not per group. frame is the
 *    reply's data type, passed through (16 = base for instances 101..); a pulse reply is
 *    rejected as malformed. tool is the reply's tool number, passed through: the pose is
 *    the TCP of that tool, not the flange (mdqd checks it against its config). utime is
 *    the PC's wall clock when the reply arrived.
 *  - a request that times out or gets a malformed answer is retried (--retries, default
 *    2) with a fresh request id and a doubled timeout; a wrong request id, a late reply,
 *    a non-zero status or a malformed packet is counted, never published.
 *  - after LOST_AFTER silent requests in a row the controller is "lost": logged once,
 *    then probed with back-off (250 ms doubling to 2 s) until it answers ("back" logged).
 *  - never exits on a controller or network error; SIGINT / SIGTERM end it with exit 0.
 *  - --groups must lie in 1..--max-groups (default 2: an FS100's R1, R2); a controller
 *    with more groups is declared with --max-groups N (N <= 8), else a one-line refusal.
 *  - a one-line summary of the counters goes to stderr every --stats seconds (default
 *    10, 0 = only at exit) and at exit, also while the controller is lost or cannot be
 *    resolved. It ends with the achieved rate of each group, rN_hz = poses of group N
 *    published per second (stats lines: since the previous line; exit: over the run).
 * Exit codes: 0 on a signal, 2 on a usage error (one line on stderr), 1 when LCM cannot
 * be created.
 */
#include <errno.h>
#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>

#include <lcm/lcm.h>
#include <mdq_fs100_pose_t.h>

#include "fs100_upload.h"
#include "hses.h"
#include "hses_file.h"
#include "opt.h"

#define LOST_AFTER 3 /* silent requests in a row before "controller lost" */
#define PROBE_MIN_MS 250
#define PROBE_MAX_MS 2000
#define TIMEOUT_MAX_MS 2000
#define UPLOAD_TIMEOUT_MS 1000 /* --upload-job: per packet, unless --timeout-ms is given */

typedef struct {
    const char *host_port;
    char host[256];
    char port[16];
    double rate_hz;
    int groups[MDQ_HSES_MAX_GROUP];
    int n_groups;
    int max_groups; /* groups the controller has (--max-groups, default 2) */
    const char *url;
    const char *channel;
    int timeout_ms;
    int retries;
    double stats_s;
    const char *upload_job; /* --upload-job FILE: write it to the controller and exit */
    int replace;            /* --replace: delete the controller's file of that name first */
    int file_port;          /* --file-port (HSES file control, default 10041) */
    int timeout_given;
} options;

typedef struct {
    unsigned long requests, replies, published, publish_errors;
    unsigned long timeouts, io_errors, bad_request_id, late, bad_status, malformed;
    unsigned long status_ok, lost_events;
    unsigned long published_group[MDQ_HSES_MAX_GROUP + 1]; /* index = group */
} counters;

typedef struct {
    options opt;
    int sock;
    lcm_t *lcm;
    uint8_t next_id;
    counters c;
    int silent; /* consecutive requests with no answer at all */
    int lost;   /* 1 while the controller is considered lost */
    double lost_since;
    int probe_ms;
    int resolve_logged;
    uint16_t last_added[2]; /* last logged added status: [0] status, [1] position */
    uint8_t last_status[2];
    double start, last_stats; /* monotonic s: start, the previous stats line */
    unsigned long published_at_stats[MDQ_HSES_MAX_GROUP + 1];
} bridge;

/* ------------------------------------------------------------ signals ---- */

static volatile sig_atomic_t g_stop = 0;
static int g_wake[2] = {-1, -1}; /* self-pipe: the handler wakes any poll() */

static void on_signal(int sig)
{
    int saved = errno;
    ssize_t n;
    (void)sig;
    g_stop = 1;
    if (g_wake[1] >= 0) n = write(g_wake[1], "x", 1);
    (void)n;
    errno = saved;
}

static int install_signals(void)
{
    struct sigaction sa;
    int i;
    if (pipe(g_wake) != 0) return -1;
    for (i = 0; i < 2; ++i) {
        int fl = fcntl(g_wake[i], F_GETFL);
        if (fl < 0 || fcntl(g_wake[i], F_SETFL, fl | O_NONBLOCK) != 0) return -1;
        if (fcntl(g_wake[i], F_SETFD, FD_CLOEXEC) != 0) return -1;
    }
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;
    if (sigaction(SIGINT, &sa, NULL) != 0 || sigaction(SIGTERM, &sa, NULL) != 0) return -1;
    sa.sa_handler = SIG_IGN;
    if (sigaction(SIGPIPE, &sa, NULL) != 0) return -1;
    return 0;
}

/* -------------------------------------------------------------- clock ---- */

static double mono_s(void)
{
    struct timespec ts;
    if (clock_gettime(CLOCK_MONOTONIC, &ts) != 0) return 0.0;
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int64_t wall_utime(void)
{
    struct timespec ts;
    if (clock_gettime(CLOCK_REALTIME, &ts) != 0) return 0;
    return (int64_t)ts.tv_sec * 1000000 + (int64_t)(ts.tv_nsec / 1000);
}

/* Sleep up to ms, woken early by a signal. Returns 0, or -1 when stopping. */
static int nap_ms(int ms)
{
    struct pollfd p;
    if (g_stop) return -1;
    if (ms <= 0) return 0;
    p.fd = g_wake[0];
    p.events = POLLIN;
    p.revents = 0;
    if (poll(&p, 1, ms) < 0 && errno != EINTR) return 0;
    return g_stop ? -1 : 0;
}

/* ------------------------------------------------------------ options ---- */

static int parse_int(const char *s, long lo, long hi, int *dest)
{
    char *end = NULL;
    long v;
    if (!s || !*s) return -1;
    errno = 0;
    v = strtol(s, &end, 10);
    if (errno != 0 || !end || *end != '\0' || v < lo || v > hi) return -1;
    *dest = (int)v;
    return 0;
}

/* "host", "host:port", "[v6]", "[v6]:port"; a bare v6 literal (2+ colons) has no port. */
static int parse_controller(const char *s, char *host, size_t hcap, char *port, size_t pcap)
{
    const char *colon, *hs = s, *he;
    int p;
    size_t n;
    if (!s || !*s) return -1;
    snprintf(port, pcap, "%d", MDQ_HSES_PORT);
    if (s[0] == '[') {
        hs = s + 1;
        he = strchr(hs, ']');
        if (!he) return -1;
        if (he[1] == ':') {
            if (parse_int(he + 2, 1, 65535, &p) != 0) return -1;
            snprintf(port, pcap, "%d", p);
        } else if (he[1] != '\0') {
            return -1;
        }
    } else {
        colon = strchr(s, ':');
        if (colon && strchr(colon + 1, ':')) {
            he = s + strlen(s); /* bare IPv6 literal */
        } else if (colon) {
            he = colon;
            if (parse_int(colon + 1, 1, 65535, &p) != 0) return -1;
            snprintf(port, pcap, "%d", p);
        } else {
            he = s + strlen(s);
        }
    }
    n = (size_t)(he - hs);
    if (n == 0 || n >= hcap) return -1;
    memcpy(host, hs, n);
    host[n] = '\0';
    return 0;
}

static int parse_groups(const char *s, int *groups, int *n_groups)
{
    int n = 0, g, i;
    char buf[64], *tok, *save = NULL;
    if (!s || strlen(s) >= sizeof buf) return -1;
    strcpy(buf, s);
    for (tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        if (parse_int(tok, 1, MDQ_HSES_MAX_GROUP, &g) != 0) return -1;
        for (i = 0; i < n; ++i)
            if (groups[i] == g) return -1;
        if (n >= MDQ_HSES_MAX_GROUP) return -1;
        groups[n++] = g;
    }
    if (n == 0) return -1;
    *n_groups = n;
    return 0;
}

/* ------------------------------------------------------------------ options --------- */

#define XSTR(x) #x
#define STR(x) XSTR(x)

static int opt_controller(const opt *e, const char *v, char *why, size_t n)
{
    options *o = e->dest;
    o->host_port = v;
    if (parse_controller(v, o->host, sizeof o->host, o->port, sizeof o->port) == 0) return 0;
    return snprintf(why, n, "bad --controller '%s' (HOST[:PORT])", v), 1;
}

static int opt_groups(const opt *e, const char *v, char *why, size_t n)
{
    options *o = e->dest;
    if (parse_groups(v, o->groups, &o->n_groups) == 0) return 0;
    return snprintf(why, n, "--groups wants distinct numbers 1..%d, e.g. 1,2", MDQ_HSES_MAX_GROUP),
           1;
}

/* An int in [lo, hi] (parse_int); the refusal is the entry's bad text. */
static int opt_int(const opt *e, const char *v, char *why, size_t n)
{
    if (parse_int(v, (long)e->lo, (long)e->hi, e->dest) == 0) return 0;
    return snprintf(why, n, "%s", e->bad), 1;
}

static int opt_channel(const opt *e, const char *v, char *why, size_t n)
{
    if (!*v) return snprintf(why, n, "--channel must not be empty"), 1;
    *(const char **)e->dest = v;
    return 0;
}

static const char fs_tail[] = "Reads a Yaskawa FS100 over HSES (UDP, default port " STR(
    MDQ_HSES_PORT) ") and publishes\n"
                   "mdq.fs100_pose_t (base frame, the TCP of the controller's tool, um / 0.0001 "
                   "deg)\n"
                   "on LCM. Defaults: rate 10 Hz, groups 1, max groups 2 (--groups must lie in\n"
                   "1..N; give --max-groups N, up to " STR(
                       MDQ_HSES_MAX_GROUP) ", for a controller with "
                                           "more), channel\n"
                                           "FS100_POSE, LCM default URL, timeout 100 ms, 2 "
                                           "retries, stats every 10 s (one\n"
                                           "line of counters and the achieved rate per group, also "
                                           "while the controller\n"
                                           "is lost). Runs until SIGINT / SIGTERM, then exits 0.\n"
                                           "--upload-job writes FILE (NAME.JBI, e.g. mdq-plan's "
                                           "job) to the controller over\n"
                                           "HSES file control (UDP port --file-port, default " STR(
                                               MDQ_HSES_FILE_PORT) ") and exits 0 when it is\n"
                                                                   "written, 1 when refused (one "
                                                                   "line: why, and what to do); an "
                                                                   "existing job of\n"
                                                                   "that name is only replaced "
                                                                   "with --replace (deleted "
                                                                   "first). The controller\n"
                                                                   "must be in remote mode.\n";

#define NL "\n                 " /* a new line of the synopsis, under "mdq-fs100" */

/* The table into o; 0, or -1 with the line printed (help: printed, exit 0). */
static int read_options(int argc, char **argv, options *o, int *max_given)
{
    int max_groups = -1;
    const opt table[] = {
        {.name = "controller",
         .kind = OPT_CUSTOM,
         .dest = o,
         .fn = opt_controller,
         .help = "--controller HOST[:PORT] "},
        {.name = "rate",
         .kind = OPT_DOUBLE,
         .dest = &o->rate_hz,
         .lo = 0.01,
         .hi = 1000,
         .bad = "--rate must be in [0.01, 1000] Hz",
         .help = "[--rate HZ] "},
        {.name = "groups",
         .kind = OPT_CUSTOM,
         .dest = o,
         .fn = opt_groups,
         .help = "[--groups 1,2]" NL},
        {.name = "max-groups",
         .kind = OPT_CUSTOM,
         .dest = &max_groups,
         .lo = 1,
         .hi = MDQ_HSES_MAX_GROUP,
         .fn = opt_int,
         .bad = "--max-groups must be in [1, " STR(MDQ_HSES_MAX_GROUP) "]",
         .help = "[--max-groups N] "},
        {.name = "publish-url",
         .kind = OPT_STRING,
         .dest = &o->url,
         .help = "[--publish-url URL] "},
        {.name = "channel",
         .kind = OPT_CUSTOM,
         .dest = &o->channel,
         .fn = opt_channel,
         .help = "[--channel NAME]" NL},
        {.name = "timeout-ms",
         .kind = OPT_CUSTOM,
         .dest = &o->timeout_ms,
         .lo = 1,
         .hi = TIMEOUT_MAX_MS,
         .fn = opt_int,
         .bad = "--timeout-ms must be in [1, " STR(TIMEOUT_MAX_MS) "]",
         .help = "[--timeout-ms MS] "},
        {.name = "retries",
         .kind = OPT_CUSTOM,
         .dest = &o->retries,
         .lo = 0,
         .hi = 10,
         .fn = opt_int,
         .bad = "--retries must be in [0, 10]",
         .help = "[--retries N] "},
        {.name = "stats",
         .kind = OPT_DOUBLE,
         .dest = &o->stats_s,
         .lo = 0,
         .hi = 86400,
         .bad = "--stats must be in [0, 86400] s",
         .help = "[--stats SECONDS]\n"},
        {.name = "upload-job",
         .kind = OPT_STRING,
         .dest = &o->upload_job,
         .help = "       mdq-fs100 --controller HOST --upload-job FILE.JBI [--replace]" NL},
        {.name = "replace", .kind = OPT_FLAG, .dest = &o->replace, .help = NULL},
        {.name = "file-port",
         .kind = OPT_CUSTOM,
         .dest = &o->file_port,
         .lo = 1,
         .hi = 65535,
         .fn = opt_int,
         .bad = "--file-port must be in [1, 65535]",
         .help = "[--file-port PORT]\n"},
        {.name = "help", .short_name = 'h', .kind = OPT_HELP},
        OPT_END};
    const opt_table t = {"usage: mdq-fs100 ",
                         table,
                         0,
                         fs_tail,
                         OPT_UNKNOWN_NEEDS_VALUE | OPT_POSITIONAL_IS_OPTION,
                         NULL};
    opt_error e;
    switch (opt_parse(&t, argc, argv, NULL, &e)) {
    case OPT_OK: break;
    case OPT_HELP_REQUESTED: opt_usage(&t, stdout); exit(0);
    case OPT_E_NO_VALUE:
        fprintf(stderr, "mdq-fs100: %s needs a value or is unknown (see --help)\n", e.arg);
        return -1;
    case OPT_E_BAD_VALUE: fprintf(stderr, "mdq-fs100: %s\n", e.why); return -1;
    default: fprintf(stderr, "mdq-fs100: unknown option %s (see --help)\n", e.arg); return -1;
    }
    *max_given = max_groups >= 0;
    o->timeout_given = o->timeout_ms > 0;
    if (*max_given) o->max_groups = max_groups;
    return 0;
}
#undef NL

static int parse_args(int argc, char **argv, options *o)
{
    int i, max_given = 0;
    memset(o, 0, sizeof *o);
    o->rate_hz = 10.0;
    o->groups[0] = 1;
    o->n_groups = 1;
    o->max_groups = 2;
    o->url = NULL;
    o->channel = "FS100_POSE";
    o->timeout_ms = 0; /* 100 ms for the bridge, UPLOAD_TIMEOUT_MS for uploads */
    o->retries = 2;
    o->stats_s = 10.0;
    o->file_port = MDQ_HSES_FILE_PORT;
    if (read_options(argc, argv, o, &max_given) != 0) return -1;
    if (!o->timeout_given) o->timeout_ms = o->upload_job ? UPLOAD_TIMEOUT_MS : 100;
    if (!o->host_port) {
        fprintf(stderr, "mdq-fs100: --controller is required (see --help)\n");
        return -1;
    }
    if (o->replace && !o->upload_job) {
        fprintf(stderr, "mdq-fs100: --replace goes with --upload-job (see --help)\n");
        return -1;
    }
    for (i = 0; i < o->n_groups; ++i)
        if (o->groups[i] > o->max_groups) {
            fprintf(stderr,
                    "mdq-fs100: --groups: group %d is outside 1..%d (--max-groups %d%s); if "
                    "this controller has R%d, give --max-groups %d or more\n",
                    o->groups[i], o->max_groups, o->max_groups,
                    max_given ? "" : ", the default: an FS100 has R1 and R2", o->groups[i],
                    o->groups[i]);
            return -1;
        }
    return 0;
}

/* ------------------------------------------------------------ network ---- */

/* Resolve and connect a UDP socket to the controller (connected: the kernel drops
   datagrams from any other source, and ICMP unreachable shows up as ECONNREFUSED).
   Returns 0 or -1 (logged once until it succeeds). */
static int open_socket(bridge *b)
{
    struct addrinfo hints, *res = NULL, *ai;
    int rc, fd = -1;
    memset(&hints, 0, sizeof hints);
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_DGRAM;
    hints.ai_protocol = IPPROTO_UDP;
    rc = getaddrinfo(b->opt.host, b->opt.port, &hints, &res);
    if (rc != 0) {
        if (!b->resolve_logged)
            fprintf(stderr, "mdq-fs100: cannot resolve %s: %s (retrying)\n", b->opt.host,
                    gai_strerror(rc));
        b->resolve_logged = 1;
        return -1;
    }
    for (ai = res; ai; ai = ai->ai_next) {
        fd = socket(ai->ai_family, ai->ai_socktype, ai->ai_protocol);
        if (fd < 0) continue;
        if (connect(fd, ai->ai_addr, ai->ai_addrlen) == 0) break;
        close(fd);
        fd = -1;
    }
    freeaddrinfo(res);
    if (fd < 0) {
        if (!b->resolve_logged)
            fprintf(stderr, "mdq-fs100: cannot open UDP to %s:%s: %s (retrying)\n", b->opt.host,
                    b->opt.port, strerror(errno));
        b->resolve_logged = 1;
        return -1;
    }
    (void)fcntl(fd, F_SETFD, FD_CLOEXEC);
    if (b->resolve_logged)
        fprintf(stderr, "mdq-fs100: controller address %s:%s resolved\n", b->opt.host, b->opt.port);
    b->resolve_logged = 0;
    b->sock = fd;
    return 0;
}

enum { KIND_STATUS = 0, KIND_POSITION = 1 };
enum { TX_OK, TX_STATUS, TX_BAD, TX_SILENT, TX_STOP };

/* One attempt: send the request, wait up to timeout_ms for its reply. Replies with another
   request id (late or foreign) are counted and skipped. TX_OK: *pos or *st filled, *utime
   stamped on receipt. TX_STATUS: the controller answered a non-zero status. TX_BAD:
   malformed. TX_SILENT: timeout or socket error. */
static int attempt(bridge *b, int kind, int group, int timeout_ms, mdq_hses_position *pos,
                   mdq_hses_robot_status *st, int64_t *utime, mdq_hses_reply *rep)
{
    uint8_t req[MDQ_HSES_HEADER_SIZE], buf[MDQ_HSES_MAX_PACKET + 64];
    size_t len = 0;
    uint8_t id = b->next_id++;
    mdq_hses_status s;
    double deadline;
    if (kind == KIND_POSITION) s = mdq_hses_encode_position_read(id, group, req, sizeof req, &len);
    else s = mdq_hses_encode_status_read(id, req, sizeof req, &len);
    if (s != MDQ_HSES_OK) return TX_BAD; /* cannot happen: groups are validated */
    ++b->c.requests;
    if (send(b->sock, req, len, 0) < 0) {
        ++b->c.io_errors;
        return TX_SILENT;
    }
    deadline = mono_s() + 1e-3 * timeout_ms;
    for (;;) {
        struct pollfd p[2];
        int wait_ms = (int)((deadline - mono_s()) * 1000.0 + 0.999);
        ssize_t n;
        int64_t t;
        if (g_stop) return TX_STOP;
        if (wait_ms <= 0) {
            ++b->c.timeouts;
            return TX_SILENT;
        }
        p[0].fd = b->sock;
        p[0].events = POLLIN;
        p[1].fd = g_wake[0];
        p[1].events = POLLIN;
        p[0].revents = p[1].revents = 0;
        if (poll(p, 2, wait_ms) < 0) {
            if (errno == EINTR) continue;
            ++b->c.io_errors;
            return TX_SILENT;
        }
        if (p[1].revents) return TX_STOP;
        if (!(p[0].revents & (POLLIN | POLLERR))) continue;
        n = recv(b->sock, buf, sizeof buf, 0);
        t = wall_utime();
        if (n < 0) {
            if (errno == EINTR || errno == EAGAIN) continue;
            ++b->c.io_errors; /* e.g. ECONNREFUSED: nobody on the port */
            return TX_SILENT;
        }
        if (kind == KIND_POSITION) s = mdq_hses_parse_position(buf, (size_t)n, id, pos, rep);
        else s = mdq_hses_parse_status(buf, (size_t)n, id, st, rep);
        if (s == MDQ_HSES_E_REQUEST_ID) {
            uint8_t behind = (uint8_t)(id - rep->request_id);
            if (behind >= 1 && behind <= 32)
                ++b->c.late; /* an answer to an earlier, timed-out request */
            else ++b->c.bad_request_id;
            b->silent = 0; /* something HSES-shaped is there */
            continue;
        }
        if (s == MDQ_HSES_OK) {
            ++b->c.replies;
            *utime = t;
            return TX_OK;
        }
        if (s == MDQ_HSES_E_STATUS) {
            ++b->c.bad_status;
            return TX_STATUS;
        }
        ++b->c.malformed;
        return TX_BAD;
    }
}

static void note_status_error(bridge *b, int kind, int group, const mdq_hses_reply *rep)
{
    if (rep->status == b->last_status[kind] && rep->added_status == b->last_added[kind]) return;
    b->last_status[kind] = rep->status;
    b->last_added[kind] = rep->added_status;
    if (kind == KIND_POSITION)
        fprintf(stderr,
                "mdq-fs100: position read of R%d refused: status 0x%02x added status 0x%04x\n",
                group, rep->status, rep->added_status);
    else
        fprintf(stderr, "mdq-fs100: status read refused: status 0x%02x added status 0x%04x\n",
                rep->status, rep->added_status);
}

static void went_silent(bridge *b)
{
    if (++b->silent < LOST_AFTER || b->lost) return;
    b->lost = 1;
    b->lost_since = mono_s();
    b->probe_ms = PROBE_MIN_MS;
    ++b->c.lost_events;
    fprintf(stderr, "mdq-fs100: controller %s:%s lost (no answer to %d requests); retrying\n",
            b->opt.host, b->opt.port, b->silent);
}

static void answered(bridge *b)
{
    b->silent = 0;
    if (!b->lost) return;
    b->lost = 0;
    fprintf(stderr, "mdq-fs100: controller %s:%s back after %.1f s\n", b->opt.host, b->opt.port,
            mono_s() - b->lost_since);
}

/* A request with retries (only one attempt while lost). Returns TX_OK, TX_STATUS,
   TX_BAD, TX_SILENT or TX_STOP. */
static int transact(bridge *b, int kind, int group, mdq_hses_position *pos,
                    mdq_hses_robot_status *st, int64_t *utime)
{
    int tries = b->lost ? 1 : 1 + b->opt.retries;
    int timeout = b->opt.timeout_ms, i, r = TX_SILENT, any_answer = 0;
    mdq_hses_reply rep;
    memset(&rep, 0, sizeof rep);
    for (i = 0; i < tries; ++i) {
        r = attempt(b, kind, group, timeout, pos, st, utime, &rep);
        if (r == TX_STOP) return r;
        if (r != TX_SILENT) any_answer = 1;
        if (r == TX_OK || r == TX_STATUS) break;
        timeout = timeout * 2 > TIMEOUT_MAX_MS ? TIMEOUT_MAX_MS : timeout * 2;
    }
    if (any_answer) answered(b);
    else went_silent(b);
    if (r == TX_STATUS) note_status_error(b, kind, group, &rep);
    return r;
}

/* -------------------------------------------------------------- cycle ---- */

static void publish(bridge *b, int group, const mdq_hses_position *p, int64_t utime, int running)
{
    mdq_fs100_pose_t m;
    memset(&m, 0, sizeof m);
    m.utime = utime;
    m.group = (int16_t)group;
    m.frame = p->frame;
    m.form = p->form;
    m.tool = p->tool;
    m.user_frame = p->user_frame;
    m.x_um = p->x_um;
    m.y_um = p->y_um;
    m.z_um = p->z_um;
    m.rx_e4deg = p->rx_e4deg;
    m.ry_e4deg = p->ry_e4deg;
    m.rz_e4deg = p->rz_e4deg;
    m.running = (int8_t)running;
    if (mdq_fs100_pose_t_publish(b->lcm, b->opt.channel, &m) == 0) {
        ++b->c.published;
        ++b->c.published_group[group];
    } else ++b->c.publish_errors;
}

/* One line of counters, then rN_hz per group: poses published per second since the
   previous line ("stats") or since the start ("exit"). */
static void print_stats(bridge *b, const char *when, double now)
{
    const counters *c = &b->c;
    int exiting = strcmp(when, "exit") == 0, i;
    double since = exiting ? b->start : b->last_stats, dt = now - since;
    char rates[MDQ_HSES_MAX_GROUP * 24] = "";
    size_t used = 0;
    for (i = 0; i < b->opt.n_groups; ++i) {
        int g = b->opt.groups[i];
        unsigned long n = c->published_group[g] - (exiting ? 0 : b->published_at_stats[g]);
        int w = snprintf(rates + used, sizeof rates - used, " r%d_hz=%.1f", g,
                         dt > 0 ? (double)n / dt : 0.0);
        if (w > 0 && (size_t)w < sizeof rates - used) used += (size_t)w;
    }
    fprintf(stderr,
            "mdq-fs100: %s requests=%lu replies=%lu published=%lu timeouts=%lu io_errors=%lu "
            "bad_request_id=%lu late=%lu bad_status=%lu malformed=%lu publish_errors=%lu "
            "lost=%lu state=%s%s\n",
            when, c->requests, c->replies, c->published, c->timeouts, c->io_errors,
            c->bad_request_id, c->late, c->bad_status, c->malformed, c->publish_errors,
            c->lost_events, b->lost ? "lost" : (b->sock < 0 ? "unresolved" : "ok"), rates);
    b->last_stats = now;
    memcpy(b->published_at_stats, c->published_group, sizeof b->published_at_stats);
}

/* The stats line when --stats seconds have passed since the previous one. */
static void maybe_stats(bridge *b)
{
    double now = mono_s();
    if (b->opt.stats_s > 0 && now - b->last_stats >= b->opt.stats_s) print_stats(b, "stats", now);
}

/* Sleep ms (woken early by a signal), printing the stats line whenever it is due, so it
   keeps coming while the controller is lost. 0, or -1 when stopping. */
static int rest(bridge *b, int ms)
{
    double end = mono_s() + 1e-3 * ms;
    for (;;) {
        double now, left;
        int slice;
        maybe_stats(b);
        now = mono_s();
        left = end - now;
        if (left <= 0) return g_stop ? -1 : 0;
        if (b->opt.stats_s > 0 && b->last_stats + b->opt.stats_s - now < left)
            left = b->last_stats + b->opt.stats_s - now;
        slice = (int)(left * 1000.0 + 0.999);
        if (nap_ms(slice < 1 ? 1 : slice) != 0) return -1;
    }
}

/* One normal cycle: status, then every group. Returns -1 when stopping. */
static int cycle(bridge *b)
{
    mdq_hses_robot_status st;
    mdq_hses_position pos;
    int64_t t = 0;
    int running = -1, i, r;
    memset(&st, 0, sizeof st);
    r = transact(b, KIND_STATUS, 0, NULL, &st, &t);
    if (r == TX_STOP) return -1;
    if (r == TX_OK) {
        running = st.running ? 1 : 0;
        ++b->c.status_ok;
    }
    for (i = 0; i < b->opt.n_groups && !b->lost; ++i) {
        r = transact(b, KIND_POSITION, b->opt.groups[i], &pos, NULL, &t);
        if (r == TX_STOP) return -1;
        if (r == TX_OK) publish(b, b->opt.groups[i], &pos, t, running);
    }
    return 0;
}

int main(int argc, char **argv)
{
    bridge b;
    double period, next;
    memset(&b, 0, sizeof b);
    b.sock = -1;
    if (parse_args(argc, argv, &b.opt) != 0) return 2; /* the reason is one line */
    if (b.opt.upload_job) {
        char port[16];
        snprintf(port, sizeof port, "%d", b.opt.file_port);
        return fs100_upload(b.opt.host, port, b.opt.upload_job, b.opt.replace, b.opt.timeout_ms);
    }
    if (install_signals() != 0) {
        fprintf(stderr, "mdq-fs100: cannot install signal handlers: %s\n", strerror(errno));
        return 1;
    }
    b.lcm = lcm_create(b.opt.url);
    if (!b.lcm) {
        fprintf(stderr, "mdq-fs100: cannot create LCM for '%s'\n",
                b.opt.url ? b.opt.url : "(default)");
        return 1;
    }
    b.next_id = (uint8_t)(time(NULL) & 0xFF);
    period = 1.0 / b.opt.rate_hz;
    fprintf(stderr, "mdq-fs100: reading %s:%s at %.3g Hz, %d group(s), publishing on %s\n",
            b.opt.host, b.opt.port, b.opt.rate_hz, b.opt.n_groups, b.opt.channel);
    next = mono_s();
    b.start = b.last_stats = next;
    while (!g_stop) {
        double now;
        maybe_stats(&b);
        if (b.sock < 0 && open_socket(&b) != 0) {
            if (rest(&b, PROBE_MAX_MS) != 0) break;
            continue;
        }
        if (b.lost) {
            /* one probe, then back off */
            mdq_hses_robot_status st;
            int64_t t;
            int r = transact(&b, KIND_STATUS, 0, NULL, &st, &t);
            if (r == TX_STOP) break;
            if (b.lost) {
                if (rest(&b, b.probe_ms) != 0) break;
                b.probe_ms = b.probe_ms * 2 > PROBE_MAX_MS ? PROBE_MAX_MS : b.probe_ms * 2;
                next = mono_s();
                continue;
            }
        }
        if (cycle(&b) != 0) break;
        now = mono_s();
        next += period;
        if (next < now) next = now; /* overrun: do not try to catch up */
        if (rest(&b, (int)((next - now) * 1000.0)) != 0) break;
    }
    print_stats(&b, "exit", mono_s());
    if (b.sock >= 0) close(b.sock);
    lcm_destroy(b.lcm);
    return 0;
}
