/* test_grid.c — the grid layer: creation, index arithmetic, neighbours, face orientation,
 * volume (V1), degeneracy classification (D1, D2; paper §2.4), finalize (blank mask,
 * per-cell ranges, non-finite input), Q attachment and the scalar functions (Q1, Q2). */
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

static cvr_grid *make(int ni, int nj, int nk)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_create(NULL, ni, nj, nk, &g), CVR_OK);
    return g;
}

/* Unit-spaced box grid with scalar = i + 10 j + 100 k. */
static cvr_grid *make_box(int ni, int nj, int nk)
{
    cvr_grid *g = make(ni, nj, nk);
    double *x = cvr_grid_xyz(g), *s = cvr_grid_scalar(g);
    size_t p = 0;
    for (int k = 0; k < nk; k++)
        for (int j = 0; j < nj; j++)
            for (int i = 0; i < ni; i++, p++) {
                x[3 * p] = i, x[3 * p + 1] = j, x[3 * p + 2] = k;
                s[p] = i + 10 * j + 100 * k;
            }
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    return g;
}

/* One cell with corners given as 8 points in corner order. */
static cvr_grid *one_cell(double c[8][3])
{
    cvr_grid *g = make(2, 2, 2);
    memcpy(cvr_grid_xyz(g), c, 8 * 3 * sizeof(double));
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    return g;
}

static void unit_cube(double c[8][3])
{
    for (int n = 0; n < 8; n++) c[n][0] = n & 1, c[n][1] = (n >> 1) & 1, c[n][2] = (n >> 2) & 1;
}

static void test_create_errors(void **state)
{
    (void)state;
    cvr_ctx *ctx;
    cvr_grid *g = (cvr_grid *)1;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(cvr_grid_create(ctx, 1, 5, 5, &g), CVR_ERR_DIMS);
    assert_null(g);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "at least 2"));
    assert_int_equal(cvr_grid_create(ctx, 5, 0, 5, &g), CVR_ERR_DIMS);
    assert_int_equal(cvr_grid_create(ctx, 5, 5, -3, &g), CVR_ERR_DIMS);
    assert_int_equal(cvr_grid_create(ctx, 100000, 100000, 100000, &g), CVR_ERR_DIMS);
    assert_int_equal(cvr_grid_create(ctx, 2147483647, 2147483647, 2147483647, &g), CVR_ERR_DIMS);
    assert_int_equal(cvr_grid_create(ctx, 2, 2, 2, NULL), CVR_ERR_ARG);
    cvr_grid_destroy(NULL);
    cvr_ctx_destroy(ctx);
}

static void test_indexing(void **state)
{
    (void)state;
    cvr_grid *g = make_box(3, 4, 5);
    int ni, nj, nk;
    cvr_grid_dims(g, &ni, &nj, &nk);
    assert_int_equal(ni * 100 + nj * 10 + nk, 345);
    assert_int_equal(cvr_grid_num_points(g), 60);
    assert_int_equal(cvr_grid_num_cells(g), 2 * 3 * 4);
    assert_true(cvr_grid_is_finalized(g));
    size_t c = 0;
    for (int k = 0; k < 4; k++)
        for (int j = 0; j < 3; j++)
            for (int i = 0; i < 2; i++, c++) {
                assert_int_equal(cvr_grid_cell_index(g, i, j, k), c);
                int a, b, d;
                cvr_grid_cell_ijk(g, c, &a, &b, &d);
                assert_int_equal(a, i);
                assert_int_equal(b, j);
                assert_int_equal(d, k);
                size_t pts[8];
                cvr_grid_cell_points(g, c, pts);
                const double *x = cvr_grid_xyz_const(g);
                for (int n = 0; n < 8; n++) {
                    assert_true(x[3 * pts[n]] == i + (n & 1));
                    assert_true(x[3 * pts[n] + 1] == j + ((n >> 1) & 1));
                    assert_true(x[3 * pts[n] + 2] == k + ((n >> 2) & 1));
                }
                /* per-cell scalar range: min at corner 0, max at corner 7 */
                double lo, hi;
                cvr_grid_cell_range(g, c, &lo, &hi);
                assert_true(lo == i + 10 * j + 100 * k);
                assert_true(hi == lo + 111);
                assert_int_equal(cvr_grid_cell_blanked(g, c), 0);
            }
    double lo3[3], hi3[3], smin, smax;
    cvr_grid_bounds(g, lo3, hi3);
    assert_true(lo3[0] == 0 && lo3[1] == 0 && lo3[2] == 0 && hi3[0] == 2 && hi3[1] == 3 && hi3[2] == 4);
    cvr_grid_scalar_range(g, &smin, &smax);
    assert_true(smin == 0 && smax == 2 + 30 + 400);
    cvr_grid_destroy(g);
}

