/* test_multiblock_order_rays.c — the ray check of an order over every block (issue 31,
 * cvr_multiblock_verify_rays, OR6 in src/order/order_rays.c): a grid split into point-matched
 * blocks, ordered by the single grid's cvr_order mapped to global ids, gives the single grid's
 * report (no violation where the single order has none); a swapped pair across the interface (a
 * ray leaving one block and entering the other) is found and named; two blocks far apart along
 * the view are checked against each other, side by side never; the union order (cvr_mb_order) of
 * two interleaving rings violates no more than the unsplit grid's where the block-by-block order
 * violates many; bad arguments are refused. */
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
#include "support/mb_split.h"
#include "support/testutil.h"

static const cvr_order_ray_opts optics = {0.25, 1.0, 1.0};

static cvr_grid *synth(const char *spec)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, spec, &g), CVR_OK);
    return g;
}

/* The global id (block order, cells one block after another) of cell c of the unsplit g. */
static uint32_t global_id(const cvr_grid *g, const cvr_multiblock *mb, const int *cuts, int ncut, size_t c)
{
    int i, j, k;
    cvr_grid_cell_ijk(g, c, &i, &j, &k);
    size_t base = 0;
    int start = 0;
    for (int b = 0; b <= ncut; b++) {
        const cvr_grid *blk = cvr_multiblock_block(mb, b);
        int end = b < ncut ? cuts[b] : 1 << 30;
        if (i < end) return (uint32_t)(base + cvr_grid_cell_index(blk, i - start, j, k));
        base += cvr_grid_num_cells(blk);
        start = end;
    }
    fail();
    return 0;
}

static void fit(const double lo[3], const double hi[3], double az, double el, int size, cvr_camera *cam)
{
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = vp.height = size;
    vp.azimuth = az;
    vp.elevation = el;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, cam), CVR_OK);
}

static cvr_tf *tf_for(double smin, double smax)
{
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
    cvr_tf_set_range(tf, smin, smax);
    return tf;
}

/* The single grid's order of g mapped to the split blocks: the same report as the single check
 * (same crossings, pairs and violations: the blocks' cells are the grid's, point for point). */
static void same_as_single(const char *spec, const int *cuts, int ncut, double az, double el)
{
    cvr_grid *g = synth(spec);
    cvr_multiblock *mb = tu_mb_split(g, 0, cuts, ncut, 0);
    double lo[3], hi[3], smin, smax;
    cvr_grid_bounds(g, lo, hi);
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_camera cam;
    fit(lo, hi, az, el, 40, &cam);
    cvr_tf *tf = tf_for(smin, smax);
    cvr_order *o = NULL;
    assert_int_equal(cvr_order_create(NULL, g, &o), CVR_OK);
    assert_int_equal(cvr_order_compute(o, &cam, CVR_ORDER_BFSDFS, NULL), CVR_OK);
    size_t n;
    const uint32_t *cells = cvr_order_cells(o, &n);
    uint32_t *glob = malloc(n * sizeof *glob);
    assert_non_null(glob);
    for (size_t t = 0; t < n; t++) glob[t] = global_id(g, mb, cuts, ncut, cells[t]);
    cvr_order_ray_report r1, rm;
    assert_int_equal(cvr_order_verify_rays(NULL, g, &cam, tf, &optics, cells, n, &r1), CVR_OK);
    assert_int_equal(cvr_multiblock_verify_rays(NULL, mb, &cam, tf, &optics, glob, n, &rm), CVR_OK);
    print_message("%s in %d blocks, view %g/%g: %llu crossings, %llu pairs, %llu violations\n", spec, ncut + 1, az, el,
                  (unsigned long long)rm.crossings, (unsigned long long)rm.pairs_checked,
                  (unsigned long long)rm.violations);
    assert_true(rm.pairs_checked > 500);
    assert_int_equal(rm.rays, r1.rays);
    assert_int_equal(rm.crossings, r1.crossings);
    assert_int_equal(rm.pairs_checked, r1.pairs_checked);
    assert_int_equal(rm.violations, r1.violations);
    assert_int_equal(rm.pixels_affected, r1.pixels_affected);
    assert_true(fabs(rm.max_change - r1.max_change) <= 1e-12 * (1.0 + r1.max_change));
    free(glob);
    cvr_order_destroy(o);
    cvr_tf_destroy(tf);
    cvr_multiblock_destroy(mb);
    cvr_grid_destroy(g);
}

