/* raycast_multiblock.c — the exact oracle across the blocks of a cvr_multiblock (issue 31).
 *   MR1  Per ray, each block is traced on its own by the oracle's walk (raycast.c, M2): the
 *        block's boundary triangles binned per 8 x 8-pixel tile as R8 bins them, the ray's
 *        entries gathered as the oracle gathers them (orthographic: every entry; perspective:
 *        those at t > 0, or, with the eye inside the block's box grown by 1e-9 of its diagonal,
 *        every entry integrated from t = 0 — E4 without a located eye), and its tet segments
 *        (entry t, exit t, scalars) collected instead of integrated. Each block's own IBLANK holes
 *        and hidden cells are never entered.
 *   MR2  The segments of all blocks are merged by entry distance t0 (a k-way merge of the blocks'
 *        lists, each already in walk order; ties go to the lower block; a block's run is taken
 *        while its next t0 comes before the runner-up block's head) and integrated front to
 *        back by the segment integral the oracle uses (G1-G3 of view/segment_integral.c), stopped
 *        below min_transmittance. Where blocks abut at a point-matched interface, the exit t of
 *        one block and the entry t of the next are the same face point computed from the same
 *        three vertices (to rounding), so a grid split into blocks gives the single grid's image
 *        to rounding (tests/test_multiblock.c: <= 1e-12 RMSE).
 *   MR3  Overlapping (overset) blocks: "the finer cell wins". The tolerance is 1e-9 x the
 *        diagonal of the union's bounding box (CVR__MB_OVERLAP; shared faces of abutting blocks
 *        meet to rounding, ~1e-16 of the coordinates, far below). In merged order, a cluster is
 *        a segment and every next one that starts before the cluster's furthest end (the
 *        largest t1 of its members, member r's) by more than the tolerance; it overlaps when a
 *        member, as it joins, shares with r a part longer than the tolerance. A cluster that
 *        does not overlap is integrated segment by segment, whole (MR2): abutting blocks, and
 *        rounding-length segments where a ray grazes an edge between blocks, give the bytes
 *        they gave before this rule (tested against that version on split warped, O-grid and
 *        blunt-fin grids: identical).
 *        An overlapping cluster is cut at every member's ends, and each piece is integrated with
 *        the member covering it whose cell is the finest — the smallest |volume|
 *        (cvr_grid_cell_volume), ties to the lower block — its scalar at the piece's ends linear
 *        in t as in the tet (seg_scalar); pieces no member covers are empty. So an overlap's
 *        medium counts once, the finest cell's.
 *        What it gets wrong: an overset solver interpolates the donor's values into fringe
 *        points, here each cell keeps its own block's scalar (a jump at the overlap's edge where
 *        the blocks' fields disagree); cell volume is a geometric proxy for "finer" (a thin,
 *        long cell counts as fine; a solver may rank by wall distance or block priority);
 *        IBLANK fringe and orphan flags (values other than 0) count as active, holes (0) as
 *        absent; and the choice is per piece of ray, so a partially overlapping cell is cut
 *        along the other block's boundary rather than kept or dropped whole. The first slice's
 *        rule (segments composited whole in entry order, both media counted) is gone: no use
 *        wants a medium counted twice. Tests: tests/test_multiblock_overset.c.
 *   MR4  Pixels, supersampling, background, output layout, threads by rows (bit-identical for
 *        any thread count), the stats and the errors are those of cvr_raycaster_render; the
 *        default unit distance is the diagonal of the union's bounding box / 8 (R10); the tf is
 *        checked as SC1 (every block has a scalar) and SC2 over the union's scalar range.
 *   MR5  Per ray, a block's tile triangles are tested only where the ray's window point lies in
 *        the triangle's projected box grown by 1e-3 pixel (kept as floats rounded outward;
 *        cvr_camera_ray and cvr_camera_project agree far closer): a ray meets a triangle only
 *        inside its projection (orthographic: affine; perspective: every vertex in front of the
 *        eye, else the box is the whole window), so the hits, and the image, are those of the
 *        whole tile list. The rows are drawn tile by tile: the boxes' y ranges are tested once
 *        per tile and sample row, their x ranges per ray; the window point is compared rounded
 *        to float (rounding is monotone and the boxes' ends are floats: nothing the double test
 *        keeps is dropped); each pixel's samples are summed in the same order as before. */
