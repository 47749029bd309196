/* method_depthless.c — depthless cell face projection (paper section 2.1): every cell face
 * drawn once as a Gouraud-shaded quad whose vertex colours are the transfer function of the
 * vertex scalars; load-time structures only (the cell table), nothing per view — the points are
 * projected while drawing, as the VGX's geometry engine did. Variants: additive (zero opacity,
 * ONE/ONE) and with opacity (SA/MSA, back to front). Omits cell depth, by design. */
#include "method_internal.h"
#include "core/ctx_internal.h"
#include "raster/raster_internal.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct depthless {
    cvr__method_base b; /* MS1; no per-view points: they are projected while drawing */
    int additive;     /* this draw's variant */
    const cvr__draw_args *args; /* this draw's (for the point slices) */
    cvr_vertex *pv;   /* per point: window position and colour (rebuilt each draw) */
    cvr__pvert *pp;   /* per point: pv snapped and quantised by the raster (raster P6, each draw) */
    uint8_t *front;   /* per point: in front of the near distance */
    uint8_t *drawn;   /* per cell: drawn by this draw */
} depthless;

/* MS1: the per-point and per-cell arrays */
static void dl_layout(void *mv, cvr__layout *l)
{
    depthless *m = mv;
    m->pv = cvr__layout_points(l, 1, sizeof *m->pv);
    m->pp = cvr__layout_points(l, 1, sizeof *m->pp);
    m->front = cvr__layout_points(l, 1, 1);
    m->drawn = cvr__layout_cells(l, 1, 1);
}

static double clamp01(double x) { return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x); }

/* Twice the signed area of the projected quad (c0..c3), from its diagonals. */
static float quad_area2(const cvr_vertex *a, const cvr_vertex *b, const cvr_vertex *c, const cvr_vertex *d)
{
    return (c->x - a->x) * (d->y - b->y) - (c->y - a->y) * (d->x - b->x);
}

/* Points q0..q1 of the draw: window position and colour, snapped and quantised, in front. */
static cvr_status dl_points(void *mv, int part, size_t q0, size_t q1)
{
    depthless *m = mv;
    const cvr__draw_args *a = m->args;
    const cvr_grid *g = m->b.g;
    const int additive = m->additive;
    const double nearz = -cvr__camera_near(a->cam);
    (void)part;
    for (size_t p = q0; p < q1; p++) {
        double w[3], rgba[4];
        cvr_camera_project(a->cam, g->xyz + 3 * p, w);
        cvr_vertex *v = &m->pv[p];
        v->x = (float)w[0];
        v->y = (float)w[1];
        v->z = (float)w[2];
        cvr_tf_eval(a->tf, g->scalar[p], rgba);
        /* D1: a = clamp(τ · opacity scale, 0, 1); colour = rgb · intensity (the raster clamps
         * to [0, 1]), alpha a. The additive variant ("zero opacity") premultiplies the colour by
         * a and sends alpha 0: it only emits, so the framebuffer's alpha stays the background's. */
        double al = clamp01(rgba[3] * a->opacity);
        double k = additive ? a->intensity * al : a->intensity;
        v->r = (float)(rgba[0] * k);
        v->g = (float)(rgba[1] * k);
        v->b = (float)(rgba[2] * k);
        v->a = additive ? 0.0f : (float)al;
        m->front[p] = (uint8_t)(!a->cam->perspective || v->z <= nearz);
    }
    /* D5: each point is validated, snapped and quantised once per draw for all the cells that
     * use it (raster P6: the same vertices as cvr_raster_mesh would make of pv, cell by cell) */
    cvr__raster_prepare(a->raster, q1 - q0, m->pv + q0, m->pp + q0);
    return CVR_OK;
}

/* The draw's points and the cells it draws; the faces per cell in dl_draw_cell. */
static cvr_status dl_begin_draw(void *mv, cvr_ctx *ctx, cvr__draw_args *a)
{
    depthless *m = mv;
    const cvr_grid *g = m->b.g;
    (void)ctx;
    const int additive = m->additive = a->variant == CVR_DEPTHLESS_ADDITIVE;
    cvr_status s = additive ? cvr_raster_blend(a->raster, CVR_BF_ONE, CVR_BF_ONE)
                            : cvr_raster_blend(a->raster, CVR_BF_SA, CVR_BF_MSA);
    if (s != CVR_OK) return s;

    /* Per point (D1, D5), in slices on the renderer's threads (each point on its own: the same
     * values on any thread count) */
    m->args = a;
    const int np = cvr__slice_count(m->b.threads, g->npts, 16384, 64);
    cvr_status st[64];
    cvr__run_slices(np, g->npts, dl_points, m, st);

    /* D2: a cell is drawn when it is in the order, selected, and (perspective) has all 8
     * corners in front of the near distance. */
    memset(m->drawn, 0, g->ncells);
    for (size_t q = 0; q < a->count; q++) {
        uint32_t c = a->cells[q];
        if (a->select && !a->select[c]) continue;
        if (a->cam->perspective && !cvr__cell_in_front(&m->b.ct, m->front, c)) continue;
        m->drawn[c] = 1;
    }
    return CVR_OK;
}

