/* test_raster.c — the emulated VGX pipeline (src/raster/raster.c, raster_triangle.c, framebuffer.c):
 * framebuffer, fill rule and exact-once tiling, clipping and the guard band, degenerate
 * primitives, Gouraud values at vertices and against an exact oracle, dithering, points and
 * lines, the precision counters on constructed cases, thread-count invariance, the fast
 * blend kernels against the reference path, and every error code the module returns. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cvr.h"
#include "raster/raster_internal.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

static uint64_t rng;
static uint32_t next(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (uint32_t)(rng >> 16);
}
static double unit(void) { return (next() & 0xFFFFFF) / 16777216.0; }

static cvr_vertex V(double x, double y, double r, double g, double b, double a)
{
    cvr_vertex v = {(float)x, (float)y, 0.0f, (float)r, (float)g, (float)b, (float)a};
    return v;
}

typedef struct rig {
    cvr_ctx *ctx;
    cvr_fb *fb;
    cvr_raster *r;
} rig;

static void rig_open(rig *g, int w, int h, cvr_fb_mode mode, int threads)
{
    assert_int_equal(cvr_ctx_create(&g->ctx), CVR_OK);
    assert_int_equal(cvr_fb_create(g->ctx, w, h, mode, &g->fb), CVR_OK);
    assert_int_equal(cvr_raster_create(g->ctx, g->fb, &g->r), CVR_OK);
    assert_int_equal(cvr_raster_threads(g->r, threads), CVR_OK);
    cvr__raster_count_lost(g->r, 1); /* R16c: the fast walks count lost for cvr__raster_stats_raw */
}
static void rig_close(rig *g)
{
    cvr_raster_destroy(g->r);
    cvr_fb_destroy(g->fb);
    cvr_ctx_destroy(g->ctx);
}
static void tri(rig *g, cvr_vertex a, cvr_vertex b, cvr_vertex c)
{
    assert_int_equal(cvr_raster_triangle(g->r, &a, &b, &c), CVR_OK);
}
static const uint8_t *px(const rig *g, int i, int j)
{
    int w, h;
    cvr_fb_size(g->fb, &w, &h);
    return cvr_fb_u8(g->fb) + 4 * ((size_t)j * (size_t)w + (size_t)i);
}

/* ---- independent coverage oracle (R2, R7, R8 written again) ---- */
static int64_t osnap(float v) { return (int64_t)floor((double)v * 256.0 + 0.5); }
static int oracle_covers(const cvr_vertex *v0, const cvr_vertex *v1, const cvr_vertex *v2, int i, int j)
{
    int64_t X[3] = {osnap(v0->x), osnap(v1->x), osnap(v2->x)}, Y[3] = {osnap(v0->y), osnap(v1->y), osnap(v2->y)};
    int64_t area = (X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0]);
    if (area == 0) return 0;
    if (area < 0) {
        int64_t t = X[1]; X[1] = X[2]; X[2] = t;
        t = Y[1]; Y[1] = Y[2]; Y[2] = t;
    }
    int64_t px = 256 * (int64_t)i + 128, py = 256 * (int64_t)j + 128;
    for (int k = 0; k < 3; k++) {
        int64_t ax = X[k], ay = Y[k], bx = X[(k + 1) % 3], by = Y[(k + 1) % 3];
        int64_t e = (bx - ax) * (py - ay) - (by - ay) * (px - ax);
        int top_left = (by < ay) || (by == ay && bx < ax);
        if (e < 0 || (e == 0 && !top_left)) return 0;
    }
    return 1;
}

/* ---- framebuffer ---- */
static void test_framebuffer(void **state)
{
    (void)state;
    cvr_ctx *ctx;
    cvr_fb *fb = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(cvr_fb_create(ctx, 0, 10, CVR_FB_U8, &fb), CVR_ERR_DIMS);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "0x10"));
    assert_int_equal(cvr_fb_create(ctx, 16385, 10, CVR_FB_U8, &fb), CVR_ERR_DIMS);
    assert_int_equal(cvr_fb_create(ctx, 10, 10, (cvr_fb_mode)7, &fb), CVR_ERR_ARG);
    assert_int_equal(cvr_fb_create(ctx, 10, 10, CVR_FB_U8, NULL), CVR_ERR_ARG);
    assert_null(fb);

    assert_int_equal(cvr_fb_create(ctx, 3, 2, CVR_FB_BOTH, &fb), CVR_OK);
    int w, h;
    cvr_fb_size(fb, &w, &h);
    assert_int_equal(w, 3);
    assert_int_equal(h, 2);
    assert_int_equal(cvr_fb_get_mode(fb), CVR_FB_BOTH);
    /* R5: 0.5 -> floor(127.5 + 0.5) = 128; out of range and NaN clamp */
    cvr_fb_clear(fb, 0.5f, 2.0f, -1.0f, NAN);
    const uint8_t *p = cvr_fb_u8(fb);
    assert_int_equal(p[0], 128);
    assert_int_equal(p[1], 255);
    assert_int_equal(p[2], 0);
    assert_int_equal(p[3], 0);
    assert_true(cvr_fb_f32(fb)[0] == 0.5f && cvr_fb_f32(fb)[1] == 1.0f && cvr_fb_f32(fb)[3] == 0.0f);
    cvr_fb_clear(fb, 1.0f / 255 * 2.49f, 0, 0, 1); /* 2.49 -> 2 */
    assert_int_equal(p[0], 2);

    /* to_image flips: framebuffer row 0 (bottom) becomes image row 1 */
    cvr_fb_clear(fb, 0, 0, 0, 0);
    rig g = {ctx, fb, NULL};
    assert_int_equal(cvr_raster_create(ctx, fb, &g.r), CVR_OK);
    cvr_vertex a = V(0.5, 0.5, 1, 0, 0, 1);
    assert_int_equal(cvr_raster_point(g.r, &a), CVR_OK);
    assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
    cvr_image img;
    assert_int_equal(cvr_fb_to_image(ctx, fb, CVR_PIXEL_U8, &img), CVR_OK);
    assert_int_equal(img.u8[4 * 3 + 0], 255); /* image (0, 1) */
    assert_int_equal(img.u8[0], 0);
    cvr_image_free(&img);
    assert_int_equal(cvr_fb_to_image(ctx, fb, CVR_PIXEL_F32, &img), CVR_OK);
    assert_true(img.f32[4 * 3 + 0] == 1.0f && img.f32[0] == 0.0f);
    cvr_image_free(&img);
    assert_int_equal(cvr_fb_to_image(ctx, fb, (cvr_pixel_type)9, &img), CVR_ERR_ARG);
    assert_int_equal(cvr_fb_to_image(ctx, NULL, CVR_PIXEL_U8, &img), CVR_ERR_ARG);
    cvr_raster_destroy(g.r);
    cvr_fb_destroy(fb);

    assert_int_equal(cvr_fb_create(ctx, 3, 2, CVR_FB_U8, &fb), CVR_OK);
    assert_null(cvr_fb_f32(fb));
    assert_int_equal(cvr_fb_to_image(ctx, fb, CVR_PIXEL_F32, &img), CVR_ERR_MISMATCH);
    cvr_fb_destroy(fb);
    cvr_fb_destroy(NULL);
    cvr_raster_destroy(NULL);
    cvr_ctx_destroy(ctx);
}

