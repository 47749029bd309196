/* raycast.c — the reference oracle's ray caster: boundary triangles binned per view, exact
 * entry tests, tet-to-tet walking through the conforming 6-tet split, TF-breakpoint splitting
 * and closed-form compositing (ray_integrate.c), threads by image rows. Ground truth for the
 * paper's methods (§3-§4); a perspective eye inside the grid is located (E1) and every ray starts
 * there (E2-E4). Omits trilinear cells. */
#include "cvr/raycast.h"
#include "core/ctx_internal.h"
#include "view/view_internal.h"
#include "ray_internal.h"
#include "ray_segments.h"
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

/* A boundary triangle: the face of tet `tet` (opposite slot `face`) of cell `cell`, vertices
 * ordered counter-clockwise seen from outside the grid (R4). */
typedef struct btri {
    size_t cell;
    size_t pt[3];
    uint8_t corner[3];
    uint8_t tet, face;
} btri;

struct cvr_raycaster {
    const cvr_grid *g;
    int ni, nj, nk;
    size_t ncells, npts;
    const double *xyz, *scalar;
    uint8_t *blank; /* per cell, NULL when the grid has no IBLANK */
    size_t off[8];  /* point offset of corner n from corner 0 */
    cvr__tet_tables tb;
    size_t nbt;
    btri *bt;
};

/* ---- the per-ray frame ---------------------------------------------------------------
 * R1 (Woop, Benthin & Wald 2013): kz = the axis of the largest |dir| (lowest on ties),
 * (kx, ky) = the next two cyclically, Sx = d[kx]/d[kz], Sy = d[ky]/d[kz], Sz = 1/d[kz]. A point
 * v maps to A = v - o, (A[kx] - Sx A[kz], A[ky] - Sy A[kz], Sz A[kz]); the ray becomes the z axis
 * and z is the distance along it. Each point's image is computed the same way wherever it is
 * used, so all predicates of one ray see one fixed planar point set. Orthographic views share
 * the shear: points are sheared once per view and the ray's sheared origin subtracted. */
typedef struct ray {
    int mode; /* 0: base is pre-sheared, subtract o; 1: base is world xyz, shear per ray */
    int kx, ky, kz;
    double Sx, Sy, Sz;
    double o[3];
    const double *base;
} ray;

static void shear_setup(ray *r, const double d[3])
{
    int kz = 0;
    if (fabs(d[1]) > fabs(d[kz])) kz = 1;
    if (fabs(d[2]) > fabs(d[kz])) kz = 2;
    r->kz = kz;
    r->kx = (kz + 1) % 3;
    r->ky = (kz + 2) % 3;
    r->Sx = d[r->kx] / d[kz];
    r->Sy = d[r->ky] / d[kz];
    r->Sz = 1.0 / d[kz];
}

static void shear_point(const ray *r, const double v[3], double out[3])
{
    out[0] = v[r->kx] - r->Sx * v[r->kz];
    out[1] = v[r->ky] - r->Sy * v[r->kz];
    out[2] = r->Sz * v[r->kz];
}

static inline void xform(const ray *r, size_t p, double out[3])
{
    const double *v = r->base + 3 * p;
    if (r->mode == 0) {
        out[0] = v[0] - r->o[0];
        out[1] = v[1] - r->o[1];
        out[2] = v[2] - r->o[2];
    } else {
        double a = v[r->kx] - r->o[r->kx], b = v[r->ky] - r->o[r->ky], c = v[r->kz] - r->o[r->kz];
        out[0] = a - r->Sx * c;
        out[1] = b - r->Sy * c;
        out[2] = r->Sz * c;
    }
}

/* ---- transfer function, pre-scaled: cvr__seg_tf (view/segment_internal.h) --------------- */
typedef cvr__seg_tf tfc;

typedef struct acc {
    cvr__seg_acc g; /* rgb, T, tmin, done, pieces: what the segment integral (R2) gathers */
    double tpos;    /* distance reached so far (R9) */
    uint64_t tets, entries, lost;
    double tclip;        /* E3: integration starts at this distance (-inf: wherever the walk is) */
    struct eyeloc *loc;  /* E1: point location instead of integration (NULL when rendering) */
    cvr__seg_sink *sink; /* M2: segments collected instead of integrated (NULL: integrate) */
} acc;

/* E1: where the origin of a ray lies: the tet `tet` of cell `cell` (conforming split) whose
 * segment along the locating ray holds t = 0; found 1 strictly inside (t_in < 0 < t_out), 2 on
 * its boundary (t_in <= 0 <= t_out, the first such), 0 outside the medium (outside the grid or in
 * a blanked cell: the walk never enters those). */
typedef struct eyeloc {
    int found;
    int tet;
    size_t cell;
} eyeloc;

/* R2: a tet segment from (t0, s0) to (t1, s1): the scalar is linear in distance; integrated by
 * the shared segment integral (G1-G3 and I5 of view/segment_integral.c: cut at the TF's points,
 * each piece in closed form; non-positive lengths contribute nothing), which the projection
 * methods' integral vertex rule uses too. */
static void segment(acc *a, const tfc *tf, double t0, double s0, double t1, double s1, size_t cell)
{
    if (a->sink) { /* M2 (ray_segments.h): collected for the multi-block oracle */
        cvr__seg_sink *k = a->sink;
        if (k->n == k->cap) {
            size_t nc = k->cap ? 2 * k->cap : 64;
            cvr__ray_seg *nv = realloc(k->v, nc * sizeof *nv);
            if (!nv) {
                k->nomem = 1;
                return;
            }
            k->v = nv, k->cap = nc;
        }
        k->v[k->n].t0 = t0, k->v[k->n].s0 = s0, k->v[k->n].t1 = t1, k->v[k->n].s1 = s1, k->v[k->n].cell = cell;
        k->n++;
        return;
    }
    cvr__seg_integrate(&a->g, tf, t1 - t0, s0, s1);
}

/* ---- walking ---------------------------------------------------------------------------- */

/* The face the ray is crossing: three vertices (corner numbers in the current cell, sheared
 * coordinates, scalars) and the edge determinants e[i] = orient(P[i], P[i+1]) that all have the
 * sign sg (the ray point lies inside). */
typedef struct face {
    uint8_t c[3];
    double P[3][3];
    double s[3];
    double e[3];
    int sg;
} face;

/* R3: the point where the ray crosses the face: barycentric weights w_i = orient of the
 * opposite edge (sign-corrected, negatives from rounding clamped to 0); t and the scalar are the
 * weighted means, so a face shared by two tets gives both the same values. */
static inline void face_point(const face *f, double *t, double *s)
{
    /* sg is +1 or -1 (never 0 on a crossed face): sg * e is e or -e exactly, signed zeros too */
    double w0 = f->e[1], w1 = f->e[2], w2 = f->e[0];
    if (f->sg < 0) w0 = -w0, w1 = -w1, w2 = -w2;
    if (!(w0 > 0.0)) w0 = 0.0;
    if (!(w1 > 0.0)) w1 = 0.0;
    if (!(w2 > 0.0)) w2 = 0.0;
    double sum = w0 + w1 + w2;
    if (!(sum > 0.0) || !isfinite(sum)) {
        w0 = w1 = w2 = 1.0;
        sum = 3.0;
    }
    *t = (w0 * f->P[0][2] + w1 * f->P[1][2] + w2 * f->P[2][2]) / sum;
    *s = (w0 * f->s[0] + w1 * f->s[1] + w2 * f->s[2]) / sum;
}

/* Walk from boundary triangle b, crossed with the edge determinants in f0, until the ray leaves
 * the grid through a boundary face. */
