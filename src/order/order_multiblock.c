/* order_multiblock.c — one visibility order over every block of a multi-block grid (issue 31):
 * the BFS + DFS of the single-grid order (visibility_order.c, section 3.1, rules O1-O9) run over
 * the union of the blocks' cells, a cell's neighbour across a full point-matched interface being
 * the cell on the other side, so that a grid split into point-matched blocks is ordered under the
 * same constraints as the one grid. Blocks that do not join form separate components, ordered as
 * whole volumes (MBV5), the fallback where no interface links them.
 *
 * MBV1 Global cell ids: cell c of block b is off(b) + c, off(b) the cells of blocks 0 .. b-1
 *      (cvr_multiblock_cell_offset); at most UINT32_MAX cells (CVR_ERR_LIMIT).
 * MBV2 Joins: only full interfaces (every point matched, MB4) join cells; each block face takes
 *      the first full interface of cvr_multiblock_find_interfaces' list naming it (later ones on
 *      the same face, and partial interfaces, join nothing). Through interface (a, F, b, G,
 *      orientation o) the cell of block a at face-cell position (u, v) of F (u along the lower of
 *      F's two axes, as MB2's faces) has as neighbour across F the cell of block b next to face G
 *      at the position o maps (u, v) to: (u, v) swapped when bit 0 is set, the first reversed
 *      (n_first - 2 - x) with bit 1, the second with bit 2 (n_* = G's point counts); the inverse
 *      map the other way. A cell whose face has a neighbour within its block never crosses.
 *      A block without cells joins nothing; a link is checked to land inside the other block's
 *      cells before it is made.
 * MBV3 The face test across an interface is O1-O4 on the shared face's points taken from one
 *      side — the side whose face is a + face (F odd), else G's side when G is odd, else block
 *      a's — with the normal n = (P11 - P00) x (P01 - P10) of its corners in O1's cyclic order,
 *      negated when it points from the other side's cell to this side's (O2, by the sums of the
 *      two cells' 8 corners), the sign of O3 on it; the other side takes the negation, so both
 *      ends of the face agree. For a grid split along a plane of points the + side is the lower
 *      cell of the single grid with the same points in the same order: the same value as O1-O4.
 * MBV4 The search is O5-O8 over the union: faces tried 0..5 in each cell as in one grid (a face
 *      across an interface takes its face's turn), the start the farthest vertex (O5, ties to the
 *      lowest global id), restarts (O8) from the farthest remaining cell. Cycles as O7. One block
 *      without interfaces gives exactly cvr_order_compute's order. Face tests are made on the
 *      caller's thread as the search meets them (O10's slices are not used); within a block the
 *      sides of its + faces are cached, faces across interfaces computed each time they are met
 *      (at most twice per face side). Linear in the cells except restarts (a binary search over
 *      the blocks for a restart cell's block).
 * MBV5 Components: blocks joined by MBV2 links (union-find over the links) form components. With
 *      more than one, the components are ordered back to front as MBO1-MBO4 order blocks
 *      (src/methods/renderer_multiblock.c; here a component's box is the union of its blocks'
 *      boxes): a separating axis-aligned plane decides a pair, the eye's side drawn later; pairs
 *      no plane decides by the depth of the box centres (farthest first, ties to the lower
 *      component); Kahn's sort, a cycle broken by the farthest remaining (counted). Each
 *      component is searched in turn (MBV4 within it: its own farthest start, restarts within
 *      it), so the order is the union order inside a component and a component order between
 *      them: cells of interleaving components (overset, gaps between curved blocks) can be out
 *      of order, and cvr_order_verify_rays measures how many.
 * MBV6 Centroid sort: O9 over all cells of all blocks, ties in global-id order (the one grid's
 *      key code, cvr__order_centroid_keys, block by block).
 * MBV7 The O2 flips of the faces within each block are cvr__order_face_flip's, computed with
 *      each cell's corner sum made once (two k-slabs of sums kept) instead of twice per face:
 *      the same arithmetic, the same bits, a sixth of the work (issue 31's benchmark: the order
 *      is made per multi-block draw); the sums, differences and triple products are
 *      order_internal.h's, one copy with visibility_order.c. A block face's cells and an
 *      interface's orientation map (MBV2) are mb_face_map.h's, shared with the methods'
 *      multi-block code (mb_faces.c, mb_parity.c). */
#include "cvr/multiblock.h"
#include "cvr/order.h"
#include "core/ctx_internal.h"
#include "grid/grid_internal.h"
#include "mb_face_map.h"
#include "order_internal.h"
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

