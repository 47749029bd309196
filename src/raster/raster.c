/* raster.c — the emulated VGX pipeline front end (paper §2, §4: Gouraud polygons blended into
 * the framebuffer): blend state, the compact primitive queue (triangles stored after setup),
 * primitive setup (snapping, guard band, orientation, fill-rule flags, culling of primitives
 * with no pixel centre), polygons and indexed meshes, drawing as submitted with one thread (P4)
 * or by a persistent per-handle thread pool overlapped with queueing (P1-P3, P5), and the
 * precision counters. Omits: depth test, back-face culling, clipping planes other than the
 * viewport. */
#include "raster_internal.h"
#include "core/ctx_internal.h"
#include <math.h>
#include <pthread.h>
#include <sched.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#if defined(__SSE2__) && defined(__x86_64__)
#include <emmintrin.h>
#endif

#define MAX_THREADS 256

#if defined(__GNUC__)
#define ALWAYS_INLINE __attribute__((always_inline)) inline
#else
#define ALWAYS_INLINE inline
#endif

/* P1: with more than one row owner (R4) the queue is a ring of POOL_RING chunks of
 * CVR__CHUNK commands drawn by a persistent pool of threads owned by the handle (started at
 * the first full chunk, stopped by cvr_raster_destroy or a change of thread count): the
 * submitting thread fills chunk k+1 while the pool draws chunk k. Every owner draws every
 * chunk, strictly in submission order, on its own rows only, and counts into its own job;
 * the counters are summed when the flush has waited for all owners. So the image and the
 * counters depend neither on timing nor on the thread count. */
#define POOL_RING 4

/* One chunk handed to the pool: its commands, the state in force at its first command. */
typedef struct chunk {
    cvr__op *ops;
    float *fcol;
    size_t n, cap;
    cvr__state st;
    unsigned debug;
    cvr_trace *trace; /* R23: attached while these commands were queued */
    uint64_t seq_end; /* R24: primitives submitted when the chunk was handed over */
} chunk;

/* A row owner run by a pool thread (or, owner 0, by the caller: P2). */
typedef struct worker {
    cvr__job job;  /* first: aligned to 128, counters for this owner */
    cvr_raster *r;
    uint64_t done; /* chunks this owner has drawn (under r->mu) */
} worker;

/* P2: owner 0 is drawn by the submitting thread right after it hands a chunk over, and the
 * pool runs owners 1..N-1 (N threads busy with N owners: no oversubscription); with
 * CVR__DBG_POOL_ALL set when the pool starts, the pool runs all N owners and the caller only
 * queues. */

struct cvr_raster {
    cvr_ctx *ctx;
    cvr_fb *fb;
    cvr__op *ops;
    float *fcol; /* 12 per op when fb has a float buffer */
    size_t n, cap;
    cvr__state st_start; /* state in force at the first queued op */
    cvr__state st_cur;   /* state after the last queued op */
    int threads;         /* 0 = all cores */
    int ncpu;            /* cores online when created (threads 0) */
    size_t qmax;         /* auto-flush threshold for that thread count */
    int broken;          /* sticky after an allocation failure */
    unsigned debug;
    int avx2;            /* R27: cvr__cpu_avx2() at creation */
    int one_owner;       /* owners(r) == 1 for the current thread count (P4) */
    cvr__job *now;       /* P4: the caller's job for triangles drawn as submitted */
    cvr_trace *trace;    /* R23: the attached trace, or NULL */
    int ranged;          /* R4c: a row-range raster drawing rows rj0..rj1 only */
    int rj0, rj1;
    cvr_raster_stats pending, last, total;
    /* P1: the pool (pool_nt owners; none started while pool_nt == 0) */
    int pool_nt;
    int pool_first;      /* first owner run by a pool thread: 1 when the caller draws owner 0 (P2) */
    int pool_failed;     /* a thread could not be started: draw on the caller */
    int quit;
    pthread_mutex_t mu;
    pthread_cond_t cv_work, cv_done;
    pthread_t tid[MAX_THREADS];
    worker *wk;
    uint64_t published;  /* chunks handed over; chunk k lives in ring[k % POOL_RING] */
    chunk ring[POOL_RING];
};

static size_t queue_limit(const cvr_raster *r);
static int default_threads(void);
static int owners(const cvr_raster *r);
static void draw_here(cvr_raster *r);

cvr_status cvr_raster_create(cvr_ctx *ctx, cvr_fb *fb, cvr_raster **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "raster: NULL output pointer");
    *out = NULL;
    if (!fb) return cvr__error(ctx, CVR_ERR_ARG, "raster: NULL framebuffer");
    cvr_raster *r = calloc(1, sizeof *r);
    if (!r) return cvr__error(ctx, CVR_ERR_NOMEM, "raster: out of memory");
    r->ctx = ctx;
    r->fb = fb;
    /* R9: initial state is IRIS GL's: blendfunction(BF_ONE, BF_ZERO), dither off, ROUND. */
    r->st_cur.sf = CVR_BF_ONE;
    r->st_cur.df = CVR_BF_ZERO;
    r->st_cur.dither = 0;
    r->st_cur.product = CVR_PRODUCT_ROUND;
    r->st_cur.exact = 0; /* R21: exact alpha off, scale 1 */
    r->st_cur.escale = 1.0f;
    r->st_start = r->st_cur;
    r->ncpu = default_threads();
    r->qmax = queue_limit(r);
    r->one_owner = owners(r) == 1;
    r->now = aligned_alloc(_Alignof(cvr__job), sizeof *r->now);
    if (!r->now) {
        free(r);
        return cvr__error(ctx, CVR_ERR_NOMEM, "raster: out of memory");
    }
    memset(r->now, 0, sizeof *r->now);
    r->now->fb = fb;
    r->now->t = 0;
    r->now->nthreads = 1;
    r->avx2 = cvr__cpu_avx2(); /* R27: once per handle */
    r->now->avx2 = r->avx2;
    *out = r;
    return CVR_OK;
}

static void pool_stop(cvr_raster *r);

/* Chunks already handed to the pool are drawn before the threads are joined; commands still
 * queued (not flushed) are discarded. */
void cvr_raster_destroy(cvr_raster *r)
{
    if (!r) return;
    pool_stop(r);
    free(r->ops);
    free(r->fcol);
    for (int k = 0; k < POOL_RING; k++) {
        free(r->ring[k].ops);
        free(r->ring[k].fcol);
    }
    free(r->now);
    free(r);
}

void cvr__raster_debug(cvr_raster *r, unsigned flags)
{
    if (r) r->debug = flags | (r->debug & CVR__DBG_RAW_LOST); /* R16c's switch is cvr__raster_count_lost's */
}

void cvr__raster_count_lost(cvr_raster *r, int on)
{
    if (r) r->debug = on ? r->debug | CVR__DBG_RAW_LOST : r->debug & ~CVR__DBG_RAW_LOST;
}

int cvr__raster_has_u8(const cvr_raster *r) { return r && r->fb && r->fb->u8 != NULL; }
int cvr__raster_traced(const cvr_raster *r) { return r && r->trace != NULL; }
int cvr__raster_height(const cvr_raster *r) { return r && r->fb ? r->fb->h : 0; }

