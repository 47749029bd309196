/* raster_triangle.c — scan conversion and Gouraud shading of the emulated VGX (paper §2, §4:
 * Gouraud-shaded polygons, colours linear in screen space): integer edge functions with the
 * top-left fill rule (Giesen, "Triangle rasterization in practice"), fixed-point colour planes,
 * ordered dithering, the fragment loop with specialised blend kernels (SSE2 on x86-64, with
 * portable C twins), lines and points.
 * Omits: depth, texture, perspective-correct interpolation, wide lines, antialiasing. */
#include "raster_internal.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

#if defined(__GNUC__)
#define ALWAYS_INLINE __attribute__((always_inline)) inline
#else
#define ALWAYS_INLINE inline
#endif

#define FIX_ONE 4294967296.0         /* 2^32 */
#define FIX_HALF ((int64_t)1 << 31)  /* 1/2 in 32.32 */
#define FIX_LIM 1152921504606846976.0 /* 2^60: clamp for fixed-point conversions */

/* R17: 4x4 ordered dithering (Bayer). With dithering on, the 8-bit fragment value is
 * floor(v + (2*B[j&3][i&3] + 1)/32) instead of floor(v + 1/2) (R6), for all four channels;
 * j is the framebuffer row (0 = bottom), i the column. The float buffer is never dithered.
 * Integer vertex values stay exact since (2B+1)/32 < 1. */
static const int bayer4[4][4] = {{0, 8, 2, 10}, {12, 4, 14, 6}, {3, 11, 1, 9}, {15, 7, 13, 5}};
/* the dither offset minus the 1/2 already in the accumulators, in 32.32 and in 10.22 */
static int64_t dither_adj(int i, int j) { return ((int64_t)(2 * bayer4[j & 3][i & 3] + 1) << 27) - FIX_HALF; }
static int64_t dither_adj22(int i, int j) { return ((int64_t)(2 * bayer4[j & 3][i & 3] + 1) << 17) - ((int64_t)1 << 21); }

/* double -> 32.32 fixed, round to nearest, clamped to +-2^60 (no overflow for any input). */
static int64_t fix32(double v)
{
    double t = v * FIX_ONE;
    if (t > FIX_LIM) t = FIX_LIM;
    if (t < -FIX_LIM) t = -FIX_LIM;
    return cvr__floor_i64(t + 0.5);
}

/* floor(a / 2^n) for -2^62 <= a < 2^62, 0 < n < 62, without signed shifts:
 * floor((a + 2^62) / 2^n) - 2^(62-n), the shifted operand being non-negative. */
static ALWAYS_INLINE int64_t floor_shift(int64_t a, int n)
{
    return (int64_t)(((uint64_t)a + ((uint64_t)1 << 62)) >> n) - ((int64_t)1 << (62 - n));
}

/* R6: Gouraud interpolation of the 8-bit path. Vertex colours are first quantised to 8 bits
 * (R5), so vertex values V_k are integers 0..255. The plane V(p) = sum_k V_k E_k(p) / A2
 * (E_k the exact integer edge functions of the snapped vertices, A2 twice the area) is set
 * up once per triangle in 32.32 fixed point (int64): value A0 at the centre of the bounding
 * box's first pixel and gradients Gx, Gy per pixel, computed in double from the integer
 * edge functions and rounded to 2^-32 (cvr__tri_planes). The value at the first pixel x of
 * a span in row j is exactly A0 + (x-bx0) Gx + (j-by0) Gy (integer arithmetic: independent
 * of traversal order and thread); error against the exact plane below 2^-16.
 * R6b: a plane too steep for that (|A0| + |Gx| w + |Gy| h > 2^27 in pixel units, e.g. a
 * sliver with a large colour change) gets its span start values from the convex
 * combination sum_k V_k E_k/A2 in double, clamped to [0, 255], rounded to 2^-32.
 * R6c: along a span the four values are stepped in 10.22 fixed point, two channels to a
 * 64-bit word (R,B and G,A; each lane holds (v + 256) * 2^22): start = floor(start32 / 2^10),
 * step = round(Gx / 2^10). After n steps the error is below 2^-16 + (n+1) 2^-22, under 2^-8
 * for any span (n < 16384).
 * R6d: the fragment value is floor(v + 1/2) (round half up; the 1/2 is in the start value),
 * taken modulo 256 of the lane's integer part (exact since 0 <= v+1/2 < 256). At a pixel
 * whose centre is exactly a vertex the fragment equals that vertex's 8-bit colour, since the
 * vertex value is an integer and the error is far below 1/2. */
typedef struct tri_setup {
    int bx0, bx1, by0, by1;
    int jlo, jhi;    /* R7c: rows left after the horizontal edge (if any), within by0..by1 */
    int64_t e0[3];   /* biased edge functions at the centre of pixel (bx0, by0) */
    int64_t ex[3], ey[3];
    int64_t bias[3]; /* 0 (top-left) or -1 (R8): covered iff every biased E >= 0 */
    double inv_a2;
    int conditioned;
    int exact;       /* R21: float alpha from the interpolated optical depth */
    double escale;   /* R21: its opacity scale */
    const int64_t *gxf, *gyf;
    int64_t a0b[4];            /* A0 + 256 (32.32), conditioned planes only */
    uint64_t step_rb, step_ga; /* R6c packed x steps */
    uint32_t step4[4];         /* R22: the same steps, one per channel (mod 2^32) */
    /* R7c span walker: slot s holds floor(T_s(j) / d_s), T_s linear in the row (t0 at row by0,
     * + tstep per row; tstep = sq d + sr, 0 <= sr < d). Slots 0-1 are lower bounds of the
     * covered column offset x - bx0, slots 2-3 upper bounds; unused slots are constants. */
    int64_t t0[4], tstep[4], d[4], sq[4], sr[4];
    double v[3][4];
} tri_setup;

#define FIX_COND 576460752303423488.0 /* 2^59 = 2^27 pixel units in 32.32 */

/* Plane setup (R6), done at draw time by each owner that draws part of the triangle (P1-P3 in raster.c). With E_k the edge function opposite vertex k, dE_k/dx = ex_k
 * per pixel, so Gx = sum_k V_k ex_k / A2 (numerator exact in int64, < 2^47), likewise Gy;
 * A0 = V_0 + Gx (px0 - x0) + Gy (py0 - y0) at the centre (px0, py0) of pixel (bx0, by0).
 * Conditioned when, in 32.32 units, |A0| + |Gx| w + |Gy| h <= 2^59 (no int64 overflow
 * anywhere in the box) and |Gx (px0 - x0)| + |Gy (py0 - y0)| <= 2^59 (A0 rounding error
 * below 2^-26). */
void cvr__tri_planes_ref(cvr__op *op)
{
    int64_t X[3] = {op->x[0], op->x[1], op->x[2]}, Y[3] = {op->y[0], op->y[1], op->y[2]};
    int64_t a2 = (X[1] - X[0]) * (Y[2] - Y[0]) - (Y[1] - Y[0]) * (X[2] - X[0]);
    /* ex_k / 256 = -(y_b - y_a), ey_k / 256 = x_b - x_a (edge k from vertex k+1 to k+2) */
    int64_t ex0 = -(Y[2] - Y[1]), ex1 = -(Y[0] - Y[2]), ex2 = -(Y[1] - Y[0]);
    int64_t ey0 = X[2] - X[1], ey1 = X[0] - X[2], ey2 = X[1] - X[0];
    double s = FIX_ONE * CVR__SUBPIX / (double)a2;
    double dxp = (double)((int64_t)op->bx0 * CVR__SUBPIX + CVR__HALF - X[0]) * (1.0 / CVR__SUBPIX);
    double dyp = (double)((int64_t)op->by0 * CVR__SUBPIX + CVR__HALF - Y[0]) * (1.0 / CVR__SUBPIX);
    double w = op->bx1 - op->bx0, h = op->by1 - op->by0;
    double a0[4], gx[4], gy[4];
    int cond = 1;
    for (int c = 0; c < 4; c++) {
        int64_t v0 = op->c[0][c], v1 = op->c[1][c], v2 = op->c[2][c];
        gx[c] = (double)(v0 * ex0 + v1 * ex1 + v2 * ex2) * s;
        gy[c] = (double)(v0 * ey0 + v1 * ey1 + v2 * ey2) * s;
        double tx = gx[c] * dxp, ty = gy[c] * dyp;
        a0[c] = (double)v0 * FIX_ONE + tx + ty;
        cond &= fabs(a0[c]) + fabs(gx[c]) * w + fabs(gy[c]) * h <= FIX_COND;
        cond &= fabs(tx) + fabs(ty) <= FIX_COND;
    }
    if (cond) { /* all values well inside int64 */
        for (int c = 0; c < 4; c++) {
            op->a0f[c] = cvr__floor_i64(a0[c] + 0.5) + FIX_HALF;
            op->gxf[c] = cvr__floor_i64(gx[c] + 0.5);
            op->gyf[c] = cvr__floor_i64(gy[c] + 0.5);
        }
    } else {
        for (int c = 0; c < 4; c++) {
            op->a0f[c] = fix32(a0[c] * (1.0 / FIX_ONE)) + FIX_HALF;
            op->gxf[c] = fix32(gx[c] * (1.0 / FIX_ONE));
            op->gyf[c] = fix32(gy[c] * (1.0 / FIX_ONE));
        }
    }
    op->conditioned = (uint8_t)cond;
}

#if defined(__SSE2__) && defined(__x86_64__)
/* R6 on SSE2: the same double operations as cvr__tri_planes_ref, lane by lane (channels 0-1 and
 * 2-3 in two registers; IEEE double arithmetic is the same in a vector lane, and the build never
 * contracts a*b+c), so the same bits. A flat channel (R6e) goes through the same arithmetic:
 * its numerators are 0, so Gx = Gy = +0 (s > 0) and A0 = V_0 2^32 exactly. */
static ALWAYS_INLINE __m128i u8x4_epi32(const uint8_t c[4])
{
    uint32_t u;
    memcpy(&u, c, 4);
    const __m128i z = _mm_setzero_si128();
    return _mm_unpacklo_epi16(_mm_unpacklo_epi8(_mm_cvtsi32_si128((int)u), z), z);
}

/* floor(a + 1/2) of both lanes, as cvr__floor_i64 (|a| <= 2^59 + 1/2 when conditioned) */
static ALWAYS_INLINE void round2(__m128d a, int64_t *lo, int64_t *hi, int64_t add)
{
    const __m128d t = _mm_add_pd(a, _mm_set1_pd(0.5));
    *lo = cvr__floor_i64(_mm_cvtsd_f64(t)) + add;
    *hi = cvr__floor_i64(_mm_cvtsd_f64(_mm_unpackhi_pd(t, t))) + add;
}

/* All four channels in two registers of two doubles. The numerators are formed in double:
 * (V_1 - V_0) ex_1 + (V_2 - V_0) ex_2 with |V_k - V_0| <= 255 and |ex_k| < 2^30 (R3) is exact
 * in double (products below 2^38), so it equals the reference's converted int64 sum (up to
 * the sign of a zero, which no later operation turns into a different integer). A flat
 * channel gets Gx = Gy = +-0 and A0 = V_0 2^32, as R6e writes it. Returns 0, writing nothing,
 * when some channel is not conditioned. */
