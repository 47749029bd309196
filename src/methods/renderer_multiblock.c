/* renderer_multiblock.c — a projection method over every block of a multi-block grid (issue 31):
 * the cells of every block in one visibility order across the blocks (cvr_mb_order,
 * src/order/order_multiblock.c, MBV1-MBV6: the BFS+DFS over the union, joined through the full
 * point-matched interfaces; blocks that do not join ordered as components), each run of one
 * block's cells drawn by that block's renderer, all into one raster (MBO5-MBO7). The earlier
 * drawing — the blocks back to front by MBO1-MBO4, each block's cells in its own order — stays
 * as an internal hook (H9, renderer_hooks.h) for measurements; MBO1-MBO4 order its blocks, and
 * MBV5 orders the order's components by the same rules. Tetra's blocks get split parity offsets
 * that conform across the interfaces (MBO10, src/methods/mb_parity.c), set at create. */
#include "cvr/multiblock.h"
#include "cvr/method.h"
#include "core/ctx_internal.h"
#include "renderer_hooks.h"
#include "mb_cells.h"
#include "mb_faces.h"
#include "mb_parity.h"
#include <time.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* MBO1: a block's depth key is the depth of its bounding-box centre along the view: -z_eye of
 * the centre (cvr_camera_to_eye), larger = farther. */
static double centre_depth(const cvr_camera *cam, const double lo[3], const double hi[3])
{
    double c[3], e[3];
    for (int a = 0; a < 3; a++) c[a] = 0.5 * (lo[a] + hi[a]);
    cvr_camera_to_eye(cam, c, e);
    return -e[2];
}

/* MBO2: block a must be drawn before block b (a is behind) when their bounding boxes are
 * separated along a world axis x: a plane x = s (s = a's hi, which is <= b's lo, or the other
 * way round) has a on one side and b on the other, and the eye sees b's side first. Orthographic:
 * the view direction d = -back; with d[x] > 0 the rays go towards +x, so the block at smaller x
 * is nearer; d[x] == 0: the plane holds the rays, it orders nothing. Perspective: the block on
 * the eye's side of the plane is nearer; an eye on the plane orders nothing. Boxes that touch
 * (a's hi == b's lo, point-matched blocks) count as separated: the shared face is the plane.
 * Returns 1 (a before b), -1 (b before a) or 0 (no axis decides). The first axis (x, y, z) that
 * decides wins; for boxes separated along two axes both answers agree whenever a single straight
 * ray can meet both boxes in that order, which is all the order needs. */
static int separated(const cvr_camera *cam, const double alo[3], const double ahi[3], const double blo[3],
                     const double bhi[3])
{
    for (int x = 0; x < 3; x++) {
        int a_low;      /* 1: a lies at the low side (ahi <= blo), 0: the high side */
        double s;       /* the plane */
        if (ahi[x] <= blo[x]) a_low = 1, s = ahi[x];
        else if (bhi[x] <= alo[x]) a_low = 0, s = bhi[x];
        else continue;
        int low_nearer; /* 1: the low side is nearer the eye */
        if (cam->perspective) {
            if (cam->eye[x] == s) continue;
            low_nearer = cam->eye[x] < s;
        } else {
            double d = -cam->back[x];
            if (d == 0.0) continue;
            low_nearer = d > 0.0;
        }
        /* the nearer block is drawn later */
        return (a_low == low_nearer) ? -1 : 1;
    }
    return 0;
}

/* MBO3: the block order is Kahn's topological sort of MBO2's "before" pairs in which, at each
 * step, of the blocks with nothing left to wait for the one with the largest MBO1 key (farthest)
 * goes next, ties to the lower block number. Pairs that MBO2 does not decide (boxes that overlap
 * along every axis: interleaved, curved or overset blocks) are ordered by the key alone.
 * MBO4: when every remaining block still waits (a cycle of MBO2 pairs, which boxes separated
 * along axes can only form under perspective with the eye between them), the farthest remaining
 * block goes next and the cycle is counted. */
