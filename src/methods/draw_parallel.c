/* draw_parallel.c — the renderer's draw on several threads by screen rows (MS11): the
 * framebuffer's rows are split into one contiguous range per raster thread, balanced by an
 * estimate of each cell's work (MS11b), and every thread walks the whole visibility order, shading and
 * submitting only the cells whose rows meet its range, into its own row-range raster (raster
 * rule R4c). So the shading and primitive set-up that one thread did for every cell are shared
 * out, not only the fragment drawing. Every pixel gets the same fragments in the same order as on
 * one thread, so the same bytes and counters. Used by cvr_renderer_draw (renderer.c) when the
 * raster has several row owners and nothing needs the raster's global primitive numbering
 * (MS7 records, R23 traces). */
#include "method_internal.h"
#include "core/ctx_internal.h"
#include "raster/raster_internal.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define PAR_MAX 64          /* at most this many row ranges */
#define PAR_SKIP 0xFFFFu    /* an ordered cell that is not drawn (rows are < 16384, R1) */

typedef struct par_worker {
    const cvr__method_vtable *vt;
    void *m;
    const uint32_t *cells;
    const uint16_t *blo, *bhi; /* per ordered cell: its first and last row, or PAR_SKIP */
    const uint8_t *owner;      /* per row: the worker whose range holds it */
    size_t count;
    int k, b0, b1;             /* this worker and its rows */
    cvr__draw_args a;          /* its copy: own raster, own primitive count */
    cvr_raster *ra;
    cvr_ctx ctx;               /* its messages; the caller's limits */
    cvr_status st;
    size_t err_q, last_q;      /* the ordered cell that failed; the last one it drew as home */
    double ncells, nrows, secs; /* the cells it drew, their rows, its thread's CPU time (MS11b) */
} par_worker;

