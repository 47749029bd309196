/** @file cvr/multipass.h
 * @brief The mathematics of multi-pass blending (paper section 3.2): the closed-form least-squares
 * quadratic for a cell's emission 1 − e^(−τd), the squared linear ramp for the background's
 * attenuation e^(−τd), and the per-vertex colour/alpha values that make the 8-bit blender's
 * products of two Gouraud ramps reproduce them.
 * @code{.unparsed}
 * cvr/multipass.h — the mathematics of multi-pass blending (paper section 3.2): the
 * closed-form least-squares quadratic for a cell's emission 1 − e^(−τd), the squared linear
 * ramp for the background's attenuation e^(−τd), and the per-vertex colour/alpha values that
 * make the 8-bit blender's products of two Gouraud ramps reproduce them. Derivation, error
 * bounds and rounding rules: the comment at the top of src/methods/multipass_fit.c.
 *
 * Notation. A cell projection's thickest vertex has thickness d_max; the cell's extinction
 * is τ per unit length (τ = transfer opacity / unit distance). k = τ·d_max, x = d/d_max ∈ [0,1],
 * E = 1 − e^(−k). Over a fragment of thickness d:
 *   exact      emission 1 − e^(−kx)            attenuation e^(−kx)
 *   linear     emission E·x                    attenuation 1 − E·x       (one pass, SA/MSA)
 *   multipass  emission q(x) = E·x + c·(x²−x)  attenuation (1 − s·x)²    (three passes)
 *
 * The three passes of one cell (IRIS GL blendfunction factors, cvr/raster.h names), drawn
 * back to front after the cells behind it, each with the same polygon and vertex positions:
 *   pass 1: blend (CVR_BF_ZERO, CVR_BF_MSA), vertices from CVR_MP_PASS_ATTEN   dst *= 1 − s·x
 *   pass 2: the same again                                                      dst *= 1 − s·x
 *   pass 3: blend (CVR_BF_SA,   CVR_BF_ONE), vertices from CVR_MP_PASS_EMIT    dst += C·q_hw(x)
 * That is the paper's fit (CVR_MULTIPASS_PAPER). The default consistent fit draws the same
 * curves for attenuation (1 − s·x)² and emission 1 − (1 − s·x)² as two passes of blend
 * (CVR_BF_SA, CVR_BF_MSA), colour C and alpha β = cvr_mp_over_alpha(t) per vertex (s·x on a
 * constant cell): dst'' = C·(1 − (1 − β)²) + (1 − β)²·dst, no 8-bit bound on C (issue 14;
 * derivation section 4 of multipass_fit.c, rule R6).
 * The single-pass hardware default is blend (CVR_BF_SA, CVR_BF_MSA) with CVR_MP_PASS_LINEAR.
 * (The destination alpha channel follows the same factors and carries no meaning here.)
 * @endcode */
#ifndef CVR_MULTIPASS_H
#define CVR_MULTIPASS_H

#include "cvr/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** How the attenuation slope s is chosen. */
typedef enum cvr_mp_atten_rule {
    /** Default. s minimises ∫₀¹ ((1 − s·x)² − e^(−kx))² dx over s ∈ [0,1] (the range the 8-bit
     * alpha can carry). This is "fitted in the same sense" as the emission and has 2.7–4.6x less
     * integrated error than END for k ≤ 3; for k ≳ 2.8 the unconstrained optimum is above 1, so
     * s = 1 and the thickest vertex becomes opaque (T(1) = 0 instead of e^(−k) ≤ 0.062). */
    CVR_MP_ATTEN_LSQ = 0,
    /** s = 1 − e^(−k/2): (1 − s)² = e^(−k) exactly at the thickest vertex. Pointwise
     * e^(−kx) ≤ (1 − s·x)² ≤ 1 − E·x, so it is never worse than linear anywhere. */
    CVR_MP_ATTEN_END = 1
} cvr_mp_atten_rule;

/** Which vertex values to produce. */
typedef enum cvr_mp_pass {
    CVR_MP_PASS_LINEAR = 0, /**< single pass: rgb = C, alpha = E·x;        blend (SA, MSA) */
    CVR_MP_PASS_ATTEN = 1,  /**< passes 1 and 2: rgb = 0, alpha = s·x;     blend (ZERO, MSA) */
    CVR_MP_PASS_EMIT = 2    /**< pass 3: rgb·alpha = C·q_hw(x);            blend (SA, ONE) */
} cvr_mp_pass;

