/* grid.c — curvilinear hexahedral grids: storage, index arithmetic, derived per-cell data
 * (blank mask, scalar min/max), cell volume and degeneracy classification (paper §2.4,
 * "no two adjacent edges of zero length, no two adjacent faces of zero area").
 * Omits: multiple scalars per grid (one active scalar, Q kept separately), cell tables. */
#include "grid_internal.h"
#include "core/ctx_internal.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *src_name(const cvr_grid *g) { return g->source[0] ? g->source : "grid"; }

cvr_status cvr_grid_create(cvr_ctx *ctx, int ni, int nj, int nk, cvr_grid **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "cvr_grid_create: out is NULL");
    *out = NULL;
    if (ni < 2 || nj < 2 || nk < 2)
        return cvr__error(ctx, CVR_ERR_DIMS, "grid dimensions %d x %d x %d: each must be at least 2", ni, nj, nk);
    size_t n, n3, nc;
    if (!cvr__mul_size((size_t)ni, (size_t)nj, &n) || !cvr__mul_size(n, (size_t)nk, &n) || n > CVR_GRID_MAX_POINTS)
        return cvr__error(ctx, CVR_ERR_DIMS, "grid dimensions %d x %d x %d: more than %zu points", ni, nj, nk,
                          (size_t)CVR_GRID_MAX_POINTS);
    char where[64];
    snprintf(where, sizeof where, "grid %d x %d x %d", ni, nj, nk);
    cvr_status ls = cvr__limit(ctx, CVR__LIM_POINTS, (uint64_t)n, where);
    if (ls != CVR_OK) return ls;
    n3 = n * 3; /* cannot overflow: n <= 2^28 */
    nc = (size_t)(ni - 1) * (size_t)(nj - 1) * (size_t)(nk - 1);
    cvr_grid *g = calloc(1, sizeof *g);
    if (!g) return cvr__error(ctx, CVR_ERR_NOMEM, "grid: out of memory");
    g->ni = ni;
    g->nj = nj;
    g->nk = nk;
    g->npts = n;
    g->ncells = nc;
    g->xyz = calloc(n3, sizeof *g->xyz);
    g->scalar = calloc(n, sizeof *g->scalar);
    g->cell_blank = calloc(nc, 1);
    g->cell_min = calloc(nc, sizeof *g->cell_min);
    g->cell_max = calloc(nc, sizeof *g->cell_max);
    g->gamma = CVR_GAMMA_DEFAULT;
    g->gas_r = CVR_GAS_R_DEFAULT;
    if (!g->xyz || !g->scalar || !g->cell_blank || !g->cell_min || !g->cell_max) {
        cvr_grid_destroy(g);
        return cvr__error(ctx, CVR_ERR_NOMEM, "grid %d x %d x %d: out of memory", ni, nj, nk);
    }
    *out = g;
    return CVR_OK;
}

void cvr_grid_destroy(cvr_grid *g)
{
    if (!g) return;
    free(g->xyz);
    free(g->scalar);
    free(g->iblank);
    free(g->cell_blank);
    free(g->cell_hidden);
    free(g->cell_min);
    free(g->cell_max);
    free(g->q);
    free(g);
}

void cvr_grid_dims(const cvr_grid *g, int *ni, int *nj, int *nk)
{
    if (ni) *ni = g->ni;
    if (nj) *nj = g->nj;
    if (nk) *nk = g->nk;
}

size_t cvr_grid_num_points(const cvr_grid *g) { return g->npts; }
size_t cvr_grid_num_cells(const cvr_grid *g) { return g->ncells; }
double *cvr_grid_xyz(cvr_grid *g) { return g->xyz; }
const double *cvr_grid_xyz_const(const cvr_grid *g) { return g->xyz; }
double *cvr_grid_scalar(cvr_grid *g) { return g->scalar; }
const double *cvr_grid_scalar_const(const cvr_grid *g) { return g->scalar; }
const char *cvr_grid_scalar_name(const cvr_grid *g) { return g->scalar_name; }
const char *cvr_grid_source(const cvr_grid *g) { return g->source; }
const int32_t *cvr_grid_iblank(const cvr_grid *g) { return g->iblank; }
int cvr_grid_is_finalized(const cvr_grid *g) { return g && g->finalized; }
int cvr_grid_function(const cvr_grid *g) { return g->function; }

