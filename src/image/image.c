/* image.c — in-memory RGBA images: allocation, u8 <-> f32 and half conversions (rules I1-I3
 * in cvr/image.h), and the file entry points that pick PNG or EXR by extension or magic bytes.
 * Supports the paper's 8-bit framebuffer output (sec. 5) and float "shadow" images.
 * Omits colour management (values are taken as stored). */
#include "cvr/image.h"
#include "core/ctx_internal.h"
#include "image_internal.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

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

int cvr__image_dims_ok(long long w, long long h)
{
    /* L1: per-side and total-pixel limits, so corrupt headers cannot request huge buffers. */
    if (w <= 0 || h <= 0 || w > CVR_IMAGE_MAX_DIM || h > CVR_IMAGE_MAX_DIM) return 0;
    return (unsigned long long)w * (unsigned long long)h <= (unsigned long long)CVR_IMAGE_MAX_PIXELS;
}

static int image_valid(const cvr_image *img)
{
    if (!img || img->width <= 0 || img->height <= 0) return 0;
    if (img->type == CVR_PIXEL_U8) return img->u8 != NULL;
    if (img->type == CVR_PIXEL_F32) return img->f32 != NULL;
    return 0;
}

/* I1: exact round-half-up of clamp(v,0,1)*255; a float times 255 is exact in double. */
static uint8_t f32_to_u8(float v)
{
    if (!(v > 0.0f)) return 0; /* also NaN */
    if (v >= 1.0f) return 255;
    return (uint8_t)floor((double)v * 255.0 + 0.5);
}

double cvr_image_value(const cvr_image *img, int x, int y, int c)
{
    size_t i = ((size_t)y * (size_t)img->width + (size_t)x) * 4 + (size_t)c;
    return img->type == CVR_PIXEL_U8 ? img->u8[i] / 255.0 : (double)img->f32[i];
}

cvr_status cvr_image_convert(cvr_ctx *ctx, const cvr_image *in, cvr_pixel_type type, cvr_image *out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "image convert: NULL output");
    if (!image_valid(in) || (type != CVR_PIXEL_U8 && type != CVR_PIXEL_F32) || out == in) {
        memset(out, 0, sizeof *out);
        return cvr__error(ctx, CVR_ERR_ARG, "image convert: invalid input image or type");
    }
    cvr_status s = cvr_image_alloc(ctx, out, in->width, in->height, type);
    if (s != CVR_OK) { memset(out, 0, sizeof *out); return s; }
    size_t n = (size_t)in->width * (size_t)in->height * 4;
    if (in->type == type) {
        if (type == CVR_PIXEL_U8) memcpy(out->u8, in->u8, n);
        else memcpy(out->f32, in->f32, n * sizeof(float));
    } else if (type == CVR_PIXEL_U8) {
        for (size_t i = 0; i < n; i++) out->u8[i] = f32_to_u8(in->f32[i]);
    } else {
        /* I2: correctly rounded float division. */
        for (size_t i = 0; i < n; i++) out->f32[i] = (float)in->u8[i] / 255.0f;
    }
    return CVR_OK;
}

/* I3: binary32 -> binary16, round to nearest even, on the bit patterns. */
uint16_t cvr_half_from_float(float f)
{
    uint32_t x;
    memcpy(&x, &f, sizeof x);
    uint16_t sign = (uint16_t)((x >> 16) & 0x8000u);
    uint32_t ax = x & 0x7fffffffu;
    if (ax >= 0x7f800000u) { /* inf or NaN */
        if (ax == 0x7f800000u) return (uint16_t)(sign | 0x7c00u);
        return (uint16_t)(sign | 0x7e00u | ((ax >> 13) & 0x3ffu));
    }
    if (ax >= 0x477ff000u) return (uint16_t)(sign | 0x7c00u); /* >= 65520 rounds to inf */
    if (ax < 0x38800000u) {                                   /* below 2^-14: subnormal half */
        if (ax < 0x33000000u) return sign;                    /* <= 2^-25 rounds to zero */
        uint32_t e = ax >> 23;                                /* 102..112 */
        uint32_t m = (ax & 0x7fffffu) | 0x800000u;
        uint32_t shift = 126u - e;                            /* 14..24 */
        uint32_t q = m >> shift;
        uint32_t rem = m & ((1u << shift) - 1u);
        uint32_t halfway = 1u << (shift - 1u);
        if (rem > halfway || (rem == halfway && (q & 1u))) q++;
        return (uint16_t)(sign | q);
    }
    uint32_t q = (ax >> 13) - (112u << 10); /* rebias exponent 127 -> 15 */
    uint32_t rem = ax & 0x1fffu;
    if (rem > 0x1000u || (rem == 0x1000u && (q & 1u))) q++; /* carry may roll into the exponent */
    return (uint16_t)(sign | q);
}

