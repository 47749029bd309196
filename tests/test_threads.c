/* test_threads.c — the manual's promise "no mutable global state: state lives in handles, so
 * embedding is thread-safe": 4 threads at once, each with its own context, render every method
 * (8-bit, float and both framebuffers; linear, exact and multipass blending; orthographic and
 * perspective) and the oracle, with the library's own raster pool and structure threads mixed in
 * (1 or 2 of each), and every image equals, byte for byte, the one rendered first on the main
 * thread with one thread of everything. Variant A: each thread builds its own grids and transfer
 * functions; variant B: the grids and transfer functions are built once on the main thread and
 * shared read-only (every function that reads them takes them const). Workers never call
 * cmocka: each records its failures in its own struct, which the main thread checks after the
 * join. Small images and grids, so the file also runs quickly under ThreadSanitizer (make tsan). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cvr.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

#define NTHREADS 4
#define ROUNDS 2 /* each worker renders everything twice, so renders overlap in many ways */
#define W 96
#define H 80
#define OW 24 /* the oracle's image */
#define OH 18

/* ---- the scenes ---- */

#define NGRIDS 2
static const char *const grid_specs[NGRIDS] = {"warped:7x6x5", "ogrid:5x13x4"};

typedef struct rcase {
    const char *name;
    int grid; /* index into grid_specs */
    cvr_method_id method;
    cvr_fb_mode mode;
    cvr_blend_mode blend;
    cvr_depthless_variant variant; /* depthless only */
    double az, el, fov;
} rcase;

static const rcase cases[] = {
    {"depthless additive", 0, CVR_METHOD_DEPTHLESS, CVR_FB_U8, CVR_BLEND_LINEAR, CVR_DEPTHLESS_ADDITIVE, 30, 20, 0},
    {"depthless opacity f32", 1, CVR_METHOD_DEPTHLESS, CVR_FB_F32, CVR_BLEND_LINEAR, CVR_DEPTHLESS_OPACITY, 200, 35, 0},
    {"faces-depth", 0, CVR_METHOD_FACES_DEPTH, CVR_FB_U8, CVR_BLEND_LINEAR, 0, 120, -25, 0},
    {"faces-depth perspective both", 1, CVR_METHOD_FACES_DEPTH, CVR_FB_BOTH, CVR_BLEND_LINEAR, 0, 30, 50, 40},
    {"splat", 0, CVR_METHOD_SPLAT, CVR_FB_U8, CVR_BLEND_LINEAR, 0, 250, 10, 0},
    {"incoherent both", 0, CVR_METHOD_INCOHERENT, CVR_FB_BOTH, CVR_BLEND_LINEAR, 0, 30, 20, 0},
    {"incoherent exact f32 perspective", 1, CVR_METHOD_INCOHERENT, CVR_FB_F32, CVR_BLEND_EXACT, 0, 300, 15, 30},
    {"tetra", 0, CVR_METHOD_TETRA, CVR_FB_U8, CVR_BLEND_LINEAR, 0, 75, 60, 0},
    {"tetra multipass both", 1, CVR_METHOD_TETRA, CVR_FB_BOTH, CVR_BLEND_MULTIPASS, 0, 160, 40, 0},
};
#define NCASES (sizeof cases / sizeof cases[0])

#define NPIX ((size_t)W * H)

/* One render's bytes: the 8-bit and float framebuffers (NULL when the mode has none). */
typedef struct image_out {
    uint8_t *u8;
    float *f32;
} image_out;

/* What a worker (or the reference) is given and what it found. */
typedef struct worker {
    int id;
    int raster_threads, renderer_threads, oracle_threads;
    cvr_grid *const *shared_grids; /* variant B: the main thread's; NULL: build its own */
    const cvr_tf *const *shared_tfs;
    const image_out *ref;          /* NCASES reference images (NULL: this is the reference) */
    image_out *out;                /* the reference run stores its images here */
    const cvr_image *oracle_ref;   /* NULL: render no oracle / this is the reference */
    const cvr_raycast_stats *oracle_ref_stats;
    cvr_image *oracle_out;
    cvr_raycast_stats *oracle_out_stats;
    int oracle_only;               /* render the oracle and nothing else */
    pthread_barrier_t *start;      /* all workers begin together */
    /* results */
    int failures;
    char first[512];
    int renders, matches;
    int progress_calls, progress_bad;
} worker;

static void fail_rec(worker *w, const char *fmt, ...)
{
    if (w->failures++ == 0) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(w->first, sizeof w->first, fmt, ap);
        va_end(ap);
    }
}