static int tri_planes_sse2(cvr__op *op)
{
    const int64_t X0 = op->x[0], X1 = op->x[1], X2 = op->x[2], Y0 = op->y[0], Y1 = op->y[1], Y2 = op->y[2];
    const int64_t a2 = (X1 - X0) * (Y2 - Y0) - (Y1 - Y0) * (X2 - X0);
    const __m128d ex1 = _mm_set1_pd((double)(Y2 - Y0)), ex2 = _mm_set1_pd((double)(Y0 - Y1));
    const __m128d ey1 = _mm_set1_pd((double)(X0 - X2)), ey2 = _mm_set1_pd((double)(X1 - X0));
    const __m128d s = _mm_set1_pd(FIX_ONE * CVR__SUBPIX / (double)a2);
    const __m128d dxp = _mm_set1_pd((double)((int64_t)op->bx0 * CVR__SUBPIX + CVR__HALF - X0) * (1.0 / CVR__SUBPIX));
    const __m128d dyp = _mm_set1_pd((double)((int64_t)op->by0 * CVR__SUBPIX + CVR__HALF - Y0) * (1.0 / CVR__SUBPIX));
    const __m128d w = _mm_set1_pd((double)(op->bx1 - op->bx0)), h = _mm_set1_pd((double)(op->by1 - op->by0));
    const __m128d lim = _mm_set1_pd(FIX_COND), absm = _mm_castsi128_pd(_mm_set1_epi64x(INT64_MAX));
    const __m128d one32 = _mm_set1_pd(FIX_ONE);
    const __m128i c0 = u8x4_epi32(op->c[0]), d1 = _mm_sub_epi32(u8x4_epi32(op->c[1]), c0);
    const __m128i d2 = _mm_sub_epi32(u8x4_epi32(op->c[2]), c0);
    __m128d gx[2], gy[2], a0[2], ok = _mm_castsi128_pd(_mm_set1_epi32(-1));
    for (int q = 0; q < 2; q++) { /* channels 2q, 2q + 1 */
        const __m128d e1 = _mm_cvtepi32_pd(q ? _mm_srli_si128(d1, 8) : d1);
        const __m128d e2 = _mm_cvtepi32_pd(q ? _mm_srli_si128(d2, 8) : d2);
        const __m128d v0 = _mm_cvtepi32_pd(q ? _mm_srli_si128(c0, 8) : c0);
        gx[q] = _mm_mul_pd(_mm_add_pd(_mm_mul_pd(e1, ex1), _mm_mul_pd(e2, ex2)), s);
        gy[q] = _mm_mul_pd(_mm_add_pd(_mm_mul_pd(e1, ey1), _mm_mul_pd(e2, ey2)), s);
        const __m128d tx = _mm_mul_pd(gx[q], dxp), ty = _mm_mul_pd(gy[q], dyp);
        a0[q] = _mm_add_pd(_mm_add_pd(_mm_mul_pd(v0, one32), tx), ty);
        const __m128d m1 = _mm_add_pd(_mm_add_pd(_mm_and_pd(a0[q], absm), _mm_mul_pd(_mm_and_pd(gx[q], absm), w)),
                                      _mm_mul_pd(_mm_and_pd(gy[q], absm), h));
        const __m128d m2 = _mm_add_pd(_mm_and_pd(tx, absm), _mm_and_pd(ty, absm));
        ok = _mm_and_pd(ok, _mm_and_pd(_mm_cmple_pd(m1, lim), _mm_cmple_pd(m2, lim)));
    }
    if (_mm_movemask_pd(ok) != 3) return 0; /* rare: the scalar code's unconditioned branch */
    for (int q = 0; q < 2; q++) {
        round2(a0[q], &op->a0f[2 * q], &op->a0f[2 * q + 1], FIX_HALF);
        round2(gx[q], &op->gxf[2 * q], &op->gxf[2 * q + 1], 0);
        round2(gy[q], &op->gyf[2 * q], &op->gyf[2 * q + 1], 0);
    }
    op->conditioned = 1;
    return 1;
}
#endif

#if CVR__AVX2
#include <immintrin.h>
#define AVX2_FN __attribute__((target("avx2")))
/* R27 (R6 on AVX2): the operations of tri_planes_sse2 with all four channels in the four double
 * lanes of one register, lane c = channel c (the same IEEE operations on the same operands in
 * the same order, never contracted: the same bits; the comparisons are the same predicate).
 * The rounding floor(a + 1/2) is _mm256_floor_pd of the same sum (exact), and the integral
 * double f goes to int64 as bits(f + 1.5 2^52) - bits(1.5 2^52), exact for |f| < 2^51; a
 * triangle with a larger value (a steep plane) returns 0, writing nothing, and takes
 * tri_planes_sse2, as does one with an unconditioned channel. */
static AVX2_FN int tri_planes_avx2(cvr__op *op)
{
    const int64_t X0 = op->x[0], X1 = op->x[1], X2 = op->x[2], Y0 = op->y[0], Y1 = op->y[1], Y2 = op->y[2];
    const int64_t a2 = (X1 - X0) * (Y2 - Y0) - (Y1 - Y0) * (X2 - X0);
    const __m256d ex1 = _mm256_set1_pd((double)(Y2 - Y0)), ex2 = _mm256_set1_pd((double)(Y0 - Y1));
    const __m256d ey1 = _mm256_set1_pd((double)(X0 - X2)), ey2 = _mm256_set1_pd((double)(X1 - X0));
    const __m256d s = _mm256_set1_pd(FIX_ONE * CVR__SUBPIX / (double)a2);
    const __m256d dxp =
        _mm256_set1_pd((double)((int64_t)op->bx0 * CVR__SUBPIX + CVR__HALF - X0) * (1.0 / CVR__SUBPIX));
    const __m256d dyp =
        _mm256_set1_pd((double)((int64_t)op->by0 * CVR__SUBPIX + CVR__HALF - Y0) * (1.0 / CVR__SUBPIX));
    const __m256d w = _mm256_set1_pd((double)(op->bx1 - op->bx0)), h = _mm256_set1_pd((double)(op->by1 - op->by0));
    const __m256d lim = _mm256_set1_pd(FIX_COND), absm = _mm256_castsi256_pd(_mm256_set1_epi64x(INT64_MAX));
    const __m128i c0 = u8x4_epi32(op->c[0]), d1 = _mm_sub_epi32(u8x4_epi32(op->c[1]), c0);
    const __m128i d2 = _mm_sub_epi32(u8x4_epi32(op->c[2]), c0);
    const __m256d e1 = _mm256_cvtepi32_pd(d1), e2 = _mm256_cvtepi32_pd(d2), v0 = _mm256_cvtepi32_pd(c0);
    const __m256d gx = _mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(e1, ex1), _mm256_mul_pd(e2, ex2)), s);
    const __m256d gy = _mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(e1, ey1), _mm256_mul_pd(e2, ey2)), s);
    const __m256d tx = _mm256_mul_pd(gx, dxp), ty = _mm256_mul_pd(gy, dyp);
    const __m256d a0 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(v0, _mm256_set1_pd(FIX_ONE)), tx), ty);
    const __m256d m1 = _mm256_add_pd(
        _mm256_add_pd(_mm256_and_pd(a0, absm), _mm256_mul_pd(_mm256_and_pd(gx, absm), w)),
        _mm256_mul_pd(_mm256_and_pd(gy, absm), h));
    const __m256d m2 = _mm256_add_pd(_mm256_and_pd(tx, absm), _mm256_and_pd(ty, absm));
    const __m256d ok = _mm256_and_pd(_mm256_cmp_pd(m1, lim, _CMP_LE_OS), _mm256_cmp_pd(m2, lim, _CMP_LE_OS));
    if (_mm256_movemask_pd(ok) != 15) return 0;
    const __m256d half = _mm256_set1_pd(0.5), big = _mm256_set1_pd(2251799813685248.0); /* 2^51 */
    const __m256d fa = _mm256_floor_pd(_mm256_add_pd(a0, half)), fx = _mm256_floor_pd(_mm256_add_pd(gx, half));
    const __m256d fy = _mm256_floor_pd(_mm256_add_pd(gy, half));
    const __m256d in = _mm256_and_pd(_mm256_and_pd(_mm256_cmp_pd(_mm256_and_pd(fa, absm), big, _CMP_LT_OS),
                                                   _mm256_cmp_pd(_mm256_and_pd(fx, absm), big, _CMP_LT_OS)),
                                     _mm256_cmp_pd(_mm256_and_pd(fy, absm), big, _CMP_LT_OS));
    if (_mm256_movemask_pd(in) != 15) return 0;
    const __m256d magic = _mm256_set1_pd(6755399441055744.0); /* 1.5 2^52 */
    const __m256i mb = _mm256_castpd_si256(magic);
    const __m256i ia = _mm256_add_epi64(_mm256_sub_epi64(_mm256_castpd_si256(_mm256_add_pd(fa, magic)), mb),
                                        _mm256_set1_epi64x(FIX_HALF));
    const __m256i ix = _mm256_sub_epi64(_mm256_castpd_si256(_mm256_add_pd(fx, magic)), mb);
    const __m256i iy = _mm256_sub_epi64(_mm256_castpd_si256(_mm256_add_pd(fy, magic)), mb);
    _mm256_storeu_si256((__m256i *)(void *)op->a0f, ia);
    _mm256_storeu_si256((__m256i *)(void *)op->gxf, ix);
    _mm256_storeu_si256((__m256i *)(void *)op->gyf, iy);
    op->conditioned = 1;
    return 1;
}
#endif

int cvr__cpu_avx2(void)
{
#if CVR__AVX2
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") ? 1 : 0;
#else
    return 0;
#endif
}

/* The live channels' planes in scalar double arithmetic (conditioned or not). */
static void tri_planes_scalar(cvr__op *op, const int64_t d1[4], const int64_t d2[4], unsigned live)
{
    const int64_t X0 = op->x[0], X1 = op->x[1], X2 = op->x[2], Y0 = op->y[0], Y1 = op->y[1], Y2 = op->y[2];
    const int64_t a2 = (X1 - X0) * (Y2 - Y0) - (Y1 - Y0) * (X2 - X0);
    const int64_t ex1 = Y2 - Y0, ex2 = Y0 - Y1; /* -(Y0 - Y2), -(Y1 - Y0) */
    const int64_t ey1 = X0 - X2, ey2 = X1 - X0;
    const double s = FIX_ONE * CVR__SUBPIX / (double)a2;
    const double dxp = (double)((int64_t)op->bx0 * CVR__SUBPIX + CVR__HALF - X0) * (1.0 / CVR__SUBPIX);
    const double dyp = (double)((int64_t)op->by0 * CVR__SUBPIX + CVR__HALF - Y0) * (1.0 / CVR__SUBPIX);
    const double w = op->bx1 - op->bx0, h = op->by1 - op->by0;
    double a0[4], gx[4], gy[4];
    int cond = 1;
    for (int c = 0; c < 4; c++) {
        if (!(live >> c & 1u)) continue;
        const double v0 = op->c[0][c];
        gx[c] = (double)(d1[c] * ex1 + d2[c] * ex2) * s;
        gy[c] = (double)(d1[c] * ey1 + d2[c] * ey2) * s;
        double tx = gx[c] * dxp, ty = gy[c] * dyp;
        a0[c] = v0 * FIX_ONE + tx + ty;
        cond &= (fabs(a0[c]) + fabs(gx[c]) * w + fabs(gy[c]) * h <= FIX_COND) & (fabs(tx) + fabs(ty) <= FIX_COND);
    }
    for (int c = 0; c < 4; c++) {
        if (!(live >> c & 1u)) continue;
        if (cond) { /* all values well inside int64 */
            op->a0f[c] = cvr__floor_i64(a0[c] + 0.5) + FIX_HALF;
            op->gxf[c] = cvr__floor_i64(gx[c] + 0.5);
            op->gyf[c] = cvr__floor_i64(gy[c] + 0.5);
        } else {
            op->a0f[c] = fix32(a0[c] * (1.0 / FIX_ONE)) + FIX_HALF;
            op->gxf[c] = fix32(gx[c] * (1.0 / FIX_ONE));
            op->gyf[c] = fix32(gy[c] * (1.0 / FIX_ONE));
        }
    }
    op->conditioned = (uint8_t)cond;
}

/* The same planes as cvr__tri_planes_ref, bit for bit: every double operation is the same
 * (same operands, same order); only the integer numerators are formed with fewer products
 * (ex_0 = -(ex_1 + ex_2), so sum_k V_k ex_k = (V_1 - V_0) ex_1 + (V_2 - V_0) ex_2, exact).
 * R6e: a flat channel (V_0 = V_1 = V_2) is written without double work: its numerators are 0,
 * so the reference gets Gx = Gy = +-0 and A0 = V_0 2^32 (+ +-0) exactly, which passes both
 * conditioning tests and rounds (either way) to A0 = V_0 2^32 + 1/2, Gx = Gy = 0. The other
 * channels' conditioning decides alone (a flat channel never fails it). */
static ALWAYS_INLINE void tri_planes(cvr__op *op, const int simd)
{
#if CVR__AVX2
    if (simd >= 2 && tri_planes_avx2(op)) return;
#endif
#if defined(__SSE2__) && defined(__x86_64__)
    if (simd && tri_planes_sse2(op)) return;
#endif
    int64_t d1[4], d2[4];
    unsigned live = 0;
    for (int c = 0; c < 4; c++) {
        const int64_t v0 = op->c[0][c];
        d1[c] = (int64_t)op->c[1][c] - v0;
        d2[c] = (int64_t)op->c[2][c] - v0;
        live |= (unsigned)((d1[c] | d2[c]) != 0) << c;
        op->a0f[c] = (v0 << 32) + FIX_HALF; /* R6e; overwritten below for a live channel */
        op->gxf[c] = 0;
        op->gyf[c] = 0;
    }
    op->conditioned = 1;
    if (!live) return;
    (void)simd;
    tri_planes_scalar(op, d1, d2, live);
}

void cvr__tri_planes(cvr__op *op) { tri_planes(op, 1); }
void cvr__tri_planes_avx2(cvr__op *op) { tri_planes(op, 2); }
void cvr__tri_planes_job(const cvr__job *job, cvr__op *op)
{
    if (cvr__job_avx2(job)) tri_planes(op, 2);
    else tri_planes(op, 1);
}
void cvr__tri_planes_scalar(cvr__op *op) { tri_planes(op, 0); }

