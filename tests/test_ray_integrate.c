/* test_ray_integrate.c — the oracle's closed-form piece integral (ray_integrate.c) against
 * adaptive Gauss–Legendre quadrature at 1e-13: erfcx, Dawson, the equal, near-equal and general
 * extinction cases, random pieces (the reported integration error), regime boundaries. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "cvr/raycast.h"
#include "oracle/ray_internal.h"
#include <math.h>
#include <stdio.h>

#define PI 3.14159265358979323846
#define TWO_OVER_SQRT_PI 1.12837916709551257390

/* ---- adaptive Gauss–Legendre (20 points, nodes by Newton on P_20) ---------------------- */
typedef struct gl {
    double x[20], w[20];
} gl;

static void gl_init(gl *q)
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
        q->x[i] = z;
        q->w[i] = 2.0 / ((1.0 - z * z) * pp * pp);
    }
}

typedef double (*fun)(double x, const double *par);

static double gl_panel(const gl *q, fun f, const double *par, double a, double b)
{
    double c = 0.5 * (a + b), h = 0.5 * (b - a), s = 0.0;
    for (int i = 0; i < 20; i++) s += q->w[i] * f(c + h * q->x[i], par);
    return s * h;
}

static double gl_adapt_r(const gl *q, fun f, const double *par, double a, double b, double whole, double tol, int depth)
{
    double m = 0.5 * (a + b);
    double l = gl_panel(q, f, par, a, m), r = gl_panel(q, f, par, m, b);
    if (depth > 40 || fabs(l + r - whole) <= tol) return l + r;
    return gl_adapt_r(q, f, par, a, m, l, 0.7 * tol, depth + 1) + gl_adapt_r(q, f, par, m, b, r, 0.7 * tol, depth + 1);
}

/* ∫a^b f to about rel * |∫| (tolerance set from a first estimate). */
static double gl_adapt(const gl *q, fun f, const double *par, double a, double b, double rel)
{
    double whole = gl_panel(q, f, par, a, b);
    double scale = fabs(whole);
    for (int i = 0; i < 8; i++) {
        double x = a + (b - a) * i / 8.0, y = a + (b - a) * (i + 1) / 8.0;
        double s = fabs(gl_panel(q, f, par, x, y));
        if (s > scale) scale = s;
    }
    if (scale == 0.0) return 0.0;
    return gl_adapt_r(q, f, par, a, b, whole, rel * scale, 0);
}

/* ---- reference integrands ------------------------------------------------------------ */
static double phi(double x, const double *p) { return p[0] * x + 0.5 * (p[1] - p[0]) * x * x; }
static double f_w0(double x, const double *p) { return -expm1(-phi(x, p)); }
static double f_w1(double x, const double *p) { return exp(-phi(x, p)) * -expm1(-(phi(1.0, p) - phi(x, p))); }
static double f_erfcx(double t, const double *p) { return TWO_OVER_SQRT_PI * exp(-t * t - 2.0 * p[0] * t); }
/* F(x) = ∫0^x e^{t^2 - x^2} dt = ∫0^x e^{-u (2x - u)} du with u = x - t (no cancellation). */
static double f_dawson(double u, const double *p) { return exp(-u * (2.0 * p[0] - u)); }

static double relerr(double got, double want)
{
    if (want == 0.0) return fabs(got);
    return fabs(got - want) / fabs(want);
}

static double check_piece(const gl *q, double a0, double a1)
{
    double par[2] = {a0, a1}, w[4];
    cvr_ray_piece_weights(a0, a1, w);
    /* panels 0, 1e-9, 1e-8, ..., 0.1, 1 so that steep exponentials are resolved */
    double r0 = 0.0, r1 = 0.0, lo = 0.0;
    for (int p = -9; p <= 0; p++) {
        double hi = pow(10.0, p);
        r0 += gl_adapt(q, f_w0, par, lo, hi, 1e-14);
        r1 += gl_adapt(q, f_w1, par, lo, hi, 1e-14);
        lo = hi;
    }
    double e = relerr(w[0], r0);
    double e1 = relerr(w[1], r1);
    if (e1 > e) e = e1;
    double alpha = -expm1(-0.5 * (a0 + a1));
    double e2 = relerr(w[2], alpha);
    if (e2 > e) e = e2;
    if (!(e < 1e-9)) fprintf(stderr, "piece a0=%.17g a1=%.17g: w0 %.17g vs %.17g, w1 %.17g vs %.17g\n", a0, a1, w[0], r0, w[1], r1);
    return e;
}

