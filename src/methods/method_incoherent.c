/* method_incoherent.c — incoherent projection (paper section 2.4): per view, every cell's
 * projection as the arrangement of convex polygons of cvr/arrangement.h (the paper's sweep line),
 * each polygon vertex with the cell's thickness along its viewing ray and the scalar averaged
 * between entry and exit; drawn back to front as Gouraud fans, SA/MSA. Also the screen-space
 * helpers the tetra method shares. Omits multi-pass blending (3.2); perspective is approximate
 * between polygon vertices (rule I3). */
#include "method_internal.h"
#include "core/ctx_internal.h"
#include "cvr/arrangement.h"
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* ---- the method ---- */

#define INC_PREPARED 1u
#define INC_DEGENERATE 2u
#define INC_HULL_FAN 4u
#define INC_MAX_PARTS 16
/* I4: structures are built by up to INC_MAX_PARTS threads, each taking a contiguous slice of
 * the visibility order of at least INC_MIN_SLICE cells into its own arena; a cell's record
 * names its slice's arena. Every cell's vertices and polygons are computed alike whatever the
 * slicing, and drawing walks the order, so images are the same bytes for any thread count. */
#define INC_MIN_SLICE 1024

/* Per-view record of one ordered cell. */
typedef struct inc_rec {
    uint32_t v0, p0, i0; /* first vertex, polygon, polygon index in its arena */
    uint16_t np;         /* polygons */
    uint8_t nv;          /* vertices */
    uint8_t flag;        /* INC_* */
    uint8_t part;        /* the arena (slice) holding its data */
    uint8_t cv[8];       /* the arrangement vertex of each corner (query_vertex) */
} inc_rec;
#define INC_NONE UINT32_MAX

typedef struct inc_vert {
    float x, y, z; /* window position; z = eye depth of the front surface */
    float d;       /* thickness along the viewing ray, world units */
    float s;       /* (s_front + s_back) / 2 */
} inc_vert;

/* A growing arena of one slice: vertices, polygon sizes, polygon vertex indices (local to the
 * cell's vertices). Kept across views (I8). */
typedef struct inc_arena {
    inc_vert *v;
    uint8_t *pn, *pi;
    size_t nv, np, ni, cap_v, cap_p, cap_i;
    cvr_hex_arrangement *arr; /* this slice's sweep workspace (33.5 KB) */
    uint64_t ndeg, nfan;
    size_t nlist;
    uint32_t list[CVR_DEGENERATE_LIST];
} inc_arena;

typedef struct incoherent {
    const cvr_grid *g;
    cvr__cell_table ct;
    int threads;
    cvr__view_points vp; /* per point: x_win, y_win, z' (I1), front flags; no float copy */
    inc_rec *rec;     /* per position in the visibility order (slices write disjoint runs) */
    uint32_t *pos;    /* per cell: its position in the order, INC_NONE when not ordered */
    inc_arena ar[INC_MAX_PARTS];
    size_t count;     /* cells in the last successful view's order (0: none) */
    cvr__screen sc;
    cvr_degenerate_report rep;
} incoherent;

static void inc_destroy(void *mv)
{
    incoherent *m = mv;
    if (!m) return;
    cvr__cell_table_free(&m->ct);
    cvr__view_points_free(&m->vp);
    free(m->rec);
    free(m->pos);
    for (int p = 0; p < INC_MAX_PARTS; p++) {
        free(m->ar[p].v);
        free(m->ar[p].pn);
        free(m->ar[p].pi);
        free(m->ar[p].arr);
    }
    free(m);
}

static cvr_status inc_create(cvr_ctx *ctx, const cvr_grid *g, void **out)
{
    incoherent *m = calloc(1, sizeof *m);
    if (!m) return cvr__error(ctx, CVR_ERR_NOMEM, "incoherent: out of memory");
    m->g = g;
    cvr_status s = cvr__cell_table_build(ctx, g, &m->ct);
    if (s != CVR_OK) { inc_destroy(m); return s; }
    size_t nc = g->ncells ? g->ncells : 1, np = g->npts ? g->npts : 1;
    const int pts_ok = cvr__view_points_alloc(&m->vp, np, 0);
    m->rec = malloc(nc * sizeof *m->rec);
    m->pos = malloc(nc * sizeof *m->pos);
    if (!pts_ok || !m->rec || !m->pos) {
        inc_destroy(m);
        return cvr__error(ctx, CVR_ERR_NOMEM, "incoherent: out of memory for %zu cells", g->ncells);
    }
    *out = m;
    return CVR_OK;
}

