/* method_blend.c — the non-linear blend modes of the projection methods (paper section 3.2):
 * multi-pass blending through the emulated 8-bit blender, values from cvr/multipass.h (the
 * consistent fit: two (SA, MSA) passes per cell; the paper's fit: three passes) and the
 * float-only exact mode (per-fragment 1 − exp(−t), raster rule R21), and the refined integral
 * vertex rule (MS10, any blend).
 * Shared by faces-depth, splat, incoherent and tetra; the linear mode stays in each method.
 * Omits colour varying inside a cell in the paper's fit (one colour per cell). */
#include "method_internal.h"
#include "core/ctx_internal.h"
#include "cvr/multipass.h"
#include "raster/raster_internal.h"
#include <math.h>
#include <string.h>

static double clamp01(double x) { return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x); }

/* B7: below this largest vertex β a cell's two consistent passes differ from one linear pass by
 * less than one 8-bit step (β²/4 < 1/255, β < 0.1252): a correction each pass's rounding (half a
 * step each) can as well undo as keep. Measured on the blunt fin (8-bit, opacity 1, k_max 1.25):
 * 0.0886 (half a step) left the two-pass image 1% further from the oracle than linear's, 0.125
 * equal, 0.177 equal. */
#define CVR__MP_THIN_BETA 0.125

static cvr_status emit(cvr_raster *ra, int n, const cvr_vertex *v, const float *depth, uint64_t *prims)
{
    cvr_status s = depth ? cvr_raster_polygon_depth(ra, n, v, depth) : cvr_raster_polygon(ra, n, v);
    if (s == CVR_OK) (*prims)++;
    return s;
}

/* The polygons once, vertex values from vals[0..nv) (and depths from dep, exact mode). Without
 * depths the cell goes as one indexed mesh (cvr_raster_mesh: the same fragments as a polygon
 * after polygon, each vertex snapped once for all of them; polygons of fewer than 3 vertices are
 * skipped and not counted, as here). */
static cvr_status draw_polys(cvr_ctx *ctx, cvr_raster *ra, int nv, const cvr_vertex *vals, const float *dep, int np,
                             const uint8_t *pn, const uint8_t *idx, uint64_t *prims)
{
    cvr_vertex pv[CVR__BLEND_MAX_VERTS];
    float pd[CVR__BLEND_MAX_VERTS];
    const uint8_t *pi = idx;
    if (!dep && nv >= 1 && nv <= CVR_MESH_MAX_VERTS) {
        uint64_t np3 = 0;
        for (int p = 0; p < np; p++) np3 += pn[p] >= 3;
        cvr_status s = cvr_raster_mesh(ra, nv, vals, np, pn, idx);
        if (s == CVR_OK) *prims += np3;
        return s;
    }
    for (int p = 0; p < np; p++) {
        int n = pn[p];
        if (n > CVR__BLEND_MAX_VERTS)
            return cvr__error(ctx, CVR_ERR_ARG, "renderer: blend: polygon with %d vertices (at most %d)", n,
                              CVR__BLEND_MAX_VERTS);
        for (int i = 0; i < n; i++) {
            pv[i] = vals[pi[i]];
            if (dep) pd[i] = dep[pi[i]];
        }
        pi += n;
        if (n < 3) continue;
        cvr_status s = emit(ra, n, pv, dep ? pd : NULL, prims);
        if (s != CVR_OK) return s;
    }
    return CVR_OK;
}

