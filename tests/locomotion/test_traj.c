/* Foot trajectories: support feet do not slip (<= 0.1 mm over a support stage) for straight,
 * sideways, turning and combined commands; transfers leave and meet the ground with zero
 * vertical velocity; the support stroke is centred on the neutral foothold; no jumps; bad
 * commands and timing are refused. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "gait.h"
#include "traj.h"
#include "loco_test_util.h"

#define SLIP_MAX_M 1e-4

typedef struct {
    const char *name;
    traj_cmd_t cmd;
} cmd_case_t;

static const cmd_case_t cmd_cases[] = {
    {"straight", {0.30f, 0.0f, 0.0f, 0.30f, 0.05f}},
    {"sideways", {0.0f, 0.20f, 0.0f, 0.30f, 0.05f}},
    {"turning", {0.0f, 0.0f, 0.60f, 0.30f, 0.05f}},
    {"combined", {0.25f, -0.10f, -0.40f, 0.30f, 0.05f}},
    {"backward turn", {-0.20f, 0.05f, 0.90f, 0.30f, 0.04f}},
};
#define N_CMD_CASES (sizeof cmd_cases / sizeof cmd_cases[0])

/* Body pose in the world after t seconds of a constant body-frame command (exact). */
static void body_pose(const traj_cmd_t *c, double t, double pos[2], double *yaw)
{
    double w = c->yaw_rate;
    double psi = w * t;
    double s = 0.0;
    double k = 0.0; /* integral of sin and of 1 - cos over [0, t], per omega */
    if (fabs(psi) < 1e-9) {
        s = t;
        k = 0.5 * w * t * t;
    } else {
        s = sin(psi) / w;
        k = (1.0 - cos(psi)) / w;
    }
    pos[0] = c->vx * s - c->vy * k;
    pos[1] = c->vx * k + c->vy * s;
    *yaw = psi;
}

static void to_world(const double pos[2], double yaw, const float foot[3], double out[2])
{
    out[0] = pos[0] + cos(yaw) * foot[0] - sin(yaw) * foot[1];
    out[1] = pos[1] + sin(yaw) * foot[0] + cos(yaw) * foot[1];
}

static const traj_leg_config_t cfg_lf = {{0.22f, 0.16f}, 0.1f};

/* Runs one leg through `cycles` gait cycles; checks slip in every support stage after the
 * first step, centring at mid-support, and jumps. Returns the worst slip. */
static double run_leg(const traj_cmd_t *cmd, gait_leg_t leg, float period, float dt,
                      unsigned cycles, double *worst_centre, double *worst_jump_ratio)
{
    traj_leg_t st;
    assert_int_equal(traj_leg_init(&st, &cfg_lf, cmd), TRAJ_OK);
    unsigned ticks = (unsigned)((double)cycles * period / dt + 0.5);
    double worst = 0.0;
    double start_w[2] = {0.0, 0.0};
    gait_stage_t prev = GAIT_STAGE_SUPPORT;
    unsigned steps_done = 0u;
    float prev_foot[3] = {st.foot[0], st.foot[1], st.foot[2]};
    /* Speed bound of this leg: ground speed at the farthest point of the stroke, a stroke of
     * the whole support, the transfer duration. */
    double r = hypot(cfg_lf.neutral[0], cfg_lf.neutral[1]) + 0.2;
    double vmax = hypot(cmd->vx, cmd->vy) + fabs(cmd->yaw_rate) * r;
    float support_s = leg.duty * period;
    float transfer_s = (1.0f - leg.duty) * period;
    float bound = traj_transfer_speed_bound((float)(vmax * support_s), (float)vmax,
                                            cmd->step_height, transfer_s);
    *worst_jump_ratio = 0.0;
    *worst_centre = 0.0;
    double best_centre = 1e9;
    for (unsigned k = 1; k <= ticks; k++) {
        double t = k * (double)dt;
        gait_timing_t tm;
        gait_leg_timing(leg, (float)(t / period), &tm);
        float foot[3];
        assert_int_equal(traj_update(&st, &cfg_lf, &tm, cmd, period, dt, foot), TRAJ_OK);
        double pos[2];
        double yaw;
        body_pose(cmd, t, pos, &yaw);
        double w[2];
        to_world(pos, yaw, foot, w);
        if (tm.stage == GAIT_STAGE_SUPPORT) {
            if (prev == GAIT_STAGE_TRANSFER) {
                steps_done++;
                start_w[0] = w[0];
                start_w[1] = w[1];
                if (steps_done >= 3u) { /* the first stroke may follow a skipped step */
                    *worst_centre = fmax(*worst_centre, best_centre);
                }
                best_centre = 1e9;
            }
            if (steps_done >= 1u) {
                double slip = hypot(w[0] - start_w[0], w[1] - start_w[1]);
                worst = fmax(worst, slip);
                best_centre = fmin(best_centre,
                                   hypot(foot[0] - cfg_lf.neutral[0], foot[1] - cfg_lf.neutral[1]));
            }
            assert_float_equal(foot[2], -cmd->body_height, 1e-6f);
        }
        double jump = sqrt((foot[0] - prev_foot[0]) * (foot[0] - prev_foot[0]) +
                           (foot[1] - prev_foot[1]) * (foot[1] - prev_foot[1]) +
                           (foot[2] - prev_foot[2]) * (foot[2] - prev_foot[2]));
        if (k > 1u) { /* the first tick may enter a transfer late */
            *worst_jump_ratio = fmax(*worst_jump_ratio, jump / (bound * dt));
        }
        prev_foot[0] = foot[0];
        prev_foot[1] = foot[1];
        prev_foot[2] = foot[2];
        prev = tm.stage;
    }
    assert_true(steps_done >= 3u);
    return worst;
}

