/* Gait library and model: the triggers equal the spec section 3 table row by row, lookups
 * by id and name, generated caterpillar/centipede gaits, and at every phase the number of
 * feet in support matches the duty factor. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>

#include "gait.h"

/* The spec table, typed in from spec.md section 3 (leg order as stated there). */
typedef struct {
    gait_id_t id;
    const char *name;
    uint8_t legs;
    float trig[8];
} spec_row_t;

static const spec_row_t spec_rows[] = {
    {GAIT_WALK, "walk", 4, {.0f, .25f, .5f, .75f}},
    {GAIT_AMBLE, "amble", 4, {.0f, .2f, .5f, .7f}},
    {GAIT_TROT, "trot", 4, {.0f, .5f, .5f, .0f}},
    {GAIT_PACE, "pace", 4, {.0f, .0f, .5f, .5f}},
    {GAIT_CANTER, "canter", 4, {.0f, .7f, .3f, .0f}},
    {GAIT_TRANSVERSE_GALLOP, "transverse_gallop", 4, {.0f, .5f, .1f, .6f}},
    {GAIT_ROTARY_GALLOP, "rotary_gallop", 4, {.0f, .6f, .1f, .5f}},
    {GAIT_EQUESTRIAN_GALLOP, "equestrian_gallop", 4, {.0f, .4f, .1f, .5f}},
    {GAIT_FELINE_GALLOP, "feline_gallop", 4, {.0f, .6f, .1f, .7f}},
    {GAIT_BOUND, "bound", 4, {.0f, .5f, .0f, .5f}},
    {GAIT_HEXAPOD_WAVE, "hexapod_wave", 6, {.0f, .3f, .6f, .5f, .8f, .1f}},
    {GAIT_TRIPOD, "tripod", 6, {.0f, .5f, .0f, .5f, .0f, .5f}},
    {GAIT_OCTOPOD_WAVE, "octopod_wave", 8, {.0f, .2f, .4f, .6f, .5f, .7f, .9f, .1f}},
    {GAIT_QUADRAPOD, "quadrapod", 8, {.0f, .5f, .0f, .5f, .5f, .0f, .5f, .0f}},
    {GAIT_BIPED_WALK, "biped_walk", 2, {.0f, .5f}},
    {GAIT_BIPED_RUN, "biped_run", 2, {.0f, .5f}},
};
#define N_SPEC_ROWS (sizeof spec_rows / sizeof spec_rows[0])

static double frac(double x)
{
    return x - floor(x);
}

static void triggers_equal_spec_table(void **state)
{
    (void)state;
    for (size_t r = 0; r < N_SPEC_ROWS; r++) {
        const spec_row_t *row = &spec_rows[r];
        gait_t g;
        assert_int_equal(gait_lookup(row->id, row->legs, 0, &g), GAIT_OK);
        assert_int_equal(g.leg_count, row->legs);
        assert_int_equal(g.id, row->id);
        assert_string_equal(gait_name(row->id), row->name);
        assert_int_equal(gait_native_leg_count(row->id), row->legs);
        for (uint8_t i = 0; i < row->legs; i++) {
            assert_float_equal(g.legs[i].trigger, row->trig[i], 1e-7f);
            assert_float_equal(g.legs[i].duty, gait_default_duty(row->id), 0.0f);
        }
        assert_int_equal(gait_check(&g), GAIT_OK);
        /* by name too */
        gait_t h;
        assert_int_equal(gait_lookup_name(row->name, row->legs, 0, &h), GAIT_OK);
        assert_memory_equal(&g, &h, sizeof g);
    }
}

static void lecture_duty_ranges(void **state)
{
    (void)state;
    /* The lecture's figures where it gives one (slides 7, 18, 20, 21). */
    float walk = gait_default_duty(GAIT_WALK);
    assert_true(walk >= 0.6f && walk <= 0.8f);
    float amble = gait_default_duty(GAIT_AMBLE);
    assert_true(amble >= 0.5f && amble <= 0.7f);
    assert_true(gait_default_duty(GAIT_TROT) < 0.4f);
    assert_true(gait_default_duty(GAIT_BIPED_WALK) > 0.5f);
    assert_true(gait_default_duty(GAIT_BIPED_RUN) < 0.5f);
    assert_float_equal(gait_default_duty(GAIT_STAND), 1.0f, 0.0f);
    for (int id = 0; id < (int)GAIT_ID_COUNT; id++) {
        float d = gait_default_duty((gait_id_t)id);
        assert_true(d > 0.0f && d <= 1.0f);
    }
}

