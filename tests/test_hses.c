/* test_hses.c - the HSES codec (drivers/fs100/hses.h) against hand-worked bytes. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "hses.h"
#include "fake_hses_files.h"

/* ---------------------------------------------------------- requests ---- */

/* Worked from the manual's header table: "YERC", header size 0x0020, data size 0,
   reserved 3, division 1 (robot), ACK 0 (request), request id, block 0, "99999999",
   then command (LE u16), instance (LE u16), attribute, service, 2 bytes padding. */
static const uint8_t REQ_POS_R1_ID5[32] = {
    0x59, 0x45, 0x52, 0x43, 0x20, 0x00, 0x00, 0x00, 0x03, 0x01, 0x00, 0x05,
    0x00, 0x00, 0x00, 0x00, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39,
    0x75, 0x00, 0x65, 0x00, 0x00, 0x01, 0x00, 0x00 };           /* 0x75, 101, 0, 0x01 */
static const uint8_t REQ_POS_R2_IDFF[32] = {
    0x59, 0x45, 0x52, 0x43, 0x20, 0x00, 0x00, 0x00, 0x03, 0x01, 0x00, 0xFF,
    0x00, 0x00, 0x00, 0x00, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39,
    0x75, 0x00, 0x66, 0x00, 0x00, 0x01, 0x00, 0x00 };           /* 0x75, 102, 0, 0x01 */
static const uint8_t REQ_STATUS_ID0[32] = {
    0x59, 0x45, 0x52, 0x43, 0x20, 0x00, 0x00, 0x00, 0x03, 0x01, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39,
    0x72, 0x00, 0x01, 0x00, 0x00, 0x01, 0x00, 0x00 };           /* 0x72, 1, 0, 0x01 */

static void test_encode_position_read(void **state)
{
    uint8_t buf[64];
    size_t len = 0;
    (void)state;
    assert_int_equal(mdq_hses_encode_position_read(5, 1, buf, sizeof buf, &len), MDQ_HSES_OK);
    assert_int_equal(len, 32);
    assert_memory_equal(buf, REQ_POS_R1_ID5, 32);
    assert_int_equal(mdq_hses_encode_position_read(0xFF, 2, buf, 32, &len), MDQ_HSES_OK);
    assert_int_equal(len, 32);
    assert_memory_equal(buf, REQ_POS_R2_IDFF, 32);
}

static void test_encode_status_read(void **state)
{
    uint8_t buf[32];
    size_t len = 0;
    (void)state;
    assert_int_equal(mdq_hses_encode_status_read(0, buf, sizeof buf, &len), MDQ_HSES_OK);
    assert_int_equal(len, 32);
    assert_memory_equal(buf, REQ_STATUS_ID0, 32);
}

static void test_encode_rejects(void **state)
{
    uint8_t buf[MDQ_HSES_MAX_PACKET + 1], data[MDQ_HSES_MAX_DATA + 1];
    size_t len = 0;
    mdq_hses_request r;
    (void)state;
    memset(&r, 0, sizeof r);
    memset(data, 0, sizeof data);
    assert_int_equal(mdq_hses_encode_position_read(1, 0, buf, sizeof buf, &len), MDQ_HSES_E_RANGE);
    assert_int_equal(mdq_hses_encode_position_read(1, 9, buf, sizeof buf, &len), MDQ_HSES_E_RANGE);
    assert_int_equal(mdq_hses_encode_position_read(1, -1, buf, sizeof buf, &len), MDQ_HSES_E_RANGE);
    assert_int_equal(mdq_hses_encode_position_read(1, 1, buf, 31, &len), MDQ_HSES_E_RANGE);
    assert_int_equal(mdq_hses_encode_position_read(1, 1, NULL, 32, &len), MDQ_HSES_E_NULL);
    assert_int_equal(mdq_hses_encode_status_read(1, buf, 32, NULL), MDQ_HSES_E_NULL);
    assert_int_equal(mdq_hses_encode_request(NULL, NULL, 0, buf, 32, &len), MDQ_HSES_E_NULL);
    assert_int_equal(mdq_hses_encode_request(&r, NULL, 4, buf, 64, &len), MDQ_HSES_E_NULL);
    assert_int_equal(mdq_hses_encode_request(&r, data, MDQ_HSES_MAX_DATA + 1, buf, sizeof buf,
                                             &len), MDQ_HSES_E_RANGE);
    assert_int_equal(mdq_hses_encode_request(&r, data, 4, buf, 35, &len), MDQ_HSES_E_RANGE);
    assert_int_equal(mdq_hses_encode_request(&r, data, MDQ_HSES_MAX_DATA, buf, sizeof buf, &len),
                     MDQ_HSES_OK);
    assert_int_equal(len, MDQ_HSES_MAX_PACKET);
    assert_int_equal(buf[6], 0xDF);   /* 479 = 0x01DF little-endian */
    assert_int_equal(buf[7], 0x01);
}

