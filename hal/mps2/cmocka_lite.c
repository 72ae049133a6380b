/* The target test runner behind include/cmocka.h: one test at a time, a failed assertion
 * jumps back here, and the group returns its failure count. */
#include <setjmp.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "cmocka.h"

static jmp_buf leg_cm_env;

/* Decimal text of v; newlib's printf here lacks the C99 %jd. buf holds at least 21 chars. */
static const char *leg_cm_itoa(intmax_t v, char buf[24])
{
    char *p = buf + 23;
    uintmax_t u = v < 0 ? (uintmax_t)0 - (uintmax_t)v : (uintmax_t)v;
    *p = '\0';
    do {
        *--p = (char)('0' + (int)(u % 10u));
        u /= 10u;
    } while (u != 0u && p > buf + 1);
    if (v < 0) {
        *--p = '-';
    }
    return p;
}
static int leg_cm_running;

/* Reports the failure and leaves the current test (never returns). */
static void __attribute__((noreturn)) leg_cm_leave(void)
{
    if (leg_cm_running) {
        longjmp(leg_cm_env, 1);
    }
    /* An assertion outside any test (in main, say): nothing to return to. */
    (void)fflush(stdout);
    _Exit(1);
}

void leg_cm_check(int ok, const char *expr, const char *file, int line)
{
    if (!ok) {
        (void)printf("%s:%d: error: %s is false\n", file, line, expr);
        leg_cm_leave();
    }
}

void leg_cm_int_equal(intmax_t a, intmax_t b, int want_equal, const char *expr, const char *file,
                      int line)
{
    if ((a == b) != (want_equal != 0)) {
        char ta[24];
        char tb[24];
        (void)printf("%s:%d: error: %s (%s, %s)\n", file, line, expr, leg_cm_itoa(a, ta),
                     leg_cm_itoa(b, tb));
        leg_cm_leave();
    }
}

void leg_cm_float_equal(float a, float b, float epsilon, const char *expr, const char *file,
                        int line)
{
    float d = a > b ? a - b : b - a;
    if (!(a == b || d <= epsilon)) {
        (void)printf("%s:%d: error: %s (%.9g vs %.9g, epsilon %.3g)\n", file, line, expr, (double)a,
                     (double)b, (double)epsilon);
        leg_cm_leave();
    }
}

void leg_cm_memory_equal(const void *a, const void *b, size_t size, const char *expr,
                         const char *file, int line)
{
    const unsigned char *pa = a;
    const unsigned char *pb = b;
    for (size_t i = 0; i < size; i++) {
        if (pa[i] != pb[i]) {
            (void)printf("%s:%d: error: %s differ at byte %u (0x%02x vs 0x%02x)\n", file, line,
                         expr, (unsigned)i, pa[i], pb[i]);
            leg_cm_leave();
        }
    }
}

void leg_cm_string_equal(const char *a, const char *b, const char *expr, const char *file, int line)
{
    if (a == NULL || b == NULL || strcmp(a, b) != 0) {
        (void)printf("%s:%d: error: %s (\"%s\" vs \"%s\")\n", file, line, expr, a ? a : "(null)",
                     b ? b : "(null)");
        leg_cm_leave();
    }
}

void leg_cm_in_range(intmax_t v, intmax_t lo, intmax_t hi, const char *expr, const char *file,
                     int line)
{
    if (v < lo || v > hi) {
        char tv[24];
        char tl[24];
        char th[24];
        (void)printf("%s:%d: error: %s = %s not in [%s, %s]\n", file, line, expr,
                     leg_cm_itoa(v, tv), leg_cm_itoa(lo, tl), leg_cm_itoa(hi, th));
        leg_cm_leave();
    }
}

void leg_cm_fail_msg(const char *file, int line, const char *fmt, ...)
{
    va_list ap;
    (void)printf("%s:%d: error: ", file, line);
    va_start(ap, fmt);
    (void)vprintf(fmt, ap);
    va_end(ap);
    (void)printf("\n");
    leg_cm_leave();
}

/* Runs one fixture or test body under the jump buffer; returns 0 when it completed. */
static int leg_cm_run_one(const struct CMUnitTest *t, void **state)
{
    volatile int failed = 0; /* volatile: it must survive the longjmp */
    leg_cm_running = 1;
    if (setjmp(leg_cm_env) == 0) {
        if (t->setup_func != NULL && t->setup_func(state) != 0) {
            (void)printf("setup of %s failed\n", t->name);
            failed = 1;
        } else {
            t->test_func(state);
        }
    } else {
        failed = 1;
    }
    leg_cm_running = 0;
    if (t->teardown_func != NULL && t->teardown_func(state) != 0) {
        (void)printf("teardown of %s failed\n", t->name);
        failed = 1;
    }
    return failed;
}

int leg_cm_run_group(const char *group, const struct CMUnitTest *tests, size_t count,
                     CMFixtureFunction group_setup, CMFixtureFunction group_teardown)
{
    void *group_state = NULL;
    int failures = 0;
    int fixture_errors = 0;
    (void)printf("[==========] %s: running %u test(s) on the target.\n", group, (unsigned)count);
    if (group_setup != NULL && group_setup(&group_state) != 0) {
        (void)printf("[  ERROR   ] %s: group setup failed\n", group);
        return (int)count;
    }
    for (size_t i = 0; i < count; i++) {
        void *state = tests[i].initial_state != NULL ? tests[i].initial_state : group_state;
        (void)printf("[ RUN      ] %s\n", tests[i].name);
        if (leg_cm_run_one(&tests[i], &state) != 0) {
            (void)printf("[  FAILED  ] %s\n", tests[i].name);
            failures++;
        } else {
            (void)printf("[       OK ] %s\n", tests[i].name);
        }
    }
    if (group_teardown != NULL && group_teardown(&group_state) != 0) {
        (void)printf("[  ERROR   ] %s: group teardown failed\n", group);
        fixture_errors = 1;
    }
    (void)printf("[==========] %s: %u test(s) run.\n", group, (unsigned)count);
    (void)printf("[  PASSED  ] %u test(s).\n", (unsigned)(count - (size_t)failures));
    if (failures > 0) {
        (void)printf("[  FAILED  ] %d test(s).\n", failures);
    }
    (void)fflush(stdout);
    return failures + fixture_errors;
}
