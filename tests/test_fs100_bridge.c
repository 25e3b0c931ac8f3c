/*
 * test_fs100_bridge.c - mdq-fs100 against a fake HSES controller.
 *
 *   test_fs100_bridge BRIDGE_PATH LOG_PATH [faults|groups|lost]
 *
 * The fake controller listens on 127.0.0.1 (ephemeral port; nothing is ever sent off the
 * loopback interface) and answers status (0x72) and position (0x75, R1 / R2) requests
 * from a scripted motion. A fixed fault script drops replies and sends wrong request ids,
 * non-zero statuses, truncated packets, wrong magic, inconsistent data sizes, wrong
 * services and pulse data; each faulty reply carries a POISON pose. Mid-test the server
 * goes away for 1.5 s and comes back on the same port.
 * The bridge runs as a child process publishing to a file:// LCM log; after SIGTERM the
 * test reads the log and checks:
 *   - every published pose is exactly one good reply (um / 0.0001 deg decoded bit-exact,
 *     right group, frame 16, running = the status the server last gave or -1), none twice;
 *   - no pose came from a faulty reply (no POISON);
 *   - both groups published before and after the restart (recovery);
 *   - "lost" was logged once and "back" once, the counters saw every fault class;
 *   - the bridge exited 0 on SIGTERM;
 *   - the stats lines carry the achieved rate of each group (r1_hz, r2_hz).
 * Mode "groups": --groups 3 is refused (exit 2, one line) unless --max-groups 3
 * or more, and then R3 is read and its rate reported. Mode "lost": no faults,
 * the controller goes away for 3 s; the stats line keeps coming while it is lost (rates
 * 0), and reports about the requested rate per group while it answers.
 */
#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <fcntl.h>
#include <unistd.h>

#include <lcm/eventlog.h>
#include <mdq_fs100_pose_t.h>

#include "hses.h"

#define POISON 666666666
#define MAXN 20000                /* good position replies the test can track */
#define PHASE_REQUESTS 400        /* requests served per phase */
#define PHASE_MAX_S 6.0
#define DOWN_S 1.5

static int g_fail = 0;
#define CHECK(cond, ...)                                                      \
    do {                                                                      \
        if (!(cond)) {                                                        \
            fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__);              \
            fprintf(stderr, __VA_ARGS__);                                     \
            fputc('\n', stderr);                                              \
            g_fail = 1;                                                       \
        }                                                                     \
    } while (0)

/* ------------------------------------------------------ scripted motion ---- */

/* The pose of good reply number n for group g: distinct in every field, negative values,
   angles over their whole range, so any byte-order or sign slip shows. */
static void motion(int g, int n, mdq_hses_position *p)
{
    memset(p, 0, sizeof *p);
    p->frame = MDQ_HSES_FRAME_BASE;
    p->form = g;
    p->tool = 10 + g;
    p->user_frame = 0;
    p->ext_form = 0;
    p->x_um = g * 100000000 + n;
    p->y_um = -(g * 10000000 + n * 7);
    p->z_um = n * 13 - 5000000;
    p->rx_e4deg = (n * 37) % 3600000 - 1799999;
    p->ry_e4deg = (n * 11 + 1) % 1800000 - 900000;
    p->rz_e4deg = 1800000 - (n * 53) % 3600000;
}

typedef struct {
    int fd;
    struct sockaddr_in addr;
    long requests;            /* every request received */
    int good_n;               /* good position replies sent */
    signed char group_of[MAXN];
    signed char running_of[MAXN];  /* status the server last reported when n was sent */
    int last_running;         /* -1 before the first good status reply */
    long status_good;
    long faults[9];
    int n_restart;            /* good_n when the server came back */
    int max_group;            /* groups answered: 1..max_group (others: no reply) */
    int no_faults;            /* 1: every request answered correctly */
} server;

enum { F_NONE, F_DROP, F_WRONG_ID, F_STATUS, F_SHORT, F_MAGIC, F_SIZE, F_SERVICE, F_PULSE };

/* The fault script: a fixed pattern over the request count (about 1 in 3 faulty). */
static int fault_of(long k)
{
    static const int script[] = { F_NONE, F_NONE, F_DROP, F_NONE, F_WRONG_ID, F_NONE,
                                  F_STATUS, F_NONE, F_NONE, F_SHORT, F_NONE, F_MAGIC,
                                  F_NONE, F_SIZE, F_NONE, F_NONE, F_SERVICE, F_NONE,
                                  F_PULSE, F_NONE, F_NONE, F_DROP, F_NONE };
    return script[k % (long)(sizeof script / sizeof script[0])];
}

