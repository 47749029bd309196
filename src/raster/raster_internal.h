/* raster_internal.h — private structures of the emulated SGI VGX pipeline (issue 3), shared by
 * framebuffer.c, raster.c, raster_triangle.c and blend.c: the framebuffer layout, the compact
 * primitive queue (triangles stored after setup), per-thread jobs and the 8-bit blend kernels.
 * Rules R1..R20 are numbered at their code; docs/pipeline.md and raster.h summarise them. */
#ifndef CVR_RASTER_INTERNAL_H
#define CVR_RASTER_INTERNAL_H

#include "cvr/raster.h"
#include <stddef.h>
#include <stdint.h>
#include <string.h>

/* R1: framebuffer sizes are 1..16384 in each direction. */
#define CVR__FB_MAX 16384

/* R2: vertices snap to a grid of 1/256 pixel (8 fractional bits): X = floor(x*256 + 0.5),
 * computed in double (exact for float x). */
#define CVR__SUBPIX_BITS 8
#define CVR__SUBPIX 256
#define CVR__HALF 128

/* R3: guard band. A primitive with any |x| or |y| > 2^20 pixels, or any non-finite
 * coordinate or colour, is dropped whole and counted in cvr_raster_stats.dropped.
 * With |X|,|Y| <= 2^28 sub-pixel units the edge functions stay below 2^60 in int64. */
#define CVR__COORD_MAX 1048576.0

/* R4: rows are owned by threads in bands of 16 (cvr__band_owner). */
#define CVR__BAND_SHIFT 4

/* Queue auto-flush threshold: a full queue is drawn and emptied before the next command (same
 * image and counters: the queue is drawn in submission order either way). One thread draws
 * triangles as they come (raster.c P4) and queues only lines, points and states (or, under
 * CVR__DBG_QUEUE_ALL, everything): 2^10 commands of 160 bytes (+48 with a float buffer), 160 KB,
 * so that the queue stays in cache beside a framebuffer (512 x 512 RGBA8 is 1 MB) and its memory
 * is reused. With more threads the queue is handed to the persistent pool in chunks of 2^12
 * commands (raster.c P1) while the next chunk is filled. CVR__QUEUE_MAX: a queue length beyond
 * every threshold (tests). */
#define CVR__QUEUE_ONE ((size_t)1 << 10)
#define CVR__CHUNK ((size_t)1 << 12)
#define CVR__QUEUE_MAX ((size_t)1 << 16)

struct cvr_fb {
    int w, h;
    cvr_fb_mode mode;
    uint8_t *u8; /* w*h*4, bottom row first, RGBA */
    float *f32;  /* w*h*4, bottom row first, RGBA */
};

enum { CVR__OP_TRI = 1, CVR__OP_POINT = 2, CVR__OP_LINE = 3, CVR__OP_STATE = 4 };

/* Blend state: recorded in the queue in order with primitives. */
typedef struct cvr__state {
    uint8_t sf, df;    /* cvr_blend_factor */
    uint8_t dither;    /* 0/1 */
    uint8_t product;   /* cvr_product_rule */
    uint8_t exact;     /* R21: exact-alpha submissions on (cvr_raster_exact_alpha) */
    uint8_t pad_[3];   /* always 0 (states are compared with memcmp) */
    float escale;      /* R21: opacity scale of exact-alpha fragments */
} cvr__state;

/* One queued command, 160 bytes. Triangles are stored after setup: snapped vertices in
 * counter-clockwise order (positive area, y up), the clipped pixel bounding box, 8-bit
 * vertex colours and the fill-rule flag of each edge; the fixed-point colour planes (R6) are
 * filled in a private copy by each drawing thread that needs them (raster.c P3). Float
 * colours live in a parallel array (12 floats per command) only when the framebuffer has a
 * float buffer. */
