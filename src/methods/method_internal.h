/* method_internal.h — the one interface every projection method implements (paper section 2),
 * and what the methods share (method_shared.c: the instance's base and arrays, the cell table,
 * point projection, per-view loops, shading; silhouette.c: the silhouette geometry of faces-depth
 * and splat; method_blend.c: the non-linear blend modes). The renderer (renderer.c) owns the
 * instance, the visibility order, the loop over ordered cells, the counters and the timings; a
 * method holds only what makes it different: its per-view geometry and what it emits per cell. */
#ifndef CVR_METHOD_INTERNAL_H
#define CVR_METHOD_INTERNAL_H

#include "cvr/method.h"
#include "grid/grid_internal.h"
#include "cvr/arrangement.h"
#include "view/segment_internal.h"
#include <math.h>
#include <stddef.h>
#include <stdint.h>

/* Load-time cell table shared by the methods (method_shared.c): per cell its first point
 * (corner 0) and flags. */
enum {
    CVR__CF_LAST_I = 1,   /* +i face on the grid boundary */
    CVR__CF_LAST_J = 2,
    CVR__CF_LAST_K = 4,
    CVR__CF_LEFT = 8      /* negative signed volume: faces_corners order is clockwise outside */
};
typedef struct cvr__cell_table {
    size_t ncells;
    uint32_t *base;   /* point index of corner 0 */
    uint8_t *flags;
    size_t corner_off[8]; /* point-index offset of corner n from corner 0 */
} cvr__cell_table;
cvr_status cvr__cell_table_build(cvr_ctx *ctx, const cvr_grid *g, cvr__cell_table *t);
void cvr__cell_table_free(cvr__cell_table *t);
/* The per-view projected points of a method, npts each: window coordinates in double (wd, 3 per
 * point), in float (wf, 3 per point, for the raster; NULL when the method keeps none) and the
 * perspective front flags (cvr__project_points fills all three). */
typedef struct cvr__view_points {
    double *wd;
    float *wf;
    uint8_t *front;
} cvr__view_points;
/* What a draw gets: everything is read-only except the raster and the out-counter. */
typedef struct cvr__draw_args {
    const cvr_camera *cam;        /* the view of the last prepare_view */
    const uint32_t *cells;        /* visibility order, back to front (blanked cells absent) */
    size_t count;
    const cvr_tf *tf;             /* evaluated at absolute scalars */
    double intensity, opacity;    /* validated scales >= 0 */
    double unit_distance;         /* resolved, > 0 */
    double inv_u;                 /* 1 / unit_distance */
    cvr_depthless_variant variant;
    double splat_overlap;         /* validated, 0 <= F <= 10 */
    cvr_blend_mode blend;         /* validated; EXACT only with a float buffer */
    cvr_multipass_fit multipass_fit; /* validated */
    const uint8_t *select;        /* per cell, nonzero = draw; NULL = all */
    const uint8_t *skip_faces;    /* H10: per cell, bit f = face f not to draw (depthless D7); NULL = none */
    cvr_raster *raster;
    int has_u8;                   /* the raster draws into an 8-bit buffer (multipass rule B7) */
    int integral;                 /* MS8: 0 mean rule, 1 CVR_VERTEX_INTEGRAL, 2 ..._PREMUL, 3 ..._REFINED */
    cvr__seg_tf seg;              /* MS8: the TF as the segment integral reads it */
    uint64_t primitives;          /* out: primitives queued, added to by draw_cell */
} cvr__draw_args;

/* ---- the shape every method shares (method_shared.c and renderer.c, rules MS1-MS6) ----
 * MS1: a method instance is a struct that begins with cvr__method_base: the grid, the load-time
 * cell table, the per-view projected points (which ones: the vtable's `points`), the per-view
 * structure threads, and one zeroed block that holds the base's point arrays and the method's
 * own per-cell and per-point arrays, laid out by the method's `layout` (cvr__layout_*). The
 * renderer creates and destroys it; a method lists its arrays once, in layout. The block and the
 * cell table together are checked against the context's max_view_bytes (cvr/limits.h) before
 * either is allocated; a method that grows more per-view memory counts it on top (incoherent). */
