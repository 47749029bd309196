/* test_cli_convert_compress.c — `cvr convert --compress none|zlib|lz4|lzma` (rule C4 of
 * tools/cvr/cmd_convert.c) through cvr itself: each compressor's .vts names VTK's compressor,
 * renders byte-identically to the grid it came from (the blunt fin: to the PLOT3D render; a
 * synthetic grid: to its own render) and converts back to the uncompressed file's bytes; the
 * refusals (an unknown name, a missing name, --compress with PLOT3D output, even "none"). That
 * VTK reads the same files back is `make xcheck`'s X2/X3/X6. `cvr info` on a .pvts (I1 of
 * tools/cvr/cmd_info.c): its format and its pieces, text and --json. */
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
TU_STARTS_THREADS; /* T3: the CLI renders with every core by default */

static char out[65536];
static const char *const comp[4] = {"none", "zlib", "lz4", "lzma"};
static const char *const vtk_name[4] = {NULL, "vtkZLibDataCompressor", "vtkLZ4DataCompressor", "vtkLZMADataCompressor"};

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

static const char *tmp(int slot, const char *name)
{
    static char buf[4][700];
    snprintf(buf[slot], sizeof buf[slot], "%s/%s", tu_tmpdir(), name);
    return buf[slot];
}

static unsigned char *slurp(const char *path, size_t *len)
{
    unsigned char *b = tu_read_file(path, len);
    if (!b) fail_msg("cannot read %s", path);
    return b;
}

static void same_file(const char *a, const char *b)
{
    size_t la = 0, lb = 0;
    unsigned char *x = slurp(a, &la), *y = slurp(b, &lb);
    int same = la == lb && memcmp(x, y, la) == 0;
    free(x);
    free(y);
    if (!same) fail_msg("%s (%zu bytes) and %s (%zu bytes) differ", a, la, b, lb);
}

/* the VTKFile line names the compressor (none: no compressor attribute) */
static void names_compressor(const char *path, int c)
{
    size_t n = 0;
    char *b = (char *)slurp(path, &n);
    char *app = strstr(b, "<AppendedData");
    if (app) *app = '\0'; /* the header only */
    int found = strstr(b, "compressor=") != NULL;
    int right = c ? strstr(b, vtk_name[c]) != NULL : !found;
    free(b);
    if (!right) fail_msg("%s: --compress %s: the header does not name %s", path, comp[c], c ? vtk_name[c] : "no compressor");
}

static void test_each_compressor_synthetic(void **state)
{
    (void)state;
    const char *args = "--method incoherent --size 48x40 --threads 1";
    const char *ref = tmp(0, "ref.png"), *plain = tmp(1, "plain.vts");
    assert_int_equal(run("render --grid warped:7x6x5 %s -o '%s'", args, ref), 0);
    assert_int_equal(run("convert --grid warped:7x6x5 -o '%s'", plain), 0);
    has("7 x 6 x 5 points)"); /* no compressor named */
    names_compressor(plain, 0);
    size_t plain_len = 0;
    free(slurp(plain, &plain_len));
    for (int c = 0; c < 4; c++) {
        char name[64], back[64], png[64];
        snprintf(name, sizeof name, "w-%s.vts", comp[c]);
        snprintf(back, sizeof back, "w-%s-back.vts", comp[c]);
        snprintf(png, sizeof png, "w-%s.png", comp[c]);
        char v[700], vb[700], p[700];
        snprintf(v, sizeof v, "%s", tmp(2, name));
        snprintf(vb, sizeof vb, "%s", tmp(2, back));
        snprintf(p, sizeof p, "%s", tmp(2, png));
        assert_int_equal(run("convert --grid warped:7x6x5 -o '%s' --compress %s", v, comp[c]), 0);
        if (c) {
            char want[64];
            snprintf(want, sizeof want, "points, %s)", comp[c]);
            has(want);
        } else {
            has("7 x 6 x 5 points)");
        }
        names_compressor(v, c);
        size_t len = 0;
        free(slurp(v, &len));
        if (c && len == plain_len) fail_msg("--compress %s wrote as many bytes as none (%zu)", comp[c], len);
        if (!c) same_file(v, plain); /* none: the default */
        /* rendered: the synthetic grid's own image */
        assert_int_equal(run("render --grid-file '%s' %s -o '%s'", v, args, p), 0);
        same_file(p, ref);
        /* read back and written uncompressed: the plain file's bytes (C1) */
        assert_int_equal(run("convert --grid-file '%s' -o '%s'", v, vb), 0);
        same_file(vb, plain);
        remove(v);
        remove(vb);
        remove(p);
    }
    remove(ref);
    remove(plain);
}

