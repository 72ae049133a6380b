/* The fault matrix of the leg node on hal/sim: one test per row, each asserting figures.
 * Robot: 4 legs (ids 1..4), trot at 2 cycles/s, vx 0.2 m/s, 1 kHz tick, GAIT_CLOCK 100 Hz and
 * MOTION 50 Hz unless the row says otherwise. Phase error is measured every tick on every
 * node against the master's exact phase. Output continuity: the largest joint step per tick
 * seen by the sim drives must stay within the output limiter's bound, joint_rate_max * tick
 * (8 mrad at the defaults). State change times are checked against the ladder thresholds
 * (firmware/README.md) within one tick.
 *
 * Built twice: test_node_matrix on the open bus, test_node_matrix_auth (LEG_MATRIX_AUTH) with
 * the authenticated mode on (every node keyed, the master signing and answering challenges;
 * the faults hit a frame and its AUTH frame together, as a sender's would). The rows are the
 * same; where authentication changes what a node counts, the row says so. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "node_harness.h"

#define TICK_US  1000u
#define STEP_MAX (8.0f * 0.001f + 1e-6f) /* joint_rate_max 8 rad/s at a 1 ms tick */
#define RATE     2.0
#define CLOCK_ID PROTO_ID(PROTO_FC_GAIT_CLOCK, 0)
#define STALE_US 50000u   /* clock_stale_ms */
#define HOLD_US  200000u  /* clock_hold_ms */
#define SAFE_US  1000000u /* clock_safe_ms */
#define RUN_US   (5000000u / LEG_TEST_SCALE + 1000000u)

static harness_t H;

#ifdef LEG_MATRIX_AUTH
#define AUTH_ON true
#else
#define AUTH_ON false
#endif

static const uint8_t KEY[AUTH_KEY_LEN] = {0x52, 0x6f, 0x62, 0x6f, 0x74, 0x2d, 0x6b, 0x65,
                                          0x79, 0x2d, 0x6d, 0x61, 0x74, 0x72, 0x69, 0x78};

/* h_init, then the authenticated mode when this build runs the matrix with it. */
static void m_init(harness_t *h, uint32_t clock_hz, uint64_t seed)
{
    h_init(h, 4, 4, clock_hz, 50, seed);
    if (AUTH_ON) {
        h_auth(h, KEY, true, KEY);
    }
}

/* Before a row's first parameter write: with authentication, the master's broadcasts get its
 * slot in sync (the first protected frame a leg sees after its boot is refused, and a
 * challenge answered). At the row's rate already: a rate step of the master leaves the
 * tracker's trim off for seconds, which is not what these rows measure. */
static void m_sync(harness_t *h)
{
    if (AUTH_ON) {
        sim_master_set_rate(&h->master, h->now_us, RATE);
        sim_master_run(&h->master, true, h->now_us);
        h_run(h, 50000);
    }
}

/* With authentication on, nothing a node refused was a genuine frame: every refusal is one the
 * row's faults explain (checked by the callers), and the gait master's slot is in sync. */
static void auth_checks(const harness_t *h)
{
    if (!AUTH_ON) {
        return;
    }
    for (unsigned i = 0; i < h->n; i++) {
        node_auth_status_t a;
        node_get_auth_status(&h->node[i], &a);
        assert_int_equal(a.mode, PROTO_AUTH_ON);
        assert_true((a.synced & 1u) != 0u);
        assert_int_equal(a.refused[AUTH_E_BAD_MAC] + a.refused[AUTH_E_KEY_ID] +
                             a.refused[AUTH_E_BEHIND] + a.refused[AUTH_E_NO_KEY],
                         0);
        assert_int_equal(h->hb_auth[i], PROTO_AUTH_ON);
    }
}

/* The sum of one refusal reason over all nodes. */
static uint32_t refusals(const harness_t *h, auth_status_t why)
{
    uint32_t n = 0;
    for (unsigned i = 0; i < h->n; i++) {
        node_auth_status_t a;
        node_get_auth_status(&h->node[i], &a);
        n += a.refused[why];
    }
    return n;
}

