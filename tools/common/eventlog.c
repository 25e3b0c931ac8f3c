/* eventlog.c - LCM events sorted into one log (contract: eventlog.h). */
#include "eventlog.h"

#include <stdlib.h>
#include <string.h>

#include <lcm/eventlog.h>

int mdq_evlist_add(mdq_evlist *l, int64_t t, const char *channel, void *data, int len)
{
    if (l->n == l->cap) {
        size_t nc = l->cap ? 2 * l->cap : 4096;
        mdq_event *ne = realloc(l->ev, nc * sizeof *ne);
        if (!ne) return -1;
        l->ev = ne;
        l->cap = nc;
    }
    l->ev[l->n].t = t;
    l->ev[l->n].seq = l->n;
    l->ev[l->n].channel = channel;
    l->ev[l->n].data = data;
    l->ev[l->n].len = len;
    l->n++;
    return 0;
}

static int cmp_event(const void *a, const void *b)
{
    const mdq_event *x = a, *y = b;
    if (x->t != y->t) return x->t < y->t ? -1 : 1;
    return (x->seq > y->seq) - (x->seq < y->seq);
}

int mdq_evlist_write(mdq_evlist *l, const char *path)
{
    if (l->n) qsort(l->ev, l->n, sizeof *l->ev, cmp_event);
    lcm_eventlog_t *log = lcm_eventlog_create(path, "w");
    if (!log) {
        mdq_evlist_free(l);
        return -1;
    }
    int rc = 0;
    for (size_t i = 0; i < l->n && rc == 0; i++) {
        lcm_eventlog_event_t w;
        memset(&w, 0, sizeof w);
        w.timestamp = l->ev[i].t;
        w.channellen = (int32_t)strlen(l->ev[i].channel);
        w.channel = (char *)l->ev[i].channel;
        w.datalen = l->ev[i].len;
        w.data = l->ev[i].data;
        if (lcm_eventlog_write_event(log, &w) != 0) rc = -2;
    }
    lcm_eventlog_destroy(log);
    mdq_evlist_free(l);
    return rc;
}

void mdq_evlist_free(mdq_evlist *l)
{
    for (size_t i = 0; i < l->n; i++) free(l->ev[i].data);
    free(l->ev);
    l->ev = NULL;
    l->n = l->cap = 0;
}
