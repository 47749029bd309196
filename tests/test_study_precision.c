/* test_study_precision.c — the light accounting of `cvr study precision` (rules TP5-TP9 of
 * src/study/study_precision.c): the hand case of issue 27 (one pixel, 100 fragments of white at
 * alpha 0.6/255 read 100 in 8 bits against the exact 53.5; at 0.4/255 nothing appears) drawn
 * through the raster and checked against the light function; the study's intensity columns
 * consistent with each other; the constant-extinction sweep's cliff (the 8-bit image black, the
 * float one not); and a bad --extinction refused. */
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
#include "study/study_precision.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: the studies run cases through the library's renderer */

static cvr_ctx *ctx;

static int setup(void **state)
{
    (void)state;
    return cvr_ctx_create(&ctx) == CVR_OK ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    cvr_ctx_destroy(ctx);
    return 0;
}

/* One pixel, n points of white at alpha a over black with (SA, MSA), both buffers: the 8-bit
 * and float images. */
static void hand_pixel(int n, double a, cvr_image *u8, cvr_image *f32)
{
    cvr_fb *fb = NULL;
    cvr_raster *r = NULL;
    assert_int_equal(cvr_fb_create(ctx, 1, 1, CVR_FB_BOTH, &fb), CVR_OK);
    assert_int_equal(cvr_raster_create(ctx, fb, &r), CVR_OK);
    assert_int_equal(cvr_raster_threads(r, 1), CVR_OK);
    assert_int_equal(cvr_raster_blend(r, CVR_BF_SA, CVR_BF_MSA), CVR_OK);
    cvr_vertex p = {0.5f, 0.5f, 0.0f, 1.0f, 1.0f, 1.0f, (float)a};
    for (int k = 0; k < n; k++) assert_int_equal(cvr_raster_point(r, &p), CVR_OK);
    assert_int_equal(cvr_raster_flush(r), CVR_OK);
    assert_int_equal(cvr_fb_to_image(ctx, fb, CVR_PIXEL_U8, u8), CVR_OK);
    assert_int_equal(cvr_fb_to_image(ctx, fb, CVR_PIXEL_F32, f32), CVR_OK);
    cvr_raster_destroy(r);
    cvr_fb_destroy(fb);
}

static void test_hand_case(void **state)
{
    (void)state;
    /* alpha 0.6/255: the 8-bit alpha rounds to 1, each fragment adds P(255,1) = 1 and keeps d
     * (P(d,254) = d for d <= 127): 100 per channel. The exact composite is 255(1 - (1 - a)^100). */
    const double a6 = 0.6 / 255, a4 = 0.4 / 255;
    const double exact6 = 255.0 * (1.0 - pow(1.0 - a6, 100)), exact4 = 255.0 * (1.0 - pow(1.0 - a4, 100));
    assert_true(fabs(exact6 - 53.52) < 0.01 && fabs(exact4 - 37.05) < 0.01);
    cvr_image u8, f32;
    cvr__precision_light L;
    hand_pixel(100, a6, &u8, &f32);
    for (int c = 0; c < 3; c++) assert_int_equal(u8.u8[c], 100);
    assert_true(fabs(255.0 * f32.f32[0] - exact6) < 0.01); /* the float buffer composites in float */
    assert_int_equal(cvr__precision_light_of(ctx, &u8, &f32, NULL, &L), CVR_OK);
    const double F6 = 255.0 * (double)f32.f32[0];
    assert_int_equal(L.covered, 1);
    assert_true(fabs(L.intensity_a - 300.0) < 1e-9);
    assert_true(fabs(L.intensity_b - 3 * F6) < 1e-9);
    assert_true(fabs(L.gained - 3 * (100.0 - F6)) < 1e-9); /* 3 x 46.48: rounding up */
    assert_true(fabs(L.gained - 3 * (100.0 - exact6)) < 0.03);
    assert_true(L.lost == 0.0);
    for (int c = 0; c < 3; c++) assert_true(fabs(L.mean[c] - (100.0 - F6)) < 1e-9);
    assert_true(L.min == L.median && L.median == L.max && fabs(L.max - (100.0 - F6)) < 1e-9);
    cvr_image_free(&u8);
    cvr_image_free(&f32);

    /* alpha 0.4/255: the 8-bit alpha rounds to 0, nothing appears; the float pixel reaches 37.05 */
    hand_pixel(100, a4, &u8, &f32);
    for (int c = 0; c < 3; c++) assert_int_equal(u8.u8[c], 0);
    assert_int_equal(cvr__precision_light_of(ctx, &u8, &f32, NULL, &L), CVR_OK);
    const double F4 = 255.0 * (double)f32.f32[0];
    assert_true(fabs(F4 - exact4) < 0.01);
    assert_int_equal(L.covered, 1);
    assert_true(L.gained == 0.0);
    assert_true(fabs(L.lost - 3 * F4) < 1e-9); /* 3 x 37.05: all of it lost */
    assert_true(fabs(L.median + F4) < 1e-9);
    /* an empty comparison: nothing covered, no light */
    cvr_image z = {0, 0, CVR_PIXEL_U8, NULL, NULL};
    assert_int_equal(cvr_image_alloc(ctx, &z, 1, 1, CVR_PIXEL_U8), CVR_OK);
    assert_int_equal(cvr__precision_light_of(ctx, &z, &z, NULL, &L), CVR_OK);
    assert_int_equal(L.covered, 0);
    assert_true(L.lost == 0.0 && L.gained == 0.0 && L.median == 0.0);
    /* different sizes are refused with a message */
    cvr_image two = {0, 0, CVR_PIXEL_U8, NULL, NULL};
    assert_int_equal(cvr_image_alloc(ctx, &two, 2, 1, CVR_PIXEL_U8), CVR_OK);
    assert_int_equal(cvr__precision_light_of(ctx, &z, &two, NULL, &L), CVR_ERR_DIMS);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "differ in size"));
    cvr_image_free(&two);
    cvr_image_free(&z);
    cvr_image_free(&u8);
    cvr_image_free(&f32);
}

