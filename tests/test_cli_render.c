/* test_cli_render.c — `cvr render` end to end: synthetic grids to PNG and EXR with both methods,
 * the --timings and --stats lines, byte-identical output for any --threads, a transfer-function
 * file, the NASA blunt fin (skipped when absent), and bad options → exit status 2 with a message. */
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
    snprintf(cmd, sizeof cmd, "%s render %s", tu_cli(), args);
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

static size_t lit_pixels(const cvr_image *img)
{
    size_t n = 0, np = (size_t)img->width * (size_t)img->height;
    int ch = 4;
    for (size_t i = 0; i < np; i++) {
        if (img->type == CVR_PIXEL_U8) n += (img->u8[ch * i] | img->u8[ch * i + 1] | img->u8[ch * i + 2]) != 0;
        else n += img->f32[ch * i] > 0.0f || img->f32[ch * i + 1] > 0.0f || img->f32[ch * i + 2] > 0.0f;
    }
    return n;
}

static void test_png_both_methods(void **state)
{
    (void)state;
    const char *methods[] = {"depthless", "faces-depth"};
    for (int m = 0; m < 2; m++) {
        char args[2048];
        const char *png = tmp(m ? "fd.png" : "dl.png");
        snprintf(args, sizeof args, "--grid warped:7x6x5 --method %s --size 64x48 --azimuth 40 --elevation 25 -o %s --timings --stats",
                 methods[m], png);
        int rc = run(args);
        if (rc != 0) fail_msg("exit %d: %s", rc, out);
        assert_non_null(strstr(out, "timings: sort "));
        assert_non_null(strstr(out, " s  structures "));
        assert_non_null(strstr(out, " s  render "));
        assert_non_null(strstr(out, "fragments"));
        cvr_image img;
        read_image(png, &img);
        assert_int_equal(img.width, 64);
        assert_int_equal(img.height, 48);
        assert_true(lit_pixels(&img) > 300);
        cvr_image_free(&img);
    }
}

static void test_threads_identical(void **state)
{
    (void)state;
    unsigned char *ref = NULL;
    size_t rlen = 0;
    for (int t = 1; t <= 3; t++) {
        char args[2048], name[64];
        snprintf(name, sizeof name, "t%d.png", t);
        const char *png = tmp(name);
        snprintf(args, sizeof args, "--grid ogrid:5x13x4 --method faces-depth --size 53x41 --perspective 35 --threads %d -o %s", t, png);
        int rc = run(args);
        if (rc != 0) fail_msg("exit %d: %s", rc, out);
        size_t len = 0;
        unsigned char *b = tu_read_file(png, &len);
        assert_non_null(b);
        if (!ref) { ref = b; rlen = len; continue; }
        assert_int_equal(len, rlen);
        assert_memory_equal(b, ref, len);
        free(b);
    }
    free(ref);
}

static void test_exr_and_tf(void **state)
{
    (void)state;
    const char *tfp = tmp("tf.txt");
    const char *tft = "# cvr transfer function\nspace normalized\n0 0 0 1 0\n0.5 1 1 0 2\n1 1 0 0 4\n";
    assert_int_equal(tu_write_file(tfp, tft, strlen(tft)), 0);
    char args[2048];
    const char *exr = tmp("fd.exr");
    snprintf(args, sizeof args,
             "--grid box:5x5x5 --method faces-depth --size 40x40 --tf %s --unit-distance 0.5 --intensity 0.8 --opacity 0.9 "
             "--framebuffer both --order centroid --background 0,0,0.1,1 -o %s", tfp, exr);
    int rc = run(args);
    if (rc != 0) fail_msg("exit %d: %s", rc, out);
    cvr_image img;
    read_image(exr, &img);
    assert_int_equal(img.type, CVR_PIXEL_F32);
    assert_true(lit_pixels(&img) > 100);
    /* the corner pixel is the background */
    assert_true(img.f32[2] > 0.09f && img.f32[2] < 0.11f);
    cvr_image_free(&img);
    /* depthless variants */
    const char *png = tmp("dlop.png");
    snprintf(args, sizeof args, "--grid box:5x5x5 --method depthless --variant opacity --opacity 0.3 --size 40x40 -o %s", png);
    rc = run(args);
    if (rc != 0) fail_msg("exit %d: %s", rc, out);
}

