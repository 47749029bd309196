/* study_precision.c — `cvr study precision`: how the VGX's 8-bit framebuffer loses what small
 * cells contribute (the paper's "under 1/256" remark). A synthetic grid is refined by factors so
 * that cells shrink on screen and each contributes less; every case renders the same primitives
 * into the 8-bit and the float buffer at once and counts what the 8-bit blend lost.
 * Rules:
 *   TP1 Cases: refine factor, then opacity scale, then dither (off, on as given), then product
 *       rule; one unit per (refine, opacity) sharing the oracle image and the float buffer
 *       (dither and the product rule change only the 8-bit buffer).
 *   TP2 Refining NAME:NIxNJxNK by r gives NAME:((NI-1)r+1)x((NJ-1)r+1)x((NK-1)r+1): r times the
 *       cells per axis over the same domain, the same analytic scalar; PLOT3D grids are used as
 *       given (refine 1; other factors are rows with a reason).
 *   TP3 mean_cell_area_px = fragments / cells_drawn of the single-pass render: the mean projected
 *       area of a cell in pixels for the methods that draw one layer per cell (incoherent, the
 *       default, and splat); for faces-depth and tetra it counts their overlapping layers too.
 *   TP4 lost_fraction = lost / fragments (rule R16 of the raster: the 8-bit pixel unchanged while
 *       the float one changed), saturated_fraction = saturated / fragments. */
#include "study/study_internal.h"
#include "core/ctx_internal.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>


static const cvr__key keys[] = {
    {"grid", CVR__KEY_TEXT, "box:4x4x4", 0, 0, NULL, "synthetic grid NAME:NIxNJxNK to refine (default box:4x4x4)"},
    {"refine", CVR__KEY_INTS, "1,2,4,8,16", 1, 64, NULL, "refinement factors, cells per axis times r (default 1,2,4,8,16)"},
    {"opacity", CVR__KEY_DOUBLES, "0.25,1", 0, 0, NULL, "opacity scales (default 0.25,1)"},
    {"dither", CVR__KEY_NAMES, "off,on", 0, 0, "off,on", "dither variants off, on (default off,on)"},
    {"product", CVR__KEY_NAMES, "round,trunc", 0, 0, "round,trunc", "8-bit product rules round, trunc (default both)"},
    {"method", CVR__KEY_NAMES, "incoherent", 0, 0, CVR__STUDY_METHOD_NAMES, "projection method (default incoherent)"},
    {"azimuth", CVR__KEY_NUMBER, "30", 0, 0, NULL, "view azimuth in degrees (default 30)"},
    {"elevation", CVR__KEY_NUMBER, "20", 0, 0, NULL, "view elevation in degrees (default 20)"},
    {NULL, CVR__KEY_TEXT, NULL, 0, 0, NULL, NULL},
};

static const char *const columns[] = {"case",       "grid",        "refine",   "cells",           "opacity",
                                      "method",     "dither",      "product",  "status",          "cells_drawn",
                                      "mean_cell_area_px", "fragments", "lost", "lost_fraction",  "saturated",
                                      "saturated_fraction", "rmse_u8_f32", "rmse_u8_oracle", "rmse_f32_oracle",
                                      "render_s",   NULL};
static const char *const group[] = {"refine", "opacity", "dither", "product", NULL};
static const char *const measures[] = {"mean_cell_area_px", "lost_fraction", "rmse_u8_f32", "rmse_u8_oracle", NULL};

typedef struct plan {
    size_t nref, nop, nd, np;
    int method;
    double az, el, unit;
    int refine[256];
    double opacity[256];
    int dither[2], product[2];
} plan;

static cvr_status plan_precision(cvr_study *s)
{
    int *rf = NULL, *di = NULL, *pr = NULL, *me = NULL;
    double *op = NULL;
    size_t nrf, ndi, npr, nme, nop;
    cvr_status st = cvr__study_opt_names(s, "refine", &rf, &nrf);
    if (!st) st = cvr__study_opt_names(s, "dither", &di, &ndi);
    if (!st) st = cvr__study_opt_names(s, "product", &pr, &npr);
    if (!st) st = cvr__study_opt_names(s, "method", &me, &nme);
    if (!st) st = cvr__study_opt_doubles(s, "opacity", &op, &nop);
    plan *p = NULL;
    if (!st && (ndi > 2 || npr > 2 || nme != 1 || nrf > 256 || nop > 256))
        st = cvr__error(s->ctx, CVR_ERR_ARG, "study precision: one --method, dither and product variants at most twice");
    if (!st && !(p = calloc(1, sizeof *p))) st = cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
    if (!st) {
        p->nref = nrf;
        p->nop = nop;
        p->nd = ndi;
        p->np = npr;
        p->method = me[0];
        memcpy(p->refine, rf, nrf * sizeof *rf);
        memcpy(p->opacity, op, nop * sizeof *op);
        memcpy(p->dither, di, ndi * sizeof *di);
        memcpy(p->product, pr, npr * sizeof *pr);
        p->az = cvr__study_opt_double(s, "azimuth");
        p->el = cvr__study_opt_double(s, "elevation");
        p->unit = cvr__study_opt_double(s, "unit-distance");
        s->plan_data = p;
        s->nunits = nrf * nop;
        s->ncases = s->nunits * ndi * npr;
        st = cvr__study_load_grids(s, rf, nrf, 0);
    }
    free(rf);
    free(di);
    free(pr);
    free(me);
    free(op);
    return st;
}

static void unit_cases(const cvr_study *s, size_t u, size_t *first, size_t *count)
{
    const plan *p = s->plan_data;
    *count = p->nd * p->np;
    *first = u * *count;
}

