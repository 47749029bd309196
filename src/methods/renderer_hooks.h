/* renderer_hooks.h — internal switches of the renderer for measurements and for the multi-block
 * renderer, not part of the public API (no cvr_ name, not exported from libcvr.so; static links
 * such as tools/bench use them).
 *   H7 cvr__renderer_set_b7(r, 0) turns rule B7 (src/methods/method_blend.c: with an 8-bit
 *      buffer, a consistent-multipass cell whose largest vertex beta is below 0.125 is drawn as
 *      one linear pass) off for the following draws, so every cell gets its two passes, as a
 *      float-only raster does; 1 (the default) turns it back on. While it is off, a draw that B7
 *      does not apply to (another blend, the paper's fit, a raster without an 8-bit buffer) is
 *      refused with CVR_ERR_ARG rather than silently unaffected. Used by tools/bench/bench_table1.c
 *      (Table 1 with and without B7, issue 27).
 *   H8 A draw in runs: cvr__renderer_run_begin(r, tf, opts, raster) makes cvr_renderer_draw's
 *      checks and the method's begin_draw for r's own order of the last set_view (so per-draw
 *      method state, as depthless's D2 "drawn" cells, sees all of it); then each
 *      cvr__renderer_run_cells(r, cells, count) draws exactly those cells of r's grid in that
 *      order (the MS4 loop, MS11 rows when count is large enough), queued into the raster
 *      without a flush; cvr__renderer_run_end(r) ends the draw (exact alpha off, the raster
 *      flushed; counters and timings of the whole draw, render_s from begin to end). Several
 *      renderers may hold draws in runs into one raster at once with the same options (their
 *      primitives reach the raster in the order of the calls). The cells are meant to be those
 *      of r's own order (the cells set_view prepared; the order across blocks holds exactly
 *      those). CVR_ERR_ARG for a cell outside the grid; CVR_ERR_STATE for runs outside a begun
 *      draw, a draw begun twice, a cvr_renderer_draw or set_view while one is open. With cell
 *      records on (MS7) a draw in runs records one span per cell drawn, its position its place
 *      in its run (src/methods/mb_cells.c, MC2), valid after run_end.
 *      Used by src/methods/renderer_multiblock.c (MBO7).
 *   H10 During a draw in runs: cvr__renderer_run_ready(r, c) is 1 when the draw draws cell c
 *      (selected and ready: depthless's D2), else 0 (also for no open draw or c outside the
 *      grid); cvr__renderer_run_skip_faces(r, skip) gives depthless, until run_end or the next
 *      call, per cell of r's grid a mask of faces not to draw (bit f = face f, grid.h's
 *      numbering; NULL: none; the array must live until run_end): D7 of
 *      src/methods/method_depthless.c. CVR_ERR_STATE outside a draw in runs, CVR_ERR_UNSUPPORTED
 *      for a mask given to another method. Used by src/methods/mb_faces.c (MBO8).
 *  H8d A run takes the parallel draw by screen rows (MS11) only when it holds 4,096 cells or
 *      more (RUN_PAR_MIN_CELLS in renderer.c): shorter runs are drawn on the caller's thread, as
 *      the parallel path's set-up per call outweighs what it shares out (the same bytes).
 *  H8b The order of a draw in runs given by the caller: cvr__renderer_create_orderless(...) is
 *      cvr_renderer_create without the renderer's own visibility order (its arrays and its O2
 *      flips are the order's cost; one is made on a first cvr_renderer_set_view, so the
 *      renderer still works as any other); cvr__renderer_set_view_cells(r, cam, cells, count)
 *      sets the view as set_view does (the points projected, the method's per-view structures
 *      built, MS2) with exactly `cells` as the order, kept (not copied: they must stay valid
 *      while the view is used), sort_s 0 and no cycles. CVR_ERR_ARG for a cell outside the
 *      grid or more cells than it has; CVR_ERR_STATE while a draw in runs is open. Used by the
 *      multi-block draw (MBO6: each block's cells in the order across the blocks), which so
 *      neither builds nor keeps eight orders it does not draw by.
 *  H11 cvr__mb_renderer_create(ctx, mb, method, threads, &mr), cvr__mb_renderer_set_view(mr, cam,
 *      order), cvr__mb_renderer_draw(mr, tf, opts, raster, info, rec) (rec NULL or a cell record,
 *      MC1-MC3), cvr__mb_renderer_destroy(mr): cvr_renderer_draw_multiblock's work split as a
 *      cvr_renderer's (made once, then per view the order and per-view structures, then draws),
 *      so a caller drawing many views of one multi-block grid makes the blocks' method instances
 *      and the order's grid-only part once; cvr_renderer_draw_multiblock(_recorded) is create,
 *      set_view, draw, destroy. The same bytes, counters, info and errors; mb must outlive mr
 *      and not change; a draw before a successful set_view is CVR_ERR_STATE. Used by
 *      tools/bench/bench_multiblock.c (issue 31: the same work as the one grid's kept renderer).
 *  H12 cvr__renderer_set_tet_parity(r, p) (p 0 or 1) offsets tetra's 5-tetrahedron split: cell
 *      (i, j, k) is split by the parity (i + j + k + p) mod 2 (T2 of method_tetra.c) from the
 *      next set_view on (the view held is dropped: a draw before it is CVR_ERR_STATE); 0 (the
 *      default) is the single grid's split. CVR_ERR_ARG for another p, CVR_ERR_UNSUPPORTED for
 *      another method, CVR_ERR_STATE during a draw in runs. Used by the multi-block draw (MBO10,
 *      src/methods/mb_parity.c), so blocks cut their shared faces as the one grid does.
 *   H9 cvr__renderer_draw_multiblock_blocks(...) is the multi-block drawing before the order
 *      across blocks (MBO1-MBO5 of src/methods/renderer_multiblock.c): the blocks back to front,
 *      each block's cells in its own visibility order, one renderer at a time; the arguments,
 *      errors and info of cvr_renderer_draw_multiblock (runs = components = the blocks). Kept to
 *      measure the order across blocks against it (tests/test_multiblock_render.c). */
