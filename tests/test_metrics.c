/* test_metrics.c — image metrics (rules M1-M3), SSIM (S1) and the heatmap (H1) on constructed
 * cases with hand-computed values, plus mixed u8/f32 and PNG/EXR comparisons and errors. */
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
#include "support/testutil.h"

static int fctx_setup(void **state)
{
    cvr_ctx *ctx = NULL;
    if (cvr_ctx_create(&ctx) != CVR_OK) return -1;
    *state = ctx;
    return 0;
}
static int fctx_teardown(void **state)
{
    cvr_ctx_destroy(*state);
    return 0;
}

static uint32_t rng = 88172645u;
static uint32_t xorshift(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 17;
    rng ^= rng << 5;
    return rng;
}

static void assert_close(double got, double want, double rel)
{
    if (!(fabs(got - want) <= rel * fabs(want))) fail_msg("got %.17g, want %.17g", got, want);
}

static void make_ramp(cvr_ctx *ctx, cvr_image *img, int w, int h)
{
    assert_int_equal(cvr_image_alloc(ctx, img, w, h, CVR_PIXEL_U8), CVR_OK);
    for (int i = 0; i < w * h; i++) {
        img->u8[i * 4 + 0] = (uint8_t)(i * 7);
        img->u8[i * 4 + 1] = (uint8_t)(100 + i);
        img->u8[i * 4 + 2] = (uint8_t)(250 - i * 3);
        img->u8[i * 4 + 3] = 255;
    }
}

static void test_identical(void **state)
{
    cvr_ctx *ctx = *state;
    cvr_image a, b;
    make_ramp(ctx, &a, 19, 13);
    make_ramp(ctx, &b, 19, 13);
    cvr_metrics m;
    assert_int_equal(cvr_image_metrics(ctx, &a, &b, 0.0, &m), CVR_OK);
    for (int c = 0; c < 5; c++) {
        assert_true(m.rmse[c] == 0.0);
        assert_true(isinf(m.psnr[c]) && m.psnr[c] > 0);
        assert_true(m.max_abs[c] == 0.0);
        assert_true(m.mean_abs[c] == 0.0);
        assert_int_equal(m.over_count[c], 0);
    }
    assert_true(m.ssim == 1.0); /* S1: exactly 1 */
    assert_int_equal(m.width, 19);
    assert_int_equal(m.height, 13);
    double s = 0;
    assert_int_equal(cvr_image_ssim(ctx, &a, &b, &s), CVR_OK);
    assert_true(s == 1.0);
    /* a 1x1 image works too (window cut to one tap) */
    cvr_image one, one2;
    make_ramp(ctx, &one, 1, 1);
    make_ramp(ctx, &one2, 1, 1);
    assert_int_equal(cvr_image_ssim(ctx, &one, &one2, &s), CVR_OK);
    assert_true(s == 1.0);
    cvr_image_free(&one);
    cvr_image_free(&one2);
    cvr_image_free(&a);
    cvr_image_free(&b);
}

