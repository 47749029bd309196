/* grid_internal.h — the private layout of cvr_grid, for modules that walk many cells per
 * frame and want to read fields without a call per access. Read-only for everyone except
 * grid.c, plot3d.c, synthetic.c, q_functions.c and multiblock.c (cvr_grid_extract). Fields are
 * valid after cvr_grid_finalize. */
#ifndef CVR_GRID_INTERNAL_H
#define CVR_GRID_INTERNAL_H
#include "cvr/grid.h"
#include <stddef.h>
#include <stdint.h>

#define CVR__GRID_NAME_MAX 64
#define CVR__GRID_SOURCE_MAX 512

struct cvr_grid {
    int ni, nj, nk;
    size_t npts, ncells;
    double *xyz;          /* 3*npts: x,y,z per point */
    double *scalar;       /* npts */
    int32_t *iblank;      /* npts or NULL */
    uint8_t *cell_blank;  /* ncells: 1 when a corner has IBLANK 0 or the cell is hidden */
    uint8_t *cell_hidden; /* ncells or NULL: 1 for a cell hidden by its file (VTK HIDDENCELL) */
    double *cell_min;     /* ncells: scalar min over the 8 corners */
    double *cell_max;     /* ncells: scalar max over the 8 corners */
    double smin, smax;    /* scalar range over unblanked cells (0,0 when none) */
    double lo[3], hi[3];  /* bounding box of all points */
    int finalized;        /* 1 after a successful cvr_grid_finalize */
    /* PLOT3D Q data (optional): 5*npts, component-major rho, rho*u, rho*v, rho*w, e0. */
    double *q;
    double q_fs[4];       /* free-stream Mach, alpha, Re, time */
    int function;         /* scalar function number in use, 0 when not from Q */
    double gamma, gas_r;  /* constants used for the current function */
    char scalar_name[CVR__GRID_NAME_MAX];
    char source[CVR__GRID_SOURCE_MAX];
};

/* Point index of (i,j,k). */
static inline size_t cvr__grid_pt(const struct cvr_grid *g, int i, int j, int k)
{
    return (size_t)i + (size_t)g->ni * ((size_t)j + (size_t)g->nj * (size_t)k);
}

#endif
