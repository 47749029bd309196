/* test_multipass_render.c — the blend modes of the renderer (paper section 3.2, issues 7 and
 * 14): linear (single pass), multipass (cvr/multipass.h: the consistent fit's two (SA, MSA)
 * passes per cell, the paper's three) and exact (per-fragment 1 − exp(−t), raster R21) on one
 * cube cell against the closed form over k = 1e-3 … 1e2 and bright colours (multipass never
 * worse than linear, f32 and u8), their structure (2x / 3x the primitives, errors), and against
 * the ray-casting oracle on opaque transfer functions over the box and the blunt fin:
 * RMSE(exact) < RMSE(multipass) < RMSE(linear) for incoherent projection, and issue 14's case
 * (bright colours, where the three-pass form lost to linear). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cvr.h"
#include "cvr/method.h"
#include "cvr/raycast.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

static const char *const bname[3] = {"linear", "multipass", "exact"};

/* A transfer function of constant colour c and extinction tau per unit (normalized). */
static cvr_tf *tf_const(cvr_ctx *ctx, const double c[3], double tau)
{
    cvr_tf_point p[2] = {{0, c[0], c[1], c[2], tau}, {1, c[0], c[1], c[2], tau}};
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create(ctx, p, 2, 1, &tf), CVR_OK);
    return tf;
}

static void fit_cam_zoom(cvr_ctx *ctx, const cvr_grid *g, int w, int h, double az, double el, double zoom,
                         cvr_camera *cam)
{
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = w;
    vp.height = h;
    vp.azimuth = az;
    vp.elevation = el;
    vp.zoom = zoom;
    assert_int_equal(cvr_camera_fit(ctx, &vp, lo, hi, cam), CVR_OK);
}

static void fit_cam(cvr_ctx *ctx, const cvr_grid *g, int w, int h, double az, double el, cvr_camera *cam)
{
    fit_cam_zoom(ctx, g, w, h, az, el, 0.9, cam);
}

/* Render with a fresh framebuffer of the given mode cleared to grey bg (alpha 1), multipass with
 * the given fit; img (top row first, f32 or u8 as the buffer) and the raster's primitive count
 * out. Returns the draw status. */
static cvr_status render_fit(cvr_ctx *ctx, cvr_renderer *r, const cvr_tf *tf, const cvr_camera *cam, double u,
                             cvr_blend_mode b, cvr_multipass_fit fit, float bg, cvr_fb_mode mode, cvr_image *img,
                             cvr_image *img8, uint64_t *prims)
{
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    assert_int_equal(cvr_fb_create(ctx, cam->width, cam->height, mode, &fb), CVR_OK);
    assert_int_equal(cvr_raster_create(ctx, fb, &ra), CVR_OK);
    assert_int_equal(cvr_raster_threads(ra, 1), CVR_OK);
    cvr_fb_clear(fb, bg, bg, bg, 1);
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    o.unit_distance = u;
    o.blend = b;
    o.multipass_fit = fit;
    assert_int_equal(cvr_renderer_set_view(r, cam, CVR_ORDER_BFSDFS), CVR_OK);
    cvr_status s = cvr_renderer_draw(r, tf, &o, ra, NULL);
    if (s == CVR_OK) {
        cvr_raster_stats last;
        cvr_raster_get_stats(ra, &last, NULL);
        if (prims) *prims = last.primitives;
        if (img) assert_int_equal(cvr_fb_to_image(ctx, fb, cvr_fb_f32(fb) ? CVR_PIXEL_F32 : CVR_PIXEL_U8, img), CVR_OK);
        if (img8) assert_int_equal(cvr_fb_to_image(ctx, fb, CVR_PIXEL_U8, img8), CVR_OK);
    }
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
    return s;
}

static cvr_status render(cvr_ctx *ctx, cvr_renderer *r, const cvr_tf *tf, const cvr_camera *cam, double u,
                         cvr_blend_mode b, cvr_fb_mode mode, cvr_image *img, cvr_image *img8, uint64_t *prims)
{
    return render_fit(ctx, r, tf, cam, u, b, CVR_MULTIPASS_CONSISTENT, 0.0f, mode, img, img8, prims);
}

/* channel value of an f32 or u8 image as a double */
static double px(const cvr_image *im, size_t i)
{
    return im->type == CVR_PIXEL_F32 ? (double)im->f32[i] : (double)im->u8[i] / 255.0;
}

