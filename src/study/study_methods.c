/* study_methods.c — `cvr study methods`: each projection method x blend x framebuffer against the
 * oracle over a set of views (the paper's section 2 artifacts, quantified), with the cost of a
 * new view, so that the accuracy-speed frontier and the error against view angle are one run.
 * Rules:
 *   TM1 Views: with --views N > 0, N directions spread over the sphere by the Fibonacci lattice
 *       (elevation asin(1 - (2i + 1)/N), azimuth i * 137.50776405003785 mod 360, degrees);
 *       otherwise every (azimuth, elevation) of the two ranges, azimuth varying fastest.
 *   TM2 axis_angle: the angle in degrees between the viewing direction and the nearest world
 *       axis (0 = looking straight along x, y or z: the views where regular cells' faces are
 *       edge-on, the paper's "angles close to 90 degrees").
 *   TM3 Cases: view-major, then method, blend, framebuffer, vertex colour rule (--vertex-colours:
 *       mean, integral, integral-premul, integral-refined; cvr/method.h) in the order given; one
 *       unit per view
 *       (its oracle image computed once). The compared image is the case's framebuffer (u8 or
 *       f32), against the oracle on R, G and B (metrics rule M4, channels 3).
 *   TM4 new_view_s = sort_s + structures_s + render_s: the time of a new view (Table 1).
 *   TM6 blotch, blotch_fraction, error_local_sd (issue 27): cvr_image_blotch (rules BL1-BL5 of
 *       cvr/metrics.h) of the compared image against the oracle on R, G and B with sigma
 *       CVR_BLOTCH_SIGMA: the RMS of the error minus its Gaussian low-pass (spots and edges finer
 *       than 1.5 px), that as a share of the error's RMS, and the RMS local standard deviation
 *       of the error over 11 x 11 boxes; the image's border (5 px) is left out. */
#include "study/study_internal.h"
#include "core/ctx_internal.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FB_NAMES "u8,f32"
#define VC_NAMES "mean,integral,integral-premul,integral-refined"

static const cvr__key keys[] = {
    {"grid", CVR__KEY_TEXT, "box:5x5x5", 0, 0, NULL, "synthetic grid NAME:NIxNJxNK (default box:5x5x5)"},
    {"views", CVR__KEY_INT, "0", 0, 10000, NULL,
     "N views spread over the sphere (rule TM1); 0 = the --azimuth x --elevation ranges (default 0)"},
    {"azimuth", CVR__KEY_RANGE, "0:90:10", 0, 0, NULL, "azimuths in degrees, A or A0:A1:STEP (default 0:90:10)"},
    {"elevation", CVR__KEY_RANGE, "0", 0, 0, NULL, "elevations in degrees, A or A0:A1:STEP (default 0)"},
    {"methods", CVR__KEY_NAMES, CVR__STUDY_METHOD_NAMES, 0, 0, CVR__STUDY_METHOD_NAMES, "methods (default all five)"},
    {"blends", CVR__KEY_NAMES, "linear,multipass,exact", 0, 0, CVR__STUDY_BLEND_NAMES,
     "blends: linear, multipass, multipass-paper, exact (default linear,multipass,exact)"},
    {"framebuffers", CVR__KEY_NAMES, FB_NAMES, 0, 0, FB_NAMES, "framebuffers u8, f32 (default u8,f32)"},
    {"vertex-colours", CVR__KEY_NAMES, "mean", 0, 0, VC_NAMES,
     "vertex colour rules: mean (the paper's), integral, integral-premul, integral-refined (default mean)"},
    {"opacity", CVR__KEY_DOUBLE, "1", 0, 0, NULL, "opacity scale (default 1)"},
    {"order", CVR__KEY_NAMES, "bfsdfs", 0, 0, "bfsdfs,centroid", "visibility order bfsdfs or centroid (default bfsdfs)"},
    {NULL, CVR__KEY_TEXT, NULL, 0, 0, NULL, NULL},
};

