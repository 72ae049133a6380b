#include "traj.h"

#include <stddef.h>
#include <string.h>

/* Placeholder bodies: the interface is fixed, the implementation follows. */
traj_status_t traj_stance_neutral(traj_stance_t stance, const float hip[3], float side,
                                  float leg_length, float neutral_out[2], float *height_out)
{
    (void)stance;
    (void)hip;
    (void)side;
    (void)leg_length;
    (void)neutral_out;
    (void)height_out;
    return TRAJ_ERR_CONFIG;
}

traj_status_t traj_leg_init(traj_leg_t *st, const traj_leg_config_t *cfg, const traj_cmd_t *cmd)
{
    (void)cfg;
    (void)cmd;
    if (st != NULL) {
        memset(st, 0, sizeof *st);
    }
    return TRAJ_ERR_CONFIG;
}

traj_status_t traj_cmd_check(const traj_cmd_t *cmd)
{
    (void)cmd;
    return TRAJ_ERR_COMMAND;
}

traj_status_t traj_update(traj_leg_t *st, const traj_leg_config_t *cfg, const gait_timing_t *tm,
                          const traj_cmd_t *cmd, float period_s, float dt_s, float foot_out[3])
{
    (void)st;
    (void)cfg;
    (void)tm;
    (void)cmd;
    (void)period_s;
    (void)dt_s;
    if (foot_out != NULL) {
        foot_out[0] = 0.0f;
        foot_out[1] = 0.0f;
        foot_out[2] = 0.0f;
    }
    return TRAJ_ERR_CONFIG;
}

void traj_ground_flow(const traj_cmd_t *cmd, float dt_s, const float p[2], float out[2])
{
    (void)cmd;
    (void)dt_s;
    out[0] = p[0];
    out[1] = p[1];
}

void traj_landing_point(const traj_leg_config_t *cfg, const traj_cmd_t *cmd, float support_s,
                        float out[2])
{
    (void)cmd;
    (void)support_s;
    out[0] = cfg->neutral[0];
    out[1] = cfg->neutral[1];
}

float traj_transfer_speed_bound(float distance, float end_speed, float h, float transfer_s)
{
    (void)distance;
    (void)end_speed;
    (void)h;
    (void)transfer_s;
    return 0.0f;
}