static cvr_study *run(const char *const *opts, cvr_status want)
{
    cvr_study *s = NULL;
    assert_int_equal(cvr_study_create(ctx, "precision", &s), CVR_OK);
    for (size_t i = 0; opts[i]; i += 2)
        if (cvr_study_set(s, opts[i], opts[i + 1]) != CVR_OK) fail_msg("%s: %s", opts[i], cvr_ctx_errmsg(ctx));
    cvr_status st = cvr_study_run(s, NULL, NULL);
    if (st != want) fail_msg("run: %s", cvr_ctx_errmsg(ctx));
    return s;
}

static double num(const cvr_study *s, size_t row, const char *name)
{
    for (size_t i = 0; i < cvr_study_num_columns(s); i++)
        if (!strcmp(cvr_study_column(s, i), name)) {
            const char *v = cvr_study_value(s, row, i);
            assert_non_null(v);
            return strtod(v, NULL);
        }
    fail_msg("no column %s", name);
    return NAN;
}

static const char *txt(const cvr_study *s, size_t row, const char *name)
{
    for (size_t i = 0; i < cvr_study_num_columns(s); i++)
        if (!strcmp(cvr_study_column(s, i), name)) return cvr_study_value(s, row, i);
    fail_msg("no column %s", name);
    return NULL;
}

static void test_study_columns(void **state)
{
    (void)state;
    /* ramp at opacity 1, then two constant extinctions: 0.3 shows, 0.0002 is below half an
     * 8-bit step in every fragment (the cliff of issue 27: the 8-bit image black) */
    static const char *const opts[] = {"grid", "box:3x3x3", "refine", "1,2", "opacity", "1", "extinction", "0.3,0.0002",
                                       "dither", "off", "product", "round", "size", "24x24", "threads", "1", "jobs", "1",
                                       NULL};
    cvr_study *s = run(opts, CVR_OK);
    assert_int_equal(cvr_study_num_rows(s), 6); /* 2 refinements x (1 opacity + 2 extinctions) */
    static const char *const kind[6] = {"ramp", "ramp", "constant", "constant", "constant", "constant"};
    static const double op[6] = {1, 1, 0.3, 0.0002, 0.3, 0.0002};
    for (size_t r = 0; r < 6; r++) {
        assert_string_equal(txt(s, r, "status"), "ok");
        assert_string_equal(txt(s, r, "opacity_tf"), kind[r]); /* TP9: the ramp first */
        assert_true(num(s, r, "opacity") == op[r]);
        double lost = num(s, r, "light_lost"), gained = num(s, r, "light_gained");
        double iu = num(s, r, "intensity_u8"), ifl = num(s, r, "intensity_f32");
        /* TP6: the net of lost and gained is the difference of the images' light */
        assert_true(fabs((gained - lost) - (iu - ifl)) < 1e-6 * (1 + ifl));
        assert_true(ifl > 0 && lost >= 0 && gained >= 0);
        assert_true(fabs(num(s, r, "light_lost_fraction") - lost / ifl) < 1e-6);
        assert_true(fabs(num(s, r, "fragment_contribution") - ifl / num(s, r, "fragments")) < 1e-6 * ifl);
        assert_true(num(s, r, "covered_px") > 0 && num(s, r, "covered_px") <= 24 * 24);
        /* TP7: the spread brackets the median, and the channel means lie within it */
        double mn = num(s, r, "signed_u8_f32_min"), md = num(s, r, "signed_u8_f32_median"),
               mx = num(s, r, "signed_u8_f32_max");
        assert_true(mn <= md && md <= mx);
        assert_true(num(s, r, "signed_u8_f32_r") >= mn && num(s, r, "signed_u8_f32_r") <= mx);
        assert_true(num(s, r, "signed_u8_oracle_min") <= num(s, r, "signed_u8_oracle_max"));
    }
    /* the cliff: every fragment lost, the 8-bit image black, the float one lit */
    for (size_t r = 3; r < 6; r += 2) {
        assert_true(num(s, r, "lost_fraction") > 0.99);
        assert_true(num(s, r, "intensity_u8") == 0.0);
        assert_true(num(s, r, "light_lost_fraction") == 1.0);
        assert_true(num(s, r, "signed_u8_f32_max") <= 0.0);
    }
    /* the visible extinction is not all lost */
    assert_true(num(s, 2, "light_lost_fraction") < 0.5);
    cvr_study_destroy(s);

    /* --extinction none: the ramp alone */
    static const char *const none[] = {"grid", "box:3x3x3", "refine", "1", "opacity", "1", "extinction", "none",
                                       "dither", "off", "product", "round", "size", "8x8", "threads", "1", "jobs", "1",
                                       NULL};
    s = run(none, CVR_OK);
    assert_int_equal(cvr_study_num_rows(s), 1);
    assert_string_equal(txt(s, 0, "opacity_tf"), "ramp");
    cvr_study_destroy(s);
    /* a bad --extinction is refused with a message */
    static const char *const bad[] = {"grid", "box:3x3x3", "refine", "1", "extinction", "0.1,-2", "size", "8x8", NULL};
    s = run(bad, CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "--extinction"));
    cvr_study_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hand_case),
        cmocka_unit_test(test_study_columns),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
