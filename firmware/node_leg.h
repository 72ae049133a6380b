/* The node's leg: the one owner of how the foot target is produced (its mode) and of the leg
 * pipeline, phase -> timing -> foot -> joints: it turns the tracked gait clock into a leg
 * clock, a step timing (steady gait or transition), a foot target (trajectory, or a straight
 * move to the neutral stance), solves the IK and rate-limits the joint output. Callers change
 * the mode only through the functions below and read the leg through the inline accessors.
 * Pure: time and inputs are passed in. */
#ifndef NODE_LEG_H
#define NODE_LEG_H

#include <math.h>
#include <stdbool.h>
#include <stdint.h>

#include "gait.h"
#include "gait_transition.h"
#include "leg_ik.h"
#include "param.h"
#include "traj.h"

/* Below this rate (cycles/s) the clock counts as stopped: a swing in progress is finished at
 * the last usable rate instead of freezing in the air. */
#define NODE_LEG_RATE_MIN 0.05f

/* What node_leg_step did (the same bits as NODE_FLAG_* of node.h; node_decide.c ties them). */
#define NODE_LEG_RATE_LIMITED 0x01u /* a joint step was limited by joint_rate_max * dt */
#define NODE_LEG_IK_CLAMPED   0x02u /* the IK did not reach its goal exactly */
#define NODE_LEG_TRANSITION   0x08u /* a gait or phase transition is in progress */

/* How the foot target is produced. */
typedef enum node_leg_mode {
    NODE_LEG_IDLE = 0,     /* outputs held where they are */
    NODE_LEG_APPROACH = 1, /* straight line to the neutral stance at neutral_speed */
    NODE_LEG_GAIT = 2      /* gait timing (steady or transition) and the trajectory */
} node_leg_mode_t;

/* The leg's state. Private to node_leg.c: read it through the accessors below. */
typedef struct node_leg {
    node_leg_mode_t mode;
    leg_geom_t geom;  /* written only by node_leg_setup */
    bool geom_sealed; /* node_leg_setup sealed geom: solved without the fingerprint check */
    traj_leg_config_t traj_cfg;
    bool traj_cfg_ok; /* traj_cfg passed traj_check_config in node_leg_setup */
    traj_leg_t traj;
    traj_cmd_t cmd; /* command of an approach (its body height follows the input's) */
    /* Two gaits: gait[cur_slot] is the one followed (triggers in the leg clock frame); a plan
     * builds its target in the other one, which becomes the followed one when the plan ends
     * (a slot swap, not a copy of the 32-leg table, in the tick that ends a transition). */
    gait_t gait[2];
    uint8_t cur_slot;
    uint8_t cur_id; /* its id */
    float cur_off;  /* offset it was built with */
    bool in_transition;
    gait_transition_leg_t plan;
    bool plan_steps_due; /* the plan's K is set in the transition's second tick */
    uint8_t plan_id;     /* target gait of the plan */
    float plan_off;      /* offset of the plan's target */
    /* gait[1 - cur_slot] holds the plan's target as plan() built it, taken over when the
     * transition ends instead of a second lookup; forgotten by node_leg_params_changed. */
    bool plan_gait_valid;
    float plan_u;    /* gait cycles since the plan started */
    float clock;     /* leg clock phase [0, 1): continuous */
    float off;       /* master phase - leg clock */
    float rate_hold; /* last usable rate, to finish a swing when the clock stops */
    gait_timing_t timing;
    float foot[3];   /* foot target, body frame */
    float q_goal[3]; /* IK solution */
    float q_cmd[3];  /* rate-limited output */
    bool q_valid;    /* q_cmd holds a real position */
    bool neutral_reached;
    uint8_t ik_status;   /* leg_ik_status_t of the last solve */
    uint8_t clamp_flags; /* PROTO_LEGF_CLAMP_J* of the last solve */
    /* What each gait slot's legs from tail_from on hold: trigger 0 and the duty tail_duty (the
     * last gait_build into it, or the clear of node_leg_setup), so that the next build into it
     * with the same tail duty need not write them again (gait_build_over). */
    uint8_t tail_from[2];
    float tail_duty[2];
} node_leg_t;

