/* multiblock.c — multi-block grids (issue 31): a cvr_multiblock holds N blocks (cvr_grid each)
 * and what joins them. Design, the first slice:
 *   MB1  A cvr_multiblock owns an array of finalized blocks, 0-based, at most
 *        CVR_MULTIBLOCK_MAX_BLOCKS (4,096: the interface search is quadratic in the blocks'
 *        faces). Loaders: PLOT3D multi-grid (plot3d.c, every grid of the file), `.vtm` (vtm.c).
 *        The blocks are independent grids; nothing is merged: each keeps its own IBLANK, hidden
 *        cells, scalar and Q.
 *   MB2  Point-matched interfaces: face F of block a (F in grid.h's face numbering) and face G of
 *        block b are candidates when G's two axes have F's point counts in one of 8 orientations
 *        (bit 0: G's axes swapped, bit 1: G's first axis reversed, bit 2: its second) and the
 *        four corners of F coincide with the corresponding corners of G. Pairs are tried in
 *        order (a, F, b, G) with a <= b (a == b, F < G: a block joined to itself, the O-grid's
 *        seam), orientations 0..7, the first whose corners coincide taken.
 *   MB3  Coincide: |pa - pb| (Euclidean, in double) <= tol with tol = 1e-6 x the smallest
 *        nonzero edge length between neighbouring points of face F (a face whose edges all have
 *        zero length: tol 0, exact equality). Points are matched one to one: point (u, v) of F
 *        with the point of G the orientation names, never a nearest-point search.
 *   MB4  A candidate whose every point coincides is a full interface; one whose corners coincide
 *        but some inner point does not is partial (cvr_multiblock_check_interfaces refuses it,
 *        naming both faces and the count). Faces that meet only in part of a face (one block's
 *        face against a sub-rectangle of another's) are not found in this slice.
 *   MB5  Blanking and overlap are per block: IBLANK-0 points and hidden cells are holes of their
 *        block. Overset overlap is reported only as overlapping bounding boxes (cvr info); the
 *        oracle's rule for overlapping segments is MR3 in src/oracle/raycast_multiblock.c.
 *   MB6  cvr_grid_extract copies a sub-range of points (tests split a grid into point-matched
 *        blocks with it: neighbouring sub-ranges share their boundary plane of points exactly). */
#include "grid_internal.h"
#include "core/ctx_internal.h"
#include "cvr/multiblock.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct cvr_multiblock {
    int n, cap;
    cvr_grid **b;
    int have_ifaces;
    size_t nif;
    cvr_mb_interface *ifaces;
};

cvr_status cvr_multiblock_create(cvr_ctx *ctx, cvr_multiblock **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "cvr_multiblock_create: out is NULL");
    *out = calloc(1, sizeof **out);
    if (!*out) return cvr__error(ctx, CVR_ERR_NOMEM, "cvr_multiblock_create: out of memory");
    return CVR_OK;
}

void cvr_multiblock_destroy(cvr_multiblock *mb)
{
    if (!mb) return;
    for (int i = 0; i < mb->n; i++) cvr_grid_destroy(mb->b[i]);
    free(mb->b);
    free(mb->ifaces);
    free(mb);
}

cvr_status cvr_multiblock_add(cvr_ctx *ctx, cvr_multiblock *mb, cvr_grid *block)
{
    if (!mb || !block) {
        cvr_grid_destroy(block);
        return cvr__error(ctx, CVR_ERR_ARG, "cvr_multiblock_add: NULL argument");
    }
    if (!block->finalized) {
        cvr_grid_destroy(block);
        return cvr__error(ctx, CVR_ERR_ARG, "cvr_multiblock_add: block %d is not finalized", mb->n);
    }
    if (mb->n >= CVR_MULTIBLOCK_MAX_BLOCKS) {
        cvr_grid_destroy(block);
        return cvr__error(ctx, CVR_ERR_LIMIT, "cvr_multiblock_add: more than %d blocks", CVR_MULTIBLOCK_MAX_BLOCKS);
    }
    if (mb->n == mb->cap) {
        int nc = mb->cap ? 2 * mb->cap : 8;
        cvr_grid **nb = realloc(mb->b, (size_t)nc * sizeof *nb);
        if (!nb) {
            cvr_grid_destroy(block);
            return cvr__error(ctx, CVR_ERR_NOMEM, "cvr_multiblock_add: out of memory");
        }
        mb->b = nb;
        mb->cap = nc;
    }
    mb->b[mb->n++] = block;
    mb->have_ifaces = 0;
    mb->nif = 0;
    return CVR_OK;
}

