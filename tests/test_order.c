/* test_order.c — visibility ordering (paper section 3.1): BFS+DFS has no violations on the
 * synthetic grids from many views (orthographic and perspective), blanking and selections,
 * cycle detection on a hand-made pinwheel, the verifier's counts, the centroid sort, and the
 * NASA grids' figures (skipped when the data is absent). */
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
#include "support/testutil.h"
#include "order/order_internal.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

/* xorshift64*, fixed seed: deterministic pseudo-random views. */
static uint64_t rng_next(uint64_t *s)
{
    uint64_t x = *s;
    x ^= x >> 12;
    x ^= x << 25;
    x ^= x >> 27;
    *s = x;
    return x * 2685821657736338717ull;
}
static double rng_unit(uint64_t *s) { return (double)(rng_next(s) >> 11) / 9007199254740992.0; }

static void random_view(uint64_t *s, int perspective, cvr_view_params *vp)
{
    cvr_view_params d = CVR_VIEW_PARAMS_INIT;
    *vp = d;
    vp->width = 64 + (int)(rng_unit(s) * 200);
    vp->height = 64 + (int)(rng_unit(s) * 200);
    vp->azimuth = rng_unit(s) * 360.0 - 180.0;
    vp->elevation = rng_unit(s) * 180.0 - 90.0;
    vp->roll = rng_unit(s) * 360.0;
    vp->zoom = 0.5 + 2.5 * rng_unit(s);
    vp->fov = perspective ? 10.0 + 100.0 * rng_unit(s) : 0.0;
}

static cvr_grid *make_grid(const char *spec)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, spec, &g), CVR_OK);
    return g;
}

static void fit(const cvr_grid *g, const cvr_view_params *vp, cvr_camera *cam)
{
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    assert_int_equal(cvr_camera_fit(NULL, vp, lo, hi, cam), CVR_OK);
}

/* The order is a permutation of the eligible cells (selected, unblanked). */
static void check_permutation(const cvr_grid *g, const uint32_t *cells, size_t n, const uint8_t *select)
{
    size_t nc = cvr_grid_num_cells(g), eligible = 0;
    uint8_t *seen = calloc(nc, 1);
    assert_non_null(seen);
    for (size_t c = 0; c < nc; c++) eligible += !cvr_grid_cell_blanked(g, c) && (!select || select[c]);
    assert_int_equal(n, eligible);
    for (size_t t = 0; t < n; t++) {
        assert_true(cells[t] < nc);
        assert_int_equal(seen[cells[t]], 0);
        seen[cells[t]] = 1;
        assert_false(cvr_grid_cell_blanked(g, cells[t]));
        if (select) assert_true(select[cells[t]]);
    }
    free(seen);
}

/* Independent check (not the DFS): is the shared-face relation of this view acyclic?
 * Kahn's algorithm over every face with the shared O4 test. */
static int relation_acyclic(const cvr_grid *g, const cvr_camera *cam)
{
    int ni, nj, nk;
    cvr_grid_dims(g, &ni, &nj, &nk);
    size_t nc = cvr_grid_num_cells(g);
    cvr__order_geom gm;
    cvr__order_geom_init(&gm, cvr_grid_xyz_const(g), ni, nj, nk);
    uint32_t *succ = malloc(6 * nc * sizeof *succ), *queue = malloc(nc * sizeof *queue);
    int *nsucc = calloc(nc, sizeof *nsucc), *indeg = calloc(nc, sizeof *indeg);
    assert_true(succ && queue && nsucc && indeg);
    size_t c = 0;
    for (int k = 0; k < nk - 1; k++)
        for (int j = 0; j < nj - 1; j++)
            for (int i = 0; i < ni - 1; i++, c++) {
                int room[3] = {i < ni - 2, j < nj - 2, k < nk - 2};
                size_t base = (size_t)i + (size_t)ni * ((size_t)j + (size_t)nj * (size_t)k);
                for (int a = 0; a < 3; a++) {
                    if (!room[a] || cvr_grid_cell_blanked(g, c)) continue;
                    size_t n = c + gm.cstride[a];
                    if (cvr_grid_cell_blanked(g, n)) continue;
                    int sd = cvr__order_face_side(&gm, cam, base, a, cvr__order_face_flip(&gm, c, a));
                    size_t from = sd > 0 ? c : n, to = sd > 0 ? n : c; /* from is drawn first */
                    if (!sd) continue;
                    succ[6 * from + (size_t)nsucc[from]++] = (uint32_t)to;
                    indeg[to]++;
                }
            }
    size_t h = 0, t = 0;
    for (size_t x = 0; x < nc; x++)
        if (!indeg[x]) queue[t++] = (uint32_t)x;
    while (h < t) {
        uint32_t u = queue[h++];
        for (int e = 0; e < nsucc[u]; e++)
            if (--indeg[succ[6 * u + (size_t)e]] == 0) queue[t++] = succ[6 * u + (size_t)e];
    }
    free(succ);
    free(queue);
    free(nsucc);
    free(indeg);
    return t == nc;
}

