/* test_method_splat.c — silhouette splatting (paper §2.3): the unit cube corner-on (centroid
 * chord √3, six thin hull vertices) and face-on (four coalesced hull vertices, chord 1), the
 * centroid chord of sheared and irregular cells against an independent ray–polyhedron clip
 * (orthographic and perspective), the integral of thickness over the fan against the volume
 * (reported), the overlap variant, TF changes without rebuilding, goldens, threads, errors, CLI. */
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
static void clip_ray(double c[8][3], const double o[3], const double d[3], double *tin, double *tout)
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
        if (den == 0.0) continue;
        double t = num / den;
        if (den > 0.0) { if (t < hi) hi = t; }
        else if (t > lo) lo = t;
    }
    *tin = lo;
    *tout = hi;
}

static cvr_view_params view(double az, double el, double fov) { return mf_view(97, 83, az, el, fov); }

/* One cell's splat data under view vp (camera returned in cam). */
static void cell_splat(double c[8][3], const cvr_view_params *vp, cvr_camera *cam, cvr__splat_cell *sc)
{
    cvr_grid *g = mf_one_cell(c, mf_lin_scalar, 0.0);
    mf_camera_fit(g, vp, cam);
    cvr_renderer *r = mf_renderer(NULL, g, CVR_METHOD_SPLAT, cam);
    assert_int_equal(cvr__renderer_splat_cell(r, 0, sc), CVR_OK);
    assert_int_equal(sc->prepared, 1);
    cvr_renderer_destroy(r);
    cvr_grid_destroy(g);
}

/* query_vertex kinds of the 8 corners of a one-cell grid under vp. */
static void corner_kinds(double c[8][3], const cvr_view_params *vp, int kinds[8], double th[8])
{
    cvr_grid *g = mf_one_cell(c, mf_lin_scalar, 0.0);
    cvr_camera cam;
    mf_camera_fit(g, vp, &cam);
    cvr_renderer *r = mf_renderer(NULL, g, CVR_METHOD_SPLAT, NULL);
    assert_int_equal(cvr__renderer_query_vertex(r, 0, 0, NULL, NULL, NULL), CVR_ERR_STATE);
    assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
    for (int n = 0; n < 8; n++) {
        double v;
        assert_int_equal(cvr__renderer_query_vertex(r, 0, n, &th[n], &v, &kinds[n]), CVR_OK);
        if (kinds[n] != CVR__VK_COALESCED) assert_true(fabs(v - mf_lin_scalar(c[n])) < 1e-5);
    }
    cvr_renderer_destroy(r);
    cvr_grid_destroy(g);
}

/* ∫ thickness over the fan, thickness linear over each triangle, in pixel² · world units;
 * divided by scale² it is world volume (orthographic). Also the fan's area (pixels²). */
static double fan_integral(const cvr__splat_cell *sc, double *area)
{
    double sum = 0.0, ar = 0.0;
    for (int i = 0; i < sc->nhull; i++) {
        int j = (i + 1) % sc->nhull;
        const double *a = sc->cwin, *b = sc->win[i], *e = sc->win[j];
        double t = 0.5 * ((b[0] - a[0]) * (e[1] - a[1]) - (b[1] - a[1]) * (e[0] - a[0]));
        ar += t;
        sum += t * (sc->cthickness + sc->thickness[i] + sc->thickness[j]) / 3.0;
    }
    *area = ar;
    return sum;
}

