/* method_shared.c — what every projection method shares, below the methods and above the
 * raster: the load-time cell table and face corners, the per-view projection of the grid's points
 * with the perspective near plane (P1, F10), the screen space of the section 2.4 geometry (rules
 * I1-I3; incoherent and tetra), the method instance and its one block of arrays (MS1), the
 * per-view loops, serial and in threaded slices (MS2, MS3). The renderer (renderer.c) drives the
 * methods; nothing here calls a method or the renderer (except the per-cell callback it is given). */
#include "method_internal.h"
#include "core/ctx_internal.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <pthread.h>
#include <unistd.h>

const int cvr__face_corner[6][4] = {
    {0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6},
};

cvr_status cvr__cell_table_build(cvr_ctx *ctx, const cvr_grid *g, cvr__cell_table *t)
{
    memset(t, 0, sizeof *t);
    size_t nc = g->ncells;
    if (g->npts > UINT32_MAX) return cvr__error(ctx, CVR_ERR_DIMS, "renderer: %zu points exceed 2^32", g->npts);
    t->ncells = nc;
    t->base = malloc((nc ? nc : 1) * sizeof *t->base);
    t->flags = malloc(nc ? nc : 1);
    if (!t->base || !t->flags) {
        cvr__cell_table_free(t);
        return cvr__error(ctx, CVR_ERR_NOMEM, "renderer: out of memory for the cell table (%zu cells)", nc);
    }
    size_t ni = (size_t)g->ni, nij = (size_t)g->ni * (size_t)g->nj;
    for (int n = 0; n < 8; n++)
        t->corner_off[n] = (size_t)(n & 1) + ni * (size_t)((n >> 1) & 1) + nij * (size_t)((n >> 2) & 1);
    size_t c = 0;
    for (int k = 0; k < g->nk - 1; k++)
        for (int j = 0; j < g->nj - 1; j++)
            for (int i = 0; i < g->ni - 1; i++, c++) {
                t->base[c] = (uint32_t)cvr__grid_pt(g, i, j, k);
                uint8_t f = 0;
                if (i == g->ni - 2) f |= CVR__CF_LAST_I;
                if (j == g->nj - 2) f |= CVR__CF_LAST_J;
                if (k == g->nk - 2) f |= CVR__CF_LAST_K;
                /* H1: handedness from the signed volume; zero-volume cells count as right-handed. */
                if (cvr_grid_cell_volume(g, c) < 0.0) f |= CVR__CF_LEFT;
                t->flags[c] = f;
            }
    return CVR_OK;
}

void cvr__cell_table_free(cvr__cell_table *t)
{
    if (!t) return;
    free(t->base);
    free(t->flags);
    memset(t, 0, sizeof *t);
}

double cvr__camera_near(const cvr_camera *cam)
{
    if (!cam->perspective) return 0.0;
    double d2 = 0.0;
    for (int a = 0; a < 3; a++) d2 += (cam->eye[a] - cam->center[a]) * (cam->eye[a] - cam->center[a]);
    /* P1: perspective near distance = 1e-3 of the eye–centre distance. */
    return 1e-3 * sqrt(d2);
}

void cvr__project_points(const cvr_camera *cam, const double *xyz, size_t npts, double *win_d,
                         float *win_f, uint8_t *front)
{
    double nearz = -cvr__camera_near(cam);
    for (size_t p = 0; p < npts; p++) {
        double w[3];
        cvr_camera_project(cam, xyz + 3 * p, w);
        if (win_d) { win_d[3 * p] = w[0]; win_d[3 * p + 1] = w[1]; win_d[3 * p + 2] = w[2]; }
        if (win_f) { win_f[3 * p] = (float)w[0]; win_f[3 * p + 1] = (float)w[1]; win_f[3 * p + 2] = (float)w[2]; }
        if (front) front[p] = (uint8_t)(!cam->perspective || w[2] <= nearz);
    }
}

/* ---- screen space of the section 2.4 geometry (rules I1-I3; incoherent and tetra) ---- */

