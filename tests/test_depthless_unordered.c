/* test_depthless_unordered.c — renderer rule MS12: a depthless view defers its visibility sort,
 * and an additive draw into an 8-bit-only framebuffer goes in cell-index order without it. The
 * bytes are those of the ordered draw (forced by MS7's record), with IBLANK holes, a selection,
 * perspective, 1 and 3 threads; every other draw (opacity variant, a float buffer) and
 * cvr_renderer_order compute the order first, the same order as an eager renderer's; a caller's
 * order (H8b) after a deferred view is drawn as given. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdlib.h>
#include <string.h>
#include "cvr.h"
#include "methods/renderer_hooks.h"
#include "support/testutil.h"

TU_STARTS_THREADS;

#define W 96
#define H 80

static cvr_grid *holed_grid(cvr_ctx *ctx)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(ctx, "warped:12x11x10", &g), CVR_OK);
    int32_t *ib = NULL;
    assert_int_equal(cvr_grid_enable_iblank(ctx, g, &ib), CVR_OK);
    for (size_t p = 0; p < cvr_grid_num_points(g); p += 23) ib[p] = 0;
    assert_int_equal(cvr_grid_finalize(ctx, g), CVR_OK);
    return g;
}

static void camera(cvr_ctx *ctx, const cvr_grid *g, int persp, cvr_camera *cam)
{
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = W;
    vp.height = H;
    vp.azimuth = 37.0;
    vp.elevation = 21.0;
    if (persp) {
        vp.fov = 40.0;
        vp.zoom = 1.6;
    }
    assert_int_equal(cvr_camera_fit(ctx, &vp, lo, hi, cam), CVR_OK);
}

/* One draw of r into a cleared fb; the renderer's counters into *cn. */
static void draw(cvr_renderer *r, cvr_fb *fb, cvr_raster *ra, const cvr_tf *tf, cvr_depthless_variant v,
                 const uint8_t *sel, cvr_render_counters *cn)
{
    cvr_fb_clear(fb, 0.1f, 0.0f, 0.2f, 0.5f);
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    o.method = CVR_METHOD_DEPTHLESS;
    o.variant = v;
    o.intensity = 0.7;
    assert_int_equal(cvr_renderer_draw(r, tf, &o, ra, sel), CVR_OK);
    cvr_renderer_counters(r, cn);
}

static void same_fb(const cvr_fb *a, const cvr_fb *b)
{
    if (cvr_fb_u8(a)) assert_memory_equal(cvr_fb_u8(a), cvr_fb_u8(b), (size_t)W * H * 4);
    if (cvr_fb_f32(a)) assert_memory_equal(cvr_fb_f32(a), cvr_fb_f32(b), (size_t)W * H * 4 * sizeof(float));
}

