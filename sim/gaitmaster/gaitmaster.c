/* gaitmaster: the body controller's broadcasts on a SocketCAN bus. It integrates the gait
 * phase and sends GAIT_CLOCK (phase, rate, gait, sequence, mode) and MOTION (vx, vy, yaw
 * rate, body height, step height) at their rates, runs a script of timed commands, and can
 * choose the gait from the speed by the Froude number Fr = v^2 / (g h). */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/signalfd.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include "gait.h"
#include "hal_linux.h"
#include "legproto.h"

#ifndef LEG_VERSION
#define LEG_VERSION "0.0.0"
#endif

enum { EXIT_OK = 0, EXIT_RUNTIME = 1, EXIT_USAGE = 2 };

#define GRAVITY   9.81
#define AUTO_GAIT 255
#define MAX_CMDS  4096

typedef enum {
    C_GAIT,
    C_PERIOD,
    C_SPEED,
    C_TURN,
    C_HEIGHT,
    C_STEP_HEIGHT,
    C_RATE,
    C_HOLD,
    C_RUN,
    C_SILENCE,
    C_RESUME,
    C_PHASE,
    C_NODE_CMD,
    C_ESTOP,
    C_QUIT
} cmd_kind_t;

typedef struct {
    double t;
    cmd_kind_t kind;
    double a, b;
    int gait; /* C_GAIT: id or AUTO_GAIT */
    uint8_t node;
    uint8_t command; /* C_NODE_CMD */
    unsigned line;
} cmd_t;

static struct {
    /* what is broadcast */
    int gait_setting; /* a gait id or AUTO_GAIT */
    uint8_t gait;
    double period;
    double phase;
    bool run;
    double vx, vy, yaw, height, step_height;
    double rate_hz, motion_hz;
    bool silent;
    uint16_t seq;
    /* auto gait */
    double leg_length;
    unsigned legs;
    bool verbose;
    cmd_t cmds[MAX_CMDS];
    unsigned ncmds;
    hal_linux_t port;
    unsigned long sent_clock, sent_motion, send_failures;
} g;

static const proto_value_table_t *gait_table(void)
{
    const proto_msg_desc_t *d = proto_msg_by_fc(PROTO_FC_GAIT_CLOCK);
    for (uint8_t i = 0; d != NULL && i < d->signal_count; i++) {
        if (strcmp(d->signals[i].name, "gait") == 0) {
            return d->signals[i].values;
        }
    }
    return NULL;
}

/* Gait by name as in the protocol table ("walk", "rotary-gallop", "ROTARY_GALLOP") or number;
 * -1 when unknown. */
static int gait_by_name(const char *s)
{
    const proto_value_table_t *t = gait_table();
    char *end = NULL;
    long v = strtol(s, &end, 10);
    if (end != s && *end == '\0') {
        return (v >= 0 && v < (long)PROTO_GAIT_COUNT) ? (int)v : -1;
    }
    for (uint8_t i = 0; t != NULL && i < t->count; i++) {
        const char *n = t->entries[i].name;
        size_t k = 0;
        for (; n[k] != '\0' && s[k] != '\0'; k++) {
            char a = (char)((s[k] == '-') ? '_' : s[k]);
            if ((a | 0x20) != (n[k] | 0x20)) {
                break;
            }
        }
        if (n[k] == '\0' && s[k] == '\0') {
            return t->entries[i].value;
        }
    }
    return -1;
}

static const char *master_gait_name(int id)
{
    const char *n = proto_value_name(gait_table(), id);
    return n != NULL ? n : "?";
}

static void update_gait(double t)
{
    uint8_t want = g.gait;
    if (g.gait_setting == AUTO_GAIT) {
        /* The gait library's choice (Froude number, with hysteresis around the switch
         * points), so that the master and the simulator pick the same gait. */
        float fr = gait_froude((float)hypot(g.vx, g.vy), (float)g.leg_length);
        want = (uint8_t)gait_choose_by_froude((uint8_t)g.legs, fr, (gait_id_t)g.gait);
    } else {
        want = (uint8_t)g.gait_setting;
    }
    if (want != g.gait) {
        double v = hypot(g.vx, g.vy);
        fprintf(stderr, "gaitmaster: t=%.3f gait %s -> %s (speed %.3f m/s, Fr %.3f)\n", t,
                master_gait_name(g.gait), master_gait_name(want), v,
                v * v / (GRAVITY * g.leg_length));
        g.gait = want;
    }
}

