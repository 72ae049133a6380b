/* vcancheck: checks a candump -L log of a vcan test run against what the nodes must do,
 * and prints figures. Every check prints one line per node and exits 1 when any fails.
 *
 *   vcancheck walking LOG NODES [--from-marker ID --within S]
 *       every node reports WALKING (in the S seconds after the first frame with id ID)
 *   vcancheck stages LOG NODES [--legs N] [--tol C] [--shift K]
 *       each node's LEG_STATE stage follows its gait: lift-off (SUPPORT -> TRANSFER) happens
 *       at the gait phase of its trigger, touch-down at trigger + 1 - duty, within C cycles
 *       (--shift K checks against leg index + K instead: the scripts use it to show that
 *       the check fails on the wrong leg)
 *   vcancheck ladder LOG NODES --stale-ms A --safe-ms B [--slack-ms S]
 *       after the master's last GAIT_CLOCK before its first silence, every node flags the
 *       stale clock by A and reports SAFE by B (+- S), never WALKING in between
 *   vcancheck resumed LOG NODES --within S  after the silence, every node walks again in S s
 *   vcancheck latency LOG NODES [--where TEXT]
 *       GAIT_CLOCK on the bus -> the node's next LEG_STATE on the bus, p50 / p99
 *   vcancheck alive LOG NODES --after T      every node still sends HEARTBEAT after T s
 *   vcancheck gaits LOG NODES [--expect a,b,c] the broadcast gait changes (ids), compared
 * NODES is a comma-separated list of node ids; leg index = node id - 1. Times are seconds
 * from the first frame of the log. Exit codes: 0 pass, 1 a check failed, 2 usage or log error. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gait.h"
#include "legproto.h"
#include "proto_log_io.h"

typedef struct {
    double t;
    proto_frame_t f;
    proto_msg_t m;
    bool ok; /* decoded */
} rec_t;

static rec_t *recs;
static size_t nrecs;
static unsigned nodes[64];
static unsigned nnodes;

/* Reads the whole log with the protocol's candump reader; a bad line stops with its
 * file:line:column and reason. */
static int load(const char *path)
{
    FILE *fp = fopen(path, "r");
    if (fp == NULL) {
        fprintf(stderr, "vcancheck: %s: %s\n", path, strerror(errno));
        return -1;
    }
    static proto_log_reader_t rd; /* 64 KiB block: not on the stack */
    proto_log_reader_init(&rd, fp, path, PROTO_LOG_STOP);
    size_t cap = 0;
    double t0 = -1;
    proto_log_frame_t lf;
    int r;
    while ((r = proto_log_read(&rd, &lf)) == 1) {
        rec_t rec;
        memset(&rec, 0, sizeof rec);
        if (!proto_log_to_frame(&lf, &rec.f)) {
            continue; /* CAN FD: never a protocol frame */
        }
        double t = (double)lf.ts_sec + (double)lf.ts_nsec / 1e9;
        if (t0 < 0) {
            t0 = t;
        }
        rec.t = t - t0;
        /* Extended, remote and error frames are foreign traffic here (decode refuses them). */
        rec.ok = proto_decode(&rec.f, &rec.m) == PROTO_OK;
        if (nrecs == cap) {
            cap = cap != 0 ? cap * 2 : 4096;
            rec_t *n = realloc(recs, cap * sizeof *recs);
            if (n == NULL) {
                fclose(fp);
                return -1;
            }
            recs = n;
        }
        recs[nrecs++] = rec;
    }
    fclose(fp);
    if (r < 0) {
        fprintf(stderr, "vcancheck: %s\n", rd.err_text);
        return -1;
    }
    return 0;
}

static bool parse_nodes(const char *s)
{
    char buf[256];
    snprintf(buf, sizeof buf, "%s", s);
    char *save = NULL;
    for (char *p = strtok_r(buf, ",", &save); p != NULL; p = strtok_r(NULL, ",", &save)) {
        unsigned long v = strtoul(p, NULL, 10);
        if (v < 1 || v > 127 || nnodes == 64) {
            return false;
        }
        nodes[nnodes++] = (unsigned)v;
    }
    return nnodes > 0;
}

