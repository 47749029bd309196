/* method_tetra.c — projected tetrahedra (Shirley & Tuchman 1990), the method the paper compares
 * its own against (sections 2.4 and 4, Williams; VTK's projected-tetrahedra mapper): per view,
 * each cell split into 5 tetrahedra alternating with (i+j+k) parity, each projected in screen
 * space as 3 or 4 triangles around its thick vertex; drawn in visibility order of tetrahedra,
 * SA/MSA, like incoherent projection's polygons (multipass / exact per tetrahedron, T8). Omits any
 * global sort of tetrahedra (the order is the cells' order refined within each cell, rule T4). */
#include "method_internal.h"
#include "core/ctx_internal.h"
#include "cvr/tet_projection.h"
#include "renderer_hooks.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define TT_PREPARED 1u
#define TT_MAX_PARTS 16
#define TT_MIN_SLICE 1024 /* I4 of method_incoherent.c: contiguous slices, fixed per-cell slots */
#define TT_THICK 8        /* triangle vertex code of the thick vertex (0..7: cell corners) */

/* Per-view record of one cell (fixed size, indexed by cell). */
typedef struct tt_cell {
    float tv[5][7];        /* per tetrahedron in drawing order: thick vertex x, y, z_eye, d, value
                            * (the mean), s_front, s_back (the ends, MS8) */
    uint8_t tet[5];        /* drawing order: index into cvr_hex_to_5tets (4 = the centre) */
    uint8_t cls[5];
    uint8_t ntri[5];
    uint8_t tri[5][4][3];  /* cell corner 0..7, or TT_THICK */
    uint8_t flags;
} tt_cell;

typedef struct tetra {
    cvr__method_base b; /* MS1; vp: per point wd x_win, y_win, z' (I1); wf x_win, y_win, z_eye (raster) */
    const uint32_t *order; /* the visibility order, while prepare_view builds */
    tt_cell *cell;   /* per cell */
    cvr__screen sc;
    const cvr_camera *cam;
    int parity;      /* H12 (renderer_hooks.h): the split's parity offset, 0 or 1 (default 0) */
} tetra;

/* H12: the parity offset of the split (renderer.c checks the method and the value). */
void cvr__tetra_set_parity(void *mv, int p) { ((tetra *)mv)->parity = p & 1; }

/* MS1: the per-cell records */
static void tt_layout(void *mv, cvr__layout *l)
{
    tetra *m = mv;
    m->cell = cvr__layout_cells(l, 1, sizeof *m->cell);
}

