/* gen_corpus.c — writes the seed corpora of the fuzz harnesses, tests/fuzz/corpus/NAME/ (issue 13).
 * Usage: gen_corpus OUT_DIR DATA_DIR   (tools/fuzz.sh seeds: OUT_DIR tests/fuzz/corpus, DATA_DIR data)
 * Deterministic: the same files every run. Seeds are small on purpose (the whole corpus stays
 * far below 1 MB): PLOT3D files of synthetic 2x2x2..3x3x2 grids written by cvr_plot3d_write in
 * several layouts, the project's transfer functions and raster scene plus small ones, PNG and EXR
 * images from cvr_image_encode_png / _exr and, for the decoder paths cvr's encoders never write,
 * PNGs written with libpng directly (gray 1/8/16-bit, gray+alpha, palette with tRNS, RGB 16-bit,
 * Adam7) and uncompressed EXRs written by hand (FLOAT RGBA, HALF Y, UINT RGB); and, for the
 * binary harnesses (render, oracle, arrangement), inputs laid out the way the harness reads them
 * (see harness.h: fz_grid, fz_view, fz_tf). */
#include "cvr.h"
#include <errno.h>
#include <math.h>
#include <png.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static const char *out_dir, *data_dir;

static void die(const char *what)
{
    fprintf(stderr, "gen_corpus: %s\n", what);
    exit(1);
}

/* ---- a growing byte buffer ---- */
typedef struct buf {
    unsigned char *p;
    size_t n, cap;
} buf;

static void put(buf *b, const void *data, size_t n)
{
    if (b->n + n > b->cap) {
        b->cap = (b->n + n) * 2 + 64;
        b->p = realloc(b->p, b->cap);
        if (!b->p) die("out of memory");
    }
    memcpy(b->p + b->n, data, n);
    b->n += n;
}
static void put8(buf *b, unsigned v)
{
    unsigned char c = (unsigned char)v;
    put(b, &c, 1);
}
static void put16(buf *b, unsigned v)
{
    put8(b, v & 0xff);
    put8(b, v >> 8 & 0xff);
}
static void put32(buf *b, uint32_t v)
{
    put16(b, v & 0xffff);
    put16(b, v >> 16);
}
static void put64(buf *b, uint64_t v)
{
    put32(b, (uint32_t)v);
    put32(b, (uint32_t)(v >> 32));
}
static void putstr(buf *b, const char *s) { put(b, s, strlen(s) + 1); }
static void putf32(buf *b, float f)
{
    uint32_t u;
    memcpy(&u, &f, 4);
    put32(b, u);
}
static void putf64(buf *b, double d)
{
    uint64_t u;
    memcpy(&u, &d, 8);
    put64(b, u);
}

static void mkdir_p(const char *path)
{
    char tmp[1024];
    snprintf(tmp, sizeof tmp, "%s", path);
    for (char *p = tmp + 1; *p; p++)
        if (*p == '/') {
            *p = '\0';
            mkdir(tmp, 0777);
            *p = '/';
        }
    if (mkdir(tmp, 0777) != 0 && errno != EEXIST) die(path);
}

static void emit(const char *harness, const char *name, const void *data, size_t n)
{
    char dir[1024], path[1200];
    snprintf(dir, sizeof dir, "%s/%s", out_dir, harness);
    mkdir_p(dir);
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(data, 1, n, f) != n || fclose(f) != 0) die(path);
}

static void emit_buf(const char *harness, const char *name, buf *b)
{
    emit(harness, name, b->p, b->n);
    b->n = 0;
}

static unsigned char *slurp(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f) die(path);
    unsigned char *p = NULL;
    size_t cap = 0;
    *n = 0;
    for (;;) {
        if (*n + 4096 > cap) {
            cap = *n + 8192;
            p = realloc(p, cap);
            if (!p) die("out of memory");
        }
        size_t r = fread(p + *n, 1, 4096, f);
        *n += r;
        if (r < 4096) break;
    }
    fclose(f);
    return p;
}

