/* vtk_write.c — the .vts writer (cvr_vts_write, cvr/vtk.h).
 *
 * W1: one piece, version 1.0, byte_order LittleEndian, header_type UInt64, every DataArray
 *     appended raw (<AppendedData encoding="raw">, then '_' and the blocks in the order the arrays
 *     are listed: point arrays, then Points); each block is [UInt64 bytes][data], or with
 *     compress vtkZLibDataCompressor's [nblocks][32768][last block size, 0 when full][compressed
 *     sizes][zlib streams] (compress2, level 6: the same bytes for the same input and zlib).
 *     compress 2: vtkLZ4DataCompressor, the same header, each block one raw LZ4 block
 *     (LZ4_compress_default, as VTK); 3: vtkLZMADataCompressor, each block one .xz stream
 *     (lzma_easy_buffer_encode, preset 6, CRC64 check: cvr's choice; any preset reads). Each is
 *     deterministic for the same input and library version.
 * W2: CVR_VTK_AUTO is Float32 when every value converts to float32 and back unchanged, else
 *     Float64 — so a file read from Float32 data is written as Float32 again and a round trip
 *     keeps every bit; integer types must hold every value exactly.
 * W3: names are XML-escaped (& < > " '), so any name read back is the name written.
 * W4: cell arrays go to <CellData> (one tuple per cell), field arrays to <FieldData> before the
 *     piece (NumberOfTuples each), all appended like the rest; without cell arrays given, hidden
 *     cells are written as a cell vtkGhostType with HIDDENCELL (32), VTK's vtkStructuredGrid::BlankCell.
 * W5: the default arrays (no opts->arrays) of a grid with PLOT3D Q data are named and shaped as
 *     VTK's vtkMultiBlockPLOT3DReader makes them, so ParaView shows the same arrays for the .vts as
 *     for the PLOT3D files: the scalar first (cvr's default when the file is read back), then
 *     "IBlank" (Int32, the IBLANK values as they are), "Density" (rho), "Momentum" (rho u, rho v,
 *     rho w: 3 components), "StagnationEnergy" (e0) — a Q array is left out when the scalar has
 *     its name (function 100 named "Density") — and vtkGhostType. A grid without Q names its
 *     IBLANK "IBLANK" (PLOT3D's and VisIt's name); the reader takes either (K1 of vtk.c). */
#include "vtk_internal.h"
#include "core/ctx_internal.h"
#include "core/file_write.h"
#include <zlib.h>
#include <lz4.h>
#include <lzma.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct wbuf {
    unsigned char *p;
    size_t n, cap;
    int oom;
} wbuf;

static void put(wbuf *b, const void *s, size_t n)
{
    if (b->oom) return;
    if (b->n + n > b->cap) {
        size_t nc = b->cap ? b->cap : 4096;
        while (nc < b->n + n) {
            if (nc > SIZE_MAX / 2) {
                b->oom = 1;
                return;
            }
            nc *= 2;
        }
        unsigned char *np = realloc(b->p, nc);
        if (!np) {
            b->oom = 1;
            return;
        }
        b->p = np;
        b->cap = nc;
    }
    if (n) memcpy(b->p + b->n, s, n); /* n == 0 may come with s == NULL (an empty array) */
    b->n += n;
}

static void puts_(wbuf *b, const char *s) { put(b, s, strlen(s)); }

static void put_u64(wbuf *b, uint64_t v)
{
    unsigned char c[8];
    for (int k = 0; k < 8; k++) c[k] = (unsigned char)(v >> (8 * k));
    put(b, c, 8);
}

static void put_escaped(wbuf *b, const char *s)
{
    for (; *s; s++) {
        switch (*s) {
        case '&': puts_(b, "&amp;"); break;
        case '<': puts_(b, "&lt;"); break;
        case '>': puts_(b, "&gt;"); break;
        case '"': puts_(b, "&quot;"); break;
        case '\'': puts_(b, "&apos;"); break;
        default: put(b, s, 1);
        }
    }
}