static void test_bluntfin(void **state)
{
    (void)state;
    const char *xyz = tu_data_path(0, "bluntfinxyz.bin"), *q = tu_data_path(1, "bluntfinq.bin");
    if (!tu_file_exists(xyz) || !tu_file_exists(q)) {
        print_message("blunt fin absent under %s: skipped\n", tu_data_dir());
        skip();
    }
    char args[4096];
    const char *png = tmp("bf.png");
    snprintf(args, sizeof args, "--xyz %s --q %s --function 100 --method faces-depth --size 128x128 -o %s --timings", xyz, q, png);
    int rc = run(args);
    if (rc != 0) fail_msg("exit %d: %s", rc, out);
    cvr_image img;
    read_image(png, &img);
    assert_true(lit_pixels(&img) > 1000);
    cvr_image_free(&img);
}

static void expect_usage(const char *args, const char *needle)
{
    int rc = run(args);
    if (rc != 2) fail_msg("'%s': exit %d, expected 2: %s", args, rc, out);
    if (needle && !strstr(out, needle)) fail_msg("'%s': message lacks '%s': %s", args, needle, out);
}

static void test_bad_options(void **state)
{
    (void)state;
    const char *o = tmp("bad.png");
    char a[2048];
    expect_usage("", NULL);
    snprintf(a, sizeof a, "--grid box:3x3x3 -o %s", o);
    expect_usage(a, "--method");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method splat-o-matic -o %s", o);
    expect_usage(a, "splat-o-matic");
    expect_usage("--grid box:3x3x3 --method depthless", "-o");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method depthless --variant sideways -o %s", o);
    expect_usage(a, "variant");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method incoherent --variant opacity -o %s", o);
    expect_usage(a, "--variant applies to --method depthless only");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method faces-depth --splat-overlap 0.5 -o %s", o);
    expect_usage(a, "--splat-overlap applies to --method splat only");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method depthless --framebuffer u16 -o %s", o);
    expect_usage(a, "framebuffer");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method depthless --intensity -2 -o %s", o);
    expect_usage(a, "intensity");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method depthless --opacity abc -o %s", o);
    expect_usage(a, "opacity");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method depthless --unit-distance -1 -o %s", o);
    expect_usage(a, "unit-distance");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method depthless --background 1,2 -o %s", o);
    expect_usage(a, "background");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method depthless --threads -3 -o %s", o);
    expect_usage(a, "threads");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method depthless -o %s/out.bmp", tu_tmpdir());
    expect_usage(a, ".bmp");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method depthless --tf %s/no-such-tf.txt -o %s", tu_tmpdir(), o);
    expect_usage(a, "no-such-tf.txt");
    snprintf(a, sizeof a, "--grid nosuchgrid --method depthless -o %s", o);
    expect_usage(a, "nosuchgrid");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method depthless --bogus -o %s", o);
    expect_usage(a, NULL);
    snprintf(a, sizeof a, "--grid box:3x3x3 --method depthless extra -o %s", o);
    expect_usage(a, "extra");
    /* issue 15: the vertex colour rule */
    snprintf(a, sizeof a, "--grid box:3x3x3 --method incoherent --vertex-colour median -o %s", o);
    expect_usage(a, "expected mean, integral, integral-premul or integral-refined");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method raycast --vertex-colour integral -o %s", o);
    expect_usage(a, "--vertex-colour needs a projection method");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method depthless --vertex-colour integral -o %s", o);
    expect_usage(a, "depthless has none");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method tetra --vertex-colour integral --blend multipass "
                          "--multipass-fit paper -o %s", o);
    expect_usage(a, "consistent fit");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method tetra --vertex-colour integral --size 16x16 -o %s", o);
    assert_int_equal(run(a), 0);
    /* help */
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "%s help render", tu_cli());
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    assert_non_null(strstr(out, "--method"));
    assert_non_null(strstr(out, "--unit-distance"));
}

/* §4 from the CLI: a banded render writes one image, --band-cycle N writes N, with the band's
 * cell counts; a band drawn through the index equals the same band TF over all cells (the
 * library test proves that per method; here the files exist, differ per frame and are lit). */
