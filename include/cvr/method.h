/** @file cvr/method.h
 * @brief The renderer: one of the paper's projection methods (section 2) drawing a grid's cells in
 * visibility order (section 3.1) into the emulated VGX pipeline (cvr/raster.h).
 * @code{.unparsed}
 * cvr/method.h — the renderer: one of the paper's projection methods (section 2) drawing a
 * grid's cells in visibility order (section 3.1) into the emulated VGX pipeline (cvr/raster.h).
 *
 * Usage:
 *   cvr_renderer *r; cvr_renderer_create(ctx, grid, CVR_METHOD_FACES_DEPTH, &r);  // load time
 *   cvr_renderer_set_view(r, &camera, CVR_ORDER_BFSDFS);   // new view: sort + per-view structures
 *   cvr_fb_clear(fb, bg...);                               // the caller owns fb and raster
 *   cvr_renderer_draw(r, tf, &opts, raster, NULL);         // render (queues + flushes raster)
 *   ... change tf / intensity / opacity / selection: cvr_renderer_draw again (no rebuild) ...
 *   cvr_renderer_timings(r, &t);  cvr_renderer_destroy(r);
 *
 * Methods (each its own source file behind one internal interface, src/methods/method_internal.h):
 *   depthless   (2.1) each cell face once, Gouraud-shaded with the transfer function of the
 *                     vertex scalars; no per-view structures. Variants:
 *                     additive  emission only (the paper's "zero opacity"): blend ONE, ONE; the
 *                               source colour is rgb·intensity·a with a = clamp(τ·opacity, 0, 1)
 *                               (colour premultiplied by the TF opacity, so a TF can hide values)
 *                               and alpha 0 (it emits only; the framebuffer alpha stays the
 *                               background's); saturating adds commute: order-independent.
 *                     opacity   blend SA, MSA, colour rgb·intensity, alpha a as above, back to front.
 *   faces-depth (2.2) per view: thickness and averaged scalar at each cell vertex (convex hull of
 *                     the projected corners, coalesced vertices, ray to the opposite side); draws
 *                     each of a cell's 6 faces with colour TF(avg)·intensity and alpha
 *                     (1 − exp(−τ(avg)·d/u))·opacity, blend SA, MSA, back to front. Every interior
 *                     face is drawn twice (once per cell), so each pixel of a cell gets two layers:
 *                     intensity (and opacity) scaling is how the user compensates, as the paper says.
 *   splat       (2.3) per view: each cell's projected convex hull (thickness 0, own value; coalesced
 *                     corners their depth separation and averaged value, as faces-depth) and its
 *                     centroid (average of the 8 corners) projected, with the length of the
 *                     viewing ray's chord through the cell there and the mean of the scalars at
 *                     the chord's ends; drawn as a fan from the centroid, colour TF(value)·intensity,
 *                     alpha (1 − exp(−τ·d/u))·opacity, SA, MSA, back to front, one layer per
 *                     cell. splat_overlap F > 0 (the variant the paper suggests) pushes each hull
 *                     vertex to centroid + (1 + F)(vertex − centroid) so neighbouring splats overlap.
 *   incoherent  (2.4) per view: each cell's projection as the arrangement of convex polygons of
 *                     the paper's sweep line (cvr/arrangement.h), every polygon vertex with the
 *                     chord of the viewing ray through the cell and the mean of the entry and exit
 *                     scalars; each polygon a fan, colour TF(mean)·intensity, alpha
 *                     (1 − exp(−τ·d/u))·opacity, SA, MSA, back to front, one layer per cell.
 *                     Cells outside the paper's assumptions use the arrangement's fallback and
 *                     are reported (cvr_renderer_degenerate).
 *   tetra       (Shirley–Tuchman, the method the paper compares against) each cell split into
 *                     5 tetrahedra alternating with (i+j+k) parity, each projected as 3 or 4
 *                     triangles around its thick vertex (cvr/tet_projection.h), drawn like
 *                     incoherent's polygons; tetrahedra in cell order, within a cell back to front.
 * incoherent and tetra build their per-view structures with cvr_renderer_set_threads threads.
 *
 * Cells drawn: those in the visibility order (IBLANKed cells are left out by cvr/order.h), for
 * which select[c] != 0 (select NULL = all), and — in perspective — with all 8 corners at least
 * the near distance (1e-3 of the eye–centre distance) in front of the eye; others are skipped.
 * The transfer function is evaluated at absolute scalars: bind a normalized one to the grid's
 * range first (cvr_tf_set_range with cvr_grid_scalar_range). Timings are wall-clock seconds
 * (CLOCK_MONOTONIC), not the paper's CPU seconds.
 * @endcode */