static int server_open(server *s, uint16_t port)
{
    socklen_t alen = sizeof s->addr;
    int one = 1;
    s->fd = socket(AF_INET, SOCK_DGRAM, 0);
    if (s->fd < 0) return -1;
    (void)setsockopt(s->fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    memset(&s->addr, 0, sizeof s->addr);
    s->addr.sin_family = AF_INET;
    s->addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);   /* loopback only */
    s->addr.sin_port = htons(port);
    if (bind(s->fd, (struct sockaddr *)&s->addr, sizeof s->addr) != 0) return -1;
    if (getsockname(s->fd, (struct sockaddr *)&s->addr, &alen) != 0) return -1;
    (void)fcntl(s->fd, F_SETFD, FD_CLOEXEC);
    return 0;
}

/* A fresh fake controller on an ephemeral loopback port, answering groups 1..max_group (with
   the fault script unless no_faults); "127.0.0.1:PORT" in port. */
static int server_start(server *s, int max_group, int no_faults, char *port, size_t portlen)
{
    memset(s, 0, sizeof *s);
    s->last_running = -1;
    s->max_group = max_group;
    s->no_faults = no_faults;
    if (server_open(s, 0) != 0) {
        perror("fake server");
        return -1;
    }
    snprintf(port, portlen, "127.0.0.1:%u", (unsigned)ntohs(s->addr.sin_port));
    return 0;
}

/* The controller back on the same port; when it cannot be, the bridge is killed. */
static int server_restart(server *s, pid_t pid)
{
    if (server_open(s, ntohs(s->addr.sin_port)) == 0) return 0;
    perror("fake server restart");
    kill(pid, SIGKILL);
    waitpid(pid, NULL, 0);
    return -1;
}

static void send_to(server *s, const uint8_t *b, size_t n, const struct sockaddr_in *to)
{
    /* replies go only to the requester, which is on 127.0.0.1 */
    if (to->sin_addr.s_addr != htonl(INADDR_LOOPBACK)) return;
    (void)sendto(s->fd, b, n, 0, (const struct sockaddr *)to, sizeof *to);
}

static void answer(server *s, const uint8_t *in, size_t in_len, const struct sockaddr_in *from)
{
    mdq_hses_request rq;
    mdq_hses_reply rp;
    mdq_hses_position pos;
    const uint8_t *d;
    uint16_t dn;
    uint8_t data[MDQ_HSES_POSITION_SIZE], out[MDQ_HSES_MAX_PACKET];
    size_t data_len = 0, out_len = 0;
    int fault, group = 0, is_pos, running = 0;
    long k;
    if (mdq_hses_parse_request(in, in_len, &rq, &d, &dn) != MDQ_HSES_OK) return;
    k = s->requests++;
    is_pos = rq.command == MDQ_HSES_CMD_POSITION;
    if (is_pos) {
        group = rq.instance - 100;
        if (group < 1 || group > s->max_group || rq.service != MDQ_HSES_SVC_GET_ALL) return;
    } else if (rq.command != MDQ_HSES_CMD_STATUS || rq.instance != 1) {
        return;
    }
    fault = s->no_faults ? F_NONE : fault_of(k);
    if (!is_pos && fault == F_PULSE) fault = F_NONE;   /* no pulse form of a status */
    ++s->faults[fault];
    memset(&rp, 0, sizeof rp);
    rp.request_id = rq.request_id;
    rp.service = (uint8_t)(rq.service | MDQ_HSES_SVC_REPLY);
    rp.block = MDQ_HSES_BLOCK_LAST;
    if (fault == F_DROP) return;
    if (is_pos) {
        if (fault == F_NONE) {
            if (s->good_n >= MAXN) return;
            motion(group, s->good_n, &pos);
        } else {
            motion(group, 0, &pos);
            pos.x_um = POISON;
            pos.y_um = POISON;
        }
        if (fault == F_PULSE) pos.frame = MDQ_HSES_FRAME_PULSE;
        (void)mdq_hses_encode_position_data(&pos, data);
        data_len = sizeof data;
    } else {
        uint32_t d1, d2 = MDQ_HSES_S2_SERVO_ON;
        running = (int)((k / 40) % 2);          /* moves for 40 requests, stops for 40 */
        d1 = MDQ_HSES_S1_PLAY | MDQ_HSES_S1_AUTO | (running ? MDQ_HSES_S1_RUNNING : 0);
        data[0] = (uint8_t)d1; data[1] = data[2] = data[3] = 0;
        data[4] = (uint8_t)d2; data[5] = data[6] = data[7] = 0;
        data_len = 8;
    }
    if (fault == F_STATUS) {
        rp.status = 0x1F;
        rp.added_status_size = 1;
        rp.added_status = 0xA001;
    }
    if (fault == F_SERVICE) rp.service = 0x8E;
    if (fault == F_WRONG_ID) rp.request_id = (uint8_t)(rq.request_id + 100);
    if (mdq_hses_encode_reply(&rp, data, data_len, out, sizeof out, &out_len) != MDQ_HSES_OK)
        return;
    if (fault == F_MAGIC) out[0] = 'X';
    if (fault == F_SIZE) out[6] = (uint8_t)(out[6] + 4);   /* says more than it carries */
    if (fault == F_SHORT) out_len -= 4;                    /* last word cut off */
    send_to(s, out, out_len, from);
    if (fault == F_WRONG_ID) {
        /* then the real answer: the bridge must skip the stray one and take this */
        rp.request_id = rq.request_id;
        if (is_pos) {
            if (s->good_n >= MAXN) return;
            motion(group, s->good_n, &pos);
            (void)mdq_hses_encode_position_data(&pos, data);
        }
        if (mdq_hses_encode_reply(&rp, data, data_len, out, sizeof out, &out_len) != MDQ_HSES_OK)
            return;
        fault = F_NONE;
        send_to(s, out, out_len, from);
    }
    if (fault != F_NONE) return;
    if (is_pos) {
        s->group_of[s->good_n] = (signed char)group;
        s->running_of[s->good_n] = (signed char)s->last_running;
        ++s->good_n;
    } else {
        s->last_running = running;
        ++s->status_good;
    }
}