static cvr_status check(cvr_raster *r)
{
    if (!r) return CVR_ERR_ARG;
    if (r->broken) return cvr__error(r->ctx, CVR_ERR_STATE, "raster: unusable after an earlier allocation failure");
    return CVR_OK;
}

static cvr_status render_queue(cvr_raster *r);
/* R4: the number of row owners: the thread count (0: all cores), at most one per band. */
static int owners(const cvr_raster *r)
{
    int nt = r->threads ? r->threads : r->ncpu;
    int nbands = (r->fb->h + (1 << CVR__BAND_SHIFT) - 1) >> CVR__BAND_SHIFT;
    return nt < nbands ? nt : nbands;
}
int cvr__raster_owner_count(const cvr_raster *r) { return r && r->fb ? owners(r) : 1; }

static size_t queue_limit(const cvr_raster *r)
{
    return owners(r) == 1 ? CVR__QUEUE_ONE : CVR__CHUNK;
}

/* Reserve one queue slot; renders the queue first when it holds r->qmax ops. */
static cvr_status reserve(cvr_raster *r, cvr__op **op, float **fc)
{
    if (r->n >= r->qmax) {
        cvr_status s = render_queue(r);
        if (s != CVR_OK) return s;
    }
    if (r->n == r->cap || (r->debug & CVR__DBG_FAIL_ALLOC)) {
        size_t nc = r->cap ? r->cap * 2 : 1024;
        if (nc > r->qmax) nc = r->qmax;
        cvr__op *no = (r->debug & CVR__DBG_FAIL_ALLOC) ? NULL : realloc(r->ops, nc * sizeof *no);
        if (!no) {
            r->broken = 1;
            return cvr__error(r->ctx, CVR_ERR_NOMEM, "raster: out of memory growing the queue to %zu primitives", nc);
        }
        r->ops = no;
        if (r->fb->f32) {
            float *nf = realloc(r->fcol, nc * 12 * sizeof *nf);
            if (!nf) {
                r->broken = 1;
                return cvr__error(r->ctx, CVR_ERR_NOMEM, "raster: out of memory growing the queue to %zu primitives", nc);
            }
            r->fcol = nf;
        }
        r->cap = nc;
    }
    *op = &r->ops[r->n];
    *fc = r->fcol ? r->fcol + 12 * r->n : NULL;
    r->n++;
    memset(*op, 0, offsetof(cvr__op, a0f));
    return CVR_OK;
}

/* P4: with one row owner (R4) and no pool threads running, triangles are drawn as they are
 * submitted, by the caller, instead of being queued: the same setup, planes and drawing code
 * in the same order (anything still queued, such as lines and points, is drawn first), so the
 * same bytes and counters, without writing and reading each command through the queue. The
 * counters of these draws are added at the next flush. Test switches that exercise the queue
 * turn it off. */
static int immediate(const cvr_raster *r)
{
    return r->one_owner && !r->pool_nt && !(r->debug & (CVR__DBG_FAIL_ALLOC | CVR__DBG_QUEUE_ALL));
}

static cvr_status push_state(cvr_raster *r, cvr__state st)
{
    if (memcmp(&st, &r->st_cur, sizeof st) == 0) return CVR_OK;
    if (r->n == 0 && immediate(r)) { /* P4: nothing queued: the state applies from here on */
        r->st_cur = r->st_start = st;
        return CVR_OK;
    }
    cvr__op *op = NULL;
    float *fc = NULL;
    cvr_status s = reserve(r, &op, &fc);
    if (s != CVR_OK) return s;
    op->kind = CVR__OP_STATE;
    op->st = st;
    r->st_cur = st;
    return CVR_OK;
}

cvr_status cvr_raster_blend(cvr_raster *r, cvr_blend_factor src, cvr_blend_factor dst)
{
    cvr_status s = check(r);
    if (s != CVR_OK) return s;
    if ((int)src < 0 || src >= CVR_BF_COUNT || (int)dst < 0 || dst >= CVR_BF_COUNT)
        return cvr__error(r->ctx, CVR_ERR_ARG, "raster: blend factors %d, %d outside 0..%d", (int)src, (int)dst,
                          CVR_BF_COUNT - 1);
    cvr__state st = r->st_cur;
    st.sf = (uint8_t)src;
    st.df = (uint8_t)dst;
    return push_state(r, st);
}

cvr_status cvr_raster_dither(cvr_raster *r, int on)
{
    cvr_status s = check(r);
    if (s != CVR_OK) return s;
    cvr__state st = r->st_cur;
    st.dither = on ? 1 : 0;
    return push_state(r, st);
}

cvr_status cvr_raster_product_rule(cvr_raster *r, cvr_product_rule rule)
{
    cvr_status s = check(r);
    if (s != CVR_OK) return s;
    if (rule != CVR_PRODUCT_ROUND && rule != CVR_PRODUCT_TRUNC)
        return cvr__error(r->ctx, CVR_ERR_ARG, "raster: unknown product rule %d", (int)rule);
    cvr__state st = r->st_cur;
    st.product = (uint8_t)rule;
    return push_state(r, st);
}

/* R21: exact-alpha state. Needs a float buffer (CVR_ERR_UNSUPPORTED without one when turned
 * on); the scale must be finite and >= 0. */
cvr_status cvr_raster_exact_alpha(cvr_raster *r, int on, float opacity_scale)
{
    cvr_status s = check(r);
    if (s != CVR_OK) return s;
    if (!(opacity_scale >= 0.0f) || !isfinite(opacity_scale))
        return cvr__error(r->ctx, CVR_ERR_ARG, "raster: exact-alpha opacity scale must be finite and >= 0, got %g",
                          (double)opacity_scale);
    if (on && !r->fb->f32)
        return cvr__error(r->ctx, CVR_ERR_UNSUPPORTED,
                          "raster: exact alpha (1 - exp(-optical depth) per fragment) needs a float framebuffer "
                          "(CVR_FB_F32 or CVR_FB_BOTH); the 8-bit VGX buffer cannot evaluate it");
    cvr__state st = r->st_cur;
    st.exact = on ? 1 : 0;
    st.escale = on ? opacity_scale : 1.0f;
    return push_state(r, st);
}

cvr_status cvr_raster_threads(cvr_raster *r, int threads)
{
    cvr_status s = check(r);
    if (s != CVR_OK) return s;
    if (threads < 0 || threads > MAX_THREADS)
        return cvr__error(r->ctx, CVR_ERR_ARG, "raster: thread count %d outside 0..%d", threads, MAX_THREADS);
    if (threads != r->threads) {
        pool_stop(r); /* P1: drawn chunks keep their owners; the next ones use the new count */
        r->pool_failed = 0;
    }
    r->threads = threads;
    r->qmax = queue_limit(r);
    r->one_owner = owners(r) == 1;
    return CVR_OK;
}

