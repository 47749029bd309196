/* test_raster_lost_quiet.c — issue 32's raster shortcuts (src/raster/raster_triangle.c): R16c,
 * the lean fast walks of an 8-bit-only raster skip the lost count that R16b never reports unless
 * the test hook cvr__raster_count_lost asks for it (then they count what the reference paths
 * count), with the same bytes either way and the saturated count always kept; R7e, mask_fits
 * skipped for small vertex spreads, gives the bytes and counters of the reference traversal. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdlib.h>
#include <string.h>
#include "cvr.h"
#include "raster/raster_internal.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* the 2-thread rasters start the raster's pool */

static cvr_vertex V(double x, double y, double r, double g, double b, double a)
{
    cvr_vertex v = {(float)x, (float)y, 0.0f, (float)r, (float)g, (float)b, (float)a};
    return v;
}

typedef struct out {
    uint8_t *px;
    cvr_raster_stats raw, pub;
} out;

/* scene 0: 1000 faint layers of one small triangle (alpha 1/255: 872 of them lost in 8 bits,
 * tests/test_raster.c) and 30 larger faint triangles; scene 1: the same drawn (ONE, ONE) on
 * grey, which saturates. count: cvr__raster_count_lost; debug: cvr__raster_debug flags set
 * after it (R16c: they keep it). */
static void draw(int scene, int threads, cvr_product_rule rule, int count, unsigned debug, out *o)
{
    cvr_ctx *ctx = NULL;
    cvr_fb *fb = NULL;
    cvr_raster *r = NULL;
    const int W = 40, H = 40;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(cvr_fb_create(ctx, W, H, CVR_FB_U8, &fb), CVR_OK);
    assert_int_equal(cvr_raster_create(ctx, fb, &r), CVR_OK);
    assert_int_equal(cvr_raster_threads(r, threads), CVR_OK);
    cvr__raster_count_lost(r, count);
    cvr__raster_debug(r, debug);
    cvr_fb_clear(fb, scene ? 0.5f : 0.0f, 0.5f, 0.5f, 0.0f);
    if (scene) assert_int_equal(cvr_raster_blend(r, CVR_BF_ONE, CVR_BF_ONE), CVR_OK);
    else assert_int_equal(cvr_raster_blend(r, CVR_BF_SA, CVR_BF_MSA), CVR_OK);
    assert_int_equal(cvr_raster_product_rule(r, rule), CVR_OK);
    const double a = 1.0 / 255;
    for (int k = 0; k < 1000; k++) {
        cvr_vertex v[3] = {V(3.0, 3.0, 1, 1, 1, a), V(4.0, 3.0, 1, 1, 1, a), V(3.5, 4.0, 1, 1, 1, a)};
        assert_int_equal(cvr_raster_triangle(r, &v[0], &v[1], &v[2]), CVR_OK);
    }
    for (int k = 0; k < 30; k++) { /* 5..12 px boxes, rows of both owners with 2 threads */
        const double x = 2 + k, y = 1 + (k * 7) % 25, s = 5 + k % 8;
        cvr_vertex v[3] = {V(x, y, 0.2, 0.9, 0.4, 0.02), V(x + s, y + 1, 0.9, 0.1, 0.3, 0.01),
                           V(x + 1, y + s, 0.5, 0.5, 1.0, 0.03)};
        assert_int_equal(cvr_raster_triangle(r, &v[0], &v[1], &v[2]), CVR_OK);
    }
    assert_int_equal(cvr_raster_flush(r), CVR_OK);
    cvr__raster_stats_raw(r, &o->raw, NULL);
    cvr_raster_get_stats(r, &o->pub, NULL);
    o->px = malloc((size_t)W * H * 4);
    assert_non_null(o->px);
    memcpy(o->px, cvr_fb_u8(fb), (size_t)W * H * 4);
    cvr_raster_destroy(r);
    cvr_fb_destroy(fb);
    cvr_ctx_destroy(ctx);
}

static void same_bytes(const out *a, const out *b)
{
    assert_memory_equal(a->px, b->px, 40 * 40 * 4);
    assert_int_equal(a->raw.fragments, b->raw.fragments);
    assert_int_equal(a->raw.saturated, b->raw.saturated);
}

/* R16c: quiet by default, counted on request (the reference blend's count), the same bytes */
static void test_lost_on_request(void **state)
{
    (void)state;
    static const cvr_product_rule rules[2] = {CVR_PRODUCT_ROUND, CVR_PRODUCT_TRUNC};
    for (int q = 0; q < 2; q++)
        for (int t = 1; t <= 2; t++) {
            out quiet, counted, ref, kept;
            draw(0, t, rules[q], 0, 0, &quiet);
            draw(0, t, rules[q], 1, 0, &counted);
            draw(0, t, rules[q], 0, CVR__DBG_REF_BLEND, &ref); /* the general path counts always */
            draw(0, t, rules[q], 1, CVR__DBG_NO_AVX2, &kept);  /* set after count_lost: kept */
            same_bytes(&quiet, &counted);
            same_bytes(&quiet, &ref);
            same_bytes(&quiet, &kept);
            assert_true(quiet.raw.fragments > 1000);
            assert_int_equal(quiet.raw.lost, 0);
            assert_true(counted.raw.lost >= 872);
            assert_int_equal(counted.raw.lost, ref.raw.lost);
            assert_int_equal(kept.raw.lost, ref.raw.lost);
            /* what the library reports does not change (R16b) */
            assert_true(quiet.pub.lost == CVR_RASTER_NOT_COUNTED && counted.pub.lost == CVR_RASTER_NOT_COUNTED);
            free(quiet.px);
            free(counted.px);
            free(ref.px);
            free(kept.px);
        }
}

