/* cli_multiblock.h — `cvr info` on a multi-block input (info_multiblock.c, issue 31). */
#ifndef CVR_CLI_MULTIBLOCK_H
#define CVR_CLI_MULTIBLOCK_H
#include "cli.h"

/* Print the blocks of mb (text or --json) as `cvr info` does: src names the input, xl/ql the
 * PLOT3D layouts (NULL for a .vtm; ql NULL without a Q file). Returns the exit status. */
int cli_info_multiblock(cvr_ctx *ctx, const char *src, cvr_multiblock *mb, const cvr_plot3d_layout *xl,
                        const cvr_plot3d_layout *ql, int json);
#endif
