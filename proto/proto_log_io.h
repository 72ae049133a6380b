/* Streaming candump log reader and writer on stdio (host only: legproto_host).
 * The reader uses constant memory whatever the log's length or line lengths: it reads in
 * fixed blocks and refuses a line longer than PROTO_LOG_LINE_MAX without keeping it. */
#ifndef PROTO_LOG_IO_H
#define PROTO_LOG_IO_H

#include <stdint.h>
#include <stdio.h>

#include "proto_log.h"

#define PROTO_LOG_IO_BLOCK 65536u

/* What the reader does with a bad line. */
typedef enum proto_log_policy {
    PROTO_LOG_STOP = 0, /* return an error at the first bad line */
    PROTO_LOG_SKIP_BAD  /* count it, remember the first error, go on */
} proto_log_policy_t;

typedef struct proto_log_reader {
    FILE *fp;
    const char *name; /* file name used in messages ("-" for stdin) */
    proto_log_policy_t policy;
    uint64_t line_no; /* lines consumed so far */
    uint64_t frames;  /* frames returned */
    uint64_t skipped; /* blank and DROPCOUNT lines */
    uint64_t bad;     /* refused lines */
    int io_error;     /* errno-like flag: a read error happened */
    /* the first (SKIP_BAD) or the stopping (STOP) error */
    proto_log_status_t err_status;
    uint64_t err_line;
    size_t err_col;
    char err_text[160]; /* "file:line:col: reason" */
    /* private */
    size_t pos, fill;
    int eof;
    char block[PROTO_LOG_IO_BLOCK];
    char line[PROTO_LOG_LINE_MAX + 1];
} proto_log_reader_t;

/* Prepares r to read fp; name is kept by pointer for messages. */
void proto_log_reader_init(proto_log_reader_t *r, FILE *fp, const char *name,
                           proto_log_policy_t policy);
/* Reads the next frame: 1 and *out filled; 0 at the end of the log; -1 on a bad line with
 * the STOP policy or on a read error (r->err_text says which, r->io_error for I/O). */
int proto_log_read(proto_log_reader_t *r, proto_log_frame_t *out);

/* Writes one frame as a candump line; 0 on success, -1 when f is invalid or writing fails. */
int proto_log_write(FILE *fp, const proto_log_frame_t *f);

#endif