#ifndef CVR_METHOD_H
#define CVR_METHOD_H

#include "cvr/status.h"
#include "cvr/grid.h"
#include "cvr/view.h"
#include "cvr/order.h"
#include "cvr/transfer.h"
#include "cvr/raster.h"
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Methods. New ones are appended (splat, incoherent, tetra, raycast); CVR_METHOD_COUNT grows. */
typedef enum cvr_method_id {
    CVR_METHOD_DEPTHLESS = 0,   /**< section 2.1 */
    CVR_METHOD_FACES_DEPTH = 1, /**< section 2.2 */
    CVR_METHOD_SPLAT = 2,       /**< section 2.3 */
    CVR_METHOD_INCOHERENT = 3,  /**< section 2.4 */
    CVR_METHOD_TETRA = 4,       /**< projected tetrahedra (Shirley & Tuchman), for comparison */
    CVR_METHOD_COUNT            /**< the number of methods (not a method) */
} cvr_method_id;

/** Short name ("depthless", "faces-depth"); NULL for an unknown id. */
const char *cvr_method_name(cvr_method_id m);
/** Id from a short name; CVR_ERR_ARG (message lists the names) when unknown. */
cvr_status cvr_method_from_name(cvr_ctx *ctx, const char *name, cvr_method_id *out);

/** How depthless projection (section 2.1) blends. */
typedef enum cvr_depthless_variant {
    CVR_DEPTHLESS_ADDITIVE = 0, /**< zero opacity: ONE, ONE with premultiplied colour */
    CVR_DEPTHLESS_OPACITY = 1   /**< SA, MSA back to front */
} cvr_depthless_variant;

/** How a cell's thickness becomes colour and opacity (paper section 3.2; cvr/multipass.h).
 *   linear     the hardware default: one pass, vertex alpha 1 − exp(−τ·d/u) (times the opacity
 *              scale) Gouraud-interpolated; exactly the methods' single-pass output.
 *   multipass  quadratics in x = d/d_max through the 8-bit blender (per tetrahedron for tetra).
 *              Default fit (consistent): two (SA, MSA) passes per cell with the vertex colour and
 *              alpha β = 1 − exp(−t/2), which leave C·(1 − (1 − β)²) + (1 − β)²·behind; with an
 *              8-bit buffer a cell whose largest β is below 0.125 is drawn as one linear pass
 *              (rule B7 of src/methods/method_blend.c: the second pass would change it by less
 *              than an 8-bit step). Paper's fit: three passes — two (ZERO, MSA) with alpha s·x
 *              multiply what is behind by (1 − s·x)², one (SA, ONE) adds C·q(x)
 *              (cvr_mp_cell_setup, cvr_mp_vertex), per cell: τ and colour C from the transfer
 *              function at the cell's value (the thickness-weighted mean of its drawn vertices'
 *              values; the plain mean when all are 0), d_max the thickest drawn vertex. Works in
 *              either framebuffer (8-bit rules).
 *   exact      1 − exp(−t) per fragment from the per-vertex optical depth t = τ(vertex)·d/u
 *              interpolated in screen space (cvr_raster_exact_alpha, rule R21): beyond what the
 *              VGX could do, float framebuffer only. With CVR_FB_BOTH the 8-bit buffer gets the
 *              linear vertex alpha of the same polygons; with CVR_FB_U8 draw fails with
 *              CVR_ERR_UNSUPPORTED.
 * In multipass and exact the opacity scale multiplies the extinction τ (as the oracle's opacity
 * does, cvr/raycast.h), not the alpha after the exponential; at scale 1 the conventions agree.
 * Per method: faces-depth draws only its front-facing faces in these modes (they tile the cell's
 * projection once and carry the thickness; linear draws all 6, two layers per pixel); splat,
 * incoherent and tetra draw their usual polygons. depthless has no thickness: these modes give
 * CVR_ERR_UNSUPPORTED there. */
typedef enum cvr_blend_mode {
    CVR_BLEND_LINEAR = 0,    /**< linear: one pass, the hardware default */
    CVR_BLEND_MULTIPASS = 1, /**< multipass: quadratics through the 8-bit blender */
    CVR_BLEND_EXACT = 2      /**< exact: 1 − exp(−t) per fragment, float framebuffer only */
} cvr_blend_mode;

