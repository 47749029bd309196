/* test_multiblock_kept.c — the multi-block renderer kept from view to view (H11 of
 * src/methods/renderer_hooks.h, src/methods/renderer_multiblock.c) and the renderer without an
 * order of its own (H8b, src/methods/renderer.c), issue 31's speed and memory work: a kept
 * renderer gives cvr_renderer_draw_multiblock's bytes, info and cell records at every view, for
 * every method, on 1 and 3 threads; an orderless renderer drawn after the public set_view gives
 * an ordinary renderer's bytes; misuse is refused; a long run drawn in parallel (H8d) and short
 * ones on one thread give the same bytes. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "cvr.h"
#include <stdlib.h>
#include <string.h>
#include "support/mb_split.h"
#include "support/testutil.h"
#include "methods/renderer_hooks.h" /* H8b, H11 */
TU_STARTS_THREADS; /* the raster's and the renderers' threads (testutil.h T3) */

#define W 40
#define H 32

static cvr_grid *synth(const char *spec)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, spec, &g), CVR_OK);
    return g;
}

static void camera(const cvr_grid *g, double az, double el, double fov, cvr_camera *cam)
{
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    double lo[3], hi[3];
    vp.width = W, vp.height = H, vp.azimuth = az, vp.elevation = el, vp.fov = fov;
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

/* A raster on a fresh u8 framebuffer, cleared. */
static cvr_raster *raster_on(cvr_fb **fb, int threads)
{
    cvr_raster *ra = NULL;
    assert_int_equal(cvr_fb_create(NULL, W, H, CVR_FB_U8, fb), CVR_OK);
    assert_int_equal(cvr_raster_create(NULL, *fb, &ra), CVR_OK);
    assert_int_equal(cvr_raster_threads(ra, threads), CVR_OK);
    cvr_fb_clear(*fb, 0, 0, 0, 1);
    return ra;
}

static double lit(const uint8_t *px)
{
    size_t n = 0;
    for (size_t i = 0; i < (size_t)W * H; i++) n += px[4 * i] || px[4 * i + 1] || px[4 * i + 2];
    return (double)n / ((double)W * H);
}

/* Every method, three views (one perspective), 1 and 3 threads: one kept renderer per method and
 * thread count against a cvr_renderer_draw_multiblock per view; the bytes, the info's counts and
 * (one thread) the cell records equal. */
static void test_kept_views(void **state)
{
    (void)state;
    cvr_grid *g = synth("warped:9x8x7");
    cvr_multiblock *mb = tu_mb_split8(g);
    cvr_tf *tf = tf_for(g);
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    static const double views[3][3] = {{30, 20, 0}, {-120, 35, 0}, {200, -25, 40}};
    const int nthreads[2] = {1, 3};
    for (int ti = 0; ti < 2; ti++)
        for (int m = 0; m < CVR_METHOD_COUNT; m += ti ? tu_thin() : 1) {
            const int threads = nthreads[ti];
            cvr__mb_renderer *mr = NULL;
            assert_int_equal(cvr__mb_renderer_create(ctx, mb, (cvr_method_id)m, threads, &mr), CVR_OK);
            for (int v = 0; v < 3; v++) {
                cvr_camera cam;
                camera(g, views[v][0], views[v][1], views[v][2], &cam);
                cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
                ro.method = (cvr_method_id)m;
                cvr_fb *fa = NULL, *fk = NULL;
                cvr_raster *ra = raster_on(&fa, threads), *rk = raster_on(&fk, threads);
                cvr_mb_draw_info ia, ik;
                cvr_mb_cells *ca = NULL, *ck = NULL;
                assert_int_equal(cvr_mb_cells_create(NULL, &ca), CVR_OK);
                assert_int_equal(cvr_mb_cells_create(NULL, &ck), CVR_OK);
                if (threads == 1)
                    assert_int_equal(cvr_renderer_draw_multiblock_recorded(ctx, mb, ro.method, tf, &ro, &cam, threads,
                                                                           ra, &ia, ca),
                                     CVR_OK);
                else
                    assert_int_equal(cvr_renderer_draw_multiblock(ctx, mb, ro.method, tf, &ro, &cam, threads, ra, &ia),
                                     CVR_OK);
                assert_int_equal(cvr__mb_renderer_set_view(mr, &cam, ro.order), CVR_OK);
                assert_int_equal(cvr__mb_renderer_draw(mr, tf, &ro, rk, &ik, threads == 1 ? ck : NULL), CVR_OK);
                const uint8_t *pa = cvr_fb_u8(fa), *pk = cvr_fb_u8(fk);
                assert_true(lit(pa) > 0.05); /* the view sees the grid */
                assert_memory_equal(pa, pk, (size_t)W * H * 4);
                assert_int_equal(ia.blocks, 8);
                assert_int_equal(ik.blocks, ia.blocks);
                assert_int_equal(ik.cells_drawn, ia.cells_drawn);
                assert_int_equal(ik.cells_skipped, ia.cells_skipped);
                assert_int_equal(ik.primitives, ia.primitives);
                assert_int_equal(ik.runs, ia.runs);
                assert_int_equal(ik.cycles, ia.cycles);
                assert_int_equal(ik.components, ia.components);
                assert_memory_equal(ik.order, ia.order, sizeof ia.order);
                assert_int_equal(cvr_mb_cells_count(ck), cvr_mb_cells_count(ca));
                if (threads == 1) {
                    assert_true(cvr_mb_cells_count(ca) > 0);
                    for (size_t i = 0; i < cvr_mb_cells_count(ca); i += 7) {
                        cvr_mb_cell a, k;
                        assert_int_equal(cvr_mb_cells_get(ca, i, &a), CVR_OK);
                        assert_int_equal(cvr_mb_cells_get(ck, i, &k), CVR_OK);
                        assert_memory_equal(&a, &k, sizeof a);
                    }
                }
                cvr_mb_cells_destroy(ca);
                cvr_mb_cells_destroy(ck);
                cvr_raster_destroy(ra);
                cvr_raster_destroy(rk);
                cvr_fb_destroy(fa);
                cvr_fb_destroy(fk);
            }
            cvr__mb_renderer_destroy(mr);
        }
    cvr_ctx_destroy(ctx);
    cvr_tf_destroy(tf);
    cvr_multiblock_destroy(mb);
    cvr_grid_destroy(g);
}

/* H8b: an orderless renderer after the public set_view (its order made then) draws an ordinary
 * renderer's bytes; the given order's bad cells and misuse of H11 are refused. */
static void test_orderless_and_misuse(void **state)
{
    (void)state;
    cvr_grid *g = synth("warped:7x6x5");
    cvr_tf *tf = tf_for(g);
    cvr_camera cam;
    camera(g, 30, 20, 0, &cam);
    cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
    ro.method = CVR_METHOD_TETRA;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_renderer *r0 = NULL, *r1 = NULL;
    assert_int_equal(cvr_renderer_create(ctx, g, ro.method, &r0), CVR_OK);
    assert_int_equal(cvr__renderer_create_orderless(ctx, g, ro.method, &r1), CVR_OK);
    cvr_fb *f0 = NULL, *f1 = NULL;
    cvr_raster *a0 = raster_on(&f0, 1), *a1 = raster_on(&f1, 1);
    assert_int_equal(cvr_renderer_draw(r1, tf, &ro, a1, NULL), CVR_ERR_STATE); /* no view yet */
    assert_int_equal(cvr_renderer_set_view(r0, &cam, ro.order), CVR_OK);
    assert_int_equal(cvr_renderer_set_view(r1, &cam, ro.order), CVR_OK);
    assert_int_equal(cvr_renderer_draw(r0, tf, &ro, a0, NULL), CVR_OK);
    assert_int_equal(cvr_renderer_draw(r1, tf, &ro, a1, NULL), CVR_OK);
    assert_true(lit(cvr_fb_u8(f0)) > 0.05);
    assert_memory_equal(cvr_fb_u8(f0), cvr_fb_u8(f1), (size_t)W * H * 4);
    /* the given order: r0's own, accepted; cells outside the grid, too many cells, NULL refused */
    size_t count = 0;
    const uint32_t *own = cvr_renderer_order(r0, &count, NULL);
    assert_true(count > 0 && count <= cvr_grid_num_cells(g));
    uint32_t *cells = malloc((count + 1) * sizeof *cells);
    assert_non_null(cells);
    memcpy(cells, own, count * sizeof *cells);
    assert_int_equal(cvr__renderer_set_view_cells(r1, &cam, cells, count), CVR_OK);
    cvr_fb_clear(f1, 0, 0, 0, 1);
    assert_int_equal(cvr_renderer_draw(r1, tf, &ro, a1, NULL), CVR_OK);
    assert_memory_equal(cvr_fb_u8(f0), cvr_fb_u8(f1), (size_t)W * H * 4);
    cells[count / 2] = (uint32_t)cvr_grid_num_cells(g);
    assert_int_equal(cvr__renderer_set_view_cells(r1, &cam, cells, count), CVR_ERR_ARG);
    assert_int_equal(cvr_renderer_draw(r1, tf, &ro, a1, NULL), CVR_ERR_STATE); /* the failed view is no view */
    assert_int_equal(cvr__renderer_set_view_cells(r1, &cam, cells, cvr_grid_num_cells(g) + 1), CVR_ERR_ARG);
    assert_int_equal(cvr__renderer_set_view_cells(r1, &cam, NULL, 3), CVR_ERR_ARG);
    assert_int_equal(cvr__renderer_set_view_cells(r1, NULL, cells, 0), CVR_ERR_ARG);
    free(cells);
    /* H11 misuse */
    cvr_multiblock *mb = tu_mb_split8(g), *empty = NULL;
    assert_int_equal(cvr_multiblock_create(NULL, &empty), CVR_OK);
    cvr__mb_renderer *mr = NULL;
    assert_int_equal(cvr__mb_renderer_create(ctx, NULL, ro.method, 1, &mr), CVR_ERR_ARG);
    assert_int_equal(cvr__mb_renderer_create(ctx, empty, ro.method, 1, &mr), CVR_ERR_ARG);
    assert_null(mr);
    assert_int_equal(cvr__mb_renderer_create(ctx, mb, CVR_METHOD_COUNT, 1, &mr), CVR_ERR_ARG);
    assert_int_equal(cvr__mb_renderer_create(ctx, mb, ro.method, -1, &mr), CVR_ERR_ARG);
    assert_null(mr);
    assert_int_equal(cvr__mb_renderer_create(ctx, mb, ro.method, 1, &mr), CVR_OK);
    assert_int_equal(cvr__mb_renderer_draw(mr, tf, &ro, a1, NULL, NULL), CVR_ERR_STATE); /* no view yet */
    assert_int_equal(cvr__mb_renderer_set_view(mr, NULL, ro.order), CVR_ERR_ARG);
    assert_int_equal(cvr__mb_renderer_set_view(mr, &cam, ro.order), CVR_OK);
    assert_int_equal(cvr__mb_renderer_draw(mr, NULL, &ro, a1, NULL, NULL), CVR_ERR_ARG);
    ro.blend = CVR_BLEND_EXACT; /* a u8-only raster: refused by the first block's draw, named */
    assert_int_equal(cvr__mb_renderer_draw(mr, tf, &ro, a1, NULL, NULL), CVR_ERR_UNSUPPORTED);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "block 0 of 8"));
    ro.blend = CVR_BLEND_LINEAR;
    assert_int_equal(cvr__mb_renderer_draw(mr, tf, &ro, a1, NULL, NULL), CVR_OK); /* usable after the refusal */
    cvr__mb_renderer_destroy(mr);
    cvr__mb_renderer_destroy(NULL);
    cvr_multiblock_destroy(empty);
    cvr_multiblock_destroy(mb);
    cvr_raster_destroy(a0);
    cvr_raster_destroy(a1);
    cvr_fb_destroy(f0);
    cvr_fb_destroy(f1);
    cvr_renderer_destroy(r0);
    cvr_renderer_destroy(r1);
    cvr_ctx_destroy(ctx);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
}