int cvr_multiblock_num_blocks(const cvr_multiblock *mb) { return mb ? mb->n : 0; }

const cvr_grid *cvr_multiblock_block(const cvr_multiblock *mb, int b)
{
    return mb && b >= 0 && b < mb->n ? mb->b[b] : NULL;
}

void cvr_multiblock_bounds(const cvr_multiblock *mb, double lo[3], double hi[3])
{
    for (int c = 0; c < 3; c++) lo[c] = hi[c] = 0.0;
    if (!mb) return;
    for (int i = 0; i < mb->n; i++)
        for (int c = 0; c < 3; c++) {
            if (i == 0 || mb->b[i]->lo[c] < lo[c]) lo[c] = mb->b[i]->lo[c];
            if (i == 0 || mb->b[i]->hi[c] > hi[c]) hi[c] = mb->b[i]->hi[c];
        }
}

void cvr_multiblock_scalar_range(const cvr_multiblock *mb, double *smin, double *smax)
{
    int any = 0;
    double a = 0.0, z = 0.0;
    for (int i = 0; mb && i < mb->n; i++) {
        const cvr_grid *g = mb->b[i];
        int live = 0;
        for (size_t c = 0; c < g->ncells && !live; c++) live = !g->cell_blank[c];
        if (!live) continue;
        if (!any || g->smin < a) a = g->smin;
        if (!any || g->smax > z) z = g->smax;
        any = 1;
    }
    if (smin) *smin = a;
    if (smax) *smax = z;
}

size_t cvr_multiblock_num_cells(const cvr_multiblock *mb)
{
    size_t n = 0;
    for (int i = 0; mb && i < mb->n; i++) n += mb->b[i]->ncells;
    return n;
}

const char *cvr_mb_face_name(int face)
{
    static const char *const names[6] = {"-i", "+i", "-j", "+j", "-k", "+k"};
    return face >= 0 && face < 6 ? names[face] : "?";
}

/* ---- faces (MB2) ---------------------------------------------------------------------------- */

/* A face as a 2-D array: point (u, v) of face f is grid point base + u*su + v*sv, u < nu, v < nv;
 * u runs along the lower of the two other axes. */
typedef struct fview {
    size_t base, su, sv;
    int nu, nv;
} fview;

static fview face_view(const cvr_grid *g, int f)
{
    const int n[3] = {g->ni, g->nj, g->nk};
    const size_t s[3] = {1, (size_t)g->ni, (size_t)g->ni * (size_t)g->nj};
    int ax = f >> 1, a0 = ax == 0 ? 1 : 0, a1 = ax == 2 ? 1 : 2;
    fview v;
    v.base = (f & 1) ? (size_t)(n[ax] - 1) * s[ax] : 0;
    v.su = s[a0], v.sv = s[a1], v.nu = n[a0], v.nv = n[a1];
    return v;
}

/* Point of face G (view w) that orientation o maps point (u, v) of F (nu x nv) onto. */
static size_t map_point(const fview *w, int o, int u, int v, int nu, int nv)
{
    int a = u, b = v, na = nu, nb = nv;
    if (o & 1) a = v, b = u, na = nv, nb = nu;
    if (o & 2) a = na - 1 - a;
    if (o & 4) b = nb - 1 - b;
    return w->base + (size_t)a * w->su + (size_t)b * w->sv;
}

static double dist(const double *p, const double *q)
{
    double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}

/* MB3: 1e-6 x the smallest nonzero edge of the face (0 when every edge is of zero length). */
static double face_tol(const cvr_grid *g, const fview *f)
{
    double m = INFINITY;
    for (int v = 0; v < f->nv; v++)
        for (int u = 0; u < f->nu; u++) {
            const double *p = g->xyz + 3 * (f->base + (size_t)u * f->su + (size_t)v * f->sv);
            if (u + 1 < f->nu) {
                double d = dist(p, p + 3 * f->su);
                if (d > 0.0 && d < m) m = d;
            }
            if (v + 1 < f->nv) {
                double d = dist(p, p + 3 * f->sv);
                if (d > 0.0 && d < m) m = d;
            }
        }
    return isfinite(m) ? 1e-6 * m : 0.0;
}

