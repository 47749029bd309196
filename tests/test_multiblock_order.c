/* test_multiblock_order.c — one visibility order over every block (issue 31, cvr_mb_order in
 * src/order/order_multiblock.c, MBV1-MBV6): a grid split into point-matched blocks (warped, box,
 * the O-grid and the blunt fin; along i, j and k; uneven sizes; blocks stored with reversed and
 * swapped axes) ordered as one, its global ids mapped back to the single grid's cells and checked
 * with the single grid's verifier over every shared face (those across the cuts included); one
 * block without interfaces gives the single grid's order; the O-grid's seam joined; blocks that
 * do not join ordered as components; bad arguments. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "cvr.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "support/testutil.h"

static cvr_grid *synth(const char *spec)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, spec, &g), CVR_OK);
    return g;
}

/* A block of g: the points lo..hi (inclusive) stored with block axis a running along g's axis
 * perm[a], reversed when rev[a]. cmap (ncells of the block) gets each block cell's cell of g. */
typedef struct xform {
    int perm[3], rev[3];
} xform;
static const xform IDENT = {{0, 1, 2}, {0, 0, 0}};

static cvr_grid *block_of(const cvr_grid *g, const int lo[3], const int hi[3], const xform *x, size_t *cmap)
{
    int len[3], n[3];
    for (int a = 0; a < 3; a++) len[a] = hi[a] - lo[a] + 1;
    for (int a = 0; a < 3; a++) n[a] = len[x->perm[a]];
    cvr_grid *b = NULL;
    if (x == &IDENT) {
        assert_int_equal(cvr_grid_extract(NULL, g, lo, hi, &b), CVR_OK);
    } else {
        assert_int_equal(cvr_grid_create(NULL, n[0], n[1], n[2], &b), CVR_OK);
        double *xyz = cvr_grid_xyz(b), *sc = cvr_grid_scalar(b);
        const double *gx = cvr_grid_xyz_const(g), *gs = cvr_grid_scalar_const(g);
        int gn[3];
        cvr_grid_dims(g, &gn[0], &gn[1], &gn[2]);
        size_t p = 0;
        for (int k = 0; k < n[2]; k++)
            for (int j = 0; j < n[1]; j++)
                for (int i = 0; i < n[0]; i++, p++) {
                    const int q[3] = {i, j, k};
                    int s[3];
                    for (int a = 0; a < 3; a++) {
                        int ax = x->perm[a];
                        s[ax] = lo[ax] + (x->rev[a] ? len[ax] - 1 - q[a] : q[a]);
                    }
                    size_t sp = (size_t)s[0] + (size_t)gn[0] * ((size_t)s[1] + (size_t)gn[1] * (size_t)s[2]);
                    memcpy(xyz + 3 * p, gx + 3 * sp, 3 * sizeof(double));
                    sc[p] = gs[sp];
                }
        assert_int_equal(cvr_grid_finalize(NULL, b), CVR_OK);
    }
    size_t c = 0;
    for (int k = 0; k < n[2] - 1; k++)
        for (int j = 0; j < n[1] - 1; j++)
            for (int i = 0; i < n[0] - 1; i++, c++) {
                const int q[3] = {i, j, k};
                int s[3];
                for (int a = 0; a < 3; a++) {
                    int ax = x->perm[a];
                    s[ax] = lo[ax] + (x->rev[a] ? len[ax] - 2 - q[a] : q[a]);
                }
                cmap[c] = cvr_grid_cell_index(g, s[0], s[1], s[2]);
            }
    return b;
}

/* g split along axis ax at the point indices cuts[0 .. ncut) (neighbours share the cut plane);
 * block b stored as xs[b] (NULL: all IDENT). map (the grid's cell count) gets each global id's
 * cell of g. */