/** Which quadratics multipass blending uses (section 3.2; derivations in src/methods/multipass_fit.c and
 * docs/methods.md). Consistent: two (SA, MSA) passes (rule B6; one for thin cells in 8 bits, B7); paper:
 * three passes of products of linear ramps through the 8-bit blender (B5). */
typedef enum cvr_multipass_fit {
    /** default: attenuation (1 − s·x)² with the end matched, s = 1 − exp(−k/2) (pointwise
     * between the exact exp(−k·x) and the linear ramp), and emission 1 − (1 − s·x)² — the
     * complement of the same attenuation, so a cell acts as an "over" of opacity
     * 1 − (1 − s·x)² and a constant thick medium saturates to its colour as exact compositing
     * does; colour per vertex (Gouraud) in the emission pass. */
    CVR_MULTIPASS_CONSISTENT = 0,
    /** the paper as written: emission the closed-form least-squares quadratic fitted to
     * 1 − exp(−k·x), attenuation the least-squares square of a linear ramp fitted to exp(−k·x),
     * fitted separately, one colour per cell. Emission and attenuation do not add up to one, so
     * errors accumulate through optically thick regions of many cells (the blunt fin). */
    CVR_MULTIPASS_PAPER = 1
} cvr_multipass_fit;

/** "linear", "multipass", "exact"; NULL for an unknown mode. */
const char *cvr_blend_name(cvr_blend_mode b);
/** Mode from a name; CVR_ERR_ARG (message lists the names) when unknown. */
cvr_status cvr_blend_from_name(cvr_ctx *ctx, const char *name, cvr_blend_mode *out);

/** What each polygon vertex of the depth methods (faces-depth, splat, incoherent, tetra) carries
 * (issue 15; derivation at cvr__vertex_integral in src/methods/method_shared.c, rules MS8-MS9;
 * MS10 at cvr__draw_refined in src/methods/method_blend.c):
 *   mean      the paper's rule (default): colour TF rgb(mean of the entry and exit scalars) ·
 *             intensity and alpha 1 − exp(−τ(mean)·d/u) of the vertex's thickness d, blend SA, MSA.
 *   integral  emission E and transmittance T integrated exactly along the vertex's ray segment
 *             through the cell (scalar linear from entry to exit, the transfer function piecewise
 *             linear; the oracle's closed forms, view stage), sent as the straight colour
 *             E/(1 − T) and alpha 1 − T, blend SA, MSA: at a vertex the cell's contribution is
 *             the oracle's for that segment (rule MS8a). The opacity scale multiplies the
 *             extinction (as the oracle's). With blend exact: the same colour and the optical
 *             depth −ln T per vertex (they compose to E, MS9); with multipass (consistent fit
 *             only): the same colour and alpha 1 − √T per pass. CVR_ERR_UNSUPPORTED with
 *             depthless (no thickness) and with the paper's fit (one colour per cell).
 *   integral-premul  the same integral sent premultiplied, colour E and alpha 1 − T with blend
 *             ONE, MSA (MS8b); it differs from integral only between vertices in the linear blend
 *             (silhouette vertices, E = 0, carry no colour: measured less accurate) and equals it
 *             in exact and multipass.
 *   integral-refined  integral, with every polygon refined (rule MS10): its centroid and edge
 *             midpoints become vertices with their own exact integrals (ends interpolated
 *             linearly), 2m triangles for an m-gon; the same fragments, 1 + m more integrals per
 *             polygon; the most accurate (docs/methods.md "Exact per-vertex segment integrals"). */
typedef enum cvr_vertex_colour {
    CVR_VERTEX_MEAN = 0,             /**< mean: the paper's rule (default) */
    CVR_VERTEX_INTEGRAL = 1,         /**< integral: the exact segment integral, straight colour (MS8a) */
    CVR_VERTEX_INTEGRAL_PREMUL = 2,  /**< integral-premul: the same, premultiplied (MS8b) */
    CVR_VERTEX_INTEGRAL_REFINED = 3  /**< integral-refined: integral on refined polygons (MS10) */
} cvr_vertex_colour;
/** "mean", "integral", "integral-premul", "integral-refined"; NULL for an unknown value. */
const char *cvr_vertex_colour_name(cvr_vertex_colour v);
/** Value from a name; CVR_ERR_ARG (message lists the names) when unknown. */
cvr_status cvr_vertex_colour_from_name(cvr_ctx *ctx, const char *name, cvr_vertex_colour *out);

