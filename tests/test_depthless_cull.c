/* test_depthless_cull.c — raster P7 (cvr__raster_mesh_culled: a prepared mesh whose snapped box
 * holds no pixel centre, or none of a range raster's rows, is counted and not drawn) and
 * depthless D6 (a cell culled whole): the culling changes no byte and no counter — checked
 * against the reference setup (CVR__DBG_REF_SETUP), which never culls, on a grid of sub-pixel
 * cells, both variants, u8 and f32, 1 and 3 threads. */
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

/* A quad at x, y in [x0, x1] x [y0, y1] (window pixels), prepared; pp[k] = &pv[k]. */
static void quad(const cvr_raster *ra, float x0, float x1, float y0, float y1, cvr__pvert pv[4],
                 const cvr__pvert *pp[4])
{
    const cvr_vertex v[4] = {{x0, y0, 0, 1, 0, 0, 0.5f}, {x1, y0, 0, 0, 1, 0, 0.5f},
                             {x1, y1, 0, 0, 0, 1, 0.5f}, {x0, y1, 0, 1, 1, 0, 0.5f}};
    cvr__raster_prepare(ra, 4, v, pv);
    for (int k = 0; k < 4; k++) pp[k] = &pv[k];
}

static uint64_t prims(const cvr_raster *ra)
{
    uint64_t p = 0, d = 0;
    cvr__raster_counts(ra, &p, &d);
    return p;
}

static void test_mesh_culled(void **state)
{
    (void)state;
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL, *rr = NULL;
    assert_int_equal(cvr_fb_create(NULL, 8, 16, CVR_FB_U8, &fb), CVR_OK);
    assert_int_equal(cvr_raster_create(NULL, fb, &ra), CVR_OK);
    cvr__pvert pv[4];
    const cvr__pvert *pp[4];
    /* between the pixel centres 1.5 and 2.5 in x and y: no centre, culled, 3 polygons counted */
    quad(ra, 1.6f, 2.4f, 1.6f, 2.4f, pv, pp);
    uint64_t p0 = prims(ra);
    assert_int_equal(cvr__raster_mesh_culled(ra, 4, pp, 3), 1);
    assert_int_equal(prims(ra), p0 + 3);
    /* over the centre (1.5, 1.5): not culled, nothing counted */
    quad(ra, 1.2f, 1.8f, 1.2f, 1.8f, pv, pp);
    p0 = prims(ra);
    assert_int_equal(cvr__raster_mesh_culled(ra, 4, pp, 1), 0);
    assert_int_equal(prims(ra), p0);
    /* a centre on the box's edge counts as inside the box (R7): not culled */
    quad(ra, 2.5f, 2.9f, 2.5f, 2.9f, pv, pp);
    assert_int_equal(cvr__raster_mesh_culled(ra, 4, pp, 1), 0);
    /* outside the framebuffer: culled */
    quad(ra, 20.0f, 30.0f, 2.0f, 9.0f, pv, pp);
    assert_int_equal(cvr__raster_mesh_culled(ra, 4, pp, 1), 1);
    /* a vertex not drawable (R3): left to the mesh, which counts the drop */
    quad(ra, 1.6f, 2.4f, 1.6f, 2.4f, pv, pp);
    const cvr_vertex bad = {NAN, 2.0f, 0, 1, 0, 0, 0.5f};
    cvr__raster_prepare(ra, 1, &bad, &pv[2]);
    assert_int_equal(cvr__raster_mesh_culled(ra, 4, pp, 1), 0);
    /* the reference setup never culls */
    quad(ra, 1.6f, 2.4f, 1.6f, 2.4f, pv, pp);
    cvr__raster_debug(ra, CVR__DBG_REF_SETUP);
    assert_int_equal(cvr__raster_mesh_culled(ra, 4, pp, 1), 0);
    cvr__raster_debug(ra, 0);
    /* R4c: rows 10..12 hold centres, none in the range raster's rows 0..7: culled there only */
    quad(ra, 1.0f, 6.0f, 10.0f, 12.0f, pv, pp);
    assert_int_equal(cvr__raster_mesh_culled(ra, 4, pp, 2), 0);
    assert_int_equal(cvr__raster_create_range(NULL, ra, 0, 2, 0, 7, &rr), CVR_OK);
    p0 = prims(rr);
    assert_int_equal(cvr__raster_mesh_culled(rr, 4, pp, 2), 1);
    assert_int_equal(prims(rr), p0 + 2);
    cvr_raster_destroy(rr);
    assert_int_equal(cvr__raster_create_range(NULL, ra, 1, 2, 8, 15, &rr), CVR_OK);
    assert_int_equal(cvr__raster_mesh_culled(rr, 4, pp, 2), 0);
    cvr_raster_destroy(rr);
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
}

typedef mf_drawn drawn;

/* One depthless draw of variant v (mf_draw_copy: a fresh framebuffer, the copies) */
static drawn draw(cvr_renderer *r, const cvr_tf *tf, cvr_depthless_variant v, int w, int h, cvr_fb_mode mode,
                  int threads, unsigned debug)
{
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    o.method = CVR_METHOD_DEPTHLESS;
    o.variant = v;
    return mf_draw_copy(r, tf, &o, w, h, mode, threads, debug);
}

/* D6: sub-pixel cells (a 33 x 65 x 9 O-grid in 40 x 30 pixels), drawn with the cull and with the
 * reference setup: the same bytes and counters, and fragments drawn (the scene is not empty). */
static void test_depthless_same(void **state)
{
    (void)state;
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, "ogrid:33x65x9", &g), CVR_OK);
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
    double smin, smax, lo[3], hi[3];
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    cvr_grid_bounds(g, lo, hi);
    const int w = 40, h = 30;
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = w;
    vp.height = h;
    vp.azimuth = 30;
    vp.elevation = 20;
    cvr_camera cam;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &cam), CVR_OK);
    cvr_renderer *r = NULL;
    assert_int_equal(cvr_renderer_create(NULL, g, CVR_METHOD_DEPTHLESS, &r), CVR_OK);
    assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
    const size_t n = (size_t)w * (size_t)h * 4;
    for (int v = 0; v < 2; v++)
        for (int mode = 0; mode < 2; mode++)
            for (int t = 1; t <= 3; t += 2) {
                const cvr_depthless_variant var = v ? CVR_DEPTHLESS_OPACITY : CVR_DEPTHLESS_ADDITIVE;
                const cvr_fb_mode fm = mode ? CVR_FB_BOTH : CVR_FB_U8;
                drawn a = draw(r, tf, var, w, h, fm, t, 0);
                drawn b = draw(r, tf, var, w, h, fm, t, CVR__DBG_REF_SETUP);
                assert_memory_equal(a.u8, b.u8, n);
                if (a.f32) assert_memory_equal(a.f32, b.f32, n * sizeof(float));
                assert_true(a.st.fragments > 0);
                assert_int_equal(a.st.primitives, b.st.primitives);
                assert_int_equal(a.st.fragments, b.st.fragments);
                assert_int_equal(a.st.lost, b.st.lost);
                assert_int_equal(a.st.saturated, b.st.saturated);
                assert_int_equal(a.st.dropped, b.st.dropped);
                assert_int_equal(a.rc.primitives, b.rc.primitives);
                assert_int_equal(a.rc.cells_drawn, b.rc.cells_drawn);
                mf_drawn_free(&a), mf_drawn_free(&b);
            }
    cvr_renderer_destroy(r);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mesh_culled),
        cmocka_unit_test(test_depthless_same),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