/* W2 */
static cvr_vtk_type pick_type(cvr_vtk_type t, const double *v, size_t n)
{
    if (t != CVR_VTK_AUTO) return t;
    for (size_t k = 0; k < n; k++)
        if ((double)(float)v[k] != v[k]) return CVR_VTK_FLOAT64;
    return CVR_VTK_FLOAT32;
}

static const double type_lo[] = {0, -128.0, 0, -32768.0, 0, -2147483648.0, 0, -9223372036854775808.0, 0};
static const double type_hi[] = {0, 127.0, 255.0, 32767.0, 65535.0, 2147483647.0, 4294967295.0,
                                 9223372036854775807.0, 18446744073709551615.0};

/* Encode n values little-endian as type t into out (n * size bytes). -1 (with *bad) when a
 * value does not fit. */
static int encode(const double *v, size_t n, cvr_vtk_type t, unsigned char *out, size_t *bad)
{
    size_t ts = cvr__vtk_type_size(t);
    for (size_t k = 0; k < n; k++) {
        uint64_t u;
        double x = v[k];
        if (!isfinite(x)) {
            *bad = k;
            return -1;
        }
        if (t == CVR_VTK_FLOAT64) memcpy(&u, &x, 8);
        else if (t == CVR_VTK_FLOAT32) {
            float f = (float)x;
            uint32_t w;
            if (!isfinite(f)) {
                *bad = k;
                return -1;
            }
            memcpy(&w, &f, 4);
            u = w;
        } else {
            /* the upper bounds of 64-bit types are 2^63 and 2^64 as doubles: excluded */
            int t64 = t == CVR_VTK_INT64 || t == CVR_VTK_UINT64;
            if (x != floor(x) || x < type_lo[t] || (t64 ? x >= type_hi[t] : x > type_hi[t])) {
                *bad = k;
                return -1;
            }
            u = x < 0 ? (uint64_t)(int64_t)x : (uint64_t)x;
        }
        for (size_t b = 0; b < ts; b++) out[k * ts + b] = (unsigned char)(u >> (8 * b));
    }
    return 0;
}

/* One appended block (W1) of raw bytes. */
static cvr_status put_block(cvr_ctx *ctx, wbuf *app, const unsigned char *raw, size_t n, int compress, const char *path)
{
    if (!compress) {
        put_u64(app, (uint64_t)n);
        put(app, raw, n);
        return CVR_OK;
    }
    const size_t bs = 32768;
    size_t nb = n ? (n + bs - 1) / bs : 0;
    put_u64(app, (uint64_t)nb);
    put_u64(app, (uint64_t)bs);
    put_u64(app, (uint64_t)(n % bs));
    size_t sizes_at = app->n;
    for (size_t b = 0; b < nb; b++) put_u64(app, 0);
    size_t cap = compress == 1 ? (size_t)compressBound((uLong)bs)
                 : compress == 2 ? (size_t)LZ4_compressBound((int)bs) : lzma_stream_buffer_bound(bs);
    unsigned char *z = malloc(cap);
    if (!z) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", path);
    for (size_t b = 0; b < nb; b++) {
        size_t len = b + 1 == nb ? n - b * bs : bs;
        size_t zl = 0;
        int ok;
        if (compress == 1) {
            uLongf l = (uLongf)cap;
            ok = compress2(z, &l, raw + b * bs, (uLong)len, 6) == Z_OK;
            zl = (size_t)l;
        } else if (compress == 2) {
            int l = LZ4_compress_default((const char *)raw + b * bs, (char *)z, (int)len, (int)cap);
            ok = l > 0;
            zl = ok ? (size_t)l : 0;
        } else {
            ok = lzma_easy_buffer_encode(6, LZMA_CHECK_CRC64, NULL, raw + b * bs, len, z, &zl, cap) == LZMA_OK;
        }
        if (!ok) {
            free(z);
            static const char *const names[] = {"", "zlib", "LZ4", "LZMA"};
            return cvr__error(ctx, CVR_ERR_NOMEM, "%s: %s could not compress block %zu", path, names[compress], b);
        }
        if (!app->oom)
            for (int k = 0; k < 8; k++) app->p[sizes_at + 8 * b + (size_t)k] = (unsigned char)((uint64_t)zl >> (8 * k));
        put(app, z, (size_t)zl);
    }
    free(z);
    return CVR_OK;
}

