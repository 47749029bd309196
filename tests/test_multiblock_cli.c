/* test_multiblock_cli.c — the command line on multi-block input (issue 31, MB7-MB8): `cvr info`
 * lists the blocks, interfaces and overlapping boxes of a PLOT3D multi-grid file (no --block) and
 * of a .vtm, --block B still describes one grid; `cvr raycast` renders every block, the image
 * equal to the single grid's; `cvr render` draws every block (MB8: the one grid's bytes for a
 * plane cut), its --box and --stats refused with the oracle as for one grid; order and study read every block,
 * and convert refuses a .vts of several blocks (the rest of convert:
 * tests/test_multiblock_convert_cli.c). */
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
static char p_mb[600], p_mq[600], p_one[600], p_oq[600], p_vtm[600], p_a[600], p_b[600];

static int cli(const char *args)
{
    /* run in the temporary folder (the files are named as the .vtm names them) */
    return tu_cli_run(args, out, sizeof out);
}

/* warped:9x9x9 with Q (density = the scalar + 1), whole and split along i at 3 */
static int setup(void **state)
{
    (void)state;
    const char *d = tu_tmpdir();
    snprintf(p_mb, sizeof p_mb, "%s/mb.xyz", d);
    snprintf(p_mq, sizeof p_mq, "%s/mb.q", d);
    snprintf(p_one, sizeof p_one, "%s/one.xyz", d);
    snprintf(p_oq, sizeof p_oq, "%s/one.q", d);
    snprintf(p_vtm, sizeof p_vtm, "%s/mb.vtm", d);
    snprintf(p_a, sizeof p_a, "%s/a.vts", d);
    snprintf(p_b, sizeof p_b, "%s/b.vts", d);
    cvr_grid *g = tu_mb_synth_q("warped:9x9x9"), *a = NULL, *b = NULL;
    if (!g) return -1;
    int bad = 0;
    const int lo0[3] = {0, 0, 0}, hi0[3] = {3, 8, 8}, lo1[3] = {3, 0, 0}, hi1[3] = {8, 8, 8};
    bad = bad || cvr_grid_extract(NULL, g, lo0, hi0, &a) || cvr_grid_extract(NULL, g, lo1, hi1, &b);
    const cvr_grid *two[2] = {a, b}, *one[1] = {g};
    cvr_plot3d_layout l = {0, 8, 0, 0, 1, 0, 0, 0};
    bad = bad || cvr_plot3d_write(NULL, p_mb, p_mq, two, 2, &l);
    l.multi_grid = 0;
    bad = bad || cvr_plot3d_write(NULL, p_one, p_oq, one, 1, &l);
    bad = bad || cvr_vts_write(NULL, p_a, a, NULL) || cvr_vts_write(NULL, p_b, b, NULL);
    const char *vtm = "<?xml version=\"1.0\"?>\n<VTKFile type=\"vtkMultiBlockDataSet\" version=\"1.0\">\n"
                      "<vtkMultiBlockDataSet>\n<DataSet index=\"0\" file=\"a.vts\"/>\n"
                      "<DataSet index=\"1\" file=\"b.vts\"/>\n</vtkMultiBlockDataSet>\n</VTKFile>\n";
    bad = bad || tu_write_file(p_vtm, vtm, strlen(vtm));
    cvr_grid_destroy(a);
    cvr_grid_destroy(b);
    cvr_grid_destroy(g);
    return bad ? -1 : 0;
}

static int teardown(void **state)
{
    (void)state;
    const char *const f[] = {p_mb, p_mq, p_one, p_oq, p_vtm, p_a, p_b};
    for (size_t i = 0; i < sizeof f / sizeof f[0]; i++) unlink(f[i]);
    static const char *const made[] = {"m.exr", "s.exr", "v.exr", "w.exr", "r.png", "x.vts", "o.png", "v.png",
                                       "rm.exr", "rv.exr", "f.exr", "g.exr"};
    for (size_t i = 0; i < sizeof made / sizeof made[0]; i++) {
        char p[700];
        snprintf(p, sizeof p, "%s/%s", tu_tmpdir(), made[i]);
        unlink(p);
    }
    return 0;
}

