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
 *
 * 4. Why the three-pass consistent fit lost to linear, and the two-pass form (issue 14).
 *    One cell of constant extinction and colour c (one channel) over a background b: every mode
 *    composites to b·T(x) + c·Q(x), and the exact value is c + e^(−kx)·(b − c). When Q = 1 − T
 *    (linear: T = 1 − E·x; consistent: T = (1 − s·x)², END slope) the error is
 *        (T(x) − e^(−kx))·(b − c),
 *    and e^(−kx) <= (1 − s·x)² <= 1 − E·x (END, section 2) makes the consistent error pointwise
 *    no larger than linear's, for every x, b, c. Drawn as passes 1–3 of section 3, though, the
 *    emission 1 − (1 − s·x)² = x·(2s − s²·x) has A = 2s, and R4's bound max(C)·A <= 1 binds as
 *    soon as max(C) > 1/2 and k > −2·ln(1 − 1/(2·max C)) (k > 2 ln 2 = 1.386 for a saturated
 *    channel). Clamped, A_hw = 1/max(C) and Q_hw + T != 1: for max(C) = 1 and k → ∞,
 *    Q_hw → x, T → (1 − x)², so over a background of its own colour (b = c: the inside of a
 *    thick bright volume, where linear is exact) the cell darkens the pixel by
 *    c·x·(1 − x) (0.25·c at x = 1/2), and that builds up over the cells of a ray. That was the
 *    loss of the case (box:4x4x4 with TF colours of channel 1.0, k of a few per cell),
 *    measured with cvr_mp_cell_error (R8): CVR_MP_MODE_CONSISTENT_3PASS against LINEAR.
 *    The two-pass form removes the bound instead of working around it: blend (SA, MSA) applied
 *    twice with colour C and alpha β gives
 *        dst'' = C·β + (1 − β)·(C·β + (1 − β)·dst) = C·(1 − (1 − β)²) + (1 − β)²·dst,
 *    exactly the consistent emission and attenuation for β = s·x, and colour C ∈ [0,1] and
 *    alpha β ∈ [0,1] are each a vertex value the 8-bit blender carries as it is: no product of
 *    maxima to bound, for any k and any colour (R6). Two passes instead of three. A fourth pass
 *    splitting the emission would also fit (max(C)·A < 2 always), but it keeps the pass-3
 *    product and needs three passes where two suffice.
 *    Per vertex (R6, method_blend.c B6): β_v = 1 − e^(−t_v/2) = cvr_mp_over_alpha(t_v) with
 *    t_v the vertex's optical depth, the same t_v and colour C_v as linear's vertex values
 *    (alpha_v = 1 − e^(−t_v)); at a vertex of thickness 0 or d_max of a cell of constant τ it is
 *    s·x. With Gouraud weights w_v ≥ 0 (Σ w_v = 1) at a fragment, the transmittances are
 *        linear  1 − Σ w_v α_v,   two-pass  (1 − Σ w_v β_v)²,   exact mode  e^(−Σ w_v t_v),
 *    and  e^(−Σw t) <= (Σ w e^(−t_v/2))² = (1 − Σ w β)²  (convexity of exp) and
 *    (1 − Σwβ)² = 1 − 2Σwβ + (Σwβ)² <= 1 − 2Σwβ + Σwβ² = 1 − Σ w α  (Jensen; α = 2β − β²).
 *    Both modes composite C(p) + T(p)·(dst − C(p)) with the same interpolated colour C(p), so
 *    the two-pass fragment is never further from the exact mode's than linear's, whatever τ
 *    and colour do across the cell, in real arithmetic; the float and 8-bit blenders round
 *    each pass (float: ~1e-7; 8-bit: each pass to 1/255 under raster rules R1–R22).
 *    The paper's fit (CVR_MULTIPASS_PAPER) keeps its three passes and R4: its emission is not
 *    the complement of its attenuation, so it has no such form; where R4 binds it can lose to
 *    linear (docs/methods.md, Multi-pass blending, gives the regime).
 * ============================================================================================ */
#include "cvr/multipass.h"
#include "core/ctx_internal.h"
#include <math.h>
#include <stddef.h>
#include <string.h>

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

