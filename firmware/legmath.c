#include "legmath.h"

#include <math.h>
#include <stdint.h>

float lm_floor(float x)
{
    /* Zero keeps its sign (floorf(-0) is -0); outside the int32 range, and for NaN, the
     * library decides. Inside it the truncated value is exact, and one below it when x is a
     * negative non-integer. */
    if (x == 0.0f) {
        return x;
    }
    if (!(fabsf(x) < 2147483648.0f)) {
        return floorf(x);
    }
    float t = (float)(int32_t)x;
    return t > x ? t - 1.0f : t;
}

float lm_wrap01(float x)
{
    if (!lm_is_finite(x)) {
        return 0.0f;
    }
    float r = x - lm_floor(x);
    /* x slightly below an integer rounds r up to exactly 1.0f; the range is half-open. */
    return (r >= 1.0f) ? 0.0f : r;
}

float lm_wrap_half(float x)
{
    float r = lm_wrap01(x + 0.5f) - 0.5f;
    return (r >= 0.5f) ? -0.5f : r;
}

float lm_clamp(float x, float lo, float hi, bool *clamped)
{
    if (!(x >= lo)) { /* also catches NaN */
        *clamped = true;
        return lo;
    }
    if (x > hi) {
        *clamped = true;
        return hi;
    }
    return x;
}