#include "cvr/multiblock.h"
#include "cvr/raycast.h"
#include "core/ctx_internal.h"
#include "view/view_internal.h"
#include "ray_segments.h"
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#define TILE 8

typedef struct mblock {
    cvr_raycaster *rc;
    const cvr_grid *g;
    size_t *tile_start; /* ntx*nty + 1 */
    uint32_t *tile_tris;
    float *tile_box; /* MR5: 4 per tile_tris entry, its triangle's window box (x0, x1, y0, y1) */
    size_t max_tile;
    int mode; /* MR1: CVR__CAST_ALL, _POSITIVE or _ORIGIN */
    double lo[3], hi[3];
} mblock;

typedef struct mjob {
    int nb;
    mblock *b;
    const cvr_camera *cam;
    const cvr_raycast_opts *o;
    cvr__seg_tf tf;
    double overlap_tol; /* MR3: CVR__MB_OVERLAP x the union's diagonal */
    int ntx, nty;
    size_t max_tile, sum_max_tile; /* the largest tile list of any block; their sum over the blocks */
    float *f32;
    double *f64;
    pthread_mutex_t mu;
    int next_row, rows_done, nomem;
    cvr_raycast_stats stats;
} mjob;

/* R8 as raycast.c bins: the triangle's projected vertices' box grown by one pixel; a vertex at
 * or behind the eye plane (perspective) puts it in every tile. MR5: beside each tile entry, the
 * projected box grown by CVR__MB_BOX_MARGIN pixel (the whole plane for a triangle in every tile). */
#define CVR__MB_BOX_MARGIN 1e-3

/* MR5: x to float rounded down (dir < 0) or up (dir > 0): the box only grows */
static float round_out(double x, int dir)
{
    float f = (float)x;
    if (dir < 0 && (double)f > x) f = nextafterf(f, -INFINITY);
    if (dir > 0 && (double)f < x) f = nextafterf(f, INFINITY);
    return f;
}
static cvr_status bin_block(cvr_ctx *ctx, const char *fn, mjob *jb, mblock *mb)
{
    const cvr_camera *cam = jb->cam;
    size_t nt = (size_t)jb->ntx * (size_t)jb->nty, nbt = cvr_raycaster_num_boundary_tris(mb->rc);
    const double *xyz = cvr_grid_xyz_const(mb->g);
    mb->tile_start = calloc(nt + 1, sizeof *mb->tile_start);
    int *box = malloc((nbt ? nbt : 1) * 4 * sizeof *box);
    float *pbox = malloc((nbt ? nbt : 1) * 4 * sizeof *pbox);
    if (!mb->tile_start || !box || !pbox) {
        free(box);
        free(pbox);
        return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory for tiles", fn);
    }
    for (size_t t = 0; t < nbt; t++) {
        size_t pts[3];
        cvr__raycaster_tri_points(mb->rc, t, pts);
        double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
        int all = 0;
        for (int i = 0; i < 3; i++) {
            double w[3];
            cvr_camera_project(cam, xyz + 3 * pts[i], w);
            if (cam->perspective && !(w[2] < 0.0)) all = 1;
            for (int a = 0; a < 2; a++) {
                if (w[a] < lo[a]) lo[a] = w[a];
                if (w[a] > hi[a]) hi[a] = w[a];
            }
        }
        int *bx = box + 4 * t;
        float *pb = pbox + 4 * t;
        if (all || !isfinite(lo[0]) || !isfinite(lo[1]) || !isfinite(hi[0]) || !isfinite(hi[1])) {
            bx[0] = 0, bx[1] = 0, bx[2] = jb->ntx - 1, bx[3] = jb->nty - 1;
            pb[0] = -INFINITY, pb[1] = INFINITY, pb[2] = -INFINITY, pb[3] = INFINITY;
        } else {
            pb[0] = round_out(lo[0] - CVR__MB_BOX_MARGIN, -1), pb[1] = round_out(hi[0] + CVR__MB_BOX_MARGIN, 1);
            pb[2] = round_out(lo[1] - CVR__MB_BOX_MARGIN, -1), pb[3] = round_out(hi[1] + CVR__MB_BOX_MARGIN, 1);
            double x0 = floor(lo[0] - 1.0), y0 = floor(lo[1] - 1.0), x1 = floor(hi[0] + 1.0), y1 = floor(hi[1] + 1.0);
            if (x1 < 0 || y1 < 0 || x0 >= cam->width || y0 >= cam->height) {
                bx[0] = 1, bx[2] = 0, bx[1] = 1, bx[3] = 0; /* empty */
                continue;
            }
            if (x0 < 0) x0 = 0;
            if (y0 < 0) y0 = 0;
            if (x1 > cam->width - 1) x1 = cam->width - 1;
            if (y1 > cam->height - 1) y1 = cam->height - 1;
            bx[0] = (int)x0 / TILE, bx[1] = (int)y0 / TILE, bx[2] = (int)x1 / TILE, bx[3] = (int)y1 / TILE;
        }
        for (int ty = bx[1]; ty <= bx[3]; ty++)
            for (int tx = bx[0]; tx <= bx[2]; tx++) mb->tile_start[(size_t)ty * (size_t)jb->ntx + (size_t)tx + 1]++;
    }
    for (size_t t = 0; t < nt; t++) {
        if (mb->tile_start[t + 1] > mb->max_tile) mb->max_tile = mb->tile_start[t + 1];
        mb->tile_start[t + 1] += mb->tile_start[t];
    }
    cvr_status ls = cvr__limit(ctx, CVR__LIM_VIEW_BYTES,
                               cvr__mul_sat(mb->tile_start[nt], sizeof *mb->tile_tris + 4 * sizeof(float)) +
                                   cvr__mul_sat(nt, sizeof(size_t)),
                               fn);
    if (ls != CVR_OK) {
        free(box);
        free(pbox);
        return ls;
    }
    mb->tile_tris = malloc((mb->tile_start[nt] ? mb->tile_start[nt] : 1) * sizeof *mb->tile_tris);
    mb->tile_box = malloc((mb->tile_start[nt] ? mb->tile_start[nt] : 1) * 4 * sizeof *mb->tile_box);
    size_t *fill = malloc(nt * sizeof *fill);
    if (!mb->tile_tris || !mb->tile_box || !fill) {
        free(box);
        free(pbox);
        free(fill);
        return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory for tile lists", fn);
    }
    memcpy(fill, mb->tile_start, nt * sizeof *fill);
    for (size_t t = 0; t < nbt; t++) {
        const int *bx = box + 4 * t;
        for (int ty = bx[1]; ty <= bx[3]; ty++)
            for (int tx = bx[0]; tx <= bx[2]; tx++) {
                size_t k = fill[(size_t)ty * (size_t)jb->ntx + (size_t)tx]++;
                mb->tile_tris[k] = (uint32_t)t;
                memcpy(mb->tile_box + 4 * k, pbox + 4 * t, 4 * sizeof *pbox);
            }
    }
    free(fill);
    free(box);
    free(pbox);
    if (mb->max_tile > jb->max_tile) jb->max_tile = mb->max_tile;
    jb->sum_max_tile += mb->max_tile;
    return CVR_OK;
}