static void inc_set_threads(void *mv, int threads) { ((incoherent *)mv)->threads = threads; }

/* Grow an array to hold at least `need` elements (doubling); 0 on failure. */
static int grow(void **p, size_t *cap, size_t need, size_t elem)
{
    if (need <= *cap) return 1;
    size_t nc = *cap ? *cap : 1024;
    while (nc < need) {
        if (nc > ((size_t)-1) / 2 / elem) return 0;
        nc *= 2;
    }
    void *q = realloc(*p, nc * elem);
    if (!q) return 0;
    *p = q;
    *cap = nc;
    return 1;
}

static int arena_reserve(inc_arena *a, size_t nv, size_t np, size_t ni)
{
    return grow((void **)&a->v, &a->cap_v, a->nv + nv, sizeof *a->v) &&
           grow((void **)&a->pn, &a->cap_p, a->np + np, 1) && grow((void **)&a->pi, &a->cap_i, a->ni + ni, 1);
}

typedef struct inc_job {
    incoherent *m;
    int part;
    const uint32_t *cells;
    size_t q0, q1;
    cvr_status st;
} inc_job;

/* Structures of the cells cells[q0..q1) into arena a (offsets relative to a). I10: the loop
 * works on local copies of the arena and of the method's fields, writing the arena back at the
 * end, so two threads never write the cache lines the other reads per cell. */
static cvr_status build_slice(incoherent *m, int part, const uint32_t *cells, size_t q0, size_t q1)
{
    const double *scal = m->g->scalar, *wd = m->vp.wd;
    const uint8_t *front = m->vp.front;
    const uint32_t *cbase = m->ct.base;
    size_t off[8];
    for (int n = 0; n < 8; n++) off[n] = m->ct.corner_off[n];
    const cvr__screen sc = m->sc;
    inc_rec *rec = m->rec;
    inc_arena *a = &m->ar[part];
    inc_arena w = *a;
    cvr_hex_arrangement *A = w.arr;
    cvr_status ret = CVR_OK;
    for (size_t q = q0; q < q1; q++) {
        uint32_t c = cells[q];
        size_t base = cbase[c];
        inc_rec *R = &rec[q];
        memset(R, 0, sizeof *R);
        R->v0 = (uint32_t)w.nv;
        R->p0 = (uint32_t)w.np;
        R->i0 = (uint32_t)w.ni;
        double xyz[24], s8[8];
        int ok = 1;
        for (int n = 0; n < 8; n++) {
            size_t p = base + off[n];
            ok &= front[p];
            for (int k = 0; k < 3; k++) xyz[3 * n + k] = wd[3 * p + (size_t)k];
            s8[n] = scal[p];
        }
        /* F10 (as faces-depth): perspective cells with a corner nearer than the near distance
         * are skipped: not prepared, never drawn. */
        if (!ok) continue;
        uint8_t fl = INC_PREPARED;
        cvr_status st = cvr_hex_arrangement_build(xyz, s8, 0u, A, NULL);
        if (st == CVR_ERR_DEGENERATE) {
            /* I5: a cell the sweep rejects (the paper's assumptions violated, or an inconsistent
             * sweep) is counted, listed (the first CVR_DEGENERATE_LIST in visibility order) and
             * drawn by cvr_hex_arrangement_fallback: the sweep without the assumption checks
             * (exact), else the hull fanned around its centroid (approximate thickness). */
            fl |= INC_DEGENERATE;
            w.ndeg++;
            if (w.nlist < CVR_DEGENERATE_LIST) w.list[w.nlist++] = c;
            st = cvr_hex_arrangement_fallback(xyz, s8, 0u, A);
            if (st == CVR_OK && A->used_fallback) {
                fl |= INC_HULL_FAN;
                w.nfan++;
            }
        }
        if (st != CVR_OK) continue; /* non-finite window coordinates: not drawn */
        int nv = A->n_verts, np = A->n_polys, ni = A->poly_start[np];
        if (w.nv + (size_t)nv > w.cap_v || w.np + (size_t)np > w.cap_p || w.ni + (size_t)ni > w.cap_i) {
            if (!arena_reserve(&w, (size_t)nv, (size_t)np, (size_t)ni)) { ret = CVR_ERR_NOMEM; break; }
        }
        if (w.nv + (size_t)nv > UINT32_MAX || w.ni + (size_t)ni > UINT32_MAX) { ret = CVR_ERR_DIMS; break; }
        inc_vert *ov = w.v + w.nv;
        for (int v = 0; v < nv; v++) {
            const cvr_proj_vertex *pv = &A->vert[v];
            ov[v].x = (float)pv->x;
            ov[v].y = (float)pv->y;
            ov[v].z = (float)cvr__screen_zeye(&sc, pv->z_front);
            ov[v].d = (float)cvr__screen_chord(&sc, pv->x, pv->y, pv->z_front, pv->z_back);
            ov[v].s = (float)(0.5 * (pv->s_front + pv->s_back));
        }
        uint8_t *opn = w.pn + w.np, *opi = w.pi + w.ni;
        for (int p = 0; p < np; p++) opn[p] = (uint8_t)(A->poly_start[p + 1] - A->poly_start[p]);
        for (int i = 0; i < ni; i++) opi[i] = (uint8_t)A->poly_idx[i];
        w.nv += (size_t)nv;
        w.np += (size_t)np;
        w.ni += (size_t)ni;
        R->nv = (uint8_t)nv;
        R->np = (uint16_t)np;
        for (int n = 0; n < 8; n++) R->cv[n] = (uint8_t)A->corner_vertex[n];
        R->flag = fl;
        R->part = (uint8_t)part;
    }
    *a = w;
    return ret;
}

