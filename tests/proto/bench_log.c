/* Benchmark: candump parse throughput on generated 1,000,000-frame logs, this reader against
 * python-can 4.1's CanutilsLogReader and can-utils' log2asc, measured in the same run.
 *   bench_log LOGTOOL WORKDIR [FRAMES [ROUNDS]]
 * Two logs: "robot", the protocol's own traffic (8 legs at the default rates: classic 11-bit
 * frames, one interface), and "mixed", every kind of frame at random (11/29-bit, remote, FD up
 * to 64 bytes, error frames, directions, four interfaces). Every tool reads the same file.
 * Fair to both sides: each reader gets one untimed warm-up pass (page cache, code, the
 * interpreter's imports and caches), then ROUNDS (default 5) timed passes, interleaved round
 * by round (this reader, python-can, the two processes), so that a busy moment of a shared
 * machine falls on all of them alike; the best and the median of the same number of passes
 * are printed for each, and the ratios of both. Figures are CPU time (user + system) of the
 * reading process, which is what a shared machine measures fairly, and wall time beside it.
 * This reader is timed in this process around one pass (open, reading, close), as python-can
 * is timed inside one interpreter that stays up for all the rounds (opening the file inside
 * its timing too); beside it, as a process of its own (logtool count: fork, exec, start-up,
 * I/O and parsing, as log2asc is timed). log2asc also formats and writes its ASC output (to
 * /dev/null), which is part of what it does per frame.
 * Prints figures and ratios; never fails on a figure (exit 1 only when a tool is missing or a
 * reader disagrees on the frame count). */
#define _POSIX_C_SOURCE 200809L
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "proto_log_io.h"

#define MAX_ROUNDS 64

/* CPU and wall seconds of each timed pass of one reader. */
typedef struct timings {
    double cpu[MAX_ROUNDS], wall[MAX_ROUNDS];
    int n;
} timings_t;

