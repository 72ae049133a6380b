/* protogen: writes what is derived from the message table (host tool, run by the build).
 *
 *   protogen dbc [legs]              the DBC file for a robot with leg nodes 1..legs (default 8)
 *   protogen doc                     the protocol reference (Markdown) of proto/README.md
 *   protogen busload                 the bus-load table (Markdown) of proto/README.md
 *   protogen c                       proto/proto_pack_gen.c: per-message pack and unpack in C
 *   protogen readme FILE [--update]  checks (or rewrites) the generated parts of FILE
 *
 * Exit codes: 0 ok, 1 the README differs from the table (check mode), 2 usage or I/O error
 * (or, for c, a signal shape the C generator does not handle). */
#include <ctype.h>
#include <inttypes.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "legproto.h"

#define BITRATE      1000000.0 /* bit/s, the protocol's default */
#define CONTROL_HZ   1000.0    /* joint control rate of the comparison */
#define BUS_SHARE    0.5       /* the share of a bus a robot may fill (the buses column) */
#define SETPOINT_DLC 6u        /* three i16 joint set-points */

/* Worst-case bits of a classic frame with an 11-bit id, bit stuffing included. */
static unsigned frame_bits(unsigned dlc)
{
    return 55u + 10u * dlc;
}

/* Shortest decimal that reads back as the same float. */
static void fmt_float(char *buf, size_t size, float v)
{
    for (int prec = 1; prec <= 9; prec++) {
        (void)snprintf(buf, size, "%.*g", prec, (double)v);
        if (strtof(buf, NULL) == v) {
            return;
        }
    }
}

/* The shortest plain decimal (no exponent: some DBC parsers drop a signal whose factor is
 * written as 1.52587890625e-05) that reads back as exactly v. */
static void plain_decimal(char *buf, size_t size, double v)
{
    for (int decimals = 0; decimals <= 40; decimals++) {
        (void)snprintf(buf, size, "%.*f", decimals, v);
        if (strtod(buf, NULL) == v) {
            return;
        }
    }
}

/* A scale as written in the DBC and the doc: the decimal the table means (0.001) when the
 * float is the nearest to a short decimal, else the float's exact value (1/65536 =
 * 0.0000152587890625), always in plain decimal. */
static double scale_text(char *buf, size_t size, float v)
{
    fmt_float(buf, size, v);
    size_t digits = 0;
    for (const char *p = buf; *p != '\0' && *p != 'e'; p++) {
        digits += (*p >= '0' && *p <= '9') ? 1u : 0u;
    }
    if (digits > 6u) {
        for (int prec = 1; prec <= 17; prec++) {
            (void)snprintf(buf, size, "%.*g", prec, (double)v);
            if (strtod(buf, NULL) == (double)v) {
                break;
            }
        }
    }
    if (strchr(buf, 'e') != NULL) {
        plain_decimal(buf, size, strtod(buf, NULL));
    }
    return strtod(buf, NULL);
}

/* Physical limit of a raw value: raw times the printed scale, worked out in decimal so that
 * it is exact (255 x 0.005 = 1.275, 65535 x 0.0000152587890625 = 0.9999847412109375): a DBC
 * reader then finds every raw value of the range inside [minimum|maximum], the last step of
 * the gait phase included. Plain decimal, no exponent. */
static void fmt_limit(char *buf, size_t size, const proto_signal_desc_t *s, int64_t raw)
{
    char sc[40];
    if (s->ctype != PROTO_CT_F32) {
        (void)snprintf(buf, size, "%lld", (long long)raw);
        return;
    }
    (void)scale_text(sc, sizeof sc, s->scale);
    uint64_t mant = 0;
    int decimals = -1;
    for (const char *p = sc; *p != '\0'; p++) {
        if (*p == '.') {
            decimals = 0;
        } else if (*p >= '0' && *p <= '9') {
            mant = mant * 10u + (uint64_t)(*p - '0');
            decimals += decimals >= 0 ? 1 : 0;
        }
    }
    decimals = decimals < 0 ? 0 : decimals;
    uint64_t mag = raw < 0 ? (uint64_t)(-raw) : (uint64_t)raw;
    if (s->offset != 0.0f || (mag != 0u && mant > UINT64_MAX / mag)) {
        plain_decimal(buf, size, (double)raw * strtod(sc, NULL) + (double)s->offset);
        return;
    }
    uint64_t product = mant * mag;
    char digits[32];
    int n = snprintf(digits, sizeof digits, "%0*" PRIu64, decimals + 1, product);
    int whole = n - decimals;
    int last = n - 1;
    while (last >= whole && digits[last] == '0') {
        last--; /* trailing zeros of the fraction */
    }
    (void)snprintf(buf, size, "%s%.*s%s%.*s", raw < 0 && product != 0u ? "-" : "", whole, digits,
                   last >= whole ? "." : "", last >= whole ? last - whole + 1 : 0, digits + whole);
}

static const char *type_name(const proto_signal_desc_t *s)
{
    static char buf[16];
    (void)snprintf(buf, sizeof buf, "%c%u", s->is_signed ? 'i' : 'u', (unsigned)s->bit_len);
    return buf;
}

/* ---- DBC ---- */

static void dbc_receivers(FILE *o, const proto_msg_desc_t *d, unsigned legs, unsigned node)
{
    if (strcmp(d->receiver, "MASTER") == 0) {
        fputs("MASTER", o);
        return;
    }
    if (node != 0u) {
        fprintf(o, "LEG%u", node);
        return;
    }
    for (unsigned l = 1; l <= legs; l++) {
        fprintf(o, "%sLEG%u", l > 1u ? "," : "", l);
    }
}

static void dbc_message(FILE *o, const proto_msg_desc_t *d, unsigned legs, unsigned node)
{
    uint32_t id = PROTO_ID(d->fc, node);
    char sender[16];
    /* ESTOP from a node id is a leg stopping itself and telling the others */
    bool leg_sends = strcmp(d->sender, "LEG") == 0 || (d->fc == PROTO_FC_ESTOP && node != 0u);
    if (leg_sends) {
        (void)snprintf(sender, sizeof sender, "LEG%u", node);
    } else {
        (void)snprintf(sender, sizeof sender, "%s", d->sender);
    }
    if (node == 0u) {
        fprintf(o, "BO_ %u %s: %u %s\n", (unsigned)id, d->name, (unsigned)d->dlc, sender);
    } else {
        fprintf(o, "BO_ %u %s_%u: %u %s\n", (unsigned)id, d->name, node, (unsigned)d->dlc, sender);
    }
    for (uint8_t k = 0; k < d->signal_count; k++) {
        const proto_signal_desc_t *s = &d->signals[k];
        char sc[40], of[40], lo[40], hi[40];
        (void)scale_text(sc, sizeof sc, s->scale);
        fmt_float(of, sizeof of, s->offset);
        fmt_limit(lo, sizeof lo, s, s->raw_min);
        fmt_limit(hi, sizeof hi, s, s->raw_max);
        fprintf(o, " SG_ %s : %u|%u@1%c (%s,%s) [%s|%s] \"%s\" ", s->name, (unsigned)s->start_bit,
                (unsigned)s->bit_len, s->is_signed ? '-' : '+', sc, of, lo, hi, s->unit);
        if (d->fc == PROTO_FC_ESTOP && node != 0u) {
            fputs("MASTER", o);
            for (unsigned l = 1; l <= legs; l++) {
                if (l != node) {
                    fprintf(o, ",LEG%u", l);
                }
            }
        } else {
            dbc_receivers(o, d, legs, strcmp(d->sender, "MASTER") == 0 ? node : 0u);
        }
        fputc('\n', o);
    }
    fputc('\n', o);
}

