/* test_multiblock_render_options.c — `cvr render`'s §4, §5 and counter options on multi-block
 * input (issue 31, MB9 of tools/cvr/cmd_render.c): --band and --band-cycle (each block's band
 * index, one transfer function), --box with --list-cells (fractions of every block's bounding
 * box), --origins, --stats and --lost-map. warped:9x9x9 with Q split along i at 3 (two blocks)
 * and along j at 2 and 5 (three uneven blocks), written as PLOT3D multi-grid files: the depth
 * methods give the one grid's PNG bytes (the order across point-matched blocks is the one
 * grid's), the counters the one grid's. */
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

static char out[16384];

static int cli(const char *fmt, ...)
{
    char args[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(args, sizeof args, fmt, ap);
    va_end(ap);
    return tu_cli_run(args, out, sizeof out);
}

static const char *const files[] = {"one.xyz", "one.q", "mb.xyz", "mb.q", "mj.xyz", "mj.q"};
static const char *const made[] = {"o.png", "m.png", "j.png", "o-000.png", "o-001.png", "o-002.png", "m-000.png",
                                   "m-001.png", "m-002.png", "ol.png", "ml.png", "n.png"};

static void tmp(char *buf, size_t n, const char *name) { snprintf(buf, n, "%s/%s", tu_tmpdir(), name); }

static int setup(void **state)
{
    (void)state;
    char p[6][700];
    for (int k = 0; k < 6; k++) tmp(p[k], sizeof p[k], files[k]);
    cvr_grid *g = tu_mb_synth_q("warped:9x9x9"), *a = NULL, *b = NULL, *j[3] = {NULL, NULL, NULL};
    if (!g) return -1;
    int bad = 0;
    const int lo0[3] = {0, 0, 0}, hi0[3] = {3, 8, 8}, lo1[3] = {3, 0, 0}, hi1[3] = {8, 8, 8};
    bad = bad || cvr_grid_extract(NULL, g, lo0, hi0, &a) || cvr_grid_extract(NULL, g, lo1, hi1, &b);
    const int jl[3][3] = {{0, 0, 0}, {0, 2, 0}, {0, 5, 0}}, jh[3][3] = {{8, 2, 8}, {8, 5, 8}, {8, 8, 8}};
    for (int k = 0; k < 3; k++) bad = bad || cvr_grid_extract(NULL, g, jl[k], jh[k], &j[k]);
    cvr_plot3d_layout l = {0, 8, 0, 0, 1, 0, 0, 0};
    const cvr_grid *two[2] = {a, b}, *three[3] = {j[0], j[1], j[2]}, *one[1] = {g};
    bad = bad || cvr_plot3d_write(NULL, p[2], p[3], two, 2, &l) || cvr_plot3d_write(NULL, p[4], p[5], three, 3, &l);
    l.multi_grid = 0;
    bad = bad || cvr_plot3d_write(NULL, p[0], p[1], one, 1, &l);
    cvr_grid_destroy(a);
    cvr_grid_destroy(b);
    for (int k = 0; k < 3; k++) cvr_grid_destroy(j[k]);
    cvr_grid_destroy(g);
    return bad ? -1 : 0;
}

static int teardown(void **state)
{
    (void)state;
    char p[700];
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) tmp(p, sizeof p, files[i]), unlink(p);
    for (size_t i = 0; i < sizeof made / sizeof made[0]; i++) tmp(p, sizeof p, made[i]), unlink(p);
    return 0;
}

static bool same_files(const char *a, const char *b)
{
    char pa[700], pb[700];
    tmp(pa, sizeof pa, a);
    tmp(pb, sizeof pb, b);
    size_t la = 0, lb = 0;
    unsigned char *x = tu_read_file(pa, &la), *y = tu_read_file(pb, &lb);
    assert_non_null(x);
    assert_non_null(y);
    bool same = la == lb && memcmp(x, y, la) == 0;
    free(x);
    free(y);
    return same;
}

/* the line of `out` that starts with `key`, into buf (empty when none) */
static const char *line_of(const char *key, char *buf, size_t n)
{
    buf[0] = 0;
    for (const char *p = out; p && *p; p = strchr(p, '\n') ? strchr(p, '\n') + 1 : NULL)
        if (!strncmp(p, key, strlen(key))) {
            const char *e = strchr(p, '\n');
            size_t len = e ? (size_t)(e - p) : strlen(p);
            if (len >= n) len = n - 1;
            memcpy(buf, p, len);
            buf[len] = 0;
            break;
        }
    return buf;
}