/* ---- errors of the raster handle ---- */
static void test_errors(void **state)
{
    (void)state;
    rig g;
    rig_open(&g, 8, 8, CVR_FB_U8, 1);
    cvr_raster *r2 = NULL;
    assert_int_equal(cvr_raster_create(g.ctx, NULL, &r2), CVR_ERR_ARG);
    assert_int_equal(cvr_raster_create(g.ctx, g.fb, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_raster_blend(g.r, CVR_BF_COUNT, CVR_BF_ONE), CVR_ERR_ARG);
    assert_int_equal(cvr_raster_blend(g.r, CVR_BF_ONE, (cvr_blend_factor)-1), CVR_ERR_ARG);
    assert_int_equal(cvr_raster_product_rule(g.r, (cvr_product_rule)5), CVR_ERR_ARG);
    assert_int_equal(cvr_raster_threads(g.r, -1), CVR_ERR_ARG);
    assert_int_equal(cvr_raster_threads(g.r, 100000), CVR_ERR_ARG);
    cvr_vertex v[3] = {V(0, 0, 1, 1, 1, 1), V(4, 0, 1, 1, 1, 1), V(0, 4, 1, 1, 1, 1)};
    assert_int_equal(cvr_raster_triangle(g.r, &v[0], NULL, &v[2]), CVR_ERR_ARG);
    assert_int_equal(cvr_raster_polygon(g.r, 2, v), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(g.ctx), "2 vertices"));
    assert_int_equal(cvr_raster_polygon(g.r, 3, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_raster_point(g.r, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_raster_line(g.r, &v[0], NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_raster_blend(NULL, CVR_BF_ONE, CVR_BF_ONE), CVR_ERR_ARG);
    assert_int_equal(cvr_raster_flush(NULL), CVR_ERR_ARG);
    /* NOMEM on queue growth (simulated), then the handle is sticky-broken (CVR_ERR_STATE) */
    cvr__raster_debug(g.r, CVR__DBG_FAIL_ALLOC);
    assert_int_equal(cvr_raster_triangle(g.r, &v[0], &v[1], &v[2]), CVR_ERR_NOMEM);
    assert_non_null(strstr(cvr_ctx_errmsg(g.ctx), "out of memory"));
    cvr__raster_debug(g.r, 0);
    assert_int_equal(cvr_raster_triangle(g.r, &v[0], &v[1], &v[2]), CVR_ERR_STATE);
    assert_int_equal(cvr_raster_flush(g.r), CVR_ERR_STATE);
    assert_int_equal(cvr_raster_dither(g.r, 1), CVR_ERR_STATE);
    cvr_raster_stats last, total;
    cvr_raster_get_stats(NULL, &last, &total);
    assert_int_equal(last.fragments, 0);
    rig_close(&g);
}

/* Draw triangles additively with 1/255 and return the per-pixel counts (u8 and f32 agree). */
static void count_check_all_ones(rig *g, int w, int h)
{
    const float *f = cvr_fb_f32(g->fb);
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++) {
            if (px(g, i, j)[0] != 1) fail_msg("pixel (%d,%d) covered %d times", i, j, px(g, i, j)[0]);
            if (f) {
                float v = f[4 * ((size_t)j * w + i)];
                if (!(v > 0.5f / 255 && v < 1.5f / 255)) fail_msg("float pixel (%d,%d) = %g", i, j, v);
            }
        }
}

/* A jittered grid over and beyond the viewport, each cell split along a random diagonal with
 * random windings: every pixel covered exactly once (shared edges, all orientations). The
 * jitter (total, per coordinate) stays below 0.45 cell so every cell remains convex. */
static void tiling_grid(cvr_fb_mode mode, int threads, int cell, double jitter, unsigned seed)
{
    const int W = 61, H = 47;
    rng = 0x9E3779B97F4A7C15ull ^ seed;
    rig g;
    rig_open(&g, W, H, mode, threads);
    assert_int_equal(cvr_raster_blend(g.r, CVR_BF_ONE, CVR_BF_ONE), CVR_OK);
    int nx = W / cell + 3, ny = H / cell + 3;
    double *gx = malloc(sizeof(double) * (size_t)nx * (size_t)ny), *gy = malloc(sizeof(double) * (size_t)nx * (size_t)ny);
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            gx[j * nx + i] = (i - 1) * cell + (unit() - 0.5) * jitter;
            gy[j * nx + i] = (j - 1) * cell + (unit() - 0.5) * jitter;
        }
    const double c = 1.0 / 255;
    for (int j = 0; j + 1 < ny; j++)
        for (int i = 0; i + 1 < nx; i++) {
            cvr_vertex a = V(gx[j * nx + i], gy[j * nx + i], c, c, c, c);
            cvr_vertex b = V(gx[j * nx + i + 1], gy[j * nx + i + 1], c, c, c, c);
            cvr_vertex d = V(gx[(j + 1) * nx + i], gy[(j + 1) * nx + i], c, c, c, c);
            cvr_vertex e = V(gx[(j + 1) * nx + i + 1], gy[(j + 1) * nx + i + 1], c, c, c, c);
            int diag = next() & 1, wind = next() & 3;
            if (diag) {
                if (wind & 1) tri(&g, a, b, e); else tri(&g, e, b, a);
                if (wind & 2) tri(&g, a, e, d); else tri(&g, d, e, a);
            } else {
                if (wind & 1) tri(&g, a, b, d); else tri(&g, b, a, d);
                if (wind & 2) tri(&g, b, e, d); else tri(&g, d, e, b);
            }
        }
    assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
    count_check_all_ones(&g, W, H);
    cvr_raster_stats last;
    cvr_raster_get_stats(g.r, &last, NULL);
    assert_int_equal(last.fragments, (uint64_t)W * H);
    free(gx);
    free(gy);
    rig_close(&g);
}

static void test_tiling_grids(void **state)
{
    (void)state;
    tiling_grid(CVR_FB_U8, 1, 5, 0.0, 1);     /* vertices on pixel corners */
    tiling_grid(CVR_FB_U8, 1, 4, 1.8, 2);     /* heavy jitter: slivers and steep edges */
    tiling_grid(CVR_FB_BOTH, 2, 7, 3.1, 3);   /* float buffer, two threads */
    tiling_grid(CVR_FB_U8, 3, 1, 0.45, 4);    /* cells of one pixel: tiny triangles */
    tiling_grid(CVR_FB_U8, 1, 3, 1.0 / 64, 5);/* near-aligned: pixel centres on edges */
    tiling_grid(CVR_FB_U8, 1, 2, 0.0, 6);     /* every pixel centre is a vertex or on an edge */
}

/* Pixel-centre-aligned grid: vertices exactly on pixel centres, where the fill rule decides. */
static void test_tiling_on_centres(void **state)
{
    (void)state;
    const int W = 40, H = 33;
    rig g;
    rig_open(&g, W, H, CVR_FB_U8, 1);
    cvr_raster_blend(g.r, CVR_BF_ONE, CVR_BF_ONE);
    const double c = 1.0 / 255;
    for (int j = -1; j < H + 1; j += 3)
        for (int i = -1; i < W + 1; i += 2) {
            double x0 = i + 0.5, y0 = j + 0.5, x1 = x0 + 2, y1 = y0 + 3;
            cvr_vertex a = V(x0, y0, c, c, c, c), b = V(x1, y0, c, c, c, c), d = V(x0, y1, c, c, c, c), e = V(x1, y1, c, c, c, c);
            tri(&g, a, b, e);
            tri(&g, a, e, d);
        }
    cvr_raster_flush(g.r);
    count_check_all_ones(&g, W, H);
    rig_close(&g);
}

/* Fans: many slivers around one interior vertex; the union equals the polygon drawn as one
 * fan from its first vertex, and no pixel is hit twice. */
static void test_fan_around_vertex(void **state)
{
    (void)state;
    const int W = 64, H = 64, N = 181;
    cvr_vertex ring[N];
    for (int k = 0; k < N; k++) {
        double t = 2 * 3.14159265358979 * k / N;
        ring[k] = V(31.3 + 27.1 * cos(t), 30.8 + 25.3 * sin(t), 1.0 / 255, 1.0 / 255, 1.0 / 255, 1.0 / 255);
    }
    cvr_vertex ctr = V(29.77, 33.1, 1.0 / 255, 1.0 / 255, 1.0 / 255, 1.0 / 255);
    rig g, h;
    rig_open(&g, W, H, CVR_FB_U8, 1);
    rig_open(&h, W, H, CVR_FB_U8, 1);
    cvr_raster_blend(g.r, CVR_BF_ONE, CVR_BF_ONE);
    cvr_raster_blend(h.r, CVR_BF_ONE, CVR_BF_ONE);
    for (int k = 0; k < N; k++) {
        if (k & 1) tri(&g, ctr, ring[k], ring[(k + 1) % N]);
        else tri(&g, ring[(k + 1) % N], ring[k], ctr);
    }
    assert_int_equal(cvr_raster_polygon(h.r, N, ring), CVR_OK);
    cvr_raster_flush(g.r);
    cvr_raster_flush(h.r);
    int covered = 0;
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++) {
            assert_true(px(&g, i, j)[0] <= 1);
            assert_true(px(&h, i, j)[0] <= 1);
            assert_int_equal(px(&g, i, j)[0], px(&h, i, j)[0]);
            covered += px(&g, i, j)[0];
        }
    assert_true(covered > 2000);
    rig_close(&g);
    rig_close(&h);
}

/* Random triangles (including clipped and huge ones) against the oracle. */
static void test_coverage_oracle(void **state)
{
    (void)state;
    const int W = 37, H = 29;
    rng = 77;
    for (int n = 0; n < 400; n++) {
        rig g;
        rig_open(&g, W, H, CVR_FB_U8, 1 + (n % 3));
        cvr_raster_blend(g.r, CVR_BF_ONE, CVR_BF_ONE);
        double span = (n % 4 == 0) ? 200 : (n % 4 == 1 ? 8 : 45);
        cvr_vertex v[3];
        for (int k = 0; k < 3; k++) {
            double x = (unit() * 1.6 - 0.3) * W, y = (unit() * 1.6 - 0.3) * H;
            if (k) { x = v[0].x + (unit() - 0.5) * span; y = v[0].y + (unit() - 0.5) * span; }
            if (n % 5 == 0) { x = floor(x) + 0.5; y = floor(y * 2) * 0.5; } /* on centres / half pixels */
            v[k] = V(x, y, 1.0 / 255, 0, 0, 0);
        }
        tri(&g, v[0], v[1], v[2]);
        cvr_raster_flush(g.r);
        for (int j = 0; j < H; j++)
            for (int i = 0; i < W; i++)
                if (px(&g, i, j)[0] != oracle_covers(&v[0], &v[1], &v[2], i, j))
                    fail_msg("triangle %d pixel (%d,%d): %d vs oracle", n, i, j, px(&g, i, j)[0]);
        rig_close(&g);
    }
}

/* R8 worked by hand: the square with corners on pixel centres (0.5,0.5)-(3.5,3.5) covers the
 * centres on its left and top edges, not those on its right and bottom edges. */
static void test_fill_rule_cases(void **state)
{
    (void)state;
    rig g;
    rig_open(&g, 6, 6, CVR_FB_U8, 1);
    cvr_raster_blend(g.r, CVR_BF_ONE, CVR_BF_ONE);
    const double c = 1.0 / 255;
    tri(&g, V(0.5, 0.5, c, c, c, c), V(3.5, 0.5, c, c, c, c), V(3.5, 3.5, c, c, c, c));
    tri(&g, V(0.5, 0.5, c, c, c, c), V(3.5, 3.5, c, c, c, c), V(0.5, 3.5, c, c, c, c));
    cvr_raster_flush(g.r);
    for (int j = 0; j < 6; j++)
        for (int i = 0; i < 6; i++) {
            int want = (i >= 0 && i <= 2 && j >= 1 && j <= 3);
            assert_int_equal(px(&g, i, j)[0], want);
        }
    /* right triangle (0,0) (4,0) (0,4): hypotenuse centres (i + j = 3) belong to the other half */
    cvr_fb_clear(g.fb, 0, 0, 0, 0);
    tri(&g, V(0, 0, c, c, c, c), V(4, 0, c, c, c, c), V(0, 4, c, c, c, c));
    cvr_raster_flush(g.r);
    int n = 0;
    for (int j = 0; j < 6; j++)
        for (int i = 0; i < 6; i++) {
            assert_int_equal(px(&g, i, j)[0], i + j <= 2);
            n += px(&g, i, j)[0];
        }
    assert_int_equal(n, 6);
    cvr_raster_stats last;
    cvr_raster_get_stats(g.r, &last, NULL);
    assert_int_equal(last.fragments, 6);
    rig_close(&g);
}