static double mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Serve until `requests` more requests or max_s seconds; returns requests served. */
static long serve(server *s, long requests, double max_s)
{
    long start = s->requests;
    double end = mono_s() + max_s;
    while (s->requests - start < requests && mono_s() < end) {
        struct pollfd p;
        uint8_t buf[MDQ_HSES_MAX_PACKET + 16];
        struct sockaddr_in from;
        socklen_t flen = sizeof from;
        ssize_t n;
        p.fd = s->fd;
        p.events = POLLIN;
        p.revents = 0;
        if (poll(&p, 1, 20) <= 0) continue;
        n = recvfrom(s->fd, buf, sizeof buf, 0, (struct sockaddr *)&from, &flen);
        if (n > 0 && flen == sizeof from) answer(s, buf, (size_t)n, &from);
    }
    return s->requests - start;
}

static int64_t wall_utime(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

/* ---------------------------------------------------------------- checks ---- */

static long count_lines(const char *path, const char *needle, char *last_exit, size_t cap)
{
    FILE *f = fopen(path, "r");
    char line[1024];
    long n = 0;
    if (!f) return -1;
    while (fgets(line, sizeof line, f)) {
        if (strstr(line, needle)) ++n;
        if (last_exit && strstr(line, "mdq-fs100: exit ")) {
            snprintf(last_exit, cap, "%s", line);
        }
    }
    fclose(f);
    return n;
}

static long counter(const char *line, const char *name)
{
    char key[64];
    const char *p;
    snprintf(key, sizeof key, " %s=", name);
    p = strstr(line, key);
    return p ? strtol(p + strlen(key), NULL, 10) : -1;
}

static void check_log(const char *log, const server *s, int64_t t0, int64_t t1)
{
    static unsigned char seen[MAXN];
    lcm_eventlog_t *lg = lcm_eventlog_create(log, "r");
    lcm_eventlog_event_t *ev;
    long msgs = 0, before[3] = { 0 }, after[3] = { 0 }, running_seen[3] = { 0 };
    int64_t last_t[3] = { 0 };
    CHECK(lg != NULL, "cannot open %s", log);
    if (!lg) return;
    memset(seen, 0, sizeof seen);
    while ((ev = lcm_eventlog_read_next_event(lg)) != NULL) {
        mdq_fs100_pose_t m;
        mdq_hses_position want;
        int n, g;
        if (strcmp(ev->channel, "FS100_POSE") != 0) {
            CHECK(0, "unexpected channel %s", ev->channel);
            lcm_eventlog_free_event(ev);
            continue;
        }
        if (mdq_fs100_pose_t_decode(ev->data, 0, ev->datalen, &m) < 0) {
            CHECK(0, "undecodable message");
            lcm_eventlog_free_event(ev);
            continue;
        }
        ++msgs;
        g = m.group;
        CHECK(m.x_um != POISON && m.y_um != POISON, "a POISON pose was published");
        CHECK(g == 1 || g == 2, "group %d", g);
        if (g != 1 && g != 2) goto next;
        n = m.x_um - g * 100000000;
        CHECK(n >= 0 && n < s->good_n, "pose number %d not sent (group %d)", n, g);
        if (n < 0 || n >= s->good_n) goto next;
        CHECK(s->group_of[n] == g, "pose %d was sent for group %d, published as %d", n,
              s->group_of[n], g);
        CHECK(!seen[n], "pose %d published twice", n);
        seen[n] = 1;
        motion(g, n, &want);
        CHECK(m.frame == 16 && m.form == want.form && m.tool == want.tool &&
              m.user_frame == want.user_frame && m.x_um == want.x_um && m.y_um == want.y_um &&
              m.z_um == want.z_um && m.rx_e4deg == want.rx_e4deg &&
              m.ry_e4deg == want.ry_e4deg && m.rz_e4deg == want.rz_e4deg,
              "pose %d decoded wrong: %d %d %d %d %d %d", n, m.x_um, m.y_um, m.z_um,
              m.rx_e4deg, m.ry_e4deg, m.rz_e4deg);
        CHECK(m.running == -1 || m.running == s->running_of[n],
              "pose %d running %d, server said %d", n, m.running, s->running_of[n]);
        if (m.running >= 0) ++running_seen[m.running];
        CHECK(m.utime >= t0 && m.utime <= t1, "utime %lld outside the run", (long long)m.utime);
        CHECK(m.utime >= last_t[g], "utime goes back for group %d", g);
        last_t[g] = m.utime;
        if (n < s->n_restart) ++before[g]; else ++after[g];
    next:
        mdq_fs100_pose_t_decode_cleanup(&m);
        lcm_eventlog_free_event(ev);
    }
    lcm_eventlog_destroy(lg);
    fprintf(stderr, "log: %ld poses (R1 %ld + %ld, R2 %ld + %ld before + after restart) of %d "
            "good sent; running 0: %ld, 1: %ld\n", msgs, before[1], after[1], before[2],
            after[2], s->good_n, running_seen[0], running_seen[1]);
    CHECK(before[1] >= 20 && before[2] >= 20, "too few poses before the restart");
    CHECK(after[1] >= 20 && after[2] >= 20, "too few poses after the restart (no recovery)");
    CHECK(running_seen[0] > 0 && running_seen[1] > 0, "running flag never changed");
    /* nearly every good reply was published (a reply later than the timeout is not) */
    CHECK(msgs >= s->good_n * 3 / 4, "only %ld of %d good poses published", msgs, s->good_n);
}

/* ------------------------------------------------------ the bridge child ---- */

/* Start the bridge with args (NULL-terminated), stderr to errlog. */
static pid_t spawn(const char *bridge, const char *errlog, const char *const *args)
{
    const char *argv[40];
    int n = 0;
    pid_t pid;
    argv[n++] = bridge;
    while (*args && n < 39) argv[n++] = *args++;
    argv[n] = NULL;
    pid = fork();
    if (pid < 0) {
        perror("fork");
        exit(1);
    }
    if (pid == 0) {
        int fd = open(errlog, O_WRONLY | O_CREAT | O_TRUNC, 0600);
        if (fd >= 0) {
            dup2(fd, 2);
            close(fd);
        }
        execv(bridge, (char *const *)argv);
        _exit(127);
    }
    return pid;
}

/* Wait up to max_s for the child (serving s meanwhile when non-NULL); on a timeout it is
   killed. Returns the wait status, or -1 when it had to be killed. */
static int reap(pid_t pid, server *s, double max_s)
{
    int status = 0, i, n = (int)(max_s / 0.05);
    for (i = 0; i < n; ++i) {
        if (waitpid(pid, &status, WNOHANG) == pid) return status;
        if (s) serve(s, 1000, 0.05);
        else {
            struct timespec ts = { 0, 50000000L };
            nanosleep(&ts, NULL);
        }
    }
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    return -1;
}

/* SIGTERM, then the bridge must exit 0 within 5 s. */
static void stop_bridge(pid_t pid, server *s)
{
    int status;
    kill(pid, SIGTERM);
    status = reap(pid, s, 5.0);
    CHECK(status != -1, "bridge did not exit within 5 s of SIGTERM");
    if (status != -1)
        CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0, "bridge exit status 0x%x", status);
}