/* R3: finite coordinates and colours, |x|,|y| <= 2^20. A comparison with NaN is false, so
 * the coordinate test also rejects NaN and infinities; a colour is finite iff c - c == 0. */
static ALWAYS_INLINE int vertex_ok(const cvr_vertex *v)
{
#if defined(__SSE2__) && defined(__x86_64__)
    /* the same tests in float lanes (2^20 is a float; a float compares with it as its double) */
    const __m128 c = _mm_loadu_ps(&v->r), xy = _mm_castsi128_ps(_mm_loadl_epi64((const __m128i *)(const void *)v));
    const int fin = _mm_movemask_ps(_mm_cmpeq_ps(_mm_sub_ps(c, c), _mm_setzero_ps()));
    const __m128 axy = _mm_andnot_ps(_mm_set1_ps(-0.0f), xy);
    const int in = _mm_movemask_ps(_mm_cmple_ps(axy, _mm_set1_ps((float)CVR__COORD_MAX)));
    return fin == 0xF && (in & 3) == 3;
#endif
    float cz = (v->r - v->r) + (v->g - v->g) + (v->b - v->b) + (v->a - v->a); /* NaN unless all finite */
    return fabs((double)v->x) <= CVR__COORD_MAX && fabs((double)v->y) <= CVR__COORD_MAX && cz == 0.0f;
}

/* R2 */
static ALWAYS_INLINE int32_t snap(float v) { return (int32_t)cvr__floor_i64((double)v * CVR__SUBPIX + 0.5); }

static float clamp01(float c) { return c < 0.0f ? 0.0f : (c > 1.0f ? 1.0f : c); }

static ALWAYS_INLINE void vertex_colour(const cvr_vertex *v, uint8_t c8[4], float *cf)
{
#if defined(__SSE2__) && defined(__x86_64__)
    /* R5 on SSE2, the same double operations per channel: clamp (max(c, 0) gives 0 for NaN, as
     * cvr__quant8), times 255, plus 1/2 (both exact), truncated (non-negative: floor) */
    const __m128 c4 = _mm_set_ps(v->a, v->b, v->g, v->r);
    const __m128d zero = _mm_setzero_pd(), one = _mm_set1_pd(1.0), k255 = _mm_set1_pd(255.0), half = _mm_set1_pd(0.5);
    __m128d lo = _mm_min_pd(_mm_max_pd(_mm_cvtps_pd(c4), zero), one);
    __m128d hi = _mm_min_pd(_mm_max_pd(_mm_cvtps_pd(_mm_movehl_ps(c4, c4)), zero), one);
    __m128i q = _mm_unpacklo_epi64(_mm_cvttpd_epi32(_mm_add_pd(_mm_mul_pd(lo, k255), half)),
                                   _mm_cvttpd_epi32(_mm_add_pd(_mm_mul_pd(hi, k255), half)));
    q = _mm_packus_epi16(_mm_packs_epi32(q, q), q);
    uint32_t u = (uint32_t)_mm_cvtsi128_si32(q);
    memcpy(c8, &u, 4);
#else
    c8[0] = cvr__quant8(v->r);
    c8[1] = cvr__quant8(v->g);
    c8[2] = cvr__quant8(v->b);
    c8[3] = cvr__quant8(v->a);
#endif
    if (cf) {
        cf[0] = clamp01(v->r);
        cf[1] = clamp01(v->g);
        cf[2] = clamp01(v->b);
        cf[3] = clamp01(v->a);
    }
}

/* A validated vertex after snapping (R2) and colour quantisation (R5): polygons and quads
 * prepare each vertex once for all the triangles of their fan (cvr__pvert, raster_internal.h). */
typedef cvr__pvert pvert;

static ALWAYS_INLINE void prepare(const cvr_raster *r, const cvr_vertex *v, pvert *p)
{
#if defined(__SSE2__) && defined(__x86_64__)
    /* R2 for x and y in two double lanes: t = v 256 + 1/2, floor(t) = trunc(t) - (trunc(t) > t)
     * (|t| < 2^29: int32) */
    const __m128d t = _mm_add_pd(_mm_mul_pd(_mm_cvtps_pd(_mm_castsi128_ps(_mm_loadl_epi64((const __m128i *)(const void *)v))),
                                            _mm_set1_pd(CVR__SUBPIX)),
                                 _mm_set1_pd(0.5));
    const __m128i i = _mm_cvttpd_epi32(t);
    const __m128i over = _mm_shuffle_epi32(_mm_castpd_si128(_mm_cmpgt_pd(_mm_cvtepi32_pd(i), t)), 0x08);
    const __m128i xy = _mm_add_epi32(i, over); /* adds -1 where trunc(t) > t */
    p->x = _mm_cvtsi128_si32(xy);
    p->y = _mm_cvtsi128_si32(_mm_srli_si128(xy, 4));
#else
    p->x = snap(v->x);
    p->y = snap(v->y);
#endif
    vertex_colour(v, p->c, r->fb->f32 ? p->cf : NULL);
}

/* floor(a / 256) and ceil(a / 256) for |a| < 2^61, without relying on signed shifts: the
 * shifted operand a + 2^61 is non-negative. */
static int64_t floor256(int64_t a) { return (int64_t)(((uint64_t)a + ((uint64_t)1 << 61)) >> 8) - ((int64_t)1 << 53); }
static int64_t ceil256(int64_t a) { return -floor256(-a); }

/* R7: the pixels whose centre (256 i + 128, 256 j + 128) lies in the box [minx, maxx] x
 * [miny, maxy] of snapped coordinates, clipped to the viewport, as b = {i0, i1, j0, j1};
 * 0 when there is none. */
static ALWAYS_INLINE int pixel_box(const cvr_raster *r, int64_t minx, int64_t maxx, int64_t miny, int64_t maxy,
                                   int64_t b[4])
{
    b[0] = ceil256(minx - CVR__HALF);
    b[1] = floor256(maxx - CVR__HALF);
    b[2] = ceil256(miny - CVR__HALF);
    b[3] = floor256(maxy - CVR__HALF);
    if (b[0] < 0) b[0] = 0;
    if (b[2] < 0) b[2] = 0;
    if (b[1] > r->fb->w - 1) b[1] = r->fb->w - 1;
    if (b[3] > r->fb->h - 1) b[3] = r->fb->h - 1;
    return b[0] <= b[1] && b[2] <= b[3];
}

/* 1 when the triangle (counter-clockwise X, Y; top-left flags tl) covers the centre of pixel
 * (i, j): every biased edge function >= 0 (R7, R8), as the traversal tests it. */
static int covers(const int64_t X[3], const int64_t Y[3], unsigned tl, int64_t i, int64_t j)
{
    int64_t px = i * CVR__SUBPIX + CVR__HALF, py = j * CVR__SUBPIX + CVR__HALF;
    int64_t e0 = (X[2] - X[1]) * (py - Y[1]) - (Y[2] - Y[1]) * (px - X[1]) - (int64_t)(~tl & 1u);
    int64_t e1 = (X[0] - X[2]) * (py - Y[2]) - (Y[0] - Y[2]) * (px - X[2]) - (int64_t)(~tl >> 1 & 1u);
    int64_t e2 = (X[1] - X[0]) * (py - Y[0]) - (Y[1] - Y[0]) * (px - X[0]) - (int64_t)(~tl >> 2 & 1u);
    return (e0 | e1 | e2) >= 0;
}

