/* test_cli_pick.c — `cvr pick X Y` and `cvr render --lost-map` end to end: on a hand-built raster
 * scene exactly the primitives drawn at the pixel, in order, named by line (and the final value
 * is the pixel of `cvr raster`'s PNG at X, Y from the top); on grid renders the cells in
 * visibility order, their layers, an image identical to cvr render's, the same output for any
 * --threads; the --json structure; the lost map's total equal to --stats' lost counter; bad X/Y
 * and refused options -> exit status 2 with a message. */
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

static char out[1 << 18];

static int run(const char *args)
{
    static char cmd[16384];
    snprintf(cmd, sizeof cmd, "%s %s", tu_cli(), args);
    return tu_run(cmd, out, sizeof out);
}

static const char *tmp(const char *name)
{
    static char buf[4][1024];
    static int slot;
    slot = (slot + 1) & 3;
    snprintf(buf[slot], sizeof buf[slot], "%s/%s", tu_tmpdir(), name);
    return buf[slot];
}

/* The integers after each occurrence of "KEY": in s, up to max; their count. */
static int ints_after(const char *s, const char *key, long long *v, int max)
{
    char pat[64];
    snprintf(pat, sizeof pat, "\"%s\":", key);
    int n = 0;
    for (const char *p = strstr(s, pat); p && n < max; p = strstr(p + 1, pat)) v[n++] = strtoll(p + strlen(pat), NULL, 10);
    return n;
}

static void read_image(const char *path, cvr_image *img)
{
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    if (cvr_image_read(ctx, path, img) != CVR_OK) fail_msg("read %s: %s", path, cvr_ctx_errmsg(ctx));
    cvr_ctx_destroy(ctx);
}

/* "final":{"u8":[R,G,B,A] of the JSON */
static void final_u8(const char *s, int v[4])
{
    const char *p = strstr(s, "\"final\":{\"u8\":[");
    assert_non_null(p);
    assert_int_equal(sscanf(p + strlen("\"final\":{\"u8\":["), "%d,%d,%d,%d", &v[0], &v[1], &v[2], &v[3]), 4);
}

/* A scene of 16 x 8 pixels; pixel (5, 2) from the top is window row 5, centre (5.5, 5.5). */
static const char *scene =
    "# cvr pick test scene\n"
    "size 16 8\n"
    "blend sa msa\n"
    "tri 0 0 1 0 0 0.5   16 0 1 0 0 0.5   0 16 1 0 0 0.5\n"      /* line 4, primitive 0: covers */
    "tri 10 0 0 1 0 1   16 0 0 1 0 1   16 8 0 1 0 1\n"          /* 5, 1: does not */
    "\n"
    "quad 4 4 0 0 1 0.25  8 4 0 0 1 0.25  8 8 0 0 1 0.25  4 8 0 0 1 0.25\n" /* 7, 2: covers */
    "point 5.5 5.5 1 1 1 1\n"                                   /* 8, 3: on it */
    "point 6.5 5.5 1 1 1 1   # the next pixel\n"                /* 9, 4: not */
    "blend one one\n"
    "line 0 5.5 0.1 0.1 0.1 0   16 5.5 0.1 0.1 0.1 0\n"         /* 11, 5: row 5 */
    "clear 0 0 0 0\n"
    "  poly 3  5 5 0 0.5 0 1  6 5 0 0.5 0 1  5.5 6 0 0.5 0 1\n" /* 13, 6: covers (5.5, 5.5) */
    "line 0 1.5 1 1 1 1   16 1.5 1 1 1 1\n";                    /* 14, 7: row 1 */