static void dump(const char *errlog)
{
    FILE *f = fopen(errlog, "r");
    char line[1024];
    fprintf(stderr, "--- bridge stderr ---\n");
    while (f && fgets(line, sizeof line, f)) fputs(line, stderr);
    if (f) fclose(f);
}

/* The achieved rate of group g in a stats line (" rG_hz=R"), -1 when absent. */
static double rate_of(const char *line, int g)
{
    char key[16];
    const char *p;
    snprintf(key, sizeof key, " r%d_hz=", g);
    p = strstr(line, key);
    return p ? strtod(p + strlen(key), NULL) : -1.0;
}

/* A usage error: exit 2 within 3 s, exactly one line on stderr containing want. */
static void expect_refusal(const char *bridge, const char *errlog, const char *const *args,
                           const char *want)
{
    pid_t pid = spawn(bridge, errlog, args);
    int status = reap(pid, NULL, 3.0);
    long lines = count_lines(errlog, "", NULL, 0), hits = count_lines(errlog, want, NULL, 0);
    CHECK(status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 2,
          "%s %s: not refused with exit 2 (status 0x%x)", args[2], args[3], status);
    CHECK(lines == 1 && hits == 1, "%s %s: %ld stderr lines, want one with '%s'", args[2],
          args[3], lines, want);
    if (g_fail) dump(errlog);
}