static void send_frame(const proto_frame_t *f)
{
    if (hal_linux_ops.can_send(&g.port, f) != HAL_OK) {
        g.send_failures++;
    }
}

static void send_clock(void)
{
    proto_gait_clock_t m = {
        .phase = (float)g.phase,
        .phase_rate = g.run ? (float)(1.0 / g.period) : 0.0f,
        .seq = g.seq,
        .gait = g.gait,
        .mode = g.run ? PROTO_CLOCK_RUN : PROTO_CLOCK_HOLD,
    };
    proto_frame_t f;
    proto_status_t st = proto_pack_gait_clock(&m, &f);
    if (st != PROTO_OK) {
        fprintf(stderr, "gaitmaster: GAIT_CLOCK not packed: %s\n", proto_status_name(st));
        return;
    }
    send_frame(&f);
    g.seq++;
    g.sent_clock++;
}

static void send_motion(void)
{
    proto_motion_t m = {
        .vx = (float)g.vx,
        .vy = (float)g.vy,
        .yaw_rate = (float)g.yaw,
        .body_height = (float)g.height,
        .step_height = (float)g.step_height,
    };
    proto_frame_t f;
    proto_status_t st = proto_pack_motion(&m, &f);
    if (st != PROTO_OK) {
        fprintf(stderr, "gaitmaster: MOTION not packed: %s\n", proto_status_name(st));
        return;
    }
    send_frame(&f);
    g.sent_motion++;
}

static void send_node_cmd(uint8_t node, uint8_t command)
{
    proto_node_cmd_t m = {.command = command};
    proto_frame_t f;
    if (proto_pack_node_cmd(node, &m, &f) == PROTO_OK) {
        send_frame(&f);
    }
}

static void send_estop(void)
{
    proto_estop_t m = {.reason = PROTO_ESTOP_MASTER};
    proto_frame_t f;
    if (proto_pack_estop(0, &m, &f) == PROTO_OK) {
        send_frame(&f);
    }
}

static bool num(const char *s, double lo, double hi, double *out)
{
    char *end = NULL;
    errno = 0;
    double v = strtod(s, &end);
    if (errno != 0 || end == s || *end != '\0' || !isfinite(v) || v < lo || v > hi) {
        return false;
    }
    *out = v;
    return true;
}

static bool node_arg(const char *s, uint8_t *node)
{
    double v = 0;
    if (s == NULL || strcmp(s, "all") == 0) {
        *node = 0;
        return true;
    }
    if (!num(s, 1, 127, &v) || v != floor(v)) {
        return false;
    }
    *node = (uint8_t)v;
    return true;
}

