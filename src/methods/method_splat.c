/* method_splat.c — silhouette splatting (paper section 2.3). Per view: per cell the convex hull
 * of its 8 projected corners (thickness 0 and own value, coalesced corners their depth separation
 * and averaged value, rules F3-F6 shared with faces-depth) and the projected centroid with the
 * thickness of the cell along the viewing ray through it and the scalar averaged along that
 * chord. Draw: a triangle fan from the centroid, SA/MSA back to front; optionally the hull pushed
 * out from the centroid so neighbouring splats overlap (the variant the paper suggests). Omits
 * multi-pass blending (3.2) and any correction of the splat's thickness profile. */
#include "method_internal.h"
#include "core/ctx_internal.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define SP_PREPARED 0x80u
#define SP_COUNT 0x1fu

typedef struct splat {
    cvr__method_base b;  /* MS1; vp: window x, y, z per point, double and float; front flags */
    double *cw;      /* per cell, 3: the centroid's window position */
    float *cth;      /* per cell: centroid thickness (world units) */
    float *cva;      /* per cell: centroid value */
    float *cse;      /* per cell, 2: the centroid chord's entry and exit scalars (MS8) */
    uint8_t *nh;     /* per cell: SP_PREPARED | hull vertex count */
    uint8_t *hc;     /* per cell, 8: hull corners, counter-clockwise */
    float *hth;      /* per cell, 8: hull vertex thickness */
    float *hva;      /* per cell, 8: hull vertex value */
    float *hse;      /* per cell, 16: hull vertex entry and exit scalars (MS8) */
    uint8_t *hco;    /* per cell, 8: 1 = coalesced hull vertex */
} splat;

/* MS1: the per-cell arrays */
static void sp_layout(void *mv, cvr__layout *l)
{
    splat *m = mv;
    m->cw = cvr__layout_cells(l, 3, sizeof *m->cw);
    m->cth = cvr__layout_cells(l, 1, sizeof *m->cth);
    m->cva = cvr__layout_cells(l, 1, sizeof *m->cva);
    m->cse = cvr__layout_cells(l, 2, sizeof *m->cse);
    m->nh = cvr__layout_cells(l, 1, 1);
    m->hc = cvr__layout_cells(l, 8, 1);
    m->hth = cvr__layout_cells(l, 8, sizeof *m->hth);
    m->hva = cvr__layout_cells(l, 8, sizeof *m->hva);
    m->hse = cvr__layout_cells(l, 16, sizeof *m->hse);
    m->hco = cvr__layout_cells(l, 8, 1);
}

