/** @file cvr/image.h
 * @brief In-memory RGBA images, PNG (libpng) and OpenEXR (OpenEXRCore) files, and conversions
 * between 8-bit and float pixels.
 * @code{.unparsed}
 * cvr/image.h — in-memory RGBA images, PNG (libpng) and OpenEXR (OpenEXRCore) files,
 * and conversions between 8-bit and float pixels. Metrics, SSIM and heatmaps: cvr/metrics.h.
 * Images are stored top row first (as files are); 4 channels RGBA, interleaved, no row padding.
 *
 * Conversion rules (numbered as in src/image/image_buffer.c, src/image/png_io.c, src/image/exr_io.c):
 *   I1  f32 -> u8:   u = floor(clamp(v, 0, 1) * 255 + 0.5), computed exactly in double
 *                    (round to nearest, ties up); NaN -> 0.
 *   I2  u8 -> f32:   v = (float)u / 255.0f (correctly rounded float division).
 *   I3  f32 -> half: IEEE 754 binary16, round to nearest, ties to even; overflow -> +-inf,
 *                    NaN stays NaN (quiet). half -> f32 is exact.
 *   P1  PNG read:    palette, gray (1/2/4/8/16 bit), gray+alpha, RGB, RGBA -> u8 RGBA; tRNS gives
 *                    alpha; missing alpha is 255. Values are taken as stored: gAMA, sRGB, iCCP and
 *                    cHRM are ignored (no colour management).
 *   P2  PNG 16-bit:  u8 = (v * 255 + 32767) / 65535 in integers: exact round to nearest of
 *                    v * 255 / 65535 (ties cannot occur since 65535 is odd).
 *   P3  PNG write:   8-bit RGBA (channels 4) or RGB (channels 3, alpha dropped, not composited);
 *                    f32 images are converted by I1 first. Non-interlaced, no time or text chunks.
 *   E1  EXR write:   one scanline part, channels A,B,G,R (the file's alphabetical order),
 *                    ZIP compression (lossless, 16 lines per chunk), HALF (by I3) or FLOAT;
 *                    u8 images are converted by I2 first. Data and display window (0,0)-(w-1,h-1).
 *   E2  EXR read:    part 0, scanline storage only (tiled/deep -> CVR_ERR_UNSUPPORTED); the data
 *                    window gives the size (display window ignored); channels R,G,B,A by exact name,
 *                    of type HALF, FLOAT or UINT (converted to float by OpenEXR). Missing A -> 1.
 *                    Missing any of R,G,B: if a Y channel exists, R=G=B=Y, else CVR_ERR_UNSUPPORTED.
 *                    Subsampled channels -> CVR_ERR_UNSUPPORTED. Other channels are ignored.
 *                    A short file is CVR_ERR_TRUNCATED, found by walking the header, the offset
 *                    table and each chunk leader before OpenEXR parses the data.
 *   L1  Limits:      width, height <= CVR_IMAGE_MAX_DIM and width*height <= CVR_IMAGE_MAX_PIXELS,
 *                    else CVR_ERR_DIMS (checked before any pixel allocation when reading).
 * @endcode */
#ifndef CVR_IMAGE_H
#define CVR_IMAGE_H

#include "cvr/status.h"
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** The type of an image's channels. */
typedef enum cvr_pixel_type {
    CVR_PIXEL_U8 = 0,  /**< 8-bit per channel; value v means v/255 */
    CVR_PIXEL_F32 = 1  /**< 32-bit float per channel */
} cvr_pixel_type;

/** An RGBA image, top row first, 4 interleaved channels, no row padding; exactly one of u8 and
 * f32 holds the pixels. */
typedef struct cvr_image {
    /** @{ */
    int width, height;   /**< size in pixels */
    /** @} */
    cvr_pixel_type type; /**< which of u8 and f32 holds the pixels */
    uint8_t *u8;   /**< width*height*4 bytes when type == CVR_PIXEL_U8, else NULL */
    float *f32;    /**< width*height*4 floats when type == CVR_PIXEL_F32, else NULL */
} cvr_image;

