/* test_multiblock_study.c — `cvr study` over every block of a PLOT3D multi-grid file (issue 31,
 * rules TG1-TG2 of src/study/study_render.c) and `cvr tf export` on multi-block input (X2 of
 * tools/cvr/cmd_tf.c): warped:9x9x9 with a Q file, written whole and split along i into three
 * point-matched blocks of uneven sizes. The methods study of the blocks gives the one grid's
 * oracle-error columns for the depth methods (faces-depth, splat, incoherent: the same bytes
 * drawn, the multi-block oracle the one grid's to rounding); depthless (its shared faces drawn
 * once by MBO8, else twice) and tetra (another split at the cuts) are measured; the blend study
 * as methods, B7 off a row with its reason; precision
 * renders refine 1 and gives other factors the one-grid file's reason; jobs, threads and a shard
 * split give the same table; tf export prints the union's range and unit distance. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "cvr.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "support/mb_split.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* the studies' jobs and threads, and the CLI (testutil.h T3) */

static cvr_ctx *ctx; /* the studies' context (made in setup) */
static char p_mb[600], p_mq[600], p_one[600], p_oq[600], p_two[600], p_tq[600];

/* warped:9x9x9, density = the scalar + 1; whole, split along i at 3 and 5 (blocks of 4, 3 and 5
 * points along i, sharing the planes i = 3 and i = 5), and two blocks that do not touch */
static int setup(void **state)
{
    (void)state;
    const char *d = tu_tmpdir();
    snprintf(p_mb, sizeof p_mb, "%s/mb.xyz", d);
    snprintf(p_mq, sizeof p_mq, "%s/mb.q", d);
    snprintf(p_one, sizeof p_one, "%s/one.xyz", d);
    snprintf(p_oq, sizeof p_oq, "%s/one.q", d);
    snprintf(p_two, sizeof p_two, "%s/apart.xyz", d);
    snprintf(p_tq, sizeof p_tq, "%s/apart.q", d);
    cvr_grid *g = NULL, *b[3] = {NULL, NULL, NULL};
    if (cvr_ctx_create(&ctx)) return -1;
    if (!(g = tu_mb_synth_q("warped:9x9x9"))) return -1;
    int bad = 0;
    const int cut[4] = {0, 3, 5, 8};
    for (int k = 0; k < 3 && !bad; k++) {
        const int lo[3] = {cut[k], 0, 0}, hi[3] = {cut[k + 1], 8, 8};
        bad = cvr_grid_extract(NULL, g, lo, hi, &b[k]);
    }
    cvr_multiblock *mb = NULL, *apart = NULL;
    bad = bad || cvr_multiblock_create(NULL, &mb) || cvr_multiblock_create(NULL, &apart);
    for (int k = 0; k < 3 && !bad; k++) {
        bad = cvr_multiblock_add(NULL, mb, b[k]);
        b[k] = NULL; /* owned by mb from here, also on failure */
    }
    /* apart: i 0..3 and i 5..8, a gap between them (no interface: TG2's lock) */
    for (int k = 0; k < 2 && !bad; k++) {
        const int lo[3] = {k ? 5 : 0, 0, 0}, hi[3] = {k ? 8 : 3, 8, 8};
        cvr_grid *e = NULL;
        bad = cvr_grid_extract(NULL, g, lo, hi, &e) || cvr_multiblock_add(NULL, apart, e);
    }
    cvr_plot3d_layout l = {0, 8, 0, 0, 1, 0, 0, 0};
    char vtm[700];
    snprintf(vtm, sizeof vtm, "%s/mb.vtm", d);
    bad = bad || cvr_vtm_write(NULL, vtm, mb, NULL, 0); /* mb.vtm and mb/mb_0.vts ... */
    bad = bad || cvr_multiblock_write_plot3d(NULL, p_mb, p_mq, mb, &l) ||
          cvr_multiblock_write_plot3d(NULL, p_two, p_tq, apart, &l);
    const cvr_grid *one[1] = {g};
    l.multi_grid = 0;
    bad = bad || cvr_plot3d_write(NULL, p_one, p_oq, one, 1, &l);
    for (int k = 0; k < 3; k++) cvr_grid_destroy(b[k]);
    cvr_multiblock_destroy(mb);
    cvr_multiblock_destroy(apart);
    cvr_grid_destroy(g);
    return bad ? -1 : 0;
}

