/* test_multiblock_render.c — the projection methods over every block (issue 31,
 * cvr_renderer_draw_multiblock in src/methods/renderer_multiblock.c, MBO1-MBO5): a grid split
 * into point-matched blocks (box, warped, the blunt fin; along i, j and k) drawn block by block
 * against the same grid drawn whole, for every method and blend; the block order (farther block
 * first, across the separating plane); the multi-block render against the multi-block oracle;
 * bad arguments. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "cvr.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "support/testutil.h"
TU_STARTS_THREADS; /* the raster's and the oracle's threads (testutil.h T3) */

static cvr_grid *synth(const char *spec)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, spec, &g), CVR_OK);
    return g;
}

/* Split g along axis ax at the point indices cuts[0 .. ncut) (neighbouring blocks share the
 * plane of points at each cut: point-matched), as tests/test_multiblock.c does. */
static cvr_multiblock *split_order(const cvr_grid *g, int ax, const int *cuts, int ncut, int reversed)
{
    int n[3];
    cvr_grid_dims(g, &n[0], &n[1], &n[2]);
    cvr_multiblock *mb = NULL;
    assert_int_equal(cvr_multiblock_create(NULL, &mb), CVR_OK);
    for (int k = 0; k <= ncut; k++) {
        const int c = reversed ? ncut - k : k; /* reversed: the blocks added last first */
        int lo[3] = {0, 0, 0}, hi[3] = {n[0] - 1, n[1] - 1, n[2] - 1};
        lo[ax] = c ? cuts[c - 1] : 0;
        hi[ax] = c < ncut ? cuts[c] : n[ax] - 1;
        cvr_grid *b = NULL;
        assert_int_equal(cvr_grid_extract(NULL, g, lo, hi, &b), CVR_OK);
        assert_int_equal(cvr_multiblock_add(NULL, mb, b), CVR_OK);
    }
    return mb;
}
static cvr_multiblock *split(const cvr_grid *g, int ax, const int *cuts, int ncut)
{
    return split_order(g, ax, cuts, ncut, 0);
}

static void camera(const cvr_grid *g, int w, int h, double az, double el, double fov, cvr_camera *cam)
{
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    double lo[3], hi[3];
    vp.width = w, vp.height = h, vp.azimuth = az, vp.elevation = el, vp.fov = fov;
    cvr_grid_bounds(g, lo, hi);
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, cam), CVR_OK);
}

static cvr_tf *tf_for(const cvr_grid *g)
{
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
    double smin, smax;
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    return tf;
}

/* Draw g whole (mb NULL) or mb block by block into a CVR_FB_BOTH buffer (f32 alone for blend
 * exact, whose 8-bit twin gets another alpha); the u8 and f32 images out. */
static void draw(const cvr_grid *g, const cvr_multiblock *mb, const cvr_tf *tf, const cvr_camera *cam,
                 const cvr_render_opts *ro, int threads, cvr_image *u8, cvr_image *f32, cvr_mb_draw_info *info)
{
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    assert_int_equal(cvr_fb_create(NULL, cam->width, cam->height, CVR_FB_BOTH, &fb), CVR_OK);
    assert_int_equal(cvr_raster_create(NULL, fb, &ra), CVR_OK);
    assert_int_equal(cvr_raster_threads(ra, threads), CVR_OK);
    cvr_fb_clear(fb, 0, 0, 0, 1);
    if (mb) {
        cvr_ctx *ctx = NULL;
        assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
        cvr_status s = cvr_renderer_draw_multiblock(ctx, mb, ro->method, tf, ro, cam, threads, ra, info);
        if (s) print_message("%s\n", cvr_ctx_errmsg(ctx));
        assert_int_equal(s, CVR_OK);
        cvr_ctx_destroy(ctx);
    } else {
        cvr_renderer *r = NULL;
        assert_int_equal(cvr_renderer_create(NULL, g, ro->method, &r), CVR_OK);
        assert_int_equal(cvr_renderer_set_threads(r, threads), CVR_OK);
        assert_int_equal(cvr_renderer_set_view(r, cam, ro->order), CVR_OK);
        assert_int_equal(cvr_renderer_draw(r, tf, ro, ra, NULL), CVR_OK);
        cvr_renderer_destroy(r);
    }
    assert_int_equal(cvr_fb_to_image(NULL, fb, CVR_PIXEL_U8, u8), CVR_OK);
    assert_int_equal(cvr_fb_to_image(NULL, fb, CVR_PIXEL_F32, f32), CVR_OK);
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
}