static cvr_image oracle_bg(cvr_ctx *ctx, const cvr_grid *g, const cvr_tf *tf, const cvr_camera *cam, double u,
                           double bg)
{
    cvr_raycast_opts ro = CVR_RAYCAST_OPTS_INIT;
    ro.unit_distance = u;
    ro.background[0] = ro.background[1] = ro.background[2] = bg;
    ro.background[3] = 1.0;
    ro.threads = 0;
    cvr_image ref = {0, 0, CVR_PIXEL_F32, NULL, NULL};
    assert_int_equal(cvr_raycast_render(ctx, g, tf, cam, &ro, &ref, NULL), CVR_OK);
    return ref;
}

static cvr_image oracle(cvr_ctx *ctx, const cvr_grid *g, const cvr_tf *tf, const cvr_camera *cam, double u)
{
    return oracle_bg(ctx, g, tf, cam, u, 0.0);
}

static double rmse(const cvr_image *a, const cvr_image *b)
{
    size_t n = (size_t)a->width * (size_t)a->height;
    double s = 0.0;
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < 3; c++) {
            double d = px(a, 4 * i + (size_t)c) - px(b, 4 * i + (size_t)c);
            s += d * d;
        }
    return sqrt(s / (3.0 * (double)n));
}

/* One cube cell of constant colour C and extinction τ, seen at 30/20 (a hexagonal projection,
 * thickness linear in screen space over each of incoherent projection's polygons). The oracle's
 * pixel is the closed form C·(1 − exp(−τd)) of the chord d there (constant medium, black
 * background). At interior pixels (two pixels away from every pixel the oracle misses): exact
 * matches it to float precision; multipass has a smaller mean error than linear. */
static void test_single_cube(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(ctx, "box:2x2x2", &g), CVR_OK);
    cvr_camera cam;
    const int W = 64;
    fit_cam(ctx, g, W, W, 30, 20, &cam);
    const double C[3] = {0.25, 0.2, 0.1}; /* <= 2/7: the 8-bit bound of multipass_fit.c never binds */
    cvr_tf *tf = tf_const(ctx, C, 1.0);
    cvr_renderer *r = NULL;
    assert_int_equal(cvr_renderer_create(ctx, g, CVR_METHOD_INCOHERENT, &r), CVR_OK);
    /* the thickest chord at 30/20: from the oracle at k small (u = 1000, alpha ~ d/1000) */
    cvr_image thin = oracle(ctx, g, tf, &cam, 1000.0);
    double dmax = 0.0;
    for (size_t i = 0; i < (size_t)W * W; i++) {
        double d = -1000.0 * log1p(-(double)thin.f32[4 * i] / C[0]);
        dmax = d > dmax ? d : dmax;
    }
    assert_true(dmax > 1.0 && dmax < 1.8);
    const double ks[] = {0.5, 1.0, 2.0, 3.0, 5.0};
    print_message("single cube at 30/20 (d_max %.4f): mean |error| over interior pixels, max for exact\n", dmax);
    for (size_t t = 0; t < sizeof ks / sizeof ks[0]; t++) {
        double u = dmax / ks[t];
        cvr_image ref = oracle(ctx, g, tf, &cam, u);
        cvr_image im[3];
        for (int b = 0; b < 3; b++) {
            memset(&im[b], 0, sizeof im[b]);
            assert_int_equal(render(ctx, r, tf, &cam, u, (cvr_blend_mode)b, CVR_FB_F32, &im[b], NULL, NULL), CVR_OK);
        }
        double err[3] = {0, 0, 0}, emax = 0.0;
        int n = 0;
        for (int y = 2; y < W - 2; y++)
            for (int x = 2; x < W - 2; x++) {
                int inside = 1;
                for (int dy = -2; dy <= 2; dy++)
                    for (int dx = -2; dx <= 2; dx++) inside &= thin.f32[4 * ((size_t)(y + dy) * W + (size_t)(x + dx))] > 0.0f;
                if (!inside) continue;
                size_t p = 4 * ((size_t)y * W + (size_t)x);
                n++;
                for (int b = 0; b < 3; b++)
                    for (int c = 0; c < 3; c++) {
                        double e = fabs((double)im[b].f32[p + (size_t)c] - (double)ref.f32[p + (size_t)c]);
                        err[b] += e / 3.0;
                        if (b == 2 && e > emax) emax = e;
                    }
            }
        assert_true(n > 200);
        for (int b = 0; b < 3; b++) err[b] /= n;
        print_message("  k = %.1f: linear %.6f  multipass %.6f  exact %.2e (max %.2e), %d pixels\n", ks[t], err[0], err[1],
                      err[2], emax, n);
        /* "float precision" here is set by the raster's geometry, not the exponential: vertices
         * snap to 1/256 pixel (R2) and thickness is a float, so the interpolated d is off by up
         * to ~|grad d|/512 per pixel (about 1e-4 of d_max here); the alpha error is that times
         * C·τ·e^(−τd) <= C·k/d_max. */
        assert_true(emax < 2e-4 * C[0] * ks[t] + 1e-6);
        assert_true(err[2] < 0.1 * err[1]);
        assert_true(err[1] < err[0]);
        for (int b = 0; b < 3; b++) cvr_image_free(&im[b]);
        cvr_image_free(&ref);
    }
    cvr_image_free(&thin);
    cvr_renderer_destroy(r);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