static void walk(const cvr_raycaster *rc, const ray *ray0, const tfc *tf, const btri *b, const face *f0, acc *a)
{
    /* local copies of the ray and the face: the walk's stores through a cannot alias them */
    const ray rl = *ray0, *r = &rl;
    face fl = *f0, *f = &fl;
    int ijk[3];
    size_t cell = b->cell;
    ijk[0] = (int)(cell % (size_t)(rc->ni - 1));
    ijk[1] = (int)((cell / (size_t)(rc->ni - 1)) % (size_t)(rc->nj - 1));
    ijk[2] = (int)(cell / ((size_t)(rc->ni - 1) * (size_t)(rc->nj - 1)));
    const int dims[3] = {rc->ni - 1, rc->nj - 1, rc->nk - 1};
    const size_t cstride[3] = {1, (size_t)(rc->ni - 1), (size_t)(rc->ni - 1) * (size_t)(rc->nj - 1)};
    const size_t pstride[3] = {1, (size_t)rc->ni, (size_t)rc->ni * (size_t)rc->nj};
    size_t base = (size_t)ijk[0] + pstride[1] * (size_t)ijk[1] + pstride[2] * (size_t)ijk[2];
    int t = b->tet, fin = b->face;
    double t_in, s_in;
    face_point(f, &t_in, &s_in);
    if (t_in < a->tpos) t_in = a->tpos;
    size_t guard = 6 * rc->ncells + 8;
    a->entries++;
    while (!a->g.done) {
        if (guard-- == 0) {
            a->lost++;
            return;
        }
        int apex = cvr__kuhn_tets[t][fin];
        size_t gid = base + rc->off[apex];
        double D[3];
        xform(r, gid, D);
        double sD = rc->scalar[gid];
        int sg = f->sg, keep0;
        double gv0 = 0.0, gv1 = 0.0, gv2 = 0.0;
        /* R5: the exit face is the one of (P0 P1 D), (P1 P2 D), (P2 P0 D) whose edges all have the
         * entry face's sign; with exact predicates exactly one qualifies (4 points in the plane:
         * the perturbed ray point lies in exactly two of their 4 triangles, or none). With
         * g_i = orient(P_i, D) the three are tried in that order: (P0 P1 D) when g1 == sg and
         * g0 == -sg, (P1 P2 D) when g2 == sg and g1 == -sg, (P2 P0 D) when g0 == sg and
         * g2 == -sg, else the ray is lost. g2 is taken first, then only the g_i that can still
         * decide: the dropped vertex is rarely the newest (P2), so two predicates mostly do. */
        int g2 = cvr__orient2(f->P[2][0], f->P[2][1], D[0], D[1], &gv2), g0, g1;
        if (g2 == sg) { /* (P2 P0 D) is out; (P1 P2 D) if g1 == -sg, else (P0 P1 D) if ... */
            g1 = cvr__orient2(f->P[1][0], f->P[1][1], D[0], D[1], &gv1);
            if (g1 == -sg) keep0 = 1;
            else if (g1 == sg && cvr__orient2(f->P[0][0], f->P[0][1], D[0], D[1], &gv0) == -sg) keep0 = 0;
            else keep0 = -1;
        } else if (g2 == -sg) { /* (P1 P2 D) is out; (P2 P0 D) if g0 == sg, else (P0 P1 D) if ... */
            g0 = cvr__orient2(f->P[0][0], f->P[0][1], D[0], D[1], &gv0);
            if (g0 == sg) keep0 = 2;
            else if (g0 == -sg && cvr__orient2(f->P[1][0], f->P[1][1], D[0], D[1], &gv1) == sg) keep0 = 0;
            else keep0 = -1;
        } else { /* g2 == 0: only (P0 P1 D) can qualify */
            g0 = cvr__orient2(f->P[0][0], f->P[0][1], D[0], D[1], &gv0);
            keep0 = g0 == -sg && cvr__orient2(f->P[1][0], f->P[1][1], D[0], D[1], &gv1) == sg ? 0 : -1;
        }
        if (keep0 < 0) {
            a->lost++;
            return;
        }
        /* The next entry face is (P_keep0, P_keep0+1, D) in that order, with edge determinants
         * (the kept edge's, orient(P_keep0+1, D), -orient(P_keep0, D)); written in place. */
        int dropped = (keep0 + 2) % 3;
        int fout = rc->tb.slot[t][f->c[dropped]];
        if (keep0 == 0) {
            f->e[1] = gv1, f->e[2] = -gv0;
        } else if (keep0 == 1) {
            memcpy(f->P[0], f->P[1], sizeof f->P[0]);
            memcpy(f->P[1], f->P[2], sizeof f->P[1]);
            f->c[0] = f->c[1], f->c[1] = f->c[2];
            f->s[0] = f->s[1], f->s[1] = f->s[2];
            f->e[0] = f->e[1], f->e[1] = gv2, f->e[2] = -gv1;
        } else {
            double P2[3];
            memcpy(P2, f->P[2], sizeof P2);
            memcpy(f->P[1], f->P[0], sizeof f->P[1]);
            memcpy(f->P[0], P2, sizeof f->P[0]);
            uint8_t c2 = f->c[2];
            f->c[1] = f->c[0], f->c[0] = c2;
            double s2 = f->s[2];
            f->s[1] = f->s[0], f->s[0] = s2;
            f->e[0] = f->e[2], f->e[1] = gv0, f->e[2] = -gv2;
        }
        memcpy(f->P[2], D, sizeof D);
        f->c[2] = (uint8_t)apex;
        f->s[2] = sD;
        double t_out, s_out;
        face_point(f, &t_out, &s_out);
        /* R9: distance never runs backwards along a ray. A face (nearly) containing the ray has
         * an ill-conditioned crossing point: it may land anywhere on the overlap, and out of
         * order. Each computed point (t, s) is still a point of the ray with its field value, so
         * a point behind the current one is dropped (the walk keeps (t_in, s_in)): lengths
         * telescope to the exact path and a linear field stays exact. */
        if (t_out < t_in) {
            t_out = t_in;
            s_out = s_in;
        }
        a->tpos = t_out;
        a->tets++;
        if (a->loc) { /* E1: locating, not integrating (tclip is +inf) */
            if (t_in < 0.0 && t_out > 0.0) {
                a->loc->found = 1, a->loc->cell = cell, a->loc->tet = t;
                a->g.done = 1;
                return;
            }
            if (!a->loc->found && t_in <= 0.0 && t_out >= 0.0) a->loc->found = 2, a->loc->cell = cell, a->loc->tet = t;
        }
        if (t_out > a->tclip) {
            double t0 = t_in, s0 = s_in;
            if (t0 < a->tclip) {
                /* E3: the segment that holds the ray's origin (t = tclip) is integrated from there,
                 * the scalar linear along it as in the tet; segments wholly before are only walked. */
                s0 = s_in + (s_out - s_in) * ((a->tclip - t_in) / (t_out - t_in));
                t0 = a->tclip;
            }
            segment(a, tf, t0, s0, t_out, s_out, cell);
        }
        t_in = t_out, s_in = s_out;
        cvr__tet_adj adj = rc->tb.adj[t][fout];
        if (adj.cell_face >= 0) {
            int ax = adj.cell_face >> 1, up = adj.cell_face & 1;
            if (up ? ijk[ax] + 1 >= dims[ax] : ijk[ax] == 0) return; /* left the grid */
            size_t nc = up ? cell + cstride[ax] : cell - cstride[ax];
            if (rc->blank && rc->blank[nc]) return;
            cell = nc;
            ijk[ax] += up ? 1 : -1;
            base = up ? base + pstride[ax] : base - pstride[ax];
            for (int i = 0; i < 3; i++) f->c[i] ^= (uint8_t)(1 << ax);
        }
        t = adj.tet;
        fin = adj.face;
    }
}

