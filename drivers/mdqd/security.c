/* security.c - the URL rule of the security model (security.h, docs/security.md).
 *
 * LCM has no authentication: whoever can send to the daemon's group can feed it poses. The
 * daemon therefore only listens and publishes on this host unless told otherwise: udpm
 * with ttl=0 (LCM's default ttl when the URL names none) and tcpq to the loopback only.
 */
#include "core.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

/* Value of option `key` in the URL's "?a=b&c=d" query (into out), 1 found, 0 not. */
static int query_value(const char *url, const char *key, char *out, size_t n)
{
    const char *q = strchr(url, '?');
    size_t kl = strlen(key);
    while (q) {
        q++;
        const char *end = strchr(q, '&');
        size_t len = end ? (size_t)(end - q) : strlen(q);
        if (len > kl && strncmp(q, key, kl) == 0 && q[kl] == '=') {
            size_t vl = len - kl - 1;
            if (vl >= n) vl = n - 1;
            memcpy(out, q + kl + 1, vl);
            out[vl] = 0;
            return 1;
        }
        q = end;
    }
    return 0;
}

int mdqd_check_url(const char *url, int allow_network, char *err, size_t errlen)
{
    if (!url || !*url) return 0; /* MDQD_DEFAULT_URL: ttl=0 */
    const char *why = NULL;
    char v[32];
    if (strncmp(url, "udpm://", 7) == 0) {
        if (query_value(url, "ttl", v, sizeof v)) {
            char *end;
            errno = 0;
            long ttl = strtol(v, &end, 10);
            if (!v[0] || *end || errno || ttl < 0 || ttl > 255) {
                snprintf(err, errlen, "%s: ttl must be an integer 0..255", url);
                return -1;
            }
            if (ttl > 0) why = "udpm with ttl > 0 leaves this host";
        }
    } else if (strncmp(url, "tcpq://", 7) == 0) {
        const char *h = url + 7;
        if (strncmp(h, "127.", 4) != 0 && strncmp(h, "localhost", 9) != 0 &&
            strncmp(h, "[::1]", 5) != 0)
            why = "tcpq to a host other than the loopback";
    }
    if (!why) return 0;
    if (!allow_network) {
        snprintf(err, errlen,
                 "%s: %s and LCM has no authentication; use ttl=0 or pass --allow-ttl "
                 "(docs/security.md)",
                 url, why);
        return -1;
    }
    fprintf(stderr,
            "mdqd: WARNING: %s: %s; LCM has no authentication, anyone on that network "
            "can feed this daemon (--allow-ttl)\n",
            url, why);
    return 0;
}
