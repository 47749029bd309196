/* test_multiblock_overset.c — the multi-block oracle's overset rule MR3 (issue 31,
 * src/oracle/raycast_multiblock.c): where active cells of two or more blocks overlap, the finest
 * cell (smallest |volume|, ties to the lower block) wins. A coarse box with a finer box inside,
 * the coarse one's overlap NOT blanked, renders as the coarse box with the overlap cut out
 * (IBLANK 0) plus the fine box; a blanked overset pair with a fringe (both active there) counts
 * the medium once; three nested blocks; a fine block sticking out of the coarse one, seen from
 * either side; equal cells go to the lower block; and the cut-out image differs from the
 * coarse-only one (the fine block's field is different: the comparison can fail). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "cvr.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "support/testutil.h"
TU_STARTS_THREADS; /* the oracle's threads (testutil.h T3) */

/* the blocks' fields: each block its own, so that which block wins shows in the image */
static double field(int f, const double p[3])
{
    switch (f) {
    case 0: return 0.2 + 0.5 * p[0] + 0.3 * p[1] - 0.2 * p[2];
    case 1: return 1.4 - 0.6 * p[0] + 0.4 * p[2] + 0.8 * p[0] * p[1];
    case 2: return 0.6 + 0.9 * p[1] * p[2];
    default: return 0.1 + p[0] * p[0];
    }
}

/* A box block of n[0] x n[1] x n[2] points spanning lo .. hi, field f, and (when hole_lo is not
 * NULL) the cells of index hole_lo[a] .. hole_hi[a] (inclusive, per axis) cut out: IBLANK 0 at
 * the points strictly inside that cell range, hidden cells where no point is strictly inside. */
static cvr_grid *box(const int n[3], const double lo[3], const double hi[3], int f, const int *hole_lo,
                     const int *hole_hi)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_create(NULL, n[0], n[1], n[2], &g), CVR_OK);
    double *xyz = cvr_grid_xyz(g), *s = cvr_grid_scalar(g);
    for (int k = 0; k < n[2]; k++)
        for (int j = 0; j < n[1]; j++)
            for (int i = 0; i < n[0]; i++) {
                size_t p = (size_t)i + (size_t)n[0] * ((size_t)j + (size_t)n[1] * (size_t)k);
                int ijk[3] = {i, j, k};
                for (int a = 0; a < 3; a++) xyz[3 * p + a] = lo[a] + (hi[a] - lo[a]) * ijk[a] / (n[a] - 1);
                s[p] = field(f, xyz + 3 * p);
            }
    cvr_grid_set_scalar_name(g, "s");
    if (hole_lo) {
        uint8_t *hid = NULL;
        assert_int_equal(cvr_grid_enable_cell_hidden(NULL, g, &hid), CVR_OK);
        int32_t *ib = NULL;
        assert_int_equal(cvr_grid_enable_iblank(NULL, g, &ib), CVR_OK);
        for (int k = hole_lo[2]; k <= hole_hi[2]; k++)
            for (int j = hole_lo[1]; j <= hole_hi[1]; j++)
                for (int i = hole_lo[0]; i <= hole_hi[0]; i++)
                    hid[(size_t)i + (size_t)(n[0] - 1) * ((size_t)j + (size_t)(n[1] - 1) * (size_t)k)] = 1;
        /* the points inside the hole (not on its boundary) get IBLANK 0, as an overset hole cut */
        for (int k = hole_lo[2] + 1; k <= hole_hi[2]; k++)
            for (int j = hole_lo[1] + 1; j <= hole_hi[1]; j++)
                for (int i = hole_lo[0] + 1; i <= hole_hi[0]; i++)
                    ib[(size_t)i + (size_t)n[0] * ((size_t)j + (size_t)n[1] * (size_t)k)] = 0;
    }
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    return g;
}

static cvr_multiblock *mb_of(cvr_grid *a, cvr_grid *b, cvr_grid *c)
{
    cvr_multiblock *mb = NULL;
    assert_int_equal(cvr_multiblock_create(NULL, &mb), CVR_OK);
    assert_int_equal(cvr_multiblock_add(NULL, mb, a), CVR_OK);
    if (b) assert_int_equal(cvr_multiblock_add(NULL, mb, b), CVR_OK);
    if (c) assert_int_equal(cvr_multiblock_add(NULL, mb, c), CVR_OK);
    return mb;
}

typedef struct view {
    double az, el, fov;
} view;

/* views from opposite sides (rays enter the overlap from either side), oblique, on an axis and a
 * few degrees off one, orthographic and perspective. (Exactly along -x, at 180, 0, rays lie in the
 * cells' diagonal planes: the walk's crossing points there are ill-conditioned (R9 of raycast.c),
 * a fine and a coarse block's differ, and the fringe test below differs from the single box by
 * 4e-6 RMSE on the pixels of that diagonal, as two different single grids would.) */