/* R6c: a 32.32 step -> 10.22 (rounded), as a lane addend (two's complement, mod 2^64). */
static uint64_t step22(int64_t g)
{
    if (g > ((int64_t)1 << 50)) g = (int64_t)1 << 50; /* only single-pixel spans see such steps */
    if (g < -((int64_t)1 << 50)) g = -((int64_t)1 << 50);
    return (uint64_t)floor_shift(g + 512, 10);
}

/* floor(a / d) for d > 0, and the remainder a - d floor(a / d) in [0, d). */
static ALWAYS_INLINE int64_t floor_divr(int64_t a, int64_t d, int64_t *rem)
{
    int64_t q = a / d, r = a % d;
    int64_t neg = -(int64_t)(r < 0); /* C division truncates: step down for a negative remainder */
    *rem = r + (d & neg);
    return q + neg;
}

#define SLOT_FAR ((int64_t)1 << 60) /* an unused slot's bound: beyond any column offset */

/* R7c: the covered pixels of a row are found from the edge equations directly, not by testing
 * pixels. With i = x - bx0 and E_k(i) = E_k(row) + i ex_k (biased, R7/R8), pixel i is covered iff
 * every E_k(i) >= 0. An edge with ex_k > 0 allows i >= ceil(-E_k / ex_k) = floor((ex_k - 1 -
 * E_k) / ex_k); one with ex_k < 0 allows i <= floor(E_k / -ex_k); a horizontal edge (ex_k = 0)
 * allows a whole row or none, so it narrows the range of rows instead. Each bound is floor(T / d)
 * for T linear in the row and is stepped from row to row as an exact quotient and remainder. The
 * span is the intersection of these bounds with the bounding box: exactly the pixels that the
 * per-pixel test of R7b accepts (a convex set meets a row in one run). */
static ALWAYS_INLINE void span_slots(const int64_t e0k[3], const int64_t exk[3], const int64_t eyk[3], int by0, int by1,
                                     int64_t d[4], int64_t t0[4], int64_t tstep[4], int64_t sq[4], int64_t sr[4],
                                     int *jlop, int *jhip)
{
    int nlo = 0, nhi = 2;
    int jlo = by0, jhi = by1;
    for (int k = 0; k < 3; k++) {
        int64_t ex = exk[k], ey = eyk[k], e0 = e0k[k];
        int s;
        if (ex > 0 && nlo < 2) {
            s = nlo++;
            d[s] = ex;
            t0[s] = ex - 1 - e0;
            tstep[s] = -ey;
        } else if (ex < 0 && nhi < 4) {
            s = nhi++;
            d[s] = -ex;
            t0[s] = e0;
            tstep[s] = ey;
        } else {
            /* horizontal: rows by0 + dj with e0 + dj ey >= 0 (ey != 0: the area is not zero) */
            int64_t r;
            if (ey > 0) {
                int64_t lo = floor_divr(ey - 1 - e0, ey, &r);
                if (lo > jhi - by0 + 1) lo = jhi - by0 + 1;
                if (by0 + lo > jlo) jlo = (int)(by0 + lo);
            } else if (ey < 0) {
                int64_t hi = floor_divr(e0, -ey, &r);
                if (hi < jlo - by0 - 1) hi = jlo - by0 - 1;
                if (by0 + hi < jhi) jhi = (int)(by0 + hi);
            } else {
                jhi = jlo - 1; /* cannot happen for a set-up triangle */
            }
            continue;
        }
        sq[s] = floor_divr(tstep[s], d[s], &sr[s]);
    }
    for (int s = nlo; s < 2; s++) {
        d[s] = 1;
        t0[s] = -SLOT_FAR;
        tstep[s] = sq[s] = sr[s] = 0;
    }
    for (int s = nhi; s < 4; s++) {
        d[s] = 1;
        t0[s] = SLOT_FAR;
        tstep[s] = sq[s] = sr[s] = 0;
    }
    *jlop = jlo;
    *jhip = jhi;
}

static void span_walker(tri_setup *S)
{
    span_slots(S->e0, S->ex, S->ey, S->by0, S->by1, S->d, S->t0, S->tstep, S->sq, S->sr, &S->jlo, &S->jhi);
}

/* R7: E_ab(p) = (xb - xa)(py - ya) - (yb - ya)(px - xa), > 0 left of a->b; edge k runs from
 * vertex a = (k + 1) mod 3 to b = (k + 2) mod 3. The biased edge functions (R8: bias 0 on a
 * top-left edge, else -1) at the centre (px, py) of pixel (bx0, by0) and their steps per pixel. */
static ALWAYS_INLINE void tri_edge(int64_t xa, int64_t ya, int64_t xb, int64_t yb, int64_t px, int64_t py, unsigned tl,
                                   int64_t *e0, int64_t *ex, int64_t *ey, int64_t *bias)
{
    *bias = (tl & 1u) ? 0 : -1;
    *e0 = (xb - xa) * (py - ya) - (yb - ya) * (px - xa) + *bias;
    *ex = -(yb - ya) * CVR__SUBPIX;
    *ey = (xb - xa) * CVR__SUBPIX;
}

static ALWAYS_INLINE void tri_edges(const cvr__op *op, int64_t e0[3], int64_t ex[3], int64_t ey[3], int64_t bias[3])
{
    const int64_t px = (int64_t)op->bx0 * CVR__SUBPIX + CVR__HALF, py = (int64_t)op->by0 * CVR__SUBPIX + CVR__HALF;
    const int64_t X0 = op->x[0], X1 = op->x[1], X2 = op->x[2], Y0 = op->y[0], Y1 = op->y[1], Y2 = op->y[2];
    const unsigned tl = op->tl;
    tri_edge(X1, Y1, X2, Y2, px, py, tl, &e0[0], &ex[0], &ey[0], &bias[0]);
    tri_edge(X2, Y2, X0, Y0, px, py, tl >> 1, &e0[1], &ex[1], &ey[1], &bias[1]);
    tri_edge(X0, Y0, X1, Y1, px, py, tl >> 2, &e0[2], &ex[2], &ey[2], &bias[2]);
}

/* The box and the edge functions (R7, R8). */
static ALWAYS_INLINE void setup_edges(const cvr__op *op, tri_setup *S)
{
    S->bx0 = op->bx0;
    S->bx1 = op->bx1;
    S->by0 = op->by0;
    S->by1 = op->by1;
    tri_edges(op, S->e0, S->ex, S->ey, S->bias);
}

/* The colour planes' start values and steps (R6, R6c). */
static ALWAYS_INLINE void setup_planes(const cvr__op *op, tri_setup *S)
{
    const int64_t add = op->conditioned ? (int64_t)256 << 32 : 0;
    for (int c = 0; c < 4; c++) S->a0b[c] = op->a0f[c] + add; /* used only when conditioned */
    S->gxf = op->gxf;
    S->gyf = op->gyf;
    for (int c = 0; c < 4; c++) S->step4[c] = (uint32_t)step22(op->gxf[c]);
    S->conditioned = op->conditioned;
}

/* The rest of the setup for the general traversals and kernels. */
static void setup(const cvr__op *op, tri_setup *S, int need_bary)
{
    const int64_t X[3] = {op->x[0], op->x[1], op->x[2]}, Y[3] = {op->y[0], op->y[1], op->y[2]};
    setup_planes(op, S);
    S->step_rb = step22(op->gxf[0]) + (step22(op->gxf[2]) << 32);
    S->step_ga = step22(op->gxf[1]) + (step22(op->gxf[3]) << 32);
    S->inv_a2 = 0.0;
    if (!need_bary && S->conditioned) return;
    int64_t a2 = (X[1] - X[0]) * (Y[2] - Y[0]) - (Y[1] - Y[0]) * (X[2] - X[0]);
    S->inv_a2 = 1.0 / (double)a2;
    for (int k = 0; k < 3; k++)
        for (int c = 0; c < 4; c++) S->v[k][c] = op->c[k][c];
}

/* Packed 10.22 accumulators at the first pixel x of a span in row j (R6, R6b, R6c). e[] are the
 * biased edge functions at (x, j). rowv: NULL, or A0 + 256 + (j - by0) Gy per channel (mod 2^64,
 * kept by the row walker); the sum below is the same integer either way (R6: exact). */
static ALWAYS_INLINE void span_start(const tri_setup *S, int x, int j, const int64_t e[3], const uint64_t *rowv,
                                     uint64_t *rb, uint64_t *ga)
{
    uint64_t l[4];
    if (S->conditioned) {
        /* the value at a covered pixel is in [0, 255.5] up to 2^-16, so v + 256 > 0 and the
         * conversion is a plain shift (a0b = A0 + 256 in 32.32; no overflow when conditioned) */
        int64_t di = x - S->bx0, dj = j - S->by0;
        if (rowv)
            for (int c = 0; c < 4; c++) l[c] = (rowv[c] + (uint64_t)di * (uint64_t)S->gxf[c]) >> 10;
        else
            for (int c = 0; c < 4; c++) l[c] = (uint64_t)(S->a0b[c] + di * S->gxf[c] + dj * S->gyf[c]) >> 10;
    } else {
        double w[3];
        for (int k = 0; k < 3; k++) w[k] = (double)(e[k] - S->bias[k]) * S->inv_a2;
        for (int c = 0; c < 4; c++) {
            double v = S->v[0][c] * w[0] + S->v[1][c] * w[1] + S->v[2][c] * w[2];
            v = v > 0.0 ? v : 0.0;
            v = v < 255.0 ? v : 255.0;
            l[c] = (uint64_t)(fix32(v) + FIX_HALF + ((int64_t)256 << 32)) >> 10;
        }
    }
    *rb = l[0] | (l[2] << 32);
    *ga = l[1] | (l[3] << 32);
}

/* The four 8-bit fragment values in 16-bit lanes from the packed accumulators (R6d). */
static ALWAYS_INLINE uint64_t acc_lanes(uint64_t rb, uint64_t ga)
{
    const uint64_t m = 0x000000FF000000FFull;
    return ((rb >> 22) & m) | (((ga >> 22) & m) << 16);
}

/* One general fragment: any blend, dithered or not, u8 and/or f32 buffers (reference path).
 * R16: lost = the 8-bit result equals the previous 8-bit pixel in all four channels while the
 * blend changed the pixel in exact arithmetic: with a float buffer, while the float result
 * differs from the previous float pixel in some channel; without one, while the real-valued
 * blend of the same 8-bit inputs differs from the previous value. Float-only: never lost.
 * saturated = an 8-bit channel sum was clamped at 255 (float-only: a float sum above 1). */
static void frag_general(cvr__job *job, size_t pix, const uint8_t s8[4], const float *sf)
{
    cvr_fb *fb = job->fb;
    int sfac = job->st.sf, dfac = job->st.df;
    unsigned fl = 0;
    int unchanged8 = 0, lost = 0, sat = 0;
    cvr_trace *const tr = job->trace; /* R23: the pixel before is kept only while tracing */
    uint8_t b8[4] = {0, 0, 0, 0};
    float bf[4] = {0, 0, 0, 0};
    job->fragments++;
    if (fb->u8) {
        uint8_t *p = fb->u8 + 4 * pix, n8[4];
        if (tr) memcpy(b8, p, 4);
        fl = cvr__blend8_ref(s8, p, sfac, dfac, job->st.product, n8);
        unchanged8 = memcmp(n8, p, 4) == 0;
        memcpy(p, n8, 4);
        sat = (fl & CVR__B_SAT) != 0;
    }
    if (fb->f32) {
        float *q = fb->f32 + 4 * pix, nf[4];
        if (tr) memcpy(bf, q, sizeof bf);
        int fsat = cvr__blendf_ref(sf, q, sfac, dfac, nf);
        int chg = nf[0] != q[0] || nf[1] != q[1] || nf[2] != q[2] || nf[3] != q[3];
        memcpy(q, nf, sizeof nf);
        if (fb->u8) lost = unchanged8 && chg;
        else sat = fsat;
    } else {
        lost = unchanged8 && (fl & CVR__B_EXACTCHG);
    }
    job->lost += (uint64_t)lost;
    job->saturated += (uint64_t)sat;
    if (tr) cvr__trace_fragment(job, pix, s8, sf, b8, bf, lost, sat);
}

/* Float fragment colour (R6f): sum_k c_k w_k in double with w_k = E_k/A2 from the exact
 * integer edge functions, clamped to [0,1], rounded to float. */
