/* test_raster_trace.c — precision tracing of the emulated VGX pipeline (src/raster/raster_trace.c,
 * R23-R26): the fragments of one pixel listed exactly and in drawing order on hand-built
 * primitives, the lost flags on a case known to lose, the lost-fragment map against the lost
 * counter, neither made without both buffers (R25b, R26b), image bytes and counters identical with the trace on and off for every blend the
 * methods use (and points, lines, meshes, dithering, exact alpha) in every framebuffer mode,
 * the same map and records for 1 and 2 threads, truncation, scripts, errors; and the renderer's
 * cell record (MS7) that names the cell of each primitive. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cvr.h"
#include "raster/raster_internal.h"
#include "support/method_fixture.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

static uint64_t rng;
static uint32_t next(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (uint32_t)(rng >> 16);
}
static double unit(void) { return (next() & 0xFFFFFF) / 16777216.0; }

static cvr_vertex V(double x, double y, double r, double g, double b, double a)
{
    cvr_vertex v = {(float)x, (float)y, 0.0f, (float)r, (float)g, (float)b, (float)a};
    return v;
}

typedef struct rig {
    cvr_ctx *ctx;
    cvr_fb *fb;
    cvr_raster *r;
    cvr_trace *t;
} rig;

static void rig_open(rig *g, int w, int h, cvr_fb_mode mode, int threads, const cvr_trace_opts *to)
{
    memset(g, 0, sizeof *g);
    assert_int_equal(cvr_ctx_create(&g->ctx), CVR_OK);
    assert_int_equal(cvr_fb_create(g->ctx, w, h, mode, &g->fb), CVR_OK);
    assert_int_equal(cvr_raster_create(g->ctx, g->fb, &g->r), CVR_OK);
    assert_int_equal(cvr_raster_threads(g->r, threads), CVR_OK);
    cvr__raster_count_lost(g->r, 1); /* R16c: the fast walks count lost for cvr__raster_stats_raw */
    if (to) {
        assert_int_equal(cvr_trace_create(g->ctx, to, &g->t), CVR_OK);
        assert_int_equal(cvr_raster_set_trace(g->r, g->t), CVR_OK);
    }
}
static void rig_close(rig *g)
{
    cvr_raster_destroy(g->r);
    cvr_trace_destroy(g->t);
    cvr_fb_destroy(g->fb);
    cvr_ctx_destroy(g->ctx);
}
static cvr_trace_opts probe_at(int x, int y, int map)
{
    cvr_trace_opts o = CVR_TRACE_OPTS_INIT;
    o.lost_map = map;
    o.probe = 1;
    o.probe_x = x;
    o.probe_y = y;
    return o;
}
static uint64_t map_sum(const cvr_trace *t)
{
    int w, h;
    const uint32_t *m = cvr_trace_lost_map(t, &w, &h);
    assert_non_null(m);
    uint64_t s = 0;
    for (size_t i = 0; i < (size_t)w * (size_t)h; i++) s += m[i];
    return s;
}

/* Each record's "before" is the previous record's "after", the first one's the clear colour,
 * the last one's "after" the pixel as drawn. */
static void check_chain(const rig *g, const cvr_trace_probe *p, const uint8_t clear8[4], const float clearf[4])
{
    int w, h;
    cvr_fb_size(g->fb, &w, &h);
    const size_t pix = (size_t)p->y * (size_t)w + (size_t)p->x;
    const uint8_t *u8 = cvr_fb_u8(g->fb);
    const float *f32 = cvr_fb_f32(g->fb);
    for (size_t k = 0; k < p->kept; k++) {
        const cvr_trace_frag *f = &p->frag[k];
        if (u8) assert_memory_equal(f->before8, k ? p->frag[k - 1].after8 : clear8, 4);
        if (f32) assert_memory_equal(f->beforef, k ? p->frag[k - 1].afterf : clearf, sizeof f->beforef);
        if (k) assert_true(f->primitive >= p->frag[k - 1].primitive);
    }
    if (p->kept && p->kept == p->fragments) {
        if (u8) assert_memory_equal(p->frag[p->kept - 1].after8, u8 + 4 * pix, 4);
        if (f32) assert_memory_equal(p->frag[p->kept - 1].afterf, f32 + 4 * pix, 16);
    }
}

/* Hand-built primitives over pixel (3, 3) of an 8 x 8 framebuffer, some covering it and some
 * not: the probe lists exactly the covering ones, numbered by submission (R24), with their
 * colours as the blender saw them. */
