/* The cheaper forms the node tick uses give the very results of the forms they replace:
 *   - lm_floor against floorf (bit for bit, over a sweep of float bit patterns and the edge
 *     values; on the target against newlib's floorf, on the host against glibc's);
 *   - gait_available against gait_lookup's status;
 *   - gait_transition_start_leg against gait_transition_steps followed by
 *     gait_transition_plan_leg;
 *   - the tracker's phase_ref right after gclock_advance(now) against gclock_phase_at(now);
 *   - the trajectory's command, configuration and timing checks, whose ranges refuse NaN and
 *     Inf themselves, against the forms with a finiteness test per field;
 *   - gait_leg_timing and gait_stage_of, which wrap the step phase once, against the forms
 *     that wrapped it twice (bit for bit);
 *   - the inline lm_wrap01, lm_wrap01_fast and lm_wrap_half against x - floorf(x), lm_ceil
 *     against ceilf;
 *   - gait_build, one pass over the table that does not wrap the triggers for offset 0,
 *     against gait_lookup, gait_set_duty and a wrap of every trigger (the gait's bytes, its
 *     padding included); that everything it builds passes gait_check; and
 *     gait_transition_start_leg_built, whose K is set a tick later, against
 *     gait_transition_start_leg on such gaits (the timing at u = 0 before K is set, the
 *     plan after);
 *   - gait_transition_steps, one ceil after its loop, against a ceilf per leg, and the
 *     plans' shifts against lm_wrap_half;
 *   - node_step_toward, one comparison for an uncut step, against the three-comparison form;
 *   - gclock_sample's range check without finiteness tests against the form with them, and
 *     every phase and rate proto_unpack_gait_clock gives in the ranges of that check, which
 *     the node's gclock_sample_in_range does not repeat;
 *   - traj_update's command check, run only when the command's bits change, against the
 *     status of a check every tick;
 *   - traj_step, traj_update without its configuration and timing checks, against
 *     traj_update on gait_leg_timing's timings (which always pass the check);
 *   - the transfer's landing point kept while its inputs keep their bits, against computing
 *     it in every tick;
 *   - leg_ik_solve_sealed, which takes the caller's word for the seal, against leg_ik_solve
 *     (status and angles bit for bit) on sealed geometries over a grid of goals, out of reach
 *     and non-finite ones included;
 *   - node_telemetry_pack_foot and node_telemetry_pack_leg_state, which clamp the foot offsets
 *     and the joint angles only when the pack refuses them, against the forms that clamped
 *     them first (frames and refusals);
 *   - gait_build_over, which leaves the legs past the leg count as an earlier build left
 *     them, against gait_build (the gait's bytes), over chains of builds into one gait. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <float.h>
#include <math.h>
#include <string.h>

#include "gait.h"
#include "gait_transition.h"
#include "gclock.h"
#include "leg_ik.h"
#include "legmath.h"
#include "legproto.h"
#include "node_leg.h"
#include "node_svc.h"
#include "traj.h"

static uint32_t bits_of(float x)
{
    uint32_t u;
    memcpy(&u, &x, sizeof u);
    return u;
}

static float float_of(uint32_t u)
{
    float x;
    memcpy(&x, &u, sizeof x);
    return x;
}

static void floor_matches_floorf(void **state)
{
    (void)state;
    const float edges[] = {
        0.0f,           -0.0f,        0.5f,        -0.5f,         1.0f,           -1.0f,
        0.99999994f,    -0.99999994f, 1.00000012f, -1.00000012f,  8388607.5f,     -8388607.5f,
        8388608.0f,     -8388608.0f,  16777217.0f, 2147483520.0f, -2147483520.0f, 2147483648.0f,
        -2147483648.0f, 1e30f,        -1e30f,      1e-40f,        -1e-40f,        INFINITY,
        -INFINITY,      3.5f,         -3.5f,       -2.0f};
    unsigned n = 0;
    for (unsigned i = 0; i < sizeof edges / sizeof edges[0]; i++) {
        assert_int_equal(bits_of(lm_floor(edges[i])), bits_of(floorf(edges[i])));
        n++;
    }
    assert_true(isnan(lm_floor(NAN)));
    /* Every sign and exponent, mantissas spread by an odd stride. */
    uint32_t stride = 2654435761u / (uint32_t)LEG_TEST_SCALE | 1u;
    uint32_t count = 4000000u / (uint32_t)LEG_TEST_SCALE;
    uint32_t u = 12345u;
    for (uint32_t i = 0; i < count; i++, u += stride) {
        float x = float_of(u);
        if (isnan(x)) {
            continue;
        }
        if (bits_of(lm_floor(x)) != bits_of(floorf(x))) {
            fail_msg("lm_floor(0x%08lx) differs from floorf", (unsigned long)u);
        }
        n++;
    }
    /* Dense near the phases the node wraps. */
    for (int32_t i = -200000 / LEG_TEST_SCALE; i < 200000 / LEG_TEST_SCALE; i++) {
        float x = (float)i * 1.0e-4f * (float)LEG_TEST_SCALE;
        assert_int_equal(bits_of(lm_floor(x)), bits_of(floorf(x)));
        float w = lm_wrap01(x);
        assert_true(w >= 0.0f && w < 1.0f);
        n++;
    }
    print_message("lm_floor: %lu values bit-identical to floorf\n", (unsigned long)n);
}

static void available_matches_lookup(void **state)
{
    (void)state;
    unsigned ok = 0;
    unsigned n = 0;
    for (int id = -1; id <= (int)GAIT_ID_COUNT; id++) {
        for (unsigned legs = 0; legs <= GAIT_MAX_LEGS + 1u; legs++) {
            for (int waves = -4; waves <= 4; waves++) {
                gait_t g;
                gait_status_t want = gait_lookup((gait_id_t)id, (uint8_t)legs, (int8_t)waves, &g);
                gait_status_t got = gait_available((gait_id_t)id, (uint8_t)legs, (int8_t)waves);
                assert_int_equal(got, want);
                ok += want == GAIT_OK ? 1u : 0u;
                n++;
            }
        }
    }
    assert_true(ok > 100u); /* the sweep covers gaits that exist, not only refusals */
    print_message("gait_available: %u argument sets, %u available, all as gait_lookup\n", n, ok);
}

static void start_leg_matches_steps_and_plan(void **state)
{
    (void)state;
    const uint8_t counts[] = {2u, 4u, 6u, 8u, 12u};
    unsigned n = 0;
    for (unsigned c = 0; c < sizeof counts; c++) {
        for (int ia = 0; ia < (int)GAIT_ID_COUNT; ia++) {
            for (int ib = 0; ib < (int)GAIT_ID_COUNT; ib++) {
                gait_t a;
                gait_t b;
                if (gait_lookup((gait_id_t)ia, counts[c], 1, &a) != GAIT_OK ||
                    gait_lookup((gait_id_t)ib, counts[c], 1, &b) != GAIT_OK) {
                    continue;
                }
                if (ib % 3 == 0) {
                    (void)gait_set_duty(&b, 0.55f);
                }
                for (uint8_t leg = 0; leg <= counts[c]; leg++) {
                    float phase = 0.137f * (float)(leg + ia) - 0.3f;
                    gait_transition_leg_t want;
                    gait_transition_leg_t got;
                    memset(&want, 0xA5, sizeof want);
                    memset(&got, 0xA5, sizeof got);
                    uint8_t k = gait_transition_steps(&a, &b);
                    gait_status_t sw = gait_transition_plan_leg(&a, &b, leg, phase, k, &want);
                    gait_status_t sg = gait_transition_start_leg(&a, &b, leg, phase, &got);
                    assert_int_equal(sg, sw);
                    assert_memory_equal(&got, &want, sizeof got);
                    n++;
                }
            }
        }
    }
    /* Refusals: a bad gait, different leg counts, a non-finite phase. */
    gait_t a;
    gait_t b;
    gait_transition_leg_t out;
    assert_int_equal(gait_lookup(GAIT_WALK, 4u, 1, &a), GAIT_OK);
    assert_int_equal(gait_lookup(GAIT_TRIPOD, 6u, 1, &b), GAIT_OK);
    assert_int_equal(gait_transition_start_leg(&a, &b, 0u, 0.0f, &out), GAIT_ERR_MISMATCH);
    assert_int_equal(gait_transition_start_leg(&a, &a, 0u, NAN, &out), GAIT_ERR_PHASE);
    assert_int_equal(gait_transition_start_leg(&a, &a, 4u, 0.0f, &out), GAIT_ERR_LEG);
    assert_int_equal(gait_transition_start_leg(NULL, &a, 0u, 0.0f, &out), GAIT_ERR_NULL);
    a.legs[1].duty = 0.0f;
    assert_int_equal(gait_transition_start_leg(&a, &a, 0u, 0.0f, &out),
                     gait_transition_plan_leg(&a, &a, 0u, 0.0f, 1u, &out));
    assert_true(n > 500u);
    print_message("gait_transition_start_leg: %u plans identical to steps + plan_leg\n", n);
}

/* node_decide takes the tick's phase as phase_ref right after gclock_advance(now) (0 when
 * unlocked) instead of calling gclock_phase_at(now): the same float, for trackers fed jittered,
 * lost, jumping and late-stamped samples (a reception stamp after the tick's time). */
