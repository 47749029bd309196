/* test_multiblock_convert_cli.c — `cvr convert` of multi-block input (issue 31, C5 of
 * tools/cvr/cmd_convert.c): a PLOT3D multi-grid file with its Q as a .vtm (one .vts per block in
 * OUT/, every compressor, PLOT3D functions named as VTK names them) that cvr reads back as the same
 * blocks, and as PLOT3D multi-grid again (the input's bytes, XYZ and Q); --block B converts one
 * block; options that do not apply and impossible requests are refused (exit 2). */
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
#include "support/testutil.h"
TU_STARTS_THREADS; /* cvr raycast's --threads default (testutil.h T3) */

static char out[16384];

static int cli(const char *args)
{
    return tu_cli_run(args, out, sizeof out);
}

static void path_of(char *p, size_t cap, const char *name) { snprintf(p, cap, "%s/%s", tu_tmpdir(), name); }

/* warped:9x9x9 with Q (density = the scalar + 1), split along i at 3, as one PLOT3D multi-grid file */
static int setup(void **state)
{
    (void)state;
    char p_mb[700], p_mq[700];
    path_of(p_mb, sizeof p_mb, "mb.xyz");
    path_of(p_mq, sizeof p_mq, "mb.q");
    cvr_grid *g = NULL, *a = NULL, *b = NULL;
    if (cvr_grid_synthetic(NULL, "warped:9x9x9", &g)) return -1;
    size_t n = cvr_grid_num_points(g);
    double *q = calloc(5 * n, sizeof *q);
    if (!q) return -1;
    const double *s = cvr_grid_scalar_const(g);
    for (size_t p = 0; p < n; p++) q[p] = s[p] + 1.0, q[n + p] = 0.125 * (double)p, q[4 * n + p] = 2.5;
    int bad = cvr_grid_set_q(NULL, g, q, NULL) || cvr_grid_select_function(NULL, g, 100, 1.4, 1.0);
    free(q);
    const int lo0[3] = {0, 0, 0}, hi0[3] = {3, 8, 8}, lo1[3] = {3, 0, 0}, hi1[3] = {8, 8, 8};
    bad = bad || cvr_grid_extract(NULL, g, lo0, hi0, &a) || cvr_grid_extract(NULL, g, lo1, hi1, &b);
    const cvr_grid *two[2] = {a, b};
    cvr_plot3d_layout l = {0, 8, 0, 0, 1, 0, 0, 0};
    bad = bad || cvr_plot3d_write(NULL, p_mb, p_mq, two, 2, &l);
    cvr_grid_destroy(a);
    cvr_grid_destroy(b);
    cvr_grid_destroy(g);
    return bad ? -1 : 0;
}

static int teardown(void **state)
{
    (void)state;
    static const char *const files[] = {"mb.xyz", "mb.q",     "out.vtm", "z.vtm",  "w.vtm",  "back.xyz", "b2.xyz",
                                        "b2.q",   "b3.xyz",   "b3.q",    "one1.vts", "o.exr", "z.exr", "out/out_0.vts",
                                        "out/out_1.vts", "z/z_0.vts", "z/z_1.vts", "w/w_0.vts"};
    char p[700];
    for (size_t k = 0; k < sizeof files / sizeof files[0]; k++) {
        path_of(p, sizeof p, files[k]);
        unlink(p);
    }
    static const char *const dirs[] = {"out", "z", "w"};
    for (size_t k = 0; k < sizeof dirs / sizeof dirs[0]; k++) {
        path_of(p, sizeof p, dirs[k]);
        rmdir(p);
    }
    return 0;
}

static bool same_files(const char *a, const char *b)
{
    char pa[700], pb[700];
    path_of(pa, sizeof pa, a);
    path_of(pb, sizeof pb, b);
    size_t la = 0, lb = 0;
    unsigned char *x = tu_read_file(pa, &la), *y = tu_read_file(pb, &lb);
    bool same = x && y && la == lb && memcmp(x, y, la) == 0;
    free(x);
    free(y);
    return same;
}

static bool file_has(const char *name, const char *text)
{
    char p[700];
    path_of(p, sizeof p, name);
    size_t len = 0;
    char *t = (char *)tu_read_file(p, &len);
    bool has = false;
    if (t) {
        char *z = realloc(t, len + 1);
        if (z) {
            z[len] = '\0';
            t = z;
            has = strstr(t, text) != NULL; /* the XML header comes before the appended data */
        }
    }
    free(t);
    return has;
}

