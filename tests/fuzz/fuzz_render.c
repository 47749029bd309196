/* fuzz_render.c — libFuzzer harness: a tiny fuzzed grid (2..4 points a side, perturbed lattice or
 * raw float coordinates) rendered by the projection methods (cvr/method.h) into a framebuffer of
 * at most 32 x 32, one thread. Input: [config 3 bytes] then the grid, the view, the transfer
 * function and the options (harness.h's fz_grid, fz_view, fz_tf, fz_param). The config picks the
 * method, blend mode, framebuffer mode (u8, f32, both), depthless variant, order, multipass fit,
 * the cell selection and whether to draw twice; rarely an invalid value of each. Contract: see
 * harness.h; on success the float pixels lie in [0, 1], the counters and the visibility order
 * are consistent with the grid, and a second draw of the same view gives the same bytes. */
#include "harness.h"

static uint64_t fz_render_hash(const cvr_fb *fb)
{
    int w, h;
    cvr_fb_size(fb, &w, &h);
    size_t n = 4 * (size_t)w * (size_t)h;
    uint64_t x = 1469598103934665603ull;
    const uint8_t *u8 = cvr_fb_u8(fb);
    const float *f32 = cvr_fb_f32(fb);
    if (u8)
        for (size_t i = 0; i < n; i++) x = (x ^ u8[i]) * 1099511628211ull;
    if (f32) {
        const uint8_t *b = (const uint8_t *)f32;
        for (size_t i = 0; i < n * sizeof(float); i++) x = (x ^ b[i]) * 1099511628211ull;
    }
    return x;
}

static void fz_render_check_fb(const cvr_fb *fb, int w, int h, cvr_fb_mode mode)
{
    int fw, fh;
    cvr_fb_size(fb, &fw, &fh);
    FZ_CHECK(fw == w && fh == h && cvr_fb_get_mode(fb) == mode, "framebuffer size or mode");
    const float *f32 = cvr_fb_f32(fb);
    FZ_CHECK((cvr_fb_u8(fb) != NULL) == ((mode & CVR_FB_U8) != 0), "8-bit buffer presence");
    FZ_CHECK((f32 != NULL) == ((mode & CVR_FB_F32) != 0), "float buffer presence");
    if (f32)
        for (size_t i = 0; i < 4 * (size_t)w * (size_t)h; i++)
            FZ_CHECK(f32[i] >= 0.0f && f32[i] <= 1.0f, "float pixel outside [0, 1] (or NaN)");
}

