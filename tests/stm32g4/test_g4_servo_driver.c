/* The TIM3 servo driver of the STM32G4 port (hal/stm32g4/servo.c) against a register model
 * (G4_FAKE_REGS): timer set-up for 50 Hz with 1 us steps, pins, pulse widths per joint,
 * limp when disabled, and the limited-command status. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <string.h>

#include "g4.h"
#include "stm32g4_regs.h"

#define MODEL_REGS 32u

static struct {
    uint32_t addr[MODEL_REGS];
    uint32_t val[MODEL_REGS];
    unsigned n;
} m;

volatile uint32_t *g4_fake_reg(uint32_t addr)
{
    for (unsigned i = 0; i < m.n; i++) {
        if (m.addr[i] == addr) {
            return &m.val[i];
        }
    }
    assert_true(m.n < MODEL_REGS);
    m.addr[m.n] = addr;
    m.val[m.n] = 0u;
    return &m.val[m.n++];
}

static int start(void **state)
{
    (void)state;
    memset(&m, 0, sizeof m);
    g4_servo_init();
    return 0;
}

static void timer_runs_at_50_hz_in_microseconds(void **state)
{
    (void)state;
    assert_int_equal(TIM3_PSC + 1u, 170u); /* 170 MHz / 170 = 1 MHz */
    assert_int_equal(TIM3_ARR + 1u, 20000u);
    assert_int_equal(TIM3_CR1, TIM_CR1_ARPE | TIM_CR1_CEN);
    assert_int_equal(TIM3_CCER, TIM_CCER_CC1E | TIM_CCER_CC2E | TIM_CCER_CC3E);
    assert_int_equal(TIM3_CCMR1, TIM_CCMR_OC1_PWM1 | TIM_CCMR_OC2_PWM1);
    assert_int_equal(TIM3_CCMR2, TIM_CCMR_OC1_PWM1);
    /* PA6 and PA4 (AF2), PB0 (AF2): alternate-function mode. */
    assert_int_equal((GPIO_MODER(GPIOA_BASE_ADDR) >> 12) & 3u, GPIO_MODE_AF);
    assert_int_equal((GPIO_MODER(GPIOA_BASE_ADDR) >> 8) & 3u, GPIO_MODE_AF);
    assert_int_equal(GPIO_MODER(GPIOB_BASE_ADDR) & 3u, GPIO_MODE_AF);
    assert_int_equal((GPIO_AFRL(GPIOA_BASE_ADDR) >> 24) & 0xFu, 2u);
    assert_int_equal((GPIO_AFRL(GPIOA_BASE_ADDR) >> 16) & 0xFu, 2u);
    assert_int_equal(GPIO_AFRL(GPIOB_BASE_ADDR) & 0xFu, 2u);
    for (uint32_t ch = 1; ch <= 3u; ch++) {
        assert_int_equal(TIM3_CCR(ch), 0u); /* no pulses before enable */
    }
}

static void commands_become_pulse_widths(void **state)
{
    (void)state;
    const float q[3] = {0.0f, 0.7853982f, -1.5707964f};
    assert_int_equal(g4_servo_write(q), HAL_OK); /* disabled: ignored */
    assert_int_equal(TIM3_CCR(1), 0u);
    assert_int_equal(g4_servo_enable(true), HAL_OK);
    assert_int_equal(g4_servo_write(q), HAL_OK);
    assert_int_equal(TIM3_CCR(1), 1500u);
    assert_int_equal(TIM3_CCR(2), 1750u);
    assert_int_equal(TIM3_CCR(3), 1000u);
    servo_cal_t rev = {-1.0f, 1.0f, 2200u, 800u};
    assert_true(g4_servo_set_cal(2, &rev));
    const float q2[3] = {0.0f, 0.0f, 1.0f};
    assert_int_equal(g4_servo_write(q2), HAL_OK);
    assert_int_equal(TIM3_CCR(3), 800u);
    assert_int_equal(g4_servo_enable(false), HAL_OK);
    for (uint32_t ch = 1; ch <= 3u; ch++) {
        assert_int_equal(TIM3_CCR(ch), 0u); /* limp */
    }
}

static void limited_commands_are_reported(void **state)
{
    (void)state;
    assert_int_equal(g4_servo_enable(true), HAL_OK);
    const float q[3] = {0.0f, 2.0f, 0.0f};
    assert_int_equal(g4_servo_write(q), HAL_EIO);
    assert_int_equal(TIM3_CCR(2), 2000u);
    servo_cal_t bad = {1.0f, -1.0f, 1000u, 2000u};
    assert_false(g4_servo_set_cal(0, &bad));
    assert_false(g4_servo_set_cal(3, NULL));
}

#define T(f) cmocka_unit_test_setup_teardown(f, start, NULL)

int main(void)
{
    const struct CMUnitTest tests[] = {
        T(timer_runs_at_50_hz_in_microseconds),
        T(commands_become_pulse_widths),
        T(limited_commands_are_reported),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
