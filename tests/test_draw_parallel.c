/* test_draw_parallel.c — the renderer's draw on several threads by screen rows (MS11,
 * src/methods/draw_parallel.c) and the row-range rasters under it (raster rule R4c): a partition
 * of the rows into range rasters fed the same primitives writes the bytes and counters of one
 * raster; every method, blend and framebuffer draws the same bytes, renderer counters and raster
 * counters on 1, 2, 3 and 5 threads (with a selection, off-screen cells, repeated draws whose row
 * division moves, primitives the caller queued before the draw); a tiny framebuffer or grid takes
 * the one-thread loop; an allocation failure in a range is the draw's error. */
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
#include "raster/raster_internal.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

static uint64_t xs(uint64_t *s)
{
    uint64_t x = *s;
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    return *s = x;
}
static float unit(uint64_t *s) { return (float)((double)(xs(s) >> 11) * (1.0 / 9007199254740992.0)); }

/* A stream of primitives and state changes into r (the same stream for the same seed). */
static void feed(cvr_raster *r, int w, int h, uint64_t seed, int count)
{
    uint64_t s = seed;
    for (int i = 0; i < count; i++) {
        cvr_vertex v[4];
        const float cx = unit(&s) * (float)(w + 40) - 20.0f, cy = unit(&s) * (float)(h + 40) - 20.0f;
        const float rad = 1.0f + unit(&s) * (i % 7 == 0 ? 60.0f : 9.0f);
        for (int k = 0; k < 4; k++) {
            v[k].x = cx + rad * (unit(&s) * 2.0f - 1.0f);
            v[k].y = cy + rad * (unit(&s) * 2.0f - 1.0f);
            v[k].z = 0.0f;
            v[k].r = unit(&s);
            v[k].g = unit(&s);
            v[k].b = unit(&s);
            v[k].a = unit(&s);
        }
        switch (i % 11) {
        case 3: assert_int_equal(cvr_raster_line(r, &v[0], &v[1]), CVR_OK); break;
        case 5: assert_int_equal(cvr_raster_point(r, &v[2]), CVR_OK); break;
        case 7: assert_int_equal(cvr_raster_quad(r, v), CVR_OK); break;
        case 8: assert_int_equal(cvr_raster_blend(r, i % 2 ? CVR_BF_ONE : CVR_BF_SA, CVR_BF_ONE), CVR_OK); break;
        case 9: assert_int_equal(cvr_raster_blend(r, CVR_BF_SA, CVR_BF_MSA), CVR_OK); break;
        case 10: assert_int_equal(cvr_raster_dither(r, (i / 11) % 2), CVR_OK); break;
        default: assert_int_equal(cvr_raster_triangle(r, &v[0], &v[1], &v[2]), CVR_OK); break;
        }
    }
}

/* R4c: rows split at j1 and j2 into three range rasters give one raster's bytes and counters. */
static void range_case(cvr_fb_mode mode, int w, int h, int j1, int j2)
{
    cvr_fb *fa = NULL, *fb = NULL;
    cvr_raster *ra = NULL, *parent = NULL, *part[3] = {NULL, NULL, NULL};
    assert_int_equal(cvr_fb_create(NULL, w, h, mode, &fa), CVR_OK);
    assert_int_equal(cvr_fb_create(NULL, w, h, mode, &fb), CVR_OK);
    cvr_fb_clear(fa, 0.1f, 0.2f, 0.3f, 0.4f);
    cvr_fb_clear(fb, 0.1f, 0.2f, 0.3f, 0.4f);
    assert_int_equal(cvr_raster_create(NULL, fa, &ra), CVR_OK);
    assert_int_equal(cvr_raster_blend(ra, CVR_BF_SA, CVR_BF_MSA), CVR_OK);
    feed(ra, w, h, 0x1234567u, 3000);
    assert_int_equal(cvr_raster_flush(ra), CVR_OK);
    cvr_raster_stats one;
    cvr_raster_get_stats(ra, &one, NULL);
    assert_true(one.fragments > 10000);
    assert_int_equal(cvr_raster_create(NULL, fb, &parent), CVR_OK);
    assert_int_equal(cvr_raster_blend(parent, CVR_BF_SA, CVR_BF_MSA), CVR_OK);
    const int r0[3] = {0, j1 + 1, j2 + 1}, r1[3] = {j1, j2, h - 1};
    for (int k = 0; k < 3; k++) {
        assert_int_equal(cvr__raster_create_range(NULL, parent, k, 3, r0[k], r1[k], &part[k]), CVR_OK);
        feed(part[k], w, h, 0x1234567u, 3000);
        uint64_t p = 0, d = 0;
        cvr__raster_counts(part[k], &p, &d);
        assert_int_equal(p, one.primitives); /* each range counts every submission */
        if (k) cvr__raster_set_counts(part[k], 0, 0);
        assert_int_equal(cvr__raster_absorb(parent, part[k], k == 2), CVR_OK);
    }
    assert_int_equal(cvr_raster_flush(parent), CVR_OK);
    cvr_raster_stats sum;
    cvr_raster_get_stats(parent, &sum, NULL);
    assert_int_equal(sum.primitives, one.primitives);
    assert_int_equal(sum.fragments, one.fragments);
    assert_int_equal(sum.lost, one.lost);
    assert_int_equal(sum.saturated, one.saturated);
    assert_int_equal(sum.dropped, one.dropped);
    if (cvr_fb_u8(fa)) assert_memory_equal(cvr_fb_u8(fa), cvr_fb_u8(fb), (size_t)w * (size_t)h * 4);
    if (cvr_fb_f32(fa)) assert_memory_equal(cvr_fb_f32(fa), cvr_fb_f32(fb), (size_t)w * (size_t)h * 4 * sizeof(float));
    for (int k = 0; k < 3; k++) cvr_raster_destroy(part[k]);
    cvr_raster_destroy(parent);
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fa);
    cvr_fb_destroy(fb);
}

