/* test_raster_script.c — the text primitive list (src/raster/raster_script.c) and `cvr raster`:
 * every command, the golden image of a small script (FNV-1a of the raw framebuffer bytes),
 * parse errors naming the line, file reading, and the CLI writing PNG and EXR.
 * Golden update: when a pipeline rule changes on purpose, run this test with
 * CVR_PRINT_GOLDEN=1, check the new image (cvr raster on GOLDEN_SCRIPT), paste the hashes. */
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

static uint64_t fnv(const void *p, size_t n)
{
    const uint8_t *b = p;
    uint64_t h = 1469598103934665603ull;
    for (size_t i = 0; i < n; i++) h = (h ^ b[i]) * 1099511628211ull;
    return h;
}

/* Small, odd-sized, asymmetric: every command and both blend kernels, dithering, both rules. */
static const char GOLDEN_SCRIPT[] =
    "# golden script for test_raster_script.c\n"
    "size 23 17\n"
    "clear 0.1 0.2 0.3 1\n"
    "\n"
    "blend one zero\n"
    "tri 1 1 1 0 0 1   20 2 0 1 0 1   4 15 0 0 1 1     # an RGB triangle\n"
    "blend sa msa\n"
    "quad 8 3 1 1 1 0.5  22 3 1 1 0 0.25  22 16 0 1 1 0.75  8 16 1 0 1 1\n"
    "product trunc\n"
    "poly 5  2 9 1 0 0 0.6  6 8 0 1 0 0.6  8 12 0 0 1 0.6  5 16.5 1 1 0 0.6  1 13 0 1 1 0.6\n"
    "product round\n"
    "dither on\n"
    "tri 0 0 0 0 0 0.3  23 0 1 1 1 0.3  0 17 0.5 0.5 0.5 0.3\n"
    "dither off\n"
    "blend one one\n"
    "line 0.5 0.5 1 0 0 1  22.5 16.5 0 0 1 1\n"
    "point 21.2 1.7 1 1 1 1\r\n"
    "blend sc mda\n"
    "tri 12 1 0.9 0.8 0.7 0.6  14 1 0.5 0.4 0.3 0.2  13 4 0.1 0.2 0.3 0.4\n";

/* Golden values: FNV-1a 64 of the u8 buffer (bottom row first) and of the f32 buffer. */
#define GOLDEN_U8 0xb8c3ae1022033263ull
#define GOLDEN_F32 0xb5882e19485352ecull

static void test_golden(void **state)
{
    (void)state;
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_fb *fb = NULL, *fb2 = NULL;
    cvr_raster_stats st, st2;
    assert_int_equal(cvr_raster_script_run(ctx, GOLDEN_SCRIPT, "golden", CVR_FB_BOTH, 1, &fb, &st), CVR_OK);
    int w, h;
    cvr_fb_size(fb, &w, &h);
    assert_int_equal(w, 23);
    assert_int_equal(h, 17);
    uint64_t h8 = fnv(cvr_fb_u8(fb), (size_t)w * h * 4), hf = fnv(cvr_fb_f32(fb), (size_t)w * h * 16);
    if (getenv("CVR_PRINT_GOLDEN"))
        print_message("GOLDEN_U8 0x%016llxull\nGOLDEN_F32 0x%016llxull\n", (unsigned long long)h8, (unsigned long long)hf);
    assert_true(h8 == GOLDEN_U8);
    assert_true(hf == GOLDEN_F32);
    assert_int_equal(st.primitives, 7);
    assert_int_equal(st.dropped, 0);
    assert_true(st.fragments > 23 * 17);
    /* the u8-only mode draws the same 8-bit image; any thread count gives the same bytes */
    assert_int_equal(cvr_raster_script_run(ctx, GOLDEN_SCRIPT, "golden", CVR_FB_U8, 3, &fb2, &st2), CVR_OK);
    assert_true(fnv(cvr_fb_u8(fb2), (size_t)w * h * 4) == h8);
    assert_int_equal(st2.fragments, st.fragments);
    assert_int_equal(st2.saturated, st.saturated);
    cvr_fb_destroy(fb2);
    /* the point at (21.2, 1.7), added with (ONE, ONE) over the quad-free corner, is white */
    const uint8_t *p = cvr_fb_u8(fb) + 4 * (1 * 23 + 21);
    assert_int_equal(p[0], 255);
    assert_int_equal(p[1], 255);
    assert_int_equal(p[2], 255);
    cvr_fb_destroy(fb);
    cvr_ctx_destroy(ctx);
}

