/* order_internal.h — the one "immediately occludes" test shared by the visibility order
 * (visibility_order.c) and its verifier (order_verify.c), so both always agree (section 3.1).
 *
 * O1 The shared face between cell `lower` and its neighbour one step along `axis` (0 = i,
 *    1 = j, 2 = k) is the +axis face of `lower`. With the other two axes u, v in cyclic order
 *    (i: j,k; j: k,i; k: i,j) its corners are P00, P10, P11, P01 (in u, v). Its normal is the
 *    cross product of the diagonals n = (P11 - P00) x (P01 - P10) (twice the bilinear patch's
 *    normal at its centre; +axis for the identity grid x = i, y = j, z = k).
 * O2 The normal is negated when n points from the upper cell to the lower one, i.e. when
 *    dot(n, centroid(upper) - centroid(lower)) < 0 (left-handed grids, mirrored blocks), so
 *    it points from `lower` to `upper`. The flip depends on the grid only.
 * O3 Facing of the face, in world coordinates (exact zeros of the input's structure, e.g.
 *    exactly vertical faces, stay exact): f = dot(n, back) (orthographic) or dot(n, eye - c)
 *    (perspective, c the mean of the four corners, summed ((P00 + P10) + P11) + P01), with n
 *    the diagonal normal of O1. n is the face's vector area (times 2): the same for the
 *    bilinear patch and for any two triangles on its corners (n = T1 + T2 for the oracle's
 *    split P00-P11, T1 = (P10 - P00) x (P11 - P00), T2 = (P11 - P00) x (P01 - P00)), so under
 *    orthographic projection f is the face's signed projected area: what a ray sees crossing
 *    it from the upper side minus from the lower side.
 * O4 side = +1 (upper immediately occludes lower: the viewer is on the upper cell's side) when
 *    f > 0, -1 when f < 0, 0 when f == 0 (edge-on or zero area: the face constrains nothing).
 *    A twisted face seen from both sides (its two triangles facing opposite ways) is crossed
 *    upper-to-lower by some rays and lower-to-upper by others, so no order of the two cells is
 *    right for every ray; the sign of f orders them as the larger part of the face is seen
 *    (orthographic: the side with the larger projected area of rays that cross it once; where
 *    the two triangles overlap on screen a ray crosses it twice and either order is wrong).
 *    Until issue 27 such faces (any corner normal disagreeing with the centre) were side 0,
 *    left unconstrained, and the search's arbitrary order of the two cells gave 24-987 ray
 *    violations on warped:9x9x9 at 3 of 5 views (docs/views.md, "Visibility order"). */
#ifndef CVR_ORDER_INTERNAL_H
#define CVR_ORDER_INTERNAL_H
#include "cvr/view.h"
#include <stddef.h>
#include <stdint.h>
#include <string.h>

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
/* O3, O4: +1 upper occludes lower, -1 lower occludes upper, 0 no constraint (edge-on).
 * `base` is the point index of corner 0 of `lower`; `flip` as from cvr__order_face_flip. */
int cvr__order_face_side(const cvr__order_geom *gm, const cvr_camera *cam, size_t base, int axis, int flip);

/* The arithmetic of O1-O3, one copy for the order in one grid (visibility_order.c) and across
 * blocks (order_multiblock.c: MBV3, MBV7), so their flips and facings are the same bits. */

/* O2: the sum of a cell's 8 corner points (its centroid times 8), corners in c = i + 2j + 4k
 * order. `base` is the point index of corner 0. (A function, not inline: inlined into the
 * callers' loops it costs more instructions, callgrind.) */
void cvr__order_cell_sum(const cvr__order_geom *gm, size_t base, double s[3]);

static inline void cvr__order_sub3(const double *a, const double *b, double out[3])
{
    out[0] = a[0] - b[0];
    out[1] = a[1] - b[1];
    out[2] = a[2] - b[2];
}

/* (a x b) . c */
static inline double cvr__order_triple(const double a[3], const double b[3], const double c[3])
{
    return (a[1] * b[2] - a[2] * b[1]) * c[0] + (a[2] * b[0] - a[0] * b[2]) * c[1] + (a[0] * b[1] - a[1] * b[0]) * c[2];
}

/* O9: the stable radix sort of the order in one grid and across blocks (visibility_order.c). */

/* Map a double to a uint64 whose unsigned order is the numeric order (-0 taken as +0). */
static inline uint64_t cvr__order_key_bits(double d)
{
    d = d + 0.0; /* -0.0 + 0.0 == +0.0 */
    uint64_t u;
    memcpy(&u, &d, sizeof u);
    return (u >> 63) ? ~u : (u | ((uint64_t)1 << 63));
}

/* Sort rk[0..n) ascending, carrying ri along; stable (8 passes of 8 bits, a pass whose digit is
 * the same for all skipped). Result in rk / ri; rk2 / ri2 (n each) are scratch. */
void cvr__order_radix_sort(uint64_t *rk, uint32_t *ri, uint64_t *rk2, uint32_t *ri2, size_t n);

/* O9: the centroid keys of gm's cells (cell-index order) whose state[c] is not `skip`, appended
 * to rk / ri (ri: id0 + c); returns how many. The centroid sort in one grid and across blocks
 * (visibility_order.c). */
size_t cvr__order_centroid_keys(const cvr__order_geom *gm, const cvr_camera *cam, const uint8_t *state, uint8_t skip,
                                size_t id0, uint64_t *rk, uint32_t *ri);

/* O10: the face tests of each BFS+DFS order on `threads` threads (the renderer passes its own
 * count; 1, the default, keeps them on the caller). The order does not depend on it. */
struct cvr_order;
void cvr__order_set_threads(struct cvr_order *o, int threads);

#endif
