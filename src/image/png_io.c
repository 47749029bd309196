/* png_io.c — PNG encode/decode through libpng's classic API, from and to memory.
 * libpng reports errors by longjmp; the handlers here copy its message into a local state and
 * nothing is ever printed. Rules P1-P3 are stated in cvr/image.h. Supports the paper's 8-bit
 * framebuffer images (sec. 5). Omits colour management, text/time chunks and APNG. */
#include "cvr/image.h"
#include "core/ctx_internal.h"
#include "image_internal.h"
#include <png.h>
#include <setjmp.h>
#include <stdlib.h>
#include <string.h>

typedef struct png_state {
    const unsigned char *data; /* decode: input */
    size_t size, pos;
    int truncated;             /* the read callback ran out of data */
    cvr__buf *out;             /* encode: output */
    char msg[256];             /* libpng's error message */
    char warn[256];            /* last warning (kept, never printed) */
} png_state;

static void on_error(png_structp png, png_const_charp msg)
{
    png_state *st = png_get_error_ptr(png);
    if (st && !st->msg[0]) {
        strncpy(st->msg, msg ? msg : "unknown libpng error", sizeof st->msg - 1);
        st->msg[sizeof st->msg - 1] = '\0';
    }
    png_longjmp(png, 1);
}

static void on_warning(png_structp png, png_const_charp msg)
{
    png_state *st = png_get_error_ptr(png);
    if (st) {
        strncpy(st->warn, msg ? msg : "", sizeof st->warn - 1);
        st->warn[sizeof st->warn - 1] = '\0';
    }
}

static void read_cb(png_structp png, png_bytep dst, size_t n)
{
    png_state *st = png_get_io_ptr(png);
    if (st->size - st->pos < n) {
        st->truncated = 1;
        png_error(png, "unexpected end of data");
    }
    memcpy(dst, st->data + st->pos, n);
    st->pos += n;
}

static void write_cb(png_structp png, png_bytep src, size_t n)
{
    png_state *st = png_get_io_ptr(png);
    if (cvr__buf_put(st->out, st->out->len, src, n) != 0) png_error(png, "out of memory");
}

static void flush_cb(png_structp png) { (void)png; }

int cvr__is_png(const unsigned char *d, size_t n)
{
    static const unsigned char sig[8] = {137, 80, 78, 71, 13, 10, 26, 10};
    if (n == 0) return 0;
    /* A prefix of the signature counts, so that a truncated PNG is reported as truncated. */
    return memcmp(d, sig, n < 8 ? n : 8) == 0;
}

/* Everything changed between setjmp and longjmp lives in heap memory (struct png_io), never in
 * automatic variables of the function that calls setjmp, so no `volatile` is needed (C11 7.13.2.1). */
typedef struct png_job {
    png_structp png;
    png_infop info;
    png_bytep *rows;
    unsigned char *pix; /* decode: rows of 8 or 16-bit RGBA; encode: 8-bit rows */
    png_uint_32 w, h;
    int depth;
} png_job;

typedef struct png_io {
    png_state st;
    png_job j;
} png_io;

static void job_free_read(png_job *j)
{
    png_destroy_read_struct(&j->png, &j->info, NULL);
    free(j->rows);
    free(j->pix);
}

static cvr_status lib_error(cvr_ctx *ctx, const char *name, const png_state *st, const char *what)
{
    if (st->truncated)
        return cvr__error(ctx, CVR_ERR_TRUNCATED, "%s: truncated PNG: data ends at byte %zu while %s", name, st->size, what);
    return cvr__error(ctx, CVR_ERR_LIB, "%s: libpng: %s (while %s)", name, st->msg[0] ? st->msg : "error", what);
}