/* The node ids a message appears with in the DBC. */
static unsigned node_list(const proto_msg_desc_t *d, unsigned legs, unsigned *nodes)
{
    unsigned n = 0;
    if (d->nodes != PROTO_NODES_LEG) {
        nodes[n++] = 0;
    }
    if (d->nodes != PROTO_NODES_BROADCAST) {
        for (unsigned l = 1; l <= legs; l++) {
            nodes[n++] = l;
        }
    }
    return n;
}

static void write_dbc(FILE *o, unsigned legs)
{
    unsigned nodes[PROTO_NODE_MAX + 1u];
    fputs("VERSION \"legnode protocol, generated from proto/proto_table.c\"\n\n", o);
    fputs("NS_ :\n\tCM_\n\tBA_DEF_\n\tBA_\n\tVAL_\n\tBA_DEF_DEF_\n\tVAL_TABLE_\n\n", o);
    fputs("BS_:\n\n", o);
    fputs("BU_: MASTER", o);
    for (unsigned l = 1; l <= legs; l++) {
        fprintf(o, " LEG%u", l);
    }
    fputs("\n\n", o);
    for (size_t t = 0; t < proto_value_table_count(); t++) {
        const proto_value_table_t *vt = proto_value_table_at(t);
        fprintf(o, "VAL_TABLE_ %s", vt->name);
        for (int e = (int)vt->count - 1; e >= 0; e--) {
            fprintf(o, " %ld \"%s\"", (long)vt->entries[e].value, vt->entries[e].name);
        }
        fputs(" ;\n", o);
    }
    fputc('\n', o);
    for (size_t i = 0; i < proto_msg_count(); i++) {
        const proto_msg_desc_t *d = proto_msg_at(i);
        unsigned n = node_list(d, legs, nodes);
        for (unsigned k = 0; k < n; k++) {
            dbc_message(o, d, legs, nodes[k]);
        }
    }
    fputs("CM_ \"Leg-controller node protocol. Classic CAN 2.0A, 11-bit ids, 1 Mbit/s; "
          "id = (function code << 7) | node id.\";\n",
          o);
    fputs("CM_ BU_ MASTER \"body controller\";\n", o);
    for (unsigned l = 1; l <= legs; l++) {
        fprintf(o, "CM_ BU_ LEG%u \"leg node %u\";\n", l, l);
    }
    for (size_t i = 0; i < proto_msg_count(); i++) {
        const proto_msg_desc_t *d = proto_msg_at(i);
        unsigned n = node_list(d, legs, nodes);
        for (unsigned k = 0; k < n; k++) {
            uint32_t id = PROTO_ID(d->fc, nodes[k]);
            fprintf(o, "CM_ BO_ %u \"%s\";\n", (unsigned)id, d->comment);
            for (uint8_t s = 0; s < d->signal_count; s++) {
                fprintf(o, "CM_ SG_ %u %s \"%s\";\n", (unsigned)id, d->signals[s].name,
                        d->signals[s].comment);
            }
        }
    }
    fputs("BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 65535;\n", o);
    fputs("BA_DEF_ BO_ \"GenMsgSendType\" ENUM \"Cyclic\",\"OnEvent\";\n", o);
    fputs("BA_DEF_DEF_ \"GenMsgCycleTime\" 0;\n", o);
    fputs("BA_DEF_DEF_ \"GenMsgSendType\" \"OnEvent\";\n", o);
    for (size_t i = 0; i < proto_msg_count(); i++) {
        const proto_msg_desc_t *d = proto_msg_at(i);
        unsigned n = node_list(d, legs, nodes);
        for (unsigned k = 0; k < n; k++) {
            uint32_t id = PROTO_ID(d->fc, nodes[k]);
            bool cyclic = d->cycle_ms != 0u;
            fprintf(o, "BA_ \"GenMsgCycleTime\" BO_ %u %u;\n", (unsigned)id,
                    cyclic ? (unsigned)d->cycle_ms : 0u);
            fprintf(o, "BA_ \"GenMsgSendType\" BO_ %u %u;\n", (unsigned)id, cyclic ? 0u : 1u);
        }
    }
    for (size_t i = 0; i < proto_msg_count(); i++) {
        const proto_msg_desc_t *d = proto_msg_at(i);
        unsigned n = node_list(d, legs, nodes);
        for (unsigned k = 0; k < n; k++) {
            uint32_t id = PROTO_ID(d->fc, nodes[k]);
            for (uint8_t s = 0; s < d->signal_count; s++) {
                const proto_value_table_t *vt = d->signals[s].values;
                if (vt == NULL) {
                    continue;
                }
                fprintf(o, "VAL_ %u %s", (unsigned)id, d->signals[s].name);
                for (int e = (int)vt->count - 1; e >= 0; e--) {
                    fprintf(o, " %ld \"%s\"", (long)vt->entries[e].value, vt->entries[e].name);
                }
                fputs(" ;\n", o);
            }
        }
    }
}

/* ---- protocol doc ---- */

static void rate_text(char *buf, size_t size, const proto_msg_desc_t *d)
{
    if (d->cycle_ms == 0u) {
        (void)snprintf(buf, size, "on event");
    } else {
        (void)snprintf(buf, size, "%u ms (%g Hz)%s", (unsigned)d->cycle_ms,
                       1000.0 / (double)d->cycle_ms, d->per_leg ? " per leg" : "");
    }
}

static const char *nodes_text(proto_node_rule_t r)
{
    switch (r) {
    case PROTO_NODES_BROADCAST:
        return "0 (broadcast)";
    case PROTO_NODES_ANY:
        return "0 (all legs) or 1..127";
    case PROTO_NODES_LEG:
        return "1..127";
    }
    return "?";
}

