/* test_security.c - the security model's rules in code (docs/security.md): URLs stay on
 * this host, a per-channel rate limit, bounded strings and counts, the journal's mode and
 * no symlinks. */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <mdq_fs100_pose_t.h>
#include <mdq_target_pose_t.h>

#include "daemon.h"

static void url_this_host_only(void **state)
{
    (void)state;
    char err[512];
    const char *ok[] = {"", "udpm://239.255.76.67:7667?ttl=0", "udpm://239.255.76.67:7667",
                        "udpm://239.255.76.67:7667?recv_buf_size=100000&ttl=0", "memq://",
                        "file:///tmp/x.lcmlog?speed=0", "tcpq://127.0.0.1:7700",
                        "tcpq://localhost:7700", MDQD_DEFAULT_URL};
    for (size_t i = 0; i < sizeof ok / sizeof *ok; i++)
        assert_int_equal(mdqd_check_url(ok[i], 0, err, sizeof err), 0);
    assert_int_equal(mdqd_check_url(NULL, 0, err, sizeof err), 0);
    const char *bad[] = {"udpm://239.255.76.67:7667?ttl=1", "udpm://239.255.76.67:7667?ttl=255",
                         "udpm://239.255.76.67:7667?recv_buf_size=1&ttl=3",
                         "tcpq://10.0.0.5:7700", "tcpq://example.com:7700"};
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        err[0] = 0;
        assert_int_equal(mdqd_check_url(bad[i], 0, err, sizeof err), -1);
        assert_non_null(strstr(err, "--allow-ttl"));
        assert_null(strchr(err, '\n'));
        assert_int_equal(mdqd_check_url(bad[i], 1, err, sizeof err), 0); /* warned */
    }
    const char *malformed[] = {"udpm://239.255.76.67:7667?ttl=", "udpm://239.255.76.67:7667?ttl=1x",
                               "udpm://239.255.76.67:7667?ttl=-1", "udpm://239.255.76.67:7667?ttl=256"};
    for (size_t i = 0; i < sizeof malformed / sizeof *malformed; i++) {
        assert_int_equal(mdqd_check_url(malformed[i], 0, err, sizeof err), -1);
        assert_int_equal(mdqd_check_url(malformed[i], 1, err, sizeof err), -1);
    }
}

static void rate_limit_bucket(void **state)
{
    (void)state;
    static mdqd d;
    memset(&d, 0, sizeof d);
    d.in.core = &d.core; /* what mdqd_init wires */
    mdqd_config_default(&d.core.cfg);
    assert_true(d.core.cfg.max_rate_hz == 2000);
    d.core.cfg.max_rate_hz = 10;
    int64_t t = 1000000000;
    for (int i = 0; i < 10; i++) assert_int_equal(mdqd_rate_take(&d.in, 0, t), 0);
    assert_int_equal(mdqd_rate_take(&d.in, 0, t), -1);     /* burst of 1 s used up */
    assert_int_equal(mdqd_rate_take(&d.in, 1, t), 0);      /* channels are independent */
    assert_int_equal(mdqd_rate_take(&d.in, 0, t + 50000000), -1);
    assert_int_equal(mdqd_rate_take(&d.in, 0, t + 100000000), 0); /* 0.1 s: one more */
    assert_int_equal(mdqd_rate_take(&d.in, 0, t + 100000000), -1);
    d.core.cfg.max_rate_hz = 0; /* off */
    for (int i = 0; i < 100; i++) assert_int_equal(mdqd_rate_take(&d.in, 0, t), 0);
}