static const char *const columns[] = {"case",         "view",       "azimuth",   "elevation", "axis_angle",
                                      "method",       "blend",      "framebuffer", "vertex_colour", "status", "rmse",
                                      "psnr",         "max_abs",    "ssim",      "blotch",    "blotch_fraction",
                                      "error_local_sd", "cells_drawn", "primitives",
                                      "fragments",    "lost",       "saturated", "sort_s",    "structures_s",
                                      "render_s",     "new_view_s", NULL};
static const char *const group[] = {"method", "blend", "framebuffer", "vertex_colour", NULL};
static const char *const measures[] = {"rmse", "max_abs", "ssim", "blotch", "blotch_fraction", "new_view_s", NULL};

typedef struct combo {
    int method, blend, fb, vc;
} combo;
typedef struct plan {
    size_t nviews, ncombo;
    double opacity, unit;
    int order;
    combo c[5 * 4 * 2 * 4];
    double view[][2]; /* azimuth, elevation */
} plan;

static cvr_status plan_methods(cvr_study *s)
{
    int *ms = NULL, *bs = NULL, *fs = NULL, *vs = NULL, *ord = NULL;
    double *az = NULL, *el = NULL;
    size_t nm, nb, nf, nvc = 0, naz, nel, nord;
    cvr_status st = cvr__study_opt_names(s, "methods", &ms, &nm);
    if (!st) st = cvr__study_opt_names(s, "blends", &bs, &nb);
    if (!st) st = cvr__study_opt_names(s, "framebuffers", &fs, &nf);
    if (!st) st = cvr__study_opt_names(s, "vertex-colours", &vs, &nvc);
    if (!st) st = cvr__study_opt_names(s, "order", &ord, &nord);
    if (!st) st = cvr__study_opt_range(s, "azimuth", &az, &naz);
    if (!st) st = cvr__study_opt_range(s, "elevation", &el, &nel);
    long nv = cvr__study_opt_int(s, "views");
    size_t nviews = nv > 0 ? (size_t)nv : naz * nel;
    if (!st && (nm * nb * nf * nvc > 160 || nm > 5 || nb > 4 || nf > 2 || nvc > 4 || nord != 1))
        st = cvr__error(s->ctx, CVR_ERR_ARG,
                        "study methods: repeated methods, blends, framebuffers or vertex colours (or several orders)");
    /* TM1b (issue 27): --views N picks the views itself; a sweep given beside it is refused, not ignored */
    if (!st && nv > 0 && (cvr__study_opt_set(s, "azimuth") || cvr__study_opt_set(s, "elevation")))
        st = cvr__error(s->ctx, CVR_ERR_ARG,
                        "study methods: --views %ld spreads its own views over the sphere; --azimuth and --elevation "
                        "apply with --views 0 only",
                        nv);
    if (!st && nviews > 10000)
        st = cvr__error(s->ctx, CVR_ERR_ARG, "study methods: %zu views (azimuths x elevations) is more than 10000", nviews);
    plan *p = NULL;
    if (!st && !(p = calloc(1, sizeof *p + (nviews + 1) * sizeof p->view[0])))
        st = cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
    if (!st) {
        p->nviews = nviews;
        for (size_t i = 0; i < nviews; i++) {
            if (nv > 0) { /* TM1 */
                double z = 1.0 - (2.0 * (double)i + 1.0) / (double)nviews;
                p->view[i][1] = asin(z) * (180.0 / 3.14159265358979323846);
                p->view[i][0] = fmod((double)i * 137.50776405003785, 360.0);
            } else {
                p->view[i][0] = az[i % naz];
                p->view[i][1] = el[i / naz];
            }
        }
        for (size_t a = 0; a < nm; a++)
            for (size_t b = 0; b < nb; b++)
                for (size_t f = 0; f < nf; f++)
                    for (size_t v = 0; v < nvc; v++) p->c[p->ncombo++] = (combo){ms[a], bs[b], fs[f], vs[v]};
        p->opacity = cvr__study_opt_double(s, "opacity");
        p->unit = cvr__study_opt_double(s, "unit-distance");
        p->order = ord[0];
        s->plan_data = p;
        s->ncases = p->nviews * p->ncombo;
        s->nunits = p->nviews;
        st = cvr__study_load_grids(s, NULL, 0, 0);
    }
    free(ms);
    free(bs);
    free(fs);
    free(vs);
    free(ord);
    free(az);
    free(el);
    return st;
}

