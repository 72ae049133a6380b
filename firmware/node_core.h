/* The three stages of a node tick and what passes between them (private to firmware/node*.c,
 * the tests and the fuzzer):
 *
 *   ingest  (node_ingest.c)  sense the port: drain the receive ring into typed events (frames
 *                            checked for shape, addressing and authentication), read
 *                            the controller state, the joint feedback and the ring overflow;
 *   decide  (node_decide.c)  one pure function: the core state, this tick's events and sensed
 *                            inputs, the time and the capped dt -> the next core state and
 *                            the actions of this tick; the state machine is the transition
 *                            table of node_states.c;
 *   act     (node_act.c)     the one place that calls the HAL to change anything: joints,
 *                            calibration, store commit, filters, bus-off recovery, frames,
 *                            watchdog; every result is checked and reported to the next tick.
 *
 * The stages are separate functions so that each can be tested, fuzzed and profiled alone. */
/* node.h first, outside the guard: node.h ends by including this header (through
 * node_impl.h, for node_t's layout), which then finds node.h's types already declared. */
#include "node.h"

#ifndef NODE_CORE_H
#define NODE_CORE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "auth_ctr.h"
#include "auth_rx.h"
#include "gclock.h"
#include "hal.h"
#include "legproto.h"
#include "node_leg.h"
#include "param.h"

#define NODE_EVENTS_MAX HAL_RX_RING_CAPACITY /* one event per received frame at most */
#define NODE_FRAMES_MAX 48u     /* frames one tick may send: <= 32 answers, <= 11 EMCY, 1 */
#define NODE_TRANS_MAX  48u     /* state transitions one tick may record */
#define NODE_IMAGE_MAX  256u    /* bytes: room for the parameter store image */
#define NODE_DT_TICKS   2u      /* dt is capped at this many tick periods (a stalled loop) */
#define NODE_RECOVER_US 100000u /* us between bus-off recovery requests */

/* ---- ingest -> decide ---- */

typedef enum node_event_kind {
    NODE_EV_ESTOP = 0,
    NODE_EV_CLOCK = 1,  /* GAIT_CLOCK, unpacked; the gait not yet checked against the robot */
    NODE_EV_MOTION = 2, /* MOTION, unpacked; the body height not yet checked against the leg */
    NODE_EV_CMD = 3,    /* NODE_CMD for this node or all, unpacked (command not yet checked) */
    NODE_EV_PARAM = 4   /* PARAM_REQ for this node, unpacked */
} node_event_kind_t;

/* One received frame that passed ingest's checks. */
typedef struct node_event {
    uint64_t t_us; /* reception time (port clock) */
    uint8_t kind;  /* node_event_kind_t */
    union {
        proto_gait_clock_t clock;
        proto_motion_t motion;
        proto_node_cmd_t cmd;
        proto_param_req_t param;
    } u;
} node_event_t;

/* Why the calibration is handed to the port (bits; what a refusal means). */
#define NODE_CAL_BOOT     0x01u /* after init or RESET: a refusal latches CONFIG */
#define NODE_CAL_WRITE    0x02u /* calibration writes of this tick: a refusal undoes them all */
#define NODE_CAL_DEFAULTS 0x04u /* DEFAULTS with the outputs off: a refusal latches CONFIG */
#define NODE_CAL_ENABLE   0x08u /* before an enable: a refusal latches CONFIG, outputs stay off */

/* What the previous tick's actions did (act -> the next decide): NODE_FAILED_* bits. */
#define NODE_FAILED_ENABLE   0x01u /* joint_enable(true) refused: the outputs are off */
#define NODE_FAILED_DISABLE  0x02u /* joint_enable(false) refused: they may still be on */
#define NODE_FAILED_WRITE    0x04u /* joint_write refused */
#define NODE_FAILED_CAL      0x08u /* joint_set_cal refused */
#define NODE_FAILED_COMMIT   0x10u /* store_commit or its read-back failed */
#define NODE_FAILED_WATCHDOG 0x20u /* watchdog_start refused */
#define NODE_FAILED_DIAG     0x40u /* a DIAG frame refused: it goes again */