static void caterpillar_and_centipede_are_generated(void **state)
{
    (void)state;
    gait_t g;
    /* Caterpillar, 6 segment pairs (the lecture's figure): pair i from the back at 0.1 i. */
    assert_int_equal(gait_lookup(GAIT_CATERPILLAR, 12, 1, &g), GAIT_OK);
    for (uint8_t i = 0; i < 6; i++) {
        assert_float_equal(g.legs[i].trigger, 0.1f * (float)i, 1e-6f);
        assert_float_equal(g.legs[i + 6].trigger, 0.1f * (float)i, 1e-6f);
    }
    /* Ten pairs still at 0.1; longer bodies spread one wave over the body. */
    assert_int_equal(gait_lookup(GAIT_CATERPILLAR, 20, 1, &g), GAIT_OK);
    assert_float_equal(g.legs[9].trigger, 0.9f, 1e-6f);
    assert_int_equal(gait_lookup(GAIT_CATERPILLAR, 32, 1, &g), GAIT_OK);
    assert_float_equal(g.legs[15].trigger, 15.0f / 16.0f, 1e-6f);
    /* Front-to-back: the front pair goes first. */
    assert_int_equal(gait_lookup(GAIT_CATERPILLAR, 12, -1, &g), GAIT_OK);
    assert_float_equal(g.legs[5].trigger, 0.0f, 1e-6f);
    assert_float_equal(g.legs[0].trigger, 0.5f, 1e-6f);

    /* Centipede: back-to-front wave with w waves, sides 0.5 apart. */
    for (uint8_t pairs = 2; pairs <= GAIT_MAX_LEGS / 2u; pairs++) {
        int8_t max_w = (int8_t)((pairs / 2 > 1) ? pairs / 2 : 1);
        for (int8_t w = 1; w <= max_w; w++) {
            for (int sign = -1; sign <= 1; sign += 2) {
                int8_t waves = (int8_t)(sign * w);
                assert_int_equal(gait_lookup(GAIT_CENTIPEDE, (uint8_t)(2 * pairs), waves, &g),
                                 GAIT_OK);
                assert_int_equal(gait_check(&g), GAIT_OK);
                for (uint8_t i = 0; i < pairs; i++) {
                    unsigned rank = (sign > 0) ? i : (unsigned)(pairs - 1 - i);
                    double want = frac((double)rank * w / pairs);
                    double got = g.legs[i].trigger;
                    double dw = fabs(got - want);
                    assert_true(dw < 1e-5 || fabs(dw - 1.0) < 1e-5);
                    double side = frac((double)g.legs[i + pairs].trigger - got);
                    assert_true(fabs(side - 0.5) < 1e-5);
                }
            }
        }
        assert_int_equal(gait_lookup(GAIT_CENTIPEDE, (uint8_t)(2 * pairs), 0, &g), GAIT_ERR_WAVES);
        assert_int_equal(gait_lookup(GAIT_CENTIPEDE, (uint8_t)(2 * pairs), 17, &g), GAIT_ERR_WAVES);
    }
    /* The hexapod wave is the centipede of 3 pairs, 1 wave, to the lecture's 0.1 rounding. */
    gait_t hw;
    assert_int_equal(gait_lookup(GAIT_CENTIPEDE, 6, 1, &g), GAIT_OK);
    assert_int_equal(gait_lookup(GAIT_HEXAPOD_WAVE, 6, 0, &hw), GAIT_OK);
    for (uint8_t i = 0; i < 6; i++) {
        assert_true(fabsf(g.legs[i].trigger - hw.legs[i].trigger) < 0.07f);
    }
}