static cvr_status block_order(cvr_ctx *ctx, const cvr_multiblock *mb, const cvr_camera *cam, int *order,
                              size_t *broken)
{
    const int n = cvr_multiblock_num_blocks(mb);
    const size_t nn = (size_t)n;
    double *lo = malloc(nn * 3 * sizeof *lo), *hi = malloc(nn * 3 * sizeof *hi), *key = malloc(nn * sizeof *key);
    int *wait = calloc(nn, sizeof *wait);
    uint8_t *before = calloc(nn * nn, 1); /* before[a * n + b]: a must precede b */
    uint8_t *done = calloc(nn, 1);
    cvr_status s = CVR_OK;
    if (!lo || !hi || !key || !wait || !before || !done) {
        s = cvr__error(ctx, CVR_ERR_NOMEM, "multi-block render: out of memory for the block order of %d blocks", n);
        goto out;
    }
    for (int b = 0; b < n; b++) {
        cvr_grid_bounds(cvr_multiblock_block(mb, b), lo + 3 * b, hi + 3 * b);
        key[b] = centre_depth(cam, lo + 3 * b, hi + 3 * b);
    }
    for (int a = 0; a < n; a++)
        for (int b = a + 1; b < n; b++) {
            int r = separated(cam, lo + 3 * a, hi + 3 * a, lo + 3 * b, hi + 3 * b);
            if (r > 0) before[(size_t)a * nn + (size_t)b] = 1, wait[b]++;
            else if (r < 0) before[(size_t)b * nn + (size_t)a] = 1, wait[a]++;
        }
    *broken = 0;
    for (int k = 0; k < n; k++) {
        int best = -1, best_free = -1;
        for (int b = 0; b < n; b++) {
            if (done[b]) continue;
            if (best < 0 || key[b] > key[best]) best = b; /* ties: the lower number (strict >) */
            if (wait[b] == 0 && (best_free < 0 || key[b] > key[best_free])) best_free = b;
        }
        if (best_free < 0) (*broken)++, best_free = best; /* MBO4 */
        order[k] = best_free;
        done[best_free] = 1;
        for (int b = 0; b < n; b++)
            if (before[(size_t)best_free * nn + (size_t)b]) wait[b]--;
    }
out:
    free(lo);
    free(hi);
    free(key);
    free(wait);
    free(before);
    free(done);
    return s;
}

/* MBO5: a default unit distance (<= 0) is the whole multi-block grid's (its bounding-box
 * diagonal / 8, as cvr_multiblock_raycast_render's), never each block's own. */
