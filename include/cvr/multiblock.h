/** @file cvr/multiblock.h
 * @brief Multi-block curvilinear grids (issue 31): N blocks (each a cvr_grid) and what joins
 * them — point-matched interfaces found between block faces, blanking, overlapping boxes — loaded
 * from a PLOT3D multi-grid file or a VTK `.vtm`, the exact oracle across all blocks, and the
 * projection methods over all blocks.
 * @code{.unparsed}
 * cvr/multiblock.h — multi-block grids (rules MB1-MB6 in src/grid/multiblock.c, MV1-MV4 in
 * src/grid/vtm.c, MR1-MR4 in src/oracle/raycast_multiblock.c).
 *   A cvr_multiblock owns its blocks (cvr_multiblock_add takes the grid). Block b is 0-based.
 *   Faces use grid.h's numbering: 0 = -i (i = 0), 1 = +i (i = ni-1), 2 = -j, 3 = +j, 4 = -k, 5 = +k.
 *   Interfaces (MB2-MB4): face F of block a and face G of block b (a <= b; a == b for a block
 *   joined to itself, as an O-grid's seam) with the same number of points along their two axes
 *   (in some of the 8 orientations) whose four corners coincide; every point is then compared one
 *   to one. Points coincide when |pa - pb| (Euclidean) <= 1e-6 x the smallest nonzero edge of
 *   face F. An interface is full when every point matches, partial otherwise.
 *   The oracle (MR1-MR4) traces each ray through every block separately and composites all the
 *   segments in order of their entry distance: blocks that abut give one grid's image (to
 *   rounding); overlapping (overset) blocks are composited segment by segment in entry order,
 *   each with its own scalar — overlapping media both count (see MR3).
 *   The projection methods (MBO1-MBO5 in src/methods/renderer_multiblock.c) draw the blocks
 *   back to front (a separating axis-aligned plane decides a pair, else the depth of the box
 *   centres), each block's cells in its own visibility order.
 * @endcode */
#ifndef CVR_MULTIBLOCK_H
#define CVR_MULTIBLOCK_H
#include "cvr/status.h"
#include "cvr/grid.h"
#include "cvr/plot3d.h"
#include "cvr/image.h"
#include "cvr/transfer.h"
#include "cvr/view.h"
#include "cvr/raycast.h"
#include "cvr/method.h"
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Most blocks a multi-block grid holds (MB1). */
#define CVR_MULTIBLOCK_MAX_BLOCKS 4096

/** A multi-block grid (opaque): blocks and the interfaces found between them. */
typedef struct cvr_multiblock cvr_multiblock;

/** An empty multi-block grid into *out. */
cvr_status cvr_multiblock_create(cvr_ctx *ctx, cvr_multiblock **out);
/** Free it and every block; accepts NULL. */
void cvr_multiblock_destroy(cvr_multiblock *mb);
/** Append a finalized block; the multi-block grid owns it from then on, also when this fails
 * (then it is destroyed). CVR_ERR_ARG (NULL, not finalized), CVR_ERR_LIMIT (more than
 * CVR_MULTIBLOCK_MAX_BLOCKS), CVR_ERR_NOMEM. Interfaces found before are forgotten. */
cvr_status cvr_multiblock_add(cvr_ctx *ctx, cvr_multiblock *mb, cvr_grid *block);
/** Number of blocks. */
int cvr_multiblock_num_blocks(const cvr_multiblock *mb);
/** Block b (0-based), or NULL when out of range. */
const cvr_grid *cvr_multiblock_block(const cvr_multiblock *mb, int b);
/** Bounding box of every block's points. */
void cvr_multiblock_bounds(const cvr_multiblock *mb, double lo[3], double hi[3]);
/** Scalar range over the unblanked cells of every block (0 .. 0 when none). */
void cvr_multiblock_scalar_range(const cvr_multiblock *mb, double *smin, double *smax);
/** Sum of the blocks' cells. */
size_t cvr_multiblock_num_cells(const cvr_multiblock *mb);

/** A point-matched interface between two block faces (MB2-MB4). */
typedef struct cvr_mb_interface {
    int block_a;          /**< the first block */
    int face_a;           /**< its face (0..5) */
    int block_b;          /**< the second block (block_b >= block_a) */
    int face_b;           /**< its face (0..5) */
    int orientation;      /**< 0..7: bit 0 swaps face b's axes, bit 1 reverses its first, bit 2 its second */
    size_t points;        /**< points of the face */
    size_t matched;       /**< of them, those that coincide (== points: full) */
} cvr_mb_interface;

/** Find the interfaces (MB2-MB4), in order of (block_a, face_a, block_b, face_b), kept in mb.
 * CVR_ERR_NOMEM. */
cvr_status cvr_multiblock_find_interfaces(cvr_ctx *ctx, cvr_multiblock *mb);
/** Number of interfaces found by the last cvr_multiblock_find_interfaces (0 before). */
size_t cvr_multiblock_num_interfaces(const cvr_multiblock *mb);
/** Interface i into *out; CVR_ERR_ARG when out of range. */
cvr_status cvr_multiblock_interface(const cvr_multiblock *mb, size_t i, cvr_mb_interface *out);
/** MB4: CVR_ERR_MISMATCH naming the first partial interface ("block 1 face +i and block 2 face
 * -i: 30 of 45 points coincide (tolerance ...)"), else CVR_OK. Finds the interfaces first if needed. */
