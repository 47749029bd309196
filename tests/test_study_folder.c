/* test_study_folder.c — issue 33 item 3: a study's output folder (rules F1-F3 of
 * src/study/study.c) and the merge's output (T7). A study writes only into a new or empty folder
 * or one it made before (.cvr-study): a user's folder is refused and left byte-identical; a
 * folder whose marker another study holds locked is refused; a marker that is not one, or an
 * output that is a file, is refused; a second study into a study folder removes the first one's
 * plots that it does not write and keeps the user's own files; `merge -o` naming a shard (also
 * through "./", a symbolic link or a folder inside it) is refused. Then a stress: many CLI
 * processes (fork/exec) into one folder at once, each either refused for the lock or complete,
 * and the folder afterwards one complete study (its study.txt, the rows it promises, its files
 * and nothing else). The CLI runs with --threads 1 (and --jobs 1): no thread is started. */
#define _DEFAULT_SOURCE /* flock */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <dirent.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include "cvr.h"
#include "support/testutil.h"

static char out[65536];

#define TINY "--grid box:2x2x2 --size 8x8 --threads 1 --jobs 1"

static int run(const char *fmt, ...)
{
    char args[4096], cmd[8192];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(args, sizeof args, fmt, ap);
    va_end(ap);
    snprintf(cmd, sizeof cmd, "'%s' study %s", tu_cli(), args);
    return tu_run(cmd, out, sizeof out);
}

static const char *p(const char *name)
{
    static char buf[8][1024];
    static int k;
    k = (k + 1) & 7;
    snprintf(buf[k], sizeof buf[k], "%s/%s", tu_tmpdir(), name);
    return buf[k];
}

static char *slurp(const char *path)
{
    size_t len;
    return (char *)tu_read_file(path, &len);
}

/* The names in dir (without . and ..), sorted, joined by ' ' */
static void listing(const char *dir, char *buf, size_t cap)
{
    char names[64][256];
    int n = 0;
    DIR *d = opendir(dir);
    assert_non_null(d);
    struct dirent *e;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..") && n < 64) snprintf(names[n++], 256, "%s", e->d_name);
    closedir(d);
    for (int i = 1; i < n; i++)
        for (int j = i; j > 0 && strcmp(names[j - 1], names[j]) > 0; j--) {
            char t[256];
            memcpy(t, names[j], 256);
            memcpy(names[j], names[j - 1], 256);
            memcpy(names[j - 1], t, 256);
        }
    buf[0] = '\0';
    for (int i = 0; i < n; i++) {
        size_t l = strlen(buf);
        snprintf(buf + l, cap - l, "%s%s", i ? " " : "", names[i]);
    }
}

static void rm_tree(const char *dir)
{
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(tu_run(cmd, NULL, 0), 0);
}

static void test_user_folder_refused(void **state)
{
    (void)state;
    const char *d = p("user");
    assert_int_equal(mkdir(d, 0777), 0);
    char f[1200];
    snprintf(f, sizeof f, "%s/results.csv", d);
    assert_int_equal(tu_write_file(f, "my own numbers\n", 15), 0);
    assert_int_equal(run("blend " TINY " -o '%s'", d), 2);
    assert_non_null(strstr(out, "no study wrote it"));
    char *t = slurp(f);
    assert_string_equal(t, "my own numbers\n"); /* byte-identical, and nothing added */
    free(t);
    char ls[4096];
    listing(d, ls, sizeof ls);
    assert_string_equal(ls, "results.csv");
    /* a marker that is not one */
    snprintf(f, sizeof f, "%s/.cvr-study", d);
    assert_int_equal(tu_write_file(f, "hello\n", 6), 0);
    assert_int_equal(run("blend " TINY " -o '%s'", d), 2);
    assert_non_null(strstr(out, "not a study folder's marker"));
    /* an output that is a file */
    snprintf(f, sizeof f, "%s/results.csv", d);
    assert_int_equal(run("blend " TINY " -o '%s'", f), 2);
    assert_non_null(strstr(out, "not a directory"));
    rm_tree(d);
}

