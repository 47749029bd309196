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
 *       the float one changed), saturated_fraction = saturated / fragments. These count
 *       fragments, not light (issue 27): TP5-TP8 measure the light.
 *   TP5 Light is counted in 8-bit steps (1/255): an 8-bit value v counts v, a float value f
 *       counts 255·f, unrounded, summed in double in pixel order, R, G, B (alpha left out: it is
 *       not coverage). A pixel is covered when its R, G or B is non-zero in the 8-bit buffer, the
 *       float buffer or the oracle (the background is black, CVR_RENDER_OPTS_INIT), and both
 *       comparisons of a case use that one set.
 *   TP6 light_lost = sum over pixels and R, G, B of max(0, F - U) and light_gained = the sum of
 *       max(0, U - F), where U is the 8-bit buffer and F the float buffer of the same primitives:
 *       per pixel and channel, the float composite of the fragments against the 8-bit one, so a
 *       pixel that lost some fragments and gained by rounding up others counts the net. Their
 *       fractions are of the float image's light (intensity_f32). Hand case (tests/
 *       test_study_precision.c): one pixel, 100 fragments of white at alpha 0.6/255 over black:
 *       each 8-bit alpha rounds to 1 and adds exactly 1 (P(255,1) = 1, P(d,254) = d for d <= 127),
 *       so U = 100 per channel against F = 255·(1 - (1 - 0.6/255)^100) = 53.52: gained 3 × 46.48,
 *       lost 0; at alpha 0.4/255 the 8-bit alpha rounds to 0, U = 0, F = 37.05: lost 3 × 37.05.
 *   TP7 signed_u8_f32_{r,g,b} = the mean of U - F per channel over the covered pixels, and
 *       signed_u8_f32_{min,median,max} the spread of U - F over the covered pixels' R, G, B
 *       samples (the median of an even count is the mean of the middle two, as the summary's
 *       S1); signed_u8_oracle_* the same with the oracle O for F, signed_f32_oracle the mean of
 *       F - O over the covered samples. Positive: the 8-bit image is brighter.
 *   TP8 fragment_contribution = intensity_f32 / fragments: the mean over fragments of what each
 *       added to its pixel's float R + G + B, in 8-bit steps. Over a black pixel a fragment adds
 *       a·(r + g + b)·255, the per-fragment contribution a·c·255; over a lit pixel d it adds
 *       a·(c - d)·255, so this is the contribution as composited (the float blend telescopes:
 *       the sum of the changes is the final image minus the black background).
 *   TP9 Opacity series: the grid's transfer function (column opacity_tf = "ramp" for the default,
 *       whose opacity ramps up from 0 at the lowest scalar, "file" for --tf) at each --opacity
 *       scale, then a constant extinction (opacity_tf = "constant": the default colours, opacity
 *       1 per unit distance at every scalar) at each --extinction value, which the opacity column
 *       then holds (a constant function of extinction 1 scaled by tau is extinction tau). Cases
 *       run the ramp series first (refine, opacity, dither, product), then the constant ones in
 *       the same order. The ramp hides a knee: where every fragment of a constant-extinction
 *       grid drops below half an 8-bit step at once, its 8-bit image goes black. */
#include "study/study_internal.h"
#include "study/study_precision.h"
#include "core/ctx_internal.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>


static const cvr__key keys[] = {
    {"grid", CVR__KEY_TEXT, "box:4x4x4", 0, 0, NULL, "synthetic grid NAME:NIxNJxNK to refine (default box:4x4x4)"},
    {"refine", CVR__KEY_INTS, "1,2,4,8,12,14,16", 1, 64, NULL,
     "refinement factors, cells per axis times r (default 1,2,4,8,12,14,16)"},
    {"opacity", CVR__KEY_DOUBLES, "0.25,1", 0, 0, NULL, "opacity scales of the grid's transfer function (default 0.25,1)"},
    {"extinction", CVR__KEY_TEXT, "0.015", 0, 0, NULL,
     "constant extinctions per unit distance beside it, X,... or none (default 0.015)"},
    {"dither", CVR__KEY_NAMES, "off,on", 0, 0, "off,on", "dither variants off, on (default off,on)"},
    {"product", CVR__KEY_NAMES, "round,trunc", 0, 0, "round,trunc", "8-bit product rules round, trunc (default both)"},
    {"method", CVR__KEY_NAMES, "incoherent", 0, 0, CVR__STUDY_METHOD_NAMES, "projection method (default incoherent)"},
    {"azimuth", CVR__KEY_NUMBER, "30", 0, 0, NULL, "view azimuth in degrees (default 30)"},
    {"elevation", CVR__KEY_NUMBER, "20", 0, 0, NULL, "view elevation in degrees (default 20)"},
    {NULL, CVR__KEY_TEXT, NULL, 0, 0, NULL, NULL},
};

