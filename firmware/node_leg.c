/* The node's leg (see node_leg.h). */
#include "node_leg.h"

#include <math.h>
#include <string.h>

#include "legmath.h"
#include "legproto.h"

#define NODE_LEG_OFF_EPS     1e-3f  /* cycles: offsets closer than this are the same clock */
#define NODE_LEG_NEUTRAL_EPS 1e-4f  /* m: the foot is at the neutral stance */
#define NODE_LEG_PERIOD_MAX  100.0f /* s: gait period used while the clock stands still */

void node_leg_default_cmd(const param_values_t *p, traj_cmd_t *cmd)
{
    cmd->vx = 0.0f;
    cmd->vy = 0.0f;
    cmd->yaw_rate = 0.0f;
    cmd->body_height = p->body_height;
    cmd->step_height = p->step_height;
}

/* Library gait `id` for this robot with the duty override, triggers moved by -off so that it
 * is expressed in the leg clock frame, built into gait slot `slot`. False when the library has
 * no such gait (the slot unchanged). The legs past the leg count are written only when they
 * do not already hold what gait_build puts there: the same bytes either way. */
static bool gait_for(node_leg_t *leg, const param_values_t *p, uint8_t id, float off, unsigned slot)
{
    gait_id_t gid = (gait_id_t)id;
    uint8_t legs = (uint8_t)p->leg_count;
    float tail = gait_build_tail_duty(gid, p->duty);
    gait_t *g = &leg->gait[slot];
    bool kept = legs >= leg->tail_from[slot] && tail == leg->tail_duty[slot];
    gait_status_t st = kept ? gait_build_over(gid, legs, (int8_t)p->waves, p->duty, off, g)
                            : gait_build(gid, legs, (int8_t)p->waves, p->duty, off, g);
    if (st != GAIT_OK) {
        return false;
    }
    leg->tail_from[slot] = legs;
    leg->tail_duty[slot] = tail;
    return true;
}

/* The gait followed, and the other slot (a plan's target). */
static gait_t *cur(node_leg_t *leg)
{
    return &leg->gait[leg->cur_slot];
}

static gait_t *next(node_leg_t *leg)
{
    return &leg->gait[leg->cur_slot ^ 1u];
}

bool node_leg_setup(node_leg_t *leg, const param_values_t *p)
{
    memset(leg, 0, sizeof *leg);
    leg->geom.hip[0] = p->hip_x;
    leg->geom.hip[1] = p->hip_y;
    leg->geom.hip[2] = p->hip_z;
    leg->geom.abd_offset = p->abd_offset;
    leg->geom.thigh = p->thigh;
    leg->geom.calf = p->calf;
    for (unsigned j = 0; j < 3u; j++) {
        leg->geom.q_min[j] = p->jmin[j];
        leg->geom.q_max[j] = p->jmax[j];
    }
    leg->geom.knee_dir = p->knee_forward ? LEG_KNEE_FORWARD : LEG_KNEE_BACKWARD;
    leg->traj_cfg.neutral[0] = p->neutral_x;
    leg->traj_cfg.neutral[1] = p->neutral_y;
    leg->traj_cfg.height_rate_max = p->neutral_speed;
    /* Checked once here (nothing else writes traj_cfg): the trajectory then skips it. */
    leg->traj_cfg_ok = traj_check_config(&leg->traj_cfg) == TRAJ_OK;
    node_leg_default_cmd(p, &leg->cmd);
    leg->rate_hold = 1.0f;
    leg->mode = NODE_LEG_IDLE;
    leg->cur_id = GAIT_STAND;
    /* The clear above left both slots' legs at trigger 0 and duty 0 (tail_from, tail_duty 0). */
    bool ok = gait_for(leg, p, GAIT_STAND, 0.0f, leg->cur_slot);
    /* Sealed once here, so the IK solve on every tick skips the full geometry check, and, as
     * nothing but this function writes the geometry, the fingerprint that notices a change. */
    leg->geom_sealed = leg_geom_seal(&leg->geom) == LEG_IK_OK;
    return ok && leg->geom_sealed;
}

bool node_leg_reconfigure(node_leg_t *leg, const param_values_t *p)
{
    bool was_valid = leg->q_valid;
    float q[3];
    memcpy(q, leg->q_cmd, sizeof q);
    bool ok = node_leg_setup(leg, p);
    if (was_valid) {
        node_leg_seed(leg, q);
    }
    return ok;
}

void node_leg_seed(node_leg_t *leg, const float q[3])
{
    for (unsigned j = 0; j < 3u; j++) {
        leg->q_cmd[j] = lm_is_finite(q[j]) ? q[j] : 0.0f;
        leg->q_goal[j] = leg->q_cmd[j];
    }
    leg->q_valid = true;
    (void)leg_fk(&leg->geom, leg->q_cmd, leg->foot);
}

void node_leg_idle(node_leg_t *leg, bool forget)
{
    leg->mode = NODE_LEG_IDLE;
    leg->in_transition = false;
    if (forget) {
        leg->q_valid = false;
    }
}

