/* Robot profiles for the simulator and the replay tool: leg count and order, hip positions,
 * segment lengths and neutral stance. Body frame: x forward, y left, z up (REP 103), origin
 * at the body centre, which is also the centre of mass for the stability margin. */
#ifndef SIMPROFILE_H
#define SIMPROFILE_H

#include <stdbool.h>

#define PROF_MAX_LEGS 32

typedef struct prof_leg {
    char name[8];      /* LH, LF, RH, RF, L1.. (left side hind to front, then right side) */
    double hip[3];     /* hip Z joint in the body frame, m */
    double neutral[3]; /* neutral foothold in the body frame, m (z = -body height) */
    bool right;        /* right-side leg: mirrored geometry */
} prof_leg_t;

typedef struct prof {
    char name[16];
    int n_legs;
    double hip_offset;  /* hip Z axis to hip X axis, m (lateral, outward) */
    double thigh;       /* hip X axis to knee, m */
    double calf;        /* knee to foot, m */
    double height;      /* body height above ground in the neutral stance, m */
    double step_height; /* default foot lift, m */
    double stroke;      /* comfortable support stroke length, m (sets default speeds) */
    int gaits[12];      /* library gaits this robot walks with, -1 terminated */
    int waves;          /* centipede wave count */
    prof_leg_t legs[PROF_MAX_LEGS];
} prof_t;

/* Builds the named profile (biped, quadruped, hexapod, octopod, caterpillar, centipede).
 * legs selects the segment count of caterpillar/centipede (even, 4..PROF_MAX_LEGS; 0 = 12)
 * and waves the centipede wave count (0 = 2). Returns false for an unknown name or a bad
 * count. */
bool prof_build(prof_t *p, const char *name, int legs, int waves);

/* Comma-separated list of profile names, for --help and messages. */
const char *prof_names(void);

/* Node id of leg i (1-based, legs in gait order). */
int prof_node_id(int leg_index);

#endif
