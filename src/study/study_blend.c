/* study_blend.c — `cvr study blend`: the paper's section 3.2 measured. Linear (the hardware's
 * Gouraud alpha), multi-pass (the consistent fit and the paper's) and exact per-fragment alpha
 * against the oracle as the optical thickness of the cells grows: on a single cell, where the
 * oracle is the closed form, and on a whole grid, sweeping the opacity scale over decades.
 * Rules:
 *   TB1 Cases: grid (the single cell box:2x2x2 first when single-cell is on, then --grid or
 *       --xyz), opacity scale, blend, framebuffer; one unit per (grid, opacity).
 *   TB2 k_max = opacity * tau_max * d_max / u, the largest optical thickness of a cell:
 *       tau_max the largest transfer-function extinction over the grid's scalar range (at its
 *       breakpoints inside the range and the range's ends; piecewise linear, so exact), d_max the
 *       longest diagonal of a cell (the longest chord through a convex hexahedron joins two of
 *       its corners; the longest corner-to-corner distance is taken), u the unit distance.
 *   TB3 --b7 on,off: rule B7 (src/methods/method_blend.c: in 8 bits a consistent-multipass cell
 *       whose largest vertex beta is below 0.125 is drawn as one linear pass) on, the default, or
 *       off through the internal hook cvr__renderer_set_b7 (H7 of src/methods/renderer_hooks.h:
 *       every cell its two passes, the 8-bit figures from before B7), per case, column b7. Off
 *       applies to blend multipass into the u8 framebuffer only; any other off case is not
 *       rendered, its status says why. With one value the cases are those without the key. */
#include "study/study_internal.h"
#include "core/ctx_internal.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>


static const cvr__key keys[] = {
    {"grid", CVR__KEY_TEXT, "box:5x5x5", 0, 0, NULL, "synthetic grid NAME:NIxNJxNK (default box:5x5x5)"},
    {"single-cell", CVR__KEY_NAMES, "on", 0, 0, "on,off", "also the single cell box:2x2x2 (default on)"},
    {"opacity", CVR__KEY_DOUBLES, "0.01,0.03,0.1,0.3,1,3,10,30,100", 0, 0, NULL,
     "opacity scales (default 0.01,0.03,0.1,0.3,1,3,10,30,100)"},
    {"blends", CVR__KEY_NAMES, CVR__STUDY_BLEND_NAMES, 0, 0, CVR__STUDY_BLEND_NAMES, "blends (default linear,multipass,multipass-paper,exact)"},
    {"framebuffers", CVR__KEY_NAMES, "f32", 0, 0, "u8,f32", "framebuffers u8, f32 (default f32)"},
    {"method", CVR__KEY_NAMES, "incoherent", 0, 0, CVR__STUDY_METHOD_NAMES, "projection method (default incoherent)"},
    {"b7", CVR__KEY_NAMES, "on", 0, 0, "on,off",
     "rule B7 on, off or on,off: off draws every 8-bit multipass cell in two passes (default on)"},
    {"azimuth", CVR__KEY_NUMBER, "30", 0, 0, NULL, "view azimuth in degrees (default 30)"},
    {"elevation", CVR__KEY_NUMBER, "20", 0, 0, NULL, "view elevation in degrees (default 20)"},
    {NULL, CVR__KEY_TEXT, NULL, 0, 0, NULL, NULL},
};

static const char *const columns[] = {"case",   "grid",   "cells",  "opacity", "k_max", "blend",      "framebuffer",
                                      "b7",     "method", "status", "rmse",    "max_abs", "psnr",     "primitives",
                                      "render_s", NULL};
static const char *const group[] = {"grid", "blend", "framebuffer", "b7", NULL};
static const char *const measures[] = {"k_max", "rmse", "max_abs", NULL};

typedef struct plan {
    size_t nop, nb, nf, nb7;
    int method;
    double az, el, unit;
    double opacity[256];
    int blend[4], fb[2], b7[2]; /* b7: 0 on, 1 off (the key's names, TB3) */
    double kscale[8]; /* per grid: tau_max * d_max / u (TB2) */
} plan;

