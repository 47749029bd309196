/* test_raycast.c — the reference oracle against closed forms: constant boxes at oblique angles,
 * a linear ramp with a linear TF, breakpoints inside cells, grazing and degenerate rays, the
 * nonconvex ogrid (two segments), refinement convergence on warped, thread invariance, the
 * conforming split and the exact predicate, and every error code the module returns. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "cvr.h"
#include "oracle/ray_internal.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

#define PI 3.14159265358979323846

static double relerr(double got, double want)
{
    if (want == 0.0) return fabs(got);
    return fabs(got - want) / fabs(want);
}

static uint64_t xs64(uint64_t *s)
{
    uint64_t x = *s;
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    return *s = x;
}
static double urand(uint64_t *s) { return (double)(xs64(s) >> 11) * (1.0 / 9007199254740992.0); }

typedef double (*field)(const double p[3]);

/* A tensor-product box grid on the given axis coordinates with scalar f at the points. */
static cvr_grid *box_grid(int ni, int nj, int nk, const double *xs, const double *ys, const double *zs, field f)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_create(NULL, ni, nj, nk, &g), CVR_OK);
    double *xyz = cvr_grid_xyz(g), *s = cvr_grid_scalar(g);
    for (int k = 0; k < nk; k++)
        for (int j = 0; j < nj; j++)
            for (int i = 0; i < ni; i++) {
                size_t p = (size_t)i + (size_t)ni * ((size_t)j + (size_t)nj * (size_t)k);
                xyz[3 * p] = xs[i], xyz[3 * p + 1] = ys[j], xyz[3 * p + 2] = zs[k];
                s[p] = f(xyz + 3 * p);
            }
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    return g;
}

static cvr_tf *tf_points(const cvr_tf_point *p, size_t n)
{
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create(NULL, p, n, 0, &tf), CVR_OK);
    return tf;
}

/* Slab intersection of the line o + t d with [lo, hi]; returns the length (0 when it misses)
 * and sets *strict when the line meets the open box. */
static double slab(const double lo[3], const double hi[3], const double o[3], const double d[3], double *t0, double *t1,
                   int *strict)
{
    double a = -INFINITY, b = INFINITY;
    *strict = 1;
    for (int k = 0; k < 3; k++) {
        if (d[k] == 0.0) {
            if (o[k] < lo[k] || o[k] > hi[k]) {
                *strict = 0;
                return 0.0;
            }
            if (o[k] == lo[k] || o[k] == hi[k]) *strict = 0;
            continue;
        }
        double u = (lo[k] - o[k]) / d[k], v = (hi[k] - o[k]) / d[k];
        if (u > v) {
            double w = u;
            u = v, v = w;
        }
        if (u > a) a = u;
        if (v < b) b = v;
    }
    if (!(b > a)) {
        *strict = 0;
        return 0.0;
    }
    *t0 = a, *t1 = b;
    return b - a;
}

static void trace(const cvr_raycaster *rc, const cvr_tf *tf, double u, const double o[3], const double d[3], double rgba[4],
                  cvr_raycast_stats *st)
{
    cvr_raycast_opts opt = CVR_RAYCAST_OPTS_INIT;
    opt.unit_distance = u;
    opt.min_transmittance = 0.0;
    assert_int_equal(cvr_raycaster_trace(NULL, rc, tf, &opt, o, d, rgba, st), CVR_OK);
    for (int c = 0; c < 4; c++) assert_false(isnan(rgba[c]));
}

/* ---- the split and the predicate -------------------------------------------------------- */

static void test_conforming_split(void **state)
{
    (void)state;
    cvr__tet_tables tb;
    cvr__tet_tables_init(&tb);
    int on_face[6] = {0};
    for (int t = 0; t < 6; t++)
        for (int f = 0; f < 4; f++) {
            cvr__tet_adj a = tb.adj[t][f];
            assert_true(a.tet >= 0 && a.tet < 6 && a.face >= 0 && a.face < 4);
            int c[3], n = 0;
            for (int s = 0; s < 4; s++)
                if (s != f) c[n++] = cvr__kuhn_tets[t][s];
            int flip = a.cell_face >= 0 ? 1 << (a.cell_face >> 1) : 0;
            /* the other side holds exactly the same three corners (mapped across the cell face) */
            for (int i = 0; i < 3; i++) assert_true(tb.slot[a.tet][c[i] ^ flip] >= 0 && tb.slot[a.tet][c[i] ^ flip] != a.face);
            /* and points back */
            cvr__tet_adj b = tb.adj[a.tet][a.face];
            assert_int_equal(b.tet, t);
            assert_int_equal(b.face, f);
            if (a.cell_face >= 0) {
                assert_int_equal(b.cell_face, a.cell_face ^ 1);
                on_face[a.cell_face]++;
            } else {
                assert_int_equal(b.cell_face, -1);
                assert_true(a.tet != t);
            }
        }
    /* each cell face is split into exactly two triangles, whose diagonal joins the face's lowest
     * and highest corner: the same diagonal the neighbour uses (shared faces match) */
    for (int cf = 0; cf < 6; cf++) assert_int_equal(on_face[cf], 2);
    for (int t = 0; t < 6; t++)
        for (int f = 0; f < 4; f++) {
            cvr__tet_adj a = tb.adj[t][f];
            if (a.cell_face < 0) continue;
            int B = 1 << (a.cell_face >> 1), mn = 8, mx = -1;
            for (int s = 0; s < 4; s++)
                if (s != f) {
                    int c = cvr__kuhn_tets[t][s];
                    int cc = c & ~B;
                    if (cc < mn) mn = cc;
                    if (cc > mx) mx = cc;
                }
            int corners = 0;
            for (int s = 0; s < 4; s++)
                if (s != f) corners |= 1 << (cvr__kuhn_tets[t][s] & ~B);
            int lowest = 8, highest = -1;
            for (int c = 0; c < 8; c++)
                if (!(c & B)) {
                    if (c < lowest) lowest = c;
                    if (c > highest) highest = c;
                }
            assert_true((corners >> lowest) & 1);
            assert_true((corners >> highest) & 1);
        }
    /* unit cube: the six tets have volume 1/6 each, positive */
    static const double cube[8][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
    for (int t = 0; t < 6; t++) {
        const double *p0 = cube[cvr__kuhn_tets[t][0]], *p1 = cube[cvr__kuhn_tets[t][1]], *p2 = cube[cvr__kuhn_tets[t][2]],
                     *p3 = cube[cvr__kuhn_tets[t][3]];
        double u[3], v[3], w[3];
        for (int k = 0; k < 3; k++) u[k] = p1[k] - p0[k], v[k] = p2[k] - p0[k], w[k] = p3[k] - p0[k];
        double det = u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) + u[2] * (v[0] * w[1] - v[1] * w[0]);
        assert_true(fabs(fabs(det) - 1.0) < 1e-15);
    }
}

