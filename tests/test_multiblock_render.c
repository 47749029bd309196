/* test_multiblock_render.c — the projection methods over every block (issue 31,
 * cvr_renderer_draw_multiblock in src/methods/renderer_multiblock.c, MBO5-MBO7, in the order
 * across blocks of src/order/order_multiblock.c): a grid split into point-matched blocks (box,
 * warped, the O-grid, the blunt fin; along i, j and k) drawn in the one order against the same
 * grid drawn whole, for every method and blend; the blocks' first cells back to front; the
 * O-grid's sectors against the O-grid as one block (its seam joined either way); the order
 * across blocks against the earlier block-by-block drawing (H9) and the oracle; the
 * multi-block render against the multi-block oracle; depthless drawing each face of a full
 * interface once (MBO8, src/methods/mb_faces.c), with hidden cells beside the cuts too; tetra
 * split conforming across cuts at odd indices and reoriented blocks, contradicting seams counted
 * (MBO10, src/methods/mb_parity.c); bad arguments. */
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
#include "support/mb_split.h"
#include "support/testutil.h"
#include "methods/renderer_hooks.h" /* H9: the block-by-block drawing, measured against */
TU_STARTS_THREADS; /* the raster's and the oracle's threads (testutil.h T3) */

static cvr_grid *synth(const char *spec)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, spec, &g), CVR_OK);
    return g;
}

/* tests/support/mb_split.h's split, the blocks in grid order */
static cvr_multiblock *split(const cvr_grid *g, int ax, const int *cuts, int ncut)
{
    return tu_mb_split(g, ax, cuts, ncut, 0);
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
static void draw_how(const cvr_grid *g, const cvr_multiblock *mb, int blockwise, const cvr_tf *tf,
                     const cvr_camera *cam, const cvr_render_opts *ro, int threads, cvr_image *u8, cvr_image *f32,
                     cvr_mb_draw_info *info)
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
        cvr_status s = blockwise ? cvr__renderer_draw_multiblock_blocks(ctx, mb, ro->method, tf, ro, cam, threads, ra, info)
                                 : cvr_renderer_draw_multiblock(ctx, mb, ro->method, tf, ro, cam, threads, ra, info);
        if (s) print_message("%s\n", cvr_ctx_errmsg(ctx));
        assert_int_equal(s, CVR_OK);
        cvr_ctx_destroy(ctx);
    } else {
        cvr_renderer *r = NULL;
        assert_int_equal(cvr_renderer_create(NULL, g, ro->method, &r), CVR_OK);
        assert_int_equal(cvr_renderer_set_threads(r, threads), CVR_OK);
        assert_int_equal(cvr_renderer_set_view(r, cam, ro->order), CVR_OK);
        assert_int_equal(cvr_renderer_draw(r, tf, ro, ra, NULL), CVR_OK);
        if (info) { /* the one grid's counters, to compare with the blocks' sums */
            cvr_render_counters c;
            cvr_renderer_counters(r, &c);
            memset(info, 0, sizeof *info);
            info->blocks = 1;
            info->cells_drawn = c.cells_drawn;
            info->primitives = c.primitives;
        }
        cvr_renderer_destroy(r);
    }
    assert_int_equal(cvr_fb_to_image(NULL, fb, CVR_PIXEL_U8, u8), CVR_OK);
    assert_int_equal(cvr_fb_to_image(NULL, fb, CVR_PIXEL_F32, f32), CVR_OK);
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
}

/* Draw g whole (mb NULL) or mb in the order across blocks. */
static void draw(const cvr_grid *g, const cvr_multiblock *mb, const cvr_tf *tf, const cvr_camera *cam,
                 const cvr_render_opts *ro, int threads, cvr_image *u8, cvr_image *f32, cvr_mb_draw_info *info)
{
    draw_how(g, mb, 0, tf, cam, ro, threads, u8, f32, info);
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

/* g whole (ref NULL) or ref against mb, both in the order across blocks. */
static cmp compare_to(const cvr_grid *g, const cvr_multiblock *ref, const cvr_multiblock *mb, const cvr_camera *cam,
                      const cvr_render_opts *ro, int threads)
{
    cvr_tf *tf = tf_for(g);
    cvr_image a8 = {0, 0, CVR_PIXEL_U8, NULL, NULL}, af = a8, b8 = a8, bf = a8;
    draw(g, ref, tf, cam, ro, threads, &a8, &af, NULL);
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

/* Every mode, whole against blocks. expect_same: the order across blocks is the one grid's, so
 * every pixel sees the same fragments in the same order: each method gives the single grid's u8
 * bytes and f32 values exactly — depthless too, as each face of a full interface is drawn once,
 * by the cell that owns it in the one grid (MBO8; before it, drawn once per block: f32 RMSE
 * 0.0013-0.04). Otherwise every f32 RMSE is bounded by other_max. */
static void run_modes_to(const char *what, const cvr_grid *g, const cvr_multiblock *ref, const cvr_multiblock *mb,
                         const cvr_camera *cam, int threads, int expect_same, double other_max)
{
    for (int k = 0; k < NMODES; k += tu_thin()) { /* T1: every mode but under TSan (every 8th) */
        cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
        ro.method = modes[k].m;
        ro.blend = modes[k].blend;
        ro.vertex_colour = modes[k].vc;
        cmp c = compare_to(g, ref, mb, cam, &ro, threads);
        print_message("%s: %s/%s/%s: u8 %s, f32 rmse %.3g (lit %.3g)\n", what, cvr_method_name(ro.method),
                      cvr_blend_name(ro.blend), cvr_vertex_colour_name(ro.vertex_colour),
                      c.same_u8 ? "identical" : "differs", c.f32_rmse, c.lit);
        assert_true(c.lit > 0.01); /* the view sees the grid */
        if (expect_same) {
            assert_true(c.same_u8);
            assert_true(c.f32_rmse == 0.0);
        } else {
            assert_true(c.f32_rmse <= other_max);
        }
    }
}

static void run_modes(const char *what, const cvr_grid *g, const cvr_multiblock *mb, const cvr_camera *cam,
                      int threads, int expect_same, double other_max)
{
    run_modes_to(what, g, NULL, mb, cam, threads, expect_same, other_max);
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
        cvr_multiblock *mb = tu_mb_split(g, ax, cuts[ax], ncut[ax], ax == 1);
        char what[64];
        snprintf(what, sizeof what, "box 9x9x9 along %c%s", "ijk"[ax], ax == 1 ? " (blocks added front first)" : "");
        run_modes(what, g, mb, &cam, 1 + ax % 2, 1, 0.0);
        cvr_multiblock_destroy(mb);
    }
    cvr_grid_destroy(g);
}

/* The blocks' first cells are drawn back to front whatever order the blocks were added in (the
 * order across blocks starts at the farthest cell and, for a box cut along k seen from above or
 * below, reaches the blocks in depth order); the counters sum the blocks'. */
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
            cvr_multiblock *mb = tu_mb_split(g, 2, ck, 3, rev);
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
    run_modes("warped 9x9x9 along i, perspective", g, mb, &cam, 2, 1, 0.0);
    cvr_multiblock_destroy(mb);
    cvr_grid_destroy(g);
}