/* Order g from `nviews` random views: BFS+DFS must give 0 cycles and 0 violated faces. With
 * `kahn`, also check independently (Kahn's algorithm, not the DFS) that the view's
 * shared-face relation is acyclic. Returns the summed centroid violations. */
static size_t views_on(const char *spec, cvr_grid *g, int perspective, int nviews, uint64_t seed, int kahn)
{
    cvr_order *o = NULL;
    assert_int_equal(cvr_order_create(NULL, g, &o), CVR_OK);
    uint64_t s = seed;
    size_t centroid_viol = 0;
    for (int v = 0; v < nviews; v++) {
        cvr_view_params vp;
        random_view(&s, perspective, &vp);
        cvr_camera cam;
        fit(g, &vp, &cam);
        assert_int_equal(cvr_order_compute(o, &cam, CVR_ORDER_BFSDFS, NULL), CVR_OK);
        size_t n, viol = 99, faces = 0;
        const uint32_t *cells = cvr_order_cells(o, &n);
        check_permutation(g, cells, n, NULL);
        size_t cyc = cvr_order_cycles(o, NULL, 0);
        assert_int_equal(cvr_order_verify(NULL, g, &cam, cells, n, &viol, &faces), CVR_OK);
        int acyclic = kahn ? relation_acyclic(g, &cam) : 1;
        if (cyc || viol || !acyclic)
            print_message("%s %s view %d (az %.3f el %.3f roll %.3f fov %.3f): %zu cycles, %zu violations%s\n", spec,
                          perspective ? "persp" : "ortho", v, vp.azimuth, vp.elevation, vp.roll, vp.fov, cyc, viol,
                          acyclic ? "" : ", relation cyclic");
        assert_int_equal(cyc, 0);
        assert_int_equal(viol, 0);
        assert_true(acyclic);
        if (cvr_grid_num_cells(g) > 1) assert_true(faces > 0);
        assert_int_equal(cvr_order_compute(o, &cam, CVR_ORDER_CENTROID, NULL), CVR_OK);
        cells = cvr_order_cells(o, &n);
        check_permutation(g, cells, n, NULL);
        assert_int_equal(cvr_order_cycles(o, NULL, 0), 0);
        assert_int_equal(cvr_order_verify(NULL, g, &cam, cells, n, &viol, &faces), CVR_OK);
        centroid_viol += viol;
    }
    cvr_order_destroy(o);
    return centroid_viol;
}

/* Order a synthetic grid from `nviews` random views; BFS+DFS must give 0 cycles and 0
 * violations. Returns the summed centroid violations (reported). */
static size_t many_views(const char *spec, int perspective, int nviews, uint64_t seed)
{
    cvr_grid *g = make_grid(spec);
    size_t r = views_on(spec, g, perspective, nviews, seed, 0);
    cvr_grid_destroy(g);
    return r;
}

static void test_box_views(void **state)
{
    (void)state;
    const char *specs[] = {"box:2x2x2", "box:6x5x4", "box:9x7x8", "box:3x12x5"};
    for (int i = 0; i < 4; i++) {
        size_t co = many_views(specs[i], 0, 120, 11u + (unsigned)i);
        size_t cp = many_views(specs[i], 1, 120, 101u + (unsigned)i);
        print_message("%-12s centroid violations over 120 views: ortho %zu, persp %zu\n", specs[i], co, cp);
        assert_int_equal(co, 0); /* parallelepipeds under orthographic projection: exact */
    }
}