static void check(cvr_ctx *ctx, cvr_status st, const char *what)
{
    if (st == CVR_OK) return;
    fprintf(stderr, "gen_corpus: %s: %s: %s\n", what, cvr_status_str(st), cvr_ctx_errmsg(ctx));
    exit(1);
}

/* ---- plot3d: [split u16 = XYZ length] [option bits, 3 bytes] [XYZ] [Q] ---- */
static cvr_grid *p3_grid(cvr_ctx *ctx, const char *spec)
{
    cvr_grid *g = NULL;
    check(ctx, cvr_grid_synthetic(ctx, spec, &g), spec);
    size_t np = cvr_grid_num_points(g);
    const double *xyz = cvr_grid_xyz_const(g);
    double *q = malloc(5 * np * sizeof *q), fs[4] = {0.5, 2.0, 1e4, 0.0};
    if (!q) die("out of memory");
    for (size_t p = 0; p < np; p++) {
        double x = xyz[3 * p], y = xyz[3 * p + 1], z = xyz[3 * p + 2];
        q[p] = 1.0 + 0.25 * x;
        q[np + p] = 0.3 + 0.1 * y;
        q[2 * np + p] = 0.1 * z;
        q[3 * np + p] = -0.05;
        q[4 * np + p] = 2.5 + 0.5 * x * y;
    }
    check(ctx, cvr_grid_set_q(ctx, g, q, fs), "cvr_grid_set_q");
    free(q);
    return g;
}

static void p3_seed(cvr_ctx *ctx, const char *name, const char *spec1, const char *spec2, int be, int real,
                    int markers, int iblank, int with_q, uint32_t bits)
{
    cvr_grid *g[2] = {p3_grid(ctx, spec1), spec2 ? p3_grid(ctx, spec2) : NULL};
    if (iblank) {
        int32_t *ib = NULL;
        check(ctx, cvr_grid_enable_iblank(ctx, g[0], &ib), "iblank");
        ib[1] = 0;
        check(ctx, cvr_grid_finalize(ctx, g[0]), "finalize");
    }
    cvr_plot3d_layout l;
    memset(&l, 0, sizeof l);
    l.big_endian = be;
    l.real_size = real;
    l.record_markers = markers;
    l.iblank = iblank;
    l.multi_grid = spec2 != NULL || (bits >> 8 & 3) == 2;
    char xp[1100], qp[1100];
    snprintf(xp, sizeof xp, "%s/.gen.xyz", out_dir);
    snprintf(qp, sizeof qp, "%s/.gen.q", out_dir);
    check(ctx, cvr_plot3d_write(ctx, xp, with_q ? qp : NULL, (const cvr_grid *const *)g, spec2 ? 2 : 1, &l),
          "cvr_plot3d_write");
    size_t nx, nq = 0;
    unsigned char *x = slurp(xp, &nx), *q = with_q ? slurp(qp, &nq) : NULL;
    remove(xp);
    remove(qp);
    if (nx > 0xffff) die("plot3d seed too big");
    buf b = {0};
    put16(&b, (unsigned)nx);
    put8(&b, bits & 0xff);
    put8(&b, bits >> 8 & 0xff);
    put8(&b, (bits >> 16 & 0xff) | (with_q ? 1u : 0u));
    put(&b, x, nx);
    if (q) put(&b, q, nq);
    emit_buf("plot3d", name, &b);
    free(b.p);
    free(x);
    free(q);
    cvr_grid_destroy(g[0]);
    cvr_grid_destroy(g[1]);
}

