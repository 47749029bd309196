/* ray_tet.c — the conforming split of each hexahedron into six tetrahedra around its main
 * diagonal, the tables that walk a ray from tet to tet, and the exact 2-D orientation predicate
 * (with symbolic perturbation) that makes the walk watertight. Reference-oracle geometry; the
 * paper (§2.4) splits cells only for its own projections. Omits trilinear (curved-face) cells. */
#include "ray_internal.h"
#include <math.h>

/* K1: the Kuhn (Freudenthal) split: for each permutation (a, b, c) of the axis bits (1, 2, 4)
 * the tet {0, a, a|b, 7}. Every cell face {c : c & B == 0} (or == B) is cut by the diagonal
 * through its lowest and highest corner, and that diagonal maps onto the neighbour's diagonal
 * under c -> c ^ B, so neighbouring cells share their face triangles: the tessellation of a
 * structured grid is conforming (tested in test_raycast.c). */
const uint8_t cvr__kuhn_tets[6][4] = {
    {0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7},
};

static int contains3(int t, const int c[3])
{
    int n = 0;
    for (int i = 0; i < 3; i++)
        for (int s = 0; s < 4; s++)
            if (cvr__kuhn_tets[t][s] == c[i]) n++;
    return n == 3;
}

static int missing_slot(int t, const int c[3])
{
    for (int s = 0; s < 4; s++) {
        int v = cvr__kuhn_tets[t][s], in = 0;
        for (int i = 0; i < 3; i++) in |= v == c[i];
        if (!in) return s;
    }
    return -1;
}

/* K2: the face of tet t opposite slot f has corners S. If all of S have bit B clear (set) the
 * face lies on cell face 2a (2a+1), B = 1 << a, and continues in the neighbour's tet holding
 * {c ^ B : c in S}; otherwise it is shared with the one other tet of the cell holding S. */
void cvr__tet_tables_init(cvr__tet_tables *tb)
{
    for (int t = 0; t < 6; t++) {
        for (int c = 0; c < 8; c++) tb->slot[t][c] = -1;
        for (int s = 0; s < 4; s++) tb->slot[t][cvr__kuhn_tets[t][s]] = (int8_t)s;
    }
    for (int t = 0; t < 6; t++) {
        for (int f = 0; f < 4; f++) {
            int c[3], n = 0;
            for (int s = 0; s < 4; s++)
                if (s != f) c[n++] = cvr__kuhn_tets[t][s];
            cvr__tet_adj a = {-1, -1, -1};
            for (int ax = 0; ax < 3; ax++) {
                int B = 1 << ax, all0 = 1, all1 = 1;
                for (int i = 0; i < 3; i++) {
                    if (c[i] & B) all0 = 0;
                    else all1 = 0;
                }
                if (all0 || all1) {
                    int m[3] = {c[0] ^ B, c[1] ^ B, c[2] ^ B};
                    a.cell_face = (int8_t)(2 * ax + (all1 ? 1 : 0));
                    for (int u = 0; u < 6; u++)
                        if (contains3(u, m)) {
                            a.tet = (int8_t)u;
                            a.face = (int8_t)missing_slot(u, m);
                        }
                }
            }
            if (a.cell_face < 0)
                for (int u = 0; u < 6; u++)
                    if (u != t && contains3(u, c)) {
                        a.tet = (int8_t)u;
                        a.face = (int8_t)missing_slot(u, c);
                    }
            tb->adj[t][f] = a;
        }
    }
}

/* Exact arithmetic (Shewchuk 1997): products split without FMA (valid with -ffp-contract=off
 * for |values| < 2^996 and products above the underflow threshold). */
static void two_prod(double a, double b, double *hi, double *lo)
{
    const double split = 134217729.0; /* 2^27 + 1 */
    double p = a * b;
    double ca = split * a, ah = ca - (ca - a), al = a - ah;
    double cb = split * b, bh = cb - (cb - b), bl = b - bh;
    *hi = p;
    *lo = ((ah * bh - p) + ah * bl + al * bh) + al * bl;
}

static void two_sum(double a, double b, double *x, double *y)
{
    double s = a + b, bv = s - a, av = s - bv;
    *x = s;
    *y = (a - av) + (b - bv);
}

static void two_diff(double a, double b, double *x, double *y)
{
    double s = a - b, bv = a - s, av = s + bv;
    *x = s;
    *y = (a - av) + (bv - b);
}

/* P2-P3 (the filter P1 is cvr__orient2 in ray_internal.h, which calls this only when the filter
 * cannot decide): the exact sign of (lh + ll) - (rh + rl) from a 4-term expansion; an exact zero
 * is broken by moving the ray point from (0,0) to (eps, eps^2):
 *     det' = det + eps (ay - by) + eps^2 (bx - ax), so the sign is that of ay - by, else of
 *     bx - ax; 0 remains only for a == b (a zero-length projected edge, never crossed).
 * The predicate depends on (a, b) alone and is exactly antisymmetric, so every tet sharing an
 * edge classifies it alike: one consistent perturbed ray, no gaps, no double hits. */
int cvr__orient2_exact(double ax, double ay, double bx, double by)
{
    double lh, ll, rh, rl;
    two_prod(ax, by, &lh, &ll);
    two_prod(ay, bx, &rh, &rl);
    /* Two_Two_Diff: (lh + ll) - (rh + rl) = x3 + x2 + x1 + x0, nonoverlapping, x3 largest. */
    double i0, j0, j1, x0, x1, x2, x3, k0;
    two_diff(ll, rl, &i0, &x0);
    two_sum(lh, i0, &j1, &j0);
    two_diff(j0, rh, &k0, &x1);
    two_sum(j1, k0, &x3, &x2);
    double e[4] = {x3, x2, x1, x0};
    for (int i = 0; i < 4; i++)
        if (e[i] != 0.0) return e[i] > 0.0 ? 1 : -1;
    if (ay != by) return ay > by ? 1 : -1;
    if (ax != bx) return bx > ax ? 1 : -1;
    return 0;
}