static void test_fragments_listed_in_order(void **state)
{
    (void)state;
    for (int t = 1; t <= 2; t++) {
        cvr_trace_opts to = probe_at(3, 3, 1);
        rig g;
        rig_open(&g, 8, 8, CVR_FB_BOTH, t, &to);
        cvr_raster_blend(g.r, CVR_BF_SA, CVR_BF_MSA);
        cvr_vertex a[3] = {V(0, 0, 1, 0, 0, 0.5), V(8, 0, 1, 0, 0, 0.5), V(0, 8, 1, 0, 0, 0.5)}; /* covers (3,3) */
        cvr_vertex b[3] = {V(5, 5, 0, 1, 0, 1), V(8, 5, 0, 1, 0, 1), V(8, 8, 0, 1, 0, 1)};       /* does not */
        cvr_vertex p = V(3.5, 3.5, 0, 0, 1, 0.25);                                             /* point on it */
        cvr_vertex q[4] = {V(2, 2, 1, 1, 1, 1), V(6, 2, 1, 1, 1, 1), V(6, 6, 1, 1, 1, 1), V(2, 6, 1, 1, 1, 1)};
        cvr_vertex l0 = V(0, 3.5, 0.2, 0.4, 0.6, 0.8), l1 = V(8, 3.5, 0.2, 0.4, 0.6, 0.8); /* row 3 */
        cvr_vertex l2 = V(0, 6.5, 1, 1, 1, 1), l3 = V(8, 6.5, 1, 1, 1, 1);                 /* row 6 */
        assert_int_equal(cvr_raster_triangle(g.r, &a[0], &a[1], &a[2]), CVR_OK); /* 0 */
        assert_int_equal(cvr_raster_triangle(g.r, &b[0], &b[1], &b[2]), CVR_OK); /* 1 */
        assert_int_equal(cvr_raster_point(g.r, &p), CVR_OK);                      /* 2 */
        cvr_raster_blend(g.r, CVR_BF_ONE, CVR_BF_ZERO);
        assert_int_equal(cvr_raster_quad(g.r, q), CVR_OK);                        /* 3 */
        cvr_raster_blend(g.r, CVR_BF_SA, CVR_BF_MSA);
        assert_int_equal(cvr_raster_line(g.r, &l0, &l1), CVR_OK);                 /* 4 */
        assert_int_equal(cvr_raster_line(g.r, &l2, &l3), CVR_OK);                 /* 5 */
        assert_int_equal(cvr_raster_primitive_count(g.r), 6);
        assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
        cvr_trace_probe pr;
        assert_int_equal(cvr_trace_get_probe(g.t, &pr), CVR_OK);
        assert_int_equal(pr.x, 3);
        assert_int_equal(pr.y, 3);
        assert_int_equal(pr.fragments, 4);
        assert_int_equal(pr.kept, 4);
        assert_int_equal(pr.nomem, 0);
        static const uint64_t want[4] = {0, 2, 3, 4};
        for (int k = 0; k < 4; k++) assert_int_equal(pr.frag[k].primitive, want[k]);
        /* the blender's view: vertex colours (flat primitives: the 8-bit value is R5's) */
        static const uint8_t s0[4] = {255, 0, 0, 128}, s1[4] = {0, 0, 255, 64}, s2[4] = {255, 255, 255, 255},
                             s3[4] = {51, 102, 153, 204};
        assert_memory_equal(pr.frag[0].src8, s0, 4);
        assert_memory_equal(pr.frag[1].src8, s1, 4);
        assert_memory_equal(pr.frag[2].src8, s2, 4);
        assert_memory_equal(pr.frag[3].src8, s3, 4);
        assert_true(pr.frag[0].srcf[0] == 1.0f && pr.frag[0].srcf[3] == 0.5f);
        assert_int_equal(pr.frag[2].src_factor, CVR_BF_ONE);
        assert_int_equal(pr.frag[2].dst_factor, CVR_BF_ZERO);
        assert_int_equal(pr.frag[3].src_factor, CVR_BF_SA);
        assert_int_equal(pr.frag[3].dst_factor, CVR_BF_MSA);
        /* after the opaque quad (ONE, ZERO) the pixel is white in both buffers */
        static const uint8_t white[4] = {255, 255, 255, 255};
        static const float whitef[4] = {1, 1, 1, 1};
        assert_memory_equal(pr.frag[2].after8, white, 4);
        assert_memory_equal(pr.frag[2].afterf, whitef, sizeof whitef);
        static const uint8_t z8[4] = {0, 0, 0, 0};
        static const float zf[4] = {0, 0, 0, 0};
        check_chain(&g, &pr, z8, zf);
        for (int k = 0; k < 4; k++) assert_int_equal(pr.frag[k].lost, 0);
        rig_close(&g);
    }
}

/* The 8-bit case of test_raster.c's lost counter: white at alpha 1/255 over black, 1000 tiny
 * triangles on pixel (3, 3). The first 128 layers add 1 each, the other 872 are lost: with both
 * buffers the probe says which, the map holds 872 there and nothing elsewhere. With one buffer
 * (R16b) the raster does not count the loss, and neither does the trace: no map (R25b), every
 * flag CVR_TRACE_LOST_NOT_COUNTED (R26b), the same pixel values. */
