/* test_cli_study.c — `cvr study`: one command writes results.csv, study.txt and the plots and
 * prints the summary; shards run as separate commands merge with `cvr study merge` into the
 * unsharded table; bad kinds, options and merges exit 2 with a message; help lists every key. */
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

static char out[65536];

static int run(const char *args)
{
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "'%s' study %s", tu_cli(), args);
    return tu_run(cmd, out, sizeof out);
}

static const char *p(const char *name)
{
    static char buf[4][1024];
    static int k;
    k = (k + 1) & 3;
    snprintf(buf[k], sizeof buf[k], "%s/%s", tu_tmpdir(), name);
    return buf[k];
}

static char *slurp(const char *path)
{
    size_t len;
    char *t = (char *)tu_read_file(path, &len);
    if (t) t[len] = '\0';
    return t;
}

static void test_one_command(void **state)
{
    (void)state;
    char args[2048];
    snprintf(args, sizeof args, "blend --grid box:3x3x3 --opacity 0.5,5 --blends linear,multipass --size 16x16 -o '%s'",
             p("b1"));
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out, "study blend: 8 rows (8 ok"));
    assert_non_null(strstr(out, "multipass"));
    assert_non_null(strstr(out, "wrote: "));
    char f[1200];
    const char *files[] = {"results.csv", "study.txt", "blend_error.svg"};
    for (int i = 0; i < 3; i++) {
        snprintf(f, sizeof f, "%s/%s", p("b1"), files[i]);
        assert_true(tu_file_exists(f));
    }
    snprintf(f, sizeof f, "%s/study.txt", p("b1"));
    char *t = slurp(f);
    assert_non_null(t);
    assert_non_null(strstr(t, "kind blend\ncases 8\nshard 1/1\n"));
    assert_non_null(strstr(t, "option opacity=0.5,5\n"));
    assert_non_null(strstr(t, "command cvr study blend --grid box:3x3x3"));
    free(t);
    /* --key=value works as --key value */
    snprintf(args, sizeof args, "blend --grid=box:3x3x3 --opacity=1 --blends=exact --size=8x8 --output='%s'", p("b2"));
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out, "2 rows"));
}

static void test_shards_merge(void **state)
{
    (void)state;
    char args[4096];
    const char *common = "methods --grid box:3x3x3 --azimuth 0:60:30 --size 16x16 --methods splat,tetra --blends linear";
    snprintf(args, sizeof args, "%s -o '%s'", common, p("whole"));
    assert_int_equal(run(args), 0);
    for (int k = 1; k <= 2; k++) {
        char d[32];
        snprintf(d, sizeof d, "part%d", k);
        snprintf(args, sizeof args, "%s --shard %d/2 -o '%s'", common, k, p(d));
        assert_int_equal(run(args), 0);
    }
    snprintf(args, sizeof args, "merge '%s' '%s' -o '%s'", p("part2"), p("part1"), p("joined"));
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out, "2 shards merged"));
    /* the same rows and columns; only the timing columns (_s) may differ: compare the counts */
    char f[1200];
    snprintf(f, sizeof f, "%s/results.csv", p("whole"));
    char *a = slurp(f);
    snprintf(f, sizeof f, "%s/results.csv", p("joined"));
    char *b = slurp(f);
    assert_non_null(a);
    assert_non_null(b);
    size_t la = 0, lb = 0;
    for (char *q = a; *q; q++) la += *q == '\n';
    for (char *q = b; *q; q++) lb += *q == '\n';
    assert_int_equal(la, 13); /* header + 3 views x 2 methods x 2 framebuffers */
    assert_int_equal(la, lb);
    assert_memory_equal(a, b, strchr(a, '\n') - a); /* header */
    free(a);
    free(b);
    /* one shard missing */
    snprintf(args, sizeof args, "merge '%s' -o '%s'", p("part1"), p("joined2"));
    assert_int_equal(run(args), 2);
    assert_non_null(strstr(out, "2 shards, 1 given"));
    assert_int_equal(run("merge"), 2);
}

static void test_errors(void **state)
{
    (void)state;
    assert_int_equal(run(""), 2);
    assert_non_null(strstr(out, "expected a kind"));
    assert_int_equal(run("bogus -o x"), 2);
    assert_non_null(strstr(out, "unknown kind 'bogus'"));
    assert_int_equal(run("methods --views many -o x"), 2);
    assert_non_null(strstr(out, "--views"));
    assert_int_equal(run("methods --colour red -o x"), 2);
    assert_non_null(strstr(out, "unknown option '--colour'"));
    /* issue 27: an option of another kind, or one the case set cannot use, is refused */
    assert_int_equal(run("precision --views 8 -o x"), 2);
    assert_non_null(strstr(out, "unknown option '--views'"));
    assert_int_equal(run("blend --methods incoherent -o x"), 2);
    assert_non_null(strstr(out, "unknown option '--methods'"));
    assert_int_equal(run("methods --grid box:3x3x3 --views 2 --azimuth 0:10:5 -o x"), 2);
    assert_non_null(strstr(out, "--azimuth and --elevation apply with --views 0 only"));
    assert_int_equal(run("methods --grid box:3x3x3"), 2);
    assert_non_null(strstr(out, "-o DIR is required"));
    assert_int_equal(run("methods stray -o x"), 2);
    assert_int_equal(run("methods --views"), 2);
    assert_non_null(strstr(out, "missing argument for --views"));
    /* a case over the context's limits is a row with the reason, and the others still run */
    char args[2048], f[1200];
    snprintf(args, sizeof args, "precision --max-pixels 100 --size 64x64 --refine 1 --opacity 1 --extinction none -o '%s'", p("lim"));
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out, "(0 ok, 4 with a reason"));
    snprintf(f, sizeof f, "%s/results.csv", p("lim"));
    char *csv = slurp(f);
    assert_non_null(csv);
    assert_non_null(strstr(csv, "max_pixels"));
    free(csv);
    assert_int_equal(run("precision --max-pixels lots -o x"), 2);
}

static void test_help(void **state)
{
    (void)state;
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "'%s' help study", tu_cli());
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    static const char *const kinds[] = {"methods", "precision", "blend"};
    for (int k = 0; k < 3; k++) {
        const char *key;
        for (size_t i = 0; (key = cvr_study_key(kinds[k], i)); i++) {
            char opt[96];
            snprintf(opt, sizeof opt, "  --%s ", key);
            if (!strstr(out, opt)) fail_msg("help study lacks %s", opt);
        }
    }
    assert_non_null(strstr(out, "cvr study merge DIR... -o DIR"));
    assert_int_equal(run("methods --help"), 0);
    assert_non_null(strstr(out, "usage: cvr study"));
}

int main(void)
{
    if (!tu_file_exists(tu_cli())) {
        fprintf(stderr, "test_cli_study: %s not built\n", tu_cli());
        return 1;
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_one_command),
        cmocka_unit_test(test_shards_merge),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_help),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