static void support_feet_do_not_slip(void **state)
{
    (void)state;
    const gait_leg_t legs[] = {{0.0f, 0.75f}, {0.3f, 0.5f}, {0.6f, 0.35f}};
    const unsigned cycles = (LEG_TEST_SCALE > 1) ? 3u : 6u;
    double worst_slip = 0.0;
    double worst_centre = 0.0;
    double worst_jump = 0.0;
    for (size_t c = 0; c < N_CMD_CASES; c++) {
        for (size_t l = 0; l < sizeof legs / sizeof legs[0]; l++) {
            double centre;
            double jump;
            double slip = run_leg(&cmd_cases[c].cmd, legs[l], 0.8f, 1e-3f, cycles, &centre, &jump);
            if (slip > SLIP_MAX_M) {
                fail_msg("%s, duty %g: support foot slips %.3g mm", cmd_cases[c].name,
                         (double)legs[l].duty, slip * 1e3);
            }
            /* The stroke is centred: the foot passes within a tick's travel of the neutral
             * foothold half way through the support. */
            if (centre > 1e-3) {
                fail_msg("%s: stroke centre misses the neutral foothold by %.3g mm",
                         cmd_cases[c].name, centre * 1e3);
            }
            if (jump > 1.0) {
                fail_msg("%s: foot moved %.3g times the speed bound in one tick", cmd_cases[c].name,
                         jump);
            }
            worst_slip = fmax(worst_slip, slip);
            worst_centre = fmax(worst_centre, centre);
            worst_jump = fmax(worst_jump, jump);
        }
    }
    print_message("traj: %u commands x 3 duties: worst support slip %.3g um, worst stroke centre "
                  "miss %.3g um, peak speed / bound %.3f\n",
                  (unsigned)N_CMD_CASES, worst_slip * 1e6, worst_centre * 1e6, worst_jump);
}

/* Foot z at a given transfer progress, from a fresh lift-off at progress 0. */
static float transfer_z(const traj_cmd_t *cmd, float progress, float period)
{
    traj_leg_t st;
    assert_int_equal(traj_leg_init(&st, &cfg_lf, cmd), TRAJ_OK);
    gait_timing_t tm = {0.0f, 0.75f, 1.0f, GAIT_STAGE_SUPPORT, 0.99f};
    float foot[3];
    assert_int_equal(traj_update(&st, &cfg_lf, &tm, cmd, period, 0.0f, foot), TRAJ_OK);
    tm.stage = GAIT_STAGE_TRANSFER;
    tm.progress = 0.0f;
    tm.step_phase = 0.0f;
    assert_int_equal(traj_update(&st, &cfg_lf, &tm, cmd, period, 0.0f, foot), TRAJ_OK);
    tm.progress = progress;
    tm.step_phase = progress * 0.25f;
    assert_int_equal(traj_update(&st, &cfg_lf, &tm, cmd, period, 1e-4f, foot), TRAJ_OK);
    return foot[2];
}

