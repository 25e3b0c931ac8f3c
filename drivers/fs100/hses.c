/* hses.c - Yaskawa HSES request encoding and reply validation (pure, no I/O). */
#include "hses.h"

#include <string.h>

static const uint8_t HSES_MAGIC[4] = {'Y', 'E', 'R', 'C'};
static const uint8_t HSES_RESERVED[8] = {'9', '9', '9', '9', '9', '9', '9', '9'};

static void put16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)(v >> 8);
}
static void put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)((v >> 8) & 0xFFu);
    p[2] = (uint8_t)((v >> 16) & 0xFFu);
    p[3] = (uint8_t)(v >> 24);
}
static uint16_t get16(const uint8_t *p)
{
    return (uint16_t)(p[0] | ((unsigned)p[1] << 8));
}
static uint32_t get32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}
/* two's complement s32 without implementation-defined conversion */
static int32_t gets32(const uint8_t *p)
{
    uint32_t u = get32(p);
    if (u <= 0x7FFFFFFFu) return (int32_t)u;
    return (int32_t)(u - 0x80000000u) - 0x7FFFFFFF - 1;
}
static uint32_t u32_of_s32(int32_t v)
{
    if (v >= 0) return (uint32_t)v;
    return (uint32_t)(v + 0x7FFFFFFF + 1) + 0x80000000u;
}

const char *mdq_hses_status_name(mdq_hses_status s)
{
    switch (s) {
    case MDQ_HSES_OK: return "ok";
    case MDQ_HSES_E_NULL: return "null";
    case MDQ_HSES_E_RANGE: return "range";
    case MDQ_HSES_E_SHORT: return "short";
    case MDQ_HSES_E_MAGIC: return "magic";
    case MDQ_HSES_E_HEADER: return "header";
    case MDQ_HSES_E_DATA_SIZE: return "data_size";
    case MDQ_HSES_E_REQUEST_ID: return "request_id";
    case MDQ_HSES_E_SERVICE: return "service";
    case MDQ_HSES_E_STATUS: return "status";
    case MDQ_HSES_E_PAYLOAD: return "payload";
    case MDQ_HSES_E_TIMEOUT: return "timeout";
    case MDQ_HSES_E_IO: return "io";
    case MDQ_HSES_STATUS_COUNT: break;
    }
    return "unknown";
}

/* The common first 24 bytes. */
static void put_header_div(uint8_t *buf, size_t data_len, uint8_t division, uint8_t ack,
                           uint8_t request_id, uint32_t block)
{
    memcpy(buf, HSES_MAGIC, 4);
    put16(buf + 4, MDQ_HSES_HEADER_SIZE);
    put16(buf + 6, (uint16_t)data_len);
    buf[8] = 3;
    buf[9] = division;
    buf[10] = ack;
    buf[11] = request_id;
    put32(buf + 12, block);
    memcpy(buf + 16, HSES_RESERVED, 8);
}

static void put_header(uint8_t *buf, size_t data_len, uint8_t ack, uint8_t request_id,
                       uint32_t block)
{
    put_header_div(buf, data_len, MDQ_HSES_DIV_ROBOT, ack, request_id, block);
}

static mdq_hses_status check_out(const uint8_t *data, size_t data_len, const uint8_t *buf,
                                 size_t cap, const size_t *len)
{
    if (!buf || !len || (data_len > 0 && !data)) return MDQ_HSES_E_NULL;
    if (data_len > MDQ_HSES_MAX_DATA || cap < MDQ_HSES_HEADER_SIZE + data_len)
        return MDQ_HSES_E_RANGE;
    return MDQ_HSES_OK;
}