/* the blunt fin, each compressor: the PLOT3D render's bytes */
static void test_each_compressor_nasa(void **state)
{
    (void)state;
    if (!tu_file_exists(tu_data_path(0, "bluntfinxyz.bin"))) skip();
    char xyz[700], q[700];
    snprintf(xyz, sizeof xyz, "%s", tu_data_path(0, "bluntfinxyz.bin"));
    snprintf(q, sizeof q, "%s", tu_data_path(1, "bluntfinq.bin"));
    const char *args = "--method incoherent --size 64x64 --azimuth 210 --elevation 30 --threads 1";
    const char *ref = tmp(0, "p3d.png");
    assert_int_equal(run("render --xyz '%s' --q '%s' %s -o '%s'", xyz, q, args, ref), 0);
    for (int c = 0; c < 4; c++) {
        char name[64];
        snprintf(name, sizeof name, "fin-%s.vts", comp[c]);
        char v[700], p[700];
        snprintf(v, sizeof v, "%s", tmp(1, name));
        snprintf(p, sizeof p, "%s", tmp(2, "fin.png"));
        assert_int_equal(run("convert --xyz '%s' --q '%s' -o '%s' --compress %s", xyz, q, v, comp[c]), 0);
        has("40 x 32 x 32 points");
        names_compressor(v, c);
        assert_int_equal(run("render --grid-file '%s' --array Density %s -o '%s'", v, args, p), 0);
        same_file(p, ref);
        remove(v);
        remove(p);
    }
    remove(ref);
}

static void test_refusals(void **state)
{
    (void)state;
    const char *v = tmp(0, "r.vts"), *x = tmp(1, "r.xyz");
    assert_int_equal(run("convert --grid box:3x3x3 -o '%s' --compress gzip", v), 2);
    has("cvr convert: --compress: expected none, zlib, lz4 or lzma, got 'gzip'");
    assert_int_equal(run("convert --grid box:3x3x3 -o '%s' --compress ZLib", v), 2);
    has("got 'ZLib'");
    assert_int_equal(run("convert --grid box:3x3x3 -o '%s' --compress", v), 2);
    has("cvr convert: missing argument for --compress");
    /* an option that does not apply is refused, even when it would change nothing */
    for (int c = 0; c < 4; c++) {
        assert_int_equal(run("convert --grid box:3x3x3 -o '%s' --compress %s", x, comp[c]), 2);
        has("cvr convert: --compress applies to --format vts and vtm only");
        assert_int_equal(run("convert --grid box:3x3x3 -o '%s' --format plot3d --compress %s", v, comp[c]), 2);
        has("--compress applies to --format vts and vtm only");
    }
    assert_false(tu_file_exists(v));
    assert_false(tu_file_exists(x));
    assert_int_equal(run("help convert"), 0);
    has("[--compress none|zlib|lz4|lzma]");
    has("  --compress NAME ");
}

/* piece i0..i1 x 0..2 x 0..2 of a 7 x 3 x 3 grid (point (i, j, k) at (i/6, j/2, k/2), scalar
 * x), written by cvr's writer at its extent */