/** A whole render configuration. cvr_renderer_draw reads intensity, opacity, unit_distance,
 * variant, splat_overlap, blend, multipass_fit and vertex_colour; method and order are for callers that build the renderer from the same struct
 * (cvr_renderer_create, cvr_renderer_set_view take them explicitly); background is what the
 * caller clears the framebuffer to (the renderer never clears). */
typedef struct cvr_render_opts {
    cvr_method_id method;  /**< the method (default depthless) */
    double intensity;      /**< colour scale, >= 0 (default 1) */
    double opacity;        /**< opacity scale, >= 0 (default 1) */
    double unit_distance;  /**< u of 1 − exp(−τ·d/u), world units; <= 0: the grid's default
                            * (cvr_renderer_default_unit_distance) */
    cvr_depthless_variant variant; /**< depthless only (default CVR_DEPTHLESS_ADDITIVE) */
    cvr_order_method order; /**< the visibility order (default CVR_ORDER_BFSDFS) */
    float background[4];   /**< RGBA in [0, 1] (default opaque black) */
    double splat_overlap;  /**< splat only: hull pushed out from the centroid by this factor,
                            * 0 <= F <= 10 (default 0: the plain silhouette) */
    cvr_blend_mode blend;  /**< default CVR_BLEND_LINEAR */
    cvr_multipass_fit multipass_fit; /**< with CVR_BLEND_MULTIPASS (default CONSISTENT) */
    cvr_vertex_colour vertex_colour; /**< default CVR_VERTEX_MEAN (the paper's rule); since 0.3 */
} cvr_render_opts;
/** The defaults named in cvr_render_opts, as an initializer. */
#define CVR_RENDER_OPTS_INIT \
    {CVR_METHOD_DEPTHLESS, 1.0, 1.0, 0.0, CVR_DEPTHLESS_ADDITIVE, CVR_ORDER_BFSDFS, {0.0f, 0.0f, 0.0f, 1.0f}, 0.0, \
     CVR_BLEND_LINEAR, CVR_MULTIPASS_CONSISTENT, CVR_VERTEX_MEAN}

/** Default unit distance of a grid: its bounding-box diagonal / 8 (so that, at the default TF's
 * opacity 1 per unit, a ray across the whole grid sees an optical depth of about 8);
 * 1 for a grid with an empty box. */
double cvr_renderer_default_unit_distance(const cvr_grid *g);

/** A renderer (opaque): one method over one grid, with its load-time and per-view structures. */
typedef struct cvr_renderer cvr_renderer;

/** Load-time structures for method m over g (g must outlive the renderer and keep its geometry
 * and scalar unchanged; call create again after changing them). CVR_ERR_ARG for NULL or an
 * unknown method, CVR_ERR_STATE for a grid not finalized, CVR_ERR_NOMEM, CVR_ERR_LIMIT when the
 * instance is over the context's max_view_bytes (cvr/limits.h). */
cvr_status cvr_renderer_create(cvr_ctx *ctx, const cvr_grid *g, cvr_method_id m, cvr_renderer **out);
/** Free a renderer; accepts NULL. */
void cvr_renderer_destroy(cvr_renderer *r); /* accepts NULL */
/** The method the renderer draws. */
cvr_method_id cvr_renderer_method(const cvr_renderer *r);

/** New view: the visibility sort (timed as sort_s) and the method's per-view structures (timed
 * as structures_s; none for depthless). The camera is copied. Errors leave the renderer without
 * a view (draw then fails with CVR_ERR_STATE until a set_view succeeds). CVR_ERR_LIMIT when the
 * per-view structures (incoherent: its polygon arenas) would pass max_view_bytes of the context
 * given to cvr_renderer_create. */
cvr_status cvr_renderer_set_view(cvr_renderer *r, const cvr_camera *cam, cvr_order_method order);

/** Render the current view: queue the selected cells' primitives, back to front, into raster
 * (whose framebuffer should be the camera's size) and flush it (timed as render_s). select is
 * one byte per cell (nonzero = draw) or NULL for all. Sets the raster's blend function.
 * CVR_ERR_ARG for NULL tf/opts/raster or bad option values (negative or non-finite scales, an
 * unknown blend mode), CVR_ERR_UNSUPPORTED for blend exact without a float framebuffer or a
 * non-linear blend with depthless, CVR_ERR_STATE before a successful set_view; raster errors
 * are passed on. Counters' primitives count every pass (multipass: 3 per polygon). */
cvr_status cvr_renderer_draw(cvr_renderer *r, const cvr_tf *tf, const cvr_render_opts *opts,
                             cvr_raster *raster, const uint8_t *select);

