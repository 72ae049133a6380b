/* The decide stage (see node_core.h): one pure function from the core state, this tick's
 * events and sensed inputs, the time and the capped dt to the next state and the actions. */
#include "node_svc.h"

#include <string.h>

#include "legmath.h"

/* The leg's flags are the node's (node_leg.h cannot include node.h). */
_Static_assert(NODE_LEG_RATE_LIMITED == NODE_FLAG_RATE_LIMITED, "leg flag differs");
_Static_assert(NODE_LEG_IK_CLAMPED == NODE_FLAG_IK_CLAMPED, "leg flag differs");
_Static_assert(NODE_LEG_TRANSITION == NODE_FLAG_TRANSITION, "leg flag differs");

void node_send(node_core_t *c, node_actions_t *out, const proto_frame_t *f, uint8_t tag)
{
    c->tick_tx++;
    if (out->n_frames >= NODE_FRAMES_MAX) {
        c->st.tx_dropped++;
        if (NODE_TAG_IS_EMCY(tag)) {
            node_emcy_refused(c, (uint16_t)(1u << (tag & 0x0Fu)));
        }
        return;
    }
    out->frame[out->n_frames] = *f;
    out->tag[out->n_frames] = tag;
    out->n_frames++;
}

void node_drop(node_core_t *c, node_rx_drop_t why)
{
    c->st.rx_drop[why]++;
}

void node_command_update(node_core_t *c)
{
    traj_cmd_t *cmd = &c->cmd;
    node_leg_default_cmd(&c->p, cmd);
    if (c->have_motion) {
        cmd->vx = c->motion.vx;
        cmd->vy = c->motion.vy;
        cmd->yaw_rate = c->motion.yaw_rate;
        if (c->motion.body_height > 0.0f) {
            cmd->body_height = c->motion.body_height;
        }
        cmd->step_height = c->motion.step_height;
    }
}

/* The tick period in force, and the dt cap that goes with it. */
static void set_tick(node_core_t *c, uint32_t tick_us)
{
    c->tick_us = tick_us;
    c->dt_cap = (float)(NODE_DT_TICKS * tick_us) * 1e-6f;
}

void node_core_init(node_core_t *c, const node_config_t *cfg, uint64_t now_us)
{
    memset(c, 0, sizeof *c);
    c->cfg = *cfg;
    set_tick(c, cfg->tick_us);
    c->now_us = now_us;
    c->st.state = NODE_INIT;
    c->st.state_since_us = now_us;
    c->boot_pending = true;
}

void node_actions_clear(node_actions_t *out)
{
    /* Only the header: the frame lists are written before they are counted. */
    out->outputs = NODE_OUT_KEEP;
    out->cal = 0u;
    out->rare = 0u;
    out->write = false;
    out->n_frames = 0u;
    out->n_trans = 0u;
}

void node_decide_boot(node_core_t *c, const node_sense_t *in, node_actions_t *out)
{
    c->boot_pending = false;
    c->fb_none = in->fb_none;
    param_defaults(&c->p, c->cfg.node_id, c->cfg.leg_index, c->cfg.leg_count, c->cfg.tick_us);
    c->boot_load = PARAM_LOAD_BLANK;
    if (in->store_failed) {
        c->err_latched |= NODE_ERR_STORE_IO;
    } else if (in->store != NULL) {
        c->boot_load = (uint8_t)param_image_load(&c->p, in->store, in->store_len);
    }
    if (c->boot_load == PARAM_LOAD_CORRUPT) {
        c->err_latched |= NODE_ERR_STORE_CORRUPT;
    }
    set_tick(c, c->p.tick_us);
    gclock_config_t g;
    gclock_config_default(&g);
    gclock_init(&c->clk, &g);
    c->filters_key = 0u; /* installed again at every boot */
    node_params_apply(c, out);
    if (!node_leg_setup(&c->leg, &c->p)) {
        c->err_latched |= NODE_ERR_CONFIG;
    }
    if (!c->stance_ok) {
        c->err_latched |= NODE_ERR_CONFIG; /* a stored set that cannot stand: FAULT */
    }
    /* The outputs are off here (node_init, or RESET turned them off). */
    c->cal_pending = true;
    out->cal |= NODE_CAL_BOOT;
    c->have_motion = false;
    node_command_update(c);
    c->clock_good_run = 0;
    c->st.ladder = NODE_LADDER_TRACKING;
    out->rare |= NODE_ACT_WATCHDOG;
    node_telemetry_start(c);
}