/* Issue 14 on one cell through the renderer: bright colours (a saturated channel: where the
 * three-pass form's pass-3 bound R4 bound) over k = 1e-3 … 1e2 and black and grey backgrounds.
 * f32: at every pixel multipass (default fit) is no further from the exact mode than linear
 * (the per-fragment guarantee of multipass_fit.c section 4, up to float rounding), and its mean
 * error against the oracle over the interior is no larger than linear's; u8: the same mean
 * comparison (the 8-bit rounding of two passes against one allowed for: 0.5/255). */
static void test_single_cube_bright(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(ctx, "box:2x2x2", &g), CVR_OK);
    cvr_camera cam;
    const int W = 48;
    fit_cam(ctx, g, W, W, 30, 20, &cam);
    const double cols[2][3] = {{1.0, 0.6, 0.2}, {0.9, 0.9, 0.9}};
    const double ks[] = {1e-3, 1e-2, 0.1, 0.5, 1.0, 2.0, 3.0, 10.0, 30.0, 100.0};
    const float bgs[] = {0.0f, 0.5f};
    cvr_renderer *r = NULL;
    assert_int_equal(cvr_renderer_create(ctx, g, CVR_METHOD_INCOHERENT, &r), CVR_OK);
    print_message("single cube, bright colours: mean |error| against the oracle over interior pixels "
                  "(f32 linear / multipass / paper, u8 linear / multipass)\n");
    for (int ci = 0; ci < 2; ci++) {
        cvr_tf *tf = tf_const(ctx, cols[ci], 1.0);
        cvr_image thin = oracle(ctx, g, tf, &cam, 1000.0);
        double dmax = 0.0;
        for (size_t i = 0; i < (size_t)W * W; i++) {
            double d = -1000.0 * log1p(-(double)thin.f32[4 * i] / cols[ci][0]);
            dmax = d > dmax ? d : dmax;
        }
        assert_true(dmax > 1.0 && dmax < 1.8);
        for (size_t bi = 0; bi < 2; bi++)
            for (size_t t = 0; t < sizeof ks / sizeof ks[0]; t++) {
                double u = dmax / ks[t];
                cvr_image ref = oracle_bg(ctx, g, tf, &cam, u, bgs[bi]);
                /* 0 linear, 1 multipass, 2 exact, 3 paper (f32); 4 linear, 5 multipass (u8) */
                cvr_image im[6];
                const cvr_blend_mode bm[6] = {CVR_BLEND_LINEAR, CVR_BLEND_MULTIPASS, CVR_BLEND_EXACT,
                                              CVR_BLEND_MULTIPASS, CVR_BLEND_LINEAR, CVR_BLEND_MULTIPASS};
                for (int b = 0; b < 6; b++) {
                    memset(&im[b], 0, sizeof im[b]);
                    assert_int_equal(render_fit(ctx, r, tf, &cam, u, bm[b],
                                                b == 3 ? CVR_MULTIPASS_PAPER : CVR_MULTIPASS_CONSISTENT, bgs[bi],
                                                b < 4 ? CVR_FB_F32 : CVR_FB_U8, &im[b], NULL, NULL),
                                     CVR_OK);
                }
                double err[6] = {0}, worst = -1.0;
                int n = 0;
                for (int y = 2; y < W - 2; y++)
                    for (int x = 2; x < W - 2; x++) {
                        size_t p = 4 * ((size_t)y * W + (size_t)x);
                        for (int c = 0; c < 3; c++) {
                            /* per pixel, f32, against the exact mode (every covered pixel) */
                            double ex = px(&im[2], p + (size_t)c);
                            double dl = fabs(px(&im[0], p + (size_t)c) - ex), dm = fabs(px(&im[1], p + (size_t)c) - ex);
                            worst = dm - dl > worst ? dm - dl : worst;
                        }
                        int inside = 1;
                        for (int dy = -2; dy <= 2; dy++)
                            for (int dx = -2; dx <= 2; dx++)
                                inside &= thin.f32[4 * ((size_t)(y + dy) * W + (size_t)(x + dx))] > 0.0f;
                        if (!inside) continue;
                        n++;
                        for (int b = 0; b < 6; b++)
                            for (int c = 0; c < 3; c++)
                                err[b] += fabs(px(&im[b], p + (size_t)c) - (double)ref.f32[p + (size_t)c]) / 3.0;
                    }
                assert_true(n > 200);
                for (int b = 0; b < 6; b++) err[b] /= n;
                print_message("  C %.1f,%.1f,%.1f bg %.1f k %-6g: f32 %.2e / %.2e / %.2e   u8 %.2e / %.2e   "
                              "(mp - lin vs exact mode, worst pixel %+.1e)\n",
                              cols[ci][0], cols[ci][1], cols[ci][2], (double)bgs[bi], ks[t], err[0], err[1], err[3],
                              err[4], err[5], worst);
                if (!(worst <= 2e-6))
                    fail_msg("k %g bg %g: a pixel where multipass is %.3g further from exact than linear", ks[t],
                             (double)bgs[bi], worst);
                if (!(err[1] <= err[0] + 1e-6)) fail_msg("k %g bg %g: f32 multipass %.4g > linear %.4g", ks[t], (double)bgs[bi], err[1], err[0]);
                if (!(err[5] <= err[4] + 0.5 / 255.0)) fail_msg("k %g bg %g: u8 multipass %.4g > linear %.4g", ks[t], (double)bgs[bi], err[5], err[4]);
                if (ks[t] >= 0.5 && ks[t] <= 30.0 && bgs[bi] == 0.0f) assert_true(err[1] < 0.8 * err[0]);
                for (int b = 0; b < 6; b++) cvr_image_free(&im[b]);
                cvr_image_free(&ref);
            }
        cvr_image_free(&thin);
        cvr_tf_destroy(tf);
    }
    cvr_renderer_destroy(r);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