static void write_doc(FILE *o)
{
    fputs("| id | message | length | sender | receiver | node ids | default rate |\n", o);
    fputs("|---|---|---|---|---|---|---|\n", o);
    for (size_t i = 0; i < proto_msg_count(); i++) {
        const proto_msg_desc_t *d = proto_msg_at(i);
        char rate[48];
        rate_text(rate, sizeof rate, d);
        fprintf(o, "| 0x%03X + node | %s | %u | %s | %s | %s | %s |\n",
                (unsigned)PROTO_ID(d->fc, 0), d->name, (unsigned)d->dlc, d->sender, d->receiver,
                nodes_text(d->nodes), rate);
    }
    for (size_t i = 0; i < proto_msg_count(); i++) {
        const proto_msg_desc_t *d = proto_msg_at(i);
        char rate[48];
        rate_text(rate, sizeof rate, d);
        fprintf(o, "\n### %s (function code 0x%X, id 0x%03X + node)\n\n", d->name, (unsigned)d->fc,
                (unsigned)PROTO_ID(d->fc, 0));
        fprintf(o, "%s. %u bytes, %s to %s, node ids %s, %s.\n\n", d->comment, (unsigned)d->dlc,
                d->sender, d->receiver, nodes_text(d->nodes), rate);
        fputs("| field | bits | type | scale | unit | range | values | meaning |\n", o);
        fputs("|---|---|---|---|---|---|---|---|\n", o);
        for (uint8_t k = 0; k < d->signal_count; k++) {
            const proto_signal_desc_t *s = &d->signals[k];
            char sc[40], lo[40], hi[40];
            (void)scale_text(sc, sizeof sc, s->scale);
            fmt_limit(lo, sizeof lo, s, s->raw_min);
            fmt_limit(hi, sizeof hi, s, s->raw_max);
            fprintf(o, "| %s | %u..%u | %s | %s | %s | %s .. %s%s | %s | %s |\n", s->name,
                    (unsigned)s->start_bit, (unsigned)(s->start_bit + s->bit_len - 1u),
                    type_name(s), sc, s->unit[0] != '\0' ? s->unit : "-", lo, hi,
                    s->wraps ? " (wraps)" : "", s->values != NULL ? s->values->name : "-",
                    s->comment);
        }
    }
    fputs("\n### Value tables\n\n", o);
    for (size_t t = 0; t < proto_value_table_count(); t++) {
        const proto_value_table_t *vt = proto_value_table_at(t);
        fprintf(o, "- **%s**%s:", vt->name, vt->bits ? " (bits)" : "");
        for (uint8_t e = 0; e < vt->count; e++) {
            if (vt->bits) {
                fprintf(o, "%s 0x%02lX %s", e > 0u ? "," : "", (long)vt->entries[e].value,
                        vt->entries[e].name);
            } else {
                fprintf(o, "%s %ld %s", e > 0u ? "," : "", (long)vt->entries[e].value,
                        vt->entries[e].name);
            }
        }
        fputs("\n", o);
    }
}

/* ---- bus load ---- */

typedef struct load {
    double frames; /* per second */
    double bits;   /* per second */
} load_t;

/* The protocol at its default rates: cyclic broadcasts once, cyclic leg messages per leg.
 * With authenticated, every cyclic message the mode protects is followed by an AUTH frame. */
static load_t load_default(unsigned legs, bool authenticated)
{
    load_t l = {0.0, 0.0};
    const proto_msg_desc_t *auth = proto_msg_by_fc(PROTO_FC_AUTH);
    for (size_t i = 0; i < proto_msg_count(); i++) {
        const proto_msg_desc_t *d = proto_msg_at(i);
        if (d->cycle_ms == 0u) {
            continue;
        }
        double hz = 1000.0 / (double)d->cycle_ms * (d->per_leg ? (double)legs : 1.0);
        l.frames += hz;
        l.bits += hz * (double)frame_bits(d->dlc);
        if (authenticated && d->auth_rule != PROTO_AUTH_RULE_NONE && auth != NULL) {
            l.frames += hz;
            l.bits += hz * (double)frame_bits(auth->dlc);
        }
    }
    return l;
}

/* The same robot with its joints driven from the body controller: one set-point frame per leg
 * per control tick, plus each leg's LEG_STATE and HEARTBEAT telemetry at their default rates. */
static load_t load_streamed(unsigned legs)
{
    load_t l = {CONTROL_HZ * legs, CONTROL_HZ * legs * (double)frame_bits(SETPOINT_DLC)};
    const uint8_t kept[] = {PROTO_FC_LEG_STATE, PROTO_FC_HEARTBEAT};
    for (size_t k = 0; k < sizeof kept; k++) {
        const proto_msg_desc_t *d = proto_msg_by_fc(kept[k]);
        double hz = 1000.0 / (double)d->cycle_ms * (double)legs;
        l.frames += hz;
        l.bits += hz * (double)frame_bits(d->dlc);
    }
    return l;
}

/* The cyclic messages the authenticated mode protects, as "GAIT_CLOCK, MOTION". */
static void protected_cyclic(char *buf, size_t size)
{
    size_t used = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < proto_msg_count() && used < size; i++) {
        const proto_msg_desc_t *d = proto_msg_at(i);
        if (d->cycle_ms != 0u && d->auth_rule != PROTO_AUTH_RULE_NONE) {
            int n = snprintf(buf + used, size - used, "%s%s", used > 0u ? ", " : "", d->name);
            used += n > 0 ? (size_t)n : 0u;
        }
    }
}

static void write_busload(FILE *o)
{
    fputs("Worst-case bits per classic frame with an 11-bit id and bit stuffing: 55 + 10 n for "
          "n data bytes\n(",
          o);
    for (size_t i = 0; i < proto_msg_count(); i++) {
        const proto_msg_desc_t *d = proto_msg_at(i);
        fprintf(o, "%s%s %u", i > 0u ? ", " : "", d->name, frame_bits(d->dlc));
    }
    fputs(" bits). Cyclic traffic only; event messages (ESTOP, NODE_CMD, EMCY, PARAM, CHAL, "
          "SYNC) and their\nAUTH frames are excluded.\n",
          o);
    fputs("Default rates:", o);
    for (int per_leg = 0; per_leg <= 1; per_leg++) {
        const char *sep = " ";
        for (size_t i = 0; i < proto_msg_count(); i++) {
            const proto_msg_desc_t *d = proto_msg_at(i);
            if (d->cycle_ms != 0u && d->per_leg == (per_leg != 0)) {
                fprintf(o, "%s%s", sep, d->name);
                sep = ", ";
            }
        }
        fputs(per_leg != 0 ? " per leg.\n" : " once per bus;", o);
    }
    char prot[96];
    protected_cyclic(prot, sizeof prot);
    fprintf(o, "Authenticated: the same, each %s frame followed by its AUTH frame.\n", prot);
    fprintf(o,
            "Streamed: one %u-byte set-point frame (3 x i16) per leg at %.0f Hz, plus "
            "LEG_STATE and HEARTBEAT per leg.\n\n",
            SETPOINT_DLC, CONTROL_HZ);
    fprintf(o,
            "Buses: the 1 Mbit/s buses the robot needs at the default rates for each to stay "
            "at or below %.0f %% (its legs split evenly, GAIT_CLOCK and MOTION on every bus).\n\n",
            100.0 * BUS_SHARE);
    fputs("| legs | default: frames/s | default: bit/s | default: load at 1 Mbit/s | buses | "
          "authenticated: frames/s | authenticated: bit/s | authenticated: load | streamed "
          "1 kHz: frames/s | streamed: bit/s | streamed: load at 1 Mbit/s |\n",
          o);
    fputs("|---|---|---|---|---|---|---|---|---|---|---|\n", o);
    const unsigned robots[] = {2, 4, 6, 8, 12, 16, 24, 32, 48, 64};
    for (size_t r = 0; r < sizeof robots / sizeof robots[0]; r++) {
        load_t a = load_default(robots[r], false);
        load_t s = load_default(robots[r], true);
        load_t b = load_streamed(robots[r]);
        unsigned buses = 1u;
        while (buses < robots[r] &&
               load_default((robots[r] + buses - 1u) / buses, false).bits > BUS_SHARE * BITRATE) {
            buses++;
        }
        fprintf(o,
                "| %u | %.0f | %.0f | %.1f %% | %u | %.0f | %.0f | %.1f %% | %.0f | %.0f | "
                "%.1f %%%s |\n",
                robots[r], a.frames, a.bits, 100.0 * a.bits / BITRATE, buses, s.frames, s.bits,
                100.0 * s.bits / BITRATE, b.frames, b.bits, 100.0 * b.bits / BITRATE,
                b.bits > BITRATE ? " (does not fit)" : "");
    }
}

