/* image.c — in-memory images (placeholder until the image module lands). */
#include "cvr/image.h"
#include "ctx_internal.h"
#include <stdlib.h>
#include <string.h>
cvr_status cvr_image_alloc(cvr_ctx *ctx, cvr_image *img, int width, int height, cvr_pixel_type type)
{
    if (!img || width <= 0 || height <= 0) return cvr__error(ctx, CVR_ERR_ARG, "image: bad size %dx%d", width, height);
    memset(img, 0, sizeof *img);
    size_t n = (size_t)width * (size_t)height * 4;
    if (type == CVR_PIXEL_U8) img->u8 = calloc(n, 1); else img->f32 = calloc(n, sizeof(float));
    if (!img->u8 && !img->f32) return cvr__error(ctx, CVR_ERR_NOMEM, "image: out of memory");
    img->width = width; img->height = height; img->type = type;
    return CVR_OK;
}
void cvr_image_free(cvr_image *img) { if (!img) return; free(img->u8); free(img->f32); memset(img, 0, sizeof *img); }
