/* The node's state machine, commands, EMCY, telemetry rates, parameter service over CAN and
 * the parameter store, on hal/sim with one leg and a gait master. Runs on the target too. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "node_harness.h"
#include "param.h"

#define TICK 1000u

static harness_t H;
/* Referenced by tests/node/node-ram-cost: nm reports its size, i.e. sizeof(node_t). */
node_t node_ram_probe;

static harness_t *one_leg(void)
{
    h_init(&H, 1, 4, 100, 50, 77);
    h_run(&H, 2000);
    return &H;
}

static node_status_t st(void)
{
    return h_status(&H, 0);
}

/* Sends a PARAM_REQ and returns the response's status (0xFF when none came). */
static uint8_t param(uint8_t op, uint8_t type, uint16_t index, proto_param_value_t v,
                     proto_param_value_t *out)
{
    static uint8_t seq;
    proto_param_req_t rq = {op, type, ++seq, index, v};
    uint32_t n0 = H.resp_count;
    assert_int_equal(sim_master_param(&H.master, 1, &rq), HAL_OK);
    h_run(&H, 3000);
    if (H.resp_count == n0 || H.last_resp.seq != seq) {
        return 0xFF;
    }
    if (out != NULL) {
        *out = H.last_resp.value;
    }
    return H.last_resp.status;
}

static proto_param_value_t U(uint32_t x)
{
    proto_param_value_t v = {.u32 = x};
    return v;
}

static proto_param_value_t F(float x)
{
    proto_param_value_t v = {.f32 = x};
    return v;
}

static void boot_and_start(void **state)
{
    (void)state;
    harness_t *h = one_leg();
    node_status_t s = st();
    assert_int_equal(s.state, NODE_PREOP);
    assert_int_equal(h->change[0].to, NODE_PREOP);
    assert_true(h->change[0].t_us == TICK); /* the first tick */
    assert_int_equal(h->emcy_set, 0);       /* blank store: defaults, no fault */
    assert_false(h->port[0]->stats.joints_enabled);
    assert_int_equal(node_tick_period_us(&h->node[0]), 1000);
    /* START without a gait clock is refused. */
    assert_int_equal(sim_master_cmd(&h->master, 0, PROTO_CMD_START), HAL_OK);
    h_run(h, 5000);
    assert_int_equal(st().state, NODE_PREOP);
    assert_int_equal(st().rx_drop[NODE_DROP_WRONG_STATE], 1);
    /* With the clock: STANDING in the tick after the frame, outputs on, then WALKING. */
    assert_true(h_start(h, PROTO_GAIT_TROT, 2.0, 3500000));
    assert_true(h->port[0]->stats.joints_enabled);
    assert_int_equal(st().state, NODE_WALKING);
    assert_true(h->step_max <= 0.008f + 1e-6f);
}

static void estop_from_walking_and_reset(void **state)
{
    (void)state;
    harness_t *h = one_leg();
    assert_true(h_start(h, PROTO_GAIT_TROT, 2.0, 3500000));
    uint64_t t_sent = h->now_us;
    assert_int_equal(sim_master_estop(&h->master, PROTO_ESTOP_OPERATOR), HAL_OK);
    h_run(h, 5000);
    uint64_t t = h_change_time(h, 0, NODE_ESTOP, t_sent);
    /* The 1-byte ESTOP takes about 65 us on the wire; the node acts in the next tick. */
    assert_true(t != UINT64_MAX && t <= t_sent + TICK);
    assert_false(h->port[0]->stats.joints_enabled);
    assert_true((st().error & NODE_ERR_ESTOP) != 0u);
    assert_int_equal(h->emcy_set, 1);
    /* Outputs stay off: START and CLEAR_FAULT are refused until RESET. */
    uint32_t writes = h->port[0]->stats.joint_writes;
    assert_int_equal(sim_master_cmd(&h->master, 1, PROTO_CMD_START), HAL_OK);
    assert_int_equal(sim_master_cmd(&h->master, 1, PROTO_CMD_CLEAR_FAULT), HAL_OK);
    h_run(h, 100000);
    assert_int_equal(st().state, NODE_ESTOP);
    assert_int_equal(h->port[0]->stats.joint_writes, writes);
    assert_false(h->port[0]->stats.joints_enabled);
    assert_int_equal(st().rx_drop[NODE_DROP_WRONG_STATE], 2);
    /* RESET: INIT, PREOP at the next tick, EMCY ESTOP cleared, outputs still off. */
    uint64_t t_reset = h->now_us;
    assert_int_equal(sim_master_cmd(&h->master, 1, PROTO_CMD_RESET), HAL_OK);
    h_run(h, 5000);
    uint64_t t_init = h_change_time(h, 0, NODE_INIT, t_reset);
    uint64_t t_pre = h_change_time(h, 0, NODE_PREOP, t_reset);
    assert_true(t_init <= t_reset + TICK);
    assert_true(t_pre <= t_init + TICK);
    assert_int_equal(h->emcy_clear, 1);
    assert_false(h->port[0]->stats.joints_enabled);
    /* And START works again, without a jump (seeded from the drives). */
    h_measure(h, false);
    assert_int_equal(sim_master_cmd(&h->master, 1, PROTO_CMD_START), HAL_OK);
    h_run(h, 4000000);
    assert_int_equal(st().state, NODE_WALKING);
    assert_true(h->step_max <= 0.008f + 1e-6f);
}

/* Another leg stopping itself (ESTOP with its own id) stops this one too. */
static void estop_from_another_leg(void **state)
{
    (void)state;
    harness_t *h = one_leg();
    assert_true(h_start(h, PROTO_GAIT_TROT, 2.0, 3500000));
    proto_estop_t e = {PROTO_ESTOP_NODE};
    proto_frame_t f;
    assert_int_equal(proto_pack_estop(5, &e, &f), PROTO_OK);
    uint64_t t_sent = h->now_us;
    assert_int_equal(sim_master_raw(&h->master, &f), HAL_OK);
    h_run(h, 3000);
    assert_true(h_change_time(h, 0, NODE_ESTOP, t_sent) <= t_sent + TICK);
    assert_false(h->port[0]->stats.joints_enabled);
}

/* A GAIT_CLOCK id as a remote request or an error frame is not the gait clock: each is
 * dropped as foreign traffic (ingest takes the gait clock first, before the shape checks of
 * every other frame), and the walk goes on. (A 29-bit id never reaches the node here: the
 * port's acceptance filters take standard ids only; test_node_matrix sends one unfiltered.) */
static void clock_id_of_other_shapes_is_foreign(void **state)
{
    (void)state;
    harness_t *h = one_leg();
    assert_true(h_start(h, PROTO_GAIT_TROT, 2.0, 3500000));
    const uint8_t shapes[] = {PROTO_FRAME_RTR, PROTO_FRAME_ERR, PROTO_FRAME_RTR | PROTO_FRAME_ERR};
    for (unsigned k = 0; k < sizeof shapes; k++) {
        uint32_t before = h_drops(h, NODE_DROP_FOREIGN);
        uint32_t clocks = st().clock_frames;
        /* a fresh sequence number far ahead: taken, it would count as a clock frame */
        proto_gait_clock_t gc = {0.25f, 2.0f, (uint16_t)(st().clock_frames + 7000u + k),
                                 PROTO_GAIT_TROT, PROTO_CLOCK_RUN};
        proto_frame_t f;
        assert_int_equal(proto_pack_gait_clock(&gc, &f), PROTO_OK);
        f.flags = shapes[k];
        assert_int_equal(sim_master_raw(&h->master, &f), HAL_OK);
        h_run(h, 1500);
        assert_int_equal(h_drops(h, NODE_DROP_FOREIGN) - before, 1u);
        assert_true(st().clock_frames - clocks <= 1u); /* the master's own, at most one */
    }
    h_run(h, 100000);
    assert_int_equal(st().state, NODE_WALKING);
}

