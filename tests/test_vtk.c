/* test_vtk.c — VTK structured grids (cvr/vtk.h, src/grid/vtk*.c): small files made here for every
 * encoding — .vts ascii, binary (base64), appended raw and base64, zlib-compressed in several
 * blocks, UInt32 and UInt64 headers, little- and big-endian, Float32 and Float64 points, extents
 * with nonzero origins; legacy .vtk ASCII and BINARY with float and double points, SCALARS with
 * LOOKUP_TABLE lines, FIELD arrays, cell data and METADATA skipped — read back value for value;
 * array selection (NAME, NAME:magnitude, NAME:C), blanking arrays to IBLANK (rule K1), the
 * writer's round trip bit for bit (W2) and its idempotence, limits, and malformed files: clear
 * errors naming the file and the XML line or byte offset, never a crash (every prefix and
 * single-byte corruption of each file, as tests/test_corruption.c does for PLOT3D). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>
#include <lz4.h>
#include <lzma.h>
#include "cvr.h"
#include "support/testutil.h"

#define NI 3
#define NJ 2
#define NK 2
#define NP (NI * NJ * NK)

/* ---- the test grid ---- */
static void point_of(int p, double xyz[3])
{
    int i = p % NI, j = p / NI % NJ, k = p / (NI * NJ);
    xyz[0] = i * 1.5;
    xyz[1] = j * 0.5 + i * 0.125;
    xyz[2] = k * 2.0 - 1.0;
}
static double density(int p) { return 0.5 + p * 0.25; }
static double vel(int p, int c) { return c == 0 ? p : c == 1 ? -p : 2.0 * p; }
static int iblank(int p) { return p == 5 ? 0 : 1; }

/* ---- a growable text buffer ---- */
typedef struct sb {
    char *p;
    size_t n, cap;
} sb;
static void sb_put(sb *b, const void *s, size_t n)
{
    if (b->n + n + 1 > b->cap) {
        b->cap = (b->n + n + 1) * 2;
        b->p = realloc(b->p, b->cap);
        assert_non_null(b->p);
    }
    memcpy(b->p + b->n, s, n);
    b->n += n;
    b->p[b->n] = '\0';
}
static void sb_printf(sb *b, const char *fmt, ...)
{
    char tmp[1024];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(tmp, sizeof tmp, fmt, ap);
    va_end(ap);
    assert_true(n >= 0 && n < (int)sizeof tmp);
    sb_put(b, tmp, (size_t)n);
}

