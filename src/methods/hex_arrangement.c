/* hex_arrangement.c — the projection of one hexahedron as an arrangement of convex polygons by
 * the sweep line of paper section 2.4 (event queue of vertices by y, x-ordered active edges,
 * intersection vertices, current-boundary update splicing out counterclockwise polygons, Fig. 2).
 * Rules A1-A3, D1-D6 and R1 are stated in include/cvr/arrangement.h and numbered at their code.
 * Omits: drawing (the incoherent-projection method wires this in), perspective (inputs are in
 * screen space already), non-convex cells (reported as CVR_ERR_DEGENERATE). */
#include "cvr/arrangement.h"
#include "core/ctx_internal.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

/* Small steps of the sweep, called a few times per event: inlined (issue 32: the calls cost
 * about as much as their bodies). Inlining changes no arithmetic (no contraction, no excess
 * precision: the same IEEE operations in the same order). */
#if defined(__GNUC__) || defined(__clang__)
#define ARR_INLINE __attribute__((always_inline)) inline
#else
#define ARR_INLINE inline
#endif

/* A1: outward triangles of the six faces, each split along its lowest–highest corner diagonal. */
const unsigned char cvr_hex_triangles[12][3] = {
    {0, 6, 2}, {0, 4, 6},   /* -i, diagonal 0-6 */
    {1, 3, 7}, {1, 7, 5},   /* +i, diagonal 1-7 */
    {0, 1, 5}, {0, 5, 4},   /* -j, diagonal 0-5 */
    {2, 7, 3}, {2, 6, 7},   /* +j, diagonal 2-7 */
    {0, 3, 1}, {0, 2, 3},   /* -k, diagonal 0-3 */
    {4, 5, 7}, {4, 7, 6},   /* +k, diagonal 4-7 */
};

static const unsigned char hex_edges[12][2] = {
    {0, 1}, {2, 3}, {4, 5}, {6, 7}, /* along i */
    {0, 2}, {1, 3}, {4, 6}, {5, 7}, /* along j */
    {0, 4}, {1, 5}, {2, 6}, {3, 7}, /* along k */
};
/* Faces {a<b<c<d}: the boundary cycle is a, b, d, c; the A1 diagonal is a-d. */
static const unsigned char hex_faces[6][4] = {
    {0, 2, 4, 6}, {1, 3, 5, 7}, {0, 1, 4, 5}, {2, 3, 6, 7}, {0, 1, 2, 3}, {4, 5, 6, 7},
};
static const char *const face_names[6] = {"-i", "+i", "-j", "+j", "-k", "+k"};

/* Plain min/max (inputs are finite; libm's fmin/fmax are calls). */
static double dmin(double a, double b) { return a < b ? a : b; }
static double dmax(double a, double b) { return a > b ? a : b; }

/* Per-call state of the sweep (on the stack; the big arrays live in out->work). */
typedef struct sweep {
    const double (*p)[3];
    const double *s;
    cvr_hex_arrangement *A;
    cvr__arr_work *W;
    double tol, ztol, area_tol;
    int nv, ne, npend, nnode, nact, npoly, nidx, nhl, nhr;
    int nclu, next_ev;
    int nout[8];                 /* original edges leaving each corner vertex */
    double curx, cury;           /* the last event processed */
    int repairs;                 /* D1 order repairs so far */
    int dips;                    /* D6 outer-face slivers met */
    double sliver_tol;
    const char *why;             /* reason of a numerical failure */
    /* build zeroes the fields above; the arrays below are written before they are read */
    unsigned char mask[8];       /* corners of each coalesced corner vertex */
    unsigned char ncorn[8], corn[8][8]; /* the same corners as a list, ascending */
    int order[8];                /* corner vertices in (y, x) order: the vertex event queue */
    int out[8][8];               /* original edges leaving each corner vertex */
} sweep;

static int fail(sweep *S, const char *why)
{
    S->why = why;
    return -1;
}

/* D1: the event order, (y, x) lexicographic = an infinitesimally rotated screen. */
static int lex_less(double ax, double ay, double bx, double by)
{
    return ay < by || (ay == by && ax < bx);
}

/* Twice the signed area of (a, b, c): > 0 when c is left of a->b. */
static double orient(double ax, double ay, double bx, double by, double cx, double cy)
{
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
}

/* Depth accumulator for one vertex: the extreme z of the surface points known on its ray. */
typedef struct depth_acc {
    double zf, zb, sf, sb;
} depth_acc;

static void acc_init(depth_acc *d)
{
    d->zf = -INFINITY;
    d->zb = INFINITY;
    d->sf = d->sb = 0.0;
}

static void acc_add(depth_acc *d, double z, double s)
{
    if (z > d->zf) { d->zf = z; d->sf = s; }
    if (z < d->zb) { d->zb = z; d->sb = s; }
}

/* The surface point of 3-D segment a-b over screen point (x, y) (nearest parameter, clamped). */
static void acc_segment(const sweep *S, depth_acc *d, int a, int b, double x, double y)
{
    const double *pa = S->p[a], *pb = S->p[b];
    double dx = pb[0] - pa[0], dy = pb[1] - pa[1];
    double d2 = dx * dx + dy * dy;
    double t = 0.0;
    if (d2 > 0.0) {
        t = ((x - pa[0]) * dx + (y - pa[1]) * dy) / d2;
        t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
    }
    acc_add(d, pa[2] + t * (pb[2] - pa[2]), S->s[a] + t * (S->s[b] - S->s[a]));
}

static ARR_INLINE void acc_edge(const sweep *S, depth_acc *d, int e, double x, double y)
{
    const cvr__arr_edge *E = &S->W->edge[e];
    for (int i = 0; i < E->nsrc; i++) acc_segment(S, d, E->src[i][0], E->src[i][1], x, y);
}

/* Opposite surface of an interior corner vertex known on one surface only: among the A1
 * triangles not touching the vertex's corners, those over the point (all barycentric
 * coordinates >= 0; failing any, the one nearest to containing it within -1e-9, clamped) give
 * candidate depths; the one farthest from the known depth is the other surface. */
/* The corners of each A1 triangle as a bit set (1 << a | 1 << b | 1 << c of cvr_hex_triangles). */
static const unsigned char tri_mask[12] = {0x45, 0x51, 0x8a, 0xa2, 0x23, 0x31, 0x8c, 0xc4, 0x0b, 0x0d, 0xb0, 0xd0};