static void test_info(void **state)
{
    (void)state;
    assert_int_equal(cli("info --xyz mb.xyz --q mb.q"), 0);
    assert_non_null(strstr(out, "blocks: 2\n"));
    assert_non_null(strstr(out, "cells: 512\n"));
    assert_non_null(strstr(out, "block 0: 4 x 9 x 9, 192 cells"));
    assert_non_null(strstr(out, "block 1: 6 x 9 x 9, 320 cells"));
    assert_non_null(strstr(out, "interface: block 0 face +i <-> block 1 face -i, 81 of 81 points match (full)"));
    assert_non_null(strstr(out, "scalar: density 1 .. 2\n"));
    assert_int_equal(cli("info --grid-file mb.vtm --json"), 0);
    assert_non_null(strstr(out, "\"blocks\": 2"));
    assert_non_null(strstr(out, "\"face_a\": \"+i\", \"block_b\": 1, \"face_b\": \"-i\""));
    assert_non_null(strstr(out, "\"full\": true"));
    /* --block B: one grid, as before */
    assert_int_equal(cli("info --xyz mb.xyz --q mb.q --block 1"), 0);
    assert_non_null(strstr(out, "2 grid(s), block 1\n"));
    assert_non_null(strstr(out, "dimensions: 6 x 9 x 9\n"));
    assert_null(strstr(out, "blocks:"));
    /* a single-grid file: no block list */
    assert_int_equal(cli("info --xyz one.xyz --q one.q"), 0);
    assert_non_null(strstr(out, "1 grid(s), block 0\n"));
    assert_null(strstr(out, "blocks:"));
}

static void test_raycast_and_refusals(void **state)
{
    (void)state;
    assert_int_equal(cli("raycast --xyz mb.xyz --q mb.q --size 40x32 --threads 2 -o m.exr"), 0);
    assert_int_equal(cli("raycast --xyz one.xyz --q one.q --size 40x32 --threads 2 -o s.exr"), 0);
    assert_int_equal(cli("raycast --grid-file mb.vtm --size 40x32 --threads 1 -o v.exr"), 0);
    assert_int_equal(cli("diff m.exr s.exr --threshold 1e-6"), 0);
    assert_int_equal(cli("diff v.exr s.exr --threshold 1e-6"), 0);
    /* the comparison can fail: another view differs */
    assert_int_equal(cli("raycast --xyz one.xyz --q one.q --size 40x32 --azimuth 80 -o w.exr"), 0);
    assert_int_equal(cli("diff m.exr w.exr --threshold 1e-6"), 1);
    /* render's --box, --band, --stats ... act on multi-block input (MB9 of cmd_render.c,
     * tests/test_multiblock_render_options.c); with the oracle they are refused as for one grid */
    assert_int_equal(cli("render --method raycast --xyz mb.xyz --q mb.q --size 16x16 --box 0,0,0,1,1,1 -o r.png"), 2);
    assert_non_null(strstr(out, "--box and --origins need a projection method"));
    assert_int_equal(cli("render --method raycast --grid-file mb.vtm --size 16x16 --stats -o r.png"), 2);
    assert_non_null(strstr(out, "--stats applies to --method"));
    /* cvr order reads every block now (one order across blocks; tests/test_multiblock_order_cli.c) */
    assert_int_equal(cli("order --xyz mb.xyz --q mb.q"), 0);
    assert_non_null(strstr(out, "blocks"));
    assert_int_equal(cli("convert --xyz mb.xyz --q mb.q -o x.vts"), 2);
    assert_non_null(strstr(out, "the input holds 2 blocks and a .vts one")); /* C5: a .vtm or --block B */
    /* a study reads every block (TG1 of src/study/study_render.c; tests/test_multiblock_study.c) */
    assert_int_equal(cli("study methods --xyz mb.xyz --q mb.q --views 1 --size 16x16 --methods depthless --blends linear "
                         "--framebuffers u8 --threads 1 --jobs 1 -o st"), 0);
    assert_non_null(strstr(out, "1 ok, 0 with a reason"));
    char p[700];
    snprintf(p, sizeof p, "%s/r.png", tu_tmpdir());
    assert_false(tu_file_exists(p));
}