/* First differing byte of two buffers, or -1 when equal. */
static long first_diff(const void *a, const void *b, size_t n)
{
    if (memcmp(a, b, n) == 0) return -1;
    const unsigned char *p = a, *q = b;
    size_t i = 0;
    while (p[i] == q[i]) i++;
    return (long)i;
}

/* The grids and transfer functions a worker uses: its own, or the shared ones. */
static int open_inputs(worker *w, cvr_ctx *ctx, cvr_grid *g[NGRIDS], cvr_tf *tf[NGRIDS])
{
    for (int k = 0; k < NGRIDS; k++) g[k] = NULL, tf[k] = NULL;
    if (w->shared_grids) return 0;
    for (int k = 0; k < NGRIDS; k++) {
        double smin, smax;
        if (cvr_grid_synthetic(ctx, grid_specs[k], &g[k]) != CVR_OK || cvr_tf_create_default(ctx, &tf[k]) != CVR_OK) {
            fail_rec(w, "thread %d: %s: %s", w->id, grid_specs[k], cvr_ctx_errmsg(ctx));
            return -1;
        }
        cvr_grid_scalar_range(g[k], &smin, &smax);
        cvr_tf_set_range(tf[k], smin, smax);
    }
    return 0;
}

static void close_inputs(cvr_grid *g[NGRIDS], cvr_tf *tf[NGRIDS])
{
    for (int k = 0; k < NGRIDS; k++) {
        cvr_tf_destroy(tf[k]);
        cvr_grid_destroy(g[k]);
    }
}

static int fit_camera(cvr_ctx *ctx, const cvr_grid *g, int width, int height, double az, double el, double fov,
                      cvr_camera *cam)
{
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = width;
    vp.height = height;
    vp.azimuth = az;
    vp.elevation = el;
    vp.fov = fov;
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    return cvr_camera_fit(ctx, &vp, lo, hi, cam) != CVR_OK;
}

/* Render case c with the worker's thread counts; compare with (or store as) the reference. */
static void render_case(worker *w, cvr_ctx *ctx, const cvr_grid *g, const cvr_tf *tf, size_t c)
{
    const rcase *rc = &cases[c];
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    cvr_renderer *r = NULL;
    cvr_camera cam;
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    o.method = rc->method;
    o.blend = rc->blend;
    o.variant = rc->variant;
    if (fit_camera(ctx, g, W, H, rc->az, rc->el, rc->fov, &cam) || cvr_fb_create(ctx, W, H, rc->mode, &fb) != CVR_OK ||
        cvr_raster_create(ctx, fb, &ra) != CVR_OK || cvr_raster_threads(ra, w->raster_threads) != CVR_OK ||
        cvr_renderer_create(ctx, g, rc->method, &r) != CVR_OK ||
        cvr_renderer_set_threads(r, w->renderer_threads) != CVR_OK ||
        cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS) != CVR_OK) {
        fail_rec(w, "thread %d: %s: setup: %s", w->id, rc->name, cvr_ctx_errmsg(ctx));
        goto done;
    }
    cvr_fb_clear(fb, o.background[0], o.background[1], o.background[2], o.background[3]);
    if (cvr_renderer_draw(r, tf, &o, ra, NULL) != CVR_OK) {
        fail_rec(w, "thread %d: %s: draw: %s", w->id, rc->name, cvr_ctx_errmsg(ctx));
        goto done;
    }
    w->renders++;
    const uint8_t *u8 = cvr_fb_u8(fb);
    const float *f32 = cvr_fb_f32(fb);
    if (!w->ref) { /* the reference: keep a copy */
        image_out *io = &w->out[c];
        if (u8 && (io->u8 = malloc(NPIX * 4))) memcpy(io->u8, u8, NPIX * 4);
        if (f32 && (io->f32 = malloc(NPIX * 4 * sizeof(float)))) memcpy(io->f32, f32, NPIX * 4 * sizeof(float));
        goto done;
    }
    const image_out *ref = &w->ref[c];
    int ok = 1;
    if ((u8 != NULL) != (ref->u8 != NULL) || (f32 != NULL) != (ref->f32 != NULL)) {
        fail_rec(w, "thread %d: %s: framebuffers present differ from the reference", w->id, rc->name);
        goto done;
    }
    long d;
    if (u8 && (d = first_diff(u8, ref->u8, NPIX * 4)) >= 0) {
        fail_rec(w, "thread %d (raster %d, renderer %d threads): %s: 8-bit byte %ld (pixel %ld) is %u, reference %u",
                 w->id, w->raster_threads, w->renderer_threads, rc->name, d, d / 4, (unsigned)u8[d], (unsigned)ref->u8[d]);
        ok = 0;
    }
    if (f32 && (d = first_diff(f32, ref->f32, NPIX * 4 * sizeof(float))) >= 0) {
        long e = d / (long)sizeof(float);
        fail_rec(w, "thread %d (raster %d, renderer %d threads): %s: float channel %ld (pixel %ld) is %.9g, reference %.9g",
                 w->id, w->raster_threads, w->renderer_threads, rc->name, e, e / 4, (double)f32[e], (double)ref->f32[e]);
        ok = 0;
    }
    w->matches += ok;
