/* The telemetry schedule: HEARTBEAT, LEG_STATE, FOOT, DIAG and JOINT on their own grids of
 * deadlines, at most one of them packed per tick (firmware/README.md, "Telemetry and EMCY"). */
#include "node_svc.h"

#include "legmath.h"

/* First deadline of a stream: node id mod period (ms) staggers the legs, `slot` ticks
 * separate one node's streams. */
static uint64_t first_due(const node_core_t *c, uint32_t period_ms, unsigned slot)
{
    uint32_t off_ms = period_ms > 0u ? c->cfg.node_id % period_ms : 0u;
    return c->now_us + (uint64_t)off_ms * 1000u + (uint64_t)slot * c->tick_us;
}

/* JOINT's period: none for a port without joint_read. */
static uint32_t joint_period(const node_core_t *c)
{
    return c->fb_none ? 0u : c->p.joint_ms;
}

/* The streams in the order that breaks ties. */
#define STREAMS 5u

/* Stream k's deadline and, in *period_ms, its period (0: off); NULL for k >= STREAMS. The one
 * place that maps a stream's number to its fields. */
static uint64_t *stream_at(node_core_t *c, unsigned k, uint32_t *period_ms)
{
    switch (k) {
    case 0u:
        *period_ms = c->p.leg_state_ms;
        return &c->next_ls_us;
    case 1u:
        *period_ms = c->p.foot_ms;
        return &c->next_foot_us;
    case 2u:
        *period_ms = c->p.heartbeat_ms;
        return &c->next_hb_us;
    case 3u:
        *period_ms = c->p.diag_ms;
        return &c->next_diag_us;
    case 4u:
        *period_ms = joint_period(c);
        return &c->next_joint_us;
    default:
        *period_ms = 0u;
        return NULL;
    }
}

/* One stream into the running earliest deadline (*t) and its stream (*k): a stream that is
 * on and due sooner, strictly, so that on a tie the first in STREAMS order stays. */
static void sooner(uint64_t *t, unsigned *k, unsigned stream, uint32_t period_ms, uint64_t next_us)
{
    if (period_ms != 0u && next_us < *t) {
        *t = next_us;
        *k = stream;
    }
}

/* The earliest deadline of a stream that is on (UINT64_MAX: all off) and that stream, the one
 * node_telemetry's pick would choose among the streams due then; field by field, not through
 * stream_at(): it runs in every tick that sends telemetry. */
static void earliest(node_core_t *c)
{
    uint64_t t = UINT64_MAX;
    unsigned k = STREAMS;
    sooner(&t, &k, 0u, c->p.leg_state_ms, c->next_ls_us);
    sooner(&t, &k, 1u, c->p.foot_ms, c->next_foot_us);
    sooner(&t, &k, 2u, c->p.heartbeat_ms, c->next_hb_us);
    sooner(&t, &k, 3u, c->p.diag_ms, c->next_diag_us);
    sooner(&t, &k, 4u, joint_period(c), c->next_joint_us);
    c->next_tm_us = t;
    c->next_tm_k = (uint8_t)k;
}

void node_telemetry_start(node_core_t *c)
{
    /* With the default 1 kHz tick and periods (20, 50, 100, 1000, 50 ms) the streams then
     * never fall due in the same tick, whatever the node id (see node_telemetry for when they
     * do): two offsets differ by 1..4 ticks, less than the greatest common divisor (10 ms) of
     * any two periods. */
    c->next_ls_us = first_due(c, c->p.leg_state_ms, 0u);
    c->next_foot_us = first_due(c, c->p.foot_ms, 1u);
    c->next_hb_us = first_due(c, c->p.heartbeat_ms, 2u);
    c->next_diag_us = first_due(c, c->p.diag_ms, 3u);
    c->next_joint_us = first_due(c, c->p.joint_ms, 4u);
    earliest(c);
}

static void reschedule(uint64_t now, uint64_t *next, uint32_t period_ms)
{
    uint64_t p = (uint64_t)period_ms * 1000u;
    if (*next > now + p) {
        *next = now + p;
    }
}

void node_telemetry_reschedule(node_core_t *c)
{
    reschedule(c->now_us, &c->next_hb_us, c->p.heartbeat_ms);
    reschedule(c->now_us, &c->next_ls_us, c->p.leg_state_ms);
    reschedule(c->now_us, &c->next_foot_us, c->p.foot_ms);
    reschedule(c->now_us, &c->next_diag_us, c->p.diag_ms);
    reschedule(c->now_us, &c->next_joint_us, c->p.joint_ms);
    earliest(c);
}

static bool due(uint64_t now, uint64_t *next, uint32_t period_ms)
{
    if (period_ms == 0u || now < *next) {
        return false;
    }
    uint64_t p = (uint64_t)period_ms * 1000u;
    *next += p;
    if (*next <= now) { /* far behind (a stall): restart the schedule from now */
        *next = now + p;
    }
    return true;
}

