/* method_faces_depth.c — cell face projection with depth (paper section 2.2). Per view: project
 * every point once; per cell find the convex hull of its 8 projected corners, give coalesced
 * corners their depth separation and averaged scalar, and give each interior corner the
 * thickness to the opposite side of the cell along its viewing ray and the average of its scalar
 * and the one interpolated there. Draw: each of the cell's 6 faces with colour TF(avg)·intensity
 * and alpha (1 − exp(−τ·d/u))·opacity, SA/MSA back to front; in the multipass and exact blend
 * modes (3.2, method_blend.c) only the front-facing faces (F13). */
#include "method_internal.h"
#include "core/ctx_internal.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Rules F1-F6 (coalescing tolerance, ray slack, hull, parallel test, clusters, cluster depth)
 * live in silhouette.c, shared with silhouette splatting. */

typedef struct faces_depth {
    cvr__method_base b;  /* MS1; vp: window x, y, z per point, double and float; front flags */
    float *thick;    /* per cell, 8: thickness (world units) */
    float *value;    /* per cell, 8: averaged scalar */
    float *sf, *sb;  /* per cell, 8: the scalars at the ray's entry and exit (MS8) */
    uint8_t *kind;   /* per cell, 8: CVR__VK_* */
    uint8_t *facing; /* per cell: bit f set = face f front-facing; bit 7 = prepared */
} faces_depth;

#define FD_PREPARED 0x80u

/* MS1: the per-cell arrays */
static void fd_layout(void *mv, cvr__layout *l)
{
    faces_depth *m = mv;
    m->thick = cvr__layout_cells(l, 8, sizeof *m->thick);
    m->value = cvr__layout_cells(l, 8, sizeof *m->value);
    m->sf = cvr__layout_cells(l, 8, sizeof *m->sf);
    m->sb = cvr__layout_cells(l, 8, sizeof *m->sb);
    m->kind = cvr__layout_cells(l, 8, 1);
    m->facing = cvr__layout_cells(l, 1, 1);
}

/* F3 via cvr__hull2: on[idx] = 1 for the hull points. */
static void hull2(const double *const w[8], const int *idx, int n, uint8_t on[8])
{
    int h[17];
    int k = cvr__hull2(w, idx, n, h);
    for (int i = 0; i < k; i++) on[h[i]] = 1;
}