done:
    cvr_renderer_destroy(r);
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
}

/* Progress hook of the oracle: serialised by the library, rows_done counts 1, 2, ... */
static void on_progress(void *user, int rows_done, int rows_total)
{
    worker *w = user;
    w->progress_calls++;
    if (rows_done != w->progress_calls || rows_total != OH) w->progress_bad++;
}

static void render_oracle(worker *w, cvr_ctx *ctx, const cvr_grid *g, const cvr_tf *tf)
{
    cvr_camera cam;
    cvr_image img = {0, 0, CVR_PIXEL_F32, NULL, NULL};
    cvr_raycast_stats st;
    cvr_raycast_opts ro = CVR_RAYCAST_OPTS_INIT;
    ro.unit_distance = 0.0;
    ro.threads = w->oracle_threads;
    ro.background[3] = 1.0;
    ro.progress = on_progress;
    ro.progress_user = w;
    w->progress_calls = 0;
    if (fit_camera(ctx, g, OW, OH, 30, 20, 0, &cam) || cvr_raycast_render(ctx, g, tf, &cam, &ro, &img, &st) != CVR_OK) {
        fail_rec(w, "thread %d: oracle: %s", w->id, cvr_ctx_errmsg(ctx));
        return;
    }
    w->renders++;
    if (w->progress_calls != OH || w->progress_bad)
        fail_rec(w, "thread %d: oracle: %d progress calls (%d out of order), expected %d", w->id, w->progress_calls,
                 w->progress_bad, OH);
    if (!w->oracle_ref) { /* the reference: keep it */
        *w->oracle_out = img;
        *w->oracle_out_stats = st;
        return;
    }
    const cvr_image *ref = w->oracle_ref;
    const cvr_raycast_stats *rs = w->oracle_ref_stats;
    long d;
    if (img.width != ref->width || img.height != ref->height || img.type != ref->type || !img.f32)
        fail_rec(w, "thread %d: oracle: image %dx%d type %d, reference %dx%d type %d", w->id, img.width, img.height,
                 (int)img.type, ref->width, ref->height, (int)ref->type);
    else if ((d = first_diff(img.f32, ref->f32, (size_t)OW * OH * 4 * sizeof(float))) >= 0) {
        long e = d / (long)sizeof(float);
        fail_rec(w, "thread %d (%d oracle threads): oracle: channel %ld (pixel %ld) is %.17g, reference %.17g", w->id,
                 w->oracle_threads, e, e / 4, (double)img.f32[e], (double)ref->f32[e]);
    } else if (st.rays != rs->rays || st.rays_hit != rs->rays_hit || st.entries != rs->entries || st.tets != rs->tets ||
               st.pieces != rs->pieces || st.lost != rs->lost)
        fail_rec(w, "thread %d: oracle: stats differ from the reference (tets %llu vs %llu)", w->id,
                 (unsigned long long)st.tets, (unsigned long long)rs->tets);
    else
        w->matches++;
    cvr_image_free(&img);
}

/* Each context keeps its own message: a name only this thread uses comes back from its ctx. */
static void check_own_errors(worker *w, cvr_ctx *ctx)
{
    for (int i = 0; i < 20; i++) {
        char name[64];
        snprintf(name, sizeof name, "no-such-method-thread-%d-try-%d", w->id, i);
        cvr_method_id m;
        if (cvr_method_from_name(ctx, name, &m) != CVR_ERR_ARG || cvr_ctx_last_status(ctx) != CVR_ERR_ARG ||
            !strstr(cvr_ctx_errmsg(ctx), name)) {
            fail_rec(w, "thread %d: ctx message '%s' does not name '%s'", w->id, cvr_ctx_errmsg(ctx), name);
            return;
        }
    }
}