static void test_range_rasters(void **state)
{
    (void)state;
    range_case(CVR_FB_U8, 97, 83, 20, 21);  /* a one-row range */
    range_case(CVR_FB_BOTH, 64, 70, 0, 47); /* a range starting at row 0 of one row */
    range_case(CVR_FB_F32, 50, 40, 15, 31);
}

static void test_range_errors(void **state)
{
    (void)state;
    cvr_fb *fb = NULL;
    cvr_raster *p = NULL, *r = NULL;
    assert_int_equal(cvr_fb_create(NULL, 16, 40, CVR_FB_U8, &fb), CVR_OK);
    assert_int_equal(cvr_raster_create(NULL, fb, &p), CVR_OK);
    assert_int_equal(cvr__raster_create_range(NULL, p, 0, 1, 0, 5, &r), CVR_ERR_ARG);
    assert_int_equal(cvr__raster_create_range(NULL, p, 2, 2, 0, 5, &r), CVR_ERR_ARG);
    assert_int_equal(cvr__raster_create_range(NULL, p, 0, 2, 6, 5, &r), CVR_ERR_ARG);
    assert_int_equal(cvr__raster_create_range(NULL, NULL, 0, 2, 0, 5, &r), CVR_ERR_ARG);
    assert_null(r);
    assert_int_equal(cvr__raster_create_range(NULL, p, 1, 2, 30, 1000, &r), CVR_OK); /* clipped to the rows */
    cvr_raster_destroy(r);
    cvr_raster_destroy(p);
    cvr_fb_destroy(fb);
}

typedef struct drawn {
    unsigned char *u8;
    float *f32;
    cvr_raster_stats st;
    cvr_render_counters rc;
    cvr_status s;
} drawn;

static void drawn_free(drawn *d)
{
    free(d->u8);
    free(d->f32);
}

static cvr_ctx *raster_ctx; /* the context of draw_with's rasters (NULL: none) */

/* One draw of r's view with the raster on `threads` threads; `pre` queues a triangle first. */
static drawn draw_with(cvr_renderer *r, const cvr_tf *tf, const cvr_render_opts *o, int w, int h, cvr_fb_mode mode,
                       int threads, const uint8_t *select, int pre, int repeats, unsigned debug)
{
    drawn d;
    memset(&d, 0, sizeof d);
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    assert_int_equal(cvr_fb_create(NULL, w, h, mode, &fb), CVR_OK);
    assert_int_equal(cvr_raster_create(raster_ctx, fb, &ra), CVR_OK);
    assert_int_equal(cvr_raster_threads(ra, threads), CVR_OK);
    cvr__raster_debug(ra, debug);
    for (int k = 0; k < repeats; k++) {
        cvr_fb_clear(fb, 0.05f, 0.1f, 0.0f, 0.0f);
        if (pre) {
            cvr_vertex v[3] = {{3, 2, 0, 1, 0, 0, 0.5f}, {(float)w - 4, 9, 0, 0, 1, 0, 0.5f}, {9, (float)h - 3, 0, 0, 0, 1, 0.5f}};
            assert_int_equal(cvr_raster_blend(ra, CVR_BF_SA, CVR_BF_MSA), CVR_OK);
            assert_int_equal(cvr_raster_triangle(ra, &v[0], &v[1], &v[2]), CVR_OK);
        }
        d.s = cvr_renderer_draw(r, tf, o, ra, select);
        if (d.s != CVR_OK) break;
    }
    cvr_raster_get_stats(ra, &d.st, NULL);
    cvr_renderer_counters(r, &d.rc);
    const size_t n = (size_t)w * (size_t)h * 4;
    if (cvr_fb_u8(fb)) {
        d.u8 = malloc(n);
        memcpy(d.u8, cvr_fb_u8(fb), n);
    }
    if (cvr_fb_f32(fb)) {
        d.f32 = malloc(n * sizeof(float));
        memcpy(d.f32, cvr_fb_f32(fb), n * sizeof(float));
    }
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
    return d;
}

