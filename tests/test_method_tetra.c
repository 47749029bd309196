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
#include "method_internal.h"
#include "support/testutil.h"

/* ---- helpers ---- */

static cvr_grid *one_cell(double c[8][3], double k)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_create(NULL, 2, 2, 2, &g), CVR_OK);
    double *xyz = cvr_grid_xyz(g), *s = cvr_grid_scalar(g);
    for (int n = 0; n < 8; n++) {
        for (int a = 0; a < 3; a++) xyz[3 * n + a] = c[n][a];
        s[n] = k < 0.0 ? c[n][0] + 2.0 * c[n][1] : k;
    }
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    return g;
}

static void unit_cube(double c[8][3])
{
    for (int n = 0; n < 8; n++) {
        c[n][0] = n & 1;
        c[n][1] = (n >> 1) & 1;
        c[n][2] = (n >> 2) & 1;
    }
}

static void affine(double c[8][3], const double m[3][3], const double t[3])
{
    for (int n = 0; n < 8; n++) {
        double p[3] = {c[n][0], c[n][1], c[n][2]};
        for (int a = 0; a < 3; a++) c[n][a] = m[a][0] * p[0] + m[a][1] * p[1] + m[a][2] * p[2] + t[a];
    }
}

static cvr_view_params view(double az, double el, double fov)
{
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = 97;
    vp.height = 83;
    vp.azimuth = az;
    vp.elevation = el;
    vp.fov = fov;
    return vp;
}

static cvr_grid *synth(const char *spec)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, spec, &g), CVR_OK);
    return g;
}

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
    cvr_grid *g = one_cell(c, -1.0);
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    cvr_camera cam;
    assert_int_equal(cvr_camera_fit(NULL, vp, lo, hi, &cam), CVR_OK);
    cvr_renderer *r = NULL;
    assert_int_equal(cvr_renderer_create(NULL, g, CVR_METHOD_TETRA, &r), CVR_OK);
    assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
    cvr__tetra_cell tc;
    assert_int_equal(cvr__renderer_tetra_cell(r, 0, &tc), CVR_OK);
    assert_true(tc.prepared);
    int seen[5] = {0};
    for (int o = 0; o < 5; o++) seen[tc.tet[o]]++;
    for (int t = 0; t < 5; t++) assert_int_equal(seen[t], 1);
    int T[5][4];
    cvr_hex_to_5tets(0, T);
    double diag = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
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
        unit_cube(c);
        if (shape) affine(c, m, t);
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
            cvr_grid *g = synth(specs[k]);
            cvr_view_params vp = view(views[v][0], views[v][1], 0);
            double lo[3], hi[3];
            cvr_grid_bounds(g, lo, hi);
            cvr_camera cam;
            assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &cam), CVR_OK);
            cvr_renderer *r = NULL;
            assert_int_equal(cvr_renderer_create(NULL, g, CVR_METHOD_TETRA, &r), CVR_OK);
            assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
            double vol = tet_volume(r, g, &cam);
            /* the 5-tetrahedra split conforms, and the boundary points of both grids lie on the
             * unit cube's faces: the tetrahedra fill the unit cube exactly */
            if (fabs(vol - 1.0) > 1e-5) fail_msg("%s view %zu: integral of thickness %.9g, volume 1", specs[k], v, vol);
            cvr_renderer_destroy(r);
            cvr_grid_destroy(g);
        }
}

/* ---- pixels of a constant cube ---- */

typedef struct scene {
    cvr_grid *g;
    cvr_camera cam;
    cvr_tf *tf;
    cvr_fb *fb;
    cvr_raster *ra;
    cvr_renderer *r;
} scene;

static void scene_open(scene *s, cvr_grid *g, const cvr_view_params *vp, cvr_fb_mode mode, int raster_threads, int threads)
{
    memset(s, 0, sizeof *s);
    s->g = g;
    double lo[3], hi[3], smin, smax;
    cvr_grid_bounds(g, lo, hi);
    assert_int_equal(cvr_camera_fit(NULL, vp, lo, hi, &s->cam), CVR_OK);
    assert_int_equal(cvr_tf_create_default(NULL, &s->tf), CVR_OK);
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(s->tf, smin, smax);
    assert_int_equal(cvr_fb_create(NULL, vp->width, vp->height, mode, &s->fb), CVR_OK);
    assert_int_equal(cvr_raster_create(NULL, s->fb, &s->ra), CVR_OK);
    assert_int_equal(cvr_raster_threads(s->ra, raster_threads), CVR_OK);
    assert_int_equal(cvr_renderer_create(NULL, g, CVR_METHOD_TETRA, &s->r), CVR_OK);
    assert_int_equal(cvr_renderer_set_threads(s->r, threads), CVR_OK);
    assert_int_equal(cvr_renderer_set_view(s->r, &s->cam, CVR_ORDER_BFSDFS), CVR_OK);
}