static int dims_fit(const fview *f, const fview *w, int o)
{
    return (o & 1) ? (w->nu == f->nv && w->nv == f->nu) : (w->nu == f->nu && w->nv == f->nv);
}

cvr_status cvr_multiblock_find_interfaces(cvr_ctx *ctx, cvr_multiblock *mb)
{
    if (!mb) return cvr__error(ctx, CVR_ERR_ARG, "cvr_multiblock_find_interfaces: NULL argument");
    mb->nif = 0;
    mb->have_ifaces = 0;
    size_t cap = 0;
    for (int a = 0; a < mb->n; a++) {
        const cvr_grid *ga = mb->b[a];
        for (int F = 0; F < 6; F++) {
            fview fa = face_view(ga, F);
            double tol = face_tol(ga, &fa);
            for (int b = a; b < mb->n; b++) {
                const cvr_grid *gb = mb->b[b];
                for (int G = b == a ? F + 1 : 0; G < 6; G++) {
                    fview fb = face_view(gb, G);
                    for (int o = 0; o < 8; o++) {
                        if (!dims_fit(&fa, &fb, o)) continue;
                        static const int cu[4] = {0, 1, 0, 1}, cv[4] = {0, 0, 1, 1};
                        int corners = 1;
                        for (int c = 0; c < 4 && corners; c++) {
                            int u = cu[c] * (fa.nu - 1), v = cv[c] * (fa.nv - 1);
                            size_t pa = fa.base + (size_t)u * fa.su + (size_t)v * fa.sv;
                            size_t pb = map_point(&fb, o, u, v, fa.nu, fa.nv);
                            corners = dist(ga->xyz + 3 * pa, gb->xyz + 3 * pb) <= tol;
                        }
                        if (!corners) continue;
                        size_t matched = 0, total = (size_t)fa.nu * (size_t)fa.nv;
                        for (int v = 0; v < fa.nv; v++)
                            for (int u = 0; u < fa.nu; u++) {
                                size_t pa = fa.base + (size_t)u * fa.su + (size_t)v * fa.sv;
                                size_t pb = map_point(&fb, o, u, v, fa.nu, fa.nv);
                                matched += dist(ga->xyz + 3 * pa, gb->xyz + 3 * pb) <= tol;
                            }
                        if (mb->nif == cap) {
                            size_t nc = cap ? 2 * cap : 8;
                            cvr_mb_interface *ni = realloc(mb->ifaces, nc * sizeof *ni);
                            if (!ni) return cvr__error(ctx, CVR_ERR_NOMEM, "cvr_multiblock_find_interfaces: out of memory");
                            mb->ifaces = ni;
                            cap = nc;
                        }
                        cvr_mb_interface *it = &mb->ifaces[mb->nif++];
                        it->block_a = a, it->face_a = F, it->block_b = b, it->face_b = G;
                        it->orientation = o, it->points = total, it->matched = matched;
                        break; /* MB2: the first orientation whose corners coincide */
                    }
                }
            }
        }
    }
    mb->have_ifaces = 1;
    return CVR_OK;
}

int cvr_multiblock_interfaces_found(const cvr_multiblock *mb) { return mb && mb->have_ifaces; }
size_t cvr_multiblock_num_interfaces(const cvr_multiblock *mb) { return mb && mb->have_ifaces ? mb->nif : 0; }

cvr_status cvr_multiblock_interface(const cvr_multiblock *mb, size_t i, cvr_mb_interface *out)
{
    if (!mb || !out || !mb->have_ifaces || i >= mb->nif)
        return cvr__error(NULL, CVR_ERR_ARG, "cvr_multiblock_interface: no interface %zu", i);
    *out = mb->ifaces[i];
    return CVR_OK;
}