static void frag_float(const tri_setup *S, const float *fcol, const int64_t e[3], float out[4])
{
    double w[3];
    for (int k = 0; k < 3; k++) w[k] = (double)(e[k] - S->bias[k]) * S->inv_a2;
    for (int c = 0; c < 4; c++) {
        double v = (double)fcol[c] * w[0] + (double)fcol[4 + c] * w[1] + (double)fcol[8 + c] * w[2];
        if (c == 3 && S->exact) {
            /* R21: exact alpha (float buffer only, beyond the VGX). The alpha slots hold optical
             * depths t_k >= 0; the fragment's depth t = sum_k t_k w_k (the same barycentrics as
             * R6f: linear in screen space) and alpha = scale * (1 - exp(-t)), as -expm1(-t) in
             * double, clamped to [0,1], rounded to float. The colour channels stay R6f. */
            v = v > 0.0 ? v : 0.0;
            v = -expm1(-v) * S->escale;
        }
        v = v > 0.0 ? v : 0.0;
        v = v < 1.0 ? v : 1.0;
        out[c] = (float)v;
    }
}


static ALWAYS_INLINE int ctz64(uint64_t m) /* m != 0 */
{
#if defined(__GNUC__)
    return __builtin_ctzll(m);
#else
    int n = 0;
    while (!(m & 1)) {
        m >>= 1;
        n++;
    }
    return n;
#endif
}

/* R7b: the covered span of a row (convex: one run). e[] are the biased edge functions at
 * column bx0; a pixel is covered iff all three are >= 0 (R7, R8). Boxes up to 64 pixels
 * wide test every pixel branch-free into a bit mask (one loop whose count is fixed per
 * triangle, so no data-dependent exits); wider boxes scan from the left. Returns the count
 * and sets *xs to the first covered column. */
static ALWAYS_INLINE int row_span(const tri_setup *S, const int64_t e[3], int *xs)
{
    int64_t e0 = e[0], e1 = e[1], e2 = e[2];
    const int64_t ex0 = S->ex[0], ex1 = S->ex[1], ex2 = S->ex[2];
    const int w = S->bx1 - S->bx0 + 1;
    if (w <= 64) {
        uint64_t m = 0;
        for (int i = 0; i < w; i++) {
            m |= (~(uint64_t)(e0 | e1 | e2) >> 63) << i;
            e0 += ex0;
            e1 += ex1;
            e2 += ex2;
        }
        if (!m) return 0;
        int first = ctz64(m);
        uint64_t rest = ~(m >> first);
        *xs = S->bx0 + first;
        return rest ? ctz64(rest) : 64;
    }
    int x = S->bx0;
    while ((e0 | e1 | e2) < 0) {
        if (++x > S->bx1) return 0;
        e0 += ex0;
        e1 += ex1;
        e2 += ex2;
    }
    int x0 = x;
    do {
        x++;
        e0 += ex0;
        e1 += ex1;
        e2 += ex2;
    } while (x <= S->bx1 && (e0 | e1 | e2) >= 0);
    *xs = x0;
    return x - x0;
}

#if defined(__SSE2__) && defined(__x86_64__)
/* R16c: the lean walks (draw_fast, draw_wide: an 8-bit buffer alone, R18) do not count lost
 * fragments, which a raster with one buffer never reports (R16b), unless the test hook
 * cvr__raster_count_lost asked for them (CVR__DBG_RAW_LOST: cvr__raster_stats_raw then reads
 * what every other path counts). Such a walk runs its (SA, MSA) kernel as kernel | K_QUIET:
 * the same blend (kernel & K_BLEND), the same bytes, no count_acc. (ONE, ONE) counts its
 * saturated fragments always (reported with any buffer). */
#define K_QUIET 4
#define K_BLEND 3

/* R22's counters of a pixel pair added to cnt without a horizontal step: the SSE2 kernels keep
 * [T0, T1, T0 & U0, T1 & U1] per pair (32-bit lanes, all-ones when true), with T: the 8-bit
 * result equals d in all four channels, U: every lane has s == d or a == 0 (cvr__sse2_count's
 * terms), so that the lost pixels, T and not U, number (T pixels) - (T and U pixels) =
 * count_total(cnt). (ONE, ONE) adds cvr__sse2_count itself: lanes 0, 1 saturated, 2, 3 zero. */
static ALWAYS_INLINE __m128i count_acc(__m128i cnt, __m128i s, __m128i d, __m128i n, const int kernel)
{
    if (kernel == CVR__K_ONE_ONE) return _mm_add_epi32(cnt, cvr__sse2_count(s, d, n, kernel));
    const __m128i z = _mm_setzero_si128();
    const __m128i a = _mm_shufflehi_epi16(_mm_shufflelo_epi16(s, 0xFF), 0xFF);
    const __m128i t = _mm_cmpeq_epi16(n, d);
    const __m128i u = _mm_or_si128(_mm_cmpeq_epi16(s, d), _mm_cmpeq_epi16(a, z));
    return _mm_add_epi32(cnt, _mm_cmpeq_epi32(_mm_packs_epi16(t, _mm_and_si128(t, u)), _mm_set1_epi32(-1)));
}

/* the pixels counted in cnt (count_acc): lanes 2 + 3 - lanes 0 + 1, each lane minus a count */
static ALWAYS_INLINE uint64_t count_total(__m128i cnt)
{
    const int64_t l0 = (int32_t)_mm_cvtsi128_si32(cnt), l1 = (int32_t)_mm_cvtsi128_si32(_mm_srli_si128(cnt, 4));
    const int64_t l2 = (int32_t)_mm_cvtsi128_si32(_mm_srli_si128(cnt, 8));
    const int64_t l3 = (int32_t)_mm_cvtsi128_si32(_mm_srli_si128(cnt, 12));
    return (uint64_t)(l2 + l3 - l0 - l1);
}

/* The span's pixel pairs and its last odd pixel from the accumulators acc0 at its first pixel,
 * counters added to cnt (count_acc). R22b: the accumulators are R6c's 10.22 lanes times 4
 * (mod 2^32), stepped by 4 st: the lane L' = 4 (L mod 2^30) + r, r < 4 fixed, so L' >> 24 is
 * (L >> 22) & 255, the fragment value of R6d, with one shift and no mask. The two bits r are
 * 0 (a 10.22 start shifted left, cvr__span_sse2) or bits 8-9 of the 32.32 start (the lean walks,
 * which shift the 32.32 value right by 8 instead of 10): either gives the same values. */
static ALWAYS_INLINE __m128i span_pairs(uint8_t *p, int len, __m128i acc0, const __m128i st, const __m128i st2,
                                        const int kernel, __m128i cnt)
{
    const __m128i z = _mm_setzero_si128();
    __m128i acc1 = _mm_add_epi32(acc0, st);
    for (; len >= 2; len -= 2, p += 8) {
        __m128i s = _mm_packs_epi32(_mm_srli_epi32(acc0, 24), _mm_srli_epi32(acc1, 24));
        acc0 = _mm_add_epi32(acc0, st2);
        acc1 = _mm_add_epi32(acc1, st2);
        __m128i d = _mm_unpacklo_epi8(_mm_loadl_epi64((const __m128i *)(const void *)p), z);
        __m128i n = cvr__sse2_blend(s, d, kernel & K_BLEND);
        _mm_storel_epi64((__m128i *)(void *)p, _mm_packus_epi16(n, n));
        if (!(kernel & K_QUIET)) cnt = count_acc(cnt, s, d, n, kernel);
    }
    if (len) { /* the last pixel; pixel 1 of the pair is s = d = 0, never counted */
        __m128i s = _mm_packs_epi32(_mm_srli_epi32(acc0, 24), z);
        uint32_t u;
        memcpy(&u, p, 4);
        __m128i d = _mm_unpacklo_epi8(_mm_cvtsi32_si128((int)u), z);
        __m128i n = cvr__sse2_blend(s, d, kernel & K_BLEND);
        u = (uint32_t)_mm_cvtsi128_si32(_mm_packus_epi16(n, n));
        memcpy(p, &u, 4);
        if (!(kernel & K_QUIET)) cnt = count_acc(cnt, s, d, n, kernel);
    }
    return cnt;
}

static ALWAYS_INLINE void cvr__span_sse2(uint8_t *p, int len, uint64_t rb, uint64_t ga, const uint32_t step4[4],
                                         const int kernel, uint64_t *lost, uint64_t *sat)
{
    /* [R, B, 0, 0] and [G, A, 0, 0] interleaved: [R, G, B, A], times 4 (R22b) */
    __m128i acc0 =
        _mm_slli_epi32(_mm_unpacklo_epi32(_mm_cvtsi64_si128((long long)rb), _mm_cvtsi64_si128((long long)ga)), 2);
    /* the true per-channel steps: the packed words' upper halves carry a borrow from the lower
     * lane when its step is negative, which the 64-bit addition gives back as a carry */
    const __m128i st = _mm_slli_epi32(_mm_loadu_si128((const __m128i *)(const void *)step4), 2);
    uint64_t c = count_total(span_pairs(p, len, acc0, st, _mm_add_epi32(st, st), kernel, _mm_setzero_si128()));
    if (kernel == CVR__K_ONE_ONE) *sat += c;
    else *lost += c;
}
#endif

/* The covered span [x, x + len) of row j of a triangle (len > 0). */
static ALWAYS_INLINE void tri_span(cvr__job *job, const tri_setup *S, const float *fcol, const int kernel, int j,
                                   int x, int len, const uint64_t *rowv, uint64_t *frags, uint64_t *lost,
                                   uint64_t *sat)
{
    cvr_fb *fb = job->fb;
    const int fast = kernel != CVR__K_GENERAL; /* R18: a fast kernel implies an 8-bit buffer alone */
    int64_t es[3] = {0, 0, 0};
    if ((!fast && fb->f32) || !S->conditioned) { /* the edge functions at (x, j), exact integers */
        int64_t di = x - S->bx0, dj = j - S->by0;
        for (int k = 0; k < 3; k++) es[k] = S->e0[k] + dj * S->ey[k] + di * S->ex[k];
    }
    uint64_t rb = 0, ga = 0;
    if (fast || fb->u8) span_start(S, x, j, es, rowv, &rb, &ga);
    const uint64_t srb = S->step_rb, sga = S->step_ga;
    size_t pix = (size_t)j * (size_t)fb->w + (size_t)x;
    if (kernel == CVR__K_GENERAL) { /* frag_general counts its fragments */
        int dith = job->st.dither;
        for (int k = 0; k < len; k++) {
            uint64_t r = rb, g = ga;
            if (dith) {
                uint64_t adj = (uint64_t)dither_adj22(x + k, j);
                adj += adj << 32;
                r += adj;
                g += adj;
            }
            uint64_t s4 = acc_lanes(r, g);
            uint8_t s8[4] = {(uint8_t)s4, (uint8_t)(s4 >> 16), (uint8_t)(s4 >> 32), (uint8_t)(s4 >> 48)};
            float sf[4] = {0, 0, 0, 0};
            if (fb->f32) {
                int64_t ee[3] = {es[0] + k * S->ex[0], es[1] + k * S->ex[1], es[2] + k * S->ex[2]};
                frag_float(S, fcol, ee, sf);
            }
            frag_general(job, pix + (size_t)k, s8, sf);
            rb += srb;
            ga += sga;
        }
        return;
    }
    uint8_t *p = fb->u8 + 4 * pix;
    uint64_t ls = 0, ss = 0;
    *frags += (uint64_t)len;
#if defined(__SSE2__) && defined(__x86_64__)
    if (!(job->debug & CVR__DBG_SCALAR_KERNEL)) {
        cvr__span_sse2(p, len, rb, ga, S->step4, kernel, lost, sat);
        return;
    }
#endif
    for (int k = 0; k < len; k++) {
        uint64_t s4 = acc_lanes(rb, ga);
        uint64_t d4 = cvr__spread(p);
        uint64_t n4;
        if (kernel == CVR__K_ONE_ONE) {
            int st;
            n4 = cvr__blend_one_one(s4, d4, &st);
            ss += (uint64_t)st;
            /* R16 for (ONE, ONE): both product rules are exact for factor one: never lost. */
        } else {
            n4 = cvr__blend_sa_msa(s4, d4, kernel == CVR__K_SA_MSA_TRUNC ? CVR_PRODUCT_TRUNC : CVR_PRODUCT_ROUND);
            /* R16 for (SA, MSA): the exact result differs from d iff a != 0 and s != d in
             * some channel. */
            ls += (uint64_t)((n4 == d4) & ((s4 >> 48) != 0) & (s4 != d4));
        }
        cvr__unspread(p, n4);
        p += 4;
        rb += srb;
        ga += sga;
    }
    *lost += ls;
    *sat += ss;
}

/* R4: the run of rows from jb to at most last that lies in jb's band (all of them when one
 * thread owns every row): its last row in *bend, and 1 when this thread owns it. R4c: for a
 * row-range job, the run up to the range's start, the range, or the rest past its end. */