static void acc_opposite(const sweep *S, depth_acc *d, unsigned mask, double x, double y)
{
    const double (*p)[3] = S->p;
    double z0 = d->zf, best = -1.0, bz = 0.0, bs = 0.0, near_m = -1e-9, nz = 0.0, ns = 0.0;
    int have_near = 0;
    for (int t = 0; t < 12; t++) {
        int a = cvr_hex_triangles[t][0], b = cvr_hex_triangles[t][1], c = cvr_hex_triangles[t][2];
        /* (a triangle touching v is on v's own surface; the other triangle of v's face is not
         * skipped: a bent face can fold over its diagonal onto the opposite surface) */
        if (mask & tri_mask[t]) continue;
        /* quick reject: (x, y) outside the triangle's box by more than the triangle's size */
        double bx0 = dmin(p[a][0], dmin(p[b][0], p[c][0])), bx1 = dmax(p[a][0], dmax(p[b][0], p[c][0]));
        double by0 = dmin(p[a][1], dmin(p[b][1], p[c][1])), by1 = dmax(p[a][1], dmax(p[b][1], p[c][1]));
        double slack = 1e-9 * ((bx1 - bx0) + (by1 - by0));
        if (x < bx0 - slack || x > bx1 + slack || y < by0 - slack || y > by1 + slack) continue;
        double det = orient(p[a][0], p[a][1], p[b][0], p[b][1], p[c][0], p[c][1]);
        if (fabs(det) <= S->area_tol) continue; /* edge-on triangle */
        double lb = orient(p[a][0], p[a][1], x, y, p[c][0], p[c][1]) / det;
        double lc = orient(p[a][0], p[a][1], p[b][0], p[b][1], x, y) / det;
        double la = 1.0 - lb - lc;
        double m = dmin(la, dmin(lb, lc));
        if (m < 0.0) {
            if (m >= near_m) { /* D2: within rounding of the triangle */
                la = dmax(la, 0.0); lb = dmax(lb, 0.0); lc = dmax(lc, 0.0);
                double sum = la + lb + lc;
                near_m = m;
                have_near = 1;
                nz = (la * p[a][2] + lb * p[b][2] + lc * p[c][2]) / sum;
                ns = (la * S->s[a] + lb * S->s[b] + lc * S->s[c]) / sum;
            }
            continue;
        }
        double z = la * p[a][2] + lb * p[b][2] + lc * p[c][2];
        if (fabs(z - z0) > best) {
            best = fabs(z - z0);
            bz = z;
            bs = la * S->s[a] + lb * S->s[b] + lc * S->s[c];
        }
    }
    if (best >= 0.0) acc_add(d, bz, bs);
    else if (have_near) acc_add(d, nz, ns);
}

static void set_depth(sweep *S, int v, const depth_acc *d)
{
    cvr_proj_vertex *V = &S->A->vert[v];
    V->z_front = d->zf;
    V->z_back = d->zb;
    V->s_front = d->sf;
    V->s_back = d->sb;
}

static ARR_INLINE int new_edge(sweep *S, int lo, int hi)
{
    if (S->ne >= CVR_ARR_MAX_EDGES) return fail(S, "edge capacity exceeded");
    int e = S->ne++;
    cvr__arr_edge *E = &S->W->edge[e];
    E->lo = lo;
    E->hi = hi;
    E->nsrc = 0;
    S->W->xright[e] = -1;
    return e;
}

static void edge_add_src(cvr__arr_edge *E, int a, int b)
{
    if (E->nsrc < 4) { /* more than 4 coincident 3-D segments add nothing new */
        E->src[E->nsrc][0] = (unsigned char)a;
        E->src[E->nsrc][1] = (unsigned char)b;
        E->nsrc++;
    }
}

static void edge_copy_src(cvr__arr_edge *dst, const cvr__arr_edge *src)
{
    for (int i = 0; i < src->nsrc; i++) edge_add_src(dst, src->src[i][0], src->src[i][1]);
}

/* The crossing point of lines a-b and c-d, given d1 = orient(a,b,c), d2 = orient(a,b,d),
 * d3 = orient(c,d,a), d4 = orient(c,d,b). R1: each coordinate is interpolated along the edge
 * with the smaller extent in it, from that edge's nearer end (a nearly horizontal edge gives
 * y to within its own tiny rise, so the event order of the crossing is right). */
static ARR_INLINE void cross_point(double ax, double ay, double bx, double by, double cx, double cy, double dx,
                                   double dy, double d1, double d2, double d3, double d4, double *px, double *py)
{
    double t = d3 / (d3 - d4), t1 = d4 / (d4 - d3); /* on a-b from a, and from b */
    double u = d1 / (d1 - d2), u1 = d2 / (d2 - d1); /* on c-d from c, and from d */
    double xab = t <= 0.5 ? ax + t * (bx - ax) : bx + t1 * (ax - bx);
    double yab = t <= 0.5 ? ay + t * (by - ay) : by + t1 * (ay - by);
    double xcd = u <= 0.5 ? cx + u * (dx - cx) : dx + u1 * (cx - dx);
    double ycd = u <= 0.5 ? cy + u * (dy - cy) : dy + u1 * (cy - dy);
    *px = fabs(bx - ax) <= fabs(dx - cx) ? xab : xcd;
    *py = fabs(by - ay) <= fabs(dy - cy) ? yab : ycd;
}

/* Crossing of adjacent active edges e1 (left) and e2 (right), cached by the pair. */
static void compute_cross(sweep *S, int e1, int e2)
{
    cvr__arr_work *W = S->W;
    const cvr_proj_vertex *V = S->A->vert;
    W->xright[e1] = e2;
    W->xx[e1] = NAN;
    const cvr__arr_edge *E1 = &W->edge[e1], *E2 = &W->edge[e2];
    if (E1->lo == E2->lo || E1->hi == E2->hi || E1->lo == E2->hi || E1->hi == E2->lo) return;
    double ax = V[E1->lo].x, ay = V[E1->lo].y, bx = V[E1->hi].x, by = V[E1->hi].y;
    double cx = V[E2->lo].x, cy = V[E2->lo].y, dx = V[E2->hi].x, dy = V[E2->hi].y;
    double d1 = orient(ax, ay, bx, by, cx, cy), d2 = orient(ax, ay, bx, by, dx, dy);
    if (!((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))) return;
    double d3 = orient(cx, cy, dx, dy, ax, ay), d4 = orient(cx, cy, dx, dy, bx, by);
    if (!((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))) return;
    double x, y;
    cross_point(ax, ay, bx, by, cx, cy, dx, dy, d1, d2, d3, d4, &x, &y);
    /* D2: a crossing at an unprocessed corner vertex is that vertex (it splits both edges). */
    for (int i = S->next_ev; i < S->nclu; i++) {
        const cvr_proj_vertex *c = &V[S->order[i]];
        if (fabs(c->x - x) <= S->tol && fabs(c->y - y) <= S->tol) return;
    }
    W->xx[e1] = x;
    W->xy[e1] = y;
}