/* Triangle setup into the queue from prepared vertices. */
static cvr_status setup_triangle(cvr_raster *r, const pvert *p0, const pvert *p1, const pvert *p2, int exact)
{
    const pvert *v[3] = {p0, p1, p2};
    int64_t X[3] = {p0->x, p1->x, p2->x}, Y[3] = {p0->y, p1->y, p2->y};
    /* A2 = twice the signed area in sub-pixel units^2 (= E_01(v2)). */
    int64_t a2 = (X[1] - X[0]) * (Y[2] - Y[0]) - (Y[1] - Y[0]) * (X[2] - X[0]);
    if (a2 == 0) return CVR_OK; /* R10: zero area -> no fragments */
    if (a2 < 0) {               /* R10: both windings drawn: reorder to counter-clockwise */
        const pvert *t = v[1]; v[1] = v[2]; v[2] = t;
        int64_t tx = X[1]; X[1] = X[2]; X[2] = tx;
        int64_t ty = Y[1]; Y[1] = Y[2]; Y[2] = ty;
    }
    /* R7: pixel (i, j) is sampled at its centre (256i + 128, 256j + 128); the candidate
     * pixels are those whose centre lies in the vertices' bounding box, clipped to the viewport. */
    int64_t minx = X[0], maxx = X[0], miny = Y[0], maxy = Y[0];
    for (int i = 1; i < 3; i++) {
        minx = X[i] < minx ? X[i] : minx;
        maxx = X[i] > maxx ? X[i] : maxx;
        miny = Y[i] < miny ? Y[i] : miny;
        maxy = Y[i] > maxy ? Y[i] : maxy;
    }
    int64_t box[4];
    if (!pixel_box(r, minx, maxx, miny, maxy, box)) return CVR_OK;
    const int64_t i0 = box[0], i1 = box[1], j0 = box[2], j1 = box[3];
    if (r->ranged && (j1 < r->rj0 || j0 > r->rj1)) return CVR_OK; /* R4c: none of its rows is drawn here */
    /* R8: top-left rule. Edge k runs from vertex k+1 to vertex k+2 (counter-clockwise, y up,
     * interior on its left). It is "top-left" when it goes down (dy < 0: a left edge) or is
     * horizontal going left (dy == 0, dx < 0: a top edge). Pixel centres exactly on a
     * top-left edge are inside; on any other edge, outside.
     * R8b: dy < 0, or dy == 0 and dx < 0, is the sign of dy 2^32 + dx, as |dx| < 2^30 (R3:
     * |X| <= 2^28) and |dy| 2^32 < 2^62: one sign bit per edge instead of three comparisons. */
#define TOPLEFT(k, a, b) ((unsigned)((uint64_t)((Y[b] - Y[a]) * ((int64_t)1 << 32) + (X[b] - X[a])) >> 63) << (k))
    const unsigned tl = TOPLEFT(0, 1, 2) | TOPLEFT(1, 2, 0) | TOPLEFT(2, 0, 1); /* a = k + 1, b = k + 2 (mod 3) */
#undef TOPLEFT
    /* A triangle with one or two candidate pixels is tested here, and not queued when it
     * covers none (it would produce no fragments). */
    if (i1 - i0 + j1 - j0 <= 1 && !(r->debug & CVR__DBG_REF_SETUP) && !covers(X, Y, tl, i0, j0) &&
        !covers(X, Y, tl, i1, j1))
        return CVR_OK;
    cvr__op *op = NULL, local;
    float *fc = NULL, lfc[12];
    const int now = immediate(r);
    if (now) { /* P4 */
        if (r->n) draw_here(r);
        memset(&local, 0, offsetof(cvr__op, a0f));
        op = &local;
        fc = r->fb->f32 ? lfc : NULL;
    } else {
        cvr_status s = reserve(r, &op, &fc);
        if (s != CVR_OK) return s;
    }
    op->kind = CVR__OP_TRI;
    op->exact = (uint8_t)(exact != 0);
    if (r->trace) op->seq = (uint32_t)(cvr_raster_primitive_count(r) - 1); /* R24: counted before setup */
#define VERTEX(i)                                                                                                      \
    do {                                                                                                               \
        op->x[i] = (int32_t)X[i];                                                                                      \
        op->y[i] = (int32_t)Y[i];                                                                                      \
        memcpy(op->c[i], v[i]->c, 4);                                                                                  \
        if (fc) memcpy(fc + 4 * (i), v[i]->cf, 4 * sizeof *fc);                                                       \
    } while (0)
    VERTEX(0);
    VERTEX(1);
    VERTEX(2);
#undef VERTEX
    op->bx0 = (uint16_t)i0;
    op->bx1 = (uint16_t)i1;
    op->by0 = (uint16_t)j0;
    op->by1 = (uint16_t)j1;
    op->tl = (uint8_t)tl;
    if (!r->fb->u8) { /* with an 8-bit buffer the planes are computed at drawing time (P3) */
        memset(op->a0f, 0, sizeof op->a0f);
        memset(op->gxf, 0, sizeof op->gxf);
        memset(op->gyf, 0, sizeof op->gyf);
    }
    if (now) {
        cvr__job *job = r->now;
        job->debug = r->debug;
        job->st = r->st_cur;
        job->trace = r->trace;
        job->prim = r->total.primitives + r->pending.primitives - 1; /* R24: cvr_raster_primitive_count - 1 */
        if (r->fb->u8) cvr__draw_triangle_planes(job, op, fc); /* one owner: all rows are its own */
        else cvr__draw_triangle(job, op, fc);
    }
    return CVR_OK;
}

cvr_status cvr_raster_triangle(cvr_raster *r, const cvr_vertex *v0, const cvr_vertex *v1, const cvr_vertex *v2)
{
    cvr_status s = check(r);
    if (s != CVR_OK) return s;
    if (!v0 || !v1 || !v2) return cvr__error(r->ctx, CVR_ERR_ARG, "raster: NULL vertex");
    r->pending.primitives++;
    if (!vertex_ok(v0) || !vertex_ok(v1) || !vertex_ok(v2)) {
        r->pending.dropped++;
        return CVR_OK;
    }
    pvert p[3];
    prepare(r, v0, &p[0]);
    prepare(r, v1, &p[1]);
    prepare(r, v2, &p[2]);
    return setup_triangle(r, &p[0], &p[1], &p[2], 0);
}

static int snapped_box_empty(const cvr_raster *r, int64_t minx, int64_t maxx, int64_t miny, int64_t maxy);

/* R10b: 1 when the box of the snapped vertices v[0..n) (all valid, R3) holds no pixel centre
 * of the framebuffer: the candidate pixels of setup_triangle (R7), for the whole box. */
