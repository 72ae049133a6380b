#include "sim_flash.h"

#include <string.h>

int sim_flash_read(const uint8_t *mem, size_t size, uint32_t off, void *buf, size_t len)
{
    if (off > size || len > size - off) {
        return HAL_EINVAL;
    }
    memcpy(buf, &mem[off], len);
    return HAL_OK;
}

int sim_flash_program(uint8_t *mem, size_t size, uint32_t off, const void *buf, size_t len)
{
    if (off > size || len > size - off) {
        return HAL_EINVAL;
    }
    const uint8_t *src = buf;
    for (size_t i = 0; i < len; i++) {
        mem[off + i] &= src[i];
    }
    return HAL_OK;
}

int sim_filters_install(hal_can_filter_t *dst, size_t *ndst, const hal_can_filter_t *src, size_t n)
{
    int rc = hal_can_filters_check(src, n);
    if (rc != HAL_OK) {
        return rc;
    }
    for (size_t i = 0; i < n; i++) {
        dst[i] = src[i];
    }
    *ndst = n;
    return HAL_OK;
}
