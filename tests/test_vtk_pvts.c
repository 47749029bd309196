/* test_vtk_pvts.c — .pvts files (PStructuredGrid listing piece .vts files, rules X7 of
 * src/grid/vtk_xml.c and P1 of src/grid/vtk.c): pieces written by cvr's own writer at their
 * extents, listed by a .pvts written here, load to the same points, point and cell arrays and
 * blanking as the whole grid from one .vts; the .pvts's FieldData is kept. Refused with a clear
 * message: a Source that is absolute or leaves the folder, a missing piece (named), pieces that
 * do not tile the WholeExtent, a piece whose arrays differ (named), a piece whose extent is not
 * the one listed, too many pieces, a .pvts from memory. */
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

#define NI 5
#define NJ 7
#define NK 4

static double px(int i, int j, int k, int c)
{
    return c == 0 ? i * 1.5 + 0.125 * j : c == 1 ? j * 0.5 + 0.0625 * k * k : k * 2.0 - 0.25 * i;
}
static double sval(int i, int j, int k) { return 0.25 * i + j * j * 0.125 + k; }
static int ib_of(int i, int j, int k) { return (i == 2 && j == 3 && k == 1) || (i == 0 && j == 6 && k == 3) ? 0 : 1; }
static int hidden_of(int i, int j, int k) { return (i == 1 && j == 2 && k == 0) || (i == 3 && j == 5 && k == 2); }

/* The sub-grid [i0..i1] x [j0..j1] x [k0..k1] of the test grid, written as a .vts at its
 * extent (cvr's writer: the scalar "s", IBLANK, point vtkGhostType; hidden cells as a cell
 * vtkGhostType when hidden is set, so every piece carries the same arrays). bad_name: the
 * scalar named so instead. */
static void write_piece(const char *path, const int e[6], int hidden, const char *name)
{
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    int n[3] = {e[1] - e[0] + 1, e[3] - e[2] + 1, e[5] - e[4] + 1};
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_create(ctx, n[0], n[1], n[2], &g), CVR_OK);
    double *xyz = cvr_grid_xyz(g), *s = cvr_grid_scalar(g);
    int32_t *ib = NULL;
    assert_int_equal(cvr_grid_enable_iblank(ctx, g, &ib), CVR_OK);
    uint8_t *hid = NULL;
    if (hidden) assert_int_equal(cvr_grid_enable_cell_hidden(ctx, g, &hid), CVR_OK);
    size_t p = 0, c = 0;
    for (int k = e[4]; k <= e[5]; k++)
        for (int j = e[2]; j <= e[3]; j++)
            for (int i = e[0]; i <= e[1]; i++, p++) {
                for (int a = 0; a < 3; a++) xyz[3 * p + a] = px(i, j, k, a);
                s[p] = sval(i, j, k);
                ib[p] = ib_of(i, j, k);
            }
    for (int k = e[4]; hid && k < e[5]; k++)
        for (int j = e[2]; j < e[3]; j++)
            for (int i = e[0]; i < e[1]; i++, c++) hid[c] = (uint8_t)hidden_of(i, j, k);
    cvr_grid_set_scalar_name(g, name ? name : "s");
    assert_int_equal(cvr_grid_finalize(ctx, g), CVR_OK);
    cvr_vts_write_opts o = CVR_VTS_WRITE_OPTS_INIT;
    o.extent_origin[0] = e[0], o.extent_origin[1] = e[2], o.extent_origin[2] = e[4];
    assert_int_equal(cvr_vts_write(ctx, path, g, &o), CVR_OK);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

static char *tpath(const char *name)
{
    static char buf[4][700];
    static int slot;
    slot = (slot + 1) % 4;
    snprintf(buf[slot], sizeof buf[slot], "%s/%s", tu_tmpdir(), name);
    return buf[slot];
}

/* A .pvts listing pieces src[k] at ext[k]; extra: text inside <PStructuredGrid> (FieldData). */
static void write_pvts(const char *name, const int whole[6], int n, const int (*ext)[6], const char *const *src,
                       const char *extra)
{
    char *t = malloc(4096 + (size_t)n * 160);
    assert_non_null(t);
    int w = snprintf(t, 4096,
                     "<?xml version=\"1.0\"?>\n<VTKFile type=\"PStructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                     "  <PStructuredGrid WholeExtent=\"%d %d %d %d %d %d\" GhostLevel=\"0\">\n%s"
                     "    <PPointData Scalars=\"s\">\n      <PDataArray type=\"Float32\" Name=\"s\"/>\n    </PPointData>\n"
                     "    <PPoints>\n      <PDataArray type=\"Float32\" Name=\"Points\" NumberOfComponents=\"3\"/>\n    </PPoints>\n",
                     whole[0], whole[1], whole[2], whole[3], whole[4], whole[5], extra ? extra : "");
    for (int k = 0; k < n; k++)
        w += sprintf(t + w, "    <Piece Extent=\"%d %d %d %d %d %d\" Source=\"%s\"/>\n", ext[k][0], ext[k][1], ext[k][2],
                     ext[k][3], ext[k][4], ext[k][5], src[k]);
    w += sprintf(t + w, "  </PStructuredGrid>\n</VTKFile>\n");
    assert_int_equal(tu_write_file(tpath(name), t, (size_t)w), 0);
    free(t);
}

