/* Analytic IK: unit cases for every status, and the property test of issue 3 over at least
 * 1,000,000 random cases per host run (fixed seeds plus one fresh, printed seed). Also built
 * for the Cortex-M4 target, where the counts are divided by LEG_TEST_SCALE. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <float.h>
#include <math.h>

#include "leg_ik.h"
#include "loco_test_util.h"

#if LEG_TEST_SCALE == 1 && !defined(__arm__)
#include <stdlib.h>
#include <string.h>
#include <time.h>
#define LOCO_HOST 1
#else
#define LOCO_HOST 0
#endif

#define TOL_M 1e-5 /* 10 um, the acceptance bound */
#define PI_D  3.14159265358979323846

/* Rounds to float through memory: gcc -O3 (12.2) was seen to keep the double value of a
 * float that was converted back to double, which made the reference use a different goal
 * than the solver. */
static float to_float(double x)
{
    volatile float f = (float)x;
    return f;
}

static uint64_t fresh_seed = 0x1234abcdull;

static void check_finite_within_limits(const leg_geom_t *g, const float q[3])
{
    for (int i = 0; i < 3; i++) {
        if (!isfinite(q[i]) || q[i] < g->q_min[i] || q[i] > g->q_max[i]) {
            fail_msg("joint %d = %g outside [%g, %g]", i, (double)q[i], (double)g->q_min[i],
                     (double)g->q_max[i]);
        }
    }
}

/* A random geometry of the acceptance range: thigh and calf 0.05-0.5 m, a non-zero hip
 * mounting offset and a non-zero abduction offset of either sign. `wide` gives limits that
 * contain every solution of the solver's first branch. */
static void random_geom(loco_rng_t *r, leg_geom_t *g, int wide)
{
    g->thigh = (float)loco_rng_uniform(r, 0.05, 0.5);
    g->calf = (float)loco_rng_uniform(r, 0.05, 0.5);
    for (int i = 0; i < 3; i++) {
        double h = loco_rng_uniform(r, 0.02, 0.4);
        g->hip[i] = (float)((loco_rng_next(r) & 1u) ? h : -h);
    }
    double d = loco_rng_uniform(r, 0.005, 0.12);
    g->abd_offset = (float)((loco_rng_next(r) & 1u) ? d : -d);
    g->knee_dir = (loco_rng_next(r) & 1u) ? LEG_KNEE_FORWARD : LEG_KNEE_BACKWARD;
    if (wide) {
        g->q_min[0] = -3.14159265f;
        g->q_max[0] = 3.14159265f;
        g->q_min[1] = -3.14159265f;
        g->q_max[1] = 3.14159265f;
    } else {
        double a = loco_rng_uniform(r, 0.3, PI_D);
        double b = loco_rng_uniform(r, 0.5, PI_D);
        g->q_min[0] = (float)-a;
        g->q_max[0] = (float)loco_rng_uniform(r, 0.1, a);
        g->q_min[1] = (float)-b;
        g->q_max[1] = (float)b;
    }
    double c = wide ? PI_D : loco_rng_uniform(r, 1.0, PI_D);
    if (g->knee_dir == LEG_KNEE_FORWARD) {
        g->q_min[2] = 0.0f;
        g->q_max[2] = (float)c;
    } else {
        g->q_min[2] = (float)-c;
        g->q_max[2] = 0.0f;
    }
    assert_int_equal(leg_geom_check(g), LEG_IK_OK);
}

typedef struct {
    uint32_t cases;
    uint32_t failures;
    uint32_t flagged; /* reachable, solved within the bound, yet flagged (rounding at a limit) */
    double worst_err;
} ik_stats_t;

/* Reachable goals: the foot of random joint angles inside the limits (kept 1e-4 rad away
 * from them). FK(IK(p)) must return p within 10 um and the angles must stay in the limits.
 * A flag other than SINGULAR on such a goal is counted: it can only come from rounding at a
 * joint limit next to the folded knee, and must stay a rare exception. */