static void test_erfcx(void **state)
{
    (void)state;
    gl q;
    gl_init(&q);
    double worst = 0.0;
    for (int i = 0; i <= 400; i++) {
        double x = i < 200 ? i * 0.05 : 10.0 * pow(1.03, i - 200); /* 0 .. ~3.7e3 */
        double ref = gl_adapt(&q, f_erfcx, &x, 0.0, x > 1 ? 40.0 / x : 40.0, 1e-14);
        double e = relerr(cvr__erfcx(x), ref);
        if (e > worst) worst = e;
        assert_true(e < 1e-13);
    }
    /* continuity at the switch to the asymptotic series */
    assert_true(relerr(cvr__erfcx(nextafter(26.0, 0.0)), cvr__erfcx(26.0)) < 1e-14);
    assert_true(cvr__erfcx(0.0) == 1.0);
    printf("erfcx: max relative error %.3e\n", worst);
}

static void test_dawson(void **state)
{
    (void)state;
    gl q;
    gl_init(&q);
    double worst = 0.0;
    for (int i = 0; i <= 400; i++) {
        double x = i < 200 ? i * 0.05 : 10.0 * pow(1.03, i - 200);
        double ref = gl_adapt(&q, f_dawson, &x, 0.0, x > 40 ? 40.0 / x : x, 1e-14);
        double e = relerr(cvr__dawson(x), ref);
        if (e > worst) worst = e;
        if (!(e < 1e-13)) fprintf(stderr, "dawson(%.17g) = %.17g, quadrature %.17g\n", x, cvr__dawson(x), ref);
        assert_true(e < 1e-13);
    }
    assert_true(relerr(cvr__dawson(nextafter(0.2, 0.0)), cvr__dawson(0.2)) < 1e-14);
    assert_true(relerr(cvr__dawson(nextafter(50.0, 100.0)), cvr__dawson(50.0)) < 1e-14);
    assert_true(cvr__dawson(0.0) == 0.0);
    printf("dawson: max relative error %.3e\n", worst);
}

/* Equal extinction: w0 = 1 - (1 - e^-a)/a, w1 = (1 - e^-a)/a - e^-a (elementary). */
static void test_equal(void **state)
{
    (void)state;
    gl q;
    gl_init(&q);
    const double as[] = {0.0, 1e-300, 1e-12, 1e-6, 1e-3, 0.1, 0.49, 0.5, 0.51, 1.0, 3.0, 30.0, 700.0, 1e5};
    for (size_t i = 0; i < sizeof as / sizeof as[0]; i++) {
        double a = as[i], w[4];
        cvr_ray_piece_weights(a, a, w);
        if (a == 0.0) {
            assert_true(w[0] == 0.0 && w[1] == 0.0 && w[2] == 0.0 && w[3] == 1.0);
            continue;
        }
        assert_true(check_piece(&q, a, a) < 1e-12);
        if (a > 1e-3) {
            double m0 = -expm1(-a) / a;
            assert_true(relerr(w[0], 1.0 - m0) < 1e-12);
            assert_true(relerr(w[1], m0 - exp(-a)) < 1e-12);
        }
        assert_true(relerr(w[0] + w[1], w[2]) < 1e-14);
    }
}

