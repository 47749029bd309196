/* test_cli_diff.c — `cvr diff`: exit status 0 (within threshold), 1 (over), 2 (errors), text
 * and JSON output, mixed PNG/EXR inputs, and the heatmap file. Runs the built CLI (tu_cli()). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "cvr.h"
#include "support/testutil.h"

static char dir[512];
static char out[16384];

static const char *path(int slot, const char *name)
{
    static char buf[4][1024];
    snprintf(buf[slot & 3], sizeof buf[0], "%s/%s", dir, name);
    return buf[slot & 3];
}

static char cli[2048]; /* absolute path of the CLI: the commands run inside dir */

static int diff(const char *args)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s' diff %s", dir, cli, args);
    return tu_run(cmd, out, sizeof out);
}

static int setup(void **state)
{
    (void)state;
    if (!tu_file_exists(tu_cli())) {
        fprintf(stderr, "test_cli_diff: %s not built (run make first)\n", tu_cli());
        return -1;
    }
    if (tu_cli()[0] == '/') {
        snprintf(cli, sizeof cli, "%s", tu_cli());
    } else {
        char cwd[1024];
        if (!getcwd(cwd, sizeof cwd)) return -1;
        snprintf(cli, sizeof cli, "%s/%s", cwd, tu_cli());
    }
    snprintf(dir, sizeof dir, "%s/diff", tu_tmpdir());
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s'", dir);
    if (tu_run(cmd, NULL, 0) != 0) return -1;
    cvr_ctx *ctx = NULL;
    cvr_image a, b, c;
    if (cvr_ctx_create(&ctx) != CVR_OK) return -1;
    if (cvr_image_alloc(ctx, &a, 12, 9, CVR_PIXEL_U8) != CVR_OK) return -1;
    for (int i = 0; i < 12 * 9 * 4; i++) a.u8[i] = (uint8_t)(i * 5 + 3);
    if (cvr_image_convert(ctx, &a, CVR_PIXEL_U8, &b) != CVR_OK) return -1;
    b.u8[(4 * 12 + 5) * 4 + 2] += 1; /* one pixel, B, off by 1/255 */
    if (cvr_image_alloc(ctx, &c, 9, 12, CVR_PIXEL_U8) != CVR_OK) return -1;
    int bad = 0;
    bad |= cvr_image_write(ctx, path(0, "a.png"), &a) != CVR_OK;
    bad |= cvr_image_write(ctx, path(0, "a2.png"), &a) != CVR_OK;
    bad |= cvr_image_write(ctx, path(0, "a.exr"), &a) != CVR_OK;
    bad |= cvr_image_write(ctx, path(0, "b.png"), &b) != CVR_OK;
    bad |= cvr_image_write_exr(ctx, path(0, "bh.exr"), &b, 1) != CVR_OK;
    bad |= cvr_image_write(ctx, path(0, "c.png"), &c) != CVR_OK;
    /* D1: a pair differing only in A (pixel (1,2), 7 levels) and one differing in G and A */
    b.u8[(4 * 12 + 5) * 4 + 2] -= 1;
    b.u8[(2 * 12 + 1) * 4 + 3] = (uint8_t)(b.u8[(2 * 12 + 1) * 4 + 3] + 7);
    bad |= cvr_image_write_exr(ctx, path(0, "alpha.exr"), &b, 0) != CVR_OK;
    b.u8[(0 * 12 + 3) * 4 + 1] = (uint8_t)(b.u8[(0 * 12 + 3) * 4 + 1] + 2);
    bad |= cvr_image_write_exr(ctx, path(0, "galpha.exr"), &b, 0) != CVR_OK;
    bad |= tu_write_file(path(0, "junk.png"), "this is not an image at all", 27) != 0;
    unsigned char *d;
    size_t n;
    d = tu_read_file(path(0, "a.png"), &n);
    bad |= !d || tu_write_file(path(0, "trunc.png"), d, n / 2) != 0;
    free(d);
    cvr_image_free(&a);
    cvr_image_free(&b);
    cvr_image_free(&c);
    cvr_ctx_destroy(ctx);
    return bad ? -1 : 0;
}

