/* segment_integral.c — exact emission–absorption along one ray segment through a cell, on
 * which the scalar is linear in distance and the transfer function piecewise linear: the segment
 * is cut at the function's breakpoints (G1) and each piece, on which colour and extinction are
 * linear in distance, has a closed form (Williams, Max & Stein 1998; Moreland 2004): erfcx when
 * the extinction grows, Dawson's function when it falls, a series in the extinction difference
 * when that is small (the closed form cancels there). Shared by the oracle (raycast.c: every tet
 * segment of a ray) and the projection methods' integral vertex rule (issue 15: the segment of a
 * polygon vertex's ray through its cell), so both integrate with the same code. Moved here from
 * src/oracle/ray_integrate.c, which keeps the public cvr_ray_piece_weights. Omits nonlinear
 * (trilinear) variation along the ray, which neither caller produces. */
#include "segment_internal.h"
#include <math.h>
#include <string.h>

#define SQRT_PI 1.77245385090551602729
#define INV_SQRT_PI 0.56418958354775628695

/* Exact product a*b = hi + lo (Dekker / Veltkamp, no FMA; valid for |a|,|b| < 2^996). */
static void two_prod(double a, double b, double *hi, double *lo)
{
    const double split = 134217729.0; /* 2^27 + 1 */
    double p = a * b;
    double ca = split * a, ah = ca - (ca - a), al = a - ah;
    double cb = split * b, bh = cb - (cb - b), bl = b - bh;
    *hi = p;
    *lo = ((ah * bh - p) + ah * bl + al * bh) + al * bl;
}

/* S1: erfcx(x) = e^{x^2} erfc(x) for x >= 0. Below 26 from libm's erfc with x^2 = hi + lo
 * exactly (e^{x^2} = e^{hi} (1 + lo), |lo| < 1e-13); from 26 on the asymptotic series
 * (1/(x sqrt(pi))) sum (-1)^n (2n-1)!! / (2x^2)^n, whose 8th term is below 2e-17. */
double cvr__erfcx(double x)
{
    if (x < 26.0) {
        double hi, lo;
        two_prod(x, x, &hi, &lo);
        return exp(hi) * erfc(x) * (1.0 + lo);
    }
    double z = 1.0 / (2.0 * x * x), term = 1.0, sum = 1.0;
    for (int n = 1; n <= 8; n++) {
        term *= -(double)(2 * n - 1) * z;
        sum += term;
    }
    return sum * INV_SQRT_PI / x;
}

/* Rybicki's exponentially convergent sum (Numerical Recipes §6.10) with h = 1/4: truncation
 * error e^{-(pi/2h)^2} ~ 7e-18; c[i] = exp(-((2i-1) h)^2) to 18 digits; 15 terms reach 1e-18. */
static const double ryb_c[15] = {
    9.39413062813475808e-01, 5.69782824730923010e-01, 2.09611387151097811e-01, 4.67706223839589805e-02,
    6.32971542748574697e-03, 5.19574682154838445e-04, 2.58681002226541202e-05, 7.81148940830449097e-07,
    1.43072419185676882e-08, 1.58939100945163677e-10, 1.07092323825080766e-12, 4.37661850287085020e-15,
    1.08485526404293778e-17, 1.63101392267018577e-20, 1.48729218165127053e-23,
};

/* S2: Dawson's F(x), x >= 0: Taylor series sum (-1)^n 2^n x^{2n+1}/(2n+1)!! below 0.2,
 * Rybicki's sum up to 50, the asymptotic series (1/2x) sum (2n-1)!!/(2x^2)^n above 50. */