/* tetra's info.tet_nonconforming for mb (MBO10: the full interfaces whose splits still cross). */
static size_t tet_nonconforming(const cvr_grid *g, const cvr_multiblock *mb, const cvr_camera *cam)
{
    cvr_tf *tf = tf_for(g);
    cvr_image a8 = {0, 0, CVR_PIXEL_U8, NULL, NULL}, af = a8;
    cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
    ro.method = CVR_METHOD_TETRA;
    cvr_mb_draw_info info;
    draw(g, mb, tf, cam, &ro, 1, &a8, &af, &info);
    cvr_image_free(&a8);
    cvr_image_free(&af);
    cvr_tf_destroy(tf);
    return info.tet_nonconforming;
}

/* Tetra (the mean rule, with rules 2 the integral rule too) of ref (NULL: g whole) against mb:
 * the same u8 bytes and f32 values; the splits conform (none counted). */
static void tetra_same(const char *what, const cvr_grid *g, const cvr_multiblock *ref, const cvr_multiblock *mb,
                       const cvr_camera *cam, int threads, int rules)
{
    for (int v = 0; v < rules; v += tu_thin()) { /* T1: under TSan the mean rule only */
        cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
        ro.method = CVR_METHOD_TETRA;
        if (v) ro.blend = CVR_BLEND_MULTIPASS, ro.vertex_colour = CVR_VERTEX_INTEGRAL;
        cmp c = compare_to(g, ref, mb, cam, &ro, threads);
        print_message("%s: tetra/%s, %d thread(s): u8 %s, f32 rmse %.3g (lit %.3g)\n", what,
                      v ? "multipass/integral" : "linear/mean", threads, c.same_u8 ? "identical" : "differs",
                      c.f32_rmse, c.lit);
        assert_true(c.lit > 0.01);
        assert_true(c.same_u8 && c.f32_rmse == 0.0);
    }
    assert_int_equal(tet_nonconforming(g, mb, cam), 0);
}

/* MBO10 (src/methods/mb_parity.c): each block's split parity is offset by its origin's index
 * sum, so a cut at an odd index (block 1's cell (0,0,0) at parity 1 of the grid) splits every
 * cell as the one grid does: the one grid's bytes, along i, j and k, cuts odd and even, blocks
 * added front first too, 1 and 2 threads; the warped box under perspective. Before MBO10 each
 * block counted its parity from its own corner: box cut at i = 3, f32 RMSE 0.0162, u8 differs.
 * With the offset forced back to 0 (H12) the odd cut differs again: the test can fail. */
