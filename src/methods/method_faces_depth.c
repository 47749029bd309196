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
    const cvr_grid *g;
    cvr__cell_table ct;
    cvr__view_points vp; /* window x, y, z per point, double and float; front flags */
    float *thick;    /* per cell, 8: thickness (world units) */
    float *value;    /* per cell, 8: averaged scalar */
    uint8_t *kind;   /* per cell, 8: CVR__VK_* */
    uint8_t *facing; /* per cell: bit f set = face f front-facing; bit 7 = prepared */
} faces_depth;

#define FD_PREPARED 0x80u

static void fd_destroy(void *mv)
{
    faces_depth *m = mv;
    if (!m) return;
    cvr__cell_table_free(&m->ct);
    cvr__view_points_free(&m->vp);
    free(m->thick);
    free(m->value);
    free(m->kind);
    free(m->facing);
    free(m);
}

static cvr_status fd_create(cvr_ctx *ctx, const cvr_grid *g, void **out)
{
    faces_depth *m = calloc(1, sizeof *m);
    if (!m) return cvr__error(ctx, CVR_ERR_NOMEM, "faces-depth: out of memory");
    m->g = g;
    cvr_status s = cvr__cell_table_build(ctx, g, &m->ct);
    if (s != CVR_OK) { fd_destroy(m); return s; }
    size_t nc = g->ncells ? g->ncells : 1, n8;
    if (!cvr__mul_size(nc, 8, &n8)) { fd_destroy(m); return cvr__error(ctx, CVR_ERR_DIMS, "faces-depth: too many cells"); }
    const int pts_ok = cvr__view_points_alloc(&m->vp, g->npts, 1);
    m->thick = malloc(n8 * sizeof *m->thick);
    m->value = malloc(n8 * sizeof *m->value);
    m->kind = malloc(n8);
    m->facing = calloc(nc, 1);
    if (!pts_ok || !m->thick || !m->value || !m->kind || !m->facing) {
        fd_destroy(m);
        return cvr__error(ctx, CVR_ERR_NOMEM, "faces-depth: out of memory for %zu cells", g->ncells);
    }
    *out = m;
    return CVR_OK;
}

/* F3 via cvr__hull2: on[idx] = 1 for the hull points. */
static void hull2(const double *const w[8], const int *idx, int n, uint8_t on[8])
{
    int h[17];
    int k = cvr__hull2(w, idx, n, h);
    for (int i = 0; i < k; i++) on[h[i]] = 1;
}

/* Per-view structures of one cell (all 8 corners in front of the eye). */
static void prepare_cell(faces_depth *m, const cvr_camera *cam, size_t c)
{
    const cvr_grid *g = m->g;
    const size_t *off = m->ct.corner_off;
    size_t base = m->ct.base[c];
    const double *P[8], *W[8];
    double S[8];
    for (int n = 0; n < 8; n++) {
        size_t p = base + off[n];
        P[n] = g->xyz + 3 * p;
        W[n] = m->vp.wd + 3 * p;
        S[n] = g->scalar[p];
    }
    float *th = m->thick + 8 * c, *va = m->value + 8 * c;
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
            double best, val;
            cvr__cluster_depth(P, S, rep, r, &best, &val); /* F6 */
            th[n] = (float)best;
            va[n] = (float)val;
            kd[n] = CVR__VK_COALESCED;
        } else if (on[n]) {
            /* F7: a lone hull corner: zero thickness, its own scalar. */
            th[n] = 0.0f;
            va[n] = (float)S[n];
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
            double bt = -1.0, bs = 0.0;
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
                    }
                }
            }
            if (bt >= 0.0) {
                th[n] = (float)bt;
                va[n] = (float)(0.5 * (S[n] + bs));
                kd[n] = CVR__VK_INTERIOR;
            } else {
                th[n] = 0.0f;
                va[n] = (float)S[n];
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
        if (m->ct.flags[c] & CVR__CF_LEFT) ar = -ar;
        if (ar > 0.0) mask |= (uint8_t)(1u << f);
    }
    m->facing[c] = mask;
}

static cvr_status fd_prepare(void *mv, cvr_ctx *ctx, const cvr_camera *cam, const uint32_t *cells,
                             size_t count, int *built)
{
    faces_depth *m = mv;
    const cvr_grid *g = m->g;
    (void)ctx;
    cvr__project_points(cam, g->xyz, g->npts, m->vp.wd, m->vp.wf, m->vp.front);
    memset(m->facing, 0, g->ncells);
    for (size_t q = 0; q < count; q++) {
        uint32_t c = cells[q];
        /* F10: perspective cells too near or behind the eye are skipped (cvr__cell_in_front). */
        if (cam->perspective && !cvr__cell_in_front(&m->ct, m->vp.front, c)) continue;
        prepare_cell(m, cam, c);
    }
    *built = 1;
    return CVR_OK;
}