/* Centroid chord and value against the clip; hull vertices thin unless coalesced. */
static double check_cell(double c[8][3], const cvr_view_params *vp)
{
    cvr_camera cam;
    cvr__splat_cell sc;
    cell_splat(c, vp, &cam, &sc);
    double C[3] = {0, 0, 0};
    for (int n = 0; n < 8; n++)
        for (int a = 0; a < 3; a++) C[a] += c[n][a] / 8.0;
    double w[3], o[3], d[3], tin, tout;
    cvr_camera_project(&cam, C, w);
    for (int a = 0; a < 3; a++) assert_true(fabs(w[a] - sc.cwin[a]) < 1e-9 * (1.0 + fabs(w[a])));
    cvr_camera_ray(&cam, w[0], w[1], o, d);
    clip_ray(c, o, d, &tin, &tout);
    double diag = 0.0;
    for (int a = 0; a < 3; a++) diag += (c[7][a] - c[0][a]) * (c[7][a] - c[0][a]);
    diag = sqrt(diag);
    if (fabs(sc.cthickness - (tout - tin)) > 1e-5 * diag)
        fail_msg("centroid thickness %.9g, clip gives %.9g", sc.cthickness, tout - tin);
    double pin[3], pout[3];
    for (int a = 0; a < 3; a++) { pin[a] = o[a] + tin * d[a]; pout[a] = o[a] + tout * d[a]; }
    double ev = 0.5 * (mf_lin_scalar(pin) + mf_lin_scalar(pout));
    if (fabs(sc.cvalue - ev) > 1e-5 * (1.0 + fabs(ev))) fail_msg("centroid value %.9g, expected %.9g", sc.cvalue, ev);
    assert_true(sc.nhull >= 3 && sc.nhull <= 8);
    double area;
    double vol = fan_integral(&sc, &area);
    assert_true(area > 0.0); /* S9: counter-clockwise */
    for (int i = 0; i < sc.nhull; i++) {
        if (!sc.coalesced[i]) {
            assert_true(sc.thickness[i] == 0.0);
            assert_true(fabs(sc.value[i] - mf_lin_scalar(c[sc.corner[i]])) < 1e-5);
        }
    }
    return cam.perspective ? -1.0 : vol / (cam.scale * cam.scale);
}

/* ---- geometry ---- */

/* Corner-on: looking along the cube's diagonal, the silhouette is a regular hexagon of the six
 * corners other than 0 and 7 (all thickness 0) and the chord through the centre runs corner 0
 * to corner 7: √3. The fan integral is then exactly the volume (hexagon area √3 · √3 / 3). */
static void test_cube_corner_on(void **state)
{
    (void)state;
    double c[8][3];
    mf_unit_cube(c);
    cvr_view_params vp = view(45.0, atan(1.0 / sqrt(2.0)) * 180.0 / 3.14159265358979323846, 0.0);
    cvr_camera cam;
    cvr__splat_cell sc;
    cell_splat(c, &vp, &cam, &sc);
    assert_int_equal(sc.nhull, 6);
    int seen = 0;
    for (int i = 0; i < 6; i++) {
        assert_int_equal(sc.coalesced[i], 0);
        assert_true(sc.thickness[i] == 0.0);
        assert_true(sc.corner[i] != 0 && sc.corner[i] != 7);
        seen |= 1 << sc.corner[i];
    }
    assert_int_equal(seen, 0x7e);
    if (fabs(sc.cthickness - sqrt(3.0)) > 1e-6) fail_msg("corner-on chord %.9g, expected sqrt(3)", sc.cthickness);
    double ctr[3] = {0.5, 0.5, 0.5};
    assert_true(fabs(sc.cvalue - mf_lin_scalar(ctr)) < 1e-5); /* (S0 + S7)/2 for a linear scalar */
    double area, vol = fan_integral(&sc, &area) / (cam.scale * cam.scale);
    print_message("splat corner-on cube: chord %.9f (sqrt 3 = %.9f), fan integral %.9f (volume 1)\n", sc.cthickness,
                  sqrt(3.0), vol);
    assert_true(fabs(vol - 1.0) < 1e-5);
    assert_true(fabs(check_cell(c, &vp) - vol) < 1e-12);
    int kinds[8];
    double th[8];
    corner_kinds(c, &vp, kinds, th);
    for (int n = 0; n < 8; n++) {
        assert_int_equal(kinds[n], (n == 0 || n == 7) ? CVR__VK_UNUSED : CVR__VK_HULL);
        assert_true(th[n] == 0.0);
    }
}

/* Face-on: the hull is the square of the four coalesced pairs (thickness 1, the pair's average
 * value) and the chord through the centre crosses the cube: thickness 1. */
