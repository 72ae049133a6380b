#include "traj.h"

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "legmath.h"

/* Largest d/dtau of the step-height bump 16 tau^2 (1 - tau)^2, reached at tau = (3 - sqrt 3)/6. */
#define TRAJ_BUMP_SLOPE_MAX 3.0792f
/* Largest |d/dtau| of the cubic Hermite position basis (at tau = 0.5). */
#define TRAJ_HERMITE_SLOPE_MAX 1.5f

/* A transfer entered more than two ticks plus this late counts as entered late. */
#define TRAJ_LATE_MARGIN_S 1e-4f

/* Below this yaw angle per step the flow uses its Taylor series (sin x / x loses precision). */
#define TRAJ_SMALL_ANGLE 1e-3f

traj_status_t traj_cmd_check(const traj_cmd_t *cmd)
{
    if (cmd == NULL) {
        return TRAJ_ERR_NULL;
    }
    /* Each comparison is false for NaN and every bound is finite, so the ranges refuse NaN and
     * Inf as well: no finiteness test of its own per field (every tick checks the command). */
    if (!(fabsf(cmd->vx) <= 10.0f && fabsf(cmd->vy) <= 10.0f && fabsf(cmd->yaw_rate) <= 10.0f &&
          cmd->body_height > 0.0f && cmd->body_height <= 10.0f && cmd->step_height >= 0.0f &&
          cmd->step_height <= 10.0f)) {
        return TRAJ_ERR_COMMAND;
    }
    return TRAJ_OK;
}

/* cmd holds the very bits of the last accepted command. That one passed traj_cmd_check, a
 * function of the bits alone, so this one passes it too and copying it changes nothing: the
 * check runs only when the command changes (a held MOTION and no ramp: most ticks). */
static LM_HOT bool traj_cmd_same(const traj_cmd_t *cmd, const traj_cmd_t *last)
{
    _Static_assert(sizeof(traj_cmd_t) == 5u * sizeof(uint32_t), "traj_cmd_t has padding");
    uint32_t a[5];
    uint32_t b[5];
    memcpy(a, cmd, sizeof a);
    memcpy(b, last, sizeof b);
    return a[0] == b[0] && a[1] == b[1] && a[2] == b[2] && a[3] == b[3] && a[4] == b[4];
}

/* The ranges refuse NaN and Inf themselves, as in traj_cmd_check. */
static traj_status_t traj_config_check(const traj_leg_config_t *cfg)
{
    if (cfg == NULL) {
        return TRAJ_ERR_NULL;
    }
    if (!(fabsf(cfg->neutral[0]) <= 100.0f && fabsf(cfg->neutral[1]) <= 100.0f &&
          cfg->height_rate_max > 0.0f && cfg->height_rate_max <= FLT_MAX)) {
        return TRAJ_ERR_CONFIG;
    }
    return TRAJ_OK;
}

traj_status_t traj_stance_neutral(traj_stance_t stance, const float hip[3], float side,
                                  float leg_length, float neutral_out[2], float *height_out)
{
    if (hip == NULL || neutral_out == NULL || height_out == NULL) {
        return TRAJ_ERR_NULL;
    }
    if (!lm_is_finite(hip[0]) || !lm_is_finite(hip[1]) || !lm_is_finite(hip[2]) ||
        !lm_is_finite(side) || !lm_is_finite(leg_length) || !(leg_length > 0.0f)) {
        return TRAJ_ERR_CONFIG;
    }
    /* Sideways reach and drop below the hip as fractions of the leg length: the drop is what
     * distinguishes the upright stances, the reach the sprawling one. */
    float out_frac;
    float drop_frac;
    switch (stance) {
    case TRAJ_STANCE_PALMATE:
        out_frac = 0.1f;
        drop_frac = 0.75f;
        break;
    case TRAJ_STANCE_DIGITATE:
        out_frac = 0.05f;
        drop_frac = 0.9f;
        break;
    case TRAJ_STANCE_SPRAWLING:
        out_frac = 0.6f;
        drop_frac = 0.45f;
        break;
    default:
        return TRAJ_ERR_CONFIG;
    }
    float s = (side < 0.0f) ? -1.0f : 1.0f;
    neutral_out[0] = hip[0];
    neutral_out[1] = hip[1] + s * out_frac * leg_length;
    *height_out = drop_frac * leg_length - hip[2];
    return TRAJ_OK;
}

