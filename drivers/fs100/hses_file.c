/* hses_file.c - HSES file control: the write and delete transfers (hses_file.h). */
#include "hses_file.h"

#include <string.h>

static int good_name(const char *name)
{
    size_t n, i;
    if (!name) return 0;
    n = strlen(name);
    if (n < 1 || n > MDQ_HSES_FILE_NAME_MAX) return 0;
    for (i = 0; i < n; i++) {
        unsigned char c = (unsigned char)name[i];
        if (c < 0x21 || c > 0x7e || c == '/' || c == '\\') return 0;
    }
    return 1;
}

/* A file-control packet: request sub-header with the service, command/instance 0. */
static mdq_hses_status encode(uint8_t ack, uint8_t request_id, uint32_t block, uint8_t service,
                              const uint8_t *data, size_t n, uint8_t *buf, size_t *len)
{
    mdq_hses_frame f;
    memset(&f, 0, sizeof f);
    f.division = MDQ_HSES_DIV_FILE;
    f.ack = ack;
    f.request_id = request_id;
    f.block = block;
    f.sub[5] = service;
    return mdq_hses_encode_frame(&f, data, n, buf, MDQ_HSES_MAX_PACKET, len);
}

/* The reply to (request id, service, block): framing, division 2, ACK 1. 1: a reply to
   another packet (another request id, service or block: late, skip it); 0: this packet's
   reply (*st its status); -1: malformed or refused (*st says which). */
static int check_reply(const uint8_t *buf, size_t len, uint8_t request_id, uint8_t service,
                       uint32_t block, mdq_hses_file_result *res, mdq_hses_status *st)
{
    mdq_hses_frame f;
    const uint8_t *data;
    uint16_t n;
    *st = mdq_hses_parse_frame(buf, len, &f, &data, &n);
    if (*st != MDQ_HSES_OK) return -1;
    if (f.division != MDQ_HSES_DIV_FILE || f.ack != MDQ_HSES_ACK_REPLY) {
        *st = MDQ_HSES_E_HEADER;
        return -1;
    }
    /* a late answer to an earlier request (another id or service): not ours, skip it */
    if (f.request_id != request_id || f.sub[0] != (uint8_t)(service | MDQ_HSES_SVC_REPLY)) return 1;
    res->status = f.sub[1];
    res->added_status = (uint16_t)(f.sub[4] | (f.sub[5] << 8));
    if (f.sub[1] != 0) {
        *st = MDQ_HSES_E_STATUS;
        return -1;
    }
    if (f.block != block) return 1;
    *st = MDQ_HSES_OK;
    return 0;
}

/* Send one packet and wait for its reply, sending it again on a timeout. */
static mdq_hses_status exchange(const mdq_hses_transport *t, const uint8_t *pkt, size_t len,
                                uint8_t request_id, uint8_t service, uint32_t block,
                                mdq_hses_file_result *res)
{
    uint8_t in[MDQ_HSES_MAX_PACKET + 1];
    int sends;
    for (sends = 0; sends <= MDQ_HSES_FILE_RETRIES; sends++) {
        if (sends > 0) res->resent++;
        if (t->send(t->ctx, pkt, len) != 0) return MDQ_HSES_E_IO;
        for (;;) {
            size_t n = 0;
            mdq_hses_status st;
            int r = t->recv(t->ctx, in, sizeof in, &n);
            if (r < 0) return MDQ_HSES_E_IO;
            if (r > 0) break; /* timeout: send again */
            r = check_reply(in, n, request_id, service, block, res, &st);
            if (r == 0 || r < 0) return st;
            /* r == 1: a late reply to an earlier packet; keep waiting for ours */
        }
    }
    return MDQ_HSES_E_TIMEOUT;
}

static mdq_hses_status begin(const mdq_hses_transport *t, uint8_t request_id, const char *name,
                             uint8_t service, mdq_hses_file_result *res)
{
    uint8_t pkt[MDQ_HSES_MAX_PACKET];
    size_t len;
    mdq_hses_status st;
    st = encode(MDQ_HSES_ACK_REQUEST, request_id, 0, service, (const uint8_t *)name, strlen(name),
                pkt, &len);
    if (st != MDQ_HSES_OK) return st;
    return exchange(t, pkt, len, request_id, service, 0, res);
}

mdq_hses_status mdq_hses_file_write(const mdq_hses_transport *t, uint8_t request_id,
                                    const char *name, const uint8_t *content, size_t size,
                                    mdq_hses_file_result *res)
{
    mdq_hses_file_result local;
    mdq_hses_status st;
    size_t off = 0;
    uint32_t k = 0;
    if (!res) res = &local;
    memset(res, 0, sizeof *res);
    if (!t || !t->send || !t->recv || !content) return MDQ_HSES_E_NULL;
    if (!good_name(name) || size == 0 || size > MDQ_HSES_MAX_JOB_BYTES) return MDQ_HSES_E_RANGE;
    st = begin(t, request_id, name, MDQ_HSES_SVC_FILE_WRITE, res);
    while (st == MDQ_HSES_OK && off < size) {
        uint8_t pkt[MDQ_HSES_MAX_PACKET];
        size_t len, n = size - off < MDQ_HSES_FILE_CHUNK ? size - off : MDQ_HSES_FILE_CHUNK;
        uint32_t block = ++k | (off + n == size ? MDQ_HSES_BLOCK_LAST : 0u);
        st = encode(MDQ_HSES_ACK_REPLY, request_id, block, MDQ_HSES_SVC_FILE_WRITE, content + off,
                    n, pkt, &len);
        if (st == MDQ_HSES_OK)
            st = exchange(t, pkt, len, request_id, MDQ_HSES_SVC_FILE_WRITE, block, res);
        if (st == MDQ_HSES_OK) {
            res->blocks++;
            off += n;
        }
    }
    return st;
}

mdq_hses_status mdq_hses_file_delete(const mdq_hses_transport *t, uint8_t request_id,
                                     const char *name, mdq_hses_file_result *res)
{
    mdq_hses_file_result local;
    if (!res) res = &local;
    memset(res, 0, sizeof *res);
    if (!t || !t->send || !t->recv) return MDQ_HSES_E_NULL;
    if (!good_name(name)) return MDQ_HSES_E_RANGE;
    return begin(t, request_id, name, MDQ_HSES_SVC_FILE_DELETE, res);
}

const char *mdq_hses_file_error_text(uint16_t added_status)
{
    switch (added_status) {
    case MDQ_HSES_ERR_NO_OVERWRITE: return "cannot overwrite the target file";
    case MDQ_HSES_ERR_NO_FILE: return "the file does not exist or is empty";
    case MDQ_HSES_ERR_REMOTE_OFF: return "file transfer refused: remote mode is off";
    case MDQ_HSES_ERR_NOT_FOUND: return "file not found";
    default: break;
    }
    return "controller error";
}
