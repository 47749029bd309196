/* test_limits.c — the resource limits of cvr/limits.h, each at its edge: exactly at the limit
 * succeeds, one over fails with CVR_ERR_LIMIT and a message naming the limit and the value asked
 * (and the file or scene line where there is one). max_pixels: framebuffers, images, PNG and EXR
 * headers, scene `size`, the oracle's image; max_points: cvr_grid_create, synthetic specs, PLOT3D
 * headers (each grid and the file's total); max_file_bytes: PLOT3D, transfer functions, scenes,
 * images, from files, pipes and memory; max_primitives: scene primitives; max_view_bytes: the
 * method instance, the incoherent arenas (serial, threaded, grown in worker threads), the
 * oracle's structures. Also the defaults, the NASA files under them, a 16384 x 16384 scene
 * refused before allocating, and the CLI options of every subcommand. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include "cvr.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

/* ---- helpers ---- */

enum { PIX, PTS, FILEB, PRIM, VIEWB };

/* A context whose limit `which` is v (the others the defaults). */
static cvr_ctx *ctx_lim(int which, uint64_t v)
{
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_limits l = {0, 0, 0, 0, 0};
    uint64_t *f[] = {&l.max_pixels, &l.max_points, &l.max_file_bytes, &l.max_primitives, &l.max_view_bytes};
    *f[which] = v;
    assert_int_equal(cvr_ctx_set_limits(ctx, &l), CVR_OK);
    return ctx;
}

static void set_lim(cvr_ctx *ctx, int which, uint64_t v)
{
    cvr_limits l = {0, 0, 0, 0, 0};
    uint64_t *f[] = {&l.max_pixels, &l.max_points, &l.max_file_bytes, &l.max_primitives, &l.max_view_bytes};
    *f[which] = v;
    assert_int_equal(cvr_ctx_set_limits(ctx, &l), CVR_OK);
}

static const char *const lim_name[] = {"max_pixels", "max_points", "max_file_bytes", "max_primitives", "max_view_bytes"};

/* s is CVR_ERR_LIMIT, recorded in ctx, with "WHERE: limit NAME: ASKED asked, ALLOWED allowed" */
static void expect_limit(cvr_ctx *ctx, cvr_status s, int which, uint64_t asked, uint64_t allowed, const char *where)
{
    if (s != CVR_ERR_LIMIT) print_message("status %s, message '%s'\n", cvr_status_str(s), cvr_ctx_errmsg(ctx));
    assert_int_equal(s, CVR_ERR_LIMIT);
    assert_int_equal(cvr_ctx_last_status(ctx), CVR_ERR_LIMIT);
    char want[256];
    snprintf(want, sizeof want, "limit %s: %llu asked, %llu allowed (cvr_ctx_set_limits)", lim_name[which],
             (unsigned long long)asked, (unsigned long long)allowed);
    const char *msg = cvr_ctx_errmsg(ctx);
    if (!strstr(msg, want) || (where && !strstr(msg, where)))
        print_message("message '%s', expected '%s' and '%s'\n", msg, want, where ? where : "");
    assert_non_null(strstr(msg, want));
    if (where) assert_non_null(strstr(msg, where));
}

/* The value asked in the ctx's CVR_ERR_LIMIT message for limit `which`. */
static uint64_t asked_of(cvr_ctx *ctx, int which)
{
    char key[64];
    snprintf(key, sizeof key, "limit %s: ", lim_name[which]);
    const char *p = strstr(cvr_ctx_errmsg(ctx), key);
    assert_non_null(p);
    unsigned long long v = 0;
    assert_int_equal(sscanf(p + strlen(key), "%llu asked", &v), 1);
    return (uint64_t)v;
}

/* The smallest limit `which` under which run() succeeds: start at 1 and move to the value each
 * failure asked for (always larger) until it passes; then one below it fails asking for it. */
typedef cvr_status (*run_fn)(cvr_ctx *ctx, void *arg);
static uint64_t find_edge(cvr_ctx *ctx, int which, run_fn run, void *arg)
{
    uint64_t lim = 1;
    for (int guard = 0; guard < 100000; guard++) {
        set_lim(ctx, which, lim);
        cvr_status s = run(ctx, arg);
        if (s == CVR_OK) break;
        assert_int_equal(s, CVR_ERR_LIMIT);
        uint64_t a = asked_of(ctx, which);
        assert_true(a > lim);
        lim = a;
    }
    assert_true(lim > 1);
    set_lim(ctx, which, lim - 1);
    expect_limit(ctx, run(ctx, arg), which, lim, lim - 1, NULL);
    set_lim(ctx, which, lim);
    assert_int_equal(run(ctx, arg), CVR_OK);
    return lim;
}

static const char *tmp(const char *name)
{
    static char buf[4][512];
    static int slot;
    slot = (slot + 1) % 4;
    snprintf(buf[slot], sizeof buf[slot], "%s/%s", tu_tmpdir(), name);
    return buf[slot];
}

static uint64_t file_size(const char *path)
{
    struct stat sb;
    assert_int_equal(stat(path, &sb), 0);
    return (uint64_t)sb.st_size;
}

static void write_text(const char *path, const char *text)
{
    assert_int_equal(tu_write_file(path, text, strlen(text)), 0);
}

/* ---- defaults ---- */

static void assert_defaults(const cvr_limits *l)
{
    const cvr_limits d = CVR_LIMITS_INIT;
    assert_true(l->max_pixels == d.max_pixels && l->max_points == d.max_points && l->max_file_bytes == d.max_file_bytes &&
                l->max_primitives == d.max_primitives && l->max_view_bytes == d.max_view_bytes);
    assert_true(d.max_pixels == CVR_LIMIT_DEFAULT_PIXELS && d.max_points == CVR_LIMIT_DEFAULT_POINTS &&
                d.max_file_bytes == CVR_LIMIT_DEFAULT_FILE_BYTES && d.max_primitives == CVR_LIMIT_DEFAULT_PRIMITIVES &&
                d.max_view_bytes == CVR_LIMIT_DEFAULT_VIEW_BYTES);
}

