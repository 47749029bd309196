/* bench_util.h — what every benchmark (the files of tools/bench/ and tools/peers/bench_cvr.c) does alike:
 * the median of a few timings and the CPU model for the "machine:" line each prints; and for the
 * benchmarks that measure a case in a process of its own (bench_scale, bench_multiblock): a
 * clock, the /proc/self memory figures and the fork that runs a case. Header only (static
 * inline), like bench_stream.h; benchmark code, not the library. */
#ifndef CVR_BENCH_UTIL_H
#define CVR_BENCH_UTIL_H
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

/* qsort comparison of doubles, ascending */
static inline int bench_cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* The median of v[0..n) (n >= 1; v is sorted in place): the middle one, or the mean of the two. */
static inline double bench_median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, bench_cmp_d);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* The CPU model from /proc/cpuinfo's first "model name" line, or "unknown CPU". */
static inline void bench_cpu_model(char *model, size_t size)
{
    snprintf(model, size, "unknown CPU");
    FILE *f = fopen("/proc/cpuinfo", "r");
    if (!f) return;
    char line[512];
    while (fgets(line, sizeof line, f))
        if (strncmp(line, "model name", 10) == 0) {
            const char *c = strchr(line, ':');
            if (c) {
                c++;
                while (*c == ' ') c++;
                snprintf(model, size, "%s", c);
                model[strcspn(model, "\n")] = '\0';
            }
            break;
        }
    fclose(f);
}

/* Seconds on clock id (CLOCK_MONOTONIC, CLOCK_PROCESS_CPUTIME_ID). */
static inline double bench_clock_s(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* a "Vm...:" line of /proc/self/status in bytes, or -1 */
static inline double bench_status_bytes(const char *key)
{
    FILE *f = fopen("/proc/self/status", "r");
    if (!f) return -1;
    char line[256];
    double v = -1;
    size_t kl = strlen(key);
    while (fgets(line, sizeof line, f))
        if (strncmp(line, key, kl) == 0 && line[kl] == ':') {
            v = 1024.0 * strtod(line + kl + 1, NULL);
            break;
        }
    fclose(f);
    return v;
}

/* reset VmHWM to the current RSS (Linux >= 4.0); 0 on success */
static inline int bench_reset_peak(void)
{
    FILE *f = fopen("/proc/self/clear_refs", "w");
    if (!f) return -1;
    int bad = fputs("5", f) < 0;
    bad |= fclose(f) != 0;
    return bad ? -1 : 0;
}

/* fn(arg, out) in a child process of its own (fork: a clean high-water mark per case, and a case
 * that dies cannot take the others with it), its `size` bytes of out back through a pipe (stdout
 * flushed first, so the child does not print the parent's buffer again). 0 with out filled;
 * else -1, out zeroed and why in err[errsize] (err may lie inside out). */
static inline int bench_forked(void (*fn)(void *arg, void *out), void *arg, void *out, size_t size, char *err,
                               size_t errsize)
{
    int fd[2];
    memset(out, 0, size);
    fflush(stdout);
    if (pipe(fd) != 0) {
        snprintf(err, errsize, "pipe: %s", strerror(errno));
        return -1;
    }
    pid_t pid = fork();
    if (pid < 0) {
        snprintf(err, errsize, "fork: %s", strerror(errno));
        close(fd[0]);
        close(fd[1]);
        return -1;
    }
    if (pid == 0) {
        close(fd[0]);
        fn(arg, out);
        const char *p = (const char *)out;
        size_t left = size;
        while (left) {
            ssize_t k = write(fd[1], p, left);
            if (k <= 0) break;
            p += k, left -= (size_t)k;
        }
        _exit(0);
    }
    close(fd[1]);
    char *p = (char *)out;
    size_t got = 0;
    while (got < size) {
        ssize_t k = read(fd[0], p + got, size - got);
        if (k <= 0) break;
        got += (size_t)k;
    }
    close(fd[0]);
    int st = 0;
    while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
    }
    if (got == size) return 0;
    memset(out, 0, size);
    if (WIFSIGNALED(st)) snprintf(err, errsize, "child killed by signal %d", WTERMSIG(st));
    else snprintf(err, errsize, "child exited (status %d) without a result", WEXITSTATUS(st));
    return -1;
}
#endif