static void test_one_pixel_off(void **state)
{
    cvr_ctx *ctx = *state;
    cvr_image a, b;
    make_ramp(ctx, &a, 5, 3);
    make_ramp(ctx, &b, 5, 3);
    b.u8[(1 * 5 + 2) * 4 + 1] += 1; /* pixel (2,1), G, +1/255 */
    cvr_metrics m;
    assert_int_equal(cvr_image_metrics(ctx, &a, &b, 0.0, &m), CVR_OK);
    const double d = 1.0 / 255.0;
    /* M2, by hand: G has one error d among 15 samples; overall one among 60. */
    assert_close(m.rmse[1], d / sqrt(15.0), 1e-14);
    assert_close(m.rmse[4], d / sqrt(60.0), 1e-14);
    assert_close(m.psnr[1], 20.0 * log10(255.0 * sqrt(15.0)), 1e-14); /* 10 log10(15 * 255^2) = 59.8917 dB */
    assert_close(m.psnr[1], 59.891716199, 1e-10);
    assert_close(m.psnr[4], 10.0 * log10(60.0 * 255.0 * 255.0), 1e-14);
    assert_true(m.max_abs[1] == d);
    assert_true(m.max_abs[4] == d);
    assert_close(m.mean_abs[1], d / 15.0, 1e-14);
    assert_close(m.mean_abs[4], d / 60.0, 1e-14);
    for (int c = 0; c < 4; c++) {
        if (c == 1) continue;
        assert_true(m.rmse[c] == 0.0 && isinf(m.psnr[c]) && m.max_abs[c] == 0.0);
        assert_int_equal(m.over_count[c], 0);
    }
    /* M3 at threshold 0: one pixel over in G and overall */
    assert_int_equal(m.over_count[1], 1);
    assert_int_equal(m.over_count[4], 1);
    assert_close(m.over_fraction[4], 1.0 / 15.0, 1e-14);
    assert_true(m.ssim < 1.0 && m.ssim > 0.99);
    /* |d| > t is strict: at t = 1/255 nothing is over; just below, one pixel is */
    assert_int_equal(cvr_image_metrics(ctx, &a, &b, 1.0 / 255.0, &m), CVR_OK);
    assert_int_equal(m.over_count[4], 0);
    assert_true(m.threshold == 1.0 / 255.0);
    assert_int_equal(cvr_image_metrics(ctx, &a, &b, 0.99 / 255.0, &m), CVR_OK);
    assert_int_equal(m.over_count[4], 1);
    /* over_count[4] counts pixels, not samples: two channels of the same pixel count once */
    b.u8[(1 * 5 + 2) * 4 + 0] += 2;
    assert_int_equal(cvr_image_metrics(ctx, &a, &b, 0.0, &m), CVR_OK);
    assert_int_equal(m.over_count[0], 1);
    assert_int_equal(m.over_count[1], 1);
    assert_int_equal(m.over_count[4], 1);
    assert_true(m.max_abs[4] == 2.0 / 255.0);
    assert_close(m.rmse[4], sqrt((1.0 + 4.0) / (255.0 * 255.0) / 60.0), 1e-14);
    cvr_image_free(&a);
    cvr_image_free(&b);
}

static void test_ssim_noise(void **state)
{
    cvr_ctx *ctx = *state;
    cvr_image a, b;
    enum { W = 40, H = 31 };
    assert_int_equal(cvr_image_alloc(ctx, &a, W, H, CVR_PIXEL_F32), CVR_OK);
    assert_int_equal(cvr_image_alloc(ctx, &b, W, H, CVR_PIXEL_F32), CVR_OK);
    for (int i = 0; i < W * H * 4; i++) {
        float v = (float)((i / 4) % W) / (float)W;
        a.f32[i] = v;
        b.f32[i] = v + ((float)(xorshift() >> 8) / 16777216.0f - 0.5f) * 0.2f;
    }
    double sab = 0, sba = 0;
    assert_int_equal(cvr_image_ssim(ctx, &a, &b, &sab), CVR_OK);
    assert_int_equal(cvr_image_ssim(ctx, &b, &a, &sba), CVR_OK);
    assert_true(sab == sba); /* S1: exactly symmetric */
    assert_true(sab < 0.9 && sab > 0.0);
    /* more noise -> lower SSIM */
    cvr_image c;
    assert_int_equal(cvr_image_convert(ctx, &b, CVR_PIXEL_F32, &c), CVR_OK);
    for (int i = 0; i < W * H * 4; i++) c.f32[i] = a.f32[i] + (b.f32[i] - a.f32[i]) * 3.0f;
    double sac = 0;
    assert_int_equal(cvr_image_ssim(ctx, &a, &c, &sac), CVR_OK);
    assert_true(sac < sab);
    /* pure noise vs its negation-ish: SSIM well below 0.5 */
    for (int i = 0; i < W * H * 4; i++) {
        a.f32[i] = (float)(xorshift() >> 8) / 16777216.0f;
        c.f32[i] = (float)(xorshift() >> 8) / 16777216.0f;
    }
    assert_int_equal(cvr_image_ssim(ctx, &a, &c, &sac), CVR_OK);
    assert_true(fabs(sac) < 0.2);
    /* SSIM uses luminance only: changing alpha alone keeps it at 1 */
    cvr_image_free(&b);
    cvr_image d;
    assert_int_equal(cvr_image_convert(ctx, &a, CVR_PIXEL_F32, &d), CVR_OK);
    for (int i = 0; i < W * H; i++) d.f32[i * 4 + 3] = 0.25f;
    assert_int_equal(cvr_image_ssim(ctx, &a, &d, &sac), CVR_OK);
    assert_true(sac == 1.0);
    cvr_image_free(&d);
    cvr_image_free(&a);
    cvr_image_free(&c);
}

