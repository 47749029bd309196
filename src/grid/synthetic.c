/* synthetic.c — named synthetic curvilinear grids with analytic scalars and known volumes
 * (box, warped, ogrid, graded, degenerate, degenerate-bad; see cvr/synthetic.h). The ogrid
 * stands in for the paper's wrapped, nonconvex grids (Figure 3); the degenerate grids for
 * §2.4's prisms and tetrahedra as degenerate hexahedra. Omits multi-block synthetic grids. */
#include "grid_internal.h"
#include "core/ctx_internal.h"
#include "cvr/synthetic.h"
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846
#define WARP_A 0.1
#define OGRID_R0 0.5
#define OGRID_R1 1.0
#define GRADED_RATIO 100.0
#define GRADED_DELTA 0.02

typedef enum gen_kind { GEN_BOX, GEN_WARPED, GEN_OGRID, GEN_GRADED, GEN_DEGENERATE, GEN_DEGENERATE_BAD } gen_kind;

typedef struct gen_info {
    const char *name;
    gen_kind kind;
    int def[3];    /* default size */
    int min[3];    /* minimum size */
    const char *scalar_name;
} gen_info;

static const gen_info gens[] = {
    {"box", GEN_BOX, {17, 17, 17}, {2, 2, 2}, "x"},
    {"warped", GEN_WARPED, {17, 17, 17}, {2, 2, 2}, "(x+y+z)/3"},
    {"ogrid", GEN_OGRID, {9, 33, 9}, {2, 4, 2}, "x"},
    {"graded", GEN_GRADED, {17, 17, 17}, {2, 2, 2}, "1-exp(-x/0.02)"},
    {"degenerate", GEN_DEGENERATE, {9, 9, 9}, {4, 4, 4}, "x+z"},
    {"degenerate-bad", GEN_DEGENERATE_BAD, {9, 9, 9}, {4, 4, 4}, "x"},
};
#define NGENS (sizeof gens / sizeof gens[0])

const char *cvr_synthetic_names(void) { return "box warped ogrid graded degenerate degenerate-bad"; }

static const gen_info *find_gen(const char *name, size_t len)
{
    for (size_t g = 0; g < NGENS; g++)
        if (strlen(gens[g].name) == len && strncmp(gens[g].name, name, len) == 0) return &gens[g];
    return NULL;
}

static double scalar_of(gen_kind kind, double x, double y, double z)
{
    switch (kind) {
    case GEN_WARPED: return (x + y + z) / 3.0;
    case GEN_GRADED: return 1.0 - exp(-x / GRADED_DELTA);
    case GEN_DEGENERATE: return x + z;
    default: return x; /* box, ogrid, degenerate-bad */
    }
}

int cvr_synthetic_scalar(const char *name, double x, double y, double z, double *value)
{
    if (!name || !value) return -1;
    const gen_info *gi = find_gen(name, strlen(name));
    if (!gi) return -1;
    *value = scalar_of(gi->kind, x, y, z);
    return 0;
}