static double rmse(const cvr_image *a, const cvr_image *b)
{
    cvr_metrics m;
    assert_int_equal(cvr_image_metrics(NULL, a, b, 0.0, &m), CVR_OK);
    return m.rmse[4];
}

typedef struct cmp {
    int same_u8;     /* the u8 bytes are identical */
    double f32_rmse; /* RGBA RMSE of the f32 buffers */
    double lit;      /* mean f32 value of the single render (the view sees the grid) */
} cmp;

static cmp compare(const cvr_grid *g, const cvr_multiblock *mb, const cvr_camera *cam, const cvr_render_opts *ro,
                   int threads)
{
    cvr_tf *tf = tf_for(g);
    cvr_image a8 = {0, 0, CVR_PIXEL_U8, NULL, NULL}, af = a8, b8 = a8, bf = a8;
    draw(g, NULL, tf, cam, ro, threads, &a8, &af, NULL);
    draw(g, mb, tf, cam, ro, threads, &b8, &bf, NULL);
    cmp c;
    size_t n = (size_t)cam->width * (size_t)cam->height * 4;
    c.same_u8 = memcmp(a8.u8, b8.u8, n) == 0;
    c.f32_rmse = rmse(&af, &bf);
    double s = 0.0;
    for (size_t i = 0; i < n; i++)
        if (i % 4 != 3) s += af.f32[i];
    c.lit = s / (double)(n / 4 * 3);
    cvr_image_free(&a8);
    cvr_image_free(&af);
    cvr_image_free(&b8);
    cvr_image_free(&bf);
    cvr_tf_destroy(tf);
    return c;
}

typedef struct mode {
    cvr_method_id m;
    cvr_blend_mode blend;
    cvr_vertex_colour vc;
} mode;
static const mode modes[] = {
    {CVR_METHOD_DEPTHLESS, CVR_BLEND_LINEAR, CVR_VERTEX_MEAN},
    {CVR_METHOD_FACES_DEPTH, CVR_BLEND_LINEAR, CVR_VERTEX_MEAN},
    {CVR_METHOD_SPLAT, CVR_BLEND_LINEAR, CVR_VERTEX_MEAN},
    {CVR_METHOD_INCOHERENT, CVR_BLEND_LINEAR, CVR_VERTEX_MEAN},
    {CVR_METHOD_TETRA, CVR_BLEND_LINEAR, CVR_VERTEX_MEAN},
    {CVR_METHOD_INCOHERENT, CVR_BLEND_MULTIPASS, CVR_VERTEX_MEAN},
    {CVR_METHOD_FACES_DEPTH, CVR_BLEND_EXACT, CVR_VERTEX_MEAN},
    {CVR_METHOD_INCOHERENT, CVR_BLEND_EXACT, CVR_VERTEX_INTEGRAL},
    {CVR_METHOD_TETRA, CVR_BLEND_MULTIPASS, CVR_VERTEX_INTEGRAL},
};
#define NMODES (int)(sizeof modes / sizeof modes[0])

/* Every mode, whole against blocks. expect_same: blocks separated by planes whose order MBO2
 * decides, so every pixel sees the same fragments in the same order: each depth method gives the
 * single grid's u8 bytes and f32 values exactly. depthless cannot: D3 gives each block its own
 * boundary faces, so a face shared by two blocks is drawn twice (once per block), where the one
 * grid draws it once; its difference is measured and bounded by dl_max. Otherwise (blocks whose
 * boxes overlap: MBO1's centre depth decides) every f32 RMSE is bounded by other_max. */
static void run_modes(const char *what, const cvr_grid *g, const cvr_multiblock *mb, const cvr_camera *cam,
                      int threads, int expect_same, double dl_max, double other_max)
{
    for (int k = 0; k < NMODES; k += tu_thin()) { /* T1: every mode but under TSan (every 8th) */
        cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
        ro.method = modes[k].m;
        ro.blend = modes[k].blend;
        ro.vertex_colour = modes[k].vc;
        cmp c = compare(g, mb, cam, &ro, threads);
        print_message("%s: %s/%s/%s: u8 %s, f32 rmse %.3g (lit %.3g)\n", what, cvr_method_name(ro.method),
                      cvr_blend_name(ro.blend), cvr_vertex_colour_name(ro.vertex_colour),
                      c.same_u8 ? "identical" : "differs", c.f32_rmse, c.lit);
        assert_true(c.lit > 0.01); /* the view sees the grid */
        if (ro.method == CVR_METHOD_DEPTHLESS) {
            assert_false(c.same_u8); /* the shared faces drawn twice (documented; fix D3 and update) */
            assert_true(c.f32_rmse > 0.0 && c.f32_rmse <= dl_max);
        } else if (expect_same) {
            assert_true(c.same_u8);
            assert_true(c.f32_rmse == 0.0);
        } else {
            assert_true(c.f32_rmse <= other_max);
        }
    }
}

