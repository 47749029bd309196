/* order_verify.c — checks a back-to-front cell order against every shared face of the grid
 * (paper section 3.1: no earlier cell may occlude a later one). Uses the same face test as
 * the order itself (order_internal.h), so BFS+DFS without cycles always verifies clean.
 * Omits occlusion between cells that share no face (gaps in nonconvex grids).
 *
 * Rules: OV1 a face is checked when both cells are unblanked and both are in the order;
 * OV2 it is violated when the occluding cell (O4 side) comes first; faces with side 0
 * (edge-on) are checked and never violated. */
#include "cvr/order.h"
#include "core/ctx_internal.h"
#include "grid/grid_internal.h"
#include "order_internal.h"
#include <stdlib.h>

cvr_status cvr_order_verify(cvr_ctx *ctx, const cvr_grid *g, const cvr_camera *cam, const uint32_t *cells,
                            size_t count, size_t *violations, size_t *faces_checked)
{
    if (violations) *violations = 0;
    if (faces_checked) *faces_checked = 0;
    if (!g || !cam || (!cells && count > 0)) return cvr__error(ctx, CVR_ERR_ARG, "order verify: NULL argument");
    if (!g->finalized || !g->cell_blank) return cvr__error(ctx, CVR_ERR_STATE, "order verify: grid is not finalized");
    size_t nc = g->ncells;
    if (count > nc) return cvr__error(ctx, CVR_ERR_ARG, "order verify: %zu cells in an order of a %zu-cell grid", count, nc);
    uint32_t *pos = malloc((nc ? nc : 1) * sizeof *pos);
    if (!pos) return cvr__error(ctx, CVR_ERR_NOMEM, "order verify: out of memory");
    for (size_t c = 0; c < nc; c++) pos[c] = UINT32_MAX;
    for (size_t t = 0; t < count; t++) {
        uint32_t c = cells[t];
        if (c >= nc) {
            free(pos);
            return cvr__error(ctx, CVR_ERR_ARG, "order verify: entry %zu is cell %u, outside the grid's %zu cells", t,
                              (unsigned)c, nc);
        }
        if (pos[c] != UINT32_MAX) {
            unsigned first = (unsigned)pos[c];
            free(pos);
            return cvr__error(ctx, CVR_ERR_ARG, "order verify: cell %u appears twice (entries %u and %zu)", (unsigned)c,
                              first, t);
        }
        pos[c] = (uint32_t)t;
    }
    cvr__order_geom gm;
    cvr__order_geom_init(&gm, g->xyz, g->ni, g->nj, g->nk);
    const uint8_t *blank = g->cell_blank;
    size_t viol = 0, checked = 0, c = 0;
    int mi = g->ni - 1, mj = g->nj - 1, mk = g->nk - 1;
    for (int k = 0; k < mk; k++)
        for (int j = 0; j < mj; j++)
            for (int i = 0; i < mi; i++, c++) {
                if (pos[c] == UINT32_MAX || blank[c]) continue;
                size_t base = (size_t)i + gm.stride[1] * (size_t)j + gm.stride[2] * (size_t)k;
                int room[3] = {i < mi - 1, j < mj - 1, k < mk - 1};
                for (int a = 0; a < 3; a++) {
                    if (!room[a]) continue;
                    size_t n = c + gm.cstride[a];
                    if (pos[n] == UINT32_MAX || blank[n]) continue; /* OV1 */
                    checked++;
                    int side = cvr__order_face_side(&gm, cam, base, a, cvr__order_face_flip(&gm, c, a));
                    /* OV2: side > 0: n occludes c, so c must come first */
                    if ((side > 0 && pos[n] < pos[c]) || (side < 0 && pos[c] < pos[n])) viol++;
                }
            }
    free(pos);
    if (violations) *violations = viol;
    if (faces_checked) *faces_checked = checked;
    return CVR_OK;
}
