/** @file cvr/raster.h
 * @brief The SGI VGX polygon pipeline in software: an RGBA framebuffer with 8-bit channels and a
 * float32 "shadow" framebuffer beside it, Gouraud scan conversion on a fixed sub-pixel grid with a
 * fill rule, IRIS GL blendfunction factors, precision counters.
 * @code{.unparsed}
 * cvr/raster.h — the SGI VGX polygon pipeline in software: an RGBA framebuffer with
 * 8-bit channels and a float32 "shadow" framebuffer beside it, Gouraud scan conversion on
 * a fixed sub-pixel grid with a fill rule, IRIS GL blendfunction factors, precision counters.
 * Window coordinates: origin at the lower left, pixel (i, j) centred at (i+0.5, j+0.5).
 * Framebuffer rows are stored bottom row first (row 0 is y in [0,1)).
 * @endcode */
#ifndef CVR_RASTER_H
#define CVR_RASTER_H

#include "cvr/status.h"
#include "cvr/image.h"
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Which buffers a framebuffer holds. */
typedef enum cvr_fb_mode {
    CVR_FB_U8 = 1,   /**< 8-bit RGBA, the VGX mode */
    CVR_FB_F32 = 2,  /**< float32 RGBA shadow buffer */
    CVR_FB_BOTH = 3  /**< both at once, same fragments */
} cvr_fb_mode;

/** IRIS GL blendfunction factors. */
typedef enum cvr_blend_factor {
    CVR_BF_ZERO = 0, CVR_BF_ONE,
    CVR_BF_SC, CVR_BF_MSC,   /**< source colour, 1 - source colour */
    CVR_BF_DC, CVR_BF_MDC,   /**< destination colour, 1 - destination colour */
    CVR_BF_SA, CVR_BF_MSA,   /**< source alpha, 1 - source alpha */
    CVR_BF_DA, CVR_BF_MDA,   /**< destination alpha, 1 - destination alpha */
    CVR_BF_COUNT
} cvr_blend_factor;
/** @var CVR_BF_ZERO
 * The constant 0. */
/** @var CVR_BF_ONE
 * The constant 1. */
/** @var CVR_BF_SC
 * Source colour (per channel; for the alpha channel the source alpha). */
/** @var CVR_BF_DC
 * Destination colour (per channel; for the alpha channel the destination alpha). */
/** @var CVR_BF_SA
 * Source alpha. */
/** @var CVR_BF_DA
 * Destination alpha. */
/** @var CVR_BF_COUNT
 * The number of factors (not a factor). */

/** Rule for the product of two 8-bit values in the blender. */
typedef enum cvr_product_rule {
    CVR_PRODUCT_ROUND = 0, /**< exact round-to-nearest of a*b/255 (default) */
    CVR_PRODUCT_TRUNC = 1  /**< hardware-style truncation (c*(f+1)) >> 8, c colour, f factor: exact for
                              factors zero and one (src/raster/raster_internal.h R13) */
} cvr_product_rule;

/** A vertex as the raster takes it: window position and colour. */
typedef struct cvr_vertex {
    /** @{ */
    float x, y, z;       /**< window coordinates */
    /** @} */
    /** @{ */
    float r, g, b, a;    /**< colour in [0, 1] (clamped) */
    /** @} */
} cvr_vertex;

/** A framebuffer (opaque): width x height RGBA, 8-bit and/or float, bottom row first. */
typedef struct cvr_fb cvr_fb;
/** A framebuffer of width x height in `mode`, cleared to 0. CVR_ERR_DIMS outside 1..16384 per side, CVR_ERR_LIMIT over the context's max_pixels
 * (cvr/limits.h). */
cvr_status cvr_fb_create(cvr_ctx *ctx, int width, int height, cvr_fb_mode mode, cvr_fb **out);
/** Free a framebuffer; accepts NULL. */
void cvr_fb_destroy(cvr_fb *fb);
/** Its width and height. */
void cvr_fb_size(const cvr_fb *fb, int *width, int *height);
/** The buffers it holds. */
cvr_fb_mode cvr_fb_get_mode(const cvr_fb *fb);
/** Clear to a colour (8-bit buffer: round-to-nearest of c*255). */
void cvr_fb_clear(cvr_fb *fb, float r, float g, float b, float a);
/** Pixel data, bottom row first, 4 channels; NULL when that buffer is absent. */
const uint8_t *cvr_fb_u8(const cvr_fb *fb);
/** The float buffer, as cvr_fb_u8 (NULL without one). */
const float *cvr_fb_f32(const cvr_fb *fb);
/** Copy a buffer out as a top-row-first image (allocates img). */
cvr_status cvr_fb_to_image(cvr_ctx *ctx, const cvr_fb *fb, cvr_pixel_type which, cvr_image *img);