static void lookup_errors_change_nothing(void **state)
{
    (void)state;
    gait_t g;
    assert_int_equal(gait_lookup(GAIT_WALK, 4, 0, &g), GAIT_OK);
    gait_t before = g;
    assert_int_equal(gait_lookup(GAIT_WALK, 6, 0, &g), GAIT_ERR_LEG_COUNT);
    assert_int_equal(gait_lookup(GAIT_TRIPOD, 4, 0, &g), GAIT_ERR_LEG_COUNT);
    assert_int_equal(gait_lookup((gait_id_t)19, 4, 0, &g), GAIT_ERR_UNKNOWN_ID);
    assert_int_equal(gait_lookup((gait_id_t)-1, 4, 0, &g), GAIT_ERR_UNKNOWN_ID);
    assert_int_equal(gait_lookup(GAIT_STAND, 0, 0, &g), GAIT_ERR_LEG_COUNT);
    assert_int_equal(gait_lookup(GAIT_STAND, (uint8_t)(GAIT_MAX_LEGS + 1u), 0, &g),
                     GAIT_ERR_LEG_COUNT);
    assert_int_equal(gait_lookup(GAIT_CATERPILLAR, 7, 1, &g), GAIT_ERR_LEG_COUNT);
    assert_int_equal(gait_lookup(GAIT_CATERPILLAR, 2, 1, &g), GAIT_ERR_LEG_COUNT);
    assert_int_equal(gait_lookup(GAIT_WALK, 4, 0, NULL), GAIT_ERR_NULL);
    assert_int_equal(gait_lookup_name("gallop", 4, 0, &g), GAIT_ERR_NAME);
    assert_int_equal(gait_lookup_name(NULL, 4, 0, &g), GAIT_ERR_NAME);
    assert_memory_equal(&g, &before, sizeof g);
    gait_id_t id = GAIT_WALK;
    assert_int_equal(gait_id_from_name("rack", &id), GAIT_OK);
    assert_int_equal(id, GAIT_PACE);
    assert_int_equal(gait_id_from_name("centipede", &id), GAIT_OK);
    assert_int_equal(id, GAIT_CENTIPEDE);
    assert_string_equal(gait_name((gait_id_t)99), "unknown");
    /* Stand for any count. */
    for (uint8_t n = 1; n <= GAIT_MAX_LEGS; n++) {
        assert_int_equal(gait_lookup(GAIT_STAND, n, 0, &g), GAIT_OK);
        assert_int_equal(gait_support_count(&g, 0.37f), n);
    }
    /* Overrides are checked. */
    assert_int_equal(gait_lookup(GAIT_TROT, 4, 0, &g), GAIT_OK);
    before = g;
    assert_int_equal(gait_set_duty(&g, 0.0f), GAIT_ERR_DUTY);
    assert_int_equal(gait_set_duty(&g, 1.5f), GAIT_ERR_DUTY);
    assert_int_equal(gait_set_duty(&g, NAN), GAIT_ERR_DUTY);
    assert_int_equal(gait_set_period(&g, -1.0f), GAIT_ERR_PERIOD);
    assert_int_equal(gait_set_period(&g, INFINITY), GAIT_ERR_PERIOD);
    assert_memory_equal(&g, &before, sizeof g);
    assert_int_equal(gait_set_duty(&g, 0.6f), GAIT_OK);
    assert_float_equal(g.legs[3].duty, 0.6f, 0.0f);
    g.legs[2].trigger = 1.0f;
    assert_int_equal(gait_check(&g), GAIT_ERR_LEG);
}

static void step_phase_and_stage(void **state)
{
    (void)state;
    gait_t g;
    assert_int_equal(gait_lookup(GAIT_WALK, 4, 0, &g), GAIT_OK);
    /* LF has trigger .25: at gait phase .25 it lifts off (step phase 0, transfer). */
    float p;
    assert_float_equal(gait_step_phase(&g, 1, 0.25f), 0.0f, 1e-7f);
    assert_int_equal(gait_stage(&g, 1, 0.25f, &p), GAIT_STAGE_TRANSFER);
    assert_float_equal(p, 0.0f, 1e-6f);
    /* Transfer lasts 1 - duty = .25 of the cycle: half way at .375. */
    assert_int_equal(gait_stage(&g, 1, 0.375f, &p), GAIT_STAGE_TRANSFER);
    assert_float_equal(p, 0.5f, 1e-5f);
    /* Touch-down at s = 1 - duty. */
    assert_int_equal(gait_stage(&g, 1, 0.5f, &p), GAIT_STAGE_SUPPORT);
    assert_float_equal(p, 0.0f, 1e-5f);
    assert_int_equal(gait_stage(&g, 1, 0.125f, &p), GAIT_STAGE_SUPPORT);
    assert_float_equal(p, 5.0f / 6.0f, 1e-5f);
    /* Wrapping and bad input. */
    assert_float_equal(gait_step_phase(&g, 3, 0.5f), 0.75f, 1e-6f);
    assert_float_equal(gait_step_phase(&g, 0, 3.25f), 0.25f, 1e-6f);
    assert_float_equal(gait_step_phase(&g, 0, NAN), 0.0f, 0.0f);
    assert_int_equal(gait_stage(&g, 9, 0.1f, NULL), GAIT_STAGE_SUPPORT);
    assert_int_equal(gait_stage_of(0.3f, 1.0f, &p), GAIT_STAGE_SUPPORT);
    assert_int_equal(gait_stage_of(0.3f, NAN, &p), GAIT_STAGE_SUPPORT);
    gait_timing_t t;
    gait_leg_timing(g.legs[2], 0.6f, &t);
    assert_int_equal(t.stage, GAIT_STAGE_TRANSFER);
    assert_float_equal(t.step_phase, 0.1f, 1e-6f);
    assert_float_equal(t.progress, 0.4f, 1e-5f);
    assert_float_equal(t.step_cycles, 1.0f, 0.0f);
}