void traj_ground_flow(const traj_cmd_t *cmd, float dt_s, const float p[2], float out[2])
{
    if (cmd == NULL || p == NULL || out == NULL) {
        return;
    }
    float th = cmd->yaw_rate * dt_s;
    float sn;
    float cm1; /* cos(th) - 1, computed without cancellation */
    float sinc;
    float vers; /* (1 - cos th) / th */
    if (fabsf(th) < TRAJ_SMALL_ANGLE) {
        float t2 = th * th;
        sn = th * (1.0f - t2 / 6.0f);
        cm1 = -0.5f * t2 * (1.0f - t2 / 12.0f);
        sinc = 1.0f - t2 / 6.0f;
        vers = 0.5f * th * (1.0f - t2 / 12.0f);
    } else {
        float hs = sinf(0.5f * th);
        sn = sinf(th);
        cm1 = -2.0f * hs * hs;
        sinc = sn / th;
        vers = -cm1 / th;
    }
    /* p(t) = R(-th) p - t [[sinc, vers], [-vers, sinc]] v, written as increments of p. */
    float x = p[0];
    float y = p[1];
    float dx = cm1 * x + sn * y - dt_s * (sinc * cmd->vx + vers * cmd->vy);
    float dy = -sn * x + cm1 * y - dt_s * (-vers * cmd->vx + sinc * cmd->vy);
    out[0] = x + dx;
    out[1] = y + dy;
}

void traj_landing_point(const traj_leg_config_t *cfg, const traj_cmd_t *cmd, float support_s,
                        float out[2])
{
    if (cfg == NULL || cmd == NULL || out == NULL) {
        return;
    }
    /* The ground point that passes the neutral foothold half way through the support. */
    traj_ground_flow(cmd, -0.5f * support_s, cfg->neutral, out);
}

float traj_transfer_speed_bound(float distance, float end_speed, float h, float transfer_s)
{
    if (!(transfer_s > 0.0f)) {
        return INFINITY;
    }
    return (TRAJ_HERMITE_SLOPE_MAX * fabsf(distance) + TRAJ_BUMP_SLOPE_MAX * fabsf(h)) /
               transfer_s +
           2.0f * fabsf(end_speed);
}

/* Body-frame velocity of a ground point p: -v - w x p. */
static void traj_ground_velocity(const traj_cmd_t *cmd, const float p[2], float v_out[2])
{
    v_out[0] = -cmd->vx + cmd->yaw_rate * p[1];
    v_out[1] = -cmd->vy - cmd->yaw_rate * p[0];
}

traj_status_t traj_leg_init(traj_leg_t *st, const traj_leg_config_t *cfg, const traj_cmd_t *cmd)
{
    if (st == NULL) {
        return TRAJ_ERR_NULL;
    }
    memset(st, 0, sizeof *st);
    traj_status_t s = traj_config_check(cfg);
    if (s != TRAJ_OK) {
        return s;
    }
    s = traj_cmd_check(cmd);
    if (s != TRAJ_OK) {
        return s;
    }
    st->cmd = *cmd;
    st->height = cmd->body_height;
    st->foot[0] = cfg->neutral[0];
    st->foot[1] = cfg->neutral[1];
    st->foot[2] = -cmd->body_height;
    memcpy(st->lift, st->foot, sizeof st->lift);
    memcpy(st->land, st->foot, sizeof st->land);
    st->stage = GAIT_STAGE_SUPPORT;
    st->started = true;
    return TRAJ_OK;
}

/* Finite where only finiteness is asked (|x| <= FLT_MAX), and ranges that refuse NaN and Inf
 * themselves elsewhere, as in traj_cmd_check. */
static LM_HOT bool traj_timing_valid(const gait_timing_t *tm, float period_s, float dt_s)
{
    return fabsf(tm->step_phase) <= FLT_MAX && tm->duty > 0.0f && tm->duty <= 1.0f &&
           tm->step_cycles > 0.0f && tm->step_cycles <= FLT_MAX && tm->progress >= 0.0f &&
           tm->progress <= 1.0f &&
           (tm->stage == GAIT_STAGE_SUPPORT || tm->stage == GAIT_STAGE_TRANSFER) &&
           period_s > 0.0f && period_s <= FLT_MAX && dt_s >= 0.0f && dt_s <= 1.0f;
}

static void traj_copy_out(const traj_leg_t *st, float foot_out[3])
{
    for (int i = 0; i < 3; i++) {
        foot_out[i] = lm_is_finite(st->foot[i]) ? st->foot[i] : 0.0f;
    }
}

