/* method_depthless.c — depthless cell face projection (paper section 2.1): every cell face
 * drawn once as a Gouraud-shaded quad whose vertex colours are the transfer function of the
 * vertex scalars; load-time structures only (the cell table), nothing per view — the points are
 * projected while drawing, as the VGX's geometry engine did. Variants: additive (zero opacity,
 * ONE/ONE) and with opacity (SA/MSA, back to front). Omits cell depth, by design. Over a
 * multi-block grid a face shared by two blocks is drawn by one of them (D7, set by the
 * multi-block draw: src/methods/mb_faces.c). D8: the additive variant's adds commute in an
 * 8-bit-only framebuffer, so the renderer draws such a draw's cells in index order without the
 * visibility sort (renderer.c, MS12); nothing here depends on the order of the cells. */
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
    size_t step[3];   /* cell-index step to the next cell along i, j, k */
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
    m->step[0] = 1;
    m->step[1] = (size_t)(g->ni - 1);
    m->step[2] = (size_t)(g->ni - 1) * (size_t)(g->nj - 1);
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

/* D3 in table form: for each +face mask (bit ax: the cell's +ax face is drawn, ax = i, j, k)
 * the faces in face-number order (-i, [+i], -j, [+j], -k, [+k]) — their count, their numbers and
 * their corner loops (cvr__face_corner) as one index list of the cell's 8 corners. */
static const uint8_t dl_nface[8] = {3, 4, 4, 5, 4, 5, 5, 6};
static const uint8_t dl_face[8][6] = {
    {0, 2, 4}, {0, 1, 2, 4}, {0, 2, 3, 4}, {0, 1, 2, 3, 4}, {0, 2, 4, 5}, {0, 1, 2, 4, 5}, {0, 2, 3, 4, 5},
    {0, 1, 2, 3, 4, 5},
};
static const uint8_t dl_idx[8][24] = {
    {0, 4, 6, 2, 0, 1, 5, 4, 0, 2, 3, 1},
    {0, 4, 6, 2, 1, 3, 7, 5, 0, 1, 5, 4, 0, 2, 3, 1},
    {0, 4, 6, 2, 0, 1, 5, 4, 2, 6, 7, 3, 0, 2, 3, 1},
    {0, 4, 6, 2, 1, 3, 7, 5, 0, 1, 5, 4, 2, 6, 7, 3, 0, 2, 3, 1},
    {0, 4, 6, 2, 0, 1, 5, 4, 0, 2, 3, 1, 4, 5, 7, 6},
    {0, 4, 6, 2, 1, 3, 7, 5, 0, 1, 5, 4, 0, 2, 3, 1, 4, 5, 7, 6},
    {0, 4, 6, 2, 0, 1, 5, 4, 2, 6, 7, 3, 0, 2, 3, 1, 4, 5, 7, 6},
    {0, 4, 6, 2, 1, 3, 7, 5, 0, 1, 5, 4, 2, 6, 7, 3, 0, 2, 3, 1, 4, 5, 7, 6},
};
static const uint8_t dl_four[6] = {4, 4, 4, 4, 4, 4};