static void stop_goes_to_preop_at_neutral(void **state)
{
    (void)state;
    harness_t *h = one_leg();
    assert_true(h_start(h, PROTO_GAIT_TROT, 2.0, 3500000));
    assert_int_equal(sim_master_cmd(&h->master, 0, PROTO_CMD_STOP), HAL_OK);
    h_run(h, 5000);
    assert_int_equal(st().state, NODE_PREOP);
    h_run(h, 3000000);
    assert_true((st().flags & NODE_FLAG_AT_NEUTRAL) != 0u);
    assert_true(h->port[0]->stats.joints_enabled); /* holding the stance */
    assert_true(h->step_max <= 0.008f + 1e-6f);
}

static void joint_fault_latches_until_cleared(void **state)
{
    (void)state;
    harness_t *h = one_leg();
    assert_true(h_start(h, PROTO_GAIT_TROT, 2.0, 3500000));
    uint64_t t_fault = h->now_us;
    h->port[0]->joint_fault = true;
    h_run(h, 3000);
    assert_true(h_change_time(h, 0, NODE_FAULT, t_fault) <= t_fault + TICK);
    assert_true((st().error & NODE_ERR_JOINT) != 0u);
    assert_int_equal(h->emcy_set, 1);
    /* Joints held: no movement while in FAULT. */
    float q[3];
    memcpy(q, h->port[0]->stats.joint_pos, sizeof q);
    h_run(h, 200000);
    assert_memory_equal(q, h->port[0]->stats.joint_pos, sizeof q);
    /* Still faulty: CLEAR_FAULT clears, the next tick latches again. */
    assert_int_equal(sim_master_cmd(&h->master, 1, PROTO_CMD_CLEAR_FAULT), HAL_OK);
    h_run(h, 5000);
    assert_int_equal(st().state, NODE_FAULT);
    /* Fixed drive: CLEAR_FAULT gives PREOP and an EMCY clear. */
    h->port[0]->joint_fault = false;
    uint32_t clear0 = h->emcy_clear;
    assert_int_equal(sim_master_cmd(&h->master, 1, PROTO_CMD_CLEAR_FAULT), HAL_OK);
    h_run(h, 5000);
    assert_int_equal(st().state, NODE_PREOP);
    assert_true((st().error & NODE_ERR_JOINT) == 0u);
    assert_true(h->emcy_clear > clear0);
}

static void param_service_over_can(void **state)
{
    (void)state;
    harness_t *h = one_leg();
    proto_param_value_t v;
    /* Read, write, read back. */
    assert_int_equal(param(PROTO_PARAM_READ, 0, 0x0010, U(0), &v), PROTO_PST_OK);
    assert_int_equal(v.u32, 100u);
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_U32, 0x0010, U(50), &v), PROTO_PST_OK);
    assert_int_equal(v.u32, 50u);
    /* Every refusal: status in the answer, value 0, nothing changed. */
    struct {
        uint8_t type;
        uint16_t index;
        proto_param_value_t v;
        uint8_t want;
    } bad[] = {
        {PROTO_PTYPE_F32, 0x0054, F(NAN), PROTO_PST_NOT_FINITE},
        {PROTO_PTYPE_F32, 0x0054, F(INFINITY), PROTO_PST_NOT_FINITE},
        {PROTO_PTYPE_F32, 0x0054, F(3.0f), PROTO_PST_OUT_OF_RANGE},
        {PROTO_PTYPE_U32, 0x0054, U(1), PROTO_PST_WRONG_TYPE},
        {PROTO_PTYPE_U32, 0x0777, U(1), PROTO_PST_UNKNOWN_INDEX},
        {PROTO_PTYPE_U32, 0x0000, U(9), PROTO_PST_READ_ONLY},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        proto_param_value_t before;
        (void)param(PROTO_PARAM_READ, 0, bad[i].index, U(0), &before);
        v = U(0xDEAD);
        assert_int_equal(param(PROTO_PARAM_WRITE, bad[i].type, bad[i].index, bad[i].v, &v),
                         bad[i].want);
        assert_int_equal(v.u32, 0u);
        proto_param_value_t after = U(1);
        (void)param(PROTO_PARAM_READ, 0, bad[i].index, U(0), &after);
        assert_int_equal(after.u32, before.u32);
    }
    /* Wrong state: geometry while walking, SAVE while walking. */
    assert_true(h_start(h, PROTO_GAIT_TROT, 2.0, 3500000));
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_F32, 0x0054, F(0.25f), &v),
                     PROTO_PST_WRONG_STATE);
    assert_int_equal(param(PROTO_PARAM_READ, 0, 0x0054, U(0), &v), PROTO_PST_OK);
    assert_float_equal(v.f32, 0.2f, 0.0f);
    assert_int_equal(param(PROTO_PARAM_SAVE, 0, 0, U(0), NULL), PROTO_PST_WRONG_STATE);
    assert_int_equal(param(PROTO_PARAM_DEFAULTS, 0, 0, U(0), NULL), PROTO_PST_WRONG_STATE);
    assert_int_equal(st().state, NODE_WALKING);
}

/* Runs tick by tick; returns the most frames node 0 handed to its port in one tick. */
static uint32_t run_max_tx_per_tick(harness_t *h, uint64_t duration_us)
{
    uint32_t most = 0;
    for (uint64_t t = 0; t < duration_us; t += TICK) {
        node_status_t a = st();
        h_run(h, TICK);
        node_status_t b = st();
        uint32_t n = (b.tx_frames + b.tx_dropped) - (a.tx_frames + a.tx_dropped);
        most = n > most ? n : most;
    }
    return most;
}

static void telemetry_rates(void **state)
{
    (void)state;
    harness_t *h = one_leg();
    uint32_t hb0 = h->fc_seen[PROTO_FC_HEARTBEAT], ls0 = h->fc_seen[PROTO_FC_LEG_STATE],
             ft0 = h->fc_seen[PROTO_FC_FOOT];
    assert_int_equal(run_max_tx_per_tick(h, 1000000), 1); /* never two frames in one tick */
    assert_int_equal(h->fc_seen[PROTO_FC_HEARTBEAT] - hb0, 10);
    assert_int_equal(h->fc_seen[PROTO_FC_LEG_STATE] - ls0, 50);
    assert_int_equal(h->fc_seen[PROTO_FC_FOOT] - ft0, 20);
    /* Periods of 10, 4 and 6 ms (HEARTBEAT, LEG_STATE, FOOT) fall due in the same tick
     * again and again: still one frame per tick, and every stream keeps its rate (the
     * later ones wait a tick or two, on their own grid). */
    static const uint32_t period_ms[3] = {10u, 4u, 6u};
    for (uint16_t k = 0; k < 3u; k++) {
        assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_U32, (uint16_t)(0x0010u + k),
                               U(period_ms[k]), NULL),
                         PROTO_PST_OK);
    }
    h_run(h, 20000);
    hb0 = h->fc_seen[PROTO_FC_HEARTBEAT];
    ls0 = h->fc_seen[PROTO_FC_LEG_STATE];
    ft0 = h->fc_seen[PROTO_FC_FOOT];
    assert_int_equal(run_max_tx_per_tick(h, 1200000), 1);
    uint32_t got[3] = {h->fc_seen[PROTO_FC_HEARTBEAT] - hb0, h->fc_seen[PROTO_FC_LEG_STATE] - ls0,
                       h->fc_seen[PROTO_FC_FOOT] - ft0};
    for (unsigned k = 0; k < 3u; k++) {
        uint32_t want = 1200u / period_ms[k]; /* 120, 300, 200 */
        assert_true(got[k] + 1u >= want && got[k] <= want + 1u);
    }
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_U32, 0x0011, U(20), NULL), PROTO_PST_OK);
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_U32, 0x0010, U(25), NULL), PROTO_PST_OK);
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_U32, 0x0012, U(0), NULL), PROTO_PST_OK);
    hb0 = h->fc_seen[PROTO_FC_HEARTBEAT];
    ft0 = h->fc_seen[PROTO_FC_FOOT];
    h_run(h, 1000000);
    uint32_t hb = h->fc_seen[PROTO_FC_HEARTBEAT] - hb0;
    assert_true(hb >= 39u && hb <= 41u);
    assert_int_equal(h->fc_seen[PROTO_FC_FOOT] - ft0, 0);
}