typedef struct cvr__op {
    int32_t x[3], y[3];          /* sub-pixel units; line: 2 used; point: 1 used */
    uint16_t bx0, by0, bx1, by1; /* triangle: inclusive pixel bbox clipped to the viewport */
    uint8_t c[3][4];             /* 8-bit vertex colours (R5) */
    uint8_t kind;                /* CVR__OP_* */
    uint8_t tl;                  /* triangle: bit k set when edge k is top-left (R8) */
    uint8_t conditioned;         /* triangle: planes usable incrementally over the bbox (R6) */
    uint8_t exact;               /* triangle: R21, its float alpha slots hold optical depths */
    cvr__state st;               /* CVR__OP_STATE only */
    uint32_t seq;                /* R24: low 32 bits of the primitive's number, set while a trace
                                  * is attached (fills the padding before a0f: still 160 bytes) */
    int64_t a0f[4];              /* 32.32 colour value (+1/2) at the centre of pixel (bx0, by0) */
    int64_t gxf[4], gyf[4];      /* 32.32 colour change per pixel in x and in y */
} cvr__op;
_Static_assert(sizeof(cvr__op) == 160, "cvr__op: 160 bytes (the queue's cache budget)");

/* raster_triangle.c: fill a0f/gxf/gyf/conditioned of a set-up triangle (R6); _ref is the plain
 * reference formulation, bit-equal (tests/test_raster.c). */
void cvr__tri_planes(cvr__op *op);
void cvr__tri_planes_ref(cvr__op *op);
/* cvr__tri_planes without its SSE2 path (R6 on SSE2): the code used where SSE2 is absent. */
void cvr__tri_planes_scalar(cvr__op *op);
/* R27: cvr__tri_planes with its AVX2 path first (only where cvr__cpu_avx2() is 1). */
void cvr__tri_planes_avx2(cvr__op *op);

/* R27: the AVX2 path (the planes of R6 in 256-bit registers; the span kernels stay SSE2: AVX2
 * spans measured slower on Zen 1), compiled with
 * per-function target attributes on x86-64 gcc and clang (none when CVR_NO_AVX2 is defined, as
 * tools/determinism.sh does for one build) and chosen at run time: cvr__cpu_avx2() is 1 when
 * they are built and this CPU and OS run AVX2. A pure function (no cached global): each raster
 * handle asks once, at creation. */
#if defined(__x86_64__) && defined(__SSE2__) && (defined(__GNUC__) || defined(__clang__)) && !defined(CVR_NO_AVX2)
#define CVR__AVX2 1
#else
#define CVR__AVX2 0
#endif
int cvr__cpu_avx2(void);

/* raster.c P6: a vertex after validation (R3: ok), snapping (R2) and colour quantisation (R5);
 * x, y, c and cf are set only when ok, cf only with a float buffer. cvr__raster_prepare makes
 * them for the handle r (its framebuffer decides cf); cvr__raster_mesh_prepared is
 * cvr_raster_mesh on such vertices (vertex k of the mesh is *pv[k]): the same triangles, bytes
 * and counters as cvr_raster_mesh on the original vertices. */
typedef struct cvr__pvert {
    int32_t x, y;
    uint8_t c[4];
    uint8_t ok, pad_[3];
    float cf[4]; /* clamped float colour (used with a float buffer) */
} cvr__pvert;
void cvr__raster_prepare(const cvr_raster *r, size_t n, const cvr_vertex *v, cvr__pvert *out);
cvr_status cvr__raster_mesh_prepared(cvr_raster *r, int nv, const cvr__pvert *const *pv, int np, const uint8_t *count,
                                     const uint8_t *index);
/* P7: 1 when the box of the nv prepared vertices (all ok) holds no pixel centre the raster draws
 * (R10b, R4c), with the np polygons of a mesh on them counted as cvr__raster_mesh_prepared
 * would count them (np polygons of 3 or more vertices); else 0, nothing counted. */
int cvr__raster_mesh_culled(cvr_raster *r, int nv, const cvr__pvert *const *pv, int np);