static void unit_cases(const cvr_study *s, size_t u, size_t *first, size_t *count)
{
    const plan *p = s->plan_data;
    *first = u * p->ncombo;
    *count = p->ncombo;
}

static const char *const fb_names[] = {"u8", "f32"};


static cvr_status run_unit(cvr_study *s, cvr__study_worker *w, size_t u)
{
    const plan *p = s->plan_data;
    const cvr__study_grid *G = &s->grids[0];
    double az = p->view[u][0], el = p->view[u][1];
    double rad = 3.14159265358979323846 / 180.0;
    double back[3] = {cos(el * rad) * cos(az * rad), cos(el * rad) * sin(az * rad), sin(el * rad)};
    double mx = fmax(fabs(back[0]), fmax(fabs(back[1]), fabs(back[2])));
    double axis_angle = acos(mx > 1.0 ? 1.0 : mx) / rad; /* TM2 */
    cvr_camera cam;
    cvr_image truth = {0, 0, CVR_PIXEL_U8, NULL, NULL};
    char gmsg[CVR__MSG_MAX + 64];
    cvr_status gst = cvr__study_unit_truth(s, w, G, az, el, p->opacity, p->unit, &cam, &truth, gmsg, sizeof gmsg);
    if (gst == CVR_ERR_NOMEM) return gst;
    size_t first = u * p->ncombo;
    for (size_t k = 0; k < p->ncombo; k++) {
        size_t c = first + k;
        if (!cvr__study_wanted(s, c)) continue;
        const combo *cb = &p->c[k];
        cvr__study_int(s, c, "view", u);
        cvr__study_num(s, c, "azimuth", az);
        cvr__study_num(s, c, "elevation", el);
        cvr__study_num(s, c, "axis_angle", axis_angle);
        cvr__study_text(s, c, "method", cvr_method_name((cvr_method_id)cb->method));
        cvr__study_text(s, c, "blend", cvr__study_blend_names[cb->blend]);
        cvr__study_text(s, c, "framebuffer", fb_names[cb->fb]);
        cvr__study_text(s, c, "vertex_colour", cvr_vertex_colour_name((cvr_vertex_colour)cb->vc));
        if (gst) {
            cvr__study_fail(s, c, gmsg);
            continue;
        }
        cvr__render_spec sp;
        cvr__study_spec(s, &sp, cb->method, cb->blend, p->opacity, p->unit);
        sp.fb = cb->fb == 0 ? CVR_FB_U8 : CVR_FB_F32;
        sp.vertex_colour = (cvr_vertex_colour)cb->vc;
        sp.order = p->order == 1 ? CVR_ORDER_CENTROID : CVR_ORDER_BFSDFS;
        cvr__render_out o;
        cvr_status st = cvr__study_render(w->ctx, G, G->tf, &cam, &sp, &o);
        if (st == CVR_ERR_NOMEM) {
            cvr_image_free(&truth);
            return st;
        }
        if (st) {
            cvr__study_fail_status(s, c, w->ctx, st);
            continue;
        }
        cvr_metrics m;
        st = cvr_image_metrics_channels(w->ctx, cb->fb == 0 ? &o.u8 : &o.f32, &truth, 0.0, 3, &m);
        cvr_blotch bl; /* TM6 */
        if (!st) st = cvr_image_blotch(w->ctx, cb->fb == 0 ? &o.u8 : &o.f32, &truth, 3, CVR_BLOTCH_SIGMA, &bl);
        if (st) {
            cvr__study_fail_status(s, c, w->ctx, st);
            cvr__render_out_free(&o);
            continue;
        }
        cvr__study_fail(s, c, "ok");
        cvr__study_num(s, c, "rmse", m.rmse[4]);
        cvr__study_num(s, c, "psnr", m.psnr[4]);
        cvr__study_num(s, c, "max_abs", m.max_abs[4]);
        cvr__study_num(s, c, "ssim", m.ssim);
        cvr__study_num(s, c, "blotch", bl.hf_rms);
        cvr__study_num(s, c, "blotch_fraction", bl.hf_fraction);
        cvr__study_num(s, c, "error_local_sd", bl.local_sd);
        cvr__study_int(s, c, "cells_drawn", o.counters.cells_drawn);
        cvr__study_int(s, c, "primitives", o.stats.primitives);
        cvr__study_int(s, c, "fragments", o.stats.fragments);
        /* TM5 (issue 27): lost (R16) needs both buffers; a case draws into one, so it is not
         * counted here (nan) — cvr study precision counts it */
        cvr__study_num(s, c, "lost", NAN);
        cvr__study_int(s, c, "saturated", o.stats.saturated);
        cvr__study_num(s, c, "sort_s", o.timings.sort_s);
        cvr__study_num(s, c, "structures_s", o.timings.structures_s);
        cvr__study_num(s, c, "render_s", o.timings.render_s);
        cvr__study_num(s, c, "new_view_s", o.timings.sort_s + o.timings.structures_s + o.timings.render_s); /* TM4 */
        cvr__render_out_free(&o);
    }
    cvr_image_free(&truth);
    return CVR_OK;
}