static ARR_INLINE int new_pend(sweep *S, int bottom)
{
    if (S->npend >= CVR_ARR_MAX_POLYS + 2) return fail(S, "polygon capacity exceeded");
    int q = S->npend++;
    S->W->pend_bottom[q] = bottom;
    S->W->pend_r[q] = S->W->pend_rt[q] = S->W->pend_l[q] = -1;
    return q;
}

static ARR_INLINE int new_node(sweep *S, int v, int next)
{
    if (S->nnode >= CVR_ARR_MAX_IDX) return fail(S, "chain capacity exceeded");
    int n = S->nnode++;
    S->W->node_v[n] = v;
    S->W->node_next[n] = next;
    return n;
}

/* Current boundary: v joins the right chain (ascending) of the pending polygon q. */
static ARR_INLINE int right_append(sweep *S, int q, int v)
{
    cvr__arr_work *W = S->W;
    int n = new_node(S, v, -1);
    if (n < 0) return -1;
    if (W->pend_rt[q] < 0) W->pend_r[q] = n;
    else W->node_next[W->pend_rt[q]] = n;
    W->pend_rt[q] = n;
    return 0;
}

/* ... or its left chain (kept newest first, i.e. descending: the counterclockwise order). */
static ARR_INLINE int left_append(sweep *S, int q, int v)
{
    int n = new_node(S, v, S->W->pend_l[q]);
    if (n < 0) return -1;
    S->W->pend_l[q] = n;
    return 0;
}

/* The pending polygon q closed at its top vertex, counterclockwise: bottom, right chain up,
 * top, left chain down. Returns the vertex count. */
static ARR_INLINE int collect(const sweep *S, int q, int top, int *buf)
{
    const cvr__arr_work *W = S->W;
    int n = 0;
    buf[n++] = W->pend_bottom[q];
    for (int k = W->pend_r[q]; k >= 0; k = W->node_next[k]) buf[n++] = W->node_v[k];
    buf[n++] = top;
    for (int k = W->pend_l[q]; k >= 0; k = W->node_next[k]) buf[n++] = W->node_v[k];
    return n;
}

static ARR_INLINE double area2(const sweep *S, const int *buf, int n)
{
    const cvr_proj_vertex *V = S->A->vert;
    double a2 = 0.0, x0 = V[buf[0]].x, y0 = V[buf[0]].y;
    for (int i = 1; i + 1 < n; i++)
        a2 += (V[buf[i]].x - x0) * (V[buf[i + 1]].y - y0) - (V[buf[i]].y - y0) * (V[buf[i + 1]].x - x0);
    return a2;
}

/* Splice the counterclockwise polygon q, closed at its top vertex, out of the boundary. */
static ARR_INLINE int emit(sweep *S, int q, int top)
{
    cvr_hex_arrangement *A = S->A;
    int buf[CVR_ARR_MAX_IDX];
    if (q < 0) return 0; /* a sliver of the outer face (D6) */
    /* collected in place when the polygon surely fits (its chains hold at most nnode vertices;
     * a dropped polygon leaves only unused entries behind), else in buf */
    int *dst = S->nidx + S->nnode + 2 <= CVR_ARR_MAX_IDX ? &A->poly_idx[S->nidx] : buf;
    int n = collect(S, q, top, dst);
    if (n < 3) return 0; /* D4: a two-gon between coincident edges */
    double a2 = area2(S, dst, n);
    if (a2 <= S->area_tol) {
        if (a2 < -S->area_tol) return fail(S, "a polygon came out clockwise");
        return 0; /* D4: zero-area polygon dropped */
    }
    if (S->npoly >= CVR_ARR_MAX_POLYS || S->nidx + n > CVR_ARR_MAX_IDX)
        return fail(S, "polygon capacity exceeded");
    A->poly_start[S->npoly] = S->nidx;
    if (dst == buf) memcpy(&A->poly_idx[S->nidx], buf, (size_t)n * sizeof buf[0]);
    S->nidx += n;
    S->npoly++;
    A->poly_start[S->npoly] = S->nidx;
    return 0;
}

/* D6: a pending polygon that turns out to be part of the outer face (the boundary dips by a
 * coalescing tolerance) is abandoned if it is a sliver (twice-area <= 2^-32 L^2); a larger
 * one means the cell is not convex. */
static int abandon(sweep *S, int q, int top)
{
    int buf[CVR_ARR_MAX_IDX];
    int n = collect(S, q, top, buf);
    if (n >= 3 && fabs(area2(S, buf, n)) > S->sliver_tol)
        return fail(S, "a vertex with no edge upward inside the projection (cell not convex)");
    return 0;
}

/* Moves n ints from s to d (overlap allowed): the active edges and gaps shift by a handful of
 * entries per event, where a library call costs more than the loop. */
static ARR_INLINE void imove(int *d, const int *s, int n)
{
    if (d < s) {
        for (int i = 0; i < n; i++) d[i] = s[i];
    } else if (d > s) {
        for (int i = n - 1; i >= 0; i--) d[i] = s[i];
    }
}

/* The event at vertex v: active edges a..b end there (b = a-1: none; a is then the insertion
 * place), outs[0..nout) begin there, left to right. Updates the current boundary (Fig. 2):
 * each gap between two consecutive ending edges closes a polygon; v joins the chains of the
 * gaps on either side; new gaps open between consecutive beginning edges. Gaps of the outer
 * face are -1 (normally only the two ends; D6 slivers elsewhere). */