static void test_locked_folder_refused(void **state)
{
    (void)state;
    const char *d = p("locked");
    assert_int_equal(run("blend " TINY " -o '%s'", d), 0);
    char f[1200];
    snprintf(f, sizeof f, "%s/study.txt", d);
    char *before = slurp(f);
    assert_non_null(before);
    snprintf(f, sizeof f, "%s/.cvr-study", d);
    int fd = open(f, O_RDWR);
    assert_true(fd >= 0);
    assert_int_equal(flock(fd, LOCK_EX | LOCK_NB), 0); /* as a study writing there holds it */
    assert_int_equal(run("methods " TINY " --views 1 -o '%s'", d), 2);
    assert_non_null(strstr(out, "another study is writing into this folder"));
    snprintf(f, sizeof f, "%s/study.txt", d);
    char *after = slurp(f);
    assert_non_null(after);
    assert_string_equal(before, after); /* the folder is as the first study left it */
    char ls[4096];
    listing(d, ls, sizeof ls);
    assert_string_equal(ls, ".cvr-study blend_error.svg results.csv study.txt");
    close(fd); /* released: the folder is the study's again */
    assert_int_equal(run("methods " TINY " --views 1 -o '%s'", d), 0);
    free(before);
    free(after);
    rm_tree(d);
}

static void test_stale_outputs_removed(void **state)
{
    (void)state;
    const char *d = p("stale");
    assert_int_equal(run("methods " TINY " --views 1 -o '%s'", d), 0);
    char ls[4096], f[1200];
    listing(d, ls, sizeof ls);
    assert_string_equal(ls, ".cvr-study error_vs_view_f32.svg error_vs_view_u8.svg frontier.svg results.csv study.txt");
    snprintf(f, sizeof f, "%s/notes.txt", d); /* the user's own file in a study folder */
    assert_int_equal(tu_write_file(f, "keep\n", 5), 0);
    assert_int_equal(run("blend " TINY " -o '%s'", d), 0);
    listing(d, ls, sizeof ls);
    assert_string_equal(ls, ".cvr-study blend_error.svg notes.txt results.csv study.txt");
    snprintf(f, sizeof f, "%s/.cvr-study", d);
    char *m = slurp(f);
    assert_string_equal(m, "cvr-study-folder 1\nfile results.csv\nfile blend_error.svg\nfile study.txt\n");
    free(m);
    snprintf(f, sizeof f, "%s/study.txt", d);
    m = slurp(f);
    assert_non_null(strstr(m, "kind blend\n"));
    free(m);
    rm_tree(d);
}

static void test_merge_output_not_a_shard(void **state)
{
    (void)state;
    const char *s1 = p("sh1"), *s2 = p("sh2");
    assert_int_equal(run("blend " TINY " --shard 1/2 -o '%s'", s1), 0);
    assert_int_equal(run("blend " TINY " --shard 2/2 -o '%s'", s2), 0);
    char f[1200];
    snprintf(f, sizeof f, "%s/results.csv", s1);
    char *before = slurp(f);
    assert_non_null(before);
    char link[1200];
    snprintf(link, sizeof link, "%s/link1", tu_tmpdir());
    assert_int_equal(symlink(s1, link), 0);
    struct {
        const char *o, *says;
    } bad[] = {{s1, "is the shard"}, {p("./sh2/"), "is the shard"}, {link, "is the shard"},
               {p("sh1/inner/new"), "is inside the shard"}, {p("sh2/x"), "is inside the shard"}};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(run("merge '%s' '%s' -o '%s'", s1, s2, bad[i].o), 2);
        if (!strstr(out, bad[i].says)) fail_msg("merge -o %s: %s", bad[i].o, out);
    }
    char *after = slurp(f);
    assert_string_equal(before, after);
    char ls[4096];
    listing(s1, ls, sizeof ls);
    assert_string_equal(ls, ".cvr-study blend_error.svg results.csv study.txt");
    assert_int_equal(run("merge '%s' '%s' -o '%s'", s1, s2, p("merged")), 0);
    free(before);
    free(after);
    unlink(link);
    rm_tree(s1);
    rm_tree(s2);
    rm_tree(p("merged"));
}