static double cpu_s(void)
{
    struct timespec ts;
    if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) != 0) return 0.0;
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* MS11: worker k draws, in visibility order, each cell whose rows meet its range. A cell's
 * primitives are counted (raster submission counters and the method's count) by its home
 * worker only, the one whose range holds the cell's first row (clamped to the framebuffer), so
 * that every cell is counted exactly once, also one wholly outside the framebuffer. */
static cvr_status par_work(void *arg, int p, size_t q0, size_t q1)
{
    par_worker *w = (par_worker *)arg + p;
    (void)q0;
    (void)q1;
    w->last_q = SIZE_MAX;
    const double t0 = cpu_s();
    for (size_t q = 0; q < w->count; q++) {
        const unsigned lo = w->blo[q];
        if (lo == PAR_SKIP) continue;
        const int home = w->owner[lo] == w->k;
        if (!home && ((int)w->bhi[q] < w->b0 || (int)lo > w->b1)) continue;
        uint64_t p0 = 0, d0 = 0;
        const uint64_t ap = w->a.primitives;
        cvr__raster_counts(w->ra, &p0, &d0);
        w->ncells++;
        w->nrows += (double)(w->bhi[q] - lo + 1);
        cvr_status s = w->vt->draw_cell(w->m, &w->ctx, &w->a, w->cells[q]);
        if (!home) {
            cvr__raster_set_counts(w->ra, p0, d0);
            w->a.primitives = ap;
        } else {
            w->last_q = q;
        }
        if (s != CVR_OK) {
            w->st = s;
            w->err_q = q;
            w->secs = 0.0;
            return s;
        }
    }
    w->secs = cpu_s() - t0;
    return CVR_OK;
}

/* The rows [*lo, *hi] that a primitive with vertex y in the extent [y0, y1] may cover, clamped to
 * the h rows: R7 samples row j at y = j + 1/2, so rows ceil(y0 - 1/2) .. floor(y1 - 1/2), widened
 * by PAR_EPS for the snapping of R2 (at most 1/512 pixel) and the float rounding of the window
 * positions (relative 2^-24, taken as 2^-22). An extent that is not finite (or far outside any
 * framebuffer) meets every row. */
#define PAR_EPS 0.01
static void extent_rows(const double y[2], int h, unsigned *lo, unsigned *hi)
{
    if (!(y[0] >= -4194304.0 && y[1] <= 4194304.0 && y[0] <= y[1])) {
        *lo = 0;
        *hi = (unsigned)(h - 1);
        return;
    }
    double j0 = floor(y[0] - 0.5 - PAR_EPS - fabs(y[0]) * 0x1p-22);
    double j1 = floor(y[1] - 0.5 + PAR_EPS + fabs(y[1]) * 0x1p-22);
    j0 = j0 < 0.0 ? 0.0 : (j0 > h - 1 ? h - 1 : j0);
    j1 = j1 < 0.0 ? 0.0 : (j1 > h - 1 ? h - 1 : j1);
    *lo = (unsigned)j0;
    *hi = (unsigned)j1;
}

/* The drawn cells of ordered cells q0..q1, their rows, and per row the weight of the cells that
 * start there (MS11b), into slice p's histogram. */
typedef struct pre_job {
    const cvr__method_vtable *vt;
    const void *m;
    const cvr__draw_args *a;
    uint16_t *blo, *bhi;
    double *wt; /* parts x h */
    uint64_t nd[PAR_MAX];
    double total[PAR_MAX];
    double rc;
    int h;
} pre_job;

static cvr_status pre_work(void *arg, int p, size_t q0, size_t q1)
{
    pre_job *J = arg;
    double *wt = J->wt + (size_t)p * (size_t)J->h;
    uint64_t nd = 0;
    double total = 0.0;
    for (size_t q = q0; q < q1; q++) {
        const uint32_t c = J->a->cells[q];
        J->blo[q] = J->bhi[q] = PAR_SKIP;
        if ((J->a->select && !J->a->select[c]) || !J->vt->ready(J->m, c)) continue;
        nd++;
        double y[2] = {NAN, NAN};
        if (!J->vt->cell_rows(J->m, J->a, c, y)) y[0] = y[1] = NAN;
        unsigned lo, hi;
        extent_rows(y, J->h, &lo, &hi);
        J->blo[q] = (uint16_t)lo;
        J->bhi[q] = (uint16_t)hi;
        const double wc = 1.0 + J->rc * (double)(hi - lo + 1); /* MS11b: a cell's work */
        wt[lo] += wc;
        total += wc;
    }
    J->nd[p] = nd;
    J->total[p] = total;
    return CVR_OK;
}

int cvr__draw_parallel_ok(const cvr__method_vtable *vt, const cvr_raster *ra, size_t count, int fb_h)
{
    return vt->cell_rows && count >= CVR__PAR_MIN_CELLS && cvr__raster_owner_count(ra) >= 2 && !cvr__raster_traced(ra) &&
           fb_h >= 2 * (1 << CVR__BAND_SHIFT);
}

cvr_status cvr__draw_parallel(cvr_ctx *ctx, const cvr__method_vtable *vt, void *m, cvr__draw_args *a, int fb_h,
                              double *row_cost, uint64_t *drawn, int *done)
{
    const double rc = *row_cost;
    *done = 0;
    const int nb = fb_h; /* rows */
    int n = cvr__raster_owner_count(a->raster);
    if (n > PAR_MAX) n = PAR_MAX;
    const size_t count = a->count;
    const int npre = count >= 8192 ? n : 1; /* the first pass in slices too, when it is long */
    uint16_t *blo = malloc((count ? count : 1) * 2 * sizeof *blo);
    double *wt = calloc((size_t)nb * (size_t)npre, sizeof *wt);
    uint8_t *owner = malloc((size_t)nb);
    par_worker *w = calloc((size_t)n, sizeof *w);
    cvr_status *sts = calloc((size_t)n, sizeof *sts);
    if (!blo || !wt || !owner || !w || !sts) { /* no memory for the partition: draw on one thread */
        free(blo), free(wt), free(owner), free(w), free(sts);
        return CVR_OK;
    }
    uint16_t *bhi = blo + (count ? count : 1);
    /* the drawn cells, their rows, and per row the weight of the cells starting there */
    pre_job J;
    memset(&J, 0, sizeof J);
    J.vt = vt;
    J.m = m;
    J.a = a;
    J.blo = blo;
    J.bhi = bhi;
    J.wt = wt;
    J.rc = rc;
    J.h = nb;
    cvr__run_slices(npre, count, pre_work, &J, sts);
    uint64_t nd = 0;
    double total = 0.0;
    for (int p = 0; p < npre; p++) {
        nd += J.nd[p];
        total += J.total[p];
        if (p)
            for (int j = 0; j < nb; j++) wt[j] += wt[(size_t)p * (size_t)nb + (size_t)j];
    }
    /* MS11: contiguous ranges, range k starting at the first row where the running weight
     * reaches k/n of the total (a range may be empty when the weight is lumped). MS11b: a
     * cell weighs 1 + row_cost x its rows, at its first row. */
    int start[PAR_MAX + 1];
    start[0] = 0;
    {
        double run = 0.0;
        int k = 1;
        for (int b = 0; b < nb && k < n; b++) {
            while (k < n && run * n >= total * k) start[k++] = b;
            run += wt[b];
        }
        while (k < n) start[k++] = nb;
        start[n] = nb;
    }
    for (int k = 0; k < n; k++)
        for (int b = start[k]; b < start[k + 1]; b++) owner[b] = (uint8_t)k;
    cvr_status s = CVR_OK;
    for (int k = 0; k < n && s == CVR_OK; k++) {
        par_worker *v = &w[k];
        v->vt = vt;
        v->m = m;
        v->cells = a->cells;
        v->blo = blo;
        v->bhi = bhi;
        v->owner = owner;
        v->count = count;
        v->k = k;
        v->b0 = start[k];
        v->b1 = start[k + 1] - 1;
        v->a = *a;
        v->a.primitives = 0;
        v->err_q = SIZE_MAX;
        v->last_q = SIZE_MAX;
        memset(&v->ctx, 0, sizeof v->ctx);
        if (ctx) v->ctx.limits = ctx->limits;
        else {
            const cvr_limits d = CVR_LIMITS_INIT;
            v->ctx.limits = d;
        }
        if (v->b1 < v->b0) continue; /* an empty range: no rows of its own, home of no cell */
        s = cvr__raster_create_range(&v->ctx, a->raster, k, n, v->b0, v->b1, &v->ra);
        if (s == CVR_OK) v->a.raster = v->ra;
    }
    if (s == CVR_OK) s = cvr__raster_drain(a->raster); /* what the caller queued goes first */
    if (s != CVR_OK) {
        for (int k = 0; k < n; k++) cvr_raster_destroy(w[k].ra);
        free(blo), free(wt), free(owner), free(w), free(sts);
        return s == CVR_ERR_NOMEM ? CVR_OK : s; /* no memory for the ranges: one thread draws */
    }
    /* every range on its own thread (the caller runs the first); empty ranges return at once */
    for (int k = 0; k < n; k++)
        if (!w[k].ra) w[k].count = 0;
    cvr__run_slices(n, (size_t)n, par_work, w, sts);
    /* MS11b: the cost of a row against a cell's, fitted to the threads' CPU times t_k = A C_k +
     * B R_k (C_k cells, R_k their rows) by least squares, B / A kept for the next draw of this
     * renderer, half-way from the last value, within [1/64, 64]. Only the division of the rows
     * follows it: it moves the work between threads, never a byte of the image. */
    {
        double cc = 0, cr = 0, rr = 0, ct = 0, rt = 0;
        for (int k = 0; k < n; k++) {
            cc += w[k].ncells * w[k].ncells;
            cr += w[k].ncells * w[k].nrows;
            rr += w[k].nrows * w[k].nrows;
            ct += w[k].ncells * w[k].secs;
            rt += w[k].nrows * w[k].secs;
        }
        const double det = cc * rr - cr * cr;
        if (det > 1e-9 * cc * rr) {
            const double A = (ct * rr - cr * rt) / det, B = (cc * rt - cr * ct) / det;
            if (A > 0.0 && B > 0.0) {
                double nr = 0.5 * (rc + B / A);
                *row_cost = nr < 1.0 / 64 ? 1.0 / 64 : (nr > 64.0 ? 64.0 : nr);
            }
        }
    }
    /* the first failure in visibility order is the draw's error, as on one thread */
    size_t eq = SIZE_MAX, lq = 0;
    int ek = -1, lk = -1;
    for (int k = 0; k < n; k++) {
        if (w[k].st != CVR_OK && w[k].err_q < eq) eq = w[k].err_q, ek = k;
        if (w[k].last_q != SIZE_MAX && (lk < 0 || w[k].last_q > lq)) lq = w[k].last_q, lk = k;
    }
    /* the counters of every range, and the state after the last cell (its home drew it) */
    cvr_status as = CVR_OK;
    for (int k = 0; k < n; k++) {
        if (!w[k].ra) continue;
        a->primitives += w[k].a.primitives;
        if (as == CVR_OK) as = cvr__raster_absorb(a->raster, w[k].ra, k == lk);
    }
    for (int k = 0; k < n; k++) cvr_raster_destroy(w[k].ra);
    if (ek >= 0) s = cvr__error(ctx, w[ek].st, "%s", w[ek].ctx.msg);
    else s = as;
    free(blo), free(wt), free(owner), free(w), free(sts);
    *drawn = nd;
    *done = 1;
    return s;
}
