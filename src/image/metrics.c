/* metrics.c — image comparison: RMSE, PSNR, max/mean absolute error, threshold counts (rules
 * M1-M3) and SSIM on luminance (rule S1), all stated in cvr/metrics.h. Used to separate 8-bit
 * quantisation error from geometric error (paper sec. 5, "tiny cells contribute under 1/256").
 * Omits perceptual colour differences and multi-scale SSIM. */
#include "cvr/metrics.h"
#include "core/ctx_internal.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

static int image_ok(const cvr_image *img)
{
    return img && img->width > 0 && img->height > 0 &&
           ((img->type == CVR_PIXEL_U8 && img->u8) || (img->type == CVR_PIXEL_F32 && img->f32));
}

static cvr_status check_pair(cvr_ctx *ctx, const cvr_image *a, const cvr_image *b, const char *what)
{
    if (!image_ok(a) || !image_ok(b)) return cvr__error(ctx, CVR_ERR_ARG, "%s: invalid image argument", what);
    if (a->width != b->width || a->height != b->height)
        return cvr__error(ctx, CVR_ERR_MISMATCH, "%s: image sizes differ: %dx%d vs %dx%d", what, a->width, a->height,
                          b->width, b->height);
    return CVR_OK;
}

/* M1: reject NaN / inf in float images, naming the first bad sample. */
static cvr_status check_finite(cvr_ctx *ctx, const cvr_image *img, const char *which, const char *what)
{
    if (img->type != CVR_PIXEL_F32) return CVR_OK;
    size_t n = (size_t)img->width * (size_t)img->height * 4;
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(img->f32[i])) {
            size_t p = i / 4;
            return cvr__error(ctx, CVR_ERR_NONFINITE, "%s: image %s pixel (%zu, %zu) channel %c is not finite", what, which,
                              p % (size_t)img->width, p / (size_t)img->width, "RGBA"[i % 4]);
        }
    }
    return CVR_OK;
}

/* M1: sample i in [0,1] units; `mixed` when the other image is f32 (then u8 goes through I2). */
static double sample(const cvr_image *img, size_t i, int mixed)
{
    if (img->type == CVR_PIXEL_F32) return (double)img->f32[i];
    return mixed ? (double)((float)img->u8[i] / 255.0f) : img->u8[i] / 255.0;
}

/* M1: |a - b| for sample i; two u8 samples differ by exactly fl(k / 255) for k levels. */
static double absdiff(const cvr_image *a, const cvr_image *b, size_t i, int mixed)
{
    if (a->type == CVR_PIXEL_U8 && b->type == CVR_PIXEL_U8) return abs((int)a->u8[i] - (int)b->u8[i]) / 255.0;
    return fabs(sample(a, i, mixed) - sample(b, i, mixed));
}

/* ---- SSIM (rule S1) ---- */

#define SSIM_RADIUS 5

/* Horizontal then vertical pass of the cut-and-renormalised Gaussian over n maps at once. */
static void blur(const double *g, double *const *src, double *const *dst, int nmaps, int w, int h, double *tmp)
{
    for (int m = 0; m < nmaps; m++) {
        const double *s = src[m];
        for (int y = 0; y < h; y++) {
            for (int x = 0; x < w; x++) {
                double acc = 0.0, wsum = 0.0;
                for (int k = -SSIM_RADIUS; k <= SSIM_RADIUS; k++) {
                    int xx = x + k;
                    if (xx < 0 || xx >= w) continue;
                    acc += g[k + SSIM_RADIUS] * s[(size_t)y * (size_t)w + (size_t)xx];
                    wsum += g[k + SSIM_RADIUS];
                }
                tmp[(size_t)y * (size_t)w + (size_t)x] = acc / wsum;
            }
        }
        double *d = dst[m];
        for (int y = 0; y < h; y++) {
            for (int x = 0; x < w; x++) {
                double acc = 0.0, wsum = 0.0;
                for (int k = -SSIM_RADIUS; k <= SSIM_RADIUS; k++) {
                    int yy = y + k;
                    if (yy < 0 || yy >= h) continue;
                    acc += g[k + SSIM_RADIUS] * tmp[(size_t)yy * (size_t)w + (size_t)x];
                    wsum += g[k + SSIM_RADIUS];
                }
                d[(size_t)y * (size_t)w + (size_t)x] = acc / wsum;
            }
        }
    }
}

static double luma(const cvr_image *img, size_t p, int mixed)
{
    /* S1: Rec. 709 luminance of the stored (premultiplied) values. */
    return 0.2126 * sample(img, p * 4, mixed) + 0.7152 * sample(img, p * 4 + 1, mixed) +
           0.0722 * sample(img, p * 4 + 2, mixed);
}

