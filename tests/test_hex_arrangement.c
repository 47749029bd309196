/* test_hex_arrangement.c — the sweep-line arrangement of a projected hexahedron (section 2.4):
 * the unit cube face-on, edge-on, corner-on; random convex and degenerate hexahedra tiling their
 * hull with thickness integrating to the volume; the paper's assumptions; the fallback. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <string.h>
#include <stdlib.h>
#include "cvr.h"

#define PI_4 0.78539816339744830962

typedef struct rng { uint64_t s; } rng;
static double urand(rng *r) /* xorshift64*, [0, 1) */
{
    r->s ^= r->s >> 12;
    r->s ^= r->s << 25;
    r->s ^= r->s >> 27;
    return (double)((r->s * 2685821657736338717ull) >> 11) * (1.0 / 9007199254740992.0);
}
static double srand1(rng *r) { return 2.0 * urand(r) - 1.0; }

static void cube_corner(int n, double c[3])
{
    c[0] = n & 1;
    c[1] = (n >> 1) & 1;
    c[2] = (n >> 2) & 1;
}

/* Volume enclosed by the A1 triangles (divergence theorem), absolute value. */
static double hex_volume(double p[8][3])
{
    double v = 0.0;
    for (int t = 0; t < 12; t++) {
        const double *a = p[cvr_hex_triangles[t][0]], *b = p[cvr_hex_triangles[t][1]], *c = p[cvr_hex_triangles[t][2]];
        v += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
    }
    return fabs(v) / 6.0;
}

static double tri_area(double ax, double ay, double bx, double by, double cx, double cy)
{
    return 0.5 * ((bx - ax) * (cy - ay) - (by - ay) * (cx - ax));
}

static double poly_area(const cvr_hex_arrangement *A, int q)
{
    const int *ix = &A->poly_idx[A->poly_start[q]];
    int n = A->poly_start[q + 1] - A->poly_start[q];
    double a = 0.0;
    const cvr_proj_vertex *v = A->vert;
    for (int i = 1; i + 1 < n; i++)
        a += tri_area(v[ix[0]].x, v[ix[0]].y, v[ix[i]].x, v[ix[i]].y, v[ix[i + 1]].x, v[ix[i + 1]].y);
    return a;
}

/* Integral of the thickness over the polygons (exact for linear thickness: fan triangles). */
static double thick_integral(const cvr_hex_arrangement *A)
{
    double sum = 0.0;
    const cvr_proj_vertex *v = A->vert;
    for (int q = 0; q < A->n_polys; q++) {
        const int *ix = &A->poly_idx[A->poly_start[q]];
        int n = A->poly_start[q + 1] - A->poly_start[q];
        for (int i = 1; i + 1 < n; i++) {
            const cvr_proj_vertex *a = &v[ix[0]], *b = &v[ix[i]], *c = &v[ix[i + 1]];
            double t = (a->z_front - a->z_back) + (b->z_front - b->z_back) + (c->z_front - c->z_back);
            sum += tri_area(a->x, a->y, b->x, b->y, c->x, c->y) * t / 3.0;
        }
    }
    return sum;
}

/* Independent convex hull area of the projected corners (monotone chain). */
static double hull_area(double p[8][3])
{
    double q[8][2];
    for (int i = 0; i < 8; i++) { q[i][0] = p[i][0]; q[i][1] = p[i][1]; }
    for (int i = 1; i < 8; i++)
        for (int j = i; j > 0 && (q[j][0] < q[j - 1][0] || (q[j][0] == q[j - 1][0] && q[j][1] < q[j - 1][1])); j--) {
            double t0 = q[j][0], t1 = q[j][1];
            q[j][0] = q[j - 1][0]; q[j][1] = q[j - 1][1]; q[j - 1][0] = t0; q[j - 1][1] = t1;
        }
    double h[17][2];
    int k = 0;
    for (int i = 0; i < 8; i++) {
        while (k >= 2 && tri_area(h[k - 2][0], h[k - 2][1], h[k - 1][0], h[k - 1][1], q[i][0], q[i][1]) <= 0) k--;
        h[k][0] = q[i][0]; h[k][1] = q[i][1]; k++;
    }
    for (int i = 6, lo = k + 1; i >= 0; i--) {
        while (k >= lo && tri_area(h[k - 2][0], h[k - 2][1], h[k - 1][0], h[k - 1][1], q[i][0], q[i][1]) <= 0) k--;
        h[k][0] = q[i][0]; h[k][1] = q[i][1]; k++;
    }
    double a = 0.0;
    for (int i = 1; i + 1 < k - 1; i++) a += tri_area(h[0][0], h[0][1], h[i][0], h[i][1], h[i + 1][0], h[i + 1][1]);
    return a;
}

