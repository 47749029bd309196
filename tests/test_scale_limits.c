/* test_scale_limits.c — issue 16 (scale): a grid too large for memory is a clear error before
 * allocation, never an OOM kill. Through the CLI, with the limits at their defaults: a synthetic
 * grid of 216 M points is refused by max_points for every method and the oracle (exit 2, the
 * library's message naming the limit and both values), and the refusal comes before the grid is
 * allocated: it is the same message when the address space is held to 256 MB (ulimit -v), far
 * below the 7 GB such a grid would take. A grid within max_points whose structures pass
 * max_view_bytes is refused the same way. And a grid that passes every limit but not the memory
 * the process may have is a clean "out of memory" (exit 2), never a signal. The address-space
 * cases are skipped in sanitizer builds (their shadow memory needs terabytes of address space). */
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

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define SANITIZED 1
#endif
#endif
#ifndef SANITIZED
#define SANITIZED 0
#endif

static const char *const methods[] = {"depthless", "faces-depth", "splat", "incoherent", "tetra"};
#define NMETHODS (sizeof methods / sizeof methods[0])

static char out[8192];

/* Run the CLI with args, the address space held to as_kb (0: no limit); its exit status
 * (128 + signal when killed), its output in out. */
static int cli(unsigned as_kb, const char *args)
{
    char cmd[4096];
    if (as_kb) snprintf(cmd, sizeof cmd, "ulimit -v %u && exec %s %s", as_kb, tu_cli(), args);
    else snprintf(cmd, sizeof cmd, "%s %s", tu_cli(), args);
    out[0] = '\0';
    return tu_run(cmd, out, sizeof out);
}

static const char *tmp(const char *name)
{
    static char p[1024];
    snprintf(p, sizeof p, "%s/%s", tu_tmpdir(), name);
    return p;
}

/* exit 2 and every needle in the output */
static void expect_error(int rc, const char *n1, const char *n2)
{
    if (rc != 2 || !strstr(out, n1) || (n2 && !strstr(out, n2)))
        print_message("exit %d, output: %s\n(wanted '%s'%s%s)\n", rc, out, n1, n2 ? " and " : "", n2 ? n2 : "");
    assert_int_equal(rc, 2);
    assert_non_null(strstr(out, n1));
    if (n2) assert_non_null(strstr(out, n2));
}

/* 600^3 points: refused by max_points before anything is allocated, every method and the oracle */
static void test_too_many_points(void **state)
{
    (void)state;
    char args[2048];
    const unsigned caps[2] = {0, SANITIZED ? 0 : 256000};
    for (int c = 0; c < 2; c++) {
        if (c == 1 && caps[1] == 0) break;
        for (size_t m = 0; m < NMETHODS; m++) {
            snprintf(args, sizeof args, "render --grid warped:600x600x600 --method %s -o %s", methods[m], tmp("big.png"));
            expect_error(cli(caps[c], args), "warped:600x600x600: limit max_points: 216000000 asked", " allowed (cvr_ctx_set_limits)");
            assert_null(strstr(out, "out of memory"));
        }
        snprintf(args, sizeof args, "raycast --grid warped:600x600x600 --size 64x64 -o %s", tmp("big.png"));
        expect_error(cli(caps[c], args), "limit max_points: 216000000 asked", NULL);
        /* past the hard cap of the grid format (CVR_GRID_MAX_POINTS), above any limit */
        snprintf(args, sizeof args, "render --grid warped:4097x4096x4096 --method incoherent -o %s", tmp("big.png"));
        expect_error(cli(caps[c], args), "4097 x 4096 x 4096: more than 268435456 points", NULL);
    }
    assert_int_equal(tu_file_exists(tmp("big.png")), 0);
}

/* a grid within max_points whose structures pass max_view_bytes: refused before they exist */
static void test_view_bytes(void **state)
{
    (void)state;
    char args[2048];
    const unsigned cap = SANITIZED ? 0 : 400000;
    for (size_t m = 0; m < NMETHODS; m++) {
        snprintf(args, sizeof args, "render --grid warped:41x41x41 --method %s --size 64x64 --max-view-bytes 100000 -o %s",
                 methods[m], tmp("vb.png"));
        expect_error(cli(cap, args), "limit max_view_bytes", "100000 allowed");
    }
    snprintf(args, sizeof args, "raycast --grid warped:41x41x41 --size 64x64 --max-view-bytes 100000 -o %s", tmp("vb.png"));
    expect_error(cli(cap, args), "limit max_view_bytes", "100000 allowed");
    /* the same grid renders with the default limits */
    snprintf(args, sizeof args, "render --grid warped:41x41x41 --method incoherent --size 64x64 -o %s", tmp("vb.png"));
    assert_int_equal(cli(0, args), 0);
    assert_int_equal(tu_file_exists(tmp("vb.png")), 1);
}

/* within every limit but over the memory the process may have: "out of memory", exit 2, no signal */
static void test_out_of_memory_is_an_error(void **state)
{
    (void)state;
    if (SANITIZED) {
        print_message("skipped: a sanitizer build cannot run under ulimit -v\n");
        skip();
    }
    char args[2048];
    int nomem = 0;
    for (size_t m = 0; m < NMETHODS; m++) {
        snprintf(args, sizeof args, "render --grid warped:81x81x81 --method %s --size 64x64 -o %s", methods[m],
                 tmp("oom.png"));
        int rc = cli(140000, args);
        if (rc != 0 && (rc != 2 || !strstr(out, "out of memory")))
            print_message("%s: exit %d, output: %s\n", methods[m], rc, out);
        assert_true(rc == 0 || (rc == 2 && strstr(out, "out of memory") != NULL));
        nomem += rc == 2;
    }
    snprintf(args, sizeof args, "raycast --grid warped:121x121x121 --size 64x64 -o %s", tmp("oom.png"));
    int rc = cli(140000, args);
    if (rc != 0 && (rc != 2 || !strstr(out, "out of memory"))) print_message("oracle: exit %d, output: %s\n", rc, out);
    assert_true(rc == 0 || (rc == 2 && strstr(out, "out of memory") != NULL));
    nomem += rc == 2;
    /* the memory-hungry methods (incoherent: ~400 bytes a cell) did run out: the path was taken */
    assert_true(nomem >= 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_too_many_points),
        cmocka_unit_test(test_view_bytes),
        cmocka_unit_test(test_out_of_memory_is_an_error),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