enum { CVR__VP_NONE = 0, CVR__VP_DOUBLE = 1, CVR__VP_FLOAT = 2 };
typedef struct cvr__method_base {
    const cvr_grid *g;
    cvr__cell_table ct;
    cvr__view_points vp; /* CVR__VP_DOUBLE: wd and front; CVR__VP_FLOAT: also wf */
    int threads;         /* per-view structure threads, 0 = online cores (cvr_renderer_set_threads) */
    void *block;         /* the arrays of layout */
    size_t bytes;        /* the block and the cell table, as checked against max_view_bytes */
} cvr__method_base;

/* The layout of a block: a sizing pass (base NULL: every take returns NULL) then a placing pass
 * over the same calls. Each array starts on a 64-byte boundary; counts are max(ncells, 1) or
 * max(npts, 1) times mult, checked for overflow. */
typedef struct cvr__layout {
    unsigned char *base;
    size_t used;
    int overflow;
    size_t ncells, npts;
} cvr__layout;
void *cvr__layout_cells(cvr__layout *l, size_t mult, size_t size);
void *cvr__layout_points(cvr__layout *l, size_t mult, size_t size);

/* MS2-MS4: a method. The renderer runs, for a new view: the base's point projection (points
 * != NONE), then prepare_view (NULL: no per-view structures); for a draw: begin_draw, then for
 * each ordered cell that is selected and ready(cell), draw_cell, counting the cells drawn (MS4).
 * query_vertex, cell_window and degenerate are optional windows for tests and reports (NULL:
 * none): query_vertex overwrites what it knows of corner `corner` of a cell in range (the
 * renderer passes thickness 0, value 0, CVR__VK_SKIPPED); cell_window fills the method's cvr__*_cell struct for a cell in range (out zeroed, a
 * view present: the renderer checks); degenerate the report of cvr_renderer_degenerate. */
typedef struct cvr__method_vtable {
    cvr_method_id id;
    const char *name;
    size_t size;                                 /* bytes of the instance (cvr__method_base first) */
    int points;                                  /* CVR__VP_* */
    void (*layout)(void *m, cvr__layout *l);     /* the method's arrays in the block (NULL: none) */
    void (*destroy)(void *m);                    /* what the block does not hold (NULL: nothing) */
    cvr_status (*prepare_view)(void *m, cvr_ctx *ctx, const cvr_camera *cam, const uint32_t *cells,
                               size_t count);
    cvr_status (*begin_draw)(void *m, cvr_ctx *ctx, cvr__draw_args *a);
    int (*ready)(const void *m, uint32_t cell);
    cvr_status (*draw_cell)(void *m, cvr_ctx *ctx, cvr__draw_args *a, uint32_t cell);
    void (*query_vertex)(const void *m, size_t cell, int corner, double *thickness, double *value, int *kind);
    cvr_status (*cell_window)(const void *m, size_t cell, void *out);
    void (*degenerate)(const void *m, cvr_degenerate_report *out);
    /* MS11: the window-y extent y[0] <= y[1] of everything draw_cell would submit for the cell
     * (a bound: the vertices it sends to the raster lie within it up to float rounding);
     * 0 when there is none (the cell then counts as meeting every row). NULL: no parallel draw. */
    int (*cell_rows)(const void *m, const cvr__draw_args *a, uint32_t cell, double y[2]);
} cvr__method_vtable;

/* MS1: an instance of vt for g (*out NULL on failure), and its end (accepts NULL). */
cvr_status cvr__method_create(cvr_ctx *ctx, const cvr__method_vtable *vt, const cvr_grid *g, void **out);
void cvr__method_destroy(const cvr__method_vtable *vt, void *m);

/* MS6: the 8 corners of cell c: world positions P, per-view window positions W (vp.wd) and
 * scalars S. */
static inline void cvr__cell_corners(const cvr__method_base *b, uint32_t c, const double *P[8], const double *W[8],
                                     double S[8])
{
    size_t base = b->ct.base[c];
    for (int n = 0; n < 8; n++) {
        size_t p = base + b->ct.corner_off[n];
        P[n] = b->g->xyz + 3 * p;
        W[n] = b->vp.wd + 3 * p;
        S[n] = b->g->scalar[p];
    }
}