static void copy_str(char *dst, size_t cap, const char *s)
{
    if (!s) s = "";
    size_t n = strlen(s);
    if (n >= cap) n = cap - 1;
    memcpy(dst, s, n);
    dst[n] = '\0';
}

void cvr_grid_set_scalar_name(cvr_grid *g, const char *name) { copy_str(g->scalar_name, sizeof g->scalar_name, name); }
void cvr_grid_set_source(cvr_grid *g, const char *source) { copy_str(g->source, sizeof g->source, source); }

cvr_status cvr_grid_enable_iblank(cvr_ctx *ctx, cvr_grid *g, int32_t **out)
{
    if (!g) return cvr__error(ctx, CVR_ERR_ARG, "cvr_grid_enable_iblank: grid is NULL");
    if (!g->iblank) {
        g->iblank = malloc(g->npts * sizeof *g->iblank);
        if (!g->iblank) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory for IBLANK", src_name(g));
        for (size_t p = 0; p < g->npts; p++) g->iblank[p] = 1;
    }
    if (out) *out = g->iblank;
    return CVR_OK;
}

cvr_status cvr_grid_enable_cell_hidden(cvr_ctx *ctx, cvr_grid *g, uint8_t **out)
{
    if (!g) return cvr__error(ctx, CVR_ERR_ARG, "cvr_grid_enable_cell_hidden: grid is NULL");
    if (!g->cell_hidden) {
        g->cell_hidden = calloc(g->ncells, 1);
        if (!g->cell_hidden) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory for hidden cells", src_name(g));
    }
    if (out) *out = g->cell_hidden;
    return CVR_OK;
}

const uint8_t *cvr_grid_cell_hidden(const cvr_grid *g) { return g->cell_hidden; }

cvr_status cvr_grid_finalize(cvr_ctx *ctx, cvr_grid *g)
{
    if (!g) return cvr__error(ctx, CVR_ERR_ARG, "cvr_grid_finalize: grid is NULL");
    g->finalized = 0;
    const int ni = g->ni, nj = g->nj, nk = g->nk;
    for (size_t p = 0; p < g->npts; p++) {
        for (int c = 0; c < 3; c++) {
            if (!isfinite(g->xyz[3 * p + c])) {
                int i = (int)(p % (size_t)ni), j = (int)(p / (size_t)ni % (size_t)nj), k = (int)(p / ((size_t)ni * nj));
                return cvr__error(ctx, CVR_ERR_NONFINITE, "%s: point (%d,%d,%d) has a non-finite %c coordinate",
                                  src_name(g), i, j, k, "xyz"[c]);
            }
        }
        if (!isfinite(g->scalar[p])) {
            int i = (int)(p % (size_t)ni), j = (int)(p / (size_t)ni % (size_t)nj), k = (int)(p / ((size_t)ni * nj));
            return cvr__error(ctx, CVR_ERR_NONFINITE, "%s: point (%d,%d,%d) has a non-finite scalar (%s)", src_name(g),
                              i, j, k, g->scalar_name[0] ? g->scalar_name : "unnamed");
        }
    }
    for (int c = 0; c < 3; c++) g->lo[c] = g->hi[c] = g->xyz[c];
    for (size_t p = 1; p < g->npts; p++) {
        for (int c = 0; c < 3; c++) {
            double v = g->xyz[3 * p + c];
            if (v < g->lo[c]) g->lo[c] = v;
            if (v > g->hi[c]) g->hi[c] = v;
        }
    }
    const size_t sj = (size_t)ni, sk = (size_t)ni * (size_t)nj;
    const size_t off[8] = {0, 1, sj, sj + 1, sk, sk + 1, sk + sj, sk + sj + 1};
    int any = 0;
    double gmin = 0.0, gmax = 0.0;
    size_t c = 0;
    for (int k = 0; k < nk - 1; k++) {
        for (int j = 0; j < nj - 1; j++) {
            for (int i = 0; i < ni - 1; i++, c++) {
                size_t p0 = (size_t)i + sj * (size_t)j + sk * (size_t)k;
                double mn = g->scalar[p0], mx = mn;
                int blank = g->cell_hidden && g->cell_hidden[c];
                for (int n = 0; n < 8; n++) {
                    double v = g->scalar[p0 + off[n]];
                    if (v < mn) mn = v;
                    if (v > mx) mx = v;
                    if (g->iblank && g->iblank[p0 + off[n]] == 0) blank = 1;
                }
                g->cell_min[c] = mn;
                g->cell_max[c] = mx;
                g->cell_blank[c] = (uint8_t)blank;
                if (!blank) {
                    if (!any || mn < gmin) gmin = mn;
                    if (!any || mx > gmax) gmax = mx;
                    any = 1;
                }
            }
        }
    }
    g->smin = gmin;
    g->smax = gmax;
    g->finalized = 1;
    return CVR_OK;
}

