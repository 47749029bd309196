/* test_image_io.c — image module: u8/f32/half conversions (I1-I3), PNG and EXR round trips,
 * reading PNG colour types and bit depths (P1, P2), EXR channel rules (E2), and corrupt or
 * truncated files at every offset giving a clean error without printing. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <fcntl.h>
#include "cvr.h"
#include "support/testutil.h"

static uint32_t rng_state = 2463534242u;
static uint32_t xorshift(void)
{
    uint32_t x = rng_state;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    return rng_state = x;
}

static int fctx_setup(void **state)
{
    cvr_ctx *ctx = NULL;
    if (cvr_ctx_create(&ctx) != CVR_OK) return -1;
    *state = ctx;
    return 0;
}
static int fctx_teardown(void **state)
{
    cvr_ctx_destroy(*state);
    return 0;
}

/* An asymmetric 7x5 u8 test image, one ramp per channel. */
static void make_u8(cvr_ctx *ctx, cvr_image *img, int w, int h)
{
    assert_int_equal(cvr_image_alloc(ctx, img, w, h, CVR_PIXEL_U8), CVR_OK);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            uint8_t *p = img->u8 + ((size_t)y * (size_t)w + (size_t)x) * 4;
            p[0] = (uint8_t)(x * 37 + y * 3);
            p[1] = (uint8_t)(y * 51 + 7);
            p[2] = (uint8_t)(x * y * 13 + 200);
            p[3] = (uint8_t)(255 - x * 20 - y);
        }
}

/* Redirect stderr to a temp file; returns the saved fd. check_stderr_empty restores it. */
static int capture_stderr(char *path, size_t n)
{
    snprintf(path, n, "%s/stderr.txt", tu_tmpdir());
    fflush(stderr);
    int saved = dup(2);
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0600);
    assert_true(saved >= 0 && fd >= 0);
    dup2(fd, 2);
    close(fd);
    return saved;
}
static void check_stderr_empty(int saved, const char *path)
{
    fflush(stderr);
    dup2(saved, 2);
    close(saved);
    size_t len = 99;
    unsigned char *d = tu_read_file(path, &len);
    assert_non_null(d);
    free(d);
    assert_int_equal(len, 0);
}

/* ---- conversions ---- */

static void test_convert_rules(void **state)
{
    cvr_ctx *ctx = *state;
    cvr_image a, f, b;
    assert_int_equal(cvr_image_alloc(ctx, &a, 16, 16, CVR_PIXEL_U8), CVR_OK);
    for (int i = 0; i < 256 * 4; i++) a.u8[i] = (uint8_t)(i / 4);
    assert_int_equal(cvr_image_convert(ctx, &a, CVR_PIXEL_F32, &f), CVR_OK);
    for (int i = 0; i < 256 * 4; i++) assert_true(f.f32[i] == (float)(i / 4) / 255.0f); /* I2 */
    assert_int_equal(cvr_image_convert(ctx, &f, CVR_PIXEL_U8, &b), CVR_OK);
    assert_memory_equal(a.u8, b.u8, 256 * 4); /* I2 then I1 is the identity */
    cvr_image_free(&b);
    /* I1: round half up, clamp, NaN -> 0 */
    const float in[8] = {0.5f, 0.25f, -1.0f, 1.5f, NAN, 1.0f, 0.0f, 2.5f / 255.0f};
    const uint8_t want[8] = {128, 64, 0, 255, 0, 255, 0, 3};
    for (int i = 0; i < 8; i++) f.f32[i] = in[i];
    assert_int_equal(cvr_image_convert(ctx, &f, CVR_PIXEL_U8, &b), CVR_OK);
    for (int i = 0; i < 7; i++) assert_int_equal(b.u8[i], want[i]);
    /* 2.5/255 as a float is a hair off 2.5/255; whichever side, the rule is floor(v*255+0.5) */
    assert_int_equal(b.u8[7], (int)floor((double)(2.5f / 255.0f) * 255.0 + 0.5));
    cvr_image_free(&b);
    /* same-type convert copies */
    assert_int_equal(cvr_image_convert(ctx, &a, CVR_PIXEL_U8, &b), CVR_OK);
    assert_memory_equal(a.u8, b.u8, 256 * 4);
    cvr_image_free(&b);
    assert_int_equal(cvr_image_convert(ctx, NULL, CVR_PIXEL_U8, &b), CVR_ERR_ARG);
    assert_int_equal(cvr_image_convert(ctx, &a, (cvr_pixel_type)7, &b), CVR_ERR_ARG);
    assert_int_equal(cvr_image_alloc(ctx, &b, 0, 3, CVR_PIXEL_U8), CVR_ERR_ARG);
    assert_true(fabs(cvr_image_value(&a, 3, 0, 1) - 3.0 / 255.0) == 0.0);
    cvr_image_free(&a);
    cvr_image_free(&f);
    cvr_image_free(NULL);
}

