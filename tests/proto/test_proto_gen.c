/* The generated per-message pack and unpack (proto/proto_pack_gen.c, what the boards run)
 * against the table engine (proto_pack_desc / proto_unpack_desc, what the host tools run):
 * the same status, and on success the same frame bits or the same output struct bytes
 * (padding included), and on failure an untouched output, for every message over random
 * and edge values: each signal at, inside and just outside its range, on half steps and
 * rounding ties, NaN, +-Inf, -0, huge and subnormal floats, whole structs of random bytes,
 * every node id; frames with the right and wrong id, flags and lengths, reserved bits set,
 * raw values out of range and random bytes. Fixed seeds; iterations divided by
 * LEG_TEST_SCALE on slow targets. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <float.h>
#include <math.h>
#include <string.h>

#include "legproto.h"
#include "proto_gen_calls.h"
#include "msg_field.h"
#include "xorshift.h"

#define ITER (100000 / LEG_TEST_SCALE)

static uint64_t rs;

static uint32_t rnd(void)
{
    return xorshift_next(&rs);
}

static float f32_of_bits(uint32_t u)
{
    float v;
    memcpy(&v, &u, sizeof v);
    return v;
}

/* ---- pack ---- */

/* A value for one float signal: in or near its range, on edges, or no number at all. */
static float edge_float(const proto_signal_desc_t *s)
{
    int64_t span = s->raw_max - s->raw_min;
    float raw_min = (float)s->raw_min;
    float raw_max = (float)s->raw_max;
    float mid = (float)(s->raw_min + (int64_t)((uint64_t)rnd() % (uint64_t)(span + 1)));
    float raw;
    switch (rnd() % 18u) {
    case 16:
    case 17: {
        /* a few floats either side of a rounding boundary of the range, after scaling */
        static const float edges[] = {-0.5f, 0.5f, 1.5f};
        float edge = (rnd() & 1u) != 0u ? raw_min + edges[0] : raw_max + edges[1 + rnd() % 2u];
        float v = edge * s->scale + s->offset;
        uint32_t bits;
        memcpy(&bits, &v, sizeof bits);
        return f32_of_bits(bits + rnd() % 7u - 3u);
    }
    case 0:
        return NAN;
    case 1:
        return (rnd() & 1u) != 0u ? INFINITY : -INFINITY;
    case 2:
        return -0.0f;
    case 3:
        return (rnd() & 1u) != 0u ? FLT_MAX : -1e30f;
    case 4:
        return f32_of_bits(rnd() & 0x807FFFFFu); /* subnormal or zero, either sign */
    case 5:
        return f32_of_bits(rnd()); /* any bit pattern */
    case 6:
        raw = raw_min - 0.5f + (float)((int)(rnd() % 3u) - 1) * 0.0001f;
        break;
    case 7:
        raw = raw_max + 0.5f + (float)((int)(rnd() % 3u) - 1) * 0.0001f;
        break;
    case 8:
        raw = raw_max + 1.0f + (float)((int)(rnd() % 5u) - 2) * 0.25f; /* the wrap and past */
        break;
    case 9:
        raw = (rnd() & 1u) != 0u ? raw_min - 1.0f : raw_max + 2.0f;
        break;
    case 10:
        raw = mid + 0.5f; /* a rounding tie */
        break;
    case 11:
        raw = (rnd() & 1u) != 0u ? raw_min : raw_max;
        break;
    default:
        raw = mid + ((float)(rnd() % 2001u) / 1000.0f - 1.0f);
        break;
    }
    return raw * s->scale + s->offset;
}

/* A value for one integer field: in range, on its edges, just past them, or anything. */
static uint32_t edge_int(const proto_signal_desc_t *s)
{
    switch (rnd() % 6u) {
    case 0:
        return (uint32_t)s->raw_min;
    case 1:
        return (uint32_t)s->raw_max;
    case 2:
        return (uint32_t)s->raw_max + 1u;
    case 3:
        return (uint32_t)s->raw_min - 1u;
    case 4:
        return rnd();
    default:
        return (uint32_t)s->raw_min +
               (uint32_t)((uint64_t)rnd() % (uint64_t)(s->raw_max - s->raw_min + 1));
    }
}