static int box_empty(const cvr_raster *r, int n, const cvr_vertex *v)
{
    /* snapping is monotone: the snapped box is the box of the snapped extremes */
    float fx0 = v[0].x, fx1 = v[0].x, fy0 = v[0].y, fy1 = v[0].y;
    for (int i = 1; i < n; i++) {
        fx0 = v[i].x < fx0 ? v[i].x : fx0;
        fx1 = v[i].x > fx1 ? v[i].x : fx1;
        fy0 = v[i].y < fy0 ? v[i].y : fy0;
        fy1 = v[i].y > fy1 ? v[i].y : fy1;
    }
    return snapped_box_empty(r, snap(fx0), snap(fx1), snap(fy0), snap(fy1));
}

static int snapped_box_empty(const cvr_raster *r, int64_t minx, int64_t maxx, int64_t miny, int64_t maxy)
{
    int64_t b[4];
    return !pixel_box(r, minx, maxx, miny, maxy, b);
}

int cvr_raster_covers_none(const cvr_raster *r, int n, const cvr_vertex *v)
{
    if (!r || !v || n < 1) return 0;
    for (int i = 0; i < n; i++)
        if (!vertex_ok(&v[i])) return 0;
    return box_empty(r, n, v);
}

/* Convex polygon as the fan (v0, v_i, v_i+1); shared fan edges are covered once (R8). Each
 * vertex is snapped and quantised once. depth: NULL, or per-vertex optical depths (R21). */
static cvr_status polygon(cvr_raster *r, int n, const cvr_vertex *v, const float *depth)
{
    cvr_status s = check(r);
    if (s != CVR_OK) return s;
    if (!v) return cvr__error(r->ctx, CVR_ERR_ARG, "raster: NULL vertex array");
    if (n < 3) return cvr__error(r->ctx, CVR_ERR_ARG, "raster: polygon with %d vertices (need at least 3)", n);
    r->pending.primitives++;
    int ok = 1;
    for (int i = 0; i < n; i++) ok &= vertex_ok(&v[i]);
    /* R21: the depths only matter (and are only checked: finite, else dropped as R3) when they
     * are used: exact-alpha state on and a float buffer. Negative depths count as 0. */
    int exact = depth && r->st_cur.exact && r->fb->f32;
    if (exact)
        for (int i = 0; i < n; i++) ok &= (depth[i] - depth[i]) == 0.0f;
    if (!ok) {
        r->pending.dropped++;
        return CVR_OK;
    }
    if (n > 3 && !(r->debug & CVR__DBG_REF_SETUP) && box_empty(r, n, v)) return CVR_OK; /* R10b: no fragment */
    pvert p[3];
    prepare(r, &v[0], &p[0]);
    prepare(r, &v[1], &p[1]);
    if (exact) {
        p[0].cf[3] = depth[0] > 0.0f ? depth[0] : 0.0f;
        p[1].cf[3] = depth[1] > 0.0f ? depth[1] : 0.0f;
    }
    for (int i = 1; i + 1 < n; i++) {
        pvert *pa = &p[1 + ((i - 1) & 1)], *pb = &p[1 + (i & 1)];
        prepare(r, &v[i + 1], pb);
        if (exact) pb->cf[3] = depth[i + 1] > 0.0f ? depth[i + 1] : 0.0f;
        s = setup_triangle(r, &p[0], pa, pb, exact);
        if (s != CVR_OK) return s;
    }
    return CVR_OK;
}

cvr_status cvr_raster_polygon(cvr_raster *r, int n, const cvr_vertex *v) { return polygon(r, n, v, NULL); }

/* The polygons of a mesh whose vertices are prepared (pp[k]: vertex k, its ok flag from R3). */
static cvr_status mesh_prepared(cvr_raster *r, int nv, const pvert *const *pp, int np, const uint8_t *count,
                                const uint8_t *index)
{
    cvr_status s;
    const uint8_t *ix = index;
    for (int p = 0; p < np; p++) {
        const int n = count[p];
        const uint8_t *I = ix;
        ix += n;
        if (n < 3) continue;
        int good = 1;
        for (int k = 0; k < n; k++) {
            if (I[k] >= nv)
                return cvr__error(r->ctx, CVR_ERR_ARG, "raster: mesh polygon %d uses vertex %d of %d", p, I[k], nv);
            good &= pp[I[k]]->ok;
        }
        r->pending.primitives++;
        if (!good) { /* R3, as cvr_raster_polygon */
            r->pending.dropped++;
            continue;
        }
        if (n > 3 && !(r->debug & CVR__DBG_REF_SETUP)) { /* R10b on the snapped vertices */
            int64_t x0 = pp[I[0]]->x, x1 = x0, y0 = pp[I[0]]->y, y1 = y0;
            for (int k = 1; k < n; k++) {
                const int64_t X = pp[I[k]]->x, Y = pp[I[k]]->y;
                x0 = X < x0 ? X : x0;
                x1 = X > x1 ? X : x1;
                y0 = Y < y0 ? Y : y0;
                y1 = Y > y1 ? Y : y1;
            }
            if (snapped_box_empty(r, x0, x1, y0, y1)) continue;
        }
        for (int i = 1; i + 1 < n; i++) {
            s = setup_triangle(r, pp[I[0]], pp[I[i]], pp[I[i + 1]], 0);
            if (s != CVR_OK) return s;
        }
    }
    return CVR_OK;
}

static cvr_status mesh_check(cvr_raster *r, int nv, const void *v, int np, const uint8_t *count, const uint8_t *index)
{
    cvr_status s = check(r);
    if (s != CVR_OK) return s;
    if (!v || (np > 0 && (!count || !index))) return cvr__error(r->ctx, CVR_ERR_ARG, "raster: NULL mesh array");
    if (nv < 1 || nv > CVR_MESH_MAX_VERTS || np < 0)
        return cvr__error(r->ctx, CVR_ERR_ARG, "raster: mesh of %d vertices, %d polygons (need 1..%d vertices)", nv,
                          np, CVR_MESH_MAX_VERTS);
    return CVR_OK;
}

cvr_status cvr_raster_mesh(cvr_raster *r, int nv, const cvr_vertex *v, int np, const uint8_t *count,
                           const uint8_t *index)
{
    cvr_status s = mesh_check(r, nv, v, np, count, index);
    if (s != CVR_OK) return s;
    pvert pv[CVR_MESH_MAX_VERTS];
    const pvert *pp[CVR_MESH_MAX_VERTS];
    for (int i = 0; i < nv; i++) {
        pv[i].ok = (uint8_t)vertex_ok(&v[i]);
        if (pv[i].ok) prepare(r, &v[i], &pv[i]);
        pp[i] = &pv[i];
    }
    return mesh_prepared(r, nv, pp, np, count, index);
}

/* P6: vertices prepared once (R2, R3, R5) for many meshes: the same pvert that cvr_raster_mesh
 * makes of each, so the same triangles and bytes. */
void cvr__raster_prepare(const cvr_raster *r, size_t n, const cvr_vertex *v, cvr__pvert *out)
{
    for (size_t i = 0; i < n; i++) {
        out[i].ok = (uint8_t)vertex_ok(&v[i]);
        if (out[i].ok) prepare(r, &v[i], &out[i]);
    }
}