static void test_band(void **state)
{
    (void)state;
    char a[2048];
    const char *png = tmp("band.png");
    snprintf(a, sizeof a, "--grid warped:9x8x7 --method incoherent --size 64x48 --band 0.5,0.1,1,0.5,0.2,8 --timings -o %s", png);
    int rc = run(a);
    if (rc != 0) fail_msg("exit %d: %s", rc, out);
    assert_non_null(strstr(out, "band index: 336 cells"));
    assert_non_null(strstr(out, "band 0: centre 0.5000 half width 0.1000"));
    assert_non_null(strstr(out, " of 336 cells, select "));
    cvr_image img;
    read_image(png, &img);
    assert_true(lit_pixels(&img) > 50);
    cvr_image_free(&img);
    const char *cyc = tmp("cycle.png");
    snprintf(a, sizeof a, "--grid warped:9x8x7 --method depthless --size 64x48 --band 0.1,0.08 --band-cycle 3 -o %s", cyc);
    rc = run(a);
    if (rc != 0) fail_msg("exit %d: %s", rc, out);
    assert_non_null(strstr(out, "band 2: centre 0.7667"));
    size_t lit[3];
    for (int k = 0; k < 3; k++) {
        char f[1100];
        snprintf(f, sizeof f, "%s/cycle-%03d.png", tu_tmpdir(), k);
        assert_non_null(strstr(out, f));
        read_image(f, &img);
        lit[k] = lit_pixels(&img);
        cvr_image_free(&img);
    }
    assert_true(lit[0] != lit[1] || lit[1] != lit[2]);
    const char *o = tmp("bad.png");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method depthless --band 0.5 -o %s", o);
    expect_usage(a, "--band: expected C,W");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method depthless --band 1.5,0.1 -o %s", o);
    expect_usage(a, "centre in [0, 1]");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method depthless --band 0.5,0.1,2,0,0,1 -o %s", o);
    expect_usage(a, "colour in [0, 1]");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method depthless --band-cycle 4 -o %s", o);
    expect_usage(a, "--band-cycle needs --band");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method depthless --band 0.5,0.1 --band-cycle 0 -o %s", o);
    expect_usage(a, "--band-cycle");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method raycast --band 0.5,0.1 -o %s", o);
    expect_usage(a, "--band needs a projection method");
}

/* §5 from the CLI: --box restricts (its count printed), --list-cells prints the inverse map,
 * --origins adds the points (more lit pixels), with --band the cells of both. */
static void test_box(void **state)
{
    (void)state;
    char a[2048];
    const char *png = tmp("box.png"), *png2 = tmp("box2.png");
    snprintf(a, sizeof a, "--grid warped:9x8x7 --method incoherent --size 64x48 --box 0,0,0,0.5,1,1 --list-cells 2 -o %s", png);
    int rc = run(a);
    if (rc != 0) fail_msg("exit %d: %s", rc, out);
    assert_non_null(strstr(out, "restrict: box ["));
    assert_non_null(strstr(out, " of 336 cells"));
    assert_non_null(strstr(out, "cell 0 0 0  origin "));
    assert_non_null(strstr(out, "more)"));
    snprintf(a, sizeof a, "--grid warped:9x8x7 --method incoherent --size 64x48 --box 0,0,0,0.5,1,1 --origins -o %s", png2);
    rc = run(a);
    if (rc != 0) fail_msg("exit %d: %s", rc, out);
    cvr_image i1, i2;
    read_image(png, &i1);
    read_image(png2, &i2);
    assert_true(lit_pixels(&i2) >= lit_pixels(&i1));
    assert_true(memcmp(i1.u8, i2.u8, (size_t)64 * 48 * 4) != 0);
    cvr_image_free(&i1);
    cvr_image_free(&i2);
    snprintf(a, sizeof a, "--grid warped:9x8x7 --method depthless --size 64x48 --box 0,0,0,0.5,1,1 --band 0.5,0.2 -o %s", png);
    rc = run(a);
    if (rc != 0) fail_msg("exit %d: %s", rc, out);
    assert_non_null(strstr(out, "band 0: centre 0.5000"));
    const char *o = tmp("bad.png");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method depthless --box 0,0,0,1,1 -o %s", o);
    expect_usage(a, "--box: expected");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method depthless --box 0.6,0,0,0.5,1,1 -o %s", o);
    expect_usage(a, "0 <= low <= high <= 1");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method depthless --list-cells 3 -o %s", o);
    expect_usage(a, "--list-cells needs --box");
    snprintf(a, sizeof a, "--grid box:3x3x3 --method raycast --origins -o %s", o);
    expect_usage(a, "need a projection method");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_png_both_methods),
        cmocka_unit_test(test_threads_identical),
        cmocka_unit_test(test_exr_and_tf),
        cmocka_unit_test(test_bluntfin),
        cmocka_unit_test(test_bad_options),
        cmocka_unit_test(test_band),
        cmocka_unit_test(test_box),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
