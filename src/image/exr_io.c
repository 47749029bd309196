/* exr_io.c — OpenEXR encode/decode through OpenEXRCore's C API, from and to memory (custom
 * read/write callbacks), with an error handler that keeps OpenEXR's messages in the stream
 * state instead of printing them. Rules E1, E2 (and I2, I3) are stated in cvr/image.h.
 * Holds the float "shadow" images of the emulated pipeline. Omits tiles, deep data, multi-part
 * writing, mipmaps and any channel other than R,G,B,A (and Y when reading). */
#include "cvr/image.h"
#include "core/ctx_internal.h"
#include "image_internal.h"
#include <openexr.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct exr_stream {
    const unsigned char *data; /* read: input */
    size_t size;
    cvr__buf *out;             /* write: output */
    exr_result_t code;         /* first error OpenEXR reported */
    char msg[256];             /* and its message */
} exr_stream;

static void on_error(exr_const_context_t ectx, exr_result_t code, const char *msg)
{
    void *ud = NULL;
    if (exr_get_user_data(ectx, &ud) != EXR_ERR_SUCCESS || !ud) return;
    exr_stream *st = ud;
    if (st->msg[0]) return;
    st->code = code;
    snprintf(st->msg, sizeof st->msg, "%s", msg ? msg : exr_get_default_error_message(code));
}

static int64_t read_cb(exr_const_context_t ectx, void *ud, void *buf, uint64_t sz, uint64_t off,
                       exr_stream_error_func_ptr_t err)
{
    (void)ectx;
    (void)err;
    exr_stream *st = ud;
    if (off >= st->size) return 0;
    uint64_t avail = st->size - off;
    uint64_t n = sz < avail ? sz : avail;
    memcpy(buf, st->data + off, (size_t)n);
    return (int64_t)n;
}

static int64_t size_cb(exr_const_context_t ectx, void *ud)
{
    (void)ectx;
    return (int64_t)((exr_stream *)ud)->size;
}

static int64_t write_cb(exr_const_context_t ectx, void *ud, const void *buf, uint64_t sz, uint64_t off,
                        exr_stream_error_func_ptr_t err)
{
    (void)ectx;
    (void)err;
    exr_stream *st = ud;
    if (sz > SIZE_MAX || off > SIZE_MAX || cvr__buf_put(st->out, (size_t)off, buf, (size_t)sz) != 0) return -1;
    return (int64_t)sz;
}

int cvr__is_exr(const unsigned char *d, size_t n)
{
    static const unsigned char magic[4] = {0x76, 0x2f, 0x31, 0x01};
    if (n == 0) return 0;
    return memcmp(d, magic, n < 4 ? n : 4) == 0;
}

/* Map an OpenEXR failure to a cvr status with a message naming the file and the step. */
static cvr_status exr_fail(cvr_ctx *ctx, const char *name, const exr_stream *st, exr_result_t rv, const char *what)
{
    const char *m = st->msg[0] ? st->msg : exr_get_default_error_message(rv);
    if (rv == EXR_ERR_OUT_OF_MEMORY || (st->out && st->out->failed))
        return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory while %s", name, what);
    return cvr__error(ctx, CVR_ERR_LIB, "%s: OpenEXR: %s (%s, while %s)", name, m, exr_get_error_code_as_string(rv), what);
}

/* ---- writing (rule E1) ---- */

static const char *const file_channels[4] = {"A", "B", "G", "R"}; /* E1: alphabetical file order */
static const int file_to_rgba[4] = {3, 2, 1, 0};

/* E3: a chunk whose compressed form is not smaller than its raw (packed) bytes is written raw.
 * Every reader, OpenEXR's own included, takes a chunk whose stored size equals its unpacked size
 * as uncompressed; OpenEXRCore 3.1 writes the zlib output even when it is exactly as long, which
 * then reads back as garbage. The library's compressor runs first (it is kept in `hook`). */
typedef struct compress_hook {
    exr_result_t (*compress)(exr_encode_pipeline_t *enc);
} compress_hook;