static void *inc_worker(void *p)
{
    inc_job *j = p;
    j->st = build_slice(j->m, j->part, j->cells, j->q0, j->q1);
    return NULL;
}

static cvr_status inc_prepare(void *mv, cvr_ctx *ctx, const cvr_camera *cam, const uint32_t *cells, size_t count,
                              int *built)
{
    incoherent *m = mv;
    const cvr_grid *g = m->g;
    cvr__screen_init(cam, &m->sc);
    cvr__project_points(cam, g->xyz, g->npts, m->vp.wd, NULL, m->vp.front);
    for (size_t p = 0; p < g->npts; p++) m->vp.wd[3 * p + 2] = cvr__screen_depth(&m->sc, m->vp.wd[3 * p + 2]);
    m->count = 0; /* no view until the build succeeds */
    memset(&m->rep, 0, sizeof m->rep);

    int nt = cvr__resolve_threads(m->threads);
    size_t maxp = count / INC_MIN_SLICE;
    if (maxp < 1) maxp = 1;
    int np = nt < INC_MAX_PARTS ? nt : INC_MAX_PARTS;
    if ((size_t)np > maxp) np = (int)maxp;
    inc_job job[INC_MAX_PARTS];
    for (int p = 0; p < np; p++) {
        inc_arena *a = &m->ar[p];
        a->nv = a->np = a->ni = 0;
        a->ndeg = a->nfan = 0;
        a->nlist = 0;
        if (!a->arr && !(a->arr = malloc(sizeof *a->arr)))
            return cvr__error(ctx, CVR_ERR_NOMEM, "incoherent: out of memory for the sweep workspace");
        job[p].m = m;
        job[p].part = p;
        job[p].cells = cells;
        job[p].q0 = count * (size_t)p / (size_t)np;
        job[p].q1 = count * (size_t)(p + 1) / (size_t)np;
        job[p].st = CVR_OK;
        /* I8: a fresh arena is sized for typical cells (the blunt fin averages 10 vertices,
         * 7 polygons and 26 polygon indices per cell); later views reuse what it grew to. */
        size_t want = job[p].q1 - job[p].q0;
        if (!a->cap_v && want && !arena_reserve(a, want * 12, want * 8, want * 30))
            return cvr__error(ctx, CVR_ERR_NOMEM, "incoherent: out of memory for the polygon arena");
    }
    pthread_t th[INC_MAX_PARTS];
    int started[INC_MAX_PARTS] = {0};
    for (int p = 1; p < np; p++) started[p] = pthread_create(&th[p], NULL, inc_worker, &job[p]) == 0;
    inc_worker(&job[0]);
    for (int p = 1; p < np; p++) {
        if (started[p]) pthread_join(th[p], NULL);
        else inc_worker(&job[p]); /* no thread: the same slice inline, same result */
    }
    for (int p = 0; p < np; p++)
        if (job[p].st != CVR_OK) {
            if (job[p].st == CVR_ERR_NOMEM) return cvr__error(ctx, CVR_ERR_NOMEM, "incoherent: out of memory for the polygon arena");
            return cvr__error(ctx, job[p].st, "incoherent: polygon arena exceeds 2^32 entries");
        }
    /* the degenerate report, merged in slice order (the same for any thread count) */
    for (int p = 0; p < np; p++) {
        const inc_arena *a = &m->ar[p];
        m->rep.degenerate += a->ndeg;
        m->rep.hull_fan += a->nfan;
        for (size_t i = 0; i < a->nlist && m->rep.listed < CVR_DEGENERATE_LIST; i++) m->rep.cell[m->rep.listed++] = a->list[i];
    }
    for (size_t i = 1; i < m->rep.listed; i++) { /* ascending (insertion sort, <= 32) */
        uint32_t v = m->rep.cell[i];
        size_t j = i;
        while (j > 0 && m->rep.cell[j - 1] > v) { m->rep.cell[j] = m->rep.cell[j - 1]; j--; }
        m->rep.cell[j] = v;
    }
    for (int p = 0; p < np; p++) {
        m->rep.polygons += m->ar[p].np;
        m->rep.vertices += m->ar[p].nv;
    }
    /* I9: records are kept by order position (each slice writes one contiguous run: no false
     * sharing between threads); pos[] maps a cell to its record. */
    for (size_t c = 0; c < g->ncells; c++) m->pos[c] = INC_NONE;
    for (size_t q = 0; q < count; q++) m->pos[cells[q]] = (uint32_t)q;
    m->count = count;
    *built = 1;
    return CVR_OK;
}

