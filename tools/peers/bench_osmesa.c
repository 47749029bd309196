/* bench_osmesa.c — issue 16's peer measurement for the raster (`make bench-peers`, not `make
 * bench`: it needs Mesa's OSMesa). Draws the primitive stream of tools/bench/bench_raster.c
 * (1,000,000 Gouraud triangles of ~20 px and of ~8 px, same xorshift seed, colours, alpha, into
 * 512 x 512 RGBA8, (SA, MSA) blending, no depth test) through OSMesa (llvmpipe; its threads set
 * by LP_NUM_THREADS) and through cvr's raster in the same process, in turn, best of 5 each
 * (glFinish inside the timing), and prints fragments per second of both, the ratio cvr / llvmpipe and the
 * mean absolute difference of the two 8-bit images (so the ratio is for equivalent work).
 * It also prints how many CPUs each side kept busy (process CPU time over wall time): llvmpipe
 * with LP_NUM_THREADS=1 runs vertex processing and binning on the calling thread and shading on
 * its rasterizer thread at once, ~1.5 CPUs here, so that bench_peers.sh measures "one CPU each"
 * too, with the whole process pinned to one CPU (taskset; the lines then say "pinned to 1 CPU").
 * Usage: bench_osmesa [threads]   (cvr's threads; set LP_NUM_THREADS to the same). */
#define _GNU_SOURCE /* sched_getaffinity, CPU_COUNT: is the process pinned? */
#include "cvr.h"
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <math.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../bench/bench_stream.h"

#define REPS 5

/* The two sides take turns, one draw each per round (GL, then cvr), best of REPS each: a drift
 * of the machine's speed during the run (this KVM guest's moves by up to 2x over minutes)
 * then weighs on both sides alike instead of on whichever ran second. */
typedef struct { cvr_fb *fb; cvr_raster *r; } cvr_side;

static int cvr_open(cvr_side *c, int threads)
{
    c->fb = NULL;
    c->r = NULL;
    if (cvr_fb_create(NULL, SIZE, SIZE, CVR_FB_U8, &c->fb) != CVR_OK) return -1;
    if (cvr_raster_create(NULL, c->fb, &c->r) != CVR_OK) return -1;
    cvr_raster_threads(c->r, threads);
    cvr_raster_blend(c->r, CVR_BF_SA, CVR_BF_MSA);
    return 0;
}

/* One timed draw of the stream; the fragment count is that of this draw's flush. */
static int cvr_draw(cvr_side *c, const cvr_vertex *v, double *secs, double *cpu, uint64_t *frags)
{
    cvr_raster_stats st;
    cvr_fb_clear(c->fb, 0.1f, 0.2f, 0.3f, 0.0f);
    double c0 = cpu_now(), t0 = now();
    for (int t = 0; t < NTRI; t++)
        if (cvr_raster_triangle(c->r, &v[3 * t], &v[3 * t + 1], &v[3 * t + 2]) != CVR_OK) return -1;
    if (cvr_raster_flush(c->r) != CVR_OK) return -1;
    *secs = now() - t0;
    *cpu = cpu_now() - c0;
    cvr_raster_get_stats(c->r, &st, NULL);
    *frags = st.fragments;
    return 0;
}

static void cvr_close(cvr_side *c, uint8_t *img)
{
    if (img && c->fb) memcpy(img, cvr_fb_u8(c->fb), (size_t)SIZE * SIZE * 4);
    cvr_raster_destroy(c->r);
    cvr_fb_destroy(c->fb);
}

/* OSMesa: window coordinates straight through (glOrtho over the pixel grid), vertex arrays over
 * cvr_vertex (x, y, z, r, g, b, a floats: stride 28 bytes). */
static void gl_open(const cvr_vertex *v)
{
    glViewport(0, 0, SIZE, SIZE);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glOrtho(0, SIZE, 0, SIZE, -1, 1);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_DITHER);
    glShadeModel(GL_SMOOTH);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_COLOR_ARRAY);
    glVertexPointer(3, GL_FLOAT, (GLsizei)sizeof *v, &v[0].x);
    glColorPointer(4, GL_FLOAT, (GLsizei)sizeof *v, &v[0].r);
    glClearColor(0.1f, 0.2f, 0.3f, 0.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glFinish(); /* the first draw (shader compilation) is a warm-up, untimed */
    glDrawArrays(GL_TRIANGLES, 0, 3 * NTRI);
    glFinish();
}

static double gl_draw(double *cpu)
{
    glClear(GL_COLOR_BUFFER_BIT);
    glFinish();
    double c0 = cpu_now(), t0 = now();
    glDrawArrays(GL_TRIANGLES, 0, 3 * NTRI);
    glFinish();
    double t1 = now();
    *cpu = cpu_now() - c0;
    return t1 - t0;
}

