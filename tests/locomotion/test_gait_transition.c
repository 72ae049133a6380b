/* Gait transitions: every ordered pair of library gaits with the same leg count, started at
 * 64 phases each (host). Every leg is driven through the trajectory generator: the foot speed
 * never exceeds the bound derived from the step parameters (so the foot never jumps), no
 * transfer is shorter than the shorter transfer of the two gaits and none in progress at the
 * start is cut, and from the reported cycle count on every leg follows gait B exactly. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>

#include "gait.h"
#include "gait_transition.h"
#include "traj.h"

#define PERIOD_S        1.0f
#define TICKS_PER_CYCLE ((LEG_TEST_SCALE > 1) ? 64u : 128u)
#define START_PHASES    ((LEG_TEST_SCALE > 1) ? 2u : 64u)

typedef struct {
    gait_id_t id;
    int8_t waves;
} gait_pick_t;

typedef struct {
    uint8_t legs;
    uint8_t n;
    gait_pick_t g[14];
} gait_set_t;

/* Every library gait, grouped by leg count (caterpillar and centipede for the counts they
 * exist for, with more than one wave count where allowed). */
static const gait_set_t sets[] = {
    {4u,
     13u,
     {{GAIT_STAND, 0},
      {GAIT_WALK, 0},
      {GAIT_AMBLE, 0},
      {GAIT_TROT, 0},
      {GAIT_PACE, 0},
      {GAIT_CANTER, 0},
      {GAIT_TRANSVERSE_GALLOP, 0},
      {GAIT_ROTARY_GALLOP, 0},
      {GAIT_EQUESTRIAN_GALLOP, 0},
      {GAIT_FELINE_GALLOP, 0},
      {GAIT_BOUND, 0},
      {GAIT_CATERPILLAR, 1},
      {GAIT_CENTIPEDE, 1}}},
    {6u,
     5u,
     {{GAIT_STAND, 0},
      {GAIT_HEXAPOD_WAVE, 0},
      {GAIT_TRIPOD, 0},
      {GAIT_CATERPILLAR, 1},
      {GAIT_CENTIPEDE, 1}}},
    {8u,
     6u,
     {{GAIT_STAND, 0},
      {GAIT_OCTOPOD_WAVE, 0},
      {GAIT_QUADRAPOD, 0},
      {GAIT_CATERPILLAR, 1},
      {GAIT_CENTIPEDE, 1},
      {GAIT_CENTIPEDE, -2}}},
    {2u, 3u, {{GAIT_STAND, 0}, {GAIT_BIPED_WALK, 0}, {GAIT_BIPED_RUN, 0}}},
    {16u,
     5u,
     {{GAIT_STAND, 0},
      {GAIT_CATERPILLAR, 1},
      {GAIT_CATERPILLAR, -2},
      {GAIT_CENTIPEDE, 1},
      {GAIT_CENTIPEDE, 4}}},
};

typedef struct {
    uint32_t runs;
    uint32_t transfers;
    double worst_speed_ratio;
    double worst_transfer_margin; /* shortest transfer / its minimum */
    uint8_t worst_cycles;
} tr_stats_t;

static float ring_distance(float a, float b)
{
    float d = fabsf(a - b);
    return (d > 0.5f) ? 1.0f - d : d;
}

