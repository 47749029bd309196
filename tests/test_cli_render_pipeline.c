/* test_cli_render_pipeline.c — issue 14's defects of `cvr render`: the pipeline's 8-bit state
 * (--dither on|off, --product round|trunc, rule P1), both buffers from one run (--float-out,
 * rule O2), and renders without a meaningful scalar refused (rules SC1-SC3: no scalar field, a
 * normalized transfer function over a constant scalar) by the CLI and by the library. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cvr.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

static char out[16384];

static int run(const char *args)
{
    static char cmd[16384];
    snprintf(cmd, sizeof cmd, "%s %s", tu_cli(), args);
    return tu_run(cmd, out, sizeof out);
}

static const char *tmp(const char *name)
{
    static char buf[4][1024];
    static int slot;
    slot = (slot + 1) & 3;
    snprintf(buf[slot], sizeof buf[slot], "%s/rp-%s", tu_tmpdir(), name);
    return buf[slot];
}

static void read_image(const char *path, cvr_image *img)
{
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    if (cvr_image_read(ctx, path, img) != CVR_OK) fail_msg("read %s: %s", path, cvr_ctx_errmsg(ctx));
    cvr_ctx_destroy(ctx);
}

static size_t image_bytes(const cvr_image *img)
{
    return (size_t)img->width * (size_t)img->height * 4 * (img->type == CVR_PIXEL_U8 ? 1 : sizeof(float));
}

/* Two image files hold the same pixels (same type, same values). */
static void assert_same_image(const char *pa, const char *pb)
{
    cvr_image a, b;
    read_image(pa, &a);
    read_image(pb, &b);
    assert_int_equal(a.width, b.width);
    assert_int_equal(a.height, b.height);
    assert_int_equal(a.type, b.type);
    const void *da = a.type == CVR_PIXEL_U8 ? (const void *)a.u8 : (const void *)a.f32;
    const void *db = b.type == CVR_PIXEL_U8 ? (const void *)b.u8 : (const void *)b.f32;
    if (memcmp(da, db, image_bytes(&a)) != 0) fail_msg("%s and %s differ", pa, pb);
    cvr_image_free(&a);
    cvr_image_free(&b);
}

#define GRID "--grid warped:6x6x6 --method incoherent --size 48x40 --azimuth 30 --elevation 20"

/* P1: --product trunc changes the 8-bit bytes, darker on the whole (truncation drops the
 * fraction; one product in 44 rounds up by one level, e.g. 138 * 13 >> 8 = 7 > round(138 * 12
 * / 255) = 6, so not every pixel is darker); round is the default; the f32 buffer is untouched. */
static void test_product(void **state)
{
    (void)state;
    char a[4096];
    snprintf(a, sizeof a, "render " GRID " -o %s", tmp("def.png"));
    assert_int_equal(run(a), 0);
    snprintf(a, sizeof a, "render " GRID " --product round -o %s", tmp("round.png"));
    assert_int_equal(run(a), 0);
    assert_same_image(tmp("def.png"), tmp("round.png"));
    snprintf(a, sizeof a, "render " GRID " --product trunc -o %s --float-out %s", tmp("trunc.png"), tmp("trunc.exr"));
    assert_int_equal(run(a), 0);
    cvr_image r, t;
    read_image(tmp("round.png"), &r);
    read_image(tmp("trunc.png"), &t);
    long long sr = 0, st = 0, darker = 0, brighter = 0;
    for (size_t p = 0; p < (size_t)r.width * (size_t)r.height; p++)
        for (int c = 0; c < 3; c++) {
            int vr = r.u8[p * 4 + c], vt = t.u8[p * 4 + c];
            sr += vr;
            st += vt;
            darker += vt < vr;
            brighter += vt > vr;
        }
    assert_true(darker > 0);
    assert_true(darker > 4 * brighter);
    assert_true(st < sr);
    cvr_image_free(&r);
    cvr_image_free(&t);
    /* the float buffer does not depend on the 8-bit product rule */
    snprintf(a, sizeof a, "render " GRID " --framebuffer f32 -o %s", tmp("f.exr"));
    assert_int_equal(run(a), 0);
    assert_same_image(tmp("trunc.exr"), tmp("f.exr"));
    /* bad values exit 2 naming the option */
    snprintf(a, sizeof a, "render " GRID " --product floor -o %s", tmp("bad.png"));
    assert_int_equal(run(a), 2);
    assert_non_null(strstr(out, "--product"));
    snprintf(a, sizeof a, "render " GRID " --product -o %s", tmp("bad.png"));
    assert_int_equal(run(a), 2);
    snprintf(a, sizeof a, "render --grid warped:4x4x4 --method raycast --product trunc -o %s", tmp("bad.exr"));
    assert_int_equal(run(a), 2);
    assert_non_null(strstr(out, "projection method"));
}

