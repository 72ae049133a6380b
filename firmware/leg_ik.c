#include "leg_ik.h"

#include <math.h>
#include <stdbool.h>
#include <stddef.h>

#include "legmath.h"

/* The solver works in the lecture's hip space (x side = body y, y up = body z, z forward =
 * body x; see kinematics.md), which is a rotation of the body frame, so lengths carry over. */

#define LEG_PI 3.14159265f

/* Below this distance from the hip Z axis (zero offset) the hip Z angle is undefined. The foot
 * error this causes is at most this distance. */
#define LEG_IK_AXIS_EPS 1e-7f

/* Relative rounding margin of the reach tests: a goal within it of the workspace boundary is
 * treated as on the boundary (moved by at most 1e-6 of its distance, unflagged). */
#define LEG_IK_REACH_TOL 1e-6f

/* Goals farther than this are first scaled down along their ray (keeps squares finite). */
#define LEG_IK_FAR_SCALE 1e15f

/* atan2 for the solver: a polynomial for atan on [0, 1] (odd, degree 17, least-squares fit
 * reweighted towards minimax; 6e-9 rad in exact arithmetic, about 1e-7 rad in float) and the
 * usual octant folding. Several times faster than the C library's atan2f here and on a
 * Cortex-M4F, at an accuracy far inside the 10 um budget (1e-7 rad at 1 m is 0.1 um).
 * Inputs are finite; (0, 0) gives 0. */
static float leg_atan2f(float y, float x)
{
    float ax = fabsf(x);
    float ay = fabsf(y);
    float hi = (ax > ay) ? ax : ay;
    float lo = (ax > ay) ? ay : ax;
    if (!(hi > 0.0f)) {
        return 0.0f;
    }
    float a = lo / hi;
    float t = a * a;
    float p = 2.456723370e-03f;
    p = p * t - 1.440136014e-02f;
    p = p * t + 3.978124319e-02f;
    p = p * t - 7.234861015e-02f;
    p = p * t + 1.049894925e-01f;
    p = p * t - 1.416123065e-01f;
    p = p * t + 1.998590711e-01f;
    p = p * t - 3.333259707e-01f;
    p = p * t + 9.999998864e-01f;
    float r = p * a;
    if (ay > ax) {
        r = 1.57079633f - r;
    }
    if (x < 0.0f) {
        r = 3.14159265f - r;
    }
    return (y < 0.0f) ? -r : r;
}

static bool leg_finite(float x)
{
    return isfinite(x) != 0;
}

void leg_geom_default(leg_geom_t *g)
{
    if (g == NULL) {
        return;
    }
    g->hip[0] = 0.0f;
    g->hip[1] = 0.0f;
    g->hip[2] = 0.0f;
    g->abd_offset = 0.0f;
    g->thigh = 0.2f;
    g->calf = 0.2f;
    g->q_min[0] = -0.8f;
    g->q_max[0] = 0.8f;
    g->q_min[1] = -2.0f;
    g->q_max[1] = 2.0f;
    g->q_min[2] = 0.0f;
    g->q_max[2] = 2.8f;
    g->knee_dir = LEG_KNEE_FORWARD;
}

leg_ik_status_t leg_geom_check(const leg_geom_t *g)
{
    if (g == NULL) {
        return LEG_IK_INVALID_INPUT;
    }
    for (int i = 0; i < 3; i++) {
        if (!leg_finite(g->hip[i]) || fabsf(g->hip[i]) > 100.0f) {
            return LEG_IK_INVALID_INPUT;
        }
        if (!leg_finite(g->q_min[i]) || !leg_finite(g->q_max[i]) || g->q_min[i] > g->q_max[i] ||
            g->q_min[i] < -LEG_PI - 1e-6f || g->q_max[i] > LEG_PI + 1e-6f) {
            return LEG_IK_INVALID_INPUT;
        }
    }
    if (!leg_finite(g->thigh) || !leg_finite(g->calf) || !leg_finite(g->abd_offset) ||
        !(g->thigh > 0.0f) || !(g->calf > 0.0f) || g->thigh > 10.0f || g->calf > 10.0f ||
        fabsf(g->abd_offset) > 10.0f) {
        return LEG_IK_INVALID_INPUT;
    }
    if (g->knee_dir != LEG_KNEE_FORWARD && g->knee_dir != LEG_KNEE_BACKWARD) {
        return LEG_IK_INVALID_INPUT;
    }
    return LEG_IK_OK;
}