static void test_orient_exact(void **state)
{
    (void)state;
    double v;
    /* plain cases */
    assert_int_equal(cvr__orient2(1, 0, 0, 1, &v), 1);
    assert_int_equal(cvr__orient2(0, 1, 1, 0, &v), -1);
    /* exactly collinear with the origin: ties broken by the perturbation (P3), antisymmetric */
    int s1 = cvr__orient2(0.1, 0.3, 0.2, 0.6, &v), s2 = cvr__orient2(0.2, 0.6, 0.1, 0.3, &v);
    assert_int_equal(s1, -s2);
    assert_true(s1 != 0);
    /* horizontal pair: decided by x */
    assert_int_equal(cvr__orient2(-1, 0, 2, 0, &v), 1);
    assert_int_equal(cvr__orient2(2, 0, -1, 0, &v), -1);
    /* identical points: 0 */
    assert_int_equal(cvr__orient2(0.7, -0.2, 0.7, -0.2, &v), 0);
    /* near-collinear: determinant 2^-60 * ... beyond the naive filter, decided exactly */
    double a = 1.0 + 0x1p-52, b = 1.0 - 0x1p-53;
    /* a*b - 1*1 = 2^-53 - 2^-105 - ... > 0 exactly, though fl(a*b) may round to 1 */
    assert_int_equal(cvr__orient2(a, 1.0, 1.0, b, &v), -cvr__orient2(1.0, b, a, 1.0, &v));
    double ex = cvr__orient2(a, 1.0, 1.0, b, &v);
    /* exact: a*b - 1 = (1+2^-52)(1-2^-53) - 1 = 2^-52 - 2^-53 - 2^-105 > 0 */
    assert_int_equal((int)ex, 1);
    /* random near-degenerate triples: the three orientations of a triangle around the origin
     * never all agree for a point on the far side, and flipping order flips every sign */
    uint64_t s = 99;
    for (int i = 0; i < 10000; i++) {
        double x = urand(&s) - 0.5, y = urand(&s) - 0.5, t = urand(&s) * 4.0 - 2.0;
        double bx = x * t, by = y * t; /* collinear with the origin (rounded) */
        int p = cvr__orient2(x, y, bx, by, &v), q = cvr__orient2(bx, by, x, y, &v);
        assert_int_equal(p, -q);
    }
}

/* ---- closed forms ------------------------------------------------------------------------ */

static double f_const(const double p[3])
{
    (void)p;
    return 0.7;
}

/* Constant scalar in a non-uniform box: opacity 1 - exp(-tau d / u) with d the exact path
 * length, colour C * opacity, at random oblique angles (1e-9 relative). */
static void test_box_constant_oblique(void **state)
{
    (void)state;
    const double xs[] = {0.0, 0.13, 0.5, 0.61, 1.0}, ys[] = {0.0, 0.9, 1.4, 2.0}, zs[] = {0.0, 0.2, 0.45, 1.5, 2.2, 2.9, 3.0};
    cvr_grid *g = box_grid(5, 4, 7, xs, ys, zs, f_const);
    cvr_raycaster *rc = NULL;
    assert_int_equal(cvr_raycaster_create(NULL, g, &rc), CVR_OK);
    assert_int_equal(cvr_raycaster_num_boundary_tris(rc), 2 * 2 * (4 * 3 + 4 * 6 + 3 * 6));
    cvr_tf_point p[1] = {{0.0, 0.25, 0.5, 0.75, 0.8}};
    cvr_tf *tf = tf_points(p, 1);
    const double lo[3] = {0, 0, 0}, hi[3] = {1, 2, 3};
    uint64_t s = 7;
    double worst = 0.0;
    for (int i = 0; i < 300; i++) {
        double target[3] = {urand(&s), 2 * urand(&s), 3 * urand(&s)};
        double th = acos(2 * urand(&s) - 1), ph = 2 * PI * urand(&s);
        double d[3] = {sin(th) * cos(ph), sin(th) * sin(ph), cos(th)};
        double o[3] = {target[0] - 10 * d[0], target[1] - 10 * d[1], target[2] - 10 * d[2]};
        double t0, t1;
        int strict;
        double L = slab(lo, hi, o, d, &t0, &t1, &strict);
        double rgba[4];
        cvr_raycast_stats st;
        double u = 1.7;
        trace(rc, tf, u, o, d, rgba, &st);
        double alpha = -expm1(-0.8 * L / u);
        double e = relerr(rgba[3], alpha);
        for (int c = 0; c < 3; c++) {
            double ec = relerr(rgba[c], p[0].r * (c == 0) * alpha + p[0].g * (c == 1) * alpha + p[0].b * (c == 2) * alpha);
            if (ec > e) e = ec;
        }
        if (e > worst) worst = e;
        assert_true(e < 1e-9);
        assert_int_equal(st.lost, 0);
        assert_int_equal(st.entries, 1);
    }
    printf("constant box, 300 oblique rays: max relative error %.3e\n", worst);
    /* a ray that misses: transparent, background shows */
    double o[3] = {5, 5, 5}, d[3] = {0, 0, 1}, rgba[4];
    cvr_raycast_opts opt = CVR_RAYCAST_OPTS_INIT;
    opt.background[0] = 0.5, opt.background[3] = 0.5;
    assert_int_equal(cvr_raycaster_trace(NULL, rc, tf, &opt, o, d, rgba, NULL), CVR_OK);
    assert_true(rgba[0] == 0.25 && rgba[1] == 0.0 && rgba[3] == 0.5);
    cvr_tf_destroy(tf);
    cvr_raycaster_destroy(rc);
    cvr_grid_destroy(g);
}

/* Reference along a straight ray through a box where the scalar is linear: s(t) = s0 + ks t;
 * the TF's pieces are integrated by adaptive Gauss–Legendre on C tau e^{-Phi} with Phi exact. */
