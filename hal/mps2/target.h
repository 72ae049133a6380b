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

/* Statistical profiler: the CMSDK TIMER0 of mps2-an386 interrupts every period_insns
 * instructions (under -icount) and records the interrupted program counter, up to
 * LEG_TARGET_PROFILE_MAX samples. leg_target_profile_dump() prints them as "profile-pc 0x..."
 * lines for hal/mps2/profile-report, which names the functions. Never fails; samples past the
 * buffer are counted, not kept. */
#define LEG_TARGET_PROFILE_MAX 8192u
void leg_target_profile_start(uint32_t period_insns);
void leg_target_profile_stop(void);
void leg_target_profile_dump(void);

#endif