static double clamp01(double x) { return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x); }

static cvr_status inc_draw(void *mv, cvr_ctx *ctx, cvr__draw_args *a)
{
    incoherent *m = mv;
    cvr_status s = cvr_raster_blend(a->raster, CVR_BF_SA, CVR_BF_MSA);
    if (s != CVR_OK) return s;
    const double inv_u = 1.0 / a->unit_distance;
    uint64_t drawn = 0, prims = 0;
    cvr_vertex cv[CVR_ARR_MAX_VERTS];
    for (size_t q = 0; q < a->count; q++) {
        uint32_t c = a->cells[q];
        uint32_t at = c < m->g->ncells ? m->pos[c] : INC_NONE;
        if (at == INC_NONE) continue;
        const inc_rec *R = &m->rec[at];
        if (!(R->flag & INC_PREPARED) || (a->select && !a->select[c])) continue;
        int np = R->np, nv = R->nv;
        const inc_arena *A = &m->ar[R->part];
        if (np == 0) continue;
        drawn++;
        const inc_vert *V = A->v + R->v0;
        if (a->blend != CVR_BLEND_LINEAR) {
            /* I10: multipass / exact: the same polygons (they tile the projection once, I7) through
             * method_blend.c, with each vertex's chord and mean value. */
            double dv[CVR_ARR_MAX_VERTS], dt[CVR_ARR_MAX_VERTS];
            for (int v = 0; v < nv; v++) {
                cv[v].x = V[v].x;
                cv[v].y = V[v].y;
                cv[v].z = V[v].z;
                cv[v].r = cv[v].g = cv[v].b = cv[v].a = 0.0f;
                dv[v] = (double)V[v].s;
                dt[v] = (double)V[v].d;
            }
            s = cvr__blend_cell(ctx, a, nv, cv, dv, dt, np, A->pn + R->p0, A->pi + R->i0, &prims);
            if (s != CVR_OK) return s;
            continue;
        }
        for (int v = 0; v < nv; v++) {
            double rgba[4];
            cvr_tf_eval(a->tf, (double)V[v].s, rgba);
            /* I6 (F11 of faces-depth): colour = TF rgb(avg) · intensity; alpha =
             * (1 − exp(−τ(avg)·d/u)) · opacity, clamped to [0, 1]. */
            cv[v].x = V[v].x;
            cv[v].y = V[v].y;
            cv[v].z = V[v].z;
            cv[v].r = (float)(rgba[0] * a->intensity);
            cv[v].g = (float)(rgba[1] * a->intensity);
            cv[v].b = (float)(rgba[2] * a->intensity);
            cv[v].a = (float)clamp01((1.0 - exp(-rgba[3] * (double)V[v].d * inv_u)) * a->opacity);
        }
        const uint8_t *pn = A->pn + R->p0, *pi = A->pi + R->i0;
        /* I7: the polygons of a cell tile its projection without overlap, so their order within
         * the cell does not matter; they go in the sweep's order, each as a fan from its first
         * vertex: the cell as one indexed mesh (the raster's polygons, each vertex snapped once). */
        s = cvr_raster_mesh(a->raster, nv, cv, np, pn, pi);
        if (s != CVR_OK) return s;
        for (int p = 0; p < np; p++) prims += pn[p] >= 3;
    }
    a->cells_drawn = drawn;
    a->primitives = prims;
    return CVR_OK;
}

