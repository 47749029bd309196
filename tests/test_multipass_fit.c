/* test_multipass_fit.c — multi-pass blending's fits (paper section 3.2) against independent
 * numerical least squares: 200-point Gauss–Legendre quadrature in long double, normal equations
 * for the emission, bisection on the stationarity condition for the attenuation. Prints the
 * error table of linear vs multipass. Issue 14: one cell's composited value in every blend mode
 * against the closed form (cvr_mp_cell_error, R6–R8): the default two-pass consistent fit is
 * never worse than linear; where the three-pass forms lose. Does not draw (the methods' tests
 * do). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "cvr.h"

#define GL_N 200

typedef struct gl_rule {
    long double x[GL_N], w[GL_N]; /* nodes and weights on [0,1] */
} gl_rule;

/* Gauss–Legendre nodes by Newton on P_n in long double, mapped to [0,1]. */
static void gl_init(gl_rule *g)
{
    const long double pi = 3.141592653589793238462643383279502884L;
    for (int i = 0; i < GL_N; i++) {
        long double t = cosl(pi * ((long double)i + 0.75L) / ((long double)GL_N + 0.5L));
        long double dp = 1.0L;
        for (int it = 0; it < 100; it++) {
            long double p0 = 1.0L, p1 = t;
            for (int n = 2; n <= GL_N; n++) {
                long double p2 = ((2.0L * n - 1.0L) * t * p1 - (n - 1.0L) * p0) / (long double)n;
                p0 = p1;
                p1 = p2;
            }
            dp = (long double)GL_N * (t * p1 - p0) / (t * t - 1.0L);
            long double dt = p1 / dp;
            t -= dt;
            if (fabsl(dt) < 1e-21L) break;
        }
        g->x[i] = 0.5L * (1.0L - t);
        g->w[i] = 1.0L / ((1.0L - t * t) * dp * dp); /* 2/((1−t²)P'²) times 1/2 for [0,1] */
    }
}

/* ∫₀¹ (E x + c(x²−x) − (1 − e^(−kx)))² dx */
static long double emis_err(const gl_rule *g, long double k, long double c)
{
    long double E = -expm1l(-k), acc = 0.0L;
    for (int i = 0; i < GL_N; i++) {
        long double x = g->x[i];
        long double r = E * x + c * (x * x - x) + expm1l(-k * x);
        acc += g->w[i] * r * r;
    }
    return acc;
}

/* Reference c from the discretised normal equation. */
static long double emis_c_ref(const gl_rule *g, long double k)
{
    long double E = -expm1l(-k), num = 0.0L, den = 0.0L;
    for (int i = 0; i < GL_N; i++) {
        long double x = g->x[i], phi = x * x - x;
        long double r = -expm1l(-k * x) - E * x; /* f − E x */
        num += g->w[i] * r * phi;
        den += g->w[i] * phi * phi;
    }
    return num / den;
}

/* ∫₀¹ ((1 − s x)² − e^(−kx))² dx */
static long double att_err(const gl_rule *g, long double k, long double s)
{
    long double acc = 0.0L;
    for (int i = 0; i < GL_N; i++) {
        long double x = g->x[i];
        long double r = -expm1l(-k * x) - 2.0L * s * x + s * s * x * x;
        acc += g->w[i] * r * r;
    }
    return acc;
}

/* G(s) = −F'(s)/4 = ∫ x(1 − s x)((1 − s x)² − e^(−kx)) dx */
static long double att_G(const gl_rule *g, long double k, long double s)
{
    long double acc = 0.0L;
    for (int i = 0; i < GL_N; i++) {
        long double x = g->x[i];
        long double r = -expm1l(-k * x) - 2.0L * s * x + s * s * x * x;
        acc += g->w[i] * x * (1.0L - s * x) * r;
    }
    return acc;
}

/* Reference s ∈ [0,1]: bisection on G (G(0) > 0; G(1) > 0 means F decreasing: s = 1). */
static long double att_s_ref(const gl_rule *g, long double k)
{
    if (att_G(g, k, 1.0L) > 0.0L) return 1.0L;
    long double lo = 0.0L, hi = 1.0L;
    for (int it = 0; it < 120; it++) {
        long double mid = 0.5L * (lo + hi);
        if (att_G(g, k, mid) > 0.0L) lo = mid; else hi = mid;
    }
    return 0.5L * (lo + hi);
}

/* ∫₀¹ (model − exact)² for the comparison table. */
static long double ise_curve(const gl_rule *g, long double (*model)(const void *, long double),
                             const void *arg, long double k, int emission)
{
    long double acc = 0.0L;
    for (int i = 0; i < GL_N; i++) {
        long double x = g->x[i];
        long double ex = emission ? -expm1l(-k * x) : expl(-k * x);
        long double r = model(arg, x) - ex;
        acc += g->w[i] * r * r;
    }
    return acc;
}
typedef struct model_arg { long double E, c, s; } model_arg;
static long double m_emis_lin(const void *a, long double x) { return ((const model_arg *)a)->E * x; }
static long double m_emis_quad(const void *a, long double x)
{
    const model_arg *m = a;
    return m->E * x + m->c * (x * x - x);
}
static long double m_att_lin(const void *a, long double x) { return 1.0L - ((const model_arg *)a)->E * x; }
static long double m_att_quad(const void *a, long double x)
{
    long double t = 1.0L - ((const model_arg *)a)->s * x;
    return t * t;
}

static double logspace(double lo, double hi, int i, int n)
{
    return exp(log(lo) + (log(hi) - log(lo)) * (double)i / (double)(n - 1));
}

#define NK 241 /* k values from 1e-4 to 50 */

static void test_quadrature_self_check(void **state)
{
    (void)state;
    gl_rule g;
    gl_init(&g);
    long double sw = 0.0L, se = 0.0L, sp = 0.0L;
    for (int i = 0; i < GL_N; i++) {
        sw += g.w[i];
        se += g.w[i] * expl(-50.0L * g.x[i]);
        sp += g.w[i] * powl(g.x[i], 399.0L);
    }
    assert_true(fabsl(sw - 1.0L) < 1e-17L);
    assert_true(fabsl(se - (-expm1l(-50.0L) / 50.0L)) < 1e-18L);
    assert_true(fabsl(sp - 1.0L / 400.0L) < 1e-17L);
}