static void reachable_run(uint64_t seed, uint32_t n, ik_stats_t *st)
{
    loco_rng_t r = {seed};
    leg_geom_t g;
    for (uint32_t i = 0; i < n; i++) {
        if ((i & 63u) == 0u) {
            random_geom(&r, &g, 0);
        }
        float q[3];
        for (int j = 0; j < 3; j++) {
            q[j] =
                (float)loco_rng_uniform(&r, (double)g.q_min[j] + 1e-4, (double)g.q_max[j] - 1e-4);
        }
        double p[3];
        loco_ref_fk(&g, q, p);
        float pf[3] = {(float)p[0], (float)p[1], (float)p[2]};
        float qs[3];
        leg_ik_status_t s = leg_ik_solve(&g, pf, qs);
        double back[3];
        loco_ref_fk(&g, qs, back);
        double e = loco_dist3(p, back);
        st->cases++;
        if (e > st->worst_err) {
            st->worst_err = e;
        }
        if ((s & (leg_ik_status_t)~LEG_IK_SINGULAR) != 0u) {
            st->flagged++;
        }
        if (e > TOL_M || (s & LEG_IK_INVALID_INPUT) != 0u) {
            if (st->failures < 5u) {
                print_message("reachable case %u (seed %llu): err %.3g m status 0x%02x q %g %g "
                              "%g\n",
                              (unsigned)i, (unsigned long long)seed, e, (unsigned)s, (double)q[0],
                              (double)q[1], (double)q[2]);
            }
            st->failures++;
        }
        check_finite_within_limits(&g, qs);
    }
}

/* Where the solver must put the foot for a goal p (double reference of the clamping rule):
 * along the ray from the hip, at the nearest distance in [max(r_near, t_cyl), r_far]. Returns
 * 0 when the ray misses the workspace. */
static int expected_clamp(const leg_geom_t *g, const double p[3], double out[3])
{
    double v[3] = {p[0] - g->hip[0], p[1] - g->hip[1], p[2] - g->hip[2]};
    double n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    double lt = g->thigh;
    double lc = g->calf;
    double d = g->abd_offset;
    double r_far = sqrt((lt + lc) * (lt + lc) + d * d);
    double r_near = sqrt((lt - lc) * (lt - lc) + d * d);
    /* distance from the hip Z axis (body x) per unit length along the ray */
    double rho_u = sqrt(v[1] * v[1] + v[2] * v[2]) / n;
    double t_lo = r_near;
    if (d != 0.0) {
        if (!(rho_u > 0.0)) {
            return 0; /* along the hip Z axis: never outside the offset cylinder */
        }
        if (fabs(d) / rho_u > t_lo) {
            t_lo = fabs(d) / rho_u;
        }
    }
    if (t_lo > r_far) {
        return 0;
    }
    double t = (n > r_far) ? r_far : ((n < t_lo) ? t_lo : n);
    for (int i = 0; i < 3; i++) {
        out[i] = g->hip[i] + v[i] / n * t;
    }
    return 1;
}

/* Unreachable goals (beyond the reach, or inside the minimum reach or the offset cylinder):
 * flagged, finite, within the limits, and the foot at the nearest reachable point on the ray.
 * Wide limits make that point reachable; a tight-limit pass then checks only the flags and
 * the limits. */
static void unreachable_run(uint64_t seed, uint32_t n, ik_stats_t *st)
{
    loco_rng_t r = {seed};
    leg_geom_t g;
    for (uint32_t i = 0; i < n; i++) {
        int wide = (i & 1u) == 0u;
        random_geom(&r, &g, wide);
        double u[3];
        double un;
        do {
            for (int j = 0; j < 3; j++) {
                u[j] = loco_rng_uniform(&r, -1.0, 1.0);
            }
            un = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        } while (un < 1e-3 || un > 1.0);
        double lt = g.thigh;
        double lc = g.calf;
        double d = g.abd_offset;
        double r_far = sqrt((lt + lc) * (lt + lc) + d * d);
        double r_near = sqrt((lt - lc) * (lt - lc) + d * d);
        double dist = (i % 3u == 0u) ? loco_rng_uniform(&r, 0.0, r_near * 0.98)
                                     : r_far * loco_rng_uniform(&r, 1.02, 50.0);
        double p[3];
        for (int j = 0; j < 3; j++) {
            p[j] = g.hip[j] + u[j] / un * dist;
        }
        float pf[3] = {to_float(p[0]), to_float(p[1]), to_float(p[2])};
        double pr[3] = {pf[0], pf[1], pf[2]};
        float qs[3];
        leg_ik_status_t s = leg_ik_solve(&g, pf, qs);
        check_finite_within_limits(&g, qs);
        st->cases++;
        int flagged = (s & (LEG_IK_CLAMPED_FAR | LEG_IK_CLAMPED_NEAR)) != 0u;
        double e = 0.0;
        double want[3] = {0.0, 0.0, 0.0};
        double back[3] = {0.0, 0.0, 0.0};
        if (wide && expected_clamp(&g, pr, want)) {
            loco_ref_fk(&g, qs, back);
            e = loco_dist3(want, back);
        }
        if (e > st->worst_err) {
            st->worst_err = e;
        }
        if (!flagged || e > TOL_M || (s & LEG_IK_INVALID_INPUT) != 0u) {
            if (st->failures < 5u) {
                print_message("unreachable case %u (seed %llu): err %.3g m status 0x%02x want "
                              "%.9g %.9g %.9g got %.9g %.9g %.9g\n",
                              (unsigned)i, (unsigned long long)seed, e, (unsigned)s, want[0],
                              want[1], want[2], back[0], back[1], back[2]);
            }
            st->failures++;
        }
    }
}