/* Ray-cast oracle: thickness at (x, y) = max - min depth over the A1 triangles above it. */
static double ray_thickness(double p[8][3], double x, double y, int *hits)
{
    double zf = -INFINITY, zb = INFINITY;
    *hits = 0;
    for (int t = 0; t < 12; t++) {
        const double *a = p[cvr_hex_triangles[t][0]], *b = p[cvr_hex_triangles[t][1]], *c = p[cvr_hex_triangles[t][2]];
        double det = tri_area(a[0], a[1], b[0], b[1], c[0], c[1]);
        if (fabs(det) < 1e-14) continue;
        double lb = tri_area(a[0], a[1], x, y, c[0], c[1]) / det, lc = tri_area(a[0], a[1], b[0], b[1], x, y) / det;
        double la = 1 - lb - lc;
        if (la < -1e-12 || lb < -1e-12 || lc < -1e-12) continue;
        double z = la * a[2] + lb * b[2] + lc * c[2];
        zf = fmax(zf, z);
        zb = fmin(zb, z);
        (*hits)++;
    }
    return *hits ? zf - zb : 0.0;
}

/* Check: polygons convex & ccw, areas sum to the hull area, sample points in exactly one
 * polygon inside the hull and none outside; thickness integral = volume (tolerance vtol);
 * with exact_thick, interpolated thickness at samples matches the ray-cast oracle. */
static void check_tiling_n(double p[8][3], const cvr_hex_arrangement *A, double vtol, int exact_thick, rng *r, int nsamples)
{
    double area = 0.0;
    for (int q = 0; q < A->n_polys; q++) {
        int n = A->poly_start[q + 1] - A->poly_start[q];
        assert_true(n >= 3);
        const int *ix = &A->poly_idx[A->poly_start[q]];
        for (int i = 0; i < n; i++) { /* convex, counterclockwise (collinear allowed) */
            const cvr_proj_vertex *a = &A->vert[ix[i]], *b = &A->vert[ix[(i + 1) % n]], *c = &A->vert[ix[(i + 2) % n]];
            assert_true(tri_area(a->x, a->y, b->x, b->y, c->x, c->y) >= -1e-12);
        }
        double pa = poly_area(A, q);
        assert_true(pa > 0.0);
        area += pa;
    }
    for (int v = 0; v < A->n_verts; v++) assert_true(A->vert[v].z_front >= A->vert[v].z_back);
    double ha = hull_area(p);
    if (!(fabs(area - ha) <= 1e-9 * ha)) {
        for (int n = 0; n < 8; n++) print_message("p[%d] = {%.17g, %.17g, %.17g}\n", n, p[n][0], p[n][1], p[n][2]);
        for (int q = 0; q < A->n_polys; q++) {
            print_message("poly %d:", q);
            for (int i = A->poly_start[q]; i < A->poly_start[q + 1]; i++) print_message(" %d(%.4g,%.4g)", A->poly_idx[i], A->vert[A->poly_idx[i]].x, A->vert[A->poly_idx[i]].y);
            print_message("\n");
        }
        fail_msg("polygon area %.17g, hull area %.17g", area, ha);
    }
    double vol = hex_volume(p);
    double ti = thick_integral(A);
    if (fabs(ti - vol) > vtol * vol) fail_msg("thickness integral %.17g, volume %.17g", ti, vol);
    /* samples */
    double xl = p[0][0], xh = xl, yl = p[0][1], yh = yl;
    for (int n = 1; n < 8; n++) {
        xl = fmin(xl, p[n][0]); xh = fmax(xh, p[n][0]);
        yl = fmin(yl, p[n][1]); yh = fmax(yh, p[n][1]);
    }
    double L = fmax(xh - xl, yh - yl);
    for (int k = 0; k < nsamples; k++) {
        double x = xl + (xh - xl) * urand(r), y = yl + (yh - yl) * urand(r);
        int count = 0, near = 0, which = -1;
        for (int q = 0; q < A->n_polys && !near; q++) {
            int n = A->poly_start[q + 1] - A->poly_start[q];
            const int *ix = &A->poly_idx[A->poly_start[q]];
            int in = 1;
            for (int i = 0; i < n; i++) {
                const cvr_proj_vertex *a = &A->vert[ix[i]], *b = &A->vert[ix[(i + 1) % n]];
                double len = hypot(b->x - a->x, b->y - a->y);
                double o = 2.0 * tri_area(a->x, a->y, b->x, b->y, x, y);
                if (fabs(o) <= 1e-9 * L * len) near = 1;
                if (o < 0) in = 0;
            }
            if (in) { count++; which = q; }
        }
        if (near) continue;
        int hits;
        double tr = ray_thickness(p, x, y, &hits);
        if (hits == 0) {
            assert_int_equal(count, 0);
            continue;
        }
        assert_int_equal(count, 1);
        if (exact_thick) { /* linear interpolation in the containing polygon's fan */
            int n = A->poly_start[which + 1] - A->poly_start[which];
            const int *ix = &A->poly_idx[A->poly_start[which]];
            const cvr_proj_vertex *v0 = &A->vert[ix[0]];
            for (int i = 1; i + 1 < n; i++) {
                const cvr_proj_vertex *b = &A->vert[ix[i]], *c = &A->vert[ix[i + 1]];
                double det = tri_area(v0->x, v0->y, b->x, b->y, c->x, c->y);
                if (det <= 0) continue;
                double lb = tri_area(v0->x, v0->y, x, y, c->x, c->y) / det, lc = tri_area(v0->x, v0->y, b->x, b->y, x, y) / det;
                double la = 1 - lb - lc;
                if (la < -1e-12 || lb < -1e-12 || lc < -1e-12) continue;
                double ti2 = la * (v0->z_front - v0->z_back) + lb * (b->z_front - b->z_back) + lc * (c->z_front - c->z_back);
                if (fabs(ti2 - tr) > 1e-8 * L) fail_msg("thickness %.17g vs oracle %.17g", ti2, tr);
                break;
            }
        }
    }
}