static void whole_unit_distance(const cvr_multiblock *mb, cvr_render_opts *o)
{
    if (o->unit_distance > 0.0) return;
    double lo[3], hi[3], d2 = 0.0;
    cvr_multiblock_bounds(mb, lo, hi);
    for (int a = 0; a < 3; a++) d2 += (hi[a] - lo[a]) * (hi[a] - lo[a]);
    double d = sqrt(d2) / 8.0;
    o->unit_distance = (d > 0.0 && isfinite(d)) ? d : 1.0;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The renderer's message prefixed with the block. */
static cvr_status name_block(cvr_ctx *ctx, cvr_status s, int b, int n)
{
    if (ctx) {
        char msg[CVR__MSG_MAX];
        snprintf(msg, sizeof msg, "%s", cvr_ctx_errmsg(ctx));
        cvr__error(ctx, s, "block %d of %d: %s", b, n, msg);
    }
    return s;
}

/* MBO6: one order across the blocks (cvr_mb_order with opts->order: the union BFS+DFS, or the
 * centroid sort over all cells), computed once per view; every block's renderer made without an
 * order of its own (H8b) and set to the view with its cells in the union order's sequence (all
 * alive during the draw: memory is the blocks' renderers together, about the one grid's without
 * its order, plus the union order: about the one grid's renderer). MBO7: every block's renderer begins a draw in runs (H8), in block
 * order; the order is cut into runs of consecutive cells of one block, each drawn, in order, by
 * its block's renderer into the one raster, unflushed, so the raster receives the primitives of
 * the cells in the order's sequence as one grid's renderer sends them; then every draw is ended
 * (the raster flushed). The interfaces are found on first use (they are a cache of mb: the same
 * every time; a first draw must not run beside other uses of the same mb). */
/* A run of the order (MC2 of src/methods/mb_cells.c): its block, its primitives p0 .. p1 - 1, its first position. */
typedef struct mb_run {
    int block;
    uint64_t p0, p1, q0;
} mb_run;

/* H11 (renderer_hooks.h): what a multi-block draw keeps from view to view — as a cvr_renderer
 * for one grid: made once (the order's grid-only part, MBV7, and each block's method instance,
 * MS1), then per view the order and the blocks' per-view structures, then draws. */
struct cvr__mb_renderer {
    cvr_ctx *ctx;
    const cvr_multiblock *mb;
    cvr_method_id method;
    int n;
    cvr_renderer **r;   /* per block, no order of its own (H8b) */
    size_t *off;        /* MBV1: block b's cells are global ids off[b] .. off[b + 1] - 1 */
    cvr_mb_order *ord;
    uint32_t *local;    /* MBO6: block b's cells (local ids) in the order's sequence at local[bstart[b] ..) */
    size_t *bpos;       /* bstart (n + 1), then a cursor per block (n + 1) */
    uint8_t *listed;
    const uint32_t *cells;
    size_t count;
    double union_sort_s, structures_s;
    int have_view;
    const uint8_t *const *select; /* MBO9: per block a cell selection (NULL: every cell), for one draw */
    size_t tet_nonconforming;     /* MBO10: tetra's interfaces whose splits still cross */
};

void cvr__mb_renderer_destroy(cvr__mb_renderer *mr)
{
    if (!mr) return;
    for (int k = 0; mr->r && k < mr->n; k++) cvr_renderer_destroy(mr->r[k]);
    free(mr->r);
    free(mr->off);
    free(mr->local);
    free(mr->bpos);
    free(mr->listed);
    cvr_mb_order_destroy(mr->ord);
    free(mr);
}

cvr_status cvr__mb_renderer_create(cvr_ctx *ctx, const cvr_multiblock *mb, cvr_method_id method, int threads,
                                   cvr__mb_renderer **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "multi-block render: NULL output");
    *out = NULL;
    if (!mb) return cvr__error(ctx, CVR_ERR_ARG, "multi-block render: NULL grid");
    const int n = cvr_multiblock_num_blocks(mb);
    if (n < 1) return cvr__error(ctx, CVR_ERR_ARG, "multi-block render: the multi-block grid has no blocks");
    cvr__mb_renderer *mr = calloc(1, sizeof *mr);
    if (!mr) return cvr__error(ctx, CVR_ERR_NOMEM, "multi-block render: out of memory for %d blocks", n);
    mr->ctx = ctx;
    mr->mb = mb;
    mr->method = method;
    mr->n = n;
    mr->r = calloc((size_t)n, sizeof *mr->r);
    mr->off = malloc(((size_t)n + 1) * sizeof *mr->off);
    mr->bpos = calloc(2 * ((size_t)n + 1), sizeof *mr->bpos);
    mr->listed = calloc((size_t)n, 1);
    cvr_status s = CVR_OK;
    if (!mr->r || !mr->off || !mr->bpos || !mr->listed) {
        s = cvr__error(ctx, CVR_ERR_NOMEM, "multi-block render: out of memory for %d blocks", n);
        goto fail;
    }
    /* the interfaces are mb's cache (see MBO6): found once, the same on every call */
    if ((s = cvr_mb_order_create(ctx, (cvr_multiblock *)mb, &mr->ord)) != CVR_OK) goto fail;
    mr->off[0] = 0;
    for (int b = 0; b < n; b++) mr->off[b + 1] = mr->off[b] + cvr_grid_num_cells(cvr_multiblock_block(mb, b));
    mr->local = malloc((mr->off[n] ? mr->off[n] : 1) * sizeof *mr->local);
    if (!mr->local) {
        s = cvr__error(ctx, CVR_ERR_NOMEM, "multi-block render: out of memory for the order of %zu cells", mr->off[n]);
        goto fail;
    }
    for (int b = 0; b < n && s == CVR_OK; b++) {
        /* H8b: no order of the block's own (never drawn by); its view's order is its cells of the union's */
        s = cvr__renderer_create_orderless(ctx, cvr_multiblock_block(mb, b), method, &mr->r[b]);
        if (s == CVR_OK) s = cvr_renderer_set_threads(mr->r[b], threads);
        if (s != CVR_OK) s = name_block(ctx, s, b, n);
    }
    if (s == CVR_OK && method == CVR_METHOD_TETRA) { /* MBO10 (mb_parity.c): conforming splits */
        uint8_t *par = malloc((size_t)n);
        if (!par) s = cvr__error(ctx, CVR_ERR_NOMEM, "multi-block render: out of memory for %d blocks", n);
        else s = cvr__mb_tet_parity(ctx, mb, par, &mr->tet_nonconforming);
        for (int b = 0; b < n && s == CVR_OK; b++)
            if ((s = cvr__renderer_set_tet_parity(mr->r[b], par[b])) != CVR_OK) s = name_block(ctx, s, b, n);
        free(par);
    }
    if (s != CVR_OK) goto fail;
    *out = mr;
    return CVR_OK;
fail:
    cvr__mb_renderer_destroy(mr);
    return s;
}