static cvr_status add_array(cvr_ctx *ctx, wbuf *xml, wbuf *app, const char *name, int ncomp, cvr_vtk_type type,
                            const double *v, size_t npts, int compress, const char *path, const char *indent, int field)
{
    size_t n = (size_t)ncomp * npts, ts = cvr__vtk_type_size(type), bad = 0;
    size_t nbytes = n * ts; /* n <= 9 * 2^28, ts <= 8 */
    unsigned char *raw = malloc(nbytes > 0 ? nbytes : 1);
    if (!raw) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", path);
    if (encode(v, n, type, raw, &bad)) {
        free(raw);
        return cvr__error(ctx, CVR_ERR_ARG, "%s: array '%s': value %zu (%.17g) cannot be written as %s", path, name, bad,
                          v[bad], cvr_vtk_type_name(type));
    }
    char head[160];
    size_t off = app->n;
    puts_(xml, indent);
    snprintf(head, sizeof head, "<DataArray type=\"%s\" Name=\"", cvr_vtk_type_name(type));
    puts_(xml, head);
    put_escaped(xml, name);
    if (field) {
        snprintf(head, sizeof head, "\" NumberOfTuples=\"%zu", npts);
        puts_(xml, head);
    }
    snprintf(head, sizeof head, "\" NumberOfComponents=\"%d\" format=\"appended\" offset=\"%zu\"/>\n", ncomp, off);
    puts_(xml, head);
    cvr_status s = put_block(ctx, app, raw, n * ts, compress, path);
    free(raw);
    return s;
}

