/* test_blotch.c — the blotchiness measure cvr_image_blotch (rules BL1-BL5 of cvr/metrics.h) on
 * synthetic error images: a constant, a linear ramp and a broad Gaussian bump score ~0, a
 * checkerboard and small blotches score high, a hand-computed single spike, u8/f32 mixing and
 * bad arguments; and the internal hook H7 (src/methods/renderer_hooks.h) that turns multipass
 * rule B7 off for bench_table1: refused where it does not apply, two passes per cell when off,
 * the default bytes unchanged after it is turned back on; and `cvr diff`'s blotch line and JSON
 * object (rule D3 of tools/cvr/cmd_diff.c). */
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
#include "methods/renderer_hooks.h"
#include "support/testutil.h"

/* cvr diff (the CLI case) computes its metrics on threads */
TU_STARTS_THREADS;

#define W 64
#define H 48

/* a = base + e(x, y) on R, G, B (alpha 1), b = base: the error image is e */
typedef double (*errfn)(int x, int y);

static void make_pair(cvr_ctx *ctx, errfn e, cvr_image *a, cvr_image *b)
{
    assert_int_equal(cvr_image_alloc(ctx, a, W, H, CVR_PIXEL_F32), CVR_OK);
    assert_int_equal(cvr_image_alloc(ctx, b, W, H, CVR_PIXEL_F32), CVR_OK);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            size_t p = 4 * ((size_t)y * W + (size_t)x);
            for (int c = 0; c < 3; c++) {
                b->f32[p + (size_t)c] = 0.5f;
                a->f32[p + (size_t)c] = (float)(0.5 + e(x, y));
            }
            a->f32[p + 3] = b->f32[p + 3] = 1.0f;
        }
}

static cvr_blotch measure(errfn e, double sigma)
{
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_image a = {0}, b = {0};
    make_pair(ctx, e, &a, &b);
    cvr_blotch m;
    assert_int_equal(cvr_image_blotch(ctx, &a, &b, 3, sigma, &m), CVR_OK);
    cvr_image_free(&a);
    cvr_image_free(&b);
    cvr_ctx_destroy(ctx);
    return m;
}

static double e_const(int x, int y) { return (void)x, (void)y, 0.1; }
static double e_ramp(int x, int y) { return 0.002 * x - 0.001 * y; }
static double e_bump(int x, int y) /* a broad smooth error, sigma 12 px */
{
    double dx = x - 32.0, dy = y - 24.0;
    return 0.1 * exp(-(dx * dx + dy * dy) / (2.0 * 12.0 * 12.0));
}
static double e_checker(int x, int y) { return ((x + y) & 1) ? 0.05 : -0.05; }
static double e_blotch(int x, int y) { return ((x / 3 + y / 3) % 2) ? 0.05 : -0.05; } /* 3x3 squares */
static double e_spike(int x, int y) { return x == 30 && y == 20 ? 0.3 : 0.0; }

static void test_smooth_scores_zero(void **state)
{
    (void)state;
    cvr_blotch c = measure(e_const, CVR_BLOTCH_SIGMA), r = measure(e_ramp, CVR_BLOTCH_SIGMA);
    cvr_blotch g = measure(e_bump, CVR_BLOTCH_SIGMA);
    print_message("constant hf %.3g sd %.3g, ramp hf %.3g sd %.3g, bump hf %.3g frac %.3g\n", c.hf_rms, c.local_sd,
                  r.hf_rms, r.local_sd, g.hf_rms, g.hf_fraction);
    assert_int_equal(c.radius, 5);
    assert_int_equal(c.pixels, (uint64_t)(W - 10) * (H - 10));
    assert_true(fabs(c.err_rms - 0.1) < 1e-6); /* float storage of 0.6 - 0.5 */
    assert_true(c.hf_rms < 1e-7 && c.local_sd < 1e-6);
    assert_true(r.err_rms > 0.02);
    assert_true(r.hf_rms < 1e-7);                 /* BL3: linear across the image: 0 up to rounding */
    assert_true(r.local_sd > 0.003);              /* BL5 counts the gradient (sqrt(120/12) * 0.0022) */
    assert_true(g.hf_fraction < 0.02);            /* a broad bump is almost all low-pass (measured 0.011) */
}