static bool is(const rec_t *r, proto_fc_t fc, unsigned node)
{
    return r->ok && r->m.fc == fc && r->m.node == node;
}

static const char *state_name(unsigned s)
{
    static const char *const n[] = {"INIT", "PREOP", "STANDING", "WALKING",
                                    "SAFE", "FAULT", "ESTOP"};
    return s < 7 ? n[s] : "?";
}

/* The master's clock at time t, extrapolated from the last GAIT_CLOCK at or before it. */
static bool clock_at(double t, double *phase, unsigned *gait, double *since_change)
{
    const rec_t *last = NULL;
    double change = 0;
    unsigned g = 0xFFFF;
    for (size_t i = 0; i < nrecs && recs[i].t <= t; i++) {
        if (recs[i].ok && recs[i].m.fc == PROTO_FC_GAIT_CLOCK) {
            if (recs[i].m.u.gait_clock.gait != g) {
                g = recs[i].m.u.gait_clock.gait;
                change = recs[i].t;
            }
            last = &recs[i];
        }
    }
    if (last == NULL || t - last->t > 0.1) {
        return false;
    }
    double p = last->m.u.gait_clock.phase + last->m.u.gait_clock.phase_rate * (t - last->t);
    *phase = p - floor(p);
    *gait = g;
    *since_change = t - change;
    return true;
}

static double cyc_dist(double a, double b)
{
    double d = fabs(a - b);
    d -= floor(d);
    return d > 0.5 ? 1.0 - d : d;
}

/* Is x within the cyclic interval [lo - tol, hi + tol] (lo -> hi forward, less than a cycle)? */
static bool in_cyc(double x, double lo, double hi, double tol)
{
    double span = hi - lo;
    span -= floor(span);
    double off = x - (lo - tol);
    off -= floor(off);
    return off <= span + 2 * tol;
}

/* Time of the first frame with this 11-bit id (a marker a script sent), or -1. */
static double marker_time(unsigned id)
{
    for (size_t i = 0; i < nrecs; i++) {
        if (recs[i].f.id == id) {
            return recs[i].t;
        }
    }
    return -1;
}

static int check_walking(double from, double until)
{
    int bad = 0;
    for (unsigned k = 0; k < nnodes; k++) {
        double first = -1;
        unsigned n = 0;
        for (size_t i = 0; i < nrecs; i++) {
            if (recs[i].t < from || recs[i].t > until) {
                continue;
            }
            if (is(&recs[i], PROTO_FC_LEG_STATE, nodes[k]) &&
                recs[i].m.u.leg_state.state == PROTO_STATE_WALKING) {
                if (first < 0) {
                    first = recs[i].t;
                }
                n++;
            }
        }
        if (first < 0) {
            printf("FAIL node %u never reported WALKING between t=%.3f and %.3f s\n", nodes[k],
                   from, until);
            bad = 1;
        } else {
            printf("ok   node %u WALKING from t=%.3f s (%u LEG_STATE frames walking)\n", nodes[k],
                   first, n);
        }
    }
    return bad;
}

