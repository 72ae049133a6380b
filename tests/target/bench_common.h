/* A counter for benchmarks that build for both the host and the target: on the Cortex-M4F
 * under qemu -icount it counts instructions (SysTick at 25 MHz, 40 instructions per count),
 * on the host nanoseconds of CLOCK_MONOTONIC. Benchmarks print figures; they never fail on
 * them. */
#ifndef BENCH_COMMON_H
#define BENCH_COMMON_H

#include <stdint.h>

#ifdef LEG_TARGET
#include "target.h"
#define BENCH_UNIT "instructions"
/* Raw counter reading. */
static inline uint64_t bench_now(void)
{
    return leg_target_ticks();
}
/* Raw counts to the unit above. */
static inline uint64_t bench_units(uint64_t counts)
{
    return counts * LEG_TARGET_INSNS_PER_TICK;
}
#else
#include <time.h>
#define BENCH_UNIT "ns"
static inline uint64_t bench_now(void)
{
    struct timespec ts;
    (void)clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}
static inline uint64_t bench_units(uint64_t counts)
{
    return counts;
}
#endif

/* The cost of one bench_now() pair, in counts (the smallest of many back-to-back pairs),
 * subtracted from every single-call measurement. */
static inline uint64_t bench_overhead(void)
{
    uint64_t best = UINT64_MAX;
    for (int i = 0; i < 200; i++) {
        uint64_t a = bench_now();
        uint64_t b = bench_now();
        if (b - a < best) {
            best = b - a;
        }
    }
    return best;
}

/* The cost of one bench_now() pair in units, for figures of a single call (a node tick): a
 * call's cost is its reading minus this. On the target the counter steps every 40
 * instructions and a pair costs fewer, so the smallest pair reads 0 and would leave every
 * figure about a pair high; the mean over pairs that fall at every phase of the counter's step
 * is the pair's cost (tests/target/README.md). On the host, the smallest (noise only adds). */
static inline uint64_t bench_pair_units(void)
{
#ifdef LEG_TARGET
    uint64_t sum = 0;
    for (int i = 0; i < 4000; i++) {
        uint64_t a = bench_now();
        sum += bench_now() - a;
    }
    return (bench_units(sum) + 2000u) / 4000u;
#else
    return bench_units(bench_overhead());
#endif
}

/* A single call's cost in units: the reading (counts) less the pair's cost (units), at least 0. */
static inline uint64_t bench_net(uint64_t counts, uint64_t pair_units)
{
    uint64_t u = bench_units(counts);
    return u > pair_units ? u - pair_units : 0u;
}

#endif
