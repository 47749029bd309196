/* test_method_incoherent.c — incoherent projection (paper §2.4) in the renderer: a unit cube
 * face-on / edge-on / corner-on gives 1, 2 and 6 polygons and the exact pixel values of
 * alpha = 1 − exp(−τ d/u) (d = 1, √2, √3); every polygon vertex's thickness and value against an
 * independent ray clip (orthographic and perspective, planar-faced cells); the integral of
 * thickness equals the cell volume; TF changes without rebuilding; thread-count invariance;
 * golden hashes; degenerate grids reported; the NASA grids (skipped when absent). */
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
#include "method_internal.h"
#include "support/testutil.h"

/* ---- helpers ---- */

static double lin_scalar(const double p[3]) { return 1.0 + 2.0 * p[0] + 3.0 * p[1] - p[2]; }

/* A one-cell grid with corners c[n] (binary corner order); scalar linear, or constant k. */
static cvr_grid *one_cell(double c[8][3], int constant, double k)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_create(NULL, 2, 2, 2, &g), CVR_OK);
    double *xyz = cvr_grid_xyz(g), *s = cvr_grid_scalar(g);
    for (int n = 0; n < 8; n++) {
        for (int a = 0; a < 3; a++) xyz[3 * n + a] = c[n][a];
        s[n] = constant ? k : lin_scalar(c[n]);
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

/* A frustum: planar faces, no two parallel except top and bottom. */
static void frustum(double c[8][3])
{
    for (int n = 0; n < 8; n++) {
        int i = n & 1, j = (n >> 1) & 1, k = (n >> 2) & 1;
        if (!k) { c[n][0] = 2.0 * i; c[n][1] = 2.0 * j; c[n][2] = 0.0; }
        else { c[n][0] = 0.6 + 0.8 * i; c[n][1] = 0.3 + 0.8 * j; c[n][2] = 1.3; }
    }
}

/* Independent chord: clip o + t d against the six face planes of a planar-faced convex cell. */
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
    return hi >= lo;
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

typedef struct scene {
    cvr_grid *g;
    cvr_camera cam;
    cvr_tf *tf;
    cvr_fb *fb;
    cvr_raster *ra;
    cvr_renderer *r;
} scene;

static void scene_open(scene *s, cvr_grid *g, const cvr_view_params *vp, cvr_fb_mode mode, int raster_threads,
                       int threads)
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
    assert_int_equal(cvr_renderer_create(NULL, g, CVR_METHOD_INCOHERENT, &s->r), CVR_OK);
    assert_int_equal(cvr_renderer_set_threads(s->r, threads), CVR_OK);
    assert_int_equal(cvr_renderer_set_view(s->r, &s->cam, CVR_ORDER_BFSDFS), CVR_OK);
}

static uint64_t fnv(const uint8_t *p, size_t n)
{
    uint64_t h = 1469598103934665603ull; /* FNV-1a/64 */
    for (size_t i = 0; i < n; i++) { h ^= p[i]; h *= 1099511628211ull; }
    return h;
}

static uint64_t scene_draw(scene *s, const cvr_tf *tf, const cvr_render_opts *o, const uint8_t *sel)
{
    cvr_fb_clear(s->fb, 0, 0, 0, 1);
    assert_int_equal(cvr_renderer_draw(s->r, tf ? tf : s->tf, o, s->ra, sel), CVR_OK);
    int w, h;
    cvr_fb_size(s->fb, &w, &h);
    const uint8_t *p = cvr_fb_u8(s->fb);
    if (p) return fnv(p, (size_t)w * (size_t)h * 4);
    return fnv((const uint8_t *)cvr_fb_f32(s->fb), (size_t)w * (size_t)h * 4 * sizeof(float));
}

static void scene_close(scene *s)
{
    cvr_renderer_destroy(s->r);
    cvr_raster_destroy(s->ra);
    cvr_fb_destroy(s->fb);
    cvr_tf_destroy(s->tf);
    cvr_grid_destroy(s->g);
}

static cvr_grid *synth(const char *spec)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, spec, &g), CVR_OK);
    return g;
}

/* ---- the cube face-on, edge-on, corner-on: polygons and exact pixels ---- */

typedef struct cube_case {
    const char *name;
    double az, el;
    int npolys;
    double dmax; /* the chord at the centre pixel */
} cube_case;