/* q(0) = 0 and q(1) = E exactly in the x form; the d form within a few ulp. */
static void test_end_conditions(void **state)
{
    (void)state;
    for (int i = 0; i < NK; i++) {
        double k = logspace(1e-4, 50.0, i, NK);
        double dmax = 0.37 + 0.01 * (double)(i % 13), tau = k / dmax;
        cvr_mp_fit f;
        assert_int_equal(cvr_mp_fit_cell(NULL, tau, dmax, CVR_MP_ATTEN_LSQ, &f), CVR_OK);
        assert_true(f.E == -expm1(-f.k));
        assert_true(cvr_mp_emission_quad(f.E, f.c, 0.0) == 0.0);
        assert_true(cvr_mp_emission_quad(f.E, f.c, 1.0) == f.E);
        double qd = f.a * dmax + f.b * dmax * dmax;
        double scale = fabs(f.a * dmax) + fabs(f.b * dmax * dmax);
        assert_true(fabs(qd - f.E) <= 4.0 * DBL_EPSILON * scale);
        /* the d form is the x form */
        double d = 0.3 * dmax, x = d / dmax;
        assert_true(fabs(f.a * d + f.b * d * d - cvr_mp_emission_quad(f.E, f.c, x)) <= 8.0 * DBL_EPSILON * scale);
        /* END slope: (1 − s)² = e^(−k) to a few ulp of 1 (T's scale; s near 1 loses the rest) */
        double t1 = cvr_mp_atten_quad(f.s_end, 1.0);
        assert_true(fabs(t1 - exp(-f.k)) <= 2.0 * DBL_EPSILON);
        if (f.k <= 1.0) assert_true(fabs(t1 - exp(-f.k)) <= 4.0 * DBL_EPSILON * exp(-f.k));
        assert_true(cvr_mp_atten_quad(f.s_lsq, 0.0) == 1.0);
        assert_true(f.s == f.s_lsq);
        assert_true(f.c <= 0.0 && f.c > -2.5);
        assert_true(f.s_lsq >= 0.0 && f.s_lsq <= 1.0 && f.s_end >= 0.0 && f.s_end < 1.0);
    }
}

/* The closed form c agrees with the numerical least squares to 1e-9 (relative). */
static void test_emission_matches_numeric(void **state)
{
    (void)state;
    gl_rule g;
    gl_init(&g);
    double worst = 0.0, worst_k = 0.0;
    for (int i = 0; i < NK; i++) {
        double k = logspace(1e-4, 50.0, i, NK);
        long double ref = emis_c_ref(&g, (long double)k);
        double c = cvr_mp_emission_c(k);
        double rel = (double)(fabsl((long double)c - ref) / fabsl(ref));
        if (rel > worst) { worst = rel; worst_k = k; }
        assert_true(rel <= 1e-9);
    }
    printf("   emission c: worst relative difference to 200-point GL normal equations %.2e (k = %.4g)\n",
           worst, worst_k);
    assert_true(worst < 1e-12); /* what we actually get; 1e-9 is the requirement */
    /* the check can fail: the unguarded closed form cancels badly at small k */
    double k = 1e-4, E = -expm1(-k);
    double naive = -5.0 + 2.5 * E - 30.0 * ((2.0 * E / k + E - 2.0) / k) / k;
    long double ref = emis_c_ref(&g, (long double)k);
    assert_true(fabsl((long double)naive - ref) / fabsl(ref) > 1e-3L);
    assert_true(cvr_mp_emission_c(0.0) == 0.0);
    assert_true(cvr_mp_emission_c(INFINITY) == -2.5);
}

/* Perturbing c either way by 1e-3(1+|c|) increases the squared error. */
static void test_emission_is_minimum(void **state)
{
    (void)state;
    gl_rule g;
    gl_init(&g);
    for (int i = 0; i < NK; i += 4) {
        double k = logspace(1e-4, 50.0, i, NK);
        long double c = cvr_mp_emission_c(k);
        long double dlt = 1e-3L * (1.0L + fabsl(c));
        long double e0 = emis_err(&g, k, c);
        assert_true(emis_err(&g, k, c + dlt) > e0);
        assert_true(emis_err(&g, k, c - dlt) > e0);
        /* and it is the minimum to the precision of c: a 1e-9 nudge changes the error by < 1e-9 rel */
        long double dn = 1e-9L * (1.0L + fabsl(c));
        assert_true(emis_err(&g, k, c + dn) >= e0 - 1e-30L);
    }
}

/* Attenuation: LSQ slope against bisection on the stationarity condition; its minimum. */
static void test_atten_matches_numeric(void **state)
{
    (void)state;
    gl_rule g;
    gl_init(&g);
    double worst = 0.0, worst_k = 0.0, k_clamp = -1.0;
    for (int i = 0; i < NK; i++) {
        double k = logspace(1e-4, 50.0, i, NK);
        long double ref = att_s_ref(&g, (long double)k);
        double s = cvr_mp_atten_slope_lsq(k);
        double rel = (double)(fabsl((long double)s - ref) / ref);
        if (rel > worst) { worst = rel; worst_k = k; }
        assert_true(rel <= 1e-9);
        if (ref == 1.0L) {
            assert_true(s == 1.0);
            if (k_clamp < 0.0) k_clamp = k;
        }
        long double dlt = 1e-3L * (1.0L + (long double)s);
        long double e0 = att_err(&g, k, s);
        assert_true(att_err(&g, k, (long double)s - dlt) > e0);
        if (s < 1.0) assert_true(att_err(&g, k, (long double)s + dlt) > e0);
        /* END: exact thick-vertex transmission and never better than LSQ in squared error */
        assert_true(att_err(&g, k, cvr_mp_atten_slope_end(k)) >= e0);
    }
    printf("   attenuation s: worst relative difference to bisection on 200-point GL %.2e (k = %.4g); "
           "s = 1 from k = %.4g\n", worst, worst_k, k_clamp);
    assert_true(worst < 1e-12);
    assert_true(k_clamp > 2.5 && k_clamp < 3.0);
    assert_true(cvr_mp_atten_slope_lsq(0.0) == 0.0);
    assert_true(cvr_mp_atten_slope_lsq(INFINITY) == 1.0);
}