static void check_tiling(double p[8][3], const cvr_hex_arrangement *A, double vtol, int exact_thick, rng *r)
{
    check_tiling_n(p, A, vtol, exact_thick, r, 300);
}

static void transform(double M[3][3], const double t[3], double c[8][3], double p[8][3])
{
    for (int n = 0; n < 8; n++)
        for (int i = 0; i < 3; i++) p[n][i] = M[i][0] * c[n][0] + M[i][1] * c[n][1] + M[i][2] * c[n][2] + t[i];
}

static void unit_cube(double c[8][3])
{
    for (int n = 0; n < 8; n++) cube_corner(n, c[n]);
}

static void scalars(double s[8])
{
    for (int n = 0; n < 8; n++) s[n] = 0.25 * n - 0.5;
}

static void test_face_on(void **state)
{
    (void)state;
    static cvr_hex_arrangement A;
    double p[8][3], s[8];
    unit_cube(p);
    scalars(s);
    assert_int_equal(cvr_hex_arrangement_build(&p[0][0], s, 0, &A, NULL), CVR_OK);
    assert_int_equal(A.n_polys, 1);
    assert_int_equal(A.poly_start[1], 4);
    assert_int_equal(A.n_corner_verts, 4); /* D2: corners n and n+4 coalesce */
    for (int i = 0; i < 4; i++) {
        const cvr_proj_vertex *v = &A.vert[A.poly_idx[i]];
        assert_true(v->z_front - v->z_back == 1.0);
        assert_true(v->z_front == 1.0);
    }
    /* entry scalar is the +k corner's (z = 1 nearer), exit the -k corner's */
    const cvr_proj_vertex *v0 = &A.vert[A.corner_vertex[0]];
    assert_true(v0->s_front == s[4] && v0->s_back == s[0]);
    assert_int_equal(A.n_hull, 4);
    static rng r = {0x1234567};
    check_tiling(p, &A, 1e-12, 1, &r);
    /* a box seen face-on, also with diagonals on */
    double M[3][3] = {{2.5, 0, 0}, {0, 0.75, 0}, {0, 0, 3.25}}, t[3] = {-1, 2, 0.5}, c[8][3];
    unit_cube(c);
    transform(M, t, c, p);
    assert_int_equal(cvr_hex_arrangement_build(&p[0][0], s, CVR_ARR_DIAGONALS, &A, NULL), CVR_OK);
    assert_int_equal(A.n_polys, 1);
    check_tiling(p, &A, 1e-12, 1, &r);
}

static void edge_on(double c45, double s45, double p[8][3])
{
    for (int n = 0; n < 8; n++) {
        double q[3];
        cube_corner(n, q);
        p[n][0] = c45 * q[0] - s45 * q[2];
        p[n][1] = q[1];
        p[n][2] = s45 * q[0] + c45 * q[2];
    }
}