static void gen_plot3d(cvr_ctx *ctx)
{
    /* bits: 0-1 byte order, 2-3 real size, 4-5 markers, 6-7 iblank, 8-9 multi-grid (each: auto,
     * forced 0, forced 1), 10-11 block, 12-15 function index, 16 with Q */
    p3_seed(ctx, "be4-markers-q-density", "box:2x2x2", NULL, 1, 4, 1, 0, 1, 0);
    p3_seed(ctx, "le8-iblank-q-velocity", "warped:3x2x2", NULL, 0, 8, 0, 1, 1, 9u << 12);
    p3_seed(ctx, "be4-markers-iblank-multi-block1", "box:2x2x2", "warped:2x3x2", 1, 4, 1, 1, 1, 1u << 10);
    p3_seed(ctx, "le4-forced-noq", "warped:2x2x3", NULL, 0, 4, 0, 0, 0,
            1u | 1u << 2 | 1u << 4 | 1u << 6 | 1u << 8);
    p3_seed(ctx, "be8-markers-multi1-pressure", "box:2x2x2", NULL, 1, 8, 1, 0, 1, 1u << 12 | 2u << 8);
    p3_seed(ctx, "le4-markers-forced-mach", "box:3x3x2", NULL, 0, 4, 1, 0, 1, 3u << 12 | 1u | 2u << 4);
}

/* ---- tf: text ---- */
static void copy_data(const char *harness, const char *rel, const char *name, int prefix)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/%s", data_dir, rel);
    size_t n;
    unsigned char *p = slurp(path, &n);
    buf b = {0};
    if (prefix >= 0) put8(&b, (unsigned)prefix);
    put(&b, p, n);
    emit_buf(harness, name, &b);
    free(b.p);
    free(p);
}

static void emit_text(const char *harness, const char *name, const char *text)
{
    emit(harness, name, text, strlen(text));
}

static void gen_tf(void)
{
    copy_data("tf", "tf/default.txt", "default.txt", -1);
    copy_data("tf", "tf/shock.txt", "shock.txt", -1);
    emit_text("tf", "absolute.txt", "space absolute\n-1.5 0 0 0 0\n2 1 1 1 3.5\n0.25 0.5 0.25 1 1e-3\n");
    emit_text("tf", "single.txt", "0.5 1 1 1 1\n");
    emit_text("tf", "steps-crlf.txt", "0 0 0 1 0\r\n0.5 0 0 1 0\r\n0.5 1 0 0 2 # a step\r\n1 1 0 0 2\r\n");
    emit_text("tf", "comments.txt", "# only comments first\n\n  space\tnormalized  # inline\n0 .5 .5 .5 1e-3\n1 1 1 1 +2.5e+1\n");
}

/* ---- scene: [mode byte] text ---- */
static void emit_scene(const char *name, int mode, const char *text)
{
    buf b = {0};
    put8(&b, (unsigned)mode);
    put(&b, text, strlen(text));
    emit_buf("scene", name, &b);
    free(b.p);
}

static void gen_scene(void)
{
    copy_data("scene", "scenes/pipeline.txt", "pipeline-both.txt", 2);
    emit_scene("tri-u8.txt", 0,
               "size 8 8\nclear 0 0 0 1\nblend one one\ntri 0.5 0.5 1 0 0 1  7.5 1 0 1 0 1  4 7.5 0 0 1 1\n");
    emit_scene("poly-line-point-f32.txt", 1,
               "size 16 4\nblend sa msa\npoly 4 1 1 1 0 0 .5  15 1 0 1 0 .5  15 3 0 0 1 .5  1 3 1 1 1 .5\n"
               "line 0 0 1 1 1 1  16 4 1 0 0 1\npoint 8.5 2.5 0 1 0 1\n");
    emit_scene("dither-trunc-both.txt", 2,
               "size 5 5\ndither on\nproduct trunc\nblend dc mda\n"
               "quad 0 0 .2 .4 .6 .8  5 0 .2 .4 .6 .8  5 5 .2 .4 .6 .8  0 5 .2 .4 .6 .8\n");
    emit_scene("odd-values-both.txt", 2,
               "size 6 6\r\nclear 2 -1 0.5 1\r\ntri -1e7 0 1 1 1 1  3 3 1.5 -0.5 1 1  6 0 1 1 1 1\r\n"
               "tri 1 1 1 1 1 1  1 1 1 1 1 1  5 5 1 1 1 1 # degenerate\r\nblend da mdc\r\n"
               "tri 0 0 0 0 0 0  6 0 1 1 1 1  0 6 0.5 0.5 0.5 0.5\r\n");
}