/* The acceptance filters are installed at a boot and when the filter set changes (rx_filter),
 * never for another parameter: installing them takes a controller off the bus (FDCAN:
 * configuration mode, its FIFOs lost; tests/stm32g4/test_g4_node shows it on the register
 * model). */
static void parameter_writes_keep_the_filters(void **state)
{
    (void)state;
    harness_t *h = one_leg();
    assert_int_equal(h->port[0]->stats.filter_installs, 1); /* the boot's */
    assert_true(h_start(h, PROTO_GAIT_TROT, 2.0, 3500000));
    unsigned writes = 0;
    for (size_t i = 0; param_at(i) != NULL; i++) {
        const param_desc_t *d = param_at(i);
        if (d->access == PARAM_RO) {
            continue;
        }
        proto_param_value_t v;
        assert_int_equal(param(PROTO_PARAM_READ, 0, d->index, U(0), &v), PROTO_PST_OK);
        uint8_t want = d->access == PARAM_ANY ? PROTO_PST_OK : PROTO_PST_WRONG_STATE;
        assert_int_equal(param(PROTO_PARAM_WRITE, d->type, d->index, v, NULL), want);
        writes += want == PROTO_PST_OK ? 1u : 0u;
    }
    assert_true(writes > 10u);
    assert_int_equal(h->port[0]->stats.filter_installs, 1);
    assert_int_equal(st().state, NODE_WALKING);
    assert_int_equal(sim_master_cmd(&h->master, 1, PROTO_CMD_STOP), HAL_OK);
    h_run(h, 5000);
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_F32, 0x0054, F(0.21f), NULL),
                     PROTO_PST_OK);
    assert_int_equal(h->port[0]->stats.filter_installs, 1);
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_U32, 0x0013, U(0), NULL), PROTO_PST_OK);
    assert_int_equal(h->port[0]->stats.filter_installs, 2);
    assert_int_equal(h->port[0]->nfilters, 0u); /* accept everything */
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_U32, 0x0013, U(1), NULL), PROTO_PST_OK);
    assert_int_equal(h->port[0]->stats.filter_installs, 3);
    assert_int_equal(h->port[0]->nfilters, 6u);
}

static void store_save_corrupt_and_io_error(void **state)
{
    (void)state;
    harness_t *h = one_leg();
    proto_param_value_t v;
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_F32, 0x0054, F(0.22f), NULL),
                     PROTO_PST_OK);
    assert_int_equal(param(PROTO_PARAM_SAVE, 0, 0, U(0), NULL), PROTO_PST_OK);
    /* It survives a reset. */
    assert_int_equal(sim_master_cmd(&h->master, 1, PROTO_CMD_RESET), HAL_OK);
    h_run(h, 5000);
    assert_int_equal(st().state, NODE_PREOP);
    assert_int_equal(param(PROTO_PARAM_READ, 0, 0x0054, U(0), &v), PROTO_PST_OK);
    assert_float_equal(v.f32, 0.22f, 0.0f);
    assert_int_equal(h->emcy_set, 0);
    /* One flipped bit in the store: at the next boot defaults, FAULT, EMCY STORE_CORRUPT. */
    sim_store_data(&h->port[0]->store)[20] ^= 0x10u;
    uint64_t t_reset = h->now_us;
    assert_int_equal(sim_master_cmd(&h->master, 1, PROTO_CMD_RESET), HAL_OK);
    h_run(h, 5000);
    assert_true(h_change_time(h, 0, NODE_FAULT, t_reset) <= t_reset + 3u * TICK);
    assert_true((st().error & NODE_ERR_STORE_CORRUPT) != 0u);
    assert_int_equal(h->emcy_set, 1);
    assert_int_equal(param(PROTO_PARAM_READ, 0, 0x0054, U(0), &v), PROTO_PST_OK);
    assert_float_equal(v.f32, 0.2f, 0.0f); /* the default */
    /* CLEAR_FAULT acknowledges it: PREOP on defaults, EMCY cleared. */
    assert_int_equal(sim_master_cmd(&h->master, 1, PROTO_CMD_CLEAR_FAULT), HAL_OK);
    h_run(h, 5000);
    assert_int_equal(st().state, NODE_PREOP);
    assert_int_equal(h->emcy_clear, 1);
    /* A store that fails: SAVE answers STORE_ERROR and sets the error bit. */
    h->port[0]->store.fail = true;
    assert_int_equal(param(PROTO_PARAM_SAVE, 0, 0, U(0), NULL), PROTO_PST_STORE_ERROR);
    h_run(h, 2000);
    assert_true((st().error & NODE_ERR_STORE_IO) != 0u);
}

/* The thigh length a node booting on port 0's store runs on, and whether it reported the
 * store corrupt (the power came back: a new node on the same port). */
static float booted_thigh(harness_t *h, bool *corrupt)
{
    sim_store_reboot(&h->port[0]->store);
    hal_t hal = sim_port_hal(h->port[0]);
    node_config_t cfg;
    node_config_default(&cfg, 1, 0, 4);
    assert_int_equal(node_init(&h->node[0], &hal, &cfg, h->now_us), HAL_OK);
    h_run(h, 2000);
    proto_param_value_t v = F(0.0f);
    assert_int_equal(param(PROTO_PARAM_READ, 0, 0x0054, U(0), &v), PROTO_PST_OK);
    *corrupt = (st().error & NODE_ERR_STORE_CORRUPT) != 0u;
    return v.f32;
}

/* SAVE is one atomic commit: a power cut before any flash step of it (sim_flash: erase, each
 * 64-byte program, the header) leaves the old or the new parameters for the next boot, never
 * silent defaults; each SAVE erases one bank, once. */
static void save_survives_a_power_cut(void **state)
{
    (void)state;
    harness_t *h = one_leg();
    sim_store_t *store = &h->port[0]->store;
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_F32, 0x0054, F(0.22f), NULL),
                     PROTO_PST_OK);
    uint32_t e0 = store->erases;
    assert_int_equal(param(PROTO_PARAM_SAVE, 0, 0, U(0), NULL), PROTO_PST_OK);
    assert_int_equal(store->erases - e0, 1);
    static sim_store_t before;
    before = *store;
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_F32, 0x0054, F(0.24f), NULL),
                     PROTO_PST_OK);
    uint32_t s0 = store->steps;
    assert_int_equal(param(PROTO_PARAM_SAVE, 0, 0, U(0), NULL), PROTO_PST_OK);
    long steps = (long)(store->steps - s0);
    unsigned old_kept = 0, new_kept = 0;
    for (long cut = 0; cut <= steps; cut++) {
        *store = before;
        bool corrupt = false;
        assert_float_equal(booted_thigh(h, &corrupt), 0.22f, 0.0f);
        assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_F32, 0x0054, F(0.24f), NULL),
                         PROTO_PST_OK);
        store->cut_after = cut;
        (void)param(PROTO_PARAM_SAVE, 0, 0, U(0), NULL);
        float got = booted_thigh(h, &corrupt);
        if (corrupt || (got != 0.22f && got != 0.24f)) {
            fail_msg("power cut after %ld of %ld steps: booted on thigh %.3f%s", cut, steps,
                     (double)got, corrupt ? " with STORE_CORRUPT" : " (defaults, silently)");
        }
        old_kept += got == 0.22f ? 1u : 0u;
        new_kept += got == 0.24f ? 1u : 0u;
    }
    print_message("%ld power cuts during a SAVE: %u booted on the old parameters, %u on the new\n",
                  steps + 1, old_kept, new_kept);
    assert_true(old_kept > 0u && new_kept == 1u);
}