enum { S_NEW = 0, S_QUEUED = 1, S_GREY = 2, S_DONE = 3, S_SKIP = 4 };
enum { FACE_UNKNOWN = 2 };

typedef struct mb_link {     /* MBV2: what face f of a block joins */
    int to;                  /* the block across, -1: none */
    int to_face;
    int eval_here;           /* MBV3: the face test is made from this side */
    ptrdiff_t tbase, du, dv; /* the neighbour's local cell: tbase + u du + v dv */
} mb_link;

typedef struct mb_block {
    const cvr_grid *g;
    cvr__order_geom gm;
    size_t off;  /* first global cell id (MBV1) */
    size_t poff; /* first point in the per-point keys */
    mb_link link[6];
    int comp;    /* MBV5 component */
} mb_block;

struct cvr_mb_order {
    cvr_ctx *ctx;
    cvr_multiblock *mb;
    int nb;
    mb_block *b;
    size_t ncells, npts;
    uint8_t *nbm;    /* per cell: bit f when face f has a neighbour within its block */
    uint8_t *flip;   /* per cell: bit a when the +a face's normal is negated (O2) */
    uint8_t *state;
    int8_t *face;    /* per cell and axis: the cached side of the +axis face within the block */
    uint32_t *out;
    size_t count;
    uint32_t *queue;
    uint16_t *qblk;  /* the queued cell's block */
    uint32_t *st_cell;
    uint16_t *st_blk;
    uint8_t *st_face;
    size_t *st_base;
    double *pkey, *ckey;
    uint64_t *rk, *rk2;
    uint32_t *ri, *ri2;
    size_t ncycles;
    /* MBV5 */
    int ncomp;
    int *comp_rank;      /* per component: its place in the component order */
    int *comp_order;     /* the components back to front */
    size_t *comp_best;   /* per component: the start cell, SIZE_MAX when none */
    size_t *comp_left;   /* per component: eligible cells not yet numbered */
    double *clo, *chi, *ckey_c;
    int *wait;
    uint8_t *before, *done;
    size_t comp_cycles;
};

/* ---- geometry ---- */

/* MBV3: +1 when cell cb of block B (across face fa of cell ca of block A) occludes ca, -1 when ca
 * occludes it, 0 no constraint: O1-O4 on face fa's corners from A's points. */
static int cross_side(const mb_block *A, size_t ca, int fa, const mb_block *B, size_t cb, const cvr_camera *cam)
{
    static const int next1[3] = {1, 2, 0}, next2[3] = {2, 0, 1}; /* u, v of O1 */
    const cvr__order_geom *gm = &A->gm;
    const int axis = fa >> 1;
    const size_t base = cvr__order_cell_base(gm, ca);
    const size_t p = base + ((fa & 1) ? gm->stride[axis] : 0);
    const size_t su = gm->stride[next1[axis]], sv = gm->stride[next2[axis]];
    const double *x = gm->xyz;
    const double *p00 = x + 3 * p, *p10 = x + 3 * (p + su), *p11 = x + 3 * (p + su + sv), *p01 = x + 3 * (p + sv);
    double d1[3], d2[3], sa[3], sb[3], d[3], t[3];
    cvr__order_sub3(p11, p00, d1);
    cvr__order_sub3(p01, p10, d2);
    cvr__order_cell_sum(gm, base, sa);
    cvr__order_cell_sum(&B->gm, cvr__order_cell_base(&B->gm, cb), sb);
    cvr__order_sub3(sb, sa, d);
    const int flip = cvr__order_triple(d1, d2, d) < 0.0; /* O2: n must point from ca to cb */
    double fc;
    if (!cam->perspective) {
        fc = cvr__order_triple(d1, d2, cam->back); /* O3 */
    } else {
        const double *e = cam->eye;
        for (int a = 0; a < 3; a++) t[a] = e[a] - 0.25 * (((p00[a] + p10[a]) + p11[a]) + p01[a]);
        fc = cvr__order_triple(d1, d2, t);
    }
    if (flip) fc = -fc;
    return fc > 0.0 ? 1 : fc < 0.0 ? -1 : 0; /* O4 */
}

/* MBV7: the corner sums (cvr__order_cell_sum) of the cells of k-slab k, 3 per cell in i-fastest order. */
static void slab_sums(const cvr__order_geom *gm, int k, double *out)
{
    const int mi = gm->ni - 1, mj = gm->nj - 1;
    for (int j = 0; j < mj; j++)
        for (int i = 0; i < mi; i++, out += 3)
            cvr__order_cell_sum(gm, (size_t)i + gm->stride[1] * (size_t)j + gm->stride[2] * (size_t)k, out);
}

