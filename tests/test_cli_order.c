/* test_cli_order.c — `cvr order`: figures on a synthetic grid, --verify, --json, centroid,
 * the shared view options, usage errors and exit codes. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <string.h>
#include "support/testutil.h"

static int run(const char *args, char *out, size_t outsz)
{
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "%s order %s 2>&1", tu_cli(), args);
    return tu_run(cmd, out, outsz);
}

static void test_box_verify(void **state)
{
    (void)state;
    char out[4096];
    assert_int_equal(run("--grid box:6x5x4 --verify", out, sizeof out), 0);
    assert_non_null(strstr(out, "cells: 60\n"));
    assert_non_null(strstr(out, "violations: 0\n"));
    assert_non_null(strstr(out, "cycles: 0\n"));
    /* 5x4x3 cells: 4*4*3 + 5*3*3 + 5*4*2 = 48 + 45 + 40 = 133 shared faces */
    assert_non_null(strstr(out, "faces_checked: 133\n"));
    assert_non_null(strstr(out, "time_ms: "));
    /* without --verify: no violations line, cycles still there */
    assert_int_equal(run("--grid box:6x5x4", out, sizeof out), 0);
    assert_null(strstr(out, "violations:"));
    assert_non_null(strstr(out, "cycles: 0\n"));
}

static void test_views_and_methods(void **state)
{
    (void)state;
    char out[4096];
    assert_int_equal(run("--grid ogrid:6x17x4 --azimuth 200 --elevation -35 --roll 10 --zoom 1.5 --perspective 50 "
                         "--size 320x200 --verify",
                         out, sizeof out),
                     0);
    assert_non_null(strstr(out, "perspective"));
    assert_non_null(strstr(out, "violations: 0\n"));
    assert_int_equal(run("--grid box:5x5x5 --order centroid --verify", out, sizeof out), 0);
    assert_non_null(strstr(out, "order: centroid"));
    assert_non_null(strstr(out, "violations: 0\n"));
    /* a warped grid's centroid order violates faces: exit 1 with --verify */
    int rc = run("--grid warped:9x9x9 --order centroid --verify --azimuth 10 --elevation 60", out, sizeof out);
    assert_int_equal(rc, 1);
    assert_null(strstr(out, "violations: 0\n"));
    assert_int_equal(run("--grid box:4x3x3 --verify --json", out, sizeof out), 0);
    assert_non_null(strstr(out, "\"cells\": 12"));
    assert_non_null(strstr(out, "\"violations\": 0"));
    assert_non_null(strstr(out, "\"cycles\": 0"));
    assert_non_null(strstr(out, "\"grid\": \"box:4x3x3\""));
    assert_true(out[0] == '{');
}

static void test_nasa(void **state)
{
    (void)state;
    const char *x = tu_data_path(0, "bluntfinxyz.bin"), *q = tu_data_path(1, "bluntfinq.bin");
    if (!tu_file_exists(x) || !tu_file_exists(q)) skip();
    char args[1200], out[4096];
    snprintf(args, sizeof args, "--xyz %s --q %s --verify", x, q);
    assert_int_equal(run(args, out, sizeof out), 0);
    assert_non_null(strstr(out, "cells: 37479\n"));
    assert_non_null(strstr(out, "violations: 0\n"));
}

static void test_usage_errors(void **state)
{
    (void)state;
    char out[4096];
    assert_int_equal(run("", out, sizeof out), 2);
    assert_non_null(strstr(out, "exactly one of --xyz"));
    assert_int_equal(run("--grid box --order zigzag", out, sizeof out), 2);
    assert_non_null(strstr(out, "bfsdfs or centroid"));
    assert_int_equal(run("--grid box --size 10", out, sizeof out), 2);
    assert_non_null(strstr(out, "WxH"));
    assert_int_equal(run("--grid box --size 0x10", out, sizeof out), 2);
    assert_int_equal(run("--grid box --zoom 0", out, sizeof out), 2);
    assert_int_equal(run("--grid box --perspective 170", out, sizeof out), 2);
    assert_int_equal(run("--grid box --azimuth north", out, sizeof out), 2);
    assert_int_equal(run("--grid nosuchgrid", out, sizeof out), 2);
    assert_int_equal(run("--grid box --q x.bin", out, sizeof out), 2);
    assert_int_equal(run("--grid box --bogus", out, sizeof out), 2);
    assert_int_equal(run("--grid box extra", out, sizeof out), 2);
    assert_int_equal(run("--xyz /nonexistent/x.bin", out, sizeof out), 2);
    assert_non_null(strstr(out, "/nonexistent/x.bin"));
    assert_int_equal(run("--help", out, sizeof out), 0);
    assert_non_null(strstr(out, "usage: cvr order"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_box_verify),
        cmocka_unit_test(test_views_and_methods),
        cmocka_unit_test(test_nasa),
        cmocka_unit_test(test_usage_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