static void test_tetra_odd_cut(void **state)
{
    (void)state;
    cvr_grid *g = synth("box:9x9x9");
    static const int ci[1] = {3}, cj[2] = {3, 4}, ck[2] = {1, 4};
    const int *cuts[3] = {ci, cj, ck};
    const int ncut[3] = {1, 2, 2};
    cvr_camera cam;
    camera(g, 40, 36, 30.0, 20.0, 0.0, &cam);
    for (int ax = 0; ax < 3; ax++) {
        cvr_multiblock *mb = tu_mb_split(g, ax, cuts[ax], ncut[ax], ax == 2);
        char what[80];
        snprintf(what, sizeof what, "box 9x9x9 cut along %c at odd indices%s", "ijk"[ax],
                 ax == 2 ? " (blocks added front first)" : "");
        /* blocks added front first: block 0 is the grid's last slab, at an even offset (k = 4);
         * at an odd one every block would be split the other way round (the grid's offset 1) */
        tetra_same(what, g, NULL, mb, &cam, 1 + ax % 2, 2);
        cvr_multiblock_destroy(mb);
    }
    { /* H12 on the one grid: offset 1 is the other decomposition (the odd cut's old bytes), 0
       * the default's bytes again; a view set before the offset is dropped */
        cvr_tf *tf = tf_for(g);
        cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
        ro.method = CVR_METHOD_TETRA;
        cvr_image a8 = {0, 0, CVR_PIXEL_U8, NULL, NULL}, af = a8, b8 = a8, bf = a8;
        draw(g, NULL, tf, &cam, &ro, 1, &a8, &af, NULL);
        cvr_fb *fb = NULL;
        cvr_raster *ra = NULL;
        cvr_renderer *r = NULL;
        const size_t n = (size_t)cam.width * (size_t)cam.height * 4;
        assert_int_equal(cvr_fb_create(NULL, cam.width, cam.height, CVR_FB_BOTH, &fb), CVR_OK);
        assert_int_equal(cvr_raster_create(NULL, fb, &ra), CVR_OK);
        assert_int_equal(cvr_renderer_create(NULL, g, CVR_METHOD_TETRA, &r), CVR_OK);
        assert_int_equal(cvr_renderer_set_view(r, &cam, ro.order), CVR_OK);
        assert_int_equal(cvr__renderer_set_tet_parity(r, 2), CVR_ERR_ARG);
        assert_int_equal(cvr__renderer_set_tet_parity(r, 1), CVR_OK);
        assert_int_equal(cvr_renderer_draw(r, tf, &ro, ra, NULL), CVR_ERR_STATE); /* the view dropped */
        for (int p = 1; p >= 0; p--) {
            assert_int_equal(cvr__renderer_set_tet_parity(r, p), CVR_OK);
            assert_int_equal(cvr_renderer_set_view(r, &cam, ro.order), CVR_OK);
            cvr_fb_clear(fb, 0, 0, 0, 1);
            assert_int_equal(cvr_renderer_draw(r, tf, &ro, ra, NULL), CVR_OK);
            assert_int_equal(cvr_fb_to_image(NULL, fb, CVR_PIXEL_U8, &b8), CVR_OK);
            assert_int_equal(cvr_fb_to_image(NULL, fb, CVR_PIXEL_F32, &bf), CVR_OK);
            const double e = rmse(&af, &bf);
            print_message("box 9x9x9 whole, tetra parity offset %d: f32 rmse %.3g against offset 0\n", p, e);
            if (p) assert_true(memcmp(a8.u8, b8.u8, n) != 0 && e > 1e-4 && e <= 0.03);
            else assert_true(memcmp(a8.u8, b8.u8, n) == 0 && e == 0.0);
            cvr_image_free(&b8);
            cvr_image_free(&bf);
        }
        cvr_renderer_destroy(r);
        assert_int_equal(cvr_renderer_create(NULL, g, CVR_METHOD_SPLAT, &r), CVR_OK);
        assert_int_equal(cvr__renderer_set_tet_parity(r, 1), CVR_ERR_UNSUPPORTED); /* tetra's only */
        cvr_renderer_destroy(r);
        cvr_raster_destroy(ra);
        cvr_fb_destroy(fb);
        cvr_image_free(&a8);
        cvr_image_free(&af);
        cvr_tf_destroy(tf);
    }
    cvr_grid_destroy(g);
    g = synth("warped:9x9x9");
    static const int cw[1] = {5};
    cvr_multiblock *mb = split(g, 1, cw, 1);
    camera(g, 40, 36, 210.0, 35.0, 40.0, &cam);
    tetra_same("warped 9x9x9 cut along j at 5, perspective", g, NULL, mb, &cam, 2, 2);
    cvr_multiblock_destroy(mb);
    cvr_grid_destroy(g);
}

/* MBO10 on the O-grid and on reoriented blocks. ogrid 9x25x5 (24 cells around: the seam
 * conforms) in sectors cut at the odd j = 7 and 15: the bytes of the O-grid as one block (its
 * seam joined), nothing counted. ogrid 9x24x5 (23 cells around): its seam joins j = 0 to j = 23,
 * whose points differ in parity, so no offset conforms there: one interface counted as one block
 * (a face joined to itself, the crack at the seam) and as three sectors; the sectors are joined
 * through their cuts first (the interfaces taken by block gap, MBO10), so the crack stays at the
 * seam, as in the one block: the same bytes (before the gap order the BFS reached sector 2
 * through the seam and moved the crack to j = 15: f32 RMSE 0.00187). Box 9x8x9 cut at
 * i = 3 with block 1's points reversed along i (+i against +i) or j (+i against -i, the first
 * face axis reversed: MB2's orientation bit 1), each over an odd number of cells: the same
 * tetrahedra as the one grid and (measured) the same bytes, though the mirrored cells list their
 * corners in another order. The blunt fin cut along j at 11. */
