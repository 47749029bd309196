/* scalar_check.c — refuse a render whose colours would mean nothing (issue 14): a grid without a
 * scalar field, or a normalized transfer function bound to a scalar range of zero width. Both
 * used to give a solid image of the transfer function's top colour and a success status. The
 * renderer (cvr_renderer_draw) and the oracle (cvr_raycaster_render) call it before drawing.
 *   SC1  A grid has no scalar when its scalar is named "none": the PLOT3D reader's name for an
 *       XYZ file read without a Q file (the values are all 0). Give a Q file (or set a scalar
 *       with cvr_grid_set_scalar) first. A hand-made grid (cvr_grid_create) is taken to have
 *       the scalar its caller wrote.
 *   SC2  A grid whose scalar range has zero width (a constant scalar) under a normalized transfer
 *       function (file "space normalized", the default one) of two or more points that are bound
 *       to that zero-width range (cvr_tf_set_range(tf, v, v): all its points map to one value)
 *       is refused: every sample would take the colour of the function's last point. An
 *       absolute transfer function (or a one-point one) is evaluated as given, and a normalized
 *       one bound to a range of nonzero width means what it says, so a constant field renders
 *       with either. (A normalized function bound to a zero-width range over a grid that
 *       varies is not detected: the caller chose that range.) */
#include "view_internal.h"
#include "core/ctx_internal.h"
#include <string.h>

cvr_status cvr__check_tf_range(cvr_ctx *ctx, const cvr_tf *tf, double smin, double smax, const char *scalar,
                               const char *what)
{
    size_t n = cvr_tf_num_points(tf);
    const cvr_tf_point *p = cvr_tf_points_abs(tf);
    if (smin == smax && cvr_tf_is_normalized(tf) && n >= 2 && p && p[0].s == p[n - 1].s) { /* SC2 (sorted) */
        return cvr__error(ctx, CVR_ERR_ARG,
                          "%s: the normalized transfer function is bound to a scalar range of zero width (%.17g; "
                          "the grid's scalar '%s' spans %.17g .. %.17g): it would map every value to one colour; "
                          "use a scalar that varies, bind the function to a range of nonzero width "
                          "(cvr_tf_set_range), or use an absolute transfer function",
                          what, p[0].s, scalar, smin, smax);
    }
    return CVR_OK;
}

cvr_status cvr__check_scalar_tf(cvr_ctx *ctx, const cvr_grid *g, const cvr_tf *tf, const char *what)
{
    if (!g || !tf) return cvr__error(ctx, CVR_ERR_ARG, "%s: NULL grid or transfer function", what);
    if (!strcmp(cvr_grid_scalar_name(g), "none")) /* SC1 */
        return cvr__error(ctx, CVR_ERR_ARG,
                          "%s: the grid has no scalar field (a PLOT3D XYZ file read without a Q file): read it "
                          "with its Q file, or set a scalar with cvr_grid_set_scalar, before rendering",
                          what);
    double smin = 0.0, smax = 0.0;
    cvr_grid_scalar_range(g, &smin, &smax);
    return cvr__check_tf_range(ctx, tf, smin, smax, cvr_grid_scalar_name(g), what);
}