typedef struct refray {
    const cvr_tf_point *p;
    int n;
    double u;
} refray;

/* The TF at s on the linear piece that contains scalar `at` (so a piece ending at a step
 * takes the step's near side). */
static void tf_lerp_at(const refray *r, double at, double s, double c[4])
{
    const cvr_tf_point *p = r->p;
    int n = r->n;
    const cvr_tf_point *a = NULL;
    if (!(at > p[0].s)) a = &p[0];
    else if (at >= p[n - 1].s) a = &p[n - 1];
    if (a) {
        c[0] = a->r, c[1] = a->g, c[2] = a->b, c[3] = a->opacity / r->u;
        return;
    }
    int j = 0;
    while (!(at >= p[j].s && at < p[j + 1].s)) j++;
    double w = (s - p[j].s) / (p[j + 1].s - p[j].s);
    c[0] = p[j].r + w * (p[j + 1].r - p[j].r);
    c[1] = p[j].g + w * (p[j + 1].g - p[j].g);
    c[2] = p[j].b + w * (p[j + 1].b - p[j].b);
    c[3] = (p[j].opacity + w * (p[j + 1].opacity - p[j].opacity)) / r->u;
}

static void tf_lerp(const refray *r, double s, double c[4]) { tf_lerp_at(r, s, s, c); }

/* 20-point Gauss–Legendre nodes on [-1, 1] (Newton on P_20). */
static void gl20(double *x, double *w)
{
    const int n = 20;
    for (int i = 0; i < n; i++) {
        double z = cos(PI * (i + 0.75) / (n + 0.5)), pp = 0.0;
        for (int it = 0; it < 100; it++) {
            double p1 = 1.0, p2 = 0.0;
            for (int j = 1; j <= n; j++) {
                double p3 = p2;
                p2 = p1;
                p1 = ((2.0 * j - 1.0) * z * p2 - (j - 1.0) * p3) / j;
            }
            pp = n * (z * p1 - p2) / (z * z - 1.0);
            double z1 = z;
            z = z1 - p1 / pp;
            if (fabs(z - z1) < 1e-17) break;
        }
        x[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * pp * pp);
    }
}

/* Light and transmittance over [ta, tb] where the scalar is s(t) = s0 + ks t and the TF is
 * linear (no breakpoint inside): tau(t) linear so Phi is exact; panels of GL20. */
static void ref_piece(const refray *r, double s0, double ks, double ta, double tb, double rgb[3], double *T)
{
    double x[20], w[20];
    gl20(x, w);
    double ca[4], cb[4];
    double mid = s0 + ks * 0.5 * (ta + tb);
    tf_lerp_at(r, mid, s0 + ks * ta, ca);
    tf_lerp_at(r, mid, s0 + ks * tb, cb);
    double L = tb - ta;
    int np = 64;
    for (int q = 0; q < np; q++) {
        double a = ta + L * q / np, b = ta + L * (q + 1) / np, h = 0.5 * (b - a), m = 0.5 * (a + b);
        for (int i = 0; i < 20; i++) {
            double t = m + h * x[i], f = (t - ta) / L;
            double tau = ca[3] + f * (cb[3] - ca[3]);
            double Phi = (t - ta) * (ca[3] + 0.5 * f * (cb[3] - ca[3]));
            double e = exp(-Phi) * tau * w[i] * h * (*T);
            for (int c = 0; c < 3; c++) rgb[c] += e * (ca[c] + f * (cb[c] - ca[c]));
        }
    }
    *T *= exp(-L * 0.5 * (ca[3] + cb[3]));
}

static void ref_linear_ray(const refray *r, double s0, double ks, double t0, double t1, double out[4])
{
    double bp[64];
    int nb = 0;
    bp[nb++] = t0;
    for (int i = 0; i < r->n; i++)
        if (ks != 0.0) {
            double t = (r->p[i].s - s0) / ks;
            if (t > t0 && t < t1) bp[nb++] = t;
        }
    bp[nb++] = t1;
    for (int i = 1; i < nb; i++)
        for (int j = i; j > 0 && bp[j - 1] > bp[j]; j--) {
            double w = bp[j];
            bp[j] = bp[j - 1], bp[j - 1] = w;
        }
    double rgb[3] = {0, 0, 0}, T = 1.0;
    for (int i = 0; i + 1 < nb; i++) ref_piece(r, s0, ks, bp[i], bp[i + 1], rgb, &T);
    out[0] = rgb[0], out[1] = rgb[1], out[2] = rgb[2], out[3] = 1.0 - T;
}

static double f_ramp(const double p[3]) { return 0.3 * p[0] + 0.5 * p[1] - 0.2 * p[2] + 1.0; }

static double ramp_case(const cvr_tf_point *pts, int n, int rays)
{
    const double xs[] = {0.0, 0.3, 0.55, 1.0}, ys[] = {0.0, 0.25, 0.7, 0.8, 1.0}, zs[] = {0.0, 0.4, 1.0};
    cvr_grid *g = box_grid(4, 5, 3, xs, ys, zs, f_ramp);
    cvr_raycaster *rc = NULL;
    assert_int_equal(cvr_raycaster_create(NULL, g, &rc), CVR_OK);
    cvr_tf *tf = tf_points(pts, (size_t)n);
    refray rr = {cvr_tf_points_abs(tf), n, 0.6};
    const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    uint64_t s = 31;
    double worst = 0.0;
    for (int i = 0; i < rays; i++) {
        double target[3] = {urand(&s), urand(&s), urand(&s)};
        double th = acos(2 * urand(&s) - 1), ph = 2 * PI * urand(&s);
        double d[3] = {sin(th) * cos(ph), sin(th) * sin(ph), cos(th)};
        double o[3] = {target[0] - 3 * d[0], target[1] - 3 * d[1], target[2] - 3 * d[2]};
        double t0, t1;
        int strict;
        if (slab(lo, hi, o, d, &t0, &t1, &strict) <= 0.0) continue;
        double sa = f_ramp(o), ks = 0.3 * d[0] + 0.5 * d[1] - 0.2 * d[2];
        double ref[4], got[4];
        ref_linear_ray(&rr, sa - 1.0 + 1.0, ks, t0, t1, ref);
        trace(rc, tf, 0.6, o, d, got, NULL);
        for (int c = 0; c < 4; c++) {
            double e = relerr(got[c], ref[c]);
            if (e > worst) worst = e;
        }
    }
    cvr_tf_destroy(tf);
    cvr_raycaster_destroy(rc);
    cvr_grid_destroy(g);
    return worst;
}