mdq_hses_status mdq_hses_encode_request(const mdq_hses_request *req, const uint8_t *data,
                                        size_t data_len, uint8_t *buf, size_t cap, size_t *len)
{
    mdq_hses_status st;
    if (!req) return MDQ_HSES_E_NULL;
    if ((st = check_out(data, data_len, buf, cap, len)) != MDQ_HSES_OK) return st;
    put_header(buf, data_len, MDQ_HSES_ACK_REQUEST, req->request_id, 0);
    put16(buf + 24, req->command);
    put16(buf + 26, req->instance);
    buf[28] = req->attribute;
    buf[29] = req->service;
    buf[30] = 0;
    buf[31] = 0;
    if (data_len > 0) memcpy(buf + MDQ_HSES_HEADER_SIZE, data, data_len);
    *len = MDQ_HSES_HEADER_SIZE + data_len;
    return MDQ_HSES_OK;
}

mdq_hses_status mdq_hses_encode_position_read(uint8_t request_id, int group, uint8_t *buf,
                                              size_t cap, size_t *len)
{
    mdq_hses_request r;
    if (group < 1 || group > MDQ_HSES_MAX_GROUP) return MDQ_HSES_E_RANGE;
    r.request_id = request_id;
    r.command = MDQ_HSES_CMD_POSITION;
    r.instance = (uint16_t)(MDQ_HSES_POS_CARTESIAN - 1 + group);
    r.attribute = 0;
    r.service = MDQ_HSES_SVC_GET_ALL;
    return mdq_hses_encode_request(&r, NULL, 0, buf, cap, len);
}

mdq_hses_status mdq_hses_encode_status_read(uint8_t request_id, uint8_t *buf, size_t cap,
                                            size_t *len)
{
    mdq_hses_request r;
    r.request_id = request_id;
    r.command = MDQ_HSES_CMD_STATUS;
    r.instance = 1;
    r.attribute = 0;
    r.service = MDQ_HSES_SVC_GET_ALL;
    return mdq_hses_encode_request(&r, NULL, 0, buf, cap, len);
}

mdq_hses_status mdq_hses_encode_reply(const mdq_hses_reply *rep, const uint8_t *data,
                                      size_t data_len, uint8_t *buf, size_t cap, size_t *len)
{
    mdq_hses_status st;
    if (!rep) return MDQ_HSES_E_NULL;
    if ((st = check_out(data, data_len, buf, cap, len)) != MDQ_HSES_OK) return st;
    put_header(buf, data_len, MDQ_HSES_ACK_REPLY, rep->request_id, rep->block);
    buf[24] = rep->service;
    buf[25] = rep->status;
    buf[26] = rep->added_status_size;
    buf[27] = 0;
    put16(buf + 28, rep->added_status);
    buf[30] = 0;
    buf[31] = 0;
    if (data_len > 0) memcpy(buf + MDQ_HSES_HEADER_SIZE, data, data_len);
    *len = MDQ_HSES_HEADER_SIZE + data_len;
    return MDQ_HSES_OK;
}

mdq_hses_status mdq_hses_encode_position_data(const mdq_hses_position *pos,
                                              uint8_t data[MDQ_HSES_POSITION_SIZE])
{
    int32_t w[13];
    int i;
    if (!pos || !data) return MDQ_HSES_E_NULL;
    w[0] = pos->frame;
    w[1] = pos->form;
    w[2] = pos->tool;
    w[3] = pos->user_frame;
    w[4] = pos->ext_form;
    w[5] = pos->x_um;
    w[6] = pos->y_um;
    w[7] = pos->z_um;
    w[8] = pos->rx_e4deg;
    w[9] = pos->ry_e4deg;
    w[10] = pos->rz_e4deg;
    w[11] = 0;
    w[12] = 0;
    for (i = 0; i < 13; ++i) put32(data + 4 * i, u32_of_s32(w[i]));
    return MDQ_HSES_OK;
}

/* Framing common to requests and replies: length, magic, header size, division, ACK,
   data size. */
