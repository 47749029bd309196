/* test_install.c — cvr embedded the way an embedder does it: `make install` into a temporary
 * DESTDIR gives the GNU tree (bin, include, lib with soname links, pkgconfig, man1); README's
 * example builds against that installed copy only — shared through pkg-config, static through
 * pkg-config --static, and as C++ — and runs; uninstall removes everything, also after a
 * failed install; a PREFIX with spaces is refused with a message. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "cvr.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

static char dest[1024];   /* the DESTDIR of the main install */
static char pcpath[1200]; /* PKG_CONFIG_PATH for it */
static char libdir[1200];

static const char *env_or(const char *name, const char *dflt)
{
    const char *v = getenv(name);
    return (v && *v) ? v : dflt;
}

static const char *build_dir(void) { return env_or("CVR_BUILD", "build"); }

/* `make TARGET` for this build (the sanitizer builds pass their variables through MAKEFLAGS);
 * returns make's exit status, output in out. */
static int run_make(const char *args, char *out, size_t outsz)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "make -s --no-print-directory BUILD='%s' %s", build_dir(), args);
    return tu_run(cmd, out, outsz);
}

/* Number of files and links under dir (directories not counted); -1 when dir is absent. */
static int count_files(const char *dir)
{
    char cmd[2048], out[64];
    if (access(dir, F_OK) != 0) return -1;
    snprintf(cmd, sizeof cmd, "find '%s' ! -type d | wc -l", dir);
    if (tu_run(cmd, out, sizeof out) != 0) return -1;
    return atoi(out);
}

static int setup(void **state)
{
    (void)state;
    char out[16384];
    snprintf(dest, sizeof dest, "%s/dest", tu_tmpdir());
    snprintf(pcpath, sizeof pcpath, "%s/usr/lib/pkgconfig", dest);
    snprintf(libdir, sizeof libdir, "%s/usr/lib", dest);
    char args[2048];
    snprintf(args, sizeof args, "install DESTDIR='%s' PREFIX=/usr", dest);
    int rc = run_make(args, out, sizeof out);
    if (rc) fprintf(stderr, "make install failed (%d):\n%s\n", rc, out);
    return rc;
}

static void test_tree(void **state)
{
    (void)state;
    char p[2048], link[256];
    const char *files[] = {"usr/bin/cvr", "usr/include/cvr.h", "usr/include/cvr/status.h", "usr/include/cvr/version.h",
                           "usr/include/cvr/method.h", "usr/lib/libcvr.a", "usr/lib/pkgconfig/cvr.pc",
                           "usr/share/man/man1/cvr.1", "usr/share/bash-completion/completions/cvr"};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        snprintf(p, sizeof p, "%s/%s", dest, files[i]);
        if (!tu_file_exists(p)) fprintf(stderr, "not installed: %s\n", p);
        assert_true(tu_file_exists(p));
    }
    snprintf(p, sizeof p, "%s/usr/bin/cvr", dest);
    assert_int_equal(access(p, X_OK), 0);
    /* every public header, and nothing else, under include/cvr */
    char a[8192], b[8192], cmd[4096];
    assert_int_equal(tu_run("cd include/cvr && ls *.h", a, sizeof a), 0);
    snprintf(cmd, sizeof cmd, "cd '%s/usr/include/cvr' && ls", dest);
    assert_int_equal(tu_run(cmd, b, sizeof b), 0);
    assert_string_equal(a, b);
    /* the real library and its two links: libcvr.so -> libcvr.so.MAJOR -> libcvr.so.MAJOR.MINOR.PATCH */
    struct stat st;
    snprintf(p, sizeof p, "%s/usr/lib/libcvr.so.%s", dest, CVR_VERSION_STRING);
    assert_int_equal(lstat(p, &st), 0);
    assert_true(S_ISREG(st.st_mode));
    char want[64];
    snprintf(p, sizeof p, "%s/usr/lib/libcvr.so.%d", dest, CVR_VERSION_MAJOR);
    ssize_t n = readlink(p, link, sizeof link - 1);
    assert_true(n > 0);
    link[n] = '\0';
    snprintf(want, sizeof want, "libcvr.so.%s", CVR_VERSION_STRING);
    assert_string_equal(link, want);
    snprintf(p, sizeof p, "%s/usr/lib/libcvr.so", dest);
    n = readlink(p, link, sizeof link - 1);
    assert_true(n > 0);
    link[n] = '\0';
    snprintf(want, sizeof want, "libcvr.so.%d", CVR_VERSION_MAJOR);
    assert_string_equal(link, want);
    /* the installed library carries the soname, the installed CLI the version */
    snprintf(cmd, sizeof cmd, "readelf -d '%s/usr/lib/libcvr.so.%s'", dest, CVR_VERSION_STRING);
    assert_int_equal(tu_run(cmd, a, sizeof a), 0);
    snprintf(want, sizeof want, "[libcvr.so.%d]", CVR_VERSION_MAJOR);
    assert_non_null(strstr(a, want));
    snprintf(cmd, sizeof cmd, "'%s/usr/bin/cvr' --version", dest);
    assert_int_equal(tu_run(cmd, a, sizeof a), 0);
    snprintf(want, sizeof want, "cvr %s\n", CVR_VERSION_STRING);
    assert_string_equal(a, want);
}

