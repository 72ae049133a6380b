/* The node's leg: turns the tracked gait clock into a foot target (gait timing, transitions,
 * trajectory), solves the IK and rate-limits the joint output. Private to firmware/node*.c. */
#ifndef NODE_LEG_H
#define NODE_LEG_H

#include <stdbool.h>
#include <stdint.h>

#include "node.h"

/* Below this rate (cycles/s) the clock counts as stopped: a swing in progress is finished at
 * the last usable rate instead of freezing in the air. */
#define NODE_LEG_RATE_MIN 0.05f

/* Inputs of one leg step. */
typedef struct node_leg_input {
    float phase;    /* tracked master phase [0, 1) */
    float rate;     /* tracked rate, cycles/s */
    bool jumped;    /* the tracker re-set its phase since the last step */
    uint8_t gait;   /* gait to follow (stand on the ladder's hold stage) */
    traj_cmd_t cmd; /* body motion command */
    float dt;       /* seconds since the last step */
} node_leg_input_t;

/* Sets the geometry, trajectory config and gait from the parameters; mode IDLE. Returns false
 * when they are unusable (geometry check fails or the gait library refuses the leg count). */
bool node_leg_setup(node_leg_t *leg, const param_values_t *p);

/* Takes q (a measured or last commanded position) as the current output. */
void node_leg_seed(node_leg_t *leg, const float q[3]);

/* Starts a straight move of the foot from where it is to the neutral stance. */
void node_leg_approach(node_leg_t *leg, const param_values_t *p, const traj_cmd_t *cmd);

/* Starts following the gait from the neutral stance in stand, the leg clock set to phase. */
void node_leg_start_gait(node_leg_t *leg, const traj_cmd_t *cmd, float phase);

/* Holds the output where it is. */
void node_leg_idle(node_leg_t *leg);

/* Runs one step; returns NODE_FLAG_* bits (RATE_LIMITED, IK_CLAMPED, TRANSITION). Counts a
 * started transition in *transitions. */
uint8_t node_leg_step(node_leg_t *leg, const param_values_t *p, const node_leg_input_t *in,
                      uint32_t *transitions);

/* True when the leg follows the stand gait with no transition (state STANDING, not WALKING). */
bool node_leg_standing(const node_leg_t *leg);

/* The command the trajectory should use: MOTION when valid, else defaults from p. */
void node_leg_default_cmd(const param_values_t *p, traj_cmd_t *cmd);

#endif