/** Colour-independent fit for one cell projection (plain values; copy freely). */
typedef struct cvr_mp_fit {
    /** @{ */
    double tau, dmax;          /**< inputs (finite, >= 0) */
    /** @} */
    double k;                  /**< tau*dmax (may be +inf when the product overflows) */
    double E;                  /**< 1 − e^(−k), from expm1 */
    double c;                  /**< emission: q(x) = E·x + c·(x² − x); c ∈ [−5/2, 0] (−5/2: k = inf) */
    /** @{ */
    double a, b;               /**< the same in d: q = a·d + b·d² (a = (E−c)/d_max, b = c/d_max²;
                                * d_max = 0 gives the limit a = τ, b = −τ²/2) */
    /** @} */
    /** @{ */
    double s_lsq, s_end;       /**< attenuation slopes of both rules, each in [0,1] */
    /** @} */
    double s;                  /**< the slope of the chosen rule */
    cvr_mp_atten_rule atten;   /**< the chosen rule */
} cvr_mp_fit;

/** Fit one cell: tau >= 0 and dmax >= 0 finite. Errors: CVR_ERR_ARG (out NULL, negative input,
 * unknown rule), CVR_ERR_NONFINITE (NaN or infinite tau/dmax). */
cvr_status cvr_mp_fit_cell(cvr_ctx *ctx, double tau, double dmax, cvr_mp_atten_rule atten,
                           cvr_mp_fit *out);

/** A fitted cell with its colour and the pass-3 coefficients that the 8-bit blender can carry.
 * Pass 3 draws alpha = λ·x and colour = C·(A_hw + c_hw·x)/λ, so the blender adds
 * colour·alpha = C·x·(A_hw + c_hw·x) = C·q_hw(x). Both ramps lie in [0,1] iff max(C)·A_hw <= 1,
 * so when max(C)·(E − c) > 1 the emission is refitted with that bound (constrained least
 * squares: c_hw = E − 1/max(C), still q_hw(1) = E). It never binds for max(C) <= 2/7 (A < 7/2);
 * for a saturated channel it binds from k ≈ 1.07 and the gain over linear fades as k grows
 * (q_hw → x). λ = sqrt(max(C)·A_hw) balances the two 8-bit ramps (1 when that is 0). */
typedef struct cvr_mp_cell {
    cvr_mp_fit fit;            /**< the colour-independent fit */
    double rgb[3];             /**< cell colour C in [0,1] */
    double c_hw;               /**< emission c after the bound (== fit.c unless constrained) */
    double A_hw;               /**< E − c_hw, the colour ramp at x = 0 before scaling by 1/λ */
    double lambda;             /**< pass-3 alpha at x = 1, in (0,1] */
    int constrained;           /**< 1 when c_hw != fit.c */
} cvr_mp_cell;

/** Fit a cell and prepare its vertex values. rgb: 3 values in [0,1]. Errors as cvr_mp_fit_cell,
 * plus CVR_ERR_ARG (rgb NULL or a channel outside [0,1]), CVR_ERR_NONFINITE (a NaN channel). */
cvr_status cvr_mp_cell_setup(cvr_ctx *ctx, double tau, double dmax, const double rgb[3],
                             cvr_mp_atten_rule atten, cvr_mp_cell *out);

/** Vertex colour and alpha for a vertex of thickness d (same units as dmax) in the given pass.
 * x = d/d_max clamped to [0,1] (0 when d_max = 0); each value rounded to float and clamped to
 * [0,1]. Errors: CVR_ERR_ARG (cell or rgba NULL, unknown pass), CVR_ERR_NONFINITE (d NaN). */
cvr_status cvr_mp_vertex(cvr_ctx *ctx, const cvr_mp_cell *cell, cvr_mp_pass pass, double d,
                         float rgba[4]);

/** Pure functions of k >= 0 (+inf allowed; NaN or k < 0 give NaN). Never fail. */
double cvr_mp_one_minus_exp(double k);     /**< E = 1 − e^(−k) */
double cvr_mp_emission_c(double k);        /**< least-squares c of q(x) = E·x + c·(x² − x) */
double cvr_mp_atten_slope_lsq(double k);   /**< CVR_MP_ATTEN_LSQ slope */
double cvr_mp_atten_slope_end(double k);   /**< CVR_MP_ATTEN_END slope, 1 − e^(−k/2) */