/* N2: no second stationary point in [0,1]: for every k, P(1) < 0 or P'(1) <= 0. */
static void test_atten_single_root_lemma(void **state)
{
    (void)state;
    gl_rule g;
    gl_init(&g);
    const int n = 2001;
    int seen_a = 0, seen_b = 0;
    for (int i = 0; i < n; i++) {
        long double k = logspace(1e-4, 1e3, i, n);
        long double m1 = 0.0L, m2 = 0.0L;
        for (int j = 0; j < GL_N; j++) {
            long double x = g.x[j], f = -expm1l(-k * x);
            m1 += g.w[j] * x * f;
            m2 += g.w[j] * x * x * f;
        }
        int p1_neg = m1 - m2 - 7.0L / 60.0L < 0.0L;   /* P(1) < 0 */
        int dp1_nonpos = 7.0L / 30.0L - m2 <= 0.0L;   /* P'(1) <= 0 */
        assert_true(p1_neg || dp1_nonpos);
        seen_a |= p1_neg && dp1_nonpos;                /* overlap: k in [k_a, k_b) */
        seen_b |= !p1_neg;                             /* k >= k_b */
        if (!p1_neg) assert_true(cvr_mp_atten_slope_lsq((double)k) == 1.0);
    }
    assert_true(seen_a && seen_b);
}

/* S1/S2: series (k <= 1) and closed forms (k > 1) meet at the threshold; small k is clean. */
static void test_series_threshold(void **state)
{
    (void)state;
    double lo = nextafter(1.0, 0.0), hi = nextafter(1.0, 2.0);
    double c_lo = cvr_mp_emission_c(lo), c_1 = cvr_mp_emission_c(1.0), c_hi = cvr_mp_emission_c(hi);
    assert_true(fabs(c_hi - c_1) <= 1e-14 * fabs(c_1));
    assert_true(fabs(c_1 - c_lo) <= 1e-14 * fabs(c_1));
    double s_1 = cvr_mp_atten_slope_lsq(1.0), s_hi = cvr_mp_atten_slope_lsq(hi);
    assert_true(fabs(s_hi - s_1) <= 1e-14 * s_1);
    /* leading terms: c = −k²/2 + 7k³/40 − ..., s ≈ k/2 */
    for (double k = 1e-300; k < 1e-6; k *= 1e7) {
        double c = cvr_mp_emission_c(k);
        assert_true(fabs(c + 0.5 * k * k) <= 0.3 * k * k * k + 0.5 * k * k * 1e-15);
        double s = cvr_mp_atten_slope_lsq(k);
        assert_true(fabs(s - 0.5 * k) <= k * k + 0.5 * k * 1e-15);
    }
    /* d form for a tiny cell: a → τ, b → −τ²/2 */
    cvr_mp_fit f;
    assert_int_equal(cvr_mp_fit_cell(NULL, 2.0, 0.0, CVR_MP_ATTEN_LSQ, &f), CVR_OK);
    assert_true(f.a == 2.0 && f.b == -2.0 && f.c == 0.0 && f.E == 0.0 && f.s == 0.0);
    assert_int_equal(cvr_mp_fit_cell(NULL, 2.0, 1e-200, CVR_MP_ATTEN_LSQ, &f), CVR_OK);
    assert_true(fabs(f.a - 2.0) < 1e-15 && fabs(f.b + 2.0) < 1e-15);
    assert_int_equal(cvr_mp_fit_cell(NULL, 0.0, 5.0, CVR_MP_ATTEN_END, &f), CVR_OK);
    assert_true(f.a == 0.0 && f.b == 0.0 && f.s == 0.0);
}

/* Large k: no overflow, no NaN, the limits. */
static void test_large_k(void **state)
{
    (void)state;
    const double ks[] = {50.0, 100.0, 700.0, 746.0, 1e6, 1e20, 1e160, 1e300};
    for (size_t i = 0; i < sizeof ks / sizeof ks[0]; i++) {
        double c = cvr_mp_emission_c(ks[i]);
        assert_true(isfinite(c) && c < -2.48 && c > -2.5 - 1e-15);
        assert_true(cvr_mp_atten_slope_lsq(ks[i]) == 1.0);
        assert_true(cvr_mp_atten_slope_end(ks[i]) <= 1.0 && cvr_mp_atten_slope_end(ks[i]) > 0.99);
    }
    cvr_mp_fit f; /* tau·dmax overflows to +inf */
    assert_int_equal(cvr_mp_fit_cell(NULL, 1e300, 1e300, CVR_MP_ATTEN_LSQ, &f), CVR_OK);
    assert_true(isinf(f.k) && f.E == 1.0 && f.c == -2.5 && f.s == 1.0 && f.s_end == 1.0);
    assert_true(fabs(f.a / 3.5e-300 - 1.0) < 1e-15 && isfinite(f.b));
    /* pure functions outside their domain */
    assert_true(isnan(cvr_mp_emission_c(-1.0)) && isnan(cvr_mp_emission_c(NAN)));
    assert_true(isnan(cvr_mp_atten_slope_lsq(-1e-300)) && isnan(cvr_mp_atten_slope_end(NAN)));
    assert_true(isnan(cvr_mp_one_minus_exp(-2.0)));
    assert_true(cvr_mp_one_minus_exp(1e-300) == 1e-300);
}