static void test_cube_face_on(void **state)
{
    (void)state;
    double c[8][3];
    mf_unit_cube(c);
    cvr_view_params vp = view(0, 0, 0); /* looking down -x */
    cvr_camera cam;
    cvr__splat_cell sc;
    cell_splat(c, &vp, &cam, &sc);
    assert_int_equal(sc.nhull, 4);
    for (int i = 0; i < 4; i++) {
        assert_int_equal(sc.coalesced[i], 1);
        assert_true(fabs(sc.thickness[i] - 1.0) < 1e-6);
        int n = sc.corner[i];
        double pa[3] = {0, c[n][1], c[n][2]}, pb[3] = {1, c[n][1], c[n][2]};
        assert_true(fabs(sc.value[i] - 0.5 * (mf_lin_scalar(pa) + mf_lin_scalar(pb))) < 1e-5);
    }
    assert_true(fabs(sc.cthickness - 1.0) < 1e-6);
    double ctr[3] = {0.5, 0.5, 0.5};
    assert_true(fabs(sc.cvalue - mf_lin_scalar(ctr)) < 1e-5);
    double area, vol = fan_integral(&sc, &area) / (cam.scale * cam.scale);
    assert_true(fabs(vol - 1.0) < 1e-5);
    int kinds[8];
    double th[8];
    corner_kinds(c, &vp, kinds, th);
    for (int n = 0; n < 8; n++) {
        assert_int_equal(kinds[n], CVR__VK_COALESCED);
        assert_true(fabs(th[n] - 1.0) < 1e-6);
    }
}

/* Generic views of the cube, a sheared cube and a sheared frustum, orthographic and
 * perspective: the chord against the clip; the fan integral against the volume is reported
 * (splats are not exact: the thickness is not linear across a triangle of the fan). */
static void test_cells_views(void **state)
{
    (void)state;
    const double m[3][3] = {{1.3, 0.4, -0.2}, {0.1, 0.8, 0.5}, {-0.3, 0.2, 1.6}};
    const double t[3] = {2.0, -1.0, 0.5};
    const double views[][3] = {{30, 20, 0}, {-140, 35, 0}, {75, -50, 0}, {30, 20, 45}, {-140, 35, 70}, {10, 5, 30}};
    double worst = 0.0;
    for (int shape = 0; shape < 3; shape++) {
        double c[8][3];
        if (shape == 1) mf_frustum(c);
        else mf_unit_cube(c);
        if (shape) mf_affine(c, m, t);
        double vol = 0.0;
        {
            cvr_grid *g = mf_one_cell(c, mf_lin_scalar, 0.0);
            vol = fabs(cvr_grid_cell_volume(g, 0));
            cvr_grid_destroy(g);
        }
        for (size_t v = 0; v < sizeof views / sizeof views[0]; v++) {
            cvr_view_params vp = view(views[v][0], views[v][1], views[v][2]);
            double iv = check_cell(c, &vp);
            if (iv >= 0.0) {
                double rel = iv / vol - 1.0;
                print_message("splat shape %d view (%g, %g): fan integral / volume = %.4f\n", shape, views[v][0],
                              views[v][1], iv / vol);
                if (fabs(rel) > fabs(worst)) worst = rel;
                assert_true(iv > 0.3 * vol && iv < 2.0 * vol); /* sane, not exact */
            }
        }
    }
    print_message("splat: worst fan-integral relative error vs volume (orthographic) %.4f\n", worst);
}

/* ---- rendering ---- */

static void scene_open(mf_scene *s, cvr_grid *g, const cvr_view_params *vp, cvr_fb_mode mode, int threads)
{
    mf_scene_open(s, g, vp, mode, CVR_METHOD_SPLAT, threads, -1, CVR_ORDER_BFSDFS);
}

/* mf_scene_draw, and the number of lit pixels (any of R, G, B non-zero) in *lit. */
static uint64_t scene_draw(mf_scene *s, const cvr_tf *tf, const cvr_render_opts *o, const uint8_t *sel, uint64_t *frags,
                           size_t *lit)
{
    uint64_t hsh = mf_scene_draw(s, tf, o, sel, frags);
    int w, h;
    cvr_fb_size(s->fb, &w, &h);
    const uint8_t *p = cvr_fb_u8(s->fb);
    size_t nl = 0;
    for (size_t i = 0; i < (size_t)w * (size_t)h; i++)
        if (p && (p[4 * i] | p[4 * i + 1] | p[4 * i + 2])) nl++;
    if (lit) *lit = nl;
    return hsh;
}

