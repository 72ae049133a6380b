/* Clock tree, SysTick time base, independent watchdog and reset cause of the STM32G4 port. */
#include "g4.h"
#include "stm32g4_regs.h"

#ifndef LEG_G4_HSE_HZ
#define LEG_G4_HSE_HZ 24000000u /* NUCLEO-G431RB / NUCLEO-G474RE crystal */
#endif

/* PLL input must be 2.66..8 MHz (RM0440 "Reset and clock control", PLL); 4 MHz is used with
 * N = 85 (VCO 340 MHz) and R = 2, giving 170 MHz. */
#define PLL_IN_HZ 4000000u
_Static_assert(LEG_G4_HSE_HZ == 0u ||
                   (LEG_G4_HSE_HZ % PLL_IN_HZ == 0u && LEG_G4_HSE_HZ / PLL_IN_HZ <= 16u),
               "the HSE must be a multiple of 4 MHz (up to 48 MHz)");

/* Bounded busy-wait on a register condition: the clock hardware answers within
 * microseconds; a missing crystal must not hang the board. */
static bool wait_set(const volatile uint32_t *reg, uint32_t mask, uint32_t want)
{
    for (uint32_t i = 0; i < 2000000u; i++) {
        if ((*reg & mask) == want) {
            return true;
        }
    }
    return false;
}

bool g4_clock_init(void)
{
    /* Boost mode (range 1, R1MODE = 0) and 4 wait states are needed above 150 MHz; set both
     * before raising the clock (RM0440 "Power control", dynamic voltage scaling; "Embedded
     * flash memory", read access latency). */
    RCC_APB1ENR1 |= RCC_APB1ENR1_PWREN;
    (void)RCC_APB1ENR1;
    PWR_CR5 &= ~PWR_CR5_R1MODE;
    FLASH_ACR = (FLASH_ACR & ~FLASH_ACR_LATENCY_MASK) | 4u | FLASH_ACR_PRFTEN | FLASH_ACR_ICEN |
                FLASH_ACR_DCEN;
    (void)wait_set(&FLASH_ACR, FLASH_ACR_LATENCY_MASK, 4u);

    bool hse_ok = false;
    uint32_t src = RCC_PLLCFGR_SRC_HSI;
    uint32_t m = 16000000u / PLL_IN_HZ;
    if (LEG_G4_HSE_HZ != 0u) {
        RCC_CR |= RCC_CR_HSEON;
        hse_ok = wait_set(&RCC_CR, RCC_CR_HSERDY, RCC_CR_HSERDY);
        if (hse_ok) {
            src = RCC_PLLCFGR_SRC_HSE;
            m = LEG_G4_HSE_HZ / PLL_IN_HZ;
        } else {
            RCC_CR &= ~RCC_CR_HSEON;
        }
    }
    RCC_CR |= RCC_CR_HSION;
    (void)wait_set(&RCC_CR, RCC_CR_HSIRDY, RCC_CR_HSIRDY);

    RCC_CR &= ~RCC_CR_PLLON;
    (void)wait_set(&RCC_CR, RCC_CR_PLLRDY, 0u);
    RCC_PLLCFGR = src | ((m - 1u) << RCC_PLLCFGR_M_SHIFT) | (85u << RCC_PLLCFGR_N_SHIFT) |
                  RCC_PLLCFGR_REN; /* PLLR = 0: divide by 2 */
    RCC_CR |= RCC_CR_PLLON;
    (void)wait_set(&RCC_CR, RCC_CR_PLLRDY, RCC_CR_PLLRDY);

    /* Above 80 MHz the switch goes through AHB / 2 for at least 1 us (RM0440 "Reset and
     * clock control", system clock switch), then to full speed. */
    RCC_CFGR = (RCC_CFGR & ~(RCC_CFGR_HPRE_MASK | RCC_CFGR_PPRE_MASK)) | RCC_CFGR_HPRE_DIV2;
    RCC_CFGR = (RCC_CFGR & ~RCC_CFGR_SW_MASK) | RCC_CFGR_SW_PLL;
    (void)wait_set(&RCC_CFGR, RCC_CFGR_SWS_MASK, RCC_CFGR_SWS_PLL);
    for (volatile uint32_t i = 0; i < 200u; i++) {
    }
    RCC_CFGR &= ~RCC_CFGR_HPRE_MASK;
    return LEG_G4_HSE_HZ == 0u || hse_ok;
}

/* ---- SysTick: one interrupt per control tick, microseconds in between from its counter ---- */

#define SYSTICK_PER_US (G4_SYSCLK_HZ / 1000000u)