static void test_pkg_config(void **state)
{
    (void)state;
    char cmd[4096], out[8192], want[2048];
    snprintf(cmd, sizeof cmd, "PKG_CONFIG_PATH='%s' pkg-config --modversion cvr", pcpath);
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    snprintf(want, sizeof want, "%s\n", CVR_VERSION_STRING);
    assert_string_equal(out, want);
    /* relocatable (Makefile D6): the flags point into DESTDIR with no sysroot or prefix override */
    snprintf(cmd, sizeof cmd, "PKG_CONFIG_PATH='%s' pkg-config --cflags --libs cvr", pcpath);
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    snprintf(want, sizeof want, "-I%s/usr/lib/pkgconfig/../../include", dest);
    assert_non_null(strstr(out, want));
    assert_non_null(strstr(out, "-lcvr"));
    /* a static link gets libpng, OpenEXR (Requires.private), -lm and -pthread (Libs.private) */
    snprintf(cmd, sizeof cmd, "PKG_CONFIG_PATH='%s' pkg-config --static --libs cvr", pcpath);
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    assert_non_null(strstr(out, "-lpng"));
    assert_non_null(strstr(out, "-lOpenEXRCore"));
    assert_non_null(strstr(out, "-lm"));
    assert_non_null(strstr(out, "-pthread"));
}

/* Build data/examples/oracle.c (README's example) against the installed copy with `how`, run it
 * in a fresh folder and check the image it writes. kind: "shared", "static" or "c++". */
static void build_and_run(const char *kind)
{
    const char *cc = env_or("CC", "cc"), *cxx = env_or("CXX", "c++"), *extra = env_or("CVR_EXTRA_LD", "");
    char dir[1200], cmd[8192], out[16384], pc[1400];
    snprintf(dir, sizeof dir, "%s/run-%s", tu_tmpdir(), kind[0] == 'c' ? "cxx" : kind);
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && mkdir -p '%s'", dir, dir);
    assert_int_equal(tu_run(cmd, NULL, 0), 0);
    snprintf(pc, sizeof pc, "PKG_CONFIG_PATH='%s' pkg-config", pcpath);
    if (!strcmp(kind, "shared"))
        snprintf(cmd, sizeof cmd, "%s -std=c11 -Wall -Wextra -Wpedantic -Werror -o '%s/ex' data/examples/oracle.c $(%s --cflags --libs cvr) %s",
                 cc, dir, pc, extra);
    else if (!strcmp(kind, "static"))
        /* -l:libcvr.a: the archive even though libcvr.so sits beside it */
        snprintf(cmd, sizeof cmd, "%s -std=c11 -Wall -Wextra -Wpedantic -Werror -o '%s/ex' data/examples/oracle.c $(%s --cflags cvr) "
                 "$(%s --static --libs cvr | sed 's/-lcvr\\b/-l:libcvr.a/') %s",
                 cc, dir, pc, pc, extra);
    else
        snprintf(cmd, sizeof cmd, "%s -std=c++11 -Wall -Wextra -Wpedantic -Werror -o '%s/ex' -x c++ data/examples/oracle.c -x none "
                 "$(%s --cflags --libs cvr) %s",
                 cxx, dir, pc, extra);
    int rc = tu_run(cmd, out, sizeof out);
    if (rc) fprintf(stderr, "%s\n%s\n", cmd, out);
    assert_int_equal(rc, 0);
    /* the shared builds need the installed libcvr.so.MAJOR, the static one no libcvr at all */
    snprintf(cmd, sizeof cmd, "readelf -d '%s/ex'", dir);
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    char want[64];
    snprintf(want, sizeof want, "[libcvr.so.%d]", CVR_VERSION_MAJOR);
    if (!strcmp(kind, "static")) assert_null(strstr(out, "libcvr"));
    else assert_non_null(strstr(out, want));
    if (strcmp(kind, "static") != 0) {
        snprintf(cmd, sizeof cmd, "LD_LIBRARY_PATH='%s' ldd '%s/ex'", libdir, dir);
        assert_int_equal(tu_run(cmd, out, sizeof out), 0);
        char where[1400];
        snprintf(where, sizeof where, "libcvr.so.%d => %s/libcvr.so.%d", CVR_VERSION_MAJOR, libdir, CVR_VERSION_MAJOR);
        if (!strstr(out, where)) fprintf(stderr, "ldd:\n%s\n", out);
        assert_non_null(strstr(out, where));
    }
    snprintf(cmd, sizeof cmd, "cd '%s' && LD_LIBRARY_PATH='%s' ./ex", dir, libdir);
    rc = tu_run(cmd, out, sizeof out);
    if (rc) fprintf(stderr, "%s\n", out);
    assert_int_equal(rc, 0);
    char path[1400];
    snprintf(path, sizeof path, "%s/truth.exr", dir);
    cvr_image img = {0, 0, CVR_PIXEL_U8, NULL, NULL};
    assert_int_equal(cvr_image_read(NULL, path, &img), CVR_OK);
    assert_int_equal(img.width, 512);
    assert_int_equal(img.height, 512);
    assert_true(img.f32[4 * (256 * 512 + 256) + 3] > 0.01f);
    cvr_image_free(&img);
}