/* I1: the arrangement and the tetrahedron projection take (x, y, z) with z larger nearer the
 * viewer. Orthographic: z' = z_eye · scale, so window space is a similarity image of world
 * space (x, y and z in pixels) and thickness = (z'_front − z'_back) / scale, exact.
 * Perspective: z' = f·D / (−z_eye) (f the focal length in pixels, D the eye–centre distance).
 * (x_win, y_win, z') is a projective image of eye space (homogeneous coordinates linear in
 * x_eye, y_eye, z_eye, 1) that keeps orientation in front of the eye, so planes stay planes,
 * convex cells stay convex, edges stay straight and their crossings are the true ones: the
 * arrangement's polygons and its front/back depths at every polygon vertex are exact. */
void cvr__screen_init(const cvr_camera *cam, cvr__screen *sc)
{
    memset(sc, 0, sizeof *sc);
    sc->perspective = cam->perspective;
    sc->cx = cam->cx;
    sc->cy = cam->cy;
    if (!cam->perspective) {
        sc->scale = cam->scale;
    } else {
        double d2 = 0.0;
        for (int a = 0; a < 3; a++) d2 += (cam->eye[a] - cam->center[a]) * (cam->eye[a] - cam->center[a]);
        sc->focal = cam->focal;
        sc->fd = cam->focal * (d2 > 0.0 ? sqrt(d2) : 1.0);
    }
}

double cvr__screen_depth(const cvr__screen *sc, double z_eye)
{
    if (!sc->perspective) return z_eye * sc->scale;
    return z_eye < 0.0 ? sc->fd / -z_eye : 0.0;
}

double cvr__screen_zeye(const cvr__screen *sc, double zp)
{
    if (!sc->perspective) return zp / sc->scale;
    return zp > 0.0 ? -sc->fd / zp : 0.0;
}

/* I2: perspective thickness at window point (x, y): the eye-space points on its ray are
 * t·(xn, yn, −1), xn = (x − cx)/f, yn = (y − cy)/f, t = −z_eye, so the chord between the front
 * and back depths is |z_eye,front − z_eye,back| · sqrt(1 + xn² + yn²): exact at the vertex. */
double cvr__screen_chord(const cvr__screen *sc, double x, double y, double zf, double zb)
{
    if (!(zf > zb)) return 0.0;
    if (!sc->perspective) return (zf - zb) / sc->scale;
    if (!(zb > 0.0)) return 0.0;
    double xn = (x - sc->cx) / sc->focal, yn = (y - sc->cy) / sc->focal;
    double dz = sc->fd / zb - sc->fd / zf;
    return dz * sqrt(1.0 + xn * xn + yn * yn);
}

/* I3: what perspective approximates. The raster interpolates thickness and scalar linearly in
 * window space between the polygon vertices, while the true chord length is not linear there
 * (1/z_eye is, the ray-length factor is not); and the arrangement interpolates the entry/exit
 * scalars linearly in (x_win, y_win, z'), which differs from world-linear interpolation
 * (perspective-correct) at the crossing vertices inside a cell face. Both errors shrink with
 * the cell's angular size; at cell corners the scalars are exact. */

int cvr__resolve_threads(int threads)
{
    if (threads > 0) return threads;
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : (n > 256 ? 256 : (int)n);
}

/* ---- the method instance (MS1) ---- */

#define LAYOUT_ALIGN 64u

static void *layout_take(cvr__layout *l, size_t n, size_t mult, size_t size)
{
    size_t count, bytes, at;
    if (!cvr__mul_size(n ? n : 1, mult, &count) || !cvr__mul_size(count, size, &bytes) ||
        !cvr__add_size(l->used, LAYOUT_ALIGN - 1, &at)) {
        l->overflow = 1;
        return NULL;
    }
    at &= ~(size_t)(LAYOUT_ALIGN - 1);
    if (!cvr__add_size(at, bytes, &l->used)) {
        l->overflow = 1;
        return NULL;
    }
    return l->base ? l->base + at : NULL;
}

void *cvr__layout_cells(cvr__layout *l, size_t mult, size_t size) { return layout_take(l, l->ncells, mult, size); }
void *cvr__layout_points(cvr__layout *l, size_t mult, size_t size) { return layout_take(l, l->npts, mult, size); }

/* The base's point arrays, then the method's (the same calls in both passes). */
static void layout_all(const cvr__method_vtable *vt, void *m, cvr__layout *l)
{
    cvr__method_base *b = m;
    if (vt->points != CVR__VP_NONE) {
        b->vp.wd = cvr__layout_points(l, 3, sizeof *b->vp.wd);
        b->vp.front = cvr__layout_points(l, 1, 1);
        if (vt->points == CVR__VP_FLOAT) b->vp.wf = cvr__layout_points(l, 3, sizeof *b->vp.wf);
    }
    if (vt->layout) vt->layout(m, l);
}