/* P1: --dither on changes the 8-bit bytes by at most one level per channel of each fragment
 * (Bayer offsets in (0, 1)), off is the default, and the f32 buffer is never dithered. */
static void test_dither(void **state)
{
    (void)state;
    char a[4096];
    snprintf(a, sizeof a, "render " GRID " --dither off -o %s", tmp("doff.png"));
    assert_int_equal(run(a), 0);
    snprintf(a, sizeof a, "render " GRID " -o %s", tmp("ddef.png"));
    assert_int_equal(run(a), 0);
    assert_same_image(tmp("doff.png"), tmp("ddef.png"));
    snprintf(a, sizeof a, "render " GRID " --dither on -o %s --float-out %s", tmp("don.png"), tmp("don.exr"));
    assert_int_equal(run(a), 0);
    cvr_image d0, d1;
    read_image(tmp("doff.png"), &d0);
    read_image(tmp("don.png"), &d1);
    size_t changed = 0;
    for (size_t i = 0; i < image_bytes(&d0); i++) changed += d0.u8[i] != d1.u8[i];
    assert_true(changed > 0);
    cvr_image_free(&d0);
    cvr_image_free(&d1);
    snprintf(a, sizeof a, "render " GRID " --framebuffer f32 -o %s", tmp("df.exr"));
    assert_int_equal(run(a), 0);
    assert_same_image(tmp("don.exr"), tmp("df.exr"));
    snprintf(a, sizeof a, "render " GRID " --dither yes -o %s", tmp("bad.png"));
    assert_int_equal(run(a), 2);
    assert_non_null(strstr(out, "--dither"));
    snprintf(a, sizeof a, "render " GRID " --dither ON -o %s", tmp("bad.png"));
    assert_int_equal(run(a), 2);
    /* help lists the options */
    assert_int_equal(run("render --help"), 0);
    assert_non_null(strstr(out, "  --dither D "));
    assert_non_null(strstr(out, "  --product P "));
    assert_non_null(strstr(out, "  --float-out F.exr "));
}

/* O2: one run with -o X.png --float-out Y.exr writes the u8 and the f32 buffers of the same
 * primitives, equal to separate u8 and f32 renders; errors for a non-.exr float output, a u8
 * framebuffer, raycast and --band. */
static void test_float_out(void **state)
{
    (void)state;
    const char *methods[] = {"faces-depth", "splat", "incoherent"};
    for (int m = 0; m < 3; m++) {
        char a[4096];
        snprintf(a, sizeof a, "render --grid ogrid:7x11x4 --method %s --size 40x36 -o %s --float-out %s", methods[m],
                 tmp("b.png"), tmp("b.exr"));
        assert_int_equal(run(a), 0);
        assert_non_null(strstr(out, "f32 buffer"));
        snprintf(a, sizeof a, "render --grid ogrid:7x11x4 --method %s --size 40x36 -o %s", methods[m], tmp("u.png"));
        assert_int_equal(run(a), 0);
        snprintf(a, sizeof a, "render --grid ogrid:7x11x4 --method %s --size 40x36 --framebuffer f32 -o %s", methods[m],
                 tmp("f.exr"));
        assert_int_equal(run(a), 0);
        assert_same_image(tmp("b.png"), tmp("u.png"));
        assert_same_image(tmp("b.exr"), tmp("f.exr"));
        /* --framebuffer both given explicitly: the same */
        snprintf(a, sizeof a, "render --grid ogrid:7x11x4 --method %s --size 40x36 --framebuffer both -o %s --float-out %s",
                 methods[m], tmp("b2.png"), tmp("b2.exr"));
        assert_int_equal(run(a), 0);
        assert_same_image(tmp("b2.png"), tmp("u.png"));
        assert_same_image(tmp("b2.exr"), tmp("f.exr"));
    }
    char a[4096];
    snprintf(a, sizeof a, "render " GRID " -o %s --float-out %s", tmp("x.png"), tmp("x.png"));
    assert_int_equal(run(a), 2);
    assert_non_null(strstr(out, ".exr"));
    snprintf(a, sizeof a, "render " GRID " --framebuffer u8 -o %s --float-out %s", tmp("x.png"), tmp("x.exr"));
    assert_int_equal(run(a), 2);
    assert_non_null(strstr(out, "--float-out"));
    snprintf(a, sizeof a, "render --grid warped:4x4x4 --method raycast -o %s --float-out %s", tmp("x.exr"), tmp("y.exr"));
    assert_int_equal(run(a), 2);
    snprintf(a, sizeof a, "render " GRID " --band 0.5,0.2 -o %s --float-out %s", tmp("x.png"), tmp("y.exr"));
    assert_int_equal(run(a), 2);
    assert_non_null(strstr(out, "--band"));
}