static int check_stages(unsigned legs, double tol, unsigned shift)
{
    int bad = 0;
    for (unsigned k = 0; k < nnodes; k++) {
        unsigned leg = (nodes[k] - 1u + shift) % legs;
        const rec_t *prev = NULL;
        unsigned lift = 0, touch = 0, wrong = 0;
        double worst = 0;
        for (size_t i = 0; i < nrecs; i++) {
            const rec_t *r = &recs[i];
            if (!is(r, PROTO_FC_LEG_STATE, nodes[k])) {
                continue;
            }
            const proto_leg_state_t *ls = &r->m.u.leg_state;
            if (prev != NULL && ls->state == PROTO_STATE_WALKING &&
                prev->m.u.leg_state.state == PROTO_STATE_WALKING &&
                ls->stage != prev->m.u.leg_state.stage &&
                (ls->flags & PROTO_LEGF_TRANSITION) == 0u && r->t - prev->t < 0.1) {
                double p0, p1, s0, s1;
                unsigned g0, g1;
                gait_t gt;
                if (clock_at(prev->t, &p0, &g0, &s0) && clock_at(r->t, &p1, &g1, &s1) && g0 == g1 &&
                    s0 > 3.0 && gait_lookup((gait_id_t)g1, (uint8_t)legs, 1, &gt) == GAIT_OK) {
                    gait_leg_t gl = gait_leg(&gt, (uint8_t)leg);
                    bool to_transfer = ls->stage == PROTO_STAGE_TRANSFER;
                    double expect = to_transfer ? gl.trigger : gl.trigger + 1.0 - gl.duty;
                    expect -= floor(expect);
                    double d = fmin(cyc_dist(expect, p0), cyc_dist(expect, p1));
                    if (in_cyc(expect, p0, p1, 0.0)) {
                        d = 0;
                    }
                    worst = fmax(worst, d);
                    if (!in_cyc(expect, p0, p1, tol)) {
                        if (wrong < 3) {
                            printf("     node %u t=%.3f %s at phase %.3f..%.3f, expected %.3f\n",
                                   nodes[k], r->t, to_transfer ? "lift-off" : "touch-down", p0, p1,
                                   expect);
                        }
                        wrong++;
                    }
                    if (to_transfer) {
                        lift++;
                    } else {
                        touch++;
                    }
                }
            }
            prev = r;
        }
        if (lift < 2 || touch < 2 || wrong != 0) {
            printf("FAIL node %u (leg %u): %u lift-offs, %u touch-downs, %u off their phase "
                   "(tolerance %.3f cycle, worst %.3f)\n",
                   nodes[k], leg, lift, touch, wrong, tol, worst);
            bad = 1;
        } else {
            printf("ok   node %u (leg %u): %u lift-offs, %u touch-downs at their gait phases "
                   "(worst %.3f cycle, tolerance %.3f)\n",
                   nodes[k], leg, lift, touch, worst, tol);
        }
    }
    return bad;
}

/* The last GAIT_CLOCK before the first gap longer than 0.5 s, and the first after it. */
static bool find_silence(double *last, double *resume)
{
    double prev = -1;
    for (size_t i = 0; i < nrecs; i++) {
        if (recs[i].ok && recs[i].m.fc == PROTO_FC_GAIT_CLOCK) {
            if (prev >= 0 && recs[i].t - prev > 0.5) {
                *last = prev;
                *resume = recs[i].t;
                return true;
            }
            prev = recs[i].t;
        }
    }
    if (prev >= 0) {
        *last = prev;
        *resume = -1;
        return true;
    }
    return false;
}

