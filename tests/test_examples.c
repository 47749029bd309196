/* test_examples.c — the README's library examples (the .c files in data/examples, built by make test
 * against the public headers only) run and produce what they say. */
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

static void test_oracle_example(void **state)
{
    (void)state;
    const char *b = getenv("CVR_BUILD");
    char exe[1024], cmd[4096], path[2048], out[4096];
    snprintf(exe, sizeof exe, "%s/examples/oracle", (b && *b) ? b : "build");
    assert_true(tu_file_exists(exe));
    /* run it in the temporary directory; a relative build path is relative to the project root */
    if (exe[0] == '/') snprintf(cmd, sizeof cmd, "cd %s && %s", tu_tmpdir(), exe);
    else snprintf(cmd, sizeof cmd, "cd %s && \"$OLDPWD/%s\"", tu_tmpdir(), exe);
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    snprintf(path, sizeof path, "%s/truth.exr", tu_tmpdir());
    cvr_image img = {0, 0, CVR_PIXEL_U8, NULL, NULL};
    assert_int_equal(cvr_image_read(NULL, path, &img), CVR_OK);
    assert_int_equal(img.width, 512);
    assert_int_equal(img.height, 512);
    /* the centre pixel looks through the grid: some opacity */
    assert_true(img.f32[4 * (256 * 512 + 256) + 3] > 0.01f);
    cvr_image_free(&img);
}

/* The golden example runs from the project root (where its default stored file,
 * data/examples/golden-ogrid.exr, is found): cmd gets the example with the arguments args. */
static void golden_cmd(char *cmd, size_t size, const char *args)
{
    const char *b = getenv("CVR_BUILD");
    char exe[1024];
    snprintf(exe, sizeof exe, "%s/examples/golden", (b && *b) ? b : "build");
    assert_true(tu_file_exists(exe));
    snprintf(cmd, size, "\"%s\" %s", exe, args);
}

static void test_golden_example_passes(void **state)
{
    (void)state;
    char cmd[4096], out[4096];
    golden_cmd(cmd, sizeof cmd, "");
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    assert_non_null(strstr(out, "rgb rmse"));
    assert_non_null(strstr(out, "PASS"));
    assert_null(strstr(out, "FAIL"));
}

static void test_golden_example_fails_past_tolerance(void **state)
{
    (void)state;
    char cmd[4096], out[4096];
    /* far below the measured error of the method against the oracle (about 2.7e-3) */
    golden_cmd(cmd, sizeof cmd, "data/examples/golden-ogrid.exr 1e-6");
    assert_int_equal(tu_run(cmd, out, sizeof out), 1);
    assert_non_null(strstr(out, "FAIL"));
    assert_null(strstr(out, "PASS"));
}

static void test_golden_example_missing_file(void **state)
{
    (void)state;
    char cmd[4096], out[4096], missing[2048];
    snprintf(missing, sizeof missing, "%s/no-such-golden.exr", tu_tmpdir());
    golden_cmd(cmd, sizeof cmd, missing);
    assert_int_equal(tu_run(cmd, out, sizeof out), 2);
    assert_non_null(strstr(out, missing)); /* the message names the file */
    assert_null(strstr(out, "PASS"));
    assert_null(strstr(out, "FAIL"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_oracle_example),
                                       cmocka_unit_test(test_golden_example_passes),
                                       cmocka_unit_test(test_golden_example_fails_past_tolerance),
                                       cmocka_unit_test(test_golden_example_missing_file)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