static void bus_off_and_rx_overflow(void **state)
{
    (void)state;
    harness_t *h = one_leg();
    /* Error-passive through the state callback the node registered: EMCY set, then cleared. */
    uint32_t set0 = h->emcy_set, clr0 = h->emcy_clear;
    sim_port_set_can_state(h->port[0], HAL_CAN_ERROR_PASSIVE);
    h_run(h, 2000);
    assert_true((st().error & NODE_ERR_CAN_PASSIVE) != 0u);
    sim_port_set_can_state(h->port[0], HAL_CAN_ERROR_ACTIVE);
    h_run(h, 2000);
    assert_true((st().error & NODE_ERR_CAN_PASSIVE) == 0u);
    assert_int_equal(h->emcy_set - set0, 1);
    assert_int_equal(h->emcy_clear - clr0, 1);
    /* Bus-off found by polling alone (callback removed): reported, recovery requested. */
    hal_t hal = sim_port_hal(h->port[0]);
    hal.ops->can_set_state_callback(hal.ctx, NULL, NULL);
    uint32_t set1 = h->emcy_set;
    sim_port_set_can_state(h->port[0], HAL_CAN_BUS_OFF);
    h_run(h, 1000);
    assert_true((st().error & NODE_ERR_CAN_BUS_OFF) != 0u);
    h_run(h, 5000);
    assert_true(h->port[0]->recover_requests >= 1u);
    assert_true(h->emcy_set > set1); /* sent once the controller was back */
    /* More frames than the ring holds between two ticks: counted, latched. */
    proto_frame_t f;
    proto_node_cmd_t c = {PROTO_CMD_START};
    assert_int_equal(proto_pack_node_cmd(1, &c, &f), PROTO_OK);
    f.data[0] = 9; /* an unknown command: dropped as out of range, nothing else happens */
    for (unsigned i = 0; i < HAL_RX_RING_CAPACITY + 5u; i++) {
        (void)node_on_frame(&h->node[0], &f, h->now_us);
    }
    h_run(h, 2000);
    assert_int_equal(st().rx_overflow, 5);
    assert_int_equal(st().rx_drop[NODE_DROP_RANGE], HAL_RX_RING_CAPACITY);
    assert_true((st().error & NODE_ERR_RX_OVERFLOW) != 0u);
}

/* Bus-off is reported while it lasts: once the recovery the node asked for has brought the
 * controller back to error-active, the bit clears (EMCY set once it could get out, then
 * cleared) and the heartbeat's error register no longer says COMM. */
static void bus_off_clears_after_recovery(void **state)
{
    (void)state;
    harness_t *h = one_leg();
    h_run(h, 200000);
    uint32_t set0 = h->emcy_set, clr0 = h->emcy_clear;
    sim_port_set_can_state(h->port[0], HAL_CAN_BUS_OFF);
    h_run(h, 1000);
    assert_true((st().error & NODE_ERR_CAN_BUS_OFF) != 0u);
    /* hal/sim's can_recover brings the controller back at once */
    h_run(h, 300000);
    assert_true(h->port[0]->recover_requests >= 1u);
    assert_int_equal(h->port[0]->can_state, HAL_CAN_ERROR_ACTIVE);
    if ((st().error & NODE_ERR_CAN_BUS_OFF) != 0u) {
        fail_msg("bus-off still in the error register 300 ms after the recovery");
    }
    assert_int_equal(h->hb_error_last & PROTO_ERR_COMM, 0u);
    assert_int_equal(h->emcy_set - set0, 1);
    assert_int_equal(h->emcy_clear - clr0, 1);
    assert_int_equal(h->last_emcy.code, PROTO_FAULT_BUS_OFF);
    assert_int_equal(h->last_emcy.action, PROTO_EMCY_CLEARED);
    assert_int_equal(st().state, NODE_PREOP); /* never a fault */
}

/* DIAG: every diag_ms (1 s by default), and at once when the controller state changes, with
 * the counters of bus-offs and stops; nothing while the controller is off the bus, and one as
 * soon as it is back. A bus-off that comes and goes between two ticks is counted too. */
static void diag_rate_and_changes(void **state)
{
    (void)state;
    harness_t *h = one_leg();
    uint32_t d0 = h->fc_seen[PROTO_FC_DIAG];
    h_run(h, 5000000);
    assert_int_equal(h->fc_seen[PROTO_FC_DIAG] - d0, 5);
    assert_int_equal(h->last_diag.can_state, PROTO_CAN_ERROR_ACTIVE);
    assert_int_equal(h->last_diag.bus_offs, 0);
    assert_int_equal(h->last_diag.link_downs, 0);
    uint8_t seq = h->last_diag.seq;
    /* error-passive: a DIAG in the tick after its EMCY, with the port's counters */
    d0 = h->fc_seen[PROTO_FC_DIAG];
    sim_port_set_can_state(h->port[0], HAL_CAN_ERROR_PASSIVE);
    h_run(h, 3000);
    assert_int_equal(h->fc_seen[PROTO_FC_DIAG] - d0, 1);
    assert_int_equal(h->last_diag.can_state, PROTO_CAN_ERROR_PASSIVE);
    assert_int_equal(h->last_diag.tec, 128); /* hal/sim's TEC of an error-passive node */
    assert_int_equal(h->last_diag.seq, (uint8_t)(seq + 1u));
    sim_port_set_can_state(h->port[0], HAL_CAN_ERROR_ACTIVE);
    h_run(h, 100000);
    /* bus-off: the node recovers it at once (hal/sim), the DIAG after it counts one */
    sim_port_set_can_state(h->port[0], HAL_CAN_BUS_OFF);
    h_run(h, 5000);
    assert_int_equal(h->last_diag.can_state, PROTO_CAN_ERROR_ACTIVE);
    assert_int_equal(h->last_diag.bus_offs, 1);
    /* a bus-off that came and went between two ticks (reported by the callback only) */
    sim_port_set_can_state(h->port[0], HAL_CAN_BUS_OFF);
    sim_port_set_can_state(h->port[0], HAL_CAN_ERROR_ACTIVE);
    h_run(h, 5000);
    assert_int_equal(h->last_diag.bus_offs, 2);
    /* the link down for 1.5 s: nothing gets out; back: a DIAG within a few ticks */
    sim_port_set_can_state(h->port[0], HAL_CAN_STOPPED);
    h_run(h, 1000);
    d0 = h->fc_seen[PROTO_FC_DIAG];
    h_run(h, 1500000);
    assert_int_equal(h->fc_seen[PROTO_FC_DIAG], d0);
    sim_port_set_can_state(h->port[0], HAL_CAN_ERROR_ACTIVE);
    uint64_t back = h->now_us;
    h_run(h, 3000);
    assert_int_equal(h->fc_seen[PROTO_FC_DIAG] - d0, 1);
    print_message("link back: DIAG after %u us\n", (unsigned)(h->last_diag_us - back));
    assert_int_equal(h->last_diag.link_downs, 1);
    assert_int_equal(h->last_diag.bus_offs, 2);
    assert_int_equal(h->last_diag.can_state, PROTO_CAN_ERROR_ACTIVE);
    assert_true(h->last_diag.tx_dropped > 0u); /* what the stopped controller refused */
    /* diag_ms is a parameter: 200 ms gives five a second, 0 none at all */
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_U32, 0x0014, U(200), NULL), PROTO_PST_OK);
    h_run(h, 10000);
    d0 = h->fc_seen[PROTO_FC_DIAG];
    h_run(h, 1000000);
    assert_int_equal(h->fc_seen[PROTO_FC_DIAG] - d0, 5);
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_U32, 0x0014, U(0), NULL), PROTO_PST_OK);
    d0 = h->fc_seen[PROTO_FC_DIAG];
    sim_port_set_can_state(h->port[0], HAL_CAN_ERROR_PASSIVE);
    h_run(h, 2000000);
    assert_int_equal(h->fc_seen[PROTO_FC_DIAG], d0);
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_U32, 0x0014, U(60001), NULL),
                     PROTO_PST_OUT_OF_RANGE);
}

