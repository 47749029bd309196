/* raster_trace.c — precision tracing of the emulated VGX pipeline (issue 14; paper §3.2 and §6:
 * "small cells may contribute well under 1/256"): a per-pixel map of the fragments the 8-bit
 * blend lost (R16) and a probe recording every fragment of one pixel, for `cvr render
 * --lost-map` and `cvr pick`. The records are written by frag_general (raster_triangle.c), the
 * reference fragment path every fragment takes while a trace is attached (R23). Like the stats'
 * counter (R16b), the lost map and the probe's lost flags need both buffers (R25b, R26b).
 * Omits: tracing several pixels at once, depth or coverage of the fragments. */
#include "raster_internal.h"
#include "core/ctx_internal.h"
#include <stdlib.h>
#include <string.h>

cvr_status cvr_trace_create(cvr_ctx *ctx, const cvr_trace_opts *opts, cvr_trace **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "trace: NULL output pointer");
    *out = NULL;
    if (!opts) return cvr__error(ctx, CVR_ERR_ARG, "trace: NULL options");
    if (opts->probe && (opts->probe_x < 0 || opts->probe_y < 0))
        return cvr__error(ctx, CVR_ERR_ARG, "trace: probed pixel (%d, %d) has a negative coordinate", opts->probe_x,
                          opts->probe_y);
    if (opts->probe_cap > CVR_TRACE_MAX_RECORDS)
        return cvr__error(ctx, CVR_ERR_ARG, "trace: %zu probe records asked, at most %zu", opts->probe_cap,
                          (size_t)CVR_TRACE_MAX_RECORDS);
    cvr_trace *t = calloc(1, sizeof *t);
    if (!t) return cvr__error(ctx, CVR_ERR_NOMEM, "trace: out of memory");
    t->ctx = ctx;
    t->opts = *opts;
    t->probe_pix = SIZE_MAX;
    t->cap = opts->probe_cap ? opts->probe_cap : CVR_TRACE_DEFAULT_RECORDS;
    *out = t;
    return CVR_OK;
}

void cvr_trace_destroy(cvr_trace *t)
{
    if (!t) return;
    free(t->map);
    free(t->rec);
    free(t);
}

/* R26: the probed pixel is resolved at the first attachment: window row y = probe_y, or
 * h - 1 - probe_y when it counts from the top (the row cvr_fb_to_image writes first).
 * R25b: a lost count needs both buffers (R16b), so the map is kept only while every raster the
 * trace is attached to has both: attached to one without, the map is never made or is dropped
 * (cvr_trace_lost_map reads NULL from then on; a part-counted map would be a wrong number). */
cvr_status cvr__trace_bind(cvr_trace *t, cvr_ctx *ctx, int w, int h, int both)
{
    if (t->w) {
        if (t->w != w || t->h != h)
            return cvr__error(ctx, CVR_ERR_DIMS, "trace: made for a %dx%d framebuffer, attached to a %dx%d one", t->w,
                              t->h, w, h);
        if (!both) { /* R25b */
            free(t->map);
            t->map = NULL;
        }
        return CVR_OK;
    }
    if (t->opts.probe && (t->opts.probe_x >= w || t->opts.probe_y >= h))
        return cvr__error(ctx, CVR_ERR_ARG, "trace: pixel (%d, %d) is outside the %dx%d framebuffer (x 0..%d, y 0..%d)",
                          t->opts.probe_x, t->opts.probe_y, w, h, w - 1, h - 1);
    if (t->opts.lost_map && both) { /* R25b */
        t->map = calloc((size_t)w * (size_t)h, sizeof *t->map);
        if (!t->map) return cvr__error(ctx, CVR_ERR_NOMEM, "trace: out of memory for a %dx%d lost-fragment map", w, h);
    }
    if (t->opts.probe) {
        t->px = t->opts.probe_x;
        t->py = t->opts.probe_from_top ? h - 1 - t->opts.probe_y : t->opts.probe_y;
        t->probe_pix = (size_t)t->py * (size_t)w + (size_t)t->px;
    }
    t->w = w;
    t->h = h;
    return CVR_OK;
}

/* Called by the one thread that owns the pixel's row (R4): the map entry and the probe
 * records are written by that thread alone, in submission order, so they are the same for
 * any thread count. */
void cvr__trace_fragment(const cvr__job *job, size_t pix, const uint8_t s8[4], const float *sf, const uint8_t b8[4],
                         const float bf[4], int lost, int sat)
{
    cvr_trace *t = job->trace;
    /* R25: one count per lost fragment (the stats' lost counter, pixel by pixel), saturating */
    if (lost && t->map && t->map[pix] != UINT32_MAX) t->map[pix]++;
    if (pix != t->probe_pix) return;
    t->seen++;
    /* R26: the first `cap` fragments are kept, in drawing order; the array grows by doubling
     * from 64 records (an allocation failure stops the recording, nomem, never the drawing) */
    if (t->nrec >= t->cap || t->nomem) return;
    if (t->nrec == t->arec) {
        size_t na = t->arec ? t->arec * 2 : 64;
        if (na > t->cap) na = t->cap;
        cvr_trace_frag *nr = realloc(t->rec, na * sizeof *nr);
        if (!nr) {
            t->nomem = 1;
            return;
        }
        t->rec = nr;
        t->arec = na;
    }
    cvr_trace_frag *f = &t->rec[t->nrec++];
    memset(f, 0, sizeof *f);
    const cvr_fb *fb = job->fb;
    f->primitive = job->prim;
    f->src_factor = job->st.sf;
    f->dst_factor = job->st.df;
    /* R26b: the lost flag only where the count is made (R16b: both buffers), else "not counted" */
    f->lost = fb->u8 && fb->f32 ? (uint8_t)(lost != 0) : (uint8_t)CVR_TRACE_LOST_NOT_COUNTED;
    f->saturated = (uint8_t)(sat != 0);
    if (fb->u8) {
        memcpy(f->src8, s8, 4);
        memcpy(f->before8, b8, 4);
        memcpy(f->after8, fb->u8 + 4 * pix, 4);
    }
    if (fb->f32) {
        memcpy(f->srcf, sf, sizeof f->srcf);
        memcpy(f->beforef, bf, sizeof f->beforef);
        memcpy(f->afterf, fb->f32 + 4 * pix, sizeof f->afterf);
    }
}

const uint32_t *cvr_trace_lost_map(const cvr_trace *t, int *width, int *height)
{
    if (width) *width = t ? t->w : 0;
    if (height) *height = t ? t->h : 0;
    return t ? t->map : NULL;
}

cvr_status cvr_trace_get_probe(const cvr_trace *t, cvr_trace_probe *out)
{
    if (!out) return t ? cvr__error(t->ctx, CVR_ERR_ARG, "trace: NULL probe output") : CVR_ERR_ARG;
    memset(out, 0, sizeof *out);
    if (!t) return CVR_ERR_ARG;
    if (!t->opts.probe) return cvr__error(t->ctx, CVR_ERR_STATE, "trace: created without a probe");
    if (!t->w) return cvr__error(t->ctx, CVR_ERR_STATE, "trace: never attached to a raster");
    out->x = t->px;
    out->y = t->py;
    out->fragments = t->seen;
    out->kept = t->nrec;
    out->nomem = t->nomem;
    out->frag = t->rec;
    return CVR_OK;
}