static void same(const drawn *a, const drawn *b, int w, int h)
{
    const size_t n = (size_t)w * (size_t)h * 4;
    assert_int_equal(a->s, b->s);
    if (a->u8) assert_memory_equal(a->u8, b->u8, n);
    if (a->f32) assert_memory_equal(a->f32, b->f32, n * sizeof(float));
    assert_int_equal(a->st.primitives, b->st.primitives);
    assert_int_equal(a->st.fragments, b->st.fragments);
    assert_int_equal(a->st.lost, b->st.lost);
    assert_int_equal(a->st.saturated, b->st.saturated);
    assert_int_equal(a->st.dropped, b->st.dropped);
    assert_int_equal(a->rc.cells_drawn, b->rc.cells_drawn);
    assert_int_equal(a->rc.cells_skipped, b->rc.cells_skipped);
    assert_int_equal(a->rc.primitives, b->rc.primitives);
}

typedef struct dcase {
    const char *grid;
    int w, h;
    double az, el, zoom, fov;
    cvr_fb_mode mode;
    cvr_blend_mode blend;
    cvr_vertex_colour vc;
    double overlap;
    int select, pre;
} dcase;

static void run_case(const dcase *c, cvr_method_id m)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, c->grid, &g), CVR_OK);
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
    double smin, smax, lo[3], hi[3];
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    cvr_grid_bounds(g, lo, hi);
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = c->w;
    vp.height = c->h;
    vp.azimuth = c->az;
    vp.elevation = c->el;
    vp.zoom = c->zoom;
    vp.fov = c->fov;
    cvr_camera cam;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &cam), CVR_OK);
    cvr_renderer *r = NULL;
    assert_int_equal(cvr_renderer_create(NULL, g, m, &r), CVR_OK);
    assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    o.method = m;
    o.blend = c->blend;
    o.vertex_colour = c->vc;
    o.splat_overlap = c->overlap;
    if (m == CVR_METHOD_DEPTHLESS) o.blend = CVR_BLEND_LINEAR, o.vertex_colour = CVR_VERTEX_MEAN;
    if (o.blend == CVR_BLEND_EXACT && c->mode == CVR_FB_U8) o.blend = CVR_BLEND_MULTIPASS;
    const size_t nc = cvr_grid_num_cells(g);
    uint8_t *sel = NULL;
    if (c->select) {
        sel = malloc(nc);
        for (size_t i = 0; i < nc; i++) sel[i] = (uint8_t)((i * 7919u) % 3 != 0);
    }
    drawn one = draw_with(r, tf, &o, c->w, c->h, c->mode, 1, sel, c->pre, 1, 0);
    assert_int_equal(one.s, CVR_OK);
    assert_true(one.st.fragments > 0);
    /* 2, 3 and 5 threads; T1: under make tsan (CVR_TEST_THIN) 2 and 5 only */
    for (int t = 2; t <= 5; t += (t == 3 ? 2 : 1)) {
        if (t == 3 && tu_thin() > 1) continue;
        drawn par = draw_with(r, tf, &o, c->w, c->h, c->mode, t, sel, c->pre, t == 2 ? 3 : 1, 0);
        /* with 2 threads three draws in a row: the row division moves in between (MS11b) */
        same(&one, &par, c->w, c->h);
        drawn_free(&par);
    }
    drawn_free(&one);
    free(sel);
    cvr_renderer_destroy(r);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
}

static const dcase cases[] = {
    {"warped:18x16x14", 160, 144, 30, 20, 1, 0, CVR_FB_U8, CVR_BLEND_LINEAR, CVR_VERTEX_MEAN, 0, 0, 0},
    {"ogrid:20x16x10", 128, 200, 70, -35, 1, 40, CVR_FB_U8, CVR_BLEND_MULTIPASS, CVR_VERTEX_MEAN, 0, 1, 1},
    {"warped:12x12x12", 150, 120, 200, 50, 2.5, 0, CVR_FB_BOTH, CVR_BLEND_EXACT, CVR_VERTEX_INTEGRAL_REFINED, 0.7, 0, 1},
    {"box:10x9x8", 96, 100, 10, 80, 1, 30, CVR_FB_F32, CVR_BLEND_LINEAR, CVR_VERTEX_INTEGRAL, 2.0, 1, 0},
};