/* ---- boundary hits ---------------------------------------------------------------------- */
typedef struct hit {
    double t;
    size_t tri;
} hit;

/* Test boundary triangle b against the ray; on a hit fill f and return +1 entering, -1 leaving.
 * With entering_only a triangle the ray would leave through returns 0 as soon as the first edge's
 * sign tells (on a hit every edge has the sign of the area, which decides R6's direction). */
static inline int tri_test(const cvr_raycaster *rc, const ray *r, const btri *b, face *f, int entering_only)
{
    xform(r, b->pt[0], f->P[0]);
    xform(r, b->pt[1], f->P[1]);
    int s0 = cvr__orient2(f->P[0][0], f->P[0][1], f->P[1][0], f->P[1][1], &f->e[0]);
    if (s0 == 0) return 0;
    if (entering_only && (s0 > 0) == (r->Sz > 0)) return 0;
    xform(r, b->pt[2], f->P[2]);
    int s1 = cvr__orient2(f->P[1][0], f->P[1][1], f->P[2][0], f->P[2][1], &f->e[1]);
    if (s1 != s0) return 0;
    int s2 = cvr__orient2(f->P[2][0], f->P[2][1], f->P[0][0], f->P[0][1], &f->e[2]);
    if (s2 != s0) return 0;
    f->sg = s0;
    for (int i = 0; i < 3; i++) {
        f->c[i] = b->corner[i];
        f->s[i] = rc->scalar[b->pt[i]];
    }
    /* R6: the transformed normal's z is the sign of the 2-D area (s0); the shear has
     * determinant Sz, so the ray enters (normal against +z) when s0 * sign(Sz) < 0. */
    return (s0 > 0) == (r->Sz > 0) ? -1 : 1;
}

static int hit_cmp(const void *pa, const void *pb)
{
    const hit *a = pa, *b = pb;
    if (a->t < b->t) return -1;
    if (a->t > b->t) return 1;
    return a->tri < b->tri ? -1 : a->tri > b->tri;
}

/* E2: start a ray at the eye inside tet (cell, tet) of the view's point location. The ray crosses
 * two of the tet's four faces (exact predicates, the ray's own perturbation); the one behind the
 * eye (t < 0) is the entry face the walk starts from and the one ahead (t > 0) confirms that this
 * ray runs through the tet at t = 0; the walk integrates from t = 0 (E3). Anything else (the eye
 * on a face, edge or vertex as this ray sees it) returns 0: the ray takes E4's walk instead. */
static int eye_start(const cvr_raycaster *rc, const ray *r, const tfc *tf, const eyeloc *e, acc *a)
{
    size_t ni1 = (size_t)(rc->ni - 1), nj1 = (size_t)(rc->nj - 1);
    size_t ci = e->cell % ni1, cj = (e->cell / ni1) % nj1, ck = e->cell / (ni1 * nj1);
    size_t base = ci + (size_t)rc->ni * (cj + (size_t)rc->nj * ck);
    const uint8_t *tc = cvr__kuhn_tets[e->tet];
    double P[4][3];
    for (int v = 0; v < 4; v++) xform(r, base + rc->off[tc[v]], P[v]);
    face entry;
    int crossed = 0, fin = -1, ahead = 0;
    for (int fs = 0; fs < 4; fs++) {
        face f;
        int m = 0;
        for (int v = 0; v < 4; v++) {
            if (v == fs) continue;
            f.c[m] = tc[v];
            memcpy(f.P[m], P[v], sizeof f.P[m]);
            f.s[m] = rc->scalar[base + rc->off[tc[v]]];
            m++;
        }
        int s0 = cvr__orient2(f.P[0][0], f.P[0][1], f.P[1][0], f.P[1][1], &f.e[0]);
        if (s0 == 0) continue;
        if (cvr__orient2(f.P[1][0], f.P[1][1], f.P[2][0], f.P[2][1], &f.e[1]) != s0) continue;
        if (cvr__orient2(f.P[2][0], f.P[2][1], f.P[0][0], f.P[0][1], &f.e[2]) != s0) continue;
        f.sg = s0;
        double tf0, sf0;
        face_point(&f, &tf0, &sf0);
        crossed++;
        if (tf0 < 0.0 && fin < 0) {
            fin = fs;
            entry = f;
        } else if (tf0 > 0.0) {
            ahead = 1;
        }
    }
    if (crossed != 2 || fin < 0 || !ahead) return 0;
    btri b;
    memset(&b, 0, sizeof b);
    b.cell = e->cell;
    b.tet = (uint8_t)e->tet;
    b.face = (uint8_t)fin;
    a->tclip = 0.0;
    walk(rc, r, tf, &b, &entry, a);
    return 1;
}

/* How a ray gathers its boundary entries: CAST_ALL every entry (orthographic: the origin lies in
 * front of the whole grid), CAST_POSITIVE those at t > 0 (a perspective eye outside the grid's
 * box), CAST_ORIGIN (E4: the ray's origin inside the grid's box) the walk starts at the origin:
 * from the located eye tet (E2), then the re-entries at t > 0 of a nonconvex grid; or, when the
 * eye is not located strictly inside a tet (outside the medium, in a blanked cell, on a face or
 * edge) or E2 refuses the ray, every entry is walked, behind the origin too, and integrated from
 * t = 0 (E3) — the walk from the boundary locates the origin for that ray itself. */
enum { CAST_ALL = 0, CAST_POSITIVE = 1, CAST_ORIGIN = 2 };

/* Cast one ray: gather entering boundary hits from the candidate list (NULL = all), sort them
 * by t (then by triangle index: deterministic) and walk each in order.
 * R12: cbox (orthographic views only, the ray in mode 0; NULL otherwise) holds for candidate q
 * the box cbox[4q .. 4q+3] = min x, max x, min y, max y of the triangle's three pre-sheared points
 * (rule R1: base). The walk's points are P = fl(base - o), and fl(b - o) has the sign of b - o
 * exactly (a difference of doubles is 0 only when they are equal, gradual underflow), so when
 * o.x < min x every P.x is > 0 (o.x > max x: every P.x < 0; the same in y). A hit is a triangle
 * of nonzero area holding the perturbed ray point (eps, eps^2) (P1-P3) for every small eps > 0,
 * so min P.x <= eps and max P.x >= eps, min P.y <= eps^2 and max P.y >= eps^2: neither all P.x
 * (P.y) > 0 nor all < 0. So a boxed-out triangle is never a hit, and skipping it before tri_test
 * changes no hit, no order and no count: the same bytes. */
