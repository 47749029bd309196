/** @file cvr/restrict.h
 * @brief Restriction and inverse mapping (paper §5): a box that selects the cells whose origins
 * lie in it (the renderer's per-cell selection), the cell origins drawn as points, and the inverse
 * map from a selected cell back to its computational-space location and values.
 * @code{.unparsed}
 * cvr/restrict.h — restriction and inverse mapping (paper §5): a box that selects the cells whose
 * origins lie in it (the renderer's per-cell selection), the cell origins drawn as points, and
 * the inverse map from a selected cell back to its computational-space location and values.
 * @endcode */
#ifndef CVR_RESTRICT_H
#define CVR_RESTRICT_H

#include "cvr/grid.h"
#include "cvr/raster.h"
#include "cvr/status.h"
#include "cvr/transfer.h"
#include "cvr/view.h"
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** S1: the origin of cell (i, j, k) is its grid point (i, j, k) (corner 0). The cells whose
 * origin lies in the closed box [lo, hi] (world coordinates, lo <= hi per axis) and that are
 * not blanked get select[c] = 1, the rest 0; *count (may be NULL) gets their number.
 * CVR_ERR_ARG for NULL arguments, a non-finite bound or lo > hi. */
cvr_status cvr_restrict_box(cvr_ctx *ctx, const cvr_grid *g, const double lo[3], const double hi[3], uint8_t *select,
                            size_t *count);

/** S2: the inverse map of cell c: its computational indices, origin (world) and the scalar at the
 * origin and over its 8 corners (min, max). */
typedef struct cvr_cell_info {
    /** @{ */
    int i, j, k;          /**< the cell's computational indices */
    /** @} */
    double origin[3];     /**< its origin, grid point (i, j, k), in world coordinates */
    double value, vmin, vmax;
} cvr_cell_info;
/** @var cvr_cell_info::value
 * The scalar at the origin. */
/** @var cvr_cell_info::vmin
 * The smallest scalar over the cell's 8 corners. */
/** @var cvr_cell_info::vmax
 * The largest scalar over the cell's 8 corners. */
/** The inverse map of `cell` into *out (zeroed for a NULL grid or a cell out of range). */
void cvr_cell_info_get(const cvr_grid *g, size_t cell, cvr_cell_info *out);

/** S3: the origins of the selected cells (all when select is NULL) as points (raster R19), colour
 * the transfer function's at the origin's value, alpha 1, drawn over what is in the framebuffer
 * with blend (ONE, ZERO) (the state is left so); perspective origins nearer than the near
 * distance are left out. *drawn (may be NULL) gets the number of points submitted. The caller
 * flushes. */
cvr_status cvr_draw_cell_origins(cvr_ctx *ctx, const cvr_grid *g, const cvr_camera *cam, const cvr_tf *tf,
                                 const uint8_t *select, cvr_raster *raster, size_t *drawn);

#ifdef __cplusplus
}
#endif
#endif
