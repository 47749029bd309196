/* vtk_array.c — what the VTK readers share (vtk_internal.h): value types and their decoding,
 * the extent, the array list. */
#include "vtk_internal.h"
#include "core/ctx_internal.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const struct {
    const char *name;
    size_t size;
} vtk_types[] = {
    {"auto", 0},   {"Int8", 1},   {"UInt8", 1},  {"Int16", 2},   {"UInt16", 2},  {"Int32", 4},
    {"UInt32", 4}, {"Int64", 8},  {"UInt64", 8}, {"Float32", 4}, {"Float64", 8},
};
#define NTYPES ((int)(sizeof vtk_types / sizeof vtk_types[0]))

const char *cvr_vtk_type_name(cvr_vtk_type t) { return (int)t >= 0 && (int)t < NTYPES ? vtk_types[t].name : NULL; }

size_t cvr__vtk_type_size(cvr_vtk_type t) { return (int)t > 0 && (int)t < NTYPES ? vtk_types[t].size : 0; }

cvr_vtk_type cvr__vtk_type_from_name(const char *s)
{
    for (int t = 1; t < NTYPES; t++)
        if (!strcmp(s, vtk_types[t].name)) return (cvr_vtk_type)t;
    return CVR_VTK_AUTO;
}

double cvr__vtk_decode(const unsigned char *p, cvr_vtk_type t, int big_endian)
{
    size_t n = cvr__vtk_type_size(t);
    uint64_t u = 0;
    for (size_t b = 0; b < n; b++) u |= (uint64_t)p[big_endian ? b : n - 1 - b] << (8 * (n - 1 - b));
    switch (t) {
    case CVR_VTK_INT8: return (double)(int8_t)(uint8_t)u;
    case CVR_VTK_UINT8: return (double)(uint8_t)u;
    case CVR_VTK_INT16: return (double)(int16_t)(uint16_t)u;
    case CVR_VTK_UINT16: return (double)(uint16_t)u;
    case CVR_VTK_INT32: return (double)(int32_t)(uint32_t)u;
    case CVR_VTK_UINT32: return (double)(uint32_t)u;
    case CVR_VTK_INT64: return (double)(int64_t)u;
    case CVR_VTK_UINT64: return (double)u;
    case CVR_VTK_FLOAT32: {
        uint32_t w = (uint32_t)u;
        float f;
        memcpy(&f, &w, sizeof f);
        return (double)f;
    }
    case CVR_VTK_FLOAT64: {
        double d;
        memcpy(&d, &u, sizeof d);
        return d;
    }
    default: return 0.0;
    }
}

cvr_status cvr__vtk_set_extent(cvr_ctx *ctx, cvr_vtk *v, const int ext[6], const char *where)
{
    size_t n = 1;
    for (int a = 0; a < 3; a++) {
        long long d = (long long)ext[2 * a + 1] - (long long)ext[2 * a] + 1;
        if (d < 2)
            return cvr__error(ctx, CVR_ERR_DIMS, "%s: %s: extent %d %d %d %d %d %d has %lld point(s) along %c (at least 2 needed)",
                              v->source, where, ext[0], ext[1], ext[2], ext[3], ext[4], ext[5], d, "ijk"[a]);
        if (d > (long long)CVR_GRID_MAX_POINTS || !cvr__mul_size(n, (size_t)d, &n) || n > CVR_GRID_MAX_POINTS)
            return cvr__error(ctx, CVR_ERR_DIMS, "%s: %s: extent %d %d %d %d %d %d: more than %zu points", v->source,
                              where, ext[0], ext[1], ext[2], ext[3], ext[4], ext[5], (size_t)CVR_GRID_MAX_POINTS);
        v->dims[a] = (int)d;
    }
    cvr_status s = cvr__limit(ctx, CVR__LIM_POINTS, (uint64_t)n, v->source);
    if (s != CVR_OK) return s;
    memcpy(v->ext, ext, sizeof v->ext);
    v->npts = n;
    v->ncells = (size_t)(v->dims[0] - 1) * (size_t)(v->dims[1] - 1) * (size_t)(v->dims[2] - 1);
    return CVR_OK;
}

