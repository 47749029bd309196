/** @file cvr/vtk.h
 * @brief VTK structured grids in and out: the legacy `.vtk` format (DATASET STRUCTURED_GRID, ASCII
 * or BINARY big-endian) and the XML `.vts` format (ascii, binary base64, appended raw or base64
 * data, UInt32 or UInt64 headers, vtkZLibDataCompressor blocks, either byte order), as written by
 * VTK, ParaView, VisIt and the OpenFOAM and SU2 exporters.
 * @code{.unparsed}
 * cvr/vtk.h — VTK structured grids in and out: the legacy `.vtk` format (DATASET
 * STRUCTURED_GRID, ASCII or BINARY big-endian) and the XML `.vts` format (ascii, binary base64,
 * appended raw or base64 data, UInt32 or UInt64 headers, vtkZLibDataCompressor blocks, either
 * byte order), as written by VTK, ParaView, VisIt and the OpenFOAM and SU2 exporters.
 *
 * A file is read whole into a cvr_vtk: its points and every point array (name, components,
 * type, values as doubles), in file order. cvr_vtk_to_grid makes a cvr_grid of it with one array
 * as the active scalar:
 *   "NAME"            a 1-component array (the default: the first 1-component array that is not
 *                     a blanking array; none at all gives scalar 0 named "none")
 *   "NAME:magnitude"  the Euclidean length of each tuple of a vector array
 *   "NAME:C"          component C (0-based) of a vector array
 * A .pvts (PStructuredGrid) is read by cvr_vtk_read only: its piece files, relative to its folder,
 * are merged into one extent (rule P1 in src/grid/vtk.c).
 * Blanking (rule K1 in src/grid/vtk.c): an Int array "IBLANK" (or "IBlank", VTK's PLOT3D
 * reader's name) is the grid's IBLANK as it is;
 * else "vtkGhostType" (point ghost flags) gives IBLANK 0 where the HIDDENPOINT bit (2) is set;
 * else "vtkValidPointMask" gives IBLANK 0 where it is 0.
 * Point (i,j,k) of the extent is grid point i + ni*(j + nj*k) — VTK's order, also PLOT3D's.
 * Errors name the file and the byte offset (legacy, appended data) or the XML line: CVR_ERR_IO,
 * CVR_ERR_FORMAT (syntax, unknown type, truncated base64, a zlib block that does not inflate to
 * its stated size), CVR_ERR_TRUNCATED, CVR_ERR_DIMS (an extent with fewer than 2 points on an
 * axis or absurd), CVR_ERR_MISMATCH (an array length that disagrees with the extent),
 * CVR_ERR_NONFINITE (coordinates), CVR_ERR_ARG (an array name that is not there; the message
 * lists those that are), CVR_ERR_LIMIT (cvr/limits.h: max_file_bytes, max_points). Values of
 * 64-bit integer arrays beyond 2^53 are rounded to the nearest double.
 * @endcode */
#ifndef CVR_VTK_H
#define CVR_VTK_H
#include "cvr/status.h"
#include "cvr/grid.h"
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/** A VTK file read whole (opaque): its extent, points and point arrays. */
typedef struct cvr_vtk cvr_vtk;

/** File formats, as told by the content (cvr_vtk_detect): the legacy header line
 * "# vtk DataFile", or XML ("<?xml" or "<VTKFile", after optional white space / a UTF-8 BOM). */
typedef enum cvr_vtk_format { CVR_VTK_NONE = 0, CVR_VTK_LEGACY = 1, CVR_VTK_XML = 2 } cvr_vtk_format;
/** @var CVR_VTK_NONE
 * Neither format (not a VTK file). */
/** @var CVR_VTK_LEGACY
 * A legacy `.vtk` file. */
/** @var CVR_VTK_XML
 * An XML file (`.vts`). */