static mdq_hses_status check_frame(const uint8_t *buf, size_t len, uint8_t ack)
{
    size_t data_size;
    if (len < MDQ_HSES_HEADER_SIZE) return MDQ_HSES_E_SHORT;
    if (memcmp(buf, HSES_MAGIC, 4) != 0) return MDQ_HSES_E_MAGIC;
    if (get16(buf + 4) != MDQ_HSES_HEADER_SIZE) return MDQ_HSES_E_HEADER;
    if (buf[9] != MDQ_HSES_DIV_ROBOT || buf[10] != ack) return MDQ_HSES_E_HEADER;
    data_size = get16(buf + 6);
    if (data_size > MDQ_HSES_MAX_DATA) return MDQ_HSES_E_DATA_SIZE;
    if (len < MDQ_HSES_HEADER_SIZE + data_size) return MDQ_HSES_E_SHORT;
    if (len > MDQ_HSES_HEADER_SIZE + data_size) return MDQ_HSES_E_DATA_SIZE;
    return MDQ_HSES_OK;
}

mdq_hses_status mdq_hses_parse_reply(const uint8_t *buf, size_t len, uint8_t expect_request_id,
                                     uint8_t expect_service, mdq_hses_reply *dest)
{
    mdq_hses_status st;
    if (!buf || !dest) return MDQ_HSES_E_NULL;
    if ((st = check_frame(buf, len, MDQ_HSES_ACK_REPLY)) != MDQ_HSES_OK) return st;
    dest->request_id = buf[11];
    dest->block = get32(buf + 12);
    dest->service = buf[24];
    dest->status = buf[25];
    dest->added_status_size = buf[26];
    dest->added_status = get16(buf + 28);
    dest->data_size = get16(buf + 6);
    dest->data = buf + MDQ_HSES_HEADER_SIZE;
    if (dest->request_id != expect_request_id) return MDQ_HSES_E_REQUEST_ID;
    if (dest->service != (uint8_t)(expect_service | MDQ_HSES_SVC_REPLY)) return MDQ_HSES_E_SERVICE;
    if (dest->status != 0) return MDQ_HSES_E_STATUS;
    return MDQ_HSES_OK;
}

mdq_hses_status mdq_hses_parse_position(const uint8_t *buf, size_t len, uint8_t request_id,
                                        mdq_hses_position *dest, mdq_hses_reply *rep)
{
    mdq_hses_reply r;
    mdq_hses_status st;
    const uint8_t *d;
    if (!buf || !dest) return MDQ_HSES_E_NULL;
    memset(&r, 0, sizeof r);
    st = mdq_hses_parse_reply(buf, len, request_id, MDQ_HSES_SVC_GET_ALL, &r);
    if (rep) *rep = r;
    if (st != MDQ_HSES_OK) return st;
    if (r.data_size < MDQ_HSES_POSITION_MIN || r.data_size > MDQ_HSES_POSITION_SIZE ||
        r.data_size % 4 != 0)
        return MDQ_HSES_E_DATA_SIZE;
    d = r.data;
    if (gets32(d) == MDQ_HSES_FRAME_PULSE) return MDQ_HSES_E_PAYLOAD;
    dest->frame = gets32(d);
    dest->form = gets32(d + 4);
    dest->tool = gets32(d + 8);
    dest->user_frame = gets32(d + 12);
    dest->ext_form = gets32(d + 16);
    dest->x_um = gets32(d + 20);
    dest->y_um = gets32(d + 24);
    dest->z_um = gets32(d + 28);
    dest->rx_e4deg = gets32(d + 32);
    dest->ry_e4deg = gets32(d + 36);
    dest->rz_e4deg = gets32(d + 40);
    return MDQ_HSES_OK;
}

