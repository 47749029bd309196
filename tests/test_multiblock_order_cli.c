/* test_multiblock_order_cli.c — `cvr order` on a multi-block input (issue 31): a PLOT3D
 * multi-grid file and a .vtm of a grid split into point-matched blocks are ordered as one (the
 * union order), --verify rays checks the pairs across blocks (as many pairs as the unsplit grid
 * has, no violation on a split box) and names cells block:cell, --verify faces checks the faces
 * inside the blocks, --json, --block B orders one block, and --block out of range or on a
 * synthetic grid is refused. */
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
#include "support/mb_split.h"
#include "support/testutil.h"

static char out[16384];

static int run(const char *args)
{
    static char cmd[4096];
    snprintf(cmd, sizeof cmd, "%s order %s 2>&1", tu_cli(), args);
    return tu_run(cmd, out, sizeof out);
}

static double field(const char *key)
{
    const char *p = strstr(out, key);
    if (!p) fail_msg("no '%s' in: %s", key, out);
    return strtod(p + strlen(key), NULL);
}

/* The synthetic grid spec with a Q file's density (q0 = scalar + 1), split along i at cuts into
 * a PLOT3D multi-grid file xyz/q; the unsplit grid into one/oneq. */
static void write_split(const char *spec, const int *cuts, int ncut, const char *xyz, const char *q, const char *one,
                        const char *oneq)
{
    cvr_grid *g = tu_mb_synth_q(spec);
    assert_non_null(g);
    int d[3];
    cvr_grid_dims(g, &d[0], &d[1], &d[2]);
    cvr_grid *parts[8];
    int start = 0;
    for (int c = 0; c <= ncut; c++) {
        int lo[3] = {start, 0, 0}, hi[3] = {c < ncut ? cuts[c] : d[0] - 1, d[1] - 1, d[2] - 1};
        assert_int_equal(cvr_grid_extract(NULL, g, lo, hi, &parts[c]), CVR_OK);
        start = hi[0];
    }
    cvr_plot3d_layout lay = {1, 8, 1, 1, 1, 0, 0, 0};
    assert_int_equal(cvr_plot3d_write(NULL, xyz, q, (const cvr_grid *const *)parts, ncut + 1, &lay), CVR_OK);
    const cvr_grid *single[1] = {g};
    lay.multi_grid = 0;
    if (one) assert_int_equal(cvr_plot3d_write(NULL, one, oneq, single, 1, &lay), CVR_OK);
    for (int c = 0; c <= ncut; c++) cvr_grid_destroy(parts[c]);
    cvr_grid_destroy(g);
}

static void test_plot3d_union(void **state)
{
    (void)state;
    char xyz[600], q[600], one[600], oneq[600], args[3000];
    snprintf(xyz, sizeof xyz, "%s/mb.xyz", tu_tmpdir());
    snprintf(q, sizeof q, "%s/mb.q", tu_tmpdir());
    snprintf(one, sizeof one, "%s/one.xyz", tu_tmpdir());
    snprintf(oneq, sizeof oneq, "%s/one.q", tu_tmpdir());
    static const int cuts[] = {2, 4};
    write_split("box:7x4x3", cuts, 2, xyz, q, one, oneq);
    /* the union order of a split box: every cell, no violation on the rays, the unsplit grid's pairs */
    snprintf(args, sizeof args, "--xyz %s --q %s --size 40x40 --verify rays", one, oneq);
    assert_int_equal(run(args), 0);
    double pairs1 = field("\npairs_checked: ");
    snprintf(args, sizeof args, "--xyz %s --q %s --size 40x40 --verify rays", xyz, q);
    int rc = run(args);
    print_message("%s", out);
    assert_int_equal(rc, 0);
    assert_non_null(strstr(out, "(3 blocks, 36 cells)\n"));
    assert_non_null(strstr(out, "union of the blocks"));
    assert_non_null(strstr(out, "\ncells: 36\n"));
    assert_non_null(strstr(out, "through every block"));
    assert_true(field("\npairs_checked: ") == pairs1 && pairs1 > 100);
    assert_true(field("\nviolations: ") == 0.0);
    /* faces inside the blocks: 2x3x2, 2x3x2, 2x3x2 cells: 3 x (1*3*2 + 2*2*2 + 2*3*1) = 60 */
    snprintf(args, sizeof args, "--xyz %s --q %s --verify faces", xyz, q);
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out, "faces inside each block"));
    assert_true(field("\nfaces_checked: ") == 60.0);
    snprintf(args, sizeof args, "--xyz %s --q %s --size 32x32 --verify rays --json", xyz, q);
    assert_int_equal(run(args), 0);
    assert_true(out[0] == '{');
    assert_non_null(strstr(out, "\"blocks\": 3, \"block_dims\": [[3, 4, 3], [3, 4, 3], [3, 4, 3]], \"grid_cells\": 36"));
    assert_non_null(strstr(out, "\"verify\": \"rays\""));
    /* --block B: that block alone, as one grid */
    snprintf(args, sizeof args, "--xyz %s --q %s --block 1 --verify", xyz, q);
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out, "(3x4x3 points, 12 cells)\n"));
    assert_non_null(strstr(out, "\nblock: 1 of 3\n"));
    assert_non_null(strstr(out, "\ncells: 12\n"));
    snprintf(args, sizeof args, "--xyz %s --q %s --block 3", xyz, q);
    assert_int_equal(run(args), 2);
    assert_non_null(strstr(out, "--block 3: the input has 3 blocks (0..2)"));
    snprintf(args, sizeof args, "--xyz %s --q %s --block 0", one, oneq); /* a one-grid file is its block 0 */
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out, "\ncells: 36\n"));
    snprintf(args, sizeof args, "--xyz %s --q %s --block 1", one, oneq);
    assert_int_equal(run(args), 2);
    assert_non_null(strstr(out, "has 1 block (0..0)"));
    unlink(xyz);
    unlink(q);
    unlink(one);
    unlink(oneq);
}