static const view views[] = {{30, 20, 0}, {210, -20, 0}, {0, 0, 0}, {177, 3, 0}, {-60, 35, 40}, {120, -30, 40}};
#define NVIEWS ((int)(sizeof views / sizeof views[0]))

enum { W = 20, H = 18 };

/* An absolute transfer function over 0 .. 2 (every field above lies in it), breakpoints inside */
static cvr_tf *tf_abs(void)
{
    const cvr_tf_point p[] = {{0.0, 0.1, 0.2, 0.9, 0.5}, {0.7, 0.2, 0.9, 0.3, 2.0}, {1.3, 0.9, 0.4, 0.1, 1.0},
                              {2.0, 1.0, 0.1, 0.1, 3.0}};
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create(NULL, p, 4, 0, &tf), CVR_OK);
    return tf;
}

/* The multi-block oracle's image of mb in view v (bounds of the unit box [0,1]^3), doubles. */
static double *render(const cvr_multiblock *mb, const view *v)
{
    cvr_tf *tf = tf_abs();
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = W, vp.height = H, vp.azimuth = v->az, vp.elevation = v->el, vp.fov = v->fov;
    double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    cvr_camera cam;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &cam), CVR_OK);
    cvr_raycast_opts o = CVR_RAYCAST_OPTS_INIT;
    o.unit_distance = 0.25;
    o.threads = 2;
    size_t n = (size_t)W * H * 4;
    double *img = malloc(n * sizeof *img);
    assert_non_null(img);
    cvr_raycast_stats st;
    assert_int_equal(cvr_multiblock_raycast_render_f64(NULL, mb, tf, &cam, &o, img, n, &st), CVR_OK);
    assert_int_equal(st.lost, 0);
    assert_true(st.rays_hit > 0);
    cvr_tf_destroy(tf);
    return img;
}

/* RMSE over every RGBA value of the two multi-block images, view by view; the largest. */
static double max_rmse(const cvr_multiblock *a, const cvr_multiblock *b)
{
    double worst = 0.0;
    for (int v = 0; v < NVIEWS; v++) {
        double *x = render(a, &views[v]), *y = render(b, &views[v]), sum = 0.0, lit = 0.0;
        size_t n = (size_t)W * H * 4;
        for (size_t i = 0; i < n; i++) {
            sum += (x[i] - y[i]) * (x[i] - y[i]);
            lit += x[i];
        }
        assert_true(lit > 0.01 * (double)n); /* the view sees the blocks */
        double r = sqrt(sum / (double)n);
        if (r > worst) worst = r;
        free(x);
        free(y);
    }
    return worst;
}

static const int n5[3] = {5, 5, 5};
static const double unit_lo[3] = {0, 0, 0}, unit_hi[3] = {1, 1, 1};
static const double mid_lo[3] = {0.25, 0.25, 0.25}, mid_hi[3] = {0.75, 0.75, 0.75};
static const int hole_lo[3] = {1, 1, 1}, hole_hi[3] = {2, 2, 2}; /* cells 1..2: [0.25, 0.75] */

/* A coarse box (h = 0.25) and a fine one (h = 0.0625) in its middle, the coarse one's overlap
 * active: the same image as the coarse box with the overlap cut out plus the fine box, either
 * block first; not the coarse box's own image. */
static void test_finer_cell_wins(void **state)
{
    (void)state;
    const int n9[3] = {9, 9, 9};
    cvr_multiblock *over = mb_of(box(n5, unit_lo, unit_hi, 0, NULL, NULL), box(n9, mid_lo, mid_hi, 1, NULL, NULL), NULL);
    cvr_multiblock *flip = mb_of(box(n9, mid_lo, mid_hi, 1, NULL, NULL), box(n5, unit_lo, unit_hi, 0, NULL, NULL), NULL);
    cvr_multiblock *cut = mb_of(box(n5, unit_lo, unit_hi, 0, hole_lo, hole_hi), box(n9, mid_lo, mid_hi, 1, NULL, NULL), NULL);
    cvr_multiblock *coarse = mb_of(box(n5, unit_lo, unit_hi, 0, NULL, NULL), NULL, NULL);
    double e1 = max_rmse(over, cut), e2 = max_rmse(flip, cut), e3 = max_rmse(over, coarse);
    print_message("finer wins: overset vs cut out %.3g, fine block first %.3g; vs the coarse box alone %.3g\n", e1, e2,
                  e3);
    assert_true(e1 <= 1e-12);
    assert_true(e2 <= 1e-12);
    assert_true(e3 > 1e-3); /* the fine block's field shows: the rule chose it */
    cvr_multiblock_destroy(over);
    cvr_multiblock_destroy(flip);
    cvr_multiblock_destroy(cut);
    cvr_multiblock_destroy(coarse);
}

/* A blanked overset pair: the coarse box's hole (IBLANK 0) is [0.25, 0.75]^3, the fine box
 * spans [0.125, 0.875]^3, so a fringe half a coarse cell thick is active in
 * both. With one linear field in both blocks the medium counted once is the coarse box's own
 * image (to rounding): counting the fringe twice would not be. */