/* Structure: multipass queues 2x the primitives of linear with the consistent fit, 3x with the
 * paper's (incoherent, tetra, splat: the same polygons two or three times); faces-depth 2x / 3x
 * its front faces (as exact draws them); exact needs a
 * float buffer; depthless has no thickness; the BOTH-mode 8-bit buffer of exact is linear's
 * (incoherent: the same polygons with the same vertex alpha). */
static void test_structure_and_errors(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(ctx, "box:3x3x3", &g), CVR_OK);
    cvr_camera cam;
    fit_cam(ctx, g, 48, 48, 30, 20, &cam);
    const double C[3] = {0.25, 0.2, 0.1};
    cvr_tf *tf = tf_const(ctx, C, 2.0);
    const cvr_method_id ms[4] = {CVR_METHOD_INCOHERENT, CVR_METHOD_TETRA, CVR_METHOD_SPLAT, CVR_METHOD_FACES_DEPTH};
    for (int m = 0; m < 4; m++) {
        cvr_renderer *r = NULL;
        assert_int_equal(cvr_renderer_create(ctx, g, ms[m], &r), CVR_OK);
        uint64_t p[3] = {0, 0, 0}, pp = 0;
        assert_int_equal(render_fit(ctx, r, tf, &cam, 1.0, CVR_BLEND_MULTIPASS, CVR_MULTIPASS_PAPER, 0.0f, CVR_FB_F32,
                                    NULL, NULL, &pp),
                         CVR_OK);
        for (int b = 0; b < 3; b++)
            assert_int_equal(render(ctx, r, tf, &cam, 1.0, (cvr_blend_mode)b, CVR_FB_F32, NULL, NULL, &p[b]), CVR_OK);
        cvr_render_counters cn;
        cvr_renderer_counters(r, &cn);
        assert_int_equal(cn.primitives, p[2]); /* the last draw: exact */
        print_message("  %-12s primitives: linear %llu multipass %llu (paper %llu) exact %llu\n", cvr_method_name(ms[m]),
                      (unsigned long long)p[0], (unsigned long long)p[1], (unsigned long long)pp,
                      (unsigned long long)p[2]);
        assert_true(p[0] > 0);
        assert_int_equal(p[1], 2 * p[2]);
        assert_int_equal(pp, 3 * p[2]);
        if (ms[m] != CVR_METHOD_FACES_DEPTH) assert_int_equal(p[1], 2 * p[0]);
        else assert_true(p[2] < p[0]); /* front faces only */
        /* exact with an 8-bit-only framebuffer */
        assert_int_equal(render(ctx, r, tf, &cam, 1.0, CVR_BLEND_EXACT, CVR_FB_U8, NULL, NULL, NULL), CVR_ERR_UNSUPPORTED);
        assert_non_null(strstr(cvr_ctx_errmsg(ctx), "float framebuffer"));
        /* multipass works in the 8-bit buffer */
        assert_int_equal(render(ctx, r, tf, &cam, 1.0, CVR_BLEND_MULTIPASS, CVR_FB_U8, NULL, NULL, NULL), CVR_OK);
        if (ms[m] == CVR_METHOD_INCOHERENT) {
            cvr_image a8 = {0, 0, CVR_PIXEL_U8, NULL, NULL}, b8 = a8, bf = {0, 0, CVR_PIXEL_F32, NULL, NULL}, lf = bf;
            assert_int_equal(render(ctx, r, tf, &cam, 1.0, CVR_BLEND_EXACT, CVR_FB_BOTH, &bf, &a8, NULL), CVR_OK);
            assert_int_equal(render(ctx, r, tf, &cam, 1.0, CVR_BLEND_LINEAR, CVR_FB_BOTH, &lf, &b8, NULL), CVR_OK);
            assert_memory_equal(a8.u8, b8.u8, (size_t)48 * 48 * 4);
            assert_true(memcmp(bf.f32, lf.f32, (size_t)48 * 48 * 4 * sizeof(float)) != 0);
            cvr_image_free(&a8);
            cvr_image_free(&b8);
            cvr_image_free(&bf);
            cvr_image_free(&lf);
        }
        /* an unknown mode */
        cvr_fb *fb = NULL;
        cvr_raster *ra = NULL;
        assert_int_equal(cvr_fb_create(ctx, 48, 48, CVR_FB_F32, &fb), CVR_OK);
        assert_int_equal(cvr_raster_create(ctx, fb, &ra), CVR_OK);
        cvr_render_opts o = CVR_RENDER_OPTS_INIT;
        assert_int_equal(o.blend, CVR_BLEND_LINEAR);
        o.blend = (cvr_blend_mode)7;
        assert_int_equal(cvr_renderer_draw(r, tf, &o, ra, NULL), CVR_ERR_ARG);
        cvr_raster_destroy(ra);
        cvr_fb_destroy(fb);
        cvr_renderer_destroy(r);
    }
    /* depthless: no thickness */
    cvr_renderer *r = NULL;
    assert_int_equal(cvr_renderer_create(ctx, g, CVR_METHOD_DEPTHLESS, &r), CVR_OK);
    assert_int_equal(render(ctx, r, tf, &cam, 1.0, CVR_BLEND_MULTIPASS, CVR_FB_F32, NULL, NULL, NULL), CVR_ERR_UNSUPPORTED);
    assert_int_equal(render(ctx, r, tf, &cam, 1.0, CVR_BLEND_LINEAR, CVR_FB_F32, NULL, NULL, NULL), CVR_OK);
    cvr_renderer_destroy(r);
    /* names */
    cvr_blend_mode bm;
    for (int b = 0; b < 3; b++) {
        assert_string_equal(cvr_blend_name((cvr_blend_mode)b), bname[b]);
        assert_int_equal(cvr_blend_from_name(ctx, bname[b], &bm), CVR_OK);
        assert_int_equal(bm, b);
    }
    assert_null(cvr_blend_name((cvr_blend_mode)3));
    assert_int_equal(cvr_blend_from_name(ctx, "quadratic", &bm), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "multipass"));
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

