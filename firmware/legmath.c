#include "legmath.h"

#include <math.h>

float lm_wrap01(float x)
{
    if (!lm_is_finite(x)) {
        return 0.0f;
    }
    float r = x - floorf(x);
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