static double clock_s(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static double children_cpu(void)
{
    struct rusage ru;
    getrusage(RUSAGE_CHILDREN, &ru);
    return (double)ru.ru_utime.tv_sec + (double)ru.ru_utime.tv_usec * 1e-6 +
           (double)ru.ru_stime.tv_sec + (double)ru.ru_stime.tv_usec * 1e-6;
}

static int run(const char *cmd)
{
    int rc = system(cmd);
    if (rc != 0) {
        fprintf(stderr, "bench_log: '%s' failed (%d)\n", cmd, rc);
    }
    return rc;
}

static void add_pass(timings_t *t, double cpu, double wall)
{
    t->cpu[t->n] = cpu;
    t->wall[t->n] = wall;
    t->n++;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The best (smallest) and the median of the n values in v (sorted in place). */
static void best_median(double *v, int n, double *best, double *median)
{
    qsort(v, (size_t)n, sizeof v[0], cmp_double);
    *best = v[0];
    *median = n % 2 != 0 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2.0;
}

typedef struct summary {
    double cpu_best, cpu_median, wall_best, wall_median;
} summary_t;

static summary_t summarize(timings_t *t)
{
    summary_t s;
    best_median(t->cpu, t->n, &s.cpu_best, &s.cpu_median);
    best_median(t->wall, t->n, &s.wall_best, &s.wall_median);
    return s;
}

/* Runs argv (no shell) with stdout to out_path; its CPU and wall time in *cpu, *wall. */
static int run_child(char *const argv[], const char *out_path, double *cpu, double *wall)
{
    double c0 = children_cpu(), w0 = clock_s(CLOCK_MONOTONIC);
    pid_t pid = fork();
    if (pid < 0) {
        return 1;
    }
    if (pid == 0) {
        int fd = open(out_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd < 0 || dup2(fd, STDOUT_FILENO) < 0) {
            _exit(127);
        }
        execvp(argv[0], argv);
        _exit(127);
    }
    int status = 0;
    if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        fprintf(stderr, "bench_log: '%s %s' failed\n", argv[0], argv[1]);
        return 1;
    }
    *cpu = children_cpu() - c0;
    *wall = clock_s(CLOCK_MONOTONIC) - w0;
    return 0;
}

/* One pass of this reader in this process: open, read every frame, close. */
static int pass_ours(const char *path, unsigned long frames, double *cpu, double *wall)
{
    static proto_log_reader_t r;
    double c0 = clock_s(CLOCK_PROCESS_CPUTIME_ID), w0 = clock_s(CLOCK_MONOTONIC);
    FILE *fp = fopen(path, "rb");
    if (fp == NULL) {
        return 1;
    }
    proto_log_reader_init(&r, fp, path, PROTO_LOG_STOP);
    proto_log_frame_t f;
    uint64_t count = 0, sum = 0;
    while (proto_log_read(&r, &f) == 1) {
        count++;
        sum += f.id + f.len + f.data[0]; /* use the result */
    }
    (void)fclose(fp);
    *cpu = clock_s(CLOCK_PROCESS_CPUTIME_ID) - c0;
    *wall = clock_s(CLOCK_MONOTONIC) - w0;
    if (count != frames || r.bad != 0u || sum == 0u) {
        fprintf(stderr, "bench_log: this reader read %" PRIu64 " frames, %" PRIu64 " bad\n", count,
                r.bad);
        return 1;
    }
    return 0;
}

/* One pass of logtool count as a process of its own. */
static int pass_ours_process(const char *logtool, const char *path, const char *work,
                             unsigned long frames, double *cpu, double *wall)
{
    char out[1024];
    (void)snprintf(out, sizeof out, "%s/ours.txt", work);
    char *argv[] = {(char *)logtool, "count", (char *)path, NULL};
    if (run_child(argv, out, cpu, wall) != 0) {
        return 1;
    }
    FILE *pf = fopen(out, "r");
    unsigned long n = 0, sum = 0;
    int got = pf != NULL ? fscanf(pf, "frames %lu sum %lu", &n, &sum) : 0;
    if (pf != NULL) {
        (void)fclose(pf);
    }
    if (got != 2 || n != frames || sum == 0u) {
        fprintf(stderr, "bench_log: this reader read %lu frames\n", n);
        return 1;
    }
    return 0;
}

/* One pass of log2asc (its ASC output to /dev/null). */
static int pass_log2asc(const char *path, const char *ifaces, const char *work, double *cpu,
                        double *wall)
{
    char out[1024];
    (void)snprintf(out, sizeof out, "%s/log2asc.txt", work);
    char *argv[16] = {"log2asc", "-I", (char *)path, "-O", "/dev/null"};
    int argc = 5;
    static char names[256];
    (void)snprintf(names, sizeof names, "%s", ifaces);
    for (char *tok = strtok(names, " "); tok != NULL && argc < 15; tok = strtok(NULL, " ")) {
        argv[argc++] = tok;
    }
    argv[argc] = NULL;
    return run_child(argv, out, cpu, wall);
}

/* python-can in one interpreter for all the rounds: a pass per line on its stdin, each
 * answered with "frames cpu wall" on its stdout. */
typedef struct python {
    pid_t pid;
    FILE *to, *from;
} python_t;

static int python_start(python_t *py, const char *path)
{
    static const char script[] = "import can,sys,time\n"
                                 "for _ in sys.stdin:\n"
                                 "  w=time.perf_counter(); c=time.process_time()\n"
                                 "  n=sum(1 for _ in can.CanutilsLogReader(sys.argv[1]))\n"
                                 "  print(n, time.process_time()-c, time.perf_counter()-w,"
                                 " flush=True)\n";
    int in[2], out[2];
    if (pipe(in) != 0 || pipe(out) != 0) {
        return 1;
    }
    py->pid = fork();
    if (py->pid < 0) {
        return 1;
    }
    if (py->pid == 0) {
        if (dup2(in[0], STDIN_FILENO) < 0 || dup2(out[1], STDOUT_FILENO) < 0) {
            _exit(127);
        }
        (void)close(in[1]);
        (void)close(out[0]);
        execl("/usr/bin/python3", "python3", "-c", script, path, (char *)NULL);
        _exit(127);
    }
    (void)close(in[0]);
    (void)close(out[1]);
    /* the other children (logtool, log2asc) must not hold the interpreter's stdin open */
    (void)fcntl(in[1], F_SETFD, FD_CLOEXEC);
    (void)fcntl(out[0], F_SETFD, FD_CLOEXEC);
    py->to = fdopen(in[1], "w");
    py->from = fdopen(out[0], "r");
    return py->to == NULL || py->from == NULL;
}

static int pass_python(python_t *py, unsigned long frames, double *cpu, double *wall)
{
    unsigned long n = 0;
    if (fputs("pass\n", py->to) == EOF || fflush(py->to) != 0 ||
        fscanf(py->from, "%lu %lf %lf", &n, cpu, wall) != 3) {
        fprintf(stderr, "bench_log: python-can did not answer\n");
        return 1;
    }
    if (n != frames) {
        fprintf(stderr, "bench_log: python-can read %lu frames\n", n);
        return 1;
    }
    return 0;
}

static int python_stop(python_t *py)
{
    int status = 0;
    (void)fclose(py->to);
    (void)fclose(py->from);
    return waitpid(py->pid, &status, 0) == py->pid && WIFEXITED(status) && WEXITSTATUS(status) == 0
               ? 0
               : 1;
}

static void print_row(const char *name, double n, const summary_t *s)
{
    printf("  %-34s %11.0f %11.0f %11.0f %11.0f\n", name, n / s->cpu_best, n / s->cpu_median,
           n / s->wall_best, n / s->wall_median);
}

static void print_ratio(const char *what, const summary_t *peer, const summary_t *ours,
                        const char *goal)
{
    printf("  %-46s best %6.1fx  median %6.1fx CPU; best %6.1fx wall%s\n", what,
           peer->cpu_best / ours->cpu_best, peer->cpu_median / ours->cpu_median,
           peer->wall_best / ours->wall_best, goal);
}

static int bench(const char *logtool, const char *work, const char *name, const char *profile,
                 const char *ifaces, unsigned long frames, int rounds)
{
    char path[1024], cmd[4096];
    (void)snprintf(path, sizeof path, "%s/bench-%s.log", work, name);
    (void)snprintf(cmd, sizeof cmd, "'%s' gen %lu 42 %s > '%s'", logtool, frames, profile, path);
    if (run(cmd) != 0) {
        return 1;
    }
    struct stat st;
    if (stat(path, &st) != 0) {
        return 1;
    }
    static timings_t ours, proc, pyt, l2a;
    ours.n = proc.n = pyt.n = l2a.n = 0;
    python_t py;
    if (python_start(&py, path) != 0) {
        return 1;
    }
    int rc = 0;
    /* round 0 warms every reader up and is not counted */
    for (int k = 0; k <= rounds && rc == 0; k++) {
        double c[4] = {0}, w[4] = {0};
        rc = pass_ours(path, frames, &c[0], &w[0]) || pass_python(&py, frames, &c[1], &w[1]) ||
             pass_ours_process(logtool, path, work, frames, &c[2], &w[2]) ||
             pass_log2asc(path, ifaces, work, &c[3], &w[3]);
        if (rc == 0 && k > 0) {
            add_pass(&ours, c[0], w[0]);
            add_pass(&pyt, c[1], w[1]);
            add_pass(&proc, c[2], w[2]);
            add_pass(&l2a, c[3], w[3]);
        }
    }
    if (python_stop(&py) != 0 || rc != 0) {
        return 1;
    }
    summary_t s_ours = summarize(&ours), s_proc = summarize(&proc), s_py = summarize(&pyt),
              s_l2a = summarize(&l2a);
    double n = (double)frames;
    printf("\nlog '%s': %lu frames, %.1f MB\n", name, frames, (double)st.st_size / 1e6);
    printf("  %-34s %11s %11s %11s %11s\n", "frames/s", "best CPU", "median CPU", "best wall",
           "median wall");
    print_row("this reader (legproto_host)", n, &s_ours);
    print_row("  as a process (logtool count)", n, &s_proc);
    print_row("python-can 4.1 CanutilsLogReader", n, &s_py);
    print_row("can-utils 2020.11 log2asc", n, &s_l2a);
    print_ratio("ratio to python-can:", &s_py, &s_ours, " (goal >= 75x)");
    print_ratio("ratio to python-can, this reader as a process:", &s_py, &s_proc, "");
    print_ratio("ratio to log2asc:", &s_l2a, &s_ours, " (goal >= 3x)");
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: bench_log LOGTOOL WORKDIR [FRAMES [ROUNDS]]\n");
        return 2;
    }
    unsigned long frames = argc > 3 ? strtoul(argv[3], NULL, 10) : 1000000ul;
    long rounds = argc > 4 ? strtol(argv[4], NULL, 10) : 5;
    if (frames == 0u || rounds < 1 || rounds > MAX_ROUNDS) {
        fprintf(stderr, "bench_log: FRAMES must be positive, ROUNDS 1..%d\n", MAX_ROUNDS);
        return 2;
    }
    char cmd[4096];
    (void)snprintf(cmd, sizeof cmd, "mkdir -p '%s'", argv[2]);
    if (run(cmd) != 0) {
        return 1;
    }
    printf("candump parse throughput: per log, one warm-up pass of every reader, then %ld "
           "interleaved rounds; best and median of the %ld passes of each\n",
           rounds, rounds);
    if (bench(argv[1], argv[2], "robot", "robot", "can0", frames, (int)rounds) != 0 ||
        bench(argv[1], argv[2], "mixed", "common", "can0 vcan0 can1 slcan12", frames,
              (int)rounds) != 0) {
        return 1;
    }
    return 0;
}