static ALWAYS_INLINE int band_run(const cvr__job *job, int jb, int last, int *bend)
{
    if (job->ranged) {
        const int e = jb < job->rj0 ? job->rj0 - 1 : (jb <= job->rj1 ? job->rj1 : last);
        *bend = e > last ? last : e;
        return jb >= job->rj0 && jb <= job->rj1;
    }
    const int band = jb >> CVR__BAND_SHIFT;
    const int e = job->nthreads == 1 ? last : ((band + 1) << CVR__BAND_SHIFT) - 1;
    *bend = e > last ? last : e;
    return cvr__owns_band(job, band);
}

/* Reference traversal (R7b, CVR__DBG_REF_SPAN): the rows of the bounding box that this thread
 * owns (R4), band by band, each pixel tested against the edge functions. */
static ALWAYS_INLINE void tri_rows_ref(cvr__job *job, const tri_setup *S, const float *fcol, const int kernel)
{
    uint64_t frags = 0, lost = 0, sat = 0;
    for (int jb = S->by0, bend = 0; jb <= S->by1; jb = bend + 1) {
        if (band_run(job, jb, S->by1, &bend)) {
            int64_t dj = jb - S->by0;
            int64_t e[3] = {S->e0[0] + dj * S->ey[0], S->e0[1] + dj * S->ey[1], S->e0[2] + dj * S->ey[2]};
            uint64_t rv[4], gy[4]; /* R6 row values, as in tri_rows */
            for (int c = 0; c < 4; c++) {
                gy[c] = (uint64_t)S->gyf[c];
                rv[c] = (uint64_t)S->a0b[c] + (uint64_t)dj * gy[c];
            }
            for (int j = jb; j <= bend; j++) {
                int x = 0;
                int len = row_span(S, e, &x);
                if (len > 0) tri_span(job, S, fcol, kernel, j, x, len, rv, &frags, &lost, &sat);
                for (int c = 0; c < 4; c++) rv[c] += gy[c];
                e[0] += S->ey[0];
                e[1] += S->ey[1];
                e[2] += S->ey[2];
            }
        }
    }
    job->fragments += frags;
    job->lost += lost;
    job->saturated += sat;
}

#if defined(__SSE2__) && defined(__x86_64__)
/* R7d: boxes up to 4 NV pixels wide (NV = 1, 2, 4) whose biased edge functions stay below 2^31
 * in magnitude over the box (mask_fits) test their pixels four at a time in 32-bit lanes: the
 * same exact integers and the same test as R7b (covered iff every biased E >= 0), so the same
 * pixels; a row's covered pixels are one run (convexity), found from the mask. Lanes beyond
 * the box are computed modulo 2^32 (SIMD adds wrap) and masked off. Rows of other owners are
 * skipped band by band (R4). w, h: the box's width and height in pixels. */
static ALWAYS_INLINE int64_t abs64(int64_t v) { return v < 0 ? -v : v; }

/* |e0| < 2^61, |ex| w < 2^42, |ey| (h + 1) < 2^52: no overflow */
static ALWAYS_INLINE int edge_fits(int64_t w, int64_t h, int64_t e0, int64_t ex, int64_t ey)
{
    return abs64(e0) + abs64(ex) * w + abs64(ey) * (h + 1) < ((int64_t)1 << 31);
}

static ALWAYS_INLINE int mask_fits(int64_t w, int64_t h, const int64_t e0[3], const int64_t ex[3], const int64_t ey[3])
{
    if (w > 16) return 0;
    return edge_fits(w, h, e0[0], ex[0], ey[0]) & edge_fits(w, h, e0[1], ex[1], ey[1]) &
           edge_fits(w, h, e0[2], ex[2], ey[2]);
}

static ALWAYS_INLINE int mask_ok(const tri_setup *S)
{
    return mask_fits(S->bx1 - S->bx0 + 1, S->by1 - S->by0 + 1, S->e0, S->ex, S->ey);
}

/* R7d helpers: the per-triangle vectors (ey; [0, ex, 2ex, 3ex]; 4 ex; v 4 ex), the edge functions of
 * the first four NV columns of row by0 + dj, and one row's coverage bits (bit i: column bx0 + i
 * covered), stepping the edge functions to the next row. */
typedef struct mask_edges {
    __m128i ey[3], ramp[3], ex4[3], exv[3][4];
} mask_edges;

static ALWAYS_INLINE void mask_edge(mask_edges *M, int k, int64_t ex, int64_t ey)
{
    const __m128i x1 = _mm_set1_epi32((int)ex); /* |ex| < 2^31 (mask_fits) */
    M->ey[k] = _mm_set1_epi32((int)ey);
    M->ramp[k] = _mm_add_epi32(_mm_add_epi32(_mm_slli_si128(x1, 4), _mm_slli_si128(x1, 8)), _mm_slli_si128(x1, 12));
    M->ex4[k] = _mm_slli_epi32(x1, 2);
    M->exv[k][1] = M->ex4[k];
    M->exv[k][2] = _mm_add_epi32(M->ex4[k], M->ex4[k]);
    M->exv[k][3] = _mm_add_epi32(M->exv[k][2], M->ex4[k]);
}

static ALWAYS_INLINE void mask_setup(mask_edges *M, const int64_t ex[3], const int64_t ey[3])
{
    mask_edge(M, 0, ex[0], ey[0]);
    mask_edge(M, 1, ex[1], ey[1]);
    mask_edge(M, 2, ex[2], ey[2]);
}

static ALWAYS_INLINE void mask_edge_row(__m128i e[4], int64_t e0, int64_t ey, __m128i ramp, __m128i ex4, int64_t dj,
                                        const int NV)
{
    e[0] = _mm_add_epi32(_mm_set1_epi32((int)(e0 + dj * ey)), ramp);
    for (int v = 1; v < NV; v++) e[v] = _mm_add_epi32(e[v - 1], ex4);
}

static ALWAYS_INLINE void mask_row_start(const int64_t e0[3], const int64_t ey[3], const mask_edges *M, int64_t dj,
                                         const int NV, __m128i e[3][4])
{
    mask_edge_row(e[0], e0[0], ey[0], M->ramp[0], M->ex4[0], dj, NV);
    mask_edge_row(e[1], e0[1], ey[1], M->ramp[1], M->ex4[1], dj, NV);
    mask_edge_row(e[2], e0[2], ey[2], M->ramp[2], M->ex4[2], dj, NV);
}

static ALWAYS_INLINE unsigned mask_row(const mask_edges *M, const int NV, __m128i e[3][4])
{
    unsigned m = 0;
    for (int v = 0; v < NV; v++) {
        __m128i o = _mm_or_si128(_mm_or_si128(e[0][v], e[1][v]), e[2][v]);
        m |= (unsigned)_mm_movemask_ps(_mm_castsi128_ps(o)) << (4 * v);
        for (int k = 0; k < 3; k++) e[k][v] = _mm_add_epi32(e[k][v], M->ey[k]);
    }
    return ~m;
}

/* mask_row with only the first four columns' edge functions e[k][0] kept and stepped: group v of
 * a row is e[k][0] + v 4 ex (mod 2^32), the integers that mask_row steps (fewer live vectors) */
static ALWAYS_INLINE unsigned mask_row1(const mask_edges *M, const int NV, __m128i e[3][4])
{
    unsigned m = (unsigned)_mm_movemask_ps(_mm_castsi128_ps(_mm_or_si128(_mm_or_si128(e[0][0], e[1][0]), e[2][0])));
    for (int v = 1; v < NV; v++) {
        const __m128i o0 = _mm_add_epi32(e[0][0], M->exv[0][v]), o1 = _mm_add_epi32(e[1][0], M->exv[1][v]);
        const __m128i o = _mm_or_si128(_mm_or_si128(o0, o1), _mm_add_epi32(e[2][0], M->exv[2][v]));
        m |= (unsigned)_mm_movemask_ps(_mm_castsi128_ps(o)) << (4 * v);
    }
    for (int k = 0; k < 3; k++) e[k][0] = _mm_add_epi32(e[k][0], M->ey[k]);
    return ~m;
}

static ALWAYS_INLINE void tri_rows_mask(cvr__job *job, const tri_setup *S, const float *fcol, const int kernel,
                                        const int NV)
{
    uint64_t frags = 0, lost = 0, sat = 0;
    const int w = S->bx1 - S->bx0 + 1;
    const unsigned wmask = (1u << w) - 1u; /* w <= 16 */
    mask_edges M;
    mask_setup(&M, S->ex, S->ey);
    for (int jb = S->by0, bend = 0; jb <= S->by1; jb = bend + 1) {
        if (band_run(job, jb, S->by1, &bend)) {
            const int64_t dj = jb - S->by0;
            __m128i e[3][4];
            mask_row_start(S->e0, S->ey, &M, dj, NV, e);
            uint64_t rv[4], gy[4]; /* R6 row values, as in tri_rows */
            for (int c = 0; c < 4; c++) {
                gy[c] = (uint64_t)S->gyf[c];
                rv[c] = (uint64_t)S->a0b[c] + (uint64_t)dj * gy[c];
            }
            for (int j = jb; j <= bend; j++) {
                const unsigned cov = mask_row(&M, NV, e) & wmask;
                if (cov) {
                    const int first = ctz64(cov);
                    tri_span(job, S, fcol, kernel, j, S->bx0 + first, ctz64(~(uint64_t)(cov >> first)), rv, &frags,
                             &lost, &sat);
                }
                for (int c = 0; c < 4; c++) rv[c] += gy[c];
            }
        }
    }
    job->fragments += frags;
    job->lost += lost;
    job->saturated += sat;
}

/* R6 in 64-bit lanes: the planes' values at the box's first pixel a01 = [R, G], a23 = [B, A]
 * (A0 + 256 in 32.32, mod 2^64), Gx = hi 2^32 + lo and Gy per channel pair, and the span steps
 * of R22b (the 10.22 steps times 4, per channel, and twice that). */
typedef struct lean_planes {
    __m128i a01, a23, gx01, gx01h, gx23, gx23h, gy01, gy23, st, st2;
} lean_planes;

static ALWAYS_INLINE lean_planes lean_setup(__m128i a01, __m128i a23, const int64_t gxf[4], const int64_t gyf[4],
                                            __m128i step4)
{
    lean_planes L;
    L.a01 = a01;
    L.a23 = a23;
    L.gx01 = _mm_loadu_si128((const __m128i *)(const void *)gxf);
    L.gx23 = _mm_loadu_si128((const __m128i *)(const void *)(gxf + 2));
    L.gx01h = _mm_srli_epi64(L.gx01, 32);
    L.gx23h = _mm_srli_epi64(L.gx23, 32);
    L.gy01 = _mm_loadu_si128((const __m128i *)(const void *)gyf);
    L.gy23 = _mm_loadu_si128((const __m128i *)(const void *)(gyf + 2));
    L.st = _mm_slli_epi32(step4, 2);
    L.st2 = _mm_add_epi32(L.st, L.st);
    return L;
}

/* g d + r per 64-bit lane, mod 2^64, for 0 <= d < 2^32 (d in the low halves of both lanes; gh
 * = g >> 32): lo(g) d + (hi(g) d mod 2^32) 2^32, the same integer as the scalar product */
static ALWAYS_INLINE __m128i madd_small(__m128i r, __m128i g, __m128i gh, __m128i d)
{
    return _mm_add_epi64(_mm_add_epi64(r, _mm_mul_epu32(g, d)), _mm_slli_epi64(_mm_mul_epu32(gh, d), 32));
}

/* the row values A0 + 256 + dj Gy of channels 2h, 2h + 1 (0 <= dj < 2^14) */
static ALWAYS_INLINE __m128i lean_row(const lean_planes *L, int64_t dj, int h)
{
    const __m128i d = _mm_shuffle_epi32(_mm_cvtsi32_si128((int)dj), 0);
    return h ? madd_small(L->a23, L->gy23, _mm_srli_epi64(L->gy23, 32), d)
             : madd_small(L->a01, L->gy01, _mm_srli_epi64(L->gy01, 32), d);
}

/* the accumulators of R22b at column di of a row (row values rv01 = [R, G], rv23 = [B, A]):
 * the 32.32 value + di Gx shifted right by 8, per channel, as [R, G, B, A] */
static ALWAYS_INLINE __m128i lean_start(const lean_planes *L, __m128i rv01, __m128i rv23, int di)
{
    const __m128i d = _mm_shuffle_epi32(_mm_cvtsi32_si128(di), 0);
    __m128i t01 = madd_small(rv01, L->gx01, L->gx01h, d), t23 = madd_small(rv23, L->gx23, L->gx23h, d);
    t01 = _mm_shuffle_epi32(_mm_srli_epi64(t01, 8), 0x08); /* [l0, l1, ., .] */
    t23 = _mm_shuffle_epi32(_mm_srli_epi64(t23, 8), 0x08); /* [l2, l3, ., .] */
    return _mm_unpacklo_epi64(t01, t23);
}