static const int WHOLE[6] = {0, NI - 1, 0, NJ - 1, 0, NK - 1};
/* three pieces along j and k, sharing their boundary points, as VTK's extent translator splits */
static const int EXT3[3][6] = {{0, NI - 1, 0, 3, 0, NK - 1}, {0, NI - 1, 3, NJ - 1, 0, 2}, {0, NI - 1, 3, NJ - 1, 2, NK - 1}};
static const char *const SRC3[3] = {"p/a_0.vts", "p/a_1.vts", "p/a_2.vts"};

static void make_dir(const char *name)
{
    char cmd[800];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s'", tpath(name));
    assert_int_equal(tu_run(cmd, NULL, 0), 0);
}

static void cleanup(void)
{
    char cmd[800];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'/p '%s'/*.pvts '%s'/*.vts", tu_tmpdir(), tu_tmpdir(), tu_tmpdir());
    assert_int_equal(tu_run(cmd, NULL, 0), 0);
}

static void assert_same_arrays(const cvr_vtk *a, const cvr_vtk *b, cvr_vtk_assoc as, size_t n)
{
    assert_int_equal(cvr_vtk_num_arrays_at(a, as), cvr_vtk_num_arrays_at(b, as));
    for (int k = 0; k < cvr_vtk_num_arrays_at(a, as); k++) {
        cvr_vtk_array_info x, y;
        size_t tx = 0, ty = 0;
        assert_int_equal(cvr_vtk_array_at(a, as, k, &x, &tx), CVR_OK);
        assert_int_equal(cvr_vtk_array_at(b, as, k, &y, &ty), CVR_OK);
        assert_string_equal(x.name, y.name);
        assert_int_equal(x.type, y.type);
        assert_int_equal(x.components, y.components);
        assert_int_equal(tx, n);
        assert_int_equal(ty, n);
        assert_memory_equal(x.values, y.values, n * (size_t)x.components * sizeof(double));
    }
}

