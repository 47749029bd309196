/* test_multiblock_convert.c — writing multi-block grids (issue 31; VW1-VW4 of
 * src/grid/vtm_write.c): a PLOT3D multi-grid file -> .vtm (one .vts per block, every compressor)
 * -> cvr's .vtm reader gives every block's points, scalar and IBLANK bit for bit, and -> PLOT3D
 * multi-grid again gives the input's bytes; the .vtm names its pieces relatively, as ParaView
 * lays them out; bad names, a file where the folder goes, bad option counts and a Q file without
 * Q are refused with the file named. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "cvr.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "support/testutil.h"

static char p_xyz[600], p_q[600];

static void path_of(char *out, size_t cap, const char *name) { snprintf(out, cap, "%s/%s", tu_tmpdir(), name); }

/* warped:9x11x7 with Q (density = the scalar + 1) and a blanked point, split into 3 blocks
 * (uneven, along i and k), written as one PLOT3D multi-grid XYZ (IBLANK) and Q file */
static int setup(void **state)
{
    (void)state;
    path_of(p_xyz, sizeof p_xyz, "mb.xyz");
    path_of(p_q, sizeof p_q, "mb.q");
    cvr_grid *g = NULL, *b[3] = {NULL, NULL, NULL};
    if (cvr_grid_synthetic(NULL, "warped:9x11x7", &g)) return -1;
    size_t n = cvr_grid_num_points(g);
    double *q = calloc(5 * n, sizeof *q);
    int32_t *ib = NULL;
    if (!q || cvr_grid_enable_iblank(NULL, g, &ib)) return -1;
    const double *s = cvr_grid_scalar_const(g);
    for (size_t p = 0; p < n; p++) {
        q[p] = s[p] + 1.0;
        q[n + p] = 0.25 * (double)p, q[2 * n + p] = -0.5, q[3 * n + p] = 1.0 / 3.0, q[4 * n + p] = 2.5;
        ib[p] = p == 40 ? 0 : 1;
    }
    int bad = cvr_grid_set_q(NULL, g, q, NULL) || cvr_grid_select_function(NULL, g, 100, 1.4, 1.0);
    free(q);
    const int lo[3][3] = {{0, 0, 0}, {3, 0, 0}, {3, 0, 4}}, hi[3][3] = {{3, 10, 6}, {8, 10, 4}, {8, 10, 6}};
    for (int k = 0; k < 3; k++) bad = bad || cvr_grid_extract(NULL, g, lo[k], hi[k], &b[k]);
    const cvr_grid *three[3] = {b[0], b[1], b[2]};
    cvr_plot3d_layout l = {0, 8, 0, 1, 1, 0, 0, 0};
    bad = bad || cvr_plot3d_write(NULL, p_xyz, p_q, three, 3, &l);
    for (int k = 0; k < 3; k++) cvr_grid_destroy(b[k]);
    cvr_grid_destroy(g);
    return bad ? -1 : 0;
}

static void remove_vtm(const char *name, const char *folder, int nb)
{
    char p[800];
    for (int b = 0; b < nb; b++) {
        snprintf(p, sizeof p, "%s/%s/%s_%d.vts", tu_tmpdir(), folder, folder, b);
        unlink(p);
    }
    snprintf(p, sizeof p, "%s/%s", tu_tmpdir(), folder);
    rmdir(p);
    path_of(p, sizeof p, name);
    unlink(p);
}

static int teardown(void **state)
{
    (void)state;
    unlink(p_xyz);
    unlink(p_q);
    return 0;
}

static int same_bytes(const char *a, const char *b)
{
    size_t la = 0, lb = 0;
    unsigned char *x = tu_read_file(a, &la), *y = tu_read_file(b, &lb);
    int same = x && y && la == lb && memcmp(x, y, la) == 0;
    free(x);
    free(y);
    return same;
}