/* R4, R5 for an emission q = E·x + c·(x² − x) (A = E − c) and the largest channel cmax. */
static void emission_bound(cvr_mp_cell *cell, double cmax, double E, double c)
{
    /* R4: 8-bit representability of pass 3: max(C)·A_hw <= 1, by clamping c (constrained LSQ). */
    double A = E - c;
    cell->c_hw = c;
    cell->A_hw = A;
    cell->constrained = 0;
    if (cmax * A > 1.0) {
        cell->A_hw = 1.0 / cmax;
        cell->c_hw = E - cell->A_hw;
        cell->constrained = 1;
    }
    /* R5: λ = sqrt(max(C)·A_hw) balances alpha and colour ramps; 1 when that product is 0. */
    double p = cmax * cell->A_hw;
    cell->lambda = (p > 0.0) ? sqrt(p) : 1.0;
    if (cell->lambda > 1.0) cell->lambda = 1.0; /* R5: rounding of the product only */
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
    emission_bound(&cell, cmax, cell.fit.E, cell.fit.c);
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

/* R6: the per-vertex alpha of the two (SA, MSA) passes of the consistent fit: 1 − e^(−t/2),
 * so that (1 − β)² = e^(−t) at the vertex (derivation, section 4). t < 0 counts as 0, +inf
 * gives 1, NaN gives NaN. */
double cvr_mp_over_alpha(double t)
{
    if (isnan(t)) return NAN;
    if (!(t > 0.0)) return 0.0;
    return -expm1(-0.5 * t);
}

const char *cvr_mp_mode_name(cvr_mp_mode m)
{
    switch (m) {
    case CVR_MP_MODE_EXACT: return "exact";
    case CVR_MP_MODE_LINEAR: return "linear";
    case CVR_MP_MODE_CONSISTENT: return "consistent";
    case CVR_MP_MODE_PAPER: return "paper";
    case CVR_MP_MODE_CONSISTENT_3PASS: return "consistent-3pass";
    }
    return NULL;
}

/* One cell's curves T (background factor) and Q (colour factor) of a mode at k, cmax. */
typedef struct cell_model {
    cvr_mp_mode mode;
    double k, E, s;   /* s: the attenuation slope of the mode (END or LSQ) */
    cvr_mp_cell hw;   /* PAPER, CONSISTENT_3PASS: pass 3 after R4 */
} cell_model;

static cvr_status cell_model_init(cvr_ctx *ctx, const char *fn, cvr_mp_mode mode, double k, double colour,
                                  double cmax, double background, cell_model *m)
{
    if (!cvr_mp_mode_name(mode)) return cvr__error(ctx, CVR_ERR_ARG, "%s: unknown mode %d", fn, (int)mode);
    if (isnan(k) || isnan(colour) || isnan(cmax) || isnan(background))
        return cvr__error(ctx, CVR_ERR_NONFINITE, "%s: k, colour, cmax or background is NaN", fn);
    if (!(k >= 0.0 && k <= 1e300))
        return cvr__error(ctx, CVR_ERR_ARG, "%s: k = %g: must be in [0, 1e300]", fn, k);
    if (!(colour >= 0.0 && colour <= cmax && cmax <= 1.0))
        return cvr__error(ctx, CVR_ERR_ARG, "%s: colour %g, cmax %g: need 0 <= colour <= cmax <= 1", fn, colour,
                          cmax);
    if (!(background >= 0.0 && background <= 1.0))
        return cvr__error(ctx, CVR_ERR_ARG, "%s: background %g outside [0,1]", fn, background);
    memset(m, 0, sizeof *m);
    m->mode = mode;
    m->k = k;
    m->E = -expm1(-k);
    cvr_mp_fit f;
    cvr_status st = cvr_mp_fit_cell(ctx, k, 1.0, mode == CVR_MP_MODE_PAPER ? CVR_MP_ATTEN_LSQ : CVR_MP_ATTEN_END, &f);
    if (st != CVR_OK) return st;
    m->s = f.s;
    m->hw.fit = f;
    if (mode == CVR_MP_MODE_PAPER) emission_bound(&m->hw, cmax, f.E, f.c);
    if (mode == CVR_MP_MODE_CONSISTENT_3PASS) emission_bound(&m->hw, cmax, f.s * (2.0 - f.s), -f.s * f.s);
    return CVR_OK;
}

/* R7: the composited value b·T(x) + c·Q(x) of each mode, x clamped to [0,1] (R1). */
static double cell_model_eval(const cell_model *m, double c, double b, double x)
{
    if (!(x > 0.0)) x = 0.0;
    if (x > 1.0) x = 1.0;
    switch (m->mode) {
    case CVR_MP_MODE_EXACT: {
        double T = exp(-m->k * x);
        return c + T * (b - c);
    }
    case CVR_MP_MODE_LINEAR: {
        double a = m->E * x;
        return c * a + (1.0 - a) * b;
    }
    case CVR_MP_MODE_CONSISTENT: {
        double be = m->s * x; /* R6: two (SA, MSA) passes, real arithmetic */
        double d1 = c * be + (1.0 - be) * b;
        return c * be + (1.0 - be) * d1;
    }
    case CVR_MP_MODE_PAPER:
    case CVR_MP_MODE_CONSISTENT_3PASS: {
        double t = 1.0 - m->s * x;
        return b * (t * t) + c * x * (m->hw.A_hw + m->hw.c_hw * x);
    }
    }
    return NAN;
}

cvr_status cvr_mp_cell_composite(cvr_ctx *ctx, cvr_mp_mode mode, double k, double colour, double cmax,
                                 double background, double x, double *out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "cvr_mp_cell_composite: output is NULL");
    if (isnan(x)) return cvr__error(ctx, CVR_ERR_NONFINITE, "cvr_mp_cell_composite: x is NaN");
    cell_model m;
    memset(&m, 0, sizeof m); /* gcc -O3 cannot see that cell_model_init sets it on CVR_OK */
    cvr_status st = cell_model_init(ctx, "cvr_mp_cell_composite", mode, k, colour, cmax, background, &m);
    if (st != CVR_OK) return st;
    *out = cell_model_eval(&m, colour, background, x);
    return CVR_OK;
}