static void test_edge_on(void **state)
{
    (void)state;
    static cvr_hex_arrangement A;
    double p[8][3], s[8];
    scalars(s);
    double h = sqrt(0.5);
    edge_on(h, h, p); /* exact: corners 0 and 5 (2 and 7) share x' = 0 */
    assert_int_equal(cvr_hex_arrangement_build(&p[0][0], s, 0, &A, NULL), CVR_OK);
    assert_int_equal(A.n_polys, 2);
    for (int q = 0; q < 2; q++) {
        assert_int_equal(A.poly_start[q + 1] - A.poly_start[q], 4);
        assert_true(fabs(poly_area(&A, q) - h) < 1e-15);
    }
    /* the middle edge is thick (sqrt 2), the outer ones 0 */
    const cvr_proj_vertex *m = &A.vert[A.corner_vertex[0]];
    assert_true(fabs(m->z_front - m->z_back - 2 * h) < 1e-15);
    const cvr_proj_vertex *o = &A.vert[A.corner_vertex[1]];
    assert_true(o->z_front == o->z_back);
    static rng r = {0x7777};
    check_tiling(p, &A, 1e-12, 1, &r);
    /* D2: cos and sin of pi/4 differ by an ulp: still 2 polygons */
    edge_on(cos(PI_4), sin(PI_4), p);
    assert_int_equal(cvr_hex_arrangement_build(&p[0][0], s, CVR_ARR_DIAGONALS, &A, NULL), CVR_OK);
    assert_int_equal(A.n_polys, 2);
    check_tiling(p, &A, 1e-12, 1, &r);
}

static void corner_on(const double axis_scale[3], double p[8][3])
{
    double u[3] = {1 / sqrt(2.0), -1 / sqrt(2.0), 0}, v[3] = {1 / sqrt(6.0), 1 / sqrt(6.0), -2 / sqrt(6.0)};
    double w[3] = {1 / sqrt(3.0), 1 / sqrt(3.0), 1 / sqrt(3.0)};
    for (int n = 0; n < 8; n++) {
        double q[3];
        cube_corner(n, q);
        for (int i = 0; i < 3; i++) q[i] *= axis_scale[i];
        p[n][0] = u[0] * q[0] + u[1] * q[1] + u[2] * q[2];
        p[n][1] = v[0] * q[0] + v[1] * q[1] + v[2] * q[2];
        p[n][2] = w[0] * q[0] + w[1] * q[1] + w[2] * q[2];
    }
}

static void test_corner_on(void **state)
{
    (void)state;
    static cvr_hex_arrangement A;
    double p[8][3], s[8], one[3] = {1, 1, 1};
    scalars(s);
    corner_on(one, p);
    assert_true(p[7][0] == 0.0 && p[7][1] == 0.0);
    for (unsigned fl = 0; fl <= CVR_ARR_DIAGONALS; fl++) {
        assert_int_equal(cvr_hex_arrangement_build(&p[0][0], s, fl, &A, NULL), CVR_OK);
        assert_int_equal(A.n_polys, 6);
        int centre = A.corner_vertex[0];
        assert_int_equal(A.corner_vertex[7], centre);
        for (int q = 0; q < 6; q++) {
            assert_int_equal(A.poly_start[q + 1] - A.poly_start[q], 3);
            int has = 0;
            for (int i = A.poly_start[q]; i < A.poly_start[q + 1]; i++) {
                const cvr_proj_vertex *v = &A.vert[A.poly_idx[i]];
                if (A.poly_idx[i] == centre) has = 1;
                else assert_true(fabs(v->z_front - v->z_back) < 1e-15);
            }
            assert_true(has);
        }
        const cvr_proj_vertex *c = &A.vert[centre];
        assert_true(fabs(c->z_front - c->z_back - sqrt(3.0)) < 1e-15);
        assert_true(c->s_front == s[7] && c->s_back == s[0]);
        assert_int_equal(A.n_hull, 6);
        static rng r = {0x31337};
        check_tiling(p, &A, 1e-12, 1, &r);
    }
    /* a stretched box along the diagonal: the centre is not coalesced any more, 2 thick
     * interior corner vertices found by the opposite-surface search */
    double sc[3] = {1.0, 1.3, 0.7};
    corner_on(sc, p);
    assert_int_equal(cvr_hex_arrangement_build(&p[0][0], s, 0, &A, NULL), CVR_OK);
    static rng r2 = {0x4242};
    check_tiling(p, &A, 1e-12, 1, &r2);
}

/* Random convex hexahedron: an affine image of the cube, optionally perturbed (rejecting
 * perturbations that make the A1 boundary non-convex). */