double cvr__dawson(double x)
{
    if (x < 0.2) {
        double x2 = x * x, term = x, sum = x;
        for (int n = 1; n < 20; n++) {
            term *= -2.0 * x2 / (double)(2 * n + 1);
            sum += term;
            if (fabs(term) < 1e-18 * fabs(sum)) break;
        }
        return sum;
    }
    if (x > 50.0) {
        double z = 1.0 / (2.0 * x * x), term = 1.0, sum = 1.0;
        for (int n = 1; n <= 7; n++) {
            term *= (double)(2 * n - 1) * z;
            sum += term;
        }
        return sum / (2.0 * x);
    }
    const double h = 0.25;
    int n0 = 2 * (int)(0.5 * x / h + 0.5);
    double xp = x - n0 * h;
    double e1 = exp(2.0 * xp * h), e2 = e1 * e1;
    double d1 = n0 + 1, d2 = d1 - 2.0, sum = 0.0;
    for (int i = 0; i < 15; i++, d1 += 2.0, d2 -= 2.0, e1 *= e2) sum += ryb_c[i] * (e1 / d1 + 1.0 / (d2 * e1));
    return INV_SQRT_PI * exp(-xp * xp) * sum;
}

/* Reciprocals 1/n, n = 0..159 (entry 0 unused): loops multiply instead of divide. */
static const double inv_n[160] = {
    0.0,
    1.0 / 1, 1.0 / 2, 1.0 / 3, 1.0 / 4, 1.0 / 5, 1.0 / 6, 1.0 / 7, 1.0 / 8,
    1.0 / 9, 1.0 / 10, 1.0 / 11, 1.0 / 12, 1.0 / 13, 1.0 / 14, 1.0 / 15, 1.0 / 16,
    1.0 / 17, 1.0 / 18, 1.0 / 19, 1.0 / 20, 1.0 / 21, 1.0 / 22, 1.0 / 23, 1.0 / 24,
    1.0 / 25, 1.0 / 26, 1.0 / 27, 1.0 / 28, 1.0 / 29, 1.0 / 30, 1.0 / 31, 1.0 / 32,
    1.0 / 33, 1.0 / 34, 1.0 / 35, 1.0 / 36, 1.0 / 37, 1.0 / 38, 1.0 / 39, 1.0 / 40,
    1.0 / 41, 1.0 / 42, 1.0 / 43, 1.0 / 44, 1.0 / 45, 1.0 / 46, 1.0 / 47, 1.0 / 48,
    1.0 / 49, 1.0 / 50, 1.0 / 51, 1.0 / 52, 1.0 / 53, 1.0 / 54, 1.0 / 55, 1.0 / 56,
    1.0 / 57, 1.0 / 58, 1.0 / 59, 1.0 / 60, 1.0 / 61, 1.0 / 62, 1.0 / 63, 1.0 / 64,
    1.0 / 65, 1.0 / 66, 1.0 / 67, 1.0 / 68, 1.0 / 69, 1.0 / 70, 1.0 / 71, 1.0 / 72,
    1.0 / 73, 1.0 / 74, 1.0 / 75, 1.0 / 76, 1.0 / 77, 1.0 / 78, 1.0 / 79, 1.0 / 80,
    1.0 / 81, 1.0 / 82, 1.0 / 83, 1.0 / 84, 1.0 / 85, 1.0 / 86, 1.0 / 87, 1.0 / 88,
    1.0 / 89, 1.0 / 90, 1.0 / 91, 1.0 / 92, 1.0 / 93, 1.0 / 94, 1.0 / 95, 1.0 / 96,
    1.0 / 97, 1.0 / 98, 1.0 / 99, 1.0 / 100, 1.0 / 101, 1.0 / 102, 1.0 / 103, 1.0 / 104,
    1.0 / 105, 1.0 / 106, 1.0 / 107, 1.0 / 108, 1.0 / 109, 1.0 / 110, 1.0 / 111, 1.0 / 112,
    1.0 / 113, 1.0 / 114, 1.0 / 115, 1.0 / 116, 1.0 / 117, 1.0 / 118, 1.0 / 119, 1.0 / 120,
    1.0 / 121, 1.0 / 122, 1.0 / 123, 1.0 / 124, 1.0 / 125, 1.0 / 126, 1.0 / 127, 1.0 / 128,
    1.0 / 129, 1.0 / 130, 1.0 / 131, 1.0 / 132, 1.0 / 133, 1.0 / 134, 1.0 / 135, 1.0 / 136,
    1.0 / 137, 1.0 / 138, 1.0 / 139, 1.0 / 140, 1.0 / 141, 1.0 / 142, 1.0 / 143, 1.0 / 144,
    1.0 / 145, 1.0 / 146, 1.0 / 147, 1.0 / 148, 1.0 / 149, 1.0 / 150, 1.0 / 151, 1.0 / 152,
    1.0 / 153, 1.0 / 154, 1.0 / 155, 1.0 / 156, 1.0 / 157, 1.0 / 158, 1.0 / 159,
};