/* Linear vs multipass integrated squared error, emission and attenuation, k in [0.1, 10]. */
static void test_error_table(void **state)
{
    (void)state;
    gl_rule g;
    gl_init(&g);
    const double rgb_white[3] = {1.0, 1.0, 1.0};
    printf("   integrated squared error over x in [0,1] (200-point GL, long double)\n");
    printf("   %6s | %10s %10s %10s | %10s %10s %10s | %6s %8s\n", "k", "emis lin", "emis mp", "mp white",
           "att lin", "att END", "att LSQ", "s_lsq", "T(1)err");
    const int nrow = 61;
    for (int i = 0; i < nrow; i++) {
        double k = logspace(0.1, 10.0, i, nrow);
        cvr_mp_cell cell;
        assert_int_equal(cvr_mp_cell_setup(NULL, k, 1.0, rgb_white, CVR_MP_ATTEN_LSQ, &cell), CVR_OK);
        model_arg lin = {cell.fit.E, 0.0L, 0.0L};
        model_arg mp = {cell.fit.E, cell.fit.c, cell.fit.s_lsq};
        model_arg hw = {cell.fit.E, cell.c_hw, cell.fit.s_end};
        long double el = ise_curve(&g, m_emis_lin, &lin, k, 1);
        long double em = ise_curve(&g, m_emis_quad, &mp, k, 1);
        long double eh = ise_curve(&g, m_emis_quad, &hw, k, 1);
        long double al = ise_curve(&g, m_att_lin, &lin, k, 0);
        long double ae = ise_curve(&g, m_att_quad, &hw, k, 0);
        long double aq = ise_curve(&g, m_att_quad, &mp, k, 0);
        assert_true(em < el && eh < el && em <= eh);
        assert_true(aq < al && ae < al && aq <= ae);
        if (i % 10 == 0)
            printf("   %6.3g | %10.3Le %10.3Le %10.3Le | %10.3Le %10.3Le %10.3Le | %6.4f %8.4f\n", k, el, em, eh, al,
                   ae, aq, cell.fit.s_lsq, cvr_mp_atten_quad(cell.fit.s_lsq, 1.0) - exp(-k));
    }
    printf("   emis mp: the least-squares quadratic (what 8-bit pass 3 draws when max(C) <= 2/7);\n"
           "   mp white: pass 3 bounded by max(C)*(E - c) <= 1 (R4) for max(C) = 1; T(1)err = (1-s)^2 - e^-k\n");
    /* where R4 starts to bind for a saturated channel: E − c = 1 */
    double lo = 0.5, hi = 2.0;
    for (int it = 0; it < 60; it++) {
        double mid = 0.5 * (lo + hi);
        if (cvr_mp_one_minus_exp(mid) - cvr_mp_emission_c(mid) > 1.0) hi = mid; else lo = mid;
    }
    printf("   R4 binds for max(C) = 1 from k = %.4f\n", lo);
    assert_true(lo > 1.05 && lo < 1.09);
    /* and never for max(C) <= 2/7 */
    const double dim[3] = {2.0 / 7.0, 0.1, 0.0};
    const double kk[] = {1.0, 10.0, 50.0, 1e3, 1e300};
    for (size_t i = 0; i < sizeof kk / sizeof kk[0]; i++) {
        cvr_mp_cell cell;
        assert_int_equal(cvr_mp_cell_setup(NULL, kk[i], 1.0, dim, CVR_MP_ATTEN_LSQ, &cell), CVR_OK);
        assert_int_equal(cell.constrained, 0);
    }
}

/* R1–R5: vertex values. */
static void check_cell_vertices(const cvr_mp_cell *cell)
{
    const double fr[] = {-0.5, 0.0, 1.0 / 3.0, 0.5, 0.9, 1.0, 1.7};
    for (size_t j = 0; j < sizeof fr / sizeof fr[0]; j++) {
        double d = fr[j] * cell->fit.dmax;
        double x = fr[j] < 0.0 ? 0.0 : fr[j] > 1.0 ? 1.0 : fr[j]; /* R1 */
        if (cell->fit.dmax == 0.0) x = 0.0;
        float v[4];
        assert_int_equal(cvr_mp_vertex(NULL, cell, CVR_MP_PASS_ATTEN, d, v), CVR_OK);
        assert_true(v[0] == 0.0f && v[1] == 0.0f && v[2] == 0.0f);
        assert_true(v[3] == (float)(cell->fit.s * x)); /* R2 */
        /* two passes of (ZERO, MSA): dst·(1 − α)² */
        assert_true(fabs((1.0 - v[3]) * (1.0 - v[3]) - cvr_mp_atten_quad(cell->fit.s, x)) < 1e-6);
        assert_int_equal(cvr_mp_vertex(NULL, cell, CVR_MP_PASS_EMIT, d, v), CVR_OK);
        double q = cvr_mp_emission_quad(cell->fit.E, cell->c_hw, x);
        for (int i = 0; i < 4; i++) assert_true(v[i] >= 0.0f && v[i] <= 1.0f); /* R3 */
        for (int i = 0; i < 3; i++) assert_true(fabs((double)v[i] * (double)v[3] - cell->rgb[i] * q) < 4e-7);
        assert_int_equal(cvr_mp_vertex(NULL, cell, CVR_MP_PASS_LINEAR, d, v), CVR_OK);
        for (int i = 0; i < 3; i++) assert_true(v[i] == (float)cell->rgb[i]);
        assert_true(v[3] == (float)(cell->fit.E * x));
    }
}