/* A flood on FS100_POSE through LCM: counted as "rate" and dropped before decoding. */
static void rate_limit_flood(void **state)
{
    (void)state;
    lcm_t *lcm = lcm_create("memq://");
    mdqd *d = calloc(1, sizeof *d);
    mdqd_config c;
    mdqd_config_default(&c);
    /* a low limit, so the flood outruns it even under valgrind on a loaded machine (6000
       messages would have to take 60 s to stay under 100 Hz) */
    c.max_rate_hz = 100;
    char err[256];
    assert_int_equal(mdqd_config_add_camera(&c, "ca_1:1:eye-to-hand", err, sizeof err), 0);
    assert_int_equal(mdqd_init(d, &c, lcm, err, sizeof err), 0);
    d->core.quiet = 1;
    assert_int_equal(mdqd_subscribe(d, lcm), 0);
    mdq_fs100_pose_t m;
    memset(&m, 0, sizeof m);
    m.group = 1;
    m.frame = 16;
    m.running = -1;
    int64_t t0 = mdqd_mono_ns();
    for (int i = 0; i < 6000; i++) {
        m.utime = 1700000000000000LL + i * 10;
        mdq_fs100_pose_t_publish(lcm, "FS100_POSE", &m);
        while (lcm_handle_timeout(lcm, 0) > 0) {
        }
    }
    double secs = (double)(mdqd_mono_ns() - t0) * 1e-9;
    assert_int_equal(d->core.received, 6000);
    int64_t passed = d->core.received - d->core.reasons[MDQD_R_RATE];
    assert_true(d->core.reasons[MDQD_R_RATE] > 0);
    assert_true(passed <= 100 + (int64_t)(secs * 100) + 1);   /* burst of 1 s, then 100 Hz */
    assert_string_equal(mdqd_reason_name(MDQD_R_RATE), "rate");
    mdqd_fini(d);
    free(d);
    lcm_destroy(lcm);
}

/* Strings longer than MDQD_STRING_MAX and oversized messages never reach a decoder. */
static void bounded_strings(void **state)
{
    (void)state;
    static char name[4096];
    memset(name, 'a', sizeof name - 1);
    mdq_target_pose_t tp = {1700000000000000LL, name, {0, 0, 500}, {1, 0, 0, 0}, 0.1};
    static unsigned char buf[8192];
    int n = mdq_target_pose_t_encode(buf, 0, sizeof buf, &tp);
    assert_true(n > 4000);
    assert_int_equal(mdqd_wire_target_pose(buf, n), -1);
    name[MDQD_STRING_MAX - 1] = 0; /* 255 chars + NUL: the longest accepted */
    n = mdq_target_pose_t_encode(buf, 0, sizeof buf, &tp);
    assert_int_equal(mdqd_wire_target_pose(buf, n), 0);
    name[MDQD_STRING_MAX - 1] = 'a';
    name[MDQD_STRING_MAX] = 0;
    n = mdq_target_pose_t_encode(buf, 0, sizeof buf, &tp);
    assert_int_equal(mdqd_wire_target_pose(buf, n), -1);
}

/* The journal is created 0600, an existing one is made 0600, a symlink is refused. */
static void journal_mode_and_symlink(void **state)
{
    (void)state;
    char dir[] = "/tmp/mdq_security_XXXXXX", path[600], err[1024];
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/mdqd-journal.lcmlog", dir);
    mdqd_config c;
    mdqd_config_default(&c);
    assert_int_equal(mdqd_config_add_camera(&c, "ca_1:1:eye-to-hand", err, sizeof err), 0);
    mdqd *d = calloc(1, sizeof *d);
    assert_int_equal(mdqd_init(d, &c, NULL, err, sizeof err), 0);
    d->core.quiet = 1;
    mode_t old = umask(0);
    assert_int_equal(mdqd_resume(d, dir, err, sizeof err), 0);
    umask(old);
    struct stat st;
    assert_int_equal(stat(path, &st), 0);
    assert_int_equal(st.st_mode & 0777, 0600);
    mdqd_journal_close(&d->journal);
    assert_int_equal(chmod(path, 0644), 0);
    assert_int_equal(mdqd_resume(d, dir, err, sizeof err), 0);
    assert_int_equal(stat(path, &st), 0);
    assert_int_equal(st.st_mode & 0777, 0600);
    mdqd_journal_close(&d->journal);
    unlink(path);
    char target[600];
    snprintf(target, sizeof target, "%s/elsewhere", dir);
    FILE *f = fopen(target, "w");
    fclose(f);
    assert_int_equal(symlink(target, path), 0);
    err[0] = 0;
    assert_int_equal(mdqd_resume(d, dir, err, sizeof err), -1);
    assert_true(err[0] != 0 && strchr(err, '\n') == NULL);
    assert_int_equal(stat(target, &st), 0);
    assert_int_equal(st.st_size, 0); /* the symlink's target untouched */
    mdqd_fini(d);
    free(d);
    unlink(path);
    unlink(target);
    rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(url_this_host_only),
        cmocka_unit_test(rate_limit_bucket),
        cmocka_unit_test(rate_limit_flood),
        cmocka_unit_test(bounded_strings),
        cmocka_unit_test(journal_mode_and_symlink),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