static exr_result_t compress_or_store(exr_encode_pipeline_t *enc)
{
    const compress_hook *h = enc->encoding_user_data;
    exr_result_t rv = h->compress ? h->compress(enc) : EXR_ERR_SUCCESS;
    if (rv != EXR_ERR_SUCCESS) return rv;
    if (enc->compressed_buffer && enc->compressed_buffer != enc->packed_buffer &&
        enc->compressed_bytes >= enc->packed_bytes && enc->compressed_alloc_size >= enc->packed_bytes) {
        memcpy(enc->compressed_buffer, enc->packed_buffer, (size_t)enc->packed_bytes);
        enc->compressed_bytes = (size_t)enc->packed_bytes;
    }
    return EXR_ERR_SUCCESS;
}

static cvr_status encode_part(cvr_ctx *ctx, exr_context_t f, exr_stream *st, const cvr_image *img, int half,
                              unsigned char *planes[4], const char *name)
{
    int w = img->width, h = img->height;
    int part = 0;
    exr_result_t rv = exr_add_part(f, NULL, EXR_STORAGE_SCANLINE, &part);
    if (rv == EXR_ERR_SUCCESS) rv = exr_initialize_required_attr_simple(f, part, w, h, EXR_COMPRESSION_ZIP);
    for (int c = 0; c < 4 && rv == EXR_ERR_SUCCESS; c++)
        rv = exr_add_channel(f, part, file_channels[c], half ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT,
                             c == 0 ? EXR_PERCEPTUALLY_LINEAR : EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1);
    if (rv == EXR_ERR_SUCCESS) rv = exr_write_header(f);
    if (rv != EXR_ERR_SUCCESS) return exr_fail(ctx, name, st, rv, "writing the header");
    int32_t spc = 0;
    rv = exr_get_scanlines_per_chunk(f, part, &spc);
    if (rv != EXR_ERR_SUCCESS || spc <= 0) return exr_fail(ctx, name, st, rv, "querying scanlines per chunk");
    size_t esz = half ? 2 : 4;
    exr_encode_pipeline_t enc = EXR_ENCODE_PIPELINE_INITIALIZER;
    compress_hook hook = {NULL};
    int have_enc = 0;
    cvr_status s = CVR_OK;
    for (int y = 0; y < h && s == CVR_OK; y += spc) {
        exr_chunk_info_t ci;
        rv = exr_write_scanline_chunk_info(f, part, y, &ci);
        if (rv == EXR_ERR_SUCCESS) {
            if (!have_enc) {
                rv = exr_encoding_initialize(f, part, &ci, &enc);
                if (rv == EXR_ERR_SUCCESS) have_enc = 1;
            } else {
                rv = exr_encoding_update(f, part, &ci, &enc);
            }
        }
        if (rv == EXR_ERR_SUCCESS) {
            for (int c = 0; c < enc.channel_count; c++) {
                exr_coding_channel_info_t *ch = &enc.channels[c];
                int k = -1;
                for (int q = 0; q < 4; q++)
                    if (strcmp(ch->channel_name, file_channels[q]) == 0) k = q;
                if (k < 0) { rv = EXR_ERR_INVALID_ARGUMENT; break; }
                ch->user_data_type = half ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT;
                ch->user_bytes_per_element = (int16_t)esz;
                ch->user_pixel_stride = (int32_t)esz;
                ch->user_line_stride = (int32_t)(esz * (size_t)w);
                ch->encode_from_ptr = planes[k] + (size_t)(ci.start_y) * (size_t)w * esz;
            }
        }
        if (rv == EXR_ERR_SUCCESS) rv = exr_encoding_choose_default_routines(f, part, &enc);
        if (rv == EXR_ERR_SUCCESS && enc.compress_fn && enc.compress_fn != compress_or_store) {
            hook.compress = enc.compress_fn; /* the routine chosen for this chunk (E3) */
            enc.encoding_user_data = &hook;
            enc.compress_fn = compress_or_store;
        }
        if (rv == EXR_ERR_SUCCESS) rv = exr_encoding_run(f, part, &enc);
        if (rv != EXR_ERR_SUCCESS) s = exr_fail(ctx, name, st, rv, "encoding pixels");
    }
    if (have_enc) exr_encoding_destroy(f, &enc);
    return s;
}

