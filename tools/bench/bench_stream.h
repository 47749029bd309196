/* bench_stream.h — the primitive stream of the raster benchmark (tools/bench/bench_raster.c),
 * shared with the peer benchmark (tools/peers/bench_osmesa.c) so that cvr and Mesa draw exactly
 * the same triangles: NTRI Gouraud triangles into a SIZE x SIZE framebuffer from a fixed xorshift
 * stream (random centre, rotation, colours, alpha 0.1..0.9), and the clocks both time with. */
#ifndef CVR_BENCH_STREAM_H
#define CVR_BENCH_STREAM_H
#include "cvr.h"
#include <math.h>
#include <stdint.h>
#include <time.h>

#define NTRI 1000000
#define SIZE 512

static inline double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Process CPU time: every thread of the process (cvr's raster pool, llvmpipe's threads). */
static inline double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static inline uint64_t xs_next(uint64_t *s)
{
    uint64_t x = *s;
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    return *s = x;
}
static inline float unit(uint64_t *s) { return (float)((double)(xs_next(s) >> 11) * (1.0 / 9007199254740992.0)); }

/* Triangles of circumradius R px (3.92: area 20 px^2; 2.48: 8 px^2), into v[3 * NTRI]. */
static inline void make_stream(cvr_vertex *v, double R)
{
    uint64_t s = 0x9E3779B97F4A7C15ull;
    const double PI = 3.14159265358979323846;
    for (int t = 0; t < NTRI; t++) {
        double cx = unit(&s) * SIZE, cy = unit(&s) * SIZE, th = unit(&s) * 2 * PI;
        for (int k = 0; k < 3; k++) {
            cvr_vertex *p = &v[3 * t + k];
            p->x = (float)(cx + R * cos(th + 2 * PI * k / 3));
            p->y = (float)(cy + R * sin(th + 2 * PI * k / 3));
            p->z = 0;
            p->r = unit(&s);
            p->g = unit(&s);
            p->b = unit(&s);
            p->a = 0.1f + 0.8f * unit(&s);
        }
    }
}
#endif
