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
#include "cvr/transfer.h"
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
 * occluded one (back-to-front violated). Works for any order of the grid's cells. It uses the
 * order's own face test (src/order/order_internal.h), so a BFS+DFS order without cycles passes
 * it by construction; cvr_order_verify_rays is the independent check. */
cvr_status cvr_order_verify(cvr_ctx *ctx, const cvr_grid *g, const cvr_camera *cam,
                            const uint32_t *cells, size_t count, size_t *violations,
                            size_t *faces_checked);

/** Options of cvr_order_verify_rays: the optics that turn a crossing into a layer's alpha and
 * colour (as a render's unit_distance, opacity and intensity). */
typedef struct cvr_order_ray_opts {
    double unit_distance; /**< u > 0: alpha = 1 - exp(-opacity tau d / u), world units */
    double opacity;       /**< >= 0: scale of the TF extinction */
    double intensity;     /**< >= 0: scale of the TF colour */
} cvr_order_ray_opts;

/** What cvr_order_verify_rays found. */
typedef struct cvr_order_ray_report {
    uint64_t rays;             /**< pixel-centre rays cast (width x height) */
    uint64_t crossings;        /**< (ray, cell) crossings found */
    uint64_t pairs_checked;    /**< pairs of cells met on one ray, counted once per ray */
    uint64_t violations;       /**< of those, pairs whose nearer cell is drawn first */
    uint64_t pixels_affected;  /**< rays with at least one violation */
    double max_change;         /**< the largest, over pixels and R, G, B, of the sum over a pixel's
                                * violations of |a_A a_B (c_A - c_B)|, with each cell's values on the
                                * ray (the mean of its entry and exit scalars) */
    double max_change_bound;   /**< the same with the largest alpha and widest colour difference
                                * over each cell's corner-scalar range: a bound on any method's change */
    uint32_t example_cells[2]; /**< one violated pair (nearer, farther), UINT32_MAX when none */
    int example_pixel[2];      /**< its pixel x, y (window: y from the bottom), -1 when none */
} cvr_order_ray_report;

/** Check an order against the cells each pixel's ray crosses, sharing no code with the order
 * (rules OR1-OR5 in src/order/order_rays.c): the rays through the camera's pixel centres, each
 * cell split into the six tetrahedra the oracle integrates and intersected with the ray; every
 * pair of cells met on one ray whose nearer cell comes first in `cells` (back to front) is a
 * violation, and the change it can make to that pixel is reported. Cells not in `cells` and
 * blanked cells are not drawn and not checked. tf must be bound to a range (cvr_tf_set_range).
 * CVR_ERR_ARG for NULLs, bad options, a camera size outside 1..16384, or an order with a cell
 * outside the grid or repeated; CVR_ERR_STATE for a grid not finalized; CVR_ERR_NOMEM. Since 0.3. */
cvr_status cvr_order_verify_rays(cvr_ctx *ctx, const cvr_grid *g, const cvr_camera *cam, const cvr_tf *tf,
                                 const cvr_order_ray_opts *opts, const uint32_t *cells, size_t count,
                                 cvr_order_ray_report *rep);

#ifdef __cplusplus
}
#endif
#endif