/* ---- README sections ---- */

/* ---- generated pack/unpack (proto/proto_pack_gen.c) ----
 * Per message, straight-line C with every shift, mask, scale and limit a constant, doing what
 * the table engine (proto_pack.c) does in the same order, so that bytes, fields and status
 * come out the same (test_proto_gen checks it): pack takes the signals in table order and
 * stops at the first that is not finite or out of range (a run of integer signals, which can
 * only be out of range, is tested at once: the answer is the same); unpack checks id, flags, node
 * id, length, reserved bits, then every signal's range, and writes the output (padding zeroed, as
 * the engine's scratch copy does) only when all passed. Float signals compute in float exactly as
 * the engine does (divide by the scale, compare, round half away from zero). */

/* "GAIT_CLOCK" -> "gait_clock" */
static void c_lower(char *buf, size_t size, const char *name)
{
    size_t i = 0;
    for (; name[i] != '\0' && i + 1u < size; i++) {
        buf[i] = (char)tolower((unsigned char)name[i]);
    }
    buf[i] = '\0';
}

/* A float constant as C source that reads back as the same float ("0.0001f", "-0.5f"). */
static void c_float(char *buf, size_t size, float v)
{
    char t[32];
    fmt_float(t, sizeof t, v);
    bool has_point = strpbrk(t, ".e") != NULL;
    (void)snprintf(buf, size, "%s%sf", t, has_point ? "" : ".0");
}

static uint32_t c_mask(unsigned len)
{
    return len >= 32u ? 0xFFFFFFFFu : ((1u << len) - 1u);
}

/* The largest value of a struct field type (the raw range an integer field can hold). */
static int64_t c_type_max(proto_ctype_t t)
{
    switch (t) {
    case PROTO_CT_U8:
        return 0xFF;
    case PROTO_CT_U16:
        return 0xFFFF;
    case PROTO_CT_U32:
        return 0xFFFFFFFFLL;
    case PROTO_CT_F32:
        break;
    }
    return 0;
}

static const char *c_field_type(proto_ctype_t t)
{
    switch (t) {
    case PROTO_CT_U8:
        return "uint8_t";
    case PROTO_CT_U16:
        return "uint16_t";
    case PROTO_CT_U32:
        return "uint32_t";
    case PROTO_CT_F32:
        break;
    }
    return "float";
}

/* The shapes the generator writes code for; the table keeps to them (test_proto_table). */
static bool c_supported(const proto_msg_desc_t *d, const proto_signal_desc_t *s)
{
    unsigned end = (unsigned)s->start_bit + s->bit_len;
    if (s->bit_len < 1u || s->bit_len > 32u || end > 8u * d->dlc || s->raw_min > s->raw_max) {
        return false;
    }
    if (s->ctype == PROTO_CT_F32) {
        /* raw values exact in float and in int32, as the engine assumes */
        return s->bit_len <= 24u && s->raw_min >= -(1LL << 24) && s->raw_max < (1LL << 24) &&
               (s->is_signed ? s->raw_min >= -(1LL << (s->bit_len - 1u)) &&
                                   s->raw_max < (1LL << (s->bit_len - 1u))
                             : s->raw_min >= 0 && s->raw_max <= (int64_t)c_mask(s->bit_len));
    }
    /* integer fields: unsigned signals whose range fits both the field and the bits */
    return !s->is_signed && s->raw_min >= 0 && s->raw_max <= c_type_max(s->ctype) &&
           s->raw_max <= (int64_t)c_mask(s->bit_len);
}

/* ORs the (masked) 32-bit value `v` into lo/hi at the signal's bits. */
static void c_put(FILE *o, const proto_signal_desc_t *s, const char *v)
{
    unsigned start = s->start_bit;
    unsigned end = start + s->bit_len;
    if (start >= 32u) {
        if (start == 32u) {
            fprintf(o, "    hi |= %s;\n", v);
        } else {
            fprintf(o, "    hi |= %s << %uu;\n", v, start - 32u);
        }
        return;
    }
    if (start == 0u) {
        fprintf(o, "    lo |= %s;\n", v);
    } else {
        fprintf(o, "    lo |= %s << %uu;\n", v, start);
    }
    if (end > 32u) {
        fprintf(o, "    hi |= %s >> %uu;\n", v, 32u - start);
    }
}

/* The signal's bits out of lo/hi (dlc bytes loaded), as an expression of type uint32_t. */
static void c_get(char *buf, size_t size, const proto_signal_desc_t *s, unsigned dlc)
{
    unsigned start = s->start_bit;
    unsigned end = start + s->bit_len;
    const char *w = start >= 32u ? "hi" : "lo";
    unsigned sh = start % 32u;
    char e[96];
    if (start < 32u && end > 32u) {
        (void)snprintf(e, sizeof e, "(lo >> %uu) | (hi << %uu)", sh, 32u - sh);
    } else if (sh == 0u) {
        (void)snprintf(e, sizeof e, "%s", w);
    } else {
        (void)snprintf(e, sizeof e, "%s >> %uu", w, sh);
    }
    /* No mask when the signal ends at the last loaded bit: the shift leaves nothing above. */
    if (end == 8u * dlc || end == 32u) {
        (void)snprintf(buf, size, "%s", e);
    } else if (strchr(e, '>') != NULL) {
        (void)snprintf(buf, size, "(%s) & 0x%Xu", e, (unsigned)c_mask(s->bit_len));
    } else {
        (void)snprintf(buf, size, "%s & 0x%Xu", e, (unsigned)c_mask(s->bit_len));
    }
}

/* Whether the engine takes a float signal's scaled value x >= 0 (the x + 0.5 branch of its
 * rounding): inside its float check and rounding to at most max (max + 1 when it wraps). */
static bool engine_takes_pos(const proto_signal_desc_t *s, float x)
{
    float hi = (float)(int32_t)s->raw_max + 1.5f;
    float lim = (float)(int32_t)s->raw_max + (s->wraps ? 2.0f : 1.0f);
    return x < hi && x + 0.5f < lim;
}

/* The same for x < 0 (the x - 0.5 branch), rounding to at least min. */
static bool engine_takes_neg(const proto_signal_desc_t *s, float x)
{
    float lo = (float)(int32_t)s->raw_min - 0.5f;
    float lim = (float)(int32_t)s->raw_min - 1.0f;
    return x >= lo && x - 0.5f > lim;
}

/* The float boundary where `takes` turns false, searched from near `guess` one float at a
 * time (takes is monotone: true below the boundary for dir > 0, above it for dir < 0): the
 * smallest value taken no longer (dir > 0), or the largest (dir < 0). The generated code
 * compares against it, so that it takes exactly what the engine takes, the float rounding of
 * x +- 0.5 included. */