static void b64(sb *out, const unsigned char *d, size_t n)
{
    static const char a[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (size_t i = 0; i < n; i += 3) {
        uint32_t w = (uint32_t)d[i] << 16 | (i + 1 < n ? (uint32_t)d[i + 1] << 8 : 0) | (i + 2 < n ? d[i + 2] : 0);
        char q[4] = {a[w >> 18 & 63], a[w >> 12 & 63], i + 1 < n ? a[w >> 6 & 63] : '=', i + 2 < n ? a[w & 63] : '='};
        sb_put(out, q, 4);
    }
}

static void put_word(sb *b, uint64_t v, int size, int big)
{
    unsigned char c[8];
    for (int k = 0; k < size; k++) c[big ? size - 1 - k : k] = (unsigned char)(v >> (8 * k));
    sb_put(b, c, (size_t)size);
}

/* n values as type (4 float, 8 double, -4 int32) in the byte order */
static void put_values(sb *b, const double *v, size_t n, int type, int big)
{
    for (size_t k = 0; k < n; k++) {
        uint64_t u;
        if (type == 8) memcpy(&u, &v[k], 8);
        else if (type == 4) {
            float f = (float)v[k];
            uint32_t w;
            memcpy(&w, &f, 4);
            u = w;
        } else u = (uint32_t)(int32_t)v[k];
        put_word(b, u, type < 0 ? -type : type, big);
    }
}

typedef struct gen {
    int format;   /* 0 ascii, 1 binary, 2 appended */
    int app_b64;  /* appended: base64 */
    int hs;       /* 4 or 8 */
    int z;        /* 0 none, 1 zlib, 2 LZ4, 3 LZMA */
    int big;      /* BigEndian */
    int f64;      /* Float64 points and density */
    int origin[3];
} gen;

/* The payload (header + data, X2) of raw bytes: as raw bytes (or the two base64 runs). */
static void payload(sb *out, const gen *g, const unsigned char *raw, size_t n, int as_b64)
{
    sb h = {0}, d = {0};
    if (!g->z) {
        put_word(&h, n, g->hs, g->big);
        sb_put(&d, raw, n);
    } else {
        const size_t bs = 40; /* small blocks: several, the last one partial */
        size_t nb = (n + bs - 1) / bs;
        put_word(&h, nb, g->hs, g->big);
        put_word(&h, bs, g->hs, g->big);
        put_word(&h, n % bs, g->hs, g->big);
        for (size_t b = 0; b < nb; b++) {
            size_t len = b + 1 == nb ? n - b * bs : bs;
            unsigned char z[256];
            uLongf zl = sizeof z;
            if (g->z == 1) assert_int_equal(compress2(z, &zl, raw + b * bs, (uLong)len, 9), Z_OK);
            else if (g->z == 2) { /* vtkLZ4DataCompressor: one LZ4 block each */
                int r = LZ4_compress_default((const char *)raw + b * bs, (char *)z, (int)len, (int)sizeof z);
                assert_true(r > 0);
                zl = (uLongf)r;
            } else { /* vtkLZMADataCompressor: one .xz stream each */
                size_t pos = 0;
                assert_int_equal(lzma_easy_buffer_encode(2, LZMA_CHECK_CRC32, NULL, raw + b * bs, len, z, &pos, sizeof z), LZMA_OK);
                zl = (uLongf)pos;
            }
            put_word(&h, zl, g->hs, g->big);
            sb_put(&d, z, zl);
        }
    }
    if (as_b64) {
        b64(out, (const unsigned char *)h.p, h.n);
        b64(out, (const unsigned char *)d.p, d.n);
    } else {
        sb_put(out, h.p, h.n);
        sb_put(out, d.p, d.n);
    }
    free(h.p);
    free(d.p);
}

static void data_array(sb *x, sb *app, const gen *g, const char *type_name, const char *name, int ncomp,
                       const double *v, size_t n, int type)
{
    sb_printf(x, "        <DataArray type=\"%s\" Name=\"%s\" NumberOfComponents=\"%d\" format=\"%s\"", type_name, name,
              ncomp, g->format == 0 ? "ascii" : g->format == 1 ? "binary" : "appended");
    if (g->format == 2) {
        sb_printf(x, " offset=\"%zu\"/>\n", app->n);
        sb raw = {0};
        put_values(&raw, v, n, type, g->big);
        payload(app, g, (const unsigned char *)raw.p, raw.n, g->app_b64);
        free(raw.p);
        return;
    }
    sb_printf(x, ">\n          ");
    if (g->format == 0) {
        for (size_t k = 0; k < n; k++) sb_printf(x, "%.17g%s", v[k], k % 6 == 5 ? "\n          " : " ");
    } else {
        sb raw = {0};
        put_values(&raw, v, n, type, g->big);
        payload(x, g, (const unsigned char *)raw.p, raw.n, 1);
        free(raw.p);
    }
    sb_printf(x, "\n        </DataArray>\n");
}

/* A .vts file of the test grid with arrays density, Velocity (3), IBLANK. */
static sb make_vts(const gen *g)
{
    double pts[3 * NP], dens[NP], v[3 * NP], ib[NP];
    for (int p = 0; p < NP; p++) {
        point_of(p, pts + 3 * p);
        dens[p] = density(p);
        for (int c = 0; c < 3; c++) v[3 * p + c] = vel(p, c);
        ib[p] = iblank(p);
    }
    int e[6] = {g->origin[0], g->origin[0] + NI - 1, g->origin[1], g->origin[1] + NJ - 1, g->origin[2], g->origin[2] + NK - 1};
    sb x = {0}, app = {0};
    sb_printf(&x, "<?xml version=\"1.0\"?>\n<VTKFile type=\"StructuredGrid\" version=\"%s\" byte_order=\"%s\"%s%s>\n",
              g->hs == 8 ? "1.0" : "0.1", g->big ? "BigEndian" : "LittleEndian", g->hs == 8 ? " header_type=\"UInt64\"" : "",
              g->z == 1 ? " compressor=\"vtkZLibDataCompressor\"" : g->z == 2 ? " compressor=\"vtkLZ4DataCompressor\""
              : g->z == 3 ? " compressor=\"vtkLZMADataCompressor\"" : "");
    sb_printf(&x, "  <StructuredGrid WholeExtent=\"%d %d %d %d %d %d\">\n    <Piece Extent=\"%d %d %d %d %d %d\">\n", e[0],
              e[1], e[2], e[3], e[4], e[5], e[0], e[1], e[2], e[3], e[4], e[5]);
    sb_printf(&x, "      <PointData Scalars=\"density\" Vectors=\"Velocity\">\n");
    data_array(&x, &app, g, g->f64 ? "Float64" : "Float32", "density", 1, dens, NP, g->f64 ? 8 : 4);
    data_array(&x, &app, g, "Float64", "Velocity", 3, v, 3 * NP, 8);
    data_array(&x, &app, g, "Int32", "IBLANK", 1, ib, NP, -4);
    sb_printf(&x, "      </PointData>\n      <CellData>\n        <DataArray type=\"Float32\" Name=\"c\" format=\"ascii\">1 2</DataArray>\n      </CellData>\n      <Points>\n");
    data_array(&x, &app, g, g->f64 ? "Float64" : "Float32", "Points", 3, pts, 3 * NP, g->f64 ? 8 : 4);
    sb_printf(&x, "      </Points>\n    </Piece>\n  </StructuredGrid>\n");
    if (g->format == 2) {
        sb_printf(&x, "  <AppendedData encoding=\"%s\">\n   _", g->app_b64 ? "base64" : "raw");
        sb_put(&x, app.p, app.n);
        sb_printf(&x, "\n  </AppendedData>\n");
    }
    sb_printf(&x, "</VTKFile>\n");
    free(app.p);
    return x;
}

/* A legacy .vtk file of the test grid: density (SCALARS with a LOOKUP_TABLE line), a FIELD with
 * Velocity (3) and vtkGhostType, cell data and METADATA to skip. */
static sb make_vtk(int binary, int f64)
{
    sb b = {0};
    double pts[3 * NP], dens[NP], v[3 * NP], gh[NP], cells[(NI - 1) * (NJ - 1) * (NK - 1)] = {7.0, 8.0};
    for (int p = 0; p < NP; p++) {
        point_of(p, pts + 3 * p);
        dens[p] = density(p);
        for (int c = 0; c < 3; c++) v[3 * p + c] = vel(p, c);
        gh[p] = iblank(p) ? 0 : 2;
    }
    sb_printf(&b, "# vtk DataFile Version 3.0\ntest grid\n%s\nDATASET STRUCTURED_GRID\nDIMENSIONS %d %d %d\n",
              binary ? "BINARY" : "ASCII", NI, NJ, NK);
    const struct {
        const char *head;
        const double *v;
        size_t n;
        int type;
    } sec[] = {
        {f64 ? "POINTS 12 double\n" : "POINTS 12 float\n", pts, 3 * NP, f64 ? 8 : 4},
        {"METADATA\nINFORMATION 0\n\nCELL_DATA 2\nSCALARS cellvalue float 1\nLOOKUP_TABLE default\n", cells, 2, 4},
        {"POINT_DATA 12\nSCALARS density float\nLOOKUP_TABLE my_table\n", dens, NP, 4},
        {"FIELD FieldData 2\nVelocity 3 12 double\n", v, 3 * NP, 8},
        {"vtkGhostType 1 12 unsigned_char\n", gh, NP, 1},
    };
    for (size_t s = 0; s < sizeof sec / sizeof sec[0]; s++) {
        sb_printf(&b, "%s", sec[s].head);
        if (binary) {
            if (sec[s].type == 1)
                for (size_t k = 0; k < sec[s].n; k++) {
                    unsigned char c = (unsigned char)sec[s].v[k];
                    sb_put(&b, &c, 1);
                }
            else put_values(&b, sec[s].v, sec[s].n, sec[s].type, 1);
            sb_printf(&b, "\n");
        } else {
            for (size_t k = 0; k < sec[s].n; k++) sb_printf(&b, "%.17g%s", sec[s].v[k], k % 9 == 8 ? "\n" : " ");
            sb_printf(&b, "\n");
        }
    }
    return b;
}

static void check_grid_values(cvr_vtk *v, int f64, int legacy)
{
    int ni, nj, nk;
    cvr_vtk_dims(v, &ni, &nj, &nk);
    assert_int_equal(ni, NI);
    assert_int_equal(nj, NJ);
    assert_int_equal(nk, NK);
    const double *pts = cvr_vtk_points(v);
    for (int p = 0; p < NP; p++) {
        double want[3];
        point_of(p, want);
        for (int c = 0; c < 3; c++) assert_true(pts[3 * p + c] == want[c]);
    }
    assert_int_equal(cvr_vtk_points_type(v), f64 ? CVR_VTK_FLOAT64 : CVR_VTK_FLOAT32);
    assert_int_equal(cvr_vtk_num_arrays(v), 3);
    cvr_vtk_array_info a;
    assert_int_equal(cvr_vtk_array(v, 0, &a), CVR_OK);
    assert_string_equal(a.name, "density");
    assert_int_equal(a.components, 1);
    assert_int_equal(a.blanking, 0);
    for (int p = 0; p < NP; p++) assert_true(a.values[p] == density(p));
    assert_int_equal(cvr_vtk_array(v, 1, &a), CVR_OK);
    assert_string_equal(a.name, "Velocity");
    assert_int_equal(a.components, 3);
    assert_int_equal(a.type, CVR_VTK_FLOAT64);
    for (int p = 0; p < NP; p++)
        for (int c = 0; c < 3; c++) assert_true(a.values[3 * p + c] == vel(p, c));
    assert_int_equal(cvr_vtk_array(v, 2, &a), CVR_OK);
    assert_string_equal(a.name, legacy ? "vtkGhostType" : "IBLANK");
    assert_int_equal(a.blanking, 1);
    assert_int_equal(cvr_vtk_array(v, 3, &a), CVR_ERR_ARG);
    /* the grid: density by default, IBLANK 0 at point 5 */
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = NULL;
    assert_int_equal(cvr_vtk_to_grid(ctx, v, NULL, &g), CVR_OK);
    assert_string_equal(cvr_grid_scalar_name(g), "density");
    const int32_t *ib = cvr_grid_iblank(g);
    assert_non_null(ib);
    for (int p = 0; p < NP; p++) {
        assert_true(cvr_grid_scalar_const(g)[p] == density(p));
        assert_int_equal(ib[p], iblank(p));
    }
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

static void test_detect(void **state)
{
    (void)state;
    assert_int_equal(cvr_vtk_detect("# vtk DataFile Version 3.0\n", 27), CVR_VTK_LEGACY);
    assert_int_equal(cvr_vtk_detect("<?xml version=\"1.0\"?>", 21), CVR_VTK_XML);
    assert_int_equal(cvr_vtk_detect("\xEF\xBB\xBF  <VTKFile ", 14), CVR_VTK_XML);
    assert_int_equal(cvr_vtk_detect("\0\0\0\x28", 4), CVR_VTK_NONE);
    assert_int_equal(cvr_vtk_detect("# vtk", 5), CVR_VTK_NONE);
    assert_int_equal(cvr_vtk_detect(NULL, 0), CVR_VTK_NONE);
    assert_string_equal(cvr_vtk_type_name(CVR_VTK_UINT64), "UInt64");
    assert_null(cvr_vtk_type_name((cvr_vtk_type)99));
}

/* every encoding of .vts */
static void test_vts_encodings(void **state)
{
    (void)state;
    int n = 0;
    for (int format = 0; format < 3; format++)
        for (int app_b64 = 0; app_b64 < (format == 2 ? 2 : 1); app_b64++)
            for (int hs = 4; hs <= 8; hs += 4)
                for (int z = 0; z < (format == 0 ? 1 : 4); z++)
                    for (int big = 0; big < 2; big++)
                        for (int f64 = 0; f64 < 2; f64++) {
                            gen g = {format, app_b64, hs, z, big, f64, {format, -2 * big, 5 * z}};
                            sb f = make_vts(&g);
                            cvr_ctx *ctx = NULL;
                            assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
                            cvr_vtk *v = NULL;
                            cvr_status st = cvr_vtk_read_mem(ctx, "t.vts", f.p, f.n, &v);
                            if (st) fprintf(stderr, "format %d b64 %d hs %d z %d big %d f64 %d: %s\n", format, app_b64, hs, z,
                                            big, f64, cvr_ctx_errmsg(ctx));
                            assert_int_equal(st, CVR_OK);
                            assert_int_equal(cvr_vtk_file_format(v), CVR_VTK_XML);
                            int e[6];
                            cvr_vtk_extent(v, e);
                            assert_int_equal(e[0], g.origin[0]);
                            assert_int_equal(e[2], g.origin[1]);
                            assert_int_equal(e[5], g.origin[2] + NK - 1);
                            check_grid_values(v, f64, 0);
                            cvr_vtk_destroy(v);
                            cvr_ctx_destroy(ctx);
                            free(f.p);
                            n++;
                        }
    assert_int_equal(n, 8 + 32 + 64); /* every compressor: none, zlib, LZ4, LZMA */
}

static void test_vtk_legacy(void **state)
{
    (void)state;
    for (int binary = 0; binary < 2; binary++)
        for (int f64 = 0; f64 < 2; f64++) {
            sb f = make_vtk(binary, f64);
            cvr_ctx *ctx = NULL;
            assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
            cvr_vtk *v = NULL;
            cvr_status st = cvr_vtk_read_mem(ctx, "t.vtk", f.p, f.n, &v);
            if (st) fprintf(stderr, "binary %d f64 %d: %s\n", binary, f64, cvr_ctx_errmsg(ctx));
            assert_int_equal(st, CVR_OK);
            assert_int_equal(cvr_vtk_file_format(v), CVR_VTK_LEGACY);
            check_grid_values(v, f64, 1);
            cvr_vtk_destroy(v);
            cvr_ctx_destroy(ctx);
            free(f.p);
        }
}

static cvr_status load_array(const sb *f, const char *array, cvr_grid **g, char *msg, size_t cap)
{
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_vtk *v = NULL;
    cvr_status st = cvr_vtk_read_mem(ctx, "t.vts", f->p, f->n, &v);
    if (st == CVR_OK) st = cvr_vtk_to_grid(ctx, v, array, g);
    snprintf(msg, cap, "%s", cvr_ctx_errmsg(ctx));
    cvr_vtk_destroy(v);
    cvr_ctx_destroy(ctx);
    return st;
}

static void test_array_selection(void **state)
{
    (void)state;
    gen gn = {2, 0, 8, 0, 0, 1, {0, 0, 0}};
    sb f = make_vts(&gn);
    cvr_grid *g = NULL;
    char msg[1024];
    assert_int_equal(load_array(&f, "Velocity:magnitude", &g, msg, sizeof msg), CVR_OK);
    assert_string_equal(cvr_grid_scalar_name(g), "Velocity:magnitude");
    for (int p = 0; p < NP; p++) assert_true(cvr_grid_scalar_const(g)[p] == sqrt(6.0 * p * p));
    cvr_grid_destroy(g);
    assert_int_equal(load_array(&f, "Velocity:2", &g, msg, sizeof msg), CVR_OK);
    assert_string_equal(cvr_grid_scalar_name(g), "Velocity:2");
    for (int p = 0; p < NP; p++) assert_true(cvr_grid_scalar_const(g)[p] == 2.0 * p);
    cvr_grid_destroy(g);
    assert_int_equal(load_array(&f, "IBLANK", &g, msg, sizeof msg), CVR_OK); /* explicit: allowed */
    cvr_grid_destroy(g);
    assert_int_equal(load_array(&f, "pressure", &g, msg, sizeof msg), CVR_ERR_ARG);
    assert_null(g);
    assert_non_null(strstr(msg, "t.vts: no point array 'pressure'"));
    assert_non_null(strstr(msg, "density, Velocity:magnitude|0..2, IBLANK"));
    assert_int_equal(load_array(&f, "Velocity", &g, msg, sizeof msg), CVR_ERR_ARG);
    assert_non_null(strstr(msg, "Velocity:magnitude"));
    assert_int_equal(load_array(&f, "Velocity:3", &g, msg, sizeof msg), CVR_ERR_ARG);
    assert_int_equal(load_array(&f, "Velocity:x", &g, msg, sizeof msg), CVR_ERR_ARG);
    assert_int_equal(load_array(&f, "density:0", &g, msg, sizeof msg), CVR_OK);
    cvr_grid_destroy(g);
    free(f.p);
}

static int same_bits(const double *a, const double *b, size_t n) { return memcmp(a, b, n * sizeof *a) == 0; }

/* W2 and C1: read, write every array again (as cvr convert does), read back: the same bits;
 * writing the result again gives the same bytes. */
static void test_round_trip(void **state)
{
    (void)state;
    char in[600], out1[600], out2[600];
    for (int z = 0; z < 2; z++)
        for (int f64 = 0; f64 < 2; f64++) {
            gen gn = {1, 0, 4, 1, 1, f64, {2, 3, -4}};
            sb f = make_vts(&gn);
            snprintf(in, sizeof in, "%s/rt.vts", tu_tmpdir());
            snprintf(out1, sizeof out1, "%s/rt1.vts", tu_tmpdir());
            snprintf(out2, sizeof out2, "%s/rt2.vts", tu_tmpdir());
            assert_int_equal(tu_write_file(in, f.p, f.n), 0);
            free(f.p);
            cvr_ctx *ctx = NULL;
            assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
            cvr_vtk *v[3] = {NULL, NULL, NULL};
            const char *paths[3] = {in, out1, out2};
            for (int r = 0; r < 3; r++) {
                assert_int_equal(cvr_vtk_read(ctx, paths[r], &v[r]), CVR_OK);
                if (r == 2) break;
                cvr_grid *g = NULL;
                assert_int_equal(cvr_vtk_to_grid(ctx, v[r], "Velocity:1", &g), CVR_OK);
                cvr_vts_array arr[8];
                int na = cvr_vtk_num_arrays(v[r]);
                for (int a = 0; a < na; a++) {
                    cvr_vtk_array_info ai;
                    assert_int_equal(cvr_vtk_array(v[r], a, &ai), CVR_OK);
                    arr[a] = (cvr_vts_array){ai.name, ai.components, ai.type == CVR_VTK_FLOAT32 ? CVR_VTK_AUTO : ai.type,
                                             ai.values, 0};
                }
                cvr_vts_write_opts o = CVR_VTS_WRITE_OPTS_INIT;
                int e[6];
                cvr_vtk_extent(v[r], e);
                o.compress = z;
                o.extent_origin[0] = e[0];
                o.extent_origin[1] = e[2];
                o.extent_origin[2] = e[4];
                o.arrays = arr;
                o.narrays = na;
                o.points_type = cvr_vtk_points_type(v[r]) == CVR_VTK_FLOAT64 ? CVR_VTK_FLOAT64 : CVR_VTK_AUTO;
                assert_int_equal(cvr_vts_write(ctx, paths[r + 1], g, &o), CVR_OK);
                cvr_grid_destroy(g);
            }
            for (int r = 1; r < 3; r++) {
                int e0[6], e1[6];
                cvr_vtk_extent(v[0], e0);
                cvr_vtk_extent(v[r], e1);
                assert_memory_equal(e0, e1, sizeof e0);
                assert_int_equal(cvr_vtk_points_type(v[r]), cvr_vtk_points_type(v[0]));
                assert_true(same_bits(cvr_vtk_points(v[0]), cvr_vtk_points(v[r]), 3 * NP));
                assert_int_equal(cvr_vtk_num_arrays(v[r]), cvr_vtk_num_arrays(v[0]));
                for (int a = 0; a < cvr_vtk_num_arrays(v[0]); a++) {
                    cvr_vtk_array_info x, y;
                    cvr_vtk_array(v[0], a, &x);
                    cvr_vtk_array(v[r], a, &y);
                    assert_string_equal(x.name, y.name);
                    assert_int_equal(x.type, y.type);
                    assert_int_equal(x.components, y.components);
                    assert_true(same_bits(x.values, y.values, (size_t)x.components * NP));
                }
            }
            size_t l1 = 0, l2 = 0;
            unsigned char *b1 = tu_read_file(out1, &l1), *b2 = tu_read_file(out2, &l2);
            assert_non_null(b1);
            assert_non_null(b2);
            assert_int_equal(l1, l2);
            assert_memory_equal(b1, b2, l1);
            free(b1);
            free(b2);
            for (int r = 0; r < 3; r++) cvr_vtk_destroy(v[r]);
            cvr_ctx_destroy(ctx);
        }
}

/* the default arrays of the writer: scalar, IBLANK, vtkGhostType; read back the same grid */
static void test_write_grid(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = NULL, *h = NULL;
    assert_int_equal(cvr_grid_synthetic(ctx, "ogrid:5x9x3", &g), CVR_OK);
    int32_t *ib = NULL;
    assert_int_equal(cvr_grid_enable_iblank(ctx, g, &ib), CVR_OK);
    ib[3] = 0;
    ib[7] = -1;
    ib[8] = 2;
    assert_int_equal(cvr_grid_finalize(ctx, g), CVR_OK);
    char path[600];
    snprintf(path, sizeof path, "%s/og.vts", tu_tmpdir());
    cvr_vts_write_opts o = CVR_VTS_WRITE_OPTS_INIT;
    o.compress = 1;
    assert_int_equal(cvr_vts_write(ctx, path, g, &o), CVR_OK);
    assert_int_equal(cvr_vtk_load(ctx, path, NULL, &h), CVR_OK);
    size_t np = cvr_grid_num_points(g);
    assert_int_equal(cvr_grid_num_points(h), np);
    assert_true(same_bits(cvr_grid_xyz_const(g), cvr_grid_xyz_const(h), 3 * np));
    assert_true(same_bits(cvr_grid_scalar_const(g), cvr_grid_scalar_const(h), np));
    assert_memory_equal(cvr_grid_iblank(g), cvr_grid_iblank(h), np * sizeof(int32_t));
    assert_string_equal(cvr_grid_scalar_name(h), cvr_grid_scalar_name(g));
    cvr_grid_destroy(h);
    /* vtkGhostType alone (as ParaView writes it) blanks the same points */
    cvr_vtk *v = NULL;
    assert_int_equal(cvr_vtk_read(ctx, path, &v), CVR_OK);
    assert_int_equal(cvr_vtk_num_arrays(v), 3);
    cvr_vtk_array_info ai;
    cvr_vtk_array(v, 2, &ai);
    assert_string_equal(ai.name, "vtkGhostType");
    assert_int_equal(ai.type, CVR_VTK_UINT8);
    for (size_t p = 0; p < np; p++) assert_true(ai.values[p] == (ib[p] == 0 ? 2.0 : 0.0));
    cvr_vtk_destroy(v);
    /* integer types must hold the values */
    double bad[2 * 9 * 5 * 3];
    for (size_t p = 0; p < np; p++) bad[p] = p == 4 ? 300.0 : 1.0;
    cvr_vts_array a = {"u8", 1, CVR_VTK_UINT8, bad, 0};
    o.arrays = &a;
    o.narrays = 1;
    assert_int_equal(cvr_vts_write(ctx, path, g, &o), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "value 4 (300) cannot be written as UInt8"));
    snprintf(path, sizeof path, "%s/no/such/dir.vts", tu_tmpdir());
    assert_int_equal(cvr_vts_write(ctx, path, g, NULL), CVR_ERR_IO);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

static void test_limits(void **state)
{
    (void)state;
    gen gn = {0, 0, 4, 0, 0, 0, {0, 0, 0}};
    sb f = make_vts(&gn);
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_limits lim = {0, 11, 0, 0, 0};
    assert_int_equal(cvr_ctx_set_limits(ctx, &lim), CVR_OK);
    cvr_vtk *v = NULL;
    assert_int_equal(cvr_vtk_read_mem(ctx, "t.vts", f.p, f.n, &v), CVR_ERR_LIMIT);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "limit max_points: 12 asked, 11 allowed"));
    lim.max_points = 0;
    lim.max_file_bytes = 100;
    assert_int_equal(cvr_ctx_set_limits(ctx, &lim), CVR_OK);
    assert_int_equal(cvr_vtk_read_mem(ctx, "t.vts", f.p, f.n, &v), CVR_ERR_LIMIT);
    char path[600];
    snprintf(path, sizeof path, "%s/lim.vts", tu_tmpdir());
    assert_int_equal(tu_write_file(path, f.p, f.n), 0);
    assert_int_equal(cvr_vtk_read(ctx, path, &v), CVR_ERR_LIMIT);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "max_file_bytes"));
    assert_null(v);
    cvr_ctx_destroy(ctx);
    free(f.p);
}

