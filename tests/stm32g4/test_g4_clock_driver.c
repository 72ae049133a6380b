/* Clock tree, SysTick time base and watchdog of the STM32G4 port (hal/stm32g4/clock.c)
 * against a register model (G4_FAKE_REGS). The model makes oscillators and the PLL report
 * ready when switched on (or never, for a missing crystal), mirrors the clock switch, and
 * checks the order RM0440 asks for: boost mode and 4 wait states, and the AHB divided by 2,
 * before the system clock goes to the 170 MHz PLL. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <string.h>

#include "g4.h"
#include "stm32g4_regs.h"

void G4_SYSTICK_HANDLER(void);

#define MODEL_REGS 32u

static struct {
    uint32_t addr[MODEL_REGS];
    uint32_t val[MODEL_REGS];
    unsigned n;
    bool no_crystal;
    bool switched; /* SYSCLK is on the PLL */
} m;

static volatile uint32_t *cell(uint32_t addr)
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

static void rcc_model(void)
{
    volatile uint32_t *cr = cell(RCC_BASE_ADDR + 0x00u);
    volatile uint32_t *cfgr = cell(RCC_BASE_ADDR + 0x08u);
    uint32_t v = *cr & ~(RCC_CR_HSIRDY | RCC_CR_HSERDY | RCC_CR_PLLRDY);
    if ((v & RCC_CR_HSION) != 0u) {
        v |= RCC_CR_HSIRDY;
    }
    if ((v & RCC_CR_HSEON) != 0u && !m.no_crystal) {
        v |= RCC_CR_HSERDY;
    }
    if ((v & RCC_CR_PLLON) != 0u) {
        v |= RCC_CR_PLLRDY;
    }
    *cr = v;
    uint32_t sw = *cfgr & RCC_CFGR_SW_MASK;
    *cfgr = (*cfgr & ~RCC_CFGR_SWS_MASK) | (sw << 2);
    if (sw == RCC_CFGR_SW_PLL && !m.switched) {
        m.switched = true;
        assert_int_equal(*cell(PWR_BASE_ADDR + 0x80u) & PWR_CR5_R1MODE, 0u); /* boost */
        assert_int_equal(*cell(FLASH_BASE_ADDR) & FLASH_ACR_LATENCY_MASK, 4u);
        assert_int_equal(*cfgr & RCC_CFGR_HPRE_MASK, RCC_CFGR_HPRE_DIV2);
        assert_int_equal(v & RCC_CR_PLLRDY, RCC_CR_PLLRDY);
    }
}

volatile uint32_t *g4_fake_reg(uint32_t addr)
{
    rcc_model();
    return cell(addr);
}

static int setup(void **state)
{
    (void)state;
    memset(&m, 0, sizeof m);
    *cell(RCC_BASE_ADDR + 0x00u) = RCC_CR_HSION;   /* reset: on the HSI */
    *cell(PWR_BASE_ADDR + 0x80u) = PWR_CR5_R1MODE; /* reset: normal range 1 */
    return 0;
}

static void pll_to_170_mhz_from_a_24_mhz_crystal(void **state)
{
    (void)state;
    assert_true(g4_clock_init());
    assert_true(m.switched);
    /* HSE / 6 = 4 MHz, x 85 = 340 MHz, / 2 = 170 MHz. */
    assert_int_equal(RCC_PLLCFGR, RCC_PLLCFGR_SRC_HSE | (5u << RCC_PLLCFGR_M_SHIFT) |
                                      (85u << RCC_PLLCFGR_N_SHIFT) | RCC_PLLCFGR_REN);
    assert_int_equal(RCC_CFGR & (RCC_CFGR_HPRE_MASK | RCC_CFGR_PPRE_MASK), 0u); /* full speed */
    assert_int_equal(RCC_CFGR & RCC_CFGR_SWS_MASK, RCC_CFGR_SWS_PLL);
    assert_int_equal(FLASH_ACR & (FLASH_ACR_PRFTEN | FLASH_ACR_ICEN | FLASH_ACR_DCEN),
                     FLASH_ACR_PRFTEN | FLASH_ACR_ICEN | FLASH_ACR_DCEN);
}

static void missing_crystal_falls_back_to_hsi_and_says_so(void **state)
{
    (void)state;
    m.no_crystal = true;
    assert_false(g4_clock_init());
    assert_true(m.switched);
    /* HSI16 / 4 = 4 MHz: the same 170 MHz, without the crystal's accuracy. */
    assert_int_equal(RCC_PLLCFGR, RCC_PLLCFGR_SRC_HSI | (3u << RCC_PLLCFGR_M_SHIFT) |
                                      (85u << RCC_PLLCFGR_N_SHIFT) | RCC_PLLCFGR_REN);
    assert_int_equal(RCC_CR & RCC_CR_HSEON, 0u);
}

