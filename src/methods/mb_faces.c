/* mb_faces.c — depthless over a multi-block grid (issue 31): a face of a full point-matched
 * interface is drawn once, by the side that would own it in the one grid, where each block's
 * renderer would otherwise draw it as a boundary face of its own (D3 of method_depthless.c).
 *
 * MBO8 The interfaces are those the order across blocks joins (MBV2 of
 *      src/order/order_multiblock.c): full ones, the first per block face in
 *      cvr_multiblock_find_interfaces' list, none of a face with itself, both blocks with cells,
 *      every face cell landing inside the other block. Through interface (a, F, b, G, o) cell X
 *      of block a at face-cell position (u, v) of F shares its face F with cell Y of block b
 *      next to G at MBV2's map of (u, v). The owner of the shared face is the cell for which it
 *      is a - face (F even: X; else G even: Y), as D3 gives an interior face to the cell on its
 *      + side (a grid split along a plane of points: the + block's cell, the one grid's owner);
 *      both + faces or both - faces: X, block a's side. The other cell leaves the face out
 *      (depthless D7, through H10) when the owner is drawn in this draw (H10's ready: in the
 *      order, in front of the near plane), and draws it otherwise, as D3 draws a face bounding
 *      the drawn region. Partial interfaces, later interfaces of an already joined face and a
 *      face joined to itself (a C-grid's cut) join nothing and keep drawing both sides. */
#include "mb_faces.h"
#include "renderer_hooks.h"
#include "core/ctx_internal.h"
#include "grid/grid_internal.h"
#include "order/mb_face_map.h"
#include <stddef.h>
#include <stdlib.h>

cvr_status cvr__mb_shared_faces(cvr_ctx *ctx, const cvr_multiblock *mb, cvr_renderer *const *r, uint8_t **masks)
{
    *masks = NULL;
    const int nb = cvr_multiblock_num_blocks(mb);
    const size_t nif = cvr_multiblock_num_interfaces(mb);
    uint8_t *used = calloc((size_t)nb * 6, 1); /* MBV2: a block face joined already */
    size_t *off = malloc(((size_t)nb + 1) * sizeof *off);
    uint8_t *skip = NULL;
    cvr_status s = CVR_OK;
    if (!used || !off) {
        s = cvr__error(ctx, CVR_ERR_NOMEM, "multi-block depthless: out of memory for %d blocks", nb);
        goto out;
    }
    off[0] = 0;
    for (int b = 0; b < nb; b++) off[b + 1] = off[b] + cvr_multiblock_block(mb, b)->ncells;
    for (size_t i = 0; i < nif; i++) {
        cvr_mb_interface it;
        if (cvr_multiblock_interface(mb, i, &it) != CVR_OK || it.matched != it.points) continue;
        uint8_t *ua = used + 6 * (size_t)it.block_a + (size_t)it.face_a;
        uint8_t *ub = used + 6 * (size_t)it.block_b + (size_t)it.face_b;
        if (*ua || *ub) continue;
        if (it.block_a == it.block_b && it.face_a == it.face_b) continue;
        const cvr_grid *A = cvr_multiblock_block(mb, it.block_a), *B = cvr_multiblock_block(mb, it.block_b);
        if (A->ncells == 0 || B->ncells == 0) continue;
        ptrdiff_t t00, du, dv, r00, rdu, rdv;
        if (!cvr__mb_face_map(A, B, &it, 0, &t00, &du, &dv)) continue;
        if (!cvr__mb_face_map(A, B, &it, 1, &r00, &rdu, &rdv)) continue;
        *ua = *ub = 1;
        if (!skip && !(skip = calloc(off[nb] ? off[nb] : 1, 1))) {
            s = cvr__error(ctx, CVR_ERR_NOMEM, "multi-block depthless: out of memory for the faces of %zu cells",
                           off[nb]);
            goto out;
        }
        const int x_owns = !(it.face_a & 1) || (it.face_b & 1); /* MBO8: the - face's side, else a's */
        const ptrdiff_t m[3] = {A->ni - 1, A->nj - 1, A->nk - 1};
        int a0, a1;
        cvr__mb_face_axes(it.face_a, &a0, &a1);
        for (ptrdiff_t v = 0; v < m[a1]; v++)
            for (ptrdiff_t u = 0; u < m[a0]; u++) {
                const uint32_t x = (uint32_t)cvr__mb_face_cell(A, it.face_a, u, v);
                const uint32_t y = (uint32_t)(t00 + u * du + v * dv);
                if (x_owns) {
                    if (cvr__renderer_run_ready(r[it.block_a], x))
                        skip[off[it.block_b] + y] |= (uint8_t)(1u << it.face_b);
                } else if (cvr__renderer_run_ready(r[it.block_b], y)) {
                    skip[off[it.block_a] + x] |= (uint8_t)(1u << it.face_a);
                }
            }
    }
    for (int b = 0; skip && b < nb && s == CVR_OK; b++) s = cvr__renderer_run_skip_faces(r[b], skip + off[b]);
out:
    free(used);
    free(off);
    if (s != CVR_OK && skip) {
        for (int b = 0; b < nb; b++) (void)cvr__renderer_run_skip_faces(r[b], NULL);
        free(skip);
        skip = NULL;
    }
    *masks = skip;
    return s;
}