/* ----------------------------------------------------------- replies ---- */

/* A position reply to request id 5 for R1, worked by hand: header with data size 52
   (0x34), ACK 1, block 0x80000000 (single reply), service 0x81, status 0, then 13 words:
   data type 16 (base), form 4, tool 1, user 0, extended form 0,
   X = 1234567 um        = 0x0012D687 -> 87 D6 12 00
   Y = -7654321 um       = 0xFF8B344F -> 4F 34 8B FF
   Z = 1000000 um (1 m)  = 0x000F4240 -> 40 42 0F 00
   Rx = -1799999 e-4 deg = 0xFFE488C1 -> C1 88 E4 FF  (-179.9999 deg)
   Ry = 900000 e-4 deg   = 0x000DBBA0 -> A0 BB 0D 00  (90 deg)
   Rz = 1800000 e-4 deg  = 0x001B7740 -> 40 77 1B 00  (180 deg)
   7th, 8th axis 0. */
static const uint8_t REP_POS_R1_ID5[84] = {
    0x59, 0x45, 0x52, 0x43, 0x20, 0x00, 0x34, 0x00, 0x03, 0x01, 0x01, 0x05,
    0x00, 0x00, 0x00, 0x80, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39,
    0x81, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x10, 0x00, 0x00, 0x00, 0x04, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x87, 0xD6, 0x12, 0x00, 0x4F, 0x34, 0x8B, 0xFF, 0x40, 0x42, 0x0F, 0x00,
    0xC1, 0x88, 0xE4, 0xFF, 0xA0, 0xBB, 0x0D, 0x00, 0x40, 0x77, 0x1B, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00 };

/* R2 reply to id 0x80: the int32 extremes and small negatives.
   X = INT32_MAX -> FF FF FF 7F, Y = INT32_MIN -> 00 00 00 80, Z = -1 -> FF FF FF FF,
   Rx = 250000 (25 deg) -> 90 D0 03 00, Ry = -123 -> 85 FF FF FF, Rz = 0;
   tool 2, user frame 3, form 0x01, extended form 0x10. */
static const uint8_t REP_POS_R2_ID80[84] = {
    0x59, 0x45, 0x52, 0x43, 0x20, 0x00, 0x34, 0x00, 0x03, 0x01, 0x01, 0x80,
    0x00, 0x00, 0x00, 0x80, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39,
    0x81, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x10, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00,
    0x03, 0x00, 0x00, 0x00, 0x10, 0x00, 0x00, 0x00,
    0xFF, 0xFF, 0xFF, 0x7F, 0x00, 0x00, 0x00, 0x80, 0xFF, 0xFF, 0xFF, 0xFF,
    0x90, 0xD0, 0x03, 0x00, 0x85, 0xFF, 0xFF, 0xFF, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00 };

/* Status reply to id 7: data 1 = 0x48 (running | play), data 2 = 0x40 (servo on). */
static const uint8_t REP_STATUS_ID7[40] = {
    0x59, 0x45, 0x52, 0x43, 0x20, 0x00, 0x08, 0x00, 0x03, 0x01, 0x01, 0x07,
    0x00, 0x00, 0x00, 0x80, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39,
    0x81, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x48, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x00 };

/* Error reply to id 5: status 0x1F, 1 word of added status 0xA001 (instance error). */
static const uint8_t REP_ERROR_ID5[32] = {
    0x59, 0x45, 0x52, 0x43, 0x20, 0x00, 0x00, 0x00, 0x03, 0x01, 0x01, 0x05,
    0x00, 0x00, 0x00, 0x80, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39,
    0x81, 0x1F, 0x01, 0x00, 0x01, 0xA0, 0x00, 0x00 };