static const char *const columns[] = {"case", "grid", "refine", "cells", "opacity_tf", "opacity", "method", "dither",
                                      "product", "status", "cells_drawn", "mean_cell_area_px", "fragments", "lost",
                                      "lost_fraction", "saturated", "saturated_fraction", "rmse_u8_f32",
                                      "rmse_u8_oracle", "rmse_f32_oracle", "covered_px", "intensity_u8",
                                      "intensity_f32", "fragment_contribution", "light_lost", "light_gained",
                                      "light_lost_fraction", "light_gained_fraction", "signed_u8_f32_r",
                                      "signed_u8_f32_g", "signed_u8_f32_b", "signed_u8_f32_min",
                                      "signed_u8_f32_median", "signed_u8_f32_max", "signed_u8_oracle_r",
                                      "signed_u8_oracle_g", "signed_u8_oracle_b", "signed_u8_oracle_min",
                                      "signed_u8_oracle_median", "signed_u8_oracle_max", "signed_f32_oracle",
                                      "render_s", NULL};
static const char *const group[] = {"opacity_tf", "refine", "opacity", "dither", "product", NULL};
static const char *const measures[] = {"mean_cell_area_px", "lost_fraction", "light_lost_fraction",
                                       "light_gained_fraction", "rmse_u8_f32", "rmse_u8_oracle", NULL};

#define PLAN_MAX 256
typedef struct plan {
    size_t nref, nop, next, nd, np;
    int method, tf_file;
    double az, el, unit;
    int refine[PLAN_MAX];
    double opacity[PLAN_MAX], extinction[PLAN_MAX];
    int dither[2], product[2];
} plan;

/* TP9: --extinction is "none" or a comma list of finite numbers > 0. */
static cvr_status parse_extinction(cvr_study *s, double **ex, size_t *n)
{
    const char *v = cvr__study_opt(s, "extinction");
    *ex = NULL;
    *n = 0;
    if (!v || !strcmp(v, "none")) return CVR_OK;
    cvr_status st = cvr__study_opt_doubles(s, "extinction", ex, n);
    if (!st && *n == 0) st = cvr__error(s->ctx, CVR_ERR_ARG, "study precision: --extinction: expected X,... or none");
    for (size_t i = 0; !st && i < *n; i++)
        if (!isfinite((*ex)[i]) || !((*ex)[i] > 0))
            st = cvr__error(s->ctx, CVR_ERR_ARG,
                            "study precision: --extinction '%s': item %zu is not a finite number > 0 (or give none)", v,
                            i + 1);
    return st;
}

static cvr_status plan_precision(cvr_study *s)
{
    int *rf = NULL, *di = NULL, *pr = NULL, *me = NULL;
    double *op = NULL, *ex = NULL;
    size_t nrf, ndi, npr, nme, nop, nex = 0;
    cvr_status st = cvr__study_opt_names(s, "refine", &rf, &nrf);
    if (!st) st = cvr__study_opt_names(s, "dither", &di, &ndi);
    if (!st) st = cvr__study_opt_names(s, "product", &pr, &npr);
    if (!st) st = cvr__study_opt_names(s, "method", &me, &nme);
    if (!st) st = cvr__study_opt_doubles(s, "opacity", &op, &nop);
    if (!st) st = parse_extinction(s, &ex, &nex);
    plan *p = NULL;
    if (!st && (ndi > 2 || npr > 2 || nme != 1 || nrf > PLAN_MAX || nop > PLAN_MAX || nex > PLAN_MAX))
        st = cvr__error(s->ctx, CVR_ERR_ARG,
                        "study precision: one --method, dither and product variants at most twice, at most %d "
                        "refinements, opacities and extinctions",
                        PLAN_MAX);
    if (!st && !(p = calloc(1, sizeof *p))) st = cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
    if (!st) {
        p->nref = nrf;
        p->nop = nop;
        p->next = nex;
        p->nd = ndi;
        p->np = npr;
        p->method = me[0];
        p->tf_file = cvr__study_opt(s, "tf") != NULL;
        memcpy(p->refine, rf, nrf * sizeof *rf);
        memcpy(p->opacity, op, nop * sizeof *op);
        if (nex) memcpy(p->extinction, ex, nex * sizeof *ex);
        memcpy(p->dither, di, ndi * sizeof *di);
        memcpy(p->product, pr, npr * sizeof *pr);
        p->az = cvr__study_opt_double(s, "azimuth");
        p->el = cvr__study_opt_double(s, "elevation");
        p->unit = cvr__study_opt_double(s, "unit-distance");
        s->plan_data = p;
        s->nunits = nrf * (nop + nex); /* TP9: the ramp's units, then the constant ones */
        s->ncases = s->nunits * ndi * npr;
        st = cvr__study_load_grids(s, rf, nrf, 0);
    }
    free(rf);
    free(di);
    free(pr);
    free(me);
    free(op);
    free(ex);
    return st;
}