/* lean_start with the products di Gx from a table (gi: channels 0-1, 2-3; the same integers) */
static ALWAYS_INLINE __m128i lean_start_tab(__m128i rv01, __m128i rv23, const __m128i gi[2])
{
    const __m128i t01 = _mm_shuffle_epi32(_mm_srli_epi64(_mm_add_epi64(rv01, gi[0]), 8), 0x08);
    const __m128i t23 = _mm_shuffle_epi32(_mm_srli_epi64(_mm_add_epi64(rv23, gi[1]), 8), 0x08);
    return _mm_unpacklo_epi64(t01, t23);
}

/* R7d with a fast kernel (R18) and conditioned planes: the same rows, spans, start values
 * (R6: A0 + 256 + i Gx + dj Gy in 32.32, exact mod 2^64, shifted to 10.22, R22b) and kernels,
 * with the row values and counters kept in vector registers across the rows. The box and the
 * planes are read from op, the biased edge functions (R7, R8) are given. */
static ALWAYS_INLINE void tri_rows_fast(cvr__job *job, const cvr__op *op, const int64_t e0[3], const int64_t ex[3],
                                        const int64_t ey[3], const lean_planes *Lp, const int kernel, const int NV)
{
    cvr_fb *fb = job->fb;
    const int bx0 = op->bx0, by0 = op->by0, by1 = op->by1;
    const int w = op->bx1 - bx0 + 1;
    const unsigned wmask = (1u << w) - 1u; /* w <= 16 */
    mask_edges M;
    mask_setup(&M, ex, ey);
    const lean_planes *const L = Lp;
    const size_t pitch = 4 * (size_t)fb->w;
    uint64_t frags = 0;
    __m128i cnt = _mm_setzero_si128();
    __m128i gxi[16][2]; /* i Gx of channels 0-1 and 2-3 (mod 2^64) for the box's columns */
    gxi[0][0] = gxi[0][1] = cnt;
    for (int i = 1; i < w; i++) {
        gxi[i][0] = _mm_add_epi64(gxi[i - 1][0], L->gx01);
        gxi[i][1] = _mm_add_epi64(gxi[i - 1][1], L->gx23);
    }
    for (int jb = by0, bend = 0; jb <= by1; jb = bend + 1) {
        if (band_run(job, jb, by1, &bend)) {
            const int64_t dj = jb - by0;
            __m128i e[3][4];
            __m128i rv01 = L->a01, rv23 = L->a23;
            if (dj) {
                mask_row_start(e0, ey, &M, dj, NV, e);
                rv01 = lean_row(L, dj, 0);
                rv23 = lean_row(L, dj, 1);
            } else { /* the box's first row (always, on one thread) */
                mask_row_start(e0, ey, &M, 0, NV, e);
            }
            uint8_t *row = fb->u8 + (size_t)jb * pitch + 4 * (size_t)bx0;
            for (int j = jb; j <= bend; j++, row += pitch) {
                const unsigned cov = mask_row1(&M, NV, e) & wmask;
                if (cov) {
                    const unsigned first = (unsigned)ctz64(cov), len = (unsigned)ctz64(~(uint64_t)(cov >> first));
                    frags += len;
                    cnt = span_pairs(row + 4 * (size_t)first, (int)len, lean_start_tab(rv01, rv23, gxi[first]), L->st,
                                     L->st2, kernel, cnt);
                }
                rv01 = _mm_add_epi64(rv01, L->gy01);
                rv23 = _mm_add_epi64(rv23, L->gy23);
            }
        }
    }
    job->fragments += frags;
    if (kernel == CVR__K_ONE_ONE) job->saturated += count_total(cnt);
    else if (!(kernel & K_QUIET)) job->lost += count_total(cnt);
}
#endif


/* The rows jlo..jhi that this thread owns (R4), spans from the span walker (R7c). One thread
 * walks them in one run; with several, the walker restarts (exact divisions) at each owned band.
 * cfg names the slots in use: SLOTS_LLH (two lower bounds, one upper), SLOTS_LHH, SLOTS_LH. */
enum { SLOTS_LLH = 0, SLOTS_LHH = 1, SLOTS_LH = 2 };
static ALWAYS_INLINE void tri_rows(cvr__job *job, const tri_setup *S, const float *fcol, const int kernel,
                                   const int cfg, const int lean)
{
    uint64_t frags = 0, lost = 0, sat = 0;
#if defined(__SSE2__) && defined(__x86_64__)
    /* lean: a fast kernel with conditioned planes, row values and counters in vector registers
     * (as tri_rows_fast) */
    const lean_planes L = lean_setup(_mm_loadu_si128((const __m128i *)(const void *)S->a0b),
                                     _mm_loadu_si128((const __m128i *)(const void *)(S->a0b + 2)), S->gxf, S->gyf,
                                     _mm_loadu_si128((const __m128i *)(const void *)S->step4));
    const size_t pitch = 4 * (size_t)job->fb->w;
    __m128i cnt = _mm_setzero_si128();
#else
    (void)lean;
#endif
    const int64_t wmax = S->bx1 - S->bx0;
    const int use1 = cfg == SLOTS_LLH, use3 = cfg == SLOTS_LHH;
    for (int jb = S->jlo, bend = 0; jb <= S->jhi; jb = bend + 1) {
        if (band_run(job, jb, S->jhi, &bend)) {
            int64_t dj = jb - S->by0;
            int64_t q0, q1 = 0, q2, q3 = 0, r0, r1 = 0, r2, r3 = 0;
            q0 = floor_divr(S->t0[0] + dj * S->tstep[0], S->d[0], &r0);
            q2 = floor_divr(S->t0[2] + dj * S->tstep[2], S->d[2], &r2);
            if (use1) q1 = floor_divr(S->t0[1] + dj * S->tstep[1], S->d[1], &r1);
            if (use3) q3 = floor_divr(S->t0[3] + dj * S->tstep[3], S->d[3], &r3);
            /* R6: the planes' row values A0 + 256 + dj Gy, stepped by Gy (unsigned: wraps only
             * for an unconditioned plane, whose row values are not used) */
            uint64_t rv[4], gy[4];
            for (int c = 0; c < 4; c++) {
                gy[c] = (uint64_t)S->gyf[c];
                rv[c] = (uint64_t)S->a0b[c] + (uint64_t)dj * gy[c];
            }
#if defined(__SSE2__) && defined(__x86_64__)
            __m128i rv01 = lean_row(&L, dj, 0), rv23 = lean_row(&L, dj, 1);
            /* only a lean walk has an 8-bit buffer to point into (a float-only framebuffer has
             * u8 == NULL, and an offset from NULL is undefined even when unused) */
            uint8_t *row = lean ? job->fb->u8 + (size_t)jb * pitch + 4 * (size_t)S->bx0 : NULL;
#endif
#define SLOT_STEP(s)                                                                                                   \
    do {                                                                                                               \
        r##s += S->sr[s];                                                                                              \
        int64_t c_ = r##s >= S->d[s];                                                                                  \
        q##s += S->sq[s] + c_;                                                                                         \
        r##s -= S->d[s] & -c_;                                                                                         \
    } while (0)
            for (int j = jb; j <= bend; j++) {
                int64_t lo = use1 && q1 > q0 ? q1 : q0, hi = use3 && q3 < q2 ? q3 : q2;
                lo = lo > 0 ? lo : 0;
                hi = hi < wmax ? hi : wmax;
#if defined(__SSE2__) && defined(__x86_64__)
                if (lean) {
                    if (lo <= hi) {
                        frags += (uint64_t)(hi - lo + 1);
                        cnt = span_pairs(row + 4 * lo, (int)(hi - lo + 1), lean_start(&L, rv01, rv23, (int)lo), L.st,
                                         L.st2, kernel, cnt);
                    }
                    rv01 = _mm_add_epi64(rv01, L.gy01);
                    rv23 = _mm_add_epi64(rv23, L.gy23);
                    row += pitch;
                } else
#endif
                {
                    if (lo <= hi)
                        tri_span(job, S, fcol, kernel, j, S->bx0 + (int)lo, (int)(hi - lo + 1), rv, &frags, &lost,
                                 &sat);
                    for (int c = 0; c < 4; c++) rv[c] += gy[c];
                }
                SLOT_STEP(0);
                SLOT_STEP(2);
                if (use1) SLOT_STEP(1);
                if (use3) SLOT_STEP(3);
            }
#undef SLOT_STEP
        }
    }
#if defined(__SSE2__) && defined(__x86_64__)
    if (lean) {
        if (kernel == CVR__K_ONE_ONE) sat += count_total(cnt);
        else lost += count_total(cnt);
    }
#endif
    job->fragments += frags;
    job->lost += lost;
    job->saturated += sat;
}


/* R18: the specialised kernels are used only where they are bit-equal to the reference (8-bit
 * buffer only, no dithering): (SA, MSA) with either product rule, (ONE, ONE).
 * R23: and none while a trace is attached: every fragment then takes frag_general, which
 * records it (the same bytes and counters: R18's kernels are bit-equal to it). */
static ALWAYS_INLINE int tri_kernel(const cvr__job *job)
{
    if (job->fb->mode == CVR_FB_U8 && !job->st.dither && !(job->debug & CVR__DBG_REF_BLEND) && !job->trace) {
        if (job->st.sf == CVR_BF_SA && job->st.df == CVR_BF_MSA)
            return job->st.product == CVR_PRODUCT_TRUNC ? CVR__K_SA_MSA_TRUNC : CVR__K_SA_MSA_ROUND;
        if (job->st.sf == CVR_BF_ONE && job->st.df == CVR_BF_ONE) return CVR__K_ONE_ONE;
    }
    return CVR__K_GENERAL;
}

#if defined(__SSE2__) && defined(__x86_64__)
/* R6c: step22 of the four channels' Gx, as the low 32 bits that the span kernels use (step4),
 * in SSE2 lanes. step22 clamps Gx to +-2^50 and rounds; a clamped value gives +-2^40, 0 modulo
 * 2^32. So a lane is 0 where the high half h of Gx is >= 2^18 or < -2^18 (|Gx| >= 2^50, but for
 * -2^50 itself, whose rounded value is also -2^40), and otherwise the low half of (Gx + 512) >> 10:
 * bits 10..41 of Gx + 512, the same for a logical shift as for floor_shift. */
static ALWAYS_INLINE __m128i steps22(const int64_t gxf[4])
{
    const __m128i g01 = _mm_loadu_si128((const __m128i *)(const void *)gxf);
    const __m128i g23 = _mm_loadu_si128((const __m128i *)(const void *)(gxf + 2)), r = _mm_set1_epi64x(512);
    const __m128i q = _mm_unpacklo_epi64(_mm_shuffle_epi32(_mm_srli_epi64(_mm_add_epi64(g01, r), 10), 0x08),
                                         _mm_shuffle_epi32(_mm_srli_epi64(_mm_add_epi64(g23, r), 10), 0x08));
    const __m128i h = _mm_unpacklo_epi64(_mm_shuffle_epi32(g01, 0x0D), _mm_shuffle_epi32(g23, 0x0D));
    const __m128i big = _mm_or_si128(_mm_cmpgt_epi32(h, _mm_set1_epi32((1 << 18) - 1)),
                                     _mm_cmplt_epi32(h, _mm_set1_epi32(-(1 << 18))));
    return _mm_andnot_si128(big, q);
}
#endif

#if defined(__SSE2__) && defined(__x86_64__)
/* R7c's span walk with a fast kernel and conditioned planes (tri_rows with lean = 1: the same
 * rows, spans, start values and kernels), with the slots (d, sq, sr) and the running quotients and
 * remainders in locals: nothing is reloaded across the framebuffer stores. */
