/* method_tetra.c — projected tetrahedra (Shirley & Tuchman 1990), the method the paper compares
 * its own against (sections 2.4 and 4, Williams; VTK's projected-tetrahedra mapper): per view,
 * each cell split into 5 tetrahedra alternating with (i+j+k) parity, each projected in screen
 * space as 3 or 4 triangles around its thick vertex; drawn in visibility order of tetrahedra,
 * SA/MSA, like incoherent projection's polygons (multipass / exact per tetrahedron, T8). Omits any
 * global sort of tetrahedra (the order is the cells' order refined within each cell, rule T4). */
#include "method_internal.h"
#include "core/ctx_internal.h"
#include "cvr/tet_projection.h"
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#define TT_PREPARED 1u
#define TT_MAX_PARTS 16
#define TT_MIN_SLICE 1024 /* I4 of method_incoherent.c: contiguous slices, fixed per-cell slots */
#define TT_THICK 8        /* triangle vertex code of the thick vertex (0..7: cell corners) */

/* Per-view record of one cell (fixed size, indexed by cell). */
typedef struct tt_cell {
    float tv[5][5];        /* per tetrahedron in drawing order: thick vertex x, y, z_eye, d, value */
    uint8_t tet[5];        /* drawing order: index into cvr_hex_to_5tets (4 = the centre) */
    uint8_t cls[5];
    uint8_t ntri[5];
    uint8_t tri[5][4][3];  /* cell corner 0..7, or TT_THICK */
    uint8_t flags;
} tt_cell;

typedef struct tetra {
    const cvr_grid *g;
    cvr__cell_table ct;
    int threads;
    cvr__view_points vp; /* per point: wd x_win, y_win, z' (I1); wf x_win, y_win, z_eye (raster) */
    tt_cell *cell;   /* per cell */
    cvr__screen sc;
    const cvr_camera *cam;
} tetra;

static void tt_destroy(void *mv)
{
    tetra *m = mv;
    if (!m) return;
    cvr__cell_table_free(&m->ct);
    cvr__view_points_free(&m->vp);
    free(m->cell);
    free(m);
}

static cvr_status tt_create(cvr_ctx *ctx, const cvr_grid *g, void **out)
{
    tetra *m = calloc(1, sizeof *m);
    if (!m) return cvr__error(ctx, CVR_ERR_NOMEM, "tetra: out of memory");
    m->g = g;
    cvr_status s = cvr__cell_table_build(ctx, g, &m->ct);
    if (s != CVR_OK) { tt_destroy(m); return s; }
    size_t nc = g->ncells ? g->ncells : 1, np = g->npts ? g->npts : 1;
    const int pts_ok = cvr__view_points_alloc(&m->vp, np, 1);
    m->cell = calloc(nc, sizeof *m->cell);
    if (!pts_ok || !m->cell) {
        tt_destroy(m);
        return cvr__error(ctx, CVR_ERR_NOMEM, "tetra: out of memory for %zu cells", g->ncells);
    }
    *out = m;
    return CVR_OK;
}

static void tt_set_threads(void *mv, int threads) { ((tetra *)mv)->threads = threads; }

/* Per-view record of cell c (all 8 corners in front of the eye). */
static void prepare_cell(tetra *m, size_t c)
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
    size_t ci = (size_t)(g->ni - 1), cj = (size_t)(g->nj - 1);
    size_t i = c % ci, j = (c / ci) % cj, k = c / (ci * cj);
    int T[5][4];
    /* T2 (tet_projection.c): parity (i+j+k)&1 alternates the split, so neighbours conform. */
    cvr_hex_to_5tets((int)((i + j + k) & 1u), T);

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

typedef struct tt_job {
    tetra *m;
    const uint32_t *cells;
    size_t q0, q1;
} tt_job;

static void *tt_worker(void *p)
{
    tt_job *j = p;
    tetra *m = j->m;
    for (size_t q = j->q0; q < j->q1; q++) {
        uint32_t c = j->cells[q];
        /* F10 (as faces-depth): perspective cells too near or behind the eye are skipped. */
        m->cell[c].flags = 0;
        if (cvr__cell_in_front(&m->ct, m->vp.front, c)) prepare_cell(m, c);
    }
    return NULL;
}

static cvr_status tt_prepare(void *mv, cvr_ctx *ctx, const cvr_camera *cam, const uint32_t *cells, size_t count,
                             int *built)
{
    tetra *m = mv;
    const cvr_grid *g = m->g;
    (void)ctx;
    m->cam = cam;
    cvr__screen_init(cam, &m->sc);
    cvr__project_points(cam, g->xyz, g->npts, m->vp.wd, m->vp.wf, m->vp.front);
    for (size_t p = 0; p < g->npts; p++) m->vp.wd[3 * p + 2] = cvr__screen_depth(&m->sc, m->vp.wd[3 * p + 2]);
    for (size_t c = 0; c < g->ncells; c++) m->cell[c].flags = 0;
    int nt = cvr__resolve_threads(m->threads);
    size_t maxp = count / TT_MIN_SLICE;
    if (maxp < 1) maxp = 1;
    int np = nt < TT_MAX_PARTS ? nt : TT_MAX_PARTS;
    if ((size_t)np > maxp) np = (int)maxp;
    tt_job job[TT_MAX_PARTS];
    pthread_t th[TT_MAX_PARTS];
    int started[TT_MAX_PARTS] = {0};
    for (int p = 0; p < np; p++) {
        job[p].m = m;
        job[p].cells = cells;
        job[p].q0 = count * (size_t)p / (size_t)np;
        job[p].q1 = count * (size_t)(p + 1) / (size_t)np;
    }
    for (int p = 1; p < np; p++) started[p] = pthread_create(&th[p], NULL, tt_worker, &job[p]) == 0;
    tt_worker(&job[0]);
    for (int p = 1; p < np; p++) {
        if (started[p]) pthread_join(th[p], NULL);
        else tt_worker(&job[p]);
    }
    m->cam = NULL;
    *built = 1;
    return CVR_OK;
}