/* Parse "NAME" or "NAME:NIxNJxNK". Returns CVR_OK and the generator and dims. */
static cvr_status parse_spec(cvr_ctx *ctx, const char *spec, const gen_info **gi, int dims[3])
{
    if (!spec) return cvr__error(ctx, CVR_ERR_ARG, "synthetic grid: spec is NULL");
    const char *colon = strchr(spec, ':');
    size_t len = colon ? (size_t)(colon - spec) : strlen(spec);
    *gi = find_gen(spec, len);
    if (!*gi)
        return cvr__error(ctx, CVR_ERR_ARG, "synthetic grid '%.*s': unknown name; names: %s", (int)(len > 64 ? 64 : len),
                          spec, cvr_synthetic_names());
    for (int a = 0; a < 3; a++) dims[a] = (*gi)->def[a];
    if (colon) {
        const char *s = colon + 1;
        for (int a = 0; a < 3; a++) {
            char *end;
            if (*s < '0' || *s > '9')
                return cvr__error(ctx, CVR_ERR_ARG, "synthetic grid '%s': size must be NIxNJxNK", spec);
            errno = 0;
            long v = strtol(s, &end, 10);
            if (errno || v > 1000000000L)
                return cvr__error(ctx, CVR_ERR_DIMS, "synthetic grid '%s': dimension %.*s is too large", spec,
                                  (int)(end - s > 40 ? 40 : end - s), s);
            dims[a] = (int)v;
            s = end;
            if (a < 2) {
                if (*s != 'x' && *s != 'X')
                    return cvr__error(ctx, CVR_ERR_ARG, "synthetic grid '%s': size must be NIxNJxNK", spec);
                s++;
            } else if (*s) {
                return cvr__error(ctx, CVR_ERR_ARG, "synthetic grid '%s': size must be NIxNJxNK", spec);
            }
        }
    }
    for (int a = 0; a < 3; a++)
        if (dims[a] < (*gi)->min[a])
            return cvr__error(ctx, CVR_ERR_DIMS, "synthetic grid '%s': %s needs at least %d x %d x %d points", spec,
                              (*gi)->name, (*gi)->min[0], (*gi)->min[1], (*gi)->min[2]);
    return CVR_OK;
}

static void set_pt(cvr_grid *g, int i, int j, int k, double x, double y, double z)
{
    double *p = g->xyz + 3 * cvr__grid_pt(g, i, j, k);
    p[0] = x;
    p[1] = y;
    p[2] = z;
}

static void copy_pt(cvr_grid *g, int i, int j, int k, int si, int sj, int sk)
{
    memcpy(g->xyz + 3 * cvr__grid_pt(g, i, j, k), g->xyz + 3 * cvr__grid_pt(g, si, sj, sk), 3 * sizeof(double));
}

/* Even position m of n+1 along [0,1], exact at both ends. */
static double even(int m, int n) { return m == n ? 1.0 : (double)m / (double)n; }

/* S1: geometric position t_m = (q^m - 1)/(q^n - 1) with q = ratio^(1/(n-1)), exact 0 and 1
 * at the ends; for n = 1 the axis is just {0, 1}. */
static double geometric(int m, int n, double ratio)
{
    if (m == 0) return 0.0;
    if (m == n || n == 1) return 1.0;
    double lq = log(ratio) / (double)(n - 1);
    return expm1(lq * (double)m) / expm1(lq * (double)n);
}

/* sin(pi m/n), exactly 0 at both ends (sin(PI) is 1.2e-16, not 0). */
static double sin_pi(int m, int n) { return m == 0 || m == n ? 0.0 : sin(PI * even(m, n)); }