cvr_status cvr__exr_encode(cvr_ctx *ctx, const cvr_image *img, int half, const char *name, cvr__buf *out)
{
    if (half != 0 && half != 1) return cvr__error(ctx, CVR_ERR_ARG, "%s: EXR half flag must be 0 or 1, got %d", name, half);
    size_t w = (size_t)img->width, npix = w * (size_t)img->height, esz = half ? 2 : 4;
    unsigned char *planes[4] = {0};
    for (int k = 0; k < 4; k++) {
        planes[k] = malloc(npix * esz);
        if (!planes[k]) {
            for (int q = 0; q < k; q++) free(planes[q]);
            return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", name);
        }
    }
    /* E1: planar file-order channels; u8 -> float by I2, float -> half by I3. */
    for (size_t i = 0; i < npix; i++) {
        for (int k = 0; k < 4; k++) {
            size_t src = i * 4 + (size_t)file_to_rgba[k];
            float v = img->type == CVR_PIXEL_U8 ? (float)img->u8[src] / 255.0f : img->f32[src];
            if (half) {
                uint16_t hv = cvr_half_from_float(v);
                memcpy(planes[k] + i * 2, &hv, 2);
            } else {
                memcpy(planes[k] + i * 4, &v, 4);
            }
        }
    }
    exr_stream st;
    memset(&st, 0, sizeof st);
    st.out = out;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = on_error;
    init.user_data = &st;
    init.write_fn = write_cb;
    exr_context_t f = NULL;
    cvr_status s;
    exr_result_t rv = exr_start_write(&f, name, EXR_WRITE_FILE_DIRECTLY, &init);
    if (rv != EXR_ERR_SUCCESS) {
        s = exr_fail(ctx, name, &st, rv, "starting to write");
    } else {
        s = encode_part(ctx, f, &st, img, half, planes, name);
    }
    if (f) {
        rv = exr_finish(&f);
        if (s == CVR_OK && rv != EXR_ERR_SUCCESS) s = exr_fail(ctx, name, &st, rv, "finishing the file");
    }
    if (s == CVR_OK && out->failed) s = cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", name);
    for (int k = 0; k < 4; k++) free(planes[k]);
    return s;
}

/* ---- reading (rule E2) ---- */