/* MR1: inside the box grown by 1e-9 of its diagonal (raycast.c's in_box) */
static int in_box(const double lo[3], const double hi[3], const double p[3])
{
    double d2 = 0.0;
    for (int k = 0; k < 3; k++) d2 += (hi[k] - lo[k]) * (hi[k] - lo[k]);
    double tol = 1e-9 * sqrt(d2);
    for (int k = 0; k < 3; k++)
        if (!(p[k] >= lo[k] - tol && p[k] <= hi[k] + tol)) return 0;
    return 1;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* MR5: a tile entry whose box holds the sample row's y: its x range and triangle */
typedef struct yent {
    float x0, x1;
    uint32_t tri;
} yent;

typedef struct wscratch {
    void *hits;
    cvr__seg_sink sink;
    size_t *start, *pos; /* per block: its segments' first index, the merge's cursor */
    int *act;            /* the blocks with segments, in block order */
    size_t *cur;         /* per block of a cluster (MR3): the sweep's cursor */
    uint32_t *cand;      /* MR5: a block's tile triangles whose window box holds the ray */
    yent *ylist;         /* MR5: per block, the tile entries whose box holds the sample row's y */
    size_t *ys;          /* per block: its first ylist entry (nb + 1) */
    int *touched;        /* the blocks of the cluster, in order of first member */
    size_t *ord;         /* MR2: the merged order, indices into sink.v ... */
    int *blk;            /* ... and their blocks */
    double *vol, *tp;    /* MR3: a cluster's members' cell volumes, its endpoints (2 per member) */
    int *run_blk;        /* MR2: the merge's runs (one block's consecutive segments): block ... */
    size_t *run_end;     /* ... and the end of its run in that block's list */
    size_t cap;          /* capacity of ord, blk, vol, run_blk, run_end (tp: 2 x cap) */
    int nomem;
} wscratch;

/* MR3: the overlap tolerance, relative to the union's diagonal (see the rule at the top) */
#define CVR__MB_OVERLAP 1e-9

/* MR3: the scalar of segment s at distance t (t0 <= t <= t1): its ends exactly, else linear in t
 * (as in the tet), s0 + (s1 - s0) * ((t - t0) / (t1 - t0)) in that order. */
static double seg_scalar(const cvr__ray_seg *s, double t)
{
    if (t == s->t0) return s->s0;
    if (t == s->t1) return s->s1;
    return s->s0 + (s->s1 - s->s0) * ((t - s->t0) / (s->t1 - s->t0));
}

static int grow(wscratch *w, size_t n)
{
    if (n <= w->cap) return 1;
    size_t nc = w->cap ? w->cap : 64;
    while (nc < n) nc *= 2;
    size_t *o = realloc(w->ord, nc * sizeof *o);
    if (o) w->ord = o;
    int *b = realloc(w->blk, nc * sizeof *b);
    if (b) w->blk = b;
    double *v = realloc(w->vol, nc * sizeof *v);
    if (v) w->vol = v;
    double *t = realloc(w->tp, 2 * nc * sizeof *t);
    if (t) w->tp = t;
    int *rb = realloc(w->run_blk, nc * sizeof *rb);
    if (rb) w->run_blk = rb;
    size_t *re = realloc(w->run_end, nc * sizeof *re);
    if (re) w->run_end = re;
    if (!o || !b || !v || !t || !rb || !re) return 0;
    w->cap = nc;
    return 1;
}

/* MR3: a cluster ord[i0 .. i1) of overlapping segments, swept: cut at every member's ends; on
 * each piece the member of the finest cell (smallest |cell volume|, ties to the lower block) that
 * covers it, with its scalar at the piece's ends (seg_scalar). */
static void sweep(const mjob *jb, wscratch *w, size_t i0, size_t i1, cvr__seg_acc *g)
{
    const cvr__ray_seg *v = w->sink.v;
    size_t np = 0;
    int nt = 0;
    for (size_t k = i0; k < i1; k++) { /* the cluster's blocks, in order of first member */
        int seen = 0;
        for (int q = 0; q < nt && !seen; q++) seen = w->touched[q] == w->blk[k];
        if (!seen) w->touched[nt++] = w->blk[k];
    }
    for (size_t k = i0; k < i1; k++) {
        const cvr__ray_seg *s = &v[w->ord[k]];
        w->vol[k - i0] = fabs(cvr_grid_cell_volume(jb->b[w->blk[k]].g, s->cell));
        w->tp[np++] = s->t0, w->tp[np++] = s->t1;
    }
    qsort(w->tp, np, sizeof *w->tp, cmp_double);
    for (int q = 0; q < nt; q++) w->cur[q] = i0;
    for (size_t p = 0; p + 1 < np && !g->done; p++) {
        double a = w->tp[p], b = w->tp[p + 1];
        if (!(b > a)) continue;
        size_t best = i1;
        for (int q = 0; q < nt; q++) {
            int c = w->touched[q];
            size_t k = w->cur[q];
            while (k < i1 && (w->blk[k] != c || v[w->ord[k]].t1 <= a)) k++;
            w->cur[q] = k;
            if (k == i1 || v[w->ord[k]].t0 > a) continue; /* block c does not cover (a, b) */
            if (best == i1 || w->vol[k - i0] < w->vol[best - i0] ||
                (w->vol[k - i0] == w->vol[best - i0] && w->blk[k] < w->blk[best]))
                best = k;
        }
        if (best == i1) continue; /* a gap between the members */
        const cvr__ray_seg *s = &v[w->ord[best]];
        cvr__seg_integrate(g, &jb->tf, b - a, seg_scalar(s, a), seg_scalar(s, b));
    }
}

/* One ray: MR1 per block, MR2 merge, MR3 overlaps, integrate; rgba over the background (R7). */
static void one_ray(const mjob *jb, wscratch *w, double wx, const double o[3], const double d[3], double px[4],
                    cvr_raycast_stats *st)
{
    cvr__walk_counts wc = {0, 0, 0};
    /* MR5: the window point rounded to float: rounding is monotone and the boxes' ends are
     * floats, so fx >= x0 whenever wx >= x0 (and so on): no triangle the double test keeps is
     * lost; y was tested for the sample row (render_row) */
    const float fx = (float)wx;
    w->sink.n = 0;
    for (int b = 0; b < jb->nb; b++) {
        const mblock *mb = &jb->b[b];
        w->start[b] = w->sink.n;
        size_t m = 0;
        const yent *e = w->ylist + w->ys[b], *e1 = w->ylist + w->ys[b + 1];
        for (; e < e1; e++)
            if (!(fx < e->x0 || fx > e->x1)) w->cand[m++] = e->tri;
        if (m) cvr__raycaster_segments(mb->rc, o, d, mb->mode, w->cand, m, w->hits, &w->sink, &wc);
    }
    w->start[jb->nb] = w->sink.n;
    size_t ns = w->sink.n;
    if (!grow(w, ns)) {
        w->nomem = 1;
        ns = 0;
    }
    int na = 0;
    for (int b = 0; b < jb->nb; b++) {
        w->pos[b] = w->start[b];
        if (w->start[b + 1] > w->start[b]) w->act[na++] = b;
    }
    /* MR2 in runs; MR3's fast case: no run starts before the furthest end of those before it by
     * more than the tolerance (each block's segments are in walk order, t non-decreasing, so a
     * run's furthest end is its last segment's) — then no cluster overlaps and the runs are
     * integrated whole, segment by segment, in merged order */
    const cvr__ray_seg *v = w->sink.v;
    size_t nr = 0;
    int over = 0;
    double reach = -INFINITY;
    for (size_t k = 0; k < ns;) { /* MR2: the smallest t0 next, ties to the lower block */
        int best = -1, next = -1;
        for (int q = 0; q < na; q++) { /* the block with the smallest head, and the runner-up */
            int b = w->act[q];
            if (w->pos[b] == w->start[b + 1]) continue;
            double t = w->sink.v[w->pos[b]].t0;
            if (best < 0 || t < w->sink.v[w->pos[best]].t0) next = best, best = b;
            else if (next < 0 || t < w->sink.v[w->pos[next]].t0) next = b;
        }
        /* best's segments while they come before the runner-up's head (ties: the lower block) */
        double lim = next < 0 ? INFINITY : v[w->pos[next]].t0;
        size_t p = w->pos[best], end = w->start[best + 1];
        if (reach - v[p].t0 > jb->overlap_tol) over = 1;
        do p++;
        while (p < end && (next < 0 || v[p].t0 < lim || (v[p].t0 == lim && best < next)));
        k += p - w->pos[best];
        w->pos[best] = p;
        if (v[p - 1].t1 > reach) reach = v[p - 1].t1;
        w->run_blk[nr] = best, w->run_end[nr++] = p;
    }
    cvr__seg_acc g;
    cvr__seg_acc_init(&g, jb->o->min_transmittance);
    for (int b = 0; b < jb->nb; b++) w->pos[b] = w->start[b];
    if (!over) {
        for (size_t q = 0; q < nr && !g.done; q++) {
            int b = w->run_blk[q];
            const cvr__ray_seg *sk = v + w->pos[b], *se = v + w->run_end[q];
            for (; sk < se && !g.done; sk++) cvr__seg_integrate(&g, &jb->tf, sk->t1 - sk->t0, sk->s0, sk->s1);
            w->pos[b] = w->run_end[q];
        }
        ns = 0; /* done: the cluster loop below has nothing to do */
    } else {
        size_t k = 0;
        for (size_t q = 0; q < nr; q++) {
            int b = w->run_blk[q];
            for (size_t e = w->pos[b]; e < w->run_end[q]; e++) w->ord[k] = e, w->blk[k++] = b;
            w->pos[b] = w->run_end[q];
        }
    }
    for (size_t i = 0; i < ns && !g.done;) {
        /* MR3: the cluster from segment i; r is its member of the furthest end */
        size_t r = i, j = i + 1;
        int overlaps = 0;
        for (; j < ns; j++) {
            const cvr__ray_seg *sr = &v[w->ord[r]], *sj = &v[w->ord[j]];
            if (!(sr->t1 - sj->t0 > jb->overlap_tol)) break; /* j starts at the cluster's end */
            if ((sj->t1 < sr->t1 ? sj->t1 : sr->t1) - sj->t0 > jb->overlap_tol) overlaps = 1;
            if (sj->t1 > sr->t1) r = j;
        }
        if (!overlaps) {
            for (size_t k = i; k < j && !g.done; k++) {
                const cvr__ray_seg *s = &v[w->ord[k]];
                cvr__seg_integrate(&g, &jb->tf, s->t1 - s->t0, s->s0, s->s1);
            }
        } else {
            sweep(jb, w, i, j, &g);
        }
        i = j;
    }
    const double *bg = jb->o->background;
    for (int c = 0; c < 3; c++) px[c] = g.rgb[c] + g.T * bg[c] * bg[3];
    px[3] = (1.0 - g.T) + g.T * bg[3];
    st->rays++;
    if (wc.entries) st->rays_hit++;
    st->entries += wc.entries, st->tets += wc.tets, st->lost += wc.lost, st->pieces += g.pieces;
}

static void render_row(mjob *jb, int jw, wscratch *w, cvr_raycast_stats *st)
{
    const cvr_camera *cam = jb->cam;
    int n = jb->o->supersample, W = cam->width, H = cam->height;
    size_t row0 = (size_t)(H - 1 - jw) * (size_t)W * 4;
    double inv = 1.0 / ((double)n * n);
    /* tile by tile; each pixel's samples summed in the same order (sy, then sx) as pixel by pixel */
    for (int tx = 0; tx < jb->ntx; tx++) {
        int i0 = tx * TILE, i1 = i0 + TILE < W ? i0 + TILE : W;
        size_t tidx = (size_t)(jw / TILE) * (size_t)jb->ntx + (size_t)tx;
        double sum[TILE][4];
        memset(sum, 0, sizeof sum);
        for (int sy = 0; sy < n; sy++) {
            double wy = jw + (sy + 0.5) / n;
            const float fy = (float)wy; /* MR5 as fx in one_ray */
            size_t k = 0;
            for (int b = 0; b < jb->nb; b++) { /* MR5: the tile's entries whose box holds fy */
                const mblock *mb = &jb->b[b];
                size_t ne = mb->tile_start[tidx + 1] - mb->tile_start[tidx];
                const float *bb = mb->tile_box + 4 * mb->tile_start[tidx];
                const uint32_t *tt = mb->tile_tris + mb->tile_start[tidx];
                w->ys[b] = k;
                for (size_t q = 0; q < ne; q++, bb += 4)
                    if (!(fy < bb[2] || fy > bb[3])) w->ylist[k].x0 = bb[0], w->ylist[k].x1 = bb[1], w->ylist[k++].tri = tt[q];
            }
            w->ys[jb->nb] = k;
            for (int i = i0; i < i1; i++)
                for (int sx = 0; sx < n; sx++) {
                    double o[3], d[3], px[4], wx = i + (sx + 0.5) / n;
                    cvr_camera_ray(cam, wx, wy, o, d);
                    one_ray(jb, w, wx, o, d, px, st);
                    for (int c = 0; c < 4; c++) sum[i - i0][c] += px[c];
                }
        }
        for (int i = i0; i < i1; i++)
            for (int c = 0; c < 4; c++) { /* R11: the float image is the double one rounded once */
                if (jb->f64) jb->f64[row0 + 4 * (size_t)i + (size_t)c] = sum[i - i0][c] * inv;
                else jb->f32[row0 + 4 * (size_t)i + (size_t)c] = (float)(sum[i - i0][c] * inv);
            }
    }
}

static void *worker(void *arg)
{
    mjob *jb = arg;
    cvr_raycast_stats st;
    memset(&st, 0, sizeof st);
    wscratch w;
    memset(&w, 0, sizeof w);
    w.hits = malloc(cvr__raycaster_scratch_bytes(jb->max_tile));
    w.start = malloc(((size_t)jb->nb + 1) * sizeof *w.start);
    w.pos = malloc(((size_t)jb->nb + 1) * sizeof *w.pos);
    w.cur = malloc((size_t)jb->nb * sizeof *w.cur);
    w.act = malloc((size_t)jb->nb * sizeof *w.act);
    w.cand = malloc((jb->max_tile ? jb->max_tile : 1) * sizeof *w.cand);
    w.ylist = malloc((jb->sum_max_tile ? jb->sum_max_tile : 1) * sizeof *w.ylist);
    w.ys = malloc(((size_t)jb->nb + 1) * sizeof *w.ys);
    w.touched = malloc((size_t)jb->nb * sizeof *w.touched);
    int bad = !w.hits || !w.start || !w.pos || !w.cur || !w.cand || !w.act || !w.ylist || !w.ys || !w.touched;
    for (;;) {
        pthread_mutex_lock(&jb->mu);
        if (bad) jb->nomem = 1;
        int row = jb->nomem ? jb->cam->height : jb->next_row++;
        pthread_mutex_unlock(&jb->mu);
        if (row >= jb->cam->height) break;
        render_row(jb, row, &w, &st);
        pthread_mutex_lock(&jb->mu);
        if (w.sink.nomem || w.nomem) jb->nomem = 1;
        else jb->rows_done++;
        if (jb->o->progress && !jb->nomem) jb->o->progress(jb->o->progress_user, jb->rows_done, jb->cam->height);
        pthread_mutex_unlock(&jb->mu);
    }
    free(w.hits);
    free(w.start);
    free(w.pos);
    free(w.cur);
    free(w.cand);
    free(w.ylist);
    free(w.ys);
    free(w.act);
    free(w.touched);
    free(w.ord);
    free(w.blk);
    free(w.vol);
    free(w.tp);
    free(w.run_blk);
    free(w.run_end);
    free(w.sink.v);
    pthread_mutex_lock(&jb->mu);
    jb->stats.rays += st.rays, jb->stats.rays_hit += st.rays_hit, jb->stats.entries += st.entries;
    jb->stats.tets += st.tets, jb->stats.pieces += st.pieces, jb->stats.lost += st.lost;
    pthread_mutex_unlock(&jb->mu);
    return NULL;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static cvr_status render_mb(cvr_ctx *ctx, const char *fn, const cvr_multiblock *m, const cvr_tf *tf,
                            const cvr_camera *cam, const cvr_raycast_opts *opts, cvr_image *out, double *f64,
                            size_t f64_len, cvr_raycast_stats *stats)
{
    if (!m || !tf || !cam || (!out && !f64)) return cvr__error(ctx, CVR_ERR_ARG, "%s: NULL argument", fn);
    cvr_raycast_opts o = CVR_RAYCAST_OPTS_INIT;
    if (opts) o = *opts;
    cvr_status st = cvr__raycast_check_opts(ctx, fn, &o);
    if (st) return st;
    int nb = cvr_multiblock_num_blocks(m);
    if (nb < 1) return cvr__error(ctx, CVR_ERR_ARG, "%s: the multi-block grid has no blocks", fn);
    for (int b = 0; b < nb; b++) /* MR4: SC1 per block */
        if (!strcmp(cvr_grid_scalar_name(cvr_multiblock_block(m, b)), "none"))
            return cvr__error(ctx, CVR_ERR_ARG, "%s: block %d (%s) has no scalar field (a PLOT3D XYZ file read without "
                              "a Q file): read it with its Q file before rendering", fn, b,
                              cvr_grid_source(cvr_multiblock_block(m, b)));
    double smin, smax, lo[3], hi[3];
    cvr_multiblock_scalar_range(m, &smin, &smax);
    size_t ntf = cvr_tf_num_points(tf);
    const cvr_tf_point *tp = cvr_tf_points_abs(tf);
    /* MR4: SC2 over the blocks' union range */
    if ((st = cvr__check_tf_range(ctx, tf, smin, smax, cvr_grid_scalar_name(cvr_multiblock_block(m, 0)), fn)) != CVR_OK)
        return st;
    if (cam->width < 1 || cam->height < 1 || cam->width > 16384 || cam->height > 16384)
        return cvr__error(ctx, CVR_ERR_ARG, "%s: camera size %dx%d outside 1..16384", fn, cam->width, cam->height);
    if ((st = cvr__limit(ctx, CVR__LIM_PIXELS, (uint64_t)cam->width * (uint64_t)cam->height, fn)) != CVR_OK) return st;
    if (!out && f64_len / 4 < (size_t)cam->width * (size_t)cam->height)
        return cvr__error(ctx, CVR_ERR_ARG, "%s: the buffer holds %zu doubles, a %dx%d RGBA image needs %zu", fn, f64_len,
                          cam->width, cam->height, (size_t)cam->width * (size_t)cam->height * 4);
    double t0 = now_s();
    /* R10 over the union */
    cvr_multiblock_bounds(m, lo, hi);
    double u = o.unit_distance;
    double dd = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                     (hi[2] - lo[2]) * (hi[2] - lo[2]));
    if (!(u > 0.0)) u = dd > 0.0 ? dd / 8.0 : 1.0;
    mjob jb;
    memset(&jb, 0, sizeof jb);
    jb.nb = nb, jb.cam = cam, jb.o = &o, jb.f64 = out ? NULL : f64;
    jb.overlap_tol = CVR__MB_OVERLAP * dd;
    jb.tf.n = (int)ntf, jb.tf.p = tp, jb.tf.inv_u = o.opacity / u, jb.tf.gain = o.intensity;
    if ((st = cvr__raycast_check_tf(ctx, fn, &jb.tf)) != CVR_OK) return st;
    jb.ntx = (cam->width + TILE - 1) / TILE;
    jb.nty = (cam->height + TILE - 1) / TILE;
    jb.b = calloc((size_t)nb, sizeof *jb.b);
    if (!jb.b) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", fn);
    for (int b = 0; b < nb && !st; b++) {
        mblock *mb = &jb.b[b];
        mb->g = cvr_multiblock_block(m, b);
        if ((st = cvr_raycaster_create(ctx, mb->g, &mb->rc)) != CVR_OK) break;
        if (cvr_raycaster_num_boundary_tris(mb->rc) > UINT32_MAX) {
            st = cvr__error(ctx, CVR_ERR_UNSUPPORTED, "%s: block %d: more than 2^32 boundary triangles", fn, b);
            break;
        }
        cvr_grid_bounds(mb->g, mb->lo, mb->hi);
        mb->mode = !cam->perspective ? CVR__CAST_ALL
                   : in_box(mb->lo, mb->hi, cam->eye) ? CVR__CAST_ORIGIN
                                                      : CVR__CAST_POSITIVE;
        st = bin_block(ctx, fn, &jb, mb);
    }
    if (!st && out) {
        st = cvr_image_alloc(ctx, out, cam->width, cam->height, CVR_PIXEL_F32);
        if (!st) jb.f32 = out->f32;
    }
    int mu_ok = 0, allocated = !st && out;
    if (!st) {
        if (pthread_mutex_init(&jb.mu, NULL) != 0) st = cvr__error(ctx, CVR_ERR_NOMEM, "%s: cannot create a mutex", fn);
        else mu_ok = 1;
    }
    if (!st) {
        int nth = o.threads;
        if (nth == 0) {
            long c = sysconf(_SC_NPROCESSORS_ONLN);
            nth = c < 1 ? 1 : c > 256 ? 256 : (int)c;
        }
        if (nth > cam->height) nth = cam->height;
        pthread_t th[256];
        int started = 0;
        for (int i = 1; i < nth; i++) {
            if (pthread_create(&th[started], NULL, worker, &jb) != 0) break;
            started++;
        }
        worker(&jb);
        for (int i = 0; i < started; i++) pthread_join(th[i], NULL);
        if (jb.nomem || jb.rows_done != cam->height)
            st = cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory in a worker thread", fn);
    }
    if (mu_ok) pthread_mutex_destroy(&jb.mu);
    for (int b = 0; b < nb; b++) {
        cvr_raycaster_destroy(jb.b[b].rc);
        free(jb.b[b].tile_start);
        free(jb.b[b].tile_tris);
        free(jb.b[b].tile_box);
    }
    free(jb.b);
    if (st) {
        if (allocated) cvr_image_free(out);
        return st;
    }
    if (stats) {
        *stats = jb.stats;
        stats->seconds = now_s() - t0;
    }
    return CVR_OK;
}

cvr_status cvr_multiblock_raycast_render_f64(cvr_ctx *ctx, const cvr_multiblock *mb, const cvr_tf *tf,
                                             const cvr_camera *cam, const cvr_raycast_opts *opts, double *out,
                                             size_t out_len, cvr_raycast_stats *stats)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "cvr_multiblock_raycast_render_f64: NULL argument");
    return render_mb(ctx, "cvr_multiblock_raycast_render_f64", mb, tf, cam, opts, NULL, out, out_len, stats);
}

cvr_status cvr_multiblock_raycast_render(cvr_ctx *ctx, const cvr_multiblock *mb, const cvr_tf *tf,
                                         const cvr_camera *cam, const cvr_raycast_opts *opts, cvr_image *out,
                                         cvr_raycast_stats *stats)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "cvr_multiblock_raycast_render: NULL argument");
    return render_mb(ctx, "cvr_multiblock_raycast_render", mb, tf, cam, opts, out, NULL, 0, stats);
}