static void test_neighbors(void **state)
{
    (void)state;
    cvr_grid *g = make_box(4, 3, 5);
    size_t nc = cvr_grid_num_cells(g);
    int boundary = 0;
    for (size_t c = 0; c < nc; c++) {
        int ijk[3];
        cvr_grid_cell_ijk(g, c, &ijk[0], &ijk[1], &ijk[2]);
        const int lim[3] = {3, 2, 4};
        for (int f = 0; f < 6; f++) {
            ptrdiff_t nb = cvr_grid_cell_neighbor(g, c, f);
            int axis = f / 2, dir = (f & 1) ? 1 : -1;
            int want = ijk[axis] + dir;
            if (want < 0 || want >= lim[axis]) {
                assert_int_equal(nb, -1);
                boundary++;
                continue;
            }
            assert_true(nb >= 0 && (size_t)nb < nc);
            int n3[3];
            cvr_grid_cell_ijk(g, (size_t)nb, &n3[0], &n3[1], &n3[2]);
            for (int a = 0; a < 3; a++) assert_int_equal(n3[a], a == axis ? want : ijk[a]);
            assert_int_equal(cvr_grid_cell_neighbor(g, (size_t)nb, f ^ 1), (ptrdiff_t)c);
        }
        assert_int_equal(cvr_grid_cell_neighbor(g, c, 6), -1);
    }
    assert_int_equal(boundary, 2 * (2 * 4 + 3 * 4 + 3 * 2)); /* boundary faces of a 3x2x4 block */
    cvr_grid_destroy(g);
}