/* Issue 4's criterion on the synthetic "warped" grid (a gradient warp, curl-free leans, S5):
 * BFS+DFS has zero cycles and zero violated faces from many pseudo-random views, orthographic
 * and perspective, at several sizes; Kahn's algorithm confirms each view's relation is acyclic. */
static void test_warped_views(void **state)
{
    (void)state;
    const char *specs[] = {"warped:5x5x5", "warped:9x9x9", "warped:9x7x6", "warped:13x11x7", "warped"};
    const int nviews[] = {150, 120, 120, 60, 20};
    for (int i = 0; i < 5; i++) {
        cvr_grid *g = make_grid(specs[i]);
        size_t co = views_on(specs[i], g, 0, nviews[i], 21u + (unsigned)i, 1);
        size_t cp = views_on(specs[i], g, 1, nviews[i], 201u + (unsigned)i, 1);
        print_message("%-14s centroid violations over %d views: ortho %zu, persp %zu\n", specs[i], nviews[i], co, cp);
        cvr_grid_destroy(g);
    }
}

static void test_ogrid_views(void **state)
{
    (void)state;
    const char *specs[] = {"ogrid:5x17x4", "ogrid", "ogrid:7x41x3"};
    for (int i = 0; i < 3; i++) {
        size_t co = many_views(specs[i], 0, 60, 31u + (unsigned)i);
        size_t cp = many_views(specs[i], 1, 60, 301u + (unsigned)i);
        print_message("%-14s centroid violations over 60 views: ortho %zu, persp %zu\n", specs[i], co, cp);
    }
}

static void test_graded_degenerate_views(void **state)
{
    (void)state;
    size_t co = many_views("graded:12x12x6", 0, 60, 41u);
    size_t cp = many_views("graded:12x12x6", 1, 60, 401u);
    print_message("graded:12x12x6 centroid violations over 60 views: ortho %zu, persp %zu\n", co, cp);
    co = many_views("degenerate", 0, 60, 51u);
    cp = many_views("degenerate", 1, 60, 501u);
    print_message("degenerate     centroid violations over 60 views: ortho %zu, persp %zu\n", co, cp);
}

/* Back to front: two cells along x, the viewer on +x (azimuth 0): cell 0 is farther, first. */
static void test_direction(void **state)
{
    (void)state;
    cvr_grid *g = make_grid("box:3x2x2");
    cvr_order *o = NULL;
    assert_int_equal(cvr_order_create(NULL, g, &o), CVR_OK);
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.azimuth = 10.0;
    vp.elevation = 5.0;
    for (int persp = 0; persp < 2; persp++) {
        vp.fov = persp ? 40.0 : 0.0;
        for (int side = 0; side < 2; side++) {
            vp.azimuth = side ? 190.0 : 10.0; /* viewer on +x, then on -x */
            cvr_camera cam;
            fit(g, &vp, &cam);
            for (int m = 0; m < 2; m++) {
                assert_int_equal(cvr_order_compute(o, &cam, m ? CVR_ORDER_CENTROID : CVR_ORDER_BFSDFS, NULL), CVR_OK);
                size_t n;
                const uint32_t *cells = cvr_order_cells(o, &n);
                assert_int_equal(n, 2);
                assert_int_equal(cells[0], side ? 1 : 0);
                assert_int_equal(cells[1], side ? 0 : 1);
                /* the reversed order violates the one shared face */
                uint32_t rev[2] = {cells[1], cells[0]};
                size_t viol, faces;
                assert_int_equal(cvr_order_verify(NULL, g, &cam, rev, 2, &viol, &faces), CVR_OK);
                assert_int_equal(faces, 1);
                assert_int_equal(viol, 1);
            }
        }
    }
    cvr_order_destroy(o);
    cvr_grid_destroy(g);
}

/* The verifier: reversed order violates every checked face (generic view: none edge-on);
 * swapping two consecutive face-adjacent cells violates exactly one. */
