/*
 * hses_file.h - HSES file control: writing a job file (.JBI) to the controller, deleting one.
 *
 * Pure C99 over a caller-given transport (send / receive callbacks): no sockets, no heap, no
 * global state; every function returns an mdq_hses_status (hses.h).
 *
 * ============================== THE TRANSFER =====================================
 * UDP port 10041 (MDQ_HSES_FILE_PORT), division 2, the 32-byte header of hses.h; request
 * sub-header command 0, instance 0, attribute 0, service:
 *   0x15 write a file to the controller, 0x16 read one, 0x09 delete one, 0x32 list files.
 * Write (the sequence of hsinkoyu/fs100 fs100.py send_file, which drives real controllers):
 *   1. request (ACK 0, block 0), data = the file name ("CALIB.JBI", no NUL);
 *      the controller replies (ACK 1, status 0) or refuses (status != 0, added status, e.g.
 *      0xE28C: the file exists and cannot be overwritten: delete it first; 0xE2B2: remote
 *      mode is off);
 *   2. data blocks: ACK 1, block numbers 1, 2, 3, ... with bit 0x80000000 set on the last,
 *      at most MDQ_HSES_FILE_CHUNK bytes each; the controller acknowledges each block with
 *      a reply carrying the same block number (the last one with the bit set).
 *   A block whose acknowledgement does not arrive within the transport's timeout is sent
 *   again (the same bytes, the same block number) up to MDQ_HSES_FILE_RETRIES times; a
 *   reply to another packet (another request id, service or block: a late duplicate) is
 *   skipped.
 * Delete: one request (ACK 0), data = the file name; one reply.
 * Where the sources differ: moto-hses (docs/specs/hses-protocol.md) gives 479 bytes (0x1DF)
 * as the data-part limit of every packet, fs100.py sends 400-byte blocks; we follow the
 * manual's limit as moto-hses quotes it (MDQ_HSES_FILE_CHUNK, one constant). moto-hses'
 * mock server takes "name NUL content" in one packet; we follow fs100.py's sequence above.
 * =================================================================================
 */
#ifndef MDQ_HSES_FILE_H
#define MDQ_HSES_FILE_H

#include "hses.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MDQ_HSES_FILE_PORT       10041
#define MDQ_HSES_SVC_FILE_DELETE 0x09
#define MDQ_HSES_SVC_FILE_WRITE  0x15
#define MDQ_HSES_SVC_FILE_READ   0x16
#define MDQ_HSES_SVC_FILE_LIST   0x32
#define MDQ_HSES_FILE_CHUNK      MDQ_HSES_MAX_DATA  /* data bytes per block (see above) */
#define MDQ_HSES_FILE_RETRIES    3        /* sends of one packet after the first */
#define MDQ_HSES_FILE_NAME_MAX   36       /* "NAME.JBI": a job name is at most 32 bytes */
#define MDQ_HSES_MAX_JOB_BYTES   (512u * 1024u)  /* larger job files are refused: the
                                                    controller's job memory is a few MB in
                                                    all, and mdq-plan's jobs are < 64 KB */
/* Added status codes of file control (the manual's table, as moto-hses lists it). */
#define MDQ_HSES_ERR_NO_OVERWRITE 0xE28Cu /* cannot overwrite the target file */
#define MDQ_HSES_ERR_NO_FILE      0xE29Cu /* the requested file does not exist or is empty */
#define MDQ_HSES_ERR_REMOTE_OFF   0xE2B2u /* file transfer requested while remote is off */
#define MDQ_HSES_ERR_NOT_FOUND    0xE2B3u /* file not found */

/* The transport: send one packet; receive one packet into buf[0..cap-1] (*len its size).
   recv returns 0 with a packet, 1 when nothing arrived within the caller's timeout, -1 on
   an error; send returns 0 or -1. */
typedef struct {
    int (*send)(void *ctx, const uint8_t *buf, size_t len);
    int (*recv)(void *ctx, uint8_t *buf, size_t cap, size_t *len);
    void *ctx;
} mdq_hses_transport;

/* How a transfer ended. */
typedef struct {
    uint8_t status;              /* the controller's status byte (0 = normal) */
    uint16_t added_status;       /* its added status when status != 0 (MDQ_HSES_ERR_*) */
    uint32_t blocks;             /* data blocks acknowledged */
    uint32_t resent;             /* packets sent again after a timeout */
} mdq_hses_file_result;

/* Write content[0..size-1] as file `name` (1..MDQ_HSES_FILE_NAME_MAX printable ASCII bytes,
   no '/' or '\\'). MDQ_HSES_E_RANGE: name invalid, size 0 or > MDQ_HSES_MAX_JOB_BYTES
   (nothing sent). MDQ_HSES_E_STATUS: the controller refused (res->added_status says why).
   MDQ_HSES_E_TIMEOUT, _E_IO: the transport. Other codes: a malformed reply. res may be
   NULL. */
mdq_hses_status mdq_hses_file_write(const mdq_hses_transport *t, uint8_t request_id,
                                    const char *name, const uint8_t *content, size_t size,
                                    mdq_hses_file_result *res);

/* Delete file `name` (rules as above). MDQ_HSES_E_STATUS with added status
   MDQ_HSES_ERR_NOT_FOUND (or _NO_FILE) when there is none. */
mdq_hses_status mdq_hses_file_delete(const mdq_hses_transport *t, uint8_t request_id,
                                     const char *name, mdq_hses_file_result *res);

/* What an added status code means, in a few words ("cannot overwrite the target file");
   "controller error" for codes not listed above. Never NULL. */
const char *mdq_hses_file_error_text(uint16_t added_status);

#ifdef __cplusplus
}
#endif
#endif /* MDQ_HSES_FILE_H */
