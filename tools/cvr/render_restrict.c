/* render_restrict.c — `cvr render --box FX0,FY0,FZ0,FX1,FY1,FZ1 [--list-cells N] [--origins]`: the
 * paper's §5 restriction (only the cells whose origins lie in the box are drawn, the box given as
 * fractions of the grid's bounding box, as the paper's sliders) and inverse mapping (the
 * computational-space locations and values of the cells in the box, printed). On a multi-block
 * input the box is fractions of the bounding box of every block and each block's cells are
 * listed with their block (cli_mb_render.h). */
#include "cli_mb_render.h"

int cli_parse_box(const char *sub, const char *arg, double f[6])
{
    if (cli_parse_list(arg, f, 6) != 6) {
        cli_error(sub, "--box: expected FX0,FY0,FZ0,FX1,FY1,FZ1 (6 numbers), got '%s'", arg);
        return -1;
    }
    for (int a = 0; a < 3; a++)
        if (!(f[a] >= 0.0 && f[a] <= f[a + 3] && f[a + 3] <= 1.0)) {
            cli_error(sub, "--box: fractions of the bounding box with 0 <= low <= high <= 1 expected, got '%s'", arg);
            return -1;
        }
    return 0;
}

/* the box's corners a, b in world coordinates: lo + f (hi - lo) per axis */
static void box_corners(const double lo[3], const double hi[3], const double f[6], double a[3], double b[3])
{
    for (int k = 0; k < 3; k++) {
        a[k] = lo[k] + f[k] * (hi[k] - lo[k]);
        b[k] = lo[k] + f[k + 3] * (hi[k] - lo[k]);
    }
}

/* S2, the inverse map: up to `room` of g's selected cells printed (block >= 0: named); returns
 * how many were */
static size_t list_selected(const cvr_grid *g, int block, const uint8_t *select, size_t room)
{
    const size_t nc = cvr_grid_num_cells(g);
    size_t shown = 0;
    for (size_t c = 0; c < nc && shown < room; c++) {
        if (!select[c]) continue;
        cvr_cell_info ci;
        cvr_cell_info_get(g, c, &ci);
        if (block >= 0) printf("block %d ", block);
        printf("cell %d %d %d  origin %.6g %.6g %.6g  value %.6g  range %.6g .. %.6g\n", ci.i, ci.j, ci.k, ci.origin[0],
               ci.origin[1], ci.origin[2], ci.value, ci.vmin, ci.vmax);
        shown++;
    }
    return shown;
}

int cli_restrict(const char *sub, cvr_ctx *ctx, const cvr_grid *g, const double f[6], int list, uint8_t *select)
{
    double lo[3], hi[3], a[3], b[3];
    cvr_grid_bounds(g, lo, hi);
    box_corners(lo, hi, f, a, b);
    size_t count = 0;
    if (cvr_restrict_box(ctx, g, a, b, select, &count)) {
        cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
        return -1;
    }
    if (list < 0) return 0; /* the selection only, nothing printed (cvr explore) */
    const size_t nc = cvr_grid_num_cells(g);
    printf("restrict: box [%g, %g] x [%g, %g] x [%g, %g]: %zu of %zu cells\n", a[0], b[0], a[1], b[1], a[2], b[2], count,
           nc);
    const size_t shown = list_selected(g, -1, select, (size_t)list);
    if (list > 0 && count > shown) printf("(%zu more)\n", count - shown);
    return 0;
}

int cli_restrict_blocks(const char *sub, cvr_ctx *ctx, const cvr_multiblock *mb, const double f[6], int list,
                        uint8_t *select)
{
    double lo[3], hi[3], a[3], b[3];
    cvr_multiblock_bounds(mb, lo, hi); /* the box the camera fits: a point-matched split's is the one grid's */
    box_corners(lo, hi, f, a, b);
    const int nb = cvr_multiblock_num_blocks(mb);
    size_t count = 0;
    for (int k = 0; k < nb; k++) {
        size_t n = 0;
        if (cvr_restrict_box(ctx, cvr_multiblock_block(mb, k), a, b, select + cvr_multiblock_cell_offset(mb, k), &n)) {
            cli_error(sub, "block %d of %d: %s", k, nb, cvr_ctx_errmsg(ctx));
            return -1;
        }
        count += n;
    }
    if (list < 0) return 0;
    printf("restrict: box [%g, %g] x [%g, %g] x [%g, %g]: %zu of %zu cells (%d blocks)\n", a[0], b[0], a[1], b[1], a[2],
           b[2], count, cvr_multiblock_num_cells(mb), nb);
    size_t shown = 0;
    for (int k = 0; k < nb && shown < (size_t)list; k++)
        shown += list_selected(cvr_multiblock_block(mb, k), k, select + cvr_multiblock_cell_offset(mb, k),
                               (size_t)list - shown);
    if (list > 0 && count > shown) printf("(%zu more)\n", count - shown);
    return 0;
}

int cli_draw_origins_blocks(const char *sub, cvr_ctx *ctx, const cvr_multiblock *mb, const cvr_camera *cam,
                            const cvr_tf *tf, const uint8_t *select, cvr_raster *ra)
{
    const int nb = cvr_multiblock_num_blocks(mb);
    for (int k = 0; k < nb; k++)
        if (cvr_draw_cell_origins(ctx, cvr_multiblock_block(mb, k), cam, tf,
                                  select ? select + cvr_multiblock_cell_offset(mb, k) : NULL, ra, NULL)) {
            cli_error(sub, "block %d of %d: %s", k, nb, cvr_ctx_errmsg(ctx));
            return -1;
        }
    if (cvr_raster_flush(ra)) {
        cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
        return -1;
    }
    return 0;
}
