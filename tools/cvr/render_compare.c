/* render_compare.c — the oracle side of `cvr render`: `--method raycast` (exact ray
 * integration, issue 5) and `--compare truth.exr [--heatmap err.png]`, which prints the image
 * metrics of a method's render against the oracle so that a study is one command per method. */
#include "cli.h"
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void progress(void *user, int done, int total)
{
    double *t0 = user;
    if (now_s() - *t0 > 1.0) fprintf(stderr, "\rraycast: %d/%d rows", done, total);
    if (done == total && now_s() - *t0 > 1.0) fputc('\n', stderr);
}

int cli_render_raycast(const char *sub, const cvr_grid *g, const cvr_tf *tf, const cvr_camera *cam,
                       const cvr_render_opts *ro, int threads, int supersample, cvr_image *out,
                       double *seconds)
{
    cvr_ctx *ctx = NULL;
    if (cli_ctx_create_tracked(&ctx)) {
        cli_error(sub, "out of memory");
        return -1;
    }
    cvr_raycast_opts o = CVR_RAYCAST_OPTS_INIT;
    o.unit_distance = ro->unit_distance > 0 ? ro->unit_distance : cvr_renderer_default_unit_distance(g);
    o.intensity = ro->intensity;
    o.opacity = ro->opacity;
    o.threads = threads;
    o.supersample = supersample;
    for (int c = 0; c < 4; c++) o.background[c] = ro->background[c];
    double t0 = now_s();
    if (isatty(2)) {
        o.progress = progress;
        o.progress_user = &t0;
    }
    cvr_raycast_stats st;
    int rc = 0;
    if (cvr_raycast_render(ctx, g, tf, cam, &o, out, &st)) {
        cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
        rc = -1;
    }
    if (seconds) *seconds = now_s() - t0;
    cli_ctx_destroy(ctx);
    return rc;
}

int cli_render_compare(const char *sub, const cvr_image *img, const char *truth_path, const char *heatmap_path)
{
    cvr_ctx *ctx = NULL;
    if (cli_ctx_create_tracked(&ctx)) {
        cli_error(sub, "out of memory");
        return -1;
    }
    cvr_image truth = {0, 0, CVR_PIXEL_U8, NULL, NULL}, heat = {0, 0, CVR_PIXEL_U8, NULL, NULL};
    cvr_image t32 = {0, 0, CVR_PIXEL_U8, NULL, NULL}, a32 = {0, 0, CVR_PIXEL_U8, NULL, NULL};
    cvr_metrics m;
    double used = 0.0;
    int rc = -1;
    if (cvr_image_read(ctx, truth_path, &truth) || cvr_image_convert(ctx, &truth, CVR_PIXEL_F32, &t32) ||
        cvr_image_convert(ctx, img, CVR_PIXEL_F32, &a32))
        goto fail;
    if (a32.width != t32.width || a32.height != t32.height) {
        cli_error(sub, "--compare: %s is %dx%d, this render is %dx%d", truth_path, t32.width, t32.height,
                  a32.width, a32.height);
        goto done;
    }
    /* C1: colour only (rule M4 with channels = 3). Under SA,MSA the framebuffer's alpha channel
     * is alpha blended with itself (a_s^2 + a_d (1 - a_s)), not coverage, while the oracle's is
     * 1 - T over the background, so A is not compared: the overall row, the over-threshold count
     * and the heatmap cover R, G, B; the A row is printed for information only. */
    if (cvr_image_metrics_channels(ctx, &a32, &t32, 0.0, 3, &m)) goto fail;
    if (heatmap_path) {
        if (cvr_image_heatmap_channels(ctx, &a32, &t32, 0.0, 3, &heat, &used) ||
            cvr_image_write(ctx, heatmap_path, &heat))
            goto fail;
    }
    printf("compare: against %s (overall = R, G, B; alpha is not compared: the A row is informational)\n",
           truth_path);
    cli_print_metrics(stdout, "(this render)", truth_path, &m, 3, -1, heatmap_path, used);
    rc = 0;
    goto done;
fail:
    cli_error(sub, "--compare: %s", cvr_ctx_errmsg(ctx));
done:
    cvr_image_free(&truth);
    cvr_image_free(&heat);
    cvr_image_free(&t32);
    cvr_image_free(&a32);
    cli_ctx_destroy(ctx);
    return rc;
}
