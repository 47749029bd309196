/* mb_cells.c — which block and cell drew each primitive of a multi-block draw (cvr_mb_cells,
 * cvr/multiblock.h; issue 31): MS7 of the single-grid renderer (cvr_renderer_cell_of_primitive)
 * across the blocks, for `cvr pick` on multi-block input.
 *   MC1 A record is a list of (block, cell, global id, position, first primitive, count), in
 *       drawing order; the raster numbers its primitives in submission order (R24), so the
 *       records' primitive ranges ascend and are disjoint: a lookup is a bisection on `first`.
 *   MC2 A run is added after its block's renderer drew it: the renderer's own record (MS7) of
 *       that draw is walked from the run's first primitive to its last, one cell at a time (a
 *       primitive no cell drew, as an exact-alpha pass, is stepped over); the cell's position is
 *       the run's first position plus its place in the run.
 *   MC3 cvr_mb_cells_clear empties the record (a draw clears it first: a record is the last
 *       draw's). */
#include "mb_cells.h"
#include "core/ctx_internal.h"
#include <stdlib.h>
#include <string.h>

struct cvr_mb_cells {
    cvr_ctx *ctx;
    cvr_mb_cell *rec;
    size_t n, cap;
};

cvr_status cvr_mb_cells_create(cvr_ctx *ctx, cvr_mb_cells **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "cvr_mb_cells_create: out is NULL");
    *out = calloc(1, sizeof **out);
    if (!*out) return cvr__error(ctx, CVR_ERR_NOMEM, "out of memory for a multi-block cell record");
    (*out)->ctx = ctx;
    return CVR_OK;
}

void cvr_mb_cells_destroy(cvr_mb_cells *c)
{
    if (!c) return;
    free(c->rec);
    free(c);
}

void cvr_mb_cells_clear(cvr_mb_cells *c) /* MC3 */
{
    if (c) c->n = 0;
}

size_t cvr_mb_cells_count(const cvr_mb_cells *c) { return c ? c->n : 0; }

cvr_status cvr_mb_cells_get(const cvr_mb_cells *c, size_t i, cvr_mb_cell *out)
{
    if (!c || !out || i >= c->n) return CVR_ERR_ARG;
    *out = c->rec[i];
    return CVR_OK;
}

int cvr_mb_cells_of_primitive(const cvr_mb_cells *c, uint64_t primitive, cvr_mb_cell *out) /* MC1 */
{
    if (out) memset(out, 0, sizeof *out);
    if (!c || c->n == 0) return 0;
    size_t lo = 0, hi = c->n; /* the last record with first <= primitive is lo - 1 after the loop */
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (c->rec[mid].first <= primitive) lo = mid + 1;
        else hi = mid;
    }
    if (lo == 0) return 0;
    const cvr_mb_cell *r = &c->rec[lo - 1];
    if (primitive - r->first >= r->count) return 0;
    if (out) *out = *r;
    return 1;
}

cvr_status cvr__mb_cells_add_run(cvr_mb_cells *c, int block, size_t offset, const cvr_renderer *r, uint64_t p0,
                                 uint64_t p1, uint64_t q0) /* MC2 */
{
    if (!c) return CVR_OK;
    for (uint64_t p = p0; p < p1;) {
        cvr_cell_primitives cp;
        if (!cvr_renderer_cell_of_primitive(r, p, &cp)) {
            p++;
            continue;
        }
        if (c->n == c->cap) {
            size_t nc = c->cap ? 2 * c->cap : 256;
            cvr_mb_cell *nr = realloc(c->rec, nc * sizeof *nr);
            if (!nr) return cvr__error(c->ctx, CVR_ERR_NOMEM, "out of memory for the cell record of %zu cells", nc);
            c->rec = nr, c->cap = nc;
        }
        c->rec[c->n++] = (cvr_mb_cell){block, cp.cell, (uint64_t)offset + cp.cell, q0 + cp.position, cp.first, cp.count};
        p = cp.first + cp.count;
    }
    return CVR_OK;
}