/* ---- against the oracle ---- */

#define NM 4
static const cvr_method_id om[NM] = {CVR_METHOD_INCOHERENT, CVR_METHOD_FACES_DEPTH, CVR_METHOD_TETRA, CVR_METHOD_SPLAT};
typedef struct ov { double az, el; } ov;
static const ov oviews[] = {{30, 20}, {45, 35.26}, {-60, -30}, {120, 50}, {200, 10}};
#define NOV (sizeof oviews / sizeof oviews[0])

/* err[v][m][b]; faces-depth linear is also run with u doubled (its two layers per pixel: the
 * compensation of tests/test_method_accuracy.c), reported as errfd2[v]. */
static void oracle_sweep(cvr_grid *g, const cvr_tf *tf, double u, int W, size_t nv, double err[NOV][NM][3],
                         double errfd2[NOV])
{
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_renderer *r[NM];
    for (int m = 0; m < NM; m++) assert_int_equal(cvr_renderer_create(ctx, g, om[m], &r[m]), CVR_OK);
    for (size_t v = 0; v < nv; v++) {
        cvr_camera cam;
        fit_cam(ctx, g, W, W, oviews[v].az, oviews[v].el, &cam);
        cvr_image ref = oracle(ctx, g, tf, &cam, u);
        for (int m = 0; m < NM; m++) {
            for (int b = 0; b < 3; b++) {
                cvr_image im = {0, 0, CVR_PIXEL_F32, NULL, NULL};
                assert_int_equal(render(ctx, r[m], tf, &cam, u, (cvr_blend_mode)b, CVR_FB_F32, &im, NULL, NULL), CVR_OK);
                err[v][m][b] = rmse(&im, &ref);
                cvr_image_free(&im);
            }
            if (om[m] == CVR_METHOD_FACES_DEPTH) {
                cvr_image im = {0, 0, CVR_PIXEL_F32, NULL, NULL};
                assert_int_equal(render(ctx, r[m], tf, &cam, 2.0 * u, CVR_BLEND_LINEAR, CVR_FB_F32, &im, NULL, NULL), CVR_OK);
                errfd2[v] = rmse(&im, &ref);
                cvr_image_free(&im);
            }
        }
        cvr_image_free(&ref);
    }
    for (int m = 0; m < NM; m++) cvr_renderer_destroy(r[m]);
    cvr_ctx_destroy(ctx);
}

