/* renderer.c — the public renderer handle (cvr/method.h): owns one projection method instance
 * and a visibility order; set_view = sort (section 3.1) + per-view structures, draw = rendering,
 * each timed separately as Table 1 of the paper splits them (section 6). Also the method name
 * table and the tests' windows into a method's per-view data. The top of the methods stage: it
 * calls the methods through their vtables; no method calls back.
 * Validates the blend mode (section 3.2; the passes are in method_blend.c). Omits the banded/box
 * selections that feed `select`. */
#include "method_internal.h"
#include "core/ctx_internal.h"
#include "raster/raster_internal.h"
#include "view/view_internal.h"
#include "order/order_internal.h"
#include "renderer_hooks.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* The method table: index = cvr_method_id. Later methods are appended here. */
static const cvr__method_vtable *const methods[CVR_METHOD_COUNT] = {
    &cvr__method_depthless,
    &cvr__method_faces_depth,
    &cvr__method_splat,
    &cvr__method_incoherent,
    &cvr__method_tetra,
};


struct cvr_renderer {
    cvr_ctx *ctx;
    const cvr_grid *grid;
    const cvr__method_vtable *vt;
    void *m;
    cvr_order *order;
    cvr_camera cam;
    int have_view;
    const uint32_t *cells;
    size_t count, cycles;
    cvr_render_timings t;
    cvr_render_counters c;
    /* MS7: which cell drew which primitives in the last draw (cvr_renderer_record_cells) */
    int rec_on, rec_valid;
    cvr_cell_primitives *spans; /* cells that submitted primitives, in drawing order */
    size_t nspans, aspans;
    double row_cost; /* MS11b: a row's cost against a cell's in the parallel draw's division */
    int b7_off;      /* H7 (renderer_hooks.h): rule B7 switched off for measurements */
    /* H8 (renderer_hooks.h): a draw in runs — its arguments, cells drawn and given, start time */
    int run_on;
    cvr__draw_args run_a;
    uint64_t run_drawn;
    size_t run_count;
    double run_t0;
    /* MS12: a view whose visibility order is not computed yet (depthless), its order method, and
     * the non-blank cells in index order (the unordered draw's list, made on first use) */
    int order_deferred;
    cvr_order_method order_method;
    uint32_t *index_cells;
    size_t index_count;
};

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static const char *const blend_names[3] = {"linear", "multipass", "exact"};

const char *cvr_blend_name(cvr_blend_mode b)
{
    if ((int)b < 0 || (int)b > 2) return NULL;
    return blend_names[b];
}

cvr_status cvr_blend_from_name(cvr_ctx *ctx, const char *name, cvr_blend_mode *out)
{
    if (!name || !out) return cvr__error(ctx, CVR_ERR_ARG, "blend: NULL argument");
    for (int i = 0; i < 3; i++)
        if (strcmp(blend_names[i], name) == 0) {
            *out = (cvr_blend_mode)i;
            return CVR_OK;
        }
    return cvr__error(ctx, CVR_ERR_ARG, "blend: unknown mode '%s' (known: linear, multipass, exact)", name);
}

static const char *const vertex_colour_names[4] = {"mean", "integral", "integral-premul", "integral-refined"};

const char *cvr_vertex_colour_name(cvr_vertex_colour v)
{
    if ((int)v < 0 || (int)v > 3) return NULL;
    return vertex_colour_names[v];
}

cvr_status cvr_vertex_colour_from_name(cvr_ctx *ctx, const char *name, cvr_vertex_colour *out)
{
    if (!name || !out) return cvr__error(ctx, CVR_ERR_ARG, "vertex colour: NULL argument");
    for (int i = 0; i < 4; i++)
        if (strcmp(vertex_colour_names[i], name) == 0) {
            *out = (cvr_vertex_colour)i;
            return CVR_OK;
        }
    return cvr__error(ctx, CVR_ERR_ARG, "vertex colour: unknown rule '%s' (known: mean, integral, integral-premul, integral-refined)", name);
}

const char *cvr_method_name(cvr_method_id m)
{
    if ((int)m < 0 || m >= CVR_METHOD_COUNT) return NULL;
    return methods[m]->name;
}

cvr_status cvr_method_from_name(cvr_ctx *ctx, const char *name, cvr_method_id *out)
{
    if (!name || !out) return cvr__error(ctx, CVR_ERR_ARG, "method: NULL argument");
    char list[256] = "";
    size_t len = 0;
    for (int i = 0; i < CVR_METHOD_COUNT; i++) {
        if (strcmp(methods[i]->name, name) == 0) {
            *out = (cvr_method_id)i;
            return CVR_OK;
        }
        size_t n = strlen(methods[i]->name);
        if (len + n + 3 < sizeof list) {
            if (len) { memcpy(list + len, ", ", 2); len += 2; }
            memcpy(list + len, methods[i]->name, n);
            len += n;
            list[len] = '\0';
        }
    }
    return cvr__error(ctx, CVR_ERR_ARG, "unknown method '%s' (known: %s)", name, list);
}