cvr_status cvr__mb_renderer_set_view(cvr__mb_renderer *mr, const cvr_camera *cam, cvr_order_method order)
{
    if (!mr) return CVR_ERR_ARG;
    cvr_ctx *ctx = mr->ctx;
    if (!cam) return cvr__error(ctx, CVR_ERR_ARG, "multi-block render: NULL camera");
    const int n = mr->n;
    const size_t *off = mr->off;
    mr->have_view = 0;
    double t0 = now_s();
    cvr_status s = cvr_mb_order_compute(mr->ord, cam, order);
    if (s != CVR_OK) return s;
    size_t count = 0;
    const uint32_t *cells = cvr_mb_order_cells(mr->ord, &count);
    mr->union_sort_s = now_s() - t0;
    /* MBO6: block b's cells, local ids, in the order's sequence at local[bstart[b] ..
     * bstart[b + 1]) (each block's runs are consecutive pieces of it); bfill: the next free slot */
    size_t *bstart = mr->bpos, *bfill = mr->bpos + n + 1;
    memset(mr->bpos, 0, 2 * ((size_t)n + 1) * sizeof *mr->bpos);
    for (size_t q = 0, b = 0; q < count; q++) {
        while (cells[q] >= off[b + 1]) b++; /* the cell's block: ids ascend with the blocks */
        while (cells[q] < off[b]) b--;
        bstart[b + 1]++;
    }
    for (int b = 0; b < n; b++) bstart[b + 1] += bstart[b], bfill[b] = bstart[b];
    for (size_t q = 0, b = 0; q < count; q++) {
        while (cells[q] >= off[b + 1]) b++;
        while (cells[q] < off[b]) b--;
        mr->local[bfill[b]++] = (uint32_t)(cells[q] - off[b]);
    }
    mr->structures_s = 0.0;
    for (int b = 0; b < n; b++) {
        s = cvr__renderer_set_view_cells(mr->r[b], cam, mr->local + bstart[b], (size_t)(bstart[b + 1] - bstart[b]));
        if (s != CVR_OK) return name_block(ctx, s, b, n);
        cvr_render_timings t;
        cvr_renderer_timings(mr->r[b], &t);
        mr->structures_s += t.structures_s;
    }
    mr->cells = cells;
    mr->count = count;
    mr->have_view = 1;
    return CVR_OK;
}

