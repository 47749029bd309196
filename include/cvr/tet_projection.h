/** @file cvr/tet_projection.h
 * @brief Shirley & Tuchman (1990) projected tetrahedra, the method the paper compares against
 * (section 2.4 / 4, Williams), and the five-tetrahedra split of a hexahedron.
 * @code{.unparsed}
 * cvr/tet_projection.h — Shirley & Tuchman (1990) projected tetrahedra, the method the paper
 * compares against (section 2.4 / 4, Williams), and the five-tetrahedra split of a hexahedron.
 * Pure geometry in screen space (z larger nearer the viewer, as in cvr/arrangement.h).
 *
 * Classes of a projected tetrahedron (rule T1, src/methods/tet_projection.c):
 *   1  one vertex projects inside (or on) the triangle of the other three: 3 triangles around
 *      the thick vertex, placed at that vertex;
 *   2  the projections of two opposite edges cross: 4 triangles around the crossing point;
 *   0  the projection has zero area (all four points collinear or coincident): no triangles.
 * The silhouette vertices have thickness 0; the thick vertex carries the front and back depth
 * and the entry/exit scalars, so thickness is linear over each triangle and its integral over
 * the triangles is the tetrahedron's volume. Coincident projected points fall into class 1
 * (a vertex on the triangle of the others) without division by zero.
 * @endcode */
#ifndef CVR_TET_PROJECTION_H
#define CVR_TET_PROJECTION_H

#include "cvr/status.h"
#include "cvr/arrangement.h"

#ifdef __cplusplus
extern "C" {
#endif

/** The projection of one tetrahedron (rule T1). */
typedef struct cvr_tet_proj {
    int cls;                  /**< 0, 1 or 2 (above) */
    int n_tris;               /**< 0, 3 or 4 */
    int thick_of;             /**< class 1: the corner (0..3) under the thick vertex, else -1 */
    cvr_proj_vertex vert[5];  /**< 0..3 the corners (thickness 0), 4 the thick vertex */
    int tri[4][3];            /**< counterclockwise, indices into vert; tri[i][0] == 4 */
} cvr_tet_proj;

/** Project one tetrahedron: xyz[3n..3n+2] = {x, y, z} of corner n in screen space (12 doubles),
 * s[n] its scalar (4). Returns CVR_OK, CVR_ERR_ARG (NULL) or CVR_ERR_NONFINITE; ctx may be NULL. */
cvr_status cvr_tet_project(const double *xyz, const double *s, cvr_tet_proj *out, cvr_ctx *ctx);

/** Five-tetrahedra split of a hexahedron in grid corner order (cvr/arrangement.h). parity =
 * (i + j + k) & 1 of the cell: parity 0 keeps the central tetrahedron {0,3,5,6}, parity 1
 * {1,2,4,7}, so two cells sharing a face cut it along the same diagonal (T2). Each
 * tetrahedron is positively oriented for a right-handed cell. */
void cvr_hex_to_5tets(int parity, int tets[5][4]);

#ifdef __cplusplus
}
#endif
#endif