/** Value types (the XML names; the legacy names map onto them). */
typedef enum cvr_vtk_type {
    CVR_VTK_AUTO = 0, /**< writer: Float32 when every value is exactly a float32, else Float64 */
    CVR_VTK_INT8,     /**< Int8 (legacy: char) */
    CVR_VTK_UINT8,    /**< UInt8 (legacy: unsigned_char) */
    CVR_VTK_INT16,    /**< Int16 (legacy: short) */
    CVR_VTK_UINT16,   /**< UInt16 (legacy: unsigned_short) */
    CVR_VTK_INT32,    /**< Int32 (legacy: int) */
    CVR_VTK_UINT32,   /**< UInt32 (legacy: unsigned_int) */
    CVR_VTK_INT64,    /**< Int64 (legacy: long, vtktypeint64) */
    CVR_VTK_UINT64,   /**< UInt64 (legacy: unsigned_long, vtktypeuint64) */
    CVR_VTK_FLOAT32,  /**< Float32 (legacy: float) */
    CVR_VTK_FLOAT64   /**< Float64 (legacy: double) */
} cvr_vtk_type;
/** "Float32", "Int32", ... ("auto" for CVR_VTK_AUTO, NULL when out of range). */
const char *cvr_vtk_type_name(cvr_vtk_type t);

/** The format of a file from its first bytes (64 are enough). */
cvr_vtk_format cvr_vtk_detect(const void *head, size_t len);

/** Read a whole file (either format, told by the content) / a buffer (name used in messages). */
cvr_status cvr_vtk_read(cvr_ctx *ctx, const char *path, cvr_vtk **out);
/** cvr_vtk_read from a buffer of len bytes; name is used in messages. */
cvr_status cvr_vtk_read_mem(cvr_ctx *ctx, const char *name, const void *data, size_t len, cvr_vtk **out);
/** Free what cvr_vtk_read made; accepts NULL. */
void cvr_vtk_destroy(cvr_vtk *v); /* accepts NULL */

/** The format the file was read as (CVR_VTK_LEGACY or CVR_VTK_XML). */
cvr_vtk_format cvr_vtk_file_format(const cvr_vtk *v);
/** The piece's extent i0 i1 j0 j1 k0 k1 (legacy files: 0 NI-1 0 NJ-1 0 NK-1) and the points per axis. */
void cvr_vtk_extent(const cvr_vtk *v, int extent[6]);
/** The points per axis of the extent, i1 - i0 + 1, ... (any pointer may be NULL). */
void cvr_vtk_dims(const cvr_vtk *v, int *ni, int *nj, int *nk);
/** Coordinates, 3 doubles per point, and their type in the file. */
const double *cvr_vtk_points(const cvr_vtk *v);
/** The type the points had in the file (CVR_VTK_FLOAT32, CVR_VTK_FLOAT64, ...). */
cvr_vtk_type cvr_vtk_points_type(const cvr_vtk *v);

/** One point array of a file, as cvr_vtk_array describes it (pointers into the cvr_vtk). */
typedef struct cvr_vtk_array_info {
    const char *name;     /**< the array's name in the file */
    int components;       /**< values per point */
    cvr_vtk_type type;    /**< its type in the file (values are held as doubles) */
    int blanking;         /**< 1 for IBLANK, vtkGhostType, vtkValidPointMask (rule K1) */
    const double *values; /**< components * points, tuple by tuple */
} cvr_vtk_array_info;
/** The number of point arrays. */
int cvr_vtk_num_arrays(const cvr_vtk *v);
/** Array `index` (0-based, file order) into *out; CVR_ERR_ARG for an index out of range. */
cvr_status cvr_vtk_array(const cvr_vtk *v, int index, cvr_vtk_array_info *out);

/** What an array is attached to: points, cells or the whole data set (VTK's field data). */
typedef enum cvr_vtk_assoc {
    CVR_VTK_POINT_DATA = 0, /**< one tuple per point (legacy POINT_DATA, XML PointData) */
    CVR_VTK_CELL_DATA = 1,  /**< one tuple per cell, in cell order (legacy CELL_DATA, XML CellData) */
    CVR_VTK_FIELD_DATA = 2  /**< any number of tuples (legacy FIELD outside POINT_DATA and CELL_DATA, XML FieldData) */
} cvr_vtk_assoc;
/** The number of arrays attached to `assoc` (numeric arrays only: string arrays are dropped). */
int cvr_vtk_num_arrays_at(const cvr_vtk *v, cvr_vtk_assoc assoc);
/** Array `index` (0-based, file order) of `assoc` into *out, its number of tuples into *tuples
 * (may be NULL); CVR_ERR_ARG for an index out of range. A cell array's `blanking` is 1 for
 * vtkGhostType (HIDDENCELL hides a cell). */
