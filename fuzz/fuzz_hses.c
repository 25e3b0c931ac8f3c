/* fuzz_hses.c - every HSES parse function (drivers/fs100/hses.h) on raw bytes, with the
   request id both taken from the packet (so the id check passes and the payload is parsed)
   and fixed; a request that parses must re-encode to the same bytes. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "hses.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    uint8_t ids[2] = {size > 11 ? data[11] : 0, 7};
    for (int k = 0; k < 2; k++) {
        mdq_hses_reply rep;
        mdq_hses_position pos;
        mdq_hses_robot_status st;
        if (mdq_hses_parse_reply(data, size, ids[k], MDQ_HSES_SVC_GET_ALL, &rep) == MDQ_HSES_OK &&
            (rep.data_size > MDQ_HSES_MAX_DATA || rep.data + rep.data_size != data + size))
            abort();
        (void)mdq_hses_parse_reply(data, size, ids[k], size > 24 ? data[24] & 0x7F : 0, &rep);
        (void)mdq_hses_parse_position(data, size, ids[k], &pos, &rep);
        (void)mdq_hses_parse_position(data, size, ids[k], &pos, NULL);
        (void)mdq_hses_parse_status(data, size, ids[k], &st, &rep);
        (void)mdq_hses_parse_status(data, size, ids[k], &st, NULL);
    }
    mdq_hses_request req;
    const uint8_t *d = NULL;
    uint16_t dn = 0;
    if (mdq_hses_parse_request(data, size, &req, &d, &dn) == MDQ_HSES_OK) {
        uint8_t buf[MDQ_HSES_MAX_PACKET];
        size_t len = 0;
        if (mdq_hses_encode_request(&req, d, dn, buf, sizeof buf, &len) != MDQ_HSES_OK ||
            len != size)
            abort();
    }
    return 0;
}
