/* test_safe_write.c — issue 33, "never lose a user's file": every library writer goes through
 * the safe writer (src/core/file_write.c: a temporary beside the file, fsync, rename), so a
 * write that fails (RLIMIT_FSIZE in a forked child) leaves an existing file byte-identical, no
 * temporary behind, and a message with the errno text and the path; a convert killed by SIGINT
 * mid-write leaves the old file and no temporary (tools/cvr/cli_files.c F2); and the CLI refuses
 * an output that is the same file as an input or another output, hard links and "./" spellings
 * included (F1), before anything is written. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <dirent.h>
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include "cvr.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: runs the CLI (testutil.h) */

static char out[65536];

static int run(const char *fmt, ...)
{
    char args[6000], cmd[8192];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(args, sizeof args, fmt, ap);
    va_end(ap);
    snprintf(cmd, sizeof cmd, "%s %s", tu_cli(), args);
    return tu_run(cmd, out, sizeof out);
}

static void has(const char *s)
{
    if (!strstr(out, s)) fail_msg("expected '%s' in output:\n%s", s, out);
}

/* a fresh folder under tu_tmpdir() per test */
static const char *folder(const char *name)
{
    static char buf[700];
    snprintf(buf, sizeof buf, "%s/%s", tu_tmpdir(), name);
    mkdir(buf, 0755);
    return buf;
}

static const char *in(int slot, const char *dir, const char *name)
{
    static char buf[6][800];
    snprintf(buf[slot], sizeof buf[slot], "%s/%s", dir, name);
    return buf[slot];
}

static unsigned char *slurp(const char *path, size_t *len)
{
    unsigned char *p = tu_read_file(path, len);
    assert_non_null(p);
    return p;
}

static void assert_same_bytes(const char *path, const unsigned char *want, size_t len)
{
    size_t n = 0;
    unsigned char *got = slurp(path, &n);
    assert_int_equal(n, len);
    assert_memory_equal(got, want, len);
    free(got);
}

/* how many entries of dir hold ".tmp" (the safe writer's temporaries) */
static int temporaries(const char *dir)
{
    DIR *d = opendir(dir);
    assert_non_null(d);
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (strstr(e->d_name, ".tmp")) n++;
    closedir(d);
    return n;
}

static void rm_dir(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d) return;
    struct dirent *e;
    char p[1200];
    while ((e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        unlink(p);
    }
    closedir(d);
    rmdir(dir);
}

/* ---- a write that fails leaves the old file ---- */

enum { W_PNG, W_EXR, W_VTS, W_PLOT3D, W_TF };

static cvr_status write_kind(cvr_ctx *ctx, int kind, const char *path, const char *path2)
{
    cvr_status s = CVR_OK;
    if (kind == W_PNG || kind == W_EXR) {
        cvr_image img = {0, 0, CVR_PIXEL_U8, NULL, NULL};
        s = cvr_image_alloc(ctx, &img, 61, 37, kind == W_PNG ? CVR_PIXEL_U8 : CVR_PIXEL_F32);
        if (s) return s;
        uint32_t r = 12345u; /* noise, so that the encoded file is larger than the 2 KiB limit */
        for (size_t i = 0; i < 61u * 37u * 4u; i++) {
            r = r * 1664525u + 1013904223u;
            if (kind == W_PNG) img.u8[i] = (uint8_t)(r >> 24);
            else img.f32[i] = (float)(r >> 8) / 16777216.0f;
        }
        s = kind == W_PNG ? cvr_image_write_png(ctx, path, &img, 4) : cvr_image_write_exr(ctx, path, &img, 0);
        cvr_image_free(&img);
        return s;
    }
    if (kind == W_TF) {
        cvr_tf *tf = NULL;
        s = cvr_tf_create_default(ctx, &tf);
        if (!s) s = cvr_tf_write_paraview(ctx, tf, "t", path);
        cvr_tf_destroy(tf);
        return s;
    }
    cvr_grid *g = NULL;
    s = cvr_grid_synthetic(ctx, "warped:23x19x17", &g);
    if (s) return s;
    if (kind == W_VTS) {
        cvr_vts_write_opts o = CVR_VTS_WRITE_OPTS_INIT;
        s = cvr_vts_write(ctx, path, g, &o);
    } else {
        cvr_plot3d_layout l;
        memset(&l, 0, sizeof l);
        l.real_size = 8;
        l.record_markers = 1;
        const cvr_grid *gs[1] = {g};
        s = cvr_plot3d_write(ctx, path, path2, gs, 1, &l);
    }
    cvr_grid_destroy(g);
    return s;
}