static cvr_multiblock *split(const cvr_grid *g, int ax, const int *cuts, int ncut, const xform *const *xs, size_t *map)
{
    int n[3];
    cvr_grid_dims(g, &n[0], &n[1], &n[2]);
    cvr_multiblock *mb = NULL;
    assert_int_equal(cvr_multiblock_create(NULL, &mb), CVR_OK);
    size_t off = 0;
    for (int k = 0; k <= ncut; k++) {
        int lo[3] = {0, 0, 0}, hi[3] = {n[0] - 1, n[1] - 1, n[2] - 1};
        lo[ax] = k ? cuts[k - 1] : 0;
        hi[ax] = k < ncut ? cuts[k] : n[ax] - 1;
        cvr_grid *b = block_of(g, lo, hi, xs ? xs[k] : &IDENT, map + off);
        assert_int_equal(cvr_multiblock_cell_offset(mb, k), off);
        off += cvr_grid_num_cells(b);
        assert_int_equal(cvr_multiblock_add(NULL, mb, b), CVR_OK);
    }
    assert_int_equal(off, cvr_grid_num_cells(g));
    assert_int_equal(cvr_multiblock_cell_offset(mb, ncut + 1), off);
    assert_int_equal(cvr_multiblock_cell_offset(mb, ncut + 2), 0);
    return mb;
}

static void camera(const cvr_grid *g, double az, double el, double fov, cvr_camera *cam)
{
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    double lo[3], hi[3];
    vp.width = 48, vp.height = 40, vp.azimuth = az, vp.elevation = el, vp.fov = fov;
    cvr_grid_bounds(g, lo, hi);
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, cam), CVR_OK);
}

static const double VIEWS[][3] = {{30, 20, 0}, {210, 30, 0}, {-75, -40, 0}, {120, 60, 30}, {10, 5, 45}, {0, 90, 0}};
#define NVIEWS (int)(sizeof VIEWS / sizeof VIEWS[0])

static size_t unblanked(const cvr_grid *g)
{
    size_t n = 0;
    for (size_t c = 0; c < cvr_grid_num_cells(g); c++) n += !cvr_grid_cell_blanked(g, c);
    return n;
}

typedef struct result {
    size_t count, cycles, violations, faces, components;
} result;

/* The union order of mb for view v, mapped to g's cells; each cell at most once. */
static result order_check(const cvr_grid *g, cvr_multiblock *mb, const size_t *map, int v, cvr_order_method m,
                          uint32_t *mapped)
{
    cvr_mb_order *o = NULL;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(cvr_mb_order_create(ctx, mb, &o), CVR_OK);
    cvr_camera cam;
    camera(g, VIEWS[v][0], VIEWS[v][1], VIEWS[v][2], &cam);
    assert_int_equal(cvr_mb_order_compute(o, &cam, m), CVR_OK);
    result r = {0, 0, 0, 0, 0};
    const uint32_t *cells = cvr_mb_order_cells(o, &r.count);
    r.cycles = cvr_mb_order_cycles(o);
    r.components = cvr_mb_order_components(o);
    uint8_t *seen = calloc(cvr_grid_num_cells(g), 1);
    assert_non_null(seen);
    for (size_t q = 0; q < r.count; q++) {
        assert_true(cells[q] < cvr_grid_num_cells(g));
        mapped[q] = (uint32_t)map[cells[q]];
        assert_false(seen[mapped[q]]);
        seen[mapped[q]] = 1;
    }
    free(seen);
    assert_int_equal(cvr_order_verify(ctx, g, &cam, mapped, r.count, &r.violations, &r.faces), CVR_OK);
    cvr_mb_order_destroy(o);
    cvr_ctx_destroy(ctx);
    return r;
}

/* The single grid's own order's cycles for view v. */
static size_t single_cycles(const cvr_grid *g, int v)
{
    cvr_order *o = NULL;
    assert_int_equal(cvr_order_create(NULL, g, &o), CVR_OK);
    cvr_camera cam;
    camera(g, VIEWS[v][0], VIEWS[v][1], VIEWS[v][2], &cam);
    assert_int_equal(cvr_order_compute(o, &cam, CVR_ORDER_BFSDFS, NULL), CVR_OK);
    size_t c = cvr_order_cycles(o, NULL, 0);
    cvr_order_destroy(o);
    return c;
}

