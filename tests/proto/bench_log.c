/* Benchmark: candump parse throughput on a generated 1,000,000-frame log, this reader against
 * python-can 4.1's CanutilsLogReader and can-utils' log2asc, measured in the same run.
 *   bench_log LOGTOOL WORKDIR [FRAMES]
 * Prints figures and ratios; never fails on a figure (exit 1 only when a tool is missing or a
 * reader disagrees on the frame count). */
#define _POSIX_C_SOURCE 200809L
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "proto_log_io.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static int run(const char *cmd)
{
    int rc = system(cmd);
    if (rc != 0) {
        fprintf(stderr, "bench_log: '%s' failed (%d)\n", cmd, rc);
    }
    return rc;
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: bench_log LOGTOOL WORKDIR [FRAMES]\n");
        return 2;
    }
    const char *logtool = argv[1];
    const char *work = argv[2];
    unsigned long frames = argc > 3 ? strtoul(argv[3], NULL, 10) : 1000000ul;
    char path[1024], cmd[4096];
    (void)snprintf(cmd, sizeof cmd, "mkdir -p '%s'", work);
    if (run(cmd) != 0) {
        return 1;
    }
    (void)snprintf(path, sizeof path, "%s/bench.log", work);
    /* one log every tool can read: classic, 29-bit, remote, FD, error frames; 6 decimals */
    (void)snprintf(cmd, sizeof cmd, "'%s' gen %lu 42 common > '%s'", logtool, frames, path);
    if (run(cmd) != 0) {
        return 1;
    }
    struct stat st;
    stat(path, &st);
    printf("log: %lu frames, %.1f MB (%s)\n", frames, (double)st.st_size / 1e6, path);

    /* this reader: best of 3 passes (the file is in the page cache after generating it) */
    static proto_log_reader_t r;
    double best = 1e30;
    uint64_t count = 0, sum = 0;
    for (int pass = 0; pass < 3; pass++) {
        FILE *fp = fopen(path, "rb");
        if (fp == NULL) {
            return 1;
        }
        double t0 = now();
        proto_log_reader_init(&r, fp, path, PROTO_LOG_STOP);
        proto_log_frame_t f;
        count = 0;
        sum = 0;
        while (proto_log_read(&r, &f) == 1) {
            count++;
            sum += f.id + f.len; /* use the result */
        }
        double t = now() - t0;
        (void)fclose(fp);
        best = t < best ? t : best;
    }
    if (count != frames || r.bad != 0u) {
        fprintf(stderr, "bench_log: this reader read %" PRIu64 " frames, %" PRIu64 " bad\n",
                count, r.bad);
        return 1;
    }
    double ours = (double)frames / best;
    printf("this reader (legproto_host):     %10.0f frames/s  (%.3f s, %.0f MB/s, checksum %" PRIu64
           ")\n",
           ours, best, (double)st.st_size / best / 1e6, sum);

    /* python-can: the reader's own loop, timed inside the interpreter (start-up excluded) */
    char out[1024];
    (void)snprintf(out, sizeof out, "%s/python.txt", work);
    (void)snprintf(cmd, sizeof cmd,
                   "/usr/bin/python3 -c \"import can,sys,time\n"
                   "t=time.perf_counter(); n=sum(1 for _ in can.CanutilsLogReader(sys.argv[1]))\n"
                   "print(n, time.perf_counter()-t)\" '%s' > '%s'",
                   path, out);
    if (run(cmd) != 0) {
        return 1;
    }
    FILE *pf = fopen(out, "r");
    unsigned long pn = 0;
    double pt = 0.0;
    if (pf == NULL || fscanf(pf, "%lu %lf", &pn, &pt) != 2 || pn != frames) {
        fprintf(stderr, "bench_log: python-can read %lu frames\n", pn);
        return 1;
    }
    (void)fclose(pf);
    double py = (double)frames / pt;
    printf("python-can 4.1 CanutilsLogReader: %10.0f frames/s  (%.3f s)\n", py, pt);

    /* log2asc: parses each line (sscanf + parse_canframe) and writes ASC to /dev/null */
    (void)snprintf(cmd, sizeof cmd, "log2asc -I '%s' -O /dev/null can0 vcan0 can1 slcan12", path);
    double lbest = 1e30;
    for (int pass = 0; pass < 3; pass++) {
        double t0 = now();
        if (run(cmd) != 0) {
            return 1;
        }
        double t = now() - t0;
        lbest = t < lbest ? t : lbest;
    }
    double l2a = (double)frames / lbest;
    printf("can-utils log2asc (2020.11):      %10.0f frames/s  (%.3f s, best of 3, incl. its "
           "ASC output)\n",
           l2a, lbest);
    printf("ratio this reader / python-can:  %8.1fx (goal >= 50x)\n", ours / py);
    printf("ratio this reader / log2asc:     %8.1fx (goal >= 3x)\n", ours / l2a);
    return 0;
}