/* SC1/SC3: the NASA blunt fin's XYZ file without its Q file has no scalar: every rendering
 * subcommand exits 2 with a message naming --q FILE (it used to write a solid red image). */
static void test_no_scalar_cli(void **state)
{
    (void)state;
    const char *xyz = tu_data_path(0, "bluntfinxyz.bin");
    if (!tu_file_exists(xyz)) {
        printf("skipped: %s not found (set CVR_DATA)\n", xyz);
        skip();
    }
    const char *cmds[] = {"render --method incoherent -o %s/rp-n.png", "render --method faces-depth -o %s/rp-n.png",
                          "render --method raycast -o %s/rp-n.exr", "raycast -o %s/rp-n.exr",
                          "render --method incoherent --band 0.5,0.1 -o %s/rp-n.png"};
    for (int i = 0; i < 5; i++) {
        char a[8192], tail[2048];
        snprintf(tail, sizeof tail, cmds[i], tu_tmpdir());
        snprintf(a, sizeof a, "%s --xyz %s --size 24x24", tail, xyz);
        assert_int_equal(run(a), 2);
        assert_non_null(strstr(out, "no scalar"));
        assert_non_null(strstr(out, "--q FILE"));
        assert_non_null(strstr(out, "--grid NAME"));
    }
    /* with its Q file it renders */
    char a[4096];
    snprintf(a, sizeof a, "render --method incoherent --xyz %s --q %s --size 24x24 -o %s", xyz,
             tu_data_path(1, "bluntfinq.bin"), tmp("q.png"));
    assert_int_equal(run(a), 0);
}

/* A 3x3x3 box grid with a constant scalar (0.5 everywhere, or by-hand name). */
static cvr_grid *constant_grid(cvr_ctx *ctx)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(ctx, "box:3x3x3", &g), CVR_OK);
    size_t n = cvr_grid_num_points(g);
    double *v = malloc(n * sizeof *v);
    assert_non_null(v);
    for (size_t p = 0; p < n; p++) v[p] = 0.5;
    assert_int_equal(cvr_grid_set_scalar(ctx, g, v, "constant"), CVR_OK);
    free(v);
    return g;
}

/* SC2/SC3: a constant scalar under the (normalized) default transfer function is an error naming
 * 'space absolute'; with an absolute transfer function it renders. The PLOT3D files carry a
 * constant density. */
static void test_constant_scalar_cli(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(ctx, "box:3x3x3", &g), CVR_OK);
    size_t n = cvr_grid_num_points(g);
    double *q = calloc(5 * n, sizeof *q);
    assert_non_null(q);
    for (size_t p = 0; p < n; p++) {
        q[p] = 1.0;         /* rho */
        q[4 * n + p] = 2.5; /* e0 */
    }
    assert_int_equal(cvr_grid_set_q(ctx, g, q, NULL), CVR_OK);
    free(q);
    cvr_plot3d_layout lay = {0, 8, 1, 0, 0, 1, 0, 0};
    const cvr_grid *gs[1] = {g};
    char xyz[1024], qp[1024];
    snprintf(xyz, sizeof xyz, "%s", tmp("c.xyz"));
    snprintf(qp, sizeof qp, "%s", tmp("c.q"));
    if (cvr_plot3d_write(ctx, xyz, qp, gs, 1, &lay) != CVR_OK) fail_msg("%s", cvr_ctx_errmsg(ctx));
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
    const char *cmds[] = {"render --method incoherent -o %s/rp-c.png", "render --method raycast -o %s/rp-c.exr",
                          "raycast -o %s/rp-c.exr"};
    char tf[1024];
    snprintf(tf, sizeof tf, "%s", tmp("abs.tf"));
    const char *abs_tf = "space absolute\n0 0 0 1 0\n1 1 0 0 2\n";
    assert_int_equal(tu_write_file(tf, abs_tf, strlen(abs_tf)), 0);
    for (int i = 0; i < 3; i++) {
        char a[8192], tail[2048];
        snprintf(tail, sizeof tail, cmds[i], tu_tmpdir());
        snprintf(a, sizeof a, "%s --xyz %s --q %s --size 24x24", tail, xyz, qp);
        assert_int_equal(run(a), 2);
        assert_non_null(strstr(out, "constant"));
        assert_non_null(strstr(out, "space absolute"));
        snprintf(a, sizeof a, "%s --xyz %s --q %s --size 24x24 --tf %s", tail, xyz, qp, tf);
        assert_int_equal(run(a), 0);
    }
}