/* Other legs' DIAG and JOINT frames are their traffic like their HEARTBEAT (FOREIGN), never
 * unknown frames (UNKNOWN_ID, which the heartbeat reports as refused): also with this node's
 * own id (a reused id) and with the filters off, where every frame reaches ingest. */
static void other_legs_diag_and_joint(void **state)
{
    (void)state;
    harness_t *h = one_leg();
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_U32, 0x0013, U(0), NULL), PROTO_PST_OK);
    node_status_t s0 = st();
    proto_diag_t dg = {PROTO_CAN_ERROR_ACTIVE, 1, 2, 3, 4, 5, 6};
    proto_joint_t jt = {{0.1f, 0.2f, 0.3f}, 7, 0, 0, 0.01f};
    proto_frame_t f;
    for (uint8_t node = 1; node <= 3; node++) {
        assert_int_equal(proto_pack_diag(node, &dg, &f), PROTO_OK);
        assert_true(node_on_frame(&h->node[0], &f, h->now_us));
        assert_int_equal(proto_pack_joint(node, &jt, &f), PROTO_OK);
        assert_true(node_on_frame(&h->node[0], &f, h->now_us));
    }
    h_run(h, 2000);
    node_status_t s1 = st();
    assert_int_equal(s1.rx_drop[NODE_DROP_UNKNOWN_ID], s0.rx_drop[NODE_DROP_UNKNOWN_ID]);
    assert_int_equal(s1.rx_drop[NODE_DROP_FOREIGN] - s0.rx_drop[NODE_DROP_FOREIGN], 6);
    assert_int_equal(s1.state, s0.state);
}

/* A drive that does not follow: the feedback of hal/sim held a fixed offset from every
 * command (e.g. the knee 0.4 rad off), set again after every tick. */
static void run_lagging(harness_t *h, uint64_t duration_us, float knee_off)
{
    for (uint64_t t = 0; t < duration_us; t += TICK) {
        h_run(h, TICK);
        hal_joint_feedback_t fb;
        memset(&fb, 0, sizeof fb);
        for (unsigned j = 0; j < HAL_JOINTS; j++) {
            fb.position[j] = h->port[0]->stats.joint_pos[j] + (j == 2u ? knee_off : 0.0f);
        }
        sim_port_set_feedback(h->port[0], &fb);
    }
}

static hal_ops_t fb_ops;

static int read_fails(void *ctx, hal_joint_feedback_t *fb)
{
    (void)ctx;
    (void)fb;
    return HAL_EIO;
}

/* JOINT: the measured angles beside the commanded ones at joint_ms (200 ms), the tracking
 * error against the command the drives had and the lagging flag above track_err_max; no
 * JOINT from a port without joint_read, and joints marked unmeasured when the read fails. */
static void joint_telemetry(void **state)
{
    (void)state;
    harness_t *h = one_leg();
    assert_true(h_start(h, PROTO_GAIT_TROT, 2.0, 500000));
    /* ideal drives (hal/sim: the feedback is the last command): no tracking error */
    uint32_t j0 = h->fc_seen[PROTO_FC_JOINT];
    h_run(h, 1000000);
    assert_int_equal(h->fc_seen[PROTO_FC_JOINT] - j0, 5);
    assert_int_equal(h->last_joint.valid, 7);
    assert_int_equal(h->last_joint.fault, 0);
    assert_int_equal(h->last_joint.lagging, 0);
    assert_float_equal(h->last_joint.track_err, 0.0f, 0.0f);
    /* JOINT at 20 ms from here, so that a LEG_STATE goes out within a few ticks of it */
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_U32, 0x0015, U(20), NULL), PROTO_PST_OK);
    /* the knee 0.4 rad off what it is told: measured = commanded + 0.4, flagged */
    run_lagging(h, 200000, 0.4f);
    proto_joint_t jt = h->last_joint;
    proto_leg_state_t ls = h->last_ls;
    print_message("lagging knee: commanded %.4f, measured %.4f, track_err %.3f rad, lagging %u\n",
                  (double)ls.joint[2], (double)jt.joint[2], (double)jt.track_err,
                  (unsigned)jt.lagging);
    assert_int_equal(jt.lagging, 1);
    assert_float_equal(jt.track_err, 0.4f, 0.002f);
    /* LEG_STATE went out a few ticks apart: the walk moves the knee by < 0.03 rad meanwhile */
    assert_float_equal(jt.joint[2] - ls.joint[2], 0.4f, 0.03f);
    assert_float_equal(jt.joint[0], ls.joint[0], 0.03f);
    /* below the threshold (0.35 rad by default): an error, not lagging */
    run_lagging(h, 200000, -0.1f);
    assert_int_equal(h->last_joint.lagging, 0);
    assert_float_equal(h->last_joint.track_err, 0.1f, 0.002f);
    /* a threshold of 0.05 rad flags it */
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_F32, 0x0016, F(0.05f), NULL),
                     PROTO_PST_OK);
    run_lagging(h, 200000, -0.1f);
    assert_int_equal(h->last_joint.lagging, 1);
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_F32, 0x0016, F(0.6f), NULL),
                     PROTO_PST_OUT_OF_RANGE);
    /* joint_ms 0: none */
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_U32, 0x0015, U(0), NULL), PROTO_PST_OK);
    j0 = h->fc_seen[PROTO_FC_JOINT];
    h_run(h, 500000);
    assert_int_equal(h->fc_seen[PROTO_FC_JOINT], j0);

    /* a port without joint_read: no JOINT at all */
    h_init(h, 1, 4, 100, 50, 77);
    hal_t sim = sim_port_hal(h->port[0]);
    fb_ops = *sim.ops;
    fb_ops.joint_read = NULL;
    hal_t hal = {&fb_ops, sim.ctx};
    node_config_t cfg;
    node_config_default(&cfg, 1, 0, 4);
    assert_int_equal(node_init(&h->node[0], &hal, &cfg, 0u), HAL_OK);
    assert_true(h_start(h, PROTO_GAIT_TROT, 2.0, 500000));
    h_run(h, 500000);
    assert_int_equal(h->fc_seen[PROTO_FC_JOINT], 0);
    assert_true(h->fc_seen[PROTO_FC_LEG_STATE] > 0u);
    /* a joint_read that fails: JOINT says no joint was measured */
    h_init(h, 1, 4, 100, 50, 77);
    sim = sim_port_hal(h->port[0]);
    fb_ops = *sim.ops;
    fb_ops.joint_read = read_fails;
    hal.ops = &fb_ops;
    hal.ctx = sim.ctx;
    assert_int_equal(node_init(&h->node[0], &hal, &cfg, 0u), HAL_OK);
    h_run(h, 500000);
    assert_true(h->fc_seen[PROTO_FC_JOINT] >= 2u); /* 500 ms at 200 ms */
    assert_int_equal(h->last_joint.valid, 0);
    assert_float_equal(h->last_joint.joint[2], 0.0f, 0.0f);
    assert_float_equal(h->last_joint.track_err, 0.0f, 0.0f);
}