static void test_defaults(void **state)
{
    (void)state;
    cvr_limits l;
    memset(&l, 0xff, sizeof l);
    cvr_ctx_get_limits(NULL, &l);
    assert_defaults(&l);
    cvr_ctx_get_limits(NULL, NULL); /* never fails */
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    memset(&l, 0xff, sizeof l);
    cvr_ctx_get_limits(ctx, &l);
    assert_defaults(&l);
    /* set and get back; 0 fields are the defaults */
    cvr_limits s = {1, 2, 3, 4, 5};
    assert_int_equal(cvr_ctx_set_limits(ctx, &s), CVR_OK);
    cvr_ctx_get_limits(ctx, &l);
    assert_true(l.max_pixels == 1 && l.max_points == 2 && l.max_file_bytes == 3 && l.max_primitives == 4 &&
                l.max_view_bytes == 5);
    cvr_limits z = {0, 0, 0, 0, 0};
    assert_int_equal(cvr_ctx_set_limits(ctx, &z), CVR_OK);
    cvr_ctx_get_limits(ctx, &l);
    assert_defaults(&l);
    cvr_limits half = {0, 7, 0, 0, 0};
    assert_int_equal(cvr_ctx_set_limits(ctx, &half), CVR_OK);
    cvr_ctx_get_limits(ctx, &l);
    assert_true(l.max_points == 7 && l.max_pixels == CVR_LIMIT_DEFAULT_PIXELS &&
                l.max_view_bytes == CVR_LIMIT_DEFAULT_VIEW_BYTES);
    /* NULL arguments */
    assert_int_equal(cvr_ctx_set_limits(ctx, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_ctx_last_status(ctx), CVR_ERR_ARG);
    assert_int_equal(cvr_ctx_set_limits(NULL, &z), CVR_ERR_ARG);
    assert_int_equal(cvr_ctx_set_limits(NULL, NULL), CVR_ERR_ARG);
    cvr_ctx_get_limits(ctx, &l); /* a failed set changes nothing */
    assert_int_equal(l.max_points, 7);
    assert_string_equal(cvr_status_str(CVR_ERR_LIMIT), "CVR_ERR_LIMIT");
    cvr_ctx_destroy(ctx);
}

/* ---- max_pixels ---- */

static void test_pixels_framebuffer_image(void **state)
{
    (void)state;
    cvr_ctx *ctx = ctx_lim(PIX, 63);
    cvr_fb *fb = NULL;
    assert_int_equal(cvr_fb_create(ctx, 7, 9, CVR_FB_BOTH, &fb), CVR_OK);
    cvr_fb_destroy(fb);
    expect_limit(ctx, cvr_fb_create(ctx, 8, 8, CVR_FB_U8, &fb), PIX, 64, 63, "framebuffer");
    assert_null(fb);
    cvr_image img;
    assert_int_equal(cvr_image_alloc(ctx, &img, 9, 7, CVR_PIXEL_F32), CVR_OK);
    cvr_image_free(&img);
    expect_limit(ctx, cvr_image_alloc(ctx, &img, 64, 1, CVR_PIXEL_U8), PIX, 64, 63, "image");
    assert_null(img.u8);
    assert_null(img.f32);
    /* the hard caps stay first: a framebuffer beyond 16384 per side is CVR_ERR_DIMS */
    assert_int_equal(cvr_fb_create(ctx, 16385, 1, CVR_FB_U8, &fb), CVR_ERR_DIMS);
    cvr_ctx_destroy(ctx);
}

static void test_pixels_png_exr(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_image img;
    assert_int_equal(cvr_image_alloc(ctx, &img, 10, 12, CVR_PIXEL_U8), CVR_OK);
    for (size_t i = 0; i < 10 * 12 * 4; i++) img.u8[i] = (uint8_t)(i * 7);
    unsigned char *png = NULL, *exr = NULL;
    size_t npng = 0, nexr = 0;
    assert_int_equal(cvr_image_encode_png(ctx, &img, 4, &png, &npng), CVR_OK);
    assert_int_equal(cvr_image_encode_exr(ctx, &img, 0, &exr, &nexr), CVR_OK);
    const char *ppng = tmp("lim.png"), *pexr = tmp("lim.exr");
    assert_int_equal(tu_write_file(ppng, png, npng), 0);
    assert_int_equal(tu_write_file(pexr, exr, nexr), 0);
    cvr_image out;
    set_lim(ctx, PIX, 120);
    assert_int_equal(cvr_image_read_mem(ctx, png, npng, "a.png", &out), CVR_OK);
    assert_memory_equal(out.u8, img.u8, 10 * 12 * 4);
    cvr_image_free(&out);
    assert_int_equal(cvr_image_read(ctx, pexr, &out), CVR_OK);
    cvr_image_free(&out);
    set_lim(ctx, PIX, 119);
    /* the header's width x height, before decoding: the decoder's name in the message */
    expect_limit(ctx, cvr_image_read_mem(ctx, png, npng, "a.png", &out), PIX, 120, 119, "a.png: limit");
    assert_null(out.u8);
    expect_limit(ctx, cvr_image_read_mem(ctx, exr, nexr, "b.exr", &out), PIX, 120, 119, "b.exr: limit");
    assert_null(out.f32);
    expect_limit(ctx, cvr_image_read(ctx, ppng, &out), PIX, 120, 119, ppng);
    expect_limit(ctx, cvr_image_read(ctx, pexr, &out), PIX, 120, 119, pexr);
    free(png);
    free(exr);
    cvr_image_free(&img);
    cvr_ctx_destroy(ctx);
}

static void test_pixels_scene_size(void **state)
{
    (void)state;
    cvr_ctx *ctx = ctx_lim(PIX, 100);
    cvr_fb *fb = NULL;
    assert_int_equal(cvr_raster_script_run(ctx, "size 10 10\nclear 1 0 0 1\n", "s.txt", CVR_FB_U8, 1, &fb, NULL), CVR_OK);
    int w, h;
    cvr_fb_size(fb, &w, &h);
    assert_true(w == 10 && h == 10);
    cvr_fb_destroy(fb);
    fb = NULL;
    expect_limit(ctx, cvr_raster_script_run(ctx, "# big\nsize 101 1\n", "s.txt", CVR_FB_U8, 1, &fb, NULL), PIX, 101, 100,
                 "s.txt:2: limit");
    assert_null(fb);
    /* no size line: the default 256 x 256 framebuffer */
    set_lim(ctx, PIX, 65535);
    expect_limit(ctx, cvr_raster_script_run(ctx, "clear 0 0 0 1\n", "s.txt", CVR_FB_U8, 1, &fb, NULL), PIX, 65536, 65535,
                 "framebuffer");
    set_lim(ctx, PIX, 65536);
    assert_int_equal(cvr_raster_script_run(ctx, "clear 0 0 0 1\n", "s.txt", CVR_FB_U8, 1, &fb, NULL), CVR_OK);
    cvr_fb_destroy(fb);
    cvr_ctx_destroy(ctx);
}

/* By default a 16384 x 16384 scene (1 GiB of u8, 4 GiB of float) is refused at its `size`
 * line, before the framebuffer is allocated. */
static void test_pixels_huge_scene_default(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_fb *fb = NULL;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    cvr_status s = cvr_raster_script_run(ctx, "size 16384 16384\ntri 0 0 1 1 1 1 9 0 1 1 1 1 0 9 1 1 1 1\n", "huge.txt",
                                         CVR_FB_BOTH, 0, &fb, NULL);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    expect_limit(ctx, s, PIX, (uint64_t)16384 * 16384, CVR_LIMIT_DEFAULT_PIXELS, "huge.txt:1: limit");
    assert_null(fb);
    double dt = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    assert_true(dt < 2.0);
    /* the same for a framebuffer asked for directly */
    expect_limit(ctx, cvr_fb_create(ctx, 16384, 16384, CVR_FB_BOTH, &fb), PIX, (uint64_t)16384 * 16384,
                 CVR_LIMIT_DEFAULT_PIXELS, "framebuffer");
    cvr_ctx_destroy(ctx);
}

/* ---- a small oracle scene ---- */

typedef struct oracle_scene {
    cvr_grid *g;
    cvr_tf *tf;
    cvr_camera cam;
    cvr_raycaster *rc;
} oracle_scene;

static void oracle_open(oracle_scene *o, const char *spec, int w, int h)
{
    memset(o, 0, sizeof *o);
    assert_int_equal(cvr_grid_synthetic(NULL, spec, &o->g), CVR_OK);
    assert_int_equal(cvr_tf_create_default(NULL, &o->tf), CVR_OK);
    double lo[3], hi[3], smin, smax;
    cvr_grid_bounds(o->g, lo, hi);
    cvr_grid_scalar_range(o->g, &smin, &smax);
    cvr_tf_set_range(o->tf, smin, smax);
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = w;
    vp.height = h;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &o->cam), CVR_OK);
}

