/* test_multiblock_pick_cli.c — `cvr pick` on multi-block input (issue 31, K4 of
 * tools/cvr/cmd_pick.c, MC1-MC3 of src/methods/mb_cells.c): a grid split into two point-matched
 * blocks (a PLOT3D multi-grid file, and the same blocks as a .vtm) gives the one grid's fragments
 * at a pixel — the same count, primitives, order positions, colours and final pixel — each named
 * block:cell with its global id, the block's cell being the one grid's cell in the block's
 * numbering; -o writes cvr render's image; options that need one grid's cells are refused. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "cvr.h"
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "support/mb_split.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* the CLI's --threads default (testutil.h T3) */

static char out[65536];

static int cli(const char *args)
{
    return tu_cli_run(args, out, sizeof out);
}

static void path_of(char *p, size_t cap, const char *name) { snprintf(p, cap, "%s/%s", tu_tmpdir(), name); }

/* warped:9x9x9 with Q, whole (one.xyz) and split along i at 3 (mb.xyz, mb.vtm) */
static int setup(void **state)
{
    (void)state;
    char p[4][700];
    path_of(p[0], sizeof p[0], "mb.xyz");
    path_of(p[1], sizeof p[1], "mb.q");
    path_of(p[2], sizeof p[2], "one.xyz");
    path_of(p[3], sizeof p[3], "one.q");
    cvr_grid *g = tu_mb_synth_q("warped:9x9x9"), *a = NULL, *b = NULL;
    if (!g) return -1;
    int bad = 0;
    const int lo0[3] = {0, 0, 0}, hi0[3] = {3, 8, 8}, lo1[3] = {3, 0, 0}, hi1[3] = {8, 8, 8};
    bad = bad || cvr_grid_extract(NULL, g, lo0, hi0, &a) || cvr_grid_extract(NULL, g, lo1, hi1, &b);
    const cvr_grid *two[2] = {a, b}, *one[1] = {g};
    cvr_plot3d_layout l = {0, 8, 0, 0, 1, 0, 0, 0};
    bad = bad || cvr_plot3d_write(NULL, p[0], p[1], two, 2, &l);
    l.multi_grid = 0;
    bad = bad || cvr_plot3d_write(NULL, p[2], p[3], one, 1, &l);
    cvr_grid_destroy(a);
    cvr_grid_destroy(b);
    cvr_grid_destroy(g);
    if (bad) return -1;
    cvr_multiblock *mb = NULL;
    char vtm[700];
    path_of(vtm, sizeof vtm, "mb.vtm");
    bad = cvr_multiblock_load_plot3d(NULL, p[0], p[1], NULL, &mb, NULL, NULL) || cvr_vtm_write(NULL, vtm, mb, NULL, 0);
    cvr_multiblock_destroy(mb);
    return bad ? -1 : 0;
}

static int teardown(void **state)
{
    (void)state;
    static const char *const f[] = {"mb.xyz", "mb.q", "one.xyz", "one.q", "mb.vtm", "mb/mb_0.vts", "mb/mb_1.vts",
                                    "p.png", "r.png"};
    char p[700];
    for (size_t k = 0; k < sizeof f / sizeof f[0]; k++) {
        path_of(p, sizeof p, f[k]);
        unlink(p);
    }
    path_of(p, sizeof p, "mb");
    rmdir(p);
    return 0;
}

/* the CLI's output for args (exit 0), copied */
static char *json_of(const char *args)
{
    assert_int_equal(cli(args), 0);
    char *s = strdup(out);
    assert_non_null(s);
    return s;
}

/* the value after `key` in s, as text up to the next ',' or '}' */
static void field(const char *s, const char *key, char *v, size_t cap)
{
    const char *p = strstr(s, key);
    assert_non_null(p);
    p += strlen(key);
    size_t n = strcspn(p, ",}");
    assert_true(n < cap);
    memcpy(v, p, n);
    v[n] = '\0';
}