static void test_vertex_values(void **state)
{
    (void)state;
    cvr_mp_cell cell;
    /* k = 0.5: representable as fitted */
    const double c1[3] = {0.9, 0.5, 0.1};
    assert_int_equal(cvr_mp_cell_setup(NULL, 0.25, 2.0, c1, CVR_MP_ATTEN_LSQ, &cell), CVR_OK);
    assert_int_equal(cell.constrained, 0);
    assert_true(cell.c_hw == cell.fit.c && cell.A_hw == cell.fit.E - cell.fit.c);
    assert_true(cell.lambda == sqrt(0.9 * cell.A_hw)); /* R5 */
    check_cell_vertices(&cell);
    /* k = 5, a saturated channel: R4 bounds A to 1/max(C) = 1 */
    const double c2[3] = {1.0, 0.2, 0.0};
    assert_int_equal(cvr_mp_cell_setup(NULL, 2.5, 2.0, c2, CVR_MP_ATTEN_END, &cell), CVR_OK);
    assert_int_equal(cell.constrained, 1);
    assert_true(cell.A_hw == 1.0 && cell.c_hw == cell.fit.E - 1.0 && cell.c_hw > cell.fit.c);
    assert_true(cell.lambda == 1.0 && cell.fit.s == cell.fit.s_end);
    assert_true(cvr_mp_emission_quad(cell.fit.E, cell.c_hw, 1.0) == cell.fit.E);
    float v[4];
    assert_int_equal(cvr_mp_vertex(NULL, &cell, CVR_MP_PASS_EMIT, 0.0, v), CVR_OK);
    assert_true(v[0] == 1.0f && v[3] == 0.0f);
    check_cell_vertices(&cell);
    /* same k, dim grey: fits without the bound */
    const double c3[3] = {0.3, 0.3, 0.3};
    assert_int_equal(cvr_mp_cell_setup(NULL, 2.5, 2.0, c3, CVR_MP_ATTEN_LSQ, &cell), CVR_OK);
    assert_int_equal(cell.constrained, 0);
    check_cell_vertices(&cell);
    /* black cell: λ = 1, no colour */
    const double c4[3] = {0.0, 0.0, 0.0};
    assert_int_equal(cvr_mp_cell_setup(NULL, 2.5, 2.0, c4, CVR_MP_ATTEN_LSQ, &cell), CVR_OK);
    assert_true(cell.lambda == 1.0 && cell.constrained == 0);
    check_cell_vertices(&cell);
    /* edge-on cell: d_max = 0 gives x = 0 everywhere */
    assert_int_equal(cvr_mp_cell_setup(NULL, 3.0, 0.0, c1, CVR_MP_ATTEN_LSQ, &cell), CVR_OK);
    assert_int_equal(cvr_mp_vertex(NULL, &cell, CVR_MP_PASS_EMIT, 1.0, v), CVR_OK);
    assert_true(v[3] == 0.0f);
    check_cell_vertices(&cell);
    /* sweep: every pass stays in [0,1] and reproduces its product */
    const double cm[] = {1.0, 0.97, 0.7, 0.3, 0.05};
    for (int i = 0; i < 61; i++) {
        double k = logspace(1e-4, 50.0, i, 61);
        for (size_t j = 0; j < sizeof cm / sizeof cm[0]; j++) {
            const double rgb[3] = {cm[j] * 0.5, cm[j], cm[j] * 0.25};
            assert_int_equal(cvr_mp_cell_setup(NULL, k / 1.3, 1.3, rgb, (cvr_mp_atten_rule)(i % 2), &cell), CVR_OK);
            assert_true(cell.lambda > 0.0 && cell.lambda <= 1.0);
            assert_true(cm[j] * cell.A_hw <= 1.0 + 4.0 * DBL_EPSILON);
            assert_int_equal(cell.constrained, cm[j] * (cell.fit.E - cell.fit.c) > 1.0);
            check_cell_vertices(&cell);
        }
    }
}

static void test_errors(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_mp_fit f;
    cvr_mp_cell cell;
    const double rgb[3] = {0.5, 0.5, 0.5};
    assert_int_equal(cvr_mp_fit_cell(ctx, 1.0, 1.0, CVR_MP_ATTEN_LSQ, NULL), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "NULL"));
    assert_int_equal(cvr_mp_fit_cell(ctx, NAN, 1.0, CVR_MP_ATTEN_LSQ, &f), CVR_ERR_NONFINITE);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "finite"));
    assert_int_equal(cvr_mp_fit_cell(ctx, 1.0, INFINITY, CVR_MP_ATTEN_LSQ, &f), CVR_ERR_NONFINITE);
    assert_int_equal(cvr_mp_fit_cell(ctx, -1.0, 1.0, CVR_MP_ATTEN_LSQ, &f), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), ">= 0"));
    assert_int_equal(cvr_mp_fit_cell(ctx, 1.0, -0.5, CVR_MP_ATTEN_LSQ, &f), CVR_ERR_ARG);
    assert_int_equal(cvr_mp_fit_cell(ctx, 1.0, 1.0, (cvr_mp_atten_rule)7, &f), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "rule 7"));
    assert_int_equal(cvr_mp_cell_setup(ctx, 1.0, 1.0, rgb, CVR_MP_ATTEN_LSQ, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_mp_cell_setup(ctx, 1.0, 1.0, NULL, CVR_MP_ATTEN_LSQ, &cell), CVR_ERR_ARG);
    const double bad1[3] = {0.5, 1.5, 0.0}, bad2[3] = {0.5, 0.5, NAN}, bad3[3] = {-0.1, 0.0, 0.0};
    assert_int_equal(cvr_mp_cell_setup(ctx, 1.0, 1.0, bad1, CVR_MP_ATTEN_LSQ, &cell), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "channel 1 = 1.5"));
    assert_int_equal(cvr_mp_cell_setup(ctx, 1.0, 1.0, bad3, CVR_MP_ATTEN_LSQ, &cell), CVR_ERR_ARG);
    assert_int_equal(cvr_mp_cell_setup(ctx, 1.0, 1.0, bad2, CVR_MP_ATTEN_LSQ, &cell), CVR_ERR_NONFINITE);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "channel 2 is NaN"));
    assert_int_equal(cvr_mp_cell_setup(ctx, NAN, 1.0, rgb, CVR_MP_ATTEN_LSQ, &cell), CVR_ERR_NONFINITE);
    assert_int_equal(cvr_mp_cell_setup(ctx, 1.0, 1.0, rgb, CVR_MP_ATTEN_LSQ, &cell), CVR_OK);
    float v[4];
    assert_int_equal(cvr_mp_vertex(ctx, NULL, CVR_MP_PASS_EMIT, 0.5, v), CVR_ERR_ARG);
    assert_int_equal(cvr_mp_vertex(ctx, &cell, CVR_MP_PASS_EMIT, 0.5, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_mp_vertex(ctx, &cell, (cvr_mp_pass)9, 0.5, v), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "pass 9"));
    assert_int_equal(cvr_mp_vertex(ctx, &cell, CVR_MP_PASS_ATTEN, NAN, v), CVR_ERR_NONFINITE);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "NaN"));
    /* infinite d is clamped (R1), not an error */
    assert_int_equal(cvr_mp_vertex(ctx, &cell, CVR_MP_PASS_ATTEN, INFINITY, v), CVR_OK);
    assert_true(v[3] == (float)cell.fit.s);
    cvr_ctx_destroy(ctx);
}

/* ---- issue 14: one cell against the closed form, every blend mode (R6–R8) ---- */

