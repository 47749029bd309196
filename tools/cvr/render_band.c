/* render_band.c — `cvr render --band C,W[,R,G,B,A] [--band-cycle N]`: the paper's §4 banded
 * transfer function through the 256 × 256 min/max cell index (include/cvr/band.h): only the
 * cells the band can reach are drawn, and cycling moves the band's centre through the scalar
 * range frame by frame (a "moving fuzzy isosurface"). On a multi-block input (cli_mb_render.h)
 * the band's transfer function spans every block's range and each block has its own index. */
#include "cli_mb_render.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int cli_parse_band(const char *sub, const char *arg, cli_band *b)
{
    double v[6];
    const int n = cli_parse_list(arg, v, 6);
    if (n != 2 && n != 6) {
        cli_error(sub, "--band: expected C,W or C,W,R,G,B,A (numbers), got '%s'", arg);
        return -1;
    }
    int ok = v[0] >= 0.0 && v[0] <= 1.0 && v[1] > 0.0 && v[1] <= 1.0;
    if (n == 6) ok &= v[2] >= 0.0 && v[2] <= 1.0 && v[3] >= 0.0 && v[3] <= 1.0 && v[4] >= 0.0 && v[4] <= 1.0 &&
                      v[5] >= 0.0;
    if (!ok) {
        cli_error(sub, "--band: centre in [0, 1], half width in (0, 1], colour in [0, 1] and opacity >= 0 "
                       "expected, got '%s'", arg);
        return -1;
    }
    b->on = 1;
    b->centre = v[0];
    b->half_width = v[1];
    b->has_colour = n == 6;
    for (int k = 0; k < 4; k++) b->rgba[k] = n == 6 ? v[2 + k] : 0.0;
    return 0;
}

/* OUT.png -> OUT-007.png (frame k of several), else the path itself. */
static void frame_path(const char *out, int k, int frames, char *buf, size_t n)
{
    if (frames <= 1) {
        snprintf(buf, n, "%s", out);
        return;
    }
    const char *dot = strrchr(out, '.');
    int stem = dot ? (int)(dot - out) : (int)strlen(out);
    snprintf(buf, n, "%.*s-%03d%s", stem, out, k, dot ? dot : "");
}

/* B4: frame k of N has its centre at C + k/N of the range, wrapped into [0, 1) (*c), in scalar
 * units *ca +- *wa over [smin, smin + span]; its transfer function (B3) into *btf: the given
 * colour and opacity, else the transfer function's at the centre, colour clamped to [0, 1]. */
static cvr_status band_frame(cvr_ctx *ctx, const cvr_tf *tf, const cli_band *b, int k, double smin, double span,
                             double *c, double *ca, double *wa, cvr_tf **btf)
{
    *c = b->centre + (double)k / (double)b->frames;
    if (b->frames > 1) *c -= floor(*c);
    *ca = smin + *c * span;
    *wa = b->half_width * span;
    double rgba[4];
    if (b->has_colour) memcpy(rgba, b->rgba, sizeof rgba);
    else cvr_tf_eval(tf, *ca, rgba); /* the transfer function's colour and opacity at the centre */
    for (int q = 0; q < 3; q++) rgba[q] = rgba[q] < 0.0 ? 0.0 : (rgba[q] > 1.0 ? 1.0 : rgba[q]);
    return cvr_tf_create_band(ctx, *ca, *wa, rgba, rgba[3], btf);
}

/* O1: a frame's image from the buffer of the output's kind, else the one there is; cvr explore
 * (held): its PNG into memory, else the file of frame k. 0, or -1 printed. */
