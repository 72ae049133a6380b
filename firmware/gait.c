#include "gait.h"

#include <stddef.h>
#include <string.h>

#include "legmath.h"

/* One library row. Triggers are the spec section 3 table in its leg order; duties and periods
 * are the documented defaults (a robot profile may override them):
 *  - walk .75, amble .60, trot .35: inside the lecture's ranges (.6-.8, .5-.7, < .4);
 *  - biped walk .60 / run .35: the lecture's "> .5" / "< .5";
 *  - pace .35: the lecture calls it a trot with lateral pairs, so the trot's duty;
 *  - canter .40, gallops and bound .30: fast asymmetric gaits with ballistic phases;
 *  - hexapod and octopod wave .75: slow gaits; keeps >= 4 of 6 and >= 5 of 8 feet down;
 *  - tripod and quadrapod .50: the least duty that keeps a full tripod/quadrapod down;
 *  - caterpillar .80, centipede .75: slow on-sync / off-sync waves;
 *  - stand 1.0: never lifts.
 * Periods are nominal values for plots and the gait master; the gait clock's rate rules. */
typedef struct {
    const char *name;
    uint8_t legs; /* 0: any count (stand) or generated (caterpillar, centipede) */
    float duty;
    float period_s;
    float trigger[8];
} gait_row_t;

static const gait_row_t gait_rows[GAIT_ID_COUNT] = {
    [GAIT_STAND] = {"stand", 0u, 1.0f, 1.0f, {0}},
    [GAIT_WALK] = {"walk", 4u, 0.75f, 1.0f, {0.0f, 0.25f, 0.5f, 0.75f}},
    [GAIT_AMBLE] = {"amble", 4u, 0.6f, 0.8f, {0.0f, 0.2f, 0.5f, 0.7f}},
    [GAIT_TROT] = {"trot", 4u, 0.35f, 0.6f, {0.0f, 0.5f, 0.5f, 0.0f}},
    [GAIT_PACE] = {"pace", 4u, 0.35f, 0.6f, {0.0f, 0.0f, 0.5f, 0.5f}},
    [GAIT_CANTER] = {"canter", 4u, 0.4f, 0.5f, {0.0f, 0.7f, 0.3f, 0.0f}},
    [GAIT_TRANSVERSE_GALLOP] = {"transverse_gallop", 4u, 0.3f, 0.4f, {0.0f, 0.5f, 0.1f, 0.6f}},
    [GAIT_ROTARY_GALLOP] = {"rotary_gallop", 4u, 0.3f, 0.4f, {0.0f, 0.6f, 0.1f, 0.5f}},
    [GAIT_EQUESTRIAN_GALLOP] = {"equestrian_gallop", 4u, 0.3f, 0.4f, {0.0f, 0.4f, 0.1f, 0.5f}},
    [GAIT_FELINE_GALLOP] = {"feline_gallop", 4u, 0.3f, 0.4f, {0.0f, 0.6f, 0.1f, 0.7f}},
    [GAIT_BOUND] = {"bound", 4u, 0.3f, 0.4f, {0.0f, 0.5f, 0.0f, 0.5f}},
    [GAIT_HEXAPOD_WAVE] = {"hexapod_wave", 6u, 0.75f, 1.2f, {0.0f, 0.3f, 0.6f, 0.5f, 0.8f, 0.1f}},
    [GAIT_TRIPOD] = {"tripod", 6u, 0.5f, 0.6f, {0.0f, 0.5f, 0.0f, 0.5f, 0.0f, 0.5f}},
    [GAIT_OCTOPOD_WAVE] =
        {"octopod_wave", 8u, 0.75f, 1.4f, {0.0f, 0.2f, 0.4f, 0.6f, 0.5f, 0.7f, 0.9f, 0.1f}},
    [GAIT_QUADRAPOD] =
        {"quadrapod", 8u, 0.5f, 0.7f, {0.0f, 0.5f, 0.0f, 0.5f, 0.5f, 0.0f, 0.5f, 0.0f}},
    [GAIT_CATERPILLAR] = {"caterpillar", 0u, 0.8f, 1.5f, {0}},
    [GAIT_CENTIPEDE] = {"centipede", 0u, 0.75f, 1.0f, {0}},
    [GAIT_BIPED_WALK] = {"biped_walk", 2u, 0.6f, 1.0f, {0.0f, 0.5f}},
    [GAIT_BIPED_RUN] = {"biped_run", 2u, 0.35f, 0.6f, {0.0f, 0.5f}},
};