static void build(cvr_grid *g, gen_kind kind)
{
    const int ni = g->ni, nj = g->nj, nk = g->nk;
    for (int k = 0; k < nk; k++) {
        for (int j = 0; j < nj; j++) {
            for (int i = 0; i < ni; i++) {
                double u = even(i, ni - 1), v = even(j, nj - 1), w = even(k, nk - 1);
                double x = u, y = v, z = w;
                switch (kind) {
                case GEN_WARPED: {
                    /* S5: gradient warp d = -(A/pi) grad(cos(pi x) cos(pi y) cos(pi z)); the
                     * sines are exactly 0 on the cube's faces (sin_pi), so boundary points
                     * slide within their face planes. */
                    double si = sin_pi(i, ni - 1), sj = sin_pi(j, nj - 1), sk = sin_pi(k, nk - 1);
                    double ci = cos(PI * u), cj = cos(PI * v), ck = cos(PI * w);
                    x = u + WARP_A * si * cj * ck;
                    y = v + WARP_A * ci * sj * ck;
                    z = w + WARP_A * ci * cj * sk;
                    break;
                }
                case GEN_OGRID: {
                    double r = OGRID_R0 + (OGRID_R1 - OGRID_R0) * u;
                    double th = 2.0 * PI * (double)j / (double)(nj - 1);
                    x = r * cos(th);
                    y = r * sin(th);
                    break;
                }
                case GEN_GRADED:
                    x = geometric(i, ni - 1, GRADED_RATIO);
                    y = geometric(j, nj - 1, GRADED_RATIO);
                    break;
                case GEN_DEGENERATE: y = u * v; break;
                default: break;
                }
                set_pt(g, i, j, k, x, y, z);
            }
        }
    }
    if (kind == GEN_OGRID) {
        /* S2: the seam plane j = nj-1 is an exact copy of j = 0. */
        for (int k = 0; k < nk; k++)
            for (int i = 0; i < ni; i++) copy_pt(g, i, nj - 1, k, i, 0, k);
    } else if (kind == GEN_DEGENERATE) {
        /* S3: cell T = (I,J,K) becomes a tetrahedron: corner pairs 0-1, 2-3 (its -k face
         * collapsed along i) and 4-6, 5-7 (its +k face collapsed along j) coincide. */
        const int I = ni - 2, J = nj - 2, K = nk - 2;
        copy_pt(g, I + 1, J, K, I, J, K);
        copy_pt(g, I + 1, J + 1, K, I, J + 1, K);
        copy_pt(g, I, J + 1, K + 1, I, J, K + 1);
        copy_pt(g, I + 1, J + 1, K + 1, I + 1, J, K + 1);
    } else if (kind == GEN_DEGENERATE_BAD) {
        /* S4: cell (ni-2,0,0) is flattened onto its -i face; cell (0,nj-2,nk-2) is a pyramid. */
        for (int k = 0; k < 2; k++)
            for (int j = 0; j < 2; j++) copy_pt(g, ni - 1, j, k, ni - 2, j, k);
        const int J = nj - 2, K = nk - 2;
        const double *a = g->xyz + 3 * cvr__grid_pt(g, 0, J, K + 1), *b = g->xyz + 3 * cvr__grid_pt(g, 1, J + 1, K + 1);
        double cx = 0.5 * (a[0] + b[0]), cy = 0.5 * (a[1] + b[1]), cz = a[2];
        for (int j = J; j < J + 2; j++)
            for (int i = 0; i < 2; i++) set_pt(g, i, j, K + 1, cx, cy, cz);
    }
    for (size_t p = 0; p < g->npts; p++) {
        const double *q = g->xyz + 3 * p;
        g->scalar[p] = scalar_of(kind, q[0], q[1], q[2]);
    }
}

cvr_status cvr_grid_synthetic(cvr_ctx *ctx, const char *spec, cvr_grid **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "cvr_grid_synthetic: out is NULL");
    *out = NULL;
    const gen_info *gi;
    int d[3];
    cvr_status st = parse_spec(ctx, spec, &gi, d);
    if (st) return st;
    /* max_points named by the spec; beyond CVR_GRID_MAX_POINTS cvr_grid_create says DIMS */
    uint64_t pts = cvr__mul_sat(cvr__mul_sat((uint64_t)d[0], (uint64_t)d[1]), (uint64_t)d[2]);
    if (pts <= CVR_GRID_MAX_POINTS && (st = cvr__limit(ctx, CVR__LIM_POINTS, pts, spec)) != CVR_OK) return st;
    cvr_grid *g;
    st = cvr_grid_create(ctx, d[0], d[1], d[2], &g);
    if (st) return st;
    build(g, gi->kind);
    cvr_grid_set_source(g, spec);
    cvr_grid_set_scalar_name(g, gi->scalar_name);
    st = cvr_grid_finalize(ctx, g);
    if (st) {
        cvr_grid_destroy(g);
        return st;
    }
    *out = g;
    return CVR_OK;
}

double cvr_synthetic_volume(const char *spec)
{
    const gen_info *gi;
    int d[3];
    if (parse_spec(NULL, spec, &gi, d) != CVR_OK) return -1.0;
    switch (gi->kind) {
    case GEN_OGRID: {
        int n = d[1] - 1;
        return (double)n * 0.5 * (OGRID_R1 * OGRID_R1 - OGRID_R0 * OGRID_R0) * sin(2.0 * PI / (double)n) * 1.0;
    }
    case GEN_DEGENERATE:
    case GEN_DEGENERATE_BAD: return -1.0;
    default: return 1.0;
    }
}
