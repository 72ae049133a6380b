/* Gait clock samples into the tracker, and the timeout ladder on the age of the last accepted
 * one (firmware/README.md, "Timeout ladder"). */
#include "node_svc.h"

/* GAIT_CLOCK's gait and LEG_STATE/FOOT's stage are the locomotion core's own values: the
 * node hands them over unchanged, so they must be the protocol's. */
#define SAME(a, b) ((int)(a) == (int)(b))
_Static_assert(SAME(GAIT_ID_COUNT, PROTO_GAIT_COUNT), "gait ids differ from the protocol's");
_Static_assert(SAME(GAIT_STAND, PROTO_GAIT_STAND), "GAIT_STAND differs from the protocol's");
_Static_assert(SAME(GAIT_WALK, PROTO_GAIT_WALK), "GAIT_WALK differs from the protocol's");
_Static_assert(SAME(GAIT_AMBLE, PROTO_GAIT_AMBLE), "GAIT_AMBLE differs from the protocol's");
_Static_assert(SAME(GAIT_TROT, PROTO_GAIT_TROT), "GAIT_TROT differs from the protocol's");
_Static_assert(SAME(GAIT_PACE, PROTO_GAIT_PACE), "GAIT_PACE differs from the protocol's");
_Static_assert(SAME(GAIT_CANTER, PROTO_GAIT_CANTER), "GAIT_CANTER differs from the protocol's");
_Static_assert(SAME(GAIT_TRANSVERSE_GALLOP, PROTO_GAIT_TRANSVERSE_GALLOP),
               "GAIT_TRANSVERSE_GALLOP differs from the protocol's");
_Static_assert(SAME(GAIT_ROTARY_GALLOP, PROTO_GAIT_ROTARY_GALLOP),
               "GAIT_ROTARY_GALLOP differs from the protocol's");
_Static_assert(SAME(GAIT_EQUESTRIAN_GALLOP, PROTO_GAIT_EQUESTRIAN_GALLOP),
               "GAIT_EQUESTRIAN_GALLOP differs from the protocol's");
_Static_assert(SAME(GAIT_FELINE_GALLOP, PROTO_GAIT_FELINE_GALLOP),
               "GAIT_FELINE_GALLOP differs from the protocol's");
_Static_assert(SAME(GAIT_BOUND, PROTO_GAIT_BOUND), "GAIT_BOUND differs from the protocol's");
_Static_assert(SAME(GAIT_HEXAPOD_WAVE, PROTO_GAIT_HEXAPOD_WAVE),
               "GAIT_HEXAPOD_WAVE differs from the protocol's");
_Static_assert(SAME(GAIT_TRIPOD, PROTO_GAIT_TRIPOD), "GAIT_TRIPOD differs from the protocol's");
_Static_assert(SAME(GAIT_OCTOPOD_WAVE, PROTO_GAIT_OCTOPOD_WAVE),
               "GAIT_OCTOPOD_WAVE differs from the protocol's");
_Static_assert(SAME(GAIT_QUADRAPOD, PROTO_GAIT_QUADRAPOD),
               "GAIT_QUADRAPOD differs from the protocol's");
_Static_assert(SAME(GAIT_CATERPILLAR, PROTO_GAIT_CATERPILLAR),
               "GAIT_CATERPILLAR differs from the protocol's");
_Static_assert(SAME(GAIT_CENTIPEDE, PROTO_GAIT_CENTIPEDE),
               "GAIT_CENTIPEDE differs from the protocol's");
_Static_assert(SAME(GAIT_BIPED_WALK, PROTO_GAIT_BIPED_WALK),
               "GAIT_BIPED_WALK differs from the protocol's");
_Static_assert(SAME(GAIT_BIPED_RUN, PROTO_GAIT_BIPED_RUN),
               "GAIT_BIPED_RUN differs from the protocol's");
_Static_assert(SAME(GAIT_STAGE_SUPPORT, PROTO_STAGE_SUPPORT) &&
                   SAME(GAIT_STAGE_TRANSFER, PROTO_STAGE_TRANSFER),
               "stage values differ from the protocol's");