static ARR_INLINE int splice(sweep *S, int v, int a, int b, const int *outs, int nout)
{
    cvr__arr_work *W = S->W;
    int nin = b - a + 1;
    if (nin == 0 && W->gap[a] >= 0)
        return fail(S, "a vertex with no edge from below inside the projection (cell not convex)");
    for (int g = a + 1; g <= b; g++)
        if (emit(S, W->gap[g], v) < 0) return -1;
    if (nin > 0) {
        if (W->gap[a] >= 0) {
            if (right_append(S, W->gap[a], v) < 0) return -1;
        } else if (a == 0) {
            W->hull_l[S->nhl++] = v;
        }
        if (W->gap[b + 1] >= 0) {
            if (left_append(S, W->gap[b + 1], v) < 0) return -1;
        } else if (b + 1 == S->nact) {
            W->hull_r[S->nhr++] = v;
        }
    } else if (S->nact > 0) {
        S->dips++; /* D6: a second bottom vertex on the outer face */
    }
    int tail = S->nact - (b + 1);
    if (nout == 0) {
        int gl = W->gap[a], gr = W->gap[b + 1], merged = -1;
        if (gl >= 0 && gr >= 0) return fail(S, "two polygons merge at a vertex (cell not convex)");
        if (gl >= 0 && abandon(S, gl, v) < 0) return -1;
        if (gr >= 0 && abandon(S, gr, v) < 0) return -1;
        if (gl >= 0 || gr >= 0 || (a > 0 && b + 1 < S->nact)) S->dips++;
        /* active: [0, a) (b, nact); gaps: [0, a) merged (b+1, nact] */
        imove(&W->active[a], &W->active[b + 1], tail);
        imove(&W->gap[a + 1], &W->gap[b + 2], tail);
        W->gap[a] = merged;
        S->nact -= nin;
        return 0;
    }
    int nact2 = S->nact - nin + nout;
    if (nact2 > CVR_ARR_MAX_ACTIVE) return fail(S, "active-edge capacity exceeded");
    /* active: [0, a) outs (b, nact); gaps: [0, a] new(nout-1) [b+1, nact] */
    imove(&W->active[a + nout], &W->active[b + 1], tail);
    for (int j = 0; j < nout; j++) W->active[a + j] = outs[j];
    imove(&W->gap[a + nout], &W->gap[b + 1], tail + 1);
    for (int j = 1; j < nout; j++) {
        int q = new_pend(S, v);
        if (q < 0) return -1;
        W->gap[a + j] = q;
    }
    S->nact = nact2;
    return 0;
}

static int new_vertex(sweep *S, double x, double y)
{
    if (S->nv >= CVR_ARR_MAX_VERTS) return fail(S, "vertex capacity exceeded");
    int v = S->nv++;
    S->A->vert[v].x = x;
    S->A->vert[v].y = y;
    return v;
}

/* The intersection vertex of active[k] and active[k+1] (paper: "chop off the two intersecting
 * edges so they end at newVertex; the cut-off parts become new edges that begin at it"). */
static int do_crossing(sweep *S, int k, double x, double y)
{
    cvr__arr_work *W = S->W;
    int e1 = W->active[k], e2 = W->active[k + 1];
    int w = new_vertex(S, x, y);
    if (w < 0) return -1;
    depth_acc d;
    acc_init(&d);
    acc_edge(S, &d, e1, x, y);
    acc_edge(S, &d, e2, x, y);
    set_depth(S, w, &d);
    int u1 = new_edge(S, w, W->edge[e1].hi);
    if (u1 < 0) return -1;
    int u2 = new_edge(S, w, W->edge[e2].hi);
    if (u2 < 0) return -1;
    edge_copy_src(&W->edge[u1], &W->edge[e1]);
    edge_copy_src(&W->edge[u2], &W->edge[e2]);
    int outs[2] = {u2, u1}; /* swapped above the crossing */
    return splice(S, w, k, k + 1, outs, 2);
}

/* The event at corner vertex v: find the edges that end at it or pass through it (D2), its
 * depths, and the edges that begin at it in x order. */