/* A triangle queued and counted (a->primitives). */
static inline cvr_status cvr__emit_triangle(cvr__draw_args *a, const cvr_vertex *v0, const cvr_vertex *v1,
                                            const cvr_vertex *v2)
{
    cvr_status s = cvr_raster_triangle(a->raster, v0, v1, v2);
    if (s == CVR_OK) a->primitives++;
    return s;
}

/* begin_draw of the methods that blend SRC_ALPHA, ONE_MINUS_SRC_ALPHA (all but depthless). */
cvr_status cvr__begin_draw_sa_msa(void *m, cvr_ctx *ctx, cvr__draw_args *a);

/* MS2: the per-view loop of the methods built cell by cell on the calling thread: the per-cell
 * state bytes `state` (ncells) cleared, then cell(m, cam, c) for each ordered cell, except
 * (perspective) those with a corner not in front (F10). Returns CVR_OK. */
cvr_status cvr__prepare_cells(void *m, const cvr_camera *cam, const uint32_t *cells, size_t count, uint8_t *state,
                              void (*cell)(void *m, const cvr_camera *cam, uint32_t c));

/* MS3: per-view structures in contiguous slices of the order, one thread each (incoherent,
 * tetra): the number of slices for `count` cells — at most max_parts and the resolved thread
 * count, each at least min_slice cells — slice p's range, and running work(arg, p, q0, q1) for
 * every slice, slice 0 on the calling thread (a slice whose thread cannot start runs inline;
 * the work is the same either way). status[p] gets each slice's result. */
int cvr__slice_count(int threads, size_t count, size_t min_slice, int max_parts);
void cvr__slice_range(size_t count, int parts, int p, size_t *q0, size_t *q1);

/* MS11 (draw_parallel.c): the draw by row ranges. cvr__draw_parallel_ok: 1 when the draw may
 * take it (a method with cell_rows, at least CVR__PAR_MIN_CELLS ordered cells, a raster with
 * several row owners and no trace, a framebuffer of two bands or more). cvr__draw_parallel:
 * the loop of MS4 over a->cells on that many threads, after a->raster's queue; *drawn = the
 * cells drawn; *done = 0 when it could not start (no memory: the caller draws on one thread). */
#define CVR__PAR_MIN_CELLS 64
struct cvr_raster;
int cvr__draw_parallel_ok(const cvr__method_vtable *vt, const struct cvr_raster *ra, size_t count, int fb_h);
cvr_status cvr__draw_parallel(cvr_ctx *ctx, const cvr__method_vtable *vt, void *m, cvr__draw_args *a, int fb_h,
                              double *row_cost, uint64_t *drawn, int *done);
/* MS11: the window-y extent of the 8 corners of cell c in the per-view double positions (vp.wd) */
int cvr__corner_rows(const cvr__method_base *b, uint32_t c, double y[2]);
void cvr__run_slices(int parts, size_t count, cvr_status (*work)(void *arg, int p, size_t q0, size_t q1),
                     void *arg, cvr_status *status);

/* MS5: the vertex colour of the depth-aware methods (F11, S5, I6, T5): colour = TF rgb(value) ·
 * intensity; alpha = (1 − exp(−τ(value)·d/u)) · opacity, clamped to [0, 1]. Position untouched. */
static inline void cvr__shade(const cvr__draw_args *a, double value, double thickness, cvr_vertex *v)
{
    double rgba[4];
    cvr_tf_eval(a->tf, value, rgba);
    /* exp(±0) is exactly 1 (C11 F.10.3.1), so a vertex of thickness 0 (a silhouette vertex)
     * skips the call and gets the same bits */
    const double x = -rgba[3] * thickness * a->inv_u;
    double al = (1.0 - (x == 0.0 ? 1.0 : exp(x))) * a->opacity;
    al = al < 0.0 ? 0.0 : (al > 1.0 ? 1.0 : al);
    v->r = (float)(rgba[0] * a->intensity);
    v->g = (float)(rgba[1] * a->intensity);
    v->b = (float)(rgba[2] * a->intensity);
    v->a = (float)al;
}

