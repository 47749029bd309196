/* mb_parity.c — tetra over a multi-block grid (issue 31): each block's parity offset of the
 * 5-tetrahedron split (T2 of method_tetra.c), so that neighbouring blocks cut their shared faces
 * along the same diagonals, as the one grid does.
 *
 * MBO10 Tetra splits cell (i, j, k) of block b by the parity (i + j + k + p_b) mod 2 (H12,
 *      renderer_hooks.h); the split's face diagonals join the points of class 0, a point's class
 *      being (i + j + k + p_b) mod 2 in its block's indexing, so the split conforms across an
 *      interface exactly when every shared point has the same class on both sides. Point-matched
 *      faces map lattice to lattice (MB2), so the class difference is constant over the face and
 *      point (0, 0) of face F decides: at (i_a, j_a, k_a) in block a and, through the
 *      orientation (MB2's map), at (i_b, j_b, k_b) in block b, the interface needs
 *      p_b = p_a + (i_a + j_a + k_a) + (i_b + j_b + k_b) mod 2. The p are assigned over the
 *      blocks joined by full interfaces (both blocks with cells; every full interface in
 *      cvr_multiblock_find_interfaces' list, faces joined to themselves too) as a spanning forest:
 *      the interfaces taken in order of their gap block_b - block_a (then list order), each one
 *      that joins two components fixing their relative parity (a union-find that keeps each
 *      block's parity relative to its component's root); the lowest-numbered block of each
 *      component gets p = 0. Blocks numbered in the order a grid was cut (each after the one it
 *      abuts) are thus joined through their cuts before a seam that closes the ring. Then every
 *      full interface is checked; those whose constraint fails (a cycle of interfaces with an odd
 *      sum, a block joined to itself, as an O-grid's seam with an odd number of cells around:
 *      the LOx post's 75) are counted nonconforming and keep the spanning forest's assignment:
 *      the two sides' diagonals cross there, a crack the tetra image shows as
 *      the two decompositions' difference. A grid split at any indices into point-matched blocks
 *      gets p_b = (i0 + j0 + k0) mod 2 of block b's origin (i0, j0, k0) in the grid, relative to
 *      block 0's: with block 0 at the grid's origin, every cell is split as in the one grid. */
#include "mb_parity.h"
#include "core/ctx_internal.h"
#include "grid/grid_internal.h"
#include "order/mb_face_map.h"
#include <stddef.h>
#include <stdlib.h>

/* The index sum i + j + k, mod 2, of point (u, v) of face f of g (MB2's face view). */
static int face_point_class(const cvr_grid *g, int f, ptrdiff_t u, ptrdiff_t v)
{
    const ptrdiff_t n[3] = {g->ni, g->nj, g->nk};
    ptrdiff_t c[3];
    cvr__mb_face_ijk(f, n, u, v, c);
    return (int)((c[0] + c[1] + c[2]) & 1);
}

/* MBO10: the class difference the interface needs, (sum_a + sum_b) mod 2 at F's point (0, 0). */
static int needed(const cvr_multiblock *mb, const cvr_mb_interface *it)
{
    const cvr_grid *A = cvr_multiblock_block(mb, it->block_a), *B = cvr_multiblock_block(mb, it->block_b);
    const ptrdiff_t nb[3] = {B->ni, B->nj, B->nk};
    int b0, b1;
    cvr__mb_face_axes(it->face_b, &b0, &b1);
    ptrdiff_t x, y; /* MB2's map of F's point (0, 0) onto G, in G's point counts */
    cvr__mb_face_pos(it->orientation, 0, nb[b0], nb[b1], 0, 0, &x, &y);
    return face_point_class(A, it->face_a, 0, 0) ^ face_point_class(B, it->face_b, x, y);
}

static int usable(const cvr_multiblock *mb, const cvr_mb_interface *it)
{
    return it->matched == it->points && cvr_multiblock_block(mb, it->block_a)->ncells > 0 &&
           cvr_multiblock_block(mb, it->block_b)->ncells > 0;
}

/* Union-find with parities: up[b] the parent, rel[b] b's parity relative to its parent. */
static int find_root(int *up, uint8_t *rel, int b, uint8_t *p)
{
    uint8_t acc = 0;
    int r = b;
    while (up[r] != r) {
        acc ^= rel[r];
        r = up[r];
    }
    /* path compression: each block on the path points at the root with its whole relation */
    uint8_t left = acc;
    while (up[b] != b) {
        const int next = up[b];
        const uint8_t here = rel[b];
        up[b] = r;
        rel[b] = left;
        left ^= here;
        b = next;
    }
    *p = acc;
    return r;
}

typedef struct gap_key {
    int gap;
    size_t i;
} gap_key;

static int by_gap(const void *x, const void *y)
{
    const gap_key *a = x, *b = y;
    if (a->gap != b->gap) return a->gap < b->gap ? -1 : 1;
    return a->i < b->i ? -1 : a->i > b->i;
}

cvr_status cvr__mb_tet_parity(cvr_ctx *ctx, const cvr_multiblock *mb, uint8_t *parity, size_t *nonconforming)
{
    const int nb = cvr_multiblock_num_blocks(mb);
    const size_t nif = cvr_multiblock_num_interfaces(mb);
    *nonconforming = 0;
    for (int b = 0; b < nb; b++) parity[b] = 0;
    if (nb < 1) return CVR_OK;
    int *up = malloc((size_t)nb * sizeof *up);
    uint8_t *rel = calloc((size_t)nb, 1);
    gap_key *keys = malloc((nif ? nif : 1) * sizeof *keys);
    if (!up || !rel || !keys) {
        free(up);
        free(rel);
        free(keys);
        return cvr__error(ctx, CVR_ERR_NOMEM, "multi-block tetra: out of memory for the parities of %d blocks", nb);
    }
    for (int b = 0; b < nb; b++) up[b] = b;
    size_t nk = 0;
    for (size_t i = 0; i < nif; i++) {
        cvr_mb_interface it;
        if (cvr_multiblock_interface(mb, i, &it) != CVR_OK || !usable(mb, &it)) continue;
        keys[nk].gap = it.block_b - it.block_a;
        keys[nk++].i = i;
    }
    qsort(keys, nk, sizeof *keys, by_gap);
    for (size_t k = 0; k < nk; k++) {
        cvr_mb_interface it;
        (void)cvr_multiblock_interface(mb, keys[k].i, &it);
        uint8_t pa, pb;
        const int ra = find_root(up, rel, it.block_a, &pa), rb = find_root(up, rel, it.block_b, &pb);
        if (ra == rb) continue; /* already joined: checked below */
        /* p_b = p_a ^ needed, with p_x = p_root(x) ^ rel(x): the relation of rb below ra */
        const int lo = ra < rb ? ra : rb, hi = ra < rb ? rb : ra;
        up[hi] = lo;
        rel[hi] = (uint8_t)((pa ^ pb ^ needed(mb, &it)) & 1);
    }
    /* each component's lowest-numbered block gets p = 0: the root is its lowest block (a union
     * always hangs the higher root below the lower), and p_b = relation of b to its root */
    for (int b = 0; b < nb; b++) {
        uint8_t pb;
        (void)find_root(up, rel, b, &pb);
        parity[b] = pb;
    }
    for (size_t i = 0; i < nif; i++) {
        cvr_mb_interface it;
        if (cvr_multiblock_interface(mb, i, &it) != CVR_OK || !usable(mb, &it)) continue;
        if ((parity[it.block_a] ^ parity[it.block_b]) != needed(mb, &it)) (*nonconforming)++;
    }
    free(up);
    free(rel);
    free(keys);
    return CVR_OK;
}
