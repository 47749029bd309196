/** @file cvr/raycast.h
 * @brief The reference oracle: exact ray integration through a curvilinear grid in double
 * precision, the ground truth the paper's projection methods are measured against.
 * @code{.unparsed}
 * cvr/raycast.h — the reference oracle: exact ray integration through a curvilinear grid in
 * double precision, the ground truth the paper's projection methods are measured against.
 *
 * Model (what "exact" means here):
 *   - Optics: emission plus absorption. Along a ray, colour C(s) and extinction tau(s) come from
 *     the transfer function of the scalar at distance s (tau = opacity / unit_distance per world
 *     unit, the convention of transfer.h), and
 *         I = ∫ C(s) tau(s) exp(-∫0^s tau) ds,   alpha = 1 - exp(-∫ tau),
 *     composited front to back, then over the background.
 *   - Geometry: every hexahedron is split into the six tetrahedra around its corner-0/corner-7
 *     diagonal (the Kuhn split, conforming between neighbouring cells of a structured grid); the
 *     scalar is linear in each tetrahedron (the grid's point values at its corners). Degenerate
 *     cells need no care: tetrahedra of zero volume contribute zero length.
 *   - Rays enter through boundary faces (grid faces with no neighbour, or next to a blanked cell)
 *     and walk face to face; every entry of a nonconvex grid (ogrid) is walked and composited in
 *     order. A perspective eye inside the grid (a placed camera, view.h V7) is located once per
 *     view and every ray starts there, integrated from the eye (raycast.c E1-E4); an eye in a
 *     blanked cell or in a hole of the grid is outside the medium. Edge and vertex hits are decided by exact orientation predicates with one symbolic
 *     perturbation of the ray, so shared edges are classified alike by every face: no gaps, no
 *     double counting, never NaN.
 *   - Along each tetrahedron segment the scalar is linear; the segment is split at the transfer
 *     function's breakpoints and each piece (colour and extinction linear in distance) is
 *     integrated in closed form (erfcx / Dawson, a series when the extinctions nearly agree);
 *     integration error below 1e-13 relative (tests/test_ray_integrate.c measures it).
 *   - Pixels: the ray through window point (x, y) of cvr_camera_ray (orthographic or
 *     perspective); with supersample n, n x n rays at (i + (a+0.5)/n, j + (b+0.5)/n), averaged
 *     (box filter). A ray stops early when its transmittance drops below min_transmittance
 *     (the neglected light is at most that fraction).
 *   - Output: a CVR_PIXEL_F32 cvr_image, top row first, PREMULTIPLIED RGBA already composited
 *     over the background: rgb = I + T bg.rgb bg.a, a = (1 - T) + T bg.a (T = transmittance).
 * Results are bit-identical for any thread count (rows are independent; no shared sums).
 * @endcode */
#ifndef CVR_RAYCAST_H
#define CVR_RAYCAST_H

#include "cvr/status.h"
#include "cvr/grid.h"
#include "cvr/image.h"
#include "cvr/transfer.h"
#include "cvr/view.h"
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Options of the oracle; start from CVR_RAYCAST_OPTS_INIT. */
typedef struct cvr_raycast_opts {
    double unit_distance;     /**< u: tau = opacity / u per world unit; <= 0: the grid's default,
                               * bounding-box diagonal / 8 (as cvr_renderer_default_unit_distance) */
    int supersample;          /**< 1..16: n x n rays per pixel, box filter */
    int threads;              /**< 0 = all online cores, else 1..256 (rows are shared out) */
    double background[4];     /**< straight (not premultiplied) RGBA, each in [0, 1] */
    double min_transmittance; /**< in [0, 1): stop a ray below this transmittance; 0 = never */
    /** Optional progress hook, called after each finished image row (serialised, from a worker
     * thread): rows_done of rows_total. The library itself never prints. */
    void (*progress)(void *user, int rows_done, int rows_total);
    void *progress_user;      /**< passed to progress as `user` */
    double intensity; /**< >= 0: scale of the TF colour (render's intensity), not clamped */
    double opacity;   /**< >= 0: scale of the TF extinction (render's opacity) */
} cvr_raycast_opts;
/** Unit distance 1, one ray per pixel, all cores, a transparent black background, rays stopped
 * below 1e-12 transmittance, no progress hook, intensity and opacity 1. */
#define CVR_RAYCAST_OPTS_INIT {1.0, 1, 0, {0.0, 0.0, 0.0, 0.0}, 1e-12, NULL, NULL, 1.0, 1.0}

/** What a render or a trace did. */
typedef struct cvr_raycast_stats {
    uint64_t rays;     /**< rays cast */
    uint64_t rays_hit; /**< rays that entered the grid at least once */
    uint64_t entries;  /**< boundary entries walked (more than rays_hit in nonconvex grids) */
    uint64_t tets;     /**< tetrahedron segments walked */
    uint64_t pieces;   /**< integrated pieces with nonzero extinction */
    uint64_t lost;     /**< walks that ended without reaching a boundary face (expected 0) */
    double seconds;    /**< wall time of the render (0 for single traces) */
} cvr_raycast_stats;