static int do_vertex(sweep *S, int v)
{
    cvr__arr_work *W = S->W;
    const cvr_proj_vertex *V = S->A->vert;
    double x = V[v].x, y = V[v].y;
    int side[CVR_ARR_MAX_ACTIVE];
    int split[CVR_ARR_MAX_ACTIVE], nsplit = 0;
    for (int k = 0; k < S->nact; k++) {
        const cvr__arr_edge *E = &W->edge[W->active[k]];
        if (E->hi == v) {
            side[k] = 0; /* ends at v */
        } else {
            double lx = V[E->lo].x, ly = V[E->lo].y, hx = V[E->hi].x, hy = V[E->hi].y;
            double o = orient(lx, ly, hx, hy, x, y);
            double t = S->tol * (fabs(hx - lx) + fabs(hy - ly));
            side[k] = o > 0.0 ? 1 : (o < 0.0 ? -1 : 0);
            /* D2: v lies on this edge when within tol of the line AND of the segment's box
             * (a nearly horizontal edge can be near v's line but far from v) */
            if (fabs(o) <= t && x >= dmin(lx, hx) - S->tol && x <= dmax(lx, hx) + S->tol &&
                y >= dmin(ly, hy) - S->tol && y <= dmax(ly, hy) + S->tol)
                side[k] = 0;
            if (side[k] == 0) split[nsplit++] = W->active[k];
        }
    }
    /* D1 repair: two adjacent edges in the wrong order for v (side decreasing) cross before
     * v, at a crossing that rounding put after v or skipped: make it now, then start over. */
    for (int k = 0; k + 1 < S->nact; k++) {
        if (side[k] <= side[k + 1]) continue;
        const cvr__arr_edge *E1 = &W->edge[W->active[k]], *E2 = &W->edge[W->active[k + 1]];
        if (E1->lo == E2->lo || E1->hi == E2->hi || E1->lo == E2->hi || E1->hi == E2->lo) break;
        double ax = V[E1->lo].x, ay = V[E1->lo].y, bx = V[E1->hi].x, by = V[E1->hi].y;
        double cx = V[E2->lo].x, cy = V[E2->lo].y, dx = V[E2->hi].x, dy = V[E2->hi].y;
        double d1 = orient(ax, ay, bx, by, cx, cy), d2 = orient(ax, ay, bx, by, dx, dy);
        double d3 = orient(cx, cy, dx, dy, ax, ay), d4 = orient(cx, cy, dx, dy, bx, by);
        if (d1 == d2 || d3 == d4) break; /* parallel: cannot repair */
        double px, py;
        cross_point(ax, ay, bx, by, cx, cy, dx, dy, d1, d2, d3, d4, &px, &py);
        if (++S->repairs > 64) return fail(S, "too many order repairs");
        if (do_crossing(S, k, px, py) < 0) return -1;
        return do_vertex(S, v);
    }
    /* left of v (-1) ... ending at or through v (0) ... right of v (+1) */
    int a = 0, b;
    while (a < S->nact && side[a] < 0) a++;
    b = a;
    while (b < S->nact && side[b] == 0) b++;
    for (int k = b; k < S->nact; k++)
        if (side[k] <= 0) return fail(S, "active edges out of x order at a vertex");
    b--; /* a..b end at v; b = a - 1 when none */
    int hull = S->nact == 0 || a == 0 || b == S->nact - 1;

    depth_acc d;
    acc_init(&d);
    for (int i = 0; i < S->ncorn[v]; i++) { /* the corners of v, ascending (as the mask's bits) */
        int n = S->corn[v][i];
        acc_add(&d, S->p[n][2], S->s[n]);
    }
    for (int i = 0; i < nsplit; i++) acc_edge(S, &d, split[i], x, y);
    if (!hull && d.zf - d.zb <= S->ztol) acc_opposite(S, &d, S->mask[v], x, y);
    set_depth(S, v, &d);

    /* Edges beginning at v: its own, and the upper parts of the edges split at v; coincident
     * ones (same upper end) merge (D2). */
    int outs[CVR_ARR_MAX_ACTIVE], nout = 0;
    for (int i = 0; i < S->nout[v]; i++) outs[nout++] = S->out[v][i];
    for (int i = 0; i < nsplit; i++) {
        const cvr__arr_edge *E = &W->edge[split[i]];
        int j;
        for (j = 0; j < nout; j++)
            if (W->edge[outs[j]].hi == E->hi) break;
        if (j < nout) {
            edge_copy_src(&W->edge[outs[j]], E);
            continue;
        }
        if (nout >= CVR_ARR_MAX_ACTIVE) return fail(S, "active-edge capacity exceeded");
        int u = new_edge(S, v, E->hi);
        if (u < 0) return -1;
        edge_copy_src(&W->edge[u], &W->edge[split[i]]);
        outs[nout++] = u;
    }
    /* x order just above v: e before f when f's upper end is clockwise of e's (D1: all of them
     * point upward in the (y, x) order, a half-turn at most, so this is a total order); exact
     * collinear ties by vertex id. Insertion sort: at most a handful. */
    for (int i = 1; i < nout; i++) {
        int e = outs[i], j = i;
        double ex = V[W->edge[e].hi].x, ey = V[W->edge[e].hi].y;
        while (j > 0) {
            int f = outs[j - 1];
            double o = orient(x, y, V[W->edge[f].hi].x, V[W->edge[f].hi].y, ex, ey);
            if (o < 0.0 || (o == 0.0 && W->edge[f].hi < W->edge[e].hi)) break;
            outs[j] = f;
            j--;
        }
        outs[j] = e;
    }
    return splice(S, v, a, b, outs, nout);
}

/* Convex hull of pts[ids[0..n)] (ids in (y, x) order), counterclockwise, strict turns
 * (Andrew's monotone chain on the (y, x) order). Returns the count. */
static int chain_hull(const cvr_proj_vertex *V, const int *ids, int n, int *hull)
{
    int h[2 * CVR_ARR_MAX_VERTS + 1], k = 0;
    for (int i = 0; i < n; i++) {
        while (k >= 2 && orient(V[h[k - 2]].x, V[h[k - 2]].y, V[h[k - 1]].x, V[h[k - 1]].y, V[ids[i]].x, V[ids[i]].y) <= 0.0) k--;
        h[k++] = ids[i];
    }
    for (int i = n - 2, lo = k + 1; i >= 0; i--) {
        while (k >= lo && orient(V[h[k - 2]].x, V[h[k - 2]].y, V[h[k - 1]].x, V[h[k - 1]].y, V[ids[i]].x, V[ids[i]].y) <= 0.0) k--;
        h[k++] = ids[i];
    }
    k = k > 1 ? k - 1 : k;
    for (int i = 0; i < k; i++) hull[i] = h[i];
    return k;
}

static int run_sweep(sweep *S)
{
    cvr__arr_work *W = S->W;
    const cvr_proj_vertex *V = S->A->vert;
    W->gap[0] = -1;
    for (;;) {
        int best = -1;
        double bx = 0.0, by = 0.0;
        for (int k = 0; k + 1 < S->nact; k++) {
            int e1 = W->active[k], e2 = W->active[k + 1];
            if (W->xright[e1] != e2) compute_cross(S, e1, e2);
            if (!isnan(W->xx[e1]) && (best < 0 || lex_less(W->xx[e1], W->xy[e1], bx, by))) {
                best = k;
                bx = W->xx[e1];
                by = W->xy[e1];
            }
        }
        if (best >= 0 && (S->next_ev >= S->nclu ||
                          lex_less(bx, by, V[S->order[S->next_ev]].x, V[S->order[S->next_ev]].y))) {
            /* D1: a crossing that rounding put at or behind the last event (nearly horizontal
             * edges) is taken as just after it: the two edges are adjacent and do cross. */
            if (lex_less(S->curx, S->cury, bx, by)) {
                S->curx = bx;
                S->cury = by;
            }
            if (do_crossing(S, best, bx, by) < 0) return -1;
        } else if (S->next_ev < S->nclu) {
            int v = S->order[S->next_ev++];
            S->curx = V[v].x;
            S->cury = V[v].y;
            if (do_vertex(S, v) < 0) return -1;
        } else {
            break;
        }
    }
    if (S->nact != 0) return fail(S, "active edges left after the last event");
    /* Hull (by-product): bottom, right side up, top, left side down; the last vertex ends
     * both sides. After a D6 sliver the sides may miss a vertex within tolerance of the hull:
     * then the hull is recomputed from the corner vertices (monotone chain). */
    cvr_hex_arrangement *A = S->A;
    if (S->dips == 0 && S->nhl >= 1 && S->nhr >= 1 && W->hull_l[S->nhl - 1] == W->hull_r[S->nhr - 1]) {
        int n = 0;
        A->hull[n++] = S->order[0];
        for (int i = 0; i < S->nhr; i++) A->hull[n++] = W->hull_r[i];
        for (int i = S->nhl - 2; i >= 0; i--) A->hull[n++] = W->hull_l[i];
        A->n_hull = n;
        /* a side that came back to a vertex (coincident corners, unchecked sweep): a spike, not a
         * simple hull; the monotone chain gives the simple one */
        uint64_t seen[(CVR_ARR_MAX_VERTS + 63) / 64] = {0}; /* one bit per vertex */
        for (int i = 0; i < n; i++) {
            const int h = A->hull[i];
            const uint64_t bit = (uint64_t)1 << (h & 63);
            if (seen[h >> 6] & bit) {
                A->n_hull = chain_hull(A->vert, S->order, S->nclu, A->hull);
                break;
            }
            seen[h >> 6] |= bit;
        }
    } else {
        A->n_hull = chain_hull(A->vert, S->order, S->nclu, A->hull);
    }
    return 0;
}