/* A controller the port stopped (HAL_CAN_STOPPED, e.g. the interface taken down) takes the
 * node off the bus: an error bit the node reports, not latched. Nothing gets out while it is
 * down; once the link is back EMCY BUS_STOPPED is set, a HEARTBEAT shows it (error register
 * COMM) and then EMCY clears it. */
static void can_down_is_reported(void **state)
{
    (void)state;
    harness_t *h = one_leg();
    h_run(h, 200000);
    uint32_t set0 = h->emcy_set, clr0 = h->emcy_clear, hb0 = h->fc_seen[PROTO_FC_HEARTBEAT];
    sim_port_set_can_state(h->port[0], HAL_CAN_STOPPED);
    h_run(h, 300000);
    assert_true((st().error & NODE_ERR_CAN_DOWN) != 0u);
    assert_int_equal(h->emcy_set, set0); /* nothing got out */
    assert_int_equal(h->fc_seen[PROTO_FC_HEARTBEAT], hb0);
    assert_int_equal(st().state, NODE_PREOP); /* not a fault */
    h->hb_error_or = 0u;
    sim_port_set_can_state(h->port[0], HAL_CAN_ERROR_ACTIVE);
    unsigned t_set = 0, t_hb = 0, t_clear = 0;
    for (unsigned t = 1; t <= 200u; t++) {
        h_run(h, TICK);
        if (t_set == 0u && h->emcy_set != set0) {
            t_set = t;
            assert_int_equal(h->last_emcy.code, PROTO_FAULT_BUS_STOPPED);
            assert_int_equal(h->last_emcy.action, PROTO_EMCY_SET);
        }
        if (t_hb == 0u && (h->hb_error_or & PROTO_ERR_COMM) != 0u) {
            t_hb = t;
        }
        if (t_clear == 0u && h->emcy_clear != clr0) {
            t_clear = t;
            assert_int_equal(h->last_emcy.code, PROTO_FAULT_BUS_STOPPED);
            assert_int_equal(h->last_emcy.action, PROTO_EMCY_CLEARED);
        }
    }
    print_message("link back: EMCY set after %u ms, HEARTBEAT with it %u ms, EMCY cleared %u ms\n",
                  t_set, t_hb, t_clear);
    assert_true(t_set > 0u && t_set <= 2u); /* at once */
    assert_true(t_hb >= t_set && t_clear > t_hb);
    assert_int_equal(h->emcy_set - set0, 1);
    assert_int_equal(h->emcy_clear - clr0, 1);
    assert_true((st().error & NODE_ERR_CAN_DOWN) == 0u);
}

/* A port with servo outputs: hal/sim's ops plus a joint_set_cal that records what it got
 * and, like a real port, refuses pulses it cannot emit (here: above CAL.max_pulse). */
static struct {
    uint32_t calls;
    uint32_t calls_with_outputs_on;
    uint16_t max_pulse;
    hal_servo_cal_t cal[HAL_JOINTS];
} CAL;
static hal_ops_t cal_ops;

static int rec_set_cal(void *ctx, const hal_servo_cal_t cal[HAL_JOINTS])
{
    sim_port_t *p = ctx;
    CAL.calls++;
    CAL.calls_with_outputs_on += p->stats.joints_enabled ? 1u : 0u;
    for (unsigned j = 0; j < HAL_JOINTS; j++) {
        if (cal[j].min_us > CAL.max_pulse || cal[j].max_us > CAL.max_pulse) {
            return HAL_EINVAL;
        }
    }
    memcpy(CAL.cal, cal, sizeof CAL.cal);
    return HAL_OK;
}

static void servo_calibration(void **state)
{
    (void)state;
    harness_t *h = &H;
    h_init(h, 1, 4, 100, 50, 77);
    hal_t sim = sim_port_hal(h->port[0]);
    cal_ops = *sim.ops;
    cal_ops.joint_set_cal = rec_set_cal;
    memset(&CAL, 0, sizeof CAL);
    CAL.max_pulse = 2200u;
    hal_t hal = {&cal_ops, sim.ctx};
    node_config_t cfg;
    node_config_default(&cfg, 1, 0, 4);
    assert_int_equal(node_init(&h->node[0], &hal, &cfg, 0u), HAL_OK);
    /* node_init hands the (default) calibration to the port. */
    assert_int_equal(CAL.calls, 1);
    for (unsigned j = 0; j < HAL_JOINTS; j++) {
        assert_int_equal(CAL.cal[j].min_us, 1000);
        assert_int_equal(CAL.cal[j].max_us, 2000);
        assert_float_equal(CAL.cal[j].min_rad, j == 2u ? 0.0f : -1.5707964f, 0.0f);
        assert_float_equal(CAL.cal[j].max_rad, j == 2u ? 3.1415927f : 1.5707964f, 0.0f);
    }
    h_run(h, 2000);
    assert_int_equal(st().state, NODE_PREOP);
    /* A bad calibration is refused by the node with its status; the port hears nothing. */
    proto_param_value_t v;
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_U32, 0x0080, U(400), NULL),
                     PROTO_PST_OUT_OF_RANGE);
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_U32, 0x0083, U(1000), NULL),
                     PROTO_PST_OUT_OF_RANGE); /* the same pulse at both ends */
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_F32, 0x0089, F(-2.0f), NULL),
                     PROTO_PST_OUT_OF_RANGE); /* max angle below min */
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_F32, 0x0086, F(NAN), NULL),
                     PROTO_PST_NOT_FINITE);
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_F32, 0x0080, F(1000.0f), NULL),
                     PROTO_PST_WRONG_TYPE);
    assert_int_equal(CAL.calls, 1);
    assert_int_equal(param(PROTO_PARAM_READ, 0, 0x0080, U(0), &v), PROTO_PST_OK);
    assert_int_equal(v.u32, 1000u);
    /* A good one reaches the port at once, with the other joints unchanged. */
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_U32, 0x0084, U(2100), NULL),
                     PROTO_PST_OK);
    assert_int_equal(CAL.calls, 2);
    assert_int_equal(CAL.cal[1].max_us, 2100);
    assert_int_equal(CAL.cal[0].max_us, 2000);
    assert_int_equal(CAL.cal[2].max_us, 2000);
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_F32, 0x0088, F(-0.5f), NULL),
                     PROTO_PST_OK);
    assert_int_equal(CAL.calls, 3);
    assert_float_equal(CAL.cal[2].min_rad, -0.5f, 0.0f);
    /* One the port refuses (2400 us: beyond this port's 2200) is undone: OUT_OF_RANGE. */
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_U32, 0x0085, U(2400), NULL),
                     PROTO_PST_OUT_OF_RANGE);
    assert_int_equal(CAL.calls, 4);
    assert_int_equal(CAL.cal[2].max_us, 2000);
    assert_int_equal(param(PROTO_PARAM_READ, 0, 0x0085, U(0), &v), PROTO_PST_OK);
    assert_int_equal(v.u32, 2000u);
    /* With the outputs on it cannot be written: walking, and in PREOP after STOP (the legs
     * hold their stance, outputs on). */
    assert_true(h_start(h, PROTO_GAIT_TROT, 2.0, 3500000));
    assert_true(h->port[0]->stats.joints_enabled);
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_U32, 0x0081, U(1200), NULL),
                     PROTO_PST_WRONG_STATE);
    assert_int_equal(sim_master_cmd(&h->master, 1, PROTO_CMD_STOP), HAL_OK);
    h_run(h, 5000);
    assert_int_equal(st().state, NODE_PREOP);
    assert_true(h->port[0]->stats.joints_enabled);
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_U32, 0x0081, U(1200), NULL),
                     PROTO_PST_WRONG_STATE);
    assert_int_equal(CAL.calls, 4);
    /* DEFAULTS with the outputs on: the default calibration waits until the outputs are off
     * (the next RESET). */
    assert_int_equal(param(PROTO_PARAM_DEFAULTS, 0, 0, U(0), NULL), PROTO_PST_OK);
    assert_int_equal(CAL.calls, 4);
    assert_int_equal(sim_master_cmd(&h->master, 1, PROTO_CMD_RESET), HAL_OK);
    h_run(h, 5000);
    /* RESET: outputs off, the calibration handed over again (now the defaults). */
    assert_int_equal(st().state, NODE_PREOP);
    assert_false(h->port[0]->stats.joints_enabled);
    assert_int_equal(CAL.calls, 5);
    assert_int_equal(CAL.cal[1].max_us, 2000);
    assert_float_equal(CAL.cal[2].min_rad, 0.0f, 0.0f);
    assert_int_equal(CAL.calls_with_outputs_on, 0);
}