/* Prints the table; asserts exact < multipass < linear for incoherent projection at every view
 * (mp_strict 0: only exact < both, the multipass/linear order is reported), and for the mean of
 * every method listed in `strict` (a bit mask over om[]). */
static void oracle_table(const char *title, cvr_grid *g, const cvr_tf *tf, double u, int W, size_t nv, unsigned strict,
                         int mp_strict)
{
    double err[NOV][NM][3], fd2[NOV];
    oracle_sweep(g, tf, u, W, nv, err, fd2);
    double mean[NM][3] = {{0}}, mfd2 = 0.0;
    print_message("%s: RGB RMSE against the oracle (%dx%d, f32), linear / multipass / exact\n", title, W, W);
    print_message("  %-11s %-26s %-26s %-26s %-26s %s\n", "view", "incoherent", "faces-depth", "tetra", "splat",
                  "fd lin 2u");
    for (size_t v = 0; v < nv; v++) {
        char line[512];
        int o = snprintf(line, sizeof line, "  %6.1f/%-5.1f", oviews[v].az, oviews[v].el);
        for (int m = 0; m < NM; m++) {
            o += snprintf(line + o, sizeof line - (size_t)o, " %.5f/%.5f/%.5f  ", err[v][m][0], err[v][m][1], err[v][m][2]);
            for (int b = 0; b < 3; b++) mean[m][b] += err[v][m][b] / (double)nv;
        }
        mfd2 += fd2[v] / (double)nv;
        print_message("%s %.5f\n", line, fd2[v]);
        int ok = mp_strict ? err[v][0][1] < err[v][0][0] && err[v][0][2] < err[v][0][1]
                           : err[v][0][2] < err[v][0][1] && err[v][0][2] < err[v][0][0];
        if (!ok)
            fail_msg("%s view %g/%g incoherent: order reversed: linear %.5f multipass %.5f exact %.5f", title,
                     oviews[v].az, oviews[v].el, err[v][0][0], err[v][0][1], err[v][0][2]);
    }
    print_message("  %-12s", "mean");
    for (int m = 0; m < NM; m++) print_message(" %.5f/%.5f/%.5f  ", mean[m][0], mean[m][1], mean[m][2]);
    print_message(" %.5f\n", mfd2);
    for (int m = 0; m < NM; m++)
        if ((strict >> m) & 1u) {
            if (!(mean[m][1] < mean[m][0] && mean[m][2] < mean[m][1]))
                fail_msg("%s %s mean: order reversed: linear %.5f multipass %.5f exact %.5f", title, cvr_method_name(om[m]),
                         mean[m][0], mean[m][1], mean[m][2]);
        }
}

/* The box, opaque: colours <= 2/7 (multipass_fit.c's 8-bit bound never binds), extinction 6 per
 * unit with u = 0.5 on the 1/3-wide cells of box:4x4x4: k = τ·d up to about 6 per cell. */
static void test_oracle_box(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(ctx, "box:4x4x4", &g), CVR_OK);
    double smin, smax;
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_point p[3] = {{0, 0.05, 0.1, 0.28, 3.0}, {0.5, 0.1, 0.28, 0.1, 3.0}, {1, 0.28, 0.1, 0.05, 3.0}};
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create(ctx, p, 3, 1, &tf), CVR_OK);
    cvr_tf_set_range(tf, smin, smax);
    oracle_table("box:4x4x4 opaque", g, tf, 0.5, 96, NOV, 1u | 4u | 8u, 1); /* incoherent, tetra, splat */
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

/* The blunt fin (density), opaque: u = the grid's default / 2 (about 16 optical depths across),
 * colours <= 2/7. Skipped without the NASA file. */