static uint64_t scene_draw(scene *s, const cvr_tf *tf, const cvr_render_opts *o, const uint8_t *sel)
{
    cvr_fb_clear(s->fb, 0, 0, 0, 1);
    assert_int_equal(cvr_renderer_draw(s->r, tf ? tf : s->tf, o, s->ra, sel), CVR_OK);
    int w, h;
    cvr_fb_size(s->fb, &w, &h);
    const uint8_t *p = cvr_fb_u8(s->fb);
    uint64_t hsh = 1469598103934665603ull; /* FNV-1a/64 */
    for (size_t i = 0; i < (size_t)w * (size_t)h * 4; i++) { hsh ^= p[i]; hsh *= 1099511628211ull; }
    return hsh;
}

static void scene_close(scene *s)
{
    cvr_renderer_destroy(s->r);
    cvr_raster_destroy(s->ra);
    cvr_fb_destroy(s->fb);
    cvr_tf_destroy(s->tf);
    cvr_grid_destroy(s->g);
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
        unit_cube(c);
        cvr_view_params vp = view(cases[k][0], cases[k][1], 0);
        vp.width = vp.height = 65;
        scene s;
        scene_open(&s, one_cell(c, 0.5), &vp, CVR_FB_BOTH, 1, 1);
        cvr_tf_point pts[2] = {{0, rgb[0], rgb[1], rgb[2], tau}, {1, rgb[0], rgb[1], rgb[2], tau}};
        cvr_tf *tf = NULL;
        assert_int_equal(cvr_tf_create(NULL, pts, 2, 0, &tf), CVR_OK);
        cvr_render_opts o = CVR_RENDER_OPTS_INIT;
        o.unit_distance = 1.0;
        scene_draw(&s, tf, &o, NULL);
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
        scene_close(&s);
    }
}

/* ---- structures ---- */

static void test_tf_change_no_rebuild(void **state)
{
    (void)state;
    cvr_view_params vp = view(30, 20, 0);
    scene s;
    scene_open(&s, synth("warped:7x6x5"), &vp, CVR_FB_U8, 1, 1);
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    uint64_t h1 = scene_draw(&s, NULL, &o, NULL);
    cvr_tf_point pts[3] = {{0, 1, 0, 0, 2}, {0.5, 0, 0, 1, 0}, {1, 0, 1, 0, 3}};
    cvr_tf *tf2 = NULL;
    assert_int_equal(cvr_tf_create(NULL, pts, 3, 1, &tf2), CVR_OK);
    double smin, smax;
    cvr_grid_scalar_range(s.g, &smin, &smax);
    cvr_tf_set_range(tf2, smin, smax);
    uint64_t h2 = scene_draw(&s, tf2, &o, NULL);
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
    assert_true(scene_draw(&s, NULL, &o, NULL) == h1);
    cvr_tf_destroy(tf2);
    scene_close(&s);
}

static void test_threads_invariant(void **state)
{
    (void)state;
    const char *specs[] = {"warped:18x18x18", "ogrid:9x40x9"};
    for (int k = 0; k < 2; k++)
        for (int persp = 0; persp < 2; persp++) {
            cvr_view_params vp = view(40, 30, persp ? 35 : 0);
            uint64_t ref = 0;
            for (int t = 1; t <= 4; t++) {
                scene s;
                scene_open(&s, synth(specs[k]), &vp, CVR_FB_U8, t == 4 ? 2 : 1, t);
                cvr_render_opts o = CVR_RENDER_OPTS_INIT;
                o.opacity = 0.6;
                uint64_t hsh = scene_draw(&s, NULL, &o, NULL);
                if (t == 1) ref = hsh;
                else assert_true(hsh == ref);
                scene_close(&s);
            }
        }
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
            scene s;
            scene_open(&s, synth(specs[k]), &vp, CVR_FB_U8, 1, 2);
            cvr_render_opts o = CVR_RENDER_OPTS_INIT;
            scene_draw(&s, NULL, &o, NULL);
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
            scene_close(&s);
        }
}