/* Inputs of one leg step. */
typedef struct node_leg_input {
    float phase;           /* tracked master phase [0, 1) */
    float rate;            /* tracked rate, cycles/s */
    bool jumped;           /* the tracker re-set its phase since the last step */
    uint8_t gait;          /* gait to follow (stand on the ladder's hold stage) */
    const traj_cmd_t *cmd; /* body motion command */
    float dt;              /* seconds since the last step: the leg clock, the trajectory and the
                              approach follow the time that passed */
    float dt_out;          /* seconds the output limiter moves the joints for: dt capped by the
                              caller (a stalled loop must not make a joint jump) */
} node_leg_input_t;

/* Sets the geometry, trajectory config and gait from the parameters; mode IDLE, no valid
 * output. Returns false when they are unusable (geometry check fails or the gait library
 * refuses the leg count). */
bool node_leg_setup(node_leg_t *leg, const param_values_t *p);

/* node_leg_setup for changed parameters, keeping the current output (so the joints do not
 * move). Returns false as node_leg_setup. */
bool node_leg_reconfigure(node_leg_t *leg, const param_values_t *p);

/* Takes q (a measured or last commanded position) as the current output. */
void node_leg_seed(node_leg_t *leg, const float q[3]);

/* Starts a straight move of the foot from where it is to the neutral stance. */
void node_leg_approach(node_leg_t *leg, const traj_cmd_t *cmd);

/* Starts following the gait from the neutral stance in stand, the leg clock set to phase. */
void node_leg_start_gait(node_leg_t *leg, const traj_cmd_t *cmd, float phase);

/* Holds the output where it is; with forget, the output is no longer a known position (the
 * drives are off: it is seeded again before they are enabled). */
void node_leg_idle(node_leg_t *leg, bool forget);

/* A parameter changed: the transition target built for the current plan is built again when
 * the plan ends (the leg count, waves or duty may differ). */
void node_leg_params_changed(node_leg_t *leg);

/* Runs one step; returns NODE_LEG_* bits. Counts a started transition in *transitions. */
uint8_t node_leg_step(node_leg_t *leg, const param_values_t *p, const node_leg_input_t *in,
                      uint32_t *transitions);

/* True when the leg follows the stand gait with no transition (state STANDING, not WALKING). */
bool node_leg_standing(const node_leg_t *leg);

/* The command the trajectory uses without a MOTION: zero motion, heights from p. */
void node_leg_default_cmd(const param_values_t *p, traj_cmd_t *cmd);

/* x moved towards target by at most step (>= 0), and *limited set when the step was cut (or
 * target - x was not a number: x stays). Inline: the output stage and the command ramps call
 * it for every joint and axis of every tick. */
static inline float node_step_toward(float x, float target, float step, bool *limited)
{
    float d = target - x;
    /* One comparison passes every step that is not cut (|d| <= step holds exactly when none
     * of the three below does; false for a NaN d or step): tests/target/test_fast_paths. */
    if (!(fabsf(d) <= step)) {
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
    }
    return x + d;
}

/* ---- read-only views ---- */

static inline node_leg_mode_t node_leg_mode(const node_leg_t *leg)
{
    return leg->mode;
}

/* The foot reached the neutral stance of an approach. */
static inline bool node_leg_at_neutral(const node_leg_t *leg)
{
    return leg->mode == NODE_LEG_APPROACH && leg->neutral_reached;
}

/* The rate-limited joint output, and whether it is a real position. */
static inline const float *node_leg_q(const node_leg_t *leg)
{
    return leg->q_cmd;
}

static inline bool node_leg_q_valid(const node_leg_t *leg)
{
    return leg->q_valid;
}

/* Foot target, body frame (m). */
static inline const float *node_leg_foot(const node_leg_t *leg)
{
    return leg->foot;
}

/* Gait the leg follows, or is heading for during a transition. */
static inline uint8_t node_leg_gait(const node_leg_t *leg)
{
    return leg->in_transition ? leg->plan_id : leg->cur_id;
}

static inline const gait_timing_t *node_leg_timing(const node_leg_t *leg)
{
    return &leg->timing;
}

/* The leg clock [0, 1) (continuous through transitions). */
static inline float node_leg_clock(const node_leg_t *leg)
{
    return leg->clock;
}

/* leg_ik_status_t and PROTO_LEGF_CLAMP_J* of the last solve. */
static inline uint8_t node_leg_ik_status(const node_leg_t *leg)
{
    return leg->ik_status;
}

static inline uint8_t node_leg_clamp_flags(const node_leg_t *leg)
{
    return leg->clamp_flags;
}

#endif