/* Starts trotting with the given faults on the master's GAIT_CLOCK frames, then measures. */
static harness_t *walk(uint32_t clock_hz, const sim_faults_t *faults, uint64_t seed)
{
    harness_t *h = &H;
    m_init(h, clock_hz, seed);
    h->master.motion.vx = 0.2f;
    if (faults != NULL) {
        sim_port_set_faults(h->master.port, faults);
    }
    assert_true(h_start(h, PROTO_GAIT_TROT, RATE, 3500000));
    h_measure(h, true);
    return h;
}

static void no_state_changes_since(const harness_t *h, uint64_t t0)
{
    for (unsigned k = 0; k < h->nchange; k++) {
        if (h->change[k].t_us >= t0) {
            fail_msg("node %u changed %d -> %d at %llu us", (unsigned)h->change[k].node,
                     h->change[k].from, h->change[k].to, (unsigned long long)h->change[k].t_us);
        }
    }
}

static void report(const char *row, const harness_t *h)
{
    print_message("%-22s rms %.6f max %.6f cycle, step max %.5f rad, limited ticks %u\n", row,
                  h_rms(h), h->err_max, (double)h->step_max, (unsigned)h->limited_ticks);
    if (AUTH_ON) {
        print_message("  refused: not_synced %u replay %u out_of_window %u no_frame %u missing %u "
                      "busy %u bad_mac %u\n",
                      (unsigned)refusals(h, AUTH_E_NOT_SYNCED),
                      (unsigned)refusals(h, AUTH_E_REPLAY),
                      (unsigned)refusals(h, AUTH_E_OUT_OF_WINDOW),
                      (unsigned)refusals(h, AUTH_E_NO_FRAME), (unsigned)refusals(h, AUTH_E_MISSING),
                      (unsigned)refusals(h, AUTH_E_BUSY), (unsigned)refusals(h, AUTH_E_BAD_MAC));
    }
}

static void common_checks(const harness_t *h, uint64_t t0, double rms, double max)
{
    assert_true(h->err_n > 1000u);
    assert_true(h_rms(h) <= rms);
    assert_true(h->err_max <= max);
    assert_true(h->step_max <= STEP_MAX);
    /* Continuous by construction: the output limiter never had to act. */
    assert_int_equal(h->limited_ticks, 0);
    no_state_changes_since(h, t0);
    for (unsigned i = 0; i < h->n; i++) {
        node_status_t s = h_status(h, i);
        assert_int_equal(s.state, NODE_WALKING);
        assert_int_equal(s.rx_drop[NODE_DROP_LENGTH] + s.rx_drop[NODE_DROP_RANGE] +
                             s.rx_drop[NODE_DROP_UNKNOWN_ID],
                         0);
    }
    auth_checks(h);
}

static void clean_bus(void **state)
{
    (void)state;
    harness_t *h = walk(100, NULL, 1);
    uint64_t t0 = h->now_us;
    h_run(h, RUN_US);
    report("clean bus", h);
    common_checks(h, t0, 0.0001, 0.0002);
    assert_int_equal(h_drops(h, NODE_DROP_DUPLICATE) + h_drops(h, NODE_DROP_STALE), 0);
}

static void jitter_5ms(void **state)
{
    (void)state;
    sim_faults_t f = {CLOCK_ID, 0x7FF, 0.0, 5000, 0.0, 0.0};
    harness_t *h = walk(100, &f, 2);
    uint64_t t0 = h->now_us;
    h_run(h, RUN_US);
    report("5 ms jitter", h);
    /* One-sided delays of up to 5 ms are 0.01 cycle at 2 cycles/s; the envelope loop keeps
     * the error well inside that. */
    common_checks(h, t0, 0.002, 0.006);
}

static void loss_row(double loss, double rms, double max, uint64_t seed)
{
    sim_faults_t f = {CLOCK_ID, 0x7FF, loss, 0, 0.0, 0.0};
    harness_t *h = walk(100, &f, seed);
    uint64_t t0 = h->now_us;
    h_run(h, RUN_US);
    char row[32];
    (void)snprintf(row, sizeof row, "%.0f %% loss", loss * 100.0);
    report(row, h);
    common_checks(h, t0, rms, max);
    assert_true(h->master.port->stats.tx_lost > 0u);
}