/* A3: corners within +-2^100 and scalars within +-2^1000, so that the sweep's products of up to
 * four coordinate differences and its interpolations stay finite (window coordinates are pixels:
 * a real view is many orders of magnitude inside). */
#define ARR_MAX_COORD 0x1p100
#define ARR_MAX_SCALAR 0x1p1000
static int in_range(const double (*p)[3], const double *s)
{
    for (int n = 0; n < 8; n++)
        if (!(fabs(p[n][0]) <= ARR_MAX_COORD) || !(fabs(p[n][1]) <= ARR_MAX_COORD) ||
            !(fabs(p[n][2]) <= ARR_MAX_COORD) || !(fabs(s[n]) <= ARR_MAX_SCALAR))
            return 0;
    return 1;
}

/* The corners' bounding box (finite inputs: min/max of the 8 values per axis; of equal values
 * +0 and -0 either may be kept, which no tolerance below can tell apart). */
static ARR_INLINE void corner_box(const double (*p)[3], double lo[3], double hi[3])
{
    for (int c = 0; c < 3; c++) lo[c] = hi[c] = p[0][c];
    for (int n = 1; n < 8; n++)
        for (int c = 0; c < 3; c++) {
            lo[c] = dmin(lo[c], p[n][c]);
            hi[c] = dmax(hi[c], p[n][c]);
        }
}

/* D5 on corners p with their box lo, hi (corner_box). */
static cvr_status check_box(const double (*p)[3], const double lo[3], const double hi[3], cvr_ctx *ctx)
{
    double ext = dmax(hi[0] - lo[0], dmax(hi[1] - lo[1], hi[2] - lo[2]));
    /* D5: zero length / zero area within 2^-40 of the cell's extent. */
    double t = ext * 0x1p-40;
    int zero_at[8][3], nz[8] = {0};
    for (int e = 0; e < 12; e++) {
        int a = hex_edges[e][0], b = hex_edges[e][1];
        if (fabs(p[a][0] - p[b][0]) <= t && fabs(p[a][1] - p[b][1]) <= t && fabs(p[a][2] - p[b][2]) <= t) {
            zero_at[a][nz[a]++] = e;
            zero_at[b][nz[b]++] = e;
        }
    }
    for (int n = 0; n < 8; n++)
        if (nz[n] >= 2) {
            int e = zero_at[n][0], f = zero_at[n][1];
            return cvr__error(ctx, CVR_ERR_DEGENERATE,
                              "hex arrangement: assumption 1 violated: zero-length edges %d-%d and %d-%d share corner %d",
                              hex_edges[e][0], hex_edges[e][1], hex_edges[f][0], hex_edges[f][1], n);
        }
    int zf[6], nzf = 0;
    double t2 = t * ext;
    for (int f = 0; f < 6; f++) {
        const double *a = p[hex_faces[f][0]], *b = p[hex_faces[f][1]], *c = p[hex_faces[f][2]], *d = p[hex_faces[f][3]];
        double u[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]}, w[3] = {c[0] - b[0], c[1] - b[1], c[2] - b[2]};
        double nx = u[1] * w[2] - u[2] * w[1], ny = u[2] * w[0] - u[0] * w[2], nzz = u[0] * w[1] - u[1] * w[0];
        if (fabs(nx) <= t2 && fabs(ny) <= t2 && fabs(nzz) <= t2) zf[nzf++] = f;
    }
    for (int i = 0; i < nzf; i++)
        for (int j = i + 1; j < nzf; j++)
            if (zf[i] / 2 != zf[j] / 2)
                return cvr__error(ctx, CVR_ERR_DEGENERATE,
                                  "hex arrangement: assumption 2 violated: adjacent faces %s and %s both have zero area",
                                  face_names[zf[i]], face_names[zf[j]]);
    return CVR_OK;
}

cvr_status cvr_hex_check_assumptions(const double *xyz, cvr_ctx *ctx)
{
    const double (*p)[3] = (const double (*)[3])xyz;
    if (!p) return cvr__error(ctx, CVR_ERR_ARG, "hex arrangement: NULL corners");
    double lo[3], hi[3];
    corner_box(p, lo, hi);
    return check_box(p, lo, hi, ctx);
}

static void clear_out(cvr_hex_arrangement *out)
{
    out->n_verts = out->n_polys = out->n_hull = out->n_corner_verts = 0;
    out->used_fallback = 0;
    out->poly_start[0] = 0;
    for (int n = 0; n < 8; n++) out->corner_vertex[n] = -1;
}

/* Coalesce projected corners (D2) into out->vert[0..nclu); returns L (0: a point). lo, hi: the
 * corners' box (corner_box). */