/* Reference support count in double: leg i is down when frac(phi - trigger) >= 1 - duty. */
static unsigned ref_support(const gait_t *g, double phi)
{
    unsigned n = 0;
    for (uint8_t i = 0; i < g->leg_count; i++) {
        double s = frac(phi - (double)g->legs[i].trigger);
        if (s >= 1.0 - (double)g->legs[i].duty) {
            n++;
        }
    }
    return n;
}

typedef struct {
    gait_id_t id;
    uint8_t legs;
    int8_t waves;
    uint8_t min_down; /* what the duty implies for this trigger pattern */
} support_case_t;

static void support_count_matches_duty(void **state)
{
    (void)state;
    static const support_case_t cases[] = {
        {GAIT_STAND, 4, 0, 4},
        {GAIT_WALK, 4, 0, 3},
        {GAIT_AMBLE, 4, 0, 2},
        {GAIT_TROT, 4, 0, 0},
        {GAIT_PACE, 4, 0, 0},
        {GAIT_CANTER, 4, 0, 0},
        {GAIT_TRANSVERSE_GALLOP, 4, 0, 0},
        {GAIT_ROTARY_GALLOP, 4, 0, 0},
        {GAIT_EQUESTRIAN_GALLOP, 4, 0, 0},
        {GAIT_FELINE_GALLOP, 4, 0, 0},
        {GAIT_BOUND, 4, 0, 0},
        {GAIT_HEXAPOD_WAVE, 6, 0, 4},
        {GAIT_TRIPOD, 6, 0, 3},
        {GAIT_OCTOPOD_WAVE, 8, 0, 5},
        {GAIT_QUADRAPOD, 8, 0, 4},
        {GAIT_CATERPILLAR, 12, 1, 8},
        {GAIT_CENTIPEDE, 20, 2, 14},
        {GAIT_BIPED_WALK, 2, 0, 1},
        {GAIT_BIPED_RUN, 2, 0, 0},
    };
    const unsigned samples = 20000u / (unsigned)LEG_TEST_SCALE;
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        gait_t g;
        assert_int_equal(gait_lookup(cases[c].id, cases[c].legs, cases[c].waves, &g), GAIT_OK);
        unsigned lo = 255u;
        unsigned hi = 0u;
        double sum = 0.0;
        for (unsigned k = 0; k < samples; k++) {
            /* Mid-sample points avoid the exact event instants, which are tested below. */
            double phi = ((double)k + 0.5) / samples;
            unsigned n = gait_support_count(&g, (float)phi);
            unsigned want = ref_support(&g, (double)(float)phi);
            if (n != want) {
                fail_msg("%s at phase %g: %u down, expected %u", gait_name(cases[c].id), phi, n,
                         want);
            }
            lo = (n < lo) ? n : lo;
            hi = (n > hi) ? n : hi;
            sum += n;
        }
        /* The mean number of feet down over a cycle is legs * duty. */
        double mean = sum / samples;
        double expect = (double)cases[c].legs * (double)g.legs[0].duty;
        if (fabs(mean - expect) > 2.0 * cases[c].legs / samples + 1e-9) {
            fail_msg("%s: mean support %g, duty implies %g", gait_name(cases[c].id), mean, expect);
        }
        if (lo < cases[c].min_down) {
            fail_msg("%s: only %u feet down, duty implies >= %u", gait_name(cases[c].id), lo,
                     (unsigned)cases[c].min_down);
        }
        /* Event instants: at its trigger a leg lifts off; at trigger + 1 - duty it is down. */
        for (uint8_t i = 0; i < g.leg_count; i++) {
            float t = g.legs[i].trigger;
            float d = g.legs[i].duty;
            gait_stage_t at_lift = gait_stage(&g, i, t, NULL);
            gait_stage_t at_down = gait_stage(&g, i, t + (1.0f - d) + 1e-6f, NULL);
            assert_int_equal(at_lift, (d < 1.0f) ? GAIT_STAGE_TRANSFER : GAIT_STAGE_SUPPORT);
            assert_int_equal(at_down, GAIT_STAGE_SUPPORT);
        }
        (void)hi;
    }
    /* The examples: walk at .75 keeps >= 3 down, tripod >= 3 (exactly 3). */
    gait_t w;
    assert_int_equal(gait_lookup(GAIT_TRIPOD, 6, 0, &w), GAIT_OK);
    for (unsigned k = 0; k < 1000u; k++) {
        assert_int_equal(gait_support_count(&w, (float)k / 1000.0f), 3);
    }
}