static int is_convex(double p[8][3])
{
    double sgn = 0;
    for (int t = 0; t < 12; t++) {
        const double *a = p[cvr_hex_triangles[t][0]], *b = p[cvr_hex_triangles[t][1]], *c = p[cvr_hex_triangles[t][2]];
        double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        double nrm[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
        for (int n = 0; n < 8; n++) {
            double d = nrm[0] * (p[n][0] - a[0]) + nrm[1] * (p[n][1] - a[1]) + nrm[2] * (p[n][2] - a[2]);
            if (sgn == 0 && fabs(d) > 1e-9) sgn = d > 0 ? 1 : -1;
            if (sgn != 0 && d * sgn < -1e-12) return 0;
        }
    }
    return 1;
}

static void random_hex(rng *r, double pert, double p[8][3])
{
    for (;;) {
        double M[3][3], t[3], c[8][3];
        for (int i = 0; i < 3; i++) {
            for (int j = 0; j < 3; j++) M[i][j] = srand1(r);
            t[i] = 3 * srand1(r);
        }
        double det = M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                     M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
        if (fabs(det) < 0.05) continue;
        unit_cube(c);
        for (int n = 0; n < 8; n++)
            for (int i = 0; i < 3; i++) c[n][i] += pert * srand1(r);
        transform(M, t, c, p);
        if (is_convex(p)) return;
    }
}

static void test_random_convex(void **state)
{
    (void)state;
    static cvr_hex_arrangement A;
    rng r = {0x9E3779B97F4A7C15ull};
    double s[8];
    scalars(s);
    int maxp = 0;
    double maxerr = 0.0;
    for (int it = 0; it < 400; it++) {
        double p[8][3];
        random_hex(&r, it < 200 ? 0.0 : 0.08, p);
        for (int n = 0; n < 8; n++) s[n] = srand1(&r);
        cvr_status st = cvr_hex_arrangement_build(&p[0][0], s, CVR_ARR_DIAGONALS, &A, NULL);
        assert_int_equal(st, CVR_OK);
        check_tiling(p, &A, 1e-9, 1, &r);
        if (A.n_polys > maxp) maxp = A.n_polys;
        /* paper mode (12 edges): exact for planar faces, close for perturbed ones */
        st = cvr_hex_arrangement_build(&p[0][0], s, 0, &A, NULL);
        assert_int_equal(st, CVR_OK);
        if (it < 200) assert_true(A.n_polys <= 7);
        check_tiling(p, &A, it < 200 ? 1e-9 : 0.3, it < 200, &r);
        maxerr = fmax(maxerr, fabs(thick_integral(&A) / hex_volume(p) - 1));
    }
    print_message("paper mode (12 edges), faces bent by up to 0.08: max volume error %.3g; most polygons %d\n", maxerr, maxp);
    assert_true(maxp >= 7);
}

/* Views within 1e-1 .. 1e-17 radians of the exact face-on, edge-on and corner-on views of the
 * cube, a prism and a tetrahedron (some also turned by quarter turns in the screen): the
 * coalescing tolerance (D2), outer-face slivers (D6) and crossing-order repair (R1) are all
 * met here (the stream was kept from the stress run that found them); every cell must build,
 * tile its hull and integrate to its volume. */
static void rot3(double ax, double ay, double az, double R[3][3])
{
    double cx = cos(ax), sx = sin(ax), cy = cos(ay), sy = sin(ay), cz = cos(az), sz = sin(az);
    double X[3][3] = {{1, 0, 0}, {0, cx, -sx}, {0, sx, cx}}, Y[3][3] = {{cy, 0, sy}, {0, 1, 0}, {-sy, 0, cy}};
    double Z[3][3] = {{cz, -sz, 0}, {sz, cz, 0}, {0, 0, 1}}, T[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            T[i][j] = 0;
            for (int k = 0; k < 3; k++) T[i][j] += Y[i][k] * X[k][j];
        }
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            R[i][j] = 0;
            for (int k = 0; k < 3; k++) R[i][j] += Z[i][k] * T[k][j];
        }
}

