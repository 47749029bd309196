/* cli_mb_render.h — `cvr render`'s §4 band and §5 box over every block of a multi-block input
 * (issue 31; render_band.c, render_restrict.c): one selection per block, drawn in the one
 * visibility order across the blocks (cvr_renderer_draw_multiblock_select). */
#ifndef CVR_CLI_MB_RENDER_H
#define CVR_CLI_MB_RENDER_H
#include "cli.h"

/* §5 over every block: the box is fractions of the bounding box of every block (the box the
 * camera fits), a cell selected when its origin lies in it (cvr_restrict_box per block).
 * select[cvr_multiblock_num_cells(mb)]: block b's cells at cvr_multiblock_cell_offset(mb, b).
 * Prints the count and up to `list` cells (as "block B cell I J K ..."); list < 0 prints
 * nothing (cvr explore). 0, or -1 printed. */
int cli_restrict_blocks(const char *sub, cvr_ctx *ctx, const cvr_multiblock *mb, const double f[6], int list,
                        uint8_t *select);

/* §4 over every block: the band's transfer function over the scalar range of every block (the
 * same for every block), each block's cells chosen by its own band index (B1-B2); mask NULL or a
 * selection laid out as cli_restrict_blocks's (--box: the cells of both); index NULL (made here)
 * or one index per block, kept by the caller; held as cli_render_band's (cvr explore: one frame
 * into memory, nothing printed; held->index is not read). */
int cli_render_band_blocks(const char *sub, cvr_ctx *ctx, const cvr_multiblock *mb, cvr_raster *ra, cvr_fb *fb,
                           const cvr_tf *tf, const cvr_render_opts *ro, int threads, const cli_band *b,
                           const char *outpath, int is_png, int timings, const uint8_t *mask, int origins,
                           const cvr_camera *cam, cvr_band_index *const *index, const cli_band_held *held);

/* --origins over every block: each block's selected cells' origins (select laid out as above,
 * NULL: every cell), block by block, then the raster flushed. 0, or -1 printed. */
int cli_draw_origins_blocks(const char *sub, cvr_ctx *ctx, const cvr_multiblock *mb, const cvr_camera *cam,
                            const cvr_tf *tf, const uint8_t *select, cvr_raster *ra);
#endif