/* H8d: a run of 4,096 cells or more takes the parallel draw (MS11), shorter ones the caller's
 * thread: a one-block grid (one run of 4,693 cells) and the same grid in 8 blocks (short runs) on
 * 3 raster threads give the one-thread bytes and the one grid's. */
static void test_long_run_parallel(void **state)
{
    (void)state;
    cvr_grid *g = synth("warped:20x20x14");
    cvr_multiblock *one = NULL, *eight = tu_mb_split8(g);
    cvr_grid *copy = synth("warped:20x20x14");
    assert_int_equal(cvr_multiblock_create(NULL, &one), CVR_OK);
    assert_int_equal(cvr_multiblock_add(NULL, one, copy), CVR_OK);
    cvr_tf *tf = tf_for(g);
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    double lo[3], hi[3];
    vp.width = 64, vp.height = 64, vp.azimuth = 30, vp.elevation = 20;
    cvr_grid_bounds(g, lo, hi);
    cvr_camera cam;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &cam), CVR_OK);
    cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
    ro.method = CVR_METHOD_FACES_DEPTH;
    uint8_t *px[5];
    for (int k = 0; k < 5; k++) { /* the one grid; one block on 1 and 3 threads; 8 blocks on 1 and 3 */
        const int threads = k == 0 ? 1 : (k & 1) ? 1 : 3;
        cvr_fb *fb = NULL;
        cvr_raster *ra = NULL;
        assert_int_equal(cvr_fb_create(NULL, 64, 64, CVR_FB_U8, &fb), CVR_OK);
        assert_int_equal(cvr_raster_create(NULL, fb, &ra), CVR_OK);
        assert_int_equal(cvr_raster_threads(ra, threads), CVR_OK);
        cvr_fb_clear(fb, 0, 0, 0, 1);
        if (k == 0) {
            cvr_renderer *r = NULL;
            assert_int_equal(cvr_renderer_create(NULL, g, ro.method, &r), CVR_OK);
            assert_int_equal(cvr_renderer_set_view(r, &cam, ro.order), CVR_OK);
            assert_int_equal(cvr_renderer_draw(r, tf, &ro, ra, NULL), CVR_OK);
            cvr_renderer_destroy(r);
        } else {
            cvr_mb_draw_info info;
            assert_int_equal(cvr_renderer_draw_multiblock(NULL, k < 3 ? one : eight, ro.method, tf, &ro, &cam, threads,
                                                          ra, &info),
                             CVR_OK);
            if (k < 3) assert_int_equal(info.runs, 1);
            else assert_true(info.runs > 8);
            assert_true(info.cells_drawn >= 4096);
        }
        px[k] = malloc((size_t)64 * 64 * 4);
        assert_non_null(px[k]);
        memcpy(px[k], cvr_fb_u8(fb), (size_t)64 * 64 * 4);
        cvr_raster_destroy(ra);
        cvr_fb_destroy(fb);
    }
    size_t lit_px = 0;
    for (size_t i = 0; i < (size_t)64 * 64; i++) lit_px += px[0][4 * i] != 0;
    assert_true(lit_px > 64 * 64 / 10);
    for (int k = 1; k < 5; k++) assert_memory_equal(px[0], px[k], (size_t)64 * 64 * 4);
    for (int k = 0; k < 5; k++) free(px[k]);
    cvr_tf_destroy(tf);
    cvr_multiblock_destroy(one);
    cvr_multiblock_destroy(eight);
    cvr_grid_destroy(g);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_kept_views),
        cmocka_unit_test(test_orderless_and_misuse),
        cmocka_unit_test(test_long_run_parallel),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