/* Every view: the union order holds every unblanked cell once and violates no shared face of the
 * single grid (cuts included) beyond one per cycle (O7); cycles only where the single grid has
 * them. Returns the views' summed violations. */
static size_t check_all_views(const cvr_grid *g, const int ax, const int *cuts, int ncut, const xform *const *xs,
                              int expect_components)
{
    size_t nc = cvr_grid_num_cells(g);
    size_t *map = malloc(nc * sizeof *map);
    uint32_t *mapped = malloc(nc * sizeof *mapped);
    assert_non_null(map);
    assert_non_null(mapped);
    cvr_multiblock *mb = split(g, ax, cuts, ncut, xs, map);
    size_t total = 0;
    for (int v = 0; v < NVIEWS; v++) {
        result r = order_check(g, mb, map, v, CVR_ORDER_BFSDFS, mapped);
        assert_int_equal(r.count, unblanked(g));
        assert_int_equal(r.components, (size_t)expect_components);
        assert_true(r.faces > 0);
        if (r.violations > r.cycles)
            print_message("axis %d, %d cuts, view %d: %zu violations, %zu cycles\n", ax, ncut, v, r.violations,
                          r.cycles);
        assert_true(r.violations <= r.cycles);
        if (single_cycles(g, v) == 0) assert_int_equal(r.cycles, 0);
        total += r.violations;
        r = order_check(g, mb, map, v, CVR_ORDER_CENTROID, mapped);
        assert_int_equal(r.count, unblanked(g));
    }
    cvr_multiblock_destroy(mb);
    free(map);
    free(mapped);
    return total;
}

static void test_splits_warped(void **state)
{
    (void)state;
    cvr_grid *g = synth("warped:9x8x7");
    static const int ci[] = {3}, cj[] = {1, 4, 6}, ck[] = {2, 3, 5};
    for (int ax = 0; ax < 3; ax++) {
        const int *cuts = ax == 0 ? ci : ax == 1 ? cj : ck;
        int ncut = ax == 0 ? 1 : 3;
        assert_int_equal(check_all_views(g, ax, cuts, ncut, NULL, 1), 0);
    }
    /* 8 blocks of uneven sizes along i */
    cvr_grid *h = synth("warped:12x6x5");
    static const int c8[] = {1, 2, 4, 5, 7, 9, 10};
    assert_int_equal(check_all_views(h, 0, c8, 7, NULL, 1), 0);
    cvr_grid_destroy(h);
    cvr_grid_destroy(g);
}

/* Blocks stored with reversed and swapped axes: the interfaces' orientations 1..7 (MBV2). */
static void test_splits_oriented(void **state)
{
    (void)state;
    cvr_grid *g = synth("warped:8x7x6");
    static const xform rj = {{0, 1, 2}, {0, 1, 0}}, sw = {{0, 2, 1}, {0, 0, 1}}, all = {{2, 0, 1}, {1, 1, 1}},
                       ri = {{0, 1, 2}, {1, 0, 0}};
    const xform *const xs[4] = {&IDENT, &rj, &sw, &all};
    static const int ci[] = {2, 4, 6}, cj[] = {2, 3, 5}, ck[] = {1, 3, 4};
    for (int ax = 0; ax < 3; ax++) {
        const int *cuts = ax == 0 ? ci : ax == 1 ? cj : ck;
        assert_int_equal(check_all_views(g, ax, cuts, 3, xs, 1), 0);
    }
    const xform *const xr[3] = {&ri, &all, &ri};
    assert_int_equal(check_all_views(g, 1, cj, 2, xr, 1), 0);
    cvr_grid_destroy(g);
}

/* One block without interfaces: the single grid's order, cell for cell (MBV4). And the verifier
 * can fail: the blocks of a split drawn whole one after the other violate the cut's faces. */