/* Caterpillar spacing of the lecture: 0.1 cycle between neighbouring segment pairs. Longer
 * bodies spread one wave over the whole body instead, so pairs never share a phase by wrap. */
#define GAIT_CATERPILLAR_MIN_DIVISOR 10u

static bool gait_id_valid(gait_id_t id)
{
    /* One unsigned compare also rejects negative values; it stays warning-free where enums
     * are short and unsigned (arm-none-eabi). */
    return (unsigned)id < (unsigned)GAIT_ID_COUNT;
}

const char *gait_name(gait_id_t id)
{
    return gait_id_valid(id) ? gait_rows[id].name : "unknown";
}

uint8_t gait_native_leg_count(gait_id_t id)
{
    return gait_id_valid(id) ? gait_rows[id].legs : 0u;
}

float gait_default_duty(gait_id_t id)
{
    return gait_id_valid(id) ? gait_rows[id].duty : 0.0f;
}

gait_status_t gait_id_from_name(const char *name, gait_id_t *id_out)
{
    if (name == NULL || id_out == NULL) {
        return GAIT_ERR_NAME;
    }
    if (strcmp(name, "rack") == 0) {
        *id_out = GAIT_PACE;
        return GAIT_OK;
    }
    for (int i = 0; i < (int)GAIT_ID_COUNT; i++) {
        if (strcmp(name, gait_rows[i].name) == 0) {
            *id_out = (gait_id_t)i;
            return GAIT_OK;
        }
    }
    return GAIT_ERR_NAME;
}

/* Triggers of a generated wave gait (caterpillar, centipede) for `pairs` segment pairs. */
static void gait_generate_wave(gait_id_t id, uint8_t pairs, int8_t waves, gait_t *g)
{
    uint8_t mag = (uint8_t)((waves < 0) ? -waves : waves);
    float spacing;
    if (id == GAIT_CATERPILLAR) {
        uint8_t div = (pairs > GAIT_CATERPILLAR_MIN_DIVISOR) ? pairs : GAIT_CATERPILLAR_MIN_DIVISOR;
        spacing = (float)mag / (float)div;
    } else {
        spacing = (float)mag / (float)pairs;
    }
    for (uint8_t i = 0; i < pairs; i++) {
        /* Position of pair i in the wave: from the back (i) or from the front. */
        uint8_t rank = (waves < 0) ? (uint8_t)(pairs - 1u - i) : i;
        float left = lm_wrap01((float)rank * spacing);
        float right = (id == GAIT_CATERPILLAR) ? left : lm_wrap01(left + 0.5f);
        g->legs[i].trigger = left;
        g->legs[i + pairs].trigger = right;
    }
}

gait_status_t gait_available(gait_id_t id, uint8_t leg_count, int8_t waves)
{
    if (!gait_id_valid(id)) {
        return GAIT_ERR_UNKNOWN_ID;
    }
    if (leg_count == 0u || leg_count > GAIT_MAX_LEGS) {
        return GAIT_ERR_LEG_COUNT;
    }
    const gait_row_t *row = &gait_rows[id];
    bool generated = (id == GAIT_CATERPILLAR || id == GAIT_CENTIPEDE);
    if (row->legs != 0u && row->legs != leg_count) {
        return GAIT_ERR_LEG_COUNT;
    }
    uint8_t pairs = (uint8_t)(leg_count / 2u);
    if (generated) {
        if ((leg_count % 2u) != 0u || leg_count < 4u) {
            return GAIT_ERR_LEG_COUNT;
        }
        int max_waves = (pairs / 2u > 1u) ? (int)(pairs / 2u) : 1;
        int mag = (waves < 0) ? -(int)waves : (int)waves;
        if (mag < 1 || mag > max_waves) {
            return GAIT_ERR_WAVES;
        }
    }
    return GAIT_OK;
}

