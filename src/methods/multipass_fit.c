/* multipass_fit.c — multi-pass blending's mathematics (paper section 3.2): the closed-form
 * least-squares emission quadratic, the squared-ramp attenuation fit, and the per-vertex values
 * of the three blend passes under 8-bit rules. Omits the drawing itself (the methods issue the
 * passes through cvr/raster.h) and any cell colour that varies inside a cell.
 *
 * ==== Derivation =============================================================================
 * Setting. A cell of constant extinction τ projects to a polygon; the thickness d along each
 * viewing ray is linear over the polygon (planar faces), 0 at silhouette vertices and d_max at
 * the thickest vertex. Write k = τ·d_max, x = d/d_max ∈ [0,1], E = 1 − e^(−k) (computed as
 * −expm1(−k), exact to an ulp also for tiny k). Gouraud shading gives linear ramps in x; the
 * blender can multiply two ramps (colour × alpha), so quadratics in x are what it can draw.
 * Least squares over d ∈ [0, d_max] equals least squares over x ∈ [0,1] times d_max, so every
 * fit below is done in x and the optimum does not depend on d_max except through k.
 *
 * 1. Emission. The target is f(x) = 1 − e^(−kx). A quadratic with q(0) = 0 and q(1) = E has one
 *    free parameter:     q(x) = E·x + c·(x² − x)            (x² − x vanishes at both ends)
 *    so the end conditions hold for every c, and exactly in floating point when evaluated in
 *    this form (cvr_mp_emission_quad). Minimising ∫₀¹ (q − f)² dx is a 1-parameter linear
 *    least-squares problem with normal equation
 *        c = ∫(f − E·x)(x² − x) dx / ∫(x² − x)² dx,      ∫₀¹ (x² − x)² dx = 1/30.
 *    With I_n = ∫₀¹ xⁿ e^(−kx) dx:  I_0 = E/k,  I_1 = (E − k·e^(−k))/k²,
 *    I_2 = (2E − 2k·e^(−k) − k²·e^(−k))/k³,  and ∫x(x²−x) = −1/12, ∫(x²−x) = −1/6:
 *        ∫(f − E x)(x² − x) = −1/6 − (I_2 − I_1) + E/12,   I_2 − I_1 = ((2 + k)E − 2k)/k³
 *    (using e^(−k) = 1 − E), hence the closed form
 *        c(k) = −5 + (5/2)·E − 30·((2 + k)·E − 2k)/k³
 *             = −5 + (5/2)·E − 30·((2E/k + E − 2)/k)/k          (C1: the form evaluated)
 *    The second line never forms k³ (no overflow for large k; k = +inf gives c = −5/2).
 *    In d:  q(d) = a·d + b·d²  with  a = (E − c)/d_max,  b = c/d_max².
 *    Limits: c ~ −k²/2 as k → 0 (so a → τ, b → −τ²/2, the Taylor polynomial of 1 − e^(−τd));
 *    c → −5/2 as k → ∞ (q = x(7/2 − 5x/2), which overshoots 1 near x = 0.7); c is in (−5/2, 0].
 *
 *    Small k. The closed form subtracts O(1) terms to get an O(k²) result: relative error about
 *    10·ε/k² (ε = 2^−52), i.e. useless below k ≈ 1e-4. Expanding f and E in powers of k,
 *    f − E·x = Σ_{n≥2} (−1)^(n+1) kⁿ/n!·(xⁿ − x), and ∫(xⁿ − x)(x² − x) = 1/12 − 1/((n+2)(n+3))
 *    = (n−1)(n+6)/(12(n+2)(n+3)), so
 *        c(k) = Σ_{n≥2} (−1)^(n+1) h_n kⁿ/n!,   h_n = 5(n−1)(n+6)/(2(n+2)(n+3)) ∈ [2/5, 5/2).
 *    S1: for k <= 1 we sum n = 2..21 (Horner in k, for c/k²). The terms alternate and decrease
 *    in magnitude (ratio k·h_{n+1}/((n+1)h_n) <= 1/2), so the truncation error is below the
 *    first omitted term: |err| <= (5/2)·k²²/22! < 2.2e-21·k²², i.e. relative to |c| >= 0.3·k²
 *    (true on (0,1]) below 1e-20. For k > 1 the closed form C1 loses at most a factor 16 to
 *    cancellation (|c(1)| = 0.3105), relative error ~1e-14. Measured against long-double
 *    quadrature over k ∈ [1e-4, 50]: see tests/test_multipass_fit.c (worst case printed).
 *
 * 2. Attenuation. The background is multiplied by (1 − α) in each of two passes with the same
 *    alpha ramp α(x) = s·x (α(0) = 0: no thickness, no attenuation), so T(x) = (1 − s·x)²
 *    approximates e^(−kx). Two rules for the single parameter s:
 *    END: (1 − s)² = e^(−k), s = 1 − e^(−k/2) = −expm1(−k/2) ∈ [0,1). Because 2·log(1 − s·x)
 *      is concave in x and agrees with −kx at x = 0 and 1, e^(−kx) <= (1 − s·x)², and the
 *      convex (1 − s·x)² lies below its chord 1 − E·x: END is pointwise between exact and linear.
 *    LSQ (default): minimise F(s) = ∫₀¹ ((1 − s·x)² − e^(−kx))² dx over s ∈ [0,1].
 *      F'(s) = −4·P(s) with P(s) = ∫ x(1 − s·x)[(1 − s·x)² − e^(−kx)] dx, a cubic:
 *          P(s) = m₁ − (2/3 + m₂)·s + (3/4)·s² − (1/5)·s³,
 *          m_n = ∫₀¹ xⁿ (1 − e^(−kx)) dx = 1/(n+1) − I_n      (m₁, m₂ ∈ [0, 1/2], [0, 1/3])
 *      P(0) = m₁ >= 0, P'(0) = −(2/3 + m₂) < 0, and P''(s) = 3/2 − (6/5)s > 0 on [0, 1.25]:
 *      P is convex on [0,1]. N1: Newton from s = 0 on a convex decreasing function never passes
 *      the first root r₁ (each iterate has P >= 0, by convexity) and increases monotonically to
 *      it; we stop when P(s) <= 0, when an iterate does not increase s (converged in floating
 *      point), or when an iterate exceeds 1 (then r₁ > 1: P > 0 and F decreasing on all of
 *      [0,1], so s = 1). At most 64 steps (9 at most over k ∈ [1e-300, 1e300], measured).
 *      N2: there is never a second root in [0,1], so r₁ (or 1) is the constrained minimum.
 *      Proof: P'(1) = 7/30 − m₂ and P' increases on [0,1]. Both m₂ and m₁ − m₂ =
 *      ∫(x − x²)(1 − e^(−kx)) increase with k (non-negative weights). Let k_a ≈ 1.6826 solve
 *      m₂ = 7/30. For k >= k_a, P' <= P'(1) <= 0 on [0,1]: P is monotone, one root at most. For
 *      k < k_a, P(1) = m₁ − m₂ − 7/60 < (m₁ − m₂)(k_a) − 7/60 ≈ 0.0896 − 0.1167 < 0: exactly one
 *      root. (The test checks both inequalities by quadrature on a fine k grid.) r₁ = 1 at
 *      k_b ≈ 2.7858, where P(1) = 0; from there on s = 1.
 *      S2: m₁, m₂ for k <= 1 from the series m_n = Σ_{j≥1} (−1)^(j+1) k^j/(j!·(n+j+1)),
 *      j = 1..21 (alternating, decreasing; error < k²²/(22!·(n+23)) < 4e-23). For k > 1 from
 *      I_1, I_2 above (terms in e^(−k) dropped once e^(−k) = 0, so k = +inf gives m = 1/2, 1/3).
 *      Results: s ≈ k/2 for small k (like END), the unconstrained optimum exceeds 1 for
 *      k ≳ 2.8 (→ 1.606 as k → ∞), so s = 1 there: T(1) = 0 instead of e^(−k) <= 0.062. The
 *      integrated error is 2.7–4.6x below END's for k <= 3 and equal to it for k >= 20. LSQ is
 *      the default because the issue asks for the attenuation "fitted in the same sense" as the
 *      emission (minimum integrated squared error); END is there for exact thick-vertex opacity.
 *
 * 3. Passes and the 8-bit blender (R-rules below, at their code). Both ramps of a pass must
 *    lie in [0,1]. Attenuation: α = s·x ∈ [0, s] ⊂ [0,1]: always representable.
 *    Emission: q(x) = x·(A + c·x) with A = E − c >= E (c <= 0). The only factorisations into
 *    two linear ramps are alpha λx with colour C(A + cx)/λ, and alpha (A + cx)/μ with colour
 *    C·μx; in both the product of the two ramps' maxima (over x ∈ [0,1], each channel) is
 *    max(C)·A, so a representable pass 3 exists iff max(C)·A <= 1. The
 *    bound A_hw = min(A, 1/max(C)) means c >= E − 1/max(C); the squared error is a convex
 *    parabola in c, so the constrained least-squares c is the clamp c_hw = max(c, E − 1/max C)
 *    (end conditions kept). Within the bound, alpha = λx and colour = C(A_hw + c_hw x)/λ with
 *    λ = sqrt(max(C)·A_hw): both ramps then peak at the same value sqrt(max(C)·A_hw), which
 *    minimises the sum of their relative 8-bit quantisation errors 1/(255α) + 1/(255·colour).
 *    The hardware-constrained fit is still never worse than linear (c = 0 is feasible).
 *    What this costs: any such pass has slope q'(0) = A_hw <= 1/max(C), while the exact
 *    emission starts with slope k. A < 7/2 always, so max(C) <= 2/7 is never constrained; for a
 *    saturated channel the bound binds from k ≈ 1.07, and as k grows q_hw → x (E → 1, c_hw →
 *    0): the 8-bit multipass emission of a thick, saturated cell is barely better than linear
 *    (the integrated-error table in the test shows it). The float buffer could hold more, but
 *    vertex colours are clamped to [0,1] by the pipeline, so the same bound applies there.
 * ============================================================================================ */