/* Poses per group in the bridge's log. */
static void poses_per_group(const char *log, long *per_group, int n)
{
    lcm_eventlog_t *lg = lcm_eventlog_create(log, "r");
    lcm_eventlog_event_t *ev;
    memset(per_group, 0, (size_t)n * sizeof *per_group);
    CHECK(lg != NULL, "cannot open %s", log);
    if (!lg) return;
    while ((ev = lcm_eventlog_read_next_event(lg)) != NULL) {
        mdq_fs100_pose_t m;
        if (mdq_fs100_pose_t_decode(ev->data, 0, ev->datalen, &m) >= 0) {
            if (m.group >= 0 && m.group < n) ++per_group[m.group];
            mdq_fs100_pose_t_decode_cleanup(&m);
        }
        lcm_eventlog_free_event(ev);
    }
    lcm_eventlog_destroy(lg);
}

/* --groups outside 1..2 refused unless --max-groups says the controller has more. */
static int run_groups(const char *bridge, const char *log, const char *url, const char *errlog)
{
    static server s;
    char port[32], line[1024];
    long per_group[4];
    FILE *f;
    double r3 = -1, r1 = -1;
    /* nothing is sent: the refusal comes before any socket (and 127.0.0.1 anyway) */
    const char *a1[] = { "--controller", "127.0.0.1:9", "--groups", "3", NULL };
    const char *a2[] = { "--controller", "127.0.0.1:9", "--groups", "1,3", "--max-groups", "2",
                         NULL };
    const char *a3[] = { "--controller", "127.0.0.1:9", "--max-groups", "9", NULL };
    const char *a4[] = { "--controller", "127.0.0.1:9", "--max-groups", "3", "--groups", "4",
                         NULL };
    expect_refusal(bridge, errlog, a1, "--max-groups 3 or more");
    expect_refusal(bridge, errlog, a2, "--max-groups 3 or more");
    expect_refusal(bridge, errlog, a3, "--max-groups must be in [1, 8]");
    expect_refusal(bridge, errlog, a4, "--max-groups 4 or more");
    /* with --max-groups 3, R3 is read like any group */
    if (server_start(&s, 3, 1, port, sizeof port) != 0) return 1;
    unlink(log);
    {
        const char *a[] = { "--controller", port, "--groups", "1,3", "--max-groups", "3",
                            "--rate", "50", "--publish-url", url, "--timeout-ms", "50",
                            "--stats", "0.3", NULL };
        pid_t pid = spawn(bridge, errlog, a);
        serve(&s, 1000000, 1.5);
        stop_bridge(pid, &s);
    }
    close(s.fd);
    poses_per_group(log, per_group, 4);
    fprintf(stderr, "--groups 1,3 --max-groups 3: R1 %ld, R2 %ld, R3 %ld poses\n", per_group[1],
            per_group[2], per_group[3]);
    CHECK(per_group[1] >= 20 && per_group[3] >= 20 && per_group[2] == 0,
          "R1 / R3 not read (or R2 read)");
    f = fopen(errlog, "r");
    while (f && fgets(line, sizeof line, f))
        if (strstr(line, "mdq-fs100: stats ")) {
            r1 = rate_of(line, 1);
            r3 = rate_of(line, 3);
            CHECK(rate_of(line, 2) < 0, "r2_hz reported for an unread group: %s", line);
        }
    if (f) fclose(f);
    fprintf(stderr, "last stats line: r1_hz %.1f, r3_hz %.1f\n", r1, r3);
    CHECK(r1 > 0 && r3 > 0, "no per-group rate for R1 / R3 in the stats line");
    if (g_fail) dump(errlog);
    fprintf(stderr, "%s\n", g_fail ? "FAILED" : "PASSED");
    return g_fail ? 1 : 0;
}