double cvr_renderer_default_unit_distance(const cvr_grid *g)
{
    if (!g) return 1.0;
    double lo[3], hi[3], d2 = 0.0;
    cvr_grid_bounds(g, lo, hi);
    for (int a = 0; a < 3; a++) d2 += (hi[a] - lo[a]) * (hi[a] - lo[a]);
    double d = sqrt(d2) / 8.0;
    return (d > 0.0 && isfinite(d)) ? d : 1.0;
}

/* ---- the handle ---- */

static cvr_status renderer_create(cvr_ctx *ctx, const cvr_grid *g, cvr_method_id m, int own_order, cvr_renderer **out);

cvr_status cvr_renderer_create(cvr_ctx *ctx, const cvr_grid *g, cvr_method_id m, cvr_renderer **out)
{
    return renderer_create(ctx, g, m, 1, out);
}

/* H8b (renderer_hooks.h): a renderer without an order of its own (made on a first set_view). */
cvr_status cvr__renderer_create_orderless(cvr_ctx *ctx, const cvr_grid *g, cvr_method_id m, cvr_renderer **out)
{
    return renderer_create(ctx, g, m, 0, out);
}

static cvr_status renderer_create(cvr_ctx *ctx, const cvr_grid *g, cvr_method_id m, int own_order, cvr_renderer **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "renderer: NULL output");
    *out = NULL;
    if (!g) return cvr__error(ctx, CVR_ERR_ARG, "renderer: NULL grid");
    if ((int)m < 0 || m >= CVR_METHOD_COUNT)
        return cvr__error(ctx, CVR_ERR_ARG, "renderer: unknown method id %d", (int)m);
    if (!g->finalized) return cvr__error(ctx, CVR_ERR_STATE, "renderer: grid is not finalized");
    cvr_renderer *r = calloc(1, sizeof *r);
    if (!r) return cvr__error(ctx, CVR_ERR_NOMEM, "renderer: out of memory");
    r->ctx = ctx;
    r->grid = g;
    r->vt = methods[m];
    r->row_cost = 0.5; /* MS11b: the first division counts a cell as about two of its rows */
    double t0 = now_s();
    cvr_status s = cvr__method_create(ctx, r->vt, g, &r->m);
    if (s == CVR_OK && own_order) s = cvr_order_create(ctx, g, &r->order);
    if (s != CVR_OK) {
        cvr_renderer_destroy(r);
        return s;
    }
    r->t.load_s = now_s() - t0;
    *out = r;
    return CVR_OK;
}

void cvr_renderer_destroy(cvr_renderer *r)
{
    if (!r) return;
    cvr__method_destroy(r->vt, r->m);
    cvr_order_destroy(r->order);
    free(r->index_cells);
    free(r->spans);
    free(r);
}

cvr_method_id cvr_renderer_method(const cvr_renderer *r) { return r ? r->vt->id : CVR_METHOD_COUNT; }

static cvr_status view_structures(cvr_renderer *r, double sort_s);

cvr_status cvr_renderer_set_view(cvr_renderer *r, const cvr_camera *cam, cvr_order_method order)
{
    if (!r) return CVR_ERR_ARG;
    if (!cam) return cvr__error(r->ctx, CVR_ERR_ARG, "renderer: NULL camera");
    if (r->run_on) return cvr__error(r->ctx, CVR_ERR_STATE, "renderer: a draw in runs (H8) is still open");
    r->have_view = 0;
    r->cells = NULL;
    r->count = 0;
    r->cam = *cam;
    double t0 = now_s();
    cvr_status os = r->order ? CVR_OK : cvr_order_create(r->ctx, r->grid, &r->order); /* H8b */
    if (os != CVR_OK) return os;
    r->order_deferred = 0;
    /* MS12: depthless has no per-view structures, and its additive draw into an 8-bit-only
     * framebuffer does not need the order (see unordered_ok): the sort waits for a draw or a
     * cvr_renderer_order that needs it. An unknown order method is refused here all the same. */
    if (r->vt->id == CVR_METHOD_DEPTHLESS && (order == CVR_ORDER_BFSDFS || order == CVR_ORDER_CENTROID)) {
        r->order_deferred = 1;
        r->order_method = order;
        r->cycles = 0;
        return view_structures(r, 0.0);
    }
    cvr__order_set_threads(r->order, cvr__resolve_threads(((const cvr__method_base *)r->m)->threads)); /* O10 */
    cvr_status s = cvr_order_compute(r->order, &r->cam, order, NULL);
    if (s != CVR_OK) return s;
    r->cells = cvr_order_cells(r->order, &r->count);
    r->cycles = cvr_order_cycles(r->order, NULL, 0);
    return view_structures(r, now_s() - t0);
}