static void test_half_rules(void **state)
{
    (void)state;
    /* I3 exact cases */
    assert_int_equal(cvr_half_from_float(1.0f), 0x3c00);
    assert_int_equal(cvr_half_from_float(-2.0f), 0xc000);
    assert_int_equal(cvr_half_from_float(1.0f + 0x1p-11f), 0x3c00);     /* tie -> even */
    assert_int_equal(cvr_half_from_float(1.0f + 3 * 0x1p-11f), 0x3c02); /* tie -> even (up) */
    assert_int_equal(cvr_half_from_float(1.0f + 0x1p-11f + 0x1p-20f), 0x3c01);
    assert_int_equal(cvr_half_from_float(65504.0f), 0x7bff);
    assert_int_equal(cvr_half_from_float(65519.0f), 0x7bff);
    assert_int_equal(cvr_half_from_float(65520.0f), 0x7c00); /* tie at the top -> inf */
    assert_int_equal(cvr_half_from_float(1e30f), 0x7c00);
    assert_int_equal(cvr_half_from_float(-INFINITY), 0xfc00);
    assert_int_equal(cvr_half_from_float(0x1p-24f), 0x0001);
    assert_int_equal(cvr_half_from_float(0x1p-25f), 0x0000);          /* tie -> even zero */
    assert_int_equal(cvr_half_from_float(0x1.8p-25f), 0x0001);
    assert_int_equal(cvr_half_from_float(3 * 0x1p-25f), 0x0002);      /* 1.5 ulp tie -> even 2 */
    assert_int_equal(cvr_half_from_float(0x1p-14f), 0x0400);          /* smallest normal */
    assert_int_equal(cvr_half_from_float(0x1.ff8p-15f), 0x03ff);      /* largest subnormal */
    assert_int_equal(cvr_half_from_float(0x1.ffcp-15f), 0x0400);      /* tie rounds up into normal */
    assert_int_equal(cvr_half_from_float(-0.0f), 0x8000);
    assert_true(isnan(cvr_half_to_float(cvr_half_from_float(NAN))));
    /* every non-NaN half survives half -> float -> half */
    for (uint32_t hb = 0; hb < 65536; hb++) {
        if ((hb & 0x7c00u) == 0x7c00u && (hb & 0x3ffu)) continue;
        assert_int_equal(cvr_half_from_float(cvr_half_to_float((uint16_t)hb)), hb);
    }
    assert_true(cvr_half_to_float(0x0001) == 0x1p-24f);
    assert_true(cvr_half_to_float(0x3555) == 0x1.554p-2f);
}

/* ---- PNG ---- */

static void test_png_roundtrip(void **state)
{
    cvr_ctx *ctx = *state;
    cvr_image a, b;
    make_u8(ctx, &a, 7, 5);
    unsigned char *buf = NULL;
    size_t n = 0;
    assert_int_equal(cvr_image_encode_png(ctx, &a, 4, &buf, &n), CVR_OK);
    assert_true(n > 8);
    assert_int_equal(cvr_image_read_mem(ctx, buf, n, "mem.png", &b), CVR_OK);
    assert_int_equal(b.type, CVR_PIXEL_U8);
    assert_int_equal(b.width, 7);
    assert_int_equal(b.height, 5);
    assert_memory_equal(a.u8, b.u8, 7 * 5 * 4);
    cvr_image_free(&b);
    free(buf);
    /* P3: RGB drops alpha; reading back gives alpha 255 */
    assert_int_equal(cvr_image_encode_png(ctx, &a, 3, &buf, &n), CVR_OK);
    assert_int_equal(cvr_image_read_mem(ctx, buf, n, "rgb.png", &b), CVR_OK);
    for (int i = 0; i < 35; i++) {
        assert_memory_equal(a.u8 + i * 4, b.u8 + i * 4, 3);
        assert_int_equal(b.u8[i * 4 + 3], 255);
    }
    cvr_image_free(&b);
    free(buf);
    assert_int_equal(cvr_image_encode_png(ctx, &a, 2, &buf, &n), CVR_ERR_ARG);
    assert_null(buf);
    /* file path: by extension, and deterministic bytes */
    char p1[512], p2[512];
    snprintf(p1, sizeof p1, "%s/rt.png", tu_tmpdir());
    snprintf(p2, sizeof p2, "%s/rt.PNG", tu_tmpdir());
    assert_int_equal(cvr_image_write(ctx, p1, &a), CVR_OK);
    assert_int_equal(cvr_image_write_png(ctx, p2, &a, 4), CVR_OK);
    size_t l1, l2;
    unsigned char *d1 = tu_read_file(p1, &l1), *d2 = tu_read_file(p2, &l2);
    assert_non_null(d1);
    assert_non_null(d2);
    assert_int_equal(l1, l2);
    assert_memory_equal(d1, d2, l1);
    free(d1);
    free(d2);
    assert_int_equal(cvr_image_read(ctx, p1, &b), CVR_OK);
    assert_memory_equal(a.u8, b.u8, 7 * 5 * 4);
    cvr_image_free(&b);
    /* f32 -> PNG goes through I1 */
    cvr_image f;
    assert_int_equal(cvr_image_alloc(ctx, &f, 2, 1, CVR_PIXEL_F32), CVR_OK);
    const float fv[8] = {0.5f, 0.25f, -3.0f, 7.0f, 1.0f, 0.0f, 0.75f, 0.1f};
    memcpy(f.f32, fv, sizeof fv);
    assert_int_equal(cvr_image_write(ctx, p1, &f), CVR_OK);
    assert_int_equal(cvr_image_read(ctx, p1, &b), CVR_OK);
    const uint8_t want[8] = {128, 64, 0, 255, 255, 0, 191, 26};
    assert_memory_equal(b.u8, want, 8);
    cvr_image_free(&b);
    cvr_image_free(&f);
    cvr_image_free(&a);
}

