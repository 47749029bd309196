/* image_internal.h — private glue of the image stage: the buffer helpers of image_buffer.c that
 * the PNG / EXR codecs (png_io.c, exr_io.c) use, and the codecs' entry points that the file
 * functions (image_io.c) call. Calls go one way: image_io -> codecs -> image_buffer. Not installed. */
#ifndef CVR_IMAGE_INTERNAL_H
#define CVR_IMAGE_INTERNAL_H
#include "cvr/image.h"
#include <stddef.h>

/* A growable byte buffer used by the encoders. */
typedef struct cvr__buf {
    unsigned char *data;
    size_t len, cap;
    int failed; /* an allocation failed */
} cvr__buf;
/* Write n bytes at offset off (growing, zero-filling any gap); returns 0 on success. */
int cvr__buf_put(cvr__buf *b, size_t off, const void *src, size_t n);

/* L1: 1 when w x h is within CVR_IMAGE_MAX_DIM / CVR_IMAGE_MAX_PIXELS. */
int cvr__image_dims_ok(long long w, long long h);
/* 1 when img is a usable image: positive size and the buffer of its type present. */
int cvr__image_valid(const cvr_image *img);

/* Codecs. `name` labels error messages (never NULL here). */
int cvr__is_png(const unsigned char *d, size_t n);
int cvr__is_exr(const unsigned char *d, size_t n);
cvr_status cvr__png_decode(cvr_ctx *ctx, const unsigned char *d, size_t n, const char *name, cvr_image *out);
cvr_status cvr__exr_decode(cvr_ctx *ctx, const unsigned char *d, size_t n, const char *name, cvr_image *out);
cvr_status cvr__png_encode(cvr_ctx *ctx, const cvr_image *img, int channels, const char *name, cvr__buf *out);
cvr_status cvr__exr_encode(cvr_ctx *ctx, const cvr_image *img, int half, const char *name, cvr__buf *out);
#endif