typedef struct node_report {
    uint8_t failed;       /* NODE_FAILED_* */
    uint8_t cal;          /* NODE_CAL_* of a joint_set_cal call (0: none) */
    uint16_t emcy_failed; /* error bits whose EMCY frame the HAL refused */
} node_report_t;

/* Everything else ingest senses in a tick. */
typedef struct node_sense {
    uint32_t rx_frames;                /* frames drained */
    uint32_t drop_kinds;               /* bit k: rx_drop[k] is valid (else read as 0) */
    uint32_t rx_drop[NODE_DROP_KINDS]; /* of them, dropped by ingest, by reason */
    uint32_t rx_overflow;              /* the ring's overflow counter (since init) */
    hal_can_state_t can;               /* the worse of the reported and the polled state */
    hal_can_counters_t can_cnt;        /* the controller's error counters (0 without a port's) */
    uint8_t can_seen;                  /* bit s: the port reported state s since the last tick
                                          (a bus-off that came and went between two ticks) */
    bool fb_none;                      /* the port has no joint_read: no JOINT frames */
    bool fb_valid;                     /* joint_read succeeded */
    hal_joint_feedback_t fb;           /* and what it gave */
    bool outputs_on;                   /* act's knowledge: the drives may be enabled */
    node_report_t report;              /* results of the previous tick's actions */
    uint8_t auth_mode;                 /* proto_auth_mode_t: what the heartbeat says */
    /* Only when the core is about to boot (boot_pending), else not set: */
    const uint8_t *store; /* the store image (NULL: none read) */
    size_t store_len;     /* its length */
    bool store_failed;    /* store_read failed */
} node_sense_t;

/* ---- decide -> act ---- */

/* Output stage request. */
typedef enum node_out { NODE_OUT_KEEP = 0, NODE_OUT_ON = 1, NODE_OUT_OFF = 2 } node_out_t;

/* How act treats a frame. */
#define NODE_TAG_PLAIN      0x00u /* send as it is */
#define NODE_TAG_EMCY       0x10u /* | bit number (0..15): EMCY of that error bit */
#define NODE_TAG_AFTER_SAVE 0x20u /* PARAM_RESP of a SAVE: STORE_ERROR when the commit failed */
#define NODE_TAG_AFTER_CAL                                                                         \
    0x40u                         /* PARAM_RESP of a change made after this tick's first           \
                                     calibration write: OUT_OF_RANGE (value 0) when the port       \
                                     refused the calibration, which undoes them all */
#define NODE_TAG_DIAG       0x80u /* DIAG: refused, it goes again in the next tick */
#define NODE_TAG_IS_EMCY(t) (((t)&0xF0u) == NODE_TAG_EMCY)

/* Actions most ticks do not have (node_actions_t.rare). */
#define NODE_ACT_COMMIT   0x01u /* store_commit of the parameter image, then a read-back */
#define NODE_ACT_FILTERS  0x02u /* can_set_filters with the set for (node id, rx_filter) */
#define NODE_ACT_RECOVER  0x04u /* can_recover */
#define NODE_ACT_WATCHDOG 0x08u /* watchdog_start(NODE_WATCHDOG_MS) */

typedef struct node_actions {
    uint8_t outputs;     /* node_out_t */
    uint8_t cal;         /* NODE_CAL_* (0: none): joint_set_cal with the parameters' map */
    uint8_t rare;        /* NODE_ACT_* */
    bool write;          /* joint_write(q) */
    float q[HAL_JOINTS]; /* finite, rate-limited */
    uint8_t n_frames;
    uint8_t n_trans;
    uint8_t tag[NODE_FRAMES_MAX];
    proto_frame_t frame[NODE_FRAMES_MAX];
    uint8_t trans[NODE_TRANS_MAX]; /* rows of the transition table fired, in order */
} node_actions_t;

#define NODE_WATCHDOG_MS 100u

/* ---- the core state (decide's) ---- */