static void loss_10(void **state)
{
    (void)state;
    loss_row(0.10, 0.0001, 0.0002, 3);
}

static void loss_30(void **state)
{
    (void)state;
    loss_row(0.30, 0.0001, 0.0002, 4);
}

static void loss_50(void **state)
{
    (void)state;
    loss_row(0.50, 0.0001, 0.0003, 5);
}

static void duplicates(void **state)
{
    (void)state;
    sim_faults_t f = {CLOCK_ID, 0x7FF, 0.0, 0, 0.3, 0.0};
    harness_t *h = walk(100, &f, 6);
    uint64_t t0 = h->now_us;
    h_run(h, RUN_US);
    report("30 % duplicates", h);
    common_checks(h, t0, 0.0001, 0.0002);
    if (AUTH_ON) {
        /* Both copies are held, the AUTH frame releases one (one freshness value, used once),
         * the other waits for an authenticator that never comes: missing, never acted on. */
        assert_true(refusals(h, AUTH_E_MISSING) > 4u * 100u);
        assert_int_equal(h_drops(h, NODE_DROP_DUPLICATE), 0);
    } else {
        /* Every duplicate reached every node and was dropped by its sequence number. */
        assert_true(h_drops(h, NODE_DROP_DUPLICATE) > 4u * 100u);
    }
}

static void reordering(void **state)
{
    (void)state;
    sim_faults_t f = {CLOCK_ID, 0x7FF, 0.0, 0, 0.0, 0.2};
    harness_t *h = walk(100, &f, 7);
    uint64_t t0 = h->now_us;
    h_run(h, RUN_US);
    report("20 % reordered", h);
    /* A held-back frame arrives 10 ms late behind its successor and is dropped as stale; the
     * successor itself arrives 10 ms late too, which the envelope loop mostly ignores. */
    common_checks(h, t0, 0.0005, 0.002);
    if (AUTH_ON) {
        /* The held-back frame's AUTH is held back with it and goes behind it, ahead of its
         * successor's: the two are released in their order, none is stale, and the late one
         * is a late sample. */
        assert_int_equal(h_drops(h, NODE_DROP_STALE), 0);
        assert_true(h->master.port->stats.tx_queued > 0u);
    } else {
        assert_true(h_drops(h, NODE_DROP_STALE) > 4u * 50u);
    }
}

static void rate_row(uint32_t hz, double rms, double max)
{
    harness_t *h = walk(hz, NULL, 8 + hz);
    uint64_t t0 = h->now_us;
    h_run(h, RUN_US);
    char row[32];
    (void)snprintf(row, sizeof row, "broadcast %u Hz", (unsigned)hz);
    report(row, h);
    common_checks(h, t0, rms, max);
    uint32_t frames = h_status(h, 0).clock_frames;
    print_message("  clock frames used by node 1: %u\n", (unsigned)frames);
}

static void broadcast_50hz(void **state)
{
    (void)state;
    rate_row(50, 0.0001, 0.0002);
}

static void broadcast_100hz(void **state)
{
    (void)state;
    rate_row(100, 0.0001, 0.0002);
}

static void broadcast_200hz(void **state)
{
    (void)state;
    rate_row(200, 0.0001, 0.0002);
}

/* The tick is independent of the broadcast rate: 100 Hz broadcasts tracked by nodes ticking
 * at 250 Hz and at 2 kHz, with the output bound scaled to the tick (8 rad/s x tick). */
static void tick_row(uint32_t tick_us)
{
    harness_t *h = &H;
    h_init(h, 4, 4, 100, 50, 20 + tick_us);
    h_set_tick(h, tick_us);
    if (AUTH_ON) {
        h_auth(h, KEY, true, KEY);
    }
    h->master.motion.vx = 0.2f;
    assert_true(h_start(h, PROTO_GAIT_TROT, RATE, 3500000));
    h_measure(h, true);
    h_run(h, RUN_US);
    print_message("tick %4u us            rms %.6f max %.6f cycle, step max %.5f rad, limited "
                  "ticks %u\n",
                  (unsigned)tick_us, h_rms(h), h->err_max, (double)h->step_max,
                  (unsigned)h->limited_ticks);
    assert_int_equal(node_tick_period_us(&h->node[0]), tick_us);
    assert_true(h_rms(h) <= 0.0001);
    assert_true(h->step_max <= 8.0f * (float)tick_us * 1e-6f + 1e-6f);
    assert_int_equal(h->limited_ticks, 0);
    assert_int_equal(h_status(h, 0).state, NODE_WALKING);
}

