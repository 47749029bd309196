/* vtk.c — VTK structured grids (cvr/vtk.h): format detection by content, the cvr_vtk handle,
 * array selection and the grid made of it. The formats themselves: vtk_legacy.c, vtk_xml.c;
 * the writer: vtk_write.c. */
#include "vtk_internal.h"
#include "core/ctx_internal.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

cvr_vtk_format cvr_vtk_detect(const void *head, size_t len)
{
    const unsigned char *p = head;
    size_t i = 0;
    if (!p) return CVR_VTK_NONE;
    if (len >= 3 && p[0] == 0xEF && p[1] == 0xBB && p[2] == 0xBF) i = 3; /* UTF-8 BOM */
    while (i < len && (p[i] == ' ' || p[i] == '\t' || p[i] == '\r' || p[i] == '\n')) i++;
    static const char legacy[] = "# vtk DataFile", xml[] = "<?xml", vtkfile[] = "<VTKFile";
    if (len - i >= sizeof legacy - 1 && !memcmp(p + i, legacy, sizeof legacy - 1)) return CVR_VTK_LEGACY;
    if (len - i >= sizeof xml - 1 && !memcmp(p + i, xml, sizeof xml - 1)) return CVR_VTK_XML;
    if (len - i >= sizeof vtkfile - 1 && !memcmp(p + i, vtkfile, sizeof vtkfile - 1)) return CVR_VTK_XML;
    return CVR_VTK_NONE;
}

static void copy_name(char *dst, size_t cap, const char *s)
{
    size_t n = strlen(s);
    if (n >= cap) n = cap - 1;
    memcpy(dst, s, n);
    dst[n] = '\0';
}

static cvr_status read_mem(cvr_ctx *ctx, const char *name, const void *data, size_t len, int depth, cvr_vtk **out);

/* P1: a .pvts (listed by vtk_xml.c, rule X7) read from the file `name`: each piece file, found
 * relative to the .pvts's folder, is read as a .vts (depth 1: a piece cannot itself be a .pvts),
 * must hold the extent the .pvts gives it and is merged into v over the WholeExtent (X6 of
 * vtk_xml.c: every point and cell covered, the same point and cell arrays in every piece). Empty
 * pieces (an extent with i1 < i0) are not loaded. The .pvts's own FieldData is the grid's. */
static cvr_status load_pvts(cvr_ctx *ctx, cvr_vtk *v, const char *name)
{
    const cvr__vtk_pvts *l = v->pvts;
    size_t dlen = 0;
    const char *slash = strrchr(name, '/');
    if (slash) dlen = (size_t)(slash - name) + 1;
    cvr_vtk **parts = calloc((size_t)(unsigned)(l->npieces > 0 ? l->npieces : 1), sizeof *parts);
    if (!parts) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", name);
    cvr_status s = CVR_OK;
    for (int p = 0; p < l->npieces && s == CVR_OK; p++) {
        const int *e = l->ext[p];
        if (e[1] < e[0] || e[3] < e[2] || e[5] < e[4]) continue;
        size_t slen = strlen(l->src[p]);
        char *path = malloc(dlen + slen + 1);
        if (!path) {
            s = cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", name);
            break;
        }
        memcpy(path, name, dlen);
        memcpy(path + dlen, l->src[p], slen + 1);
        unsigned char *data = NULL;
        size_t len = 0;
        s = cvr__read_file(ctx, path, 0, NULL, &data, &len);
        if (s != CVR_OK) {
            char inner[400];
            snprintf(inner, sizeof inner, "%s", cvr_ctx_errmsg(ctx));
            s = cvr__error(ctx, s, "%s: line %lu: piece %d '%s' cannot be read: %s", name, l->line[p], p, l->src[p], inner);
        } else {
            s = read_mem(ctx, path, data, len, 1, &parts[p]);
        }
        free(data);
        if (s == CVR_OK && memcmp(parts[p]->ext, e, sizeof parts[p]->ext))
            s = cvr__error(ctx, CVR_ERR_MISMATCH, "%s: line %lu: piece %d '%s' holds the extent %d %d %d %d %d %d, the .pvts gives it %d %d %d %d %d %d",
                           name, l->line[p], p, l->src[p], parts[p]->ext[0], parts[p]->ext[1], parts[p]->ext[2], parts[p]->ext[3],
                           parts[p]->ext[4], parts[p]->ext[5], e[0], e[1], e[2], e[3], e[4], e[5]);
        free(path);
    }
    if (s == CVR_OK) s = cvr__vtk_merge_into(ctx, v, parts, l->npieces, l->whole, "WholeExtent");
    for (int p = 0; p < l->npieces; p++) cvr_vtk_destroy(parts[p]);
    free(parts);
    return s;
}