/** R16b: the value of cvr_raster_stats.lost from a raster whose framebuffer is not CVR_FB_BOTH.
 * A lost fragment is one that left the 8-bit pixel unchanged while the float one changed (R16):
 * counting it needs both buffers, so a raster with only one does not count it and says so with
 * this value (it never reports a smaller count as the loss, nor 0). */
#define CVR_RASTER_NOT_COUNTED UINT64_MAX

/** Precision accounting. */
typedef struct cvr_raster_stats {
    uint64_t primitives;   /**< primitives submitted */
    uint64_t fragments;    /**< fragments generated (pixels covered) */
    uint64_t lost;         /**< fragments that left the 8-bit pixel unchanged while the float one changed;
                                CVR_RASTER_NOT_COUNTED without both buffers (R16b) */
    uint64_t saturated;    /**< fragments where the 8-bit blend clamped at 255 */
    uint64_t dropped;      /**< primitives dropped: a non-finite value or |x|,|y| > 2^20 */
} cvr_raster_stats;

/** The emulated pipeline (opaque): state, the queue of primitives, the thread pool, counters. */
typedef struct cvr_raster cvr_raster;
/** A pipeline drawing into fb (fb must outlive it). Threads: 0 = all cores. */
cvr_status cvr_raster_create(cvr_ctx *ctx, cvr_fb *fb, cvr_raster **out);
/** Free a raster (what is still queued is not drawn); accepts NULL. */
void cvr_raster_destroy(cvr_raster *r);

/** State; recorded in order with primitives, so it may change between primitives. */
cvr_status cvr_raster_blend(cvr_raster *r, cvr_blend_factor src, cvr_blend_factor dst);
/** 4 x 4 Bayer dithering of the 8-bit fragment on (1) or off (0, the default); in order with the
 * primitives. */
cvr_status cvr_raster_dither(cvr_raster *r, int on);
/** The 8-bit product rule (default CVR_PRODUCT_ROUND); in order with the primitives. CVR_ERR_ARG
 * for an unknown rule. */
cvr_status cvr_raster_product_rule(cvr_raster *r, cvr_product_rule rule);
/** Threads that draw at the next flush: 0 = all cores (the default), else 1..256; the image and
 * the counters are the same for any count. CVR_ERR_ARG outside 0..256. */
cvr_status cvr_raster_threads(cvr_raster *r, int threads);
/** R21, exact alpha (float buffer only: beyond what the VGX could do). While on, polygons submitted
 * with cvr_raster_polygon_depth give their float-buffer fragments the alpha
 *     opacity_scale · (1 − exp(−t)),   t = the per-vertex optical depths interpolated linearly in
 * screen space (the barycentrics of the float colours), clamped to [0, 1]; colours stay Gouraud.
 * The 8-bit buffer (CVR_FB_BOTH) still gets the vertex alpha (the linear, hardware result), and
 * every other primitive is unaffected. Default off, scale 1. CVR_ERR_UNSUPPORTED when turned on
 * for a framebuffer without a float buffer (CVR_FB_U8); CVR_ERR_ARG for a negative or non-finite
 * scale. */
cvr_status cvr_raster_exact_alpha(cvr_raster *r, int on, float opacity_scale);

/** Primitives, queued in submission order and drawn by cvr_raster_flush. */
cvr_status cvr_raster_triangle(cvr_raster *r, const cvr_vertex *v0, const cvr_vertex *v1, const cvr_vertex *v2);
/** A convex polygon of n vertices (3..1024), drawn as the fan (v0 v1 v2) (v0 v2 v3) ... */
cvr_status cvr_raster_polygon(cvr_raster *r, int n, const cvr_vertex *v); /* convex, drawn as a fan */
/** cvr_raster_polygon with 4 vertices. */
cvr_status cvr_raster_quad(cvr_raster *r, const cvr_vertex v[4]);
/** cvr_raster_polygon with an optical depth per vertex (depth[0..n-1], negative counts as 0),
 * used only while exact alpha is on and there is a float buffer (R21; a non-finite depth then
 * drops the primitive as R3); otherwise exactly cvr_raster_polygon. CVR_ERR_ARG for NULL depth. */