/* A control loop that stalls for 200 ms (a Linux process descheduled, a flash erase) must not
 * make the joints jump when it comes back: the output limiter and the command ramps use a dt
 * capped at two tick periods, so one tick moves a joint by at most joint_rate_max x 2 ms
 * (16 mrad), whatever the stall and wherever in the step it falls. */
static void stall_never_jumps(void **state)
{
    (void)state;
    harness_t *h = one_leg();
    h->master.motion.vx = 0.2f;
    assert_true(h_start(h, PROTO_GAIT_TROT, 2.0, 3500000));
    float worst = 0.0f;
    for (unsigned k = 0; k < 10u; k++) {
        h_run(h, 37000u); /* a different place in the step each time */
        h_measure(h, false);
        h->master.motion.vx = k % 2u == 0u ? 0.5f : 0.0f; /* and a MOTION step meanwhile */
        h_stall(h, 200000u);
        h_run(h, TICK);
        float step = h->port[0]->stats.max_joint_step;
        worst = step > worst ? step : worst;
        if (step > 8.0f * 2.0f * (float)TICK * 1e-6f + 1e-6f) {
            fail_msg("stall %u: a joint moved %.4f rad in one tick", k, (double)step);
        }
        h_run(h, 300000u);
    }
    print_message("largest joint step in the tick after a 200 ms stall: %.4f rad\n", (double)worst);
    assert_int_equal(st().state, NODE_WALKING);
}

/* A port whose drives refuse to switch off: hal/sim's ops with a joint_enable that fails for
 * false while DRIVE.stuck. */
static struct {
    bool stuck;
    uint32_t off_calls;
} DRIVE;
static hal_ops_t stuck_ops;

static int stuck_enable(void *ctx, bool on)
{
    if (!on) {
        DRIVE.off_calls++;
        if (DRIVE.stuck) {
            return HAL_EIO;
        }
    }
    return sim_port_hal(ctx).ops->joint_enable(ctx, on);
}

/* ESTOP while the drives refuse to switch off: the refusal is not taken as success. The node
 * latches the joint error (EMCY), keeps reporting the outputs on (they may be), writes no
 * joint command, and asks for the disable again every tick until the port says off. */
static void failed_disable_is_reported(void **state)
{
    (void)state;
    harness_t *h = &H;
    h_init(h, 1, 4, 100, 50, 77);
    hal_t sim = sim_port_hal(h->port[0]);
    stuck_ops = *sim.ops;
    stuck_ops.joint_enable = stuck_enable;
    memset(&DRIVE, 0, sizeof DRIVE);
    hal_t hal = {&stuck_ops, sim.ctx};
    node_config_t cfg;
    node_config_default(&cfg, 1, 0, 4);
    assert_int_equal(node_init(&h->node[0], &hal, &cfg, h->now_us), HAL_OK);
    assert_true(h_start(h, PROTO_GAIT_TROT, 2.0, 3500000));
    assert_true((st().flags & NODE_FLAG_OUTPUTS_ON) != 0u);
    DRIVE.stuck = true;
    uint32_t set0 = h->emcy_set;
    assert_int_equal(sim_master_estop(&h->master, PROTO_ESTOP_OPERATOR), HAL_OK);
    h_run(h, 5000);
    uint32_t writes = h->port[0]->stats.joint_writes;
    h_run(h, 20000);
    node_status_t s = st();
    assert_int_equal(s.state, NODE_ESTOP);
    assert_true((s.error & NODE_ERR_JOINT) != 0u);
    assert_true((s.flags & NODE_FLAG_OUTPUTS_ON) != 0u);      /* not known to be off */
    assert_true(h->emcy_set >= set0 + 2u);                    /* ESTOP and the joint fault */
    assert_true(DRIVE.off_calls >= 20u);                      /* asked again every tick */
    assert_int_equal(h->port[0]->stats.joint_writes, writes); /* and nothing commanded */
    /* The drives come back: off at the next tick, the fault stays latched until RESET. */
    DRIVE.stuck = false;
    h_run(h, 2000);
    s = st();
    assert_true((s.flags & NODE_FLAG_OUTPUTS_ON) == 0u);
    assert_false(h->port[0]->stats.joints_enabled);
    assert_true((s.error & NODE_ERR_JOINT) != 0u);
    uint32_t calls = DRIVE.off_calls;
    h_run(h, 10000);
    assert_int_equal(DRIVE.off_calls, calls); /* off: no more asking */
}

/* Defaults must stand and walk: a node with default parameters on hal/sim, whose drives keep
 * the servo rules once the node has handed them its calibration (sim_flash.h: a write outside
 * the calibrated angle range is refused), goes START -> STANDING -> WALKING through gaits
 * without FAULT and without one refused joint_write, for every leg of a quadruped and of a
 * hexapod. (A default knee servo of -90..+90 degrees against a stance at 1.59 rad faulted at
 * the neutral stance.) */
static void defaults_walk_every_leg(void **state)
{
    (void)state;
    static const struct {
        uint8_t legs;
        uint8_t gait[2];
    } robots[] = {{4u, {PROTO_GAIT_WALK, PROTO_GAIT_TROT}},
                  {6u, {PROTO_GAIT_TRIPOD, PROTO_GAIT_HEXAPOD_WAVE}}};
    for (unsigned r = 0; r < 2u; r++) {
        for (uint8_t leg = 0; leg < robots[r].legs; leg++) {
            harness_t *h = &H;
            h_init(h, 1, robots[r].legs, 100, 50, 100u + leg);
            hal_t hal = sim_port_hal(h->port[0]);
            node_config_t cfg;
            node_config_default(&cfg, 1, leg, robots[r].legs);
            assert_int_equal(node_init(&h->node[0], &hal, &cfg, 0u), HAL_OK);
            h->master.motion.vx = 0.15f;
            assert_true(h_start(h, robots[r].gait[0], 1.5, 3500000));
            assert_true(h->port[0]->cal_set); /* the servo rules are in force */
            uint64_t t_stand = h_change_time(h, 0, NODE_STANDING, 0u);
            assert_true(t_stand != UINT64_MAX);
            assert_true(h_change_time(h, 0, NODE_WALKING, t_stand) != UINT64_MAX);
            h->master.gait = robots[r].gait[1];
            h_run(h, 3000000);
            node_status_t s = st();
            if (s.state != NODE_WALKING || h->port[0]->stats.joint_refused != 0u ||
                h_change_time(h, 0, NODE_FAULT, 0u) != UINT64_MAX || s.error != 0u) {
                fail_msg("%u legs, leg %u: state %d, error 0x%04x, %u joint writes refused",
                         robots[r].legs, leg, (int)s.state, (unsigned)s.error,
                         (unsigned)h->port[0]->stats.joint_refused);
            }
            assert_int_equal(s.gait, robots[r].gait[1]);
        }
    }
}