static void test_defaults_and_commands(void **state)
{
    (void)state;
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_fb *fb;
    cvr_raster_stats st;
    /* empty script: 256 x 256 cleared to zero */
    assert_int_equal(cvr_raster_script_run(ctx, "", NULL, CVR_FB_U8, 0, &fb, &st), CVR_OK);
    int w, h;
    cvr_fb_size(fb, &w, &h);
    assert_int_equal(w, 256);
    assert_int_equal(h, 256);
    assert_int_equal(cvr_fb_u8(fb)[0], 0);
    assert_int_equal(st.fragments, 0);
    cvr_fb_destroy(fb);
    /* clear after drawing applies after; comments and blank lines; poly; point off screen */
    const char *s = "  # comment only\n\nsize 4 4\nblend one one\n"
                    "tri 0 0 0.2 0 0 1 4 0 0.2 0 0 1 0 4 0.2 0 0 1\n"
                    "clear 0 0.5 0 1\n"
                    "point 1.5 1.5 0 0 1 0\n"
                    "point 100 100 1 1 1 1\n"
                    "poly 3 0 0 0 0 0 0 1 0 0 0 0 0 0 1 0 0 0 0   \t# degenerate-free tiny\n";
    assert_int_equal(cvr_raster_script_run(ctx, s, "t", CVR_FB_F32, 2, &fb, &st), CVR_OK);
    const float *f = cvr_fb_f32(fb);
    assert_true(f[0] == 0.0f && f[1] == 0.5f && f[3] == 1.0f); /* the triangle was cleared away */
    assert_true(f[4 * (1 * 4 + 1) + 2] == 1.0f);
    assert_int_equal(st.primitives, 4);
    assert_int_equal(st.fragments, 6 + 1 + 0); /* triangle 6 (cleared), point 1, tiny poly none */
    assert_null(cvr_fb_u8(fb));
    cvr_fb_destroy(fb);
    /* colours beyond [0,1] clamp; huge coordinates are dropped and counted */
    assert_int_equal(cvr_raster_script_run(ctx, "size 2 2\npoint 0.5 0.5 7 -3 0.5 1\npoint 3e6 0 1 1 1 1\n", "t",
                                           CVR_FB_U8, 1, &fb, &st),
                     CVR_OK);
    assert_int_equal(cvr_fb_u8(fb)[0], 255);
    assert_int_equal(cvr_fb_u8(fb)[1], 0);
    assert_int_equal(cvr_fb_u8(fb)[2], 128);
    assert_int_equal(st.dropped, 1);
    cvr_fb_destroy(fb);
    cvr_ctx_destroy(ctx);
}

static void expect_error(cvr_ctx *ctx, const char *text, const char *needle)
{
    cvr_fb *fb = (cvr_fb *)1;
    cvr_status s = cvr_raster_script_run(ctx, text, "bad.txt", CVR_FB_U8, 1, &fb, NULL);
    if (s != CVR_ERR_PARSE) fail_msg("'%s': status %s", text, cvr_status_str(s));
    assert_null(fb);
    if (!strstr(cvr_ctx_errmsg(ctx), needle)) fail_msg("'%s': message '%s' lacks '%s'", text, cvr_ctx_errmsg(ctx), needle);
}

