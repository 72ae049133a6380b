/* Three hobby-servo outputs on TIM3 (RM0440 "General-purpose timers (TIM2/TIM3/TIM4/TIM5)"):
 * 1 MHz counter, 20 ms period, PWM mode 1 with preload so a new pulse width starts at the
 * next period and never cuts a pulse short. */
#include "g4.h"
#include "stm32g4_regs.h"

#define SERVO_PERIOD_US 20000u

static servo_cal_t servo_cal[HAL_JOINTS];
static bool servo_on;

void g4_servo_init(void)
{
    for (uint32_t j = 0; j < HAL_JOINTS; j++) {
        servo_cal[j] = servo_cal_default();
    }
    servo_on = false;
    RCC_APB1ENR1 |= RCC_APB1ENR1_TIM3EN;
    RCC_AHB2ENR |= RCC_AHB2ENR_GPIOAEN | RCC_AHB2ENR_GPIOBEN;
    (void)RCC_AHB2ENR;
    /* PA6 = TIM3_CH1, PA4 = TIM3_CH2, PB0 = TIM3_CH3, all alternate function 2. */
    GPIO_AFRL(GPIOA_BASE_ADDR) =
        (GPIO_AFRL(GPIOA_BASE_ADDR) & ~((0xFu << 24) | (0xFu << 16))) | (2u << 24) | (2u << 16);
    GPIO_AFRL(GPIOB_BASE_ADDR) = (GPIO_AFRL(GPIOB_BASE_ADDR) & ~0xFu) | 2u;
    GPIO_MODER(GPIOA_BASE_ADDR) = (GPIO_MODER(GPIOA_BASE_ADDR) & ~((0x3u << 12) | (0x3u << 8))) |
                                  (GPIO_MODE_AF << 12) | (GPIO_MODE_AF << 8);
    GPIO_MODER(GPIOB_BASE_ADDR) = (GPIO_MODER(GPIOB_BASE_ADDR) & ~0x3u) | GPIO_MODE_AF;

    TIM3_CR1 = 0u;
    TIM3_PSC = G4_SYSCLK_HZ / 1000000u - 1u; /* timer clock = PCLK1 x 1 = 170 MHz */
    TIM3_ARR = SERVO_PERIOD_US - 1u;
    TIM3_CCMR1 = TIM_CCMR_OC1_PWM1 | TIM_CCMR_OC2_PWM1;
    TIM3_CCMR2 = TIM_CCMR_OC1_PWM1; /* channel 3 uses the low half of CCMR2 */
    for (uint32_t ch = 1; ch <= HAL_JOINTS; ch++) {
        TIM3_CCR(ch) = 0u; /* no pulse until enabled */
    }
    TIM3_CCER = TIM_CCER_CC1E | TIM_CCER_CC2E | TIM_CCER_CC3E;
    TIM3_EGR = TIM_EGR_UG;
    TIM3_CR1 = TIM_CR1_ARPE | TIM_CR1_CEN;
}

bool g4_servo_set_cal(uint32_t joint, const servo_cal_t *cal)
{
    if (joint >= HAL_JOINTS || !servo_cal_valid(cal)) {
        return false;
    }
    servo_cal[joint] = *cal;
    return true;
}

int g4_servo_enable(bool enable)
{
    servo_on = enable;
    if (!enable) {
        for (uint32_t ch = 1; ch <= HAL_JOINTS; ch++) {
            TIM3_CCR(ch) = 0u;
        }
    }
    return HAL_OK;
}

int g4_servo_write(const float position[HAL_JOINTS])
{
    if (!servo_on) {
        return HAL_OK; /* ignored while disabled (hal_ops_t.joint_write) */
    }
    bool clamped = false;
    for (uint32_t j = 0; j < HAL_JOINTS; j++) {
        TIM3_CCR(j + 1u) = servo_pulse_us(&servo_cal[j], position[j], &clamped);
    }
    return clamped ? HAL_EIO : HAL_OK;
}