static void test_oracle_bluntfin(void **state)
{
    (void)state;
    const char *xyz = tu_data_path(0, "bluntfinxyz.bin"), *q = tu_data_path(1, "bluntfinq.bin");
    if (!tu_file_exists(xyz) || !tu_file_exists(q)) skip();
    /* T1: an accuracy table; under make tsan (CVR_TEST_THIN) skipped: its oracle's threads are
     * raced by test_raycast and the box case above, and every other build runs it whole */
    if (tu_thin() > 1) skip();
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = NULL;
    cvr_plot3d_opts po = CVR_PLOT3D_OPTS_INIT;
    po.function = 100;
    assert_int_equal(cvr_plot3d_load(ctx, xyz, q, &po, &g), CVR_OK);
    double smin, smax;
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_point p[3] = {{0, 0.05, 0.1, 0.28, 3.0}, {0.5, 0.1, 0.28, 0.1, 3.0}, {1, 0.28, 0.1, 0.05, 3.0}};
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create(ctx, p, 3, 1, &tf), CVR_OK);
    cvr_tf_set_range(tf, smin, smax);
    /* With the paper's separately fitted quadratics (CVR_MULTIPASS_PAPER) multipass is WORSE
     * than linear here (RMSE 0.0063/0.0034/0.0012 against linear 0.0015/0.0013/0.0030 at these
     * views, incoherent): emission and attenuation do not add up to one, and the error builds
     * up through the many optically thick cells of a pixel. The default consistent fit (emission
     * = 1 − attenuation, method.h) restores the order, asserted here for incoherent, tetra and
     * splat at 64 x 64. Faces-depth's multipass and exact draw only the front faces and are not
     * asserted (see docs/methods.md). */
    oracle_table("bluntfin opaque", g, tf, cvr_renderer_default_unit_distance(g) * 0.5, 64, 3, 1u | 4u | 8u, 1);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

/* Issue 14's case: box:4x4x4, incoherent, 128 x 128 at azimuth 80, elevation 10 (zoom 1, the
 * grid's default unit distance, as `cvr render` draws it), TF normalized 0.0 (0.2 0.3 1.0, 2.5),
 * 0.5 (0.1 1.0 0.3, 4.0), 1.0 (1.0 0.2 0.1, 6.0): bright colours and k of a few per cell. The
 * three-pass form of the consistent fit lost to linear here (RGB RMSE 0.0795 against 0.0703,
 * docs/methods.md); the two-pass form must not, in f32 and in u8. */
static void test_issue14_case(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(ctx, "box:4x4x4", &g), CVR_OK);
    double smin, smax;
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_point p[3] = {{0.0, 0.2, 0.3, 1.0, 2.5}, {0.5, 0.1, 1.0, 0.3, 4.0}, {1.0, 1.0, 0.2, 0.1, 6.0}};
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create(ctx, p, 3, 1, &tf), CVR_OK);
    cvr_tf_set_range(tf, smin, smax);
    cvr_camera cam;
    fit_cam_zoom(ctx, g, 128, 128, 80, 10, 1.0, &cam);
    double u = cvr_renderer_default_unit_distance(g);
    cvr_image ref = oracle(ctx, g, tf, &cam, u);
    cvr_renderer *r = NULL;
    assert_int_equal(cvr_renderer_create(ctx, g, CVR_METHOD_INCOHERENT, &r), CVR_OK);
    double e[7];
    const char *nm[7] = {"f32 linear", "f32 multipass", "f32 exact", "f32 paper", "u8 linear", "u8 multipass", "u8 paper"};
    for (int i = 0; i < 7; i++) {
        cvr_blend_mode b = (i == 0 || i == 4) ? CVR_BLEND_LINEAR : (i == 2) ? CVR_BLEND_EXACT : CVR_BLEND_MULTIPASS;
        cvr_multipass_fit f = (i == 3 || i == 6) ? CVR_MULTIPASS_PAPER : CVR_MULTIPASS_CONSISTENT;
        cvr_image im = {0, 0, CVR_PIXEL_F32, NULL, NULL};
        assert_int_equal(render_fit(ctx, r, tf, &cam, u, b, f, 0.0f, i < 4 ? CVR_FB_F32 : CVR_FB_U8, &im, NULL, NULL),
                         CVR_OK);
        e[i] = rmse(&im, &ref);
        cvr_image_free(&im);
    }
    print_message("issue 14 case: RGB RMSE against the oracle:");
    for (int i = 0; i < 7; i++) print_message(" %s %.4f%s", nm[i], e[i], i == 6 ? "\n" : ",");
    assert_true(e[1] <= e[0] && e[5] <= e[4]); /* the issue's requirement */
    assert_true(e[2] < e[1]);
    assert_true(e[1] < 0.75 * e[0] && e[5] < 0.75 * e[4]); /* measured 0.70 */
    assert_true(fabs(e[0] - 0.0703) < 0.0005 && fabs(e[1] - 0.0495) < 0.0005 && fabs(e[2] - 0.0303) < 0.0005);
    assert_true(e[3] > e[0]); /* the paper's fit loses to linear here (docs/methods.md) */
    cvr_image_free(&ref);
    cvr_renderer_destroy(r);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