static void phase_ref_after_advance_is_phase_at(void **state)
{
    (void)state;
    uint64_t rng = 99u;
    unsigned n = 0;
    for (unsigned run = 0; run < 40u; run++) {
        gclock_config_t cfg;
        gclock_config_default(&cfg);
        gclock_t g;
        gclock_init(&g, &cfg);
        float rate = 0.3f + 0.1f * (float)run;
        uint64_t now = 1000u * run;
        uint16_t seq = 0;
        for (unsigned t = 0; t < 4000u / (unsigned)LEG_TEST_SCALE + 50u; t++) {
            now += 1000u;
            rng = rng * 6364136223846793005ull + 1442695040888963407ull;
            uint32_t r = (uint32_t)(rng >> 33);
            if (t % 10u == 0u && r % 5u != 0u) {
                float phase = rate * (float)now * 1e-6f + (r % 97u == 0u ? 0.3f : 0.0f);
                phase -= floorf(phase);
                /* stamped up to 3 ms late, or 0.5 ms after the tick's time */
                uint64_t rx = r % 11u == 0u ? now + 500u : now - (uint64_t)(r % 3000u);
                (void)gclock_sample(&g, phase, rate, seq++, 1u, 1u, rx);
            }
            gclock_advance(&g, now);
            float want = gclock_phase_at(&g, now);
            float got = g.locked ? g.phase_ref : 0.0f;
            if (bits_of(got) != bits_of(want)) {
                fail_msg("run %u tick %u: phase_ref %.9g, gclock_phase_at %.9g", run, t,
                         (double)got, (double)want);
            }
            n++;
        }
    }
    print_message("gclock: %u ticks, phase_ref after advance identical to phase_at\n", n);
}

/* Values around every bound the trajectory's checks test, and the non-finite ones. */
static const float check_edges[] = {
    0.0f,        -0.0f,       1e-45f,      -1e-45f,    0.25f,       -0.25f,     1.0f,
    -1.0f,       0.99999994f, 1.00000012f, 10.0f,      -10.0f,      9.9999990f, 10.000001f,
    -10.000001f, 100.0f,      -100.0f,     100.00001f, -100.00001f, 1e30f,      -1e30f,
    FLT_MAX,     -FLT_MAX,    INFINITY,    -INFINITY,  NAN,         -NAN};
#define N_EDGES (sizeof check_edges / sizeof check_edges[0])

/* The forms traj.c used before its checks relied on comparisons refusing NaN and Inf. */
static traj_status_t ref_cmd_check(const traj_cmd_t *cmd)
{
    if (!isfinite(cmd->vx) || !isfinite(cmd->vy) || !isfinite(cmd->yaw_rate) ||
        !isfinite(cmd->body_height) || !isfinite(cmd->step_height)) {
        return TRAJ_ERR_COMMAND;
    }
    if (fabsf(cmd->vx) > 10.0f || fabsf(cmd->vy) > 10.0f || fabsf(cmd->yaw_rate) > 10.0f ||
        !(cmd->body_height > 0.0f) || cmd->body_height > 10.0f || cmd->step_height < 0.0f ||
        cmd->step_height > 10.0f) {
        return TRAJ_ERR_COMMAND;
    }
    return TRAJ_OK;
}

static bool ref_config_ok(const traj_leg_config_t *cfg)
{
    return isfinite(cfg->neutral[0]) && isfinite(cfg->neutral[1]) &&
           fabsf(cfg->neutral[0]) <= 100.0f && fabsf(cfg->neutral[1]) <= 100.0f &&
           isfinite(cfg->height_rate_max) && cfg->height_rate_max > 0.0f;
}

static bool ref_timing_ok(const gait_timing_t *tm, float period_s, float dt_s)
{
    return isfinite(tm->step_phase) && isfinite(tm->duty) && tm->duty > 0.0f && tm->duty <= 1.0f &&
           isfinite(tm->step_cycles) && tm->step_cycles > 0.0f && isfinite(tm->progress) &&
           tm->progress >= 0.0f && tm->progress <= 1.0f &&
           (tm->stage == GAIT_STAGE_SUPPORT || tm->stage == GAIT_STAGE_TRANSFER) &&
           isfinite(period_s) && period_s > 0.0f && isfinite(dt_s) && dt_s >= 0.0f && dt_s <= 1.0f;
}

static uint32_t lcg(uint32_t *x)
{
    *x = *x * 1664525u + 1013904223u;
    return *x;
}

/* A value for field tests: mostly an edge, sometimes any bit pattern. */
static float pick(uint32_t *x)
{
    uint32_t r = lcg(x);
    return (r >> 28) < 12u ? check_edges[(r >> 8) % N_EDGES] : float_of(lcg(x));
}

/* gclock_rate as it was computed from the tracker's fields on every call. */
static float ref_rate(const gclock_t *g)
{
    if (!g->locked) {
        return 0.0f;
    }
    float r = g->rate_master + g->rate_trim;
    return r < 0.0f ? 0.0f : r;
}

/* The tracker keeps gclock_rate's value as its fields change: after every sample (taken,
 * jumped, refused as duplicate, stale or invalid) and advance, over rate changes, rates at 0
 * with a trim that would make them negative, a master restart and silences, bit for bit. */
static void rate_kept_matches_computed(void **state)
{
    (void)state;
    uint32_t x = 5u;
    unsigned n = 0;
    unsigned zero = 0;
    for (unsigned run = 0; run < 30u; run++) {
        gclock_config_t cfg;
        gclock_config_default(&cfg);
        cfg.rate_gain = run % 2u == 0u ? 0.1f : 1.0f;
        gclock_t g;
        gclock_init(&g, &cfg);
        assert_int_equal(bits_of(gclock_rate(&g)), bits_of(ref_rate(&g)));
        uint64_t now = 0;
        uint16_t seq = (uint16_t)(lcg(&x) >> 16);
        float rate = 0.0f;
        float phase = 0.0f;
        for (unsigned t = 0; t < 6000u / (unsigned)LEG_TEST_SCALE + 300u; t++) {
            now += 1000u + (lcg(&x) >> 31) * 400000u * ((lcg(&x) >> 26) == 0u);
            if (t % 7u == 0u) {
                uint32_t r = lcg(&x);
                if (r % 13u == 0u) {
                    rate = (r >> 8) % 3u == 0u ? 0.0f : (float)((r >> 8) % 2000u) * 1e-2f;
                }
                phase = phase + rate * 0.007f + ((r >> 4) % 9u == 0u ? 0.01f : 0.0f);
                phase -= floorf(phase);
                float ph = (r >> 12) % 29u == 0u ? pick(&x) : phase;
                float rt = (r >> 12) % 31u == 0u ? pick(&x) : rate;
                uint16_t sq = (r >> 20) % 17u == 0u ? (uint16_t)(seq - 3u) : seq++;
                (void)gclock_sample(&g, ph, rt, sq, 1u, 1u, now - (r % 2000u));
                assert_int_equal(bits_of(gclock_rate(&g)), bits_of(ref_rate(&g)));
                n++;
            }
            gclock_advance(&g, now);
            assert_int_equal(bits_of(gclock_rate(&g)), bits_of(ref_rate(&g)));
            zero += g.locked && gclock_rate(&g) == 0.0f;
            n++;
        }
    }
    assert_true(zero > 0u);
    print_message("gclock_rate: %u samples and advances (%u at a rate of 0), the value computed "
                  "from the fields\n",
                  n, zero);
}

/* traj_cmd_check, traj_leg_init's configuration check and traj_update's timing check accept
 * exactly what the forms with a finiteness test per field accepted. */
static void traj_checks_match_finite_forms(void **state)
{
    (void)state;
    const traj_cmd_t good = {0.1f, -0.05f, 0.2f, 0.28f, 0.05f};
    const traj_leg_config_t cfg_ok = {{0.1f, 0.15f}, 0.1f};
    unsigned n = 0;
    unsigned refused = 0;
    /* one field at a time over the edges, then all at once from the mix */
    uint32_t x = 7u;
    for (unsigned i = 0; i < 5u * N_EDGES + 200000u / (unsigned)LEG_TEST_SCALE; i++) {
        traj_cmd_t c = good;
        float *f[5] = {&c.vx, &c.vy, &c.yaw_rate, &c.body_height, &c.step_height};
        if (i < 5u * N_EDGES) {
            *f[i / N_EDGES] = check_edges[i % N_EDGES];
        } else {
            for (unsigned k = 0; k < 5u; k++) {
                *f[k] = (lcg(&x) & 3u) == 0u ? pick(&x) : *f[k];
            }
        }
        traj_status_t want = ref_cmd_check(&c);
        assert_int_equal(traj_cmd_check(&c), want);
        refused += want != TRAJ_OK;
        n++;
    }
    for (unsigned i = 0; i < 3u * N_EDGES + 100000u / (unsigned)LEG_TEST_SCALE; i++) {
        traj_leg_config_t cfg = cfg_ok;
        float *f[3] = {&cfg.neutral[0], &cfg.neutral[1], &cfg.height_rate_max};
        if (i < 3u * N_EDGES) {
            *f[i / N_EDGES] = check_edges[i % N_EDGES];
        } else {
            for (unsigned k = 0; k < 3u; k++) {
                *f[k] = (lcg(&x) & 3u) == 0u ? pick(&x) : *f[k];
            }
        }
        traj_leg_t st;
        traj_status_t got = traj_leg_init(&st, &cfg, &good);
        assert_int_equal(got, ref_config_ok(&cfg) ? TRAJ_OK : TRAJ_ERR_CONFIG);
        refused += got != TRAJ_OK;
        n++;
    }
    for (unsigned i = 0; i < 7u * N_EDGES + 200000u / (unsigned)LEG_TEST_SCALE; i++) {
        gait_timing_t tm = {0.3f, 0.75f, 1.0f, GAIT_STAGE_SUPPORT, 0.2f};
        float period = 1.0f;
        float dt = 0.001f;
        float *f[7] = {&tm.step_phase, &tm.duty, &tm.step_cycles, &tm.progress, &period, &dt, NULL};
        unsigned which = i < 7u * N_EDGES ? i / N_EDGES : 7u;
        if (which < 6u) {
            *f[which] = check_edges[i % N_EDGES];
        } else if (which == 6u) {
            tm.stage = (gait_stage_t)(i % N_EDGES % 3u); /* 2: no such stage */
        } else {
            for (unsigned k = 0; k < 6u; k++) {
                *f[k] = (lcg(&x) & 3u) == 0u ? pick(&x) : *f[k];
            }
        }
        traj_leg_t st;
        assert_int_equal(traj_leg_init(&st, &cfg_ok, &good), TRAJ_OK);
        float foot[3];
        traj_status_t got = traj_update(&st, &cfg_ok, &tm, &good, period, dt, foot);
        bool ok = ref_timing_ok(&tm, period, dt);
        assert_true(ok ? got == TRAJ_OK : got == TRAJ_ERR_TIMING);
        refused += !ok;
        n++;
    }
    assert_true(refused > n / 4u && refused < n); /* both answers well covered */
    print_message("traj checks: %u commands, configurations and timings, %u refused, all as the "
                  "finite-test forms\n",
                  n, refused);
}