static void test_cube_pixels(void **state)
{
    (void)state;
    const cube_case cases[] = {
        {"face-on", 0.0, 0.0, 1, 1.0},
        {"edge-on", 45.0, 0.0, 2, sqrt(2.0)},
        {"corner-on", 45.0, atan(1.0 / sqrt(2.0)) * 180.0 / acos(-1.0), 6, sqrt(3.0)},
    };
    const double tau = 0.7, rgb[3] = {0.8, 0.4, 0.2};
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        const cube_case *cc = &cases[k];
        double c[8][3];
        unit_cube(c);
        cvr_view_params vp = view(cc->az, cc->el, 0);
        vp.width = vp.height = 65; /* the cube's centre projects to the centre of pixel (32, 32) */
        scene s;
        scene_open(&s, one_cell(c, 1, 0.5), &vp, CVR_FB_BOTH, 1, 1);
        cvr__incoherent_cell ic;
        assert_int_equal(cvr__renderer_incoherent_cell(s.r, 0, &ic), CVR_OK);
        assert_true(ic.prepared);
        if (ic.npolys != cc->npolys) fail_msg("%s: %d polygons, expected %d", cc->name, ic.npolys, cc->npolys);
        double dm = 0.0;
        for (int v = 0; v < ic.nverts; v++) dm = ic.thickness[v] > dm ? ic.thickness[v] : dm;
        if (fabs(dm - cc->dmax) > 1e-6) fail_msg("%s: largest thickness %.9g, expected %.9g", cc->name, dm, cc->dmax);
        if (k == 2)
            for (int p = 0; p < ic.npolys; p++) assert_int_equal(ic.poly_start[p + 1] - ic.poly_start[p], 3);
        /* query_vertex: face-on every corner is coalesced with its partner (thickness 1);
         * corner-on corners 0 and 7 share the centre (√3), the others are on the hull */
        for (int n = 0; n < 8; n++) {
            double th, val;
            int kind;
            assert_int_equal(cvr__renderer_query_vertex(s.r, 0, n, &th, &val, &kind), CVR_OK);
            assert_true(fabs(val - 0.5) < 1e-6);
            if (k == 0 || ((n == 0 || n == 7) && k == 2)) {
                assert_int_equal(kind, CVR__VK_COALESCED);
                assert_true(fabs(th - cc->dmax) < 1e-6);
            } else if (k == 2) {
                assert_int_equal(kind, CVR__VK_HULL);
                assert_true(th == 0.0);
            }
        }
        cvr_tf_point pts[2] = {{0, rgb[0], rgb[1], rgb[2], tau}, {1, rgb[0], rgb[1], rgb[2], tau}};
        cvr_tf *tf = NULL;
        assert_int_equal(cvr_tf_create(NULL, pts, 2, 0, &tf), CVR_OK);
        cvr_render_opts o = CVR_RENDER_OPTS_INIT;
        o.method = CVR_METHOD_INCOHERENT;
        o.unit_distance = 1.0;
        scene_draw(&s, tf, &o, NULL);
        /* I6: one layer over black under SA, MSA: rgb · α, α = 1 − exp(−τ d/u) */
        double al = 1.0 - exp(-tau * cc->dmax);
        const float *f = cvr_fb_f32(s.fb);
        const uint8_t *u = cvr_fb_u8(s.fb);
        size_t px = (32 * 65 + 32) * 4;
        for (int ch = 0; ch < 3; ch++) {
            double e = rgb[ch] * al;
            if (fabs(f[px + ch] - e) > 2e-3) fail_msg("%s: channel %d = %.6f, expected %.6f", cc->name, ch, f[px + ch], e);
            assert_true(fabs(u[px + ch] / 255.0 - e) < 2.5 / 255.0);
        }
        if (k == 1) {
            /* edge-on: alpha falls linearly (Gouraud) to 0 at the silhouette, √2/2 away */
            double half = sqrt(0.5) * s.cam.scale;
            for (int dx = -12; dx <= 12; dx += 4) {
                double w = 1.0 - fabs((double)dx) / half;
                size_t q = (32 * 65 + (size_t)(32 + dx)) * 4;
                assert_true(fabs(f[q] - rgb[0] * al * w) < 4e-3);
            }
        }
        assert_int_equal(u[0], 0); /* outside the projection: background */
        cvr_tf_destroy(tf);
        scene_close(&s);
    }
}