/* MS12: the deferred order of the current view, computed now (its time counted as the sort's). */
static cvr_status order_now(cvr_renderer *r)
{
    if (!r->order_deferred || !r->have_view) return CVR_OK;
    const double t0 = now_s();
    cvr__order_set_threads(r->order, cvr__resolve_threads(((const cvr__method_base *)r->m)->threads)); /* O10 */
    cvr_status s = cvr_order_compute(r->order, &r->cam, r->order_method, NULL);
    if (s != CVR_OK) return s;
    r->order_deferred = 0;
    r->cells = cvr_order_cells(r->order, &r->count);
    r->cycles = cvr_order_cycles(r->order, NULL, 0);
    r->t.sort_s += now_s() - t0;
    return CVR_OK;
}

/* MS12: a draw may go in cell-index order when it only adds clamped 8-bit values: the depthless
 * additive variant (ONE/ONE, alpha 0, R11: out = min(255, s + d) since P(s, 255) = s under either
 * product rule) into a framebuffer with the 8-bit buffer alone. Clamped addition of non-negative
 * integers commutes (min(255, min(255, d + a) + b) = min(255, d + a + b)), and each fragment's
 * 8-bit colour depends on its triangle and pixel alone, so every pixel gets the same bytes in
 * any cell order. Not with a float buffer (float sums depend on their order), a trace (R23
 * records fragments in order), MS7's record (positions in the visibility order) or a raster that
 * counts lost fragments (both buffers: cvr_raster_get_stats says NOT_COUNTED otherwise). The
 * "saturated" counter counts fragments whose sum was clamped, which depends on the order: it
 * may differ from the ordered draw's (docs/methods.md, "Depthless's draw"). */
static int unordered_ok(const cvr_renderer *r, const cvr_render_opts *opts, const cvr_raster *raster)
{
    if (r->vt->id != CVR_METHOD_DEPTHLESS || opts->variant != CVR_DEPTHLESS_ADDITIVE || r->rec_on) return 0;
    if (!cvr__raster_has_u8(raster) || cvr__raster_traced(raster)) return 0;
    cvr_raster_stats last;
    cvr_raster_get_stats(raster, &last, NULL);
    return last.lost == CVR_RASTER_NOT_COUNTED; /* R16b: not counted = not both buffers */
}

/* MS12: the grid's non-blank cells in index order (the cells an order holds without a selection:
 * cvr_order_compute skips blanked ones), made once; NULL when out of memory. */
static const uint32_t *index_order(cvr_renderer *r, size_t *count)
{
    if (!r->index_cells) {
        const size_t n = r->grid->ncells;
        uint32_t *c = malloc((n ? n : 1) * sizeof *c);
        if (!c) return NULL;
        size_t k = 0;
        for (size_t q = 0; q < n; q++)
            if (!r->grid->cell_blank[q]) c[k++] = (uint32_t)q;
        r->index_cells = c;
        r->index_count = k;
    }
    *count = r->index_count;
    return r->index_cells;
}

/* MS2 after the order (r->cells, r->count set): the base projects the grid's points, then the
 * method builds its per-view structures; sort_s the order's time. */
static cvr_status view_structures(cvr_renderer *r, double sort_s)
{
    double t1 = now_s();
    int built = r->vt->prepare_view != NULL;
    if (built) {
        cvr__method_base *b = r->m;
        cvr__project_points(&r->cam, r->grid->xyz, r->grid->npts, b->vp.wd, b->vp.wf, b->vp.front);
        cvr_status s = r->vt->prepare_view(r->m, r->ctx, &r->cam, r->cells, r->count);
        if (s != CVR_OK) return s;
    }
    double t2 = now_s();
    r->t.sort_s = sort_s;
    r->t.structures_s = built ? t2 - t1 : 0.0;
    if (built) r->c.structure_builds++;
    r->c.views++;
    r->have_view = 1;
    return CVR_OK;
}

/* H8b (renderer_hooks.h): the view with the caller's cells as the order (kept, not copied). */
cvr_status cvr__renderer_set_view_cells(cvr_renderer *r, const cvr_camera *cam, const uint32_t *cells, size_t count)
{
    if (!r) return CVR_ERR_ARG;
    if (!cam) return cvr__error(r->ctx, CVR_ERR_ARG, "renderer: NULL camera");
    if (count && !cells) return cvr__error(r->ctx, CVR_ERR_ARG, "renderer: NULL cell list of %zu cells", count);
    if (r->run_on) return cvr__error(r->ctx, CVR_ERR_STATE, "renderer: a draw in runs (H8) is still open");
    r->have_view = 0;
    r->order_deferred = 0; /* MS12: the caller's cells are the order */
    r->cells = NULL;
    r->count = 0;
    r->cycles = 0;
    if (count > r->grid->ncells)
        return cvr__error(r->ctx, CVR_ERR_ARG, "renderer: %zu cells given as the order of a grid of %zu cells", count,
                          r->grid->ncells);
    for (size_t q = 0; q < count; q++)
        if (cells[q] >= r->grid->ncells)
            return cvr__error(r->ctx, CVR_ERR_ARG, "renderer: cell %u of the given order is outside the grid's %zu cells",
                              (unsigned)cells[q], r->grid->ncells);
    r->cam = *cam;
    r->cells = cells;
    r->count = count;
    return view_structures(r, 0.0);
}