static void cast(const cvr_raycaster *rc, const ray *r, const tfc *tf, const uint32_t *cand, const double *cbox,
                 size_t ncand, int mode, const eyeloc *eye, hit *hits, acc *a)
{
    size_t nh = 0;
    face f;
    int positive_only = mode == CAST_POSITIVE;
    if (mode == CAST_ORIGIN) { /* E4 */
        if (eye && eye->found == 1 && eye_start(rc, r, tf, eye, a)) positive_only = 1;
        else a->tclip = 0.0;
    }
    const double ox = r->o[0], oy = r->o[1];
    for (size_t q = 0; q < ncand; q++) {
        if (cbox) {
            const double *bb = cbox + 4 * q;
            if (ox < bb[0] || ox > bb[1] || oy < bb[2] || oy > bb[3]) continue; /* R12 */
        }
        size_t ti = cand ? cand[q] : q;
        if (tri_test(rc, r, &rc->bt[ti], &f, 1) != 1) continue;
        double t, s;
        face_point(&f, &t, &s);
        if (positive_only && !(t > 0.0)) continue;
        hits[nh].t = t;
        hits[nh].tri = ti;
        nh++;
    }
    if (nh > 1) {
        /* insertion sort (lists are short) — same order as hit_cmp */
        for (size_t i = 1; i < nh; i++) {
            hit h = hits[i];
            size_t j = i;
            while (j > 0 && hit_cmp(&hits[j - 1], &h) > 0) {
                hits[j] = hits[j - 1];
                j--;
            }
            hits[j] = h;
        }
    }
    for (size_t i = 0; i < nh && !a->g.done; i++) {
        const btri *b = &rc->bt[hits[i].tri];
        tri_test(rc, r, b, &f, 0);
        walk(rc, r, tf, b, &f, a);
    }
}

static void acc_init(acc *a, double tmin)
{
    memset(a, 0, sizeof *a);
    cvr__seg_acc_init(&a->g, tmin);
    a->tpos = -INFINITY;
    a->tclip = -INFINITY;
    a->loc = NULL;
    a->sink = NULL;
}

/* E4: p inside the grid's bounding box, grown by 1e-9 of its diagonal (outside it no ray can
 * start in the medium). */
static int in_box(const cvr_raycaster *rc, const double p[3])
{
    double lo[3], hi[3];
    cvr_grid_bounds(rc->g, lo, hi);
    double d2 = 0.0;
    for (int k = 0; k < 3; k++) d2 += (hi[k] - lo[k]) * (hi[k] - lo[k]);
    double tol = 1e-9 * sqrt(d2);
    for (int k = 0; k < 3; k++)
        if (!(p[k] >= lo[k] - tol && p[k] <= hi[k] + tol)) return 0;
    return 1;
}

/* E1: point location by a walk from the boundary: the ray from p along dir is cast through every
 * boundary entry (behind p too) with the exact predicates, nothing integrated, until the tet
 * segment holding t = 0 is found (a nonconvex grid's later entries included; blanked cells are
 * never entered, so a point in one is outside). */
static cvr_status locate(cvr_ctx *ctx, const char *fn, const cvr_raycaster *rc, const double p[3], const double dir[3],
                         eyeloc *out)
{
    memset(out, 0, sizeof *out);
    double len = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    if (!(len > 0.0) || !isfinite(len)) return CVR_OK;
    double d[3] = {dir[0] / len, dir[1] / len, dir[2] / len};
    ray r;
    memset(&r, 0, sizeof r);
    r.mode = 1;
    r.base = rc->xyz;
    shear_setup(&r, d);
    memcpy(r.o, p, sizeof r.o);
    hit *hits = malloc((rc->nbt ? rc->nbt : 1) * sizeof *hits);
    if (!hits) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", fn);
    tfc t;
    memset(&t, 0, sizeof t);
    acc a;
    acc_init(&a, 0.0);
    a.tclip = INFINITY;
    a.loc = out;
    cast(rc, &r, &t, NULL, NULL, rc->nbt, CAST_ALL, NULL, hits, &a);
    free(hits);
    return CVR_OK;
}

/* R7: premultiplied result over the straight background: rgb = I + T bg.rgb bg.a,
 * alpha = (1 - T) + T bg.a. */
static void acc_finish(const acc *a, const double bg[4], double rgba[4])
{
    for (int c = 0; c < 3; c++) rgba[c] = a->g.rgb[c] + a->g.T * bg[c] * bg[3];
    rgba[3] = (1.0 - a->g.T) + a->g.T * bg[3];
}

/* ---- creation --------------------------------------------------------------------------- */

static void sub3(const double *a, const double *b, double *o)
{
    o[0] = a[0] - b[0], o[1] = a[1] - b[1], o[2] = a[2] - b[2];
}

cvr_status cvr_raycaster_create(cvr_ctx *ctx, const cvr_grid *g, cvr_raycaster **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "cvr_raycaster_create: out is NULL");
    *out = NULL;
    if (!g) return cvr__error(ctx, CVR_ERR_ARG, "cvr_raycaster_create: grid is NULL");
    cvr_raycaster *rc = calloc(1, sizeof *rc);
    if (!rc) return cvr__error(ctx, CVR_ERR_NOMEM, "cvr_raycaster_create: out of memory");
    rc->g = g;
    cvr_grid_dims(g, &rc->ni, &rc->nj, &rc->nk);
    rc->ncells = cvr_grid_num_cells(g);
    rc->npts = cvr_grid_num_points(g);
    rc->xyz = cvr_grid_xyz_const(g);
    rc->scalar = cvr_grid_scalar_const(g);
    for (size_t p = 0; p < 3 * rc->npts; p++)
        if (!(fabs(rc->xyz[p]) <= 1e100)) {
            double v = rc->xyz[p];
            free(rc);
            return cvr__error(ctx, CVR_ERR_UNSUPPORTED,
                              "%s: point %zu has coordinate %g, beyond the 1e100 the exact ray predicates allow",
                              cvr_grid_source(g), p / 3, v);
        }
    for (int n = 0; n < 8; n++)
        rc->off[n] = (size_t)(n & 1) + (size_t)rc->ni * ((size_t)((n >> 1) & 1) + (size_t)rc->nj * (size_t)((n >> 2) & 1));
    cvr__tet_tables_init(&rc->tb);
    if (cvr_grid_iblank(g) || cvr_grid_cell_hidden(g)) {
        rc->blank = malloc(rc->ncells);
        if (!rc->blank) {
            free(rc);
            return cvr__error(ctx, CVR_ERR_NOMEM, "cvr_raycaster_create: out of memory");
        }
        for (size_t c = 0; c < rc->ncells; c++) rc->blank[c] = (uint8_t)cvr_grid_cell_blanked(g, c);
    }
    /* Boundary triangles: tet faces on a cell face with no (unblanked) neighbour (as
     * cvr_grid_cell_neighbor tells, here from the cell's i, j, k), in cell order, then the cell
     * faces' order, then the (t, fs) order of the tet faces lying on each cell face. */
    int8_t on_face[6][24][2];
    int non[6] = {0, 0, 0, 0, 0, 0};
    for (int t = 0; t < 6; t++)
        for (int fs = 0; fs < 4; fs++) {
            int cf = rc->tb.adj[t][fs].cell_face;
            if (cf < 0) continue;
            on_face[cf][non[cf]][0] = (int8_t)t;
            on_face[cf][non[cf]][1] = (int8_t)fs;
            non[cf]++;
        }
    const int cdims[3] = {rc->ni - 1, rc->nj - 1, rc->nk - 1};
    const size_t cstride[3] = {1, (size_t)(rc->ni - 1), (size_t)(rc->ni - 1) * (size_t)(rc->nj - 1)};
    for (int pass = 0; pass < 2; pass++) {
        size_t nb = 0, c = 0;
        int ijk[3];
        for (ijk[2] = 0; ijk[2] < cdims[2]; ijk[2]++)
            for (ijk[1] = 0; ijk[1] < cdims[1]; ijk[1]++)
                for (ijk[0] = 0; ijk[0] < cdims[0]; ijk[0]++, c++) {
                    if (rc->blank && rc->blank[c]) continue;
                    size_t pts[8];
                    int have_pts = 0;
                    for (int cf = 0; cf < 6; cf++) {
                        int ax = cf >> 1, up = cf & 1;
                        if (up ? ijk[ax] < cdims[ax] - 1 : ijk[ax] > 0) {
                            size_t nc = up ? c + cstride[ax] : c - cstride[ax];
                            if (!(rc->blank && rc->blank[nc])) continue;
                        }
                        if (pass == 0) {
                            nb += (size_t)non[cf];
                            continue;
                        }
                        if (!have_pts) {
                            cvr_grid_cell_points(g, c, pts);
                            have_pts = 1;
                        }
                        for (int q2 = 0; q2 < non[cf]; q2++) {
                            int t = on_face[cf][q2][0], fs = on_face[cf][q2][1];
                            btri *b = &rc->bt[nb];
                            b->cell = c;
                            b->tet = (uint8_t)t;
                            b->face = (uint8_t)fs;
                            int m = 0;
                            for (int s = 0; s < 4; s++)
                                if (s != fs) b->corner[m++] = cvr__kuhn_tets[t][s];
                            /* R4: order the vertices counter-clockwise from outside: the normal
                             * must point along the cell's outward axis (face centroid minus the
                             * opposite face's centroid). */
                            int B = 1 << ax;
                            double ref[3] = {0, 0, 0};
                            for (int q = 0; q < 8; q++) {
                                const double *v = rc->xyz + 3 * pts[q];
                                double sgn = ((q & B) != 0) == ((cf & 1) != 0) ? 1.0 : -1.0;
                                for (int d = 0; d < 3; d++) ref[d] += sgn * v[d];
                            }
                            const double *p0 = rc->xyz + 3 * pts[b->corner[0]];
                            const double *p1 = rc->xyz + 3 * pts[b->corner[1]];
                            const double *p2 = rc->xyz + 3 * pts[b->corner[2]];
                            double u[3], v[3];
                            sub3(p1, p0, u);
                            sub3(p2, p0, v);
                            double nrm[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
                            if (nrm[0] * ref[0] + nrm[1] * ref[1] + nrm[2] * ref[2] < 0.0) {
                                uint8_t tmp = b->corner[1];
                                b->corner[1] = b->corner[2];
                                b->corner[2] = tmp;
                            }
                            for (int i = 0; i < 3; i++) b->pt[i] = pts[b->corner[i]];
                            nb++;
                        }
                    }
                }
        if (pass == 0) {
            /* max_view_bytes: the boundary triangles and the blank flags */
            cvr_status ls = cvr__limit(ctx, CVR__LIM_VIEW_BYTES,
                                       cvr__mul_sat(nb, sizeof *rc->bt) + (rc->blank ? rc->ncells : 0),
                                       "cvr_raycaster_create");
            if (ls != CVR_OK) {
                cvr_raycaster_destroy(rc);
                return ls;
            }
            rc->nbt = nb;
            rc->bt = malloc((nb ? nb : 1) * sizeof *rc->bt);
            if (!rc->bt) {
                cvr_raycaster_destroy(rc);
                return cvr__error(ctx, CVR_ERR_NOMEM, "cvr_raycaster_create: out of memory for %zu boundary triangles", nb);
            }
        }
    }
    *out = rc;
    return CVR_OK;
}

