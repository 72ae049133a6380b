/* Foot trajectories in the body frame (x forward, y left, z up), one small state per leg.
 *
 * Support: the foot moves against the commanded body motion, each foot with its own position
 * (p' = -v - w x p), integrated exactly for a command held constant over a tick, so a support
 * foot does not slip on the ground. Transfer: a cubic path in the body frame whose ground
 * velocity is zero at lift-off and touch-down (so the vertical velocity is zero there too), a
 * step-height bump, and a landing point chosen so that the next support stroke is centred on
 * the neutral foothold. The body height command is rate limited so feet never jump; the ground
 * is at z = -height at all times, and a transfer's height is measured from it, so a foot in the
 * air during a height change lands on the ground as it is then, at rest relative to it. A
 * touch-down puts the foot on the landing point the transfer aimed at, carried by the ground
 * for the time it has been down (from the transfer's remainder when the support has no steps,
 * duty 1, whose progress measures nothing), so the foot does not jump there. A
 * transfer entered late (start-up or a clock jump into its middle) is not rushed: the foot
 * stays down, moving with the ground, until the next support begins. */
#ifndef TRAJ_H
#define TRAJ_H

#include <stdbool.h>
#include <stdint.h>

#include "gait.h"

typedef enum {
    TRAJ_OK = 0,
    TRAJ_ERR_NULL,    /* a required pointer was NULL */
    TRAJ_ERR_CONFIG,  /* non-finite or out-of-range configuration */
    TRAJ_ERR_COMMAND, /* non-finite or out-of-range command: the previous command is kept */
    TRAJ_ERR_TIMING   /* non-finite timing, dt < 0 or > 1 s, or step_s <= 0: foot held */
} traj_status_t;

/* Stances of lecture slide 16: they differ only in neutral foothold and body height. */
typedef enum {
    TRAJ_STANCE_PALMATE = 0,  /* flat-footed, foot under the hip, knee well bent */
    TRAJ_STANCE_DIGITATE = 1, /* on the toes, foot under the hip, leg nearly straight */
    TRAJ_STANCE_SPRAWLING = 2 /* foot far out to the side, body low (insects, reptiles) */
} traj_stance_t;

/* Commanded body motion (MOTION frame), body frame. */
typedef struct {
    float vx, vy;      /* m/s, |v| <= 10 */
    float yaw_rate;    /* rad/s about body z, |w| <= 10 */
    float body_height; /* m, height of the body origin above the ground, (0, 10] */
    float step_height; /* m, peak foot lift in transfer, [0, 10] */
} traj_cmd_t;

typedef struct {
    float neutral[2];      /* neutral foothold x, y in the body frame, m */
    float height_rate_max; /* m/s, body height change limit (> 0); e.g. 0.1 */
} traj_leg_config_t;

/* Per-leg state: about 70 bytes. */
typedef struct {
    float foot[3];     /* current foot target, body frame */
    float lift[3];     /* foot at lift-off (start of the current transfer) */
    float lift_vel[2]; /* body-frame foot velocity at lift-off, m/s */
    float land[2];     /* landing point the transfer aimed at in its last tick */
    float land_vel[2]; /* the ground's velocity there, that tick */
    /* What land and land_vel were computed from (with cmd): a transfer tick on the same bits
     * takes them as they are. land_valid false: the command changed since, or none yet. */
    uint32_t land_support_bits;
    uint32_t land_neutral_bits[2];
    bool land_valid;
    float land_left_s;  /* transfer time still to go after its last tick, s */
    float step_height;  /* latched at lift-off */
    float height;       /* rate-limited body height in use */
    bool hold;          /* this transfer was entered late (a clock jump): the foot stays down */
    traj_cmd_t cmd;     /* last valid command */
    gait_stage_t stage; /* stage of the previous update */
    bool started;
} traj_leg_t;

/* Neutral foothold (x, y) and body height for a stance, from the hip position in the body
 * frame, the side the leg is on (+1 left, -1 right) and the leg length (thigh + calf). Fails
 * on NULL, non-finite input or leg_length <= 0. */
traj_status_t traj_stance_neutral(traj_stance_t stance, const float hip[3], float side,
                                  float leg_length, float neutral_out[2], float *height_out);

/* Puts the foot at the neutral foothold at ground level (z = -cmd->body_height), in support.
 * Fails on NULL, a bad config or a bad command (state then zeroed and not started). */
traj_status_t traj_leg_init(traj_leg_t *st, const traj_leg_config_t *cfg, const traj_cmd_t *cmd);

/* Checks a command against the ranges above. */
traj_status_t traj_cmd_check(const traj_cmd_t *cmd);

/* Advances the leg by dt_s seconds to the stage/progress in *tm and writes the foot target
 * (body frame, m) to foot_out. period_s is the gait period (seconds per gait cycle), so a step
 * lasts tm->step_cycles * period_s. A bad command is refused (previous one kept, status
 * TRAJ_ERR_COMMAND, the foot still advances); bad timing holds the foot (TRAJ_ERR_TIMING).
 * foot_out is always written with a finite position. */
traj_status_t traj_update(traj_leg_t *st, const traj_leg_config_t *cfg, const gait_timing_t *tm,
                          const traj_cmd_t *cmd, float period_s, float dt_s, float foot_out[3]);

/* traj_update's check of a configuration: TRAJ_ERR_NULL, TRAJ_ERR_CONFIG or TRAJ_OK. */
traj_status_t traj_check_config(const traj_leg_config_t *cfg);

/* traj_update's check of a timing, period and dt: TRAJ_ERR_NULL, TRAJ_ERR_TIMING or TRAJ_OK.
 * Whatever gait_leg_timing writes passes it with a period in (0, FLT_MAX] and dt in [0, 1]. */
traj_status_t traj_check_timing(const gait_timing_t *tm, float period_s, float dt_s);

/* traj_update for a caller that holds st, cfg, tm, cmd and foot_out non-NULL, has seen cfg
 * pass traj_check_config and passes what passes traj_check_timing (the node's leg between
 * transitions): the same state, foot and status, bit for bit, without checking them again
 * (tests/target/test_fast_paths). Undefined for input that breaks those promises. */
traj_status_t traj_step(traj_leg_t *st, const traj_leg_config_t *cfg, const gait_timing_t *tm,
                        const traj_cmd_t *cmd, float period_s, float dt_s, float foot_out[3]);

/* Moves a ground point p (body frame, x y) by the body motion of cmd over dt_s: the exact
 * solution of p' = -v - w x p for a constant command. Used by the support stage and tests. */
void traj_ground_flow(const traj_cmd_t *cmd, float dt_s, const float p[2], float out[2]);

/* Landing point of the next support stroke: the neutral foothold moved back by half the
 * support duration support_s, so the stroke is centred on it. */
void traj_landing_point(const traj_leg_config_t *cfg, const traj_cmd_t *cmd, float support_s,
                        float out[2]);

/* Upper bound of the foot speed (m/s) that traj_update() produces in a transfer lasting
 * transfer_s whose horizontal path is at most `distance` long and whose ends move at most at
 * end_speed (m/s), with step height h. Tests and the node's self-check use it. */
float traj_transfer_speed_bound(float distance, float end_speed, float h, float transfer_s);

#endif