/* MS8 (issue 15; derivation in method_shared.c): the vertex rule CVR_VERTEX_INTEGRAL. The
 * emission and absorption of the vertex's ray segment through its cell — length d (world units),
 * scalar linear from s_front (the end nearer the eye) to s_back — integrated exactly
 * (view/segment_integral.c, the oracle's code): premultiplied emitted light rgb (times the
 * intensity) and transmittance *T (extinction times the opacity scale). */
void cvr__vertex_integral(const cvr__draw_args *a, double s_front, double s_back, double d, double rgb[3], double *T);
/* MS8, linear blend: alpha = 1 − T and colour E/(1 − T) for blend SA, MSA (MS8a), or colour E
 * for blend ONE, MSA (MS8b, premultiplied; set by cvr__begin_draw_sa_msa). Position untouched. */
void cvr__shade_integral(const cvr__draw_args *a, double s_front, double s_back, double d, cvr_vertex *v);
/* MS9, exact and multipass: the same integral as a straight colour rgb = E/(1 − T) (the TF colour
 * at s_front when 1 − T is 0) and an optical depth *t = −ln T (at most 745), which compose back to
 * E = rgb·(1 − e^(−t)). */
void cvr__vertex_integral_straight(const cvr__draw_args *a, double s_front, double s_back, double d, double rgb[3],
                                   double *t);
/* MS10 (CVR_VERTEX_INTEGRAL_REFINED; method_blend.c): draw a cell's np convex polygons (pn[p] indices each into
 * the nv vertices, concatenated in idx; nv <= CVR__BLEND_MAX_VERTS) in any blend, each refined at
 * its centroid and edge midpoints, every vertex with its own exact segment integral (entry and
 * exit scalars front[], back[], thickness thick[]); in a->blend through cvr__blend_cell, linear as
 * one SA, MSA mesh. Adds the primitives to a->primitives. */
cvr_status cvr__draw_refined(cvr_ctx *ctx, cvr__draw_args *a, int nv, const cvr_vertex *pos, const double *front,
                             const double *back, const double *thick, int np, const uint8_t *pn, const uint8_t *idx);
/* The vertex values of either rule in the linear blend: the paper's (MS5, from the mean value) or
 * MS8's (from the segment's two ends). */
static inline void cvr__shade_vertex(const cvr__draw_args *a, double mean, double s_front, double s_back,
                                     double thickness, cvr_vertex *v)
{
    if (a->integral) cvr__shade_integral(a, s_front, s_back, thickness, v);
    else cvr__shade(a, mean, thickness, v);
}

extern const cvr__method_vtable cvr__method_depthless;
extern const cvr__method_vtable cvr__method_faces_depth;
extern const cvr__method_vtable cvr__method_splat;
extern const cvr__method_vtable cvr__method_incoherent;
extern const cvr__method_vtable cvr__method_tetra;
/* Threads (method_shared.c): 0 = online cores, clamped to 1..256. */
int cvr__resolve_threads(int threads);

/* Kinds reported by query_vertex (faces-depth; splat reports HULL, COALESCED, UNUSED, SKIPPED). */
enum {
    CVR__VK_SKIPPED = 0,   /* cell not prepared (not ordered, or behind the eye) */
    CVR__VK_HULL = 1,      /* on the projected hull, alone: thickness 0, own value */
    CVR__VK_COALESCED = 2, /* shares its projected position with another corner */
    CVR__VK_INTERIOR = 3,  /* inside the projection: ray to the opposite side */
    CVR__VK_MISSED = 4,    /* inside, but the ray found no opposite face (thickness 0) */
    CVR__VK_UNUSED = 5     /* splat: inside the silhouette, not a vertex of the splat (thickness 0,
                            * own value) */
};

/* 1 when all 8 corners of cell c are marked in front (front[] from cvr__project_points): the
 * perspective rule F10 shared by the methods — cells with a corner nearer than the near
 * distance, or behind the eye, are not prepared and never drawn. */