/* The first occurrence of s in f (binary files hold NUL bytes: no strstr). */
static char *find(const sb *f, const char *s)
{
    size_t m = strlen(s);
    for (size_t i = 0; i + m <= f->n; i++)
        if (!memcmp(f->p + i, s, m)) return f->p + i;
    return NULL;
}

/* Replace the first occurrence of `from` in f by `to` (same length or not). */
static sb edited(const sb *f, const char *from, const char *to)
{
    char *at = find(f, from);
    assert_non_null(at);
    sb o = {0};
    sb_put(&o, f->p, (size_t)(at - f->p));
    sb_put(&o, to, strlen(to));
    size_t rest = (size_t)(at - f->p) + strlen(from);
    sb_put(&o, f->p + rest, f->n - rest);
    return o;
}

static void expect_error(const sb *f, const char *name, cvr_status want, const char *m1, const char *m2)
{
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_vtk *v = NULL;
    cvr_status st = cvr_vtk_read_mem(ctx, name, f->p, f->n, &v);
    if (st != want || (m1 && !strstr(cvr_ctx_errmsg(ctx), m1)) || (m2 && !strstr(cvr_ctx_errmsg(ctx), m2)))
        fprintf(stderr, "got %s: %s (wanted %s, '%s', '%s')\n", cvr_status_str(st), cvr_ctx_errmsg(ctx),
                cvr_status_str(want), m1 ? m1 : "", m2 ? m2 : "");
    assert_int_equal(st, want);
    assert_null(v);
    if (m1) assert_non_null(strstr(cvr_ctx_errmsg(ctx), m1));
    if (m2) assert_non_null(strstr(cvr_ctx_errmsg(ctx), m2));
    cvr_ctx_destroy(ctx);
}