static void test_parse_position_r1(void **state)
{
    mdq_hses_position p;
    mdq_hses_reply r;
    (void)state;
    assert_int_equal(mdq_hses_parse_position(REP_POS_R1_ID5, sizeof REP_POS_R1_ID5, 5, &p, &r),
                     MDQ_HSES_OK);
    assert_int_equal(p.frame, 16);
    assert_int_equal(p.form, 4);
    assert_int_equal(p.tool, 1);
    assert_int_equal(p.user_frame, 0);
    assert_int_equal(p.ext_form, 0);
    assert_int_equal(p.x_um, 1234567);
    assert_int_equal(p.y_um, -7654321);
    assert_int_equal(p.z_um, 1000000);
    assert_int_equal(p.rx_e4deg, -1799999);
    assert_int_equal(p.ry_e4deg, 900000);
    assert_int_equal(p.rz_e4deg, 1800000);
    assert_int_equal(r.request_id, 5);
    assert_int_equal(r.service, 0x81);
    assert_int_equal(r.status, 0);
    assert_int_equal(r.block, 0x80000000u);
    assert_int_equal(r.data_size, 52);
    assert_ptr_equal(r.data, REP_POS_R1_ID5 + 32);
    /* rep may be NULL */
    assert_int_equal(mdq_hses_parse_position(REP_POS_R1_ID5, sizeof REP_POS_R1_ID5, 5, &p, NULL),
                     MDQ_HSES_OK);
}

static void test_parse_position_r2_extremes(void **state)
{
    mdq_hses_position p;
    (void)state;
    assert_int_equal(mdq_hses_parse_position(REP_POS_R2_ID80, sizeof REP_POS_R2_ID80, 0x80, &p,
                                             NULL), MDQ_HSES_OK);
    assert_int_equal(p.frame, 16);
    assert_int_equal(p.form, 1);
    assert_int_equal(p.tool, 2);
    assert_int_equal(p.user_frame, 3);
    assert_int_equal(p.ext_form, 0x10);
    assert_true(p.x_um == INT32_MAX);
    assert_true(p.y_um == INT32_MIN);
    assert_int_equal(p.z_um, -1);
    assert_int_equal(p.rx_e4deg, 250000);
    assert_int_equal(p.ry_e4deg, -123);
    assert_int_equal(p.rz_e4deg, 0);
}

/* The reply encoder (used by the fake controller) reproduces the hand-worked bytes. */
static void test_encode_reply_matches(void **state)
{
    mdq_hses_position p;
    mdq_hses_reply r;
    uint8_t data[MDQ_HSES_POSITION_SIZE], buf[128];
    size_t len = 0;
    (void)state;
    memset(&p, 0, sizeof p);
    memset(&r, 0, sizeof r);
    p.frame = 16; p.form = 4; p.tool = 1;
    p.x_um = 1234567; p.y_um = -7654321; p.z_um = 1000000;
    p.rx_e4deg = -1799999; p.ry_e4deg = 900000; p.rz_e4deg = 1800000;
    r.request_id = 5; r.service = 0x81; r.block = MDQ_HSES_BLOCK_LAST;
    assert_int_equal(mdq_hses_encode_position_data(&p, data), MDQ_HSES_OK);
    assert_int_equal(mdq_hses_encode_reply(&r, data, sizeof data, buf, sizeof buf, &len),
                     MDQ_HSES_OK);
    assert_int_equal(len, sizeof REP_POS_R1_ID5);
    assert_memory_equal(buf, REP_POS_R1_ID5, len);
    r.status = 0x1F; r.added_status_size = 1; r.added_status = 0xA001;
    assert_int_equal(mdq_hses_encode_reply(&r, NULL, 0, buf, sizeof buf, &len), MDQ_HSES_OK);
    assert_int_equal(len, 32);
    assert_memory_equal(buf, REP_ERROR_ID5, 32);
}

static void test_parse_position_44_bytes(void **state)
{
    uint8_t b[76];
    mdq_hses_position p;
    (void)state;
    memcpy(b, REP_POS_R1_ID5, 76);
    b[6] = 44;   /* only the 6 robot axes */
    assert_int_equal(mdq_hses_parse_position(b, sizeof b, 5, &p, NULL), MDQ_HSES_OK);
    assert_int_equal(p.rz_e4deg, 1800000);
}