static void test_near_degenerate_views(void **state)
{
    (void)state;
    static cvr_hex_arrangement A;
    rng r = {88172645463325252ull}, rs = {2024};
    double s[8] = {0, 1, 2, 3, 4, 5, 6, 7};
    const double base[3][2] = {{0, 0}, {PI_4, 0}, {0.61547970867038734, PI_4}}; /* atan(1/sqrt 2) */
    for (int it = 0; it < 3000; it++) {
        double R[3][3], p[8][3];
        int b = it % 3;
        double e = pow(10, -1 - 16 * urand(&r));
        double ax = base[b][0] + e * (2 * urand(&r) - 1), ay = base[b][1] + e * (2 * urand(&r) - 1), az = e * (2 * urand(&r) - 1);
        if (it % 7 == 0) az = (int)(urand(&r) * 4) * 2 * PI_4;
        rot3(ax, ay, az, R);
        int deg = (int)(urand(&r) * 3);
        for (int n = 0; n < 8; n++) {
            int m = n;
            if (deg == 1 && (n == 3 || n == 7)) m = n - 1;                    /* prism */
            if (deg == 2) m = n == 1 ? 0 : n == 3 ? 2 : n == 6 ? 4 : n == 7 ? 5 : n; /* tetrahedron */
            double q[3];
            cube_corner(m, q);
            for (int i = 0; i < 3; i++) p[n][i] = R[i][0] * q[0] + R[i][1] * q[1] + R[i][2] * q[2];
        }
        for (unsigned fl = 0; fl <= CVR_ARR_DIAGONALS; fl++) {
            cvr_status st = cvr_hex_arrangement_build(&p[0][0], s, fl, &A, NULL);
            if (st != CVR_OK) fail_msg("view %d (e = %g) flags %u: %s", it, e, fl, cvr_status_str(st));
            check_tiling_n(p, &A, 1e-9, 0, &rs, 20);
        }
    }
}

/* Random boxes seen at exact 90-degree views (the paper's problem case): coalesced corners. */
static void test_random_axis_views(void **state)
{
    (void)state;
    static cvr_hex_arrangement A;
    rng r = {42};
    double s[8];
    scalars(s);
    for (int it = 0; it < 100; it++) {
        double M[3][3] = {{0}}, t[3], c[8][3], p[8][3];
        int perm = it % 3;
        for (int i = 0; i < 3; i++) {
            M[i][(i + perm) % 3] = 0.2 + urand(&r);
            t[i] = srand1(&r);
        }
        unit_cube(c);
        transform(M, t, c, p);
        assert_int_equal(cvr_hex_arrangement_build(&p[0][0], s, CVR_ARR_DIAGONALS, &A, NULL), CVR_OK);
        assert_int_equal(A.n_polys, 1);
        check_tiling(p, &A, 1e-12, 1, &r);
    }
}

/* Degenerate hexahedra within the assumptions: prisms (edges 2-3, 6-7 collapsed) and
 * tetrahedra (0=1, 2=3, 4=6, 5=7) under random affine maps and views. */
static void test_degenerate(void **state)
{
    (void)state;
    static cvr_hex_arrangement A;
    rng r = {0xC0FFEE};
    double s[8];
    scalars(s);
    for (int it = 0; it < 200; it++) {
        double p[8][3];
        random_hex(&r, 0.0, p);
        double expect;
        if (it & 1) {
            memcpy(p[3], p[2], sizeof p[2]);
            memcpy(p[7], p[6], sizeof p[6]);
            double u[3], v[3], w[3];
            for (int i = 0; i < 3; i++) { u[i] = p[1][i] - p[0][i]; v[i] = p[2][i] - p[0][i]; w[i] = p[4][i] - p[0][i]; }
            expect = fabs(u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) + u[2] * (v[0] * w[1] - v[1] * w[0])) / 2;
        } else {
            memcpy(p[1], p[0], sizeof p[0]);
            memcpy(p[3], p[2], sizeof p[2]);
            memcpy(p[6], p[4], sizeof p[4]);
            memcpy(p[7], p[5], sizeof p[5]);
            double u[3], v[3], w[3];
            for (int i = 0; i < 3; i++) { u[i] = p[2][i] - p[0][i]; v[i] = p[4][i] - p[0][i]; w[i] = p[5][i] - p[0][i]; }
            expect = fabs(u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) + u[2] * (v[0] * w[1] - v[1] * w[0])) / 6;
        }
        assert_true(fabs(hex_volume(p) - expect) <= 1e-12 * expect);
        assert_int_equal(cvr_hex_check_assumptions(&p[0][0], NULL), CVR_OK);
        for (unsigned fl = 0; fl <= CVR_ARR_DIAGONALS; fl++) {
            assert_int_equal(cvr_hex_arrangement_build(&p[0][0], s, fl, &A, NULL), CVR_OK);
            check_tiling(p, &A, 1e-9, 1, &r);
        }
    }
}