static void put_field(const proto_signal_desc_t *s, uint8_t *msg)
{
    if (s->ctype == PROTO_CT_F32) {
        msg_field_store(s, msg, 0, edge_float(s));
    } else {
        msg_field_store(s, msg, edge_int(s), 0.0f);
    }
}

/* A value inside the signal's range: a raw step, anywhere up to half a step off it (ties
 * included), or an end of the range. */
static void put_in_range(const proto_signal_desc_t *s, uint8_t *msg)
{
    int64_t raw = s->raw_min + (int64_t)((uint64_t)rnd() % (uint64_t)(s->raw_max - s->raw_min + 1));
    if (rnd() % 8u == 0u) {
        raw = (rnd() & 1u) != 0u ? s->raw_min : s->raw_max;
    }
    float v = 0.0f;
    if (s->ctype == PROTO_CT_F32) {
        float off = (float)(rnd() % 1001u) / 1000.0f - 0.5f;
        if ((raw == s->raw_min && off < 0.0f) || (raw == s->raw_max && off > 0.0f)) {
            off = -off;
        }
        v = ((float)raw + off) * s->scale + s->offset;
    }
    msg_field_store(s, msg, raw, v);
}

/* One message struct: every signal in range, and in half of them one signal at an edge (in
 * range or not, or no number); one in eight is random bytes throughout. */
static void random_msg(const proto_msg_desc_t *d, uint8_t *msg)
{
    for (size_t b = 0; b < sizeof(proto_msg_t); b++) {
        msg[b] = (uint8_t)rnd();
    }
    if (rnd() % 8u == 0u) {
        return;
    }
    for (uint8_t k = 0; k < d->signal_count; k++) {
        put_in_range(&d->signals[k], msg);
    }
    if ((rnd() & 1u) != 0u) {
        put_field(&d->signals[rnd() % d->signal_count], msg);
    }
}

static uint8_t random_node(const proto_msg_desc_t *d)
{
    if (d->nodes == PROTO_NODES_BROADCAST) {
        return 0u; /* the generated function has no node argument */
    }
    switch (rnd() % 4u) {
    case 0:
        return 0u;
    case 1:
        return (uint8_t)(128u + rnd() % 128u); /* never a valid id */
    default:
        return (uint8_t)(1u + rnd() % 127u);
    }
}

static void frame_fill(proto_frame_t *f, uint8_t pattern)
{
    memset(f, pattern, sizeof *f);
}

/* The frame's value: id, length, flags and data (not the struct's padding). */
static void assert_frames_equal(const proto_frame_t *a, const proto_frame_t *b)
{
    assert_int_equal(a->id, b->id);
    assert_int_equal(a->len, b->len);
    assert_int_equal(a->flags, b->flags);
    assert_memory_equal(a->data, b->data, sizeof a->data);
}

static unsigned pack_ok[GEN_COUNT], pack_failed[GEN_COUNT];
static unsigned pack_seen[PROTO_E_NOT_FINITE + 1], unpack_seen[PROTO_E_NOT_FINITE + 1];

static proto_status_t compare_pack(size_t i, const proto_msg_desc_t *d, uint8_t node,
                                   const uint8_t *msg)
{
    proto_frame_t a, b, untouched;
    frame_fill(&a, 0xA5);
    frame_fill(&b, 0xA5);
    frame_fill(&untouched, 0xA5);
    proto_status_t sa = gen[i].pack(node, msg, &a);
    proto_status_t sb = proto_pack_desc(d, node, msg, &b);
    if (sa != sb) {
        fail_msg("%s node %u: generated pack says %s, the table engine %s", d->name, (unsigned)node,
                 proto_status_name(sa), proto_status_name(sb));
    }
    pack_seen[sa]++;
    if (sa == PROTO_OK) {
        assert_frames_equal(&a, &b);
        pack_ok[i]++;
    } else {
        assert_memory_equal(&a, &untouched, sizeof a);
        pack_failed[i]++;
    }
    return sa;
}