/* R6: (1 − β)² = e^(−t) for the over alpha; edge values. */
static void test_over_alpha(void **state)
{
    (void)state;
    const double ts[] = {1e-300, 1e-12, 1e-4, 0.1, 1.0, 1.3862943611198906, 5.0, 50.0, 700.0};
    for (size_t i = 0; i < sizeof ts / sizeof ts[0]; i++) {
        double b = cvr_mp_over_alpha(ts[i]);
        assert_true(b > 0.0 && b <= 1.0);
        double T = (1.0 - b) * (1.0 - b), ex = exp(-ts[i]);
        assert_true(fabs(T - ex) <= 4e-16 * (ex > 1e-300 ? 1.0 : 0.0) + 1e-300);
        /* small t: relative accuracy of β itself (β ≈ t/2) */
        if (ts[i] < 1e-3) assert_true(fabs(b / (0.5 * ts[i]) - 1.0) < 1e-3);
    }
    assert_true(cvr_mp_over_alpha(0.0) == 0.0);
    assert_true(cvr_mp_over_alpha(-3.0) == 0.0);
    assert_true(cvr_mp_over_alpha(INFINITY) == 1.0);
    assert_true(isnan(cvr_mp_over_alpha(NAN)));
    assert_true(fabs(cvr_mp_over_alpha(1.3862943611198906) - 0.5) < 1e-15);
}

/* The closed form of each mode at a few points, and R8's quadrature against 200-point GL in
 * long double on the same integrand (split where the exponential's layer ends). */
static long double mode_ld(cvr_mp_mode m, long double k, long double c, long double b, long double x,
                           const cvr_mp_cell *paper, const cvr_mp_cell *c3)
{
    long double E = -expm1l(-k), send = -expm1l(-0.5L * k);
    switch (m) {
    case CVR_MP_MODE_EXACT: return c + expl(-k * x) * (b - c);
    case CVR_MP_MODE_LINEAR: return c * E * x + (1.0L - E * x) * b;
    case CVR_MP_MODE_CONSISTENT: return c + (1.0L - send * x) * (1.0L - send * x) * (b - c);
    case CVR_MP_MODE_PAPER: {
        long double t = 1.0L - (long double)paper->fit.s_lsq * x;
        return b * t * t + c * x * ((long double)paper->A_hw + (long double)paper->c_hw * x);
    }
    case CVR_MP_MODE_CONSISTENT_3PASS: {
        long double t = 1.0L - send * x;
        return b * t * t + c * x * ((long double)c3->A_hw + (long double)c3->c_hw * x);
    }
    }
    return 0.0L;
}

static void test_cell_error_quadrature(void **state)
{
    (void)state;
    gl_rule g;
    gl_init(&g);
    const double ks[] = {1e-3, 0.1, 1.0, 1.5, 3.0, 10.0, 40.0, 100.0, 1e4};
    const double cb[][3] = {{1.0, 1.0, 0.0}, {1.0, 1.0, 1.0}, {0.6, 0.9, 0.3}, {2.0 / 7.0, 2.0 / 7.0, 0.8}};
    double worst = 0.0;
    for (size_t i = 0; i < sizeof ks / sizeof ks[0]; i++)
        for (size_t j = 0; j < sizeof cb / sizeof cb[0]; j++) {
            double k = ks[i], c = cb[j][0], cmax = cb[j][1], b = cb[j][2];
            /* the pass-3 coefficients the modes use, from the public setup (R4 with cmax) */
            const double rgb[3] = {cmax, 0.0, 0.0};
            cvr_mp_cell paper, c3;
            assert_int_equal(cvr_mp_cell_setup(NULL, k, 1.0, rgb, CVR_MP_ATTEN_LSQ, &paper), CVR_OK);
            c3 = paper;
            double s = cvr_mp_atten_slope_end(k), A = 2.0 * s;
            c3.A_hw = cmax * A > 1.0 ? 1.0 / cmax : A;
            c3.c_hw = s * (2.0 - s) - c3.A_hw;
            for (int m = 0; m <= CVR_MP_MODE_CONSISTENT_3PASS; m++) {
                /* composite at sample points */
                const double xs[] = {-1.0, 0.0, 0.25, 0.5, 1.0, 2.0};
                for (size_t q = 0; q < sizeof xs / sizeof xs[0]; q++) {
                    double v;
                    assert_int_equal(cvr_mp_cell_composite(NULL, (cvr_mp_mode)m, k, c, cmax, b, xs[q], &v), CVR_OK);
                    double xc = xs[q] < 0.0 ? 0.0 : xs[q] > 1.0 ? 1.0 : xs[q];
                    long double r = mode_ld((cvr_mp_mode)m, k, c, b, xc, &paper, &c3);
                    assert_true(fabsl((long double)v - r) < 1e-14L);
                }
                /* rms by GL on [0, x1] and [x1, 1] */
                long double x1 = k > 32.0 ? 32.0L / k : 1.0L, acc = 0.0L;
                for (int piece = 0; piece < 2; piece++) {
                    long double lo = piece ? x1 : 0.0L, w = piece ? 1.0L - x1 : x1;
                    if (w <= 0.0L) continue;
                    for (int n = 0; n < GL_N; n++) {
                        long double x = lo + w * g.x[n];
                        long double e = mode_ld((cvr_mp_mode)m, k, c, b, x, &paper, &c3) -
                                        mode_ld(CVR_MP_MODE_EXACT, k, c, b, x, &paper, &c3);
                        acc += w * g.w[n] * e * e;
                    }
                }
                cvr_mp_cell_err ce;
                assert_int_equal(cvr_mp_cell_error(NULL, (cvr_mp_mode)m, k, c, cmax, b, &ce), CVR_OK);
                double ref = (double)sqrtl(acc);
                double d = fabs(ce.rms - ref) / (ref > 1e-6 ? ref : 1e-6);
                worst = d > worst ? d : worst;
                assert_true(d < 1e-6);
                assert_true(ce.max_abs >= ce.rms * (1.0 - 1e-9) && ce.max_abs >= fabs(ce.mean));
                if (m == CVR_MP_MODE_EXACT) assert_true(ce.rms == 0.0 && ce.max_abs == 0.0);
            }
        }
    printf("   cvr_mp_cell_error (R8) against 200-point GL in long double: worst relative rms difference %.2e\n",
           worst);
}

static double cell_rms(cvr_mp_mode m, double k, double c, double cmax, double b)
{
    cvr_mp_cell_err e;
    assert_int_equal(cvr_mp_cell_error(NULL, m, k, c, cmax, b, &e), CVR_OK);
    return e.rms;
}

/* The requirement on a single cell: the default multipass (consistent, two passes)
 * is never further from the closed form than linear, at every x, for k = 1e-3 … 1e2 (and far
 * beyond), every colour and background; the three-pass form of the same fit was not (R4). */