#define ONE "--xyz one.xyz --q one.q --size 40x32"
#define MB "--xyz mb.xyz --q mb.q --size 40x32"
#define MJ "--xyz mj.xyz --q mj.q --size 40x32"

/* §4: the band over every block gives the one grid's bytes (depth methods), cycled too */
static void test_band(void **state)
{
    (void)state;
    static const char *const methods[] = {"faces-depth", "splat", "incoherent"};
    for (int m = 0; m < 3; m++) {
        assert_int_equal(cli("render --method %s " ONE " --band 0.4,0.15 -o o.png", methods[m]), 0);
        assert_int_equal(cli("render --method %s " MB " --band 0.4,0.15 --threads 2 -o m.png", methods[m]), 0);
        assert_non_null(strstr(out, "of 512 cells (2 blocks)"));
        if (!same_files("o.png", "m.png")) fail_msg("--band, %s: the two blocks differ from the one grid", methods[m]);
        assert_int_equal(cli("render --method %s " MJ " --band 0.4,0.15,1,0.5,0,2 -o j.png", methods[m]), 0);
        assert_int_equal(cli("render --method %s " ONE " --band 0.4,0.15,1,0.5,0,2 -o o.png", methods[m]), 0);
        if (!same_files("o.png", "j.png")) fail_msg("--band, %s: the three blocks differ from the one grid", methods[m]);
    }
    /* the comparison can fail: another centre */
    assert_int_equal(cli("render --method incoherent " MB " --band 0.6,0.15 -o m.png"), 0);
    assert_false(same_files("o.png", "m.png"));
    /* --band-cycle: every frame the one grid's */
    assert_int_equal(cli("render --method incoherent " ONE " --band 0.2,0.1 --band-cycle 3 -o o.png"), 0);
    assert_int_equal(cli("render --method incoherent " MJ " --band 0.2,0.1 --band-cycle 3 --timings -o m.png"), 0);
    assert_non_null(strstr(out, "band index: 512 cells of 3 blocks"));
    assert_non_null(strstr(out, "band 2: centre 0.8667"));
    assert_non_null(strstr(out, ", render "));
    assert_true(same_files("o-000.png", "m-000.png"));
    assert_true(same_files("o-001.png", "m-001.png"));
    assert_true(same_files("o-002.png", "m-002.png"));
    assert_false(same_files("m-000.png", "m-001.png"));
    /* --stats does not apply to a band's frames: refused, never ignored (one grid and blocks alike) */
    assert_int_equal(cli("render --method incoherent " ONE " --band 0.4,0.15 --stats -o o.png"), 2);
    assert_non_null(strstr(out, "--stats is not available with --band"));
    assert_int_equal(cli("render --method incoherent " MB " --band 0.4,0.15 --stats -o m.png"), 2);
}