static void test_split_matches_single(void **state)
{
    (void)state;
    static const int two[] = {3}, three[] = {2, 5};
    same_as_single("box:7x5x4", two, 1, 30, 20);
    same_as_single("box:7x5x4", three, 2, 250, -35);
    same_as_single("ogrid:9x9x4", three, 2, 30, 20);
    same_as_single("warped:7x7x7", three, 2, 120, 40);
}

/* A correct order of the box split in two has no violation; looking along -x, cells (2,0,0)
 * (block 0) and (3,0,0) (block 1, its cell (0,0,0)) overlap on screen exactly and a ray leaves
 * the first to enter the second: swapped in the order, they are the violation reported. */
static void test_swap_across_interface(void **state)
{
    (void)state;
    static const int cuts[] = {3};
    cvr_grid *g = synth("box:6x3x3");
    cvr_multiblock *mb = tu_mb_split(g, 0, cuts, 1, 0);
    double lo[3], hi[3], smin, smax;
    cvr_grid_bounds(g, lo, hi);
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_camera cam;
    fit(lo, hi, 0, 0, 40, &cam);
    cvr_tf *tf = tf_for(smin, smax);
    cvr_order *o = NULL;
    assert_int_equal(cvr_order_create(NULL, g, &o), CVR_OK);
    assert_int_equal(cvr_order_compute(o, &cam, CVR_ORDER_BFSDFS, NULL), CVR_OK);
    size_t n;
    const uint32_t *cells = cvr_order_cells(o, &n);
    uint32_t *glob = malloc(n * sizeof *glob);
    assert_non_null(glob);
    for (size_t t = 0; t < n; t++) glob[t] = global_id(g, mb, cuts, 1, cells[t]);
    cvr_order_ray_report r;
    assert_int_equal(cvr_multiblock_verify_rays(NULL, mb, &cam, tf, &optics, glob, n, &r), CVR_OK);
    assert_int_equal(r.violations, 0);
    assert_true(r.pairs_checked > 0);
    const uint32_t a = 2, b = (uint32_t)cvr_grid_num_cells(cvr_multiblock_block(mb, 0)); /* (2,0,0), (3,0,0) */
    assert_int_equal(global_id(g, mb, cuts, 1, cvr_grid_cell_index(g, 3, 0, 0)), b);
    size_t pa = n, pb = n;
    for (size_t t = 0; t < n; t++) {
        if (glob[t] == a) pa = t;
        if (glob[t] == b) pb = t;
    }
    assert_true(pa < n && pb < n);
    assert_true(pa < pb); /* the eye is at +x: block 1's cell is nearer, drawn later */
    glob[pa] = b;
    glob[pb] = a;
    assert_int_equal(cvr_multiblock_verify_rays(NULL, mb, &cam, tf, &optics, glob, n, &r), CVR_OK);
    assert_true(r.violations > 0 && r.pixels_affected > 0);
    assert_int_equal(r.example_cells[0], b); /* nearer */
    assert_int_equal(r.example_cells[1], a);
    assert_true(r.max_change > 0.0 && r.max_change_bound >= r.max_change);
    free(glob);
    cvr_order_destroy(o);
    cvr_tf_destroy(tf);
    cvr_multiblock_destroy(mb);
    cvr_grid_destroy(g);
}

/* box:3x3x3 moved by (dx, dy, dz), its scalar kept. */
static cvr_grid *moved_box(double dx, double dy, double dz)
{
    cvr_grid *s = synth("box:3x3x3"), *g = NULL;
    assert_int_equal(cvr_grid_create(NULL, 3, 3, 3, &g), CVR_OK);
    const double *p = cvr_grid_xyz_const(s);
    double *q = cvr_grid_xyz(g);
    for (size_t v = 0; v < cvr_grid_num_points(s); v++) {
        q[3 * v] = p[3 * v] + dx;
        q[3 * v + 1] = p[3 * v + 1] + dy;
        q[3 * v + 2] = p[3 * v + 2] + dz;
    }
    assert_int_equal(cvr_grid_set_scalar(NULL, g, cvr_grid_scalar_const(s), "s"), CVR_OK);
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    cvr_grid_destroy(s);
    return g;
}

/* Two blocks far apart: along the view (one behind the other on every ray through them) the
 * block order decides every pair between them; side by side no ray meets both. */