static void test_blotches_score_high(void **state)
{
    (void)state;
    cvr_blotch k = measure(e_checker, CVR_BLOTCH_SIGMA), b = measure(e_blotch, CVR_BLOTCH_SIGMA);
    cvr_blotch g = measure(e_bump, CVR_BLOTCH_SIGMA);
    print_message("checker hf %.4f frac %.3f sd %.4f; 3x3 blotches hf %.4f frac %.3f sd %.4f\n", k.hf_rms,
                  k.hf_fraction, k.local_sd, b.hf_rms, b.hf_fraction, b.local_sd);
    assert_true(fabs(k.err_rms - 0.05) < 1e-6);
    assert_true(k.hf_fraction > 0.95); /* the checker's low-pass is almost 0 */
    assert_true(b.hf_fraction > 0.3);
    assert_true(b.hf_rms > 30.0 * g.hf_rms);
    assert_true(k.local_sd > 0.049 && b.local_sd > 0.04);
    /* a wider Gaussian counts more of the 3x3 blotches as high frequency */
    cvr_blotch b3 = measure(e_blotch, 3.0);
    assert_int_equal(b3.radius, 9);
    assert_true(b3.hf_fraction > b.hf_fraction);
}

static void test_spike_by_hand(void **state)
{
    (void)state;
    /* one spike of 0.3 at an interior pixel: d - L = 0.3 (1 - g0^2) there and -0.3 g_i g_j
     * around it, so sum (d - L)^2 = 0.09 ((1 - g0^2)^2 + (S2^2 - g0^4)), S2 = sum g_k^2 */
    const double sigma = 1.5;
    double g[11], s = 0.0, s2 = 0.0;
    for (int k = -5; k <= 5; k++) s += (g[k + 5] = exp(-(double)(k * k) / (2.0 * sigma * sigma)));
    for (int k = 0; k < 11; k++) s2 += (g[k] / s) * (g[k] / s);
    double g0 = g[5] / s, want = 0.09 * ((1 - g0 * g0) * (1 - g0 * g0) + (s2 * s2 - g0 * g0 * g0 * g0));
    double n = (double)(W - 10) * (H - 10) * 3;
    cvr_blotch m = measure(e_spike, sigma);
    double sp = (double)(float)(0.5 + 0.3) - 0.5; /* the spike as stored */
    want *= 3.0 * sp * sp / 0.09; /* on R, G and B */
    assert_true(fabs(m.hf_rms - sqrt(want / n)) <= 1e-12);
    assert_true(fabs(m.err_rms - sqrt(3.0 * sp * sp / n)) <= 1e-15);
}

static void test_mixed_and_errors(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_image a = {0}, b = {0}, u = {0}, small = {0};
    make_pair(ctx, e_checker, &a, &b);
    /* the same error in a u8 image: 0.5 +- 0.05 rounds to 140 / 115 levels against 128 */
    assert_int_equal(cvr_image_alloc(ctx, &u, W, H, CVR_PIXEL_U8), CVR_OK);
    for (size_t p = 0; p < (size_t)W * H; p++)
        for (int c = 0; c < 4; c++) u.u8[4 * p + (size_t)c] = (uint8_t)(c == 3 ? 255 : (a.f32[4 * p] > 0.5f ? 141 : 115));
    cvr_blotch m, m4;
    assert_int_equal(cvr_image_blotch(ctx, &u, &b, 3, CVR_BLOTCH_SIGMA, &m), CVR_OK);
    assert_true(m.hf_fraction > 0.9);
    assert_int_equal(cvr_image_blotch(ctx, &a, &b, 4, CVR_BLOTCH_SIGMA, &m4), CVR_OK); /* A adds zeros */
    cvr_blotch m3;
    assert_int_equal(cvr_image_blotch(ctx, &a, &b, 3, CVR_BLOTCH_SIGMA, &m3), CVR_OK);
    assert_true(fabs(m4.hf_rms - m3.hf_rms * sqrt(3.0 / 4.0)) < 1e-12);
    /* errors: channels, sigma, sizes, NaN, NULL */
    assert_int_equal(cvr_image_blotch(ctx, &a, &b, 2, CVR_BLOTCH_SIGMA, &m), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "channels"));
    assert_int_equal(cvr_image_blotch(ctx, &a, &b, 3, 0.1, &m), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "sigma"));
    assert_int_equal(cvr_image_blotch(ctx, &a, &b, 3, NAN, &m), CVR_ERR_ARG);
    assert_int_equal(cvr_image_blotch(ctx, &a, &b, 3, CVR_BLOTCH_SIGMA, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_image_alloc(ctx, &small, 8, 8, CVR_PIXEL_F32), CVR_OK);
    assert_int_equal(cvr_image_blotch(ctx, &a, &small, 3, CVR_BLOTCH_SIGMA, &m), CVR_ERR_MISMATCH);
    /* an image with no interior (8 <= 2r = 10): all zero, not an error */
    memset(small.f32, 0, sizeof(float) * 8 * 8 * 4);
    assert_int_equal(cvr_image_blotch(ctx, &small, &small, 3, CVR_BLOTCH_SIGMA, &m), CVR_OK);
    assert_true(m.pixels == 0 && m.hf_rms == 0.0 && m.radius == 5);
    a.f32[4 * 100 + 1] = NAN;
    assert_int_equal(cvr_image_blotch(ctx, &a, &b, 3, CVR_BLOTCH_SIGMA, &m), CVR_ERR_NONFINITE);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "not finite"));
    cvr_image_free(&a);
    cvr_image_free(&b);
    cvr_image_free(&u);
    cvr_image_free(&small);
    cvr_ctx_destroy(ctx);
}