/* gait_stage_of and gait_leg_timing as they were before the step phase stopped being wrapped
 * twice and the duty check lost its finiteness test. */
static gait_stage_t ref_stage_of(float step_phase, float duty, float *progress)
{
    float s = lm_wrap01(isfinite(step_phase) ? step_phase : 0.0f);
    float p;
    gait_stage_t stage;
    if (!(duty < 1.0f)) {
        stage = GAIT_STAGE_SUPPORT;
        p = s;
    } else {
        float d = (duty > 0.0f) ? duty : 0.0f;
        float transfer = 1.0f - d;
        if (s < transfer) {
            stage = GAIT_STAGE_TRANSFER;
            p = s / transfer;
        } else {
            stage = GAIT_STAGE_SUPPORT;
            p = (d > 0.0f) ? (s - transfer) / d : 0.0f;
        }
    }
    if (progress != NULL) {
        *progress = (p < 1.0f) ? ((p > 0.0f) ? p : 0.0f) : 0.99999994f;
    }
    return stage;
}

static void ref_leg_timing(gait_leg_t leg, float phase, gait_timing_t *out)
{
    out->step_phase = lm_wrap01((isfinite(phase) ? phase : 0.0f) - leg.trigger);
    bool duty_ok = isfinite(leg.duty) && leg.duty > 0.0f && leg.duty <= 1.0f;
    out->duty = duty_ok ? leg.duty : 1.0f;
    out->step_cycles = 1.0f;
    out->stage = ref_stage_of(out->step_phase, out->duty, &out->progress);
}

/* A phase, trigger or duty: edges, sweeps through [0, 1) and its neighbours, any bits. */
static float timing_value(uint32_t *x)
{
    uint32_t r = lcg(x) >> 24;
    if (r < 64u) {
        return check_edges[lcg(x) % N_EDGES];
    }
    if (r < 224u) {
        return (float)(lcg(x) % 3000001u) * 1e-6f - 1.0f; /* [-1, 2] */
    }
    return float_of(lcg(x));
}

static void leg_timing_matches_twice_wrapped(void **state)
{
    (void)state;
    uint32_t x = 11u;
    unsigned n = 0;
    unsigned transfer = 0;
    for (unsigned i = 0; i < 2000000u / (unsigned)LEG_TEST_SCALE; i++) {
        gait_leg_t leg = {timing_value(&x), timing_value(&x)};
        if ((i & 3u) != 0u) {
            leg.trigger = lm_wrap01(leg.trigger); /* as gaits hold them */
        }
        if ((i & 1u) != 0u) {
            leg.duty = 0.3f + 0.7f * (float)(lcg(&x) % 1001u) / 1000.0f;
        }
        float phase = timing_value(&x);
        gait_timing_t want;
        gait_timing_t got;
        memset(&want, 0xA5, sizeof want);
        memset(&got, 0xA5, sizeof got);
        ref_leg_timing(leg, phase, &want);
        gait_leg_timing(leg, phase, &got);
        assert_memory_equal(&got, &want, sizeof got);
        float pw = -1.0f;
        float pg = -2.0f;
        assert_int_equal(gait_stage_of(phase, leg.duty, &pg), ref_stage_of(phase, leg.duty, &pw));
        assert_int_equal(bits_of(pg), bits_of(pw));
        transfer += got.stage == GAIT_STAGE_TRANSFER;
        n++;
    }
    assert_true(transfer > n / 8u);
    print_message("gait_leg_timing, gait_stage_of: %u timings identical to the twice-wrapped "
                  "forms (%u in transfer)\n",
                  n, transfer);
}

/* lm_wrap01 and lm_wrap_half as they were: x - floorf(x) after a finiteness test. */
static float ref_wrap01(float x)
{
    if (!isfinite(x)) {
        return 0.0f;
    }
    float r = x - floorf(x);
    return (r >= 1.0f) ? 0.0f : r;
}

static float ref_wrap_half(float x)
{
    float r = ref_wrap01(x + 0.5f) - 0.5f;
    return (r >= 0.5f) ? -0.5f : r;
}

static void wrap_check(float x)
{
    if (bits_of(lm_wrap01(x)) != bits_of(ref_wrap01(x)) ||
        bits_of(lm_wrap01_fast(x)) != bits_of(ref_wrap01(x)) ||
        bits_of(lm_wrap_half(x)) != bits_of(ref_wrap_half(x))) {
        fail_msg("wrap of 0x%08lx differs from the floorf form", (unsigned long)bits_of(x));
    }
    float c = lm_ceil(x);
    float want = ceilf(x);
    if (isnan(want) ? !isnan(c) : bits_of(c) != bits_of(want)) {
        fail_msg("lm_ceil(0x%08lx) differs from ceilf", (unsigned long)bits_of(x));
    }
}

/* The inline lm_wrap01 (no finiteness test, no floor call), lm_wrap01_fast (no conversion in
 * [-1, 1)), lm_wrap_half and lm_ceil against x - floorf(x), its half-cycle form and ceilf: bit
 * for bit, signed zeros included. */
static void wrap_matches_floorf_form(void **state)
{
    (void)state;
    unsigned n = 0;
    for (unsigned i = 0; i < N_EDGES; i++) {
        wrap_check(check_edges[i]);
        n++;
    }
    const float more[] = {-0.0f,          -1e-40f,       1e-40f,         -1e-9f,
                          0.99999994f,    -0.99999994f,  -1.00000012f,   2147483520.0f,
                          -2147483520.0f, 2147483648.0f, -2147483648.0f, 8388607.5f,
                          -8388607.5f,    -0.50000006f,  0.49999997f,    -0.49999997f,
                          0.5f,           -0.5f,         1.5f,           -1.5f};
    for (unsigned i = 0; i < sizeof more / sizeof more[0]; i++) {
        wrap_check(more[i]);
        n++;
    }
    uint32_t stride = 2654435761u / (uint32_t)LEG_TEST_SCALE | 1u;
    uint32_t count = 4000000u / (uint32_t)LEG_TEST_SCALE;
    uint32_t u = 777u;
    for (uint32_t i = 0; i < count; i++, u += stride) {
        wrap_check(float_of(u));
        n++;
    }
    /* Dense around the phases the tick wraps, and one ulp either side of every integer
     * -64..64. */
    for (int32_t i = -300000 / LEG_TEST_SCALE; i < 300000 / LEG_TEST_SCALE; i++) {
        wrap_check((float)i * 1.0e-5f * (float)LEG_TEST_SCALE);
        n++;
    }
    /* The fast paths' ranges, [-1, 0) and [0, 1) of x and of x + 0.5: both ends of every
     * binade in them (the 64 lowest and highest significands, both signs), and a stride over
     * all of their bit patterns. */
    for (uint32_t e = 0; e <= 127u; e++) {
        for (uint32_t m = 0; m < 64u; m++) {
            uint32_t lo = (e << 23) | m;
            uint32_t hi = (e << 23) | (0x7FFFFFu - m);
            wrap_check(float_of(lo));
            wrap_check(float_of(hi));
            wrap_check(float_of(lo | 0x80000000u));
            wrap_check(float_of(hi | 0x80000000u));
            n += 4u;
        }
    }
    for (uint32_t b = 0; b < 0x3F800000u; b += 0x3F800000u / (200000u / (uint32_t)LEG_TEST_SCALE)) {
        wrap_check(float_of(b));
        wrap_check(float_of(b | 0x80000000u));
        n += 2u;
    }
    for (int32_t k = -64; k <= 64; k++) {
        float x = (float)k;
        wrap_check(nextafterf(x, -INFINITY));
        wrap_check(x);
        wrap_check(nextafterf(x, INFINITY));
        n += 3u;
    }
    print_message("lm_wrap01, lm_wrap01_fast, lm_wrap_half, lm_ceil: %u values bit-identical to "
                  "the floorf and "
                  "ceilf forms\n",
                  n);
}

/* gait_transition_steps as it was: a ceilf per leg. */
static uint8_t ref_steps(const gait_t *a, const gait_t *b)
{
    if (gait_check(a) != GAIT_OK || gait_check(b) != GAIT_OK || a->leg_count != b->leg_count) {
        return 0u;
    }
    uint32_t k = 1u;
    for (uint8_t i = 0; i < a->leg_count; i++) {
        gait_leg_t la = a->legs[i];
        gait_leg_t lb = b->legs[i];
        if (!(la.duty < 1.0f && lb.duty < 1.0f)) {
            continue;
        }
        float shift = lm_wrap_half(la.trigger - lb.trigger);
        float min_support = la.duty < lb.duty ? la.duty : lb.duty;
        float need = ceilf(2.0f * fabsf(shift) / min_support - 1e-6f);
        uint32_t ki = (need > 250.0f) ? 250u : (uint32_t)need;
        k = (ki > k) ? ki : k;
    }
    return (uint8_t)k;
}

/* K with one ceil after the loop against the ceil per leg: every pair of library gaits, with
 * duties from tiny to 1 and moved triggers, and pairs of random gaits. */