/* ---- image: PNG and EXR bytes ---- */
static void img_fill(cvr_image *img, unsigned seed)
{
    size_t n = 4 * (size_t)img->width * (size_t)img->height;
    for (size_t i = 0; i < n; i++) {
        seed = seed * 1103515245u + 12345u;
        if (img->u8) img->u8[i] = (uint8_t)(seed >> 16);
        if (img->f32) img->f32[i] = (float)((int)(seed >> 16 & 0x3ff) - 256) / 384.0f;
    }
}

typedef struct png_mem {
    buf *b;
} png_mem;
static void png_mem_write(png_structp p, png_bytep data, png_size_t n) { put(((png_mem *)png_get_io_ptr(p))->b, data, n); }
static void png_mem_flush(png_structp p) { (void)p; }

/* A PNG written with libpng itself: colour type, bit depth, palette/tRNS, interlace. */
static void png_seed(const char *name, int w, int h, int color, int depth, int interlace, int palette)
{
    buf b = {0};
    png_mem m = {&b};
    png_structp p = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png_create_info_struct(p);
    if (!p || !info || setjmp(png_jmpbuf(p))) die("libpng write");
    png_set_write_fn(p, &m, png_mem_write, png_mem_flush);
    png_set_IHDR(p, info, (png_uint_32)w, (png_uint_32)h, depth, color, interlace, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    if (palette) {
        png_color pal[4] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {10, 20, 30}};
        png_byte trns[2] = {0, 128};
        png_set_PLTE(p, info, pal, 4);
        png_set_tRNS(p, info, trns, 2, NULL);
    }
    png_write_info(p, info);
    int channels = color == PNG_COLOR_TYPE_GRAY || color == PNG_COLOR_TYPE_PALETTE ? 1
                   : color == PNG_COLOR_TYPE_GRAY_ALPHA                             ? 2
                   : color == PNG_COLOR_TYPE_RGB                                    ? 3
                                                                                    : 4;
    size_t rowbytes = ((size_t)w * channels * depth + 7) / 8;
    unsigned char row[256];
    int passes = png_set_interlace_handling(p);
    for (int pass = 0; pass < passes; pass++)
        for (int y = 0; y < h; y++) {
            for (size_t i = 0; i < rowbytes; i++) row[i] = (unsigned char)((i * 37 + (size_t)y * 91 + 5) & 0xff);
            if (palette)
                for (size_t i = 0; i < rowbytes; i++) row[i] &= depth == 8 ? 3 : 0x33; /* indices < 4 */
            png_write_row(p, row);
        }
    png_write_end(p, info);
    png_destroy_write_struct(&p, &info);
    emit_buf("image", name, &b);
    free(b.p);
}

/* An uncompressed scanline EXR by hand (OpenEXR file layout): channels given as "name:type"
 * with type 0 UINT, 1 HALF, 2 FLOAT, in alphabetical order. */