static void oracle_close(oracle_scene *o)
{
    cvr_raycaster_destroy(o->rc);
    cvr_tf_destroy(o->tf);
    cvr_grid_destroy(o->g);
}

static cvr_status run_raycast(cvr_ctx *ctx, void *arg)
{
    oracle_scene *o = arg;
    cvr_raycast_opts ro = CVR_RAYCAST_OPTS_INIT;
    ro.threads = 2;
    cvr_image img;
    memset(&img, 0, sizeof img);
    cvr_status s = cvr_raycaster_render(ctx, o->rc, o->tf, &o->cam, &ro, &img, NULL);
    cvr_image_free(&img);
    return s;
}

static cvr_status run_raycaster_create(cvr_ctx *ctx, void *arg)
{
    oracle_scene *o = arg;
    cvr_raycaster *rc = NULL;
    cvr_status s = cvr_raycaster_create(ctx, o->g, &rc);
    cvr_raycaster_destroy(rc);
    return s;
}

static void test_pixels_oracle(void **state)
{
    (void)state;
    oracle_scene o;
    oracle_open(&o, "box:3x3x3", 8, 6);
    assert_int_equal(cvr_raycaster_create(NULL, o.g, &o.rc), CVR_OK);
    cvr_ctx *ctx = ctx_lim(PIX, 48);
    assert_int_equal(run_raycast(ctx, &o), CVR_OK);
    set_lim(ctx, PIX, 47);
    expect_limit(ctx, run_raycast(ctx, &o), PIX, 48, 47, "cvr_raycaster_render");
    cvr_ctx_destroy(ctx);
    oracle_close(&o);
}

/* ---- max_points ---- */

static void test_points_grid_synthetic(void **state)
{
    (void)state;
    cvr_ctx *ctx = ctx_lim(PTS, 24);
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_create(ctx, 2, 3, 4, &g), CVR_OK);
    cvr_grid_destroy(g);
    expect_limit(ctx, cvr_grid_create(ctx, 5, 5, 2, &g), PTS, 50, 24, "grid 5 x 5 x 2: limit");
    assert_null(g);
    set_lim(ctx, PTS, 27);
    assert_int_equal(cvr_grid_synthetic(ctx, "box:3x3x3", &g), CVR_OK);
    cvr_grid_destroy(g);
    set_lim(ctx, PTS, 26);
    expect_limit(ctx, cvr_grid_synthetic(ctx, "box:3x3x3", &g), PTS, 27, 26, "box:3x3x3: limit");
    assert_null(g);
    /* beyond the hard cap CVR_GRID_MAX_POINTS the answer stays CVR_ERR_DIMS */
    assert_int_equal(cvr_grid_synthetic(ctx, "box:100000x100000x100", &g), CVR_ERR_DIMS);
    assert_int_equal(cvr_grid_create(ctx, 100000, 100000, 100, &g), CVR_ERR_DIMS);
    cvr_ctx_destroy(ctx);
}