static void *run_worker(void *arg)
{
    worker *w = arg;
    cvr_ctx *ctx = NULL;
    cvr_grid *own_g[NGRIDS];
    cvr_tf *own_tf[NGRIDS];
    int rounds = w->ref ? ROUNDS : 1;
    if (w->start) pthread_barrier_wait(w->start);
    if (cvr_ctx_create(&ctx) != CVR_OK) {
        fail_rec(w, "thread %d: cvr_ctx_create failed", w->id);
        return NULL;
    }
    if (open_inputs(w, ctx, own_g, own_tf) == 0) {
        const cvr_grid *g[NGRIDS];
        const cvr_tf *tf[NGRIDS];
        for (int k = 0; k < NGRIDS; k++) {
            g[k] = w->shared_grids ? w->shared_grids[k] : own_g[k];
            tf[k] = w->shared_tfs ? w->shared_tfs[k] : own_tf[k];
        }
        for (int round = 0; round < rounds; round++) {
            /* start each thread at a different case, so different methods run side by side */
            for (size_t i = 0; i < NCASES && !w->oracle_only; i++) {
                size_t c = w->ref ? (i + (size_t)w->id * 2 + (size_t)round) % NCASES : i;
                render_case(w, ctx, g[cases[c].grid], tf[cases[c].grid], c);
            }
            if (w->oracle_ref || w->oracle_out) render_oracle(w, ctx, g[0], tf[0]);
            check_own_errors(w, ctx);
        }
    }
    close_inputs(own_g, own_tf);
    cvr_ctx_destroy(ctx);
    return NULL;
}

/* ---- the reference, rendered once on the main thread with one thread everywhere ---- */

static image_out ref_images[NCASES];
static cvr_image ref_oracle = {0, 0, CVR_PIXEL_F32, NULL, NULL};
static cvr_raycast_stats ref_oracle_stats;

/* Pixels that differ from the opaque black background (8-bit, else float). */
static size_t lit_pixels(const image_out *io)
{
    size_t n = 0;
    for (size_t p = 0; p < NPIX; p++) {
        if (io->u8) n += io->u8[4 * p] || io->u8[4 * p + 1] || io->u8[4 * p + 2] || io->u8[4 * p + 3] != 255;
        else n += io->f32[4 * p] != 0.0f || io->f32[4 * p + 1] != 0.0f || io->f32[4 * p + 2] != 0.0f ||
                  io->f32[4 * p + 3] != 1.0f;
    }
    return n;
}

static int setup_reference(void **state)
{
    (void)state;
    worker w;
    memset(&w, 0, sizeof w);
    w.id = -1;
    w.raster_threads = w.renderer_threads = w.oracle_threads = 1;
    w.out = ref_images;
    w.oracle_out = &ref_oracle;
    w.oracle_out_stats = &ref_oracle_stats;
    run_worker(&w);
    if (w.failures) {
        fprintf(stderr, "reference: %d failure(s), first: %s\n", w.failures, w.first);
        return -1;
    }
    return 0;
}

static int teardown_reference(void **state)
{
    (void)state;
    for (size_t c = 0; c < NCASES; c++) {
        free(ref_images[c].u8);
        free(ref_images[c].f32);
    }
    cvr_image_free(&ref_oracle);
    return 0;
}

/* The reference images are not trivially empty, and the comparison sees a small change. */
static void test_reference_sane(void **state)
{
    (void)state;
    for (size_t c = 0; c < NCASES; c++) {
        const image_out *io = &ref_images[c];
        int want_u8 = (cases[c].mode & CVR_FB_U8) != 0, want_f32 = (cases[c].mode & CVR_FB_F32) != 0;
        assert_int_equal(io->u8 != NULL, want_u8);
        assert_int_equal(io->f32 != NULL, want_f32);
        size_t lit = lit_pixels(io);
        if (lit < NPIX / 10) fail_msg("%s: only %zu of %zu pixels differ from the background", cases[c].name, lit, NPIX);
    }
    size_t lit = 0;
    for (size_t p = 0; p < (size_t)OW * OH; p++) lit += ref_oracle.f32[4 * p] != 0.0f;
    assert_true(lit > (size_t)OW * OH / 10);
    assert_int_equal(ref_oracle_stats.lost, 0);
    /* a different intensity changes the bytes: the memcmp checks are not vacuous */
    cvr_grid *g = NULL;
    cvr_tf *tf = NULL;
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    cvr_renderer *r = NULL;
    cvr_camera cam;
    double smin, smax;
    assert_int_equal(cvr_grid_synthetic(NULL, grid_specs[cases[0].grid], &g), CVR_OK);
    assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    assert_int_equal(fit_camera(NULL, g, W, H, cases[0].az, cases[0].el, cases[0].fov, &cam), 0);
    assert_int_equal(cvr_fb_create(NULL, W, H, CVR_FB_U8, &fb), CVR_OK);
    assert_int_equal(cvr_raster_create(NULL, fb, &ra), CVR_OK);
    assert_int_equal(cvr_raster_threads(ra, 1), CVR_OK);
    assert_int_equal(cvr_renderer_create(NULL, g, cases[0].method, &r), CVR_OK);
    assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    o.method = cases[0].method;
    o.variant = cases[0].variant;
    cvr_fb_clear(fb, 0, 0, 0, 1);
    assert_int_equal(cvr_renderer_draw(r, tf, &o, ra, NULL), CVR_OK);
    assert_int_equal(first_diff(cvr_fb_u8(fb), ref_images[0].u8, NPIX * 4), -1); /* same again */
    o.intensity = 0.75;
    cvr_fb_clear(fb, 0, 0, 0, 1);
    assert_int_equal(cvr_renderer_draw(r, tf, &o, ra, NULL), CVR_OK);
    assert_true(first_diff(cvr_fb_u8(fb), ref_images[0].u8, NPIX * 4) >= 0);
    cvr_renderer_destroy(r);
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
}