static void test_parse_errors(void **state)
{
    (void)state;
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    expect_error(ctx, "size 4 4\nblend one one\nfrobnicate 1 2\n", "bad.txt:3: unknown command 'frobnicate'");
    expect_error(ctx, "size 4 4\n\n# c\ntri 0 0 1 1 1 1  1 0 1 1 1 1\n", "bad.txt:4: 'tri' needs 18");
    expect_error(ctx, "tri 0 0 1 1 1 1  1 0 1 1 1 1  0 1 1 1 x 1\n", "bad.txt:1: b: expected a number, got 'x'");
    expect_error(ctx, "point 0 nan 1 1 1 1\n", "bad.txt:1: y: number not finite");
    expect_error(ctx, "point 0 0 1 1 1 1e999\n", "bad.txt:1: a: number not finite or out of range");
    expect_error(ctx, "clear 0 0 0 1\nsize 4 4\n", "bad.txt:2: 'size' must come before");
    expect_error(ctx, "size 4 4\nsize 4 4\n", "bad.txt:2: 'size' must come before");
    expect_error(ctx, "size 0 4\n", "bad.txt:1: width: outside 1..16384");
    expect_error(ctx, "size 4 16385\n", "bad.txt:1: height: outside 1..16384");
    expect_error(ctx, "size 4.5 4\n", "bad.txt:1: width: expected an integer");
    expect_error(ctx, "blend sa fish\n", "bad.txt:1: unknown blend factor 'fish'");
    expect_error(ctx, "blend SA msa\n", "bad.txt:1: unknown blend factor 'SA'");
    expect_error(ctx, "blend sa\n", "bad.txt:1: 'blend' needs 2");
    expect_error(ctx, "dither maybe\n", "bad.txt:1: dither: expected on or off");
    expect_error(ctx, "product floor\n", "bad.txt:1: product: expected round or trunc");
    expect_error(ctx, "poly\n", "bad.txt:1: 'poly' needs a vertex count");
    expect_error(ctx, "poly 2 0 0 1 1 1 1 1 0 1 1 1 1\n", "bad.txt:1: poly vertex count: outside 3..1024");
    expect_error(ctx, "poly 3 0 0 1 1 1 1 1 0 1 1 1 1\n", "bad.txt:1: 'poly' needs 18");
    expect_error(ctx, "line 0 0 1 1 1 1\n", "bad.txt:1: 'line' needs 12");
    expect_error(ctx, "\r\n\r\nclear 1 1 1\r\n", "bad.txt:3: 'clear' needs 4");
    expect_error(ctx, "point 000000000000000000000000000000000000000000000000000000000000000001 0 0 0 0 0\n",
                 "bad.txt:1: x: number too long");
    /* other argument errors */
    cvr_fb *fb;
    assert_int_equal(cvr_raster_script_run(ctx, NULL, "x", CVR_FB_U8, 1, &fb, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_raster_script_run(ctx, "", "x", (cvr_fb_mode)0, 1, &fb, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_raster_script_run(ctx, "", "x", CVR_FB_U8, -2, &fb, NULL), CVR_ERR_ARG);
    cvr_ctx_destroy(ctx);
}

static void test_script_file(void **state)
{
    (void)state;
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_fb *fb;
    char path[4096];
    snprintf(path, sizeof path, "%s/no-such-script.txt", tu_tmpdir());
    assert_int_equal(cvr_raster_script_file(ctx, path, CVR_FB_U8, 1, &fb, NULL), CVR_ERR_IO);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "no-such-script.txt: cannot open"));
    snprintf(path, sizeof path, "%s/golden.txt", tu_tmpdir());
    assert_int_equal(tu_write_file(path, GOLDEN_SCRIPT, strlen(GOLDEN_SCRIPT)), 0);
    cvr_raster_stats st;
    assert_int_equal(cvr_raster_script_file(ctx, path, CVR_FB_U8, 2, &fb, &st), CVR_OK);
    assert_true(fnv(cvr_fb_u8(fb), 23 * 17 * 4) == GOLDEN_U8);
    cvr_fb_destroy(fb);
    /* a line error names the file */
    snprintf(path, sizeof path, "%s/bad.txt", tu_tmpdir());
    assert_int_equal(tu_write_file(path, "size 3 3\nclear 1\n", 17), 0);
    assert_int_equal(cvr_raster_script_file(ctx, path, CVR_FB_U8, 1, &fb, NULL), CVR_ERR_PARSE);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "bad.txt:2:"));
    /* a NUL byte: not a text file */
    assert_int_equal(tu_write_file(path, "size 3 3\n\0x", 11), 0);
    assert_int_equal(cvr_raster_script_file(ctx, path, CVR_FB_U8, 1, &fb, NULL), CVR_ERR_PARSE);
    assert_int_equal(cvr_raster_script_file(ctx, NULL, CVR_FB_U8, 1, &fb, NULL), CVR_ERR_ARG);
    cvr_ctx_destroy(ctx);
}

/* The float-only buffer takes the same paths as the float half of a u8+f32 buffer, with one
 * thread and with two: the pipeline scene (every primitive kind and blend) gives the same floats.
 * Under clang's UBSan this once caught pointer arithmetic on the NULL 8-bit buffer of a float-only
 * framebuffer in the lean row walk (make sanitize with CC=clang, run by .ci/run). */
