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
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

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

/* Per-view record of one ordered cell, 16 bytes (I12: the corner -> vertex map that only the
 * test window query_vertex reads is not kept; inc_query rebuilds the cell's arrangement, the
 * same inputs giving the same map). */
typedef struct inc_rec {
    uint32_t v0, p0, i0; /* first vertex, polygon, polygon index in its arena */
    uint16_t np;         /* polygons */
    uint8_t nv;          /* vertices */
    uint8_t flag;        /* INC_* in bits 0-3, the arena (slice) holding its data in bits 4-7 */
} inc_rec;
#define INC_PART(R) ((R)->flag >> 4)
_Static_assert(INC_MAX_PARTS <= 16, "inc_rec keeps the slice in 4 bits");
#define INC_NONE UINT32_MAX

typedef struct inc_vert {
    float x, y, z; /* window position; z = eye depth of the front surface */
    float d;       /* thickness along the viewing ray, world units */
    float s;       /* (s_front + s_back) / 2 */
    float sf, sb;  /* s_front, s_back: the segment's ends (MS8, the integral vertex rule) */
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
    uint64_t asked; /* CVR_ERR_LIMIT: the total bytes this slice's growth would have made */
    uint32_t list[CVR_DEGENERATE_LIST];
} inc_arena;

typedef struct incoherent {
    cvr__method_base b; /* MS1; vp: per point x_win, y_win, z' (I1), front flags; no float copy */
    const uint32_t *order; /* the visibility order, while prepare_view builds */
    inc_rec *rec;     /* per position in the visibility order (slices write disjoint runs) */
    uint32_t *pos;    /* per cell: its position in the order, INC_NONE when not ordered */
    inc_arena ar[INC_MAX_PARTS];
    size_t count;     /* cells in the last successful view's order (0: none) */
    cvr__screen sc;
    cvr_degenerate_report rep;
    /* I11: max_view_bytes across the instance and every arena. The slices add their growth to
     * `bytes` before they realloc; one that would pass `limit` takes it back and stops with
     * CVR_ERR_LIMIT (inc_prepare writes the message: no worker writes the context). The total
     * only grows, so whether a view fits depends on the slicing alone, never on timing. */
    atomic_uint_least64_t bytes;
    uint64_t limit;
} incoherent;

/* MS1: the per-cell arrays; the slices' arenas grow by themselves and are freed here */
static void inc_layout(void *mv, cvr__layout *l)
{
    incoherent *m = mv;
    m->rec = cvr__layout_cells(l, 1, sizeof *m->rec);
    m->pos = cvr__layout_cells(l, 1, sizeof *m->pos);
}

static void inc_destroy(void *mv)
{
    incoherent *m = mv;
    for (int p = 0; p < INC_MAX_PARTS; p++) {
        free(m->ar[p].v);
        free(m->ar[p].pn);
        free(m->ar[p].pi);
        free(m->ar[p].arr);
    }
}

/* The capacity an array of `cap` elements grows to for `need` (doubling from 1024); 0 when
 * it would overflow. */
static size_t grown(size_t cap, size_t need, size_t elem)
{
    if (need <= cap) return cap;
    size_t nc = cap ? cap : 1024;
    while (nc < need) {
        if (nc > ((size_t)-1) / 2 / elem) return 0;
        nc *= 2;
    }
    return nc;
}

static int grow(void **p, size_t *cap, size_t nc, size_t elem)
{
    if (nc <= *cap) return 1;
    void *q = realloc(*p, nc * elem);
    if (!q) return 0;
    *p = q;
    *cap = nc;
    return 1;
}

/* Bytes of an arena's arrays at their capacities. */
static uint64_t arena_bytes(const inc_arena *a)
{
    return (uint64_t)a->cap_v * sizeof *a->v + (uint64_t)a->cap_p + (uint64_t)a->cap_i;
}

/* Room in arena a for nv more vertices, np polygons, ni indices: CVR_ERR_NOMEM, or
 * CVR_ERR_LIMIT (I11, a->asked set) when the growth would pass m's max_view_bytes. */