/* Face-on cube, constant scalar: one layer (S9), alpha 1 - exp(-tau·1/u) everywhere inside. */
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
    o.method = CVR_METHOD_SPLAT;
    o.unit_distance = 1.0;
    scene_draw(&s, tf, &o, NULL, NULL, NULL);
    double al = 1.0 - exp(-0.7);
    const float *f = cvr_fb_f32(s.fb);
    const size_t pxs[3] = {(32 * 64 + 32) * 4, (20 * 64 + 40) * 4, (40 * 64 + 25) * 4};
    for (int k = 0; k < 3; k++)
        for (int ch = 0; ch < 3; ch++) assert_true(fabs(f[pxs[k] + (size_t)ch] - rgb[ch] * al) < 1e-4);
    assert_int_equal(cvr_fb_u8(s.fb)[0], 0);
    cvr_render_counters cn;
    cvr_renderer_counters(s.r, &cn);
    assert_int_equal(cn.primitives, 4); /* the square's fan */
    cvr_tf_destroy(tf);
    mf_scene_close(&s);
}

/* S8: the overlap pushes the hull out: more pixels covered, more fragments; F = 0 is the
 * default; counted primitives are the same. */
static void test_overlap_grows(void **state)
{
    (void)state;
    const char *specs[] = {"warped:7x6x5", "box:4x4x4"};
    for (int k = 0; k < 2; k++) {
        cvr_view_params vp = view(30, 20, k ? 35 : 0);
        mf_scene s;
        scene_open(&s, mf_synth(specs[k]), &vp, CVR_FB_U8, 1);
        cvr_render_opts o = CVR_RENDER_OPTS_INIT;
        uint64_t f0, f1, f2;
        size_t l0, l1, l2;
        uint64_t h0 = scene_draw(&s, NULL, &o, NULL, &f0, &l0);
        cvr_render_counters c0, c1;
        cvr_renderer_counters(s.r, &c0);
        o.splat_overlap = 0.2;
        uint64_t h1 = scene_draw(&s, NULL, &o, NULL, &f1, &l1);
        cvr_renderer_counters(s.r, &c1);
        o.splat_overlap = 1.0;
        scene_draw(&s, NULL, &o, NULL, &f2, &l2);
        print_message("splat %s: covered pixels %zu (F=0), %zu (F=0.2), %zu (F=1); fragments %llu, %llu, %llu\n",
                      specs[k], l0, l1, l2, (unsigned long long)f0, (unsigned long long)f1, (unsigned long long)f2);
        assert_true(h0 != h1);
        assert_true(l1 > l0 && l2 > l1);
        assert_true(f1 > f0 && f2 > f1);
        assert_int_equal(c0.primitives, c1.primitives);
        assert_int_equal(c1.structure_builds, 1); /* the overlap is a draw option */
        mf_scene_close(&s);
    }
}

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
    uint64_t h1 = scene_draw(&s, NULL, &o, NULL, NULL, NULL);
    cvr_tf *tf2 = mf_tf_three(s.g);
    uint64_t h2 = scene_draw(&s, tf2, &o, NULL, NULL, NULL);
    o.intensity = 0.5;
    o.opacity = 0.7;
    uint64_t h3 = scene_draw(&s, tf2, &o, NULL, NULL, NULL);
    assert_true(h1 != h2);
    assert_true(h2 != h3);
    cvr_renderer_counters(s.r, &c);
    assert_int_equal(c.structure_builds, 1);
    assert_int_equal(c.views, 1);
    assert_int_equal(c.draws, 3);
    cvr_render_timings t;
    cvr_renderer_timings(s.r, &t);
    assert_true(t.structures_s >= 0.0 && t.render_s > 0.0);
    assert_int_equal(cvr_renderer_set_view(s.r, &s.cam, CVR_ORDER_BFSDFS), CVR_OK);
    cvr_renderer_counters(s.r, &c);
    assert_int_equal(c.structure_builds, 2);
    o.intensity = 1.0;
    o.opacity = 1.0;
    assert_true(scene_draw(&s, NULL, &o, NULL, NULL, NULL) == h1);
    cvr_tf_destroy(tf2);
    mf_scene_close(&s);
}