#ifndef CVR_RENDERER_HOOKS_H
#define CVR_RENDERER_HOOKS_H
#include "cvr/method.h"
#include "cvr/multiblock.h"

/* H7: rule B7 on (1, default) or off (0) for r's following draws; CVR_ERR_ARG for other values. */
cvr_status cvr__renderer_set_b7(cvr_renderer *r, int on);

/* H8: a draw in runs of given cells: begin, any number of runs, end. */
cvr_status cvr__renderer_run_begin(cvr_renderer *r, const cvr_tf *tf, const cvr_render_opts *opts, cvr_raster *raster);
cvr_status cvr__renderer_run_cells(cvr_renderer *r, const uint32_t *cells, size_t count);
cvr_status cvr__renderer_run_end(cvr_renderer *r);
/* H8c: run_begin with cvr_renderer_draw's per-cell selection (NULL: every cell) for the whole
 * draw in runs: unselected cells are skipped (and counted skipped), depthless's D2 sees them as
 * not drawn; the array must live until run_end. */
cvr_status cvr__renderer_run_begin_select(cvr_renderer *r, const cvr_tf *tf, const cvr_render_opts *opts,
                                          cvr_raster *raster, const uint8_t *select);

/* H8b: a renderer without its own order; a view whose order is the caller's cells. */
cvr_status cvr__renderer_create_orderless(cvr_ctx *ctx, const cvr_grid *g, cvr_method_id m, cvr_renderer **out);
cvr_status cvr__renderer_set_view_cells(cvr_renderer *r, const cvr_camera *cam, const uint32_t *cells, size_t count);

/* H11: the multi-block draw's renderer kept from view to view (src/methods/renderer_multiblock.c). */
typedef struct cvr__mb_renderer cvr__mb_renderer;
cvr_status cvr__mb_renderer_create(cvr_ctx *ctx, const cvr_multiblock *mb, cvr_method_id method, int threads,
                                   cvr__mb_renderer **out);
cvr_status cvr__mb_renderer_set_view(cvr__mb_renderer *mr, const cvr_camera *cam, cvr_order_method order);
cvr_status cvr__mb_renderer_draw(cvr__mb_renderer *mr, const cvr_tf *tf, const cvr_render_opts *opts,
                                 cvr_raster *raster, cvr_mb_draw_info *info, cvr_mb_cells *rec);
void cvr__mb_renderer_destroy(cvr__mb_renderer *mr);

/* H12: tetra's split parity offset (0 or 1); cvr__tetra_set_parity is method_tetra.c's side. */
cvr_status cvr__renderer_set_tet_parity(cvr_renderer *r, int p);
void cvr__tetra_set_parity(void *tetra_method, int p);

/* H10: during a draw in runs: is cell c drawn; depthless's per-cell faces not to draw. */
int cvr__renderer_run_ready(const cvr_renderer *r, uint32_t c);
cvr_status cvr__renderer_run_skip_faces(cvr_renderer *r, const uint8_t *skip);

/* H9: the multi-block grid drawn block by block (the blocks back to front, MBO1-MBO4). */
cvr_status cvr__renderer_draw_multiblock_blocks(cvr_ctx *ctx, const cvr_multiblock *mb, cvr_method_id method,
                                               const cvr_tf *tf, const cvr_render_opts *opts, const cvr_camera *cam,
                                               int threads, cvr_raster *raster, cvr_mb_draw_info *info);

#endif
