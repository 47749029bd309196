/** @file cvr/plot3d.h
 * @brief PLOT3D whole-file binary XYZ and Q reader (and writer), as written by NASA codes and read
 * by VTK's vtkMultiBlockPLOT3DReader: big- or little-endian, with or without Fortran record
 * markers (4-byte), 4- or 8-byte reals, with or without IBLANK, single grid or multi-grid (a
 * leading grid count).
 * @code{.unparsed}
 * cvr/plot3d.h — PLOT3D whole-file binary XYZ and Q reader (and writer), as written by NASA
 * codes and read by VTK's vtkMultiBlockPLOT3DReader: big- or little-endian, with or without
 * Fortran record markers (4-byte), 4- or 8-byte reals, with or without IBLANK, single grid
 * or multi-grid (a leading grid count). Integers are always int32. 3-D only.
 *
 * Layout (no record markers; with markers each [...] group is one Fortran record):
 *   XYZ: [ngrid]? [ni nj nk]*ngrid  then per grid [X[n] Y[n] Z[n] IBLANK[n]?]
 *   Q:   [ngrid]? [ni nj nk]*ngrid  then per grid [Mach alpha Re time] [rho rhou rhov rhow e0 (5n)]
 * Detection: every layout the options allow is tried in a fixed order (big before little
 * endian, markers before none, single before multi, 4- before 8-byte reals, no IBLANK before
 * IBLANK); a layout matches when its header is sane (dims >= 1, at most CVR_GRID_MAX_POINTS
 * points), every record marker equals its record length and the size agrees: exactly for XYZ,
 * at least for Q (trailing padding is allowed; an exact size is preferred, then the XYZ's real
 * size). The first matching layout whose values are finite wins. When a truncated file is
 * ambiguous the message states the layout it assumed.
 * @endcode */
#ifndef CVR_PLOT3D_H
#define CVR_PLOT3D_H
#include "cvr/status.h"
#include "cvr/grid.h"
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/** An option value: detect this property from the file. */
#define CVR_PLOT3D_AUTO (-1)

/** Reader options; start from CVR_PLOT3D_OPTS_INIT. Overrides apply to both files. */
typedef struct cvr_plot3d_opts {
    int big_endian;     /**< CVR_PLOT3D_AUTO, 1 big-endian, 0 little-endian */
    int real_size;      /**< 0 auto, 4 or 8 */
    int record_markers; /**< CVR_PLOT3D_AUTO, 1 with Fortran record markers, 0 without */
    int iblank;         /**< CVR_PLOT3D_AUTO, 1 XYZ has IBLANK, 0 it has none */
    int multi_grid;     /**< CVR_PLOT3D_AUTO, 1 file starts with a grid count, 0 single grid */
    int block;          /**< which grid of a multi-grid file, 0-based */
    int function;       /**< scalar function number when a Q file is given (see cvr_grid_select_function) */
    double gamma;       /**< ratio of specific heats for the function */
    double gas_r;       /**< gas constant for the function */
} cvr_plot3d_opts;

/** Every property detected, grid 0, function 100 (density), the default gamma and gas constant. */
#define CVR_PLOT3D_OPTS_INIT                                                                              \
    {                                                                                                     \
        CVR_PLOT3D_AUTO, 0, CVR_PLOT3D_AUTO, CVR_PLOT3D_AUTO, CVR_PLOT3D_AUTO, 0, 100, CVR_GAMMA_DEFAULT, \
            CVR_GAS_R_DEFAULT                                                                             \
    }

/** A file's layout, as detected (reader) or requested (writer). */
typedef struct cvr_plot3d_layout {
    int big_endian;     /**< 1 big, 0 little */
    int real_size;      /**< 4 or 8 */
    int record_markers; /**< 0 or 1 */
    int iblank;         /**< 0 or 1 (XYZ only) */
    int multi_grid;     /**< 0 or 1 */
    int ngrids;         /**< grids in the file (reader) */
    size_t data_bytes;  /**< bytes the layout uses (reader) */
    size_t file_bytes;  /**< file size; file_bytes - data_bytes is trailing padding (reader) */
} cvr_plot3d_layout;

/** Load grid opts->block of xyz_path, with Q data from q_path (NULL: no Q; the scalar is 0 and
 * named "none"). With Q, the Q arrays stay attached (cvr_grid_q) and the active scalar is
 * opts->function. opts NULL = CVR_PLOT3D_OPTS_INIT. The grid's source is xyz_path.
 * Errors name the file, the byte offset and the problem: CVR_ERR_IO, CVR_ERR_TRUNCATED,
 * CVR_ERR_FORMAT (no layout fits, bad marker), CVR_ERR_DIMS (zero, negative, absurd dims, or
 * fewer than 2 points on an axis), CVR_ERR_NONFINITE, CVR_ERR_MISMATCH (Q dims != XYZ dims),
 * CVR_ERR_ARG (block out of range, bad option), CVR_ERR_LIMIT (a file over max_file_bytes, a
 * grid of the header or all of them together over max_points; cvr/limits.h). */
cvr_status cvr_plot3d_load(cvr_ctx *ctx, const char *xyz_path, const char *q_path, const cvr_plot3d_opts *opts,
                           cvr_grid **out);
/** The same, also reporting the detected layouts (either pointer may be NULL). */
cvr_status cvr_plot3d_load_ex(cvr_ctx *ctx, const char *xyz_path, const char *q_path, const cvr_plot3d_opts *opts,
                              cvr_grid **out, cvr_plot3d_layout *xyz_layout, cvr_plot3d_layout *q_layout);
/** The same from memory buffers; the names are used in messages. q may be NULL. */
cvr_status cvr_plot3d_load_mem(cvr_ctx *ctx, const char *xyz_name, const void *xyz, size_t xyz_len,
                               const char *q_name, const void *q, size_t q_len, const cvr_plot3d_opts *opts,
                               cvr_grid **out, cvr_plot3d_layout *xyz_layout, cvr_plot3d_layout *q_layout);

/** Write ngrids grids as a PLOT3D XYZ file (and a Q file when q_path is not NULL; every grid
 * must then carry Q, else CVR_ERR_STATE) in the layout given by big_endian, real_size,
 * record_markers, iblank (grids without IBLANK write 1) and multi_grid (0 needs ngrids == 1).
 * With real_size 4 values are rounded to float32. */
cvr_status cvr_plot3d_write(cvr_ctx *ctx, const char *xyz_path, const char *q_path, const cvr_grid *const *grids,
                            int ngrids, const cvr_plot3d_layout *layout);

#ifdef __cplusplus
}
#endif
#endif