static void steps_match_ceil_per_leg(void **state)
{
    (void)state;
    const float duties[] = {0.0f, 0.55f, 0.05f, 1e-30f, 0.99999994f, 1.0f, 0.3f};
    const float offs[] = {0.0f, 0.3f, 0.49999997f, 0.5f, 0.99999994f};
    const uint8_t counts[] = {2u, 4u, 6u, 8u, 10u, 16u, 32u};
    unsigned n = 0;
    unsigned big = 0;
    for (unsigned c = 0; c < sizeof counts; c++) {
        for (int ia = 0; ia < (int)GAIT_ID_COUNT; ia++) {
            for (int ib = 0; ib < (int)GAIT_ID_COUNT; ib++) {
                for (unsigned d = 0; d < sizeof duties / sizeof duties[0]; d++) {
                    gait_t a;
                    gait_t b;
                    if (gait_build((gait_id_t)ia, counts[c], 1, duties[d], 0.0f, &a) != GAIT_OK ||
                        gait_build((gait_id_t)ib, counts[c], -1, duties[(d + 3u) % 7u],
                                   offs[(unsigned)ib % 5u], &b) != GAIT_OK) {
                        continue;
                    }
                    uint8_t want = ref_steps(&a, &b);
                    assert_int_equal(gait_transition_steps(&a, &b), want);
                    big += want > 1u;
                    n++;
                }
            }
        }
    }
    uint32_t x = 5u;
    for (unsigned i = 0; i < 20000u / (unsigned)LEG_TEST_SCALE + 200u; i++) {
        gait_t a;
        gait_t b;
        uint8_t legs = (uint8_t)(1u + lcg(&x) % GAIT_MAX_LEGS);
        assert_int_equal(gait_lookup(GAIT_STAND, legs, 0, &a), GAIT_OK);
        assert_int_equal(gait_lookup(GAIT_STAND, legs, 0, &b), GAIT_OK);
        for (unsigned l = 0; l < legs; l++) {
            gait_t *g[2] = {&a, &b};
            for (unsigned k = 0; k < 2u; k++) {
                uint32_t t = lcg(&x) >> 28;
                g[k]->legs[l].trigger = t == 0u   ? 0.99999994f
                                        : t == 1u ? 0.0f
                                        : t == 2u ? 0.5f
                                        : t == 4u ? 0.50000006f
                                        : t == 5u ? 0.49999997f
                                        : t == 3u ? float_of(lcg(&x) % 0x3F800000u)
                                                  : (float)(lcg(&x) % 1000000u) * 1e-6f;
                uint32_t r = lcg(&x) >> 29;
                g[k]->legs[l].duty = r == 0u   ? 1.0f
                                     : r == 1u ? float_of(1u + lcg(&x) % 0x3F800000u)
                                               : (float)(1u + lcg(&x) % 999u) * 1e-3f;
            }
        }
        uint8_t want = ref_steps(&a, &b);
        assert_int_equal(gait_transition_steps(&a, &b), want);
        big += want > 1u;
        n++;
        /* and every leg's shift as lm_wrap_half gives it */
        for (uint8_t l = 0; l < legs; l++) {
            gait_transition_leg_t pl;
            if (gait_transition_start_leg(&a, &b, l, 0.25f, &pl) == GAIT_OK) {
                float shift = lm_wrap_half(a.legs[l].trigger - b.legs[l].trigger);
                assert_int_equal(bits_of(pl.shift), bits_of(shift));
            }
        }
    }
    assert_true(big > n / 4u);
    print_message("gait_transition_steps: %u gait pairs, K as with a ceilf per leg (%u with K > "
                  "1)\n",
                  n, big);
}

/* gait_build as the node built its gaits before: lookup, duty, and every trigger wrapped by
 * -off even for off 0. */
static gait_status_t ref_build(gait_id_t id, uint8_t legs, int8_t waves, float duty, float off,
                               gait_t *out)
{
    gait_status_t s = gait_lookup(id, legs, waves, out);
    if (s != GAIT_OK) {
        return s;
    }
    if (id != GAIT_STAND && duty > 0.0f) {
        (void)gait_set_duty(out, duty);
    }
    for (unsigned i = 0; i < out->leg_count && i < GAIT_MAX_LEGS; i++) {
        out->legs[i].trigger = lm_wrap01(out->legs[i].trigger - off);
    }
    return GAIT_OK;
}

/* gait_build (no wrap for offset 0) against the always-wrapping form, status and bytes, for
 * every id, leg count and wave count, duties and offsets around their edges; everything it
 * builds passes gait_check; and gait_transition_start_leg_built, which does not check its
 * gaits again, against gait_transition_start_leg on such gaits (status and bytes). */
static void build_and_start_match(void **state)
{
    (void)state;
    const float duties[] = {0.0f,   -0.0f, 0.55f, 1.0f,     1.00000012f, 0.3f,
                            1e-45f, -0.2f, 2.0f,  INFINITY, NAN};
    const float offs[] = {0.0f, -0.0f, 0.25f, 0.99999994f, 1e-45f, 0.5f, 0.7f, -0.3f, NAN};
    unsigned n = 0;
    unsigned built = 0;
    for (int id = -1; id <= (int)GAIT_ID_COUNT; id++) {
        for (unsigned legs = 0; legs <= GAIT_MAX_LEGS + 1u; legs++) {
            for (int waves = -3; waves <= 3; waves++) {
                for (unsigned d = 0; d < sizeof duties / sizeof duties[0]; d++) {
                    for (unsigned o = 0; o < sizeof offs / sizeof offs[0]; o++) {
                        gait_t want;
                        gait_t got;
                        memset(&want, 0x5A, sizeof want);
                        memset(&got, 0x5A, sizeof got);
                        gait_status_t sw = ref_build((gait_id_t)id, (uint8_t)legs, (int8_t)waves,
                                                     duties[d], offs[o], &want);
                        gait_status_t sg = gait_build((gait_id_t)id, (uint8_t)legs, (int8_t)waves,
                                                      duties[d], offs[o], &got);
                        assert_int_equal(sg, sw);
                        assert_memory_equal(&got, &want, sizeof got);
                        if (sg == GAIT_OK) {
                            assert_int_equal(gait_check(&got), GAIT_OK);
                            built++;
                        }
                        n++;
                    }
                }
            }
        }
    }
    assert_true(built > 1000u);
    unsigned plans = 0;
    unsigned transfers = 0;
    unsigned ended = 0;
    const uint8_t counts[] = {2u, 4u, 6u, 8u, 12u, 32u};
    for (unsigned c = 0; c < sizeof counts; c++) {
        for (int ia = 0; ia < (int)GAIT_ID_COUNT; ia++) {
            for (int ib = 0; ib < (int)GAIT_ID_COUNT; ib++) {
                gait_t a;
                gait_t b;
                float da = ia % 4 == 1 ? 0.55f : 0.0f;
                float ob = ib % 3 == 2 ? 0.3f : 0.0f;
                if (gait_build((gait_id_t)ia, counts[c], 1, da, 0.0f, &a) != GAIT_OK ||
                    gait_build((gait_id_t)ib, counts[c], 1, 0.0f, ob, &b) != GAIT_OK) {
                    continue;
                }
                unsigned stride = counts[c] > 8u ? 5u : 1u;
                for (unsigned l = 0; l <= counts[c]; l += stride) {
                    uint8_t leg = (uint8_t)l;
                    const float phases[] = {0.137f * (float)(leg + ia) - 0.3f, 0.0f, NAN};
                    for (unsigned k = 0; k < 3u; k++) {
                        gait_transition_leg_t want;
                        gait_transition_leg_t got;
                        memset(&want, 0xA5, sizeof want);
                        memset(&got, 0xA5, sizeof got);
                        gait_status_t sw = gait_transition_start_leg(&a, &b, leg, phases[k], &want);
                        gait_status_t sg =
                            gait_transition_start_leg_built(&a, &b, leg, phases[k], &got);
                        assert_int_equal(sg, sw);
                        if (sg == GAIT_OK) {
                            float shift = lm_wrap_half(a.legs[leg].trigger - b.legs[leg].trigger);
                            assert_int_equal(bits_of(want.shift), bits_of(shift));
                            /* K = 1 until it is set: the timing at u = 0 is already the
                             * plan's */
                            gait_timing_t tw;
                            gait_timing_t tg;
                            memset(&tw, 0x3C, sizeof tw);
                            memset(&tg, 0x3C, sizeof tg);
                            bool dw = gait_transition_leg_timing(&want, 0.0f, &tw);
                            bool dg = gait_transition_leg_timing(&got, 0.0f, &tg);
                            assert_int_equal(dg, dw);
                            assert_memory_equal(&tg, &tw, sizeof tg);
                            gait_transition_set_steps_built(&a, &b, &got);
                            transfers += tw.stage == GAIT_STAGE_TRANSFER;
                            ended += dw;
                        }
                        assert_memory_equal(&got, &want, sizeof got);
                        plans++;
                    }
                }
            }
        }
    }
    /* Different leg counts: refused the same way. */
    gait_t a;
    gait_t b;
    gait_transition_leg_t out;
    assert_int_equal(gait_build(GAIT_WALK, 4u, 1, 0.0f, 0.0f, &a), GAIT_OK);
    assert_int_equal(gait_build(GAIT_TRIPOD, 6u, 1, 0.0f, 0.0f, &b), GAIT_OK);
    assert_int_equal(gait_transition_start_leg_built(&a, &b, 0u, 0.0f, &out),
                     gait_transition_start_leg(&a, &b, 0u, 0.0f, &out));
    assert_true(plans > 1000u && transfers > 0u && ended > 0u);
    print_message("gait_build: %u argument sets, %u gaits, all as the always-wrapping form and "
                  "all passing gait_check; gait_transition_start_leg_built: %u plans identical "
                  "to gait_transition_start_leg once K is set, the same timing at u = 0 before "
                  "(%u in transfer, %u ended there)\n",
                  n, built, plans, transfers, ended);
}

/* node_step_toward as it was: three comparisons on every call. */
static float ref_step_toward(float x, float target, float step, bool *limited)
{
    float d = target - x;
    if (d > step) {
        d = step;
        *limited = true;
    } else if (d < -step) {
        d = -step;
        *limited = true;
    } else if (!(d <= step)) {
        d = 0.0f;
        *limited = true;
    }
    return x + d;
}

/* node_step_toward, which passes an uncut step on one comparison, against the three-comparison
 * form: result bits and the flag, over edge values (signed zeros, NaN, Inf, negative steps)
 * and random ones. */