static cvr_status arena_reserve(incoherent *m, inc_arena *a, size_t nv, size_t np, size_t ni)
{
    size_t cv = grown(a->cap_v, a->nv + nv, sizeof *a->v), cp = grown(a->cap_p, a->np + np, 1),
           ci = grown(a->cap_i, a->ni + ni, 1);
    if (!cv || !cp || !ci) return CVR_ERR_NOMEM;
    uint64_t add = (uint64_t)(cv - a->cap_v) * sizeof *a->v + (uint64_t)(cp - a->cap_p) + (uint64_t)(ci - a->cap_i);
    if (add) {
        uint64_t before = atomic_fetch_add(&m->bytes, add);
        if (before + add > m->limit) {
            atomic_fetch_sub(&m->bytes, add);
            a->asked = before + add;
            return CVR_ERR_LIMIT;
        }
    }
    if (!grow((void **)&a->v, &a->cap_v, cv, sizeof *a->v) || !grow((void **)&a->pn, &a->cap_p, cp, 1) ||
        !grow((void **)&a->pi, &a->cap_i, ci, 1))
        return CVR_ERR_NOMEM;
    return CVR_OK;
}

/* The input of cell c's arrangement: its corners' window coordinates (I1) and scalars, as
 * build_slice and corner_map both give it; 1 when all 8 corners are in front (F10). */
static inline int cell_corners(const incoherent *m, uint32_t c, double xyz[24], double s8[8])
{
    const size_t base = m->b.ct.base[c];
    const double *wd = m->b.vp.wd, *scal = m->b.g->scalar;
    int ok = 1;
    for (int n = 0; n < 8; n++) {
        const size_t p = base + m->b.ct.corner_off[n];
        ok &= m->b.vp.front[p];
        for (int k = 0; k < 3; k++) xyz[3 * n + k] = wd[3 * p + (size_t)k];
        s8[n] = scal[p];
    }
    return ok;
}

/* Structures of the cells cells[q0..q1) into arena a (offsets relative to a). I10: the loop
 * works on local copies of the arena and of the method's fields, writing the arena back at the
 * end, so two threads never write the cache lines the other reads per cell. */
static cvr_status build_slice(void *mv, int part, size_t q0, size_t q1)
{
    incoherent *m = mv;
    const uint32_t *cells = m->order;
    const cvr__screen sc = m->sc;
    inc_rec *rec = m->rec;
    inc_arena *a = &m->ar[part];
    inc_arena w = *a;
    cvr_hex_arrangement *A = w.arr;
    cvr_status ret = CVR_OK;
    for (size_t q = q0; q < q1; q++) {
        uint32_t c = cells[q];
        inc_rec *R = &rec[q];
        memset(R, 0, sizeof *R);
        R->v0 = (uint32_t)w.nv;
        R->p0 = (uint32_t)w.np;
        R->i0 = (uint32_t)w.ni;
        double xyz[24], s8[8];
        /* F10 (as faces-depth): perspective cells with a corner nearer than the near distance
         * are skipped: not prepared, never drawn. */
        if (!cell_corners(m, c, xyz, s8)) continue;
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
            if ((ret = arena_reserve(m, &w, (size_t)nv, (size_t)np, (size_t)ni)) != CVR_OK) break;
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
            ov[v].sf = (float)pv->s_front;
            ov[v].sb = (float)pv->s_back;
        }
        uint8_t *opn = w.pn + w.np, *opi = w.pi + w.ni;
        for (int p = 0; p < np; p++) opn[p] = (uint8_t)(A->poly_start[p + 1] - A->poly_start[p]);
        for (int i = 0; i < ni; i++) opi[i] = (uint8_t)A->poly_idx[i];
        w.nv += (size_t)nv;
        w.np += (size_t)np;
        w.ni += (size_t)ni;
        R->nv = (uint8_t)nv;
        R->np = (uint16_t)np;
        R->flag = (uint8_t)(fl | (unsigned)part << 4);
    }
    *a = w;
    return ret;
}

