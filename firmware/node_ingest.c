/* The ingest stage (see node_core.h): received frames checked for shape and addressing,
 * authenticated when the node has a key or requires one, and unpacked into events; the
 * controller state, the joint feedback, the ring's overflow and, at a boot, the store image
 * (and, at the first, the challenge counter). The only HAL calls here read. */
#include "node_impl.h"

#include "node_svc.h"

static node_rx_drop_t drop_of(proto_status_t st)
{
    switch (st) {
    case PROTO_E_LENGTH:
        return NODE_DROP_LENGTH;
    case PROTO_E_UNKNOWN_ID:
    case PROTO_E_NODE:
        return NODE_DROP_UNKNOWN_ID;
    case PROTO_E_FLAGS:
        return NODE_DROP_FOREIGN;
    default:
        return NODE_DROP_RANGE;
    }
}

static void dropped(node_sense_t *in, node_rx_drop_t why)
{
    uint32_t bit = 1u << why;
    if ((in->drop_kinds & bit) == 0u) {
        in->drop_kinds |= bit;
        in->rx_drop[why] = 0u;
    }
    in->rx_drop[why] += 1u;
}

/* What classify made of a frame. */
typedef enum verdict {
    V_DROP = 0,     /* dropped, the reason counted in *in */
    V_EVENT = 1,    /* an event in *ev */
    V_PROTECTED = 2 /* well formed, for this node, but protected and not authenticated yet:
                       the verifier holds it for its AUTH frame */
} verdict_t;

/* Frame authentication (spec section 9, proto/auth.md): frames that move a leg or change it
 * (GAIT_CLOCK, MOTION, NODE_CMD, PARAM_REQ other than READ, and the scheme's own SYNC) become
 * events only once authenticated, when the node has a key or requires one. Their shape and
 * addressing are checked first, so a malformed frame is dropped under its own reason and never
 * takes a place in the verifier's hold. ESTOP is never verified: stopping must not depend on a
 * key. An open node (no key, none required) takes every frame as it is. */
static verdict_t authentic(const node_t *n, bool authenticated)
{
    return n->auth.mode == PROTO_AUTH_OPEN || authenticated ? V_EVENT : V_PROTECTED;
}

/* Unpacked into the event, or dropped by what proto_unpack_* said. */
static verdict_t event(node_sense_t *in, proto_status_t ps)
{
    if (ps != PROTO_OK) {
        dropped(in, drop_of(ps));
        return V_DROP;
    }
    return V_EVENT;
}

/* One frame (the frame itself is counted by the caller): an event in *ev, a protected frame
 * still to authenticate, or a drop counted in *in. authenticated: the verifier released it.
 * Flattened: the generated unpacks are inlined, each called once here, as the board's image
 * would inline them anyway, but also in an image that calls them elsewhere (bench_node's);
 * the checks of the gait clock's id its test below has made then fold away. */