/* Per-view structures of one cell (all 8 corners in front of the eye). */
static void prepare_cell(void *mv, const cvr_camera *cam, uint32_t c)
{
    faces_depth *m = mv;
    const double *P[8], *W[8];
    double S[8];
    cvr__cell_corners(&m->b, c, P, W, S);
    float *th = m->thick + 8 * c, *va = m->value + 8 * c, *sf = m->sf + 8 * c, *sb = m->sb + 8 * c;
    uint8_t *kd = m->kind + 8 * c;

    int rep[8], size[8];
    cvr__corner_clusters(W, rep, size); /* F5 */
    int reps[8], nr = 0;
    for (int n = 0; n < 8; n++)
        if (rep[n] == n) reps[nr++] = n;
    uint8_t on[8] = {0};
    hull2(W, reps, nr, on);

    for (int n = 0; n < 8; n++) {
        int r = rep[n];
        if (size[r] > 1) {
            double best, val, f, b;
            int pair[2];
            cvr__cluster_depth(P, S, rep, r, &best, &val, pair); /* F6 */
            cvr__pair_ends(W, S, pair, &f, &b);
            th[n] = (float)best;
            va[n] = (float)val;
            sf[n] = (float)f;
            sb[n] = (float)b;
            kd[n] = CVR__VK_COALESCED;
        } else if (on[n]) {
            /* F7: a lone hull corner: zero thickness, its own scalar. */
            th[n] = 0.0f;
            va[n] = sf[n] = sb[n] = (float)S[n];
            kd[n] = CVR__VK_HULL;
        } else {
            /* F8: an interior corner: the viewing ray through it (orthographic −back, perspective
             * from the eye through the corner) against the 12 triangles of the cell's faces (each
             * face c0c1c2c3 split along c0–c2 as (c0,c1,c2), (c0,c2,c3), the split the raster's
             * fan uses), skipping triangles that contain the corner; the hit farthest from the
             * corner (largest |t|) is the opposite side. Thickness = |t|, value = the average of
             * the corner's scalar and the barycentric interpolation there. No hit: thickness 0. */
            double d[3];
            if (!cam->perspective) {
                for (int a = 0; a < 3; a++) d[a] = -cam->back[a];
            } else {
                cvr__sub3(P[n], cam->eye, d);
                double len = sqrt(cvr__dot3(d, d));
                for (int a = 0; a < 3; a++) d[a] /= len;
            }
            double bt = -1.0, bs = 0.0, tsign = 1.0;
            for (int f = 0; f < 6; f++) {
                const int *fc = cvr__face_corner[f];
                for (int tr = 0; tr < 2; tr++) {
                    int A = fc[0], B = fc[1 + tr], C = fc[2 + tr];
                    if (A == n || B == n || C == n) continue;
                    double t, u, v;
                    if (!cvr__ray_tri(P[n], d, P[A], P[B], P[C], &t, &u, &v)) continue;
                    if (fabs(t) > bt) {
                        bt = fabs(t);
                        bs = (1.0 - u - v) * S[A] + u * S[B] + v * S[C];
                        tsign = t;
                    }
                }
            }
            if (bt >= 0.0) {
                th[n] = (float)bt;
                va[n] = (float)(0.5 * (S[n] + bs));
                /* MS8: the ray runs away from the eye: a hit ahead (t > 0) is the exit */
                sf[n] = (float)(tsign > 0.0 ? S[n] : bs);
                sb[n] = (float)(tsign > 0.0 ? bs : S[n]);
                kd[n] = CVR__VK_INTERIOR;
            } else {
                th[n] = 0.0f;
                va[n] = sf[n] = sb[n] = (float)S[n];
                kd[n] = CVR__VK_MISSED;
            }
        }
    }

    /* F9: a face is front-facing when its projected corner loop is counter-clockwise (positive
     * twice-area from the diagonals), the sign flipped for left-handed cells. */
    uint8_t mask = FD_PREPARED;
    for (int f = 0; f < 6; f++) {
        const int *fc = cvr__face_corner[f];
        double a0[2] = {W[fc[2]][0] - W[fc[0]][0], W[fc[2]][1] - W[fc[0]][1]};
        double a1[2] = {W[fc[3]][0] - W[fc[1]][0], W[fc[3]][1] - W[fc[1]][1]};
        double ar = a0[0] * a1[1] - a0[1] * a1[0];
        if (m->b.ct.flags[c] & CVR__CF_LEFT) ar = -ar;
        if (ar > 0.0) mask |= (uint8_t)(1u << f);
    }
    m->facing[c] = mask;
}

static cvr_status fd_prepare(void *mv, cvr_ctx *ctx, const cvr_camera *cam, const uint32_t *cells, size_t count)
{
    (void)ctx;
    return cvr__prepare_cells(mv, cam, cells, count, ((faces_depth *)mv)->facing, prepare_cell);
}

static int fd_ready(const void *mv, uint32_t c) { return (((const faces_depth *)mv)->facing[c] & FD_PREPARED) != 0; }