static void systick_counts_microseconds(void **state)
{
    (void)state;
    g4_systick_init();
    assert_int_equal(SYST_RVR + 1u, 170000u); /* 1 kHz at 170 MHz */
    assert_int_equal(SYST_CSR, SYST_CSR_ENABLE | SYST_CSR_TICKINT | SYST_CSR_CLKSOURCE);
    SYST_CVR = 169999u; /* just reloaded: the counter counts down from the reload value */
    uint64_t t0 = g4_time_us();
    assert_int_equal(t0, 0u);
    SYST_CVR = 169999u - 170u * 250u; /* a quarter of the first millisecond */
    SYST_CSR = SYST_CSR_ENABLE;
    assert_int_equal(g4_time_us() - t0, 250u);
    G4_SYSTICK_HANDLER();
    SYST_CVR = 169999u;
    assert_int_equal(g4_time_us() - t0, 1000u);
    g4_wait_tick(); /* the handler's tick is pending: returns at once */
    /* A wrap the handler has not seen yet (COUNTFLAG) counts as the next millisecond. */
    SYST_CSR = SYST_CSR_ENABLE | (1u << 16);
    SYST_CVR = 169999u - 170u * 10u;
    assert_int_equal(g4_time_us() - t0, 2010u);
}

static void tick_period_follows_the_node_and_time_stays_monotonic(void **state)
{
    (void)state;
    g4_systick_init();
    SYST_CVR = 169999u - 170u * 600u; /* 600 us into the first tick */
    SYST_CSR = SYST_CSR_ENABLE;
    assert_int_equal(g4_time_us(), 600u);
    assert_int_equal(g4_systick_set_period(500u), HAL_OK);
    assert_int_equal(SYST_RVR + 1u, 85000u); /* 2 kHz */
    SYST_CVR = 84999u;                       /* the hardware reloads */
    assert_int_equal(g4_time_us(), 600u);
    G4_SYSTICK_HANDLER();
    SYST_CVR = 84999u - 170u * 100u;
    assert_int_equal(g4_time_us(), 600u + 500u + 100u);
    assert_int_equal(g4_systick_set_period(500u), HAL_OK); /* same period: nothing moves */
    assert_int_equal(g4_time_us(), 1200u);
    assert_int_equal(g4_systick_set_period(50u), HAL_EINVAL);
    assert_int_equal(g4_systick_set_period(30000u), HAL_EINVAL);
    assert_int_equal(SYST_RVR + 1u, 85000u);
}

static void watchdog_timeouts(void **state)
{
    (void)state;
    assert_int_equal(g4_iwdg_start(100u), HAL_OK);
    assert_int_equal(IWDG_PR, 0u); /* LSI / 4: 8 counts per ms */
    assert_int_equal(IWDG_RLR + 1u, 800u);
    assert_int_equal(IWDG_KR, IWDG_KEY_RELOAD);
    assert_int_equal(DBGMCU_APB1FZR1 & DBGMCU_APB1FZR1_IWDG_STOP, DBGMCU_APB1FZR1_IWDG_STOP);
    assert_int_equal(g4_iwdg_start(32000u), HAL_OK);
    assert_int_equal(IWDG_PR, 6u); /* LSI / 256 */
    assert_int_equal(IWDG_RLR + 1u, 4000u);
    assert_int_equal(g4_iwdg_start(0u), HAL_EINVAL);
    assert_int_equal(g4_iwdg_start(40000u), HAL_EINVAL);
    IWDG_KR = 0u;
    g4_iwdg_kick();
    assert_int_equal(IWDG_KR, IWDG_KEY_RELOAD);
}

static void watchdog_reset_cause(void **state)
{
    (void)state;
    RCC_CSR = RCC_CSR_IWDGRSTF;
    assert_true(g4_reset_was_watchdog());
    assert_int_equal(RCC_CSR & RCC_CSR_RMVF, RCC_CSR_RMVF); /* flags cleared for next time */
    RCC_CSR = 0u;
    assert_false(g4_reset_was_watchdog());
}

#define T(f) cmocka_unit_test_setup_teardown(f, setup, NULL)

int main(void)
{
    const struct CMUnitTest tests[] = {
        T(pll_to_170_mhz_from_a_24_mhz_crystal),
        T(missing_crystal_falls_back_to_hsi_and_says_so),
        T(systick_counts_microseconds),
        T(tick_period_follows_the_node_and_time_stays_monotonic),
        T(watchdog_timeouts),
        T(watchdog_reset_cause),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