static void test_mixed_types_and_files(void **state)
{
    cvr_ctx *ctx = *state;
    cvr_image a, f, r1, r2, h;
    make_ramp(ctx, &a, 9, 7);
    assert_int_equal(cvr_image_convert(ctx, &a, CVR_PIXEL_F32, &f), CVR_OK);
    cvr_metrics m;
    /* M1: a u8 image equals its I2 float conversion exactly */
    assert_int_equal(cvr_image_metrics(ctx, &a, &f, 0.0, &m), CVR_OK);
    assert_true(m.max_abs[4] == 0.0);
    assert_true(m.ssim == 1.0);
    /* PNG vs float EXR of the same image: identical; vs half EXR: within half rounding */
    char pp[512], pe[512], ph[512];
    snprintf(pp, sizeof pp, "%s/m.png", tu_tmpdir());
    snprintf(pe, sizeof pe, "%s/m.exr", tu_tmpdir());
    snprintf(ph, sizeof ph, "%s/mh.exr", tu_tmpdir());
    assert_int_equal(cvr_image_write(ctx, pp, &a), CVR_OK);
    assert_int_equal(cvr_image_write(ctx, pe, &a), CVR_OK);
    assert_int_equal(cvr_image_write_exr(ctx, ph, &a, 1), CVR_OK);
    assert_int_equal(cvr_image_read(ctx, pp, &r1), CVR_OK);
    assert_int_equal(cvr_image_read(ctx, pe, &r2), CVR_OK);
    assert_int_equal(r1.type, CVR_PIXEL_U8);
    assert_int_equal(r2.type, CVR_PIXEL_F32);
    assert_int_equal(cvr_image_metrics(ctx, &r1, &r2, 0.0, &m), CVR_OK);
    assert_true(m.max_abs[4] == 0.0);
    cvr_image_free(&r2);
    assert_int_equal(cvr_image_read(ctx, ph, &h), CVR_OK);
    assert_int_equal(cvr_image_metrics(ctx, &r1, &h, 0.0, &m), CVR_OK);
    assert_true(m.max_abs[4] > 0.0);
    assert_true(m.max_abs[4] <= 0x1p-12); /* half has 11 significant bits on [0.5,1] */
    assert_int_equal(cvr_image_metrics(ctx, &h, &r1, 0x1p-12, &m), CVR_OK);
    assert_int_equal(m.over_count[4], 0);
    cvr_image_free(&h);
    cvr_image_free(&r1);
    /* u8 vs u8 uses v/255 in double; an off-by-one through f32 compares the same way */
    f.f32[0] = 8.0f / 255.0f; /* a.u8[0] is 0 */
    assert_int_equal(cvr_image_metrics(ctx, &a, &f, 0.0, &m), CVR_OK);
    assert_true(m.max_abs[0] == (double)(8.0f / 255.0f));
    cvr_image_free(&f);
    cvr_image_free(&a);
}