static cvr_grid *mirrored(const cvr_grid *g, int ax); /* below, beside depthless's use */
static void test_tetra_ogrid_mirrored(void **state)
{
    (void)state;
    static const int cj[2] = {7, 15};
    cvr_camera cam;
    for (int t = 0; t < 2; t++) {
        cvr_grid *g = synth(t ? "ogrid:9x24x5" : "ogrid:9x25x5");
        cvr_multiblock *mb = split(g, 1, cj, 2), *one = split(g, 1, NULL, 0);
        camera(g, 40, 36, 90.0, 30.0, 0.0, &cam);
        const size_t n_one = tet_nonconforming(g, one, &cam), n_mb = tet_nonconforming(g, mb, &cam);
        print_message("%s: tetra nonconforming interfaces: %zu as one block, %zu in 3 sectors\n",
                      t ? "ogrid 9x24x5" : "ogrid 9x25x5", n_one, n_mb);
        assert_int_equal(n_one, (size_t)t);
        assert_int_equal(n_mb, (size_t)t);
        cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
        ro.method = CVR_METHOD_TETRA;
        cmp c = compare_to(g, one, mb, &cam, &ro, 2);
        print_message("  sectors against one block: tetra u8 %s, f32 rmse %.3g (lit %.3g)\n",
                      c.same_u8 ? "identical" : "differs", c.f32_rmse, c.lit);
        assert_true(c.lit > 0.01);
        assert_true(c.same_u8 && c.f32_rmse == 0.0);
        cvr_multiblock_destroy(one);
        cvr_multiblock_destroy(mb);
        cvr_grid_destroy(g);
    }
    cvr_grid *g = synth("box:9x8x9"); /* 5 and 7 cells along the mirrored axes: odd, so a reversal flips parity */
    camera(g, 40, 36, 30.0, 20.0, 0.0, &cam);
    for (int ax = 0; ax < 2; ax++) {
        cvr_multiblock *mb = NULL;
        assert_int_equal(cvr_multiblock_create(NULL, &mb), CVR_OK);
        cvr_grid *b0 = NULL, *b1 = NULL;
        const int lo0[3] = {0, 0, 0}, hi0[3] = {3, 7, 8}, lo1[3] = {3, 0, 0}, hi1[3] = {8, 7, 8};
        assert_int_equal(cvr_grid_extract(NULL, g, lo0, hi0, &b0), CVR_OK);
        assert_int_equal(cvr_grid_extract(NULL, g, lo1, hi1, &b1), CVR_OK);
        assert_int_equal(cvr_multiblock_add(NULL, mb, b0), CVR_OK);
        assert_int_equal(cvr_multiblock_add(NULL, mb, mirrored(b1, ax)), CVR_OK);
        cvr_grid_destroy(b1);
        assert_int_equal(cvr_multiblock_find_interfaces(NULL, mb), CVR_OK);
        cvr_mb_interface it;
        assert_int_equal(cvr_multiblock_interface(mb, 0, &it), CVR_OK);
        assert_int_equal(it.orientation, ax ? 2 : 0); /* +i/-i with j reversed (MB2), or +i/+i */
        char what[80];
        snprintf(what, sizeof what, "box 9x8x9 cut at i = 3, block 1 mirrored along %c", "ij"[ax]);
        tetra_same(what, g, NULL, mb, &cam, 1 + ax, 2);
        cvr_multiblock_destroy(mb);
    }
    cvr_grid_destroy(g);
    const char *xyz = tu_data_path(0, "bluntfinxyz.bin"), *q = tu_data_path(1, "bluntfinq.bin");
    if (!tu_file_exists(xyz) || !tu_file_exists(q)) {
        print_message("blunt fin not found: skipped\n");
        return;
    }
    g = NULL;
    assert_int_equal(cvr_plot3d_load(NULL, xyz, q, NULL, &g), CVR_OK);
    static const int cb[1] = {11};
    cvr_multiblock *mb = split(g, 1, cb, 1);
    camera(g, 48, 48, 210.0, 30.0, 0.0, &cam);
    tetra_same("blunt fin cut along j at 11", g, NULL, mb, &cam, 2, 1); /* the mean rule: time */
    cvr_multiblock_destroy(mb);
    cvr_grid_destroy(g);
}

/* The O-grid cut into three 120-degree sectors, against the O-grid as one block: both join the
 * seam (j = 0 against j = nj - 1, an interface of the one block with itself and of sector 2 with
 * sector 0), so the order across blocks has the same constraints and every method gives
 * the same bytes. Block by block (H9, MBO1-MBO4) the sectors' boxes overlap along x and y, no
 * plane orders them and at azimuth 90 two sectors interleave in depth (a ray through the hole
 * meets sector 0's wall in front of sector 1's, a ray beside it the other way round): one whole
 * sector drawn after the other was off by f32 RMSE 5.9e-5 (incoherent). The one grid itself does
 * not know its seam (the single-grid order leaves the seam's faces unconstrained): against it
 * the sectors differ, and the oracle says which is nearer (test_order_against_oracle). */
static void test_ogrid_sectors(void **state)
{
    (void)state;
    cvr_grid *g = synth("ogrid:9x25x5");
    static const int cj[2] = {8, 16};
    cvr_multiblock *mb = split(g, 1, cj, 2), *one = split(g, 1, NULL, 0);
    cvr_camera cam;
    camera(g, 40, 36, 90.0, 30.0, 0.0, &cam);
    run_modes_to("ogrid 9x25x5 in 3 sectors against it as one block, azimuth 90", g, one, mb, &cam, 2, 1, 0.0);
    cvr_multiblock_destroy(one);
    cvr_multiblock_destroy(mb);
    cvr_grid_destroy(g);
}

/* The order across blocks against the block-by-block drawing (H9), each against the O-grid as
 * one block (its seam joined: the order across blocks of one block) and the multi-block oracle
 * (f32 RGB RMSE; incoherent, exact, integral): the O-grid cut along i into an inner and an outer
 * ring (the outer ring is both in front of and behind the inner one from every view: no block
 * order is right) and into three sectors at azimuth 90. The order across blocks gives the one
 * block's bytes; block by block the rings differ from it by f32 RMSE 0.0065. Against the oracle
 * the wrong order happens to be nearer (measured 0.0696 against 0.0707 for the rings: the
 * method's own error, 0.07, dominates and the misordered layers partly offset it), so the image
 * RMSE does not judge the order: the ray check does (tests/test_multiblock_order.c
 * test_ogrid_rings: 4 ray violations over 6 views for the order across blocks, 34,226 and
 * 34,362 for the rings drawn one after the other). */
