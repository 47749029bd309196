/* test_segment_series.c — rule I6 of src/view/segment_integral.c (the piece weights of a
 * small-extinction piece by their power series in the end depths a0, a1, below 1/8) against a
 * reference that shares neither the series nor the closed forms: Gauss–Legendre quadrature in
 * long double of the weights' defining integrals. A grid of (a0, a1) across the series' domain,
 * its degree tiers' edges and the switch to I2-I3 at 1/8, random pieces, and the continuity of
 * the weights across each of those edges. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "cvr/raycast.h"
#include <float.h>
#include <math.h>
#include <stdio.h>

/* ---- the reference: 16-point Gauss–Legendre on [0, 1] in long double ----------------------
 * With x in [0, 1], phi(x) = a0 (x - x^2/2) + a1 x^2/2 (the optical depth from the piece's start),
 *     w0 = int_0^1 (1 - e^{-phi(x)}) dx,   w1 = int_0^1 e^{-phi(x)} (1 - e^{-(phi(1) - phi(x))}) dx,
 * phi(1) - phi(x) = a0 (1 - x)^2/2 + a1 (1 - x^2)/2 (no cancellation), each 1 - e^{-u} by expm1l.
 * The integrands are entire and vary by at most ~1/4 over [0, 1]: 16 nodes leave a quadrature
 * error far below long double's epsilon (1.1e-19 on x86-64), so the reference is good to ~1e-18
 * relative, 1000 times finer than the 1e-15 asserted. */
#define GL_N 16
typedef struct ref_rule {
    long double x[GL_N], w[GL_N];
} ref_rule;

static void ref_init(ref_rule *q)
{
    const long double pi = 3.141592653589793238462643383279502884L;
    for (int i = 0; i < GL_N; i++) {
        long double z = cosl(pi * (i + 0.75L) / (GL_N + 0.5L)), pp = 1.0L;
        for (int it = 0; it < 100; it++) {
            long double p1 = 1.0L, p2 = 0.0L;
            for (int j = 1; j <= GL_N; j++) {
                long double p3 = p2;
                p2 = p1;
                p1 = ((2.0L * j - 1.0L) * z * p2 - (j - 1.0L) * p3) / j;
            }
            pp = GL_N * (z * p1 - p2) / (z * z - 1.0L);
            long double z1 = z;
            z = z1 - p1 / pp;
            if (fabsl(z - z1) <= 4.0L * LDBL_EPSILON) break;
        }
        q->x[i] = 0.5L * (1.0L - z);                 /* [-1, 1] -> [0, 1] */
        q->w[i] = 1.0L / ((1.0L - z * z) * pp * pp); /* 2/((1-z^2) P'^2), halved */
    }
}

static void ref_weights(const ref_rule *q, double a0d, double a1d, long double w[2])
{
    long double a0 = a0d, a1 = a1d, s0 = 0.0L, s1 = 0.0L;
    for (int i = 0; i < GL_N; i++) {
        long double x = q->x[i], phi = a0 * (x - 0.5L * x * x) + a1 * 0.5L * x * x;
        long double rest = a0 * 0.5L * (1.0L - x) * (1.0L - x) + a1 * 0.5L * (1.0L - x * x);
        s0 += q->w[i] * -expm1l(-phi);
        s1 += q->w[i] * expl(-phi) * -expm1l(-rest);
    }
    w[0] = s0;
    w[1] = s1;
}

/* the worst relative error of w0, w1 seen, with the piece it was seen at */
typedef struct worst {
    double err, a0, a1;
    int which;
} worst;

/* Tolerances: w0 1e-15 (I6: measured 3.5e-16 here); w1 = alpha - w0 1.5e-15, its bound
 * 3.04 err(alpha) + 2.04 err(w0) + 1/2 ulp (segment_integral.c) with expm1's 1 ulp and w0's
 * 3.5e-16 (measured 1.02e-15 here, at a0 = 3.9e-9, a1 = 7.2e-12; the closed forms I2-I3 before
 * I6 reached 8.8e-16 and 1.58e-15 on these pieces). */
static const double tol[2] = {1e-15, 1.5e-15};

static void check_piece(const ref_rule *q, double a0, double a1, worst wst[2])
{
    double w[4];
    long double r[2];
    cvr_ray_piece_weights(a0, a1, w);
    ref_weights(q, a0, a1, r);
    for (int c = 0; c < 2; c++) {
        double err = r[c] == 0.0L ? fabs(w[c]) : (double)(fabsl((long double)w[c] - r[c]) / r[c]);
        if (err > wst[c].err) wst[c] = (worst){err, a0, a1, c};
        if (!(err <= tol[c]))
            fail_msg("w%d(%.17g, %.17g) = %.17g, reference %.19Lg: relative error %.3g > %.3g", c, a0, a1,
                     w[c], r[c], err, tol[c]);
    }
}

/* depths across I6's domain: zero, tiny (not subnormal: the weights would be too), each degree
 * tier's inside, its edges (2^-9, 2^-7, 2^-6, 2^-5, 2^-4: the last double below and the edge
 * itself) and the last double below 1/8 */
