/* test_renderer.c — the renderer handle (cvr/method.h): method names, argument and state
 * errors (each code it returns), counters and timings, every synthetic grid through both
 * methods, and the blunt fin and LOx post (skipped when the NASA files are absent). */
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
#include "methods/method_internal.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

static cvr_grid *synth(const char *spec)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, spec, &g), CVR_OK);
    return g;
}

static void fit(const cvr_grid *g, int w, int h, double az, double el, double fov, cvr_camera *cam)
{
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = w;
    vp.height = h;
    vp.azimuth = az;
    vp.elevation = el;
    vp.fov = fov;
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, cam), CVR_OK);
}

static void test_names(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_string_equal(cvr_method_name(CVR_METHOD_DEPTHLESS), "depthless");
    assert_string_equal(cvr_method_name(CVR_METHOD_FACES_DEPTH), "faces-depth");
    assert_null(cvr_method_name(CVR_METHOD_COUNT));
    assert_null(cvr_method_name((cvr_method_id)-1));
    for (int m = 0; m < CVR_METHOD_COUNT; m++) {
        cvr_method_id id;
        assert_int_equal(cvr_method_from_name(ctx, cvr_method_name((cvr_method_id)m), &id), CVR_OK);
        assert_int_equal(id, m);
    }
    cvr_method_id id;
    assert_int_equal(cvr_method_from_name(ctx, "splat-o-matic", &id), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "splat-o-matic"));
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "faces-depth"));
    assert_int_equal(cvr_method_from_name(ctx, NULL, &id), CVR_ERR_ARG);
    cvr_ctx_destroy(ctx);
}

static void test_create_errors(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = synth("box:3x3x3");
    cvr_renderer *r = (cvr_renderer *)1;
    assert_int_equal(cvr_renderer_create(ctx, g, CVR_METHOD_DEPTHLESS, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_renderer_create(ctx, NULL, CVR_METHOD_DEPTHLESS, &r), CVR_ERR_ARG);
    assert_null(r);
    assert_int_equal(cvr_renderer_create(ctx, g, CVR_METHOD_COUNT, &r), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "method"));
    cvr_grid *raw = NULL;
    assert_int_equal(cvr_grid_create(ctx, 2, 2, 2, &raw), CVR_OK); /* never finalized */
    assert_int_equal(cvr_renderer_create(ctx, raw, CVR_METHOD_FACES_DEPTH, &r), CVR_ERR_STATE);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "finalized"));
    cvr_grid_destroy(raw);
    cvr_renderer_destroy(NULL);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