cvr__vtk_array *cvr__vtk_add_array_at(cvr_ctx *ctx, cvr_vtk *v, cvr_vtk_assoc assoc)
{
    cvr__vtk_array **list = assoc == CVR_VTK_CELL_DATA ? &v->carrays : assoc == CVR_VTK_FIELD_DATA ? &v->farrays : &v->arrays;
    int *n = assoc == CVR_VTK_CELL_DATA ? &v->ncarrays : assoc == CVR_VTK_FIELD_DATA ? &v->nfarrays : &v->narrays;
    int *cap = assoc == CVR_VTK_CELL_DATA ? &v->ccap : assoc == CVR_VTK_FIELD_DATA ? &v->fcap : &v->cap;
    if (*n == *cap) {
        int nc = *cap ? 2 * *cap : 8;
        cvr__vtk_array *na = nc < 65536 ? realloc(*list, (size_t)nc * sizeof *na) : NULL;
        if (!na) {
            cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory for the array list", v->source);
            return NULL;
        }
        *list = na;
        *cap = nc;
    }
    cvr__vtk_array *a = &(*list)[(*n)++];
    memset(a, 0, sizeof *a);
    return a;
}

cvr__vtk_array *cvr__vtk_add_array(cvr_ctx *ctx, cvr_vtk *v) { return cvr__vtk_add_array_at(ctx, v, CVR_VTK_POINT_DATA); }

/* A1: VTK reads text values into the array's own type (istream >> float for Float32, >> int for
 * Int32, ...), so an ascii file and a binary file of the same data hold the same bits. Float32
 * text is parsed with strtof by the readers (one rounding, as VTK's); integers must be integers
 * within the type's range (64-bit ones beyond 2^53 round to the nearest double). */
int cvr__vtk_store_text_value(double x, cvr_vtk_type t, double *out)
{
    static const double lo[] = {0, -128.0, 0, -32768.0, 0, -2147483648.0, 0, -9223372036854775808.0, 0};
    static const double hi[] = {0, 127.0, 255.0, 32767.0, 65535.0, 2147483647.0, 4294967295.0,
                                9223372036854775807.0, 18446744073709551615.0};
    if (t == CVR_VTK_FLOAT32) {
        *out = (double)(float)x;
        return 0;
    }
    if (t == CVR_VTK_FLOAT64 || (int)t <= 0 || (int)t > CVR_VTK_FLOAT64) {
        *out = x;
        return 0;
    }
    if (!(x >= lo[t] && x <= hi[t]) || x != floor(x)) return -1;
    *out = x;
    return 0;
}

cvr_status cvr__vtk_alloc_values(cvr_ctx *ctx, const cvr_vtk *v, cvr__vtk_array *a)
{
    size_t n, bytes;
    if (a->ncomp < 1 || !cvr__mul_size((size_t)a->ncomp, a->ntuples, &n) || !cvr__mul_size(n, sizeof(double), &bytes))
        return cvr__error(ctx, CVR_ERR_DIMS, "%s: %s: array '%s': %d x %zu values is too many", v->source, a->where,
                          a->name, a->ncomp, a->ntuples);
    free(a->v);
    a->v = malloc(bytes ? bytes : 1);
    if (!a->v) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory for array '%s'", v->source, a->name);
    return CVR_OK;
}

void cvr__vtk_pvts_free(cvr__vtk_pvts *p)
{
    if (!p) return;
    for (int k = 0; p->src && k < p->npieces; k++) free(p->src[k]);
    free(p->src);
    free(p->ext);
    free(p->line);
    free(p);
}

void cvr__vtk_clear(cvr_vtk *v)
{
    cvr__vtk_pvts_free(v->pvts);
    v->pvts = NULL;
    free(v->points.v);
    for (int a = 0; a < v->narrays; a++) free(v->arrays[a].v);
    for (int a = 0; a < v->ncarrays; a++) free(v->carrays[a].v);
    for (int a = 0; a < v->nfarrays; a++) free(v->farrays[a].v);
    free(v->arrays);
    free(v->carrays);
    free(v->farrays);
    v->points.v = NULL;
    v->arrays = v->carrays = v->farrays = NULL;
    v->narrays = v->cap = v->ncarrays = v->ccap = v->nfarrays = v->fcap = 0;
}

void cvr_vtk_destroy(cvr_vtk *v)
{
    if (!v) return;
    cvr__vtk_clear(v);
    free(v);
}