/* Linear scalar ramp, linear TF spanning the whole range (one piece per tet). */
static void test_linear_ramp(void **state)
{
    (void)state;
    cvr_tf_point p[2] = {{0.0, 0.1, 0.9, 0.3, 0.2}, {2.5, 0.8, 0.2, 0.6, 3.5}};
    double e = ramp_case(p, 2, 150);
    printf("linear ramp, linear TF: max relative error %.3e\n", e);
    assert_true(e < 1e-9);
}

/* A TF with breakpoints inside cells (and a step: two points at one scalar). */
static void test_breakpoints(void **state)
{
    (void)state;
    cvr_tf_point p[5] = {{0.8, 0.1, 0.9, 0.3, 0.0},
                         {1.05, 0.9, 0.1, 0.2, 2.5},
                         {1.2, 0.3, 0.3, 0.9, 0.4},
                         {1.2, 0.6, 0.7, 0.1, 1.9},
                         {1.5, 1.0, 1.0, 1.0, 0.05}};
    double e = ramp_case(p, 5, 150);
    printf("breakpoints inside cells: max relative error %.3e\n", e);
    assert_true(e < 1e-9);
}

/* ---- robustness ---------------------------------------------------------------------------- */

/* Rays along grid lines, through vertices, along face and cell diagonals of a uniform grid:
 * exactly the path length, never NaN or a gap, never counted twice. */
static void test_grazing_rays(void **state)
{
    (void)state;
    const double q[] = {0.0, 0.25, 0.5, 0.75, 1.0};
    cvr_grid *g = box_grid(5, 5, 5, q, q, q, f_const);
    cvr_raycaster *rc = NULL;
    assert_int_equal(cvr_raycaster_create(NULL, g, &rc), CVR_OK);
    cvr_tf_point p[1] = {{0.0, 1.0, 0.5, 0.25, 1.3}};
    cvr_tf *tf = tf_points(p, 1);
    const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    const double dirs[][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, 0, -1}, {1, 1, 0}, {1, 0, 1}, {0, -1, 1},
                              {1, 1, 1}, {-1, -1, -1}, {1, -1, 1}, {1, 2, 0}, {2, 1, 1}, {1, 1, 2}};
    int checked = 0;
    for (size_t di = 0; di < sizeof dirs / sizeof dirs[0]; di++) {
        double n = sqrt(dirs[di][0] * dirs[di][0] + dirs[di][1] * dirs[di][1] + dirs[di][2] * dirs[di][2]);
        double d[3] = {dirs[di][0] / n, dirs[di][1] / n, dirs[di][2] / n};
        /* lines through every grid vertex and every edge midpoint of a transverse lattice */
        for (int a = 0; a <= 8; a++)
            for (int b = 0; b <= 8; b++)
                for (int c = 0; c <= 8; c += 4) {
                    double target[3] = {a / 8.0, b / 8.0, c / 8.0};
                    double o[3] = {target[0] - 4 * dirs[di][0], target[1] - 4 * dirs[di][1], target[2] - 4 * dirs[di][2]};
                    double t0, t1;
                    int strict;
                    double L = slab(lo, hi, o, d, &t0, &t1, &strict);
                    double rgba[4];
                    cvr_raycast_stats st;
                    trace(rc, tf, 1.0, o, d, rgba, &st);
                    assert_int_equal(st.lost, 0);
                    assert_true(rgba[3] >= 0.0 && rgba[3] <= 1.0);
                    if (!strict) continue; /* on the boundary: either side is right */
                    /* the line meets the open box: the full path, once */
                    double alpha = -expm1(-1.3 * L);
                    assert_true(relerr(rgba[3], alpha) < 1e-9);
                    assert_true(relerr(rgba[0], alpha) < 1e-9);
                    checked++;
                }
    }
    assert_true(checked > 1000);
    cvr_tf_destroy(tf);
    cvr_raycaster_destroy(rc);
    cvr_grid_destroy(g);

    /* the same lattice rays through a linear field with a linear TF: grazing rays lie in the
     * split's diagonal planes, where crossing points are ill-conditioned (R9); still exact */
    g = box_grid(5, 5, 5, q, q, q, f_ramp);
    assert_int_equal(cvr_raycaster_create(NULL, g, &rc), CVR_OK);
    cvr_tf_point p2[2] = {{0.0, 0.1, 0.9, 0.3, 0.2}, {2.5, 0.8, 0.2, 0.6, 3.5}};
    tf = tf_points(p2, 2);
    refray rr = {cvr_tf_points_abs(tf), 2, 1.0};
    double worst = 0.0;
    for (size_t di = 0; di < sizeof dirs / sizeof dirs[0]; di++) {
        double n = sqrt(dirs[di][0] * dirs[di][0] + dirs[di][1] * dirs[di][1] + dirs[di][2] * dirs[di][2]);
        double d[3] = {dirs[di][0] / n, dirs[di][1] / n, dirs[di][2] / n};
        for (int a = 0; a <= 8; a++)
            for (int b = 0; b <= 8; b++) {
                double target[3] = {a / 8.0, b / 8.0, 0.5};
                double o[3] = {target[0] - 4 * dirs[di][0], target[1] - 4 * dirs[di][1], target[2] - 4 * dirs[di][2]};
                double t0, t1;
                int strict;
                slab(lo, hi, o, d, &t0, &t1, &strict);
                if (!strict) continue;
                double got[4], ref[4];
                cvr_raycast_stats st;
                trace(rc, tf, 1.0, o, d, got, &st);
                assert_int_equal(st.lost, 0);
                ref_linear_ray(&rr, f_ramp(o), 0.3 * d[0] + 0.5 * d[1] - 0.2 * d[2], t0, t1, ref);
                for (int c = 0; c < 4; c++)
                    if (relerr(got[c], ref[c]) > worst) worst = relerr(got[c], ref[c]);
            }
    }
    printf("grazing lattice rays, linear field: max relative error %.3e\n", worst);
    assert_true(worst < 1e-9);
    cvr_tf_destroy(tf);
    cvr_raycaster_destroy(rc);
    cvr_grid_destroy(g);
}