typedef struct mem_png {
    unsigned char *d;
    size_t n;
} mem_png;
static void test_png_write_cb(png_structp png, png_bytep src, size_t n)
{
    mem_png *m = png_get_io_ptr(png);
    m->d = realloc(m->d, m->n + n);
    memcpy(m->d + m->n, src, n);
    m->n += n;
}
static void test_png_flush_cb(png_structp png) { (void)png; }

/* Write a PNG of any colour type / depth from packed rows (test-only classic libpng writer). */
static mem_png write_test_png(int w, int h, int ct, int depth, int interlace, const unsigned char *rows, size_t rowbytes,
                              const png_color *pal, int npal, const unsigned char *trns, int ntrns, const png_color_16 *trns16)
{
    mem_png m = {0};
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png_create_info_struct(png);
    if (setjmp(png_jmpbuf(png))) fail_msg("test png writer failed");
    png_set_write_fn(png, &m, test_png_write_cb, test_png_flush_cb);
    png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, depth, ct, interlace, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    if (pal) png_set_PLTE(png, info, pal, npal);
    if (trns || trns16) png_set_tRNS(png, info, trns, ntrns, trns16);
    png_write_info(png, info);
    int passes = png_set_interlace_handling(png);
    for (int p = 0; p < passes; p++)
        for (int y = 0; y < h; y++) png_write_row(png, rows + (size_t)y * rowbytes);
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    return m;
}

static void read_test_png(cvr_ctx *ctx, mem_png m, cvr_image *out)
{
    cvr_status s = cvr_image_read_mem(ctx, m.d, m.n, "t.png", out);
    if (s != CVR_OK) fail_msg("%s: %s", cvr_status_str(s), cvr_ctx_errmsg(ctx));
    free(m.d);
}