static double clamp01(double x) { return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x); }

/* I6 of method_incoherent.c: colour TF rgb · intensity, alpha (1 − exp(−τ·d/u)) · opacity. */
static void shade(const cvr__draw_args *a, double inv_u, float x, float y, float z, double d, double s, cvr_vertex *v)
{
    double rgba[4];
    cvr_tf_eval(a->tf, s, rgba);
    v->x = x;
    v->y = y;
    v->z = z;
    v->r = (float)(rgba[0] * a->intensity);
    v->g = (float)(rgba[1] * a->intensity);
    v->b = (float)(rgba[2] * a->intensity);
    v->a = (float)clamp01((1.0 - exp(-rgba[3] * d * inv_u)) * a->opacity);
}

static cvr_status tt_draw(void *mv, cvr_ctx *ctx, cvr__draw_args *a)
{
    tetra *m = mv;
    cvr_status s = cvr_raster_blend(a->raster, CVR_BF_SA, CVR_BF_MSA);
    if (s != CVR_OK) return s;
    const size_t *off = m->ct.corner_off;
    const double inv_u = 1.0 / a->unit_distance;
    uint64_t drawn = 0, prims = 0;
    for (size_t q = 0; q < a->count; q++) {
        uint32_t c = a->cells[q];
        const tt_cell *rc = &m->cell[c];
        if (!(rc->flags & TT_PREPARED) || (a->select && !a->select[c])) continue;
        drawn++;
        cvr_vertex v[9];
        size_t base = m->ct.base[c];
        for (int n = 0; n < 8; n++) {
            size_t p = base + off[n];
            const float *w = m->vp.wf + 3 * p;
            shade(a, inv_u, w[0], w[1], w[2], 0.0, m->g->scalar[p], &v[n]);
        }
        if (a->blend != CVR_BLEND_LINEAR) {
            /* T8: multipass / exact: each tetrahedron is the unit of the fit (it is the cell of the
             * tetrahedral mesh; its 3 or 4 triangles tile its projection once): corners thickness 0
             * with their scalar, the thick vertex its chord and value; method_blend.c. */
            double dv[9], dt[9];
            for (int n = 0; n < 8; n++) {
                dv[n] = m->g->scalar[base + off[n]];
                dt[n] = 0.0;
            }
            for (int o = 0; o < 5; o++) {
                if (!rc->ntri[o]) continue;
                const float *t = rc->tv[o];
                shade(a, inv_u, t[0], t[1], t[2], (double)t[3], (double)t[4], &v[TT_THICK]);
                dv[TT_THICK] = (double)t[4];
                dt[TT_THICK] = (double)t[3];
                uint8_t pn[4] = {3, 3, 3, 3};
                s = cvr__blend_cell(ctx, a, 9, v, dv, dt, rc->ntri[o], pn, &rc->tri[o][0][0], &prims);
                if (s != CVR_OK) return s;
            }
            continue;
        }
        for (int o = 0; o < 5; o++) {
            if (!rc->ntri[o]) continue;
            const float *t = rc->tv[o];
            shade(a, inv_u, t[0], t[1], t[2], (double)t[3], (double)t[4], &v[TT_THICK]);
            for (int k = 0; k < rc->ntri[o]; k++) {
                const uint8_t *tr = rc->tri[o][k];
                s = cvr_raster_triangle(a->raster, &v[tr[0]], &v[tr[1]], &v[tr[2]]);
                if (s != CVR_OK) return s;
                prims++;
            }
        }
    }
    a->cells_drawn = drawn;
    a->primitives = prims;
    return CVR_OK;
}

/* query_vertex: the cell's thickness on the viewing ray through corner n's window position,
 * summed over the 5 tetrahedra (each's thickness there, interpolated on the triangle that holds
 * it), and the thickness-weighted mean of their thick vertices' values (the corners' own values
 * are left out: a test window, not used for drawing); kind INTERIOR (> 0) or HULL. */
static cvr_status tt_query(const void *mv, cvr_ctx *ctx, size_t cell, int corner, double *thickness, double *value,
                           int *kind)
{
    const tetra *m = mv;
    (void)ctx;
    const tt_cell *rc = &m->cell[cell];
    double th = 0.0, wv = 0.0;
    int kd = CVR__VK_SKIPPED;
    if (rc->flags & TT_PREPARED) {
        size_t base = m->ct.base[cell];
        const double *P = m->vp.wd + 3 * (base + m->ct.corner_off[corner]);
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
                        const double *w = m->vp.wd + 3 * (base + m->ct.corner_off[id]);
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
        kd = th > 0.0 ? CVR__VK_INTERIOR : CVR__VK_HULL;
    }
    if (thickness) *thickness = th;
    if (value) *value = th > 0.0 ? wv / th : (rc->flags & TT_PREPARED ? m->g->scalar[m->ct.base[cell] + m->ct.corner_off[corner]] : 0.0);
    if (kind) *kind = kd;
    return CVR_OK;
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

const cvr__method_vtable cvr__method_tetra = {
    CVR_METHOD_TETRA, "tetra", tt_create, tt_destroy, tt_prepare, tt_draw, tt_query, tt_set_threads, tt_window, NULL,
};
