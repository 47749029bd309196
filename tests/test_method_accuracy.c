/* test_method_accuracy.c — the projection methods against the ray-casting oracle (issue 6): over
 * a sweep of view angles on synthetic grids, the RMSE of faces with depth (2.2), silhouette
 * splatting (2.3), incoherent projection (2.4) and projected tetrahedra against cvr/raycast.h,
 * 64x64, float framebuffer. Incoherent projection must beat faces-depth and splatting on average
 * and at the axis-aligned views where the paper says the simpler methods show artifacts. */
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
#include "cvr/raycast.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

#define W 64
#define H 64
#define NM 4

static const cvr_method_id methods[NM] = {CVR_METHOD_FACES_DEPTH, CVR_METHOD_SPLAT, CVR_METHOD_INCOHERENT, CVR_METHOD_TETRA};

typedef struct vw { double az, el; int axis; double fov; } vw;
/* axis = 1: the box's regular cells seen a few degrees off face-on (the near-90-degree views
 * where the paper says the simpler methods show artifacts). Exactly face-on, all of faces-depth,
 * splatting and incoherent projection are exact on the box (coalesced corners carry the whole
 * chord), so those views are in the table and the mean but not in the near-axis test. */
static const vw views[] = {
    {0, 0, 0, 0},  {90, 0, 0, 0},      {0, 90, 0, 0},   {2, 1.5, 1, 0},  {88, -3, 1, 0},  {4, 86, 1, 0},
    {-1, 5, 1, 0}, {30, 20, 0, 0},     {45, 35.26, 0, 0}, {-60, -30, 0, 0}, {120, 50, 0, 0}, {200, 10, 0, 0},
    {30, 20, 0, 40}, {3, 2, 1, 40}, /* perspective, 40 degrees */
};
#define NV (sizeof views / sizeof views[0])

/* RGB RMSE between a top-row-first f32 image and the oracle's (both premultiplied over black). */
static double rmse(const cvr_image *a, const cvr_image *b)
{
    double s = 0.0;
    for (size_t i = 0; i < (size_t)W * H; i++)
        for (int c = 0; c < 3; c++) {
            double d = (double)a->f32[4 * i + (size_t)c] - (double)b->f32[4 * i + (size_t)c];
            s += d * d;
        }
    return sqrt(s / (3.0 * W * H));
}

/* The grid: a synthetic spec, or "bluntfin" (the NASA file, density; NULL when absent). */
static cvr_grid *load(cvr_ctx *ctx, const char *spec)
{
    cvr_grid *g = NULL;
    if (strcmp(spec, "bluntfin") == 0) {
        const char *xyz = tu_data_path(0, "bluntfinxyz.bin"), *q = tu_data_path(1, "bluntfinq.bin");
        if (!tu_file_exists(xyz) || !tu_file_exists(q)) return NULL;
        cvr_plot3d_opts po = CVR_PLOT3D_OPTS_INIT;
        po.function = 100;
        assert_int_equal(cvr_plot3d_load(ctx, xyz, q, &po, &g), CVR_OK);
        return g;
    }
    assert_int_equal(cvr_grid_synthetic(ctx, spec, &g), CVR_OK);
    return g;
}

/* err[i] for views[idx[i]], i < nv (idx NULL: every view). */
static int sweep(const char *spec, double err[NV][NM], const size_t *idx, size_t nv)
{
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = load(ctx, spec);
    if (!g) {
        cvr_ctx_destroy(ctx);
        return 0;
    }
    double lo[3], hi[3], smin, smax;
    cvr_grid_bounds(g, lo, hi);
    cvr_grid_scalar_range(g, &smin, &smax);
    /* colour ramps with the scalar, constant extinction: about 2 optical depths across */
    double u = 1.0;
    if (strcmp(spec, "bluntfin") == 0) u = cvr_renderer_default_unit_distance(g) * 4.0;
    cvr_tf_point pts[3] = {{0, 0.1, 0.3, 0.9, 2.0}, {0.5, 0.2, 0.9, 0.3, 2.0}, {1, 0.9, 0.3, 0.1, 2.0}};
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create(ctx, pts, 3, 1, &tf), CVR_OK);
    cvr_tf_set_range(tf, smin, smax);
    cvr_raycaster *rc = NULL;
    assert_int_equal(cvr_raycaster_create(ctx, g, &rc), CVR_OK);
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    assert_int_equal(cvr_fb_create(ctx, W, H, CVR_FB_F32, &fb), CVR_OK);
    assert_int_equal(cvr_raster_create(ctx, fb, &ra), CVR_OK);
    cvr_renderer *r[NM];
    for (int m = 0; m < NM; m++) assert_int_equal(cvr_renderer_create(ctx, g, methods[m], &r[m]), CVR_OK);
    for (size_t i = 0; i < nv; i++) {
        size_t v = idx ? idx[i] : i;
        cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
        vp.width = W;
        vp.height = H;
        vp.azimuth = views[v].az;
        vp.elevation = views[v].el;
        vp.zoom = 0.9;
        vp.fov = views[v].fov;
        cvr_camera cam;
        assert_int_equal(cvr_camera_fit(ctx, &vp, lo, hi, &cam), CVR_OK);
        cvr_raycast_opts ro = CVR_RAYCAST_OPTS_INIT;
        ro.unit_distance = u;
        ro.background[3] = 1.0;
        ro.threads = 1;
        cvr_image ref = {0, 0, CVR_PIXEL_F32, NULL, NULL};
        assert_int_equal(cvr_raycaster_render(ctx, rc, tf, &cam, &ro, &ref, NULL), CVR_OK);
        for (int m = 0; m < NM; m++) {
            cvr_render_opts o = CVR_RENDER_OPTS_INIT;
            o.method = methods[m];
            /* faces-depth draws every pixel of a cell twice (front and back faces, each with the
             * whole thickness); the paper's user compensates with the opacity/intensity scales:
             * we halve its optical depth (u doubled), which for constant colour is exact. */
            o.unit_distance = methods[m] == CVR_METHOD_FACES_DEPTH ? 2.0 * u : u;
            cvr_fb_clear(fb, 0, 0, 0, 1);
            assert_int_equal(cvr_renderer_set_view(r[m], &cam, CVR_ORDER_BFSDFS), CVR_OK);
            assert_int_equal(cvr_renderer_draw(r[m], tf, &o, ra, NULL), CVR_OK);
            cvr_image img = {0, 0, CVR_PIXEL_F32, NULL, NULL};
            assert_int_equal(cvr_fb_to_image(ctx, fb, CVR_PIXEL_F32, &img), CVR_OK);
            err[i][m] = rmse(&img, &ref);
            cvr_image_free(&img);
        }
        cvr_image_free(&ref);
    }
    for (int m = 0; m < NM; m++) cvr_renderer_destroy(r[m]);
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
    cvr_raycaster_destroy(rc);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
    return 1;
}

