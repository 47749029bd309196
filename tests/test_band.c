/* test_band.c — banded transfer functions (paper §4, src/explore/band_index.c): the 256 × 256 min/max
 * index against a brute-force scan, the band selection keeps every cell the band can reach,
 * the single-band transfer function, and renders of the selection equal to renders of all cells
 * byte for byte (the cells left out contribute nothing), for several methods. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cvr.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

static uint64_t rng = 0x9E3779B97F4A7C15ull;
static double unit(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) * (1.0 / 9007199254740992.0);
}

static cvr_grid *synth(cvr_ctx *ctx, const char *spec)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(ctx, spec, &g), CVR_OK);
    return g;
}

/* B1: every unblanked cell in exactly the bucket of its (bin(min), bin(max)), ascending. */
static void test_index_buckets(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    static const char *specs[] = {"warped:9x8x7", "ogrid:5x17x4", "graded:8x8x5", "box:4x4x4", "warped:7x7x7"};
    for (size_t s = 0; s < sizeof specs / sizeof specs[0]; s++) {
        cvr_grid *g = synth(ctx, specs[s]);
        if (s == 4) { /* with IBLANK holes: blanked cells are in no bucket */
            int32_t *ib = NULL;
            assert_int_equal(cvr_grid_enable_iblank(ctx, g, &ib), CVR_OK);
            for (size_t p = 0; p < cvr_grid_num_points(g); p += 17) ib[p] = 0;
            assert_int_equal(cvr_grid_finalize(ctx, g), CVR_OK);
            size_t nb = 0;
            for (size_t c = 0; c < cvr_grid_num_cells(g); c++) nb += (size_t)cvr_grid_cell_blanked(g, c);
            assert_true(nb > 10);
        }
        cvr_band_index *idx = NULL;
        assert_int_equal(cvr_band_index_create(ctx, g, &idx), CVR_OK);
        const size_t nc = cvr_grid_num_cells(g);
        size_t *seen = calloc(nc, sizeof *seen), total = 0;
        assert_non_null(seen);
        for (int r = 0; r < 256; r++)
            for (int c = 0; c < 256; c++) {
                const uint32_t *cells = NULL;
                size_t n = cvr_band_index_bucket(idx, r, c, &cells);
                if (n) assert_true(c >= r); /* max >= min */
                for (size_t k = 0; k < n; k++) {
                    if (k) assert_true(cells[k] > cells[k - 1]);
                    double lo, hi;
                    cvr_grid_cell_range(g, cells[k], &lo, &hi);
                    assert_int_equal(cvr_band_index_bin(idx, lo), r);
                    assert_int_equal(cvr_band_index_bin(idx, hi), c);
                    seen[cells[k]]++;
                }
                total += n;
            }
        for (size_t c = 0; c < nc; c++) assert_int_equal(seen[c], cvr_grid_cell_blanked(g, c) ? 0 : 1);
        assert_true(total > 0);
        double smin, smax;
        cvr_grid_scalar_range(g, &smin, &smax);
        assert_int_equal(cvr_band_index_bin(idx, smin), 0);
        assert_int_equal(cvr_band_index_bin(idx, smax), 255);
        assert_int_equal(cvr_band_index_bin(idx, smin - 1.0), 0);
        assert_int_equal(cvr_band_index_bin(idx, NAN), 0);
        assert_int_equal(cvr_band_index_bucket(idx, -1, 3, NULL), 0);
        assert_int_equal(cvr_band_index_bucket(idx, 3, 256, NULL), 0);
        free(seen);
        cvr_band_index_destroy(idx);
        cvr_grid_destroy(g);
    }
    cvr_ctx_destroy(ctx);
}

/* B2: the selection holds every cell whose range meets the band, and only cells of the
 * buckets the rule names; random bands, narrow and wide. */