/* the pieces merged = the whole grid from one .vts, bit for bit; field data from the .pvts */
static void test_pvts_merges_pieces(void **state)
{
    (void)state;
    make_dir("p");
    write_piece(tpath("whole.vts"), WHOLE, 1, NULL);
    for (int k = 0; k < 3; k++) write_piece(tpath(SRC3[k]), EXT3[k], 1, NULL);
    write_pvts("a.pvts", WHOLE, 3, EXT3, SRC3,
               "    <FieldData>\n      <DataArray type=\"Float64\" Name=\"Time\" NumberOfTuples=\"2\" format=\"ascii\">"
               "0.5 2.25</DataArray>\n    </FieldData>\n");
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_vtk *w = NULL, *v = NULL;
    assert_int_equal(cvr_vtk_read(ctx, tpath("whole.vts"), &w), CVR_OK);
    cvr_status st = cvr_vtk_read(ctx, tpath("a.pvts"), &v);
    if (st) fprintf(stderr, "%s\n", cvr_ctx_errmsg(ctx));
    assert_int_equal(st, CVR_OK);
    int ew[6], ev[6];
    cvr_vtk_extent(w, ew);
    cvr_vtk_extent(v, ev);
    assert_memory_equal(ew, ev, sizeof ew);
    const size_t np = (size_t)NI * NJ * NK, nc = (size_t)(NI - 1) * (NJ - 1) * (NK - 1);
    assert_memory_equal(cvr_vtk_points(w), cvr_vtk_points(v), 3 * np * sizeof(double));
    assert_int_equal(cvr_vtk_points_type(v), CVR_VTK_FLOAT32);
    assert_same_arrays(w, v, CVR_VTK_POINT_DATA, np);
    assert_same_arrays(w, v, CVR_VTK_CELL_DATA, nc);
    assert_int_equal(cvr_vtk_num_arrays_at(v, CVR_VTK_POINT_DATA), 3); /* s, IBLANK, vtkGhostType */
    assert_int_equal(cvr_vtk_num_arrays_at(v, CVR_VTK_CELL_DATA), 1);  /* vtkGhostType */
    assert_int_equal(cvr_vtk_num_arrays_at(v, CVR_VTK_FIELD_DATA), 1);
    cvr_vtk_array_info f;
    size_t ft = 0;
    assert_int_equal(cvr_vtk_array_at(v, CVR_VTK_FIELD_DATA, 0, &f, &ft), CVR_OK);
    assert_string_equal(f.name, "Time");
    assert_int_equal(ft, 2);
    assert_true(f.values[0] == 0.5 && f.values[1] == 2.25);
    /* the grid: the same blanking (2 holes, 2 hidden cells) and scalar */
    cvr_grid *gw = NULL, *gv = NULL;
    assert_int_equal(cvr_vtk_to_grid(ctx, w, NULL, &gw), CVR_OK);
    assert_int_equal(cvr_vtk_load(ctx, tpath("a.pvts"), "s", &gv), CVR_OK);
    assert_memory_equal(cvr_grid_iblank(gw), cvr_grid_iblank(gv), np * sizeof(int32_t));
    assert_non_null(cvr_grid_cell_hidden(gv));
    assert_memory_equal(cvr_grid_cell_hidden(gw), cvr_grid_cell_hidden(gv), nc);
    size_t holes = 0, hidden = 0;
    for (size_t p = 0; p < np; p++) holes += cvr_grid_iblank(gv)[p] == 0;
    for (size_t c = 0; c < nc; c++) hidden += cvr_grid_cell_hidden(gv)[c];
    assert_int_equal(holes, 2);
    assert_int_equal(hidden, 2);
    assert_memory_equal(cvr_grid_scalar_const(gw), cvr_grid_scalar_const(gv), np * sizeof(double));
    cvr_grid_destroy(gw);
    cvr_grid_destroy(gv);
    cvr_vtk_destroy(w);
    cvr_vtk_destroy(v);
    /* an empty piece (i1 < i0, as VTK lists a piece with nothing in it) is skipped, unread */
    int ext4[4][6];
    memcpy(ext4, EXT3, sizeof EXT3);
    const int empty[6] = {0, -1, 0, -1, 0, -1};
    memcpy(ext4[3], empty, sizeof empty);
    const char *src4[4] = {SRC3[0], SRC3[1], SRC3[2], "p/nothing.vts"};
    write_pvts("e.pvts", WHOLE, 4, (const int(*)[6])ext4, src4, NULL);
    assert_int_equal(cvr_vtk_read(ctx, tpath("e.pvts"), &v), CVR_OK);
    assert_int_equal(cvr_vtk_num_pieces(v), 4);
    cvr_vtk_destroy(v);
    cvr_ctx_destroy(ctx);
    cleanup();
}

static void expect_fail(cvr_ctx *ctx, const char *name, cvr_status code, const char *what, const char *what2)
{
    cvr_vtk *v = NULL;
    cvr_status st = cvr_vtk_read(ctx, tpath(name), &v);
    if (st != code || !strstr(cvr_ctx_errmsg(ctx), what) || (what2 && !strstr(cvr_ctx_errmsg(ctx), what2)))
        fprintf(stderr, "%s: status %d, message: %s\n", name, (int)st, cvr_ctx_errmsg(ctx));
    assert_int_equal(st, code);
    assert_null(v);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), what));
    if (what2) assert_non_null(strstr(cvr_ctx_errmsg(ctx), what2));
}

