/* The streaming reader's fast path against the exact parser (proto_log_parse, the reference):
 * on random lines of every form, valid and corrupted, a line the fast path accepts parses to
 * the same frame, bit for bit, and the same length; and a whole log read through the reader
 * (fast path, then the exact path for what it declines) gives the same frames, statuses,
 * lines, columns and messages as the exact parser applied line by line (over several of the
 * reader's blocks, and with the fast path inlined into the reader's loop as it runs there). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <inttypes.h>
#include <stdio.h>
#include <string.h>

#include "proto_log_io.h"
#include "xorshift.h"

static uint64_t rs = 0x5EEDF00Du;
static uint32_t rnd(void)
{
    return xorshift_next(&rs);
}

static const char hex_digits[] = "0123456789ABCDEFabcdef";

static size_t put_digits(char *p, size_t n, const char *alphabet, size_t size)
{
    for (size_t k = 0; k < n; k++) {
        p[k] = alphabet[rnd() % size];
    }
    return n;
}

/* A random line, mostly of the grammar (the forms the fast path takes and those it leaves:
 * short and long seconds, 6 or 9 decimals and wrong counts, names of 1..16 characters, 3 or 8
 * digit ids and wrong counts, classic, remote, FD, '.' separators, '_' DLCs, directions, CR),
 * without its newline. Returns the length. */
static size_t grammar_line(char *p)
{
    size_t n = 0;
    p[n++] = '(';
    uint32_t sec_len = rnd() % 8u == 0u ? 1u + rnd() % 20u : 8u + rnd() % 9u;
    n += put_digits(p + n, sec_len, "0123456789", 10);
    p[n++] = '.';
    uint32_t frac = rnd() % 16u;
    n += put_digits(p + n,
                    frac == 0u   ? 5u
                    : frac == 1u ? 10u
                    : frac < 8u  ? 9u
                                 : 6u,
                    "0123456789", 10);
    p[n++] = ')';
    p[n++] = ' ';
    static const char *names[] = {"can0",     "vcan0",           "can1", "slcan12", "a",
                                  "abcdefgh", "abcdefghijklmno", "x#y",  "(c)"};
    if (rnd() % 8u == 0u) {
        n += put_digits(p + n, 1u + rnd() % 16u, "!#$%&'()*+,-./09:;<=>?@AZaz[]^_`{|}~", 36);
    } else {
        const char *name = names[rnd() % (sizeof names / sizeof names[0])];
        memcpy(p + n, name, strlen(name));
        n += strlen(name);
    }
    p[n++] = ' ';
    uint32_t id_kind = rnd() % 16u;
    uint32_t id_len = id_kind < 7u ? 3u : id_kind < 14u ? 8u : rnd() % 10u;
    if (id_len == 3u) {
        p[n++] = "01234567012345679"[rnd() % 17u]; /* mostly in range, sometimes above 0x7FF */
        id_len--;
    } else if (id_len == 8u) {
        p[n++] = "0101010123232323C"[rnd() % 17u]; /* error frames, and the refused flag bits */
        id_len--;
    }
    n += put_digits(p + n, id_len, hex_digits, 22);
    p[n++] = '#';
    uint32_t kind = rnd() % 8u;
    if (kind < 3u) { /* classic */
        uint32_t bytes = rnd() % 10u;
        for (uint32_t k = 0; k < bytes; k++) {
            if (k > 0u && rnd() % 32u == 0u) {
                p[n++] = '.';
            }
            n += put_digits(p + n, 2, hex_digits, 22);
        }
        if (rnd() % 8u == 0u) {
            p[n++] = '_';
            p[n++] = "89ABCDEFa"[rnd() % 9u];
        }
    } else if (kind < 5u) { /* remote */
        p[n++] = rnd() % 4u == 0u ? 'r' : 'R';
        if (rnd() % 2u != 0u) {
            p[n++] = "0123456789_"[rnd() % 11u];
        }
    } else { /* FD */
        static const uint8_t lens[] = {0,  1,  2,  3,  4,  5,  6,  7,  8, 9,
                                       12, 13, 16, 20, 24, 32, 48, 64, 65};
        p[n++] = '#';
        p[n++] = "0123456789ABCDEFGf"[rnd() % 18u];
        uint32_t bytes = lens[rnd() % sizeof lens];
        for (uint32_t k = 0; k < bytes; k++) {
            if (k > 0u && rnd() % 64u == 0u) {
                p[n++] = '.';
            }
            n += put_digits(p + n, 2, hex_digits, 22);
        }
    }
    uint32_t dir = rnd() % 4u;
    if (dir != 0u) {
        p[n++] = ' ';
        p[n++] = dir == 1u ? 'R' : dir == 2u ? 'T' : 'X';
    }
    if (rnd() % 16u == 0u) {
        p[n++] = '\r';
    }
    return n;
}