static const double edges[] = {0.001953125, 0.0078125, 0.015625, 0.03125, 0.0625, 0.125};

static int domain_depths(double *d)
{
    static const double inner[] = {0.0,  1e-300, 1e-20, 1e-12, 1e-9, 1e-6, 1e-4, 1e-3,
                                   4e-3, 0.01,   0.02,  0.04,  0.05, 0.09, 0.11, 0.1249};
    int n = 0;
    for (size_t i = 0; i < sizeof inner / sizeof inner[0]; i++) d[n++] = inner[i];
    for (size_t i = 0; i < sizeof edges / sizeof edges[0]; i++) {
        d[n++] = nextafter(edges[i], 0.0);
        if (edges[i] < 0.125) d[n++] = edges[i];
    }
    return n;
}

/* Every pair of those depths (both orders), except (0, 0), which must give zero weights. */
static void test_series_grid(void **state)
{
    (void)state;
    ref_rule q;
    ref_init(&q);
    double d[40];
    int n = domain_depths(d);
    worst wst[2] = {{0.0, 0.0, 0.0, 0}, {0.0, 0.0, 0.0, 1}};
    int pieces = 0;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            if (d[i] == 0.0 && d[j] == 0.0) continue;
            check_piece(&q, d[i], d[j], wst);
            pieces++;
        }
    double w[4];
    cvr_ray_piece_weights(0.0, 0.0, w);
    assert_true(w[0] == 0.0 && w[1] == 0.0 && w[2] == 0.0 && w[3] == 1.0);
    printf("I6 grid: %d pieces, worst relative error w0 %.3g, w1 %.3g\n", pieces, wst[0].err, wst[1].err);
}

/* Random pieces in the domain: uniform in [0, 1/8)^2 and log-uniform in [1e-12, 1/8)^2. */
static void test_series_random(void **state)
{
    (void)state;
    ref_rule q;
    ref_init(&q);
    uint64_t s = 0x9e3779b97f4a7c15u;
    worst wst[2] = {{0.0, 0.0, 0.0, 0}, {0.0, 0.0, 0.0, 1}};
    for (int k = 0; k < 20000; k++) {
        double u[2];
        for (int c = 0; c < 2; c++) {
            s ^= s << 13, s ^= s >> 7, s ^= s << 17; /* xorshift64 */
            u[c] = (double)(s >> 11) * 0x1p-53;
        }
        double a0 = 0.125 * u[0], a1 = 0.125 * u[1];
        if (k & 1) a0 = 0.125 * pow(8e-12, u[0]), a1 = 0.125 * pow(8e-12, u[1]);
        check_piece(&q, a0, a1, wst);
    }
    printf("I6 random: 20000 pieces, worst relative error w0 %.3g, w1 %.3g (at %.17g, %.17g)\n", wst[0].err,
           wst[1].err, wst[1].a0, wst[1].a1);
}

/* Just past the switch at 1/8 the closed forms (I2-I3) take over: the reference still holds, and
 * the weights are continuous across each edge: the last double below it and the edge itself
 * (one ulp apart in the larger depth, so the true weights differ by ~1e-16 relative) give weights
 * within one tolerance of each other (not two: both sides' errors), whatever the other depth. */
static void test_series_edges(void **state)
{
    (void)state;
    ref_rule q;
    ref_init(&q);
    static const double other[] = {0.0, 1e-9, 1e-4, 0.001, 0.01, 0.03, 0.06, 0.1, 0.124};
    worst wst[2] = {{0.0, 0.0, 0.0, 0}, {0.0, 0.0, 0.0, 1}}, jump = {0.0, 0.0, 0.0, 0};
    for (size_t e = 0; e < sizeof edges / sizeof edges[0]; e++) {
        double hi = edges[e], lo = nextafter(hi, 0.0);
        for (size_t o = 0; o < sizeof other / sizeof other[0]; o++) {
            double b = other[o] < lo ? other[o] : lo;
            for (int swap = 0; swap < 2; swap++) {
                double wl[4], wh[4];
                if (swap) {
                    cvr_ray_piece_weights(b, lo, wl);
                    cvr_ray_piece_weights(b, hi, wh);
                    check_piece(&q, b, hi, wst);
                } else {
                    cvr_ray_piece_weights(lo, b, wl);
                    cvr_ray_piece_weights(hi, b, wh);
                    check_piece(&q, hi, b, wst);
                }
                for (int c = 0; c < 2; c++) {
                    double rel = fabs(wh[c] - wl[c]) / wl[c];
                    if (rel > jump.err) jump = (worst){rel, swap ? b : hi, swap ? hi : b, c};
                    if (!(rel <= tol[c]))
                        fail_msg("w%d jumps by %.3g across the edge %g (other depth %g)", c, rel, hi, b);
                }
            }
        }
    }
    printf("I6 edges: worst relative error w0 %.3g, w1 %.3g; worst jump %.3g (w%d at %.17g, %.17g)\n",
           wst[0].err, wst[1].err, jump.err, jump.which, jump.a0, jump.a1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_series_grid),
        cmocka_unit_test(test_series_random),
        cmocka_unit_test(test_series_edges),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