mdq_hses_status mdq_hses_parse_status(const uint8_t *buf, size_t len, uint8_t request_id,
                                      mdq_hses_robot_status *dest, mdq_hses_reply *rep)
{
    mdq_hses_reply r;
    mdq_hses_status st;
    if (!buf || !dest) return MDQ_HSES_E_NULL;
    memset(&r, 0, sizeof r);
    st = mdq_hses_parse_reply(buf, len, request_id, MDQ_HSES_SVC_GET_ALL, &r);
    if (rep) *rep = r;
    if (st != MDQ_HSES_OK) return st;
    if (r.data_size != MDQ_HSES_STATUS_SIZE) return MDQ_HSES_E_DATA_SIZE;
    dest->data1 = get32(r.data);
    dest->data2 = get32(r.data + 4);
    dest->running = (dest->data1 & MDQ_HSES_S1_RUNNING) != 0;
    dest->servo_on = (dest->data2 & MDQ_HSES_S2_SERVO_ON) != 0;
    dest->alarm = (dest->data2 & MDQ_HSES_S2_ALARM) != 0;
    dest->error = (dest->data2 & MDQ_HSES_S2_ERROR) != 0;
    dest->hold = (dest->data2 & (MDQ_HSES_S2_HOLD_PENDANT | MDQ_HSES_S2_HOLD_EXTERNAL |
                                 MDQ_HSES_S2_HOLD_COMMAND)) != 0;
    return MDQ_HSES_OK;
}

mdq_hses_status mdq_hses_parse_request(const uint8_t *buf, size_t len, mdq_hses_request *dest,
                                       const uint8_t **data, uint16_t *data_size)
{
    mdq_hses_status st;
    if (!buf || !dest || !data || !data_size) return MDQ_HSES_E_NULL;
    if ((st = check_frame(buf, len, MDQ_HSES_ACK_REQUEST)) != MDQ_HSES_OK) return st;
    dest->request_id = buf[11];
    dest->command = get16(buf + 24);
    dest->instance = get16(buf + 26);
    dest->attribute = buf[28];
    dest->service = buf[29];
    *data_size = get16(buf + 6);
    *data = buf + MDQ_HSES_HEADER_SIZE;
    return MDQ_HSES_OK;
}

mdq_hses_status mdq_hses_encode_frame(const mdq_hses_frame *f, const uint8_t *data, size_t data_len,
                                      uint8_t *buf, size_t cap, size_t *len)
{
    mdq_hses_status st;
    if (!f) return MDQ_HSES_E_NULL;
    if ((st = check_out(data, data_len, buf, cap, len)) != MDQ_HSES_OK) return st;
    put_header_div(buf, data_len, f->division, f->ack, f->request_id, f->block);
    memcpy(buf + 24, f->sub, 8);
    if (data_len > 0) memcpy(buf + MDQ_HSES_HEADER_SIZE, data, data_len);
    *len = MDQ_HSES_HEADER_SIZE + data_len;
    return MDQ_HSES_OK;
}

mdq_hses_status mdq_hses_parse_frame(const uint8_t *buf, size_t len, mdq_hses_frame *f,
                                     const uint8_t **data, uint16_t *data_size)
{
    size_t n;
    if (!buf || !f || !data || !data_size) return MDQ_HSES_E_NULL;
    if (len < MDQ_HSES_HEADER_SIZE) return MDQ_HSES_E_SHORT;
    if (memcmp(buf, HSES_MAGIC, 4) != 0) return MDQ_HSES_E_MAGIC;
    if (get16(buf + 4) != MDQ_HSES_HEADER_SIZE) return MDQ_HSES_E_HEADER;
    n = get16(buf + 6);
    if (n > MDQ_HSES_MAX_DATA) return MDQ_HSES_E_DATA_SIZE;
    if (len < MDQ_HSES_HEADER_SIZE + n) return MDQ_HSES_E_SHORT;
    if (len > MDQ_HSES_HEADER_SIZE + n) return MDQ_HSES_E_DATA_SIZE;
    f->division = buf[9];
    f->ack = buf[10];
    f->request_id = buf[11];
    f->block = get32(buf + 12);
    memcpy(f->sub, buf + 24, 8);
    *data = buf + MDQ_HSES_HEADER_SIZE;
    *data_size = (uint16_t)n;
    return MDQ_HSES_OK;
}