static void test_pick_blocks(void **state)
{
    (void)state;
    const char *view = "--method incoherent --size 40x32 --threads 1 --framebuffer both --json";
    char args[600];
    snprintf(args, sizeof args, "pick 20 16 %s --xyz one.xyz --q one.q", view);
    char *one = json_of(args);
    snprintf(args, sizeof args, "pick 20 16 %s --xyz mb.xyz --q mb.q", view);
    char *two = json_of(args);
    snprintf(args, sizeof args, "pick 20 16 %s --grid-file mb.vtm", view);
    char *vtm = json_of(args);
    char a[64], b[64];
    field(one, "\"fragments\":", a, sizeof a);
    field(two, "\"fragments\":", b, sizeof b);
    assert_string_equal(a, "16");
    assert_string_equal(a, b);
    /* the final pixel, u8 and f32, is the one grid's */
    const char *fa = strstr(one, "\"final\":"), *fb = strstr(two, "\"final\":"), *fv = strstr(vtm, "\"final\":");
    assert_non_null(fa);
    assert_non_null(fb);
    assert_non_null(fv);
    assert_string_equal(fa, fb);
    assert_string_equal(fa, fv);
    assert_non_null(strstr(two, "\"render\":\"incoherent, blend linear, 2 blocks\""));
    /* K4: the cells by block; one grid's 72 (i 0, j 1, k 1) is block 0's 27, its 219 (3, 3, 3) block 1's 135 */
    assert_non_null(strstr(one, "\"cells\":[72,136,144,145,146,154,218,219,"));
    assert_non_null(strstr(two, "\"block_cells\":[\"0:27\",\"0:51\",\"0:54\",\"0:55\",\"0:56\",\"0:59\",\"0:83\",\"1:135\","));
    assert_non_null(strstr(two, "\"primitive\":62,\"block\":0,\"cell\":27,\"global_cell\":27,\"order\":8,\"layer\":1,"));
    assert_non_null(strstr(two, "\"primitive\":1285,\"block\":1,\"cell\":135,\"global_cell\":327,\"order\":183,"));
    assert_non_null(strstr(one, "\"primitive\":1285,\"cell\":219,\"order\":183,"));
    assert_non_null(strstr(vtm, "\"primitive\":1285,\"block\":1,\"cell\":135,\"global_cell\":327,\"order\":183,"));
    assert_null(strstr(one, "block_cells"));
    /* the comparison can fail: another pixel gives other fragments */
    snprintf(args, sizeof args, "pick 10 8 %s --xyz mb.xyz --q mb.q", view);
    char *other = json_of(args);
    assert_string_not_equal(strstr(other, "\"final\":"), fb);
    free(other);
    free(one);
    free(two);
    free(vtm);
    /* the table, and -o writes cvr render's image */
    assert_int_equal(cli("pick 20 16 --method incoherent --size 40x32 --xyz mb.xyz --q mb.q -o p.png"), 0);
    assert_non_null(strstr(out, "block:cell [global] (order, layer)"));
    assert_non_null(strstr(out, "cells (drawing order): 0:27 0:51 0:54 0:55 0:56 0:59 0:83 1:135 "));
    assert_int_equal(cli("render --method incoherent --size 40x32 --xyz mb.xyz --q mb.q -o r.png"), 0);
    char pa[700], pb[700];
    path_of(pa, sizeof pa, "p.png");
    path_of(pb, sizeof pb, "r.png");
    size_t la = 0, lb = 0;
    unsigned char *x = tu_read_file(pa, &la), *y = tu_read_file(pb, &lb);
    assert_non_null(x);
    assert_non_null(y);
    assert_true(la == lb && memcmp(x, y, la) == 0);
    free(x);
    free(y);
    /* --origins acts on every block (MB9 of cmd_render.c): the points drawn after the cells */
    assert_int_equal(cli("pick 20 16 --method incoherent --size 40x32 --xyz mb.xyz --q mb.q --origins"), 0);
    assert_non_null(strstr(out, "one,zero"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pick_blocks),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