cvr_status cvr__method_create(cvr_ctx *ctx, const cvr__method_vtable *vt, const cvr_grid *g, void **out)
{
    *out = NULL;
    cvr__method_base *b = calloc(1, vt->size);
    if (!b) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", vt->name);
    b->g = g;
    cvr__layout l = {NULL, 0, 0, g->ncells, g->npts};
    layout_all(vt, b, &l);
    if (l.overflow) {
        cvr__method_destroy(vt, b);
        return cvr__error(ctx, CVR_ERR_DIMS, "%s: too many cells", vt->name);
    }
    /* aligned_alloc needs a multiple of the alignment */
    size_t bytes = (l.used + LAYOUT_ALIGN - 1) & ~(size_t)(LAYOUT_ALIGN - 1);
    /* max_view_bytes: the block and the cell table (base + flags per cell), before either exists */
    size_t nc1 = g->ncells ? g->ncells : 1;
    b->bytes = bytes + nc1 * (sizeof *b->ct.base + sizeof *b->ct.flags);
    cvr_status s = cvr__limit(ctx, CVR__LIM_VIEW_BYTES, (uint64_t)b->bytes, vt->name);
    if (s == CVR_OK) s = cvr__cell_table_build(ctx, g, &b->ct);
    if (s != CVR_OK) {
        cvr__method_destroy(vt, b);
        return s;
    }
    b->block = bytes ? aligned_alloc(LAYOUT_ALIGN, bytes) : NULL;
    if (bytes && !b->block) {
        cvr__method_destroy(vt, b);
        return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory for %zu cells", vt->name, g->ncells);
    }
    if (bytes) memset(b->block, 0, bytes);
    cvr__layout place = {b->block, 0, 0, g->ncells, g->npts};
    layout_all(vt, b, &place);
    *out = b;
    return CVR_OK;
}

void cvr__method_destroy(const cvr__method_vtable *vt, void *m)
{
    cvr__method_base *b = m;
    if (!b) return;
    if (vt->destroy) vt->destroy(m);
    cvr__cell_table_free(&b->ct);
    free(b->block);
    free(b);
}

cvr_status cvr__begin_draw_sa_msa(void *m, cvr_ctx *ctx, cvr__draw_args *a)
{
    (void)m;
    (void)ctx;
    /* MS8: the premultiplied integral rule's linear blend: ONE, MSA. */
    if (a->integral == 2 && a->blend == CVR_BLEND_LINEAR) return cvr_raster_blend(a->raster, CVR_BF_ONE, CVR_BF_MSA);
    return cvr_raster_blend(a->raster, CVR_BF_SA, CVR_BF_MSA);
}

/* ---- the integral vertex rule (MS8, MS9; issue 15) ----
 * MS8, derivation. Along the viewing ray through a polygon vertex the methods know where the ray
 * enters the cell and where it leaves it: the thickness d between the two and the scalars s_f
 * (entry, nearer the eye) and s_b (exit). The paper's rule colours the vertex with the transfer
 * function of the mean (s_f + s_b)/2 and gives it the alpha 1 − exp(−τ·d/u) of that colour's
 * extinction: exact only when colour and extinction are constant along the segment. Taking the
 * scalar linear in distance between the two ends (the model the methods' thickness already
 * assumes; exactly the oracle's inside one tetrahedron), colour C(s) and extinction τ(s)/u are
 * piecewise linear in distance with breakpoints where s crosses a TF point, and the segment's
 * light and transmittance are
 *     E = ∫0^d C(x) τ(x) exp(−∫0^x τ) dx,   T = exp(−∫0^d τ),
 * which segment_integral.c computes in closed form per piece (erfcx / Dawson; the oracle's own
 * code, so a vertex and the oracle's ray through the same segment agree to rounding). E is light
 * already attenuated inside the cell — it is premultiplied: the cell adds E over what lies behind
 * it, which it dims by T. Two ways to send it, both exact at a vertex (the pixel there receives
 * exactly the segment's contribution) and both one pass at the mean rule's per-fragment cost (the
 * 8-bit pipeline quantises them as any vertex colour); they differ only between vertices:
 *   MS8a (CVR_VERTEX_INTEGRAL): straight colour C̄ = E/(1 − T) and alpha α = 1 − T, blend SA, MSA
 *     (the fragment is C̄·α, each Gouraud-interpolated; C̄ as in MS9). A silhouette vertex (d = 0)
 *     keeps the TF colour of its scalar, so near the silhouette the colour is the local one.
 *   MS8b (CVR_VERTEX_INTEGRAL_PREMUL): colour E and alpha α, blend ONE, MSA (dst = E + (1 − α)·dst;
 *     the VGX had it): E and α are interpolated; a silhouette vertex has E = 0 and so no colour,
 *     and the whole polygon takes the colour of its thick vertices.
 * Measured (box:5x5x5 of issue 15, f32, linear): incoherent 0.0081 straight, 0.0124 premultiplied
 * against the mean rule's 0.0106; tetra 0.0104, 0.0146, 0.0114 — hence MS8a is the default form.
 * The opacity scale multiplies the extinction (the oracle's convention; the mean rule's linear
 * mode scales alpha instead — equal at scale 1). Zero thickness gives E = 0, α = 0. */