static void test_pvts_refusals(void **state)
{
    (void)state;
    make_dir("p");
    for (int k = 0; k < 3; k++) write_piece(tpath(SRC3[k]), EXT3[k], 1, NULL);
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    /* a Source that is absolute or leaves the folder: refused before anything is read */
    const char *abs_src[3] = {SRC3[0], "/etc/passwd", SRC3[2]};
    write_pvts("abs.pvts", WHOLE, 3, EXT3, abs_src, NULL);
    expect_fail(ctx, "abs.pvts", CVR_ERR_FORMAT, "abs.pvts: line ", "Piece Source '/etc/passwd' is absolute");
    const char *up_src[3] = {SRC3[0], "p/../../x.vts", SRC3[2]};
    write_pvts("up.pvts", WHOLE, 3, EXT3, up_src, NULL);
    expect_fail(ctx, "up.pvts", CVR_ERR_FORMAT, "Piece Source 'p/../../x.vts' leaves the .pvts's folder ('..')", NULL);
    const char *bs_src[3] = {SRC3[0], "p\\a_1.vts", SRC3[2]};
    write_pvts("bs.pvts", WHOLE, 3, EXT3, bs_src, NULL);
    expect_fail(ctx, "bs.pvts", CVR_ERR_FORMAT, "holds a backslash", NULL);
    /* a missing piece, named */
    const char *miss_src[3] = {SRC3[0], "p/gone.vts", SRC3[2]};
    write_pvts("miss.pvts", WHOLE, 3, EXT3, miss_src, NULL);
    expect_fail(ctx, "miss.pvts", CVR_ERR_IO, "miss.pvts: line 11: piece 1 'p/gone.vts' cannot be read", "gone.vts");
    /* pieces that do not tile the whole extent: the last one left out */
    write_pvts("gap.pvts", WHOLE, 2, EXT3, SRC3, NULL);
    expect_fail(ctx, "gap.pvts", CVR_ERR_MISMATCH, "the pieces do not cover the whole extent: point (0, 4, 3) is in none", NULL);
    /* a piece outside the whole extent */
    const int small[6] = {0, NI - 1, 0, NJ - 1, 0, 2};
    write_pvts("out.pvts", small, 3, EXT3, SRC3, NULL);
    expect_fail(ctx, "out.pvts", CVR_ERR_MISMATCH, "line 10: Piece Extent 0 4 0 3 0 3 ('p/a_0.vts') is not inside the whole extent 0 4 0 6 0 2", NULL);
    /* a piece file whose extent is not the one listed */
    const char *swap_src[3] = {SRC3[0], SRC3[2], SRC3[1]};
    write_pvts("swap.pvts", WHOLE, 3, EXT3, swap_src, NULL);
    expect_fail(ctx, "swap.pvts", CVR_ERR_MISMATCH, "piece 1 'p/a_2.vts' holds the extent 0 4 3 6 2 3, the .pvts gives it 0 4 3 6 0 2",
                NULL);
    /* arrays that differ between pieces, named: a scalar named otherwise; a piece without the
     * cell vtkGhostType */
    write_piece(tpath("p/b_1.vts"), EXT3[1], 1, "pressure");
    const char *name_src[3] = {SRC3[0], "p/b_1.vts", SRC3[2]};
    write_pvts("name.pvts", WHOLE, 3, EXT3, name_src, NULL);
    expect_fail(ctx, "name.pvts", CVR_ERR_MISMATCH, "piece 1 (", "point array 0 is 'pressure' (Float32, 1 component(s)), the first piece's 's'");
    write_piece(tpath("p/c_2.vts"), EXT3[2], 0, NULL);
    const char *cell_src[3] = {SRC3[0], SRC3[1], "p/c_2.vts"};
    write_pvts("cell.pvts", WHOLE, 3, EXT3, cell_src, NULL);
    expect_fail(ctx, "cell.pvts", CVR_ERR_MISMATCH, "c_2.vts) lacks the first piece's cell array 'vtkGhostType'", NULL);
    /* a piece that is itself a .pvts */
    const char *rec_src[3] = {SRC3[0], "cell.pvts", SRC3[2]};
    write_pvts("rec.pvts", WHOLE, 3, EXT3, rec_src, NULL);
    expect_fail(ctx, "rec.pvts", CVR_ERR_FORMAT, "cell.pvts: a .pvts (PStructuredGrid) lists piece files", NULL);
    /* too many pieces: refused at the 4097th <Piece>, nothing loaded */
    enum { MANY = 4097 };
    int(*many)[6] = malloc(MANY * sizeof *many);
    const char **msrc = malloc(MANY * sizeof *msrc);
    assert_non_null(many);
    assert_non_null(msrc);
    for (int k = 0; k < MANY; k++) {
        memcpy(many[k], EXT3[k % 3], sizeof many[k]);
        msrc[k] = SRC3[k % 3];
    }
    write_pvts("many.pvts", WHOLE, MANY, (const int(*)[6])many, msrc, NULL);
    expect_fail(ctx, "many.pvts", CVR_ERR_LIMIT, "more than 4096 <Piece> elements", NULL);
    free(many);
    free(msrc);
    /* a .pvts from memory has no folder for its pieces */
    size_t len = 0;
    unsigned char *text = tu_read_file(tpath("cell.pvts"), &len);
    assert_non_null(text);
    cvr_vtk *v = NULL;
    assert_int_equal(cvr_vtk_read_mem(ctx, "mem.pvts", text, len, &v), CVR_ERR_FORMAT);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "mem.pvts: a .pvts (PStructuredGrid) lists piece files: it is read from a file"));
    assert_null(v);
    free(text);
    /* a Piece without a Source */
    static const char nosrc[] = "<?xml version=\"1.0\"?>\n<VTKFile type=\"PStructuredGrid\">\n"
                                "<PStructuredGrid WholeExtent=\"0 1 0 1 0 1\">\n<Piece Extent=\"0 1 0 1 0 1\"/>\n"
                                "</PStructuredGrid>\n</VTKFile>\n";
    assert_int_equal(tu_write_file(tpath("nosrc.pvts"), nosrc, sizeof nosrc - 1), 0);
    expect_fail(ctx, "nosrc.pvts", CVR_ERR_FORMAT, "nosrc.pvts: line 4: a .pvts <Piece> without a Source", NULL);
    cvr_ctx_destroy(ctx);
    cleanup();
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pvts_merges_pieces),
        cmocka_unit_test(test_pvts_refusals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
