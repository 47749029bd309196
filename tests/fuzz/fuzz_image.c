/* fuzz_image.c — libFuzzer harness: cvr_image_read_mem (cvr/image.h) of PNG and EXR bytes (picked
 * by the magic, so one harness covers both). Input: the file bytes. Contract: see harness.h; the
 * output image starts as garbage and must be overwritten: zeroed on failure; on success a PNG
 * gives a u8 image and an EXR an f32 one, its size in bounds and within the pixel limit, every
 * pixel readable. Small images are encoded again (PNG from u8, FLOAT EXR from f32) and read
 * back: the pixels must come back the same (bit for bit; NaN stays NaN). */
#include "harness.h"

static void fz_image_roundtrip(cvr_ctx *ctx, const cvr_image *img)
{
    unsigned char *buf = NULL;
    size_t len = 0;
    cvr_status st;
    cvr_ctx_clear(ctx);
    if (img->type == CVR_PIXEL_U8)
        st = cvr_image_encode_png(ctx, img, 4, &buf, &len);
    else
        st = cvr_image_encode_exr(ctx, img, 0, &buf, &len);
    if (!fz_status(ctx, st, "cvr_image_encode")) {
        FZ_CHECK(st != CVR_ERR_ARG && st != CVR_ERR_DIMS, "a read image could not be encoded");
        return;
    }
    FZ_CHECK(buf != NULL && len > 0, "encoder gave no bytes");
    cvr_image back;
    memset(&back, 0xa5, sizeof back);
    cvr_ctx_clear(ctx);
    st = cvr_image_read_mem(ctx, buf, len, "roundtrip", &back);
    FZ_CHECK(fz_status(ctx, st, "cvr_image_read_mem (round trip)"), "an encoded image does not read back");
    FZ_CHECK(back.width == img->width && back.height == img->height && back.type == img->type, "round-trip size");
    size_t n = 4 * (size_t)img->width * (size_t)img->height;
    if (img->type == CVR_PIXEL_U8) {
        FZ_CHECK(memcmp(back.u8, img->u8, n) == 0, "PNG round trip changed pixels");
    } else {
        size_t bad = 0;
        for (size_t i = 0; i < n; i++) {
            float a = img->f32[i], b = back.f32[i];
            bad += !((isnan(a) && isnan(b)) || memcmp(&a, &b, sizeof a) == 0);
        }
        FZ_CHECK(bad == 0, "EXR round trip changed pixels"); /* (E3: ZIP chunks no smaller are raw) */
    }
    cvr_image_free(&back);
    free(buf);
}

int cvr_fuzz_image(const uint8_t *data, size_t size)
{
    cvr_ctx *ctx = fz_ctx();
    cvr_image img;
    memset(&img, 0xa5, sizeof img); /* garbage: the call must overwrite it */
    cvr_status st = cvr_image_read_mem(ctx, data, size, "fuzz.img", &img);
    if (!fz_status(ctx, st, "cvr_image_read_mem")) {
        fz_check_image_zeroed(&img, "cvr_image_read_mem");
    } else {
        int png = size >= 8 && data[0] == 0x89 && data[1] == 'P';
        fz_check_image(&img, 0, "cvr_image_read_mem");
        FZ_CHECK(img.type == (png ? CVR_PIXEL_U8 : CVR_PIXEL_F32), "PNG -> u8, EXR -> f32");
        if ((size_t)img.width * (size_t)img.height <= 1024) fz_image_roundtrip(ctx, &img);
        cvr_image_free(&img);
        FZ_CHECK(img.u8 == NULL && img.f32 == NULL, "cvr_image_free leaves the pointers");
    }
    cvr_ctx_destroy(ctx);
    return 0;
}

#ifndef CVR_FUZZ_NO_MAIN
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) { return cvr_fuzz_image(data, size); }
#endif