/* NaN, Inf and huge inputs, in every component mix, over random geometries. */
static void garbage_run(uint64_t seed, uint32_t n, ik_stats_t *st)
{
    static const float bad[] = {NAN,      INFINITY, -INFINITY, 1e30f, -1e30f, FLT_MAX,
                                -FLT_MAX, 1e-40f,   0.0f,      -0.0f, 1e-30f, 3.0e38f};
    const uint32_t nb = (uint32_t)(sizeof bad / sizeof bad[0]);
    loco_rng_t r = {seed};
    leg_geom_t g;
    for (uint32_t i = 0; i < n; i++) {
        random_geom(&r, &g, (int)(i & 1u));
        float p[3];
        int has_nonfinite = 0;
        int has_huge = 0;
        for (int j = 0; j < 3; j++) {
            uint64_t pick = loco_rng_next(&r);
            p[j] = ((pick & 3u) == 0u) ? (float)loco_rng_uniform(&r, -1.0, 1.0)
                                       : bad[(pick >> 8) % nb];
            has_nonfinite |= !isfinite(p[j]);
            has_huge |= isfinite(p[j]) && fabsf(p[j]) >= 1e30f;
        }
        float qs[3];
        leg_ik_status_t s = leg_ik_solve(&g, p, qs);
        check_finite_within_limits(&g, qs);
        st->cases++;
        int ok = 1;
        if (has_nonfinite) {
            ok = (s == LEG_IK_INVALID_INPUT);
        } else if (has_huge) {
            ok = (s & LEG_IK_CLAMPED_FAR) != 0u || (s & LEG_IK_SINGULAR) != 0u;
            /* far beyond reach: the foot points along the goal direction */
            float f[3];
            (void)leg_fk(&g, qs, f);
            double pd[3] = {p[0], p[1], p[2]};
            double want[3];
            if ((int)(i & 1u) == 1 && expected_clamp(&g, pd, want)) {
                double fd[3] = {f[0], f[1], f[2]};
                ok = ok && loco_dist3(fd, want) < TOL_M;
            }
        }
        if (!ok) {
            if (st->failures < 5u) {
                print_message("garbage case %u: p %g %g %g status 0x%02x\n", (unsigned)i,
                              (double)p[0], (double)p[1], (double)p[2], (unsigned)s);
            }
            st->failures++;
        }
    }
}

static void property_ik_million(void **state)
{
    (void)state;
    /* Host: 1,000,000 reachable + 150,000 unreachable + 50,000 garbage cases per run. */
    const uint32_t scale = (uint32_t)LEG_TEST_SCALE;
    static const uint64_t fixed[2] = {0x5eed0001ull, 0x5eed0002ull};
    ik_stats_t reach = {0u, 0u, 0u, 0.0};
    ik_stats_t unreach = {0u, 0u, 0u, 0.0};
    ik_stats_t garbage = {0u, 0u, 0u, 0.0};
    reachable_run(fixed[0], 350000u / scale, &reach);
    reachable_run(fixed[1], 350000u / scale, &reach);
    reachable_run(fresh_seed, 300000u / scale, &reach);
    unreachable_run(fixed[0], 50000u / scale, &unreach);
    unreachable_run(fixed[1], 50000u / scale, &unreach);
    unreachable_run(fresh_seed, 50000u / scale, &unreach);
    garbage_run(fixed[0], 25000u / scale, &garbage);
    garbage_run(fresh_seed, 25000u / scale, &garbage);
    print_message("ik property: fresh seed %llu\n", (unsigned long long)fresh_seed);
    print_message("ik property: reachable %u cases, worst FK(IK(p)) error %.3g um, %u failures, "
                  "%u flagged\n",
                  (unsigned)reach.cases, reach.worst_err * 1e6, (unsigned)reach.failures,
                  (unsigned)reach.flagged);
    print_message("ik property: unreachable %u cases, worst distance to the clamped point "
                  "%.3g um, %u failures\n",
                  (unsigned)unreach.cases, unreach.worst_err * 1e6, (unsigned)unreach.failures);
    print_message("ik property: NaN/Inf/huge %u cases, %u failures\n", (unsigned)garbage.cases,
                  (unsigned)garbage.failures);
    assert_int_equal(reach.failures, 0);
    assert_true(reach.flagged <= reach.cases / 10000u);
    assert_int_equal(unreach.failures, 0);
    assert_int_equal(garbage.failures, 0);
    assert_true(reach.cases >= 1000000u / scale);
}