static inline double inv(int n) { return n < 160 ? inv_n[n] : 1.0 / n; }

/* Moments M_m(a) = ∫0^1 x^m e^{-a x} dx for m = 0..mmax (mmax <= 40), a >= 0.
 * S3: M_m = (m M_{m-1} - e^{-a}) / a is stable upward while m <= a and downward
 * (M_{m-1} = (a M_m + e^{-a}) / m) while m > a; the downward start comes from the positive
 * series M_top = e^{-a} sum_j a^j top!/(top+j+1)!, top >= 2a + 8 so its ratio is below 1/2. */
static void moments(double a, double m0, double ea, int mmax, double *M)
{
    if (a == 0.0) {
        for (int m = 0; m <= mmax; m++) M[m] = inv(m + 1);
        return;
    }
    int mf = a < (double)mmax ? (int)a : mmax;
    M[0] = m0;
    if (mf > 0) {
        double ia = 1.0 / a;
        for (int m = 1; m <= mf; m++) M[m] = ((double)m * M[m - 1] - ea) * ia;
    }
    if (mf >= mmax) return;
    /* here a < mmax <= 40, so top <= 86 and every 1/m of the downward steps is in inv_n */
    int top = 2 * (int)a + 8;
    if (top < mmax) top = mmax;
    double term = inv_n[top + 1], sum = term;
    int j = 1, jt = 159 - top; /* 1/(top + j + 1) from inv_n while j < jt */
    for (; j < jt; j++) {
        term *= a * inv_n[top + j + 1];
        sum += term;
        if (term < 1e-18 * sum) break;
    }
    if (j >= jt)
        for (; j < 200; j++) {
            term *= a * inv(top + j + 1);
            sum += term;
            if (term < 1e-18 * sum) break;
        }
    double cur = ea * sum;
    if (top == mmax) M[top] = cur;
    /* downward to M_{mf+1}, kept from M_mmax on (the steps above mmax only lead there) */
    int m = top;
    for (; m >= mf + 2 && m > mmax + 1; m--) cur = (a * cur + ea) * inv_n[m];
    for (; m >= mf + 2; m--) {
        cur = (a * cur + ea) * inv_n[m];
        M[m - 1] = cur;
    }
}

/* g1 = 1 - M_0(a) and g2 = M_0(a) - e^{-a}, both ~a/2 for small a (S4: series below 0.5:
 * g1 = sum_{i>=1} (-1)^{i+1} a^i/(i+1)!, g2 = sum_{i>=1} (-1)^{i+1} i a^i/(i+1)!); also
 * M_0 and e^{-a} (below 0.5 as 1 - g1 and M_0 - g2: no cancellation, no libm call). */
static void g12(double a, double *g1, double *g2, double *m0, double *ea)
{
    if (a < 0.5) {
        /* terms i = 1..39, two per pass (i odd, then even: only the even one can reach 40) */
        double u = 0.5 * a, s1 = 0.0, s2 = 0.0, di = 1.0, na = -a; /* di == i, exactly */
        for (int i = 1;; i += 2, di += 1.0) {
            s1 += u;
            s2 += di * u;
            if (fabs(u) * di < 1e-18 * s2) break;
            u *= na * inv_n[i + 2];
            di += 1.0;
            if (i + 1 >= 40) break;
            s1 += u;
            s2 += di * u;
            if (fabs(u) * di < 1e-18 * s2) break;
            u *= na * inv_n[i + 3];
        }
        *g1 = s1;
        *g2 = s2;
        *m0 = 1.0 - s1;
        *ea = *m0 - s2;
        return;
    }
    double em = expm1(-a);
    *m0 = -em / a;
    *ea = 1.0 + em;
    *g1 = (a + em) / a;
    *g2 = *m0 - *ea;
}