static void tick_250hz(void **state)
{
    (void)state;
    tick_row(4000);
}

static void tick_2khz(void **state)
{
    (void)state;
    tick_row(500);
}

/* The ladder: dead reckoning from the last frame, hold at +200 ms, SAFE at +1000 ms (within a
 * tick), EMCY CLOCK_LOST set; recovery when the clock returns: 3 good samples with the foot at
 * neutral give STANDING, then WALKING, and EMCY CLOCK_LOST cleared. */
static void master_stops(void **state)
{
    (void)state;
    harness_t *h = walk(100, NULL, 9);
    h_run(h, 1000000);
    sim_master_run(&h->master, false, h->now_us);
    uint64_t t_stop = h->now_us;
    h_run(h, 100000);
    node_status_t s = h_status(h, 0);
    uint64_t last = s.last_clock_us;
    print_message("last clock %llu us, stop %llu us\n", (unsigned long long)last,
                  (unsigned long long)t_stop);
    assert_true(last <= t_stop + TICK_US && last + 11000u > t_stop);
    assert_int_equal(s.ladder, NODE_LADDER_DEAD_RECKON);
    assert_true((s.flags & NODE_FLAG_CLOCK_STALE) != 0u);
    assert_int_equal(s.state, NODE_WALKING);
    /* Dead reckoning keeps the phase within the tracked rate's error. */
    assert_true(h->err_max < 0.0005);
    h_run(h, 150000);
    s = h_status(h, 0);
    assert_int_equal(s.ladder, NODE_LADDER_HOLD);
    /* Hold: swings finish (a trot swing lasts 0.325 s), then every foot is in support and
     * stays where it is. */
    h_run(h, 450000);
    float foot[H_MAX_NODES][3];
    for (unsigned i = 0; i < h->n; i++) {
        s = h_status(h, i);
        assert_int_equal(s.stage, PROTO_STAGE_SUPPORT);
        assert_int_equal(s.ladder, NODE_LADDER_HOLD);
        memcpy(foot[i], s.foot, sizeof foot[i]);
    }
    h_run(h, 100000);
    for (unsigned i = 0; i < h->n; i++) {
        s = h_status(h, i);
        for (unsigned k = 0; k < 3u; k++) {
            assert_float_equal(s.foot[k], foot[i][k], 1e-5f);
        }
    }
    uint32_t emcy0 = h->emcy_set;
    h_run(h, 900000);
    for (unsigned i = 0; i < h->n; i++) {
        uint64_t t_safe = h_change_time(h, i, NODE_SAFE, t_stop);
        uint64_t expect = h_status(h, i).last_clock_us + SAFE_US;
        print_message("node %u: SAFE at %llu us, expected %llu us\n", i + 1u,
                      (unsigned long long)t_safe, (unsigned long long)expect);
        assert_true(t_safe != UINT64_MAX);
        assert_true(t_safe + TICK_US >= expect && t_safe <= expect + TICK_US);
        s = h_status(h, i);
        assert_int_equal(s.state, NODE_SAFE);
        assert_true((s.error & NODE_ERR_CLOCK_LOST) != 0u);
    }
    assert_int_equal(h->emcy_set - emcy0, 4);
    assert_true(h->step_max <= STEP_MAX);
    /* In SAFE the feet move to neutral at neutral_speed (0.05 m/s): at most a few seconds. */
    bool all = false;
    for (unsigned k = 0; k < 100u && !all; k++) {
        h_run(h, 100000);
        all = true;
        for (unsigned i = 0; i < h->n; i++) {
            all = all && (h_status(h, i).flags & NODE_FLAG_AT_NEUTRAL) != 0u;
        }
    }
    assert_true(all);
    print_message("all feet at neutral %llu us after the stop\n",
                  (unsigned long long)(h->now_us - t_stop));
    /* Recovery. */
    uint32_t clear0 = h->emcy_clear;
    uint64_t t_back = h->now_us;
    sim_master_run(&h->master, true, h->now_us);
    h_run(h, 3000000);
    for (unsigned i = 0; i < h->n; i++) {
        uint64_t t_stand = h_change_time(h, i, NODE_STANDING, t_back);
        assert_true(t_stand != UINT64_MAX);
        /* Third frame at t_back + 20 ms plus the frame time; neutral was reached in SAFE. With
         * authentication the first frame after a second of silence finds the slot out of
         * sync: it is refused and a challenge answered, one broadcast period more. */
        assert_true(t_stand <= t_back + (AUTH_ON ? 3u : 2u) * 10000u + 2u * TICK_US);
        assert_true(h_change_time(h, i, NODE_WALKING, t_stand) != UINT64_MAX);
        s = h_status(h, i);
        assert_int_equal(s.state, NODE_WALKING);
        assert_true((s.error & NODE_ERR_CLOCK_LOST) == 0u);
    }
    assert_int_equal(h->emcy_clear - clear0, 4);
    assert_true(h->step_max <= STEP_MAX);
    assert_int_equal(h->limited_ticks, 0);
    report("master stops", h);
}