#include "cvr/multipass.h"
#include "core/ctx_internal.h"
#include <math.h>
#include <stddef.h>

#define SERIES_K_MAX 1.0 /* S1, S2: series for k <= 1, closed forms above */
#define SERIES_TERMS 21  /* S1: n = 2..21 for c; S2: j = 1..21 for m_n */
#define NEWTON_MAX 64    /* N1 */

/* S1: c/k² for 0 <= k <= 1 by Horner on Σ_{n=2..21} (−1)^(n+1) h_n k^(n−2)/n!. */
static double emission_c_over_k2_series(double k)
{
    double coef[SERIES_TERMS + 1];
    double fact = 1.0; /* n! */
    for (int n = 1; n <= SERIES_TERMS; n++) {
        fact *= (double)n;
        double h = 5.0 * (double)(n - 1) * (double)(n + 6) / (2.0 * (double)(n + 2) * (double)(n + 3));
        double t = h / fact;
        coef[n] = (n % 2 == 1) ? t : -t; /* (−1)^(n+1) */
    }
    double acc = 0.0;
    for (int n = SERIES_TERMS; n >= 2; n--) acc = acc * k + coef[n];
    return acc;
}

/* C1: the closed form for k > 1 (k may be +inf). */
static double emission_c_closed(double k, double E)
{
    return -5.0 + 2.5 * E - 30.0 * ((2.0 * E / k + E - 2.0) / k) / k;
}