static void test_png_color_types(void **state)
{
    cvr_ctx *ctx = *state;
    cvr_image img;
    enum { W = 5, H = 3 };
    unsigned char rows[H * W * 8];
    /* gray 8 */
    for (int i = 0; i < W * H; i++) rows[i] = (unsigned char)(i * 17);
    read_test_png(ctx, write_test_png(W, H, PNG_COLOR_TYPE_GRAY, 8, 0, rows, W, NULL, 0, NULL, 0, NULL), &img);
    for (int i = 0; i < W * H; i++) {
        const uint8_t want[4] = {(uint8_t)(i * 17), (uint8_t)(i * 17), (uint8_t)(i * 17), 255};
        assert_memory_equal(img.u8 + i * 4, want, 4);
    }
    cvr_image_free(&img);
    /* gray 1, 2, 4 bit: values scale to 0..255 by bit replication */
    for (int depth = 1; depth <= 4; depth *= 2) {
        int maxv = (1 << depth) - 1;
        size_t rb = (size_t)(W * depth + 7) / 8;
        memset(rows, 0, sizeof rows);
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                int v = (x + y) % (maxv + 1);
                int bit = x * depth;
                rows[(size_t)y * rb + (size_t)(bit / 8)] |= (unsigned char)(v << (8 - depth - bit % 8));
            }
        read_test_png(ctx, write_test_png(W, H, PNG_COLOR_TYPE_GRAY, depth, 0, rows, rb, NULL, 0, NULL, 0, NULL), &img);
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                int v = (x + y) % (maxv + 1);
                int g = v * 255 / maxv;
                const uint8_t *p = img.u8 + (y * W + x) * 4;
                assert_int_equal(p[0], g);
                assert_int_equal(p[2], g);
                assert_int_equal(p[3], 255);
            }
        cvr_image_free(&img);
    }
    /* gray 16 (P2) and gray+alpha 16 */
    const uint16_t g16[W * H] = {0, 1, 128, 129, 257, 32767, 32768, 0x8080, 0x80ff, 65534, 65535, 12345, 514, 385, 386};
    for (int i = 0; i < W * H; i++) { rows[2 * i] = (unsigned char)(g16[i] >> 8); rows[2 * i + 1] = (unsigned char)g16[i]; }
    read_test_png(ctx, write_test_png(W, H, PNG_COLOR_TYPE_GRAY, 16, 0, rows, W * 2, NULL, 0, NULL, 0, NULL), &img);
    for (int i = 0; i < W * H; i++) {
        int want = (int)floor(g16[i] * 255.0 / 65535.0 + 0.5); /* P2 */
        assert_int_equal(img.u8[i * 4], want);
        assert_int_equal(img.u8[i * 4 + 3], 255);
    }
    assert_int_equal(img.u8[4 * 4], 1);     /* 257 -> 1 exactly */
    assert_int_equal(img.u8[13 * 4], 1);    /* 385 = 1.4980 -> 1 */
    assert_int_equal(img.u8[14 * 4], 2);    /* 386 = 1.5019 -> 2 */
    cvr_image_free(&img);
    for (int i = 0; i < W * H; i++) {
        rows[4 * i] = (unsigned char)(g16[i] >> 8); rows[4 * i + 1] = (unsigned char)g16[i];
        rows[4 * i + 2] = (unsigned char)(i * 4000 >> 8); rows[4 * i + 3] = (unsigned char)(i * 4000);
    }
    read_test_png(ctx, write_test_png(W, H, PNG_COLOR_TYPE_GRAY_ALPHA, 16, 0, rows, W * 4, NULL, 0, NULL, 0, NULL), &img);
    for (int i = 0; i < W * H; i++) {
        assert_int_equal(img.u8[i * 4 + 1], (g16[i] * 255 + 32767) / 65535);
        assert_int_equal(img.u8[i * 4 + 3], (i * 4000 * 255 + 32767) / 65535);
    }
    cvr_image_free(&img);
    /* gray+alpha 8 */
    for (int i = 0; i < W * H; i++) { rows[2 * i] = (unsigned char)(i * 9); rows[2 * i + 1] = (unsigned char)(250 - i); }
    read_test_png(ctx, write_test_png(W, H, PNG_COLOR_TYPE_GRAY_ALPHA, 8, 0, rows, W * 2, NULL, 0, NULL, 0, NULL), &img);
    for (int i = 0; i < W * H; i++) {
        const uint8_t want[4] = {(uint8_t)(i * 9), (uint8_t)(i * 9), (uint8_t)(i * 9), (uint8_t)(250 - i)};
        assert_memory_equal(img.u8 + i * 4, want, 4);
    }
    cvr_image_free(&img);
    /* RGB 8 */
    for (int i = 0; i < W * H * 3; i++) rows[i] = (unsigned char)(i * 11 + 1);
    read_test_png(ctx, write_test_png(W, H, PNG_COLOR_TYPE_RGB, 8, 0, rows, W * 3, NULL, 0, NULL, 0, NULL), &img);
    for (int i = 0; i < W * H; i++) {
        assert_memory_equal(img.u8 + i * 4, rows + i * 3, 3);
        assert_int_equal(img.u8[i * 4 + 3], 255);
    }
    cvr_image_free(&img);
    /* RGB 8 with a tRNS colour key: that colour gets alpha 0 */
    png_color_16 key = {0, rows[3], rows[4], rows[5], 0};
    read_test_png(ctx, write_test_png(W, H, PNG_COLOR_TYPE_RGB, 8, 0, rows, W * 3, NULL, 0, NULL, 0, &key), &img);
    assert_int_equal(img.u8[3], 255);
    assert_int_equal(img.u8[7], 0);
    cvr_image_free(&img);
    /* RGBA 16 */
    for (int i = 0; i < W * H * 4; i++) {
        uint16_t v = (uint16_t)(i * 1111 + 7);
        rows[2 * i] = (unsigned char)(v >> 8);
        rows[2 * i + 1] = (unsigned char)v;
    }
    read_test_png(ctx, write_test_png(W, H, PNG_COLOR_TYPE_RGB_ALPHA, 16, 0, rows, W * 8, NULL, 0, NULL, 0, NULL), &img);
    for (int i = 0; i < W * H * 4; i++) assert_int_equal(img.u8[i], ((uint32_t)(uint16_t)(i * 1111 + 7) * 255 + 32767) / 65535);
    cvr_image_free(&img);
    /* palette (4-bit indices) with tRNS for the first two entries */
    png_color pal[6] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {10, 20, 30}, {200, 100, 50}, {1, 2, 3}};
    unsigned char trns[2] = {0, 128};
    size_t rb = (W * 4 + 7) / 8;
    memset(rows, 0, sizeof rows);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) rows[(size_t)y * rb + (size_t)x / 2] |= (unsigned char)(((x + 2 * y) % 6) << (x % 2 ? 0 : 4));
    read_test_png(ctx, write_test_png(W, H, PNG_COLOR_TYPE_PALETTE, 4, 0, rows, rb, pal, 6, trns, 2, NULL), &img);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            int k = (x + 2 * y) % 6;
            const uint8_t *p = img.u8 + (y * W + x) * 4;
            assert_int_equal(p[0], pal[k].red);
            assert_int_equal(p[1], pal[k].green);
            assert_int_equal(p[2], pal[k].blue);
            assert_int_equal(p[3], k < 2 ? trns[k] : 255);
        }
    cvr_image_free(&img);
    /* palette 8-bit without tRNS */
    for (int i = 0; i < W * H; i++) rows[i] = (unsigned char)(i % 6);
    read_test_png(ctx, write_test_png(W, H, PNG_COLOR_TYPE_PALETTE, 8, 0, rows, W, pal, 6, NULL, 0, NULL), &img);
    for (int i = 0; i < W * H; i++) {
        assert_int_equal(img.u8[i * 4 + 2], pal[i % 6].blue);
        assert_int_equal(img.u8[i * 4 + 3], 255);
    }
    cvr_image_free(&img);
    /* interlaced (Adam7) RGBA 8, odd size */
    enum { IW = 11, IH = 9 };
    unsigned char *big = malloc(IW * IH * 4);
    for (int i = 0; i < IW * IH * 4; i++) big[i] = (unsigned char)(xorshift() >> 24);
    read_test_png(ctx, write_test_png(IW, IH, PNG_COLOR_TYPE_RGB_ALPHA, 8, PNG_INTERLACE_ADAM7, big, IW * 4, NULL, 0, NULL, 0, NULL),
                  &img);
    assert_int_equal(img.width, IW);
    assert_memory_equal(img.u8, big, IW * IH * 4);
    cvr_image_free(&img);
    free(big);
}

