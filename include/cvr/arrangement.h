/** @file cvr/arrangement.h
 * @brief The projection of one hexahedral cell as an arrangement of convex polygons (paper section
 * 2.4, "Incoherent Projection", Figure 2), computed by the paper's sweep line.
 * @code{.unparsed}
 * cvr/arrangement.h — the projection of one hexahedral cell as an arrangement of convex
 * polygons (paper section 2.4, "Incoherent Projection", Figure 2), computed by the paper's
 * sweep line. Pure geometry: inputs are already in screen space; no grid, camera or raster.
 *
 * Input: the cell's 8 corners in screen space, xyz[3n..3n+2] = {x, y, z} of corner n (24
 * doubles, flat so that non-const arrays pass without casts), z = eye-space depth with
 * LARGER z NEARER the viewer (so z differences are thicknesses, world units in orthographic),
 * in grid corner order: corner n is (i + (n&1), j + ((n>>1)&1), k + ((n>>2)&1)); faces
 *   -i {0,2,4,6}  +i {1,3,5,7}  -j {0,1,4,5}  +j {2,3,6,7}  -k {0,1,2,3}  +k {4,5,6,7}
 * plus one scalar per corner, s[n].
 *
 * Cell boundary (rule A1): each quad face {a<b<c<d} (cycle a,b,d,c) is split along its diagonal
 * a–d, the one joining its lowest and highest corner numbers, into triangles (a,b,d), (a,d,c).
 * The diagonals are 0-6 (-i), 1-7 (+i), 0-5 (-j), 2-7 (+j), 0-3 (-k), 4-7 (+k); the rule is
 * translation-invariant, so neighbouring cells split their shared face the same way. Depths and
 * entry/exit scalars are interpolated on these 12 triangles; the cell's volume is the volume
 * they enclose. The cell is assumed convex.
 *
 * Output: the polygons of the planar subdivision of the projected cell induced by the projected
 * edges (with intersection vertices where projected edges cross). Each vertex carries the front
 * and back depth (z_front >= z_back; thickness = z_front - z_back, 0 on the silhouette) and the
 * scalar where the view ray enters (front) and leaves (back). Polygons are convex (up to the D2
 * tolerance) and counterclockwise (x right, y up). Thickness is linear over each polygon whenever the faces it
 * lies under are planar; with CVR_ARR_DIAGONALS the diagonals of non-planar faces are edges of
 * the arrangement too, so thickness is exactly linear over every polygon (the integral of the
 * thickness over the polygons equals the volume of rule A1's cell to rounding).
 *
 * Capacity (no allocation per call; the caller owns one cvr_hex_arrangement per thread):
 * 12 edges (18 with diagonals). Edges that share a corner cannot cross properly; of the
 * C(12,2) = 66 pairs, 24 share a corner, so at most 42 crossings (8 + 42 = 50 vertices); with
 * the 6 diagonals (corners 0 and 7 have degree 6, the others 4) C(18,2) = 153 pairs, 66 share a
 * corner, at most 87 crossings: 8 + 87 = 95 vertices. The capacities below hold that worst case;
 * a convex cell never comes near it (its front and back surfaces each project without crossings).
 *
 * Degeneracies (numbered rules, src/methods/hex_arrangement.c):
 *   D1 ties in y (and x) are broken as if the screen were rotated by an infinitesimal angle:
 *      events are ordered by (y, x) lexicographically, a horizontal edge counts as rising to +x;
 *   D2 projected corners within tol = 2^-36·L + 2^-42·M of each other (L: the largest x or y
 *      extent of the cell, M: its largest |x| or |y|) are
 *      coalesced into one arrangement vertex (its depths span all their z values); a projected
 *      edge that lies within tol of a vertex is split there; coincident projected edges merge;
 *   D3 zero-length edges (coincident 3-D corners). The paper pulls the two corners apart in the
 *      plane of the triangle they form with the diagonally opposite edge, computes the
 *      arrangement and drops the zero-area polygons. We take that pull to be infinitesimal: in
 *      the limit the pulled corners coalesce (D2) and the polygons between them have zero area,
 *      so D2 + D4 give exactly the limit arrangement. Assumption checks (rule D5) still apply;
 *   D4 polygons with fewer than 3 vertices or twice-area <= 2^-44·L^2 are dropped;
 *   D6 coalescing can make the outer boundary dip inward by ~tol: a second lowest vertex on the
 *      outer face, or a pending polygon that turns out to be outside, is accepted when that
 *      polygon is a sliver (twice-area <= 2^-32·L^2) and dropped; otherwise CVR_ERR_DEGENERATE;
 *   R1 a crossing's x (y) is interpolated along the edge with the smaller x (y) extent; a
 *      crossing that rounding puts behind the sweep line, or that shows up as two adjacent
 *      active edges out of order at a vertex, is made at once (order repair);
 *   D5 the paper's assumptions: no two adjacent (corner-sharing) edges of zero length, no two
 *      adjacent (edge-sharing) faces of zero area (tolerance 2^-40 of the cell's extent).
 *      A violating cell gives CVR_ERR_DEGENERATE with a message naming the edges/faces; so does
 *      a numerical inconsistency of the sweep (e.g. a non-convex cell). Callers then use
 *      cvr_hex_arrangement_fallback(), which always produces output.
 * @endcode */