static float boundary(const proto_signal_desc_t *s,
                      bool (*takes)(const proto_signal_desc_t *, float), float guess, int dir)
{
    float up = dir > 0 ? INFINITY : -INFINITY;
    float x = guess;
    for (int i = 0; i < 64 && !takes(s, x); i++) {
        x = nextafterf(x, -up); /* back inside */
    }
    for (int i = 0; i < 4096 && takes(s, x); i++) {
        x = nextafterf(x, up); /* out to the first value not taken */
    }
    if (takes(s, x) || !takes(s, nextafterf(x, -up))) {
        fprintf(stderr, "protogen: %s: no float boundary near %g\n", s->name, (double)guess);
        exit(2);
    }
    return x;
}

static void c_pack_signal(FILE *o, const proto_signal_desc_t *s, unsigned k)
{
    char sc[48], lim[48];
    int64_t max_field = c_type_max(s->ctype);
    fprintf(o, "    /* %s: bits %u..%u */\n", s->name, (unsigned)s->start_bit,
            (unsigned)(s->start_bit + s->bit_len - 1u));
    if (s->ctype != PROTO_CT_F32) {
        fprintf(o, "    uint32_t r%u = m->%s;\n", k, s->field);
        if (s->raw_min > 0 && s->raw_max < max_field) {
            fprintf(o, "    if (r%u < %lldu || r%u > %lldu) {\n", k, (long long)s->raw_min, k,
                    (long long)s->raw_max);
            fputs("        return PROTO_E_RANGE;\n    }\n", o);
        } else if (s->raw_min > 0) {
            fprintf(o, "    if (r%u < %lldu) {\n", k, (long long)s->raw_min);
            fputs("        return PROTO_E_RANGE;\n    }\n", o);
        } else if (s->raw_max < max_field) {
            fprintf(o, "    if (r%u > %lldu) {\n", k, (long long)s->raw_max);
            fputs("        return PROTO_E_RANGE;\n    }\n", o);
        }
        char v[16];
        (void)snprintf(v, sizeof v, "r%u", k);
        c_put(o, s, v);
        return;
    }
    fprintf(o, "    float v%u = m->%s;\n", k, s->field);
    c_float(sc, sizeof sc, s->scale);
    if (s->offset != 0.0f) {
        char off[48];
        c_float(off, sizeof off, s->offset);
        fprintf(o, "    float x%u = (v%u - %s) / %s;\n", k, k, off, sc);
    } else {
        fprintf(o, "    float x%u = v%u / %s;\n", k, k, sc);
    }
    /* The engine takes x when it lies in [min - 0.5, max + 1.5) and its rounding (half away
     * from zero, in float) is in [min, max] (max + 1 wrapping to min). For ranges around
     * zero that is an open interval of x whose ends `boundary` finds, and the shapes below
     * test it in fewer steps and round the same way. NaN and Inf fail every comparison, and
     * only then does the code ask which of the two it was, so a NaN still says NOT_FINITE. */
    const char *fail =
        "        return isfinite(v%u) ? PROTO_E_RANGE : PROTO_E_NOT_FINITE;\n    }\n";
    bool exact = s->raw_min > -(1LL << 22) && s->raw_max < (1LL << 22) && s->raw_max >= 1;
    if (exact && s->raw_min == 0) {
        /* in (lo, hi) x rounds as x + 0.5 does: for x < 0 both give 0 */
        float lo = boundary(s, engine_takes_neg, -0.5f, -1);
        float top = (float)(int32_t)s->raw_max + (s->wraps ? 1.5f : 0.5f);
        float hi = boundary(s, engine_takes_pos, top, 1);
        /* One comparison instead of two. t = x + 0.5 (in float) never falls as x grows, so
         * the x taken, (lo, hi), give t in [t(first), t(last)] and every x refused a t
         * outside it, as long as the rounding of x + 0.5 does not join a refused x with a
         * taken one: t(lo) < t(first) and t(last) < t(hi). Those t are positive and finite,
         * so their bits read as unsigned integers keep their order, and every t <= 0 (sign
         * bit set), Inf or NaN has bits beyond them: one unsigned comparison of t's bits
         * decides, NaN included, and the conversion takes t itself. */
        float first = nextafterf(lo, INFINITY);
        float last = nextafterf(hi, -INFINITY);
        float t_first = first + 0.5f;
        float t_last = last + 0.5f;
        float t_lo = lo + 0.5f;
        float t_hi = hi + 0.5f;
        if (t_first > 0.0f && isfinite(t_last) && t_lo < t_first && t_hi > t_last) {
            uint32_t b_first, b_last;
            memcpy(&b_first, &t_first, sizeof b_first);
            memcpy(&b_last, &t_last, sizeof b_last);
            fprintf(o, "    float t%u = x%u + 0.5f;\n", k, k);
            fprintf(o, "    uint32_t b%u;\n    memcpy(&b%u, &t%u, sizeof b%u);\n", k, k, k, k);
            fprintf(o, "    if (b%u - 0x%08Xu > 0x%08Xu) {\n", k, (unsigned)b_first,
                    (unsigned)(b_last - b_first));
            fprintf(o, fail, k);
            fprintf(o, "    uint32_t r%u = (uint32_t)t%u;\n", k, k);
        } else {
            c_float(sc, sizeof sc, lo);
            c_float(lim, sizeof lim, hi);
            fprintf(o, "    if (!(x%u > %s && x%u < %s)) {\n", k, sc, k, lim);
            fprintf(o, fail, k);
            fprintf(o, "    uint32_t r%u = (uint32_t)(x%u + 0.5f);\n", k, k);
        }
        bool wrap_is_mask = s->wraps && (uint64_t)s->raw_max + 1u == (uint64_t)1 << s->bit_len;
        if (s->wraps && !wrap_is_mask) {
            fprintf(o, "    if (r%u == %lldu) {\n        r%u = 0u;\n    }\n", k,
                    (long long)s->raw_max + 1, k);
        }
        char v[48];
        if (wrap_is_mask) {
            (void)snprintf(v, sizeof v, "(r%u & 0x%Xu)", k, (unsigned)c_mask(s->bit_len));
        } else {
            (void)snprintf(v, sizeof v, "r%u", k);
        }
        c_put(o, s, v);
        return;
    }
    if (exact && s->raw_min < 0 && !s->wraps) {
        /* |x| against the end of its side; x - 0.5 for x < 0 is -(|x| + 0.5) exactly, so
         * rounding |x| and giving it x's sign back is the engine's rounding */
        float pos = boundary(s, engine_takes_pos, (float)(int32_t)s->raw_max + 0.5f, 1);
        float neg = -boundary(s, engine_takes_neg, (float)(int32_t)s->raw_min - 0.5f, -1);
        fprintf(o, "    float a%u = fabsf(x%u);\n", k, k);
        c_float(sc, sizeof sc, pos < neg ? pos : neg);
        if (pos == neg) {
            fprintf(o, "    if (!(a%u < %s)) {\n", k, sc);
        } else {
            c_float(lim, sizeof lim, pos < neg ? neg : pos);
            fprintf(o, "    if (!(a%u < %s) && !(a%u < %s && x%u %s 0.0f)) {\n", k, sc, k, lim, k,
                    pos < neg ? "<" : ">");
        }
        fprintf(o, fail, k);
        /* the sign from x's bits: (r ^ -1) + 1 = -r, branch-free */
        fprintf(o, "    uint32_t n%u;\n    memcpy(&n%u, &x%u, sizeof n%u);\n", k, k, k, k);
        fprintf(o, "    n%u >>= 31u;\n", k);
        fprintf(o, "    uint32_t r%u = ((uint32_t)(a%u + 0.5f) ^ (0u - n%u)) + n%u;\n", k, k, k, k);
        char v[48];
        (void)snprintf(v, sizeof v, "(r%u & 0x%Xu)", k, (unsigned)c_mask(s->bit_len));
        c_put(o, s, v);
        return;
    }
    /* any other shape: the engine's steps as they are */
    c_float(sc, sizeof sc, (float)(int32_t)s->raw_min - 0.5f);
    c_float(lim, sizeof lim, (float)(int32_t)s->raw_max + 1.5f);
    fprintf(o, "    if (!(x%u >= %s && x%u < %s)) {\n", k, sc, k, lim);
    fprintf(o, fail, k);
    fprintf(o, "    int32_t r%u = (int32_t)(x%u + (x%u >= 0.0f ? 0.5f : -0.5f));\n", k, k, k);
    if (s->wraps) {
        fprintf(o, "    if (r%u == %lld) {\n        r%u = %lld;\n    }\n", k,
                (long long)s->raw_max + 1, k, (long long)s->raw_min);
    }
    fprintf(o, "    if (r%u < %lld || r%u > %lld) {\n        return PROTO_E_RANGE;\n    }\n", k,
            (long long)s->raw_min, k, (long long)s->raw_max);
    char v[48];
    if (s->raw_min < 0) {
        (void)snprintf(v, sizeof v, "((uint32_t)r%u & 0x%Xu)", k, (unsigned)c_mask(s->bit_len));
    } else {
        (void)snprintf(v, sizeof v, "(uint32_t)r%u", k);
    }
    c_put(o, s, v);
}

