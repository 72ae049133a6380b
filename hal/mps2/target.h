/* What the mps2-an386 runtime offers a target test or benchmark beyond cmocka.h. */
#ifndef LEG_TARGET_H
#define LEG_TARGET_H

#include <stdint.h>

/* SysTick on mps2-an386 counts at 25 MHz. Under `qemu -icount shift=0` one instruction is one
 * nanosecond of virtual time, so one count is exactly this many instructions. */
#define LEG_TARGET_TICK_HZ        25000000u
#define LEG_TARGET_INSNS_PER_TICK 40u

/* Counts since reset at LEG_TARGET_TICK_HZ (64-bit: the 24-bit SysTick extended by its
 * wrap interrupt). Never fails; monotonic. */
uint64_t leg_target_ticks(void);

/* Stack measurement: leg_target_stack_paint() fills the unused stack below the caller with a
 * pattern; leg_target_stack_used() then returns the deepest use since, in bytes (from the
 * top of the stack). Never fails; the figure is a lower bound if code ran in an interrupt. */
void leg_target_stack_paint(void);
uint32_t leg_target_stack_used(void);

#endif