#ifndef CVR_ARRANGEMENT_H
#define CVR_ARRANGEMENT_H

#include "cvr/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** A projected vertex with depth and entry/exit scalars (shared with cvr/tet_projection.h). */
typedef struct cvr_proj_vertex {
    /** @{ */
    double x, y;             /**< screen position */
    /** @} */
    /** @{ */
    double z_front, z_back;  /**< z_front >= z_back; thickness = z_front - z_back */
    /** @} */
    /** @{ */
    double s_front, s_back;  /**< scalar at the front (entry) and back (exit) surface */
    /** @} */
} cvr_proj_vertex;

/** Capacities (see the derivation above). */
#define CVR_ARR_MAX_VERTS 96
#define CVR_ARR_MAX_EDGES 320   /**< capacity: arrangement edges */
#define CVR_ARR_MAX_POLYS 256   /**< capacity: polygons */
#define CVR_ARR_MAX_IDX 768     /**< capacity: polygon vertex indices, all polygons together */
#define CVR_ARR_MAX_ACTIVE 64   /**< capacity: edges crossing the sweep line at once */

/** Flags for cvr_hex_arrangement_build / _fallback. */
#define CVR_ARR_DIAGONALS 1u   /**< add the A1 diagonal of each non-planar face as an edge */
#define CVR_ARR_NO_CHECKS 2u   /**< skip the D5 assumption checks (the fallback's first try) */

/* Private sweep workspace (inside the caller-owned struct so that a call never allocates). */
typedef struct cvr__arr_edge {
    int lo, hi;          /* arrangement vertex ids, lo before hi in (y, x) order */
    int nsrc;            /* 3-D segments (corner pairs) that project onto this edge */
    unsigned char src[4][2];
} cvr__arr_edge;
typedef struct cvr__arr_work {
    cvr__arr_edge edge[CVR_ARR_MAX_EDGES];
    int xright[CVR_ARR_MAX_EDGES];   /* crossing cache: right neighbour it was computed for */
    double xx[CVR_ARR_MAX_EDGES], xy[CVR_ARR_MAX_EDGES]; /* cached crossing (x = NaN: none) */
    int active[CVR_ARR_MAX_ACTIVE];
    int gap[CVR_ARR_MAX_ACTIVE + 1]; /* pending polygon of each gap, -1 for the outer face */
    int pend_bottom[CVR_ARR_MAX_POLYS + 2], pend_r[CVR_ARR_MAX_POLYS + 2],
        pend_rt[CVR_ARR_MAX_POLYS + 2], pend_l[CVR_ARR_MAX_POLYS + 2];
    int node_v[CVR_ARR_MAX_IDX], node_next[CVR_ARR_MAX_IDX];
    int hull_l[CVR_ARR_MAX_VERTS], hull_r[CVR_ARR_MAX_VERTS];
} cvr__arr_work;