void cvr_raycaster_destroy(cvr_raycaster *rc)
{
    if (!rc) return;
    free(rc->blank);
    free(rc->bt);
    free(rc);
}

size_t cvr_raycaster_num_boundary_tris(const cvr_raycaster *rc) { return rc ? rc->nbt : 0; }

cvr_status cvr_raycaster_locate(cvr_ctx *ctx, const cvr_raycaster *rc, const double p[3], ptrdiff_t *cell)
{
    static const char fn[] = "cvr_raycaster_locate";
    if (!rc || !p || !cell) return cvr__error(ctx, CVR_ERR_ARG, "%s: NULL argument", fn);
    *cell = -1;
    if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]))
        return cvr__error(ctx, CVR_ERR_ARG, "%s: the point must be finite", fn);
    if (!in_box(rc, p)) return CVR_OK;
    /* E1 along a fixed direction off the grid axes (any direction gives the same cell for a
     * point strictly inside one) */
    const double dir[3] = {0.48, 0.6, 0.64};
    eyeloc e;
    cvr_status st = locate(ctx, fn, rc, p, dir, &e);
    if (st) return st;
    if (e.found) *cell = (ptrdiff_t)e.cell;
    return CVR_OK;
}

/* O1: extinction and colour after scaling must stay far from overflow, so that differences and
 * sums of them along a ray are finite: |opacity·scale/u| and |colour·intensity| <= 1e150. */
static cvr_status check_tf_scale(cvr_ctx *ctx, const char *fn, const tfc *t)
{
    const double lim = 1e150;
    if (!(fabs(t->inv_u) <= lim) || !(fabs(t->gain) <= lim))
        return cvr__error(ctx, CVR_ERR_ARG, "%s: opacity / unit distance (%g) or intensity (%g) too large", fn, t->inv_u,
                          t->gain);
    for (int i = 0; i < t->n; i++) {
        const cvr_tf_point *q = &t->p[i];
        double cmax = fmax(fmax(q->r, q->g), q->b);
        if (!(q->opacity * t->inv_u <= lim) || !(cmax * t->gain <= lim))
            return cvr__error(ctx, CVR_ERR_ARG,
                              "%s: transfer function point %d scaled out of range (opacity %g x %g, colour %g x %g)", fn,
                              i, q->opacity, t->inv_u, cmax, t->gain);
    }
    return CVR_OK;
}

static cvr_status check_opts(cvr_ctx *ctx, const char *fn, const cvr_raycast_opts *o)
{
    if (!isfinite(o->unit_distance))
        return cvr__error(ctx, CVR_ERR_ARG, "%s: unit distance must be finite (<= 0 for the default), got %g", fn,
                          o->unit_distance);
    if (!(o->intensity >= 0.0) || !isfinite(o->intensity) || !(o->opacity >= 0.0) || !isfinite(o->opacity))
        return cvr__error(ctx, CVR_ERR_ARG, "%s: intensity and opacity scales must be finite and >= 0, got %g, %g", fn,
                          o->intensity, o->opacity);
    if (o->supersample < 1 || o->supersample > 16)
        return cvr__error(ctx, CVR_ERR_ARG, "%s: supersample must be in 1..16, got %d", fn, o->supersample);
    if (o->threads < 0 || o->threads > 256)
        return cvr__error(ctx, CVR_ERR_ARG, "%s: threads must be in 0..256, got %d", fn, o->threads);
    for (int c = 0; c < 4; c++)
        if (!(o->background[c] >= 0.0 && o->background[c] <= 1.0))
            return cvr__error(ctx, CVR_ERR_ARG, "%s: background component %d must be in [0, 1], got %g", fn, c,
                              o->background[c]);
    if (!(o->min_transmittance >= 0.0 && o->min_transmittance < 1.0))
        return cvr__error(ctx, CVR_ERR_ARG, "%s: min_transmittance must be in [0, 1), got %g", fn, o->min_transmittance);
    return CVR_OK;
}

/* M2: the oracle's option and transfer-function checks, for the multi-block oracle */
cvr_status cvr__raycast_check_opts(cvr_ctx *ctx, const char *fn, const cvr_raycast_opts *o)
{
    return check_opts(ctx, fn, o);
}
cvr_status cvr__raycast_check_tf(cvr_ctx *ctx, const char *fn, const cvr__seg_tf *t) { return check_tf_scale(ctx, fn, t); }