static void test_parse_status(void **state)
{
    mdq_hses_robot_status s;
    uint8_t b[40];
    (void)state;
    assert_int_equal(mdq_hses_parse_status(REP_STATUS_ID7, sizeof REP_STATUS_ID7, 7, &s, NULL),
                     MDQ_HSES_OK);
    assert_int_equal(s.data1, 0x48);
    assert_int_equal(s.data2, 0x40);
    assert_int_equal(s.running, 1);
    assert_int_equal(s.servo_on, 1);
    assert_int_equal(s.alarm, 0);
    assert_int_equal(s.error, 0);
    assert_int_equal(s.hold, 0);
    memcpy(b, REP_STATUS_ID7, sizeof b);
    b[32] = 0x44;     /* play | auto, not running */
    b[36] = 0x34;     /* alarm | error | hold (command), servo off */
    assert_int_equal(mdq_hses_parse_status(b, sizeof b, 7, &s, NULL), MDQ_HSES_OK);
    assert_int_equal(s.running, 0);
    assert_int_equal(s.servo_on, 0);
    assert_int_equal(s.alarm, 1);
    assert_int_equal(s.error, 1);
    assert_int_equal(s.hold, 1);
}

static void test_reject_magic_and_header(void **state)
{
    uint8_t b[84];
    mdq_hses_position p;
    int i;
    (void)state;
    for (i = 0; i < 4; ++i) {
        memcpy(b, REP_POS_R1_ID5, sizeof b);
        b[i] ^= 0x20;                                  /* "yERC", "YeRC", ... */
        assert_int_equal(mdq_hses_parse_position(b, sizeof b, 5, &p, NULL), MDQ_HSES_E_MAGIC);
    }
    memcpy(b, REP_POS_R1_ID5, sizeof b);
    b[4] = 0x21;                                       /* header size */
    assert_int_equal(mdq_hses_parse_position(b, sizeof b, 5, &p, NULL), MDQ_HSES_E_HEADER);
    memcpy(b, REP_POS_R1_ID5, sizeof b);
    b[10] = 0;                                         /* a request, not a reply */
    assert_int_equal(mdq_hses_parse_position(b, sizeof b, 5, &p, NULL), MDQ_HSES_E_HEADER);
    memcpy(b, REP_POS_R1_ID5, sizeof b);
    b[9] = 2;                                          /* file division */
    assert_int_equal(mdq_hses_parse_position(b, sizeof b, 5, &p, NULL), MDQ_HSES_E_HEADER);
}

static void test_reject_short(void **state)
{
    mdq_hses_position p;
    mdq_hses_robot_status s;
    size_t n;
    (void)state;
    /* every proper prefix fails, without reading past it (ASan run) */
    for (n = 0; n < sizeof REP_POS_R1_ID5; ++n) {
        uint8_t b[sizeof REP_POS_R1_ID5];
        mdq_hses_status st;
        memcpy(b, REP_POS_R1_ID5, n);
        st = mdq_hses_parse_position(b, n, 5, &p, NULL);
        assert_int_not_equal(st, MDQ_HSES_OK);
        assert_int_equal(st, MDQ_HSES_E_SHORT);
    }
    for (n = 0; n < sizeof REP_STATUS_ID7; ++n)
        assert_int_equal(mdq_hses_parse_status(REP_STATUS_ID7, n, 7, &s, NULL), MDQ_HSES_E_SHORT);
    assert_int_equal(mdq_hses_parse_position(NULL, 84, 5, &p, NULL), MDQ_HSES_E_NULL);
    assert_int_equal(mdq_hses_parse_position(REP_POS_R1_ID5, 84, 5, NULL, NULL), MDQ_HSES_E_NULL);
}

static void test_reject_request_id(void **state)
{
    mdq_hses_position p;
    mdq_hses_reply r;
    (void)state;
    memset(&p, 0x5A, sizeof p);
    assert_int_equal(mdq_hses_parse_position(REP_POS_R1_ID5, sizeof REP_POS_R1_ID5, 6, &p, &r),
                     MDQ_HSES_E_REQUEST_ID);
    assert_int_equal(r.request_id, 5);                 /* reported for the counters */
    assert_int_equal(p.x_um, 0x5A5A5A5A);              /* no pose written */
    assert_int_equal(mdq_hses_parse_status(REP_STATUS_ID7, sizeof REP_STATUS_ID7, 0x87,
                                           &(mdq_hses_robot_status){0}, NULL),
                     MDQ_HSES_E_REQUEST_ID);
}