static void test_lost_flags(void **state)
{
    (void)state;
    for (int t = 1; t <= 2; t++) {
        cvr_trace_opts to = probe_at(3, 3, 1);
        rig g;
        rig_open(&g, 8, 40, CVR_FB_BOTH, t, &to);
        cvr_raster_blend(g.r, CVR_BF_SA, CVR_BF_MSA);
        const double a = 1.0 / 255;
        for (int k = 0; k < 1000; k++) {
            cvr_vertex v[3] = {V(3.0, 3.0, 1, 1, 1, a), V(4.0, 3.0, 1, 1, 1, a), V(3.5, 4.0, 1, 1, 1, a)};
            assert_int_equal(cvr_raster_triangle(g.r, &v[0], &v[1], &v[2]), CVR_OK);
            /* and a faint layer on a row another thread owns (R4: band 2), never lost */
            cvr_vertex w[3] = {V(3.0, 35.0, 1, 1, 1, 1), V(4.0, 35.0, 1, 1, 1, 1), V(3.5, 36.0, 1, 1, 1, 1)};
            if (k < 3) assert_int_equal(cvr_raster_triangle(g.r, &w[0], &w[1], &w[2]), CVR_OK);
        }
        assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
        cvr_raster_stats last;
        cvr__raster_stats_raw(g.r, &last, NULL);
        assert_int_equal(last.lost, 872);
        cvr_raster_get_stats(g.r, &last, NULL);
        assert_int_equal(last.lost, 872); /* both buffers: counted (R16b) */
        assert_int_equal(map_sum(g.t), 872);
        int w, h;
        const uint32_t *m = cvr_trace_lost_map(g.t, &w, &h);
        assert_int_equal(w, 8);
        assert_int_equal(h, 40);
        assert_int_equal(m[3 * 8 + 3], 872);
        cvr_trace_probe pr;
        assert_int_equal(cvr_trace_get_probe(g.t, &pr), CVR_OK);
        assert_int_equal(pr.fragments, 1000);
        assert_int_equal(pr.kept, 1000);
        for (int k = 0; k < 1000; k++) {
            /* primitive numbers: layer k is primitive k + min(k, 3) (the other row's first 3) */
            assert_int_equal(pr.frag[k].primitive, (uint64_t)(k < 3 ? 2 * k : k + 3));
            assert_int_equal(pr.frag[k].lost, k >= 128);
            assert_int_equal(pr.frag[k].after8[0], k < 128 ? k + 1 : 128);
        }
        static const uint8_t z8[4] = {0, 0, 0, 0};
        static const float zf[4] = {0, 0, 0, 0};
        check_chain(&g, &pr, z8, zf);
        rig_close(&g);
    }
    static const cvr_fb_mode one[2] = {CVR_FB_U8, CVR_FB_F32};
    for (int m = 0; m < 2; m++) {
        cvr_trace_opts to = probe_at(3, 3, 1);
        rig g;
        rig_open(&g, 8, 8, one[m], 2, &to);
        cvr_raster_blend(g.r, CVR_BF_SA, CVR_BF_MSA);
        const double a = 1.0 / 255;
        for (int k = 0; k < 1000; k++) {
            cvr_vertex v[3] = {V(3.0, 3.0, 1, 1, 1, a), V(4.0, 3.0, 1, 1, 1, a), V(3.5, 4.0, 1, 1, 1, a)};
            assert_int_equal(cvr_raster_triangle(g.r, &v[0], &v[1], &v[2]), CVR_OK);
        }
        assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
        cvr_raster_stats last, total;
        cvr_raster_get_stats(g.r, &last, &total);
        assert_true(last.lost == CVR_RASTER_NOT_COUNTED && total.lost == CVR_RASTER_NOT_COUNTED);
        int w = 0, h = 0;
        assert_null(cvr_trace_lost_map(g.t, &w, &h)); /* R25b: not kept */
        assert_int_equal(w, 8);
        assert_int_equal(h, 8);
        cvr_trace_probe pr;
        assert_int_equal(cvr_trace_get_probe(g.t, &pr), CVR_OK);
        assert_int_equal(pr.fragments, 1000);
        for (int k = 0; k < 1000; k++) assert_int_equal(pr.frag[k].lost, CVR_TRACE_LOST_NOT_COUNTED); /* R26b */
        if (one[m] == CVR_FB_U8) assert_int_equal(pr.frag[999].after8[0], 128); /* the same pixel as with both */
        else assert_true(pr.frag[999].afterf[0] > 0.97f);
        rig_close(&g);
    }
    /* R25b: a map made with both buffers is dropped when the trace is attached to a raster
     * without them (it would go on counting less), and stays dropped */
    {
        cvr_trace_opts to = probe_at(3, 3, 1);
        rig g, u;
        rig_open(&g, 8, 8, CVR_FB_BOTH, 1, &to);
        rig_open(&u, 8, 8, CVR_FB_U8, 1, NULL);
        cvr_raster_blend(g.r, CVR_BF_SA, CVR_BF_MSA);
        cvr_vertex v[3] = {V(3.0, 3.0, 1, 1, 1, 0.5), V(4.0, 3.0, 1, 1, 1, 0.5), V(3.5, 4.0, 1, 1, 1, 0.5)};
        assert_int_equal(cvr_raster_triangle(g.r, &v[0], &v[1], &v[2]), CVR_OK);
        assert_int_equal(cvr_raster_set_trace(g.r, NULL), CVR_OK);
        assert_non_null(cvr_trace_lost_map(g.t, NULL, NULL));
        assert_int_equal(cvr_raster_set_trace(u.r, g.t), CVR_OK);
        assert_null(cvr_trace_lost_map(g.t, NULL, NULL));
        assert_int_equal(cvr_raster_triangle(u.r, &v[0], &v[1], &v[2]), CVR_OK);
        assert_int_equal(cvr_raster_set_trace(u.r, NULL), CVR_OK);
        assert_int_equal(cvr_raster_set_trace(g.r, g.t), CVR_OK);
        assert_null(cvr_trace_lost_map(g.t, NULL, NULL));
        assert_int_equal(cvr_raster_set_trace(g.r, NULL), CVR_OK);
        cvr_trace_probe pr;
        assert_int_equal(cvr_trace_get_probe(g.t, &pr), CVR_OK);
        assert_int_equal(pr.fragments, 2);
        assert_int_equal(pr.frag[0].lost, 0);
        assert_int_equal(pr.frag[1].lost, CVR_TRACE_LOST_NOT_COUNTED);
        cvr_trace *t = g.t;
        g.t = NULL;
        rig_close(&u);
        rig_close(&g);
        cvr_trace_destroy(t);
    }
}