/* MBV7: O2 for the +axis face of the cell with corner 0 at point `base`, its corner sum sa and
 * its upper neighbour's sb given: cvr__order_face_flip's arithmetic term for term (the face's
 * diagonals P11 - P00 and P01 - P10 of O1, the sums' difference), so the same bit. */
static int face_flip_sums(const cvr__order_geom *gm, size_t base, int axis, const double sa[3], const double sb[3])
{
    static const int next1[3] = {1, 2, 0}, next2[3] = {2, 0, 1}; /* u, v of O1 */
    const size_t su = gm->stride[next1[axis]], sv = gm->stride[next2[axis]];
    const size_t b = base + gm->stride[axis];
    const double *x = gm->xyz;
    double d1[3], d2[3], d[3];
    cvr__order_sub3(x + 3 * (b + su + sv), x + 3 * b, d1);
    cvr__order_sub3(x + 3 * (b + sv), x + 3 * (b + su), d2);
    cvr__order_sub3(sb, sa, d);
    return cvr__order_triple(d1, d2, d) < 0.0;
}

/* MBV2: the link of interface it's side `from` (dir 0: block_a's face_a, to block_b's face_b; dir 1
 * back, as cvr__mb_face_map's dir) to the other side; 0 when a face cell would map outside the
 * other block's cells (cannot happen for matched faces of blocks with cells; never trusted). */
static int set_link(mb_block *from, const cvr_mb_interface *it, const cvr_grid *A, const cvr_grid *B, int dir,
                    int eval_here)
{
    mb_link *L = &from->link[dir ? it->face_b : it->face_a];
    ptrdiff_t t00, du, dv;
    if (!cvr__mb_face_map(A, B, it, dir, &t00, &du, &dv)) return 0;
    L->to = dir ? it->block_a : it->block_b;
    L->to_face = dir ? it->face_a : it->face_b;
    L->eval_here = eval_here;
    L->tbase = t00;
    L->du = du;
    L->dv = dv;
    return 1;
}

/* ---- handle ---- */

size_t cvr_multiblock_cell_offset(const cvr_multiblock *mb, int b)
{
    int nb = cvr_multiblock_num_blocks(mb);
    if (b < 0 || b > nb) return 0;
    size_t n = 0;
    for (int i = 0; i < b; i++) n += cvr_multiblock_block(mb, i)->ncells;
    return n;
}

void cvr_mb_order_destroy(cvr_mb_order *o)
{
    if (!o) return;
    free(o->b);
    free(o->nbm);
    free(o->flip);
    free(o->state);
    free(o->face);
    free(o->out);
    free(o->queue);
    free(o->qblk);
    free(o->st_cell);
    free(o->st_blk);
    free(o->st_face);
    free(o->st_base);
    free(o->pkey);
    free(o->ckey);
    free(o->rk);
    free(o->rk2);
    free(o->ri);
    free(o->ri2);
    free(o->comp_rank);
    free(o->comp_order);
    free(o->comp_best);
    free(o->comp_left);
    free(o->clo);
    free(o->chi);
    free(o->ckey_c);
    free(o->wait);
    free(o->before);
    free(o->done);
    free(o);
}

static int uf_find(int *p, int x)
{
    while (p[x] != x) x = p[x] = p[p[x]];
    return x;
}