static void test_order_against_oracle(void **state)
{
    (void)state;
    cvr_grid *g = synth("ogrid:9x25x5");
    for (int t = 0; t < 2; t++) {
        static const int cj[2] = {8, 16}, ci[1] = {4};
        cvr_multiblock *mb = t ? split(g, 1, cj, 2) : split(g, 0, ci, 1), *one = split(g, 1, NULL, 0);
        cvr_camera cam;
        camera(g, 40, 36, t ? 90.0 : 30.0, 30.0, 0.0, &cam);
        cvr_tf *tf = tf_for(g);
        cvr_raycast_opts o = CVR_RAYCAST_OPTS_INIT;
        o.threads = 2;
        cvr_image truth = {0, 0, CVR_PIXEL_U8, NULL, NULL}, r8 = truth, rf = truth, a8 = truth, af = truth;
        cvr_raycast_stats st;
        assert_int_equal(cvr_multiblock_raycast_render(NULL, mb, tf, &cam, &o, &truth, &st), CVR_OK);
        cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
        ro.method = CVR_METHOD_INCOHERENT;
        ro.vertex_colour = CVR_VERTEX_INTEGRAL;
        ro.blend = CVR_BLEND_EXACT;
        cvr_mb_draw_info info;
        draw(g, one, tf, &cam, &ro, 2, &r8, &rf, NULL);
        const size_t nb = (size_t)cam.width * (size_t)cam.height * 4;
        double e[2], d[2];
        int same[2];
        size_t runs = 0;
        for (int how = 0; how < 2; how++) { /* the order across blocks, block by block */
            draw_how(g, mb, how, tf, &cam, &ro, 2, &a8, &af, &info);
            cvr_metrics m;
            assert_int_equal(cvr_image_metrics_channels(NULL, &af, &truth, 0.0, 3, &m), CVR_OK);
            e[how] = m.rmse[4];
            d[how] = rmse(&af, &rf);
            same[how] = memcmp(a8.u8, r8.u8, nb) == 0;
            if (how == 0) {
                assert_int_equal(info.components, 1);
                runs = info.runs;
                assert_true(runs >= (size_t)cvr_multiblock_num_blocks(mb));
            }
            cvr_image_free(&a8);
            cvr_image_free(&af);
        }
        print_message("%s: incoherent against the O-grid as one block: order across blocks u8 %s (f32 rmse %.3g, "
                      "%zu runs), block by block u8 %s (f32 rmse %.3g); against the oracle rgb rmse %.9g and %.9g\n",
                      t ? "ogrid 9x25x5 in 3 sectors, azimuth 90" : "ogrid 9x25x5 in 2 rings, azimuth 30",
                      same[0] ? "identical" : "differs", d[0], runs, same[1] ? "identical" : "differs", d[1], e[0],
                      e[1]);
        assert_true(same[0] && d[0] == 0.0);
        if (t == 0) assert_false(same[1]); /* the rings interleave: block by block is wrong */
        assert_true(e[0] > 0.0 && e[1] > 0.0);
        cvr_image_free(&truth);
        cvr_image_free(&r8);
        cvr_image_free(&rf);
        cvr_tf_destroy(tf);
        cvr_multiblock_destroy(one);
        cvr_multiblock_destroy(mb);
    }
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

/* H8's misuse is refused: runs outside a begun draw, a cell outside the grid, a second begin, a
 * draw or a new view while one is open (cell records are allowed in runs: MC2 uses them); a
 * draw in runs of the renderer's own order gives cvr_renderer_draw's bytes. */
static void test_run_hooks(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = synth("warped:6x6x6");
    cvr_camera cam;
    camera(g, 24, 24, 30.0, 20.0, 0.0, &cam);
    cvr_tf *tf = tf_for(g);
    cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
    ro.method = CVR_METHOD_INCOHERENT;
    uint8_t bytes[2][24 * 24 * 4];
    for (int how = 0; how < 2; how++) {
        cvr_fb *fb = NULL;
        cvr_raster *ra = NULL;
        assert_int_equal(cvr_fb_create(NULL, 24, 24, CVR_FB_U8, &fb), CVR_OK);
        assert_int_equal(cvr_raster_create(NULL, fb, &ra), CVR_OK);
        cvr_renderer *r = NULL;
        assert_int_equal(cvr_renderer_create(ctx, g, ro.method, &r), CVR_OK);
        assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
        if (how == 0) {
            assert_int_equal(cvr_renderer_draw(r, tf, &ro, ra, NULL), CVR_OK);
        } else {
            uint32_t bad = 999;
            assert_int_equal(cvr__renderer_run_cells(r, &bad, 1), CVR_ERR_STATE);
            assert_int_equal(cvr__renderer_run_end(r), CVR_ERR_STATE);
            assert_int_equal(cvr__renderer_run_begin(r, tf, &ro, ra), CVR_OK);
            assert_int_equal(cvr__renderer_run_begin(r, tf, &ro, ra), CVR_ERR_STATE);
            assert_int_equal(cvr_renderer_draw(r, tf, &ro, ra, NULL), CVR_ERR_STATE);
            assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_ERR_STATE);
            assert_int_equal(cvr__renderer_run_cells(r, &bad, 1), CVR_ERR_ARG);
            assert_non_null(strstr(cvr_ctx_errmsg(ctx), "outside the grid"));
            size_t n = 0;
            const uint32_t *cells = cvr_renderer_order(r, &n, NULL);
            assert_true(n > 10);
            assert_int_equal(cvr__renderer_run_cells(r, cells, 7), CVR_OK); /* two runs: the same sequence */
            assert_int_equal(cvr__renderer_run_cells(r, cells + 7, n - 7), CVR_OK);
            assert_int_equal(cvr__renderer_run_end(r), CVR_OK);
            cvr_render_counters c;
            cvr_renderer_counters(r, &c);
            assert_int_equal(c.cells_drawn + c.cells_skipped, n);
        }
        cvr_image im = {0, 0, CVR_PIXEL_U8, NULL, NULL};
        assert_int_equal(cvr_fb_to_image(NULL, fb, CVR_PIXEL_U8, &im), CVR_OK);
        memcpy(bytes[how], im.u8, sizeof bytes[how]);
        cvr_image_free(&im);
        cvr_renderer_destroy(r);
        cvr_raster_destroy(ra);
        cvr_fb_destroy(fb);
    }
    assert_memory_equal(bytes[0], bytes[1], sizeof bytes[0]);
    cvr_tf_destroy(tf);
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
    run_modes("blunt fin along k", g, mb, &cam, 2, 1, 0.0);
    cvr_multiblock_destroy(mb);
    cvr_grid_destroy(g);
}