static void test_scene_lists_exactly_the_primitives(void **state)
{
    (void)state;
    const char *sc = tmp("pick_scene.txt");
    assert_int_equal(tu_write_file(sc, scene, strlen(scene)), 0);
    char args[4096];
    static char first[1 << 18];
    for (int t = 1; t <= 2; t++) {
        snprintf(args, sizeof args, "pick 5 2 --scene %s --framebuffer both --threads %d --json", sc, t);
        assert_int_equal(run(args), 0);
        long long prim[16], line[16], idx[16];
        int n = ints_after(out, "primitive", prim, 16);
        assert_int_equal(n, 5);
        assert_int_equal(ints_after(out, "line", line, 16), 5);
        assert_int_equal(ints_after(out, "index", idx, 16), 5);
        static const long long want_p[5] = {0, 2, 3, 5, 6}, want_l[5] = {4, 7, 8, 11, 13};
        for (int k = 0; k < 5; k++) {
            assert_int_equal(prim[k], want_p[k]);
            assert_int_equal(line[k], want_l[k]);
            assert_int_equal(idx[k], k + 1);
        }
        assert_non_null(strstr(out, "\"command\":\"tri\""));
        assert_non_null(strstr(out, "\"command\":\"poly\""));
        assert_null(strstr(out, "\"cell\""));
        assert_non_null(strstr(out, "\"pixel\":{\"x\":5,\"y\":2,\"window_y\":5}"));
        assert_non_null(strstr(out, "\"fragments\":5,\"listed\":5,\"truncated\":false"));
        assert_non_null(strstr(out, "\"blend\":[\"one\",\"one\"]"));
        /* after the clear the poly starts from 0 */
        const char *poly = strstr(out, "\"command\":\"poly\"");
        assert_non_null(strstr(poly, "\"after\":{\"u8\":[0,128,0,255]"));
        if (t == 1) strcpy(first, out);
        else assert_string_equal(out, first); /* the same bytes for any thread count */
    }
    /* the final value is the pixel of cvr raster's PNG at x 5, y 2 from the top */
    const char *png = tmp("pick_scene.png");
    snprintf(args, sizeof args, "raster %s -o %s", sc, png);
    assert_int_equal(run(args), 0);
    snprintf(args, sizeof args, "pick 5 2 --scene %s --json", sc);
    assert_int_equal(run(args), 0);
    int f[4];
    final_u8(out, f);
    cvr_image img;
    read_image(png, &img);
    const uint8_t *p = img.u8 + 4 * (2 * 16 + 5);
    for (int c = 0; c < 4; c++) assert_int_equal(f[c], p[c]);
    cvr_image_free(&img);
    /* the table names lines and commands */
    snprintf(args, sizeof args, "pick 5 2 --scene %s", sc);
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out, "fragments 5 (5 listed)"));
    assert_non_null(strstr(out, "13 poly"));
    assert_non_null(strstr(out, "window row 5"));
    /* a pixel nothing reached */
    snprintf(args, sizeof args, "pick 15 0 --scene %s --json", sc);
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out, "\"fragments\":0,\"listed\":0"));
    assert_non_null(strstr(out, "\"records\":[]"));
    /* --max-records: the first N, all counted */
    snprintf(args, sizeof args, "pick 5 2 --scene %s --json --max-records 2", sc);
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out, "\"fragments\":5,\"listed\":2,\"truncated\":true"));
    /* standard input */
    snprintf(args, sizeof args, "pick 5 2 --scene - --json < %s", sc);
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out, "\"scene\":\"-\""));
    assert_non_null(strstr(out, "\"fragments\":5"));
}

/* The 8-bit case known to lose (test_raster.c): alpha 1/255 white layers over black on one
 * pixel, 200 of them: the first 128 add one each, the other 72 are lost. */
