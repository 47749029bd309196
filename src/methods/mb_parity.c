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
 *      p_b = p_a + (i_a + j_a + k_a) + (i_b + j_b + k_b) mod 2. The p are assigned by a BFS over
 *      the blocks joined by full interfaces (both blocks with cells; every full interface in
 *      cvr_multiblock_find_interfaces' list, faces joined to themselves too): block 0, then
 *      each further unassigned block in number order, starts a component with p = 0; a block
 *      taken from the queue assigns, through its interfaces in list order, every unassigned
 *      block across them and queues it. Then every full interface is checked; those whose
 *      constraint fails (a cycle of interfaces with an odd sum, a block joined to itself, as an
 *      O-grid's seam with an odd number of cells around) are counted nonconforming and keep the
 *      first assignment: the two sides' diagonals cross there, a crack the tetra image shows as
 *      the two decompositions' difference. A grid split at any indices into point-matched blocks
 *      gets p_b = (i0 + j0 + k0) mod 2 of block b's origin (i0, j0, k0) in the grid, relative to
 *      block 0's: with block 0 at the grid's origin, every cell is split as in the one grid. */
#include "mb_parity.h"
#include "core/ctx_internal.h"
#include "grid/grid_internal.h"
#include <stdlib.h>

/* The index sum i + j + k, mod 2, of point (u, v) of face f of g (u along the lower of f's two
 * other axes, MB2's face view). */
static int face_point_class(const cvr_grid *g, int f, int u, int v)
{
    const int n[3] = {g->ni, g->nj, g->nk};
    int ax = f >> 1, a0 = ax == 0 ? 1 : 0, a1 = ax == 2 ? 1 : 2, c[3];
    c[ax] = (f & 1) ? n[ax] - 1 : 0;
    c[a0] = u;
    c[a1] = v;
    return (c[0] + c[1] + c[2]) & 1;
}

/* MBO10: the class difference the interface needs, (sum_a + sum_b) mod 2 at F's point (0, 0). */
static int needed(const cvr_multiblock *mb, const cvr_mb_interface *it)
{
    const cvr_grid *A = cvr_multiblock_block(mb, it->block_a), *B = cvr_multiblock_block(mb, it->block_b);
    const int nb[3] = {B->ni, B->nj, B->nk}, axb = it->face_b >> 1;
    const int b0 = axb == 0 ? 1 : 0, b1 = axb == 2 ? 1 : 2;
    /* MB2's map of F's point (u, v) = (0, 0) onto G: swapped with bit 0 (still (0, 0)), the first
     * reversed with bit 1 (n - 1 - 0), the second with bit 2; n: G's point counts along its axes */
    const int x = (it->orientation & 2) ? nb[b0] - 1 : 0, y = (it->orientation & 4) ? nb[b1] - 1 : 0;
    return face_point_class(A, it->face_a, 0, 0) ^ face_point_class(B, it->face_b, x, y);
}

static int usable(const cvr_multiblock *mb, const cvr_mb_interface *it)
{
    return it->matched == it->points && cvr_multiblock_block(mb, it->block_a)->ncells > 0 &&
           cvr_multiblock_block(mb, it->block_b)->ncells > 0;
}

cvr_status cvr__mb_tet_parity(cvr_ctx *ctx, const cvr_multiblock *mb, uint8_t *parity, size_t *nonconforming)
{
    const int nb = cvr_multiblock_num_blocks(mb);
    const size_t nif = cvr_multiblock_num_interfaces(mb);
    *nonconforming = 0;
    for (int b = 0; b < nb; b++) parity[b] = 0;
    if (nb < 1) return CVR_OK;
    uint8_t *set = calloc((size_t)nb, 1);
    int *queue = malloc((size_t)nb * sizeof *queue);
    if (!set || !queue) {
        free(set);
        free(queue);
        return cvr__error(ctx, CVR_ERR_NOMEM, "multi-block tetra: out of memory for the parities of %d blocks", nb);
    }
    for (int s0 = 0; s0 < nb; s0++) {
        if (set[s0]) continue;
        int head = 0, tail = 0;
        set[s0] = 1; /* a component's first block: p = 0 */
        queue[tail++] = s0;
        while (head < tail) {
            const int a = queue[head++];
            for (size_t i = 0; i < nif; i++) {
                cvr_mb_interface it;
                if (cvr_multiblock_interface(mb, i, &it) != CVR_OK || !usable(mb, &it)) continue;
                if (it.block_a != a && it.block_b != a) continue;
                const int o = it.block_a == a ? it.block_b : it.block_a;
                if (set[o]) continue;
                parity[o] = (uint8_t)((parity[a] ^ needed(mb, &it)) & 1);
                set[o] = 1;
                queue[tail++] = o;
            }
        }
    }
    for (size_t i = 0; i < nif; i++) {
        cvr_mb_interface it;
        if (cvr_multiblock_interface(mb, i, &it) != CVR_OK || !usable(mb, &it)) continue;
        if ((parity[it.block_a] ^ parity[it.block_b]) != needed(mb, &it)) (*nonconforming)++;
    }
    free(set);
    free(queue);
    return CVR_OK;
}