/* The master restarts after 300 ms (hold stage) at a new phase with its sequence counter
 * reset: the tracker re-locks on the first frame (silence >= resync), the leg turns the jump
 * into a transition, the node never reaches SAFE and the outputs stay continuous. */
static void master_restarts_new_phase(void **state)
{
    (void)state;
    harness_t *h = walk(100, NULL, 10);
    h_run(h, 1000000);
    uint64_t t0 = h->now_us;
    uint32_t tr0 = h_status(h, 0).transitions;
    sim_master_run(&h->master, false, h->now_us);
    h_run(h, 300000);
    h->master.seq = 0;
    sim_master_set_phase(&h->master, h->now_us, sim_master_phase(&h->master, h->now_us) + 0.37);
    sim_master_run(&h->master, true, h->now_us);
    h_run(h, 100000);
    h_measure(h, true);
    h_run(h, 3000000);
    report("restart at new phase", h);
    assert_true(h_rms(h) <= 0.0001);
    assert_true(h->step_max <= STEP_MAX);
    assert_int_equal(h->limited_ticks, 0);
    for (unsigned i = 0; i < h->n; i++) {
        assert_int_equal(h_change_time(h, i, NODE_SAFE, t0), UINT64_MAX);
        node_status_t s = h_status(h, i);
        assert_int_equal(s.state, NODE_WALKING);
        assert_true(s.transitions > tr0);
    }
}

/* The master changes gait every cycle (trot, pace, bound, walk, ...): the node follows with
 * transitions, the outputs stay continuous and the tracking is unaffected. */
static void gait_change_every_cycle(void **state)
{
    (void)state;
    static const uint8_t seq[] = {PROTO_GAIT_PACE, PROTO_GAIT_BOUND, PROTO_GAIT_WALK,
                                  PROTO_GAIT_TROT};
    harness_t *h = walk(100, NULL, 11);
    uint64_t t0 = h->now_us;
    uint32_t tr0 = h_status(h, 0).transitions;
    unsigned changes = 0;
    for (unsigned c = 0; c < 10u; c++) {
        h->master.gait = seq[c % 4u];
        changes++;
        h_run(h, 500000); /* one cycle at 2 cycles/s */
    }
    report("gait change per cycle", h);
    common_checks(h, t0, 0.0001, 0.0002);
    /* After the last change the leg follows that gait within the planner's bound. */
    h_run(h, 4000000);
    node_status_t s = h_status(h, 0);
    assert_int_equal(s.gait, h->master.gait);
    assert_true((s.flags & NODE_FLAG_TRANSITION) == 0u);
    print_message("  transitions started: %u for %u gait changes\n",
                  (unsigned)(s.transitions - tr0), changes);
    assert_true(s.transitions - tr0 >= 2u);
}

/* Foreign traffic at 90 % bus load (29-bit ids and unused function codes): node 1 accepts
 * everything (rx_filter 0) and counts the frames, nodes 2..4 filter in the controller. None is
 * acted on and the clock still gets through. */