/* H7: draws one view of box:9x9x9 by incoherent projection into fb; *prims the primitives */
static cvr_status draw(cvr_renderer *r, cvr_tf *tf, cvr_blend_mode bl, cvr_multipass_fit fit, double u,
                       cvr_raster *ra, cvr_fb *fb, uint64_t *prims)
{
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    o.method = CVR_METHOD_INCOHERENT;
    o.blend = bl;
    o.multipass_fit = fit;
    o.unit_distance = u;
    cvr_fb_clear(fb, 0, 0, 0, 1);
    cvr_status s = cvr_renderer_draw(r, tf, &o, ra, NULL);
    cvr_render_counters c;
    cvr_renderer_counters(r, &c);
    *prims = c.primitives;
    return s;
}

static void test_b7_hook(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    cvr_grid *g = NULL;
    cvr_tf *tf = NULL;
    cvr_renderer *r = NULL;
    cvr_fb *fb = NULL, *ff = NULL;
    cvr_raster *ra = NULL, *rf = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(cvr_grid_synthetic(ctx, "box:9x9x9", &g), CVR_OK);
    assert_int_equal(cvr_tf_create_default(ctx, &tf), CVR_OK);
    double lo[3], hi[3], smin, smax;
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    cvr_grid_bounds(g, lo, hi);
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = 64;
    vp.height = 64;
    cvr_camera cam;
    assert_int_equal(cvr_camera_fit(ctx, &vp, lo, hi, &cam), CVR_OK);
    assert_int_equal(cvr_renderer_create(ctx, g, CVR_METHOD_INCOHERENT, &r), CVR_OK);
    assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
    assert_int_equal(cvr_fb_create(ctx, 64, 64, CVR_FB_U8, &fb), CVR_OK);
    assert_int_equal(cvr_raster_create(ctx, fb, &ra), CVR_OK);
    assert_int_equal(cvr_fb_create(ctx, 64, 64, CVR_FB_F32, &ff), CVR_OK);
    assert_int_equal(cvr_raster_create(ctx, ff, &rf), CVR_OK);
    const double u = 4.0 * cvr_renderer_default_unit_distance(g); /* thin cells: B7 draws one pass */
    uint64_t pl, pm, pm_off, p;
    assert_int_equal(draw(r, tf, CVR_BLEND_LINEAR, CVR_MULTIPASS_CONSISTENT, u, ra, fb, &pl), CVR_OK);
    assert_int_equal(draw(r, tf, CVR_BLEND_MULTIPASS, CVR_MULTIPASS_CONSISTENT, u, ra, fb, &pm), CVR_OK);
    assert_int_equal(pm, pl); /* B7: every thin cell one pass */
    size_t nb = (size_t)64 * 64 * 4;
    uint8_t *with_b7 = malloc(nb);
    assert_non_null(with_b7);
    memcpy(with_b7, cvr_fb_u8(fb), nb);
    assert_int_equal(cvr__renderer_set_b7(r, 2), CVR_ERR_ARG);
    assert_int_equal(cvr__renderer_set_b7(r, 0), CVR_OK);
    assert_int_equal(draw(r, tf, CVR_BLEND_MULTIPASS, CVR_MULTIPASS_CONSISTENT, u, ra, fb, &pm_off), CVR_OK);
    assert_int_equal(pm_off, 2 * pl); /* both passes for every cell, as a float-only raster */
    assert_memory_not_equal(with_b7, cvr_fb_u8(fb), nb);
    /* refused where it does not apply: linear, the paper's fit, a float-only raster */
    assert_int_equal(draw(r, tf, CVR_BLEND_LINEAR, CVR_MULTIPASS_CONSISTENT, u, ra, fb, &p), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "B7"));
    assert_int_equal(draw(r, tf, CVR_BLEND_MULTIPASS, CVR_MULTIPASS_PAPER, u, ra, fb, &p), CVR_ERR_ARG);
    assert_int_equal(draw(r, tf, CVR_BLEND_MULTIPASS, CVR_MULTIPASS_CONSISTENT, u, rf, ff, &p), CVR_ERR_ARG);
    /* back on: the default bytes again */
    assert_int_equal(cvr__renderer_set_b7(r, 1), CVR_OK);
    assert_int_equal(draw(r, tf, CVR_BLEND_MULTIPASS, CVR_MULTIPASS_CONSISTENT, u, ra, fb, &p), CVR_OK);
    assert_int_equal(p, pl);
    assert_memory_equal(with_b7, cvr_fb_u8(fb), nb);
    free(with_b7);
    cvr_raster_destroy(ra);
    cvr_raster_destroy(rf);
    cvr_fb_destroy(fb);
    cvr_fb_destroy(ff);
    cvr_renderer_destroy(r);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

