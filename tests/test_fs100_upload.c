/* test_fs100_upload.c - mdq-fs100 --upload-job against a fake controller's file control on
 * 127.0.0.1 (an ephemeral UDP port; nothing leaves the loopback interface): the job arrives
 * whole, an existing job is never overwritten without --replace, lost packets are sent again,
 * remote-off and oversize files are refused with one line and exit 1.
 *   usage: test_fs100_upload MDQ_FS100 WORK_DIR */
#include <errno.h>
#include <netinet/in.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "fake_hses_files.h"

static fake_files g_fake;
static int g_fail;
static int g_sock;
static char g_port[16];

#define CHECK(c)                                                                                \
    do {                                                                                        \
        if (!(c)) {                                                                             \
            fprintf(stderr, "FAIL %s:%d: %s\n", __FILE__, __LINE__, #c);                        \
            g_fail++;                                                                           \
        }                                                                                       \
    } while (0)

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Run mdq-fs100 with args, answering its packets, until it exits (120 s at most); its exit
   code, its stderr in err[]. */
static int run(const char *bin, const char *errpath, const char *const *args, char *err,
               size_t cap)
{
    pid_t pid = fork();
    if (pid == 0) {
        const char *argv[16];
        int k = 0;
        argv[k++] = bin;
        for (int i = 0; args[i]; i++) argv[k++] = args[i];
        argv[k] = NULL;
        if (!freopen(errpath, "w", stderr)) _exit(126);
        execv(bin, (char *const *)argv);
        _exit(127);
    }
    int status = -1;
    double end = now_s() + 120;
    while (now_s() < end) {
        struct pollfd p = {g_sock, POLLIN, 0};
        if (poll(&p, 1, 50) > 0) {
            uint8_t in[1024], out[MDQ_HSES_MAX_PACKET];
            struct sockaddr_in from;
            socklen_t fl = sizeof from;
            ssize_t n = recvfrom(g_sock, in, sizeof in, 0, (struct sockaddr *)&from, &fl);
            size_t m = n > 0 ? fake_files_handle(&g_fake, in, (size_t)n, out) : 0;
            if (m) sendto(g_sock, out, m, 0, (struct sockaddr *)&from, fl);
        }
        if (waitpid(pid, &status, WNOHANG) == pid) break;
    }
    FILE *f = fopen(errpath, "r");
    size_t got = f ? fread(err, 1, cap - 1, f) : 0;
    err[got] = 0;
    if (f) fclose(f);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

static void write_file(const char *path, size_t n, int seed)
{
    FILE *f = fopen(path, "wb");
    for (size_t i = 0; i < n; i++) fputc("/NOP\r\nMOVJ C00000 VJ=10.00\r\n"[(i * 7 + (size_t)seed) % 29], f);
    fclose(f);
}

static int same_as_file(int idx, const char *path)
{
    static unsigned char buf[FAKE_FILE_CAP];
    FILE *f = fopen(path, "rb");
    size_t n = f ? fread(buf, 1, sizeof buf, f) : 0;
    if (f) fclose(f);
    return idx >= 0 && g_fake.size[idx] == n && memcmp(g_fake.data[idx], buf, n) == 0;
}

static int lines(const char *s)
{
    int n = 0;
    for (; *s; s++) n += *s == '\n';
    return n;
}

int main(int argc, char **argv)
{
    if (argc != 3) return fprintf(stderr, "usage: test_fs100_upload MDQ_FS100 WORK_DIR\n"), 2;
    const char *bin = argv[1];
    char job[512], big[512], bad[512], errp[512], err[4096];
    snprintf(job, sizeof job, "%s/CALIB.JBI", argv[2]);
    snprintf(big, sizeof big, "%s/BIG.JBI", argv[2]);
    snprintf(bad, sizeof bad, "%s/calib.txt", argv[2]);
    snprintf(errp, sizeof errp, "%s/upload.err", argv[2]);
    g_sock = socket(AF_INET, SOCK_DGRAM, 0);
    struct sockaddr_in a;
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t al = sizeof a;
    if (g_sock < 0 || bind(g_sock, (struct sockaddr *)&a, sizeof a) != 0 ||
        getsockname(g_sock, (struct sockaddr *)&a, &al) != 0)
        return fprintf(stderr, "cannot bind 127.0.0.1: %s\n", strerror(errno)), 1;
    snprintf(g_port, sizeof g_port, "%d", ntohs(a.sin_port));
    const char *up[] = {"--controller", "127.0.0.1", "--file-port", g_port, "--upload-job", job,
                        NULL};
    const char *up_r[] = {"--controller", "127.0.0.1", "--file-port", g_port, "--upload-job",
                          job, "--replace", NULL};

    /* 1. a 2000-byte job: 5 blocks, whole */
    write_file(job, 2000, 1);
    int rc = run(bin, errp, up, err, sizeof err);
    printf("upload: rc %d: %s", rc, err);
    CHECK(rc == 0 && lines(err) == 1 && strstr(err, "CALIB.JBI: 2000 bytes written") &&
          strstr(err, "in 5 blocks (0 sent again)"));
    CHECK(g_fake.nfiles == 1 && same_as_file(fake_files_find(&g_fake, "CALIB.JBI"), job));

    /* 2. again without --replace: refused, the controller's file untouched */
    char first[512];
    snprintf(first, sizeof first, "%s/first.JBI", argv[2]);
    rename(job, first);
    write_file(job, 900, 2);
    rc = run(bin, errp, up, err, sizeof err);
    printf("no --replace: rc %d: %s", rc, err);
    CHECK(rc == 1 && lines(err) == 1 && strstr(err, "already on the controller (0xE28C") &&
          strstr(err, "give --replace"));
    CHECK(same_as_file(fake_files_find(&g_fake, "CALIB.JBI"), first));

    /* 3. --replace: deleted, then written */
    rc = run(bin, errp, up_r, err, sizeof err);
    printf("--replace: rc %d: %s", rc, err);
    CHECK(rc == 0 && g_fake.nfiles == 1 && same_as_file(fake_files_find(&g_fake, "CALIB.JBI"), job));

    /* 4. lost packets (one on the way in, one answer lost): sent again, the file whole */
    long base = g_fake.packets;
    g_fake.lose_in[0] = base + 3;  /* delete, write request, block 1 (lost in) */
    g_fake.lose_out[0] = base + 5; /* block 1 again, block 2 (stored, answer lost) */
    write_file(job, 1500, 3);
    rc = run(bin, errp, up_r, err, sizeof err);
    printf("lost packets: rc %d: %s", rc, err);
    CHECK(rc == 0 && strstr(err, "(2 sent again)") && g_fake.duplicates == 1);
    CHECK(same_as_file(fake_files_find(&g_fake, "CALIB.JBI"), job));
    memset(g_fake.lose_in, 0, sizeof g_fake.lose_in);
    memset(g_fake.lose_out, 0, sizeof g_fake.lose_out);

    /* 5. remote mode off: refused, says what to do */
    g_fake.remote_off = 1;
    rc = run(bin, errp, up_r, err, sizeof err);
    printf("remote off: rc %d: %s", rc, err);
    CHECK(rc == 1 && lines(err) == 1 && strstr(err, "0xE2B2") && strstr(err, "REMOTE"));
    g_fake.remote_off = 0;

    /* 6. too large, empty, not a .JBI name: refused before anything is sent */
    write_file(big, MDQ_HSES_MAX_JOB_BYTES + 1u, 4);
    const char *up_big[] = {"--controller", "127.0.0.1", "--file-port", g_port, "--upload-job",
                            big, NULL};
    long before = g_fake.packets;
    rc = run(bin, errp, up_big, err, sizeof err);
    printf("too large: rc %d: %s", rc, err);
    CHECK(rc == 1 && lines(err) == 1 && strstr(err, "larger than"));
    write_file(big, 0, 0);
    rc = run(bin, errp, up_big, err, sizeof err);
    CHECK(rc == 1 && lines(err) == 1 && strstr(err, "empty file"));
    write_file(bad, 100, 5);
    const char *up_bad[] = {"--controller", "127.0.0.1", "--file-port", g_port, "--upload-job",
                            bad, NULL};
    rc = run(bin, errp, up_bad, err, sizeof err);
    printf("not a job name: rc %d: %s", rc, err);
    CHECK(rc == 1 && lines(err) == 1 && strstr(err, "NAME.JBI"));
    CHECK(g_fake.packets == before);

    /* 7. nobody answers (a lost controller): a bounded number of tries, then one line */
    for (int i = 0; i < 8; i++) g_fake.lose_in[i] = g_fake.packets + 1 + i;
    const char *up_fast[] = {"--controller", "127.0.0.1", "--file-port", g_port, "--upload-job",
                             job, "--timeout-ms", "100", NULL};
    rc = run(bin, errp, up_fast, err, sizeof err);
    printf("no answer: rc %d: %s", rc, err);
    CHECK(rc == 1 && lines(err) == 1 && strstr(err, "no answer to the write after 4 tries"));
    printf("%d failed\n", g_fail);
    return g_fail ? 1 : 0;
}