/* Many studies into one folder at once: blend and methods alternating (so a later study has
 * stale plots of an earlier kind to remove), their case counts differing. The 200 in
 * plain builds; 50 under the sanitizers (100 took 7.9 s under ASan: the lock, not the memory
 * checks, is what this exercises). */
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define NPROC 50
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define NPROC 50
#endif
#endif
#ifndef NPROC
#define NPROC 200
#endif
static void test_concurrent_studies(void **state)
{
    (void)state;
    const char *d = p("busy");
    pid_t pid[NPROC];
    char logs[NPROC][1100];
    for (int i = 0; i < NPROC; i++) {
        snprintf(logs[i], sizeof logs[i], "%s/log%d.txt", tu_tmpdir(), i);
        char views[16], opac[64];
        snprintf(views, sizeof views, "%d", 1 + i % 3);
        snprintf(opac, sizeof opac, "%s", i % 4 == 0 ? "1" : i % 4 == 2 ? "0.1,1" : "0.1,1,10");
        const char *blend_args[] = {tu_cli(), "study", "blend", "--grid", "box:2x2x2", "--size", "8x8",
                                    "--threads", "1", "--jobs", "1", "--opacity", opac, "-o", d, NULL};
        const char *methods_args[] = {tu_cli(), "study", "methods", "--grid", "box:2x2x2", "--size", "8x8",
                                      "--threads", "1", "--jobs", "1", "--views", views, "-o", d, NULL};
        pid[i] = fork();
        assert_true(pid[i] >= 0);
        if (pid[i] == 0) {
            int fd = open(logs[i], O_WRONLY | O_CREAT | O_TRUNC, 0666);
            if (fd < 0) _exit(127);
            dup2(fd, 1);
            dup2(fd, 2);
            close(fd);
            execv(tu_cli(), (char *const *)(i % 2 ? methods_args : blend_args));
            _exit(127);
        }
    }
    int done = 0, refused = 0;
    for (int i = 0; i < NPROC; i++) {
        int st;
        assert_int_equal(waitpid(pid[i], &st, 0), pid[i]);
        assert_true(WIFEXITED(st));
        char *log = slurp(logs[i]);
        assert_non_null(log);
        if (WEXITSTATUS(st) == 0 && strstr(log, "wrote: ")) done++;
        else if (WEXITSTATUS(st) == 2 && strstr(log, "another study is writing into this folder")) refused++;
        else fail_msg("study %d: exit %d: %s", i, WEXITSTATUS(st), log);
        free(log);
        unlink(logs[i]);
    }
    assert_true(done >= 1);
    assert_int_equal(done + refused, NPROC);
    /* the folder: one complete study, nothing of another, no temporary */
    char f[1200], ls[4096];
    snprintf(f, sizeof f, "%s/study.txt", d);
    char *st = slurp(f);
    assert_non_null(st);
    int blend = strstr(st, "kind blend\n") != NULL;
    const char *cases = strstr(st, "\ncases ");
    assert_non_null(cases);
    long ncases = strtol(cases + 7, NULL, 10);
    listing(d, ls, sizeof ls);
    assert_string_equal(ls, blend ? ".cvr-study blend_error.svg results.csv study.txt"
                                  : ".cvr-study error_vs_view_f32.svg error_vs_view_u8.svg frontier.svg results.csv "
                                    "study.txt");
    snprintf(f, sizeof f, "%s/results.csv", d);
    char *csv = slurp(f);
    assert_non_null(csv);
    long lines = 0;
    for (const char *c = csv; *c; c++) lines += *c == '\n';
    assert_int_equal(lines, ncases + 1); /* the header and every case of that study, once */
    assert_true(strncmp(csv, blend ? "case,grid," : "case,view,", 10) == 0);
    printf("%d studies into one folder: %d complete, %d refused for the lock; left: %s, %ld cases\n", NPROC, done,
           refused, blend ? "blend" : "methods", ncases);
    free(csv);
    free(st);
    rm_tree(d);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_user_folder_refused),    cmocka_unit_test(test_locked_folder_refused),
        cmocka_unit_test(test_stale_outputs_removed),  cmocka_unit_test(test_merge_output_not_a_shard),
        cmocka_unit_test(test_concurrent_studies),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