/* The longest corner-to-corner distance of a cell of g, squared (TB2's d_max^2). */
static double dmax2_of(const cvr_grid *g)
{
    const double *xyz = cvr_grid_xyz_const(g);
    double dmax = 0.0;
    for (size_t c = 0, nc = cvr_grid_num_cells(g); c < nc; c++) {
        size_t pt[8];
        cvr_grid_cell_points(g, c, pt);
        for (int a = 0; a < 8; a++)
            for (int b = a + 1; b < 8; b++) {
                double d = 0.0;
                for (int k = 0; k < 3; k++) {
                    double e = xyz[3 * pt[a] + k] - xyz[3 * pt[b] + k];
                    d += e * e;
                }
                if (d > dmax) dmax = d;
            }
    }
    return dmax;
}

/* TB2 for grid G (multi-block: the range, cells and unit distance of every block, TG1) */
static double k_scale(const cvr__study_grid *G, double unit)
{
    if (!cvr__study_grid_loaded(G)) return NAN;
    double lo, hi, tmax = 0.0, rgba[4];
    cvr__study_grid_range(G, &lo, &hi);
    size_t n = cvr_tf_num_points(G->tf);
    const cvr_tf_point *pts = cvr_tf_points_abs(G->tf);
    for (size_t i = 0; i < n; i++)
        if (pts[i].s >= lo && pts[i].s <= hi && pts[i].opacity > tmax) tmax = pts[i].opacity;
    cvr_tf_eval(G->tf, lo, rgba);
    tmax = fmax(tmax, rgba[3]);
    cvr_tf_eval(G->tf, hi, rgba);
    tmax = fmax(tmax, rgba[3]);
    double dmax = 0.0;
    if (G->mb)
        for (int b = 0; b < cvr_multiblock_num_blocks(G->mb); b++) dmax = fmax(dmax, dmax2_of(cvr_multiblock_block(G->mb, b)));
    else
        dmax = dmax2_of(G->g);
    double u = unit > 0 ? unit : cvr__study_grid_unit(G);
    return tmax * sqrt(dmax) / u;
}

static cvr_status plan_blend(cvr_study *s)
{
    int *sc = NULL, *bl = NULL, *fb = NULL, *me = NULL, *b7 = NULL;
    double *op = NULL;
    size_t nsc, nbl, nfb, nme, nop, nb7;
    cvr_status st = cvr__study_opt_names(s, "single-cell", &sc, &nsc);
    if (!st) st = cvr__study_opt_names(s, "blends", &bl, &nbl);
    if (!st) st = cvr__study_opt_names(s, "framebuffers", &fb, &nfb);
    if (!st) st = cvr__study_opt_names(s, "method", &me, &nme);
    if (!st) st = cvr__study_opt_names(s, "b7", &b7, &nb7);
    if (!st) st = cvr__study_opt_doubles(s, "opacity", &op, &nop);
    plan *p = NULL;
    if (!st && (nsc != 1 || nbl > 4 || nfb > 2 || nb7 > 2 || nme != 1 || nop > 256))
        st = cvr__error(s->ctx, CVR_ERR_ARG,
                        "study blend: one --method and --single-cell; blends, framebuffers and b7 values once each");
    if (!st && !(p = calloc(1, sizeof *p))) st = cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
    if (!st) {
        p->nop = nop;
        p->nb = nbl;
        p->nf = nfb;
        p->nb7 = nb7;
        memcpy(p->b7, b7, nb7 * sizeof *b7);
        p->method = me[0];
        memcpy(p->opacity, op, nop * sizeof *op);
        memcpy(p->blend, bl, nbl * sizeof *bl);
        memcpy(p->fb, fb, nfb * sizeof *fb);
        p->az = cvr__study_opt_double(s, "azimuth");
        p->el = cvr__study_opt_double(s, "elevation");
        p->unit = cvr__study_opt_double(s, "unit-distance");
        s->plan_data = p;
        st = cvr__study_load_grids(s, NULL, 0, sc[0] == 0);
    }
    if (!st) {
        for (size_t g = 0; g < s->ngrids; g++) p->kscale[g] = k_scale(&s->grids[g], p->unit);
        s->nunits = s->ngrids * nop;
        s->ncases = s->nunits * nbl * nfb * nb7;
    }
    free(b7);
    free(sc);
    free(bl);
    free(fb);
    free(me);
    free(op);
    return st;
}

