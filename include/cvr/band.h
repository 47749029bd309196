/** @file cvr/band.h
 * @brief Banded transfer functions (paper §4): a single-band transfer function (an isosceles
 * triangle of opacity around a centre value) and the 256 × 256 min/max cell index that finds the
 * cells a band can make visible, so that only they are drawn (the renderer's per-cell selection).
 * @code{.unparsed}
 * cvr/band.h — banded transfer functions (paper §4): a single-band transfer function (an
 * isosceles triangle of opacity around a centre value) and the 256 × 256 min/max cell index that
 * finds the cells a band can make visible, so that only they are drawn (the renderer's per-cell
 * selection). Cycling the band is a loop over centres: each step is a select and a draw.
 * @endcode */
#ifndef CVR_BAND_H
#define CVR_BAND_H

#include "cvr/grid.h"
#include "cvr/status.h"
#include "cvr/transfer.h"
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** B1: the index. Each unblanked cell goes to bucket (row, column) = (bin(cell min), bin(cell
 * max)) of a 256 × 256 array, bin(v) = floor(256 (v − smin) / (smax − smin)) clamped to 0..255
 * over the grid's scalar range [smin, smax] (all cells in bin 0 when smax = smin); buckets hold
 * their cells in ascending index order. Built once per grid (the scalar must not change). */
typedef struct cvr_band_index cvr_band_index;
/** Build the index of g (B1) into *out. CVR_ERR_ARG for NULL, CVR_ERR_DIMS for 2^32 cells or more,
 * CVR_ERR_NOMEM. */
cvr_status cvr_band_index_create(cvr_ctx *ctx, const cvr_grid *g, cvr_band_index **out);
/** Free an index; accepts NULL. */
void cvr_band_index_destroy(cvr_band_index *idx); /* accepts NULL */

/** The bin of a scalar value (B1). */
int cvr_band_index_bin(const cvr_band_index *idx, double v);
/** Cells in bucket (row, column), 0 for a row or column outside 0..255. */
size_t cvr_band_index_bucket(const cvr_band_index *idx, int row, int column, const uint32_t **cells);

/** B2: the cells a band [lo, hi] may make visible: columns >= bin(lo), and within them rows <=
 * bin(hi) (the paper's rule): every cell whose scalar range meets [lo, hi] is selected (a cell
 * left out has all 8 corner values below lo or above hi). select[0 .. ncells) is set to 1 for
 * the chosen cells and 0 for the rest; *count (may be NULL) gets their number. CVR_ERR_ARG for
 * lo > hi, a non-finite bound or NULL select. */
cvr_status cvr_band_index_select(cvr_ctx *ctx, const cvr_band_index *idx, double lo, double hi, uint8_t *select,
                                 size_t *count);

/** B3: the single-band transfer function: colour (r, g, b) throughout, opacity rising linearly
 * from 0 at centre − half_width to `opacity` at the centre and back to 0 at centre +
 * half_width, 0 outside (absolute scalar values). Zero opacity outside the band means that the
 * cells B2 leaves out contribute nothing, so a render of the selection equals a render of all
 * cells byte for byte. CVR_ERR_ARG for half_width <= 0, opacity < 0, a colour outside [0, 1] or
 * a non-finite argument. */
cvr_status cvr_tf_create_band(cvr_ctx *ctx, double centre, double half_width, const double rgb[3], double opacity,
                              cvr_tf **out);

#ifdef __cplusplus
}
#endif
#endif
