/* Linear angle -> pulse map for hobby servos. */
#include "servo_map.h"

#include <math.h>
#include <stddef.h>

servo_cal_t servo_cal_default(void)
{
    servo_cal_t c = {-1.5707964f, 1.5707964f, 1000u, 2000u};
    return c;
}

/* True when v is a pulse width the port may emit. */
static bool servo_pulse_ok(uint16_t v)
{
    return v >= SERVO_PULSE_MIN_US && v <= SERVO_PULSE_MAX_US;
}

bool servo_cal_valid(const servo_cal_t *cal)
{
    return cal != NULL && isfinite(cal->min_rad) && isfinite(cal->max_rad) &&
           cal->max_rad > cal->min_rad && servo_pulse_ok(cal->min_us) &&
           servo_pulse_ok(cal->max_us) && cal->min_us != cal->max_us;
}

uint16_t servo_pulse_us(const servo_cal_t *cal, float rad, bool *clamped)
{
    if (!servo_cal_valid(cal)) {
        *clamped = true;
        return (uint16_t)((SERVO_PULSE_MIN_US + SERVO_PULSE_MAX_US) / 2u);
    }
    float t;
    if (isnan(rad)) {
        t = 0.5f;
        *clamped = true;
    } else if (rad < cal->min_rad) {
        t = 0.0f;
        *clamped = true;
    } else if (rad > cal->max_rad) {
        t = 1.0f;
        *clamped = true;
    } else {
        t = (rad - cal->min_rad) / (cal->max_rad - cal->min_rad);
    }
    float lo = (float)cal->min_us;
    float span = (float)cal->max_us - lo;
    float us = lo + t * span + 0.5f;
    return (uint16_t)floorf(us);
}