/* Set up the transforms of rule P1 and read the header; called under setjmp. */
static int decode_setup(png_job *j)
{
    png_read_info(j->png, j->info);
    int ct = png_get_color_type(j->png, j->info);
    int depth = png_get_bit_depth(j->png, j->info);
    j->w = png_get_image_width(j->png, j->info);
    j->h = png_get_image_height(j->png, j->info);
    if (!cvr__image_dims_ok((long long)j->w, (long long)j->h)) return -1;
    /* P1: expand palette -> RGB, low-bit gray -> 8 bit, tRNS -> alpha; gray -> RGB; add alpha. */
    if (ct == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(j->png);
    if (ct == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(j->png);
    if (png_get_valid(j->png, j->info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(j->png);
    if (ct == PNG_COLOR_TYPE_GRAY || ct == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(j->png);
    if (!(ct & PNG_COLOR_MASK_ALPHA) && !png_get_valid(j->png, j->info, PNG_INFO_tRNS))
        png_set_add_alpha(j->png, depth == 16 ? 0xffff : 0xff, PNG_FILLER_AFTER);
    (void)png_set_interlace_handling(j->png);
    png_read_update_info(j->png, j->info);
    j->depth = png_get_bit_depth(j->png, j->info);
    if (png_get_channels(j->png, j->info) != 4 || (j->depth != 8 && j->depth != 16)) return -2;
    if (png_get_rowbytes(j->png, j->info) != (size_t)j->w * 4 * (size_t)(j->depth / 8)) return -2;
    return 0;
}

static cvr_status decode_run(cvr_ctx *ctx, png_io *io, const char *name, cvr_image *out)
{
    png_state *st = &io->st;
    png_job *j = &io->j;
    j->png = png_create_read_struct(PNG_LIBPNG_VER_STRING, st, on_error, on_warning);
    if (!j->png) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: cannot create a libpng reader", name);
    j->info = png_create_info_struct(j->png);
    if (!j->info) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: cannot create libpng info", name);
    png_set_read_fn(j->png, st, read_cb);
    /* P4: cvr reads pixels only (no colour management, no metadata): every ancillary chunk but
     * tRNS, and every unknown chunk, is skipped unread, in pieces, without allocating (libpng 1.6
     * otherwise allocates a text chunk's claimed length, up to 4 GB, before reading it; its
     * png_set_chunk_malloc_max does not reach text chunks). The critical chunks are bounded by
     * the image size, checked by L1 and max_pixels after the header. */
    static const png_byte skip[] = "tEXt\0zTXt\0iTXt\0iCCP\0sPLT\0eXIf\0tIME\0pHYs\0sBIT\0sCAL\0"
                                   "pCAL\0oFFs\0hIST\0bKGD\0cHRM\0gAMA\0sRGB";
    png_set_keep_unknown_chunks(j->png, PNG_HANDLE_CHUNK_NEVER, NULL, 0);
    png_set_keep_unknown_chunks(j->png, PNG_HANDLE_CHUNK_NEVER, skip, (int)(sizeof skip / 5));

    /* Stage 1: header and transforms. */
    if (setjmp(png_jmpbuf(j->png))) return lib_error(ctx, name, st, "reading the header");
    int r = decode_setup(j);
    if (r == -1)
        return cvr__error(ctx, CVR_ERR_DIMS, "%s: PNG size %lux%lu is outside the limits (%d per side, %zu pixels)",
                          name, (unsigned long)j->w, (unsigned long)j->h, CVR_IMAGE_MAX_DIM, (size_t)CVR_IMAGE_MAX_PIXELS);
    if (r == -2) return cvr__error(ctx, CVR_ERR_UNSUPPORTED, "%s: PNG layout cannot be converted to RGBA", name);
    cvr_status ls = cvr__limit(ctx, CVR__LIM_PIXELS, (uint64_t)j->w * (uint64_t)j->h, name);
    if (ls != CVR_OK) return ls;
    size_t bpp = (size_t)(j->depth / 8) * 4, rowbytes = (size_t)j->w * bpp;
    j->pix = malloc(rowbytes * j->h);
    j->rows = malloc(sizeof *j->rows * j->h);
    if (!j->pix || !j->rows)
        return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory for %lux%lu PNG", name, (unsigned long)j->w, (unsigned long)j->h);
    for (png_uint_32 y = 0; y < j->h; y++) j->rows[y] = j->pix + rowbytes * y;

    /* Stage 2: pixels (a fresh jump target, so stage 1's is not reused). */
    if (setjmp(png_jmpbuf(j->png))) return lib_error(ctx, name, st, "reading the pixels");
    png_read_image(j->png, j->rows);
    png_read_end(j->png, NULL);

    cvr_status s = cvr_image_alloc(ctx, out, (int)j->w, (int)j->h, CVR_PIXEL_U8);
    if (s != CVR_OK) return s;
    size_t count = (size_t)j->w * j->h * 4;
    if (j->depth == 8) {
        memcpy(out->u8, j->pix, count);
    } else {
        /* P2: exact rounding of v*255/65535 (65535 odd: no ties). PNG samples are big-endian. */
        for (size_t i = 0; i < count; i++) {
            uint32_t v = ((uint32_t)j->pix[2 * i] << 8) | j->pix[2 * i + 1];
            out->u8[i] = (uint8_t)((v * 255u + 32767u) / 65535u);
        }
    }
    return CVR_OK;
}

cvr_status cvr__png_decode(cvr_ctx *ctx, const unsigned char *d, size_t n, const char *name, cvr_image *out)
{
    memset(out, 0, sizeof *out);
    png_io *io = calloc(1, sizeof *io);
    if (!io) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", name);
    io->st.data = d;
    io->st.size = n;
    cvr_status s = decode_run(ctx, io, name, out);
    job_free_read(&io->j);
    free(io);
    if (s != CVR_OK) cvr_image_free(out);
    return s;
}

static cvr_status encode_run(cvr_ctx *ctx, png_io *io, int channels, const char *name, cvr__buf *out)
{
    png_state *st = &io->st;
    png_job *j = &io->j;
    j->png = png_create_write_struct(PNG_LIBPNG_VER_STRING, st, on_error, on_warning);
    if (j->png) j->info = png_create_info_struct(j->png);
    if (!j->png || !j->info) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: cannot create a libpng writer", name);
    if (setjmp(png_jmpbuf(j->png))) {
        if (out->failed) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory encoding PNG", name);
        return cvr__error(ctx, CVR_ERR_LIB, "%s: libpng: %s", name, st->msg[0] ? st->msg : "error");
    }
    png_set_write_fn(j->png, st, write_cb, flush_cb);
    png_set_IHDR(j->png, j->info, j->w, j->h, 8, channels == 4 ? PNG_COLOR_TYPE_RGBA : PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(j->png, j->info);
    png_write_image(j->png, j->rows);
    png_write_end(j->png, NULL);
    return CVR_OK;
}

cvr_status cvr__png_encode(cvr_ctx *ctx, const cvr_image *img, int channels, const char *name, cvr__buf *out)
{
    if (channels != 3 && channels != 4)
        return cvr__error(ctx, CVR_ERR_ARG, "%s: PNG channels must be 3 or 4, got %d", name, channels);
    size_t npix = (size_t)img->width * (size_t)img->height;
    size_t rowbytes = (size_t)img->width * (size_t)channels;
    /* P3: 8-bit samples; f32 by rule I1 (cvr_image_convert); alpha dropped for RGB. */
    cvr_image tmp = {0};
    const uint8_t *src = img->u8;
    if (img->type == CVR_PIXEL_F32) {
        cvr_status s = cvr_image_convert(ctx, img, CVR_PIXEL_U8, &tmp);
        if (s != CVR_OK) return s;
        src = tmp.u8;
    }
    png_io *io = calloc(1, sizeof *io);
    if (io) {
        io->st.out = out;
        io->j.w = (png_uint_32)img->width;
        io->j.h = (png_uint_32)img->height;
        io->j.pix = malloc(npix * (size_t)channels);
        io->j.rows = malloc(sizeof *io->j.rows * io->j.h);
    }
    if (!io || !io->j.pix || !io->j.rows) {
        if (io) { free(io->j.pix); free(io->j.rows); free(io); }
        cvr_image_free(&tmp);
        return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", name);
    }
    for (size_t i = 0; i < npix; i++)
        for (int c = 0; c < channels; c++) io->j.pix[i * (size_t)channels + (size_t)c] = src[i * 4 + (size_t)c];
    cvr_image_free(&tmp);
    for (png_uint_32 y = 0; y < io->j.h; y++) io->j.rows[y] = io->j.pix + rowbytes * y;
    cvr_status s = encode_run(ctx, io, channels, name, out);
    png_destroy_write_struct(&io->j.png, &io->j.info);
    free(io->j.pix);
    free(io->j.rows);
    free(io);
    return s;
}