size_t cvr_grid_cell_index(const cvr_grid *g, int i, int j, int k)
{
    return (size_t)i + (size_t)(g->ni - 1) * ((size_t)j + (size_t)(g->nj - 1) * (size_t)k);
}

void cvr_grid_cell_ijk(const cvr_grid *g, size_t cell, int *i, int *j, int *k)
{
    size_t ci = (size_t)(g->ni - 1), cj = (size_t)(g->nj - 1);
    if (i) *i = (int)(cell % ci);
    if (j) *j = (int)(cell / ci % cj);
    if (k) *k = (int)(cell / (ci * cj));
}

void cvr_grid_cell_points(const cvr_grid *g, size_t cell, size_t pts[8])
{
    int i, j, k;
    cvr_grid_cell_ijk(g, cell, &i, &j, &k);
    const size_t sj = (size_t)g->ni, sk = (size_t)g->ni * (size_t)g->nj;
    size_t p0 = (size_t)i + sj * (size_t)j + sk * (size_t)k;
    pts[0] = p0;
    pts[1] = p0 + 1;
    pts[2] = p0 + sj;
    pts[3] = p0 + sj + 1;
    pts[4] = p0 + sk;
    pts[5] = p0 + sk + 1;
    pts[6] = p0 + sk + sj;
    pts[7] = p0 + sk + sj + 1;
}

ptrdiff_t cvr_grid_cell_neighbor(const cvr_grid *g, size_t cell, int face)
{
    int i, j, k;
    cvr_grid_cell_ijk(g, cell, &i, &j, &k);
    const ptrdiff_t ci = g->ni - 1, cj = g->nj - 1;
    switch (face) {
    case 0: return i > 0 ? (ptrdiff_t)cell - 1 : -1;
    case 1: return i < g->ni - 2 ? (ptrdiff_t)cell + 1 : -1;
    case 2: return j > 0 ? (ptrdiff_t)cell - ci : -1;
    case 3: return j < g->nj - 2 ? (ptrdiff_t)cell + ci : -1;
    case 4: return k > 0 ? (ptrdiff_t)cell - ci * cj : -1;
    case 5: return k < g->nk - 2 ? (ptrdiff_t)cell + ci * cj : -1;
    default: return -1;
    }
}

/* Face corner lists, counter-clockwise seen from outside a right-handed cell (the normal
 * (c1-c0) x (c2-c0) points out of the cell); checked on the unit cube in test_grid.c. */
static const int face_corners[6][4] = {
    {0, 4, 6, 2}, /* -i */
    {1, 3, 7, 5}, /* +i */
    {0, 1, 5, 4}, /* -j */
    {2, 6, 7, 3}, /* +j */
    {0, 2, 3, 1}, /* -k */
    {4, 5, 7, 6}, /* +k */
};

