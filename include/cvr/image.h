/* cvr/image.h — in-memory RGBA images, PNG (libpng) and OpenEXR (OpenEXRCore) files,
 * image metrics (RMSE, PSNR, max/mean abs error, threshold counts, SSIM) and error heatmaps.
 * Images are stored top row first (as files are); 4 channels RGBA. */
#ifndef CVR_IMAGE_H
#define CVR_IMAGE_H

#include "cvr/status.h"
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum cvr_pixel_type {
    CVR_PIXEL_U8 = 0,  /* 8-bit per channel; value v means v/255 */
    CVR_PIXEL_F32 = 1  /* 32-bit float per channel */
} cvr_pixel_type;

typedef struct cvr_image {
    int width, height;
    cvr_pixel_type type;
    uint8_t *u8;   /* width*height*4 bytes when type == CVR_PIXEL_U8, else NULL */
    float *f32;    /* width*height*4 floats when type == CVR_PIXEL_F32, else NULL */
} cvr_image;

/* Allocate a zeroed image (frees nothing; call cvr_image_free on it later). */
cvr_status cvr_image_alloc(cvr_ctx *ctx, cvr_image *img, int width, int height, cvr_pixel_type type);
void cvr_image_free(cvr_image *img); /* accepts NULL and zeroed images */

#ifdef __cplusplus
}
#endif
#endif