static void foreign_traffic_90(void **state)
{
    (void)state;
    harness_t *h = &H;
    m_init(h, 100, 12);
    h->master.motion.vx = 0.2f;
    m_sync(h);
    proto_param_req_t rq = {PROTO_PARAM_WRITE, PROTO_PTYPE_U32, 1, 0x0013, {.u32 = 0}};
    assert_int_equal(sim_master_param(&h->master, 1, &rq), HAL_OK);
    h_run(h, 10000);
    assert_int_equal(h->last_resp.status, PROTO_PST_OK);
    sim_bus_set_foreign_load(&h->bus, 0.9);
    assert_true(h_start(h, PROTO_GAIT_TROT, RATE, 3500000));
    h_measure(h, true);
    uint64_t t0 = h->now_us;
    uint64_t busy0 = h->bus.busy_ns, ns0 = h->bus.now_ns;
    h_run(h, RUN_US);
    double load = (double)(h->bus.busy_ns - busy0) / (double)(h->bus.now_ns - ns0);
    report("90 % foreign load", h);
    print_message("  bus load %.3f, foreign frames %u\n", load, (unsigned)h->bus.foreign_sent);
    assert_true(load >= 0.9);
    node_status_t s1 = h_status(h, 0);
    print_message("  node 1 foreign %u unknown %u accepted %u\n",
                  (unsigned)s1.rx_drop[NODE_DROP_FOREIGN],
                  (unsigned)s1.rx_drop[NODE_DROP_UNKNOWN_ID], (unsigned)s1.rx_accepted);
    assert_true(s1.rx_drop[NODE_DROP_FOREIGN] > 1000u);
    assert_true(h->port[1]->stats.rx_filtered > 1000u);
    /* Arbitration delays behind foreign frames act as jitter of up to a few frame times. */
    assert_true(h_rms(h) <= 0.0003);
    assert_true(h->err_max <= 0.001);
    assert_true(h->step_max <= STEP_MAX);
    /* Continuous by construction: the output limiter never had to act. */
    assert_int_equal(h->limited_ticks, 0);
    no_state_changes_since(h, t0);
    for (unsigned i = 0; i < h->n; i++) {
        node_status_t s = h_status(h, i);
        assert_int_equal(s.state, NODE_WALKING);
        assert_int_equal(s.rx_drop[NODE_DROP_LENGTH] + s.rx_drop[NODE_DROP_RANGE], 0);
    }
}

/* Sets the raw value of a signal of a message in a packed frame. */
static void set_raw(proto_frame_t *f, uint8_t fc, unsigned sig, uint32_t raw)
{
    const proto_msg_desc_t *d = proto_msg_by_fc(fc);
    assert_non_null(d);
    const proto_signal_desc_t *s = &d->signals[sig];
    for (unsigned b = 0; b < s->bit_len; b++) {
        unsigned bit = s->start_bit + b;
        uint8_t mask = (uint8_t)(1u << (bit % 8u));
        if ((raw >> b) & 1u) {
            f->data[bit / 8u] |= mask;
        } else {
            f->data[bit / 8u] &= (uint8_t)~mask;
        }
    }
}

typedef struct bad_frame {
    const char *what;
    proto_frame_t f;
    node_rx_drop_t expect;
} bad_frame_t;

/* Every kind of malformed frame, each sent 5 times while walking: counted under its reason
 * on every node, never acted on (no ESTOP, no state change, no parameter answer, tracking and
 * outputs undisturbed). */