static int teardown(void **state)
{
    (void)state;
    cvr_ctx_destroy(ctx);
    return 0;
}

/* A study of `kind` on xyz/q with the options "key=value" (NULL-terminated), run and kept. */
static cvr_study *study(const char *kind, const char *xyz, const char *q, const char *const *opts)
{
    cvr_study *s = NULL;
    assert_int_equal(cvr_study_create(ctx, kind, &s), CVR_OK);
    assert_int_equal(cvr_study_set(s, "xyz", xyz), CVR_OK);
    assert_int_equal(cvr_study_set(s, "q", q), CVR_OK);
    for (size_t i = 0; opts[i]; i++) {
        char key[64];
        const char *eq = strchr(opts[i], '=');
        assert_non_null(eq);
        snprintf(key, sizeof key, "%.*s", (int)(eq - opts[i]), opts[i]);
        if (cvr_study_set(s, key, eq + 1) != CVR_OK) fail_msg("%s: %s", opts[i], cvr_ctx_errmsg(ctx));
    }
    if (cvr_study_run(s, NULL, NULL) != CVR_OK) fail_msg("run: %s", cvr_ctx_errmsg(ctx));
    return s;
}

static void study_free(cvr_study *s) { cvr_study_destroy(s); }

static const char *val(const cvr_study *s, size_t row, const char *col)
{
    for (size_t c = 0; c < cvr_study_num_columns(s); c++)
        if (!strcmp(cvr_study_column(s, c), col)) {
            const char *v = cvr_study_value(s, row, c);
            assert_non_null(v);
            return v;
        }
    fail_msg("no column %s", col);
    return NULL;
}
static double num(const cvr_study *s, size_t row, const char *col) { return strtod(val(s, row, col), NULL); }

/* The table as CSV text without its timing columns (names ending in _s), malloc'd. */
static char *table(const cvr_study *s)
{
    size_t cap = 1 << 16, len = 0;
    char *t = malloc(cap);
    assert_non_null(t);
    for (size_t r = 0; r < cvr_study_num_rows(s); r++) {
        for (size_t c = 0; c < cvr_study_num_columns(s); c++) {
            const char *name = cvr_study_column(s, c);
            size_t nl = strlen(name);
            if (nl > 2 && !strcmp(name + nl - 2, "_s")) continue;
            const char *v = cvr_study_value(s, r, c);
            size_t vl = strlen(v);
            if (len + vl + 2 > cap) {
                cap *= 2;
                t = realloc(t, cap);
                assert_non_null(t);
            }
            memcpy(t + len, v, vl);
            len += vl;
            t[len++] = ',';
        }
        t[len - 1] = '\n';
    }
    t[len] = '\0';
    return t;
}

static const char *const methods_opts[] = {"views=2", "size=24x24", "blends=linear,multipass", "framebuffers=u8,f32",
                                           "threads=1", NULL};

