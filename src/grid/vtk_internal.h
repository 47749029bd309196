/* vtk_internal.h — the private layout of cvr_vtk and the helpers the VTK readers share
 * (vtk_array.c), for vtk.c, vtk_legacy.c and vtk_xml.c. */
#ifndef CVR_VTK_INTERNAL_H
#define CVR_VTK_INTERNAL_H
#include "cvr/vtk.h"
#include <stddef.h>
#include <stdint.h>

#define CVR__VTK_NAME_MAX 256
#define CVR__VTK_WHERE_MAX 48

/* A .pvts (PStructuredGrid) as its XML lists it (vtk_xml.c, rule X7): the whole extent and, per
 * <Piece>, its extent, its Source (a path relative to the .pvts's folder, checked: not absolute,
 * no '..') and the line it is on. vtk.c loads and merges the pieces. */
typedef struct cvr__vtk_pvts {
    int whole[6];
    int npieces;
    int (*ext)[6];
    char **src;
    unsigned long *line;
} cvr__vtk_pvts;

typedef struct cvr__vtk_array {
    char name[CVR__VTK_NAME_MAX];
    int ncomp;
    cvr_vtk_type type;
    size_t ntuples;
    double *v;                      /* ncomp * ntuples */
    char where[CVR__VTK_WHERE_MAX]; /* "line 12" or "byte 345": where it starts in the file */
} cvr__vtk_array;

struct cvr_vtk {
    cvr_vtk_format format;
    char source[512];
    int ext[6];
    int dims[3];
    size_t npts, ncells;
    cvr__vtk_array points;
    cvr__vtk_array *arrays; /* point data */
    int narrays, cap;
    cvr__vtk_array *carrays; /* cell data (ncells tuples each) */
    int ncarrays, ccap;
    cvr__vtk_array *farrays; /* field data (any number of tuples) */
    int nfarrays, fcap;
    int pieces;              /* XML: the <Piece> elements merged (1 for legacy files) */
    cvr__vtk_pvts *pvts;     /* a .pvts read by cvr__vtk_xml_parse: its pieces, still to load (vtk.c) */
};

/* Bytes of one value of type t (0 for CVR_VTK_AUTO or out of range). */
size_t cvr__vtk_type_size(cvr_vtk_type t);
/* The XML type name ("Float32") to a type; 0 when unknown. */
cvr_vtk_type cvr__vtk_type_from_name(const char *s);
/* Value k of type t at p, in the given byte order, as a double. */
double cvr__vtk_decode(const unsigned char *p, cvr_vtk_type t, int big_endian);
/* Set the extent (6 ints) and the dims and point count from it, within ctx's max_points.
 * CVR_ERR_DIMS when an axis has fewer than 2 points or the total is absurd. */
cvr_status cvr__vtk_set_extent(cvr_ctx *ctx, cvr_vtk *v, const int ext[6], const char *where);
/* A new array at the end of v->arrays (zeroed, values not allocated); NULL on no memory (reported). */
cvr__vtk_array *cvr__vtk_add_array(cvr_ctx *ctx, cvr_vtk *v);
/* The same for point, cell or field data. */
cvr__vtk_array *cvr__vtk_add_array_at(cvr_ctx *ctx, cvr_vtk *v, cvr_vtk_assoc assoc);
/* Value x read from text, as the declared type stores it (rule A1 in vtk_array.c): Float32
 * through float (the caller parses Float32 text with strtof), integers must be integers in the
 * type's range. 0 ok, -1 when x does not fit the type. */
int cvr__vtk_store_text_value(double x, cvr_vtk_type t, double *out);
/* Allocate a->v for ncomp * ntuples values (overflow and limit checked; the sizes must already
 * have been checked against the file). */
cvr_status cvr__vtk_alloc_values(cvr_ctx *ctx, const cvr_vtk *v, cvr__vtk_array *a);
/* Free everything v holds (not v). */
void cvr__vtk_clear(cvr_vtk *v);

/* The readers: fill v (already zeroed, source set) from the buffer; on failure the caller
 * destroys v. data[len] need not be NUL. */
cvr_status cvr__vtk_legacy_parse(cvr_ctx *ctx, cvr_vtk *v, const unsigned char *data, size_t len);
cvr_status cvr__vtk_xml_parse(cvr_ctx *ctx, cvr_vtk *v, const unsigned char *data, size_t len);
/* Free a .pvts listing (accepts NULL). */
void cvr__vtk_pvts_free(cvr__vtk_pvts *p);
/* X6 (vtk_xml.c): the pieces parts[0..nparts) (NULL entries: empty pieces) merged into v (its
 * lists empty) over the extent whole; `where` names whole in messages. */
cvr_status cvr__vtk_merge_into(cvr_ctx *ctx, cvr_vtk *v, cvr_vtk *const *parts, int nparts, const int whole[6],
                               const char *where);

#endif