static void test_box_split(void **state)
{
    (void)state;
    cvr_grid *g = synth("box:9x9x9");
    static const int ci[2] = {2, 6}, cj[1] = {4}, ck[3] = {2, 4, 6};
    const int *cuts[3] = {ci, cj, ck};
    const int ncut[3] = {2, 1, 3};
    cvr_camera cam;
    camera(g, 40, 36, 30.0, 20.0, 0.0, &cam);
    for (int ax = 0; ax < 3; ax++) {
        /* measured f32 RMSE of depthless (the shared faces twice): i 0.0335, j 0.0128, k 0.0194 */
        cvr_multiblock *mb = split_order(g, ax, cuts[ax], ncut[ax], ax == 1);
        char what[64];
        snprintf(what, sizeof what, "box 9x9x9 along %c%s", "ijk"[ax], ax == 1 ? " (blocks added front first)" : "");
        run_modes(what, g, mb, &cam, 1 + ax % 2, 1, 0.05, 0.0);
        cvr_multiblock_destroy(mb);
    }
    cvr_grid_destroy(g);
}

/* MBO2-MBO3: the order is back to front whatever order the blocks were added in; the counters
 * sum the blocks'. */
static void test_block_order(void **state)
{
    (void)state;
    cvr_grid *g = synth("box:9x9x9");
    static const int ck[3] = {2, 4, 6};
    cvr_camera cam;
    for (int rev = 0; rev < 2; rev++)
        for (int el = -1; el <= 1; el += 2) {
            /* elevation +60: the eye above (+z), the block of smallest k (lowest) is farthest */
            camera(g, 24, 24, 30.0, 60.0 * el, 0.0, &cam);
            cvr_multiblock *mb = split_order(g, 2, ck, 3, rev);
            cvr_tf *tf = tf_for(g);
            cvr_image a8 = {0, 0, CVR_PIXEL_U8, NULL, NULL}, af = a8;
            cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
            ro.method = CVR_METHOD_INCOHERENT;
            cvr_mb_draw_info info;
            draw(g, mb, tf, &cam, &ro, 1, &a8, &af, &info);
            assert_int_equal(info.blocks, 4);
            assert_int_equal(info.cycles_broken, 0);
            assert_int_equal(info.cells_drawn, 8 * 8 * 8);
            assert_true(info.primitives > 0);
            for (int k = 0; k < 4; k++) {
                int lowest_first = el > 0; /* block of k index k (from the bottom) */
                int want = lowest_first ? k : 3 - k;
                assert_int_equal(info.order[k], rev ? 3 - want : want);
            }
            cvr_image_free(&a8);
            cvr_image_free(&af);
            cvr_tf_destroy(tf);
            cvr_multiblock_destroy(mb);
        }
    cvr_grid_destroy(g);
}

static void test_warped_split(void **state)
{
    (void)state;
    cvr_grid *g = synth("warped:9x9x9");
    static const int ci[1] = {4};
    cvr_multiblock *mb = split(g, 0, ci, 1);
    cvr_camera cam;
    camera(g, 40, 36, 210.0, 35.0, 40.0, &cam);
    run_modes("warped 9x9x9 along i, perspective", g, mb, &cam, 2, 1, 0.02, 0.0); /* depthless 0.00814 */
    cvr_multiblock_destroy(mb);
    cvr_grid_destroy(g);
}

/* An odd cut puts block 1's cell (0,0,0) at parity 1 of the grid: tetra's 5-tetrahedron split
 * (T2) alternates with the block's own (i+j+k), so block 1 is cut the other way: another valid
 * decomposition, other bytes. */