static void step_toward_matches(void **state)
{
    (void)state;
    uint32_t x = 3u;
    unsigned n = 0;
    unsigned cut = 0;
    unsigned same = 0;
    for (unsigned i = 0; i < N_EDGES * N_EDGES * 4u + 300000u / (unsigned)LEG_TEST_SCALE; i++) {
        float a;
        float b;
        float st;
        if (i < N_EDGES * N_EDGES * 4u) {
            a = check_edges[i % N_EDGES];
            b = check_edges[(i / N_EDGES) % N_EDGES];
            const float steps[4] = {0.001f, 0.0f, -0.5f, NAN};
            st = steps[i / (N_EDGES * N_EDGES)];
        } else {
            a = (lcg(&x) >> 29) == 0u ? pick(&x)
                                      : (float)(int32_t)(lcg(&x) % 2001u - 1000u) * 1e-3f;
            b = (lcg(&x) >> 29) == 0u ? pick(&x)
                                      : a + (float)(int32_t)(lcg(&x) % 201u - 100u) * 1e-4f;
            st = (lcg(&x) >> 28) == 0u ? pick(&x) : (float)(lcg(&x) % 100u) * 1e-4f;
        }
        bool lw = false;
        bool lg = false;
        float want = ref_step_toward(a, b, st, &lw);
        float got = node_step_toward(a, b, st, &lg);
        if (bits_of(got) != bits_of(want) && !(isnan(got) && isnan(want))) {
            fail_msg("node_step_toward(%a, %a, %a) differs", (double)a, (double)b, (double)st);
        }
        assert_int_equal(lg, lw);
        /* The command ramp skips its steps once it is at the command: a step (>= 0, the
         * ramp's accel_max x dt) to x itself leaves any x but -0 as it is, and no step gives
         * -0 but from -0, so a ramp that starts at +0 is never -0. */
        if (a == b && bits_of(a) != bits_of(-0.0f) && !(st < 0.0f)) {
            assert_int_equal(bits_of(got), bits_of(a));
            same++;
        }
        if (bits_of(got) == bits_of(-0.0f)) {
            assert_int_equal(bits_of(a), bits_of(-0.0f));
        }
        cut += lw;
        n++;
    }
    assert_true(cut > n / 8u && cut < n && same > 100u);
    print_message("node_step_toward: %u steps as the three-comparison form (%u cut, %u to the "
                  "value itself)\n",
                  n, cut, same);
}

/* gclock_sample refuses exactly the samples the form with a finiteness test per value
 * refused; the rest are taken as before. */
static void clock_sample_range_matches(void **state)
{
    (void)state;
    unsigned n = 0;
    unsigned refused = 0;
    uint32_t x = 17u;
    for (unsigned i = 0; i < N_EDGES * N_EDGES + 20000u / (unsigned)LEG_TEST_SCALE; i++) {
        float phase;
        float rate;
        if (i < N_EDGES * N_EDGES) {
            phase = check_edges[i % N_EDGES];
            rate = check_edges[i / N_EDGES];
        } else {
            /* the high bits: an LCG's low bits repeat with a short period */
            phase = (lcg(&x) >> 30) == 0u ? pick(&x) : (float)(lcg(&x) % 1000u) * 1e-3f;
            rate = (lcg(&x) >> 30) == 0u ? pick(&x) : (float)(lcg(&x) % 2100u) * 1e-2f;
        }
        bool bad = !isfinite(phase) || !isfinite(rate) || phase < 0.0f || phase >= 1.0f ||
                   rate < 0.0f || rate > 20.0f;
        gclock_config_t cfg;
        gclock_config_default(&cfg);
        gclock_t g;
        gclock_init(&g, &cfg);
        gclock_result_t r = gclock_sample(&g, phase, rate, 1u, 1u, 1u, 1000u);
        assert_int_equal(r, bad ? GCLOCK_INVALID : GCLOCK_FIRST);
        refused += bad;
        n++;
    }
    assert_true(refused > n / 5u && refused < n);
    print_message("gclock_sample: %u samples, %u refused, as the finite-test form\n", n, refused);
}

/* Each of ends and every float within 64 ulps of it (a non-finite end alone), both signs,
 * into vals (room for 2 x 129 per end); returns how many. */
static unsigned near_ends(const float *ends, unsigned n_ends, float *vals)
{
    unsigned nv = 0;
    for (unsigned i = 0; i < n_ends; i++) {
        for (int d = -64; d <= 64; d++) {
            if (d != 0 && !isfinite(ends[i])) {
                continue;
            }
            float v = ends[i];
            for (int k = 0; k < (d < 0 ? -d : d); k++) {
                v = nextafterf(v, d < 0 ? -INFINITY : INFINITY);
            }
            vals[nv++] = v;
            vals[nv++] = -v;
        }
    }
    return nv;
}

/* A pack-first form against its clamp-first form: how many compared, refused, clamped. */
typedef struct pack_tally {
    unsigned n;
    unsigned refused;
    unsigned clamped;
} pack_tally_t;

/* Counts one comparison (clamped: the pack-first form changed the message); false when the
 * two forms differ, in their status or, when both packed, in the frame's bytes. */
static bool pack_tally(pack_tally_t *t, bool want, bool got, const proto_frame_t *a,
                       const proto_frame_t *b, bool clamped)
{
    t->n++;
    t->refused += !want;
    t->clamped += want && clamped;
    return got == want && (!want || memcmp(a, b, sizeof *a) == 0);
}

/* Some refused and a fair share clamped (else the values missed the field's ends), then the
 * figures. */
static void pack_tally_report(const pack_tally_t *t, const char *fn, const char *msg)
{
    assert_true(t->refused > 0u && t->clamped > t->n / 8u);
    print_message("%s: %u %s frames as the clamp-first form (%u clamped, %u refused)\n", fn, t->n,
                  msg, t->clamped, t->refused);
}

/* FOOT as node_telemetry packed it: every offset clamped first. */
static bool ref_pack_foot(uint8_t node, proto_foot_t m, proto_frame_t *f)
{
    bool ok = true;
    m.x = lm_clamp(m.x, -3.2768f, 3.2767f, &ok);
    m.y = lm_clamp(m.y, -3.2768f, 3.2767f, &ok);
    m.z = lm_clamp(m.z, -3.2768f, 3.2767f, &ok);
    return proto_pack_foot(node, &m, f) == PROTO_OK;
}

/* node_telemetry_pack_foot packs first and clamps only what the pack refuses: the same
 * frames, or the same refusal, as the clamp-first form. Offsets within 64 ulps of both ends of
 * the field and of the pack's rounding limits, non-finite ones, and random mixes of them with
 * good and bad stages and step phases. */
static void foot_pack_matches_clamp_first(void **state)
{
    (void)state;
    static const float ends[] = {3.2767f, 3.2768f, 3.27675f, 3.27685f, 3.2769f, 0.0f,
                                 0.25f,   1e9f,    FLT_MAX,  INFINITY, NAN};
    float vals[2u * (sizeof ends / sizeof ends[0]) * 129u];
    unsigned nv = near_ends(ends, sizeof ends / sizeof ends[0], vals);
    static const float phases[] = {0.0f, 0.5f, 0.99609375f, 0.998f, 1.0f, -0.001f, NAN};
    uint32_t x = 99u;
    pack_tally_t t = {0u, 0u, 0u};
    for (unsigned i = 0; i < 3u * nv + 40000u / (unsigned)LEG_TEST_SCALE; i++) {
        proto_foot_t m = {0};
        if (i < 3u * nv) { /* each value in each coordinate, the others in range */
            float *c[3] = {&m.x, &m.y, &m.z};
            m.x = 0.1f;
            m.y = -0.2f;
            m.z = -0.3f;
            *c[i % 3u] = vals[i / 3u];
            m.step_phase = 0.5f;
        } else {
            m.x = vals[lcg(&x) % nv];
            m.y = vals[lcg(&x) % nv];
            m.z = vals[lcg(&x) % nv];
            m.stage = (uint8_t)((lcg(&x) >> 28) % 3u);
            m.step_phase = phases[(lcg(&x) >> 28) % (sizeof phases / sizeof phases[0])];
        }
        proto_frame_t a;
        proto_frame_t b;
        memset(&a, 0xA5, sizeof a);
        memset(&b, 0xA5, sizeof b);
        bool want = ref_pack_foot(3u, m, &a);
        proto_foot_t mm = m;
        bool got = node_telemetry_pack_foot(3u, &mm, &b);
        bool changed = bits_of(mm.x) != bits_of(m.x) || bits_of(mm.y) != bits_of(m.y) ||
                       bits_of(mm.z) != bits_of(m.z);
        if (!pack_tally(&t, want, got, &a, &b, changed)) {
            fail_msg("FOOT of (%g, %g, %g, %u, %g): %d against the clamp-first form's %d",
                     (double)m.x, (double)m.y, (double)m.z, (unsigned)m.stage, (double)m.step_phase,
                     got, want);
        }
    }
    pack_tally_report(&t, "node_telemetry_pack_foot", "FOOT");
}

/* LEG_STATE as node_telemetry packed it: every angle clamped first. */
static bool ref_pack_leg_state(uint8_t node, proto_leg_state_t m, proto_frame_t *f)
{
    bool ok = true;
    for (unsigned j = 0; j < PROTO_JOINTS; j++) {
        m.joint[j] = lm_clamp(m.joint[j], -3.1416f, 3.1416f, &ok);
    }
    return proto_pack_leg_state(node, &m, f) == PROTO_OK;
}

/* node_telemetry_pack_leg_state, as foot_pack_matches_clamp_first for FOOT: angles within 64
 * ulps of both ends of the field and of the pack's rounding limits, non-finite ones, and
 * random mixes with good and bad states, stages and IK statuses. */