static void test_verifier_counts(void **state)
{
    (void)state;
    cvr_grid *g = make_grid("box:5x4x3"); /* 4x3x2 cells: 3*3*2 + 4*2*2 + 4*3*1 = 46 faces */
    cvr_order *o = NULL;
    assert_int_equal(cvr_order_create(NULL, g, &o), CVR_OK);
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.azimuth = 33.0;
    vp.elevation = 27.0;
    cvr_camera cam;
    fit(g, &vp, &cam);
    assert_int_equal(cvr_order_compute(o, &cam, CVR_ORDER_BFSDFS, NULL), CVR_OK);
    size_t n, viol, faces;
    const uint32_t *cells = cvr_order_cells(o, &n);
    assert_int_equal(n, 24);
    uint32_t buf[24];
    for (size_t t = 0; t < n; t++) buf[t] = cells[n - 1 - t];
    assert_int_equal(cvr_order_verify(NULL, g, &cam, buf, n, &viol, &faces), CVR_OK);
    assert_int_equal(faces, 46);
    assert_int_equal(viol, 46);
    /* swap the first consecutive pair that shares a face */
    memcpy(buf, cells, n * sizeof *buf);
    int swapped = 0;
    for (size_t t = 0; t + 1 < n && !swapped; t++) {
        for (int f = 0; f < 6; f++)
            if (cvr_grid_cell_neighbor(g, buf[t], f) == (ptrdiff_t)buf[t + 1]) {
                uint32_t x = buf[t];
                buf[t] = buf[t + 1];
                buf[t + 1] = x;
                swapped = 1;
                break;
            }
    }
    assert_true(swapped);
    assert_int_equal(cvr_order_verify(NULL, g, &cam, buf, n, &viol, &faces), CVR_OK);
    assert_int_equal(viol, 1);
    /* a partial order: only faces between listed cells are checked */
    assert_int_equal(cvr_order_verify(NULL, g, &cam, cells, 1, &viol, &faces), CVR_OK);
    assert_int_equal(faces, 0);
    assert_int_equal(viol, 0);
    /* errors */
    uint32_t bad[2] = {0, 24};
    assert_int_equal(cvr_order_verify(NULL, g, &cam, bad, 2, &viol, &faces), CVR_ERR_ARG);
    uint32_t dup[2] = {3, 3};
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(cvr_order_verify(ctx, g, &cam, dup, 2, &viol, &faces), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "appears twice"));
    assert_int_equal(cvr_order_verify(ctx, g, &cam, bad, 2, &viol, &faces), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "outside"));
    assert_int_equal(cvr_order_verify(ctx, NULL, &cam, cells, n, &viol, &faces), CVR_ERR_ARG);
    assert_int_equal(cvr_order_verify(ctx, g, &cam, cells, 25, &viol, &faces), CVR_ERR_ARG);
    cvr_ctx_destroy(ctx);
    cvr_order_destroy(o);
    cvr_grid_destroy(g);
}

/* Blanked cells are left out; the rest is still ordered without violations. */
static void test_blanking(void **state)
{
    (void)state;
    cvr_grid *g = make_grid("warped:9x10x8");
    int32_t *ib = NULL;
    assert_int_equal(cvr_grid_enable_iblank(NULL, g, &ib), CVR_OK);
    ib[3 + 9 * (4 + 10 * 3)] = 0; /* interior point: its 8 cells become a hole */
    ib[0] = 0;                    /* a corner point: 1 cell */
    for (int k = 0; k < 8; k++) ib[8 + 9 * (2 + 10 * k)] = 0; /* a line on the i = max face */
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    size_t nb = 0, nc = cvr_grid_num_cells(g);
    for (size_t c = 0; c < nc; c++) nb += (size_t)cvr_grid_cell_blanked(g, c);
    assert_int_equal(nb, 8 + 1 + 14);
    cvr_order *o = NULL;
    assert_int_equal(cvr_order_create(NULL, g, &o), CVR_OK);
    uint64_t s = 7;
    for (int v = 0; v < 60; v++) {
        cvr_view_params vp;
        random_view(&s, v & 1, &vp);
        cvr_camera cam;
        fit(g, &vp, &cam);
        assert_int_equal(cvr_order_compute(o, &cam, CVR_ORDER_BFSDFS, NULL), CVR_OK);
        size_t n, viol, faces;
        const uint32_t *cells = cvr_order_cells(o, &n);
        assert_int_equal(n, nc - nb);
        check_permutation(g, cells, n, NULL);
        assert_int_equal(cvr_order_verify(NULL, g, &cam, cells, n, &viol, &faces), CVR_OK);
        assert_int_equal(viol, 0);
        assert_int_equal(cvr_order_cycles(o, NULL, 0), 0);
    }
    cvr_order_destroy(o);
    cvr_grid_destroy(g);
}

