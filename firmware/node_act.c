/* The act stage (see node_core.h): the one place that calls the HAL to change anything, in a
 * fixed order, every result checked and kept for the next tick's decide. */
#include "node_impl.h"

#include <string.h>

/* The calibration parameters to the port (all three joints, or none). */
static int push_cal(const node_t *n)
{
    if (n->hal.ops->joint_set_cal == NULL) {
        return HAL_OK; /* no servo outputs: the parameters are only stored */
    }
    const param_values_t *p = &n->core.p;
    hal_servo_cal_t c[HAL_JOINTS];
    for (unsigned j = 0; j < HAL_JOINTS; j++) {
        c[j].min_rad = p->servo_min_rad[j];
        c[j].max_rad = p->servo_max_rad[j];
        c[j].min_us = (uint16_t)p->servo_min_us[j]; /* 500..2500 by the table */
        c[j].max_us = (uint16_t)p->servo_max_us[j];
    }
    return n->hal.ops->joint_set_cal(n->hal.ctx, c);
}

/* One atomic commit of the parameter image, then a read-back of what the store now holds
 * (what the next boot loads). */
static bool commit(const node_t *n)
{
    const hal_ops_t *o = n->hal.ops;
    uint8_t img[NODE_IMAGE_MAX];
    size_t len = param_image_build(&n->core.p, img, sizeof img);
    if (len == 0u || o->store_size == NULL || o->store_commit == NULL || o->store_read == NULL ||
        o->store_size(n->hal.ctx) < len || o->store_commit(n->hal.ctx, img, len) != HAL_OK) {
        return false;
    }
    uint8_t back[NODE_IMAGE_MAX];
    return o->store_read(n->hal.ctx, 0u, back, len) == HAL_OK && memcmp(img, back, len) == 0;
}

/* The acceptance filters for this node: every ESTOP, the broadcasts, and what is addressed to
 * it, with the authenticated mode also the AUTH frames for all legs and for it and its SYNC;
 * or none (accept all, the node filters and counts) with rx_filter 0. */
static int set_filters(const node_t *n)
{
    uint32_t id = n->core.cfg.node_id;
    const hal_can_filter_t f[9] = {
        {PROTO_ID(PROTO_FC_ESTOP, 0), 0x780u, false}, /* from anyone */
        {PROTO_ID(PROTO_FC_GAIT_CLOCK, 0), 0x7FFu, false},
        {PROTO_ID(PROTO_FC_MOTION, 0), 0x7FFu, false},
        {PROTO_ID(PROTO_FC_NODE_CMD, 0), 0x7FFu, false},
        {PROTO_ID(PROTO_FC_NODE_CMD, id), 0x7FFu, false},
        {PROTO_ID(PROTO_FC_PARAM_REQ, id), 0x7FFu, false},
        {PROTO_ID(PROTO_FC_AUTH, 0), 0x7FFu, false},
        {PROTO_ID(PROTO_FC_AUTH, id), 0x7FFu, false},
        {PROTO_ID(PROTO_FC_SYNC, id), 0x7FFu, false},
    };
    size_t count = n->auth.mode != PROTO_AUTH_OPEN ? 9u : 6u;
    return n->hal.ops->can_set_filters(n->hal.ctx, f, n->core.p.rx_filter != 0u ? count : 0u);
}

/* A PARAM_RESP whose status came out of this tick's HAL calls: repacked with it, value 0. */
static void restatus(proto_frame_t *f, uint8_t status, uint8_t node)
{
    proto_param_resp_t rs;
    if (proto_unpack_param_resp(f, &rs) == PROTO_OK) {
        rs.status = status;
        rs.value.u32 = 0u;
        (void)proto_pack_param_resp(node, &rs, f);
    }
}