/* I1: with x = s/D in [0,1], optical depth phi(x) = a0 x + k x^2/2 (k = a1 - a0) and colour
 * C(x) = C0 + (C1 - C0) x, integration by parts gives
 *     E = ∫0^1 C phi' e^{-phi} dx = C0 (1 - A) + C1 (A - T),  A = ∫0^1 e^{-phi},  T = e^{-phi(1)}.
 * I2: |k| >= 1: A in closed form, s = sqrt(2|k|),
 *     k > 0:  A = (sqrt(pi)/s) (erfcx(a0/s) - T erfcx(a1/s)),
 *     k < 0:  A = (2/s) (F(a0/s) - T F(a1/s))          (F = Dawson);
 *     here phi(1) >= |k|/2 >= 1/2, so T <= 0.61 and the differences lose at most ~3 bits.
 * I3: |k| < 1: e^{-k x^2/2} = sum c_n x^{2n}, c_n = (-k/2)^n/n!, so
 *     1 - A = g1(a0) - sum_{n>=1} c_n M_2n(a0),  A - T = g2(a0) + sum_{n>=1} c_n (M_2n(a0) - e^{-a0}),
 *     cut when (|k|/2)^n/n! < 1e-18 min(1, a0 + a1) (both weights exceed ~(a0+a1)/6 or ~1/6).
 * I4: k == 0 (equal extinction): w0 = g1, w1 = g2, elementary. */
static inline void piece_weights(double a0, double a1, double w[4])
{
    if (!(a0 > 0.0)) a0 = 0.0;
    if (!(a1 > 0.0)) a1 = 0.0;
    double phi1 = 0.5 * (a0 + a1);
    double alpha = -expm1(-phi1);
    double T = phi1 < 0.5 ? 1.0 - alpha : exp(-phi1); /* T >= 0.6: 1 - alpha is exact enough */
    double k = a1 - a0;
    double w0, w1;
    if (fabs(k) >= 1.0) {
        double A;
        if (k > 0.0) {
            double s = sqrt(2.0 * k);
            A = (SQRT_PI / s) * (cvr__erfcx(a0 / s) - T * cvr__erfcx(a1 / s));
        } else {
            double s = sqrt(-2.0 * k);
            A = (2.0 / s) * (cvr__dawson(a0 / s) - T * cvr__dawson(a1 / s));
        }
        w0 = 1.0 - A;
        w1 = A - T;
    } else {
        double g1, g2, m0, ea;
        g12(a0, &g1, &g2, &m0, &ea);
        w0 = g1;
        w1 = g2;
        if (k != 0.0) {
            double scale = a0 + a1 < 1.0 ? a0 + a1 : 1.0;
            double hk = -0.5 * k, c = 1.0, cn[19]; /* cn[i] = c_i, kept for the sum below */
            int n = 0;
            while (n < 18) {
                n++;
                c *= hk * inv_n[n];
                cn[n] = c;
                if (fabs(c) < 1e-18 * scale) break;
            }
            double M[40];
            moments(a0, m0, ea, 2 * n, M);
            for (int i = 1; i <= n; i++) {
                w0 -= cn[i] * M[2 * i];
                w1 += cn[i] * (M[2 * i] - ea);
            }
        }
    }
    if (w0 < 0.0) w0 = 0.0;
    if (w1 < 0.0) w1 = 0.0;
    w[0] = w0;
    w[1] = w1;
    w[2] = alpha;
    w[3] = T;
}