static void pack_matches_the_engine(void **state)
{
    (void)state;
    rs = 0x243F6A8885A308D3ull;
    for (size_t i = 0; i < GEN_COUNT; i++) {
        const proto_msg_desc_t *d = proto_msg_by_fc((uint8_t)gen[i].fc);
        assert_non_null(d);
        uint8_t msg[sizeof(proto_msg_t)];
        for (int it = 0; it < ITER; it++) {
            random_msg(d, msg);
            compare_pack(i, d, random_node(d), msg);
        }
        /* NULL arguments */
        proto_frame_t f;
        assert_int_equal(gen[i].pack(0u, NULL, &f), PROTO_E_NULL);
        assert_int_equal(gen[i].pack(0u, msg, NULL), PROTO_E_NULL);
        print_message("pack %-10s %6u ok, %6u refused, all as the engine\n", d->name, pack_ok[i],
                      pack_failed[i]);
        assert_true(pack_ok[i] > (unsigned)ITER / 50u && pack_failed[i] > (unsigned)ITER / 50u);
    }
    /* Every way a pack can end came up (NULL aside, checked above). */
    static const proto_status_t want[] = {PROTO_OK, PROTO_E_NODE, PROTO_E_RANGE,
                                          PROTO_E_NOT_FINITE};
    for (size_t k = 0; k < sizeof want / sizeof want[0]; k++) {
        print_message("pack status %-20s %7u\n", proto_status_name(want[k]), pack_seen[want[k]]);
        assert_true(pack_seen[want[k]] > 0u);
    }
}

#define SWEEP 256 /* floats either side of each end */

/* Every float signal swept one float at a time across each end of its range, the rounding
 * step above its lowest value and its wrap: where the generated code's constants (its float
 * bounds, the bits of x + 0.5) meet the engine's comparisons, which random values reach only
 * by chance. Each end of the range must be seen both taken and refused. */
static void float_ends_match_the_engine(void **state)
{
    (void)state;
    rs = 0xA4093822299F31D0ull;
    unsigned swept = 0;
    for (size_t i = 0; i < GEN_COUNT; i++) {
        const proto_msg_desc_t *d = proto_msg_by_fc((uint8_t)gen[i].fc);
        assert_non_null(d);
        uint8_t node = (uint8_t)(d->nodes == PROTO_NODES_BROADCAST ? 0u : 1u);
        for (uint8_t k = 0; k < d->signal_count; k++) {
            const proto_signal_desc_t *s = &d->signals[k];
            if (s->ctype != PROTO_CT_F32) {
                continue;
            }
            uint8_t msg[sizeof(proto_msg_t)];
            memset(msg, 0, sizeof msg);
            for (uint8_t j = 0; j < d->signal_count; j++) {
                put_in_range(&d->signals[j], msg);
            }
            const float ends[] = {(float)s->raw_min - 0.5f, (float)s->raw_min + 0.5f,
                                  (float)s->raw_max + 0.5f, (float)s->raw_max + 1.5f};
            /* the ends a value crosses from taken to refused */
            const bool edge[] = {true, false, !s->wraps, s->wraps};
            for (size_t e = 0; e < sizeof ends / sizeof ends[0]; e++) {
                float v0 = ends[e] * s->scale + s->offset;
                uint32_t b0;
                memcpy(&b0, &v0, sizeof b0);
                unsigned taken = 0, refused = 0;
                for (int step = -SWEEP; step <= SWEEP; step++) {
                    msg_field_store(s, msg, 0, f32_of_bits(b0 + (uint32_t)step));
                    proto_status_t st = compare_pack(i, d, node, msg);
                    taken += st == PROTO_OK;
                    refused += st == PROTO_E_RANGE;
                }
                if (edge[e] && (taken == 0u || refused == 0u)) {
                    fail_msg("%s.%s: %u taken, %u refused around %g", d->name, s->name, taken,
                             refused, (double)ends[e]);
                }
                swept++;
            }
        }
    }
    print_message("swept %u ends of float signals, %d floats either side, all as the engine\n",
                  swept, SWEEP);
}