static inline void vertex_integral(const cvr__draw_args *a, double s_front, double s_back, double d, double rgb[3],
                                   double *T)
{
    cvr__seg_acc g;
    cvr__seg_acc_init(&g, 0.0);
    cvr__seg_integrate(&g, &a->seg, d, s_front, s_back);
    for (int c = 0; c < 3; c++) rgb[c] = g.rgb[c];
    *T = g.T;
}

void cvr__vertex_integral(const cvr__draw_args *a, double s_front, double s_back, double d, double rgb[3], double *T)
{
    vertex_integral(a, s_front, s_back, d, rgb, T);
}

static inline void vertex_integral_straight(const cvr__draw_args *a, double s_front, double s_back, double d,
                                            double rgb[3], double *t);

static double clamp01(double x) { return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x); }

void cvr__shade_integral(const cvr__draw_args *a, double s_front, double s_back, double d, cvr_vertex *v)
{
    double e[3], T;
    if (a->integral == 2) { /* MS8b: premultiplied: E, 1 − T for ONE, MSA */
        vertex_integral(a, s_front, s_back, d, e, &T);
        v->a = (float)clamp01(1.0 - T);
    } else { /* MS8a: straight: E/(1 − T), 1 − T for SA, MSA (MS9's colour) */
        double t;
        vertex_integral_straight(a, s_front, s_back, d, e, &t);
        /* MS9b: expm1(±0) is ±0 exactly (C11 F.10.3.3), so t = ±0 (no extinction on the
         * segment) skips the call with the same bits */
        const double x = -t;
        v->a = (float)clamp01(-(x == 0.0 ? x : expm1(x)));
    }
    v->r = (float)clamp01(e[0]);
    v->g = (float)clamp01(e[1]);
    v->b = (float)clamp01(e[2]);
}

/* MS9: the integral in the non-linear blends. Exact mode interpolates a per-vertex optical depth
 * t and forms the fragment alpha 1 − exp(−t) (raster R21), then blends SA, MSA with the
 * interpolated straight colour. For the two to compose to the vertex's integral the vertex sends
 * t = −ln T and the straight colour C̄ = E/(1 − T) — the segment's mean emitted colour per unit
 * opacity, which lies within the TF colours the segment crosses — so at a vertex the fragment is
 * C̄·(1 − e^(−t)) = E, and in between colour and optical depth are interpolated with the
 * exponential applied per fragment, as the mean rule's exact mode does with TF(mean) and
 * τ(mean)·d/u. At zero opacity (d = 0 or no extinction) C̄ is the limit, the TF colour at s_front
 * (times the intensity), so silhouette vertices carry the colour they have under the mean rule.
 * Multipass (the consistent fit) uses the same C̄ and t: its two (SA, MSA) passes of alpha
 * β = 1 − e^(−t/2) = 1 − √T leave C̄·(1 − (1 − β)²) = E at the vertex as well. */
