/* fuzz_scene.c — libFuzzer harness: raster scene text through cvr_raster_script_run
 * (cvr/raster_script.h), one thread. Input: [mode byte] then the scene text (a NUL is added):
 * mode % 3 picks CVR_FB_U8, CVR_FB_F32 or CVR_FB_BOTH. Contract: see harness.h; on success a
 * framebuffer of the mode asked, its size within 1..CVR_SCRIPT_MAX_SIZE and the pixel limit,
 * float pixels in [0, 1] (R15 clamps), the counters consistent and within the primitive limit,
 * and cvr_fb_to_image giving the same size. The pixel limit is 64 x 64 here (clearing and
 * filling bigger framebuffers dominated the time of a run): a scene without a `size` line (256 x
 * 256) fails with CVR_ERR_LIMIT. */
#include "harness.h"

#define FZ_SCENE_MAX_PIXELS ((uint64_t)1 << 12)

static void fz_scene_image(cvr_ctx *ctx, const cvr_fb *fb, cvr_pixel_type type, int w, int h)
{
    cvr_image img;
    memset(&img, 0, sizeof img);
    cvr_ctx_clear(ctx);
    cvr_status st = cvr_fb_to_image(ctx, fb, type, &img);
    if (!fz_status(ctx, st, "cvr_fb_to_image")) return;
    FZ_CHECK(img.width == w && img.height == h && img.type == type, "cvr_fb_to_image size or type");
    fz_check_image(&img, 1, "cvr_fb_to_image");
    cvr_image_free(&img);
}

int cvr_fuzz_scene(const uint8_t *data, size_t size)
{
    static const cvr_fb_mode modes[3] = {CVR_FB_U8, CVR_FB_F32, CVR_FB_BOTH};
    if (size < 1) return 0;
    cvr_fb_mode mode = modes[data[0] % 3];
    char *text = fz_text(data + 1, size - 1);
    cvr_ctx *ctx = fz_ctx_pixels(FZ_SCENE_MAX_PIXELS);
    cvr_fb *fb = (cvr_fb *)text; /* not NULL: the call must set it */
    cvr_raster_stats stats;
    memset(&stats, 0, sizeof stats);
    cvr_status st = cvr_raster_script_run(ctx, text, "fuzz.scene", mode, 1, &fb, &stats);
    if (!fz_status(ctx, st, "cvr_raster_script_run")) {
        FZ_CHECK(fb == NULL, "cvr_raster_script_run failed but left a framebuffer");
    } else {
        FZ_CHECK(fb != NULL, "cvr_raster_script_run succeeded without a framebuffer");
        int w = 0, h = 0;
        cvr_fb_size(fb, &w, &h);
        FZ_CHECK(w >= 1 && h >= 1 && w <= CVR_SCRIPT_MAX_SIZE && h <= CVR_SCRIPT_MAX_SIZE, "framebuffer size");
        size_t n = (size_t)w * (size_t)h;
        FZ_LIMIT(n <= FZ_SCENE_MAX_PIXELS, "framebuffer beyond the pixel limit");
        FZ_CHECK(cvr_fb_get_mode(fb) == mode, "framebuffer mode != the one asked");
        const uint8_t *u8 = cvr_fb_u8(fb);
        const float *f32 = cvr_fb_f32(fb);
        FZ_CHECK((u8 != NULL) == ((mode & CVR_FB_U8) != 0), "8-bit buffer presence");
        FZ_CHECK((f32 != NULL) == ((mode & CVR_FB_F32) != 0), "float buffer presence");
        if (u8) {
            uint64_t sum = 0;
            for (size_t i = 0; i < 4 * n; i++) sum += u8[i];
            FZ_CHECK(sum <= 255u * 4u * n, "8-bit buffer");
        }
        if (f32)
            for (size_t i = 0; i < 4 * n; i++) FZ_CHECK(f32[i] >= 0.0f && f32[i] <= 1.0f, "float pixel outside [0, 1]");
        FZ_LIMIT(stats.primitives <= FZ_MAX_PRIMITIVES, "primitives beyond the primitive limit");
        FZ_CHECK(stats.dropped <= stats.primitives, "more primitives dropped than submitted");
        FZ_CHECK((stats.lost == CVR_RASTER_NOT_COUNTED) == (mode != CVR_FB_BOTH), "lost counted without both buffers (R16b)");
        FZ_CHECK((mode != CVR_FB_BOTH || stats.lost <= stats.fragments) && stats.saturated <= stats.fragments,
                 "fragment counters");
        if (n <= 4096) {
            if (u8) fz_scene_image(ctx, fb, CVR_PIXEL_U8, w, h);
            if (f32) fz_scene_image(ctx, fb, CVR_PIXEL_F32, w, h);
        }
        cvr_fb_destroy(fb);
    }
    cvr_ctx_destroy(ctx);
    free(text);
    return 0;
}

#ifndef CVR_FUZZ_NO_MAIN
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) { return cvr_fuzz_scene(data, size); }
#endif