/* ---- unpack ---- */

static uint64_t mask_of(unsigned len)
{
    return len >= 64u ? ~(uint64_t)0 : (((uint64_t)1 << len) - 1u);
}

/* An edge raw value of a signal: its ends, just past them, or any bits. */
static uint64_t edge_raw(const proto_signal_desc_t *s)
{
    switch (rnd() % 5u) {
    case 0:
        return (uint64_t)s->raw_min;
    case 1:
        return (uint64_t)s->raw_max;
    case 2:
        return (uint64_t)s->raw_max + 1u; /* out of range unless the bits are all used */
    case 3:
        return (uint64_t)s->raw_min - 1u;
    default:
        return ((uint64_t)rnd() << 32) | rnd();
    }
}

/* Frame data: every signal's raw value in range, in half of the frames one at an edge, in a
 * quarter a reserved bit set; one in eight is random bits throughout. */
static uint64_t random_bits(const proto_msg_desc_t *d)
{
    uint64_t w = 0;
    uint64_t used = 0;
    unsigned edge = (rnd() & 1u) != 0u ? rnd() % d->signal_count : 64u;
    for (uint8_t k = 0; k < d->signal_count; k++) {
        const proto_signal_desc_t *s = &d->signals[k];
        uint64_t m = mask_of(s->bit_len);
        uint64_t raw = (uint64_t)(s->raw_min + (int64_t)((((uint64_t)rnd() << 32) | rnd()) %
                                                         (uint64_t)(s->raw_max - s->raw_min + 1)));
        if (k == edge) {
            raw = edge_raw(s);
        }
        w |= (raw & m) << s->start_bit;
        used |= m << s->start_bit;
    }
    if (rnd() % 4u == 0u && ~used != 0u) {
        unsigned bit;
        do {
            bit = rnd() % 64u;
        } while (((used >> bit) & 1u) != 0u);
        w |= (uint64_t)1 << bit; /* a reserved bit (past the length for short messages) */
    }
    if (rnd() % 8u == 0u) {
        w = ((uint64_t)rnd() << 32) | rnd();
    }
    return w;
}

static void random_frame(const proto_msg_desc_t *d, proto_frame_t *f)
{
    memset(f, 0, sizeof *f);
    uint32_t node = rnd() % 128u;
    if (d->nodes == PROTO_NODES_BROADCAST && rnd() % 4u != 0u) {
        node = 0u;
    }
    switch (rnd() % 16u) {
    case 0:
        f->id = PROTO_ID(rnd() % 16u, node); /* any function code */
        break;
    case 1:
        f->id = rnd() % 0x20000000u; /* past 11 bits */
        break;
    case 2:
        f->id = PROTO_ID(d->fc, 0u);
        break;
    default:
        f->id = PROTO_ID(d->fc, node);
        break;
    }
    f->flags = (uint8_t)(rnd() % 16u == 0u ? 1u << (rnd() % 3u) : 0u);
    if (rnd() % 16u == 0u) {
        f->flags = (uint8_t)rnd();
    }
    f->len = d->dlc;
    if (rnd() % 8u == 0u) {
        f->len = (uint8_t)(rnd() % 16u == 0u ? rnd() : rnd() % 9u);
    }
    uint64_t w = random_bits(d);
    for (unsigned b = 0; b < 8u; b++) {
        /* bytes past the length stay zero, as the frame contract says, or not */
        f->data[b] = 0u;
        if (b < f->len || rnd() % 8u == 0u) {
            f->data[b] = (uint8_t)(w >> (8u * b));
        }
    }
}