static double coalesce(sweep *S, const double lo[3], const double hi[3])
{
    const double (*p)[3] = S->p;
    const double xl = lo[0], xh = hi[0], yl = lo[1], yh = hi[1], zl = lo[2], zh = hi[2];
    double L = dmax(xh - xl, yh - yl);
    double M = dmax(dmax(fabs(xl), fabs(xh)), dmax(fabs(yl), fabs(yh)));
    /* D2: tol = 2^-36 L + 2^-42 M (M: the largest |x| or |y|, for the rounding of screen
     * coordinates far from the origin); D4: area_tol = 2^-44 L^2; D6: sliver_tol = 2^-32 L^2;
     * opposite-surface search when the known depths differ by <= 2^-36 max(L, z extent). */
    S->tol = L * 0x1p-36 + M * 0x1p-42;
    S->area_tol = L * L * 0x1p-44;
    S->sliver_tol = L * L * 0x1p-32;
    S->ztol = dmax(L, zh - zl) * 0x1p-36;
    int root[8];
    for (int n = 0; n < 8; n++) {
        root[n] = n;
        for (int m = 0; m < n; m++)
            if (fabs(p[n][0] - p[m][0]) <= S->tol && fabs(p[n][1] - p[m][1]) <= S->tol) {
                int r = root[m];
                /* union: all corners with root[n] (so far n itself, or an earlier merge) join r */
                int rn = root[n];
                if (rn == r) continue;
                int lo = rn < r ? rn : r, hi2 = rn < r ? r : rn;
                for (int q = 0; q <= n; q++)
                    if (root[q] == hi2) root[q] = lo;
            }
    }
    S->nclu = 0;
    int id[8];
    for (int n = 0; n < 8; n++) {
        if (root[n] == n) {
            id[n] = S->nclu++;
            S->A->vert[id[n]].x = p[n][0];
            S->A->vert[id[n]].y = p[n][1];
            S->mask[id[n]] = 0;
            S->ncorn[id[n]] = 0;
        }
    }
    for (int n = 0; n < 8; n++) {
        int c = id[root[n]];
        S->A->corner_vertex[n] = c;
        S->mask[c] = (unsigned char)(S->mask[c] | (1u << n));
        S->corn[c][S->ncorn[c]++] = (unsigned char)n;
    }
    S->nv = S->nclu;
    return L;
}

/* The projected edge of corners a-b, lo before hi in the event order (rank: each corner vertex's
 * place in S->order; distinct vertices differ in (x, y), D2, so rank order is the (y, x) order
 * of D1). emap: the edge made so far per vertex pair, or NULL when every corner is its own vertex
 * (8 vertices: the 12 edges and 6 diagonals are then 18 distinct pairs). */
static ARR_INLINE int add_orig_edge(sweep *S, signed char (*emap)[8], const unsigned char *rank, int a, int b)
{
    int ca = S->A->corner_vertex[a], cb = S->A->corner_vertex[b];
    if (ca == cb) return 0; /* D2/D3: projects to a point */
    if (rank[cb] < rank[ca]) { int t = ca; ca = cb; cb = t; }
    int e = emap ? emap[ca][cb] : -1;
    if (e < 0) {
        e = new_edge(S, ca, cb);
        if (e < 0) return -1;
        if (emap) emap[ca][cb] = (signed char)e; /* the original edges and diagonals: at most 18 */
        S->out[ca][S->nout[ca]++] = e;
    }
    edge_add_src(&S->W->edge[e], a, b);
    return 0;
}