void cvr_grid_face_corners(int face, int corners[4])
{
    if (face < 0 || face > 5) face = 0;
    for (int n = 0; n < 4; n++) corners[n] = face_corners[face][n];
}

int cvr_grid_cell_blanked(const cvr_grid *g, size_t cell) { return g->cell_blank[cell]; }

void cvr_grid_cell_range(const cvr_grid *g, size_t cell, double *smin, double *smax)
{
    if (smin) *smin = g->cell_min[cell];
    if (smax) *smax = g->cell_max[cell];
}

void cvr_grid_scalar_range(const cvr_grid *g, double *smin, double *smax)
{
    if (smin) *smin = g->smin;
    if (smax) *smax = g->smax;
}

void cvr_grid_bounds(const cvr_grid *g, double lo[3], double hi[3])
{
    for (int c = 0; c < 3; c++) {
        if (lo) lo[c] = g->lo[c];
        if (hi) hi[c] = g->hi[c];
    }
}

/* V1: the volume is the sum of six tetrahedra around the 0-7 diagonal, one per monotone
 * corner path 0 -> a -> b -> 7 (a, b one and two axis steps from corner 0). Each face is
 * then split along the diagonal through corner 0 or 7, which for neighbouring cells is the
 * same diagonal (cell i's +i face diagonal 1-7 is cell i+1's -i face diagonal 0-6), so the
 * split is conforming across the grid and summed volumes equal the volume enclosed by the
 * triangulated grid boundary. Exact (up to rounding) for parallelepipeds and for any cell
 * with planar faces. Each tet is (p0, pa, pb, p7) with det[pa-p0, pb-p0, p7-p0] / 6; odd
 * axis orders list a and b swapped so every term is positive for a right-handed cell. */
static const int vol_tets[6][2] = {{1, 3}, {2, 6}, {4, 5}, {5, 1}, {3, 2}, {6, 4}};

double cvr_grid_cell_volume(const cvr_grid *g, size_t cell)
{
    size_t pts[8];
    cvr_grid_cell_points(g, cell, pts);
    const double *x = g->xyz;
    const double *p0 = x + 3 * pts[0], *p7 = x + 3 * pts[7];
    double d[3] = {p7[0] - p0[0], p7[1] - p0[1], p7[2] - p0[2]};
    double sum = 0.0;
    for (int t = 0; t < 6; t++) {
        const double *pa = x + 3 * pts[vol_tets[t][0]], *pb = x + 3 * pts[vol_tets[t][1]];
        double a[3] = {pa[0] - p0[0], pa[1] - p0[1], pa[2] - p0[2]};
        double b[3] = {pb[0] - p0[0], pb[1] - p0[1], pb[2] - p0[2]};
        double cx = a[1] * b[2] - a[2] * b[1];
        double cy = a[2] * b[0] - a[0] * b[2];
        double cz = a[0] * b[1] - a[1] * b[0];
        sum += cx * d[0] + cy * d[1] + cz * d[2];
    }
    return sum / 6.0;
}

/* The 12 edges as corner pairs: 4 along i, 4 along j, 4 along k. */
static const int cell_edges[12][2] = {
    {0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3}, {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7},
};

static int same_point(const double *a, const double *b) { return a[0] == b[0] && a[1] == b[1] && a[2] == b[2]; }

/* D1: a face has zero area when every triangle of three of its four corners has an exactly
 * zero cross product, i.e. its points are coincident or collinear (no tolerance). */
static int face_zero_area(const double *c[4])
{
    static const int tri[4][3] = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
    for (int t = 0; t < 4; t++) {
        const double *a = c[tri[t][0]], *b = c[tri[t][1]], *e = c[tri[t][2]];
        double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        double v[3] = {e[0] - a[0], e[1] - a[1], e[2] - a[2]};
        if (u[1] * v[2] - u[2] * v[1] != 0.0 || u[2] * v[0] - u[0] * v[2] != 0.0 || u[0] * v[1] - u[1] * v[0] != 0.0)
            return 0;
    }
    return 1;
}