static void gait_choice_by_froude(void **state)
{
    (void)state;
    /* Fr = v^2 / (g h): 1 m/s on a 0.5 m leg is about 0.204. */
    assert_float_equal(gait_froude(1.0f, 0.5f), 1.0f / (9.80665f * 0.5f), 1e-6f);
    assert_float_equal(gait_froude(1.0f, 0.0f), 0.0f, 0.0f);
    assert_float_equal(gait_froude(NAN, 0.5f), 0.0f, 0.0f);
    assert_int_equal(gait_choose_by_froude(4, 0.2f, GAIT_WALK), GAIT_WALK);
    assert_int_equal(gait_choose_by_froude(4, 0.6f, GAIT_WALK), GAIT_TROT);
    assert_int_equal(gait_choose_by_froude(4, 3.0f, GAIT_TROT), GAIT_TRANSVERSE_GALLOP);
    assert_int_equal(gait_choose_by_froude(4, 3.0f, GAIT_WALK), GAIT_TRANSVERSE_GALLOP);
    /* Hysteresis: near a switch point the current gait stays. */
    assert_int_equal(gait_choose_by_froude(4, 0.52f, GAIT_WALK), GAIT_WALK);
    assert_int_equal(gait_choose_by_froude(4, 0.48f, GAIT_TROT), GAIT_TROT);
    assert_int_equal(gait_choose_by_froude(4, 2.4f, GAIT_TRANSVERSE_GALLOP),
                     GAIT_TRANSVERSE_GALLOP);
    assert_int_equal(gait_choose_by_froude(4, 2.0f, GAIT_TRANSVERSE_GALLOP), GAIT_TROT);
    assert_int_equal(gait_choose_by_froude(4, 0.3f, GAIT_TRANSVERSE_GALLOP), GAIT_WALK);
    assert_int_equal(gait_choose_by_froude(2, 0.7f, GAIT_BIPED_WALK), GAIT_BIPED_RUN);
    assert_int_equal(gait_choose_by_froude(6, 0.1f, GAIT_TRIPOD), GAIT_HEXAPOD_WAVE);
    assert_int_equal(gait_choose_by_froude(8, 0.9f, GAIT_STAND), GAIT_QUADRAPOD);
    assert_int_equal(gait_choose_by_froude(20, 0.9f, GAIT_STAND), GAIT_CENTIPEDE);
    assert_int_equal(gait_choose_by_froude(3, 0.9f, GAIT_STAND), GAIT_STAND);
    assert_int_equal(gait_choose_by_froude(4, NAN, GAIT_WALK), GAIT_STAND);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(triggers_equal_spec_table),
        cmocka_unit_test(lecture_duty_ranges),
        cmocka_unit_test(caterpillar_and_centipede_are_generated),
        cmocka_unit_test(lookup_errors_change_nothing),
        cmocka_unit_test(step_phase_and_stage),
        cmocka_unit_test(support_count_matches_duty),
        cmocka_unit_test(gait_choice_by_froude),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