double cvr_mp_one_minus_exp(double k)
{
    if (!(k >= 0.0)) return NAN;
    return -expm1(-k);
}

double cvr_mp_emission_c(double k)
{
    if (!(k >= 0.0)) return NAN;
    if (k <= SERIES_K_MAX) return k * k * emission_c_over_k2_series(k);
    return emission_c_closed(k, -expm1(-k));
}

/* S2: m1 = ∫x(1−e^(−kx)), m2 = ∫x²(1−e^(−kx)) over [0,1]; k >= 0, may be +inf. */
static void atten_moments(double k, double *m1, double *m2)
{
    if (k <= SERIES_K_MAX) {
        double c1[SERIES_TERMS + 1], c2[SERIES_TERMS + 1];
        double fact = 1.0;
        for (int j = 1; j <= SERIES_TERMS; j++) {
            fact *= (double)j;
            double sg = (j % 2 == 1) ? 1.0 : -1.0;
            c1[j] = sg / (fact * (double)(j + 2));
            c2[j] = sg / (fact * (double)(j + 3));
        }
        double a1 = 0.0, a2 = 0.0;
        for (int j = SERIES_TERMS; j >= 1; j--) {
            a1 = a1 * k + c1[j];
            a2 = a2 * k + c2[j];
        }
        *m1 = a1 * k;
        *m2 = a2 * k;
        return;
    }
    double e = exp(-k), E = -expm1(-k);
    double i1, i2;
    if (e == 0.0) { /* S2: k large (or +inf): the e^(−k) terms are exactly 0 */
        i1 = (E / k) / k;
        i2 = ((2.0 * E / k) / k) / k;
    } else {
        i1 = (E / k - e) / k;
        i2 = ((2.0 * E / k - e * (k + 2.0)) / k) / k;
    }
    *m1 = 0.5 - i1;
    *m2 = 1.0 / 3.0 - i2;
}

