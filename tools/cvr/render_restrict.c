/* render_restrict.c — `cvr render --box FX0,FY0,FZ0,FX1,FY1,FZ1 [--list-cells N] [--origins]`: the
 * paper's §5 restriction (only the cells whose origins lie in the box are drawn, the box given as
 * fractions of the grid's bounding box, as the paper's sliders) and inverse mapping (the
 * computational-space locations and values of the cells in the box, printed). */
#include "cli.h"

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

int cli_restrict(const char *sub, cvr_ctx *ctx, const cvr_grid *g, const double f[6], int list, uint8_t *select)
{
    double lo[3], hi[3], a[3], b[3];
    cvr_grid_bounds(g, lo, hi);
    for (int k = 0; k < 3; k++) {
        a[k] = lo[k] + f[k] * (hi[k] - lo[k]);
        b[k] = lo[k] + f[k + 3] * (hi[k] - lo[k]);
    }
    size_t count = 0;
    if (cvr_restrict_box(ctx, g, a, b, select, &count)) {
        cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
        return -1;
    }
    if (list < 0) return 0; /* the selection only, nothing printed (cvr explore) */
    const size_t nc = cvr_grid_num_cells(g);
    printf("restrict: box [%g, %g] x [%g, %g] x [%g, %g]: %zu of %zu cells\n", a[0], b[0], a[1], b[1], a[2], b[2], count,
           nc);
    /* S2, the inverse map: where in the computational grid the drawn cells are */
    size_t shown = 0;
    for (size_t c = 0; c < nc && shown < (size_t)list; c++) {
        if (!select[c]) continue;
        cvr_cell_info ci;
        cvr_cell_info_get(g, c, &ci);
        printf("cell %d %d %d  origin %.6g %.6g %.6g  value %.6g  range %.6g .. %.6g\n", ci.i, ci.j, ci.k, ci.origin[0],
               ci.origin[1], ci.origin[2], ci.value, ci.vmin, ci.vmax);
        shown++;
    }
    if (list > 0 && count > shown) printf("(%zu more)\n", count - shown);
    return 0;
}
