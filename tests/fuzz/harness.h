/* harness.h — shared helpers of the libFuzzer harnesses in tests/fuzz/ (issue 13).
 *
 * Each harness tests/fuzz/fuzz_NAME.c uses the public API only (#include "cvr.h") and defines
 *     int cvr_fuzz_NAME(const uint8_t *data, size_t size);
 * which runs one input and checks the library's contract, calling abort() (through FZ_CHECK) on
 * a violation: a harness may abort, the library may not. Unless CVR_FUZZ_NO_MAIN is defined it
 * also defines LLVMFuzzerTestOneInput calling it, so the same file is a libFuzzer target
 * (make fuzz, tools/fuzz.sh) and, included by tests/test_crashers.c with CVR_FUZZ_NO_MAIN, a
 * plain function the cmocka suite replays the committed corpora and crashers through.
 *
 * The contract every harness checks (README "Library conventions", cvr/status.h):
 *   failure  the status is a valid code other than CVR_OK, the context's message is not empty
 *            and cvr_ctx_last_status() is that code; no half-made output (pointers stay NULL,
 *            images zeroed);
 *   success  the output's invariants as the API states them (sizes as asked and within the
 *            context's limits, counts consistent, values finite where promised).
 * Every harness runs with the small limits of fz_ctx(), so that an input cannot make the library
 * allocate or compute much (the limits of cvr/limits.h). */
#ifndef CVR_FUZZ_HARNESS_H
#define CVR_FUZZ_HARNESS_H

#include "cvr.h"
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The limits every harness sets (small, so that one input runs in milliseconds). */
#define FZ_MAX_PIXELS ((uint64_t)1 << 16)
#define FZ_MAX_POINTS ((uint64_t)1 << 14)
#define FZ_MAX_FILE_BYTES ((uint64_t)1 << 20)
#define FZ_MAX_PRIMITIVES ((uint64_t)1 << 12)
#define FZ_MAX_VIEW_BYTES ((uint64_t)1 << 24)