static void test_tetra_odd_cut(void **state)
{
    (void)state;
    cvr_grid *g = synth("box:9x9x9");
    static const int ci[1] = {3};
    cvr_multiblock *mb = split(g, 0, ci, 1);
    cvr_camera cam;
    camera(g, 40, 36, 30.0, 20.0, 0.0, &cam);
    cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
    ro.method = CVR_METHOD_TETRA;
    cmp c = compare(g, mb, &cam, &ro, 1);
    print_message("box 9x9x9 cut at i = 3 (odd): tetra u8 %s, f32 rmse %.3g\n", c.same_u8 ? "identical" : "differs",
                  c.f32_rmse);
    assert_false(c.same_u8);
    assert_true(c.f32_rmse > 0.0 && c.f32_rmse <= 0.03); /* measured 0.0162 */
    ro.method = CVR_METHOD_INCOHERENT; /* per cell, no parity: the same */
    c = compare(g, mb, &cam, &ro, 1);
    assert_true(c.same_u8 && c.f32_rmse == 0.0);
    cvr_multiblock_destroy(mb);
    cvr_grid_destroy(g);
}

/* The O-grid cut into three 120-degree sectors: their boxes overlap along x and y, so no plane
 * orders them (MBO2) and the centre depth does (MBO1). Measured against the one grid with
 * incoherent, every 15 degrees of azimuth at elevations -60 .. 60: the same bytes except at
 * azimuth 90, where two sectors interleave in depth (a ray through the hole meets sector 0's
 * wall in front of sector 1's, a ray beside it the other way round) and one whole sector is drawn
 * after the other: f32 RMSE 5.9e-5 (elevation +-30) and 1.1e-4 (+-60), above the 1e-6 that a
 * shared order would give; the view here is azimuth 90, elevation 30. */
static void test_ogrid_sectors(void **state)
{
    (void)state;
    cvr_grid *g = synth("ogrid:9x25x5");
    static const int cj[2] = {8, 16};
    cvr_multiblock *mb = split(g, 1, cj, 2);
    cvr_camera cam;
    camera(g, 40, 36, 90.0, 30.0, 0.0, &cam);
    run_modes("ogrid 9x25x5 in 3 sectors, azimuth 90", g, mb, &cam, 2, 0, 0.05, 1e-3);
    cvr_multiblock_destroy(mb);
    cvr_grid_destroy(g);
}

/* The multi-block render against the multi-block oracle: the same RMSE as the one grid's render
 * against the one grid's oracle (the renders are the same bytes; the oracles agree to 1e-16). */
static void test_against_oracle(void **state)
{
    (void)state;
    cvr_grid *g = synth("warped:9x9x9");
    static const int cj[2] = {3, 6};
    cvr_multiblock *mb = split(g, 1, cj, 2);
    cvr_camera cam;
    camera(g, 40, 36, 30.0, 20.0, 0.0, &cam);
    cvr_tf *tf = tf_for(g);
    cvr_raycast_opts o = CVR_RAYCAST_OPTS_INIT;
    o.threads = 2;
    cvr_image t1 = {0, 0, CVR_PIXEL_U8, NULL, NULL}, t2 = t1, a8 = t1, af = t1, b8 = t1, bf = t1;
    cvr_raycast_stats st;
    assert_int_equal(cvr_raycast_render(NULL, g, tf, &cam, &o, &t1, &st), CVR_OK);
    assert_int_equal(cvr_multiblock_raycast_render(NULL, mb, tf, &cam, &o, &t2, &st), CVR_OK);
    cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
    ro.method = CVR_METHOD_INCOHERENT;
    ro.vertex_colour = CVR_VERTEX_INTEGRAL;
    ro.blend = CVR_BLEND_EXACT;
    draw(g, NULL, tf, &cam, &ro, 2, &a8, &af, NULL);
    draw(g, mb, tf, &cam, &ro, 2, &b8, &bf, NULL);
    cvr_metrics m1, m2;
    assert_int_equal(cvr_image_metrics_channels(NULL, &af, &t1, 0.0, 3, &m1), CVR_OK);
    assert_int_equal(cvr_image_metrics_channels(NULL, &bf, &t2, 0.0, 3, &m2), CVR_OK);
    print_message("incoherent/exact/integral against the oracle: one grid rgb rmse %.6g, 3 blocks %.6g\n", m1.rmse[4],
                  m2.rmse[4]);
    assert_true(m1.rmse[4] > 0.0); /* a projection, not the oracle: the comparison can fail */
    assert_true(fabs(m1.rmse[4] - m2.rmse[4]) <= 1e-6);
    cvr_image_free(&t1);
    cvr_image_free(&t2);
    cvr_image_free(&a8);
    cvr_image_free(&af);
    cvr_image_free(&b8);
    cvr_image_free(&bf);
    cvr_tf_destroy(tf);
    cvr_multiblock_destroy(mb);
    cvr_grid_destroy(g);
}