/* Clamps q into the limits; true when any joint moved. */
static bool leg_clamp_joints(const leg_geom_t *g, float q[3])
{
    bool clamped = false;
    for (int i = 0; i < 3; i++) {
        q[i] = lm_clamp(q[i], g->q_min[i], g->q_max[i], &clamped);
    }
    return clamped;
}

static bool leg_within_limits(const leg_geom_t *g, const float q[3])
{
    for (int i = 0; i < 3; i++) {
        if (!(q[i] >= g->q_min[i] && q[i] <= g->q_max[i])) {
            return false;
        }
    }
    return true;
}

static leg_ik_status_t leg_safe_pose(const leg_geom_t *g, float q_out[3])
{
    q_out[0] = 0.0f;
    q_out[1] = 0.0f;
    q_out[2] = 0.0f;
    if (leg_geom_check(g) == LEG_IK_OK) {
        (void)leg_clamp_joints(g, q_out);
    }
    return LEG_IK_INVALID_INPUT;
}

/* Steps 3 to 5 for one branch: sigma = -1 puts the foot below the hip X joint in the leg
 * plane (the normal solution), +1 above it (the second solution of the hip Z angle).
 * q2 = squared distance of the foot from the hip Z axis minus the squared offset (>= 0). */
static void leg_solve_branch(const leg_geom_t *g, const float h[3], float q2, float sigma,
                             float q[3])
{
    const float d = g->abd_offset;
    const float lt = g->thigh;
    const float lc = g->calf;
    const float rmax = lt + lc;
    const float rmin = fabsf(lt - lc);
    float vy = sigma * sqrtf(q2);

    /* Step 5: hip Z turns the leg plane's (offset, down) vector onto the goal's (x, y); with
     * zero offset this is the lecture's atan2(gx, -gy). */
    float cross = d * h[1] - vy * h[0];
    float dot = d * h[0] + vy * h[1];
    q[0] = (fabsf(cross) + fabsf(dot) > 0.0f) ? leg_atan2f(cross, dot) : 0.0f;

    /* Step 3: knee from the triangle thigh, calf, hip-goal distance. The half-angle form of the
     * law of cosines, tan(k/2) = a/b with a^2 = rmax^2 - r^2 and b^2 = r^2 - rmin^2, keeps full
     * precision near full extension and full fold, where acos loses it; it also gives sin k
     * and cos k without further trigonometry (a^2 + b^2 = 4 thigh calf). */
    float r = sqrtf(q2 + h[2] * h[2]);
    r = (r > rmax) ? rmax : ((r < rmin) ? rmin : r);
    float a = sqrtf((rmax - r) * (rmax + r));
    float b = sqrtf((r - rmin) * (r + rmin));
    float knee = 2.0f * leg_atan2f(a, b);
    float inv4 = 1.0f / (4.0f * lt * lc);
    float sin_k = 2.0f * a * b * inv4 * (float)g->knee_dir;
    float cos_k = (b * b - a * a) * inv4;
    knee *= (float)g->knee_dir;

    /* Step 4: hip X = angle of the goal in the leg plane (from straight down towards -z')
     * minus the angle between thigh and hip-goal line (the lecture's law of sines), taken as
     * one angle difference: atan2 of the cross and dot products of the two directions. */
    float ux = -vy;
    float uy = -h[2];
    float wx = lt + lc * cos_k;
    float wy = lc * sin_k;
    float cr = uy * wx - ux * wy;
    float dt = ux * wx + uy * wy;
    q[1] = (fabsf(cr) + fabsf(dt) > 0.0f) ? leg_atan2f(cr, dt) : 0.0f;
    q[2] = knee;
}

/* Moves a goal h (hip space) that lies outside the workspace onto the nearest reachable
 * distance along its ray, and returns the flags that says so. */
