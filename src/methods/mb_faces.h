/* mb_faces.h — depthless over a multi-block grid (mb_faces.c, rule MBO8): the faces of the full
 * point-matched interfaces drawn once, by one side. */
#ifndef CVR_MB_FACES_H
#define CVR_MB_FACES_H
#include "cvr/multiblock.h"
#include <stdint.h>

/* MBO8: with every block's renderer r[0 .. n) in an open draw in runs of depthless (H8), give
 * each the faces it must not draw (H10), one mask byte per cell of every block in *masks (global
 * cell ids, MBV1; NULL when no full interface joins a block face: nothing set). The caller frees
 * *masks after the draws end. The interfaces must have been found (cvr_mb_order_create does).
 * CVR_ERR_NOMEM; H10's errors. */
cvr_status cvr__mb_shared_faces(cvr_ctx *ctx, const cvr_multiblock *mb, cvr_renderer *const *r, uint8_t **masks);
#endif