static cvr_status ssim_core(cvr_ctx *ctx, const cvr_image *a, const cvr_image *b, double *out)
{
    int w = a->width, h = a->height;
    size_t n = (size_t)w * (size_t)h, bytes;
    if (!cvr__mul_size(n, 11 * sizeof(double), &bytes)) return cvr__error(ctx, CVR_ERR_NOMEM, "ssim: image too large");
    double *mem = malloc(bytes);
    if (!mem) return cvr__error(ctx, CVR_ERR_NOMEM, "ssim: out of memory for %dx%d", w, h);
    double *ya = mem, *yb = mem + n, *aa = mem + 2 * n, *bb = mem + 3 * n, *ab = mem + 4 * n;
    double *mua = mem + 5 * n, *mub = mem + 6 * n, *saa = mem + 7 * n, *sbb = mem + 8 * n, *sab = mem + 9 * n;
    double *tmp = mem + 10 * n;
    int mixed = a->type != b->type;
    for (size_t p = 0; p < n; p++) {
        ya[p] = luma(a, p, mixed);
        yb[p] = luma(b, p, mixed);
        aa[p] = ya[p] * ya[p];
        bb[p] = yb[p] * yb[p];
        ab[p] = ya[p] * yb[p];
    }
    /* S1: 1-D Gaussian taps exp(-k^2 / (2 sigma^2)), sigma = 1.5 (normalised per position in blur). */
    double g[2 * SSIM_RADIUS + 1];
    for (int k = -SSIM_RADIUS; k <= SSIM_RADIUS; k++) g[k + SSIM_RADIUS] = exp(-(double)(k * k) / (2.0 * 1.5 * 1.5));
    double *src[5] = {ya, yb, aa, bb, ab}, *dst[5] = {mua, mub, saa, sbb, sab};
    blur(g, src, dst, 5, w, h, tmp);
    const double c1 = (0.01 * 1.0) * (0.01 * 1.0), c2 = (0.03 * 1.0) * (0.03 * 1.0);
    double sum = 0.0;
    for (size_t p = 0; p < n; p++) {
        double ma = mua[p], mb = mub[p];
        double va = saa[p] - ma * ma, vb = sbb[p] - mb * mb, cov = sab[p] - ma * mb;
        double num = (2.0 * ma * mb + c1) * (2.0 * cov + c2);
        double den = (ma * ma + mb * mb + c1) * (va + vb + c2);
        sum += num / den;
    }
    free(mem);
    *out = sum / (double)n;
    return CVR_OK;
}

cvr_status cvr_image_ssim(cvr_ctx *ctx, const cvr_image *a, const cvr_image *b, double *out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "ssim: NULL output");
    *out = 0.0;
    cvr_status s = check_pair(ctx, a, b, "ssim");
    if (s == CVR_OK) s = check_finite(ctx, a, "a", "ssim");
    if (s == CVR_OK) s = check_finite(ctx, b, "b", "ssim");
    if (s == CVR_OK) s = ssim_core(ctx, a, b, out);
    return s;
}

/* M4: channels is 3 (R,G,B) or 4 (R,G,B,A); index 4 ("overall") and over_count[4] cover exactly
 * those channels. With 3 the A entries are still computed (informational) but excluded. */
cvr_status cvr_image_metrics_channels(cvr_ctx *ctx, const cvr_image *a, const cvr_image *b, double threshold,
                                      int channels, cvr_metrics *out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "metrics: NULL output");
    memset(out, 0, sizeof *out);
    if (channels != 3 && channels != 4)
        return cvr__error(ctx, CVR_ERR_ARG, "metrics: channels must be 3 (RGB) or 4 (RGBA), got %d", channels);
    if (!isfinite(threshold) || threshold < 0.0)
        return cvr__error(ctx, CVR_ERR_ARG, "metrics: threshold must be finite and >= 0, got %g", threshold);
    cvr_status s = check_pair(ctx, a, b, "metrics");
    /* M1: every channel (A too, even when not compared) must be finite. */
    if (s == CVR_OK) s = check_finite(ctx, a, "a", "metrics");
    if (s == CVR_OK) s = check_finite(ctx, b, "b", "metrics");
    if (s != CVR_OK) return s;
    size_t npix = (size_t)a->width * (size_t)a->height;
    int mixed = a->type != b->type;
    double sq[5] = {0}, ab[5] = {0}, mx[5] = {0};
    uint64_t over[5] = {0};
    for (size_t p = 0; p < npix; p++) {
        int any = 0;
        for (int c = 0; c < 4; c++) {
            double d = absdiff(a, b, p * 4 + (size_t)c, mixed);
            sq[c] += d * d;
            ab[c] += d;
            if (d > mx[c]) mx[c] = d;
            if (d > threshold) { /* M3 */
                over[c]++;
                if (c < channels) any = 1; /* M4: overall counts compared channels only */
            }
        }
        if (any) over[4]++;
    }
    /* M2/M4: overall from the per-channel sums of the compared channels, added in channel order. */
    sq[4] = (sq[0] + sq[1]) + sq[2];
    ab[4] = (ab[0] + ab[1]) + ab[2];
    mx[4] = fmax(fmax(mx[0], mx[1]), mx[2]);
    if (channels == 4) {
        sq[4] += sq[3];
        ab[4] += ab[3];
        mx[4] = fmax(mx[4], mx[3]);
    }
    for (int c = 0; c < 5; c++) {
        double cnt = (double)npix * (c == 4 ? (double)channels : 1.0);
        double mse = sq[c] / cnt;
        out->rmse[c] = sqrt(mse);
        out->psnr[c] = mse > 0.0 ? -10.0 * log10(mse) : INFINITY;
        out->max_abs[c] = mx[c];
        out->mean_abs[c] = ab[c] / cnt;
        out->over_count[c] = over[c];
        out->over_fraction[c] = (double)over[c] / (double)npix;
    }
    out->width = a->width;
    out->height = a->height;
    out->threshold = threshold;
    return ssim_core(ctx, a, b, &out->ssim);
}

/* M2: the four-channel overall (unchanged behaviour). */
cvr_status cvr_image_metrics(cvr_ctx *ctx, const cvr_image *a, const cvr_image *b, double threshold, cvr_metrics *out)
{
    return cvr_image_metrics_channels(ctx, a, b, threshold, 4, out);
}
