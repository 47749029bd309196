/* test_transfer.c — transfer functions (transfer.c rules T1-T5): parsing, errors naming the
 * line, evaluation at, between and outside points, steps, normalized vs absolute, loading. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "cvr.h"
#include "support/testutil.h"

static void eval4(const cvr_tf *tf, double s, double r, double g, double b, double a)
{
    double v[4];
    cvr_tf_eval(tf, s, v);
    if (fabs(v[0] - r) > 1e-12 || fabs(v[1] - g) > 1e-12 || fabs(v[2] - b) > 1e-12 || fabs(v[3] - a) > 1e-12)
        print_message("eval(%g) = %g %g %g %g, expected %g %g %g %g\n", s, v[0], v[1], v[2], v[3], r, g, b, a);
    assert_true(fabs(v[0] - r) <= 1e-12);
    assert_true(fabs(v[1] - g) <= 1e-12);
    assert_true(fabs(v[2] - b) <= 1e-12);
    assert_true(fabs(v[3] - a) <= 1e-12);
}

static const char *EXAMPLE = "# cvr transfer function\n"
                             "space normalized      # or: absolute\n"
                             "# scalar  r    g    b    opacity\n"
                             "0.0       0    0    1    0\n"
                             "0.5       0    1    0    0.5\n"
                             "1.0       1    0    0    1\n";

static void test_parse_example(void **state)
{
    (void)state;
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_parse(NULL, EXAMPLE, "ex.tf", &tf), CVR_OK);
    assert_int_equal(cvr_tf_num_points(tf), 3);
    assert_int_equal(cvr_tf_is_normalized(tf), 1);
    /* T2: before set_range the normalized space is 0..1 */
    eval4(tf, 0.25, 0, 0.5, 0.5, 0.25);
    cvr_tf_set_range(tf, 10.0, 20.0);
    const cvr_tf_point *p = cvr_tf_points_abs(tf);
    assert_true(p[0].s == 10.0 && p[1].s == 15.0 && p[2].s == 20.0);
    /* T5 at and between points */
    eval4(tf, 10.0, 0, 0, 1, 0);
    eval4(tf, 15.0, 0, 1, 0, 0.5);
    eval4(tf, 20.0, 1, 0, 0, 1);
    eval4(tf, 12.5, 0, 0.5, 0.5, 0.25);
    eval4(tf, 17.5, 0.5, 0.5, 0, 0.75);
    /* T4 clamped outside, NaN takes the first point */
    eval4(tf, -1e300, 0, 0, 1, 0);
    eval4(tf, 9.999, 0, 0, 1, 0);
    eval4(tf, 1e300, 1, 0, 0, 1);
    eval4(tf, NAN, 0, 0, 1, 0);
    /* reversed range is swapped; equal range collapses to a step at smin */
    cvr_tf_set_range(tf, 20.0, 10.0);
    eval4(tf, 12.5, 0, 0.5, 0.5, 0.25);
    cvr_tf_set_range(tf, 3.0, 3.0);
    eval4(tf, 2.9, 0, 0, 1, 0);
    eval4(tf, 3.0, 1, 0, 0, 1);
    cvr_tf_destroy(tf);

    /* the default is the example */
    assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
    assert_int_equal(cvr_tf_num_points(tf), 3);
    assert_int_equal(cvr_tf_is_normalized(tf), 1);
    cvr_tf_set_range(tf, 0.0, 4.0);
    eval4(tf, 1.0, 0, 0.5, 0.5, 0.25);
    eval4(tf, 4.0, 1, 0, 0, 1);
    cvr_tf_destroy(tf);
    cvr_tf_destroy(NULL);
}