LM_FLATTEN static verdict_t classify(const node_t *n, const proto_frame_t *f, uint64_t t_us,
                                     bool authenticated, node_event_t *ev, node_sense_t *in)
{
    /* The gait clock first, the frame of most ticks that receive one: what the switch below
     * does for it, without the addressing it does not need. */
    if (f->id == PROTO_ID(PROTO_FC_GAIT_CLOCK, PROTO_NODE_BROADCAST) &&
        (f->flags & (PROTO_FRAME_EXT | PROTO_FRAME_RTR | PROTO_FRAME_ERR)) == 0u) {
        ev->t_us = t_us;
        ev->kind = NODE_EV_CLOCK;
        if (event(in, proto_unpack_gait_clock(f, &ev->u.clock)) == V_DROP) {
            return V_DROP;
        }
        return authentic(n, authenticated);
    }
    if ((f->flags & (PROTO_FRAME_EXT | PROTO_FRAME_RTR | PROTO_FRAME_ERR)) != 0u ||
        f->id > 0x7FFu) {
        dropped(in, NODE_DROP_FOREIGN);
        return V_DROP;
    }
    uint8_t fc = PROTO_ID_FC(f->id);
    uint8_t node = PROTO_ID_NODE(f->id);
    bool mine = node == n->core.cfg.node_id;
    bool bcast = node == PROTO_NODE_BROADCAST;
    ev->t_us = t_us;
    switch (fc) {
    case PROTO_FC_ESTOP: {
        proto_estop_t m;
        ev->kind = NODE_EV_ESTOP;
        return event(in, proto_unpack_estop(f, &m));
    }
    case PROTO_FC_GAIT_CLOCK: /* the broadcast one was taken above */
    case PROTO_FC_MOTION:
        if (!bcast) {
            dropped(in, NODE_DROP_UNKNOWN_ID); /* these exist only as broadcasts */
            return V_DROP;
        }
        ev->kind = NODE_EV_MOTION;
        if (event(in, proto_unpack_motion(f, &ev->u.motion)) == V_DROP) {
            return V_DROP;
        }
        return authentic(n, authenticated);
    case PROTO_FC_NODE_CMD:
        if (!bcast && !mine) {
            dropped(in, NODE_DROP_FOREIGN);
            return V_DROP;
        }
        ev->kind = NODE_EV_CMD;
        if (event(in, proto_unpack_node_cmd(f, &ev->u.cmd)) == V_DROP) {
            return V_DROP;
        }
        return authentic(n, authenticated);
    case PROTO_FC_PARAM_REQ:
        if (!mine) {
            dropped(in, bcast ? NODE_DROP_UNKNOWN_ID : NODE_DROP_FOREIGN);
            return V_DROP;
        }
        ev->kind = NODE_EV_PARAM;
        if (event(in, proto_unpack_param_req(f, &ev->u.param)) == V_DROP) {
            return V_DROP;
        }
        return ev->u.param.op == PROTO_PARAM_READ ? V_EVENT : authentic(n, authenticated);
    case PROTO_FC_SYNC:
        /* The scheme's answer to this node's challenge: the verifier's (held for its AUTH). An
         * open node, or a SYNC for another leg: traffic this node does not use. */
        if (!mine || n->auth.mode == PROTO_AUTH_OPEN) {
            dropped(in, NODE_DROP_FOREIGN);
            return V_DROP;
        }
        return V_PROTECTED;
    case PROTO_FC_AUTH: /* reaches classify only when open or for another node */
    case PROTO_FC_CHAL: /* another leg's challenge */
    case PROTO_FC_EMCY:
    case PROTO_FC_LEG_STATE:
    case PROTO_FC_FOOT:
    case PROTO_FC_PARAM_RESP:
    case PROTO_FC_JOINT:
    case PROTO_FC_DIAG:
    case PROTO_FC_HEARTBEAT:
        dropped(in, NODE_DROP_FOREIGN); /* another leg's traffic (or our id reused) */
        return V_DROP;
    default:
        dropped(in, mine || bcast ? NODE_DROP_UNKNOWN_ID : NODE_DROP_FOREIGN);
        return V_DROP;
    }
}

/* One drained frame into at most one event (true: *ev filled). With authentication, AUTH
 * frames go to the verifier, protected frames are held there, and a frame it releases
 * becomes an event with its own reception time. */
static bool ingest_frame(node_t *n, const hal_rx_entry_t *e, node_event_t *ev, node_sense_t *in)
{
    in->rx_frames++;
    const proto_frame_t *f = &e->frame;
    bool scheme = n->auth.mode != PROTO_AUTH_OPEN && f->flags == 0u && f->id <= 0x7FFu &&
                  PROTO_ID_FC(f->id) == PROTO_FC_AUTH;
    if (!scheme) {
        verdict_t v = classify(n, f, e->t_us, false, ev, in);
        if (v != V_PROTECTED) {
            return v == V_EVENT;
        }
    }
    proto_frame_t released;
    uint64_t t_released = 0;
    auth_status_t st = auth_rx_frame(&n->auth.rx, f, e->t_us, &released, &t_released);
    if (st == AUTH_ACCEPTED) {
        /* The frame the MAC covered, checked again as what it is (it passed before). */
        return classify(n, &released, t_released, true, ev, in) == V_EVENT;
    }
    if (st == AUTH_SYNCED) {
        n->auth.syncs++;
    } else if (st == AUTH_PASS) { /* an AUTH for another node */
        dropped(in, NODE_DROP_FOREIGN);
    }
    return false; /* held, synced, or a refusal (counted after the drain) */
}