/* Fix the CRC of the PNG chunk starting at byte off (length, type, data, crc). */
static void fix_crc(unsigned char *d, size_t off)
{
    uint32_t len = ((uint32_t)d[off] << 24) | ((uint32_t)d[off + 1] << 16) | ((uint32_t)d[off + 2] << 8) | d[off + 3];
    uint32_t crc = 0xffffffffu; /* CRC-32 (ISO 3309), bitwise */
    for (size_t i = 0; i < len + 4; i++) {
        crc ^= d[off + 4 + i];
        for (int k = 0; k < 8; k++) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
    }
    crc ^= 0xffffffffu;
    unsigned char *c = d + off + 8 + len;
    c[0] = (unsigned char)(crc >> 24); c[1] = (unsigned char)(crc >> 16); c[2] = (unsigned char)(crc >> 8); c[3] = (unsigned char)crc;
}

static void test_png_errors(void **state)
{
    cvr_ctx *ctx = *state;
    cvr_image a, b;
    make_u8(ctx, &a, 7, 5);
    unsigned char *buf = NULL;
    size_t n = 0;
    assert_int_equal(cvr_image_encode_png(ctx, &a, 4, &buf, &n), CVR_OK);
    char errpath[512];
    int saved = capture_stderr(errpath, sizeof errpath);
    /* truncation at every offset: a clean error with a message, never a crash or a print */
    long first_bad = -1; /* failures are asserted after stderr is restored */
    for (size_t cut = 0; cut < n && first_bad < 0; cut++) {
        cvr_ctx_clear(ctx);
        cvr_status s = cvr_image_read_mem(ctx, buf, cut, "cut.png", &b);
        if (s != CVR_ERR_TRUNCATED || !strstr(cvr_ctx_errmsg(ctx), "cut.png") || b.u8) first_bad = (long)cut;
    }
    /* flipping each byte: OK or a clean error */
    unsigned char *bad = malloc(n);
    long flip_bad = -1, flip_ok = 0;
    for (size_t i = 0; i < n; i++) {
        memcpy(bad, buf, n);
        bad[i] ^= 0x5a;
        cvr_ctx_clear(ctx);
        cvr_status s = cvr_image_read_mem(ctx, bad, n, "flip.png", &b);
        if (s == CVR_OK) { flip_ok++; cvr_image_free(&b); }
        else if (!strlen(cvr_ctx_errmsg(ctx)) || b.u8) flip_bad = (long)i;
    }
    check_stderr_empty(saved, errpath);
    assert_int_equal(first_bad, -1);
    assert_int_equal(flip_bad, -1);
    assert_true(flip_ok < (long)n / 4); /* most flips are caught (CRCs) */
    /* IDAT CRC error -> CVR_ERR_LIB naming libpng; IDAT starts after sig(8)+IHDR(25) */
    memcpy(bad, buf, n);
    assert_memory_equal(bad + 33 + 4, "IDAT", 4);
    bad[33 + 8 + 2] ^= 0xff;
    assert_int_equal(cvr_image_read_mem(ctx, bad, n, "crc.png", &b), CVR_ERR_LIB);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "crc.png: libpng:"));
    /* oversized IHDR (valid CRC) -> CVR_ERR_DIMS */
    memcpy(bad, buf, n);
    bad[16] = 0; bad[17] = 1; bad[18] = 0x11; bad[19] = 0x70; /* width 70000 */
    fix_crc(bad, 8);
    assert_int_equal(cvr_image_read_mem(ctx, bad, n, "big.png", &b), CVR_ERR_DIMS);
    /* bad signature -> CVR_ERR_FORMAT (also when short); a signature prefix -> TRUNCATED */
    assert_int_equal(cvr_image_read_mem(ctx, "GIF89a__garbage", 15, "x.gif", &b), CVR_ERR_FORMAT);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "x.gif: not a PNG or OpenEXR file"));
    assert_int_equal(cvr_image_read_mem(ctx, "GIF", 3, "x.gif", &b), CVR_ERR_FORMAT);
    assert_int_equal(cvr_image_read_mem(ctx, "\x89PN", 3, "p.png", &b), CVR_ERR_TRUNCATED);
    assert_int_equal(cvr_image_read_mem(ctx, buf, 0, "empty", &b), CVR_ERR_TRUNCATED);
    assert_int_equal(cvr_image_read_mem(ctx, NULL, 5, "null", &b), CVR_ERR_ARG);
    /* files: missing -> IO, truncated file -> TRUNCATED, bad extension / dir -> ARG / IO */
    char p[512];
    snprintf(p, sizeof p, "%s/does-not-exist.png", tu_tmpdir());
    assert_int_equal(cvr_image_read(ctx, p, &b), CVR_ERR_IO);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "does-not-exist.png"));
    assert_int_equal(cvr_image_read(ctx, tu_tmpdir(), &b), CVR_ERR_IO); /* a directory */
    snprintf(p, sizeof p, "%s/trunc.png", tu_tmpdir());
    assert_int_equal(tu_write_file(p, buf, n / 2), 0);
    assert_int_equal(cvr_image_read(ctx, p, &b), CVR_ERR_TRUNCATED);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "trunc.png"));
    snprintf(p, sizeof p, "%s/img.tiff", tu_tmpdir());
    assert_int_equal(cvr_image_write(ctx, p, &a), CVR_ERR_ARG);
    assert_int_equal(cvr_image_write(ctx, "/nonexistent-dir-cvr/x.png", &a), CVR_ERR_IO);
    assert_int_equal(cvr_image_write(ctx, "/nonexistent-dir-cvr/x.exr", &a), CVR_ERR_IO);
    assert_int_equal(cvr_image_write(ctx, NULL, &a), CVR_ERR_ARG);
    assert_int_equal(cvr_image_write_png(ctx, p, NULL, 4), CVR_ERR_ARG);
    free(bad);
    free(buf);
    cvr_image_free(&a);
}