static void far_apart(double dx, double dy, int overlap_on_screen)
{
    cvr_multiblock *mb = NULL;
    assert_int_equal(cvr_multiblock_create(NULL, &mb), CVR_OK);
    assert_int_equal(cvr_multiblock_add(NULL, mb, moved_box(0, 0, 0)), CVR_OK);
    assert_int_equal(cvr_multiblock_add(NULL, mb, moved_box(dx, dy, 0)), CVR_OK);
    double lo[3], hi[3], smin, smax;
    cvr_multiblock_bounds(mb, lo, hi);
    cvr_multiblock_scalar_range(mb, &smin, &smax);
    cvr_camera cam;
    fit(lo, hi, 0, 0, 48, &cam); /* the eye at +x, looking along -x */
    cvr_tf *tf = tf_for(smin, smax);
    /* each block's own order, block 0 (at x = 0: farther when dx > 0) first, then reversed */
    cvr_order *o = NULL;
    uint32_t ord[16];
    size_t n = 0;
    for (int b = 0; b < 2; b++) {
        assert_int_equal(cvr_order_create(NULL, cvr_multiblock_block(mb, b), &o), CVR_OK);
        assert_int_equal(cvr_order_compute(o, &cam, CVR_ORDER_BFSDFS, NULL), CVR_OK);
        size_t k;
        const uint32_t *c = cvr_order_cells(o, &k);
        assert_int_equal(k, 8);
        for (size_t t = 0; t < k; t++) ord[n++] = (uint32_t)(8 * b) + c[t];
        cvr_order_destroy(o);
    }
    uint32_t swapped[16];
    for (size_t t = 0; t < 16; t++) swapped[t] = ord[(t + 8) % 16];
    cvr_order_ray_report r, q;
    assert_int_equal(cvr_multiblock_verify_rays(NULL, mb, &cam, tf, &optics, ord, 16, &r), CVR_OK);
    assert_int_equal(cvr_multiblock_verify_rays(NULL, mb, &cam, tf, &optics, swapped, 16, &q), CVR_OK);
    assert_int_equal(r.violations, 0);
    assert_int_equal(q.crossings, r.crossings);
    assert_int_equal(q.pairs_checked, r.pairs_checked);
    if (overlap_on_screen) {
        /* each ray through both crosses 2 cells of each: 4 pairs across, all violated swapped */
        assert_true(q.violations > 0);
        assert_true(q.pixels_affected > 0 && q.violations == 4 * q.pixels_affected);
        assert_true(q.example_cells[0] >= 8 && q.example_cells[1] < 8);
    } else {
        assert_int_equal(q.violations, 0);
    }
    cvr_tf_destroy(tf);
    cvr_multiblock_destroy(mb);
}

static void test_blocks_far_apart(void **state)
{
    (void)state;
    far_apart(10.0, 0.0, 1); /* one behind the other along the view, a gap of 9 cells' widths */
    far_apart(0.0, 10.0, 0); /* side by side */
}

/* The union order (cvr_mb_order) of an O-grid split radially into an inner and an outer ring
 * (both wrap around the axis, so they interleave in depth) violates no more pairs on the rays
 * than the unsplit grid's order, where
 * each block's own order drawn one whole block after the other has many, whichever block first.
 * 48 x 48: the union order and the unsplit grid's order each violate 5 pairs (none at 64 x 64
 * and larger). */