/* A draw's checks and arguments (a->cells: r's own order), shared by cvr_renderer_draw and H8's
 * draw in runs (renderer_hooks.h). */
static cvr_status draw_setup(cvr_renderer *r, const cvr_tf *tf, const cvr_render_opts *opts, cvr_raster *raster,
                             const uint8_t *select, cvr__draw_args *out)
{
    if (!r) return CVR_ERR_ARG;
    if (r->run_on) return cvr__error(r->ctx, CVR_ERR_STATE, "renderer: a draw in runs (H8) is still open");
    if (!tf || !opts || !raster) return cvr__error(r->ctx, CVR_ERR_ARG, "renderer: NULL transfer function, options or raster");
    /* Scales are bounded by 1e30 so that vertex values (floats, max 3.4e38) stay finite. */
    if (!(opts->intensity >= 0.0 && opts->intensity <= 1e30))
        return cvr__error(r->ctx, CVR_ERR_ARG, "renderer: intensity scale must be in [0, 1e30], got %g", opts->intensity);
    if (!(opts->opacity >= 0.0 && opts->opacity <= 1e30))
        return cvr__error(r->ctx, CVR_ERR_ARG, "renderer: opacity scale must be in [0, 1e30], got %g", opts->opacity);
    if (!isfinite(opts->unit_distance))
        return cvr__error(r->ctx, CVR_ERR_ARG, "renderer: unit distance must be finite");
    if (opts->variant != CVR_DEPTHLESS_ADDITIVE && opts->variant != CVR_DEPTHLESS_OPACITY)
        return cvr__error(r->ctx, CVR_ERR_ARG, "renderer: unknown depthless variant %d", (int)opts->variant);
    if (!(opts->splat_overlap >= 0.0 && opts->splat_overlap <= 10.0))
        return cvr__error(r->ctx, CVR_ERR_ARG, "renderer: splat overlap must be in [0, 10], got %g", opts->splat_overlap);
    if ((int)opts->multipass_fit < 0 || (int)opts->multipass_fit > 1)
        return cvr__error(r->ctx, CVR_ERR_ARG, "renderer: unknown multipass fit %d", (int)opts->multipass_fit);
    if ((int)opts->blend < 0 || (int)opts->blend > 2)
        return cvr__error(r->ctx, CVR_ERR_ARG, "renderer: unknown blend mode %d", (int)opts->blend);
    if (opts->blend != CVR_BLEND_LINEAR && r->vt->id == CVR_METHOD_DEPTHLESS)
        return cvr__error(r->ctx, CVR_ERR_UNSUPPORTED,
                          "renderer: blend %s needs cell thickness; depthless has none (use linear)",
                          cvr_blend_name(opts->blend));
    if ((int)opts->vertex_colour < 0 || (int)opts->vertex_colour > 3)
        return cvr__error(r->ctx, CVR_ERR_ARG, "renderer: unknown vertex colour rule %d", (int)opts->vertex_colour);
    /* MS9: the integral vertex rule needs per-vertex entry and exit data (not depthless) and
     * per-vertex colours (not the paper's multipass fit, one colour per cell). */
    if (opts->vertex_colour != CVR_VERTEX_MEAN && r->vt->id == CVR_METHOD_DEPTHLESS)
        return cvr__error(r->ctx, CVR_ERR_UNSUPPORTED,
                          "renderer: vertex colour integral needs each vertex's ray segment through its cell; "
                          "depthless has none (use mean)");
    if (opts->vertex_colour != CVR_VERTEX_MEAN && opts->blend == CVR_BLEND_MULTIPASS &&
        opts->multipass_fit == CVR_MULTIPASS_PAPER)
        return cvr__error(r->ctx, CVR_ERR_UNSUPPORTED,
                          "renderer: vertex colour integral with the paper's multipass fit (one colour per cell) "
                          "is not supported; use the consistent fit");
    if (!r->have_view) return cvr__error(r->ctx, CVR_ERR_STATE, "renderer: draw before a successful set_view");
    /* H7: B7 off applies to consistent multipass into an 8-bit buffer only; anything else is refused */
    if (r->b7_off && !(opts->blend == CVR_BLEND_MULTIPASS && opts->multipass_fit == CVR_MULTIPASS_CONSISTENT &&
                       cvr__raster_has_u8(raster)))
        return cvr__error(r->ctx, CVR_ERR_ARG,
                          "renderer: rule B7 is switched off (cvr__renderer_set_b7), which applies only to blend "
                          "multipass with the consistent fit into an 8-bit buffer");
    /* SC1-SC2 (src/view/scalar_check.c): no scalar, or a normalized TF over a constant scalar. */
    cvr_status vs = cvr__check_scalar_tf(r->ctx, r->grid, tf, "renderer");
    if (vs != CVR_OK) return vs;
    /* B0: exact alpha (raster R21) is on exactly while an exact draw queues its primitives; for
     * linear and multipass the call changes no state (it was off), so nothing is queued. */
    cvr_status es = cvr_raster_exact_alpha(raster, opts->blend == CVR_BLEND_EXACT, 1.0f);
    if (es == CVR_ERR_UNSUPPORTED)
        return cvr__error(r->ctx, CVR_ERR_UNSUPPORTED,
                          "renderer: blend exact (1 - exp(-tau d/u) per fragment, beyond the VGX) needs a float "
                          "framebuffer (CVR_FB_F32 or CVR_FB_BOTH), the raster draws into 8-bit only");
    if (es != CVR_OK) return es;
    cvr__draw_args a;
    memset(&a, 0, sizeof a);
    a.cam = &r->cam;
    a.cells = r->cells;
    a.count = r->count;
    a.tf = tf;
    a.intensity = opts->intensity;
    a.opacity = opts->opacity;
    a.unit_distance = opts->unit_distance > 0.0 ? opts->unit_distance : cvr_renderer_default_unit_distance(r->grid);
    a.inv_u = 1.0 / a.unit_distance;
    a.variant = opts->variant;
    a.splat_overlap = opts->splat_overlap;
    a.blend = opts->blend;
    a.multipass_fit = opts->multipass_fit;
    a.integral = (int)opts->vertex_colour; /* 0 mean, 1 integral, 2 premultiplied, 3 refined */
    /* MS8: the integrator's view of the TF: absolute points, extinction scaled by the opacity
     * scale over u (as the oracle's), colour by the intensity. */
    a.seg.n = (int)cvr_tf_num_points(tf);
    a.seg.p = cvr_tf_points_abs(tf);
    a.seg.inv_u = opts->opacity * a.inv_u;
    a.seg.gain = opts->intensity;
    a.select = select;
    a.raster = raster;
    a.has_u8 = cvr__raster_has_u8(raster) && !r->b7_off; /* B7 sees the 8-bit buffer unless H7 turned it off */
    *out = a;
    return CVR_OK;
}

