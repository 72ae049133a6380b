#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>

#include "node_harness.h"

static harness_t H;

static void clean_bus(void **state)
{
    (void)state;
    harness_t *h = &H;
    h_init(h, 4, 4, 100, 50, 1);
    assert_true(h_start(h, PROTO_GAIT_TROT, 2.0, 1000000));
    h_measure(h, true);
    h_run(h, 5000000);
    node_status_t s = h_status(h, 0);
    print_message("clean: rms %.6f max %.6f step %.5f limited %u state %d gait %d tr %u\n",
                  h_rms(h), h->err_max, (double)h->step_max, h->limited_ticks, s.state, s.gait,
                  s.transitions);
    assert_true(h_rms(h) < 0.001);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(clean_bus),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