static inline int cvr__cell_in_front(const cvr__cell_table *t, const uint8_t *front, uint32_t c)
{
    const uint8_t *fr = front + t->base[c];
    int ok = 1;
    for (int n = 0; n < 8; n++) ok &= fr[t->corner_off[n]];
    return ok;
}

/* Face corners (cvr_grid_face_corners), as a constant table. */
extern const int cvr__face_corner[6][4];

/* Per-view window positions of every point (cvr_camera_project), in floats for the raster
 * and doubles for geometry; front[p] = 1 when the point is at least `near` in front of the
 * eye (always 1 for orthographic). Arrays are sized npts by the caller. */
double cvr__camera_near(const cvr_camera *cam);
void cvr__project_points(const cvr_camera *cam, const double *xyz, size_t npts, double *win_d,
                         float *win_f, uint8_t *front);

/* ---- per-cell silhouette geometry (silhouette.c; faces-depth and splat) ---- */

/* F1: two corners are coalesced when their window positions differ by at most this many pixels
 * in both x and y; a corner is a hull vertex when it is more than this far outside the line
 * through its hull neighbours (corners within it of a hull edge count as interior). */
#define CVR__TOL_PX (1.0 / 256.0)
/* F2: barycentric slack of the ray–triangle test (so rays through an edge still hit). */
#define CVR__BARY_EPS 1e-9

static inline double cvr__dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static inline void cvr__sub3(const double *a, const double *b, double o[3])
{
    o[0] = a[0] - b[0];
    o[1] = a[1] - b[1];
    o[2] = a[2] - b[2];
}
static inline void cvr__cross3(const double a[3], const double b[3], double o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}
double cvr__dist3(const double *a, const double *b);
/* Convex hull (F3) of the window points w[idx[0..n-1]] (n <= 8): writes the hull's point
 * numbers counter-clockwise into hull and returns their count (n itself when n < 3). */
int cvr__hull2(const double *const w[8], const int *idx, int n, int hull[17]);
/* Ray o + t·d (d unit) against triangle ABC (F2, F4): 1 and t, barycentrics u (B), v (C) on a hit. */
int cvr__ray_tri(const double o[3], const double d[3], const double *A, const double *B, const double *C,
                 double *t, double *u, double *v);
/* Coalesced-corner clusters of a cell's 8 window positions (F5): rep[n] = the cluster's first
 * corner, size[rep] = its member count. */
void cvr__corner_clusters(const double *const W[8], int rep[8], int size[8]);
/* Depth separation and value of the cluster with representative r (F6); pair (NULL: not asked)
 * gets the two corners they come from. */
void cvr__cluster_depth(const double *const P[8], const double S[8], const int rep[8], int r, double *thickness,
                        double *value, int pair[2]);
/* MS8: the scalars at the near and far end of a coalesced pair (window z larger = nearer). */
static inline void cvr__pair_ends(const double *const W[8], const double S[8], const int pair[2], double *s_front,
                                  double *s_back)
{
    int f = W[pair[0]][2] >= W[pair[1]][2] ? pair[0] : pair[1];
    *s_front = S[f];
    *s_back = S[pair[0] + pair[1] - f];
}

/* Tests' window into a renderer's per-view vertex data (query_vertex of its method):
 * CVR_ERR_UNSUPPORTED for methods without any, CVR_ERR_STATE before a view, CVR_ERR_ARG. */
cvr_status cvr__renderer_query_vertex(const cvr_renderer *r, size_t cell, int corner, double *thickness,
                                      double *value, int *kind);

/* Tests' window into a splat renderer's per-view data for one cell (method_splat.c). */
typedef struct cvr__splat_cell {
    int prepared;          /* 0: not prepared (not ordered, or behind the eye); rest zero */
    int nhull;             /* hull vertices, counter-clockwise */
    int corner[8];         /* the cell corner of each hull vertex (its cluster's first corner) */
    double win[8][3];      /* its window position (not pushed by the overlap) */
    double thickness[8];   /* 0, or the depth separation when coalesced */
    double value[8];
    int coalesced[8];
    double cwin[3];        /* the centroid's window position */
    double cthickness;     /* the chord through the centroid */
    double cvalue;
} cvr__splat_cell;
/* CVR_ERR_UNSUPPORTED for another method, CVR_ERR_STATE before a view, CVR_ERR_ARG. */
cvr_status cvr__renderer_splat_cell(const cvr_renderer *r, size_t cell, cvr__splat_cell *out);