/* every block's dimensions, points, scalar and IBLANK, bit for bit */
static void assert_same_blocks(const cvr_multiblock *a, const cvr_multiblock *b)
{
    assert_int_equal(cvr_multiblock_num_blocks(a), cvr_multiblock_num_blocks(b));
    for (int k = 0; k < cvr_multiblock_num_blocks(a); k++) {
        const cvr_grid *x = cvr_multiblock_block(a, k), *y = cvr_multiblock_block(b, k);
        int d[2][3];
        cvr_grid_dims(x, &d[0][0], &d[0][1], &d[0][2]);
        cvr_grid_dims(y, &d[1][0], &d[1][1], &d[1][2]);
        assert_memory_equal(d[0], d[1], sizeof d[0]);
        size_t n = cvr_grid_num_points(x);
        assert_memory_equal(cvr_grid_xyz_const(x), cvr_grid_xyz_const(y), 3 * n * sizeof(double));
        assert_memory_equal(cvr_grid_scalar_const(x), cvr_grid_scalar_const(y), n * sizeof(double));
        assert_non_null(cvr_grid_iblank(x));
        assert_non_null(cvr_grid_iblank(y));
        assert_memory_equal(cvr_grid_iblank(x), cvr_grid_iblank(y), n * sizeof(int32_t));
    }
}

static void test_round_trips(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_multiblock *mb = NULL, *back = NULL;
    assert_int_equal(cvr_multiblock_load_plot3d(ctx, p_xyz, p_q, NULL, &mb, NULL, NULL), CVR_OK);
    assert_int_equal(cvr_multiblock_num_blocks(mb), 3);
    char vtm[700], x2[700], q2[700], x3[700];
    path_of(vtm, sizeof vtm, "out.vtm");
    path_of(x2, sizeof x2, "back.xyz");
    path_of(q2, sizeof q2, "back.q");
    path_of(x3, sizeof x3, "again.xyz");
    const cvr_plot3d_layout l = {0, 8, 0, 1, 1, 0, 0, 0};
    /* PLOT3D -> PLOT3D: the same bytes, XYZ and Q */
    assert_int_equal(cvr_multiblock_write_plot3d(ctx, x2, q2, mb, &l), CVR_OK);
    assert_true(same_bytes(p_xyz, x2));
    assert_true(same_bytes(p_q, q2));
    for (int comp = 0; comp < 4; comp++) {
        cvr_vts_write_opts o = CVR_VTS_WRITE_OPTS_INIT;
        o.compress = comp;
        assert_int_equal(cvr_vtm_write(ctx, vtm, mb, &o, 1), CVR_OK);
        /* VW2: relative names, ParaView's layout */
        size_t len = 0;
        char *text = (char *)tu_read_file(vtm, &len);
        assert_non_null(text);
        assert_non_null(strstr(text, "<DataSet index=\"0\" name=\"Block 0\" file=\"out/out_0.vts\"/>"));
        assert_non_null(strstr(text, "file=\"out/out_2.vts\""));
        free(text);
        char piece[800];
        snprintf(piece, sizeof piece, "%s/out/out_1.vts", tu_tmpdir());
        text = (char *)tu_read_file(piece, &len);
        assert_non_null(text);
        assert_true((strstr(text, "compressor=") != NULL) == (comp != 0));
        free(text);
        /* cvr's reader gives the blocks back */
        assert_int_equal(cvr_multiblock_load_vtm(ctx, vtm, NULL, &back), CVR_OK);
        assert_same_blocks(mb, back);
        /* .vtm -> PLOT3D multi-grid: the input's XYZ bytes (the .vts pieces carry no Q) */
        assert_int_equal(cvr_multiblock_write_plot3d(ctx, x3, NULL, back, &l), CVR_OK);
        assert_true(same_bytes(p_xyz, x3));
        /* and a Q file needs Q: refused, naming the block */
        assert_int_equal(cvr_multiblock_write_plot3d(ctx, x3, q2, back, &l), CVR_ERR_STATE);
        assert_non_null(strstr(cvr_ctx_errmsg(ctx), "block 0 of 3 has no Q data"));
        cvr_multiblock_destroy(back);
        back = NULL;
    }
    /* the comparison can fail: float32 reals differ from the input's bytes */
    cvr_plot3d_layout l4 = l;
    l4.real_size = 4;
    assert_int_equal(cvr_multiblock_write_plot3d(ctx, x3, NULL, mb, &l4), CVR_OK);
    assert_false(same_bytes(p_xyz, x3));
    /* per-block options: block 1 with float64 points */
    cvr_vts_write_opts po[3] = {CVR_VTS_WRITE_OPTS_INIT, CVR_VTS_WRITE_OPTS_INIT, CVR_VTS_WRITE_OPTS_INIT};
    po[1].points_type = CVR_VTK_FLOAT64;
    po[2].compress = 2;
    assert_int_equal(cvr_vtm_write(ctx, vtm, mb, po, 3), CVR_OK);
    assert_int_equal(cvr_multiblock_load_vtm(ctx, vtm, NULL, &back), CVR_OK);
    assert_same_blocks(mb, back);
    cvr_multiblock_destroy(back);
    remove_vtm("out.vtm", "out", 3);
    unlink(x2);
    unlink(q2);
    unlink(x3);
    cvr_multiblock_destroy(mb);
    cvr_ctx_destroy(ctx);
}