static void transfer_ends_have_zero_vertical_velocity(void **state)
{
    (void)state;
    const traj_cmd_t *cmd = &cmd_cases[3].cmd;
    const float period = 1.0f;
    const float tr = 0.25f * period;
    float z0 = -cmd->body_height;
    /* Finite differences shrink linearly with the step: the derivative at the ends is 0. */
    float e1 = 1e-2f;
    float e2 = 1e-3f;
    float v1 = (transfer_z(cmd, e1, period) - z0) / (e1 * tr);
    float v2 = (transfer_z(cmd, e2, period) - z0) / (e2 * tr);
    float w1 = (z0 - transfer_z(cmd, 1.0f - e1, period)) / (e1 * tr);
    float w2 = (z0 - transfer_z(cmd, 1.0f - e2, period)) / (e2 * tr);
    float peak = 3.0792f * cmd->step_height / tr;
    assert_true(fabsf(v2) < 0.01f * peak);
    assert_true(fabsf(w2) < 0.01f * peak);
    assert_true(fabsf(v2) < 0.2f * fabsf(v1));
    assert_true(fabsf(w2) < 0.2f * fabsf(w1));
    /* The peak is the step height, half way. */
    assert_float_equal(transfer_z(cmd, 0.5f, period), z0 + cmd->step_height, 1e-5f);
}

static void ground_flow_is_exact(void **state)
{
    (void)state;
    for (size_t c = 0; c < N_CMD_CASES; c++) {
        const traj_cmd_t *cmd = &cmd_cases[c].cmd;
        float p[2] = {0.3f, -0.2f};
        float q[2];
        double t = 0.7;
        traj_ground_flow(cmd, (float)t, p, q);
        /* A world-fixed point seen from the body: world = pose(0) applied to p. */
        double pos[2];
        double yaw;
        body_pose(cmd, t, pos, &yaw);
        double wx = p[0] - pos[0];
        double wy = p[1] - pos[1];
        double bx = cos(yaw) * wx + sin(yaw) * wy;
        double by = -sin(yaw) * wx + cos(yaw) * wy;
        assert_true(fabs(bx - q[0]) < 1e-6 && fabs(by - q[1]) < 1e-6);
        /* and back */
        float b[2];
        traj_ground_flow(cmd, (float)-t, q, b);
        assert_true(fabsf(b[0] - p[0]) < 1e-6f && fabsf(b[1] - p[1]) < 1e-6f);
    }
}

static void bad_input_is_refused(void **state)
{
    (void)state;
    traj_cmd_t cmd = cmd_cases[0].cmd;
    traj_leg_t st;
    assert_int_equal(traj_leg_init(&st, &cfg_lf, &cmd), TRAJ_OK);
    gait_timing_t tm = {0.5f, 0.75f, 1.0f, GAIT_STAGE_SUPPORT, 0.333f};
    float foot[3];
    float before[3];
    assert_int_equal(traj_update(&st, &cfg_lf, &tm, &cmd, 1.0f, 1e-3f, before), TRAJ_OK);
    /* A NaN command is refused; the old one keeps the foot moving. */
    traj_cmd_t bad = cmd;
    bad.vx = NAN;
    assert_int_equal(traj_update(&st, &cfg_lf, &tm, &bad, 1.0f, 1e-3f, foot), TRAJ_ERR_COMMAND);
    assert_float_equal(foot[0], before[0] - 0.3f * 1e-3f, 1e-6f);
    bad = cmd;
    bad.body_height = -1.0f;
    assert_int_equal(traj_cmd_check(&bad), TRAJ_ERR_COMMAND);
    bad = cmd;
    bad.yaw_rate = 1e30f;
    assert_int_equal(traj_cmd_check(&bad), TRAJ_ERR_COMMAND);
    /* Bad timing holds the foot. */
    float held[3];
    gait_timing_t bt = tm;
    bt.step_phase = NAN;
    assert_int_equal(traj_update(&st, &cfg_lf, &bt, &cmd, 1.0f, 1e-3f, held), TRAJ_ERR_TIMING);
    assert_memory_equal(held, foot, sizeof held);
    assert_int_equal(traj_update(&st, &cfg_lf, &tm, &cmd, 1.0f, -1.0f, held), TRAJ_ERR_TIMING);
    assert_int_equal(traj_update(&st, &cfg_lf, &tm, &cmd, 0.0f, 1e-3f, held), TRAJ_ERR_TIMING);
    assert_memory_equal(held, foot, sizeof held);
    /* Bad configuration. */
    traj_leg_config_t bc = cfg_lf;
    bc.neutral[1] = INFINITY;
    assert_int_equal(traj_update(&st, &bc, &tm, &cmd, 1.0f, 1e-3f, held), TRAJ_ERR_CONFIG);
    bc = cfg_lf;
    bc.height_rate_max = 0.0f;
    assert_int_equal(traj_leg_init(&st, &bc, &cmd), TRAJ_ERR_CONFIG);
    assert_int_equal(traj_update(NULL, &cfg_lf, &tm, &cmd, 1.0f, 1e-3f, held), TRAJ_ERR_NULL);
}