cvr_status cvr_raster_polygon_depth(cvr_raster *r, int n, const cvr_vertex *v, const float *depth);
/** @fn cvr_status cvr_raster_mesh(cvr_raster *r, int nv, const cvr_vertex *v, int np, const uint8_t *count, const uint8_t *index)
 * A small indexed mesh: np convex polygons, polygon p having count[p] vertices whose indices
 * into v[0..nv) follow in index[] (polygon after polygon). The same as cvr_raster_polygon for
 * each polygon in order, with the polygon's vertices gathered, except that a polygon of fewer
 * than 3 vertices is skipped (not counted) instead of an error, and each vertex is snapped and
 * quantised once for all the polygons that use it. 1 <= nv <= CVR_MESH_MAX_VERTS; an index
 * >= nv is CVR_ERR_ARG (polygons before it were drawn). */
#define CVR_MESH_MAX_VERTS 256 /**< the most vertices of one cvr_raster_mesh */
cvr_status cvr_raster_mesh(cvr_raster *r, int nv, const cvr_vertex *v, int np, const uint8_t *count,
                           const uint8_t *index);
/** A point: the pixel floor of the snapped position. */
cvr_status cvr_raster_point(cvr_raster *r, const cvr_vertex *v);
/** R10b: 1 when the bounding box of the n vertices as snapped (R2) holds no pixel centre of the
 * framebuffer, so that no triangle or polygon with vertices among them can give a fragment
 * (R7: a covered pixel's centre lies in its triangle, which lies in that box): a caller may
 * skip such primitives, which changes only the count of primitives submitted. 0 otherwise,
 * and 0 when a vertex is not finite or outside the guard band (R3: such primitives are
 * dropped and counted, not culled), for n < 1, or for a NULL argument. */
int cvr_raster_covers_none(const cvr_raster *r, int n, const cvr_vertex *v);
/** A one-pixel-wide line by an exact integer DDA along the major axis, half-open (rule R20 of
 * src/raster/raster_triangle.c), so a monotone polyline repeats no pixel at its joints. */
cvr_status cvr_raster_line(cvr_raster *r, const cvr_vertex *v0, const cvr_vertex *v1);

/** Draw everything queued (with the configured threads), then empty the queue. With 2 or more
 * threads, full chunks of the queue are drawn by a worker pool while more is queued: read or
 * clear the framebuffer only after cvr_raster_flush has returned. */
cvr_status cvr_raster_flush(cvr_raster *r);

/** Counters of the last flush and totals since creation. lost is CVR_RASTER_NOT_COUNTED in both
 * unless the framebuffer is CVR_FB_BOTH (R16b). */
void cvr_raster_get_stats(const cvr_raster *r, cvr_raster_stats *last, cvr_raster_stats *total);

/** R24: primitives submitted since creation, flushed or not: the number the next primitive will
 * get. Every call of cvr_raster_triangle, _polygon, _polygon_depth, _quad, _point, _line counts
 * one, and cvr_raster_mesh one per polygon of 3 or more vertices, dropped (R3) and culled
 * (R10b) ones included (the stats' primitives). 0 for NULL. */
uint64_t cvr_raster_primitive_count(const cvr_raster *r);

/* ---- Precision tracing (src/raster/raster_trace.c, R23-R26) ----
 * A trace, attached to a raster, records where precision goes: (a) a lost-fragment map, the
 * number of lost fragments (R16, the stats' lost counter) at each pixel, and (b) a probe of one
 * pixel, every fragment that reaches it in drawing order with the values the blender saw and
 * wrote. R23: while a trace is attached every fragment takes the reference fragment path (the
 * general blend of R11-R16, which the fast kernels of R18/R22 are bit-equal to), so the image
 * bytes and the counters are the same as without a trace, for any thread count; only slower.
 * Each pixel is written by one thread (R4), so the map and the records are the same for any
 * thread count. Like the stats' lost counter (R16b), the lost-fragment map and the probe's lost
 * flags need both buffers: with one the map is not kept (R25b) and each flag reads
 * CVR_TRACE_LOST_NOT_COUNTED (R26b), never a smaller count. */
/** A precision trace (opaque): a lost-fragment map and/or a one-pixel probe. */
typedef struct cvr_trace cvr_trace;

/** What a trace records; start from CVR_TRACE_OPTS_INIT. */
typedef struct cvr_trace_opts {
    int lost_map;         /**< 1: keep the lost-fragment map */
    int probe;            /**< 1: record the fragments of pixel (probe_x, probe_y) */
    /** @{ */
    int probe_x, probe_y; /**< column from the left; window row from the bottom (framebuffer
                           * order), or image row from the top with probe_from_top */
    /** @} */
    int probe_from_top;   /**< 1: probe_y counts from the top row, as a written image does */
    size_t probe_cap;     /**< records kept, 1..CVR_TRACE_MAX_RECORDS; 0: CVR_TRACE_DEFAULT_RECORDS */
} cvr_trace_opts;
#define CVR_TRACE_OPTS_INIT {0, 0, 0, 0, 0, 0}         /**< nothing recorded */
#define CVR_TRACE_DEFAULT_RECORDS 65536                /**< probe records kept when probe_cap is 0 */
#define CVR_TRACE_MAX_RECORDS ((size_t)1 << 24)        /**< the largest probe_cap */