/* MS4 and MS11 over cells[0 .. count) with the arguments a (begin_draw done); *drawn gets the
 * cells drawn added. */
/* H8d: a run of a draw in runs takes MS11's parallel path only from this many cells: each call of
 * it starts its threads and divides the rows anew, which for the short runs of an order across
 * blocks (the blunt fin split 2 x 2 x 2: 1,687 runs of 22 cells on average) cost 2.6-4.5x the
 * one-thread draw (issue 31); the bytes are the same either way (MS11). */
#define RUN_PAR_MIN_CELLS 4096

static cvr_status draw_loop(cvr_renderer *r, cvr__draw_args *a, const uint32_t *cells, size_t count, uint64_t *drawn,
                            size_t par_min)
{
    cvr_raster *raster = a->raster;
    const uint8_t *select = a->select;
    const uint32_t *own = a->cells;
    const size_t own_count = a->count;
    a->cells = cells;
    a->count = count;
    cvr_status s = CVR_OK;
    /* MS11: with several raster threads the cells are shared out by screen rows (draw_parallel.c:
     * the same bytes and counters); MS7's records need the one-thread loop's primitive numbers. */
    int par = 0;
    const int fb_h = cvr__raster_height(raster);
    if (!r->rec_on && count >= par_min && cvr__draw_parallel_ok(r->vt, raster, count, fb_h)) {
        uint64_t pd = 0; /* MS11 sets its count: added, as a draw in runs (H8) sums its runs' */
        s = cvr__draw_parallel(r->ctx, r->vt, r->m, a, fb_h, &r->row_cost, &pd, &par);
        *drawn += pd;
    }
    for (size_t q = 0; q < count && s == CVR_OK && !par; q++) {
        uint32_t c = cells[q];
        if ((select && !select[c]) || !r->vt->ready(r->m, c)) continue;
        (*drawn)++;
        const uint64_t first = r->rec_on ? cvr_raster_primitive_count(raster) : 0;
        s = r->vt->draw_cell(r->m, r->ctx, a, c);
        if (r->rec_on) { /* MS7: the raster's numbers (R24) of the cell's primitives, if any */
            const uint64_t end = cvr_raster_primitive_count(raster);
            if (end > first && r->nspans < r->aspans) /* at most one span per cell: never full */
                r->spans[r->nspans++] = (cvr_cell_primitives){c, (uint64_t)q, first, end - first};
        }
    }
    a->cells = own;
    a->count = own_count;
    return s;
}