/* The LOx post (its own seam along j; IBLANK) cut along j at uneven 25 and 51 and along i at 13:
 * every mode gives the one grid's bytes (issue 31 names the blunt fin, the post and the O-grid). */
static void test_post_split(void **state)
{
    (void)state;
    const char *xyz = tu_data_path(0, "postxyz.bin"), *q = tu_data_path(1, "postq.bin");
    if (!tu_file_exists(xyz) || !tu_file_exists(q)) {
        print_message("post not found: skipped\n");
        skip();
    }
    cvr_grid *g = NULL;
    cvr_plot3d_opts po = CVR_PLOT3D_OPTS_INIT;
    po.function = 153; /* the post's density is constant: function 153 as bench_peers.sh renders it */
    assert_int_equal(cvr_plot3d_load(NULL, xyz, q, &po, &g), CVR_OK);
    cvr_camera cam;
    camera(g, 40, 40, 120.0, 35.0, 0.0, &cam);
    static const int cj[2] = {25, 51}, ci[1] = {13};
    cvr_multiblock *mb = split(g, 1, cj, 2);
    run_modes("post along j", g, mb, &cam, 2, 1, 0.0);
    cvr_multiblock_destroy(mb);
    if (tu_thin() == 1) { /* T1: under make tsan (CVR_TEST_THIN) the cut along j only */
        mb = split(g, 0, ci, 1);
        run_modes("post along i", g, mb, &cam, 1, 1, 0.0);
        cvr_multiblock_destroy(mb);
    }
    cvr_grid_destroy(g);
}

/* Depthless (both variants) of g against g cut along axis ax at cuts[0 .. ncut) (MBO8: each face
 * of a full interface drawn once, by its one-grid owner), on 1 and 2 threads: the one grid's u8
 * bytes, f32 RMSE 0, and the same cells and primitives (the faces counted once). Returns the
 * primitives the one grid drew (the last variant's). */
static uint64_t depthless_same(const char *what, const cvr_grid *g, const cvr_multiblock *mb, const cvr_camera *cam)
{
    cvr_tf *tf = tf_for(g);
    uint64_t prims = 0;
    for (int t = 0; t < 4; t += tu_thin() < 4 ? 1 : 3) { /* T1: both variants, 1 and 2 threads (TSan: 2) */
        cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
        ro.method = CVR_METHOD_DEPTHLESS;
        ro.variant = (t & 1) ? CVR_DEPTHLESS_OPACITY : CVR_DEPTHLESS_ADDITIVE;
        const int threads = 1 + (t >> 1);
        cvr_image a8 = {0, 0, CVR_PIXEL_U8, NULL, NULL}, af = a8, b8 = a8, bf = a8;
        cvr_mb_draw_info one, many;
        draw(g, NULL, tf, cam, &ro, threads, &a8, &af, &one);
        draw(g, mb, tf, cam, &ro, threads, &b8, &bf, &many);
        const size_t n = (size_t)cam->width * (size_t)cam->height * 4;
        const int same = memcmp(a8.u8, b8.u8, n) == 0;
        const double e = rmse(&af, &bf);
        size_t lit = 0;
        for (size_t i = 0; i < n; i++) lit += i % 4 != 3 && a8.u8[i] > 0;
        print_message("%s: depthless %s, %d thread(s), %d blocks: u8 %s, f32 rmse %.3g; primitives %llu (one grid "
                      "%llu), %zu lit bytes\n",
                      what, (t & 1) ? "opacity" : "additive", threads, many.blocks, same ? "identical" : "differs", e,
                      (unsigned long long)many.primitives, (unsigned long long)one.primitives, lit);
        assert_true(lit > n / 20); /* the view sees the grid */
        assert_true(same);
        assert_true(e == 0.0);
        assert_true(many.cells_drawn == one.cells_drawn);
        assert_true(many.primitives == one.primitives);
        prims = one.primitives;
        cvr_image_free(&a8);
        cvr_image_free(&af);
        cvr_image_free(&b8);
        cvr_image_free(&bf);
    }
    cvr_tf_destroy(tf);
    return prims;
}

typedef struct dl_split {
    int ax, ncut, cuts[3];
} dl_split;

/* Depthless over point-matched splits of box, warped (perspective) and the blunt fin along i, j
 * and k into 2-4 blocks of uneven sizes: the one grid's bytes (depthless_same). Block by block
 * (H9, each block drawing its boundary faces: a shared face twice) the same split differs and
 * draws more primitives — what the comparison would catch. */