/* One random change to the line: a byte replaced (often by one that matters to the grammar),
 * removed, inserted or the line cut short. */
static size_t corrupt(char *p, size_t n)
{
    static const char marks[] = " #.()_RrT\r\t\x7f\x80\xff\x01g0F9";
    size_t at = n > 0u ? rnd() % n : 0u;
    char c = rnd() % 2u != 0u ? marks[rnd() % (sizeof marks - 1u)] : (char)(rnd() & 0xFFu);
    switch (rnd() % 4u) {
    case 0:
        if (n > 0u) {
            p[at] = c == '\n' ? ' ' : c;
        }
        return n;
    case 1:
        if (n > 0u) {
            memmove(p + at, p + at + 1u, n - at - 1u);
            return n - 1u;
        }
        return n;
    case 2:
        memmove(p + at + 1u, p + at, n - at);
        p[at] = c == '\n' ? ' ' : c;
        return n + 1u;
    default:
        return at;
    }
}

/* A random line, valid or corrupted, without a newline in it. */
static size_t random_line(char *p)
{
    size_t n = grammar_line(p);
    uint32_t changes = rnd() % 4u == 0u ? 1u + rnd() % 3u : 0u;
    for (uint32_t k = 0; k < changes; k++) {
        n = corrupt(p, n);
    }
    for (size_t k = 0; k < n; k++) {
        if (p[k] == '\n') {
            p[k] = '\v';
        }
    }
    return n;
}

/* A line the fast path accepts is the line the exact parser accepts, with the same frame and
 * length; the fast path must take most valid lines (otherwise this would prove nothing). */
static void test_fast_path_lines(void **state)
{
    (void)state;
    enum { N = 400000 };
    static char buf[1024];
    unsigned long ok = 0, fast = 0, lines_by_status[PROTO_LOG_E_NO_NEWLINE + 1] = {0};
    for (int i = 0; i < N; i++) {
        size_t n = random_line(buf);
        buf[n] = '\n';
        /* what follows the newline: another line, or bytes that end no line */
        size_t tail = n + 1u + random_line(buf + n + 1u);
        buf[tail++] = '\n';
        while (tail < sizeof buf) {
            buf[tail++] = (char)(rnd() & 0xFFu);
        }
        /* a full window mostly; sometimes the line ends near the end of what is readable */
        size_t avail = rnd() % 8u == 0u ? n + 1u + rnd() % 300u : sizeof buf;
        proto_log_frame_t ref, got;
        memset(&ref, 0xA5, sizeof ref);
        size_t col = 0, ll = 0;
        proto_log_status_t st = proto_log_parse(buf, n, &ref, &col);
        lines_by_status[st]++;
        bool took = proto_log_parse_fast(buf, avail, &got, &ll);
        ok += st == PROTO_LOG_OK;
        fast += took;
        if (took && (st != PROTO_LOG_OK || ll != n || memcmp(&ref, &got, sizeof ref) != 0)) {
            buf[n] = '\0';
            fail_msg("line %d '%s': exact %s at %zu, fast took %zu characters%s", i, buf,
                     proto_log_status_text(st), col, ll,
                     st == PROTO_LOG_OK ? " with another frame" : "");
        }
    }
    print_message("%d lines: %lu valid, %lu taken by the fast path\n", N, ok, fast);
    for (int st = PROTO_LOG_SKIP; st <= PROTO_LOG_E_NO_NEWLINE; st++) {
        if (lines_by_status[st] > 0u) {
            print_message("  %7lu %s\n", lines_by_status[st],
                          proto_log_status_text((proto_log_status_t)st));
        }
    }
    assert_true(fast * 10u >= ok * 7u);
    assert_true(ok * 10u >= (unsigned long)N * 3u);
}

/* The exact parser, line by line, as the reader must behave (the reference reader). */
typedef struct event {
    int kind; /* 1 frame, 2 refused line */
    proto_log_frame_t f;
    uint64_t line;
    proto_log_status_t st;
    size_t col;
    char text[160];
} event_t;