static double atten_P(double s, double m1, double g)
{
    return m1 - s * (g - s * (0.75 - 0.2 * s)); /* g = 2/3 + m2 */
}

double cvr_mp_atten_slope_lsq(double k)
{
    if (!(k >= 0.0)) return NAN;
    double m1, m2;
    atten_moments(k, &m1, &m2);
    double g = 2.0 / 3.0 + m2;
    /* N1: monotone Newton from 0. */
    double s = 0.0;
    int have_root = 0;
    for (int it = 0; it < NEWTON_MAX; it++) {
        double p = atten_P(s, m1, g);
        if (p <= 0.0) { have_root = 1; break; }
        double dp = -g + s * (1.5 - 0.6 * s);
        if (!(dp < 0.0)) break; /* guard: P'(s) < 0 up to r1 (convexity), so only on rounding */
        double sn = s - p / dp;
        if (sn > 1.0) break;    /* r1 > 1 */
        if (!(sn > s)) { have_root = 1; break; } /* converged in floating point */
        s = sn;
        if (it == NEWTON_MAX - 1) have_root = 1;
    }
    return have_root ? s : 1.0; /* N2: no second root, so this is the minimum on [0,1] */
}

double cvr_mp_atten_slope_end(double k)
{
    if (!(k >= 0.0)) return NAN;
    return -expm1(-0.5 * k);
}

double cvr_mp_emission_exact(double k, double x) { return -expm1(-k * x); }
double cvr_mp_emission_linear(double k, double x) { return -expm1(-k) * x; }
double cvr_mp_emission_quad(double E, double c, double x) { return E * x + c * (x * x - x); }
double cvr_mp_atten_exact(double k, double x) { return exp(-k * x); }
double cvr_mp_atten_linear(double k, double x) { return 1.0 - (-expm1(-k)) * x; }
double cvr_mp_atten_quad(double s, double x)
{
    double t = 1.0 - s * x;
    return t * t;
}

cvr_status cvr_mp_fit_cell(cvr_ctx *ctx, double tau, double dmax, cvr_mp_atten_rule atten,
                           cvr_mp_fit *out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "cvr_mp_fit_cell: output is NULL");
    if (!isfinite(tau) || !isfinite(dmax))
        return cvr__error(ctx, CVR_ERR_NONFINITE, "cvr_mp_fit_cell: tau = %g, dmax = %g: must be finite",
                          tau, dmax);
    if (tau < 0.0 || dmax < 0.0)
        return cvr__error(ctx, CVR_ERR_ARG, "cvr_mp_fit_cell: tau = %g, dmax = %g: must be >= 0", tau, dmax);
    if (atten != CVR_MP_ATTEN_LSQ && atten != CVR_MP_ATTEN_END)
        return cvr__error(ctx, CVR_ERR_ARG, "cvr_mp_fit_cell: unknown attenuation rule %d", (int)atten);
    cvr_mp_fit f;
    f.tau = tau;
    f.dmax = dmax;
    f.k = tau * dmax; /* may overflow to +inf: handled by every function of k */
    f.E = -expm1(-f.k);
    if (f.k <= SERIES_K_MAX) {
        /* S1: a = τ·(E/k − k·(c/k²)), b = τ²·(c/k²): no division by a tiny d_max. */
        double ck2 = emission_c_over_k2_series(f.k);
        double ek = (f.k > 0.0) ? f.E / f.k : 1.0;
        f.c = f.k * f.k * ck2;
        f.a = tau * (ek - f.k * ck2);
        f.b = (tau * ck2) * tau;
    } else {
        f.c = emission_c_closed(f.k, f.E);
        f.a = (f.E - f.c) / dmax;
        f.b = (f.c / dmax) / dmax;
    }
    f.s_lsq = cvr_mp_atten_slope_lsq(f.k);
    f.s_end = cvr_mp_atten_slope_end(f.k);
    f.atten = atten;
    f.s = (atten == CVR_MP_ATTEN_LSQ) ? f.s_lsq : f.s_end;
    *out = f;
    return CVR_OK;
}

