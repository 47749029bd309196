/* fuzz_oracle.c — libFuzzer harness: the exact ray-integration oracle, cvr_raycast_render
 * (cvr/raycast.h), on a tiny fuzzed grid (harness.h's fz_grid) into an image of at most 12 x 12,
 * one thread. Input: [config byte] then the grid, the view, the transfer function and the
 * options (supersampling, background, early stop, intensity, opacity, unit distance; rarely
 * invalid ones). Contract: see harness.h; on success an f32 image of the camera's size whose
 * pixels are finite ("never NaN") with alpha in [0, 1] and colour >= 0 (premultiplied
 * emission), and the ray counters consistent with the image. */
#include "harness.h"

int cvr_fuzz_oracle(const uint8_t *data, size_t size)
{
    fz_in f = fz_make(data, size);
    uint8_t c0 = fz_u8(&f);
    cvr_ctx *ctx = fz_ctx();
    cvr_grid *g = fz_grid(ctx, &f);
    if (!g) goto out_ctx;
    cvr_view_params vp = fz_view(&f, 12);
    cvr_tf *tf = fz_tf(ctx, &f, g);
    if (!tf) goto out_grid;
    cvr_raycast_opts ro = CVR_RAYCAST_OPTS_INIT;
    ro.supersample = (c0 & 7) == 7 ? 0 : 1 + (c0 & 1); /* 1 or 2; rarely invalid */
    ro.threads = 1;
    ro.unit_distance = fz_param(&f, -0.5, 2.0);
    for (int c = 0; c < 4; c++) ro.background[c] = (c0 & 8) ? fz_param(&f, 0.0, 1.0) : fz_u8(&f) / 255.0;
    ro.min_transmittance = (c0 & 16) ? fz_param(&f, 0.0, 0.5) : 1e-12;
    ro.intensity = fz_param(&f, 0.0, 4.0);
    ro.opacity = fz_param(&f, 0.0, 4.0);

    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    cvr_camera cam;
    cvr_ctx_clear(ctx);
    if (!fz_status(ctx, cvr_camera_fit(ctx, &vp, lo, hi, &cam), "cvr_camera_fit")) goto out_tf;

    cvr_image img;
    memset(&img, 0, sizeof img);
    cvr_raycast_stats stats;
    memset(&stats, 0, sizeof stats);
    cvr_ctx_clear(ctx);
    cvr_status st = cvr_raycast_render(ctx, g, tf, &cam, &ro, &img, &stats);
    if (!fz_status(ctx, st, "cvr_raycast_render")) {
        FZ_CHECK(img.u8 == NULL && img.f32 == NULL, "cvr_raycast_render failed but left pixels");
        goto out_tf;
    }
    FZ_CHECK(ro.supersample >= 1, "supersample 0 accepted");
    FZ_CHECK(img.width == cam.width && img.height == cam.height && img.type == CVR_PIXEL_F32,
             "oracle image size or type");
    /* finite pixels, except that an absurd intensity (accepted: "not clamped") can overflow float */
    fz_check_image(&img, ro.intensity <= 1e30, "cvr_raycast_render");
    size_t n = (size_t)img.width * (size_t)img.height;
    for (size_t i = 0; i < n; i++) {
        const float *p = img.f32 + 4 * i;
        for (int c = 0; c < 4; c++) FZ_CHECK(!isnan(p[c]), "oracle pixel NaN");
        FZ_CHECK(p[3] >= -1e-6f && p[3] <= 1.0f + 1e-6f, "oracle alpha outside [0, 1]");
        for (int c = 0; c < 3; c++) FZ_CHECK(p[c] >= -1e-6f, "oracle colour negative");
    }
    uint64_t ss = (uint64_t)ro.supersample;
    FZ_CHECK(stats.rays == n * ss * ss, "rays != pixels * supersample^2");
    FZ_CHECK(stats.rays_hit <= stats.rays && stats.entries >= stats.rays_hit, "ray counters");
    cvr_image_free(&img);
out_tf:
    cvr_tf_destroy(tf);
out_grid:
    cvr_grid_destroy(g);
out_ctx:
    cvr_ctx_destroy(ctx);
    return 0;
}

#ifndef CVR_FUZZ_NO_MAIN
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) { return cvr_fuzz_oracle(data, size); }
#endif