static int band_write(const char *sub, cvr_ctx *ctx, const cvr_fb *fb, int is_png, const cli_band_held *held,
                      const char *path, cvr_image *img)
{
    cvr_pixel_type which = is_png ? CVR_PIXEL_U8 : CVR_PIXEL_F32;
    if (which == CVR_PIXEL_U8 && !cvr_fb_u8(fb)) which = CVR_PIXEL_F32;
    if (which == CVR_PIXEL_F32 && !cvr_fb_f32(fb)) which = CVR_PIXEL_U8;
    cvr_image_free(img);
    cvr_status st = cvr_fb_to_image(ctx, fb, which, img);
    if (st == CVR_OK)
        st = held ? cvr_image_encode_png(ctx, img, 3, held->png, held->png_len)
                  : is_png ? cvr_image_write_png(ctx, path, img, 3) : cvr_image_write_exr(ctx, path, img, 0);
    if (st) {
        cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
        return -1;
    }
    return 0;
}

int cli_render_band(const char *sub, cvr_ctx *ctx, const cvr_grid *g, cvr_renderer *r, cvr_raster *ra, cvr_fb *fb,
                    const cvr_tf *tf, const cvr_render_opts *ro, const cli_band *b, const char *outpath, int is_png,
                    int timings, const uint8_t *mask, int origins, const cvr_camera *cam, const cli_band_held *held)
{
    int rc = 2;
    cvr_band_index *idx = NULL;
    cvr_tf *btf = NULL;
    cvr_image img = {0, 0, CVR_PIXEL_U8, NULL, NULL};
    const size_t nc = cvr_grid_num_cells(g);
    uint8_t *sel = malloc(nc ? nc : 1);
    char path[4096];
    double t0 = now_s();
    const cvr_band_index *ix = held ? held->index : NULL; /* one held by the caller (cvr explore), else made here */
    if (!sel || (!ix && cvr_band_index_create(ctx, g, &idx))) {
        cli_error(sub, "%s", sel ? cvr_ctx_errmsg(ctx) : "out of memory");
        goto done;
    }
    if (!ix) ix = idx;
    const double t_index = now_s() - t0;
    if (timings && !held) printf("band index: %zu cells in 256 x 256 buckets, %.4f s\n", nc, t_index);
    double smin, smax;
    cvr_grid_scalar_range(g, &smin, &smax);
    const double span = smax > smin ? smax - smin : 1.0;
    for (int k = 0; k < b->frames; k++) {
        double c, ca, wa;
        cvr_tf_destroy(btf);
        btf = NULL;
        size_t count = 0;
        t0 = now_s();
        if (band_frame(ctx, tf, b, k, smin, span, &c, &ca, &wa, &btf) ||
            cvr_band_index_select(ctx, ix, ca - wa, ca + wa, sel, &count)) {
            cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
            goto done;
        }
        if (mask) { /* with --box: the cells of both */
            count = 0;
            for (size_t q = 0; q < nc; q++) count += (sel[q] &= mask[q]);
        }
        const double t_sel = now_s() - t0;
        cvr_fb_clear(fb, ro->background[0], ro->background[1], ro->background[2], ro->background[3]);
        if (cvr_renderer_draw(r, btf, ro, ra, sel) ||
            (origins && (cvr_draw_cell_origins(ctx, g, cam, tf, sel, ra, NULL) || cvr_raster_flush(ra)))) {
            cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
            goto done;
        }
        if (!held) frame_path(outpath, k, b->frames, path, sizeof path);
        if (band_write(sub, ctx, fb, is_png, held, path, &img)) goto done;
        if (held) break; /* cvr explore: the one frame's PNG into memory (the bytes the file would have), silently */
        printf("band %d: centre %.4f half width %.4f (scalar %g +- %g): %zu of %zu cells", k, c, b->half_width, ca, wa,
               count, nc);
        if (timings) {
            cvr_render_timings t;
            cvr_renderer_timings(r, &t);
            printf(", select %.4f s, render %.4f s", t_sel, t.render_s);
        }
        printf("\nwrote: %s\n", path);
    }
    rc = 0;
done:
    cvr_image_free(&img);
    cvr_tf_destroy(btf);
    cvr_band_index_destroy(idx);
    free(sel);
    return rc;
}