static void test_points_plot3d(void **state)
{
    (void)state;
    cvr_grid *a = NULL, *b = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, "box:3x4x5", &a), CVR_OK); /* 60 points */
    assert_int_equal(cvr_grid_synthetic(NULL, "box:2x3x2", &b), CVR_OK); /* 12 points */
    const cvr_grid *both[2] = {a, b};
    cvr_plot3d_layout lay = {0, 8, 0, 0, 1, 0, 0, 0};
    const char *multi = tmp("lim_multi.xyz"), *single = tmp("lim_single.xyz");
    assert_int_equal(cvr_plot3d_write(NULL, multi, NULL, both, 2, &lay), CVR_OK);
    lay.multi_grid = 0;
    assert_int_equal(cvr_plot3d_write(NULL, single, NULL, both, 1, &lay), CVR_OK);
    cvr_ctx *ctx = ctx_lim(PTS, 60);
    cvr_grid *g = NULL;
    assert_int_equal(cvr_plot3d_load(ctx, single, NULL, NULL, &g), CVR_OK);
    cvr_grid_destroy(g);
    set_lim(ctx, PTS, 59);
    expect_limit(ctx, cvr_plot3d_load(ctx, single, NULL, NULL, &g), PTS, 60, 59, single);
    assert_null(g);
    /* multi-grid: each grid's ni*nj*nk, then the sum over the file's grids */
    char where[600];
    snprintf(where, sizeof where, "%s grid 1: limit", multi);
    expect_limit(ctx, cvr_plot3d_load(ctx, multi, NULL, NULL, &g), PTS, 60, 59, where);
    set_lim(ctx, PTS, 71);
    snprintf(where, sizeof where, "%s (all 2 grids): limit", multi);
    expect_limit(ctx, cvr_plot3d_load(ctx, multi, NULL, NULL, &g), PTS, 72, 71, where);
    assert_null(g);
    set_lim(ctx, PTS, 72);
    assert_int_equal(cvr_plot3d_load(ctx, multi, NULL, NULL, &g), CVR_OK);
    cvr_grid_destroy(g);
    cvr_plot3d_opts o = CVR_PLOT3D_OPTS_INIT;
    o.block = 1;
    assert_int_equal(cvr_plot3d_load(ctx, multi, NULL, &o, &g), CVR_OK);
    cvr_grid_destroy(g);
    /* from memory: the same checks, named by the buffer's name */
    size_t len = 0;
    unsigned char *buf = tu_read_file(single, &len);
    assert_non_null(buf);
    set_lim(ctx, PTS, 59);
    expect_limit(ctx, cvr_plot3d_load_mem(ctx, "mem.xyz", buf, len, NULL, NULL, 0, NULL, &g, NULL, NULL), PTS, 60, 59,
                 "mem.xyz: limit");
    free(buf);
    cvr_ctx_destroy(ctx);
    cvr_grid_destroy(a);
    cvr_grid_destroy(b);
}

/* ---- max_file_bytes ---- */

static void test_file_bytes_plot3d(void **state)
{
    (void)state;
    cvr_grid *a = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, "warped:4x4x4", &a), CVR_OK);
    const cvr_grid *one[1] = {a};
    cvr_plot3d_layout lay = {1, 4, 1, 1, 0, 0, 0, 0};
    const char *path = tmp("lim_fb.xyz");
    assert_int_equal(cvr_plot3d_write(NULL, path, NULL, one, 1, &lay), CVR_OK);
    uint64_t n = file_size(path);
    cvr_ctx *ctx = ctx_lim(FILEB, n);
    cvr_grid *g = NULL;
    assert_int_equal(cvr_plot3d_load(ctx, path, NULL, NULL, &g), CVR_OK);
    cvr_grid_destroy(g);
    set_lim(ctx, FILEB, n - 1);
    expect_limit(ctx, cvr_plot3d_load(ctx, path, NULL, NULL, &g), FILEB, n, n - 1, path);
    assert_null(g);
    size_t len = 0;
    unsigned char *buf = tu_read_file(path, &len);
    assert_non_null(buf);
    assert_int_equal(len, n);
    expect_limit(ctx, cvr_plot3d_load_mem(ctx, "m.xyz", buf, len, NULL, NULL, 0, NULL, &g, NULL, NULL), FILEB, n, n - 1,
                 "m.xyz: limit");
    set_lim(ctx, FILEB, n);
    assert_int_equal(cvr_plot3d_load_mem(ctx, "m.xyz", buf, len, NULL, NULL, 0, NULL, &g, NULL, NULL), CVR_OK);
    cvr_grid_destroy(g);
    free(buf);
    cvr_ctx_destroy(ctx);
    cvr_grid_destroy(a);
}

static const char tf_text[] = "# s r g b opacity\n0 0 0 1 0\n0.5 0 1 0 0.5\n1 1 0 0 1\n";

static void test_file_bytes_tf(void **state)
{
    (void)state;
    const char *path = tmp("lim.tf");
    write_text(path, tf_text);
    uint64_t n = strlen(tf_text);
    cvr_ctx *ctx = ctx_lim(FILEB, n);
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_load(ctx, path, &tf), CVR_OK);
    cvr_tf_destroy(tf);
    assert_int_equal(cvr_tf_parse(ctx, tf_text, "t.tf", &tf), CVR_OK);
    cvr_tf_destroy(tf);
    set_lim(ctx, FILEB, n - 1);
    expect_limit(ctx, cvr_tf_load(ctx, path, &tf), FILEB, n, n - 1, path);
    assert_null(tf);
    expect_limit(ctx, cvr_tf_parse(ctx, tf_text, "t.tf", &tf), FILEB, n, n - 1, "t.tf: limit");
    assert_null(tf);
    cvr_ctx_destroy(ctx);
}

static const char scene_text[] = "size 16 12\n"
                                 "tri 0 0 1 0 0 1  15 0 0 1 0 1  0 11 0 0 1 1\n"
                                 "clear 0 0 0 1\n"
                                 "point 3 3 1 1 1 1\n"
                                 "# a comment\n"
                                 "line 1 1 1 1 1 1  9 5 1 1 1 1\n";