cvr_status cvr__blend_cell(cvr_ctx *ctx, cvr__draw_args *a, int nv, const cvr_vertex *pos, const double *value,
                           const double *front, const double *back, const double *thick, int np, const uint8_t *pn,
                           const uint8_t *idx, uint64_t *prims)
{
    const int integral = a->integral && front && back; /* MS9 (method_shared.c) */
    if (nv < 0 || nv > CVR__BLEND_MAX_VERTS)
        return cvr__error(ctx, CVR_ERR_ARG, "renderer: blend: cell with %d vertices (at most %d)", nv,
                          CVR__BLEND_MAX_VERTS);
    const double inv_u = 1.0 / a->unit_distance;
    cvr_raster *ra = a->raster;
    cvr_vertex vv[CVR__BLEND_MAX_VERTS];
    cvr_status s;
    if (a->blend == CVR_BLEND_EXACT) {
        /* B1: exact. Per vertex: colour = TF rgb(value)·intensity, optical depth t =
         * τ(value)·opacity·d/u (opacity scales the extinction, as the oracle's); the float
         * fragment alpha is 1 − exp(−t) of the interpolated t (R21, scale 1); the vertex alpha
         * (what an 8-bit buffer beside it gets) is linear's (1 − exp(−τ·d/u))·opacity. Blend SA, MSA. */
        float dep[CVR__BLEND_MAX_VERTS];
        for (int v = 0; v < nv && integral; v++) {
            /* B1i (MS9): the integral rule: straight colour E/(1 − T) and optical depth −ln T, so
             * colour and 1 − exp(−t) compose to the vertex's integral E; the vertex alpha (an
             * 8-bit buffer beside) is 1 − T. */
            double rgb[3], t;
            cvr__vertex_integral_straight(a, front[v], back[v], thick[v] > 0.0 ? thick[v] : 0.0, rgb, &t);
            vv[v] = pos[v];
            vv[v].r = (float)rgb[0];
            vv[v].g = (float)rgb[1];
            vv[v].b = (float)rgb[2];
            vv[v].a = (float)clamp01(-expm1(-t));
            dep[v] = (float)t;
        }
        for (int v = 0; v < nv && !integral; v++) {
            double rgba[4];
            cvr_tf_eval(a->tf, value[v], rgba);
            vv[v] = pos[v];
            vv[v].r = (float)(rgba[0] * a->intensity);
            vv[v].g = (float)(rgba[1] * a->intensity);
            vv[v].b = (float)(rgba[2] * a->intensity);
            vv[v].a = (float)clamp01((1.0 - exp(-rgba[3] * thick[v] * inv_u)) * a->opacity);
            dep[v] = (float)(rgba[3] * a->opacity * thick[v] * inv_u);
        }
        s = cvr_raster_blend(ra, CVR_BF_SA, CVR_BF_MSA);
        if (s != CVR_OK) return s;
        return draw_polys(ctx, ra, nv, vv, dep, np, pn, idx, prims);
    }
    /* B2: the vertices the polygons use (the fit looks at those only). */
    uint8_t used[CVR__BLEND_MAX_VERTS];
    memset(used, 0, sizeof used);
    const uint8_t *pi = idx;
    for (int p = 0; p < np; p++) {
        for (int i = 0; i < pn[p]; i++)
            if (pi[i] < nv) used[pi[i]] = 1;
            else return cvr__error(ctx, CVR_ERR_ARG, "renderer: blend: vertex index %d of %d", pi[i], nv);
        pi += pn[p];
    }
    /* B3: the paper's fit is per cell. d_max = the thickest used vertex; the cell value =
     * the thickness-weighted mean of the used vertices' values (thickness-0 silhouette vertices
     * hold no medium; the plain mean when all are 0); τ = TF opacity(value)·opacity/u, colour
     * C = clamp(TF rgb(value)·intensity, 0, 1), the LSQ attenuation rule. (The consistent fit,
     * B6, is per vertex and needs only d_max for B4.) */
    double dmax = 0.0, sw = 0.0, swv = 0.0, sv = 0.0;
    int nu = 0;
    for (int v = 0; v < nv; v++) {
        if (!used[v]) continue;
        double d = thick[v] > 0.0 ? thick[v] : 0.0;
        dmax = d > dmax ? d : dmax;
        sw += d;
        swv += d * value[v];
        sv += value[v];
        nu++;
    }
    /* B4: a cell with no thickness (or no vertices) adds nothing and attenuates nothing: not drawn. */
    if (!(dmax > 0.0) || nu == 0) return CVR_OK;
    if (a->multipass_fit != CVR_MULTIPASS_PAPER) {
        /* B6: the consistent fit (default; issue 14, rule R6 and section 4 of multipass_fit.c):
         * attenuation (1 − β)², emission 1 − (1 − β)², drawn as two passes of blend (SA, MSA)
         * with, per vertex, colour C_v = clamp(TF rgb(value_v)·intensity, 0, 1) and alpha
         * β_v = 1 − exp(−t_v/2), t_v = TF opacity(value_v)·opacity·d_v/u (the vertex values of
         * linear, I6/MS5, at half the optical depth; s·x on a constant cell, the END slope).
         * Colour and alpha are each in [0,1], so no 8-bit bound applies (R4 is not needed), and
         * per fragment the transmittance lies between the exact mode's and linear's: never
         * worse than linear. The passes are queued in order with the state change. */
        double bmax = 0.0;
        for (int v = 0; v < nv; v++) {
            vv[v] = pos[v];
            if (!used[v]) continue;
            double vr[4], t;
            if (integral) {
                /* B6i (MS9): the integral rule: colour E/(1 − T), t = −ln T (the two passes
                 * leave E at the vertex). */
                cvr__vertex_integral_straight(a, front[v], back[v], thick[v] > 0.0 ? thick[v] : 0.0, vr, &t);
            } else {
                cvr_tf_eval(a->tf, value[v], vr);
                t = vr[3] * a->opacity * (thick[v] > 0.0 ? thick[v] : 0.0) * inv_u;
            }
            vv[v].r = (float)clamp01(vr[0] * a->intensity);
            vv[v].g = (float)clamp01(vr[1] * a->intensity);
            vv[v].b = (float)clamp01(vr[2] * a->intensity);
            vv[v].a = (float)clamp01(cvr_mp_over_alpha(t));
            bmax = vv[v].a > bmax ? vv[v].a : bmax;
        }
        /* B7 (8-bit thin cells, issue 14): with an 8-bit buffer (CVR_FB_U8 or CVR_FB_BOTH), a
         * cell whose largest vertex β is below CVR__MP_THIN_BETA is drawn as ONE (SA, MSA) pass
         * with alpha 1 − (1 − β_v)² = 1 − exp(−t_v) per vertex (linear's vertex alpha at opacity
         * scale 1). On a constant cell the two passes give 1 − (1 − βx)² against the single
         * pass's x(1 − (1 − β)²): they differ by β²·x(1 − x) ≤ β²/4, under one 8-bit step when
         * β < 0.125, so the second pass cannot reliably move a pixel by a correct level, only add
         * its own rounding (measured: the blunt fin's 8-bit multipass image was up to 2.2x further
         * from the oracle than linear's before this rule, equal or better after). Float-only
         * rasters always draw both passes; with CVR_FB_BOTH the float buffer gets the same
         * primitives as the 8-bit one. */
        if (a->has_u8 && bmax < CVR__MP_THIN_BETA) {
            for (int v = 0; v < nv; v++)
                if (used[v]) vv[v].a = (float)clamp01(1.0 - (1.0 - (double)vv[v].a) * (1.0 - (double)vv[v].a));
            s = cvr_raster_blend(ra, CVR_BF_SA, CVR_BF_MSA);
            if (s == CVR_OK) s = draw_polys(ctx, ra, nv, vv, NULL, np, pn, idx, prims);
            return s;
        }
        s = cvr_raster_blend(ra, CVR_BF_SA, CVR_BF_MSA);
        for (int pass = 0; pass < 2 && s == CVR_OK; pass++) s = draw_polys(ctx, ra, nv, vv, NULL, np, pn, idx, prims);
        return s;
    }
    double cval = sw > 0.0 ? swv / sw : sv / nu;
    double rgba[4];
    cvr_tf_eval(a->tf, cval, rgba);
    double C[3] = {clamp01(rgba[0] * a->intensity), clamp01(rgba[1] * a->intensity), clamp01(rgba[2] * a->intensity)};
    double tau = rgba[3] * a->opacity * inv_u;
    cvr_mp_cell cell;
    s = cvr_mp_cell_setup(ctx, tau, dmax, C, CVR_MP_ATTEN_LSQ, &cell);
    if (s != CVR_OK) return s;
    /* B5: the paper's fit: three passes over the same polygons: (ZERO, MSA) with CVR_MP_PASS_ATTEN twice, then
     * (SA, ONE) with CVR_MP_PASS_EMIT; the state changes are queued in order with them. */
    cvr_vertex ev[CVR__BLEND_MAX_VERTS];
    for (int v = 0; v < nv; v++) {
        vv[v] = pos[v];
        ev[v] = pos[v];
        if (!used[v]) continue;
        float q[4];
        s = cvr_mp_vertex(ctx, &cell, CVR_MP_PASS_ATTEN, thick[v] > 0.0 ? thick[v] : 0.0, q);
        if (s != CVR_OK) return s;
        vv[v].r = q[0], vv[v].g = q[1], vv[v].b = q[2], vv[v].a = q[3];
        s = cvr_mp_vertex(ctx, &cell, CVR_MP_PASS_EMIT, thick[v] > 0.0 ? thick[v] : 0.0, q);
        if (s != CVR_OK) return s;
        ev[v].r = q[0], ev[v].g = q[1], ev[v].b = q[2], ev[v].a = q[3];
    }
    s = cvr_raster_blend(ra, CVR_BF_ZERO, CVR_BF_MSA);
    for (int pass = 0; pass < 2 && s == CVR_OK; pass++) s = draw_polys(ctx, ra, nv, vv, NULL, np, pn, idx, prims);
    if (s == CVR_OK) s = cvr_raster_blend(ra, CVR_BF_SA, CVR_BF_ONE);
    if (s == CVR_OK) s = draw_polys(ctx, ra, nv, ev, NULL, np, pn, idx, prims);
    return s;
}