static void test_reject_status(void **state)
{
    mdq_hses_position p;
    mdq_hses_reply r;
    uint8_t b[84];
    (void)state;
    assert_int_equal(mdq_hses_parse_position(REP_ERROR_ID5, sizeof REP_ERROR_ID5, 5, &p, &r),
                     MDQ_HSES_E_STATUS);
    assert_int_equal(r.status, 0x1F);
    assert_int_equal(r.added_status_size, 1);
    assert_int_equal(r.added_status, 0xA001);
    /* a non-zero status with a full, plausible data part is still refused */
    memcpy(b, REP_POS_R1_ID5, sizeof b);
    b[25] = 0x28;
    assert_int_equal(mdq_hses_parse_position(b, sizeof b, 5, &p, &r), MDQ_HSES_E_STATUS);
    assert_int_equal(r.status, 0x28);
}

static void test_reject_service(void **state)
{
    mdq_hses_position p;
    uint8_t b[84];
    (void)state;
    memcpy(b, REP_POS_R1_ID5, sizeof b);
    b[24] = 0x8E;                                      /* answer to Get_Attribute_Single */
    assert_int_equal(mdq_hses_parse_position(b, sizeof b, 5, &p, NULL), MDQ_HSES_E_SERVICE);
    b[24] = 0x01;                                      /* no reply bit */
    assert_int_equal(mdq_hses_parse_position(b, sizeof b, 5, &p, NULL), MDQ_HSES_E_SERVICE);
}

static void test_reject_data_size(void **state)
{
    mdq_hses_position p;
    mdq_hses_robot_status s;
    uint8_t b[MDQ_HSES_MAX_PACKET + 8];
    (void)state;
    memset(b, 0, sizeof b);
    /* header says 52, packet carries 48: short */
    memcpy(b, REP_POS_R1_ID5, 84);
    assert_int_equal(mdq_hses_parse_position(b, 80, 5, &p, NULL), MDQ_HSES_E_SHORT);
    /* header says 48, packet carries 52: trailing bytes */
    b[6] = 48;
    assert_int_equal(mdq_hses_parse_position(b, 84, 5, &p, NULL), MDQ_HSES_E_DATA_SIZE);
    /* consistent framing, but a position must be 44..52 bytes in whole words */
    assert_int_equal(mdq_hses_parse_position(b, 80, 5, &p, NULL), MDQ_HSES_OK);
    b[6] = 40;
    assert_int_equal(mdq_hses_parse_position(b, 72, 5, &p, NULL), MDQ_HSES_E_DATA_SIZE);
    b[6] = 46;
    assert_int_equal(mdq_hses_parse_position(b, 78, 5, &p, NULL), MDQ_HSES_E_DATA_SIZE);
    b[6] = 56;
    assert_int_equal(mdq_hses_parse_position(b, 88, 5, &p, NULL), MDQ_HSES_E_DATA_SIZE);
    /* larger than the protocol allows */
    b[6] = 0xE0; b[7] = 0x01;                          /* 480 */
    assert_int_equal(mdq_hses_parse_position(b, 32 + 480, 5, &p, NULL), MDQ_HSES_E_DATA_SIZE);
    b[6] = 0xFF; b[7] = 0xFF;
    assert_int_equal(mdq_hses_parse_position(b, sizeof b, 5, &p, NULL), MDQ_HSES_E_DATA_SIZE);
    /* status must be exactly 8 bytes */
    memcpy(b, REP_STATUS_ID7, 40);
    b[6] = 12;
    assert_int_equal(mdq_hses_parse_status(b, 44, 7, &s, NULL), MDQ_HSES_E_DATA_SIZE);
    b[6] = 4;
    assert_int_equal(mdq_hses_parse_status(b, 36, 7, &s, NULL), MDQ_HSES_E_DATA_SIZE);
    /* a position reply given to the status parser (and back) */
    assert_int_equal(mdq_hses_parse_status(REP_POS_R1_ID5, 84, 5, &s, NULL), MDQ_HSES_E_DATA_SIZE);
    assert_int_equal(mdq_hses_parse_position(REP_STATUS_ID7, 40, 7, &p, NULL),
                     MDQ_HSES_E_DATA_SIZE);
}

