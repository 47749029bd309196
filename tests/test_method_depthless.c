/* test_method_depthless.c — depthless cell face projection (paper §2.1): each face drawn once
 * (D3, counted), vertex colours from the TF (D1, checked at a pixel), selection and blanking
 * (D2), the additive variant's independence of the order, golden hashes, thread invariance. */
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
#include "support/method_fixture.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

static cvr_view_params view(double az, double el, double fov) { return mf_view(61, 47, az, el, fov); }

static void scene_open(mf_scene *s, cvr_grid *g, const cvr_view_params *vp, cvr_fb_mode mode, int threads,
                       cvr_order_method order)
{
    mf_scene_open(s, g, vp, mode, CVR_METHOD_DEPTHLESS, threads, -1, order);
}

/* D3: with every cell drawn, each face of the grid is drawn exactly once. */
static void test_each_face_once(void **state)
{
    (void)state;
    const int dims[][3] = {{2, 2, 2}, {5, 4, 3}, {3, 7, 2}};
    for (int d = 0; d < 3; d++) {
        char spec[64];
        snprintf(spec, sizeof spec, "box:%dx%dx%d", dims[d][0], dims[d][1], dims[d][2]);
        cvr_view_params vp = view(30, 20, 0);
        mf_scene s;
        scene_open(&s, mf_synth(spec), &vp, CVR_FB_U8, 1, CVR_ORDER_BFSDFS);
        for (int var = 0; var < 2; var++) {
            cvr_render_opts o = CVR_RENDER_OPTS_INIT;
            o.variant = (cvr_depthless_variant)var;
            mf_scene_draw(&s, NULL, &o, NULL, NULL);
            cvr_render_counters c;
            cvr_renderer_counters(s.r, &c);
            uint64_t ni = (uint64_t)dims[d][0], nj = (uint64_t)dims[d][1], nk = (uint64_t)dims[d][2];
            uint64_t faces = ni * (nj - 1) * (nk - 1) + (ni - 1) * nj * (nk - 1) + (ni - 1) * (nj - 1) * nk;
            assert_int_equal(c.primitives, faces);
            assert_int_equal(c.cells_drawn, (ni - 1) * (nj - 1) * (nk - 1));
        }
        mf_scene_close(&s);
    }
}

/* D3 with a selection: a single cell draws its 6 faces, two face neighbours 11. */
static void test_selection_faces(void **state)
{
    (void)state;
    cvr_view_params vp = view(30, 20, 0);
    mf_scene s;
    scene_open(&s, mf_synth("box:5x4x3"), &vp, CVR_FB_U8, 1, CVR_ORDER_BFSDFS);
    size_t nc = cvr_grid_num_cells(s.g);
    uint8_t *sel = calloc(nc, 1);
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    uint64_t f0, f1, f2, fall;
    mf_scene_draw(&s, NULL, &o, NULL, &fall);
    mf_scene_draw(&s, NULL, &o, sel, &f0);
    cvr_render_counters c;
    cvr_renderer_counters(s.r, &c);
    assert_int_equal(f0, 0);
    assert_int_equal(c.primitives, 0);
    assert_int_equal(c.cells_drawn, 0);
    size_t mid = cvr_grid_cell_index(s.g, 1, 1, 1);
    sel[mid] = 1;
    mf_scene_draw(&s, NULL, &o, sel, &f1);
    cvr_renderer_counters(s.r, &c);
    assert_int_equal(c.primitives, 6);
    sel[cvr_grid_cell_index(s.g, 2, 1, 1)] = 1;
    mf_scene_draw(&s, NULL, &o, sel, &f2);
    cvr_renderer_counters(s.r, &c);
    assert_int_equal(c.primitives, 11);
    assert_true(f1 > 0 && f1 < f2 && f2 < fall);
    free(sel);
    mf_scene_close(&s);
}

/* Blanked cells are not drawn: blanking a point gives the same image as deselecting the cells
 * that touch it (an absolute TF, so the scalar range does not move). */