static void test_degenerate_and_guard_band(void **state)
{
    (void)state;
    rig g;
    rig_open(&g, 16, 16, CVR_FB_BOTH, 1);
    cvr_raster_blend(g.r, CVR_BF_ONE, CVR_BF_ONE);
    /* collinear, repeated, snapping to one point: no fragments */
    tri(&g, V(1, 1, 1, 1, 1, 1), V(5, 5, 1, 1, 1, 1), V(9, 9, 1, 1, 1, 1));
    tri(&g, V(3, 3, 1, 1, 1, 1), V(3, 3, 1, 1, 1, 1), V(8, 1, 1, 1, 1, 1));
    tri(&g, V(4.5, 4.5, 1, 1, 1, 1), V(4.5001, 4.5, 1, 1, 1, 1), V(4.5, 4.5001, 1, 1, 1, 1));
    cvr_vertex q[4] = {V(2, 2, 1, 1, 1, 1), V(2, 2, 1, 1, 1, 1), V(2, 2, 1, 1, 1, 1), V(2, 2, 1, 1, 1, 1)};
    assert_int_equal(cvr_raster_quad(g.r, q), CVR_OK);
    /* entirely outside the viewport */
    tri(&g, V(-10, -10, 1, 1, 1, 1), V(-2, -10, 1, 1, 1, 1), V(-5, -3, 1, 1, 1, 1));
    tri(&g, V(20, 1, 1, 1, 1, 1), V(30, 1, 1, 1, 1, 1), V(25, 9, 1, 1, 1, 1));
    assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
    cvr_raster_stats last;
    cvr_raster_get_stats(g.r, &last, NULL);
    assert_int_equal(last.fragments, 0);
    assert_int_equal(last.primitives, 6);
    assert_int_equal(last.dropped, 0);
    /* non-finite and beyond the guard band (R3): dropped, counted, nothing drawn */
    double bad[] = {NAN, INFINITY, -INFINITY, 1048577.0, -3e9, 1e30};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        tri(&g, V(bad[k], 1, 1, 1, 1, 1), V(5, 5, 1, 1, 1, 1), V(1, 9, 1, 1, 1, 1));
        cvr_vertex p = V(2, bad[k], 1, 1, 1, 1);
        assert_int_equal(cvr_raster_point(g.r, &p), CVR_OK);
        cvr_vertex l0 = V(1, 1, 1, 1, 1, 1), l1 = V(bad[k], bad[k], 1, 1, 1, 1);
        assert_int_equal(cvr_raster_line(g.r, &l0, &l1), CVR_OK);
    }
    cvr_vertex pc[3] = {V(1, 1, NAN, 1, 1, 1), V(9, 1, 1, 1, 1, 1), V(1, 9, 1, 1, 1, 1)};
    assert_int_equal(cvr_raster_polygon(g.r, 3, pc), CVR_OK);
    assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
    cvr_raster_get_stats(g.r, &last, NULL);
    assert_int_equal(last.fragments, 0);
    assert_int_equal(last.dropped, 6 * 3 + 1);
    /* the largest allowed coordinates: two triangles tiling a square of side 2^21 */
    const double M = 1048576.0, c = 1.0 / 255;
    tri(&g, V(-M, -M, c, c, c, c), V(M, -M, c, c, c, c), V(M, M, c, c, c, c));
    tri(&g, V(-M, -M, c, c, c, c), V(M, M, c, c, c, c), V(-M, M, c, c, c, c));
    assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
    count_check_all_ones(&g, 16, 16);
    cvr_raster_stats total;
    cvr_raster_get_stats(g.r, &last, &total);
    assert_int_equal(last.fragments, 256);
    assert_int_equal(total.dropped, 19);
    assert_int_equal(total.primitives, 6 + 19 + 2);
    rig_close(&g);
}

/* Gouraud (R6): a mesh whose vertices sit on pixel centres, random 8-bit colours per vertex,
 * blend (ONE, ZERO): each vertex pixel shows exactly its vertex colour; every fragment is
 * within 1 of the exact plane value of its triangle, and equal to round-half-up of it unless
 * that is within 1/64 of a tie. */
static void test_gouraud_vertices_and_oracle(void **state)
{
    (void)state;
    const int W = 50, H = 41, S = 5;
    rng = 1234;
    int nx = W / S + 3, ny = H / S + 3;
    double cols[20][20][4];
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++)
            for (int c = 0; c < 4; c++) cols[j][i][c] = (next() % 256) / 255.0;
    for (int pass = 0; pass < 2; pass++) {
        rig g;
        rig_open(&g, W, H, CVR_FB_U8, 1);
        if (pass) cvr__raster_debug(g.r, CVR__DBG_SPAN_EVAL); /* R6b path for every triangle */
        double cx[20], cy[20]; /* the mesh extends beyond the viewport on every side */
        for (int i = 0; i < nx; i++) cx[i] = (i - 1) * S + 0.5 - (i % 3);
        for (int j = 0; j < ny; j++) cy[j] = (j - 1) * S + 0.5 - (j % 2) * 2;
        int *owner = calloc((size_t)W * H, sizeof *owner);
        cvr_vertex tris[1000][3];
        int nt = 0;
        for (int j = 0; j + 1 < ny; j++)
            for (int i = 0; i + 1 < nx; i++) {
                double *c00 = cols[j][i], *c10 = cols[j][i + 1], *c01 = cols[j + 1][i], *c11 = cols[j + 1][i + 1];
                cvr_vertex a = V(cx[i], cy[j], c00[0], c00[1], c00[2], c00[3]);
                cvr_vertex b = V(cx[i + 1], cy[j], c10[0], c10[1], c10[2], c10[3]);
                cvr_vertex d = V(cx[i], cy[j + 1], c01[0], c01[1], c01[2], c01[3]);
                cvr_vertex e = V(cx[i + 1], cy[j + 1], c11[0], c11[1], c11[2], c11[3]);
                tris[nt][0] = a; tris[nt][1] = b; tris[nt][2] = e; nt++;
                tris[nt][0] = a; tris[nt][1] = e; tris[nt][2] = d; nt++;
            }
        for (int t = 0; t < nt; t++) tri(&g, tris[t][0], tris[t][1], tris[t][2]);
        cvr_raster_flush(g.r);
        /* vertex pixels */
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++) {
                int pi = (int)floor(cx[i]), pj = (int)floor(cy[j]);
                /* interior vertices only: a mesh-boundary vertex's centre may lie on an excluded edge */
                if (pi < 0 || pj < 0 || pi >= W || pj >= H || i == 0 || j == 0 || i == nx - 1 || j == ny - 1) continue;
                for (int c = 0; c < 4; c++)
                    if (px(&g, pi, pj)[c] != (int)floor(cols[j][i][c] * 255 + 0.5))
                        fail_msg("pass %d vertex (%d,%d) channel %d: %d vs %d", pass, i, j, c, px(&g, pi, pj)[c],
                                 (int)floor(cols[j][i][c] * 255 + 0.5));
            }
        /* oracle */
        int exact = 0, total = 0;
        for (int t = 0; t < nt; t++)
            for (int pj = 0; pj < H; pj++)
                for (int pi = 0; pi < W; pi++) {
                    const cvr_vertex *v = tris[t];
                    if (!oracle_covers(&v[0], &v[1], &v[2], pi, pj)) continue;
                    owner[pj * W + pi]++;
                    double x = pi + 0.5, y = pj + 0.5;
                    double X0 = osnap(v[0].x) / 256.0, Y0 = osnap(v[0].y) / 256.0, X1 = osnap(v[1].x) / 256.0,
                           Y1 = osnap(v[1].y) / 256.0, X2 = osnap(v[2].x) / 256.0, Y2 = osnap(v[2].y) / 256.0;
                    double A = (X1 - X0) * (Y2 - Y0) - (X2 - X0) * (Y1 - Y0);
                    double w1 = ((x - X0) * (Y2 - Y0) - (X2 - X0) * (y - Y0)) / A;
                    double w2 = ((X1 - X0) * (y - Y0) - (x - X0) * (Y1 - Y0)) / A;
                    double w0 = 1 - w1 - w2;
                    const float *cv[3] = {&v[0].r, &v[1].r, &v[2].r};
                    for (int c = 0; c < 4; c++) {
                        double q0 = floor(cv[0][c] * 255.0 + 0.5), q1 = floor(cv[1][c] * 255.0 + 0.5),
                               q2 = floor(cv[2][c] * 255.0 + 0.5);
                        double val = q0 * w0 + q1 * w1 + q2 * w2;
                        int got = px(&g, pi, pj)[c];
                        assert_true(fabs(got - val) <= 0.5 + 1.0 / 256);
                        double frac = val + 0.5 - floor(val + 0.5);
                        if (frac > 1.0 / 64 && frac < 1 - 1.0 / 64) {
                            assert_int_equal(got, (int)floor(val + 0.5));
                            exact++;
                        }
                        total++;
                    }
                }
        for (int k = 0; k < W * H; k++) assert_int_equal(owner[k], 1);
        assert_true(exact > total * 9 / 10);
        free(owner);
        rig_close(&g);
    }
}

/* Exact plane value of channel c (8-bit vertex values) at the centre of pixel (i, j). */
static double oracle_value(const cvr_vertex *v, int i, int j, int c)
{
    double X0 = osnap(v[0].x) / 256.0, Y0 = osnap(v[0].y) / 256.0, X1 = osnap(v[1].x) / 256.0,
           Y1 = osnap(v[1].y) / 256.0, X2 = osnap(v[2].x) / 256.0, Y2 = osnap(v[2].y) / 256.0;
    double x = i + 0.5, y = j + 0.5;
    double A = (X1 - X0) * (Y2 - Y0) - (X2 - X0) * (Y1 - Y0);
    double w1 = ((x - X0) * (Y2 - Y0) - (X2 - X0) * (y - Y0)) / A;
    double w2 = ((X1 - X0) * (y - Y0) - (x - X0) * (Y1 - Y0)) / A;
    const float *cv[3] = {&v[0].r, &v[1].r, &v[2].r};
    double q[3];
    for (int k = 0; k < 3; k++) q[k] = floor(cv[k][c] * 255.0 + 0.5);
    return q[0] * (1 - w1 - w2) + q[1] * w1 + q[2] * w2;
}

/* Slivers with a full colour change across a width of a few 1/256 pixel. The long diagonal
 * one is too steep for incremental planes (R6b: per-span convex combinations). Every
 * fragment is within 1/2 (+ rounding) of the exact plane, never outside the vertex range. */
static void test_steep_slivers(void **state)
{
    (void)state;
    struct { int w, h; cvr_vertex v[3]; int min_frags; } cs[] = {
        {64, 8, {V(2.0, 3.5 - 1.0 / 256, 0, 0.2, 1, 1), V(62.0, 3.5 - 1.0 / 256, 0, 0.4, 1, 1), V(2.0, 3.5 + 1.0 / 256, 1, 0.6, 0, 1)}, 29},
        {1500, 1500, {V(0.3, 0.3, 0, 0, 1, 1), V(1400.6, 1399.9, 0, 1, 1, 0), V(0.3, 0.3 + 1.0 / 256, 1, 0, 0, 0.5)}, 3},
    };
    for (size_t n = 0; n < sizeof cs / sizeof cs[0]; n++) {
        rig g;
        rig_open(&g, cs[n].w, cs[n].h, CVR_FB_U8, 2);
        cvr_fb_clear(g.fb, 0.5f, 0.5f, 0.5f, 0.5f);
        tri(&g, cs[n].v[0], cs[n].v[1], cs[n].v[2]);
        cvr_raster_flush(g.r);
        cvr_raster_stats last;
        cvr_raster_get_stats(g.r, &last, NULL);
        if (last.fragments < (uint64_t)cs[n].min_frags) fail_msg("case %zu: %llu fragments", n, (unsigned long long)last.fragments);
        uint64_t seen = 0;
        for (int j = 0; j < cs[n].h; j++)
            for (int i = 0; i < cs[n].w; i++) {
                if (!oracle_covers(&cs[n].v[0], &cs[n].v[1], &cs[n].v[2], i, j)) continue;
                seen++;
                for (int c = 0; c < 4; c++) {
                    double val = oracle_value(cs[n].v, i, j, c);
                    if (!(fabs(px(&g, i, j)[c] - val) <= 0.5 + 1.0 / 256))
                        fail_msg("case %zu pixel (%d,%d) channel %d: %d vs exact %.4f", n, i, j, c, px(&g, i, j)[c], val);
                }
            }
        assert_int_equal(seen, last.fragments);
        rig_close(&g);
    }
}