/* Selections that split the grid into components (O8 restarts) and an empty one. */
static void test_selection(void **state)
{
    (void)state;
    cvr_grid *g = make_grid("ogrid:6x21x5");
    size_t nc = cvr_grid_num_cells(g);
    uint8_t *sel = malloc(nc);
    assert_non_null(sel);
    cvr_order *o = NULL;
    assert_int_equal(cvr_order_create(NULL, g, &o), CVR_OK);
    uint64_t s = 99;
    for (int pattern = 0; pattern < 4; pattern++) {
        for (size_t c = 0; c < nc; c++) {
            int i, j, k;
            cvr_grid_cell_ijk(g, c, &i, &j, &k);
            switch (pattern) {
            case 0: sel[c] = (uint8_t)(j % 5 != 2); break;           /* slabs: 4 components */
            case 1: sel[c] = (uint8_t)(((i + j + k) & 1) == 0); break; /* checkerboard: no faces at all */
            case 2: sel[c] = (uint8_t)(rng_unit(&s) < 0.6); break;   /* random */
            default: sel[c] = 0; break;                               /* empty */
            }
        }
        for (int v = 0; v < 20; v++) {
            cvr_view_params vp;
            random_view(&s, v & 1, &vp);
            cvr_camera cam;
            fit(g, &vp, &cam);
            assert_int_equal(cvr_order_compute(o, &cam, CVR_ORDER_BFSDFS, sel), CVR_OK);
            size_t n, viol, faces;
            const uint32_t *cells = cvr_order_cells(o, &n);
            check_permutation(g, cells, n, sel);
            assert_int_equal(cvr_order_verify(NULL, g, &cam, cells, n, &viol, &faces), CVR_OK);
            assert_int_equal(viol, 0);
            if (pattern == 1) assert_int_equal(faces, 0);
            assert_int_equal(cvr_order_compute(o, &cam, CVR_ORDER_CENTROID, sel), CVR_OK);
            cells = cvr_order_cells(o, &n);
            check_permutation(g, cells, n, sel);
        }
    }
    cvr_order_destroy(o);
    free(sel);
    cvr_grid_destroy(g);
}

/* m pinwheels side by side along i (period 3 cells): each is 2x2 cells around a central
 * edge collapsed to one point, so the four shared faces are planar triangles (not twisted:
 * each is seen from one side only, O4), leaning so that A occludes B, B occludes C, C occludes D and D
 * occludes A seen from above: a genuine cycle of "immediately occludes" in every pinwheel. */
static cvr_grid *pinwheels(int m, double t)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_create(NULL, 3 * m, 3, 2, &g), CVR_OK);
    double *x = cvr_grid_xyz(g);
    for (int k = 0; k < 2; k++)
        for (int j = 0; j < 3; j++)
            for (int i = 0; i < 3 * m; i++) {
                double *p = x + 3 * (i + 3 * m * (j + 3 * k));
                p[0] = i;
                p[1] = j;
                p[2] = k;
                double lean = k ? t : -t;
                int r = i % 3; /* 0: left column, 1: centre, 2: right column of a pinwheel */
                if (r == 1 && j == 1) p[2] = 0.5; /* the central edge collapsed */
                /* the centre-column faces lean over +x in row j = 0 and over -x in row j = 1 */
                if (r == 1 && j != 1) p[0] += (j == 0 ? lean : -lean);
                /* the middle-row faces lean over -y in the left column, over +y in the right */
                if (j == 1 && r != 1) p[1] += (r == 0 ? -lean : lean);
            }
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    return g;
}