/* MS10: CVR_VERTEX_INTEGRAL_REFINED. The integral rule is exact at the vertices; between them
 * colour and alpha (or optical depth) are interpolated linearly, while the segment integral is
 * not linear in the segment's ends: on issue 15's box that interpolation was what was left of
 * the error. So each convex polygon p0..p(m-1) of a cell gains vertices where the interpolation
 * is worst: its centroid c (the mean of its vertices) and the midpoint q_i of each edge
 * p_i p_(i+1), each carrying window position, thickness and entry / exit scalars interpolated
 * linearly from the polygon's vertices — what the raster would interpolate there, and exact for
 * planar faces and a linear scalar in orthographic views — and its own exact segment integral
 * (MS8a, MS9). The polygon is drawn as the m corner triangles (p_i, q_i, q_(i-1)) and the m
 * triangles (c, q_i, q_(i+1)): 2m triangles for m − 2, the same fragments, so the per-fragment
 * cost is unchanged; the per-vertex cost grows by 1 + m integrals per polygon (less the shared
 * midpoints, MS10a). Midpoints are computed from the two ends in the same order for both
 * polygons of a shared edge, so the two agree exactly and the tiling has no cracks. A polygon
 * that would pass CVR__BLEND_MAX_VERTS vertices (counting every polygon's centroid and m
 * midpoints, shared or not: kv below) or the triangle buffer is drawn unrefined.
 * MS10a (issue 32): each distinct vertex is made and integrated once. Every vertex of the
 * refinement is a function of its inputs alone — an input vertex of itself, an edge midpoint of
 * its two ends taken in index order (the copy of the lower end with position, entry, exit and
 * thickness halfway), a centroid of its polygon — so the midpoint of an edge shared by two
 * polygons of the cell is made once and both use it (before, it was made twice, with the same
 * bits), and an input vertex no polygon uses (tetra passes its 9 vertices to each of a cell's
 * tetrahedra, which use 4) is neither shaded nor sent. The raster gets the same triangles in the
 * same order with the same vertex values (a mesh reads its vertices through the indices only),
 * so the same fragments and bytes; vertices are numbered in order of first use. Linear, exact
 * and the consistent multipass fit shade each vertex by itself, so only the vertex set matters
 * (the paper's fit, whose cell value sums over the vertices, is refused with the integral rule). */