/* The controller lost for 3 s: stats lines keep coming (rates 0), rates ~ --rate otherwise. */
static int run_lost(const char *bridge, const char *log, const char *url, const char *errlog)
{
    static server s;
    char port[32], line[1024];
    FILE *f;
    long ok_lines = 0, lost_lines = 0, ok_near = 0;
    const double down_s = 3.0;
    pid_t pid;
    if (server_start(&s, 2, 1, port, sizeof port) != 0) return 1;
    unlink(log);
    {
        const char *a[] = { "--controller", port, "--groups", "1,2", "--rate", "50",
                            "--publish-url", url, "--timeout-ms", "30", "--retries", "1",
                            "--stats", "0.25", NULL };
        pid = spawn(bridge, errlog, a);
    }
    serve(&s, 1000000, 2.0);
    close(s.fd);
    {
        struct timespec ts = { 3, 0 };
        nanosleep(&ts, NULL);
    }
    if (server_restart(&s, pid) != 0) return 1;
    serve(&s, 1000000, 3.5);   /* back within one 2 s probe interval, then 1.5 s of poses */
    stop_bridge(pid, &s);
    close(s.fd);
    f = fopen(errlog, "r");
    while (f && fgets(line, sizeof line, f)) {
        double r1, r2;
        if (!strstr(line, "mdq-fs100: stats ")) continue;
        r1 = rate_of(line, 1);
        r2 = rate_of(line, 2);
        CHECK(r1 >= 0 && r2 >= 0, "stats line without r1_hz / r2_hz: %s", line);
        if (strstr(line, " state=lost")) {
            ++lost_lines;
            /* the first lost line may still count poses from before the loss */
            if (lost_lines > 1) CHECK(r1 == 0 && r2 == 0, "rate while lost: %s", line);
        } else if (strstr(line, " state=ok")) {
            ++ok_lines;
            if (r1 >= 35 && r1 <= 60 && r2 >= 35 && r2 <= 60) ++ok_near;
        }
    }
    if (f) fclose(f);
    fprintf(stderr, "stats lines: %ld ok (%ld with both rates in 35..60 Hz of 50), %ld lost "
            "(controller down %.1f s, --stats 0.25)\n", ok_lines, ok_near, lost_lines, down_s);
    CHECK(lost_lines >= 6, "only %ld stats lines while the controller was lost", lost_lines);
    CHECK(ok_lines >= 6 && ok_near >= ok_lines / 2,
          "achieved rates not near --rate 50 (%ld of %ld lines)", ok_near, ok_lines);
    CHECK(count_lines(errlog, "lost (no answer", NULL, 0) == 1, "'lost' not logged once");
    CHECK(count_lines(errlog, " back after ", NULL, 0) == 1, "'back' not logged once");
    if (g_fail) dump(errlog);
    fprintf(stderr, "%s\n", g_fail ? "FAILED" : "PASSED");
    return g_fail ? 1 : 0;
}