static void test_assumptions(void **state)
{
    (void)state;
    static cvr_hex_arrangement A;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    double p[8][3], s[8], M[3][3] = {{0.9, 0.2, -0.3}, {0.1, 1.1, 0.25}, {0.3, -0.2, 0.8}}, t[3] = {0, 0, 0}, c[8][3];
    scalars(s);
    unit_cube(c);
    /* assumption 1: two adjacent zero-length edges (0-1 and 0-2: face -k collapsed to a
     * point, a pyramid) */
    transform(M, t, c, p);
    memcpy(p[1], p[0], sizeof p[0]);
    memcpy(p[2], p[0], sizeof p[0]);
    memcpy(p[3], p[0], sizeof p[0]);
    assert_int_equal(cvr_hex_arrangement_build(&p[0][0], s, 0, &A, ctx), CVR_ERR_DEGENERATE);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "assumption 1"));
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "corner 0"));
    assert_int_equal(A.n_polys, 0);
    assert_int_equal(cvr_hex_check_assumptions(&p[0][0], ctx), CVR_ERR_DEGENERATE);
    /* the fallback: the sweep without the checks is still exact */
    assert_int_equal(cvr_hex_arrangement_fallback(&p[0][0], s, 0, &A), CVR_OK);
    assert_int_equal(A.used_fallback, 0);
    rng r = {5};
    check_tiling(p, &A, 1e-9, 1, &r);
    double detM = M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                  M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
    assert_true(fabs(thick_integral(&A) - fabs(detM) / 3) < 1e-12);
    /* assumption 2: faces -k {0,1,2,3} and -i {0,2,4,6} both flat (collinear corners) */
    double q[8][3] = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {4, 0, 0}, {1, 1, 1}, {5, 0, 0}, {2, 1, 2}};
    assert_int_equal(cvr_hex_arrangement_build(&q[0][0], s, 0, &A, ctx), CVR_ERR_DEGENERATE);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "assumption 2"));
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "-i"));
    assert_int_equal(cvr_hex_arrangement_fallback(&q[0][0], s, 0, &A), CVR_OK);
    for (int v = 0; v < A.n_verts; v++) assert_true(isfinite(A.vert[v].z_front) && isfinite(A.vert[v].z_back));
    /* bad arguments */
    assert_int_equal(cvr_hex_arrangement_build(NULL, s, 0, &A, ctx), CVR_ERR_ARG);
    assert_int_equal(cvr_hex_arrangement_build(&p[0][0], s, 0, NULL, ctx), CVR_ERR_ARG);
    assert_int_equal(cvr_hex_check_assumptions(NULL, ctx), CVR_ERR_ARG);
    transform(M, t, c, p);
    p[5][1] = NAN;
    assert_int_equal(cvr_hex_arrangement_build(&p[0][0], s, 0, &A, ctx), CVR_ERR_NONFINITE);
    assert_int_equal(cvr_hex_arrangement_fallback(&p[0][0], s, 0, &A), CVR_ERR_NONFINITE);
    assert_int_equal(cvr_hex_arrangement_fallback(&p[0][0], s, 0, NULL), CVR_ERR_ARG);
    /* A3: coordinates whose products overflow (fuzzing found NaN vertices near 1e156 and 11
     * corner vertices near 1e298) are refused; just inside the range still builds */
    const double scales[3] = {1.8e156, 7.8e298, 0x1p101};
    for (int k = 0; k < 3; k++) {
        double h[8][3];
        for (int n = 0; n < 8; n++)
            for (int a = 0; a < 3; a++) h[n][a] = ((n >> a) & 1) * scales[k] + 0.25 * n;
        assert_int_equal(cvr_hex_arrangement_build(&h[0][0], s, 0, &A, ctx), CVR_ERR_NONFINITE);
        assert_non_null(strstr(cvr_ctx_errmsg(ctx), "A3"));
        assert_int_equal(cvr_hex_arrangement_fallback(&h[0][0], s, 0, &A), CVR_ERR_NONFINITE);
    }
    {
        double h[8][3];
        for (int n = 0; n < 8; n++)
            for (int a = 0; a < 3; a++) h[n][a] = ((n >> a) & 1) * 0x1p99;
        assert_int_equal(cvr_hex_arrangement_build(&h[0][0], s, 0, &A, ctx), CVR_OK);
        for (int v = 0; v < A.n_verts; v++)
            assert_true(isfinite(A.vert[v].x) && isfinite(A.vert[v].y) && isfinite(A.vert[v].z_front));
        double big[8];
        for (int n = 0; n < 8; n++) big[n] = n & 1 ? 0x1p1001 : 0.0;
        assert_int_equal(cvr_hex_arrangement_build(&h[0][0], big, 0, &A, ctx), CVR_ERR_NONFINITE);
    }
    cvr_ctx_destroy(ctx);
}

/* A non-convex (folded) cell: the sweep reports CVR_ERR_DEGENERATE and the fallback's hull
 * fan covers the hull with thickness from ray casting. */