/* Records are capped: the first `cap` fragments kept, all counted. */
static void test_truncation(void **state)
{
    (void)state;
    cvr_trace_opts to = probe_at(1, 1, 0);
    to.probe_cap = 5;
    rig g;
    rig_open(&g, 4, 4, CVR_FB_F32, 1, &to);
    cvr_raster_blend(g.r, CVR_BF_ONE, CVR_BF_ONE);
    cvr_vertex p = V(1.5, 1.5, 0.05, 0.05, 0.05, 0.05);
    for (int k = 0; k < 10; k++) assert_int_equal(cvr_raster_point(g.r, &p), CVR_OK);
    assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
    cvr_trace_probe pr;
    assert_int_equal(cvr_trace_get_probe(g.t, &pr), CVR_OK);
    assert_int_equal(pr.fragments, 10);
    assert_int_equal(pr.kept, 5);
    for (int k = 0; k < 5; k++) assert_int_equal(pr.frag[k].primitive, (uint64_t)k);
    assert_null(cvr_trace_lost_map(g.t, NULL, NULL)); /* not asked for */
    rig_close(&g);
}

/* A scene with every blend the methods use — (SA, MSA) either product rule (linear, exact),
 * (ONE, ONE) (depthless additive), (ZERO, MSA) and (SA, ONE) (multipass) — plus others, with
 * dithering, exact-alpha polygons, meshes, lines and points. */
static void draw_scene(cvr_raster *r, unsigned seed, int has_f32)
{
    rng = 0x5EED0000ull + seed;
    static const int pairs[][2] = {{CVR_BF_SA, CVR_BF_MSA}, {CVR_BF_ONE, CVR_BF_ONE}, {CVR_BF_ZERO, CVR_BF_MSA},
                                   {CVR_BF_SA, CVR_BF_ONE}, {CVR_BF_SC, CVR_BF_MDA}, {CVR_BF_ONE, CVR_BF_ZERO}};
    for (int n = 0; n < 1200; n++) {
        if (n % 61 == 0) {
            int k = (int)(next() % 6);
            cvr_raster_blend(r, (cvr_blend_factor)pairs[k][0], (cvr_blend_factor)pairs[k][1]);
            cvr_raster_product_rule(r, (next() & 1) ? CVR_PRODUCT_TRUNC : CVR_PRODUCT_ROUND);
            cvr_raster_dither(r, (next() % 4) == 0);
            if (has_f32) cvr_raster_exact_alpha(r, (next() % 3) == 0, 1.0f);
        }
        double s = (n % 40 == 0) ? 120 : ((n % 7 == 0) ? 25 : 8);
        double x = unit() * 100 - 5, y = unit() * 80 - 5;
        double amax = (n % 2 == 0) ? 0.01 : 1.0; /* faint layers: lost fragments */
        cvr_vertex v[4];
        float dep[4];
        for (int k = 0; k < 4; k++) {
            v[k] = V(x + (unit() - 0.5) * s, y + (unit() - 0.5) * s, unit(), unit(), unit(), unit() * amax);
            dep[k] = (float)(unit() * 2.0);
        }
        int kind = (int)(next() % 10);
        if (kind < 5) cvr_raster_triangle(r, &v[0], &v[1], &v[2]);
        else if (kind == 5) cvr_raster_polygon_depth(r, 4, v, dep);
        else if (kind == 6) {
            static const uint8_t cnt[2] = {3, 3}, idx[6] = {0, 1, 2, 0, 2, 3};
            cvr_raster_mesh(r, 4, v, 2, cnt, idx);
        } else if (kind == 7) cvr_raster_line(r, &v[0], &v[1]);
        else if (kind == 8) cvr_raster_point(r, &v[0]);
        else cvr_raster_quad(r, v);
    }
}