static void test_consistent_never_worse_than_linear(void **state)
{
    (void)state;
    const int nk = 61;
    const double cs[] = {0.0, 0.1, 2.0 / 7.0, 0.5, 0.75, 0.9, 1.0};
    const double bs[] = {0.0, 0.1, 0.25, 0.5, 0.75, 1.0};
    int n = 0, strict = 0;
    for (int i = 0; i < nk + 3; i++) {
        double k = i < nk ? logspace(1e-3, 1e2, i, nk) : (i == nk ? 0.0 : i == nk + 1 ? 1e4 : 1e300);
        for (size_t ci = 0; ci < sizeof cs / sizeof cs[0]; ci++)
            for (size_t bi = 0; bi < sizeof bs / sizeof bs[0] + 1; bi++) {
                double c = cs[ci], b = bi < sizeof bs / sizeof bs[0] ? bs[bi] : c; /* last: b = c */
                for (int q = 0; q <= 64; q++) {
                    double x = q / 64.0, vl, vc, ve;
                    assert_int_equal(cvr_mp_cell_composite(NULL, CVR_MP_MODE_LINEAR, k, c, c, b, x, &vl), CVR_OK);
                    assert_int_equal(cvr_mp_cell_composite(NULL, CVR_MP_MODE_CONSISTENT, k, c, c, b, x, &vc), CVR_OK);
                    assert_int_equal(cvr_mp_cell_composite(NULL, CVR_MP_MODE_EXACT, k, c, c, b, x, &ve), CVR_OK);
                    /* pointwise (rounding of three double operations allowed) */
                    if (!(fabs(vc - ve) <= fabs(vl - ve) + 4e-16)) fail_msg("k %g c %g b %g x %g: consistent %.17g linear %.17g exact %.17g", k, c, b, x, vc, vl, ve);
                    n++;
                }
                if (k > 1e4) continue; /* the rms of a layer of width 1e-300 is 0 to double */
                double el = cell_rms(CVR_MP_MODE_LINEAR, k, c, c, b), ec = cell_rms(CVR_MP_MODE_CONSISTENT, k, c, c, b);
                assert_true(ec <= el + 1e-15);
                strict += ec < 0.75 * el; /* half of linear's error up to k ~ 1, 0.76 at k = 100 */
            }
    }
    printf("   consistent (two passes) <= linear at %d (k, colour, background, x) points; rms < 0.75 x linear in %d "
           "cases with colour != background\n", n, strict);
    assert_true(strict > 0);
}

/* Where the other fits lose to linear on a single cell (docs/methods.md, "Multi-pass blending"):
 * - the consistent fit drawn as three passes (before issue 14) exactly where R4 binds,
 *   max(C) > 1/2 and k > −2 ln(1 − 1/(2 max C)) (2 ln 2 = 1.386 for a saturated channel), over
 *   a background near its colour: for colour 1 at k = 2 over b >= 0.34, for k >= 10 over any
 *   b >= 0.001; below the bound it is the two-pass form's curve;
 * - the paper's fit, whose emission is not 1 − its attenuation, over a background near the
 *   cell's colour at every k (for colour 2/7: b in [0.22, 0.41] at k <= 0.3 and [0.18, 0.71]
 *   at k >= 30; saturated: b >= 0.77 at k <= 0.3, any b >= 0.001 once k >= 10), and never over
 *   a black background. */
static int loses(cvr_mp_mode m, double k, double c, double b)
{
    return cell_rms(m, k, c, c, b) > cell_rms(CVR_MP_MODE_LINEAR, k, c, c, b) * (1.0 + 1e-12) + 1e-15;
}