static void test_bad_vts(void **state)
{
    (void)state;
    /* truncated base64: an inline binary array cut inside a quartet */
    gen gb = {1, 0, 4, 0, 0, 0, {0, 0, 0}};
    sb f = make_vts(&gb);
    char *da = strstr(f.p, "Name=\"density\"");
    assert_non_null(da);
    char *txt = strchr(da, '>') + 1;
    while (*txt == ' ' || *txt == '\n') txt++;
    char *endt = strstr(txt, "\n");
    memmove(endt - 1, endt, strlen(endt) + 1); /* the last base64 character cut: 71 of 72 */
    f.n = strlen(f.p);
    expect_error(&f, "b.vts", CVR_ERR_FORMAT, "b.vts: line 6: DataArray 'density'",
                 "truncated base64 (an incomplete quartet at character 79)");
    free(f.p);
    /* far too little base64 for the extent: refused before anything is allocated */
    f = make_vts(&gb);
    da = strstr(f.p, "Name=\"density\"");
    txt = strchr(da, '>') + 1;
    while (*txt == ' ' || *txt == '\n') txt++;
    endt = strstr(txt, "\n");
    memmove(txt + 3, endt, strlen(endt) + 1);
    f.n = strlen(f.p);
    expect_error(&f, "b.vts", CVR_ERR_TRUNCATED, "b.vts: line 6: DataArray 'density': the data holds at most 18 bytes, "
                 "the extent needs 48 (1 component(s) x 12 points x 4 bytes)", NULL);
    free(f.p);
    /* a bad base64 character */
    f = make_vts(&gb);
    da = strstr(f.p, "Name=\"Velocity\"");
    txt = strchr(da, '>') + 1;
    while (*txt == ' ' || *txt == '\n') txt++;
    txt[5] = '*';
    expect_error(&f, "b.vts", CVR_ERR_FORMAT, "line 9: DataArray 'Velocity'", "bad base64 character 0x2a");
    free(f.p);
    /* a zlib block that does not inflate to its stated size: the header claims a larger last block */
    gen gz = {2, 0, 8, 1, 0, 1, {0, 0, 0}};
    f = make_vts(&gz);
    char *us = strstr(f.p, "   _") + 4; /* density: 96 bytes in blocks of 40: last block 16 */
    assert_int_equal((unsigned char)us[16], 16);
    us[16] = 17;
    us[8] = 41; /* and a block size to match: 2 * 41 + 17 != 96, so the sizes are caught first */
    expect_error(&f, "z.vts", CVR_ERR_MISMATCH, "z.vts: byte ", "does not give the 96 bytes");
    us[8] = 40;
    us[16] = 16;
    /* corrupt the first compressed block's data */
    us[3 * 8 + 3 * 8 + 5] ^= 0x55;
    expect_error(&f, "z.vts", CVR_ERR_FORMAT, "zlib block 0 of 3", "does not inflate to its stated 40 bytes");
    free(f.p);
    /* the extent disagrees with the array lengths */
    gen ga = {0, 0, 4, 0, 0, 0, {0, 0, 0}};
    f = make_vts(&ga);
    sb e = edited(&f, "<Piece Extent=\"0 2 0 1 0 1\"", "<Piece Extent=\"0 3 0 1 0 1\"");
    expect_error(&e, "e.vts", CVR_ERR_MISMATCH, "e.vts: line 30: DataArray 'Points': 36 values, the extent needs 48", NULL);
    free(e.p);
    e = edited(&f, "<Piece Extent=\"0 2 0 1 0 1\"", "<Piece Extent=\"0 2 0 0 0 1\"");
    expect_error(&e, "e.vts", CVR_ERR_DIMS, "e.vts: line 4: Piece Extent", "1 point(s) along j");
    free(e.p);
    free(f.p);
    /* non-finite coordinates, in the Points array itself */
    f = make_vts(&ga);
    char *pts = strstr(f.p, "Name=\"Points\"");
    char *num = strchr(pts, '>') + 1;
    while (*num == ' ' || *num == '\n') num++;
    sb head = {0};
    sb_put(&head, f.p, (size_t)(num - f.p));
    sb_printf(&head, "inf");
    char *after = num;
    while (*after != ' ') after++;
    sb_put(&head, after, strlen(after));
    expect_error(&head, "n.vts", CVR_ERR_NONFINITE, "n.vts: line ", "point 0 (i,j,k = 0,0,0) has a non-finite x coordinate");
    free(head.p);
    free(f.p);
    /* appended: an offset past the end, a truncated appended section */
    gen gp = {2, 0, 4, 0, 0, 0, {0, 0, 0}};
    f = make_vts(&gp);
    e = edited(&f, "offset=\"0\"", "offset=\"99999\"");
    expect_error(&e, "a.vts", CVR_ERR_TRUNCATED, "line 6: DataArray 'density': appended offset 99999 is past the end", NULL);
    free(e.p);
    char *u = strstr(f.p, "   _") + 4;
    size_t cut = (size_t)(u - f.p) + 396 + 20; /* inside Points (offset 396; read first) */
    sb t = {0};
    sb_put(&t, f.p, cut);
    expect_error(&t, "a.vts", CVR_ERR_TRUNCATED, "a.vts: byte ", "DataArray 'Points': the data holds at most 20 bytes");
    free(t.p);
    /* compressed: the blocks the header lists are cut short */
    {
        gen gc = {2, 0, 8, 1, 0, 1, {0, 0, 0}};
        sb c = make_vts(&gc);
        char *po = strstr(strstr(c.p, "Name=\"Points\""), "offset=\"") + 8;
        size_t off = (size_t)strtoul(po, NULL, 10);
        char *cu = strstr(c.p, "   _") + 4;
        sb ct = {0};
        sb_put(&ct, c.p, (size_t)(cu - c.p) + off + 8 * 6 + 10); /* 4 blocks: 7 header words (56 bytes), then 2 */
        expect_error(&ct, "c.vts", CVR_ERR_TRUNCATED, "c.vts: byte ", "the data ends after");
        free(ct.p);
        free(c.p);
    }
    /* a header whose size disagrees with the extent */
    u[0] = 44;
    expect_error(&f, "a.vts", CVR_ERR_MISMATCH, "the header gives 44 bytes, the extent needs 48", NULL);
    free(f.p);
    /* XML errors and unsupported files name the line */
    f = make_vts(&ga);
    e = edited(&f, "</PointData>", "</PointDat>");
    expect_error(&e, "x.vts", CVR_ERR_FORMAT, "x.vts: line 25: XML: mismatched tag", NULL);
    free(e.p);
    e = edited(&f, "type=\"StructuredGrid\"", "type=\"UnstructuredGrid\"");
    expect_error(&e, "x.vts", CVR_ERR_FORMAT, "x.vts: line 2: VTKFile type 'UnstructuredGrid'", NULL);
    free(e.p);
    e = edited(&f, "<VTKFile ", "<VTKFile compressor=\"vtkZstdDataCompressor\" ");
    expect_error(&e, "x.vts", CVR_ERR_FORMAT, "compressor 'vtkZstdDataCompressor' is not supported",
                 "(vtkZLibDataCompressor, vtkLZ4DataCompressor, vtkLZMADataCompressor are)");
    free(e.p);
    e = edited(&f, "type=\"Int32\"", "type=\"Bit\"");
    expect_error(&e, "x.vts", CVR_ERR_FORMAT, "x.vts: line 20: DataArray 'IBLANK': type 'Bit'", NULL);
    free(e.p);
    e = edited(&f, "2.75", "2.75x");
    expect_error(&e, "x.vts", CVR_ERR_FORMAT, "x.vts: line 6: DataArray 'density': value 10 is not a number ('x')", NULL);
    free(e.p);
    free(f.p);
    sb junk = {0};
    sb_printf(&junk, "PLOT3D?");
    expect_error(&junk, "j.bin", CVR_ERR_FORMAT, "j.bin: byte 0: not a VTK file", NULL);
    free(junk.p);
}

