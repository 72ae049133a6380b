/* World kinematics: a rigid fit that recovers body motion from the feet, slip measured as
 * the residual, and the stability margin of the support polygon. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>

#include "simworld.h"

/* cmocka 1.1's assert_float_equal works in float; the tools compute in double. */
#define assert_near(a, b, eps) assert_near_at((a), (b), (eps), __FILE__, __LINE__)
static void assert_near_at(double a, double b, double eps, const char *file, int line)
{
    if (!(fabs(a - b) <= eps)) {
        fail_msg("%s:%d: %.12g != %.12g (tolerance %g)", file, line, a, b, eps);
    }
}

static void test_hull_margin(void **state)
{
    (void)state;
    double xs[] = {1.0, -1.0, -1.0, 1.0, 0.0};
    double ys[] = {1.0, 1.0, -1.0, -1.0, 0.2};
    assert_near(world_hull_margin(xs, ys, 5, 0.0, 0.0), 1.0, 1e-12);
    assert_near(world_hull_margin(xs, ys, 4, 0.5, 0.0), 0.5, 1e-12);
    assert_near(world_hull_margin(xs, ys, 4, 3.0, 0.0), -2.0, 1e-12);
    /* a triangle with the origin outside by 0.5 */
    double tx[] = {0.5, 2.0, 0.5};
    double ty[] = {-1.0, 0.0, 1.0};
    assert_near(world_hull_margin(tx, ty, 3, 0.0, 0.0), -0.5, 1e-12);
    /* two feet: minus the distance to the segment */
    assert_near(world_hull_margin(tx, ty, 2, 0.0, -1.0), -0.5, 1e-12);
    assert_true(world_hull_margin(xs, ys, 0, 0.0, 0.0) < -1e8);
}

/* Feet fixed on the ground while the body moves along an arc: the fit must follow the body
 * exactly and measure no slip. */
static void test_rigid_motion_recovered(void **state)
{
    (void)state;
    static const double ground[4][2] = {{0.3, 0.2}, {0.3, -0.2}, {-0.3, 0.2}, {-0.3, -0.2}};
    world_t w;
    world_init(&w, 4, 0.3, 0.001);
    double vx = 0.4, wz = 0.5, dt = 0.001;
    for (int k = 0; k <= 1000; k++) {
        double t = k * dt;
        double yaw = wz * t;
        double bx = vx / wz * sin(yaw), by = vx / wz * (1.0 - cos(yaw));
        double feet[4][3];
        for (int i = 0; i < 4; i++) {
            double dx = ground[i][0] - bx, dy = ground[i][1] - by;
            feet[i][0] = cos(yaw) * dx + sin(yaw) * dy;
            feet[i][1] = -sin(yaw) * dx + cos(yaw) * dy;
            feet[i][2] = -0.3;
        }
        assert_true(world_step(&w, t, (const double(*)[3])feet));
        if (k == 0) {
            assert_near(w.margin, 0.2, 1e-9);
        }
    }
    assert_near(w.yaw, 0.5, 1e-9);
    assert_near(w.x, 0.8 * sin(0.5), 1e-9);
    assert_near(w.y, 0.8 * (1.0 - cos(0.5)), 1e-9);
    assert_near(w.vx, 0.4, 1e-6);
    assert_near(w.wz, 0.5, 1e-6);
    for (int i = 0; i < 4; i++) {
        assert_true(w.legs[i].slip_max < 1e-9);
    }
    assert_true(w.margin < 0.0); /* the body has walked off its feet */
}

/* One foot of four drags 10 mm while the others stay: slip shows up on it, and the finished
 * step records it; a lifted foot is not in contact and flight keeps the velocity. */
static void test_slip_and_flight(void **state)
{
    (void)state;
    double feet[4][3] = {
        {0.3, 0.2, -0.3}, {0.3, -0.2, -0.3}, {-0.3, 0.2, -0.3}, {-0.3, -0.2, -0.3}};
    world_t w;
    world_init(&w, 4, 0.3, 0.001);
    for (int k = 0; k <= 100; k++) {
        feet[0][0] = 0.3 + 0.0001 * k;
        assert_true(world_step(&w, k * 0.001, (const double(*)[3])feet));
    }
    assert_true(w.legs[0].slip_max > 0.006);
    assert_true(w.legs[1].slip_max > 0.0005); /* the fit spreads the error over all feet */
    feet[0][2] = -0.25;
    assert_true(world_step(&w, 0.101, (const double(*)[3])feet));
    assert_false(w.legs[0].contact);
    assert_int_equal(w.legs[0].steps, 1);
    assert_true(w.legs[0].last_step_slip > 0.006);
    assert_int_equal(w.in_contact, 3);
    /* all feet up: ballistic, velocity kept */
    for (int i = 0; i < 4; i++) {
        feet[i][2] = -0.2;
    }
    double vx = w.vx;
    double x0 = w.x;
    assert_true(world_step(&w, 0.102, (const double(*)[3])feet));
    assert_true(world_step(&w, 0.103, (const double(*)[3])feet));
    assert_int_equal(w.in_contact, 0);
    assert_near(w.x - x0, 2 * 0.001 * vx, 1e-9);
    feet[2][0] = NAN;
    assert_false(world_step(&w, 0.104, (const double(*)[3])feet));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hull_margin),
        cmocka_unit_test(test_rigid_motion_recovered),
        cmocka_unit_test(test_slip_and_flight),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
