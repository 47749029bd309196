/* test_method_tetra.c — projected tetrahedra (Shirley & Tuchman; the paper's comparison) in the
 * renderer: the drawing order of each cell's 5 tetrahedra is back to front along every ray
 * (orthographic and perspective; rule T4); the integral of thickness over the projected
 * tetrahedra equals the volume (one cell, whole grids); cube face-on / edge-on / corner-on pixel
 * values; TF changes without rebuilding; thread invariance; goldens; degenerate and NASA grids. */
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
#include "cvr/tet_projection.h"
#include "methods/method_internal.h"
#include "support/method_fixture.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

/* ---- helpers ---- */

static double xy_scalar(const double p[3]) { return p[0] + 2.0 * p[1]; }

static cvr_view_params view(double az, double el, double fov) { return mf_view(97, 83, az, el, fov); }

/* Ray o + t d against the tetrahedron p[4] (its 4 face planes): 1 with [tin, tout] when hit. */
static int clip_tet(const double *p[4], const double o[3], const double d[3], double *tin, double *tout)
{
    double ctr[3] = {0, 0, 0};
    for (int n = 0; n < 4; n++)
        for (int a = 0; a < 3; a++) ctr[a] += p[n][a] / 4.0;
    double lo = -1e300, hi = 1e300;
    for (int f = 0; f < 4; f++) {
        const double *a = p[(f + 1) % 4], *b = p[(f + 2) % 4], *e = p[(f + 3) % 4];
        double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {e[0] - a[0], e[1] - a[1], e[2] - a[2]};
        double nrm[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
        double side = nrm[0] * (ctr[0] - a[0]) + nrm[1] * (ctr[1] - a[1]) + nrm[2] * (ctr[2] - a[2]);
        if (side > 0) for (int q = 0; q < 3; q++) nrm[q] = -nrm[q];
        double den = nrm[0] * d[0] + nrm[1] * d[1] + nrm[2] * d[2];
        double num = nrm[0] * (a[0] - o[0]) + nrm[1] * (a[1] - o[1]) + nrm[2] * (a[2] - o[2]);
        if (den == 0.0) { if (num < 0.0) return 0; continue; }
        double t = num / den;
        if (den > 0.0) { if (t < hi) hi = t; }
        else if (t > lo) lo = t;
    }
    *tin = lo;
    *tout = hi;
    return hi > lo;
}

/* Area of the projection of a tetrahedron: half the summed |areas| of its projected faces
 * (every point of a convex projection is covered by a front and a back face). */
static double proj_area(double w[4][3])
{
    double s = 0.0;
    for (int f = 0; f < 4; f++) {
        const double *a = w[(f + 1) % 4], *b = w[(f + 2) % 4], *c = w[(f + 3) % 4];
        s += fabs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])) * 0.5;
    }
    return 0.5 * s;
}

/* ∫ thickness over the projections of every cell's tetrahedra / scale² (orthographic): the
 * thickness is a tent with its peak at the thick vertex, so each contributes area·d/3. */
static double tet_volume(cvr_renderer *r, const cvr_grid *g, const cvr_camera *cam)
{
    int ni, nj, nk;
    cvr_grid_dims(g, &ni, &nj, &nk);
    const double *xyz = cvr_grid_xyz_const(g);
    double vol = 0.0;
    size_t c = 0;
    for (int k = 0; k < nk - 1; k++)
        for (int j = 0; j < nj - 1; j++)
            for (int i = 0; i < ni - 1; i++, c++) {
                cvr__tetra_cell tc;
                assert_int_equal(cvr__renderer_tetra_cell(r, c, &tc), CVR_OK);
                assert_true(tc.prepared);
                int T[5][4];
                cvr_hex_to_5tets((i + j + k) & 1, T);
                for (int o = 0; o < 5; o++) {
                    double w[4][3];
                    for (int v = 0; v < 4; v++) {
                        int n = T[tc.tet[o]][v];
                        size_t p = (size_t)(i + (n & 1)) + (size_t)ni * ((size_t)(j + ((n >> 1) & 1)) + (size_t)nj * (size_t)(k + (n >> 2)));
                        cvr_camera_project(cam, xyz + 3 * p, w[v]);
                    }
                    vol += proj_area(w) * tc.thickness[o] / 3.0;
                }
            }
    return vol / (cam->scale * cam->scale);
}

