/* image_buffer.c — in-memory RGBA images: allocation, u8 <-> f32 and half conversions (rules
 * I1-I3 in cvr/image.h), and the growable byte buffer the encoders write into (image_internal.h).
 * The bottom of the image stage: the codecs (png_io.c, exr_io.c) and the file entry points
 * (image_io.c) build on it. Omits colour management (values are taken as stored). */
#include "cvr/image.h"
#include "core/ctx_internal.h"
#include "image_internal.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

cvr_status cvr_image_alloc(cvr_ctx *ctx, cvr_image *img, int width, int height, cvr_pixel_type type)
{
    if (!img || width <= 0 || height <= 0) return cvr__error(ctx, CVR_ERR_ARG, "image: bad size %dx%d", width, height);
    memset(img, 0, sizeof *img);
    cvr_status s = cvr__limit(ctx, CVR__LIM_PIXELS, (uint64_t)width * (uint64_t)height, "image");
    if (s != CVR_OK) return s;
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

int cvr__image_valid(const cvr_image *img)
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
    if (!cvr__image_valid(in) || (type != CVR_PIXEL_U8 && type != CVR_PIXEL_F32) || out == in) {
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