cvr_status cvr__raster_mesh_prepared(cvr_raster *r, int nv, const cvr__pvert *const *pv, int np, const uint8_t *count,
                                     const uint8_t *index)
{
    cvr_status s = mesh_check(r, nv, pv, np, count, index);
    if (s != CVR_OK) return s;
    for (int i = 0; i < nv; i++)
        if (!pv[i]) return cvr__error(r->ctx, CVR_ERR_ARG, "raster: NULL prepared vertex");
    return mesh_prepared(r, nv, pv, np, count, index);
}

/* P7: a whole prepared mesh culled at once. Every polygon of the mesh lies in the box of its
 * vertices, so when that box (snapped, R2) holds no pixel centre of the framebuffer (R7, R10b)
 * or, in a row-range raster, none of the range's rows (R4c), no polygon of it has a fragment:
 * mesh_prepared would count each of its np polygons (all vertices ok, R3: none dropped) and
 * set up nothing (R10b skips a polygon whose own, smaller box is empty; setup_triangle returns
 * before queueing a triangle whose box or rows are empty). Here the same counts, no work. Not
 * under the reference setup (CVR__DBG_REF_SETUP sets up every triangle); 0 (nothing counted)
 * when it does not apply, and the caller submits the mesh. */
int cvr__raster_mesh_culled(cvr_raster *r, int nv, const cvr__pvert *const *pv, int np)
{
    if (!r || r->broken || nv < 1 || np < 0 || (r->debug & CVR__DBG_REF_SETUP)) return 0;
    int64_t x0 = pv[0]->x, x1 = x0, y0 = pv[0]->y, y1 = y0;
    int ok = pv[0]->ok;
    for (int k = 1; k < nv; k++) {
        const int64_t X = pv[k]->x, Y = pv[k]->y;
        ok &= pv[k]->ok;
        x0 = X < x0 ? X : x0;
        x1 = X > x1 ? X : x1;
        y0 = Y < y0 ? Y : y0;
        y1 = Y > y1 ? Y : y1;
    }
    if (!ok) return 0; /* x, y unset: the caller's mesh counts the drops (R3) */
    int64_t b[4];
    if (pixel_box(r, x0, x1, y0, y1, b) && !(r->ranged && (b[3] < r->rj0 || b[2] > r->rj1))) return 0;
    r->pending.primitives += (uint64_t)np;
    return 1;
}



cvr_status cvr_raster_polygon_depth(cvr_raster *r, int n, const cvr_vertex *v, const float *depth)
{
    if (r && !depth) return cvr__error(r->ctx, CVR_ERR_ARG, "raster: NULL optical-depth array");
    return polygon(r, n, v, depth);
}

cvr_status cvr_raster_quad(cvr_raster *r, const cvr_vertex v[4]) { return cvr_raster_polygon(r, 4, v); }


cvr_status cvr_raster_point(cvr_raster *r, const cvr_vertex *v)
{
    cvr_status s = check(r);
    if (s != CVR_OK) return s;
    if (!v) return cvr__error(r->ctx, CVR_ERR_ARG, "raster: NULL vertex");
    r->pending.primitives++;
    if (!vertex_ok(v)) {
        r->pending.dropped++;
        return CVR_OK;
    }
    cvr__op *op = NULL;
    float *fc = NULL;
    s = reserve(r, &op, &fc);
    if (s != CVR_OK) return s;
    op->kind = CVR__OP_POINT;
    if (r->trace) op->seq = (uint32_t)(cvr_raster_primitive_count(r) - 1); /* R24 */
    op->x[0] = snap(v->x);
    op->y[0] = snap(v->y);
    vertex_colour(v, op->c[0], fc);
    return CVR_OK;
}

cvr_status cvr_raster_line(cvr_raster *r, const cvr_vertex *v0, const cvr_vertex *v1)
{
    cvr_status s = check(r);
    if (s != CVR_OK) return s;
    if (!v0 || !v1) return cvr__error(r->ctx, CVR_ERR_ARG, "raster: NULL vertex");
    r->pending.primitives++;
    if (!vertex_ok(v0) || !vertex_ok(v1)) {
        r->pending.dropped++;
        return CVR_OK;
    }
    cvr__op *op = NULL;
    float *fc = NULL;
    s = reserve(r, &op, &fc);
    if (s != CVR_OK) return s;
    op->kind = CVR__OP_LINE;
    if (r->trace) op->seq = (uint32_t)(cvr_raster_primitive_count(r) - 1); /* R24 */
    op->x[0] = snap(v0->x);
    op->y[0] = snap(v0->y);
    op->x[1] = snap(v1->x);
    op->y[1] = snap(v1->y);
    vertex_colour(v0, op->c[0], fc);
    vertex_colour(v1, op->c[1], fc ? fc + 4 : NULL);
    return CVR_OK;
}


/* One owner's walk over a chunk in submission order (R4: it touches only its rows).
 * P3: the colour planes of a triangle (R6, a pure function of the queued setup) are computed
 * here, by each owner that draws some of its rows, into a private copy: that work is spread
 * over the threads, the queue is not written after submission, and the result is the same
 * bits whichever thread computes it. */
static void run_job(cvr__job *job)
{
    for (size_t i = 0; i < job->nops; i++) {
        const cvr__op *op = &job->ops[i];
        const float *fc = job->fcol ? job->fcol + 12 * i : NULL;
        if (job->trace) job->prim = cvr__seq_full(job->seq_end, op->seq); /* R24 */
        switch (op->kind) {
        case CVR__OP_STATE: job->st = op->st; break;
        case CVR__OP_TRI:
            if (job->fb->u8) {
                if (!cvr__owns_any(job, op->by0, op->by1)) break;
                cvr__op t;
                memcpy(&t, op, offsetof(cvr__op, a0f));
                cvr__draw_triangle_planes(job, &t, fc);
            } else {
                cvr__draw_triangle(job, op, fc);
            }
            break;
        case CVR__OP_LINE: cvr__draw_line(job, op, fc); break;
        case CVR__OP_POINT: cvr__draw_point(job, op, fc); break;
        default: break;
        }
    }
}

static void run_chunk(cvr__job *job, const chunk *c)
{
    job->ops = c->ops;
    job->fcol = c->fcol;
    job->nops = c->n;
    job->debug = c->debug;
    job->st = c->st;
    job->trace = c->trace;
    job->seq_end = c->seq_end;
    run_job(job);
}

static int default_threads(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    if (n < 1) n = 1;
    if (n > MAX_THREADS) n = MAX_THREADS;
    return (int)n;
}

