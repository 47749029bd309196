/* mb_cells.h — the library's side of the multi-block cell record (mb_cells.c; cvr/multiblock.h):
 * the multi-block draw appends each run's cells to a cvr_mb_cells. */
#ifndef CVR_MB_CELLS_H
#define CVR_MB_CELLS_H
#include "cvr/multiblock.h"

/* MC2: append the cells block `block` (its cells numbered from `offset` in the global ids) drew
 * in primitives p0 .. p1 - 1 of its renderer's last draw (MS7 recording on), that draw being the
 * run of the order across blocks that starts at position q0. CVR_ERR_NOMEM (c's ctx). */
cvr_status cvr__mb_cells_add_run(cvr_mb_cells *c, int block, size_t offset, const cvr_renderer *r, uint64_t p0,
                                 uint64_t p1, uint64_t q0);
#endif