static void exr_seed(const char *name, int w, int h, int nch, const char *const *chn, const int *type)
{
    buf b = {0}, hdr = {0};
    put32(&b, 20000630u);
    put32(&b, 2u);
    buf ch = {0};
    for (int c = 0; c < nch; c++) {
        putstr(&ch, chn[c]);
        put32(&ch, (uint32_t)type[c]);
        put32(&ch, 0u); /* pLinear, reserved */
        put32(&ch, 1u);
        put32(&ch, 1u);
    }
    put8(&ch, 0);
    putstr(&hdr, "channels");
    putstr(&hdr, "chlist");
    put32(&hdr, (uint32_t)ch.n);
    put(&hdr, ch.p, ch.n);
    putstr(&hdr, "compression");
    putstr(&hdr, "compression");
    put32(&hdr, 1u);
    put8(&hdr, 0); /* NO_COMPRESSION */
    for (int k = 0; k < 2; k++) {
        putstr(&hdr, k ? "displayWindow" : "dataWindow");
        putstr(&hdr, "box2i");
        put32(&hdr, 16u);
        put32(&hdr, 0u);
        put32(&hdr, 0u);
        put32(&hdr, (uint32_t)(w - 1));
        put32(&hdr, (uint32_t)(h - 1));
    }
    putstr(&hdr, "lineOrder");
    putstr(&hdr, "lineOrder");
    put32(&hdr, 1u);
    put8(&hdr, 0);
    putstr(&hdr, "pixelAspectRatio");
    putstr(&hdr, "float");
    put32(&hdr, 4u);
    putf32(&hdr, 1.0f);
    putstr(&hdr, "screenWindowCenter");
    putstr(&hdr, "v2f");
    put32(&hdr, 8u);
    putf32(&hdr, 0.0f);
    putf32(&hdr, 0.0f);
    putstr(&hdr, "screenWindowWidth");
    putstr(&hdr, "float");
    put32(&hdr, 4u);
    putf32(&hdr, 1.0f);
    put8(&hdr, 0);
    put(&b, hdr.p, hdr.n);
    size_t line = 0;
    for (int c = 0; c < nch; c++) line += (size_t)w * (type[c] == 1 ? 2 : 4);
    uint64_t off = b.n + 8 * (uint64_t)h;
    for (int y = 0; y < h; y++) put64(&b, off + (uint64_t)y * (8 + line));
    for (int y = 0; y < h; y++) {
        put32(&b, (uint32_t)y);
        put32(&b, (uint32_t)line);
        for (int c = 0; c < nch; c++)
            for (int x = 0; x < w; x++) {
                float v = (float)(x + 2 * y + c) / 4.0f;
                if (type[c] == 0) put32(&b, (uint32_t)(x + y + c));
                else if (type[c] == 1) put16(&b, cvr_half_from_float(v));
                else putf32(&b, v);
            }
    }
    emit_buf("image", name, &b);
    free(b.p);
    free(hdr.p);
    free(ch.p);
}

static void gen_image(cvr_ctx *ctx)
{
    cvr_image img;
    unsigned char *enc;
    size_t n;
    check(ctx, cvr_image_alloc(ctx, &img, 4, 3, CVR_PIXEL_U8), "alloc");
    img_fill(&img, 1);
    check(ctx, cvr_image_encode_png(ctx, &img, 4, &enc, &n), "png");
    emit("image", "rgba8-4x3.png", enc, n);
    free(enc);
    check(ctx, cvr_image_encode_png(ctx, &img, 3, &enc, &n), "png");
    emit("image", "rgb8-4x3.png", enc, n);
    free(enc);
    cvr_image_free(&img);
    check(ctx, cvr_image_alloc(ctx, &img, 3, 2, CVR_PIXEL_F32), "alloc");
    img_fill(&img, 7);
    check(ctx, cvr_image_encode_exr(ctx, &img, 1, &enc, &n), "exr");
    emit("image", "half-zip-3x2.exr", enc, n);
    free(enc);
    check(ctx, cvr_image_encode_exr(ctx, &img, 0, &enc, &n), "exr");
    emit("image", "float-zip-3x2.exr", enc, n);
    free(enc);
    cvr_image_free(&img);

    png_seed("gray8-3x2.png", 3, 2, PNG_COLOR_TYPE_GRAY, 8, PNG_INTERLACE_NONE, 0);
    png_seed("gray16-2x2.png", 2, 2, PNG_COLOR_TYPE_GRAY, 16, PNG_INTERLACE_NONE, 0);
    png_seed("gray1-9x1.png", 9, 1, PNG_COLOR_TYPE_GRAY, 1, PNG_INTERLACE_NONE, 0);
    png_seed("graya8-2x2.png", 2, 2, PNG_COLOR_TYPE_GRAY_ALPHA, 8, PNG_INTERLACE_NONE, 0);
    png_seed("palette-trns-3x2.png", 3, 2, PNG_COLOR_TYPE_PALETTE, 8, PNG_INTERLACE_NONE, 1);
    png_seed("palette4-5x2.png", 5, 2, PNG_COLOR_TYPE_PALETTE, 4, PNG_INTERLACE_NONE, 1);
    png_seed("rgb16-2x1.png", 2, 1, PNG_COLOR_TYPE_RGB, 16, PNG_INTERLACE_NONE, 0);
    png_seed("rgba8-adam7-5x5.png", 5, 5, PNG_COLOR_TYPE_RGB_ALPHA, 8, PNG_INTERLACE_ADAM7, 0);

    static const char *const rgba[4] = {"A", "B", "G", "R"}, *const y[1] = {"Y"}, *const rgb[3] = {"B", "G", "R"};
    static const int tf4[4] = {2, 2, 2, 2}, th1[1] = {1}, tu3[3] = {0, 0, 0};
    exr_seed("float-none-2x2.exr", 2, 2, 4, rgba, tf4);
    exr_seed("half-y-none-2x1.exr", 2, 1, 1, y, th1);
    exr_seed("uint-rgb-none-1x2.exr", 1, 2, 3, rgb, tu3);
}