static void test_face_orientation(void **state)
{
    (void)state;
    double c[8][3];
    unit_cube(c);
    for (int f = 0; f < 6; f++) {
        int k[4];
        cvr_grid_face_corners(f, k);
        int axis = f / 2, side = f & 1;
        for (int n = 0; n < 4; n++) assert_true(c[k[n]][axis] == side); /* the face lies on its plane */
        /* every consecutive triple turns the same way, with the normal pointing outward */
        for (int n = 0; n < 4; n++) {
            const double *a = c[k[n]], *b = c[k[(n + 1) % 4]], *e = c[k[(n + 2) % 4]];
            double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {e[0] - b[0], e[1] - b[1], e[2] - b[2]};
            double nrm[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
            double out = side ? 1.0 : -1.0;
            assert_true(nrm[axis] * out > 0.5);
        }
    }
}

static void test_volume(void **state)
{
    (void)state;
    double c[8][3];
    unit_cube(c);
    cvr_grid *g = one_cell(c);
    assert_true(cvr_grid_cell_volume(g, 0) == 1.0);
    cvr_grid_destroy(g);
    /* V1: a general parallelepiped p0 + a e1 + b e2 + c e3: volume det[e1 e2 e3] */
    const double e1[3] = {1.5, 0.25, -0.125}, e2[3] = {-0.3, 2.0, 0.4}, e3[3] = {0.2, -0.7, 3.25};
    const double o[3] = {10.0, -4.0, 7.5};
    for (int n = 0; n < 8; n++)
        for (int a = 0; a < 3; a++) c[n][a] = o[a] + (n & 1) * e1[a] + ((n >> 1) & 1) * e2[a] + ((n >> 2) & 1) * e3[a];
    double det = e1[0] * (e2[1] * e3[2] - e2[2] * e3[1]) - e1[1] * (e2[0] * e3[2] - e2[2] * e3[0]) +
                 e1[2] * (e2[0] * e3[1] - e2[1] * e3[0]);
    g = one_cell(c);
    assert_true(fabs(cvr_grid_cell_volume(g, 0) - det) <= 1e-13 * fabs(det));
    cvr_grid_destroy(g);
    /* mirrored (left-handed) cell: negative volume */
    for (int n = 0; n < 8; n++) c[n][0] = -c[n][0];
    g = one_cell(c);
    assert_true(fabs(cvr_grid_cell_volume(g, 0) + det) <= 1e-13 * fabs(det));
    cvr_grid_destroy(g);
    /* conforming: a box grid with a perturbed interior point keeps the total volume */
    cvr_grid *b = make_box(3, 3, 3);
    double *x = cvr_grid_xyz(b);
    x[3 * 13] += 0.31, x[3 * 13 + 1] -= 0.17, x[3 * 13 + 2] += 0.23; /* point (1,1,1) */
    double sum = 0;
    for (size_t k = 0; k < cvr_grid_num_cells(b); k++) sum += cvr_grid_cell_volume(b, k);
    assert_true(fabs(sum - 8.0) < 1e-13);
    cvr_grid_destroy(b);
}

static void collapse(double c[8][3], int to, int from) { memcpy(c[from], c[to], sizeof c[to]); }

static void classify(double c[8][3], int edges, int faces, int violates)
{
    cvr_grid *g = one_cell(c);
    cvr_cell_degeneracy d;
    cvr_grid_cell_degeneracy(g, 0, &d);
    assert_int_equal(d.zero_edges, edges);
    assert_int_equal(d.zero_faces, faces);
    assert_int_equal(d.violates, violates);
    cvr_grid_destroy(g);
}

static void test_degeneracy(void **state)
{
    (void)state;
    double c[8][3];
    unit_cube(c);
    classify(c, 0, 0, 0);
    /* D2: one zero-length edge: 1 edge, no face collapses */
    unit_cube(c);
    collapse(c, 4, 5);
    classify(c, 1, 0, 0);
    /* prism: edges 4-5 and 6-7 (parallel, on the +k face): face +k has zero area (D1) */
    unit_cube(c);
    collapse(c, 4, 5);
    collapse(c, 6, 7);
    classify(c, 2, 1, 0);
    /* tetrahedron: pairs 0-1, 2-3, 4-6, 5-7; zero faces -k and +k are opposite */
    unit_cube(c);
    collapse(c, 0, 1);
    collapse(c, 2, 3);
    collapse(c, 4, 6);
    collapse(c, 5, 7);
    classify(c, 4, 2, 0);
    /* pyramid: the +k face shrinks to a point: zero edges meet at corners (assumption 1) */
    unit_cube(c);
    for (int n = 4; n < 8; n++) c[n][0] = 0.5, c[n][1] = 0.5;
    classify(c, 4, 1, 1);
    /* two adjacent zero edges only (0-1 and 0-2 meet at corner 0) */
    unit_cube(c);
    collapse(c, 0, 1);
    collapse(c, 0, 2);
    classify(c, 2, 1, 1); /* and the -k face (0,2,3,1) becomes a segment */
    /* flat: all four i edges zero; faces -j,+j,-k,+k zero, adjacent (assumption 2) */
    unit_cube(c);
    collapse(c, 0, 1);
    collapse(c, 2, 3);
    collapse(c, 4, 5);
    collapse(c, 6, 7);
    classify(c, 4, 4, 1);
    /* D1: a face with distinct but collinear points has zero area */
    unit_cube(c);
    c[5][0] = 0.5, c[5][1] = 0.0, c[5][2] = 0.0;
    c[4][0] = 0.25, c[4][1] = 0.0, c[4][2] = 0.0; /* -j face 0,1,5,4 all on the x axis */
    classify(c, 0, 1, 0);
}

static void test_finalize_nonfinite(void **state)
{
    (void)state;
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = make_box(3, 3, 3);
    cvr_grid_set_source(g, "nan-test");
    cvr_grid_xyz(g)[3 * 14 + 1] = NAN; /* point (2,1,1), y */
    assert_int_equal(cvr_grid_finalize(ctx, g), CVR_ERR_NONFINITE);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "nan-test"));
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "(2,1,1)"));
    assert_false(cvr_grid_is_finalized(g));
    cvr_grid_xyz(g)[3 * 14 + 1] = 1.0;
    cvr_grid_scalar(g)[3] = INFINITY;
    assert_int_equal(cvr_grid_finalize(ctx, g), CVR_ERR_NONFINITE);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "scalar"));
    cvr_grid_scalar(g)[3] = 0.0;
    assert_int_equal(cvr_grid_finalize(ctx, g), CVR_OK);
    assert_int_equal(cvr_grid_finalize(ctx, NULL), CVR_ERR_ARG);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