static void malformed_frames(void **state)
{
    (void)state;
    harness_t *h = &H;
    m_init(h, 100, 13);
    h->master.motion.vx = 0.2f;
    m_sync(h);
    for (uint8_t id = 1; id <= 4u; id++) { /* accept everything, so every frame is judged */
        proto_param_req_t rq = {PROTO_PARAM_WRITE, PROTO_PTYPE_U32, id, 0x0013, {.u32 = 0}};
        assert_int_equal(sim_master_param(&h->master, id, &rq), HAL_OK);
    }
    h_run(h, 10000);
    assert_true(h_start(h, PROTO_GAIT_TROT, RATE, 3500000));
    h_measure(h, true);
    uint64_t t0 = h->now_us;
    uint32_t resp0 = h->resp_count;

    static bad_frame_t bad[28];
    unsigned nb = 0;
    proto_frame_t f;
    proto_gait_clock_t gc = {0.5f, 2.0f, 100, PROTO_GAIT_TROT, PROTO_CLOCK_RUN};
    proto_motion_t mo = {0.2f, 0.0f, 0.0f, 0.28f, 0.05f};
    proto_estop_t es = {PROTO_ESTOP_OPERATOR};
    proto_node_cmd_t nc = {PROTO_CMD_STOP};
    proto_param_req_t pr = {PROTO_PARAM_WRITE, PROTO_PTYPE_U32, 9, 0x0010, {.u32 = 7}};

#define ADD(txt, frame, why) bad[nb++] = (bad_frame_t){txt, frame, why}
    assert_int_equal(proto_pack_estop(0, &es, &f), PROTO_OK);
    f.len = 2;
    ADD("ESTOP length 2", f, NODE_DROP_LENGTH);
    assert_int_equal(proto_pack_estop(0, &es, &f), PROTO_OK);
    f.flags = PROTO_FRAME_RTR;
    ADD("ESTOP as RTR", f, NODE_DROP_FOREIGN);
    assert_int_equal(proto_pack_estop(0, &es, &f), PROTO_OK);
    f.flags = PROTO_FRAME_EXT;
    ADD("ESTOP id as 29-bit", f, NODE_DROP_FOREIGN);
    assert_int_equal(proto_pack_estop(0, &es, &f), PROTO_OK);
    f.data[0] = 9;
    ADD("ESTOP reason 9", f, NODE_DROP_RANGE);
    assert_int_equal(proto_pack_gait_clock(&gc, &f), PROTO_OK);
    f.len = 7;
    ADD("GAIT_CLOCK length 7", f, NODE_DROP_LENGTH);
    assert_int_equal(proto_pack_gait_clock(&gc, &f), PROTO_OK);
    set_raw(&f, PROTO_FC_GAIT_CLOCK, 1, 30000u);
    ADD("GAIT_CLOCK rate 30", f, NODE_DROP_RANGE);
    assert_int_equal(proto_pack_gait_clock(&gc, &f), PROTO_OK);
    set_raw(&f, PROTO_FC_GAIT_CLOCK, 3, 25u);
    ADD("GAIT_CLOCK gait 25", f, NODE_DROP_RANGE);
    assert_int_equal(proto_pack_gait_clock(&gc, &f), PROTO_OK);
    set_raw(&f, PROTO_FC_GAIT_CLOCK, 3, PROTO_GAIT_TRIPOD);
    /* Well formed: only decide, knowing the robot, refuses its gait. With authentication it
     * never gets there: held for an AUTH frame that never comes (missing). */
    ADD("GAIT_CLOCK hexapod gait", f, AUTH_ON ? NODE_DROP_AUTH : NODE_DROP_RANGE);
    assert_int_equal(proto_pack_gait_clock(&gc, &f), PROTO_OK);
    set_raw(&f, PROTO_FC_GAIT_CLOCK, 4, 2u);
    ADD("GAIT_CLOCK mode 2", f, NODE_DROP_RANGE);
    assert_int_equal(proto_pack_gait_clock(&gc, &f), PROTO_OK);
    f.id |= 5u;
    ADD("GAIT_CLOCK from node 5", f, NODE_DROP_UNKNOWN_ID);
    /* the gait clock's own path through ingest (it comes first) still drops these */
    assert_int_equal(proto_pack_gait_clock(&gc, &f), PROTO_OK);
    f.flags = PROTO_FRAME_RTR;
    ADD("GAIT_CLOCK as RTR", f, NODE_DROP_FOREIGN);
    assert_int_equal(proto_pack_gait_clock(&gc, &f), PROTO_OK);
    f.flags = PROTO_FRAME_EXT;
    ADD("GAIT_CLOCK id as 29-bit", f, NODE_DROP_FOREIGN);
    assert_int_equal(proto_pack_gait_clock(&gc, &f), PROTO_OK);
    f.flags = PROTO_FRAME_ERR;
    ADD("GAIT_CLOCK id as an error frame", f, NODE_DROP_FOREIGN);
    assert_int_equal(proto_pack_motion(&mo, &f), PROTO_OK);
    f.len = 4;
    ADD("MOTION length 4", f, NODE_DROP_LENGTH);
    assert_int_equal(proto_pack_motion(&mo, &f), PROTO_OK);
    set_raw(&f, PROTO_FC_MOTION, 0, 20000u);
    ADD("MOTION vx 20 m/s", f, NODE_DROP_RANGE);
    assert_int_equal(proto_pack_motion(&mo, &f), PROTO_OK);
    set_raw(&f, PROTO_FC_MOTION, 3, 100u);
    ADD("MOTION height 0.5 m", f, AUTH_ON ? NODE_DROP_AUTH : NODE_DROP_RANGE); /* as the gait */
    assert_int_equal(proto_pack_node_cmd(0, &nc, &f), PROTO_OK);
    f.len = 0;
    ADD("NODE_CMD length 0", f, NODE_DROP_LENGTH);
    assert_int_equal(proto_pack_node_cmd(0, &nc, &f), PROTO_OK);
    f.data[0] = 9;
    ADD("NODE_CMD command 9", f, NODE_DROP_RANGE);
    for (uint8_t id = 1; id <= 4u; id++) {
        assert_int_equal(proto_pack_param_req(id, &pr, &f), PROTO_OK);
        f.len = 3;
        ADD("PARAM_REQ length 3", f, NODE_DROP_LENGTH);
    }
    memset(&f, 0, sizeof f);
    f.id = PROTO_ID(0xF, 0); /* the one function code the table leaves unassigned */
    f.len = 2;
    ADD("function 0xF broadcast", f, NODE_DROP_UNKNOWN_ID);
#undef ADD
    uint32_t before[NODE_DROP_KINDS] = {0};
    for (unsigned k = 0; k < NODE_DROP_KINDS; k++) {
        before[k] = h_drops(h, (node_rx_drop_t)k);
    }
    uint32_t expect[NODE_DROP_KINDS] = {0};
    for (unsigned r = 0; r < 5u; r++) {
        for (unsigned k = 0; k < nb; k++) {
            assert_int_equal(sim_master_raw(&h->master, &bad[k].f), HAL_OK);
            h_run(h, 2000);
            bool to_one = PROTO_ID_FC(bad[k].f.id) == PROTO_FC_PARAM_REQ;
            expect[bad[k].expect] += to_one ? 1u : 4u;
        }
    }
    h_run(h, 500000);
    for (unsigned k = 0; k < NODE_DROP_KINDS; k++) {
        uint32_t got = h_drops(h, (node_rx_drop_t)k) - before[k];
        print_message("  drop kind %u: %u (expected %u)\n", k, (unsigned)got, (unsigned)expect[k]);
        if (k == NODE_DROP_FOREIGN) {
            assert_true(got >= expect[k]); /* plus the other legs' telemetry */
        } else if (k != NODE_DROP_DUPLICATE && k != NODE_DROP_STALE) {
            assert_int_equal(got, expect[k]);
        }
    }
    report("malformed frames", h);
    assert_int_equal(h->resp_count, resp0);
    assert_true(h_rms(h) <= 0.0001);
    assert_true(h->step_max <= STEP_MAX);
    no_state_changes_since(h, t0);
    for (unsigned i = 0; i < h->n; i++) {
        assert_int_equal(h_status(h, i).state, NODE_WALKING);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(clean_bus),
        cmocka_unit_test(jitter_5ms),
        cmocka_unit_test(loss_10),
        cmocka_unit_test(loss_30),
        cmocka_unit_test(loss_50),
        cmocka_unit_test(duplicates),
        cmocka_unit_test(reordering),
        cmocka_unit_test(broadcast_50hz),
        cmocka_unit_test(broadcast_100hz),
        cmocka_unit_test(broadcast_200hz),
        cmocka_unit_test(tick_250hz),
        cmocka_unit_test(tick_2khz),
        cmocka_unit_test(master_stops),
        cmocka_unit_test(master_restarts_new_phase),
        cmocka_unit_test(gait_change_every_cycle),
        cmocka_unit_test(foreign_traffic_90),
        cmocka_unit_test(malformed_frames),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