static void test_state_and_arg_errors(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = synth("warped:4x4x4");
    cvr_camera cam;
    fit(g, 32, 32, 30, 20, 0, &cam);
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_default(ctx, &tf), CVR_OK);
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    assert_int_equal(cvr_fb_create(ctx, 32, 32, CVR_FB_U8, &fb), CVR_OK);
    assert_int_equal(cvr_raster_create(ctx, fb, &ra), CVR_OK);
    for (int m = 0; m < CVR_METHOD_COUNT; m++) {
        cvr_renderer *r = NULL;
        assert_int_equal(cvr_renderer_create(ctx, g, (cvr_method_id)m, &r), CVR_OK);
        assert_int_equal(cvr_renderer_method(r), m);
        cvr_render_opts o = CVR_RENDER_OPTS_INIT;
        /* draw before a view */
        assert_int_equal(cvr_renderer_draw(r, tf, &o, ra, NULL), CVR_ERR_STATE);
        assert_non_null(strstr(cvr_ctx_errmsg(ctx), "set_view"));
        size_t cnt = 99, cyc = 99;
        assert_null(cvr_renderer_order(r, &cnt, &cyc));
        assert_int_equal(cnt, 0);
        assert_int_equal(cvr_renderer_set_view(r, NULL, CVR_ORDER_BFSDFS), CVR_ERR_ARG);
        assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
        assert_non_null(cvr_renderer_order(r, &cnt, &cyc));
        assert_int_equal(cnt, cvr_grid_num_cells(g));
        assert_int_equal(cyc, 0);
        assert_int_equal(cvr_renderer_draw(r, NULL, &o, ra, NULL), CVR_ERR_ARG);
        assert_int_equal(cvr_renderer_draw(r, tf, NULL, ra, NULL), CVR_ERR_ARG);
        assert_int_equal(cvr_renderer_draw(r, tf, &o, NULL, NULL), CVR_ERR_ARG);
        o.intensity = -1.0;
        assert_int_equal(cvr_renderer_draw(r, tf, &o, ra, NULL), CVR_ERR_ARG);
        assert_non_null(strstr(cvr_ctx_errmsg(ctx), "intensity"));
        o.intensity = 1.0;
        o.opacity = NAN;
        assert_int_equal(cvr_renderer_draw(r, tf, &o, ra, NULL), CVR_ERR_ARG);
        assert_non_null(strstr(cvr_ctx_errmsg(ctx), "opacity"));
        o.opacity = 1.0;
        o.unit_distance = INFINITY;
        assert_int_equal(cvr_renderer_draw(r, tf, &o, ra, NULL), CVR_ERR_ARG);
        o.unit_distance = 0.0;
        o.variant = (cvr_depthless_variant)7;
        assert_int_equal(cvr_renderer_draw(r, tf, &o, ra, NULL), CVR_ERR_ARG);
        o.variant = CVR_DEPTHLESS_OPACITY;
        assert_int_equal(cvr_renderer_draw(r, tf, &o, ra, NULL), CVR_OK);
        /* a failing set_view leaves no view */
        assert_int_equal(cvr_renderer_set_view(r, &cam, (cvr_order_method)42), CVR_ERR_ARG);
        assert_int_equal(cvr_renderer_draw(r, tf, &o, ra, NULL), CVR_ERR_STATE);
        /* the test window into per-view vertex data */
        double th, val;
        int kind;
        if (m == CVR_METHOD_DEPTHLESS) {
            assert_int_equal(cvr__renderer_query_vertex(r, 0, 0, &th, &val, &kind), CVR_ERR_UNSUPPORTED);
        } else {
            assert_int_equal(cvr__renderer_query_vertex(r, 0, 0, &th, &val, &kind), CVR_ERR_STATE);
            assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_CENTROID), CVR_OK);
            assert_int_equal(cvr__renderer_query_vertex(r, 0, 8, &th, &val, &kind), CVR_ERR_ARG);
            assert_int_equal(cvr__renderer_query_vertex(r, cvr_grid_num_cells(g), 0, &th, &val, &kind), CVR_ERR_ARG);
            assert_int_equal(cvr__renderer_query_vertex(r, 0, 0, &th, &val, &kind), CVR_OK);
        }
        assert_int_equal(cvr__renderer_query_vertex(NULL, 0, 0, &th, &val, &kind), CVR_ERR_ARG);
        cvr_renderer_destroy(r);
    }
    assert_int_equal(cvr_renderer_set_view(NULL, &cam, CVR_ORDER_BFSDFS), CVR_ERR_ARG);
    assert_int_equal(cvr_renderer_draw(NULL, tf, NULL, ra, NULL), CVR_ERR_ARG);
    cvr_render_timings t;
    cvr_render_counters c;
    cvr_renderer_timings(NULL, &t);
    cvr_renderer_counters(NULL, &c);
    assert_true(t.render_s == 0.0);
    assert_int_equal(c.draws, 0);
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

static void test_default_unit_distance(void **state)
{
    (void)state;
    cvr_grid *g = synth("box:3x3x3");
    assert_true(fabs(cvr_renderer_default_unit_distance(g) - sqrt(3.0) / 8.0) < 1e-12);
    assert_true(cvr_renderer_default_unit_distance(NULL) == 1.0);
    cvr_grid_destroy(g);
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    assert_true(o.intensity == 1.0 && o.opacity == 1.0 && o.unit_distance == 0.0);
    assert_int_equal(o.method, CVR_METHOD_DEPTHLESS);
    assert_true(o.background[3] == 1.0f);
}

