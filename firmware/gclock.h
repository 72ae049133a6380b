/* Gait clock tracker: a continuous phase and rate estimate from GAIT_CLOCK samples that
 * arrive with jitter, loss, duplicates and reordering. Between samples the phase runs at the
 * estimated rate (dead reckoning); a sample corrects it through a bounded slew. Reception
 * delays are one-sided (a frame is never early), so the loop follows the upper envelope of the
 * phase residuals: ahead-of-estimate samples (the least delayed) pull harder than late ones.
 * Pure: time is passed in. */
#ifndef GCLOCK_H
#define GCLOCK_H

#include <stdbool.h>
#include <stdint.h>

#include "legmath.h"

/* Tuning of the tracker (node parameters; defaults from gclock_config_default). */
typedef struct gclock_config {
    float gain_ahead;   /* share of a positive residual taken per sample (0..1] */
    float gain_behind;  /* share of a negative residual taken per sample (0..1] */
    float rate_gain;    /* trim per cycle of applied correction, /s (any spacing: gclock.c) */
    float slew_max;     /* largest correction rate, cycles per second above/below the rate */
    float jump_min;     /* |residual| (cycles) at or above which a sample is a phase jump */
    float latency_s;    /* fixed delay between the master's sample and reception, seconds */
    uint32_t resync_us; /* after this silence any sequence number is accepted (restart) */
} gclock_config_t;

/* What a sample did. */
typedef enum gclock_result {
    GCLOCK_FIRST = 0,     /* first sample (or after reset): estimate set from it */
    GCLOCK_TRACKED = 1,   /* residual within bounds: corrected by slew */
    GCLOCK_JUMP = 2,      /* residual at or above jump_min, or a restart: estimate re-set */
    GCLOCK_DUPLICATE = 3, /* sequence number already seen: ignored */
    GCLOCK_STALE = 4,     /* older than the newest sample (reordered): ignored */
    GCLOCK_INVALID = 5    /* NaN/Inf or out-of-range phase or rate: ignored */
} gclock_result_t;

typedef struct gclock {
    gclock_config_t cfg;
    bool locked;
    uint16_t last_seq;
    uint16_t stale_run_seq; /* sequence of the last stale sample (restart detection) */
    uint8_t stale_run;      /* consecutive stale samples that follow one another */
    uint64_t t_ref_us;      /* time of phase_ref */
    uint64_t last_rx_us;    /* reception time of the last accepted sample */
    float phase_ref;        /* estimated phase at t_ref_us, [0, 1) */
    float rate_master;      /* the master's rate, cycles per second */
    float rate_trim;        /* learned correction added to it */
    float pending;          /* correction still to be slewed in, cycles */
    float last_residual;    /* residual of the last tracked sample, cycles */
    float rate;             /* gclock_rate's value, set wherever locked, rate_master or rate_trim
                               change: the tick reads it twice, a sample once more */
    uint8_t gait;
    uint8_t mode;
} gclock_t;

/* Default tuning: see firmware/README.md for the figures behind it. */
void gclock_config_default(gclock_config_t *cfg);

/* Resets the tracker to unlocked with the given tuning. */
void gclock_init(gclock_t *g, const gclock_config_t *cfg);

/* Runs the estimate forward to now_us (dead reckoning plus the slew); a time before the
 * reference is ignored. */
void gclock_advance(gclock_t *g, uint64_t now_us);

/* The largest rate a sample may carry, cycles per second: the GAIT_CLOCK range. */
#define GCLOCK_RATE_MAX 20.0f

/* Feeds one sample received at rx_us: phase [0,1), rate (cycles/s, 0..GCLOCK_RATE_MAX),
 * sequence, gait and mode. Returns what it did; ignored samples (GCLOCK_INVALID for a phase or
 * rate out of range, NaN or Inf) change nothing. */
gclock_result_t gclock_sample(gclock_t *g, float phase, float rate, uint16_t seq, uint8_t gait,
                              uint8_t mode, uint64_t rx_us);

/* gclock_sample for a phase and rate already known to be in range, as proto_unpack_gait_clock
 * gives them (every raw value of both: tests/target/test_fast_paths): the node's path, without
 * checking them again. Out of range the tracker's state is undefined, never an error. */
gclock_result_t gclock_sample_in_range(gclock_t *g, float phase, float rate, uint16_t seq,
                                       uint8_t gait, uint8_t mode, uint64_t rx_us);

/* Estimated phase at t_us (>= the reference time) without changing the tracker. */
float gclock_phase_at(const gclock_t *g, uint64_t t_us);

/* Estimated rate in cycles per second (master rate plus trim, at least 0; 0 when unlocked).
 * Inline: kept by the tracker as it changes (tests/target/test_fast_paths). */
static inline float gclock_rate(const gclock_t *g)
{
    return g->rate;
}

/* Microseconds since the last accepted sample (UINT64_MAX when never locked). Inline: the
 * tick asks it once. */
static inline uint64_t gclock_age_us(const gclock_t *g, uint64_t now_us)
{
    if (!g->locked) {
        return UINT64_MAX;
    }
    return now_us > g->last_rx_us ? now_us - g->last_rx_us : 0u;
}

/* Seconds from from_us to to_us (0 when to_us is not later). Through uint32 when it fits
 * (always between samples): the same float, but a single instruction instead of the 64-bit
 * conversion routine a Cortex-M4 has to call. */
static inline float gclock_seconds(uint64_t from_us, uint64_t to_us)
{
    if (to_us <= from_us) {
        return 0.0f;
    }
    uint64_t d = to_us - from_us;
    return (d <= UINT32_MAX ? (float)(uint32_t)d : (float)d) * 1e-6f;
}

/* gclock_advance, inline: the tick runs it once (node_decide), as does every sample; out of
 * line it cost a call and the reloads of the tracker's address (bench_node). */
static LM_HOT void gclock_advance_inline(gclock_t *g, uint64_t now_us)
{
    if (!g->locked || now_us <= g->t_ref_us) {
        return;
    }
    float dt = gclock_seconds(g->t_ref_us, now_us);
    float step_max = g->cfg.slew_max * dt;
    bool clamped = false;
    float corr = lm_clamp(g->pending, -step_max, step_max, &clamped);
    g->pending -= corr;
    g->phase_ref = lm_wrap01_fast(g->phase_ref + gclock_rate(g) * dt + corr);
    g->t_ref_us = now_us;
}

#endif