static void test_file_bytes_scene_image(void **state)
{
    (void)state;
    const char *path = tmp("lim_scene.txt");
    write_text(path, scene_text);
    uint64_t n = strlen(scene_text);
    cvr_ctx *ctx = ctx_lim(FILEB, n);
    cvr_fb *fb = NULL;
    assert_int_equal(cvr_raster_script_file(ctx, path, CVR_FB_U8, 1, &fb, NULL), CVR_OK);
    cvr_fb_destroy(fb);
    assert_int_equal(cvr_raster_script_run(ctx, scene_text, "mem", CVR_FB_U8, 1, &fb, NULL), CVR_OK);
    cvr_fb_destroy(fb);
    set_lim(ctx, FILEB, n - 1);
    expect_limit(ctx, cvr_raster_script_file(ctx, path, CVR_FB_U8, 1, &fb, NULL), FILEB, n, n - 1, path);
    assert_null(fb);
    expect_limit(ctx, cvr_raster_script_run(ctx, scene_text, "mem", CVR_FB_U8, 1, &fb, NULL), FILEB, n, n - 1,
                 "mem: limit");
    assert_null(fb);
    /* an image file and the same bytes from memory */
    cvr_image img, out;
    assert_int_equal(cvr_image_alloc(NULL, &img, 5, 4, CVR_PIXEL_U8), CVR_OK);
    const char *png = tmp("lim_fb.png");
    assert_int_equal(cvr_image_write(NULL, png, &img), CVR_OK);
    uint64_t m = file_size(png);
    set_lim(ctx, FILEB, m);
    assert_int_equal(cvr_image_read(ctx, png, &out), CVR_OK);
    cvr_image_free(&out);
    set_lim(ctx, FILEB, m - 1);
    expect_limit(ctx, cvr_image_read(ctx, png, &out), FILEB, m, m - 1, png);
    size_t len = 0;
    unsigned char *buf = tu_read_file(png, &len);
    assert_non_null(buf);
    expect_limit(ctx, cvr_image_read_mem(ctx, buf, len, "m.png", &out), FILEB, m, m - 1, "m.png: limit");
    set_lim(ctx, FILEB, m);
    assert_int_equal(cvr_image_read_mem(ctx, buf, len, "m.png", &out), CVR_OK);
    cvr_image_free(&out);
    free(buf);
    cvr_image_free(&img);
    cvr_ctx_destroy(ctx);
}

/* A pipe has no size to check first: its bytes are counted as they come. The writer is a
 * child process; a reader that stops early leaves it a broken pipe. */
static pid_t feed_fifo(const char *fifo, const char *text, size_t reps)
{
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        signal(SIGPIPE, SIG_DFL);
        FILE *f = fopen(fifo, "wb");
        if (!f) _exit(1);
        for (size_t r = 0; r < reps; r++)
            if (fputs(text, f) == EOF) _exit(0);
        fclose(f);
        _exit(0);
    }
    return pid;
}

static void test_file_bytes_pipes(void **state)
{
    (void)state;
    const char *fifo = tmp("lim.fifo");
    unlink(fifo);
    assert_int_equal(mkfifo(fifo, 0600), 0);
    /* 20000 copies of a comment line: 600000 bytes, more than one read */
    static const char line[] = "# padding padding padding 29\n";
    const size_t reps = 20000;
    cvr_ctx *ctx = ctx_lim(FILEB, 100000);
    cvr_tf *tf = NULL;
    pid_t pid = feed_fifo(fifo, line, reps);
    cvr_status s = cvr_tf_load(ctx, fifo, &tf);
    int st;
    waitpid(pid, &st, 0);
    assert_int_equal(s, CVR_ERR_LIMIT);
    assert_null(tf);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "limit max_file_bytes: "));
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "100000 allowed"));
    assert_true(asked_of(ctx, FILEB) > 100000);
    pid = feed_fifo(fifo, line, reps);
    cvr_fb *fb = NULL;
    s = cvr_raster_script_file(ctx, fifo, CVR_FB_U8, 1, &fb, NULL);
    waitpid(pid, &st, 0);
    assert_int_equal(s, CVR_ERR_LIMIT);
    assert_null(fb);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), fifo));
    cvr_image img;
    pid = feed_fifo(fifo, line, reps);
    s = cvr_image_read(ctx, fifo, &img);
    waitpid(pid, &st, 0);
    assert_int_equal(s, CVR_ERR_LIMIT);
    /* within the limit: the whole stream is read, exactly at the limit too */
    set_lim(ctx, FILEB, strlen(tf_text));
    pid = feed_fifo(fifo, tf_text, 1);
    s = cvr_tf_load(ctx, fifo, &tf);
    waitpid(pid, &st, 0);
    assert_int_equal(s, CVR_OK);
    cvr_tf_destroy(tf);
    set_lim(ctx, FILEB, strlen(tf_text) - 1);
    pid = feed_fifo(fifo, tf_text, 1);
    s = cvr_tf_load(ctx, fifo, &tf);
    waitpid(pid, &st, 0);
    expect_limit(ctx, s, FILEB, strlen(tf_text), strlen(tf_text) - 1, fifo);
    unlink(fifo);
    cvr_ctx_destroy(ctx);
}

/* ---- max_primitives ---- */

static void test_primitives(void **state)
{
    (void)state;
    cvr_ctx *ctx = ctx_lim(PRIM, 3);
    cvr_fb *fb = NULL;
    cvr_raster_stats st;
    assert_int_equal(cvr_raster_script_run(ctx, scene_text, "p.txt", CVR_FB_U8, 1, &fb, &st), CVR_OK);
    cvr_fb_destroy(fb);
    set_lim(ctx, PRIM, 2);
    /* the third primitive (the line on line 6) is one over */
    expect_limit(ctx, cvr_raster_script_run(ctx, scene_text, "p.txt", CVR_FB_U8, 1, &fb, &st), PRIM, 3, 2,
                 "p.txt:6: limit");
    assert_null(fb);
    /* quad and poly count one each */
    const char *qp = "quad 0 0 1 1 1 1  9 0 1 1 1 1  9 9 1 1 1 1  0 9 1 1 1 1\n"
                     "poly 5  0 0 1 1 1 1  4 0 1 1 1 1  6 3 1 1 1 1  3 6 1 1 1 1  0 3 1 1 1 1\n";
    assert_int_equal(cvr_raster_script_run(ctx, qp, "q.txt", CVR_FB_U8, 1, &fb, &st), CVR_OK);
    cvr_fb_destroy(fb);
    set_lim(ctx, PRIM, 1);
    expect_limit(ctx, cvr_raster_script_run(ctx, qp, "q.txt", CVR_FB_U8, 1, &fb, &st), PRIM, 2, 1, "q.txt:2: limit");
    cvr_ctx_destroy(ctx);
}

