/* restrict.c — the paper's §5 restriction and inverse mapping: the box selection of cells by
 * their origins (S1), the inverse map of a cell (S2) and the cell origins drawn as points (S3).
 * Rules S1-S3 are stated in include/cvr/restrict.h. */
#include "cvr/restrict.h"
#include "core/ctx_internal.h"
#include "methods/method_internal.h"
#include <math.h>
#include <string.h>

static void origin_of(const cvr_grid *g, size_t cell, size_t *point)
{
    size_t pts[8];
    cvr_grid_cell_points(g, cell, pts);
    *point = pts[0];
}

cvr_status cvr_restrict_box(cvr_ctx *ctx, const cvr_grid *g, const double lo[3], const double hi[3], uint8_t *select,
                            size_t *count)
{
    if (!g || !lo || !hi || !select) return cvr__error(ctx, CVR_ERR_ARG, "restrict: NULL grid, box or selection");
    for (int a = 0; a < 3; a++)
        if (!isfinite(lo[a]) || !isfinite(hi[a]) || lo[a] > hi[a])
            return cvr__error(ctx, CVR_ERR_ARG, "restrict: box axis %d [%g, %g] is not a finite interval", a, lo[a],
                              hi[a]);
    const double *xyz = cvr_grid_xyz_const(g);
    const size_t nc = cvr_grid_num_cells(g);
    size_t n = 0;
    for (size_t c = 0; c < nc; c++) {
        size_t p;
        origin_of(g, c, &p);
        const double *o = xyz + 3 * p;
        const int in = !cvr_grid_cell_blanked(g, c) && o[0] >= lo[0] && o[0] <= hi[0] && o[1] >= lo[1] &&
                       o[1] <= hi[1] && o[2] >= lo[2] && o[2] <= hi[2];
        select[c] = (uint8_t)in;
        n += (size_t)in;
    }
    if (count) *count = n;
    return CVR_OK;
}

void cvr_cell_info_get(const cvr_grid *g, size_t cell, cvr_cell_info *out)
{
    memset(out, 0, sizeof *out);
    if (!g || cell >= cvr_grid_num_cells(g)) return;
    size_t p;
    origin_of(g, cell, &p);
    cvr_grid_cell_ijk(g, cell, &out->i, &out->j, &out->k);
    memcpy(out->origin, cvr_grid_xyz_const(g) + 3 * p, sizeof out->origin);
    out->value = cvr_grid_scalar_const(g)[p];
    cvr_grid_cell_range(g, cell, &out->vmin, &out->vmax);
}

cvr_status cvr_draw_cell_origins(cvr_ctx *ctx, const cvr_grid *g, const cvr_camera *cam, const cvr_tf *tf,
                                 const uint8_t *select, cvr_raster *raster, size_t *drawn)
{
    if (drawn) *drawn = 0;
    if (!g || !cam || !tf || !raster) return cvr__error(ctx, CVR_ERR_ARG, "cell origins: NULL argument");
    cvr_status s = cvr_raster_blend(raster, CVR_BF_ONE, CVR_BF_ZERO);
    if (s != CVR_OK) return s;
    const double *xyz = cvr_grid_xyz_const(g), *sc = cvr_grid_scalar_const(g);
    const double nearz = -cvr__camera_near(cam);
    const size_t nc = cvr_grid_num_cells(g);
    size_t n = 0;
    for (size_t c = 0; c < nc; c++) {
        if (select ? !select[c] : cvr_grid_cell_blanked(g, c)) continue;
        size_t p;
        origin_of(g, c, &p);
        double w[3], rgba[4];
        cvr_camera_project(cam, xyz + 3 * p, w);
        if (cam->perspective && !(w[2] <= nearz)) continue; /* as the methods' F10 */
        cvr_tf_eval(tf, sc[p], rgba);
        cvr_vertex v = {(float)w[0], (float)w[1], (float)w[2], (float)rgba[0], (float)rgba[1], (float)rgba[2], 1.0f};
        s = cvr_raster_point(raster, &v);
        if (s != CVR_OK) return s;
        n++;
    }
    if (drawn) *drawn = n;
    return CVR_OK;
}
