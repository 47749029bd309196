/* bench_raster.c — throughput of the emulated VGX pipeline (issue 3): 1,000,000 Gouraud-shaded
 * (SA, MSA)-blended triangles of about 20 px each into a 512 x 512 8-bit framebuffer, from a
 * fixed xorshift stream, and 1,000,000 of about 8 px (the size the methods' cell faces have);
 * 1 thread (the fast paths: AVX2 plane setup where the CPU runs it, raster R27; the same without
 * AVX2; the portable C kernels) and 2 threads (the caller drawing one
 * owner's rows, or only queueing: raster.c P2), as ratios against the reference paths (blend,
 * traversal and setup) measured in the same run. Times include queueing and setup
 * (cvr_raster_triangle) and drawing (cvr_raster_flush). */
#include "cvr.h"
#include "raster/raster_internal.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "bench_stream.h"
#include "bench_util.h"

/* One configuration: the same raster handle draws the stream `reps` times (as a renderer
 * drawing frames would, so the queue's memory is reused); best time of the reps. */
static int run(const cvr_vertex *v, int threads, unsigned debug, int reps, double *secs, double *qsecs,
               double *cpu, uint64_t *frags, uint64_t *hash)
{
    cvr_fb *fb = NULL;
    cvr_raster *r = NULL;
    if (cvr_fb_create(NULL, SIZE, SIZE, CVR_FB_U8, &fb) != CVR_OK) return -1;
    if (cvr_raster_create(NULL, fb, &r) != CVR_OK) return -1;
    cvr__raster_debug(r, debug);
    cvr_raster_threads(r, threads);
    cvr_raster_blend(r, CVR_BF_SA, CVR_BF_MSA);
    *secs = *qsecs = *cpu = 1e30;
    for (int rep = 0; rep < reps; rep++) {
        cvr_fb_clear(fb, 0.1f, 0.2f, 0.3f, 0.0f);
        double t0 = now(), c0 = cpu_now();
        for (int t = 0; t < NTRI; t++)
            if (cvr_raster_triangle(r, &v[3 * t], &v[3 * t + 1], &v[3 * t + 2]) != CVR_OK) return -1;
        double t1 = now();
        if (cvr_raster_flush(r) != CVR_OK) return -1;
        double t2 = now(), c2 = cpu_now();
        if (t2 - t0 < *secs) { *secs = t2 - t0; *qsecs = t1 - t0; *cpu = c2 - c0; }
    }
    cvr_raster_stats last;
    cvr_raster_get_stats(r, &last, NULL);
    *frags = last.fragments;
    const uint8_t *p = cvr_fb_u8(fb);
    uint64_t h = 1469598103934665603ull;
    for (size_t i = 0; i < (size_t)SIZE * SIZE * 4; i++) h = (h ^ p[i]) * 1099511628211ull;
    *hash = h;
    cvr_raster_destroy(r);
    cvr_fb_destroy(fb);
    return 0;
}

/* The machine, for the record: CPU model and online cores. */
static void print_machine(void)
{
    char model[256];
    bench_cpu_model(model, sizeof model);
    printf("machine: %s, %ld cores online (figures vary with load: compare the ratios)\n", model,
           sysconf(_SC_NPROCESSORS_ONLN));
}

int main(void)
{
    cvr_vertex *v = malloc(sizeof *v * 3 * NTRI);
    if (!v) return 1;
    struct { const char *name; int threads; unsigned debug; } cfg[] = {
        {"reference paths, 1 thread", 1, CVR__DBG_REF_BLEND | CVR__DBG_REF_SPAN | CVR__DBG_REF_SETUP},
        {"portable C, 1 thread", 1, CVR__DBG_SCALAR_KERNEL},
        {"SSE2 (no AVX2), 1 thread", 1, CVR__DBG_NO_AVX2},
        {"fast path, 1 thread", 1, 0},
        {"fast path, 2 threads", 2, 0},
        {"2 threads, pool draws all", 2, CVR__DBG_POOL_ALL},
    };
    print_machine();
    printf("times: best of 5 wall-clock (queueing + setup + drawing; process CPU time beside it);\n"
           "x = speed-up over the reference paths (unspecialised blend, every box pixel tested,\n"
           "reference plane setup) measured in this run\n");
    static const struct { double R; int px; } streams[] = {{3.92, 20}, {2.48, 8}};
    for (int st = 0; st < 2; st++) {
        make_stream(v, streams[st].R);
        uint64_t h0 = 0;
        double base = 0;
        printf("stream: %d Gouraud (SA, MSA) triangles, ~%d px each, into %dx%d RGBA8\n", NTRI, streams[st].px, SIZE,
               SIZE);
        for (int i = 0; i < 6; i++) {
            double best = 0, q = 0, cpu = 0;
            uint64_t frags = 0, h = 0;
            if (run(v, cfg[i].threads, cfg[i].debug, 5, &best, &q, &cpu, &frags, &h) != 0) {
                fprintf(stderr, "bench_raster: run failed\n");
                return 1;
            }
            if (i == 0) { h0 = h; base = best; }
            printf("  %-27s %6.3f s (cpu %5.3f s)  %5.2f M tri/s  %6.1f M frag/s  x%.2f  image %s\n", cfg[i].name,
                   best, cpu, NTRI / best / 1e6, (double)frags / best / 1e6, base / best,
                   h == h0 ? "identical" : "DIFFERS");
            if (h != h0) return 1;
            if (st == 0 && i == 3)
                printf("  target: fast path, 1 thread, %.1f M blended fragments/s >= 100: %s\n",
                       (double)frags / best / 1e6, (double)frags / best / 1e6 >= 100.0 ? "met" : "NOT MET");
        }
    }
    free(v);
    return 0;
}