typedef struct outcome {
    uint8_t *u8;
    float *f32;
    cvr_raster_stats st;
    uint32_t *map;
    cvr_trace_frag *rec;
    cvr_trace_probe pr;
} outcome;

static void render(cvr_fb_mode mode, int threads, int trace, int px, int py, outcome *o)
{
    const int W = 97, H = 75;
    cvr_trace_opts to = probe_at(px, py, 1);
    rig g;
    rig_open(&g, W, H, mode, threads, trace ? &to : NULL);
    cvr_fb_clear(g.fb, 0.1f, 0.2f, 0.3f, 0.4f);
    draw_scene(g.r, 3, mode != CVR_FB_U8);
    assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
    draw_scene(g.r, 4, mode != CVR_FB_U8); /* a second flush on top */
    assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
    memset(o, 0, sizeof *o);
    cvr__raster_stats_raw(g.r, NULL, &o->st);
    const size_t n = (size_t)W * H * 4;
    if (cvr_fb_u8(g.fb)) {
        o->u8 = malloc(n);
        memcpy(o->u8, cvr_fb_u8(g.fb), n);
    }
    if (cvr_fb_f32(g.fb)) {
        o->f32 = malloc(n * sizeof(float));
        memcpy(o->f32, cvr_fb_f32(g.fb), n * sizeof(float));
    }
    if (trace && mode == CVR_FB_BOTH) {
        assert_int_equal(map_sum(g.t), o->st.lost);
        o->map = malloc((size_t)W * H * 4);
        memcpy(o->map, cvr_trace_lost_map(g.t, NULL, NULL), (size_t)W * H * 4);
    } else if (trace) {
        assert_null(cvr_trace_lost_map(g.t, NULL, NULL)); /* R25b */
    }
    if (trace) {
        assert_int_equal(cvr_trace_get_probe(g.t, &o->pr), CVR_OK);
        o->rec = malloc(o->pr.kept * sizeof *o->rec + 1);
        memcpy(o->rec, o->pr.frag, o->pr.kept * sizeof *o->rec);
        static const uint8_t c8[4] = {26, 51, 77, 102};
        static const float cf[4] = {0.1f, 0.2f, 0.3f, 0.4f};
        check_chain(&g, &o->pr, c8, cf);
    }
    rig_close(&g);
}
static void outcome_free(outcome *o)
{
    free(o->u8);
    free(o->f32);
    free(o->map);
    free(o->rec);
}

static void test_trace_changes_nothing(void **state)
{
    (void)state;
    static const cvr_fb_mode modes[3] = {CVR_FB_U8, CVR_FB_F32, CVR_FB_BOTH};
    const size_t n = (size_t)97 * 75 * 4;
    for (int m = 0; m < 3; m++) {
        outcome off, pre, on1, on2;
        render(modes[m], 1, 0, 0, 0, &off);
        /* probe the pixel that lost most (with one buffer no map is kept, R25b: a fixed pixel) */
        render(modes[m], 1, 1, 40, 30, &pre);
        size_t best = 30 * 97 + 40;
        for (size_t i = 0; pre.map && i < (size_t)97 * 75; i++)
            if (pre.map[i] > pre.map[best]) best = i;
        render(modes[m], 1, 1, (int)(best % 97), (int)(best / 97), &on1);
        render(modes[m], 2, 1, (int)(best % 97), (int)(best / 97), &on2);
        outcome_free(&pre);
        assert_true(off.st.fragments > 50000);
        if (modes[m] != CVR_FB_F32) assert_true(off.st.lost > 1000);
        else assert_int_equal(off.st.lost, 0);
        assert_memory_equal(&off.st, &on1.st, sizeof off.st);
        assert_memory_equal(&off.st, &on2.st, sizeof off.st);
        if (off.u8) {
            assert_memory_equal(off.u8, on1.u8, n);
            assert_memory_equal(off.u8, on2.u8, n);
        }
        if (off.f32) {
            assert_memory_equal(off.f32, on1.f32, n * sizeof(float));
            assert_memory_equal(off.f32, on2.f32, n * sizeof(float));
        }
        assert_true(on1.pr.fragments >= 10);
        if (modes[m] == CVR_FB_BOTH) {
            assert_memory_equal(on1.map, on2.map, n);
            uint64_t lost = 0;
            for (size_t k = 0; k < on1.pr.kept; k++) lost += on1.rec[k].lost;
            assert_int_equal(lost, on1.map[best]);
            assert_true(lost > 0);
        } else {
            for (size_t k = 0; k < on1.pr.kept; k++) assert_int_equal(on1.rec[k].lost, CVR_TRACE_LOST_NOT_COUNTED);
        }
        assert_int_equal(on1.pr.fragments, on2.pr.fragments);
        assert_int_equal(on1.pr.kept, on2.pr.kept);
        assert_memory_equal(on1.rec, on2.rec, on1.pr.kept * sizeof *on1.rec);
        outcome_free(&off);
        outcome_free(&on1);
        outcome_free(&on2);
    }
}