/* A contract violation: say what and where, then abort (libFuzzer records the input). */
static inline void fz_fail(const char *file, int line, const char *what, const char *cond, const char *known)
{
    fprintf(stderr, "cvr fuzz: contract violated at %s:%d: %s (%s)%s%s%s\n", file, line, what, cond,
            known ? " [known finding " : "", known ? known : "", known ? "]" : "");
    abort();
}
#define FZ_CHECK(cond, what)                                        \
    do {                                                            \
        if (!(cond)) fz_fail(__FILE__, __LINE__, what, #cond, NULL); \
    } while (0)

/* Known findings. A check tied to a finding that is reported but not fixed yet carries its id;
 * listing the id in the environment variable CVR_FUZZ_KNOWN (comma- or space-separated) lets
 * that check pass, so the fuzzer can go on past an open bug. By default every check is on.
 *   limits    an output beyond the context's limits (cvr/limits.h)
 *   arr-hull  (fixed) an arrangement hull visiting a vertex twice; kept as an id so the check
 *             stays tagged; its inputs are in tests/fuzz/crashers/arrangement/
 * Findings without a check of their own (libFuzzer's malloc limit, a sanitizer report) have
 * their inputs in tests/fuzz/findings/ (README there). */
static inline int fz_known(const char *id)
{
    const char *k = getenv("CVR_FUZZ_KNOWN");
    size_t n = strlen(id);
    for (const char *p = k; p && (p = strstr(p, id)) != NULL; p += n) {
        int starts = p == k || p[-1] == ',' || p[-1] == ' ';
        int ends = p[n] == '\0' || p[n] == ',' || p[n] == ' ';
        if (starts && ends) return 1;
    }
    return 0;
}
#define FZ_CHECK_KNOWN(id, cond, what)                                          \
    do {                                                                        \
        if (!(cond) && !fz_known(id)) fz_fail(__FILE__, __LINE__, what, #cond, id); \
    } while (0)
#define FZ_LIMIT(cond, what) FZ_CHECK_KNOWN("limits", cond, what)

/* ---- reading the fuzzed bytes: a cursor that yields zeros past the end ---- */
typedef struct fz_in {
    const uint8_t *p;
    size_t n;
} fz_in;

static inline fz_in fz_make(const uint8_t *data, size_t size)
{
    fz_in f;
    f.p = data;
    f.n = data ? size : 0;
    return f;
}

static inline uint8_t fz_u8(fz_in *f)
{
    if (f->n == 0) return 0;
    f->n--;
    return *f->p++;
}

static inline uint16_t fz_u16(fz_in *f)
{
    uint16_t a = fz_u8(f);
    return (uint16_t)(a | (uint16_t)fz_u8(f) << 8);
}

static inline uint32_t fz_u32(fz_in *f)
{
    uint32_t a = fz_u16(f);
    return a | (uint32_t)fz_u16(f) << 16;
}

/* Raw IEEE bits (any value: NaN, infinities, subnormals). */
static inline double fz_f64_raw(fz_in *f)
{
    uint64_t b = fz_u32(f);
    b |= (uint64_t)fz_u32(f) << 32;
    double d;
    memcpy(&d, &b, sizeof d);
    return d;
}

static inline float fz_f32_raw(fz_in *f)
{
    uint32_t b = fz_u32(f);
    float v;
    memcpy(&v, &b, sizeof v);
    return v;
}

/* An integer in lo..hi (inclusive) from one byte. */
static inline int fz_int(fz_in *f, int lo, int hi) { return lo + (int)(fz_u8(f) % (unsigned)(hi - lo + 1)); }

/* A number in [lo, hi] from two bytes, evenly spaced (65536 steps). */
static inline double fz_range(fz_in *f, double lo, double hi) { return lo + (hi - lo) * (fz_u16(f) / 65535.0); }

/* Mostly a sane value in [lo, hi]; 1 in 16 a raw double (NaN, inf, huge, negative, ...), so that
 * the argument checks are fuzzed too. */
static inline double fz_param(fz_in *f, double lo, double hi)
{
    uint8_t sel = fz_u8(f);
    if ((sel & 15) == 15) return fz_f64_raw(f);
    return fz_range(f, lo, hi);
}

/* ---- the context and the failure contract ---- */

/* A context with the harnesses' small limits, max_pixels as given (aborts when that fails: not a
 * library input). */
static inline cvr_ctx *fz_ctx_pixels(uint64_t max_pixels)
{
    cvr_ctx *ctx = NULL;
    FZ_CHECK(cvr_ctx_create(&ctx) == CVR_OK && ctx, "cvr_ctx_create");
    cvr_limits l;
    memset(&l, 0, sizeof l);
    l.max_pixels = max_pixels;
    l.max_points = FZ_MAX_POINTS;
    l.max_file_bytes = FZ_MAX_FILE_BYTES;
    l.max_primitives = FZ_MAX_PRIMITIVES;
    l.max_view_bytes = FZ_MAX_VIEW_BYTES;
    FZ_CHECK(cvr_ctx_set_limits(ctx, &l) == CVR_OK, "cvr_ctx_set_limits");
    cvr_limits back;
    cvr_ctx_get_limits(ctx, &back);
    FZ_CHECK(back.max_pixels == max_pixels && back.max_points == FZ_MAX_POINTS, "cvr_ctx_get_limits");
    return ctx;
}

static inline cvr_ctx *fz_ctx(void) { return fz_ctx_pixels(FZ_MAX_PIXELS); }

/* CVR_FUZZ_VERBOSE=1 in the environment: fz_status prints every call's status (to see which
 * paths an input reaches; libFuzzer runs an input given as a file argument once). */
static inline int fz_verbose(void)
{
    static int verbose = -1;
    if (verbose < 0) {
        const char *e = getenv("CVR_FUZZ_VERBOSE");
        verbose = e && e[0] && strcmp(e, "0") != 0;
    }
    return verbose;
}

/* Check a call's status against the contract. Returns 1 for CVR_OK, 0 for a (well-formed)
 * failure; aborts when the status is not a valid code, or a failure left no message or a
 * different last status. Call cvr_ctx_clear(ctx) before the call so an old message cannot pass. */
static inline int fz_status(cvr_ctx *ctx, cvr_status st, const char *call)
{
    if ((int)st < 0 || st >= CVR_STATUS_COUNT) {
        fprintf(stderr, "cvr fuzz: %s returned %d, not a cvr_status\n", call, (int)st);
        abort();
    }
    if (fz_verbose()) fprintf(stderr, "cvr fuzz: %s: %s %s\n", call, cvr_status_str(st), st ? cvr_ctx_errmsg(ctx) : "");
    if (st == CVR_OK) return 1;
    const char *msg = cvr_ctx_errmsg(ctx);
    if (!msg || !msg[0]) {
        fprintf(stderr, "cvr fuzz: %s failed with %s and left no message\n", call, cvr_status_str(st));
        abort();
    }
    if (cvr_ctx_last_status(ctx) != st) {
        fprintf(stderr, "cvr fuzz: %s returned %s but cvr_ctx_last_status is %s (message: %s)\n", call,
                cvr_status_str(st), cvr_status_str(cvr_ctx_last_status(ctx)), msg);
        abort();
    }
    return 0;
}

/* An image as a failed call must leave it: zeroed, no buffers. */
static inline void fz_check_image_zeroed(const cvr_image *img, const char *call)
{
    if (img->u8 || img->f32 || img->width || img->height) {
        fprintf(stderr, "cvr fuzz: %s failed but left an image %dx%d u8=%p f32=%p\n", call, img->width, img->height,
                (const void *)img->u8, (const void *)img->f32);
        abort();
    }
}

/* A successfully made image: its type's buffer present, the other absent, its size in bounds and
 * within the context's pixel limit. Every byte is read (so that ASan sees a short buffer);
 * f32 values must be finite when `finite` is set. */
static inline void fz_check_image(const cvr_image *img, int finite, const char *call)
{
    FZ_CHECK(img->width >= 1 && img->height >= 1, call);
    FZ_CHECK(img->width <= CVR_IMAGE_MAX_DIM && img->height <= CVR_IMAGE_MAX_DIM, call);
    size_t n = (size_t)img->width * (size_t)img->height;
    FZ_CHECK(n <= CVR_IMAGE_MAX_PIXELS, call);
    FZ_LIMIT(n <= FZ_MAX_PIXELS, call);
    if (img->type == CVR_PIXEL_U8) {
        FZ_CHECK(img->u8 != NULL && img->f32 == NULL, call);
        unsigned sum = 0;
        for (size_t i = 0; i < 4 * n; i++) sum += img->u8[i];
        FZ_CHECK(sum <= 255u * 4u * n, call);
    } else {
        FZ_CHECK(img->type == CVR_PIXEL_F32, call);
        FZ_CHECK(img->f32 != NULL && img->u8 == NULL, call);
        size_t bad = 0;
        for (size_t i = 0; i < 4 * n; i++) bad += !isfinite(img->f32[i]);
        if (finite) FZ_CHECK(bad == 0, call);
    }
}

/* A NUL-terminated copy of the input (text APIs), or NULL when out of memory (not an input). */
static inline char *fz_text(const uint8_t *data, size_t size)
{
    char *t = (char *)malloc(size + 1);
    FZ_CHECK(t != NULL, "malloc");
    if (size) memcpy(t, data, size);
    t[size] = '\0';
    return t;
}

/* ---- tiny grids and views shared by fuzz_render.c and fuzz_oracle.c ---- */

/* Fuzzed grid: dims 2..4 each, a perturbed lattice (or raw float coordinates), fuzzed scalars.
 * Returns the grid (finalized) or NULL when the library rejected it (checked as a failure). */
static inline cvr_grid *fz_grid(cvr_ctx *ctx, fz_in *f)
{
    uint8_t shape = fz_u8(f);
    int ni = 2 + (shape & 3) % 3, nj = 2 + (shape >> 2 & 3) % 3, nk = 2 + (shape >> 4 & 3) % 3;
    int raw = (shape >> 6) == 3;     /* raw float coordinates: NaN, inf, huge */
    int rawscalar = (shape >> 6) == 2 && (fz_u8(f) & 1);
    cvr_grid *g = NULL;
    cvr_ctx_clear(ctx);
    cvr_status st = cvr_grid_create(ctx, ni, nj, nk, &g);
    if (!fz_status(ctx, st, "cvr_grid_create")) {
        FZ_CHECK(g == NULL, "cvr_grid_create failed but gave a grid");
        return NULL;
    }
    FZ_CHECK(g != NULL, "cvr_grid_create succeeded without a grid");
    int a, b, c;
    cvr_grid_dims(g, &a, &b, &c);
    FZ_CHECK(a == ni && b == nj && c == nk, "cvr_grid_dims differ from those asked");
    size_t np = cvr_grid_num_points(g);
    FZ_CHECK(np == (size_t)ni * nj * nk, "cvr_grid_num_points != ni*nj*nk");
    FZ_CHECK(cvr_grid_num_cells(g) == (size_t)(ni - 1) * (nj - 1) * (nk - 1), "cvr_grid_num_cells");
    double *xyz = cvr_grid_xyz(g);
    double *sc = cvr_grid_scalar(g);
    double step = 0.05 + (fz_u8(f) & 7) * 0.25; /* perturbation scale (fraction of a cell) */
    for (int k = 0; k < nk; k++)
        for (int j = 0; j < nj; j++)
            for (int i = 0; i < ni; i++) {
                size_t p = (size_t)i + (size_t)ni * ((size_t)j + (size_t)nj * (size_t)k);
                if (raw) {
                    for (int d = 0; d < 3; d++) xyz[3 * p + d] = fz_f32_raw(f);
                } else {
                    int ijk[3] = {i, j, k};
                    for (int d = 0; d < 3; d++) xyz[3 * p + d] = ijk[d] + step * ((int8_t)fz_u8(f) / 128.0);
                }
                sc[p] = rawscalar ? fz_f32_raw(f) : fz_u8(f) / 255.0;
            }
    if (fz_u8(f) == 0xff) { /* sometimes IBLANK holes */
        int32_t *ib = NULL;
        cvr_ctx_clear(ctx);
        st = cvr_grid_enable_iblank(ctx, g, &ib);
        if (fz_status(ctx, st, "cvr_grid_enable_iblank")) {
            FZ_CHECK(ib != NULL, "cvr_grid_enable_iblank gave no array");
            for (size_t p = 0; p < np; p++) ib[p] = (fz_u8(f) & 3) != 0;
        }
    }
    cvr_ctx_clear(ctx);
    st = cvr_grid_finalize(ctx, g);
    int finite = 1;
    for (size_t p = 0; p < 3 * np; p++) finite &= isfinite(xyz[p]) != 0;
    for (size_t p = 0; p < np; p++) finite &= isfinite(sc[p]) != 0;
    if (!fz_status(ctx, st, "cvr_grid_finalize")) {
        FZ_CHECK(!cvr_grid_is_finalized(g), "cvr_grid_finalize failed but the grid says finalized");
        cvr_grid_destroy(g);
        return NULL;
    }
    FZ_CHECK(finite, "cvr_grid_finalize accepted non-finite values");
    FZ_CHECK(cvr_grid_is_finalized(g), "cvr_grid_finalize succeeded but the grid is not finalized");
    double smin, smax, lo[3], hi[3];
    cvr_grid_scalar_range(g, &smin, &smax);
    FZ_CHECK(isfinite(smin) && isfinite(smax) && smin <= smax, "cvr_grid_scalar_range");
    cvr_grid_bounds(g, lo, hi);
    for (int d = 0; d < 3; d++) FZ_CHECK(isfinite(lo[d]) && isfinite(hi[d]) && lo[d] <= hi[d], "cvr_grid_bounds");
    return g;
}

/* Fuzzed transfer function: 1..4 points, normalized or absolute, bound to the grid's range.
 * NULL when the library rejected the points (checked as a failure). */
static inline cvr_tf *fz_tf(cvr_ctx *ctx, fz_in *f, const cvr_grid *g)
{
    uint8_t sel = fz_u8(f);
    cvr_tf *tf = NULL;
    cvr_status st;
    cvr_ctx_clear(ctx);
    if ((sel & 7) == 0) {
        st = cvr_tf_create_default(ctx, &tf);
    } else {
        cvr_tf_point pts[4];
        size_t n = 1 + (sel >> 3 & 3);
        int normalized = (sel & 0x20) != 0;
        for (size_t i = 0; i < n; i++) {
            pts[i].s = normalized ? fz_range(f, -0.25, 1.25) : fz_range(f, -0.5, 1.5);
            pts[i].r = fz_u8(f) / 255.0;
            pts[i].g = fz_u8(f) / 255.0;
            pts[i].b = fz_u8(f) / 255.0;
            pts[i].opacity = (sel & 0x40) ? fz_param(f, 0.0, 8.0) : fz_u8(f) / 32.0;
        }
        st = cvr_tf_create(ctx, pts, n, normalized, &tf);
    }
    if (!fz_status(ctx, st, "cvr_tf_create")) {
        FZ_CHECK(tf == NULL, "cvr_tf_create failed but gave a function");
        return NULL;
    }
    FZ_CHECK(tf != NULL && cvr_tf_num_points(tf) >= 1, "cvr_tf_create");
    double smin, smax;
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    return tf;
}

/* Fuzzed view parameters for a tiny image (1..max_side square-ish), mostly sane angles. */
static inline cvr_view_params fz_view(fz_in *f, int max_side)
{
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = fz_int(f, 1, max_side);
    vp.height = fz_int(f, 1, max_side);
    vp.azimuth = fz_param(f, -360.0, 360.0);
    vp.elevation = fz_param(f, -90.0, 90.0);
    vp.roll = fz_param(f, -180.0, 180.0);
    vp.zoom = fz_param(f, 0.25, 4.0);
    uint8_t p = fz_u8(f);
    vp.fov = (p & 1) ? fz_param(f, 1.0, 169.0) : 0.0;
    /* issue 15: a placed camera (V7) one time in four, its eye anywhere in and around the small
     * fuzzed grids (inside them included), now and then a degenerate one (fov 0, eye on look-at,
     * up parallel to the view, non-finite values through fz_param's raw doubles) */
    if ((p & 6) == 6) {
        vp.placed = 1;
        for (int k = 0; k < 3; k++) vp.eye[k] = fz_param(f, -2.0, 5.0);
        for (int k = 0; k < 3; k++) vp.look_at[k] = (p & 16) && (p & 64) ? vp.eye[k] : fz_param(f, -2.0, 5.0);
        if (p & 32)
            for (int k = 0; k < 3; k++) vp.up[k] = fz_param(f, -1.0, 1.0);
    }
    return vp;
}

#endif
