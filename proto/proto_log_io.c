/* Streaming candump reader and writer on stdio (host only). The reader parses lines in place
 * in one fixed block, so memory stays constant whatever the log or its lines look like. */
#include <inttypes.h>
#include <string.h>
#include <sys/stat.h>

#include "proto_log_fast.h"
#include "proto_log_io.h"

void proto_log_reader_init(proto_log_reader_t *r, FILE *fp, const char *name,
                           proto_log_policy_t policy)
{
    memset(r, 0, sizeof *r);
    r->fp = fp;
    r->name = name != NULL ? name : "-";
    r->policy = policy;
    struct stat st;
    r->regular = fp != NULL && fstat(fileno(fp), &st) == 0 && S_ISREG(st.st_mode);
}

/* Records a refused line; returns -1 when the caller must stop, 0 to go on. */
static int refuse(proto_log_reader_t *r, proto_log_status_t st, size_t col)
{
    r->bad++;
    r->err_status = st;
    r->err_line = r->line_no;
    r->err_col = col;
    (void)snprintf(r->err_text, sizeof r->err_text, "%s:%" PRIu64 ":%zu: %s", r->name, r->line_no,
                   col, proto_log_status_text(st));
    if (r->on_bad != NULL) {
        r->on_bad(r->on_bad_ctx, r);
    }
    if (r->policy == PROTO_LOG_STOP) {
        r->stopped = 1;
        return -1;
    }
    return 0;
}

/* Moves the unread bytes to the start of the block and reads behind them; sets eof when the
 * file has no more. -1 on a read error (err_text says where), else 0. */
static int refill(proto_log_reader_t *r)
{
    size_t avail = r->fill - r->pos;
    if (r->pos > 0u) {
        memmove(r->block, r->block + r->pos, avail);
    }
    r->pos = 0;
    r->fill = avail;
    size_t want = PROTO_LOG_IO_BLOCK - r->fill;
    if (!r->regular && want > PROTO_LOG_IO_PIPE_READ) {
        want = PROTO_LOG_IO_PIPE_READ;
    }
    size_t got = fread(r->block + r->fill, 1, want, r->fp);
    if (got == 0u) {
        if (ferror(r->fp)) {
            r->io_error = 1;
            (void)snprintf(r->err_text, sizeof r->err_text, "%s:%" PRIu64 ": read error", r->name,
                           r->line_no + 1u);
            return -1;
        }
        r->eof = 1;
    }
    r->fill += got;
    return 0;
}

/* Everything but a good line parsed in place: refills, bad, blank and overlong lines. */
__attribute__((noinline)) static int read_slow(proto_log_reader_t *r, proto_log_frame_t *out)
{
    for (;;) {
        /* From a regular file, read ahead before the fast path runs short of its window, so
         * that the lines at the end of a block are parsed in place like the others rather than
         * by the exact path. */
        if (r->regular && !r->eof && !r->overlong && r->fill - r->pos < PROTO_LOG_FAST_WINDOW) {
            if (refill(r) < 0) {
                return -1;
            }
            continue;
        }
        char *base = r->block + r->pos;
        size_t avail = r->fill - r->pos;
        size_t ll = 0;
        if (!r->overlong && proto_log_parse_fast(base, avail, out, &ll)) {
            r->pos += ll + 1u;
            r->line_no++;
            r->frames++;
            return 1;
        }
        char *nl = avail > 0u ? memchr(base, '\n', avail) : NULL;
        if (nl == NULL) {
            if (r->overlong || avail > PROTO_LOG_LINE_MAX) {
                r->overlong = 1; /* the line is refused anyway: drop what we hold of it */
                r->pos = 0;
                r->fill = 0;
            }
            if (!r->eof) {
                if (refill(r) < 0) {
                    return -1;
                }
                continue;
            }
            if (r->overlong) {
                r->overlong = 0;
                r->line_no++;
                if (refuse(r, PROTO_LOG_E_TOO_LONG, PROTO_LOG_LINE_MAX + 1u) < 0) {
                    return -1;
                }
                continue;
            }
            if (avail == 0u) {
                return 0;
            }
            size_t col = 0;
            r->pos = r->fill;
            r->line_no++;
            proto_log_frame_t tmp;
            if (proto_log_parse(base, avail, &tmp, &col) == PROTO_LOG_SKIP) {
                r->skipped++; /* trailing blanks without a newline carry nothing */
                continue;
            }
            if (refuse(r, PROTO_LOG_E_NO_NEWLINE, avail + 1u) < 0) {
                return -1;
            }
            continue;
        }
        size_t len = (size_t)(nl - base);
        r->pos += len + 1u;
        r->line_no++;
        if (r->overlong) {
            r->overlong = 0;
            if (refuse(r, PROTO_LOG_E_TOO_LONG, PROTO_LOG_LINE_MAX + 1u) < 0) {
                return -1;
            }
            continue;
        }
        size_t col = 0;
        proto_log_status_t st = proto_log_parse(base, len, out, &col);
        if (st == PROTO_LOG_OK) {
            r->frames++;
            return 1;
        }
        if (st == PROTO_LOG_SKIP) {
            r->skipped++;
            continue;
        }
        if (refuse(r, st, col) < 0) {
            return -1;
        }
    }
}

int proto_log_read(proto_log_reader_t *r, proto_log_frame_t *out)
{
    if (r == NULL || out == NULL || r->stopped || r->io_error) {
        return -1;
    }
#if LOG_FAST_SSE2
    /* a good line in a full window: parsed in place without a call or a search for its end */
    size_t ll = 0;
    if (r->fill - r->pos >= PROTO_LOG_FAST_WINDOW && !r->overlong &&
        log_fast_window(r->block + r->pos, out, &ll)) {
        r->pos += ll + 1u;
        r->line_no++;
        r->frames++;
        return 1;
    }
#endif
    return read_slow(r, out);
}

int proto_log_write(FILE *fp, const proto_log_frame_t *f)
{
    char line[PROTO_LOG_LINE_MAX];
    size_t n = proto_log_format(f, line, sizeof line);
    if (n == 0u || fp == NULL) {
        return -1;
    }
    return fwrite(line, 1, n, fp) == n ? 0 : -1;
}