static inline void vertex_integral_straight(const cvr__draw_args *a, double s_front, double s_back, double d,
                                            double rgb[3], double *t)
{
    double e[3], T;
    vertex_integral(a, s_front, s_back, d, e, &T);
    double al = 1.0 - T;
    if (al > 0.0) {
        for (int c = 0; c < 3; c++) rgb[c] = e[c] / al;
    } else {
        double q[4];
        cvr_tf_eval(a->tf, s_front, q);
        for (int c = 0; c < 3; c++) rgb[c] = q[c] * a->intensity;
    }
    /* MS9b: log(1) is +0 exactly (C11 F.10.3.7), so T = 1 (nothing absorbed: d = 0, or no
     * extinction) skips the call with the same bits, −0 */
    *t = T > 0.0 ? (T == 1.0 ? -0.0 : -log(T)) : 745.0;
    if (!(*t >= 0.0)) *t = 0.0;
    if (*t > 745.0) *t = 745.0;
}

void cvr__vertex_integral_straight(const cvr__draw_args *a, double s_front, double s_back, double d, double rgb[3],
                                   double *t)
{
    vertex_integral_straight(a, s_front, s_back, d, rgb, t);
}

/* ---- per-view loops (MS2, MS3) ---- */

cvr_status cvr__prepare_cells(void *m, const cvr_camera *cam, const uint32_t *cells, size_t count, uint8_t *state,
                              void (*cell)(void *m, const cvr_camera *cam, uint32_t c))
{
    const cvr__method_base *b = m;
    memset(state, 0, b->g->ncells);
    for (size_t q = 0; q < count; q++) {
        uint32_t c = cells[q];
        /* F10: perspective cells too near or behind the eye are skipped (cvr__cell_in_front). */
        if (cam->perspective && !cvr__cell_in_front(&b->ct, b->vp.front, c)) continue;
        cell(m, cam, c);
    }
    return CVR_OK;
}

int cvr__slice_count(int threads, size_t count, size_t min_slice, int max_parts)
{
    int nt = cvr__resolve_threads(threads);
    size_t maxp = count / min_slice;
    if (maxp < 1) maxp = 1;
    int np = nt < max_parts ? nt : max_parts;
    if ((size_t)np > maxp) np = (int)maxp;
    return np;
}

void cvr__slice_range(size_t count, int parts, int p, size_t *q0, size_t *q1)
{
    *q0 = count * (size_t)p / (size_t)parts;
    *q1 = count * (size_t)(p + 1) / (size_t)parts;
}

#define MAX_SLICES 256
typedef struct slice_job {
    cvr_status (*work)(void *arg, int p, size_t q0, size_t q1);
    void *arg;
    int p;
    size_t q0, q1;
    cvr_status st;
} slice_job;

static void *slice_worker(void *v)
{
    slice_job *j = v;
    j->st = j->work(j->arg, j->p, j->q0, j->q1);
    return NULL;
}

void cvr__run_slices(int parts, size_t count, cvr_status (*work)(void *arg, int p, size_t q0, size_t q1),
                     void *arg, cvr_status *status)
{
    slice_job job[MAX_SLICES];
    pthread_t th[MAX_SLICES];
    int started[MAX_SLICES] = {0};
    if (parts > MAX_SLICES) parts = MAX_SLICES;
    for (int p = 0; p < parts; p++) {
        job[p].work = work;
        job[p].arg = arg;
        job[p].p = p;
        cvr__slice_range(count, parts, p, &job[p].q0, &job[p].q1);
        job[p].st = CVR_OK;
    }
    for (int p = 1; p < parts; p++) started[p] = pthread_create(&th[p], NULL, slice_worker, &job[p]) == 0;
    slice_worker(&job[0]);
    for (int p = 1; p < parts; p++) {
        if (started[p]) pthread_join(th[p], NULL);
        else slice_worker(&job[p]); /* no thread: the same slice inline, same result */
    }
    for (int p = 0; p < parts; p++) status[p] = job[p].st;
}

/* MS11 */
int cvr__corner_rows(const cvr__method_base *b, uint32_t c, double y[2])
{
    const size_t base = b->ct.base[c];
    double lo = INFINITY, hi = -INFINITY;
    for (int n = 0; n < 8; n++) {
        const double v = b->vp.wd[3 * (base + b->ct.corner_off[n]) + 1];
        if (v != v) return 0; /* NaN: no extent */
        lo = v < lo ? v : lo;
        hi = v > hi ? v : hi;
    }
    y[0] = lo;
    y[1] = hi;
    return 1;
}
