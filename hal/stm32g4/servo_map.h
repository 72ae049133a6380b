/* Joint angle to hobby-servo pulse width, the calibration coming from parameters. Pure, so
 * the host tests it. */
#ifndef SERVO_MAP_H
#define SERVO_MAP_H

#include <stdbool.h>
#include <stdint.h>

/* Pulse widths the port accepts at all (servos are specified for about 500..2500 us). */
#define SERVO_PULSE_MIN_US 500u
#define SERVO_PULSE_MAX_US 2500u

/* One joint: the pulse at each end of its angle range (min_us > max_us reverses the servo). */
typedef struct servo_cal {
    float min_rad;   /* joint angle that gets min_us */
    float max_rad;   /* joint angle that gets max_us; > min_rad */
    uint16_t min_us; /* SERVO_PULSE_MIN_US .. SERVO_PULSE_MAX_US */
    uint16_t max_us; /* same range, != min_us */
} servo_cal_t;

/* The default calibration: -90..+90 degrees over 1000..2000 us. */
servo_cal_t servo_cal_default(void);

/* True when cal can be applied (finite, ordered angles; pulses in range and distinct). */
bool servo_cal_valid(const servo_cal_t *cal);

/* Pulse width in microseconds for joint angle rad. An angle outside the calibrated range,
 * or NaN, is limited to the nearest end (NaN: the middle) and *clamped is set; an invalid
 * cal gives the middle of the accepted range, flagged too. */
uint16_t servo_pulse_us(const servo_cal_t *cal, float rad, bool *clamped);

#endif