/* ---- render and oracle: bytes in the order harness.h reads them ---- */
static unsigned lcg_state = 12345u;
static unsigned lcg(void)
{
    lcg_state = lcg_state * 1103515245u + 12345u;
    return lcg_state >> 16 & 0x7fff;
}

static void put_range(buf *b, double v, double lo, double hi) /* fz_range */
{
    put16(b, (unsigned)floor((v - lo) / (hi - lo) * 65535.0 + 0.5));
}
static void put_param(buf *b, double v, double lo, double hi) /* fz_param, the sane branch */
{
    put8(b, 0);
    put_range(b, v, lo, hi);
}

/* fz_grid's bytes: 3x3x2 (or 2x2x2) lattice, small perturbations, scalar ramp, no IBLANK. */
static void put_grid(buf *b, int big, int iblank)
{
    int ni = big ? 3 : 2, nj = big ? 3 : 2, nk = 2;
    put8(b, (unsigned)((ni - 2) | (nj - 2) << 2 | (nk - 2) << 4));
    put8(b, 1); /* perturbation scale 0.3 */
    for (int k = 0; k < nk; k++)
        for (int j = 0; j < nj; j++)
            for (int i = 0; i < ni; i++) {
                for (int d = 0; d < 3; d++) put8(b, (lcg() % 81 + 256 - 40) & 0xff);
                put8(b, (unsigned)(40 * i + 60 * j + 90 * k) & 0xff);
            }
    put8(b, iblank ? 0xff : 0);
    if (iblank)
        for (int p = 0; p < ni * nj * nk; p++) put8(b, p == 3 ? 0 : 1);
}

static void put_view(buf *b, int w, int h, int max_side, double az, double el, double fov)
{
    put8(b, (unsigned)(w - 1) % (unsigned)max_side);
    put8(b, (unsigned)(h - 1) % (unsigned)max_side);
    put_param(b, az, -360.0, 360.0);
    put_param(b, el, -90.0, 90.0);
    put_param(b, 0.0, -180.0, 180.0);
    put_param(b, 1.0, 0.25, 4.0);
    put8(b, fov > 0 ? 1 : 0);
    if (fov > 0) put_param(b, fov, 1.0, 169.0);
}

