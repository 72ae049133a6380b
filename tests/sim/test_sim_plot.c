/* Footfall analysis and plots on synthetic input: the measured trigger and duty of a leg whose
 * stages are known, support bars wrapped around the cycle, and the SVG written. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "legproto.h"
#include "simfootfall.h"
#include "simplot.h"

#define assert_near(a, b, eps) assert_near_at((a), (b), (eps), __FILE__, __LINE__)
static void assert_near_at(double a, double b, double eps, const char *file, int line)
{
    if (!(fabs(a - b) <= eps)) {
        fail_msg("%s:%d: %.12g != %.12g (tolerance %g)", file, line, a, b, eps);
    }
}

static void test_support_wraps(void **state)
{
    (void)state;
    static plot_footfall_t p;
    memset(&p, 0, sizeof p);
    p.x_from = 0.0;
    p.x_to = 1.0;
    p.n_rows = 1;
    /* trigger .25, duty .75: support from .5 to 1.25, drawn as [.5, 1) and [0, .25) */
    assert_true(plot_add_support(&p, 0, 0.5, 1.25, true));
    assert_int_equal(p.rows[0].n_bars, 2);
    assert_near(p.rows[0].bar_from[0], 0.0, 1e-12);
    assert_near(p.rows[0].bar_to[0], 0.25, 1e-12);
    assert_near(p.rows[0].bar_from[1], 0.5, 1e-12);
    assert_near(p.rows[0].bar_to[1], 1.0, 1e-12);
    assert_true(plot_add_support(&p, 0, 3.1, 3.4, true)); /* whole cycles are dropped */
    assert_near(p.rows[0].bar_from[2], 0.1, 1e-9);
    assert_near(p.rows[0].bar_to[2], 0.4, 1e-9);
    assert_true(plot_add_support(&p, 0, 0.0, 1.0, true));
    assert_near(p.rows[0].bar_to[3] - p.rows[0].bar_from[3], 1.0, 1e-12);
}

/* A leg that lifts at gait phase .3 and is in support 60 % of a 0.5 s cycle, reported every
 * 5 ms, with the clock broadcast every 10 ms: the analysis finds .3 and .6 within half a
 * report period (0.01 cycle). */
static void test_footfall_measured(void **state)
{
    (void)state;
    static ff_t ff;
    static plot_footfall_t p;
    memset(&p, 0, sizeof p);
    ff_init(&ff, 2, 1.0, 5.0, &p);
    const double rate = 2.0;
    for (int k = 0; k <= 6000; k++) {
        double t = k * 0.001;
        double phase = fmod(rate * t, 1.0);
        proto_frame_t f;
        if (k % 10 == 0) {
            proto_gait_clock_t c = {(float)(round(phase * 65536.0) / 65536.0), (float)rate,
                                    (uint16_t)k, 3, PROTO_CLOCK_RUN};
            if (c.phase >= 1.0f) {
                c.phase = 0.0f;
            }
            assert_int_equal(proto_pack_gait_clock(&c, &f), PROTO_OK);
            ff_feed(&ff, &f, t);
        }
        if (k % 5 == 0) {
            for (int leg = 0; leg < 2; leg++) {
                double trig = leg == 0 ? 0.3 : 0.8;
                double s = fmod(phase - trig + 1.0, 1.0);
                proto_leg_state_t ls = {{0.0f, 0.0f, 0.0f},
                                        PROTO_STATE_WALKING,
                                        s < 0.4 ? PROTO_STAGE_TRANSFER : PROTO_STAGE_SUPPORT,
                                        0,
                                        0};
                assert_int_equal(proto_pack_leg_state((uint8_t)(leg + 1), &ls, &f), PROTO_OK);
                ff_feed(&ff, &f, t + 0.0002);
            }
        }
    }
    ff_finish(&ff);
    double tr, du;
    assert_true(ff_leg_result(&ff, 0, &tr, &du));
    assert_near(tr, 0.3, 0.01);
    assert_near(du, 0.6, 0.01);
    assert_true(ff_leg_result(&ff, 1, &tr, &du));
    assert_near(tr, 0.8, 0.01);
    assert_near(du, 0.6, 0.01);
    assert_true(ff.legs[0].n_lift >= 7);
    /* the plot got the bars (time axis) and the cycle marks */
    assert_true(p.rows[0].n_bars >= 7);
    assert_true(p.n_marks >= 7);
    assert_true(p.rows[0].n_lifts >= 7);
    char path[] = "/tmp/test_sim_plot.XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    (void)snprintf(p.title, sizeof p.title, "a <test> & more");
    (void)snprintf(p.rows[0].name, sizeof p.rows[0].name, "LH");
    p.rows[0].trigger = 0.3;
    p.rows[0].duty = 0.6;
    assert_true(plot_footfall_svg(&p, path));
    FILE *fp = fopen(path, "r");
    assert_non_null(fp);
    static char buf[1 << 16];
    size_t n = fread(buf, 1, sizeof buf - 1, fp);
    buf[n] = '\0';
    (void)fclose(fp);
    assert_non_null(strstr(buf, "a &lt;test&gt; &amp; more"));
    assert_non_null(strstr(buf, ">.3  .6</text>"));
    p.rows[0].trigger = 0.998; /* phases wrap: .998 reads .0 */
    p.rows[0].duty = 1.0;
    assert_true(plot_footfall_svg(&p, path));
    fp = fopen(path, "r");
    assert_non_null(fp);
    n = fread(buf, 1, sizeof buf - 1, fp);
    buf[n] = '\0';
    (void)fclose(fp);
    (void)remove(path);
    assert_non_null(strstr(buf, ">.0  1.0</text>"));
    assert_non_null(strstr(buf, "</svg>\n"));
    /* the report before the first clock, and a leg with no step, have no result */
    ff_init(&ff, 1, 0.0, 1.0, NULL);
    assert_false(ff_leg_result(&ff, 0, &tr, &du));
    assert_true(isnan(ff_phase_at(&ff, 0.5)));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_support_wraps),
        cmocka_unit_test(test_footfall_measured),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
