/* test_synthetic.c — the named synthetic grids: sizes, analytic scalars, summed cell volumes
 * against the exact volumes (box, warped, graded: 1; ogrid: polygonal annulus and pi(r1^2-r0^2)h),
 * the warp's boundary sliding within the cube faces (S5), the ogrid seam (S2), graded spacing
 * (S1) and the designed degeneracy counts (S3, S4). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "cvr.h"

#define PI 3.14159265358979323846

static cvr_grid *gen(const char *spec)
{
    cvr_grid *g = NULL;
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_status st = cvr_grid_synthetic(ctx, spec, &g);
    if (st) fprintf(stderr, "%s: %s\n", spec, cvr_ctx_errmsg(ctx));
    assert_int_equal(st, CVR_OK);
    assert_string_equal(cvr_grid_source(g), spec);
    assert_true(cvr_grid_is_finalized(g));
    cvr_ctx_destroy(ctx);
    return g;
}

typedef struct vstats {
    double sum, min, max;
    size_t nonpos, zedge, zface, viol;
} vstats;

static vstats stats(const cvr_grid *g)
{
    vstats s = {0, INFINITY, -INFINITY, 0, 0, 0, 0};
    for (size_t c = 0; c < cvr_grid_num_cells(g); c++) {
        double v = cvr_grid_cell_volume(g, c);
        s.sum += v;
        if (v < s.min) s.min = v;
        if (v > s.max) s.max = v;
        if (!(v > 0)) s.nonpos++;
        cvr_cell_degeneracy d;
        cvr_grid_cell_degeneracy(g, c, &d);
        s.zedge += d.zero_edges > 0;
        s.zface += d.zero_faces > 0;
        s.viol += d.violates != 0;
    }
    return s;
}

static void check_scalar(const cvr_grid *g, const char *name)
{
    const double *x = cvr_grid_xyz_const(g), *s = cvr_grid_scalar_const(g);
    for (size_t p = 0; p < cvr_grid_num_points(g); p++) {
        double want;
        assert_int_equal(cvr_synthetic_scalar(name, x[3 * p], x[3 * p + 1], x[3 * p + 2], &want), 0);
        assert_true(s[p] == want);
    }
}

static void check_dims(const cvr_grid *g, int ni, int nj, int nk)
{
    int a, b, c;
    cvr_grid_dims(g, &a, &b, &c);
    assert_int_equal(a, ni);
    assert_int_equal(b, nj);
    assert_int_equal(c, nk);
}

static void test_box(void **state)
{
    (void)state;
    cvr_grid *g = gen("box");
    check_dims(g, 17, 17, 17);
    assert_string_equal(cvr_grid_scalar_name(g), "x");
    vstats s = stats(g);
    assert_true(fabs(s.sum - 1.0) < 1e-12);
    assert_true(fabs(s.max / s.min - 1.0) < 1e-9);
    assert_int_equal(s.nonpos + s.zedge + s.zface + s.viol, 0);
    check_scalar(g, "box");
    const double *x = cvr_grid_xyz_const(g);
    assert_true(x[3 * 16] == 1.0 && x[3 * 17 * 3 + 1] == 3.0 / 16.0);
    double lo, hi;
    cvr_grid_scalar_range(g, &lo, &hi);
    assert_true(lo == 0.0 && hi == 1.0);
    cvr_grid_destroy(g);
    g = gen("box:3x5x4");
    check_dims(g, 3, 5, 4);
    assert_true(fabs(stats(g).sum - cvr_synthetic_volume("box:3x5x4")) < 1e-14);
    cvr_grid_destroy(g);
}

/* Every corner of every cell sees its three edge neighbours right-handed (corner
 * tetrahedra of positive volume): the cell is untangled and locally convex. */