/* Counters: primitives = the hull sizes summed (S9); selection; perspective from inside (S4). */
static void test_counts_selection(void **state)
{
    (void)state;
    cvr_view_params vp = view(-35, 25, 0);
    mf_scene s;
    scene_open(&s, mf_synth("box:6x5x4"), &vp, CVR_FB_U8, 1);
    size_t nc = cvr_grid_num_cells(s.g);
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    uint64_t fa, fh, fn;
    scene_draw(&s, NULL, &o, NULL, &fa, NULL);
    cvr_render_counters c;
    cvr_renderer_counters(s.r, &c);
    assert_int_equal(c.cells_drawn, nc);
    uint64_t tri = 0;
    for (size_t i = 0; i < nc; i++) {
        cvr__splat_cell sc;
        assert_int_equal(cvr__renderer_splat_cell(s.r, i, &sc), CVR_OK);
        assert_int_equal(sc.prepared, 1);
        assert_int_equal(sc.nhull, 6); /* regular box cells at a generic view: hexagons */
        tri += (uint64_t)sc.nhull;
    }
    assert_int_equal(c.primitives, tri);
    uint8_t *sel = calloc(nc, 1);
    scene_draw(&s, NULL, &o, sel, &fn, NULL);
    assert_int_equal(fn, 0);
    for (size_t i = 0; i < nc; i++) sel[i] = (uint8_t)(i % 2);
    scene_draw(&s, NULL, &o, sel, &fh, NULL);
    assert_true(fh > 0 && fh < fa);
    cvr_renderer_counters(s.r, &c);
    assert_int_equal(c.cells_drawn, nc / 2);
    assert_int_equal(c.cells_skipped, nc - nc / 2);
    free(sel);
    mf_scene_close(&s);

    vp = view(30, 10, 60);
    scene_open(&s, mf_synth("box:6x6x6"), &vp, CVR_FB_U8, 1);
    for (int a = 0; a < 3; a++) s.cam.eye[a] = 0.5 + 0.05 * s.cam.back[a];
    assert_int_equal(cvr_renderer_set_view(s.r, &s.cam, CVR_ORDER_BFSDFS), CVR_OK);
    scene_draw(&s, NULL, &o, NULL, NULL, NULL);
    cvr_renderer_counters(s.r, &c);
    assert_true(c.cells_skipped > 0);
    assert_true(c.cells_drawn > 0);
    int unprepared = 0;
    for (size_t i = 0; i < cvr_grid_num_cells(s.g); i++) {
        cvr__splat_cell sc;
        assert_int_equal(cvr__renderer_splat_cell(s.r, i, &sc), CVR_OK);
        unprepared += !sc.prepared;
    }
    assert_true(unprepared > 0);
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
    o.splat_overlap = 0.25 * persp;
    uint64_t hsh = scene_draw(&s, NULL, &o, NULL, NULL, NULL);
    mf_scene_close(&s);
    return hsh;
}

static void test_threads_invariant(void **state)
{
    (void)state;
    const char *const specs[] = {"warped:9x8x7", "ogrid:5x13x4"};
    mf_threads_invariant(specs, 2, threads_case, NULL);
}