/* Views aligned with the grid (azimuth 0 / elevation 0, 45 / 0, 45 / 45, 0 / 90), orthographic
 * and perspective: no NaN anywhere, and every pixel whose ray meets the open box has the exact
 * opacity of its path length (so it is never a gap). */
static void test_aligned_views(void **state)
{
    (void)state;
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, "box:5x5x5", &g), CVR_OK);
    double *s = cvr_grid_scalar(g);
    for (size_t i = 0; i < cvr_grid_num_points(g); i++) s[i] = 0.5;
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    cvr_raycaster *rc = NULL;
    assert_int_equal(cvr_raycaster_create(NULL, g, &rc), CVR_OK);
    cvr_tf_point p[1] = {{0.0, 0.2, 0.4, 0.6, 2.0}};
    cvr_tf *tf = tf_points(p, 1);
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    const double views[][3] = {{0, 0, 0}, {45, 0, 0}, {45, 45, 0}, {0, 90, 0}, {90, 0, 0}, {0, 0, 30}, {45, 45, 25}};
    int checked = 0;
    for (int persp = 0; persp < 2; persp++)
        for (size_t v = 0; v < sizeof views / sizeof views[0]; v++) {
            cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
            vp.width = 41, vp.height = 33, vp.azimuth = views[v][0], vp.elevation = views[v][1];
            vp.fov = views[v][2];
            vp.zoom = persp ? 1.0 : 1.3;
            if (!persp && vp.fov != 0) continue;
            if (persp && vp.fov == 0) vp.fov = 20;
            cvr_camera cam;
            assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &cam), CVR_OK);
            cvr_image img = {0};
            cvr_raycast_opts opt = CVR_RAYCAST_OPTS_INIT;
            opt.min_transmittance = 0.0;
            cvr_raycast_stats st;
            assert_int_equal(cvr_raycaster_render(NULL, rc, tf, &cam, &opt, &img, &st), CVR_OK);
            assert_int_equal(st.lost, 0);
            for (int j = 0; j < cam.height; j++)
                for (int i = 0; i < cam.width; i++) {
                    const float *px = img.f32 + 4 * ((size_t)(cam.height - 1 - j) * cam.width + i);
                    for (int c = 0; c < 4; c++) assert_false(isnan(px[c]));
                    double o[3], d[3], t0, t1;
                    int strict;
                    cvr_camera_ray(&cam, i + 0.5, j + 0.5, o, d);
                    double L = slab(lo, hi, o, d, &t0, &t1, &strict);
                    if (!strict) continue;
                    double alpha = -expm1(-2.0 * L);
                    if (!(px[3] > 0.0f))
                        fprintf(stderr, "view %zu persp %d pixel (%d,%d): alpha %g, expected %g, o %.17g %.17g %.17g d %.17g %.17g %.17g\n", v,
                                persp, i, j, px[3], alpha, o[0], o[1], o[2], d[0], d[1], d[2]);
                    assert_true(px[3] > 0.0f);
                    if (!(fabs(px[3] - alpha) < 1e-6))
                        fprintf(stderr, "view %zu persp %d pixel (%d,%d): alpha %.9g, expected %.9g, L %.17g o %.17g %.17g %.17g d %.17g %.17g %.17g\n", v,
                                persp, i, j, px[3], alpha, L, o[0], o[1], o[2], d[0], d[1], d[2]);
                    assert_true(fabs(px[3] - alpha) < 1e-6); /* float output */
                    checked++;
                }
            cvr_image_free(&img);
        }
    assert_true(checked > 1000);
    cvr_tf_destroy(tf);
    cvr_raycaster_destroy(rc);
    cvr_grid_destroy(g);
}

/* The wedge x in [0,1], 0 <= y <= x, z in [0,1] built with collapsed cells at x = 0 (all j
 * points coincide: zero-length edges, zero-area faces): exact path lengths, no NaN. Also the
 * synthetic "degenerate" and "degenerate-bad" grids render without NaN or lost walks. */
static void test_degenerate(void **state)
{
    (void)state;
    int n = 6;
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_create(NULL, n, n, n, &g), CVR_OK);
    double *xyz = cvr_grid_xyz(g), *sc = cvr_grid_scalar(g);
    for (int k = 0; k < n; k++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                size_t p = (size_t)i + (size_t)n * ((size_t)j + (size_t)n * (size_t)k);
                double x = i / (n - 1.0);
                xyz[3 * p] = x, xyz[3 * p + 1] = x * j / (n - 1.0), xyz[3 * p + 2] = k / (n - 1.0);
                sc[p] = 1.0;
            }
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    cvr_raycaster *rc = NULL;
    assert_int_equal(cvr_raycaster_create(NULL, g, &rc), CVR_OK);
    cvr_tf_point p[1] = {{0.0, 0.3, 0.6, 0.9, 0.9}};
    cvr_tf *tf = tf_points(p, 1);
    uint64_t s = 5;
    for (int r = 0; r < 400; r++) {
        double rgba[4];
        cvr_raycast_stats st;
        if (r % 2 == 0) {
            /* vertical ray at (x, y), including the collapsed edge x = 0 and lattice points */
            double x = (r % 8 == 0) ? (double)(xs64(&s) % 6) / 5.0 : urand(&s);
            double y = (r % 4 == 0) ? x * (double)(xs64(&s) % 6) / 5.0 : x * urand(&s);
            double o[3] = {x, y, -1}, d[3] = {0, 0, 1};
            trace(rc, tf, 1.0, o, d, rgba, &st);
            int strict = x > 0 && x < 1 && y > 0 && y < x;
            if (strict) assert_true(relerr(rgba[3], -expm1(-0.9)) < 1e-9);
        } else {
            /* along x at (y, z): inside for x in [y, 1] */
            double y = urand(&s), z = (r % 6 == 1) ? 0.4 : urand(&s);
            double o[3] = {-2, y, z}, d[3] = {1, 0, 0};
            trace(rc, tf, 1.0, o, d, rgba, &st);
            if (y > 0 && y < 1 && z > 0 && z < 1) assert_true(relerr(rgba[3], -expm1(-0.9 * (1.0 - y))) < 1e-9);
        }
        assert_int_equal(st.lost, 0);
    }
    cvr_raycaster_destroy(rc);
    cvr_grid_destroy(g);
    const char *specs[] = {"degenerate", "degenerate-bad"};
    for (int k = 0; k < 2; k++) {
        assert_int_equal(cvr_grid_synthetic(NULL, specs[k], &g), CVR_OK);
        double lo[3], hi[3];
        cvr_grid_bounds(g, lo, hi);
        cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
        vp.width = 40, vp.height = 30, vp.azimuth = 0, vp.elevation = 0;
        cvr_camera cam;
        assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &cam), CVR_OK);
        cvr_image img = {0};
        cvr_raycast_stats st;
        assert_int_equal(cvr_raycast_render(NULL, g, tf, &cam, NULL, &img, &st), CVR_OK);
        assert_int_equal(st.lost, 0);
        assert_true(st.rays_hit > 0);
        for (size_t i = 0; i < 4u * 40 * 30; i++) assert_false(isnan(img.f32[i]));
        cvr_image_free(&img);
        cvr_grid_destroy(g);
    }
    cvr_tf_destroy(tf);
}