float cvr_half_to_float(uint16_t h)
{
    uint32_t sign = (uint32_t)(h & 0x8000u) << 16;
    uint32_t e = (h >> 10) & 0x1fu, m = h & 0x3ffu, x;
    if (e == 0x1fu) x = sign | 0x7f800000u | (m << 13);
    else if (e != 0) x = sign | ((e + 112u) << 23) | (m << 13);
    else if (m == 0) x = sign;
    else { /* subnormal: normalise */
        e = 113;
        while (!(m & 0x400u)) { m <<= 1; e--; }
        x = sign | (e << 23) | ((m & 0x3ffu) << 13);
    }
    float f;
    memcpy(&f, &x, sizeof f);
    return f;
}

int cvr__buf_put(cvr__buf *b, size_t off, const void *src, size_t n)
{
    size_t end;
    if (b->failed || !cvr__add_size(off, n, &end)) { b->failed = 1; return -1; }
    if (end > b->cap) {
        size_t cap = b->cap ? b->cap : 4096;
        while (cap < end) {
            if (cap > ((size_t)-1) / 2) { b->failed = 1; return -1; }
            cap *= 2;
        }
        unsigned char *p = realloc(b->data, cap);
        if (!p) { b->failed = 1; return -1; }
        b->data = p;
        b->cap = cap;
    }
    if (off > b->len) memset(b->data + b->len, 0, off - b->len);
    if (n) memcpy(b->data + off, src, n);
    if (end > b->len) b->len = end;
    return 0;
}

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

static cvr_status write_file(cvr_ctx *ctx, const char *path, const cvr__buf *b)
{
    FILE *f = fopen(path, "wb");
    if (!f) return cvr__error(ctx, CVR_ERR_IO, "%s: cannot open for writing: %s", path, cvr__strerror(errno, (char[128]){0}, 128));
    size_t w = fwrite(b->data, 1, b->len, f);
    int err = (w != b->len) ? errno : 0;
    struct stat sb;
    int regular = fstat(fileno(f), &sb) == 0 && S_ISREG(sb.st_mode);
    if (fclose(f) != 0 && !err) err = errno ? errno : EIO;
    if (w != b->len || err) {
        /* a truncated image is not left behind; devices and pipes are not touched */
        if (regular) remove(path);
        return cvr__error(ctx, CVR_ERR_IO, "%s: write failed after %zu of %zu bytes: %s", path, w, b->len,
                          cvr__strerror(err ? err : EIO, (char[128]){0}, 128));
    }
    return CVR_OK;
}

static cvr_status encode_check(cvr_ctx *ctx, const cvr_image *img, unsigned char **out, size_t *size)
{
    if (out) *out = NULL;
    if (size) *size = 0;
    if (!out || !size) return cvr__error(ctx, CVR_ERR_ARG, "image encode: NULL output");
    if (!image_valid(img)) return cvr__error(ctx, CVR_ERR_ARG, "image encode: invalid image");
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
    if (!image_valid(img)) return cvr__error(ctx, CVR_ERR_ARG, "%s: invalid image", path);
    cvr__buf b = {0};
    cvr_status s = cvr__png_encode(ctx, img, channels, path, &b);
    if (s == CVR_OK) s = write_file(ctx, path, &b);
    free(b.data);
    return s;
}

cvr_status cvr_image_write_exr(cvr_ctx *ctx, const char *path, const cvr_image *img, int half)
{
    if (!path) return cvr__error(ctx, CVR_ERR_ARG, "image write: NULL path");
    if (!image_valid(img)) return cvr__error(ctx, CVR_ERR_ARG, "%s: invalid image", path);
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
    FILE *f = fopen(path, "rb");
    if (!f) return cvr__error(ctx, CVR_ERR_IO, "%s: cannot open: %s", path, cvr__strerror(errno, (char[128]){0}, 128));
    cvr__buf b = {0};
    unsigned char tmp[65536];
    size_t got;
    while ((got = fread(tmp, 1, sizeof tmp, f)) > 0)
        if (cvr__buf_put(&b, b.len, tmp, got) != 0) break;
    int rerr = ferror(f);
    fclose(f);
    if (b.failed) { free(b.data); return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory reading the file", path); }
    if (rerr) { free(b.data); return cvr__error(ctx, CVR_ERR_IO, "%s: read error", path); }
    cvr_status s = cvr_image_read_mem(ctx, b.data, b.len, path, out);
    free(b.data);
    return s;
}