/* D3: cvr diff prints the measure (text and JSON) for a checker error; n/a for a tiny image */
static void test_cli_diff(void **state)
{
    (void)state;
    if (!tu_file_exists(tu_cli())) skip();
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_image a = {0}, b = {0};
    make_pair(ctx, e_checker, &a, &b);
    char pa[1024], pb[1024], pt[1024], cmd[4096], out[8192];
    snprintf(pa, sizeof pa, "%s/blotch_a.exr", tu_tmpdir());
    snprintf(pb, sizeof pb, "%s/blotch_b.exr", tu_tmpdir());
    snprintf(pt, sizeof pt, "%s/blotch_tiny.exr", tu_tmpdir());
    assert_int_equal(cvr_image_write(ctx, pa, &a), CVR_OK);
    assert_int_equal(cvr_image_write(ctx, pb, &b), CVR_OK);
    cvr_image t = {0};
    assert_int_equal(cvr_image_alloc(ctx, &t, 8, 8, CVR_PIXEL_F32), CVR_OK);
    memset(t.f32, 0, sizeof(float) * 8 * 8 * 4);
    assert_int_equal(cvr_image_write(ctx, pt, &t), CVR_OK);
    snprintf(cmd, sizeof cmd, "'%s' diff '%s' '%s' --channels rgb", tu_cli(), pa, pb);
    assert_int_equal(tu_run(cmd, out, sizeof out), 1);
    if (!strstr(out, "blotch: 0.0500000") || !strstr(out, "1.5 px Gaussian blur, RMS over R, G, B; 1 of the error's RMS 0.0500000"))
        fail_msg("%s", out);
    snprintf(cmd, sizeof cmd, "'%s' diff '%s' '%s' --channels rgb --json", tu_cli(), pa, pb);
    assert_int_equal(tu_run(cmd, out, sizeof out), 1);
    if (!strstr(out, "\"blotch\": {\"rms\": 0.0500000") || !strstr(out, "\"sigma\": 1.5, \"pixels\": 2052}"))
        fail_msg("%s", out);
    snprintf(cmd, sizeof cmd, "'%s' diff '%s' '%s'", tu_cli(), pt, pt);
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    if (!strstr(out, "blotch: n/a")) fail_msg("%s", out);
    snprintf(cmd, sizeof cmd, "'%s' diff '%s' '%s' --json", tu_cli(), pt, pt);
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    if (!strstr(out, "\"blotch\": null")) fail_msg("%s", out);
    remove(pa);
    remove(pb);
    remove(pt);
    cvr_image_free(&a);
    cvr_image_free(&b);
    cvr_image_free(&t);
    cvr_ctx_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_smooth_scores_zero), cmocka_unit_test(test_blotches_score_high),
        cmocka_unit_test(test_spike_by_hand),      cmocka_unit_test(test_mixed_and_errors),
        cmocka_unit_test(test_b7_hook),            cmocka_unit_test(test_cli_diff),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
