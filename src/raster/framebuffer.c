/* framebuffer.c — the VGX RGBA framebuffer (8 bits per channel) and its float32 shadow buffer
 * (paper §2: all methods composite into an 8-bit RGBA frame buffer). Create, clear, read back,
 * copy out as a top-row-first cvr_image. Omits: depth, stencil and accumulation buffers. */
#include "raster_internal.h"
#include "core/ctx_internal.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

cvr_status cvr_fb_create(cvr_ctx *ctx, int width, int height, cvr_fb_mode mode, cvr_fb **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "framebuffer: NULL output pointer");
    *out = NULL;
    if (mode != CVR_FB_U8 && mode != CVR_FB_F32 && mode != CVR_FB_BOTH)
        return cvr__error(ctx, CVR_ERR_ARG, "framebuffer: unknown mode %d", (int)mode);
    if (width < 1 || height < 1 || width > CVR__FB_MAX || height > CVR__FB_MAX)
        return cvr__error(ctx, CVR_ERR_DIMS, "framebuffer: size %dx%d outside 1..%d", width, height, CVR__FB_MAX);
    cvr_status s = cvr__limit(ctx, CVR__LIM_PIXELS, (uint64_t)width * (uint64_t)height, "framebuffer");
    if (s != CVR_OK) return s;
    cvr_fb *fb = calloc(1, sizeof *fb);
    if (!fb) return cvr__error(ctx, CVR_ERR_NOMEM, "framebuffer: out of memory");
    size_t n = (size_t)width * (size_t)height * 4;
    fb->w = width;
    fb->h = height;
    fb->mode = mode;
    if (mode & CVR_FB_U8) fb->u8 = calloc(n, 1);
    if (mode & CVR_FB_F32) fb->f32 = calloc(n, sizeof(float));
    if (((mode & CVR_FB_U8) && !fb->u8) || ((mode & CVR_FB_F32) && !fb->f32)) {
        cvr_fb_destroy(fb);
        return cvr__error(ctx, CVR_ERR_NOMEM, "framebuffer: out of memory for %dx%d", width, height);
    }
    *out = fb;
    return CVR_OK;
}

void cvr_fb_destroy(cvr_fb *fb)
{
    if (!fb) return;
    free(fb->u8);
    free(fb->f32);
    free(fb);
}

void cvr_fb_size(const cvr_fb *fb, int *width, int *height)
{
    if (width) *width = fb ? fb->w : 0;
    if (height) *height = fb ? fb->h : 0;
}

cvr_fb_mode cvr_fb_get_mode(const cvr_fb *fb) { return fb ? fb->mode : (cvr_fb_mode)0; }

/* R5 (cvr__quant8 in raster_internal.h) for the 8-bit clear value; float: clamped. */
static float clamp01(float c)
{
    if (!(c >= 0.0f)) return 0.0f;
    return c > 1.0f ? 1.0f : c;
}

void cvr_fb_clear(cvr_fb *fb, float r, float g, float b, float a)
{
    if (!fb) return;
    float cf[4] = {clamp01(r), clamp01(g), clamp01(b), clamp01(a)};
    size_t n = (size_t)fb->w * (size_t)fb->h;
    if (fb->u8) {
        uint8_t c8[4] = {cvr__quant8(r), cvr__quant8(g), cvr__quant8(b), cvr__quant8(a)};
        for (size_t i = 0; i < n; i++) memcpy(fb->u8 + 4 * i, c8, 4);
    }
    if (fb->f32)
        for (size_t i = 0; i < n; i++) memcpy(fb->f32 + 4 * i, cf, sizeof cf);
}

const uint8_t *cvr_fb_u8(const cvr_fb *fb) { return fb ? fb->u8 : NULL; }
const float *cvr_fb_f32(const cvr_fb *fb) { return fb ? fb->f32 : NULL; }

cvr_status cvr_fb_to_image(cvr_ctx *ctx, const cvr_fb *fb, cvr_pixel_type which, cvr_image *img)
{
    if (!fb || !img) return cvr__error(ctx, CVR_ERR_ARG, "framebuffer: NULL argument to cvr_fb_to_image");
    if (which != CVR_PIXEL_U8 && which != CVR_PIXEL_F32)
        return cvr__error(ctx, CVR_ERR_ARG, "framebuffer: unknown pixel type %d", (int)which);
    if ((which == CVR_PIXEL_U8 && !fb->u8) || (which == CVR_PIXEL_F32 && !fb->f32))
        return cvr__error(ctx, CVR_ERR_MISMATCH, "framebuffer: no %s buffer in this framebuffer",
                          which == CVR_PIXEL_U8 ? "8-bit" : "float");
    cvr_status s = cvr_image_alloc(ctx, img, fb->w, fb->h, which);
    if (s != CVR_OK) return s;
    size_t row = (size_t)fb->w * 4;
    for (int j = 0; j < fb->h; j++) { /* image row 0 is the top: framebuffer row h-1 */
        size_t src = (size_t)(fb->h - 1 - j) * row, dst = (size_t)j * row;
        if (which == CVR_PIXEL_U8) memcpy(img->u8 + dst, fb->u8 + src, row);
        else memcpy(img->f32 + dst, fb->f32 + src, row * sizeof(float));
    }
    return CVR_OK;
}