gait_status_t gait_lookup(gait_id_t id, uint8_t leg_count, int8_t waves, gait_t *out)
{
    if (out == NULL) {
        return GAIT_ERR_NULL;
    }
    gait_status_t s = gait_available(id, leg_count, waves);
    if (s != GAIT_OK) {
        return s;
    }
    const gait_row_t *row = &gait_rows[id];
    bool generated = (id == GAIT_CATERPILLAR || id == GAIT_CENTIPEDE);
    uint8_t pairs = (uint8_t)(leg_count / 2u);
    /* Built in place: nothing below can fail, and a local copy would cost a second pass over
     * the whole leg table. */
    gait_t *g = out;
    memset(g, 0, sizeof *g);
    g->id = id;
    g->leg_count = leg_count;
    if (generated) {
        g->waves = waves;
    }
    g->period_s = row->period_s;
    for (uint8_t i = 0; i < leg_count; i++) {
        g->legs[i].duty = row->duty;
        g->legs[i].trigger = (row->legs != 0u) ? row->trigger[i] : 0.0f;
    }
    if (generated) {
        gait_generate_wave(id, pairs, waves, g);
    }
    return GAIT_OK;
}

gait_status_t gait_lookup_name(const char *name, uint8_t leg_count, int8_t waves, gait_t *out)
{
    gait_id_t id;
    gait_status_t s = gait_id_from_name(name, &id);
    if (s != GAIT_OK) {
        return s;
    }
    return gait_lookup(id, leg_count, waves, out);
}

static bool gait_duty_valid(float duty)
{
    return lm_is_finite(duty) && duty > 0.0f && duty <= 1.0f;
}

gait_status_t gait_set_duty(gait_t *g, float duty)
{
    if (g == NULL) {
        return GAIT_ERR_NULL;
    }
    if (!gait_duty_valid(duty)) {
        return GAIT_ERR_DUTY;
    }
    for (uint8_t i = 0; i < GAIT_MAX_LEGS; i++) {
        g->legs[i].duty = duty;
    }
    return GAIT_OK;
}

float gait_build_tail_duty(gait_id_t id, float duty)
{
    return id != GAIT_STAND && duty > 0.0f && gait_duty_valid(duty) ? duty : 0.0f;
}

/* gait_build; the legs past leg_count written only when fill_tail. */
static inline __attribute__((always_inline)) gait_status_t
gait_build_legs(gait_id_t id, uint8_t leg_count, int8_t waves, float duty, float off, gait_t *out,
                bool fill_tail)
{
    if (out == NULL) {
        return GAIT_ERR_NULL;
    }
    gait_status_t s = gait_available(id, leg_count, waves);
    if (s != GAIT_OK) {
        return s;
    }
    /* gait_lookup, then gait_set_duty(duty) (which refuses a duty it cannot take and leaves
     * the library's), written in one pass instead of a clear of the 32-leg table and a second
     * pass over it for the duty: the same bytes, padding included (tests/target/
     * test_fast_paths). Legs past leg_count hold trigger 0 and the duty set_duty gives them. */
    const gait_row_t *row = &gait_rows[id];
    bool generated = (id == GAIT_CATERPILLAR || id == GAIT_CENTIPEDE);
    bool own_duty = id != GAIT_STAND && duty > 0.0f && gait_duty_valid(duty);
    gait_t *g = out;
    memset(g, 0, offsetof(gait_t, legs));
    g->id = id;
    g->leg_count = leg_count;
    g->waves = 0;
    if (generated) {
        g->waves = waves;
    }
    g->period_s = row->period_s;
    float leg_duty = own_duty ? duty : row->duty;
    for (uint8_t i = 0; i < leg_count; i++) {
        g->legs[i].trigger = (row->legs != 0u) ? row->trigger[i] : 0.0f;
        g->legs[i].duty = leg_duty;
    }
    gait_leg_t rest = {0.0f, gait_build_tail_duty(id, duty)};
    gait_leg_t *l = &g->legs[fill_tail ? leg_count : GAIT_MAX_LEGS];
    gait_leg_t *const end = &g->legs[GAIT_MAX_LEGS];
    for (; ((size_t)(end - l) & 3u) != 0u; l++) { /* at most 3 */
        *l = rest;
    }
    for (; l < end; l += 4) { /* four per pass: at most 8 passes */
        l[0] = rest;
        l[1] = rest;
        l[2] = rest;
        l[3] = rest;
    }
    if (generated) {
        gait_generate_wave(id, (uint8_t)(leg_count / 2u), waves, g);
    }
    /* The library's triggers lie in [0, 1), where lm_wrap01(t - 0) is t itself: for the
     * offset 0 of a steady clock (also -0) there is nothing to move. */
    if (off != 0.0f) {
        for (uint8_t k = 0; k < leg_count; k++) {
            g->legs[k].trigger = lm_wrap01(g->legs[k].trigger - off);
        }
    }
    return GAIT_OK;
}