/* One transition a -> b from start phase phi0, all legs. */
static void run_transition(const gait_t *a, const gait_t *b, float phi0, tr_stats_t *st)
{
    gait_transition_t plan;
    assert_int_equal(gait_transition_plan(a, b, phi0, &plan), GAIT_OK);
    assert_true(plan.cycles <= gait_transition_cycles(plan.steps));
    st->worst_cycles = (plan.cycles > st->worst_cycles) ? plan.cycles : st->worst_cycles;

    int standing = (a->id == GAIT_STAND || b->id == GAIT_STAND);
    traj_cmd_t cmd = {0.30f, 0.05f, 0.30f, 0.30f, 0.05f};
    if (standing) {
        /* A standing robot is not commanded to move. */
        cmd.vx = 0.0f;
        cmd.vy = 0.0f;
        cmd.yaw_rate = 0.0f;
    }
    /* Bound of the foot speed from the step parameters: ground speed at the farthest foot,
     * the longest support stroke of the transition, the shortest transfer. */
    double r_max = 0.0;
    double s_max = 0.0;
    double t_min = 1.0;
    for (uint8_t i = 0; i < a->leg_count; i++) {
        double sa = a->legs[i].duty;
        double sb = b->legs[i].duty;
        s_max = fmax(s_max, fmax(sa, sb));
        if (sa < 1.0) {
            t_min = fmin(t_min, 1.0 - sa);
        }
        if (sb < 1.0) {
            t_min = fmin(t_min, 1.0 - sb);
        }
    }
    s_max += 0.5 / plan.steps;
    traj_leg_config_t cfg[GAIT_MAX_LEGS];
    traj_leg_t leg[GAIT_MAX_LEGS];
    for (uint8_t i = 0; i < a->leg_count; i++) {
        uint8_t half = (uint8_t)(a->leg_count / 2u);
        uint8_t side_idx = (uint8_t)((a->leg_count >= 2u) ? (unsigned)i % (unsigned)half : 0u);
        float side = (i < half) ? 1.0f : -1.0f;
        cfg[i].neutral[0] = -0.3f + 0.6f * (float)side_idx / (float)((half > 1u) ? half - 1u : 1u);
        cfg[i].neutral[1] = 0.18f * side;
        cfg[i].height_rate_max = 0.1f;
        r_max = fmax(r_max, hypot(cfg[i].neutral[0], cfg[i].neutral[1]));
        assert_int_equal(traj_leg_init(&leg[i], &cfg[i], &cmd), TRAJ_OK);
    }
    r_max += 0.25; /* strokes reach beyond the neutral footholds */
    double vmax = hypot(cmd.vx, cmd.vy) + fabs(cmd.yaw_rate) * r_max;
    float bound = traj_transfer_speed_bound((float)(vmax * s_max * PERIOD_S), (float)vmax,
                                            cmd.step_height, (float)(t_min * PERIOD_S));

    const float dt = PERIOD_S / (float)TICKS_PER_CYCLE;
    const float du = 1.0f / (float)TICKS_PER_CYCLE;
    const int pre = 2 * (int)TICKS_PER_CYCLE; /* gait A before the start */
    const int post = ((int)plan.cycles + 1) * (int)TICKS_PER_CYCLE;
    float prev_foot[GAIT_MAX_LEGS][3];
    gait_stage_t prev_stage[GAIT_MAX_LEGS];
    float lift_u[GAIT_MAX_LEGS];
    int tracking[GAIT_MAX_LEGS];
    for (int k = -pre; k <= post; k++) {
        float u = (float)k * du;
        for (uint8_t i = 0; i < a->leg_count; i++) {
            gait_timing_t tm;
            if (k < 0) {
                gait_leg_timing(a->legs[i], phi0 + u, &tm);
            } else {
                (void)gait_transition_timing(&plan, i, u, &tm);
            }
            float foot[3];
            assert_int_equal(traj_update(&leg[i], &cfg[i], &tm, &cmd, PERIOD_S, dt, foot), TRAJ_OK);
            if (k == -pre) {
                tracking[i] = 0;
                lift_u[i] = 0.0f;
            } else {
                if (k >= 0) {
                    double dp = sqrt((foot[0] - prev_foot[i][0]) * (foot[0] - prev_foot[i][0]) +
                                     (foot[1] - prev_foot[i][1]) * (foot[1] - prev_foot[i][1]) +
                                     (foot[2] - prev_foot[i][2]) * (foot[2] - prev_foot[i][2]));
                    double ratio = dp / ((double)bound * dt + 1e-9);
                    st->worst_speed_ratio = fmax(st->worst_speed_ratio, ratio);
                    if (ratio > 1.0 + 1e-3) {
                        fail_msg("%s -> %s at %g, leg %u, u %g: foot moved %g m in a tick, "
                                 "bound %g m",
                                 gait_name(a->id), gait_name(b->id), (double)phi0, (unsigned)i,
                                 (double)u, dp, (double)bound * dt);
                    }
                }
                if (prev_stage[i] == GAIT_STAGE_SUPPORT && tm.stage == GAIT_STAGE_TRANSFER) {
                    lift_u[i] = u;
                    tracking[i] = (k > -pre / 2); /* after A has settled */
                } else if (prev_stage[i] == GAIT_STAGE_TRANSFER && tm.stage == GAIT_STAGE_SUPPORT &&
                           tracking[i]) {
                    /* Shortest allowed: the shorter of A's and B's transfer; a transfer that
                     * started under A before the transition keeps A's full length. */
                    double ta = 1.0 - a->legs[i].duty;
                    double tb = 1.0 - b->legs[i].duty;
                    double need = (lift_u[i] < 0.0f) ? ta : fmin(ta, tb);
                    double got = (double)(u - lift_u[i]);
                    st->transfers++;
                    st->worst_transfer_margin = fmin(st->worst_transfer_margin, got / need);
                    if (got < need - 1.01 * du) {
                        fail_msg("%s -> %s at %g, leg %u: transfer of %g cycles, minimum %g",
                                 gait_name(a->id), gait_name(b->id), (double)phi0, (unsigned)i, got,
                                 need);
                    }
                }
            }
            /* From the reported cycle count on, the leg follows B exactly. */
            if (k >= 0 && u >= (float)plan.cycles) {
                gait_timing_t tb;
                gait_leg_timing(b->legs[i], phi0 + u, &tb);
                float dphase = ring_distance(tm.step_phase, tb.step_phase);
                if (tm.stage != tb.stage && dphase > 1e-4f) {
                    fail_msg("%s -> %s at %g, leg %u: not on B at u %g", gait_name(a->id),
                             gait_name(b->id), (double)phi0, (unsigned)i, (double)u);
                }
                assert_true(dphase < 1e-4f);
                assert_float_equal(tm.duty, tb.duty, 1e-6f);
            }
            prev_foot[i][0] = foot[0];
            prev_foot[i][1] = foot[1];
            prev_foot[i][2] = foot[2];
            prev_stage[i] = tm.stage;
        }
    }
    st->runs++;
}