/* R6d + R17 on an exactly representable ramp: red = i + 1/2 at pixel i. Without dithering
 * floor(i + 1/2 + 1/2) = i + 1; with it floor(i + 1/2 + (2B+1)/32) = i + (B >= 8). */
static void test_rounding_and_dither(void **state)
{
    (void)state;
    for (int dith = 0; dith < 2; dith++) {
        rig g;
        rig_open(&g, 64, 8, CVR_FB_U8, 1);
        assert_int_equal(cvr_raster_dither(g.r, dith), CVR_OK);
        cvr_vertex q[4] = {V(0, -1, 0, 0.5, 0, 1), V(64, -1, 64.0 / 255, 0.5, 0, 1), V(64, 9, 64.0 / 255, 0.5, 0, 1),
                           V(0, 9, 0, 0.5, 0, 1)};
        assert_int_equal(cvr_raster_quad(g.r, q), CVR_OK);
        cvr_raster_flush(g.r);
        static const int B[4][4] = {{0, 8, 2, 10}, {12, 4, 14, 6}, {3, 11, 1, 9}, {15, 7, 13, 5}};
        for (int j = 0; j < 8; j++)
            for (int i = 0; i < 63; i++) {
                int want = dith ? i + (B[j & 3][i & 3] >= 8) : i + 1;
                if (i == 63) want = dith ? 63 : 64;
                assert_int_equal(px(&g, i, j)[0], want);
                assert_int_equal(px(&g, i, j)[1], 128); /* flat integer values are never dithered away */
                assert_int_equal(px(&g, i, j)[3], 255);
            }
        rig_close(&g);
    }
}

static void test_points_and_lines(void **state)
{
    (void)state;
    rig g;
    rig_open(&g, 12, 10, CVR_FB_BOTH, 1);
    cvr_raster_blend(g.r, CVR_BF_ONE, CVR_BF_ONE);
    const double c = 1.0 / 255;
    /* R19: floor of the snapped position; off-screen points are clipped */
    cvr_vertex p[] = {V(3.99, 2.0, 1, 0, 0, 1), V(3.999999, 5.0, 1, 0, 0, 1), V(-0.2, 1, 1, 0, 0, 1), V(12.0, 1, 1, 0, 0, 1)};
    for (int k = 0; k < 4; k++) assert_int_equal(cvr_raster_point(g.r, &p[k]), CVR_OK);
    cvr_raster_flush(g.r);
    assert_int_equal(px(&g, 3, 2)[0], 255);
    assert_int_equal(px(&g, 4, 5)[0], 255); /* 3.999999 snaps to 4 */
    cvr_raster_stats last;
    cvr_raster_get_stats(g.r, &last, NULL);
    assert_int_equal(last.fragments, 2);
    cvr_fb_clear(g.fb, 0, 0, 0, 0);
    /* R20: x-major, half-open [x0, x1): centres 0.5 .. 4.5 */
    cvr_vertex a = V(0.5, 2.2, c, c, c, c), b = V(5.5, 2.2, c, c, c, c);
    assert_int_equal(cvr_raster_line(g.r, &a, &b), CVR_OK);
    cvr_raster_flush(g.r);
    for (int i = 0; i < 12; i++) assert_int_equal(px(&g, i, 2)[0], i <= 4);
    /* reversed direction: the same pixels */
    cvr_fb_clear(g.fb, 0, 0, 0, 0);
    assert_int_equal(cvr_raster_line(g.r, &b, &a), CVR_OK);
    cvr_raster_flush(g.r);
    for (int i = 0; i < 12; i++) assert_int_equal(px(&g, i, 2)[0], i <= 4);
    /* a monotone polyline: no pixel twice at the joints; x-major then y-major */
    cvr_fb_clear(g.fb, 0, 0, 0, 0);
    cvr_vertex l[4] = {V(0.5, 0.5, c, c, c, c), V(6.5, 3.2, c, c, c, c), V(7.1, 9.5, c, c, c, c), V(11.9, 9.9, c, c, c, c)};
    for (int k = 0; k < 3; k++) assert_int_equal(cvr_raster_line(g.r, &l[k], &l[k + 1]), CVR_OK);
    cvr_raster_flush(g.r);
    int n = 0;
    for (int j = 0; j < 10; j++)
        for (int i = 0; i < 12; i++) {
            assert_true(px(&g, i, j)[0] <= 1);
            n += px(&g, i, j)[0];
        }
    cvr_raster_get_stats(g.r, &last, NULL);
    assert_int_equal((uint64_t)n, last.fragments);
    assert_int_equal(n, 6 + 6 + 5); /* columns 0..5, rows 3..8, columns 7..11 of row 9 */
    /* y-major pixel choice: x = floor(x(cy)) */
    cvr_fb_clear(g.fb, 0, 0, 0, 0);
    cvr_vertex y0 = V(2.0, 0.5, 1, 1, 1, 1), y1 = V(4.0, 8.5, 1, 1, 1, 1);
    assert_int_equal(cvr_raster_line(g.r, &y0, &y1), CVR_OK);
    cvr_raster_flush(g.r);
    for (int j = 0; j < 8; j++) {
        int want = (int)floor(2.0 + 2.0 * (j + 0.5 - 0.5) / 8.0);
        assert_int_equal(px(&g, want, j)[0], 255);
    }
    /* colour along the line: endpoints' colours interpolated, exact at the start */
    cvr_fb_clear(g.fb, 0, 0, 0, 0);
    cvr_raster_blend(g.r, CVR_BF_ONE, CVR_BF_ZERO);
    cvr_vertex c0 = V(0.5, 7.5, 0, 1, 0, 1), c1 = V(10.5, 7.5, 100.0 / 255, 0, 0, 1);
    assert_int_equal(cvr_raster_line(g.r, &c0, &c1), CVR_OK);
    cvr_raster_flush(g.r);
    for (int i = 0; i < 10; i++) {
        assert_int_equal(px(&g, i, 7)[0], 10 * i);
        assert_int_equal(px(&g, i, 7)[1], (int)floor(255 - 25.5 * i + 0.5));
    }
    assert_int_equal(px(&g, 10, 7)[3], 0);
    /* zero-length line: nothing */
    cvr_raster_line(g.r, &c0, &c0);
    cvr_raster_flush(g.r);
    cvr_raster_get_stats(g.r, &last, NULL);
    assert_int_equal(last.fragments, 0);
    rig_close(&g);
}

/* Precision counters on constructed cases (R16). */
static void test_lost_counter(void **state)
{
    (void)state;
    /* (a) both buffers: 1000 layers of white at alpha 1/1024 over black on one pixel. The 8-bit
     * alpha is round(255/1024) = 0, so the 8-bit pixel never changes, while the float pixel
     * grows by a(1 - d) >= 3.6e-4 per layer (far above its ulp): all 1000 are lost. */
    for (int t = 1; t <= 2; t++) {
        rig g;
        rig_open(&g, 8, 8, CVR_FB_BOTH, t);
        cvr_raster_blend(g.r, CVR_BF_SA, CVR_BF_MSA);
        cvr_vertex p = V(3.5, 3.5, 1, 1, 1, 1.0 / 1024);
        for (int k = 0; k < 1000; k++) assert_int_equal(cvr_raster_point(g.r, &p), CVR_OK);
        cvr_raster_flush(g.r);
        cvr_raster_stats last;
        cvr_raster_get_stats(g.r, &last, NULL);
        assert_int_equal(last.fragments, 1000);
        assert_int_equal(last.lost, 1000);
        assert_int_equal(last.saturated, 0);
        assert_int_equal(px(&g, 3, 3)[0], 0);
        double want = 1 - pow(1 - 1.0 / 1024, 1000); /* 0.6233 */
        assert_true(fabs(cvr_fb_f32(g.fb)[4 * (3 * 8 + 3)] - want) < 1e-4);
        rig_close(&g);
    }
    /* (b) 8-bit only, ROUND: white at alpha 1/255 (8-bit 1) over black. Colour: P(255,1) = 1
     * and P(d,254) = round(d - d/255) = d for d <= 127, so the first 128 layers add 1 each;
     * at d = 128, P(128,254) = round(127.498) = 127 and the pixel stays at 128 while the exact
     * result 128.498 differs: the remaining 872 layers are lost. Drawn as tiny triangles
     * (fast kernel) and as points (reference path), and with the fast path disabled. */
    for (int mode = 0; mode < 3; mode++) {
        rig g;
        rig_open(&g, 8, 8, CVR_FB_U8, 1);
        if (mode == 2) cvr__raster_debug(g.r, CVR__DBG_REF_BLEND);
        cvr_raster_blend(g.r, CVR_BF_SA, CVR_BF_MSA);
        double a = 1.0 / 255;
        for (int k = 0; k < 1000; k++) {
            if (mode == 1) {
                cvr_vertex p = V(3.5, 3.5, 1, 1, 1, a);
                assert_int_equal(cvr_raster_point(g.r, &p), CVR_OK);
            } else {
                tri(&g, V(3.0, 3.0, 1, 1, 1, a), V(4.0, 3.0, 1, 1, 1, a), V(3.5, 4.0, 1, 1, 1, a));
            }
        }
        cvr_raster_flush(g.r);
        cvr_raster_stats last, total;
        cvr__raster_stats_raw(g.r, &last, &total);
        assert_int_equal(last.fragments, 1000);
        assert_int_equal(px(&g, 3, 3)[0], 128);
        assert_int_equal(px(&g, 3, 3)[3], 0);
        assert_int_equal(last.lost, 872);
        assert_int_equal(total.lost, 872);
        rig_close(&g);
    }
}

