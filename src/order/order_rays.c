/* order_rays.c — checks a back-to-front cell order against the cells each pixel's ray crosses
 * (issue 27): an order check that shares no code with the order (paper section 3.1 states the
 * requirement — no cell drawn before one that occludes it — and this tests it where it matters,
 * on the rays through pixel centres). Omits what a ray between pixel centres sees.
 *
 * Rules:
 *   OR1 Rays: the pixel-centre rays of the camera, cvr_camera_ray(x + 0.5, y + 0.5), the
 *       oracle's rays (include/cvr/raycast.h, "Pixels"); t >= 0 along the unit direction.
 *   OR2 Cells: each hexahedron as the six tetrahedra around its corner-0/corner-7 diagonal (the
 *       split the oracle integrates); a ray meets a tetrahedron on the interval where all four
 *       barycentric coordinates are >= 0, found here by clipping the ray against the four face
 *       planes (a plain intersection written for this check; tetrahedra of zero volume are
 *       skipped). A cell's crossing is the union of its tetrahedra's intervals: entry t0 (the
 *       smallest), exit t1 (the largest), length d (their summed lengths), and the scalar at
 *       entry and exit (linear in the tetrahedron holding each).
 *   OR3 Candidates: only the pixels whose centres lie in the bounding box of a cell's projected
 *       corners are tried (cvr_camera_project); a cell with a corner behind a perspective eye is
 *       tried on every pixel.
 *   OR4 Pairs: along each ray the crossings sorted by entry (nearest first, ties by cell); every
 *       pair of cells on the ray is checked (k (k - 1) / 2 for k crossings); a pair is violated
 *       when the nearer cell (smaller entry) is drawn first — its light is then composited
 *       under the farther cell's.
 *   OR5 Change: swapping two layers A, B of one pixel changes it by a_A a_B (c_A - c_B) per
 *       channel (straight colours; what lies in front only attenuates it), and an order reaches
 *       the correct one by swapping each violated pair once, so the sum over a pixel's violated
 *       pairs bounds its change. Reported twice: with each cell's values on the ray (alpha
 *       1 - exp(-opacity tau(s) d / u) and colour intensity C(s) at s, the mean of the entry and
 *       exit scalars — the values incoherent projection gives the ray), and as a bound, with the
 *       largest alpha and the widest colour difference the transfer function takes over each
 *       cell's corner-scalar range (a method's layer lies within it).
 *   OR6 Several blocks (cvr_multiblock_verify_rays, issue 31): the crossings of every block's
 *       cells in one list, each cell named by its global id (block b's cell c is c plus the cells
 *       of blocks 0 .. b-1), then OR4-OR5 over that list: a ray leaving one block and entering
 *       another, or crossing two that overlap, pairs the cells of both. Counted here from the
 *       blocks' sizes, not taken from the multi-block order. */
#include "cvr/order.h"
#include "core/ctx_internal.h"
#include "grid/grid_internal.h"
#include "cvr/transfer.h"
#include "cvr/multiblock.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct crossing {
    uint32_t pix, cell;
    double t0;          /* entry */
    float a, amax;      /* alpha at the mean scalar; largest alpha over the cell's range */
    float c[3];         /* colour at the mean scalar */
    float cmin[3], cmax[3]; /* colour range over the cell's scalar range */
} crossing;

/* OR2: the six tetrahedra of the corner-0/corner-7 split (corner n = (i+(n&1), j+(n>>1&1), k+(n>>2&1))) */
static const int tets[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* OR2: the ray's interval in tetrahedron p[4] ([*t0, *t1], 0 when it misses or the tetrahedron
 * is flat) and the barycentric coordinates' values at t = 0 and their slopes. */
