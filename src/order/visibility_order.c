/* visibility_order.c — visibility ordering of a curvilinear grid's cells, paper section 3.1:
 * the undirected breadth-first search (FIFO) combined with directed depth-first searches and
 * post-order numbering, neighbours and edge directions by index arithmetic; plus the
 * cell-centre depth sort that VTK uses (vtkCellCenterDepthSort), made deterministic.
 * Omits Williams' MPVONC heuristics for gaps in nonconvex grids (the paper does too).
 *
 * Rules (O1-O4, the face test, are in order_internal.h):
 * O5 "Farther" is a smaller z_eye (orthographic) or a larger distance from the eye
 *    (perspective). The search starts at the cell holding the farthest vertex of all
 *    selected, unblanked cells; ties go to the lowest cell index.
 * O6 From cell c, an unmarked neighbour that c immediately occludes (side < 0, "downhill":
 *    it lies behind c) is searched depth-first at once; an unmarked neighbour that occludes c
 *    (side > 0, "uphill") is appended to the FIFO, and so is one across a face that
 *    constrains nothing (side 0: edge-on, O4), so that the DFS path holds only occlusion
 *    edges and a cycle report (O7) is a cycle of the relation. Faces are tried in order
 *    0..5. A cell is numbered after all its downhill neighbours, so increasing numbers run
 *    back to front.
 *    The depth-first search is iterative (an explicit stack of cell, next face, corner point).
 * O7 Cycle: a neighbour that is marked but not yet numbered (on the DFS stack) and that c
 *    occludes (side < 0): the paper's "Error - Cycle in Order". It is counted, the pair
 *    (c, neighbour) is recorded (up to CVR__ORDER_CYCLE_CELLS cell indices) and the edge is
 *    ignored: the neighbour is numbered after c, violating that one face. Never loops.
 * O8 Disconnected selections: when the FIFO is empty and selected cells remain unmarked, the
 *    search restarts from the remaining cell with the farthest vertex (O5 key, ties to the
 *    lowest index).
 * O9 Centroid sort: key = depth of the cell's centroid (mean of its 8 corners): z_eye (orthographic) or minus the squared distance from the eye
 *    (perspective); ascending key = farthest first; a stable LSD radix sort on the key's
 *    bits, so ties keep cell-index order and the result does not depend on the sort's
 *    internals.
 * O10 Threads (cvr__order_set_threads, the renderer's count): the face tests of O6 are made
 *    for every face between two eligible cells in slices before the search, not lazily; the
 *    same values, so the same order, cycles included. */
#include "cvr/order.h"
#include "core/ctx_internal.h"
#include "grid/grid_internal.h"
#include "order_internal.h"
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#define CVR__ORDER_CYCLE_CELLS 256

enum { S_NEW = 0, S_QUEUED = 1, S_GREY = 2, S_DONE = 3, S_SKIP = 4 };
enum { FACE_UNKNOWN = 2 };

struct cvr_order {
    cvr_ctx *ctx;
    const cvr_grid *g;
    cvr__order_geom gm;
    size_t ncells, npts;
    uint8_t *nb;        /* per cell: bit f set when face f has a neighbour */
    uint8_t *flip;      /* per cell: bit a set when the +a face's normal is flipped (O2) */
    uint8_t *state;     /* per cell: S_* */
    int8_t *face;       /* per cell and axis: cached O3 side of the +axis face, or FACE_UNKNOWN */
    uint32_t *out;      /* the order, back to front */
    size_t count;
    uint32_t *queue;    /* FIFO of uphill cells (each enqueued at most once) */
    uint32_t *st_cell;  /* DFS stack */
    uint8_t *st_face;
    size_t *st_base;
    double *pkey;       /* per point: farther = larger (O5) */
    double *ckey;       /* per cell: O5 key of the farthest corner */
    uint64_t *rk, *rk2; /* radix sort keys */
    uint32_t *ri, *ri2; /* radix sort payloads */
    size_t ncycles;
    size_t ncyc_cells;
    uint32_t cyc[CVR__ORDER_CYCLE_CELLS];
    int threads;        /* O10: face tests of a view on this many threads (0, 1: the caller alone) */
};

/* ---- shared face test (order_internal.h) ---- */