/* traj_copy_out for the end of an update: x - x is +0 for a finite x and NaN for NaN or Inf,
 * so one test passes the usual three finite coordinates (the same values). */
static LM_HOT void traj_copy_out_updated(const traj_leg_t *st, float foot_out[3])
{
    float x = st->foot[0];
    float y = st->foot[1];
    float z = st->foot[2];
    if ((x - x) + (y - y) + (z - z) == 0.0f) {
        foot_out[0] = x;
        foot_out[1] = y;
        foot_out[2] = z;
    } else {
        traj_copy_out(st, foot_out);
    }
}

/* Foot position in a transfer at progress tau in [0, 1] lasting transfer_s seconds. */
static void traj_transfer_point(traj_leg_t *st, const traj_leg_config_t *cfg, float tau,
                                float transfer_s, float support_s)
{
    /* The landing point and the ground's velocity there depend on the command, the support
     * time and the neutral foothold alone: on the same bits as in the last transfer tick (most
     * of a transfer's ticks, between clock samples) they are what it computed
     * (tests/target/test_fast_paths). */
    uint32_t sb;
    uint32_t nb[2];
    memcpy(&sb, &support_s, sizeof sb);
    memcpy(nb, cfg->neutral, sizeof nb);
    if (!(st->land_valid && sb == st->land_support_bits && nb[0] == st->land_neutral_bits[0] &&
          nb[1] == st->land_neutral_bits[1])) {
        float p[2] = {0.0f, 0.0f};
        traj_landing_point(cfg, &st->cmd, support_s, p);
        st->land[0] = p[0];
        st->land[1] = p[1];
        traj_ground_velocity(&st->cmd, p, st->land_vel);
        st->land_support_bits = sb;
        st->land_neutral_bits[0] = nb[0];
        st->land_neutral_bits[1] = nb[1];
        st->land_valid = true;
    }
    const float *p1 = st->land;
    const float *v1 = st->land_vel;
    float t2 = tau * tau;
    float t3 = t2 * tau;
    float h00 = 2.0f * t3 - 3.0f * t2 + 1.0f;
    float h10 = t3 - 2.0f * t2 + tau;
    float h01 = -2.0f * t3 + 3.0f * t2;
    float h11 = t3 - t2;
    /* Cubic Hermite in the body frame: the end velocities are the ground's, so the foot leaves
     * and meets the ground at rest relative to it. */
    for (int i = 0; i < 2; i++) {
        st->foot[i] = h00 * st->lift[i] + h10 * transfer_s * st->lift_vel[i] + h01 * p1[i] +
                      h11 * transfer_s * v1[i];
    }
    st->land_left_s = (1.0f - tau) * transfer_s;
    /* Height above the ground as it is now, not as it was at lift-off: while the body height
     * ramps the ground moves in the body frame, and the foot must meet it at rest. */
    float one_m = 1.0f - tau;
    float bump = 16.0f * t2 * one_m * one_m;
    st->foot[2] = -st->height + st->step_height * bump;
}

traj_status_t traj_check_config(const traj_leg_config_t *cfg)
{
    return traj_config_check(cfg);
}

traj_status_t traj_check_timing(const gait_timing_t *tm, float period_s, float dt_s)
{
    if (tm == NULL) {
        return TRAJ_ERR_NULL;
    }
    return traj_timing_valid(tm, period_s, dt_s) ? TRAJ_OK : TRAJ_ERR_TIMING;
}

/* The start on the first update, and a changed command checked and taken (or refused). */
static LM_HOT traj_status_t traj_take_cmd(traj_leg_t *st, const traj_leg_config_t *cfg,
                                          const traj_cmd_t *cmd)
{
    if (!st->started) {
        return traj_leg_init(st, cfg, cmd);
    }
    if (cmd == NULL || !traj_cmd_same(cmd, &st->cmd)) {
        if (traj_cmd_check(cmd) != TRAJ_OK) {
            return TRAJ_ERR_COMMAND;
        }
        st->cmd = *cmd;
        st->land_valid = false; /* computed from the command that was */
    }
    return TRAJ_OK;
}