cvr_status cvr_mb_order_create(cvr_ctx *ctx, cvr_multiblock *mb, cvr_mb_order **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "multi-block order: NULL output");
    *out = NULL;
    if (!mb) return cvr__error(ctx, CVR_ERR_ARG, "multi-block order: NULL multi-block grid");
    const int nb = cvr_multiblock_num_blocks(mb);
    if (nb < 1) return cvr__error(ctx, CVR_ERR_ARG, "multi-block order: the multi-block grid has no blocks");
    size_t nc = 0, np = 0;
    for (int b = 0; b < nb; b++) {
        const cvr_grid *g = cvr_multiblock_block(mb, b);
        if (!g->finalized || !g->cell_blank || !g->xyz)
            return cvr__error(ctx, CVR_ERR_STATE, "multi-block order: block %d (%s) is not finalized", b, g->source);
        nc += g->ncells;
        np += g->npts;
    }
    if (nc > UINT32_MAX) /* MBV1 */
        return cvr__error(ctx, CVR_ERR_LIMIT, "multi-block order: %zu cells over %d blocks exceed %u", nc, nb,
                          (unsigned)UINT32_MAX);
    cvr_status st;
    if (!cvr_multiblock_interfaces_found(mb) && (st = cvr_multiblock_find_interfaces(ctx, mb)) != CVR_OK) return st;
    cvr_mb_order *o = calloc(1, sizeof *o);
    if (!o) return cvr__error(ctx, CVR_ERR_NOMEM, "multi-block order: out of memory");
    o->ctx = ctx;
    o->mb = mb;
    o->nb = nb;
    o->ncells = nc;
    o->npts = np;
    const size_t n1 = nc ? nc : 1, nbb = (size_t)nb;
    o->b = calloc(nbb, sizeof *o->b);
    o->nbm = malloc(n1);
    o->flip = calloc(n1, 1);
    o->state = malloc(n1);
    o->face = malloc(3 * n1);
    o->out = malloc(n1 * sizeof *o->out);
    o->queue = malloc(n1 * sizeof *o->queue);
    o->qblk = malloc(n1 * sizeof *o->qblk);
    o->st_cell = malloc(n1 * sizeof *o->st_cell);
    o->st_blk = malloc(n1 * sizeof *o->st_blk);
    o->st_face = malloc(n1);
    o->st_base = malloc(n1 * sizeof *o->st_base);
    o->pkey = malloc((np ? np : 1) * sizeof *o->pkey);
    o->ckey = malloc(n1 * sizeof *o->ckey);
    o->rk = malloc(n1 * sizeof *o->rk);
    o->rk2 = malloc(n1 * sizeof *o->rk2);
    o->ri = malloc(n1 * sizeof *o->ri);
    o->ri2 = malloc(n1 * sizeof *o->ri2);
    int *parent = malloc(nbb * sizeof *parent);
    double *sums = NULL; /* MBV7: two k-slabs of corner sums */
    size_t sums_cap = 0;
    if (!o->b || !o->nbm || !o->flip || !o->state || !o->face || !o->out || !o->queue || !o->qblk || !o->st_cell ||
        !o->st_blk || !o->st_face || !o->st_base || !o->pkey || !o->ckey || !o->rk || !o->rk2 || !o->ri || !o->ri2 ||
        !parent) {
        free(parent);
        cvr_mb_order_destroy(o);
        return cvr__error(ctx, CVR_ERR_NOMEM, "multi-block order: out of memory for %zu cells", nc);
    }
    size_t off = 0, poff = 0;
    for (int b = 0; b < nb; b++) {
        mb_block *B = &o->b[b];
        B->g = cvr_multiblock_block(mb, b);
        cvr__order_geom_init(&B->gm, B->g->xyz, B->g->ni, B->g->nj, B->g->nk);
        B->off = off;
        B->poff = poff;
        for (int f = 0; f < 6; f++) B->link[f].to = -1;
        off += B->g->ncells;
        poff += B->g->npts;
        parent[b] = b;
        /* the within-block neighbours and O2 flips, as cvr_order_create (MBV7: each cell's
         * corner sum once, two k-slabs of them kept) */
        const int mi = B->g->ni - 1, mj = B->g->nj - 1, mk = B->g->nk - 1;
        const size_t slab = mi > 0 && mj > 0 ? (size_t)mi * (size_t)mj : 0;
        if (slab && mk > 0 && (!sums || slab > sums_cap)) {
            free(sums);
            sums_cap = slab;
            if (!(sums = malloc(2 * 3 * slab * sizeof *sums))) {
                free(parent);
                cvr_mb_order_destroy(o);
                return cvr__error(ctx, CVR_ERR_NOMEM, "multi-block order: out of memory for %zu cells", nc);
            }
        }
        if (slab && mk > 0) slab_sums(&B->gm, 0, sums);
        size_t c = 0;
        for (int k = 0; slab && k < mk; k++) { /* slab 0: no cells */
            double *sk = sums + 3 * slab * (size_t)(k & 1), *sk1 = sums + 3 * slab * (size_t)((k + 1) & 1);
            if (k + 1 < mk) slab_sums(&B->gm, k + 1, sk1);
            for (int j = 0; j < mj; j++)
                for (int i = 0; i < mi; i++, c++) {
                    uint8_t m = 0;
                    if (i > 0) m |= 1u << 0;
                    if (i < mi - 1) m |= 1u << 1;
                    if (j > 0) m |= 1u << 2;
                    if (j < mj - 1) m |= 1u << 3;
                    if (k > 0) m |= 1u << 4;
                    if (k < mk - 1) m |= 1u << 5;
                    o->nbm[B->off + c] = m;
                    uint8_t fl = 0;
                    const size_t cs = (size_t)i + (size_t)mi * (size_t)j; /* the cell in its slab */
                    const double *sa = sk + 3 * cs;
                    const size_t base = (size_t)i + B->gm.stride[1] * (size_t)j + B->gm.stride[2] * (size_t)k;
                    for (int a = 0; a < 3; a++)
                        if ((m >> (2 * a + 1)) & 1u) { /* the upper neighbour exists */
                            const double *sb = a == 0 ? sa + 3 : a == 1 ? sk + 3 * (cs + (size_t)mi) : sk1 + 3 * cs;
                            if (face_flip_sums(&B->gm, base, a, sa, sb)) fl |= (uint8_t)(1u << a);
                        }
                    o->flip[B->off + c] = fl;
                }
        }
    }
    free(sums);
    /* MBV2: the links of the full interfaces, the first per block face */
    const size_t nif = cvr_multiblock_num_interfaces(mb);
    for (size_t i = 0; i < nif; i++) {
        cvr_mb_interface it;
        if (cvr_multiblock_interface(mb, i, &it) != CVR_OK || it.matched != it.points) continue;
        mb_block *A = &o->b[it.block_a], *B = &o->b[it.block_b];
        if (A->link[it.face_a].to >= 0 || B->link[it.face_b].to >= 0) continue;
        if (it.block_a == it.block_b && it.face_a == it.face_b) continue;
        if (A->g->ncells == 0 || B->g->ncells == 0) continue;
        const int a_evals = (it.face_a & 1) || !(it.face_b & 1); /* MBV3 */
        if (!set_link(A, &it, A->g, B->g, 0, a_evals)) continue;
        if (!set_link(B, &it, A->g, B->g, 1, !a_evals)) {
            A->link[it.face_a].to = -1;
            continue;
        }
        int ra = uf_find(parent, it.block_a), rb = uf_find(parent, it.block_b);
        if (ra != rb) parent[ra > rb ? ra : rb] = ra < rb ? ra : rb;
    }
    /* MBV5: components numbered in order of their lowest block */
    int ncomp = 0;
    for (int b = 0; b < nb; b++) {
        int r = uf_find(parent, b);
        if (r == b) o->b[b].comp = ncomp++;
        else o->b[b].comp = o->b[r].comp;
    }
    free(parent);
    o->ncomp = ncomp;
    const size_t ncc = (size_t)ncomp;
    o->comp_rank = malloc(ncc * sizeof *o->comp_rank);
    o->comp_order = malloc(ncc * sizeof *o->comp_order);
    o->comp_best = malloc(ncc * sizeof *o->comp_best);
    o->comp_left = malloc(ncc * sizeof *o->comp_left);
    o->clo = malloc(3 * ncc * sizeof *o->clo);
    o->chi = malloc(3 * ncc * sizeof *o->chi);
    o->ckey_c = malloc(ncc * sizeof *o->ckey_c);
    o->wait = malloc(ncc * sizeof *o->wait);
    o->before = malloc(ncomp > 1 ? ncc * ncc : 1);
    o->done = malloc(ncc);
    if (!o->comp_rank || !o->comp_order || !o->comp_best || !o->comp_left || !o->clo || !o->chi || !o->ckey_c ||
        !o->wait || !o->before || !o->done) {
        cvr_mb_order_destroy(o);
        return cvr__error(ctx, CVR_ERR_NOMEM, "multi-block order: out of memory for %d components", ncomp);
    }
    for (int c = 0; c < ncomp; c++) {
        int first = 1;
        for (int b = 0; b < nb; b++) {
            if (o->b[b].comp != c) continue;
            const cvr_grid *g = o->b[b].g;
            for (int a = 0; a < 3; a++) {
                if (first || g->lo[a] < o->clo[3 * c + a]) o->clo[3 * c + a] = g->lo[a];
                if (first || g->hi[a] > o->chi[3 * c + a]) o->chi[3 * c + a] = g->hi[a];
            }
            first = 0;
        }
    }
    *out = o;
    return CVR_OK;
}