void cvr__order_geom_init(cvr__order_geom *gm, const double *xyz, int ni, int nj, int nk)
{
    gm->xyz = xyz;
    gm->ni = ni;
    gm->nj = nj;
    gm->nk = nk;
    gm->npts = (size_t)ni * (size_t)nj * (size_t)nk;
    gm->stride[0] = 1;
    gm->stride[1] = (size_t)ni;
    gm->stride[2] = (size_t)ni * (size_t)nj;
    gm->cstride[0] = 1;
    gm->cstride[1] = (size_t)(ni - 1);
    gm->cstride[2] = (size_t)(ni - 1) * (size_t)(nj - 1);
}

size_t cvr__order_cell_base(const cvr__order_geom *gm, size_t cell)
{
    size_t ci = cell % gm->cstride[1];
    size_t r = cell / gm->cstride[1];
    size_t cj = r % (size_t)(gm->nj - 1);
    size_t ck = r / (size_t)(gm->nj - 1);
    return ci + gm->stride[1] * cj + gm->stride[2] * ck;
}

void cvr__order_cell_sum(const cvr__order_geom *gm, size_t base, double s[3])
{
    const double *x = gm->xyz;
    s[0] = s[1] = s[2] = 0.0;
    for (int c = 0; c < 8; c++) {
        size_t p = base + ((c & 1) ? gm->stride[0] : 0) + ((c & 2) ? gm->stride[1] : 0) + ((c & 4) ? gm->stride[2] : 0);
        for (int a = 0; a < 3; a++) s[a] += x[3 * p + a];
    }
}

/* The corner points of the +axis face of the cell with corner 0 at `base` (O1 order). */
static inline void face_points(const cvr__order_geom *gm, size_t base, int axis, const double *q[4])
{
    static const int next1[3] = {1, 2, 0}, next2[3] = {2, 0, 1}; /* u, v of O1 */
    size_t su = gm->stride[next1[axis]], sv = gm->stride[next2[axis]];
    size_t b = base + gm->stride[axis];
    const double *x = gm->xyz;
    q[0] = x + 3 * b;             /* P00 */
    q[1] = x + 3 * (b + su);      /* P10 */
    q[2] = x + 3 * (b + su + sv); /* P11 */
    q[3] = x + 3 * (b + sv);      /* P01 */
}

int cvr__order_face_flip(const cvr__order_geom *gm, size_t lower, int axis)
{
    size_t base = cvr__order_cell_base(gm, lower);
    const double *q[4];
    face_points(gm, base, axis, q);
    double d1[3], d2[3], sa[3], sb[3], d[3];
    cvr__order_sub3(q[2], q[0], d1);
    cvr__order_sub3(q[3], q[1], d2);
    cvr__order_cell_sum(gm, base, sa);
    cvr__order_cell_sum(gm, base + gm->stride[axis], sb);
    cvr__order_sub3(sb, sa, d);
    return cvr__order_triple(d1, d2, d) < 0.0; /* O2 */
}

int cvr__order_face_side(const cvr__order_geom *gm, const cvr_camera *cam, size_t base, int axis, int flip)
{
    const double *q[4];
    face_points(gm, base, axis, q);
    const double *p00 = q[0], *p10 = q[1], *p11 = q[2], *p01 = q[3];
    double d1[3], d2[3], t[3];
    cvr__order_sub3(p11, p00, d1);
    cvr__order_sub3(p01, p10, d2);
    double fc;
    if (!cam->perspective) { /* O3, orthographic */
        fc = cvr__order_triple(d1, d2, cam->back);
    } else { /* O3, perspective: toward the eye from the face centroid */
        const double *e = cam->eye;
        for (int a = 0; a < 3; a++) t[a] = e[a] - 0.25 * (((p00[a] + p10[a]) + p11[a]) + p01[a]);
        fc = cvr__order_triple(d1, d2, t);
    }
    if (flip) fc = -fc;
    return fc > 0.0 ? 1 : fc < 0.0 ? -1 : 0; /* O4: the sign of the face's vector area */
}

/* ---- handle ---- */

void cvr_order_destroy(cvr_order *o)
{
    if (!o) return;
    free(o->nb);
    free(o->flip);
    free(o->state);
    free(o->face);
    free(o->out);
    free(o->queue);
    free(o->st_cell);
    free(o->st_face);
    free(o->st_base);
    free(o->pkey);
    free(o->ckey);
    free(o->rk);
    free(o->rk2);
    free(o->ri);
    free(o->ri2);
    free(o);
}

