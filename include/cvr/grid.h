/** @file cvr/grid.h
 * @brief Curvilinear hexahedral grids: ni×nj×nk points with coordinates, one active scalar per
 * point, optional IBLANK; cells are the (ni-1)(nj-1)(nk-1) hexahedra between neighbouring points.
 * @code{.unparsed}
 * cvr/grid.h — curvilinear hexahedral grids: ni×nj×nk points with coordinates, one
 * active scalar per point, optional IBLANK; cells are the (ni-1)(nj-1)(nk-1) hexahedra
 * between neighbouring points. Neighbour relations are index arithmetic, never tables.
 *
 * Conventions (used by every module):
 *   point index  p = i + ni*(j + nj*k)                       (i fastest, as PLOT3D stores)
 *   cell index   c = i + (ni-1)*(j + (nj-1)*k)               for cell (i,j,k), 0 <= i < ni-1 ...
 *   cell corner  n = 0..7 is point (i + (n&1), j + ((n>>1)&1), k + ((n>>2)&1))   (binary order)
 *   cell face    f = 0..5: 0 = -i, 1 = +i, 2 = -j, 3 = +j, 4 = -k, 5 = +k
 *   face f's neighbour is the cell one step along that axis, or none on the grid boundary.
 * @endcode */
#ifndef CVR_GRID_H
#define CVR_GRID_H

#include "cvr/status.h"
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Largest number of points a grid may have (absurd headers are rejected with CVR_ERR_DIMS). */
#define CVR_GRID_MAX_POINTS ((size_t)1 << 28)

/** A curvilinear grid (opaque): points, coordinates, the active scalar, optional IBLANK and Q. */
typedef struct cvr_grid cvr_grid;

/** A grid of ni*nj*nk points (each >= 2), coordinates and scalar zeroed, no IBLANK. */
cvr_status cvr_grid_create(cvr_ctx *ctx, int ni, int nj, int nk, cvr_grid **out);
/** Free a grid; accepts NULL. */
void cvr_grid_destroy(cvr_grid *g); /* accepts NULL */

/** Points per axis, ni x nj x nk (any pointer may be NULL). */
void cvr_grid_dims(const cvr_grid *g, int *ni, int *nj, int *nk);
/** ni * nj * nk. */
size_t cvr_grid_num_points(const cvr_grid *g);
/** (ni - 1)(nj - 1)(nk - 1), the hexahedra between neighbouring points. */
size_t cvr_grid_num_cells(const cvr_grid *g);

/** Coordinates, 3 doubles per point (x, y, z), in point-index order. */
double *cvr_grid_xyz(cvr_grid *g);
/** The coordinates, read-only (cvr_grid_xyz). */
const double *cvr_grid_xyz_const(const cvr_grid *g);

/** The active scalar, one double per point. */
double *cvr_grid_scalar(cvr_grid *g);
/** The active scalar, read-only (cvr_grid_scalar). */
const double *cvr_grid_scalar_const(const cvr_grid *g);
/** Name of the active scalar ("density", "x", ...); set by readers and generators. */
const char *cvr_grid_scalar_name(const cvr_grid *g);
/** Set the scalar's name (copied, cut to the grid's capacity; NULL is ""). */
void cvr_grid_set_scalar_name(cvr_grid *g, const char *name);

/** Free-form description of where the grid came from (file name or synthetic spec). */
const char *cvr_grid_source(const cvr_grid *g);
/** Set the source description (copied, cut to the grid's capacity; NULL is ""). */
void cvr_grid_set_source(cvr_grid *g, const char *source);

/** IBLANK, one int32 per point, or NULL when the grid has none. */
const int32_t *cvr_grid_iblank(const cvr_grid *g);
/** Allocate IBLANK (all 1) if absent and return it for writing. */
cvr_status cvr_grid_enable_iblank(cvr_ctx *ctx, cvr_grid *g, int32_t **out);

/** Recompute derived per-cell data (blanking mask, scalar min/max) after coordinates,
 * scalar or IBLANK were changed by hand. Readers and generators call it themselves.
 * Fails with CVR_ERR_NONFINITE on NaN/inf coordinates or scalars. */
cvr_status cvr_grid_finalize(cvr_ctx *ctx, cvr_grid *g);

/** Cell index of cell (i, j, k), i + (ni-1)*(j + (nj-1)*k) (valid after cvr_grid_finalize, as are
 * the cell helpers below). */
size_t cvr_grid_cell_index(const cvr_grid *g, int i, int j, int k);
/** The (i, j, k) of a cell index, the inverse of cvr_grid_cell_index. */
void cvr_grid_cell_ijk(const cvr_grid *g, size_t cell, int *i, int *j, int *k);
/** The 8 point indices of a cell, corner order as above. */
void cvr_grid_cell_points(const cvr_grid *g, size_t cell, size_t pts[8]);
/** Neighbour across face f, or -1 (as ptrdiff_t) on the boundary. */
ptrdiff_t cvr_grid_cell_neighbor(const cvr_grid *g, size_t cell, int face);
/** The 4 corner numbers (0..7) of face f, counter-clockwise seen from outside the cell
 * for a right-handed (positive-volume) cell. */
void cvr_grid_face_corners(int face, int corners[4]);
/** Allocate the grid's hidden-cell mask (one byte per cell, all 0) if absent and return it for
 * writing: a cell set to 1 is blanked (not drawn) whatever its corners' IBLANK, as VTK's
 * HIDDENCELL ghost flag (vtkStructuredGrid::BlankCell). Call cvr_grid_finalize after changing it. */