static void run_grid(const char *spec)
{
    double err[NV][NM];
    assert_true(sweep(spec, err, NULL, NV));
    double mean[NM] = {0}, axis[NM] = {0};
    int na = 0;
    print_message("%s: RGB RMSE against the ray-casting oracle (64x64, f32)\n", spec);
    print_message("  %-14s %12s %12s %12s %12s\n", "view az/el", "faces-depth", "splat", "incoherent", "tetra");
    for (size_t v = 0; v < NV; v++) {
        print_message("  %6.1f/%-5.1f%s%s %12.5f %12.5f %12.5f %12.5f\n", views[v].az, views[v].el, views[v].fov > 0 ? "p" : " ",
                      views[v].axis ? "*" : " ",
                      err[v][0], err[v][1], err[v][2], err[v][3]);
        for (int m = 0; m < NM; m++) {
            mean[m] += err[v][m] / (double)NV;
            if (views[v].axis) axis[m] += err[v][m];
        }
        na += views[v].axis;
        if (views[v].axis) {
            /* at every near-axis view incoherent projection beats both simpler methods */
            if (!(err[v][2] < err[v][0] && err[v][2] < err[v][1]))
                fail_msg("%s view %g/%g: incoherent %.5f not below faces-depth %.5f and splat %.5f", spec, views[v].az,
                         views[v].el, err[v][2], err[v][0], err[v][1]);
        }
    }
    for (int m = 0; m < NM; m++) axis[m] /= na;
    print_message("  %-14s %12.5f %12.5f %12.5f %12.5f\n", "mean", mean[0], mean[1], mean[2], mean[3]);
    print_message("  %-14s %12.5f %12.5f %12.5f %12.5f   (* = near-axis views, p = perspective)\n", "mean near-axis", axis[0], axis[1], axis[2],
                  axis[3]);
    assert_true(mean[2] < mean[0]);
    assert_true(mean[2] < mean[1]);
    assert_true(axis[2] < axis[0]);
    assert_true(axis[2] < axis[1]);
}

static void test_box(void **state)
{
    (void)state;
    run_grid("box:5x5x5");
}

static void test_warped(void **state)
{
    (void)state;
    run_grid("warped:6x6x6");
}

/* The blunt fin: its cells are far from regular, so only the mean over a few views is tested
 * (the near-axis argument is about regular cells); u = 4 x the grid's default (about 2 optical
 * depths across). Skipped when the NASA file is absent. */
static void test_bluntfin(void **state)
{
    (void)state;
    /* T1: an accuracy table; under make tsan (CVR_TEST_THIN) skipped (as test_multipass_render's):
     * its oracle's and renderers' threads are the ones test_box and test_warped start */
    if (tu_thin() > 1) skip();
    double err[NV][NM];
    const size_t idx[] = {0, 4, 7, 10, 12}; /* 0/0, 88/-3, 30/20, 120/50, 30/20 perspective */
    const size_t nv = sizeof idx / sizeof idx[0];
    if (!sweep("bluntfin", err, idx, nv)) skip();
    double mean[NM] = {0};
    print_message("bluntfin: RGB RMSE against the ray-casting oracle (64x64, f32)\n");
    print_message("  %-14s %12s %12s %12s %12s\n", "view az/el", "faces-depth", "splat", "incoherent", "tetra");
    for (size_t i = 0; i < nv; i++) {
        const vw *w = &views[idx[i]];
        print_message("  %6.1f/%-5.1f%s  %12.5f %12.5f %12.5f %12.5f\n", w->az, w->el, w->fov > 0 ? "p" : " ", err[i][0],
                      err[i][1], err[i][2], err[i][3]);
        for (int m = 0; m < NM; m++) mean[m] += err[i][m] / (double)nv;
    }
    print_message("  %-14s %12.5f %12.5f %12.5f %12.5f\n", "mean", mean[0], mean[1], mean[2], mean[3]);
    assert_true(mean[2] < mean[0]);
    assert_true(mean[2] < mean[1]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_box),
        cmocka_unit_test(test_warped),
        cmocka_unit_test(test_bluntfin),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