static void test_saturated_counter(void **state)
{
    (void)state;
    rig g;
    rig_open(&g, 10, 10, CVR_FB_U8, 2);
    cvr_raster_blend(g.r, CVR_BF_ONE, CVR_BF_ONE);
    cvr_vertex q[4] = {V(0, 0, 0.6, 0, 0, 0), V(10, 0, 0.6, 0, 0, 0), V(10, 10, 0.6, 0, 0, 0), V(0, 10, 0.6, 0, 0, 0)};
    assert_int_equal(cvr_raster_quad(g.r, q), CVR_OK);
    cvr_raster_flush(g.r);
    cvr_raster_stats last;
    cvr_raster_get_stats(g.r, &last, NULL);
    assert_int_equal(last.fragments, 100);
    assert_int_equal(last.saturated, 0);
    assert_int_equal(cvr_raster_quad(g.r, q), CVR_OK); /* 153 + 153 > 255 */
    cvr_raster_flush(g.r);
    cvr_raster_get_stats(g.r, &last, NULL);
    assert_int_equal(last.saturated, 100);
    assert_int_equal(px(&g, 5, 5)[0], 255);
    /* SA/MSA never saturates */
    cvr_raster_blend(g.r, CVR_BF_SA, CVR_BF_MSA);
    cvr_vertex w[4] = {V(0, 0, 1, 1, 1, 0.7), V(10, 0, 1, 1, 1, 0.9), V(10, 10, 1, 1, 1, 1), V(0, 10, 1, 1, 1, 0.3)};
    for (int k = 0; k < 10; k++) assert_int_equal(cvr_raster_quad(g.r, w), CVR_OK);
    cvr_raster_flush(g.r);
    cvr_raster_get_stats(g.r, &last, NULL);
    assert_int_equal(last.saturated, 0);
    assert_int_equal(last.fragments, 1000);
    rig_close(&g);
}

/* A mixed scene: random triangles of all sizes, quads, lines, points, state changes. */
static void draw_scene(rig *g, unsigned seed, int fast_modes_only)
{
    rng = 0xABCDEF12345ull + seed;
    static const int pairs[][2] = {{CVR_BF_SA, CVR_BF_MSA}, {CVR_BF_ONE, CVR_BF_ONE}, {CVR_BF_SC, CVR_BF_MDA},
                                   {CVR_BF_DA, CVR_BF_ONE}, {CVR_BF_MDC, CVR_BF_SA}, {CVR_BF_ONE, CVR_BF_ZERO}};
    for (int n = 0; n < 1500; n++) {
        if (n % 97 == 0) {
            int k = (int)(next() % (fast_modes_only ? 2 : 6));
            cvr_raster_blend(g->r, (cvr_blend_factor)pairs[k][0], (cvr_blend_factor)pairs[k][1]);
            cvr_raster_product_rule(g->r, (next() & 1) ? CVR_PRODUCT_TRUNC : CVR_PRODUCT_ROUND);
            if (!fast_modes_only) cvr_raster_dither(g->r, (int)(next() & 1));
        }
        double s = (n % 50 == 0) ? 300 : ((n % 7 == 0) ? 40 : 6);
        double x = unit() * 220 - 10, y = unit() * 170 - 10;
        cvr_vertex v[4];
        double amax = (n % 3 == 0) ? 0.03 : 1.0; /* faint layers: lost fragments */
        for (int k = 0; k < 4; k++)
            v[k] = V(x + (unit() - 0.5) * s, y + (unit() - 0.5) * s, unit(), unit(), unit(), unit() * amax);
        int kind = (int)(next() % 10);
        if (kind < 7) tri(g, v[0], v[1], v[2]);
        else if (kind == 7) cvr_raster_polygon(g->r, 3, v);
        else if (kind == 8 && !fast_modes_only) cvr_raster_line(g->r, &v[0], &v[1]);
        else if (!fast_modes_only) cvr_raster_point(g->r, &v[0]);
    }
}

static uint64_t fnv(const void *p, size_t n)
{
    const uint8_t *b = p;
    uint64_t h = 1469598103934665603ull;
    for (size_t i = 0; i < n; i++) h = (h ^ b[i]) * 1099511628211ull;
    return h;
}

static void test_thread_invariance(void **state)
{
    (void)state;
    const int W = 203, H = 151;
    for (int m = 0; m < 2; m++) {
        cvr_fb_mode mode = m ? CVR_FB_BOTH : CVR_FB_U8;
        uint64_t h8 = 0, hf = 0;
        cvr_raster_stats s0;
        static const int th[] = {1, 2, 3, 7};
        for (int k = 0; k < 4; k++) {
            rig g;
            rig_open(&g, W, H, mode, th[k]);
            cvr_fb_clear(g.fb, 0.1f, 0.2f, 0.3f, 0.4f);
            draw_scene(&g, 5, 0);
            assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
            draw_scene(&g, 6, 0); /* a second draw on top */
            assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
            cvr_raster_stats tot;
            cvr__raster_stats_raw(g.r, NULL, &tot);
            uint64_t a = fnv(cvr_fb_u8(g.fb), (size_t)W * H * 4);
            uint64_t b = m ? fnv(cvr_fb_f32(g.fb), (size_t)W * H * 16) : 0;
            if (k == 0) {
                h8 = a;
                hf = b;
                s0 = tot;
                assert_true(tot.fragments > 100000);
                assert_true(tot.saturated > 0);
            } else {
                assert_true(a == h8);
                assert_true(b == hf);
                assert_memory_equal(&tot, &s0, sizeof tot);
            }
            rig_close(&g);
        }
    }
}

/* P1-P3 (raster.c): the persistent pool. Many flushes (tiny ones drawn on the caller, large
 * ones whose chunks go round the ring several times), a thread-count change with chunks in
 * flight and both pool modes give the image and counters of one thread, bit for bit; destroy
 * with chunks in flight and commands queued is clean (sanitizers). */
static void pool_sequence(rig *g, int t2)
{
    draw_scene(g, 11, 0);
    assert_int_equal(cvr_raster_flush(g->r), CVR_OK);
    for (int k = 0; k < 3; k++) { /* tiny flushes */
        tri(g, V(3 + k, 3, 0.5, 0.5, 0.5, 0.5), V(40, 5, 0.2, 0.9, 0.1, 0.7), V(9, 30 + k, 1, 0, 0.3, 0.4));
        assert_int_equal(cvr_raster_flush(g->r), CVR_OK);
    }
    for (unsigned k = 0; k < 12; k++) draw_scene(g, 20 + k, 0); /* 18000 commands, no flush */
    assert_int_equal(cvr_raster_threads(g->r, t2), CVR_OK);    /* with chunks in flight */
    for (unsigned k = 0; k < 2; k++) draw_scene(g, 40 + k, 0);
    assert_int_equal(cvr_raster_flush(g->r), CVR_OK);
}

static void test_pool_flushes(void **state)
{
    (void)state;
    const int W = 203, H = 151;
    for (int m = 0; m < 2; m++) {
        cvr_fb_mode mode = m ? CVR_FB_BOTH : CVR_FB_U8;
        uint64_t h8 = 0, hf = 0;
        cvr_raster_stats s0;
        static const struct { int t, t2; unsigned dbg; } cf[] = {
            {1, 1, 0}, {2, 2, 0}, {2, 3, CVR__DBG_POOL_ALL}, {3, 1, 0}, {4, 2, 0}, {1, 4, CVR__DBG_POOL_ALL}};
        /* T1: six configurations; under make tsan (CVR_TEST_THIN) the reference, 2 -> 3 threads with
         * every chunk pooled and 1 -> 4 (0, 2, 5) */
        for (int k = 0; k < 6; k += tu_thin() > 1 ? (k == 0 ? 2 : 3) : 1) {
            rig g;
            rig_open(&g, W, H, mode, cf[k].t);
            cvr__raster_debug(g.r, cf[k].dbg);
            cvr_fb_clear(g.fb, 0.1f, 0.2f, 0.3f, 0.4f);
            pool_sequence(&g, cf[k].t2);
            cvr_raster_stats tot;
            cvr__raster_stats_raw(g.r, NULL, &tot);
            uint64_t a = fnv(cvr_fb_u8(g.fb), (size_t)W * H * 4);
            uint64_t b = m ? fnv(cvr_fb_f32(g.fb), (size_t)W * H * 16) : 0;
            if (k == 0) {
                h8 = a;
                hf = b;
                s0 = tot;
                assert_true(tot.fragments > 500000);
                assert_int_equal(tot.primitives, 15 * 1500 + 3);
            } else {
                assert_true(a == h8);
                assert_true(b == hf);
                assert_memory_equal(&tot, &s0, sizeof tot);
            }
            rig_close(&g);
        }
    }
    /* destroy with work pending: chunks in flight and queued commands */
    for (int t = 1; t <= 4; t++) {
        rig g;
        rig_open(&g, W, H, CVR_FB_U8, t);
        cvr__raster_debug(g.r, t == 3 ? CVR__DBG_POOL_ALL : 0);
        for (unsigned k = 0; k < 7; k++) draw_scene(&g, 50 + k, 0);
        if (t == 4) assert_int_equal(cvr_raster_threads(g.r, 2), CVR_OK);
        rig_close(&g);
    }
}

/* R18: the specialised kernels against the reference path, bytes and counters. */
static void test_fast_paths_equal_reference(void **state)
{
    (void)state;
    const int W = 190, H = 140;
    for (unsigned seed = 0; seed < 4; seed++) {
        uint64_t h[4];
        cvr_raster_stats st[4];
        for (int ref = 0; ref < 4; ref++) { /* fast (AVX2 where run), reference, scalar kernels, SSE2 (R27) */
            static const unsigned dbg[4] = {0, CVR__DBG_REF_BLEND, CVR__DBG_SCALAR_KERNEL, CVR__DBG_NO_AVX2};
            rig g;
            rig_open(&g, W, H, CVR_FB_U8, 1);
            if (ref) cvr__raster_debug(g.r, dbg[ref]);
            cvr_fb_clear(g.fb, 0.3f, 0.0f, 0.9f, 0.0f); /* destination alpha 0: faint layers can be lost */
            draw_scene(&g, 100 + seed, 1);
            assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
            cvr__raster_stats_raw(g.r, &st[ref], NULL);
            h[ref] = fnv(cvr_fb_u8(g.fb), (size_t)W * H * 4);
            rig_close(&g);
        }
        print_message("seed %u: fragments %llu lost %llu saturated %llu\n", seed, (unsigned long long)st[0].fragments,
                      (unsigned long long)st[0].lost, (unsigned long long)st[0].saturated);
        assert_true(h[0] == h[1]);
        assert_true(h[2] == h[1]);
        assert_true(h[3] == h[1]);
        assert_memory_equal(&st[0], &st[1], sizeof st[0]);
        assert_memory_equal(&st[2], &st[1], sizeof st[0]);
        assert_memory_equal(&st[3], &st[1], sizeof st[0]);
        assert_true(st[0].lost > 0);
    }
}

/* R22, R7d: the SSE2 kernels and the SIMD coverage test against the scalar code and the
 * reference blend, per blend path, on triangles from 1 to 200 pixels across with steep colour
 * ramps in both directions (lane steps of either sign, values crossing every 8-bit boundary),
 * many spans of odd and even length. */