/* ---- max_view_bytes ---- */

typedef struct render_case {
    const cvr_grid *g;
    cvr_method_id m;
    cvr_camera cam;
    int threads;
} render_case;

static cvr_status run_renderer(cvr_ctx *ctx, void *arg)
{
    render_case *rc = arg;
    cvr_renderer *r = NULL;
    cvr_status s = cvr_renderer_create(ctx, rc->g, rc->m, &r);
    if (s == CVR_OK) s = cvr_renderer_set_threads(r, rc->threads);
    if (s == CVR_OK) s = cvr_renderer_set_view(r, &rc->cam, CVR_ORDER_BFSDFS);
    cvr_renderer_destroy(r);
    return s;
}

static void render_case_init(render_case *rc, const cvr_grid *g, cvr_method_id m, int threads)
{
    rc->g = g;
    rc->m = m;
    rc->threads = threads;
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = vp.height = 64;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &rc->cam), CVR_OK);
}

/* The image of one draw with the ctx's limits (u8 framebuffer bytes, malloc'd). */
static uint8_t *draw(cvr_ctx *ctx, const render_case *rc)
{
    cvr_renderer *r = NULL;
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    cvr_tf *tf = NULL;
    double smin, smax;
    cvr_grid_scalar_range(rc->g, &smin, &smax);
    assert_int_equal(cvr_tf_create_default(ctx, &tf), CVR_OK);
    cvr_tf_set_range(tf, smin, smax);
    assert_int_equal(cvr_fb_create(ctx, rc->cam.width, rc->cam.height, CVR_FB_U8, &fb), CVR_OK);
    cvr_fb_clear(fb, 0, 0, 0, 1);
    assert_int_equal(cvr_raster_create(ctx, fb, &ra), CVR_OK);
    assert_int_equal(cvr_renderer_create(ctx, rc->g, rc->m, &r), CVR_OK);
    assert_int_equal(cvr_renderer_set_threads(r, rc->threads), CVR_OK);
    assert_int_equal(cvr_renderer_set_view(r, &rc->cam, CVR_ORDER_BFSDFS), CVR_OK);
    cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
    ro.method = rc->m;
    assert_int_equal(cvr_renderer_draw(r, tf, &ro, ra, NULL), CVR_OK);
    size_t n = (size_t)rc->cam.width * (size_t)rc->cam.height * 4;
    uint8_t *px = malloc(n);
    assert_non_null(px);
    memcpy(px, cvr_fb_u8(fb), n);
    cvr_renderer_destroy(r);
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
    cvr_tf_destroy(tf);
    return px;
}

static void test_view_bytes_methods(void **state)
{
    (void)state;
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, "warped:6x5x4", &g), CVR_OK);
    static const cvr_method_id ms[] = {CVR_METHOD_DEPTHLESS, CVR_METHOD_FACES_DEPTH, CVR_METHOD_SPLAT,
                                       CVR_METHOD_INCOHERENT, CVR_METHOD_TETRA};
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    for (size_t i = 0; i < sizeof ms / sizeof ms[0]; i++) {
        render_case rc;
        render_case_init(&rc, g, ms[i], 1);
        uint64_t edge = find_edge(ctx, VIEWB, run_renderer, &rc);
        /* a per-cell instance at least: far below the default, far above nothing */
        assert_true(edge > 60 && edge < 10000000);
        /* the image at the edge is the image under the defaults, byte for byte */
        uint8_t *at = draw(ctx, &rc);
        set_lim(ctx, VIEWB, 0);
        uint8_t *def = draw(ctx, &rc);
        assert_memory_equal(at, def, (size_t)64 * 64 * 4);
        free(at);
        free(def);
    }
    cvr_ctx_destroy(ctx);
    cvr_grid_destroy(g);
}

/* The incoherent arenas grow in worker threads (one per slice): whether a view fits depends
 * only on the slicing, and the edge is the same on every run. */
static void test_view_bytes_incoherent_threads(void **state)
{
    (void)state;
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, "warped:15x14x14", &g), CVR_OK); /* 2366 cells: 2 slices */
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    render_case rc;
    render_case_init(&rc, g, CVR_METHOD_INCOHERENT, 4);
    uint64_t edge = find_edge(ctx, VIEWB, run_renderer, &rc);
    for (int rep = 0; rep < 4; rep++) {
        set_lim(ctx, VIEWB, edge);
        assert_int_equal(run_renderer(ctx, &rc), CVR_OK);
        set_lim(ctx, VIEWB, edge - 1);
        expect_limit(ctx, run_renderer(ctx, &rc), VIEWB, edge, edge - 1, "incoherent: limit");
    }
    /* at the edge, 4 threads draw the image of 1 thread under the defaults */
    render_case r1;
    render_case_init(&r1, g, CVR_METHOD_INCOHERENT, 1);
    set_lim(ctx, VIEWB, edge);
    uint8_t *a = draw(ctx, &rc);
    set_lim(ctx, VIEWB, 0);
    uint8_t *b = draw(ctx, &r1);
    assert_memory_equal(a, b, (size_t)64 * 64 * 4);
    free(a);
    free(b);
    cvr_ctx_destroy(ctx);
    cvr_grid_destroy(g);
}

/* Arenas sized by a first view of 3 slices grow in the second view's 2 slices, one of them in a
 * worker thread: the slice stops with CVR_ERR_LIMIT and the calling thread writes the message. */