/* R23, R24: a trace attached mid-stream sees only what follows (queued commands are drawn
 * first), numbers continue from the raster's count, and detaching keeps the records. */
static void test_attach_detach(void **state)
{
    (void)state;
    for (int t = 1; t <= 3; t++) {
        rig g;
        rig_open(&g, 16, 64, CVR_FB_BOTH, t, NULL);
        cvr_raster_blend(g.r, CVR_BF_ONE, CVR_BF_ONE);
        cvr_vertex p = V(2.5, 50.5, 0.01, 0.01, 0.01, 0.01);
        for (int k = 0; k < 3000; k++) assert_int_equal(cvr_raster_point(g.r, &p), CVR_OK); /* queued */
        cvr_trace_opts to = probe_at(2, 13, 0);
        to.probe_from_top = 1; /* window row 64 - 1 - 13 = 50 */
        assert_int_equal(cvr_trace_create(g.ctx, &to, &g.t), CVR_OK);
        assert_int_equal(cvr_raster_set_trace(g.r, g.t), CVR_OK);
        for (int k = 0; k < 5; k++) assert_int_equal(cvr_raster_point(g.r, &p), CVR_OK);
        assert_int_equal(cvr_raster_set_trace(g.r, NULL), CVR_OK);
        for (int k = 0; k < 5; k++) assert_int_equal(cvr_raster_point(g.r, &p), CVR_OK);
        assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
        cvr_trace_probe pr;
        assert_int_equal(cvr_trace_get_probe(g.t, &pr), CVR_OK);
        assert_int_equal(pr.y, 50);
        assert_int_equal(pr.fragments, 5);
        for (int k = 0; k < 5; k++) assert_int_equal(pr.frag[k].primitive, (uint64_t)(3000 + k));
        assert_int_equal(pr.frag[0].before8[0], 255); /* 3000 layers of 3 saturated */
        assert_int_equal(pr.frag[0].saturated, 1);
        /* attached again: the records go on */
        assert_int_equal(cvr_raster_set_trace(g.r, g.t), CVR_OK);
        assert_int_equal(cvr_raster_point(g.r, &p), CVR_OK);
        assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
        assert_int_equal(cvr_trace_get_probe(g.t, &pr), CVR_OK);
        assert_int_equal(pr.fragments, 6);
        assert_int_equal(pr.frag[5].primitive, 3010);
        assert_int_equal(cvr_raster_set_trace(g.r, NULL), CVR_OK);
        rig_close(&g);
    }
}

/* R24: a mesh numbers its polygons, a polygon's fan triangles share its number. */
static void test_mesh_numbers(void **state)
{
    (void)state;
    cvr_trace_opts to = probe_at(1, 1, 0);
    rig g;
    rig_open(&g, 4, 4, CVR_FB_U8, 1, &to);
    cvr_raster_blend(g.r, CVR_BF_ONE, CVR_BF_ONE);
    cvr_vertex v[4] = {V(0, 0, 0.1, 0, 0, 0), V(4, 0, 0.1, 0, 0, 0), V(4, 4, 0.1, 0, 0, 0), V(0, 4, 0.1, 0, 0, 0)};
    static const uint8_t cnt[3] = {2, 4, 4}, idx[10] = {0, 1, 0, 1, 2, 3, 3, 2, 1, 0};
    assert_int_equal(cvr_raster_polygon(g.r, 4, v), CVR_OK);            /* 0 */
    assert_int_equal(cvr_raster_mesh(g.r, 4, v, 3, cnt, idx), CVR_OK);  /* 1, 2 (the 2-vertex one skipped) */
    assert_int_equal(cvr_raster_primitive_count(g.r), 3);
    assert_int_equal(cvr_raster_flush(g.r), CVR_OK);
    cvr_trace_probe pr;
    assert_int_equal(cvr_trace_get_probe(g.t, &pr), CVR_OK);
    assert_int_equal(pr.fragments, 3);
    for (int k = 0; k < 3; k++) assert_int_equal(pr.frag[k].primitive, (uint64_t)k);
    assert_int_equal(pr.frag[2].after8[0], 78); /* 3 layers of floor(0.1 x 255 + 1/2) = 26 (R5) */
    rig_close(&g);
}