/* At a boot: the store image, when the port has a store large enough. */
static void read_store(const node_t *n, node_sense_t *in, uint8_t *img)
{
    const hal_ops_t *o = n->hal.ops;
    size_t sz = o->store_size != NULL ? o->store_size(n->hal.ctx) : 0u;
    size_t len = param_image_size();
    if (sz < len || len > NODE_IMAGE_MAX || o->store_read == NULL) {
        return; /* no store: the node runs on defaults */
    }
    if (o->store_read(n->hal.ctx, 0u, img, len) != HAL_OK) {
        in->store_failed = true;
        return;
    }
    in->store = img;
    in->store_len = len;
}

/* The controller state: the worse of what the port reported (callback) and what it says now,
 * with the error counters and the states reported since the last tick. */
static void can_state(node_t *n, node_sense_t *in)
{
    hal_can_state_t s = (hal_can_state_t)atomic_load_explicit(&n->can_state, memory_order_relaxed);
    in->can_cnt.tec = 0u;
    in->can_cnt.rec = 0u;
    if (n->hal.ops->can_get_state != NULL) {
        hal_can_state_t polled = n->hal.ops->can_get_state(n->hal.ctx, &in->can_cnt);
        if (polled > s) {
            s = polled;
        }
    }
    in->can = s;
    in->can_seen = 0u;
    if (atomic_load_explicit(&n->can_seen, memory_order_relaxed) != 0u) { /* rare: a change */
        in->can_seen = (uint8_t)atomic_exchange_explicit(&n->can_seen, 0u, memory_order_relaxed);
    }
}

size_t node_ingest(node_t *n, node_event_t *ev, node_sense_t *in, uint8_t *img)
{
    in->rx_frames = 0u;
    in->drop_kinds = 0u;
    if (n->core.boot_pending) { /* decide reads the store fields only to boot */
        in->store = NULL;
        in->store_len = 0u;
        in->store_failed = false;
        read_store(n, in, img);
    }
    if (n->auth.mode != PROTO_AUTH_OPEN) {
        node_auth_load(n); /* once: the challenge counter store */
        /* The budget renewed and held frames expired as of the last tick's time (the one
         * ingest knows): a held frame lives at most one tick beyond pair_us. */
        auth_rx_tick(&n->auth.rx, n->core.now_us);
    }
    /* Bounded: the ring holds at most HAL_RX_RING_CAPACITY entries. */
    size_t count = 0;
    hal_rx_entry_t e;
    for (unsigned i = 0; i < HAL_RX_RING_CAPACITY && hal_rx_ring_pop(&n->rx, &e); i++) {
        if (ingest_frame(n, &e, &ev[count], in)) {
            count++;
        }
    }
    if (n->auth.mode != PROTO_AUTH_OPEN) {
        uint32_t refused = node_auth_new_refusals(&n->auth);
        if (refused != 0u) {
            dropped(in, NODE_DROP_AUTH);
            in->rx_drop[NODE_DROP_AUTH] += refused - 1u;
        }
    }
    in->auth_mode = n->auth.mode;
    in->rx_overflow = hal_rx_ring_overflow(&n->rx);
    can_state(n, in);
    in->fb_none = n->hal.ops->joint_read == NULL;
    in->fb_valid = !in->fb_none && n->hal.ops->joint_read(n->hal.ctx, &in->fb) == HAL_OK;
    in->outputs_on = n->outputs_on;
    in->report = n->report;
    return count;
}