void node_clock_sample(node_core_t *c, const node_event_t *e)
{
    const proto_gait_clock_t *m = &e->u.clock;
    if (m->mode > PROTO_CLOCK_RUN) {
        node_drop(c, NODE_DROP_RANGE);
        return;
    }
    /* A gait this robot cannot walk is refused. The answer depends only on the gait id, leg
     * count and waves, so the last id that passed is remembered (a parameter change forgets
     * it). Only the answer is needed: the gait itself is built when the leg plans the change. */
    if (m->gait != c->gait_ok) {
        if (gait_available((gait_id_t)m->gait, (uint8_t)c->p.leg_count, (int8_t)c->p.waves) !=
            GAIT_OK) {
            node_drop(c, NODE_DROP_RANGE);
            return;
        }
        c->gait_ok = m->gait;
    }
    /* The unpack gave the phase and rate in the tracker's ranges. */
    gclock_result_t r =
        gclock_sample_in_range(&c->clk, m->phase, m->phase_rate, m->seq, m->gait, m->mode, e->t_us);
    switch (r) {
    case GCLOCK_DUPLICATE:
        node_drop(c, NODE_DROP_DUPLICATE);
        return;
    case GCLOCK_STALE:
        node_drop(c, NODE_DROP_STALE);
        return;
    case GCLOCK_INVALID:
        node_drop(c, NODE_DROP_RANGE);
        return;
    case GCLOCK_JUMP:
        c->leg_jumped = true;
        break;
    default:
        break;
    }
    c->clock_gait = m->gait;
    c->clock_mode = m->mode;
    c->clock_good_run++;
    c->st.clock_frames++;
    c->st.last_clock_us = e->t_us;
    c->st.rx_accepted++;
}

static bool operational(node_state_t s)
{
    return s == NODE_STANDING || s == NODE_WALKING;
}

uint8_t node_ladder(node_core_t *c, uint64_t age, traj_cmd_t *cmd, const node_sense_t *in,
                    node_actions_t *out)
{
    uint64_t stale = (uint64_t)c->p.clock_stale_ms * 1000u;
    uint64_t hold = (uint64_t)c->p.clock_hold_ms * 1000u;
    uint64_t safe = (uint64_t)c->p.clock_safe_ms * 1000u;
    if (age > stale) {
        c->clock_good_run = 0;
    }
    uint8_t gait = c->clock_mode == PROTO_CLOCK_RUN ? c->clock_gait : (uint8_t)GAIT_STAND;
    if (c->st.state == NODE_SAFE) {
        c->st.ladder = NODE_LADDER_NEUTRAL;
        if (c->clock_good_run >= c->p.clock_recover && node_leg_at_neutral(&c->leg)) {
            /* Recovery: clock back for clock_recover samples and the foot at neutral. */
            c->st.ladder = NODE_LADDER_TRACKING;
            (void)node_sm_fire(c, NODE_SM_CLOCK_BACK, cmd, in, out);
        }
        return GAIT_STAND;
    }
    if (age <= stale) {
        c->st.ladder = NODE_LADDER_TRACKING;
    } else if (age <= hold) {
        c->st.ladder = NODE_LADDER_DEAD_RECKON;
    } else if (age <= safe) {
        c->st.ladder = NODE_LADDER_HOLD;
    } else {
        c->st.ladder = NODE_LADDER_NEUTRAL;
    }
    if (c->st.ladder >= NODE_LADDER_HOLD) {
        cmd->vx = 0.0f; /* hold support: the feet stay where they are */
        cmd->vy = 0.0f;
        cmd->yaw_rate = 0.0f;
        gait = GAIT_STAND;
    }
    if (c->st.ladder == NODE_LADDER_NEUTRAL && operational(c->st.state)) {
        if (c->clock_timeouts < 255u) {
            c->clock_timeouts++;
        }
        (void)node_sm_fire(c, NODE_SM_CLOCK_LOST, cmd, in, out);
    }
    return gait;
}