cvr_status cvr_order_create(cvr_ctx *ctx, const cvr_grid *g, cvr_order **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "order: NULL output");
    *out = NULL;
    if (!g) return cvr__error(ctx, CVR_ERR_ARG, "order: NULL grid");
    if (!g->finalized || !g->cell_blank || !g->xyz)
        return cvr__error(ctx, CVR_ERR_STATE, "order: grid %s is not finalized", g->source[0] ? g->source : "");
    /* cell indices fit uint32_t: a grid has at most CVR_GRID_MAX_POINTS = 2^28 points */
    cvr_order *o = calloc(1, sizeof *o);
    if (!o) return cvr__error(ctx, CVR_ERR_NOMEM, "order: out of memory");
    size_t nc = g->ncells, np = g->npts;
    o->ctx = ctx;
    o->g = g;
    o->ncells = nc;
    o->npts = np;
    cvr__order_geom_init(&o->gm, g->xyz, g->ni, g->nj, g->nk);
    o->nb = malloc(nc);
    o->flip = calloc(nc, 1);
    o->state = malloc(nc);
    o->face = malloc(3 * nc);
    o->out = malloc(nc * sizeof *o->out);
    o->queue = malloc(nc * sizeof *o->queue);
    o->st_cell = malloc(nc * sizeof *o->st_cell);
    o->st_face = malloc(nc);
    o->st_base = malloc(nc * sizeof *o->st_base);
    o->pkey = malloc(np * sizeof *o->pkey);
    o->ckey = malloc(nc * sizeof *o->ckey);
    o->rk = malloc(nc * sizeof *o->rk);
    o->rk2 = malloc(nc * sizeof *o->rk2);
    o->ri = malloc(nc * sizeof *o->ri);
    o->ri2 = malloc(nc * sizeof *o->ri2);
    if (!o->nb || !o->flip || !o->state || !o->face || !o->out || !o->queue || !o->st_cell || !o->st_face ||
        !o->st_base || !o->pkey || !o->ckey || !o->rk || !o->rk2 || !o->ri || !o->ri2) {
        cvr_order_destroy(o);
        return cvr__error(ctx, CVR_ERR_NOMEM, "order: out of memory for %zu cells", nc);
    }
    int mi = g->ni - 1, mj = g->nj - 1, mk = g->nk - 1;
    size_t c = 0;
    for (int k = 0; k < mk; k++)
        for (int j = 0; j < mj; j++)
            for (int i = 0; i < mi; i++, c++) {
                uint8_t m = 0;
                if (i > 0) m |= 1u << 0;
                if (i < mi - 1) m |= 1u << 1;
                if (j > 0) m |= 1u << 2;
                if (j < mj - 1) m |= 1u << 3;
                if (k > 0) m |= 1u << 4;
                if (k < mk - 1) m |= 1u << 5;
                o->nb[c] = m;
                uint8_t fl = 0;
                for (int a = 0; a < 3; a++)
                    if ((m >> (2 * a + 1)) & 1u)
                        if (cvr__order_face_flip(&o->gm, c, a)) fl |= (uint8_t)(1u << a);
                o->flip[c] = fl;
            }
    *out = o;
    return CVR_OK;
}

const uint32_t *cvr_order_cells(const cvr_order *o, size_t *count)
{
    if (!o) {
        if (count) *count = 0;
        return NULL;
    }
    if (count) *count = o->count;
    return o->out;
}

size_t cvr_order_cycles(const cvr_order *o, uint32_t *cells, size_t max)
{
    if (!o) return 0;
    if (cells) {
        size_t m = max < o->ncyc_cells ? max : o->ncyc_cells;
        memcpy(cells, o->cyc, m * sizeof *cells);
    }
    return o->ncycles;
}

/* ---- stable radix sort (O9) ---- */

