/** @file cvr/order.h
 * @brief Visibility ordering of a grid's cells for a view (paper section 3.1): the BFS + DFS
 * topological order of the "immediately occludes" relation, a cell-centre depth sort (VTK's
 * baseline), a verifier that counts violations over every shared face, and cycle reports.
 * @code{.unparsed}
 * cvr/order.h — visibility ordering of a grid's cells for a view (paper section 3.1):
 * the BFS + DFS topological order of the "immediately occludes" relation, a cell-centre depth
 * sort (VTK's baseline), a verifier that counts violations over every shared face, and cycle
 * reports. Orders are BACK TO FRONT: cells[0] is drawn first.
 * @endcode */
#ifndef CVR_ORDER_H
#define CVR_ORDER_H

#include "cvr/status.h"
#include "cvr/grid.h"
#include "cvr/view.h"
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** How cells are ordered. */
typedef enum cvr_order_method {
    CVR_ORDER_BFSDFS = 0,   /**< the paper's BFS + DFS */
    CVR_ORDER_CENTROID = 1  /**< cell-centre depth sort (VTK's vtkCellCenterDepthSort, made deterministic) */
} cvr_order_method;

/** A visibility-order workspace for one grid (opaque), reused across views. */
typedef struct cvr_order cvr_order;

/** Workspace for ordering g (g must outlive it); reused across views. */
cvr_status cvr_order_create(cvr_ctx *ctx, const cvr_grid *g, cvr_order **out);
/** Free the workspace; accepts NULL. */
void cvr_order_destroy(cvr_order *o);

/** Order the selected cells (select[c] != 0; NULL = all) for the camera. Blanked cells are
 * left out. Cycles do not fail the call: they are counted and a documented fallback keeps
 * going (rules O7, O8 in src/order/visibility_order.c); CVR_OK is returned. */
cvr_status cvr_order_compute(cvr_order *o, const cvr_camera *cam, cvr_order_method method,
                             const uint8_t *select);

/** The last order, back to front. */
const uint32_t *cvr_order_cells(const cvr_order *o, size_t *count);
/** Cycles detected by the last BFS+DFS (0 for centroid), and up to `max` cell indices involved. */
size_t cvr_order_cycles(const cvr_order *o, uint32_t *cells, size_t max);

/** Count shared faces (between two ordered cells) whose occluding cell is drawn before the
 * occluded one (back-to-front violated). Works for any order of the grid's cells. */
cvr_status cvr_order_verify(cvr_ctx *ctx, const cvr_grid *g, const cvr_camera *cam,
                            const uint32_t *cells, size_t count, size_t *violations,
                            size_t *faces_checked);

#ifdef __cplusplus
}
#endif
#endif
