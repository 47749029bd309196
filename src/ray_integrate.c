/* ray_integrate.c — closed-form emission–absorption over one ray piece on which colour and
 * extinction are linear in distance (Williams, Max & Stein 1998; Moreland 2004): erfcx when the
 * extinction grows, Dawson's function when it falls, a series in the extinction difference when
 * that is small (the closed form cancels there). Ground truth for the paper's methods (§3, §4);
 * omits nonlinear (trilinear) variation along the ray, which raycast.c never produces. */
#include "cvr/raycast.h"
#include "ray_internal.h"
#include <math.h>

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

/* Moments M_m(a) = ∫0^1 x^m e^{-a x} dx for m = 0..mmax (mmax <= 40), a >= 0.
 * S3: M_m = (m M_{m-1} - e^{-a}) / a is stable upward while m <= a and downward
 * (M_{m-1} = (a M_m + e^{-a}) / m) while m > a; the downward start comes from the positive
 * series M_top = e^{-a} sum_j a^j top!/(top+j+1)!, top >= 2a + 8 so its ratio is below 1/2. */
static void moments(double a, int mmax, double *M)
{
    if (a == 0.0) {
        for (int m = 0; m <= mmax; m++) M[m] = 1.0 / (m + 1);
        return;
    }
    double ea = exp(-a);
    int mf = a < (double)mmax ? (int)a : mmax;
    M[0] = -expm1(-a) / a;
    for (int m = 1; m <= mf; m++) M[m] = ((double)m * M[m - 1] - ea) / a;
    if (mf >= mmax) return;
    int top = 2 * (int)a + 8;
    if (top < mmax) top = mmax;
    double term = 1.0 / (top + 1), sum = term;
    for (int j = 1; j < 200; j++) {
        term *= a / (double)(top + j + 1);
        sum += term;
        if (term < 1e-18 * sum) break;
    }
    double cur = ea * sum;
    if (top == mmax) M[top] = cur;
    for (int m = top; m >= mf + 2; m--) {
        cur = (a * cur + ea) / (double)m;
        if (m - 1 <= mmax) M[m - 1] = cur;
    }
}

/* g1 = 1 - M_0(a) and g2 = M_0(a) - e^{-a}, both ~a/2 for small a (S4: series below 0.5:
 * g1 = sum_{i>=1} (-1)^{i+1} a^i/(i+1)!, g2 = sum_{i>=1} (-1)^{i+1} i a^i/(i+1)!). */
static void g12(double a, double *g1, double *g2)
{
    if (a < 0.5) {
        double u = a / 2.0, s1 = 0.0, s2 = 0.0;
        for (int i = 1; i < 40; i++) {
            s1 += u;
            s2 += i * u;
            if (fabs(u) * i < 1e-18 * s2) break;
            u *= -a / (double)(i + 2);
        }
        *g1 = s1;
        *g2 = s2;
        return;
    }
    double m0 = -expm1(-a) / a;
    *g1 = (a + expm1(-a)) / a;
    *g2 = m0 - exp(-a);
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
void cvr_ray_piece_weights(double a0, double a1, double w[4])
{
    if (!(a0 > 0.0)) a0 = 0.0;
    if (!(a1 > 0.0)) a1 = 0.0;
    double phi1 = 0.5 * (a0 + a1);
    double T = exp(-phi1);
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
        double g1, g2;
        g12(a0, &g1, &g2);
        w0 = g1;
        w1 = g2;
        if (k != 0.0) {
            double scale = a0 + a1 < 1.0 ? a0 + a1 : 1.0;
            double hk = -0.5 * k, c = 1.0;
            int n = 0;
            while (n < 18) {
                n++;
                c *= hk / n;
                if (fabs(c) < 1e-18 * scale) break;
            }
            double M[40];
            moments(a0, 2 * n, M);
            double ea = exp(-a0);
            c = 1.0;
            for (int i = 1; i <= n; i++) {
                c *= hk / i;
                w0 -= c * M[2 * i];
                w1 += c * (M[2 * i] - ea);
            }
        }
    }
    if (w0 < 0.0) w0 = 0.0;
    if (w1 < 0.0) w1 = 0.0;
    w[0] = w0;
    w[1] = w1;
    w[2] = -expm1(-phi1);
    w[3] = T;
}