void cvr__order_radix_sort(uint64_t *rk, uint32_t *ri, uint64_t *rk2, uint32_t *ri2, size_t n)
{
    uint64_t *k = rk, *k2 = rk2;
    uint32_t *v = ri, *v2 = ri2;
    size_t cnt[256];
    for (int pass = 0; pass < 8; pass++) {
        int sh = 8 * pass;
        memset(cnt, 0, sizeof cnt);
        for (size_t i = 0; i < n; i++) cnt[(k[i] >> sh) & 255u]++;
        if (n == 0 || cnt[(k[0] >> sh) & 255u] == n) continue; /* all equal in this digit */
        size_t sum = 0;
        for (int b = 0; b < 256; b++) {
            size_t t = cnt[b];
            cnt[b] = sum;
            sum += t;
        }
        for (size_t i = 0; i < n; i++) {
            size_t d = cnt[(k[i] >> sh) & 255u]++;
            k2[d] = k[i];
            v2[d] = v[i];
        }
        uint64_t *tk = k; k = k2; k2 = tk;
        uint32_t *tv = v; v = v2; v2 = tv;
    }
    if (k != rk) {
        memcpy(rk, k, n * sizeof *k);
        memcpy(ri, v, n * sizeof *v);
    }
}

/* ---- per view ---- */

/* O5: per point, larger = farther: -z_eye (orthographic), squared distance from the eye. */
static void point_keys(cvr_order *o, const cvr_camera *cam)
{
    const double *x = o->gm.xyz;
    const double *e = cam->eye, *bk = cam->back;
    if (!cam->perspective) {
        for (size_t p = 0; p < o->npts; p++) {
            const double *q = x + 3 * p;
            o->pkey[p] = -((q[0] - e[0]) * bk[0] + (q[1] - e[1]) * bk[1] + (q[2] - e[2]) * bk[2]);
        }
    } else {
        for (size_t p = 0; p < o->npts; p++) {
            const double *q = x + 3 * p;
            double dx = q[0] - e[0], dy = q[1] - e[1], dz = q[2] - e[2];
            o->pkey[p] = dx * dx + dy * dy + dz * dz;
        }
    }
}

/* O5: ckey of every eligible cell; returns the eligible cell with the largest key (lowest
 * index on ties) or SIZE_MAX when none. */
static size_t cell_keys(cvr_order *o)
{
    const cvr__order_geom *gm = &o->gm;
    size_t s1 = gm->stride[1], s2 = gm->stride[2];
    size_t best = SIZE_MAX;
    double bestk = 0.0;
    size_t c = 0;
    for (int k = 0; k < gm->nk - 1; k++)
        for (int j = 0; j < gm->nj - 1; j++) {
            size_t b = s1 * (size_t)j + s2 * (size_t)k;
            for (int i = 0; i < gm->ni - 1; i++, c++, b++) {
                if (o->state[c] == S_SKIP) continue;
                const double *pk = o->pkey + b;
                double m = pk[0];
                if (pk[1] > m) m = pk[1];
                if (pk[s1] > m) m = pk[s1];
                if (pk[s1 + 1] > m) m = pk[s1 + 1];
                if (pk[s2] > m) m = pk[s2];
                if (pk[s2 + 1] > m) m = pk[s2 + 1];
                if (pk[s2 + s1] > m) m = pk[s2 + s1];
                if (pk[s2 + s1 + 1] > m) m = pk[s2 + s1 + 1];
                o->ckey[c] = m;
                if (best == SIZE_MAX || m > bestk) {
                    best = c;
                    bestk = m;
                }
            }
        }
    return best;
}

static int side_of(cvr_order *o, const cvr_camera *cam, size_t lower, size_t lbase, int axis)
{
    int8_t *fc = &o->face[3 * lower + (size_t)axis];
    if (*fc == FACE_UNKNOWN) *fc = (int8_t)cvr__order_face_side(&o->gm, cam, lbase, axis, (o->flip[lower] >> axis) & 1u);
    return *fc;
}

static void record_cycle(cvr_order *o, uint32_t a, uint32_t b)
{
    o->ncycles++;
    if (o->ncyc_cells + 2 <= CVR__ORDER_CYCLE_CELLS) {
        o->cyc[o->ncyc_cells++] = a;
        o->cyc[o->ncyc_cells++] = b;
    }
}