/* Whether an integer signal's one check is raw < 2^width (its range all of its bits, its
 * field wider, so raw >> width is 0 exactly when it is in range), and that width. */
static bool c_mask_check(const proto_signal_desc_t *s, unsigned *width)
{
    if (s->ctype == PROTO_CT_F32 || s->raw_min != 0 || s->raw_max >= c_type_max(s->ctype)) {
        return false;
    }
    uint64_t n = (uint64_t)s->raw_max + 1u;
    if ((n & (n - 1u)) != 0u) {
        return false;
    }
    *width = 0u;
    while (((uint64_t)1 << *width) < n) {
        (*width)++;
    }
    return true;
}

/* How many signals from k on c_mask_check takes, up to 4 (the test stays on one line).
 * Such a run refuses with one status and nothing else is checked between its signals, so
 * which of them is out of range does not change the answer: one test of the bits above
 * each width (the OR of raw >> width) stands for all of them. */
static unsigned c_mask_run(const proto_msg_desc_t *d, unsigned k)
{
    unsigned n = 0u;
    unsigned w;
    while (n < 4u && k + n < d->signal_count && c_mask_check(&d->signals[k + n], &w)) {
        n++;
    }
    return n;
}

/* Packs the n signals from k on of a c_mask_run with its one test. */
static void c_pack_mask_run(FILE *o, const proto_msg_desc_t *d, unsigned k, unsigned n)
{
    for (unsigned i = k; i < k + n; i++) {
        const proto_signal_desc_t *s = &d->signals[i];
        fprintf(o, "    /* %s: bits %u..%u */\n", s->name, (unsigned)s->start_bit,
                (unsigned)(s->start_bit + s->bit_len - 1u));
        fprintf(o, "    uint32_t r%u = m->%s;\n", i, s->field);
    }
    fputs("    if ((", o);
    for (unsigned i = k; i < k + n; i++) {
        unsigned w = 0u;
        (void)c_mask_check(&d->signals[i], &w);
        fprintf(o, "%s(r%u >> %uu)", i > k ? " | " : "", i, w);
    }
    fputs(") != 0u) {\n        return PROTO_E_RANGE;\n    }\n", o);
    for (unsigned i = k; i < k + n; i++) {
        char v[16];
        (void)snprintf(v, sizeof v, "r%u", i);
        c_put(o, &d->signals[i], v);
    }
}

static void c_unpack_signal(FILE *o, const proto_signal_desc_t *s, unsigned k, unsigned dlc)
{
    char bits[128];
    c_get(bits, sizeof bits, s, dlc);
    fprintf(o, "    /* %s: bits %u..%u */\n", s->name, (unsigned)s->start_bit,
            (unsigned)(s->start_bit + s->bit_len - 1u));
    fprintf(o, "    uint32_t u%u = %s;\n", k, bits);
    if (s->is_signed) {
        uint32_t sign = 1u << (s->bit_len - 1u);
        if (s->bit_len == 32u) {
            fprintf(o, "    int32_t r%u;\n    memcpy(&r%u, &u%u, sizeof r%u);\n", k, k, k, k);
        } else {
            fprintf(o, "    int32_t r%u = (int32_t)(u%u ^ 0x%Xu) - 0x%X;\n", k, k, (unsigned)sign,
                    (unsigned)sign);
        }
        bool lo_bound = s->raw_min > -(int64_t)sign;
        bool hi_bound = s->raw_max < (int64_t)sign - 1;
        if (lo_bound || hi_bound) {
            fprintf(o, "    if (");
            if (lo_bound) {
                fprintf(o, "r%u < %lld", k, (long long)s->raw_min);
            }
            if (hi_bound) {
                fprintf(o, "%sr%u > %lld", lo_bound ? " || " : "", k, (long long)s->raw_max);
            }
            fputs(") {\n        return PROTO_E_RANGE;\n    }\n", o);
        }
        return;
    }
    bool lo_bound = s->raw_min > 0;
    bool hi_bound = s->raw_max < (int64_t)c_mask(s->bit_len);
    if (lo_bound || hi_bound) {
        fprintf(o, "    if (");
        if (lo_bound) {
            fprintf(o, "u%u < %lldu", k, (long long)s->raw_min);
        }
        if (hi_bound) {
            fprintf(o, "%su%u > %lldu", lo_bound ? " || " : "", k, (long long)s->raw_max);
        }
        fputs(") {\n        return PROTO_E_RANGE;\n    }\n", o);
    }
}

static void c_unpack_store(FILE *o, const proto_signal_desc_t *s, unsigned k)
{
    if (s->ctype != PROTO_CT_F32) {
        if (s->ctype == PROTO_CT_U32) {
            fprintf(o, "    out->%s = u%u;\n", s->field, k);
        } else {
            fprintf(o, "    out->%s = (%s)u%u;\n", s->field, c_field_type(s->ctype), k);
        }
        return;
    }
    char sc[48];
    c_float(sc, sizeof sc, s->scale);
    char off[56] = "";
    if (s->offset != 0.0f) {
        char t[48];
        c_float(t, sizeof t, s->offset);
        (void)snprintf(off, sizeof off, " + %s", t);
    }
    fprintf(o, "    out->%s = (float)%c%u * %s%s;\n", s->field, s->is_signed ? 'r' : 'u', k, sc,
            off);
}

/* Bytes of a struct field of this type. */
static unsigned c_type_size(proto_ctype_t t)
{
    switch (t) {
    case PROTO_CT_U8:
        return 1u;
    case PROTO_CT_U16:
        return 2u;
    case PROTO_CT_U32:
    case PROTO_CT_F32:
        break;
    }
    return 4u;
}