void node_leg_params_changed(node_leg_t *leg)
{
    leg->plan_gait_valid = false;
}

LM_RARE void node_leg_approach(node_leg_t *leg, const traj_cmd_t *cmd)
{
    leg->mode = NODE_LEG_APPROACH;
    leg->cmd = *cmd;
    leg->in_transition = false;
    leg->neutral_reached = false;
    if (leg->q_valid) {
        (void)leg_fk(&leg->geom, leg->q_cmd, leg->foot);
    }
}

LM_RARE void node_leg_start_gait(node_leg_t *leg, const traj_cmd_t *cmd, float phase)
{
    leg->mode = NODE_LEG_GAIT;
    leg->cmd = *cmd;
    (void)traj_leg_init(&leg->traj, &leg->traj_cfg, cmd);
    leg->in_transition = false;
    leg->cur_off = 0.0f;
    leg->off = 0.0f;
    leg->clock = lm_wrap01(phase);
    /* cur stays the stand gait set up by node_leg_setup or the last transition to stand. */
    leg->cur_id = GAIT_STAND;
}

bool node_leg_standing(const node_leg_t *leg)
{
    return leg->mode != NODE_LEG_GAIT || (!leg->in_transition && leg->cur_id == GAIT_STAND);
}

/* Moves the foot target towards the neutral stance by at most speed * dt. */
static void approach_step(node_leg_t *leg, const param_values_t *p, float dt)
{
    float goal[3] = {p->neutral_x, p->neutral_y, -leg->cmd.body_height};
    float d[3], dist2 = 0.0f;
    for (unsigned i = 0; i < 3u; i++) {
        d[i] = goal[i] - leg->foot[i];
        dist2 += d[i] * d[i];
    }
    float dist = sqrtf(dist2);
    float step = p->neutral_speed * dt;
    if (dist <= step || dist < NODE_LEG_NEUTRAL_EPS) {
        memcpy(leg->foot, goal, sizeof goal);
        leg->neutral_reached = true;
        return;
    }
    for (unsigned i = 0; i < 3u; i++) {
        leg->foot[i] += d[i] * (step / dist);
    }
}

/* Plans a transition from the current gait to (id, off); falls back to a direct switch when the
 * locomotion core refuses (the output limiter then keeps the joints continuous, flagged). Not
 * inlined: it runs once per gait change, and inlined into gait_step it cost the steady tick
 * about 10 instructions (bench_node). */
__attribute__((noinline)) static void plan(node_leg_t *leg, const param_values_t *p, uint8_t id,
                                           float off, uint32_t *transitions)
{
    /* Built straight into the other slot: it is only read while plan_gait_valid, which a
     * plan sets again below, or taken over at once. */
    gait_t *b = next(leg);
    leg->plan_gait_valid = false;
    if (!gait_for(leg, p, id, off, leg->cur_slot ^ 1u)) {
        return; /* unknown for this robot: the frame check refuses such gaits before */
    }
    if (id == GAIT_STAND && leg->cur_id == GAIT_STAND) {
        leg->cur_slot ^= 1u; /* no steps: an offset does not move any foot */
        leg->cur_off = off;
        return;
    }
    /* Both gaits came from gait_for (gait_build): no second check of either. */
    gait_status_t st =
        gait_transition_start_leg_built(cur(leg), b, (uint8_t)p->leg_index, leg->clock, &leg->plan);
    (*transitions)++;
    if (st != GAIT_OK) {
        leg->cur_slot ^= 1u;
        leg->cur_id = id;
        leg->cur_off = off;
        return;
    }
    leg->in_transition = true;
    leg->plan_steps_due = true;
    leg->plan_id = id;
    leg->plan_off = off;
    leg->plan_u = 0.0f;
    leg->plan_gait_valid = true;
}

static void advance_clock(node_leg_t *leg, const node_leg_input_t *in)
{
    float before = leg->clock;
    if (in->rate >= NODE_LEG_RATE_MIN) {
        leg->rate_hold = in->rate;
    }
    if (in->jumped) {
        /* The clock keeps running; the offset absorbs the jump and a transition follows. */
        leg->clock = lm_wrap01(leg->clock + in->rate * in->dt);
        leg->off = lm_wrap01(in->phase - leg->clock);
    } else if (in->rate < NODE_LEG_RATE_MIN && leg->timing.stage == GAIT_STAGE_TRANSFER) {
        /* The master stopped the clock mid-swing: finish the swing at the last rate. */
        leg->clock = lm_wrap01(leg->clock + leg->rate_hold * in->dt);
        leg->off = lm_wrap01(in->phase - leg->clock);
        leg->cur_off = leg->off; /* the same gait, expressed on the moved clock */
    } else if (leg->off == 0.0f) {
        leg->clock = in->phase; /* already in [0, 1): lm_wrap01 would return it unchanged */
    } else {
        leg->clock = lm_wrap01_fast(in->phase - leg->off);
    }
    if (leg->in_transition) {
        float du = lm_wrap_half(leg->clock - before);
        leg->plan_u += du > 0.0f ? du : 0.0f;
    }
}