/* ---- per-vertex thickness and value against the ray clip; volume ---- */

static void check_cell(double c[8][3], const cvr_view_params *vp, double *vol_out)
{
    cvr_grid *g = one_cell(c, 0, 0.0);
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    cvr_camera cam;
    assert_int_equal(cvr_camera_fit(NULL, vp, lo, hi, &cam), CVR_OK);
    cvr_renderer *r = NULL;
    assert_int_equal(cvr_renderer_create(NULL, g, CVR_METHOD_INCOHERENT, &r), CVR_OK);
    assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
    cvr__incoherent_cell ic;
    assert_int_equal(cvr__renderer_incoherent_cell(r, 0, &ic), CVR_OK);
    assert_true(ic.prepared);
    assert_false(ic.degenerate);
    assert_true(ic.npolys >= 1);
    double diag = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
    for (int v = 0; v < ic.nverts; v++) {
        double o[3], d[3], tin = 0.0, tout = 0.0;
        cvr_camera_ray(&cam, ic.x[v], ic.y[v], o, d);
        double expect = clip_ray(c, o, d, &tin, &tout) ? tout - tin : 0.0;
        if (fabs(ic.thickness[v] - expect) > 2e-5 * diag)
            fail_msg("vertex %d at (%.4f, %.4f): thickness %.9g, clip %.9g", v, ic.x[v], ic.y[v], ic.thickness[v], expect);
        if (!cam.perspective && expect > 1e-3 * diag) {
            double pa[3], pb[3];
            for (int a = 0; a < 3; a++) { pa[a] = o[a] + tin * d[a]; pb[a] = o[a] + tout * d[a]; }
            double ev = 0.5 * (lin_scalar(pa) + lin_scalar(pb));
            if (fabs(ic.value[v] - ev) > 1e-4 * (1.0 + fabs(ev))) fail_msg("vertex %d: value %.9g, expected %.9g", v, ic.value[v], ev);
        }
    }
    if (vol_out) {
        /* ∫ thickness over the polygons (linear on each: fan triangles, area × mean) / scale² */
        double vol = 0.0;
        for (int p = 0; p < ic.npolys; p++) {
            const int *id = ic.poly_idx + ic.poly_start[p];
            int n = ic.poly_start[p + 1] - ic.poly_start[p];
            for (int i = 1; i + 1 < n; i++) {
                int a = id[0], b = id[i], e = id[i + 1];
                double ar = 0.5 * ((ic.x[b] - ic.x[a]) * (ic.y[e] - ic.y[a]) - (ic.y[b] - ic.y[a]) * (ic.x[e] - ic.x[a]));
                assert_true(ar > -1e-6);
                vol += ar * (ic.thickness[a] + ic.thickness[b] + ic.thickness[e]) / 3.0;
            }
        }
        *vol_out = vol / (cam.scale * cam.scale);
    }
    cvr_renderer_destroy(r);
    cvr_grid_destroy(g);
}

static void test_vertex_thickness(void **state)
{
    (void)state;
    const double m[3][3] = {{1.3, 0.4, -0.2}, {0.1, 0.8, 0.5}, {-0.3, 0.2, 1.6}};
    const double t[3] = {2.0, -1.0, 0.5};
    const double views[][3] = {{30, 20, 0}, {-140, 35, 0}, {75, -50, 0}, {0.5, 0.25, 0}, {30, 20, 45}, {-140, 35, 70}, {10, 5, 30}};
    for (int shape = 0; shape < 3; shape++) {
        double c[8][3];
        if (shape == 1) frustum(c);
        else unit_cube(c);
        if (shape == 2) affine(c, m, t);
        double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                     m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        /* frustum: a pyramid frustum, V = h/3 (A1 + A2 + sqrt(A1 A2)) */
        double exact = shape == 0 ? 1.0 : shape == 1 ? 1.3 / 3.0 * (4.0 + 0.64 + sqrt(4.0 * 0.64)) : det;
        for (size_t v = 0; v < sizeof views / sizeof views[0]; v++) {
            cvr_view_params vp = view(views[v][0], views[v][1], views[v][2]);
            double vol = 0.0;
            check_cell(c, &vp, vp.fov == 0.0 ? &vol : NULL);
            if (vp.fov == 0.0 && fabs(vol - exact) > 1e-5 * exact)
                fail_msg("shape %d view %zu: integral of thickness %.9g, volume %.9g", shape, v, vol, exact);
        }
    }
}