/* Both sides, REPS rounds in turn; best time of each and both final images. */
static int run_both(const cvr_vertex *v, int threads, double *tg, double *tc, double *cg, double *cc,
                    uint64_t *frags, uint8_t *gimg, uint8_t *cimg)
{
    cvr_side c;
    if (cvr_open(&c, threads) != 0) {
        cvr_close(&c, NULL);
        return -1;
    }
    gl_open(v);
    *tg = *tc = 1e30;
    for (int rep = 0; rep < REPS; rep++) {
        double gc = 0, tcpu = 0, g = gl_draw(&gc), t = 0;
        if (cvr_draw(&c, v, &t, &tcpu, frags) != 0) {
            cvr_close(&c, NULL);
            return -1;
        }
        if (g < *tg) { *tg = g; *cg = gc; }
        if (t < *tc) { *tc = t; *cc = tcpu; }
    }
    glReadPixels(0, 0, SIZE, SIZE, GL_RGBA, GL_UNSIGNED_BYTE, gimg);
    cvr_close(&c, cimg);
    return glGetError() == GL_NO_ERROR ? 0 : -1;
}

/* Mean absolute difference per 8-bit channel (RGB; alpha too as a fourth figure), rows as
 * stored (cvr and GL both row 0 = y 0) and flipped, the smaller reported. */
static void compare(const uint8_t *a, const uint8_t *b, double *rgb, double *alpha, int *flipped)
{
    double best = 1e30, besta = 0;
    for (int flip = 0; flip < 2; flip++) {
        double s = 0, sa = 0;
        for (int y = 0; y < SIZE; y++) {
            const uint8_t *pa = a + (size_t)y * SIZE * 4;
            const uint8_t *pb = b + (size_t)(flip ? SIZE - 1 - y : y) * SIZE * 4;
            for (int i = 0; i < SIZE * 4; i++) {
                int d = abs((int)pa[i] - (int)pb[i]);
                if ((i & 3) == 3) sa += d; else s += d;
            }
        }
        s /= 3.0 * SIZE * SIZE;
        sa /= (double)SIZE * SIZE;
        if (s < best) { best = s; besta = sa; *flipped = flip; }
    }
    *rgb = best;
    *alpha = besta;
}

int main(int argc, char **argv)
{
    int threads = argc > 1 ? atoi(argv[1]) : 1;
    if (threads < 1) threads = 1;
    const char *lp = getenv("LP_NUM_THREADS");
    cpu_set_t mask;
    int cpus = sched_getaffinity(0, sizeof mask, &mask) == 0 ? CPU_COUNT(&mask) : 0;
    char pin[80] = "";
    if (cpus == 1) snprintf(pin, sizeof pin, ", pinned to 1 CPU (LP_NUM_THREADS=%s)", lp ? lp : "unset");
    cvr_vertex *v = malloc(sizeof *v * 3 * NTRI);
    uint8_t *gbuf = malloc((size_t)SIZE * SIZE * 4), *gimg = malloc((size_t)SIZE * SIZE * 4),
            *cimg = malloc((size_t)SIZE * SIZE * 4);
    if (!v || !gbuf || !gimg || !cimg) return 1;
    OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 0, 0, 0, NULL);
    if (!ctx || !OSMesaMakeCurrent(ctx, gbuf, GL_UNSIGNED_BYTE, SIZE, SIZE)) {
        fprintf(stderr, "bench_osmesa: no OSMesa context\n");
        return 1;
    }
    printf("OSMesa renderer: %s (%s), LP_NUM_THREADS=%s; cvr threads %d; best of %d, the two in turn\n",
           (const char *)glGetString(GL_RENDERER), (const char *)glGetString(GL_VERSION), lp ? lp : "(unset)",
           threads, REPS);
    static const struct { double R; int px; } streams[] = {{3.92, 20}, {2.48, 8}};
    for (int st = 0; st < 2; st++) {
        make_stream(v, streams[st].R);
        double tg = 0, tc = 0, cg = 0, cc = 0, mad = 0, mada = 0;
        uint64_t frags = 0;
        int flipped = 0;
        if (run_both(v, threads, &tg, &tc, &cg, &cc, &frags, gimg, cimg) != 0) {
            fprintf(stderr, "bench_osmesa: run failed\n");
            return 1;
        }
        compare(cimg, gimg, &mad, &mada, &flipped);
        /* Fragments: cvr's count for both (the same pixel-centre coverage rule). */
        double fg = (double)frags / tg / 1e6, fc = (double)frags / tc / 1e6;
        printf("peer raster ~%2d px, %d thread%s%s: llvmpipe %.3f s %6.1f M frag/s | cvr %.3f s %6.1f M frag/s | "
               "cvr/llvmpipe x%.2f | CPUs busy llvmpipe %.2f cvr %.2f | image mean |diff| RGB %.3f alpha %.3f of 255%s\n",
               streams[st].px, threads, threads > 1 ? "s" : "", pin, tg, fg, tc, fc, fc / fg, cg / tg, cc / tc, mad,
               mada, flipped ? " (rows flipped)" : "");
    }
    OSMesaDestroyContext(ctx);
    free(v);
    free(gbuf);
    free(gimg);
    free(cimg);
    return 0;
}
