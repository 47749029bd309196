/* vtk_legacy.c — the legacy VTK reader (.vtk), DATASET STRUCTURED_GRID, ASCII or BINARY.
 *
 * L1: the header is three lines: "# vtk DataFile Version V", a title, ASCII or BINARY; then
 *     keywords (case-insensitive, as VTK reads them) separated by white space: DATASET
 *     STRUCTURED_GRID, DIMENSIONS NI NJ NK, POINTS N TYPE, then POINT_DATA N and CELL_DATA N
 *     sections of SCALARS NAME TYPE [NCOMP] (then an optional LOOKUP_TABLE NAME line of any
 *     name), COLOR_SCALARS NAME N, VECTORS / NORMALS NAME TYPE, TEXTURE_COORDINATES NAME DIM TYPE,
 *     TENSORS NAME TYPE, FIELD NAME N (then N times NAME NCOMP NTUPLES TYPE), LOOKUP_TABLE NAME SIZE
 *     (a colour table, skipped), METADATA (skipped to the next empty line).
 * L2: BINARY data is big-endian and starts after the end of the line that announced it; ASCII
 *     data are numbers separated by white space. COLOR_SCALARS are unsigned chars in binary
 *     (read as c / 255) and floats in ASCII; a LOOKUP_TABLE's colours likewise.
 * L3: point arrays must have N = the points of DIMENSIONS, cell arrays (CELL_DATA N) N = the
 *     cells; both are kept, and a FIELD outside POINT_DATA and CELL_DATA is the data set's field
 *     data (kept, any tuples). ASCII values are stored as their declared type (A1, vtk_array.c).
 *     Before any array is allocated its size is checked against
 *     the bytes left in the file, so a header cannot ask for more memory than the file could fill.
 * Types: bit is refused; char, unsigned_char, short, unsigned_short, int, unsigned_int, long and
 * unsigned_long (8 bytes, as VTK writes them on LP64 systems), vtktypeint64, vtktypeuint64,
 * vtkIdType (4 bytes, as the legacy writer stores it), float, double. */
#include "vtk_internal.h"
#include "core/ctx_internal.h"
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct lx {
    cvr_ctx *ctx;
    cvr_vtk *v;
    const unsigned char *d;
    size_t n, pos;
    int binary;
} lx;

static int is_space(unsigned char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }

static int ieq(const char *a, const char *b)
{
    for (; *a && *b; a++, b++) {
        char x = *a >= 'A' && *a <= 'Z' ? (char)(*a - 'A' + 'a') : *a;
        char y = *b >= 'A' && *b <= 'Z' ? (char)(*b - 'A' + 'a') : *b;
        if (x != y) return 0;
    }
    return *a == *b;
}

/* The next white-space separated token into buf; 1 found, 0 end of file, -1 too long (reported). */
static int token(lx *l, char *buf, size_t cap, size_t *at)
{
    while (l->pos < l->n && is_space(l->d[l->pos])) l->pos++;
    if (l->pos >= l->n) return 0;
    size_t s = l->pos, k = 0;
    while (l->pos < l->n && !is_space(l->d[l->pos])) {
        if (k + 1 >= cap) {
            cvr__error(l->ctx, CVR_ERR_FORMAT, "%s: byte %zu: a token longer than %zu characters", l->v->source, s, cap - 1);
            return -1;
        }
        buf[k++] = (char)l->d[l->pos++];
    }
    buf[k] = '\0';
    if (at) *at = s;
    return 1;
}

/* Is there another token on the current line? */
static int more_on_line(const lx *l)
{
    for (size_t i = l->pos; i < l->n && l->d[i] != '\n'; i++)
        if (!is_space(l->d[i])) return 1;
    return 0;
}

static void skip_line(lx *l)
{
    while (l->pos < l->n && l->d[l->pos] != '\n') l->pos++;
    if (l->pos < l->n) l->pos++;
}

static cvr_status expect_token(lx *l, char *buf, size_t cap, const char *what, size_t *at)
{
    size_t here = l->pos;
    int r = token(l, buf, cap, at);
    if (r < 0) return CVR_ERR_FORMAT;
    if (r == 0) return cvr__error(l->ctx, CVR_ERR_TRUNCATED, "%s: byte %zu: the file ends where %s was expected", l->v->source, here, what);
    return CVR_OK;
}

