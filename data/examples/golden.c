/* golden.c — README example: a golden-image test, as an embedder's test suite would write one.
 * A projection method (incoherent, section 2.4) renders a synthetic grid into a float
 * framebuffer; the image is compared with the exact oracle of the same grid, view and transfer
 * function, rendered once and stored next to this file (data/examples/golden-ogrid.exr, made by
 *   cvr render --grid ogrid:9x17x5 --method raycast --size 128x96 -o golden-ogrid.exr
 * i.e. cvr_raycast_render with the default view, TF, unit distance and an opaque black
 * background, as below). The test fails when the error passes the tolerance.
 *
 * usage: golden [STORED.exr [TOLERANCE]]   (run from the project root for the default file)
 * prints one line; exit 0 within the tolerance, 1 past it, 2 on an error. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include "cvr.h"

/* RGB RMSE allowed against the oracle; measured 0.00274 (the method's approximation error). */
#define GOLDEN_TOLERANCE 0.005

int main(int argc, char **argv)
{
    const char *stored = argc > 1 ? argv[1] : "data/examples/golden-ogrid.exr";
    char *end = NULL;
    double tol = argc > 2 ? strtod(argv[2], &end) : GOLDEN_TOLERANCE;
    cvr_ctx *ctx = NULL;
    cvr_grid *g = NULL;
    cvr_tf *tf = NULL;
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    cvr_renderer *r = NULL;
    cvr_image img = {0, 0, CVR_PIXEL_F32, NULL, NULL}, truth = {0, 0, CVR_PIXEL_F32, NULL, NULL};
    cvr_camera cam;
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;  /* azimuth 30, elevation 20, orthographic */
    cvr_render_opts ro = CVR_RENDER_OPTS_INIT;  /* unit distance: the grid's default (as the
                                                 * oracle's); background opaque black */
    cvr_metrics m;
    double lo[3], hi[3], smin, smax, rmse;
    int rc = 2;
    if (!(tol >= 0.0) || (end && (end == argv[2] || *end))) {
        fprintf(stderr, "golden: TOLERANCE must be a number >= 0, got '%s'\n", argv[2]);
        return 2;
    }
    vp.width = 128;
    vp.height = 96;
    ro.method = CVR_METHOD_INCOHERENT;
    if (cvr_ctx_create(&ctx) || cvr_grid_synthetic(ctx, "ogrid:9x17x5", &g) || cvr_tf_create_default(ctx, &tf))
        goto fail;
    cvr_grid_bounds(g, lo, hi);
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    if (cvr_camera_fit(ctx, &vp, lo, hi, &cam)) goto fail;
    /* the method under test, into a float framebuffer: no 8-bit quantisation in the comparison */
    if (cvr_fb_create(ctx, vp.width, vp.height, CVR_FB_F32, &fb) || cvr_raster_create(ctx, fb, &ra) ||
        cvr_renderer_create(ctx, g, ro.method, &r))
        goto fail;
    cvr_fb_clear(fb, ro.background[0], ro.background[1], ro.background[2], ro.background[3]);
    if (cvr_renderer_set_view(r, &cam, ro.order) || cvr_renderer_draw(r, tf, &ro, ra, NULL) ||
        cvr_fb_to_image(ctx, fb, CVR_PIXEL_F32, &img))
        goto fail;
    /* the stored oracle, and the library's metrics of the render against it */
    if (cvr_image_read(ctx, stored, &truth) || cvr_image_metrics(ctx, &img, &truth, 0.0, &m)) goto fail;
    /* RGB only: under the methods' SA,MSA blending the framebuffer's alpha is not coverage (the
     * oracle's is), so alpha is left out, as cvr render --compare does. Each channel has the same
     * sample count, so the RGB RMSE is the root of the mean of the three channels' squares. */
    rmse = sqrt((m.rmse[0] * m.rmse[0] + m.rmse[1] * m.rmse[1] + m.rmse[2] * m.rmse[2]) / 3.0);
    rc = rmse <= tol ? 0 : 1;
    printf("golden: incoherent vs %s: rgb rmse %.6f, tolerance %g: %s\n", stored, rmse, tol, rc ? "FAIL" : "PASS");
    goto done;
fail:
    fprintf(stderr, "golden: %s: %s\n", cvr_status_str(cvr_ctx_last_status(ctx)), cvr_ctx_errmsg(ctx));
done:
    cvr_image_free(&truth);
    cvr_image_free(&img);
    cvr_renderer_destroy(r);
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
    return rc;
}
