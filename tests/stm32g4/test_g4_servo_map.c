/* Joint angle -> servo pulse map of the STM32G4 port. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>

#include "servo_map.h"

static void default_maps_ends_and_middle(void **state)
{
    (void)state;
    servo_cal_t c = servo_cal_default();
    bool clamped = false;
    assert_true(servo_cal_valid(&c));
    assert_int_equal(servo_pulse_us(&c, 0.0f, &clamped), 1500);
    assert_int_equal(servo_pulse_us(&c, -1.5707964f, &clamped), 1000);
    assert_int_equal(servo_pulse_us(&c, 1.5707964f, &clamped), 2000);
    assert_int_equal(servo_pulse_us(&c, 0.7853982f, &clamped), 1750);
    assert_false(clamped);
}

static void out_of_range_is_limited_and_flagged(void **state)
{
    (void)state;
    servo_cal_t c = servo_cal_default();
    bool clamped = false;
    assert_int_equal(servo_pulse_us(&c, 3.0f, &clamped), 2000);
    assert_true(clamped);
    clamped = false;
    assert_int_equal(servo_pulse_us(&c, -3.0f, &clamped), 1000);
    assert_true(clamped);
    clamped = false;
    assert_int_equal(servo_pulse_us(&c, NAN, &clamped), 1500);
    assert_true(clamped);
}

static void reversed_servo(void **state)
{
    (void)state;
    servo_cal_t c = {-1.0f, 1.0f, 2200u, 800u};
    bool clamped = false;
    assert_true(servo_cal_valid(&c));
    assert_int_equal(servo_pulse_us(&c, -1.0f, &clamped), 2200);
    assert_int_equal(servo_pulse_us(&c, 1.0f, &clamped), 800);
    assert_int_equal(servo_pulse_us(&c, 0.0f, &clamped), 1500);
    assert_false(clamped);
}

static void invalid_calibrations_are_refused(void **state)
{
    (void)state;
    const servo_cal_t bad[] = {
        {1.0f, -1.0f, 1000u, 2000u},     {0.0f, 0.0f, 1000u, 2000u},  {-1.0f, 1.0f, 1500u, 1500u},
        {-1.0f, 1.0f, 100u, 2000u},      {-1.0f, 1.0f, 1000u, 3000u}, {NAN, 1.0f, 1000u, 2000u},
        {-1.0f, INFINITY, 1000u, 2000u},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        bool clamped = false;
        assert_false(servo_cal_valid(&bad[i]));
        assert_int_equal(servo_pulse_us(&bad[i], 0.1f, &clamped), 1500);
        assert_true(clamped);
    }
    assert_false(servo_cal_valid(NULL));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(default_maps_ends_and_middle),
        cmocka_unit_test(out_of_range_is_limited_and_flagged),
        cmocka_unit_test(reversed_servo),
        cmocka_unit_test(invalid_calibrations_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