/* absolute space ignores set_range; T1 any order, stable for equal s (a step, T3). */
static void test_absolute_and_steps(void **state)
{
    (void)state;
    const char *txt = "space absolute\n"
                      "\n"
                      "  3   1 1 1   2   # last by s\n"
                      "1 0 0 0 0\n"
                      "2 1 0 0 1\n"
                      "\t2 0 1 0 3\n"
                      "# trailing comment without newline";
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_parse(NULL, txt, "abs.tf", &tf), CVR_OK);
    assert_int_equal(cvr_tf_is_normalized(tf), 0);
    assert_int_equal(cvr_tf_num_points(tf), 4);
    cvr_tf_set_range(tf, 100.0, 200.0); /* no effect */
    const cvr_tf_point *p = cvr_tf_points_abs(tf);
    assert_true(p[0].s == 1 && p[1].s == 2 && p[2].s == 2 && p[3].s == 3);
    assert_true(p[1].r == 1.0 && p[2].g == 1.0); /* file order kept for the tie */
    eval4(tf, 1.5, 0.5, 0, 0, 0.5);
    eval4(tf, 1.999999, 0.999999, 0, 0, 0.999999);
    eval4(tf, 2.0, 0, 1, 0, 3); /* at the step: the later point */
    eval4(tf, 2.5, 0.5, 1, 0.5, 2.5);
    eval4(tf, 3.0, 1, 1, 1, 2);
    eval4(tf, 0.0, 0, 0, 0, 0);
    cvr_tf_destroy(tf);
    /* a single point is constant; CRLF line ends */
    assert_int_equal(cvr_tf_parse(NULL, "0.5 0.2 0.4 0.6 7\r\n", "one.tf", &tf), CVR_OK);
    eval4(tf, -5, 0.2, 0.4, 0.6, 7);
    eval4(tf, 0.5, 0.2, 0.4, 0.6, 7);
    eval4(tf, 5, 0.2, 0.4, 0.6, 7);
    cvr_tf_destroy(tf);
    /* a step at the first s */
    assert_int_equal(cvr_tf_parse(NULL, "space absolute\n0 1 0 0 1\n0 0 1 0 2\n1 0 0 1 3\n", "s.tf", &tf), CVR_OK);
    eval4(tf, -1, 1, 0, 0, 1);
    eval4(tf, 0, 0, 1, 0, 2);
    eval4(tf, 0.5, 0, 0.5, 0.5, 2.5);
    cvr_tf_destroy(tf);
}

/* Evaluation agrees with a plain linear scan on many points (binary search check). */
static void test_many_points(void **state)
{
    (void)state;
    cvr_tf_point pts[37];
    for (int i = 0; i < 37; i++) {
        int k = (i * 17) % 37; /* shuffled */
        pts[i].s = k * 0.25;
        pts[i].r = (k % 5) / 4.0;
        pts[i].g = (k % 3) / 2.0;
        pts[i].b = (k % 7) / 6.0;
        pts[i].opacity = k;
    }
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create(NULL, pts, 37, 0, &tf), CVR_OK);
    for (int t = -10; t < 1000; t++) {
        double s = t * 0.0107;
        double v[4];
        cvr_tf_eval(tf, s, v);
        /* reference: k = floor(s / 0.25) */
        double ref;
        if (s <= 0) ref = 0;
        else if (s >= 9.0) ref = 36;
        else ref = s / 0.25;
        assert_true(fabs(v[3] - ref) < 1e-9);
    }
    cvr_tf_destroy(tf);
}

static void expect_parse_error(const char *text, const char *want)
{
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_tf *tf = (cvr_tf *)&ctx; /* must be reset to NULL */
    assert_int_equal(cvr_tf_parse(ctx, text, "bad.tf", &tf), CVR_ERR_PARSE);
    assert_null(tf);
    if (!strstr(cvr_ctx_errmsg(ctx), want)) print_message("message '%s' lacks '%s'\n", cvr_ctx_errmsg(ctx), want);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), want));
    cvr_ctx_destroy(ctx);
}

static void test_parse_errors(void **state)
{
    (void)state;
    expect_parse_error("0 0 0 1 0\n0.5 0 1 0\n", "bad.tf:2: expected 5 numbers");
    expect_parse_error("0 0 0 1 0\n0.5 0 1 0 1 1\n", "bad.tf:2: expected 5 numbers");
    expect_parse_error("# c\n\n0 0 0 1 zero\n", "bad.tf:3: 'zero' is not a number");
    expect_parse_error("0 0 0 1 nan\n", "bad.tf:1: values must be finite");
    expect_parse_error("0 0 0 1 1e999\n", "bad.tf:1: '1e999' is not a number");
    expect_parse_error("0 0 0 1.5 0\n", "bad.tf:1: colour components must be in [0, 1]");
    expect_parse_error("0 -0.1 0 1 0\n", "bad.tf:1: colour");
    expect_parse_error("0 0 0 1 -1\n", "bad.tf:1: opacity must be >= 0");
    expect_parse_error("0 0 0 1 0\nband 0.5 0.1 1 1 1 1\n", "bad.tf:2: unknown keyword 'band'");
    expect_parse_error("space logarithmic\n0 0 0 1 0\n", "bad.tf:1: unknown space 'logarithmic'");
    expect_parse_error("space\n", "bad.tf:1: expected 'space normalized'");
    expect_parse_error("space absolute\nspace normalized\n", "bad.tf:2: second 'space' line (first on line 1)");
    expect_parse_error("# only comments\n\n", "no control points");
    expect_parse_error("", "no control points");
    expect_parse_error("0 0 0 1 0x\n", "'0x' is not a number");
}