static void write_piece(const char *path, int i0, int i1)
{
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_create(ctx, i1 - i0 + 1, 3, 3, &g), CVR_OK);
    double *xyz = cvr_grid_xyz(g), *s = cvr_grid_scalar(g);
    size_t p = 0;
    for (int k = 0; k < 3; k++)
        for (int j = 0; j < 3; j++)
            for (int i = i0; i <= i1; i++, p++) {
                xyz[3 * p] = i / 6.0, xyz[3 * p + 1] = j / 2.0, xyz[3 * p + 2] = k / 2.0;
                s[p] = xyz[3 * p];
            }
    cvr_grid_set_scalar_name(g, "x");
    assert_int_equal(cvr_grid_finalize(ctx, g), CVR_OK);
    cvr_vts_write_opts o = CVR_VTS_WRITE_OPTS_INIT;
    o.extent_origin[0] = i0;
    assert_int_equal(cvr_vts_write(ctx, path, g, &o), CVR_OK);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

/* I1: a .pvts of three pieces, written here around pieces cvr's writer wrote at their extents */
static void test_info_pvts(void **state)
{
    (void)state;
    const char *whole = tmp(0, "g.vts"), *pv = tmp(1, "g.pvts");
    /* three pieces along i of box:7x3x3 (points 0..2, 2..4, 4..6), each a .vts at its extent */
    char piece[3][700];
    for (int p = 0; p < 3; p++) {
        char name[32];
        snprintf(name, sizeof name, "g_%d.vts", p);
        snprintf(piece[p], sizeof piece[p], "%s", tmp(2, name));
    }
    assert_int_equal(run("convert --grid box:7x3x3 -o '%s'", whole), 0);
    for (int p = 0; p < 3; p++) write_piece(piece[p], 2 * p, 2 * p + 2);
    const char *xml = "<?xml version=\"1.0\"?>\n"
                      "<VTKFile type=\"PStructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
                      "  <PStructuredGrid WholeExtent=\"0 6 0 2 0 2\" GhostLevel=\"0\">\n"
                      "    <PPointData Scalars=\"x\">\n      <PDataArray type=\"Float64\" Name=\"x\"/>\n    </PPointData>\n"
                      "    <PPoints>\n      <PDataArray type=\"Float64\" NumberOfComponents=\"3\"/>\n    </PPoints>\n"
                      "    <Piece Extent=\"0 2 0 2 0 2\" Source=\"g_0.vts\"/>\n"
                      "    <Piece Extent=\"2 4 0 2 0 2\" Source=\"g_1.vts\"/>\n"
                      "    <Piece Extent=\"4 6 0 2 0 2\" Source=\"g_2.vts\"/>\n"
                      "  </PStructuredGrid>\n</VTKFile>\n";
    assert_int_equal(tu_write_file(pv, xml, strlen(xml)), 0);
    assert_int_equal(run("info --grid-file '%s'", pv), 0);
    has("format: VTK XML PStructuredGrid (.pvts), points Float64\npieces: 3\nextent: 0 6 0 2 0 2\n");
    has("dimensions: 7 x 3 x 3\n");
    assert_int_equal(run("info --grid-file '%s' --json", pv), 0);
    has("\"format\": \"VTK XML PStructuredGrid (.pvts)\",\n  \"pieces\": 3,\n");
    /* a .vts of one piece: no pieces line, "pieces": 1 in --json */
    assert_int_equal(run("info --grid-file '%s'", whole), 0);
    has("format: VTK XML StructuredGrid (.vts), points Float64\nextent: 0 6 0 2 0 2\n");
    if (strstr(out, "pieces:")) fail_msg("a one-piece .vts prints pieces:\n%s", out);
    assert_int_equal(run("info --grid-file '%s' --json", whole), 0);
    has("\"format\": \"VTK XML StructuredGrid (.vts)\",\n  \"pieces\": 1,\n");
    remove(whole);
    remove(pv);
    for (int p = 0; p < 3; p++) remove(piece[p]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_each_compressor_synthetic),
        cmocka_unit_test(test_each_compressor_nasa),
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_info_pvts),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