/* Near-equal: the difference k = a1 - a0 from 1e-15 relative up to the switch at |k| = 1. */
static void test_near_equal(void **state)
{
    (void)state;
    gl q;
    gl_init(&q);
    const double as[] = {1e-9, 1e-4, 0.02, 0.3, 0.7, 2.0, 5.0, 17.5, 40.0, 300.0};
    const double rk[] = {1e-15, 1e-12, 1e-9, 1e-6, 1e-3, 0.1};
    double worst = 0.0;
    for (size_t i = 0; i < sizeof as / sizeof as[0]; i++)
        for (size_t j = 0; j < sizeof rk / sizeof rk[0]; j++)
            for (int sgn = -1; sgn <= 1; sgn += 2) {
                double a0 = as[i], a1 = a0 * (1.0 + sgn * rk[j]);
                double e = check_piece(&q, a0, a1);
                if (e > worst) worst = e;
                assert_true(e < 1e-12);
            }
    /* straddling the series / closed-form switch |k| = 1 */
    const double ks[] = {0.999999, 1.0, 1.000001};
    for (size_t i = 0; i < 3; i++)
        for (int sgn = -1; sgn <= 1; sgn += 2) {
            double a0 = 3.0, a1 = 3.0 + sgn * ks[i];
            double e = check_piece(&q, a0, a1);
            if (e > worst) worst = e;
            assert_true(e < 1e-12);
            e = check_piece(&q, sgn > 0 ? 0.0 : ks[i], sgn > 0 ? ks[i] : 0.0);
            assert_true(e < 1e-12);
        }
    printf("near-equal extinction: max relative error %.3e\n", worst);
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

/* The oracle's own integration error, reported: random pieces with optical depths log-uniform
 * in [1e-8, 1e3] (and some zero ends), closed form vs 1e-14 adaptive quadrature. */
static void test_random_pieces(void **state)
{
    (void)state;
    gl q;
    gl_init(&q);
    uint64_t s = 0x9e3779b97f4a7c15ull;
    double worst = 0.0;
    int n = 1000;
    for (int i = 0; i < n; i++) {
        double a0 = pow(10.0, -8.0 + 11.0 * urand(&s));
        double a1 = pow(10.0, -8.0 + 11.0 * urand(&s));
        int kind = (int)(xs64(&s) % 8);
        if (kind == 0) a0 = 0.0;
        if (kind == 1) a1 = 0.0;
        double e = check_piece(&q, a0, a1);
        if (e > worst) worst = e;
        assert_true(e < 1e-9);
    }
    printf("integration error: max relative error %.3e over %d random pieces (closed form vs 1e-14 quadrature)\n",
           worst, n);
    assert_true(worst < 1e-12);
}

/* Colour weights sum to the opacity, are nonnegative, and a0 <-> a1 mirror: w0(a0,a1) is the
 * weight of the entry colour, so reversing the piece swaps the roles up to transmittance. */
static void test_identities(void **state)
{
    (void)state;
    uint64_t s = 12345;
    for (int i = 0; i < 2000; i++) {
        double a0 = pow(10.0, -6.0 + 8.0 * urand(&s)), a1 = pow(10.0, -6.0 + 8.0 * urand(&s));
        double w[4], v[4];
        cvr_ray_piece_weights(a0, a1, w);
        cvr_ray_piece_weights(a1, a0, v);
        assert_true(w[0] >= 0.0 && w[1] >= 0.0);
        assert_true(relerr(w[0] + w[1], w[2]) < 1e-12);
        /* reversed piece: emitted light seen from the other end is E' = T * ... ; the
         * opacity is symmetric */
        assert_true(w[2] == v[2] && w[3] == v[3]);
    }
    double w[4];
    cvr_ray_piece_weights(-1.0, NAN, w); /* clamped to zero: no NaN */
    assert_true(w[0] == 0.0 && w[1] == 0.0 && w[2] == 0.0 && w[3] == 1.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_erfcx),        cmocka_unit_test(test_dawson),     cmocka_unit_test(test_equal),
        cmocka_unit_test(test_near_equal),   cmocka_unit_test(test_random_pieces), cmocka_unit_test(test_identities),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