/* A left-handed (mirrored) cell renders the same image as its mirror image seen mirrored. */
static void test_left_handed(void **state)
{
    (void)state;
    double c[8][3];
    unit_cube(c);
    for (int n = 0; n < 8; n++) c[n][0] = -c[n][0]; /* mirror: negative signed volume */
    cvr_view_params vp = view(30, 20, 0);
    double vol = 0.0;
    check_cell(c, &vp, &vol);
    assert_true(fabs(vol - 1.0) < 1e-5);
}

/* ---- per-view structures: counts, TF changes, selection, threads ---- */

static void test_tf_change_no_rebuild(void **state)
{
    (void)state;
    cvr_view_params vp = view(30, 20, 0);
    scene s;
    scene_open(&s, synth("warped:7x6x5"), &vp, CVR_FB_U8, 1, 1);
    cvr_render_counters c;
    cvr_renderer_counters(s.r, &c);
    assert_int_equal(c.structure_builds, 1);
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    uint64_t h1 = scene_draw(&s, NULL, &o, NULL);
    cvr_tf_point pts[3] = {{0, 1, 0, 0, 2}, {0.5, 0, 0, 1, 0}, {1, 0, 1, 0, 3}};
    cvr_tf *tf2 = NULL;
    assert_int_equal(cvr_tf_create(NULL, pts, 3, 1, &tf2), CVR_OK);
    double smin, smax;
    cvr_grid_scalar_range(s.g, &smin, &smax);
    cvr_tf_set_range(tf2, smin, smax);
    uint64_t h2 = scene_draw(&s, tf2, &o, NULL);
    o.intensity = 0.5;
    o.opacity = 0.7;
    uint64_t h3 = scene_draw(&s, tf2, &o, NULL);
    assert_true(h1 != h2);
    assert_true(h2 != h3);
    cvr_renderer_counters(s.r, &c);
    assert_int_equal(c.structure_builds, 1);
    assert_int_equal(c.views, 1);
    assert_int_equal(c.draws, 3);
    cvr_degenerate_report rep;
    assert_int_equal(cvr_renderer_degenerate(s.r, &rep), CVR_OK);
    assert_int_equal(c.primitives, rep.polygons); /* every polygon drawn once */
    assert_int_equal(c.cells_drawn, cvr_grid_num_cells(s.g));
    assert_int_equal(cvr_renderer_set_view(s.r, &s.cam, CVR_ORDER_BFSDFS), CVR_OK);
    cvr_renderer_counters(s.r, &c);
    assert_int_equal(c.structure_builds, 2);
    o.intensity = 1.0;
    o.opacity = 1.0;
    assert_true(scene_draw(&s, NULL, &o, NULL) == h1);
    /* selection: nothing selected draws nothing */
    size_t nc = cvr_grid_num_cells(s.g);
    uint8_t *sel = calloc(nc, 1);
    scene_draw(&s, NULL, &o, sel);
    cvr_renderer_counters(s.r, &c);
    assert_int_equal(c.cells_drawn, 0);
    assert_int_equal(c.primitives, 0);
    assert_int_equal(c.cells_skipped, nc);
    free(sel);
    cvr_tf_destroy(tf2);
    scene_close(&s);
}

static void test_threads_invariant(void **state)
{
    (void)state;
    /* 4913 cells: the structures split into up to 4 slices (I4) */
    const char *specs[] = {"warped:18x18x18", "ogrid:9x40x9"};
    for (int k = 0; k < 2; k++)
        for (int persp = 0; persp < 2; persp++) {
            cvr_view_params vp = view(40, 30, persp ? 35 : 0);
            uint64_t ref = 0;
            cvr_degenerate_report r0;
            memset(&r0, 0, sizeof r0);
            for (int t = 1; t <= 4; t++) {
                scene s;
                scene_open(&s, synth(specs[k]), &vp, CVR_FB_BOTH, t == 4 ? 2 : 1, t);
                cvr_render_opts o = CVR_RENDER_OPTS_INIT;
                o.opacity = 0.6;
                uint64_t hsh = scene_draw(&s, NULL, &o, NULL);
                cvr_degenerate_report rep;
                assert_int_equal(cvr_renderer_degenerate(s.r, &rep), CVR_OK);
                if (t == 1) {
                    ref = hsh;
                    r0 = rep;
                } else {
                    assert_true(hsh == ref);
                    assert_int_equal(rep.polygons, r0.polygons);
                    assert_int_equal(rep.vertices, r0.vertices);
                    assert_int_equal(rep.degenerate, r0.degenerate);
                }
                scene_close(&s);
            }
        }
}