/** Seconds taken by the last set_view (sort, structures) and the last draw (render). */
typedef struct cvr_render_timings {
    double sort_s;        /**< visibility sort (Table 1: "Visibility Sort") */
    double structures_s;  /**< per-view structures ("Making Data Structures"); 0 for depthless */
    double render_s;      /**< drawing incl. the raster flush ("Single-Pass Rendering") */
    double load_s;        /**< load-time structures built by cvr_renderer_create */
} cvr_render_timings;
/** The timings into *t. */
void cvr_renderer_timings(const cvr_renderer *r, cvr_render_timings *t);

/** Counts since creation, and what the last draw did. */
typedef struct cvr_render_counters {
    uint64_t views;            /**< successful set_view calls */
    uint64_t structure_builds; /**< per-view structure builds (0 forever for depthless) */
    uint64_t draws;            /**< successful draw calls */
    uint64_t cells_drawn;      /**< last draw: cells that emitted primitives */
    uint64_t cells_skipped;    /**< last draw: ordered cells left out (unselected, behind the eye) */
    uint64_t primitives;       /**< last draw: primitives queued */
} cvr_render_counters;
/** The counters into *c. */
void cvr_renderer_counters(const cvr_renderer *r, cvr_render_counters *c);

/** MS7: which cell drew a primitive (for `cvr pick`). While recording is on (default off), each
 * draw notes, for every cell that submitted primitives, the raster's numbers of them
 * (cvr_raster_primitive_count, R24: first .. first + count - 1, contiguous, in drawing order),
 * at most 32 bytes per ordered cell; turning it off frees that. cvr_renderer_draw then fails
 * with CVR_ERR_NOMEM when that memory is not available. */
typedef struct cvr_cell_primitives {
    uint32_t cell;     /**< the cell (cvr/grid.h numbering) */
    uint64_t position; /**< its place in the view's visibility order (cvr_renderer_order) */
    uint64_t first;    /**< its primitives' numbers: first .. first + count - 1 */
    uint64_t count;    /**< how many primitives it submitted */
} cvr_cell_primitives;
/** Turn MS7's recording on (1) or off (0, which frees its memory). */
cvr_status cvr_renderer_record_cells(cvr_renderer *r, int on); /* CVR_ERR_ARG for NULL */
/** 1 and *out (when not NULL) the cell whose primitives include `primitive` in the last draw;
 * 0 when no cell of it drew that primitive (drawn by someone else, before or after), when
 * recording was off or the draw failed, or for NULL. */
int cvr_renderer_cell_of_primitive(const cvr_renderer *r, uint64_t primitive, cvr_cell_primitives *out);

/** The last visibility order (back to front) and its cycle count; NULL/0 before a view. */
const uint32_t *cvr_renderer_order(const cvr_renderer *r, size_t *count, size_t *cycles);

/** Threads for building per-view structures (incoherent, tetra; other methods ignore it):
 * 0 = all online cores (the default), else 1..256. Structures and images are the same bytes for
 * any count. CVR_ERR_ARG outside 0..256. */
cvr_status cvr_renderer_set_threads(cvr_renderer *r, int threads);

/** @struct cvr_degenerate_report
 * Cells of the last view that the incoherent method's sweep rejected (outside the paper's
 * assumptions of section 2.4, or an inconsistent sweep) and drew by the arrangement's fallback,
 * and the size of the view's structures. */
#define CVR_DEGENERATE_LIST 32 /**< the most cells a cvr_degenerate_report lists */
typedef struct cvr_degenerate_report {
    uint64_t degenerate;   /**< cells rejected by the sweep */
    uint64_t hull_fan;     /**< of those, drawn as the hull fanned around its centroid (approximate
                            * thickness); the others by the sweep without the assumption checks */
    size_t listed;         /**< cell[0..listed): the first rejected cells in visibility order,
                            * then sorted ascending */
    uint32_t cell[CVR_DEGENERATE_LIST]; /**< the listed cells */
    /** @{ */
    uint64_t polygons, vertices; /**< per-view structures: polygons and polygon vertices */
    /** @} */
} cvr_degenerate_report;
/** The last view's report into *out; CVR_ERR_UNSUPPORTED for a method other than incoherent,
 * CVR_ERR_STATE before a view. */
cvr_status cvr_renderer_degenerate(const cvr_renderer *r, cvr_degenerate_report *out);

#ifdef __cplusplus
}
#endif
#endif