int cli_render_band_blocks(const char *sub, cvr_ctx *ctx, const cvr_multiblock *mb, cvr_raster *ra, cvr_fb *fb,
                           const cvr_tf *tf, const cvr_render_opts *ro, int threads, const cli_band *b,
                           const char *outpath, int is_png, int timings, const uint8_t *mask, int origins,
                           const cvr_camera *cam, cvr_band_index *const *index, const cli_band_held *held)
{
    int rc = 2;
    const int nb = cvr_multiblock_num_blocks(mb);
    const size_t nc = cvr_multiblock_num_cells(mb);
    cvr_band_index **made = index ? NULL : calloc((size_t)nb, sizeof *made);
    const uint8_t **bsel = malloc((size_t)nb * sizeof *bsel);
    size_t *off = malloc((size_t)nb * sizeof *off);
    uint8_t *sel = malloc(nc ? nc : 1);
    cvr_tf *btf = NULL;
    cvr_image img = {0, 0, CVR_PIXEL_U8, NULL, NULL};
    char path[4096];
    if (!sel || !bsel || !off || (!index && !made)) {
        cli_error(sub, "out of memory");
        goto done;
    }
    double t0 = now_s();
    for (int k = 0; k < nb; k++) { /* B1: each block's index over its own range (B2 then selects a superset) */
        off[k] = cvr_multiblock_cell_offset(mb, k);
        bsel[k] = sel + off[k];
        if (!index && cvr_band_index_create(ctx, cvr_multiblock_block(mb, k), &made[k])) {
            cli_error(sub, "block %d of %d: %s", k, nb, cvr_ctx_errmsg(ctx));
            goto done;
        }
    }
    cvr_band_index *const *ix = index ? index : made;
    if (timings && !held)
        printf("band index: %zu cells of %d blocks in 256 x 256 buckets each, %.4f s\n", nc, nb, now_s() - t0);
    double smin, smax; /* the band's range is every block's: the same transfer function for all */
    cvr_multiblock_scalar_range(mb, &smin, &smax);
    const double span = smax > smin ? smax - smin : 1.0;
    for (int k = 0; k < b->frames; k++) {
        double c, ca, wa;
        cvr_tf_destroy(btf);
        btf = NULL;
        size_t count = 0;
        t0 = now_s();
        if (band_frame(ctx, tf, b, k, smin, span, &c, &ca, &wa, &btf)) {
            cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
            goto done;
        }
        for (int q = 0; q < nb; q++) {
            size_t n = 0;
            if (cvr_band_index_select(ctx, ix[q], ca - wa, ca + wa, sel + off[q], &n)) {
                cli_error(sub, "block %d of %d: %s", q, nb, cvr_ctx_errmsg(ctx));
                goto done;
            }
            count += n;
        }
        if (mask) { /* with --box: the cells of both */
            count = 0;
            for (size_t q = 0; q < nc; q++) count += (sel[q] &= mask[q]);
        }
        const double t_sel = now_s() - t0;
        cvr_mb_draw_info info;
        cvr_fb_clear(fb, ro->background[0], ro->background[1], ro->background[2], ro->background[3]);
        if (cvr_renderer_draw_multiblock_select(ctx, mb, ro->method, btf, ro, cam, threads, ra, bsel, &info)) {
            cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
            goto done;
        }
        if (origins && cli_draw_origins_blocks(sub, ctx, mb, cam, tf, sel, ra)) goto done;
        if (!held) frame_path(outpath, k, b->frames, path, sizeof path);
        if (band_write(sub, ctx, fb, is_png, held, path, &img)) goto done;
        if (held) break;
        printf("band %d: centre %.4f half width %.4f (scalar %g +- %g): %zu of %zu cells (%d blocks)", k, c,
               b->half_width, ca, wa, count, nc, nb);
        if (timings) printf(", select %.4f s, render %.4f s", t_sel, info.render_s);
        printf("\nwrote: %s\n", path);
    }
    rc = 0;
done:
    cvr_image_free(&img);
    cvr_tf_destroy(btf);
    for (int k = 0; made && k < nb; k++) cvr_band_index_destroy(made[k]);
    free(made);
    free(off);
    free(bsel);
    free(sel);
    return rc;
}