/* Debug / test switches (cvr__raster_debug). */
#define CVR__DBG_REF_BLEND 1u  /* never use the specialised blend fast paths */
#define CVR__DBG_SPAN_EVAL 2u  /* evaluate colour planes per span from barycentrics always */
#define CVR__DBG_FAIL_ALLOC 4u /* make the next queue growth fail (tests CVR_ERR_NOMEM) */
#define CVR__DBG_REF_SPAN 8u   /* reference traversal: test every pixel of the bounding box (R7b) */
#define CVR__DBG_REF_SETUP 16u  /* reference queue-time setup: cvr__tri_planes_ref, no tiny-triangle test */
#define CVR__DBG_POOL_ALL 32u   /* raster.c P2: the pool draws all owners, the caller only queues */
#define CVR__DBG_SCALAR_KERNEL 64u /* the scalar fast kernels instead of the SSE2 ones (R22) */
#define CVR__DBG_QUEUE_ALL 128u    /* raster.c P4 off: one owner queues its triangles too */
#define CVR__DBG_NO_AVX2 256u      /* the SSE2 paths even where AVX2 runs (R27) */
#define CVR__DBG_RAW_LOST 512u     /* R16c: the lean fast walks count lost too (cvr__raster_count_lost) */

/* Per-thread work for one flush. */
typedef struct cvr__job {
    _Alignas(128) int pad_; /* one cache-line pair per job: no false sharing between threads */
    cvr_fb *fb;
    const cvr__op *ops;
    const float *fcol; /* 12 floats per op, or NULL */
    size_t nops;
    int t, nthreads;
    int light0; /* R4: owner 0 (the submitting thread) owns fewer bands */
    int ranged; /* R4c: a row-range raster's job (cvr__raster_create_range): rows rj0..rj1 */
    int rj0, rj1;
    uint64_t own[CVR__FB_MAX >> CVR__BAND_SHIFT >> 6]; /* R4b: bit b set when band b is this owner's */
    unsigned debug;
    int avx2;          /* R27: this CPU runs the AVX2 paths (cvr__cpu_avx2 at the handle's creation) */
    cvr__state st;
    uint64_t fragments, lost, saturated;
    cvr_trace *trace;  /* R23: attached trace, or NULL */
    uint64_t seq_end;  /* R24: primitives submitted when these commands were handed over */
    uint64_t prim;     /* R24: number of the primitive being drawn (while tracing) */
} cvr__job;

/* ---- raster_trace.c (R23-R26) ---- */
struct cvr_trace {
    cvr_ctx *ctx;
    cvr_trace_opts opts;
    int w, h;           /* 0 until the first attachment */
    uint32_t *map;      /* R25: w*h lost counts, bottom row first, or NULL */
    size_t probe_pix;   /* R26: j*w + i of the probed pixel, SIZE_MAX for none */
    int px, py;         /* the probed pixel in window coordinates */
    cvr_trace_frag *rec;
    size_t nrec, arec, cap;
    uint64_t seen;      /* fragments that reached the probed pixel */
    int nomem;
};
/* Size the trace for a w x h framebuffer at its first attachment (checks the size after); both:
 * the framebuffer has both buffers (R25b: else no lost map is kept). */
cvr_status cvr__trace_bind(cvr_trace *t, cvr_ctx *ctx, int w, int h, int both);
/* R24: the full number of a queued command's primitive from its low 32 bits, given the count
 * of primitives submitted when the command was handed over (seq_end > the number). */
static inline uint64_t cvr__seq_full(uint64_t seq_end, uint32_t seq)
{
    return seq_end - (uint64_t)(uint32_t)((uint32_t)seq_end - seq);
}
/* One fragment seen by the general path (frag_general) while tracing: the pixel's index, the
 * fragment and the pixel before (either buffer absent: ignored), the outcome. The pixel after
 * is read from the framebuffer. */
void cvr__trace_fragment(const cvr__job *job, size_t pix, const uint8_t s8[4], const float *sf, const uint8_t b8[4],
                         const float bf[4], int lost, int sat);

/* floor(t) as int64 for |t| < 2^62, without a libm call (exact: the conversion truncates). */
static inline int64_t cvr__floor_i64(double t)
{
    int64_t i = (int64_t)t;
    return i - (int64_t)((double)i > t); /* branch-free: the correction is data-dependent */
}