static void test_refusals(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_multiblock *mb = NULL, *empty = NULL;
    assert_int_equal(cvr_multiblock_load_plot3d(ctx, p_xyz, p_q, NULL, &mb, NULL, NULL), CVR_OK);
    char p[700], f[64];
    /* VW1: another name's folder is NAME_data */
    assert_int_equal(cvr_vtm_pieces_folder("/x/y/flow.vtm", f, sizeof f), CVR_OK);
    assert_string_equal(f, "flow");
    assert_int_equal(cvr_vtm_pieces_folder("flow.xml", f, sizeof f), CVR_OK);
    assert_string_equal(f, "flow.xml_data");
    assert_int_equal(cvr_vtm_pieces_folder("flow.vtm", f, 4), CVR_ERR_LIMIT);
    /* VW3 */
    static const char *const bad[] = {".vtm", "..vtm", "...vtm", "a\\b.vtm"};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        path_of(p, sizeof p, bad[k]);
        assert_int_equal(cvr_vtm_write(ctx, p, mb, NULL, 0), CVR_ERR_ARG);
        assert_non_null(strstr(cvr_ctx_errmsg(ctx), "no folder for the pieces"));
        assert_false(tu_file_exists(p));
    }
    path_of(p, sizeof p, "o.vtm");
    assert_int_equal(cvr_vtm_write(ctx, p, mb, NULL, 2), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "2 sets of piece options for 3 blocks"));
    assert_int_equal(cvr_vtm_write(ctx, p, NULL, NULL, 0), CVR_ERR_ARG);
    assert_int_equal(cvr_multiblock_create(ctx, &empty), CVR_OK);
    assert_int_equal(cvr_vtm_write(ctx, p, empty, NULL, 0), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "has no blocks"));
    /* a file where the folder goes */
    char folder[700];
    path_of(folder, sizeof folder, "o");
    assert_int_equal(tu_write_file(folder, "x", 1), 0);
    assert_int_equal(cvr_vtm_write(ctx, p, mb, NULL, 0), CVR_ERR_IO);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "a file of that name is there"));
    assert_false(tu_file_exists(p));
    unlink(folder);
    /* a piece that cannot be written names its block; no .vtm is left */
    cvr_vts_write_opts o = CVR_VTS_WRITE_OPTS_INIT;
    o.compress = 9;
    assert_int_equal(cvr_vtm_write(ctx, p, mb, &o, 1), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "block 0 of 3 (o/o_0.vts)"));
    assert_false(tu_file_exists(p));
    remove_vtm("o.vtm", "o", 0);
    cvr_multiblock_destroy(empty);
    cvr_multiblock_destroy(mb);
    cvr_ctx_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trips),
        cmocka_unit_test(test_refusals),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