static void test_unordered_same_bytes(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = holed_grid(ctx);
    const size_t nc = cvr_grid_num_cells(g);
    size_t nonblank = 0;
    for (size_t c = 0; c < nc; c++) nonblank += !cvr_grid_cell_blanked(g, c);
    assert_true(nonblank < nc && nonblank > nc / 2);
    uint8_t *sel = malloc(nc);
    assert_non_null(sel);
    for (size_t c = 0; c < nc; c++) sel[c] = (uint8_t)(c % 5 != 2);
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_default(ctx, &tf), CVR_OK);
    double smin, smax;
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    for (int mode = 0; mode < 2; mode++) {
        const cvr_fb_mode fm = mode ? CVR_FB_BOTH : CVR_FB_U8;
        for (int thr = 1; thr <= 3; thr += 2) {
            for (int persp = 0; persp < 2; persp++) {
                cvr_camera cam;
                camera(ctx, g, persp, &cam);
                cvr_fb *fa = NULL, *fbb = NULL;
                cvr_raster *ra = NULL, *rb = NULL;
                cvr_renderer *a = NULL, *b = NULL;
                assert_int_equal(cvr_fb_create(ctx, W, H, fm, &fa), CVR_OK);
                assert_int_equal(cvr_fb_create(ctx, W, H, fm, &fbb), CVR_OK);
                assert_int_equal(cvr_raster_create(ctx, fa, &ra), CVR_OK);
                assert_int_equal(cvr_raster_create(ctx, fbb, &rb), CVR_OK);
                assert_int_equal(cvr_raster_threads(ra, thr), CVR_OK);
                assert_int_equal(cvr_raster_threads(rb, thr), CVR_OK);
                assert_int_equal(cvr_renderer_create(ctx, g, CVR_METHOD_DEPTHLESS, &a), CVR_OK);
                assert_int_equal(cvr_renderer_create(ctx, g, CVR_METHOD_DEPTHLESS, &b), CVR_OK);
                assert_int_equal(cvr_renderer_set_threads(a, thr), CVR_OK);
                assert_int_equal(cvr_renderer_set_threads(b, thr), CVR_OK);
                assert_int_equal(cvr_renderer_record_cells(b, 1), CVR_OK); /* MS7: b draws in order */
                for (int s = 0; s < 2; s++) {
                    const uint8_t *sl = s ? sel : NULL;
                    cvr_render_counters ca, cb;
                    assert_int_equal(cvr_renderer_set_view(a, &cam, CVR_ORDER_BFSDFS), CVR_OK);
                    assert_int_equal(cvr_renderer_set_view(b, &cam, CVR_ORDER_BFSDFS), CVR_OK);
                    draw(a, fa, ra, tf, CVR_DEPTHLESS_ADDITIVE, sl, &ca);
                    draw(b, fbb, rb, tf, CVR_DEPTHLESS_ADDITIVE, sl, &cb);
                    same_fb(fa, fbb);
                    assert_true(ca.cells_drawn > 0);
                    assert_int_equal(ca.cells_drawn, cb.cells_drawn);
                    assert_int_equal(ca.cells_skipped, cb.cells_skipped);
                    assert_int_equal(ca.primitives, cb.primitives);
                    cvr_render_timings t;
                    cvr_renderer_timings(a, &t);
                    if (fm == CVR_FB_U8) assert_true(t.sort_s == 0.0); /* MS12: no sort */
                    cvr_raster_stats la, lb;
                    cvr_raster_get_stats(ra, &la, NULL);
                    cvr_raster_get_stats(rb, &lb, NULL);
                    assert_int_equal(la.primitives, lb.primitives);
                    assert_int_equal(la.fragments, lb.fragments);
                    if (fm == CVR_FB_BOTH) assert_int_equal(la.saturated, lb.saturated);
                    /* the order, computed on demand, is the eager renderer's */
                    size_t na = 0, nb = 0, ya = 9, yb = 8;
                    const uint32_t *oa = cvr_renderer_order(a, &na, &ya);
                    const uint32_t *ob = cvr_renderer_order(b, &nb, &yb);
                    assert_non_null(oa);
                    assert_int_equal(na, nonblank);
                    assert_int_equal(na, nb);
                    assert_int_equal(ya, yb);
                    assert_memory_equal(oa, ob, na * sizeof *oa);
                    int shuffled = 0; /* the order is not the index order a drew in */
                    for (size_t q = 1; q < na; q++) shuffled |= oa[q] < oa[q - 1];
                    assert_true(shuffled);
                    /* the opacity variant on a fresh deferred view: drawn in the order */
                    assert_int_equal(cvr_renderer_set_view(a, &cam, CVR_ORDER_BFSDFS), CVR_OK);
                    draw(a, fa, ra, tf, CVR_DEPTHLESS_OPACITY, sl, &ca);
                    draw(b, fbb, rb, tf, CVR_DEPTHLESS_OPACITY, sl, &cb);
                    same_fb(fa, fbb);
                    assert_int_equal(ca.primitives, cb.primitives);
                }
                /* H8b after a deferred view: the caller's cells are the order, drawn as given */
                assert_int_equal(cvr_renderer_set_view(a, &cam, CVR_ORDER_BFSDFS), CVR_OK);
                const uint32_t few[3] = {7, 3, 1};
                assert_int_equal(cvr__renderer_set_view_cells(a, &cam, few, 3), CVR_OK);
                cvr_render_counters ca;
                draw(a, fa, ra, tf, CVR_DEPTHLESS_ADDITIVE, NULL, &ca);
                assert_int_equal(ca.cells_drawn + ca.cells_skipped, 3);
                size_t nf = 0;
                assert_ptr_equal(cvr_renderer_order(a, &nf, NULL), few);
                assert_int_equal(nf, 3);
                cvr_renderer_destroy(a);
                cvr_renderer_destroy(b);
                cvr_raster_destroy(ra);
                cvr_raster_destroy(rb);
                cvr_fb_destroy(fa);
                cvr_fb_destroy(fbb);
            }
        }
    }
    /* an unknown order method is still refused by set_view, and leaves no view */
    {
        cvr_renderer *a = NULL;
        cvr_camera cam;
        camera(ctx, g, 0, &cam);
        assert_int_equal(cvr_renderer_create(ctx, g, CVR_METHOD_DEPTHLESS, &a), CVR_OK);
        assert_int_equal(cvr_renderer_set_view(a, &cam, (cvr_order_method)9), CVR_ERR_ARG);
        assert_null(cvr_renderer_order(a, NULL, NULL));
        cvr_renderer_destroy(a);
    }
    free(sel);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_unordered_same_bytes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
