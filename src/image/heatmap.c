/* heatmap.c — error heatmap between two images (rule H1 in cvr/metrics.h): per-pixel maximum
 * absolute channel error through a black-blue-green-yellow-red piecewise-linear scale with a
 * stated maximum. A diagnostic for the precision studies of the paper's sec. 5; omits legends
 * and signed-error maps. */
#include "cvr/metrics.h"
#include "core/ctx_internal.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* H1: colour stops at t = 0, 0.25, 0.5, 0.75, 1. */
static const double stops[5][3] = {
    {0.0, 0.0, 0.0}, /* black */
    {0.0, 0.0, 1.0}, /* blue */
    {0.0, 1.0, 0.0}, /* green */
    {1.0, 1.0, 0.0}, /* yellow */
    {1.0, 0.0, 0.0}, /* red */
};

void cvr_heatmap_colour(double t, uint8_t rgb[3])
{
    if (!(t > 0.0)) t = 0.0; /* also NaN */
    if (t > 1.0) t = 1.0;
    double u = t * 4.0;
    int i = (int)floor(u);
    if (i > 3) i = 3;
    double f = u - (double)i;
    for (int c = 0; c < 3; c++) {
        double v = stops[i][c] + (stops[i + 1][c] - stops[i][c]) * f;
        rgb[c] = (uint8_t)floor(v * 255.0 + 0.5); /* H1: round half up */
    }
}

static int image_ok(const cvr_image *img)
{
    return img && img->width > 0 && img->height > 0 &&
           ((img->type == CVR_PIXEL_U8 && img->u8) || (img->type == CVR_PIXEL_F32 && img->f32));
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

/* H2: channels 3 (R,G,B) or 4 (R,G,B,A): e is the maximum over the compared channels only. */
cvr_status cvr_image_heatmap_channels(cvr_ctx *ctx, const cvr_image *a, const cvr_image *b, double scale_max,
                                      int channels, cvr_image *out_u8, double *used_max)
{
    if (used_max) *used_max = 0.0;
    if (!out_u8) return cvr__error(ctx, CVR_ERR_ARG, "heatmap: NULL output");
    memset(out_u8, 0, sizeof *out_u8);
    if (channels != 3 && channels != 4)
        return cvr__error(ctx, CVR_ERR_ARG, "heatmap: channels must be 3 (RGB) or 4 (RGBA), got %d", channels);
    if (!image_ok(a) || !image_ok(b) || isnan(scale_max))
        return cvr__error(ctx, CVR_ERR_ARG, "heatmap: invalid image or scale argument");
    if (a->width != b->width || a->height != b->height)
        return cvr__error(ctx, CVR_ERR_MISMATCH, "heatmap: image sizes differ: %dx%d vs %dx%d", a->width, a->height,
                          b->width, b->height);
    size_t npix = (size_t)a->width * (size_t)a->height;
    int mixed = a->type != b->type;
    double emax = 0.0;
    for (size_t i = 0; i < npix * 4; i++) {
        double d = absdiff(a, b, i, mixed);
        if (!isfinite(d))
            return cvr__error(ctx, CVR_ERR_NONFINITE, "heatmap: pixel (%zu, %zu) channel %c is not finite",
                              (i / 4) % (size_t)a->width, (i / 4) / (size_t)a->width, "RGBA"[i % 4]);
        if ((int)(i % 4) < channels && d > emax) emax = d; /* H2; every channel must still be finite */
    }
    double m = scale_max > 0.0 ? scale_max : emax;
    cvr_status s = cvr_image_alloc(ctx, out_u8, a->width, a->height, CVR_PIXEL_U8);
    if (s != CVR_OK) return s;
    for (size_t p = 0; p < npix; p++) {
        double e = 0.0;
        for (int c = 0; c < channels; c++) { /* H2 */
            double d = absdiff(a, b, p * 4 + (size_t)c, mixed);
            if (d > e) e = d;
        }
        double t = m > 0.0 ? e / m : 0.0; /* H1: zero maximum -> all t = 0 */
        cvr_heatmap_colour(t, out_u8->u8 + p * 4);
        out_u8->u8[p * 4 + 3] = 255;
    }
    if (used_max) *used_max = m;
    return CVR_OK;
}

/* H1: all four channels. */
cvr_status cvr_image_heatmap(cvr_ctx *ctx, const cvr_image *a, const cvr_image *b, double scale_max,
                             cvr_image *out_u8, double *used_max)
{
    return cvr_image_heatmap_channels(ctx, a, b, scale_max, 4, out_u8, used_max);
}