/* True when the signals' fields cover every byte of the message struct (no padding, no field
 * the table leaves out): the unpack then stores the fields alone, and nothing else of *out
 * is left as it was. */
static bool c_fields_cover(const proto_msg_desc_t *d)
{
    uint64_t covered = 0u; /* one bit per byte */
    if (d->struct_size == 0u || d->struct_size > 64u) {
        return false; /* none is that large; the copy through the stack then stays */
    }
    for (uint8_t k = 0; k < d->signal_count; k++) {
        const proto_signal_desc_t *s = &d->signals[k];
        for (unsigned b = 0; b < c_type_size(s->ctype); b++) {
            unsigned at = (unsigned)s->field_offset + b;
            if (at < d->struct_size) {
                covered |= (uint64_t)1u << at;
            }
        }
    }
    uint64_t all = d->struct_size == 64u ? ~(uint64_t)0u : ((uint64_t)1u << d->struct_size) - 1u;
    return covered == all;
}

static void c_fc_name(char *buf, size_t size, const proto_msg_desc_t *d)
{
    (void)snprintf(buf, size, "PROTO_FC_%s", d->name);
}

static void c_pack(FILE *o, const proto_msg_desc_t *d)
{
    char lower[48], fc[64];
    c_lower(lower, sizeof lower, d->name);
    c_fc_name(fc, sizeof fc, d);
    bool has_node = d->nodes != PROTO_NODES_BROADCAST;
    fprintf(o, "\nproto_status_t proto_pack_%s(%sconst %s *m, proto_frame_t *out)\n{\n", lower,
            has_node ? "uint8_t node, " : "", d->c_type);
    fputs("    if (m == NULL || out == NULL) {\n        return PROTO_E_NULL;\n    }\n", o);
    if (d->nodes == PROTO_NODES_ANY) {
        fputs("    if (node > PROTO_NODE_MAX) {\n        return PROTO_E_NODE;\n    }\n", o);
    } else if (d->nodes == PROTO_NODES_LEG) {
        fputs("    if (node == 0u || node > PROTO_NODE_MAX) {\n        return PROTO_E_NODE;\n"
              "    }\n",
              o);
    }
    bool uses_hi = false;
    for (uint8_t k = 0; k < d->signal_count; k++) {
        const proto_signal_desc_t *s = &d->signals[k];
        uses_hi = uses_hi || (unsigned)s->start_bit + s->bit_len > 32u;
    }
    fputs("    uint32_t lo = 0u;\n", o);
    if (uses_hi) {
        fputs("    uint32_t hi = 0u;\n", o);
    }
    for (unsigned k = 0; k < d->signal_count;) {
        unsigned run = c_mask_run(d, k);
        if (run >= 2u) {
            c_pack_mask_run(o, d, k, run);
            k += run;
        } else {
            c_pack_signal(o, &d->signals[k], k);
            k++;
        }
    }
    if (has_node) {
        fprintf(o, "    out->id = PROTO_ID(%s, node);\n", fc);
    } else {
        fprintf(o, "    out->id = PROTO_ID(%s, PROTO_NODE_BROADCAST);\n", fc);
    }
    fprintf(o, "    out->len = %uu;\n    out->flags = 0u;\n", (unsigned)d->dlc);
    for (unsigned b = 0; b < 8u; b++) {
        const char *w = b < 4u ? "lo" : "hi";
        unsigned sh = 8u * (b % 4u);
        if (b >= d->dlc) {
            fprintf(o, "    out->data[%u] = 0u;\n", b);
        } else if (sh == 0u) {
            fprintf(o, "    out->data[%u] = (uint8_t)%s;\n", b, w);
        } else {
            fprintf(o, "    out->data[%u] = (uint8_t)(%s >> %uu);\n", b, w, sh);
        }
    }
    fputs("    return PROTO_OK;\n}\n", o);
}

static void c_unpack(FILE *o, const proto_msg_desc_t *d)
{
    char lower[48], fc[64];
    c_lower(lower, sizeof lower, d->name);
    c_fc_name(fc, sizeof fc, d);
    fprintf(o, "\nproto_status_t proto_unpack_%s(const proto_frame_t *f, %s *out)\n{\n", lower,
            d->c_type);
    fputs("    if (f == NULL || out == NULL) {\n        return PROTO_E_NULL;\n    }\n", o);
    fprintf(o,
            "    if ((f->id >> PROTO_NODE_BITS) != (uint32_t)%s) {\n"
            "        return PROTO_E_WRONG_ID;\n    }\n",
            fc);
    fputs("    if (f->flags != 0u) {\n        return PROTO_E_FLAGS;\n    }\n", o);
    if (d->nodes == PROTO_NODES_LEG) {
        fputs("    if ((f->id & PROTO_NODE_MASK) == 0u) {\n        return PROTO_E_NODE;\n    }\n",
              o);
    } else if (d->nodes == PROTO_NODES_BROADCAST) {
        fputs("    if ((f->id & PROTO_NODE_MASK) != 0u) {\n        return PROTO_E_NODE;\n    }\n",
              o);
    }
    fprintf(o, "    if (f->len != %uu) {\n        return PROTO_E_LENGTH;\n    }\n",
            (unsigned)d->dlc);
    uint32_t used[2] = {0u, 0u};
    for (uint8_t k = 0; k < d->signal_count; k++) {
        const proto_signal_desc_t *s = &d->signals[k];
        for (unsigned b = s->start_bit; b < (unsigned)s->start_bit + s->bit_len; b++) {
            used[b / 32u] |= 1u << (b % 32u);
        }
    }
    for (unsigned b = 0; b < d->dlc; b++) {
        const char *w = b < 4u ? "lo" : "hi";
        unsigned sh = 8u * (b % 4u);
        if (sh == 0u) {
            fprintf(o, "    uint32_t %s = f->data[%u];\n", w, b);
        } else {
            fprintf(o, "    %s |= (uint32_t)f->data[%u] << %uu;\n", w, b, sh);
        }
    }
    const uint32_t loaded[2] = {d->dlc >= 4u ? 0xFFFFFFFFu : c_mask(8u * d->dlc),
                                d->dlc >= 8u  ? 0xFFFFFFFFu
                                : d->dlc > 4u ? c_mask(8u * (d->dlc - 4u))
                                              : 0u};
    const uint32_t reserved[2] = {loaded[0] & ~used[0], loaded[1] & ~used[1]};
    if (reserved[0] != 0u || reserved[1] != 0u) {
        fputs("    if (", o);
        if (reserved[0] != 0u) {
            fprintf(o, "(lo & 0x%08Xu) != 0u", (unsigned)reserved[0]);
        }
        if (reserved[1] != 0u) {
            fprintf(o, "%s(hi & 0x%08Xu) != 0u", reserved[0] != 0u ? " || " : "",
                    (unsigned)reserved[1]);
        }
        fputs(") {\n        return PROTO_E_RESERVED;\n    }\n", o);
    }
    for (uint8_t k = 0; k < d->signal_count; k++) {
        c_unpack_signal(o, &d->signals[k], k, d->dlc);
    }
    /* Every check is above: *out is written only for a frame that unpacks. Its bytes come out
     * as the table engine's (padding zeroed), without a copy through the stack where the
     * fields cover the struct (its size checked where the code is compiled). */
    if (c_fields_cover(d)) {
        fprintf(o, "    _Static_assert(sizeof(%s) == %uu, \"no padding\");\n", d->c_type,
                (unsigned)d->struct_size);
    } else {
        fputs("    memset(out, 0, sizeof *out);\n", o);
    }
    for (uint8_t k = 0; k < d->signal_count; k++) {
        c_unpack_store(o, &d->signals[k], k);
    }
    fputs("    return PROTO_OK;\n}\n", o);
}

