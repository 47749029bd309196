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
 *   The oracle (MR1-MR5) traces each ray through every block separately and composites all the
 *   segments in order of their entry distance: blocks that abut give one grid's image (to
 *   rounding); where active cells of overlapping (overset) blocks overlap along a ray (by more
 *   than 1e-9 of the union's diagonal) the finest cell wins — smallest |volume|, ties to the
 *   lower block — so the overlap's medium counts once (MR3; docs/oracle.md, "Multi-block and
 *   overset").
 *   One visibility order across blocks (MBV1-MBV6 in src/order/order_multiblock.c): the BFS+DFS
 *   over the union of the blocks' cells, joined through the full interfaces; global cell ids
 *   are cvr_multiblock_cell_offset(mb, b) + c. The projection methods (MBO5-MBO7 in
 *   src/methods/renderer_multiblock.c) draw the cells in that order, each run of one block's
 *   cells by that block's renderer.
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
#include "cvr/vtk.h"
#include "cvr/order.h"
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
/** 1 once cvr_multiblock_find_interfaces has run (also when it found none; 0 again after
 * cvr_multiblock_add), else 0: callers that find them on first use test this, not the count, so
 * that blocks without interfaces are not searched (and written) again by every draw. */
int cvr_multiblock_interfaces_found(const cvr_multiblock *mb);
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

/** The exact oracle across every block (MR1-MR5 of src/oracle/raycast_multiblock.c): as
 * cvr_raycast_render_f64 (the same options, output layout and errors; the default unit distance
 * is the diagonal of cvr_multiblock_bounds / 8); each ray traced through each block and its
 * segments composited in entry order, overlapping blocks' by the finest cell (MR3). */
cvr_status cvr_multiblock_raycast_render_f64(cvr_ctx *ctx, const cvr_multiblock *mb, const cvr_tf *tf,
                                             const cvr_camera *cam, const cvr_raycast_opts *opts, double *out,
                                             size_t out_len, cvr_raycast_stats *stats);
/** The same into *out as a CVR_PIXEL_F32 image (each value the double one rounded once). */
cvr_status cvr_multiblock_raycast_render(cvr_ctx *ctx, const cvr_multiblock *mb, const cvr_tf *tf,
                                         const cvr_camera *cam, const cvr_raycast_opts *opts, cvr_image *out,
                                         cvr_raycast_stats *stats);

/** Global cell ids (MBV1 in src/order/order_multiblock.c): cell c of block b is
 * cvr_multiblock_cell_offset(mb, b) + c, the offset the sum of the cells of blocks 0 .. b-1
 * (b == num_blocks: all cells; 0 for b out of range or NULL). O(b). */
size_t cvr_multiblock_cell_offset(const cvr_multiblock *mb, int b);

/** One visibility order over every block of a multi-block grid (opaque; rules MBV1-MBV6 in
 * src/order/order_multiblock.c): the BFS+DFS of the single-grid order (order.h, O1-O9) over the
 * union of the blocks' cells, a cell's neighbour across a full point-matched interface the cell
 * on the other side. The multi-block grid must outlive it and not change. */
typedef struct cvr_mb_order cvr_mb_order;
/** Workspace for ordering mb; finds the interfaces if not yet found. CVR_ERR_ARG (NULL, no
 * blocks), CVR_ERR_LIMIT when the cells exceed UINT32_MAX, CVR_ERR_NOMEM. */
cvr_status cvr_mb_order_create(cvr_ctx *ctx, cvr_multiblock *mb, cvr_mb_order **out);
/** Free it; accepts NULL. */
void cvr_mb_order_destroy(cvr_mb_order *o);
/** Order every unblanked, unhidden cell of every block for the camera: CVR_ORDER_BFSDFS (the
 * union BFS+DFS, MBV2-MBV5) or CVR_ORDER_CENTROID (the cell-centre depth sort over all cells,
 * O9). Cycles are counted, not failed. CVR_ERR_ARG for NULL or an unknown method. */
cvr_status cvr_mb_order_compute(cvr_mb_order *o, const cvr_camera *cam, cvr_order_method method);
/** The last order, back to front, as global cell ids (cvr_multiblock_cell_offset); blanked and
 * hidden cells are absent as in cvr_order_cells. */
const uint32_t *cvr_mb_order_cells(const cvr_mb_order *o, size_t *count);
/** Cycles detected by the last BFS+DFS (0 for the centroid sort). */
size_t cvr_mb_order_cycles(const cvr_mb_order *o);
/** Components of the block graph (blocks joined through the full interfaces MBV2 uses; MBV5),
 * fixed at create: 1 when every block joins the others. */
size_t cvr_mb_order_components(const cvr_mb_order *o);

/** The most block numbers a cvr_mb_draw_info lists. */
#define CVR_MB_DRAW_LISTED 64
/** What cvr_renderer_draw_multiblock did. */
typedef struct cvr_mb_draw_info {
    int blocks;                 /**< blocks drawn */
    int order[CVR_MB_DRAW_LISTED]; /**< the first blocks in order of their first cell drawn */
    size_t cycles_broken;       /**< MBO4: times the block order had to break a cycle (block by block only) */
    uint64_t cells_drawn;       /**< cells drawn, summed over the blocks */
    uint64_t cells_skipped;     /**< cells skipped (blanked, hidden, outside a selection), summed */
    uint64_t primitives;        /**< primitives sent to the raster, summed */
    size_t cycles;              /**< the order's cycles (O7) */
    double sort_s;              /**< seconds in the visibility sorts: the order across blocks and the blocks' own */
    double structures_s;        /**< seconds building per-view structures, summed */
    double render_s;            /**< seconds drawing, summed */
    size_t runs;                /**< MBO7: runs of one block's cells drawn (one per block drawn block by block) */
    size_t components;          /**< MBV5: components the order found (1: the blocks join into one) */
    size_t tet_nonconforming;   /**< MBO10: tetra's full interfaces whose splits still cross (0 otherwise) */
} cvr_mb_draw_info;

/** A projection method over every block (src/methods/renderer_multiblock.c, rules MBO5-MBO7):
 * the cells of every block in one visibility order across the blocks (cvr_mb_order with
 * `opts->order`: BFS+DFS over the union of the blocks joined through their full point-matched
 * interfaces, or the centroid sort over all cells), each run of one block's cells drawn by that
 * block's renderer into raster, so a grid split into point-matched blocks is drawn as the one
 * grid is. Blocks that do not join (no full interface: gaps, overlaps, half-matched faces) are
 * ordered as components, back to front by a separating axis-aligned plane between their boxes,
 * else by the depth of the box centres (MBV5). Every block's renderer lives for the draw.
 * A default unit distance (opts->unit_distance <= 0) is the whole grid's
 * (cvr_multiblock_bounds' diagonal / 8). threads as cvr_renderer_set_threads. info (may be NULL)
 * gets the order's figures and the summed counters. The interfaces are found on first use (mb's
 * cache: not beside other uses of mb). Errors are cvr_mb_order_create's and
 * cvr_renderer_create/set_view/draw's, the message prefixed "block B of N: "; CVR_ERR_ARG for NULL
 * arguments or no blocks. What it gets wrong: cells of components that interleave in depth
 * (overset blocks, curved blocks with a gap between them) are drawn one whole component after
 * the other. Depthless draws each face of a full interface once, by the side that owns it in
 * the one grid (MBO8, src/methods/mb_faces.c); faces of partial interfaces twice. Tetra offsets
 * each block's 5-tetrahedron split parity so it conforms across the full interfaces (MBO10,
 * src/methods/mb_parity.c: a point-matched split at any index is split as the one grid with block
 * 0 at its origin); interfaces no offset can conform (an odd cycle, an O-grid seam over an odd
 * number of cells) are counted in info->tet_nonconforming. */
cvr_status cvr_renderer_draw_multiblock(cvr_ctx *ctx, const cvr_multiblock *mb, cvr_method_id method,
                                        const cvr_tf *tf, const cvr_render_opts *opts, const cvr_camera *cam,
                                        int threads, cvr_raster *raster, cvr_mb_draw_info *info);

/** cvr_renderer_draw_multiblock drawing, of each block b, only the cells that select[b] selects
 * (MBO9 of src/methods/renderer_multiblock.c): select NULL draws every cell; else select holds
 * one pointer per block, NULL (every cell of that block) or cvr_grid_num_cells(block b) bytes,
 * nonzero = drawn, as cvr_renderer_draw's selection (paper §4's band, §5's box). Unselected cells
 * count as skipped in info. The same errors as cvr_renderer_draw_multiblock. */
cvr_status cvr_renderer_draw_multiblock_select(cvr_ctx *ctx, const cvr_multiblock *mb, cvr_method_id method,
                                               const cvr_tf *tf, const cvr_render_opts *opts, const cvr_camera *cam,
                                               int threads, cvr_raster *raster, const uint8_t *const *select,
                                               cvr_mb_draw_info *info);

/* ---- The ray check of an order over every block (helper B2; src/order/order_rays.c OR6) ---- */
/** cvr_order_verify_rays over every block of mb: `cells` a back-to-front order of global cell
 * ids (cell c of block b is c plus the cells of blocks 0 .. b-1, as cvr_multiblock_cell_offset),
 * the pixel-centre rays traced through each block's cells (OR1-OR3), the crossings of all
 * blocks gathered per ray and sorted by entry (ties by global id), every pair of cells on one ray
 * checked (OR4-OR5): pairs across blocks too, where a ray leaves one block and enters another or
 * blocks overlap. It shares no code with cvr_mb_order (the global ids are counted from the
 * blocks' sizes). The report is cvr_order_ray_report's, example_cells global ids. tf bound to a
 * range (cvr_multiblock_scalar_range, typically). CVR_ERR_ARG for NULLs, no blocks, bad options,
 * a camera size outside 1..16384, or an order with a cell outside the blocks or repeated;
 * CVR_ERR_STATE for a block not finalized; CVR_ERR_LIMIT for UINT32_MAX cells or more;
 * CVR_ERR_NOMEM. */
cvr_status cvr_multiblock_verify_rays(cvr_ctx *ctx, const cvr_multiblock *mb, const cvr_camera *cam,
                                      const cvr_tf *tf, const cvr_order_ray_opts *opts, const uint32_t *cells,
                                      size_t count, cvr_order_ray_report *rep);

/* ---- writing a multi-block grid (src/grid/vtm_write.c, rules VW1-VW4; issue 31) ---- */

/** Write mb as a `.vtm` with one `.vts` per block (VW1-VW3 of src/grid/vtm_write.c), as ParaView
 * lays it out: out.vtm names out/out_0.vts ... (relative paths), the folder made when missing.
 * Each piece is cvr_vts_write's with opts: nopts 0 (the defaults, each block's own arrays), 1
 * (opts for every block: set no arrays there, blocks differ in size) or the number of blocks
 * (opts[b] for block b). The .vtm is written last, through the safe writer. CVR_ERR_ARG (NULL,
 * no blocks, a bad nopts, a name that gives no folder: VW3), CVR_ERR_IO (the folder, a write),
 * cvr_vts_write's errors naming the block. */
cvr_status cvr_vtm_write(cvr_ctx *ctx, const char *path, const cvr_multiblock *mb, const cvr_vts_write_opts *opts,
                         int nopts);
/** The name of the folder cvr_vtm_write puts the pieces of `path` in (VW1: "out" for
 * ".../out.vtm", "NAME_data" for another name), into out[cap]; CVR_ERR_ARG (VW3), CVR_ERR_LIMIT
 * (cap too small). Sets no message (a helper for callers that list or check the files). */
cvr_status cvr_vtm_pieces_folder(const char *path, char *out, size_t cap);
/** Every block of mb as a PLOT3D multi-grid XYZ file (and a Q file when q_path is not NULL:
 * every block must carry Q, else CVR_ERR_STATE naming the first that does not), by
 * cvr_plot3d_write in layout's byte order, real size and record markers (layout->multi_grid is
 * taken as 1; layout->iblank 1 writes IBLANK, 1 for blocks without one) (VW4). */
cvr_status cvr_multiblock_write_plot3d(cvr_ctx *ctx, const char *xyz_path, const char *q_path,
                                       const cvr_multiblock *mb, const cvr_plot3d_layout *layout);

/* ---- which block and cell drew a primitive of a multi-block draw (src/methods/mb_cells.c, MC1-MC3;
 * `cvr pick` on multi-block input, issue 31) ---- */

/** One cell's primitives in a multi-block draw: MS7's cvr_cell_primitives with its block. */
typedef struct cvr_mb_cell {
    int block;         /**< the block (0-based) */
    uint32_t cell;     /**< the cell, in the block's own numbering (cvr/grid.h) */
    uint64_t global;   /**< its global id: cvr_multiblock_cell_offset(mb, block) + cell */
    uint64_t position; /**< its place in the drawing order across the blocks */
    uint64_t first;    /**< its primitives' numbers (R24): first .. first + count - 1 */
    uint64_t count;    /**< how many primitives it submitted */
} cvr_mb_cell;
/** A record of the cells a multi-block draw drew, in drawing order (opaque; MC1). */
typedef struct cvr_mb_cells cvr_mb_cells;
/** An empty record into *out; CVR_ERR_ARG, CVR_ERR_NOMEM. */
cvr_status cvr_mb_cells_create(cvr_ctx *ctx, cvr_mb_cells **out);
/** Free it; accepts NULL. */
void cvr_mb_cells_destroy(cvr_mb_cells *c);
/** Empty it (MC3); accepts NULL. */
void cvr_mb_cells_clear(cvr_mb_cells *c);
/** The cells recorded (0 for NULL). */
size_t cvr_mb_cells_count(const cvr_mb_cells *c);
/** Record i (drawing order) into *out; CVR_ERR_ARG out of range or NULL. */
cvr_status cvr_mb_cells_get(const cvr_mb_cells *c, size_t i, cvr_mb_cell *out);
/** 1 and *out (may be NULL) when a recorded cell drew `primitive`, else 0 (and *out zeroed). */
int cvr_mb_cells_of_primitive(const cvr_mb_cells *c, uint64_t primitive, cvr_mb_cell *out);
/** cvr_renderer_draw_multiblock, also recording into `cells` (emptied first) which block and cell
 * drew each primitive (MS7 of every block's renderer, MC2): the same image and counters (each
 * block's cells drawn on one thread, as a recording renderer draws). CVR_ERR_ARG for NULL cells;
 * else cvr_renderer_draw_multiblock's errors. */
cvr_status cvr_renderer_draw_multiblock_recorded(cvr_ctx *ctx, const cvr_multiblock *mb, cvr_method_id method,
                                                 const cvr_tf *tf, const cvr_render_opts *opts, const cvr_camera *cam,
                                                 int threads, cvr_raster *raster, cvr_mb_draw_info *info,
                                                 cvr_mb_cells *cells);

#ifdef __cplusplus
}
#endif
#endif
