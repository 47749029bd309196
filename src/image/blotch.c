/* blotch.c — how blotchy an error image is (issue 27 item 5): the high-frequency part of the
 * signed error between two images (the error minus its Gaussian-blurred self, RMS) and the local
 * standard deviation of the error over (2r+1)^2 windows, rules BL1-BL5 stated in cvr/metrics.h.
 * RMSE says how large an error is; these say whether it is spread smoothly or in spots and
 * edges, the paper's "blotchy" of splatting (section 2.3). Omits any perceptual weighting. */
#include "cvr/metrics.h"
#include "core/ctx_internal.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* BL1 (M1's units): sample i of img in [0,1]; `mixed` when the other image is f32 (rule I2). */
static double bsample(const cvr_image *img, size_t i, int mixed)
{
    if (img->type == CVR_PIXEL_F32) return (double)img->f32[i];
    return mixed ? (double)((float)img->u8[i] / 255.0f) : img->u8[i] / 255.0;
}

static int bimage_ok(const cvr_image *img)
{
    return img && img->width > 0 && img->height > 0 &&
           ((img->type == CVR_PIXEL_U8 && img->u8) || (img->type == CVR_PIXEL_F32 && img->f32));
}

/* BL2: one separable pass of the taps g[0..2r] along x (dx = 1) or y over the interior only:
 * dst(x, y) = sum_k g[k + r] * src(x + k, y) (or (x, y + k)), k = -r..r, for the pixels whose
 * whole window lies in the image along that axis; the rest of dst is left as it is. */
static void pass(const double *g, int r, const double *src, double *dst, int w, int h, int along_x)
{
    int x0 = along_x ? r : 0, x1 = along_x ? w - r : w, y0 = along_x ? 0 : r, y1 = along_x ? h : h - r;
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++) {
            double acc = 0.0;
            for (int k = -r; k <= r; k++) {
                size_t q = along_x ? (size_t)y * (size_t)w + (size_t)(x + k) : (size_t)(y + k) * (size_t)w + (size_t)x;
                acc += g[k + r] * src[q];
            }
            dst[(size_t)y * (size_t)w + (size_t)x] = acc;
        }
}

cvr_status cvr_image_blotch(cvr_ctx *ctx, const cvr_image *a, const cvr_image *b, int channels, double sigma,
                            cvr_blotch *out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "blotch: NULL output");
    memset(out, 0, sizeof *out);
    if (channels != 3 && channels != 4)
        return cvr__error(ctx, CVR_ERR_ARG, "blotch: channels must be 3 (RGB) or 4 (RGBA), got %d", channels);
    if (!(sigma >= CVR_BLOTCH_SIGMA_MIN && sigma <= CVR_BLOTCH_SIGMA_MAX))
        return cvr__error(ctx, CVR_ERR_ARG, "blotch: sigma must be in [%g, %g] pixels, got %g", CVR_BLOTCH_SIGMA_MIN,
                          CVR_BLOTCH_SIGMA_MAX, sigma);
    if (!bimage_ok(a) || !bimage_ok(b)) return cvr__error(ctx, CVR_ERR_ARG, "blotch: invalid image argument");
    if (a->width != b->width || a->height != b->height)
        return cvr__error(ctx, CVR_ERR_MISMATCH, "blotch: image sizes differ: %dx%d vs %dx%d", a->width, a->height,
                          b->width, b->height);
    const int w = a->width, h = a->height, mixed = a->type != b->type;
    const size_t n = (size_t)w * (size_t)h;
    for (int which = 0; which < 2; which++) { /* M1: every float sample must be finite */
        const cvr_image *im = which ? b : a;
        if (im->type != CVR_PIXEL_F32) continue;
        for (size_t i = 0; i < 4 * n; i++)
            if (!isfinite(im->f32[i]))
                return cvr__error(ctx, CVR_ERR_NONFINITE, "blotch: image %c pixel (%zu, %zu) channel %c is not finite",
                                  which ? 'b' : 'a', (i / 4) % (size_t)w, (i / 4) / (size_t)w, "RGBA"[i % 4]);
    }
    /* BL2: r = ceil(3 sigma) */
    const int r = (int)ceil(3.0 * sigma);
    out->sigma = sigma;
    out->radius = r;
    /* BL3: the interior, where a whole (2r+1)^2 window lies in the image; none: all zero */
    if (w <= 2 * r || h <= 2 * r) return CVR_OK;
    size_t bytes;
    if (!cvr__mul_size(n, 5 * sizeof(double), &bytes)) return cvr__error(ctx, CVR_ERR_NOMEM, "blotch: image too large");
    double *mem = calloc(1, bytes);
    if (!mem) return cvr__error(ctx, CVR_ERR_NOMEM, "blotch: out of memory for %dx%d", w, h);
    double *d = mem, *d2 = mem + n, *tmp = mem + 2 * n, *lo = mem + 3 * n, *lo2 = mem + 4 * n;
    /* BL2: Gaussian taps exp(-k^2 / (2 sigma^2)) divided by their sum (added k = -r..r), so a
     * constant error is its own low-pass; box taps 1/(2r+1) for BL5 */
    double g[2 * (int)(3.0 * CVR_BLOTCH_SIGMA_MAX) + 3], bx[2 * (int)(3.0 * CVR_BLOTCH_SIGMA_MAX) + 3], gs = 0.0;
    for (int k = -r; k <= r; k++) gs += (g[k + r] = exp(-(double)k * (double)k / (2.0 * sigma * sigma)));
    for (int k = -r; k <= r; k++) {
        g[k + r] /= gs;
        bx[k + r] = 1.0 / (double)(2 * r + 1);
    }
    double shf = 0.0, serr = 0.0, svar = 0.0;
    for (int c = 0; c < channels; c++) {
        for (size_t p = 0; p < n; p++) { /* BL1: the signed error */
            d[p] = bsample(a, 4 * p + (size_t)c, mixed) - bsample(b, 4 * p + (size_t)c, mixed);
            d2[p] = d[p] * d[p];
        }
        pass(g, r, d, tmp, w, h, 1);
        pass(g, r, tmp, lo, w, h, 0);
        /* BL5: box means of d and d^2 over the window */
        pass(bx, r, d, tmp, w, h, 1);
        pass(bx, r, tmp, lo2, w, h, 0); /* lo2 = box mean of d */
        pass(bx, r, d2, tmp, w, h, 1);
        pass(bx, r, tmp, d2, w, h, 0); /* d2 (interior) = box mean of d^2 */
        for (int y = r; y < h - r; y++) /* BL4: sums in row-major order, channel after channel */
            for (int x = r; x < w - r; x++) {
                size_t p = (size_t)y * (size_t)w + (size_t)x;
                double hf = d[p] - lo[p], var = d2[p] - lo2[p] * lo2[p];
                shf += hf * hf;
                serr += d[p] * d[p];
                svar += var > 0.0 ? var : 0.0; /* BL5: rounding can make E[d^2] - E[d]^2 slightly negative */
            }
    }
    free(mem);
    const uint64_t np = (uint64_t)(w - 2 * r) * (uint64_t)(h - 2 * r);
    const double cnt = (double)np * (double)channels;
    out->pixels = np;
    out->hf_rms = sqrt(shf / cnt);
    out->err_rms = sqrt(serr / cnt);
    out->hf_fraction = out->err_rms > 0.0 ? out->hf_rms / out->err_rms : 0.0;
    out->local_sd = sqrt(svar / cnt);
    return CVR_OK;
}
