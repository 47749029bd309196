/* renderer_multiblock.c — a projection method over every block of a multi-block grid (issue 31):
 * the blocks in a back-to-front block order (rules MBO1-MBO4 below), each block's cells in its
 * own visibility order (BFS+DFS or centroid, section 3.1), all into one raster. The fallback of
 * the issue where blocks do not join into one order: order the blocks, then the cells within
 * them. Omits one visibility order across blocks through their interfaces. */
#include "cvr/multiblock.h"
#include "cvr/method.h"
#include "core/ctx_internal.h"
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

cvr_status cvr_renderer_draw_multiblock(cvr_ctx *ctx, const cvr_multiblock *mb, cvr_method_id method,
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
    /* MBO5: a default unit distance (<= 0) is the whole multi-block grid's (its bounding-box
     * diagonal / 8, as cvr_multiblock_raycast_render's), never each block's own. */
    cvr_render_opts o = *opts;
    if (s == CVR_OK && !(o.unit_distance > 0.0)) {
        double lo[3], hi[3], d2 = 0.0;
        cvr_multiblock_bounds(mb, lo, hi);
        for (int a = 0; a < 3; a++) d2 += (hi[a] - lo[a]) * (hi[a] - lo[a]);
        double d = sqrt(d2) / 8.0;
        o.unit_distance = (d > 0.0 && isfinite(d)) ? d : 1.0;
    }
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
            cvr_renderer_timings(r, &t);
            cvr_renderer_order(r, NULL, &cycles);
            info->cells_drawn += c.cells_drawn;
            info->cells_skipped += c.cells_skipped;
            info->primitives += c.primitives;
            info->cycles += cycles;
            info->sort_s += t.sort_s;
            info->structures_s += t.structures_s;
            info->render_s += t.render_s;
            if (k < CVR_MB_DRAW_LISTED) info->order[k] = b;
        }
        cvr_renderer_destroy(r);
    }
    if (info && s == CVR_OK) {
        info->blocks = n;
        info->cycles_broken = broken;
    }
    free(order);
    return s;
}
