/* fs100_upload.c - mdq-fs100 --upload-job (fs100_upload.h). */
#include "fs100_upload.h"

#include <errno.h>
#include <netdb.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/socket.h>
#include <unistd.h>

#include "hses_file.h"

typedef struct {
    int sock;
    int timeout_ms;
} udp;

static int udp_send(void *ctx, const uint8_t *buf, size_t len)
{
    const udp *u = ctx;
    return send(u->sock, buf, len, 0) == (ssize_t)len ? 0 : -1;
}

/* One datagram within the timeout: 0, 1 on timeout, -1 on an error. */
static int udp_recv(void *ctx, uint8_t *buf, size_t cap, size_t *len)
{
    const udp *u = ctx;
    struct pollfd p;
    p.fd = u->sock;
    p.events = POLLIN;
    for (;;) {
        int r = poll(&p, 1, u->timeout_ms);
        if (r < 0 && errno == EINTR) continue;
        if (r < 0) return -1;
        if (r == 0) return 1;
        ssize_t n = recv(u->sock, buf, cap, 0);
        if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
        if (n < 0) return errno == ECONNREFUSED ? 1 : -1; /* nobody there yet: a timeout */
        *len = (size_t)n;
        return 0;
    }
}

static int open_udp(const char *host, const char *port)
{
    struct addrinfo hints, *res = NULL, *ai;
    int fd = -1;
    memset(&hints, 0, sizeof hints);
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_DGRAM;
    int rc = getaddrinfo(host, port, &hints, &res);
    if (rc != 0) {
        fprintf(stderr, "mdq-fs100: cannot resolve %s: %s\n", host, gai_strerror(rc));
        return -1;
    }
    for (ai = res; ai && fd < 0; ai = ai->ai_next) {
        fd = socket(ai->ai_family, ai->ai_socktype, ai->ai_protocol);
        if (fd >= 0 && connect(fd, ai->ai_addr, ai->ai_addrlen) != 0) {
            close(fd);
            fd = -1;
        }
    }
    freeaddrinfo(res);
    if (fd < 0) fprintf(stderr, "mdq-fs100: cannot open UDP to %s:%s\n", host, port);
    return fd;
}

/* The file into a buffer of at most MDQ_HSES_MAX_JOB_BYTES; NULL with the line printed. */
static uint8_t *read_job(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "mdq-fs100: %s: cannot open: %s\n", path, strerror(errno));
        return NULL;
    }
    uint8_t *buf = malloc(MDQ_HSES_MAX_JOB_BYTES + 1u);
    size_t n = buf ? fread(buf, 1, MDQ_HSES_MAX_JOB_BYTES + 1u, f) : 0;
    int bad = !buf || ferror(f);
    fclose(f);
    if (bad || n == 0 || n > MDQ_HSES_MAX_JOB_BYTES) {
        if (bad) fprintf(stderr, "mdq-fs100: %s: cannot read\n", path);
        else if (n == 0) fprintf(stderr, "mdq-fs100: %s: empty file: nothing to upload\n", path);
        else
            fprintf(stderr,
                    "mdq-fs100: %s: larger than %u bytes, more than a controller's "
                    "job memory should take: not uploaded\n",
                    path, MDQ_HSES_MAX_JOB_BYTES);
        free(buf);
        return NULL;
    }
    *size = n;
    return buf;
}

/* The controller's file name: the base name, NAME.JBI; NULL with the line printed. */
static const char *job_name(const char *path)
{
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    size_t n = strlen(base);
    if (n < 5 || strcasecmp(base + n - 4, ".JBI") != 0 || n > MDQ_HSES_FILE_NAME_MAX) {
        fprintf(stderr,
                "mdq-fs100: %s: the controller takes a job as NAME.JBI with a name of "
                "at most %d characters (mdq-plan --job writes one)\n",
                path, MDQ_HSES_FILE_NAME_MAX - 4);
        return NULL;
    }
    return base;
}

static void refused(const char *what, const char *name, const char *host, const char *port,
                    mdq_hses_status st, const mdq_hses_file_result *r)
{
    if (st == MDQ_HSES_E_STATUS && r->added_status == MDQ_HSES_ERR_NO_OVERWRITE)
        fprintf(stderr,
                "mdq-fs100: %s is already on the controller (0x%04X: %s): give "
                "--replace to delete it first\n",
                name, r->added_status, mdq_hses_file_error_text(r->added_status));
    else if (st == MDQ_HSES_E_STATUS && r->added_status == MDQ_HSES_ERR_REMOTE_OFF)
        fprintf(stderr,
                "mdq-fs100: %s: the controller refused the %s (0x%04X: %s): turn the "
                "pendant's mode key to REMOTE\n",
                name, what, r->added_status, mdq_hses_file_error_text(r->added_status));
    else if (st == MDQ_HSES_E_STATUS)
        fprintf(stderr,
                "mdq-fs100: %s: the controller refused the %s (status 0x%02X, 0x%04X: "
                "%s)\n",
                name, what, r->status, r->added_status, mdq_hses_file_error_text(r->added_status));
    else if (st == MDQ_HSES_E_TIMEOUT)
        fprintf(stderr,
                "mdq-fs100: %s: no answer to the %s after %d tries (is the "
                "controller's HSES file control reachable on UDP %s:%s?)\n",
                name, what, MDQ_HSES_FILE_RETRIES + 1, host, port);
    else fprintf(stderr, "mdq-fs100: %s: %s failed: %s\n", name, what, mdq_hses_status_name(st));
}

int fs100_upload(const char *host, const char *port, const char *path, int replace, int timeout_ms)
{
    const char *name = job_name(path);
    size_t size = 0;
    uint8_t *job = name ? read_job(path, &size) : NULL;
    if (!job) return 1;
    udp u = {open_udp(host, port), timeout_ms};
    if (u.sock < 0) {
        free(job);
        return 1;
    }
    mdq_hses_transport t = {udp_send, udp_recv, &u};
    mdq_hses_file_result r;
    mdq_hses_status st = MDQ_HSES_OK;
    uint8_t id = 1;
    if (replace) {
        st = mdq_hses_file_delete(&t, id++, name, &r);
        if (st == MDQ_HSES_E_STATUS &&
            (r.added_status == MDQ_HSES_ERR_NOT_FOUND || r.added_status == MDQ_HSES_ERR_NO_FILE))
            st = MDQ_HSES_OK; /* nothing to replace */
        if (st != MDQ_HSES_OK) refused("delete", name, host, port, st, &r);
    }
    if (st == MDQ_HSES_OK) {
        st = mdq_hses_file_write(&t, id, name, job, size, &r);
        if (st != MDQ_HSES_OK) refused("write", name, host, port, st, &r);
        else
            fprintf(stderr,
                    "mdq-fs100: %s: %zu bytes written to %s:%s in %u blocks (%u sent "
                    "again)\n",
                    name, size, host, port, r.blocks, r.resent);
    }
    close(u.sock);
    free(job);
    return st == MDQ_HSES_OK ? 0 : 1;
}