/* What the previous tick's actions did. */
static void take_report(node_core_t *c, const node_report_t *r, node_actions_t *out)
{
    if ((r->failed | r->cal) == 0u && r->emcy_failed == 0u) {
        return;
    }
    if ((r->failed & (NODE_FAILED_ENABLE | NODE_FAILED_DISABLE | NODE_FAILED_WRITE)) != 0u) {
        c->err_latched |= NODE_ERR_JOINT;
    }
    if (r->cal != 0u) {
        if ((r->failed & NODE_FAILED_CAL) == 0u) {
            c->cal_pending = false;
        } else {
            if ((r->cal & NODE_CAL_WRITE) != 0u) {
                node_params_undo_cal(c, out);
            }
            if ((r->cal & (NODE_CAL_BOOT | NODE_CAL_DEFAULTS | NODE_CAL_ENABLE)) != 0u) {
                c->err_latched |= NODE_ERR_CONFIG; /* the outputs stay off */
                c->config_index = 0x0080u;
            }
        }
    }
    if ((r->failed & NODE_FAILED_COMMIT) != 0u) {
        c->err_latched |= NODE_ERR_STORE_IO;
    }
    if ((r->failed & NODE_FAILED_WATCHDOG) != 0u) {
        c->err_latched |= NODE_ERR_CONFIG;
    }
    if ((r->failed & NODE_FAILED_DIAG) != 0u) {
        c->diag_now = true; /* sent again once the controller is on the bus */
    }
    if (r->emcy_failed != 0u) {
        node_emcy_refused(c, r->emcy_failed);
    }
}

static uint8_t count_up(uint8_t n)
{
    return n < UINT8_MAX ? (uint8_t)(n + 1u) : n;
}

/* True when the controller went into state s in this tick: not in it at the last tick, and in
 * it now or reported in it meanwhile (a bus-off that came and went between two ticks). */
static bool entered(const node_core_t *c, const node_sense_t *in, hal_can_state_t s)
{
    return c->can_prev != (uint8_t)s &&
           (in->can == s || (in->can_seen & (1u << (unsigned)s)) != 0u);
}

/* A change of the controller state: counted for DIAG (bus-offs, stops), which goes at once. */
static void can_changed(node_core_t *c, const node_sense_t *in)
{
    bool off = entered(c, in, HAL_CAN_BUS_OFF);
    bool stop = entered(c, in, HAL_CAN_STOPPED);
    c->bus_offs = off ? count_up(c->bus_offs) : c->bus_offs;
    c->link_downs = stop ? count_up(c->link_downs) : c->link_downs;
    if (off) {
        c->err_hold |= NODE_ERR_CAN_BUS_OFF; /* also when it came and went between two ticks */
    }
    if (off || stop || in->can != (hal_can_state_t)c->can_prev) {
        c->diag_now = c->p.diag_ms != 0u;
    }
    c->can_prev = (uint8_t)in->can;
}

/* Controller state and receive ring. A stopped controller (HAL_CAN_STOPPED) takes the node
 * off the bus: nothing it sends meanwhile gets out, so the bit is held until, with the link
 * back, its EMCY has gone out (the HAL took it: the report of the next tick says) and a
 * HEARTBEAT has shown it; then it clears (EMCY cleared). Bus-off is held the same way until
 * the controller is error-active again (ERROR_WARNING is error-active with a counter above
 * 96) and its EMCY has gone out: the recovery the node asks for ends it, and DIAG keeps the
 * count. */