static void test_cycle(void **state)
{
    (void)state;
    for (int m = 1; m <= 7; m += 6) {
        cvr_grid *g = pinwheels(m, 0.3);
        size_t nc = cvr_grid_num_cells(g);
        cvr_order *o = NULL;
        assert_int_equal(cvr_order_create(NULL, g, &o), CVR_OK);
        cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
        vp.azimuth = 0.0;
        vp.elevation = 90.0; /* from above: back = +z */
        for (int persp = 0; persp < 2; persp++) {
            vp.fov = persp ? 30.0 : 0.0;
            cvr_camera cam;
            fit(g, &vp, &cam);
            assert_int_equal(cvr_order_compute(o, &cam, CVR_ORDER_BFSDFS, NULL), CVR_OK);
            size_t n, viol, faces;
            const uint32_t *cells = cvr_order_cells(o, &n);
            check_permutation(g, cells, n, NULL);
            uint32_t cyc[16];
            size_t ncyc = cvr_order_cycles(o, cyc, 16);
            assert_int_equal(cvr_order_verify(NULL, g, &cam, cells, n, &viol, &faces), CVR_OK);
            print_message("%d pinwheel(s) %s: %zu cycles, %zu violations of %zu faces\n", m,
                          persp ? "persp" : "ortho", ncyc, viol, faces);
            assert_true(ncyc >= (size_t)m); /* at least one per pinwheel */
            assert_true(viol >= (size_t)m); /* no order satisfies a cycle */
            assert_true(viol <= ncyc);      /* O7: only the ignored edges are violated */
            size_t mm = ncyc * 2 < 16 ? ncyc * 2 : 16;
            for (size_t t = 0; t < mm; t++) assert_true(cyc[t] < nc);
            /* the recorded pair is face-adjacent */
            int adj = 0;
            for (int f = 0; f < 6; f++) adj |= cvr_grid_cell_neighbor(g, cyc[0], f) == (ptrdiff_t)cyc[1];
            assert_true(adj);
            /* the same again: a fresh count, not accumulated */
            assert_int_equal(cvr_order_compute(o, &cam, CVR_ORDER_BFSDFS, NULL), CVR_OK);
            assert_int_equal(cvr_order_cycles(o, NULL, 0), ncyc);
            assert_int_equal(cvr_order_compute(o, &cam, CVR_ORDER_CENTROID, NULL), CVR_OK);
            assert_int_equal(cvr_order_cycles(o, NULL, 0), 0);
        }
        cvr_order_destroy(o);
        cvr_grid_destroy(g);
    }
}

/* Workspace reuse: the same view gives the same order after other views; orders are
 * deterministic. */
static void test_reuse_deterministic(void **state)
{
    (void)state;
    cvr_grid *g = make_grid("warped:10x9x8");
    cvr_order *o = NULL, *o2 = NULL;
    assert_int_equal(cvr_order_create(NULL, g, &o), CVR_OK);
    assert_int_equal(cvr_order_create(NULL, g, &o2), CVR_OK);
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    cvr_camera cam, cam2;
    fit(g, &vp, &cam);
    vp.azimuth = 200.0;
    vp.fov = 50.0;
    fit(g, &vp, &cam2);
    for (int m = 0; m < 2; m++) {
        cvr_order_method meth = m ? CVR_ORDER_CENTROID : CVR_ORDER_BFSDFS;
        assert_int_equal(cvr_order_compute(o2, &cam, meth, NULL), CVR_OK);
        assert_int_equal(cvr_order_compute(o, &cam2, meth, NULL), CVR_OK);
        assert_int_equal(cvr_order_compute(o, &cam, meth, NULL), CVR_OK);
        size_t n1, n2;
        const uint32_t *a = cvr_order_cells(o, &n1), *b = cvr_order_cells(o2, &n2);
        assert_int_equal(n1, n2);
        assert_memory_equal(a, b, n1 * sizeof *a);
    }
    cvr_order_destroy(o);
    cvr_order_destroy(o2);
    cvr_grid_destroy(g);
}

/* Centroid ties keep cell-index order (stable): an axis-aligned view of the box. */
static void test_centroid_ties(void **state)
{
    (void)state;
    cvr_grid *g = make_grid("box:4x4x4");
    cvr_order *o = NULL;
    assert_int_equal(cvr_order_create(NULL, g, &o), CVR_OK);
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.azimuth = 0.0;
    vp.elevation = 0.0; /* back = +x exactly: depth is x only */
    cvr_camera cam;
    fit(g, &vp, &cam);
    assert_int_equal(cvr_order_compute(o, &cam, CVR_ORDER_CENTROID, NULL), CVR_OK);
    size_t n;
    const uint32_t *cells = cvr_order_cells(o, &n);
    assert_int_equal(n, 27);
    /* i = 0 cells first in index order, then i = 1, then i = 2 */
    size_t t = 0;
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++)
            for (int j = 0; j < 3; j++) assert_int_equal(cells[t++], cvr_grid_cell_index(g, i, j, k));
    cvr_order_destroy(o);
    cvr_grid_destroy(g);
}