/* The weights above, for cvr_ray_piece_weights; piece() below has them inline. */
void cvr__piece_weights(double a0, double a1, double w[4]) { piece_weights(a0, a1, w); }

/* ---- a whole segment (G1-G3; the oracle's R2 and I5, moved from raycast.c) ---- */

void cvr__seg_acc_init(cvr__seg_acc *a, double tmin)
{
    memset(a, 0, sizeof *a);
    a->rgb[0] = a->rgb[1] = a->rgb[2] = 0.0;
    a->T = 1.0;
    a->tmin = tmin;
    a->done = 0;
    a->pieces = 0;
    a->last_tf = NULL;
}

/* G2: colour (times gain) and extinction (times inv_u) at scalar s, using interval j (T4 of
 * transfer.c: clamped outside). */
static inline void tf_at(const cvr__seg_tf *tf, int j, double s, double c[4])
{
    const cvr_tf_point *p = tf->p;
    if (j < 0 || j >= tf->n - 1) {
        const cvr_tf_point *q = j < 0 ? &p[0] : &p[tf->n - 1];
        c[0] = q->r * tf->gain, c[1] = q->g * tf->gain, c[2] = q->b * tf->gain, c[3] = q->opacity * tf->inv_u;
        return;
    }
    const cvr_tf_point q0 = p[j], q1 = p[j + 1]; /* read before c is written (c may alias) */
    const double gain = tf->gain, inv_u = tf->inv_u;
    double w = (s - q0.s) / (q1.s - q0.s);
    if (w < 0.0) w = 0.0;
    if (w > 1.0) w = 1.0;
    c[0] = (q0.r + w * (q1.r - q0.r)) * gain;
    c[1] = (q0.g + w * (q1.g - q0.g)) * gain;
    c[2] = (q0.b + w * (q1.b - q0.b)) * gain;
    c[3] = (q0.opacity + w * (q1.opacity - q0.opacity)) * inv_u;
}

/* G2b: tf_at(tf, j, s) is a function of (tf, j, s) alone (the function does not change during
 * an accumulator's life), so where a segment starts at the last one's far end (same tf, interval
 * and scalar bits) its value is reused: the same bits. tf_hit tells whether it is that point. */
static int tf_hit(const cvr__seg_acc *a, const cvr__seg_tf *tf, int j, double s)
{
    uint64_t bits;
    memcpy(&bits, &s, sizeof bits);
    return a->last_tf == tf && a->last_j == j && a->last_s == bits;
}

/* The colour at a segment's (or piece's) start s: the accumulator's current slot on a hit, else
 * evaluated into buf. */
static const double *tf_start(const cvr__seg_acc *a, const cvr__seg_tf *tf, int j, double s, double buf[4])
{
    if (tf_hit(a, tf, j, s)) return a->last_c[a->last_i];
    tf_at(tf, j, s, buf);
    return buf;
}

/* G2b: the colour at a segment's far end, evaluated into the slot beside the current one (which
 * the start may still be read from), then made the current one. */
static const double *tf_end(cvr__seg_acc *a, const cvr__seg_tf *tf, int j, double s)
{
    int i = a->last_i ^ 1;
    tf_at(tf, j, s, a->last_c[i]);
    a->last_tf = tf;
    a->last_j = j;
    a->last_i = i;
    memcpy(&a->last_s, &s, sizeof a->last_s);
    return a->last_c[i];
}

/* G3: one piece of length len from colour/extinction ca to cb, composited behind what a holds:
 * rgb += T·E, T *= e^{-(a0+a1)/2}; done once T < tmin. */