/* The body height, the stage change and the foot for this tick, on checked input. */
static LM_HOT void traj_advance(traj_leg_t *st, const traj_leg_config_t *cfg,
                                const gait_timing_t *tm, float period_s, float dt_s)
{
    /* Body height: rate limited so the support feet never jump. */
    float max_dh = cfg->height_rate_max * dt_s;
    float dh = st->cmd.body_height - st->height;
    st->height += (dh > max_dh) ? max_dh : ((dh < -max_dh) ? -max_dh : dh);

    float step_s = tm->step_cycles * period_s;
    float transfer_s = (1.0f - tm->duty) * step_s;
    float support_s = tm->duty * step_s;

    if (tm->stage == GAIT_STAGE_SUPPORT) {
        float xy[2] = {st->foot[0], st->foot[1]};
        if (st->stage == GAIT_STAGE_TRANSFER && !st->hold) {
            /* Touched down since the last tick: on the landing point the transfer aimed at,
             * carried along by the ground for the part of the support already elapsed. A
             * support without steps (duty 1, a transition into stand) has no progress that
             * measures it: the rest of the transfer tells how long the foot has been down. */
            float down_s = tm->progress * support_s;
            if (!(tm->duty < 1.0f)) {
                float left = dt_s - st->land_left_s;
                down_s = (left > 0.0f) ? left : 0.0f;
            }
            traj_ground_flow(&st->cmd, down_s, st->land, xy);
        } else {
            traj_ground_flow(&st->cmd, dt_s, st->foot, xy);
        }
        st->foot[0] = xy[0];
        st->foot[1] = xy[1];
        st->foot[2] = -st->height;
        st->hold = false;
    } else {
        if (st->stage == GAIT_STAGE_SUPPORT) {
            /* Lift-off since the last tick: where the support foot was at that instant. A
             * transfer already well under way (start-up, a clock jump) is skipped instead of
             * rushed: the foot could not make the landing point without a dash. */
            float into = tm->progress * transfer_s;
            st->hold = into > 2.0f * dt_s + TRAJ_LATE_MARGIN_S;
            float before = dt_s - into;
            float xy[2] = {st->foot[0], st->foot[1]};
            traj_ground_flow(&st->cmd, (before > 0.0f) ? before : 0.0f, st->foot, xy);
            st->lift[0] = xy[0];
            st->lift[1] = xy[1];
            st->lift[2] = -st->height;
            traj_ground_velocity(&st->cmd, xy, st->lift_vel);
            st->step_height = st->cmd.step_height;
        }
        if (st->hold) {
            float xy[2] = {st->foot[0], st->foot[1]};
            traj_ground_flow(&st->cmd, dt_s, st->foot, xy);
            st->foot[0] = xy[0];
            st->foot[1] = xy[1];
            st->foot[2] = -st->height;
        } else {
            traj_transfer_point(st, cfg, tm->progress, transfer_s, support_s);
        }
    }
    st->stage = tm->stage;
}
/* traj_update after its checks; inlined in both, so that the node's step (one caller) is
 * inlined in turn. timing_ok false: the command is taken and the foot held. */
static LM_HOT traj_status_t traj_run(traj_leg_t *st, const traj_leg_config_t *cfg,
                                     const gait_timing_t *tm, const traj_cmd_t *cmd, float period_s,
                                     float dt_s, float foot_out[3], bool timing_ok)
{
    bool starting = !st->started;
    traj_status_t status = traj_take_cmd(st, cfg, cmd);
    if (starting && status != TRAJ_OK) {
        traj_copy_out(st, foot_out);
        return status;
    }
    if (!timing_ok) {
        traj_copy_out(st, foot_out);
        return TRAJ_ERR_TIMING;
    }
    traj_advance(st, cfg, tm, period_s, dt_s);
    traj_copy_out_updated(st, foot_out);
    return status;
}

traj_status_t traj_step(traj_leg_t *st, const traj_leg_config_t *cfg, const gait_timing_t *tm,
                        const traj_cmd_t *cmd, float period_s, float dt_s, float foot_out[3])
{
    return traj_run(st, cfg, tm, cmd, period_s, dt_s, foot_out, true);
}

traj_status_t traj_update(traj_leg_t *st, const traj_leg_config_t *cfg, const gait_timing_t *tm,
                          const traj_cmd_t *cmd, float period_s, float dt_s, float foot_out[3])
{
    if (foot_out == NULL || st == NULL) {
        return TRAJ_ERR_NULL;
    }
    if (cfg == NULL || tm == NULL) {
        traj_copy_out(st, foot_out);
        return TRAJ_ERR_NULL;
    }
    if (traj_config_check(cfg) != TRAJ_OK) {
        traj_copy_out(st, foot_out);
        return TRAJ_ERR_CONFIG;
    }
    /* Bad timing holds the foot, but the command is still taken (or the start refused). */
    return traj_run(st, cfg, tm, cmd, period_s, dt_s, foot_out,
                    traj_timing_valid(tm, period_s, dt_s));
}
