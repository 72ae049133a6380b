/* The services of the decide stage, one file each (as CANopenNode has one per object):
 * node_states.c (the state machine's transition table and the commands), node_params.c (the
 * parameter service), node_emcy.c (error register and EMCY), node_telemetry.c (the telemetry
 * schedule) and node_ladder.c (gait clock samples and the timeout ladder). Every function
 * here is pure: it changes the core state and appends actions, nothing else. Private to
 * firmware/node*.c and the tests. */
#ifndef NODE_SVC_H
#define NODE_SVC_H

#include <stdbool.h>
#include <stdint.h>

#include "node_core.h"

/* Bits that stay set until CLEAR_FAULT or RESET (the others follow their condition). */
#define NODE_ERR_LATCHING                                                                          \
    (NODE_ERR_STORE_CORRUPT | NODE_ERR_STORE_IO | NODE_ERR_JOINT | NODE_ERR_RX_OVERFLOW |          \
     NODE_ERR_CONFIG)
/* Latched bits that put the node into FAULT. */
#define NODE_ERR_FAULTING (NODE_ERR_STORE_CORRUPT | NODE_ERR_JOINT | NODE_ERR_CONFIG)

/* ---- node_decide.c: shared helpers ---- */

/* Appends a frame to this tick's actions (act sends it); counted as refused when the list is
 * full. */
void node_send(node_core_t *c, node_actions_t *out, const proto_frame_t *f, uint8_t tag);

/* Counts a frame dropped by decide (a valid frame the state or the robot cannot use). */
void node_drop(node_core_t *c, node_rx_drop_t why);

/* Sets c->cmd, the command the trajectory gets: the last MOTION, or the defaults from the
 * parameters (call after either changes). */
void node_command_update(node_core_t *c);

/* ---- node_states.c: the state machine ---- */

/* What the transition table reacts to. */
typedef enum node_sm_event {
    NODE_SM_BOOTED = 0,      /* the first tick after node_init or RESET */
    NODE_SM_START = 1,       /* NODE_CMD START */
    NODE_SM_STOP = 2,        /* NODE_CMD STOP */
    NODE_SM_RESET = 3,       /* NODE_CMD RESET */
    NODE_SM_CLEAR_FAULT = 4, /* NODE_CMD CLEAR_FAULT */
    NODE_SM_ESTOP = 5,       /* an ESTOP frame */
    NODE_SM_FAULT = 6,       /* a faulting error is latched */
    NODE_SM_CLOCK_LOST = 7,  /* the ladder reached its last stage */
    NODE_SM_CLOCK_BACK = 8,  /* clock_recover good samples in a row, the foot at neutral */
    NODE_SM_LEG_WALKS = 9,   /* the leg follows a gait other than stand, or is in transition */
    NODE_SM_LEG_STANDS = 10, /* the leg follows stand, no transition */
    NODE_SM_EVENTS = 11
} node_sm_event_t;

/* A condition a row needs besides its from-state (evaluated on the core). */
typedef enum node_sm_guard {
    NODE_SM_ALWAYS = 0,
    NODE_SM_READY = 1,  /* clock fresh (age <= clock_stale_ms) and the neutral stance reachable */
    NODE_SM_LATCHED = 2 /* some error bit is latched */
} node_sm_guard_t;

/* What a row does to the leg. */
typedef enum node_sm_leg {
    NODE_SM_LEG_KEEP = 0,     /* nothing */
    NODE_SM_LEG_SEED = 1,     /* seed the output from the drives (or the last command), then
                                 straight to the neutral stance: enabling never jumps */
    NODE_SM_LEG_APPROACH = 2, /* straight from where the foot is to the neutral stance */
    NODE_SM_LEG_GAIT = 3,     /* start following the gait from stand */
    NODE_SM_LEG_HOLD = 4,     /* hold the output where it is */
    NODE_SM_LEG_FORGET = 5    /* hold, and forget the position (drives off) */
} node_sm_leg_t;

/* What else a row does. */
typedef enum node_sm_fx {
    NODE_SM_FX_NONE = 0,
    NODE_SM_FX_CLEAR = 1, /* the latched error bits are cleared */
    NODE_SM_FX_REBOOT = 2 /* latched bits cleared; parameters, tracker and leg set up again
                             from the store at the next tick (INIT then leaves for PREOP) */
} node_sm_fx_t;

/* Outputs of a row, besides node_out_t's KEEP/ON/OFF: as they are (on stays on, no enable,
 * a disable in progress goes on). */
#define NODE_OUT_HOLD 3u

#define NODE_SM_SAME 0xFFu /* row target: the state does not change */

/* One row of the transition table. */
typedef struct node_sm_row {
    uint8_t event;   /* node_sm_event_t */
    uint8_t from;    /* bit (1 << node_state_t) for each state the row applies in */
    uint8_t guard;   /* node_sm_guard_t */
    uint8_t to;      /* node_state_t, or NODE_SM_SAME */
    uint8_t outputs; /* node_out_t or NODE_OUT_HOLD */
    uint8_t leg;     /* node_sm_leg_t */
    uint8_t fx;      /* node_sm_fx_t */
} node_sm_row_t;

