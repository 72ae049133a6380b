#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>

#include "legmath.h"

static void wrap01_stays_half_open(void **state)
{
    (void)state;
    assert_float_equal(lm_wrap01(0.25f), 0.25f, 1e-7f);
    assert_float_equal(lm_wrap01(1.25f), 0.25f, 1e-6f);
    assert_float_equal(lm_wrap01(-0.25f), 0.75f, 1e-6f);
    /* Just below zero rounds to 1.0f in float; it must come back as 0. */
    float r = lm_wrap01(-1e-9f);
    assert_true(r >= 0.0f && r < 1.0f);
    assert_true(lm_wrap01(NAN) == 0.0f);
    assert_true(lm_wrap01(INFINITY) == 0.0f);
}

static void wrap_half_gives_shortest_distance(void **state)
{
    (void)state;
    assert_float_equal(lm_wrap_half(0.9f), -0.1f, 1e-6f);
    assert_float_equal(lm_wrap_half(-0.9f), 0.1f, 1e-6f);
    assert_float_equal(lm_wrap_half(0.2f), 0.2f, 1e-6f);
    float r = lm_wrap_half(0.5f);
    assert_true(r >= -0.5f && r < 0.5f);
}

static void clamp_flags_what_it_changes(void **state)
{
    (void)state;
    bool clamped = false;
    assert_float_equal(lm_clamp(0.5f, 0.0f, 1.0f, &clamped), 0.5f, 0.0f);
    assert_false(clamped);
    assert_float_equal(lm_clamp(2.0f, 0.0f, 1.0f, &clamped), 1.0f, 0.0f);
    assert_true(clamped);
    clamped = false;
    assert_float_equal(lm_clamp(NAN, -1.0f, 1.0f, &clamped), -1.0f, 0.0f);
    assert_true(clamped);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(wrap01_stays_half_open),
        cmocka_unit_test(wrap_half_gives_shortest_distance),
        cmocka_unit_test(clamp_flags_what_it_changes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