static cvr_status run_regrow(cvr_ctx *ctx, void *arg)
{
    render_case *rc = arg;
    cvr_limits want, def = {0, 0, 0, 0, 0};
    cvr_ctx_get_limits(ctx, &want);
    assert_int_equal(cvr_ctx_set_limits(ctx, &def), CVR_OK);
    cvr_renderer *r = NULL;
    assert_int_equal(cvr_renderer_create(ctx, rc->g, CVR_METHOD_INCOHERENT, &r), CVR_OK);
    assert_int_equal(cvr_renderer_set_threads(r, 3), CVR_OK);
    assert_int_equal(cvr_renderer_set_view(r, &rc->cam, CVR_ORDER_BFSDFS), CVR_OK);
    assert_int_equal(cvr_ctx_set_limits(ctx, &want), CVR_OK);
    assert_int_equal(cvr_renderer_set_threads(r, 2), CVR_OK);
    cvr_status s = cvr_renderer_set_view(r, &rc->cam, CVR_ORDER_BFSDFS);
    cvr_renderer_destroy(r);
    return s;
}

static void test_view_bytes_incoherent_regrow(void **state)
{
    (void)state;
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, "warped:17x16x16", &g), CVR_OK); /* 3600 cells: 3 slices */
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    render_case rc;
    render_case_init(&rc, g, CVR_METHOD_INCOHERENT, 2);
    uint64_t edge = find_edge(ctx, VIEWB, run_regrow, &rc);
    for (int rep = 0; rep < 4; rep++) {
        set_lim(ctx, VIEWB, edge);
        assert_int_equal(run_regrow(ctx, &rc), CVR_OK);
        set_lim(ctx, VIEWB, edge - 1);
        expect_limit(ctx, run_regrow(ctx, &rc), VIEWB, edge, edge - 1, "incoherent: limit");
    }
    cvr_ctx_destroy(ctx);
    cvr_grid_destroy(g);
}

static void test_view_bytes_oracle(void **state)
{
    (void)state;
    oracle_scene o;
    oracle_open(&o, "warped:5x5x5", 40, 30);
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    uint64_t e1 = find_edge(ctx, VIEWB, run_raycaster_create, &o);
    assert_true(e1 > 96); /* 96 boundary triangles at least */
    set_lim(ctx, VIEWB, 0);
    assert_int_equal(cvr_raycaster_create(ctx, o.g, &o.rc), CVR_OK);
    uint64_t e2 = find_edge(ctx, VIEWB, run_raycast, &o);
    assert_true(e2 > 125 * 24); /* the sheared points */
    oracle_close(&o);
    cvr_ctx_destroy(ctx);
}

/* ---- the real data under the defaults ---- */

static void test_nasa_defaults(void **state)
{
    (void)state;
    static const char *const sets[3][2] = {
        {"bluntfinxyz.bin", "bluntfinq.bin"}, {"postxyz.bin", "postq.bin"}, {"combxyz.bin", "combq.bin"}};
    int found = 0;
    for (int k = 0; k < 3; k++) {
        const char *xyz = tu_data_path(0, sets[k][0]), *q = tu_data_path(1, sets[k][1]);
        if (!tu_file_exists(xyz) || !tu_file_exists(q)) continue;
        found++;
        cvr_ctx *ctx = NULL;
        assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
        cvr_grid *g = NULL;
        cvr_status s = cvr_plot3d_load(ctx, xyz, q, NULL, &g);
        if (s) print_message("%s: %s\n", xyz, cvr_ctx_errmsg(ctx));
        assert_int_equal(s, CVR_OK);
        if (k == 1) {
            /* the LOx post: 109,744 points; max_points 109744 loads it, 109743 names the file */
            assert_int_equal(cvr_grid_num_points(g), 109744);
            cvr_grid *g2 = NULL;
            set_lim(ctx, PTS, 109744);
            assert_int_equal(cvr_plot3d_load(ctx, xyz, q, NULL, &g2), CVR_OK);
            cvr_grid_destroy(g2);
            set_lim(ctx, PTS, 109743);
            expect_limit(ctx, cvr_plot3d_load(ctx, xyz, q, NULL, &g2), PTS, 109744, 109743, "postxyz.bin: limit");
            /* the Q file is the larger: a limit between the two sizes names it */
            uint64_t nx = file_size(xyz), nq = file_size(q);
            assert_true(nq > nx);
            set_lim(ctx, FILEB, nq - 1);
            expect_limit(ctx, cvr_plot3d_load(ctx, xyz, q, NULL, &g2), FILEB, nq, nq - 1, "postq.bin: limit");
            set_lim(ctx, FILEB, nq);
            assert_int_equal(cvr_plot3d_load(ctx, xyz, q, NULL, &g2), CVR_OK);
            cvr_grid_destroy(g2);
            set_lim(ctx, FILEB, 0);
            set_lim(ctx, PTS, 0);
        }
        if (k == 0) {
            /* a renderer's per-view structures on the blunt fin fit the defaults */
            cvr_renderer *r = NULL;
            render_case rc;
            render_case_init(&rc, g, CVR_METHOD_INCOHERENT, 0);
            assert_int_equal(cvr_renderer_create(ctx, g, CVR_METHOD_INCOHERENT, &r), CVR_OK);
            assert_int_equal(cvr_renderer_set_view(r, &rc.cam, CVR_ORDER_BFSDFS), CVR_OK);
            cvr_renderer_destroy(r);
        }
        cvr_grid_destroy(g);
        cvr_ctx_destroy(ctx);
    }
    if (!found) {
        print_message("skipping: no NASA files in %s\n", tu_data_dir());
        skip();
    }
}

/* ---- the CLI ---- */

static char out[16384];

static int cli(const char *args)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "%s %s", tu_cli(), args);
    return tu_run(cmd, out, sizeof out);
}

static void expect_cli_limit(const char *args, const char *name, const char *asked)
{
    int rc = cli(args);
    if (rc != 2 || !strstr(out, name) || !strstr(out, asked)) print_message("cvr %s: rc %d: %s\n", args, rc, out);
    assert_int_equal(rc, 2);
    assert_non_null(strstr(out, name));
    assert_non_null(strstr(out, asked));
}