/* ---- EXR ---- */

static void test_exr_float_roundtrip(void **state)
{
    cvr_ctx *ctx = *state;
    cvr_image f, b;
    enum { W = 13, H = 37 }; /* spans three 16-line ZIP chunks */
    assert_int_equal(cvr_image_alloc(ctx, &f, W, H, CVR_PIXEL_F32), CVR_OK);
    for (int i = 0; i < W * H * 4; i++) {
        uint32_t bits = xorshift();
        if ((bits & 0x7f800000u) == 0x7f800000u) bits &= 0xbfffffffu; /* finite */
        memcpy(&f.f32[i], &bits, 4);
    }
    f.f32[0] = -0.0f;
    f.f32[1] = 1e-45f; /* subnormal */
    unsigned char *buf = NULL;
    size_t n = 0;
    assert_int_equal(cvr_image_encode_exr(ctx, &f, 0, &buf, &n), CVR_OK);
    assert_int_equal(cvr_image_read_mem(ctx, buf, n, "mem.exr", &b), CVR_OK);
    assert_int_equal(b.type, CVR_PIXEL_F32);
    assert_int_equal(b.width, W);
    assert_int_equal(b.height, H);
    assert_memory_equal(f.f32, b.f32, sizeof(float) * W * H * 4); /* bit exact, R,G,B,A in place */
    cvr_image_free(&b);
    /* file path, by extension (.exr = float), deterministic bytes */
    char p[512];
    snprintf(p, sizeof p, "%s/rt.exr", tu_tmpdir());
    assert_int_equal(cvr_image_write(ctx, p, &f), CVR_OK);
    size_t l;
    unsigned char *d = tu_read_file(p, &l);
    assert_int_equal(l, n);
    assert_memory_equal(d, buf, n);
    free(d);
    assert_int_equal(cvr_image_read(ctx, p, &b), CVR_OK);
    assert_memory_equal(f.f32, b.f32, sizeof(float) * W * H * 4);
    cvr_image_free(&b);
    free(buf);
    assert_int_equal(cvr_image_encode_exr(ctx, &f, 2, &buf, &n), CVR_ERR_ARG);
    cvr_image_free(&f);
    /* u8 -> EXR float holds v/255 (I2); converting back gives the bytes again */
    cvr_image a, back;
    make_u8(ctx, &a, 7, 5);
    assert_int_equal(cvr_image_write(ctx, p, &a), CVR_OK);
    assert_int_equal(cvr_image_read(ctx, p, &b), CVR_OK);
    for (int i = 0; i < 7 * 5 * 4; i++) assert_true(b.f32[i] == (float)a.u8[i] / 255.0f);
    assert_int_equal(cvr_image_convert(ctx, &b, CVR_PIXEL_U8, &back), CVR_OK);
    assert_memory_equal(back.u8, a.u8, 7 * 5 * 4);
    cvr_image_free(&back);
    cvr_image_free(&b);
    cvr_image_free(&a);
}