int cvr_fuzz_render(const uint8_t *data, size_t size)
{
    static const cvr_fb_mode modes[4] = {CVR_FB_U8, CVR_FB_F32, CVR_FB_BOTH, CVR_FB_BOTH};
    fz_in f = fz_make(data, size);
    uint8_t c0 = fz_u8(&f), c1 = fz_u8(&f), c2 = fz_u8(&f);
    int method = c0 % 8 == 7 ? CVR_METHOD_COUNT : (c0 % 8) % CVR_METHOD_COUNT; /* 1 in 8 invalid */
    int blend = (c0 >> 3) % 8 == 7 ? 3 : ((c0 >> 3) % 8) % 3;
    cvr_fb_mode mode = modes[c1 & 3];
    int variant = c1 >> 2 & 1, order = c1 >> 3 & 1, fit = c1 >> 4 & 1;
    int select_mode = c1 >> 5 & 3; /* 0, 1: all; 2: fuzzed bytes; 3: none selected */
    int redraw = c1 >> 7;

    cvr_ctx *ctx = fz_ctx();
    cvr_grid *g = fz_grid(ctx, &f);
    if (!g) goto out_ctx;
    cvr_view_params vp = fz_view(&f, 32);
    cvr_tf *tf = fz_tf(ctx, &f, g);
    if (!tf) goto out_grid;
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    o.method = (cvr_method_id)method;
    o.intensity = fz_param(&f, 0.0, 4.0);
    o.opacity = fz_param(&f, 0.0, 4.0);
    o.unit_distance = fz_param(&f, -0.5, 2.0);
    o.variant = (cvr_depthless_variant)variant;
    o.order = (cvr_order_method)order;
    o.splat_overlap = (c2 & 1) ? fz_param(&f, 0.0, 2.0) : 0.0;
    o.blend = (cvr_blend_mode)blend;
    o.multipass_fit = (cvr_multipass_fit)fit;
    for (int c = 0; c < 4; c++) o.background[c] = (float)(fz_u8(&f) / 255.0);

    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    cvr_camera cam;
    cvr_ctx_clear(ctx);
    if (!fz_status(ctx, cvr_camera_fit(ctx, &vp, lo, hi, &cam), "cvr_camera_fit")) goto out_tf;
    FZ_CHECK(cam.width == vp.width && cam.height == vp.height, "camera size != the one asked");

    size_t ncells = cvr_grid_num_cells(g);
    cvr_renderer *r = (cvr_renderer *)&f; /* not NULL: the call must set it */
    cvr_ctx_clear(ctx);
    if (!fz_status(ctx, cvr_renderer_create(ctx, g, (cvr_method_id)method, &r), "cvr_renderer_create")) {
        FZ_CHECK(r == NULL, "cvr_renderer_create failed but left a renderer");
        FZ_CHECK(method == CVR_METHOD_COUNT || cvr_ctx_last_status(ctx) != CVR_ERR_ARG,
                 "a valid method refused as a bad argument");
        goto out_tf;
    }
    FZ_CHECK(r != NULL && (int)cvr_renderer_method(r) == method, "cvr_renderer_create");
    cvr_ctx_clear(ctx);
    FZ_CHECK(fz_status(ctx, cvr_renderer_set_threads(r, 1), "cvr_renderer_set_threads"), "set_threads(1) refused");
    cvr_ctx_clear(ctx);
    int viewed = fz_status(ctx, cvr_renderer_set_view(r, &cam, (cvr_order_method)order), "cvr_renderer_set_view");
    if (viewed) {
        size_t count = 0, cycles = 0;
        const uint32_t *ord = cvr_renderer_order(r, &count, &cycles);
        FZ_CHECK(count <= ncells && (count == 0 || ord != NULL), "visibility order length");
        uint8_t seen[64] = {0};
        for (size_t i = 0; i < count; i++) {
            FZ_CHECK(ord[i] < ncells, "visibility order names a cell beyond the grid");
            FZ_CHECK(!seen[ord[i]], "visibility order names a cell twice");
            seen[ord[i]] = 1;
        }
    }

    cvr_fb *fb = (cvr_fb *)&f;
    cvr_ctx_clear(ctx);
    if (!fz_status(ctx, cvr_fb_create(ctx, cam.width, cam.height, mode, &fb), "cvr_fb_create")) {
        FZ_CHECK(fb == NULL, "cvr_fb_create failed but left a framebuffer");
        goto out_r;
    }
    cvr_raster *ra = (cvr_raster *)&f;
    cvr_ctx_clear(ctx);
    if (!fz_status(ctx, cvr_raster_create(ctx, fb, &ra), "cvr_raster_create")) {
        FZ_CHECK(ra == NULL, "cvr_raster_create failed but left a raster");
        goto out_fb;
    }
    FZ_CHECK(cvr_raster_threads(ra, 1) == CVR_OK, "raster threads(1) refused");

    uint8_t sel[64];
    const uint8_t *select = NULL;
    if (select_mode == 2) {
        for (size_t c = 0; c < ncells; c++) sel[c] = fz_u8(&f) & 1;
        select = sel;
    } else if (select_mode == 3) {
        memset(sel, 0, sizeof sel);
        select = sel;
    }

    cvr_fb_clear(fb, o.background[0], o.background[1], o.background[2], o.background[3]);
    cvr_ctx_clear(ctx);
    cvr_status st = cvr_renderer_draw(r, tf, &o, ra, select);
    if (fz_status(ctx, st, "cvr_renderer_draw")) {
        FZ_CHECK(viewed, "cvr_renderer_draw succeeded without a view");
        FZ_CHECK(method != CVR_METHOD_COUNT && blend != 3, "an invalid method or blend mode was drawn");
        fz_render_check_fb(fb, cam.width, cam.height, mode);
        cvr_render_counters rc;
        cvr_renderer_counters(r, &rc);
        FZ_CHECK(rc.views == 1 && rc.draws == 1, "counters views / draws");
        FZ_CHECK(rc.cells_drawn + rc.cells_skipped <= ncells, "more cells drawn and skipped than the grid has");
        if (select_mode == 3) FZ_CHECK(rc.cells_drawn == 0, "cells drawn with an empty selection");
        if (method == CVR_METHOD_INCOHERENT) {
            cvr_degenerate_report dr;
            cvr_ctx_clear(ctx);
            FZ_CHECK(fz_status(ctx, cvr_renderer_degenerate(r, &dr), "cvr_renderer_degenerate"), "degenerate report");
            FZ_CHECK(dr.hull_fan <= dr.degenerate && dr.degenerate <= ncells, "degenerate counts");
            FZ_CHECK(dr.listed <= CVR_DEGENERATE_LIST && dr.listed <= dr.degenerate, "degenerate list length");
            for (size_t i = 0; i < dr.listed; i++) FZ_CHECK(dr.cell[i] < ncells, "degenerate cell beyond the grid");
        }
        if (redraw) { /* the same view drawn again: the same bytes (no state left behind) */
            uint64_t h1 = fz_render_hash(fb);
            cvr_fb_clear(fb, o.background[0], o.background[1], o.background[2], o.background[3]);
            cvr_ctx_clear(ctx);
            FZ_CHECK(fz_status(ctx, cvr_renderer_draw(r, tf, &o, ra, select), "cvr_renderer_draw (again)"),
                     "a second draw of the same view failed");
            FZ_CHECK(fz_render_hash(fb) == h1, "a second draw of the same view gave other bytes");
        }
    }
    cvr_raster_destroy(ra);
out_fb:
    cvr_fb_destroy(fb);
out_r:
    cvr_renderer_destroy(r);
out_tf:
    cvr_tf_destroy(tf);
out_grid:
    cvr_grid_destroy(g);
out_ctx:
    cvr_ctx_destroy(ctx);
    return 0;
}

#ifndef CVR_FUZZ_NO_MAIN
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) { return cvr_fuzz_render(data, size); }
#endif