static void test_scene_lost_flags(void **state)
{
    (void)state;
    const char *sc = tmp("pick_lost.txt");
    FILE *f = fopen(sc, "w");
    assert_non_null(f);
    fprintf(f, "size 4 4\nblend sa msa\n");
    for (int k = 0; k < 200; k++) fprintf(f, "tri 1 1 1 1 1 0.00392156862745098  2 1 1 1 1 0.00392156862745098  1.5 2 1 1 1 0.00392156862745098\n");
    fclose(f);
    char args[2048];
    /* one buffer: the loss is not counted (R16b; the trace's R25b, R26b), never a smaller number */
    snprintf(args, sizeof args, "pick 1 2 --scene %s --json", sc);
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out, "\"fragments\":200,\"listed\":200,\"truncated\":false,\"lost\":null"));
    assert_non_null(strstr(out, "\"lost\":null,\"saturated\":false}"));
    assert_null(strstr(out, "\"lost\":true"));
    snprintf(args, sizeof args, "pick 1 2 --scene %s", sc);
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out, "lost n/a (needs both buffers: --framebuffer both)"));
    snprintf(args, sizeof args, "pick 1 2 --scene %s --framebuffer both --json", sc);
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out, "\"fragments\":200,\"listed\":200,\"truncated\":false,\"lost\":72"));
    const char *r128 = strstr(out, "\"index\":128,");
    const char *r129 = strstr(out, "\"index\":129,");
    assert_non_null(r128);
    assert_non_null(r129);
    assert_non_null(strstr(r128, "\"lost\":false"));
    assert_true(strstr(r128, "\"lost\":false") < r129);
    const char *r130 = strstr(out, "\"index\":130,");
    assert_non_null(r130);
    assert_true(strstr(r129, "\"lost\":true") < r130);
    int v[4];
    final_u8(out, v);
    assert_int_equal(v[0], 128);
}

static void test_grid_cells_in_visibility_order(void **state)
{
    (void)state;
    char args[4096];
    const char *view = "--grid box:4x4x4 --size 64x64 --azimuth 35 --elevation 25";
    static const char *const methods[3] = {"incoherent", "faces-depth", "tetra"};
    for (int m = 0; m < 3; m++) {
        snprintf(args, sizeof args, "pick 32 30 %s --method %s --framebuffer both --json", view, methods[m]);
        assert_int_equal(run(args), 0);
        long long order[256], cell[256], layer[256], cells[2];
        int n = ints_after(out, "order", order, 256);
        assert_true(n >= 3);
        assert_int_equal(ints_after(out, "cell", cell, 256), n);
        assert_int_equal(ints_after(out, "layer", layer, 256), n);
        assert_int_equal(ints_after(out, "cells", cells, 2), 1);
        assert_non_null(strstr(out, "\"source\":\"grid\""));
        for (int k = 1; k < n; k++) {
            assert_true(order[k] >= order[k - 1]); /* back to front */
            if (order[k] == order[k - 1]) {
                assert_int_equal(cell[k], cell[k - 1]);
                assert_int_equal(layer[k], layer[k - 1] + 1);
            } else {
                assert_int_equal(layer[k], 1);
            }
        }
        /* faces-depth draws two faces of each cell over a pixel (linear): layer 2 appears */
        if (m == 1) assert_non_null(strstr(out, "\"layer\":2"));
        if (m == 0) assert_null(strstr(out, "\"layer\":2"));
        /* the cells list: the records' cells, distinct, in drawing order */
        const char *cl = strstr(out, "\"cells\":[");
        assert_non_null(cl);
        char want[4096] = "\"cells\":[";
        size_t len = strlen(want);
        for (int k = 0; k < n; k++)
            if (k == 0 || cell[k] != cell[k - 1]) len += (size_t)snprintf(want + len, sizeof want - len, "%s%lld", k ? "," : "", cell[k]);
        snprintf(want + len, sizeof want - len, "]");
        assert_true(strncmp(cl, want, strlen(want)) == 0);
    }
    /* multipass (consistent fit: two passes): each cell twice */
    snprintf(args, sizeof args, "pick 32 30 %s --method incoherent --blend multipass --json", view);
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out, "\"layer\":2"));
    /* pick's image equals cvr render's, and its final pixel is the PNG's at (32, 30) */
    const char *a = tmp("pick_grid.png"), *b = tmp("render_grid.png");
    snprintf(args, sizeof args, "pick 32 30 %s --method incoherent --threads 2 --json -o %s", view, a);
    assert_int_equal(run(args), 0);
    int f[4];
    final_u8(out, f);
    static char first[1 << 18];
    strcpy(first, out);
    snprintf(args, sizeof args, "pick 32 30 %s --method incoherent --threads 1 --json", view);
    assert_int_equal(run(args), 0);
    assert_string_equal(out, first);
    snprintf(args, sizeof args, "render %s --method incoherent -o %s", view, b);
    assert_int_equal(run(args), 0);
    size_t la, lb;
    unsigned char *da = tu_read_file(a, &la), *db = tu_read_file(b, &lb);
    assert_non_null(da);
    assert_non_null(db);
    assert_int_equal(la, lb);
    assert_memory_equal(da, db, la);
    free(da);
    free(db);
    cvr_image img;
    read_image(b, &img);
    const uint8_t *p = img.u8 + 4 * (30 * 64 + 32);
    for (int c = 0; c < 3; c++) assert_int_equal(f[c], p[c]);
    cvr_image_free(&img);
    /* the table */
    snprintf(args, sizeof args, "pick 32 30 %s --method incoherent", view);
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out, "cells (drawing order):"));
    assert_non_null(strstr(out, "incoherent, blend linear"));
    /* --origins: the markers drawn after the cells have no cell */
    snprintf(args, sizeof args, "pick 0 0 %s --method incoherent --origins --json", view);
    assert_int_equal(run(args), 0);
}