/* Per-view structures of one cell (all 8 corners in front of the eye). */
static void prepare_cell(void *mv, const cvr_camera *cam, uint32_t c)
{
    splat *m = mv;
    const double *P[8], *W[8];
    double S[8];
    cvr__cell_corners(&m->b, c, P, W, S);

    /* S1: the hull — clusters (F5), the convex hull of the cluster representatives (F3),
     * counter-clockwise; a lone hull corner gets thickness 0 and its own scalar, a coalesced one
     * its cluster's depth separation and averaged value (F6). */
    int rep[8], size[8], reps[8], nr = 0, h[17];
    cvr__corner_clusters(W, rep, size);
    for (int n = 0; n < 8; n++)
        if (rep[n] == n) reps[nr++] = n;
    int k = cvr__hull2(W, reps, nr, h);
    if (k > 8) k = 8; /* the hull holds each representative at most once */
    uint8_t *hc = m->hc + 8 * c, *hco = m->hco + 8 * c;
    float *hth = m->hth + 8 * c, *hva = m->hva + 8 * c, *hse = m->hse + 16 * c;
    for (int i = 0; i < k; i++) {
        int n = h[i];
        hc[i] = (uint8_t)n;
        if (size[n] > 1) {
            double th, va, f, b;
            int pair[2];
            cvr__cluster_depth(P, S, rep, n, &th, &va, pair);
            cvr__pair_ends(W, S, pair, &f, &b);
            hth[i] = (float)th;
            hva[i] = (float)va;
            hse[2 * i] = (float)f;
            hse[2 * i + 1] = (float)b;
            hco[i] = 1;
        } else {
            hth[i] = 0.0f;
            hva[i] = hse[2 * i] = hse[2 * i + 1] = (float)S[n];
            hco[i] = 0;
        }
    }

    /* S2: the centroid C = the average of the 8 corners (world), projected. */
    double C[3] = {0.0, 0.0, 0.0}, savg = 0.0;
    for (int n = 0; n < 8; n++) {
        for (int a = 0; a < 3; a++) C[a] += P[n][a];
        savg += S[n];
    }
    for (int a = 0; a < 3; a++) C[a] *= 0.125;
    savg *= 0.125;
    cvr_camera_project(cam, C, m->cw + 3 * c);

    /* S3: the chord through the centroid: the viewing ray through C (orthographic −back,
     * perspective from the eye through C; it projects to C's window position) against the 12
     * face triangles (the F8 split); with t_min, t_max the extreme hits, thickness =
     * t_max − t_min and value = the mean of the scalars interpolated at the two ends (the chord's
     * trapezoid average; the first triangle in face order wins ties). No hit: thickness 0,
     * value = the cell average of the 8 corner scalars. */
    double d[3];
    if (!cam->perspective) {
        for (int a = 0; a < 3; a++) d[a] = -cam->back[a];
    } else {
        cvr__sub3(C, cam->eye, d);
        double len = sqrt(cvr__dot3(d, d));
        for (int a = 0; a < 3; a++) d[a] /= len;
    }
    double tmin = 0.0, tmax = 0.0, smin = 0.0, smax = 0.0;
    int hits = 0;
    for (int f = 0; f < 6; f++) {
        const int *fc = cvr__face_corner[f];
        for (int tr = 0; tr < 2; tr++) {
            int A = fc[0], B = fc[1 + tr], Cc = fc[2 + tr];
            double t, u, v;
            if (!cvr__ray_tri(C, d, P[A], P[B], P[Cc], &t, &u, &v)) continue;
            double s = (1.0 - u - v) * S[A] + u * S[B] + v * S[Cc];
            if (!hits || t < tmin) { tmin = t; smin = s; }
            if (!hits || t > tmax) { tmax = t; smax = s; }
            hits++;
        }
    }
    if (hits) {
        m->cth[c] = (float)(tmax - tmin);
        m->cva[c] = (float)(0.5 * (smin + smax));
        m->cse[2 * c] = (float)smin; /* MS8: t grows away from the eye: t_min is the entry */
        m->cse[2 * c + 1] = (float)smax;
    } else {
        m->cth[c] = 0.0f;
        m->cva[c] = m->cse[2 * c] = m->cse[2 * c + 1] = (float)savg;
    }
    m->nh[c] = (uint8_t)(SP_PREPARED | (unsigned)k);
}

/* S4: as F10, perspective cells too near or behind the eye are skipped. */
static cvr_status sp_prepare(void *mv, cvr_ctx *ctx, const cvr_camera *cam, const uint32_t *cells, size_t count)
{
    (void)ctx;
    return cvr__prepare_cells(mv, cam, cells, count, ((splat *)mv)->nh, prepare_cell);
}

/* S5 (MS5, as F11): the colour and alpha of a vertex of value va and thickness th at (x, y, z);
 * with the integral rule (MS8) of the segment from se[0] to se[1]. */
static cvr_vertex shade(const cvr__draw_args *a, double x, double y, double z, float th, float va, const float *se)
{
    cvr_vertex v;
    v.x = (float)x;
    v.y = (float)y;
    v.z = (float)z;
    /* MS10c: the refined rule (MS10) integrates the vertices it draws itself: no colour here */
    if (a->integral == 3) v.r = v.g = v.b = v.a = 0.0f;
    else cvr__shade_vertex(a, (double)va, (double)se[0], (double)se[1], (double)th, &v);
    return v;
}

