/* Port rules shared by the simulated ports (hal/sim, hal/replay), so that a replayed node sees
 * exactly the store and filter behaviour it had in the simulation. */
#ifndef SIM_FLASH_H
#define SIM_FLASH_H

#include <stddef.h>
#include <stdint.h>

#include "hal.h"

/* Copies len bytes at off out of a store of size bytes. HAL_EINVAL when the range does not fit
 * (nothing copied). */
int sim_flash_read(const uint8_t *mem, size_t size, uint32_t off, void *buf, size_t len);

/* Programs len bytes at off as flash does: bits can only be cleared (erase sets them).
 * HAL_EINVAL when the range does not fit (nothing written). */
int sim_flash_program(uint8_t *mem, size_t size, uint32_t off, const void *buf, size_t len);

/* Checks a filter set (hal_can_filters_check) and, when it is good, installs it into dst
 * (HAL_CAN_MAX_FILTERS entries) and *ndst. On an error the old set stays. */
int sim_filters_install(hal_can_filter_t *dst, size_t *ndst, const hal_can_filter_t *src, size_t n);

#endif