/* The transition table: number of rows and row i (NULL past the end). */
size_t node_sm_row_count(void);
const node_sm_row_t *node_sm_row_at(size_t i);

/* Fires ev: the first row for ev whose from-state and guard hold is applied (state, outputs,
 * leg with cmd, or the current command when cmd is NULL; recorded in out->trans). Returns
 * false, changing nothing, when no row applies. */
bool node_sm_fire(node_core_t *c, node_sm_event_t ev, const traj_cmd_t *cmd, const node_sense_t *in,
                  node_actions_t *out);

/* True when the outputs are, or may be, enabled (wanted, or act not sure they are off). */
bool node_outputs_maybe_on(const node_core_t *c, const node_sense_t *in);

/* An ESTOP frame or a NODE_CMD event: fires its row, or counts WRONG_STATE / RANGE. */
void node_command(node_core_t *c, const node_event_t *e, const node_sense_t *in,
                  node_actions_t *out);

/* ---- node_params.c: the parameter service ---- */

/* One PARAM_REQ: read, write, SAVE, DEFAULTS, answered with a PARAM_RESP (SAVE and calibration
 * writes get their status from act). */
void node_param_request(node_core_t *c, const proto_param_req_t *rq, const node_sense_t *in,
                        node_actions_t *out);

/* What follows any parameter change: tracker tuning, telemetry periods, gait checks, the
 * filter set when it changed, the stance check. */
void node_params_apply(node_core_t *c, node_actions_t *out);

/* Re-runs the stance check (param_check_stance) into stance_ok and config_index. */
void node_params_check_stance(node_core_t *c);

/* The port refused the calibration of the previous tick's writes: the parameters go back to
 * the set before the first of them. */
void node_params_undo_cal(node_core_t *c, node_actions_t *out);

/* ---- node_emcy.c: error register and EMCY ---- */

/* The protocol's error register (PROTO_ERR_*) for the node's error bits in state s. */
uint8_t node_error_reg(uint16_t err, node_state_t s);

/* One EMCY per error bit that changed since last reported (set or cleared). */
void node_emcy(node_core_t *c, node_actions_t *out);

/* The EMCY frames of these bits were refused: they go again next tick. */
void node_emcy_refused(node_core_t *c, uint16_t bits);

/* ---- node_telemetry.c: the telemetry schedule ---- */

/* First deadlines after a boot (staggered by node id, one tick apart per stream). */
void node_telemetry_start(node_core_t *c);

/* Brings deadlines forward when a period was shortened. */
void node_telemetry_reschedule(node_core_t *c);

/* At most one periodic frame (LEG_STATE, FOOT, HEARTBEAT, DIAG, JOINT), none in a tick that
 * packed an event frame; a DIAG due at once (controller state change, a refused one) goes
 * before the others, once the controller is on the bus. outputs_on is what the outputs will
 * be after this tick's actions. */
void node_telemetry(node_core_t *c, const node_sense_t *in, bool outputs_on, node_actions_t *out);

/* Takes this tick's joint feedback for the JOINT frame that is due: the measured angles,
 * which joints were measured or report a drive fault, and the largest tracking error against
 * the command the drives had (the last tick's; 0 while the outputs were off). */
void node_telemetry_joint_sample(node_core_t *c, const node_sense_t *in);

/* FOOT of m into *f, the foot offsets clamped to the field's +-3.2768 m when they are beyond it
 * (a leg cannot reach that far; *m then holds the clamped values). False when it still does
 * not pack (a stage or step phase out of range). */
bool node_telemetry_pack_foot(uint8_t node_id, proto_foot_t *m, proto_frame_t *f);

/* LEG_STATE of m into *f, the joint angles clamped to the field's +-3.1416 rad when they are
 * beyond it (*m then holds the clamped values). False when it still does not pack (a state,
 * stage or IK status out of range). */
bool node_telemetry_pack_leg_state(uint8_t node_id, proto_leg_state_t *m, proto_frame_t *f);

/* ---- node_ladder.c: gait clock samples and the timeout ladder ---- */

/* A GAIT_CLOCK event into the tracker (drops counted). */
void node_clock_sample(node_core_t *c, const node_event_t *e);

/* True while the clock is fresh (age <= clock_stale_ms). Inline: every tick asks. */
static inline bool node_clock_fresh(const node_core_t *c)
{
    return gclock_age_us(&c->clk, c->now_us) <= (uint64_t)c->p.clock_stale_ms * 1000u;
}

/* The ladder at now, age being the clock's (gclock_age_us): its stage, SAFE on its last
 * stage, recovery from SAFE; adjusts cmd on the hold stage and returns the gait the leg
 * follows. */
uint8_t node_ladder(node_core_t *c, uint64_t age, traj_cmd_t *cmd, const node_sense_t *in,
                    node_actions_t *out);

#endif