const uint32_t *cvr_mb_order_cells(const cvr_mb_order *o, size_t *count)
{
    if (count) *count = o ? o->count : 0;
    return o ? o->out : NULL;
}

size_t cvr_mb_order_cycles(const cvr_mb_order *o) { return o ? o->ncycles : 0; }

size_t cvr_mb_order_components(const cvr_mb_order *o) { return o ? (size_t)o->ncomp : 0; }

/* The block of global cell g (binary search over the offsets). */
static int block_of(const cvr_mb_order *o, size_t g)
{
    int lo = 0, hi = o->nb - 1;
    while (lo < hi) {
        int mid = lo + (hi - lo + 1) / 2;
        if (o->b[mid].off <= g) lo = mid;
        else hi = mid - 1;
    }
    return lo;
}

/* ---- per view ---- */

/* O5 per point and per cell; the start cell of each component (largest key, lowest id on ties)
 * and its eligible cells. */
static void keys(cvr_mb_order *o, const cvr_camera *cam)
{
    const double *e = cam->eye, *bk = cam->back;
    for (int c = 0; c < o->ncomp; c++) o->comp_best[c] = SIZE_MAX, o->comp_left[c] = 0;
    for (int b = 0; b < o->nb; b++) {
        const mb_block *B = &o->b[b];
        const double *x = B->gm.xyz;
        double *pk0 = o->pkey + B->poff;
        for (size_t p = 0; p < B->gm.npts; p++) {
            const double *q = x + 3 * p;
            if (!cam->perspective) {
                pk0[p] = -((q[0] - e[0]) * bk[0] + (q[1] - e[1]) * bk[1] + (q[2] - e[2]) * bk[2]);
            } else {
                double dx = q[0] - e[0], dy = q[1] - e[1], dz = q[2] - e[2];
                pk0[p] = dx * dx + dy * dy + dz * dz;
            }
        }
        const cvr__order_geom *gm = &B->gm;
        const size_t s1 = gm->stride[1], s2 = gm->stride[2];
        size_t *best = &o->comp_best[B->comp];
        size_t c = B->off;
        for (int k = 0; k < gm->nk - 1; k++)
            for (int j = 0; j < gm->nj - 1; j++) {
                size_t pb = s1 * (size_t)j + s2 * (size_t)k;
                for (int i = 0; i < gm->ni - 1; i++, c++, pb++) {
                    if (o->state[c] == S_SKIP) continue;
                    const double *pk = pk0 + pb;
                    double m = pk[0];
                    if (pk[1] > m) m = pk[1];
                    if (pk[s1] > m) m = pk[s1];
                    if (pk[s1 + 1] > m) m = pk[s1 + 1];
                    if (pk[s2] > m) m = pk[s2];
                    if (pk[s2 + 1] > m) m = pk[s2 + 1];
                    if (pk[s2 + s1] > m) m = pk[s2 + s1];
                    if (pk[s2 + s1 + 1] > m) m = pk[s2 + s1 + 1];
                    o->ckey[c] = m;
                    o->comp_left[B->comp]++;
                    if (*best == SIZE_MAX || m > o->ckey[*best]) *best = c;
                }
            }
    }
}