static cvr_status inc_prepare(void *mv, cvr_ctx *ctx, const cvr_camera *cam, const uint32_t *cells, size_t count)
{
    incoherent *m = mv;
    const cvr_grid *g = m->b.g;
    cvr__screen_init(cam, &m->sc);
    for (size_t p = 0; p < g->npts; p++) m->b.vp.wd[3 * p + 2] = cvr__screen_depth(&m->sc, m->b.vp.wd[3 * p + 2]);
    m->count = 0; /* no view until the build succeeds */
    memset(&m->rep, 0, sizeof m->rep);

    int np = cvr__slice_count(m->b.threads, count, INC_MIN_SLICE, INC_MAX_PARTS);
    /* I11: the instance and what every arena holds (kept across views) count from the start */
    cvr_limits lim;
    cvr_ctx_get_limits(ctx, &lim);
    m->limit = lim.max_view_bytes;
    uint64_t held = (uint64_t)m->b.bytes;
    for (int p = 0; p < INC_MAX_PARTS; p++) held += arena_bytes(&m->ar[p]) + (m->ar[p].arr ? sizeof *m->ar[p].arr : 0);
    atomic_store(&m->bytes, held);
    for (int p = 0; p < np; p++) {
        inc_arena *a = &m->ar[p];
        a->nv = a->np = a->ni = 0;
        a->ndeg = a->nfan = 0;
        a->nlist = 0;
        a->asked = 0;
        if (!a->arr) {
            cvr_status ls = cvr__limit(ctx, CVR__LIM_VIEW_BYTES, atomic_load(&m->bytes) + sizeof *a->arr, "incoherent");
            if (ls != CVR_OK) return ls;
            if (!(a->arr = malloc(sizeof *a->arr)))
                return cvr__error(ctx, CVR_ERR_NOMEM, "incoherent: out of memory for the sweep workspace");
            atomic_fetch_add(&m->bytes, sizeof *a->arr);
        }
        /* I8: a fresh arena is sized for typical cells (the blunt fin averages 10 vertices,
         * 7 polygons and 26 polygon indices per cell); later views reuse what it grew to. */
        size_t q0, q1;
        cvr__slice_range(count, np, p, &q0, &q1);
        size_t want = q1 - q0;
        cvr_status rs = !a->cap_v && want ? arena_reserve(m, a, want * 12, want * 8, want * 30) : CVR_OK;
        if (rs == CVR_ERR_LIMIT) return cvr__limit(ctx, CVR__LIM_VIEW_BYTES, a->asked, "incoherent");
        if (rs != CVR_OK) return cvr__error(ctx, CVR_ERR_NOMEM, "incoherent: out of memory for the polygon arena");
    }
    cvr_status st[INC_MAX_PARTS];
    m->order = cells;
    cvr__run_slices(np, count, build_slice, m, st);
    m->order = NULL;
    for (int p = 0; p < np; p++)
        if (st[p] != CVR_OK) {
            if (st[p] == CVR_ERR_NOMEM) return cvr__error(ctx, CVR_ERR_NOMEM, "incoherent: out of memory for the polygon arena");
            if (st[p] == CVR_ERR_LIMIT) return cvr__limit(ctx, CVR__LIM_VIEW_BYTES, m->ar[p].asked, "incoherent");
            return cvr__error(ctx, st[p], "incoherent: polygon arena exceeds 2^32 entries");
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
    return CVR_OK;
}

/* A cell is ready when it is prepared and its arrangement has a polygon. */
static int inc_ready(const void *mv, uint32_t c)
{
    const incoherent *m = mv;
    uint32_t at = c < m->b.g->ncells ? m->pos[c] : INC_NONE;
    if (at == INC_NONE) return 0;
    const inc_rec *R = &m->rec[at];
    return (R->flag & INC_PREPARED) && R->np != 0;
}

static cvr_status inc_draw_cell(void *mv, cvr_ctx *ctx, cvr__draw_args *a, uint32_t c)
{
    incoherent *m = mv;
    const inc_rec *R = &m->rec[m->pos[c]];
    int np = R->np, nv = R->nv;
    const inc_arena *A = &m->ar[INC_PART(R)];
    const inc_vert *V = A->v + R->v0;
    cvr_vertex cv[CVR_ARR_MAX_VERTS];
    for (int v = 0; v < nv; v++) {
        cv[v].x = V[v].x;
        cv[v].y = V[v].y;
        cv[v].z = V[v].z;
    }
    if (a->integral == 3) {
        /* MS10: the integral rule with every polygon refined, any blend */
        double dt[CVR_ARR_MAX_VERTS], df[CVR_ARR_MAX_VERTS], db[CVR_ARR_MAX_VERTS];
        for (int v = 0; v < nv; v++) {
            dt[v] = (double)V[v].d;
            df[v] = (double)V[v].sf;
            db[v] = (double)V[v].sb;
        }
        return cvr__draw_refined(ctx, a, nv, cv, df, db, dt, np, A->pn + R->p0, A->pi + R->i0);
    }
    if (a->blend != CVR_BLEND_LINEAR) {
        /* I10: multipass / exact: the same polygons (they tile the projection once, I7) through
         * method_blend.c, with each vertex's chord and mean value (and its ends, MS9). */
        double dv[CVR_ARR_MAX_VERTS], dt[CVR_ARR_MAX_VERTS], df[CVR_ARR_MAX_VERTS], db[CVR_ARR_MAX_VERTS];
        for (int v = 0; v < nv; v++) {
            cv[v].r = cv[v].g = cv[v].b = cv[v].a = 0.0f;
            dv[v] = (double)V[v].s;
            dt[v] = (double)V[v].d;
            df[v] = (double)V[v].sf;
            db[v] = (double)V[v].sb;
        }
        return cvr__blend_cell(ctx, a, nv, cv, dv, df, db, dt, np, A->pn + R->p0, A->pi + R->i0, &a->primitives);
    }
    /* I6 (MS5, F11 of faces-depth): colour TF rgb(avg) · intensity, alpha (1 − exp(−τ(avg)·d/u)) ·
     * opacity; with the integral rule (MS8) the exact integral of the vertex's segment from its
     * front to its back scalar, premultiplied. */
    for (int v = 0; v < nv; v++)
        cvr__shade_vertex(a, (double)V[v].s, (double)V[v].sf, (double)V[v].sb, (double)V[v].d, &cv[v]);
    const uint8_t *pn = A->pn + R->p0, *pi = A->pi + R->i0;
    /* I7: the polygons of a cell tile its projection without overlap, so their order within
     * the cell does not matter; they go in the sweep's order, each as a fan from its first
     * vertex: the cell as one indexed mesh (the raster's polygons, each vertex snapped once). */
    cvr_status s = cvr_raster_mesh(a->raster, nv, cv, np, pn, pi);
    if (s != CVR_OK) return s;
    for (int p = 0; p < np; p++) a->primitives += pn[p] >= 3;
    return CVR_OK;
}

/* I12: the arrangement vertex of each corner of prepared cell c (as uint8_t, as build_slice
 * stored it before), from the cell's arrangement rebuilt from the view's screen-space corners
 * exactly as build_slice built it (the sweep, then its fallback). 0 when out of memory. */
static int corner_map(const incoherent *m, uint32_t c, uint8_t cv[8])
{
    double xyz[24], s8[8];
    (void)cell_corners(m, c, xyz, s8); /* c is prepared: all its corners are in front */
    cvr_hex_arrangement *A = calloc(1, sizeof *A);
    if (!A) return 0;
    cvr_status st = cvr_hex_arrangement_build(xyz, s8, 0u, A, NULL);
    if (st == CVR_ERR_DEGENERATE) st = cvr_hex_arrangement_fallback(xyz, s8, 0u, A);
    for (int n = 0; n < 8; n++) cv[n] = (uint8_t)A->corner_vertex[n];
    free(A);
    return st == CVR_OK;
}

/* query_vertex: corner n's arrangement vertex: its thickness and mean value; kind COALESCED
 * when another corner shares the vertex, else HULL (thickness 0) or INTERIOR. */
static void inc_query(const void *mv, size_t cell, int corner, double *thickness, double *value, int *kind)
{
    const incoherent *m = mv;
    const inc_rec *R = m->count && m->pos[cell] != INC_NONE ? &m->rec[m->pos[cell]] : NULL;
    if (R && (R->flag & INC_PREPARED) && R->np) {
        uint8_t cv[8];
        if (!corner_map(m, (uint32_t)cell, cv)) return;
        const inc_vert *V = m->ar[INC_PART(R)].v + R->v0 + cv[corner];
        int shared = 0;
        for (int n = 0; n < 8; n++) shared += n != corner && cv[n] == cv[corner];
        *thickness = V->d;
        *value = V->s;
        *kind = shared ? CVR__VK_COALESCED : V->d > 0.0 ? CVR__VK_INTERIOR : CVR__VK_HULL;
    }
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
    const inc_arena *A = &m->ar[INC_PART(R)];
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

/* MS11: the vertices of the cell's arrangement, as inc_draw_cell sends them (refined points lie
 * inside its polygons) */
static int inc_rows(const void *mv, const cvr__draw_args *a, uint32_t c, double y[2])
{
    const incoherent *m = mv;
    (void)a;
    const inc_rec *R = &m->rec[m->pos[c]];
    const inc_vert *V = m->ar[INC_PART(R)].v + R->v0;
    double lo = INFINITY, hi = -INFINITY;
    for (int v = 0; v < R->nv; v++) {
        const double t = V[v].y;
        if (t != t) return 0;
        lo = t < lo ? t : lo;
        hi = t > hi ? t : hi;
    }
    y[0] = lo;
    y[1] = hi;
    return 1;
}

const cvr__method_vtable cvr__method_incoherent = {
    CVR_METHOD_INCOHERENT, "incoherent", sizeof(incoherent), CVR__VP_DOUBLE, inc_layout, inc_destroy, inc_prepare,
    cvr__begin_draw_sa_msa, inc_ready, inc_draw_cell, inc_query, inc_window, inc_degenerate, inc_rows,
};
