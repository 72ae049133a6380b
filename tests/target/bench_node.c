/* Cost of the node core's hot paths: one IK solve, and one node tick while walking steadily
 * and during a gait transition (walk -> trot). On the Cortex-M4F under qemu -icount the
 * figures are instruction counts (the goal: <= 3,000 instructions per 1 kHz tick); on the host
 * nanoseconds. Peer measured in the same run: the libm calls an IK solve is built from
 * (acosf + atan2f + sqrtf). Prints figures; asserts only that the node really walked and
 * really changed gait, never a figure. */
#if !defined(LEG_TARGET) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L /* clock_gettime on the host */
#endif
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "bench_common.h"
#include "leg_ik.h"
#include "legproto.h"
#include "node.h"

#define ITERATIONS (100000 / LEG_TEST_SCALE) /* 2,000 on the target, 100,000 on the host */

static volatile float sink;

static void ik_solve_cost(void **state)
{
    (void)state;
    leg_geom_t g;
    leg_geom_default(&g);
    uint64_t overhead = bench_overhead();

    /* Peer: the three libm calls of one solve, on the same spread of arguments. */
    uint64_t t0 = bench_now();
    for (int i = 0; i < ITERATIONS; i++) {
        float a = (float)(i % 97) * 0.01f - 0.48f;
        sink = acosf(a) + atan2f(a, 0.3f) + sqrtf(0.1f + a * a);
    }
    uint64_t trio = bench_units(bench_now() - t0 - overhead);

    /* Foot goals on a grid through the reachable workspace below the hip. */
    uint32_t ok = 0;
    float q[3];
    t0 = bench_now();
    for (int i = 0; i < ITERATIONS; i++) {
        float foot[3] = {(float)(i % 21) * 0.01f - 0.10f, (float)(i % 11) * 0.01f - 0.05f,
                         -0.25f - (float)(i % 7) * 0.015f};
        if (leg_ik_solve(&g, foot, q) == LEG_IK_OK) {
            ok++;
        }
        sink = q[0];
    }
    uint64_t ik = bench_units(bench_now() - t0 - overhead);
    print_message("bench_node: leg_ik_solve              %8lu %s/call (%d calls, %lu reached)\n",
                  (unsigned long)(ik / ITERATIONS), BENCH_UNIT, ITERATIONS, (unsigned long)ok);
    print_message("bench_node: acosf+atan2f+sqrtf (peer) %8lu %s/call\n",
                  (unsigned long)(trio / ITERATIONS), BENCH_UNIT);
    print_message("bench_node: ratio ik / libm trio      %8.2f\n",
                  trio > 0 ? (double)ik / (double)trio : 0.0);
    assert_true(ok > (uint32_t)ITERATIONS / 2u); /* the grid lies in the workspace */
}

/* Telemetry packing: what a tick that sends LEG_STATE and FOOT adds to a quiet one. */
static void telemetry_pack_cost(void **state)
{
    (void)state;
    uint64_t overhead = bench_overhead();
    proto_frame_t f;
    uint32_t ok = 0;
    uint64_t t0 = bench_now();
    for (int i = 0; i < ITERATIONS; i++) {
        proto_leg_state_t m = {{0.1f * (float)(i % 7), -0.5f, 1.2f}, 3, 1, 0, 0};
        ok += proto_pack_leg_state(1, &m, &f) == PROTO_OK;
    }
    uint64_t leg = bench_units(bench_now() - t0 - overhead);
    t0 = bench_now();
    for (int i = 0; i < ITERATIONS; i++) {
        proto_foot_t m = {0.05f, 0.1f * (float)(i % 3), -0.3f, 1, 0.25f};
        ok += proto_pack_foot(1, &m, &f) == PROTO_OK;
    }
    uint64_t foot = bench_units(bench_now() - t0 - overhead);
    t0 = bench_now();
    proto_gait_clock_t gc;
    for (int i = 0; i < ITERATIONS; i++) {
        proto_gait_clock_t m = {0.001f * (float)(i % 997), 1.0f, (uint16_t)i, 1, 1};
        ok += proto_pack_gait_clock(&m, &f) == PROTO_OK;
        ok += proto_unpack_gait_clock(&f, &gc) == PROTO_OK;
    }
    uint64_t clock = bench_units(bench_now() - t0 - overhead);
    print_message("bench_node: proto_pack_leg_state      %8lu %s/call\n",
                  (unsigned long)(leg / ITERATIONS), BENCH_UNIT);
    print_message("bench_node: proto_pack_foot           %8lu %s/call\n",
                  (unsigned long)(foot / ITERATIONS), BENCH_UNIT);
    print_message("bench_node: gait clock pack+unpack    %8lu %s/call\n",
                  (unsigned long)(clock / ITERATIONS), BENCH_UNIT);
    assert_int_equal(ok, 4u * (uint32_t)ITERATIONS);
}