static int ray_tet(double p[4][3], const double o[3], const double d[3], double *t0, double *t1,
                   double l0[4], double dl[4])
{
    double lo = 0.0, hi = INFINITY;
    for (int v = 0; v < 4; v++) {
        const double *a = p[(v + 1) & 3], *b = p[(v + 2) & 3], *c = p[(v + 3) & 3];
        double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        double pv[3] = {p[v][0] - a[0], p[v][1] - a[1], p[v][2] - a[2]};
        double h = dot3(n, pv); /* n . (P_v - a): the height of v over the opposite face, scaled */
        if (!(fabs(h) > 0.0)) return 0;
        double oa[3] = {o[0] - a[0], o[1] - a[1], o[2] - a[2]};
        l0[v] = dot3(n, oa) / h; /* barycentric coordinate of v at t = 0 */
        dl[v] = dot3(n, d) / h;  /* its slope along t */
        if (dl[v] == 0.0) {
            if (l0[v] < 0.0) return 0;
        } else if (dl[v] > 0.0) {
            double t = -l0[v] / dl[v];
            if (t > lo) lo = t;
        } else {
            double t = -l0[v] / dl[v];
            if (t < hi) hi = t;
        }
    }
    if (!(hi > lo)) return 0;
    *t0 = lo;
    *t1 = hi;
    return 1;
}

/* The transfer function's largest opacity and colour range over scalars [s0, s1] (piecewise
 * linear: the extremes lie at the ends or at breakpoints inside). */
static void tf_range(const cvr_tf *tf, double s0, double s1, double *amax, double cmin[3], double cmax[3])
{
    double q[4];
    cvr_tf_eval(tf, s0, q);
    *amax = q[3];
    for (int c = 0; c < 3; c++) cmin[c] = cmax[c] = q[c];
    cvr_tf_eval(tf, s1, q);
    if (q[3] > *amax) *amax = q[3];
    for (int c = 0; c < 3; c++) {
        cmin[c] = q[c] < cmin[c] ? q[c] : cmin[c];
        cmax[c] = q[c] > cmax[c] ? q[c] : cmax[c];
    }
    size_t n = cvr_tf_num_points(tf);
    const cvr_tf_point *pts = cvr_tf_points_abs(tf);
    for (size_t i = 0; pts && i < n; i++) {
        if (!(pts[i].s > s0 && pts[i].s < s1)) continue;
        cvr_tf_eval(tf, pts[i].s, q);
        if (q[3] > *amax) *amax = q[3];
        for (int c = 0; c < 3; c++) {
            cmin[c] = q[c] < cmin[c] ? q[c] : cmin[c];
            cmax[c] = q[c] > cmax[c] ? q[c] : cmax[c];
        }
    }
}

static int cmp_crossing(const void *pa, const void *pb)
{
    const crossing *a = pa, *b = pb;
    if (a->pix != b->pix) return a->pix < b->pix ? -1 : 1;
    if (a->t0 != b->t0) return a->t0 < b->t0 ? -1 : 1;
    return a->cell < b->cell ? -1 : a->cell > b->cell;
}

/* A growing list of crossings. */
typedef struct xlist {
    crossing *xs;
    size_t n, cap;
} xlist;

/* OR1-OR3, OR5's per-cell values: append to L the crossings of g's cells drawn by the order
 * (pos[base + c] != UINT32_MAX) and not blanked, each named base + c (OR6: the global id). */