static cvr_status decode_part(cvr_ctx *ctx, exr_context_t f, exr_stream *st, const char *name, cvr_image *out)
{
    int nparts = 0;
    exr_result_t rv = exr_get_count(f, &nparts);
    if (rv != EXR_ERR_SUCCESS || nparts < 1) return exr_fail(ctx, name, st, rv, "counting parts");
    exr_storage_t storage;
    rv = exr_get_storage(f, 0, &storage);
    if (rv != EXR_ERR_SUCCESS) return exr_fail(ctx, name, st, rv, "reading the storage type");
    if (storage != EXR_STORAGE_SCANLINE)
        return cvr__error(ctx, CVR_ERR_UNSUPPORTED, "%s: EXR part 0 is not scanline storage (tiled or deep images are not supported)", name);
    exr_attr_box2i_t dw;
    rv = exr_get_data_window(f, 0, &dw);
    if (rv != EXR_ERR_SUCCESS) return exr_fail(ctx, name, st, rv, "reading the data window");
    long long w = (long long)dw.max.x - dw.min.x + 1, h = (long long)dw.max.y - dw.min.y + 1;
    if (!cvr__image_dims_ok(w, h))
        return cvr__error(ctx, CVR_ERR_DIMS, "%s: EXR data window %lldx%lld is outside the limits (%d per side, %zu pixels)",
                          name, w, h, CVR_IMAGE_MAX_DIM, (size_t)CVR_IMAGE_MAX_PIXELS);
    cvr_status ls = cvr__limit(ctx, CVR__LIM_PIXELS, (uint64_t)w * (uint64_t)h, name);
    if (ls != CVR_OK) return ls;
    const exr_attr_chlist_t *chl = NULL;
    rv = exr_get_channels(f, 0, &chl);
    if (rv != EXR_ERR_SUCCESS || !chl) return exr_fail(ctx, name, st, rv, "reading the channel list");
    /* E2: find R,G,B,A,Y by exact name; reject subsampling. */
    static const char *const want[5] = {"R", "G", "B", "A", "Y"};
    int have[5] = {0};
    for (int i = 0; i < chl->num_channels; i++) {
        const exr_attr_chlist_entry_t *e = &chl->entries[i];
        for (int k = 0; k < 5; k++) {
            if (!e->name.str || strcmp(e->name.str, want[k]) != 0) continue;
            if (e->x_sampling != 1 || e->y_sampling != 1)
                return cvr__error(ctx, CVR_ERR_UNSUPPORTED, "%s: EXR channel %s is subsampled (%d x %d)", name, want[k],
                                  e->x_sampling, e->y_sampling);
            have[k] = 1;
        }
    }
    int gray = !(have[0] && have[1] && have[2]);
    if (gray && !have[4])
        return cvr__error(ctx, CVR_ERR_UNSUPPORTED, "%s: EXR has no R, G and B channels (and no Y channel)", name);
    int32_t spc = 0;
    rv = exr_get_scanlines_per_chunk(f, 0, &spc);
    if (rv != EXR_ERR_SUCCESS || spc <= 0) return exr_fail(ctx, name, st, rv, "querying scanlines per chunk");

    cvr_status s = cvr_image_alloc(ctx, out, (int)w, (int)h, CVR_PIXEL_F32);
    if (s != CVR_OK) return s;
    size_t npix = (size_t)w * (size_t)h;
    /* Decode into planar float buffers (one per R,G,B,A), then interleave here: the library's
     * interleaving fast paths are not used, so channel placement never depends on them. */
    float *planes[4] = {0};
    for (int k = 0; k < 4; k++) {
        planes[k] = malloc(npix * sizeof(float));
        if (!planes[k]) {
            for (int q = 0; q < k; q++) free(planes[q]);
            return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory for %lldx%lld EXR", name, w, h);
        }
    }
    for (size_t i = 0; i < npix; i++) planes[3][i] = 1.0f; /* E2: missing A -> 1 */
    /* Ignored channels are decoded into a scratch chunk (OpenEXR 3.1's generic unpacker does not
     * accept NULL destinations). */
    float *scratch = malloc((size_t)w * (size_t)spc * sizeof(float));
    if (!scratch) {
        for (int k = 0; k < 4; k++) free(planes[k]);
        return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", name);
    }

    exr_decode_pipeline_t dec = EXR_DECODE_PIPELINE_INITIALIZER;
    int have_dec = 0;
    for (long long y = dw.min.y; y <= dw.max.y && s == CVR_OK; y += spc) {
        exr_chunk_info_t ci;
        rv = exr_read_scanline_chunk_info(f, 0, (int)y, &ci);
        if (rv == EXR_ERR_SUCCESS && ci.data_offset + ci.packed_size > st->size) {
            s = cvr__error(ctx, CVR_ERR_TRUNCATED, "%s: truncated EXR: chunk for scanline %lld needs bytes %llu..%llu, file has %zu",
                           name, y, (unsigned long long)ci.data_offset,
                           (unsigned long long)(ci.data_offset + ci.packed_size), st->size);
            break;
        }
        if (rv == EXR_ERR_SUCCESS) {
            if (!have_dec) {
                rv = exr_decoding_initialize(f, 0, &ci, &dec);
                if (rv == EXR_ERR_SUCCESS) have_dec = 1;
            } else {
                rv = exr_decoding_update(f, 0, &ci, &dec);
            }
        }
        if (rv == EXR_ERR_SUCCESS) {
            long long row = (long long)ci.start_y - dw.min.y;
            if (row < 0 || ci.height > spc || row + ci.height > h || ci.width != w) rv = EXR_ERR_CORRUPT_CHUNK;
            for (int c = 0; c < dec.channel_count && rv == EXR_ERR_SUCCESS; c++) {
                exr_coding_channel_info_t *ch = &dec.channels[c];
                int comp = -1;
                if (!gray) {
                    for (int k = 0; k < 4; k++)
                        if (strcmp(ch->channel_name, want[k]) == 0) comp = k;
                } else {
                    if (strcmp(ch->channel_name, "Y") == 0) comp = 0;
                    else if (strcmp(ch->channel_name, "A") == 0) comp = 3;
                }
                ch->user_data_type = EXR_PIXEL_FLOAT;
                ch->user_bytes_per_element = 4;
                ch->user_pixel_stride = 4;
                ch->user_line_stride = (int32_t)(4 * w);
                ch->decode_to_ptr = comp < 0 ? (uint8_t *)scratch : (uint8_t *)(planes[comp] + (size_t)row * (size_t)w);
            }
        }
        if (rv == EXR_ERR_SUCCESS) rv = exr_decoding_choose_default_routines(f, 0, &dec);
        if (rv == EXR_ERR_SUCCESS) rv = exr_decoding_run(f, 0, &dec);
        if (rv != EXR_ERR_SUCCESS) s = exr_fail(ctx, name, st, rv, "decoding pixels");
    }
    if (have_dec) exr_decoding_destroy(f, &dec);
    if (s == CVR_OK) {
        const float *src[4] = {planes[0], gray ? planes[0] : planes[1], gray ? planes[0] : planes[2], planes[3]};
        for (size_t i = 0; i < npix; i++)
            for (int k = 0; k < 4; k++) out->f32[i * 4 + (size_t)k] = src[k][i];
    }
    for (int k = 0; k < 4; k++) free(planes[k]);
    free(scratch);
    return s;
}