static void test_one_block_is_the_grid(void **state)
{
    (void)state;
    const char *specs[] = {"warped:7x6x5", "box:5x4x6"};
    for (int s = 0; s < 2; s++) {
        cvr_grid *g = synth(specs[s]);
        size_t nc = cvr_grid_num_cells(g);
        size_t *map = malloc(nc * sizeof *map);
        uint32_t *mapped = malloc(nc * sizeof *mapped);
        cvr_multiblock *mb = split(g, 0, NULL, 0, NULL, map);
        cvr_order *so = NULL;
        assert_int_equal(cvr_order_create(NULL, g, &so), CVR_OK);
        for (int v = 0; v < NVIEWS; v++)
            for (int m = 0; m < 2; m++) {
                result r = order_check(g, mb, map, v, (cvr_order_method)m, mapped);
                cvr_camera cam;
                camera(g, VIEWS[v][0], VIEWS[v][1], VIEWS[v][2], &cam);
                assert_int_equal(cvr_order_compute(so, &cam, (cvr_order_method)m, NULL), CVR_OK);
                size_t n = 0;
                const uint32_t *sc = cvr_order_cells(so, &n);
                assert_int_equal(n, r.count);
                assert_memory_equal(sc, mapped, n * sizeof *sc);
            }
        cvr_order_destroy(so);
        cvr_multiblock_destroy(mb);
        free(map);
        free(mapped);
        cvr_grid_destroy(g);
    }
    /* block by block in the wrong order: the cut plane's faces are violated */
    cvr_grid *g = synth("box:6x4x4");
    size_t nc = cvr_grid_num_cells(g);
    uint32_t *cells = malloc(nc * sizeof *cells);
    cvr_camera cam;
    camera(g, 90, 0, 0, &cam); /* looking along x */
    size_t q = 0;
    for (int half = 0; half < 2; half++)
        for (size_t c = 0; c < nc; c++) {
            int i, j, k;
            cvr_grid_cell_ijk(g, c, &i, &j, &k);
            if ((i < 2) == (half == 0)) cells[q++] = (uint32_t)c;
        }
    size_t viol = 0, faces = 0, viol2 = 0;
    assert_int_equal(cvr_order_verify(NULL, g, &cam, cells, q, &viol, &faces), CVR_OK);
    for (size_t a = 0, b = q - 1; a < b; a++, b--) {
        uint32_t t = cells[a];
        cells[a] = cells[b];
        cells[b] = t;
    }
    assert_int_equal(cvr_order_verify(NULL, g, &cam, cells, q, &viol2, &faces), CVR_OK);
    assert_true(viol + viol2 > 0);
    free(cells);
    cvr_grid_destroy(g);
}

/* The O-grid: its seam (j = 0 against j = nj - 1) is an interface of the block with itself, and
 * across a block boundary when split along j; the union order joins it. Its ray check is no worse
 * than the single grid's, which does not know the seam. */
