/*
 * hses.h - Yaskawa High-Speed Ethernet Server (HSES) codec: FS100 / DX200 / YRC1000.
 *
 * Pure C99 over caller-owned bytes: no I/O, no heap, no global state, every function
 * returns an mdq_hses_status. Built to be fuzzed (fuzz/): any buffer of any length is a
 * valid input to the parse functions; they read only buf[0 .. len-1] and never crash.
 *
 * ============================== THE WIRE FORMAT ==================================
 * UDP, robot control on port 10040, every multi-byte field LITTLE-ENDIAN.
 * Source: Yaskawa "FS100 OPTIONS INSTRUCTIONS FOR HIGH-SPEED ETHERNET SERVER FUNCTION"
 * (160766-1CD), as summarised by public HSES clients (masayuki-kono/moto-hses
 * docs/specs/hses-protocol.md, hsinkoyu/fs100); no code taken from them.
 *
 * Header, 32 bytes (both directions):
 *   0..3   identifier "YERC"
 *   4..5   header size, always 0x0020
 *   6..7   data part size (bytes after the header, 0..479)
 *   8      reserved, 3
 *   9      processing division: 1 = robot control, 2 = file control
 *   10     ACK: 0 = request, 1 = reply
 *   11     request id: chosen by the client, echoed by the server
 *   12..15 block number: 0 in requests; 0x80000000 in a single (last) reply
 *   16..23 reserved, ASCII "99999999"
 * Request sub-header (24..31):  command u16, instance u16, attribute u8, service u8, 0 0
 * Reply sub-header (24..31):    service u8 (request service + 0x80), status u8
 *                               (0 = normal), added status size u8 (0, 1 or 2 words),
 *                               padding u8, added status u16, padding u16
 *
 * Commands used here (division 1, data part empty, service 0x01 Get_Attribute_All):
 *   0x72 status information, instance 1, attribute 0. Reply: 8 bytes = data 1, data 2
 *        (u32 each). data 1: bit0 step, bit1 one cycle, bit2 auto/continuous,
 *        bit3 RUNNING (a job is running; not "the arm moves": 0 while jogging in teach
 *        mode, 1 while a job waits on a TIMER), bit4 in-guard safe operation, bit5 teach,
 *        bit6 play, bit7 command remote. data 2: bit1 hold (pendant), bit2 hold (external),
 *        bit3 hold (command), bit4 ALARM, bit5 ERROR, bit6 SERVO ON.
 *   0x75 robot position, instance 101 + (group - 1) = Cartesian value of R<group> in the
 *        base frame (1..8 pulse, 11.. base axis pulse, 21.. station pulse), attribute 0.
 *        Reply: 13 x s32 = data type (16 = base frame, 0 = pulse), form (figure bits),
 *        tool number, user coordinate number, extended form, then the 8 axis values:
 *        X, Y, Z in micrometres, Rx, Ry, Rz in 0.0001 degree (R = Rz*Ry*Rx, see mdq.h)
 *        of the TCP of that tool number (not the flange, unless the tool is the flange),
 *        then two external-axis words (7th, 8th axis, ignored here).
 * ==================================================================================
 */
#ifndef MDQ_HSES_H
#define MDQ_HSES_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define MDQ_HSES_PORT           10040   /* robot control UDP port */
#define MDQ_HSES_HEADER_SIZE    32      /* header incl. sub-header */
#define MDQ_HSES_MAX_DATA       479     /* largest data part (0x1DF) */
#define MDQ_HSES_MAX_PACKET     (MDQ_HSES_HEADER_SIZE + MDQ_HSES_MAX_DATA)
#define MDQ_HSES_DIV_ROBOT      1
#define MDQ_HSES_DIV_FILE       2       /* file control (hses_file.h) */
#define MDQ_HSES_ACK_REQUEST    0
#define MDQ_HSES_ACK_REPLY      1
#define MDQ_HSES_BLOCK_LAST     0x80000000u

#define MDQ_HSES_CMD_STATUS     0x72    /* status information */
#define MDQ_HSES_CMD_POSITION   0x75    /* robot position */
#define MDQ_HSES_SVC_GET_ALL    0x01    /* Get_Attribute_All */
#define MDQ_HSES_SVC_GET_SINGLE 0x0E    /* Get_Attribute_Single */
#define MDQ_HSES_SVC_REPLY      0x80    /* added to the request service in the reply */

#define MDQ_HSES_POS_CARTESIAN  101     /* instance of R1 Cartesian; R<g> is 100 + g */
#define MDQ_HSES_MAX_GROUP      8       /* R1..R8 */
#define MDQ_HSES_FRAME_BASE     16      /* position data type: base frame */
#define MDQ_HSES_FRAME_PULSE    0       /* position data type: pulse (rejected here) */

