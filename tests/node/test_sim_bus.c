#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <string.h>

#include "sim_bus.h"

typedef struct rx_log {
    proto_frame_t f[64];
    uint64_t t[64];
    unsigned n;
} rx_log_t;

static void on_rx(void *user, const proto_frame_t *f, uint64_t t_us)
{
    rx_log_t *l = user;
    if (l->n < 64) {
        l->f[l->n] = *f;
        l->t[l->n] = t_us;
    }
    l->n++;
}

static proto_frame_t frame(uint32_t id, uint8_t len, uint8_t fill)
{
    proto_frame_t f;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.len = len;
    memset(f.data, fill, len);
    return f;
}

/* Exact stuffing never exceeds the worst case, and a frame of alternating bits has none. */
static void frame_bits_exact_within_worst(void **state)
{
    (void)state;
    sim_bus_t *bus = test_malloc(sizeof *bus);
    sim_bus_init(bus, 1000000u, SIM_BITS_EXACT, 1u);
    for (int i = 0; i < 20000; i++) {
        proto_frame_t f = frame((uint32_t)(sim_bus_random(bus) * 2048.0), 0, 0);
        f.len = (uint8_t)(sim_bus_random(bus) * 9.0);
        for (unsigned b = 0; b < f.len && b < PROTO_FRAME_MAX_LEN; b++) {
            f.data[b] = (uint8_t)(sim_bus_random(bus) * 256.0);
        }
        if (i & 1) {
            f.flags = PROTO_FRAME_EXT;
            f.id = (uint32_t)(sim_bus_random(bus) * 536870912.0);
        }
        uint32_t ex = sim_frame_bits_exact(&f);
        uint32_t wc = sim_frame_bits_worst(&f);
        uint32_t nostuff = (f.flags ? 64u : 44u) + 8u * f.len + 3u;
        assert_true(ex <= wc);
        assert_true(ex >= nostuff);
    }
    proto_frame_t z = frame(0, 8, 0x00);
    assert_int_equal(sim_frame_bits_worst(&z), 135);
    proto_frame_t e = frame(0, 0, 0);
    e.flags = PROTO_FRAME_EXT;
    assert_int_equal(sim_frame_bits_worst(&e), 80);
    /* 0x555 then alternating data: few stuff bits; all-zero id and data: many. */
    proto_frame_t a = frame(0x555, 8, 0x55);
    proto_frame_t b = frame(0x000, 8, 0x00);
    assert_true(sim_frame_bits_exact(&a) < sim_frame_bits_exact(&b));
    test_free(bus);
}

/* Lower ids win arbitration; a frame takes its bit time; the sender does not hear itself. */
static void arbitration_and_timing(void **state)
{
    (void)state;
    sim_bus_t *bus = test_malloc(sizeof *bus);
    rx_log_t *log = test_calloc(1, sizeof *log);
    sim_bus_init(bus, 1000000u, SIM_BITS_WORST, 7u);
    sim_port_t *a = sim_bus_attach(bus, NULL, NULL, 0);
    sim_port_t *b = sim_bus_attach(bus, NULL, NULL, 0);
    sim_port_t *r = sim_bus_attach(bus, on_rx, log, 0);
    hal_t ha = sim_port_hal(a), hb = sim_port_hal(b);
    proto_frame_t fa = frame(0x300, 8, 1), fb = frame(0x080, 8, 2);
    assert_int_equal(ha.ops->can_send(ha.ctx, &fa), HAL_OK);
    assert_int_equal(hb.ops->can_send(hb.ctx, &fb), HAL_OK);
    sim_bus_run_until(bus, 1000);
    assert_int_equal(log->n, 2);
    assert_int_equal(log->f[0].id, 0x080);
    assert_int_equal(log->f[1].id, 0x300);
    assert_int_equal(log->t[0], 135);
    assert_int_equal(log->t[1], 270);
    assert_int_equal(r->stats.rx_delivered, 2);
    /* Filters: only 0x080 passes. */
    hal_t hr = sim_port_hal(r);
    hal_can_filter_t flt = {0x080, 0x7FF, false};
    assert_int_equal(hr.ops->can_set_filters(hr.ctx, &flt, 1), HAL_OK);
    assert_int_equal(ha.ops->can_send(ha.ctx, &fa), HAL_OK);
    assert_int_equal(hb.ops->can_send(hb.ctx, &fb), HAL_OK);
    sim_bus_run_until(bus, 2000);
    assert_int_equal(log->n, 3);
    assert_int_equal(r->stats.rx_filtered, 1);
    /* A full TX queue is reported, not hidden. */
    int rc = HAL_OK;
    unsigned queued = 0;
    for (unsigned i = 0; i < 2 * SIM_TX_QUEUE && rc == HAL_OK; i++) {
        rc = ha.ops->can_send(ha.ctx, &fa);
        queued += rc == HAL_OK;
    }
    assert_int_equal(rc, HAL_EAGAIN);
    assert_true(queued >= SIM_TX_QUEUE - 2u);
    sim_port_set_can_state(a, HAL_CAN_BUS_OFF);
    assert_int_equal(ha.ops->can_send(ha.ctx, &fa), HAL_ENETDOWN);
    test_free(log);
    test_free(bus);
}

/* Loss and duplication rates come out near their settings; foreign load near its target. */
static void faults_and_foreign_load(void **state)
{
    (void)state;
    sim_bus_t *bus = test_malloc(sizeof *bus);
    rx_log_t *log = test_calloc(1, sizeof *log);
    sim_bus_init(bus, 1000000u, SIM_BITS_EXACT, 11u);
    sim_port_t *a = sim_bus_attach(bus, NULL, NULL, 0);
    (void)sim_bus_attach(bus, on_rx, log, 0);
    sim_faults_t fl = {0, 0, 0.3, 0, 0.1, 0.0};
    sim_port_set_faults(a, &fl);
    hal_t ha = sim_port_hal(a);
    for (unsigned i = 0; i < 10000; i++) {
        proto_frame_t f = frame(0x100, 4, (uint8_t)i);
        assert_int_equal(ha.ops->can_send(ha.ctx, &f), HAL_OK);
        sim_bus_run_until(bus, (uint64_t)(i + 1u) * 1000u);
    }
    double got = (double)log->n / 10000.0; /* (1 - 0.3) * (1 + 0.1) = 0.77 */
    assert_true(got > 0.74 && got < 0.80);
    sim_bus_set_foreign_load(bus, 0.9);
    uint64_t busy0 = bus->busy_ns, t0 = bus->now_ns;
    sim_bus_run_until(bus, 20000000u);
    double load = (double)(bus->busy_ns - busy0) / (double)(bus->now_ns - t0);
    print_message("foreign load %.3f\n", load);
    assert_true(load > 0.85 && load < 0.95);
    test_free(log);
    test_free(bus);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(frame_bits_exact_within_worst),
        cmocka_unit_test(arbitration_and_timing),
        cmocka_unit_test(faults_and_foreign_load),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
