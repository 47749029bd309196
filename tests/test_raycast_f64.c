/* test_raycast_f64.c — the oracle's double-precision image (cvr_raycaster_render_f64,
 * cvr_raycast_render_f64; rule R11 of src/oracle/raycast.c): every value rounded to float is
 * exactly the float image's, for orthographic and perspective views, supersampling, a
 * background, and any thread count; a closed form (the constant box seen face-on) holds to
 * double precision where float cannot; the buffer-size, NULL and option errors leave the buffer
 * untouched and name the function. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "cvr.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>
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
    double lo[3], hi[3];
    vp.width = w, vp.height = h, vp.azimuth = az, vp.elevation = el, vp.fov = fov;
    cvr_grid_bounds(g, lo, hi);
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, cam), CVR_OK);
}

static cvr_tf *bound_default_tf(const cvr_grid *g)
{
    cvr_tf *tf = NULL;
    double smin, smax;
    assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    return tf;
}

/* The f64 image rounds to the f32 image exactly, and is not just the floats widened. */
static void check_same(const char *spec, double fov, int supersample, int threads, const double bg[4])
{
    cvr_grid *g = synth(spec);
    cvr_tf *tf = bound_default_tf(g);
    cvr_camera cam;
    fit(g, 23, 17, 30.0, 20.0, fov, &cam);
    cvr_raycast_opts o = CVR_RAYCAST_OPTS_INIT;
    o.unit_distance = 0.0;
    o.supersample = supersample;
    o.threads = threads;
    for (int c = 0; c < 4; c++) o.background[c] = bg[c];
    cvr_image img = {0, 0, CVR_PIXEL_F32, NULL, NULL};
    cvr_raycast_stats s32, s64;
    assert_int_equal(cvr_raycast_render(NULL, g, tf, &cam, &o, &img, &s32), CVR_OK);
    size_t n = (size_t)cam.width * (size_t)cam.height * 4;
    double *d = malloc(n * sizeof *d);
    assert_non_null(d);
    assert_int_equal(cvr_raycast_render_f64(NULL, g, tf, &cam, &o, d, n, &s64), CVR_OK);
    size_t wider = 0;
    for (size_t i = 0; i < n; i++) {
        assert_true(isfinite(d[i]));
        assert_true((float)d[i] == img.f32[i]);
        if (d[i] != (double)img.f32[i]) wider++;
    }
    assert_true(wider > 0); /* the doubles carry more than the floats */
    assert_true(s32.rays == s64.rays && s32.rays_hit == s64.rays_hit && s32.entries == s64.entries);
    assert_true(s32.tets == s64.tets && s32.pieces == s64.pieces && s64.lost == 0);
    free(d);
    cvr_image_free(&img);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
}

static void test_rounds_to_f32(void **state)
{
    (void)state;
    const double black[4] = {0, 0, 0, 1}, clear[4] = {0, 0, 0, 0}, grey[4] = {0.25, 0.5, 0.75, 0.5};
    check_same("warped:6x6x6", 0.0, 1, 1, black);
    check_same("warped:6x6x6", 0.0, 1, 3, clear);
    check_same("ogrid:5x9x3", 40.0, 2, 2, grey);
    check_same("box:3x4x5", 0.0, 3, 0, grey);
}

/* Thread count does not change a bit of the doubles (rows are independent). */
static void test_threads_invariant(void **state)
{
    (void)state;
    cvr_grid *g = synth("graded:7x7x7");
    cvr_tf *tf = bound_default_tf(g);
    cvr_camera cam;
    fit(g, 31, 29, 210.0, 30.0, 0.0, &cam);
    size_t n = (size_t)cam.width * (size_t)cam.height * 4;
    double *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b);
    assert_non_null(a);
    assert_non_null(b);
    cvr_raycaster *rc = NULL;
    assert_int_equal(cvr_raycaster_create(NULL, g, &rc), CVR_OK);
    cvr_raycast_opts o = CVR_RAYCAST_OPTS_INIT;
    o.threads = 1;
    assert_int_equal(cvr_raycaster_render_f64(NULL, rc, tf, &cam, &o, a, n, NULL), CVR_OK);
    for (int t = 2; t <= 5; t += 3) {
        o.threads = t;
        memset(b, 0xff, n * sizeof *b);
        assert_int_equal(cvr_raycaster_render_f64(NULL, rc, tf, &cam, &o, b, n, NULL), CVR_OK);
        assert_memory_equal(a, b, n * sizeof *a);
    }
    cvr_raycaster_destroy(rc);
    free(a);
    free(b);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
}