/* Hot, small fields first: on a Cortex-M4 a float load reaches 1020 bytes past its base. */
typedef struct node_core {
    node_config_t cfg;
    node_status_t st;
    uint32_t tick_us; /* the tick period in force (the tick parameter as of the last boot) */
    float dt_cap;     /* NODE_DT_TICKS x tick_us, seconds */
    uint64_t now_us;  /* time of the last tick */
    bool ticked;      /* a tick has run since init (the first one has dt = 0) */
    bool boot_pending;
    bool outputs_wanted;  /* the transition table's outputs column, as last applied */
    bool cal_pending;     /* the calibration parameters have not reached the port yet */
    bool cal_changed;     /* a calibration write in this tick: p_before holds the set before */
    bool stance_ok;       /* param_check_stance passes for the parameters in force */
    bool outputs_written; /* joint_write was requested in the previous tick */
    bool have_motion;
    bool leg_jumped;     /* the tracker re-set its phase: the leg plans a transition */
    uint8_t boot_load;   /* param_load_t of the last boot */
    uint8_t filters_key; /* filter set last requested: 1 + rx_filter, 0 none yet */
    uint8_t clock_gait;  /* gait id of the last accepted GAIT_CLOCK */
    uint8_t clock_mode;
    uint8_t clock_timeouts;
    uint8_t gait_ok; /* last GAIT_CLOCK gait id this robot can walk (0xFF: none checked) */
    uint8_t hb_seq;
    uint8_t auth_mode;       /* proto_auth_mode_t as ingest sensed it (HEARTBEAT, EMCY AUTH) */
    uint8_t tick_tx;         /* frames packed in the current tick (telemetry takes at most one) */
    uint16_t err_latched;    /* bits that stay until CLEAR_FAULT or RESET */
    uint16_t err_live;       /* bits that follow their condition */
    uint16_t err_hold;       /* live bits held until reported (link down, bus-off: watch_can) */
    bool link_down;          /* the controller is stopped (this tick) */
    bool down_shown;         /* a HEARTBEAT carried NODE_ERR_CAN_DOWN with the link back */
    uint16_t err_sent;       /* bits whose state EMCY reported */
    uint16_t config_index;   /* parameter that showed the last CONFIG problem (EMCY detail) */
    uint32_t clock_good_run; /* consecutive accepted samples (SAFE recovery) */
    float tick_phase;        /* tracked gait phase at now_us, computed once per tick */
    proto_motion_t motion;
    traj_cmd_t cmd;  /* the command in force: the last MOTION, or the defaults */
    traj_cmd_t ramp; /* MOTION after the acceleration limit: what the trajectory gets */
    uint64_t next_hb_us, next_ls_us, next_foot_us;
    uint64_t next_tm_us;      /* the earliest of them: no telemetry work before it */
    uint8_t next_tm_k;        /* the stream whose deadline that is (5: none is on) */
    uint64_t next_recover_us; /* earliest next bus-off recovery request */
    gclock_t clk;
    param_values_t p;
    node_leg_t leg;
    param_values_t p_before; /* the parameters before this tick's first calibration write */
    bool cal_pending_before; /* and cal_pending then (the port still has that map) */
    /* DIAG and JOINT (last: the fields above are the hot ones) */
    uint64_t next_diag_us, next_joint_us;
    bool diag_now;      /* a DIAG is due at once (controller state changed, one refused) */
    uint8_t can_prev;   /* controller state of the previous tick (hal_can_state_t) */
    uint8_t bus_offs;   /* DIAG: changes into bus-off since init, saturating */
    uint8_t link_downs; /* DIAG: changes into stopped since init, saturating */
    uint8_t diag_seq;
    uint8_t fb_valid; /* JOINT, measured when it fell due: bit j, joint j measured */
    uint8_t fb_fault; /* bit j: joint j's drive reports a fault */
    bool fb_lagging;  /* the tracking error is above track_err_max */
    bool fb_none;     /* the port has no joint_read (as of the last boot): no JOINT */
    float fb_err;     /* largest |measured - commanded| of the measured joints, rad */
    float fb_pos[HAL_JOINTS];
} node_core_t;

