/* test_study_locale.c — issue 33 item 5 for studies: a host that calls setlocale(LC_ALL, "")
 * under a decimal-comma locale (de_DE, built with localedef under the test's temp folder as
 * tests/test_locale_c.c does; skipped where localedef is missing) gets the same study as in the C
 * locale (rule C1 of src/core/locale_c.c in study_table.c and plot_svg.c): option values such as
 * "0.5" accepted, results.csv with '.' numbers and every column but the timing one (render_s)
 * byte-identical, the summary with numbers (not "nan"), blend_error.svg byte-identical (its ticks
 * and points), and study.txt identical. One thread (threads=1, jobs=1): no thread is started. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <locale.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cvr.h"
#include "support/testutil.h"

static int german_host(void)
{
    char dir[512], cmd[1200];
    snprintf(dir, sizeof dir, "%s/locale", tu_tmpdir());
    snprintf(cmd, sizeof cmd, "mkdir -p '%s' && localedef -i de_DE -f UTF-8 '%s/de_DE.UTF-8' >/dev/null 2>&1", dir, dir);
    if (tu_run(cmd, NULL, 0) != 0) return 0;
    setenv("LOCPATH", dir, 1);
    setenv("LC_ALL", "de_DE.UTF-8", 1);
    if (!setlocale(LC_ALL, "")) return 0;
    char probe[16];
    snprintf(probe, sizeof probe, "%.1f", 1.5);
    return strcmp(probe, "1,5") == 0;
}

/* The study in dir; its summary in *summary. */
static void run_blend(const char *dir, char **summary)
{
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_study *s = NULL;
    assert_int_equal(cvr_study_create(ctx, "blend", &s), CVR_OK);
    static const char *const kv[][2] = {{"grid", "box:3x3x3"}, {"size", "16x16"},      {"threads", "1"},
                                        {"opacity", "0.5,5"},   {"elevation", "12.5"}, {"blends", "linear,exact"}};
    for (size_t i = 0; i < sizeof kv / sizeof kv[0]; i++)
        if (cvr_study_set(s, kv[i][0], kv[i][1])) fail_msg("%s=%s: %s", kv[i][0], kv[i][1], cvr_ctx_errmsg(ctx));
    if (cvr_study_run(s, NULL, NULL) || cvr_study_write(s, dir) || cvr_study_summary(s, summary))
        fail_msg("%s", cvr_ctx_errmsg(ctx));
    cvr_study_destroy(s);
    cvr_ctx_destroy(ctx);
}

static char *file(const char *dir, const char *name)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    size_t n;
    char *t = (char *)tu_read_file(path, &n);
    assert_non_null(t);
    return t;
}

/* results.csv without its last column (render_s, the only timing column of a blend study) */
static void drop_timing(char *csv)
{
    char *w = csv;
    for (char *line = csv; *line;) {
        char *nl = strchr(line, '\n');
        size_t len = nl ? (size_t)(nl - line) : strlen(line);
        char *comma = line + len;
        while (comma > line && *comma != ',') comma--;
        memmove(w, line, (size_t)(comma - line));
        w += comma - line;
        *w++ = '\n';
        line = nl ? nl + 1 : line + len;
    }
    *w = '\0';
}

static void rm_tree(const char *dir)
{
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(tu_run(cmd, NULL, 0), 0);
}

static void test_decimal_comma_host(void **state)
{
    (void)state;
    char c_dir[600], de_dir[600];
    snprintf(c_dir, sizeof c_dir, "%s/c", tu_tmpdir());
    snprintf(de_dir, sizeof de_dir, "%s/de", tu_tmpdir());
    setlocale(LC_ALL, "C");
    char *sum_c = NULL, *sum_de = NULL;
    run_blend(c_dir, &sum_c);
    if (!german_host()) {
        free(sum_c);
        rm_tree(c_dir);
        setlocale(LC_ALL, "C");
        unsetenv("LC_ALL");
        skip();
    }
    run_blend(de_dir, &sum_de);
    char probe[16]; /* the host's own printf keeps its commas */
    snprintf(probe, sizeof probe, "%.2f", 0.25);
    setlocale(LC_ALL, "C");
    unsetenv("LC_ALL");
    assert_string_equal(probe, "0,25");
    assert_string_equal(sum_c, sum_de);
    assert_null(strstr(sum_de, "nan"));
    assert_non_null(strstr(sum_de, "0.")); /* k_max and errors as '.' numbers */
    char *a = file(c_dir, "results.csv"), *b = file(de_dir, "results.csv");
    assert_non_null(strstr(b, ",0.5,"));
    drop_timing(a);
    drop_timing(b);
    assert_string_equal(a, b);
    free(a);
    free(b);
    a = file(c_dir, "blend_error.svg");
    b = file(de_dir, "blend_error.svg");
    assert_string_equal(a, b);
    assert_non_null(strstr(b, "class=\"tick-label\""));
    free(a);
    free(b);
    a = file(c_dir, "study.txt");
    b = file(de_dir, "study.txt");
    assert_string_equal(a, b);
    assert_non_null(strstr(b, "option elevation=12.5\n"));
    free(a);
    free(b);
    free(sum_c);
    free(sum_de);
    rm_tree(c_dir);
    rm_tree(de_dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_decimal_comma_host)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