static leg_ik_status_t leg_reach_clamp(const leg_geom_t *g, float h[3])
{
    leg_ik_status_t st = LEG_IK_OK;
    const float d = g->abd_offset;
    const float rmax = g->thigh + g->calf;
    const float rmin = fabsf(g->thigh - g->calf);
    const float r_far = sqrtf(rmax * rmax + d * d);
    const float r_near = sqrtf(rmin * rmin + d * d);
    float n = sqrtf(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);

    /* Reachable distances along the goal ray: the shell [r_near, r_far] outside the cylinder
     * of radius |d| around the hip Z axis (inside it no leg plane passes through the goal). */
    float t_lo = r_near;
    bool cylinder_binds = false;
    if (n > 0.0f) {
        float rho_u = sqrtf(h[0] * h[0] + h[1] * h[1]) / n;
        if (d != 0.0f) {
            float t_cyl = (rho_u > 0.0f) ? fabsf(d) / rho_u : INFINITY;
            if (t_cyl > t_lo) {
                t_lo = t_cyl;
                cylinder_binds = true;
            }
        }
    } else {
        /* No direction at all: reach straight down. */
        st |= LEG_IK_SINGULAR;
        if (r_near > 0.0f) {
            st |= LEG_IK_CLAMPED_NEAR;
        }
        h[1] = -r_near;
        n = r_near;
    }
    float target = n;
    if (t_lo > r_far) {
        /* The ray misses the workspace (it runs inside the offset cylinder). */
        st |= LEG_IK_SINGULAR;
        target = (n > r_far) ? r_far : ((n < r_near) ? r_near : n);
        st |= (n > r_far) ? LEG_IK_CLAMPED_FAR : ((n < r_near) ? LEG_IK_CLAMPED_NEAR : 0u);
    } else if (n > r_far) {
        target = r_far;
        if (n > r_far * (1.0f + LEG_IK_REACH_TOL)) {
            st |= LEG_IK_CLAMPED_FAR;
        }
    } else if (n < t_lo) {
        target = t_lo;
        if (n < t_lo * (1.0f - LEG_IK_REACH_TOL) - 1e-9f) {
            st |= LEG_IK_CLAMPED_NEAR;
            if (cylinder_binds) {
                st |= LEG_IK_SINGULAR;
            }
        }
    }
    if (target != n && n > 0.0f) {
        float s = target / n;
        h[0] *= s;
        h[1] *= s;
        h[2] *= s;
    }

    return st;
}

leg_ik_status_t leg_ik_solve(const leg_geom_t *g, const float foot_body[3], float q_out[3])
{
    if (q_out == NULL) {
        return LEG_IK_INVALID_INPUT;
    }
    if (foot_body == NULL || leg_geom_check(g) != LEG_IK_OK) {
        return leg_safe_pose(g, q_out);
    }
    float p[3];
    float pmax = 0.0f;
    for (int i = 0; i < 3; i++) {
        if (!leg_finite(foot_body[i])) {
            return leg_safe_pose(g, q_out);
        }
        p[i] = foot_body[i];
        float a = fabsf(p[i]);
        pmax = (a > pmax) ? a : pmax;
    }
    if (pmax > LEG_IK_FAR_SCALE) {
        /* Far beyond any leg: only the direction matters; keep its squares finite. */
        for (int i = 0; i < 3; i++) {
            p[i] = p[i] / pmax * LEG_IK_FAR_SCALE;
        }
    }

    /* Steps 1 and 2: goal relative to the unrotated hip, in hip space. */
    float h[3] = {p[1] - g->hip[1], p[2] - g->hip[2], p[0] - g->hip[0]};

    const float d = g->abd_offset;
    const float rmax = g->thigh + g->calf;
    const float rmin = fabsf(g->thigh - g->calf);
    leg_ik_status_t st = LEG_IK_OK;
    /* Inside the shell and outside the offset cylinder needs no clamping: tested on squares,
     * which spares the common case two square roots and a division. */
    float rxy2 = h[0] * h[0] + h[1] * h[1];
    float n2 = rxy2 + h[2] * h[2];
    if (!(n2 > 0.0f && n2 >= rmin * rmin + d * d && n2 <= rmax * rmax + d * d && rxy2 >= d * d)) {
        st = leg_reach_clamp(g, h);
    }

    float q2 = h[0] * h[0] + h[1] * h[1] - d * d;
    if (q2 < 0.0f) {
        q2 = 0.0f; /* on the cylinder up to rounding, or inside it (flagged above) */
    }
    if (d == 0.0f && q2 < LEG_IK_AXIS_EPS * LEG_IK_AXIS_EPS) {
        st |= LEG_IK_SINGULAR;
        h[0] = 0.0f; /* hip Z undefined on the axis: take 0 */
        h[1] = -sqrtf(q2);
    }

    float q[3];
    leg_solve_branch(g, h, q2, -1.0f, q);
    if (!leg_within_limits(g, q)) {
        float q_alt[3];
        leg_solve_branch(g, h, q2, 1.0f, q_alt);
        if (leg_within_limits(g, q_alt)) {
            q[0] = q_alt[0];
            q[1] = q_alt[1];
            q[2] = q_alt[2];
        } else if (leg_clamp_joints(g, q)) {
            st |= LEG_IK_JOINT_LIMIT;
        }
    }
    for (int i = 0; i < 3; i++) {
        q_out[i] = q[i];
    }
    return st;
}