/** A ray caster bound to a finalized grid (which must outlive it): the boundary triangles and
 * split tables. Errors: CVR_ERR_ARG (NULL), CVR_ERR_NOMEM, CVR_ERR_UNSUPPORTED (a coordinate
 * beyond 1e100 in magnitude, outside the range of the exact predicates), CVR_ERR_LIMIT (the
 * boundary triangles over max_view_bytes, cvr/limits.h). */
typedef struct cvr_raycaster cvr_raycaster;
/** The ray caster of g into *out (the errors are listed at cvr_raycaster). */
cvr_status cvr_raycaster_create(cvr_ctx *ctx, const cvr_grid *g, cvr_raycaster **out);
/** Free a ray caster; accepts NULL. */
void cvr_raycaster_destroy(cvr_raycaster *rc); /* accepts NULL */
/** Number of boundary triangles (2 per boundary quad of an unblanked cell). */
size_t cvr_raycaster_num_boundary_tris(const cvr_raycaster *rc);

/** Render the view into *out (allocated here as CVR_PIXEL_F32, cam->width x cam->height; free
 * with cvr_image_free). A normalized tf must be bound with cvr_tf_set_range first. opts NULL =
 * CVR_RAYCAST_OPTS_INIT; stats may be NULL. Errors: CVR_ERR_ARG (NULL, bad option: unit
 * distance not finite, supersample outside 1..16, threads outside 0..256, background,
 * min_transmittance, intensity or opacity out of range, camera size outside 1..16384),
 * CVR_ERR_NOMEM, CVR_ERR_LIMIT (the image over max_pixels, the per-view arrays over
 * max_view_bytes; cvr/limits.h). (Threads that cannot be started leave their rows to the others.) */
cvr_status cvr_raycaster_render(cvr_ctx *ctx, const cvr_raycaster *rc, const cvr_tf *tf, const cvr_camera *cam,
                                const cvr_raycast_opts *opts, cvr_image *out, cvr_raycast_stats *stats);

/** The same render in double precision, the oracle's own numbers before they are stored as float
 * (rule R11 of src/oracle/raycast.c): into the caller's out[0 .. out_len) of doubles, which must
 * hold cam->width * cam->height * 4 (RGBA interleaved, top row first, premultiplied as above).
 * Each value rounded to float is exactly the value cvr_raycaster_render stores. Errors as
 * cvr_raycaster_render, and CVR_ERR_ARG for a NULL out or out_len too small (then nothing is
 * written); after another failure out's contents are unspecified. */
cvr_status cvr_raycaster_render_f64(cvr_ctx *ctx, const cvr_raycaster *rc, const cvr_tf *tf, const cvr_camera *cam,
                                    const cvr_raycast_opts *opts, double *out, size_t out_len,
                                    cvr_raycast_stats *stats);

/** One ray from origin along dir (normalised here; distances are world units), integrated from
 * the origin: an origin outside the grid's box takes the entries at t > 0; one inside walks every
 * entry, behind it too, and integrates from t = 0 (E4), so the ray may start inside the grid;
 * every boundary triangle is tested (no binning). rgba receives the premultiplied
 * result over opts->background. CVR_ERR_ARG for NULLs, bad options or a zero / non-finite ray. */
cvr_status cvr_raycaster_trace(cvr_ctx *ctx, const cvr_raycaster *rc, const cvr_tf *tf, const cvr_raycast_opts *opts,
                               const double origin[3], const double dir[3], double rgba[4], cvr_raycast_stats *stats);

/** Point location (E1): *cell = the cell holding p (the cell of the tetrahedron of the split that
 * holds it, found by a walk from the grid's boundary with the exact predicates), or -1 when p lies
 * outside the medium (outside the grid, in a hole of a nonconvex grid, or in a blanked cell). A
 * point on a face shared by several cells gets one of them; one on the grid's boundary surface
 * (to rounding) may be reported either way. CVR_ERR_ARG for NULLs or a non-finite
 * p, CVR_ERR_NOMEM. Since 0.3. */
cvr_status cvr_raycaster_locate(cvr_ctx *ctx, const cvr_raycaster *rc, const double p[3], ptrdiff_t *cell);

/** Convenience: create, render, destroy. */
cvr_status cvr_raycast_render(cvr_ctx *ctx, const cvr_grid *g, const cvr_tf *tf, const cvr_camera *cam,
                              const cvr_raycast_opts *opts, cvr_image *out, cvr_raycast_stats *stats);
/** Convenience: create, render in double precision (cvr_raycaster_render_f64), destroy. */
cvr_status cvr_raycast_render_f64(cvr_ctx *ctx, const cvr_grid *g, const cvr_tf *tf, const cvr_camera *cam,
                                  const cvr_raycast_opts *opts, double *out, size_t out_len, cvr_raycast_stats *stats);

/** The closed-form piece integral (ray_integrate.c). For a piece of length D whose extinction
 * goes linearly from tau0 to tau1 and colour from C0 to C1, with a0 = tau0 D, a1 = tau1 D
 * (optical depths, >= 0): emitted light E = C0 w[0] + C1 w[1], opacity w[2] = 1 - exp(-(a0+a1)/2),
 * transmittance w[3] = exp(-(a0+a1)/2); w[0] + w[1] = w[2] up to rounding. */
void cvr_ray_piece_weights(double a0, double a1, double w[4]);

#ifdef __cplusplus
}
#endif
#endif