cvr_status cvr_vtk_read_mem(cvr_ctx *ctx, const char *name, const void *data, size_t len, cvr_vtk **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "cvr_vtk_read_mem: out is NULL");
    *out = NULL;
    if (!data && len) return cvr__error(ctx, CVR_ERR_ARG, "cvr_vtk_read_mem: data is NULL");
    /* depth 1: a .pvts in memory has no folder to find its pieces in (P1) */
    return read_mem(ctx, name, data, len, 1, out);
}

/* depth 0: from cvr_vtk_read (a .pvts may load its pieces from name's folder); 1: from memory or
 * a piece of a .pvts (a .pvts is refused) */
static cvr_status read_mem(cvr_ctx *ctx, const char *name, const void *data, size_t len, int depth, cvr_vtk **out)
{
    *out = NULL;
    if (!name) name = "vtk";
    cvr_status s = cvr__limit(ctx, CVR__LIM_FILE_BYTES, (uint64_t)len, name);
    if (s != CVR_OK) return s;
    cvr_vtk *v = calloc(1, sizeof *v);
    if (!v) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", name);
    copy_name(v->source, sizeof v->source, name);
    v->format = cvr_vtk_detect(data, len);
    if (v->format == CVR_VTK_LEGACY) s = cvr__vtk_legacy_parse(ctx, v, data, len);
    else if (v->format == CVR_VTK_XML) s = cvr__vtk_xml_parse(ctx, v, data, len);
    else
        s = cvr__error(ctx, CVR_ERR_FORMAT,
                       "%s: byte 0: not a VTK file (neither '# vtk DataFile' nor '<?xml' / '<VTKFile')", name);
    if (s == CVR_OK && v->pvts && depth > 0)
        s = cvr__error(ctx, CVR_ERR_FORMAT, "%s: a .pvts (PStructuredGrid) lists piece files: it is read from a file "
                       "(cvr_vtk_read, --grid-file), not from memory or as a piece of another .pvts", name);
    else if (s == CVR_OK && v->pvts)
        s = load_pvts(ctx, v, name);
    if (s == CVR_OK && !v->points.v) s = cvr__error(ctx, CVR_ERR_FORMAT, "%s: no points in the file", name);
    /* a parser's promise, checked before anything relies on it: the points and every point and
     * cell array hold one tuple per point or cell of the extent */
    if (s == CVR_OK && (v->points.ncomp != 3 || v->points.ntuples != v->npts))
        s = cvr__error(ctx, CVR_ERR_MISMATCH, "%s: %zu points of %d components for an extent of %zu points", name,
                       v->points.ntuples, v->points.ncomp, v->npts);
    for (int a = 0; s == CVR_OK && a < v->narrays; a++)
        if (v->arrays[a].ntuples != v->npts)
            s = cvr__error(ctx, CVR_ERR_MISMATCH, "%s: point array '%s' has %zu tuples for %zu points", name,
                           v->arrays[a].name, v->arrays[a].ntuples, v->npts);
    for (int a = 0; s == CVR_OK && a < v->ncarrays; a++)
        if (v->carrays[a].ntuples != v->ncells)
            s = cvr__error(ctx, CVR_ERR_MISMATCH, "%s: cell array '%s' has %zu tuples for %zu cells", name,
                           v->carrays[a].name, v->carrays[a].ntuples, v->ncells);
    /* every coordinate finite, named by point and by where the points start */
    for (size_t p = 0; s == CVR_OK && p < v->npts; p++) {
        for (int c = 0; c < 3; c++) {
            if (!isfinite(v->points.v[3 * p + c])) {
                size_t ni = (size_t)v->dims[0], nj = (size_t)v->dims[1];
                s = cvr__error(ctx, CVR_ERR_NONFINITE,
                               "%s: %s: point %zu (i,j,k = %zu,%zu,%zu) has a non-finite %c coordinate", name,
                               v->points.where, p, p % ni, p / ni % nj, p / (ni * nj), "xyz"[c]);
                break;
            }
        }
    }
    if (s != CVR_OK) {
        cvr_vtk_destroy(v);
        return s;
    }
    *out = v;
    return CVR_OK;
}