static cvr_status expect_count(lx *l, const char *what, size_t lo, size_t hi, size_t *out)
{
    char t[64];
    size_t at = 0;
    cvr_status s = expect_token(l, t, sizeof t, what, &at);
    if (s) return s;
    char *end;
    errno = 0;
    unsigned long long v = strtoull(t, &end, 10);
    if (*end || errno || t[0] == '-' || v < lo || v > hi)
        return cvr__error(l->ctx, CVR_ERR_FORMAT, "%s: byte %zu: %s '%s': expected an integer in [%zu, %zu]", l->v->source, at,
                          what, t, lo, hi);
    *out = (size_t)v;
    return CVR_OK;
}

static const struct {
    const char *name;
    cvr_vtk_type t;
} legacy_types[] = {
    {"unsigned_char", CVR_VTK_UINT8},  {"char", CVR_VTK_INT8},           {"signed_char", CVR_VTK_INT8},
    {"unsigned_short", CVR_VTK_UINT16}, {"short", CVR_VTK_INT16},        {"unsigned_int", CVR_VTK_UINT32},
    {"int", CVR_VTK_INT32},            {"unsigned_long", CVR_VTK_UINT64}, {"long", CVR_VTK_INT64},
    {"vtktypeint64", CVR_VTK_INT64},   {"vtktypeuint64", CVR_VTK_UINT64}, {"vtkidtype", CVR_VTK_INT32},
    {"float", CVR_VTK_FLOAT32},        {"double", CVR_VTK_FLOAT64},
};

static cvr_status expect_type(lx *l, cvr_vtk_type *out)
{
    char t[64];
    size_t at = 0;
    cvr_status s = expect_token(l, t, sizeof t, "a data type", &at);
    if (s) return s;
    for (size_t k = 0; k < sizeof legacy_types / sizeof legacy_types[0]; k++)
        if (ieq(t, legacy_types[k].name)) {
            *out = legacy_types[k].t;
            return CVR_OK;
        }
    return cvr__error(l->ctx, CVR_ERR_FORMAT, "%s: byte %zu: data type '%s' is not read (char .. double; bit is not)",
                      l->v->source, at, t);
}

/* Read count values of type t into a->v (allocated here; a->ncomp and a->ntuples set by the
 * caller). colours: binary unsigned chars read as c / 255. */
static cvr_status read_values(lx *l, cvr__vtk_array *a, cvr_vtk_type t, int colours)
{
    size_t count = (size_t)a->ncomp * a->ntuples; /* caller checked the product */
    size_t ts = colours ? 1 : cvr__vtk_type_size(t);
    if (l->binary) skip_line(l); /* L2 */
    else while (l->pos < l->n && is_space(l->d[l->pos])) l->pos++;
    snprintf(a->where, sizeof a->where, "byte %zu", l->pos);
    size_t left = l->n - l->pos;
    /* L3: no more than the rest of the file can hold */
    if (l->binary ? (count > left / (ts ? ts : 1)) : (count > left / 2 + 1))
        return cvr__error(l->ctx, CVR_ERR_TRUNCATED, "%s: byte %zu: '%s' needs %zu values, the file has %zu bytes left",
                          l->v->source, l->pos, a->name, count, left);
    cvr_status s = cvr__vtk_alloc_values(l->ctx, l->v, a);
    if (s) return s;
    if (l->binary) {
        for (size_t k = 0; k < count; k++)
            a->v[k] = colours ? l->d[l->pos + k] / 255.0 : cvr__vtk_decode(l->d + l->pos + k * ts, t, 1);
        l->pos += count * ts;
        return CVR_OK;
    }
    for (size_t k = 0; k < count; k++) {
        char buf[96];
        size_t at = l->pos;
        int r = token(l, buf, sizeof buf, &at);
        if (r < 0) return CVR_ERR_FORMAT;
        if (r == 0)
            return cvr__error(l->ctx, CVR_ERR_TRUNCATED, "%s: byte %zu: '%s' ends after %zu of %zu values", l->v->source,
                              at, a->name, k, count);
        char *end;
        /* A1 (vtk_array.c): a float is read as a float, as VTK's reader does */
        double x = t == CVR_VTK_FLOAT32 ? (double)strtof(buf, &end) : strtod(buf, &end);
        if (*end || end == buf)
            return cvr__error(l->ctx, CVR_ERR_FORMAT, "%s: byte %zu: '%s' value %zu is not a number ('%s')", l->v->source, at,
                              a->name, k, buf);
        if (cvr__vtk_store_text_value(x, colours ? CVR_VTK_FLOAT32 : t, &a->v[k]))
            return cvr__error(l->ctx, CVR_ERR_FORMAT, "%s: byte %zu: '%s' value %zu is '%s', not a %s", l->v->source, at,
                              a->name, k, buf, cvr_vtk_type_name(t));
    }
    return CVR_OK;
}