static void test_bad_vtk(void **state)
{
    (void)state;
    sb f = make_vtk(1, 0);
    sb t = {0};
    char *pd = find(&f, "POINT_DATA");
    assert_non_null(pd);
    sb_put(&t, f.p, (size_t)(pd - f.p) + 60); /* inside the density values */
    expect_error(&t, "t.vtk", CVR_ERR_TRUNCATED, "t.vtk: byte ", "'density' needs 12 values");
    free(t.p);
    sb e = edited(&f, "POINT_DATA 12", "POINT_DATA 13");
    expect_error(&e, "t.vtk", CVR_ERR_MISMATCH, "POINT_DATA 13, the grid has 12 points", NULL);
    free(e.p);
    e = edited(&f, "POINTS 12", "POINTS 11");
    expect_error(&e, "t.vtk", CVR_ERR_MISMATCH, "t.vtk: byte 85: POINTS 11, DIMENSIONS 3 x 2 x 2 give 12", NULL);
    free(e.p);
    e = edited(&f, "Velocity 3 12", "Velocity 3 10");
    expect_error(&e, "t.vtk", CVR_ERR_MISMATCH, "FIELD array 'Velocity' has 10 tuples, the grid 12 points", NULL);
    free(e.p);
    e = edited(&f, "STRUCTURED_GRID", "RECTILINEAR_GRID");
    expect_error(&e, "t.vtk", CVR_ERR_FORMAT, "DATASET RECTILINEAR_GRID: only STRUCTURED_GRID is read", NULL);
    free(e.p);
    e = edited(&f, "float\n", "bit\n");
    expect_error(&e, "t.vtk", CVR_ERR_FORMAT, "data type 'bit' is not read", NULL);
    free(e.p);
    e = edited(&f, "DIMENSIONS 3 2 2", "DIMENSIONS 3 1 4");
    expect_error(&e, "t.vtk", CVR_ERR_DIMS, "1 point(s) along j", NULL);
    free(e.p);
    free(f.p);
    f = make_vtk(0, 1);
    e = edited(&f, "POINTS 12 double\n0 ", "POINTS 12 double\nnan ");
    expect_error(&e, "t.vtk", CVR_ERR_NONFINITE, "t.vtk: byte 101: point 0 (i,j,k = 0,0,0) has a non-finite x coordinate", NULL);
    free(e.p);
    free(f.p);
}