static int write_c(FILE *o)
{
    for (size_t i = 0; i < proto_msg_count(); i++) {
        const proto_msg_desc_t *d = proto_msg_at(i);
        for (uint8_t k = 0; k < d->signal_count; k++) {
            if (!c_supported(d, &d->signals[k])) {
                fprintf(stderr, "protogen: %s.%s: a shape the C generator does not write\n",
                        d->name, d->signals[k].name);
                return 2;
            }
        }
    }
    fputs(
        "/* Generated by protogen from proto/proto_table.c: do not edit. Refresh with\n"
        " * `cmake --build build/host -t proto_update`; test_proto_gen_c checks it is current.\n"
        " *\n"
        " * The proto_pack_<msg> and proto_unpack_<msg> of legproto.h as straight-line code: the\n"
        " * table engine's rules and results (test_proto_gen), with every shift, mask and limit a\n"
        " * constant. */\n"
        "#include <math.h> /* isfinite, fabsf: no libm call (a macro, an instruction) */\n"
        "#include <string.h>\n\n"
        "#include \"legproto.h\"\n",
        o);
    for (size_t i = 0; i < proto_msg_count(); i++) {
        const proto_msg_desc_t *d = proto_msg_at(i);
        fprintf(o, "\n/* ---- %s: id 0x%03X + node, %u byte%s ---- */\n", d->name,
                (unsigned)PROTO_ID(d->fc, 0), (unsigned)d->dlc, d->dlc == 1u ? "" : "s");
        c_pack(o, d);
        c_unpack(o, d);
    }
    static const char *const rules[] = {"PROTO_NODES_BROADCAST", "PROTO_NODES_ANY",
                                        "PROTO_NODES_LEG"};
    fputs("\n/* ---- the node-id rule of every function code ---- */\n\n"
          "proto_node_rule_t proto_nodes_of(uint8_t fc)\n{\n    switch (fc) {\n",
          o);
    for (size_t i = 0; i < proto_msg_count(); i++) {
        const proto_msg_desc_t *d = proto_msg_at(i);
        char fc[64];
        c_fc_name(fc, sizeof fc, d);
        const proto_msg_desc_t *next = proto_msg_at(i + 1u);
        fprintf(o, "    case %s:\n", fc);
        if (next == NULL || next->nodes != d->nodes) { /* a run of equal rules: one return */
            fprintf(o, "        return %s;\n", rules[d->nodes]);
        }
    }
    fputs("    default:\n        return PROTO_NODES_ANY; /* no message */\n    }\n}\n", o);
    return 0;
}

#define MAX_README (256u * 1024u)

typedef void (*section_fn)(FILE *o);

static const struct {
    const char *tag;
    section_fn fn;
} sections[] = {{"messages", write_doc}, {"busload", write_busload}};

/* Renders a section into buf; returns its length or 0 when it does not fit. */
static size_t render(section_fn fn, char *buf, size_t size)
{
    FILE *t = tmpfile();
    if (t == NULL) {
        return 0;
    }
    fn(t);
    long n = ftell(t);
    rewind(t);
    size_t got = 0;
    if (n > 0 && (size_t)n < size) {
        got = fread(buf, 1, (size_t)n, t);
    }
    (void)fclose(t);
    return got;
}

static int readme(const char *path, bool update)
{
    static char text[MAX_README], out[MAX_README + 65536u], sec[65536u];
    FILE *f = fopen(path, "rb");
    if (f == NULL) {
        fprintf(stderr, "protogen: cannot open %s\n", path);
        return 2;
    }
    size_t n = fread(text, 1, sizeof text - 1u, f);
    (void)fclose(f);
    text[n] = '\0';
    size_t on = 0;
    const char *p = text;
    for (size_t s = 0; s < sizeof sections / sizeof sections[0]; s++) {
        char open[64], close[64];
        (void)snprintf(open, sizeof open, "<!-- generated:%s -->\n", sections[s].tag);
        (void)snprintf(close, sizeof close, "<!-- end:%s -->\n", sections[s].tag);
        const char *a = strstr(p, open);
        const char *b = a != NULL ? strstr(a, close) : NULL;
        if (a == NULL || b == NULL) {
            fprintf(stderr, "%s: missing the markers %s", path, open);
            return 2;
        }
        a += strlen(open);
        size_t len = render(sections[s].fn, sec, sizeof sec);
        if (len == 0u) {
            fprintf(stderr, "protogen: section %s too large\n", sections[s].tag);
            return 2;
        }
        size_t head = (size_t)(a - p);
        memcpy(out + on, p, head);
        on += head;
        memcpy(out + on, sec, len);
        on += len;
        if ((size_t)(b - a) != len || memcmp(a, sec, len) != 0) {
            if (!update) {
                fprintf(stderr,
                        "%s: the %s section differs from the message table; rebuild the "
                        "target proto_readme to refresh it\n",
                        path, sections[s].tag);
                return 1;
            }
        }
        p = b;
    }
    size_t tail = strlen(p);
    memcpy(out + on, p, tail + 1u); /* with its NUL */
    on += tail;
    if (update) {
        f = fopen(path, "wb");
        if (f == NULL || fwrite(out, 1, on, f) != on) {
            fprintf(stderr, "protogen: cannot write %s\n", path);
            if (f != NULL) {
                (void)fclose(f);
            }
            return 2;
        }
        (void)fclose(f);
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc >= 2 && strcmp(argv[1], "dbc") == 0 && argc <= 3) {
        unsigned long legs = 8;
        if (argc == 3) {
            char *end = NULL;
            legs = strtoul(argv[2], &end, 10);
            if (end == argv[2] || *end != '\0' || legs < 1u || legs > PROTO_NODE_MAX) {
                fprintf(stderr, "protogen: legs must be 1..127\n");
                return 2;
            }
        }
        write_dbc(stdout, (unsigned)legs);
        return 0;
    }
    if (argc == 2 && strcmp(argv[1], "doc") == 0) {
        write_doc(stdout);
        return 0;
    }
    if (argc == 2 && strcmp(argv[1], "busload") == 0) {
        write_busload(stdout);
        return 0;
    }
    if (argc == 2 && strcmp(argv[1], "c") == 0) {
        return write_c(stdout);
    }
    if ((argc == 3 || argc == 4) && strcmp(argv[1], "readme") == 0) {
        bool update = argc == 4 && strcmp(argv[3], "--update") == 0;
        if (argc == 4 && !update) {
            fprintf(stderr, "protogen: unknown option %s\n", argv[3]);
            return 2;
        }
        return readme(argv[2], update);
    }
    fprintf(stderr, "usage: protogen dbc [legs] | doc | busload | c | readme FILE [--update]\n");
    return 2;
}