static void test_union_against_block_by_block(void **state)
{
    (void)state;
    static const int cuts[] = {4};
    cvr_grid *g = synth("ogrid:9x17x5");
    cvr_multiblock *mb = tu_mb_split(g, 0, cuts, 1, 0);
    double lo[3], hi[3], smin, smax;
    cvr_multiblock_bounds(mb, lo, hi);
    cvr_multiblock_scalar_range(mb, &smin, &smax);
    cvr_camera cam;
    fit(lo, hi, 30, 20, 48, &cam);
    cvr_tf *tf = tf_for(smin, smax);
    cvr_mb_order *u = NULL;
    assert_int_equal(cvr_mb_order_create(NULL, mb, &u), CVR_OK);
    assert_int_equal(cvr_mb_order_compute(u, &cam, CVR_ORDER_BFSDFS), CVR_OK);
    size_t n, total = cvr_multiblock_num_cells(mb);
    const uint32_t *cells = cvr_mb_order_cells(u, &n);
    assert_int_equal(n, total);
    cvr_order_ray_report r;
    assert_int_equal(cvr_multiblock_verify_rays(NULL, mb, &cam, tf, &optics, cells, n, &r), CVR_OK);
    print_message("ogrid:9x17x5 in 2 rings, 30/20: union order %llu violations of %llu pairs\n",
                  (unsigned long long)r.violations, (unsigned long long)r.pairs_checked);
    cvr_order *whole = NULL; /* the unsplit grid's own order: what the union order should match */
    assert_int_equal(cvr_order_create(NULL, g, &whole), CVR_OK);
    assert_int_equal(cvr_order_compute(whole, &cam, CVR_ORDER_BFSDFS, NULL), CVR_OK);
    size_t nw;
    const uint32_t *wc = cvr_order_cells(whole, &nw);
    cvr_order_ray_report rw;
    assert_int_equal(cvr_order_verify_rays(NULL, g, &cam, tf, &optics, wc, nw, &rw), CVR_OK);
    cvr_order_destroy(whole);
    print_message("  the unsplit grid's order: %llu violations\n", (unsigned long long)rw.violations);
    assert_true(r.pairs_checked > 1000);
    assert_int_equal(rw.pairs_checked, r.pairs_checked);
    assert_true(r.violations <= rw.violations && r.violations < 10);
    uint32_t *bb = malloc(total * sizeof *bb);
    assert_non_null(bb);
    for (int first = 0; first < 2; first++) {
        size_t m = 0;
        for (int k = 0; k < 2; k++) {
            int b = k ? 1 - first : first;
            cvr_order *o = NULL;
            assert_int_equal(cvr_order_create(NULL, cvr_multiblock_block(mb, b), &o), CVR_OK);
            assert_int_equal(cvr_order_compute(o, &cam, CVR_ORDER_BFSDFS, NULL), CVR_OK);
            size_t nb;
            const uint32_t *c = cvr_order_cells(o, &nb);
            for (size_t t = 0; t < nb; t++) bb[m++] = (uint32_t)(cvr_multiblock_cell_offset(mb, b) + c[t]);
            cvr_order_destroy(o);
        }
        assert_int_equal(m, total);
        cvr_order_ray_report q;
        assert_int_equal(cvr_multiblock_verify_rays(NULL, mb, &cam, tf, &optics, bb, m, &q), CVR_OK);
        print_message("  block %d first, block by block: %llu violations\n", first, (unsigned long long)q.violations);
        assert_int_equal(q.pairs_checked, r.pairs_checked);
        assert_true(q.violations > 100 * (r.violations + 1));
    }
    free(bb);
    cvr_mb_order_destroy(u);
    cvr_tf_destroy(tf);
    cvr_multiblock_destroy(mb);
    cvr_grid_destroy(g);
}

static void test_errors(void **state)
{
    (void)state;
    static const int cuts[] = {2};
    cvr_grid *g = synth("box:4x3x3");
    cvr_multiblock *mb = tu_mb_split(g, 0, cuts, 1, 0), *empty = NULL;
    assert_int_equal(cvr_multiblock_create(NULL, &empty), CVR_OK);
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    cvr_camera cam;
    fit(lo, hi, 30, 20, 16, &cam);
    cvr_tf *tf = tf_for(0.0, 1.0);
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_order_ray_report r;
    uint32_t ok[2] = {0, 4}, outside[1] = {12}, twice[2] = {5, 5};
    assert_int_equal(cvr_multiblock_verify_rays(ctx, mb, &cam, tf, &optics, ok, 2, &r), CVR_OK);
    assert_int_equal(cvr_multiblock_verify_rays(ctx, NULL, &cam, tf, &optics, ok, 2, &r), CVR_ERR_ARG);
    assert_int_equal(cvr_multiblock_verify_rays(ctx, empty, &cam, tf, &optics, ok, 2, &r), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "no blocks"));
    assert_int_equal(cvr_multiblock_verify_rays(ctx, mb, &cam, tf, &optics, outside, 1, &r), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "outside the multi-block grid"));
    assert_int_equal(cvr_multiblock_verify_rays(ctx, mb, &cam, tf, &optics, twice, 2, &r), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "repeated"));
    cvr_order_ray_opts bad = {1.0, -1.0, 1.0};
    assert_int_equal(cvr_multiblock_verify_rays(ctx, mb, &cam, tf, &bad, ok, 2, &r), CVR_ERR_ARG);
    assert_int_equal(r.example_cells[0], UINT32_MAX);
    cvr_ctx_destroy(ctx);
    cvr_tf_destroy(tf);
    cvr_multiblock_destroy(empty);
    cvr_multiblock_destroy(mb);
    cvr_grid_destroy(g);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_split_matches_single),
        cmocka_unit_test(test_swap_across_interface),
        cmocka_unit_test(test_blocks_far_apart),
        cmocka_unit_test(test_union_against_block_by_block),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