/* R5: colours are clamped to [0,1] (NaN -> 0); the 8-bit value is floor(c*255 + 0.5). */
static inline uint8_t cvr__quant8(float c)
{
    double d = c;
    d = d > 0.0 ? d : 0.0; /* NaN -> 0 */
    d = d < 1.0 ? d : 1.0;
    return (uint8_t)(int)(d * 255.0 + 0.5); /* non-negative: truncation is floor */
}

/* raster_triangle.c */
void cvr__draw_triangle(cvr__job *job, const cvr__op *op, const float *fcol);
/* P3: the colour planes of a set-up triangle computed in op (R6: cvr__tri_planes_job, or
 * cvr__tri_planes_ref under CVR__DBG_REF_SETUP), then the triangle drawn: the path of 8-bit
 * buffers. */
void cvr__draw_triangle_planes(cvr__job *job, cvr__op *op, const float *fcol);
void cvr__draw_line(cvr__job *job, const cvr__op *op, const float *fcol);
void cvr__draw_point(cvr__job *job, const cvr__op *op, const float *fcol);
/* R4: the owner of band b (rows 16 b .. 16 b + 15) among N: b mod N; or, when owner 0 is the
 * submitting thread (raster.c P2, job->light0), which also runs the caller's method and
 * queues, slot s = b mod (3N - 2) goes to owner 0 when s = 0, else to owner 1 + (s - 1) / 3:
 * one band in 3N - 2 to owner 0, three to each other owner. Either way every row has exactly
 * one owner. */
#define CVR__BAND_PERIOD(n, light0) ((light0) ? 3 * (n) - 2 : (n))
static inline int cvr__band_owner(const cvr__job *job, int band)
{
    const int n = job->nthreads;
    if (!job->light0) return band % n;
    const int s = band % (3 * n - 2);
    return s == 0 ? 0 : 1 + (s - 1) / 3;
}
/* R4b: a job with several owners carries its bands as bits (cvr__job_bands, set when its owner
 * is created), so that the drawing loops test ownership without a division: the same bands as
 * cvr__band_owner. Band b of a framebuffer row (b < 16384 / 16) is bit b % 64 of own[b / 64]. */
static inline void cvr__job_bands(cvr__job *job, int nbands)
{
    memset(job->own, 0, sizeof job->own);
    for (int b = 0; b < nbands; b++)
        if (cvr__band_owner(job, b) == job->t) job->own[b >> 6] |= (uint64_t)1 << (b & 63);
}
/* 1 when thread job->t owns band b (R4) of the framebuffer */
static inline int cvr__owns_band(const cvr__job *job, int b)
{
    return job->nthreads == 1 || (int)(job->own[b >> 6] >> (b & 63) & 1u);
}
/* 1 when thread job->t owns row j (R4, R4c). */
static inline int cvr__owns_row(const cvr__job *job, int j)
{
    if (job->ranged) return j >= job->rj0 && j <= job->rj1;
    return cvr__owns_band(job, j >> CVR__BAND_SHIFT);
}
/* 1 when thread job->t owns a row in [y0, y1] (rows of the framebuffer). */
static inline int cvr__owns_any(const cvr__job *job, int y0, int y1)
{
    if (job->ranged) return y1 >= job->rj0 && y0 <= job->rj1; /* R4c */
    if (job->nthreads == 1) return 1;
    const int b0 = y0 >> CVR__BAND_SHIFT, b1 = y1 >> CVR__BAND_SHIFT;
    if (b1 - b0 + 1 >= CVR__BAND_PERIOD(job->nthreads, job->light0)) return 1; /* a whole period of bands */
    for (int b = b0; b <= b1; b++)
        if (job->own[b >> 6] >> (b & 63) & 1u) return 1;
    return 0;
}

/* R27: 1 when the job takes the AVX2 paths */
static inline int cvr__job_avx2(const cvr__job *job) { return CVR__AVX2 && job->avx2 && !(job->debug & CVR__DBG_NO_AVX2); }

/* raster_triangle.c: cvr__tri_planes, with the AVX2 path when the job takes it (R27) */
void cvr__tri_planes_job(const cvr__job *job, cvr__op *op);