static void test_errors(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_order *o = NULL;
    assert_int_equal(cvr_order_create(ctx, NULL, &o), CVR_ERR_ARG);
    assert_null(o);
    cvr_grid *raw = NULL;
    assert_int_equal(cvr_grid_create(ctx, 3, 3, 3, &raw), CVR_OK);
    assert_int_equal(cvr_order_create(ctx, raw, &o), CVR_ERR_STATE);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "not finalized"));
    cvr_camera cam;
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    assert_int_equal(cvr_camera_fit(ctx, &vp, lo, hi, &cam), CVR_OK);
    size_t viol, faces;
    uint32_t one = 0;
    assert_int_equal(cvr_order_verify(ctx, raw, &cam, &one, 1, &viol, &faces), CVR_ERR_STATE);
    assert_int_equal(cvr_grid_finalize(ctx, raw), CVR_OK);
    assert_int_equal(cvr_order_create(ctx, raw, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_order_create(ctx, raw, &o), CVR_OK);
    assert_int_equal(cvr_order_compute(o, NULL, CVR_ORDER_BFSDFS, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_order_compute(o, &cam, (cvr_order_method)7, NULL), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "unknown method"));
    assert_int_equal(cvr_order_compute(NULL, &cam, CVR_ORDER_BFSDFS, NULL), CVR_ERR_ARG);
    size_t n = 5;
    assert_null(cvr_order_cells(NULL, &n));
    assert_int_equal(n, 0);
    assert_int_equal(cvr_order_cycles(NULL, NULL, 0), 0);
    cvr_order_cells(o, &n);
    assert_int_equal(n, 0); /* nothing computed yet */
    cvr_order_destroy(o);
    cvr_order_destroy(NULL);
    cvr_grid_destroy(raw);
    cvr_ctx_destroy(ctx);
}

/* The NASA grids: both methods' violations over a few views (printed for the report). */
static int load_nasa(const char *xyz, const char *q, cvr_grid **g)
{
    const char *px = tu_data_path(0, xyz), *pq = tu_data_path(1, q);
    if (!tu_file_exists(px) || !tu_file_exists(pq)) return -1;
    cvr_plot3d_opts opts = CVR_PLOT3D_OPTS_INIT;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_status st = cvr_plot3d_load(ctx, px, pq, &opts, g);
    if (st) print_message("load %s: %s\n", px, cvr_ctx_errmsg(ctx));
    assert_int_equal(st, CVR_OK);
    cvr_ctx_destroy(ctx);
    return 0;
}

static void nasa_views(const char *name, cvr_grid *g)
{
    cvr_order *o = NULL;
    assert_int_equal(cvr_order_create(NULL, g, &o), CVR_OK);
    static const double views[][3] = {{30, 20, 0}, {0, 90, 0}, {135, -30, 0}, {250, 45, 0}, {80, 5, 30}};
    size_t tot[2] = {0, 0}, totcyc = 0;
    for (int persp = 0; persp < 2; persp++)
        /* T1: every view; under make tsan (CVR_TEST_THIN) every other one (the order's threads are
         * the same for each view; test_threads covers them) */
        for (size_t v = 0; v < sizeof views / sizeof views[0]; v += tu_thin() > 1 ? 2 : 1) {
            cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
            vp.azimuth = views[v][0];
            vp.elevation = views[v][1];
            vp.roll = views[v][2];
            vp.fov = persp ? 40.0 : 0.0;
            cvr_camera cam;
            fit(g, &vp, &cam);
            size_t viol[2], faces = 0, cyc = 0;
            for (int m = 0; m < 2; m++) {
                assert_int_equal(cvr_order_compute(o, &cam, m ? CVR_ORDER_CENTROID : CVR_ORDER_BFSDFS, NULL), CVR_OK);
                size_t n;
                const uint32_t *cells = cvr_order_cells(o, &n);
                check_permutation(g, cells, n, NULL);
                if (!m) cyc = cvr_order_cycles(o, NULL, 0);
                assert_int_equal(cvr_order_verify(NULL, g, &cam, cells, n, &viol[m], &faces), CVR_OK);
                tot[m] += viol[m];
            }
            totcyc += cyc;
            print_message("%s az %4.0f el %4.0f roll %3.0f %s: faces %zu, bfsdfs %zu violations (%zu cycles), centroid %zu\n",
                          name, vp.azimuth, vp.elevation, vp.roll, persp ? "persp40" : "ortho  ", faces, viol[0], cyc,
                          viol[1]);
            assert_true(viol[0] <= cyc); /* O7: BFS+DFS violates only the edges it dropped */
        }
    print_message("%s totals: bfsdfs %zu violations (%zu cycles), centroid %zu\n", name, tot[0], totcyc, tot[1]);
    assert_true(tot[0] <= tot[1]);
    cvr_order_destroy(o);
}