LM_RARE static void watch_can_change(node_core_t *c, const node_sense_t *in, node_actions_t *out)
{
    if (in->can != (hal_can_state_t)c->can_prev || in->can_seen != 0u) {
        can_changed(c, in);
    }
    c->link_down = in->can == HAL_CAN_STOPPED;
    if (c->link_down) {
        c->err_hold |= NODE_ERR_CAN_DOWN;
        c->down_shown = false;
    } else if ((c->err_hold & NODE_ERR_CAN_DOWN) != 0u &&
               (c->down_shown || c->p.heartbeat_ms == 0u) &&
               (c->err_sent & NODE_ERR_CAN_DOWN) != 0u) {
        c->err_hold &= (uint16_t)~NODE_ERR_CAN_DOWN;
    }
    if ((c->err_hold & NODE_ERR_CAN_BUS_OFF) != 0u && in->can <= HAL_CAN_ERROR_WARNING &&
        (c->err_sent & NODE_ERR_CAN_BUS_OFF) != 0u) {
        c->err_hold &= (uint16_t)~NODE_ERR_CAN_BUS_OFF;
    }
    if (in->can == HAL_CAN_BUS_OFF) {
        c->err_hold |= NODE_ERR_CAN_BUS_OFF;
        if (c->now_us >= c->next_recover_us) { /* ISO 11898 recovery, at most every 100 ms */
            out->rare |= NODE_ACT_RECOVER;
            c->next_recover_us = c->now_us + NODE_RECOVER_US;
        }
    }
}

static void watch_can(node_core_t *c, const node_sense_t *in, node_actions_t *out)
{
    /* Most ticks: on the bus, no change, no bit held. watch_can_change would then only set
     * the link up: every other branch of it tests a change, a held bit or a state above
     * ERROR_WARNING. */
    if (in->can <= HAL_CAN_ERROR_WARNING && in->can == (hal_can_state_t)c->can_prev &&
        in->can_seen == 0u && (c->err_hold & (NODE_ERR_CAN_DOWN | NODE_ERR_CAN_BUS_OFF)) == 0u) {
        c->link_down = false;
    } else {
        watch_can_change(c, in, out);
    }
    if (in->rx_overflow != c->st.rx_overflow) {
        c->st.rx_overflow = in->rx_overflow;
        c->err_latched |= NODE_ERR_RX_OVERFLOW;
    }
}

LM_RARE static void on_motion(node_core_t *c, const proto_motion_t *m)
{
    /* A body height the leg cannot reach is refused, not clamped (0: keep the default). */
    if (m->body_height > 0.95f * (c->p.thigh + c->p.calf)) {
        node_drop(c, NODE_DROP_RANGE);
        return;
    }
    c->motion = *m;
    c->have_motion = true;
    node_command_update(c);
    c->st.rx_accepted++;
}

static void on_events(node_core_t *c, const node_event_t *ev, size_t n_ev, const node_sense_t *in,
                      node_actions_t *out)
{
    for (size_t i = 0; i < n_ev; i++) {
        const node_event_t *e = &ev[i];
        switch (e->kind) {
        case NODE_EV_ESTOP:
        case NODE_EV_CMD:
            node_command(c, e, in, out);
            break;
        case NODE_EV_CLOCK:
            node_clock_sample(c, e);
            break;
        case NODE_EV_MOTION:
            on_motion(c, &e->u.motion);
            break;
        default:
            node_param_request(c, &e->u.param, in, out);
            break;
        }
    }
}

/* A MOTION step (or the ladder's stop) becomes a ramp at accel_max, so that the swing's
 * landing point, which depends on the command, moves continuously. */
static void ramp_cmd(node_core_t *c, traj_cmd_t *cmd, float dt)
{
    if (c->ramp.vx == cmd->vx && c->ramp.vy == cmd->vy && c->ramp.yaw_rate == cmd->yaw_rate) {
        /* At the command (steady motion): the steps below would leave the ramp as it is. They
         * turn a -0 into +0, but the ramp is never -0: it starts at +0, and a sum is -0 only
         * when both terms are (tests/target/test_fast_paths). */
        cmd->vx = c->ramp.vx;
        cmd->vy = c->ramp.vy;
        cmd->yaw_rate = c->ramp.yaw_rate;
        return;
    }
    float step = c->p.accel_max * dt;
    bool limited = false; /* a ramp is meant to act: nothing to flag */
    c->ramp.vx = node_step_toward(c->ramp.vx, cmd->vx, step, &limited);
    c->ramp.vy = node_step_toward(c->ramp.vy, cmd->vy, step, &limited);
    c->ramp.yaw_rate = node_step_toward(c->ramp.yaw_rate, cmd->yaw_rate, step, &limited);
    cmd->vx = c->ramp.vx;
    cmd->vy = c->ramp.vy;
    cmd->yaw_rate = c->ramp.yaw_rate;
}

static bool operational(node_state_t s)
{
    return s == NODE_STANDING || s == NODE_WALKING;
}