/* raster.c: test hook. */
void cvr__raster_debug(cvr_raster *r, unsigned flags);
/* raster.c: cvr_raster_get_stats without R16b, for the tests of the single-buffer fragment paths:
 * lost as the fragment path counted it (with the 8-bit buffer alone, the smaller quantity; the
 * lean fast walks count it only after cvr__raster_count_lost, R16c). */
void cvr__raster_stats_raw(const cvr_raster *r, cvr_raster_stats *last, cvr_raster_stats *total);
/* raster.c: R16c's test hook: on = 1 makes the lean fast walks of a raster with the 8-bit buffer
 * alone count lost fragments (raster_triangle.c), which they skip by default since R16b never
 * reports them; the switch (CVR__DBG_RAW_LOST) is kept by cvr__raster_debug and passed on to
 * row-range rasters. Tests that read lost through cvr__raster_stats_raw set it first. */
void cvr__raster_count_lost(cvr_raster *r, int on);
/* raster.c: 1 when the raster draws into an 8-bit buffer (CVR_FB_U8 or CVR_FB_BOTH). */
int cvr__raster_has_u8(const cvr_raster *r);

/* R4c: row-range rasters, for a caller that divides the framebuffer's rows itself (the
 * renderer's parallel draw, MS11). cvr__raster_create_range makes a raster on parent's
 * framebuffer that draws only rows j0..j1, as owner `part` of `nparts` >= 2, on the calling
 * thread as primitives are submitted (P4), with the parent's debug switches and current state;
 * a triangle whose candidate rows miss the range is culled at setup (it would draw nothing
 * here). Each row of such a raster is drawn by the same code as on one thread, so the range
 * rasters of a partition of the rows, fed the same primitives in the same order, write exactly
 * the bytes of one raster fed them all.
 * cvr__raster_counts / cvr__raster_set_counts read and put back the submission counters
 * (primitives, dropped) so that a caller can count a primitive on one range raster only;
 * cvr__raster_absorb draws what src still holds and adds its counters to dst's pending ones (the
 * next flush of dst reports them), and with take_state gives dst src's current state. cvr__raster_drain draws
 * what r holds, counters to pending, as the next flush would, without ending the flush period. */
cvr_status cvr__raster_create_range(cvr_ctx *ctx, const cvr_raster *parent, int part, int nparts, int j0, int j1,
                                    cvr_raster **out);
void cvr__raster_counts(const cvr_raster *r, uint64_t *prims, uint64_t *dropped);
void cvr__raster_set_counts(cvr_raster *r, uint64_t prims, uint64_t dropped);
cvr_status cvr__raster_absorb(cvr_raster *dst, cvr_raster *src, int take_state);
cvr_status cvr__raster_drain(cvr_raster *r);
/* the row owners the raster draws with (R4: its thread count, at most one per band), and 1 when
 * a trace is attached (R23) */
int cvr__raster_owner_count(const cvr_raster *r);
int cvr__raster_traced(const cvr_raster *r);
int cvr__raster_height(const cvr_raster *r);

/* ---- blend.c: the reference blend (any factors, either product rule) ---- */

/* R12/R13: 8-bit products. ROUND: round-to-nearest of a*b/255 = (t + (t >> 8)) >> 8 with
 * t = a*b + 128 (exact; a*b/255 is never a half-integer). TRUNC: (c * (f + 1)) >> 8 with c the
 * colour and f the factor: exact for factors 0 and 255 ("one"), truncating otherwise. */
static inline unsigned cvr__prod8(unsigned c, unsigned f, int rule)
{
    if (rule == CVR_PRODUCT_TRUNC) return (c * (f + 1u)) >> 8;
    unsigned t = c * f + 128u;
    return (t + (t >> 8)) >> 8;
}

/* Outcome flags of one 8-bit blend. */
#define CVR__B_SAT 1      /* a channel sum exceeded 255 and was clamped */
#define CVR__B_EXACTCHG 2 /* the exact real-valued blend differs from dst in some channel */