#define CELL_ERR_PANELS 2048 /* R8: Simpson panels on each of the two pieces */

cvr_status cvr_mp_cell_error(cvr_ctx *ctx, cvr_mp_mode mode, double k, double colour, double cmax,
                             double background, cvr_mp_cell_err *out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "cvr_mp_cell_error: output is NULL");
    cell_model m, ex;
    memset(&m, 0, sizeof m);
    memset(&ex, 0, sizeof ex);
    cvr_status st = cell_model_init(ctx, "cvr_mp_cell_error", mode, k, colour, cmax, background, &m);
    if (st != CVR_OK) return st;
    st = cell_model_init(ctx, "cvr_mp_cell_error", CVR_MP_MODE_EXACT, k, colour, cmax, background, &ex);
    if (st != CVR_OK) return st;
    /* R8: composite Simpson on [0, x1] and [x1, 1], x1 = min(1, 32/k) (e^(−kx) falls to e^(−32)
     * inside the first piece: its layer gets 2048 panels for any k), the same nodes for every
     * mode so that the modes' integrals compare node by node; the max is over the nodes. The
     * integrand is the squared difference from the exact closed form c + e^(−kx)(b − c). */
    double x1 = (k > 32.0) ? 32.0 / k : 1.0;
    double sq = 0.0, sg = 0.0, mx = 0.0;
    const double lo[2] = {0.0, x1}, hi[2] = {x1, 1.0};
    for (int piece = 0; piece < 2; piece++) {
        double w = hi[piece] - lo[piece];
        if (!(w > 0.0)) continue;
        double h = w / (double)CELL_ERR_PANELS, ps = 0.0, pg = 0.0;
        for (int i = 0; i <= 2 * CELL_ERR_PANELS; i++) {
            double x = (i == 2 * CELL_ERR_PANELS) ? hi[piece] : lo[piece] + 0.5 * h * (double)i;
            double e = cell_model_eval(&m, colour, background, x) - cell_model_eval(&ex, colour, background, x);
            double wt = (i == 0 || i == 2 * CELL_ERR_PANELS) ? 1.0 : (i % 2 ? 4.0 : 2.0);
            ps += wt * e * e;
            pg += wt * e;
            double ae = fabs(e);
            if (ae > mx) mx = ae;
        }
        sq += ps * h / 6.0;
        sg += pg * h / 6.0;
    }
    out->rms = sqrt(sq > 0.0 ? sq : 0.0);
    out->mean = sg;
    out->max_abs = mx;
    return CVR_OK;
}
