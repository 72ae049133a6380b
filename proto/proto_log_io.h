/* Streaming candump log reader and writer on stdio (host only: legproto_host).
 * The reader uses constant memory whatever the log's length or line lengths: it reads in
 * fixed blocks and refuses a line longer than PROTO_LOG_LINE_MAX without keeping it. */
#ifndef PROTO_LOG_IO_H
#define PROTO_LOG_IO_H

#include <stdint.h>
#include <stdio.h>

#include "proto_log.h"

#define PROTO_LOG_IO_BLOCK     262144u
#define PROTO_LOG_IO_PIPE_READ 65536u

/* What the reader does with a bad line. */
typedef enum proto_log_policy {
    PROTO_LOG_STOP = 0, /* return an error at the first bad line */
    PROTO_LOG_SKIP_BAD  /* count it, keep its description in err_*, go on */
} proto_log_policy_t;

typedef struct proto_log_reader {
    FILE *fp;
    const char *name; /* file name used in messages ("-" for stdin) */
    proto_log_policy_t policy;
    uint64_t line_no; /* lines consumed so far */
    uint64_t frames;  /* frames returned */
    uint64_t skipped; /* blank and DROPCOUNT lines */
    uint64_t bad;     /* refused lines */
    int io_error;     /* a read error happened */
    int stopped;      /* STOP policy: a bad line ended the reading */
    /* the last refused line (the stopping one with STOP) */
    proto_log_status_t err_status;
    uint64_t err_line;
    size_t err_col;
    char err_text[160]; /* "file:line:col: reason" */
    /* optional, called for every refused line (SKIP_BAD and STOP) with err_* describing it */
    void (*on_bad)(void *ctx, const struct proto_log_reader *r);
    void *on_bad_ctx;
    /* private */
    size_t pos, fill;
    int eof;
    int overlong; /* discarding the rest of a line longer than PROTO_LOG_LINE_MAX */
    /* a regular file: read a whole block at a time, and ahead of the fast path. A pipe or a
     * terminal is read PROTO_LOG_IO_PIPE_READ bytes at a time and only when no whole line is
     * left: a read there waits until it has all it asks for, and the lines at hand must not
     * wait with it (a live log, a monitor stopped by a signal). */
    int regular;
    char block[PROTO_LOG_IO_BLOCK];
} proto_log_reader_t;

/* Prepares r to read fp; name is kept by pointer for messages. */
void proto_log_reader_init(proto_log_reader_t *r, FILE *fp, const char *name,
                           proto_log_policy_t policy);
/* Reads the next frame: 1 and *out filled; 0 at the end of the log; -1 on a bad line with
 * the STOP policy or on a read error (r->err_text says which, r->io_error for I/O). After 0
 * or -1 the contents of *out are unspecified. */
int proto_log_read(proto_log_reader_t *r, proto_log_frame_t *out);

/* Writes one frame as a candump line; 0 on success, -1 when f is invalid or writing fails. */
int proto_log_write(FILE *fp, const proto_log_frame_t *f);

#endif