/* R10: unit distance <= 0 means the grid's bounding-box diagonal / 8 (1 for an empty box). */
static double unit_distance(const cvr_raycaster *rc, double u)
{
    if (u > 0.0) return u;
    double lo[3], hi[3];
    cvr_grid_bounds(rc->g, lo, hi);
    double d = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
    return d > 0.0 ? d / 8.0 : 1.0;
}

static void stats_add(cvr_raycast_stats *s, const acc *a)
{
    s->rays++;
    if (a->entries) s->rays_hit++;
    s->entries += a->entries;
    s->tets += a->tets;
    s->pieces += a->g.pieces;
    s->lost += a->lost;
}

cvr_status cvr_raycaster_trace(cvr_ctx *ctx, const cvr_raycaster *rc, const cvr_tf *tf, const cvr_raycast_opts *opts,
                               const double origin[3], const double dir[3], double rgba[4], cvr_raycast_stats *stats)
{
    static const char fn[] = "cvr_raycaster_trace";
    if (!rc || !tf || !origin || !dir || !rgba) return cvr__error(ctx, CVR_ERR_ARG, "%s: NULL argument", fn);
    cvr_raycast_opts o = CVR_RAYCAST_OPTS_INIT;
    if (opts) o = *opts;
    cvr_status st = check_opts(ctx, fn, &o);
    if (st) return st;
    double len = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    if (!(len > 0.0) || !isfinite(len) || !isfinite(origin[0]) || !isfinite(origin[1]) || !isfinite(origin[2]))
        return cvr__error(ctx, CVR_ERR_ARG, "%s: the ray needs a finite origin and a nonzero finite direction", fn);
    double d[3] = {dir[0] / len, dir[1] / len, dir[2] / len};
    ray r;
    r.mode = 1;
    r.base = rc->xyz;
    shear_setup(&r, d);
    memcpy(r.o, origin, sizeof r.o);
    tfc t = {(int)cvr_tf_num_points(tf), cvr_tf_points_abs(tf), o.opacity / unit_distance(rc, o.unit_distance), o.intensity};
    cvr_status ts = check_tf_scale(ctx, fn, &t);
    if (ts != CVR_OK) return ts;
    hit *hits = malloc((rc->nbt ? rc->nbt : 1) * sizeof *hits);
    if (!hits) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", fn);
    acc a;
    acc_init(&a, o.min_transmittance);
    /* E4: an origin inside the grid's box integrates from t = 0, every entry walked */
    cast(rc, &r, &t, NULL, NULL, rc->nbt, in_box(rc, origin) ? CAST_ORIGIN : CAST_POSITIVE, NULL, hits, &a);
    free(hits);
    acc_finish(&a, o.background, rgba);
    if (stats) {
        memset(stats, 0, sizeof *stats);
        stats_add(stats, &a);
    }
    return CVR_OK;
}

/* ---- M2: the walk as a segment source (ray_segments.h, the multi-block oracle) ----------------
 * The ray is set up as cvr_raycaster_trace sets it up (world points, the shear per ray) and cast
 * in the mode given, without a located eye (CAST_ORIGIN walks every entry from t = 0); the
 * segments the walk would integrate (after E3's clipping) are appended to the sink. */
size_t cvr__raycaster_scratch_bytes(size_t ncand) { return (ncand ? ncand : 1) * sizeof(hit); }

void cvr__raycaster_segments(const cvr_raycaster *rc, const double o[3], const double d[3], int mode,
                             const uint32_t *cand, size_t ncand, void *scratch, cvr__seg_sink *sink,
                             cvr__walk_counts *wc)
{
    ray r;
    memset(&r, 0, sizeof r);
    r.mode = 1;
    r.base = rc->xyz;
    shear_setup(&r, d);
    memcpy(r.o, o, sizeof r.o);
    tfc t;
    memset(&t, 0, sizeof t);
    acc a;
    acc_init(&a, 0.0);
    a.sink = sink;
    cast(rc, &r, &t, cand, NULL, cand ? ncand : rc->nbt, mode, NULL, scratch, &a);
    wc->entries += a.entries, wc->tets += a.tets, wc->lost += a.lost;
}

void cvr__raycaster_tri_points(const cvr_raycaster *rc, size_t t, size_t pts[3])
{
    for (int i = 0; i < 3; i++) pts[i] = rc->bt[t].pt[i];
}

const cvr_grid *cvr__raycaster_grid(const cvr_raycaster *rc) { return rc->g; }

/* ---- rendering: per-view binning and threads ---------------------------------------------- */
#define TILE 8

typedef struct job {
    const cvr_raycaster *rc;
    const cvr_camera *cam;
    const cvr_raycast_opts *o;
    tfc tf;
    ray view; /* mode 0: the shared shear and base; mode 1: base only */
    int ntx, nty;
    size_t *tile_start; /* ntx*nty + 1 */
    uint32_t *tile_tris;
    double *tile_box; /* R12: orthographic: 4 doubles per tile_tris entry, its triangle's sheared box */
    size_t max_tile;
    int cast_mode; /* CAST_ALL, CAST_POSITIVE or CAST_ORIGIN (E4) */
    eyeloc eye;    /* E1: the perspective eye's tet when cast_mode is CAST_ORIGIN */
    cvr_image *img;
    double *f64; /* R11: the double image (cvr_raycaster_render_f64) instead of img's floats */
    pthread_mutex_t mu;
    int next_row, rows_done;
    cvr_raycast_stats stats;
    int nomem;
    uint64_t view_bytes; /* the per-view arrays before the tile lists (max_view_bytes) */
} job;

static void render_row(job *jb, int jw, hit *hits, cvr_raycast_stats *st)
{
    const cvr_camera *cam = jb->cam;
    int n = jb->o->supersample, W = cam->width, H = cam->height;
    size_t row0 = (size_t)(H - 1 - jw) * (size_t)W * 4;
    double inv = 1.0 / ((double)n * n);
    for (int i = 0; i < W; i++) {
        double sum[4] = {0, 0, 0, 0};
        for (int sy = 0; sy < n; sy++)
            for (int sx = 0; sx < n; sx++) {
                double x = i + (sx + 0.5) / n, y = jw + (sy + 0.5) / n;
                double o[3], d[3];
                cvr_camera_ray(cam, x, y, o, d);
                ray r = jb->view;
                if (r.mode == 0) shear_point(&r, o, r.o);
                else {
                    shear_setup(&r, d);
                    memcpy(r.o, o, sizeof r.o);
                }
                int tx = i / TILE, ty = jw / TILE;
                size_t tidx = (size_t)ty * (size_t)jb->ntx + (size_t)tx;
                acc a;
                acc_init(&a, jb->o->min_transmittance);
                cast(jb->rc, &r, &jb->tf, jb->tile_tris + jb->tile_start[tidx],
                     jb->tile_box ? jb->tile_box + 4 * jb->tile_start[tidx] : NULL,
                     jb->tile_start[tidx + 1] - jb->tile_start[tidx], jb->cast_mode, &jb->eye, hits, &a);
                double px[4];
                acc_finish(&a, jb->o->background, px);
                for (int c = 0; c < 4; c++) sum[c] += px[c];
                stats_add(st, &a);
            }
        /* R11: the float image is the double one rounded once, so the two agree exactly */
        for (int c = 0; c < 4; c++) {
            if (jb->f64) jb->f64[row0 + 4 * (size_t)i + (size_t)c] = sum[c] * inv;
            else jb->img->f32[row0 + 4 * (size_t)i + (size_t)c] = (float)(sum[c] * inv);
        }
    }
}

