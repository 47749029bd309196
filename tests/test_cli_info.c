/* test_cli_info.c — `cvr info` end to end: the figures the issue asks for on the NASA grids,
 * synthetic grids, --json, and clean failures (exit status 1 or 2 with a message, never a
 * signal) on usage errors, truncated and corrupted files. */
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

static char out[65536];

static int run(const char *args)
{
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "%s %s", tu_cli(), args);
    return tu_run(cmd, out, sizeof out);
}

static void has(const char *s)
{
    if (!strstr(out, s)) fail_msg("expected '%s' in output:\n%s", s, out);
}

static int have_data(void) { return tu_file_exists(tu_data_path(0, "bluntfinxyz.bin")); }

static void test_bluntfin(void **state)
{
    (void)state;
    if (!have_data()) skip();
    char a[4096];
    snprintf(a, sizeof a, "info --xyz '%s' --q '%s'", tu_data_path(0, "bluntfinxyz.bin"),
             tu_data_path(1, "bluntfinq.bin"));
    assert_int_equal(run(a), 0);
    has("dimensions: 40 x 32 x 32\n");
    has("points: 40960\n");
    has("cells: 37479\n");
    has("scalar: density 0.1926 .. 4.9775\n");
    has("iblank: none\n");
    has("big-endian, no record markers, single grid, float32, no IBLANK");
    has("484 trailing bytes");
    has("degenerate cells: zero-edge ");
    snprintf(a, sizeof a, "info --xyz '%s' --q '%s' --json", tu_data_path(0, "bluntfinxyz.bin"),
             tu_data_path(1, "bluntfinq.bin"));
    assert_int_equal(run(a), 0);
    has("\"dimensions\": [40, 32, 32]");
    has("\"cells\": 37479");
    has("\"name\": \"density\"");
    has("\"iblank\": null");
}

static void test_post(void **state)
{
    (void)state;
    if (!have_data()) skip();
    char a[4096];
    snprintf(a, sizeof a, "info --xyz '%s' --q '%s' --function 153", tu_data_path(0, "postxyz.bin"),
             tu_data_path(1, "postq.bin"));
    assert_int_equal(run(a), 0);
    has("dimensions: 38 x 76 x 38\n");
    has("iblank: -1: 4332, 1: 105412\n");
    has("scalar: velocity magnitude 0 .. 1.3914\n");
    snprintf(a, sizeof a, "info --json --xyz '%s'", tu_data_path(0, "postxyz.bin"));
    assert_int_equal(run(a), 0);
    has("\"iblank\": {\"-1\": 4332, \"1\": 105412}");
    /* explicit layout options that agree with the file */
    snprintf(a, sizeof a,
             "info --xyz '%s' --byte-order big --real-size 4 --record-markers no --iblank yes --multi-grid no "
             "--block 0",
             tu_data_path(0, "postxyz.bin"));
    assert_int_equal(run(a), 0);
    /* and one that does not */
    snprintf(a, sizeof a, "info --xyz '%s' --iblank no", tu_data_path(0, "postxyz.bin"));
    assert_int_equal(run(a), 2);
    has("cvr info: ");
    snprintf(a, sizeof a, "info --xyz '%s' --q '%s' --function 170", tu_data_path(0, "postxyz.bin"),
             tu_data_path(1, "postq.bin"));
    assert_int_equal(run(a), 2); /* entropy of negative pressure */
    has("entropy");
}

static void test_combustor(void **state)
{
    (void)state;
    if (!have_data()) skip();
    char a[4096];
    snprintf(a, sizeof a, "info --xyz '%s' --q '%s' --gamma 1.3 --gas-constant 2", tu_data_path(0, "combxyz.bin"),
             tu_data_path(1, "combq.bin"));
    assert_int_equal(run(a), 0);
    has("dimensions: 57 x 33 x 25\n");
    has("cells: 43008\n");
}