static void test_errors(void **state)
{
    (void)state;
    cvr_grid *g = synth("box:3x3x3");
    cvr_renderer *r = NULL;
    cvr__tetra_cell tc;
    assert_int_equal(cvr_renderer_create(NULL, g, CVR_METHOD_TETRA, &r), CVR_OK);
    assert_int_equal(cvr__renderer_tetra_cell(r, 0, &tc), CVR_ERR_STATE);
    cvr_degenerate_report rep;
    assert_int_equal(cvr_renderer_degenerate(r, &rep), CVR_ERR_UNSUPPORTED);
    cvr_view_params vp = view(30, 20, 0);
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    cvr_camera cam;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &cam), CVR_OK);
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
    const char *names[2][2] = {{"bluntfinxyz.bin", "bluntfinq.bin"}, {"postxyz.bin", "postq.bin"}};
    int any = 0;
    for (int k = 0; k < 2; k++) {
        const char *xyz = tu_data_path(0, names[k][0]), *q = tu_data_path(1, names[k][1]);
        if (!tu_file_exists(xyz) || !tu_file_exists(q)) continue;
        any = 1;
        cvr_plot3d_opts po = CVR_PLOT3D_OPTS_INIT;
        po.function = 100;
        cvr_grid *g = NULL;
        assert_int_equal(cvr_plot3d_load(NULL, xyz, q, &po, &g), CVR_OK);
        cvr_view_params vp = view(30, 20, k ? 30 : 0);
        vp.width = vp.height = 128;
        scene s;
        scene_open(&s, g, &vp, CVR_FB_U8, 0, 0);
        cvr_render_opts o = CVR_RENDER_OPTS_INIT;
        scene_draw(&s, NULL, &o, NULL);
        cvr_render_counters cn;
        cvr_renderer_counters(s.r, &cn);
        assert_true(cn.cells_drawn > cvr_grid_num_cells(g) / 2);
        const uint8_t *u = cvr_fb_u8(s.fb);
        uint64_t sum = 0;
        for (size_t i = 0; i < 128 * 128 * 4; i += 4) sum += u[i] + u[i + 1] + u[i + 2];
        assert_true(sum > 0);
        scene_close(&s);
    }
    if (!any) skip();
}

typedef struct gcase { const char *name, *spec; double az, el, fov, opacity, intensity; } gcase;
static const gcase gcases[] = {
    {"box-ortho", "box:5x4x3", 30, 20, 0, 1.0, 1.0},
    {"box-axis", "box:5x5x5", 0, 0, 0, 1.0, 1.0},
    {"warped-ortho", "warped:7x6x5", -50, 35, 0, 0.8, 1.5},
    {"ogrid-persp", "ogrid:5x13x4", 20, 40, 40, 1.0, 0.8},
    {"graded-ortho", "graded:6x6x5", 120, -25, 0, 1.0, 1.0},
    {"degenerate-persp", "degenerate:5x5x4", 65, 15, 30, 1.0, 1.0},
    {"degenerate-bad-ortho", "degenerate-bad:5x5x5", 30, 20, 0, 1.0, 1.0},
};

static void test_goldens(void **state)
{
    (void)state;
    const char *path = "tests/golden/tetra.txt";
    int regen = getenv("CVR_REGEN_GOLDEN") && *getenv("CVR_REGEN_GOLDEN") == '1';
    size_t len = 0;
    unsigned char *text = regen ? NULL : tu_read_file(path, &len);
    if (!regen && !text) fail_msg("%s missing (regenerate: CVR_REGEN_GOLDEN=1 from the project root)", path);
    if (text) text[len] = '\0';
    char out[4096];
    size_t o = (size_t)snprintf(out, sizeof out,
                                "# FNV-1a/64 of the 8-bit RGBA framebuffer (bottom row first), 61x47, tetra.\n"
                                "# Regenerate: CVR_REGEN_GOLDEN=1 build/tests/test_method_tetra (from the project root).\n");
    for (size_t i = 0; i < sizeof gcases / sizeof gcases[0]; i++) {
        const gcase *gc = &gcases[i];
        cvr_view_params vp = view(gc->az, gc->el, gc->fov);
        vp.width = 61;
        vp.height = 47;
        scene s;
        scene_open(&s, synth(gc->spec), &vp, CVR_FB_U8, 2, 2);
        cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
        ro.opacity = gc->opacity;
        ro.intensity = gc->intensity;
        uint64_t h = scene_draw(&s, NULL, &ro, NULL);
        o += (size_t)snprintf(out + o, sizeof out - o, "%s %016llx\n", gc->name, (unsigned long long)h);
        if (!regen) {
            char key[128];
            snprintf(key, sizeof key, "%s %016llx\n", gc->name, (unsigned long long)h);
            if (!strstr((const char *)text, key)) fail_msg("golden %s: got %016llx, not in %s", gc->name, (unsigned long long)h, path);
        }
        scene_close(&s);
    }
    if (regen) assert_int_equal(tu_write_file(path, out, o), 0);
    free(text);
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