static void test_methods(void **state)
{
    (void)state;
    /* T1: every case x method; under make tsan (CVR_TEST_THIN) half of them, each method in two of
     * the four cases */
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        for (int m = 0; m < CVR_METHOD_COUNT; m++)
            if (tu_thin() == 1 || (i + (size_t)m) % 2 == 0) run_case(&cases[i], (cvr_method_id)m);
}

/* A framebuffer of fewer than two bands, and a grid of fewer than CVR__PAR_MIN_CELLS cells, draw
 * on one thread's loop: the same bytes either way. */
static void test_small(void **state)
{
    (void)state;
    dcase c = {"warped:12x10x8", 120, 20, 30, 20, 1, 0, CVR_FB_U8, CVR_BLEND_LINEAR, CVR_VERTEX_MEAN, 0, 0, 0};
    run_case(&c, CVR_METHOD_INCOHERENT);
    dcase d = {"box:4x4x4", 64, 64, 30, 20, 1, 0, CVR_FB_U8, CVR_BLEND_LINEAR, CVR_VERTEX_MEAN, 0, 0, 0};
    run_case(&d, CVR_METHOD_FACES_DEPTH);
}

/* An allocation failure inside a range raster is the draw's error, with the raster's message. */
static void test_error(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, "warped:10x10x10", &g), CVR_OK);
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = vp.height = 96;
    cvr_camera cam;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &cam), CVR_OK);
    cvr_renderer *r = NULL;
    assert_int_equal(cvr_renderer_create(ctx, g, CVR_METHOD_TETRA, &r), CVR_OK);
    assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    raster_ctx = ctx;
    for (int t = 1; t <= 2; t++) {
        cvr_ctx_clear(ctx);
        drawn d = draw_with(r, tf, &o, 96, 96, CVR_FB_U8, t, NULL, 0, 1, CVR__DBG_FAIL_ALLOC);
        assert_int_equal(d.s, CVR_ERR_NOMEM);
        assert_non_null(strstr(cvr_ctx_errmsg(ctx), "out of memory"));
        drawn_free(&d);
    }
    raster_ctx = NULL;
    cvr_renderer_destroy(r);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

/* The NASA grids at the benchmark's size, every method, 1 and 2 threads (skipped without them). */
static void test_nasa(void **state)
{
    (void)state;
    const char *xyz = tu_data_path(0, "postxyz.bin"), *q = tu_data_path(1, "postq.bin");
    if (!tu_file_exists(xyz) || !tu_file_exists(q)) skip();
    cvr_grid *g = NULL;
    cvr_plot3d_opts po = CVR_PLOT3D_OPTS_INIT;
    po.function = 153;
    assert_int_equal(cvr_plot3d_load(NULL, xyz, q, &po, &g), CVR_OK);
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
    double smin, smax, lo[3], hi[3];
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    cvr_grid_bounds(g, lo, hi);
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    /* T1: the benchmark's 384 x 384; 192 x 192 under make tsan (CVR_TEST_THIN): the same rows
     * split between the threads, a quarter of the fragments */
    const int sz = tu_thin() > 1 ? 192 : 384;
    vp.width = vp.height = sz;
    vp.azimuth = 32;
    cvr_camera cam;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &cam), CVR_OK);
    /* T1: every method; under make tsan (CVR_TEST_THIN) faces-depth and incoherent (test_methods has
     * every method's threads on synthetic grids) */
    for (int m = tu_thin() > 1; m < CVR_METHOD_COUNT; m += tu_thin() > 1 ? 2 : 1) {
        cvr_renderer *r = NULL;
        assert_int_equal(cvr_renderer_create(NULL, g, (cvr_method_id)m, &r), CVR_OK);
        assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
        cvr_render_opts o = CVR_RENDER_OPTS_INIT;
        if (m == CVR_METHOD_INCOHERENT || m == CVR_METHOD_FACES_DEPTH) o.blend = CVR_BLEND_MULTIPASS;
        drawn one = draw_with(r, tf, &o, sz, sz, CVR_FB_U8, 1, NULL, 0, 1, 0);
        drawn two = draw_with(r, tf, &o, sz, sz, CVR_FB_U8, 2, NULL, 0, 1, 0);
        same(&one, &two, sz, sz);
        drawn_free(&one);
        drawn_free(&two);
        cvr_renderer_destroy(r);
    }
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_range_rasters), cmocka_unit_test(test_range_errors), cmocka_unit_test(test_methods),
        cmocka_unit_test(test_small),         cmocka_unit_test(test_error),        cmocka_unit_test(test_nasa),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