static void test_reject_pulse(void **state)
{
    mdq_hses_position p;
    uint8_t b[84];
    (void)state;
    memcpy(b, REP_POS_R1_ID5, sizeof b);
    b[32] = 0;                                          /* data type 0: pulse counts */
    assert_int_equal(mdq_hses_parse_position(b, sizeof b, 5, &p, NULL), MDQ_HSES_E_PAYLOAD);
}

/* Single-byte corruption anywhere never crashes; bytes the parser checks are caught. */
static void test_corruption_never_crashes(void **state)
{
    uint8_t b[84];
    mdq_hses_position p;
    size_t i;
    int bit, ok = 0;
    (void)state;
    for (i = 0; i < sizeof b; ++i)
        for (bit = 0; bit < 8; ++bit) {
            mdq_hses_status st;
            memcpy(b, REP_POS_R1_ID5, sizeof b);
            b[i] ^= (uint8_t)(1u << bit);
            st = mdq_hses_parse_position(b, sizeof b, 5, &p, NULL);
            if (st == MDQ_HSES_OK) ++ok;
            if (i < 12 && i != 8) assert_int_not_equal(st, MDQ_HSES_OK);
            if (i == 24 || i == 25) assert_int_not_equal(st, MDQ_HSES_OK);
        }
    assert_true(ok > 0);   /* payload and reserved bytes are not checksummed by HSES */
}

static void test_parse_request_roundtrip(void **state)
{
    mdq_hses_request r;
    const uint8_t *d = NULL;
    uint16_t n = 1;
    (void)state;
    assert_int_equal(mdq_hses_parse_request(REQ_POS_R2_IDFF, 32, &r, &d, &n), MDQ_HSES_OK);
    assert_int_equal(r.request_id, 0xFF);
    assert_int_equal(r.command, 0x75);
    assert_int_equal(r.instance, 102);
    assert_int_equal(r.attribute, 0);
    assert_int_equal(r.service, 1);
    assert_int_equal(n, 0);
    assert_int_equal(mdq_hses_parse_request(REP_POS_R1_ID5, 84, &r, &d, &n), MDQ_HSES_E_HEADER);
    assert_int_equal(mdq_hses_parse_request(REQ_STATUS_ID0, 31, &r, &d, &n), MDQ_HSES_E_SHORT);
}

static void test_status_names(void **state)
{
    int i, j;
    (void)state;
    for (i = 0; i < MDQ_HSES_STATUS_COUNT; ++i) {
        assert_string_not_equal(mdq_hses_status_name((mdq_hses_status)i), "unknown");
        for (j = 0; j < i; ++j)
            assert_string_not_equal(mdq_hses_status_name((mdq_hses_status)i),
                                    mdq_hses_status_name((mdq_hses_status)j));
    }
    assert_string_equal(mdq_hses_status_name(MDQ_HSES_STATUS_COUNT), "unknown");
    assert_string_equal(mdq_hses_status_name(MDQ_HSES_OK), "ok");
}

/* ------------------------------------------------------ file control ---- */

static fake_files g_fake;
static uint8_t g_reply[MDQ_HSES_MAX_PACKET];
static size_t g_reply_len;
static long g_sent;

/* An in-process transport: a send is handled by the fake at once; recv returns its reply,
   or a timeout when the fake gave none. */
static int fake_send(void *ctx, const uint8_t *buf, size_t len)
{
    (void)ctx;
    g_sent++;
    g_reply_len = fake_files_handle(&g_fake, buf, len, g_reply);
    return 0;
}
static int fake_recv(void *ctx, uint8_t *buf, size_t cap, size_t *len)
{
    (void)ctx;
    if (g_reply_len == 0 || g_reply_len > cap) return 1;
    memcpy(buf, g_reply, g_reply_len);
    *len = g_reply_len;
    g_reply_len = 0;
    return 0;
}
static const mdq_hses_transport FAKE = { fake_send, fake_recv, NULL };

static void fake_reset(void)
{
    memset(&g_fake, 0, sizeof g_fake);
    g_reply_len = 0;
    g_sent = 0;
}

static void fill(uint8_t *b, size_t n)
{
    for (size_t i = 0; i < n; i++) b[i] = (uint8_t)('A' + (i * 7 + i / 479) % 26);
}