static cvr_status gather(cvr_ctx *ctx, const cvr_grid *g, const cvr_camera *cam, const cvr_tf *tf,
                         const cvr_order_ray_opts *opts, const uint32_t *pos, size_t base, xlist *L)
{
    const int w = cam->width, h = cam->height;
    const int ni = g->ni, nj = g->nj, mi = ni - 1, mj = nj - 1, mk = g->nk - 1;
    const double k_ext = opts->opacity / opts->unit_distance;
    for (int k = 0; k < mk; k++)
        for (int j = 0; j < mj; j++)
            for (int i = 0; i < mi; i++) {
                size_t c = (size_t)i + (size_t)mi * ((size_t)j + (size_t)mj * (size_t)k);
                if (pos[base + c] == UINT32_MAX || g->cell_blank[c]) continue;
                double P[8][3], S[8];
                double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
                int behind = 0;
                for (int n = 0; n < 8; n++) {
                    size_t pt = (size_t)(i + (n & 1)) + (size_t)ni * ((size_t)(j + ((n >> 1) & 1)) +
                                                                     (size_t)nj * (size_t)(k + ((n >> 2) & 1)));
                    memcpy(P[n], g->xyz + 3 * pt, sizeof P[n]);
                    S[n] = g->scalar[pt];
                    double win[3];
                    cvr_camera_project(cam, P[n], win);
                    if (!isfinite(win[0]) || !isfinite(win[1])) behind = 1;
                    if (cam->perspective) { /* at or behind the eye plane: z_eye >= 0 */
                        double e[3] = {P[n][0] - cam->eye[0], P[n][1] - cam->eye[1], P[n][2] - cam->eye[2]};
                        if (dot3(e, cam->back) >= 0.0) behind = 1;
                    }
                    xlo = win[0] < xlo ? win[0] : xlo;
                    xhi = win[0] > xhi ? win[0] : xhi;
                    ylo = win[1] < ylo ? win[1] : ylo;
                    yhi = win[1] > yhi ? win[1] : yhi;
                }
                int x0 = 0, x1 = w - 1, y0 = 0, y1 = h - 1; /* OR3 */
                if (!behind) {
                    double fx0 = ceil(xlo - 0.5), fx1 = floor(xhi - 0.5), fy0 = ceil(ylo - 0.5), fy1 = floor(yhi - 0.5);
                    if (fx1 < 0 || fy1 < 0 || fx0 > w - 1 || fy0 > h - 1) continue;
                    x0 = fx0 > 0 ? (int)fx0 : 0;
                    y0 = fy0 > 0 ? (int)fy0 : 0;
                    x1 = fx1 < w - 1 ? (int)fx1 : w - 1;
                    y1 = fy1 < h - 1 ? (int)fy1 : h - 1;
                }
                double amax_tf, cmn[3], cmx[3];
                tf_range(tf, g->cell_min[c], g->cell_max[c], &amax_tf, cmn, cmx);
                for (int y = y0; y <= y1; y++)
                    for (int x = x0; x <= x1; x++) {
                        double r[6]; /* OR1 */
                        cvr_camera_ray(cam, x + 0.5, y + 0.5, r, r + 3);
                        double tin = INFINITY, tout = -INFINITY, len = 0.0, sin_ = 0.0, sout = 0.0;
                        for (int q = 0; q < 6; q++) { /* OR2 */
                            double p[4][3], l0[4], dl[4], ta, tb;
                            for (int v = 0; v < 4; v++) memcpy(p[v], P[tets[q][v]], sizeof p[v]);
                            if (!ray_tet(p, r, r + 3, &ta, &tb, l0, dl)) continue;
                            len += tb - ta;
                            if (ta < tin) {
                                tin = ta;
                                sin_ = 0.0;
                                for (int v = 0; v < 4; v++) sin_ += (l0[v] + ta * dl[v]) * S[tets[q][v]];
                            }
                            if (tb > tout) {
                                tout = tb;
                                sout = 0.0;
                                for (int v = 0; v < 4; v++) sout += (l0[v] + tb * dl[v]) * S[tets[q][v]];
                            }
                        }
                        if (!(len > 0.0)) continue;
                        if (L->n == L->cap) {
                            size_t nc2 = L->cap ? 2 * L->cap : 4096;
                            crossing *nx2 = realloc(L->xs, nc2 * sizeof *L->xs);
                            if (!nx2) return cvr__error(ctx, CVR_ERR_NOMEM, "order verify rays: out of memory");
                            L->xs = nx2;
                            L->cap = nc2;
                        }
                        crossing *X = &L->xs[L->n++];
                        X->pix = (uint32_t)((size_t)y * (size_t)w + (size_t)x);
                        X->cell = (uint32_t)(base + c);
                        X->t0 = tin;
                        double q[4]; /* OR5: the values at the mean of the entry and exit scalars */
                        cvr_tf_eval(tf, 0.5 * (sin_ + sout), q);
                        X->a = (float)(1.0 - exp(-k_ext * q[3] * len));
                        X->amax = (float)(1.0 - exp(-k_ext * amax_tf * len));
                        for (int ch = 0; ch < 3; ch++) {
                            X->c[ch] = (float)(opts->intensity * q[ch]);
                            X->cmin[ch] = (float)(opts->intensity * cmn[ch]);
                            X->cmax[ch] = (float)(opts->intensity * cmx[ch]);
                        }
                    }
            }
    return CVR_OK;
}