static void put_tf(buf *b, int custom)
{
    if (!custom) {
        put8(b, 0); /* the default */
        return;
    }
    put8(b, 1 | 2 << 3 | 0x20); /* 3 points, normalized, opacity from one byte */
    const double s[3] = {0.0, 0.4, 1.0};
    for (int i = 0; i < 3; i++) {
        put_range(b, s[i], -0.25, 1.25);
        put8(b, (unsigned)(80 * i));
        put8(b, (unsigned)(200 - 60 * i));
        put8(b, (unsigned)(30 + 100 * i));
        put8(b, (unsigned)(16 + 24 * i));
    }
}

static void render_seed(const char *name, int method, int blend, int mode, int variant, int order, int fit,
                        int select, int redraw, int overlap, double fov, int big)
{
    buf b = {0};
    put8(&b, (unsigned)(method | blend << 3));
    put8(&b, (unsigned)(mode | variant << 2 | order << 3 | fit << 4 | select << 5 | redraw << 7));
    put8(&b, (unsigned)overlap);
    put_grid(&b, big, 0);
    put_view(&b, 32, 24, 32, 30.0 + 7 * method, 20.0 + 5 * blend, fov);
    put_tf(&b, method & 1);
    put_param(&b, 1.0, 0.0, 4.0);  /* intensity */
    put_param(&b, 1.0, 0.0, 4.0);  /* opacity */
    put_param(&b, 0.0, -0.5, 2.0); /* unit distance: the grid's default */
    if (overlap) put_param(&b, 0.25, 0.0, 2.0);
    put8(&b, 0);
    put8(&b, 0);
    put8(&b, 0);
    put8(&b, 255);
    if (select == 2)
        for (int c = 0; c < 8; c++) put8(&b, (unsigned)(c % 3 != 0));
    emit_buf("render", name, &b);
    free(b.p);
}

static void gen_render(void)
{
    /* method 0 depthless, 1 faces-depth, 2 splat, 3 incoherent, 4 tetra; blend 0 linear,
     * 1 multipass, 2 exact; mode 0 u8, 1 f32, 2 both */
    render_seed("depthless-additive-u8", 0, 0, 0, 0, 0, 0, 0, 0, 0, 0.0, 1);
    render_seed("depthless-opacity-both", 0, 0, 2, 1, 0, 0, 0, 1, 0, 0.0, 0);
    render_seed("faces-depth-linear-both-redraw", 1, 0, 2, 0, 0, 0, 0, 1, 0, 0.0, 1);
    render_seed("faces-depth-multipass-u8", 1, 1, 0, 0, 0, 0, 0, 0, 0, 0.0, 0);
    render_seed("splat-overlap-f32", 2, 0, 1, 0, 0, 0, 0, 0, 1, 0.0, 1);
    render_seed("incoherent-exact-f32", 3, 2, 1, 0, 0, 0, 0, 0, 0, 0.0, 1);
    render_seed("incoherent-linear-both-perspective", 3, 0, 2, 0, 0, 0, 0, 1, 0, 40.0, 1);
    render_seed("tetra-linear-both-centroid", 4, 0, 2, 0, 1, 0, 0, 0, 0, 0.0, 1);
    render_seed("tetra-multipass-paper-select", 4, 1, 2, 0, 0, 1, 2, 0, 0, 0.0, 0);
}

static void oracle_seed(const char *name, int ss, int custom_tf, double fov, int iblank)
{
    buf b = {0};
    put8(&b, (unsigned)(ss == 2 ? 1 : 0));
    put_grid(&b, 1, iblank);
    put_view(&b, 12, 9, 12, 35.0, 25.0, fov);
    put_tf(&b, custom_tf);
    put_param(&b, 0.0, -0.5, 2.0); /* unit distance */
    for (int c = 0; c < 4; c++) put8(&b, c == 2 ? 64 : 0);
    put_param(&b, 1.0, 0.0, 4.0);
    put_param(&b, 1.0, 0.0, 4.0);
    emit_buf("oracle", name, &b);
    free(b.p);
}

