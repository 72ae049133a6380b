/* Analytic inverse and forward kinematics of the 3-DOF leg of spec section 4: a 2-DOF hip
 * (Z then X) and a 1-DOF knee (X). Frames, joint zeros and signs: firmware/kinematics.md.
 *
 * Joint vector q[3], radians:
 *   q[0] hip Z (abduction): right-hand rotation about the body x axis (forward);
 *   q[1] hip X (swing):     right-hand rotation about the leg's side axis (body y at q[0]=0);
 *                           positive swings the foot backward;
 *   q[2] knee X:            about the same axis as q[1]; positive folds the calf backward.
 * At q = 0 the leg hangs straight down (body -z) from the hip. */
#ifndef LEG_IK_H
#define LEG_IK_H

#include <stdint.h>

/* Status flags; several may be set at once. The node reports the byte as is. */
typedef uint8_t leg_ik_status_t;
#define LEG_IK_OK ((leg_ik_status_t)0x00u)
#define LEG_IK_CLAMPED_FAR                                                                         \
    ((leg_ik_status_t)0x01u) /* goal beyond reach: nearest point on the ray */
#define LEG_IK_CLAMPED_NEAR ((leg_ik_status_t)0x02u) /* goal inside the minimum reach: same */
#define LEG_IK_SINGULAR                                                                            \
    ((leg_ik_status_t)0x04u) /* goal on (or inside the offset cylinder of) the hip Z axis */
#define LEG_IK_JOINT_LIMIT ((leg_ik_status_t)0x08u) /* a joint was clamped into its limits */
#define LEG_IK_INVALID_INPUT                                                                       \
    ((leg_ik_status_t)0x10u) /* NaN/Inf goal or bad geometry: safe pose                            \
                              */

/* Knee bend direction: where the knee points relative to the hip-foot line. */
typedef enum {
    LEG_KNEE_FORWARD = 1,  /* q[2] >= 0, knee ahead of the hip-foot line (human knee) */
    LEG_KNEE_BACKWARD = -1 /* q[2] <= 0, knee behind it (bird-like, many quadruped robots) */
} leg_knee_dir_t;

typedef struct {
    float hip[3];     /* hip-Z joint position in the body frame, m (lecture step 1 offset) */
    float abd_offset; /* signed distance from the hip Z axis to the leg plane along the leg's
                         side axis (body +y at q[0] = 0), m; > 0 usual on left legs, < 0 right */
    float thigh;      /* hip-X joint to knee, m, > 0 */
    float calf;       /* knee to foot, m, > 0 */
    float q_min[3];   /* joint lower limits, rad, in [-pi, pi] */
    float q_max[3];   /* joint upper limits, rad, q_min <= q_max */
    leg_knee_dir_t knee_dir;
} leg_geom_t;

/* A usable default: hip at the origin, thigh and calf 0.2 m, no offset, knee forward, hip Z
 * +-0.8 rad, hip X +-2.0 rad, knee 0..2.8 rad. */
void leg_geom_default(leg_geom_t *g);

/* LEG_IK_OK when g is usable (finite, thigh and calf > 0 and <= 10 m, |abd_offset| <= 10 m,
 * limits ordered and within [-pi, pi], knee_dir +-1), else LEG_IK_INVALID_INPUT. */
leg_ik_status_t leg_geom_check(const leg_geom_t *g);

/* Solves the joint angles that put the foot at foot_body (body frame, m). Always writes a
 * finite q_out within the joint limits. Unreachable goals are moved along the ray from the hip
 * to the nearest reachable distance (CLAMPED_FAR / CLAMPED_NEAR); goals on the hip Z axis
 * are flagged SINGULAR (hip Z is then 0, clamped into its limits); joints out of their limits
 * are clamped (JOINT_LIMIT; the foot then no longer lies on the goal ray). NaN/Inf goals or a
 * bad geometry give the safe pose q = 0 clamped into the limits, flagged INVALID_INPUT. */
leg_ik_status_t leg_ik_solve(const leg_geom_t *g, const float foot_body[3], float q_out[3]);

/* Foot position in the body frame for joint angles q. Fails (INVALID_INPUT, foot_out set to
 * the hip position, or 0 for a bad geometry) on non-finite q or a bad geometry; angles outside
 * the limits are computed as given and flagged JOINT_LIMIT. */
leg_ik_status_t leg_fk(const leg_geom_t *g, const float q[3], float foot_out[3]);

/* Knee position in the body frame for joint angles q (for telemetry and plots); same failure
 * behaviour as leg_fk(). */
leg_ik_status_t leg_fk_knee(const leg_geom_t *g, const float q[3], float knee_out[3]);

/* Short text for the most severe flag set in `s` ("ok", "clamped-far", ...). */
const char *leg_ik_status_name(leg_ik_status_t s);

#endif