/* ---- issue 28: what VTK's own writers write ---- */

static cvr_vtk *read_ok(const sb *f, const char *name)
{
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_vtk *v = NULL;
    cvr_status st = cvr_vtk_read_mem(ctx, name, f->p, f->n, &v);
    if (st) fprintf(stderr, "%s: %s\n", name, cvr_ctx_errmsg(ctx));
    assert_int_equal(st, CVR_OK);
    cvr_ctx_destroy(ctx);
    return v;
}

static cvr_grid *grid_ok(const cvr_vtk *v)
{
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = NULL;
    assert_int_equal(cvr_vtk_to_grid(ctx, v, NULL, &g), CVR_OK);
    cvr_ctx_destroy(ctx);
    return g;
}

/* A1: ascii Float32 values are stored as floats (VTK's istream >> float), so an ascii file and a
 * binary one of the same data hold the same bits; integers must be integers of their type. */
static void test_ascii_declared_type(void **state)
{
    (void)state;
    gen ga = {0, 0, 4, 0, 0, 0, {0, 0, 0}};
    sb f = make_vts(&ga);
    sb e = edited(&f, "2.75", "0.1");
    cvr_vtk *v = read_ok(&e, "a.vts");
    cvr_vtk_array_info a;
    assert_int_equal(cvr_vtk_array(v, 0, &a), CVR_OK);
    assert_true(a.values[9] == (double)0.1f);
    assert_true(a.values[9] != 0.1);
    cvr_vtk_destroy(v);
    free(e.p);
    /* Float64 keeps the double */
    gen g64 = {0, 0, 4, 0, 0, 1, {0, 0, 0}};
    sb f64 = make_vts(&g64);
    e = edited(&f64, "2.75", "0.1");
    v = read_ok(&e, "a.vts");
    assert_int_equal(cvr_vtk_array(v, 0, &a), CVR_OK);
    assert_true(a.values[9] == 0.1);
    cvr_vtk_destroy(v);
    free(e.p);
    free(f64.p);
    /* an Int32 value that is not an integer */
    e = edited(&f, "0\n          1 ", "0\n          1.5 ");
    expect_error(&e, "i.vts", CVR_ERR_FORMAT, "DataArray 'IBLANK': value 6 is '1.5', not a Int32", NULL);
    free(e.p);
    free(f.p);
    /* legacy ASCII: the same */
    sb l = make_vtk(0, 0);
    e = edited(&l, "2.75", "0.1");
    v = read_ok(&e, "a.vtk");
    assert_int_equal(cvr_vtk_array(v, 0, &a), CVR_OK);
    assert_string_equal(a.name, "density");
    assert_true(a.values[9] == (double)0.1f);
    cvr_vtk_destroy(v);
    free(e.p);
    free(l.p);
}

/* L4: METADATA (INFORMATION) after an array inside a FIELD, as vtkDataWriter writes it */
static void test_legacy_field_metadata(void **state)
{
    (void)state;
    for (int binary = 0; binary < 2; binary++) {
        sb f = make_vtk(binary, 0);
        sb e = edited(&f, "vtkGhostType 1 12 unsigned_char",
                      "METADATA\nINFORMATION 1\nNAME L2_NORM_RANGE LOCATION vtkDataArray\nDATA 2 0 22.45\n\n"
                      "vtkGhostType 1 12 unsigned_char");
        cvr_vtk *v = read_ok(&e, "m.vtk");
        check_grid_values(v, 0, 1);
        /* cell data are kept: CELL_DATA 2 (cellvalue) */
        assert_int_equal(cvr_vtk_num_arrays_at(v, CVR_VTK_CELL_DATA), 1);
        cvr_vtk_array_info a;
        size_t nt = 0;
        assert_int_equal(cvr_vtk_array_at(v, CVR_VTK_CELL_DATA, 0, &a, &nt), CVR_OK);
        assert_string_equal(a.name, "cellvalue");
        assert_int_equal(nt, 2);
        assert_true(a.values[0] == 7.0 && a.values[1] == 8.0);
        cvr_vtk_destroy(v);
        free(e.p);
        /* CELL_DATA with a count that is not the grid's cells */
        e = edited(&f, "CELL_DATA 2", "CELL_DATA 3");
        expect_error(&e, "c.vtk", CVR_ERR_MISMATCH, "CELL_DATA 3, the grid has 2 cells", NULL);
        free(e.p);
        free(f.p);
    }
}