/* R16c keeps (ONE, ONE)'s saturated count, which is reported with any buffer */
static void test_saturated_kept(void **state)
{
    (void)state;
    for (int t = 1; t <= 2; t++) {
        out quiet, ref;
        draw(1, t, CVR_PRODUCT_ROUND, 0, 0, &quiet);
        draw(1, t, CVR_PRODUCT_ROUND, 0, CVR__DBG_REF_BLEND, &ref);
        same_bytes(&quiet, &ref);
        assert_true(quiet.pub.saturated > 100);
        assert_int_equal(quiet.pub.saturated, ref.pub.saturated);
        free(quiet.px);
        free(ref.px);
    }
}

static uint64_t rng = 0x2545F4914F6CDD1Dull;
static double unit(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) * (1.0 / 9007199254740992.0);
}

/* R7e: boxes up to 16 px wide whose vertices are up to ~80 px apart (slivers, tall and
 * clipped ones: both sides of the 2^14 sub-pixel bound) in a 96 x 96 buffer, and triangles up to
 * 3000 px across seen through a 12 px wide buffer (boxes narrow, edge functions far beyond 32-bit
 * lanes: mask_fits says 0 and must still be asked), drawn by the fast walks and by the reference
 * traversal (R7b, every box pixel tested): the same bytes and fragments. */
static void test_small_spread_shortcut(void **state)
{
    (void)state;
    for (int geo = 0; geo < 2; geo++) {
        const int W = geo ? 12 : 96, H = 96;
        const double span = geo ? 3000 : 72;
        const int n = 600 / tu_thin() + 50; /* T1: fewer under TSan (single-threaded drawing) */
        uint8_t *img[2];
        uint64_t frags[2];
        for (int ref = 0; ref < 2; ref++) {
            cvr_ctx *ctx = NULL;
            cvr_fb *fb = NULL;
            cvr_raster *r = NULL;
            assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
            assert_int_equal(cvr_fb_create(ctx, W, H, CVR_FB_U8, &fb), CVR_OK);
            assert_int_equal(cvr_raster_create(ctx, fb, &r), CVR_OK);
            assert_int_equal(cvr_raster_threads(r, 1), CVR_OK);
            if (ref) cvr__raster_debug(r, CVR__DBG_REF_SPAN);
            assert_int_equal(cvr_raster_blend(r, CVR_BF_SA, CVR_BF_MSA), CVR_OK);
            cvr_fb_clear(fb, 0.1f, 0.2f, 0.3f, 0.0f);
            rng = 0x2545F4914F6CDD1Dull;
            for (int k = 0; k < n; k++) {
                double x = unit() * (W + 20) - 10, y = unit() * (H + 40) - 20;
                const double wd = geo ? span * unit() : 1 + unit() * 14, ht = 8 + unit() * span, tilt = unit() * 6 - 3;
                if (geo) x -= wd * unit(); /* a far vertex on either side of the strip */
                if (geo) y -= ht * unit();
                cvr_vertex v[3] = {V(x, y, unit(), unit(), unit(), 0.1 + 0.8 * unit()),
                                   V(x + wd, y + tilt + unit() * ht * 0.5, unit(), unit(), unit(), 0.1 + 0.8 * unit()),
                                   V(x + unit() * wd, y + ht, unit(), unit(), unit(), 0.1 + 0.8 * unit())};
                assert_int_equal(cvr_raster_triangle(r, &v[0], &v[1], &v[2]), CVR_OK);
            }
            assert_int_equal(cvr_raster_flush(r), CVR_OK);
            cvr_raster_stats st;
            cvr_raster_get_stats(r, &st, NULL);
            frags[ref] = st.fragments;
            img[ref] = malloc((size_t)W * H * 4);
            assert_non_null(img[ref]);
            memcpy(img[ref], cvr_fb_u8(fb), (size_t)W * H * 4);
            cvr_raster_destroy(r);
            cvr_fb_destroy(fb);
            cvr_ctx_destroy(ctx);
        }
        assert_true(frags[0] > 1000);
        assert_int_equal(frags[0], frags[1]);
        assert_memory_equal(img[0], img[1], (size_t)W * H * 4);
        free(img[0]);
        free(img[1]);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lost_on_request),
        cmocka_unit_test(test_saturated_kept),
        cmocka_unit_test(test_small_spread_shortcut),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