static void test_iblank_mask(void **state)
{
    (void)state;
    cvr_grid *g = make_box(4, 4, 4);
    assert_null(cvr_grid_iblank(g));
    int32_t *ib;
    assert_int_equal(cvr_grid_enable_iblank(NULL, g, &ib), CVR_OK);
    for (size_t p = 0; p < 64; p++) assert_int_equal(ib[p], 1);
    assert_ptr_equal(cvr_grid_iblank(g), ib);
    ib[1 + 4 * (1 + 4 * 1)] = 0;  /* interior point (1,1,1): 8 cells touch it */
    ib[3 + 4 * (3 + 4 * 3)] = -1; /* other values are kept, not holes */
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    int blanked = 0;
    for (size_t c = 0; c < cvr_grid_num_cells(g); c++) {
        int i, j, k;
        cvr_grid_cell_ijk(g, c, &i, &j, &k);
        int want = i <= 1 && j <= 1 && k <= 1;
        assert_int_equal(cvr_grid_cell_blanked(g, c), want);
        blanked += want;
    }
    assert_int_equal(blanked, 8);
    /* scalar range ignores the blanked cells: point (0,0,0) (scalar 0) is only in cell (0,0,0) */
    double lo, hi;
    cvr_grid_scalar_range(g, &lo, &hi);
    assert_true(lo == 2.0 && hi == 333.0); /* smallest unblanked corner is (2,0,0) */
    /* all blanked: range is 0 .. 0 */
    for (size_t p = 0; p < 64; p++) ib[p] = 0;
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    cvr_grid_scalar_range(g, &lo, &hi);
    assert_true(lo == 0.0 && hi == 0.0);
    assert_int_equal(cvr_grid_enable_iblank(NULL, NULL, &ib), CVR_ERR_ARG);
    cvr_grid_destroy(g);
}

static void test_names(void **state)
{
    (void)state;
    cvr_grid *g = make(2, 2, 2);
    assert_string_equal(cvr_grid_scalar_name(g), "");
    assert_string_equal(cvr_grid_source(g), "");
    cvr_grid_set_scalar_name(g, "density");
    cvr_grid_set_source(g, "a.bin");
    assert_string_equal(cvr_grid_scalar_name(g), "density");
    assert_string_equal(cvr_grid_source(g), "a.bin");
    char longname[300];
    memset(longname, 'a', sizeof longname - 1);
    longname[sizeof longname - 1] = '\0';
    cvr_grid_set_scalar_name(g, longname);
    assert_true(strlen(cvr_grid_scalar_name(g)) < 300 && strlen(cvr_grid_scalar_name(g)) > 10);
    cvr_grid_set_source(g, NULL);
    assert_string_equal(cvr_grid_source(g), "");
    double v[8] = {1, 2, 3, 4, 5, 6, 7, 8};
    assert_int_equal(cvr_grid_set_scalar(NULL, g, v, "ramp"), CVR_OK);
    assert_string_equal(cvr_grid_scalar_name(g), "ramp");
    double lo, hi;
    cvr_grid_cell_range(g, 0, &lo, &hi);
    assert_true(lo == 1 && hi == 8);
    assert_int_equal(cvr_grid_set_scalar(NULL, g, NULL, "x"), CVR_ERR_ARG);
    cvr_grid_destroy(g);
}

/* A 2x2x2 grid with hand-set Q: rho = 2, momentum (2,4,4) -> velocity (1,2,2), |V| = 3. */
static cvr_grid *q_grid(double e0)
{
    cvr_grid *g = make_box(2, 2, 2);
    double q[40];
    for (int p = 0; p < 8; p++) q[p] = 2.0, q[8 + p] = 2.0, q[16 + p] = 4.0, q[24 + p] = 4.0, q[32 + p] = e0;
    const double fs[4] = {0.5, 1.0, 1000.0, 2.0};
    assert_int_equal(cvr_grid_set_q(NULL, g, q, fs), CVR_OK);
    return g;
}

static double fn(cvr_grid *g, int f, double gamma, double r)
{
    assert_int_equal(cvr_grid_select_function(NULL, g, f, gamma, r), CVR_OK);
    assert_int_equal(cvr_grid_function(g), f);
    assert_string_equal(cvr_grid_scalar_name(g), cvr_q_function_name(f));
    double lo, hi;
    cvr_grid_scalar_range(g, &lo, &hi);
    assert_true(lo == hi);
    return lo;
}

static void near(double a, double b) { assert_true(fabs(a - b) <= 1e-12 * (fabs(b) + 1.0)); }