static size_t bad_corners(const cvr_grid *g)
{
    int ni, nj, nk;
    cvr_grid_dims(g, &ni, &nj, &nk);
    const double *x = cvr_grid_xyz_const(g);
    size_t bad = 0;
    for (int k = 0; k < nk - 1; k++)
        for (int j = 0; j < nj - 1; j++)
            for (int i = 0; i < ni - 1; i++)
                for (int c = 0; c < 8; c++) {
                    int d[3] = {c & 1, (c >> 1) & 1, (c >> 2) & 1};
                    const double *p = x + 3 * ((size_t)(i + d[0]) + (size_t)ni * ((size_t)(j + d[1]) + (size_t)nj * (size_t)(k + d[2])));
                    double e[3][3];
                    for (int a = 0; a < 3; a++) {
                        int q[3] = {d[0], d[1], d[2]};
                        q[a] ^= 1;
                        const double *r = x + 3 * ((size_t)(i + q[0]) + (size_t)ni * ((size_t)(j + q[1]) + (size_t)nj * (size_t)(k + q[2])));
                        for (int b = 0; b < 3; b++) e[a][b] = r[b] - p[b];
                    }
                    double det = e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
                                 e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
                                 e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]);
                    if ((d[0] + d[1] + d[2]) & 1) det = -det;
                    bad += !(det > 0);
                }
    return bad;
}

/* S5: the gradient warp keeps every boundary point in its face plane (corners fixed), so
 * the cells tile the unit cube exactly; cells stay right-handed; interior points move. */
static void test_warped(void **state)
{
    (void)state;
    const char *specs[] = {"warped", "warped:5x5x5", "warped:9x7x6", "warped:2x3x2"};
    for (int t = 0; t < 4; t++) {
        cvr_grid *g = gen(specs[t]);
        vstats s = stats(g);
        assert_true(fabs(s.sum - 1.0) < 1e-12);
        assert_true(cvr_synthetic_volume(specs[t]) == 1.0);
        assert_int_equal(s.nonpos + s.zedge + s.zface + s.viol, 0); /* right-handed, no degeneracy */
        assert_int_equal(bad_corners(g), 0);
        if (t == 0) {
            check_dims(g, 17, 17, 17);
            assert_string_equal(cvr_grid_scalar_name(g), "(x+y+z)/3");
            assert_true(s.max / s.min > 3.0); /* really warped */
        }
        check_scalar(g, "warped");
        int ni, nj, nk, n[3];
        size_t moved = 0, interior = 0;
        cvr_grid_dims(g, &ni, &nj, &nk);
        n[0] = ni;
        n[1] = nj;
        n[2] = nk;
        const double *x = cvr_grid_xyz_const(g);
        for (int k = 0; k < nk; k++)
            for (int j = 0; j < nj; j++)
                for (int i = 0; i < ni; i++) {
                    const double *p = x + 3 * ((size_t)i + (size_t)ni * ((size_t)j + (size_t)nj * (size_t)k));
                    int m[3] = {i, j, k}, on = 0;
                    for (int a = 0; a < 3; a++) {
                        assert_true(p[a] >= 0.0 && p[a] <= 1.0);
                        if (m[a] == 0) assert_true(p[a] == 0.0);
                        if (m[a] == n[a] - 1) assert_true(p[a] == 1.0);
                        on += m[a] == 0 || m[a] == n[a] - 1;
                    }
                    if (on == 3) /* corners stay fixed */
                        for (int a = 0; a < 3; a++) assert_true(p[a] == (m[a] ? 1.0 : 0.0));
                    if (!on) {
                        interior++;
                        for (int a = 0; a < 3; a++) {
                            double u = (double)m[a] / (double)(n[a] - 1);
                            if (fabs(p[a] - u) > 1e-9) {
                                moved++;
                                break;
                            }
                        }
                    }
                }
        /* all interior points move, except those on a mid-plane where every cosine product vanishes */
        if (t == 0) assert_true(moved > interior / 2);
        cvr_grid_destroy(g);
    }
}