cvr_status cvr_renderer_draw(cvr_renderer *r, const cvr_tf *tf, const cvr_render_opts *opts,
                             cvr_raster *raster, const uint8_t *select)
{
    cvr__draw_args a;
    cvr_status vs = draw_setup(r, tf, opts, raster, select, &a);
    if (vs != CVR_OK) return vs;
    double t0 = now_s();
    if (r->order_deferred) { /* MS12: index order where the order cannot show, else the order now */
        const uint32_t *ic = unordered_ok(r, opts, raster) ? index_order(r, &a.count) : NULL;
        if (ic) {
            a.cells = ic;
        } else {
            vs = order_now(r);
            if (vs != CVR_OK) return vs;
            a.cells = r->cells;
            a.count = r->count;
            t0 = now_s();
        }
    }
    /* MS4: the loop over the ordered cells is the same for every method: a cell is drawn when it
     * is selected and the method has it ready (prepared, in front, with something to draw); the
     * method emits its primitives and counts them. */
    uint64_t drawn = 0;
    r->rec_valid = 0;
    r->nspans = 0;
    if (r->rec_on && r->aspans < a.count) { /* MS7: at most one span per ordered cell */
        free(r->spans);
        r->aspans = 0;
        r->spans = malloc((a.count ? a.count : 1) * sizeof *r->spans);
        if (!r->spans)
            return cvr__error(r->ctx, CVR_ERR_NOMEM, "renderer: out of memory for the cell record of %zu cells",
                              a.count);
        r->aspans = a.count;
    }
    cvr_status s = r->vt->begin_draw ? r->vt->begin_draw(r->m, r->ctx, &a) : CVR_OK;
    if (s == CVR_OK) s = draw_loop(r, &a, a.cells, a.count, &drawn, 0);
    r->rec_valid = r->rec_on && s == CVR_OK;
    if (s == CVR_OK && opts->blend == CVR_BLEND_EXACT) s = cvr_raster_exact_alpha(raster, 0, 1.0f);
    if (s == CVR_OK) s = cvr_raster_flush(raster);
    r->t.render_s = now_s() - t0;
    r->c.cells_drawn = drawn;
    r->c.cells_skipped = a.count - drawn; /* the ordered cells a method left out */
    r->c.primitives = a.primitives;
    if (s != CVR_OK) return s;
    r->c.draws++;
    return CVR_OK;
}

/* H8 (renderer_hooks.h): a draw in runs of given cells. */
cvr_status cvr__renderer_run_begin(cvr_renderer *r, const cvr_tf *tf, const cvr_render_opts *opts, cvr_raster *raster)
{
    return cvr__renderer_run_begin_select(r, tf, opts, raster, NULL);
}

/* H8c: the same with cvr_renderer_draw's per-cell selection for the whole draw in runs. */
cvr_status cvr__renderer_run_begin_select(cvr_renderer *r, const cvr_tf *tf, const cvr_render_opts *opts,
                                          cvr_raster *raster, const uint8_t *select)
{
    if (!r) return CVR_ERR_ARG;
    cvr_status s = order_now(r); /* MS12: begin_draw may read the order (depthless D2) */
    if (s != CVR_OK) return s;
    cvr__draw_args a;
    s = draw_setup(r, tf, opts, raster, select, &a);
    if (s != CVR_OK) return s;
    r->run_t0 = now_s();
    r->rec_valid = 0;
    r->nspans = 0;
    /* MS7 in runs: one span per cell of the grid at most (each cell is in one run of the order),
     * a span's position its place in its run; valid after run_end */
    if (r->rec_on && r->aspans < r->grid->ncells) {
        free(r->spans);
        r->aspans = 0;
        r->spans = malloc((r->grid->ncells ? r->grid->ncells : 1) * sizeof *r->spans);
        if (!r->spans)
            return cvr__error(r->ctx, CVR_ERR_NOMEM, "renderer: out of memory for the cell record of %zu cells",
                              r->grid->ncells);
        r->aspans = r->grid->ncells;
    }
    s = r->vt->begin_draw ? r->vt->begin_draw(r->m, r->ctx, &a) : CVR_OK;
    if (s != CVR_OK) return s;
    r->run_a = a;
    r->run_drawn = 0;
    r->run_count = 0;
    r->run_on = 1;
    return CVR_OK;
}