cvr_status cvr_vtk_read(cvr_ctx *ctx, const char *path, cvr_vtk **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "cvr_vtk_read: out is NULL");
    *out = NULL;
    if (!path) return cvr__error(ctx, CVR_ERR_ARG, "cvr_vtk_read: path is NULL");
    unsigned char *data = NULL;
    size_t len = 0;
    cvr_status s = cvr__read_file(ctx, path, 0, NULL, &data, &len);
    if (s != CVR_OK) return s;
    s = read_mem(ctx, path, data, len, 0, out);
    free(data);
    return s;
}

/* cvr_vtk_destroy is in vtk_array.c, beside cvr__vtk_clear: the piece merge of vtk_xml.c frees
 * its pieces with it, and a call from vtk_xml.c back into this file would be a cycle of calls
 * within the grid stage (tests/test_layers.c). */

cvr_vtk_format cvr_vtk_file_format(const cvr_vtk *v) { return v->format; }
void cvr_vtk_extent(const cvr_vtk *v, int extent[6]) { memcpy(extent, v->ext, sizeof v->ext); }
void cvr_vtk_dims(const cvr_vtk *v, int *ni, int *nj, int *nk)
{
    if (ni) *ni = v->dims[0];
    if (nj) *nj = v->dims[1];
    if (nk) *nk = v->dims[2];
}
const double *cvr_vtk_points(const cvr_vtk *v) { return v->points.v; }
cvr_vtk_type cvr_vtk_points_type(const cvr_vtk *v) { return v->points.type; }
int cvr_vtk_num_arrays(const cvr_vtk *v) { return v->narrays; }

/* K1: the blanking point arrays: "IBLANK" (PLOT3D's, as cvr and VisIt name it) and "IBlank"
 * (vtkMultiBlockPLOT3DReader's) are the grid's IBLANK as they are (IBLANK first when a file has
 * both); "vtkGhostType" sets IBLANK 0 where its HIDDENPOINT bit (2) is set
 * (vtkStructuredGrid::BlankPoint), "vtkValidPointMask" where it is 0 — a point hidden by any of
 * them is a hole. The cell array "vtkGhostType" hides each cell whose HIDDENCELL bit (32) is set
 * (vtkStructuredGrid::BlankCell): cvr_grid_enable_cell_hidden, so a hidden cell is not drawn,
 * as VTK's IsCellVisible (a cell is visible when it is not hidden and no corner is). */
static const char *const blank_names[4] = {"IBLANK", "IBlank", "vtkGhostType", "vtkValidPointMask"};
#define GHOST_HIDDENPOINT 2u
#define GHOST_HIDDENCELL 32u

static int blank_rank(const char *name)
{
    for (int r = 0; r < 4; r++)
        if (!strcmp(name, blank_names[r])) return r;
    return -1;
}

static const cvr__vtk_array *list_of(const cvr_vtk *v, cvr_vtk_assoc assoc, int *n)
{
    switch (assoc) {
    case CVR_VTK_POINT_DATA: *n = v->narrays; return v->arrays;
    case CVR_VTK_CELL_DATA: *n = v->ncarrays; return v->carrays;
    case CVR_VTK_FIELD_DATA: *n = v->nfarrays; return v->farrays;
    default: *n = 0; return NULL;
    }
}

int cvr_vtk_num_arrays_at(const cvr_vtk *v, cvr_vtk_assoc assoc)
{
    int n = 0;
    if (v) list_of(v, assoc, &n);
    return n;
}

int cvr_vtk_num_pieces(const cvr_vtk *v) { return v->pieces > 0 ? v->pieces : 1; }