static void test_ogrid(void **state)
{
    (void)state;
    const char *specs[3] = {"ogrid", "ogrid:5x4x3", "ogrid:3x129x2"};
    for (int t = 0; t < 3; t++) {
        cvr_grid *g = gen(specs[t]);
        int ni, nj, nk;
        cvr_grid_dims(g, &ni, &nj, &nk);
        if (t == 0) check_dims(g, 9, 33, 9);
        /* S2: the seam plane j = nj-1 is bit-identical to j = 0 */
        const double *x = cvr_grid_xyz_const(g);
        for (int k = 0; k < nk; k++)
            for (int i = 0; i < ni; i++) {
                size_t a = (size_t)i + (size_t)ni * (size_t)(nj * k), b = a + (size_t)ni * (size_t)(nj - 1);
                assert_memory_equal(x + 3 * a, x + 3 * b, 3 * sizeof(double));
            }
        vstats s = stats(g);
        assert_int_equal(s.nonpos, 0);
        assert_int_equal(s.zedge + s.zface + s.viol, 0);
        double poly = cvr_synthetic_volume(specs[t]);
        int n = nj - 1;
        assert_true(fabs(poly - n * 0.5 * 0.75 * sin(2 * PI / n)) < 1e-15 * poly);
        assert_true(fabs(s.sum - poly) <= 1e-12 * poly);
        /* against the true annulus: below it, by at most the chord error pi(r1^2-r0^2)h (2pi/n)^2/6 */
        double exact = PI * 0.75;
        assert_true(s.sum < exact);
        assert_true(exact - s.sum <= exact * (2 * PI / n) * (2 * PI / n) / 6.0);
        check_scalar(g, "ogrid");
        /* nonconvex: no point inside the hole */
        for (size_t p = 0; p < cvr_grid_num_points(g); p++)
            assert_true(hypot(x[3 * p], x[3 * p + 1]) > 0.5 - 1e-12);
        cvr_grid_destroy(g);
    }
    cvr_grid *big = gen("ogrid:3x1025x2");
    assert_true(fabs(stats(big).sum - PI * 0.75) < 1e-4);
    cvr_grid_destroy(big);
}

static void test_graded(void **state)
{
    (void)state;
    cvr_grid *g = gen("graded");
    vstats s = stats(g);
    assert_true(fabs(s.sum - 1.0) < 1e-12);
    assert_int_equal(s.nonpos, 0);
    assert_true(fabs(s.max / s.min - 1e4) < 1e-6 * 1e4);
    check_scalar(g, "graded");
    /* S1: geometric spacing along x: constant ratio 100^(1/15), exact ends */
    const double *x = cvr_grid_xyz_const(g);
    assert_true(x[0] == 0.0 && x[3 * 16] == 1.0);
    double q = pow(100.0, 1.0 / 15.0);
    for (int i = 1; i < 16; i++) {
        double h0 = x[3 * i] - x[3 * (i - 1)], h1 = x[3 * (i + 1)] - x[3 * i];
        assert_true(fabs(h1 / h0 - q) < 1e-9);
    }
    cvr_grid_destroy(g);
    g = gen("graded:2x2x2");
    assert_true(fabs(stats(g).sum - 1.0) < 1e-15);
    cvr_grid_destroy(g);
}

static void test_degenerate(void **state)
{
    (void)state;
    const char *specs[3] = {"degenerate", "degenerate:4x4x4", "degenerate:5x6x7"};
    for (int t = 0; t < 3; t++) {
        cvr_grid *g = gen(specs[t]);
        int ni, nj, nk;
        cvr_grid_dims(g, &ni, &nj, &nk);
        vstats s = stats(g);
        size_t wedge = (size_t)(nj - 1) * (size_t)(nk - 1);
        assert_int_equal(s.zedge, wedge + 5);
        assert_int_equal(s.zface, wedge + 2);
        assert_int_equal(s.viol, 0);
        assert_int_equal(s.nonpos, 0);
        check_scalar(g, "degenerate");
        /* S3: the tetrahedron */
        size_t tc = cvr_grid_cell_index(g, ni - 2, nj - 2, nk - 2);
        cvr_cell_degeneracy d;
        cvr_grid_cell_degeneracy(g, tc, &d);
        assert_int_equal(d.zero_edges, 4);
        assert_int_equal(d.zero_faces, 2);
        /* its volume is the tetrahedron's: det[B-A, C-A, D-A]/6 */
        size_t pts[8];
        cvr_grid_cell_points(g, tc, pts);
        const double *x = cvr_grid_xyz_const(g);
        const double *A = x + 3 * pts[0], *B = x + 3 * pts[2], *C = x + 3 * pts[4], *D = x + 3 * pts[5];
        double u[3], v[3], w[3];
        for (int a = 0; a < 3; a++) u[a] = B[a] - A[a], v[a] = C[a] - A[a], w[a] = D[a] - A[a];
        double det = u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
                     u[2] * (v[0] * w[1] - v[1] * w[0]);
        assert_true(fabs(cvr_grid_cell_volume(g, tc) - det / 6.0) < 1e-15);
        /* the prisms on i = 0 */
        for (int k = 0; k < nk - 1; k++)
            for (int j = 0; j < nj - 1; j++) {
                cvr_grid_cell_degeneracy(g, cvr_grid_cell_index(g, 0, j, k), &d);
                assert_int_equal(d.zero_edges, 2);
                assert_int_equal(d.zero_faces, 1);
            }
        cvr_grid_destroy(g);
    }
}

