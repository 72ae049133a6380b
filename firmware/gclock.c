/* Gait clock tracker (see gclock.h). */
#include "gclock.h"

#include <stddef.h>

#include "legmath.h"

#define GCLOCK_TRIM_MAX 0.05f /* |trim| bound, cycles per second: crystals are far better */

void gclock_config_default(gclock_config_t *cfg)
{
    cfg->gain_ahead = 0.7f;
    cfg->gain_behind = 0.005f;
    cfg->rate_gain = 0.1f;
    cfg->slew_max = 0.1f;
    cfg->jump_min = 0.1f;
    cfg->latency_s = 115e-6f;
    cfg->resync_us = 250000u;
}

void gclock_init(gclock_t *g, const gclock_config_t *cfg)
{
    gclock_t z = {0};
    *g = z;
    g->cfg = *cfg;
}

/* The rate gclock_rate returns, from the fields it depends on. */
static void set_rate(gclock_t *g)
{
    float r = g->rate_master + g->rate_trim;
    g->rate = !g->locked ? 0.0f : (r < 0.0f ? 0.0f : r);
}

void gclock_advance(gclock_t *g, uint64_t now_us)
{
    gclock_advance_inline(g, now_us);
}

float gclock_phase_at(const gclock_t *g, uint64_t t_us)
{
    if (!g->locked) {
        return 0.0f;
    }
    float dt = gclock_seconds(g->t_ref_us, t_us);
    float step_max = g->cfg.slew_max * dt;
    bool clamped = false;
    float corr = lm_clamp(g->pending, -step_max, step_max, &clamped);
    return lm_wrap01(g->phase_ref + gclock_rate(g) * dt + corr);
}

static void relock(gclock_t *g, float phase, float rate, uint64_t rx_us)
{
    g->locked = true;
    g->t_ref_us = rx_us;
    g->phase_ref = lm_wrap01(phase + rate * g->cfg.latency_s);
    g->rate_master = rate;
    g->rate_trim = 0.0f;
    g->pending = 0.0f;
    g->last_residual = 0.0f;
    set_rate(g);
}

gclock_result_t gclock_sample(gclock_t *g, float phase, float rate, uint16_t seq, uint8_t gait,
                              uint8_t mode, uint64_t rx_us)
{
    /* The ranges refuse NaN and Inf themselves (every comparison with NaN is false, and both
     * bounds of each are finite): no finiteness test of its own (tests/target/test_fast_paths). */
    if (!(phase >= 0.0f && phase < 1.0f && rate >= 0.0f && rate <= GCLOCK_RATE_MAX)) {
        return GCLOCK_INVALID;
    }
    return gclock_sample_in_range(g, phase, rate, seq, gait, mode, rx_us);
}

gclock_result_t gclock_sample_in_range(gclock_t *g, float phase, float rate, uint16_t seq,
                                       uint8_t gait, uint8_t mode, uint64_t rx_us)
{
    bool restart = false;
    if (g->locked) {
        uint16_t d = (uint16_t)(seq - g->last_seq);
        bool silent = rx_us > g->last_rx_us && rx_us - g->last_rx_us >= g->cfg.resync_us;
        if (d == 0u && !silent) {
            return GCLOCK_DUPLICATE;
        }
        if (d >= 0x8000u && !silent) {
            /* Three stale samples in sequence are a master that restarted its counter. */
            bool follows = g->stale_run > 0u && (uint16_t)(seq - g->stale_run_seq) == 1u;
            g->stale_run = follows ? (uint8_t)(g->stale_run + 1u) : 1u;
            g->stale_run_seq = seq;
            if (g->stale_run < 3u) {
                return GCLOCK_STALE;
            }
            restart = true;
        }
        restart = restart || silent;
    }
    g->stale_run = 0;
    g->last_seq = seq;
    g->last_rx_us = rx_us;
    bool first = !g->locked;
    g->gait = gait;
    g->mode = mode;
    if (first || restart) {
        relock(g, phase, rate, rx_us);
        return first ? GCLOCK_FIRST : GCLOCK_JUMP;
    }
    gclock_advance_inline(g, rx_us);
    float predicted = lm_wrap01_fast(g->phase_ref + g->pending);
    float residual = lm_wrap_half(phase + rate * g->cfg.latency_s - predicted);
    float mag = residual < 0.0f ? -residual : residual;
    if (mag >= g->cfg.jump_min) {
        relock(g, phase, rate, rx_us);
        return GCLOCK_JUMP;
    }
    if (rate != g->rate_master) {
        g->rate_master = rate; /* the master changed speed: feed forward, keep the trim */
    }
    float gain = residual > 0.0f ? g->cfg.gain_ahead : g->cfg.gain_behind;
    g->pending += gain * residual;
    /* The trim takes a share of the correction itself, with no factor for the spacing: a rate
     * error e leaves e x spacing of residual per sample, so the corrections sum to e per second
     * at any sample rate, after a loss gap as well (a longer gap, a larger residual). Scaled by
     * the spacing the trim would learn twice as fast at 50 Hz and half as fast at 200 Hz;
     * divided by it, the other way round (test_gclock). */
    bool clamped = false;
    g->rate_trim = lm_clamp(g->rate_trim + g->cfg.rate_gain * gain * residual, -GCLOCK_TRIM_MAX,
                            GCLOCK_TRIM_MAX, &clamped);
    set_rate(g);
    g->last_residual = residual;
    return GCLOCK_TRACKED;
}