cvr_status cvr_multiblock_check_interfaces(cvr_ctx *ctx, cvr_multiblock *mb);
/** Name of face f ("-i", "+i", "-j", "+j", "-k", "+k"), "?" when out of range. */
const char *cvr_mb_face_name(int face);

/** A new grid of the points lo[a] .. hi[a] (inclusive, 0-based, hi[a] > lo[a]) of g along each
 * axis: coordinates, scalar and its name, IBLANK, hidden cells, Q and its function, copied; the
 * source is g's with the range. CVR_ERR_ARG for a range outside g. */
cvr_status cvr_grid_extract(cvr_ctx *ctx, const cvr_grid *g, const int lo[3], const int hi[3], cvr_grid **out);

/** Every grid of a PLOT3D XYZ file (single or multi-grid; opts->block is ignored) with its Q file
 * (NULL: none), as cvr_plot3d_load reads each one; block b's source is "XYZ (block b)". Errors
 * as cvr_plot3d_load, naming the block; the layouts are those of the files (may be NULL);
 * CVR_ERR_LIMIT for more than CVR_MULTIBLOCK_MAX_BLOCKS grids. */
cvr_status cvr_multiblock_load_plot3d(cvr_ctx *ctx, const char *xyz_path, const char *q_path,
                                      const cvr_plot3d_opts *opts, cvr_multiblock **out,
                                      cvr_plot3d_layout *xyz_layout, cvr_plot3d_layout *q_layout);

/** A VTK `.vtm` (vtkMultiBlockDataSet) whose DataSets are `.vts` (or `.pvts`) files, each loaded
 * with cvr_vtk_load and `array` (NULL: each file's default), in document order, nested Blocks
 * flattened (MV1-MV4 in src/grid/vtm.c). Errors name the file, line and block. */
cvr_status cvr_multiblock_load_vtm(cvr_ctx *ctx, const char *path, const char *array, cvr_multiblock **out);
/** 1 when the file's first bytes are a VTK XML file of type vtkMultiBlockDataSet, else 0. */
int cvr_vtm_detect(const void *head, size_t len);

/** The exact oracle across every block (MR1-MR4 of src/oracle/raycast_multiblock.c): as
 * cvr_raycast_render_f64 (the same options, output layout and errors; the default unit distance
 * is the diagonal of cvr_multiblock_bounds / 8); each ray traced through each block and its
 * segments composited in entry order. */
cvr_status cvr_multiblock_raycast_render_f64(cvr_ctx *ctx, const cvr_multiblock *mb, const cvr_tf *tf,
                                             const cvr_camera *cam, const cvr_raycast_opts *opts, double *out,
                                             size_t out_len, cvr_raycast_stats *stats);
/** The same into *out as a CVR_PIXEL_F32 image (each value the double one rounded once). */
cvr_status cvr_multiblock_raycast_render(cvr_ctx *ctx, const cvr_multiblock *mb, const cvr_tf *tf,
                                         const cvr_camera *cam, const cvr_raycast_opts *opts, cvr_image *out,
                                         cvr_raycast_stats *stats);

/** The most block numbers a cvr_mb_draw_info lists. */
#define CVR_MB_DRAW_LISTED 64
/** What cvr_renderer_draw_multiblock did. */
typedef struct cvr_mb_draw_info {
    int blocks;                 /**< blocks drawn */
    int order[CVR_MB_DRAW_LISTED]; /**< the first blocks in drawing order (back to front) */
    size_t cycles_broken;       /**< MBO4: times the block order had to break a cycle */
    uint64_t cells_drawn;       /**< cells drawn, summed over the blocks */
    uint64_t cells_skipped;     /**< cells skipped (blanked, hidden, outside a selection), summed */
    uint64_t primitives;        /**< primitives sent to the raster, summed */
    size_t cycles;              /**< the blocks' visibility orders' cycles, summed */
    double sort_s;              /**< seconds in the blocks' visibility sorts, summed */
    double structures_s;        /**< seconds building per-view structures, summed */
    double render_s;            /**< seconds drawing, summed */
} cvr_mb_draw_info;

/** A projection method over every block (src/methods/renderer_multiblock.c, rules MBO1-MBO5):
 * the blocks back to front — a block whose bounding box lies across an axis-aligned plane from
 * another's is drawn before it when the eye is on the other's side; blocks no plane separates
 * (boxes overlapping along every axis) by the depth of their box centres, farthest first — each
 * block's cells in its own visibility order `opts->order` (BFS+DFS by default), all into raster
 * (each block flushed before the next). Each block gets a renderer of its own for the draw
 * (made, set to the view, drawn, freed: memory is the largest block's). A default unit distance
 * (opts->unit_distance <= 0) is the whole grid's (cvr_multiblock_bounds' diagonal / 8). threads
 * as cvr_renderer_set_threads. info (may be NULL) gets the order and the summed counters.
 * Errors are cvr_renderer_create/set_view/draw's, the message prefixed "block B of N: ";
 * CVR_ERR_ARG for NULL arguments or no blocks. What it gets wrong: blocks that interleave in
 * depth (one block's cells both in front of and behind another's, as curved or overset blocks
 * can) are drawn one whole block after the other; and depthless draws a face shared by two
 * blocks twice (once per block: each block owns its boundary faces, D3). */
cvr_status cvr_renderer_draw_multiblock(cvr_ctx *ctx, const cvr_multiblock *mb, cvr_method_id method,
                                        const cvr_tf *tf, const cvr_render_opts *opts, const cvr_camera *cam,
                                        int threads, cvr_raster *raster, cvr_mb_draw_info *info);

#ifdef __cplusplus
}
#endif
#endif