enum { MAX_EVENTS = 120000 };
static event_t want[MAX_EVENTS], have[MAX_EVENTS];
static size_t n_have;

static void record_bad(void *ctx, const proto_log_reader_t *r)
{
    (void)ctx;
    event_t *e = &have[n_have++];
    memset(e, 0, sizeof *e);
    e->kind = 2;
    e->line = r->err_line;
    e->st = r->err_status;
    e->col = r->err_col;
    (void)snprintf(e->text, sizeof e->text, "%s", r->err_text);
}

static size_t reference_read(const char *log, size_t size, const char *name)
{
    size_t n = 0, pos = 0;
    uint64_t line = 0;
    while (pos < size) {
        const char *nl = memchr(log + pos, '\n', size - pos);
        size_t len = nl != NULL ? (size_t)(nl - (log + pos)) : size - pos;
        line++;
        event_t *e = &want[n];
        memset(e, 0, sizeof *e);
        size_t col = 0;
        proto_log_status_t st = proto_log_parse(log + pos, len, &e->f, &col);
        if (nl == NULL && st != PROTO_LOG_SKIP && len <= PROTO_LOG_LINE_MAX) {
            st = PROTO_LOG_E_NO_NEWLINE;
            col = len + 1u;
        }
        if (st == PROTO_LOG_OK) {
            e->kind = 1;
            e->line = line;
            n++;
        } else if (st != PROTO_LOG_SKIP) {
            memset(&e->f, 0, sizeof e->f);
            e->kind = 2;
            e->line = line;
            e->st = st;
            e->col = col;
            (void)snprintf(e->text, sizeof e->text, "%s:%" PRIu64 ":%zu: %s", name, line, col,
                           proto_log_status_text(st));
            n++;
        }
        pos += len + (nl != NULL);
    }
    return n;
}

/* A whole log of random lines (with overlong ones, and a last line that may lack its
 * newline) through the reader and through the reference, event for event. */
static void test_reader_against_reference(void **state)
{
    (void)state;
    static char log[MAX_EVENTS / 2 * 200];
    size_t size = 0;
    for (int i = 0; i < MAX_EVENTS / 2 - 10 && size + 1024u < sizeof log; i++) {
        if (rnd() % 2000u == 0u) {
            size_t len = 400u + rnd() % 400u; /* around the longest line there may be */
            memset(log + size, 'A', len);
            size += len;
        } else {
            size += random_line(log + size);
        }
        log[size++] = '\n';
    }
    if (rnd() % 2u != 0u) {
        size--; /* no newline at the end */
    }
    /* several blocks, so that lines fall across the reader's refills and its read-ahead
     * before the fast path's window runs short */
    assert_true(size > 4u * PROTO_LOG_IO_BLOCK);
    FILE *fp = tmpfile();
    assert_non_null(fp);
    assert_int_equal(fwrite(log, 1, size, fp), size);
    rewind(fp);
    size_t n_want = reference_read(log, size, "fast.log");

    static proto_log_reader_t r;
    proto_log_reader_init(&r, fp, "fast.log", PROTO_LOG_SKIP_BAD);
    r.on_bad = record_bad;
    n_have = 0;
    proto_log_frame_t f;
    while (n_have < MAX_EVENTS && proto_log_read(&r, &f) == 1) {
        event_t *e = &have[n_have++];
        memset(e, 0, sizeof *e);
        e->kind = 1;
        e->line = r.line_no;
        memcpy(&e->f, &f, sizeof f); /* padding too: compared with memcmp */
    }
    (void)fclose(fp);
    assert_int_equal(n_have, n_want);
    for (size_t k = 0; k < n_want; k++) {
        const event_t *a = &want[k], *b = &have[k];
        if (a->kind != b->kind || a->line != b->line || a->st != b->st || a->col != b->col ||
            strcmp(a->text, b->text) != 0 || memcmp(&a->f, &b->f, sizeof a->f) != 0) {
            fail_msg("event %zu: reference %s (line %" PRIu64
                     " col %zu '%s'), reader %s (line %" PRIu64 " col %zu '%s')",
                     k, a->kind == 1 ? "frame" : "error", a->line, a->col, a->text,
                     b->kind == 1 ? "frame" : "error", b->line, b->col, b->text);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fast_path_lines),
        cmocka_unit_test(test_reader_against_reference),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