/* Parses one script line into c; false with a reason in why. */
static bool parse_cmd(char *line, cmd_t *c, const char **why)
{
    char *tok[4] = {NULL, NULL, NULL, NULL};
    unsigned n = 0;
    char *save = NULL;
    for (char *p = strtok_r(line, " \t", &save); p != NULL; p = strtok_r(NULL, " \t", &save)) {
        if (n == 4) {
            *why = "too many words";
            return false;
        }
        tok[n++] = p;
    }
    if (n < 2) {
        *why = "expected '<time s> <command> [arguments]'";
        return false;
    }
    if (!num(tok[0], 0, 1e6, &c->t)) {
        *why = "time must be a number of seconds >= 0";
        return false;
    }
    const char *k = tok[1];
    const char *a1 = tok[2];
    unsigned want = 0; /* arguments the command takes */
    c->a = c->b = 0;
    if (strcmp(k, "gait") == 0) {
        c->kind = C_GAIT;
        want = 1;
        if (a1 != NULL) {
            c->gait = strcmp(a1, "auto") == 0 ? AUTO_GAIT : gait_by_name(a1);
            if (c->gait < 0) {
                *why = "unknown gait (names as in the protocol table, a number, or auto)";
                return false;
            }
        }
    } else if (strcmp(k, "period") == 0) {
        c->kind = C_PERIOD;
        want = 1;
        if (a1 != NULL && !num(a1, 0.05, 60, &c->a)) {
            *why = "period must be 0.05..60 s";
            return false;
        }
    } else if (strcmp(k, "speed") == 0) {
        c->kind = C_SPEED;
        if (a1 == NULL || !num(a1, -10, 10, &c->a) ||
            (tok[3] != NULL && !num(tok[3], -10, 10, &c->b))) {
            *why = "speed takes vx [vy] in m/s, -10..10";
            return false;
        }
        want = tok[3] != NULL ? 2 : 1;
    } else if (strcmp(k, "turn") == 0) {
        c->kind = C_TURN;
        want = 1;
        if (a1 != NULL && !num(a1, -10, 10, &c->a)) {
            *why = "turn rate must be -10..10 rad/s";
            return false;
        }
    } else if (strcmp(k, "height") == 0 || strcmp(k, "step-height") == 0) {
        c->kind = strcmp(k, "height") == 0 ? C_HEIGHT : C_STEP_HEIGHT;
        want = 1;
        if (a1 != NULL && !num(a1, 0, c->kind == C_HEIGHT ? 1.275 : 0.51, &c->a)) {
            *why = "height out of range (body 0..1.275 m, step 0..0.51 m)";
            return false;
        }
    } else if (strcmp(k, "rate") == 0) {
        c->kind = C_RATE;
        want = 1;
        if (a1 != NULL && !num(a1, 1, 1000, &c->a)) {
            *why = "rate must be 1..1000 Hz";
            return false;
        }
    } else if (strcmp(k, "phase") == 0) {
        c->kind = C_PHASE;
        want = 1;
        if (a1 != NULL && !num(a1, 0, 0.999999, &c->a)) {
            *why = "phase must be in [0, 1)";
            return false;
        }
    } else if (strcmp(k, "hold") == 0 || strcmp(k, "run") == 0 || strcmp(k, "silence") == 0 ||
               strcmp(k, "resume") == 0 || strcmp(k, "estop") == 0 || strcmp(k, "quit") == 0) {
        c->kind = strcmp(k, "hold") == 0      ? C_HOLD
                  : strcmp(k, "run") == 0     ? C_RUN
                  : strcmp(k, "silence") == 0 ? C_SILENCE
                  : strcmp(k, "resume") == 0  ? C_RESUME
                  : strcmp(k, "estop") == 0   ? C_ESTOP
                                              : C_QUIT;
    } else if (strcmp(k, "start") == 0 || strcmp(k, "stop") == 0 || strcmp(k, "reset") == 0 ||
               strcmp(k, "clear-fault") == 0) {
        c->kind = C_NODE_CMD;
        c->command = strcmp(k, "start") == 0   ? PROTO_CMD_START
                     : strcmp(k, "stop") == 0  ? PROTO_CMD_STOP
                     : strcmp(k, "reset") == 0 ? PROTO_CMD_RESET
                                               : PROTO_CMD_CLEAR_FAULT;
        if (!node_arg(a1, &c->node)) {
            *why = "node must be 1..127 or 'all'";
            return false;
        }
        want = a1 != NULL ? 1 : 0;
    } else {
        *why = "unknown command (gait period speed turn height step-height rate phase hold run"
               " silence resume start stop reset clear-fault estop quit)";
        return false;
    }
    if (n - 2 != want) {
        *why = "wrong number of arguments";
        return false;
    }
    return true;
}

static bool load_script(const char *path)
{
    FILE *fp = strcmp(path, "-") == 0 ? stdin : fopen(path, "r");
    if (fp == NULL) {
        fprintf(stderr, "gaitmaster: %s: %s\n", path, strerror(errno));
        return false;
    }
    char line[512];
    unsigned no = 0;
    double last = 0;
    bool ok = true;
    while (fgets(line, sizeof line, fp) != NULL) {
        no++;
        size_t len = strlen(line);
        if (len == sizeof line - 1 && line[len - 1] != '\n') {
            fprintf(stderr, "%s:%u: line too long\n", path, no);
            ok = false;
            break;
        }
        char *hash = strchr(line, '#');
        if (hash != NULL) {
            *hash = '\0';
        }
        line[strcspn(line, "\r\n")] = '\0';
        if (strspn(line, " \t") == strlen(line)) {
            continue;
        }
        if (g.ncmds == MAX_CMDS) {
            fprintf(stderr, "%s:%u: more than %d commands\n", path, no, MAX_CMDS);
            ok = false;
            break;
        }
        cmd_t *c = &g.cmds[g.ncmds];
        const char *why = "";
        if (!parse_cmd(line, c, &why)) {
            fprintf(stderr, "%s:%u: %s\n", path, no, why);
            ok = false;
            break;
        }
        if (c->t < last) {
            fprintf(stderr, "%s:%u: time %.3f is before the previous command's %.3f\n", path, no,
                    c->t, last);
            ok = false;
            break;
        }
        last = c->t;
        c->line = no;
        g.ncmds++;
    }
    if (fp != stdin) {
        fclose(fp);
    }
    return ok;
}

