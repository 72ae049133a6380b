/* Small float helpers shared by the node core: phase wrapping and flagged clamping. */
#ifndef LEGMATH_H
#define LEGMATH_H

#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <string.h>

/* On a function the tick calls rarely (a command, a state change, a gait change): kept out of
 * line, so that inlined into the tick it does not cost the steady path registers and spills
 * (bench_node of tests/target measures it). The results are the same either way. */
#if defined(__GNUC__)
#define LM_RARE __attribute__((noinline))
#else
#define LM_RARE
#endif

/* On a function of the steady tick path that the compiler keeps out of line because it has
 * two callers: inlined, it costs no call, no spilled float registers and no argument moves
 * (bench_node measures it). The results are the same either way. */
#if defined(__GNUC__)
#define LM_HOT __attribute__((always_inline)) inline
#else
#define LM_HOT inline
#endif

/* On a small wrapper of the tick's path around a function of another unit (a generated
 * unpack): with link-time optimisation its callee is inlined into it, so that the checks its
 * caller has already made fold away. The results are the same either way. */
#if defined(__GNUC__)
#define LM_FLATTEN __attribute__((flatten))
#else
#define LM_FLATTEN
#endif

/* A condition the tick's path almost always meets: its code then falls through, and the rare
 * case takes the branch. The results are the same either way. */
#if defined(__GNUC__)
#define LM_LIKELY(c) __builtin_expect(!!(c), 1)
#else
#define LM_LIKELY(c) (c)
#endif

/* True when x is neither NaN nor +-Inf. Inline: it sits in every input check of the tick. */
static inline bool lm_is_finite(float x)
{
    return isfinite(x) != 0;
}

/* floorf(x), bit for bit (NaN, infinities and signed zeros included), through an integer
 * conversion when |x| < 2^31: two instructions on a Cortex-M4 instead of a library call. */
float lm_floor(float x);

/* ceilf(x), bit for bit but for the sign of a NaN (ceil x = -floor -x, signed zeros included):
 * lm_floor's integer path instead of a library call. */
static inline float lm_ceil(float x)
{
    return -lm_floor(-x);
}

/* Wraps x into [0, 1) (x - floorf(x), bit for bit, with the rounding to 1 wrapped to 0); a
 * non-finite x gives 0. Inline, and without lm_floor's zero and library branches: every float
 * of magnitude 2^31 or more is an integer, whose wrap is 0, as it is for NaN and Inf (the one
 * comparison refuses them all); the tick wraps several phases. tests/target/test_fast_paths
 * compares it with the x - floorf(x) form. */
static inline float lm_wrap01(float x)
{
    if (!(fabsf(x) < 2147483648.0f)) {
        return 0.0f;
    }
    float t = (float)(int32_t)x; /* exact: |x| < 2^31 */
    float r = x - (t > x ? t - 1.0f : t);
    /* Rounding may give exactly 1 (x just below an integer): the range is half-open. Adding
     * +0 turns the -0 of x = -0 into the +0 that x - floorf(x) gives, and changes nothing
     * else. */
    return r >= 1.0f ? 0.0f : r + 0.0f;
}

/* The bits of x. */
static inline uint32_t lm_bits(float x)
{
    uint32_t b;
    memcpy(&b, &x, sizeof b);
    return b;
}

/* lm_wrap01, bit for bit, in fewer instructions for x in [-1, 1), where the tick's phases and
 * their differences lie: the floor there is 0 or -1, known without the integer conversion, and
 * [+0, 1) is one unsigned comparison of the bits (below those of 1.0; -0, NaN and every
 * negative are above). About 30 bytes more per use than lm_wrap01, so for the tick's path only
 * (tests/target/test_fast_paths). */
static inline float lm_wrap01_fast(float x)
{
    uint32_t b = lm_bits(x);
    if (LM_LIKELY(b < 0x3F800000u)) {
        return x; /* lm_wrap01 adds +0, which changes nothing but a -0, and -0 is not here */
    }
    if (b > 0x80000000u && b <= 0xBF800000u) { /* [-1, 0), without -0 */
        float r = x + 1.0f; /* lm_wrap01's x - (t - 1) with t - 1 = -1: the same rounding */
        return r >= 1.0f ? 0.0f : r;
    }
    return lm_wrap01(x);
}

/* Wraps x into [-0.5, 0.5): the shortest signed distance between two phases. Non-finite: 0. */
static inline float lm_wrap_half(float x)
{
    float y = x + 0.5f;
    if (LM_LIKELY(lm_bits(y) < 0x3F800000u)) { /* [+0, 1), as in lm_wrap01_fast */
        /* What the general path gives: (y + 0) - 0.5 is y - 0.5, and it stays below 0.5 (y is
         * at most 1 - 2^-24, and from 0.5 up y - 0.5 is exact), so the check never fires. */
        return y - 0.5f;
    }
    float r = lm_wrap01(y) - 0.5f;
    return (r >= 0.5f) ? -0.5f : r;
}

/* Clamps x into [lo, hi] and sets *clamped when it had to (NaN gives lo, flagged). Inline: the
 * tracker clamps its slew and trim for every sample and tick. */
static inline float lm_clamp(float x, float lo, float hi, bool *clamped)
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

#endif
