/* candump log line parser and formatter (freestanding). */
#include <string.h>

#include "proto_log.h"

const char *proto_log_status_text(proto_log_status_t st)
{
    (void)st;
    return "not implemented";
}

proto_log_status_t proto_log_parse(const char *line, size_t len, proto_log_frame_t *out,
                                   size_t *col)
{
    (void)line;
    (void)len;
    (void)out;
    if (col != NULL) {
        *col = 1;
    }
    return PROTO_LOG_E_CHAR;
}

size_t proto_log_format(const proto_log_frame_t *f, char *buf, size_t size)
{
    (void)f;
    (void)buf;
    (void)size;
    return 0;
}

void proto_log_from_frame(const proto_frame_t *f, uint64_t ts_sec, uint32_t ts_nsec,
                          const char *iface, proto_log_frame_t *out)
{
    (void)f;
    (void)ts_sec;
    (void)ts_nsec;
    (void)iface;
    memset(out, 0, sizeof *out);
}

bool proto_log_to_frame(const proto_log_frame_t *l, proto_frame_t *out)
{
    (void)l;
    (void)out;
    return false;
}