static void body_height_is_rate_limited(void **state)
{
    (void)state;
    traj_cmd_t cmd = {0.0f, 0.0f, 0.0f, 0.30f, 0.05f};
    traj_leg_t st;
    assert_int_equal(traj_leg_init(&st, &cfg_lf, &cmd), TRAJ_OK);
    gait_timing_t tm = {0.5f, 1.0f, 1.0f, GAIT_STAGE_SUPPORT, 0.5f};
    cmd.body_height = 0.40f;
    float foot[3];
    float z = -0.30f;
    for (int k = 0; k < 2000; k++) {
        assert_int_equal(traj_update(&st, &cfg_lf, &tm, &cmd, 1.0f, 1e-3f, foot), TRAJ_OK);
        assert_true(fabsf(foot[2] - z) <= 0.1f * 1e-3f + 1e-6f);
        z = foot[2];
    }
    assert_float_equal(foot[2], -0.40f, 1e-5f);
}

static void stances_are_footholds(void **state)
{
    (void)state;
    const float hip[3] = {0.2f, 0.1f, 0.0f};
    float n[2];
    float h;
    assert_int_equal(traj_stance_neutral(TRAJ_STANCE_DIGITATE, hip, 1.0f, 0.4f, n, &h), TRAJ_OK);
    float h_dig = h;
    assert_true(n[1] > 0.1f && n[1] < 0.13f);
    assert_int_equal(traj_stance_neutral(TRAJ_STANCE_PALMATE, hip, 1.0f, 0.4f, n, &h), TRAJ_OK);
    assert_true(h < h_dig);
    assert_int_equal(traj_stance_neutral(TRAJ_STANCE_SPRAWLING, hip, -1.0f, 0.4f, n, &h), TRAJ_OK);
    assert_true(n[1] < 0.1f - 0.2f);
    assert_true(h < 0.5f * h_dig + 0.01f);
    assert_int_equal(traj_stance_neutral(TRAJ_STANCE_PALMATE, hip, 1.0f, 0.0f, n, &h),
                     TRAJ_ERR_CONFIG);
    assert_int_equal(traj_stance_neutral((traj_stance_t)7, hip, 1.0f, 0.4f, n, &h),
                     TRAJ_ERR_CONFIG);
}

/* Entering a transfer late (start-up or a clock jump into its middle) does not rush the foot
 * to the landing point: it stays down for that step, and the next step is a normal one. */