static void test_exit_status(void **state)
{
    (void)state;
    assert_int_equal(diff("a.png a2.png"), 0);
    assert_non_null(strstr(out, "result: PASS"));
    assert_non_null(strstr(out, "inf"));
    assert_non_null(strstr(out, "ssim: 1.0000000000"));
    assert_int_equal(diff("a.png b.png"), 1);
    assert_non_null(strstr(out, "result: FAIL"));
    assert_non_null(strstr(out, "overall"));
    /* threshold: max abs error is exactly 1/255 = 0.00392156862745098 */
    assert_int_equal(diff("a.png b.png --threshold 0.004"), 0);
    assert_int_equal(diff("--threshold 0.0039 a.png b.png"), 1);
    assert_int_equal(diff("a.png b.png --threshold 0.00392156862745098"), 0); /* <= T passes */
    /* mixed PNG / float EXR of the same 8-bit image: identical */
    assert_int_equal(diff("a.png a.exr"), 0);
    assert_int_equal(diff("a.exr a.png"), 0);
    /* half EXR: within half rounding */
    assert_int_equal(diff("b.png bh.exr"), 1);
    assert_int_equal(diff("b.png bh.exr --threshold 0.0003"), 0);
    /* errors: exit 2 with a message naming the problem */
    assert_int_equal(diff("a.png missing.png"), 2);
    assert_non_null(strstr(out, "missing.png"));
    assert_int_equal(diff("a.png c.png"), 2);
    assert_non_null(strstr(out, "12x9 vs 9x12"));
    assert_int_equal(diff("a.png junk.png"), 2);
    assert_non_null(strstr(out, "junk.png"));
    assert_int_equal(diff("a.png trunc.png"), 2);
    assert_non_null(strstr(out, "truncated"));
    assert_int_equal(diff("a.png"), 2);
    assert_int_equal(diff("a.png b.png c.png"), 2);
    assert_int_equal(diff("a.png b.png --threshold -1"), 2);
    assert_int_equal(diff("a.png b.png --threshold abc"), 2);
    assert_int_equal(diff("a.png b.png --bogus"), 2);
    assert_int_equal(diff("a.png b.png --heatmap-max 0"), 2);
    assert_int_equal(diff("a.png b.png --heatmap /nonexistent-dir-cvr/h.png"), 2);
    assert_int_equal(diff("--help"), 0);
    assert_non_null(strstr(out, "usage: cvr diff"));
}

static void test_json(void **state)
{
    (void)state;
    assert_int_equal(diff("a.png b.png --json"), 1);
    assert_true(out[0] == '{');
    assert_non_null(strstr(out, "\"within_threshold\": false"));
    assert_non_null(strstr(out, "\"overall\": {"));
    /* D2: "overall" at the top level, before and outside "channels" (R, G, B, A only) */
    const char *ov = strstr(out, "\"overall\": {"), *ch = strstr(out, "\"channels\": {");
    assert_non_null(ch);
    assert_true(ov < ch);
    assert_null(strstr(ch, "\"overall\""));
    assert_non_null(strstr(ch, "\"A\": {\"rmse\": "));
    assert_non_null(strstr(out, "\"B\": {\"rmse\": "));
    assert_non_null(strstr(out, "\"max_abs\": 0.0039215686274509803"));
    assert_non_null(strstr(out, "\"over_count\": 1"));
    assert_non_null(strstr(out, "\"R\": {\"rmse\": 0, \"psnr\": null"));
    assert_int_equal(diff("a.png a.exr --json"), 0);
    assert_non_null(strstr(out, "\"identical\": true"));
    assert_non_null(strstr(out, "\"within_threshold\": true"));
    assert_non_null(strstr(out, "\"ssim\": 1,"));
}

static void test_heatmap(void **state)
{
    (void)state;
    assert_int_equal(diff("a.png b.png --heatmap h.png"), 1);
    assert_non_null(strstr(out, "heatmap: h.png (scale max 0.0039215686"));
    cvr_ctx *ctx = NULL;
    cvr_image h;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(cvr_image_read(ctx, path(0, "h.png"), &h), CVR_OK);
    assert_int_equal(h.width, 12);
    assert_int_equal(h.height, 9);
    /* the one differing pixel is at the scale max: red; the rest black */
    for (int p = 0; p < 12 * 9; p++) {
        const uint8_t red[4] = {255, 0, 0, 255}, black[4] = {0, 0, 0, 255};
        assert_memory_equal(h.u8 + p * 4, p == 4 * 12 + 5 ? red : black, 4);
    }
    cvr_image_free(&h);
    /* stated maximum 2/255: the error sits at t = 1/2 -> green */
    assert_int_equal(diff("a.png b.png --heatmap h2.png --heatmap-max 0.00784313725490196 --json"), 1);
    assert_non_null(strstr(out, "\"heatmap_max\": 0.0078431372549019607"));
    assert_int_equal(cvr_image_read(ctx, path(0, "h2.png"), &h), CVR_OK);
    const uint8_t green[4] = {0, 255, 0, 255};
    assert_memory_equal(h.u8 + (4 * 12 + 5) * 4, green, 4);
    cvr_image_free(&h);
    cvr_ctx_destroy(ctx);
}