static volatile uint64_t g4_base_us; /* time at the last period change */
static volatile uint32_t g4_periods; /* SysTick wraps since then */
static volatile uint32_t g4_period_us = 1000u;
static volatile bool g4_tick_flag;

void G4_SYSTICK_HANDLER(void);
void G4_SYSTICK_HANDLER(void)
{
    (void)SYST_CSR; /* clears COUNTFLAG, see time_locked */
    g4_periods = g4_periods + 1u;
    g4_tick_flag = true;
}

void g4_systick_init(void)
{
    g4_base_us = 0u;
    g4_periods = 0u;
    g4_period_us = 1000u;
    SYST_RVR = SYSTICK_PER_US * 1000u - 1u;
    SYST_CVR = 0u;
    SYST_CSR = SYST_CSR_ENABLE | SYST_CSR_TICKINT | SYST_CSR_CLKSOURCE;
}

/* The time, with interrupts masked by the caller: a wrap the handler has not counted yet
 * shows as COUNTFLAG (reading CSR clears it; the pending handler still counts the wrap). */
static uint64_t time_locked(void)
{
    uint32_t periods = g4_periods;
    uint32_t count = SYST_CVR;
    if ((SYST_CSR & (1u << 16)) != 0u) {
        periods++;
        count = SYST_CVR;
    }
    uint32_t reload = SYST_RVR;
    uint32_t elapsed = count <= reload ? reload - count : 0u;
    return g4_base_us + (uint64_t)periods * g4_period_us + elapsed / SYSTICK_PER_US;
}

uint64_t g4_time_us(void)
{
    uint32_t primask;
    G4_IRQ_SAVE(primask);
    uint64_t t = time_locked();
    G4_IRQ_RESTORE(primask);
    return t;
}

int g4_systick_set_period(uint32_t period_us)
{
    if (period_us < 100u || period_us > 20000u) {
        return HAL_EINVAL;
    }
    uint32_t primask;
    G4_IRQ_SAVE(primask);
    if (period_us != g4_period_us) {
        /* Fold the time so far into the base and start the counter over: monotonic. */
        uint64_t now = time_locked();
        g4_base_us = now;
        g4_periods = 0u;
        g4_period_us = period_us;
        SYST_RVR = SYSTICK_PER_US * period_us - 1u;
        SYST_CVR = 0u; /* reloads from the new value; clears COUNTFLAG */
    }
    G4_IRQ_RESTORE(primask);
    return HAL_OK;
}

void g4_wait_tick(void)
{
    for (;;) {
        G4_IRQ_DISABLE();
        bool ticked = g4_tick_flag;
        g4_tick_flag = false;
        if (!ticked) {
            G4_WFI(); /* a pending interrupt ends it even while masked */
        }
        G4_IRQ_ENABLE();
        if (ticked) {
            return;
        }
    }
}

/* ---- independent watchdog (RM0440 "Independent watchdog (IWDG)") ---- */

#define LSI_HZ 32000u

int g4_iwdg_start(uint32_t timeout_ms)
{
    if (timeout_ms == 0u || timeout_ms > 32000u) {
        return HAL_EINVAL;
    }
    /* Smallest prescaler (4 << pr) whose 12-bit reload covers the timeout. */
    uint32_t pr = 0;
    uint32_t reload = 0;
    for (pr = 0; pr <= 6u; pr++) {
        reload = (uint32_t)(((uint64_t)timeout_ms * LSI_HZ) / ((uint64_t)1000u * (4u << pr)));
        if (reload <= 0xFFFu) {
            break;
        }
    }
    if (pr > 6u || reload == 0u) {
        return HAL_EINVAL;
    }
    DBGMCU_APB1FZR1 |= DBGMCU_APB1FZR1_IWDG_STOP; /* a debugger halt does not reset the board */
    IWDG_KR = IWDG_KEY_START;                     /* also starts the LSI */
    IWDG_KR = IWDG_KEY_UNLOCK;
    IWDG_PR = pr;
    IWDG_RLR = reload - 1u;
    if (!wait_set(&IWDG_SR, IWDG_SR_BUSY, 0u)) {
        return HAL_EIO;
    }
    IWDG_KR = IWDG_KEY_RELOAD;
    return HAL_OK;
}

void g4_iwdg_kick(void)
{
    IWDG_KR = IWDG_KEY_RELOAD;
}

bool g4_reset_was_watchdog(void)
{
    bool wd = (RCC_CSR & RCC_CSR_IWDGRSTF) != 0u;
    RCC_CSR |= RCC_CSR_RMVF;
    return wd;
}