/* box:2x2x2 face-on (azimuth 0, elevation 0: rays along -x through the unit cube), a TF that is
 * constant colour c and extinction tau: every covered pixel is c (1 - exp(-tau/u)) + exp(-tau/u) bg
 * in closed form; the doubles meet it to 1e-14, far inside float's 6e-8. */
static void test_closed_form(void **state)
{
    (void)state;
    cvr_grid *g = synth("box:2x2x2");
    const cvr_tf_point p[2] = {{0.0, 0.8, 0.4, 0.2, 1.5}, {1.0, 0.8, 0.4, 0.2, 1.5}};
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create(NULL, p, 2, 0, &tf), CVR_OK);
    cvr_camera cam;
    fit(g, 16, 16, 0.0, 0.0, 0.0, &cam);
    cvr_raycast_opts o = CVR_RAYCAST_OPTS_INIT;
    o.unit_distance = 0.7;
    o.min_transmittance = 0.0;
    o.background[0] = 0.1, o.background[1] = 0.2, o.background[2] = 0.3, o.background[3] = 1.0;
    double *d = calloc(16 * 16 * 4, sizeof *d);
    assert_non_null(d);
    assert_int_equal(cvr_raycast_render_f64(NULL, g, tf, &cam, &o, d, 16 * 16 * 4, NULL), CVR_OK);
    double T = exp(-1.5 / 0.7), want[4] = {0.8 * (1 - T) + T * 0.1, 0.4 * (1 - T) + T * 0.2, 0.2 * (1 - T) + T * 0.3, 1.0};
    /* the centre pixels lie well inside the cube's projection */
    int checked = 0;
    for (int y = 6; y < 10; y++)
        for (int x = 6; x < 10; x++)
            for (int c = 0; c < 4; c++) {
                assert_true(fabs(d[4 * (16 * y + x) + c] - want[c]) < 1e-14);
                checked++;
            }
    assert_int_equal(checked, 64);
    free(d);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
}

static void test_errors(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = synth("box:3x3x3");
    cvr_tf *tf = bound_default_tf(g);
    cvr_camera cam;
    fit(g, 8, 4, 30.0, 20.0, 0.0, &cam);
    double buf[8 * 4 * 4 + 1];
    for (size_t i = 0; i < sizeof buf / sizeof buf[0]; i++) buf[i] = -7.0;
    /* too small by one double: nothing written */
    assert_int_equal(cvr_raycast_render_f64(ctx, g, tf, &cam, NULL, buf, 8 * 4 * 4 - 1, NULL), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "cvr_raycaster_render_f64"));
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "128"));
    for (size_t i = 0; i < sizeof buf / sizeof buf[0]; i++) assert_true(buf[i] == -7.0);
    assert_int_equal(cvr_raycast_render_f64(ctx, g, tf, &cam, NULL, NULL, 128, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_raycast_render_f64(ctx, g, NULL, &cam, NULL, buf, 128, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_raycast_render_f64(ctx, g, tf, NULL, NULL, buf, 128, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_raycast_render_f64(ctx, NULL, tf, &cam, NULL, buf, 128, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_raycaster_render_f64(ctx, NULL, tf, &cam, NULL, buf, 128, NULL), CVR_ERR_ARG);
    cvr_raycast_opts o = CVR_RAYCAST_OPTS_INIT;
    o.supersample = 0;
    assert_int_equal(cvr_raycast_render_f64(ctx, g, tf, &cam, &o, buf, 128, NULL), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "supersample"));
    /* max_pixels applies as to the float image */
    cvr_limits lim = {16, 0, 0, 0, 0};
    assert_int_equal(cvr_ctx_set_limits(ctx, &lim), CVR_OK);
    assert_int_equal(cvr_raycast_render_f64(ctx, g, tf, &cam, NULL, buf, 128, NULL), CVR_ERR_LIMIT);
    for (size_t i = 0; i < sizeof buf / sizeof buf[0]; i++) assert_true(buf[i] == -7.0);
    /* exactly the size is enough, and the extra double past it is left alone */
    cvr_limits def = {0, 0, 0, 0, 0};
    assert_int_equal(cvr_ctx_set_limits(ctx, &def), CVR_OK);
    assert_int_equal(cvr_raycast_render_f64(ctx, g, tf, &cam, NULL, buf, 128, NULL), CVR_OK);
    assert_true(buf[128] == -7.0);
    for (size_t i = 0; i < 128; i++) assert_true(buf[i] >= 0.0 && buf[i] <= 1.0);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rounds_to_f32),
        cmocka_unit_test(test_threads_invariant),
        cmocka_unit_test(test_closed_form),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