gait_status_t gait_build(gait_id_t id, uint8_t leg_count, int8_t waves, float duty, float off,
                         gait_t *out)
{
    return gait_build_legs(id, leg_count, waves, duty, off, out, true);
}

gait_status_t gait_build_over(gait_id_t id, uint8_t leg_count, int8_t waves, float duty, float off,
                              gait_t *out)
{
    return gait_build_legs(id, leg_count, waves, duty, off, out, false);
}

gait_status_t gait_set_period(gait_t *g, float period_s)
{
    if (g == NULL) {
        return GAIT_ERR_NULL;
    }
    if (!lm_is_finite(period_s) || period_s <= 0.0f || period_s > 60.0f) {
        return GAIT_ERR_PERIOD;
    }
    g->period_s = period_s;
    return GAIT_OK;
}

gait_status_t gait_check(const gait_t *g)
{
    if (g == NULL) {
        return GAIT_ERR_NULL;
    }
    if (g->leg_count == 0u || g->leg_count > GAIT_MAX_LEGS) {
        return GAIT_ERR_LEG_COUNT;
    }
    if (!lm_is_finite(g->period_s) || g->period_s <= 0.0f || g->period_s > 60.0f) {
        return GAIT_ERR_PERIOD;
    }
    for (uint8_t i = 0; i < g->leg_count; i++) {
        float t = g->legs[i].trigger;
        if (!lm_is_finite(t) || t < 0.0f || t >= 1.0f) {
            return GAIT_ERR_LEG;
        }
        if (!gait_duty_valid(g->legs[i].duty)) {
            return GAIT_ERR_DUTY;
        }
    }
    return GAIT_OK;
}

gait_leg_t gait_leg(const gait_t *g, uint8_t leg)
{
    gait_leg_t none = {0.0f, 1.0f};
    if (g == NULL || leg >= g->leg_count || leg >= GAIT_MAX_LEGS) {
        return none;
    }
    return g->legs[leg];
}

static float gait_phase_or_zero(float phase)
{
    return lm_is_finite(phase) ? phase : 0.0f;
}

float gait_step_phase(const gait_t *g, uint8_t leg, float phase)
{
    gait_leg_t l = gait_leg(g, leg);
    return lm_wrap01(gait_phase_or_zero(phase) - l.trigger);
}

/* gait_stage_of for a step phase s already in [0, 1), as lm_wrap01 leaves it (wrapping it
 * again would return it unchanged). */
static gait_stage_t gait_stage_in_step(float s, float duty, float *progress)
{
    float p;
    gait_stage_t stage;
    if (!(duty < 1.0f)) { /* also NaN: never lift a foot on a bad duty */
        stage = GAIT_STAGE_SUPPORT;
        p = s;
    } else {
        float d = (duty > 0.0f) ? duty : 0.0f;
        float transfer = 1.0f - d;
        if (s < transfer) {
            stage = GAIT_STAGE_TRANSFER;
            p = s / transfer;
        } else {
            stage = GAIT_STAGE_SUPPORT;
            p = (d > 0.0f) ? (s - transfer) / d : 0.0f;
        }
    }
    if (progress != NULL) {
        /* Rounding may give exactly 1; the range is half-open. */
        *progress = (p < 1.0f) ? ((p > 0.0f) ? p : 0.0f) : 0.99999994f;
    }
    return stage;
}

