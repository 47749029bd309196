/** @file cvr/metrics.h
 * @brief Comparing two images of the same size (u8 or f32, mixed allowed): RMSE, PSNR, max / mean
 * absolute error, threshold counts per channel and overall, SSIM on luminance, the blotchiness
 * of the error (cvr_image_blotch) and an error heatmap.
 * @code{.unparsed}
 * cvr/metrics.h — comparing two images of the same size (u8 or f32, mixed allowed):
 * RMSE, PSNR, max / mean absolute error, threshold counts per channel and overall, SSIM on
 * luminance, the error's blotchiness, and an error heatmap. Rules (numbered as in
 * src/image/metrics.c, src/image/heatmap.c, src/image/blotch.c):
 *   M1  Values compare in [0,1] units as doubles: f32 v is (double)v; u8 v is v/255.0 when both
 *       images are u8, and (double)((float)v / 255.0f) (rule I2) when the other image is f32, so
 *       a u8 image equals its float EXR exactly. Two u8 samples differ by |ua - ub| / 255.0, so
 *       k levels give exactly fl(k/255) (and --threshold 1/255 admits 1-level errors). Non-finite f32 values -> CVR_ERR_NONFINITE.
 *       Sizes that differ -> CVR_ERR_MISMATCH.
 *   M2  Index 0..3 = R,G,B,A; 4 = overall over all four channels (N = 4 * pixels samples)
 *       in cvr_image_metrics; over the compared channels in cvr_image_metrics_channels (M4).
 *       rmse = sqrt(sum d^2 / N); psnr = 10 log10(1 / mse) (peak 1), +inf when mse == 0;
 *       max_abs = max |d|; mean_abs = sum |d| / N. Sums run in row-major order, in double.
 *   M3  over_count[c] counts PIXELS whose channel c differs by more than threshold (|d| > t);
 *       over_count[4] counts pixels where ANY channel does. over_fraction = count / pixels.
 *   S1  SSIM (Wang, Bovik, Sheikh, Simoncelli 2004) on luminance Y = 0.2126 R + 0.7152 G +
 *       0.0722 B (Rec. 709 weights on the stored values, premultiplied as stored, alpha not used).
 *       11x11 Gaussian window, sigma 1.5, K1 = 0.01, K2 = 0.03, L = 1. The window is centred on
 *       every pixel; near the border it is cut to the image and renormalised (weights of the
 *       in-image taps sum to 1), so any size >= 1x1 works. Local statistics
 *       mu = sum w x, sigma^2 = sum w x^2 - mu^2, sigma_xy = sum w x y - mu_x mu_y (separable,
 *       rows then columns). SSIM = mean of the map. Identical images give exactly 1; the
 *       result is exactly symmetric in (a, b).
 *   H1  Heatmap: e = max over the 4 channels of |d| per pixel; t = clamp(e / max, 0, 1) with
 *       max = scale_max, or (scale_max <= 0) the largest e in the image (if that is 0, every
 *       pixel is t = 0). Colour: piecewise linear through black (t=0), blue (0.25), green (0.5),
 *       yellow (0.75), red (1); each 8-bit channel = floor(value * 255 + 0.5) of the
 *       interpolated [0,1] value; alpha 255. Output is u8 RGBA, top row first.
 *   M4  cvr_image_metrics_channels: channels = 3 (R,G,B) or 4 (R,G,B,A), else CVR_ERR_ARG. Index 4
 *       ("overall": rmse, psnr, max_abs, mean_abs over N = channels * pixels samples) and
 *       over_count[4] (pixels where any COMPARED channel exceeds the threshold) cover exactly the
 *       compared channels. With 3, the A entries (index 3) are still filled, for information,
 *       but take no part in index 4. cvr_image_metrics is channels = 4. A must still be finite.
 *   H2  cvr_image_heatmap_channels: as H1 with e = max over the compared channels (3: R,G,B;
 *       4: R,G,B,A; else CVR_ERR_ARG). cvr_image_heatmap is channels = 4.
 *   BL1 cvr_image_blotch (src/image/blotch.c): the signed error d_c(p) = a_c(p) - b_c(p) in M1's
 *       units, per compared channel c (3: R,G,B; 4: R,G,B,A; else CVR_ERR_ARG); float samples
 *       must be finite (CVR_ERR_NONFINITE), sizes equal (CVR_ERR_MISMATCH).
 *   BL2 Its low-pass L_c = d_c blurred by the separable Gaussian of sigma pixels (sigma in
 *       [CVR_BLOTCH_SIGMA_MIN, CVR_BLOTCH_SIGMA_MAX], else CVR_ERR_ARG), taps exp(-k^2/(2 sigma^2))
 *       for |k| <= r = ceil(3 sigma), divided by their sum; rows then columns, in double.
 *   BL3 Only interior pixels count, those whose whole (2r+1)^2 window lies in the image, so no
 *       border rule enters (an error that is constant or linear across the image has L = d and
 *       scores 0 up to rounding). No interior pixel (w or h <= 2r): every measure is 0, pixels 0.
 *   BL4 hf_rms = sqrt(sum (d - L)^2 / N), err_rms = sqrt(sum d^2 / N), N = interior pixels x
 *       channels, sums in row-major order channel after channel; hf_fraction = hf_rms / err_rms
 *       (0 when err_rms is 0): the share of the error that is spots and edges finer than sigma.
 *   BL5 local_sd = sqrt(mean over the interior of the variance of d in the (2r+1)^2 box centred
 *       on the pixel), variance = box mean of d^2 - (box mean of d)^2, negative rounding taken as
 *       0. 0 for a constant error; it also counts smooth gradients (a ramp of slope s per pixel
 *       along one axis gives s * sqrt(((2r+1)^2 - 1) / 12)), which hf_rms does not.
 * @endcode */