/* In a child with a 2 KiB file size limit (SIGXFSZ ignored, so the write sees EFBIG): the write
 * of `kind` over an existing file fails with CVR_ERR_IO and a message naming the file and
 * strerror(EFBIG). The parent then finds the old file byte for byte and no temporary. */
static void failing_write(int kind, const char *name)
{
    const char *dir = folder(name);
    const char *path = in(0, dir, name);
    static const char old[] = "the user's only copy: must survive a failed write\n";
    assert_int_equal(tu_write_file(path, old, sizeof old - 1), 0);
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        signal(SIGXFSZ, SIG_IGN);
        struct rlimit rl = {2048, 2048};
        if (setrlimit(RLIMIT_FSIZE, &rl) != 0) _exit(3);
        cvr_ctx *ctx = NULL;
        if (cvr_ctx_create(&ctx)) _exit(3);
        cvr_status s = write_kind(ctx, kind, path, NULL);
        const char *msg = cvr_ctx_errmsg(ctx);
        int ok = s == CVR_ERR_IO && strstr(msg, strerror(EFBIG)) && strstr(msg, path);
        if (!ok) fprintf(stderr, "kind %d: status %s, message '%s'\n", kind, cvr_status_str(s), msg);
        cvr_ctx_destroy(ctx);
        _exit(ok ? 0 : 1);
    }
    int st = 0;
    assert_int_equal(waitpid(pid, &st, 0), pid);
    assert_true(WIFEXITED(st));
    assert_int_equal(WEXITSTATUS(st), 0);
    assert_same_bytes(path, (const unsigned char *)old, sizeof old - 1);
    assert_int_equal(temporaries(dir), 0);
    /* without the limit the same write replaces the file, keeping its mode */
    assert_int_equal(chmod(path, 0640), 0);
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(write_kind(ctx, kind, path, NULL), CVR_OK);
    cvr_ctx_destroy(ctx);
    struct stat sb;
    assert_int_equal(stat(path, &sb), 0);
    assert_int_equal(sb.st_mode & 0777, 0640);
    assert_true(sb.st_size > (off_t)sizeof old);
    assert_int_equal(temporaries(dir), 0);
    rm_dir(dir);
}

static void test_failed_png(void **state) { (void)state; failing_write(W_PNG, "a.png"); }
static void test_failed_exr(void **state) { (void)state; failing_write(W_EXR, "a.exr"); }
static void test_failed_vts(void **state) { (void)state; failing_write(W_VTS, "a.vts"); }
static void test_failed_plot3d(void **state) { (void)state; failing_write(W_PLOT3D, "a.xyz"); }
static void test_failed_tf(void **state) { (void)state; failing_write(W_TF, "a.json"); }

/* a folder that does not exist: the message is "cannot open for writing" with the errno text */
static void test_open_error(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    const char *path = in(0, tu_tmpdir(), "no-such-folder/a.png");
    assert_int_equal(write_kind(ctx, W_PNG, path, NULL), CVR_ERR_IO);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "no-such-folder/a.png: cannot open for writing"));
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), strerror(ENOENT)));
    /* a device is written directly (nothing to rename over) */
    assert_int_equal(write_kind(ctx, W_TF, "/dev/null", NULL), CVR_OK);
    cvr_ctx_abandon_writes(ctx); /* no write in flight: nothing to do */
    cvr_ctx_abandon_writes(NULL);
    cvr_ctx_destroy(ctx);
}