static void test_blanked_like_unselected(void **state)
{
    (void)state;
    cvr_view_params vp = view(-25, 30, 0);
    cvr_tf_point pts[2] = {{0, 0, 0.2, 1, 0.1}, {1, 1, 0.5, 0, 0.6}};
    for (int var = 0; var < 2; var++) {
        cvr_grid *gb = mf_synth("box:5x5x4");
        int32_t *ib = NULL;
        assert_int_equal(cvr_grid_enable_iblank(NULL, gb, &ib), CVR_OK);
        size_t hole = 2 + 5 * (2 + 5 * 1); /* point (2,2,1): 8 cells touch it */
        ib[hole] = 0;
        assert_int_equal(cvr_grid_finalize(NULL, gb), CVR_OK);
        cvr_tf *tf = NULL;
        assert_int_equal(cvr_tf_create(NULL, pts, 2, 0, &tf), CVR_OK);
        cvr_render_opts o = CVR_RENDER_OPTS_INIT;
        o.variant = (cvr_depthless_variant)var;
        mf_scene a, b;
        scene_open(&a, gb, &vp, CVR_FB_U8, 1, CVR_ORDER_BFSDFS);
        uint64_t fa, fb;
        uint64_t ha = mf_scene_draw(&a, tf, &o, NULL, &fa);
        cvr_render_counters c;
        cvr_renderer_counters(a.r, &c);
        assert_int_equal(c.cells_drawn, 4 * 4 * 3 - 8);
        scene_open(&b, mf_synth("box:5x5x4"), &vp, CVR_FB_U8, 1, CVR_ORDER_BFSDFS);
        size_t nc = cvr_grid_num_cells(b.g);
        uint8_t *sel = malloc(nc);
        for (size_t i = 0; i < nc; i++) sel[i] = (uint8_t)!cvr_grid_cell_blanked(a.g, i);
        uint64_t hb = mf_scene_draw(&b, tf, &o, sel, &fb);
        assert_true(ha == hb);
        assert_int_equal(fa, fb);
        uint64_t fall;
        mf_scene_draw(&b, tf, &o, NULL, &fall);
        assert_true(fa < fall);
        free(sel);
        cvr_tf_destroy(tf);
        mf_scene_close(&a);
        mf_scene_close(&b);
    }
}

/* D1 at a pixel: one cell face-on, constant scalar; additive = 2 faces of c·α over black
 * (front and back face cover the pixel), opacity variant = c·α + c·α(1−α). */
static void test_pixel_colour(void **state)
{
    (void)state;
    cvr_grid *g = mf_synth("box:2x2x2");
    double *sc = cvr_grid_scalar(g);
    for (int n = 0; n < 8; n++) sc[n] = 0.25;
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    cvr_view_params vp = view(0, 0, 0);
    vp.width = vp.height = 32;
    mf_scene s;
    scene_open(&s, g, &vp, CVR_FB_BOTH, 1, CVR_ORDER_BFSDFS);
    cvr_tf_point pts[1] = {{0, 0.6, 0.3, 0.9, 0.4}};
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create(NULL, pts, 1, 0, &tf), CVR_OK);
    const double rgb[3] = {0.6, 0.3, 0.9};
    for (int var = 0; var < 2; var++) {
        cvr_render_opts o = CVR_RENDER_OPTS_INIT;
        o.variant = (cvr_depthless_variant)var;
        o.intensity = 0.5;
        o.opacity = 1.5; /* α = 0.6 */
        mf_scene_draw(&s, tf, &o, NULL, NULL);
        const float *f = cvr_fb_f32(s.fb);
        const uint8_t *u = cvr_fb_u8(s.fb);
        size_t px = (16 * 32 + 16) * 4;
        for (int ch = 0; ch < 3; ch++) {
            double c = rgb[ch] * 0.5, al = 0.6;
            double e = var == 0 ? 2.0 * c * al : c * al + c * al * (1.0 - al);
            if (fabs(f[px + ch] - e) > 1e-4) fail_msg("variant %d ch %d: %g, expected %g", var, ch, f[px + ch], e);
            assert_true(fabs(u[px + ch] / 255.0 - e) < 2.5 / 255.0);
        }
    }
    cvr_tf_destroy(tf);
    mf_scene_close(&s);
}