/* OR4, OR5: sort the crossings by pixel, entry and cell, and check every pair on each ray. */
static void check_pairs(xlist *L, const uint32_t *pos, int w, cvr_order_ray_report *rep)
{
    crossing *xs = L->xs;
    const size_t nx = L->n;
    rep->crossings = nx;
    if (nx) qsort(xs, nx, sizeof *xs, cmp_crossing);
    for (size_t b = 0; b < nx;) { /* OR4 */
        size_t e = b;
        while (e < nx && xs[e].pix == xs[b].pix) e++;
        double chg[3] = {0, 0, 0}, bnd[3] = {0, 0, 0};
        uint64_t v0 = rep->violations;
        for (size_t p = b; p < e; p++)
            for (size_t q = p + 1; q < e; q++) {
                rep->pairs_checked++;
                if (pos[xs[p].cell] > pos[xs[q].cell]) continue; /* nearer drawn later: right */
                rep->violations++;
                if (rep->example_cells[0] == UINT32_MAX) {
                    rep->example_cells[0] = xs[p].cell;
                    rep->example_cells[1] = xs[q].cell;
                    rep->example_pixel[0] = (int)(xs[p].pix % (uint32_t)w);
                    rep->example_pixel[1] = (int)(xs[p].pix / (uint32_t)w);
                }
                for (int ch = 0; ch < 3; ch++) { /* OR5 */
                    chg[ch] += fabs((double)xs[p].a * xs[q].a * ((double)xs[p].c[ch] - xs[q].c[ch]));
                    double dmax = fmax((double)xs[p].cmax[ch] - xs[q].cmin[ch], (double)xs[q].cmax[ch] - xs[p].cmin[ch]);
                    bnd[ch] += (double)xs[p].amax * xs[q].amax * fmax(dmax, 0.0);
                }
            }
        if (rep->violations > v0) rep->pixels_affected++;
        for (int ch = 0; ch < 3; ch++) {
            rep->max_change = fmax(rep->max_change, chg[ch]);
            rep->max_change_bound = fmax(rep->max_change_bound, bnd[ch]);
        }
        b = e;
    }
}

/* The checks both entry points make first: arguments, options, camera size. */
static cvr_status check_args(cvr_ctx *ctx, const void *grid, const cvr_camera *cam, const cvr_tf *tf,
                             const cvr_order_ray_opts *opts, const uint32_t *cells, size_t count,
                             cvr_order_ray_report *rep)
{
    if (rep) memset(rep, 0, sizeof *rep);
    if (!grid || !cam || !tf || !opts || !rep || (!cells && count > 0))
        return cvr__error(ctx, CVR_ERR_ARG, "order verify rays: NULL argument");
    rep->example_cells[0] = rep->example_cells[1] = UINT32_MAX;
    rep->example_pixel[0] = rep->example_pixel[1] = -1;
    return CVR_OK;
}

static cvr_status check_optics(cvr_ctx *ctx, const cvr_camera *cam, const cvr_order_ray_opts *opts)
{
    if (!(opts->unit_distance > 0.0) || !(opts->opacity >= 0.0) || !(opts->intensity >= 0.0) ||
        !isfinite(opts->unit_distance) || !isfinite(opts->opacity) || !isfinite(opts->intensity))
        return cvr__error(ctx, CVR_ERR_ARG, "order verify rays: unit distance must be > 0, opacity and intensity >= 0");
    const int w = cam->width, h = cam->height;
    if (w < 1 || h < 1 || w > 16384 || h > 16384)
        return cvr__error(ctx, CVR_ERR_ARG, "order verify rays: camera size %dx%d outside 1..16384", w, h);
    return CVR_OK;
}