/* A HAL that accepts everything and does nothing: only the core's cost is measured. */
static uint32_t sent;
static int stub_send(void *ctx, const proto_frame_t *f)
{
    (void)ctx;
    (void)f;
    sent++;
    return HAL_OK;
}
static int stub_joint_write(void *ctx, const float q[HAL_JOINTS])
{
    (void)ctx;
    sink = q[0];
    return HAL_OK;
}
static int stub_joint_enable(void *ctx, bool on)
{
    (void)ctx;
    (void)on;
    return HAL_OK;
}
static hal_can_state_t stub_state(void *ctx, hal_can_counters_t *cnt)
{
    (void)ctx;
    if (cnt != NULL) {
        cnt->tec = 0;
        cnt->rec = 0;
    }
    return HAL_CAN_ERROR_ACTIVE;
}

static const hal_ops_t stub_ops = {
    .can_send = stub_send,
    .can_get_state = stub_state,
    .joint_enable = stub_joint_enable,
    .joint_write = stub_joint_write,
};

static node_t bench_node_storage;

/* Tick cost over a window: mean and worst, counts already in the unit. */
typedef struct window {
    uint64_t sum;
    uint64_t worst;
    uint32_t ticks;
    uint32_t transition_ticks;
    uint64_t transition_worst;
    uint64_t worst_quiet;  /* worst tick that received no frame */
    uint64_t worst_silent; /* worst tick that neither received nor sent a frame */
} window_t;

static void feed(node_t *n, const proto_frame_t *f, uint64_t t_us)
{
    assert_true(node_on_frame(n, f, t_us));
}