#define MDQ_HSES_STATUS_SIZE    8       /* reply data of 0x72: data 1, data 2 */
#define MDQ_HSES_POSITION_MIN   44      /* reply data of 0x75: 5 header words + 6 axes */
#define MDQ_HSES_POSITION_SIZE  52      /* the manual's full 13 words (8 axes) */

/* status data 1 / data 2 bits */
#define MDQ_HSES_S1_STEP        0x01u
#define MDQ_HSES_S1_ONE_CYCLE   0x02u
#define MDQ_HSES_S1_AUTO        0x04u
#define MDQ_HSES_S1_RUNNING     0x08u
#define MDQ_HSES_S1_GUARD_SAFE  0x10u
#define MDQ_HSES_S1_TEACH       0x20u
#define MDQ_HSES_S1_PLAY        0x40u
#define MDQ_HSES_S1_REMOTE      0x80u
#define MDQ_HSES_S2_HOLD_PENDANT  0x02u
#define MDQ_HSES_S2_HOLD_EXTERNAL 0x04u
#define MDQ_HSES_S2_HOLD_COMMAND  0x08u
#define MDQ_HSES_S2_ALARM       0x10u
#define MDQ_HSES_S2_ERROR       0x20u
#define MDQ_HSES_S2_SERVO_ON    0x40u

typedef enum {
    MDQ_HSES_OK = 0,
    MDQ_HSES_E_NULL,         /* a required pointer is NULL */
    MDQ_HSES_E_RANGE,        /* an argument is out of range (group, data size, buffer cap) */
    MDQ_HSES_E_SHORT,        /* fewer bytes than a header, or than the header's data size */
    MDQ_HSES_E_MAGIC,        /* identifier is not "YERC" */
    MDQ_HSES_E_HEADER,       /* header size is not 0x20, or division / ACK is not a
                                robot-control reply (request for the request parsers) */
    MDQ_HSES_E_DATA_SIZE,    /* data size disagrees with the packet length, exceeds 479,
                                or is not the size the command's reply must have */
    MDQ_HSES_E_REQUEST_ID,   /* reply request id differs from the one sent */
    MDQ_HSES_E_SERVICE,      /* reply service is not the request service + 0x80 */
    MDQ_HSES_E_STATUS,       /* the controller answered with a non-zero status */
    MDQ_HSES_E_PAYLOAD,      /* data part is well framed but meaningless (e.g. a pulse
                                position where a Cartesian one was asked for) */
    MDQ_HSES_E_TIMEOUT,      /* no reply after every retry (hses_file.h transfers) */
    MDQ_HSES_E_IO,           /* the transport failed (socket error) */
    MDQ_HSES_STATUS_COUNT    /* number of codes; not a status */
} mdq_hses_status;

/* Short identifier, e.g. "request_id" (never NULL; "unknown" for other values). */
const char *mdq_hses_status_name(mdq_hses_status s);

/* A request: header fields the client chooses. */
typedef struct {
    uint8_t request_id;
    uint16_t command;
    uint16_t instance;
    uint8_t attribute;
    uint8_t service;
} mdq_hses_request;

/* A reply's header fields. `data` points INTO the parsed buffer (caller still owns it;
   valid while that buffer is). */
typedef struct {
    uint8_t request_id;
    uint8_t service;             /* as received (request service + 0x80) */
    uint8_t status;              /* 0 = normal */
    uint8_t added_status_size;   /* words: 0, 1 or 2 */
    uint16_t added_status;       /* controller error code, e.g. 0xA001 instance error */
    uint32_t block;
    const uint8_t *data;
    uint16_t data_size;
} mdq_hses_reply;

/* Cartesian position of one group (cmd 0x75), controller units. */
typedef struct {
    int32_t frame;               /* data type: 16 = base frame */
    int32_t form;                /* figure bits */
    int32_t tool;                /* tool number: x..rz are this tool's TCP */
    int32_t user_frame;
    int32_t ext_form;
    int32_t x_um, y_um, z_um;
    int32_t rx_e4deg, ry_e4deg, rz_e4deg;
} mdq_hses_position;

/* Status information (cmd 0x72): the raw words and the bits the bridge uses (0 / 1). */
typedef struct {
    uint32_t data1, data2;
    int running, servo_on, alarm, error, hold;   /* running: a job is running (bit 3) */
} mdq_hses_robot_status;

/* ------------------------------------------------------------- encoding ---- */

/* Encode a request with data part data[0..data_len-1] (data may be NULL when data_len is
   0) into buf[0..cap-1]; *len = 32 + data_len. MDQ_HSES_E_RANGE when data_len > 479 or
   cap is too small (buf is then left unspecified). */
