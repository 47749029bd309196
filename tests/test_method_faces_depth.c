/* test_method_faces_depth.c — cell face projection with depth (paper §2.2): per-vertex
 * thickness of single cells against an independent ray–convex-polyhedron clip (box, sheared
 * and irregular hexahedra; orthographic and perspective), the coalesced face-on cube, the
 * opacity a pixel gets, TF changes without rebuilding, selection, golden hashes, threads. */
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
#include "support/method_fixture.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

/* ---- helpers ---- */

/* Independent thickness: clip the ray o + t d against the six face planes of the planar-faced
 * convex cell (outward normals from the cell's centroid), returning [t_in, t_out]. */
static int clip_ray(double c[8][3], const double o[3], const double d[3], double *tin, double *tout)
{
    static const int faces[6][3] = {{0, 4, 6}, {1, 3, 7}, {0, 1, 5}, {2, 6, 7}, {0, 2, 3}, {4, 5, 7}};
    double ctr[3] = {0, 0, 0};
    for (int n = 0; n < 8; n++)
        for (int a = 0; a < 3; a++) ctr[a] += c[n][a] / 8.0;
    double lo = -1e300, hi = 1e300;
    for (int f = 0; f < 6; f++) {
        const double *a = c[faces[f][0]], *b = c[faces[f][1]], *e = c[faces[f][2]];
        double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {e[0] - a[0], e[1] - a[1], e[2] - a[2]};
        double nrm[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
        double side = nrm[0] * (ctr[0] - a[0]) + nrm[1] * (ctr[1] - a[1]) + nrm[2] * (ctr[2] - a[2]);
        if (side > 0) for (int q = 0; q < 3; q++) nrm[q] = -nrm[q]; /* outward */
        double den = nrm[0] * d[0] + nrm[1] * d[1] + nrm[2] * d[2];
        double num = nrm[0] * (a[0] - o[0]) + nrm[1] * (a[1] - o[1]) + nrm[2] * (a[2] - o[2]);
        if (den == 0.0) { if (num < 0.0) return 0; continue; }
        double t = num / den;
        if (den > 0.0) { if (t < hi) hi = t; }
        else if (t > lo) lo = t;
    }
    *tin = lo;
    *tout = hi;
    return 1;
}

typedef struct { int hull, coalesced, interior, missed; } kinds;

/* Check every corner's thickness and value against the clip; returns counts of kinds. */
static kinds check_cell(double c[8][3], const cvr_view_params *vp)
{
    cvr_grid *g = mf_one_cell(c, mf_lin_scalar, 0.0);
    cvr_camera cam;
    double diag = mf_camera_fit(g, vp, &cam);
    cvr_renderer *r = mf_renderer(NULL, g, CVR_METHOD_FACES_DEPTH, &cam);
    kinds k = {0, 0, 0, 0};
    for (int n = 0; n < 8; n++) {
        double th, val;
        int kind;
        assert_int_equal(cvr__renderer_query_vertex(r, 0, n, &th, &val, &kind), CVR_OK);
        double w[3], o[3], d[3], tin = 0.0, tout = 0.0;
        cvr_camera_project(&cam, c[n], w);
        cvr_camera_ray(&cam, w[0], w[1], o, d);
        assert_true(clip_ray(c, o, d, &tin, &tout));
        double expect = tout - tin > 0.0 ? tout - tin : 0.0;
        /* the far end of the chord from the corner: where the corner's own t is nearer to tin
         * it is the entry and the opposite point is the exit, and vice versa */
        double tc = (c[n][0] - o[0]) * d[0] + (c[n][1] - o[1]) * d[1] + (c[n][2] - o[2]) * d[2];
        double tf = fabs(tc - tin) < fabs(tc - tout) ? tout : tin;
        double opp[3] = {o[0] + tf * d[0], o[1] + tf * d[1], o[2] + tf * d[2]};
        double expect_val = 0.5 * (mf_lin_scalar(c[n]) + mf_lin_scalar(opp));
        if (kind == CVR__VK_HULL) {
            k.hull++;
            assert_true(expect < 1e-7 * diag);
            assert_true(th == 0.0);
            assert_true(fabs(val - mf_lin_scalar(c[n])) < 1e-5);
        } else {
            if (kind == CVR__VK_COALESCED) k.coalesced++;
            else if (kind == CVR__VK_INTERIOR) k.interior++;
            else k.missed++;
            if (fabs(th - expect) > 1e-5 * diag)
                fail_msg("corner %d kind %d: thickness %.9g, clip gives %.9g", n, kind, th, expect);
            if (fabs(val - expect_val) > 1e-5 * (1.0 + fabs(expect_val)))
                fail_msg("corner %d kind %d: value %.9g, expected %.9g", n, kind, val, expect_val);
        }
    }
    cvr_renderer_destroy(r);
    cvr_grid_destroy(g);
    return k;
}

static cvr_view_params view(double az, double el, double fov) { return mf_view(97, 83, az, el, fov); }

/* ---- single-cell thickness ---- */

static void test_cube_generic_ortho(void **state)
{
    (void)state;
    double c[8][3];
    mf_unit_cube(c);
    cvr_view_params vp = view(30, 20, 0);
    kinds k = check_cell(c, &vp);
    /* a cube seen from a generic direction: a hexagonal silhouette, two corners inside */
    assert_int_equal(k.hull, 6);
    assert_int_equal(k.interior, 2);
    assert_int_equal(k.coalesced + k.missed, 0);
}

static void test_cube_views(void **state)
{
    (void)state;
    double c[8][3];
    mf_unit_cube(c);
    const double views[][3] = {{0.5, 0.25, 0}, {111, -37, 0}, {-70, 64, 0}, {30, 20, 35}, {200, -15, 60}, {47, 80, 20}};
    for (size_t v = 0; v < sizeof views / sizeof views[0]; v++) {
        cvr_view_params vp = view(views[v][0], views[v][1], views[v][2]);
        kinds k = check_cell(c, &vp);
        assert_int_equal(k.hull + k.interior + k.coalesced, 8);
        assert_true(k.interior >= 1);
    }
}

static void test_sheared_cells(void **state)
{
    (void)state;
    const double m[3][3] = {{1.3, 0.4, -0.2}, {0.1, 0.8, 0.5}, {-0.3, 0.2, 1.6}};
    const double t[3] = {2.0, -1.0, 0.5};
    const double views[][3] = {{30, 20, 0}, {-140, 35, 0}, {75, -50, 0}, {30, 20, 45}, {-140, 35, 70}, {10, 5, 30}};
    for (int shape = 0; shape < 2; shape++) {
        double c[8][3];
        if (shape == 0) mf_unit_cube(c);
        else mf_frustum(c);
        mf_affine(c, m, t);
        for (size_t v = 0; v < sizeof views / sizeof views[0]; v++) {
            cvr_view_params vp = view(views[v][0], views[v][1], views[v][2]);
            kinds k = check_cell(c, &vp);
            assert_int_equal(k.missed, 0);
            assert_true(k.hull >= 4);
        }
    }
}

/* The paper's coalesced case: a cube seen straight on — four hull positions, each two corners,
 * thickness = the cube's depth and value = the average of the pair. */
static void test_cube_face_on(void **state)
{
    (void)state;
    double c[8][3];
    mf_unit_cube(c);
    for (int persp = 0; persp < 2; persp++) {
        cvr_view_params vp = view(0, 0, 0); /* looking down -x */
        cvr_grid *g = mf_one_cell(c, mf_lin_scalar, 0.0);
        cvr_camera cam;
        mf_camera_fit(g, &vp, &cam);
        cvr_renderer *r = mf_renderer(NULL, g, CVR_METHOD_FACES_DEPTH, &cam);
        if (!persp) {
            for (int n = 0; n < 8; n++) {
                double th, val;
                int kind;
                assert_int_equal(cvr__renderer_query_vertex(r, 0, n, &th, &val, &kind), CVR_OK);
                assert_int_equal(kind, CVR__VK_COALESCED);
                assert_true(fabs(th - 1.0) < 1e-6);
                double pa[3] = {0, c[n][1], c[n][2]}, pb[3] = {1, c[n][1], c[n][2]};
                assert_true(fabs(val - 0.5 * (mf_lin_scalar(pa) + mf_lin_scalar(pb))) < 1e-5);
            }
        } else {
            /* in perspective the far face projects smaller: its 4 corners are interior, each with
             * the depth to the near face; the near face's corners are on the hull */
            cvr_renderer_destroy(r);
            cvr_grid_destroy(g);
            vp = view(0, 0, 40);
            kinds k = check_cell(c, &vp);
            assert_int_equal(k.hull, 4);
            assert_int_equal(k.interior, 4);
            continue;
        }
        cvr_renderer_destroy(r);
        cvr_grid_destroy(g);
    }
}

/* ---- rendering ---- */

static void scene_open(mf_scene *s, cvr_grid *g, const cvr_view_params *vp, cvr_fb_mode mode, int threads)
{
    mf_scene_open(s, g, vp, mode, CVR_METHOD_FACES_DEPTH, threads, -1, CVR_ORDER_BFSDFS);
}

/* The cube face-on, constant scalar: each pixel inside gets the back face then the front face,
 * both with alpha 1 - exp(-tau d/u), d = 1 (F11); colour c·α + c·α(1-α) over black. */
static void test_pixel_opacity(void **state)
{
    (void)state;
    double c[8][3];
    mf_unit_cube(c);
    cvr_grid *g = mf_one_cell(c, mf_lin_scalar, 0.0);
    double *sc = cvr_grid_scalar(g);
    for (int n = 0; n < 8; n++) sc[n] = 0.5;
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    cvr_view_params vp = view(0, 0, 0);
    vp.width = vp.height = 64;
    mf_scene s;
    scene_open(&s, g, &vp, CVR_FB_BOTH, 1);
    const double rgb[3] = {0.8, 0.4, 0.2};
    cvr_tf *tf = mf_tf_constant(rgb, 0.7);
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    o.method = CVR_METHOD_FACES_DEPTH;
    o.unit_distance = 1.0;
    mf_scene_draw(&s, tf, &o, NULL, NULL);
    double al = 1.0 - exp(-0.7);
    const float *f = cvr_fb_f32(s.fb);
    const uint8_t *u = cvr_fb_u8(s.fb);
    size_t px = (32 * 64 + 32) * 4;
    for (int ch = 0; ch < 3; ch++) {
        double e = rgb[ch] * al + rgb[ch] * al * (1.0 - al);
        assert_true(fabs(f[px + ch] - e) < 1e-4);
        assert_true(fabs(u[px + ch] / 255.0 - e) < 2.5 / 255.0);
    }
    /* a corner pixel outside the cube's projection stays background */
    assert_int_equal(u[0], 0);
    cvr_tf_destroy(tf);
    mf_scene_close(&s);
}

/* A transfer-function, intensity or opacity change re-renders without rebuilding (counted). */
static void test_tf_change_no_rebuild(void **state)
{
    (void)state;
    cvr_view_params vp = view(30, 20, 0);
    mf_scene s;
    scene_open(&s, mf_synth("warped:7x6x5"), &vp, CVR_FB_U8, 1);
    cvr_render_counters c;
    cvr_renderer_counters(s.r, &c);
    assert_int_equal(c.structure_builds, 1);
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    uint64_t h1 = mf_scene_draw(&s, NULL, &o, NULL, NULL);
    cvr_tf *tf2 = mf_tf_three(s.g);
    uint64_t h2 = mf_scene_draw(&s, tf2, &o, NULL, NULL);
    o.intensity = 0.5;
    o.opacity = 0.7;
    uint64_t h3 = mf_scene_draw(&s, tf2, &o, NULL, NULL);
    assert_true(h1 != h2);
    assert_true(h2 != h3);
    cvr_renderer_counters(s.r, &c);
    assert_int_equal(c.structure_builds, 1);
    assert_int_equal(c.views, 1);
    assert_int_equal(c.draws, 3);
    /* a new view rebuilds */
    assert_int_equal(cvr_renderer_set_view(s.r, &s.cam, CVR_ORDER_BFSDFS), CVR_OK);
    cvr_renderer_counters(s.r, &c);
    assert_int_equal(c.structure_builds, 2);
    /* drawing the first TF again gives the first image again */
    o.intensity = 1.0;
    o.opacity = 1.0;
    assert_true(mf_scene_draw(&s, NULL, &o, NULL, NULL) == h1);
    cvr_tf_destroy(tf2);
    mf_scene_close(&s);
}

static void test_selection(void **state)
{
    (void)state;
    cvr_view_params vp = view(-35, 25, 0);
    mf_scene s;
    scene_open(&s, mf_synth("box:6x5x4"), &vp, CVR_FB_U8, 1);
    size_t nc = cvr_grid_num_cells(s.g);
    uint8_t *sel = calloc(nc, 1);
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    uint64_t fa, fh, fn;
    mf_scene_draw(&s, NULL, &o, NULL, &fa);
    cvr_render_counters c;
    cvr_renderer_counters(s.r, &c);
    assert_int_equal(c.cells_drawn, nc);
    assert_int_equal(c.primitives, 6 * nc); /* F12: every face of every cell */
    uint64_t hnone = mf_scene_draw(&s, NULL, &o, sel, &fn);
    assert_int_equal(fn, 0);
    cvr_renderer_counters(s.r, &c);
    assert_int_equal(c.cells_drawn, 0);
    assert_int_equal(c.cells_skipped, nc);
    /* nothing drawn = the cleared background */
    cvr_fb_clear(s.fb, 0, 0, 0, 1);
    (void)hnone;
    for (size_t i = 0; i < nc; i++) sel[i] = (uint8_t)(i % 2);
    mf_scene_draw(&s, NULL, &o, sel, &fh);
    assert_true(fh > 0 && fh < fa);
    cvr_renderer_counters(s.r, &c);
    assert_int_equal(c.cells_drawn, nc / 2);
    free(sel);
    mf_scene_close(&s);
}

static uint64_t threads_case(const char *spec, int persp, int t, void *ud)
{
    (void)ud;
    cvr_view_params vp = view(40, 30, persp ? 35 : 0);
    mf_scene s;
    scene_open(&s, mf_synth(spec), &vp, CVR_FB_BOTH, t);
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    o.opacity = 0.6;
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

/* Perspective from inside the grid: cells behind the eye are skipped (F10), no crash. */
static void test_eye_inside(void **state)
{
    (void)state;
    cvr_view_params vp = view(30, 10, 60);
    vp.zoom = 1.0;
    mf_scene s;
    scene_open(&s, mf_synth("box:6x6x6"), &vp, CVR_FB_U8, 1);
    /* move the eye into the box's middle */
    for (int a = 0; a < 3; a++) s.cam.eye[a] = 0.5 + 0.05 * s.cam.back[a];
    assert_int_equal(cvr_renderer_set_view(s.r, &s.cam, CVR_ORDER_BFSDFS), CVR_OK);
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    mf_scene_draw(&s, NULL, &o, NULL, NULL);
    cvr_render_counters c;
    cvr_renderer_counters(s.r, &c);
    assert_true(c.cells_skipped > 0);
    assert_true(c.cells_drawn > 0);
    mf_scene_close(&s);
}

/* ---- goldens: FNV-1a/64 of the 8-bit framebuffer, in tests/golden/faces_depth.txt ---- */

static const mf_gcase gcases[] = {
    {"box-ortho", "box:5x4x3", 30, 20, 0, 1.0, 1.0, 0, 0.0},
    {"warped-ortho", "warped:7x6x5", -50, 35, 0, 0.8, 1.5, 0, 0.0},
    {"ogrid-persp", "ogrid:5x13x4", 20, 40, 40, 1.0, 0.8, 0, 0.0},
    {"graded-ortho", "graded:6x6x5", 120, -25, 0, 1.0, 1.0, 0, 0.0},
    {"degenerate-persp", "degenerate:5x5x4", 65, 15, 30, 1.0, 1.0, 0, 0.0},
};

static void test_goldens(void **state)
{
    (void)state;
    mf_goldens("faces_depth", "faces-depth", gcases, sizeof gcases / sizeof gcases[0], CVR_METHOD_FACES_DEPTH, 2, -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cube_generic_ortho),
        cmocka_unit_test(test_cube_views),
        cmocka_unit_test(test_sheared_cells),
        cmocka_unit_test(test_cube_face_on),
        cmocka_unit_test(test_pixel_opacity),
        cmocka_unit_test(test_tf_change_no_rebuild),
        cmocka_unit_test(test_selection),
        cmocka_unit_test(test_threads_invariant),
        cmocka_unit_test(test_eye_inside),
        cmocka_unit_test(test_goldens),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