static void gait_step(node_leg_t *leg, const param_values_t *p, const node_leg_input_t *in,
                      uint32_t *transitions)
{
    advance_clock(leg, in);
    uint8_t want = in->gait;
    uint8_t have = leg->in_transition ? leg->plan_id : leg->cur_id;
    float have_off = leg->in_transition ? leg->plan_off : leg->cur_off;
    bool off_moved = leg->off != have_off && /* equal in almost every tick */
                     fabsf(lm_wrap_half(leg->off - have_off)) > NODE_LEG_OFF_EPS;
    bool planned = !leg->in_transition && (want != have || off_moved);
    if (planned) {
        plan(leg, p, want, leg->off, transitions);
    }
    if (leg->in_transition) {
        if (leg->plan_steps_due && !planned) {
            /* The second tick of the plan, from the gaits it was made from: a is followed
             * throughout and b stays in the other slot until the plan ends. */
            gait_transition_set_steps_built(cur(leg), next(leg), &leg->plan);
            leg->plan_steps_due = false;
        }
        bool done = gait_transition_leg_timing(&leg->plan, leg->plan_u, &leg->timing);
        if (done) {
            /* gait_for(plan_id, plan_off) as the plan built it, unchanged since; or built
             * again after a parameter change */
            if (leg->plan_gait_valid ||
                gait_for(leg, p, leg->plan_id, leg->plan_off, leg->cur_slot ^ 1u)) {
                leg->cur_slot ^= 1u;
            }
            leg->plan_gait_valid = false;
            leg->plan_steps_due = false;
            leg->cur_id = leg->plan_id;
            leg->cur_off = leg->plan_off;
            leg->in_transition = false;
        }
    }
    if (!leg->in_transition) {
        gait_leg_timing(gait_leg(cur(leg), (uint8_t)p->leg_index), leg->clock, &leg->timing);
    }
    float rate = in->rate >= NODE_LEG_RATE_MIN ? in->rate : leg->rate_hold;
    float period = rate > 1.0f / NODE_LEG_PERIOD_MAX ? 1.0f / rate : NODE_LEG_PERIOD_MAX;
    /* Between transitions the timing is gait_leg_timing's, which always passes the trajectory's
     * timing check, as does this period with a dt in range; a transition's is checked here.
     * The configuration was checked once: the step without the checks. */
    bool timing_ok = leg->in_transition ? traj_check_timing(&leg->timing, period, in->dt) == TRAJ_OK
                                        : in->dt >= 0.0f && in->dt <= 1.0f;
    if (timing_ok && leg->traj_cfg_ok) {
        (void)traj_step(&leg->traj, &leg->traj_cfg, &leg->timing, in->cmd, period, in->dt,
                        leg->foot);
    } else {
        (void)traj_update(&leg->traj, &leg->traj_cfg, &leg->timing, in->cmd, period, in->dt,
                          leg->foot);
    }
}

uint8_t node_leg_step(node_leg_t *leg, const param_values_t *p, const node_leg_input_t *in,
                      uint32_t *transitions)
{
    uint8_t flags = 0;
    if (leg->mode == NODE_LEG_IDLE) {
        return 0;
    }
    if (leg->mode == NODE_LEG_APPROACH) {
        leg->cmd.body_height = in->cmd->body_height;
        approach_step(leg, p, in->dt);
    } else {
        gait_step(leg, p, in, transitions);
        if (leg->in_transition) {
            flags |= NODE_LEG_TRANSITION;
        }
    }
    leg->ik_status = leg->geom_sealed ? leg_ik_solve_sealed(&leg->geom, leg->foot, leg->q_goal)
                                      : leg_ik_solve(&leg->geom, leg->foot, leg->q_goal);
    leg->clamp_flags = 0;
    for (unsigned j = 0; j < 3u && (leg->ik_status & LEG_IK_JOINT_LIMIT) != 0u; j++) {
        if (leg->q_goal[j] <= leg->geom.q_min[j] || leg->q_goal[j] >= leg->geom.q_max[j]) {
            leg->clamp_flags |= (uint8_t)(PROTO_LEGF_CLAMP_J0 << j);
        }
    }
    if (leg->ik_status != LEG_IK_OK) {
        flags |= NODE_LEG_IK_CLAMPED;
    }
    if (!leg->q_valid) {
        node_leg_seed(leg, leg->q_goal);
    }
    float step_max = p->joint_rate_max * in->dt_out;
    bool limited = false;
    for (unsigned j = 0; j < 3u; j++) {
        leg->q_cmd[j] = node_step_toward(leg->q_cmd[j], leg->q_goal[j], step_max, &limited);
    }
    if (limited) {
        flags |= NODE_LEG_RATE_LIMITED;
    }
    return flags;
}
