/* test_cli_raycast.c — `cvr raycast` end to end: a synthetic grid to EXR and PNG, identical
 * bytes for any --threads, the EXR equals the library's image, --stats, supersampling, the NASA
 * blunt fin (skipped when absent), and bad options -> exit status 2 with a message. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cvr.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

static char out[16384];

static int run(const char *args)
{
    static char cmd[16384];
    snprintf(cmd, sizeof cmd, "%s raycast %s 2>&1", tu_cli(), args);
    return tu_run(cmd, out, sizeof out);
}

static const char *tmp(const char *name)
{
    static char buf[4][1024];
    static int slot;
    slot = (slot + 1) & 3;
    snprintf(buf[slot], sizeof buf[slot], "%s/%s", tu_tmpdir(), name);
    return buf[slot];
}

static void read_image(const char *path, cvr_image *img)
{
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    if (cvr_image_read(ctx, path, img) != CVR_OK) fail_msg("read %s: %s", path, cvr_ctx_errmsg(ctx));
    cvr_ctx_destroy(ctx);
}

static void test_exr_matches_library(void **state)
{
    (void)state;
    char args[2048];
    const char *exr = tmp("rc1.exr");
    snprintf(args, sizeof args, "--grid ogrid:9x17x5 --size 40x30 --azimuth 20 --elevation 50 --threads 1 --stats -o %s", exr);
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out, "rays 1200"));
    assert_non_null(strstr(out, "lost 0"));
    cvr_image a = {0};
    read_image(exr, &a);
    assert_int_equal(a.width, 40);
    assert_int_equal(a.height, 30);
    assert_int_equal(a.type, CVR_PIXEL_F32);
    /* the same through the library: default TF bound to the range, default unit distance,
     * opaque black background */
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, "ogrid:9x17x5", &g), CVR_OK);
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
    double smin, smax, lo[3], hi[3];
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    cvr_grid_bounds(g, lo, hi);
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = 40, vp.height = 30, vp.azimuth = 20, vp.elevation = 50;
    cvr_camera cam;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &cam), CVR_OK);
    cvr_raycast_opts o = CVR_RAYCAST_OPTS_INIT;
    o.unit_distance = 0.0;
    o.background[3] = 1.0;
    cvr_image b = {0};
    assert_int_equal(cvr_raycast_render(NULL, g, tf, &cam, &o, &b, NULL), CVR_OK);
    assert_memory_equal(a.f32, b.f32, 40 * 30 * 4 * sizeof(float));
    int lit = 0;
    for (int i = 0; i < 40 * 30; i++) lit += b.f32[4 * i] > 0.0f || b.f32[4 * i + 2] > 0.0f;
    assert_true(lit > 100);
    cvr_image_free(&a);
    cvr_image_free(&b);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
}

static void test_threads_png_supersample(void **state)
{
    (void)state;
    char args[2048];
    size_t n1 = 0, n2 = 0;
    snprintf(args, sizeof args, "--grid warped:7x6x5 --size 33x21 --supersample 2 --threads 1 -o %s", tmp("t1.png"));
    assert_int_equal(run(args), 0);
    snprintf(args, sizeof args, "--grid warped:7x6x5 --size 33x21 --supersample 2 --threads 3 -o %s", tmp("t3.png"));
    assert_int_equal(run(args), 0);
    unsigned char *a = tu_read_file(tmp("t1.png"), &n1), *b = tu_read_file(tmp("t3.png"), &n2);
    assert_non_null(a);
    assert_non_null(b);
    assert_int_equal(n1, n2);
    assert_memory_equal(a, b, n1);
    free(a);
    free(b);
    cvr_image img = {0};
    read_image(tmp("t1.png"), &img);
    assert_int_equal(img.type, CVR_PIXEL_U8);
    assert_int_equal(img.width, 33);
    cvr_image_free(&img);
}

static void test_bluntfin(void **state)
{
    (void)state;
    const char *xyz = tu_data_path(0, "bluntfinxyz.bin"), *q = tu_data_path(1, "bluntfinq.bin");
    if (!tu_file_exists(xyz) || !tu_file_exists(q)) skip();
    char args[4096];
    snprintf(args, sizeof args, "--xyz %s --q %s --size 64x64 --stats --background 0.1,0.2,0.3,1 -o %s", xyz, q, tmp("bf.exr"));
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out, "lost 0"));
    cvr_image img = {0};
    read_image(tmp("bf.exr"), &img);
    int hit = 0;
    for (int i = 0; i < 64 * 64; i++) {
        for (int c = 0; c < 4; c++) assert_true(img.f32[4 * i + c] == img.f32[4 * i + c]); /* no NaN */
        hit += img.f32[4 * i] != 0.1f;
    }
    assert_true(hit > 500);
    /* corner pixel: background (premultiplied, opaque) */
    assert_true(img.f32[0] == 0.1f && img.f32[1] == 0.2f && img.f32[2] == 0.3f && img.f32[3] == 1.0f);
    cvr_image_free(&img);
}

static void test_bad_options(void **state)
{
    (void)state;
    const char *cases[][2] = {
        {"--grid box -o x.tif", "must end in .exr or .png"},
        {"--grid box", "missing -o"},
        {"--grid box --supersample 0 -o x.png", "--supersample"},
        {"--grid box --threads -1 -o x.png", "--threads"},
        {"--grid box --unit-distance 0 -o x.png", "--unit-distance"},
        {"--grid box --background 1,2,3 -o x.png", "--background"},
        {"--grid box --min-transmittance 2 -o x.png", "min_transmittance"},
        {"--grid nosuchgrid -o x.png", "nosuchgrid"},
        {"--grid box --bogus -o x.png", "unknown"},
        {"--grid box -o x.png extra", "unexpected"},
        {"-o x.png", ""},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char args[1024];
        snprintf(args, sizeof args, "%s", cases[i][0]);
        int st = run(args);
        if (st != 2 || !strstr(out, cases[i][1])) fail_msg("case '%s': status %d, output '%s'", cases[i][0], st, out);
    }
    char args[1024];
    snprintf(args, sizeof args, "--help");
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out, "reference oracle"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exr_matches_library),
        cmocka_unit_test(test_threads_png_supersample),
        cmocka_unit_test(test_bluntfin),
        cmocka_unit_test(test_bad_options),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