static void leg_state_pack_matches_clamp_first(void **state)
{
    (void)state;
    static const float ends[] = {3.1416f, 3.14165f, 3.14155f, 3.1417f,  0.0f,
                                 1.0f,    1e9f,     FLT_MAX,  INFINITY, NAN};
    float vals[2u * (sizeof ends / sizeof ends[0]) * 129u];
    unsigned nv = near_ends(ends, sizeof ends / sizeof ends[0], vals);
    uint32_t x = 1234u;
    pack_tally_t t = {0u, 0u, 0u};
    for (unsigned i = 0; i < 3u * nv + 40000u / (unsigned)LEG_TEST_SCALE; i++) {
        proto_leg_state_t m = {0};
        m.state = 3u;
        if (i < 3u * nv) { /* each value in each joint, the others in range */
            m.joint[0] = 0.1f;
            m.joint[1] = -0.7f;
            m.joint[2] = 1.4f;
            m.joint[i % 3u] = vals[i / 3u];
        } else {
            for (unsigned j = 0; j < PROTO_JOINTS; j++) {
                m.joint[j] = vals[lcg(&x) % nv];
            }
            m.state = (uint8_t)((lcg(&x) >> 28) % 8u);
            m.stage = (uint8_t)((lcg(&x) >> 28) % 3u);
            m.ik_status = (uint8_t)((lcg(&x) >> 28) % 7u);
            m.flags = (uint8_t)(lcg(&x) >> 24);
        }
        proto_frame_t a;
        proto_frame_t b;
        memset(&a, 0xA5, sizeof a);
        memset(&b, 0xA5, sizeof b);
        bool want = ref_pack_leg_state(3u, m, &a);
        proto_leg_state_t mm = m;
        bool got = node_telemetry_pack_leg_state(3u, &mm, &b);
        bool changed = false;
        for (unsigned j = 0; j < PROTO_JOINTS; j++) {
            changed = changed || bits_of(mm.joint[j]) != bits_of(m.joint[j]);
        }
        if (!pack_tally(&t, want, got, &a, &b, changed)) {
            fail_msg("LEG_STATE of (%g, %g, %g, %u, %u, %u): %d against the clamp-first form's %d",
                     (double)m.joint[0], (double)m.joint[1], (double)m.joint[2], (unsigned)m.state,
                     (unsigned)m.stage, (unsigned)m.ik_status, got, want);
        }
    }
    pack_tally_report(&t, "node_telemetry_pack_leg_state", "LEG_STATE");
}

/* A GAIT_CLOCK frame with the raw phase and rate, as the master sends them. */
static proto_status_t unpack_clock_raw(uint32_t phase_raw, uint32_t rate_raw, proto_gait_clock_t *m)
{
    proto_frame_t f = {PROTO_ID(PROTO_FC_GAIT_CLOCK, PROTO_NODE_BROADCAST), 8, 0, {0}};
    f.data[0] = (uint8_t)phase_raw;
    f.data[1] = (uint8_t)(phase_raw >> 8);
    f.data[2] = (uint8_t)rate_raw;
    f.data[3] = (uint8_t)(rate_raw >> 8);
    f.data[6] = PROTO_GAIT_WALK;
    f.data[7] = PROTO_CLOCK_RUN;
    return proto_unpack_gait_clock(&f, m);
}

/* The node feeds the tracker through gclock_sample_in_range, without its range check: every
 * phase and rate proto_unpack_gait_clock takes lies in the tracker's ranges, and every raw
 * rate beyond them is refused. All 65,536 raw phases and all 65,536 raw rates. */
static void clock_unpack_in_tracker_range(void **state)
{
    (void)state;
    unsigned taken = 0;
    for (uint32_t raw = 0; raw <= 0xFFFFu; raw++) {
        proto_gait_clock_t m;
        assert_int_equal(unpack_clock_raw(raw, 1000u, &m), PROTO_OK);
        if (!(m.phase >= 0.0f && m.phase < 1.0f)) {
            fail_msg("raw phase %lu unpacks to %g, outside [0, 1)", (unsigned long)raw,
                     (double)m.phase);
        }
        proto_status_t st = unpack_clock_raw(0xFFFFu - raw, raw, &m);
        if (st == PROTO_OK) {
            taken++;
            if (!(m.phase_rate >= 0.0f && m.phase_rate <= GCLOCK_RATE_MAX)) {
                fail_msg("raw rate %lu unpacks to %g, outside [0, %g]", (unsigned long)raw,
                         (double)m.phase_rate, (double)GCLOCK_RATE_MAX);
            }
        } else {
            assert_int_equal(st, PROTO_E_RANGE);
        }
    }
    /* the table's rate range ends where the tracker's does: 20000 x 0.001 */
    assert_int_equal(taken, 20001u);
    print_message("proto_unpack_gait_clock: 65536 raw phases in [0, 1), %u raw rates taken, all "
                  "in [0, %g]\n",
                  taken, (double)GCLOCK_RATE_MAX);
}

/* traj_update checks a command only when its bits differ from the last accepted one. That is
 * the same as checking it every tick because the kept command always passes the check: over
 * sequences of good, edge and bad commands, repeats of the kept one and of refused ones, the
 * status is TRAJ_ERR_COMMAND exactly when the finite-test form refuses the command, and the
 * kept command passes traj_cmd_check after every update. */
static void traj_command_cache_matches(void **state)
{
    (void)state;
    const traj_leg_config_t cfg = {{0.1f, 0.15f}, 0.1f};
    const traj_cmd_t good = {0.1f, -0.05f, 0.2f, 0.28f, 0.05f};
    uint32_t x = 23u;
    unsigned n = 0;
    unsigned refused = 0;
    unsigned repeats = 0;
    for (unsigned run = 0; run < 40u; run++) {
        traj_leg_t st;
        assert_int_equal(traj_leg_init(&st, &cfg, &good), TRAJ_OK);
        traj_cmd_t last_bad = good;
        for (unsigned t = 0; t < 4000u / (unsigned)LEG_TEST_SCALE + 40u; t++) {
            traj_cmd_t c = st.cmd;
            uint32_t r = lcg(&x) >> 29;
            if (r == 0u) {
                c = last_bad;
            } else if (r <= 3u) {
                float *f[5] = {&c.vx, &c.vy, &c.yaw_rate, &c.body_height, &c.step_height};
                unsigned k = lcg(&x) % 5u;
                *f[k] = (lcg(&x) >> 31) != 0u ? pick(&x) : *f[k] + 1e-3f;
            }
            repeats += memcmp(&c, &st.cmd, sizeof c) == 0;
            bool bad = ref_cmd_check(&c) != TRAJ_OK;
            last_bad = bad ? c : last_bad;
            gait_timing_t tm = {(float)(t % 100u) * 0.01f, 0.75f, 1.0f, GAIT_STAGE_SUPPORT, 0.5f};
            tm.stage = tm.step_phase < 0.25f ? GAIT_STAGE_TRANSFER : GAIT_STAGE_SUPPORT;
            tm.progress = tm.stage == GAIT_STAGE_TRANSFER ? tm.step_phase * 4.0f
                                                          : (tm.step_phase - 0.25f) / 0.75f;
            float foot[3];
            traj_status_t s = traj_update(&st, &cfg, &tm, &c, 1.0f, 0.01f, foot);
            assert_int_equal(s, bad ? TRAJ_ERR_COMMAND : TRAJ_OK);
            assert_int_equal(traj_cmd_check(&st.cmd), TRAJ_OK);
            if (!bad) {
                assert_memory_equal(&st.cmd, &c, sizeof c);
            }
            refused += bad;
            n++;
        }
    }
    traj_leg_t st;
    assert_int_equal(traj_leg_init(&st, &cfg, &good), TRAJ_OK);
    gait_timing_t tm = {0.5f, 0.75f, 1.0f, GAIT_STAGE_SUPPORT, 0.3f};
    float foot[3];
    assert_int_equal(traj_update(&st, &cfg, &tm, NULL, 1.0f, 0.01f, foot), TRAJ_ERR_COMMAND);
    assert_true(refused > n / 10u && repeats > n / 4u);
    print_message("traj command check on change: %u updates (%u repeats, %u refused), the status "
                  "of a check every tick\n",
                  n, repeats, refused);
}

/* traj_step, the node's update between transitions, against traj_update: whatever
 * gait_leg_timing writes (any trigger, duty and phase, non-finite ones included) passes the
 * timing check with any period in (0, FLT_MAX] and dt in [0, 1]; and on such input, with a
 * configuration that passed traj_check_config, the two give the same status, state bytes and
 * foot bits over sequences of good, repeated, bad and NULL commands from a fresh state (the
 * start) on. */
static void traj_step_matches_update(void **state)
{
    (void)state;
    uint32_t x = 71u;
    unsigned checked = 0;
    for (unsigned k = 0; k < 200000u / (unsigned)LEG_TEST_SCALE + 2000u; k++) {
        gait_leg_t leg = {pick(&x), pick(&x)};
        if ((lcg(&x) >> 30) != 0u) {
            leg.trigger = (float)(lcg(&x) >> 8) * 0x1p-24f;
            leg.duty = (float)((lcg(&x) >> 8) + 1u) * 0x1p-24f;
        }
        gait_timing_t tm;
        gait_leg_timing(leg, (lcg(&x) >> 29) == 0u ? pick(&x) : float_of(lcg(&x)), &tm);
        float period = (lcg(&x) >> 31) != 0u ? FLT_MAX : (float)((lcg(&x) >> 8) + 1u) * 0x1p-20f;
        float dt = (float)(lcg(&x) % 1001u) * 1e-3f;
        assert_int_equal(traj_check_timing(&tm, period, dt), TRAJ_OK);
        checked++;
    }
    const traj_cmd_t good = {0.1f, -0.05f, 0.2f, 0.28f, 0.05f};
    unsigned n = 0;
    unsigned refused = 0;
    for (unsigned run = 0; run < 60u; run++) {
        traj_leg_config_t cfg = {{0.3f * (float)(lcg(&x) % 100u) * 0.01f - 0.15f, 0.2f},
                                 0.02f + (float)(lcg(&x) % 100u) * 0.01f};
        assert_int_equal(traj_check_config(&cfg), TRAJ_OK);
        gait_leg_t leg = {(float)(lcg(&x) % 97u) / 97.0f, 0.5f + (float)(lcg(&x) % 50u) * 0.01f};
        traj_leg_t a;
        traj_leg_t b;
        memset(&a, 0, sizeof a);
        memset(&b, 0, sizeof b);
        traj_cmd_t c = good;
        float phase = 0.0f;
        for (unsigned t = 0; t < 4000u / (unsigned)LEG_TEST_SCALE + 200u; t++) {
            uint32_t r = lcg(&x) >> 28;
            const traj_cmd_t *cp = &c;
            if (r == 0u) {
                cp = NULL;
            } else if (r <= 2u) {
                float *f[5] = {&c.vx, &c.vy, &c.yaw_rate, &c.body_height, &c.step_height};
                unsigned i = lcg(&x) % 5u;
                *f[i] = (lcg(&x) >> 31) != 0u ? pick(&x) : *f[i] + 1e-3f;
            } else if (r == 3u) {
                c = good;
            }
            float dt = (lcg(&x) >> 30) == 0u ? (float)(lcg(&x) % 3u) * 0.5f : 0.001f;
            float rate = 0.5f + (float)(lcg(&x) % 30u) * 0.1f;
            phase = lm_wrap01(phase + rate * dt);
            gait_timing_t tm;
            gait_leg_timing(leg, phase, &tm);
            float fa[3];
            float fb[3];
            traj_status_t sa = traj_update(&a, &cfg, &tm, cp, 1.0f / rate, dt, fa);
            traj_status_t sb = traj_step(&b, &cfg, &tm, cp, 1.0f / rate, dt, fb);
            if (sa != sb || memcmp(&a, &b, sizeof a) != 0 || memcmp(fa, fb, sizeof fa) != 0) {
                fail_msg("run %u tick %u: traj_update %d, traj_step %d, foot %.9g/%.9g %.9g/%.9g",
                         run, t, (int)sa, (int)sb, (double)fa[0], (double)fb[0], (double)fa[2],
                         (double)fb[2]);
            }
            refused += sa != TRAJ_OK;
            n++;
        }
    }
    assert_true(refused > n / 50u && refused < n / 2u);
    print_message("traj_step: %u gait timings pass the timing check; %u updates (%u refused "
                  "commands or starts), identical to traj_update\n",
                  checked, n, refused);
}

