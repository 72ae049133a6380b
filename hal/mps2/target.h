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

#endif
