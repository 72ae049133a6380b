/* The malformed-line corpus: every bad line of corpus/malformed.log gives exactly the error,
 * line and column listed in corpus/malformed.expected, the good lines between them still
 * come through, and a 1 MiB line is refused without the reader growing.
 *   test_proto_corpus LOG EXPECTED */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <inttypes.h>
#include <stdio.h>
#include <string.h>
#include <sys/resource.h>

#include "proto_log_io.h"

static const char *log_path;
static const char *expected_path;

typedef struct collected {
    char text[16384];
    size_t len;
} collected_t;

static void collect(void *ctx, const proto_log_reader_t *r)
{
    collected_t *c = ctx;
    int n = snprintf(c->text + c->len, sizeof c->text - c->len, "%" PRIu64 ":%zu: %s\n",
                     r->err_line, r->err_col, proto_log_status_text(r->err_status));
    if (n > 0 && (size_t)n < sizeof c->text - c->len) {
        c->len += (size_t)n;
    }
}

static void test_corpus_exact_errors(void **state)
{
    (void)state;
    FILE *fp = fopen(log_path, "rb");
    assert_non_null(fp);
    static proto_log_reader_t r;
    proto_log_reader_init(&r, fp, "malformed.log", PROTO_LOG_SKIP_BAD);
    static collected_t got;
    got.len = 0;
    r.on_bad = collect;
    r.on_bad_ctx = &got;
    proto_log_frame_t f;
    int frames = 0;
    int rc;
    while ((rc = proto_log_read(&r, &f)) == 1) {
        frames++;
        assert_true(f.id == 0x123 || f.id == 0x12345678);
    }
    assert_int_equal(rc, 0);
    (void)fclose(fp);

    static char want[16384];
    FILE *ef = fopen(expected_path, "rb");
    assert_non_null(ef);
    size_t wn = fread(want, 1, sizeof want - 1u, ef);
    (void)fclose(ef);
    want[wn] = '\0';
    got.text[got.len] = '\0';
    if (strcmp(got.text, want) != 0) {
        fputs(got.text, stderr);
        fail_msg("the errors differ from %s", expected_path);
    }
    size_t lines = 0;
    for (size_t k = 0; k < wn; k++) {
        lines += want[k] == '\n' ? 1u : 0u;
    }
    assert_true(lines >= 30u);
    assert_int_equal(r.bad, lines);
    assert_int_equal(frames, 8);     /* two good frames in each of the 4 interleaved blocks */
    assert_int_equal(r.skipped, 12); /* blank, DROPCOUNT and blanks-only lines */
    /* the reader's message carries the file name, line and column */
    assert_non_null(strstr(r.err_text, "malformed.log:"));
}

static long max_rss_kib(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_maxrss;
}

/* A 1 MiB line, then a 16 MiB one, each followed by a good frame: both refused at column 513
 * with the right line numbers, the frames after them read, and no growth of the process. */
static void test_huge_lines_constant_memory(void **state)
{
    (void)state;
    FILE *fp = tmpfile();
    assert_non_null(fp);
    static char chunk[65536];
    memset(chunk, 'A', sizeof chunk);
    fputs("(1.000000) can0 123#11\n(1.000001) can0 123#", fp);
    for (int k = 0; k < 16; k++) {
        fwrite(chunk, 1, sizeof chunk, fp);
    }
    fputs("\n(2.000000) can0 124#22\n", fp);
    for (int k = 0; k < 256; k++) {
        fwrite(chunk, 1, sizeof chunk, fp);
    }
    fputs("\n(3.000000) can0 125#33\n", fp);
    rewind(fp);
    long before = max_rss_kib();
    static proto_log_reader_t r;
    proto_log_reader_init(&r, fp, "huge.log", PROTO_LOG_SKIP_BAD);
    static collected_t got;
    got.len = 0;
    r.on_bad = collect;
    r.on_bad_ctx = &got;
    proto_log_frame_t f;
    uint32_t ids[4] = {0};
    int n = 0;
    while (proto_log_read(&r, &f) == 1 && n < 4) {
        ids[n++] = f.id;
    }
    long after = max_rss_kib();
    (void)fclose(fp);
    assert_int_equal(n, 3);
    assert_int_equal(ids[0], 0x123);
    assert_int_equal(ids[1], 0x124);
    assert_int_equal(ids[2], 0x125);
    got.text[got.len] = '\0';
    assert_string_equal(got.text, "2:513: line too long\n4:513: line too long\n");
    print_message("max RSS before %ld KiB, after reading 17 MiB of long lines %ld KiB\n", before,
                  after);
    assert_true(after - before < 1024); /* the lines were never held */

    /* the STOP policy ends at the first bad line with file:line:column */
    fp = tmpfile();
    assert_non_null(fp);
    fputs("(1.000000) can0 123#11\n(1.000001) can0 123#1G\n(1.000002) can0 123#11\n", fp);
    rewind(fp);
    proto_log_reader_init(&r, fp, "stop.log", PROTO_LOG_STOP);
    assert_int_equal(proto_log_read(&r, &f), 1);
    assert_int_equal(proto_log_read(&r, &f), -1);
    assert_string_equal(r.err_text, "stop.log:2:22: non-hex character in the data");
    assert_int_equal(proto_log_read(&r, &f), -1);
    assert_int_equal(r.frames, 1);
    (void)fclose(fp);
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: test_proto_corpus LOG EXPECTED\n");
        return 2;
    }
    log_path = argv[1];
    expected_path = argv[2];
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_corpus_exact_errors),
        cmocka_unit_test(test_huge_lines_constant_memory),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