static cvr_status plots(cvr_study *s, const char *dir)
{
    static const char *const by_mb1[] = {"method", "blend", NULL};
    static const char *const by_mbf1[] = {"method", "blend", "framebuffer", NULL};
    static const char *const by_mbv[] = {"method", "blend", "vertex_colour", NULL};
    static const char *const by_mbfv[] = {"method", "blend", "framebuffer", "vertex_colour", NULL};
    /* series name the vertex colour rule only when the study has more than one */
    int *vs = NULL;
    size_t nvc = 0;
    if (cvr__study_opt_names(s, "vertex-colours", &vs, &nvc)) nvc = 1;
    free(vs);
    const char *const *by_mb = nvc > 1 ? by_mbv : by_mb1, *const *by_mbf = nvc > 1 ? by_mbfv : by_mbf1;
    int sweep = cvr__study_opt_int(s, "views") == 0;
    const char *x = sweep ? "azimuth" : "axis_angle";
    const char *xl = sweep ? "azimuth (degrees)" : "angle between the view and the nearest axis (degrees)";
    cvr_status st = cvr__study_plot(s, dir, "error_vs_view_u8.svg", "RGB RMSE against the oracle, 8-bit framebuffer", x,
                                    xl, "rmse", "RGB RMSE", by_mb, 0, -1, !sweep, 1, "framebuffer", "u8");
    if (!st)
        st = cvr__study_plot(s, dir, "error_vs_view_f32.svg", "RGB RMSE against the oracle, float framebuffer", x, xl,
                             "rmse", "RGB RMSE", by_mb, 0, -1, !sweep, 1, "framebuffer", "f32");
    if (!st)
        st = cvr__study_plot(s, dir, "frontier.svg", "accuracy against the time of a new view", "new_view_s",
                             "new view (sort + structures + render), seconds", "rmse", "RGB RMSE", by_mbf, -1, -1, 1, 1,
                             NULL, NULL);
    return st;
}

const cvr__study_kind cvr__study_methods = {
    "methods",
    "methods: each method x blend x framebuffer x vertex colour rule against the oracle (--method raycast)\n"
    "over a set of views;\n"
    "per case RGB RMSE, PSNR, max error, SSIM, blotchiness of the error (blotch: RMS of the error\n"
    "minus its 1.5 px Gaussian blur; blotch_fraction: that over the RMS; error_local_sd), cells drawn, primitives, fragments, saturated fragments\n"
    "(lost is nan: it needs both buffers, see precision), and the sort / structures / render seconds of\n"
    "a new view. Plots: error_vs_view_u8.svg,\n"
    "error_vs_view_f32.svg (error against azimuth, or against the angle to the nearest axis with\n"
    "--views), frontier.svg (error against the time of a new view).\n",
    keys,
    columns,
    plan_methods,
    run_unit,
    unit_cases,
    plots,
    group,
    measures,
};