cvr_status cvr_vtk_array_at(const cvr_vtk *v, cvr_vtk_assoc assoc, int index, cvr_vtk_array_info *out, size_t *tuples)
{
    int n = 0;
    const cvr__vtk_array *list = v ? list_of(v, assoc, &n) : NULL;
    if (!v || !out || index < 0 || index >= n)
        return cvr__error(NULL, CVR_ERR_ARG, "cvr_vtk_array_at: index %d out of range", index);
    const cvr__vtk_array *a = &list[index];
    out->name = a->name;
    out->components = a->ncomp;
    out->type = a->type;
    out->blanking = a->ncomp == 1 && (assoc == CVR_VTK_POINT_DATA   ? blank_rank(a->name) >= 0
                                      : assoc == CVR_VTK_CELL_DATA ? !strcmp(a->name, "vtkGhostType")
                                                                   : 0);
    out->values = a->v;
    if (tuples) *tuples = a->ntuples;
    return CVR_OK;
}

cvr_status cvr_vtk_array(const cvr_vtk *v, int index, cvr_vtk_array_info *out)
{
    return cvr_vtk_array_at(v, CVR_VTK_POINT_DATA, index, out, NULL);
}

/* The list of selectable names for a message: "density, Momentum:magnitude|0|1|2, ..." */
static void list_arrays(const cvr_vtk *v, char *buf, size_t cap)
{
    size_t n = 0;
    buf[0] = '\0';
    for (int a = 0; a < v->narrays && n + 1 < cap; a++) {
        const cvr__vtk_array *x = &v->arrays[a];
        int w = x->ncomp == 1 ? snprintf(buf + n, cap - n, "%s%s", a ? ", " : "", x->name)
                              : snprintf(buf + n, cap - n, "%s%s:magnitude|0..%d", a ? ", " : "", x->name, x->ncomp - 1);
        if (w < 0 || (size_t)w >= cap - n) {
            n = cap - 1;
            break;
        }
        n += (size_t)w;
    }
    if (v->narrays == 0) snprintf(buf, cap, "none");
}