static void test_nonconvex_fallback(void **state)
{
    (void)state;
    static cvr_hex_arrangement A;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    double s[8];
    scalars(s);
    /* the cube with corner 7 pushed to its centre, seen with y along the main diagonal: corner
     * 7 is a local extreme in y inside the projection, impossible for a convex cell */
    double p[8][3];
    double ey[3] = {1 / sqrt(3.0), 1 / sqrt(3.0), 1 / sqrt(3.0)}, ez[3] = {1 / sqrt(2.0), -1 / sqrt(2.0), 0};
    double ex[3] = {ey[1] * ez[2] - ey[2] * ez[1], ey[2] * ez[0] - ey[0] * ez[2], ey[0] * ez[1] - ey[1] * ez[0]};
    for (int n = 0; n < 8; n++) {
        double q[3];
        cube_corner(n, q);
        if (n == 7) q[0] = q[1] = q[2] = 0.5;
        p[n][0] = ex[0] * q[0] + ex[1] * q[1] + ex[2] * q[2];
        p[n][1] = ey[0] * q[0] + ey[1] * q[1] + ey[2] * q[2] + 0.01 * q[0];
        p[n][2] = ez[0] * q[0] + ez[1] * q[1] + ez[2] * q[2];
    }
    cvr_status st = cvr_hex_arrangement_build(&p[0][0], s, 0, &A, ctx);
    assert_int_equal(st, CVR_ERR_DEGENERATE);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "not convex"));
    assert_int_equal(cvr_hex_arrangement_build(&p[0][0], s, CVR_ARR_DIAGONALS, &A, ctx), CVR_ERR_DEGENERATE);
    assert_int_equal(cvr_hex_arrangement_fallback(&p[0][0], s, 0, &A), CVR_OK);
    assert_int_equal(A.used_fallback, 1);
    double area = 0;
    for (int q = 0; q < A.n_polys; q++) area += poly_area(&A, q);
    assert_true(fabs(area - hull_area(p)) <= 1e-12 * area);
    assert_int_equal(A.n_polys, A.n_hull);
    double ti = thick_integral(&A);
    print_message("hull-fan fallback: thickness integral %.6f, volume %.6f\n", ti, hex_volume(p));
    assert_true(ti > 0.5 * hex_volume(p) && ti < 2 * hex_volume(p));
    cvr_ctx_destroy(ctx);
}

static void test_deterministic(void **state)
{
    (void)state;
    static cvr_hex_arrangement A, B;
    rng r = {77};
    double s[8];
    scalars(s);
    for (int it = 0; it < 50; it++) {
        double p[8][3];
        random_hex(&r, 0.05, p);
        memset(&A, 0, sizeof A);
        memset(&B, 0xA5, sizeof B);
        assert_int_equal(cvr_hex_arrangement_build(&p[0][0], s, CVR_ARR_DIAGONALS, &A, NULL), CVR_OK);
        assert_int_equal(cvr_hex_arrangement_build(&p[0][0], s, CVR_ARR_DIAGONALS, &B, NULL), CVR_OK);
        assert_int_equal(A.n_polys, B.n_polys);
        assert_int_equal(A.n_verts, B.n_verts);
        assert_memory_equal(A.vert, B.vert, (size_t)A.n_verts * sizeof A.vert[0]);
        assert_memory_equal(A.poly_idx, B.poly_idx, (size_t)A.poly_start[A.n_polys] * sizeof(int));
        assert_memory_equal(A.hull, B.hull, (size_t)A.n_hull * sizeof(int));
    }
}

/* A projection of zero area (a flat cell seen edge-on): no polygons, CVR_OK. */
static void test_zero_area(void **state)
{
    (void)state;
    static cvr_hex_arrangement A;
    double p[8][3], s[8];
    scalars(s);
    for (int n = 0; n < 8; n++) {
        p[n][0] = (n & 1) + 0.5 * ((n >> 1) & 1);
        p[n][1] = 0.0;
        p[n][2] = (n >> 2) & 1;
    }
    assert_int_equal(cvr_hex_arrangement_build(&p[0][0], s, CVR_ARR_NO_CHECKS, &A, NULL), CVR_OK);
    assert_int_equal(A.n_polys, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_face_on),
        cmocka_unit_test(test_edge_on),
        cmocka_unit_test(test_corner_on),
        cmocka_unit_test(test_random_convex),
        cmocka_unit_test(test_random_axis_views),
        cmocka_unit_test(test_near_degenerate_views),
        cmocka_unit_test(test_degenerate),
        cmocka_unit_test(test_assumptions),
        cmocka_unit_test(test_nonconvex_fallback),
        cmocka_unit_test(test_deterministic),
        cmocka_unit_test(test_zero_area),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
