/* libFuzzer target: the node's decide stage (firmware/node_core.h) driven with event
 * sequences. The input is read as a boot (leg, robot size, a stored image or none) followed by
 * ticks, each with its events (ESTOP, GAIT_CLOCK, MOTION, NODE_CMD, PARAM_REQ with any field),
 * the controller state, the joint feedback, the dt (also 0 and a stalled loop's) and failures
 * of the previous tick's HAL calls. A body controller can run inside the test (GAIT_CLOCK
 * every 10 ms at a rate and gait the input sets, on or off), and one tick byte can stand for a
 * run of quiet ticks, so that short inputs reach walking, the ladder and back. The test plays
 * act (the drives' state follows the actions, refused where the input says) and checks every
 * tick:
 *   - every joint command is finite and moves no joint more than joint_rate_max x dt, with dt
 *     capped at NODE_DT_TICKS tick periods;
 *   - the outputs are what the transition table says: never enabled in ESTOP or FAULT and no
 *     joint commanded in ESTOP; a disable asked again while the drives are not known to be off;
 *     FAULT holds the joints (the command does not change);
 *   - every state change is a row of the table, fired from the state it leaves, and the rows
 *     recorded lead from the state at the start of the tick to the one at its end;
 *   - the action list stays within its bounds. */
#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "node_svc.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

typedef struct reader {
    const uint8_t *p;
    size_t n;
} reader_t;

static uint8_t u8(reader_t *r)
{
    if (r->n == 0u) {
        return 0u;
    }
    r->n--;
    return *r->p++;
}

static uint32_t u32(reader_t *r)
{
    uint32_t v = u8(r);
    v |= (uint32_t)u8(r) << 8;
    v |= (uint32_t)u8(r) << 16;
    v |= (uint32_t)u8(r) << 24;
    return v;
}

/* A float in [lo, hi] from one byte. */
static float span(reader_t *r, float lo, float hi)
{
    return lo + (hi - lo) * (float)u8(r) / 255.0f;
}

/* A property that does not hold: which one, then abort (libFuzzer keeps the input). */
static void fails(const char *what, int line)
{
    (void)fprintf(stderr, "fuzz_decide: line %d: %s\n", line, what);
    abort();
}
#define check(x) ((x) ? (void)0 : fails(#x, __LINE__))

static node_core_t core;
static node_actions_t out;
static node_event_t ev[NODE_EVENTS_MAX];

/* The body controller inside the test: GAIT_CLOCK every 10 ms while on. */
static struct {
    bool on;
    float rate;
    uint8_t gait;
    double phase;
    uint64_t next_us;
} master;

#define EV_MASTER 5u /* not a frame: switches the test's body controller */

static void event(reader_t *r, node_event_t *e, uint64_t now, uint16_t *seq)
{
    uint8_t kind = (uint8_t)(u8(r) % 6u);
    if (kind == EV_MASTER) {
        uint8_t b = u8(r);
        master.on = (b & 1u) != 0u;
        master.gait = (uint8_t)((b >> 1) % 20u);
        master.rate = span(r, 0.0f, 3.0f);
        e->kind = NODE_EV_MOTION; /* and a MOTION that keeps the default heights */
        e->t_us = now;
        memset(&e->u.motion, 0, sizeof e->u.motion);
        e->u.motion.vx = span(r, -0.5f, 0.5f);
        e->u.motion.step_height = 0.05f;
        return;
    }
    e->kind = kind;
    e->t_us = now - (uint64_t)(u8(r) % 8u) * 1000u; /* received up to 7 ms before the tick */
    switch (kind) {
    case NODE_EV_CLOCK:
        e->u.clock.phase = (float)(u8(r) | ((uint32_t)u8(r) << 8)) / 65536.0f;
        e->u.clock.phase_rate = span(r, 0.0f, 4.0f);
        *seq = (uint16_t)(*seq + u8(r) % 4u); /* new, duplicate or skipped */
        e->u.clock.seq = *seq;
        e->u.clock.gait = (uint8_t)(u8(r) % 20u);
        e->u.clock.mode = (uint8_t)(u8(r) % 3u);
        break;
    case NODE_EV_MOTION:
        e->u.motion.vx = span(r, -1.0f, 1.0f);
        e->u.motion.vy = span(r, -0.5f, 0.5f);
        e->u.motion.yaw_rate = span(r, -1.0f, 1.0f);
        e->u.motion.body_height = (u8(r) & 1u) ? span(r, 0.15f, 0.45f) : 0.0f;
        e->u.motion.step_height = span(r, 0.0f, 0.12f);
        break;
    case NODE_EV_CMD:
        e->u.cmd.command = (uint8_t)(u8(r) % 6u);
        break;
    case NODE_EV_PARAM: {
        uint8_t op = u8(r);
        const param_desc_t *d = param_at(u8(r) % (param_count() + 1u));
        e->u.param.op = (uint8_t)(op % 5u);
        e->u.param.seq = u8(r);
        e->u.param.index = d != NULL ? d->index : 0x0777u;
        e->u.param.type = d != NULL && (op & 0x80u) == 0u ? d->type : (uint8_t)(op % 3u);
        if (d != NULL && (op & 0x40u) == 0u) {
            /* a value inside the parameter's range, most of the time */
            uint8_t t = u8(r);
            if (d->type == PROTO_PTYPE_F32) {
                e->u.param.value.f32 = d->lo.f32 + (d->hi.f32 - d->lo.f32) * (float)t / 255.0f;
            } else {
                e->u.param.value.u32 = d->lo.u32 + (d->hi.u32 - d->lo.u32) * t / 255u;
            }
        } else {
            e->u.param.value.u32 = u32(r);
        }
        break;
    }
    default:
        break;
    }
}