int main(int argc, char **argv)
{
    static server s;
    char port[16], url[1200], errlog[1100], exit_line[1024] = "";
    const char *bridge, *log;
    pid_t pid;
    int64_t t0, t1;
    long lost, back;
    const char *mode = argc == 4 ? argv[3] : "faults";
    if (argc < 3 || argc > 4 ||
        (strcmp(mode, "faults") && strcmp(mode, "groups") && strcmp(mode, "lost"))) {
        fprintf(stderr, "usage: test_fs100_bridge BRIDGE_PATH LOG_PATH [faults|groups|lost]\n");
        return 2;
    }
    bridge = argv[1];
    log = argv[2];
    if (strlen(log) > 1000 || log[0] != '/') {
        fprintf(stderr, "LOG_PATH must be absolute and short\n");
        return 2;
    }
    snprintf(url, sizeof url, "file://%s?mode=w", log);
    snprintf(errlog, sizeof errlog, "%s.stderr", log);
    if (!strcmp(mode, "groups")) return run_groups(bridge, log, url, errlog);
    if (!strcmp(mode, "lost")) return run_lost(bridge, log, url, errlog);
    unlink(log);
    if (server_start(&s, 2, 0, port, sizeof port) != 0) return 1;
    t0 = wall_utime();
    {
        const char *a[] = { "--controller", port, "--rate", "100", "--groups", "1,2",
                            "--publish-url", url, "--timeout-ms", "30", "--retries", "2",
                            "--stats", "0.5", NULL };
        pid = spawn(bridge, errlog, a);
    }
    fprintf(stderr, "fake HSES server on %s, bridge pid %d\n", port, (int)pid);

    /* phase 1: serve with faults */
    serve(&s, PHASE_REQUESTS, PHASE_MAX_S);
    /* restart: the controller goes away, then comes back on the same port */
    close(s.fd);
    {
        struct timespec ts = { 1, 500000000L };
        nanosleep(&ts, NULL);
    }
    s.n_restart = s.good_n;
    if (server_restart(&s, pid) != 0) return 1;
    /* phase 2 */
    serve(&s, PHASE_REQUESTS, PHASE_MAX_S);

    /* SIGTERM: the bridge must exit 0 promptly (keep answering meanwhile) */
    stop_bridge(pid, &s);
    t1 = wall_utime();
    close(s.fd);
    fprintf(stderr, "server: %ld requests, %d good poses, %ld good status; faults drop %ld "
            "wrong_id %ld status %ld short %ld magic %ld size %ld service %ld pulse %ld\n",
            s.requests, s.good_n, s.status_good, s.faults[F_DROP], s.faults[F_WRONG_ID],
            s.faults[F_STATUS], s.faults[F_SHORT], s.faults[F_MAGIC], s.faults[F_SIZE],
            s.faults[F_SERVICE], s.faults[F_PULSE]);

    check_log(log, &s, t0, t1);

    lost = count_lines(errlog, "lost (no answer", exit_line, sizeof exit_line);
    back = count_lines(errlog, " back after ", NULL, 0);
    CHECK(lost == 1, "'lost' logged %ld times (want once)", lost);
    CHECK(back == 1, "'back' logged %ld times (want once)", back);
    CHECK(exit_line[0] != '\0', "no exit summary on stderr");
    if (exit_line[0]) {
        fprintf(stderr, "bridge %s", exit_line);
        CHECK(counter(exit_line, "bad_request_id") >= 1, "wrong request ids not counted");
        CHECK(counter(exit_line, "bad_status") >= 1, "non-zero statuses not counted");
        CHECK(counter(exit_line, "malformed") >= s.faults[F_SHORT] + s.faults[F_MAGIC],
              "malformed replies not all counted");
        CHECK(counter(exit_line, "timeouts") >= 1, "drops not counted as timeouts");
        CHECK(counter(exit_line, "lost") == 1, "lost counter");
        CHECK(rate_of(exit_line, 1) > 0 && rate_of(exit_line, 2) > 0,
              "no per-group rate in the exit line");
    }
    {   /* every stats line and the exit line: the achieved rate of both groups */
        long nstats = count_lines(errlog, "mdq-fs100: stats ", NULL, 0);
        long n1 = count_lines(errlog, " r1_hz=", NULL, 0), n2 = count_lines(errlog, " r2_hz=", NULL, 0);
        CHECK(nstats >= 4 && n1 == nstats + 1 && n2 == nstats + 1,
              "%ld stats lines, %ld with r1_hz, %ld with r2_hz (+ exit)", nstats, n1, n2);
    }
    if (g_fail) dump(errlog);
    fprintf(stderr, "%s\n", g_fail ? "FAILED" : "PASSED");
    return g_fail ? 1 : 0;
}