/* ---- T4: the drawing order is back to front along every ray ---- */

static void check_order(double c[8][3], const cvr_view_params *vp)
{
    cvr_grid *g = mf_one_cell(c, xy_scalar, 0.0);
    cvr_camera cam;
    double diag = mf_camera_fit(g, vp, &cam);
    cvr_renderer *r = mf_renderer(NULL, g, CVR_METHOD_TETRA, &cam);
    cvr__tetra_cell tc;
    assert_int_equal(cvr__renderer_tetra_cell(r, 0, &tc), CVR_OK);
    assert_true(tc.prepared);
    int seen[5] = {0};
    for (int o = 0; o < 5; o++) seen[tc.tet[o]]++;
    for (int t = 0; t < 5; t++) assert_int_equal(seen[t], 1);
    int T[5][4];
    cvr_hex_to_5tets(0, T);
    int overlaps = 0;
    for (int py = 0; py < vp->height; py += 3)
        for (int px = 0; px < vp->width; px += 3) {
            double o[3], d[3], tin[5], tout[5];
            int hit[5];
            cvr_camera_ray(&cam, px + 0.5, py + 0.5, o, d);
            for (int q = 0; q < 5; q++) {
                const double *p[4];
                for (int v = 0; v < 4; v++) p[v] = c[T[tc.tet[q]][v]];
                hit[q] = clip_tet(p, o, d, &tin[q], &tout[q]) && tout[q] - tin[q] > 1e-9 * diag;
            }
            for (int a = 0; a < 5; a++)
                for (int b = a + 1; b < 5; b++) {
                    if (!hit[a] || !hit[b]) continue;
                    overlaps++;
                    /* a is drawn first, so it must be farther along the ray */
                    if (tin[a] < tout[b] - 1e-9 * diag)
                        fail_msg("view (%g, %g, %g) pixel (%d, %d): tet %d drawn before tet %d but nearer", vp->azimuth,
                                 vp->elevation, vp->fov, px, py, tc.tet[a], tc.tet[b]);
                }
        }
    assert_true(overlaps > 0);
    cvr_renderer_destroy(r);
    cvr_grid_destroy(g);
}

static void test_tet_order(void **state)
{
    (void)state;
    const double m[3][3] = {{1.3, 0.4, -0.2}, {0.1, 0.8, 0.5}, {-0.3, 0.2, 1.6}};
    const double t[3] = {2.0, -1.0, 0.5};
    const double views[][3] = {{30, 20, 0}, {-140, 35, 0}, {75, -50, 0}, {200, 10, 0}, {-20, -70, 0},
                               {30, 20, 45}, {-140, 35, 70}, {10, 5, 30}, {135, -30, 50}};
    for (int shape = 0; shape < 2; shape++) {
        double c[8][3];
        mf_unit_cube(c);
        if (shape) mf_affine(c, m, t);
        for (size_t v = 0; v < sizeof views / sizeof views[0]; v++) {
            cvr_view_params vp = view(views[v][0], views[v][1], views[v][2]);
            check_order(c, &vp);
        }
    }
}

/* ---- volume ---- */

static void test_volume(void **state)
{
    (void)state;
    const char *specs[] = {"box:4x3x5", "warped:5x5x4"};
    const double views[][2] = {{30, 20}, {-110, 45}, {0.3, 0.2}};
    for (int k = 0; k < 2; k++)
        for (size_t v = 0; v < sizeof views / sizeof views[0]; v++) {
            cvr_grid *g = mf_synth(specs[k]);
            cvr_view_params vp = view(views[v][0], views[v][1], 0);
            cvr_camera cam;
            mf_camera_fit(g, &vp, &cam);
            cvr_renderer *r = mf_renderer(NULL, g, CVR_METHOD_TETRA, &cam);
            double vol = tet_volume(r, g, &cam);
            /* the 5-tetrahedra split conforms, and the boundary points of both grids lie on the
             * unit cube's faces: the tetrahedra fill the unit cube exactly */
            if (fabs(vol - 1.0) > 1e-5) fail_msg("%s view %zu: integral of thickness %.9g, volume 1", specs[k], v, vol);
            cvr_renderer_destroy(r);
            cvr_grid_destroy(g);
        }
}