/* a symbolic link is written through: the file it names changes, the link stays a link */
static void test_symlink(void **state)
{
    (void)state;
    const char *dir = folder("link");
    const char *target = in(0, dir, "real.json"), *link = in(1, dir, "link.json");
    assert_int_equal(tu_write_file(target, "x", 1), 0);
    assert_int_equal(symlink("real.json", link), 0);
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(write_kind(ctx, W_TF, link, NULL), CVR_OK);
    cvr_ctx_destroy(ctx);
    struct stat sb;
    assert_int_equal(lstat(link, &sb), 0);
    assert_true(S_ISLNK(sb.st_mode));
    assert_int_equal(stat(target, &sb), 0);
    assert_true(sb.st_size > 1);
    assert_int_equal(temporaries(dir), 0);
    rm_dir(dir);
}

/* ---- SIGINT during cvr convert: the old file, no temporary ---- */

static void test_sigint_convert(void **state)
{
    (void)state;
    const char *dir = folder("sigint");
    const char *path = in(0, dir, "big.xyz"), *qpath = in(1, dir, "big.q");
    static const char old[] = "old grid\n";
    assert_int_equal(tu_write_file(path, old, sizeof old - 1), 0);
    int caught = 0;
    for (int attempt = 0; attempt < 5 && !caught; attempt++) {
        fflush(NULL);
        pid_t pid = fork();
        assert_true(pid >= 0);
        if (pid == 0) {
            signal(SIGINT, SIG_DFL);
            execl(tu_cli(), "cvr", "convert", "--grid", "warped:160x160x160", "-o", path, (char *)NULL);
            _exit(127);
        }
        /* wait for the temporary to appear, then interrupt */
        int seen = 0;
        for (int k = 0; k < 20000 && !seen; k++) {
            seen = temporaries(dir) > 0;
            if (!seen) {
                struct timespec ts = {0, 500000};
                nanosleep(&ts, NULL);
            }
            int st;
            if (!seen && waitpid(pid, &st, WNOHANG) == pid) {
                pid = -1;
                break;
            }
        }
        if (pid < 0) continue; /* finished (or refused --threads) before it was caught */
        kill(pid, SIGINT);
        int st = 0;
        assert_int_equal(waitpid(pid, &st, 0), pid);
        if (WIFEXITED(st) && WEXITSTATUS(st) == 0) { /* finished before the signal came */
            assert_int_equal(tu_write_file(path, old, sizeof old - 1), 0);
            continue;
        }
        assert_true(WIFSIGNALED(st));
        assert_int_equal(WTERMSIG(st), SIGINT);
        caught = 1;
    }
    if (!caught) {
        rm_dir(dir);
        skip(); /* this machine wrote the grid too fast to interrupt it */
    }
    assert_same_bytes(path, (const unsigned char *)old, sizeof old - 1);
    assert_int_equal(temporaries(dir), 0);
    assert_false(tu_file_exists(qpath));
    rm_dir(dir);
}

/* ---- F1: an output that is an input, or another output, is refused ---- */