/* Applies one command; false for quit. */
static bool apply(const cmd_t *c, double t)
{
    if (g.verbose) {
        fprintf(stderr, "gaitmaster: t=%.3f script line %u\n", t, c->line);
    }
    switch (c->kind) {
    case C_GAIT:
        g.gait_setting = c->gait;
        break;
    case C_PERIOD:
        g.period = c->a;
        break;
    case C_SPEED:
        g.vx = c->a;
        g.vy = c->b;
        break;
    case C_TURN:
        g.yaw = c->a;
        break;
    case C_HEIGHT:
        g.height = c->a;
        break;
    case C_STEP_HEIGHT:
        g.step_height = c->a;
        break;
    case C_RATE:
        g.rate_hz = c->a;
        break;
    case C_HOLD:
        g.run = false;
        break;
    case C_RUN:
        g.run = true;
        break;
    case C_SILENCE:
        g.silent = true;
        fprintf(stderr, "gaitmaster: t=%.3f silent (no broadcasts)\n", t);
        break;
    case C_RESUME:
        g.silent = false;
        fprintf(stderr, "gaitmaster: t=%.3f broadcasting again\n", t);
        break;
    case C_PHASE:
        g.phase = c->a;
        break;
    case C_NODE_CMD:
        send_node_cmd(c->node, c->command);
        break;
    case C_ESTOP:
        send_estop();
        break;
    case C_QUIT:
        return false;
    }
    update_gait(t);
    return true;
}

static void usage(FILE *out)
{
    fprintf(out,
            "usage: gaitmaster -i IFACE [options]\n"
            "Broadcasts the gait clock (GAIT_CLOCK) and the body motion (MOTION).\n"
            "\n"
            "  -i, --interface IFACE  CAN interface; required\n"
            "  -g, --gait NAME|ID|auto  gait (protocol names: walk, trot, rotary-gallop,\n"
            "                         tripod, ...; default walk); auto: chosen from the speed\n"
            "  -P, --period S         gait period in seconds (default 1.0)\n"
            "  -x, --speed VX         forward speed, m/s (default 0)\n"
            "  -y, --lateral VY       left speed, m/s (default 0)\n"
            "  -w, --turn RATE        yaw rate, rad/s (default 0)\n"
            "  -H, --height H         body height, m (default 0.25)\n"
            "  -S, --step-height H    foot lift, m (default 0.05)\n"
            "  -L, --leg-length H     leg length for the Froude number, m (default 0.3)\n"
            "  -c, --legs N           legs of the robot, for the auto gait (default 4)\n"
            "  -r, --rate HZ          GAIT_CLOCK rate (default from the protocol table)\n"
            "  -m, --motion-rate HZ   MOTION rate (default from the protocol table)\n"
            "  -s, --script FILE      timed commands, one per line: '<t s> <command> [args]'\n"
            "                         (gait period speed turn height step-height rate phase\n"
            "                         hold run silence resume start stop reset clear-fault\n"
            "                         estop quit); '#' starts a comment\n"
            "  -d, --duration S       stop after S seconds (default: run until a signal or quit)\n"
            "      --start            send NODE_CMD START to every leg at 0.2, 1, 2 and 3 s (the\n"
            "                         nodes need a fresh clock to start)\n"
            "  -v, --verbose          print each script command as it runs\n"
            "  -h, --help, -V, --version\n"
            "\n"
            "Auto gait (Froude number Fr = v^2/(g h), Alexander; the gait library's choice):\n"
            "4 legs walk -> trot at Fr 0.5 -> transverse gallop at 2.5, 6 legs wave -> tripod,\n"
            "8 legs wave -> quadrapod, 2 legs walk -> run at 0.5; 10 %% hysteresis.\n"
            "Exit codes: 0 done (duration, quit, SIGINT/SIGTERM); 1 bus error; 2 usage or\n"
            "            script error (file:line: reason).\n");
}