#define CVR_IMAGE_MAX_DIM 65535                /**< largest width or height (rule L1) */
#define CVR_IMAGE_MAX_PIXELS ((size_t)1 << 27) /**< largest width * height (rule L1) */

/** Allocate a zeroed image (frees nothing; call cvr_image_free on it later). */
cvr_status cvr_image_alloc(cvr_ctx *ctx, cvr_image *img, int width, int height, cvr_pixel_type type);
/** Free an image's pixels and zero it; accepts NULL and zeroed images. */
void cvr_image_free(cvr_image *img); /* accepts NULL and zeroed images */

/** Convert (or copy, when the type is the same) `in` into a newly allocated `out` of `type`,
 * by rules I1 / I2. `out` must not alias `in`; on failure `out` is zeroed. */
cvr_status cvr_image_convert(cvr_ctx *ctx, const cvr_image *in, cvr_pixel_type type, cvr_image *out);

/** Channel c (0..3 = R,G,B,A) of pixel (x, y) (y = 0 is the top row) as a double in file units:
 * u8 v gives v/255.0, f32 gives the float. No bounds check beyond the caller's. */
double cvr_image_value(const cvr_image *img, int x, int y, int c);

/** A float as an IEEE 754 half (binary16) by rule I3: round to nearest, ties to even. */
uint16_t cvr_half_from_float(float f);
/** A half as a float (exact; rule I3). */
float cvr_half_to_float(uint16_t h);

/** Write by extension (case-insensitive): ".png" -> 8-bit RGBA PNG (f32 by rule I1),
 * ".exr" -> FLOAT RGBA EXR (u8 by rule I2). Other extensions -> CVR_ERR_ARG. */
cvr_status cvr_image_write(cvr_ctx *ctx, const char *path, const cvr_image *img);
/** Write a PNG by rule P3: channels 4 (RGBA) or 3 (RGB, alpha dropped). */
cvr_status cvr_image_write_png(cvr_ctx *ctx, const char *path, const cvr_image *img, int channels /*3 or 4*/);
/** Write an EXR by rule E1: half 0 for FLOAT channels, 1 for HALF. */
cvr_status cvr_image_write_exr(cvr_ctx *ctx, const char *path, const cvr_image *img, int half /*0 float, 1 half*/);

/** Encode a PNG into a malloc'd buffer (*out, *size; release with free()); the rules of
 * cvr_image_write_png. */
cvr_status cvr_image_encode_png(cvr_ctx *ctx, const cvr_image *img, int channels, unsigned char **out, size_t *size);
/** Encode an EXR into a malloc'd buffer (*out, *size; release with free()); the rules of
 * cvr_image_write_exr. */
cvr_status cvr_image_encode_exr(cvr_ctx *ctx, const cvr_image *img, int half, unsigned char **out, size_t *size);

/** Read a PNG (-> u8 RGBA, rules P1, P2) or an EXR (-> f32 RGBA, rule E2), chosen by the magic
 * bytes. `out` is overwritten (not freed first); on failure it is zeroed.
 * Errors: CVR_ERR_IO (cannot open/read), CVR_ERR_FORMAT (neither PNG nor EXR magic, bad layout),
 * CVR_ERR_TRUNCATED (the data ends early), CVR_ERR_LIB (libpng/OpenEXR rejected the data, e.g.
 * a CRC or decompression error), CVR_ERR_UNSUPPORTED, CVR_ERR_DIMS, CVR_ERR_NOMEM, CVR_ERR_LIMIT
 * (the file or buffer over max_file_bytes, the header's width x height over max_pixels, checked
 * before decoding; cvr/limits.h). cvr_image_alloc checks max_pixels too. */
cvr_status cvr_image_read(cvr_ctx *ctx, const char *path, cvr_image *out);
/** The same from memory; `name` (may be NULL) is used in error messages. */
cvr_status cvr_image_read_mem(cvr_ctx *ctx, const void *data, size_t size, const char *name, cvr_image *out);

#ifdef __cplusplus
}
#endif
#endif