static void test_shared_example(void **state) { (void)state; build_and_run("shared"); }
static void test_static_example(void **state) { (void)state; build_and_run("static"); }
static void test_cxx_example(void **state) { (void)state; build_and_run("c++"); }

/* uninstall removes every file install wrote (here into a DESTDIR with a space in its name) */
static void test_uninstall(void **state)
{
    (void)state;
    char d[1200], args[2600], out[16384];
    snprintf(d, sizeof d, "%s/stage two", tu_tmpdir());
    snprintf(args, sizeof args, "install DESTDIR='%s' PREFIX=/opt/cvr", d);
    assert_int_equal(run_make(args, out, sizeof out), 0);
    assert_true(count_files(d) >= 25);
    snprintf(args, sizeof args, "uninstall DESTDIR='%s' PREFIX=/opt/cvr", d);
    assert_int_equal(run_make(args, out, sizeof out), 0);
    assert_int_equal(count_files(d), 0);
}

/* An install that cannot write fails with make's error; uninstall cleans whatever it wrote. */
static void test_install_failures(void **state)
{
    (void)state;
    char d[1200], args[2600], out[16384], p[1400];
    /* a prefix that cannot be created at all: its parent is a plain file */
    snprintf(d, sizeof d, "%s/plainfile", tu_tmpdir());
    assert_int_equal(tu_write_file(d, "x", 1), 0);
    snprintf(args, sizeof args, "install DESTDIR='%s/sub' PREFIX=/usr", d);
    assert_int_not_equal(run_make(args, out, sizeof out), 0);
    assert_non_null(strstr(out, "Not a directory"));
    snprintf(args, sizeof args, "uninstall DESTDIR='%s/sub' PREFIX=/usr", d);
    assert_int_equal(run_make(args, out, sizeof out), 0);
    /* a failure half way: the .pc's place is taken by a directory, after bin, include and lib
     * were written; once the obstacle is gone uninstall leaves nothing behind */
    snprintf(d, sizeof d, "%s/half", tu_tmpdir());
    snprintf(p, sizeof p, "mkdir -p '%s/usr/lib/pkgconfig/cvr.pc'", d);
    assert_int_equal(tu_run(p, NULL, 0), 0);
    snprintf(args, sizeof args, "install DESTDIR='%s' PREFIX=/usr", d);
    assert_int_not_equal(run_make(args, out, sizeof out), 0);
    snprintf(p, sizeof p, "%s/usr/lib/libcvr.a", d);
    assert_true(tu_file_exists(p)); /* it did get half way */
    snprintf(p, sizeof p, "rmdir '%s/usr/lib/pkgconfig/cvr.pc'", d);
    assert_int_equal(tu_run(p, NULL, 0), 0);
    snprintf(args, sizeof args, "uninstall DESTDIR='%s' PREFIX=/usr", d);
    assert_int_equal(run_make(args, out, sizeof out), 0);
    assert_int_equal(count_files(d), 0);
}

/* cvr.pc cannot hold a prefix with spaces: refused with a message, nothing written */
static void test_prefix_with_spaces(void **state)
{
    (void)state;
    char d[1200], args[2600], out[16384];
    snprintf(d, sizeof d, "%s/spaces", tu_tmpdir());
    snprintf(args, sizeof args, "install DESTDIR='%s' PREFIX='/opt/my cvr'", d);
    assert_int_not_equal(run_make(args, out, sizeof out), 0);
    assert_non_null(strstr(out, "must not contain spaces"));
    assert_true(count_files(d) <= 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tree),
        cmocka_unit_test(test_pkg_config),
        cmocka_unit_test(test_shared_example),
        cmocka_unit_test(test_static_example),
        cmocka_unit_test(test_cxx_example),
        cmocka_unit_test(test_uninstall),
        cmocka_unit_test(test_install_failures),
        cmocka_unit_test(test_prefix_with_spaces),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
