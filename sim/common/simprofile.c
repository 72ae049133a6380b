/* The built-in robots. Dimensions are of the order of small research robots (a 0.5 m
 * quadruped, a 0.4 m hexapod); they only need to be consistent, not to copy any machine. */
#include "simprofile.h"

#include <stdio.h>
#include <string.h>

/* gait ids (notes on the protocol: GAIT_CLOCK.gait) */
enum {
    G_WALK = 1,
    G_AMBLE = 2,
    G_TROT = 3,
    G_PACE = 4,
    G_CANTER = 5,
    G_TRANSVERSE = 6,
    G_ROTARY = 7,
    G_EQUESTRIAN = 8,
    G_FELINE = 9,
    G_BOUND = 10,
    G_HEX_WAVE = 11,
    G_TRIPOD = 12,
    G_OCTO_WAVE = 13,
    G_QUADRAPOD = 14,
    G_CATERPILLAR = 15,
    G_CENTIPEDE = 16,
    G_BIPED_WALK = 17,
    G_BIPED_RUN = 18
};

const char *prof_names(void)
{
    return "biped, quadruped, hexapod, octopod, caterpillar, centipede";
}

int prof_node_id(int leg_index)
{
    return leg_index + 1;
}

/* Puts n_side legs on each side, hind to front, spaced by pitch, at half-width w. */
static void prof_place_sides(prof_t *p, int n_side, double pitch, double w, double reach)
{
    p->n_legs = 2 * n_side;
    for (int side = 0; side < 2; side++) {
        for (int i = 0; i < n_side; i++) {
            prof_leg_t *l = &p->legs[side * n_side + i];
            double x = (i - (n_side - 1) / 2.0) * pitch;
            double sy = side == 0 ? 1.0 : -1.0;
            l->right = side == 1;
            l->hip[0] = x;
            l->hip[1] = sy * w;
            l->hip[2] = 0.0;
            l->neutral[0] = x;
            l->neutral[1] = sy * (w + p->hip_offset + reach);
            l->neutral[2] = -p->height;
            if (n_side == 2) {
                (void)snprintf(l->name, sizeof l->name, "%c%c", side == 0 ? 'L' : 'R',
                               i == 0 ? 'H' : 'F');
            } else if (n_side == 1) {
                (void)snprintf(l->name, sizeof l->name, "%c", side == 0 ? 'L' : 'R');
            } else {
                (void)snprintf(l->name, sizeof l->name, "%c%u", side == 0 ? 'L' : 'R',
                               (unsigned)(i + 1) % 100u);
            }
        }
    }
}

static void prof_set_gaits(prof_t *p, const int *g, int n)
{
    for (int i = 0; i < 12; i++) {
        p->gaits[i] = i < n ? g[i] : -1;
    }
}

bool prof_build(prof_t *p, const char *name, int legs, int waves)
{
    memset(p, 0, sizeof *p);
    if (strlen(name) >= sizeof p->name) {
        return false;
    }
    (void)snprintf(p->name, sizeof p->name, "%s", name);
    p->waves = waves > 0 ? waves : (strcmp(name, "centipede") == 0 ? 2 : 1);
    if (strcmp(name, "biped") == 0) {
        static const int g[] = {G_BIPED_WALK, G_BIPED_RUN};
        p->hip_offset = 0.04, p->thigh = 0.25, p->calf = 0.25, p->height = 0.42;
        p->step_height = 0.05, p->stroke = 0.20;
        prof_set_gaits(p, g, 2);
        prof_place_sides(p, 1, 0.0, 0.08, 0.0);
    } else if (strcmp(name, "quadruped") == 0) {
        static const int g[] = {G_WALK,       G_AMBLE,  G_TROT,       G_PACE,   G_CANTER,
                                G_TRANSVERSE, G_ROTARY, G_EQUESTRIAN, G_FELINE, G_BOUND};
        p->hip_offset = 0.05, p->thigh = 0.20, p->calf = 0.20, p->height = 0.30;
        p->step_height = 0.05, p->stroke = 0.16;
        prof_set_gaits(p, g, 10);
        prof_place_sides(p, 2, 0.50, 0.10, 0.0);
    } else if (strcmp(name, "hexapod") == 0) {
        static const int g[] = {G_HEX_WAVE, G_TRIPOD};
        p->hip_offset = 0.03, p->thigh = 0.12, p->calf = 0.15, p->height = 0.12;
        p->step_height = 0.04, p->stroke = 0.10;
        prof_set_gaits(p, g, 2);
        prof_place_sides(p, 3, 0.18, 0.08, 0.10);
    } else if (strcmp(name, "octopod") == 0) {
        static const int g[] = {G_OCTO_WAVE, G_QUADRAPOD};
        p->hip_offset = 0.03, p->thigh = 0.12, p->calf = 0.15, p->height = 0.12;
        p->step_height = 0.04, p->stroke = 0.08;
        prof_set_gaits(p, g, 2);
        prof_place_sides(p, 4, 0.16, 0.08, 0.10);
    } else if (strcmp(name, "caterpillar") == 0 || strcmp(name, "centipede") == 0) {
        int n = legs > 0 ? legs : 12;
        if (n < 4 || n > PROF_MAX_LEGS || n % 2 != 0) {
            return false;
        }
        int g[] = {strcmp(name, "caterpillar") == 0 ? G_CATERPILLAR : G_CENTIPEDE};
        p->hip_offset = 0.02, p->thigh = 0.06, p->calf = 0.08, p->height = 0.07;
        p->step_height = 0.02, p->stroke = 0.04;
        prof_set_gaits(p, g, 1);
        prof_place_sides(p, n / 2, 0.08, 0.04, 0.05);
    } else {
        return false;
    }
    return true;
}