/* ---- truncation pre-check (reading) ----
 * OpenEXR reads headers in blocks and reports a short file in several ways, so before handing
 * the data to it we walk the header, the chunk offset table and each chunk's leader ourselves,
 * only to say precisely "truncated" (CVR_ERR_TRUNCATED) when the data ends early. Anything else
 * odd is left for OpenEXR to judge. Single-part scanline files get the full walk. */

static uint32_t rd32(const unsigned char *p) { return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24; }

static cvr_status exr_precheck(cvr_ctx *ctx, const unsigned char *d, size_t n, const char *name)
{
    if (n < 8) return cvr__error(ctx, CVR_ERR_TRUNCATED, "%s: truncated EXR: %zu bytes, the magic and version need 8", name, n);
    uint32_t flags = rd32(d + 4);
    int simple = !(flags & 0x1a00u); /* not tiled (0x200), deep (0x800) or multi-part (0x1000) */
    size_t pos = 8;
    int have_dw = 0, comp = -1;
    int32_t dw[4] = {0};
    for (;;) {
        if (pos >= n) return cvr__error(ctx, CVR_ERR_TRUNCATED, "%s: truncated EXR: the header is cut at byte %zu", name, n);
        if (d[pos] == 0) { pos++; break; } /* end of header */
        const unsigned char *nm = d + pos;
        const unsigned char *z1 = memchr(nm, 0, n - pos);
        if (!z1) return cvr__error(ctx, CVR_ERR_TRUNCATED, "%s: truncated EXR: the header is cut at byte %zu", name, n);
        const unsigned char *ty = z1 + 1;
        const unsigned char *z2 = ty < d + n ? memchr(ty, 0, (size_t)(d + n - ty)) : NULL;
        if (!z2 || (size_t)(d + n - (z2 + 1)) < 4)
            return cvr__error(ctx, CVR_ERR_TRUNCATED, "%s: truncated EXR: the header is cut at byte %zu", name, n);
        uint32_t asz = rd32(z2 + 1);
        size_t data = (size_t)(z2 + 5 - d);
        if (asz > 0x7fffffffu) return CVR_OK; /* corrupt, not short: OpenEXR will say so */
        if (n - data < asz)
            return cvr__error(ctx, CVR_ERR_TRUNCATED, "%s: truncated EXR: header attribute '%s' needs bytes %zu..%zu, file has %zu",
                              name, (const char *)nm, data, data + asz, n);
        if (strcmp((const char *)nm, "dataWindow") == 0 && asz == 16) {
            for (int k = 0; k < 4; k++) dw[k] = (int32_t)rd32(d + data + 4 * (size_t)k);
            have_dw = 1;
        }
        if (strcmp((const char *)nm, "compression") == 0 && asz == 1) comp = d[data];
        pos = data + asz;
    }
    if (!simple || !have_dw || comp < 0 || comp > 9) return CVR_OK;
    static const int lines_per_chunk[10] = {1, 1, 1, 16, 32, 16, 32, 32, 32, 256}; /* NONE..DWAB */
    long long h = (long long)dw[3] - dw[1] + 1, w = (long long)dw[2] - dw[0] + 1;
    if (!cvr__image_dims_ok(w, h))
        return cvr__error(ctx, CVR_ERR_DIMS, "%s: EXR data window %lldx%lld is outside the limits (%d per side, %zu pixels)",
                          name, w, h, CVR_IMAGE_MAX_DIM, (size_t)CVR_IMAGE_MAX_PIXELS);
    size_t chunks = (size_t)((h + lines_per_chunk[comp] - 1) / lines_per_chunk[comp]);
    if ((n - pos) / 8 < chunks)
        return cvr__error(ctx, CVR_ERR_TRUNCATED, "%s: truncated EXR: the offset table of %zu chunks needs bytes %zu..%zu, file has %zu",
                          name, chunks, pos, pos + chunks * 8, n);
    for (size_t c = 0; c < chunks; c++) {
        uint64_t off = (uint64_t)rd32(d + pos + 8 * c) | (uint64_t)rd32(d + pos + 8 * c + 4) << 32;
        if (off < pos + chunks * 8) continue; /* a bad offset: OpenEXR's to report */
        if (off >= n || n - off < 8)
            return cvr__error(ctx, CVR_ERR_TRUNCATED, "%s: truncated EXR: chunk %zu starts at byte %llu, file has %zu", name, c,
                              (unsigned long long)off, n);
        uint32_t psz = rd32(d + off + 4);
        if (psz <= 0x7fffffffu && n - off - 8 < psz)
            return cvr__error(ctx, CVR_ERR_TRUNCATED, "%s: truncated EXR: chunk %zu needs bytes %llu..%llu, file has %zu", name, c,
                              (unsigned long long)off, (unsigned long long)(off + 8 + psz), n);
    }
    return CVR_OK;
}

cvr_status cvr__exr_decode(cvr_ctx *ctx, const unsigned char *d, size_t n, const char *name, cvr_image *out)
{
    memset(out, 0, sizeof *out);
    cvr_status s = exr_precheck(ctx, d, n, name);
    if (s != CVR_OK) return s;
    exr_stream st;
    memset(&st, 0, sizeof st);
    st.data = d;
    st.size = n;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = on_error;
    init.user_data = &st;
    init.read_fn = read_cb;
    init.size_fn = size_cb;
    init.flags = EXR_CONTEXT_FLAG_DISABLE_CHUNK_RECONSTRUCTION;
    init.max_image_width = CVR_IMAGE_MAX_DIM;
    init.max_image_height = CVR_IMAGE_MAX_DIM;
    exr_context_t f = NULL;
    exr_result_t rv = exr_start_read(&f, name, &init);
    if (rv != EXR_ERR_SUCCESS) s = exr_fail(ctx, name, &st, rv, "reading the header");
    else s = decode_part(ctx, f, &st, name, out);
    if (f) exr_finish(&f);
    if (s != CVR_OK) cvr_image_free(out);
    return s;
}