static void *worker(void *arg)
{
    job *jb = arg;
    cvr_raycast_stats st;
    memset(&st, 0, sizeof st);
    hit *hits = malloc((jb->max_tile ? jb->max_tile : 1) * sizeof *hits);
    if (!hits) {
        pthread_mutex_lock(&jb->mu);
        jb->nomem = 1;
        pthread_mutex_unlock(&jb->mu);
        return NULL;
    }
    for (;;) {
        pthread_mutex_lock(&jb->mu);
        int row = jb->nomem ? jb->cam->height : jb->next_row++;
        pthread_mutex_unlock(&jb->mu);
        if (row >= jb->cam->height) break;
        render_row(jb, row, hits, &st);
        pthread_mutex_lock(&jb->mu);
        jb->rows_done++;
        if (jb->o->progress) jb->o->progress(jb->o->progress_user, jb->rows_done, jb->cam->height);
        pthread_mutex_unlock(&jb->mu);
    }
    free(hits);
    pthread_mutex_lock(&jb->mu);
    jb->stats.rays += st.rays;
    jb->stats.rays_hit += st.rays_hit;
    jb->stats.entries += st.entries;
    jb->stats.tets += st.tets;
    jb->stats.pieces += st.pieces;
    jb->stats.lost += st.lost;
    pthread_mutex_unlock(&jb->mu);
    return NULL;
}

/* R8: boundary triangles are binned into TILE x TILE pixel tiles by the bounding box of their
 * projected vertices grown by one pixel (conservative: the exact test decides); a triangle
 * with a vertex at or behind the eye plane (perspective) goes into every tile. */
static cvr_status bin_tris(cvr_ctx *ctx, job *jb)
{
    const cvr_raycaster *rc = jb->rc;
    const cvr_camera *cam = jb->cam;
    size_t nt = (size_t)jb->ntx * (size_t)jb->nty;
    jb->tile_start = calloc(nt + 1, sizeof *jb->tile_start);
    if (!jb->tile_start) return cvr__error(ctx, CVR_ERR_NOMEM, "cvr_raycaster_render: out of memory for tiles");
    int *box = malloc((rc->nbt ? rc->nbt : 1) * 4 * sizeof *box);
    if (!box) return cvr__error(ctx, CVR_ERR_NOMEM, "cvr_raycaster_render: out of memory for tiles");
    for (size_t b = 0; b < rc->nbt; b++) {
        double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
        int all = 0;
        for (int i = 0; i < 3; i++) {
            double w[3];
            cvr_camera_project(cam, rc->xyz + 3 * rc->bt[b].pt[i], w);
            if (cam->perspective && !(w[2] < 0.0)) all = 1;
            for (int a = 0; a < 2; a++) {
                if (w[a] < lo[a]) lo[a] = w[a];
                if (w[a] > hi[a]) hi[a] = w[a];
            }
        }
        int *bx = box + 4 * b;
        if (all || !isfinite(lo[0]) || !isfinite(lo[1]) || !isfinite(hi[0]) || !isfinite(hi[1])) {
            bx[0] = 0, bx[1] = 0, bx[2] = jb->ntx - 1, bx[3] = jb->nty - 1;
        } else {
            double x0 = floor(lo[0] - 1.0), y0 = floor(lo[1] - 1.0), x1 = floor(hi[0] + 1.0), y1 = floor(hi[1] + 1.0);
            if (x1 < 0 || y1 < 0 || x0 >= cam->width || y0 >= cam->height) {
                bx[0] = 1, bx[2] = 0; /* empty */
                bx[1] = 1, bx[3] = 0;
                continue;
            }
            if (x0 < 0) x0 = 0;
            if (y0 < 0) y0 = 0;
            if (x1 > cam->width - 1) x1 = cam->width - 1;
            if (y1 > cam->height - 1) y1 = cam->height - 1;
            bx[0] = (int)x0 / TILE, bx[1] = (int)y0 / TILE, bx[2] = (int)x1 / TILE, bx[3] = (int)y1 / TILE;
        }
        for (int ty = bx[1]; ty <= bx[3]; ty++)
            for (int tx = bx[0]; tx <= bx[2]; tx++) jb->tile_start[(size_t)ty * jb->ntx + tx + 1]++;
    }
    for (size_t t = 0; t < nt; t++) {
        if (jb->tile_start[t + 1] > jb->max_tile) jb->max_tile = jb->tile_start[t + 1];
        jb->tile_start[t + 1] += jb->tile_start[t];
    }
    int boxed = jb->view.mode == 0; /* R12: orthographic: the sheared boxes beside the lists */
    cvr_status ls = cvr__limit(ctx, CVR__LIM_VIEW_BYTES,
                               jb->view_bytes + cvr__mul_sat(jb->tile_start[nt], sizeof *jb->tile_tris) +
                                   (boxed ? cvr__mul_sat(jb->tile_start[nt], 4 * sizeof(double)) : 0) +
                                   cvr__mul_sat(nt, sizeof(size_t)),
                               "cvr_raycaster_render");
    if (ls != CVR_OK) {
        free(box);
        return ls;
    }
    jb->tile_tris = malloc((jb->tile_start[nt] ? jb->tile_start[nt] : 1) * sizeof *jb->tile_tris);
    if (boxed) jb->tile_box = malloc((jb->tile_start[nt] ? jb->tile_start[nt] : 1) * 4 * sizeof *jb->tile_box);
    size_t *fill = malloc(nt * sizeof *fill);
    if (!jb->tile_tris || !fill || (boxed && !jb->tile_box)) {
        free(box);
        free(fill);
        return cvr__error(ctx, CVR_ERR_NOMEM, "cvr_raycaster_render: out of memory for tile lists");
    }
    memcpy(fill, jb->tile_start, nt * sizeof *fill);
    for (size_t b = 0; b < rc->nbt; b++) {
        const int *bx = box + 4 * b;
        double bb[4] = {0, 0, 0, 0};
        if (boxed && bx[0] <= bx[2] && bx[1] <= bx[3]) { /* R12: min x, max x, min y, max y, sheared */
            const double *v = jb->view.base + 3 * rc->bt[b].pt[0];
            bb[0] = bb[1] = v[0], bb[2] = bb[3] = v[1];
            for (int i = 1; i < 3; i++) {
                v = jb->view.base + 3 * rc->bt[b].pt[i];
                bb[0] = fmin(bb[0], v[0]), bb[1] = fmax(bb[1], v[0]);
                bb[2] = fmin(bb[2], v[1]), bb[3] = fmax(bb[3], v[1]);
            }
        }
        for (int ty = bx[1]; ty <= bx[3]; ty++)
            for (int tx = bx[0]; tx <= bx[2]; tx++) {
                size_t k = fill[(size_t)ty * jb->ntx + tx]++;
                jb->tile_tris[k] = (uint32_t)b;
                if (boxed) memcpy(jb->tile_box + 4 * k, bb, sizeof bb);
            }
    }
    free(fill);
    free(box);
    return CVR_OK;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* R11: one renderer for both outputs: `out` allocated as an f32 image, or (out NULL) the caller's
 * f64[0 .. f64_len) of doubles, width*height*4, top row first. */
static cvr_status render_any(cvr_ctx *ctx, const char *fn, const cvr_raycaster *rc, const cvr_tf *tf,
                             const cvr_camera *cam, const cvr_raycast_opts *opts, cvr_image *out, double *f64,
                             size_t f64_len, cvr_raycast_stats *stats)
{
    if (!rc || !tf || !cam || (!out && !f64)) return cvr__error(ctx, CVR_ERR_ARG, "%s: NULL argument", fn);
    cvr_raycast_opts o = CVR_RAYCAST_OPTS_INIT;
    if (opts) o = *opts;
    cvr_status st = check_opts(ctx, fn, &o);
    if (st) return st;
    /* SC1-SC2 (src/view/scalar_check.c): no scalar, or a normalized TF over a constant scalar. */
    if ((st = cvr__check_scalar_tf(ctx, rc->g, tf, fn)) != CVR_OK) return st;
    if (cam->width < 1 || cam->height < 1 || cam->width > 16384 || cam->height > 16384)
        return cvr__error(ctx, CVR_ERR_ARG, "%s: camera size %dx%d outside 1..16384", fn, cam->width, cam->height);
    if (rc->nbt > UINT32_MAX) return cvr__error(ctx, CVR_ERR_UNSUPPORTED, "%s: more than 2^32 boundary triangles", fn);
    if ((st = cvr__limit(ctx, CVR__LIM_PIXELS, (uint64_t)cam->width * (uint64_t)cam->height, fn)) != CVR_OK) return st;
    if (!out && f64_len / 4 < (size_t)cam->width * (size_t)cam->height)
        return cvr__error(ctx, CVR_ERR_ARG, "%s: the buffer holds %zu doubles, a %dx%d RGBA image needs %zu", fn, f64_len,
                          cam->width, cam->height, (size_t)cam->width * (size_t)cam->height * 4);
    double t0 = now_s();
    job jb;
    memset(&jb, 0, sizeof jb);
    jb.rc = rc, jb.cam = cam, jb.o = &o, jb.img = out, jb.f64 = out ? NULL : f64;
    jb.tf.n = (int)cvr_tf_num_points(tf);
    jb.tf.p = cvr_tf_points_abs(tf);
    jb.tf.inv_u = o.opacity / unit_distance(rc, o.unit_distance);
    jb.tf.gain = o.intensity;
    cvr_status ts = check_tf_scale(ctx, fn, &jb.tf);
    if (ts != CVR_OK) return ts;
    jb.ntx = (cam->width + TILE - 1) / TILE;
    jb.nty = (cam->height + TILE - 1) / TILE;
    /* max_view_bytes: the sheared points (orthographic), the tiles' starts, the triangles' boxes */
    jb.view_bytes = (cam->perspective ? 0 : cvr__mul_sat(rc->npts, 3 * sizeof(double))) +
                    cvr__mul_sat((uint64_t)jb.ntx * (uint64_t)jb.nty + 1, sizeof *jb.tile_start) +
                    cvr__mul_sat(rc->nbt, 4 * sizeof(int));
    if ((st = cvr__limit(ctx, CVR__LIM_VIEW_BYTES, jb.view_bytes, fn)) != CVR_OK) return st;
    /* E1, E4: a perspective eye inside the grid's box is located once per view, by the walk along
     * the viewing axis; then every ray starts at the eye. The other views are cast as before. */
    jb.cast_mode = cam->perspective ? CAST_POSITIVE : CAST_ALL;
    if (cam->perspective && in_box(rc, cam->eye)) {
        double axis[3] = {-cam->back[0], -cam->back[1], -cam->back[2]};
        jb.cast_mode = CAST_ORIGIN;
        if ((st = locate(ctx, fn, rc, cam->eye, axis, &jb.eye)) != CVR_OK) return st;
    }
    double *sheared = NULL;
    if (!cam->perspective) {
        double o0[3], d0[3];
        cvr_camera_ray(cam, 0.5, 0.5, o0, d0);
        jb.view.mode = 0;
        shear_setup(&jb.view, d0);
        sheared = malloc((rc->npts ? rc->npts : 1) * 3 * sizeof *sheared);
        if (!sheared) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", fn);
        for (size_t p = 0; p < rc->npts; p++) shear_point(&jb.view, rc->xyz + 3 * p, sheared + 3 * p);
        jb.view.base = sheared;
    } else {
        jb.view.mode = 1;
        jb.view.base = rc->xyz;
    }
    st = bin_tris(ctx, &jb);
    if (!st && out) st = cvr_image_alloc(ctx, out, cam->width, cam->height, CVR_PIXEL_F32);
    if (st) {
        free(sheared);
        free(jb.tile_start);
        free(jb.tile_tris);
        free(jb.tile_box);
        return st;
    }
    int nth = o.threads;
    if (nth == 0) {
        long c = sysconf(_SC_NPROCESSORS_ONLN);
        nth = c < 1 ? 1 : c > 256 ? 256 : (int)c;
    }
    if (nth > cam->height) nth = cam->height;
    if (pthread_mutex_init(&jb.mu, NULL) != 0) {
        free(sheared);
        free(jb.tile_start);
        free(jb.tile_tris);
        free(jb.tile_box);
        if (out) cvr_image_free(out);
        return cvr__error(ctx, CVR_ERR_NOMEM, "%s: cannot create a mutex", fn);
    }
    pthread_t th[256];
    int started = 0;
    for (int i = 1; i < nth; i++) {
        if (pthread_create(&th[started], NULL, worker, &jb) != 0) break;
        started++;
    }
    worker(&jb);
    for (int i = 0; i < started; i++) pthread_join(th[i], NULL);
    pthread_mutex_destroy(&jb.mu);
    free(sheared);
    free(jb.tile_start);
    free(jb.tile_tris);
    free(jb.tile_box);
    if (jb.nomem || jb.rows_done != cam->height) {
        if (out) cvr_image_free(out);
        return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory in a worker thread", fn);
    }
    if (stats) {
        *stats = jb.stats;
        stats->seconds = now_s() - t0;
    }
    return CVR_OK;
}

cvr_status cvr_raycaster_render(cvr_ctx *ctx, const cvr_raycaster *rc, const cvr_tf *tf, const cvr_camera *cam,
                                const cvr_raycast_opts *opts, cvr_image *out, cvr_raycast_stats *stats)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "cvr_raycaster_render: NULL argument");
    return render_any(ctx, "cvr_raycaster_render", rc, tf, cam, opts, out, NULL, 0, stats);
}

