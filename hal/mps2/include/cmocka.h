/* The subset of the cmocka API that target tests may use (see hal/mps2/README.md).
 * Same names and calling conventions as cmocka 1.1.5, so one test source builds for the host
 * against the real cmocka and for the Cortex-M4F against this runtime. A failed assertion
 * prints where and why, then leaves the test through longjmp; the group runner returns the
 * number of failed tests, which the reset handler turns into the image's exit status. */
#ifndef LEG_TARGET_CMOCKA_H
#define LEG_TARGET_CMOCKA_H

#include <setjmp.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

typedef void (*CMUnitTestFunction)(void **state);
typedef int (*CMFixtureFunction)(void **state);

struct CMUnitTest {
    const char *name;
    CMUnitTestFunction test_func;
    CMFixtureFunction setup_func;
    CMFixtureFunction teardown_func;
    void *initial_state;
};

#define cmocka_unit_test(f)                                                                        \
    {                                                                                              \
#f, f, NULL, NULL, NULL                                                                    \
    }
#define cmocka_unit_test_setup_teardown(f, setup, teardown)                                        \
    {                                                                                              \
#f, f, setup, teardown, NULL                                                               \
    }

/* Runs every test of the array in order; returns the number that failed. */
int leg_cm_run_group(const char *group, const struct CMUnitTest *tests, size_t count,
                     CMFixtureFunction group_setup, CMFixtureFunction group_teardown);

#define cmocka_run_group_tests(group_tests, group_setup, group_teardown)                           \
    leg_cm_run_group(#group_tests, (group_tests), sizeof(group_tests) / sizeof((group_tests)[0]),  \
                     (group_setup), (group_teardown))

/* Each check returns when it holds; otherwise it reports and does not return. */
void leg_cm_check(int ok, const char *expr, const char *file, int line);
void leg_cm_int_equal(intmax_t a, intmax_t b, int want_equal, const char *expr, const char *file,
                      int line);
void leg_cm_float_equal(float a, float b, float epsilon, const char *expr, const char *file,
                        int line);
void leg_cm_memory_equal(const void *a, const void *b, size_t size, const char *expr,
                         const char *file, int line);
void leg_cm_string_equal(const char *a, const char *b, const char *expr, const char *file,
                         int line);
void leg_cm_in_range(intmax_t v, intmax_t lo, intmax_t hi, const char *expr, const char *file,
                     int line);
void leg_cm_fail_msg(const char *file, int line, const char *fmt, ...)
    __attribute__((format(printf, 3, 4), noreturn));

#define assert_true(c)     leg_cm_check(!!(c), #c, __FILE__, __LINE__)
#define assert_false(c)    leg_cm_check(!(c), "!(" #c ")", __FILE__, __LINE__)
#define assert_null(p)     leg_cm_check((p) == NULL, #p " == NULL", __FILE__, __LINE__)
#define assert_non_null(p) leg_cm_check((p) != NULL, #p " != NULL", __FILE__, __LINE__)
#define assert_int_equal(a, b)                                                                     \
    leg_cm_int_equal((intmax_t)(a), (intmax_t)(b), 1, #a " == " #b, __FILE__, __LINE__)
#define assert_int_not_equal(a, b)                                                                 \
    leg_cm_int_equal((intmax_t)(a), (intmax_t)(b), 0, #a " != " #b, __FILE__, __LINE__)
#define assert_float_equal(a, b, epsilon)                                                          \
    leg_cm_float_equal((float)(a), (float)(b), (float)(epsilon), #a " ~= " #b, __FILE__, __LINE__)
#define assert_memory_equal(a, b, size)                                                            \
    leg_cm_memory_equal((a), (b), (size), #a " == " #b, __FILE__, __LINE__)
#define assert_string_equal(a, b) leg_cm_string_equal((a), (b), #a " == " #b, __FILE__, __LINE__)
#define assert_in_range(v, lo, hi)                                                                 \
    leg_cm_in_range((intmax_t)(v), (intmax_t)(lo), (intmax_t)(hi), #v, __FILE__, __LINE__)
#define fail()             leg_cm_fail_msg(__FILE__, __LINE__, "fail()")
#define fail_msg(...)      leg_cm_fail_msg(__FILE__, __LINE__, __VA_ARGS__)
#define print_message(...) ((void)printf(__VA_ARGS__))

#endif