/* Degenerate grids (collapsed edges, flat cells) render without error; every cell is counted. */
static void test_degenerate(void **state)
{
    (void)state;
    const char *specs[] = {"degenerate:5x5x5", "degenerate-bad:5x5x5"};
    for (int k = 0; k < 2; k++)
        for (int persp = 0; persp < 2; persp++) {
            cvr_view_params vp = view(35, 25, persp ? 40 : 0);
            mf_scene s;
            scene_open(&s, mf_synth(specs[k]), &vp, CVR_FB_U8, 1);
            cvr_render_opts o = CVR_RENDER_OPTS_INIT;
            size_t lit;
            scene_draw(&s, NULL, &o, NULL, NULL, &lit);
            cvr_render_counters c;
            cvr_renderer_counters(s.r, &c);
            assert_int_equal(c.cells_drawn, cvr_grid_num_cells(s.g));
            assert_true(lit > 100);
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
    cvr_view_params vp = view(30, 20, 0);
    cvr_camera cam;
    mf_camera_fit(g, &vp, &cam);
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    assert_int_equal(cvr_fb_create(NULL, 97, 83, CVR_FB_U8, &fb), CVR_OK);
    assert_int_equal(cvr_raster_create(NULL, fb, &ra), CVR_OK);
    cvr_renderer *r = NULL;
    assert_int_equal(cvr_renderer_create(ctx, g, CVR_METHOD_SPLAT, &r), CVR_OK);
    assert_string_equal(cvr_method_name(CVR_METHOD_SPLAT), "splat");
    cvr_method_id id;
    assert_int_equal(cvr_method_from_name(NULL, "splat", &id), CVR_OK);
    assert_int_equal(id, CVR_METHOD_SPLAT);
    cvr__splat_cell sc;
    assert_int_equal(cvr__renderer_splat_cell(r, 0, &sc), CVR_ERR_STATE);
    assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
    assert_int_equal(cvr__renderer_splat_cell(r, 8, &sc), CVR_ERR_ARG);
    assert_int_equal(cvr__renderer_splat_cell(r, 0, NULL), CVR_ERR_ARG);
    int kind = -1;
    assert_int_equal(cvr__renderer_query_vertex(r, 0, 0, NULL, NULL, &kind), CVR_OK);
    assert_true(kind == CVR__VK_HULL || kind == CVR__VK_UNUSED);
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    assert_true(o.splat_overlap == 0.0);
    const double bad[] = {-0.01, 10.001, NAN, INFINITY, -INFINITY};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        o.splat_overlap = bad[i];
        assert_int_equal(cvr_renderer_draw(r, tf, &o, ra, NULL), CVR_ERR_ARG);
        assert_non_null(strstr(cvr_ctx_errmsg(ctx), "splat overlap"));
    }
    o.splat_overlap = 10.0;
    assert_int_equal(cvr_renderer_draw(r, tf, &o, ra, NULL), CVR_OK);
    cvr_renderer_destroy(r);
    /* another method has no splat data */
    assert_int_equal(cvr_renderer_create(ctx, g, CVR_METHOD_FACES_DEPTH, &r), CVR_OK);
    assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
    assert_int_equal(cvr__renderer_splat_cell(r, 0, &sc), CVR_ERR_UNSUPPORTED);
    cvr_renderer_destroy(r);
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

/* ---- goldens: FNV-1a/64 of the 8-bit framebuffer, in tests/golden/splat.txt ---- */

static const mf_gcase gcases[] = {
    {"box-ortho", "box:5x4x3", 30, 20, 0, 1.0, 1.0, 0, 0.0},
    {"warped-ortho", "warped:7x6x5", -50, 35, 0, 0.8, 1.5, 0, 0.0},
    {"ogrid-persp", "ogrid:5x13x4", 20, 40, 40, 1.0, 0.8, 0, 0.0},
    {"graded-ortho", "graded:6x6x5", 120, -25, 0, 1.0, 1.0, 0, 0.0},
    {"degenerate-persp", "degenerate:5x5x4", 65, 15, 30, 1.0, 1.0, 0, 0.0},
    {"warped-overlap", "warped:7x6x5", -50, 35, 0, 0.8, 1.5, 0, 0.3},
};

static void test_goldens(void **state)
{
    (void)state;
    mf_goldens("splat", "splat", gcases, sizeof gcases / sizeof gcases[0], CVR_METHOD_SPLAT, 2, -1);
}

/* ---- CLI ---- */

static void test_cli(void **state)
{
    (void)state;
    char cmd[2048], out[8192];
    snprintf(cmd, sizeof cmd, "%s render --grid warped:7x6x5 --size 64x48 --method splat --splat-overlap 0.2 --stats -o %s/splat.png",
             tu_cli(), tu_tmpdir());
    int rc = tu_run(cmd, out, sizeof out);
    if (rc != 0) fail_msg("rc %d: %s", rc, out);
    assert_non_null(strstr(out, "splat"));
    char path[1024];
    snprintf(path, sizeof path, "%s/splat.png", tu_tmpdir());
    assert_true(tu_file_exists(path));
    const char *bad[] = {"11", "-0.5", "abc", "nan"};
    for (int i = 0; i < 4; i++) {
        snprintf(cmd, sizeof cmd, "%s render --grid warped:7x6x5 --method splat --splat-overlap %s -o %s/bad.png", tu_cli(),
                 bad[i], tu_tmpdir());
        rc = tu_run(cmd, out, sizeof out);
        if (rc != 2) fail_msg("--splat-overlap %s: rc %d: %s", bad[i], rc, out);
        assert_non_null(strstr(out, "--splat-overlap"));
    }
    snprintf(cmd, sizeof cmd, "%s help render", tu_cli());
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    assert_non_null(strstr(out, "--splat-overlap"));
    assert_non_null(strstr(out, "splat"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cube_corner_on),
        cmocka_unit_test(test_cube_face_on),
        cmocka_unit_test(test_cells_views),
        cmocka_unit_test(test_pixel_opacity),
        cmocka_unit_test(test_overlap_grows),
        cmocka_unit_test(test_tf_change_no_rebuild),
        cmocka_unit_test(test_counts_selection),
        cmocka_unit_test(test_threads_invariant),
        cmocka_unit_test(test_degenerate),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_goldens),
        cmocka_unit_test(test_cli),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
