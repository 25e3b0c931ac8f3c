/* wire.c - structural checks of raw LCM buffers before the lcm-gen decode.
 *
 * lcm-gen's C decoder (LCM 1.3.1) trusts two things it reads: a string's length (it
 * mallocs it, and does not check the bytes end in NUL) and an array count (it mallocs
 * count * size before looking at the buffer). These checks walk the layout of each of our
 * types (big-endian, as lcm-gen writes it) and refuse any buffer whose strings are not
 * 1..MDQD_STRING_MAX bytes ending in their only NUL, whose counts exceed the bounds, or
 * whose size is not exactly what the fields add up to. Values are NOT interpreted here;
 * the generated decode does that (and checks the fingerprint).
 */
#include "core.h"

#include <string.h>

typedef struct {
    const unsigned char *b;
    int len, pos, bad;
} cursor;

static void skip(cursor *c, int n)
{
    if (c->bad || n < 0 || n > c->len - c->pos) c->bad = 1;
    else c->pos += n;
}

static int32_t rd32(cursor *c)
{
    if (c->bad || c->len - c->pos < 4) {
        c->bad = 1;
        return 0;
    }
    const unsigned char *p = c->b + c->pos;
    uint32_t v = ((uint32_t)p[0] << 24) | ((uint32_t)p[1] << 16) | ((uint32_t)p[2] << 8) | p[3];
    c->pos += 4;
    return (int32_t)v;
}

static void str(cursor *c)
{
    int32_t n = rd32(c);
    if (c->bad || n < 1 || n > MDQD_STRING_MAX || n > c->len - c->pos) {
        c->bad = 1;
        return;
    }
    const unsigned char *s = c->b + c->pos;
    if (s[n - 1] != 0 || memchr(s, 0, (size_t)n - 1) != NULL) c->bad = 1;
    c->pos += n;
}

static int done(const cursor *c)
{
    return (!c->bad && c->pos == c->len) ? 0 : -1;
}

static cursor start(const void *buf, int len)
{
    cursor c = {(const unsigned char *)buf, len, 0, buf == NULL || len < 8};
    skip(&c, 8); /* fingerprint: checked by the generated decode */
    return c;
}

int mdqd_wire_fs100_pose(const void *buf, int len)
{
    cursor c = start(buf, len);
    skip(&c,
         8 + 2 + 4 * 10 + 1); /* utime group frame form tool user_frame x y z rx ry rz running */
    return done(&c);
}

int mdqd_wire_tag_detections(const void *buf, int len, int max_detections)
{
    cursor c = start(buf, len);
    skip(&c, 8);
    str(&c);
    str(&c);
    int32_t n = rd32(&c);
    if (n < 0 || n > max_detections) return -1;
    skip(&c, n * (4 + 4 + 4 + 8 * 8 + 2 * 8));
    return done(&c);
}

int mdqd_wire_target_pose(const void *buf, int len)
{
    cursor c = start(buf, len);
    skip(&c, 8);
    str(&c);
    skip(&c, 3 * 8 + 4 * 8 + 8);
    return done(&c);
}

int mdqd_wire_calibration(const void *buf, int len)
{
    cursor c = start(buf, len);
    skip(&c, 8);
    str(&c);
    skip(&c, 2);
    str(&c);
    str(&c);
    skip(&c, 4 + 8 * 8 + 4 * 8);
    return done(&c);
}

int mdqd_wire_sample(const void *buf, int len)
{
    cursor c = start(buf, len);
    skip(&c, 8 + 8);
    str(&c);
    skip(&c, 2);
    str(&c);
    skip(&c, 8 * 8 + 8 * 8 + 4);
    return done(&c);
}

int mdqd_wire_guidance(const void *buf, int len)
{
    cursor c = start(buf, len);
    skip(&c, 8);                     /* utime */
    str(&c);                         /* camera */
    skip(&c, 2);                     /* group */
    str(&c);                         /* setup */
    skip(&c, 4 + 8 + 8 + 1 + 8 + 8); /* samples, sigma_*, noise_estimated, noise_* */
    str(&c);                         /* next_source */
    skip(&c, 3 * 8 + 8 + 8 * 8 + 8 + 8 + 4 + 4 + 4); /* axis, angle, next dq, next sigmas, plan_* */
    return done(&c);
}

int mdqd_wire_sample_corners(const void *buf, int len, int max_tags)
{
    cursor c = start(buf, len);
    skip(&c, 8); /* utime */
    str(&c);     /* camera */
    skip(&c, 2); /* group */
    str(&c);     /* setup */
    skip(&c, 4); /* images */
    int32_t n = rd32(&c);
    if (n < 0 || n > max_tags) return -1;
    skip(&c, n * (4 + 8 * 8)); /* tag_id, corners_px */
    return done(&c);
}

int mdqd_wire_target_pose_cov(const void *buf, int len)
{
    cursor c = start(buf, len);
    skip(&c, 8);                          /* utime */
    str(&c);                              /* camera */
    skip(&c, 3 * 8 + 4 * 8 + 21 * 8 + 8); /* position_mm, orientation, cov, sigma_px */
    return done(&c);
}

int mdqd_wire_sample_cov(const void *buf, int len)
{
    cursor c = start(buf, len);
    skip(&c, 8);                  /* utime */
    str(&c);                      /* camera */
    skip(&c, 2 + 21 * 8 + 8 + 4); /* group, cov, sigma_px, images */
    return done(&c);
}

int mdqd_wire_calibration_axis(const void *buf, int len)
{
    cursor c = start(buf, len);
    skip(&c, 8);                         /* utime */
    str(&c);                             /* camera */
    skip(&c, 2);                         /* group */
    str(&c);                             /* setup */
    skip(&c, 1 + 1 + 3 * 8 + 8 + 3 * 8); /* dof, solved, rotation_axis, its sigma, tool_axis */
    str(&c);                             /* unobservable */
    str(&c);                             /* fixed_by */
    str(&c);                             /* fixed_component */
    skip(&c, 6 * 8);                     /* fixed_value_mm .. touch_disagreement_sigma_mm */
    return done(&c);
}

int mdqd_wire_drift(const void *buf, int len)
{
    cursor c = start(buf, len);
    skip(&c, 8);             /* utime */
    str(&c);                 /* camera */
    skip(&c, 2);             /* group */
    str(&c);                 /* state */
    str(&c);                 /* reference */
    skip(&c, 3 * 8 + 4 * 8); /* samples, change / detected sample, the four doubles */
    return done(&c);
}