static void test_exr_half_roundtrip(void **state)
{
    cvr_ctx *ctx = *state;
    /* every half bit pattern (NaNs replaced by 0) once: 128 x 128 x 4 samples */
    cvr_image f, b;
    assert_int_equal(cvr_image_alloc(ctx, &f, 128, 128, CVR_PIXEL_F32), CVR_OK);
    for (uint32_t hb = 0; hb < 65536; hb++) {
        int nan = (hb & 0x7c00u) == 0x7c00u && (hb & 0x3ffu);
        f.f32[hb] = nan ? 0.0f : cvr_half_to_float((uint16_t)hb);
    }
    char p[512];
    snprintf(p, sizeof p, "%s/half.exr", tu_tmpdir());
    assert_int_equal(cvr_image_write_exr(ctx, p, &f, 1), CVR_OK);
    assert_int_equal(cvr_image_read(ctx, p, &b), CVR_OK);
    assert_memory_equal(f.f32, b.f32, sizeof(float) * 65536);
    cvr_image_free(&b);
    /* non-representable values are rounded by I3 */
    f.f32[0] = 1.0f + 0x1p-11f;
    f.f32[1] = 0.1f;
    f.f32[2] = 70000.0f;
    assert_int_equal(cvr_image_write_exr(ctx, p, &f, 1), CVR_OK);
    assert_int_equal(cvr_image_read(ctx, p, &b), CVR_OK);
    assert_true(b.f32[0] == 1.0f);
    assert_true(b.f32[1] == cvr_half_to_float(cvr_half_from_float(0.1f)));
    assert_true(b.f32[1] == 0x1.998p-4f);
    assert_true(isinf(b.f32[2]));
    cvr_image_free(&b);
    cvr_image_free(&f);
}

/* Byte offset of channel name `ch` inside the chlist attribute of an encoded EXR. */
static size_t find_chlist_name(const unsigned char *d, size_t n, char ch)
{
    static const char key[] = "channels\0chlist";
    for (size_t i = 0; i + sizeof key < n; i++) {
        if (memcmp(d + i, key, sizeof key) == 0) {
            size_t q = i + sizeof key + 4; /* attribute size */
            for (int k = 0; k < 4; k++, q += 18)
                if (d[q] == (unsigned char)ch) return q;
        }
    }
    fail_msg("channel %c not found", ch);
    return 0;
}