/* Chord of a convex polygon (vertices v[0..m-1], 2-D) along the line y = h. */
static double chord(const double (*v)[2], int m, double h)
{
    double a = INFINITY, b = -INFINITY;
    for (int i = 0; i < m; i++) {
        const double *p = v[i], *q = v[(i + 1) % m];
        if ((p[1] - h) * (q[1] - h) > 0.0 || p[1] == q[1]) continue;
        double x = p[0] + (h - p[1]) / (q[1] - p[1]) * (q[0] - p[0]);
        if (x < a) a = x;
        if (x > b) b = x;
    }
    return b > a ? b - a : 0.0;
}

/* The nonconvex ogrid (annulus): rays through the hole composite two segments; the opacity of a
 * constant field matches the polygonal annulus path length; a ray across the seam too. */
static void test_ogrid_two_segments(void **state)
{
    (void)state;
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, "ogrid:5x17x3", &g), CVR_OK);
    double *sc = cvr_grid_scalar(g);
    for (size_t i = 0; i < cvr_grid_num_points(g); i++) sc[i] = 2.0;
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    int ni, nj, nk;
    cvr_grid_dims(g, &ni, &nj, &nk);
    const double *xyz = cvr_grid_xyz_const(g);
    double outer[64][2], inner[64][2];
    int m = nj - 1;
    for (int j = 0; j < m; j++) {
        size_t pi = (size_t)ni * (size_t)j, po = (size_t)(ni - 1) + (size_t)ni * (size_t)j;
        inner[j][0] = xyz[3 * pi], inner[j][1] = xyz[3 * pi + 1];
        outer[j][0] = xyz[3 * po], outer[j][1] = xyz[3 * po + 1];
    }
    cvr_raycaster *rc = NULL;
    assert_int_equal(cvr_raycaster_create(NULL, g, &rc), CVR_OK);
    cvr_tf_point p[1] = {{0.0, 0.9, 0.8, 0.7, 0.75}};
    cvr_tf *tf = tf_points(p, 1);
    const double hs[] = {0.0, 0.05, 0.2, 0.33, 0.45, 0.6, 0.8, 0.97, -0.3};
    const double zs[] = {0.5, 0.3};
    for (size_t zi = 0; zi < 2; zi++)
        for (size_t i = 0; i < sizeof hs / sizeof hs[0]; i++) {
            double h = hs[i];
            double L = chord((const double(*)[2])outer, m, h) - chord((const double(*)[2])inner, m, h);
            double o[3] = {-3, h, zs[zi]}, d[3] = {1, 0, 0}, rgba[4];
            cvr_raycast_stats st;
            trace(rc, tf, 1.0, o, d, rgba, &st);
            assert_int_equal(st.lost, 0);
            assert_true(relerr(rgba[3], -expm1(-0.75 * L)) < 1e-9);
            double hole = chord((const double(*)[2])inner, m, h);
            if (hole > 0.0) assert_int_equal(st.entries, 2); /* leaves into the hole and comes back */
            else assert_int_equal(st.entries, 1);
        }
    /* along y at x = 0.75 the ray crosses the seam (j = 0 = nj-1): one walk ends there and the
     * next starts there; the opacity is that of the whole path, which crosses the annulus twice */
    double o[3] = {0.75, -3, 0.5}, d[3] = {0, 1, 0}, rgba[4];
    cvr_raycast_stats st;
    trace(rc, tf, 1.0, o, d, rgba, &st);
    double vx[64][2];
    for (int j = 0; j < m; j++) vx[j][0] = outer[j][1], vx[j][1] = outer[j][0];
    double Lo = chord((const double(*)[2])vx, m, 0.75);
    for (int j = 0; j < m; j++) vx[j][0] = inner[j][1], vx[j][1] = inner[j][0];
    double Li = chord((const double(*)[2])vx, m, 0.75);
    assert_true(relerr(rgba[3], -expm1(-0.75 * (Lo - Li))) < 1e-9);
    assert_int_equal(st.entries, 2);
    assert_int_equal(st.lost, 0);
    cvr_tf_destroy(tf);
    cvr_raycaster_destroy(rc);
    cvr_grid_destroy(g);
}

/* ---- refinement --------------------------------------------------------------------------- */

static double f_smooth(const double p[3]) { return sin(3.0 * p[0]) * cos(2.0 * p[1]) + p[2] * p[2]; }

/* The oracle of the warped geometry at 1x, 2x, 4x refinement (4, 8, 16 cells a side) with the
 * analytic field f = sin 3x cos 2y + z^2 sampled at the points, against the exact integral of f
 * along the ray through the unit cube (the warped domain): the error must fall each time. */