/* Draw the queue on the calling thread alone (owner 0 of 1) and empty it. */
static void draw_here(cvr_raster *r)
{
    if (r->n == 0) return;
    cvr__job job;
    memset(&job, 0, sizeof job);
    job.fb = r->fb;
    job.t = 0;
    job.nthreads = 1;
    if (r->ranged) { /* R4c: the range's rows only */
        job.t = r->now->t;
        job.nthreads = r->now->nthreads;
        job.ranged = 1;
        job.rj0 = r->rj0;
        job.rj1 = r->rj1;
    }
    job.avx2 = r->avx2;
    chunk c = {r->ops, r->fcol, r->n, r->cap, r->st_start, r->debug, r->trace, cvr_raster_primitive_count(r)};
    run_chunk(&job, &c);
    r->pending.fragments += job.fragments;
    r->pending.lost += job.lost;
    r->pending.saturated += job.saturated;
    r->n = 0;
    r->st_start = r->st_cur;
}

/* P1: a pool thread: draws every chunk handed over, in order, until told to quit with none left. */
/* P5: a wait (under r->mu) first polls for up to SPIN_ROUNDS rounds, the mutex released for a
 * short pause in each, before it sleeps on the condition: waking a sleeping thread costs tens
 * of microseconds on a virtual machine, and that cost lands on the critical path whenever the
 * submitting thread and the pool run at about the same pace. Every access to the shared
 * counters stays under the mutex. */
#define SPIN_ROUNDS 200
static void spin_pause(cvr_raster *r)
{
    pthread_mutex_unlock(&r->mu);
    for (int k = 0; k < 8; k++) {
#if defined(__SSE2__) && defined(__x86_64__)
        _mm_pause();
#else
        sched_yield();
#endif
    }
    pthread_mutex_lock(&r->mu);
}

static void *pool_main(void *arg)
{
    worker *w = arg;
    cvr_raster *r = w->r;
    pthread_mutex_lock(&r->mu);
    for (;;) {
        for (int k = 0; k < SPIN_ROUNDS && !r->quit && r->published == w->done; k++) spin_pause(r);
        while (!r->quit && r->published == w->done) pthread_cond_wait(&r->cv_work, &r->mu);
        if (r->published == w->done) break;
        const chunk *c = &r->ring[w->done % POOL_RING];
        pthread_mutex_unlock(&r->mu);
        run_chunk(&w->job, c);
        pthread_mutex_lock(&r->mu);
        w->done++;
        pthread_cond_signal(&r->cv_done);
    }
    pthread_mutex_unlock(&r->mu);
    return NULL;
}

/* Smallest chunk count drawn by all owners (under r->mu). */
static uint64_t min_done(const cvr_raster *r)
{
    uint64_t m = r->wk[0].done;
    for (int t = 1; t < r->pool_nt; t++) m = r->wk[t].done < m ? r->wk[t].done : m;
    return m;
}

/* Wait (under r->mu) until every owner has drawn `target` chunks. */
static void wait_done(cvr_raster *r, uint64_t target)
{
    for (int k = 0; k < SPIN_ROUNDS && min_done(r) < target; k++) spin_pause(r); /* P5 */
    while (min_done(r) < target) pthread_cond_wait(&r->cv_done, &r->mu);
}

/* Start the pool with owners(r) owners; 0 when it could not be started (the caller then draws
 * alone: the same image). Called with no chunk in flight. */
static int pool_start(cvr_raster *r)
{
    if (r->pool_nt) return 1;
    if (r->pool_failed) return 0;
    int nt = owners(r);
    r->pool_failed = 1;
    r->wk = aligned_alloc(_Alignof(worker), (size_t)nt * sizeof *r->wk);
    if (!r->wk) return 0;
    if (pthread_mutex_init(&r->mu, NULL) != 0) goto fail_wk;
    if (pthread_cond_init(&r->cv_work, NULL) != 0) goto fail_mu;
    if (pthread_cond_init(&r->cv_done, NULL) != 0) goto fail_cw;
    for (int t = 0; t < nt; t++) {
        worker *w = &r->wk[t];
        memset(w, 0, sizeof *w);
        w->job.fb = r->fb;
        w->job.t = t;
        w->job.nthreads = nt;
        w->job.avx2 = r->avx2;
        w->job.light0 = !(r->debug & CVR__DBG_POOL_ALL); /* P2: the caller draws owner 0 */
        cvr__job_bands(&w->job, (r->fb->h + (1 << CVR__BAND_SHIFT) - 1) >> CVR__BAND_SHIFT); /* R4b */
        w->r = r;
        w->done = r->published;
    }
    r->quit = 0;
    r->pool_nt = nt;
    int first = (r->debug & CVR__DBG_POOL_ALL) ? 0 : 1, t = first;
    r->pool_first = first;
    for (; t < nt; t++)
        if (pthread_create(&r->tid[t], NULL, pool_main, &r->wk[t]) != 0) break;
    if (t < nt) { /* stop the threads started */
        pthread_mutex_lock(&r->mu);
        r->quit = 1;
        pthread_cond_broadcast(&r->cv_work);
        pthread_mutex_unlock(&r->mu);
        for (int k = first; k < t; k++) pthread_join(r->tid[k], NULL);
        r->pool_nt = 0;
        pthread_cond_destroy(&r->cv_done);
        goto fail_cw;
    }
    r->pool_failed = 0;
    return 1;
fail_cw:
    pthread_cond_destroy(&r->cv_work);
fail_mu:
    pthread_mutex_destroy(&r->mu);
fail_wk:
    free(r->wk);
    r->wk = NULL;
    return 0;
}

/* Add the owners' counters to r->pending and zero them (no chunk in flight). */
static void pool_collect(cvr_raster *r)
{
    for (int t = 0; t < r->pool_nt; t++) {
        cvr__job *j = &r->wk[t].job;
        r->pending.fragments += j->fragments;
        r->pending.lost += j->lost;
        r->pending.saturated += j->saturated;
        j->fragments = j->lost = j->saturated = 0;
    }
}

/* Wait for every chunk handed over, collect the counters, join the threads. */
static void pool_stop(cvr_raster *r)
{
    if (!r->pool_nt) return;
    pthread_mutex_lock(&r->mu);
    wait_done(r, r->published);
    r->quit = 1;
    pthread_cond_broadcast(&r->cv_work);
    pthread_mutex_unlock(&r->mu);
    for (int t = r->pool_first; t < r->pool_nt; t++) pthread_join(r->tid[t], NULL);
    pool_collect(r);
    pthread_cond_destroy(&r->cv_done);
    pthread_cond_destroy(&r->cv_work);
    pthread_mutex_destroy(&r->mu);
    free(r->wk);
    r->wk = NULL;
    r->pool_nt = 0;
}

/* P1: hand the queue over as the next chunk, draw owner 0's rows of it here (P2), then take
 * the next ring slot once every owner has drawn the chunk that used it. */