/* MBV5: the components back to front (MBO1-MBO4 on the components' boxes). */
static double centre_depth(const cvr_camera *cam, const double lo[3], const double hi[3])
{
    double c[3], e[3];
    for (int a = 0; a < 3; a++) c[a] = 0.5 * (lo[a] + hi[a]);
    cvr_camera_to_eye(cam, c, e);
    return -e[2];
}

static int separated(const cvr_camera *cam, const double alo[3], const double ahi[3], const double blo[3],
                     const double bhi[3])
{
    for (int x = 0; x < 3; x++) {
        int a_low;
        double s;
        if (ahi[x] <= blo[x]) a_low = 1, s = ahi[x];
        else if (bhi[x] <= alo[x]) a_low = 0, s = bhi[x];
        else continue;
        int low_nearer;
        if (cam->perspective) {
            if (cam->eye[x] == s) continue;
            low_nearer = cam->eye[x] < s;
        } else {
            double d = -cam->back[x];
            if (d == 0.0) continue;
            low_nearer = d > 0.0;
        }
        return (a_low == low_nearer) ? -1 : 1;
    }
    return 0;
}

static void component_order(cvr_mb_order *o, const cvr_camera *cam)
{
    const int n = o->ncomp;
    const size_t nn = (size_t)n;
    o->comp_cycles = 0;
    if (n <= 1) {
        o->comp_order[0] = 0;
        o->comp_rank[0] = 0;
        return;
    }
    memset(o->before, 0, nn * nn);
    memset(o->done, 0, nn);
    for (int c = 0; c < n; c++) {
        o->wait[c] = 0;
        o->ckey_c[c] = centre_depth(cam, o->clo + 3 * c, o->chi + 3 * c);
    }
    for (int a = 0; a < n; a++)
        for (int b = a + 1; b < n; b++) {
            int r = separated(cam, o->clo + 3 * a, o->chi + 3 * a, o->clo + 3 * b, o->chi + 3 * b);
            if (r > 0) o->before[(size_t)a * nn + (size_t)b] = 1, o->wait[b]++;
            else if (r < 0) o->before[(size_t)b * nn + (size_t)a] = 1, o->wait[a]++;
        }
    for (int k = 0; k < n; k++) {
        int best = -1, best_free = -1;
        for (int c = 0; c < n; c++) {
            if (o->done[c]) continue;
            if (best < 0 || o->ckey_c[c] > o->ckey_c[best]) best = c;
            if (o->wait[c] == 0 && (best_free < 0 || o->ckey_c[c] > o->ckey_c[best_free])) best_free = c;
        }
        if (best_free < 0) o->comp_cycles++, best_free = best;
        o->comp_order[k] = best_free;
        o->comp_rank[best_free] = k;
        o->done[best_free] = 1;
        for (int c = 0; c < n; c++)
            if (o->before[(size_t)best_free * nn + (size_t)c]) o->wait[c]--;
    }
}

