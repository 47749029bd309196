/* silhouette.c — per-cell projection geometry shared by the projection methods that need a
 * cell's silhouette (faces with depth, paper section 2.2; silhouette splatting, section 2.3):
 * coalescing of projected corners, the convex hull of the projected corners, the depth
 * separation of coalesced corners, and the ray–triangle test behind thickness. Rules F1-F6 are
 * the faces-depth rules (method_faces_depth.c), unchanged. Omits anything per pixel. */
#include "method_internal.h"
#include <stdlib.h>
#include <math.h>

double cvr__dist3(const double *a, const double *b)
{
    double d[3];
    cvr__sub3(a, b, d);
    return sqrt(cvr__dot3(d, d));
}

/* (b - o) x (c - o) in the window plane. */
static double cross2(const double *o, const double *b, const double *c)
{
    return (b[0] - o[0]) * (c[1] - o[1]) - (b[1] - o[1]) * (c[0] - o[0]);
}

/* F3: convex hull of the n (<= 8) window points w[idx[..]] by Andrew's monotone chain: points
 * sorted by (x, y, corner number); a middle point is dropped when it lies to the right of, or
 * within CVR__TOL_PX of, the line from the previous hull point to the next. The hull comes out
 * counter-clockwise in the window (y up), starting at the smallest (x, y, corner)
 * (hull has room for the monotone chain's 2n+1); fewer than 3 points are returned all, sorted. */
int cvr__hull2(const double *const w[8], const int *idx, int n, int hull[17])
{
    int s[8];
    for (int i = 0; i < n; i++) s[i] = idx[i];
    for (int i = 1; i < n; i++) { /* insertion sort: deterministic, n <= 8 */
        int v = s[i], j = i - 1;
        while (j >= 0) {
            const double *a = w[s[j]], *b = w[v];
            int gt = a[0] > b[0] || (a[0] == b[0] && (a[1] > b[1] || (a[1] == b[1] && s[j] > v)));
            if (!gt) break;
            s[j + 1] = s[j];
            j--;
        }
        s[j + 1] = v;
    }
    if (n < 3) {
        for (int i = 0; i < n; i++) hull[i] = s[i];
        return n;
    }
    int h[17], k = 0;
    for (int pass = 0; pass < 2; pass++) {
        int start = k;
        for (int ii = 0; ii < n; ii++) {
            int i = pass == 0 ? ii : n - 1 - ii;
            while (k >= start + 2) {
                const double *o = w[h[k - 2]], *a = w[h[k - 1]], *b = w[s[i]];
                double ex = b[0] - o[0], ey = b[1] - o[1];
                double len = sqrt(ex * ex + ey * ey);
                /* left turn by more than the tolerance keeps a */
                if (cross2(o, a, b) > CVR__TOL_PX * len) break;
                k--;
            }
            h[k++] = s[i];
        }
        k--; /* last point of each chain is the first of the other */
    }
    for (int i = 0; i < k; i++) hull[i] = h[i];
    return k;
}

/* Ray o + t·d against triangle (A, B, C), Möller–Trumbore. Returns 1 with t and the
 * barycentrics (u on B, v on C) when it hits within CVR__BARY_EPS. */
int cvr__ray_tri(const double o[3], const double d[3], const double *A, const double *B, const double *C,
                 double *t, double *u, double *v)
{
    double e1[3], e2[3], pv[3], tv[3], qv[3];
    cvr__sub3(B, A, e1);
    cvr__sub3(C, A, e2);
    cvr__cross3(d, e2, pv);
    double det = cvr__dot3(e1, pv);
    /* F4: a triangle is parallel to the ray when |det| <= 1e-12 · |e1| |e2| (d is a unit vector). */
    if (!(fabs(det) > 1e-12 * sqrt(cvr__dot3(e1, e1) * cvr__dot3(e2, e2)))) return 0;
    cvr__sub3(o, A, tv);
    double uu = cvr__dot3(tv, pv) / det;
    if (uu < -CVR__BARY_EPS || uu > 1.0 + CVR__BARY_EPS) return 0;
    cvr__cross3(tv, e1, qv);
    double vv = cvr__dot3(d, qv) / det;
    if (vv < -CVR__BARY_EPS || uu + vv > 1.0 + CVR__BARY_EPS) return 0;
    *t = cvr__dot3(e2, qv) / det;
    *u = uu;
    *v = vv;
    return 1;
}

void cvr__corner_clusters(const double *const W[8], int rep[8], int size[8])
{
    /* F5: clusters — corner n joins the cluster of the first earlier corner within CVR__TOL_PX. */
    for (int n = 0; n < 8; n++) size[n] = 0;
    for (int n = 0; n < 8; n++) {
        rep[n] = n;
        for (int q = 0; q < n; q++)
            if (fabs(W[q][0] - W[n][0]) <= CVR__TOL_PX && fabs(W[q][1] - W[n][1]) <= CVR__TOL_PX) {
                rep[n] = rep[q];
                break;
            }
        size[rep[n]]++;
    }
}

void cvr__cluster_depth(const double *const P[8], const double S[8], const int rep[8], int r, double *thickness,
                        double *value, int pair[2])
{
    /* F6: a coalesced cluster: thickness = the largest 3D distance between two members (the
     * depth separation along the shared ray), value = the average of that pair's scalars (the
     * lower-numbered pair on ties); every member gets the same. */
    double best = -1.0;
    int ba = r, bb = r;
    for (int i = 0; i < 8; i++) {
        if (rep[i] != r) continue;
        for (int j = i + 1; j < 8; j++) {
            if (rep[j] != r) continue;
            double d = cvr__dist3(P[i], P[j]);
            if (d > best) { best = d; ba = i; bb = j; }
        }
    }
    *thickness = best;
    *value = 0.5 * (S[ba] + S[bb]);
    if (pair) pair[0] = ba, pair[1] = bb;
}