static inline void piece(cvr__seg_acc *a, const double ca[4], const double cb[4], double len)
{
    double a0 = ca[3] * len, a1 = cb[3] * len;
    if (!(a0 > 0.0) && !(a1 > 0.0)) return;
    double w[4], T = a->T;
    if (ca[3] == cb[3] && ca[0] == cb[0] && ca[1] == cb[1] && ca[2] == cb[2]) {
        /* I5: homogeneous piece: E = C (1 - e^{-tau D}). */
        w[2] = -expm1(-a0);
        w[3] = exp(-a0);
        for (int c = 0; c < 3; c++) a->rgb[c] += T * ca[c] * w[2];
    } else {
        piece_weights(a0, a1, w);
        for (int c = 0; c < 3; c++) a->rgb[c] += T * (ca[c] * w[0] + cb[c] * w[1]);
    }
    a->T = T * w[3];
    a->pieces++;
    if (a->T < a->tmin) a->done = 1;
}

/* G1 (the oracle's R2): a segment of length D whose scalar goes linearly from s0 (entry) to s1
 * (exit) is cut where it crosses a TF point's scalar, each piece integrated with the interval's
 * own linear pieces (so steps, two points at one scalar, are honoured). Rising (s1 > s0), the
 * interval j holds p[j].s <= s < p[j+1].s and the next cut is p[j+1].s < s1; otherwise (falling,
 * or NaN) p[j].s < s <= p[j+1].s and the next cut is p[j].s > s1. A segment with no cut is one
 * piece, (1 - 0) D = D long, as the loop would give it. Non-positive lengths contribute
 * nothing. */
void cvr__seg_integrate(cvr__seg_acc *a, const cvr__seg_tf *tf, double D, double s0, double s1)
{
    if (!(D > 0.0)) return;
    const cvr_tf_point *p = tf->p;
    int n = tf->n;
    double buf[4], mid[4];
    if (s0 == s1) {
        int j = -1;
        while (j + 1 < n && p[j + 1].s <= s0) j++;
        const double *ca = tf_hit(a, tf, j, s0) ? a->last_c[a->last_i] : tf_end(a, tf, j, s0);
        piece(a, ca, ca, D);
        return;
    }
    if (a->done) return;
    double ds = s1 - s0;
    if (s1 > s0) {
        int j = -1; /* interval: p[j].s <= s < p[j+1].s */
        while (j + 1 < n && p[j + 1].s <= s0) j++;
        if (!(j + 1 < n && p[j + 1].s < s1)) { /* no cut */
            const double *ca = tf_start(a, tf, j, s0, buf);
            piece(a, ca, tf_end(a, tf, j, s1), D);
            return;
        }
        double sa = s0, fa = 0.0;
        while (!a->done) {
            double sb = s1, fb = 1.0;
            if (j + 1 < n && p[j + 1].s < s1) {
                sb = p[j + 1].s;
                fb = (sb - s0) / ds;
            }
            if (fb > fa) {
                const double *ca = tf_start(a, tf, j, sa, buf), *cb = mid;
                if (fb >= 1.0) cb = tf_end(a, tf, j, sb);
                else tf_at(tf, j, sb, mid);
                piece(a, ca, cb, (fb - fa) * D);
            }
            if (fb >= 1.0) break;
            sa = sb, fa = fb;
            j++;
        }
    } else {
        int j = -1; /* interval: p[j].s < s <= p[j+1].s */
        while (j + 1 < n && p[j + 1].s < s0) j++;
        if (!(j >= 0 && p[j].s > s1)) { /* no cut */
            const double *ca = tf_start(a, tf, j, s0, buf);
            piece(a, ca, tf_end(a, tf, j, s1), D);
            return;
        }
        double sa = s0, fa = 0.0;
        while (!a->done) {
            double sb = s1, fb = 1.0;
            if (j >= 0 && p[j].s > s1) {
                sb = p[j].s;
                fb = (sb - s0) / ds;
            }
            if (fb > fa) {
                const double *ca = tf_start(a, tf, j, sa, buf), *cb = mid;
                if (fb >= 1.0) cb = tf_end(a, tf, j, sb);
                else tf_at(tf, j, sb, mid);
                piece(a, ca, cb, (fb - fa) * D);
            }
            if (fb >= 1.0) break;
            sa = sb, fa = fb;
            j--;
        }
    }
}