static void test_simd_kernels_equal_scalar(void **state)
{
    (void)state;
    const int W = 233, H = 181;
    static const int modes[][3] = {{CVR_BF_SA, CVR_BF_MSA, CVR_PRODUCT_ROUND},
                                   {CVR_BF_SA, CVR_BF_MSA, CVR_PRODUCT_TRUNC},
                                   {CVR_BF_ONE, CVR_BF_ONE, CVR_PRODUCT_ROUND}};
    for (int m = 0; m < 3; m++) {
        uint64_t h[4];
        cvr_raster_stats st[4];
        for (int ref = 0; ref < 4; ref++) { /* fast, scalar kernels, reference, SSE2 without AVX2 (R27) */
            static const unsigned dbg[4] = {0, CVR__DBG_SCALAR_KERNEL,
                                            CVR__DBG_REF_BLEND | CVR__DBG_REF_SPAN | CVR__DBG_QUEUE_ALL, CVR__DBG_NO_AVX2};
            rig g;
            rig_open(&g, W, H, CVR_FB_U8, 1);
            if (ref) cvr__raster_debug(g.r, dbg[ref]);
            cvr_fb_clear(g.fb, 0.5f, 0.25f, 0.75f, 0.0f);
            cvr_raster_blend(g.r, (cvr_blend_factor)modes[m][0], (cvr_blend_factor)modes[m][1]);
            cvr_raster_product_rule(g.r, (cvr_product_rule)modes[m][2]);
            rng = 0x51D0ull + (uint64_t)m;
            for (int n = 0; n < 6000; n++) {
                double s = n % 13 == 0 ? 200 : (n % 3 == 0 ? 30 : 1 + 9 * unit());
                double x = unit() * W, y = unit() * H;
                cvr_vertex v[3];
                for (int k = 0; k < 3; k++) {
                    double a = m == 2 ? 0.2 * unit() : (n % 4 == 0 ? 0.02 * unit() : unit());
                    v[k] = V(x + (unit() - 0.5) * s, y + (unit() - 0.5) * s * (n % 5 == 0 ? 0.05 : 1), k == 0,
                             unit(), k == 2, a);
                }
                tri(&g, v[0], v[1], v[2]);
            }
            assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
            cvr__raster_stats_raw(g.r, &st[ref], NULL);
            h[ref] = fnv(cvr_fb_u8(g.fb), (size_t)W * H * 4);
            rig_close(&g);
        }
        print_message("mode %d: fragments %llu lost %llu saturated %llu\n", m, (unsigned long long)st[0].fragments, (unsigned long long)st[0].lost, (unsigned long long)st[0].saturated);
        assert_true(st[0].fragments > 100000);
        if (m == 0) assert_true(st[0].lost > 100); /* (truncation always moves a non-zero pixel) */
        if (m == 2) assert_true(st[0].saturated > 1000);
        for (int ref = 1; ref < 4; ref++) {
            assert_true(h[0] == h[ref]);
            assert_memory_equal(&st[0], &st[ref], sizeof st[0]);
        }
    }
}

/* A scene like the methods draw: a warped quad mesh of small cells (many slivers, shared edges,
 * horizontal and vertical edges on the sub-pixel grid), some cells seen edge-on, blended. */
static void draw_mesh(rig *g, unsigned seed, double cell)
{
    rng = 0x5DEECE66Dull + seed;
    cvr_raster_blend(g->r, (seed & 1) ? CVR_BF_ONE : CVR_BF_SA, (seed & 1) ? CVR_BF_ONE : CVR_BF_MSA);
    const int n = 40;
    static cvr_vertex grid[41][41];
    for (int a = 0; a <= n; a++)
        for (int b = 0; b <= n; b++) {
            double x = 5 + a * cell + 0.3 * cell * sin(0.7 * b + seed), y = 3 + b * cell * (0.2 + 0.8 * (a % 7) / 6.0);
            if (a % 5 == 0) x = floor(x * 2) / 2; /* on the half grid: edges through pixel centres */
            grid[a][b] = V(x, y, unit(), unit(), unit(), 0.02 + 0.5 * unit());
        }
    for (int a = 0; a < n; a++)
        for (int b = 0; b < n; b++) {
            cvr_vertex q[4] = {grid[a][b], grid[a + 1][b], grid[a + 1][b + 1], grid[a][b + 1]};
            assert_int_equal(cvr_raster_quad(g->r, q), CVR_OK);
        }
}

/* R7c, R6, R8: the span walker, the queue-time plane setup (cvr__tri_planes) and the test that
 * skips tiny triangles covering no pixel centre give the same bytes and counters as the
 * reference (every pixel of the box tested, cvr__tri_planes_ref, every triangle queued), for
 * both buffers, every blend path and several thread counts. */
static void test_fast_traversal_equals_reference(void **state)
{
    (void)state;
    static const cvr_fb_mode modes[] = {CVR_FB_U8, CVR_FB_F32, CVR_FB_BOTH};
    static const int th[] = {1, 2, 3};
    for (int m = 0; m < 3; m++)
        for (int t = 0; t < 3; t++)
            for (unsigned seed = 0; seed < 3; seed++) {
                const int W = 97 + 31 * (int)seed, H = 83 + 17 * t;
                uint64_t h8[4] = {0, 0, 0, 0}, hf[4] = {0, 0, 0, 0};
                cvr_raster_stats st[4];
                for (int ref = 0; ref < 4; ref++) { /* fast, reference, the non-SSE2 paths (R7c, R22), SSE2 (R27) */
                    static const unsigned dbg[4] = {0, CVR__DBG_REF_SPAN | CVR__DBG_REF_SETUP | CVR__DBG_QUEUE_ALL,
                                                    CVR__DBG_SCALAR_KERNEL, CVR__DBG_NO_AVX2};
                    rig g;
                    rig_open(&g, W, H, modes[m], th[t]);
                    if (ref) cvr__raster_debug(g.r, dbg[ref]);
                    cvr_fb_clear(g.fb, 0.2f, 0.1f, 0.7f, 0.0f);
                    draw_scene(&g, 300 + seed + 7u * (unsigned)m, seed == 2);
                    assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
                    draw_mesh(&g, seed, 0.35 + 0.9 * seed);
                    assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
                    cvr_raster_get_stats(g.r, NULL, &st[ref]);
                    if (cvr_fb_u8(g.fb)) h8[ref] = fnv(cvr_fb_u8(g.fb), (size_t)W * H * 4);
                    if (cvr_fb_f32(g.fb)) hf[ref] = fnv(cvr_fb_f32(g.fb), (size_t)W * H * 16);
                    rig_close(&g);
                }
                assert_true(st[0].fragments > 1000);
                assert_true(h8[0] == h8[1] && h8[2] == h8[1] && h8[3] == h8[1]);
                assert_true(hf[0] == hf[1] && hf[2] == hf[1] && hf[3] == hf[1]);
                assert_memory_equal(&st[0], &st[1], sizeof st[0]);
                assert_memory_equal(&st[2], &st[1], sizeof st[0]);
                assert_memory_equal(&st[3], &st[1], sizeof st[0]);
            }
}

/* R6: cvr__tri_planes equals cvr__tri_planes_ref field for field on random set-up triangles:
 * small and huge, conditioned and not (steep slivers), boxes at any place. */
static void test_planes_equal_reference(void **state)
{
    (void)state;
    rng = 0xC0FFEE1234ull;
    int uncond = 0, steep = 0;
    const int avx2 = cvr__cpu_avx2();
    print_message("AVX2 paths (R27): %s\n", avx2 ? "tested" : "not run on this machine");
    for (int n = 0; n < 200000; n++) {
        cvr__op a, b;
        memset(&a, 0, sizeof a);
        int64_t span = (n % 4 == 0) ? ((int64_t)1 << 28) : ((n % 4 == 1) ? 20000 : 2000);
        int64_t cx = (int64_t)(next() % 4096) * 256, cy = (int64_t)(next() % 4096) * 256;
        int64_t X[3], Y[3];
        for (int k = 0; k < 3; k++) {
            X[k] = cx + (int64_t)(unit() * 2 * (double)span) - span;
            Y[k] = cy + (int64_t)(unit() * 2 * (double)span) - span;
        }
        if (n % 5 == 0) { /* sliver */
            X[2] = (X[0] + X[1]) / 2 + (int64_t)(next() % 3) - 1;
            Y[2] = (Y[0] + Y[1]) / 2 + (int64_t)(next() % 3) - 1;
        }
        int64_t a2 = (X[1] - X[0]) * (Y[2] - Y[0]) - (Y[1] - Y[0]) * (X[2] - X[0]);
        if (a2 == 0) continue;
        if (a2 < 0) {
            int64_t t = X[1]; X[1] = X[2]; X[2] = t;
            t = Y[1]; Y[1] = Y[2]; Y[2] = t;
        }
        for (int k = 0; k < 3; k++) {
            a.x[k] = (int32_t)X[k];
            a.y[k] = (int32_t)Y[k];
            for (int c = 0; c < 4; c++) a.c[k][c] = (uint8_t)(next() & 255);
        }
        /* R6e: flat channels (some or all) take the shortcut in cvr__tri_planes */
        unsigned flat = (n % 3 == 0) ? (unsigned)(next() & 15) : 0;
        for (int c = 0; c < 4; c++)
            if (flat >> c & 1) a.c[1][c] = a.c[2][c] = a.c[0][c];
        a.bx0 = (uint16_t)(next() % 8000);
        a.by0 = (uint16_t)(next() % 8000);
        a.bx1 = (uint16_t)(a.bx0 + next() % 300);
        a.by1 = (uint16_t)(a.by0 + next() % 300);
        a.kind = CVR__OP_TRI;
        cvr__op c = a;
        b = a;
        cvr__tri_planes(&a);
        cvr__tri_planes_ref(&b);
        cvr__tri_planes_scalar(&c); /* the path of builds without SSE2 */
        uncond += !a.conditioned;
        assert_memory_equal(&a, &b, sizeof a);
        assert_memory_equal(&c, &b, sizeof c);
        if (avx2) { /* R27 */
            cvr__op d = c;
            memset(d.a0f, 0x5A, sizeof d.a0f + sizeof d.gxf + sizeof d.gyf);
            d.conditioned = 0;
            cvr__tri_planes_avx2(&d);
            assert_memory_equal(&d, &b, sizeof d);
        }
    }
    assert_true(uncond > 100);
    /* R27's fallback: conditioned planes with a value of 2^51 or more (32.32), from slivers one
     * sub-pixel wide (a gradient near 2^48) whose box starts some pixels away */
    for (int n = 0; n < 64 && avx2; n++) {
        cvr__op a, b;
        memset(&a, 0, sizeof a);
        const int32_t x0 = 256 * (100 + n), y0 = 256 * (50 + n);
        a.x[0] = x0;
        a.y[0] = y0;
        a.x[1] = x0 + 1 + n % 3;
        a.y[1] = y0 + 12800;
        a.x[2] = x0;
        a.y[2] = y0 + 25600;
        for (int k = 0; k < 3; k++)
            for (int c = 0; c < 4; c++) a.c[k][c] = (uint8_t)(k == 1 ? 255 - 40 * c : 7 * c);
        a.bx0 = (uint16_t)(x0 / 256 - 4 - n % 29);
        a.by0 = (uint16_t)(y0 / 256);
        a.bx1 = (uint16_t)(a.bx0 + n % 5);
        a.by1 = (uint16_t)(a.by0 + 100);
        a.kind = CVR__OP_TRI;
        b = a;
        cvr__op d = a;
        cvr__tri_planes_ref(&b);
        cvr__tri_planes_avx2(&d);
        assert_memory_equal(&d, &b, sizeof d);
        steep += b.conditioned && llabs(b.a0f[0]) >= (int64_t)1 << 51;
    }
    if (avx2) assert_true(steep > 10);
}