cvr_status cvr__mb_renderer_draw(cvr__mb_renderer *mr, const cvr_tf *tf, const cvr_render_opts *opts,
                                 cvr_raster *raster, cvr_mb_draw_info *info, cvr_mb_cells *rec)
{
    if (info) memset(info, 0, sizeof *info);
    cvr_mb_cells_clear(rec); /* MC3 */
    if (!mr) return CVR_ERR_ARG;
    cvr_ctx *ctx = mr->ctx;
    if (!tf || !opts || !raster)
        return cvr__error(ctx, CVR_ERR_ARG, "multi-block render: NULL transfer function, options or raster");
    if (!mr->have_view) return cvr__error(ctx, CVR_ERR_STATE, "multi-block render: draw before a successful set_view");
    const int n = mr->n;
    const size_t *off = mr->off, count = mr->count;
    const uint32_t *cells = mr->cells;
    cvr_renderer **r = mr->r;
    cvr_render_opts o = *opts;
    whole_unit_distance(mr->mb, &o);
    uint8_t *faces = NULL; /* MBO8 (src/methods/mb_faces.c): depthless's shared faces drawn once */
    mb_run *runl = NULL;   /* rec: every run */
    cvr_status s = CVR_OK;
    int begun = 0;
    if (rec && !(runl = malloc((count ? count : 1) * sizeof *runl))) /* at most one run per cell */
        return cvr__error(ctx, CVR_ERR_NOMEM, "multi-block render: out of memory for the runs of %zu cells", count);
    for (int b = 0; b < n && s == CVR_OK; b++) /* MS7, for MC2: on exactly while recording */
        if ((s = cvr_renderer_record_cells(r[b], rec != NULL)) != CVR_OK) s = name_block(ctx, s, b, n);
    if (s != CVR_OK) goto out;
    if (info) {
        info->sort_s = mr->union_sort_s;
        info->structures_s = mr->structures_s;
    }
    const double t1 = now_s();
    for (; begun < n && s == CVR_OK; begun++)
        if ((s = cvr__renderer_run_begin_select(r[begun], tf, &o, raster, mr->select ? mr->select[begun] : NULL)) !=
            CVR_OK)
            s = name_block(ctx, s, begun, n);
    if (s != CVR_OK) {
        begun--; /* the one that failed holds no open draw */
        goto out;
    }
    if (mr->method == CVR_METHOD_DEPTHLESS && (s = cvr__mb_shared_faces(ctx, mr->mb, r, &faces)) != CVR_OK) goto out;
    int nlisted = 0, b = 0;
    size_t runs = 0;
    size_t *bstart = mr->bpos, *bfill = mr->bpos + n + 1;
    memset(mr->listed, 0, (size_t)n);
    for (int k = 0; k < n; k++) bfill[k] = bstart[k]; /* now: the block's next cell to draw */
    for (size_t q = 0; q < count && s == CVR_OK;) {
        while (cells[q] >= off[b + 1]) b++; /* the run's block: ids ascend with the blocks */
        while (cells[q] < off[b]) b--;
        const size_t q0 = q;
        const uint64_t p0 = cvr_raster_primitive_count(raster);
        while (q < count && cells[q] >= off[b] && cells[q] < off[b + 1]) q++;
        const size_t m = q - q0; /* the run: the block's next m cells in local */
        if ((s = cvr__renderer_run_cells(r[b], mr->local + bfill[b], m)) != CVR_OK) s = name_block(ctx, s, b, n);
        bfill[b] += m;
        if (runl) runl[runs] = (mb_run){b, p0, cvr_raster_primitive_count(raster), q0};
        runs++;
        if (!mr->listed[b]) {
            mr->listed[b] = 1;
            if (info && nlisted < CVR_MB_DRAW_LISTED) info->order[nlisted] = b;
            nlisted++;
        }
    }
    for (int k = 0; k < begun; k++) {
        cvr_status e = cvr__renderer_run_end(r[k]);
        if (s == CVR_OK && e != CVR_OK) s = name_block(ctx, e, k, n);
        if (info && s == CVR_OK) {
            cvr_render_counters c;
            cvr_renderer_counters(r[k], &c);
            info->cells_drawn += c.cells_drawn;
            info->cells_skipped += c.cells_skipped;
            info->primitives += c.primitives;
        }
    }
    begun = 0;
    for (size_t k = 0; runl && k < runs && s == CVR_OK; k++) /* MC2: the runs' cells with their block */
        s = cvr__mb_cells_add_run(rec, runl[k].block, off[runl[k].block], r[runl[k].block], runl[k].p0, runl[k].p1,
                                  runl[k].q0);
    if (info && s == CVR_OK) {
        info->blocks = n;
        info->runs = runs;
        info->render_s = now_s() - t1;
        info->cycles = cvr_mb_order_cycles(mr->ord);
        info->components = cvr_mb_order_components(mr->ord);
        info->tet_nonconforming = mr->tet_nonconforming;
    }
out:
    for (int k = 0; k < begun; k++) (void)cvr__renderer_run_end(r[k]); /* an error before the runs ended */
    free(faces);
    free(runl);
    return s;
}