static ALWAYS_INLINE void wide_rows(cvr__job *job, const cvr__op *op, const lean_planes *L, const int64_t d[4],
                                    const int64_t t0[4], const int64_t tstep[4], const int64_t sq[4],
                                    const int64_t sr[4], const int jlo, const int jhi, const int kernel, const int cfg)
{
    const int use1 = cfg == SLOTS_LLH, use3 = cfg == SLOTS_LHH;
    const int64_t d0 = d[0], d1 = d[1], d2 = d[2], d3 = d[3];
    const int64_t sq0 = sq[0], sq1 = sq[1], sq2 = sq[2], sq3 = sq[3];
    const int64_t sr0 = sr[0], sr1 = sr[1], sr2 = sr[2], sr3 = sr[3];
    const int by0 = op->by0;
    const int64_t wmax = op->bx1 - op->bx0;
    const size_t pitch = 4 * (size_t)job->fb->w;
    uint8_t *const base = job->fb->u8 + 4 * (size_t)op->bx0;
    const __m128i gy01 = L->gy01, gy23 = L->gy23, st = L->st, st2 = L->st2;
    uint64_t frags = 0;
    __m128i cnt = _mm_setzero_si128();
    for (int jb = jlo, bend = 0; jb <= jhi; jb = bend + 1) {
        if (band_run(job, jb, jhi, &bend)) {
            const int64_t dj = jb - by0;
            int64_t q0, q1 = 0, q2, q3 = 0, r0, r1 = 0, r2, r3 = 0;
            q0 = floor_divr(t0[0] + dj * tstep[0], d0, &r0);
            q2 = floor_divr(t0[2] + dj * tstep[2], d2, &r2);
            if (use1) q1 = floor_divr(t0[1] + dj * tstep[1], d1, &r1);
            if (use3) q3 = floor_divr(t0[3] + dj * tstep[3], d3, &r3);
            __m128i rv01 = lean_row(L, dj, 0), rv23 = lean_row(L, dj, 1);
            uint8_t *row = base + (size_t)jb * pitch;
#define WIDE_STEP(s)                                                                                                   \
    do {                                                                                                               \
        r##s += sr##s;                                                                                                 \
        const int64_t c_ = r##s >= d##s;                                                                               \
        q##s += sq##s + c_;                                                                                            \
        r##s -= d##s & -c_;                                                                                            \
    } while (0)
            for (int j = jb; j <= bend; j++, row += pitch) {
                int64_t lo = use1 && q1 > q0 ? q1 : q0, hi = use3 && q3 < q2 ? q3 : q2;
                lo = lo > 0 ? lo : 0;
                hi = hi < wmax ? hi : wmax;
                if (lo <= hi) {
                    frags += (uint64_t)(hi - lo + 1);
                    cnt = span_pairs(row + 4 * lo, (int)(hi - lo + 1), lean_start(L, rv01, rv23, (int)lo), st, st2,
                                     kernel, cnt);
                }
                rv01 = _mm_add_epi64(rv01, gy01);
                rv23 = _mm_add_epi64(rv23, gy23);
                WIDE_STEP(0);
                WIDE_STEP(2);
                if (use1) WIDE_STEP(1);
                if (use3) WIDE_STEP(3);
            }
#undef WIDE_STEP
        }
    }
    job->fragments += frags;
    if (kernel == CVR__K_ONE_ONE) job->saturated += count_total(cnt);
    else if (!(kernel & K_QUIET)) job->lost += count_total(cnt);
}

/* 1 when every used slot's quotients floor(T_s(dj) / d_s), 0 <= dj <= h, and its step sq_s fit
 * int32 with room and d_s <= 2^30 (so r + sr < 2^31): |T_s| <= |t0_s| + h |tstep_s| <= (2^31 - 2) d_s
 * bounds |q| by 2^31 - 1. A slot is unused iff d_s = 1 (a used one has d = |ex| >= 256). */
static ALWAYS_INLINE int slots_fit32(const int64_t d[4], const int64_t t0[4], const int64_t tstep[4], int64_t h)
{
    int ok = 1;
    for (int s = 0; s < 4; s++) {
        if (d[s] == 1) continue;
        const int64_t a = abs64(t0[s]), b = abs64(tstep[s]);
        ok &= d[s] <= ((int64_t)1 << 30) && a < ((int64_t)1 << 61) && b < ((int64_t)1 << 40) &&
              a + h * b <= (((int64_t)1 << 31) - 2) * d[s];
    }
    return ok;
}

/* wide_rows with the four slots' quotients and remainders in 32-bit lanes [q0, q1, q2, q3]
 * (slots_fit32: the same integers, no wrap where they are used); an unused lower slot holds
 * INT32_MIN, an unused upper one INT32_MAX (d = 1, steps 0: constant), so that the span is
 * [max(q0, q1, 0), min(q2, q3, wmax)] as in tri_rows. One step per row for all slots: r += sr;
 * carry where r > d - 1; q += sq + carry; r -= d at a carry. */
static ALWAYS_INLINE void wide_rows32(cvr__job *job, const cvr__op *op, const lean_planes *L, const int64_t d[4],
                                      const int64_t t0[4], const int64_t tstep[4], const int64_t sq[4],
                                      const int64_t sr[4], const int jlo, const int jhi, const int kernel)
{
    const __m128i d4 = _mm_set_epi32((int)d[3], (int)d[2], (int)d[1], (int)d[0]);
    const __m128i dm1 = _mm_sub_epi32(d4, _mm_set1_epi32(1));
    const __m128i sq4 = _mm_set_epi32((int)sq[3], (int)sq[2], (int)sq[1], (int)sq[0]);
    const __m128i sr4 = _mm_set_epi32((int)sr[3], (int)sr[2], (int)sr[1], (int)sr[0]);
    const int by0 = op->by0, wmax = op->bx1 - op->bx0;
    const size_t pitch = 4 * (size_t)job->fb->w;
    uint8_t *const base = job->fb->u8 + 4 * (size_t)op->bx0;
    const __m128i gy01 = L->gy01, gy23 = L->gy23, st = L->st, st2 = L->st2;
    uint64_t frags = 0;
    __m128i cnt = _mm_setzero_si128();
    for (int jb = jlo, bend = 0; jb <= jhi; jb = bend + 1) {
        if (band_run(job, jb, jhi, &bend)) {
            const int64_t dj = jb - by0;
            int32_t q[4], r[4];
            for (int s = 0; s < 4; s++) {
                if (d[s] == 1) {
                    q[s] = s < 2 ? INT32_MIN : INT32_MAX;
                    r[s] = 0;
                } else {
                    int64_t rr;
                    q[s] = (int32_t)floor_divr(t0[s] + dj * tstep[s], d[s], &rr);
                    r[s] = (int32_t)rr;
                }
            }
            __m128i q4 = _mm_set_epi32(q[3], q[2], q[1], q[0]), r4 = _mm_set_epi32(r[3], r[2], r[1], r[0]);
            __m128i rv01 = lean_row(L, dj, 0), rv23 = lean_row(L, dj, 1);
            uint8_t *row = base + (size_t)jb * pitch;
            for (int j = jb; j <= bend; j++, row += pitch) {
                /* lane 0: max(q0, q1), lane 2: min(q2, q3) */
                const __m128i b = _mm_shuffle_epi32(q4, 0xB1);
                const __m128i t = _mm_and_si128(_mm_xor_si128(q4, b), _mm_cmpgt_epi32(q4, b));
                int lo = _mm_cvtsi128_si32(_mm_xor_si128(b, t));
                int hi = _mm_cvtsi128_si32(_mm_shuffle_epi32(_mm_xor_si128(q4, t), 0x02));
                lo = lo > 0 ? lo : 0;
                hi = hi < wmax ? hi : wmax;
                if (lo <= hi) {
                    frags += (uint64_t)(hi - lo + 1);
                    cnt = span_pairs(row + 4 * (size_t)lo, hi - lo + 1, lean_start(L, rv01, rv23, lo), st, st2, kernel,
                                     cnt);
                }
                rv01 = _mm_add_epi64(rv01, gy01);
                rv23 = _mm_add_epi64(rv23, gy23);
                r4 = _mm_add_epi32(r4, sr4);
                const __m128i c = _mm_cmpgt_epi32(r4, dm1);
                q4 = _mm_sub_epi32(_mm_add_epi32(q4, sq4), c);
                r4 = _mm_sub_epi32(r4, _mm_and_si128(c, d4));
            }
        }
    }
    job->fragments += frags;
    if (kernel == CVR__K_ONE_ONE) job->saturated += count_total(cnt);
    else if (!(kernel & K_QUIET)) job->lost += count_total(cnt);
}

/* The span walk (R7c) of a triangle with a fast kernel and conditioned planes whose box is wider
 * than 16 pixels or whose edge functions do not fit 32-bit lanes (and at least 5 pixels wide, as
 * in draw_general), set up in locals from the biased edge functions e0, ex, ey (R7, R8): the
 * slots of span_slots, the planes as in draw_fast (R6, R6c). */
static void draw_wide(cvr__job *job, const cvr__op *op, const int kernel, const int64_t e0[3], const int64_t ex[3],
                      const int64_t ey[3])
{
    int64_t d[4], t0[4], tstep[4], sq[4], sr[4];
    int jlo, jhi;
    span_slots(e0, ex, ey, op->by0, op->by1, d, t0, tstep, sq, sr, &jlo, &jhi);
    const __m128i k256 = _mm_set1_epi64x((int64_t)256 << 32); /* conditioned: no overflow (R6) */
    const lean_planes L =
        lean_setup(_mm_add_epi64(_mm_loadu_si128((const __m128i *)(const void *)op->a0f), k256),
                   _mm_add_epi64(_mm_loadu_si128((const __m128i *)(const void *)(op->a0f + 2)), k256), op->gxf,
                   op->gyf, steps22(op->gxf));
    if (slots_fit32(d, t0, tstep, (int64_t)op->by1 - op->by0 + 1)) {
        switch (kernel) {
        case CVR__K_SA_MSA_ROUND: wide_rows32(job, op, &L, d, t0, tstep, sq, sr, jlo, jhi, CVR__K_SA_MSA_ROUND); break;
        case CVR__K_SA_MSA_TRUNC: wide_rows32(job, op, &L, d, t0, tstep, sq, sr, jlo, jhi, CVR__K_SA_MSA_TRUNC); break;
        case CVR__K_ONE_ONE: wide_rows32(job, op, &L, d, t0, tstep, sq, sr, jlo, jhi, CVR__K_ONE_ONE); break;
        case CVR__K_SA_MSA_ROUND | K_QUIET:
            wide_rows32(job, op, &L, d, t0, tstep, sq, sr, jlo, jhi, CVR__K_SA_MSA_ROUND | K_QUIET);
            break;
        case CVR__K_SA_MSA_TRUNC | K_QUIET:
            wide_rows32(job, op, &L, d, t0, tstep, sq, sr, jlo, jhi, CVR__K_SA_MSA_TRUNC | K_QUIET);
            break;
        default: break;
        }
        return;
    }
    const int cfg = d[1] != 1 ? SLOTS_LLH : (d[3] != 1 ? SLOTS_LHH : SLOTS_LH);
#define WIDEROWS(k)                                                                                                    \
    case 3 * (k) + SLOTS_LLH: wide_rows(job, op, &L, d, t0, tstep, sq, sr, jlo, jhi, k, SLOTS_LLH); break;          \
    case 3 * (k) + SLOTS_LHH: wide_rows(job, op, &L, d, t0, tstep, sq, sr, jlo, jhi, k, SLOTS_LHH); break;          \
    case 3 * (k) + SLOTS_LH: wide_rows(job, op, &L, d, t0, tstep, sq, sr, jlo, jhi, k, SLOTS_LH); break;
    switch (3 * kernel + cfg) {
        WIDEROWS(CVR__K_SA_MSA_ROUND)
        WIDEROWS(CVR__K_SA_MSA_TRUNC)
        WIDEROWS(CVR__K_ONE_ONE)
        WIDEROWS(CVR__K_SA_MSA_ROUND | K_QUIET)
        WIDEROWS(CVR__K_SA_MSA_TRUNC | K_QUIET)
    default: break;
    }
#undef WIDEROWS
}

/* R7d's lean walk (tri_rows_fast) of a triangle with a fast kernel and conditioned planes, set up
 * in locals: the edge functions (R7, R8), the 32-bit lane test (mask_fits) and the planes' start
 * values and steps (R6, R6c: A0 + 256, Gx, Gy, the 10.22 steps of step22). Returns 0, drawing
 * nothing, when the box is wider than 16 pixels or its edge functions do not fit 32-bit lanes. */