static void test_q_functions(void **state)
{
    (void)state;
    cvr_grid *g = q_grid(20.0);
    assert_true(cvr_grid_has_q(g));
    double fs[4];
    cvr_grid_q_freestream(g, fs);
    assert_true(fs[0] == 0.5 && fs[3] == 2.0);
    assert_true(cvr_grid_q(g, 4)[7] == 20.0);
    assert_null(cvr_grid_q(g, 5));
    const double gm = 1.4, r = 1.0;
    /* p = (gamma-1)(e0 - rho |V|^2/2) = 0.4 (20 - 9) = 4.4 */
    near(fn(g, 100, gm, r), 2.0);
    near(fn(g, 110, gm, r), 4.4);
    near(fn(g, 120, gm, r), 4.4 / 2.0);             /* p / (rho R) */
    near(fn(g, 120, gm, 2.0), 4.4 / 4.0);
    near(fn(g, 130, gm, r), 1.4 * (10.0 - 4.5));    /* gamma (e0/rho - |V|^2/2) */
    near(fn(g, 140, gm, r), 10.0 - 4.5);            /* Q2: e0/rho - |V|^2/2 */
    near(fn(g, 144, gm, r), 4.5);
    near(fn(g, 153, gm, r), 3.0);
    near(fn(g, 163, gm, r), 20.0);
    near(fn(g, 113, gm, r), sqrt(1.4 * 4.4 / 2.0));
    near(fn(g, 112, gm, r), 3.0 / sqrt(1.4 * 4.4 / 2.0));
    near(fn(g, 111, gm, r), (4.4 - 1.0 / 1.4) / (0.5 * 0.25));
    near(fn(g, 170, gm, r), (1.0 / 0.4) * log((4.4 * 1.4) / pow(2.0, 1.4)));
    near(fn(g, 110, 1.2, r), 0.2 * 11.0);
    assert_non_null(cvr_q_function_list());
    assert_null(cvr_q_function_name(184));
    cvr_grid_destroy(g);
}

static void test_q_errors(void **state)
{
    (void)state;
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = make_box(2, 2, 2);
    assert_false(cvr_grid_has_q(g));
    assert_null(cvr_grid_q(g, 0));
    double fs[4] = {9, 9, 9, 9};
    cvr_grid_q_freestream(g, fs);
    assert_true(fs[0] == 0.0);
    assert_int_equal(cvr_grid_select_function(ctx, g, 100, 1.4, 1.0), CVR_ERR_STATE);
    double q[40] = {0};
    q[5] = NAN;
    assert_int_equal(cvr_grid_set_q(ctx, g, q, NULL), CVR_ERR_NONFINITE);
    q[5] = 0;
    const double badfs[4] = {0, INFINITY, 0, 0};
    assert_int_equal(cvr_grid_set_q(ctx, g, q, badfs), CVR_ERR_NONFINITE);
    assert_int_equal(cvr_grid_set_q(ctx, g, NULL, NULL), CVR_ERR_ARG);
    cvr_grid_destroy(g);

    g = q_grid(20.0);
    assert_int_equal(cvr_grid_select_function(ctx, g, 999, 1.4, 1.0), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "153 velocity magnitude"));
    assert_int_equal(cvr_grid_select_function(ctx, g, 100, 1.0, 1.0), CVR_ERR_ARG);
    assert_int_equal(cvr_grid_select_function(ctx, g, 100, 1.4, 0.0), CVR_ERR_ARG);
    assert_int_equal(cvr_grid_select_function(ctx, NULL, 100, 1.4, 1.0), CVR_ERR_ARG);
    cvr_grid_destroy(g);
    /* e0 small: pressure negative, entropy's log is NaN; the old scalar stays */
    g = q_grid(1.0);
    assert_int_equal(cvr_grid_select_function(ctx, g, 153, 1.4, 1.0), CVR_OK);
    assert_int_equal(cvr_grid_select_function(ctx, g, 170, 1.4, 1.0), CVR_ERR_NONFINITE);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "entropy"));
    assert_true(cvr_grid_scalar_const(g)[0] == 3.0);
    assert_string_equal(cvr_grid_scalar_name(g), "velocity magnitude");
    cvr_grid_destroy(g);
    /* Q1: zero density is taken as 1 before dividing */
    g = make_box(2, 2, 2);
    double q0[40] = {0};
    for (int p = 0; p < 8; p++) q0[8 + p] = 3.0, q0[32 + p] = 10.0;
    assert_int_equal(cvr_grid_set_q(ctx, g, q0, NULL), CVR_OK);
    assert_int_equal(cvr_grid_select_function(ctx, g, 153, 1.4, 1.0), CVR_OK);
    assert_true(cvr_grid_scalar_const(g)[2] == 3.0);
    /* pressure coefficient needs a free-stream Mach number */
    assert_int_equal(cvr_grid_select_function(ctx, g, 111, 1.4, 1.0), CVR_ERR_ARG);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_create_errors),   cmocka_unit_test(test_indexing),
        cmocka_unit_test(test_neighbors),       cmocka_unit_test(test_face_orientation),
        cmocka_unit_test(test_volume),          cmocka_unit_test(test_degeneracy),
        cmocka_unit_test(test_finalize_nonfinite), cmocka_unit_test(test_iblank_mask),
        cmocka_unit_test(test_names),           cmocka_unit_test(test_q_functions),
        cmocka_unit_test(test_q_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