static int dl_ready(const void *mv, uint32_t c) { return ((const depthless *)mv)->drawn[c]; }

static cvr_status dl_draw_cell(void *mv, cvr_ctx *ctx, cvr__draw_args *a, uint32_t c)
{
    depthless *m = mv;
    const cvr_grid *g = m->b.g;
    const int additive = m->additive;
    const size_t *off = m->b.ct.corner_off;
    const size_t step[3] = {1, (size_t)(g->ni - 1), (size_t)(g->ni - 1) * (size_t)(g->nj - 1)};
    (void)ctx;
    const cvr_vertex *pv = m->pv + m->b.ct.base[c];
    uint8_t fl = m->b.ct.flags[c];
    /* D3: face ownership — a cell draws its -i, -j, -k faces, and a +i/+j/+k face when the
     * cell beyond it is absent (grid boundary) or not drawn (blanked, unselected, behind the
     * eye); so each face between two drawn cells is drawn exactly once (by the cell on its
     * + side) and every face bounding the drawn region once, by the drawn cell. */
    int faces[6], nf = 0;
    for (int ax = 0; ax < 3; ax++) {
        faces[nf++] = 2 * ax;
        if ((fl & (1 << ax)) || !m->drawn[c + step[ax]]) faces[nf++] = 2 * ax + 1;
    }
    /* D4: with opacity, the cell's back-facing faces are drawn first, then its front-facing
     * ones (each group in face-number order); a face is front-facing when its projected
     * corner loop is counter-clockwise (positive twice-area; sign flipped for left-handed
     * cells). The additive variant draws in face-number order (its adds commute). */
    int order[6], no = 0;
    if (additive) {
        for (int i = 0; i < nf; i++) order[no++] = faces[i];
    } else {
        int frontf[6], nfr = 0;
        for (int i = 0; i < nf; i++) {
            const int *fc = cvr__face_corner[faces[i]];
            float ar = quad_area2(pv + off[fc[0]], pv + off[fc[1]], pv + off[fc[2]], pv + off[fc[3]]);
            if (fl & CVR__CF_LEFT) ar = -ar;
            if (ar > 0.0f) frontf[nfr++] = faces[i];
            else order[no++] = faces[i];
        }
        for (int i = 0; i < nfr; i++) order[no++] = frontf[i];
    }
    /* the faces, in that order, as one mesh of the cell's 8 corners (each snapped once: D5) */
    const cvr__pvert *const pp = m->pp + m->b.ct.base[c];
    const cvr__pvert *p8[8];
    uint8_t cnt[6], idx[24];
    for (int n = 0; n < 8; n++) p8[n] = pp + off[n];
    for (int i = 0; i < no; i++) {
        const int *fc = cvr__face_corner[order[i]];
        cnt[i] = 4;
        for (int k = 0; k < 4; k++) idx[4 * i + k] = (uint8_t)fc[k];
    }
    cvr_status s = cvr__raster_mesh_prepared(a->raster, 8, p8, no, cnt, idx);
    if (s != CVR_OK) return s;
    a->primitives += (uint64_t)no;
    return CVR_OK;
}

/* MS11: the cell's faces are quads of its 8 corners as this draw projected them (pv) */
static int dl_rows(const void *mv, const cvr__draw_args *a, uint32_t c, double y[2])
{
    const depthless *m = mv;
    (void)a;
    const cvr_vertex *pv = m->pv + m->b.ct.base[c];
    double lo = INFINITY, hi = -INFINITY;
    for (int n = 0; n < 8; n++) {
        const double v = pv[m->b.ct.corner_off[n]].y;
        if (v != v) return 0;
        lo = v < lo ? v : lo;
        hi = v > hi ? v : hi;
    }
    y[0] = lo;
    y[1] = hi;
    return 1;
}

const cvr__method_vtable cvr__method_depthless = {
    CVR_METHOD_DEPTHLESS, "depthless", sizeof(depthless), CVR__VP_NONE, dl_layout, NULL, NULL,
    dl_begin_draw, dl_ready, dl_draw_cell, NULL, NULL, NULL, dl_rows,
};