/* One array: name, components, tuples, type; kept in the list of `assoc` when keep, else dropped. */
static cvr_status read_array(lx *l, const char *name, int ncomp, size_t ntuples, cvr_vtk_type t, int colours, int keep,
                             cvr_vtk_assoc assoc)
{
    cvr__vtk_array tmp, *a = &tmp;
    memset(&tmp, 0, sizeof tmp);
    if (keep) {
        a = cvr__vtk_add_array_at(l->ctx, l->v, assoc);
        if (!a) return CVR_ERR_NOMEM;
    }
    snprintf(a->name, sizeof a->name, "%s", name);
    a->ncomp = ncomp;
    a->ntuples = ntuples;
    a->type = colours ? CVR_VTK_FLOAT32 : t;
    cvr_status s = read_values(l, a, t, colours);
    if (!keep) free(tmp.v);
    return s;
}

/* L4: METADATA (COMPONENT_NAMES, INFORMATION; vtkDataWriter writes it after an array that has
 * component names or information keys, also between the arrays of a FIELD) is skipped up to the
 * next empty line. */
static void skip_metadata(lx *l)
{
    skip_line(l);
    while (l->pos < l->n) {
        size_t e = l->pos;
        while (e < l->n && l->d[e] != '\n' && is_space(l->d[e])) e++;
        int empty = e >= l->n || l->d[e] == '\n';
        skip_line(l);
        if (empty) break;
    }
}

/* Is the next token METADATA (any case)? Then skip the block (L4). */
static void maybe_metadata(lx *l)
{
    size_t i = l->pos;
    while (i < l->n && is_space(l->d[i])) i++;
    static const char kw[] = "METADATA";
    size_t k = 0;
    for (; k < sizeof kw - 1 && i + k < l->n; k++) {
        unsigned char c = l->d[i + k];
        if ((c >= 'a' && c <= 'z' ? c - 'a' + 'A' : c) != (unsigned char)kw[k]) return;
    }
    if (k < sizeof kw - 1 || (i + k < l->n && !is_space(l->d[i + k]))) return;
    l->pos = i + k;
    skip_metadata(l);
}

