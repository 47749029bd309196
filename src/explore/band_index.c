/* band_index.c — the paper's §4 banded transfer functions: the 256 × 256 min/max cell index
 * (B1), the selection of the cells a band can make visible (B2) and the single-band transfer
 * function (B3). Rules B1-B3 are stated in include/cvr/band.h. */
#include "cvr/band.h"
#include "core/ctx_internal.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define NB 256
#define BLANKED UINT32_MAX /* a blanked cell's key: no bucket (row * 256 + column < 2^16) */

struct cvr_band_index {
    size_t ncells;
    double smin, scale;   /* bin(v) = floor((v - smin) * scale), clamped */
    uint32_t *start;      /* NB * NB + 1 bucket offsets into cells */
    uint32_t *cells;      /* unblanked cells, bucket after bucket, ascending within each */
};

int cvr_band_index_bin(const cvr_band_index *idx, double v)
{
    if (!idx) return 0;
    double t = (v - idx->smin) * idx->scale;
    if (!(t > 0.0)) return 0; /* also NaN */
    if (t >= NB - 1) return NB - 1;
    return (int)t; /* t in (0, 255): truncation is floor */
}

cvr_status cvr_band_index_create(cvr_ctx *ctx, const cvr_grid *g, cvr_band_index **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "band index: NULL output pointer");
    *out = NULL;
    if (!g) return cvr__error(ctx, CVR_ERR_ARG, "band index: NULL grid");
    const size_t nc = cvr_grid_num_cells(g);
    if (nc > UINT32_MAX) return cvr__error(ctx, CVR_ERR_DIMS, "band index: %zu cells (at most 2^32 - 1)", nc);
    cvr_band_index *idx = calloc(1, sizeof *idx);
    uint32_t *key = malloc((nc ? nc : 1) * sizeof *key); /* row * 256 + column, or BLANKED */
    if (idx) {
        idx->start = calloc(NB * NB + 1, sizeof *idx->start);
        idx->cells = malloc((nc ? nc : 1) * sizeof *idx->cells);
    }
    if (!idx || !key || !idx->start || !idx->cells) {
        free(key);
        cvr_band_index_destroy(idx);
        return cvr__error(ctx, CVR_ERR_NOMEM, "band index: out of memory for %zu cells", nc);
    }
    idx->ncells = nc;
    double smin, smax;
    cvr_grid_scalar_range(g, &smin, &smax);
    idx->smin = smin;
    idx->scale = smax > smin ? NB / (smax - smin) : 0.0;
    /* counting sort by bucket: ascending cell order within each bucket */
    for (size_t c = 0; c < nc; c++) {
        if (cvr_grid_cell_blanked(g, c)) {
            key[c] = BLANKED;
            continue;
        }
        double lo, hi;
        cvr_grid_cell_range(g, c, &lo, &hi);
        key[c] = (uint32_t)(cvr_band_index_bin(idx, lo) * NB + cvr_band_index_bin(idx, hi));
        idx->start[key[c] + 1]++;
    }
    for (size_t b = 0; b < NB * NB; b++) idx->start[b + 1] += idx->start[b];
    uint32_t *fill = malloc(NB * NB * sizeof *fill);
    if (!fill) {
        free(key);
        cvr_band_index_destroy(idx);
        return cvr__error(ctx, CVR_ERR_NOMEM, "band index: out of memory for %zu cells", nc);
    }
    memcpy(fill, idx->start, NB * NB * sizeof *fill);
    for (size_t c = 0; c < nc; c++)
        if (key[c] != BLANKED) idx->cells[fill[key[c]]++] = (uint32_t)c;
    free(fill);
    free(key);
    *out = idx;
    return CVR_OK;
}

void cvr_band_index_destroy(cvr_band_index *idx)
{
    if (!idx) return;
    free(idx->start);
    free(idx->cells);
    free(idx);
}

size_t cvr_band_index_bucket(const cvr_band_index *idx, int row, int column, const uint32_t **cells)
{
    if (cells) *cells = NULL;
    if (!idx || row < 0 || row >= NB || column < 0 || column >= NB) return 0;
    const size_t b = (size_t)row * NB + (size_t)column;
    if (cells) *cells = idx->cells + idx->start[b];
    return idx->start[b + 1] - idx->start[b];
}

cvr_status cvr_band_index_select(cvr_ctx *ctx, const cvr_band_index *idx, double lo, double hi, uint8_t *select,
                                 size_t *count)
{
    if (!idx || !select) return cvr__error(ctx, CVR_ERR_ARG, "band select: NULL index or selection");
    if (!isfinite(lo) || !isfinite(hi) || lo > hi)
        return cvr__error(ctx, CVR_ERR_ARG, "band select: band [%g, %g] is not a finite interval", lo, hi);
    memset(select, 0, idx->ncells);
    /* B2: bin is monotone, so a cell whose range meets [lo, hi] (max >= lo, min <= hi) has
     * bin(max) >= bin(lo) and bin(min) <= bin(hi): rows <= bin(hi) and columns >= bin(lo) keep
     * it. Cells of the buckets on those two boundary lines may still miss the band. */
    const int rmax = cvr_band_index_bin(idx, hi), cmin = cvr_band_index_bin(idx, lo);
    size_t n = 0;
    for (int r = 0; r <= rmax; r++)
        for (int c = cmin > r ? cmin : r; c < NB; c++) { /* column >= row: max >= min */
            const size_t b = (size_t)r * NB + (size_t)c;
            for (uint32_t k = idx->start[b]; k < idx->start[b + 1]; k++) select[idx->cells[k]] = 1;
            n += idx->start[b + 1] - idx->start[b];
        }
    if (count) *count = n;
    return CVR_OK;
}

cvr_status cvr_tf_create_band(cvr_ctx *ctx, double centre, double half_width, const double rgb[3], double opacity,
                              cvr_tf **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "band transfer function: NULL output pointer");
    *out = NULL;
    if (!rgb) return cvr__error(ctx, CVR_ERR_ARG, "band transfer function: NULL colour");
    int ok = isfinite(centre) && isfinite(half_width) && half_width > 0.0 && isfinite(opacity) && opacity >= 0.0 &&
             isfinite(centre - half_width) && isfinite(centre + half_width) && centre - half_width < centre &&
             centre < centre + half_width;
    for (int k = 0; k < 3; k++) ok &= rgb[k] >= 0.0 && rgb[k] <= 1.0;
    if (!ok)
        return cvr__error(ctx, CVR_ERR_ARG,
                          "band transfer function: centre %g, half width %g (> 0), opacity %g (>= 0), colour in [0, 1] "
                          "expected",
                          centre, half_width, opacity);
    const cvr_tf_point pts[3] = {{centre - half_width, rgb[0], rgb[1], rgb[2], 0.0},
                                 {centre, rgb[0], rgb[1], rgb[2], opacity},
                                 {centre + half_width, rgb[0], rgb[1], rgb[2], 0.0}};
    return cvr_tf_create(ctx, pts, 3, 0, out);
}
