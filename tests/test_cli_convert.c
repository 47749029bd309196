/* test_cli_convert.c — `cvr convert` and the --grid-file / --array convention end to end: a
 * synthetic grid and the NASA grids written as .vts (raw and zlib) and PLOT3D and read back by
 * every subcommand that loads a grid; `cvr info` lists a VTK file's arrays; .vts -> cvr -> .vts
 * is byte-identical on the second trip and keeps every value (C1); the blunt fin as .vts renders
 * byte-identically to the PLOT3D load; clear exit-2 messages for a missing array, a VTK file with
 * --q, a PLOT3D file with --array, a corrupt file. */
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

static char out[65536];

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

static int same_file(const char *a, const char *b)
{
    size_t la = 0, lb = 0;
    unsigned char *x = tu_read_file(a, &la), *y = tu_read_file(b, &lb);
    int same = x && y && la == lb && memcmp(x, y, la) == 0;
    free(x);
    free(y);
    return same;
}

static int have_data(void) { return tu_file_exists(tu_data_path(0, "bluntfinxyz.bin")); }

static void test_synthetic_round_trip(void **state)
{
    (void)state;
    const char *v1 = tmp(0, "og.vts"), *v2 = tmp(1, "og2.vts"), *v3 = tmp(2, "og3.vts"), *x = tmp(3, "og.xyz");
    assert_int_equal(run("convert --grid ogrid:5x9x3 -o '%s'", v1), 0);
    has("wrote: ");
    has("(VTK XML StructuredGrid, 5 x 9 x 3 points)");
    assert_int_equal(run("info --grid-file '%s'", v1), 0);
    has("format: VTK XML StructuredGrid (.vts), points Float64\n");
    has("extent: 0 4 0 8 0 2\n");
    has("arrays: x (Float64, 1 component)\n");
    has("dimensions: 5 x 9 x 3\n");
    has("scalar: x ");
    assert_int_equal(run("info --grid-file '%s' --json", v1), 0);
    has("\"arrays\": [{\"name\": \"x\", \"type\": \"Float64\", \"components\": 1, \"blanking\": false}]");
    /* C1: the second trip gives the same bytes (zlib too) */
    assert_int_equal(run("convert --grid-file '%s' -o '%s' --compress zlib", v1, v2), 0);
    has(", zlib)");
    assert_int_equal(run("convert --grid-file '%s' -o '%s'", v2, v3), 0);
    assert_true(same_file(v1, v3));
    /* the info of every copy agrees */
    char a[65536];
    /* PLOT3D out and back: the same grid */
    assert_int_equal(run("convert --grid-file '%s' -o '%s'", v3, x), 0);
    has("(PLOT3D, float64)");
    assert_int_equal(run("info --grid-file '%s'", x), 0);
    has("layout: little-endian, no record markers, single grid, float64, no IBLANK");
    has("dimensions: 5 x 9 x 3\n");
    assert_int_equal(run("info --grid-file '%s' --json", v3), 0);
    memcpy(a, strstr(out, "\"dimensions\""), strlen(strstr(out, "\"dimensions\"")) + 1);
    char *sc = strstr(a, "\"scalar\"");
    assert_non_null(sc);
    *sc = '\0'; /* geometry: dims, bounds, iblank, blanked cells */
    assert_int_equal(run("info --xyz '%s' --json", x), 0);
    has(a);
    /* every subcommand that loads a grid takes --grid-file */
    assert_int_equal(run("order --grid-file '%s' --verify", v1), 0);
    has("violations: 0");
    assert_int_equal(run("render --grid-file '%s' --method incoherent --size 32x32 -o '%s'", v1, tmp(3, "a.png")), 0);
    assert_int_equal(run("render --grid ogrid:5x9x3 --method incoherent --size 32x32 -o '%s'", tmp(2, "b.png")), 0);
    assert_true(same_file(tmp(3, "a.png"), tmp(2, "b.png")));
    assert_int_equal(run("raycast --grid-file '%s' --size 16x16 -o '%s'", v2, tmp(3, "r.exr")), 0);
    assert_int_equal(run("pick 8 8 --grid-file '%s' --method incoherent --size 16x16", v1), 0);
    has("fragments ");
}