cvr_status cvr_mp_cell_setup(cvr_ctx *ctx, double tau, double dmax, const double rgb[3],
                             cvr_mp_atten_rule atten, cvr_mp_cell *out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "cvr_mp_cell_setup: output is NULL");
    if (!rgb) return cvr__error(ctx, CVR_ERR_ARG, "cvr_mp_cell_setup: colour is NULL");
    double cmax = 0.0;
    for (int i = 0; i < 3; i++) {
        if (isnan(rgb[i]))
            return cvr__error(ctx, CVR_ERR_NONFINITE, "cvr_mp_cell_setup: colour channel %d is NaN", i);
        if (!(rgb[i] >= 0.0 && rgb[i] <= 1.0))
            return cvr__error(ctx, CVR_ERR_ARG, "cvr_mp_cell_setup: colour channel %d = %g outside [0,1]", i,
                              rgb[i]);
        if (rgb[i] > cmax) cmax = rgb[i];
    }
    cvr_mp_cell cell;
    cvr_status st = cvr_mp_fit_cell(ctx, tau, dmax, atten, &cell.fit);
    if (st != CVR_OK) return st;
    for (int i = 0; i < 3; i++) cell.rgb[i] = rgb[i];
    /* R4: 8-bit representability of pass 3: max(C)·A_hw <= 1, by clamping c (constrained LSQ). */
    double A = cell.fit.E - cell.fit.c;
    cell.c_hw = cell.fit.c;
    cell.A_hw = A;
    cell.constrained = 0;
    if (cmax * A > 1.0) {
        cell.A_hw = 1.0 / cmax;
        cell.c_hw = cell.fit.E - cell.A_hw;
        cell.constrained = 1;
    }
    /* R5: λ = sqrt(max(C)·A_hw) balances alpha and colour ramps; 1 when that product is 0. */
    double p = cmax * cell.A_hw;
    cell.lambda = (p > 0.0) ? sqrt(p) : 1.0;
    if (cell.lambda > 1.0) cell.lambda = 1.0; /* R5: rounding of the product only */
    *out = cell;
    return CVR_OK;
}

/* R2: round a double to float (nearest), then R3: clamp to [0,1] (catches rounding excess). */
static float unit_float(double v)
{
    float f = (float)v;
    if (!(f > 0.0f)) return 0.0f;
    if (f > 1.0f) return 1.0f;
    return f;
}

cvr_status cvr_mp_vertex(cvr_ctx *ctx, const cvr_mp_cell *cell, cvr_mp_pass pass, double d, float rgba[4])
{
    if (!cell || !rgba) return cvr__error(ctx, CVR_ERR_ARG, "cvr_mp_vertex: cell or rgba is NULL");
    if (isnan(d)) return cvr__error(ctx, CVR_ERR_NONFINITE, "cvr_mp_vertex: thickness is NaN");
    if (pass != CVR_MP_PASS_LINEAR && pass != CVR_MP_PASS_ATTEN && pass != CVR_MP_PASS_EMIT)
        return cvr__error(ctx, CVR_ERR_ARG, "cvr_mp_vertex: unknown pass %d", (int)pass);
    /* R1: x = d/d_max clamped to [0,1]; d_max = 0 (a cell seen edge-on) gives x = 0. */
    double x = 0.0;
    if (cell->fit.dmax > 0.0) {
        x = d / cell->fit.dmax;
        if (!(x > 0.0)) x = 0.0;
        if (x > 1.0) x = 1.0;
    }
    switch (pass) {
    case CVR_MP_PASS_LINEAR:
        for (int i = 0; i < 3; i++) rgba[i] = unit_float(cell->rgb[i]);
        rgba[3] = unit_float(cell->fit.E * x);
        break;
    case CVR_MP_PASS_ATTEN:
        rgba[0] = rgba[1] = rgba[2] = 0.0f;
        rgba[3] = unit_float(cell->fit.s * x);
        break;
    case CVR_MP_PASS_EMIT: {
        double ramp = (cell->A_hw + cell->c_hw * x) / cell->lambda;
        for (int i = 0; i < 3; i++) rgba[i] = unit_float(cell->rgb[i] * ramp);
        rgba[3] = unit_float(cell->lambda * x);
        break;
    }
    }
    return CVR_OK;
}
