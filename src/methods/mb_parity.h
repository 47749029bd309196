/* mb_parity.h — tetra over a multi-block grid (mb_parity.c, rule MBO10): each block's parity
 * offset of the 5-tetrahedron split, so the split conforms across the full interfaces. */
#ifndef CVR_MB_PARITY_H
#define CVR_MB_PARITY_H
#include "cvr/multiblock.h"
#include <stdint.h>

/* MBO10: parity[b] in {0, 1} for every block b of mb (the caller's array of
 * cvr_multiblock_num_blocks(mb) bytes) and *nonconforming, the full interfaces across which the
 * split still does not conform. The interfaces must have been found (cvr_mb_order_create does).
 * CVR_ERR_NOMEM. */
cvr_status cvr__mb_tet_parity(cvr_ctx *ctx, const cvr_multiblock *mb, uint8_t *parity, size_t *nonconforming);
#endif
