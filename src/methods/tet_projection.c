/* tet_projection.c — Shirley & Tuchman 1990 projected tetrahedra (classify the projection,
 * find the thick vertex, 3 or 4 triangles) and the alternating five-tetrahedra split of a
 * hexahedron: the comparison method of paper section 2.4/4 (Williams, VTK's PT mapper).
 * Omits: the visibility sort of tetrahedra and drawing (the tetra method wires these in). */
#include "cvr/tet_projection.h"
#include "core/ctx_internal.h"

#include <math.h>

/* T2: corner tetrahedra cut off the 4 corners of one parity, then the central one. Face
 * diagonals used: parity 0 -> 0-3, 0-5, 0-6, 3-5, 3-6, 5-6; parity 1 -> 1-2, 1-4, 2-4, 1-7,
 * 2-7, 4-7. A face's diagonal in one cell maps onto the neighbour's (opposite parity) one. */
static const int tets5[2][5][4] = {
    {{1, 3, 0, 5}, {2, 0, 3, 6}, {4, 5, 0, 6}, {7, 3, 5, 6}, {0, 5, 3, 6}},
    {{0, 1, 2, 4}, {3, 2, 1, 7}, {5, 1, 4, 7}, {6, 4, 2, 7}, {1, 2, 4, 7}},
};

void cvr_hex_to_5tets(int parity, int tets[5][4])
{
    int q = parity & 1;
    for (int t = 0; t < 5; t++)
        for (int i = 0; i < 4; i++) tets[t][i] = tets5[q][t][i];
}

static double dmin(double a, double b) { return a < b ? a : b; }
static double dmax(double a, double b) { return a > b ? a : b; }

static double orient(const double *a, const double *b, const double *c)
{
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

static void set_thick(cvr_proj_vertex *v, double x, double y, double z1, double s1, double z2, double s2)
{
    v->x = x;
    v->y = y;
    if (z1 >= z2) {
        v->z_front = z1; v->s_front = s1; v->z_back = z2; v->s_back = s2;
    } else {
        v->z_front = z2; v->s_front = s2; v->z_back = z1; v->s_back = s1;
    }
}

cvr_status cvr_tet_project(const double *xyz, const double *s, cvr_tet_proj *out, cvr_ctx *ctx)
{
    const double (*p)[3] = (const double (*)[3])xyz;
    if (!p || !s || !out) return cvr__error(ctx, CVR_ERR_ARG, "tet projection: NULL argument");
    for (int n = 0; n < 4; n++)
        if (!isfinite(p[n][0]) || !isfinite(p[n][1]) || !isfinite(p[n][2]) || !isfinite(s[n]))
            return cvr__error(ctx, CVR_ERR_NONFINITE, "tet projection: non-finite corner %d", n);
    double xl = p[0][0], xh = xl, yl = p[0][1], yh = yl;
    for (int n = 0; n < 4; n++) {
        cvr_proj_vertex *v = &out->vert[n];
        v->x = p[n][0];
        v->y = p[n][1];
        v->z_front = v->z_back = p[n][2];
        v->s_front = v->s_back = s[n];
        xl = dmin(xl, p[n][0]); xh = dmax(xh, p[n][0]);
        yl = dmin(yl, p[n][1]); yh = dmax(yh, p[n][1]);
    }
    double L = dmax(xh - xl, yh - yl);
    /* T1: triangles with twice-area <= 2^-44 L^2 are treated as degenerate (never divided by). */
    double atol = L * L * 0x1p-44;
    out->cls = 0;
    out->n_tris = 0;
    out->thick_of = -1;
    out->vert[4] = out->vert[0];
    if (!(L > 0.0)) return CVR_OK;

    /* Class 1 test: barycentric coordinates of each vertex in the triangle of the others; the
     * vertex with the largest minimum coordinate is inside when that minimum is >= 0. */
    static const int others[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
    int best = -1;
    double bmin = -INFINITY, bl[3] = {0, 0, 0};
    for (int i = 0; i < 4; i++) {
        const double *a = p[others[i][0]], *b = p[others[i][1]], *c = p[others[i][2]];
        double det = orient(a, b, c);
        if (fabs(det) <= atol) continue;
        double lb = orient(a, p[i], c) / det, lc = orient(a, b, p[i]) / det, la = 1.0 - lb - lc;
        double m = dmin(la, dmin(lb, lc));
        if (m > bmin) {
            bmin = m;
            best = i;
            bl[0] = la; bl[1] = lb; bl[2] = lc;
        }
    }
    /* Class 2 test: opposite edges a-b, c-d whose projections cross properly. */
    static const int pairs[3][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2}};
    int cross = -1;
    double d1 = 0, d2 = 0, d3 = 0, d4 = 0;
    if (!(best >= 0 && bmin >= 0.0)) {
        for (int k = 0; k < 3 && cross < 0; k++) {
            const double *a = p[pairs[k][0]], *b = p[pairs[k][1]], *c = p[pairs[k][2]], *d = p[pairs[k][3]];
            d1 = orient(a, b, c); d2 = orient(a, b, d);
            d3 = orient(c, d, a); d4 = orient(c, d, b);
            if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) cross = k;
        }
    }
    if (cross >= 0) {
        int a = pairs[cross][0], b = pairs[cross][1], c = pairs[cross][2], d = pairs[cross][3];
        double t = d3 / (d3 - d4), u = d1 / (d1 - d2);
        double x = p[a][0] + t * (p[b][0] - p[a][0]), y = p[a][1] + t * (p[b][1] - p[a][1]);
        set_thick(&out->vert[4], x, y, p[a][2] + t * (p[b][2] - p[a][2]), s[a] + t * (s[b] - s[a]),
                  p[c][2] + u * (p[d][2] - p[c][2]), s[c] + u * (s[d] - s[c]));
        /* hull cycle alternates the two crossing edges' ends; d1 > 0: c is left of a->b */
        int h[4] = {a, d, b, c};
        if (d1 < 0) { h[1] = c; h[3] = d; }
        for (int i = 0; i < 4; i++) {
            out->tri[i][0] = 4;
            out->tri[i][1] = h[i];
            out->tri[i][2] = h[(i + 1) & 3];
        }
        out->cls = 2;
        out->n_tris = 4;
        return CVR_OK;
    }
    if (best < 0) return CVR_OK; /* class 0: every triangle degenerate, no crossing */
    /* Class 1 (also the numerical fallback when no crossing was found: clamped coordinates). */
    int a = others[best][0], b = others[best][1], c = others[best][2];
    double la = dmax(bl[0], 0.0), lb = dmax(bl[1], 0.0), lc = dmax(bl[2], 0.0), sum = la + lb + lc;
    la /= sum; lb /= sum; lc /= sum;
    set_thick(&out->vert[4], p[best][0], p[best][1], p[best][2], s[best],
              la * p[a][2] + lb * p[b][2] + lc * p[c][2], la * s[a] + lb * s[b] + lc * s[c]);
    if (orient(p[a], p[b], p[c]) < 0.0) { int t = b; b = c; c = t; }
    int h[3] = {a, b, c};
    for (int i = 0; i < 3; i++) {
        out->tri[i][0] = 4;
        out->tri[i][1] = h[i];
        out->tri[i][2] = h[(i + 1) % 3];
    }
    out->cls = 1;
    out->n_tris = 3;
    out->thick_of = best;
    return CVR_OK;
}