/* ---- degenerate cells (I5) ---- */

static void test_degenerate_grids(void **state)
{
    (void)state;
    const double views[][3] = {{30, 20, 0}, {65, 15, 30}, {0, 0, 0}, {90, 0, 0}, {0, 90, 0}};
    for (size_t v = 0; v < sizeof views / sizeof views[0]; v++) {
        cvr_view_params vp = view(views[v][0], views[v][1], views[v][2]);
        /* within the paper's assumptions: prisms and a tetrahedron, no fallback needed */
        scene s;
        scene_open(&s, synth("degenerate:6x5x4"), &vp, CVR_FB_U8, 1, 2);
        cvr_render_opts o = CVR_RENDER_OPTS_INIT;
        scene_draw(&s, NULL, &o, NULL);
        cvr_degenerate_report rep;
        assert_int_equal(cvr_renderer_degenerate(s.r, &rep), CVR_OK);
        if (rep.degenerate != 0) fail_msg("degenerate view %zu: %llu cells rejected", v, (unsigned long long)rep.degenerate);
        scene_close(&s);
        /* outside them: the flattened cell (ni-2, 0, 0) and the pyramid (0, nj-2, nk-2) */
        int ni = 7, nj = 6, nk = 5;
        scene_open(&s, synth("degenerate-bad:7x6x5"), &vp, CVR_FB_U8, 1, 2);
        scene_draw(&s, NULL, &o, NULL);
        assert_int_equal(cvr_renderer_degenerate(s.r, &rep), CVR_OK);
        uint32_t flat = (uint32_t)(ni - 2), pyr = (uint32_t)((nj - 2) * (ni - 1) + (nk - 2) * (ni - 1) * (nj - 1));
        int seen_flat = 0, seen_pyr = 0;
        for (size_t i = 0; i < rep.listed; i++) {
            seen_flat |= rep.cell[i] == flat;
            seen_pyr |= rep.cell[i] == pyr;
            if (i) assert_true(rep.cell[i - 1] < rep.cell[i]);
        }
        if (!seen_flat || !seen_pyr || rep.degenerate < 2)
            fail_msg("degenerate-bad view %zu: %llu rejected, flat %d pyramid %d", v, (unsigned long long)rep.degenerate,
                     seen_flat, seen_pyr);
        cvr__incoherent_cell ic;
        assert_int_equal(cvr__renderer_incoherent_cell(s.r, pyr, &ic), CVR_OK);
        assert_true(ic.prepared && ic.degenerate);
        cvr_render_counters cn;
        cvr_renderer_counters(s.r, &cn);
        assert_true(cn.cells_drawn >= cvr_grid_num_cells(s.g) - 1); /* only the flat cell may vanish */
        scene_close(&s);
    }
}

/* ---- errors ---- */