static void test_where_other_fits_lose(void **state)
{
    (void)state;
    /* R4's threshold for the three-pass consistent form */
    const double cs[] = {0.55, 0.75, 1.0};
    for (size_t i = 0; i < sizeof cs / sizeof cs[0]; i++) {
        double kb = -2.0 * log(1.0 - 1.0 / (2.0 * cs[i]));
        for (int q = 0; q <= 10; q++) {
            double b = q / 10.0;
            /* below: the same curves as the two-pass form */
            assert_true(fabs(cell_rms(CVR_MP_MODE_CONSISTENT_3PASS, 0.98 * kb, cs[i], cs[i], b) -
                             cell_rms(CVR_MP_MODE_CONSISTENT, 0.98 * kb, cs[i], cs[i], b)) < 1e-12);
        }
        assert_true(loses(CVR_MP_MODE_CONSISTENT_3PASS, 1.5 * kb, cs[i], cs[i]));
    }
    assert_true(fabs(-2.0 * log(0.5) - 1.386294) < 1e-6);
    for (int q = 0; q <= 20; q++) {
        double k = logspace(1e-3, 1e2, q, 21);
        for (int j = 0; j <= 10; j++) {
            double c = j / 20.0; /* <= 1/2: R4 never binds for 2s < 2 */
            for (int bq = 0; bq <= 10; bq++) assert_false(loses(CVR_MP_MODE_CONSISTENT_3PASS, k, c, bq / 10.0));
        }
    }
    assert_false(loses(CVR_MP_MODE_CONSISTENT_3PASS, 2.0, 1.0, 0.33));
    assert_true(loses(CVR_MP_MODE_CONSISTENT_3PASS, 2.0, 1.0, 0.35));
    assert_true(loses(CVR_MP_MODE_CONSISTENT_3PASS, 10.0, 1.0, 0.002));
    double e3 = cell_rms(CVR_MP_MODE_CONSISTENT_3PASS, 100.0, 1.0, 1.0, 1.0);
    assert_true(fabs(e3 - sqrt(1.0 / 30.0)) < 1e-3); /* −x(1 − x) at k → ∞ over b = c = 1 */
    assert_true(cell_rms(CVR_MP_MODE_LINEAR, 100.0, 1.0, 1.0, 1.0) < 1e-15);
    /* the paper's fit */
    const double k2[] = {1e-3, 0.3, 1.0, 3.0, 30.0, 100.0};
    for (size_t i = 0; i < sizeof k2 / sizeof k2[0]; i++) {
        for (int j = 0; j <= 4; j++) assert_false(loses(CVR_MP_MODE_PAPER, k2[i], j / 4.0, 0.0));
        assert_true(loses(CVR_MP_MODE_PAPER, k2[i], 2.0 / 7.0, 0.3));
        assert_true(loses(CVR_MP_MODE_PAPER, k2[i], 1.0, 1.0));
    }
    assert_true(loses(CVR_MP_MODE_PAPER, 0.3, 2.0 / 7.0, 0.23) && loses(CVR_MP_MODE_PAPER, 0.3, 2.0 / 7.0, 0.40));
    assert_false(loses(CVR_MP_MODE_PAPER, 0.3, 2.0 / 7.0, 0.21) || loses(CVR_MP_MODE_PAPER, 0.3, 2.0 / 7.0, 0.42));
    assert_true(loses(CVR_MP_MODE_PAPER, 30.0, 2.0 / 7.0, 0.19) && loses(CVR_MP_MODE_PAPER, 30.0, 2.0 / 7.0, 0.70));
    assert_false(loses(CVR_MP_MODE_PAPER, 30.0, 2.0 / 7.0, 0.17) || loses(CVR_MP_MODE_PAPER, 30.0, 2.0 / 7.0, 0.72));
    assert_true(loses(CVR_MP_MODE_PAPER, 0.3, 1.0, 0.78) && !loses(CVR_MP_MODE_PAPER, 0.3, 1.0, 0.76));
    assert_true(loses(CVR_MP_MODE_PAPER, 10.0, 1.0, 0.002));
    /* the table docs/methods.md quotes (colour = max channel = 1, background 0 and 1) */
    printf("   one cell, colour 1, rms error over x against the closed form\n"
           "   %8s | %9s %9s %9s %9s | %9s %9s %9s %9s\n", "k", "lin b=0", "cons", "3pass", "paper", "lin b=1",
           "cons", "3pass", "paper");
    const double kt[] = {1e-3, 0.01, 0.1, 1.0, 2.0, 3.0, 10.0, 100.0};
    for (size_t i = 0; i < sizeof kt / sizeof kt[0]; i++) {
        double r[8];
        for (int bq = 0; bq < 2; bq++) {
            r[4 * bq + 0] = cell_rms(CVR_MP_MODE_LINEAR, kt[i], 1.0, 1.0, bq);
            r[4 * bq + 1] = cell_rms(CVR_MP_MODE_CONSISTENT, kt[i], 1.0, 1.0, bq);
            r[4 * bq + 2] = cell_rms(CVR_MP_MODE_CONSISTENT_3PASS, kt[i], 1.0, 1.0, bq);
            r[4 * bq + 3] = cell_rms(CVR_MP_MODE_PAPER, kt[i], 1.0, 1.0, bq);
        }
        printf("   %8.3g | %9.2e %9.2e %9.2e %9.2e | %9.2e %9.2e %9.2e %9.2e\n", kt[i], r[0], r[1], r[2], r[3],
               r[4], r[5], r[6], r[7]);
    }
}

static void test_cell_eval_errors(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    double v;
    cvr_mp_cell_err e;
    assert_int_equal(cvr_mp_cell_composite(ctx, CVR_MP_MODE_LINEAR, 1.0, 0.5, 0.5, 0.0, 0.5, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_mp_cell_error(ctx, CVR_MP_MODE_LINEAR, 1.0, 0.5, 0.5, 0.0, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_mp_cell_composite(ctx, (cvr_mp_mode)9, 1.0, 0.5, 0.5, 0.0, 0.5, &v), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "mode 9"));
    assert_int_equal(cvr_mp_cell_error(ctx, CVR_MP_MODE_LINEAR, -1.0, 0.5, 0.5, 0.0, &e), CVR_ERR_ARG);
    assert_int_equal(cvr_mp_cell_error(ctx, CVR_MP_MODE_LINEAR, INFINITY, 0.5, 0.5, 0.0, &e), CVR_ERR_ARG);
    assert_int_equal(cvr_mp_cell_error(ctx, CVR_MP_MODE_LINEAR, NAN, 0.5, 0.5, 0.0, &e), CVR_ERR_NONFINITE);
    assert_int_equal(cvr_mp_cell_error(ctx, CVR_MP_MODE_LINEAR, 1.0, 0.6, 0.5, 0.0, &e), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "colour <= cmax"));
    assert_int_equal(cvr_mp_cell_error(ctx, CVR_MP_MODE_LINEAR, 1.0, 0.5, 1.5, 0.0, &e), CVR_ERR_ARG);
    assert_int_equal(cvr_mp_cell_error(ctx, CVR_MP_MODE_LINEAR, 1.0, 0.5, 0.5, 1.5, &e), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "background"));
    assert_int_equal(cvr_mp_cell_composite(ctx, CVR_MP_MODE_LINEAR, 1.0, 0.5, 0.5, 0.0, NAN, &v), CVR_ERR_NONFINITE);
    assert_int_equal(cvr_mp_cell_composite(ctx, CVR_MP_MODE_LINEAR, 1.0, 0.5, 0.5, 0.0, INFINITY, &v), CVR_OK);
    assert_true(fabs(v - 0.5 * cvr_mp_one_minus_exp(1.0)) < 1e-15);
    const char *nm[] = {"exact", "linear", "consistent", "paper", "consistent-3pass"};
    for (int m = 0; m < 5; m++) assert_string_equal(cvr_mp_mode_name((cvr_mp_mode)m), nm[m]);
    assert_null(cvr_mp_mode_name((cvr_mp_mode)5));
    cvr_ctx_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_quadrature_self_check),
        cmocka_unit_test(test_end_conditions),
        cmocka_unit_test(test_emission_matches_numeric),
        cmocka_unit_test(test_emission_is_minimum),
        cmocka_unit_test(test_atten_matches_numeric),
        cmocka_unit_test(test_atten_single_root_lemma),
        cmocka_unit_test(test_series_threshold),
        cmocka_unit_test(test_large_k),
        cmocka_unit_test(test_error_table),
        cmocka_unit_test(test_vertex_values),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_over_alpha),
        cmocka_unit_test(test_cell_error_quadrature),
        cmocka_unit_test(test_consistent_never_worse_than_linear),
        cmocka_unit_test(test_where_other_fits_lose),
        cmocka_unit_test(test_cell_eval_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