/* The centroid order of a warped grid split in three violates on the rays: exit 1, the example
 * named block:cell within range. */
static void test_violation_named_by_block(void **state)
{
    (void)state;
    char xyz[600], q[600], args[2000];
    snprintf(xyz, sizeof xyz, "%s/w.xyz", tu_tmpdir());
    snprintf(q, sizeof q, "%s/w.q", tu_tmpdir());
    static const int cuts[] = {3, 6};
    write_split("warped:9x9x9", cuts, 2, xyz, q, NULL, NULL);
    snprintf(args, sizeof args, "--xyz %s --q %s --order centroid --azimuth 10 --elevation 60 --size 64x64 --verify rays",
             xyz, q);
    int rc = run(args);
    print_message("%s", out);
    assert_int_equal(rc, 1);
    assert_true(field("\nviolations: ") > 0.0);
    const char *ex = strstr(out, "example: cell ");
    assert_non_null(ex);
    int b0, b1;
    unsigned c0, c1;
    assert_int_equal(sscanf(ex, "example: cell %d:%u (nearer) drawn before cell %d:%u", &b0, &c0, &b1, &c1), 4);
    assert_true(b0 >= 0 && b0 < 3 && b1 >= 0 && b1 < 3);
    assert_true(c0 < 3 * 8 * 8 && c1 < 3 * 8 * 8); /* each block has 3 x 8 x 8 cells */
    unlink(xyz);
    unlink(q);
}

static void test_vtm_and_refusals(void **state)
{
    (void)state;
    char dir[600], path[700], vtm[700], args[2000];
    snprintf(dir, sizeof dir, "%s/v", tu_tmpdir());
    assert_int_equal(mkdir(dir, 0755), 0);
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, "ogrid:9x9x4", &g), CVR_OK);
    int lo[2][3] = {{0, 0, 0}, {4, 0, 0}}, hi[2][3] = {{4, 8, 3}, {8, 8, 3}};
    for (int b = 0; b < 2; b++) {
        cvr_grid *p = NULL;
        assert_int_equal(cvr_grid_extract(NULL, g, lo[b], hi[b], &p), CVR_OK);
        snprintf(path, sizeof path, "%s/b%d.vts", dir, b);
        assert_int_equal(cvr_vts_write(NULL, path, p, NULL), CVR_OK);
        cvr_grid_destroy(p);
    }
    snprintf(vtm, sizeof vtm, "%s/all.vtm", dir);
    const char *text = "<?xml version=\"1.0\"?>\n"
                       "<VTKFile type=\"vtkMultiBlockDataSet\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
                       "  <vtkMultiBlockDataSet>\n"
                       "    <DataSet index=\"0\" file=\"b0.vts\"/>\n"
                       "    <DataSet index=\"1\" file=\"b1.vts\"/>\n"
                       "  </vtkMultiBlockDataSet>\n"
                       "</VTKFile>\n";
    assert_int_equal(tu_write_file(vtm, text, strlen(text)), 0);
    snprintf(args, sizeof args, "--grid-file %s --size 32x32 --verify rays", vtm);
    int rc = run(args);
    print_message("%s", out);
    assert_true(rc == 0 || rc == 1);
    assert_non_null(strstr(out, "(2 blocks, 192 cells)\n"));
    assert_non_null(strstr(out, "\ncells: 192\n"));
    snprintf(args, sizeof args, "--grid-file %s --block 1", vtm);
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out, "(5x9x4 points, 96 cells)\n"));
    snprintf(args, sizeof args, "--grid-file %s --block 0 --json", vtm);
    assert_int_equal(run(args), 0);
    assert_non_null(strstr(out, "\"block\": 0, \"blocks\": 2, \"dims\": [5, 9, 4]"));
    /* --block on a synthetic grid or a single VTK file does not apply */
    assert_int_equal(run("--grid box:3x3x3 --block 0"), 2);
    assert_non_null(strstr(out, "--block applies to PLOT3D files and .vtm"));
    snprintf(args, sizeof args, "--grid-file %s/b0.vts --block 0", dir);
    assert_int_equal(run(args), 2);
    assert_non_null(strstr(out, "not to a single VTK file"));
    for (int b = 0; b < 2; b++) {
        snprintf(path, sizeof path, "%s/b%d.vts", dir, b);
        unlink(path);
    }
    unlink(vtm);
    rmdir(dir);
    cvr_grid_destroy(g);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_plot3d_union),
        cmocka_unit_test(test_violation_named_by_block),
        cmocka_unit_test(test_vtm_and_refusals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