/* R24: the full number from its low 32 bits across a 2^32 boundary. */
static void test_seq_full(void **state)
{
    (void)state;
    const uint64_t b = (uint64_t)1 << 32;
    assert_int_equal(cvr__seq_full(10, 3), 3);
    assert_int_equal(cvr__seq_full(b + 5, (uint32_t)(b - 2)), b - 2);
    assert_int_equal(cvr__seq_full(b + 5, 4), b + 4);
    assert_int_equal(cvr__seq_full(3 * b, (uint32_t)-1), 3 * b - 1);
}

/* S4: a script with a trace: primitive numbers are the script's primitive commands. */
static void test_script(void **state)
{
    (void)state;
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    const char *text = "size 8 4\n"
                       "blend sa msa  # over\n"
                       "tri 0 0 1 0 0 1   8 0 1 0 0 1   0 4 1 0 0 1\n"  /* 0: covers (1, 1) */
                       "point 6.5 2.5 0 1 0 1\n"                          /* 1: elsewhere */
                       "\n"
                       "quad 0 0 0 0 1 0.5  4 0 0 0 1 0.5  4 4 0 0 1 0.5  0 4 0 0 1 0.5\n" /* 2 */
                       "clear 0 0 0 0\n"
                       "line 0 1.5 1 1 1 1  8 1.5 1 1 1 1\n"; /* 3: row 1 */
    cvr_trace_opts to = probe_at(1, 2, 1);
    to.probe_from_top = 1; /* window row 4 - 1 - 2 = 1 */
    cvr_trace *t;
    assert_int_equal(cvr_trace_create(ctx, &to, &t), CVR_OK);
    cvr_fb *fb = NULL;
    cvr_raster_stats st;
    assert_int_equal(cvr_raster_script_run_traced(ctx, text, "s.txt", CVR_FB_U8, 2, t, &fb, &st), CVR_OK);
    cvr_trace_probe pr;
    assert_int_equal(cvr_trace_get_probe(t, &pr), CVR_OK);
    assert_int_equal(pr.x, 1);
    assert_int_equal(pr.y, 1);
    assert_int_equal(pr.fragments, 3);
    assert_int_equal(pr.frag[0].primitive, 0);
    assert_int_equal(pr.frag[1].primitive, 2);
    assert_int_equal(pr.frag[2].primitive, 3);
    assert_int_equal(pr.frag[2].before8[0], 0); /* after the clear */
    assert_int_equal(pr.frag[2].after8[0], 255);
    assert_int_equal(pr.frag[0].lost, CVR_TRACE_LOST_NOT_COUNTED); /* u8 only (R26b) */
    assert_null(cvr_trace_lost_map(t, NULL, NULL));                /* R25b */
    cvr_fb_destroy(fb);
    cvr_trace_destroy(t);
    /* a probe outside the script's framebuffer names the line */
    to = probe_at(8, 0, 0);
    assert_int_equal(cvr_trace_create(ctx, &to, &t), CVR_OK);
    assert_int_equal(cvr_raster_script_run_traced(ctx, text, "s.txt", CVR_FB_U8, 1, t, &fb, NULL), CVR_ERR_ARG);
    assert_null(fb);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "s.txt:1:"));
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "outside the 8x4 framebuffer"));
    cvr_trace_destroy(t);
    cvr_ctx_destroy(ctx);
}

static void test_errors(void **state)
{
    (void)state;
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_trace *t = NULL;
    cvr_trace_opts o = probe_at(-1, 0, 0);
    assert_int_equal(cvr_trace_create(ctx, &o, &t), CVR_ERR_ARG);
    assert_null(t);
    assert_int_equal(cvr_trace_create(ctx, NULL, &t), CVR_ERR_ARG);
    assert_int_equal(cvr_trace_create(ctx, &o, NULL), CVR_ERR_ARG);
    o = probe_at(0, 0, 0);
    o.probe_cap = CVR_TRACE_MAX_RECORDS + 1;
    assert_int_equal(cvr_trace_create(ctx, &o, &t), CVR_ERR_ARG);
    cvr_fb *fb, *fb2;
    cvr_raster *r;
    assert_int_equal(cvr_fb_create(ctx, 10, 5, CVR_FB_U8, &fb), CVR_OK);
    assert_int_equal(cvr_fb_create(ctx, 5, 10, CVR_FB_U8, &fb2), CVR_OK);
    assert_int_equal(cvr_raster_create(ctx, fb, &r), CVR_OK);
    o = probe_at(3, 5, 0); /* row 5 of 0..4 */
    assert_int_equal(cvr_trace_create(ctx, &o, &t), CVR_OK);
    cvr_trace_probe pr;
    assert_int_equal(cvr_trace_get_probe(t, &pr), CVR_ERR_STATE); /* never attached */
    assert_int_equal(cvr_raster_set_trace(r, t), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "outside the 10x5 framebuffer"));
    cvr_trace_destroy(t);
    cvr_trace_opts m = CVR_TRACE_OPTS_INIT;
    m.lost_map = 1;
    assert_int_equal(cvr_trace_create(ctx, &m, &t), CVR_OK);
    assert_null(cvr_trace_lost_map(t, NULL, NULL));
    assert_int_equal(cvr_raster_set_trace(r, t), CVR_OK);
    assert_null(cvr_trace_lost_map(t, NULL, NULL)); /* R25b: an 8-bit-only raster keeps no map */
    assert_int_equal(cvr_trace_get_probe(t, &pr), CVR_ERR_STATE); /* no probe */
    assert_int_equal(cvr_trace_get_probe(t, NULL), CVR_ERR_ARG);
    cvr_raster *r2;
    assert_int_equal(cvr_raster_create(ctx, fb2, &r2), CVR_OK);
    assert_int_equal(cvr_raster_set_trace(r2, t), CVR_ERR_DIMS);
    assert_int_equal(cvr_raster_set_trace(NULL, t), CVR_ERR_ARG);
    assert_int_equal(cvr_raster_primitive_count(NULL), 0);
    assert_null(cvr_trace_lost_map(NULL, NULL, NULL));
    cvr_trace_destroy(NULL);
    cvr_raster_destroy(r2);
    cvr_raster_destroy(r);
    cvr_trace_destroy(t);
    cvr_fb_destroy(fb);
    cvr_fb_destroy(fb2);
    cvr_ctx_destroy(ctx);
}