static void test_float_only_framebuffer(void **state)
{
    (void)state;
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_fb *both = NULL;
    assert_int_equal(cvr_raster_script_file(ctx, "data/scenes/pipeline.txt", CVR_FB_BOTH, 1, &both, NULL), CVR_OK);
    int w, h;
    cvr_fb_size(both, &w, &h);
    for (int threads = 1; threads <= 2; threads++) {
        cvr_fb *f = NULL;
        assert_int_equal(cvr_raster_script_file(ctx, "data/scenes/pipeline.txt", CVR_FB_F32, threads, &f, NULL), CVR_OK);
        assert_null(cvr_fb_u8(f));
        assert_memory_equal(cvr_fb_f32(f), cvr_fb_f32(both), (size_t)w * (size_t)h * 4 * sizeof(float));
        cvr_fb_destroy(f);
    }
    cvr_fb_destroy(both);
    cvr_ctx_destroy(ctx);
}

static void test_cli(void **state)
{
    (void)state;
    if (!tu_file_exists(tu_cli())) {
        skip();
        return;
    }
    char in[4096], png[4096], exr[4096], cmd[16384], out[8192];
    snprintf(in, sizeof in, "%s/cli.txt", tu_tmpdir());
    snprintf(png, sizeof png, "%s/cli.png", tu_tmpdir());
    snprintf(exr, sizeof exr, "%s/cli.exr", tu_tmpdir());
    assert_int_equal(tu_write_file(in, GOLDEN_SCRIPT, strlen(GOLDEN_SCRIPT)), 0);
    snprintf(cmd, sizeof cmd, "%s raster %s -o %s --framebuffer both --threads 2 --stats", tu_cli(), in, png);
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    assert_non_null(strstr(out, "primitives 7"));
    assert_non_null(strstr(out, "fragments "));
    snprintf(cmd, sizeof cmd, "%s raster %s -o %s --framebuffer both", tu_cli(), in, exr);
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    /* read back and compare with the library's own image (top row first) */
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_fb *fb;
    assert_int_equal(cvr_raster_script_run(ctx, GOLDEN_SCRIPT, "g", CVR_FB_BOTH, 1, &fb, NULL), CVR_OK);
    cvr_image want8, wantf, got;
    assert_int_equal(cvr_fb_to_image(ctx, fb, CVR_PIXEL_U8, &want8), CVR_OK);
    assert_int_equal(cvr_fb_to_image(ctx, fb, CVR_PIXEL_F32, &wantf), CVR_OK);
    assert_int_equal(cvr_image_read(ctx, png, &got), CVR_OK);
    assert_int_equal(got.type, CVR_PIXEL_U8);
    assert_int_equal(got.width, 23);
    assert_memory_equal(got.u8, want8.u8, 23 * 17 * 4);
    cvr_image_free(&got);
    assert_int_equal(cvr_image_read(ctx, exr, &got), CVR_OK);
    assert_int_equal(got.type, CVR_PIXEL_F32);
    assert_memory_equal(got.f32, wantf.f32, 23 * 17 * 4 * sizeof(float));
    cvr_image_free(&got);
    cvr_image_free(&want8);
    cvr_image_free(&wantf);
    cvr_fb_destroy(fb);
    cvr_ctx_destroy(ctx);
    /* errors: a bad line (exit 2, message names the line), usage */
    assert_int_equal(tu_write_file(in, "size 3 3\n\nblend one\n", 20), 0);
    snprintf(cmd, sizeof cmd, "%s raster %s -o %s", tu_cli(), in, png);
    assert_int_equal(tu_run(cmd, out, sizeof out), 2);
    assert_non_null(strstr(out, "cli.txt:3:"));
    snprintf(cmd, sizeof cmd, "%s raster %s", tu_cli(), in);
    assert_int_equal(tu_run(cmd, out, sizeof out), 2);
    snprintf(cmd, sizeof cmd, "%s raster %s -o %s/x.jpg", tu_cli(), in, tu_tmpdir());
    assert_int_equal(tu_run(cmd, out, sizeof out), 2);
    snprintf(cmd, sizeof cmd, "%s raster %s -o %s --framebuffer u16", tu_cli(), in, png);
    assert_int_equal(tu_run(cmd, out, sizeof out), 2);
    snprintf(cmd, sizeof cmd, "%s help raster", tu_cli());
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    assert_non_null(strstr(out, "--framebuffer"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_golden),      cmocka_unit_test(test_defaults_and_commands),
        cmocka_unit_test(test_parse_errors), cmocka_unit_test(test_script_file),
        cmocka_unit_test(test_cli),         cmocka_unit_test(test_float_only_framebuffer),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
