/* test_restrict.c — restriction and inverse mapping (paper §5, src/explore/restrict.c): the box
 * selection against a brute-force test of the cell origins, blanked cells left out, the inverse
 * map of a cell, renders of a restriction drawing fewer cells, cell origins drawn as points. */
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

static void test_box_select(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(ctx, "ogrid:6x17x5", &g), CVR_OK);
    int32_t *ib = NULL;
    assert_int_equal(cvr_grid_enable_iblank(ctx, g, &ib), CVR_OK);
    ib[7] = 0;
    assert_int_equal(cvr_grid_finalize(ctx, g), CVR_OK);
    const size_t nc = cvr_grid_num_cells(g);
    uint8_t *sel = malloc(nc);
    assert_non_null(sel);
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    const double *xyz = cvr_grid_xyz_const(g);
    for (int t = 0; t < 20; t++) {
        double a[3], b[3];
        for (int k = 0; k < 3; k++) {
            double u = (t * 7 + k * 3) % 10 / 10.0, v = u + 0.3 + 0.05 * k;
            a[k] = lo[k] + u * (hi[k] - lo[k]);
            b[k] = lo[k] + (v > 1 ? 1 : v) * (hi[k] - lo[k]);
        }
        size_t count = 0, want = 0;
        assert_int_equal(cvr_restrict_box(ctx, g, a, b, sel, &count), CVR_OK);
        for (size_t c = 0; c < nc; c++) {
            size_t pts[8];
            cvr_grid_cell_points(g, c, pts);
            const double *o = xyz + 3 * pts[0];
            int in = !cvr_grid_cell_blanked(g, c);
            for (int k = 0; k < 3; k++) in &= o[k] >= a[k] && o[k] <= b[k];
            assert_int_equal(sel[c], in);
            want += (size_t)in;
        }
        assert_int_equal(count, want);
    }
    /* the whole box: every unblanked cell */
    size_t all = 0, unblanked = 0;
    assert_int_equal(cvr_restrict_box(ctx, g, lo, hi, sel, &all), CVR_OK);
    for (size_t c = 0; c < nc; c++) unblanked += !cvr_grid_cell_blanked(g, c);
    assert_int_equal(all, unblanked);
    assert_true(unblanked < nc);
    /* S2 */
    cvr_cell_info ci;
    size_t cell = cvr_grid_cell_index(g, 2, 5, 1);
    cvr_cell_info_get(g, cell, &ci);
    assert_int_equal(ci.i, 2);
    assert_int_equal(ci.j, 5);
    assert_int_equal(ci.k, 1);
    size_t pts[8];
    cvr_grid_cell_points(g, cell, pts);
    assert_memory_equal(ci.origin, xyz + 3 * pts[0], sizeof ci.origin);
    assert_true(ci.value == cvr_grid_scalar_const(g)[pts[0]]);
    assert_true(ci.vmin <= ci.value && ci.value <= ci.vmax);
    /* errors */
    double bad[3] = {hi[0], lo[1], lo[2]};
    assert_int_equal(cvr_restrict_box(ctx, g, bad, lo, sel, NULL), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "box axis"));
    bad[0] = NAN;
    assert_int_equal(cvr_restrict_box(ctx, g, bad, hi, sel, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_restrict_box(ctx, g, lo, hi, NULL, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_restrict_box(ctx, NULL, lo, hi, sel, NULL), CVR_ERR_ARG);
    free(sel);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

/* A restriction draws only its cells; the origins come out as one fragment each (those inside
 * the viewport, orthographic view). */
static void test_render_restriction_and_origins(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(ctx, "warped:8x8x8", &g), CVR_OK);
    const size_t nc = cvr_grid_num_cells(g);
    uint8_t *sel = malloc(nc);
    assert_non_null(sel);
    double lo[3], hi[3], mid[3];
    cvr_grid_bounds(g, lo, hi);
    for (int k = 0; k < 3; k++) mid[k] = 0.5 * (lo[k] + hi[k]);
    size_t count = 0;
    assert_int_equal(cvr_restrict_box(ctx, g, lo, mid, sel, &count), CVR_OK);
    assert_true(count > 0 && count < nc);
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_default(ctx, &tf), CVR_OK);
    double smin, smax;
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = 80;
    vp.height = 60;
    cvr_camera cam;
    assert_int_equal(cvr_camera_fit(ctx, &vp, lo, hi, &cam), CVR_OK);
    cvr_renderer *r = NULL;
    assert_int_equal(cvr_renderer_create(ctx, g, CVR_METHOD_INCOHERENT, &r), CVR_OK);
    assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    assert_int_equal(cvr_fb_create(ctx, vp.width, vp.height, CVR_FB_U8, &fb), CVR_OK);
    assert_int_equal(cvr_raster_create(ctx, fb, &ra), CVR_OK);
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    o.method = CVR_METHOD_INCOHERENT;
    assert_int_equal(cvr_renderer_draw(r, tf, &o, ra, sel), CVR_OK);
    cvr_render_counters cn;
    cvr_renderer_counters(r, &cn);
    assert_int_equal(cn.cells_drawn, count);
    size_t pts = 0;
    assert_int_equal(cvr_draw_cell_origins(ctx, g, &cam, tf, sel, ra, &pts), CVR_OK);
    assert_int_equal(pts, count);
    assert_int_equal(cvr_raster_flush(ra), CVR_OK);
    cvr_raster_stats st;
    cvr_raster_get_stats(ra, &st, NULL);
    assert_true(st.primitives == pts && st.fragments > 0 && st.fragments <= pts); /* one pixel each, on screen */
    assert_int_equal(cvr_draw_cell_origins(ctx, g, &cam, NULL, sel, ra, NULL), CVR_ERR_ARG);
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
    cvr_renderer_destroy(r);
    cvr_tf_destroy(tf);
    free(sel);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_box_select),
        cmocka_unit_test(test_render_restriction_and_origins),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