/* O6, O7: the depth-first search from `start` (unmarked), post-order numbering into out[]. */
static void dfs(cvr_order *o, const cvr_camera *cam, size_t start, size_t *qtail)
{
    const cvr__order_geom *gm = &o->gm;
    uint8_t *state = o->state;
    size_t sp = 0;
    o->st_cell[0] = (uint32_t)start;
    o->st_face[0] = 0;
    o->st_base[0] = cvr__order_cell_base(gm, start);
    state[start] = S_GREY;
    sp = 1;
    while (sp > 0) {
        size_t c = o->st_cell[sp - 1], base = o->st_base[sp - 1];
        int f = o->st_face[sp - 1];
        uint8_t nbm = o->nb[c];
        int pushed = 0;
        for (; f < 6; f++) {
            if (!((nbm >> f) & 1u)) continue;
            int axis = f >> 1;
            size_t n, nbase;
            int side;
            if (f & 1) {
                n = c + gm->cstride[axis];
                nbase = base + gm->stride[axis];
                if (state[n] >= S_DONE) continue; /* done or skipped */
                side = side_of(o, cam, c, base, axis);
            } else {
                n = c - gm->cstride[axis];
                nbase = base - gm->stride[axis];
                if (state[n] >= S_DONE) continue;
                side = -side_of(o, cam, n, nbase, axis);
            }
            /* side > 0: n immediately occludes c */
            uint8_t s = state[n];
            if (s == S_GREY) {
                if (side < 0) record_cycle(o, (uint32_t)c, (uint32_t)n); /* O7 */
                continue;
            }
            if (side >= 0) { /* O6: uphill or unconstrained */
                if (s == S_NEW) {
                    state[n] = S_QUEUED;
                    o->queue[(*qtail)++] = (uint32_t)n;
                }
                continue;
            }
            o->st_face[sp - 1] = (uint8_t)(f + 1);
            o->st_cell[sp] = (uint32_t)n;
            o->st_face[sp] = 0;
            o->st_base[sp] = nbase;
            state[n] = S_GREY;
            sp++;
            pushed = 1;
            break;
        }
        if (pushed) continue;
        state[c] = S_DONE;
        o->out[o->count++] = (uint32_t)c;
        sp--;
    }
}

/* O10: with several threads, the sides of every face between two eligible cells are found
 * before the search, in slices of cells, instead of as the search first meets them: each is the
 * same pure function of the face and the camera (O3, O4), written once into its own slot, so
 * the search reads the values it would have computed and the order is the same. */
#define FACE_SLICES_MAX 64
#define FACE_SLICE_MIN 4096
typedef struct face_job {
    cvr_order *o;
    const cvr_camera *cam;
    size_t c0, c1;
} face_job;

static void *face_slice(void *arg)
{
    face_job *J = arg;
    cvr_order *o = J->o;
    const cvr__order_geom *gm = &o->gm;
    for (size_t c = J->c0; c < J->c1; c++) {
        if (o->state[c] == S_SKIP) continue;
        const size_t base = cvr__order_cell_base(gm, c);
        for (int axis = 0; axis < 3; axis++) {
            if (!((o->nb[c] >> (2 * axis + 1)) & 1u) || o->state[c + gm->cstride[axis]] == S_SKIP) continue;
            o->face[3 * c + (size_t)axis] =
                (int8_t)cvr__order_face_side(gm, J->cam, base, axis, (o->flip[c] >> axis) & 1u);
        }
    }
    return NULL;
}

static void faces_in_slices(cvr_order *o, const cvr_camera *cam)
{
    size_t maxp = o->ncells / FACE_SLICE_MIN;
    int np = o->threads < FACE_SLICES_MAX ? o->threads : FACE_SLICES_MAX;
    if ((size_t)np > maxp) np = (int)maxp;
    if (np < 2) return; /* the search computes them as it goes */
    face_job job[FACE_SLICES_MAX];
    pthread_t th[FACE_SLICES_MAX];
    int started[FACE_SLICES_MAX] = {0};
    for (int p = 0; p < np; p++) {
        job[p].o = o;
        job[p].cam = cam;
        job[p].c0 = o->ncells * (size_t)p / (size_t)np;
        job[p].c1 = o->ncells * (size_t)(p + 1) / (size_t)np;
    }
    for (int p = 1; p < np; p++) started[p] = pthread_create(&th[p], NULL, face_slice, &job[p]) == 0;
    face_slice(&job[0]);
    for (int p = 1; p < np; p++) {
        if (started[p]) pthread_join(th[p], NULL);
        else face_slice(&job[p]); /* no thread: the same slice here */
    }
}

void cvr__order_set_threads(cvr_order *o, int threads)
{
    if (o) o->threads = threads > 0 ? threads : 1;
}

