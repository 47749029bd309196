/* raycast_multiblock.c — the exact oracle across the blocks of a cvr_multiblock (issue 31).
 *   MR1  Per ray, each block is traced on its own by the oracle's walk (raycast.c, M2): the
 *        block's boundary triangles binned per 8 x 8-pixel tile as R8 bins them, the ray's
 *        entries gathered as the oracle gathers them (orthographic: every entry; perspective:
 *        those at t > 0, or, with the eye inside the block's box grown by 1e-9 of its diagonal,
 *        every entry integrated from t = 0 — E4 without a located eye), and its tet segments
 *        (entry t, exit t, scalars) collected instead of integrated. Each block's own IBLANK holes
 *        and hidden cells are never entered.
 *   MR2  The segments of all blocks are merged by entry distance t0 (a k-way merge of the blocks'
 *        lists, each already in walk order; ties go to the lower block) and integrated front to
 *        back by the segment integral the oracle uses (G1-G3 of view/segment_integral.c), stopped
 *        below min_transmittance. Where blocks abut at a point-matched interface, the exit t of
 *        one block and the entry t of the next are the same face point computed from the same
 *        three vertices (to rounding), so a grid split into blocks gives the single grid's image
 *        to rounding (tests/test_multiblock.c: <= 1e-12 RMSE).
 *   MR3  Overlapping (overset) blocks, the rule of this first slice: segments are composited
 *        whole in order of their entry t, each with its own block's scalar and the one transfer
 *        function. What it gets wrong: where active cells of two blocks overlap, both media are
 *        counted (the overlap's optical depth is the sum of the two, not one block's, as an
 *        overset solver's "finer cell wins" interpolation would give), and two overlapping
 *        segments are composited one after the other instead of interleaved. Blank the overlap in
 *        one block (IBLANK 0) to count it once.
 *   MR4  Pixels, supersampling, background, output layout, threads by rows (bit-identical for
 *        any thread count), the stats and the errors are those of cvr_raycaster_render; the
 *        default unit distance is the diagonal of the union's bounding box / 8 (R10); the tf is
 *        checked as SC1 (every block has a scalar) and SC2 over the union's scalar range. */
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
    int ntx, nty;
    size_t max_tile;
    float *f32;
    double *f64;
    pthread_mutex_t mu;
    int next_row, rows_done, nomem;
    cvr_raycast_stats stats;
} mjob;

/* R8 as raycast.c bins: the triangle's projected vertices' box grown by one pixel; a vertex at
 * or behind the eye plane (perspective) puts it in every tile. */