/* §5: the box over every block's bounding box: the one grid's cells and bytes; with --band */
static void test_box(void **state)
{
    (void)state;
    char a[512], b[512];
    assert_int_equal(cli("render --method faces-depth " ONE " --box 0.2,0,0.1,0.8,1,0.9 --list-cells 2 -o o.png"), 0);
    line_of("restrict:", a, sizeof a);
    char ca[512], cb[512], want[600];
    line_of("cell ", ca, sizeof ca);
    assert_int_equal(cli("render --method faces-depth " MB " --box 0.2,0,0.1,0.8,1,0.9 --list-cells 2 -o m.png"), 0);
    line_of("restrict:", b, sizeof b);
    assert_true(a[0] && b[0] && ca[0]);
    assert_int_equal(strncmp(a, b, strlen(a)), 0); /* the same box and count, then " (2 blocks)" */
    assert_string_equal(b + strlen(a), " (2 blocks)");
    snprintf(want, sizeof want, "block 0 %s", ca); /* the same first cell, its block named */
    assert_string_equal(line_of("block 0 cell", cb, sizeof cb), want);
    assert_non_null(strstr(out, " more)\n"));
    assert_true(same_files("o.png", "m.png"));
    /* the cells of block 1 are listed with theirs (computational indices of the block) */
    assert_int_equal(cli("render --method incoherent " MB " --box 0.7,0,0,1,1,1 --list-cells 1 -o m.png"), 0);
    assert_non_null(strstr(out, "\nblock 1 cell "));
    assert_null(strstr(out, "\nblock 0 cell "));
    /* box and band: the cells of both */
    assert_int_equal(cli("render --method incoherent " ONE " --box 0,0,0,0.6,1,1 --band 0.5,0.2 -o o.png"), 0);
    assert_int_equal(cli("render --method incoherent " MJ " --box 0,0,0,0.6,1,1 --band 0.5,0.2 -o m.png"), 0);
    assert_true(same_files("o.png", "m.png"));
    assert_int_equal(cli("render --method incoherent " MJ " --band 0.5,0.2 -o n.png"), 0);
    assert_false(same_files("n.png", "m.png")); /* the box acted */
    /* --origins: the points over the image */
    assert_int_equal(cli("render --method splat " MB " --box 0,0,0,0.5,1,1 --origins -o m.png"), 0);
    assert_int_equal(cli("render --method splat " MB " --box 0,0,0,0.5,1,1 -o n.png"), 0);
    assert_false(same_files("n.png", "m.png"));
    assert_int_equal(cli("render --method splat " ONE " --box 0,0,0,0.5,1,1 --origins -o o.png"), 0);
    assert_true(same_files("o.png", "m.png"));
    /* depthless: each face shared by two drawn cells once (MBO8), the box's edge faces by the cell drawn */
    assert_int_equal(cli("render --method depthless " ONE " --box 0,0,0,0.7,1,1 --band 0.3,0.2 -o o.png"), 0);
    assert_int_equal(cli("render --method depthless " MB " --box 0,0,0,0.7,1,1 --band 0.3,0.2 -o m.png"), 0);
    assert_true(same_files("o.png", "m.png"));
    /* still refused with the oracle, as for one grid */
    assert_int_equal(cli("render --method raycast " MB " --box 0,0,0,1,1,1 -o n.exr"), 2);
}

/* --stats and --lost-map: the whole draw's counters, the one grid's, and a blocks line */
static void test_stats(void **state)
{
    (void)state;
    char a[512], b[512], c[512], d[512];
    assert_int_equal(cli("render --method faces-depth " ONE " --stats --lost-map ol.png -o o.png"), 0);
    line_of("stats:", a, sizeof a);
    line_of("cells:", c, sizeof c);
    char lw[512];
    line_of("wrote: ol.png", lw, sizeof lw);
    assert_int_equal(cli("render --method faces-depth " MB " --stats --lost-map ml.png --threads 2 -o m.png"), 0);
    line_of("stats:", b, sizeof b);
    line_of("cells:", d, sizeof d);
    assert_true(a[0] != 0);
    assert_string_equal(a, b);
    assert_string_equal(c, d);
    assert_non_null(strstr(out, "\nblocks: 2  runs "));
    assert_non_null(strstr(out, "  components 1  sort "));
    assert_true(same_files("o.png", "m.png")); /* --stats draws both buffers: the u8 bytes unchanged (L2) */
    assert_true(same_files("ol.png", "ml.png"));
    char lm[512];
    line_of("wrote: ml.png", lm, sizeof lm);
    assert_string_equal(lw + strlen("wrote: ol.png"), lm + strlen("wrote: ml.png"));
    assert_null(strstr(lw, " 0 lost in all")); /* a map with something in it */
    /* lost needs both buffers: multipass into f32 alone says n/a, and --lost-map is refused */
    assert_int_equal(cli("render --method incoherent --blend multipass --framebuffer f32 " MB " --stats -o n.exr"), 0);
    assert_non_null(strstr(out, "lost n/a"));
    assert_int_equal(cli("render --method incoherent --blend multipass --framebuffer f32 " MB " --lost-map ml.png -o n.exr"),
                     2);
    assert_non_null(strstr(out, "rule B7"));
    char p[700];
    tmp(p, sizeof p, "n.exr");
    unlink(p);
    /* with a selection the skipped cells count: the cells line can differ from every cell's */
    assert_int_equal(cli("render --method faces-depth " MB " --stats --box 0,0,0,0.5,1,1 -o m.png"), 0);
    line_of("cells:", b, sizeof b);
    assert_string_not_equal(b, d);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_band),
        cmocka_unit_test(test_box),
        cmocka_unit_test(test_stats),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