static void order_bfsdfs(cvr_order *o, const cvr_camera *cam, size_t eligible)
{
    memset(o->face, FACE_UNKNOWN, 3 * o->ncells);
    faces_in_slices(o, cam);
    point_keys(o, cam);
    size_t start = cell_keys(o);
    if (start == SIZE_MAX) return;
    size_t head = 0, tail = 0;
    o->queue[tail++] = (uint32_t)start;
    o->state[start] = S_QUEUED;
    int sorted = 0;
    size_t cursor = 0, nsorted = 0;
    for (;;) {
        while (head < tail) {
            size_t c = o->queue[head++];
            if (o->state[c] != S_QUEUED) continue; /* marked by a depth-first search meanwhile */
            dfs(o, cam, c, &tail);
        }
        if (o->count >= eligible) break;
        /* O8: restart from the farthest remaining unmarked cell. */
        if (!sorted) {
            for (size_t c = 0; c < o->ncells; c++)
                if (o->state[c] == S_NEW) {
                    o->rk[nsorted] = cvr__order_key_bits(-o->ckey[c]);
                    o->ri[nsorted++] = (uint32_t)c;
                }
            cvr__order_radix_sort(o->rk, o->ri, o->rk2, o->ri2, nsorted);
            sorted = 1;
        }
        while (cursor < nsorted && o->state[o->ri[cursor]] != S_NEW) cursor++;
        if (cursor >= nsorted) break; /* cannot happen: every remaining cell is S_NEW */
        head = tail = 0;
        o->queue[tail++] = o->ri[cursor];
        o->state[o->ri[cursor]] = S_QUEUED;
    }
}

size_t cvr__order_centroid_keys(const cvr__order_geom *gm, const cvr_camera *cam, const uint8_t *state, uint8_t skip,
                                size_t id0, uint64_t *rk, uint32_t *ri)
{
    /* the loop's invariants in locals: the stores to rk (uint64_t) may alias size_t fields */
    const double e[3] = {cam->eye[0], cam->eye[1], cam->eye[2]}, bk[3] = {cam->back[0], cam->back[1], cam->back[2]};
    const int persp = cam->perspective, mi = gm->ni - 1, mj = gm->nj - 1, mk = gm->nk - 1;
    const size_t s1 = gm->stride[1], s2 = gm->stride[2];
    size_t n = 0, c = 0;
    for (int k = 0; k < mk; k++)
        for (int j = 0; j < mj; j++)
            for (int i = 0; i < mi; i++, c++) {
                if (state[c] == skip) continue;
                size_t b = (size_t)i + s1 * (size_t)j + s2 * (size_t)k;
                double s[3];
                cvr__order_cell_sum(gm, b, s);
                double d[3] = {0.125 * s[0] - e[0], 0.125 * s[1] - e[1], 0.125 * s[2] - e[2]};
                double key = persp ? -(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) /* O9 */
                                   : d[0] * bk[0] + d[1] * bk[1] + d[2] * bk[2];
                rk[n] = cvr__order_key_bits(key);
                ri[n++] = (uint32_t)(id0 + c);
            }
    return n;
}

static void order_centroid(cvr_order *o, const cvr_camera *cam)
{
    size_t n = cvr__order_centroid_keys(&o->gm, cam, o->state, S_SKIP, 0, o->rk, o->ri);
    cvr__order_radix_sort(o->rk, o->ri, o->rk2, o->ri2, n);
    memcpy(o->out, o->ri, n * sizeof *o->out);
    o->count = n;
}

cvr_status cvr_order_compute(cvr_order *o, const cvr_camera *cam, cvr_order_method method, const uint8_t *select)
{
    if (!o) return CVR_ERR_ARG;
    if (!cam) return cvr__error(o->ctx, CVR_ERR_ARG, "order: NULL camera");
    if (method != CVR_ORDER_BFSDFS && method != CVR_ORDER_CENTROID)
        return cvr__error(o->ctx, CVR_ERR_ARG, "order: unknown method %d", (int)method);
    o->count = 0;
    o->ncycles = 0;
    o->ncyc_cells = 0;
    const uint8_t *blank = o->g->cell_blank;
    size_t eligible = 0;
    for (size_t c = 0; c < o->ncells; c++) {
        int skip = blank[c] || (select && !select[c]);
        o->state[c] = skip ? S_SKIP : S_NEW;
        eligible += !skip;
    }
    if (method == CVR_ORDER_BFSDFS) order_bfsdfs(o, cam, eligible);
    else order_centroid(o, cam);
    return CVR_OK;
}