/** The curves of the comparison, at x ∈ [0,1] (not clamped here). */
double cvr_mp_emission_exact(double k, double x);          /**< 1 − e^(−kx) */
double cvr_mp_emission_linear(double k, double x);         /**< E·x */
double cvr_mp_emission_quad(double E, double c, double x); /**< E·x + c·(x² − x), exact ends */
double cvr_mp_atten_exact(double k, double x);             /**< e^(−kx) */
double cvr_mp_atten_linear(double k, double x);            /**< 1 − E·x */
double cvr_mp_atten_quad(double s, double x);              /**< (1 − s·x)² */

/** R6: alpha of the consistent fit's two (SA, MSA) passes for a vertex of optical depth t:
 * 1 − e^(−t/2) (so that (1 − β)² = e^(−t) there); t <= 0 gives 0, +inf 1, NaN NaN. */
double cvr_mp_over_alpha(double t);

/* ---- one cell against the closed form, for every blend mode (the blend study) ----
 * A cell of constant extinction and colour seen so that the thickness goes linearly from 0 to
 * d_max across its projection (x = d/d_max), optical depth k = τ·d_max, over a background of
 * one value: each mode's composited value of one colour channel, in real arithmetic (no 8-bit
 * rounding), against the exact c + e^(−kx)·(b − c). */
/** The blend modes of the one-cell comparison (c the cell's colour, b the background). */
typedef enum cvr_mp_mode {
    CVR_MP_MODE_EXACT = 0,      /**< c + e^(−kx)·(b − c) (also what --blend exact draws) */
    CVR_MP_MODE_LINEAR = 1,     /**< one (SA, MSA) pass, alpha E·x: c·E·x + (1 − E·x)·b */
    CVR_MP_MODE_CONSISTENT = 2, /**< --multipass-fit consistent: two (SA, MSA) passes, alpha s·x
                                 * (END slope): c + (1 − s·x)²·(b − c); never further from exact
                                 * than LINEAR, for any x, k, c, b */
    CVR_MP_MODE_PAPER = 3,      /**< --multipass-fit paper: (1 − s·x)²·b + c·q_hw(x), LSQ slope,
                                 * pass 3 bounded by R4 with max channel cmax */
    CVR_MP_MODE_CONSISTENT_3PASS = 4 /**< the consistent fit drawn as the paper's three passes
                                 * (what --multipass-fit consistent did before issue 14): R4
                                 * bounds 1 − (1 − s·x)² by cmax, which loses to LINEAR for
                                 * bright colours and thick cells; for the study of the cause */
} cvr_mp_mode;

/** "exact", "linear", "consistent", "paper", "consistent-3pass"; NULL for an unknown mode. */
const char *cvr_mp_mode_name(cvr_mp_mode m);

/** The composited value at x (clamped to [0,1]) of a channel of colour `colour` in a cell whose
 * largest channel is cmax (R4 looks at it; pass colour itself for a grey cell) over
 * `background`. Needs 0 <= k <= 1e300, 0 <= colour <= cmax <= 1, 0 <= background <= 1.
 * Errors: CVR_ERR_ARG (out NULL, unknown mode, out of range), CVR_ERR_NONFINITE (NaN). */
cvr_status cvr_mp_cell_composite(cvr_ctx *ctx, cvr_mp_mode mode, double k, double colour, double cmax,
                                 double background, double x, double *out);

/** A mode's error against the exact value over x ∈ [0,1] (uniform in x, as the fits measure it):
 * rms = sqrt(∫ e² dx), mean = ∫ e dx (signed: < 0 darker than exact), max_abs = max |e| over
 * the quadrature nodes (rule R8: composite Simpson, 2 × 2048 panels). */
typedef struct cvr_mp_cell_err {
    double rms, mean, max_abs;
} cvr_mp_cell_err;
/** @var cvr_mp_cell_err::rms
 * sqrt(∫ e² dx). */
/** @var cvr_mp_cell_err::mean
 * ∫ e dx, signed (< 0: darker than exact). */
/** @var cvr_mp_cell_err::max_abs
 * max |e| over the quadrature nodes. */
/** Arguments and errors as cvr_mp_cell_composite (without x). Deterministic. */
cvr_status cvr_mp_cell_error(cvr_ctx *ctx, cvr_mp_mode mode, double k, double colour, double cmax,
                             double background, cvr_mp_cell_err *out);

#ifdef __cplusplus
}
#endif
#endif
