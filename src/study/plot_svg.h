/* plot_svg.h — a small, dependency-free SVG 1.1 plot writer for `cvr study` (internal).
 *
 * One plot per document: a title, a rectangular plot area with axes, nice ticks (1/2/5 x 10^n
 * on linear axes; decades with minor ticks at 2..9 on log10 axes), tick labels, axis labels,
 * one polyline-with-markers per series (a fixed palette of 8 colours and 8 marker shapes,
 * cycling), a legend box, and a caption (e.g. the command line) at the bottom in a smaller font.
 * Output bytes depend only on the arguments: no locale, no clock, numbers formatted by hand.
 *
 * Document structure (what tests and readers can rely on):
 *   <svg xmlns="http://www.w3.org/2000/svg" version="1.1" width=W height=H viewBox="0 0 W H">
 *     <title>TITLE</title>
 *     <defs><clipPath id="cvr-plot-area"><rect .../></clipPath></defs>
 *     <rect class="background" .../>
 *     <text class="title" ...>TITLE</text>
 *     <g class="grid"> faint <line>s at the major ticks </g>
 *     <g class="axes"> <rect class="frame"/>, then per axis
 *        <g class="x-axis" data-scale="linear|log"> / <g class="y-axis" data-scale="...">
 *          <line class="tick" data-value="V"/> <text class="tick-label">V</text> (major ticks),
 *          <line class="minor-tick"/> (log axes), <text class="axis-label">LABEL</text>
 *     </g>
 *     <g class="series" data-series="NAME" data-points="N" clip-path="url(#cvr-plot-area)">
 *       <title>NAME</title>
 *       <polyline class="line" points="x,y x,y ..."/>   one per unbroken run of >= 2 points
 *                                                       (none when markers_only)
 *       <g class="markers"> one marker element per drawable point:
 *          <circle>/<rect>/<path>, each with class="marker" </g>
 *     </g>                                              (one such <g> per series, in order)
 *     <text class="no-data">no data</text>              only when no point is drawable
 *     <g class="legend"> <rect class="legend-box"/>, <text class="legend-heading"> lines with the
 *        words every name shares (when some are), then per series
 *        <g class="legend-entry" data-legend="NAME"> swatch line, marker, one <text> per line of
 *        what differs </g>
 *     </g>                          (plot_svg.c P1, P2: no text is cut; a tall legend makes the
 *                                    canvas taller than asked; the caption alone is ellipsised)
 *     <text class="caption">CAPTION</text>              one or more lines, ellipsised to fit
 *   </svg>
 * All text is escaped (& < > " '). A point is drawable when x and y are finite (and > 0 on a
 * log axis); an undrawable point breaks the polyline (a gap). data-points counts drawable
 * points, which equals the number of class="marker" elements of the series. data-series appears
 * on the series' <g> only (the legend uses data-legend), so it finds each series exactly once.
 * A NULL name is written "series N" (N from 1). Major ticks' data-value is their label text:
 * linear ticks are 1, 2 or 5 x 10^n apart; log ticks are decades ("0.01", "1", "1000", "1e-7",
 * "1e9": plain from 1e-4 to 1e5), thinned to at most about 9 labelled decades. Degenerate data
 * (one value, all equal, nothing drawable) get a widened range; a linear axis ends within
 * +-1e300 (a point beyond is drawn outside the area and clipped).
 */
#ifndef CVR_STUDY_PLOT_SVG_H
#define CVR_STUDY_PLOT_SVG_H
#include "cvr/status.h"
#include <stddef.h>

typedef struct cvr__plot_series {
    const char *name;        /* legend text (UTF-8, escaped on output) */
    size_t n;
    const double *x, *y;     /* n points, drawn in the given order as a polyline with markers;
                                a non-finite point (or <= 0 on a log axis) breaks the line (gap) */
} cvr__plot_series;

typedef struct cvr__plot {
    const char *title, *xlabel, *ylabel;
    const char *caption;     /* e.g. the command line; wrapped/ellipsised to fit, escaped */
    int xlog, ylog;          /* 1 log10 axis, 0 linear, -1 auto: log when every finite value
                                is > 0 and max/min >= 100 */
    int width, height;       /* pixels; 0 = 720 x 480 */
    int markers_only;        /* 1: markers without lines (scatter) */
} cvr__plot;

/* Writes path (write to a temp name then rename) with the plot; CVR_ERR_IO with the path in the
 * message on failure, CVR_ERR_ARG for NULL/bad args; ns may be 0 (an empty plot with "no data");
 * series with n == 0 appear in the legend only. */
cvr_status cvr__plot_svg_write(cvr_ctx *ctx, const char *path, const cvr__plot *p,
                               const cvr__plot_series *s, size_t ns);

/* The same document into a malloc'd NUL-terminated string *out (for tests). */
cvr_status cvr__plot_svg_string(cvr_ctx *ctx, const cvr__plot *p, const cvr__plot_series *s,
                                size_t ns, char **out);

#endif