/* The state-change rows of this tick lead from `from` to the final state. */
static void check_transitions(node_state_t from)
{
    node_state_t s = from;
    for (unsigned i = 0; i < out.n_trans; i++) {
        const node_sm_row_t *row = node_sm_row_at(out.trans[i]);
        check(row != NULL);
        check((row->from & (1u << s)) != 0u);
        if (row->to != NODE_SM_SAME) {
            s = (node_state_t)row->to;
        }
    }
    check(s == core.st.state);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    reader_t r = {data, size};
    uint8_t legs = (uint8_t)(1u + u8(&r) % 8u);
    uint8_t leg = (uint8_t)(u8(&r) % legs);
    node_config_t cfg;
    node_config_default(&cfg, 1, leg, legs);
    cfg.tick_us = (u8(&r) & 1u) ? 1000u : 500u;
    uint64_t now = 1000000u;
    node_core_init(&core, &cfg, now);
    /* The store: none, a valid image of a (possibly changed) set, or one with a byte flipped. */
    node_sense_t in;
    memset(&in, 0, sizeof in);
    static uint8_t img[NODE_IMAGE_MAX];
    uint8_t store = u8(&r);
    if ((store & 3u) != 0u) {
        param_values_t v;
        param_defaults(&v, 1, leg, legs, cfg.tick_us);
        v.body_height = (store & 4u) ? 0.45f : v.body_height; /* a stance out of reach */
        in.store_len = param_image_build(&v, img, sizeof img);
        if ((store & 3u) == 2u) {
            img[u8(&r) % in.store_len] ^= (uint8_t)(1u + u8(&r) % 255u);
        }
        in.store = img;
    }
    node_actions_clear(&out);
    node_decide_boot(&core, &in, &out);
    check(out.n_frames <= NODE_FRAMES_MAX);

    bool outputs_on = false; /* the drives, as act would know them */
    bool written = false;
    float last_q[HAL_JOINTS] = {0.0f, 0.0f, 0.0f};
    float fb_q[HAL_JOINTS] = {0.0f, 0.0f, 0.0f};
    uint16_t seq = 0;
    uint8_t fail_next = 0u;
    node_report_t report = {0u, 0u, 0u};
    memset(&master, 0, sizeof master);
    unsigned quiet = 0; /* ticks still to run without input */
    uint8_t head = 0;
    for (unsigned tick = 0; tick < 20000u && (r.n > 0u || quiet > 0u); tick++) {
        bool in_run = quiet > 0u;
        if (in_run) {
            quiet--;
            head &= 0xC0u; /* the run's dt, nothing else */
        } else {
            head = u8(&r);
            if ((head & 0x07u) == 7u) {
                quiet = u8(&r); /* this tick and `quiet` more, all quiet */
                head &= 0xC0u;
            }
        }
        uint32_t dt_us = cfg.tick_us;
        switch (head >> 6) {
        case 1u:
            dt_us = 0u;
            break;
        case 2u:
            dt_us = 2u * cfg.tick_us + (in_run ? 0u : u8(&r));
            break;
        case 3u:
            dt_us = 200000u; /* a stalled loop */
            break;
        default:
            break;
        }
        now += dt_us;
        memset(&in, 0, sizeof in);
        in.can = (head & 0x08u) ? (hal_can_state_t)(u8(&r) % 5u) : HAL_CAN_ERROR_ACTIVE;
        in.fb_valid = (head & 0x10u) == 0u;
        for (unsigned j = 0; j < HAL_JOINTS; j++) {
            in.fb.position[j] = fb_q[j];
            in.fb.flags[j] = HAL_JOINT_FB_VALID;
        }
        if ((head & 0x10u) != 0u && (u8(&r) & 1u)) {
            in.fb_valid = true;
            in.fb.flags[u8(&r) % HAL_JOINTS] |= HAL_JOINT_FB_FAULT;
        }
        if ((head & 0x20u) != 0u) {
            fail_next = u8(&r); /* the HAL refuses some of this tick's calls */
        }
        in.outputs_on = outputs_on;
        in.report = report;
        size_t n_ev = 0;
        for (size_t i = 0; i < (head & 0x07u); i++) {
            event(&r, &ev[n_ev++], now, &seq);
        }
        if (master.on && now >= master.next_us) {
            master.next_us = now + 10000u;
            master.phase += (double)master.rate * 0.01;
            node_event_t *e = &ev[n_ev++];
            e->kind = NODE_EV_CLOCK;
            e->t_us = now;
            /* as an unpack gives it: in [0, 1), where the float of a fraction may round to 1 */
            float ph = (float)(master.phase - floor(master.phase));
            e->u.clock.phase = ph < 1.0f ? ph : 0.0f;
            e->u.clock.phase_rate = master.rate;
            e->u.clock.seq = ++seq;
            e->u.clock.gait = master.gait;
            e->u.clock.mode = PROTO_CLOCK_RUN;
        }
        if (core.boot_pending) {
            in.store = NULL; /* a RESET boots on defaults here */
        }
        node_state_t before = core.st.state;
        float dt = (float)dt_us * 1e-6f;
        node_decide(&core, ev, n_ev, &in, now, dt, &out);

        check(out.n_frames <= NODE_FRAMES_MAX && out.n_trans <= NODE_TRANS_MAX);
        for (unsigned i = 0; i < out.n_frames; i++) {
            check(out.frame[i].len <= 8u);
        }
        check_transitions(before);
        node_state_t s = core.st.state;
        /* Outputs as the table says. */
        if (s == NODE_ESTOP || s == NODE_FAULT) {
            check(out.outputs != NODE_OUT_ON);
        }
        if (s == NODE_ESTOP) {
            check(!out.write);
            check(!outputs_on || out.outputs == NODE_OUT_OFF);
        }
        if (s == NODE_STANDING || s == NODE_WALKING || s == NODE_SAFE) {
            check(out.outputs != NODE_OUT_OFF); /* on (SAFE: moving to neutral) */
        }
        /* The joints: finite, rate-limited over the capped dt, held in FAULT. */
        float cap = (float)(NODE_DT_TICKS * core.tick_us) * 1e-6f;
        float dt_used = dt < cap ? dt : cap;
        if (out.write) {
            for (unsigned j = 0; j < HAL_JOINTS; j++) {
                check(isfinite(out.q[j]));
                if (written && outputs_on) {
                    float step = fabsf(out.q[j] - last_q[j]);
                    check(step <= core.p.joint_rate_max * dt_used * 1.0001f + 1e-6f);
                    if (s == NODE_FAULT && before == NODE_FAULT) {
                        check(step == 0.0f);
                    }
                }
            }
        }
        /* act, with the refusals the input asked for */
        report = (node_report_t){0u, out.cal, 0u};
        bool cal_ok = out.cal == 0u || (fail_next & 0x08u) == 0u;
        report.failed |= cal_ok ? 0u : NODE_FAILED_CAL;
        if (out.outputs == NODE_OUT_ON && cal_ok) {
            if ((fail_next & 0x01u) == 0u) {
                outputs_on = true;
            } else {
                report.failed |= NODE_FAILED_ENABLE;
            }
        } else if (out.outputs == NODE_OUT_OFF) {
            if ((fail_next & 0x02u) == 0u) {
                outputs_on = false;
            } else {
                report.failed |= NODE_FAILED_DISABLE;
            }
        }
        bool wrote = out.write && outputs_on;
        if (wrote && (fail_next & 0x04u) != 0u) {
            report.failed |= NODE_FAILED_WRITE;
        }
        if ((out.rare & NODE_ACT_COMMIT) != 0u && (fail_next & 0x10u) != 0u) {
            report.failed |= NODE_FAILED_COMMIT;
        }
        if ((out.rare & NODE_ACT_WATCHDOG) != 0u && (fail_next & 0x40u) != 0u) {
            report.failed |= NODE_FAILED_WATCHDOG;
        }
        for (unsigned i = 0; i < out.n_frames && (fail_next & 0x20u) != 0u; i++) {
            if (NODE_TAG_IS_EMCY(out.tag[i])) {
                report.emcy_failed = (uint16_t)(report.emcy_failed | (1u << (out.tag[i] & 15u)));
            }
        }
        fail_next = 0u;
        if (wrote) {
            memcpy(last_q, out.q, sizeof last_q);
            memcpy(fb_q, out.q, sizeof fb_q); /* ideal drives: feedback follows */
        }
        written = wrote;
    }
    return 0;
}