cvr_status cvr__renderer_run_cells(cvr_renderer *r, const uint32_t *cells, size_t count)
{
    if (!r) return CVR_ERR_ARG;
    if (!r->run_on) return cvr__error(r->ctx, CVR_ERR_STATE, "renderer: cells drawn outside a draw in runs (H8)");
    if (count && !cells) return cvr__error(r->ctx, CVR_ERR_ARG, "renderer: NULL cell list of %zu cells", count);
    for (size_t q = 0; q < count; q++)
        if (cells[q] >= r->grid->ncells)
            return cvr__error(r->ctx, CVR_ERR_ARG, "renderer: cell %u of the cell list is outside the grid's %zu cells",
                              (unsigned)cells[q], r->grid->ncells);
    r->run_count += count;
    return draw_loop(r, &r->run_a, cells, count, &r->run_drawn, RUN_PAR_MIN_CELLS); /* H8d */
}

cvr_status cvr__renderer_run_end(cvr_renderer *r)
{
    if (!r) return CVR_ERR_ARG;
    if (!r->run_on) return cvr__error(r->ctx, CVR_ERR_STATE, "renderer: no draw in runs (H8) to end");
    r->run_on = 0;
    cvr__draw_args *a = &r->run_a;
    cvr_status s = CVR_OK;
    if (a->blend == CVR_BLEND_EXACT) s = cvr_raster_exact_alpha(a->raster, 0, 1.0f);
    if (s == CVR_OK) s = cvr_raster_flush(a->raster);
    r->t.render_s = now_s() - r->run_t0;
    r->c.cells_drawn = r->run_drawn;
    r->c.cells_skipped = r->run_count - r->run_drawn;
    r->c.primitives = a->primitives;
    r->rec_valid = r->rec_on && s == CVR_OK; /* MS7 */
    if (s != CVR_OK) return s;
    r->c.draws++;
    return CVR_OK;
}

void cvr_renderer_timings(const cvr_renderer *r, cvr_render_timings *t)
{
    if (!t) return;
    if (!r) { memset(t, 0, sizeof *t); return; }
    *t = r->t;
}

void cvr_renderer_counters(const cvr_renderer *r, cvr_render_counters *c)
{
    if (!c) return;
    if (!r) { memset(c, 0, sizeof *c); return; }
    *c = r->c;
}

/* H10 (renderer_hooks.h): during a draw in runs, whether cell c is drawn, and depthless's faces
 * not to draw (D7). */
int cvr__renderer_run_ready(const cvr_renderer *r, uint32_t c)
{
    if (!r || !r->run_on || c >= r->grid->ncells) return 0;
    if (r->run_a.select && !r->run_a.select[c]) return 0;
    return r->vt->ready(r->m, c) != 0;
}

cvr_status cvr__renderer_run_skip_faces(cvr_renderer *r, const uint8_t *skip)
{
    if (!r) return CVR_ERR_ARG;
    if (!r->run_on) return cvr__error(r->ctx, CVR_ERR_STATE, "renderer: faces skipped outside a draw in runs (H10)");
    if (skip && r->vt->id != CVR_METHOD_DEPTHLESS)
        return cvr__error(r->ctx, CVR_ERR_UNSUPPORTED, "renderer: faces to skip apply to depthless only, not %s",
                          r->vt->name);
    r->run_a.skip_faces = skip;
    return CVR_OK;
}

/* H7 (renderer_hooks.h): rule B7 on or off for the following draws. */
cvr_status cvr__renderer_set_b7(cvr_renderer *r, int on)
{
    if (!r) return CVR_ERR_ARG;
    if (on != 0 && on != 1) return cvr__error(r->ctx, CVR_ERR_ARG, "renderer: rule B7 switch must be 0 or 1, got %d", on);
    r->b7_off = !on;
    return CVR_OK;
}

/* H12 (renderer_hooks.h): tetra's split parity offset, from the next set_view on. */
cvr_status cvr__renderer_set_tet_parity(cvr_renderer *r, int p)
{
    if (!r) return CVR_ERR_ARG;
    if (p != 0 && p != 1) return cvr__error(r->ctx, CVR_ERR_ARG, "renderer: tetra parity offset must be 0 or 1, got %d", p);
    if (r->vt->id != CVR_METHOD_TETRA)
        return cvr__error(r->ctx, CVR_ERR_UNSUPPORTED, "renderer: a parity offset is tetra's, not %s's", r->vt->name);
    if (r->run_on) return cvr__error(r->ctx, CVR_ERR_STATE, "renderer: parity offset set during a draw in runs");
    cvr__tetra_set_parity(r->m, p);
    r->have_view = 0; /* the per-view cells were split by the old parity */
    return CVR_OK;
}

const uint32_t *cvr_renderer_order(const cvr_renderer *r, size_t *count, size_t *cycles)
{
    /* MS12: a deferred order is computed on this first call (the renderer is the caller's own
     * allocation, never a const object; like every call on a renderer, not concurrent with
     * another). Its arguments were checked by set_view, so it cannot fail but for NULL. */
    if (r && r->have_view && r->order_deferred) (void)order_now((cvr_renderer *)r);
    if (count) *count = (r && r->have_view) ? r->count : 0;
    if (cycles) *cycles = (r && r->have_view) ? r->cycles : 0;
    return (r && r->have_view) ? r->cells : NULL;
}