cvr_status cvr_raycaster_render_f64(cvr_ctx *ctx, const cvr_raycaster *rc, const cvr_tf *tf, const cvr_camera *cam,
                                    const cvr_raycast_opts *opts, double *out, size_t out_len,
                                    cvr_raycast_stats *stats)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "cvr_raycaster_render_f64: NULL argument");
    return render_any(ctx, "cvr_raycaster_render_f64", rc, tf, cam, opts, NULL, out, out_len, stats);
}

cvr_status cvr_raycast_render_f64(cvr_ctx *ctx, const cvr_grid *g, const cvr_tf *tf, const cvr_camera *cam,
                                  const cvr_raycast_opts *opts, double *out, size_t out_len, cvr_raycast_stats *stats)
{
    cvr_raycaster *rc = NULL;
    cvr_status st = cvr_raycaster_create(ctx, g, &rc);
    if (st) return st;
    st = cvr_raycaster_render_f64(ctx, rc, tf, cam, opts, out, out_len, stats);
    cvr_raycaster_destroy(rc);
    return st;
}

cvr_status cvr_raycast_render(cvr_ctx *ctx, const cvr_grid *g, const cvr_tf *tf, const cvr_camera *cam,
                              const cvr_raycast_opts *opts, cvr_image *out, cvr_raycast_stats *stats)
{
    cvr_raycaster *rc = NULL;
    cvr_status st = cvr_raycaster_create(ctx, g, &rc);
    if (st) return st;
    st = cvr_raycaster_render(ctx, rc, tf, cam, opts, out, stats);
    cvr_raycaster_destroy(rc);
    return st;
}
