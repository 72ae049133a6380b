/* The HAL receive ring under a real producer thread and a real consumer thread: nothing is
 * lost without being counted, nothing arrives twice, out of order or torn. */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <pthread.h>
#include <sched.h>
#include <string.h>

#include "hal.h"

#define N_FRAMES 300000u

static hal_rx_ring_t R;
static atomic_bool done;

static void *producer(void *arg)
{
    uint32_t *pushed = arg; /* refused attempts */
    proto_frame_t f;
    memset(&f, 0, sizeof f);
    f.len = 8;
    for (uint32_t i = 0; i < N_FRAMES; i++) {
        f.id = i & 0x7FFu;
        memcpy(f.data, &i, 4);
        uint32_t inv = ~i;
        memcpy(f.data + 4, &inv, 4);
        /* Retry while full, so every frame crosses the ring while the consumer drains it;
         * each refused attempt must be counted as an overflow. */
        while (!hal_rx_ring_push(&R, &f, (uint64_t)i)) {
            (*pushed)++;
            (void)sched_yield();
        }
    }
    atomic_store(&done, true);
    return NULL;
}

static void spsc_threads(void **state)
{
    (void)state;
    hal_rx_ring_init(&R);
    atomic_init(&done, false);
    uint32_t pushed = 0;
    pthread_t th;
    assert_int_equal(pthread_create(&th, NULL, producer, &pushed), 0);
    uint32_t got = 0, torn = 0, order = 0;
    int64_t last = -1;
    hal_rx_entry_t e;
    for (;;) {
        bool fin = atomic_load(&done);
        while (hal_rx_ring_pop(&R, &e)) {
            uint32_t a, b;
            memcpy(&a, e.frame.data, 4);
            memcpy(&b, e.frame.data + 4, 4);
            torn += (b != ~a || e.t_us != a || e.frame.id != (a & 0x7FFu)) ? 1u : 0u;
            order += ((int64_t)a != last + 1) ? 1u : 0u; /* every frame, in order */
            last = a;
            got++;
        }
        if (fin) {
            break;
        }
    }
    assert_int_equal(pthread_join(th, NULL), 0);
    while (hal_rx_ring_pop(&R, &e)) {
        got++;
    }
    print_message("sent %u, received %u, refused while full %u, overflow counter %u\n", N_FRAMES,
                  (unsigned)got, (unsigned)pushed, (unsigned)hal_rx_ring_overflow(&R));
    assert_int_equal(torn, 0);
    assert_int_equal(order, 0);
    assert_int_equal(got, N_FRAMES);
    assert_int_equal(hal_rx_ring_overflow(&R), pushed);
}

/* Single-threaded: capacity, overflow counter, wrap of the free-running indices. */
static void capacity_and_wrap(void **state)
{
    (void)state;
    hal_rx_ring_init(&R);
    atomic_store(&R.head, UINT32_MAX - 5u); /* indices about to wrap */
    atomic_store(&R.tail, UINT32_MAX - 5u);
    proto_frame_t f;
    memset(&f, 0, sizeof f);
    for (unsigned i = 0; i < HAL_RX_RING_CAPACITY; i++) {
        f.id = i;
        assert_true(hal_rx_ring_push(&R, &f, i));
    }
    assert_false(hal_rx_ring_push(&R, &f, 99));
    assert_int_equal(hal_rx_ring_overflow(&R), 1);
    hal_rx_entry_t e;
    for (unsigned i = 0; i < HAL_RX_RING_CAPACITY; i++) {
        assert_true(hal_rx_ring_pop(&R, &e));
        assert_int_equal(e.frame.id, i);
    }
    assert_false(hal_rx_ring_pop(&R, &e));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(capacity_and_wrap),
        cmocka_unit_test(spsc_threads),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