/* query_vertex: corner n's arrangement vertex: its thickness and mean value; kind COALESCED
 * when another corner shares the vertex, else HULL (thickness 0) or INTERIOR. */
static cvr_status inc_query(const void *mv, cvr_ctx *ctx, size_t cell, int corner, double *thickness, double *value,
                            int *kind)
{
    const incoherent *m = mv;
    (void)ctx;
    double th = 0.0, va = 0.0;
    int kd = CVR__VK_SKIPPED;
    const inc_rec *R = m->count && m->pos[cell] != INC_NONE ? &m->rec[m->pos[cell]] : NULL;
    if (R && (R->flag & INC_PREPARED) && R->np) {
        const uint8_t *cv = R->cv;
        const inc_vert *V = m->ar[R->part].v + R->v0 + cv[corner];
        int shared = 0;
        for (int n = 0; n < 8; n++) shared += n != corner && cv[n] == cv[corner];
        th = V->d;
        va = V->s;
        kd = shared ? CVR__VK_COALESCED : th > 0.0 ? CVR__VK_INTERIOR : CVR__VK_HULL;
    }
    if (thickness) *thickness = th;
    if (value) *value = va;
    if (kind) *kind = kd;
    return CVR_OK;
}

/* ---- windows for tests and reports ---- */

/* degenerate: cvr_renderer_degenerate (renderer.c checks the arguments and the view). */
static void inc_degenerate(const void *mv, cvr_degenerate_report *out) { *out = ((const incoherent *)mv)->rep; }

/* cell_window: the test window cvr__renderer_incoherent_cell (renderer.c checks the arguments). */
static cvr_status inc_window(const void *mv, size_t cell, void *outv)
{
    const incoherent *m = mv;
    cvr__incoherent_cell *out = outv;
    const inc_rec *R = m->count && m->pos[cell] != INC_NONE ? &m->rec[m->pos[cell]] : NULL;
    uint8_t fl = R ? R->flag : 0;
    if (!(fl & INC_PREPARED)) return CVR_OK;
    out->prepared = 1;
    out->degenerate = (fl & INC_DEGENERATE) != 0;
    out->hull_fan = (fl & INC_HULL_FAN) != 0;
    out->nverts = R->nv;
    out->npolys = R->np;
    const inc_arena *A = &m->ar[R->part];
    const inc_vert *V = A->v + R->v0;
    for (int v = 0; v < out->nverts; v++) {
        out->x[v] = V[v].x;
        out->y[v] = V[v].y;
        out->thickness[v] = V[v].d;
        out->value[v] = V[v].s;
    }
    const uint8_t *pn = A->pn + R->p0, *pi = A->pi + R->i0;
    int k = 0;
    for (int p = 0; p < out->npolys; p++) {
        out->poly_start[p] = k;
        for (int i = 0; i < pn[p]; i++) out->poly_idx[k++] = pi[i];
        pi += pn[p];
    }
    out->poly_start[out->npolys] = k;
    return CVR_OK;
}

const cvr__method_vtable cvr__method_incoherent = {
    CVR_METHOD_INCOHERENT, "incoherent", inc_create, inc_destroy, inc_prepare, inc_draw, inc_query, inc_set_threads, inc_window, inc_degenerate,
};