static int draw_fast(cvr__job *job, const cvr__op *op, const int kernel0)
{
    /* R16c: lost counted only on request */
    const int kernel = kernel0 != CVR__K_ONE_ONE && !(job->debug & CVR__DBG_RAW_LOST) ? kernel0 | K_QUIET : kernel0;
    const int64_t w = op->bx1 - op->bx0 + 1, h = op->by1 - op->by0 + 1;
    int64_t e0[3], ex[3], ey[3], bias[3];
    tri_edges(op, e0, ex, ey, bias);
    /* R7e: mask_fits without its sums for a box at most 16 pixels wide whose vertices are less
     * than 2^14 sub-pixel units (64 px) apart in x and in y (every |ex_k|, |ey_k| < 2^22: they
     * are 256 times the vertices' differences). The box's pixel centres lie in the vertices'
     * bounding box (R7: setup_triangle), so for each edge |e0| <= 2 (2^14)^2 + 1 = 2^29 + 1,
     * |ex| w < 2^22 16 = 2^26 and |ey| (h + 1) < 2^22 (2^14 / 256 + 2) = 2^28 + 2^23, whose sum
     * is below 2^31: mask_fits would say 1. The same decision, so the same path and bytes. */
    const int64_t ext = abs64(ex[0]) | abs64(ex[1]) | abs64(ex[2]) | abs64(ey[0]) | abs64(ey[1]) | abs64(ey[2]);
    if (!(w <= 16 && ext < ((int64_t)1 << 22)) && !mask_fits(w, h, e0, ex, ey)) { /* 0 for w > 16 */
        if (w <= 4) return 0;           /* R7b's pixel tests (draw_general) */
        draw_wide(job, op, kernel, e0, ex, ey);
        return 1;
    }
    const __m128i k256 = _mm_set1_epi64x((int64_t)256 << 32); /* conditioned: no overflow (R6) */
    const __m128i st = steps22(op->gxf);
    const lean_planes L =
        lean_setup(_mm_add_epi64(_mm_loadu_si128((const __m128i *)(const void *)op->a0f), k256),
                   _mm_add_epi64(_mm_loadu_si128((const __m128i *)(const void *)(op->a0f + 2)), k256), op->gxf,
                   op->gyf, st);
    const int nv = w <= 4 ? 0 : (w <= 8 ? 1 : 2);
#define FASTROWS(k)                                                                                                    \
    case 3 * (k) + 0: tri_rows_fast(job, op, e0, ex, ey, &L, k, 1); break;                                            \
    case 3 * (k) + 1: tri_rows_fast(job, op, e0, ex, ey, &L, k, 2); break;                                            \
    case 3 * (k) + 2: tri_rows_fast(job, op, e0, ex, ey, &L, k, 4); break;
    switch (3 * kernel + nv) {
        FASTROWS(CVR__K_SA_MSA_ROUND)
        FASTROWS(CVR__K_SA_MSA_TRUNC)
        FASTROWS(CVR__K_ONE_ONE)
        FASTROWS(CVR__K_SA_MSA_ROUND | K_QUIET)
        FASTROWS(CVR__K_SA_MSA_TRUNC | K_QUIET)
    default: break;
    }
#undef FASTROWS
    return 1;
}
#endif

static void draw_general(cvr__job *job, const cvr__op *op, const float *fcol, const int kernel);

/* Traversal, all giving the same pixels: boxes up to 16 pixels wide whose edge functions fit
 * 32-bit lanes test four pixels at a time (R7d; with a fast kernel and conditioned planes the
 * lean row walk, draw_fast, otherwise tri_rows_mask); without SSE2, boxes up to 4 pixels wide
 * test their pixels (R7b: no divisions to set up); wider ones take the span walker (R7c; with a
 * fast kernel and conditioned planes draw_wide, set up in locals, whose rows step the four slots
 * in 32-bit lanes where slots_fit32 allows, else as tri_rows). */
static ALWAYS_INLINE void draw_tri(cvr__job *job, const cvr__op *op, const float *fcol)
{
    const int kernel = tri_kernel(job);
#if defined(__SSE2__) && defined(__x86_64__)
    if (!(job->debug & (CVR__DBG_REF_SPAN | CVR__DBG_SCALAR_KERNEL | CVR__DBG_SPAN_EVAL)) && kernel != CVR__K_GENERAL &&
        op->conditioned && draw_fast(job, op, kernel))
        return;
#endif
    draw_general(job, op, fcol, kernel);
}

void cvr__draw_triangle(cvr__job *job, const cvr__op *op, const float *fcol)
{
    if (!cvr__owns_any(job, op->by0, op->by1)) return;
    draw_tri(job, op, fcol);
}

/* P3: the colour planes (R6) of a set-up triangle computed in place (cvr__tri_planes_ref under
 * CVR__DBG_REF_SETUP, else cvr__tri_planes_job), then the triangle drawn (8-bit buffers). */
void cvr__draw_triangle_planes(cvr__job *job, cvr__op *op, const float *fcol)
{
    if (!cvr__owns_any(job, op->by0, op->by1)) return;
    if (job->debug & CVR__DBG_REF_SETUP) cvr__tri_planes_ref(op);
    else if (cvr__job_avx2(job)) tri_planes(op, 2);
    else tri_planes(op, 1);
    draw_tri(job, op, fcol);
}

/* Every traversal but the lean walk of draw_fast. */
static void draw_general(cvr__job *job, const cvr__op *op, const float *fcol, const int kernel)
{
    tri_setup S;
    cvr_fb *fb = job->fb;
    setup_edges(op, &S);
    setup(op, &S, fb->f32 != NULL || (job->debug & CVR__DBG_SPAN_EVAL));
    if (job->debug & CVR__DBG_SPAN_EVAL) S.conditioned = 0;
    S.exact = op->exact && fb->f32 && fcol; /* R21 */
    S.escale = (double)job->st.escale;
#if defined(__SSE2__) && defined(__x86_64__)
    if (!(job->debug & (CVR__DBG_REF_SPAN | CVR__DBG_SCALAR_KERNEL)) && mask_ok(&S)) {
        const int nv = S.bx1 - S.bx0 < 4 ? 1 : (S.bx1 - S.bx0 < 8 ? 2 : 4);
#define MASKROWS(k)                                                                                                    \
    case 3 * (k) + 0: tri_rows_mask(job, &S, fcol, k, 1); break;                                                      \
    case 3 * (k) + 1: tri_rows_mask(job, &S, fcol, k, 2); break;                                                      \
    case 3 * (k) + 2: tri_rows_mask(job, &S, fcol, k, 4); break;
        switch (3 * kernel + (nv == 1 ? 0 : (nv == 2 ? 1 : 2))) {
            MASKROWS(CVR__K_GENERAL)
            MASKROWS(CVR__K_SA_MSA_ROUND)
            MASKROWS(CVR__K_SA_MSA_TRUNC)
            MASKROWS(CVR__K_ONE_ONE)
        default: break;
        }
#undef MASKROWS
        return;
    }
#endif
    if ((job->debug & CVR__DBG_REF_SPAN) || S.bx1 - S.bx0 < 4) {
        switch (kernel) {
        case CVR__K_SA_MSA_ROUND: tri_rows_ref(job, &S, fcol, CVR__K_SA_MSA_ROUND); break;
        case CVR__K_SA_MSA_TRUNC: tri_rows_ref(job, &S, fcol, CVR__K_SA_MSA_TRUNC); break;
        case CVR__K_ONE_ONE: tri_rows_ref(job, &S, fcol, CVR__K_ONE_ONE); break;
        default: tri_rows_ref(job, &S, fcol, CVR__K_GENERAL); break;
        }
        return;
    }
    span_walker(&S);
    int cfg = S.d[1] != 1 ? SLOTS_LLH : (S.d[3] != 1 ? SLOTS_LHH : SLOTS_LH);
#define ROWS(k, lean)                                                                                                  \
    case 3 * (k) + SLOTS_LLH: tri_rows(job, &S, fcol, k, SLOTS_LLH, lean); break;                                    \
    case 3 * (k) + SLOTS_LHH: tri_rows(job, &S, fcol, k, SLOTS_LHH, lean); break;                                    \
    case 3 * (k) + SLOTS_LH: tri_rows(job, &S, fcol, k, SLOTS_LH, lean); break;
#if defined(__SSE2__) && defined(__x86_64__)
    const int lean = kernel != CVR__K_GENERAL && S.conditioned && !(job->debug & CVR__DBG_SCALAR_KERNEL);
#else
    const int lean = 0;
#endif
    if (lean) {
        switch (3 * kernel + cfg) {
            ROWS(CVR__K_SA_MSA_ROUND, 1)
            ROWS(CVR__K_SA_MSA_TRUNC, 1)
            ROWS(CVR__K_ONE_ONE, 1)
        default: break;
        }
    } else {
        switch (3 * kernel + cfg) {
            ROWS(CVR__K_GENERAL, 0)
            ROWS(CVR__K_SA_MSA_ROUND, 0)
            ROWS(CVR__K_SA_MSA_TRUNC, 0)
            ROWS(CVR__K_ONE_ONE, 0)
        default: break;
        }
    }
#undef ROWS
}

/* Colour of one line or point fragment and the general fragment path. */
static void frag_at(cvr__job *job, int i, int j, int64_t acc[4], const float *cf)
{
    cvr_fb *fb = job->fb;
    if (i < 0 || j < 0 || i >= fb->w || j >= fb->h || !cvr__owns_row(job, j)) return;
    uint8_t s8[4];
    int64_t adj = job->st.dither ? dither_adj(i, j) : 0;
    for (int c = 0; c < 4; c++) s8[c] = (uint8_t)(((uint64_t)(acc[c] + adj) >> 32) & 0xFFu);
    frag_general(job, (size_t)j * (size_t)fb->w + (size_t)i, s8, cf);
}

/* R19: a point covers the pixel (floor(X/256), floor(Y/256)) of its snapped position, with the
 * vertex colour (8-bit: R5, dithered when on; float: clamped). */
void cvr__draw_point(cvr__job *job, const cvr__op *op, const float *fcol)
{
    int64_t X = op->x[0], Y = op->y[0];
    int64_t i = X >= 0 ? X / 256 : -((-X + 255) / 256), j = Y >= 0 ? Y / 256 : -((-Y + 255) / 256);
    if (i < 0 || j < 0 || i >= job->fb->w || j >= job->fb->h) return;
    int64_t acc[4];
    for (int c = 0; c < 4; c++) acc[c] = ((int64_t)op->c[0][c] << 32) + FIX_HALF;
    frag_at(job, (int)i, (int)j, acc, fcol);
}

static int64_t floor_div(int64_t a, int64_t d) /* d > 0 */
{
    int64_t q = a / d;
    return (a % d != 0 && a < 0) ? q - 1 : q;
}

/* R20: lines, one pixel wide, by an exact integer DDA along the major axis (x-major when
 * |dx| >= |dy|). For x-major, endpoints ordered so x0 <= x1: every column i whose centre
 * cx = i + 1/2 satisfies x0 <= cx < x1 (half-open, independent of the direction the line was
 * given in) gets the pixel (i, floor(y(cx))), y(cx) the exact line through the snapped
 * endpoints; y-major likewise with the roles of x and y swapped. Consecutive segments of a
 * monotone polyline therefore share no pixel at the joint. A zero-length line draws nothing.
 * Colour: linear in the major-axis parameter t = (cx - x0)/(x1 - x0); 8-bit in 32.32 fixed
 * point from the 8-bit endpoint values (R6 rounding), float in double. */
void cvr__draw_line(cvr__job *job, const cvr__op *op, const float *fcol)
{
    int64_t X0 = op->x[0], Y0 = op->y[0], X1 = op->x[1], Y1 = op->y[1];
    int ymajor = llabs(Y1 - Y0) > llabs(X1 - X0);
    int k0 = 0, k1 = 1;
    if (ymajor) { /* swap axes: work in (u = y, v = x) */
        int64_t t = X0; X0 = Y0; Y0 = t;
        t = X1; X1 = Y1; Y1 = t;
    }
    if (X1 < X0) {
        int64_t t = X0; X0 = X1; X1 = t;
        t = Y0; Y0 = Y1; Y1 = t;
        k0 = 1;
        k1 = 0;
    }
    int64_t dx = X1 - X0, dy = Y1 - Y0;
    if (dx == 0) return;
    int umax = ymajor ? job->fb->h : job->fb->w;
    int64_t i0 = -floor_div(-(X0 - CVR__HALF), 256); /* ceil((X0 - 128)/256) */
    int64_t i1 = -floor_div(-(X1 - CVR__HALF), 256) - 1;
    if (i0 < 0) i0 = 0;
    if (i1 > umax - 1) i1 = umax - 1;
    if (i0 > i1) return;
    /* v(cu) * dx = Y0*dx + (cu - X0)*dy; v pixel = floor(that / (256 dx)), tracked as an exact
     * quotient and remainder. */
    int64_t D = 256 * dx;
    int64_t cu = i0 * 256 + CVR__HALF;
    int64_t num = Y0 * dx + (cu - X0) * dy;
    int64_t q = floor_div(num, D), rem = num - q * D;
    int64_t step = 256 * dy, sq = floor_div(step, D), sr = step - sq * D;
    int64_t acc[4], g[4];
    double t0 = (double)(cu - X0) / (double)dx, dt = 256.0 / (double)dx;
    for (int c = 0; c < 4; c++) {
        double va = op->c[k0][c], vb = op->c[k1][c];
        acc[c] = fix32(va + (vb - va) * t0) + FIX_HALF;
        g[c] = fix32((vb - va) * dt);
    }
    for (int64_t i = i0; i <= i1; i++) {
        float cf[4];
        if (fcol) {
            double t = (double)(i * 256 + CVR__HALF - X0) / (double)dx;
            for (int c = 0; c < 4; c++) {
                double a = fcol[4 * k0 + c], b = fcol[4 * k1 + c];
                double v = a + (b - a) * t;
                cf[c] = (float)(v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v));
            }
        }
        if (ymajor) frag_at(job, (int)q, (int)i, acc, fcol ? cf : NULL);
        else frag_at(job, (int)i, (int)q, acc, fcol ? cf : NULL);
        q += sq;
        rem += sr;
        if (rem >= D) {
            rem -= D;
            q++;
        }
        for (int c = 0; c < 4; c++) acc[c] += g[c];
    }
}
