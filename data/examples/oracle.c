/* oracle.c — README example: the exact oracle of a synthetic grid written to truth.exr.
 * Valid C11 and C++ (tests/test_install.c builds it both ways against an installed cvr). */
#include <stdio.h>
#include "cvr.h"

int main(void)
{
    cvr_ctx *ctx = NULL;
    cvr_grid *g = NULL;
    cvr_tf *tf = NULL;
    cvr_image truth = {0, 0, CVR_PIXEL_F32, NULL, NULL};
    cvr_camera cam;
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;          /* 512 x 512, azimuth 30, elevation 20 */
    cvr_raycast_opts ro = CVR_RAYCAST_OPTS_INIT;        /* the exact oracle */
    double lo[3], hi[3], smin, smax;
    cvr_ctx_create(&ctx);
    if (cvr_grid_synthetic(ctx, "warped:9x9x9", &g) || cvr_tf_create_default(ctx, &tf)) goto fail;
    cvr_grid_bounds(g, lo, hi);
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    if (cvr_camera_fit(ctx, &vp, lo, hi, &cam)) goto fail;
    ro.unit_distance = 0.0;                             /* the grid's default */
    if (cvr_raycast_render(ctx, g, tf, &cam, &ro, &truth, NULL)) goto fail;
    if (cvr_image_write(ctx, "truth.exr", &truth)) goto fail;
    cvr_image_free(&truth);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
    return 0;
fail:
    fprintf(stderr, "%s: %s\n", cvr_status_str(cvr_ctx_last_status(ctx)), cvr_ctx_errmsg(ctx));
    return 1;
}