/* K1: IBlank (vtkMultiBlockPLOT3DReader's name) and cell vtkGhostType HIDDENCELL */
static void test_blanking_as_vtk(void **state)
{
    (void)state;
    gen ga = {0, 0, 4, 0, 0, 0, {0, 0, 0}};
    sb f = make_vts(&ga);
    sb e = edited(&f, "Name=\"IBLANK\"", "Name=\"IBlank\"");
    cvr_vtk *v = read_ok(&e, "ib.vts");
    cvr_vtk_array_info a;
    assert_int_equal(cvr_vtk_array(v, 2, &a), CVR_OK);
    assert_int_equal(a.blanking, 1);
    cvr_grid *g = grid_ok(v);
    assert_string_equal(cvr_grid_scalar_name(g), "density"); /* not IBlank */
    assert_non_null(cvr_grid_iblank(g));
    for (int p = 0; p < NP; p++) assert_int_equal(cvr_grid_iblank(g)[p], iblank(p));
    assert_int_equal(cvr_grid_cell_blanked(g, 1), 1); /* point 5 is a corner of cell 1 only */
    assert_int_equal(cvr_grid_cell_blanked(g, 0), 0);
    assert_null(cvr_grid_cell_hidden(g));
    cvr_grid_destroy(g);
    cvr_vtk_destroy(v);
    free(e.p);
    /* a hidden cell: cell 0 by HIDDENCELL (32), cell 1 by its point */
    static const char cell_c[] = "<DataArray type=\"Float32\" Name=\"c\" format=\"ascii\">1 2</DataArray>";
    e = edited(&f, cell_c, "<DataArray type=\"UInt8\" Name=\"vtkGhostType\" format=\"ascii\">32 0</DataArray>");
    v = read_ok(&e, "hc.vts");
    size_t nt = 0;
    assert_int_equal(cvr_vtk_array_at(v, CVR_VTK_CELL_DATA, 0, &a, &nt), CVR_OK);
    assert_int_equal(a.blanking, 1);
    g = grid_ok(v);
    assert_non_null(cvr_grid_cell_hidden(g));
    assert_int_equal(cvr_grid_cell_blanked(g, 0), 1);
    assert_int_equal(cvr_grid_cell_blanked(g, 1), 1);
    /* the writer keeps the hidden cell (W4): read back, cell 0 is still hidden */
    char path[1024];
    snprintf(path, sizeof path, "%s/hc.vts", tu_tmpdir());
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(cvr_vts_write(ctx, path, g, NULL), CVR_OK);
    cvr_vtk *w = NULL;
    assert_int_equal(cvr_vtk_read(ctx, path, &w), CVR_OK);
    assert_int_equal(cvr_vtk_num_arrays_at(w, CVR_VTK_CELL_DATA), 1);
    assert_int_equal(cvr_vtk_array_at(w, CVR_VTK_CELL_DATA, 0, &a, &nt), CVR_OK);
    assert_string_equal(a.name, "vtkGhostType");
    assert_int_equal(a.type, CVR_VTK_UINT8);
    assert_true(a.values[0] == 32.0 && a.values[1] == 0.0);
    cvr_grid *g2 = grid_ok(w);
    assert_int_equal(cvr_grid_cell_blanked(g2, 0), 1);
    cvr_grid_destroy(g2);
    cvr_vtk_destroy(w);
    remove(path);
    cvr_ctx_destroy(ctx);
    cvr_grid_destroy(g);
    cvr_vtk_destroy(v);
    free(e.p);
    /* no hidden bit: no mask, cell 0 drawn */
    e = edited(&f, cell_c, "<DataArray type=\"UInt8\" Name=\"vtkGhostType\" format=\"ascii\">1 0</DataArray>");
    v = read_ok(&e, "hc.vts");
    g = grid_ok(v);
    assert_null(cvr_grid_cell_hidden(g));
    assert_int_equal(cvr_grid_cell_blanked(g, 0), 0);
    cvr_grid_destroy(g);
    cvr_vtk_destroy(v);
    free(e.p);
    /* point vtkGhostType and IBLANK together: a point hidden by either is a hole */
    e = edited(&f, "</PointData>", "<DataArray type=\"UInt8\" Name=\"vtkGhostType\" format=\"ascii\">2 0 0 0 0 0 0 0 0 0 0 0</DataArray></PointData>");
    v = read_ok(&e, "pg.vts");
    g = grid_ok(v);
    assert_int_equal(cvr_grid_iblank(g)[0], 0);
    assert_int_equal(cvr_grid_iblank(g)[5], 0);
    assert_int_equal(cvr_grid_cell_blanked(g, 0), 1);
    cvr_grid_destroy(g);
    cvr_vtk_destroy(v);
    free(e.p);
    free(f.p);
}

/* X6: pieces of one extent merged; FieldData kept */
static void test_pieces(void **state)
{
    (void)state;
    /* the test grid (3 x 2 x 2) as two pieces along i, sharing the plane i = 1 */
    sb x = {0};
    sb_printf(&x, "<?xml version=\"1.0\"?>\n<VTKFile type=\"StructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
                  "  <StructuredGrid WholeExtent=\"0 2 0 1 0 1\">\n    <FieldData>\n"
                  "      <DataArray type=\"Float32\" Name=\"Properties\" NumberOfTuples=\"3\" format=\"ascii\">1 2.5 1000</DataArray>\n"
                  "      <Array type=\"String\" Name=\"note\" NumberOfTuples=\"1\" format=\"ascii\">104 105 0</Array>\n"
                  "    </FieldData>\n");
    for (int piece = 0; piece < 2; piece++) {
        int i0 = piece, i1 = piece + 1;
        sb_printf(&x, "    <Piece Extent=\"%d %d 0 1 0 1\">\n      <PointData>\n        <DataArray type=\"Float64\" Name=\"density\" format=\"ascii\">", i0, i1);
        for (int k = 0; k < NK; k++)
            for (int j = 0; j < NJ; j++)
                for (int i = i0; i <= i1; i++) sb_printf(&x, "%.17g ", density(i + NI * (j + NJ * k)));
        sb_printf(&x, "</DataArray>\n      </PointData>\n      <CellData>\n        <DataArray type=\"Int32\" Name=\"cid\" format=\"ascii\">%d</DataArray>\n"
                      "      </CellData>\n      <Points>\n        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">", 10 + piece);
        for (int k = 0; k < NK; k++)
            for (int j = 0; j < NJ; j++)
                for (int i = i0; i <= i1; i++) {
                    double xyz[3];
                    point_of(i + NI * (j + NJ * k), xyz);
                    sb_printf(&x, "%.17g %.17g %.17g ", xyz[0], xyz[1], xyz[2]);
                }
        sb_printf(&x, "</DataArray>\n      </Points>\n    </Piece>\n");
    }
    sb_printf(&x, "  </StructuredGrid>\n</VTKFile>\n");
    cvr_vtk *v = read_ok(&x, "two.vts");
    assert_int_equal(cvr_vtk_num_pieces(v), 2);
    int ni, nj, nk;
    cvr_vtk_dims(v, &ni, &nj, &nk);
    assert_int_equal(ni, NI);
    assert_int_equal(nj, NJ);
    assert_int_equal(nk, NK);
    for (int p = 0; p < NP; p++) {
        double want[3];
        point_of(p, want);
        for (int c = 0; c < 3; c++) assert_true(cvr_vtk_points(v)[3 * p + c] == want[c]);
    }
    cvr_vtk_array_info a;
    size_t nt = 0;
    assert_int_equal(cvr_vtk_array(v, 0, &a), CVR_OK);
    for (int p = 0; p < NP; p++) assert_true(a.values[p] == density(p));
    assert_int_equal(cvr_vtk_array_at(v, CVR_VTK_CELL_DATA, 0, &a, &nt), CVR_OK);
    assert_int_equal(nt, 2);
    assert_true(a.values[0] == 10.0 && a.values[1] == 11.0);
    assert_int_equal(cvr_vtk_num_arrays_at(v, CVR_VTK_FIELD_DATA), 1); /* the String array is dropped */
    assert_int_equal(cvr_vtk_array_at(v, CVR_VTK_FIELD_DATA, 0, &a, &nt), CVR_OK);
    assert_string_equal(a.name, "Properties");
    assert_int_equal(nt, 3);
    assert_true(a.values[1] == 2.5);
    cvr_vtk_destroy(v);
    /* a gap: the second piece moved off by one */
    sb e = edited(&x, "<Piece Extent=\"1 2 0 1 0 1\">", "<Piece Extent=\"1 2 0 1 1 2\">");
    expect_error(&e, "gap.vts", CVR_ERR_MISMATCH, "is not inside the whole extent", NULL);
    free(e.p);
    e = edited(&x, "WholeExtent=\"0 2 0 1 0 1\"", "WholeExtent=\"0 3 0 1 0 1\"");
    expect_error(&e, "gap.vts", CVR_ERR_MISMATCH, "the pieces do not cover the whole extent: point (3, 0, 0) is in none", NULL);
    free(e.p);
    e = edited(&x, "Name=\"cid\"", "Name=\"other\"");
    expect_error(&e, "gap.vts", CVR_ERR_MISMATCH, "piece 1: cell array 0 is 'cid'", NULL);
    free(e.p);
    /* the extent message says what it found (issue 28, item 7) */
    e = edited(&x, "WholeExtent=\"0 2 0 1 0 1\"", "WholeExtent=\"0 2000000000 0 1 0 1\"");
    expect_error(&e, "big.vts", CVR_ERR_FORMAT, "expected 6 integers: integer 2 (2000000000) is outside [-1000000000, 1000000000]", NULL);
    free(e.p);
    free(x.p);
}

/* E2 (src/grid/plot3d.c): a VTK file given as PLOT3D says to use --grid-file */
static void test_plot3d_sees_vtk(void **state)
{
    (void)state;
    static const char vtm[] = "<?xml version=\"1.0\"?>\n<VTKFile type=\"vtkMultiBlockDataSet\" version=\"1.0\">\n";
    static const char leg[] = "# vtk DataFile Version 5.1\nx\nASCII\n";
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = NULL;
    assert_int_equal(cvr_plot3d_load_mem(ctx, "two.vtm", vtm, sizeof vtm - 1, NULL, NULL, 0, NULL, &g, NULL, NULL), CVR_ERR_FORMAT);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "two.vtm: byte 0: this is a VTK XML file, not PLOT3D: load it with --grid-file"));
    assert_int_equal(cvr_plot3d_load_mem(ctx, "l.vtk", leg, sizeof leg - 1, NULL, NULL, 0, NULL, &g, NULL, NULL), CVR_ERR_FORMAT);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "this is a legacy VTK file"));
    assert_null(g);
    cvr_ctx_destroy(ctx);
}

