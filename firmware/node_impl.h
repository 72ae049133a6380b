/* Private layout of node_t: included by node.h only so that ports can allocate a node
 * statically. Nothing outside firmware/node*.c may touch these fields; use node_get_status. */
#ifndef NODE_IMPL_H
#define NODE_IMPL_H

#include <stdbool.h>
#include <stdint.h>

#include "gait.h"
#include "gait_transition.h"
#include "gclock.h"
#include "hal.h"
#include "leg_ik.h"
#include "legproto.h"
#include "param.h"
#include "traj.h"

/* How the foot target is produced. */
typedef enum node_leg_mode {
    NODE_LEG_IDLE = 0,     /* outputs held where they are */
    NODE_LEG_APPROACH = 1, /* straight line to the neutral stance at neutral_speed */
    NODE_LEG_GAIT = 2      /* gait timing (steady or transition) and the trajectory */
} node_leg_mode_t;

/* The leg: gait following, transitions, trajectory, IK and the rate-limited output. */
typedef struct node_leg {
    node_leg_mode_t mode;
    leg_geom_t geom;
    traj_leg_config_t traj_cfg;
    traj_leg_t traj;
    traj_cmd_t cmd; /* command in use (MOTION, or zero motion on the ladder) */
    gait_t cur;     /* gait followed, triggers in the leg clock frame */
    uint8_t cur_id; /* its id */
    float cur_off;  /* offset it was built with */
    bool in_transition;
    gait_transition_leg_t plan;
    uint8_t plan_id; /* target gait of the plan */
    float plan_off;  /* offset of the plan's target */
    /* The plan's target as plan() built it, taken over when the transition ends instead of a
     * second lookup; not valid after a parameter change (node.c: apply_params). */
    gait_t plan_gait;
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
} node_leg_t;

struct node {
    hal_t hal;
    node_config_t cfg;
    bool valid; /* node_init succeeded */
    hal_rx_ring_t rx;
    atomic_int can_state; /* last state reported by the port (any context) */
    param_values_t p;
    gclock_t clk;
    node_leg_t leg;
    proto_motion_t motion;
    traj_cmd_t ramp; /* MOTION after the acceleration limit: what the trajectory gets */
    bool have_motion;
    uint64_t now_us;
    uint64_t last_tick_us;
    bool ticked;
    bool boot_pending;    /* INIT: load the store and go to PREOP at the next tick */
    uint8_t boot_load;    /* param_load_t of the last boot */
    uint16_t err_sent;    /* error bits already reported by EMCY */
    uint16_t err_latched; /* bits that stay until CLEAR_FAULT */
    uint8_t clock_gait;   /* gait id of the last accepted GAIT_CLOCK */
    uint8_t clock_mode;
    uint32_t clock_good_run; /* consecutive accepted samples (SAFE recovery) */
    uint8_t clock_timeouts;
    uint64_t next_hb_us, next_ls_us, next_foot_us;
    uint64_t next_recover_us; /* earliest next bus-off recovery request */
    bool leg_jumped;          /* the tracker re-set its phase: the leg plans a transition */
    bool outputs_written;     /* joint_write was called in the previous tick */
    uint8_t hb_seq;
    uint8_t tick_tx;  /* frames packed in the current tick (telemetry takes at most one) */
    uint8_t gait_ok;  /* last GAIT_CLOCK gait id this robot can walk (0xFF: none checked) */
    bool cal_pending; /* the servo calibration parameters have not reached the port yet */
    float tick_phase; /* tracked gait phase at now_us, computed once per tick */
    node_status_t st;
};

#endif