/* MS7: with recording on, each drawn cell's primitives are one contiguous range, the ranges
 * follow the visibility order and add up to the draw's primitives; lookups at every range's
 * ends; recording changes no byte; off (or before a draw) nothing is found. */
static void test_renderer_cells(void **state)
{
    (void)state;
    static const cvr_method_id ms[3] = {CVR_METHOD_INCOHERENT, CVR_METHOD_FACES_DEPTH, CVR_METHOD_TETRA};
    for (int m = 0; m < 3; m++) {
        for (int blend = 0; blend < 2; blend++) {
            cvr_view_params vp = mf_view(48, 40, 35, 25, 0);
            mf_scene s;
            mf_scene_open(&s, mf_synth("warped:4x4x3"), &vp, CVR_FB_U8, ms[m], 1, 1, CVR_ORDER_BFSDFS);
            cvr_render_opts o = CVR_RENDER_OPTS_INIT;
            o.method = ms[m];
            o.blend = blend ? CVR_BLEND_MULTIPASS : CVR_BLEND_LINEAR;
            const uint64_t h0 = mf_scene_draw(&s, NULL, &o, NULL, NULL);
            assert_int_equal(cvr_renderer_cell_of_primitive(s.r, 0, NULL), 0); /* recording off */
            assert_int_equal(cvr_renderer_record_cells(s.r, 1), CVR_OK);
            const uint64_t base = cvr_raster_primitive_count(s.ra);
            assert_true(mf_scene_draw(&s, NULL, &o, NULL, NULL) == h0);
            cvr_render_counters cn;
            cvr_renderer_counters(s.r, &cn);
            size_t count = 0;
            const uint32_t *order = cvr_renderer_order(s.r, &count, NULL);
            uint64_t next = base, cells = 0, lastpos = 0;
            cvr_cell_primitives c;
            while (next < cvr_raster_primitive_count(s.ra)) {
                assert_int_equal(cvr_renderer_cell_of_primitive(s.r, next, &c), 1);
                assert_int_equal(c.first, next);
                assert_true(c.count >= 1);
                assert_true(c.position < count);
                assert_int_equal(order[c.position], c.cell);
                if (cells) assert_true(c.position > lastpos);
                cvr_cell_primitives d;
                assert_int_equal(cvr_renderer_cell_of_primitive(s.r, c.first + c.count - 1, &d), 1);
                assert_memory_equal(&c, &d, sizeof c);
                lastpos = c.position;
                next = c.first + c.count;
                cells++;
            }
            assert_int_equal(next - base, cn.primitives);
            assert_true(cells >= 1 && cells <= cn.cells_drawn);
            assert_int_equal(cvr_renderer_cell_of_primitive(s.r, base - 1, &c), 0); /* the draw before */
            assert_int_equal(c.count, 0);
            assert_int_equal(cvr_renderer_cell_of_primitive(s.r, next, NULL), 0);
            assert_int_equal(cvr_renderer_cell_of_primitive(NULL, next, NULL), 0);
            assert_int_equal(cvr_renderer_record_cells(s.r, 0), CVR_OK);
            assert_int_equal(cvr_renderer_cell_of_primitive(s.r, base, NULL), 0);
            assert_int_equal(cvr_renderer_record_cells(NULL, 1), CVR_ERR_ARG);
            mf_scene_close(&s);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fragments_listed_in_order),
        cmocka_unit_test(test_lost_flags),
        cmocka_unit_test(test_truncation),
        cmocka_unit_test(test_trace_changes_nothing),
        cmocka_unit_test(test_attach_detach),
        cmocka_unit_test(test_mesh_numbers),
        cmocka_unit_test(test_seq_full),
        cmocka_unit_test(test_script),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_renderer_cells),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