static void test_refinement(void **state)
{
    (void)state;
    cvr_tf_point p[2] = {{-1.5, 0.2, 0.5, 0.9, 0.5}, {2.5, 1.0, 0.3, 0.1, 3.0}};
    cvr_tf *tf = tf_points(p, 2);
    refray rr = {cvr_tf_points_abs(tf), 2, 1.0};
    double x[20], w[20];
    gl20(x, w);
    const double dirs[][3] = {{1, 0.3, 0.2}, {0.2, 1, -0.4}, {-0.3, 0.5, 1}, {1, 1, 1}, {0.7, -0.2, 0.4}};
    const double tg[][3] = {{0.5, 0.5, 0.5}, {0.3, 0.6, 0.4}, {0.7, 0.2, 0.6}, {0.4, 0.45, 0.5}, {0.6, 0.7, 0.3}};
    const int nr = 5;
    double ref[5][4];
    for (int r = 0; r < nr; r++) {
        double n = sqrt(dirs[r][0] * dirs[r][0] + dirs[r][1] * dirs[r][1] + dirs[r][2] * dirs[r][2]);
        double d[3] = {dirs[r][0] / n, dirs[r][1] / n, dirs[r][2] / n};
        double o[3] = {tg[r][0] - 3 * d[0], tg[r][1] - 3 * d[1], tg[r][2] - 3 * d[2]};
        const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
        double t0, t1;
        int strict;
        slab(lo, hi, o, d, &t0, &t1, &strict);
        /* composite GL20 on 400 panels; Phi at each node from GL20 of tau on [panel start, node] */
        double rgb[3] = {0, 0, 0}, Phi0 = 0.0;
        int np = 400;
        for (int q = 0; q < np; q++) {
            double a = t0 + (t1 - t0) * q / np, b = t0 + (t1 - t0) * (q + 1) / np;
            for (int i = 0; i < 20; i++) {
                double t = 0.5 * (a + b) + 0.5 * (b - a) * x[i];
                double Phi = 0.0;
                for (int k = 0; k < 20; k++) {
                    double u = 0.5 * (a + t) + 0.5 * (t - a) * x[k], pu[3] = {o[0] + u * d[0], o[1] + u * d[1], o[2] + u * d[2]}, c[4];
                    tf_lerp(&rr, f_smooth(pu), c);
                    Phi += 0.5 * (t - a) * w[k] * c[3];
                }
                double pt[3] = {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]}, c[4];
                tf_lerp(&rr, f_smooth(pt), c);
                double e = exp(-(Phi0 + Phi)) * c[3] * 0.5 * (b - a) * w[i];
                for (int ch = 0; ch < 3; ch++) rgb[ch] += e * c[ch];
            }
            double seg = 0.0;
            for (int k = 0; k < 20; k++) {
                double u = 0.5 * (a + b) + 0.5 * (b - a) * x[k], pu[3] = {o[0] + u * d[0], o[1] + u * d[1], o[2] + u * d[2]}, c[4];
                tf_lerp(&rr, f_smooth(pu), c);
                seg += 0.5 * (b - a) * w[k] * c[3];
            }
            Phi0 += seg;
        }
        ref[r][0] = rgb[0], ref[r][1] = rgb[1], ref[r][2] = rgb[2], ref[r][3] = -expm1(-Phi0);
    }
    double err[3];
    const char *specs[3] = {"warped:5x5x5", "warped:9x9x9", "warped:17x17x17"};
    for (int lv = 0; lv < 3; lv++) {
        cvr_grid *g = NULL;
        assert_int_equal(cvr_grid_synthetic(NULL, specs[lv], &g), CVR_OK);
        double *sc = cvr_grid_scalar(g);
        const double *xyz = cvr_grid_xyz_const(g);
        for (size_t i = 0; i < cvr_grid_num_points(g); i++) sc[i] = f_smooth(xyz + 3 * i);
        assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
        cvr_raycaster *rc = NULL;
        assert_int_equal(cvr_raycaster_create(NULL, g, &rc), CVR_OK);
        err[lv] = 0.0;
        for (int r = 0; r < nr; r++) {
            double n = sqrt(dirs[r][0] * dirs[r][0] + dirs[r][1] * dirs[r][1] + dirs[r][2] * dirs[r][2]);
            double d[3] = {dirs[r][0] / n, dirs[r][1] / n, dirs[r][2] / n};
            double o[3] = {tg[r][0] - 3 * d[0], tg[r][1] - 3 * d[1], tg[r][2] - 3 * d[2]}, got[4];
            cvr_raycast_stats st;
            trace(rc, tf, 1.0, o, d, got, &st);
            assert_int_equal(st.lost, 0);
            for (int c = 0; c < 4; c++)
                if (fabs(got[c] - ref[r][c]) > err[lv]) err[lv] = fabs(got[c] - ref[r][c]);
        }
        cvr_raycaster_destroy(rc);
        cvr_grid_destroy(g);
    }
    printf("refinement (warped, f = sin3x cos2y + z^2): max abs error 1x %.3e, 2x %.3e, 4x %.3e (ratios %.2f, %.2f)\n",
           err[0], err[1], err[2], err[0] / err[1], err[1] / err[2]);
    assert_true(err[1] < err[0]);
    assert_true(err[2] < err[1]);
    assert_true(err[2] < 0.5 * err[1]);
    cvr_tf_destroy(tf);
}

/* ---- images ----------------------------------------------------------------------------- */

static void test_thread_invariance(void **state)
{
    (void)state;
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, "ogrid:9x33x5", &g), CVR_OK);
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
    double smin, smax, lo[3], hi[3];
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    cvr_grid_bounds(g, lo, hi);
    cvr_raycaster *rc = NULL;
    assert_int_equal(cvr_raycaster_create(NULL, g, &rc), CVR_OK);
    for (int persp = 0; persp < 2; persp++) {
        cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
        vp.width = 53, vp.height = 37, vp.fov = persp ? 30 : 0;
        cvr_camera cam;
        assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &cam), CVR_OK);
        cvr_image img[3] = {{0}, {0}, {0}};
        for (int t = 0; t < 3; t++) {
            cvr_raycast_opts opt = CVR_RAYCAST_OPTS_INIT;
            opt.threads = t + 1;
            opt.supersample = 2;
            opt.unit_distance = 0.3;
            cvr_raycast_stats st;
            assert_int_equal(cvr_raycaster_render(NULL, rc, tf, &cam, &opt, &img[t], &st), CVR_OK);
            assert_int_equal(st.rays, 4u * 53 * 37);
            assert_int_equal(st.lost, 0);
            assert_true(st.entries > st.rays_hit); /* the hole: some rays enter twice */
        }
        assert_memory_equal(img[0].f32, img[1].f32, 4 * 53 * 37 * sizeof(float));
        assert_memory_equal(img[0].f32, img[2].f32, 4 * 53 * 37 * sizeof(float));
        /* the 2x2 box filter: pixel (20, 15) is the mean of its four sub-rays */
        double sum[4] = {0, 0, 0, 0};
        for (int b = 0; b < 2; b++)
            for (int a = 0; a < 2; a++) {
                double o[3], d[3], rgba[4];
                cvr_camera_ray(&cam, 20 + (a + 0.5) / 2, 15 + (b + 0.5) / 2, o, d);
                cvr_raycast_opts opt = CVR_RAYCAST_OPTS_INIT;
                opt.unit_distance = 0.3;
                if (!persp) for (int k = 0; k < 3; k++) o[k] -= 1.0 * d[k];
                assert_int_equal(cvr_raycaster_trace(NULL, rc, tf, &opt, o, d, rgba, NULL), CVR_OK);
                for (int c = 0; c < 4; c++) sum[c] += 0.25 * rgba[c];
            }
        const float *px = img[0].f32 + 4 * ((size_t)(37 - 1 - 15) * 53 + 20);
        for (int c = 0; c < 4; c++) assert_true(fabs(px[c] - sum[c]) < 1e-6);
        for (int t = 0; t < 3; t++) cvr_image_free(&img[t]);
    }
    cvr_raycaster_destroy(rc);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
}