static cvr_status fd_draw_cell(void *mv, cvr_ctx *ctx, cvr__draw_args *a, uint32_t c)
{
    faces_depth *m = mv;
    const size_t *off = m->b.ct.corner_off;
    uint8_t mask = m->facing[c];
    cvr_vertex v[8];
    const float *th = m->thick + 8 * c, *va = m->value + 8 * c, *sf = m->sf + 8 * c, *sb = m->sb + 8 * c;
    size_t base = m->b.ct.base[c];
    for (int n = 0; n < 8; n++) {
        const float *w = m->b.vp.wf + 3 * (base + off[n]);
        v[n].x = w[0];
        v[n].y = w[1];
        v[n].z = w[2];
    }
    if (a->integral == 3) {
        /* MS10: the refined integral rule: the faces of F13 (front-facing) in multipass / exact,
         * all 6 in F12's order in linear, each face refined */
        double dt[8], df[8], db[8];
        uint8_t pn[6], idx[24];
        int np = 0;
        for (int n = 0; n < 8; n++) {
            dt[n] = (double)th[n];
            df[n] = (double)sf[n];
            db[n] = (double)sb[n];
        }
        for (int pass = a->blend != CVR_BLEND_LINEAR; pass < 2; pass++)
            for (int f = 0; f < 6; f++) {
                if (((mask >> f) & 1u) != (unsigned)pass) continue;
                for (int i = 0; i < 4; i++) idx[4 * np + i] = (uint8_t)cvr__face_corner[f][i];
                pn[np++] = 4;
            }
        return cvr__draw_refined(ctx, a, 8, v, df, db, dt, np, pn, idx);
    }
    if (a->blend != CVR_BLEND_LINEAR) {
        /* F13: multipass / exact draw only the front-facing faces, in face-number order: they
         * tile the cell's projection once (a convex cell), and their corners carry the
         * thickness to the back (0 on the silhouette). Drawing all 6 as linear does would put
         * two layers, each with the whole thickness, on every pixel: the medium twice. */
        double dv[8], dt[8], df[8], db[8];
        uint8_t pn[6], idx[24];
        int np = 0;
        for (int n = 0; n < 8; n++) {
            v[n].r = v[n].g = v[n].b = v[n].a = 0.0f;
            dv[n] = (double)va[n];
            dt[n] = (double)th[n];
            df[n] = (double)sf[n];
            db[n] = (double)sb[n];
        }
        for (int f = 0; f < 6; f++) {
            if (!((mask >> f) & 1u)) continue;
            for (int i = 0; i < 4; i++) idx[4 * np + i] = (uint8_t)cvr__face_corner[f][i];
            pn[np++] = 4;
        }
        return cvr__blend_cell(ctx, a, 8, v, dv, df, db, dt, np, pn, idx, &a->primitives);
    }
    /* F11 (MS5): colour TF rgb(avg) · intensity, alpha (1 − exp(−τ(avg)·d/u)) · opacity; the
     * integral rule (MS8): the premultiplied integral of the corner's segment. */
    for (int n = 0; n < 8; n++) cvr__shade_vertex(a, (double)va[n], (double)sf[n], (double)sb[n], (double)th[n], &v[n]);
    /* F12: back-facing faces first, then front-facing, each in face-number order. */
    for (int pass = 0; pass < 2; pass++)
        for (int f = 0; f < 6; f++) {
            if (((mask >> f) & 1u) != (unsigned)pass) continue;
            const int *fc = cvr__face_corner[f];
            cvr_vertex qv[4] = {v[fc[0]], v[fc[1]], v[fc[2]], v[fc[3]]};
            cvr_status s = cvr_raster_quad(a->raster, qv);
            if (s != CVR_OK) return s;
            a->primitives++;
        }
    return CVR_OK;
}

static void fd_query(const void *mv, size_t cell, int corner, double *thickness, double *value, int *kind)
{
    const faces_depth *m = mv;
    if (!(m->facing[cell] & FD_PREPARED)) return;
    *thickness = m->thick[8 * cell + (size_t)corner];
    *value = m->value[8 * cell + (size_t)corner];
    *kind = m->kind[8 * cell + (size_t)corner];
}

/* MS11: faces of the cell's corners (and, refined, points inside them) */
static int fd_rows(const void *mv, const cvr__draw_args *a, uint32_t c, double y[2])
{
    (void)a;
    return cvr__corner_rows(&((const faces_depth *)mv)->b, c, y);
}

const cvr__method_vtable cvr__method_faces_depth = {
    CVR_METHOD_FACES_DEPTH, "faces-depth", sizeof(faces_depth), CVR__VP_FLOAT, fd_layout, NULL, fd_prepare,
    cvr__begin_draw_sa_msa, fd_ready, fd_draw_cell, fd_query, NULL, NULL, fd_rows,
};