/* Foot (and knee) in hip space for joint angles q. */
static void leg_fk_hip(const leg_geom_t *g, const float q[3], float foot[3], float knee[3])
{
    float c0 = cosf(q[0]);
    float s0 = sinf(q[0]);
    float c1 = cosf(q[1]);
    float s1 = sinf(q[1]);
    float c12 = cosf(q[1] + q[2]);
    float s12 = sinf(q[1] + q[2]);
    float d = g->abd_offset;
    /* In the leg plane (x' = offset), then the hip Z rotation. */
    float ky = -g->thigh * c1;
    float kz = -g->thigh * s1;
    float fy = ky - g->calf * c12;
    float fz = kz - g->calf * s12;
    foot[0] = d * c0 - fy * s0;
    foot[1] = d * s0 + fy * c0;
    foot[2] = fz;
    knee[0] = d * c0 - ky * s0;
    knee[1] = d * s0 + ky * c0;
    knee[2] = kz;
}

static leg_ik_status_t leg_fk_common(const leg_geom_t *g, const float q[3], float out[3],
                                     bool want_knee)
{
    if (out == NULL) {
        return LEG_IK_INVALID_INPUT;
    }
    if (leg_geom_check(g) != LEG_IK_OK) {
        out[0] = 0.0f;
        out[1] = 0.0f;
        out[2] = 0.0f;
        return LEG_IK_INVALID_INPUT;
    }
    if (q == NULL || !leg_finite(q[0]) || !leg_finite(q[1]) || !leg_finite(q[2])) {
        out[0] = g->hip[0];
        out[1] = g->hip[1];
        out[2] = g->hip[2];
        return LEG_IK_INVALID_INPUT;
    }
    float foot[3];
    float knee[3];
    leg_fk_hip(g, q, foot, knee);
    const float *h = want_knee ? knee : foot;
    out[0] = g->hip[0] + h[2];
    out[1] = g->hip[1] + h[0];
    out[2] = g->hip[2] + h[1];
    return leg_within_limits(g, q) ? LEG_IK_OK : LEG_IK_JOINT_LIMIT;
}

leg_ik_status_t leg_fk(const leg_geom_t *g, const float q[3], float foot_out[3])
{
    return leg_fk_common(g, q, foot_out, false);
}

leg_ik_status_t leg_fk_knee(const leg_geom_t *g, const float q[3], float knee_out[3])
{
    return leg_fk_common(g, q, knee_out, true);
}

const char *leg_ik_status_name(leg_ik_status_t s)
{
    if ((s & LEG_IK_INVALID_INPUT) != 0u) {
        return "invalid-input";
    }
    if ((s & LEG_IK_JOINT_LIMIT) != 0u) {
        return "joint-limit";
    }
    if ((s & LEG_IK_CLAMPED_FAR) != 0u) {
        return "clamped-far";
    }
    if ((s & LEG_IK_CLAMPED_NEAR) != 0u) {
        return "clamped-near";
    }
    if ((s & LEG_IK_SINGULAR) != 0u) {
        return "singular";
    }
    return "ok";
}