/* The transfer's landing point and ground velocity, kept while the command, support time and
 * neutral foothold keep their bits: against the same steps with them computed in every tick
 * (the cache emptied before each), the same status, foot bits and state bytes, over walks
 * whose rate moves every few ticks (the tracker's samples), whose command ramps, changes and is
 * refused, and whose neutral foothold is rewritten now and then (a parameter write). */
static void traj_landing_cache_matches(void **state)
{
    (void)state;
    uint32_t x = 4242u;
    unsigned n = 0;
    unsigned transfer = 0;
    unsigned kept = 0;
    for (unsigned run = 0; run < 40u; run++) {
        traj_leg_config_t cfg = {{0.12f, (run & 1u) ? -0.2f : 0.2f}, 0.1f};
        gait_leg_t leg = {(float)(lcg(&x) % 97u) / 97.0f, 0.5f + (float)(lcg(&x) % 40u) * 0.01f};
        traj_cmd_t c = {0.1f, -0.05f, 0.2f, 0.28f, 0.05f};
        traj_leg_t a;
        traj_leg_t b;
        memset(&a, 0, sizeof a);
        memset(&b, 0, sizeof b);
        float phase = 0.0f;
        float rate = 1.0f;
        for (unsigned t = 0; t < 6000u / (unsigned)LEG_TEST_SCALE + 300u; t++) {
            uint32_t r = lcg(&x) >> 24;
            if (r < 26u) { /* a sample: the rate (and so the period) moves */
                rate = 0.5f + (float)(lcg(&x) % 2000u) * 1e-3f;
            } else if (r < 30u) {
                c.vx += 1e-3f; /* a ramp step */
            } else if (r < 31u) {
                c.yaw_rate = (lcg(&x) >> 31) != 0u ? 0.0f : -0.3f;
            } else if (r < 32u) {
                c.step_height = (lcg(&x) >> 31) != 0u ? NAN : 0.04f; /* refused, then taken */
            } else if (r < 33u) {
                cfg.neutral[lcg(&x) >> 31] += (lcg(&x) >> 31) != 0u ? 0.01f : -0.01f;
            } else if (r < 34u) {
                leg.duty = 0.5f + (float)(lcg(&x) % 40u) * 0.01f;
            }
            float dt = (lcg(&x) >> 28) == 0u ? 0.004f : 0.001f;
            phase = lm_wrap01(phase + rate * dt);
            gait_timing_t tm;
            gait_leg_timing(leg, phase, &tm);
            bool was_valid = a.land_valid;
            uint32_t was_bits = a.land_support_bits;
            b.land_valid = false; /* computed afresh: the form before the cache */
            float fa[3];
            float fb[3];
            traj_status_t sa = traj_step(&a, &cfg, &tm, &c, 1.0f / rate, dt, fa);
            traj_status_t sb = traj_step(&b, &cfg, &tm, &c, 1.0f / rate, dt, fb);
            bool va = a.land_valid;
            b.land_valid = va;
            if (sa != sb || memcmp(fa, fb, sizeof fa) != 0 || memcmp(&a, &b, sizeof a) != 0) {
                fail_msg("run %u tick %u: with the cache %d, computed %d, foot %.9g/%.9g %.9g/%.9g",
                         run, t, (int)sa, (int)sb, (double)fa[0], (double)fb[0], (double)fa[1],
                         (double)fb[1]);
            }
            if (tm.stage == GAIT_STAGE_TRANSFER && !a.hold) {
                transfer++;
                kept += was_valid && was_bits == a.land_support_bits;
            }
            n++;
        }
    }
    assert_true(transfer > n / 5u && kept > transfer / 2u && kept < transfer);
    print_message("traj landing cache: %u steps (%u transfer ticks, %u of them on the kept "
                  "landing point), identical to computing it every tick\n",
                  n, transfer, kept);
}

/* The foot an update writes is the state's foot with each non-finite coordinate as 0 (one
 * test for three finite ones at the end of an update): on states whose foot, lift, landing
 * point and height are edge values or any bits (NaN and Inf among them), in both stages,
 * with and without a lift-off or touch-down in the update, bit for bit. */
static void traj_output_is_finite_form(void **state)
{
    (void)state;
    uint32_t x = 133u;
    const traj_cmd_t good = {0.1f, -0.05f, 0.2f, 0.28f, 0.05f};
    const traj_leg_config_t cfg = {{0.1f, 0.2f}, 0.1f};
    unsigned n = 0;
    unsigned odd = 0;
    for (unsigned k = 0; k < 200000u / (unsigned)LEG_TEST_SCALE + 2000u; k++) {
        traj_leg_t st;
        assert_int_equal(traj_leg_init(&st, &cfg, &good), TRAJ_OK);
        float *fields[] = {&st.foot[0], &st.foot[1], &st.foot[2], &st.lift[0], &st.lift[1],
                           &st.lift[2], &st.land[0], &st.land[1], &st.height};
        for (unsigned f = 0; f < sizeof fields / sizeof fields[0]; f++) {
            if ((lcg(&x) >> 30) == 0u) {
                *fields[f] = pick(&x);
            }
        }
        st.stage = (lcg(&x) >> 31) != 0u ? GAIT_STAGE_SUPPORT : GAIT_STAGE_TRANSFER;
        st.hold = (lcg(&x) >> 30) == 0u;
        gait_leg_t leg = {(float)(lcg(&x) >> 8) * 0x1p-24f, 0.5f + (float)(lcg(&x) % 50u) * 0.01f};
        gait_timing_t tm;
        gait_leg_timing(leg, (float)(lcg(&x) >> 8) * 0x1p-24f, &tm);
        float out[3];
        memset(out, 0xA5, sizeof out);
        assert_int_equal(traj_step(&st, &cfg, &tm, &good, 0.8f, 0.001f, out), TRAJ_OK);
        bool finite = true;
        for (unsigned j = 0; j < 3u; j++) {
            float want = isfinite(st.foot[j]) ? st.foot[j] : 0.0f;
            finite = finite && isfinite(st.foot[j]);
            assert_int_equal(bits_of(out[j]), bits_of(want));
        }
        odd += finite ? 0u : 1u;
        n++;
    }
    assert_true(odd > n / 20u && odd < n / 2u);
    print_message("traj output: %u updates (%u with a non-finite foot), each coordinate the "
                  "state's or 0\n",
                  n, odd);
}

/* The telemetry's stream for a tick as node_telemetry chose it before it kept the earliest
 * deadline's stream: among the streams that are on and due, the earliest deadline, the first
 * in order (LEG_STATE, FOOT, HEARTBEAT, DIAG, JOINT) on a tie; STREAMS_REF when none is due. */
#define STREAMS_REF 5u
static unsigned ref_pick(uint64_t now, const uint64_t next[STREAMS_REF],
                         const uint32_t period[STREAMS_REF])
{
    unsigned pick = STREAMS_REF;
    for (unsigned k = 0; k < STREAMS_REF; k++) {
        if (period[k] != 0u && now >= next[k] && (pick == STREAMS_REF || next[k] < next[pick])) {
            pick = k;
        }
    }
    return pick;
}

static void core_streams(const node_core_t *c, uint64_t next[STREAMS_REF],
                         uint32_t period[STREAMS_REF])
{
    next[0] = c->next_ls_us;
    next[1] = c->next_foot_us;
    next[2] = c->next_hb_us;
    next[3] = c->next_diag_us;
    next[4] = c->next_joint_us;
    period[0] = c->p.leg_state_ms;
    period[1] = c->p.foot_ms;
    period[2] = c->p.heartbeat_ms;
    period[3] = c->p.diag_ms;
    period[4] = c->fb_none ? 0u : c->p.joint_ms;
}

/* node_telemetry sends the stream earliest() kept with the earliest deadline where it searched
 * the due streams: over runs of ticks with random periods (0: off; equal ones, so deadlines
 * tie), deadlines behind, on and ahead of the time, ties forced, a port without feedback,
 * rescheduled by parameter writes mid-run, deadlines at UINT64_MAX, the frame sent each tick
 * (its kind) and every deadline after it are those of the search. */