static void test_same_file(void **state)
{
    (void)state;
    const char *dir = folder("same");
    char xyz[800], q[800], hl[800], dotx[800], a[800], b[800], dota[800], t[800], tf[800];
    snprintf(xyz, sizeof xyz, "%s/g.xyz", dir);
    snprintf(q, sizeof q, "%s/g.q", dir);
    snprintf(hl, sizeof hl, "%s/hard.q", dir);
    snprintf(dotx, sizeof dotx, "%s/./g.xyz", dir);
    snprintf(a, sizeof a, "%s/a.png", dir);
    snprintf(b, sizeof b, "%s/b.png", dir);
    snprintf(dota, sizeof dota, "%s/../same/a.png", dir);
    snprintf(t, sizeof t, "%s/t.exr", dir);
    snprintf(tf, sizeof tf, "%s/m.json", dir);
    /* a PLOT3D pair with Q, from a grid with Q (the NASA data when present, else skip that part) */
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(write_kind(ctx, W_PLOT3D, xyz, NULL), CVR_OK);
    cvr_ctx_destroy(ctx);
    assert_int_equal(tu_write_file(q, "Q data\n", 7), 0);
    assert_int_equal(link(q, hl), 0);
    size_t lx, lq;
    unsigned char *bx = slurp(xyz, &lx), *bq = slurp(q, &lq);

    assert_int_equal(run("convert --xyz '%s' --q '%s' -o '%s' --format plot3d", xyz, q, q), 2);
    has("-o '");
    has("is the same file as --q '");
    assert_int_equal(run("convert --xyz '%s' --q '%s' -o '%s' --format plot3d", xyz, q, hl), 2); /* a hard link */
    has("is the same file as --q");
    assert_int_equal(run("convert --xyz '%s' -o '%s'", xyz, dotx), 2); /* a ./ spelling */
    has("is the same file as --xyz");
    assert_int_equal(run("convert --xyz '%s' -o '%s/n.xyz' --q-out '%s'", xyz, dir, dotx), 2);
    has("--q-out");
    assert_int_equal(run("convert --grid-file '%s' -o '%s'", xyz, xyz), 2);
    has("--grid-file");
    /* two outputs into one new file */
    assert_int_equal(run("convert --grid box:3x3x3 -o '%s/n.xyz' --q-out '%s/./n.xyz'", dir, dir), 2);
    has("are the same file");
    assert_false(tu_file_exists(in(2, dir, "n.xyz")));
    assert_same_bytes(xyz, bx, lx);
    assert_same_bytes(q, bq, lq);

    /* images: diff's heatmap over an input; render's outputs over --compare's truth */
    assert_int_equal(run("render --grid box:5x5x5 --method splat --size 31x17 -o '%s'", a), 0);
    assert_int_equal(run("render --grid box:5x5x5 --method depthless --size 31x17 -o '%s'", b), 0);
    assert_int_equal(run("raycast --grid box:5x5x5 --size 31x17 -o '%s'", t), 0);
    size_t la, lt;
    unsigned char *ba = slurp(a, &la), *bt = slurp(t, &lt);
    assert_int_equal(run("diff '%s' '%s' --heatmap '%s'", a, b, dota), 2);
    has("--heatmap '");
    has("is the same file as the first image");
    assert_int_equal(run("render --grid box:5x5x5 --method splat --size 31x17 -o '%s/c.png' --compare '%s' "
                         "--heatmap '%s'", dir, t, t), 2);
    has("--heatmap");
    has("--compare");
    assert_int_equal(run("render --grid box:5x5x5 --method splat --size 31x17 -o '%s' --compare '%s'", t, t), 2);
    has("-o '");
    assert_int_equal(run("render --grid box:5x5x5 --method splat --size 31x17 -o '%s' --compare '%s' --heatmap '%s'",
                         a, t, dota), 2);
    has("are the same file");
    char gx[800];
    snprintf(gx, sizeof gx, "%s/gx.exr", dir);
    assert_int_equal(link(xyz, gx), 0); /* an .exr name for the grid file, by a hard link */
    assert_int_equal(run("raycast --grid-file '%s' --size 31x17 -o '%s'", xyz, gx), 2);
    has("is the same file as --grid-file");
    assert_same_bytes(a, ba, la);
    assert_same_bytes(t, bt, lt);

    /* tf export over its own --tf */
    assert_int_equal(run("tf export '%s'", tf), 0);
    size_t lj;
    unsigned char *bj = slurp(tf, &lj);
    assert_int_equal(run("tf export '%s' --tf '%s'", tf, tf), 2);
    has("is the same file as --tf");
    assert_same_bytes(tf, bj, lj);
    /* an output that is no input is fine, and replaces the file */
    assert_int_equal(run("tf export '%s/other.json' --tf '%s'", dir, tf), 0);
    assert_int_equal(temporaries(dir), 0);
    free(bx);
    free(bq);
    free(ba);
    free(bt);
    free(bj);
    rm_dir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_failed_png),    cmocka_unit_test(test_failed_exr), cmocka_unit_test(test_failed_vts),
        cmocka_unit_test(test_failed_plot3d), cmocka_unit_test(test_failed_tf),  cmocka_unit_test(test_open_error),
        cmocka_unit_test(test_symlink),       cmocka_unit_test(test_sigint_convert),
        cmocka_unit_test(test_same_file),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