static cvr_status bin_block(cvr_ctx *ctx, const char *fn, mjob *jb, mblock *mb)
{
    const cvr_camera *cam = jb->cam;
    size_t nt = (size_t)jb->ntx * (size_t)jb->nty, nbt = cvr_raycaster_num_boundary_tris(mb->rc);
    const double *xyz = cvr_grid_xyz_const(mb->g);
    mb->tile_start = calloc(nt + 1, sizeof *mb->tile_start);
    int *box = malloc((nbt ? nbt : 1) * 4 * sizeof *box);
    if (!mb->tile_start || !box) {
        free(box);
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
        if (all || !isfinite(lo[0]) || !isfinite(lo[1]) || !isfinite(hi[0]) || !isfinite(hi[1])) {
            bx[0] = 0, bx[1] = 0, bx[2] = jb->ntx - 1, bx[3] = jb->nty - 1;
        } else {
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
                               cvr__mul_sat(mb->tile_start[nt], sizeof *mb->tile_tris) + cvr__mul_sat(nt, sizeof(size_t)),
                               fn);
    if (ls != CVR_OK) {
        free(box);
        return ls;
    }
    mb->tile_tris = malloc((mb->tile_start[nt] ? mb->tile_start[nt] : 1) * sizeof *mb->tile_tris);
    size_t *fill = malloc(nt * sizeof *fill);
    if (!mb->tile_tris || !fill) {
        free(box);
        free(fill);
        return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory for tile lists", fn);
    }
    memcpy(fill, mb->tile_start, nt * sizeof *fill);
    for (size_t t = 0; t < nbt; t++) {
        const int *bx = box + 4 * t;
        for (int ty = bx[1]; ty <= bx[3]; ty++)
            for (int tx = bx[0]; tx <= bx[2]; tx++) mb->tile_tris[fill[(size_t)ty * (size_t)jb->ntx + (size_t)tx]++] = (uint32_t)t;
    }
    free(fill);
    free(box);
    if (mb->max_tile > jb->max_tile) jb->max_tile = mb->max_tile;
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

typedef struct wscratch {
    void *hits;
    cvr__seg_sink sink;
    size_t *start, *pos; /* per block: its segments' first index, the merge's cursor */
} wscratch;

/* One ray: MR1 per block, MR2 merge and integrate; rgba over the background (R7). */
static void one_ray(const mjob *jb, wscratch *w, size_t tidx, const double o[3], const double d[3], double px[4],
                    cvr_raycast_stats *st)
{
    cvr__walk_counts wc = {0, 0, 0};
    w->sink.n = 0;
    for (int b = 0; b < jb->nb; b++) {
        const mblock *mb = &jb->b[b];
        w->start[b] = w->sink.n;
        size_t n = mb->tile_start[tidx + 1] - mb->tile_start[tidx];
        if (n) cvr__raycaster_segments(mb->rc, o, d, mb->mode, mb->tile_tris + mb->tile_start[tidx], n, w->hits, &w->sink, &wc);
    }
    w->start[jb->nb] = w->sink.n;
    for (int b = 0; b < jb->nb; b++) w->pos[b] = w->start[b];
    cvr__seg_acc g;
    cvr__seg_acc_init(&g, jb->o->min_transmittance);
    for (;;) { /* MR2: the smallest t0 next, ties to the lower block */
        int best = -1;
        for (int b = 0; b < jb->nb; b++)
            if (w->pos[b] < w->start[b + 1] &&
                (best < 0 || w->sink.v[w->pos[b]].t0 < w->sink.v[w->pos[best]].t0))
                best = b;
        if (best < 0 || g.done) break;
        const cvr__ray_seg *s = &w->sink.v[w->pos[best]++];
        cvr__seg_integrate(&g, &jb->tf, s->t1 - s->t0, s->s0, s->s1);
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
    for (int i = 0; i < W; i++) {
        double sum[4] = {0, 0, 0, 0};
        size_t tidx = (size_t)(jw / TILE) * (size_t)jb->ntx + (size_t)(i / TILE);
        for (int sy = 0; sy < n; sy++)
            for (int sx = 0; sx < n; sx++) {
                double o[3], d[3], px[4];
                cvr_camera_ray(cam, i + (sx + 0.5) / n, jw + (sy + 0.5) / n, o, d);
                one_ray(jb, w, tidx, o, d, px, st);
                for (int c = 0; c < 4; c++) sum[c] += px[c];
            }
        for (int c = 0; c < 4; c++) { /* R11: the float image is the double one rounded once */
            if (jb->f64) jb->f64[row0 + 4 * (size_t)i + (size_t)c] = sum[c] * inv;
            else jb->f32[row0 + 4 * (size_t)i + (size_t)c] = (float)(sum[c] * inv);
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
    int bad = !w.hits || !w.start || !w.pos;
    for (;;) {
        pthread_mutex_lock(&jb->mu);
        if (bad) jb->nomem = 1;
        int row = jb->nomem ? jb->cam->height : jb->next_row++;
        pthread_mutex_unlock(&jb->mu);
        if (row >= jb->cam->height) break;
        render_row(jb, row, &w, &st);
        pthread_mutex_lock(&jb->mu);
        if (w.sink.nomem) jb->nomem = 1;
        else jb->rows_done++;
        if (jb->o->progress && !jb->nomem) jb->o->progress(jb->o->progress_user, jb->rows_done, jb->cam->height);
        pthread_mutex_unlock(&jb->mu);
    }
    free(w.hits);
    free(w.start);
    free(w.pos);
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
    if (!(u > 0.0)) {
        double dd = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                         (hi[2] - lo[2]) * (hi[2] - lo[2]));
        u = dd > 0.0 ? dd / 8.0 : 1.0;
    }
    mjob jb;
    memset(&jb, 0, sizeof jb);
    jb.nb = nb, jb.cam = cam, jb.o = &o, jb.f64 = out ? NULL : f64;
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
