/* test_cli_compare.c — `cvr render --method raycast` (the oracle through the render command)
 * and `--compare TRUTH [--heatmap ERR.png]`: metrics of a method against the oracle. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cvr.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

static char out[16384];

/* Overall RMSE on the "overall" row of the metrics table, or -1. */
static double overall_rmse(const char *text)
{
    const char *p = strstr(text, "\noverall");
    double v = -1.0;
    if (p && sscanf(p + 8, "%lf", &v) != 1) v = -1.0;
    return v;
}

/* Column col (0 = rmse, 2 = max_abs) of the table row named `row` ("\nR", "\noverall"), or -1. */
static double row_value(const char *text, const char *row, int col)
{
    const char *p = strstr(text, row);
    char cols[5][64];
    if (!p || sscanf(p + strlen(row), "%63s %63s %63s %63s %63s", cols[0], cols[1], cols[2], cols[3], cols[4]) != 5)
        return -1.0;
    return strtod(cols[col], NULL);
}

/* C1 / M4: --compare's overall row covers exactly R, G, B (and says so): on an f32 render against
 * the oracle, overall rmse^2 * 3 == R^2 + G^2 + B^2 and the A row, printed for information, is
 * left out; cvr diff --channels rgb of the same two files prints the same overall row. */
static void test_compare_overall_is_rgb(void **state)
{
    (void)state;
    char cmd[4096], truth[1024], img[1024];
    snprintf(truth, sizeof truth, "%s/t_rgb.exr", tu_tmpdir());
    snprintf(img, sizeof img, "%s/i_rgb.exr", tu_tmpdir());
    snprintf(cmd, sizeof cmd, "%s render --grid graded:6x6x6 --method raycast --size 40x32 -o %s", tu_cli(), truth);
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    snprintf(cmd, sizeof cmd, "%s render --grid graded:6x6x6 --method incoherent --framebuffer f32 --size 40x32 -o %s --compare %s",
             tu_cli(), img, truth);
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    assert_non_null(strstr(out, "(R, G, B)"));
    assert_non_null(strstr(out, "(not compared)"));
    double r = row_value(out, "\nR", 0), g = row_value(out, "\nG", 0), b = row_value(out, "\nB", 0);
    double a = row_value(out, "\nA", 0), o = row_value(out, "\noverall", 0);
    double rgb = r * r + g * g + b * b;
    assert_true(o > 0.0 && a > 0.0);
    assert_true(fabs(o * o * 3.0 - rgb) <= 1e-6 * rgb); /* the table prints 8 digits */
    assert_true(fabs(o * o * 4.0 - (rgb + a * a)) > 1e-3 * (rgb + a * a)); /* not the 4-channel mean */
    char compare_overall[256];
    const char *p = strstr(out, "\noverall");
    assert_non_null(p);
    snprintf(compare_overall, sizeof compare_overall, "%.*s", (int)strcspn(p + 1, "\n"), p + 1);
    snprintf(cmd, sizeof cmd, "%s diff %s %s --channels rgb", tu_cli(), img, truth);
    assert_int_equal(tu_run(cmd, out, sizeof out), 1);
    assert_non_null(strstr(out, compare_overall));
    /* rgba (cvr diff's default) includes the alpha difference */
    snprintf(cmd, sizeof cmd, "%s diff %s %s", tu_cli(), img, truth);
    assert_int_equal(tu_run(cmd, out, sizeof out), 1);
    double o4 = row_value(out, "\noverall", 0);
    assert_true(fabs(o4 * o4 * 4.0 - (rgb + a * a)) <= 1e-6 * (rgb + a * a));
}

static void test_raycast_then_compare(void **state)
{
    (void)state;
    char cmd[4096], truth[1024], heat[1024];
    snprintf(truth, sizeof truth, "%s/truth.exr", tu_tmpdir());
    snprintf(heat, sizeof heat, "%s/err.png", tu_tmpdir());
    snprintf(cmd, sizeof cmd, "%s render --grid warped:6x6x6 --method raycast --size 48x40 -o %s", tu_cli(), truth);
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    assert_non_null(strstr(out, "raycast"));
    cvr_image img = {0, 0, CVR_PIXEL_U8, NULL, NULL};
    assert_int_equal(cvr_image_read(NULL, truth, &img), CVR_OK);
    assert_int_equal(img.width, 48);
    assert_int_equal(img.height, 40);
    assert_int_equal(img.type, CVR_PIXEL_F32);
    cvr_image_free(&img);

    /* The oracle against itself: zero error. */
    snprintf(cmd, sizeof cmd, "%s render --grid warped:6x6x6 --method raycast --size 48x40 -o %s/t2.exr --compare %s",
             tu_cli(), tu_tmpdir(), truth);
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    assert_true(overall_rmse(out) == 0.0);

    /* Incoherent projection is closer to the oracle than faces-depth (paper 2.2 vs 2.4). */
    double e_inc, e_fd;
    snprintf(cmd, sizeof cmd,
             "%s render --grid warped:6x6x6 --method incoherent --size 48x40 --framebuffer f32 -o %s/i.exr "
             "--compare %s --heatmap %s",
             tu_cli(), tu_tmpdir(), truth, heat);
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    e_inc = overall_rmse(out);
    assert_true(tu_file_exists(heat));
    assert_non_null(strstr(out, "heatmap:"));
    snprintf(cmd, sizeof cmd,
             "%s render --grid warped:6x6x6 --method faces-depth --size 48x40 --framebuffer f32 -o %s/f.exr "
             "--compare %s",
             tu_cli(), tu_tmpdir(), truth);
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    e_fd = overall_rmse(out);
    assert_true(e_inc > 0.0);
    assert_true(e_inc < e_fd);
}