static void test_degenerate_bad(void **state)
{
    (void)state;
    cvr_grid *g = gen("degenerate-bad");
    vstats s = stats(g);
    assert_int_equal(s.zedge, 7);
    assert_int_equal(s.zface, 4);
    assert_int_equal(s.viol, 2);
    check_scalar(g, "degenerate-bad");
    cvr_cell_degeneracy d;
    size_t flat = cvr_grid_cell_index(g, 7, 0, 0), pyr = cvr_grid_cell_index(g, 0, 7, 7);
    assert_true(cvr_grid_cell_volume(g, flat) == 0.0);
    cvr_grid_cell_degeneracy(g, flat, &d);
    assert_int_equal(d.zero_edges, 4);
    assert_int_equal(d.zero_faces, 4);
    assert_int_equal(d.violates, 1);
    cvr_grid_cell_degeneracy(g, pyr, &d);
    assert_int_equal(d.zero_edges, 4);
    assert_int_equal(d.zero_faces, 1);
    assert_int_equal(d.violates, 1);
    assert_true(fabs(cvr_grid_cell_volume(g, pyr) - 1.0 / (3.0 * 512.0)) < 1e-15); /* pyramid: base h^2, height h */
    assert_true(cvr_synthetic_volume("degenerate-bad") < 0);
    cvr_grid_destroy(g);
}

static void test_errors(void **state)
{
    (void)state;
    cvr_ctx *ctx;
    cvr_grid *g = (cvr_grid *)1;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(cvr_grid_synthetic(ctx, "sphere", &g), CVR_ERR_ARG);
    assert_null(g);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "ogrid"));
    assert_int_equal(cvr_grid_synthetic(ctx, NULL, &g), CVR_ERR_ARG);
    assert_int_equal(cvr_grid_synthetic(ctx, "box", NULL), CVR_ERR_ARG);
    const char *bad_arg[] = {"box:3x3", "box:3x3x", "box:3x3x3x", "box:3x3x3junk", "box:", "box:ax3x3", "box:-3x3x3",
                             "boxx", "bo"};
    for (size_t i = 0; i < sizeof bad_arg / sizeof bad_arg[0]; i++)
        assert_int_equal(cvr_grid_synthetic(ctx, bad_arg[i], &g), CVR_ERR_ARG);
    const char *bad_dims[] = {"box:1x3x3", "box:3x0x3", "ogrid:4x3x4", "degenerate:3x4x4", "degenerate-bad:4x4x3",
                              "box:100000x100000x100000", "box:99999999999999x2x2"};
    for (size_t i = 0; i < sizeof bad_dims / sizeof bad_dims[0]; i++)
        assert_int_equal(cvr_grid_synthetic(ctx, bad_dims[i], &g), CVR_ERR_DIMS);
    double v;
    assert_int_equal(cvr_synthetic_scalar("nope", 0, 0, 0, &v), -1);
    assert_int_equal(cvr_synthetic_scalar(NULL, 0, 0, 0, &v), -1);
    assert_true(cvr_synthetic_volume("nope") < 0);
    assert_true(cvr_synthetic_volume("box:1x1x1") < 0);
    assert_non_null(strstr(cvr_synthetic_names(), "degenerate-bad"));
    cvr_ctx_destroy(ctx);
}

static void test_deterministic(void **state)
{
    (void)state;
    const char *names[] = {"box:5x4x3", "warped:6x5x4", "ogrid:4x9x3", "graded:5x5x5", "degenerate:4x5x6",
                           "degenerate-bad:5x4x4"};
    for (size_t n = 0; n < sizeof names / sizeof names[0]; n++) {
        cvr_grid *a = gen(names[n]), *b = gen(names[n]);
        assert_memory_equal(cvr_grid_xyz_const(a), cvr_grid_xyz_const(b), 3 * cvr_grid_num_points(a) * sizeof(double));
        cvr_grid_destroy(a);
        cvr_grid_destroy(b);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_box),        cmocka_unit_test(test_warped),
        cmocka_unit_test(test_ogrid),      cmocka_unit_test(test_graded),
        cmocka_unit_test(test_degenerate), cmocka_unit_test(test_degenerate_bad),
        cmocka_unit_test(test_errors),     cmocka_unit_test(test_deterministic),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