/* Per-view record of cell c (all 8 corners in front of the eye). */
static void prepare_cell(tetra *m, uint32_t c)
{
    const cvr_grid *g = m->b.g;
    const double *P[8], *W[8];
    double S[8];
    cvr__cell_corners(&m->b, c, P, W, S);
    size_t ci = (size_t)(g->ni - 1), cj = (size_t)(g->nj - 1);
    size_t i = c % ci, j = (c / ci) % cj, k = c / (ci * cj);
    int T[5][4];
    /* T2 (tet_projection.c): parity (i+j+k)&1 alternates the split, so neighbours conform; plus
     * the block's offset (H12, 0 for a grid of its own; MBO10 of mb_parity.c across blocks). */
    cvr_hex_to_5tets((int)((i + j + k + (size_t)m->parity) & 1u), T);

    /* T4: visibility order of the tetrahedra. The cells come in a visibility order (back to
     * front) and every tetrahedron lies in its cell, so tetrahedra of different cells are
     * already ordered; only the 5 of one cell need ordering. Each corner tetrahedron T[t]
     * (t < 4; apex T[t][0]) meets the centre one T[4] in the face T[t][1..3], and its other 3
     * faces lie on the cell's boundary. In a convex cell a viewing ray that leaves a corner
     * tetrahedron through the cell boundary leaves the cell for good, so a ray meeting two
     * corner tetrahedra passes corner -> centre -> corner: the one it meets first is in front
     * of the centre, the other behind, and each is so for every ray, since the shared face
     * is planar. So "corner tetrahedra behind the centre, the centre, those in front" is a
     * visibility order: a corner is in front when the eye sees the shared face from the
     * apex's side (cvr_camera_facing > 0 with the normal toward the apex); edge-on (= 0)
     * faces separate projections that do not overlap, and count as behind. Cells with bent
     * faces are not quite convex and the order is then approximate near their silhouettes. */
    uint8_t order[5], ins = 0;
    int fr[4];
    for (int t = 0; t < 4; t++) {
        const double *ap = P[T[t][0]], *a = P[T[t][1]], *b = P[T[t][2]], *cc = P[T[t][3]];
        double e1[3], e2[3], nrm[3], da[3];
        cvr__sub3(b, a, e1);
        cvr__sub3(cc, a, e2);
        cvr__cross3(e1, e2, nrm);
        cvr__sub3(ap, a, da);
        if (cvr__dot3(nrm, da) < 0.0)
            for (int q = 0; q < 3; q++) nrm[q] = -nrm[q];
        fr[t] = cvr_camera_facing(m->cam, a, nrm) > 0.0;
    }
    for (int t = 0; t < 4; t++)
        if (!fr[t]) order[ins++] = (uint8_t)t;
    order[ins++] = 4;
    for (int t = 0; t < 4; t++)
        if (fr[t]) order[ins++] = (uint8_t)t;

    tt_cell *rc = &m->cell[c];
    for (int o = 0; o < 5; o++) {
        int t = order[o];
        double xyz[12], s4[4];
        for (int v = 0; v < 4; v++) {
            for (int a = 0; a < 3; a++) xyz[3 * v + a] = W[T[t][v]][a];
            s4[v] = S[T[t][v]];
        }
        cvr_tet_proj tp;
        rc->tet[o] = (uint8_t)t;
        if (cvr_tet_project(xyz, s4, &tp, NULL) != CVR_OK) { /* non-finite: nothing */
            rc->cls[o] = 0;
            rc->ntri[o] = 0;
            continue;
        }
        const cvr_proj_vertex *th = &tp.vert[4];
        /* T5: the thick vertex carries the chord (I2) and the mean of its entry and exit
         * scalars; the silhouette corners have thickness 0 and their own scalar. */
        rc->tv[o][0] = (float)th->x;
        rc->tv[o][1] = (float)th->y;
        rc->tv[o][2] = (float)cvr__screen_zeye(&m->sc, th->z_front);
        rc->tv[o][3] = (float)cvr__screen_chord(&m->sc, th->x, th->y, th->z_front, th->z_back);
        rc->tv[o][4] = (float)(0.5 * (th->s_front + th->s_back));
        rc->tv[o][5] = (float)th->s_front;
        rc->tv[o][6] = (float)th->s_back;
        rc->cls[o] = (uint8_t)tp.cls;
        rc->ntri[o] = (uint8_t)tp.n_tris;
        for (int q = 0; q < tp.n_tris; q++)
            for (int v = 0; v < 3; v++) {
                int id = tp.tri[q][v];
                rc->tri[o][q][v] = (uint8_t)(id == 4 ? TT_THICK : T[t][id]);
            }
    }
    rc->flags = TT_PREPARED;
}

static cvr_status tt_slice(void *mv, int part, size_t q0, size_t q1)
{
    tetra *m = mv;
    (void)part;
    for (size_t q = q0; q < q1; q++) {
        uint32_t c = m->order[q];
        /* F10 (as faces-depth): perspective cells too near or behind the eye are skipped. */
        m->cell[c].flags = 0;
        if (cvr__cell_in_front(&m->b.ct, m->b.vp.front, c)) prepare_cell(m, c);
    }
    return CVR_OK;
}

static cvr_status tt_prepare(void *mv, cvr_ctx *ctx, const cvr_camera *cam, const uint32_t *cells, size_t count)
{
    tetra *m = mv;
    const cvr_grid *g = m->b.g;
    (void)ctx;
    m->cam = cam;
    cvr__screen_init(cam, &m->sc);
    for (size_t p = 0; p < g->npts; p++) m->b.vp.wd[3 * p + 2] = cvr__screen_depth(&m->sc, m->b.vp.wd[3 * p + 2]);
    for (size_t c = 0; c < g->ncells; c++) m->cell[c].flags = 0;
    int np = cvr__slice_count(m->b.threads, count, TT_MIN_SLICE, TT_MAX_PARTS);
    cvr_status st[TT_MAX_PARTS];
    m->order = cells;
    cvr__run_slices(np, count, tt_slice, m, st);
    m->order = NULL;
    m->cam = NULL;
    return CVR_OK;
}