/** The arrangement of one cell. Vertices 0..n_corner_verts-1 are (coalesced) corners, the rest
 * intersection vertices (or, from the fallback, the centroid). */
typedef struct cvr_hex_arrangement {
    int n_verts, n_polys, n_hull, n_corner_verts;
    int used_fallback;                  /**< 1 after the hull-fan fallback, else 0 */
    int corner_vertex[8];               /**< arrangement vertex of each corner */
    cvr_proj_vertex vert[CVR_ARR_MAX_VERTS]; /**< the vertices, n_verts of them */
    int poly_start[CVR_ARR_MAX_POLYS + 1]; /**< polygon p: poly_idx[poly_start[p] .. poly_start[p+1]) */
    int poly_idx[CVR_ARR_MAX_IDX];      /**< vertex ids, counterclockwise */
    int hull[CVR_ARR_MAX_VERTS];        /**< convex hull, counterclockwise (sweep by-product) */
    cvr__arr_work work;                 /**< the sweep's workspace (private) */
} cvr_hex_arrangement;
/** @var cvr_hex_arrangement::n_verts
 * Vertices in vert. */
/** @var cvr_hex_arrangement::n_polys
 * Polygons (poly_start has n_polys + 1 entries). */
/** @var cvr_hex_arrangement::n_hull
 * Vertices of the convex hull in hull. */
/** @var cvr_hex_arrangement::n_corner_verts
 * The first n_corner_verts vertices are the (coalesced) corners. */

/** Sweep-line arrangement of one hexahedron (section 2.4). flags: CVR_ARR_DIAGONALS,
 * CVR_ARR_NO_CHECKS. Returns CVR_OK; CVR_ERR_ARG (NULL pointer); CVR_ERR_NONFINITE (a coordinate or
 * scalar not finite, or, rule A3, a coordinate beyond +-2^100 or a scalar beyond +-2^1000, where
 * the sweep's products would overflow);
 * CVR_ERR_DEGENERATE (D5 violated or the sweep found the geometry inconsistent — use
 * cvr_hex_arrangement_fallback). ctx may be NULL; a message is written only on failure.
 * A cell whose projection has zero area gives CVR_OK with no polygons. */
cvr_status cvr_hex_arrangement_build(const double *xyz, const double *s, unsigned flags,
                                     cvr_hex_arrangement *out, cvr_ctx *ctx);

/** The paper's assumptions (D5) alone: CVR_OK or CVR_ERR_DEGENERATE with a message naming the
 * zero-length edges (corner pairs) or zero-area faces that are adjacent. */
cvr_status cvr_hex_check_assumptions(const double *xyz, cvr_ctx *ctx);

/** Fallback for cells that build rejects: (1) the same sweep without the D5 checks (exact when it
 * succeeds: D2/D3 do not need the assumptions); if that fails too, (2) the convex hull of the
 * projected corners fanned around the centroid of the hull, each vertex's depths found by
 * intersecting its view ray with the 12 A1 triangles (approximate: thickness is not linear over
 * the fan triangles). Sets out->used_fallback = 1 in case (2); then corner_vertex[n] is -1 for a
 * corner inside the hull. Returns CVR_OK, or CVR_ERR_ARG /
 * CVR_ERR_NONFINITE for bad input. */
cvr_status cvr_hex_arrangement_fallback(const double *xyz, const double *s, unsigned flags,
                                        cvr_hex_arrangement *out);

/** The 12 A1 boundary triangles (corner numbers), outward-facing when corner order is
 * right-handed (x = bit 0, y = bit 1, z = bit 2 increasing). */
extern const unsigned char cvr_hex_triangles[12][3];

#ifdef __cplusplus
}
#endif
#endif
