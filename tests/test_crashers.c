/* test_crashers.c — replays the fuzz corpora and crashers (issue 13) through the same harness code
 * as the libFuzzer targets, without libFuzzer: every file under tests/fuzz/corpus/NAME/ and
 * tests/fuzz/crashers/NAME/ is run by cvr_fuzz_NAME() of tests/fuzz/fuzz_NAME.c, which aborts on a
 * contract violation (harness.h). Each file runs in a child process, so a failure names its file
 * (and under `make sanitize` a sanitizer report fails it too); the test fails when any file does.
 * A crasher is committed once its bug is fixed, so this keeps it fixed. The inputs of findings
 * still open, tests/fuzz/findings/NAME/ (README there), run too, with CVR_FUZZ_KNOWN naming every
 * open finding (harness.h): they must pass every other check. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>
#include "support/testutil.h"

#define CVR_FUZZ_NO_MAIN
#include "fuzz/fuzz_arrangement.c"
#include "fuzz/fuzz_image.c"
#include "fuzz/fuzz_oracle.c"
#include "fuzz/fuzz_plot3d.c"
#include "fuzz/fuzz_render.c"
#include "fuzz/fuzz_scene.c"
#include "fuzz/fuzz_tf.c"
#include "fuzz/fuzz_preset.c"
#include "fuzz/fuzz_vtk.c"
#include "fuzz/fuzz_vts.c"
#include "fuzz/fuzz_explore_request.c"

typedef int (*fuzz_fn)(const uint8_t *data, size_t size);

/* The open findings (ids of harness.h's known findings with inputs in tests/fuzz/findings/). */
#define FUZZ_OPEN_FINDINGS ""

static int cmp_str(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

/* Run every regular file of dir through fn, each in a child process. Returns the number of files
 * run; counts failures in *failed (and names them). A missing dir runs nothing. */
static int replay_dir(const char *dir, fuzz_fn fn, int *failed, const char *known)
{
    DIR *d = opendir(dir);
    if (!d) return 0;
    char **names = NULL;
    size_t n = 0, cap = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.') continue;
        if (n == cap) {
            cap = cap ? 2 * cap : 64;
            names = realloc(names, cap * sizeof *names);
            assert_non_null(names);
        }
        names[n] = malloc(strlen(dir) + strlen(e->d_name) + 2);
        assert_non_null(names[n]);
        sprintf(names[n], "%s/%s", dir, e->d_name);
        n++;
    }
    closedir(d);
    if (n) qsort(names, n, sizeof *names, cmp_str);
    int ran = 0;
    for (size_t i = 0; i < n; i++) {
        struct stat st;
        if (stat(names[i], &st) != 0 || !S_ISREG(st.st_mode)) {
            free(names[i]);
            continue;
        }
        size_t len = 0;
        unsigned char *data = tu_read_file(names[i], &len);
        assert_non_null(data);
        fflush(NULL);
        pid_t pid = fork();
        assert_true(pid >= 0);
        if (pid == 0) {
            if (known) setenv("CVR_FUZZ_KNOWN", known, 1);
            fn(data, len);
            _exit(0);
        }
        int status = 0;
        assert_int_equal(waitpid(pid, &status, 0), pid);
        if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
            if (WIFSIGNALED(status))
                fprintf(stderr, "FAILED: %s (signal %d)\n", names[i], WTERMSIG(status));
            else
                fprintf(stderr, "FAILED: %s (exit %d)\n", names[i], WEXITSTATUS(status));
            (*failed)++;
        }
        ran++;
        free(data);
        free(names[i]);
    }
    free(names);
    return ran;
}

static void replay(const char *name, fuzz_fn fn)
{
    char dir[256];
    int failed = 0;
    snprintf(dir, sizeof dir, "tests/fuzz/corpus/%s", name);
    int seeds = replay_dir(dir, fn, &failed, NULL);
    snprintf(dir, sizeof dir, "tests/fuzz/crashers/%s", name);
    int crashers = replay_dir(dir, fn, &failed, NULL);
    snprintf(dir, sizeof dir, "tests/fuzz/findings/%s", name);
    int pending = replay_dir(dir, fn, &failed, FUZZ_OPEN_FINDINGS);
    printf("fuzz_%s: %d seeds, %d crashers, %d open findings replayed, %d failed\n", name, seeds, crashers, pending,
           failed);
    assert_true(seeds > 0); /* every harness has a committed seed corpus */
    assert_int_equal(failed, 0);
}

/* The harnesses' own reader of fuzzed bytes: zeros past the end, little-endian words. */
static void test_reader(void **state)
{
    (void)state;
    const uint8_t b[5] = {1, 2, 3, 4, 5};
    fz_in f = fz_make(b, sizeof b);
    assert_int_equal(fz_u16(&f), 0x0201);
    assert_int_equal(fz_u32(&f), 0x00050403u);
    assert_int_equal(fz_u8(&f), 0);
    assert_true(fz_range(&f, 2.0, 3.0) == 2.0);
    f = fz_make(NULL, 7);
    assert_int_equal(fz_u8(&f), 0);
    /* an empty input runs every harness without tripping it */
    assert_int_equal(cvr_fuzz_plot3d(b, 0), 0);
    assert_int_equal(cvr_fuzz_tf(b, 0), 0);
    assert_int_equal(cvr_fuzz_scene(b, 0), 0);
    assert_int_equal(cvr_fuzz_image(b, 0), 0);
    assert_int_equal(cvr_fuzz_render(b, 0), 0);
    assert_int_equal(cvr_fuzz_oracle(b, 0), 0);
    assert_int_equal(cvr_fuzz_arrangement(b, 0), 0);
    assert_int_equal(cvr_fuzz_preset(b, 0), 0);
    assert_int_equal(cvr_fuzz_vtk(b, 0), 0);
    assert_int_equal(cvr_fuzz_vts(b, 0), 0);
    assert_int_equal(cvr_fuzz_explore_request(b, 0), 0);
}

static void test_plot3d(void **state) { (void)state; replay("plot3d", cvr_fuzz_plot3d); }
static void test_tf(void **state) { (void)state; replay("tf", cvr_fuzz_tf); }
static void test_preset(void **state) { (void)state; replay("preset", cvr_fuzz_preset); }
static void test_scene(void **state) { (void)state; replay("scene", cvr_fuzz_scene); }
static void test_image(void **state) { (void)state; replay("image", cvr_fuzz_image); }
static void test_render(void **state) { (void)state; replay("render", cvr_fuzz_render); }
static void test_oracle(void **state) { (void)state; replay("oracle", cvr_fuzz_oracle); }
static void test_arrangement(void **state) { (void)state; replay("arrangement", cvr_fuzz_arrangement); }
static void test_vtk(void **state) { (void)state; replay("vtk", cvr_fuzz_vtk); }
static void test_vts(void **state) { (void)state; replay("vts", cvr_fuzz_vts); }
static void test_explore_request(void **state) { (void)state; replay("explore_request", cvr_fuzz_explore_request); }

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_reader),  cmocka_unit_test(test_plot3d), cmocka_unit_test(test_tf),
        cmocka_unit_test(test_scene),   cmocka_unit_test(test_image),  cmocka_unit_test(test_render),
        cmocka_unit_test(test_oracle),  cmocka_unit_test(test_arrangement), cmocka_unit_test(test_vtk),
        cmocka_unit_test(test_vts),     cmocka_unit_test(test_preset), cmocka_unit_test(test_explore_request),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