/* TG1: the methods study of the three blocks against the one grid's */
static void test_methods(void **state)
{
    (void)state;
    cvr_study *a = study("methods", p_one, p_oq, methods_opts);
    cvr_study *b = study("methods", p_mb, p_mq, methods_opts);
    size_t rows = cvr_study_num_rows(a);
    assert_int_equal(rows, 2 * 5 * 2 * 2);
    assert_int_equal(cvr_study_num_rows(b), rows);
    for (size_t r = 0; r < rows; r++) {
        const char *m = val(a, r, "method");
        assert_string_equal(m, val(b, r, "method"));
        /* depthless refuses multipass (no cell thickness): the same reason for the blocks */
        if (strcmp(val(a, r, "status"), "ok")) {
            assert_non_null(strstr(val(a, r, "status"), "needs cell thickness"));
            assert_non_null(strstr(val(b, r, "status"), "block 0 of 3: renderer: blend multipass needs cell thickness"));
            continue;
        }
        if (strcmp(val(b, r, "status"), "ok")) fail_msg("row %zu (%s): %s", r, m, val(b, r, "status"));
        {
            /* the same bytes drawn by every method (depthless: a shared face drawn once, MBO8 of
             * src/methods/mb_faces.c; tetra: each block's split parity offset to conform, MBO10 of
             * src/methods/mb_parity.c): every counter and every error column; the oracle to rounding */
            static const char *const same[] = {"cells_drawn", "primitives", "fragments", "saturated", NULL};
            /* MS12 (src/methods/renderer.c): depthless additive into the 8-bit buffer alone is drawn
             * unordered (clamped adds commute: the same bytes), and the saturated count follows the
             * draw order, which differs between the one grid and the blocks */
            const int unordered = !strcmp(m, "depthless") && !strcmp(val(a, r, "framebuffer"), "u8");
            for (size_t k = 0; same[k]; k++)
                if (!(unordered && !strcmp(same[k], "saturated")))
                    assert_string_equal(val(a, r, same[k]), val(b, r, same[k]));
            static const char *const err[] = {"rmse", "max_abs", "ssim", "blotch", "error_local_sd", NULL};
            for (size_t k = 0; err[k]; k++)
                if (fabs(num(a, r, err[k]) - num(b, r, err[k])) > 1e-12)
                    fail_msg("row %zu %s %s: %s against %s", r, m, err[k], val(a, r, err[k]), val(b, r, err[k]));
        }
    }
    study_free(a);
    study_free(b);
}


/* The CSV text of path without the timing columns (names ending in _s; fields may be quoted). */
static char *csv_untimed(const char *path)
{
    size_t len = 0;
    char *t = (char *)tu_read_file(path, &len);
    assert_non_null(t);
    char *o = malloc(len + 1);
    assert_non_null(o);
    int drop[256] = {0};
    size_t ol = 0, col = 0, fstart = 0;
    int header = 1, q = 0;
    char name[128];
    for (size_t i = 0; i <= len; i++) {
        char c = i < len ? t[i] : '\n';
        if (c == '"') q = !q;
        if (q || (c != ',' && c != '\n')) continue;
        size_t fl = i - fstart;
        if (header) {
            snprintf(name, sizeof name, "%.*s", (int)fl, t + fstart);
            size_t nl = strlen(name);
            if (col < 256) drop[col] = nl > 2 && !strcmp(name + nl - 2, "_s");
        }
        if (col >= 256 || !drop[col]) {
            memcpy(o + ol, t + fstart, fl);
            ol += fl;
            o[ol++] = ',';
        }
        col++;
        if (c == '\n') {
            o[ol - 1] = '\n';
            col = 0;
            header = 0;
            if (i + 1 >= len) break;
        }
        fstart = i + 1;
    }
    o[ol] = '\0';
    free(t);
    return o;
}

/* The study's promise on multi-block input: any jobs and threads, and a shard split merged, give
 * the same table (timings aside); also for blocks that do not touch (TG2: their draws serialised) */