/* MS5 (I6 of method_incoherent.c): a vertex at (x, y, z) of thickness d and value s (the mean
 * rule), or of the segment from sf to sb (the integral rule, MS8). */
static void shade(const cvr__draw_args *a, float x, float y, float z, double d, double s, double sf, double sb,
                  cvr_vertex *v)
{
    v->x = x;
    v->y = y;
    v->z = z;
    /* MS10c: the refined rule (MS10) integrates the vertices it draws itself: no colour here */
    if (a->integral == 3) v->r = v->g = v->b = v->a = 0.0f;
    else cvr__shade_vertex(a, s, sf, sb, d, v);
}

static int tt_ready(const void *mv, uint32_t c) { return (((const tetra *)mv)->cell[c].flags & TT_PREPARED) != 0; }

static cvr_status tt_draw_cell(void *mv, cvr_ctx *ctx, cvr__draw_args *a, uint32_t c)
{
    tetra *m = mv;
    const size_t *off = m->b.ct.corner_off;
    const tt_cell *rc = &m->cell[c];
    cvr_status s;
    cvr_vertex v[9];
    size_t base = m->b.ct.base[c];
    for (int n = 0; n < 8; n++) {
        size_t p = base + off[n];
        const float *w = m->b.vp.wf + 3 * p;
        shade(a, w[0], w[1], w[2], 0.0, m->b.g->scalar[p], m->b.g->scalar[p], m->b.g->scalar[p], &v[n]);
    }
    if (a->integral == 3) {
        /* MS10: the integral rule, each tetrahedron's triangles refined, any blend */
        double dt[9], df[9], db[9];
        for (int n = 0; n < 8; n++) {
            df[n] = db[n] = m->b.g->scalar[base + off[n]];
            dt[n] = 0.0;
        }
        for (int o = 0; o < 5; o++) {
            if (!rc->ntri[o]) continue;
            const float *t = rc->tv[o];
            v[TT_THICK].x = t[0], v[TT_THICK].y = t[1], v[TT_THICK].z = t[2];
            dt[TT_THICK] = (double)t[3];
            df[TT_THICK] = (double)t[5];
            db[TT_THICK] = (double)t[6];
            uint8_t pn[4] = {3, 3, 3, 3};
            s = cvr__draw_refined(ctx, a, 9, v, df, db, dt, rc->ntri[o], pn, &rc->tri[o][0][0]);
            if (s != CVR_OK) return s;
        }
        return CVR_OK;
    }
    if (a->blend != CVR_BLEND_LINEAR) {
        /* T8: multipass / exact: each tetrahedron is the unit of the fit (it is the cell of the
         * tetrahedral mesh; its 3 or 4 triangles tile its projection once): corners thickness 0
         * with their scalar, the thick vertex its chord and value; method_blend.c. */
        double dv[9], dt[9], df[9], db[9];
        for (int n = 0; n < 8; n++) {
            dv[n] = df[n] = db[n] = m->b.g->scalar[base + off[n]];
            dt[n] = 0.0;
        }
        for (int o = 0; o < 5; o++) {
            if (!rc->ntri[o]) continue;
            const float *t = rc->tv[o];
            shade(a, t[0], t[1], t[2], (double)t[3], (double)t[4], (double)t[5], (double)t[6], &v[TT_THICK]);
            dv[TT_THICK] = (double)t[4];
            dt[TT_THICK] = (double)t[3];
            df[TT_THICK] = (double)t[5];
            db[TT_THICK] = (double)t[6];
            uint8_t pn[4] = {3, 3, 3, 3};
            s = cvr__blend_cell(ctx, a, 9, v, dv, df, db, dt, rc->ntri[o], pn, &rc->tri[o][0][0], &a->primitives);
            if (s != CVR_OK) return s;
        }
        return CVR_OK;
    }
    for (int o = 0; o < 5; o++) {
        if (!rc->ntri[o]) continue;
        const float *t = rc->tv[o];
        shade(a, t[0], t[1], t[2], (double)t[3], (double)t[4], (double)t[5], (double)t[6], &v[TT_THICK]);
        for (int k = 0; k < rc->ntri[o]; k++) {
            const uint8_t *tr = rc->tri[o][k];
            if ((s = cvr__emit_triangle(a, &v[tr[0]], &v[tr[1]], &v[tr[2]])) != CVR_OK) return s;
        }
    }
    return CVR_OK;
}