static void test_ogrid_seam(void **state)
{
    (void)state;
    cvr_grid *g = synth("ogrid:5x13x3");
    static const int cj[] = {4, 9}, ci[] = {2}, ck[] = {1};
    assert_int_equal(check_all_views(g, 1, cj, 2, NULL, 1), 0);
    assert_int_equal(check_all_views(g, 0, ci, 1, NULL, 1), 0);
    assert_int_equal(check_all_views(g, 2, ck, 1, NULL, 1), 0);
    assert_int_equal(check_all_views(g, 1, NULL, 0, NULL, 1), 0);
    /* the seam is found and joined */
    size_t nc = cvr_grid_num_cells(g);
    size_t *map = malloc(nc * sizeof *map);
    uint32_t *mapped = malloc(nc * sizeof *mapped), *single = malloc(nc * sizeof *single);
    cvr_multiblock *mb = split(g, 1, cj, 2, NULL, map);
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
    double smin, smax;
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    cvr_order_ray_opts ro = {0.2, 1.0, 1.0};
    cvr_order *so = NULL;
    assert_int_equal(cvr_order_create(NULL, g, &so), CVR_OK);
    uint64_t ray_union = 0, ray_single = 0;
    for (int v = 0; v < NVIEWS; v++) {
        result r = order_check(g, mb, map, v, CVR_ORDER_BFSDFS, mapped);
        cvr_camera cam;
        camera(g, VIEWS[v][0], VIEWS[v][1], VIEWS[v][2], &cam);
        cvr_order_ray_report rep;
        assert_int_equal(cvr_order_verify_rays(NULL, g, &cam, tf, &ro, mapped, r.count, &rep), CVR_OK);
        ray_union += rep.violations;
        assert_int_equal(cvr_order_compute(so, &cam, CVR_ORDER_BFSDFS, NULL), CVR_OK);
        size_t n = 0;
        const uint32_t *sc = cvr_order_cells(so, &n);
        memcpy(single, sc, n * sizeof *sc);
        assert_int_equal(cvr_order_verify_rays(NULL, g, &cam, tf, &ro, single, n, &rep), CVR_OK);
        ray_single += rep.violations;
    }
    print_message("ogrid 5x13x3 split in 3 along j, %d views: ray violations union %llu, single grid %llu\n", NVIEWS,
                  (unsigned long long)ray_union, (unsigned long long)ray_single);
    assert_true(ray_union <= ray_single);
    int seam = 0;
    for (size_t i = 0; i < cvr_multiblock_num_interfaces(mb); i++) {
        cvr_mb_interface it;
        assert_int_equal(cvr_multiblock_interface(mb, i, &it), CVR_OK);
        seam += it.block_a == 0 && it.face_a == 2 && it.block_b == 2 && it.face_b == 3 && it.matched == it.points;
    }
    assert_int_equal(seam, 1);
    cvr_order_destroy(so);
    cvr_tf_destroy(tf);
    cvr_multiblock_destroy(mb);
    free(map);
    free(mapped);
    free(single);
    cvr_grid_destroy(g);
}

/* The O-grid cut along i into an inner and an outer ring: each ring is both in front of and
 * behind the other, so no order of whole blocks is right. The ray check (cvr_order_verify_rays,
 * no code shared with the order) of the union order against the blocks drawn whole, one after
 * the other (each in its own order), either way round. */
static void test_ogrid_rings(void **state)
{
    (void)state;
    cvr_grid *g = synth("ogrid:9x25x5");
    static const int ci[] = {4};
    size_t nc = cvr_grid_num_cells(g);
    size_t *map = malloc(nc * sizeof *map);
    uint32_t *mapped = malloc(nc * sizeof *mapped), *whole = malloc(nc * sizeof *whole);
    cvr_multiblock *mb = split(g, 0, ci, 1, NULL, map);
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
    double smin, smax;
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    cvr_order_ray_opts ro = {0.2, 1.0, 1.0};
    cvr_order *bo[2] = {NULL, NULL};
    for (int b = 0; b < 2; b++) assert_int_equal(cvr_order_create(NULL, cvr_multiblock_block(mb, b), &bo[b]), CVR_OK);
    uint64_t ray_union = 0, ray_blocks[2] = {0, 0};
    for (int v = 0; v < NVIEWS; v++) {
        result r = order_check(g, mb, map, v, CVR_ORDER_BFSDFS, mapped);
        assert_int_equal(r.violations, 0);
        cvr_camera cam;
        camera(g, VIEWS[v][0], VIEWS[v][1], VIEWS[v][2], &cam);
        cvr_order_ray_report rep;
        assert_int_equal(cvr_order_verify_rays(NULL, g, &cam, tf, &ro, mapped, r.count, &rep), CVR_OK);
        ray_union += rep.violations;
        for (int first = 0; first < 2; first++) {
            size_t q = 0;
            for (int k = 0; k < 2; k++) {
                const int b = k ? !first : first;
                assert_int_equal(cvr_order_compute(bo[b], &cam, CVR_ORDER_BFSDFS, NULL), CVR_OK);
                size_t n = 0;
                const uint32_t *c = cvr_order_cells(bo[b], &n);
                const size_t off = cvr_multiblock_cell_offset(mb, b);
                for (size_t i = 0; i < n; i++) whole[q++] = (uint32_t)map[off + c[i]];
            }
            assert_int_equal(cvr_order_verify_rays(NULL, g, &cam, tf, &ro, whole, q, &rep), CVR_OK);
            ray_blocks[first] += rep.violations;
        }
    }
    print_message("ogrid 9x25x5 in 2 rings, %d views: ray violations union %llu, inner ring first %llu, outer ring "
                  "first %llu\n",
                  NVIEWS, (unsigned long long)ray_union, (unsigned long long)ray_blocks[0],
                  (unsigned long long)ray_blocks[1]);
    assert_true(ray_union < ray_blocks[0] && ray_union < ray_blocks[1]);
    for (int b = 0; b < 2; b++) cvr_order_destroy(bo[b]);
    cvr_tf_destroy(tf);
    cvr_multiblock_destroy(mb);
    free(map);
    free(mapped);
    free(whole);
    cvr_grid_destroy(g);
}