cvr_status cvr_grid_enable_cell_hidden(cvr_ctx *ctx, cvr_grid *g, uint8_t **out);
/** The hidden-cell mask (one byte per cell, 1 = hidden), or NULL when the grid has none. */
const uint8_t *cvr_grid_cell_hidden(const cvr_grid *g);
/** 1 when a cell touches an IBLANK-0 point or is hidden (cvr_grid_enable_cell_hidden): a hole,
 * not drawn; else 0. */
int cvr_grid_cell_blanked(const cvr_grid *g, size_t cell);
/** Scalar min and max over a cell's 8 corners. */
void cvr_grid_cell_range(const cvr_grid *g, size_t cell, double *smin, double *smax);
/** Scalar range over all points of unblanked cells (0 .. 0 when every cell is blanked). */
void cvr_grid_scalar_range(const cvr_grid *g, double *smin, double *smax);
/** Bounding box of all points, blanked or not. */
void cvr_grid_bounds(const cvr_grid *g, double lo[3], double hi[3]);

/** Signed volume of a cell (sum of a conforming tetrahedral split; positive for
 * right-handed cells), in world units cubed. The split is the six tetrahedra around the
 * corner 0-7 diagonal (rule V1 in src/grid/grid.c): exact for planar-faced cells. */
double cvr_grid_cell_volume(const cvr_grid *g, size_t cell);

/** Degeneracy of a cell: counts of zero-length edges and zero-area faces (exactly
 * coincident points), and whether it violates the paper's assumptions (section 2.4:
 * no two adjacent edges of zero length, no two adjacent faces of zero area). */
typedef struct cvr_cell_degeneracy {
    int zero_edges;      /**< of the 12 edges */
    int zero_faces;      /**< of the 6 faces (area 0 up to coincident points/collinearity) */
    int violates;        /**< 1 when outside the paper's two assumptions */
} cvr_cell_degeneracy;
/** The degeneracy of a cell into *out. */
void cvr_grid_cell_degeneracy(const cvr_grid *g, size_t cell, cvr_cell_degeneracy *out);


/* ---- Additions (grid layer): PLOT3D Q data and derived scalar functions ---- */

/** Default ratio of specific heats for the Q functions. */
#define CVR_GAMMA_DEFAULT 1.4
/** Default gas constant for the Q functions. */
#define CVR_GAS_R_DEFAULT 1.0

/** 1 after cvr_grid_finalize succeeded (and nothing failed since), else 0. */
int cvr_grid_is_finalized(const cvr_grid *g);

/** Replace the active scalar by a copy of `values` (num_points doubles), name it and
 * finalize. The grid's function number becomes 0 (not derived from Q). */
cvr_status cvr_grid_set_scalar(cvr_ctx *ctx, cvr_grid *g, const double *values, const char *name);

/** 1 when PLOT3D Q data is attached. */
int cvr_grid_has_q(const cvr_grid *g);
/** Attach (a copy of) Q data: q holds 5*num_points doubles, component-major
 * rho, rho*u, rho*v, rho*w, e0; fs = free-stream Mach, alpha, Re, time (NULL = zeros).
 * Fails with CVR_ERR_NONFINITE on NaN/inf. Does not change the active scalar. */
cvr_status cvr_grid_set_q(cvr_ctx *ctx, cvr_grid *g, const double *q, const double fs[4]);
/** Q component c (0 rho, 1 rho*u, 2 rho*v, 3 rho*w, 4 e0), or NULL without Q or bad c. */
const double *cvr_grid_q(const cvr_grid *g, int c);
/** Free-stream Mach, alpha, Re, time (zeros without Q). */
void cvr_grid_q_freestream(const cvr_grid *g, double fs[4]);

/** Make PLOT3D scalar function `function` (VTK vtkMultiBlockPLOT3DReader numbering) the
 * active scalar, computed from Q with ratio of specific heats `gamma` and gas constant
 * `gas_r`, then finalize. Numbers: 100 density, 110 pressure, 111 pressure coefficient,
 * 112 Mach number, 113 sound speed, 120 temperature, 130 enthalpy, 140 internal energy,
 * 144 kinetic energy, 153 velocity magnitude, 163 stagnation energy, 170 entropy
 * (formulas in src/grid/q_functions.c). Errors: CVR_ERR_STATE without Q, CVR_ERR_ARG for an unknown number (the
 * message lists the valid ones) or gamma <= 1 / gas_r <= 0, CVR_ERR_NONFINITE when the
 * result is not finite (e.g. zero density). */
cvr_status cvr_grid_select_function(cvr_ctx *ctx, cvr_grid *g, int function, double gamma, double gas_r);
/** Function number of the active scalar (0 when not derived from Q). */
int cvr_grid_function(const cvr_grid *g);
/** Name of a function number ("density", "velocity magnitude", ...) or NULL when unknown. */
const char *cvr_q_function_name(int function);
/** The valid function numbers with names, e.g. "100 density, 110 pressure, ...". */
const char *cvr_q_function_list(void);

/** Read a raw scalar file (num_points values, no header) as the active scalar and finalize:
 * real_size 4 or 8, big_endian 0/1. Wrong size -> CVR_ERR_MISMATCH; NaN/inf -> NONFINITE. */
cvr_status cvr_grid_load_scalar_raw(cvr_ctx *ctx, cvr_grid *g, const char *path, int real_size,
                                    int big_endian, const char *name);

#ifdef __cplusplus
}
#endif
#endif