/* query_vertex: the cell's thickness on the viewing ray through corner n's window position,
 * summed over the 5 tetrahedra (each's thickness there, interpolated on the triangle that holds
 * it), and the thickness-weighted mean of their thick vertices' values (the corners' own values
 * are left out: a test window, not used for drawing); kind INTERIOR (> 0) or HULL. */
static void tt_query(const void *mv, size_t cell, int corner, double *thickness, double *value, int *kind)
{
    const tetra *m = mv;
    const tt_cell *rc = &m->cell[cell];
    double th = 0.0, wv = 0.0;
    if (rc->flags & TT_PREPARED) {
        size_t base = m->b.ct.base[cell];
        const double *P = m->b.vp.wd + 3 * (base + m->b.ct.corner_off[corner]);
        for (int o = 0; o < 5; o++) {
            for (int k = 0; k < rc->ntri[o]; k++) {
                double x[3], y[3];
                int ti = -1;
                for (int v = 0; v < 3; v++) {
                    int id = rc->tri[o][k][v];
                    if (id == TT_THICK) {
                        x[v] = rc->tv[o][0];
                        y[v] = rc->tv[o][1];
                        ti = v;
                    } else {
                        const double *w = m->b.vp.wd + 3 * (base + m->b.ct.corner_off[id]);
                        x[v] = w[0];
                        y[v] = w[1];
                    }
                }
                double det = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
                if (ti < 0 || det == 0.0) continue;
                double l[3];
                l[1] = ((P[0] - x[0]) * (y[2] - y[0]) - (P[1] - y[0]) * (x[2] - x[0])) / det;
                l[2] = ((x[1] - x[0]) * (P[1] - y[0]) - (y[1] - y[0]) * (P[0] - x[0])) / det;
                l[0] = 1.0 - l[1] - l[2];
                if (l[0] < -1e-9 || l[1] < -1e-9 || l[2] < -1e-9) continue;
                double d = l[ti] * (double)rc->tv[o][3];
                th += d;
                wv += d * (double)rc->tv[o][4];
                break;
            }
        }
        *kind = th > 0.0 ? CVR__VK_INTERIOR : CVR__VK_HULL;
        *thickness = th;
        *value = th > 0.0 ? wv / th : m->b.g->scalar[base + m->b.ct.corner_off[corner]];
    }
}

/* cell_window: the test window cvr__renderer_tetra_cell (renderer.c checks the arguments). */
static cvr_status tt_window(const void *mv, size_t cell, void *outv)
{
    const tetra *m = mv;
    cvr__tetra_cell *out = outv;
    const tt_cell *rc = &m->cell[cell];
    if (!(rc->flags & TT_PREPARED)) return CVR_OK;
    out->prepared = 1;
    for (int o = 0; o < 5; o++) {
        out->tet[o] = rc->tet[o];
        out->cls[o] = rc->cls[o];
        out->ntri[o] = rc->ntri[o];
        out->thick_x[o] = rc->tv[o][0];
        out->thick_y[o] = rc->tv[o][1];
        out->thickness[o] = rc->tv[o][3];
        out->value[o] = rc->tv[o][4];
    }
    return CVR_OK;
}

/* MS11: tetrahedra of the cell's corners (their projections and points inside them) */
static int tt_rows(const void *mv, const cvr__draw_args *a, uint32_t c, double y[2])
{
    (void)a;
    return cvr__corner_rows(&((const tetra *)mv)->b, c, y);
}

const cvr__method_vtable cvr__method_tetra = {
    CVR_METHOD_TETRA, "tetra", sizeof(tetra), CVR__VP_FLOAT, tt_layout, NULL, tt_prepare,
    cvr__begin_draw_sa_msa, tt_ready, tt_draw_cell, tt_query, tt_window, NULL, tt_rows,
};