cvr_status cvr_vtk_array_at(const cvr_vtk *v, cvr_vtk_assoc assoc, int index, cvr_vtk_array_info *out, size_t *tuples);
/** The number of XML Piece elements merged into the one extent (1 for a legacy file). */
int cvr_vtk_num_pieces(const cvr_vtk *v);

/** A grid of v with `array` (syntax above; NULL or "" = the default) as its active scalar, named
 * as the array ("NAME:magnitude" for a magnitude), IBLANK from the blanking arrays, source =
 * the file's name; finalized. */
cvr_status cvr_vtk_to_grid(cvr_ctx *ctx, const cvr_vtk *v, const char *array, cvr_grid **out);
/** cvr_vtk_read then cvr_vtk_to_grid. */
cvr_status cvr_vtk_load(cvr_ctx *ctx, const char *path, const char *array, cvr_grid **out);

/* ---- writing .vts (src/grid/vtk_write.c) ---- */

/** One point array to write: components * points values, tuple by tuple. */
typedef struct cvr_vts_array {
    const char *name;  /**< its name in the file */
    int components;    /**< 1..9 */
    cvr_vtk_type type; /**< CVR_VTK_AUTO or a type; integer types must hold the values exactly */
    const double *values; /**< components * tuples values, tuple by tuple (point or cell order) */
    size_t tuples;     /**< field arrays only: the number of tuples (point and cell arrays have one per point, per cell) */
} cvr_vts_array;

/** Options of cvr_vts_write; start from CVR_VTS_WRITE_OPTS_INIT. */
typedef struct cvr_vts_write_opts {
    int compress;                /**< 0 none; 1 vtkZLibDataCompressor (zlib level 6), 2 vtkLZ4DataCompressor, 3 vtkLZMADataCompressor (preset 6); 32768-byte blocks */
    cvr_vtk_type points_type;    /**< CVR_VTK_AUTO, CVR_VTK_FLOAT32 or CVR_VTK_FLOAT64 */
    int extent_origin[3];        /**< the extent starts here (i0, j0, k0) */
    const cvr_vts_array *arrays; /**< NULL: the grid's scalar, its IBLANK and vtkGhostType (below) */
    int narrays;                 /**< the number of arrays */
    const cvr_vts_array *cell_arrays; /**< NULL: a cell vtkGhostType when the grid has hidden cells (below) */
    int ncell_arrays;            /**< the number of cell arrays */
    const cvr_vts_array *field_arrays; /**< field data arrays (each with its `tuples`), or NULL */
    int nfield_arrays;           /**< the number of field arrays */
} cvr_vts_write_opts;
/** Uncompressed, points type auto, extent from 0, the grid's own arrays. */
#define CVR_VTS_WRITE_OPTS_INIT {0, CVR_VTK_AUTO, {0, 0, 0}, NULL, 0, NULL, 0, NULL, 0}

/** Write g as a .vts file, appended raw data, little-endian, header_type UInt64 (rule W1 in
 * src/grid/vtk_write.c). Without opts->arrays: the active scalar (named as the grid's, type
 * auto) and, when g has IBLANK, "IBLANK" (Int32, the values as they are) and "vtkGhostType"
 * (UInt8, HIDDENPOINT where IBLANK is 0, so ParaView blanks the same points); a grid with PLOT3D
 * Q data writes them as vtkMultiBlockPLOT3DReader does (W5): the IBLANK as "IBlank", and
 * "Density", "Momentum" (3 components) and "StagnationEnergy" after the scalar. Values that do not
 * fit an integer type, non-finite values, or a bad option are CVR_ERR_ARG; write errors CVR_ERR_IO.
 * Without opts->cell_arrays, a grid with hidden cells (cvr_grid_cell_hidden) gets a cell array
 * "vtkGhostType" (UInt8, HIDDENCELL = 32 where hidden), so VTK hides the same cells; field arrays
 * are written in the FieldData element with their NumberOfTuples. */
cvr_status cvr_vts_write(cvr_ctx *ctx, const char *path, const cvr_grid *g, const cvr_vts_write_opts *opts);

#ifdef __cplusplus
}
#endif
#endif