/* ---- pixels of a constant cube ---- */

static void scene_open(mf_scene *s, cvr_grid *g, const cvr_view_params *vp, cvr_fb_mode mode, int raster_threads, int threads)
{
    mf_scene_open(s, g, vp, mode, CVR_METHOD_TETRA, raster_threads, threads, CVR_ORDER_BFSDFS);
}

/* The constant cube seen face-on, edge-on and corner-on: the layers of the tetrahedra along
 * the centre ray add up to the chord (1, √2, √3), so the pixel approaches rgb(1 − exp(−τ d));
 * each layer's alpha is Gouraud-interpolated from its vertices (exact only there), which at
 * τ d <= 0.35 costs at most (τ d)²/8 < 0.016 per layer; we allow 0.02. The thick vertices'
 * thicknesses along the centre ray must add up to the chord exactly where they sit on it. */
static void test_cube_pixels(void **state)
{
    (void)state;
    const double el_c = atan(1.0 / sqrt(2.0)) * 180.0 / acos(-1.0);
    const double cases[3][3] = {{0.0, 0.0, 1.0}, {45.0, 0.0, sqrt(2.0)}, {45.0, el_c, sqrt(3.0)}};
    const double tau = 0.2, rgb[3] = {0.8, 0.4, 0.2};
    for (int k = 0; k < 3; k++) {
        double c[8][3];
        mf_unit_cube(c);
        cvr_view_params vp = view(cases[k][0], cases[k][1], 0);
        vp.width = vp.height = 65;
        mf_scene s;
        scene_open(&s, mf_one_cell(c, NULL, 0.5), &vp, CVR_FB_BOTH, 1, 1);
        cvr_tf *tf = mf_tf_constant(rgb, tau);
        cvr_render_opts o = CVR_RENDER_OPTS_INIT;
        o.unit_distance = 1.0;
        mf_scene_draw(&s, tf, &o, NULL, NULL);
        double al = 1.0 - exp(-tau * cases[k][2]);
        const float *f = cvr_fb_f32(s.fb);
        size_t px = (32 * 65 + 32) * 4;
        for (int ch = 0; ch < 3; ch++)
            if (fabs(f[px + ch] - rgb[ch] * al) > 0.02 * rgb[ch])
                fail_msg("case %d channel %d: %.5f, expected %.5f", k, ch, f[px + ch], rgb[ch] * al);
        if (k == 2) {
            /* corner-on: corners 0 and 7 project to the centre; every tetrahedron holding the
             * diagonal 0-7 ... none does in the 5-split, but the thick vertices at the centre
             * (class 1, over corner 0 or 7) carry the chord pieces: they sum to √3 */
            cvr__tetra_cell tc;
            assert_int_equal(cvr__renderer_tetra_cell(s.r, 0, &tc), CVR_OK);
            double sum = 0.0;
            for (int q = 0; q < 5; q++)
                if (fabs(tc.thick_x[q] - 32.5) < 1e-3 && fabs(tc.thick_y[q] - 32.5) < 1e-3) sum += tc.thickness[q];
            if (fabs(sum - sqrt(3.0)) > 1e-5) fail_msg("corner-on: thick vertices at the centre sum to %.9g", sum);
            /* query_vertex: the cell's chord on corner 7's ray (the centre ray) and corner 1's (the
             * silhouette) */
            double th, val;
            int kind;
            assert_int_equal(cvr__renderer_query_vertex(s.r, 0, 7, &th, &val, &kind), CVR_OK);
            assert_int_equal(kind, CVR__VK_INTERIOR);
            assert_true(fabs(th - sqrt(3.0)) < 1e-5);
            assert_true(fabs(val - 0.5) < 1e-6);
            assert_int_equal(cvr__renderer_query_vertex(s.r, 0, 1, &th, &val, &kind), CVR_OK);
            assert_int_equal(kind, CVR__VK_HULL);
            assert_true(th < 1e-6);
        }
        cvr_tf_destroy(tf);
        mf_scene_close(&s);
    }
}