/* Render g with both methods; returns the number of pixels that differ from the background. */
static size_t render_count(cvr_grid *g, cvr_method_id m, int w, int h, double az, double el, double fov,
                           double opacity, double intensity, cvr_render_counters *cnt, cvr_render_timings *tm)
{
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_camera cam;
    fit(g, w, h, az, el, fov, &cam);
    cvr_tf *tf = NULL;
    double smin, smax;
    assert_int_equal(cvr_tf_create_default(ctx, &tf), CVR_OK);
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    assert_int_equal(cvr_fb_create(ctx, w, h, CVR_FB_U8, &fb), CVR_OK);
    assert_int_equal(cvr_raster_create(ctx, fb, &ra), CVR_OK);
    cvr_renderer *r = NULL;
    cvr_status s = cvr_renderer_create(ctx, g, m, &r);
    if (s != CVR_OK) fail_msg("create: %s", cvr_ctx_errmsg(ctx));
    s = cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS);
    if (s != CVR_OK) fail_msg("set_view: %s", cvr_ctx_errmsg(ctx));
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    o.opacity = opacity;
    o.intensity = intensity;
    o.variant = CVR_DEPTHLESS_OPACITY;
    cvr_fb_clear(fb, 0, 0, 0, 1);
    s = cvr_renderer_draw(r, tf, &o, ra, NULL);
    if (s != CVR_OK) fail_msg("draw: %s", cvr_ctx_errmsg(ctx));
    const uint8_t *p = cvr_fb_u8(fb);
    size_t lit = 0;
    for (size_t i = 0; i < (size_t)w * (size_t)h; i++) lit += (p[4 * i] | p[4 * i + 1] | p[4 * i + 2]) != 0;
    if (cnt) cvr_renderer_counters(r, cnt);
    if (tm) cvr_renderer_timings(r, tm);
    cvr_renderer_destroy(r);
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
    cvr_tf_destroy(tf);
    cvr_ctx_destroy(ctx);
    return lit;
}

static void test_all_synthetic(void **state)
{
    (void)state;
    const char *specs[] = {"box:6x5x4", "warped:7x7x7", "ogrid:5x17x4", "graded:8x8x5", "degenerate:5x5x5", "degenerate-bad:5x5x5"};
    for (size_t i = 0; i < sizeof specs / sizeof specs[0]; i++)
        for (int m = 0; m < CVR_METHOD_COUNT; m++)
            for (int persp = 0; persp < 2; persp++) {
                cvr_grid *g = synth(specs[i]);
                cvr_render_counters c;
                cvr_render_timings t;
                size_t lit = render_count(g, (cvr_method_id)m, 48, 40, 35, 25, persp ? 40 : 0, 1.0, 1.0, &c, &t);
                if (lit < 100) fail_msg("%s method %d: only %zu pixels lit", specs[i], m, lit);
                assert_int_equal(c.cells_drawn, cvr_grid_num_cells(g));
                assert_int_equal(c.views, 1);
                assert_int_equal(c.draws, 1);
                assert_int_equal(c.structure_builds, m == CVR_METHOD_DEPTHLESS ? 0 : 1);
                assert_true(t.sort_s >= 0.0 && t.structures_s >= 0.0 && t.render_s > 0.0 && t.load_s >= 0.0);
                cvr_grid_destroy(g);
            }
}

static void nasa(const char *xyz, const char *q, int function, double opacity, double intensity)
{
    const char *xp = tu_data_path(0, xyz), *qp = tu_data_path(1, q);
    if (!tu_file_exists(xp) || !tu_file_exists(qp)) {
        print_message("%s or %s absent under %s: skipped\n", xyz, q, tu_data_dir());
        skip();
    }
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_plot3d_opts po = CVR_PLOT3D_OPTS_INIT;
    po.function = function;
    cvr_grid *g = NULL;
    if (cvr_plot3d_load(ctx, xp, qp, &po, &g) != CVR_OK) fail_msg("load: %s", cvr_ctx_errmsg(ctx));
    for (int m = 0; m < CVR_METHOD_COUNT; m++) {
        cvr_render_counters c;
        size_t lit = render_count(g, (cvr_method_id)m, 160, 160, 30, 25, 0, opacity, intensity, &c, NULL);
        if (lit < 500) fail_msg("%s method %d: only %zu pixels lit", xyz, m, lit);
        assert_true(c.cells_drawn > 30000);
    }
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

static void test_bluntfin(void **state)
{
    (void)state;
    nasa("bluntfinxyz.bin", "bluntfinq.bin", 100, 1.0, 1.0);
}

static void test_post(void **state)
{
    (void)state;
    /* T1: under make tsan (CVR_TEST_THIN) the blunt fin only: the same methods and threads on a
     * grid of 37 k cells instead of 103 k; every other build runs the post too */
    if (tu_thin() > 1) skip();
    nasa("postxyz.bin", "postq.bin", 153, 1.0, 1.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_names),
        cmocka_unit_test(test_create_errors),
        cmocka_unit_test(test_state_and_arg_errors),
        cmocka_unit_test(test_default_unit_distance),
        cmocka_unit_test(test_all_synthetic),
        cmocka_unit_test(test_bluntfin),
        cmocka_unit_test(test_post),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
