/** @file cvr/synthetic.h
 * @brief Synthetic curvilinear grids with known answers, built in code and selected by name with
 * an optional size: "NAME" or "NAME:NIxNJxNK".
 * @code{.unparsed}
 * cvr/synthetic.h — synthetic curvilinear grids with known answers, built in code and
 * selected by name with an optional size: "NAME" or "NAME:NIxNJxNK". Each has an analytic
 * scalar field, evaluated exactly at every point, and cvr_synthetic_volume gives the exact
 * volume of the cells as built (planar-faced cells) where one is known.
 *
 *   box        unit cube [0,1]^3, evenly spaced: x = i/(ni-1), y = j/(nj-1), z = k/(nk-1).
 *              scalar "x" = x. Default 17x17x17. Volume 1.
 *   warped     the box with its points moved by a gradient warp, d = -(A/pi) grad(phi) with
 *              phi = cos(pi x) cos(pi y) cos(pi z), A = 0.1 (S5):
 *                x' = x + A sin(pi x) cos(pi y) cos(pi z)
 *                y' = y + A cos(pi x) sin(pi y) cos(pi z)
 *                z' = z + A cos(pi x) cos(pi y) sin(pi z).
 *              The displacement normal to each cube face vanishes on it (sin = 0 exactly there),
 *              so boundary points slide within their face planes (corners stay fixed) and the
 *              domain stays exactly the unit cube. The Jacobian I - (A/pi) Hess(phi) is
 *              symmetric with eigenvalues in [1 - A pi, 1 + A pi] = [0.69, 1.31] (checked
 *              numerically), so the map is one-to-one and the cells stay right-handed, their
 *              volumes varying by up to ((1 + A pi)/(1 - A pi))^3 = 7. The leans are curl-free
 *              (no vortex of leaning columns, which made rings of cells occlude cyclically), so
 *              BFS+DFS finds no cycle and no violated face from any view (tests/test_order.c).
 *              scalar "(x+y+z)/3" evaluated at the warped point. Default 17x17x17. Volume 1
 *              (the summed 6-tet cell volumes equal the unit cube up to rounding).
 *   ogrid      an annulus/cylinder O-grid that wraps around: i = radius r in [0.5, 1] evenly,
 *              j = angle theta_j = 2 pi j/(nj-1) (j = 0 .. nj-1), k = height z in [0, 1] evenly;
 *              point = (r cos theta, r sin theta, z). The seam planes coincide exactly: the points
 *              of j = nj-1 are copies of j = 0 (PLOT3D convention), so there are nj-1 cells around.
 *              (i, j, k) = (r, theta, z) is right-handed. The volume is nonconvex (it has a hole).
 *              scalar "x" = x. nj >= 4. Default 9x33x9. Each cell is a planar-faced prism on a
 *              chordal trapezoid, so the exact volume is the polygonal annulus
 *                (nj-1) * (r1^2 - r0^2)/2 * sin(2 pi/(nj-1)) * h,  h = 1,
 *              which tends to pi (r1^2 - r0^2) h from below.
 *   graded     the unit cube with geometric spacing along x and y: the first cell along each is
 *              100x thinner than the last (fine at x = 0 and y = 0), z even, so cell volumes range
 *              over a factor 10,000 (like the blunt fin's boundary layer). Axis positions
 *              t_m = (q^m - 1)/(q^n - 1), n cells, q = 100^(1/(n-1)). scalar "1-exp(-x/0.02)".
 *              Default 17x17x17. Volume 1.
 *   degenerate a wedge with prisms and a tetrahedron as degenerate hexahedra, all within the
 *              paper's assumptions (§2.4): x = i/(ni-1), y = x j/(nj-1), z = k/(nk-1), so on
 *              i = 0 all j points coincide and the (nj-1)(nk-1) cells with i = 0 are triangular
 *              prisms (2 zero-length edges, 1 zero-area face). Then cell T = (ni-2, nj-2, nk-2)
 *              is made a tetrahedron by moving points: p(ni-1,nj-2,nk-2) := p(ni-2,nj-2,nk-2),
 *              p(ni-1,nj-1,nk-2) := p(ni-2,nj-1,nk-2), p(ni-2,nj-1,nk-1) := p(ni-2,nj-2,nk-1),
 *              p(ni-1,nj-1,nk-1) := p(ni-1,nj-2,nk-1) (corner pairs 0-1, 2-3, 4-6, 5-7 of T).
 *              Counts: cells with zero-length edges (nj-1)(nk-1) + 5, cells with zero-area faces
 *              (nj-1)(nk-1) + 2, violating cells 0. scalar "x+z". Each dimension >= 4. Default 9x9x9.
 *   degenerate-bad the box with two cells outside the assumptions: cell (ni-2, 0, 0) flattened
 *              (p(ni-1, j, k) := p(ni-2, j, k) for j, k in {0,1}: four zero-length i edges, four
 *              zero-area faces, two of them adjacent) and cell (0, nj-2, nk-2) a pyramid (its four
 *              +k corners moved to the centre of its +k face: four zero-length edges meeting at
 *              corners). Counts: zero-edge cells 7, zero-face cells 4, violating cells 2.
 *              scalar "x". Each dimension >= 4. Default 9x9x9.
 * @endcode */
#ifndef CVR_SYNTHETIC_H
#define CVR_SYNTHETIC_H
#include "cvr/status.h"
#include "cvr/grid.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Build the synthetic grid named by spec ("box", "ogrid:9x33x5", ...), finalized, with its
 * source set to the spec. Errors: CVR_ERR_ARG for an unknown name or malformed size (the
 * message lists the names), CVR_ERR_DIMS for sizes below a generator's minimum or too large,
 * CVR_ERR_LIMIT for more points than the context's max_points (cvr/limits.h). */
cvr_status cvr_grid_synthetic(cvr_ctx *ctx, const char *spec, cvr_grid **out);

/** Space-separated list of the generator names: "box warped ogrid graded degenerate degenerate-bad". */
const char *cvr_synthetic_names(void);

/** The analytic scalar of generator `name` at world point (x, y, z) (for the degenerate grids
 * and the box the value at the built point). Returns 0 and sets *value on success, -1 for
 * an unknown name. */
int cvr_synthetic_scalar(const char *name, double x, double y, double z, double *value);

/** Exact volume of the grid spec as built (see above), or a negative number when no closed
 * form is given (degenerate, degenerate-bad) or the spec is invalid. */
double cvr_synthetic_volume(const char *spec);

#ifdef __cplusplus
}
#endif
#endif