mdq_hses_status mdq_hses_encode_request(const mdq_hses_request *req, const uint8_t *data,
                                        size_t data_len, uint8_t *buf, size_t cap,
                                        size_t *len);

/* Position read of group 1..8 in Cartesian base frame: cmd 0x75, instance 100 + group,
   attribute 0, service 0x01, no data (32 bytes). */
mdq_hses_status mdq_hses_encode_position_read(uint8_t request_id, int group, uint8_t *buf,
                                              size_t cap, size_t *len);

/* Status read: cmd 0x72, instance 1, attribute 0, service 0x01, no data (32 bytes). */
mdq_hses_status mdq_hses_encode_status_read(uint8_t request_id, uint8_t *buf, size_t cap,
                                            size_t *len);

/* Encode a reply (the server side; used by the fake controller of the tests and by
   fuzzing seeds): service byte = service (give it with the 0x80 already added). */
mdq_hses_status mdq_hses_encode_reply(const mdq_hses_reply *rep, const uint8_t *data,
                                      size_t data_len, uint8_t *buf, size_t cap,
                                      size_t *len);

/* Data part of a position reply: 13 words (pos fields, then 7th / 8th axis = 0). */
mdq_hses_status mdq_hses_encode_position_data(const mdq_hses_position *pos,
                                              uint8_t data[MDQ_HSES_POSITION_SIZE]);

/* Any packet, either division and direction: the header's division, ACK, request id and
   block number, and the 8 sub-header bytes as they stand on the wire (request layout:
   command u16, instance u16, attribute, service, 0, 0; reply layout: service, status, added
   status size, 0, added status u16, 0 0). The file-control transfer (hses_file.h) is built
   on these two. */
typedef struct {
    uint8_t division;            /* MDQ_HSES_DIV_ROBOT or MDQ_HSES_DIV_FILE */
    uint8_t ack;                 /* MDQ_HSES_ACK_REQUEST / _REPLY */
    uint8_t request_id;
    uint32_t block;
    uint8_t sub[8];
} mdq_hses_frame;

/* Encode f with data part data[0..data_len-1] into buf[0..cap-1]; *len = 32 + data_len.
   MDQ_HSES_E_RANGE when data_len > 479 or cap is too small. */
mdq_hses_status mdq_hses_encode_frame(const mdq_hses_frame *f, const uint8_t *data,
                                      size_t data_len, uint8_t *buf, size_t cap, size_t *len);

/* ------------------------------------------------------------- parsing ---- */

/* Frame any packet: length >= 32, "YERC", header size 0x20, data size <= 479 and equal to
   len - 32; division and ACK are passed through unchecked. *data points into buf. */
mdq_hses_status mdq_hses_parse_frame(const uint8_t *buf, size_t len, mdq_hses_frame *f,
                                     const uint8_t **data, uint16_t *data_size);

/* Parse and validate a reply: length >= 32, "YERC", header size 0x20, division 1, ACK 1,
   data size <= 479 and equal to len - 32 (no trailing bytes), request id ==
   expect_request_id, service == expect_service + 0x80, status == 0 (in this order; the
   first failure is returned). On MDQ_HSES_E_REQUEST_ID, _SERVICE and _STATUS *dest is
   filled (so the caller can report status / added status); on other errors it is
   unspecified. */
mdq_hses_status mdq_hses_parse_reply(const uint8_t *buf, size_t len, uint8_t expect_request_id,
                                     uint8_t expect_service, mdq_hses_reply *dest);

/* A validated position reply (as above, service 0x01) whose data part is 44..52 bytes, a
   multiple of 4, with data type != 0 (pulse). The frame is passed through: the caller
   decides what a non-base frame means. *rep may be NULL. */
mdq_hses_status mdq_hses_parse_position(const uint8_t *buf, size_t len, uint8_t request_id,
                                        mdq_hses_position *dest, mdq_hses_reply *rep);

/* A validated status reply (service 0x01) with exactly 8 data bytes. *rep may be NULL. */
mdq_hses_status mdq_hses_parse_status(const uint8_t *buf, size_t len, uint8_t request_id,
                                      mdq_hses_robot_status *dest, mdq_hses_reply *rep);

/* Parse a request (the server side): "YERC", header size 0x20, division 1, ACK 0, data
   size <= 479 and == len - 32. *data / *data_size describe the data part (into buf). */
mdq_hses_status mdq_hses_parse_request(const uint8_t *buf, size_t len, mdq_hses_request *dest,
                                       const uint8_t **data, uint16_t *data_size);

#ifdef __cplusplus
}
#endif
#endif /* MDQ_HSES_H */