static void test_exr_channels_and_errors(void **state)
{
    cvr_ctx *ctx = *state;
    cvr_image f, b;
    assert_int_equal(cvr_image_alloc(ctx, &f, 6, 20, CVR_PIXEL_F32), CVR_OK);
    for (int i = 0; i < 6 * 20 * 4; i++) f.f32[i] = (float)(i % 17) * 0.125f - 0.5f;
    unsigned char *buf = NULL;
    size_t n = 0;
    assert_int_equal(cvr_image_encode_exr(ctx, &f, 1, &buf, &n), CVR_OK);
    unsigned char *bad = malloc(n);
    /* rename A -> a? keep sorted: rename R -> Y (A,B,G,Y): gray from Y (the old R) */
    memcpy(bad, buf, n);
    bad[find_chlist_name(bad, n, 'R')] = 'Y';
    assert_int_equal(cvr_image_read_mem(ctx, bad, n, "y.exr", &b), CVR_OK);
    for (int i = 0; i < 6 * 20; i++) {
        assert_true(b.f32[i * 4 + 0] == f.f32[i * 4 + 0]);
        assert_true(b.f32[i * 4 + 1] == f.f32[i * 4 + 0]);
        assert_true(b.f32[i * 4 + 2] == f.f32[i * 4 + 0]);
        assert_true(b.f32[i * 4 + 3] == f.f32[i * 4 + 3]);
    }
    cvr_image_free(&b);
    /* rename A -> 0? must stay sorted: rename A -> 9 ('9' < 'B'): missing A -> 1 */
    memcpy(bad, buf, n);
    bad[find_chlist_name(bad, n, 'A')] = '9';
    assert_int_equal(cvr_image_read_mem(ctx, bad, n, "noa.exr", &b), CVR_OK);
    for (int i = 0; i < 6 * 20; i++) {
        assert_true(b.f32[i * 4 + 3] == 1.0f);
        assert_true(b.f32[i * 4 + 2] == f.f32[i * 4 + 2]);
    }
    cvr_image_free(&b);
    /* rename R -> Z: no R and no Y -> CVR_ERR_UNSUPPORTED */
    memcpy(bad, buf, n);
    bad[find_chlist_name(bad, n, 'R')] = 'Z';
    assert_int_equal(cvr_image_read_mem(ctx, bad, n, "noR.exr", &b), CVR_ERR_UNSUPPORTED);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "noR.exr"));
    /* subsampled G (x_sampling 2): rejected */
    memcpy(bad, buf, n);
    size_t g = find_chlist_name(bad, n, 'G');
    bad[g + 2 + 8] = 2;
    assert_int_not_equal(cvr_image_read_mem(ctx, bad, n, "sub.exr", &b), CVR_OK);
    assert_null(b.f32);

    /* a data window beyond the L1 limits (x max = 100000: 100001 wide) -> CVR_ERR_DIMS before any allocation */
    memcpy(bad, buf, n);
    static const char dwkey[] = "dataWindow\0box2i";
    size_t dwpos = 0;
    for (size_t i = 0; i + sizeof dwkey < n && !dwpos; i++)
        if (memcmp(bad + i, dwkey, sizeof dwkey) == 0) dwpos = i + sizeof dwkey + 4;
    assert_true(dwpos > 0);
    bad[dwpos + 8] = 0xa0; bad[dwpos + 9] = 0x86; bad[dwpos + 10] = 0x01; bad[dwpos + 11] = 0x00;
    assert_int_equal(cvr_image_read_mem(ctx, bad, n, "wide.exr", &b), CVR_ERR_DIMS);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "100001x20"));

    char errpath[512];
    int saved = capture_stderr(errpath, sizeof errpath);
    long first_bad = -1;
    for (size_t cut = 0; cut < n && first_bad < 0; cut++) {
        cvr_ctx_clear(ctx);
        cvr_status s = cvr_image_read_mem(ctx, buf, cut, "cut.exr", &b);
        if (s != CVR_ERR_TRUNCATED || !strstr(cvr_ctx_errmsg(ctx), "cut.exr") || b.f32) first_bad = (long)cut;
    }
    long flip_bad = -1;
    for (size_t i = 0; i < n; i++) {
        for (int v = 0; v < 2; v++) {
            memcpy(bad, buf, n);
            bad[i] ^= v ? 0x01 : 0xa5;
            cvr_ctx_clear(ctx);
            cvr_status s = cvr_image_read_mem(ctx, bad, n, "flip.exr", &b);
            if (s == CVR_OK) cvr_image_free(&b);
            else if (!strlen(cvr_ctx_errmsg(ctx)) || b.f32) flip_bad = (long)i;
        }
    }
    check_stderr_empty(saved, errpath);
    assert_int_equal(first_bad, -1);
    assert_int_equal(flip_bad, -1);
    /* a cut in the pixel data says where: TRUNCATED */
    assert_int_equal(cvr_image_read_mem(ctx, buf, n - 10, "short.exr", &b), CVR_ERR_TRUNCATED);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "short.exr: truncated EXR"));
    /* a corrupt ZIP stream (last chunk's data) -> CVR_ERR_LIB from OpenEXR */
    memcpy(bad, buf, n);
    for (size_t i = n - 8; i < n; i++) bad[i] ^= 0xff;
    cvr_status s = cvr_image_read_mem(ctx, bad, n, "zip.exr", &b);
    assert_int_equal(s, CVR_ERR_LIB);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "zip.exr: OpenEXR:"));
    free(bad);
    free(buf);
    cvr_image_free(&f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_convert_rules, fctx_setup, fctx_teardown),
        cmocka_unit_test_setup_teardown(test_half_rules, fctx_setup, fctx_teardown),
        cmocka_unit_test_setup_teardown(test_png_roundtrip, fctx_setup, fctx_teardown),
        cmocka_unit_test_setup_teardown(test_png_color_types, fctx_setup, fctx_teardown),
        cmocka_unit_test_setup_teardown(test_png_errors, fctx_setup, fctx_teardown),
        cmocka_unit_test_setup_teardown(test_exr_float_roundtrip, fctx_setup, fctx_teardown),
        cmocka_unit_test_setup_teardown(test_exr_half_roundtrip, fctx_setup, fctx_teardown),
        cmocka_unit_test_setup_teardown(test_exr_channels_and_errors, fctx_setup, fctx_teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
