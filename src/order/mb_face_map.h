/* mb_face_map.h — the geometry of a block face and of a point-matched interface's orientation
 * (MB2 of cvr/multiblock.h, MBV2 of order_multiblock.c), written once for the order across blocks
 * (order_multiblock.c), depthless's shared faces (methods/mb_faces.c) and tetra's parities
 * (methods/mb_parity.c). Integer index arithmetic only.
 *
 * A face f (0..5: -i, +i, -j, +j, -k, +k; axis f >> 1, the + face when f & 1) is seen as a 2-D
 * lattice (u, v): u along the lower of the two other axes, v along the higher. Orientation o maps
 * position (u, v) of face F of block a to face G of block b: bit 0 swaps u and v, then bit 1
 * reverses G's first face axis and bit 2 its second. */
#ifndef CVR_ORDER_MB_FACE_MAP_H
#define CVR_ORDER_MB_FACE_MAP_H
#include "cvr/multiblock.h"
#include "grid/grid_internal.h"
#include <stddef.h>

/* The two in-face axes of face f: the lower of the other two axes first. */
static inline void cvr__mb_face_axes(int f, int *a0, int *a1)
{
    const int ax = f >> 1;
    *a0 = ax == 0 ? 1 : 0;
    *a1 = ax == 2 ? 1 : 2;
}

/* The (i, j, k) of position (u, v) of face f of a lattice with `ext` entries along each axis
 * (points, or cells): the face's own axis at 0 or ext - 1. */
static inline void cvr__mb_face_ijk(int f, const ptrdiff_t ext[3], ptrdiff_t u, ptrdiff_t v, ptrdiff_t c[3])
{
    int a0, a1;
    const int ax = f >> 1;
    cvr__mb_face_axes(f, &a0, &a1);
    c[ax] = (f & 1) ? ext[ax] - 1 : 0;
    c[a0] = u;
    c[a1] = v;
}

/* Local index of the cell of g next to face f at face-cell position (u, v) (may be outside the
 * face for the linear map's differences; only in-range positions are used). */
static inline ptrdiff_t cvr__mb_face_cell(const cvr_grid *g, int f, ptrdiff_t u, ptrdiff_t v)
{
    const ptrdiff_t m[3] = {g->ni - 1, g->nj - 1, g->nk - 1};
    ptrdiff_t c[3];
    cvr__mb_face_ijk(f, m, u, v, c);
    return c[0] + m[0] * (c[1] + m[1] * c[2]);
}

/* MB2's map of face position (u, v) through orientation o, forward (F to G, dir 0) or back (G to
 * F, dir 1). ex, ey: G's entry counts along its first and second face axes (points for point
 * positions, cells for cell positions); a reversed axis maps a to e - 1 - a. */
static inline void cvr__mb_face_pos(int o, int dir, ptrdiff_t ex, ptrdiff_t ey, ptrdiff_t u, ptrdiff_t v,
                                    ptrdiff_t *x, ptrdiff_t *y)
{
    if (dir == 0) {
        ptrdiff_t a = u, b = v;
        if (o & 1) a = v, b = u;
        if (o & 2) a = ex - 1 - a;
        if (o & 4) b = ey - 1 - b;
        *x = a, *y = b;
    } else {
        ptrdiff_t a = (o & 2) ? ex - 1 - u : u, b = (o & 4) ? ey - 1 - v : v;
        if (o & 1) *x = b, *y = a;
        else *x = a, *y = b;
    }
}

/* MBV2: the affine map of the face cells of interface it's one side to the other's
 * (t = t00 + u du + v dv, local cell indices): dir 0 from (block_a A, face_a) to (block_b B,
 * face_b), dir 1 back. 0 when a corner cell of the face would land outside the target (cannot
 * happen for matched faces of blocks with cells; never trusted). */
static inline int cvr__mb_face_map(const cvr_grid *A, const cvr_grid *B, const cvr_mb_interface *it, int dir,
                                   ptrdiff_t *t00, ptrdiff_t *du, ptrdiff_t *dv)
{
    const cvr_grid *from = dir ? B : A, *to = dir ? A : B;
    const int ff = dir ? it->face_b : it->face_a, tf = dir ? it->face_a : it->face_b, o = it->orientation;
    const ptrdiff_t n[3] = {B->ni, B->nj, B->nk};
    int g0, g1;
    cvr__mb_face_axes(it->face_b, &g0, &g1);
    const ptrdiff_t ex = n[g0] - 1, ey = n[g1] - 1; /* G's face cells along its face axes */
    ptrdiff_t x, y;
    cvr__mb_face_pos(o, dir, ex, ey, 0, 0, &x, &y);
    *t00 = cvr__mb_face_cell(to, tf, x, y);
    cvr__mb_face_pos(o, dir, ex, ey, 1, 0, &x, &y);
    *du = cvr__mb_face_cell(to, tf, x, y) - *t00;
    cvr__mb_face_pos(o, dir, ex, ey, 0, 1, &x, &y);
    *dv = cvr__mb_face_cell(to, tf, x, y) - *t00;
    int a0, a1;
    cvr__mb_face_axes(ff, &a0, &a1);
    const ptrdiff_t m[3] = {from->ni - 1, from->nj - 1, from->nk - 1};
    for (int c = 0; c < 4; c++) { /* the face's corner cells land in `to` (the map is affine) */
        const ptrdiff_t t = *t00 + ((c & 1) ? m[a0] - 1 : 0) * *du + ((c & 2) ? m[a1] - 1 : 0) * *dv;
        if (t < 0 || (size_t)t >= to->ncells) return 0;
    }
    return 1;
}

#endif
