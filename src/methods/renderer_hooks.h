/* renderer_hooks.h — internal switches of the renderer for measurements, not part of the public
 * API (no cvr_ name, not exported from libcvr.so; static links such as tools/bench use them).
 *   H7 cvr__renderer_set_b7(r, 0) turns rule B7 (src/methods/method_blend.c: with an 8-bit
 *      buffer, a consistent-multipass cell whose largest vertex beta is below 0.125 is drawn as
 *      one linear pass) off for the following draws, so every cell gets its two passes, as a
 *      float-only raster does; 1 (the default) turns it back on. While it is off, a draw that B7
 *      does not apply to (another blend, the paper's fit, a raster without an 8-bit buffer) is
 *      refused with CVR_ERR_ARG rather than silently unaffected. Used by tools/bench/bench_table1.c
 *      (Table 1 with and without B7, issue 27). */
#ifndef CVR_RENDERER_HOOKS_H
#define CVR_RENDERER_HOOKS_H
#include "cvr/method.h"

/* H7: rule B7 on (1, default) or off (0) for r's following draws; CVR_ERR_ARG for other values. */
cvr_status cvr__renderer_set_b7(cvr_renderer *r, int on);

#endif