static void test_file_write_blocks(void **state)
{
    static uint8_t job[3 * MDQ_HSES_FILE_CHUNK + 10];
    mdq_hses_file_result res;
    (void)state;
    fill(job, sizeof job);
    fake_reset();
    /* 1447 bytes: the request, then blocks 1, 2, 3 of 479 and block 4 | LAST of 10 */
    assert_int_equal(mdq_hses_file_write(&FAKE, 7, "CALIB.JBI", job, sizeof job, &res),
                     MDQ_HSES_OK);
    assert_int_equal(res.blocks, 4);
    assert_int_equal(res.resent, 0);
    assert_int_equal(g_sent, 5);
    assert_int_equal(g_fake.nfiles, 1);
    assert_string_equal(g_fake.name[0], "CALIB.JBI");
    assert_int_equal(g_fake.size[0], sizeof job);
    assert_memory_equal(g_fake.data[0], job, sizeof job);
    /* exactly one chunk: one block, already the last */
    fake_reset();
    assert_int_equal(mdq_hses_file_write(&FAKE, 0, "A.JBI", job, MDQ_HSES_FILE_CHUNK, &res),
                     MDQ_HSES_OK);
    assert_int_equal(res.blocks, 1);
    assert_int_equal(g_fake.size[0], MDQ_HSES_FILE_CHUNK);
}

static void test_file_write_first_packet_bytes(void **state)
{
    /* The request as the header table and fs100.py's send_file give it: division 2,
       ACK 0, block 0, command 0, instance 0, attribute 0, service 0x15, data the name. */
    static const uint8_t want[32 + 5] = {
        0x59, 0x45, 0x52, 0x43, 0x20, 0x00, 0x05, 0x00, 0x03, 0x02, 0x00, 0x09,
        0x00, 0x00, 0x00, 0x00, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39, 0x39,
        0x00, 0x00, 0x00, 0x00, 0x00, 0x15, 0x00, 0x00, 'A', '.', 'J', 'B', 'I' };
    uint8_t job[3] = { 'N', 'O', 'P' };
    (void)state;
    fake_reset();
    g_fake.lose_in[0] = 1;       /* keep the first packet from the fake ... */
    g_fake.remote_off = 1;       /* ... and refuse the rest, so the test sees the first */
    uint8_t first[64];
    size_t n = 0;
    mdq_hses_frame f;
    memset(&f, 0, sizeof f);
    f.division = MDQ_HSES_DIV_FILE;
    f.request_id = 9;
    f.sub[5] = MDQ_HSES_SVC_FILE_WRITE;
    assert_int_equal(mdq_hses_encode_frame(&f, (const uint8_t *)"A.JBI", 5, first, sizeof first,
                                           &n), MDQ_HSES_OK);
    assert_int_equal(n, sizeof want);
    assert_memory_equal(first, want, sizeof want);
    mdq_hses_file_result res;
    assert_int_equal(mdq_hses_file_write(&FAKE, 9, "A.JBI", job, 3, &res), MDQ_HSES_E_STATUS);
    assert_int_equal(res.added_status, MDQ_HSES_ERR_REMOTE_OFF);
    assert_int_equal(res.resent, 1); /* the first was lost, the second refused */
}

static void test_file_write_lost_packets(void **state)
{
    static uint8_t job[5 * MDQ_HSES_FILE_CHUNK];
    mdq_hses_file_result res;
    (void)state;
    fill(job, sizeof job);
    fake_reset();
    g_fake.lose_in[0] = 3;   /* block 2 lost on the way in */
    g_fake.lose_out[0] = 5;  /* block 3 stored, its acknowledgement lost */
    g_fake.lose_out[1] = 6;  /* ... and lost again */
    assert_int_equal(mdq_hses_file_write(&FAKE, 1, "LOST.JBI", job, sizeof job, &res),
                     MDQ_HSES_OK);
    assert_int_equal(res.blocks, 5);
    assert_int_equal(res.resent, 3);
    assert_int_equal(g_fake.duplicates, 2); /* block 3 came three times, stored once */
    assert_int_equal(g_fake.size[0], sizeof job);
    assert_memory_equal(g_fake.data[0], job, sizeof job);
    /* a controller that never answers: MDQ_HSES_FILE_RETRIES sends again, then a timeout */
    fake_reset();
    for (int i = 0; i < 8; i++) g_fake.lose_in[i] = i + 1;
    assert_int_equal(mdq_hses_file_write(&FAKE, 1, "LOST.JBI", job, 10, &res),
                     MDQ_HSES_E_TIMEOUT);
    assert_int_equal(g_sent, MDQ_HSES_FILE_RETRIES + 1);
    assert_int_equal(g_fake.nfiles, 0);
}