/* D2: a zero-length edge is one whose two corners are exactly the same point. The cell
 * violates the paper's assumptions (§2.4) when two zero-length edges share a corner
 * (assumption 1) or two zero-area faces share an edge, i.e. are not opposite (assumption 2). */
void cvr_grid_cell_degeneracy(const cvr_grid *g, size_t cell, cvr_cell_degeneracy *out)
{
    size_t pts[8];
    cvr_grid_cell_points(g, cell, pts);
    const double *p[8];
    for (int n = 0; n < 8; n++) p[n] = g->xyz + 3 * pts[n];
    int zero_e[12], nze = 0, corner_count[8] = {0};
    int violates = 0;
    for (int e = 0; e < 12; e++) {
        zero_e[e] = same_point(p[cell_edges[e][0]], p[cell_edges[e][1]]);
        if (zero_e[e]) {
            nze++;
            if (++corner_count[cell_edges[e][0]] > 1) violates = 1;
            if (++corner_count[cell_edges[e][1]] > 1) violates = 1;
        }
    }
    int zero_f[6], nzf = 0;
    for (int f = 0; f < 6; f++) {
        const double *c[4];
        for (int n = 0; n < 4; n++) c[n] = p[face_corners[f][n]];
        zero_f[f] = face_zero_area(c);
        nzf += zero_f[f];
    }
    /* faces f and f^1 are opposite; any other pair shares an edge */
    for (int f = 0; f < 6; f++)
        for (int h = f + 1; h < 6; h++)
            if (zero_f[f] && zero_f[h] && (f ^ 1) != h) violates = 1;
    out->zero_edges = nze;
    out->zero_faces = nzf;
    out->violates = violates;
}

cvr_status cvr_grid_set_scalar(cvr_ctx *ctx, cvr_grid *g, const double *values, const char *name)
{
    if (!g || !values) return cvr__error(ctx, CVR_ERR_ARG, "cvr_grid_set_scalar: NULL argument");
    memcpy(g->scalar, values, g->npts * sizeof *g->scalar);
    cvr_grid_set_scalar_name(g, name);
    g->function = 0;
    return cvr_grid_finalize(ctx, g);
}

int cvr_grid_has_q(const cvr_grid *g) { return g && g->q != NULL; }

cvr_status cvr_grid_set_q(cvr_ctx *ctx, cvr_grid *g, const double *q, const double fs[4])
{
    if (!g || !q) return cvr__error(ctx, CVR_ERR_ARG, "cvr_grid_set_q: NULL argument");
    for (size_t p = 0; p < 5 * g->npts; p++)
        if (!isfinite(q[p]))
            return cvr__error(ctx, CVR_ERR_NONFINITE, "%s: Q component %zu at point %zu is not finite", src_name(g),
                              p / g->npts, p % g->npts);
    if (fs)
        for (int c = 0; c < 4; c++)
            if (!isfinite(fs[c]))
                return cvr__error(ctx, CVR_ERR_NONFINITE, "%s: Q free-stream value %d is not finite", src_name(g), c);
    if (!g->q) {
        g->q = malloc(5 * g->npts * sizeof *g->q);
        if (!g->q) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory for Q", src_name(g));
    }
    memcpy(g->q, q, 5 * g->npts * sizeof *g->q);
    for (int c = 0; c < 4; c++) g->q_fs[c] = fs ? fs[c] : 0.0;
    return CVR_OK;
}

const double *cvr_grid_q(const cvr_grid *g, int c)
{
    if (!g || !g->q || c < 0 || c > 4) return NULL;
    return g->q + (size_t)c * g->npts;
}

void cvr_grid_q_freestream(const cvr_grid *g, double fs[4])
{
    for (int c = 0; c < 4; c++) fs[c] = (g && g->q) ? g->q_fs[c] : 0.0;
}