static cvr_status dl_draw_cell(void *mv, cvr_ctx *ctx, cvr__draw_args *a, uint32_t c)
{
    depthless *m = mv;
    const size_t *off = m->b.ct.corner_off;
    (void)ctx;
    const uint8_t fl = m->b.ct.flags[c];
    /* D3: face ownership — a cell draws its -i, -j, -k faces, and a +i/+j/+k face when the
     * cell beyond it is absent (grid boundary) or not drawn (blanked, unselected, behind the
     * eye); so each face between two drawn cells is drawn exactly once (by the cell on its
     * + side) and every face bounding the drawn region once, by the drawn cell. */
    unsigned plus = 0;
    for (int ax = 0; ax < 3; ax++)
        if ((fl & (1 << ax)) || !m->drawn[c + m->step[ax]]) plus |= 1u << ax;
    int no = dl_nface[plus];
    const uint8_t *fnum = dl_face[plus], *fidx = dl_idx[plus];
    /* D7: faces shared with another block's drawn cell that owns them (a->skip_faces, set by the
     * multi-block draw through H10: bit f = face f, grid.h's numbering) are left out, so a face
     * of a full point-matched interface is drawn once, as D3 draws an interior face once. The
     * remaining faces keep face-number order; with no bit set (every single-grid draw) the
     * tables above are used unchanged. */
    uint8_t kface[6], kidx[24];
    const unsigned skip = a->skip_faces ? a->skip_faces[c] : 0u;
    if (skip) {
        int nk = 0;
        for (int i = 0; i < no; i++) {
            if ((skip >> fnum[i]) & 1u) continue;
            kface[nk] = fnum[i];
            memcpy(kidx + 4 * nk, fidx + 4 * i, 4);
            nk++;
        }
        if (nk == 0) return CVR_OK; /* every face drawn by the other blocks' cells */
        no = nk;
        fnum = kface;
        fidx = kidx;
    }
    /* the faces as one mesh of the cell's 8 corners (each snapped once: D5) */
    const cvr__pvert *const pp = m->pp + m->b.ct.base[c];
    const cvr__pvert *p8[8];
    for (int n = 0; n < 8; n++) p8[n] = pp + off[n];
    /* D6: a cell whose 8 snapped corners hold no pixel centre in their box has no fragment in
     * any face (raster P7): its faces are counted, not submitted — the same bytes and counters. */
    cvr_status s = CVR_OK;
    if (cvr__raster_mesh_culled(a->raster, 8, p8, no)) {
        a->primitives += (uint64_t)no;
        return CVR_OK;
    }
    if (m->additive) {
        s = cvr__raster_mesh_prepared(a->raster, 8, p8, no, dl_four, fidx);
        if (s == CVR_OK) a->primitives += (uint64_t)no;
        return s;
    }
    /* D4: with opacity, the cell's back-facing faces are drawn first, then its front-facing
     * ones (each group in face-number order); a face is front-facing when its projected
     * corner loop is counter-clockwise (positive twice-area; sign flipped for left-handed
     * cells). The additive variant draws in face-number order (its adds commute). */
    const cvr_vertex *pv = m->pv + m->b.ct.base[c];
    uint8_t idx[24];
    int ni = 0, frontf[6], nfr = 0;
    for (int i = 0; i < no; i++) {
        const int *fc = cvr__face_corner[fnum[i]];
        float ar = quad_area2(pv + off[fc[0]], pv + off[fc[1]], pv + off[fc[2]], pv + off[fc[3]]);
        if (fl & CVR__CF_LEFT) ar = -ar;
        if (ar > 0.0f) {
            frontf[nfr++] = i;
        } else {
            memcpy(idx + ni, fidx + 4 * i, 4);
            ni += 4;
        }
    }
    for (int i = 0; i < nfr; i++, ni += 4) memcpy(idx + ni, fidx + 4 * frontf[i], 4);
    s = cvr__raster_mesh_prepared(a->raster, 8, p8, no, dl_four, idx);
    if (s == CVR_OK) a->primitives += (uint64_t)no;
    return s;
}

/* MS11: the cell's faces are quads of its 8 corners as the raster snapped them (pp: R2, in
 * 1/256 pixel, so y = Y / 256 exactly, the positions the triangles are set up from); none (every
 * row) when a corner is not drawable (R3: its polygons are dropped, no position). Reads only pp,
 * as draw_cell does in the additive variant. */
static int dl_rows(const void *mv, const cvr__draw_args *a, uint32_t c, double y[2])
{
    const depthless *m = mv;
    (void)a;
    const cvr__pvert *pp = m->pp + m->b.ct.base[c];
    const size_t *off = m->b.ct.corner_off;
    int32_t lo = pp[0].y, hi = lo;
    unsigned ok = pp[0].ok;
    for (int n = 1; n < 8; n++) {
        const int32_t v = pp[off[n]].y;
        ok &= pp[off[n]].ok;
        lo = v < lo ? v : lo;
        hi = v > hi ? v : hi;
    }
    if (!ok) return 0;
    y[0] = (double)lo / 256.0;
    y[1] = (double)hi / 256.0;
    return 1;
}

const cvr__method_vtable cvr__method_depthless = {
    CVR_METHOD_DEPTHLESS, "depthless", sizeof(depthless), CVR__VP_NONE, dl_layout, NULL, NULL,
    dl_begin_draw, dl_ready, dl_draw_cell, NULL, NULL, NULL, dl_rows,
};