/* R4b: the owners' band bits are the bands of cvr__band_owner, every band exactly one owner's. */
static void test_band_bits(void **state)
{
    (void)state;
    static cvr__job job[9];
    for (int n = 2; n <= 9; n++)
        for (int light0 = 0; light0 < 2; light0++) {
            const int nbands = CVR__FB_MAX >> CVR__BAND_SHIFT;
            for (int t = 0; t < n; t++) {
                memset(&job[t], 0, sizeof job[t]);
                job[t].t = t;
                job[t].nthreads = n;
                job[t].light0 = light0;
                cvr__job_bands(&job[t], nbands);
            }
            for (int b = 0; b < nbands; b++) {
                int owners = 0;
                for (int t = 0; t < n; t++) {
                    assert_int_equal(cvr__owns_band(&job[t], b), cvr__band_owner(&job[t], b) == t);
                    owners += cvr__owns_band(&job[t], b);
                }
                assert_int_equal(owners, 1);
            }
            for (int y0 = 0; y0 < 200; y0 += 7)
                for (int y1 = y0; y1 < y0 + 90; y1 += 5)
                    for (int t = 0; t < n; t++) {
                        int any = 0;
                        for (int j = y0; j <= y1; j++) any |= cvr__band_owner(&job[t], j >> CVR__BAND_SHIFT) == t;
                        assert_int_equal(cvr__owns_any(&job[t], y0, y1), any);
                        assert_int_equal(cvr__owns_row(&job[t], y1), cvr__band_owner(&job[t], y1 >> CVR__BAND_SHIFT) == t);
                    }
        }
}

/* R10b: cvr_raster_covers_none is 1 only for vertex sets whose primitives give no fragment:
 * random small polygons (many between pixel centres, some off the framebuffer, some crossing
 * its edges) drawn one by one, and bad input. */
static void test_covers_none(void **state)
{
    (void)state;
    rig g;
    rig_open(&g, 40, 30, CVR_FB_U8, 1);
    cvr_raster_blend(g.r, CVR_BF_ONE, CVR_BF_ONE);
    rng = 0xB0B0ull;
    int none = 0, some = 0;
    for (int n = 0; n < 20000; n++) {
        const double s = n % 3 == 0 ? 0.6 : (n % 3 == 1 ? 1.5 : 4.0);
        const double x = unit() * 50 - 5, y = unit() * 40 - 5;
        cvr_vertex v[4];
        for (int k = 0; k < 4; k++) v[k] = V(x + unit() * s, y + unit() * s, 1, 1, 1, 1);
        const int cn = cvr_raster_covers_none(g.r, 4, v);
        cvr_raster_stats st;
        assert_int_equal(cvr_raster_triangle(g.r, &v[0], &v[1], &v[2]), CVR_OK);
        assert_int_equal(cvr_raster_triangle(g.r, &v[1], &v[2], &v[3]), CVR_OK);
        assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
        cvr_raster_get_stats(g.r, &st, NULL);
        if (cn) assert_int_equal(st.fragments, 0);
        none += cn;
        some += st.fragments > 0;
    }
    assert_true(none > 2000 && some > 2000);
    cvr_vertex bad[2] = {V(1, 1, 1, 1, 1, 1), V(NAN, 1, 1, 1, 1, 1)};
    assert_int_equal(cvr_raster_covers_none(g.r, 2, bad), 0); /* dropped and counted, not culled */
    bad[1] = V(1.1, 1.1, 1, 1, 1, 1);
    assert_int_equal(cvr_raster_covers_none(g.r, 2, bad), 1); /* between the centres (0.5, 0.5), (1.5, 1.5) */
    assert_int_equal(cvr_raster_covers_none(g.r, 0, bad), 0);
    assert_int_equal(cvr_raster_covers_none(NULL, 2, bad), 0);
    assert_int_equal(cvr_raster_covers_none(g.r, 2, NULL), 0);
    rig_close(&g);
}

/* cvr_raster_mesh draws what cvr_raster_polygon draws for each of its polygons, in order: same
 * bytes and counters on random small meshes (fans of 3 to 6 vertices sharing vertices, some
 * with a non-finite vertex, some tiny); polygons of fewer than 3 vertices are skipped; errors. */
static void test_mesh_equals_polygons(void **state)
{
    (void)state;
    const int W = 61, H = 47;
    uint64_t h[4];
    cvr_raster_stats st[4];
    /* ways: 0 cvr_raster_mesh, 1 polygons, 2 prepared vertices (raster P6), 3 = 2 on 2 threads */
    for (int way = 0; way < 4; way++) {
        rig g;
        rig_open(&g, W, H, CVR_FB_BOTH, way == 3 ? 2 : 1);
        cvr_fb_clear(g.fb, 0.1f, 0.2f, 0.3f, 0.0f);
        cvr_raster_blend(g.r, CVR_BF_SA, CVR_BF_MSA);
        rng = 0x3E51ull;
        for (int m = 0; m < 3000; m++) {
            cvr_vertex v[12];
            const int nv = 4 + (int)(next() % 9);
            const double s = m % 4 == 0 ? 0.8 : 9.0, x = unit() * W, y = unit() * H;
            for (int k = 0; k < nv; k++) v[k] = V(x + unit() * s, y + unit() * s, unit(), unit(), unit(), unit());
            if (m % 17 == 0) v[next() % (unsigned)nv].x = NAN;
            uint8_t count[6], index[36];
            int np = 1 + (int)(next() % 6), ni = 0;
            for (int p = 0; p < np; p++) {
                count[p] = (uint8_t)(p == 2 ? 2 : 3 + next() % 4); /* one polygon too small to draw */
                for (int k = 0; k < count[p]; k++) index[ni++] = (uint8_t)(next() % (unsigned)nv);
            }
            if (way == 0) {
                assert_int_equal(cvr_raster_mesh(g.r, nv, v, np, count, index), CVR_OK);
            } else if (way >= 2) {
                cvr__pvert pv[12];
                const cvr__pvert *pp[12];
                cvr__raster_prepare(g.r, (size_t)nv, v, pv);
                for (int k = 0; k < nv; k++) pp[k] = &pv[nv - 1 - k];
                uint8_t rix[36]; /* the same mesh with its vertices in reverse order */
                for (int k = 0; k < ni; k++) rix[k] = (uint8_t)(nv - 1 - index[k]);
                assert_int_equal(cvr__raster_mesh_prepared(g.r, nv, pp, np, count, rix), CVR_OK);
            } else {
                const uint8_t *ix = index;
                for (int p = 0; p < np; p++) {
                    cvr_vertex pv[6];
                    for (int k = 0; k < count[p]; k++) pv[k] = v[ix[k]];
                    if (count[p] >= 3) assert_int_equal(cvr_raster_polygon(g.r, count[p], pv), CVR_OK);
                    ix += count[p];
                }
            }
        }
        assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
        cvr_raster_get_stats(g.r, &st[way], NULL);
        h[way] = fnv(cvr_fb_u8(g.fb), (size_t)W * H * 4) ^ fnv(cvr_fb_f32(g.fb), (size_t)W * H * 16);
        if (way == 0) {
            cvr_vertex v[3] = {V(1, 1, 1, 1, 1, 1), V(5, 1, 1, 1, 1, 1), V(1, 5, 1, 1, 1, 1)};
            uint8_t c3 = 3, bad[3] = {0, 1, 3};
            assert_int_equal(cvr_raster_mesh(g.r, 3, v, 1, &c3, bad), CVR_ERR_ARG);
            assert_non_null(strstr(cvr_ctx_errmsg(g.ctx), "vertex 3 of 3"));
            assert_int_equal(cvr_raster_mesh(g.r, 0, v, 1, &c3, bad), CVR_ERR_ARG);
            assert_int_equal(cvr_raster_mesh(g.r, CVR_MESH_MAX_VERTS + 1, v, 1, &c3, bad), CVR_ERR_ARG);
            assert_int_equal(cvr_raster_mesh(g.r, 3, NULL, 1, &c3, bad), CVR_ERR_ARG);
            assert_int_equal(cvr_raster_mesh(g.r, 3, v, 1, NULL, bad), CVR_ERR_ARG);
            assert_int_equal(cvr_raster_mesh(g.r, 3, v, 0, NULL, NULL), CVR_OK);
            assert_int_equal(cvr_raster_mesh(NULL, 3, v, 0, NULL, NULL), CVR_ERR_ARG);
        }
        if (way == 2) {
            cvr__pvert p3[3];
            const cvr__pvert *pp[3] = {&p3[0], &p3[1], NULL};
            uint8_t c3 = 3, bad[3] = {0, 1, 3};
            assert_int_equal(cvr__raster_mesh_prepared(g.r, 3, pp, 1, &c3, bad), CVR_ERR_ARG);
            assert_int_equal(cvr__raster_mesh_prepared(g.r, 3, NULL, 1, &c3, bad), CVR_ERR_ARG);
        }
        rig_close(&g);
    }
    assert_true(st[0].fragments > 10000 && st[0].dropped > 50);
    for (int way = 1; way < 4; way++) {
        assert_true(h[0] == h[way]);
        assert_memory_equal(&st[0], &st[way], sizeof st[0]);
    }
}

/* A triangle whose one or two candidate pixels have no covered centre is not queued; one that
 * covers its single candidate is drawn (R7, R8, fragments counted as before). */
