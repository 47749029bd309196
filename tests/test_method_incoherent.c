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
#include "methods/method_internal.h"
#include "support/method_fixture.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

/* ---- helpers ---- */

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

static cvr_view_params view(double az, double el, double fov) { return mf_view(97, 83, az, el, fov); }

static void scene_open(mf_scene *s, cvr_grid *g, const cvr_view_params *vp, cvr_fb_mode mode, int raster_threads,
                       int threads)
{
    mf_scene_open(s, g, vp, mode, CVR_METHOD_INCOHERENT, raster_threads, threads, CVR_ORDER_BFSDFS);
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
        mf_unit_cube(c);
        cvr_view_params vp = view(cc->az, cc->el, 0);
        vp.width = vp.height = 65; /* the cube's centre projects to the centre of pixel (32, 32) */
        mf_scene s;
        scene_open(&s, mf_one_cell(c, NULL, 0.5), &vp, CVR_FB_BOTH, 1, 1);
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
        cvr_tf *tf = mf_tf_constant(rgb, tau);
        cvr_render_opts o = CVR_RENDER_OPTS_INIT;
        o.method = CVR_METHOD_INCOHERENT;
        o.unit_distance = 1.0;
        mf_scene_draw(&s, tf, &o, NULL, NULL);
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
        mf_scene_close(&s);
    }
}

/* ---- per-vertex thickness and value against the ray clip; volume ---- */