/* The leg pipeline for this tick and the joint write; returns the leg's flags. */
static uint8_t motion(node_core_t *c, float dt, float dt_out, uint64_t age, bool outputs_on,
                      const node_sense_t *in, node_actions_t *out)
{
    traj_cmd_t cmd = c->cmd;
    uint8_t gait = GAIT_STAND;
    if (operational(c->st.state) || c->st.state == NODE_SAFE) {
        gait = node_ladder(c, age, &cmd, in, out);
    }
    if (operational(c->st.state) && node_leg_at_neutral(&c->leg)) {
        node_leg_start_gait(&c->leg, &cmd, c->tick_phase);
    }
    if (node_leg_mode(&c->leg) != NODE_LEG_GAIT) {
        c->ramp.vx = 0.0f; /* a gait always starts from rest */
        c->ramp.vy = 0.0f;
        c->ramp.yaw_rate = 0.0f;
    }
    ramp_cmd(c, &cmd, dt_out);
    node_leg_input_t li;
    li.phase = c->tick_phase;
    c->st.rate = gclock_rate(&c->clk);
    li.rate = c->clock_mode == PROTO_CLOCK_RUN ? c->st.rate : 0.0f;
    li.jumped = c->leg_jumped;
    li.gait = gait;
    li.cmd = &cmd;
    li.dt = dt;
    li.dt_out = dt_out;
    c->leg_jumped = false;
    uint8_t flags = node_leg_step(&c->leg, &c->p, &li, &c->st.transitions);
    if (operational(c->st.state) && node_leg_standing(&c->leg) != (c->st.state == NODE_STANDING)) {
        (void)node_sm_fire(c, c->st.state == NODE_STANDING ? NODE_SM_LEG_WALKS : NODE_SM_LEG_STANDS,
                           NULL, in, out);
    }
    const float *q = node_leg_q(&c->leg);
    if (c->outputs_wanted && outputs_on && node_leg_q_valid(&c->leg)) {
        out->write = true;
        float step = 0.0f; /* the largest joint step of this write (a NaN is never larger) */
        for (unsigned j = 0; j < HAL_JOINTS; j++) {
            out->q[j] = q[j];
            float d = fabsf(q[j] - c->st.joint_cmd[j]);
            step = d > step ? d : step;
        }
        if (c->outputs_written && step > c->st.max_joint_step) {
            c->st.max_joint_step = step;
        }
        c->outputs_written = true;
    } else {
        c->outputs_written = false;
    }
    const float *foot = node_leg_foot(&c->leg);
    for (unsigned j = 0; j < HAL_JOINTS; j++) {
        c->st.joint_cmd[j] = q[j];
        c->st.foot[j] = foot[j];
    }
    return flags;
}

/* The dt the output limiter and the command ramps get: at most NODE_DT_TICKS tick periods,
 * so that a loop that stalled (200 ms of a descheduled process, a flash erase) cannot make a
 * joint step joint_rate_max x the stall in one tick. The trajectory and the approach to
 * neutral follow the time that passed: the ground moved on meanwhile, and the limiter smooths
 * what that asks of the joints. */
static float capped_dt(const node_core_t *c, float dt)
{
    return dt < c->dt_cap ? dt : c->dt_cap;
}