cvr_status cvr_renderer_set_threads(cvr_renderer *r, int threads)
{
    if (!r) return CVR_ERR_ARG;
    if (threads < 0 || threads > 256)
        return cvr__error(r->ctx, CVR_ERR_ARG, "renderer: thread count %d outside 0..256", threads);
    ((cvr__method_base *)r->m)->threads = threads;
    return CVR_OK;
}

cvr_status cvr_renderer_degenerate(const cvr_renderer *r, cvr_degenerate_report *out)
{
    if (!r || !out) return CVR_ERR_ARG;
    memset(out, 0, sizeof *out);
    if (!r->vt->degenerate)
        return cvr__error(NULL, CVR_ERR_UNSUPPORTED, "renderer: only the incoherent method reports degenerate cells");
    if (!r->have_view) return cvr__error(NULL, CVR_ERR_STATE, "renderer: no view");
    r->vt->degenerate(r->m, out);
    return CVR_OK;
}

/* The tests' per-cell windows: the checks here, the data from the method's cell_window. */
static cvr_status cell_window(const cvr_renderer *r, cvr_method_id want, size_t cell, void *out, size_t size)
{
    if (!r || !out) return CVR_ERR_ARG;
    memset(out, 0, size);
    const char *name = methods[want]->name;
    if (r->vt->id != want || !r->vt->cell_window)
        return cvr__error(NULL, CVR_ERR_UNSUPPORTED, "%s: the renderer's method is %s", name, r->vt->name);
    if (!r->have_view) return cvr__error(NULL, CVR_ERR_STATE, "%s: no view", name);
    if (cell >= r->grid->ncells) return cvr__error(NULL, CVR_ERR_ARG, "%s: cell %zu out of range", name, cell);
    return r->vt->cell_window(r->m, cell, out);
}

cvr_status cvr__renderer_splat_cell(const cvr_renderer *r, size_t cell, cvr__splat_cell *out)
{
    return cell_window(r, CVR_METHOD_SPLAT, cell, out, sizeof *out);
}

cvr_status cvr__renderer_incoherent_cell(const cvr_renderer *r, size_t cell, cvr__incoherent_cell *out)
{
    return cell_window(r, CVR_METHOD_INCOHERENT, cell, out, sizeof *out);
}

cvr_status cvr__renderer_tetra_cell(const cvr_renderer *r, size_t cell, cvr__tetra_cell *out)
{
    return cell_window(r, CVR_METHOD_TETRA, cell, out, sizeof *out);
}

cvr_status cvr__renderer_query_vertex(const cvr_renderer *r, size_t cell, int corner, double *thickness,
                                      double *value, int *kind)
{
    if (!r) return CVR_ERR_ARG;
    if (!r->vt->query_vertex)
        return cvr__error(r->ctx, CVR_ERR_UNSUPPORTED, "renderer: method %s has no per-view vertex data", r->vt->name);
    if (!r->have_view) return cvr__error(r->ctx, CVR_ERR_STATE, "renderer: no view");
    if (cell >= r->grid->ncells || corner < 0 || corner > 7)
        return cvr__error(r->ctx, CVR_ERR_ARG, "renderer: cell %zu corner %d out of range", cell, corner);
    double th = 0.0, va = 0.0;
    int kd = CVR__VK_SKIPPED;
    r->vt->query_vertex(r->m, cell, corner, &th, &va, &kd);
    if (thickness) *thickness = th;
    if (value) *value = va;
    if (kind) *kind = kd;
    return CVR_OK;
}

cvr_status cvr_renderer_record_cells(cvr_renderer *r, int on)
{
    if (!r) return CVR_ERR_ARG;
    r->rec_on = on != 0;
    if (!r->rec_on) {
        free(r->spans);
        r->spans = NULL;
        r->nspans = r->aspans = 0;
        r->rec_valid = 0;
    }
    return CVR_OK;
}

/* MS7: the spans are in drawing order with increasing, disjoint primitive ranges: the one
 * holding `primitive` is found by bisection on first. */
int cvr_renderer_cell_of_primitive(const cvr_renderer *r, uint64_t primitive, cvr_cell_primitives *out)
{
    if (out) memset(out, 0, sizeof *out);
    if (!r || !r->rec_valid || r->nspans == 0) return 0;
    size_t lo = 0, hi = r->nspans; /* the last span with first <= primitive is lo - 1 after the loop */
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (r->spans[mid].first <= primitive) lo = mid + 1;
        else hi = mid;
    }
    if (lo == 0) return 0;
    const cvr_cell_primitives *sp = &r->spans[lo - 1];
    if (primitive - sp->first >= sp->count) return 0;
    if (out) *out = *sp;
    return 1;
}