static void straight_down_is_zero(void **state)
{
    (void)state;
    leg_geom_t g;
    leg_geom_default(&g);
    g.hip[0] = 0.1f;
    g.hip[1] = 0.05f;
    float foot[3] = {0.1f, 0.05f, -0.4f + 1e-7f};
    float q[3];
    leg_ik_status_t s = leg_ik_solve(&g, foot, q);
    assert_true((s & (leg_ik_status_t)~LEG_IK_SINGULAR) == 0u);
    assert_float_equal(q[0], 0.0f, 1e-5f);
    assert_float_equal(q[1], 0.0f, 2e-3f);
    assert_float_equal(q[2], 0.0f, 4e-3f);
}

static void signs_follow_kinematics_md(void **state)
{
    (void)state;
    leg_geom_t g;
    leg_geom_default(&g);
    g.q_min[0] = -3.14159265f;
    g.q_max[0] = 3.14159265f;
    g.q_min[1] = -3.14159265f;
    g.q_max[1] = 3.14159265f;
    float q[3];
    float f[3];
    /* Foot to the left (+y): hip Z positive (right-hand about +x). Lecture: atan2(gx, -gy). */
    float left[3] = {0.0f, 0.2f, -0.2f};
    assert_int_equal(leg_ik_solve(&g, left, q), LEG_IK_OK);
    assert_float_equal(q[0], atan2f(0.2f, 0.2f), 1e-5f);
    /* Foot ahead (+x) of the hip: hip X negative (positive swings back). */
    float ahead[3] = {0.15f, 0.0f, -0.3f};
    assert_int_equal(leg_ik_solve(&g, ahead, q), LEG_IK_OK);
    assert_true(q[1] < 0.0f);
    assert_true(q[2] > 0.0f);
    /* Knee forward: the knee lies ahead of the hip-foot line. */
    float k[3];
    assert_int_equal(leg_fk_knee(&g, q, k), LEG_IK_OK);
    assert_int_equal(leg_fk(&g, q, f), LEG_IK_OK);
    assert_true(k[0] > f[0] * (k[2] / f[2]));
    /* Knee backward mirrors the knee angle. */
    g.knee_dir = LEG_KNEE_BACKWARD;
    g.q_min[2] = -2.8f;
    g.q_max[2] = 0.0f;
    float qb[3];
    assert_int_equal(leg_ik_solve(&g, ahead, qb), LEG_IK_OK);
    assert_float_equal(qb[2], -q[2], 1e-5f);
    assert_true(qb[1] > q[1]);
    float kb[3];
    assert_int_equal(leg_fk_knee(&g, qb, kb), LEG_IK_OK);
    assert_true(kb[0] < f[0] * (kb[2] / f[2]));
}

