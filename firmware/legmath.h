/* Small float helpers shared by the node core: phase wrapping and flagged clamping. */
#ifndef LEGMATH_H
#define LEGMATH_H

#include <math.h>
#include <stdbool.h>

/* True when x is neither NaN nor +-Inf. Inline: it sits in every input check of the tick. */
static inline bool lm_is_finite(float x)
{
    return isfinite(x) != 0;
}

/* floorf(x), bit for bit (NaN, infinities and signed zeros included), through an integer
 * conversion when |x| < 2^31: two instructions on a Cortex-M4 instead of a library call. */
float lm_floor(float x);

/* Wraps x into [0, 1); a non-finite x gives 0 (callers check finiteness first). */
float lm_wrap01(float x);

/* Wraps x into [-0.5, 0.5): the shortest signed distance between two phases. Non-finite: 0. */
float lm_wrap_half(float x);

/* Clamps x into [lo, hi] and sets *clamped when it had to (NaN gives lo, flagged). */
float lm_clamp(float x, float lo, float hi, bool *clamped);

#endif