static cvr_status legacy_parse_c(cvr_ctx *ctx, cvr_vtk *v, const unsigned char *data, size_t len)
{
    lx l = {ctx, v, data, len, 0, 0};
    char t[CVR__VTK_NAME_MAX], name[CVR__VTK_NAME_MAX];
    size_t at = 0;
    skip_line(&l); /* "# vtk DataFile Version ..." (checked by the caller's detection) */
    skip_line(&l); /* the title */
    cvr_status s = expect_token(&l, t, sizeof t, "ASCII or BINARY", &at);
    if (s) return s;
    if (ieq(t, "BINARY")) l.binary = 1;
    else if (!ieq(t, "ASCII"))
        return cvr__error(ctx, CVR_ERR_FORMAT, "%s: byte %zu: '%s': expected ASCII or BINARY on line 3", v->source, at, t);
    int have_dims = 0, section = 0; /* 0 dataset, 1 point data, 2 cell data */
    size_t cell_tuples = 0;
    for (;;) {
        int r = token(&l, t, sizeof t, &at);
        if (r < 0) return CVR_ERR_FORMAT;
        if (r == 0) break;
        if (ieq(t, "DATASET")) {
            if ((s = expect_token(&l, t, sizeof t, "a dataset type", &at))) return s;
            if (!ieq(t, "STRUCTURED_GRID"))
                return cvr__error(ctx, CVR_ERR_FORMAT, "%s: byte %zu: DATASET %s: only STRUCTURED_GRID is read", v->source, at, t);
        } else if (ieq(t, "DIMENSIONS")) {
            size_t d[3];
            size_t here = at;
            /* L5: one DIMENSIONS per file — a second one would change the point count under the
             * POINTS and arrays already read (a fuzzer's finding: tests/fuzz/crashers/vtk/) */
            if (have_dims)
                return cvr__error(ctx, CVR_ERR_FORMAT, "%s: byte %zu: a second DIMENSIONS (one data set per file)",
                                  v->source, here);
            for (int k = 0; k < 3; k++)
                if ((s = expect_count(&l, "DIMENSIONS", 0, 1u << 30, &d[k]))) return s;
            int ext[6] = {0, (int)d[0] - 1, 0, (int)d[1] - 1, 0, (int)d[2] - 1};
            char where[48];
            snprintf(where, sizeof where, "byte %zu: DIMENSIONS", here);
            if ((s = cvr__vtk_set_extent(ctx, v, ext, where))) return s;
            have_dims = 1;
        } else if (ieq(t, "POINTS")) {
            size_t n, here = at;
            cvr_vtk_type ty;
            if ((s = expect_count(&l, "POINTS", 0, SIZE_MAX / 4, &n)) || (s = expect_type(&l, &ty))) return s;
            if (!have_dims)
                return cvr__error(ctx, CVR_ERR_FORMAT, "%s: byte %zu: POINTS before DIMENSIONS", v->source, here);
            if (n != v->npts)
                return cvr__error(ctx, CVR_ERR_MISMATCH, "%s: byte %zu: POINTS %zu, DIMENSIONS %d x %d x %d give %zu",
                                  v->source, here, n, v->dims[0], v->dims[1], v->dims[2], v->npts);
            if (v->points.v) return cvr__error(ctx, CVR_ERR_FORMAT, "%s: byte %zu: a second POINTS", v->source, here);
            snprintf(v->points.name, sizeof v->points.name, "Points");
            v->points.ncomp = 3;
            v->points.ntuples = n;
            v->points.type = ty;
            if ((s = read_values(&l, &v->points, ty, 0))) return s;
        } else if (ieq(t, "POINT_DATA") || ieq(t, "CELL_DATA")) {
            size_t n, here = at;
            int is_point = ieq(t, "POINT_DATA");
            if ((s = expect_count(&l, t, 0, SIZE_MAX / 16, &n))) return s;
            if (is_point && (!have_dims || n != v->npts))
                return cvr__error(ctx, CVR_ERR_MISMATCH, "%s: byte %zu: POINT_DATA %zu, the grid has %zu points", v->source,
                                  here, n, v->npts);
            if (!is_point && (!have_dims || n != v->ncells))
                return cvr__error(ctx, CVR_ERR_MISMATCH, "%s: byte %zu: CELL_DATA %zu, the grid has %zu cells", v->source,
                                  here, n, v->ncells);
            section = is_point ? 1 : 2;
            cell_tuples = n;
        } else if (ieq(t, "SCALARS") || ieq(t, "VECTORS") || ieq(t, "NORMALS") || ieq(t, "TENSORS") ||
                   ieq(t, "TENSORS6") || ieq(t, "TEXTURE_COORDINATES") || ieq(t, "COLOR_SCALARS")) {
            size_t here = at, nc = 1;
            if (section == 0)
                return cvr__error(ctx, CVR_ERR_FORMAT, "%s: byte %zu: %s before POINT_DATA or CELL_DATA", v->source, here, t);
            char kw[CVR__VTK_NAME_MAX];
            memcpy(kw, t, sizeof kw);
            if ((s = expect_token(&l, name, sizeof name, "an array name", NULL))) return s;
            cvr_vtk_type ty = CVR_VTK_FLOAT32;
            int colours = 0;
            if (ieq(kw, "COLOR_SCALARS")) {
                if ((s = expect_count(&l, "COLOR_SCALARS components", 1, 16, &nc))) return s;
                colours = 1;
            } else if (ieq(kw, "TEXTURE_COORDINATES")) {
                if ((s = expect_count(&l, "TEXTURE_COORDINATES dimension", 1, 3, &nc)) || (s = expect_type(&l, &ty)))
                    return s;
            } else {
                if ((s = expect_type(&l, &ty))) return s;
                nc = ieq(kw, "SCALARS") ? 1 : ieq(kw, "TENSORS") ? 9 : ieq(kw, "TENSORS6") ? 6 : 3;
                if (ieq(kw, "SCALARS") && more_on_line(&l) && (s = expect_count(&l, "SCALARS components", 1, 4, &nc)))
                    return s;
                if (ieq(kw, "SCALARS")) {
                    /* an optional LOOKUP_TABLE line, any name */
                    size_t save = l.pos;
                    char lt[CVR__VTK_NAME_MAX];
                    int rr = token(&l, lt, sizeof lt, NULL);
                    if (rr < 0) return CVR_ERR_FORMAT;
                    if (rr > 0 && ieq(lt, "LOOKUP_TABLE")) {
                        if ((s = expect_token(&l, lt, sizeof lt, "a lookup table name", NULL))) return s;
                    } else {
                        l.pos = save;
                    }
                }
            }
            size_t nt = section == 1 ? v->npts : cell_tuples;
            if ((s = read_array(&l, name, (int)nc, nt, ty, colours, 1, section == 1 ? CVR_VTK_POINT_DATA : CVR_VTK_CELL_DATA)))
                return s;
        } else if (ieq(t, "LOOKUP_TABLE")) {
            size_t size;
            if ((s = expect_token(&l, name, sizeof name, "a lookup table name", NULL)) ||
                (s = expect_count(&l, "LOOKUP_TABLE size", 0, SIZE_MAX / 16, &size)))
                return s;
            if ((s = read_array(&l, name, 4, size, CVR_VTK_FLOAT32, 1, 0, CVR_VTK_FIELD_DATA))) return s;
        } else if (ieq(t, "FIELD")) {
            size_t narr;
            if ((s = expect_token(&l, name, sizeof name, "a field name", NULL)) ||
                (s = expect_count(&l, "FIELD arrays", 0, 65535, &narr)))
                return s;
            for (size_t k = 0; k < narr; k++) {
                size_t here = 0, nc, nt;
                cvr_vtk_type ty;
                if ((s = expect_token(&l, name, sizeof name, "a field array name", &here))) return s;
                if (!strcmp(name, "NULL_ARRAY")) continue;
                if ((s = expect_count(&l, "components", 1, 64, &nc)) || (s = expect_count(&l, "tuples", 0, SIZE_MAX / 512, &nt)) ||
                    (s = expect_type(&l, &ty)))
                    return s;
                if (section == 1 && nt != v->npts)
                    return cvr__error(ctx, CVR_ERR_MISMATCH, "%s: byte %zu: FIELD array '%s' has %zu tuples, the grid %zu points",
                                      v->source, here, name, nt, v->npts);
                if (section == 2 && nt != v->ncells)
                    return cvr__error(ctx, CVR_ERR_MISMATCH, "%s: byte %zu: FIELD array '%s' has %zu tuples, the grid %zu cells",
                                      v->source, here, name, nt, v->ncells);
                cvr_vtk_assoc as = section == 1 ? CVR_VTK_POINT_DATA : section == 2 ? CVR_VTK_CELL_DATA : CVR_VTK_FIELD_DATA;
                if ((s = read_array(&l, name, (int)nc, nt, ty, 0, 1, as))) return s;
                maybe_metadata(&l); /* L4 */
            }
        } else if (ieq(t, "METADATA")) {
            skip_metadata(&l); /* L4 */
        } else {
            return cvr__error(ctx, CVR_ERR_FORMAT, "%s: byte %zu: unknown keyword '%s'", v->source, at, t);
        }
    }
    if (!v->points.v) return cvr__error(ctx, CVR_ERR_FORMAT, "%s: byte %zu: no POINTS in the file", v->source, l.n);
    return CVR_OK;
}

cvr_status cvr__vtk_legacy_parse(cvr_ctx *ctx, cvr_vtk *v, const unsigned char *data, size_t len)
{
    cvr__c_locale cl; /* C1 of core/locale_c.c: numbers with '.' whatever the host's LC_NUMERIC */
    cvr__c_locale_enter(&cl);
    cvr_status s = legacy_parse_c(ctx, v, data, len);
    cvr__c_locale_leave(&cl);
    return s;
}