/* Reference 8-bit blend of one fragment: out = sat(P(s,sf) + P(d,df)) per channel (R11).
 * Returns CVR__B_* flags. */
unsigned cvr__blend8_ref(const uint8_t s[4], const uint8_t d[4], int sf, int df, int rule, uint8_t out[4]);
/* Float blend (R15): out = clamp(s*sf + d*df, 0, 1) in float. Returns 1 when a channel sum > 1. */
int cvr__blendf_ref(const float s[4], const float d[4], int sf, int df, float out[4]);

/* ---- SWAR fast paths: 4 channels in 16-bit lanes of a uint64 (lane k = channel k) ---- */
#define CVR__LANES_LO 0x00FF00FF00FF00FFull

/* memory bytes R,G,B,A -> lanes (one 32-bit access where the byte order is known) */
static inline uint64_t cvr__spread(const uint8_t *p)
{
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    uint32_t u;
    memcpy(&u, p, 4);
    uint64_t x = u;
    x = (x | (x << 16)) & 0x0000FFFF0000FFFFull;
    return (x | (x << 8)) & CVR__LANES_LO;
#else
    return (uint64_t)p[0] | ((uint64_t)p[1] << 16) | ((uint64_t)p[2] << 32) | ((uint64_t)p[3] << 48);
#endif
}
static inline void cvr__unspread(uint8_t *p, uint64_t v)
{
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    v = (v | (v >> 8)) & 0x0000FFFF0000FFFFull;
    uint32_t u = (uint32_t)(v | (v >> 16));
    memcpy(p, &u, 4);
#else
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 16);
    p[2] = (uint8_t)(v >> 32);
    p[3] = (uint8_t)(v >> 48);
#endif
}
/* per lane: round(x * f / 255) (R12), x lanes and f in 0..255 */
static inline uint64_t cvr__lanes_mul_round(uint64_t x, unsigned f)
{
    uint64_t t = x * f + 0x0080008000800080ull;
    return ((t + ((t >> 8) & CVR__LANES_LO)) >> 8) & CVR__LANES_LO;
}
/* per lane: (x * (f + 1)) >> 8 (R13) */
static inline uint64_t cvr__lanes_mul_trunc(uint64_t x, unsigned f)
{
    return ((x * (f + 1u)) >> 8) & CVR__LANES_LO;
}

/* Fast (SA, MSA): out = P(s, sa) + P(d, 255 - sa); never saturates (proof in blend.c, R14). */
static inline uint64_t cvr__blend_sa_msa(uint64_t s, uint64_t d, int rule)
{
    unsigned a = (unsigned)(s >> 48);
    if (rule == CVR_PRODUCT_TRUNC) return cvr__lanes_mul_trunc(s, a) + cvr__lanes_mul_trunc(d, 255u - a);
    return cvr__lanes_mul_round(s, a) + cvr__lanes_mul_round(d, 255u - a);
}
/* Fast (ONE, ONE): out = sat(s + d); *sat set when a lane clamped. Both product rules are
 * exact for the factor one. */
static inline uint64_t cvr__blend_one_one(uint64_t s, uint64_t d, int *sat)
{
    uint64_t v = s + d;
    uint64_t over = v & 0x0100010001000100ull;
    *sat = over != 0;
    return (v | ((over >> 8) * 0xFFu)) & CVR__LANES_LO;
}

/* The fragment kernels of the triangle traversal (raster_triangle.c, R18). */
enum { CVR__K_GENERAL = 0, CVR__K_SA_MSA_ROUND, CVR__K_SA_MSA_TRUNC, CVR__K_ONE_ONE };