gait_stage_t gait_stage_of(float step_phase, float duty, float *progress)
{
    /* lm_wrap01 gives 0 for a non-finite phase, as gait_phase_or_zero would. A phase already
     * in [0, 1), as a transition's mostly is, it would return unchanged (-0 as +0, which
     * gives the same stage and progress): tests/target/test_fast_paths. */
    float s = step_phase >= 0.0f && step_phase < 1.0f ? step_phase : lm_wrap01(step_phase);
    return gait_stage_in_step(s, duty, progress);
}

gait_stage_t gait_stage(const gait_t *g, uint8_t leg, float phase, float *progress)
{
    gait_leg_t l = gait_leg(g, leg);
    return gait_stage_of(gait_step_phase(g, leg, phase), l.duty, progress);
}

void gait_leg_timing(gait_leg_t leg, float phase, gait_timing_t *out)
{
    if (out == NULL) {
        return;
    }
    out->step_phase = lm_wrap01_fast(gait_phase_or_zero(phase) - leg.trigger);
    /* the range refuses NaN and Inf itself: gait_duty_valid without its finiteness test */
    out->duty = leg.duty > 0.0f && leg.duty <= 1.0f ? leg.duty : 1.0f;
    out->step_cycles = 1.0f;
    out->stage = gait_stage_in_step(out->step_phase, out->duty, &out->progress);
}

uint8_t gait_support_count(const gait_t *g, float phase)
{
    if (g == NULL) {
        return 0u;
    }
    uint8_t n = 0u;
    for (uint8_t i = 0; i < g->leg_count && i < GAIT_MAX_LEGS; i++) {
        if (gait_stage(g, i, phase, NULL) == GAIT_STAGE_SUPPORT) {
            n++;
        }
    }
    return n;
}

float gait_froude(float speed, float leg_length)
{
    if (!lm_is_finite(speed) || !lm_is_finite(leg_length) || !(leg_length > 0.0f)) {
        return 0.0f;
    }
    float fr = speed * speed / (9.80665f * leg_length);
    return lm_is_finite(fr) ? fr : 0.0f;
}

/* Picks `fast` above `threshold`, `slow` below, keeping `current` within 10 % of it. */
static gait_id_t gait_pick(float fr, float threshold, gait_id_t slow, gait_id_t fast,
                           gait_id_t current)
{
    if (current == fast && fr > 0.9f * threshold) {
        return fast;
    }
    if (current == slow && fr < 1.1f * threshold) {
        return slow;
    }
    return (fr >= threshold) ? fast : slow;
}

gait_id_t gait_choose_by_froude(uint8_t leg_count, float fr, gait_id_t current)
{
    if (!lm_is_finite(fr) || fr < 0.0f) {
        return GAIT_STAND;
    }
    switch (leg_count) {
    case 2u:
        return gait_pick(fr, 0.5f, GAIT_BIPED_WALK, GAIT_BIPED_RUN, current);
    case 4u: {
        /* Two switch points: decide the walk/trot boundary first, then trot/gallop. */
        gait_id_t low = gait_pick(fr, 0.5f, GAIT_WALK, GAIT_TROT,
                                  (current == GAIT_TRANSVERSE_GALLOP) ? GAIT_TROT : current);
        if (low == GAIT_WALK) {
            return GAIT_WALK;
        }
        return gait_pick(fr, 2.5f, GAIT_TROT, GAIT_TRANSVERSE_GALLOP,
                         (current == GAIT_WALK) ? GAIT_TROT : current);
    }
    case 6u:
        return gait_pick(fr, 0.5f, GAIT_HEXAPOD_WAVE, GAIT_TRIPOD, current);
    case 8u:
        return gait_pick(fr, 0.5f, GAIT_OCTOPOD_WAVE, GAIT_QUADRAPOD, current);
    default:
        break;
    }
    if (leg_count >= 10u && leg_count <= GAIT_MAX_LEGS && (leg_count % 2u) == 0u) {
        return GAIT_CENTIPEDE;
    }
    return GAIT_STAND;
}