static void test_select(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = synth(ctx, "warped:12x11x10");
    cvr_band_index *idx = NULL;
    assert_int_equal(cvr_band_index_create(ctx, g, &idx), CVR_OK);
    const size_t nc = cvr_grid_num_cells(g);
    uint8_t *sel = malloc(nc);
    assert_non_null(sel);
    double smin, smax;
    cvr_grid_scalar_range(g, &smin, &smax);
    size_t fewer = 0;
    for (int t = 0; t < 300; t++) {
        double c = smin + unit() * (smax - smin), w = (t % 3 == 0 ? 0.002 : 0.1) * unit() * (smax - smin);
        size_t count = 0, meets = 0, ones = 0;
        assert_int_equal(cvr_band_index_select(ctx, idx, c - w, c + w, sel, &count), CVR_OK);
        const int bl = cvr_band_index_bin(idx, c - w), bh = cvr_band_index_bin(idx, c + w);
        for (size_t k = 0; k < nc; k++) {
            double lo, hi;
            cvr_grid_cell_range(g, k, &lo, &hi);
            const int in = hi >= c - w && lo <= c + w;
            if (in) assert_int_equal(sel[k], 1);
            if (sel[k]) assert_true(cvr_band_index_bin(idx, hi) >= bl && cvr_band_index_bin(idx, lo) <= bh);
            meets += (size_t)in;
            ones += sel[k];
        }
        assert_int_equal(ones, count);
        fewer += count < nc;
        (void)meets;
    }
    assert_true(fewer > 200); /* narrow bands leave cells out */
    /* errors */
    assert_int_equal(cvr_band_index_select(ctx, idx, 2.0, 1.0, sel, NULL), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "band"));
    assert_int_equal(cvr_band_index_select(ctx, idx, NAN, 1.0, sel, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_band_index_select(ctx, idx, 0.0, 1.0, NULL, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_band_index_select(ctx, NULL, 0.0, 1.0, sel, NULL), CVR_ERR_ARG);
    cvr_band_index *none = idx;
    assert_int_equal(cvr_band_index_create(ctx, NULL, &none), CVR_ERR_ARG);
    assert_null(none);
    assert_int_equal(cvr_band_index_create(ctx, g, NULL), CVR_ERR_ARG);
    cvr_band_index_destroy(NULL);
    free(sel);
    cvr_band_index_destroy(idx);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

/* B3: the triangle of opacity, constant colour, zero outside; bad arguments. */
static void test_band_tf(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    const double rgb[3] = {1.0, 0.5, 0.25};
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_band(ctx, 2.0, 0.5, rgb, 3.0, &tf), CVR_OK);
    double v[4];
    cvr_tf_eval(tf, 2.0, v);
    assert_true(v[0] == 1.0 && v[1] == 0.5 && v[2] == 0.25 && v[3] == 3.0);
    cvr_tf_eval(tf, 2.25, v);
    assert_true(fabs(v[3] - 1.5) < 1e-12);
    cvr_tf_eval(tf, 1.5, v);
    assert_true(v[3] == 0.0);
    cvr_tf_eval(tf, -10.0, v);
    assert_true(v[3] == 0.0);
    cvr_tf_eval(tf, 2.6, v);
    assert_true(v[3] == 0.0);
    cvr_tf_destroy(tf);
    const double bad_rgb[3] = {1.5, 0, 0};
    assert_int_equal(cvr_tf_create_band(ctx, 2.0, 0.0, rgb, 1.0, &tf), CVR_ERR_ARG);
    assert_int_equal(cvr_tf_create_band(ctx, 2.0, 0.5, rgb, -1.0, &tf), CVR_ERR_ARG);
    assert_int_equal(cvr_tf_create_band(ctx, NAN, 0.5, rgb, 1.0, &tf), CVR_ERR_ARG);
    assert_int_equal(cvr_tf_create_band(ctx, 2.0, 0.5, bad_rgb, 1.0, &tf), CVR_ERR_ARG);
    assert_int_equal(cvr_tf_create_band(ctx, 2.0, 0.5, NULL, 1.0, &tf), CVR_ERR_ARG);
    assert_int_equal(cvr_tf_create_band(ctx, 1e300, 1e-300, rgb, 1.0, &tf), CVR_ERR_ARG); /* no width */
    cvr_ctx_destroy(ctx);
}

/* B3 + B2: drawing the selected cells gives the same bytes as drawing all of them, per method,
 * while drawing fewer cells; the band is cycled over the range. */
static void test_render_selection_equals_all(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = synth(ctx, "warped:9x8x7");
    cvr_band_index *idx = NULL;
    assert_int_equal(cvr_band_index_create(ctx, g, &idx), CVR_OK);
    const size_t nc = cvr_grid_num_cells(g);
    uint8_t *sel = malloc(nc);
    assert_non_null(sel);
    double lo[3], hi[3], smin, smax;
    cvr_grid_bounds(g, lo, hi);
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = 72;
    vp.height = 64;
    cvr_camera cam;
    assert_int_equal(cvr_camera_fit(ctx, &vp, lo, hi, &cam), CVR_OK);
    static const cvr_method_id methods[] = {CVR_METHOD_DEPTHLESS, CVR_METHOD_FACES_DEPTH, CVR_METHOD_SPLAT,
                                            CVR_METHOD_INCOHERENT, CVR_METHOD_TETRA};
    const double rgb[3] = {0.9, 0.6, 0.2};
    for (size_t m = 0; m < sizeof methods / sizeof methods[0]; m++) {
        cvr_renderer *r = NULL;
        assert_int_equal(cvr_renderer_create(ctx, g, methods[m], &r), CVR_OK);
        assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
        for (int step = 0; step < 4; step++) { /* band cycling */
            const double c = smin + (0.2 + 0.2 * step) * (smax - smin), w = 0.06 * (smax - smin);
            cvr_tf *tf = NULL;
            assert_int_equal(cvr_tf_create_band(ctx, c, w, rgb, 4.0, &tf), CVR_OK);
            size_t count = 0;
            assert_int_equal(cvr_band_index_select(ctx, idx, c - w, c + w, sel, &count), CVR_OK);
            assert_true(count > 0 && count < nc);
            uint8_t *img[2];
            uint64_t drawn[2];
            for (int way = 0; way < 2; way++) {
                cvr_fb *fb = NULL;
                cvr_raster *ra = NULL;
                assert_int_equal(cvr_fb_create(ctx, vp.width, vp.height, CVR_FB_U8, &fb), CVR_OK);
                assert_int_equal(cvr_raster_create(ctx, fb, &ra), CVR_OK);
                cvr_fb_clear(fb, 0.1f, 0.1f, 0.2f, 1.0f);
                cvr_render_opts o = CVR_RENDER_OPTS_INIT;
                o.method = methods[m];
                assert_int_equal(cvr_renderer_draw(r, tf, &o, ra, way ? sel : NULL), CVR_OK);
                cvr_render_counters cn;
                cvr_renderer_counters(r, &cn);
                drawn[way] = cn.cells_drawn;
                img[way] = malloc((size_t)vp.width * vp.height * 4);
                assert_non_null(img[way]);
                memcpy(img[way], cvr_fb_u8(fb), (size_t)vp.width * vp.height * 4);
                cvr_raster_destroy(ra);
                cvr_fb_destroy(fb);
            }
            if (memcmp(img[0], img[1], (size_t)vp.width * vp.height * 4) != 0)
                fail_msg("method %d band %d: the selection's image differs from all cells'", (int)methods[m], step);
            assert_true(drawn[1] < drawn[0]);
            free(img[0]);
            free(img[1]);
            cvr_tf_destroy(tf);
        }
        cvr_renderer_destroy(r);
    }
    free(sel);
    cvr_band_index_destroy(idx);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_index_buckets),
        cmocka_unit_test(test_select),
        cmocka_unit_test(test_band_tf),
        cmocka_unit_test(test_render_selection_equals_all),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