#if defined(__SSE2__) && defined(__x86_64__)
#include <emmintrin.h>
/* R22: the fast kernels (R18) on SSE2, two pixels per step, bit-equal to the scalar kernels
 * (integer arithmetic only; tests/test_blend.c checks these two primitives exhaustively,
 * tests/test_raster.c the spans byte for byte and counter for counter, CVR__DBG_SCALAR_KERNEL). The accumulators are the same 10.22 lanes (R6c) in the
 * order R, G, B, A, one 32-bit lane per channel, stepped modulo 2^32 exactly as the packed
 * 64-bit words are; the fragment value is (lane >> 22) & 255 (R6d), which the span loops of
 * raster_triangle.c take as (4 lane mod 2^32) >> 24 from lanes kept times 4 (R22b). In 16-bit lanes:
 * (SA, MSA) ROUND: round(x f / 255) = (t + (t >> 8)) >> 8 = (257 t) >> 16, t = x f + 128 <= 65153
 * (R12);
 * TRUNC: (x (f + 1)) >> 8 <= 255 (R13); the two products sum to at most 255 (R14).
 * (ONE, ONE): s + d <= 510, clamped to 255 by the unsigned saturating pack (R11).
 * R16 lost: n == d in all four channels while a != 0 and s != d somewhere; a pixel counts as
 * not lost when every lane has s == d or a == 0 (a is the same in all of a pixel's lanes).
 * cvr__sse2_count gives these per pixel; the span loops add its two terms up instead and take the
 * difference once per span or triangle (count_acc in raster_triangle.c: the same counts). */
static inline __m128i cvr__sse2_blend(__m128i s, __m128i d, const int kernel)
{
    if (kernel == CVR__K_ONE_ONE) return _mm_add_epi16(s, d);
    const __m128i a = _mm_shufflehi_epi16(_mm_shufflelo_epi16(s, 0xFF), 0xFF);
    const __m128i c255 = _mm_set1_epi16(255);
    if (kernel == CVR__K_SA_MSA_TRUNC) {
        const __m128i one = _mm_set1_epi16(1);
        __m128i u1 = _mm_srli_epi16(_mm_mullo_epi16(s, _mm_add_epi16(a, one)), 8);
        __m128i u2 = _mm_srli_epi16(_mm_mullo_epi16(d, _mm_sub_epi16(_mm_set1_epi16(256), a)), 8);
        return _mm_add_epi16(u1, u2);
    }
    /* (t + (t >> 8)) >> 8 = (257 t) >> 16 for 0 <= t < 65536: with t = 256 q + r, both are
     * floor(q + (q + r) / 256 + e) with e = 0 or r / 65536 < 1/256, and 256 (q + r) + r never
     * reaches the next multiple of 65536 */
    const __m128i c128 = _mm_set1_epi16(128), c257 = _mm_set1_epi16(257);
    __m128i t1 = _mm_mulhi_epu16(_mm_add_epi16(_mm_mullo_epi16(s, a), c128), c257);
    __m128i t2 = _mm_mulhi_epu16(_mm_add_epi16(_mm_mullo_epi16(d, _mm_sub_epi16(c255, a)), c128), c257);
    return _mm_add_epi16(t1, t2);
}

/* Per-pixel outcome masks of a pixel pair in 32-bit lanes 0 and 1: lost (SA, MSA) or
 * saturated (ONE, ONE), all-ones for a counted pixel. s, d, n: 16-bit lanes; n unclamped. */
static inline __m128i cvr__sse2_count(__m128i s, __m128i d, __m128i n, const int kernel)
{
    const __m128i z = _mm_setzero_si128(), ones = _mm_set1_epi32(-1);
    if (kernel == CVR__K_ONE_ONE) { /* saturated: some lane above 255 */
        __m128i over = _mm_cmpgt_epi16(n, _mm_set1_epi16(255));
        __m128i none = _mm_cmpeq_epi32(_mm_packs_epi16(over, z), z);
        return _mm_andnot_si128(none, ones);
    }
    const __m128i a = _mm_shufflehi_epi16(_mm_shufflelo_epi16(s, 0xFF), 0xFF);
    __m128i t = _mm_cmpeq_epi16(n, d);
    __m128i u = _mm_or_si128(_mm_cmpeq_epi16(s, d), _mm_cmpeq_epi16(a, z));
    __m128i all = _mm_cmpeq_epi32(_mm_packs_epi16(t, u), ones); /* [T0, T1, U0, U1] */
    return _mm_andnot_si128(_mm_srli_si128(all, 8), all);        /* [T0 & !U0, T1 & !U1, ..] */
}

#endif

#endif