/* MB8: `cvr render` over every block: the two-block PLOT3D file and the .vtm of the same blocks
 * give the one grid's PNG bytes (a cut the view's depth order crosses as a plane: the blocks are
 * drawn back to front, src/methods/renderer_multiblock.c); the oracle's EXR is the one grid's
 * (to 1e-6); --compare and --float-out act. */
static bool same_files(const char *a, const char *b)
{
    char pa[700], pb[700];
    snprintf(pa, sizeof pa, "%s/%s", tu_tmpdir(), a);
    snprintf(pb, sizeof pb, "%s/%s", tu_tmpdir(), b);
    size_t la = 0, lb = 0;
    unsigned char *x = tu_read_file(pa, &la), *y = tu_read_file(pb, &lb);
    assert_non_null(x);
    assert_non_null(y);
    bool same = la == lb && memcmp(x, y, la) == 0;
    free(x);
    free(y);
    return same;
}

static void test_render(void **state)
{
    (void)state;
    assert_int_equal(cli("render --method incoherent --xyz one.xyz --q one.q --size 40x32 -o o.png"), 0);
    assert_int_equal(cli("render --method incoherent --xyz mb.xyz --q mb.q --size 40x32 --threads 2 -o r.png"), 0);
    assert_non_null(strstr(out, "wrote: r.png (40x32, incoherent, 2 blocks, u8 buffer)"));
    assert_true(same_files("o.png", "r.png"));
    assert_int_equal(cli("render --method incoherent --grid-file mb.vtm --size 40x32 --threads 1 -o v.png"), 0);
    assert_true(same_files("o.png", "v.png"));
    /* the comparison can fail: another view */
    assert_int_equal(cli("render --method incoherent --xyz mb.xyz --q mb.q --size 40x32 --azimuth 80 -o v.png"), 0);
    assert_false(same_files("o.png", "v.png"));
    /* every method and blend goes through; exact into f32 with --float-out's twin refused as for one grid */
    assert_int_equal(cli("render --method tetra --blend multipass --xyz mb.xyz --q mb.q --size 40x32 -o v.png"), 0);
    assert_int_equal(cli("render --method faces-depth --blend exact --grid-file mb.vtm --size 40x32 -o f.exr"), 0);
    assert_int_equal(cli("render --method faces-depth --blend exact --xyz one.xyz --q one.q --size 40x32 -o g.exr"), 0);
    assert_int_equal(cli("diff f.exr g.exr --threshold 0"), 0);
    assert_int_equal(cli("render --method depthless --blend exact --grid-file mb.vtm --size 40x32 -o f.exr"), 2);
    /* the oracle through render, against raycast's single grid; --compare acts */
    assert_int_equal(cli("raycast --xyz one.xyz --q one.q --size 40x32 -o rv.exr"), 0);
    assert_int_equal(cli("render --method raycast --xyz mb.xyz --q mb.q --size 40x32 -o rm.exr"), 0);
    assert_non_null(strstr(out, "raycast, 2 blocks, f32 image"));
    assert_int_equal(cli("diff rm.exr rv.exr --threshold 1e-6"), 0);
    assert_int_equal(cli("render --method splat --framebuffer f32 --xyz mb.xyz --q mb.q --size 40x32 -o f.exr "
                         "--compare rv.exr"), 0);
    assert_non_null(strstr(out, "rmse"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_info),
        cmocka_unit_test(test_raycast_and_refusals),
        cmocka_unit_test(test_render),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