/* Each cell's position in the order (UINT32_MAX: not drawn) over nc cells into *out. */
static cvr_status positions(cvr_ctx *ctx, const uint32_t *cells, size_t count, size_t nc, const char *what,
                            uint32_t **out)
{
    *out = NULL;
    if (count > nc) return cvr__error(ctx, CVR_ERR_ARG, "order verify rays: %zu cells in an order of a %zu-cell %s", count, nc, what);
    uint32_t *pos = malloc((nc ? nc : 1) * sizeof *pos);
    if (!pos) return cvr__error(ctx, CVR_ERR_NOMEM, "order verify rays: out of memory");
    for (size_t c = 0; c < nc; c++) pos[c] = UINT32_MAX;
    for (size_t t = 0; t < count; t++) {
        if (cells[t] >= nc || pos[cells[t]] != UINT32_MAX) {
            free(pos);
            return cvr__error(ctx, CVR_ERR_ARG, "order verify rays: entry %zu (cell %u) is outside the %s or repeated", t,
                              (unsigned)cells[t], what);
        }
        pos[cells[t]] = (uint32_t)t;
    }
    *out = pos;
    return CVR_OK;
}

cvr_status cvr_order_verify_rays(cvr_ctx *ctx, const cvr_grid *g, const cvr_camera *cam, const cvr_tf *tf,
                                 const cvr_order_ray_opts *opts, const uint32_t *cells, size_t count,
                                 cvr_order_ray_report *rep)
{
    cvr_status st = check_args(ctx, g, cam, tf, opts, cells, count, rep);
    if (st) return st;
    if (!g->finalized || !g->cell_blank) return cvr__error(ctx, CVR_ERR_STATE, "order verify rays: grid is not finalized");
    if ((st = check_optics(ctx, cam, opts))) return st;
    uint32_t *pos = NULL;
    if ((st = positions(ctx, cells, count, g->ncells, "grid", &pos))) return st;
    xlist L = {NULL, 0, 0};
    st = gather(ctx, g, cam, tf, opts, pos, 0, &L);
    if (!st) {
        rep->rays = (uint64_t)cam->width * (uint64_t)cam->height;
        check_pairs(&L, pos, cam->width, rep);
    }
    free(L.xs);
    free(pos);
    return st;
}

/* OR6: every block's crossings in one list, the cells named by global id (the blocks' cells
 * numbered one after the other in block order: block b's local cell c is the sum of the cells
 * of blocks 0 .. b-1, plus c), then OR4-OR5 over the list: a ray that leaves one block and
 * enters another, or crosses two that overlap, has its cells of both blocks paired. */
cvr_status cvr_multiblock_verify_rays(cvr_ctx *ctx, const cvr_multiblock *mb, const cvr_camera *cam,
                                      const cvr_tf *tf, const cvr_order_ray_opts *opts, const uint32_t *cells,
                                      size_t count, cvr_order_ray_report *rep)
{
    cvr_status st = check_args(ctx, mb, cam, tf, opts, cells, count, rep);
    if (st) return st;
    const int nb = cvr_multiblock_num_blocks(mb);
    if (nb < 1) return cvr__error(ctx, CVR_ERR_ARG, "order verify rays: the multi-block grid has no blocks");
    size_t total = 0;
    for (int b = 0; b < nb; b++) {
        const cvr_grid *g = cvr_multiblock_block(mb, b);
        if (!g || !g->finalized || !g->cell_blank)
            return cvr__error(ctx, CVR_ERR_STATE, "order verify rays: block %d of %d is not finalized", b, nb);
        if (g->ncells >= (size_t)UINT32_MAX - total)
            return cvr__error(ctx, CVR_ERR_LIMIT, "order verify rays: more than %u cells over the blocks (block %d of %d)",
                              (unsigned)(UINT32_MAX - 1), b, nb);
        total += g->ncells;
    }
    if ((st = check_optics(ctx, cam, opts))) return st;
    uint32_t *pos = NULL;
    if ((st = positions(ctx, cells, count, total, "multi-block grid", &pos))) return st;
    xlist L = {NULL, 0, 0};
    size_t base = 0;
    for (int b = 0; b < nb && !st; b++) {
        const cvr_grid *g = cvr_multiblock_block(mb, b);
        st = gather(ctx, g, cam, tf, opts, pos, base, &L);
        base += g->ncells;
    }
    if (!st) {
        rep->rays = (uint64_t)cam->width * (uint64_t)cam->height;
        check_pairs(&L, pos, cam->width, rep);
    }
    free(L.xs);
    free(pos);
    return st;
}