/* B7 (issue 14): with an 8-bit buffer, cells whose largest vertex β is below 0.125 are drawn as
 * one linear pass. A grid of thin cells (box:13x13x13, default TF, 4x the default unit
 * distance): every cell is thin, so the 8-bit multipass render is linear's primitive for primitive and byte for byte, and
 * never further from the oracle; the float buffer alone still draws both passes (2x the
 * primitives, closer to the oracle than linear). Thick cells (the unit distance / 120) keep both passes in 8 bits and beat linear there. */
static void test_thin_cells_u8(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    cvr_grid *g = NULL;
    cvr_tf *tf = NULL;
    cvr_renderer *r = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(cvr_grid_synthetic(ctx, "box:13x13x13", &g), CVR_OK);
    assert_int_equal(cvr_tf_create_default(ctx, &tf), CVR_OK);
    double lo, hi;
    cvr_grid_scalar_range(g, &lo, &hi);
    cvr_tf_set_range(tf, lo, hi);
    assert_int_equal(cvr_renderer_create(ctx, g, CVR_METHOD_INCOHERENT, &r), CVR_OK);
    cvr_camera cam;
    fit_cam(ctx, g, 96, 96, 30, 20, &cam);
    double u = 4.0 * cvr_renderer_default_unit_distance(g); /* every cell thin: t <= 0.17 */
    cvr_image lin = {0}, mp = {0}, mpf = {0}, linf = {0};
    uint64_t pl = 0, pm = 0, pmf = 0;
    assert_int_equal(render(ctx, r, tf, &cam, u, CVR_BLEND_LINEAR, CVR_FB_U8, &lin, NULL, &pl), CVR_OK);
    assert_int_equal(render(ctx, r, tf, &cam, u, CVR_BLEND_MULTIPASS, CVR_FB_U8, &mp, NULL, &pm), CVR_OK);
    assert_int_equal(pm, pl);
    assert_memory_equal(lin.u8, mp.u8, (size_t)96 * 96 * 4);
    assert_int_equal(render(ctx, r, tf, &cam, u, CVR_BLEND_MULTIPASS, CVR_FB_F32, &mpf, NULL, &pmf), CVR_OK);
    assert_int_equal(pmf, 2 * pl);
    assert_int_equal(render(ctx, r, tf, &cam, u, CVR_BLEND_LINEAR, CVR_FB_F32, &linf, NULL, NULL), CVR_OK);
    cvr_image ref = oracle(ctx, g, tf, &cam, u);
    assert_true(rmse(&mpf, &ref) < rmse(&linf, &ref));
    cvr_image_free(&lin);
    cvr_image_free(&mp);
    cvr_image_free(&mpf);
    cvr_image_free(&linf);
    cvr_image_free(&ref);
    /* thick cells: both passes in 8 bits, better than linear */
    double ut = u / 120.0;
    assert_int_equal(render(ctx, r, tf, &cam, ut, CVR_BLEND_LINEAR, CVR_FB_U8, &lin, NULL, &pl), CVR_OK);
    assert_int_equal(render(ctx, r, tf, &cam, ut, CVR_BLEND_MULTIPASS, CVR_FB_U8, &mp, NULL, &pm), CVR_OK);
    assert_true(pm > pl);
    ref = oracle(ctx, g, tf, &cam, ut);
    double el = rmse(&lin, &ref), em = rmse(&mp, &ref);
    print_message("thin-cell rule: thick cells u8 linear %.5f multipass %.5f\n", el, em);
    assert_true(em < el);
    cvr_image_free(&lin);
    cvr_image_free(&mp);
    cvr_image_free(&ref);
    cvr_renderer_destroy(r);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_single_cube),
        cmocka_unit_test(test_single_cube_bright),
        cmocka_unit_test(test_issue14_case),
        cmocka_unit_test(test_thin_cells_u8),
        cmocka_unit_test(test_structure_and_errors),
        cmocka_unit_test(test_oracle_box),
        cmocka_unit_test(test_oracle_bluntfin),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