static void test_same_bytes(void **state)
{
    (void)state;
    static const char *const o1[] = {"views=3", "size=20x20", "methods=faces-depth,incoherent", "blends=linear",
                                     "framebuffers=u8", "jobs=1", "threads=1", NULL};
    static const char *const o2[] = {"views=3", "size=20x20", "methods=faces-depth,incoherent", "blends=linear",
                                     "framebuffers=u8", "jobs=3", "threads=2", NULL};
    static const char *const s1[] = {"views=3", "size=20x20", "methods=faces-depth,incoherent", "blends=linear",
                                     "framebuffers=u8", "jobs=2", "shard=1/2", NULL};
    static const char *const s2[] = {"views=3", "size=20x20", "methods=faces-depth,incoherent", "blends=linear",
                                     "framebuffers=u8", "jobs=2", "shard=2/2", NULL};
    const char *files[2][2] = {{p_mb, p_mq}, {p_two, p_tq}};
    for (int f = 0; f < 2; f++) {
        cvr_study *a = study("methods", files[f][0], files[f][1], o1);
        cvr_study *b = study("methods", files[f][0], files[f][1], o2);
        char *ta = table(a), *tb = table(b);
        assert_string_equal(ta, tb);
        assert_non_null(strstr(ta, ",ok,"));
        assert_null(strstr(ta, "nan,nan")); /* the error columns are there */
        free(ta);
        free(tb);
        char d0[700], d1[700], d2[700], dm[700], csv[800];
        snprintf(d0, sizeof d0, "%s/whole%d", tu_tmpdir(), f);
        snprintf(d1, sizeof d1, "%s/sh1_%d", tu_tmpdir(), f);
        snprintf(d2, sizeof d2, "%s/sh2_%d", tu_tmpdir(), f);
        snprintf(dm, sizeof dm, "%s/merged%d", tu_tmpdir(), f);
        assert_int_equal(cvr_study_write(a, d0), CVR_OK);
        cvr_study *h1 = study("methods", files[f][0], files[f][1], s1);
        cvr_study *h2 = study("methods", files[f][0], files[f][1], s2);
        assert_int_equal(cvr_study_write(h1, d1), CVR_OK);
        assert_int_equal(cvr_study_write(h2, d2), CVR_OK);
        const char *const dirs[2] = {d1, d2};
        if (cvr_study_merge(ctx, dirs, 2, dm)) fail_msg("merge: %s", cvr_ctx_errmsg(ctx));
        snprintf(csv, sizeof csv, "%s/results.csv", d0);
        char *whole = csv_untimed(csv);
        snprintf(csv, sizeof csv, "%s/results.csv", dm);
        char *merged = csv_untimed(csv);
        assert_string_equal(whole, merged);
        free(whole);
        free(merged);
        study_free(a);
        study_free(b);
        study_free(h1);
        study_free(h2);
    }
}

/* TG1 for the blend study: the incoherent projection of the blocks against the one grid's, the
 * same k_max and cells; B7 off a row with the reason */
static void test_blend(void **state)
{
    (void)state;
    static const char *const o[] = {"single-cell=off", "opacity=1,10", "blends=linear,multipass", "framebuffers=u8",
                                    "b7=on,off", "size=24x24", NULL};
    cvr_study *a = study("blend", p_one, p_oq, o);
    cvr_study *b = study("blend", p_mb, p_mq, o);
    size_t rows = cvr_study_num_rows(a);
    assert_int_equal(rows, 2 * 2 * 2);
    assert_int_equal(cvr_study_num_rows(b), rows);
    assert_string_equal(val(b, 0, "grid"), "mb.xyz (3 blocks)");
    size_t ok = 0;
    for (size_t r = 0; r < rows; r++) {
        assert_string_equal(val(a, r, "cells"), val(b, r, "cells"));
        assert_string_equal(val(a, r, "k_max"), val(b, r, "k_max"));
        if (!strcmp(val(b, r, "b7"), "off")) {
            if (!strcmp(val(a, r, "status"), "ok"))
                assert_non_null(strstr(val(b, r, "status"), "not for multi-block input (3 blocks)"));
            continue;
        }
        assert_string_equal(val(a, r, "status"), "ok");
        assert_string_equal(val(b, r, "status"), "ok");
        assert_string_equal(val(a, r, "primitives"), val(b, r, "primitives"));
        assert_true(fabs(num(a, r, "rmse") - num(b, r, "rmse")) <= 1e-12);
        assert_true(fabs(num(a, r, "max_abs") - num(b, r, "max_abs")) <= 1e-12);
        ok++;
    }
    assert_int_equal(ok, 4);
    study_free(a);
    study_free(b);
}

/* precision: refine 1 renders every block (the one grid's figures); other factors keep the reason
 * a one-grid PLOT3D file gets */