static void test_depthless_once(void **state)
{
    (void)state;
    static const dl_split synth_splits[3] = {{0, 1, {3}}, {1, 3, {2, 5, 6}}, {2, 2, {4, 7}}};
    static const dl_split fin_splits[3] = {{0, 2, {13, 27}}, {1, 1, {9}}, {2, 3, {5, 10, 21}}};
    const char *xyz = tu_data_path(0, "bluntfinxyz.bin"), *q = tu_data_path(1, "bluntfinq.bin");
    const int have_fin = tu_file_exists(xyz) && tu_file_exists(q);
    if (!have_fin) print_message("blunt fin not found: its splits skipped\n");
    for (int gi = 0; gi < 2 + have_fin; gi++) {
        cvr_grid *g = NULL;
        if (gi < 2) g = synth(gi ? "warped:9x9x9" : "box:9x9x9");
        else assert_int_equal(cvr_plot3d_load(NULL, xyz, q, NULL, &g), CVR_OK);
        cvr_camera cam;
        if (gi == 1) camera(g, 40, 36, 210.0, 35.0, 40.0, &cam);
        else camera(g, 48, 44, 210.0 - 180.0 * (gi == 0), 30.0, 0.0, &cam);
        for (int k = 0; k < 3; k++) {
            if (gi == 2 && tu_thin() > 1 && k != 2) continue; /* T1: under TSan the blunt fin along k only */
            const dl_split *sp = gi == 2 ? &fin_splits[k] : &synth_splits[k];
            cvr_multiblock *mb = split(g, sp->ax, sp->cuts, sp->ncut);
            char what[96];
            snprintf(what, sizeof what, "%s along %c in %d", gi == 2 ? "blunt fin" : gi ? "warped 9x9x9" : "box 9x9x9",
                     "ijk"[sp->ax], sp->ncut + 1);
            const uint64_t prims = depthless_same(what, g, mb, &cam);
            if (k == 1) { /* block by block: each shared face drawn by both blocks */
                cvr_tf *tf = tf_for(g);
                cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
                ro.method = CVR_METHOD_DEPTHLESS;
                cvr_image a8 = {0, 0, CVR_PIXEL_U8, NULL, NULL}, af = a8, b8 = a8, bf = a8;
                cvr_mb_draw_info info;
                draw(g, NULL, tf, &cam, &ro, 1, &a8, &af, NULL);
                draw_how(g, mb, 1, tf, &cam, &ro, 1, &b8, &bf, &info);
                const double e = rmse(&af, &bf);
                print_message("%s: depthless block by block (H9): f32 rmse %.3g, primitives %llu\n", what, e,
                              (unsigned long long)info.primitives);
                assert_true(e > 0.0);
                assert_true(info.primitives > prims);
                cvr_image_free(&a8);
                cvr_image_free(&af);
                cvr_image_free(&b8);
                cvr_image_free(&bf);
                cvr_tf_destroy(tf);
            }
            cvr_multiblock_destroy(mb);
        }
        cvr_grid_destroy(g);
    }
}

/* Hidden cells on both sides of the cuts (so owners and non-owners are missing in turn): a face
 * whose owner is not drawn is drawn by the other block's cell (MBO8), as D3 draws the face that
 * bounds the drawn region; the one grid's bytes again. */
static void test_depthless_hidden(void **state)
{
    (void)state;
    cvr_grid *g = synth("warped:9x9x9");
    uint8_t *hid = NULL;
    assert_int_equal(cvr_grid_enable_cell_hidden(NULL, g, &hid), CVR_OK);
    size_t nh = 0;
    for (int k = 0; k < 8; k++)
        for (int j = 0; j < 8; j++)
            for (int i = 0; i < 8; i++)
                if ((i == 2 || i == 3 || j == 4 || j == 5) && (i * 3 + j * 5 + k * 7) % 3 == 0)
                    hid[cvr_grid_cell_index(g, i, j, k)] = 1, nh++;
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    assert_true(nh > 20);
    cvr_camera cam;
    camera(g, 40, 36, 30.0, 20.0, 0.0, &cam);
    static const int ci[1] = {3}, cj[2] = {2, 5};
    for (int ax = 0; ax < 2; ax++) {
        cvr_multiblock *mb = ax ? split(g, 1, cj, 2) : split(g, 0, ci, 1);
        (void)depthless_same(ax ? "warped 9x9x9, hidden cells, along j in 3" : "warped 9x9x9, hidden cells, along i in 2",
                             g, mb, &cam);
        cvr_multiblock_destroy(mb);
    }
    cvr_grid_destroy(g);
}

/* A copy of g with axis ax's points in reverse order (left-handed cells). */
static cvr_grid *mirrored(const cvr_grid *g, int ax)
{
    int n[3];
    cvr_grid_dims(g, &n[0], &n[1], &n[2]);
    cvr_grid *m = NULL;
    assert_int_equal(cvr_grid_create(NULL, n[0], n[1], n[2], &m), CVR_OK);
    const double *sx = cvr_grid_xyz_const(g), *ss = cvr_grid_scalar_const(g);
    double *dx = cvr_grid_xyz(m), *ds = cvr_grid_scalar(m);
    for (int k = 0; k < n[2]; k++)
        for (int j = 0; j < n[1]; j++)
            for (int i = 0; i < n[0]; i++) {
                int q[3] = {i, j, k};
                q[ax] = n[ax] - 1 - q[ax];
                const size_t d = (size_t)i + (size_t)n[0] * ((size_t)j + (size_t)n[1] * (size_t)k);
                const size_t o = (size_t)q[0] + (size_t)n[0] * ((size_t)q[1] + (size_t)n[1] * (size_t)q[2]);
                for (int c = 0; c < 3; c++) dx[3 * d + (size_t)c] = sx[3 * o + (size_t)c];
                ds[d] = ss[o];
            }
    assert_int_equal(cvr_grid_finalize(NULL, m), CVR_OK);
    return m;
}

/* Interfaces other than a plain cut (MBO8's other owners and MBV2's orientation map): box 9x9x9
 * cut at i = 4, the second block's points reversed along i (the interface is +i against +i:
 * block 0's cell owns the face) or along j (+i against -i with the first face axis reversed:
 * the second block's cell owns it). Each face is still drawn once — the one grid's primitive
 * count — but the mirrored block's own faces belong to other cells (D3 in its indexing) and are
 * drawn at other places in the stream with other corner loops, so the float sums round
 * otherwise: f32 RMSE <= 1e-5 (measured 1.24e-6 additive, 1.57e-6 opacity, both mirrors) and u8
 * within one level (measured identical), where a shared face drawn twice costs 1e-2. */