static void test_vtm_and_back(void **state)
{
    (void)state;
    assert_int_equal(cli("convert --xyz mb.xyz --q mb.q -o out.vtm"), 0);
    assert_non_null(strstr(out, "wrote: out.vtm (VTK multi-block, 2 blocks, one .vts each in out/)"));
    assert_true(file_has("out.vtm", "file=\"out/out_1.vts\""));
    assert_true(file_has("out/out_0.vts", "Name=\"Density\"")); /* C3 for each block */
    /* cvr reads the blocks back: their interface, and the oracle's image of the input */
    assert_int_equal(cli("info --grid-file out.vtm"), 0);
    assert_non_null(strstr(out, "blocks: 2\n"));
    assert_non_null(strstr(out, "interface: block 0 face +i <-> block 1 face -i, 81 of 81 points match (full)"));
    assert_int_equal(cli("raycast --xyz mb.xyz --q mb.q --size 24x16 --threads 1 -o o.exr"), 0);
    /* every compressor applies to each piece */
    assert_int_equal(cli("convert --xyz mb.xyz --q mb.q -o z.vtm --compress lz4"), 0);
    assert_non_null(strstr(out, "2 blocks, one .vts each in z/, lz4)"));
    assert_true(file_has("z/z_1.vts", "compressor=\"vtkLZ4DataCompressor\""));
    assert_false(file_has("out/out_1.vts", "compressor="));
    assert_int_equal(cli("raycast --grid-file z.vtm --size 24x16 --threads 1 -o z.exr"), 0);
    assert_int_equal(cli("diff o.exr z.exr --threshold 0"), 0);
    /* .vtm -> PLOT3D multi-grid: the input's XYZ bytes; PLOT3D -> PLOT3D: XYZ and Q */
    assert_int_equal(cli("convert --grid-file out.vtm -o back.xyz"), 0);
    assert_non_null(strstr(out, "wrote: back.xyz (PLOT3D multi-grid, 2 grids, float64)"));
    assert_true(same_files("mb.xyz", "back.xyz"));
    assert_int_equal(cli("convert --xyz mb.xyz --q mb.q -o b2.xyz --q-out b2.q"), 0);
    assert_true(same_files("mb.xyz", "b2.xyz"));
    assert_true(same_files("mb.q", "b2.q"));
    /* the comparison can fail: float32 reals */
    assert_int_equal(cli("convert --xyz mb.xyz --q mb.q -o b2.xyz --real-size 4"), 0);
    assert_false(same_files("mb.xyz", "b2.xyz"));
    /* a .vtm's blocks carry no Q */
    assert_int_equal(cli("convert --grid-file out.vtm -o b3.xyz --q-out b3.q"), 2);
    assert_non_null(strstr(out, "--q-out: block 0 of 2 has no Q data"));
    /* one grid as a one-block .vtm */
    assert_int_equal(cli("convert --grid warped:5x5x5 -o w.vtm"), 0);
    assert_non_null(strstr(out, "1 block, one .vts each in w/"));
}

static void test_block_and_refusals(void **state)
{
    (void)state;
    assert_int_equal(cli("convert --xyz mb.xyz --q mb.q --block 1 -o one1.vts"), 0);
    assert_non_null(strstr(out, "6 x 9 x 9 points"));
    assert_int_equal(cli("convert --grid-file out.vtm --block 0 -o one1.vts"), 0);
    assert_non_null(strstr(out, "4 x 9 x 9 points"));
    assert_int_equal(cli("convert --xyz mb.xyz --q mb.q --block 2 -o one1.vts"), 2);
    assert_non_null(strstr(out, "--block 2: the input holds 2 blocks (0..1)"));
    assert_int_equal(cli("convert --grid warped:5x5x5 --block 0 -o one1.vts"), 2);
    assert_non_null(strstr(out, "--block applies to PLOT3D files and .vtm files only"));
    assert_int_equal(cli("convert --xyz mb.xyz --q mb.q -o one1.vts"), 2);
    assert_non_null(strstr(out, "the input holds 2 blocks and a .vts one"));
    assert_int_equal(cli("convert --xyz mb.xyz --q mb.q -o z.vtm --q-out b3.q"), 2);
    assert_non_null(strstr(out, "--q-out applies to --format plot3d only"));
    assert_int_equal(cli("convert --xyz mb.xyz --q mb.q -o z.vtm --real-size 4"), 2);
    assert_non_null(strstr(out, "--real-size applies to --format plot3d only"));
    assert_int_equal(cli("convert --xyz mb.xyz --q mb.q -o b3.xyz --compress zlib"), 2);
    assert_int_equal(cli("convert --xyz mb.xyz --q mb.q -o b3.out --format vtx"), 2);
    assert_non_null(strstr(out, "expected vts, vtm or plot3d"));
    char p[700];
    path_of(p, sizeof p, "b3.xyz");
    assert_false(tu_file_exists(p));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_vtm_and_back),
        cmocka_unit_test(test_block_and_refusals),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
