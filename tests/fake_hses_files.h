/* fake_hses_files.h - the file-control side of a fake FS100 for the tests (header only):
   takes one packet of division 2 and answers it as the controller does (hses_file.h's
   sequence), with the controller's refusals (remote off: 0xE2B2; the file exists: 0xE28C;
   delete of a missing file: 0xE2B3) and lost packets on request. Written from the public
   descriptions only (moto-hses docs/specs/hses-protocol.md, hsinkoyu/fs100 fs100.py). */
#ifndef FAKE_HSES_FILES_H
#define FAKE_HSES_FILES_H

#include <string.h>

#include "hses_file.h"

#define FAKE_FILES 4
#define FAKE_FILE_CAP 65536

typedef struct {
    int remote_off;                       /* 1: refuse every transfer with 0xE2B2 */
    int nfiles;
    char name[FAKE_FILES][MDQ_HSES_FILE_NAME_MAX + 1];
    size_t size[FAKE_FILES];
    unsigned char data[FAKE_FILES][FAKE_FILE_CAP];
    /* the write under way */
    int writing;
    char wname[MDQ_HSES_FILE_NAME_MAX + 1];
    size_t wsize;
    unsigned char wdata[FAKE_FILE_CAP];
    uint32_t acked;                       /* last data block acknowledged (0: none) */
    /* faults: packet numbers (1-based, counted over every packet received) */
    long packets;
    long lose_in[8];                      /* lost on the way in: never seen */
    long lose_out[8];                     /* handled, but the reply is lost */
    long duplicates;                      /* data blocks received again */
} fake_files;

static int fake_files_find(const fake_files *f, const char *name)
{
    for (int i = 0; i < f->nfiles; i++)
        if (strcmp(f->name[i], name) == 0) return i;
    return -1;
}

static int fake_listed(const long *list, long k)
{
    for (int i = 0; i < 8; i++)
        if (list[i] == k) return 1;
    return 0;
}

static size_t fake_reply(const mdq_hses_frame *in, uint32_t block, uint16_t added,
                         uint8_t *out)
{
    mdq_hses_frame r;
    size_t len = 0;
    memset(&r, 0, sizeof r);
    r.division = MDQ_HSES_DIV_FILE;
    r.ack = MDQ_HSES_ACK_REPLY;
    r.request_id = in->request_id;
    r.block = block;
    r.sub[0] = (uint8_t)(in->sub[5] | MDQ_HSES_SVC_REPLY);
    if (added) {
        r.sub[1] = 0x1f; /* abnormal reply with an added status */
        r.sub[2] = 1;
        r.sub[4] = (uint8_t)(added & 0xFF);
        r.sub[5] = (uint8_t)(added >> 8);
    }
    if (mdq_hses_encode_frame(&r, NULL, 0, out, MDQ_HSES_MAX_PACKET, &len) != MDQ_HSES_OK)
        return 0;
    return len;
}

/* A request (ACK 0): begin a write, or delete. */
static size_t fake_request(fake_files *f, const mdq_hses_frame *in, const uint8_t *d,
                           uint16_t n, uint8_t *out)
{
    char name[MDQ_HSES_FILE_NAME_MAX + 1];
    if (n < 1 || n > MDQ_HSES_FILE_NAME_MAX) return fake_reply(in, 0, 0xE49D, out);
    memcpy(name, d, n);
    name[n] = 0;
    if (f->remote_off) return fake_reply(in, 0, MDQ_HSES_ERR_REMOTE_OFF, out);
    int i = fake_files_find(f, name);
    if (in->sub[5] == MDQ_HSES_SVC_FILE_DELETE) {
        if (i < 0) return fake_reply(in, 0, MDQ_HSES_ERR_NOT_FOUND, out);
        f->nfiles--;
        if (i != f->nfiles) {
            memcpy(f->name[i], f->name[f->nfiles], sizeof f->name[i]);
            memcpy(f->data[i], f->data[f->nfiles], f->size[f->nfiles]);
            f->size[i] = f->size[f->nfiles];
        }
        return fake_reply(in, 0, 0, out);
    }
    if (in->sub[5] != MDQ_HSES_SVC_FILE_WRITE) return fake_reply(in, 0, 0xA000, out);
    if (i >= 0) return fake_reply(in, 0, MDQ_HSES_ERR_NO_OVERWRITE, out);
    f->writing = 1;
    memcpy(f->wname, name, n + 1);
    f->wsize = 0;
    f->acked = 0;
    return fake_reply(in, 0, 0, out);
}

/* A data block of the write (ACK 1). */
static size_t fake_block(fake_files *f, const mdq_hses_frame *in, const uint8_t *d, uint16_t n,
                         uint8_t *out)
{
    uint32_t k = in->block & ~MDQ_HSES_BLOCK_LAST;
    if (!f->writing || in->sub[5] != MDQ_HSES_SVC_FILE_WRITE)
        return fake_reply(in, in->block, 0xE4A1, out);
    if (k == f->acked) { /* our acknowledgement was lost: the same block again */
        f->duplicates++;
        return fake_reply(in, in->block, 0, out);
    }
    if (k != f->acked + 1 || f->wsize + n > FAKE_FILE_CAP)
        return fake_reply(in, in->block, 0xE4A1, out); /* block number error */
    memcpy(f->wdata + f->wsize, d, n);
    f->wsize += n;
    f->acked = k;
    if (in->block & MDQ_HSES_BLOCK_LAST) {
        if (f->nfiles < FAKE_FILES) {
            int i = f->nfiles++;
            memcpy(f->name[i], f->wname, sizeof f->wname);
            memcpy(f->data[i], f->wdata, f->wsize);
            f->size[i] = f->wsize;
        }
        f->writing = 0;
    }
    return fake_reply(in, in->block, 0, out);
}

/* Handle in[0..n-1]; the reply in out[0..MDQ_HSES_MAX_PACKET-1]: its length, 0 for none. */
static size_t fake_files_handle(fake_files *f, const uint8_t *in, size_t n, uint8_t *out)
{
    mdq_hses_frame fr;
    const uint8_t *d;
    uint16_t dn;
    long k = ++f->packets;
    if (fake_listed(f->lose_in, k)) return 0;
    if (mdq_hses_parse_frame(in, n, &fr, &d, &dn) != MDQ_HSES_OK ||
        fr.division != MDQ_HSES_DIV_FILE)
        return 0;
    size_t len = fr.ack == MDQ_HSES_ACK_REQUEST ? fake_request(f, &fr, d, dn, out)
                                                : fake_block(f, &fr, d, dn, out);
    return fake_listed(f->lose_out, k) ? 0 : len;
}

#endif /* FAKE_HSES_FILES_H */