static void every_pair_every_phase(void **state)
{
    (void)state;
    tr_stats_t st = {0u, 0u, 0.0, 1e9, 0u};
    for (size_t s = 0; s < sizeof sets / sizeof sets[0]; s++) {
        const gait_set_t *set = &sets[s];
        for (uint8_t ia = 0; ia < set->n; ia++) {
            for (uint8_t ib = 0; ib < set->n; ib++) {
                gait_t a;
                gait_t b;
                if (ia == ib) {
                    continue;
                }
                if (gait_lookup(set->g[ia].id, set->legs, set->g[ia].waves, &a) != GAIT_OK ||
                    gait_lookup(set->g[ib].id, set->legs, set->g[ib].waves, &b) != GAIT_OK) {
                    continue; /* caterpillar/centipede need >= 4 legs */
                }
                for (unsigned p = 0; p < START_PHASES; p++) {
                    run_transition(&a, &b, (float)p / (float)START_PHASES, &st);
                }
            }
        }
    }
    print_message("transitions: %u runs, %u transfers, peak foot speed / bound %.3f, shortest "
                  "transfer / minimum %.3f, longest reported transition %u cycles\n",
                  (unsigned)st.runs, (unsigned)st.transfers, st.worst_speed_ratio,
                  st.worst_transfer_margin, (unsigned)st.worst_cycles);
    assert_true(st.runs >= 100u);
}

static void plan_errors(void **state)
{
    (void)state;
    gait_t walk;
    gait_t tripod;
    gait_transition_t t;
    assert_int_equal(gait_lookup(GAIT_WALK, 4, 0, &walk), GAIT_OK);
    assert_int_equal(gait_lookup(GAIT_TRIPOD, 6, 0, &tripod), GAIT_OK);
    assert_int_equal(gait_transition_plan(&walk, &tripod, 0.2f, &t), GAIT_ERR_MISMATCH);
    assert_int_equal(gait_transition_plan(&walk, &walk, NAN, &t), GAIT_ERR_PHASE);
    assert_int_equal(gait_transition_plan(NULL, &walk, 0.0f, &t), GAIT_ERR_NULL);
    gait_t bad = walk;
    bad.legs[1].duty = 0.0f;
    assert_int_equal(gait_transition_plan(&bad, &walk, 0.0f, &t), GAIT_ERR_DUTY);
    /* A single-leg node's plan equals the leg's entry in the full plan. */
    gait_t trot;
    assert_int_equal(gait_lookup(GAIT_TROT, 4, 0, &trot), GAIT_OK);
    assert_int_equal(gait_transition_plan(&walk, &trot, 0.4f, &t), GAIT_OK);
    gait_transition_leg_t one;
    assert_int_equal(
        gait_transition_plan_leg(&walk, &trot, 2, 0.4f, gait_transition_steps(&walk, &trot), &one),
        GAIT_OK);
    assert_memory_equal(&one, &t.legs[2], sizeof one);
    assert_int_equal(gait_transition_plan_leg(&walk, &trot, 4, 0.4f, 1, &one), GAIT_ERR_LEG);
    /* Out-of-range leg and bad u are defined. */
    gait_timing_t tm;
    assert_true(gait_transition_timing(&t, 9, 1.0f, &tm));
    assert_int_equal(tm.stage, GAIT_STAGE_SUPPORT);
    (void)gait_transition_timing(&t, 0, NAN, &tm);
    assert_true(tm.step_phase >= 0.0f && tm.step_phase < 1.0f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(plan_errors),
        cmocka_unit_test(every_pair_every_phase),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