static void test_compare_errors(void **state)
{
    (void)state;
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "%s render --grid box:4x4x4 --method incoherent --size 16x16 -o %s/a.png --compare %s/none.exr",
             tu_cli(), tu_tmpdir(), tu_tmpdir());
    int rc = tu_run(cmd, out, sizeof out);
    assert_int_equal(rc, 2);
    assert_non_null(strstr(out, "--compare"));
    /* size mismatch */
    snprintf(cmd, sizeof cmd, "%s render --grid box:4x4x4 --method raycast --size 16x16 -o %s/b.exr", tu_cli(), tu_tmpdir());
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    snprintf(cmd, sizeof cmd, "%s render --grid box:4x4x4 --method incoherent --size 17x16 -o %s/c.png --compare %s/b.exr",
             tu_cli(), tu_tmpdir(), tu_tmpdir());
    assert_int_equal(tu_run(cmd, out, sizeof out), 2);
    /* heatmap without compare, bad supersample */
    snprintf(cmd, sizeof cmd, "%s render --grid box:4x4x4 --method incoherent -o %s/d.png --heatmap %s/h.png", tu_cli(),
             tu_tmpdir(), tu_tmpdir());
    assert_int_equal(tu_run(cmd, out, sizeof out), 2);
    snprintf(cmd, sizeof cmd, "%s render --grid box:4x4x4 --method raycast --supersample 0 -o %s/e.exr", tu_cli(), tu_tmpdir());
    assert_int_equal(tu_run(cmd, out, sizeof out), 2);
}

/* Review findings: overflowing scales are errors, never NaN pixels or a blank image; output that
 * cannot be written is an error. */
static void test_overflow_and_output_errors(void **state)
{
    (void)state;
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "%s raycast --grid warped:5x5x5 --opacity 1e308 --size 16x16 -o %s/o.exr", tu_cli(),
             tu_tmpdir());
    assert_int_equal(tu_run(cmd, out, sizeof out), 2);
    assert_non_null(strstr(out, "too large"));
    snprintf(cmd, sizeof cmd, "%s render --grid warped:5x5x5 --method raycast --intensity 1e200 --size 16x16 -o %s/o.exr",
             tu_cli(), tu_tmpdir());
    assert_int_equal(tu_run(cmd, out, sizeof out), 2);
    snprintf(cmd, sizeof cmd, "%s render --grid warped:5x5x5 --method faces-depth --intensity 1e39 --size 16x16 -o %s/i.png",
             tu_cli(), tu_tmpdir());
    assert_int_equal(tu_run(cmd, out, sizeof out), 2);
    assert_non_null(strstr(out, "intensity"));
    /* a dimension beyond range is an error quoting it, not a silently different size */
    snprintf(cmd, sizeof cmd, "%s info --grid box:99999999999999999999x2x2", tu_cli());
    assert_int_equal(tu_run(cmd, out, sizeof out), 2);
    assert_non_null(strstr(out, "99999999999999999999"));
    assert_non_null(strstr(out, "CVR_ERR_DIMS"));
    /* a tiny number that underflows (ERANGE) is still a number */
    snprintf(cmd, sizeof cmd, "%s raycast --grid box:3x3x3 --size 8x8 --min-transmittance 1e-320 -o %s/m.exr", tu_cli(),
             tu_tmpdir());
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    if (tu_file_exists("/dev/full")) {
        snprintf(cmd, sizeof cmd, "%s info --grid box:3x3x3 > /dev/full", tu_cli());
        assert_int_equal(tu_run(cmd, out, sizeof out), 2);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_raycast_then_compare),
        cmocka_unit_test(test_compare_errors),
        cmocka_unit_test(test_compare_overall_is_rgb),
        cmocka_unit_test(test_overflow_and_output_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