static void test_cli(void **state)
{
    (void)state;
    char args[2048];
    const char *png = tmp("lim_cli.png"), *exr = tmp("lim_cli.exr"), *scene = tmp("lim_cli.txt");
    /* render: the synthetic box of 125 points */
    snprintf(args, sizeof args, "render --grid box:5x5x5 --method depthless --size 32x32 --max-points 10 -o %s", png);
    expect_cli_limit(args, "box:5x5x5: limit max_points", "125 asked, 10 allowed");
    snprintf(args, sizeof args, "render --grid box:5x5x5 --method depthless --size 32x32 --max-points 125 -o %s", png);
    assert_int_equal(cli(args), 0);
    snprintf(args, sizeof args, "render --grid box:5x5x5 --method depthless --size 32x32 --max-pixels 1023 -o %s", png);
    expect_cli_limit(args, "limit max_pixels", "1024 asked");
    snprintf(args, sizeof args, "render --grid box:5x5x5 --method incoherent --size 32x32 --max-view-bytes 1000 -o %s",
             png);
    expect_cli_limit(args, "incoherent: limit max_view_bytes", "1000 allowed");
    /* raster: the scene's size line, its primitives, its bytes (a file and standard input) */
    write_text(scene, scene_text);
    snprintf(args, sizeof args, "raster %s -o %s --max-pixels 191", scene, png);
    expect_cli_limit(args, ":1: limit max_pixels", "192 asked, 191 allowed");
    snprintf(args, sizeof args, "raster %s -o %s --max-pixels 192 --max-primitives 3", scene, png);
    assert_int_equal(cli(args), 0);
    snprintf(args, sizeof args, "raster %s -o %s --max-primitives 2", scene, png);
    expect_cli_limit(args, ":6: limit max_primitives", "3 asked");
    snprintf(args, sizeof args, "raster %s -o %s --max-file-bytes 20", scene, png);
    expect_cli_limit(args, "limit max_file_bytes", "20 allowed");
    snprintf(args, sizeof args, "raster - -o %s --max-file-bytes 20 < %s", png, scene);
    expect_cli_limit(args, "<stdin>: limit max_file_bytes", "20 allowed");
    /* raycast, info, order, diff */
    snprintf(args, sizeof args, "raycast --grid box:3x3x3 --size 16x16 --max-pixels 255 -o %s", exr);
    expect_cli_limit(args, "limit max_pixels", "256 asked");
    snprintf(args, sizeof args, "raycast --grid box:3x3x3 --size 16x16 --max-pixels 256 -o %s", exr);
    assert_int_equal(cli(args), 0);
    expect_cli_limit("info --grid box:4x4x4 --max-points 63", "box:4x4x4: limit max_points", "64 asked");
    assert_int_equal(cli("info --grid box:4x4x4 --max-points 64"), 0);
    expect_cli_limit("order --grid box:4x4x4 --max-points 63", "limit max_points", "64 asked");
    assert_int_equal(cli("order --grid box:4x4x4 --max-points 64"), 0);
    snprintf(args, sizeof args, "diff %s %s --max-pixels 255", exr, exr);
    expect_cli_limit(args, "limit max_pixels", "256 asked");
    snprintf(args, sizeof args, "diff %s %s --max-pixels 256 --max-file-bytes 100000000", exr, exr);
    assert_int_equal(cli(args), 0);
    /* the PLOT3D files of the CLI */
    const char *xyz = tu_data_path(0, "postxyz.bin");
    if (tu_file_exists(xyz)) {
        snprintf(args, sizeof args, "info --xyz %s --max-points 1000", xyz);
        expect_cli_limit(args, "postxyz.bin: limit max_points", "109744 asked, 1000 allowed");
    }
    /* bad values: usage errors */
    assert_int_equal(cli("info --grid box:4x4x4 --max-points -1"), 2);
    assert_non_null(strstr(out, "--max-points"));
    assert_int_equal(cli("info --grid box:4x4x4 --max-view-bytes 12x"), 2);
    assert_int_equal(cli("info --grid box:4x4x4 --max-file-bytes 99999999999999999999999"), 2);
    assert_int_equal(cli("info --grid box:4x4x4 --max-primitives"), 2);
    /* 0 is the default */
    assert_int_equal(cli("info --grid box:4x4x4 --max-points 0"), 0);
    /* every subcommand that reads input lists the five options */
    static const char *const subs[] = {"render", "raycast", "raster", "info", "order", "diff"};
    static const char *const opts[] = {"--max-pixels N", "--max-points N", "--max-file-bytes N", "--max-primitives N",
                                       "--max-view-bytes N"};
    for (size_t i = 0; i < sizeof subs / sizeof subs[0]; i++) {
        snprintf(args, sizeof args, "help %s", subs[i]);
        assert_int_equal(cli(args), 0);
        for (size_t k = 0; k < sizeof opts / sizeof opts[0]; k++) assert_non_null(strstr(out, opts[k]));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_defaults),
        cmocka_unit_test(test_pixels_framebuffer_image),
        cmocka_unit_test(test_pixels_png_exr),
        cmocka_unit_test(test_pixels_scene_size),
        cmocka_unit_test(test_pixels_huge_scene_default),
        cmocka_unit_test(test_pixels_oracle),
        cmocka_unit_test(test_points_grid_synthetic),
        cmocka_unit_test(test_points_plot3d),
        cmocka_unit_test(test_file_bytes_plot3d),
        cmocka_unit_test(test_file_bytes_tf),
        cmocka_unit_test(test_file_bytes_scene_image),
        cmocka_unit_test(test_file_bytes_pipes),
        cmocka_unit_test(test_primitives),
        cmocka_unit_test(test_view_bytes_methods),
        cmocka_unit_test(test_view_bytes_incoherent_threads),
        cmocka_unit_test(test_view_bytes_incoherent_regrow),
        cmocka_unit_test(test_view_bytes_oracle),
        cmocka_unit_test(test_nasa_defaults),
        cmocka_unit_test(test_cli),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