static void unit_cases(const cvr_study *s, size_t u, size_t *first, size_t *count)
{
    const plan *p = s->plan_data;
    *count = p->nd * p->np;
    *first = u * *count;
}

/* TP5 a pixel channel in 8-bit steps */
static double step_value(const cvr_image *im, size_t i)
{
    return im->type == CVR_PIXEL_U8 ? (double)im->u8[i] : 255.0 * (double)im->f32[i];
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static int pixels_ok(const cvr_image *im, int w, int h)
{
    return im && im->width == w && im->height == h &&
           ((im->type == CVR_PIXEL_U8 && im->u8) || (im->type == CVR_PIXEL_F32 && im->f32));
}

cvr_status cvr__precision_light_of(cvr_ctx *ctx, const cvr_image *a, const cvr_image *b, const cvr_image *also,
                                   cvr__precision_light *out)
{
    memset(out, 0, sizeof *out);
    if (!a || !b || !pixels_ok(a, a->width, a->height) || !pixels_ok(b, a->width, a->height) ||
        (also && !pixels_ok(also, a->width, a->height)))
        return cvr__error(ctx, CVR_ERR_DIMS, "study precision: the images to compare differ in size or have no pixels");
    const size_t npx = (size_t)a->width * (size_t)a->height;
    double *d = malloc((npx * 3 + 1) * sizeof *d);
    if (!d) return cvr__error(ctx, CVR_ERR_NOMEM, "study precision: out of memory for %zu pixels", npx);
    size_t m = 0;
    double sum[3] = {0.0, 0.0, 0.0};
    for (size_t p = 0; p < npx; p++) {
        int lit = 0;
        for (int c = 0; c < 3; c++) {
            size_t i = 4 * p + (size_t)c;
            double va = step_value(a, i), vb = step_value(b, i);
            out->intensity_a += va;
            out->intensity_b += vb;
            if (vb > va) out->lost += vb - va; /* TP6 */
            else out->gained += va - vb;
            lit |= va != 0.0 || vb != 0.0 || (also && step_value(also, i) != 0.0);
        }
        if (!lit) continue; /* TP5 */
        out->covered++;
        for (int c = 0; c < 3; c++) {
            size_t i = 4 * p + (size_t)c;
            double e = step_value(a, i) - step_value(b, i);
            sum[c] += e;
            d[m++] = e;
        }
    }
    if (out->covered) {
        for (int c = 0; c < 3; c++) out->mean[c] = sum[c] / (double)out->covered; /* TP7 */
        qsort(d, m, sizeof *d, cmp_double);
        out->min = d[0];
        out->max = d[m - 1];
        out->median = m % 2 ? d[m / 2] : 0.5 * (d[m / 2 - 1] + d[m / 2]);
    }
    free(d);
    return CVR_OK;
}

/* TP9: the constant-extinction function, bound to the grid's scalar range */
static cvr_status constant_tf(cvr_ctx *ctx, const cvr__study_grid *G, cvr_tf **out)
{
    static const cvr_tf_point pts[3] = {
        {0.0, 0.0, 0.0, 1.0, 1.0},
        {0.5, 0.0, 1.0, 0.0, 1.0},
        {1.0, 1.0, 0.0, 0.0, 1.0},
    };
    cvr_status st = cvr_tf_create(ctx, pts, 3, 1, out);
    if (!st) {
        double lo, hi;
        cvr__study_grid_range(G, &lo, &hi); /* every block's (TG1 of study_render.c) */
        cvr_tf_set_range(*out, lo, hi);
    }
    return st;
}

static void put_light(cvr_study *s, size_t c, const char *pre, const cvr__precision_light *L)
{
    static const char *const suf[6] = {"_r", "_g", "_b", "_min", "_median", "_max"};
    const double v[6] = {L->mean[0], L->mean[1], L->mean[2], L->min, L->median, L->max};
    char col[64];
    for (int k = 0; k < 6; k++) {
        snprintf(col, sizeof col, "%s%s", pre, suf[k]);
        cvr__study_num(s, c, col, v[k]);
    }
}

static cvr_status run_unit(cvr_study *s, cvr__study_worker *w, size_t u)
{
    const plan *p = s->plan_data;
    const size_t nramp = p->nref * p->nop;
    const int constant = u >= nramp;
    const size_t gi = constant ? (u - nramp) / p->next : u / p->nop;
    const double opacity = constant ? p->extinction[(u - nramp) % p->next] : p->opacity[u % p->nop];
    const cvr__study_grid *G = &s->grids[gi];
    cvr_tf *ctf = NULL;
    cvr__study_grid CG;
    /* the unit's rows share the grid's unit distance: that of the grid as given (refining keeps the
     * domain, so the default is the same) */
    cvr_camera cam;
    cvr_image truth = {0, 0, CVR_PIXEL_U8, NULL, NULL};
    char gmsg[CVR__MSG_MAX + 64];
    cvr_status gst = CVR_OK;
    if (constant && cvr__study_grid_loaded(G)) {
        gst = constant_tf(w->ctx, G, &ctf);
        if (gst == CVR_ERR_NOMEM) return gst;
        if (gst) snprintf(gmsg, sizeof gmsg, "transfer function: %s: %s", cvr_status_str(gst), cvr_ctx_errmsg(w->ctx));
        CG = *G;
        CG.tf = ctf;
        G = &CG;
    }
    if (!gst) gst = cvr__study_unit_truth(s, w, G, p->az, p->el, opacity, p->unit, &cam, &truth, gmsg, sizeof gmsg);
    if (gst == CVR_ERR_NOMEM) {
        cvr_tf_destroy(ctf);
        return gst;
    }
    size_t first, count;
    unit_cases(s, u, &first, &count);
    cvr_status fatal = CVR_OK;
    for (size_t k = 0; k < count && !fatal; k++) {
        size_t c = first + k;
        if (!cvr__study_wanted(s, c)) continue;
        int dither = p->dither[k / p->np], product = p->product[k % p->np];
        cvr__study_text(s, c, "grid", G->label);
        cvr__study_int(s, c, "refine", (uint64_t)G->refine);
        cvr__study_int(s, c, "cells", cvr__study_grid_cells(G));
        cvr__study_text(s, c, "opacity_tf", constant ? "constant" : p->tf_file ? "file" : "ramp");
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
        cvr_status st = cvr__study_render(w->ctx, G, G->tf, &cam, &sp, &o);
        cvr_metrics m_uf, m_uo, m_fo;
        cvr__precision_light l_uf, l_uo, l_fo;
        if (!st) st = cvr_image_metrics_channels(w->ctx, &o.u8, &o.f32, 0.0, 3, &m_uf);
        if (!st) st = cvr_image_metrics_channels(w->ctx, &o.u8, &truth, 0.0, 3, &m_uo);
        if (!st) st = cvr_image_metrics_channels(w->ctx, &o.f32, &truth, 0.0, 3, &m_fo);
        if (!st) st = cvr__precision_light_of(w->ctx, &o.u8, &o.f32, &truth, &l_uf);
        if (!st) st = cvr__precision_light_of(w->ctx, &o.u8, &truth, &o.f32, &l_uo);
        if (!st) st = cvr__precision_light_of(w->ctx, &o.f32, &truth, &o.u8, &l_fo);
        if (st == CVR_ERR_NOMEM) {
            cvr__render_out_free(&o);
            fatal = st;
            break;
        }
        if (st) {
            cvr__study_fail_status(s, c, w->ctx, st);
            cvr__render_out_free(&o);
            continue;
        }
        double frags = (double)o.stats.fragments;
        double light = l_uf.intensity_b; /* the float image's light (TP6) */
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
        cvr__study_int(s, c, "covered_px", l_uf.covered);
        cvr__study_num(s, c, "intensity_u8", l_uf.intensity_a);
        cvr__study_num(s, c, "intensity_f32", light);
        cvr__study_num(s, c, "fragment_contribution", frags > 0 ? light / frags : 0.0); /* TP8 */
        cvr__study_num(s, c, "light_lost", l_uf.lost);
        cvr__study_num(s, c, "light_gained", l_uf.gained);
        cvr__study_num(s, c, "light_lost_fraction", light > 0 ? l_uf.lost / light : 0.0);
        cvr__study_num(s, c, "light_gained_fraction", light > 0 ? l_uf.gained / light : 0.0);
        put_light(s, c, "signed_u8_f32", &l_uf);
        put_light(s, c, "signed_u8_oracle", &l_uo);
        cvr__study_num(s, c, "signed_f32_oracle", (l_fo.mean[0] + l_fo.mean[1] + l_fo.mean[2]) / 3.0);
        cvr__study_num(s, c, "render_s", o.timings.render_s);
        cvr__render_out_free(&o);
    }
    cvr_image_free(&truth);
    cvr_tf_destroy(ctf);
    return fatal;
}

static cvr_status plots(cvr_study *s, const char *dir)
{
    static const char *const series[] = {"opacity_tf", "opacity", "dither", "product", NULL};
    static const char *const light_series[] = {"opacity_tf", "opacity", "product", NULL};
    cvr_status st = cvr__study_plot(s, dir, "lost_fraction.svg",
                                    "fragments the 8-bit blend lost, against the projected cell area",
                                    "mean_cell_area_px", "mean projected cell area (pixels)", "lost_fraction",
                                    "lost fragments / fragments", series, 1, 1, 0, 1, NULL, NULL);
    if (!st)
        st = cvr__study_plot(s, dir, "u8_error.svg", "8-bit against float framebuffer (same primitives)",
                             "mean_cell_area_px", "mean projected cell area (pixels)", "rmse_u8_f32",
                             "RGB RMSE, u8 against f32", series, 1, 1, 0, 1, NULL, NULL);
    /* the light (TP6-TP8), dither off */
    if (!st)
        st = cvr__study_plot(s, dir, "light_lost.svg", "light the 8-bit image lost against the float one, dither off",
                             "mean_cell_area_px", "mean projected cell area (pixels)", "light_lost_fraction",
                             "light lost / light of the float image", light_series, 1, 1, 0, 1, "dither", "off");
    if (!st)
        st = cvr__study_plot(s, dir, "light_gained.svg",
                             "light the 8-bit image gained against the float one, dither off", "mean_cell_area_px",
                             "mean projected cell area (pixels)", "light_gained_fraction",
                             "light gained / light of the float image", light_series, 1, 1, 0, 1, "dither", "off");
    if (!st)
        st = cvr__study_plot(s, dir, "light_vs_contribution.svg",
                             "light the 8-bit image lost against the float one, by fragment, dither off",
                             "fragment_contribution", "mean fragment contribution a(r+g+b)255 (8-bit steps)",
                             "light_lost_fraction", "light lost / light of the float image", light_series, 1, 1, 0, 1,
                             "dither", "off");
    if (!st)
        st = cvr__study_plot(s, dir, "signed_error.svg", "median signed error of the 8-bit image against the float one, dither off",
                             "mean_cell_area_px", "mean projected cell area (pixels)", "signed_u8_f32_median",
                             "median of u8 - f32 over covered samples (1/255)", light_series, 1, 0, 0, 1, "dither",
                             "off");
    return st;
}

const cvr__study_kind cvr__study_precision = {
    "precision",
    "precision: how the 8-bit pipeline loses what small cells contribute. The grid is refined by each\n"
    "factor (cells per axis times r, same domain and scalar) and rendered at each opacity scale of its\n"
    "transfer function and at each constant extinction, with dither off/on and both product rules,\n"
    "into the u8 and f32 buffers at once; per case the mean projected cell area (fragments / cells\n"
    "drawn), fragments, lost and saturated fragments, RGB RMSE of u8 against f32 and of each against\n"
    "the oracle, the light (8-bit steps) the u8 image lost and gained against f32, the mean fragment\n"
    "contribution, and the signed u8 - f32 and u8 - oracle error per channel with its min/median/max\n"
    "over the covered pixels. Plots: lost_fraction.svg, u8_error.svg, light_lost.svg,\n"
    "light_gained.svg and signed_error.svg against the projected cell area, light_vs_contribution.svg\n"
    "against the fragment contribution.\n",
    keys,
    columns,
    plan_precision,
    run_unit,
    unit_cases,
    plots,
    group,
    measures,
};
