/* bench_osmesa.c — issue 16's peer measurement for the raster (`make bench-peers`, not `make
 * bench`: it needs Mesa's OSMesa). Draws the primitive stream of tools/bench/bench_raster.c
 * (1,000,000 Gouraud triangles of ~20 px and of ~8 px, same xorshift seed, colours, alpha, into
 * 512 x 512 RGBA8, (SA, MSA) blending, no depth test) through OSMesa (llvmpipe; its threads set
 * by LP_NUM_THREADS) and through cvr's raster in the same process, best of N each (glFinish
 * inside the timing), and prints fragments per second of both, the ratio cvr / llvmpipe and the
 * mean absolute difference of the two 8-bit images (so the ratio is for equivalent work).
 * Usage: bench_osmesa [threads]   (cvr's threads; set LP_NUM_THREADS to the same). */
#include "cvr.h"
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../bench/bench_stream.h"

#define REPS 3

static int run_cvr(const cvr_vertex *v, int threads, double *secs, uint64_t *frags, uint8_t *img)
{
    cvr_fb *fb = NULL;
    cvr_raster *r = NULL;
    if (cvr_fb_create(NULL, SIZE, SIZE, CVR_FB_U8, &fb) != CVR_OK) return -1;
    if (cvr_raster_create(NULL, fb, &r) != CVR_OK) return -1;
    cvr_raster_threads(r, threads);
    cvr_raster_blend(r, CVR_BF_SA, CVR_BF_MSA);
    *secs = 1e30;
    for (int rep = 0; rep < REPS; rep++) {
        cvr_fb_clear(fb, 0.1f, 0.2f, 0.3f, 0.0f);
        double t0 = now();
        for (int t = 0; t < NTRI; t++)
            if (cvr_raster_triangle(r, &v[3 * t], &v[3 * t + 1], &v[3 * t + 2]) != CVR_OK) return -1;
        if (cvr_raster_flush(r) != CVR_OK) return -1;
        double t1 = now();
        if (t1 - t0 < *secs) *secs = t1 - t0;
    }
    cvr_raster_stats st;
    cvr_raster_get_stats(r, &st, NULL);
    *frags = st.fragments;
    memcpy(img, cvr_fb_u8(fb), (size_t)SIZE * SIZE * 4);
    cvr_raster_destroy(r);
    cvr_fb_destroy(fb);
    return 0;
}

/* OSMesa: window coordinates straight through (glOrtho over the pixel grid), vertex arrays over
 * cvr_vertex (x, y, z, r, g, b, a floats: stride 28 bytes). */
static int run_gl(const cvr_vertex *v, double *secs, uint8_t *img)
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
    *secs = 1e30;
    for (int rep = 0; rep < REPS; rep++) {
        glClear(GL_COLOR_BUFFER_BIT);
        glFinish();
        double t0 = now();
        glDrawArrays(GL_TRIANGLES, 0, 3 * NTRI);
        glFinish();
        double t1 = now();
        if (t1 - t0 < *secs) *secs = t1 - t0;
    }
    glReadPixels(0, 0, SIZE, SIZE, GL_RGBA, GL_UNSIGNED_BYTE, img);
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
    cvr_vertex *v = malloc(sizeof *v * 3 * NTRI);
    uint8_t *gbuf = malloc((size_t)SIZE * SIZE * 4), *gimg = malloc((size_t)SIZE * SIZE * 4),
            *cimg = malloc((size_t)SIZE * SIZE * 4);
    if (!v || !gbuf || !gimg || !cimg) return 1;
    OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 0, 0, 0, NULL);
    if (!ctx || !OSMesaMakeCurrent(ctx, gbuf, GL_UNSIGNED_BYTE, SIZE, SIZE)) {
        fprintf(stderr, "bench_osmesa: no OSMesa context\n");
        return 1;
    }
    printf("OSMesa renderer: %s (%s), LP_NUM_THREADS=%s; cvr threads %d; best of %d\n",
           (const char *)glGetString(GL_RENDERER), (const char *)glGetString(GL_VERSION), lp ? lp : "(unset)",
           threads, REPS);
    static const struct { double R; int px; } streams[] = {{3.92, 20}, {2.48, 8}};
    for (int st = 0; st < 2; st++) {
        make_stream(v, streams[st].R);
        double tg = 0, tc = 0, mad = 0, mada = 0;
        uint64_t frags = 0;
        int flipped = 0;
        if (run_gl(v, &tg, gimg) != 0 || run_cvr(v, threads, &tc, &frags, cimg) != 0) {
            fprintf(stderr, "bench_osmesa: run failed\n");
            return 1;
        }
        compare(cimg, gimg, &mad, &mada, &flipped);
        /* Fragments: cvr's count for both (the same pixel-centre coverage rule). */
        double fg = (double)frags / tg / 1e6, fc = (double)frags / tc / 1e6;
        printf("peer raster ~%2d px, %d thread%s: llvmpipe %.3f s %6.1f M frag/s | cvr %.3f s %6.1f M frag/s | "
               "cvr/llvmpipe x%.2f | image mean |diff| RGB %.3f alpha %.3f of 255%s\n",
               streams[st].px, threads, threads > 1 ? "s" : "", tg, fg, tc, fc, fc / fg, mad, mada,
               flipped ? " (rows flipped)" : "");
    }
    OSMesaDestroyContext(ctx);
    free(v);
    free(gbuf);
    free(gimg);
    free(cimg);
    return 0;
}