/* A parameter set whose neutral stance is out of reach (param_check_stance): in PREOP it is
 * reported (CONFIG in the error register, EMCY set; not latched: a robot file's writes pass
 * through such sets), START is refused and SAVE too, and once a write puts the stance back in
 * reach it clears (EMCY cleared) and START works. Loaded from the store at a boot, such a set
 * is a fault. */
static void unreachable_stance(void **state)
{
    (void)state;
    harness_t *h = one_leg();
    uint32_t set0 = h->emcy_set, clr0 = h->emcy_clear;
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_F32, 0x005A, F(0.45f), NULL),
                     PROTO_PST_OK); /* body height beyond thigh + calf */
    h_run(h, 2000);
    assert_true((st().error & NODE_ERR_CONFIG) != 0u);
    assert_int_equal(h->emcy_set - set0, 1);
    assert_int_equal(st().state, NODE_PREOP);
    assert_int_equal(param(PROTO_PARAM_SAVE, 0, 0, U(0), NULL), PROTO_PST_OUT_OF_RANGE);
    sim_master_set_rate(&h->master, h->now_us, 1.0);
    sim_master_run(&h->master, true, h->now_us);
    h_run(h, 100000);
    uint32_t wrong0 = st().rx_drop[NODE_DROP_WRONG_STATE];
    assert_int_equal(sim_master_cmd(&h->master, 0, PROTO_CMD_START), HAL_OK);
    h_run(h, 5000);
    assert_int_equal(st().state, NODE_PREOP);
    assert_int_equal(st().rx_drop[NODE_DROP_WRONG_STATE], wrong0 + 1u);
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_F32, 0x005A, F(0.28f), NULL),
                     PROTO_PST_OK);
    h_run(h, 2000);
    assert_true((st().error & NODE_ERR_CONFIG) == 0u);
    assert_int_equal(h->emcy_clear - clr0, 1);
    assert_int_equal(sim_master_cmd(&h->master, 0, PROTO_CMD_START), HAL_OK);
    h_run(h, 5000);
    assert_int_equal(st().state, NODE_STANDING);
    /* The same set in the store (written by another tool): FAULT at the next boot. */
    param_values_t v;
    param_defaults(&v, 1, 0, 4, 1000u);
    v.body_height = 0.45f;
    static uint8_t img[512];
    size_t n = param_image_build(&v, img, sizeof img);
    assert_int_equal(sim_store_commit(&h->port[0]->store, img, n), HAL_OK);
    uint64_t t_reset = h->now_us;
    assert_int_equal(sim_master_cmd(&h->master, 1, PROTO_CMD_RESET), HAL_OK);
    h_run(h, 5000);
    assert_true(h_change_time(h, 0, NODE_FAULT, t_reset) != UINT64_MAX);
    assert_true((st().error & NODE_ERR_CONFIG) != 0u);
    /* CLEAR_FAULT: PREOP, the problem still reported, START still refused until fixed. */
    assert_int_equal(sim_master_cmd(&h->master, 1, PROTO_CMD_CLEAR_FAULT), HAL_OK);
    h_run(h, 5000);
    assert_int_equal(st().state, NODE_PREOP);
    assert_true((st().error & NODE_ERR_CONFIG) != 0u);
    assert_int_equal(sim_master_cmd(&h->master, 0, PROTO_CMD_START), HAL_OK);
    h_run(h, 5000);
    assert_int_equal(st().state, NODE_PREOP);
}

/* The tick period is a parameter that applies at a boot: a write changes nothing yet (the
 * node keeps ticking at the period it booted with); saved, a RESET applies it, and the port's
 * loop (here the harness, as hal/linux/legnode.c and hal/stm32g4/main.c) reads the period
 * again after the RESET and ticks the node at it. */
static void tick_period_applies_at_reset(void **state)
{
    (void)state;
    harness_t *h = one_leg();
    assert_int_equal(param(PROTO_PARAM_WRITE, PROTO_PTYPE_U32, 0x0004, U(2000), NULL),
                     PROTO_PST_OK);
    assert_int_equal(node_tick_period_us(&h->node[0]), 1000);
    assert_int_equal(param(PROTO_PARAM_SAVE, 0, 0, U(0), NULL), PROTO_PST_OK);
    assert_int_equal(sim_master_cmd(&h->master, 1, PROTO_CMD_RESET), HAL_OK);
    h_run(h, 10000);
    assert_int_equal(st().state, NODE_PREOP);
    assert_int_equal(node_tick_period_us(&h->node[0]), 2000);
    uint32_t ticks0 = st().ticks;
    h_run(h, 1000000);
    assert_int_equal(st().ticks - ticks0, 500);
    /* And it walks at 500 Hz, the output limiter scaled to the tick. */
    h_measure(h, false);
    assert_true(h_start(h, PROTO_GAIT_TROT, 2.0, 3500000));
    assert_true(h->step_max <= 8.0f * 0.002f + 1e-6f);
}

static void init_refuses_bad_config(void **state)
{
    (void)state;
    harness_t *h = one_leg();
    hal_t hal = sim_port_hal(h->port[0]);
    node_config_t c;
    node_config_default(&c, 0, 0, 4);
    assert_int_equal(node_init(&node_ram_probe, &hal, &c, 0), HAL_EINVAL);
    node_config_default(&c, 1, 4, 4);
    assert_int_equal(node_init(&node_ram_probe, &hal, &c, 0), HAL_EINVAL);
    node_config_default(&c, 1, 0, 4);
    c.tick_us = 50;
    assert_int_equal(node_init(&node_ram_probe, &hal, &c, 0), HAL_EINVAL);
    node_tick(&node_ram_probe, 1000); /* a no-op on an unusable node */
    /* A port without joint_enable cannot switch its drives off: refused (hal/README.md). */
    node_config_default(&c, 1, 0, 4);
    static hal_ops_t no_enable;
    no_enable = *hal.ops;
    no_enable.joint_enable = NULL;
    hal_t bad = {&no_enable, hal.ctx};
    assert_int_equal(node_init(&node_ram_probe, &bad, &c, 0), HAL_EINVAL);
    c.tick_us = 500; /* a 2 kHz tick is fine */
    assert_int_equal(node_init(&node_ram_probe, &hal, &c, 0), HAL_OK);
    assert_int_equal(node_tick_period_us(&node_ram_probe), 500);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(boot_and_start),
        cmocka_unit_test(estop_from_walking_and_reset),
        cmocka_unit_test(estop_from_another_leg),
        cmocka_unit_test(clock_id_of_other_shapes_is_foreign),
        cmocka_unit_test(stop_goes_to_preop_at_neutral),
        cmocka_unit_test(joint_fault_latches_until_cleared),
        cmocka_unit_test(param_service_over_can),
        cmocka_unit_test(telemetry_rates),
        cmocka_unit_test(parameter_writes_keep_the_filters),
        cmocka_unit_test(store_save_corrupt_and_io_error),
        cmocka_unit_test(save_survives_a_power_cut),
        cmocka_unit_test(bus_off_and_rx_overflow),
        cmocka_unit_test(bus_off_clears_after_recovery),
        cmocka_unit_test(diag_rate_and_changes),
        cmocka_unit_test(other_legs_diag_and_joint),
        cmocka_unit_test(joint_telemetry),
        cmocka_unit_test(can_down_is_reported),
        cmocka_unit_test(servo_calibration),
        cmocka_unit_test(stall_never_jumps),
        cmocka_unit_test(failed_disable_is_reported),
        cmocka_unit_test(defaults_walk_every_leg),
        cmocka_unit_test(unreachable_stance),
        cmocka_unit_test(tick_period_applies_at_reset),
        cmocka_unit_test(init_refuses_bad_config),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