static void unit_cases(const cvr_study *s, size_t u, size_t *first, size_t *count)
{
    const plan *p = s->plan_data;
    *count = p->nb * p->nf * p->nb7;
    *first = u * *count;
}


static cvr_status run_unit(cvr_study *s, cvr__study_worker *w, size_t u)
{
    const plan *p = s->plan_data;
    size_t gi = u / p->nop, oi = u % p->nop;
    const cvr__study_grid *G = &s->grids[gi];
    double opacity = p->opacity[oi];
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
        /* TB3: b7 varies fastest, so with one value the case numbers are those without it */
        const size_t bf = k / p->nb7;
        int b = p->blend[bf / p->nf], f = p->fb[bf % p->nf], b7off = p->b7[k % p->nb7];
        cvr__study_text(s, c, "grid", G->label);
        cvr__study_int(s, c, "cells", cvr__study_grid_cells(G));
        cvr__study_num(s, c, "opacity", opacity);
        cvr__study_num(s, c, "k_max", opacity * p->kscale[gi]);
        cvr__study_text(s, c, "blend", cvr__study_blend_names[b]);
        cvr__study_text(s, c, "framebuffer", f ? "f32" : "u8");
        cvr__study_text(s, c, "b7", b7off ? "off" : "on");
        cvr__study_text(s, c, "method", cvr_method_name((cvr_method_id)p->method));
        if (gst) {
            cvr__study_fail(s, c, gmsg);
            continue;
        }
        if (b7off && (b != 1 || f != 0)) { /* TB3: H7 would refuse the draw */
            cvr__study_fail(s, c, "b7 off applies only to blend multipass (the consistent fit) into the u8 framebuffer "
                                  "(rule B7); not rendered");
            continue;
        }
        cvr__render_spec sp;
        cvr__study_spec(s, &sp, p->method, b, opacity, p->unit);
        sp.fb = f ? CVR_FB_F32 : CVR_FB_U8;
        sp.b7_off = b7off;
        cvr__render_out o;
        cvr_metrics m;
        cvr_status st = cvr__study_render(w->ctx, G, G->tf, &cam, &sp, &o);
        if (!st) st = cvr_image_metrics_channels(w->ctx, f ? &o.f32 : &o.u8, &truth, 0.0, 3, &m);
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
        cvr__study_fail(s, c, "ok");
        cvr__study_num(s, c, "rmse", m.rmse[4]);
        cvr__study_num(s, c, "max_abs", m.max_abs[4]);
        cvr__study_num(s, c, "psnr", m.psnr[4]);
        cvr__study_int(s, c, "primitives", o.stats.primitives);
        cvr__study_num(s, c, "render_s", o.timings.render_s);
        cvr__render_out_free(&o);
    }
    cvr_image_free(&truth);
    return CVR_OK;
}

static cvr_status plots(cvr_study *s, const char *dir)
{
    /* b7 names a series only when it varies (TB3: one value, the plot of a study without it) */
    static const char *const series1[] = {"grid", "blend", "framebuffer", NULL};
    static const char *const series2[] = {"grid", "blend", "framebuffer", "b7", NULL};
    const plan *p = s->plan_data;
    const char *const *series = p && p->nb7 > 1 ? series2 : series1;
    return cvr__study_plot(s, dir, "blend_error.svg", "blending error against the oracle as cells thicken", "k_max",
                           "k = tau * d_max (optical thickness of the thickest cell)", "rmse", "RGB RMSE against the oracle",
                           series, 1, 1, 0, 1, NULL, NULL);
}

const cvr__study_kind cvr__study_blend = {
    "blend",
    "blend: linear, multipass (consistent and paper fits) and exact against the oracle as the cells'\n"
    "optical thickness grows: the single cell box:2x2x2 (the oracle is the closed form there) and the\n"
    "grid, over opacity scales in decades; per case k = tau * d_max of the thickest cell, RGB RMSE,\n"
    "max error, PSNR, primitives; --b7 off: 8-bit multipass without rule B7 (every cell two passes).\n"
    "Plot: blend_error.svg (error against k, log-log).\n",
    keys,
    columns,
    plan_blend,
    run_unit,
    unit_cases,
    plots,
    group,
    measures,
};