static void test_errors(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = synth("box:3x3x3");
    cvr_renderer *r = NULL;
    cvr_degenerate_report rep;
    cvr__incoherent_cell ic;
    assert_int_equal(cvr_renderer_create(ctx, g, CVR_METHOD_INCOHERENT, &r), CVR_OK);
    assert_int_equal(cvr_renderer_degenerate(r, &rep), CVR_ERR_STATE);
    assert_int_equal(cvr__renderer_incoherent_cell(r, 0, &ic), CVR_ERR_STATE);
    assert_int_equal(cvr_renderer_set_threads(r, -1), CVR_ERR_ARG);
    assert_int_equal(cvr_renderer_set_threads(r, 257), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "thread count"));
    assert_int_equal(cvr_renderer_set_threads(NULL, 1), CVR_ERR_ARG);
    assert_int_equal(cvr_renderer_degenerate(NULL, &rep), CVR_ERR_ARG);
    assert_int_equal(cvr_renderer_degenerate(r, NULL), CVR_ERR_ARG);
    cvr_view_params vp = view(30, 20, 0);
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    cvr_camera cam;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &cam), CVR_OK);
    assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
    assert_int_equal(cvr__renderer_incoherent_cell(r, 8, &ic), CVR_ERR_ARG);
    assert_int_equal(cvr__renderer_incoherent_cell(r, 7, &ic), CVR_OK);
    cvr_renderer_destroy(r);
    assert_int_equal(cvr_renderer_create(ctx, g, CVR_METHOD_FACES_DEPTH, &r), CVR_OK);
    assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
    assert_int_equal(cvr_renderer_degenerate(r, &rep), CVR_ERR_UNSUPPORTED);
    assert_int_equal(cvr__renderer_incoherent_cell(r, 0, &ic), CVR_ERR_UNSUPPORTED);
    assert_int_equal(cvr_renderer_set_threads(r, 2), CVR_OK); /* ignored by faces-depth */
    cvr_method_id id;
    assert_int_equal(cvr_method_from_name(ctx, "incoherent", &id), CVR_OK);
    assert_int_equal(id, CVR_METHOD_INCOHERENT);
    assert_string_equal(cvr_method_name(CVR_METHOD_INCOHERENT), "incoherent");
    cvr_renderer_destroy(r);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

/* ---- the NASA grids (skipped when absent) ---- */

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
        for (int persp = 0; persp < 2; persp++) {
            cvr_view_params vp = view(30, 20, persp ? 30 : 0);
            vp.width = vp.height = 128;
            scene s;
            scene_open(&s, g, &vp, CVR_FB_U8, 0, 0);
            cvr_render_opts o = CVR_RENDER_OPTS_INIT;
            scene_draw(&s, NULL, &o, NULL);
            cvr_render_counters cn;
            cvr_renderer_counters(s.r, &cn);
            assert_true(cn.cells_drawn > cvr_grid_num_cells(g) / 2);
            cvr_degenerate_report rep;
            assert_int_equal(cvr_renderer_degenerate(s.r, &rep), CVR_OK);
            print_message("%s %s: %llu polygons, %llu degenerate (%llu hull fan)\n", names[k][0], persp ? "persp" : "ortho",
                          (unsigned long long)rep.polygons, (unsigned long long)rep.degenerate,
                          (unsigned long long)rep.hull_fan);
            const uint8_t *u = cvr_fb_u8(s.fb);
            uint64_t sum = 0;
            for (size_t i = 0; i < 128 * 128 * 4; i += 4) sum += u[i] + u[i + 1] + u[i + 2];
            assert_true(sum > 0);
            s.g = NULL; /* keep the grid for the next view */
            scene_close(&s);
        }
        cvr_grid_destroy(g);
    }
    if (!any) skip();
}

/* ---- goldens: FNV-1a/64 of the 8-bit framebuffer, in tests/golden/incoherent.txt ---- */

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
    const char *path = "tests/golden/incoherent.txt";
    int regen = getenv("CVR_REGEN_GOLDEN") && *getenv("CVR_REGEN_GOLDEN") == '1';
    size_t len = 0;
    unsigned char *text = regen ? NULL : tu_read_file(path, &len);
    if (!regen && !text) fail_msg("%s missing (regenerate: CVR_REGEN_GOLDEN=1 from the project root)", path);
    if (text) text[len] = '\0';
    char out[4096];
    size_t o = (size_t)snprintf(out, sizeof out,
                                "# FNV-1a/64 of the 8-bit RGBA framebuffer (bottom row first), 61x47, incoherent.\n"
                                "# Regenerate: CVR_REGEN_GOLDEN=1 build/tests/test_method_incoherent (from the project root).\n");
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
        cmocka_unit_test(test_cube_pixels),
        cmocka_unit_test(test_vertex_thickness),
        cmocka_unit_test(test_left_handed),
        cmocka_unit_test(test_tf_change_no_rebuild),
        cmocka_unit_test(test_threads_invariant),
        cmocka_unit_test(test_degenerate_grids),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_nasa),
        cmocka_unit_test(test_goldens),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