static void test_precision(void **state)
{
    (void)state;
    static const char *const o[] = {"refine=1,2", "opacity=1", "extinction=none", "dither=off", "product=round",
                                    "size=24x24", NULL};
    cvr_study *a = study("precision", p_one, p_oq, o);
    cvr_study *b = study("precision", p_mb, p_mq, o);
    assert_int_equal(cvr_study_num_rows(b), 2);
    assert_string_equal(val(b, 0, "status"), "ok");
    assert_string_equal(val(a, 1, "status"), val(b, 1, "status"));
    assert_non_null(strstr(val(b, 1, "status"), "refine applies to synthetic grids only"));
    static const char *const same[] = {"cells_drawn", "fragments", "lost", "saturated", "covered_px", NULL};
    for (size_t k = 0; same[k]; k++) assert_string_equal(val(a, 0, same[k]), val(b, 0, same[k]));
    assert_true(fabs(num(a, 0, "rmse_u8_oracle") - num(b, 0, "rmse_u8_oracle")) <= 1e-12);
    assert_true(fabs(num(a, 0, "rmse_f32_oracle") - num(b, 0, "rmse_f32_oracle")) <= 1e-12);
    study_free(a);
    study_free(b);
}

static char out[16384];
static int cli(const char *args)
{
    return tu_cli_run(args, out, sizeof out);
}

/* X2: tf export over every block: the one grid's range and unit distance, the blocks named;
 * the command line's study over the blocks has ok rows */
static void test_cli(void **state)
{
    (void)state;
    static char one[sizeof out];
    assert_int_equal(cli("tf export a.json --xyz one.xyz --q one.q"), 0);
    snprintf(one, sizeof one, "%s", out);
    assert_int_equal(cli("tf export b.json --xyz mb.xyz --q mb.q"), 0);
    assert_non_null(strstr(out, "over its 3 blocks"));
    const char *u1 = strstr(one, "Unit Distance to "), *u2 = strstr(out, "Unit Distance to ");
    assert_non_null(u1);
    assert_non_null(u2);
    assert_true(strtod(u1 + 17, NULL) > 0.0);
    assert_true(strtod(u1 + 17, NULL) == strtod(u2 + 17, NULL));
    const char *r1 = strstr(one, "grid: scalar "), *r2 = strstr(out, "grid: scalar ");
    assert_non_null(r1);
    assert_non_null(r2);
    const char *e1 = strstr(r1, " (");
    assert_non_null(e1);
    assert_memory_equal(r1, r2, (size_t)(e1 - r1)); /* the one grid's range, then the blocks named */
    assert_non_null(strstr(out, "grid: scalar 1 .. 2 over its 3 blocks"));
    assert_int_equal(cli("tf export c.json --grid-file mb.vtm"), 0); /* the same blocks as a .vtm */
    assert_non_null(strstr(out, "grid: scalar 1 .. 2 over its 3 blocks"));
    const char *u3 = strstr(out, "Unit Distance to ");
    assert_non_null(u3);
    assert_true(strtod(u1 + 17, NULL) == strtod(u3 + 17, NULL));
    /* bad input: a Q file of one grid for three blocks, named */
    assert_int_equal(cli("tf export d.json --xyz mb.xyz --q one.q"), 2);
    assert_non_null(strstr(out, "Q file has 1 grid(s), the XYZ file 3"));
    assert_int_equal(cli("study methods --xyz mb.xyz --q one.q --views 1 --size 8x8 --methods incoherent "
                         "--blends linear --framebuffers u8 -o bad"), 0);
    assert_non_null(strstr(out, "0 ok, 1 with a reason"));
    assert_int_equal(cli("study methods --xyz mb.xyz --q mb.q --views 1 --size 16x16 --methods incoherent "
                         "--blends linear --framebuffers u8 --threads 1 -o st"),
                     0);
    assert_non_null(strstr(out, "1 ok, 0 with a reason"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_methods),
        cmocka_unit_test(test_same_bytes),
        cmocka_unit_test(test_blend),
        cmocka_unit_test(test_precision),
        cmocka_unit_test(test_cli),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
