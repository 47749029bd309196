/* test_order_twisted.c — BFS+DFS across twisted shared faces (issue 27 item 1): a face whose two
 * triangles (the oracle's split) face opposite sides is crossed A-to-B by some pixel rays and
 * B-to-A by others, so no order of the two cells is right for every ray; rule O4 orders them by
 * the sign of the face's vector area, which is right for the larger part. Checked with the ray
 * check (cvr_order_verify_rays, no code shared with the order) on two cells with one twisted face
 * over many views, and on warped:9x9x9 at the views where side-0 faces left 24-987 violations. */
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

#define TWIST 0.3 /* x offset of the shared face's corners (1,1,0) and (1,0,1) */

/* Two cells along x: A (i = 0) widens from the shared face x = 1 to a 7 x 7 face at x = -3, so
 * that from the views below its corners are the farthest and a search that leaves the face
 * unconstrained starts from A, drawing A first whatever the face shows; B (i = 1) is a unit
 * cube. The shared face has its corners P10 = (1,1,0) and P01 = (1,0,1) moved by +TWIST in x: a
 * twisted (non-planar) face. Scalar x. */
static cvr_grid *twisted_pair(void)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_create(NULL, 3, 2, 2, &g), CVR_OK);
    double *x = cvr_grid_xyz(g), *s = cvr_grid_scalar(g);
    for (int k = 0; k < 2; k++)
        for (int j = 0; j < 2; j++)
            for (int i = 0; i < 3; i++) {
                double *p = x + 3 * (i + 3 * (j + 2 * k));
                p[0] = i + (i == 1 && j != k ? TWIST : 0.0);
                p[1] = j;
                p[2] = k;
                if (i == 0) { /* cell A widens away from the face: its corners are the farthest */
                    p[0] = -3.0;
                    p[1] = j ? 4.0 : -3.0;
                    p[2] = k ? 4.0 : -3.0;
                }
                s[i + 3 * (j + 2 * k)] = p[0];
            }
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    return g;
}

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static cvr_order_ray_report rays(const cvr_grid *g, const cvr_camera *cam, const cvr_tf *tf, const uint32_t *cells,
                                 size_t n)
{
    cvr_order_ray_opts op = {0.5, 1.0, 1.0};
    cvr_order_ray_report r;
    assert_int_equal(cvr_order_verify_rays(NULL, g, cam, tf, &op, cells, n, &r), CVR_OK);
    return r;
}

static void fit(const cvr_grid *g, double az, double el, int size, cvr_camera *cam)
{
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = vp.height = size;
    vp.azimuth = az;
    vp.elevation = el;
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, cam), CVR_OK);
}

/* Over 108 views, where the twisted face is seen from both sides (its triangles' facings, found
 * here from the geometry, differ in sign) and the larger part clearly wins, BFS+DFS violates
 * fewer ray pairs than the other order of the two cells; where it is seen from one side, none. */
static void test_twisted_pair(void **state)
{
    (void)state;
    cvr_grid *g = twisted_pair();
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
    double smin, smax;
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    cvr_order *o = NULL;
    assert_int_equal(cvr_order_create(NULL, g, &o), CVR_OK);
    /* the oracle's triangles of the face (diagonal (1,0,0)-(1,1,1)) and their normals, +x-ward */
    const double n1[3] = {1.0, -TWIST, TWIST}, n2[3] = {1.0, TWIST, -TWIST};
    int folded = 0, plain = 0;
    for (int e = -75; e <= 75; e += 30)
        for (int a = 0; a < 360; a += 20) {
            cvr_camera cam;
            fit(g, a + 3.0, e + 1.0, 128, &cam);
            double f1 = dot3(n1, cam.back), f2 = dot3(n2, cam.back);
            assert_int_equal(cvr_order_compute(o, &cam, CVR_ORDER_BFSDFS, NULL), CVR_OK);
            size_t n;
            const uint32_t *cells = cvr_order_cells(o, &n);
            assert_int_equal(n, 2);
            uint32_t rev[2] = {cells[1], cells[0]};
            cvr_order_ray_report r = rays(g, &cam, tf, cells, n), q = rays(g, &cam, tf, rev, n);
            assert_int_equal(r.pairs_checked, q.pairs_checked);
            if (f1 * f2 < 0.0) {
                if (fabs(f1 + f2) < 0.5 * fmax(fabs(f1), fabs(f2))) continue; /* nearly balanced */
                folded++;
                if (!(r.violations < q.violations))
                    print_message("az %d el %d: facings %.3f %.3f, violations %llu, reversed %llu\n", a + 3, e + 1, f1,
                                  f2, (unsigned long long)r.violations, (unsigned long long)q.violations);
                assert_true(q.violations > 0);
                assert_true(r.violations < q.violations);
            } else {
                plain++;
                assert_int_equal(r.violations, 0);
            }
        }
    print_message("twisted face: %d views seen from both sides, %d from one\n", folded, plain);
    assert_true(folded >= 20);
    assert_true(plain >= 50);
    cvr_order_destroy(o);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
}

/* warped:9x9x9, 256 x 256: with twisted faces constraining nothing (side 0) BFS+DFS violated 445,
 * 987 and 24 ray pairs at 275/22, 0/0 and 90/45; by vector area 79, 246 and 0, and none at 30/20
 * and 150/-30, as before. */
static void test_warped_views(void **state)
{
    (void)state;
    const double views[5][2] = {{30, 20}, {275, 22}, {0, 0}, {90, 45}, {150, -30}};
    const uint64_t most[5] = {0, 100, 300, 0, 0};
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, "warped:9x9x9", &g), CVR_OK);
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
    double smin, smax;
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    cvr_order *o = NULL;
    assert_int_equal(cvr_order_create(NULL, g, &o), CVR_OK);
    for (int v = 0; v < 5; v++) {
        cvr_camera cam;
        fit(g, views[v][0], views[v][1], 256, &cam);
        assert_int_equal(cvr_order_compute(o, &cam, CVR_ORDER_BFSDFS, NULL), CVR_OK);
        assert_int_equal(cvr_order_cycles(o, NULL, 0), 0);
        size_t n;
        const uint32_t *cells = cvr_order_cells(o, &n);
        cvr_order_ray_report r = rays(g, &cam, tf, cells, n);
        print_message("warped:9x9x9 %g/%g: %llu of %llu pairs violated\n", views[v][0], views[v][1],
                      (unsigned long long)r.violations, (unsigned long long)r.pairs_checked);
        assert_true(r.pairs_checked > 500000);
        assert_true(r.violations <= most[v]);
    }
    cvr_order_destroy(o);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_twisted_pair),
        cmocka_unit_test(test_warped_views),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