/* Bad arguments: clear errors, never a crash; a block's error names the block. */
static void test_bad_arguments(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = synth("box:5x5x5");
    static const int ci[1] = {2};
    cvr_multiblock *mb = split(g, 0, ci, 1), *empty = NULL;
    assert_int_equal(cvr_multiblock_create(NULL, &empty), CVR_OK);
    cvr_camera cam;
    camera(g, 16, 16, 30.0, 20.0, 0.0, &cam);
    cvr_tf *tf = tf_for(g);
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    assert_int_equal(cvr_fb_create(NULL, 16, 16, CVR_FB_U8, &fb), CVR_OK);
    assert_int_equal(cvr_raster_create(NULL, fb, &ra), CVR_OK);
    cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
    cvr_mb_draw_info info;
    assert_int_equal(cvr_renderer_draw_multiblock(ctx, NULL, CVR_METHOD_SPLAT, tf, &ro, &cam, 1, ra, &info), CVR_ERR_ARG);
    assert_int_equal(cvr_renderer_draw_multiblock(ctx, mb, CVR_METHOD_SPLAT, NULL, &ro, &cam, 1, ra, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_renderer_draw_multiblock(ctx, empty, CVR_METHOD_SPLAT, tf, &ro, &cam, 1, ra, NULL), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "no blocks"));
    ro.blend = CVR_BLEND_EXACT; /* needs a float framebuffer */
    assert_int_equal(cvr_renderer_draw_multiblock(ctx, mb, CVR_METHOD_SPLAT, tf, &ro, &cam, 1, ra, &info),
                     CVR_ERR_UNSUPPORTED);
    print_message("%s\n", cvr_ctx_errmsg(ctx));
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "block "));
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), " of 2: "));
    assert_int_equal(info.blocks, 0);
    ro.blend = CVR_BLEND_MULTIPASS; /* depthless has no thickness */
    assert_int_equal(cvr_renderer_draw_multiblock(ctx, mb, CVR_METHOD_DEPTHLESS, tf, &ro, &cam, 1, ra, NULL),
                     CVR_ERR_UNSUPPORTED);
    ro.blend = CVR_BLEND_LINEAR;
    assert_int_equal(cvr_renderer_draw_multiblock(ctx, mb, CVR_METHOD_COUNT, tf, &ro, &cam, 1, ra, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_renderer_draw_multiblock(ctx, mb, CVR_METHOD_SPLAT, tf, &ro, &cam, -1, ra, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_renderer_draw_multiblock(ctx, mb, CVR_METHOD_SPLAT, tf, &ro, &cam, 1, ra, &info), CVR_OK);
    assert_int_equal(info.blocks, 2);
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
    cvr_tf_destroy(tf);
    cvr_multiblock_destroy(mb);
    cvr_multiblock_destroy(empty);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

static void test_bluntfin_split(void **state)
{
    (void)state;
    const char *xyz = tu_data_path(0, "bluntfinxyz.bin"), *q = tu_data_path(1, "bluntfinq.bin");
    if (!tu_file_exists(xyz) || !tu_file_exists(q)) {
        print_message("blunt fin not found: skipped\n");
        skip();
    }
    cvr_grid *g = NULL;
    assert_int_equal(cvr_plot3d_load(NULL, xyz, q, NULL, &g), CVR_OK);
    static const int ck[2] = {10, 20};
    cvr_multiblock *mb = split(g, 2, ck, 2);
    cvr_camera cam;
    camera(g, 48, 48, 210.0, 30.0, 0.0, &cam);
    run_modes("blunt fin along k", g, mb, &cam, 2, 1, 0.01, 0.0); /* depthless 0.00353 */
    cvr_multiblock_destroy(mb);
    cvr_grid_destroy(g);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_box_split),      cmocka_unit_test(test_block_order),
        cmocka_unit_test(test_warped_split),   cmocka_unit_test(test_tetra_odd_cut),
        cmocka_unit_test(test_ogrid_sectors),  cmocka_unit_test(test_against_oracle),
        cmocka_unit_test(test_bad_arguments),  cmocka_unit_test(test_bluntfin_split),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
