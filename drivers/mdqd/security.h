/* security.h - URL checks (core layer, security.c; docs/security.md). */
#ifndef MDQD_SECURITY_H
#define MDQD_SECURITY_H

#include <stddef.h>

/* LCM has no authentication: an input or publish URL that
   reaches beyond this host (udpm with ttl > 0, tcpq to a non-loopback host) is refused
   unless allow_network (--allow-ttl), and then warned about on stderr. NULL / "" is the
   default, MDQD_DEFAULT_URL. 0 ok, -1 with a one-line reason in err. */
#define MDQD_DEFAULT_URL "udpm://239.255.76.67:7667?ttl=0"
int mdqd_check_url(const char *url, int allow_network, char *err, size_t errlen);

#endif /* MDQD_SECURITY_H */