static void test_create_errors(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_tf *tf = NULL;
    cvr_tf_point p = {0, 0.5, 0.5, 0.5, 1};
    assert_int_equal(cvr_tf_create(ctx, &p, 0, 1, &tf), CVR_ERR_ARG);
    assert_int_equal(cvr_tf_create(ctx, NULL, 1, 1, &tf), CVR_ERR_ARG);
    assert_int_equal(cvr_tf_create(ctx, &p, 1, 1, NULL), CVR_ERR_ARG);
    p.g = 2.0;
    assert_int_equal(cvr_tf_create(ctx, &p, 1, 1, &tf), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "point 0"));
    assert_int_equal(cvr_tf_parse(ctx, NULL, "x", &tf), CVR_ERR_ARG);
    assert_int_equal(cvr_tf_parse(ctx, "0 0 0 0 0", "x", NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_tf_load(ctx, NULL, &tf), CVR_ERR_ARG);
    cvr_ctx_destroy(ctx);
}

static void test_load(void **state)
{
    (void)state;
    char path[512];
    snprintf(path, sizeof path, "%s/example.tf", tu_tmpdir());
    assert_int_equal(tu_write_file(path, EXAMPLE, strlen(EXAMPLE)), 0);
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_load(ctx, path, &tf), CVR_OK);
    assert_int_equal(cvr_tf_num_points(tf), 3);
    cvr_tf_destroy(tf);
    /* the message names the file and line */
    snprintf(path, sizeof path, "%s/bad.tf", tu_tmpdir());
    const char *bad = "0 0 0 1 0\n\n1 1 0 0\n";
    assert_int_equal(tu_write_file(path, bad, strlen(bad)), 0);
    assert_int_equal(cvr_tf_load(ctx, path, &tf), CVR_ERR_PARSE);
    char want[600];
    snprintf(want, sizeof want, "%s:3: expected 5 numbers", path);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), want));
    /* NUL bytes: not text */
    snprintf(path, sizeof path, "%s/nul.tf", tu_tmpdir());
    assert_int_equal(tu_write_file(path, "0 0 0 1 0\n\0", 11), 0);
    assert_int_equal(cvr_tf_load(ctx, path, &tf), CVR_ERR_PARSE);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "NUL"));
    /* a file over 64 MiB is not a transfer function (sparse, so cheap to make) */
    snprintf(path, sizeof path, "%s/huge.tf", tu_tmpdir());
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fseek(f, (long)(65 << 20), SEEK_SET), 0);
    assert_int_equal(fputc('\n', f), '\n');
    fclose(f);
    assert_int_equal(cvr_tf_load(ctx, path, &tf), CVR_ERR_FORMAT);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "64 MiB"));
    remove(path);
    /* missing file */
    snprintf(path, sizeof path, "%s/missing.tf", tu_tmpdir());
    assert_int_equal(cvr_tf_load(ctx, path, &tf), CVR_ERR_IO);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "missing.tf: cannot open"));
    cvr_ctx_destroy(ctx);
}

/* T2b, T5b: positions and ranges near the doubles' limits stay finite and in order (fuzzing found
 * a normalized point at -1e308 mapped to -inf, and NaN colours from it). */
static void test_extreme_positions(void **state)
{
    (void)state;
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_parse(ctx, "-1e308 1 0 0 1\n0.5 0 1 0 1\n1e308 0 0 1 2\n", "x.tf", &tf), CVR_OK);
    const double ranges[3][2] = {{-3.0, 7.0}, {-1e308, 1e308}, {-DBL_MAX, DBL_MAX}};
    const double probes[] = {-DBL_MAX, -1e300, -1.0, 0.0, 2.0, 1e300, DBL_MAX, INFINITY, -INFINITY};
    for (int r = 0; r < 3; r++) {
        cvr_tf_set_range(tf, ranges[r][0], ranges[r][1]);
        const cvr_tf_point *p = cvr_tf_points_abs(tf);
        for (size_t i = 0; i < cvr_tf_num_points(tf); i++) {
            assert_true(isfinite(p[i].s));
            if (i) assert_true(p[i].s >= p[i - 1].s);
        }
        for (size_t k = 0; k < sizeof probes / sizeof probes[0]; k++) {
            double rgba[4];
            cvr_tf_eval(tf, probes[k], rgba);
            for (int c = 0; c < 3; c++) assert_true(rgba[c] >= 0.0 && rgba[c] <= 1.0);
            assert_true(rgba[3] >= 1.0 && rgba[3] <= 2.0);
        }
    }
    /* an ordinary range keeps the ordinary arithmetic: 0.5 maps to 2 exactly */
    cvr_tf_set_range(tf, -3.0, 7.0);
    assert_true(cvr_tf_points_abs(tf)[1].s == 2.0);
    cvr_tf_destroy(tf);
    cvr_ctx_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parse_example), cmocka_unit_test(test_absolute_and_steps),
        cmocka_unit_test(test_many_points),   cmocka_unit_test(test_parse_errors),
        cmocka_unit_test(test_create_errors), cmocka_unit_test(test_load),
        cmocka_unit_test(test_extreme_positions),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