static int side_within(cvr_mb_order *o, const mb_block *B, const cvr_camera *cam, size_t lower_g, size_t lbase, int axis)
{
    int8_t *fc = &o->face[3 * lower_g + (size_t)axis];
    if (*fc == FACE_UNKNOWN)
        *fc = (int8_t)cvr__order_face_side(&B->gm, cam, lbase, axis, (o->flip[lower_g] >> axis) & 1u);
    return *fc;
}

/* O6, O7 over the union (MBV2-MBV4): the depth-first search from global cell `start` of block sb. */
static void dfs(cvr_mb_order *o, const cvr_camera *cam, size_t start, int sb, size_t *qtail)
{
    uint8_t *state = o->state;
    size_t sp;
    o->st_cell[0] = (uint32_t)start;
    o->st_blk[0] = (uint16_t)sb;
    o->st_face[0] = 0;
    o->st_base[0] = cvr__order_cell_base(&o->b[sb].gm, start - o->b[sb].off);
    state[start] = S_GREY;
    sp = 1;
    while (sp > 0) {
        const size_t g = o->st_cell[sp - 1], base = o->st_base[sp - 1];
        const int bi = o->st_blk[sp - 1];
        const mb_block *B = &o->b[bi];
        const cvr__order_geom *gm = &B->gm;
        const size_t c = g - B->off;
        int f = o->st_face[sp - 1];
        const uint8_t nbm = o->nbm[g];
        int pushed = 0;
        for (; f < 6; f++) {
            const int axis = f >> 1;
            size_t n, nbase;
            int nbi, side;
            if ((nbm >> f) & 1u) {
                nbi = bi;
                if (f & 1) {
                    n = g + gm->cstride[axis];
                    nbase = base + gm->stride[axis];
                    if (state[n] >= S_DONE) continue;
                    side = side_within(o, B, cam, g, base, axis);
                } else {
                    n = g - gm->cstride[axis];
                    nbase = base - gm->stride[axis];
                    if (state[n] >= S_DONE) continue;
                    side = -side_within(o, B, cam, n, nbase, axis);
                }
            } else if (B->link[f].to >= 0) { /* MBV2: across an interface */
                const mb_link *L = &B->link[f];
                const mb_block *N = &o->b[L->to];
                const size_t m0 = gm->cstride[1], m1 = (size_t)(gm->nj - 1);
                const size_t cc[3] = {c % m0, (c / m0) % m1, (c / m0) / m1};
                int a0, a1;
                cvr__mb_face_axes(f, &a0, &a1);
                const ptrdiff_t t = L->tbase + (ptrdiff_t)cc[a0] * L->du + (ptrdiff_t)cc[a1] * L->dv;
                nbi = L->to;
                n = N->off + (size_t)t;
                if (n == g || state[n] >= S_DONE) continue;
                nbase = cvr__order_cell_base(&N->gm, (size_t)t);
                side = L->eval_here ? cross_side(B, c, f, N, (size_t)t, cam)
                                    : -cross_side(N, (size_t)t, L->to_face, B, c, cam); /* MBV3 */
            } else {
                continue;
            }
            /* side > 0: n immediately occludes g */
            const uint8_t s = state[n];
            if (s == S_GREY) {
                if (side < 0) o->ncycles++; /* O7 */
                continue;
            }
            if (side >= 0) { /* O6: uphill or unconstrained */
                if (s == S_NEW) {
                    state[n] = S_QUEUED;
                    o->qblk[*qtail] = (uint16_t)nbi;
                    o->queue[(*qtail)++] = (uint32_t)n;
                }
                continue;
            }
            o->st_face[sp - 1] = (uint8_t)(f + 1);
            o->st_cell[sp] = (uint32_t)n;
            o->st_blk[sp] = (uint16_t)nbi;
            o->st_face[sp] = 0;
            o->st_base[sp] = nbase;
            state[n] = S_GREY;
            sp++;
            pushed = 1;
            break;
        }
        if (pushed) continue;
        state[g] = S_DONE;
        o->out[o->count++] = (uint32_t)g;
        o->comp_left[B->comp]--;
        sp--;
    }
}