static int check_ladder(double stale_ms, double safe_ms, double slack_ms)
{
    double last, resume;
    if (!find_silence(&last, &resume)) {
        printf("FAIL no GAIT_CLOCK in the log\n");
        return 1;
    }
    printf("     last GAIT_CLOCK at t=%.3f s before the silence\n", last);
    int bad = 0;
    double end = resume > 0 ? resume : 1e9;
    for (unsigned k = 0; k < nnodes; k++) {
        double t_stale = -1, t_safe = -1;
        bool walked_after_safe = false;
        unsigned last_state = 0xFF;
        char seq[256] = "";
        for (size_t i = 0; i < nrecs && recs[i].t < end; i++) {
            const rec_t *r = &recs[i];
            if (r->t <= last || !is(r, PROTO_FC_LEG_STATE, nodes[k])) {
                continue;
            }
            const proto_leg_state_t *ls = &r->m.u.leg_state;
            if (ls->state != last_state) {
                size_t l = strlen(seq);
                snprintf(seq + l, sizeof seq - l, "%s%s@%.0fms", l ? " " : "",
                         state_name(ls->state), (r->t - last) * 1e3);
                last_state = ls->state;
            }
            if (t_stale < 0 &&
                ((ls->flags & PROTO_LEGF_CLOCK_STALE) != 0u || ls->state == PROTO_STATE_SAFE)) {
                t_stale = r->t - last;
            }
            if (t_safe < 0 && ls->state == PROTO_STATE_SAFE) {
                t_safe = r->t - last;
            }
            if (t_safe >= 0 && ls->state == PROTO_STATE_WALKING) {
                walked_after_safe = true;
            }
        }
        bool ok = t_stale >= 0 && t_safe >= 0 && !walked_after_safe &&
                  t_stale * 1e3 <= stale_ms + slack_ms && t_safe * 1e3 >= safe_ms - slack_ms &&
                  t_safe * 1e3 <= safe_ms + slack_ms && t_stale <= t_safe;
        printf("%s node %u: clock stale flagged after %.0f ms (limit %.0f), SAFE after %.0f ms "
               "(expected %.0f +- %.0f); states: %s\n",
               ok ? "ok  " : "FAIL", nodes[k], t_stale * 1e3, stale_ms, t_safe * 1e3, safe_ms,
               slack_ms, seq);
        bad |= !ok;
    }
    return bad;
}

