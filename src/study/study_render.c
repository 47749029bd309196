/* study_render.c — one case of a study: a render through the emulated VGX pipeline with the
 * case's method, blend, framebuffer, dither and product rule (and rule B7 off where a case asks,
 * hook H7), and the oracle image beside it.
 * The same calls as `cvr render` and `cvr render --method raycast`, so a study row is what
 * those commands give for the same options.
 * Rules (multi-block input, issue 31):
 *   TG1 A PLOT3D multi-grid file is studied as every block (cvr/multiblock.h), as `cvr render`
 *       draws it (MB8 of tools/cvr/cmd_render.c): the camera fitted to the bounds of every
 *       block, the transfer function over the scalar range of every block, the default unit
 *       distance the union's bounding-box diagonal / 8; each method drawn by
 *       cvr_renderer_draw_multiblock (one visibility order across the blocks), the oracle
 *       cvr_multiblock_raycast_render (its double image rounded once to float, as the one-grid
 *       oracle's). Counters and seconds are cvr_mb_draw_info's, summed over the blocks. Rule B7
 *       off (hook H7) is a hook of one grid's renderer: such a case is a row with the reason.
 *   TG2 The interfaces are found once, at load, before any worker starts, so draws on several
 *       jobs only read the multi-block grid (cvr_mb_order_create finds them only when
 *       cvr_multiblock_interfaces_found says they were never looked for). */
#include "study/study_internal.h"
#include "cvr/raycast.h"
#include "methods/renderer_hooks.h" /* H7: rule B7 off for `cvr study blend --b7 off` */
#include "core/ctx_internal.h"
#include <stdio.h>
#include <string.h>

cvr_status cvr__study_camera(cvr_ctx *ctx, const cvr__study_grid *G, int w, int h, double az, double el,
                             cvr_camera *cam)
{
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = w;
    vp.height = h;
    vp.azimuth = az;
    vp.elevation = el;
    double lo[3], hi[3];
    cvr__study_grid_bounds(G, lo, hi); /* TG1: every block's */
    return cvr_camera_fit(ctx, &vp, lo, hi, cam);
}

cvr_status cvr__study_unit_truth(cvr_study *s, cvr__study_worker *w, const cvr__study_grid *G, double az, double el,
                                 double opacity, double unit_distance, cvr_camera *cam, cvr_image *truth, char *why,
                                 size_t why_size)
{
    int width, height;
    cvr__study_opt_size(s, &width, &height);
    why[0] = '\0';
    if (!cvr__study_grid_loaded(G)) {
        snprintf(why, why_size, "grid: %s", G->error ? G->error : "not loaded");
        return CVR_ERR_ARG;
    }
    cvr_status st = cvr__study_camera(w->ctx, G, width, height, az, el, cam);
    if (!st) st = cvr__study_oracle(w->ctx, G, G->tf, cam, opacity, unit_distance, s->threads, truth);
    if (st) snprintf(why, why_size, "oracle: %s: %s", cvr_status_str(st), cvr_ctx_errmsg(w->ctx));
    return st;
}

void cvr__study_fail_status(cvr_study *s, size_t c, cvr_ctx *ctx, cvr_status st)
{
    char msg[CVR__MSG_MAX + 64];
    snprintf(msg, sizeof msg, "%s: %s", cvr_status_str(st), cvr_ctx_errmsg(ctx));
    cvr__study_fail(s, c, msg);
}

const char *const cvr__study_blend_names[4] = {"linear", "multipass", "multipass-paper", "exact"};

void cvr__study_spec(const cvr_study *s, cvr__render_spec *sp, int method, int blend, double opacity,
                     double unit_distance)
{
    memset(sp, 0, sizeof *sp);
    sp->method = (cvr_method_id)method;
    sp->blend = blend == 0 ? CVR_BLEND_LINEAR : blend == 3 ? CVR_BLEND_EXACT : CVR_BLEND_MULTIPASS;
    sp->fit = blend == 2 ? CVR_MULTIPASS_PAPER : CVR_MULTIPASS_CONSISTENT;
    sp->fb = CVR_FB_U8;
    sp->product = CVR_PRODUCT_ROUND;
    sp->vertex_colour = CVR_VERTEX_MEAN;
    sp->opacity = opacity;
    sp->unit_distance = unit_distance;
    sp->order = CVR_ORDER_BFSDFS;
    sp->threads = s->threads;
}

void cvr__render_out_free(cvr__render_out *o)
{
    cvr_image_free(&o->u8);
    cvr_image_free(&o->f32);
}