static double clamp01(double x) { return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x); }

static cvr_status fd_draw(void *mv, cvr_ctx *ctx, cvr__draw_args *a)
{
    faces_depth *m = mv;
    cvr_status s = cvr_raster_blend(a->raster, CVR_BF_SA, CVR_BF_MSA);
    if (s != CVR_OK) return s;
    const size_t *off = m->ct.corner_off;
    const double inv_u = 1.0 / a->unit_distance;
    uint64_t drawn = 0, prims = 0;
    for (size_t q = 0; q < a->count; q++) {
        uint32_t c = a->cells[q];
        uint8_t mask = m->facing[c];
        if (!(mask & FD_PREPARED) || (a->select && !a->select[c])) continue;
        drawn++;
        cvr_vertex v[8];
        const float *th = m->thick + 8 * c, *va = m->value + 8 * c;
        size_t base = m->ct.base[c];
        if (a->blend != CVR_BLEND_LINEAR) {
            /* F13: multipass / exact draw only the front-facing faces, in face-number order: they
             * tile the cell's projection once (a convex cell), and their corners carry the
             * thickness to the back (0 on the silhouette). Drawing all 6 as linear does would put
             * two layers, each with the whole thickness, on every pixel: the medium twice. */
            double dv[8], dt[8];
            uint8_t pn[6], idx[24];
            int np = 0;
            for (int n = 0; n < 8; n++) {
                const float *w = m->vp.wf + 3 * (base + off[n]);
                v[n].x = w[0];
                v[n].y = w[1];
                v[n].z = w[2];
                v[n].r = v[n].g = v[n].b = v[n].a = 0.0f;
                dv[n] = (double)va[n];
                dt[n] = (double)th[n];
            }
            for (int f = 0; f < 6; f++) {
                if (!((mask >> f) & 1u)) continue;
                for (int i = 0; i < 4; i++) idx[4 * np + i] = (uint8_t)cvr__face_corner[f][i];
                pn[np++] = 4;
            }
            s = cvr__blend_cell(ctx, a, 8, v, dv, dt, np, pn, idx, &prims);
            if (s != CVR_OK) return s;
            continue;
        }
        for (int n = 0; n < 8; n++) {
            const float *w = m->vp.wf + 3 * (base + off[n]);
            double rgba[4];
            cvr_tf_eval(a->tf, (double)va[n], rgba);
            /* F11: colour = TF rgb(avg) · intensity; alpha = (1 − exp(−τ(avg)·d/u)) · opacity,
             * clamped to [0, 1]. */
            double al = clamp01((1.0 - exp(-rgba[3] * (double)th[n] * inv_u)) * a->opacity);
            v[n].x = w[0];
            v[n].y = w[1];
            v[n].z = w[2];
            v[n].r = (float)(rgba[0] * a->intensity);
            v[n].g = (float)(rgba[1] * a->intensity);
            v[n].b = (float)(rgba[2] * a->intensity);
            v[n].a = (float)al;
        }
        /* F12: back-facing faces first, then front-facing, each in face-number order. */
        for (int pass = 0; pass < 2; pass++)
            for (int f = 0; f < 6; f++) {
                if (((mask >> f) & 1u) != (unsigned)pass) continue;
                const int *fc = cvr__face_corner[f];
                cvr_vertex qv[4] = {v[fc[0]], v[fc[1]], v[fc[2]], v[fc[3]]};
                s = cvr_raster_quad(a->raster, qv);
                if (s != CVR_OK) return s;
                prims++;
            }
    }
    a->cells_drawn = drawn;
    a->primitives = prims;
    return CVR_OK;
}

static cvr_status fd_query(const void *mv, cvr_ctx *ctx, size_t cell, int corner, double *thickness,
                           double *value, int *kind)
{
    const faces_depth *m = mv;
    (void)ctx;
    int prepared = (m->facing[cell] & FD_PREPARED) != 0;
    if (thickness) *thickness = prepared ? m->thick[8 * cell + (size_t)corner] : 0.0;
    if (value) *value = prepared ? m->value[8 * cell + (size_t)corner] : 0.0;
    if (kind) *kind = prepared ? m->kind[8 * cell + (size_t)corner] : CVR__VK_SKIPPED;
    return CVR_OK;
}

const cvr__method_vtable cvr__method_faces_depth = {
    CVR_METHOD_FACES_DEPTH, "faces-depth", fd_create, fd_destroy, fd_prepare, fd_draw, fd_query, NULL, NULL, NULL,
};