static void gen_oracle(void)
{
    oracle_seed("ortho-default-tf", 1, 0, 0.0, 0);
    oracle_seed("perspective-ss2-custom-tf", 2, 1, 35.0, 0);
    oracle_seed("iblank-hole", 1, 1, 0.0, 1);
}

/* ---- arrangement: [mode] 24 coordinates, 8 scalars ---- */
static void arr_seed(const char *name, unsigned mode, const double xyz[24])
{
    buf b = {0};
    put8(&b, mode);
    for (int i = 0; i < 24; i++) {
        switch (mode & 3) {
        case 0: put8(&b, (unsigned)(int)lround(xyz[i] * 4.0) & 0xff); break;
        case 1: putf64(&b, xyz[i]); break;
        case 2: put8(&b, (unsigned)(int)lround(xyz[i]) & 0xff); break; /* the perturbation itself */
        default: putf32(&b, (float)xyz[i]); break;
        }
    }
    for (int n = 0; n < 8; n++) {
        if ((mode & 3) == 1) putf64(&b, n / 7.0);
        else put8(&b, (unsigned)(n * 31));
    }
    emit_buf("arrangement", name, &b);
    free(b.p);
}

static void parallelepiped(double xyz[24], const double a[3], const double bb[3], const double c[3])
{
    for (int n = 0; n < 8; n++)
        for (int d = 0; d < 3; d++) xyz[3 * n + d] = (n & 1) * a[d] + (n >> 1 & 1) * bb[d] + (n >> 2 & 1) * c[d];
}

static void gen_arrangement(void)
{
    double xyz[24];
    const double a[3] = {8, 2, 1}, b[3] = {-2, 7, 3}, c[3] = {1, -3, 9};
    parallelepiped(xyz, a, b, c);
    arr_seed("int-parallelepiped", 0, xyz);
    arr_seed("int-parallelepiped-diagonals", 0 | 4, xyz);
    const double ax[3] = {8, 0, 0}, bx[3] = {0, 8, 0}, cx[3] = {0, 0, 8};
    parallelepiped(xyz, ax, bx, cx);
    arr_seed("int-cube-axis-aligned", 0, xyz);
    parallelepiped(xyz, a, b, c);
    for (int n = 4; n < 8; n++)
        for (int d = 0; d < 3; d++) xyz[3 * n + d] = xyz[3 * 4 + d]; /* the +k face to one point: a pyramid */
    arr_seed("int-pyramid-violates", 0, xyz);
    arr_seed("int-pyramid-nochecks", 0 | 8, xyz);
    const double ar[3] = {0.8, 0.3, 0.1}, br[3] = {-0.25, 0.7, 0.35}, cr[3] = {0.15, -0.2, 0.9};
    parallelepiped(xyz, ar, br, cr);
    arr_seed("f64-parallelepiped-diagonals", 1 | 4, xyz);
    for (int i = 0; i < 24; i++) xyz[i] = (double)(int)(lcg() % 61) - 30.0;
    arr_seed("cube-perturbed-2^-7", 2 | 7u << 4, xyz);
    parallelepiped(xyz, ar, br, cr);
    xyz[3 * 7 + 2] += 0.3; /* a twisted (non-planar) +k face */
    xyz[3 * 6 + 0] -= 0.2;
    arr_seed("f32-twisted-diagonals-nochecks", 3 | 4 | 8, xyz);
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: gen_corpus OUT_DIR DATA_DIR\n");
        return 2;
    }
    out_dir = argv[1];
    data_dir = argv[2];
    mkdir_p(out_dir);
    cvr_ctx *ctx = NULL;
    if (cvr_ctx_create(&ctx) != CVR_OK) die("cvr_ctx_create");
    gen_plot3d(ctx);
    gen_tf();
    gen_scene();
    gen_image(ctx);
    gen_render();
    gen_oracle();
    gen_arrangement();
    cvr_ctx_destroy(ctx);
    return 0;
}