cvr_status cvr_vtk_to_grid(cvr_ctx *ctx, const cvr_vtk *v, const char *array, cvr_grid **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "cvr_vtk_to_grid: out is NULL");
    *out = NULL;
    if (!v) return cvr__error(ctx, CVR_ERR_ARG, "cvr_vtk_to_grid: v is NULL");
    const cvr__vtk_array *sel = NULL;
    int comp = 0; /* -1 magnitude */
    char scalar_name[CVR__VTK_NAME_MAX + 16];
    if (array && *array) {
        char name[CVR__VTK_NAME_MAX];
        copy_name(name, sizeof name, array);
        const char *suffix = NULL;
        /* an exact name first (a name may hold ':'), then NAME:SUFFIX */
        for (int a = 0; a < v->narrays && !sel; a++)
            if (!strcmp(v->arrays[a].name, name)) sel = &v->arrays[a];
        if (!sel) {
            char *colon = strrchr(name, ':');
            if (colon) {
                *colon = '\0';
                suffix = colon + 1;
                for (int a = 0; a < v->narrays && !sel; a++)
                    if (!strcmp(v->arrays[a].name, name)) sel = &v->arrays[a];
            }
        }
        char list[768];
        if (!sel) {
            list_arrays(v, list, sizeof list);
            return cvr__error(ctx, CVR_ERR_ARG, "%s: no point array '%s' (the file has: %s)", v->source, array, list);
        }
        if (suffix) {
            char *end = NULL;
            long c = -2;
            if (!strcmp(suffix, "magnitude")) c = -1;
            else if (*suffix) {
                errno = 0;
                c = strtol(suffix, &end, 10);
                if (*end || errno || c < 0) c = -2;
            }
            if (c < -1 || c >= sel->ncomp)
                return cvr__error(ctx, CVR_ERR_ARG, "%s: array '%s' has %d component(s): '%s' is not :magnitude or :0..%d",
                                  v->source, sel->name, sel->ncomp, array, sel->ncomp - 1);
            comp = (int)c;
        } else if (sel->ncomp != 1) {
            return cvr__error(ctx, CVR_ERR_ARG, "%s: array '%s' has %d components: give '%s:magnitude' or '%s:0'..'%s:%d'",
                              v->source, sel->name, sel->ncomp, sel->name, sel->name, sel->name, sel->ncomp - 1);
        }
    } else {
        for (int a = 0; a < v->narrays && !sel; a++)
            if (v->arrays[a].ncomp == 1 && blank_rank(v->arrays[a].name) < 0) sel = &v->arrays[a];
    }
    if (sel && comp == -1) snprintf(scalar_name, sizeof scalar_name, "%s:magnitude", sel->name);
    else if (sel && sel->ncomp > 1) snprintf(scalar_name, sizeof scalar_name, "%s:%d", sel->name, comp);
    else snprintf(scalar_name, sizeof scalar_name, "%s", sel ? sel->name : "none");

    cvr_grid *g = NULL;
    cvr_status s = cvr_grid_create(ctx, v->dims[0], v->dims[1], v->dims[2], &g);
    if (s != CVR_OK) return s;
    cvr_grid_set_source(g, v->source);
    memcpy(cvr_grid_xyz(g), v->points.v, 3 * v->npts * sizeof(double));
    double *scalar = cvr_grid_scalar(g);
    if (sel) {
        const int nc = sel->ncomp;
        for (size_t p = 0; p < v->npts; p++) {
            const double *t = sel->v + (size_t)nc * p;
            if (comp >= 0) scalar[p] = t[comp];
            else {
                double sum = 0.0;
                for (int c = 0; c < nc; c++) sum += t[c] * t[c];
                scalar[p] = sqrt(sum);
            }
        }
    }
    cvr_grid_set_scalar_name(g, scalar_name);
    /* K1 */
    const cvr__vtk_array *ibarr = NULL;
    int any_blank = 0;
    for (int a = 0; a < v->narrays; a++) {
        int r = v->arrays[a].ncomp == 1 ? blank_rank(v->arrays[a].name) : -1;
        if (r >= 0) any_blank = 1;
        if (r == 0 || (r == 1 && !ibarr)) ibarr = &v->arrays[a];
    }
    if (any_blank) {
        int32_t *ib = NULL;
        s = cvr_grid_enable_iblank(ctx, g, &ib);
        if (s == CVR_OK && ibarr) {
            for (size_t p = 0; p < v->npts; p++) {
                double x = ibarr->v[p];
                if (!(x >= -2147483648.0 && x <= 2147483647.0) || x != floor(x)) {
                    s = cvr__error(ctx, CVR_ERR_FORMAT, "%s: %s: %s of point %zu is %.17g, not an int32", v->source,
                                   ibarr->where, ibarr->name, p, x);
                    break;
                }
                ib[p] = (int32_t)x;
            }
        }
        for (int a = 0; s == CVR_OK && a < v->narrays; a++) {
            const cvr__vtk_array *b = &v->arrays[a];
            int r = b->ncomp == 1 ? blank_rank(b->name) : -1;
            for (size_t p = 0; (r == 2 || r == 3) && p < v->npts; p++) {
                double x = b->v[p];
                if (r == 2 ? (x >= 0.0 && x < 256.0 && ((unsigned)x & GHOST_HIDDENPOINT)) : x == 0.0) ib[p] = 0;
            }
        }
    }
    for (int a = 0; s == CVR_OK && a < v->ncarrays; a++) {
        const cvr__vtk_array *b = &v->carrays[a];
        if (b->ncomp != 1 || strcmp(b->name, "vtkGhostType") || b->ntuples != v->ncells) continue;
        uint8_t *hid = NULL;
        for (size_t c = 0; s == CVR_OK && c < v->ncells; c++) {
            double x = b->v[c];
            if (x >= 0.0 && x < 256.0 && ((unsigned)x & GHOST_HIDDENCELL)) {
                if (!hid) s = cvr_grid_enable_cell_hidden(ctx, g, &hid);
                if (s == CVR_OK) hid[c] = 1;
            }
        }
    }
    if (s == CVR_OK) s = cvr_grid_finalize(ctx, g);
    if (s != CVR_OK) {
        cvr_grid_destroy(g);
        return s;
    }
    *out = g;
    return CVR_OK;
}

cvr_status cvr_vtk_load(cvr_ctx *ctx, const char *path, const char *array, cvr_grid **out)
{
    if (out) *out = NULL;
    cvr_vtk *v = NULL;
    cvr_status s = cvr_vtk_read(ctx, path, &v);
    if (s == CVR_OK) s = cvr_vtk_to_grid(ctx, v, array, out);
    cvr_vtk_destroy(v);
    return s;
}
