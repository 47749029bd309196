/* bench_util.h — what every benchmark (the files of tools/bench/ and tools/peers/bench_cvr.c) does alike:
 * the median of a few timings and the CPU model for the "machine:" line each prints. Header
 * only (static inline), like bench_stream.h; benchmark code, not the library. */
#ifndef CVR_BENCH_UTIL_H
#define CVR_BENCH_UTIL_H
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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
#endif