/* A box of n^3 points, edge 1, at x0 along x; scalar x. */
static cvr_grid *box_at(int n, double x0, double y0)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_create(NULL, n, n, n, &g), CVR_OK);
    double *x = cvr_grid_xyz(g), *s = cvr_grid_scalar(g);
    size_t p = 0;
    for (int k = 0; k < n; k++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++, p++) {
                x[3 * p] = x0 + (double)i / (n - 1);
                x[3 * p + 1] = y0 + (double)j / (n - 1);
                x[3 * p + 2] = (double)k / (n - 1);
                s[p] = x[3 * p];
            }
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    return g;
}

/* Blocks that do not join (MBV5): two boxes with a gap, and two whose shared plane half matches
 * (one shifted along y by half its size), are two components, the farther drawn wholly first. */
static void test_components(void **state)
{
    (void)state;
    for (int t = 0; t < 2; t++) {
        cvr_multiblock *mb = NULL;
        assert_int_equal(cvr_multiblock_create(NULL, &mb), CVR_OK);
        assert_int_equal(cvr_multiblock_add(NULL, mb, box_at(4, 0.0, 0.0)), CVR_OK);
        assert_int_equal(cvr_multiblock_add(NULL, mb, t ? box_at(4, 1.0, 0.5) : box_at(4, 1.5, 0.0)), CVR_OK);
        cvr_mb_order *o = NULL;
        assert_int_equal(cvr_mb_order_create(NULL, mb, &o), CVR_OK);
        assert_int_equal(cvr_mb_order_components(o), 2);
        cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
        double lo[3], hi[3];
        cvr_multiblock_bounds(mb, lo, hi);
        for (int side = 0; side < 2; side++) {
            cvr_camera cam;
            vp.width = vp.height = 32;
            vp.azimuth = side ? 80 : -100, vp.elevation = 10;
            assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &cam), CVR_OK);
            assert_int_equal(cvr_mb_order_compute(o, &cam, CVR_ORDER_BFSDFS), CVR_OK);
            size_t n = 0;
            const uint32_t *c = cvr_mb_order_cells(o, &n);
            assert_int_equal(n, 54);
            /* the eye's side of x: which box is nearer */
            double e[3], p0[3] = {0, 0, 0}, p1[3] = {2, 0, 0};
            cvr_camera_to_eye(&cam, p0, e);
            double z0 = e[2];
            cvr_camera_to_eye(&cam, p1, e);
            int far_block = z0 < e[2] ? 0 : 1; /* smaller z_eye: farther */
            for (size_t q = 0; q < n; q++) assert_int_equal(c[q] >= 27, q < 27 ? far_block : !far_block);
        }
        cvr_mb_order_destroy(o);
        cvr_multiblock_destroy(mb);
    }
}

