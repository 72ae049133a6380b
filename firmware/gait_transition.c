#include "gait_transition.h"

#include <stddef.h>
#include <string.h>

/* Placeholder bodies: the interface is fixed, the implementation follows. */
gait_status_t gait_transition_plan(const gait_t *a, const gait_t *b, float start_phase,
                                   gait_transition_t *out)
{
    (void)a;
    (void)b;
    (void)start_phase;
    (void)out;
    return GAIT_ERR_MISMATCH;
}

gait_status_t gait_transition_plan_leg(const gait_t *a, const gait_t *b, uint8_t leg,
                                       float start_phase, uint8_t steps, gait_transition_leg_t *out)
{
    (void)a;
    (void)b;
    (void)leg;
    (void)start_phase;
    (void)steps;
    (void)out;
    return GAIT_ERR_MISMATCH;
}

uint8_t gait_transition_steps(const gait_t *a, const gait_t *b)
{
    (void)a;
    (void)b;
    return 0u;
}

uint8_t gait_transition_cycles(uint8_t steps)
{
    return (uint8_t)(steps + 2u);
}

bool gait_transition_leg_timing(const gait_transition_leg_t *leg, float u, gait_timing_t *out)
{
    (void)leg;
    (void)u;
    if (out != NULL) {
        memset(out, 0, sizeof *out);
        out->duty = 1.0f;
        out->step_cycles = 1.0f;
    }
    return true;
}

bool gait_transition_timing(const gait_transition_t *t, uint8_t leg, float u, gait_timing_t *out)
{
    (void)t;
    (void)leg;
    return gait_transition_leg_timing(NULL, u, out);
}