static void node_tick_cost(void **state)
{
    (void)state;
    node_t *n = &bench_node_storage;
    const hal_t hal = {&stub_ops, NULL};
    node_config_t cfg;
    node_config_default(&cfg, 1, 0, 4);
    assert_int_equal(node_init(n, &hal, &cfg, 0), HAL_OK);
    uint64_t overhead = bench_overhead();
#ifdef LEG_TARGET
    leg_target_stack_paint();
#endif
#ifdef LEG_BENCH_PROFILE
    leg_target_profile_start(3989u); /* prime: no lock-step with the tick; ~8000 samples */
#endif

    const uint32_t warmup_ms = 3000u;
    const uint32_t steady_ms = 2000u;
    const uint32_t switch_ms = warmup_ms + steady_ms;
    const uint32_t end_ms = switch_ms + 4000u;
    const float rate = 1.0f; /* gait cycles per second */
    window_t steady = {0};
    window_t change = {0};
    uint16_t seq = 0;
    bool walked = false;
    uint32_t transition_started_ms = 0;
    uint32_t transitions_before = 0;
    for (uint32_t ms = 0; ms < end_ms; ms++) {
        uint64_t t_us = (uint64_t)ms * 1000u;
        proto_frame_t f;
        bool fed = ms % 10u == 0u || ms % 100u == 5u;
        if (ms % 10u == 0u) { /* GAIT_CLOCK at 100 Hz */
            proto_gait_clock_t gc;
            float phase = rate * (float)ms / 1000.0f;
            gc.phase = phase - floorf(phase);
            gc.phase_rate = rate;
            gc.seq = seq++;
            gc.gait = ms < switch_ms ? PROTO_GAIT_WALK : PROTO_GAIT_TROT;
            gc.mode = PROTO_CLOCK_RUN;
            assert_int_equal(proto_pack_gait_clock(&gc, &f), PROTO_OK);
            feed(n, &f, t_us);
        }
        if (ms % 100u == 5u) { /* MOTION at 10 Hz */
            proto_motion_t m = {0.15f, 0.0f, 0.0f, 0.0f, 0.04f};
            assert_int_equal(proto_pack_motion(&m, &f), PROTO_OK);
            feed(n, &f, t_us);
        }
        if (ms == 200u) {
            proto_node_cmd_t c = {PROTO_CMD_START};
            assert_int_equal(proto_pack_node_cmd(0, &c, &f), PROTO_OK);
            feed(n, &f, t_us);
        }
        uint32_t sent_before = sent;
        uint64_t t0 = bench_now();
        node_tick(n, t_us);
        uint64_t dt = bench_now() - t0;
        bool sent_any = sent != sent_before;
        dt = bench_units(dt > overhead ? dt - overhead : 0u);
        node_status_t st;
        node_get_status(n, &st);
        window_t *w = NULL;
        if (ms >= warmup_ms && ms < switch_ms) {
            w = &steady;
            walked = walked || st.state == NODE_WALKING;
        } else if (ms >= switch_ms) {
            w = &change;
        }
        if (ms + 1u == switch_ms) {
            transitions_before = st.transitions;
        }
        if (ms >= switch_ms && transition_started_ms == 0u && st.transitions > transitions_before) {
            transition_started_ms = ms - switch_ms + 1u; /* 1: in the switch's own tick */
        }
        if (w != NULL) {
            if (!fed) {
                w->worst_quiet = dt > w->worst_quiet ? dt : w->worst_quiet;
            }
            if (!fed && !sent_any) {
                w->worst_silent = dt > w->worst_silent ? dt : w->worst_silent;
            }
            w->sum += dt;
            w->ticks++;
            w->worst = dt > w->worst ? dt : w->worst;
            if ((st.flags & NODE_FLAG_TRANSITION) != 0u) {
                w->transition_ticks++;
                w->transition_worst = dt > w->transition_worst ? dt : w->transition_worst;
            }
        }
    }
#ifdef LEG_BENCH_PROFILE
    leg_target_profile_stop();
    leg_target_profile_dump();
#endif
    node_status_t st;
    node_get_status(n, &st);
    print_message("bench_node: node_tick, walking        mean %6lu  worst %6lu %s (%lu ticks; "
                  "worst without a received frame %lu, without any frame in or out %lu)\n",
                  (unsigned long)(steady.sum / steady.ticks), (unsigned long)steady.worst,
                  BENCH_UNIT, (unsigned long)steady.ticks, (unsigned long)steady.worst_quiet,
                  (unsigned long)steady.worst_silent);
    print_message(
        "bench_node: node_tick, walk -> trot   mean %6lu  worst %6lu %s (%lu ticks "
        "after the switch; transition started in tick %lu of them; %lu flagged in "
        "transition, worst of those %lu; worst without a received frame %lu, without any frame "
        "in or out %lu)\n",
        (unsigned long)(change.sum / change.ticks), (unsigned long)change.worst, BENCH_UNIT,
        (unsigned long)change.ticks, (unsigned long)transition_started_ms,
        (unsigned long)change.transition_ticks, (unsigned long)change.transition_worst,
        (unsigned long)change.worst_quiet, (unsigned long)change.worst_silent);
#ifdef LEG_TARGET
    print_message("bench_node: goal <= 3000 instructions per tick: walking mean %lu%%, "
                  "worst tick of the transition %lu%% of the goal\n",
                  (unsigned long)(steady.sum / steady.ticks * 100u / 3000u),
                  (unsigned long)(change.worst * 100u / 3000u));
    print_message("bench_node: deepest stack use over the run %lu bytes\n",
                  (unsigned long)leg_target_stack_used());
#endif
    print_message("bench_node: frames sent by the node %lu, state %d, gait %u, transitions %lu\n",
                  (unsigned long)sent, (int)st.state, (unsigned)st.gait,
                  (unsigned long)st.transitions);
    /* The figures mean something only if the node walked and changed gait. */
    assert_true(walked);
    assert_int_equal(st.state, NODE_WALKING);
    assert_int_equal(st.gait, PROTO_GAIT_TROT);
    assert_true(st.transitions > transitions_before);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(ik_solve_cost),
        cmocka_unit_test(telemetry_pack_cost),
        cmocka_unit_test(node_tick_cost),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