/* Blanked cells are left out, as the single grid's order leaves them (hidden cells too). */
static void test_blanked(void **state)
{
    (void)state;
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_create(NULL, 7, 6, 5, &g), CVR_OK);
    cvr_grid *w = synth("warped:7x6x5");
    memcpy(cvr_grid_xyz(g), cvr_grid_xyz_const(w), 3 * cvr_grid_num_points(w) * sizeof(double));
    memcpy(cvr_grid_scalar(g), cvr_grid_scalar_const(w), cvr_grid_num_points(w) * sizeof(double));
    int32_t *ib = NULL;
    assert_int_equal(cvr_grid_enable_iblank(NULL, g, &ib), CVR_OK);
    for (size_t p = 0; p < cvr_grid_num_points(g); p++) ib[p] = (p % 11) != 3;
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    static const int cuts[] = {3};
    assert_true(unblanked(g) < cvr_grid_num_cells(g));
    assert_int_equal(check_all_views(g, 0, cuts, 1, NULL, 1), 0);
    cvr_grid_destroy(w);
    cvr_grid_destroy(g);
}

static void test_bad_arguments(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_mb_order *o = (cvr_mb_order *)1;
    assert_int_equal(cvr_mb_order_create(ctx, NULL, &o), CVR_ERR_ARG);
    assert_null(o);
    cvr_multiblock *mb = NULL;
    assert_int_equal(cvr_multiblock_create(NULL, &mb), CVR_OK);
    assert_int_equal(cvr_mb_order_create(ctx, mb, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_mb_order_create(ctx, mb, &o), CVR_ERR_ARG); /* no blocks */
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "no blocks"));
    assert_int_equal(cvr_multiblock_add(NULL, mb, box_at(3, 0, 0)), CVR_OK);
    assert_int_equal(cvr_mb_order_create(ctx, mb, &o), CVR_OK);
    assert_int_equal(cvr_mb_order_compute(o, NULL, CVR_ORDER_BFSDFS), CVR_ERR_ARG);
    cvr_camera cam;
    const cvr_grid *b0 = cvr_multiblock_block(mb, 0);
    camera(b0, 30, 20, 0, &cam);
    assert_int_equal(cvr_mb_order_compute(o, &cam, (cvr_order_method)7), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "unknown method"));
    assert_int_equal(cvr_mb_order_compute(NULL, &cam, CVR_ORDER_BFSDFS), CVR_ERR_ARG);
    size_t n = 1;
    assert_null(cvr_mb_order_cells(NULL, &n));
    assert_int_equal(n, 0);
    assert_int_equal(cvr_mb_order_cycles(NULL), 0);
    assert_int_equal(cvr_multiblock_cell_offset(NULL, 0), 0);
    assert_int_equal(cvr_multiblock_cell_offset(mb, -1), 0);
    cvr_mb_order_destroy(o);
    cvr_mb_order_destroy(NULL);
    cvr_multiblock_destroy(mb);
    cvr_ctx_destroy(ctx);
}

/* The blunt fin (when present) split along i, j and k. */
static void test_bluntfin(void **state)
{
    (void)state;
    const char *xyz = tu_data_path(0, "bluntfinxyz.bin"), *q = tu_data_path(1, "bluntfinq.bin");
    FILE *f = fopen(xyz, "rb");
    if (!f) {
        print_message("blunt fin not found: skipped\n");
        skip();
    }
    fclose(f);
    cvr_grid *g = NULL;
    assert_int_equal(cvr_plot3d_load(NULL, xyz, q, NULL, &g), CVR_OK);
    int n[3];
    cvr_grid_dims(g, &n[0], &n[1], &n[2]);
    for (int ax = 0; ax < 3; ax++) {
        const int cuts[3] = {n[ax] / 5, n[ax] / 2, n[ax] - 3};
        size_t viol = check_all_views(g, ax, cuts, 3, NULL, 1);
        print_message("blunt fin split along %c in 4 blocks: %zu face violations over %d views\n", "ijk"[ax], viol,
                      NVIEWS);
    }
    cvr_grid_destroy(g);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_splits_warped), cmocka_unit_test(test_splits_oriented),
        cmocka_unit_test(test_one_block_is_the_grid), cmocka_unit_test(test_ogrid_seam),
        cmocka_unit_test(test_ogrid_rings),
        cmocka_unit_test(test_components), cmocka_unit_test(test_blanked),
        cmocka_unit_test(test_bad_arguments), cmocka_unit_test(test_bluntfin),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