static void test_nasa(void **state)
{
    (void)state;
    cvr_grid *g = NULL;
    int have = 0;
    if (load_nasa("bluntfinxyz.bin", "bluntfinq.bin", &g) == 0) {
        assert_int_equal(cvr_grid_num_cells(g), 37479);
        nasa_views("bluntfin", g);
        cvr_grid_destroy(g);
        have = 1;
    }
    g = NULL;
    if (load_nasa("postxyz.bin", "postq.bin", &g) == 0) {
        nasa_views("post", g);
        cvr_grid_destroy(g);
        have = 1;
    }
    if (!have) skip();
}

/* O10: the face tests on 1, 2 and 3 threads give the same order, cycles included, on grids
 * large enough for slices (with blanked cells, a selection, perspective). */
static void test_threads(void **state)
{
    (void)state;
    cvr_grid *g = make_grid("warped:26x24x20"); /* 10,925 cells: two slices of O10 */
    int32_t *ib = NULL;
    assert_int_equal(cvr_grid_enable_iblank(NULL, g, &ib), CVR_OK);
    for (int k = 0; k < 20; k++) ib[5 + 26 * (7 + 24 * k)] = 0; /* a blanked column */
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    const size_t nc = cvr_grid_num_cells(g);
    uint8_t *sel = malloc(nc);
    for (size_t c = 0; c < nc; c++) sel[c] = (uint8_t)((c * 2654435761u >> 7) % 5 != 0);
    cvr_order *o[3] = {NULL, NULL, NULL};
    for (int t = 0; t < 3; t++) {
        assert_int_equal(cvr_order_create(NULL, g, &o[t]), CVR_OK);
        cvr__order_set_threads(o[t], t + 1);
    }
    uint64_t s = 11;
    for (int v = 0; v < 24; v++) {
        cvr_view_params vp;
        random_view(&s, v & 1, &vp);
        cvr_camera cam;
        fit(g, &vp, &cam);
        size_t n[3], cyc[3];
        const uint32_t *cells[3];
        for (int t = 0; t < 3; t++) {
            assert_int_equal(cvr_order_compute(o[t], &cam, CVR_ORDER_BFSDFS, (v % 3 == 2) ? sel : NULL), CVR_OK);
            cells[t] = cvr_order_cells(o[t], &n[t]);
            cyc[t] = cvr_order_cycles(o[t], NULL, 0);
        }
        assert_true(n[0] > 0);
        for (int t = 1; t < 3; t++) {
            assert_int_equal(n[t], n[0]);
            assert_int_equal(cyc[t], cyc[0]);
            assert_memory_equal(cells[t], cells[0], n[0] * sizeof *cells[0]);
        }
    }
    for (int t = 0; t < 3; t++) cvr_order_destroy(o[t]);
    free(sel);
    cvr_grid_destroy(g);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_threads),
        cmocka_unit_test(test_direction),
        cmocka_unit_test(test_verifier_counts),
        cmocka_unit_test(test_box_views),
        cmocka_unit_test(test_warped_views),
        cmocka_unit_test(test_ogrid_views),
        cmocka_unit_test(test_graded_degenerate_views),
        cmocka_unit_test(test_blanking),
        cmocka_unit_test(test_selection),
        cmocka_unit_test(test_cycle),
        cmocka_unit_test(test_reuse_deterministic),
        cmocka_unit_test(test_centroid_ties),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_nasa),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