static uint8_t ik_status_proto(uint8_t s)
{
    if (s & LEG_IK_INVALID_INPUT) {
        return PROTO_IK_INVALID;
    }
    if (s & LEG_IK_JOINT_LIMIT) {
        return PROTO_IK_JOINT_LIMIT;
    }
    if (s & LEG_IK_SINGULAR) {
        return PROTO_IK_SINGULAR;
    }
    if (s & LEG_IK_CLAMPED_NEAR) {
        return PROTO_IK_CLAMPED_NEAR;
    }
    return (s & LEG_IK_CLAMPED_FAR) ? PROTO_IK_CLAMPED_FAR : PROTO_IK_OK;
}

static bool pack_heartbeat(node_core_t *c, proto_frame_t *f)
{
    proto_heartbeat_t m;
    m.state = (uint8_t)c->st.state;
    m.error_reg = node_error_reg(c->st.error, c->st.state);
    m.rx_ok = (uint16_t)c->st.rx_accepted;
    m.rx_bad = (uint16_t)(c->st.rx_drop[NODE_DROP_UNKNOWN_ID] + c->st.rx_drop[NODE_DROP_LENGTH] +
                          c->st.rx_drop[NODE_DROP_RANGE] + c->st.rx_drop[NODE_DROP_AUTH]);
    m.clock_timeouts = c->clock_timeouts;
    m.seq = c->hb_seq++;
    m.auth = c->auth_mode;
    /* With the link back, this one shows that it was down (decide then lets the bit go). */
    c->down_shown = c->down_shown || (!c->link_down && (c->st.error & NODE_ERR_CAN_DOWN) != 0u);
    return proto_pack_heartbeat((uint8_t)c->cfg.node_id, &m, f) == PROTO_OK;
}

bool node_telemetry_pack_leg_state(uint8_t node_id, proto_leg_state_t *m, proto_frame_t *f)
{
    /* Packed as it is first, as FOOT is (test_fast_paths). */
    proto_status_t st = proto_pack_leg_state(node_id, m, f);
    if (st != PROTO_OK) {
        bool clamped = false;
        for (unsigned j = 0; j < PROTO_JOINTS; j++) {
            m->joint[j] = lm_clamp(m->joint[j], -3.1416f, 3.1416f, &clamped);
        }
        st = proto_pack_leg_state(node_id, m, f);
    }
    return st == PROTO_OK;
}

static bool pack_leg_state(const node_core_t *c, bool outputs_on, proto_frame_t *f)
{
    proto_leg_state_t m;
    const float *q = node_leg_q(&c->leg);
    for (unsigned j = 0; j < PROTO_JOINTS; j++) {
        m.joint[j] = q[j];
    }
    uint8_t ik = node_leg_ik_status(&c->leg);
    m.state = (uint8_t)c->st.state;
    m.stage = (uint8_t)node_leg_timing(&c->leg)->stage;
    m.ik_status = ik_status_proto(ik);
    uint8_t fl = node_leg_clamp_flags(&c->leg);
    fl |= (ik & (LEG_IK_CLAMPED_FAR | LEG_IK_CLAMPED_NEAR)) ? PROTO_LEGF_FOOT_CLAMPED : 0u;
    fl |= (c->st.flags & NODE_FLAG_CLOCK_STALE) ? PROTO_LEGF_CLOCK_STALE : 0u;
    fl |= (c->st.flags & NODE_FLAG_TRANSITION) ? PROTO_LEGF_TRANSITION : 0u;
    fl |= outputs_on ? 0u : PROTO_LEGF_OUTPUTS_OFF;
    fl |= (c->err_latched != 0u) ? PROTO_LEGF_FAULT : 0u;
    m.flags = fl;
    return node_telemetry_pack_leg_state((uint8_t)c->cfg.node_id, &m, f);
}

bool node_telemetry_pack_foot(uint8_t node_id, proto_foot_t *m, proto_frame_t *f)
{
    /* Packed as it is first: the pack refuses what the clamp would change, and takes the rest
     * as the clamped values would be taken (test_fast_paths). */
    proto_status_t st = proto_pack_foot(node_id, m, f);
    if (st != PROTO_OK) {
        bool clamped = false;
        m->x = lm_clamp(m->x, -3.2768f, 3.2767f, &clamped);
        m->y = lm_clamp(m->y, -3.2768f, 3.2767f, &clamped);
        m->z = lm_clamp(m->z, -3.2768f, 3.2767f, &clamped);
        st = proto_pack_foot(node_id, m, f);
    }
    return st == PROTO_OK;
}

static bool pack_foot(const node_core_t *c, proto_frame_t *f)
{
    proto_foot_t m;
    const float *foot = node_leg_foot(&c->leg);
    m.x = foot[0] - c->p.hip_x;
    m.y = foot[1] - c->p.hip_y;
    m.z = foot[2] - c->p.hip_z;
    m.stage = (uint8_t)node_leg_timing(&c->leg)->stage;
    /* Already in [0, 1) but for a transition's rounding to 1. */
    m.step_phase = lm_wrap01_fast(node_leg_timing(&c->leg)->step_phase);
    return node_telemetry_pack_foot((uint8_t)c->cfg.node_id, &m, f);
}