typedef struct prog {
    int calls, last, total;
} prog;
static void on_progress(void *user, int done, int total)
{
    prog *p = user;
    p->calls++;
    assert_true(done == p->last + 1); /* serialised, in order */
    p->last = done;
    p->total = total;
}

static void test_progress_and_background(void **state)
{
    (void)state;
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, "warped:9x9x9", &g), CVR_OK);
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
    cvr_tf_set_range(tf, 0, 1);
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = 24, vp.height = 19, vp.zoom = 0.5;
    cvr_camera cam;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &cam), CVR_OK);
    prog pr = {0, 0, 0};
    cvr_raycast_opts opt = CVR_RAYCAST_OPTS_INIT;
    opt.progress = on_progress, opt.progress_user = &pr, opt.threads = 2;
    opt.background[0] = 0.2, opt.background[1] = 0.4, opt.background[2] = 0.6, opt.background[3] = 1.0;
    cvr_image img = {0};
    assert_int_equal(cvr_raycast_render(NULL, g, tf, &cam, &opt, &img, NULL), CVR_OK);
    assert_int_equal(pr.calls, 19);
    assert_int_equal(pr.total, 19);
    assert_int_equal(img.type, CVR_PIXEL_F32);
    /* zoomed out: the corner pixel misses the grid and shows the background (premultiplied) */
    assert_true(img.f32[0] == 0.2f && img.f32[1] == 0.4f && img.f32[2] == 0.6f && img.f32[3] == 1.0f);
    cvr_image_free(&img);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
}

static void test_errors(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_raycaster *rc = NULL;
    assert_int_equal(cvr_raycaster_create(ctx, NULL, &rc), CVR_ERR_ARG);
    assert_int_equal(cvr_raycaster_create(ctx, NULL, NULL), CVR_ERR_ARG);
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, "box:3x3x3", &g), CVR_OK);
    cvr_grid_xyz(g)[5] = 1e200;
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    assert_int_equal(cvr_raycaster_create(ctx, g, &rc), CVR_ERR_UNSUPPORTED);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "1e100"));
    assert_null(rc);
    cvr_grid_xyz(g)[5] = 0.0;
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    assert_int_equal(cvr_raycaster_create(ctx, g, &rc), CVR_OK);
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
    double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = 8, vp.height = 8;
    cvr_camera cam;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &cam), CVR_OK);
    cvr_image img = {0};
    assert_int_equal(cvr_raycaster_render(ctx, NULL, tf, &cam, NULL, &img, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_raycaster_render(ctx, rc, NULL, &cam, NULL, &img, NULL), CVR_ERR_ARG);
    cvr_raycast_opts bad[6];
    for (int i = 0; i < 6; i++) {
        cvr_raycast_opts o = CVR_RAYCAST_OPTS_INIT;
        bad[i] = o;
    }
    bad[0].unit_distance = NAN;
    bad[1].intensity = -1.0;
    bad[2].supersample = 0;
    bad[3].threads = 300;
    bad[4].background[2] = 1.5;
    bad[5].min_transmittance = 1.0;
    const char *words[6] = {"unit distance", "intensity", "supersample", "threads", "background", "min_transmittance"};
    for (int i = 0; i < 6; i++) {
        assert_int_equal(cvr_raycaster_render(ctx, rc, tf, &cam, &bad[i], &img, NULL), CVR_ERR_ARG);
        assert_non_null(strstr(cvr_ctx_errmsg(ctx), words[i]));
        double o[3] = {0, 0, -1}, d[3] = {0, 0, 1}, rgba[4];
        assert_int_equal(cvr_raycaster_trace(ctx, rc, tf, &bad[i], o, d, rgba, NULL), CVR_ERR_ARG);
    }
    cvr_camera c2 = cam;
    c2.width = 0;
    assert_int_equal(cvr_raycaster_render(ctx, rc, tf, &c2, NULL, &img, NULL), CVR_ERR_ARG);
    double o[3] = {0, 0, -1}, d0[3] = {0, 0, 0}, dn[3] = {NAN, 0, 1}, rgba[4];
    assert_int_equal(cvr_raycaster_trace(ctx, rc, tf, NULL, o, d0, rgba, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_raycaster_trace(ctx, rc, tf, NULL, o, dn, rgba, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_raycaster_trace(ctx, rc, tf, NULL, NULL, dn, rgba, NULL), CVR_ERR_ARG);
    assert_null(img.f32);
    cvr_raycaster_destroy(rc);
    cvr_raycaster_destroy(NULL);
    assert_int_equal(cvr_raycaster_num_boundary_tris(NULL), 0);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_conforming_split),
        cmocka_unit_test(test_orient_exact),
        cmocka_unit_test(test_box_constant_oblique),
        cmocka_unit_test(test_linear_ramp),
        cmocka_unit_test(test_breakpoints),
        cmocka_unit_test(test_grazing_rays),
        cmocka_unit_test(test_aligned_views),
        cmocka_unit_test(test_degenerate),
        cmocka_unit_test(test_ogrid_two_segments),
        cmocka_unit_test(test_refinement),
        cmocka_unit_test(test_thread_invariance),
        cmocka_unit_test(test_progress_and_background),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