static cvr_status build(const double (*p)[3], const double *s, unsigned flags,
                        cvr_hex_arrangement *out, cvr_ctx *ctx)
{
    if (!p || !s || !out) return cvr__error(ctx, CVR_ERR_ARG, "hex arrangement: NULL argument");
    clear_out(out);
    if (!in_range(p, s))
        return cvr__error(ctx, CVR_ERR_NONFINITE,
                          "hex arrangement: a corner or scalar is not finite or beyond the A3 range (2^100, 2^1000)");
    double lo[3], hi[3];
    corner_box(p, lo, hi);
    if (!(flags & CVR_ARR_NO_CHECKS)) {
        cvr_status st = check_box(p, lo, hi, ctx);
        if (st != CVR_OK) return st;
    }
    sweep S;
    memset(&S, 0, offsetof(sweep, mask));
    S.p = p;
    S.s = s;
    S.A = out;
    S.W = &out->work;
    double L = coalesce(&S, lo, hi);
    out->n_corner_verts = S.nclu;
    out->n_verts = S.nv;
    if (!(L > 0.0) || S.nclu < 3) {
        /* zero-area projection: no polygons; vertices get their z range */
        for (int v = 0; v < S.nclu; v++) {
            depth_acc d;
            acc_init(&d);
            for (int n = 0; n < 8; n++)
                if (S.mask[v] & (1u << n)) acc_add(&d, p[n][2], s[n]);
            set_depth(&S, v, &d);
        }
        return CVR_OK;
    }
    /* The event queue: corner vertices by (y, x) (D1), insertion sort. */
    for (int v = 0; v < S.nclu; v++) {
        int j = v;
        while (j > 0 && lex_less(out->vert[v].x, out->vert[v].y, out->vert[S.order[j - 1]].x,
                                 out->vert[S.order[j - 1]].y)) {
            S.order[j] = S.order[j - 1];
            j--;
        }
        S.order[j] = v;
    }
    unsigned char rank[8];
    for (int i = 0; i < S.nclu; i++) rank[S.order[i]] = (unsigned char)i;
    signed char emap_store[8][8], (*emap)[8] = NULL;
    if (S.nclu < 8) {
        emap = emap_store;
        memset(emap_store, -1, sizeof emap_store);
    }
    for (int e = 0; e < 12; e++)
        if (add_orig_edge(&S, emap, rank, hex_edges[e][0], hex_edges[e][1]) < 0) goto numeric;
    {
        double ext = 0.0;
        for (int n = 1; n < 8; n++)
            for (int c = 0; c < 3; c++) ext = dmax(ext, fabs(p[n][c] - p[0][c]));
        double vt = ext * ext * ext * 0x1p-40; /* A1: planar when |det| <= 2^-40 ext^3 */
        for (int f = 0; f < 6; f++) {
            const unsigned char *F = hex_faces[f];
            const double *a = p[F[0]], *b = p[F[1]], *c = p[F[2]], *d = p[F[3]];
            double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
            double r[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
            double det = r[0] * (u[1] * w[2] - u[2] * w[1]) + r[1] * (u[2] * w[0] - u[0] * w[2]) +
                         r[2] * (u[0] * w[1] - u[1] * w[0]);
            if (!(fabs(det) > vt)) continue;
            int add = (flags & CVR_ARR_DIAGONALS) != 0;
            if (!add) {
                /* A2 (paper mode): a non-planar face whose projected cycle a,b,d,c is not
                 * strictly convex is folded over its diagonal, which is then part of the
                 * silhouette or of the front/back boundary: add it as an edge too. */
                double o1 = orient(a[0], a[1], b[0], b[1], d[0], d[1]), o2 = orient(b[0], b[1], d[0], d[1], c[0], c[1]);
                double o3 = orient(d[0], d[1], c[0], c[1], a[0], a[1]), o4 = orient(c[0], c[1], a[0], a[1], b[0], b[1]);
                add = !((o1 > 0 && o2 > 0 && o3 > 0 && o4 > 0) || (o1 < 0 && o2 < 0 && o3 < 0 && o4 < 0));
            }
            if (add && add_orig_edge(&S, emap, rank, F[0], F[3]) < 0) goto numeric;
        }
    }
    S.curx = -INFINITY;
    S.cury = -INFINITY;
    if (run_sweep(&S) < 0) goto numeric;
    out->n_verts = S.nv;
    out->n_polys = S.npoly;
    return CVR_OK;
numeric:
    clear_out(out);
    return cvr__error(ctx, CVR_ERR_DEGENERATE, "hex arrangement: sweep failed: %s", S.why ? S.why : "?");
}

cvr_status cvr_hex_arrangement_build(const double *xyz, const double *s, unsigned flags,
                                     cvr_hex_arrangement *out, cvr_ctx *ctx)
{
    return build((const double (*)[3])xyz, s, flags, out, ctx);
}

/* Fallback (2): depths along the view ray at (x, y) from every A1 triangle over it. */
static void ray_depth(const double (*p)[3], const double *s, double x, double y, double L, depth_acc *d)
{
    double atol = L * L * 0x1p-44;
    for (int t = 0; t < 12; t++) {
        int a = cvr_hex_triangles[t][0], b = cvr_hex_triangles[t][1], c = cvr_hex_triangles[t][2];
        double det = orient(p[a][0], p[a][1], p[b][0], p[b][1], p[c][0], p[c][1]);
        if (fabs(det) <= atol) continue;
        double lb = orient(p[a][0], p[a][1], x, y, p[c][0], p[c][1]) / det;
        double lc = orient(p[a][0], p[a][1], p[b][0], p[b][1], x, y) / det;
        double la = 1.0 - lb - lc;
        if (la < -1e-9 || lb < -1e-9 || lc < -1e-9) continue;
        acc_add(d, la * p[a][2] + lb * p[b][2] + lc * p[c][2], la * s[a] + lb * s[b] + lc * s[c]);
    }
}

cvr_status cvr_hex_arrangement_fallback(const double *xyz, const double *s, unsigned flags,
                                        cvr_hex_arrangement *out)
{
    const double (*p)[3] = (const double (*)[3])xyz;
    cvr_status st = build(p, s, flags | CVR_ARR_NO_CHECKS, out, NULL);
    if (st != CVR_ERR_DEGENERATE) return st;
    /* (2) hull fan: Andrew's monotone chain over the corners in (x, y) order, strict turns. */
    clear_out(out);
    out->used_fallback = 1;
    int idx[8];
    for (int n = 0; n < 8; n++) {
        int j = n;
        while (j > 0 && (p[idx[j - 1]][0] > p[n][0] || (p[idx[j - 1]][0] == p[n][0] && p[idx[j - 1]][1] > p[n][1]))) {
            idx[j] = idx[j - 1];
            j--;
        }
        idx[j] = n;
    }
    int h[17], nh = 0;
    for (int i = 0; i < 8; i++) {
        while (nh >= 2 && orient(p[h[nh - 2]][0], p[h[nh - 2]][1], p[h[nh - 1]][0], p[h[nh - 1]][1],
                                 p[idx[i]][0], p[idx[i]][1]) <= 0.0) nh--;
        h[nh++] = idx[i];
    }
    for (int i = 6, lower = nh + 1; i >= 0; i--) {
        while (nh >= lower && orient(p[h[nh - 2]][0], p[h[nh - 2]][1], p[h[nh - 1]][0], p[h[nh - 1]][1],
                                     p[idx[i]][0], p[idx[i]][1]) <= 0.0) nh--;
        h[nh++] = idx[i];
    }
    nh--; /* the first point repeats */
    double xl = p[0][0], xh = xl, yl = p[0][1], yh = yl;
    for (int n = 1; n < 8; n++) {
        xl = dmin(xl, p[n][0]); xh = dmax(xh, p[n][0]);
        yl = dmin(yl, p[n][1]); yh = dmax(yh, p[n][1]);
    }
    double L = dmax(xh - xl, yh - yl);
    double cx = 0.0, cy = 0.0;
    for (int i = 0; i < nh; i++) {
        depth_acc d;
        acc_init(&d);
        int n = h[i];
        acc_add(&d, p[n][2], s[n]);
        ray_depth(p, s, p[n][0], p[n][1], L, &d);
        cvr_proj_vertex *V = &out->vert[i];
        V->x = p[n][0];
        V->y = p[n][1];
        V->z_front = d.zf; V->z_back = d.zb; V->s_front = d.sf; V->s_back = d.sb;
        out->corner_vertex[n] = i;
        out->hull[i] = i;
        cx += p[n][0];
        cy += p[n][1];
    }
    out->n_hull = nh;
    out->n_corner_verts = nh;
    out->n_verts = nh;
    if (nh < 3) return CVR_OK;
    cx /= nh;
    cy /= nh;
    depth_acc d;
    acc_init(&d);
    ray_depth(p, s, cx, cy, L, &d);
    if (!(d.zf >= d.zb)) { /* no triangle over the centroid: numerically flat */
        d.zf = d.zb = out->vert[0].z_front;
        d.sf = d.sb = out->vert[0].s_front;
    }
    cvr_proj_vertex *C = &out->vert[nh];
    C->x = cx; C->y = cy;
    C->z_front = d.zf; C->z_back = d.zb; C->s_front = d.sf; C->s_back = d.sb;
    out->n_verts = nh + 1;
    for (int i = 0; i < nh; i++) {
        out->poly_start[i] = 3 * i;
        out->poly_idx[3 * i] = nh;
        out->poly_idx[3 * i + 1] = i;
        out->poly_idx[3 * i + 2] = (i + 1) % nh;
    }
    out->poly_start[nh] = 3 * nh;
    out->n_polys = nh;
    return CVR_OK;
}