static bool pack_diag(node_core_t *c, const node_sense_t *in, proto_frame_t *f)
{
    proto_diag_t m;
    m.can_state = (uint8_t)in->can;
    m.tec = in->can_cnt.tec;
    m.rec = in->can_cnt.rec;
    m.bus_offs = c->bus_offs;
    m.link_downs = c->link_downs;
    m.tx_dropped = (uint16_t)c->st.tx_dropped;
    m.seq = c->diag_seq++;
    return proto_pack_diag((uint8_t)c->cfg.node_id, &m, f) == PROTO_OK;
}

void node_telemetry_joint_sample(node_core_t *c, const node_sense_t *in)
{
    unsigned valid = 0u, fault = 0u;
    float err = 0.0f;
    for (unsigned j = 0; j < HAL_JOINTS; j++) {
        bool ok = in->fb_valid && (in->fb.flags[j] & HAL_JOINT_FB_VALID) != 0u &&
                  lm_is_finite(in->fb.position[j]);
        c->fb_pos[j] = ok ? in->fb.position[j] : 0.0f;
        valid |= ok ? 1u << j : 0u;
        fault |= in->fb_valid && (in->fb.flags[j] & HAL_JOINT_FB_FAULT) != 0u ? 1u << j : 0u;
        float d = c->fb_pos[j] - c->st.joint_cmd[j];
        d = d < 0.0f ? -d : d;
        err = ok && in->outputs_on && d > err ? d : err;
    }
    c->fb_valid = (uint8_t)valid;
    c->fb_fault = (uint8_t)fault;
    c->fb_err = err;
    c->fb_lagging = err > c->p.track_err_max;
}

static bool pack_joint(const node_core_t *c, proto_frame_t *f)
{
    proto_joint_t m;
    bool ok = true;
    for (unsigned j = 0; j < PROTO_JOINTS; j++) {
        m.joint[j] = lm_clamp(c->fb_pos[j], -3.1416f, 3.1416f, &ok);
    }
    m.valid = c->fb_valid;
    m.fault = c->fb_fault;
    m.lagging = c->fb_lagging ? 1u : 0u;
    /* saturates: track_err_max is at most 0.5 rad, so a saturated value is always lagging */
    m.track_err = lm_clamp(c->fb_err, 0.0f, 0.51f, &ok);
    return proto_pack_joint((uint8_t)c->cfg.node_id, &m, f) == PROTO_OK;
}

/* A frame sent costs about 300 instructions on a Cortex-M4 (pack and send), a fifth of a
 * walking tick: no tick packs more than one periodic frame, and none in a tick that already
 * packed an event frame (EMCY, PARAM_RESP). When several streams are due, the one with the earliest
 * deadline goes (ties: LEG_STATE, FOOT, HEARTBEAT) and the others wait a tick; their deadlines stay
 * on their own grid, so the configured rates are kept. */
void node_telemetry(node_core_t *c, const node_sense_t *in, bool outputs_on, node_actions_t *out)
{
    if (c->tick_tx != 0u || (c->now_us < c->next_tm_us && !c->diag_now)) {
        return;
    }
    proto_frame_t f;
    if (c->diag_now) {
        if (in->can >= HAL_CAN_BUS_OFF) {
            return; /* off the bus: it goes when the controller is back */
        }
        c->diag_now = false;
        c->next_diag_us = c->now_us + (uint64_t)c->p.diag_ms * 1000u; /* the grid restarts */
        earliest(c);
        if (pack_diag(c, in, &f)) {
            node_send(c, out, &f, NODE_TAG_DIAG);
        }
        return;
    }
    /* The earliest deadline of all is due (now >= next_tm_us): its stream is the one with the
     * earliest deadline among the due ones, first in order on a tie, which earliest() keeps.
     * Only a deadline at UINT64_MAX itself is left to the search (tests/target/
     * test_fast_paths). */
    unsigned pick = c->next_tm_k;
    if (pick == STREAMS) {
        for (unsigned k = 0; k < STREAMS; k++) {
            uint32_t per;
            uint32_t per_pick;
            const uint64_t *nk = stream_at(c, k, &per);
            const uint64_t *np = stream_at(c, pick, &per_pick);
            if (per != 0u && c->now_us >= *nk && (np == NULL || *nk < *np)) {
                pick = k;
            }
        }
    }
    uint32_t period_ms;
    uint64_t *next_us = stream_at(c, pick, &period_ms);
    bool go = next_us != NULL && due(c->now_us, next_us, period_ms);
    earliest(c);
    if (!go) {
        return;
    }
    bool ok;
    uint8_t tag = NODE_TAG_PLAIN;
    switch (pick) {
    case 0u:
        ok = pack_leg_state(c, outputs_on, &f);
        break;
    case 1u:
        ok = pack_foot(c, &f);
        break;
    case 2u:
        ok = pack_heartbeat(c, &f);
        break;
    case 3u:
        ok = pack_diag(c, in, &f);
        tag = NODE_TAG_DIAG;
        break;
    default:
        ok = pack_joint(c, &f);
        break;
    }
    if (ok) {
        node_send(c, out, &f, tag);
    }
}