/* --lost-map: its total is --stats' lost counter, the same map for any thread count. */
static void test_lost_map(void **state)
{
    (void)state;
    char args[4096];
    const char *m1 = tmp("lost1.png"), *m2 = tmp("lost2.png"), *img = tmp("lost_img.png");
    for (int t = 1; t <= 2; t++) {
        snprintf(args, sizeof args,
                 "render --grid graded:6x6x6 --method incoherent --size 96x96 --opacity 0.05 --framebuffer both "
                 "--threads %d --stats --lost-map %s -o %s",
                 t, t == 1 ? m1 : m2, img);
        assert_int_equal(run(args), 0);
        const char *st = strstr(out, "stats: primitives");
        assert_non_null(st);
        unsigned long long lost = 0, total = 0, mx = 0;
        assert_non_null(strstr(st, " lost "));
        lost = strtoull(strstr(st, " lost ") + 6, NULL, 10);
        const char *lm = strstr(out, "lost-fragment map: ");
        assert_non_null(lm);
        assert_int_equal(sscanf(lm, "lost-fragment map: %llu lost in all, at most %llu at one pixel", &total, &mx), 2);
        assert_true(lost > 100);
        assert_int_equal(total, lost);
        assert_true(mx >= 1);
    }
    size_t l1, l2;
    unsigned char *d1 = tu_read_file(m1, &l1), *d2 = tu_read_file(m2, &l2);
    assert_non_null(d1);
    assert_non_null(d2);
    assert_int_equal(l1, l2);
    assert_memory_equal(d1, d2, l1);
    free(d1);
    free(d2);
    cvr_image im;
    read_image(m1, &im);
    assert_int_equal(im.width, 96);
    size_t red = 0, black = 0;
    for (size_t i = 0; i < (size_t)96 * 96; i++) {
        const uint8_t *p = im.u8 + 4 * i;
        red += p[0] == 255 && p[1] == 0 && p[2] == 0; /* the maximum */
        black += p[0] == 0 && p[1] == 0 && p[2] == 0; /* nothing lost */
    }
    assert_true(red >= 1);
    assert_true(black >= 1);
    cvr_image_free(&im);
    /* L2 (issue 27): an f32 render counts the same loss as a u8 one (the map draws both buffers) */
    unsigned long long t8 = 0, t32 = 0;
    for (int f = 0; f < 2; f++) {
        char mp[1100], op[1100];
        snprintf(mp, sizeof mp, "%s", tmp("lost_f.png"));
        snprintf(op, sizeof op, "%s", tmp(f ? "lost.exr" : "lost8.png"));
        snprintf(args, sizeof args, "render --grid box:3x3x3 --method splat --size 32x32 --framebuffer %s --lost-map %s -o %s",
                 f ? "f32" : "u8", mp, op);
        if (run(args) != 0) fail_msg("%s: %s", args, out);
        const char *lm = strstr(out, "lost-fragment map: ");
        assert_non_null(lm);
        *(f ? &t32 : &t8) = strtoull(lm + 19, NULL, 10);
    }
    assert_int_equal(t8, t32);
}