void node_decide(node_core_t *c, const node_event_t *ev, size_t n_ev, const node_sense_t *in,
                 uint64_t now_us, float dt, node_actions_t *out)
{
    node_actions_clear(out);
    c->now_us = now_us > c->now_us ? now_us : c->now_us;
    if (!(dt >= 0.0f && dt <= 1.0f)) {
        dt = dt > 1.0f ? 1.0f : 0.0f; /* NaN or negative: no time; the trajectory takes <= 1 s */
    }
    float dt_out = capped_dt(c, dt);
    c->st.ticks++;
    c->tick_tx = 0;
    take_report(c, &in->report, out);
    c->cal_changed = false;
    if (c->boot_pending) {
        node_decide_boot(c, in, out);
    }
    if (c->st.state == NODE_INIT) {
        (void)node_sm_fire(c, NODE_SM_BOOTED, NULL, in, out);
    }
    c->st.rx_frames += in->rx_frames;
    c->auth_mode = in->auth_mode;
    for (unsigned k = 0; k < NODE_DROP_KINDS && in->drop_kinds != 0u; k++) {
        if ((in->drop_kinds & (1u << k)) != 0u) {
            c->st.rx_drop[k] += in->rx_drop[k];
        }
    }
    on_events(c, ev, n_ev, in, out);
    gclock_advance_inline(&c->clk, c->now_us);
    /* The tracker does not change for the rest of the tick. Right after gclock_advance(now)
     * its reference time is now (or later, when a sample came stamped after it), so its phase
     * at now is phase_ref itself: what gclock_phase_at(now) would compute again, bit for bit
     * (tests/target/test_fast_paths), without a second slew and wrap. */
    c->tick_phase = c->clk.locked ? c->clk.phase_ref : 0.0f;
    uint64_t age = gclock_age_us(&c->clk, c->now_us);
    watch_can(c, in, out);
    if (in->outputs_on && in->fb_valid) {
        for (unsigned j = 0; j < HAL_JOINTS; j++) {
            if ((in->fb.flags[j] & HAL_JOINT_FB_FAULT) != 0u) {
                c->err_latched |= NODE_ERR_JOINT;
            }
        }
    }
    if ((c->err_latched & NODE_ERR_FAULTING) != 0u && c->st.state != NODE_ESTOP &&
        c->st.state != NODE_FAULT) {
        (void)node_sm_fire(c, NODE_SM_FAULT, NULL, in, out);
    }
    /* Outputs that should be off but are not known to be (the port refused a disable): ask
     * again, every tick, until it says off. */
    if (!c->outputs_wanted && in->outputs_on && out->outputs != NODE_OUT_ON) {
        out->outputs = NODE_OUT_OFF;
    }
    /* next_tm_us is the earliest deadline of every stream: most ticks stop at this one test */
    bool tm_due = c->now_us >= c->next_tm_us;
    if (tm_due && c->now_us >= c->next_joint_us && c->p.joint_ms != 0u && !c->fb_none) {
        node_telemetry_joint_sample(c, in); /* before motion(): the command the drives had */
    }
    /* What the outputs will be once act has done this tick's request. */
    bool doubtful = (in->report.failed & NODE_FAILED_DISABLE) != 0u; /* refused last time */
    bool outputs_on = out->outputs == NODE_OUT_ON ||
                      (in->outputs_on && (out->outputs != NODE_OUT_OFF || doubtful));
    uint8_t flags = motion(c, dt, dt_out, age, outputs_on, in, out);
    if (age > (uint64_t)c->p.clock_stale_ms * 1000u) {
        flags |= NODE_FLAG_CLOCK_STALE;
    }
    if (c->clk.locked) {
        flags |= NODE_FLAG_CLOCK_LOCKED;
    }
    if (node_leg_at_neutral(&c->leg)) {
        flags |= NODE_FLAG_AT_NEUTRAL;
    }
    /* OUTPUTS_ON as this tick's request leaves the drives; act corrects it when the port
     * refuses the enable. */
    c->st.flags = (uint8_t)(flags | (outputs_on ? NODE_FLAG_OUTPUTS_ON : 0u));
    /* In PREOP a set whose neutral stance is out of reach is reported (CONFIG, not latched: a
     * robot file's writes pass through such sets); START is refused while it is in place. */
    c->err_live =
        (uint16_t)((in->can == HAL_CAN_ERROR_PASSIVE ? NODE_ERR_CAN_PASSIVE : 0u) |
                   (c->st.state == NODE_SAFE ? NODE_ERR_CLOCK_LOST : 0u) |
                   (c->st.state == NODE_PREOP && !c->stance_ok ? NODE_ERR_CONFIG : 0u) |
                   ((node_leg_ik_status(&c->leg) & LEG_IK_INVALID_INPUT) ? NODE_ERR_IK : 0u) |
                   (c->auth_mode >= PROTO_AUTH_NO_KEY ? NODE_ERR_AUTH : 0u));
    c->st.error = (uint16_t)(c->err_live | c->err_hold | c->err_latched |
                             (c->st.state == NODE_ESTOP ? NODE_ERR_ESTOP : 0u));
    if (c->st.error != c->err_sent) {
        node_emcy(c, out);
    }
    if (tm_due || c->diag_now) {
        node_telemetry(c, in, outputs_on, out);
    }
    c->st.phase = c->tick_phase;
    c->st.leg_phase = node_leg_clock(&c->leg);
    c->st.gait = node_leg_gait(&c->leg);
    c->st.stage = (uint8_t)node_leg_timing(&c->leg)->stage;
}