cvr_status cvr_vts_write(cvr_ctx *ctx, const char *path, const cvr_grid *g, const cvr_vts_write_opts *opts)
{
    cvr_vts_write_opts o = CVR_VTS_WRITE_OPTS_INIT;
    if (opts) o = *opts;
    if (!path || !g) return cvr__error(ctx, CVR_ERR_ARG, "cvr_vts_write: NULL path or grid");
    if (o.compress < 0 || o.compress > 3)
        return cvr__error(ctx, CVR_ERR_ARG, "%s: compress %d: expected 0 (none), 1 (zlib), 2 (LZ4) or 3 (LZMA)", path, o.compress);
    if (o.points_type != CVR_VTK_AUTO && o.points_type != CVR_VTK_FLOAT32 && o.points_type != CVR_VTK_FLOAT64)
        return cvr__error(ctx, CVR_ERR_ARG, "%s: points must be Float32 or Float64", path);
    if (o.narrays < 0 || (o.narrays > 0 && !o.arrays)) return cvr__error(ctx, CVR_ERR_ARG, "%s: bad array list", path);
    for (int k = 0; k < o.narrays; k++)
        if (!o.arrays[k].name || !o.arrays[k].values || o.arrays[k].components < 1 || o.arrays[k].components > 9 ||
            (int)o.arrays[k].type < 0 || o.arrays[k].type > CVR_VTK_FLOAT64)
            return cvr__error(ctx, CVR_ERR_ARG, "%s: array %d: bad name, values, components or type", path, k);
    for (int set = 0; set < 2; set++) {
        const cvr_vts_array *l = set ? o.field_arrays : o.cell_arrays;
        int n = set ? o.nfield_arrays : o.ncell_arrays;
        if (n < 0 || (n > 0 && !l)) return cvr__error(ctx, CVR_ERR_ARG, "%s: bad %s array list", path, set ? "field" : "cell");
        for (int k = 0; k < n; k++)
            if (!l[k].name || (!l[k].values && (!set || l[k].tuples)) || l[k].components < 1 || l[k].components > 64 ||
                (int)l[k].type < 0 || l[k].type > CVR_VTK_FLOAT64 || (set && l[k].tuples > (size_t)CVR_GRID_MAX_POINTS))
                return cvr__error(ctx, CVR_ERR_ARG, "%s: %s array %d: bad name, values, components, type or tuples", path,
                                  set ? "field" : "cell", k);
    }
    int ni, nj, nk;
    cvr_grid_dims(g, &ni, &nj, &nk);
    size_t npts = cvr_grid_num_points(g);
    int ext[6];
    for (int a = 0; a < 3; a++) {
        int d = a == 0 ? ni : a == 1 ? nj : nk;
        if (o.extent_origin[a] < -1000000000 || o.extent_origin[a] > 1000000000)
            return cvr__error(ctx, CVR_ERR_ARG, "%s: extent origin %d out of range", path, o.extent_origin[a]);
        ext[2 * a] = o.extent_origin[a];
        ext[2 * a + 1] = o.extent_origin[a] + d - 1;
    }
    /* the default arrays: the scalar, IBLANK (IBlank), the Q arrays (W5) and vtkGhostType */
    cvr_vts_array def[6];
    int ndef = 0;
    double *iblank_d = NULL, *ghost = NULL, *mom = NULL;
    const int has_q = cvr_grid_has_q(g);
    const cvr_vts_array *arrays = o.arrays;
    int narrays = o.narrays;
    if (!o.arrays) {
        const char *sn = cvr_grid_scalar_name(g);
        if (strcmp(sn, "none")) {
            def[ndef].name = sn[0] ? sn : "scalar";
            def[ndef].components = 1;
            def[ndef].type = CVR_VTK_AUTO;
            def[ndef].values = cvr_grid_scalar_const(g);
            ndef++;
        }
        const int32_t *ib = cvr_grid_iblank(g);
        if (ib) {
            iblank_d = malloc(npts * sizeof *iblank_d);
            ghost = malloc(npts * sizeof *ghost);
            if (!iblank_d || !ghost) {
                free(iblank_d);
                free(ghost);
                return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", path);
            }
            for (size_t p = 0; p < npts; p++) {
                iblank_d[p] = ib[p];
                ghost[p] = ib[p] == 0 ? 2.0 : 0.0; /* HIDDENPOINT */
            }
            def[ndef++] = (cvr_vts_array){has_q ? "IBlank" : "IBLANK", 1, CVR_VTK_INT32, iblank_d, 0};
        }
        if (has_q) { /* W5 */
            const char *scalar = ndef > 0 && def[0].values == cvr_grid_scalar_const(g) ? def[0].name : "";
            mom = malloc(3 * npts * sizeof *mom);
            if (!mom) {
                free(iblank_d);
                free(ghost);
                return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", path);
            }
            const double *mu = cvr_grid_q(g, 1), *mv = cvr_grid_q(g, 2), *mw = cvr_grid_q(g, 3);
            for (size_t p = 0; p < npts; p++) mom[3 * p] = mu[p], mom[3 * p + 1] = mv[p], mom[3 * p + 2] = mw[p];
            if (strcmp(scalar, "Density")) def[ndef++] = (cvr_vts_array){"Density", 1, CVR_VTK_AUTO, cvr_grid_q(g, 0), 0};
            if (strcmp(scalar, "Momentum")) def[ndef++] = (cvr_vts_array){"Momentum", 3, CVR_VTK_AUTO, mom, 0};
            if (strcmp(scalar, "StagnationEnergy"))
                def[ndef++] = (cvr_vts_array){"StagnationEnergy", 1, CVR_VTK_AUTO, cvr_grid_q(g, 4), 0};
        }
        if (ghost) def[ndef++] = (cvr_vts_array){"vtkGhostType", 1, CVR_VTK_UINT8, ghost, 0};
        arrays = def;
        narrays = ndef;
    }
    wbuf xml = {0}, app = {0}, body = {0};
    cvr_status s = CVR_OK;
    char line[256];
    puts_(&xml, "      <PointData");
    if (narrays > 0 && arrays[0].components == 1) {
        puts_(&xml, " Scalars=\"");
        put_escaped(&xml, arrays[0].name);
        puts_(&xml, "\"");
    }
    puts_(&xml, ">\n");
    for (int k = 0; s == CVR_OK && k < narrays; k++) {
        const cvr_vts_array *a = &arrays[k];
        cvr_vtk_type t = pick_type(a->type, a->values, (size_t)a->components * npts);
        s = add_array(ctx, &xml, &app, a->name, a->components, t, a->values, npts, o.compress, path, "        ", 0);
    }
    /* W4: cell arrays, or the hidden cells as vtkGhostType */
    const size_t ncells = cvr_grid_num_cells(g);
    double *cghost = NULL;
    const cvr_vts_array *carr = o.cell_arrays;
    int ncarr = o.ncell_arrays;
    cvr_vts_array cdef;
    const uint8_t *hid = cvr_grid_cell_hidden(g);
    if (!carr && hid) {
        cghost = malloc((ncells ? ncells : 1) * sizeof *cghost);
        if (!cghost) s = cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", path);
        for (size_t c = 0; cghost && c < ncells; c++) cghost[c] = hid[c] ? 32.0 : 0.0; /* HIDDENCELL */
        cdef = (cvr_vts_array){"vtkGhostType", 1, CVR_VTK_UINT8, cghost, 0};
        carr = &cdef;
        ncarr = 1;
    }
    puts_(&xml, "      </PointData>\n      <CellData>\n");
    for (int k = 0; s == CVR_OK && k < ncarr; k++) {
        const cvr_vts_array *a = &carr[k];
        cvr_vtk_type t = pick_type(a->type, a->values, (size_t)a->components * ncells);
        s = add_array(ctx, &xml, &app, a->name, a->components, t, a->values, ncells, o.compress, path, "        ", 0);
    }
    free(cghost);
    puts_(&xml, "      </CellData>\n      <Points>\n");
    if (s == CVR_OK) {
        const double *xyz = cvr_grid_xyz_const(g);
        s = add_array(ctx, &xml, &app, "Points", 3, pick_type(o.points_type, xyz, 3 * npts), xyz, npts, o.compress, path,
                      "        ", 0);
    }
    wbuf fxml = {0};
    if (o.nfield_arrays > 0) {
        puts_(&fxml, "    <FieldData>\n");
        for (int k = 0; s == CVR_OK && k < o.nfield_arrays; k++) {
            const cvr_vts_array *a = &o.field_arrays[k];
            cvr_vtk_type t = pick_type(a->type, a->values, (size_t)a->components * a->tuples);
            s = add_array(ctx, &fxml, &app, a->name, a->components, t, a->values, a->tuples, o.compress, path, "      ", 1);
        }
        puts_(&fxml, "    </FieldData>\n");
    }
    puts_(&xml, "      </Points>\n    </Piece>\n  </StructuredGrid>\n  <AppendedData encoding=\"raw\">\n   _");
    free(iblank_d);
    free(ghost);
    free(mom);
    if (s == CVR_OK) {
        snprintf(line, sizeof line,
                 "<?xml version=\"1.0\"?>\n<VTKFile type=\"StructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
                 "header_type=\"UInt64\"%s>\n",
                 o.compress == 1   ? " compressor=\"vtkZLibDataCompressor\""
                 : o.compress == 2 ? " compressor=\"vtkLZ4DataCompressor\""
                 : o.compress == 3 ? " compressor=\"vtkLZMADataCompressor\""
                                   : "");
        puts_(&body, line);
        snprintf(line, sizeof line, "  <StructuredGrid WholeExtent=\"%d %d %d %d %d %d\">\n", ext[0], ext[1], ext[2], ext[3],
                 ext[4], ext[5]);
        puts_(&body, line);
        put(&body, fxml.p, fxml.n);
        snprintf(line, sizeof line, "    <Piece Extent=\"%d %d %d %d %d %d\">\n", ext[0], ext[1], ext[2], ext[3], ext[4], ext[5]);
        puts_(&body, line);
        put(&body, xml.p, xml.n);
        put(&body, app.p, app.n);
        puts_(&body, "\n  </AppendedData>\n</VTKFile>\n");
        if (xml.oom || app.oom || body.oom || fxml.oom) s = cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", path);
    }
    if (s == CVR_OK) s = cvr__write_file(ctx, path, body.p, body.n);
    free(xml.p);
    free(fxml.p);
    free(app.p);
    free(body.p);
    return s;
}