static void test_errors(void **state)
{
    (void)state;
    char args[4096];
    const char *g = "--grid box:3x3x3 --size 32x24 --method incoherent";
    snprintf(args, sizeof args, "pick 32 0 %s", g);
    assert_int_equal(run(args), 2);
    assert_non_null(strstr(out, "cvr pick:"));
    assert_non_null(strstr(out, "outside the 32x24 framebuffer"));
    snprintf(args, sizeof args, "pick 0 24 %s", g);
    assert_int_equal(run(args), 2);
    assert_non_null(strstr(out, "outside the 32x24"));
    snprintf(args, sizeof args, "pick -1 0 %s", g);
    assert_int_equal(run(args), 2);
    assert_non_null(strstr(out, "X: expected an integer"));
    snprintf(args, sizeof args, "pick 3 y %s", g);
    assert_int_equal(run(args), 2);
    assert_non_null(strstr(out, "Y: expected an integer"));
    assert_int_equal(run("pick 3"), 2);
    assert_non_null(strstr(out, "expected the pixel X Y"));
    snprintf(args, sizeof args, "pick 3 3 %s --stats", g);
    assert_int_equal(run(args), 2);
    assert_non_null(strstr(out, "cvr render's only"));
    assert_int_equal(run("pick 3 3 --grid box:3x3x3 --method raycast"), 2);
    assert_non_null(strstr(out, "needs a projection method"));
    snprintf(args, sizeof args, "pick 3 3 %s --bogus", g);
    assert_int_equal(run(args), 2);
    assert_non_null(strstr(out, "see cvr help pick"));
    snprintf(args, sizeof args, "pick 3 3 %s --max-records 0", g);
    assert_int_equal(run(args), 2);
    assert_non_null(strstr(out, "--max-records"));
    assert_int_equal(run("pick 3 3 --scene /nonexistent/scene.txt"), 2);
    assert_non_null(strstr(out, "cannot read"));
    const char *sc = tmp("pick_err.txt");
    const char *bad = "size 4 4\ntri 0 0 1 1 1 1\n";
    assert_int_equal(tu_write_file(sc, bad, strlen(bad)), 0);
    snprintf(args, sizeof args, "pick 0 0 --scene %s", sc);
    assert_int_equal(run(args), 2);
    assert_non_null(strstr(out, ":2:"));
    snprintf(args, sizeof args, "pick 4 0 --scene %s --method incoherent", sc);
    assert_int_equal(run(args), 2);
    assert_non_null(strstr(out, "unknown option '--method'"));
    snprintf(args, sizeof args, "render %s --lost-map x.exr -o %s", g, tmp("e.png"));
    assert_int_equal(run(args), 2);
    assert_non_null(strstr(out, "--lost-map F.png"));
    assert_int_equal(run("pick --help"), 0);
    assert_non_null(strstr(out, "--max-records N"));
    assert_non_null(strstr(out, "row from the top"));
    assert_int_equal(run("help pick"), 0);
    assert_int_equal(run("help render"), 0);
    assert_non_null(strstr(out, "--lost-map F.png"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_scene_lists_exactly_the_primitives),
        cmocka_unit_test(test_scene_lost_flags),
        cmocka_unit_test(test_grid_cells_in_visibility_order),
        cmocka_unit_test(test_lost_map),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