/** R26b: cvr_trace_frag.lost from a raster whose framebuffer is not CVR_FB_BOTH: the loss is not
 * counted there (R16b), so the flag says neither lost (1) nor kept (0). */
#define CVR_TRACE_LOST_NOT_COUNTED 2

/** One fragment of the probed pixel (R26). Without an 8-bit buffer its u8 fields are 0, without
 * a float buffer its float fields. */
typedef struct cvr_trace_frag {
    uint64_t primitive;        /**< R24: the primitive's number (cvr_raster_primitive_count before it) */
    uint8_t src_factor;        /**< source blend factor in force (cvr_blend_factor) */
    uint8_t dst_factor;        /**< destination blend factor in force */
    uint8_t lost;              /**< R16: 1 lost, 0 not; CVR_TRACE_LOST_NOT_COUNTED without both buffers (R26b) */
    uint8_t saturated;         /**< counted as saturated (an 8-bit channel, or float-only a sum > 1) */
    uint8_t src8[4];           /**< the 8-bit fragment RGBA as blended (dithered when on, R17) */
    uint8_t before8[4];        /**< the 8-bit pixel before the fragment */
    uint8_t after8[4];         /**< the 8-bit pixel after the fragment */
    float srcf[4];             /**< the float fragment RGBA (R6f; R21 alpha when exact) */
    float beforef[4];          /**< the float pixel before the fragment */
    float afterf[4];           /**< the float pixel after the fragment */
} cvr_trace_frag;

/** What the probe holds: the pixel in window coordinates (x, y bottom row 0), the fragments that
 * reached it while attached, and the first `kept` of them (kept < fragments: truncated at the
 * cap, or an allocation failed: nomem 1). frag stays valid until the trace is attached again
 * or destroyed. */
typedef struct cvr_trace_probe {
    /** @{ */
    int x, y;                  /**< the pixel, window coordinates (bottom row 0) */
    /** @} */
    uint64_t fragments;        /**< fragments that reached it while attached */
    size_t kept;               /**< records in frag (the first `kept` fragments) */
    int nomem;                 /**< 1 when recording stopped because an allocation failed */
    const cvr_trace_frag *frag; /**< the records, in drawing order */
} cvr_trace_probe;

/** A trace with nothing recorded; it takes its size from the first framebuffer it is attached
 * to. CVR_ERR_ARG for NULL, a negative probe coordinate or a cap over CVR_TRACE_MAX_RECORDS. */
cvr_status cvr_trace_create(cvr_ctx *ctx, const cvr_trace_opts *opts, cvr_trace **out);
/** Free a trace (detach it first); accepts NULL. */
void cvr_trace_destroy(cvr_trace *t); /* accepts NULL */
/** Attach t (NULL: detach). Everything queued before is drawn first, so the trace sees exactly
 * the primitives submitted while it is attached; it stays attached across flushes and keeps
 * what it recorded across detach and attach (one raster at a time; t must outlive the
 * attachment). The first attachment allocates the map (4 bytes per pixel; only with both
 * buffers, R25b: an attachment without them drops it); CVR_ERR_DIMS when
 * the framebuffer's size differs from the trace's, CVR_ERR_ARG when the probed pixel is outside
 * it, CVR_ERR_NOMEM. */
cvr_status cvr_raster_set_trace(cvr_raster *r, cvr_trace *t);
/** R25: the map, width x height counts, bottom row first like the framebuffer (each count
 * saturates at UINT32_MAX); NULL without lost_map, before the first attachment, or (R25b) once
 * the trace was attached to a raster without both buffers (CVR_FB_BOTH), where no fragment's loss
 * is counted (R16b). Read it after cvr_raster_flush. */
const uint32_t *cvr_trace_lost_map(const cvr_trace *t, int *width, int *height);
/** The probe; CVR_ERR_ARG for NULL, CVR_ERR_STATE when the trace has no probe or was never
 * attached. Read it after cvr_raster_flush. */
cvr_status cvr_trace_get_probe(const cvr_trace *t, cvr_trace_probe *out);

#ifdef __cplusplus
}
#endif
#endif