/* ---- structures ---- */

static void test_tf_change_no_rebuild(void **state)
{
    (void)state;
    cvr_view_params vp = view(30, 20, 0);
    mf_scene s;
    scene_open(&s, mf_synth("warped:7x6x5"), &vp, CVR_FB_U8, 1, 1);
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    uint64_t h1 = mf_scene_draw(&s, NULL, &o, NULL, NULL);
    cvr_tf *tf2 = mf_tf_three(s.g);
    uint64_t h2 = mf_scene_draw(&s, tf2, &o, NULL, NULL);
    assert_true(h1 != h2);
    cvr_render_counters c;
    cvr_renderer_counters(s.r, &c);
    assert_int_equal(c.structure_builds, 1);
    assert_int_equal(c.draws, 2);
    assert_int_equal(c.cells_drawn, cvr_grid_num_cells(s.g));
    /* 3 or 4 triangles per tetrahedron */
    assert_true(c.primitives >= 15 * c.cells_drawn && c.primitives <= 20 * c.cells_drawn);
    assert_int_equal(cvr_renderer_set_view(s.r, &s.cam, CVR_ORDER_BFSDFS), CVR_OK);
    cvr_renderer_counters(s.r, &c);
    assert_int_equal(c.structure_builds, 2);
    assert_true(mf_scene_draw(&s, NULL, &o, NULL, NULL) == h1);
    cvr_tf_destroy(tf2);
    mf_scene_close(&s);
}

static uint64_t threads_case(const char *spec, int persp, int t, void *ud)
{
    (void)ud;
    cvr_view_params vp = view(40, 30, persp ? 35 : 0);
    mf_scene s;
    scene_open(&s, mf_synth(spec), &vp, CVR_FB_U8, t == 4 ? 2 : 1, t);
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    o.opacity = 0.6;
    uint64_t hsh = mf_scene_draw(&s, NULL, &o, NULL, NULL);
    mf_scene_close(&s);
    return hsh;
}

static void test_threads_invariant(void **state)
{
    (void)state;
    const char *const specs[] = {"warped:18x18x18", "ogrid:9x40x9"};
    mf_threads_invariant(specs, 2, threads_case, NULL);
}

/* Degenerate cells (prisms, a tetrahedron, a flattened cell, a pyramid) give flat tetrahedra
 * (zero thickness, or a zero-area projection: class 0): no crash, everything drawn. */
static void test_degenerate_grids(void **state)
{
    (void)state;
    const char *specs[] = {"degenerate:6x5x4", "degenerate-bad:7x6x5"};
    for (int k = 0; k < 2; k++)
        for (int persp = 0; persp < 2; persp++) {
            cvr_view_params vp = view(65, 15, persp ? 30 : 0);
            mf_scene s;
            scene_open(&s, mf_synth(specs[k]), &vp, CVR_FB_U8, 1, 2);
            cvr_render_opts o = CVR_RENDER_OPTS_INIT;
            mf_scene_draw(&s, NULL, &o, NULL, NULL);
            cvr_render_counters c;
            cvr_renderer_counters(s.r, &c);
            assert_int_equal(c.cells_drawn, cvr_grid_num_cells(s.g));
            int zero = 0;
            for (size_t cell = 0; cell < cvr_grid_num_cells(s.g); cell++) {
                cvr__tetra_cell tc;
                assert_int_equal(cvr__renderer_tetra_cell(s.r, cell, &tc), CVR_OK);
                for (int q = 0; q < 5; q++) {
                    zero += tc.cls[q] == 0 || tc.thickness[q] < 1e-9;
                    assert_true(tc.thickness[q] >= 0.0 && isfinite(tc.thickness[q]));
                }
            }
            assert_true(zero > 0); /* the zero-volume tetrahedra of the degenerate cells */
            mf_scene_close(&s);
        }
}

