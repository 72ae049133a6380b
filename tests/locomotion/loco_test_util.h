/* Shared helpers of the locomotion tests: a seeded generator and a double-precision
 * reference forward kinematics written independently of the firmware's float one. */
#ifndef LOCO_TEST_UTIL_H
#define LOCO_TEST_UTIL_H

#include <math.h>
#include <stdint.h>

#include "leg_ik.h"

typedef struct {
    uint64_t s;
} loco_rng_t;

/* splitmix64: small, fast, good enough to spread test cases; the same seed gives the same
 * sequence on every platform. */
static inline uint64_t loco_rng_next(loco_rng_t *r)
{
    uint64_t z = (r->s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/* Uniform in [lo, hi). */
static inline double loco_rng_uniform(loco_rng_t *r, double lo, double hi)
{
    double u = (double)(loco_rng_next(r) >> 11) * (1.0 / 9007199254740992.0);
    return lo + (hi - lo) * u;
}

/* Reference FK in double, straight from the chain definition in kinematics.md: translate to
 * the hip, rotate about body x by q0, step sideways by the offset, rotate about the side axis
 * by q1, thigh down, rotate by q2, calf down. */
static inline void loco_ref_fk(const leg_geom_t *g, const float q[3], double out[3])
{
    double q0 = q[0];
    double q1 = q[1];
    double q12 = (double)q[1] + (double)q[2];
    /* In the unrotated leg frame (body axes): x forward, y side, z down is negative. A
     * right-hand rotation about +y by a takes (0, 0, -1) to (-sin a, 0, -cos a). */
    double fx = -g->thigh * sin(q1) - g->calf * sin(q12);
    double fz = -g->thigh * cos(q1) - g->calf * cos(q12);
    double fy = g->abd_offset;
    /* Right-hand rotation about +x by q0: y' = y cos - z sin, z' = y sin + z cos. */
    out[0] = g->hip[0] + fx;
    out[1] = g->hip[1] + fy * cos(q0) - fz * sin(q0);
    out[2] = g->hip[2] + fy * sin(q0) + fz * cos(q0);
}

static inline double loco_dist3(const double a[3], const double b[3])
{
    double dx = a[0] - b[0];
    double dy = a[1] - b[1];
    double dz = a[2] - b[2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}

#endif
