/* Cost of the node core's hot paths: one IK solve, and one node tick while walking steadily
 * and during a gait transition (walk -> trot). On the Cortex-M4F under qemu -icount the
 * figures are instruction counts (the goals: a walking mean <= 1,200 and every tick <= 2,000
 * instructions of the 1 kHz tick); on the host nanoseconds. Peer measured in the same run: the libm
 * calls an IK solve is built from (acosf + atan2f + sqrtf). Prints figures; asserts only that the
 * node really walked and really changed gait, never a figure. */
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

#include "auth_tx.h"
#include "bench_common.h"
#include "leg_ik.h"
#include "legproto.h"
#include "node.h"
#include "node_core.h"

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

/* Called through these, the packs are not inlined into the loops below, where constant
 * fields would let the compiler fold their checks away (a FOOT pack measured 25 that way). */
static proto_status_t (*volatile pack_leg_state_fn)(uint8_t, const proto_leg_state_t *,
                                                    proto_frame_t *) = proto_pack_leg_state;
static proto_status_t (*volatile pack_foot_fn)(uint8_t, const proto_foot_t *,
                                               proto_frame_t *) = proto_pack_foot;
static proto_status_t (*volatile pack_clock_fn)(const proto_gait_clock_t *,
                                                proto_frame_t *) = proto_pack_gait_clock;
static proto_status_t (*volatile unpack_clock_fn)(const proto_frame_t *,
                                                  proto_gait_clock_t *) = proto_unpack_gait_clock;

/* Telemetry packing: what a tick that sends LEG_STATE and FOOT adds to a quiet one (each call
 * through a function pointer, as the node's tick does not inline them either). */