/* cvr_renderer_draw_multiblock and its recording twin: H11's renderer made, set to the view,
 * drawn and freed in one call. */
static cvr_status draw_multiblock(cvr_ctx *ctx, const cvr_multiblock *mb, cvr_method_id method, const cvr_tf *tf,
                                  const cvr_render_opts *opts, const cvr_camera *cam, int threads, cvr_raster *raster,
                                  cvr_mb_draw_info *info, cvr_mb_cells *rec)
{
    if (info) memset(info, 0, sizeof *info);
    cvr_mb_cells_clear(rec); /* MC3 */
    if (!mb || !tf || !opts || !cam || !raster)
        return cvr__error(ctx, CVR_ERR_ARG, "multi-block render: NULL grid, transfer function, options, camera or raster");
    cvr__mb_renderer *mr = NULL;
    cvr_status s = cvr__mb_renderer_create(ctx, mb, method, threads, &mr);
    if (s == CVR_OK) s = cvr__mb_renderer_set_view(mr, cam, opts->order);
    if (s == CVR_OK) s = cvr__mb_renderer_draw(mr, tf, opts, raster, info, rec);
    cvr__mb_renderer_destroy(mr);
    return s;
}

cvr_status cvr_renderer_draw_multiblock(cvr_ctx *ctx, const cvr_multiblock *mb, cvr_method_id method,
                                        const cvr_tf *tf, const cvr_render_opts *opts, const cvr_camera *cam,
                                        int threads, cvr_raster *raster, cvr_mb_draw_info *info)
{
    return draw_multiblock(ctx, mb, method, tf, opts, cam, threads, raster, info, NULL);
}

/* MC1-MC3 (src/methods/mb_cells.c): the same draw, also recording which block and cell drew
 * each primitive (cvr pick on multi-block input). */
cvr_status cvr_renderer_draw_multiblock_recorded(cvr_ctx *ctx, const cvr_multiblock *mb, cvr_method_id method,
                                                 const cvr_tf *tf, const cvr_render_opts *opts, const cvr_camera *cam,
                                                 int threads, cvr_raster *raster, cvr_mb_draw_info *info,
                                                 cvr_mb_cells *cells)
{
    if (!cells) return cvr__error(ctx, CVR_ERR_ARG, "multi-block render: NULL cell record");
    return draw_multiblock(ctx, mb, method, tf, opts, cam, threads, raster, info, cells);
}

/* MBO9: cvr_renderer_draw_multiblock with a cell selection per block (select[b], as
 * cvr_renderer_draw's for block b's renderer: each block's draw in runs skips its unselected
 * cells, H8c), for §4's band and §5's box over every block. */