#define REFINE_MAX_TRIS 1024
/* MS10b (linear blend; issue 32): a refined polygon's 2m triangles lie in the box of its m input
 * vertices (a midpoint or centroid is a mean rounded once to float, never outside its ends'
 * range, and the raster's snap is monotone), so where that box holds no pixel centre the raster
 * draws (P7, cvr__raster_mesh_culled, the raster's own rule) none of them has a fragment: P7
 * counts them as the mesh would (primitives; R3: none dropped) and the polygon is neither refined
 * nor sent, and a vertex that only such polygons use is not shaded. P7 needs every vertex ok
 * (R3): positions are P7's test on the input vertices (the refined ones lie between them);
 * colours are clamped to [0, 1] by cvr__shade_integral, so finite unless NaN, which the integral
 * of finite entry, exit and thickness values (here: below 1e300 in magnitude, so that no mean
 * overflows) does not give; a cell with any other value is sent whole, as before. The same
 * fragments, bytes and counters. */
static int refine_finite(double x) { return x > -1e300 && x < 1e300; }

cvr_status cvr__draw_refined(cvr_ctx *ctx, cvr__draw_args *a, int nv, const cvr_vertex *pos, const double *front,
                             const double *back, const double *thick, int np, const uint8_t *pn, const uint8_t *idx)
{
    if (nv < 0 || nv > CVR__BLEND_MAX_VERTS) return cvr__error(ctx, CVR_ERR_ARG, "renderer: refine: %d vertices", nv);
    const int linear = a->blend == CVR_BLEND_LINEAR;
    int cull = linear;
    /* kv, tv, niv: vertices, polygons and indices as MS10 counts them without MS10a/b (every
     * polygon refined in full), which decide whether a polygon is refined (rf), so the same ones
     * are; prims: the primitives the cell sends so (2m a refined polygon, 1 another of 3 or
     * more vertices) */
    uint8_t rf[REFINE_MAX_TRIS], used[CVR__BLEND_MAX_VERTS];
    int kv = nv, tv = 0, niv = 0;
    uint64_t prims = 0;
    memset(used, 0, (size_t)nv);
    const uint8_t *pi = idx;
    for (int p = 0; p < np; p++) {
        const int m = pn[p];
        for (int i = 0; i < m; i++) {
            const int u = pi[i];
            if (u >= nv) return cvr__error(ctx, CVR_ERR_ARG, "renderer: refine: vertex index %d of %d", u, nv);
            if (cull && !used[u]) cull = refine_finite(front[u]) && refine_finite(back[u]) && refine_finite(thick[u]);
            used[u] = 1;
        }
        const int refine = m >= 3 && kv + 1 + m <= CVR__BLEND_MAX_VERTS && tv + 2 * m <= REFINE_MAX_TRIS;
        if (!refine && !(tv < REFINE_MAX_TRIS && niv + m <= 3 * REFINE_MAX_TRIS))
            return cvr__error(ctx, CVR_ERR_ARG, "renderer: refine: cell with more than %d polygons", REFINE_MAX_TRIS);
        rf[p] = (uint8_t)refine;
        if (refine) kv += 1 + m, tv += 2 * m, niv += 6 * m, prims += (uint64_t)(2 * m);
        else tv++, niv += m, prims += m >= 3;
        pi += m;
    }
    cvr__pvert pv[CVR__BLEND_MAX_VERTS]; /* MS10b: the used input vertices as the raster snaps them */
    uint8_t slot[CVR__BLEND_MAX_VERTS];
    if (cull) {
        cvr_vertex in[CVR__BLEND_MAX_VERTS];
        const cvr__pvert *pp[CVR__BLEND_MAX_VERTS];
        int nu = 0;
        memset(&in[0], 0, sizeof in[0]); /* (as V below, for gcc's -Wmaybe-uninitialized) */
        for (int u = 0; u < nv; u++) { /* the used ones only: pv[slot[u]] */
            if (!used[u]) continue;
            slot[u] = (uint8_t)nu;
            in[nu] = pos[u];
            in[nu].r = in[nu].g = in[nu].b = in[nu].a = 0.0f;
            nu++;
        }
        cvr__raster_prepare(a->raster, (size_t)nu, in, pv);
        for (int i = 0; i < nu; i++) pp[i] = &pv[i];
        /* MS10b, the whole cell at once (its polygons lie in the box of the vertices they use) */
        if (cvr__raster_mesh_culled(a->raster, nu, pp, (int)prims)) {
            a->primitives += prims;
            return CVR_OK;
        }
    }
    cvr_vertex V[CVR__BLEND_MAX_VERTS];
    double F[CVR__BLEND_MAX_VERTS], B[CVR__BLEND_MAX_VERTS], D[CVR__BLEND_MAX_VERTS];
    uint8_t tn[REFINE_MAX_TRIS], ti[3 * REFINE_MAX_TRIS];
    /* MS10a: map[u] is the output vertex of input vertex u (-1: not yet made); the midpoints
     * made so far, per lower end lo: a list from ehead[lo] through enext (-1 ends it), each
     * with its upper end ehi and output vertex eout */
    int16_t map[CVR__BLEND_MAX_VERTS], ehead[CVR__BLEND_MAX_VERTS], enext[CVR__BLEND_MAX_VERTS];
    uint8_t ehi[CVR__BLEND_MAX_VERTS], eout[CVR__BLEND_MAX_VERTS];
    int ne = 0;
    memset(&V[0], 0, sizeof V[0]); /* (gcc's -Wmaybe-uninitialized cannot see the loops below fill what is read) */
    tn[0] = ti[0] = 0;
    for (int v = 0; v < nv; v++) map[v] = ehead[v] = -1;
    int k = 0, t = 0, ni = 0; /* what is made and sent */
    pi = idx;
    for (int p = 0; p < np; p++, pi += pn[p - 1]) {
        const int m = pn[p];
        const int refine = rf[p];
        if (refine && cull) {
            const cvr__pvert *pp[CVR__BLEND_MAX_VERTS];
            for (int i = 0; i < m; i++) pp[i] = &pv[slot[pi[i]]];
            if (cvr__raster_mesh_culled(a->raster, m, pp, 2 * m)) continue; /* MS10b */
        }
        for (int i = 0; i < m; i++) {
            const int u = pi[i];
            if (map[u] < 0) {
                map[u] = (int16_t)k;
                V[k] = pos[u], F[k] = front[u], B[k] = back[u], D[k] = thick[u];
                k++;
            }
        }
        if (!refine) {
            tn[t++] = (uint8_t)m;
            for (int i = 0; i < m; i++) ti[ni++] = (uint8_t)map[pi[i]];
            continue;
        }
        const int c = k++;
        uint8_t q[CVR__BLEND_MAX_VERTS];
        double cx = 0.0, cy = 0.0, cz = 0.0, cf = 0.0, cb = 0.0, cd = 0.0;
        for (int i = 0; i < m; i++) {
            const int u = pi[i], w = pi[i + 1 == m ? 0 : i + 1];
            cx += pos[u].x, cy += pos[u].y, cz += pos[u].z, cf += front[u], cb += back[u], cd += thick[u];
            /* the ends in index order, so both polygons of an edge get the same midpoint */
            const int lo = u < w ? u : w, hi = u < w ? w : u;
            int e = ehead[lo];
            while (e >= 0 && ehi[e] != hi) e = enext[e];
            if (e >= 0) { /* MS10a: made already, by a polygon before */
                q[i] = eout[e];
                continue;
            }
            V[k] = pos[lo];
            V[k].x = (float)(0.5 * ((double)pos[lo].x + (double)pos[hi].x));
            V[k].y = (float)(0.5 * ((double)pos[lo].y + (double)pos[hi].y));
            V[k].z = (float)(0.5 * ((double)pos[lo].z + (double)pos[hi].z));
            F[k] = 0.5 * (front[lo] + front[hi]);
            B[k] = 0.5 * (back[lo] + back[hi]);
            D[k] = 0.5 * (thick[lo] + thick[hi]);
            ehi[ne] = (uint8_t)hi, eout[ne] = (uint8_t)k, enext[ne] = ehead[lo], ehead[lo] = (int16_t)ne;
            ne++;
            q[i] = (uint8_t)k++;
        }
        V[c] = pos[pi[0]];
        V[c].x = (float)(cx / m), V[c].y = (float)(cy / m), V[c].z = (float)(cz / m);
        F[c] = cf / m, B[c] = cb / m, D[c] = cd / m;
        for (int i = 0; i < m; i++) {
            tn[t++] = 3;
            ti[ni++] = (uint8_t)map[pi[i]], ti[ni++] = q[i], ti[ni++] = q[i == 0 ? m - 1 : i - 1];
            tn[t++] = 3;
            ti[ni++] = (uint8_t)c, ti[ni++] = q[i], ti[ni++] = q[i + 1 == m ? 0 : i + 1];
        }
    }
    if (!linear) return t == 0 || k == 0 ? CVR_OK : cvr__blend_cell(ctx, a, k, V, F, F, B, D, t, tn, ti, &a->primitives);
    a->primitives += prims;
    if (t == 0 || k == 0) return CVR_OK;
    for (int v = 0; v < k; v++) cvr__shade_integral(a, F[v], B[v], D[v], &V[v]);
    return cvr_raster_mesh(a->raster, k, V, t, tn, ti);
}
