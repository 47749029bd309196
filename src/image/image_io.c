/* image_io.c — the image file entry points: read and write PNG or EXR, picked by extension or
 * magic bytes, to files or memory. Supports the paper's 8-bit framebuffer output and float
 * "shadow" images. Uses the codecs (png_io.c, exr_io.c) and image_buffer.c; nothing below it in
 * the image stage calls back. */
#include "cvr/image.h"
#include "core/ctx_internal.h"
#include "core/file_write.h"
#include "image_internal.h"
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static const char *ext_of(const char *path)
{
    const char *slash = strrchr(path, '/');
    const char *dot = strrchr(path, '.');
    return (dot && (!slash || dot > slash)) ? dot : "";
}

static int ext_is(const char *e, const char *want)
{
    for (; *e && *want; e++, want++) {
        char c = *e;
        if (c >= 'A' && c <= 'Z') c = (char)(c - 'A' + 'a');
        if (c != *want) return 0;
    }
    return *e == '\0' && *want == '\0';
}

/* Every image file goes through the safe writer (core/file_write.c): an existing file survives
 * a failed write byte for byte; a device or a pipe is written directly. */
static cvr_status write_file(cvr_ctx *ctx, const char *path, const cvr__buf *b)
{
    return cvr__write_file(ctx, path, b->data, b->len);
}

static cvr_status encode_check(cvr_ctx *ctx, const cvr_image *img, unsigned char **out, size_t *size)
{
    if (out) *out = NULL;
    if (size) *size = 0;
    if (!out || !size) return cvr__error(ctx, CVR_ERR_ARG, "image encode: NULL output");
    if (!cvr__image_valid(img)) return cvr__error(ctx, CVR_ERR_ARG, "image encode: invalid image");
    return CVR_OK;
}

cvr_status cvr_image_encode_png(cvr_ctx *ctx, const cvr_image *img, int channels, unsigned char **out, size_t *size)
{
    cvr_status s = encode_check(ctx, img, out, size);
    if (s != CVR_OK) return s;
    cvr__buf b = {0};
    s = cvr__png_encode(ctx, img, channels, "png", &b);
    if (s != CVR_OK) { free(b.data); return s; }
    *out = b.data;
    *size = b.len;
    return CVR_OK;
}

cvr_status cvr_image_encode_exr(cvr_ctx *ctx, const cvr_image *img, int half, unsigned char **out, size_t *size)
{
    cvr_status s = encode_check(ctx, img, out, size);
    if (s != CVR_OK) return s;
    cvr__buf b = {0};
    s = cvr__exr_encode(ctx, img, half, "exr", &b);
    if (s != CVR_OK) { free(b.data); return s; }
    *out = b.data;
    *size = b.len;
    return CVR_OK;
}

cvr_status cvr_image_write_png(cvr_ctx *ctx, const char *path, const cvr_image *img, int channels)
{
    if (!path) return cvr__error(ctx, CVR_ERR_ARG, "image write: NULL path");
    if (!cvr__image_valid(img)) return cvr__error(ctx, CVR_ERR_ARG, "%s: invalid image", path);
    cvr__buf b = {0};
    cvr_status s = cvr__png_encode(ctx, img, channels, path, &b);
    if (s == CVR_OK) s = write_file(ctx, path, &b);
    free(b.data);
    return s;
}

cvr_status cvr_image_write_exr(cvr_ctx *ctx, const char *path, const cvr_image *img, int half)
{
    if (!path) return cvr__error(ctx, CVR_ERR_ARG, "image write: NULL path");
    if (!cvr__image_valid(img)) return cvr__error(ctx, CVR_ERR_ARG, "%s: invalid image", path);
    cvr__buf b = {0};
    cvr_status s = cvr__exr_encode(ctx, img, half, path, &b);
    if (s == CVR_OK) s = write_file(ctx, path, &b);
    free(b.data);
    return s;
}

cvr_status cvr_image_write(cvr_ctx *ctx, const char *path, const cvr_image *img)
{
    if (!path) return cvr__error(ctx, CVR_ERR_ARG, "image write: NULL path");
    const char *e = ext_of(path);
    if (ext_is(e, ".png")) return cvr_image_write_png(ctx, path, img, 4);
    if (ext_is(e, ".exr")) return cvr_image_write_exr(ctx, path, img, 0);
    return cvr__error(ctx, CVR_ERR_ARG, "%s: unknown image extension '%s' (use .png or .exr)", path, e);
}

cvr_status cvr_image_read_mem(cvr_ctx *ctx, const void *data, size_t size, const char *name, cvr_image *out)
{
    if (!name) name = "image";
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "%s: NULL output image", name);
    memset(out, 0, sizeof *out);
    if (!data && size) return cvr__error(ctx, CVR_ERR_ARG, "%s: NULL data", name);
    cvr_status s = cvr__limit(ctx, CVR__LIM_FILE_BYTES, (uint64_t)size, name);
    if (s != CVR_OK) return s;
    const unsigned char *d = data;
    if (cvr__is_png(d, size)) return cvr__png_decode(ctx, d, size, name, out);
    if (cvr__is_exr(d, size)) return cvr__exr_decode(ctx, d, size, name, out);
    if (size == 0) return cvr__error(ctx, CVR_ERR_TRUNCATED, "%s: empty file (0 bytes)", name);
    return cvr__error(ctx, CVR_ERR_FORMAT, "%s: not a PNG or OpenEXR file (unrecognised signature)", name);
}

cvr_status cvr_image_read(cvr_ctx *ctx, const char *path, cvr_image *out)
{
    if (out) memset(out, 0, sizeof *out);
    if (!path || !out) return cvr__error(ctx, CVR_ERR_ARG, "image read: NULL argument");
    unsigned char *data;
    size_t len;
    cvr_status s = cvr__read_file(ctx, path, 0, NULL, &data, &len);
    if (s != CVR_OK) return s;
    s = cvr_image_read_mem(ctx, data, len, path, out);
    free(data);
    return s;
}