static void test_metric_errors(void **state)
{
    cvr_ctx *ctx = *state;
    cvr_image a, b, f;
    make_ramp(ctx, &a, 5, 3);
    make_ramp(ctx, &b, 3, 5);
    cvr_metrics m;
    double s;
    assert_int_equal(cvr_image_metrics(ctx, &a, &b, 0.0, &m), CVR_ERR_MISMATCH);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "5x3 vs 3x5"));
    assert_int_equal(cvr_image_ssim(ctx, &a, &b, &s), CVR_ERR_MISMATCH);
    cvr_image hm;
    assert_int_equal(cvr_image_heatmap(ctx, &a, &b, 0.0, &hm, NULL), CVR_ERR_MISMATCH);
    assert_null(hm.u8);
    assert_int_equal(cvr_image_metrics(ctx, &a, &a, -1.0, &m), CVR_ERR_ARG);
    assert_int_equal(cvr_image_metrics(ctx, &a, &a, NAN, &m), CVR_ERR_ARG);
    assert_int_equal(cvr_image_metrics(ctx, &a, NULL, 0.0, &m), CVR_ERR_ARG);
    assert_int_equal(cvr_image_metrics(ctx, &a, &a, 0.0, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_image_ssim(ctx, &a, &a, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_image_heatmap(ctx, &a, &a, 0.0, NULL, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_image_heatmap(ctx, &a, &a, NAN, &hm, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_image_convert(ctx, &a, CVR_PIXEL_F32, &f), CVR_OK);
    f.f32[4 * 6 + 2] = NAN; /* pixel (1,1) B */
    assert_int_equal(cvr_image_metrics(ctx, &a, &f, 0.0, &m), CVR_ERR_NONFINITE);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "pixel (1, 1) channel B"));
    assert_int_equal(cvr_image_ssim(ctx, &f, &a, &s), CVR_ERR_NONFINITE);
    f.f32[4 * 6 + 2] = INFINITY;
    assert_int_equal(cvr_image_heatmap(ctx, &a, &f, 0.0, &hm, NULL), CVR_ERR_NONFINITE);
    cvr_image_free(&f);
    cvr_image_free(&a);
    cvr_image_free(&b);
}

static void test_heatmap(void **state)
{
    cvr_ctx *ctx = *state;
    /* H1 stops and interpolation */
    uint8_t rgb[3];
    const double ts[8] = {0.0, 0.25, 0.5, 0.75, 1.0, 0.375, -3.0, 7.0};
    const uint8_t want[8][3] = {{0, 0, 0}, {0, 0, 255}, {0, 255, 0}, {255, 255, 0}, {255, 0, 0}, {0, 128, 128}, {0, 0, 0}, {255, 0, 0}};
    for (int i = 0; i < 8; i++) {
        cvr_heatmap_colour(ts[i], rgb);
        assert_memory_equal(rgb, want[i], 3);
    }
    cvr_heatmap_colour(0.125, rgb); /* half way black -> blue: 127.5 -> 128 */
    assert_int_equal(rgb[2], 128);
    cvr_heatmap_colour(NAN, rgb);
    assert_int_equal(rgb[0] | rgb[1] | rgb[2], 0);
    /* a known error pattern: errors 0, m/4, m/2, 3m/4, m, 2m with m = 0.5 (exact in float) */
    cvr_image a, b, hm;
    assert_int_equal(cvr_image_alloc(ctx, &a, 3, 2, CVR_PIXEL_F32), CVR_OK);
    assert_int_equal(cvr_image_alloc(ctx, &b, 3, 2, CVR_PIXEL_F32), CVR_OK);
    const float err[6] = {0.0f, 0.125f, 0.25f, 0.375f, 0.5f, 1.0f};
    for (int p = 0; p < 6; p++) b.f32[p * 4 + (p % 4)] = (p % 2 ? -1.0f : 1.0f) * err[p]; /* sign and channel vary */
    double used = -1;
    assert_int_equal(cvr_image_heatmap(ctx, &a, &b, 0.5, &hm, &used), CVR_OK);
    assert_true(used == 0.5);
    assert_int_equal(hm.type, CVR_PIXEL_U8);
    const uint8_t wantp[6][4] = {{0, 0, 0, 255}, {0, 0, 255, 255}, {0, 255, 0, 255}, {255, 255, 0, 255}, {255, 0, 0, 255}, {255, 0, 0, 255}};
    for (int p = 0; p < 6; p++) assert_memory_equal(hm.u8 + p * 4, wantp[p], 4);
    cvr_image_free(&hm);
    /* scale_max <= 0: the largest error (1.0) is used */
    assert_int_equal(cvr_image_heatmap(ctx, &a, &b, 0.0, &hm, &used), CVR_OK);
    assert_true(used == 1.0);
    const uint8_t want_auto[6][4] = {{0, 0, 0, 255}, {0, 0, 128, 255}, {0, 0, 255, 255}, {0, 128, 128, 255}, {0, 255, 0, 255}, {255, 0, 0, 255}};
    for (int p = 0; p < 6; p++) assert_memory_equal(hm.u8 + p * 4, want_auto[p], 4);
    cvr_image_free(&hm);
    /* identical images: max 0, all black */
    assert_int_equal(cvr_image_heatmap(ctx, &a, &a, -1.0, &hm, &used), CVR_OK);
    assert_true(used == 0.0);
    for (int p = 0; p < 6; p++) assert_memory_equal(hm.u8 + p * 4, wantp[0], 4);
    cvr_image_free(&hm);
    /* u8 inputs: an error of 2/255 at scale 4/255 -> green */
    cvr_image c, d;
    assert_int_equal(cvr_image_alloc(ctx, &c, 2, 1, CVR_PIXEL_U8), CVR_OK);
    assert_int_equal(cvr_image_alloc(ctx, &d, 2, 1, CVR_PIXEL_U8), CVR_OK);
    d.u8[6] = 2;
    assert_int_equal(cvr_image_heatmap(ctx, &c, &d, 4.0 / 255.0, &hm, NULL), CVR_OK);
    const uint8_t g[4] = {0, 255, 0, 255};
    assert_memory_equal(hm.u8 + 4, g, 4);
    cvr_image_free(&hm);
    cvr_image_free(&c);
    cvr_image_free(&d);
    cvr_image_free(&a);
    cvr_image_free(&b);
}

/* M4/H2: a pair that differs only in A; rgb (3) sees no difference overall, rgba (4) does; a
 * pair that differs in G and A gives overall over exactly the compared channels. */
static void test_channels(void **state)
{
    cvr_ctx *ctx = *state;
    cvr_image a, b, hm;
    make_ramp(ctx, &a, 5, 3);
    make_ramp(ctx, &b, 5, 3);
    b.u8[(1 * 5 + 2) * 4 + 3] = 250; /* A differs by 5 levels at one pixel */
    cvr_metrics m3, m4, m;
    assert_int_equal(cvr_image_metrics_channels(ctx, &a, &b, 0.0, 3, &m3), CVR_OK);
    assert_int_equal(cvr_image_metrics_channels(ctx, &a, &b, 0.0, 4, &m4), CVR_OK);
    assert_int_equal(cvr_image_metrics(ctx, &a, &b, 0.0, &m), CVR_OK);
    assert_memory_equal(&m, &m4, sizeof m); /* cvr_image_metrics is channels = 4 */
    const double d = 5.0 / 255.0;
    assert_true(m3.rmse[4] == 0.0 && isinf(m3.psnr[4]) && m3.max_abs[4] == 0.0 && m3.mean_abs[4] == 0.0);
    assert_int_equal(m3.over_count[4], 0);
    assert_true(m3.over_fraction[4] == 0.0);
    /* A still reported at index 3 (informational) */
    assert_true(m3.max_abs[3] == d);
    assert_int_equal(m3.over_count[3], 1);
    assert_close(m3.rmse[3], d / sqrt(15.0), 1e-14);
    assert_close(m4.rmse[4], d / sqrt(60.0), 1e-14);
    assert_true(m4.max_abs[4] == d);
    assert_int_equal(m4.over_count[4], 1);
    /* G +1 at another pixel: rgb overall over 45 samples, rgba over 60 */
    b.u8[(0 * 5 + 1) * 4 + 1] += 1;
    const double g = 1.0 / 255.0;
    assert_int_equal(cvr_image_metrics_channels(ctx, &a, &b, 0.0, 3, &m3), CVR_OK);
    assert_int_equal(cvr_image_metrics_channels(ctx, &a, &b, 0.0, 4, &m4), CVR_OK);
    assert_close(m3.rmse[4], g / sqrt(45.0), 1e-14);
    assert_close(m3.mean_abs[4], g / 45.0, 1e-14);
    assert_close(m3.psnr[4], 10.0 * log10(45.0 * 255.0 * 255.0), 1e-14);
    assert_true(m3.max_abs[4] == g);
    assert_int_equal(m3.over_count[4], 1);
    assert_close(m4.rmse[4], sqrt((1.0 + 25.0) / (255.0 * 255.0) / 60.0), 1e-14);
    assert_close(m4.mean_abs[4], (1.0 + 5.0) / 255.0 / 60.0, 1e-14);
    assert_true(m4.max_abs[4] == d);
    assert_int_equal(m4.over_count[4], 2);
    assert_true(m3.ssim == m4.ssim); /* S1 never uses alpha */
    /* bad channel counts */
    assert_int_equal(cvr_image_metrics_channels(ctx, &a, &b, 0.0, 2, &m), CVR_ERR_ARG);
    assert_int_equal(cvr_image_metrics_channels(ctx, &a, &b, 0.0, 5, &m), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "channels"));
    /* H2: heatmap over RGB ignores A; over RGBA sees it */
    double used = -1;
    assert_int_equal(cvr_image_heatmap_channels(ctx, &a, &b, 0.0, 3, &hm, &used), CVR_OK);
    assert_true(used == g);
    const uint8_t red[4] = {255, 0, 0, 255}, black[4] = {0, 0, 0, 255};
    assert_memory_equal(hm.u8 + (0 * 5 + 1) * 4, red, 4);
    assert_memory_equal(hm.u8 + (1 * 5 + 2) * 4, black, 4);
    cvr_image_free(&hm);
    assert_int_equal(cvr_image_heatmap_channels(ctx, &a, &b, 0.0, 4, &hm, &used), CVR_OK);
    assert_true(used == d);
    assert_memory_equal(hm.u8 + (1 * 5 + 2) * 4, red, 4);
    cvr_image h4;
    assert_int_equal(cvr_image_heatmap(ctx, &a, &b, 0.0, &h4, NULL), CVR_OK);
    assert_memory_equal(hm.u8, h4.u8, 5 * 3 * 4);
    cvr_image_free(&h4);
    cvr_image_free(&hm);
    assert_int_equal(cvr_image_heatmap_channels(ctx, &a, &b, 0.0, 0, &hm, NULL), CVR_ERR_ARG);
    cvr_image_free(&a);
    cvr_image_free(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_identical, fctx_setup, fctx_teardown),
        cmocka_unit_test_setup_teardown(test_one_pixel_off, fctx_setup, fctx_teardown),
        cmocka_unit_test_setup_teardown(test_ssim_noise, fctx_setup, fctx_teardown),
        cmocka_unit_test_setup_teardown(test_mixed_types_and_files, fctx_setup, fctx_teardown),
        cmocka_unit_test_setup_teardown(test_metric_errors, fctx_setup, fctx_teardown),
        cmocka_unit_test_setup_teardown(test_heatmap, fctx_setup, fctx_teardown),
        cmocka_unit_test_setup_teardown(test_channels, fctx_setup, fctx_teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