cvr_status cvr_multiblock_check_interfaces(cvr_ctx *ctx, cvr_multiblock *mb)
{
    if (!mb) return cvr__error(ctx, CVR_ERR_ARG, "cvr_multiblock_check_interfaces: NULL argument");
    cvr_status st;
    if (!mb->have_ifaces && (st = cvr_multiblock_find_interfaces(ctx, mb)) != CVR_OK) return st;
    for (size_t i = 0; i < mb->nif; i++) {
        const cvr_mb_interface *it = &mb->ifaces[i];
        if (it->matched == it->points) continue;
        return cvr__error(ctx, CVR_ERR_MISMATCH,
                          "block %d (%s) face %s and block %d (%s) face %s: their corners coincide but only %zu of "
                          "%zu points do (a half-matched interface; points coincide within 1e-6 of the face's "
                          "smallest edge)",
                          it->block_a, mb->b[it->block_a]->source, cvr_mb_face_name(it->face_a), it->block_b,
                          mb->b[it->block_b]->source, cvr_mb_face_name(it->face_b), it->matched, it->points);
    }
    return CVR_OK;
}

/* ---- sub-ranges (MB6) -------------------------------------------------------------------------- */

cvr_status cvr_grid_extract(cvr_ctx *ctx, const cvr_grid *g, const int lo[3], const int hi[3], cvr_grid **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "cvr_grid_extract: out is NULL");
    *out = NULL;
    if (!g || !lo || !hi) return cvr__error(ctx, CVR_ERR_ARG, "cvr_grid_extract: NULL argument");
    if (!g->finalized) return cvr__error(ctx, CVR_ERR_STATE, "cvr_grid_extract: the grid is not finalized");
    const int n[3] = {g->ni, g->nj, g->nk};
    for (int a = 0; a < 3; a++)
        if (lo[a] < 0 || hi[a] <= lo[a] || hi[a] >= n[a])
            return cvr__error(ctx, CVR_ERR_ARG,
                              "cvr_grid_extract: axis %c range %d..%d is not within 0..%d with at least 2 points",
                              "ijk"[a], lo[a], hi[a], n[a] - 1);
    cvr_grid *s = NULL;
    cvr_status st = cvr_grid_create(ctx, hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1, &s);
    if (st) return st;
    if (g->iblank && (st = cvr_grid_enable_iblank(ctx, s, &(int32_t *){NULL})) != CVR_OK) goto fail;
    if (g->cell_hidden && (st = cvr_grid_enable_cell_hidden(ctx, s, &(uint8_t *){NULL})) != CVR_OK) goto fail;
    if (g->q) {
        s->q = malloc(5 * s->npts * sizeof *s->q);
        if (!s->q) {
            st = cvr__error(ctx, CVR_ERR_NOMEM, "cvr_grid_extract: out of memory");
            goto fail;
        }
        memcpy(s->q_fs, g->q_fs, sizeof s->q_fs);
    }
    for (int k = 0; k < s->nk; k++)
        for (int j = 0; j < s->nj; j++)
            for (int i = 0; i < s->ni; i++) {
                size_t p = cvr__grid_pt(s, i, j, k), q = cvr__grid_pt(g, i + lo[0], j + lo[1], k + lo[2]);
                memcpy(s->xyz + 3 * p, g->xyz + 3 * q, 3 * sizeof(double));
                s->scalar[p] = g->scalar[q];
                if (g->iblank) s->iblank[p] = g->iblank[q];
                if (g->q)
                    for (int c = 0; c < 5; c++) s->q[(size_t)c * s->npts + p] = g->q[(size_t)c * g->npts + q];
                if (g->cell_hidden && i + 1 < s->ni && j + 1 < s->nj && k + 1 < s->nk)
                    s->cell_hidden[cvr_grid_cell_index(s, i, j, k)] =
                        g->cell_hidden[cvr_grid_cell_index(g, i + lo[0], j + lo[1], k + lo[2])];
            }
    s->function = g->function, s->gamma = g->gamma, s->gas_r = g->gas_r;
    cvr_grid_set_scalar_name(s, g->scalar_name);
    char src[CVR__GRID_SOURCE_MAX];
    snprintf(src, sizeof src, "%.400s [%d..%d, %d..%d, %d..%d]", g->source, lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]);
    cvr_grid_set_source(s, src);
    if ((st = cvr_grid_finalize(ctx, s)) != CVR_OK) goto fail;
    *out = s;
    return CVR_OK;
fail:
    cvr_grid_destroy(s);
    return st;
}
