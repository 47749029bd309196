/* mb_split.h — the multi-block tests' split-grid fixture (issue 31): a grid cut into
 * point-matched blocks with cvr_grid_extract (neighbouring blocks share the plane of points at
 * each cut), and the synthetic grid with Q data their PLOT3D files are written from. Test
 * support only: the split functions assert with cmocka. */
#ifndef CVR_TEST_MB_SPLIT_H
#define CVR_TEST_MB_SPLIT_H
#include "cvr.h"

/* g split along axis ax (0 = i, 1 = j, 2 = k) at the point indices cuts[0 .. ncut), ncut + 1
 * blocks; reversed: the blocks added last first. */
cvr_multiblock *tu_mb_split(const cvr_grid *g, int ax, const int *cuts, int ncut, int reversed);

/* g split 2 x 2 x 2 at the middle point (n - 1) / 2 of each axis; block b is the upper half
 * along axis a where bit a of b is set (as tools/bench/bench_multiblock.c's). */
cvr_multiblock *tu_mb_split8(const cvr_grid *g);

/* The synthetic grid `spec` with Q data (5 values a point): density = the synthetic scalar + 1,
 * momentum 0, energy 2.5; function 100 (density) selected with the default gamma and R. NULL on
 * failure (no assertion: for setup functions). */
cvr_grid *tu_mb_synth_q(const char *spec);

#endif