/* S6: a prepared, selected cell counts as drawn; one whose hull has fewer than 3 vertices (zero
 * projected area) emits no triangle. */
static int sp_ready(const void *mv, uint32_t c) { return (((const splat *)mv)->nh[c] & SP_PREPARED) != 0; }

static cvr_status sp_draw_cell(void *mv, cvr_ctx *ctx, cvr__draw_args *a, uint32_t c)
{
    splat *m = mv;
    const size_t *off = m->b.ct.corner_off;
    const double grow = 1.0 + a->splat_overlap;
    int k = m->nh[c] & SP_COUNT;
    if (k < 3) return CVR_OK;
    const double *cw = m->cw + 3 * c;
    const uint8_t *hc = m->hc + 8 * c;
    const float *hth = m->hth + 8 * c, *hva = m->hva + 8 * c, *hse = m->hse + 16 * c, *cse = m->cse + 2 * c;
    size_t base = m->b.ct.base[c];
    cvr_vertex ctr = shade(a, cw[0], cw[1], cw[2], m->cth[c], m->cva[c], cse);
    cvr_vertex hv[8];
    for (int i = 0; i < k; i++) {
        size_t p = base + off[hc[i]];
        if (a->splat_overlap == 0.0) {
            /* S7: no overlap: the hull corners' own window positions (the floats every method
             * gives the raster). */
            const float *w = m->b.vp.wf + 3 * p;
            hv[i] = shade(a, 0.0, 0.0, 0.0, hth[i], hva[i], hse + 2 * i);
            hv[i].x = w[0];
            hv[i].y = w[1];
            hv[i].z = w[2];
        } else {
            /* S8: overlap F: x' = cx + (1 + F)(x − cx), likewise y, in double from the double
             * window positions; z (depth) is the corner's; thickness and value are kept. */
            const double *w = m->b.vp.wd + 3 * p;
            hv[i] = shade(a, cw[0] + grow * (w[0] - cw[0]), cw[1] + grow * (w[1] - cw[1]), w[2], hth[i], hva[i],
                          hse + 2 * i);
        }
    }
    if (a->blend != CVR_BLEND_LINEAR || a->integral == 3) {
        /* S10: multipass / exact: the same fan (one layer per cell) through method_blend.c,
         * vertex 0 the centroid with its chord and value, 1..k the hull vertices; with the
         * refined integral rule (MS10) the fan refined, in any blend. */
        cvr_vertex bv[9];
        double dv[9], dt[9], df[9], db[9];
        uint8_t pn[8], idx[24];
        bv[0] = ctr;
        dv[0] = m->cva[c];
        dt[0] = m->cth[c];
        df[0] = cse[0];
        db[0] = cse[1];
        for (int i = 0; i < k; i++) {
            bv[1 + i] = hv[i];
            dv[1 + i] = hva[i];
            dt[1 + i] = hth[i];
            df[1 + i] = hse[2 * i];
            db[1 + i] = hse[2 * i + 1];
            pn[i] = 3;
            idx[3 * i] = 0;
            idx[3 * i + 1] = (uint8_t)(1 + i);
            idx[3 * i + 2] = (uint8_t)(1 + (i + 1) % k);
        }
        if (a->integral == 3) return cvr__draw_refined(ctx, a, 1 + k, bv, df, db, dt, k, pn, idx);
        return cvr__blend_cell(ctx, a, 1 + k, bv, dv, df, db, dt, k, pn, idx, &a->primitives);
    }
    /* S9: the fan: triangles (centroid, hull[i], hull[i+1 mod k]) in counter-clockwise hull
     * order from the hull's smallest (x, y) vertex. */
    cvr_status s = CVR_OK;
    for (int i = 0; i < k && s == CVR_OK; i++) s = cvr__emit_triangle(a, &ctr, &hv[i], &hv[(i + 1) % k]);
    return s;
}