static void test_depthless_mirrored(void **state)
{
    (void)state;
    cvr_grid *g = synth("box:9x9x9");
    cvr_camera cam;
    camera(g, 48, 44, 30.0, 20.0, 0.0, &cam);
    cvr_tf *tf = tf_for(g);
    for (int ax = 0; ax < 2; ax++) {
        cvr_multiblock *mb = NULL;
        assert_int_equal(cvr_multiblock_create(NULL, &mb), CVR_OK);
        cvr_grid *b0 = NULL, *b1 = NULL;
        const int lo0[3] = {0, 0, 0}, hi0[3] = {4, 8, 8}, lo1[3] = {4, 0, 0}, hi1[3] = {8, 8, 8};
        assert_int_equal(cvr_grid_extract(NULL, g, lo0, hi0, &b0), CVR_OK);
        assert_int_equal(cvr_grid_extract(NULL, g, lo1, hi1, &b1), CVR_OK);
        assert_int_equal(cvr_multiblock_add(NULL, mb, b0), CVR_OK);
        assert_int_equal(cvr_multiblock_add(NULL, mb, mirrored(b1, ax)), CVR_OK);
        cvr_grid_destroy(b1);
        assert_int_equal(cvr_multiblock_find_interfaces(NULL, mb), CVR_OK);
        cvr_mb_interface it;
        assert_int_equal(cvr_multiblock_num_interfaces(mb), 1);
        assert_int_equal(cvr_multiblock_interface(mb, 0, &it), CVR_OK);
        assert_int_equal(it.face_a, 1);
        assert_int_equal(it.face_b, ax ? 0 : 1);
        assert_true(it.matched == it.points);
        for (int v = 0; v < 2; v++) {
            cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
            ro.method = CVR_METHOD_DEPTHLESS;
            ro.variant = v ? CVR_DEPTHLESS_OPACITY : CVR_DEPTHLESS_ADDITIVE;
            cvr_image a8 = {0, 0, CVR_PIXEL_U8, NULL, NULL}, af = a8, b8 = a8, bf = a8;
            cvr_mb_draw_info one, many;
            draw(g, NULL, tf, &cam, &ro, 1, &a8, &af, &one);
            draw(g, mb, tf, &cam, &ro, 1, &b8, &bf, &many);
            const size_t n = (size_t)cam.width * (size_t)cam.height * 4;
            int maxd = 0;
            for (size_t i = 0; i < n; i++) {
                const int d = abs((int)a8.u8[i] - (int)b8.u8[i]);
                maxd = d > maxd ? d : maxd;
            }
            const double e = rmse(&af, &bf);
            print_message("box 9x9x9, second block mirrored along %c (interface +i/%ci, orientation %d): depthless "
                          "%s: u8 max difference %d, f32 rmse %.3g; primitives %llu (one grid %llu)\n",
                          "ij"[ax], ax ? '-' : '+', it.orientation, v ? "opacity" : "additive", maxd, e,
                          (unsigned long long)many.primitives, (unsigned long long)one.primitives);
            assert_true(many.primitives == one.primitives);
            assert_true(e <= 1e-5);
            assert_true(maxd <= 1);
            cvr_image_free(&a8);
            cvr_image_free(&af);
            cvr_image_free(&b8);
            cvr_image_free(&bf);
        }
        cvr_multiblock_destroy(mb);
    }
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
}

/* H10's misuse is refused: faces to skip outside a draw in runs, or for another method. */
static void test_skip_faces_hook(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = synth("box:4x4x4");
    cvr_camera cam;
    camera(g, 16, 16, 30.0, 20.0, 0.0, &cam);
    cvr_tf *tf = tf_for(g);
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    assert_int_equal(cvr_fb_create(NULL, 16, 16, CVR_FB_U8, &fb), CVR_OK);
    assert_int_equal(cvr_raster_create(NULL, fb, &ra), CVR_OK);
    uint8_t mask[27] = {0};
    for (int m = 0; m < 2; m++) {
        cvr_renderer *r = NULL;
        cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
        ro.method = m ? CVR_METHOD_SPLAT : CVR_METHOD_DEPTHLESS;
        assert_int_equal(cvr_renderer_create(ctx, g, ro.method, &r), CVR_OK);
        assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
        assert_int_equal(cvr__renderer_run_skip_faces(r, mask), CVR_ERR_STATE);
        assert_int_equal(cvr__renderer_run_ready(r, 0), 0); /* no draw open */
        assert_int_equal(cvr__renderer_run_begin(r, tf, &ro, ra), CVR_OK);
        assert_int_equal(cvr__renderer_run_ready(r, 0), 1);
        assert_int_equal(cvr__renderer_run_ready(r, 27), 0); /* outside the grid */
        assert_int_equal(cvr__renderer_run_skip_faces(r, mask), m ? CVR_ERR_UNSUPPORTED : CVR_OK);
        if (m) assert_non_null(strstr(cvr_ctx_errmsg(ctx), "depthless only"));
        assert_int_equal(cvr__renderer_run_skip_faces(r, NULL), CVR_OK);
        assert_int_equal(cvr__renderer_run_end(r), CVR_OK);
        cvr_renderer_destroy(r);
    }
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_box_split),      cmocka_unit_test(test_block_order),
        cmocka_unit_test(test_warped_split),   cmocka_unit_test(test_tetra_odd_cut),
        cmocka_unit_test(test_tetra_ogrid_mirrored),
        cmocka_unit_test(test_ogrid_sectors),  cmocka_unit_test(test_order_against_oracle),
        cmocka_unit_test(test_against_oracle),
        cmocka_unit_test(test_bad_arguments),  cmocka_unit_test(test_run_hooks),
        cmocka_unit_test(test_bluntfin_split), cmocka_unit_test(test_post_split), cmocka_unit_test(test_depthless_once),
        cmocka_unit_test(test_depthless_hidden), cmocka_unit_test(test_depthless_mirrored),
        cmocka_unit_test(test_skip_faces_hook),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