cvr_status cvr_renderer_draw_multiblock_select(cvr_ctx *ctx, const cvr_multiblock *mb, cvr_method_id method,
                                               const cvr_tf *tf, const cvr_render_opts *opts, const cvr_camera *cam,
                                               int threads, cvr_raster *raster, const uint8_t *const *select,
                                               cvr_mb_draw_info *info)
{
    if (info) memset(info, 0, sizeof *info);
    if (!mb || !tf || !opts || !cam || !raster)
        return cvr__error(ctx, CVR_ERR_ARG, "multi-block render: NULL grid, transfer function, options, camera or raster");
    cvr__mb_renderer *mr = NULL;
    cvr_status s = cvr__mb_renderer_create(ctx, mb, method, threads, &mr);
    if (s == CVR_OK) s = cvr__mb_renderer_set_view(mr, cam, opts->order);
    if (s == CVR_OK) {
        mr->select = select;
        s = cvr__mb_renderer_draw(mr, tf, opts, raster, info, NULL);
    }
    cvr__mb_renderer_destroy(mr);
    return s;
}

cvr_status cvr__renderer_draw_multiblock_blocks(cvr_ctx *ctx, const cvr_multiblock *mb, cvr_method_id method,
                                               const cvr_tf *tf, const cvr_render_opts *opts, const cvr_camera *cam,
                                               int threads, cvr_raster *raster, cvr_mb_draw_info *info)
{
    if (info) memset(info, 0, sizeof *info);
    if (!mb || !tf || !opts || !cam || !raster)
        return cvr__error(ctx, CVR_ERR_ARG, "multi-block render: NULL grid, transfer function, options, camera or raster");
    const int n = cvr_multiblock_num_blocks(mb);
    if (n < 1) return cvr__error(ctx, CVR_ERR_ARG, "multi-block render: the multi-block grid has no blocks");
    int *order = malloc((size_t)n * sizeof *order);
    if (!order) return cvr__error(ctx, CVR_ERR_NOMEM, "multi-block render: out of memory for %d blocks", n);
    size_t broken = 0;
    cvr_status s = block_order(ctx, mb, cam, order, &broken);
    cvr_render_opts o = *opts;
    whole_unit_distance(mb, &o); /* MBO5 */
    /* One block at a time: its renderer made, its view set, drawn (the raster flushed) and freed
     * before the next, so memory is that of the largest block's renderer. */
    for (int k = 0; k < n && s == CVR_OK; k++) {
        const int b = order[k];
        cvr_renderer *r = NULL;
        s = cvr_renderer_create(ctx, cvr_multiblock_block(mb, b), method, &r);
        if (s == CVR_OK) s = cvr_renderer_set_threads(r, threads);
        if (s == CVR_OK) s = cvr_renderer_set_view(r, cam, opts->order);
        if (s == CVR_OK) s = cvr_renderer_draw(r, tf, &o, raster, NULL);
        if (s != CVR_OK) {
            /* name the block in front of the renderer's message */
            if (ctx) {
                char msg[CVR__MSG_MAX];
                snprintf(msg, sizeof msg, "%s", cvr_ctx_errmsg(ctx));
                cvr__error(ctx, s, "block %d of %d: %s", b, n, msg);
            }
        } else if (info) {
            cvr_render_counters c;
            cvr_render_timings t;
            size_t cycles = 0;
            cvr_renderer_counters(r, &c);
            cvr_renderer_order(r, NULL, &cycles); /* before the timings: it may sort now (MS12) */
            cvr_renderer_timings(r, &t);
            info->cells_drawn += c.cells_drawn;
            info->cells_skipped += c.cells_skipped;
            info->primitives += c.primitives;
            info->cycles += cycles;
            info->sort_s += t.sort_s;
            info->structures_s += t.structures_s;
            info->render_s += t.render_s;
            if (k < CVR_MB_DRAW_LISTED) info->order[k] = b;
            info->components++; /* H9: each block is drawn as a component of its own */
        }
        cvr_renderer_destroy(r);
    }
    if (info && s == CVR_OK) {
        info->blocks = n;
        info->cycles_broken = broken;
        info->runs = (size_t)n;
    }
    free(order);
    return s;
}