static void test_file_refusals(void **state)
{
    uint8_t job[100];
    mdq_hses_file_result res;
    (void)state;
    fill(job, sizeof job);
    fake_reset();
    assert_int_equal(mdq_hses_file_write(&FAKE, 1, "X.JBI", job, sizeof job, &res), MDQ_HSES_OK);
    /* the file exists: the controller will not overwrite it (delete first) */
    assert_int_equal(mdq_hses_file_write(&FAKE, 2, "X.JBI", job, 50, &res), MDQ_HSES_E_STATUS);
    assert_int_equal(res.added_status, MDQ_HSES_ERR_NO_OVERWRITE);
    assert_string_equal(mdq_hses_file_error_text(res.added_status),
                        "cannot overwrite the target file");
    assert_int_equal(g_fake.size[0], sizeof job); /* untouched */
    assert_int_equal(mdq_hses_file_delete(&FAKE, 3, "X.JBI", &res), MDQ_HSES_OK);
    assert_int_equal(g_fake.nfiles, 0);
    assert_int_equal(mdq_hses_file_delete(&FAKE, 4, "X.JBI", &res), MDQ_HSES_E_STATUS);
    assert_int_equal(res.added_status, MDQ_HSES_ERR_NOT_FOUND);
    /* remote mode off */
    g_fake.remote_off = 1;
    assert_int_equal(mdq_hses_file_write(&FAKE, 5, "X.JBI", job, 50, &res), MDQ_HSES_E_STATUS);
    assert_int_equal(res.added_status, MDQ_HSES_ERR_REMOTE_OFF);
    /* refused before anything is sent */
    g_sent = 0;
    assert_int_equal(mdq_hses_file_write(&FAKE, 6, "X.JBI", job, 0, &res), MDQ_HSES_E_RANGE);
    assert_int_equal(mdq_hses_file_write(&FAKE, 6, "X.JBI", job, MDQ_HSES_MAX_JOB_BYTES + 1u,
                                         &res), MDQ_HSES_E_RANGE);
    assert_int_equal(mdq_hses_file_write(&FAKE, 6, "", job, 5, &res), MDQ_HSES_E_RANGE);
    assert_int_equal(mdq_hses_file_write(&FAKE, 6, "../A.JBI", job, 5, &res), MDQ_HSES_E_RANGE);
    assert_int_equal(mdq_hses_file_write(&FAKE, 6, "A NAME.JBI", job, 5, &res),
                     MDQ_HSES_E_RANGE);
    assert_int_equal(mdq_hses_file_write(&FAKE, 6,
                                         "A_NAME_OF_MORE_THAN_THIRTY_TWO_BYTES.JBI", job, 5,
                                         &res), MDQ_HSES_E_RANGE);
    assert_int_equal(mdq_hses_file_write(NULL, 6, "A.JBI", job, 5, &res), MDQ_HSES_E_NULL);
    assert_int_equal(g_sent, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_encode_position_read),
        cmocka_unit_test(test_encode_status_read),
        cmocka_unit_test(test_encode_rejects),
        cmocka_unit_test(test_parse_position_r1),
        cmocka_unit_test(test_parse_position_r2_extremes),
        cmocka_unit_test(test_encode_reply_matches),
        cmocka_unit_test(test_parse_position_44_bytes),
        cmocka_unit_test(test_parse_status),
        cmocka_unit_test(test_reject_magic_and_header),
        cmocka_unit_test(test_reject_short),
        cmocka_unit_test(test_reject_request_id),
        cmocka_unit_test(test_reject_status),
        cmocka_unit_test(test_reject_service),
        cmocka_unit_test(test_reject_data_size),
        cmocka_unit_test(test_reject_pulse),
        cmocka_unit_test(test_corruption_never_crashes),
        cmocka_unit_test(test_parse_request_roundtrip),
        cmocka_unit_test(test_status_names),
        cmocka_unit_test(test_file_write_blocks),
        cmocka_unit_test(test_file_write_first_packet_bytes),
        cmocka_unit_test(test_file_write_lost_packets),
        cmocka_unit_test(test_file_refusals),
    };
    return cmocka_run_group_tests_name("hses", tests, NULL, NULL);
}