static void check_cell(double c[8][3], const cvr_view_params *vp, double *vol_out)
{
    cvr_grid *g = mf_one_cell(c, mf_lin_scalar, 0.0);
    cvr_camera cam;
    double diag = mf_camera_fit(g, vp, &cam);
    cvr_renderer *r = mf_renderer(NULL, g, CVR_METHOD_INCOHERENT, &cam);
    cvr__incoherent_cell ic;
    assert_int_equal(cvr__renderer_incoherent_cell(r, 0, &ic), CVR_OK);
    assert_true(ic.prepared);
    assert_false(ic.degenerate);
    assert_true(ic.npolys >= 1);
    for (int v = 0; v < ic.nverts; v++) {
        double o[3], d[3], tin = 0.0, tout = 0.0;
        cvr_camera_ray(&cam, ic.x[v], ic.y[v], o, d);
        double expect = clip_ray(c, o, d, &tin, &tout) ? tout - tin : 0.0;
        if (fabs(ic.thickness[v] - expect) > 2e-5 * diag)
            fail_msg("vertex %d at (%.4f, %.4f): thickness %.9g, clip %.9g", v, ic.x[v], ic.y[v], ic.thickness[v], expect);
        if (!cam.perspective && expect > 1e-3 * diag) {
            double pa[3], pb[3];
            for (int a = 0; a < 3; a++) { pa[a] = o[a] + tin * d[a]; pb[a] = o[a] + tout * d[a]; }
            double ev = 0.5 * (mf_lin_scalar(pa) + mf_lin_scalar(pb));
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
        if (shape == 1) mf_frustum(c);
        else mf_unit_cube(c);
        if (shape == 2) mf_affine(c, m, t);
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
    mf_unit_cube(c);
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
    mf_scene s;
    scene_open(&s, mf_synth("warped:7x6x5"), &vp, CVR_FB_U8, 1, 1);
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
    cvr_degenerate_report rep;
    assert_int_equal(cvr_renderer_degenerate(s.r, &rep), CVR_OK);
    assert_int_equal(c.primitives, rep.polygons); /* every polygon drawn once */
    assert_int_equal(c.cells_drawn, cvr_grid_num_cells(s.g));
    assert_int_equal(cvr_renderer_set_view(s.r, &s.cam, CVR_ORDER_BFSDFS), CVR_OK);
    cvr_renderer_counters(s.r, &c);
    assert_int_equal(c.structure_builds, 2);
    o.intensity = 1.0;
    o.opacity = 1.0;
    assert_true(mf_scene_draw(&s, NULL, &o, NULL, NULL) == h1);
    /* selection: nothing selected draws nothing */
    size_t nc = cvr_grid_num_cells(s.g);
    uint8_t *sel = calloc(nc, 1);
    mf_scene_draw(&s, NULL, &o, sel, NULL);
    cvr_renderer_counters(s.r, &c);
    assert_int_equal(c.cells_drawn, 0);
    assert_int_equal(c.primitives, 0);
    assert_int_equal(c.cells_skipped, nc);
    free(sel);
    cvr_tf_destroy(tf2);
    mf_scene_close(&s);
}

/* The degenerate report at 1 thread (t == 1), which every other count must repeat. */
static uint64_t threads_case(const char *spec, int persp, int t, void *ud)
{
    cvr_degenerate_report *r0 = ud;
    cvr_view_params vp = view(40, 30, persp ? 35 : 0);
    mf_scene s;
    scene_open(&s, mf_synth(spec), &vp, CVR_FB_BOTH, t == 4 ? 2 : 1, t);
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    o.opacity = 0.6;
    uint64_t hsh = mf_scene_draw(&s, NULL, &o, NULL, NULL);
    cvr_degenerate_report rep;
    assert_int_equal(cvr_renderer_degenerate(s.r, &rep), CVR_OK);
    if (t == 1) {
        *r0 = rep;
    } else {
        assert_int_equal(rep.polygons, r0->polygons);
        assert_int_equal(rep.vertices, r0->vertices);
        assert_int_equal(rep.degenerate, r0->degenerate);
    }
    mf_scene_close(&s);
    return hsh;
}

static void test_threads_invariant(void **state)
{
    (void)state;
    /* 4913 cells: the structures split into up to 4 slices (I4) */
    const char *const specs[] = {"warped:18x18x18", "ogrid:9x40x9"};
    cvr_degenerate_report r0;
    memset(&r0, 0, sizeof r0);
    mf_threads_invariant(specs, 2, threads_case, &r0);
}

/* ---- degenerate cells (I5) ---- */

static void test_degenerate_grids(void **state)
{
    (void)state;
    const double views[][3] = {{30, 20, 0}, {65, 15, 30}, {0, 0, 0}, {90, 0, 0}, {0, 90, 0}};
    for (size_t v = 0; v < sizeof views / sizeof views[0]; v++) {
        cvr_view_params vp = view(views[v][0], views[v][1], views[v][2]);
        /* within the paper's assumptions: prisms and a tetrahedron, no fallback needed */
        mf_scene s;
        scene_open(&s, mf_synth("degenerate:6x5x4"), &vp, CVR_FB_U8, 1, 2);
        cvr_render_opts o = CVR_RENDER_OPTS_INIT;
        mf_scene_draw(&s, NULL, &o, NULL, NULL);
        cvr_degenerate_report rep;
        assert_int_equal(cvr_renderer_degenerate(s.r, &rep), CVR_OK);
        if (rep.degenerate != 0) fail_msg("degenerate view %zu: %llu cells rejected", v, (unsigned long long)rep.degenerate);
        mf_scene_close(&s);
        /* outside them: the flattened cell (ni-2, 0, 0) and the pyramid (0, nj-2, nk-2) */
        int ni = 7, nj = 6, nk = 5;
        scene_open(&s, mf_synth("degenerate-bad:7x6x5"), &vp, CVR_FB_U8, 1, 2);
        mf_scene_draw(&s, NULL, &o, NULL, NULL);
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
        mf_scene_close(&s);
    }
}

/* ---- errors ---- */

static void test_errors(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = mf_synth("box:3x3x3");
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
    cvr_camera cam;
    mf_camera_fit(g, &vp, &cam);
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
    int any = 0;
    for (int k = 0; k < 2; k++) {
        const char *name;
        cvr_grid *g = mf_nasa_grid(k, &name);
        if (!g) continue;
        any = 1;
        for (int persp = 0; persp < 2; persp++) {
            cvr_view_params vp = view(30, 20, persp ? 30 : 0);
            vp.width = vp.height = 128;
            mf_scene s;
            scene_open(&s, g, &vp, CVR_FB_U8, 0, 0);
            cvr_render_opts o = CVR_RENDER_OPTS_INIT;
            mf_scene_draw(&s, NULL, &o, NULL, NULL);
            cvr_render_counters cn;
            cvr_renderer_counters(s.r, &cn);
            assert_true(cn.cells_drawn > cvr_grid_num_cells(g) / 2);
            cvr_degenerate_report rep;
            assert_int_equal(cvr_renderer_degenerate(s.r, &rep), CVR_OK);
            print_message("%s %s: %llu polygons, %llu degenerate (%llu hull fan)\n", name, persp ? "persp" : "ortho",
                          (unsigned long long)rep.polygons, (unsigned long long)rep.degenerate,
                          (unsigned long long)rep.hull_fan);
            assert_true(mf_fb_rgb_sum(s.fb) > 0);
            s.g = NULL; /* keep the grid for the next view */
            mf_scene_close(&s);
        }
        cvr_grid_destroy(g);
    }
    if (!any) skip();
}

/* ---- goldens: FNV-1a/64 of the 8-bit framebuffer, in tests/golden/incoherent.txt ---- */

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
    mf_goldens("incoherent", "incoherent", gcases, sizeof gcases / sizeof gcases[0], CVR_METHOD_INCOHERENT, 2, 2);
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