static void test_errors(void **state)
{
    (void)state;
    cvr_grid *g = mf_synth("box:3x3x3");
    cvr_renderer *r = NULL;
    cvr__tetra_cell tc;
    assert_int_equal(cvr_renderer_create(NULL, g, CVR_METHOD_TETRA, &r), CVR_OK);
    assert_int_equal(cvr__renderer_tetra_cell(r, 0, &tc), CVR_ERR_STATE);
    cvr_degenerate_report rep;
    assert_int_equal(cvr_renderer_degenerate(r, &rep), CVR_ERR_UNSUPPORTED);
    cvr_view_params vp = view(30, 20, 0);
    cvr_camera cam;
    mf_camera_fit(g, &vp, &cam);
    assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
    assert_int_equal(cvr__renderer_tetra_cell(r, 8, &tc), CVR_ERR_ARG);
    assert_int_equal(cvr__renderer_tetra_cell(NULL, 0, &tc), CVR_ERR_ARG);
    cvr_renderer_destroy(r);
    assert_int_equal(cvr_renderer_create(NULL, g, CVR_METHOD_FACES_DEPTH, &r), CVR_OK);
    assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
    assert_int_equal(cvr__renderer_tetra_cell(r, 0, &tc), CVR_ERR_UNSUPPORTED);
    cvr_method_id id;
    assert_int_equal(cvr_method_from_name(NULL, "tetra", &id), CVR_OK);
    assert_int_equal(id, CVR_METHOD_TETRA);
    cvr_renderer_destroy(r);
    cvr_grid_destroy(g);
}

static void test_nasa(void **state)
{
    (void)state;
    int any = 0;
    for (int k = 0; k < 2; k++) {
        cvr_grid *g = mf_nasa_grid(k, NULL);
        if (!g) continue;
        any = 1;
        cvr_view_params vp = view(30, 20, k ? 30 : 0);
        vp.width = vp.height = 128;
        mf_scene s;
        scene_open(&s, g, &vp, CVR_FB_U8, 0, 0);
        cvr_render_opts o = CVR_RENDER_OPTS_INIT;
        mf_scene_draw(&s, NULL, &o, NULL, NULL);
        cvr_render_counters cn;
        cvr_renderer_counters(s.r, &cn);
        assert_true(cn.cells_drawn > cvr_grid_num_cells(g) / 2);
        assert_true(mf_fb_rgb_sum(s.fb) > 0);
        mf_scene_close(&s);
    }
    if (!any) skip();
}

static const mf_gcase gcases[] = {
    {"box-ortho", "box:5x4x3", 30, 20, 0, 1.0, 1.0, 0, 0.0},
    {"box-axis", "box:5x5x5", 0, 0, 0, 1.0, 1.0, 0, 0.0},
    {"warped-ortho", "warped:7x6x5", -50, 35, 0, 0.8, 1.5, 0, 0.0},
    {"ogrid-persp", "ogrid:5x13x4", 20, 40, 40, 1.0, 0.8, 0, 0.0},
    {"graded-ortho", "graded:6x6x5", 120, -25, 0, 1.0, 1.0, 0, 0.0},
    {"degenerate-persp", "degenerate:5x5x4", 65, 15, 30, 1.0, 1.0, 0, 0.0},
    {"degenerate-bad-ortho", "degenerate-bad:5x5x5", 30, 20, 0, 1.0, 1.0, 0, 0.0},
};

static void test_goldens(void **state)
{
    (void)state;
    mf_goldens("tetra", "tetra", gcases, sizeof gcases / sizeof gcases[0], CVR_METHOD_TETRA, 2, 2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tet_order),
        cmocka_unit_test(test_volume),
        cmocka_unit_test(test_cube_pixels),
        cmocka_unit_test(test_tf_change_no_rebuild),
        cmocka_unit_test(test_threads_invariant),
        cmocka_unit_test(test_degenerate_grids),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_nasa),
        cmocka_unit_test(test_goldens),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
