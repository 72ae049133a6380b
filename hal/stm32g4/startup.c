/* Reset handler and vector table of the STM32G4 node image (RM0440 "Nested vectored interrupt
 * controller (NVIC)" lists the vectors; ARMv7-M B1.5 the exception model). */
#include <stdint.h>

#include "g4.h"
#include "stm32g4_regs.h"

/* Symbols of stm32g4.ld. */
extern uint32_t __data_load__[];
extern uint32_t __data_start__[];
extern uint32_t __data_end__[];
extern uint32_t __bss_start__[];
extern uint32_t __bss_end__[];
extern uint32_t __stack_top__[];

extern int main(void);

void Reset_Handler(void);
void g4_fault_handler(void);
void g4_nmi_handler(void);
void SysTick_Handler(void);
void FDCAN1_IT0_IRQHandler(void);
void FDCAN1_IT1_IRQHandler(void);

/* Number of 32-bit words between two linker symbols. */
static uint32_t words_between(const uint32_t *from, const uint32_t *to)
{
    return (uint32_t)(((uintptr_t)to - (uintptr_t)from) / sizeof(uint32_t));
}

void Reset_Handler(void)
{
    /* Full access to CP10/CP11 before any float instruction can run (ARMv7-M B3.2.20). */
    SCB_CPACR |= 0xFu << 20;
    __asm__ volatile("dsb\n\tisb" ::: "memory");
    const uint32_t data_words = words_between(__data_start__, __data_end__);
    for (uint32_t i = 0; i < data_words; i++) {
        __data_start__[i] = __data_load__[i];
    }
    const uint32_t bss_words = words_between(__bss_start__, __bss_end__);
    for (uint32_t i = 0; i < bss_words; i++) {
        __bss_start__[i] = 0u;
    }
    (void)main();
    /* main never returns on the board; if it does, start over cleanly. */
    SCB_AIRCR = SCB_AIRCR_SYSRESET;
    for (;;) {
    }
}

/* An unexpected exception: stop driving anything and let the watchdog reset the board
 * (outputs are off after reset, and the reset cause is reported at start-up). */
void g4_fault_handler(void)
{
    __asm__ volatile("cpsid i" ::: "memory");
    for (;;) {
    }
}

/* Flash ECC double errors raise an NMI (RM0440 "Embedded flash memory", error code
 * correction). A save cut short by a reset can leave such a double word in the parameter
 * pages; reading it must not stop the board. While the store code is reading those pages
 * (g4_params_busy) the flag is cleared and the read goes on with whatever it returned, which
 * the store's CRC then rejects. Any other NMI is a fault. */
void g4_nmi_handler(void)
{
    uint32_t eccr = FLASH_ECCR;
    if ((eccr & FLASH_ECCR_ECCD) != 0u && g4_params_busy) {
        FLASH_ECCR = eccr | FLASH_ECCR_ECCD; /* write 1 to clear */
        g4_flash_ecc_errors = g4_flash_ecc_errors + 1u;
        return;
    }
    g4_fault_handler();
}

typedef void (*g4_vector_t)(void);

/* Ten fault entries at a time: the table below lists every vector in order. */
#define F_    g4_fault_handler
#define F_X10 F_, F_, F_, F_, F_, F_, F_, F_, F_, F_

/* Cortex-M4 system exceptions, then the 102 STM32G4 interrupts (unused ones fault). */
__attribute__((section(".isr_vector"), used)) static const g4_vector_t g4_vectors[] = {
    (g4_vector_t)(uintptr_t)__stack_top__,
    Reset_Handler,
    g4_nmi_handler,
    F_, /* HardFault */
    F_, /* MemManage */
    F_, /* BusFault */
    F_, /* UsageFault */
    0,
    0,
    0,
    0,
    F_, /* SVCall */
    F_, /* DebugMonitor */
    0,
    F_, /* PendSV */
    SysTick_Handler,
    /* IRQ 0..20 */
    F_X10,
    F_X10,
    F_,
    FDCAN1_IT0_IRQHandler, /* IRQ 21 */
    FDCAN1_IT1_IRQHandler, /* IRQ 22 */
    /* IRQ 23..101 */
    F_X10,
    F_X10,
    F_X10,
    F_X10,
    F_X10,
    F_X10,
    F_X10,
    F_,
    F_,
    F_,
    F_,
    F_,
    F_,
    F_,
    F_,
    F_,
};
_Static_assert(sizeof g4_vectors / sizeof g4_vectors[0] == 16u + G4_IRQ_COUNT,
               "one vector per exception and interrupt");