static unsigned unpack_ok[GEN_COUNT], unpack_failed[GEN_COUNT];

static void compare_unpack(size_t i, const proto_msg_desc_t *d, const proto_frame_t *f)
{
    uint8_t a[sizeof(proto_msg_t)], b[sizeof(proto_msg_t)], untouched[sizeof(proto_msg_t)];
    memset(a, 0x5A, sizeof a);
    memset(b, 0x5A, sizeof b);
    memset(untouched, 0x5A, sizeof untouched);
    proto_status_t sa = gen[i].unpack(f, a);
    proto_status_t sb = proto_unpack_desc(d, f, b);
    if (sa != sb) {
        fail_msg("%s id 0x%lx len %u flags %u: generated unpack says %s, the table engine %s",
                 d->name, (unsigned long)f->id, (unsigned)f->len, (unsigned)f->flags,
                 proto_status_name(sa), proto_status_name(sb));
    }
    /* The whole buffer: the struct's bytes (its padding too), and nothing written past it. */
    assert_memory_equal(a, b, sizeof a);
    unpack_seen[sa]++;
    if (sa == PROTO_OK) {
        unpack_ok[i]++;
    } else {
        assert_memory_equal(a, untouched, sizeof a);
        unpack_failed[i]++;
    }
}

static void unpack_matches_the_engine(void **state)
{
    (void)state;
    rs = 0x13198A2E03707344ull;
    for (size_t i = 0; i < GEN_COUNT; i++) {
        const proto_msg_desc_t *d = proto_msg_by_fc((uint8_t)gen[i].fc);
        assert_non_null(d);
        proto_frame_t f;
        for (int it = 0; it < ITER; it++) {
            random_frame(d, &f);
            compare_unpack(i, d, &f);
        }
        uint8_t out[sizeof(proto_msg_t)];
        random_frame(d, &f);
        assert_int_equal(gen[i].unpack(NULL, out), PROTO_E_NULL);
        assert_int_equal(gen[i].unpack(&f, NULL), PROTO_E_NULL);
        print_message("unpack %-10s %6u ok, %6u refused, all as the engine\n", d->name,
                      unpack_ok[i], unpack_failed[i]);
        assert_true(unpack_ok[i] > (unsigned)ITER / 50u && unpack_failed[i] > (unsigned)ITER / 50u);
    }
    /* Every way an unpack can end came up (NULL aside, checked above). */
    static const proto_status_t want[] = {PROTO_OK,     PROTO_E_WRONG_ID, PROTO_E_FLAGS,
                                          PROTO_E_NODE, PROTO_E_LENGTH,   PROTO_E_RESERVED,
                                          PROTO_E_RANGE};
    for (size_t k = 0; k < sizeof want / sizeof want[0]; k++) {
        print_message("unpack status %-20s %7u\n", proto_status_name(want[k]),
                      unpack_seen[want[k]]);
        assert_true(unpack_seen[want[k]] > 0u);
    }
}

/* Every message of the table has its generated pair here (and nothing else is listed). */
static void every_message_is_compared(void **state)
{
    (void)state;
    assert_int_equal(GEN_COUNT, proto_msg_count());
    for (size_t i = 0; i < proto_msg_count(); i++) {
        bool found = false;
        for (size_t j = 0; j < GEN_COUNT; j++) {
            found = found || gen[j].fc == proto_msg_at(i)->fc;
        }
        assert_true(found);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_message_is_compared),
        cmocka_unit_test(pack_matches_the_engine),
        cmocka_unit_test(float_ends_match_the_engine),
        cmocka_unit_test(unpack_matches_the_engine),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
