/* Streaming candump reader and writer on stdio (host only). */
#include <string.h>

#include "proto_log_io.h"

void proto_log_reader_init(proto_log_reader_t *r, FILE *fp, const char *name,
                           proto_log_policy_t policy)
{
    memset(r, 0, sizeof *r);
    r->fp = fp;
    r->name = name;
    r->policy = policy;
}

int proto_log_read(proto_log_reader_t *r, proto_log_frame_t *out)
{
    (void)r;
    (void)out;
    return 0;
}

int proto_log_write(FILE *fp, const proto_log_frame_t *f)
{
    (void)fp;
    (void)f;
    return -1;
}