static void test_synthetic(void **state)
{
    (void)state;
    assert_int_equal(run("info --grid box"), 0);
    has("source: box\n");
    has("dimensions: 17 x 17 x 17\n");
    has("points: 4913\n");
    has("cells: 4096\n");
    has("scalar: x 0 .. 1\n");
    has("bounds: x 0 .. 1, y 0 .. 1, z 0 .. 1\n");
    has("cell volume: min 2.4414e-04 max 2.4414e-04 ratio 1\n");
    assert_int_equal(run("info --grid degenerate-bad"), 0);
    has("degenerate cells: zero-edge 7, zero-face 4, violating 2\n");
    has("ratio inf\n");
    has("nonpositive-volume cells: 1\n");
    assert_int_equal(run("info --grid degenerate:4x4x4 --json"), 0);
    has("\"zero_edge_cells\": 14, \"zero_face_cells\": 11, \"violating_cells\": 0");
    assert_int_equal(run("info --grid graded:5x5x5"), 0);
    has("ratio 1e+04\n");
    assert_int_equal(run("help info"), 0);
    has("--xyz");
    assert_int_equal(run("info --help"), 0);
}

static void test_usage_errors(void **state)
{
    (void)state;
    const char *bad[] = {
        "info",
        "info --grid nope",
        "info --grid box:1x2x2",
        "info --grid box --xyz x.bin",
        "info --grid box --q q.bin",
        "info --xyz x.bin --function 153",
        "info --xyz /nonexistent/x.bin",
        "info --grid box --bogus",
        "info --grid box extra",
        "info --xyz x --real-size 5",
        "info --xyz x --byte-order middle",
        "info --xyz x --iblank maybe",
        "info --xyz x --gamma abc",
        "info --xyz x --block -1",
        "info --xyz",
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        int rc = run(bad[i]);
        if (rc != 2) fail_msg("'%s' exited %d, want 2:\n%s", bad[i], rc, out);
        has("cvr info");
    }
    if (have_data()) {
        char a[4096];
        snprintf(a, sizeof a, "info --xyz '%s' --q '%s' --function 999", tu_data_path(0, "bluntfinxyz.bin"),
                 tu_data_path(1, "bluntfinq.bin"));
        assert_int_equal(run(a), 2);
        has("100 density");
    }
}

/* Truncated and corrupted copies of the real files through the CLI: exit 1 or 2, a message. */
static void test_bad_files(void **state)
{
    (void)state;
    if (!have_data()) skip();
    const char *names[6] = {"bluntfinxyz.bin", "postxyz.bin", "combxyz.bin", "bluntfinq.bin", "postq.bin", "combq.bin"};
    const char *xyz_of[6] = {NULL, NULL, NULL, "bluntfinxyz.bin", "postxyz.bin", "combxyz.bin"};
    const double fracs[4] = {0.0, 0.00001, 0.37, 0.9};
    char path[1024], a[4096];
    for (int f = 0; f < 6; f++) {
        size_t len;
        unsigned char *b = tu_read_file(tu_data_path(0, names[f]), &len);
        assert_non_null(b);
        for (int t = 0; t < 5; t++) {
            size_t cut = t < 4 ? (size_t)(fracs[t] * (double)len) : 7;
            snprintf(path, sizeof path, "%s/cut_%s", tu_tmpdir(), names[f]);
            assert_int_equal(tu_write_file(path, b, cut), 0);
            if (xyz_of[f])
                snprintf(a, sizeof a, "info --xyz '%s' --q '%s'", tu_data_path(0, xyz_of[f]), path);
            else
                snprintf(a, sizeof a, "info --xyz '%s'", path);
            int rc = run(a);
            if (rc != 1 && rc != 2) fail_msg("%s cut at %zu: exit %d\n%s", names[f], cut, rc, out);
            has("cvr info: ");
            has(path);
        }
        /* corrupted header: zero dimension */
        memset(b + 4, 0, 4);
        snprintf(path, sizeof path, "%s/bad_%s", tu_tmpdir(), names[f]);
        assert_int_equal(tu_write_file(path, b, len), 0);
        if (xyz_of[f]) snprintf(a, sizeof a, "info --xyz '%s' --q '%s'", tu_data_path(0, xyz_of[f]), path);
        else snprintf(a, sizeof a, "info --xyz '%s'", path);
        int rc = run(a);
        if (rc != 1 && rc != 2) fail_msg("%s with a zero dimension: exit %d\n%s", names[f], rc, out);
        has("cvr info: ");
        free(b);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bluntfin),     cmocka_unit_test(test_post),      cmocka_unit_test(test_combustor),
        cmocka_unit_test(test_synthetic),    cmocka_unit_test(test_usage_errors), cmocka_unit_test(test_bad_files),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