/* The value on the row named `row` (e.g. "\noverall") in column col (0 = rmse, 2 = max_abs). */
static double row_value(const char *text, const char *row, int col)
{
    const char *p = strstr(text, row);
    if (!p) return -1.0;
    p += strlen(row);
    char cols[5][64];
    if (sscanf(p, "%63s %63s %63s %63s %63s", cols[0], cols[1], cols[2], cols[3], cols[4]) != 5) return -1.0;
    return strtod(cols[col], NULL);
}

/* D1 / M4: --channels rgb|rgba: the overall row, the verdict, the heatmap and the JSON cover
 * exactly the compared channels; the A row is shown either way. */
static void test_channels(void **state)
{
    (void)state;
    /* differs only in A: rgba (the default) fails, rgb passes */
    assert_int_equal(diff("a.exr alpha.exr"), 1);
    assert_non_null(strstr(out, "(R, G, B, A)"));
    assert_true(row_value(out, "\noverall", 2) > 0.027 && row_value(out, "\noverall", 2) < 0.0275); /* 7/255 */
    assert_int_equal(diff("a.exr alpha.exr --channels rgba"), 1);
    assert_int_equal(diff("a.exr alpha.exr --channels rgb"), 0);
    assert_non_null(strstr(out, "result: PASS"));
    assert_non_null(strstr(out, "(R, G, B)"));
    assert_non_null(strstr(out, "(not compared)"));
    assert_true(row_value(out, "\noverall", 0) == 0.0);
    assert_true(row_value(out, "\nA", 2) > 0.027); /* the A row is still reported */
    assert_non_null(strstr(out, "0 pixels"));
    /* G (2 levels) and A (7 levels): overall max is G's under rgb, A's under rgba; rmse over
     * 3 or 4 channels: rgb overall^2 * 3 == G^2, rgba overall^2 * 4 == G^2 + A^2 */
    assert_int_equal(diff("a.exr galpha.exr --channels rgb"), 1);
    double g = row_value(out, "\nG", 0), av = row_value(out, "\nA", 0), o3 = row_value(out, "\noverall", 0);
    assert_true(fabs(o3 * o3 * 3.0 - g * g) < 1e-6 * g * g); /* the table prints 8 digits */
    assert_true(fabs(row_value(out, "\noverall", 2) - 2.0 / 255.0) < 1e-7);
    assert_int_equal(diff("a.exr galpha.exr --channels rgb --threshold 0.008"), 0);
    assert_int_equal(diff("a.exr galpha.exr --threshold 0.008"), 1);
    double o4 = row_value(out, "\noverall", 0);
    assert_true(fabs(o4 * o4 * 4.0 - (g * g + av * av)) < 1e-6 * (g * g + av * av));
    /* JSON names the channels */
    assert_int_equal(diff("a.exr alpha.exr --channels rgb --json"), 0);
    assert_non_null(strstr(out, "\"compared\": \"rgb\", \"compared_channels\": [\"R\", \"G\", \"B\"]"));
    assert_non_null(strstr(out, "\"identical\": true"));
    assert_int_equal(diff("a.exr alpha.exr --json"), 1);
    assert_non_null(strstr(out, "\"compared\": \"rgba\", \"compared_channels\": [\"R\", \"G\", \"B\", \"A\"]"));
    /* heatmap: rgb ignores the A difference (all black), rgba shows it red */
    cvr_ctx *ctx = NULL;
    cvr_image h;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(diff("a.exr alpha.exr --channels rgb --heatmap ha3.png"), 0);
    assert_int_equal(cvr_image_read(ctx, path(0, "ha3.png"), &h), CVR_OK);
    const uint8_t red[4] = {255, 0, 0, 255}, black[4] = {0, 0, 0, 255};
    for (int p = 0; p < 12 * 9; p++) assert_memory_equal(h.u8 + p * 4, black, 4);
    cvr_image_free(&h);
    assert_int_equal(diff("a.exr alpha.exr --heatmap ha4.png"), 1);
    assert_int_equal(cvr_image_read(ctx, path(0, "ha4.png"), &h), CVR_OK);
    assert_memory_equal(h.u8 + (2 * 12 + 1) * 4, red, 4);
    cvr_image_free(&h);
    cvr_ctx_destroy(ctx);
    /* bad values exit 2 */
    assert_int_equal(diff("a.exr alpha.exr --channels rg"), 2);
    assert_non_null(strstr(out, "--channels"));
    assert_int_equal(diff("a.exr alpha.exr --channels RGB"), 2);
    assert_int_equal(diff("a.exr alpha.exr --channels"), 2);
    assert_int_equal(diff("--help"), 0);
    assert_non_null(strstr(out, "  --channels SET"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exit_status),
        cmocka_unit_test(test_json),
        cmocka_unit_test(test_heatmap),
        cmocka_unit_test(test_channels),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
