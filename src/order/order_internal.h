/* order_internal.h — the one "immediately occludes" test shared by the visibility order
 * (visibility_order.c) and its verifier (order_verify.c), so both always agree (section 3.1).
 *
 * O1 The shared face between cell `lower` and its neighbour one step along `axis` (0 = i,
 *    1 = j, 2 = k) is the +axis face of `lower`. With the other two axes u, v in cyclic order
 *    (i: j,k; j: k,i; k: i,j) its corners are P00, P10, P11, P01 (in u, v). Its normal is the
 *    cross product of the diagonals n = (P11 - P00) x (P01 - P10) (twice the bilinear patch's
 *    normal at its centre; +axis for the identity grid x = i, y = j, z = k); the normal at a
 *    corner is the cross product of the corner's two edges, taken u before v.
 * O2 The normals are negated when n points from the upper cell to the lower one, i.e. when
 *    dot(n, centroid(upper) - centroid(lower)) < 0 (left-handed grids, mirrored blocks), so
 *    they point from `lower` to `upper`. The flip depends on the grid only.
 * O3 Facing of a normal n at a point p, in world coordinates (exact zeros of the input's
 *    structure, e.g. exactly vertical faces, stay exact): orthographic dot(n, back),
 *    perspective dot(n, eye - p), as cvr_camera_facing. Centre: the diagonal normal at the
 *    face centroid. Corners, orthographic: the bilinear patch's normal is
 *    n(u,v) = ua x va + u (ua x w) + v (w x va) with ua = P10 - P00, va = P01 - P00 and the
 *    twist w = (P11 - P10) - (P01 - P00), so its facing is affine: f00 + u A + v B with
 *    f00 = facing(ua x va), A = facing(ua x w), B = facing(w x va); the corner values are
 *    f00, f00 + A, f00 + B, (f00 + A) + B. Perspective: each corner's own normal (the cross
 *    product of its two edges, u before v) at the corner.
 * O4 side = +1 (upper immediately occludes lower: the viewer is on the upper cell's side)
 *    when the centre facing is > 0 and no corner facing is < 0; -1 when the centre facing is
 *    < 0 and no corner facing is > 0; 0 otherwise: edge-on, zero area, or a twisted face
 *    seen from both sides (then the two cells occlude each other in parts and neither order
 *    is right; the face constrains nothing). For a bilinear face under orthographic
 *    projection the facing is affine over the patch, so the corners decide it exactly. */
#ifndef CVR_ORDER_INTERNAL_H
#define CVR_ORDER_INTERNAL_H
#include "cvr/view.h"
#include <stddef.h>

/* Geometry of a grid as the order code needs it. */
typedef struct cvr__order_geom {
    const double *xyz;     /* 3 per point, world */
    int ni, nj, nk;
    size_t npts;
    size_t stride[3];      /* point-index strides along i, j, k: 1, ni, ni*nj */
    size_t cstride[3];     /* cell-index strides: 1, ni-1, (ni-1)(nj-1) */
} cvr__order_geom;

void cvr__order_geom_init(cvr__order_geom *gm, const double *xyz, int ni, int nj, int nk);
/* Point index of corner 0 of a cell. */
size_t cvr__order_cell_base(const cvr__order_geom *gm, size_t cell);
/* O2: 1 when the normals of the +axis face of `lower` must be negated. The upper cell
 * must exist. */
int cvr__order_face_flip(const cvr__order_geom *gm, size_t lower, int axis);
/* O3, O4: +1 upper occludes lower, -1 lower occludes upper, 0 no constraint. `base` is the
 * point index of corner 0 of `lower`; `flip` as from cvr__order_face_flip. */
int cvr__order_face_side(const cvr__order_geom *gm, const cvr_camera *cam, size_t base, int axis, int flip);

/* O10: the face tests of each BFS+DFS order on `threads` threads (the renderer passes its own
 * count; 1, the default, keeps them on the caller). The order does not depend on it. */
struct cvr_order;
void cvr__order_set_threads(struct cvr_order *o, int threads);

#endif