/* The node's side of the authenticated mode (node_auth.c): the verifier ingest feeds, the
 * persistent challenge counter act takes values of, and what the port's store did. */
typedef struct node_auth {
    auth_rx_t rx;
    auth_ctr_t chal;       /* challenge counter (hal_ops_t.counter_load / counter_save) */
    uint8_t mode;          /* proto_auth_mode_t */
    bool loaded;           /* the counter store was read (once, at the first boot) */
    bool chal_ready;       /* and held a value: chal continues from it (a failed read never
                              lets a challenge out, whatever later saves do) */
    uint64_t retry_us;     /* a failed counter save is not tried again before this */
    uint32_t refused_seen; /* refusals already counted as rx_drop[NODE_DROP_AUTH] */
    uint32_t syncs;
    uint32_t challenges;
    uint32_t store_errors;
} node_auth_t;

/* ---- the stages ---- */

/* The boot part of decide (after node_init and after RESET): parameters from defaults and
 * the store image in `in`, tracker, leg, schedules; asks act for the calibration, the filters
 * and the watchdog. State stays INIT (the next tick moves on). */
void node_decide_boot(node_core_t *c, const node_sense_t *in, node_actions_t *out);

/* The decide stage: one tick of the core at now_us (>= the last tick's) with the events in
 * order, the sensed inputs and dt seconds since the last tick (a negative or non-finite dt is
 * taken as 0, more than 1 s as 1 s). Decide caps dt at NODE_DT_TICKS tick periods itself for
 * the output limiter and the command ramps, whatever the caller passes. Writes the next state
 * into *c and this tick's actions into *out. Pure: no HAL, no clock, no globals. */
void node_decide(node_core_t *c, const node_event_t *ev, size_t n_ev, const node_sense_t *in,
                 uint64_t now_us, float dt, node_actions_t *out);

/* Initialises the core for node_init (cfg already checked). */
void node_core_init(node_core_t *c, const node_config_t *cfg, uint64_t now_us);

/* The dt of a tick at now_us (seconds since the last tick, 0 for the first; a time going
 * backwards counts as no time) and, in *now, the tick's time. Marks the core as ticked. */
float node_tick_dt(node_core_t *c, uint64_t now_us, uint64_t *now);

/* Empties an action list (its header: the frame lists are written before they count). */
void node_actions_clear(node_actions_t *out);

/* The ingest stage: drains the ring into ev (at most NODE_EVENTS_MAX; returns how many) and
 * senses the rest into *in; when the core is about to boot, reads the store image into img
 * (NODE_IMAGE_MAX bytes). */
size_t node_ingest(node_t *n, node_event_t *ev, node_sense_t *in, uint8_t *img);

/* The act stage: carries out the actions in a fixed order (calibration, outputs, joint write,
 * store commit, filters, recovery, watchdog start, frames, a due challenge, watchdog kick),
 * checks every result and keeps what happened for the next tick's decide. */
void node_act(node_t *n, const node_actions_t *a);

/* ---- the authenticated mode (node_auth.c; ingest and act use it, decide never does) ---- */

/* Sets up the mode from the configuration (a key: ON; none but required: NO_KEY; else OPEN)
 * and the verifier with the key (expanded; cfg->auth_key is not kept). No failure mode. */
void node_auth_init(node_auth_t *a, const node_config_t *cfg);

/* Ingest, at the first boot: reads the challenge counter store (a node with a key). A port
 * without the store ops, an unreadable store or an invalid reservation: mode NO_STORE. */
void node_auth_load(node_t *n);

/* Refusals the verifier counted since the last call (for rx_drop[NODE_DROP_AUTH]). */
uint32_t node_auth_new_refusals(node_auth_t *a);

/* Act: sends the challenge the verifier wants, if one is due at now, with the next value of
 * the persistent counter (a new reservation saved first when needed: a failed save means
 * mode NO_STORE and a retry after chal_us). */
void node_auth_challenge(node_t *n, uint64_t now);

#endif