static void each_failure_case_has_its_status(void **state)
{
    (void)state;
    leg_geom_t g;
    leg_geom_default(&g);
    g.calf = 0.15f; /* min reach 0.05 m */
    g.q_max[2] = 3.14159265f;
    float q[3];
    float f[3];
    float far[3] = {0.0f, 0.0f, -1.0f};
    assert_int_equal(leg_ik_solve(&g, far, q), LEG_IK_CLAMPED_FAR);
    (void)leg_fk(&g, q, f);
    assert_float_equal(f[2], -0.35f, 1e-5f);
    float near[3] = {0.0f, 0.0f, -0.01f};
    assert_int_equal(leg_ik_solve(&g, near, q), LEG_IK_CLAMPED_NEAR);
    (void)leg_fk(&g, q, f);
    assert_float_equal(f[2], -0.05f, 1e-5f);
    /* On the hip Z axis (body x through the hip): reachable, but hip Z is undefined. */
    float axis[3] = {0.3f, 0.0f, 0.0f};
    leg_ik_status_t s = leg_ik_solve(&g, axis, q);
    assert_int_equal(s, LEG_IK_SINGULAR | LEG_IK_JOINT_LIMIT); /* hip X beyond -2.0 */
    g.q_min[1] = -3.14159265f;
    s = leg_ik_solve(&g, axis, q);
    assert_int_equal(s, LEG_IK_SINGULAR);
    assert_float_equal(q[0], 0.0f, 0.0f);
    (void)leg_fk(&g, q, f);
    assert_float_equal(f[0], 0.3f, 1e-5f);
    assert_float_equal(f[2], 0.0f, 1e-5f);
    /* Joint limit: a goal far to the side needs more abduction than 0.8 rad. */
    g.q_min[1] = -2.0f;
    float side[3] = {0.0f, 0.3f, -0.05f};
    s = leg_ik_solve(&g, side, q);
    assert_int_equal(s, LEG_IK_JOINT_LIMIT);
    assert_float_equal(q[0], 0.8f, 0.0f);
    /* Goal exactly at the hip: no direction. */
    float hip[3] = {0.0f, 0.0f, 0.0f};
    s = leg_ik_solve(&g, hip, q);
    assert_true((s & LEG_IK_SINGULAR) != 0u && (s & LEG_IK_CLAMPED_NEAR) != 0u);
    check_finite_within_limits(&g, q);
    /* NaN / Inf goal: the safe pose, flagged. */
    float nan_goal[3] = {NAN, 0.0f, -0.2f};
    assert_int_equal(leg_ik_solve(&g, nan_goal, q), LEG_IK_INVALID_INPUT);
    assert_float_equal(q[0], 0.0f, 0.0f);
    assert_float_equal(q[2], 0.0f, 0.0f);
    float inf_goal[3] = {0.0f, INFINITY, -0.2f};
    assert_int_equal(leg_ik_solve(&g, inf_goal, q), LEG_IK_INVALID_INPUT);
    assert_string_equal(leg_ik_status_name(LEG_IK_INVALID_INPUT | LEG_IK_SINGULAR),
                        "invalid-input");
    assert_string_equal(leg_ik_status_name(LEG_IK_OK), "ok");
    assert_string_equal(leg_ik_status_name(LEG_IK_CLAMPED_FAR), "clamped-far");
}

static void bad_geometry_is_refused(void **state)
{
    (void)state;
    leg_geom_t g;
    float q[3] = {1.0f, 1.0f, 1.0f};
    float foot[3] = {0.0f, 0.0f, -0.3f};
    leg_geom_default(&g);
    g.thigh = NAN;
    assert_int_equal(leg_geom_check(&g), LEG_IK_INVALID_INPUT);
    assert_int_equal(leg_ik_solve(&g, foot, q), LEG_IK_INVALID_INPUT);
    assert_true(isfinite(q[0]) && isfinite(q[1]) && isfinite(q[2]));
    leg_geom_default(&g);
    g.calf = -0.1f;
    assert_int_equal(leg_geom_check(&g), LEG_IK_INVALID_INPUT);
    leg_geom_default(&g);
    g.q_min[2] = 1.0f;
    g.q_max[2] = 0.5f;
    assert_int_equal(leg_geom_check(&g), LEG_IK_INVALID_INPUT);
    leg_geom_default(&g);
    g.knee_dir = (leg_knee_dir_t)0;
    assert_int_equal(leg_geom_check(&g), LEG_IK_INVALID_INPUT);
    assert_int_equal(leg_ik_solve(NULL, foot, q), LEG_IK_INVALID_INPUT);
    assert_int_equal(leg_ik_solve(&g, NULL, q), LEG_IK_INVALID_INPUT);
    float f[3];
    leg_geom_default(&g);
    float qn[3] = {0.0f, NAN, 0.0f};
    assert_int_equal(leg_fk(&g, qn, f), LEG_IK_INVALID_INPUT);
    assert_true(isfinite(f[0]) && isfinite(f[1]) && isfinite(f[2]));
    float qo[3] = {0.0f, 0.0f, -0.5f};
    assert_int_equal(leg_fk(&g, qo, f), LEG_IK_JOINT_LIMIT);
}

int main(int argc, char **argv)
{
    (void)argc;
    (void)argv;
#if LOCO_HOST
    /* One fresh seed per run, printed so a failure can be replayed with --seed N. */
    fresh_seed = (uint64_t)time(NULL) * 2654435761ull ^ (uint64_t)clock();
    for (int i = 1; i + 1 < argc; i++) {
        if (strcmp(argv[i], "--seed") == 0) {
            fresh_seed = strtoull(argv[i + 1], NULL, 0);
        }
    }
#endif
    print_message("test_leg_ik: fresh seed %llu\n", (unsigned long long)fresh_seed);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(straight_down_is_zero),
        cmocka_unit_test(signs_follow_kinematics_md),
        cmocka_unit_test(each_failure_case_has_its_status),
        cmocka_unit_test(bad_geometry_is_refused),
        cmocka_unit_test(property_ik_million),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