static void test_arrays_and_errors(void **state)
{
    (void)state;
    const char *v = tmp(0, "w.vts"), *bad = tmp(1, "bad.vts");
    assert_int_equal(run("convert --grid warped:4x4x4 -o '%s'", v), 0);
    assert_int_equal(run("info --grid-file '%s' --array nope", v), 2);
    has("cvr info: ");
    has("no point array 'nope' (the file has: (x+y+z)/3)");
    assert_int_equal(run("render --grid-file '%s' --array nope --method splat -o '%s'", v, tmp(2, "x.png")), 2);
    has("cvr render: ");
    has("no point array 'nope'");
    assert_int_equal(run("info --grid-file '%s' --q '%s'", v, v), 2);
    has("--q and --function apply to PLOT3D files");
    assert_int_equal(run("order --grid-file '%s' --function 100", v), 2);
    has("--q and --function apply to PLOT3D files");
    assert_int_equal(run("order --grid-file '%s' --grid box", v), 2);
    has("give exactly one of --xyz FILE, --grid NAME[:NIxNJxNK] or --grid-file FILE");
    assert_int_equal(run("order --grid box --array x"), 2);
    has("--array applies to --grid-file VTK files only");
    assert_int_equal(run("convert --grid box -o '%s'", tmp(2, "box.what")), 2);
    has("give --format vts, vtm or plot3d");
    assert_int_equal(run("convert --grid box -o '%s' --q-out q", tmp(2, "box.vts")), 2);
    has("--q-out applies to --format plot3d only");
    assert_int_equal(run("convert --grid box -o '%s' --q-out '%s'", tmp(2, "box.xyz"), tmp(3, "box.q")), 2);
    has("--q-out: the grid has no Q data");
    /* a corrupt file: a message with the file and the line, exit 2, no signal */
    size_t n = 0;
    unsigned char *b = tu_read_file(v, &n);
    assert_non_null(b);
    char *pe = strstr((char *)b, "Piece Extent=\"0 3");
    assert_non_null(pe);
    pe[16] = '5';
    assert_int_equal(tu_write_file(bad, b, n), 0);
    free(b);
    assert_int_equal(run("info --grid-file '%s'", bad), 2);
    has("bad.vts: byte ");
    has("DataArray 'Points': the data holds at most ");
    /* a PLOT3D file with --array */
    assert_int_equal(run("convert --grid box:3x3x3 -o '%s'", tmp(2, "box.xyz")), 0);
    assert_int_equal(run("info --grid-file '%s' --array x", tmp(2, "box.xyz")), 2);
    has("--array applies to VTK files");
    assert_int_equal(run("render --grid-file '%s' --array x --method splat -o '%s'", tmp(2, "box.xyz"), tmp(3, "x.png")), 2);
    has("is not a VTK file (read as PLOT3D XYZ");
    /* help */
    assert_int_equal(run("help convert"), 0);
    has("  --compress NAME ");
    assert_int_equal(run("help render"), 0);
    has("  --grid-file FILE [--array NAME]");
}

/* the blunt fin as .vts renders byte-identically to the PLOT3D load; the post keeps its IBLANK */
static void test_nasa(void **state)
{
    (void)state;
    if (!have_data()) skip();
    const char *xyz = tu_data_path(0, "bluntfinxyz.bin"), *q = tu_data_path(1, "bluntfinq.bin");
    const char *v = tmp(0, "fin.vts"), *vz = tmp(1, "finz.vts");
    assert_int_equal(run("convert --xyz '%s' --q '%s' -o '%s'", xyz, q, v), 0);
    assert_int_equal(run("convert --xyz '%s' --q '%s' -o '%s' --compress zlib", xyz, q, vz), 0);
    assert_int_equal(run("info --grid-file '%s'", vz), 0);
    has("format: VTK XML StructuredGrid (.vts), points Float32\n");
    has("arrays: Density (Float32, 1 component), Momentum (Float32, 3 components), StagnationEnergy (Float32, 1 component)\n");
    has("scalar: Density 0.1926 .. 4.9775\n");
    const char *args = "--method incoherent --size 96x96 --azimuth 210 --elevation 30";
    assert_int_equal(run("render --xyz '%s' --q '%s' %s -o '%s'", xyz, q, args, tmp(2, "p3d.png")), 0);
    assert_int_equal(run("render --grid-file '%s' %s -o '%s'", v, args, tmp(3, "vts.png")), 0);
    assert_true(same_file(tmp(2, "p3d.png"), tmp(3, "vts.png")));
    assert_int_equal(run("render --grid-file '%s' %s -o '%s'", vz, args, tmp(3, "vtsz.png")), 0);
    assert_true(same_file(tmp(2, "p3d.png"), tmp(3, "vtsz.png")));
    /* the post: velocity magnitude and IBLANK -1 kept */
    const char *px = tu_data_path(2, "postxyz.bin"), *pq = tu_data_path(3, "postq.bin");
    assert_int_equal(run("convert --xyz '%s' --q '%s' --function 153 -o '%s'", px, pq, v), 0);
    assert_int_equal(run("info --grid-file '%s'", v), 0);
    has("arrays: VelocityMagnitude (Float64, 1 component), IBlank (Int32, 1 component, blanking), "
        "Density (Float32, 1 component), Momentum (Float32, 3 components), StagnationEnergy (Float32, 1 component), "
        "vtkGhostType (UInt8, 1 component, blanking)\n"); /* W5 of vtk_write.c: as vtkMultiBlockPLOT3DReader */
    has("iblank: -1: 4332, 1: 105412\n");
    has("scalar: VelocityMagnitude 0 .. 1.3914\n");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_synthetic_round_trip),
        cmocka_unit_test(test_arrays_and_errors),
        cmocka_unit_test(test_nasa),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
