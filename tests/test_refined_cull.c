/* test_refined_cull.c — method_blend.c MS10a/MS10b (issue 32): the refined integral vertex rule
 * makes each shared edge midpoint once and, in the linear blend, neither refines nor shades a
 * polygon whose input box holds no pixel centre (raster P7 counts its triangles). Checked against
 * the reference setup (CVR__DBG_REF_SETUP), under which P7 never culls, so every polygon is
 * refined, shaded and sent: the same bytes and counters for the four methods on a grid of
 * sub-pixel cells, u8 and both buffers, 1 and 3 threads. */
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
#include "support/method_fixture.h"
#include "support/testutil.h"

TU_STARTS_THREADS;

typedef mf_drawn drawn;

/* One draw of method m with vertex rule vc (mf_draw_copy: a fresh framebuffer, the copies) */
static drawn draw(cvr_renderer *r, const cvr_tf *tf, cvr_method_id m, cvr_vertex_colour vc, int w, int h,
                  cvr_fb_mode mode, int threads, unsigned debug)
{
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    o.method = m;
    o.vertex_colour = vc;
    return mf_draw_copy(r, tf, &o, w, h, mode, threads, debug);
}

/* An O-grid of 32 x 16 x 4 cells in 28 x 22 pixels: most cells and polygons hold no pixel
 * centre. Refined with the cull and with the reference setup: the same bytes and counters; the
 * scene is not empty, and the refined rule sends more primitives than the integral rule (2m
 * triangles for a polygon of m vertices), so the cull did count the polygons it skipped. */
static void test_refined_same(void **state)
{
    (void)state;
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, "ogrid:33x17x5", &g), CVR_OK);
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
    double smin, smax, lo[3], hi[3];
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    cvr_grid_bounds(g, lo, hi);
    const int w = 28, h = 22;
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = w;
    vp.height = h;
    vp.azimuth = 30;
    vp.elevation = 20;
    cvr_camera cam;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &cam), CVR_OK);
    const size_t n = (size_t)w * (size_t)h * 4;
    const cvr_method_id ms[4] = {CVR_METHOD_FACES_DEPTH, CVR_METHOD_SPLAT, CVR_METHOD_INCOHERENT, CVR_METHOD_TETRA};
    for (int mi = 0; mi < 4; mi++) {
        cvr_renderer *r = NULL;
        assert_int_equal(cvr_renderer_create(NULL, g, ms[mi], &r), CVR_OK);
        assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
        for (int mode = 0; mode < 2; mode++)
            for (int t = 1; t <= 3; t += 2) {
                const cvr_fb_mode fm = mode ? CVR_FB_BOTH : CVR_FB_U8;
                drawn a = draw(r, tf, ms[mi], CVR_VERTEX_INTEGRAL_REFINED, w, h, fm, t, 0);
                drawn b = draw(r, tf, ms[mi], CVR_VERTEX_INTEGRAL_REFINED, w, h, fm, t, CVR__DBG_REF_SETUP);
                drawn c = draw(r, tf, ms[mi], CVR_VERTEX_INTEGRAL, w, h, fm, t, 0);
                assert_memory_equal(a.u8, b.u8, n);
                if (a.f32) assert_memory_equal(a.f32, b.f32, n * sizeof(float));
                assert_true(a.st.fragments > 0);
                assert_true(a.st.primitives > c.st.primitives);
                assert_int_equal(a.st.primitives, b.st.primitives);
                assert_int_equal(a.st.fragments, b.st.fragments);
                assert_int_equal(a.st.lost, b.st.lost);
                assert_int_equal(a.st.saturated, b.st.saturated);
                assert_int_equal(a.st.dropped, b.st.dropped);
                assert_int_equal(a.rc.primitives, b.rc.primitives);
                assert_int_equal(a.rc.cells_drawn, b.rc.cells_drawn);
                mf_drawn_free(&a), mf_drawn_free(&b), mf_drawn_free(&c);
            }
        cvr_renderer_destroy(r);
    }
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_refined_same),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