static void late_transfer_is_skipped_not_rushed(void **state)
{
    (void)state;
    const traj_cmd_t *cmd = &cmd_cases[0].cmd;
    traj_leg_t st;
    assert_int_equal(traj_leg_init(&st, &cfg_lf, cmd), TRAJ_OK);
    gait_leg_t leg = {0.0f, 0.75f};
    const float dt = 1e-3f;
    float prev[3] = {st.foot[0], st.foot[1], st.foot[2]};
    float top = -1.0f;
    for (unsigned k = 0; k < 1200u; k++) {
        /* start at gait phase 0.12: half way through leg 0's transfer */
        float phase = 0.12f + (float)k * dt;
        gait_timing_t tm;
        gait_leg_timing(leg, phase, &tm);
        float foot[3];
        assert_int_equal(traj_update(&st, &cfg_lf, &tm, cmd, 1.0f, dt, foot), TRAJ_OK);
        float step = sqrtf((foot[0] - prev[0]) * (foot[0] - prev[0]) +
                           (foot[1] - prev[1]) * (foot[1] - prev[1]) +
                           (foot[2] - prev[2]) * (foot[2] - prev[2]));
        /* No dash: the catch-up step after the skipped one covers at most a cycle's travel. */
        float bound = traj_transfer_speed_bound(cmd->vx * 1.0f, cmd->vx, cmd->step_height, 0.25f);
        assert_true(step <= bound * dt);
        if (phase < 0.25f) {
            assert_float_equal(foot[2], -cmd->body_height, 1e-6f); /* stayed down */
        }
        if (phase > 1.0f && phase < 1.25f) {
            top = fmaxf(top, foot[2]);
        }
        memcpy(prev, foot, sizeof prev);
    }
    /* the next transfer lifted the foot by the step height */
    assert_float_equal(top, -cmd->body_height + cmd->step_height, 1e-3f);
}

/* Any mix of good and bad commands, timings and time steps: the foot target is always
 * finite, and bounded once the garbage stops (no state is poisoned). */
static void garbage_never_poisons_the_state(void **state)
{
    (void)state;
    static const float bad[] = {NAN, INFINITY, -INFINITY, 1e30f, -1e30f, -1.0f, 0.0f, 2.0f};
    const unsigned nb = (unsigned)(sizeof bad / sizeof bad[0]);
    loco_rng_t r = {0x7a3e0001ull};
    traj_leg_t st;
    traj_cmd_t good = cmd_cases[3].cmd;
    assert_int_equal(traj_leg_init(&st, &cfg_lf, &good), TRAJ_OK);
    const unsigned n = 200000u / (unsigned)LEG_TEST_SCALE;
    float phase = 0.0f;
    for (unsigned k = 0; k < n; k++) {
        traj_cmd_t cmd = good;
        gait_timing_t tm;
        phase += 0.002f;
        gait_leg_t leg = {0.1f, 0.6f};
        gait_leg_timing(leg, phase, &tm);
        float dt = 0.002f;
        float period = 1.0f;
        uint64_t pick = loco_rng_next(&r);
        if (k < n / 2u && (pick & 7u) == 0u) {
            float v = bad[(pick >> 8) % nb];
            switch ((pick >> 16) % 9u) {
            case 0:
                cmd.vx = v;
                break;
            case 1:
                cmd.yaw_rate = v;
                break;
            case 2:
                cmd.body_height = v;
                break;
            case 3:
                cmd.step_height = v;
                break;
            case 4:
                tm.step_phase = v;
                break;
            case 5:
                tm.duty = v;
                break;
            case 6:
                tm.progress = v;
                break;
            case 7:
                dt = v;
                break;
            default:
                period = v;
                break;
            }
        }
        float foot[3];
        (void)traj_update(&st, &cfg_lf, &tm, &cmd, period, dt, foot);
        for (int i = 0; i < 3; i++) {
            if (!isfinite(foot[i])) {
                fail_msg("step %u: foot[%d] not finite", k, i);
            }
        }
        if (k > n / 2u + 2000u) {
            /* back on good input for > 2 cycles: feet near their strokes again */
            assert_true(fabsf(foot[0] - cfg_lf.neutral[0]) < 0.5f);
            assert_true(fabsf(foot[1] - cfg_lf.neutral[1]) < 0.5f);
            assert_true(foot[2] > -0.31f && foot[2] < -0.2f);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(support_feet_do_not_slip),
        cmocka_unit_test(transfer_ends_have_zero_vertical_velocity),
        cmocka_unit_test(ground_flow_is_exact),
        cmocka_unit_test(bad_input_is_refused),
        cmocka_unit_test(body_height_is_rate_limited),
        cmocka_unit_test(stances_are_footholds),
        cmocka_unit_test(late_transfer_is_skipped_not_rushed),
        cmocka_unit_test(garbage_never_poisons_the_state),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