static int check_resumed(double within)
{
    double last, resume;
    if (!find_silence(&last, &resume) || resume < 0) {
        printf("FAIL the gait clock never came back after a silence\n");
        return 1;
    }
    int bad = 0;
    for (unsigned k = 0; k < nnodes; k++) {
        double t = -1;
        for (size_t i = 0; i < nrecs; i++) {
            if (recs[i].t > resume && is(&recs[i], PROTO_FC_LEG_STATE, nodes[k]) &&
                recs[i].m.u.leg_state.state == PROTO_STATE_WALKING) {
                t = recs[i].t - resume;
                break;
            }
        }
        bool ok = t >= 0 && t <= within;
        printf("%s node %u walking again %.3f s after the clock resumed at t=%.3f (limit %.1f s)\n",
               ok ? "ok  " : "FAIL", nodes[k], t, resume, within);
        bad |= !ok;
    }
    return bad;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int check_latency(const char *where)
{
    size_t cap = nrecs + 1;
    double *d = malloc(cap * sizeof *d);
    size_t n = 0;
    if (d == NULL) {
        return 2;
    }
    for (unsigned k = 0; k < nnodes; k++) {
        double pending = -1;
        for (size_t i = 0; i < nrecs; i++) {
            const rec_t *r = &recs[i];
            if (r->ok && r->m.fc == PROTO_FC_GAIT_CLOCK) {
                if (pending < 0) {
                    pending = r->t;
                }
            } else if (pending >= 0 && is(r, PROTO_FC_LEG_STATE, nodes[k])) {
                if (n < cap) {
                    d[n++] = r->t - pending;
                }
                pending = -1;
            }
        }
    }
    if (n == 0) {
        printf("FAIL no GAIT_CLOCK -> LEG_STATE pairs\n");
        free(d);
        return 1;
    }
    qsort(d, n, sizeof *d, cmp_d);
    printf("latency GAIT_CLOCK on the bus -> next LEG_STATE on the bus (candump kernel stamps), "
           "%s: p50 %.0f us, p99 %.0f us, max %.0f us (%zu samples, %u nodes)\n",
           where, d[(n - 1) / 2] * 1e6, d[(n * 99) / 100 < n ? (n * 99) / 100 : n - 1] * 1e6,
           d[n - 1] * 1e6, n, nnodes);
    free(d);
    return 0;
}

static int check_alive(double after)
{
    int bad = 0;
    for (unsigned k = 0; k < nnodes; k++) {
        unsigned n = 0;
        for (size_t i = 0; i < nrecs; i++) {
            if (recs[i].t > after && is(&recs[i], PROTO_FC_HEARTBEAT, nodes[k])) {
                n++;
            }
        }
        printf("%s node %u: %u heartbeats after t=%.1f s\n", n > 0 ? "ok  " : "FAIL", nodes[k], n,
               after);
        bad |= n == 0;
    }
    return bad;
}

/* Prints the gait changes of the broadcast clock and compares them with want (comma list of
 * gait ids, "" = no comparison). */
static int check_gaits(const char *want)
{
    char seen[256] = "";
    int last = -1;
    for (size_t i = 0; i < nrecs; i++) {
        if (recs[i].ok && recs[i].m.fc == PROTO_FC_GAIT_CLOCK &&
            recs[i].m.u.gait_clock.gait != last) {
            last = recs[i].m.u.gait_clock.gait;
            size_t l = strlen(seen);
            snprintf(seen + l, sizeof seen - l, "%s%d", l ? "," : "", last);
            printf("     t=%.3f s gait %d (%s)\n", recs[i].t, last, gait_name((gait_id_t)last));
        }
    }
    if (want[0] != '\0' && strcmp(want, seen) != 0) {
        printf("FAIL gait sequence %s, expected %s\n", seen, want);
        return 1;
    }
    printf("ok   gait sequence %s\n", seen);
    return 0;
}

static double opt(int argc, char **argv, const char *name, double def)
{
    for (int i = 0; i + 1 < argc; i++) {
        if (strcmp(argv[i], name) == 0) {
            return strtod(argv[i + 1], NULL);
        }
    }
    return def;
}

static const char *opts(int argc, char **argv, const char *name, const char *def)
{
    for (int i = 0; i + 1 < argc; i++) {
        if (strcmp(argv[i], name) == 0) {
            return argv[i + 1];
        }
    }
    return def;
}

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: vcancheck walking|stages|ladder|resumed|latency|alive LOG NODES "
                        "[options] (see the source's header)\n");
        return 2;
    }
    if (!parse_nodes(argv[3])) {
        fprintf(stderr, "vcancheck: bad node list '%s'\n", argv[3]);
        return 2;
    }
    if (load(argv[2]) != 0) {
        return 2;
    }
    const char *c = argv[1];
    int rc;
    if (strcmp(c, "walking") == 0) {
        double from = 0;
        double until = 1e18;
        const char *m = opts(argc, argv, "--from-marker", NULL);
        if (m != NULL) {
            from = marker_time((unsigned)strtoul(m, NULL, 16));
            if (from < 0) {
                fprintf(stderr, "vcancheck: marker %s not in the log\n", m);
                free(recs);
                return 2;
            }
            until = from + opt(argc, argv, "--within", 5);
            printf("     marker %s at t=%.3f s: walking required within %.1f s\n", m, from,
                   until - from);
        }
        rc = check_walking(from, until);
    } else if (strcmp(c, "stages") == 0) {
        unsigned legs = (unsigned)opt(argc, argv, "--legs", 4);
        rc = check_stages(legs == 0 ? 4 : legs, opt(argc, argv, "--tol", 0.04),
                          (unsigned)opt(argc, argv, "--shift", 0));
    } else if (strcmp(c, "ladder") == 0) {
        rc = check_ladder(opt(argc, argv, "--stale-ms", 0), opt(argc, argv, "--safe-ms", 0),
                          opt(argc, argv, "--slack-ms", 100));
    } else if (strcmp(c, "resumed") == 0) {
        rc = check_resumed(opt(argc, argv, "--within", 5));
    } else if (strcmp(c, "latency") == 0) {
        rc = check_latency(opts(argc, argv, "--where", "host"));
    } else if (strcmp(c, "gaits") == 0) {
        rc = check_gaits(opts(argc, argv, "--expect", ""));
    } else if (strcmp(c, "alive") == 0) {
        rc = check_alive(opt(argc, argv, "--after", 0));
    } else {
        fprintf(stderr, "vcancheck: unknown check '%s'\n", c);
        rc = 2;
    }
    free(recs);
    return rc;
}