/* Per corner: a hull vertex's data for the corners of its cluster (HULL or COALESCED), else
 * UNUSED with thickness 0 and the corner's own scalar; the clusters are recomputed (F5). */
static void sp_query(const void *mv, size_t cell, int corner, double *thickness, double *value, int *kind)
{
    const splat *m = mv;
    uint8_t st = m->nh[cell];
    if (!(st & SP_PREPARED)) return;
    const double *P[8], *W[8];
    double S[8];
    cvr__cell_corners(&m->b, (uint32_t)cell, P, W, S);
    int rep[8], size[8];
    cvr__corner_clusters(W, rep, size);
    *kind = CVR__VK_UNUSED;
    *value = S[corner];
    for (int i = 0; i < (int)(st & SP_COUNT); i++)
        if (m->hc[8 * cell + (size_t)i] == rep[corner]) {
            *thickness = m->hth[8 * cell + (size_t)i];
            *value = m->hva[8 * cell + (size_t)i];
            *kind = m->hco[8 * cell + (size_t)i] ? CVR__VK_COALESCED : CVR__VK_HULL;
        }
}

/* cell_window: the test window cvr__renderer_splat_cell (renderer.c checks the arguments). */
static cvr_status sp_window(const void *mv, size_t cell, void *outv)
{
    const splat *m = mv;
    cvr__splat_cell *out = outv;
    uint8_t st = m->nh[cell];
    if (!(st & SP_PREPARED)) return CVR_OK;
    out->prepared = 1;
    out->nhull = st & SP_COUNT;
    for (int a = 0; a < 3; a++) out->cwin[a] = m->cw[3 * cell + (size_t)a];
    out->cthickness = m->cth[cell];
    out->cvalue = m->cva[cell];
    size_t base = m->b.ct.base[cell];
    for (int i = 0; i < out->nhull; i++) {
        int n = m->hc[8 * cell + (size_t)i];
        const double *w = m->b.vp.wd + 3 * (base + m->b.ct.corner_off[n]);
        out->corner[i] = n;
        for (int a = 0; a < 3; a++) out->win[i][a] = w[a];
        out->thickness[i] = m->hth[8 * cell + (size_t)i];
        out->value[i] = m->hva[8 * cell + (size_t)i];
        out->coalesced[i] = m->hco[8 * cell + (size_t)i];
    }
    return CVR_OK;
}

/* MS11: the splat's hull corners and centre, the corners moved away from the centre by 1 + F
 * (S8): y' = cy + (1 + F)(y - cy) is increasing in y, so the corners' extent [lo, hi] maps to
 * [cy + (1 + F)(lo - cy), cy + (1 + F)(hi - cy)], which holds the centre too. */
static int sp_rows(const void *mv, const cvr__draw_args *a, uint32_t c, double y[2])
{
    const splat *m = mv;
    if (!cvr__corner_rows(&m->b, c, y)) return 0;
    const double cy = m->cw[3 * c + 1], g = 1.0 + a->splat_overlap;
    if (cy != cy) return 0;
    const double lo = cy + g * (y[0] - cy), hi = cy + g * (y[1] - cy);
    y[0] = lo < y[0] ? lo : y[0];
    y[1] = hi > y[1] ? hi : y[1];
    y[0] = cy < y[0] ? cy : y[0];
    y[1] = cy > y[1] ? cy : y[1];
    return 1;
}

const cvr__method_vtable cvr__method_splat = {
    CVR_METHOD_SPLAT, "splat", sizeof(splat), CVR__VP_FLOAT, sp_layout, NULL, sp_prepare,
    cvr__begin_draw_sa_msa, sp_ready, sp_draw_cell, sp_query, sp_window, NULL, sp_rows,
};