/* SC1/SC2 in the library: cvr_renderer_draw and cvr_raycast_render refuse a grid without a scalar
 * and a normalized TF bound to a constant scalar's range; an absolute TF, or a normalized one
 * bound to a range of nonzero width, renders the constant field. */
static void test_library_checks(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *gc = constant_grid(ctx);
    cvr_grid *gn = constant_grid(ctx);
    cvr_grid_set_scalar_name(gn, "none"); /* how the PLOT3D reader marks an XYZ file without Q */
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = vp.height = 16;
    double lo[3], hi[3];
    cvr_grid_bounds(gc, lo, hi);
    cvr_camera cam;
    assert_int_equal(cvr_camera_fit(ctx, &vp, lo, hi, &cam), CVR_OK);
    cvr_tf *norm = NULL, *abs = NULL;
    assert_int_equal(cvr_tf_create_default(ctx, &norm), CVR_OK);
    const cvr_tf_point pts[2] = {{0.0, 0.0, 0.0, 1.0, 0.0}, {1.0, 1.0, 0.0, 0.0, 2.0}};
    assert_int_equal(cvr_tf_create(ctx, pts, 2, 0, &abs), CVR_OK);
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    assert_int_equal(cvr_fb_create(ctx, 16, 16, CVR_FB_U8, &fb), CVR_OK);
    assert_int_equal(cvr_raster_create(ctx, fb, &ra), CVR_OK);
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    cvr_raycast_opts ro = CVR_RAYCAST_OPTS_INIT;
    cvr_image img = {0, 0, CVR_PIXEL_U8, NULL, NULL};
    for (int which = 0; which < 2; which++) {
        cvr_grid *g = which ? gc : gn;
        cvr_renderer *r = NULL;
        assert_int_equal(cvr_renderer_create(ctx, g, CVR_METHOD_INCOHERENT, &r), CVR_OK);
        assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
        cvr_tf_set_range(norm, 0.5, 0.5); /* the grid's (zero-width) range */
        assert_int_equal(cvr_renderer_draw(r, norm, &o, ra, NULL), CVR_ERR_ARG);
        assert_non_null(strstr(cvr_ctx_errmsg(ctx), which ? "zero width" : "no scalar"));
        assert_int_equal(cvr_raycast_render(ctx, g, norm, &cam, &ro, &img, NULL), CVR_ERR_ARG);
        assert_non_null(strstr(cvr_ctx_errmsg(ctx), which ? "zero width" : "no scalar"));
        cvr_status want = which ? CVR_OK : CVR_ERR_ARG; /* no scalar: refused whatever the TF */
        assert_int_equal(cvr_renderer_draw(r, abs, &o, ra, NULL), want);
        assert_int_equal(cvr_raycast_render(ctx, g, abs, &cam, &ro, &img, NULL), want);
        cvr_image_free(&img);
        cvr_tf_set_range(norm, 0.0, 1.0); /* a chosen range of nonzero width */
        assert_int_equal(cvr_renderer_draw(r, norm, &o, ra, NULL), want);
        assert_int_equal(cvr_raycast_render(ctx, g, norm, &cam, &ro, &img, NULL), want);
        cvr_image_free(&img);
        cvr_renderer_destroy(r);
    }
    /* a varying grid under the default TF bound to its range is fine */
    cvr_grid *gw = NULL;
    assert_int_equal(cvr_grid_synthetic(ctx, "warped:4x4x4", &gw), CVR_OK);
    double smin, smax;
    cvr_grid_scalar_range(gw, &smin, &smax);
    cvr_tf_set_range(norm, smin, smax);
    assert_int_equal(cvr_raycast_render(ctx, gw, norm, &cam, &ro, &img, NULL), CVR_OK);
    cvr_image_free(&img);
    cvr_grid_destroy(gw);
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
    cvr_tf_destroy(norm);
    cvr_tf_destroy(abs);
    cvr_grid_destroy(gc);
    cvr_grid_destroy(gn);
    cvr_ctx_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_product),
        cmocka_unit_test(test_dither),
        cmocka_unit_test(test_float_out),
        cmocka_unit_test(test_no_scalar_cli),
        cmocka_unit_test(test_constant_scalar_cli),
        cmocka_unit_test(test_library_checks),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