/* ---- screen space of the section 2.4 geometry (method_shared.c, rules I1-I3; incoherent
 * and tetra): z' larger nearer the viewer, orthographic z' = z_eye·scale, perspective
 * z' = f·D/(−z_eye) (a projective image of eye space: planes stay planes). ---- */
typedef struct cvr__screen {
    int perspective;
    double scale;      /* orthographic: pixels per world unit */
    double focal, fd;  /* perspective: focal length (pixels) and focal · eye–centre distance */
    double cx, cy;
} cvr__screen;
void cvr__screen_init(const cvr_camera *cam, cvr__screen *sc);
double cvr__screen_depth(const cvr__screen *sc, double z_eye); /* z_eye -> z' */
double cvr__screen_zeye(const cvr__screen *sc, double zp);     /* z' -> z_eye */
/* World-space length of the viewing ray through window (x, y) between depths zf >= zb (z'). */
double cvr__screen_chord(const cvr__screen *sc, double x, double y, double zf, double zb);

/* Tests' window into an incoherent renderer's per-view data for one cell. */
typedef struct cvr__incoherent_cell {
    int prepared, degenerate, hull_fan;
    int nverts, npolys;
    double x[CVR_ARR_MAX_VERTS], y[CVR_ARR_MAX_VERTS];
    double thickness[CVR_ARR_MAX_VERTS], value[CVR_ARR_MAX_VERTS];
    int poly_start[CVR_ARR_MAX_POLYS + 1];
    int poly_idx[CVR_ARR_MAX_IDX];
} cvr__incoherent_cell;
/* CVR_ERR_UNSUPPORTED for another method, CVR_ERR_STATE before a view, CVR_ERR_ARG. */
cvr_status cvr__renderer_incoherent_cell(const cvr_renderer *r, size_t cell, cvr__incoherent_cell *out);

/* Tests' window into a tetra renderer's per-view data for one cell: its 5 tetrahedra in drawing
 * order (tet[i] = index into cvr_hex_to_5tets, 4 = the centre one), their classes and triangle
 * counts, and the thick vertex's thickness and value. */
typedef struct cvr__tetra_cell {
    int prepared;
    int tet[5], cls[5], ntri[5];
    double thick_x[5], thick_y[5], thickness[5], value[5];
} cvr__tetra_cell;
cvr_status cvr__renderer_tetra_cell(const cvr_renderer *r, size_t cell, cvr__tetra_cell *out);

/* ---- non-linear blend modes (method_blend.c, rules B1-B5; faces-depth, splat, incoherent,
 * tetra) ---- */
#define CVR__BLEND_MAX_VERTS 255 /* >= CVR_ARR_MAX_VERTS; the refined polygons of MS10 (uint8_t indices) */
/* Draw one cell (tetra: one tetrahedron) in a->blend (MULTIPASS or EXACT): nv vertices (window
 * x, y, z of pos[] read; nv <= CVR__BLEND_MAX_VERTS) with scalar value[] (the mean rule), entry and
 * exit scalars front[] and back[] (read only by the integral rule, MS9; NULL otherwise) and
 * thickness thick[] (world units), and np convex polygons (pn[p] vertex indices each, concatenated in idx) that
 * tile the cell's projection once. Polygons with fewer than 3 vertices are skipped. Adds the
 * primitives queued to *prims. Sets the raster's blend function. */
cvr_status cvr__blend_cell(cvr_ctx *ctx, cvr__draw_args *a, int nv, const cvr_vertex *pos, const double *value,
                           const double *front, const double *back, const double *thick, int np, const uint8_t *pn,
                           const uint8_t *idx, uint64_t *prims);

#endif