int main(int argc, char **argv)
{
    static const struct option lo[] = {
        {"interface", required_argument, NULL, 'i'},
        {"gait", required_argument, NULL, 'g'},
        {"period", required_argument, NULL, 'P'},
        {"speed", required_argument, NULL, 'x'},
        {"lateral", required_argument, NULL, 'y'},
        {"turn", required_argument, NULL, 'w'},
        {"height", required_argument, NULL, 'H'},
        {"step-height", required_argument, NULL, 'S'},
        {"leg-length", required_argument, NULL, 'L'},
        {"legs", required_argument, NULL, 'c'},
        {"rate", required_argument, NULL, 'r'},
        {"motion-rate", required_argument, NULL, 'm'},
        {"script", required_argument, NULL, 's'},
        {"duration", required_argument, NULL, 'd'},
        {"start", no_argument, NULL, 'T'},
        {"verbose", no_argument, NULL, 'v'},
        {"help", no_argument, NULL, 'h'},
        {"version", no_argument, NULL, 'V'},
        {NULL, 0, NULL, 0},
    };
    const char *ifname = NULL;
    const char *script = NULL;
    double duration = 0;
    double legs = 4;
    bool start = false;
    const proto_msg_desc_t *dc = proto_msg_by_fc(PROTO_FC_GAIT_CLOCK);
    const proto_msg_desc_t *dm = proto_msg_by_fc(PROTO_FC_MOTION);
    g.rate_hz = dc != NULL && dc->cycle_ms != 0 ? 1000.0 / dc->cycle_ms : 100.0;
    g.motion_hz = dm != NULL && dm->cycle_ms != 0 ? 1000.0 / dm->cycle_ms : 50.0;
    g.gait_setting = PROTO_GAIT_WALK;
    g.gait = PROTO_GAIT_WALK;
    g.period = 1.0;
    g.run = true;
    g.height = 0.25;
    g.step_height = 0.05;
    g.leg_length = 0.3;
    int c;
    while ((c = getopt_long(argc, argv, "i:g:P:x:y:w:H:S:L:c:r:m:s:d:vhV", lo, NULL)) != -1) {
        bool ok = true;
        switch (c) {
        case 'i':
            ifname = optarg;
            break;
        case 'g':
            g.gait_setting = strcmp(optarg, "auto") == 0 ? AUTO_GAIT : gait_by_name(optarg);
            ok = g.gait_setting >= 0;
            break;
        case 'P':
            ok = num(optarg, 0.05, 60, &g.period);
            break;
        case 'x':
            ok = num(optarg, -10, 10, &g.vx);
            break;
        case 'y':
            ok = num(optarg, -10, 10, &g.vy);
            break;
        case 'w':
            ok = num(optarg, -10, 10, &g.yaw);
            break;
        case 'H':
            ok = num(optarg, 0, 1.275, &g.height);
            break;
        case 'S':
            ok = num(optarg, 0, 0.51, &g.step_height);
            break;
        case 'L':
            ok = num(optarg, 0.01, 10, &g.leg_length);
            break;
        case 'c':
            ok = num(optarg, 2, 64, &legs) && legs == floor(legs);
            break;
        case 'r':
            ok = num(optarg, 1, 1000, &g.rate_hz);
            break;
        case 'm':
            ok = num(optarg, 0.1, 1000, &g.motion_hz);
            break;
        case 's':
            script = optarg;
            break;
        case 'd':
            ok = num(optarg, 0.001, 1e6, &duration);
            break;
        case 'T':
            start = true;
            break;
        case 'v':
            g.verbose = true;
            break;
        case 'h':
            usage(stdout);
            return EXIT_OK;
        case 'V':
            printf("gaitmaster %s\n", LEG_VERSION);
            return EXIT_OK;
        default:
            usage(stderr);
            return EXIT_USAGE;
        }
        if (!ok) {
            fprintf(stderr, "gaitmaster: bad value '%s' for -%c (see --help)\n", optarg, c);
            return EXIT_USAGE;
        }
    }
    if (optind < argc || ifname == NULL) {
        fprintf(stderr, "gaitmaster: %s (see --help)\n",
                ifname == NULL ? "--interface is required" : "unexpected argument");
        return EXIT_USAGE;
    }
    g.legs = (unsigned)legs;
    if (script != NULL && !load_script(script)) {
        return EXIT_USAGE;
    }
    char err[256] = "";
    if (hal_linux_open(&g.port, ifname, NULL, err, sizeof err) != HAL_OK) {
        fprintf(stderr, "gaitmaster: %s\n", err);
        return EXIT_RUNTIME;
    }

    sigset_t sigs;
    sigemptyset(&sigs);
    sigaddset(&sigs, SIGINT);
    sigaddset(&sigs, SIGTERM);
    sigprocmask(SIG_BLOCK, &sigs, NULL);
    int sfd = signalfd(-1, &sigs, SFD_CLOEXEC | SFD_NONBLOCK);
    int tfd = timerfd_create(CLOCK_MONOTONIC, TFD_CLOEXEC);
    /* A 1 ms base tick; broadcasts are due by their own rates on the absolute clock. */
    struct itimerspec its = {{0, 1000000L}, {0, 1000000L}};
    if (sfd < 0 || tfd < 0 || timerfd_settime(tfd, 0, &its, NULL) != 0) {
        fprintf(stderr, "gaitmaster: timer: %s\n", strerror(errno));
        return EXIT_RUNTIME;
    }
    update_gait(0);
    uint64_t t0 = hal_linux_now_us();
    uint64_t last = t0;
    double next_clock = 0;
    double next_motion = 0;
    unsigned ci = 0;
    unsigned starts_sent = 0;
    for (;;) {
        struct pollfd pfd[2] = {{.fd = tfd, .events = POLLIN}, {.fd = sfd, .events = POLLIN}};
        if (poll(pfd, 2, -1) < 0) {
            if (errno == EINTR) {
                continue;
            }
            break;
        }
        if ((pfd[1].revents & POLLIN) != 0) {
            break;
        }
        uint64_t exp;
        if (read(tfd, &exp, sizeof exp) != (ssize_t)sizeof exp) {
            continue;
        }
        uint64_t now = hal_linux_now_us();
        double t = (double)(now - t0) / 1e6;
        if (g.run) {
            g.phase += (double)(now - last) / 1e6 / g.period;
            g.phase -= floor(g.phase);
        }
        last = now;
        bool quit = false;
        while (ci < g.ncmds && g.cmds[ci].t <= t) {
            if (!apply(&g.cmds[ci++], t)) {
                quit = true;
                break;
            }
        }
        if (quit || (duration > 0 && t >= duration)) {
            break;
        }
        update_gait(t);
        /* The nodes accept START only in PREOP with a fresh gait clock: send it once the
         * clock has run a little, then again at 1, 2 and 3 s for a node that was busy
         * (booting, or a receive ring overflowed on a loaded machine). A node already
         * running ignores it (counted as a wrong-state command). */
        static const double start_at[] = {0.2, 1.0, 2.0, 3.0};
        if (start && starts_sent < 4u && t >= start_at[starts_sent]) {
            send_node_cmd(0, PROTO_CMD_START);
            starts_sent++;
        }
        if (t >= next_clock) {
            if (!g.silent) {
                send_clock();
            }
            next_clock += 1.0 / g.rate_hz;
            if (next_clock < t) {
                next_clock = t + 1.0 / g.rate_hz;
            }
        }
        if (t >= next_motion) {
            if (!g.silent) {
                send_motion();
            }
            next_motion += 1.0 / g.motion_hz;
            if (next_motion < t) {
                next_motion = t + 1.0 / g.motion_hz;
            }
        }
    }
    fprintf(stderr, "gaitmaster: sent %lu GAIT_CLOCK, %lu MOTION, %lu send failures\n",
            g.sent_clock, g.sent_motion, g.send_failures);
    hal_linux_close(&g.port);
    return EXIT_OK;
}