static void telemetry_pick_matches_search(void **state)
{
    (void)state;
    static const uint32_t periods[] = {0u, 1u, 3u, 20u, 50u, 100u, 1000u};
    static const uint8_t fc_of[STREAMS_REF] = {PROTO_FC_LEG_STATE, PROTO_FC_FOOT,
                                               PROTO_FC_HEARTBEAT, PROTO_FC_DIAG, PROTO_FC_JOINT};
    static node_core_t c;
    uint32_t x = 17u;
    unsigned sent = 0;
    unsigned ticks = 0;
    for (unsigned run = 0; run < 3000u / (unsigned)LEG_TEST_SCALE + 60u; run++) {
        memset(&c, 0, sizeof c);
        c.tick_us = 1000u;
        c.cfg.node_id = (uint8_t)(1u + lcg(&x) % 127u);
        c.now_us = 1000000u + (uint64_t)(lcg(&x) % 100000u);
        uint32_t *per[STREAMS_REF] = {&c.p.leg_state_ms, &c.p.foot_ms, &c.p.heartbeat_ms,
                                      &c.p.diag_ms, &c.p.joint_ms};
        uint64_t *nx[STREAMS_REF] = {&c.next_ls_us, &c.next_foot_us, &c.next_hb_us, &c.next_diag_us,
                                     &c.next_joint_us};
        for (unsigned k = 0; k < STREAMS_REF; k++) {
            *per[k] = periods[lcg(&x) % (sizeof periods / sizeof periods[0])];
            uint64_t p = (uint64_t)*per[k] * 1000u;
            *nx[k] = c.now_us - (uint64_t)(lcg(&x) % (3u * (uint32_t)p + 3000u)) + p / 2u;
            if (k > 0u && (lcg(&x) >> 30) == 0u) {
                *nx[k] = *nx[lcg(&x) % k]; /* a tie */
            }
        }
        c.fb_none = (lcg(&x) >> 30) == 0u;
        node_telemetry_reschedule(&c); /* keeps these deadlines (none is a period ahead) */
        /* sometimes every stream off or at the end of time */
        if ((lcg(&x) >> 28) == 0u) {
            for (unsigned k = 0; k < STREAMS_REF; k++) {
                *nx[k] = (lcg(&x) >> 31) != 0u ? UINT64_MAX : *nx[k];
            }
            c.now_us = (lcg(&x) >> 31) != 0u ? UINT64_MAX : c.now_us;
            node_telemetry_reschedule(&c);
        }
        node_sense_t in;
        memset(&in, 0, sizeof in);
        for (unsigned t = 0; t < 300u; t++) {
            uint64_t next[STREAMS_REF];
            uint32_t period[STREAMS_REF];
            core_streams(&c, next, period);
            unsigned want = ref_pick(c.now_us, next, period);
            if (want != STREAMS_REF) { /* what due() does to the stream sent */
                uint64_t p = (uint64_t)period[want] * 1000u;
                next[want] += p;
                next[want] = next[want] <= c.now_us ? c.now_us + p : next[want];
            }
            node_actions_t out;
            memset(&out, 0, sizeof out);
            c.tick_tx = 0u;
            if (c.now_us >= c.next_tm_us) { /* as node_decide calls it */
                node_telemetry(&c, &in, true, &out);
            }
            uint64_t got[STREAMS_REF];
            core_streams(&c, got, period);
            assert_memory_equal(got, next, sizeof got);
            assert_int_equal(out.n_frames, want != STREAMS_REF ? 1u : 0u);
            if (want != STREAMS_REF) {
                assert_int_equal(PROTO_ID_FC(out.frame[0].id), fc_of[want]);
                sent++;
            }
            ticks++;
            if (c.now_us == UINT64_MAX) {
                break;
            }
            c.now_us += (lcg(&x) >> 29) == 0u ? 7000u : 1000u;
            if ((lcg(&x) >> 26) == 0u) { /* a parameter write: another period, rescheduled */
                *per[lcg(&x) % STREAMS_REF] =
                    periods[lcg(&x) % (sizeof periods / sizeof periods[0])];
                node_telemetry_reschedule(&c);
            }
        }
    }
    assert_true(sent > ticks / 4u && sent < ticks);
    print_message("telemetry: %u ticks, %u frames, each the stream and deadlines of the "
                  "search over the due streams\n",
                  ticks, sent);
}

static void ik_sealed_matches_solve(void **state)
{
    (void)state;
    leg_geom_t geoms[3];
    leg_geom_default(&geoms[0]);
    geoms[1] = geoms[0];
    geoms[1].hip[0] = 0.12f;
    geoms[1].hip[1] = -0.07f;
    geoms[1].abd_offset = -0.045f;
    geoms[1].thigh = 0.11f;
    geoms[1].calf = 0.13f;
    geoms[1].knee_dir = LEG_KNEE_BACKWARD;
    geoms[2] = geoms[1];
    geoms[2].abd_offset = 0.03f;
    geoms[2].q_min[0] = -0.3f; /* tight limits: the limit search runs */
    geoms[2].q_max[1] = 0.4f;
    geoms[2].q_min[2] = 0.5f;
    geoms[2].knee_dir = LEG_KNEE_FORWARD;
    const float odd[] = {NAN, INFINITY, -INFINITY, 1e30f, 0.0f, -0.0f};
    unsigned n = 0;
    unsigned flagged = 0;
    for (unsigned k = 0; k < 3u; k++) {
        assert_int_equal(leg_geom_seal(&geoms[k]), LEG_IK_OK);
        for (int i = 0; i < 17 * 13 * 11; i++) {
            float foot[3] = {geoms[k].hip[0] + (float)(i % 17) * 0.04f - 0.32f,
                             geoms[k].hip[1] + (float)(i / 17 % 13) * 0.04f - 0.24f,
                             geoms[k].hip[2] + (float)(i / 221) * 0.05f - 0.45f};
            if (i % 97 == 0) {
                foot[i % 3] = odd[(unsigned)(i / 97) % 6u];
            }
            float want[3];
            float got[3];
            memset(want, 0xA5, sizeof want);
            memset(got, 0x5A, sizeof got);
            leg_ik_status_t sw = leg_ik_solve(&geoms[k], foot, want);
            leg_ik_status_t sg = leg_ik_solve_sealed(&geoms[k], foot, got);
            assert_int_equal(sg, sw);
            for (unsigned j = 0; j < 3u; j++) {
                assert_int_equal(bits_of(got[j]), bits_of(want[j]));
            }
            flagged += sw != LEG_IK_OK;
            n++;
        }
    }
    assert_true(flagged > n / 10u && flagged < n - n / 10u); /* both paths of the solver */
    print_message("leg_ik_solve_sealed: %u goals on 3 sealed geometries (%u flagged), bit for "
                  "bit as leg_ik_solve\n",
                  n, flagged);
}

static void build_over_matches_build(void **state)
{
    (void)state;
    const float duties[] = {0.0f, 0.55f, -0.0f, 0.3f, 2.0f, NAN, 1.0f};
    const float offs[] = {0.0f, 0.25f, 0.7f, -0.3f};
    const uint8_t counts[] = {2u, 4u, 6u, 8u, 12u, 32u};
    uint32_t x = 99u;
    unsigned n = 0;
    unsigned over = 0;
    for (unsigned c = 0; c < sizeof counts; c++) {
        gait_t slot;
        memset(&slot, 0, sizeof slot); /* as node_leg_setup leaves it: tail from 0, duty 0 */
        uint8_t tail_from = 0u;
        float tail_duty = 0.0f;
        for (unsigned t = 0; t < 4000u / (unsigned)LEG_TEST_SCALE + 100u; t++) {
            uint32_t r = lcg(&x);
            gait_id_t id = (gait_id_t)(r % (uint32_t)GAIT_ID_COUNT);
            uint8_t legs = (r >> 8) % 8u == 0u ? counts[(r >> 12) % sizeof counts] : counts[c];
            int8_t waves = (int8_t)((r >> 16) % 3u) - 1;
            waves = waves == 0 ? 1 : waves;
            float duty = duties[(r >> 20) % (sizeof duties / sizeof duties[0])];
            float off = offs[(r >> 24) % (sizeof offs / sizeof offs[0])];
            float tail = gait_build_tail_duty(id, duty);
            bool kept = legs >= tail_from && tail == tail_duty;
            gait_t want;
            memset(&want, 0x5A, sizeof want);
            gait_status_t sw = gait_build(id, legs, waves, duty, off, &want);
            gait_status_t sg = kept ? gait_build_over(id, legs, waves, duty, off, &slot)
                                    : gait_build(id, legs, waves, duty, off, &slot);
            assert_int_equal(sg, sw);
            if (sg == GAIT_OK) {
                assert_memory_equal(&slot, &want, sizeof slot);
                tail_from = legs;
                tail_duty = tail;
                over += kept;
            }
            n++;
        }
    }
    assert_true(over > n / 10u);
    print_message("gait_build_over: %u builds (%u over an earlier one), the bytes of gait_build\n",
                  n, over);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(floor_matches_floorf),
        cmocka_unit_test(available_matches_lookup),
        cmocka_unit_test(start_leg_matches_steps_and_plan),
        cmocka_unit_test(phase_ref_after_advance_is_phase_at),
        cmocka_unit_test(rate_kept_matches_computed),
        cmocka_unit_test(traj_checks_match_finite_forms),
        cmocka_unit_test(leg_timing_matches_twice_wrapped),
        cmocka_unit_test(wrap_matches_floorf_form),
        cmocka_unit_test(build_and_start_match),
        cmocka_unit_test(steps_match_ceil_per_leg),
        cmocka_unit_test(step_toward_matches),
        cmocka_unit_test(clock_sample_range_matches),
        cmocka_unit_test(clock_unpack_in_tracker_range),
        cmocka_unit_test(foot_pack_matches_clamp_first),
        cmocka_unit_test(leg_state_pack_matches_clamp_first),
        cmocka_unit_test(traj_command_cache_matches),
        cmocka_unit_test(traj_step_matches_update),
        cmocka_unit_test(traj_landing_cache_matches),
        cmocka_unit_test(traj_output_is_finite_form),
        cmocka_unit_test(telemetry_pick_matches_search),
        cmocka_unit_test(ik_sealed_matches_solve),
        cmocka_unit_test(build_over_matches_build),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