#ifndef CVR_METRICS_H
#define CVR_METRICS_H
#include "cvr/status.h"
#include "cvr/image.h"
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** The metrics of two images (rules M1-M3, S1): index 0..3 is R, G, B, A and index 4 the overall
 * value (all four channels, or the compared ones: M4). */
typedef struct cvr_metrics {
    /** @{ */
    int width, height; /**< the size of both images */
    /** @} */
    double rmse[5], psnr[5], max_abs[5], mean_abs[5];
    uint64_t over_count[5];   /**< pixels whose channel (index 4: any compared channel) differs by more than threshold (M3) */
    double over_fraction[5];  /**< over_count / pixels */
    double threshold;         /**< the threshold t of M3, as given */
    double ssim;              /**< mean SSIM on Rec. 709 luminance (S1) */
} cvr_metrics;
/** @var cvr_metrics::rmse
 * Root mean square difference, sqrt(sum d^2 / N) (M2). */
/** @var cvr_metrics::psnr
 * Peak signal-to-noise ratio in dB with peak 1, 10 log10(1 / mse); +inf when identical (M2). */
/** @var cvr_metrics::max_abs
 * Largest absolute difference (M2). */
/** @var cvr_metrics::mean_abs
 * Mean absolute difference, sum |d| / N (M2). */

/** All metrics of rules M1-M3 and S1 between a and b. threshold must be finite and >= 0. */
cvr_status cvr_image_metrics(cvr_ctx *ctx, const cvr_image *a, const cvr_image *b, double threshold, cvr_metrics *out);

/** As cvr_image_metrics, with index 4 ("overall") over exactly `channels` channels (rule M4):
 * 3 = R,G,B (A still reported at index 3, not in overall), 4 = R,G,B,A. */
cvr_status cvr_image_metrics_channels(cvr_ctx *ctx, const cvr_image *a, const cvr_image *b, double threshold,
                                      int channels, cvr_metrics *out);

/** Mean SSIM on luminance (rule S1) into *out. */
cvr_status cvr_image_ssim(cvr_ctx *ctx, const cvr_image *a, const cvr_image *b, double *out);

/** Error heatmap (rule H1) into a newly allocated u8 image *out_u8; *used_max (may be NULL)
 * receives the scale maximum actually used. */
cvr_status cvr_image_heatmap(cvr_ctx *ctx, const cvr_image *a, const cvr_image *b, double scale_max,
                             cvr_image *out_u8, double *used_max);

/** As cvr_image_heatmap, with the per-pixel error over the compared channels only (rule H2). */
cvr_status cvr_image_heatmap_channels(cvr_ctx *ctx, const cvr_image *a, const cvr_image *b, double scale_max,
                                      int channels, cvr_image *out_u8, double *used_max);

/** Blotchiness of the error between two images (rules BL1-BL5; issue 27): how much of the signed
 * error a - b lies in spots and edges finer than sigma pixels rather than in a smooth field. */
typedef struct cvr_blotch {
    double hf_rms;      /**< RMS of the error minus its Gaussian low-pass over the interior (BL4) */
    double err_rms;     /**< RMS of the error over the same interior samples (BL4) */
    double hf_fraction; /**< hf_rms / err_rms, 0 when err_rms is 0 (BL4) */
    double local_sd;    /**< RMS of the error's local standard deviation over (2r+1)^2 boxes (BL5) */
    double sigma;       /**< the Gaussian's sigma in pixels, as given (BL2) */
    int radius;         /**< r = ceil(3 sigma): the window is (2r+1)^2 pixels (BL2) */
    uint64_t pixels;    /**< interior pixels measured (BL3) */
} cvr_blotch;
/** The sigma `cvr diff` and `cvr study methods` use (the SSIM window's, S1). */
#define CVR_BLOTCH_SIGMA 1.5
/** The smallest sigma cvr_image_blotch takes (pixels). */
#define CVR_BLOTCH_SIGMA_MIN 0.5
/** The largest sigma cvr_image_blotch takes (pixels). */
#define CVR_BLOTCH_SIGMA_MAX 32.0

/** The blotchiness of the error between a and b over `channels` channels (3 = R,G,B, 4 = R,G,B,A)
 * with a Gaussian of sigma pixels (rules BL1-BL5) into *out. */
cvr_status cvr_image_blotch(cvr_ctx *ctx, const cvr_image *a, const cvr_image *b, int channels, double sigma,
                            cvr_blotch *out);

/** The heatmap colour of t in [0,1] (rule H1), as 8-bit RGB into rgb[3]; t is clamped. */
void cvr_heatmap_colour(double t, uint8_t rgb[3]);

#ifdef __cplusplus
}
#endif
#endif