/* ---- the workers ---- */

static void run_threads(cvr_grid *const *shared_grids, const cvr_tf *const *shared_tfs, int oracle, int oracle_only)
{
    worker w[NTHREADS];
    pthread_t th[NTHREADS];
    pthread_barrier_t start;
    assert_int_equal(pthread_barrier_init(&start, NULL, NTHREADS), 0);
    for (int t = 0; t < NTHREADS; t++) {
        memset(&w[t], 0, sizeof w[t]);
        w[t].id = t;
        /* mixed pools: thread 0 alone, 1 with a 2-thread raster pool, 2 with 2 structure threads, 3 both */
        w[t].raster_threads = (t & 1) ? 2 : 1;
        w[t].renderer_threads = (t & 2) ? 2 : 1;
        w[t].oracle_threads = (t & 1) ? 2 : 1;
        w[t].shared_grids = shared_grids;
        w[t].shared_tfs = shared_tfs;
        w[t].ref = ref_images;
        if (oracle) {
            w[t].oracle_ref = &ref_oracle;
            w[t].oracle_ref_stats = &ref_oracle_stats;
        }
        w[t].oracle_only = oracle_only;
        w[t].start = &start;
    }
    int started = 0;
    for (; started < NTHREADS; started++)
        if (pthread_create(&th[started], NULL, run_worker, &w[started]) != 0) break;
    /* a thread that could not start would leave the others at the barrier: none is expected */
    assert_int_equal(started, NTHREADS);
    for (int t = 0; t < started; t++) pthread_join(th[t], NULL);
    pthread_barrier_destroy(&start);
    int per_thread = ROUNDS * ((oracle_only ? 0 : (int)NCASES) + (oracle ? 1 : 0));
    for (int t = 0; t < NTHREADS; t++) {
        if (w[t].failures) fail_msg("thread %d: %d failure(s), first: %s", t, w[t].failures, w[t].first);
        assert_int_equal(w[t].renders, per_thread);
        assert_int_equal(w[t].matches, per_thread);
    }
}

/* Variant A: every thread its own context, grids, transfer functions, renderers, rasters and
 * framebuffers; and the oracle, its own grid too. */
static void test_own_handles(void **state)
{
    (void)state;
    run_threads(NULL, NULL, 1, 0);
}

/* Variant B: one set of grids and transfer functions, built here and shared read-only. */
static void test_shared_grid_and_tf(void **state)
{
    (void)state;
    cvr_grid *g[NGRIDS];
    cvr_tf *tf[NGRIDS];
    for (int k = 0; k < NGRIDS; k++) {
        double smin, smax;
        assert_int_equal(cvr_grid_synthetic(NULL, grid_specs[k], &g[k]), CVR_OK);
        assert_int_equal(cvr_tf_create_default(NULL, &tf[k]), CVR_OK);
        cvr_grid_scalar_range(g[k], &smin, &smax);
        cvr_tf_set_range(tf[k], smin, smax);
    }
    const cvr_tf *ctf[NGRIDS] = {tf[0], tf[1]};
    run_threads(g, ctf, 1, 0);
    for (int k = 0; k < NGRIDS; k++) {
        cvr_tf_destroy(tf[k]);
        cvr_grid_destroy(g[k]);
    }
}

/* The oracle alone from 4 threads at once (own grids), 1 or 2 row threads each. */
static void test_oracle_threads(void **state)
{
    (void)state;
    run_threads(NULL, NULL, 1, 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_reference_sane),
        cmocka_unit_test(test_own_handles),
        cmocka_unit_test(test_shared_grid_and_tf),
        cmocka_unit_test(test_oracle_threads),
    };
    return cmocka_run_group_tests(tests, setup_reference, teardown_reference);
}