static void send_frames(node_t *n, const node_actions_t *a, bool cal_ok, bool commit_ok,
                        node_report_t *r)
{
    node_status_t *st = &n->core.st;
    for (unsigned i = 0; i < a->n_frames; i++) {
        const proto_frame_t *f = &a->frame[i];
        proto_frame_t changed; /* a copy only for a frame whose status changes */
        uint8_t tag = a->tag[i];
        if ((tag & NODE_TAG_AFTER_CAL) != 0u && !cal_ok) {
            changed = *f;
            restatus(&changed, PROTO_PST_OUT_OF_RANGE, (uint8_t)n->core.cfg.node_id);
            f = &changed;
        } else if ((tag & NODE_TAG_AFTER_SAVE) != 0u && !commit_ok) {
            changed = *f;
            restatus(&changed, PROTO_PST_STORE_ERROR, (uint8_t)n->core.cfg.node_id);
            f = &changed;
        }
        bool emcy = NODE_TAG_IS_EMCY(tag);
        if (n->hal.ops->can_send(n->hal.ctx, f) == HAL_OK) {
            st->tx_frames++;
            st->emcy_sent += emcy ? 1u : 0u;
        } else {
            st->tx_dropped++;
            if (emcy) {
                r->emcy_failed = (uint16_t)(r->emcy_failed | (1u << (tag & 0x0Fu)));
            } else if (tag == NODE_TAG_DIAG) {
                r->failed |= NODE_FAILED_DIAG;
            }
        }
    }
}

/* The actions most ticks do not have, after the joints. */
static void rare_actions(node_t *n, const node_actions_t *a, bool cal_ok, bool *commit_ok,
                         node_report_t *r)
{
    const hal_ops_t *o = n->hal.ops;
    void *ctx = n->hal.ctx;
    /* A calibration the port refused is undone: its values are not stored either. */
    if ((a->rare & NODE_ACT_COMMIT) != 0u && cal_ok) {
        *commit_ok = commit(n);
        r->failed |= *commit_ok ? 0u : NODE_FAILED_COMMIT;
    }
    if ((a->rare & NODE_ACT_FILTERS) != 0u && o->can_set_filters != NULL &&
        set_filters(n) != HAL_OK) {
        n->core.st.hal_errors++; /* the node still filters in software */
    }
    if ((a->rare & NODE_ACT_RECOVER) != 0u && o->can_recover != NULL) {
        if (o->can_recover(ctx) != HAL_OK) {
            n->core.st.hal_errors++;
        }
        if (o->can_get_state != NULL) {
            atomic_store_explicit(&n->can_state, (int)o->can_get_state(ctx, NULL),
                                  memory_order_relaxed);
        }
    }
    if ((a->rare & NODE_ACT_WATCHDOG) != 0u && o->watchdog_start != NULL &&
        o->watchdog_start(ctx, NODE_WATCHDOG_MS) != HAL_OK) {
        r->failed |= NODE_FAILED_WATCHDOG;
    }
}

void node_act(node_t *n, const node_actions_t *a)
{
    const hal_ops_t *o = n->hal.ops;
    void *ctx = n->hal.ctx;
    node_report_t r = {0u, a->cal, 0u};
    /* The calibration first: it is asked for only while the outputs are off. */
    bool cal_ok = true;
    if (a->cal != 0u) {
        cal_ok = push_cal(n) == HAL_OK;
        r.failed |= cal_ok ? 0u : NODE_FAILED_CAL;
    }
    if (a->outputs == NODE_OUT_ON && cal_ok) {
        if (o->joint_enable(ctx, true) == HAL_OK) {
            n->outputs_on = true;
        } else {
            r.failed |= NODE_FAILED_ENABLE; /* a drive refused: off is the safe reading */
        }
    } else if (a->outputs == NODE_OUT_OFF) {
        if (o->joint_enable(ctx, false) == HAL_OK) {
            n->outputs_on = false;
        } else {
            /* Not known to be off: the drives may still be energised. The outputs stay
             * reported on and decide asks again every tick until the port says off. */
            r.failed |= NODE_FAILED_DISABLE;
        }
    }
    if (a->write && n->outputs_on && o->joint_write(ctx, a->q) != HAL_OK) {
        r.failed |= NODE_FAILED_WRITE;
    }
    bool commit_ok = true;
    if (a->rare != 0u) {
        rare_actions(n, a, cal_ok, &commit_ok, &r);
    }
    if (a->n_frames != 0u) {
        send_frames(n, a, cal_ok, commit_ok, &r);
    }
    node_auth_challenge(n, n->core.now_us);
    if (r.failed != 0u || a->outputs != NODE_OUT_KEEP) {
        /* decide set OUTPUTS_ON as if every request went through (or, after a refused
         * disable, as if the next one is refused too) */
        if (n->outputs_on) {
            n->core.st.flags |= NODE_FLAG_OUTPUTS_ON; /* a disable refused */
        } else {
            n->core.st.flags &= (uint8_t)~NODE_FLAG_OUTPUTS_ON; /* an enable refused or not tried */
        }
    }
    n->report = r;
    if (o->watchdog_kick != NULL) {
        o->watchdog_kick(ctx);
    }
}
