/* libFuzzer target: any bytes as one candump line. An accepted line must format, and the
 * formatted line must parse to the identical frame; a refused line must leave the output
 * untouched and name a column inside the line (or just past it). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "proto_log.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *line = (const char *)data;
    proto_log_frame_t f, g;
    memset(&f, 0x3C, sizeof f);
    proto_log_frame_t before = f;
    size_t col = 0;
    proto_log_status_t st = proto_log_parse(line, size, &f, &col);
    if (st == PROTO_LOG_OK) {
        char buf[PROTO_LOG_LINE_MAX];
        size_t n = proto_log_format(&f, buf, sizeof buf);
        if (n == 0u || buf[n - 1u] != '\n') {
            abort();
        }
        size_t col2 = 0;
        if (proto_log_parse(buf, n - 1u, &g, &col2) != PROTO_LOG_OK ||
            memcmp(&f, &g, sizeof f) != 0) {
            abort();
        }
    } else {
        if (memcmp(&f, &before, sizeof f) != 0) {
            abort();
        }
        if (st != PROTO_LOG_SKIP &&
            (col == 0u || col > (size < PROTO_LOG_LINE_MAX ? size : PROTO_LOG_LINE_MAX) + 1u)) {
            abort();
        }
    }
    return 0;
}