/* TG1: the case over every block, into a new raster as the one-grid path below */
static cvr_status render_blocks(cvr_ctx *ctx, const cvr__study_grid *G, const cvr_tf *tf, const cvr_camera *cam,
                                const cvr__render_spec *spec, const cvr_render_opts *ro, cvr__render_out *out)
{
    if (spec->b7_off)
        return cvr__error(ctx, CVR_ERR_UNSUPPORTED,
                          "rule B7 off (hook H7) is a hook of one grid's renderer; not for multi-block input (%d blocks)",
                          cvr_multiblock_num_blocks(G->mb));
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    cvr_status st = cvr_fb_create(ctx, cam->width, cam->height, spec->fb, &fb);
    if (!st) st = cvr_raster_create(ctx, fb, &ra);
    if (!st) st = cvr_raster_threads(ra, spec->threads);
    if (!st) st = cvr_raster_dither(ra, spec->dither);
    if (!st) st = cvr_raster_product_rule(ra, spec->product);
    cvr_mb_draw_info info;
    if (!st) {
        cvr_fb_clear(fb, ro->background[0], ro->background[1], ro->background[2], ro->background[3]);
        st = cvr_renderer_draw_multiblock(ctx, G->mb, spec->method, tf, ro, cam, spec->threads, ra, &info); /* TG2 */
    }
    if (!st) {
        /* every block's draw ends with a flush: the case's counters are the new raster's totals */
        cvr_raster_stats last;
        cvr_raster_get_stats(ra, &last, &out->stats);
        out->counters.views = out->counters.draws = 1;
        out->counters.cells_drawn = info.cells_drawn;
        out->counters.cells_skipped = info.cells_skipped;
        out->counters.primitives = info.primitives;
        out->timings.sort_s = info.sort_s;
        out->timings.structures_s = info.structures_s;
        out->timings.render_s = info.render_s;
        if (cvr_fb_u8(fb)) st = cvr_fb_to_image(ctx, fb, CVR_PIXEL_U8, &out->u8);
        if (!st && cvr_fb_f32(fb)) st = cvr_fb_to_image(ctx, fb, CVR_PIXEL_F32, &out->f32);
    }
    if (st) cvr__render_out_free(out);
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
    return st;
}

cvr_status cvr__study_render(cvr_ctx *ctx, const cvr__study_grid *G, const cvr_tf *tf, const cvr_camera *cam,
                             const cvr__render_spec *spec, cvr__render_out *out)
{
    const cvr_grid *g = G->g;
    memset(out, 0, sizeof *out);
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    cvr_renderer *r = NULL;
    cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
    ro.method = spec->method;
    ro.opacity = spec->opacity;
    ro.unit_distance = spec->unit_distance;
    ro.blend = spec->blend;
    ro.multipass_fit = spec->fit;
    ro.vertex_colour = spec->vertex_colour;
    ro.order = spec->order;
    if (G->mb) return render_blocks(ctx, G, tf, cam, spec, &ro, out);
    cvr_status st = cvr_fb_create(ctx, cam->width, cam->height, spec->fb, &fb);
    if (!st) st = cvr_raster_create(ctx, fb, &ra);
    if (!st) st = cvr_raster_threads(ra, spec->threads);
    if (!st) st = cvr_raster_dither(ra, spec->dither);
    if (!st) st = cvr_raster_product_rule(ra, spec->product);
    if (!st) st = cvr_renderer_create(ctx, g, spec->method, &r);
    if (!st) st = cvr_renderer_set_threads(r, spec->threads);
    if (!st && spec->b7_off) st = cvr__renderer_set_b7(r, 0); /* H7: every multipass cell two passes */
    if (!st) {
        cvr_fb_clear(fb, ro.background[0], ro.background[1], ro.background[2], ro.background[3]);
        st = cvr_renderer_set_view(r, cam, spec->order);
    }
    if (!st) st = cvr_renderer_draw(r, tf, &ro, ra, NULL);
    if (!st) {
        cvr_raster_stats total;
        cvr_raster_get_stats(ra, &out->stats, &total);
        cvr_renderer_counters(r, &out->counters);
        cvr_renderer_timings(r, &out->timings);
        if (cvr_fb_u8(fb)) st = cvr_fb_to_image(ctx, fb, CVR_PIXEL_U8, &out->u8);
        if (!st && cvr_fb_f32(fb)) st = cvr_fb_to_image(ctx, fb, CVR_PIXEL_F32, &out->f32);
    }
    if (st) cvr__render_out_free(out);
    cvr_renderer_destroy(r);
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
    return st;
}

cvr_status cvr__study_oracle(cvr_ctx *ctx, const cvr__study_grid *G, const cvr_tf *tf, const cvr_camera *cam,
                             double opacity, double unit_distance, int threads, cvr_image *out)
{
    cvr_raycast_opts o = CVR_RAYCAST_OPTS_INIT;
    cvr_render_opts ro = CVR_RENDER_OPTS_INIT; /* the background render uses */
    o.unit_distance = unit_distance > 0 ? unit_distance : cvr__study_grid_unit(G); /* TG1 */
    o.opacity = opacity;
    o.threads = threads;
    for (int c = 0; c < 4; c++) o.background[c] = ro.background[c];
    cvr_raycast_stats rs;
    if (G->mb) return cvr_multiblock_raycast_render(ctx, G->mb, tf, cam, &o, out, &rs); /* TG1 */
    return cvr_raycast_render(ctx, G->g, tf, cam, &o, out, &rs);
}