static void test_blanked_pair_fringe(void **state)
{
    (void)state;
    const int n7[3] = {7, 7, 7};
    const double f_lo[3] = {0.125, 0.125, 0.125}, f_hi[3] = {0.875, 0.875, 0.875};
    cvr_multiblock *pair = mb_of(box(n5, unit_lo, unit_hi, 0, hole_lo, hole_hi), box(n7, f_lo, f_hi, 0, NULL, NULL), NULL);
    cvr_multiblock *whole = mb_of(box(n5, unit_lo, unit_hi, 0, NULL, NULL), NULL, NULL);
    double e = max_rmse(pair, whole);
    print_message("blanked pair with a fringe vs the single box (linear field): %.3g\n", e);
    assert_true(e <= 1e-12);
    cvr_multiblock_destroy(pair);
    cvr_multiblock_destroy(whole);
}

/* Three nested blocks (h = 0.25, 0.125, 0.0625), none blanked: the nest with each block's
 * overlap cut out of the coarser one. */
static void test_three_blocks(void **state)
{
    (void)state;
    const double in_lo[3] = {0.375, 0.375, 0.375}, in_hi[3] = {0.625, 0.625, 0.625};
    cvr_multiblock *over = mb_of(box(n5, unit_lo, unit_hi, 0, NULL, NULL), box(n5, in_lo, in_hi, 2, NULL, NULL),
                                 box(n5, mid_lo, mid_hi, 1, NULL, NULL));
    cvr_multiblock *cut = mb_of(box(n5, unit_lo, unit_hi, 0, hole_lo, hole_hi), box(n5, in_lo, in_hi, 2, NULL, NULL),
                                box(n5, mid_lo, mid_hi, 1, hole_lo, hole_hi));
    double e = max_rmse(over, cut);
    print_message("three nested blocks vs cut out: %.3g\n", e);
    assert_true(e <= 1e-12);
    cvr_multiblock_destroy(over);
    cvr_multiblock_destroy(cut);
}

/* A fine block sticking out of the coarse one (x from 0.5 to 1.5): rays enter the overlap from
 * the coarse side and from the fine side. */
static void test_partial_overlap(void **state)
{
    (void)state;
    const int nf[3] = {9, 5, 5};
    const double f_lo[3] = {0.5, 0.25, 0.25}, f_hi[3] = {1.5, 0.75, 0.75};
    const int h_lo[3] = {2, 1, 1}, h_hi[3] = {3, 2, 2}; /* the coarse cells in [0.5, 1] x [0.25, 0.75]^2 */
    cvr_multiblock *over = mb_of(box(n5, unit_lo, unit_hi, 0, NULL, NULL), box(nf, f_lo, f_hi, 3, NULL, NULL), NULL);
    cvr_multiblock *cut = mb_of(box(n5, unit_lo, unit_hi, 0, h_lo, h_hi), box(nf, f_lo, f_hi, 3, NULL, NULL), NULL);
    double e = max_rmse(over, cut);
    print_message("partial overlap vs cut out: %.3g\n", e);
    assert_true(e <= 1e-12);
    cvr_multiblock_destroy(over);
    cvr_multiblock_destroy(cut);
}

/* Equal cells (the same box twice, different fields): the lower block wins everywhere. */
static void test_tie_lower_block(void **state)
{
    (void)state;
    cvr_multiblock *ab = mb_of(box(n5, unit_lo, unit_hi, 0, NULL, NULL), box(n5, unit_lo, unit_hi, 1, NULL, NULL), NULL);
    cvr_multiblock *ba = mb_of(box(n5, unit_lo, unit_hi, 1, NULL, NULL), box(n5, unit_lo, unit_hi, 0, NULL, NULL), NULL);
    cvr_multiblock *a = mb_of(box(n5, unit_lo, unit_hi, 0, NULL, NULL), NULL, NULL);
    cvr_multiblock *b = mb_of(box(n5, unit_lo, unit_hi, 1, NULL, NULL), NULL, NULL);
    double e1 = max_rmse(ab, a), e2 = max_rmse(ba, b), e3 = max_rmse(a, b);
    print_message("ties: %.3g %.3g (the two fields differ by %.3g)\n", e1, e2, e3);
    assert_true(e1 <= 1e-12);
    assert_true(e2 <= 1e-12);
    assert_true(e3 > 1e-3);
    cvr_multiblock_destroy(ab);
    cvr_multiblock_destroy(ba);
    cvr_multiblock_destroy(a);
    cvr_multiblock_destroy(b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_finer_cell_wins),  cmocka_unit_test(test_blanked_pair_fringe),
        cmocka_unit_test(test_three_blocks),     cmocka_unit_test(test_partial_overlap),
        cmocka_unit_test(test_tie_lower_block),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