static void test_tiny_triangles(void **state)
{
    (void)state;
    rig g;
    rig_open(&g, 16, 16, CVR_FB_U8, 1);
    cvr_fb_clear(g.fb, 0, 0, 0, 0);
    cvr_raster_blend(g.r, CVR_BF_ONE, CVR_BF_ONE);
    tri(&g, V(3.1, 3.1, 1, 0, 0, 0), V(3.9, 3.2, 1, 0, 0, 0), V(3.2, 3.4, 1, 0, 0, 0)); /* misses (3.5, 3.5) */
    tri(&g, V(5.1, 5.1, 0, 1, 0, 0), V(5.95, 5.1, 0, 1, 0, 0), V(5.1, 5.95, 0, 1, 0, 0)); /* covers (5.5, 5.5) */
    /* centre on a vertex whose edges are bottom and left: outside (R8) */
    tri(&g, V(7.5, 7.5, 0, 0, 1, 0), V(8, 7.5, 0, 0, 1, 0), V(7.5, 8, 0, 0, 1, 0));
    /* two candidates, both centres on vertices: (9.5, 9.5) joins the top and left edges (inside),
     * (10.5, 9.5) a right edge (outside) */
    tri(&g, V(9.5, 9.0, 1, 1, 1, 0), V(10.5, 9.5, 1, 1, 1, 0), V(9.5, 9.5, 1, 1, 1, 0));
    assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
    cvr_raster_stats last;
    cvr_raster_get_stats(g.r, &last, NULL);
    assert_int_equal(last.primitives, 4);
    assert_int_equal(last.fragments, 2);
    assert_int_equal(px(&g, 3, 3)[0], 0);
    assert_int_equal(px(&g, 5, 5)[1], 255);
    assert_int_equal(px(&g, 7, 7)[2], 0);
    assert_int_equal(px(&g, 9, 9)[0], 255);
    assert_int_equal(px(&g, 10, 9)[0], 0);
    rig_close(&g);
}

/* State is recorded in order with primitives: a blend change between two triangles of one
 * flush applies to the second only. */
static void test_state_in_order(void **state)
{
    (void)state;
    rig g;
    rig_open(&g, 8, 8, CVR_FB_U8, 1);
    cvr_fb_clear(g.fb, 0, 0, 0, 0);
    cvr_vertex q1[4] = {V(0, 0, 0.2, 0, 0, 1), V(8, 0, 0.2, 0, 0, 1), V(8, 8, 0.2, 0, 0, 1), V(0, 8, 0.2, 0, 0, 1)};
    cvr_raster_blend(g.r, CVR_BF_ONE, CVR_BF_ONE);
    cvr_raster_quad(g.r, q1);
    cvr_raster_blend(g.r, CVR_BF_ZERO, CVR_BF_ONE); /* keep destination */
    cvr_raster_quad(g.r, q1);
    cvr_raster_blend(g.r, CVR_BF_ONE, CVR_BF_ONE);
    cvr_raster_quad(g.r, q1);
    cvr_raster_flush(g.r);
    assert_int_equal(px(&g, 4, 4)[0], 102);
    assert_int_equal(px(&g, 4, 4)[3], 255);
    rig_close(&g);
}

/* Auto-flush of a full queue does not change the image. */
static void test_large_queue(void **state)
{
    (void)state;
    rig g;
    rig_open(&g, 64, 64, CVR_FB_U8, 2);
    cvr_raster_blend(g.r, CVR_BF_ONE, CVR_BF_ONE);
    const double c = 1.0 / 255;
    cvr_vertex a = V(10.2, 10.2, c, 0, 0, 0), b = V(10.9, 10.3, c, 0, 0, 0), d = V(10.4, 10.95, c, 0, 0, 0);
    size_t n = CVR__QUEUE_MAX + 1000;
    for (size_t k = 0; k < n; k++) tri(&g, a, b, d); /* covers centre (10.5, 10.5) */
    assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
    cvr_raster_stats last;
    cvr_raster_get_stats(g.r, &last, NULL);
    assert_int_equal(last.fragments, n);
    assert_int_equal(last.primitives, n);
    assert_int_equal(last.saturated, n - 255);
    assert_int_equal(px(&g, 10, 10)[0], 255);
    rig_close(&g);
}

/* R21: exact alpha. A triangle with optical depths (0, 1, 3) at its vertices: each float
 * fragment's alpha = scale·(1 − exp(−t)) with t the plane through the three depths at the pixel
 * centre (snapped vertices), colour Gouraud; the 8-bit buffer (BOTH) gets the vertex alpha, as
 * cvr_raster_polygon gives it; exact off = cvr_raster_polygon bit for bit; errors. */
static void test_exact_alpha(void **state)
{
    (void)state;
    const int N = 32;
    cvr_vertex v[3] = {{2.0f, 2.0f, 0, 0.5f, 0.25f, 0.125f, 0.4f}, {30.0f, 4.0f, 0, 0.5f, 0.25f, 0.125f, 0.4f},
                       {10.0f, 29.0f, 0, 0.5f, 0.25f, 0.125f, 0.4f}};
    const float dep[3] = {0.0f, 1.0f, 3.0f};
    cvr_fb *fe = NULL, *fp = NULL;
    cvr_raster *re = NULL, *rp = NULL;
    assert_int_equal(cvr_fb_create(NULL, N, N, CVR_FB_BOTH, &fe), CVR_OK);
    assert_int_equal(cvr_fb_create(NULL, N, N, CVR_FB_BOTH, &fp), CVR_OK);
    assert_int_equal(cvr_raster_create(NULL, fe, &re), CVR_OK);
    assert_int_equal(cvr_raster_create(NULL, fp, &rp), CVR_OK);
    cvr_fb_clear(fe, 0, 0, 0, 0);
    cvr_fb_clear(fp, 0, 0, 0, 0);
    assert_int_equal(cvr_raster_exact_alpha(re, 1, 0.75f), CVR_OK);
    assert_int_equal(cvr_raster_polygon_depth(re, 3, v, dep), CVR_OK); /* blend ONE, ZERO: src written */
    assert_int_equal(cvr_raster_polygon(rp, 3, v), CVR_OK);
    assert_int_equal(cvr_raster_flush(re), CVR_OK);
    assert_int_equal(cvr_raster_flush(rp), CVR_OK);
    assert_memory_equal(cvr_fb_u8(fe), cvr_fb_u8(fp), (size_t)N * N * 4);
    const float *fa = cvr_fb_f32(fe), *fb = cvr_fb_f32(fp);
    double X[3], Y[3];
    for (int k = 0; k < 3; k++) {
        X[k] = floor((double)v[k].x * 256.0 + 0.5) / 256.0;
        Y[k] = floor((double)v[k].y * 256.0 + 0.5) / 256.0;
    }
    double a2 = (X[1] - X[0]) * (Y[2] - Y[0]) - (Y[1] - Y[0]) * (X[2] - X[0]);
    int covered = 0;
    for (int j = 0; j < N; j++)
        for (int i = 0; i < N; i++) {
            size_t p = 4 * ((size_t)j * N + (size_t)i);
            if (fb[p + 3] == 0.0f) {
                assert_true(fa[p + 3] == 0.0f);
                continue;
            }
            covered++;
            double px = i + 0.5, py = j + 0.5;
            double w1 = ((px - X[0]) * (Y[2] - Y[0]) - (py - Y[0]) * (X[2] - X[0])) / a2;
            double w2 = ((X[1] - X[0]) * (py - Y[0]) - (Y[1] - Y[0]) * (px - X[0])) / a2;
            double t = 1.0 * w1 + 3.0 * w2;
            double want = 0.75 * (1.0 - exp(-t));
            assert_true(fabs((double)fa[p + 3] - want) < 1e-6);
            for (int c = 0; c < 3; c++) assert_true(fa[p + (size_t)c] == fb[p + (size_t)c]);
        }
    assert_true(covered > 200);
    /* off again: the depth call is exactly cvr_raster_polygon */
    cvr_fb_clear(fe, 0, 0, 0, 0);
    assert_int_equal(cvr_raster_exact_alpha(re, 0, 1.0f), CVR_OK);
    assert_int_equal(cvr_raster_polygon_depth(re, 3, v, dep), CVR_OK);
    assert_int_equal(cvr_raster_flush(re), CVR_OK);
    assert_memory_equal(cvr_fb_f32(fe), cvr_fb_f32(fp), (size_t)N * N * 4 * sizeof(float));
    /* a non-finite depth drops the primitive while exact is on */
    const float bad[3] = {0.0f, NAN, 1.0f};
    assert_int_equal(cvr_raster_exact_alpha(re, 1, 1.0f), CVR_OK);
    assert_int_equal(cvr_raster_polygon_depth(re, 3, v, bad), CVR_OK);
    assert_int_equal(cvr_raster_flush(re), CVR_OK);
    cvr_raster_stats last;
    cvr_raster_get_stats(re, &last, NULL);
    assert_int_equal(last.dropped, 1);
    /* errors */
    assert_int_equal(cvr_raster_polygon_depth(re, 3, v, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_raster_exact_alpha(re, 1, -1.0f), CVR_ERR_ARG);
    assert_int_equal(cvr_raster_exact_alpha(re, 1, INFINITY), CVR_ERR_ARG);
    cvr_fb *f8 = NULL;
    cvr_raster *r8 = NULL;
    assert_int_equal(cvr_fb_create(NULL, N, N, CVR_FB_U8, &f8), CVR_OK);
    assert_int_equal(cvr_raster_create(NULL, f8, &r8), CVR_OK);
    assert_int_equal(cvr_raster_exact_alpha(r8, 1, 1.0f), CVR_ERR_UNSUPPORTED);
    assert_int_equal(cvr_raster_exact_alpha(r8, 0, 1.0f), CVR_OK);
    cvr_raster_destroy(r8);
    cvr_fb_destroy(f8);
    cvr_raster_destroy(re);
    cvr_raster_destroy(rp);
    cvr_fb_destroy(fe);
    cvr_fb_destroy(fp);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_framebuffer),
        cmocka_unit_test(test_band_bits),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_tiling_grids),
        cmocka_unit_test(test_tiling_on_centres),
        cmocka_unit_test(test_fan_around_vertex),
        cmocka_unit_test(test_coverage_oracle),
        cmocka_unit_test(test_fill_rule_cases),
        cmocka_unit_test(test_degenerate_and_guard_band),
        cmocka_unit_test(test_gouraud_vertices_and_oracle),
        cmocka_unit_test(test_steep_slivers),
        cmocka_unit_test(test_rounding_and_dither),
        cmocka_unit_test(test_points_and_lines),
        cmocka_unit_test(test_lost_counter),
        cmocka_unit_test(test_saturated_counter),
        cmocka_unit_test(test_thread_invariance),
        cmocka_unit_test(test_pool_flushes),
        cmocka_unit_test(test_fast_paths_equal_reference),
        cmocka_unit_test(test_fast_traversal_equals_reference),
        cmocka_unit_test(test_planes_equal_reference),
        cmocka_unit_test(test_simd_kernels_equal_scalar),
        cmocka_unit_test(test_covers_none),
        cmocka_unit_test(test_mesh_equals_polygons),
        cmocka_unit_test(test_tiny_triangles),
        cmocka_unit_test(test_state_in_order),
        cmocka_unit_test(test_large_queue),
        cmocka_unit_test(test_exact_alpha),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
