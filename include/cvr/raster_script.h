/** @file cvr/raster_script.h
 * @brief The plain-text primitive list of `cvr raster`: one command per line (size, clear, blend,
 * dither, product, tri, quad, poly, point, line), drawn through the emulated VGX pipeline of
 * cvr/raster.h.
 * @code{.unparsed}
 * cvr/raster_script.h — the plain-text primitive list of `cvr raster`: one command per line
 * (size, clear, blend, dither, product, tri, quad, poly, point, line), drawn through the
 * emulated VGX pipeline of cvr/raster.h. The grammar is at the top of src/raster/raster_script.c
 * and in docs/pipeline.md.
 * @endcode */
#ifndef CVR_RASTER_SCRIPT_H
#define CVR_RASTER_SCRIPT_H

#include "cvr/raster.h"
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Largest framebuffer side a script may ask for (`size`). */
#define CVR_SCRIPT_MAX_SIZE 16384
/** Largest vertex count of a script's `poly`. */
#define CVR_SCRIPT_MAX_POLY 1024

/** Run a script held in `text` (NUL-terminated). source_name names it in messages
 * ("NAME:LINE: message"; NULL -> "<script>"). A framebuffer of the script's size (256 x 256
 * when it has no `size` line) in `mode` is created, cleared to 0 and drawn with `threads`
 * threads (0 = all cores); *out_fb receives it (free with cvr_fb_destroy) and *stats, when
 * not NULL, the totals of the whole script. On error *out_fb is NULL. Errors: CVR_ERR_PARSE
 * for malformed lines, CVR_ERR_ARG, CVR_ERR_NOMEM, CVR_ERR_LIMIT when the text, the "size" or
 * the number of primitives is over the context's limits (cvr/limits.h). */
cvr_status cvr_raster_script_run(cvr_ctx *ctx, const char *text, const char *source_name, cvr_fb_mode mode,
                                 int threads, cvr_fb **out_fb, cvr_raster_stats *stats);

/** cvr_raster_script_run with a precision trace (cvr/raster.h, R23-R26) attached to the
 * script's raster from its creation: the trace's primitive numbers (R24) are then the script's
 * primitive commands (tri, quad, poly, point, line) counted from 0 in file order. The trace
 * takes the script's framebuffer size (CVR_ERR_ARG, naming the line of the first command, when
 * its probed pixel is outside it). trace NULL: exactly cvr_raster_script_run. */
cvr_status cvr_raster_script_run_traced(cvr_ctx *ctx, const char *text, const char *source_name, cvr_fb_mode mode,
                                        int threads, cvr_trace *trace, cvr_fb **out_fb, cvr_raster_stats *stats);

/** The same for a file (read whole; CVR_ERR_IO when it cannot be read). */
cvr_status cvr_raster_script_file(cvr_ctx *ctx, const char *path, cvr_fb_mode mode, int threads, cvr_fb **out_fb,
                                  cvr_raster_stats *stats);

#ifdef __cplusplus
}
#endif
#endif