static void publish(cvr_raster *r)
{
    chunk *c = &r->ring[r->published % POOL_RING];
    c->ops = r->ops;
    c->fcol = r->fcol;
    c->n = r->n;
    c->cap = r->cap;
    c->st = r->st_start;
    c->debug = r->debug;
    c->trace = r->trace;
    c->seq_end = cvr_raster_primitive_count(r);
    pthread_mutex_lock(&r->mu);
    r->published++;
    pthread_cond_broadcast(&r->cv_work);
    pthread_mutex_unlock(&r->mu);
    if (r->pool_first) {
        run_chunk(&r->wk[0].job, c);
        pthread_mutex_lock(&r->mu);
        r->wk[0].done++;
        pthread_mutex_unlock(&r->mu);
    }
    chunk *nx = &r->ring[r->published % POOL_RING];
    pthread_mutex_lock(&r->mu);
    wait_done(r, r->published >= POOL_RING - 1 ? r->published + 1 - POOL_RING : 0);
    pthread_mutex_unlock(&r->mu);
    r->ops = nx->ops;
    r->fcol = nx->fcol;
    r->cap = nx->cap;
    nx->ops = NULL;
    nx->fcol = NULL;
    nx->cap = 0;
    r->n = 0;
    r->st_start = r->st_cur;
}

/* Auto-flush of a full queue (same image and counters as one flush at the end). */
static cvr_status render_queue(cvr_raster *r)
{
    if (r->n == 0) return CVR_OK;
    if (r->pool_nt || (owners(r) > 1 && pool_start(r))) publish(r);
    else draw_here(r);
    return CVR_OK;
}

/* Draw everything queued and wait for it; counters go to r->pending. R4: the image and the
 * counters do not depend on the thread count: each pixel is written by exactly one owner, in
 * queue order, and the counters are integer sums. A small queue with nothing in flight is
 * drawn on the caller. */
static void finish_queue(cvr_raster *r)
{
    if (r->n >= 16 && (r->pool_nt || (owners(r) > 1 && pool_start(r)))) publish(r);
    if (r->pool_nt) {
        pthread_mutex_lock(&r->mu);
        wait_done(r, r->published);
        pthread_mutex_unlock(&r->mu);
        pool_collect(r);
    }
    draw_here(r);
    cvr__job *job = r->now; /* P4 */
    r->pending.fragments += job->fragments;
    r->pending.lost += job->lost;
    r->pending.saturated += job->saturated;
    job->fragments = job->lost = job->saturated = 0;
}

cvr_status cvr_raster_flush(cvr_raster *r)
{
    cvr_status s = check(r);
    if (s != CVR_OK) return s;
    finish_queue(r);
    r->last = r->pending;
    r->total.primitives += r->pending.primitives;
    r->total.fragments += r->pending.fragments;
    r->total.lost += r->pending.lost;
    r->total.saturated += r->pending.saturated;
    r->total.dropped += r->pending.dropped;
    memset(&r->pending, 0, sizeof r->pending);
    return CVR_OK;
}

void cvr__raster_stats_raw(const cvr_raster *r, cvr_raster_stats *last, cvr_raster_stats *total)
{
    static const cvr_raster_stats zero;
    if (last) *last = r ? r->last : zero;
    if (total) *total = r ? r->total : zero;
}

/* R16b: lost needs both buffers. With the 8-bit buffer alone the fragment path can only see
 * blends that rounded back though the exact blend of the same 8-bit inputs changed the pixel
 * (it misses every fragment whose colour or alpha rounded to 0 first: on the combustor 100
 * against 109,817 with both buffers, issue 27); with the float buffer alone there is no 8-bit
 * pixel to lose. Either way the raster reports CVR_RASTER_NOT_COUNTED rather than that number;
 * the counting itself, and so every byte drawn, is unchanged. */
void cvr_raster_get_stats(const cvr_raster *r, cvr_raster_stats *last, cvr_raster_stats *total)
{
    cvr__raster_stats_raw(r, last, total);
    if (r && r->fb && r->fb->u8 && r->fb->f32) return;
    if (last) last->lost = CVR_RASTER_NOT_COUNTED;
    if (total) total->lost = CVR_RASTER_NOT_COUNTED;
}

uint64_t cvr_raster_primitive_count(const cvr_raster *r)
{
    return r ? r->total.primitives + r->pending.primitives : 0; /* R24 */
}

/* R23: the queue is drawn before the trace changes (draw order is unchanged by it: the image
 * and counters are those of one flush at the end), so a trace sees exactly the primitives
 * submitted while it is attached; with no chunk in flight, the next chunks carry it. */
cvr_status cvr_raster_set_trace(cvr_raster *r, cvr_trace *t)
{
    cvr_status s = check(r);
    if (s != CVR_OK) return s;
    if (t) {
        s = cvr__trace_bind(t, r->ctx, r->fb->w, r->fb->h, r->fb->u8 && r->fb->f32); /* R25b */
        if (s != CVR_OK) return s;
    }
    finish_queue(r);
    r->trace = t;
    return CVR_OK;
}

/* R4c (raster_internal.h): a raster on parent's framebuffer drawing rows j0..j1. */
cvr_status cvr__raster_create_range(cvr_ctx *ctx, const cvr_raster *parent, int part, int nparts, int j0, int j1,
                                    cvr_raster **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "raster: NULL output pointer");
    *out = NULL;
    if (!parent || nparts < 2 || part < 0 || part >= nparts || j0 < 0 || j1 < j0)
        return cvr__error(ctx, CVR_ERR_ARG, "raster: row range %d..%d of part %d of %d", j0, j1, part, nparts);
    cvr_raster *r = NULL;
    cvr_status s = cvr_raster_create(ctx, parent->fb, &r);
    if (s != CVR_OK) return s;
    r->debug = parent->debug;
    r->st_cur = r->st_start = parent->st_cur;
    r->threads = 1; /* one owner, drawn as submitted (P4) */
    r->qmax = queue_limit(r);
    r->one_owner = 1;
    r->ranged = 1;
    r->rj0 = j0;
    r->rj1 = j1 < r->fb->h - 1 ? j1 : r->fb->h - 1;
    cvr__job *job = r->now;
    job->t = part;
    job->nthreads = nparts;
    job->ranged = 1;
    job->rj0 = r->rj0;
    job->rj1 = r->rj1;
    *out = r;
    return CVR_OK;
}

void cvr__raster_counts(const cvr_raster *r, uint64_t *prims, uint64_t *dropped)
{
    *prims = r->pending.primitives;
    *dropped = r->pending.dropped;
}

void cvr__raster_set_counts(cvr_raster *r, uint64_t prims, uint64_t dropped)
{
    r->pending.primitives = prims;
    r->pending.dropped = dropped;
}

cvr_status cvr__raster_drain(cvr_raster *r)
{
    cvr_status s = check(r);
    if (s != CVR_OK) return s;
    finish_queue(r);
    return CVR_OK;
}

cvr_status cvr__raster_absorb(cvr_raster *dst, cvr_raster *src, int take_state)
{
    cvr_status s = check(dst);
    if (s != CVR_OK) return s;
    if ((s = check(src)) != CVR_OK) return s;
    finish_queue(src);
    dst->pending.primitives += src->pending.primitives;
    dst->pending.fragments += src->pending.fragments;
    dst->pending.lost += src->pending.lost;
    dst->pending.saturated += src->pending.saturated;
    dst->pending.dropped += src->pending.dropped;
    memset(&src->pending, 0, sizeof src->pending);
    return take_state ? push_state(dst, src->st_cur) : CVR_OK;
}
