/* ray_internal.h — private pieces of the reference ray caster (raycast.c, ray_tet.c,
 * ray_integrate.c): special functions, exact 2-D orientation with symbolic perturbation,
 * the conforming 6-tetrahedron split of a hexahedron and its adjacency tables. */
#ifndef CVR_RAY_INTERNAL_H
#define CVR_RAY_INTERNAL_H
#include <math.h>
#include <stddef.h>
#include <stdint.h>

/* The special functions cvr__erfcx, cvr__dawson and the segment integral (view stage). */
#include "view/segment_internal.h"

/* ---- ray_tet.c ---------------------------------------------------------------------- */

/* The six tetrahedra of a hexahedron (corner numbers 0..7, binary order of grid.h). */
extern const uint8_t cvr__kuhn_tets[6][4];

/* Where the face of tet t opposite its vertex slot f leads (see ray_tet.c, K2). */
typedef struct cvr__tet_adj {
    int8_t cell_face; /* -1: another tet of the same cell; 0..5: across that cell face */
    int8_t tet;       /* the tet on the other side (in this cell or the neighbour) */
    int8_t face;      /* its face slot (the slot of its vertex not on the shared face) */
} cvr__tet_adj;

typedef struct cvr__tet_tables {
    cvr__tet_adj adj[6][4];
    int8_t slot[6][8]; /* slot of corner c in tet t, or -1 */
} cvr__tet_tables;

/* Fill the tables by matching corner sets (deterministic, no globals). */
void cvr__tet_tables_init(cvr__tet_tables *tb);

/* The exact part of cvr__orient2 (ray_tet.c, P2-P3), for the cases its filter leaves open. */
int cvr__orient2_exact(double ax, double ay, double bx, double by);

/* Exact sign of ax*by - ay*bx, with ties broken by the symbolic perturbation of the ray
 * point (0,0) -> (eps, eps^2) (ray_tet.c, P1..P3): returns -1, 0 or +1; 0 only when a == b.
 * *value receives the rounded determinant (used for barycentric weights). Inline, so the walk's
 * and the entry tests' calls skip a call for the common case the filter decides.
 * P1: filter. det = fl(ax by) - fl(ay bx) has |error| <= 3u (|ax by| + |ay bx|), u = 2^-53,
 * so its sign is certain beyond that bound (and above the underflow range); otherwise the
 * exact expansion (P2) and the perturbation (P3) of cvr__orient2_exact decide. */
static inline int cvr__orient2(double ax, double ay, double bx, double by, double *value)
{
    double l = ax * by, r = ay * bx, det = l - r;
    double mag = fabs(l) + fabs(r);
    *value = det;
    double bound = 3.3306690738754716e-16 * mag;
    if (mag > 1e-280) {
        if (det > bound) return 1;
        if (-det > bound) return -1;
    }
    return cvr__orient2_exact(ax, ay, bx, by);
}

#endif