static cvr_status run_unit(cvr_study *s, cvr__study_worker *w, size_t u)
{
    const plan *p = s->plan_data;
    size_t gi = u / p->nop, oi = u % p->nop;
    const cvr__study_grid *G = &s->grids[gi];
    double opacity = p->opacity[oi];
    /* the unit's rows share the grid's unit distance: that of the grid as given (refining keeps the
     * domain, so the default is the same) */
    cvr_camera cam;
    cvr_image truth = {0, 0, CVR_PIXEL_U8, NULL, NULL};
    char gmsg[CVR__MSG_MAX + 64];
    cvr_status gst = cvr__study_unit_truth(s, w, G, p->az, p->el, opacity, p->unit, &cam, &truth, gmsg, sizeof gmsg);
    if (gst == CVR_ERR_NOMEM) return gst;
    size_t first, count;
    unit_cases(s, u, &first, &count);
    for (size_t k = 0; k < count; k++) {
        size_t c = first + k;
        if (!cvr__study_wanted(s, c)) continue;
        int dither = p->dither[k / p->np], product = p->product[k % p->np];
        cvr__study_text(s, c, "grid", G->label);
        cvr__study_int(s, c, "refine", (uint64_t)G->refine);
        cvr__study_int(s, c, "cells", G->g ? cvr_grid_num_cells(G->g) : 0);
        cvr__study_num(s, c, "opacity", opacity);
        cvr__study_text(s, c, "method", cvr_method_name((cvr_method_id)p->method));
        cvr__study_text(s, c, "dither", dither ? "on" : "off");
        cvr__study_text(s, c, "product", product ? "trunc" : "round");
        if (gst) {
            cvr__study_fail(s, c, gmsg);
            continue;
        }
        cvr__render_spec sp;
        cvr__study_spec(s, &sp, p->method, 0, opacity, p->unit);
        sp.fb = CVR_FB_BOTH;
        sp.dither = dither;
        sp.product = product ? CVR_PRODUCT_TRUNC : CVR_PRODUCT_ROUND;
        cvr__render_out o;
        cvr_status st = cvr__study_render(w->ctx, G->g, G->tf, &cam, &sp, &o);
        cvr_metrics m_uf, m_uo, m_fo;
        if (!st) st = cvr_image_metrics_channels(w->ctx, &o.u8, &o.f32, 0.0, 3, &m_uf);
        if (!st) st = cvr_image_metrics_channels(w->ctx, &o.u8, &truth, 0.0, 3, &m_uo);
        if (!st) st = cvr_image_metrics_channels(w->ctx, &o.f32, &truth, 0.0, 3, &m_fo);
        if (st == CVR_ERR_NOMEM) {
            cvr__render_out_free(&o);
            cvr_image_free(&truth);
            return st;
        }
        if (st) {
            cvr__study_fail_status(s, c, w->ctx, st);
            cvr__render_out_free(&o);
            continue;
        }
        double frags = (double)o.stats.fragments;
        cvr__study_fail(s, c, "ok");
        cvr__study_int(s, c, "cells_drawn", o.counters.cells_drawn);
        cvr__study_num(s, c, "mean_cell_area_px", o.counters.cells_drawn ? frags / (double)o.counters.cells_drawn : 0.0);
        cvr__study_int(s, c, "fragments", o.stats.fragments);
        cvr__study_int(s, c, "lost", o.stats.lost);
        cvr__study_num(s, c, "lost_fraction", frags > 0 ? (double)o.stats.lost / frags : 0.0); /* TP4 */
        cvr__study_int(s, c, "saturated", o.stats.saturated);
        cvr__study_num(s, c, "saturated_fraction", frags > 0 ? (double)o.stats.saturated / frags : 0.0);
        cvr__study_num(s, c, "rmse_u8_f32", m_uf.rmse[4]);
        cvr__study_num(s, c, "rmse_u8_oracle", m_uo.rmse[4]);
        cvr__study_num(s, c, "rmse_f32_oracle", m_fo.rmse[4]);
        cvr__study_num(s, c, "render_s", o.timings.render_s);
        cvr__render_out_free(&o);
    }
    cvr_image_free(&truth);
    return CVR_OK;
}

static cvr_status plots(cvr_study *s, const char *dir)
{
    static const char *const series[] = {"opacity", "dither", "product", NULL};
    cvr_status st = cvr__study_plot(s, dir, "lost_fraction.svg",
                                    "fragments the 8-bit blend lost, against the projected cell area",
                                    "mean_cell_area_px", "mean projected cell area (pixels)", "lost_fraction",
                                    "lost fragments / fragments", series, 1, 1, 0, 1, NULL, NULL);
    if (!st)
        st = cvr__study_plot(s, dir, "u8_error.svg", "8-bit against float framebuffer (same primitives)",
                             "mean_cell_area_px", "mean projected cell area (pixels)", "rmse_u8_f32",
                             "RGB RMSE, u8 against f32", series, 1, 1, 0, 1, NULL, NULL);
    return st;
}

const cvr__study_kind cvr__study_precision = {
    "precision",
    "precision: how the 8-bit pipeline loses what small cells contribute. The grid is refined by each\n"
    "factor (cells per axis times r, same domain and scalar) and rendered at each opacity scale, with\n"
    "dither off/on and both product rules, into the u8 and f32 buffers at once; per case the mean\n"
    "projected cell area (fragments / cells drawn), fragments, lost and saturated fragments, and RGB\n"
    "RMSE of u8 against f32 and of each against the oracle. Plots: lost_fraction.svg and u8_error.svg\n"
    "against the projected cell area (log-log).\n",
    keys,
    columns,
    plan_precision,
    run_unit,
    unit_cases,
    plots,
    group,
    measures,
};