/* Every prefix and, at a stride, every byte set to a few values: an error or a grid, never a crash
 * (the sanitizer builds run this too). */
static void fuzz_file(const sb *f)
{
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    unsigned char *b = malloc(f->n + 1);
    assert_non_null(b);
    for (size_t len = 0; len < f->n; len++) {
        cvr_vtk *v = NULL;
        if (cvr_vtk_read_mem(ctx, "p", f->p, len, &v) == CVR_OK) cvr_vtk_destroy(v);
    }
    static const unsigned char vals[] = {0x00, 0xff, '<', '9', '='};
    for (size_t at = 0; at < f->n; at += 1 + f->n / 600) {
        for (size_t k = 0; k < sizeof vals; k++) {
            memcpy(b, f->p, f->n);
            b[at] = vals[k];
            cvr_vtk *v = NULL;
            if (cvr_vtk_read_mem(ctx, "c", b, f->n, &v) == CVR_OK) {
                cvr_grid *g = NULL;
                if (cvr_vtk_to_grid(ctx, v, NULL, &g) == CVR_OK) cvr_grid_destroy(g);
                cvr_vtk_destroy(v);
            }
        }
    }
    free(b);
    cvr_ctx_destroy(ctx);
}

static void test_corruption(void **state)
{
    (void)state;
    const gen gs[] = {{0, 0, 4, 0, 0, 0, {0, 0, 0}}, {1, 0, 8, 1, 1, 1, {0, 0, 0}}, {2, 0, 4, 1, 0, 0, {0, 0, 0}},
                      {2, 1, 8, 0, 1, 1, {0, 0, 0}}};
    for (size_t k = 0; k < sizeof gs / sizeof gs[0]; k++) {
        sb f = make_vts(&gs[k]);
        fuzz_file(&f);
        free(f.p);
    }
    for (int binary = 0; binary < 2; binary++) {
        sb f = make_vtk(binary, binary);
        fuzz_file(&f);
        free(f.p);
    }
}

/* The fuzz seeds (tests/fuzz/corpus/vts/ and vtk/, fuzz_vts.c and fuzz_vtk.c): with
 * CVR_VTK_SEEDS=DIR this writes them to DIR/vts and DIR/vtk ([selector byte] + the file; legacy
 * files without their first line, which the harness adds). */
static void write_seed(const char *dir, const char *name, unsigned char sel, const char *p, size_t n)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    sb b = {0};
    sb_put(&b, &sel, 1);
    sb_put(&b, p, n);
    assert_int_equal(tu_write_file(path, b.p, b.n), 0);
    free(b.p);
}

static void test_write_seeds(void **state)
{
    (void)state;
    const char *dir = getenv("CVR_VTK_SEEDS");
    if (!dir || !*dir) skip();
    char d[1100];
    const gen gs[] = {{0, 0, 4, 0, 0, 0, {0, 0, 0}}, {1, 0, 8, 1, 1, 1, {1, 0, 0}}, {1, 0, 4, 0, 0, 0, {0, 0, 0}},
                      {2, 0, 4, 1, 0, 0, {0, 2, 0}}, {2, 0, 8, 0, 1, 1, {0, 0, 0}}, {2, 1, 8, 0, 1, 1, {0, 0, 3}},
                      {2, 1, 4, 1, 0, 0, {0, 0, 0}}};
    snprintf(d, sizeof d, "%s/vts", dir);
    for (size_t k = 0; k < sizeof gs / sizeof gs[0]; k++) {
        sb f = make_vts(&gs[k]);
        char name[64];
        snprintf(name, sizeof name, "gen-%zu-f%d-b%d-h%d-z%d-e%d", k, gs[k].format, gs[k].app_b64, gs[k].hs, gs[k].z,
                 gs[k].big);
        write_seed(d, name, (unsigned char)k, f.p, f.n);
        free(f.p);
    }
    snprintf(d, sizeof d, "%s/vtk", dir);
    for (int binary = 0; binary < 2; binary++)
        for (int f64 = 0; f64 < 2; f64++) {
            sb f = make_vtk(binary, f64);
            const char *nl = memchr(f.p, '\n', f.n);
            char name[64];
            snprintf(name, sizeof name, "gen-%s-%s", binary ? "binary" : "ascii", f64 ? "double" : "float");
            write_seed(d, name, (unsigned char)(binary * 2 + f64), nl + 1, f.n - (size_t)(nl + 1 - f.p));
            free(f.p);
        }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_detect),        cmocka_unit_test(test_vts_encodings), cmocka_unit_test(test_vtk_legacy),
        cmocka_unit_test(test_array_selection), cmocka_unit_test(test_round_trip),  cmocka_unit_test(test_write_grid),
        cmocka_unit_test(test_limits),        cmocka_unit_test(test_bad_vts),       cmocka_unit_test(test_bad_vtk),
        cmocka_unit_test(test_corruption),    cmocka_unit_test(test_write_seeds),
        cmocka_unit_test(test_ascii_declared_type), cmocka_unit_test(test_legacy_field_metadata),
        cmocka_unit_test(test_blanking_as_vtk), cmocka_unit_test(test_pieces), cmocka_unit_test(test_plot3d_sees_vtk),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