/* The additive variant's saturating adds commute: any order gives the same 8-bit image. */
static void test_additive_order_free(void **state)
{
    (void)state;
    cvr_view_params vp = view(50, -20, 0);
    mf_scene a, b;
    scene_open(&a, mf_synth("ogrid:5x13x4"), &vp, CVR_FB_U8, 1, CVR_ORDER_BFSDFS);
    scene_open(&b, mf_synth("ogrid:5x13x4"), &vp, CVR_FB_U8, 1, CVR_ORDER_CENTROID);
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    o.intensity = 0.7;
    assert_true(mf_scene_draw(&a, NULL, &o, NULL, NULL) == mf_scene_draw(&b, NULL, &o, NULL, NULL));
    mf_scene_close(&a);
    mf_scene_close(&b);
}

static uint64_t threads_case(const char *spec, int var, int t, void *ud)
{
    (void)ud;
    cvr_view_params vp = view(40, 30, var ? 35 : 0);
    mf_scene s;
    scene_open(&s, mf_synth(spec), &vp, CVR_FB_BOTH, t, CVR_ORDER_BFSDFS);
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    o.variant = (cvr_depthless_variant)var;
    o.opacity = 0.5;
    uint64_t hsh = mf_scene_draw(&s, NULL, &o, NULL, NULL);
    mf_scene_close(&s);
    return hsh;
}

static void test_threads_invariant(void **state)
{
    (void)state;
    const char *const specs[] = {"warped:9x8x7", "ogrid:5x13x4"};
    mf_threads_invariant(specs, 2, threads_case, NULL);
}

/* No per-view structures: set_view never counts a build, structures_s stays 0. */
static void test_no_structures(void **state)
{
    (void)state;
    cvr_view_params vp = view(10, 10, 0);
    mf_scene s;
    scene_open(&s, mf_synth("warped:6x6x6"), &vp, CVR_FB_U8, 1, CVR_ORDER_BFSDFS);
    assert_int_equal(cvr_renderer_set_view(s.r, &s.cam, CVR_ORDER_CENTROID), CVR_OK);
    cvr_render_counters c;
    cvr_renderer_counters(s.r, &c);
    assert_int_equal(c.views, 2);
    assert_int_equal(c.structure_builds, 0);
    cvr_render_timings t;
    cvr_renderer_timings(s.r, &t);
    assert_true(t.structures_s == 0.0);
    assert_true(t.sort_s >= 0.0);
    mf_scene_close(&s);
}

/* ---- goldens: FNV-1a/64 of the 8-bit framebuffer, in tests/golden/depthless.txt ---- */

static const mf_gcase gcases[] = {
    {"box-additive", "box:5x4x3", 30, 20, 0, 0.5, 1.0, 0, 0.0},
    {"box-opacity", "box:5x4x3", 30, 20, 0, 0.5, 1.0, 1, 0.0},
    {"warped-additive", "warped:7x6x5", -50, 35, 0, 0.3, 0.8, 0, 0.0},
    {"warped-opacity-persp", "warped:7x6x5", -50, 35, 40, 0.7, 1.2, 1, 0.0},
    {"ogrid-opacity", "ogrid:5x13x4", 20, 40, 0, 0.6, 1.0, 1, 0.0},
    {"degenerate-additive", "degenerate:5x5x4", 65, 15, 30, 0.4, 1.0, 0, 0.0},
};

static void test_goldens(void **state)
{
    (void)state;
    mf_goldens("depthless", "depthless", gcases, sizeof gcases / sizeof gcases[0], CVR_METHOD_DEPTHLESS, 2, -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_each_face_once),
        cmocka_unit_test(test_selection_faces),
        cmocka_unit_test(test_blanked_like_unselected),
        cmocka_unit_test(test_pixel_colour),
        cmocka_unit_test(test_additive_order_free),
        cmocka_unit_test(test_threads_invariant),
        cmocka_unit_test(test_no_structures),
        cmocka_unit_test(test_goldens),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