static void telemetry_pack_cost(void **state)
{
    (void)state;
    uint64_t overhead = bench_overhead();
    proto_frame_t f;
    uint32_t ok = 0;
    uint64_t t0 = bench_now();
    for (int i = 0; i < ITERATIONS; i++) {
        proto_leg_state_t m = {{0.1f * (float)(i % 7), -0.5f, 1.2f}, 3, 1, 0, 0};
        ok += pack_leg_state_fn(1, &m, &f) == PROTO_OK;
    }
    uint64_t leg = bench_units(bench_now() - t0 - overhead);
    t0 = bench_now();
    for (int i = 0; i < ITERATIONS; i++) {
        proto_foot_t m = {0.05f, 0.1f * (float)(i % 3), -0.3f, 1, 0.25f};
        ok += pack_foot_fn(1, &m, &f) == PROTO_OK;
    }
    uint64_t foot = bench_units(bench_now() - t0 - overhead);
    t0 = bench_now();
    proto_gait_clock_t gc;
    for (int i = 0; i < ITERATIONS; i++) {
        proto_gait_clock_t m = {0.001f * (float)(i % 997), 1.0f, (uint16_t)i, 1, 1};
        ok += pack_clock_fn(&m, &f) == PROTO_OK;
        ok += unpack_clock_fn(&f, &gc) == PROTO_OK;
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

/* The authenticated mode (tick_cost with keyed): the node has this key, the scenario's
 * master signs every protected frame and answers the node's challenge. */
static const uint8_t BENCH_KEY[AUTH_KEY_LEN] = {0x62, 0x65, 0x6e, 0x63, 0x68, 0x2d, 0x6e, 0x6f,
                                                0x64, 0x65, 0x2d, 0x6b, 0x65, 0x79, 0x2d, 0x31};
static bool keyed;
static auth_tx_t master_tx;
static proto_frame_t last_chal;
static bool chal_pending;
static uint64_t counter_store; /* the node's challenge counter store */

/* A HAL that accepts everything and does nothing: only the core's cost is measured. */
static uint32_t sent;
static int stub_send(void *ctx, const proto_frame_t *f)
{
    (void)ctx;
    if (PROTO_ID_FC(f->id) == PROTO_FC_CHAL) {
        last_chal = *f;
        chal_pending = true;
    }
    sent++;
    return HAL_OK;
}
static int stub_counter_load(void *ctx, uint64_t *r)
{
    (void)ctx;
    *r = counter_store;
    return HAL_OK;
}
static int stub_counter_save(void *ctx, uint64_t r)
{
    (void)ctx;
    counter_store = r;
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
    .counter_load = stub_counter_load,
    .counter_save = stub_counter_save,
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
    proto_frame_t auth;
    if (keyed && auth_kind_of(f) >= 0) { /* followed by its AUTH frame, as on the bus */
        auth_status_t st = auth_tx_sign(&master_tx, f, &auth);
        if (st == AUTH_E_NEED_SAVE) {
            auth_ctr_saved(&master_tx.fv, auth_ctr_reservation(&master_tx.fv));
            st = auth_tx_sign(&master_tx, f, &auth);
        }
        assert_int_equal(st, AUTH_OK);
        assert_true(node_on_frame(n, &auth, t_us + 100u));
    }
}

static void add(window_t *w, uint64_t dt)
{
    w->sum += dt;
    w->ticks++;
    w->worst = dt > w->worst ? dt : w->worst;
}

#define RATE      1.0f /* gait cycles per second */
#define WARMUP_MS 3000u
#define STEADY_MS 2000u
#define SWITCH_MS (WARMUP_MS + STEADY_MS)
#define END_MS    (SWITCH_MS + 4000u)

static void pack_clock(uint32_t ms, uint16_t seq, uint8_t gait, proto_frame_t *f)
{
    proto_gait_clock_t gc;
    float phase = RATE * (float)ms / 1000.0f;
    gc.phase = phase - floorf(phase);
    gc.phase_rate = RATE;
    gc.seq = seq;
    gc.gait = gait;
    gc.mode = PROTO_CLOCK_RUN;
    assert_int_equal(proto_pack_gait_clock(&gc, f), PROTO_OK);
}

static void pack_motion(proto_frame_t *f)
{
    proto_motion_t m = {0.15f, 0.0f, 0.0f, 0.0f, 0.04f};
    assert_int_equal(proto_pack_motion(&m, f), PROTO_OK);
}

/* The walking scenario's frames for tick ms: GAIT_CLOCK at 100 Hz (walk, then trot from
 * SWITCH_MS), MOTION at 10 Hz, START at 200 ms. Returns true when a frame was fed. */
static bool scenario(node_t *n, uint32_t ms, uint16_t *seq)
{
    uint64_t t_us = (uint64_t)ms * 1000u;
    proto_frame_t f;
    bool fed = false;
    if (ms % 10u == 0u) {
        pack_clock(ms, (*seq)++, ms < SWITCH_MS ? PROTO_GAIT_WALK : PROTO_GAIT_TROT, &f);
        feed(n, &f, t_us);
        fed = true;
    }
    if (ms % 100u == 5u) {
        pack_motion(&f);
        feed(n, &f, t_us);
        fed = true;
    }
    if (chal_pending) { /* the master's answer, a tick after the challenge */
        proto_frame_t sync, auth;
        assert_int_equal(auth_tx_answer(&master_tx, &last_chal, &sync, &auth), AUTH_OK);
        assert_true(node_on_frame(n, &sync, t_us));
        assert_true(node_on_frame(n, &auth, t_us + 100u));
        chal_pending = false;
        fed = true;
    }
    if (ms == 200u) {
        proto_node_cmd_t c = {PROTO_CMD_START};
        assert_int_equal(proto_pack_node_cmd(0, &c, &f), PROTO_OK);
        feed(n, &f, t_us);
        fed = true;
    }
    return fed;
}

static void start_node(node_t *n)
{
    const hal_t hal = {&stub_ops, NULL};
    node_config_t cfg;
    node_config_default(&cfg, 1, 0, 4);
    cfg.auth_key = keyed ? BENCH_KEY : NULL;
    chal_pending = false;
    counter_store = 0;
    if (keyed) {
        assert_int_equal(auth_tx_init(&master_tx, BENCH_KEY, 0, 0, 16), AUTH_OK);
    }
    assert_int_equal(node_init(n, &hal, &cfg, 0), HAL_OK);
}

/* The walk and the gait change, each tick timed; keyed: in the authenticated mode. */
static void tick_cost(void)
{
    const char *mode = keyed ? " (authenticated)" : "";
    node_t *n = &bench_node_storage;
    start_node(n);
    uint64_t pair = bench_pair_units();
#ifdef LEG_TARGET
    leg_target_stack_paint();
#endif
#ifdef LEG_BENCH_PROFILE
    leg_target_profile_start(3989u); /* prime: no lock-step with the tick; ~8000 samples */
#endif
    window_t steady = {0};
    window_t change = {0};
    uint16_t seq = 0;
    bool walked = false;
    uint32_t transition_started_ms = 0;
    uint32_t transitions_before = 0;
    for (uint32_t ms = 0; ms < END_MS; ms++) {
        uint64_t t_us = (uint64_t)ms * 1000u;
        bool fed = scenario(n, ms, &seq);
        uint32_t sent_before = sent;
        uint64_t t0 = bench_now();
        node_tick(n, t_us);
        uint64_t dt = bench_now() - t0;
        bool sent_any = sent != sent_before;
        dt = bench_net(dt, pair);
        node_status_t st;
        node_get_status(n, &st);
        window_t *w = NULL;
        if (ms >= WARMUP_MS && ms < SWITCH_MS) {
            w = &steady;
            walked = walked || st.state == NODE_WALKING;
        } else if (ms >= SWITCH_MS) {
            w = &change;
        }
        if (ms + 1u == SWITCH_MS) {
            transitions_before = st.transitions;
        }
        if (ms >= SWITCH_MS && transition_started_ms == 0u && st.transitions > transitions_before) {
            transition_started_ms = ms - SWITCH_MS + 1u; /* 1: in the switch's own tick */
        }
        if (w != NULL) {
            if (!fed) {
                w->worst_quiet = dt > w->worst_quiet ? dt : w->worst_quiet;
            }
            if (!fed && !sent_any) {
                w->worst_silent = dt > w->worst_silent ? dt : w->worst_silent;
            }
            add(w, dt);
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
    print_message("bench_node: node_tick, walking%s        mean %6lu  worst %6lu %s (%lu ticks; "
                  "worst without a received frame %lu, without any frame in or out %lu)\n",
                  mode, (unsigned long)(steady.sum / steady.ticks), (unsigned long)steady.worst,
                  BENCH_UNIT, (unsigned long)steady.ticks, (unsigned long)steady.worst_quiet,
                  (unsigned long)steady.worst_silent);
    print_message(
        "bench_node: node_tick, walk -> trot%s   mean %6lu  worst %6lu %s (%lu ticks "
        "after the switch; transition started in tick %lu of them; %lu flagged in "
        "transition, worst of those %lu; worst without a received frame %lu, without any frame "
        "in or out %lu)\n",
        mode, (unsigned long)(change.sum / change.ticks), (unsigned long)change.worst, BENCH_UNIT,
        (unsigned long)change.ticks, (unsigned long)transition_started_ms,
        (unsigned long)change.transition_ticks, (unsigned long)change.transition_worst,
        (unsigned long)change.worst_quiet, (unsigned long)change.worst_silent);
#ifdef LEG_TARGET
    print_message(
        "bench_node: goals walking mean <= 1200, every tick <= 2000 instructions%s: walking "
        "mean %lu%%, walking worst %lu%%, worst tick of the transition %lu%% of its "
        "goal\n",
        mode, (unsigned long)(steady.sum / steady.ticks * 100u / 1200u),
        (unsigned long)(steady.worst * 100u / 2000u), (unsigned long)(change.worst * 100u / 2000u));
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
    if (keyed) { /* the authenticated run: every protected frame verified, none refused */
        node_auth_status_t a;
        node_get_auth_status(n, &a);
        print_message("bench_node: authenticated: %lu frames verified, %lu refused (not yet in "
                      "sync), %lu challenge\n",
                      (unsigned long)a.accepted, (unsigned long)st.rx_drop[NODE_DROP_AUTH],
                      (unsigned long)a.challenges);
        assert_int_equal(a.mode, PROTO_AUTH_ON);
        assert_true(a.accepted > 0u);
    }
}

static void node_tick_cost(void **state)
{
    (void)state;
    keyed = false;
    sent = 0;
    tick_cost();
}

/* The same walk with the authenticated mode on: a protected frame and its AUTH frame in the
 * same tick cost one verification (one MAC) on top of the tick. Peer: node_tick_cost. */
static void node_tick_cost_authenticated(void **state)
{
    (void)state;
    keyed = true;
    sent = 0;
    tick_cost();
    keyed = false;
}

/* The same walk, the tick split into its three stages (node_core.h), each timed: where a
 * tick's instructions go, for the tick budget. */
static void stage_cost(void **state)
{
    (void)state;
    node_t *n = &bench_node_storage;
    start_node(n);
    uint64_t pair = bench_pair_units(); /* the timer's own cost, as in the tick's figures */
    window_t w[3] = {{0}, {0}, {0}};
    uint16_t seq = 0;
    static node_event_t ev[NODE_EVENTS_MAX];
    static node_actions_t out;
    static uint8_t img[NODE_IMAGE_MAX];
    for (uint32_t ms = 0; ms < SWITCH_MS; ms++) {
        (void)scenario(n, ms, &seq);
        uint64_t now = 0;
        node_sense_t in;
        float dt = node_tick_dt(&n->core, (uint64_t)ms * 1000u, &now);
        uint64_t t0 = bench_now();
        size_t n_ev = node_ingest(n, ev, &in, img);
        uint64_t t1 = bench_now();
        node_decide(&n->core, ev, n_ev, &in, now, dt, &out);
        uint64_t t2 = bench_now();
        node_act(n, &out);
        uint64_t t3 = bench_now();
        uint64_t d[3] = {t1 - t0, t2 - t1, t3 - t2};
        for (unsigned k = 0; ms >= WARMUP_MS && k < 3u; k++) {
            add(&w[k], bench_net(d[k], pair));
        }
    }
    static const char *const name[3] = {"ingest", "decide", "act"};
    for (unsigned k = 0; k < 3u; k++) {
        print_message("bench_node: walking, stage %-7s     mean %6lu  worst %6lu %s\n", name[k],
                      (unsigned long)(w[k].sum / w[k].ticks), (unsigned long)w[k].worst,
                      BENCH_UNIT);
    }
    node_status_t st;
    node_get_status(n, &st);
    assert_int_equal(st.state, NODE_WALKING);
}

/* splitmix64, for the arrival jitter: the same sequence on both machines. */
static uint64_t mix_state = 0x1234567u;
static uint32_t mix_next(void)
{
    mix_state += 0x9E3779B97F4A7C15ull;
    uint64_t z = mix_state;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return (uint32_t)((z ^ (z >> 31)) >> 32);
}

/* A walking node whose frames arrive with one-sided jitter (GAIT_CLOCK at 100 Hz, MOTION at
 * 10 Hz, each delayed by 0..12 ms, so ticks receive 0, 1, 2 or more frames and samples arrive
 * out of their grid and out of order), and then ticks whose ring is full: 32 frames in one tick, of
 * the kinds that cost the node most (GAIT_CLOCK samples the tracker takes, PARAM_REQ reads that
 * each get an answer packed) and of the kind it drops at once (foreign frames). */
static void busy_cost(void **state)
{
    (void)state;
    node_t *n = &bench_node_storage;
    start_node(n);
    uint64_t pair = bench_pair_units();
    uint16_t seq = 0;
    /* Due times of delayed frames: a clock sample and a MOTION per slot. */
    uint32_t clock_due[8] = {0}, clock_ms[8] = {0};
    bool clock_wait[8] = {false};
    window_t jit = {0};
    uint32_t most = 0;
    uint32_t most_frames = 0;
    uint64_t worst_two = 0; /* worst tick that received at most two frames: the goal's case */
    for (uint32_t ms = 0; ms < SWITCH_MS; ms++) {
        uint64_t t_us = (uint64_t)ms * 1000u;
        proto_frame_t f;
        uint32_t frames = 0; /* received in this tick, of any kind */
        if (ms < WARMUP_MS) {
            (void)scenario(n, ms, &seq);
        } else {
            if (ms % 10u == 0u) {
                unsigned k = (ms / 10u) % 8u;
                clock_due[k] = ms + mix_next() % 13u;
                clock_ms[k] = ms;
                clock_wait[k] = true;
            }
            uint32_t fed = 0;
            if (ms % 100u == 5u + mix_next() % 13u) {
                pack_motion(&f);
                feed(n, &f, t_us);
                frames++;
            }
            for (unsigned k = 0; k < 8u; k++) {
                if (clock_wait[k] && clock_due[k] == ms) {
                    pack_clock(clock_ms[k], (uint16_t)(clock_ms[k] / 10u), PROTO_GAIT_WALK, &f);
                    feed(n, &f, t_us);
                    clock_wait[k] = false;
                    fed++;
                    frames++;
                }
            }
            most = fed > most ? fed : most;
        }
        if (ms == WARMUP_MS - 1u) {
            seq = (uint16_t)(ms / 10u + 1u); /* the jittered samples number themselves */
        }
        uint64_t t0 = bench_now();
        node_tick(n, t_us);
        uint64_t dt = bench_now() - t0;
        if (ms >= WARMUP_MS + 100u) {
            uint64_t cost = bench_net(dt, pair);
            add(&jit, cost);
            if (frames <= 2u) {
                worst_two = cost > worst_two ? cost : worst_two;
            }
            most_frames = frames > most_frames ? frames : most_frames;
        }
    }
    print_message("bench_node: node_tick, walking, jittered arrivals (0..12 ms) mean %6lu  worst "
                  "%6lu %s (%lu ticks, up to %lu clock samples and %lu frames in one tick; "
                  "worst with at most two frames received %lu)\n",
                  (unsigned long)(jit.sum / jit.ticks), (unsigned long)jit.worst, BENCH_UNIT,
                  (unsigned long)jit.ticks, (unsigned long)most, (unsigned long)most_frames,
                  (unsigned long)worst_two);
    node_status_t st;
    node_get_status(n, &st);
    assert_int_equal(st.state, NODE_WALKING);

    /* Full rings, every tick for 20 ticks of each kind, the node walking meanwhile. */
    static const char *const kind[3] = {"GAIT_CLOCK samples", "PARAM_REQ reads", "foreign frames"};
    uint64_t worst_all = 0;
    uint32_t ms = SWITCH_MS;
    uint16_t s2 = (uint16_t)(ms / 10u);
    for (unsigned k = 0; k < 3u; k++) {
        window_t full = {0};
        uint32_t sent0 = sent;
        for (unsigned t = 0; t < 20u; t++, ms++) {
            uint64_t t_us = (uint64_t)ms * 1000u;
            for (unsigned i = 0; i < HAL_RX_RING_CAPACITY; i++) {
                proto_frame_t f;
                if (k == 0u) {
                    pack_clock(ms, s2++, PROTO_GAIT_WALK, &f); /* each one newer: all taken */
                } else if (k == 1u) {
                    proto_param_req_t rq = {
                        PROTO_PARAM_READ, PROTO_PTYPE_U32, (uint8_t)i, 0x0010, {.u32 = 0}};
                    assert_int_equal(proto_pack_param_req(1, &rq, &f), PROTO_OK);
                } else {
                    proto_frame_t g = {0x1ABCDEFu, 8, PROTO_FRAME_EXT, {1, 2, 3, 4, 5, 6, 7, 8}};
                    f = g;
                }
                feed(n, &f, t_us);
            }
            uint64_t t0 = bench_now();
            node_tick(n, t_us);
            uint64_t dt = bench_now() - t0;
            add(&full, bench_net(dt, pair));
        }
        worst_all = full.worst > worst_all ? full.worst : worst_all;
        print_message("bench_node: node_tick, full ring (32 %s) mean %6lu  worst %6lu %s "
                      "(%lu ticks, %lu frames sent)\n",
                      kind[k], (unsigned long)(full.sum / full.ticks), (unsigned long)full.worst,
                      BENCH_UNIT, (unsigned long)full.ticks, (unsigned long)(sent - sent0));
    }
    print_message("bench_node: node_tick, full ring worst of all kinds %6lu %s\n",
                  (unsigned long)worst_all, BENCH_UNIT);
    node_get_status(n, &st);
    assert_int_equal(st.state, NODE_WALKING);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(ik_solve_cost),  cmocka_unit_test(telemetry_pack_cost),
        cmocka_unit_test(node_tick_cost), cmocka_unit_test(node_tick_cost_authenticated),
        cmocka_unit_test(stage_cost),     cmocka_unit_test(busy_cost),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