static void order_bfsdfs(cvr_mb_order *o, const cvr_camera *cam)
{
    memset(o->face, FACE_UNKNOWN, 3 * o->ncells);
    keys(o, cam);
    component_order(o, cam);
    int sorted = 0;
    size_t cursor = 0, nsorted = 0;
    for (int k = 0; k < o->ncomp; k++) {
        const int comp = o->comp_order[k];
        size_t start = o->comp_best[comp];
        if (start == SIZE_MAX) continue; /* no eligible cell */
        size_t head = 0, tail = 0;
        o->queue[tail] = (uint32_t)start;
        o->qblk[tail++] = (uint16_t)block_of(o, start);
        o->state[start] = S_QUEUED;
        for (;;) {
            while (head < tail) {
                size_t c = o->queue[head];
                int cb = o->qblk[head++];
                if (o->state[c] != S_QUEUED) continue;
                dfs(o, cam, c, cb, &tail);
            }
            if (o->comp_left[comp] == 0) break;
            /* O8 within the component: the farthest remaining cell. The list is sorted once, by
             * key (farthest first, stable in global id) and then stably by component rank. */
            if (!sorted) {
                for (size_t c = 0; c < o->ncells; c++)
                    if (o->state[c] == S_NEW) {
                        o->rk[nsorted] = cvr__order_key_bits(-o->ckey[c]);
                        o->ri[nsorted++] = (uint32_t)c;
                    }
                cvr__order_radix_sort(o->rk, o->ri, o->rk2, o->ri2, nsorted);
                if (o->ncomp > 1) {
                    for (size_t i = 0; i < nsorted; i++)
                        o->rk[i] = (uint64_t)o->comp_rank[o->b[block_of(o, o->ri[i])].comp];
                    /* stable: the key order kept within a component */
                    cvr__order_radix_sort(o->rk, o->ri, o->rk2, o->ri2, nsorted);
                }
                sorted = 1;
            }
            while (cursor < nsorted && o->state[o->ri[cursor]] != S_NEW) cursor++;
            if (cursor >= nsorted) break; /* cannot happen: comp_left counts S_NEW cells */
            const size_t c = o->ri[cursor];
            head = tail = 0;
            o->queue[tail] = (uint32_t)c;
            o->qblk[tail++] = (uint16_t)block_of(o, c);
            o->state[c] = S_QUEUED;
        }
    }
}

/* MBV6: O9 over every block. */
static void order_centroid(cvr_mb_order *o, const cvr_camera *cam)
{
    size_t n = 0;
    for (int b = 0; b < o->nb; b++) {
        const size_t off = o->b[b].off;
        n += cvr__order_centroid_keys(&o->b[b].gm, cam, o->state + off, S_SKIP, off, o->rk + n, o->ri + n);
    }
    cvr__order_radix_sort(o->rk, o->ri, o->rk2, o->ri2, n);
    memcpy(o->out, o->ri, n * sizeof *o->out);
    o->count = n;
}

cvr_status cvr_mb_order_compute(cvr_mb_order *o, const cvr_camera *cam, cvr_order_method method)
{
    if (!o) return CVR_ERR_ARG;
    if (!cam) return cvr__error(o->ctx, CVR_ERR_ARG, "multi-block order: NULL camera");
    if (method != CVR_ORDER_BFSDFS && method != CVR_ORDER_CENTROID)
        return cvr__error(o->ctx, CVR_ERR_ARG, "multi-block order: unknown method %d", (int)method);
    o->count = 0;
    o->ncycles = 0;
    for (int b = 0; b < o->nb; b++) {
        const uint8_t *blank = o->b[b].g->cell_blank;
        uint8_t *st = o->state + o->b[b].off;
        for (size_t c = 0; c < o->b[b].g->ncells; c++) st[c] = blank[c] ? S_SKIP : S_NEW;
    }
    if (method == CVR_ORDER_BFSDFS) order_bfsdfs(o, cam);
    else order_centroid(o, cam);
    return CVR_OK;
}
