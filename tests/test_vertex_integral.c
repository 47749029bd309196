/* test_vertex_integral.c — the integral vertex rule (issue 15; rules MS8-MS9 of
 * src/methods/method_shared.c, G1-G3 of src/view/segment_integral.c): the exact per-vertex
 * segment integral against the oracle's single ray through the same vertex (1e-12), a single
 * cell seen face-on against the oracle at every vertex pixel, the rule's refusals and names, and
 * the accuracy of the new rule (and of its refined form, MS10) against the paper's mean rule on
 * issue 15's two cases (the box and the blunt fin; the fin part skips when the NASA files are
 * absent). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cvr.h"
#include "cvr/raycast.h"
#include "cvr/arrangement.h"
#include "methods/method_internal.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

/* Issue 15's box transfer function (absolute space: the box's scalar x is 0..1). */
static const cvr_tf_point box_tf[3] = {{0, 1, 0, 0, 0.2}, {0.5, 0, 1, 0, 1}, {1, 0, 0, 1, 0.5}};

/* The integral of every arrangement vertex of the single cell of box:2x2x2 (scalar x: linear, so
 * the oracle's tetrahedra see the same linear scalar along each ray) equals the oracle's ray
 * through that vertex to 1e-12, in several orthographic views, with TF breakpoints inside. */
static void test_vertex_equals_oracle_ray(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    cvr_grid *g = NULL;
    cvr_tf *tf = NULL;
    cvr_raycaster *rc = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(cvr_grid_synthetic(ctx, "box:2x2x2", &g), CVR_OK);
    assert_int_equal(cvr_tf_create(ctx, box_tf, 3, 0, &tf), CVR_OK);
    assert_int_equal(cvr_raycaster_create(ctx, g, &rc), CVR_OK);
    const double u = 0.5, intensity = 0.8, opacity = 1.5;
    cvr__draw_args a;
    memset(&a, 0, sizeof a);
    a.tf = tf;
    a.intensity = intensity;
    a.seg.n = (int)cvr_tf_num_points(tf);
    a.seg.p = cvr_tf_points_abs(tf);
    a.seg.inv_u = opacity / u;
    a.seg.gain = intensity;
    cvr_raycast_opts ro = CVR_RAYCAST_OPTS_INIT;
    ro.unit_distance = u;
    ro.intensity = intensity;
    ro.opacity = opacity;
    ro.min_transmittance = 0.0;
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    const double views[][2] = {{30, 20}, {-50, 35}, {200, -15}, {10, 70}, {135, 5}};
    int checked = 0;
    double worst = 0.0;
    for (size_t v = 0; v < sizeof views / sizeof views[0]; v++) {
        cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
        vp.width = vp.height = 64;
        vp.azimuth = views[v][0];
        vp.elevation = views[v][1];
        cvr_camera cam;
        assert_int_equal(cvr_camera_fit(ctx, &vp, lo, hi, &cam), CVR_OK);
        double xyz[24], s8[8];
        for (int n = 0; n < 8; n++) {
            double w[3];
            cvr_camera_project(&cam, g->xyz + 3 * n, w);
            xyz[3 * n] = w[0];
            xyz[3 * n + 1] = w[1];
            xyz[3 * n + 2] = w[2] * cam.scale; /* I1: orthographic z' = z_eye·scale */
            s8[n] = g->scalar[n];
        }
        cvr_hex_arrangement *A = malloc(sizeof *A);
        assert_non_null(A);
        assert_int_equal(cvr_hex_arrangement_build(xyz, s8, 0u, A, NULL), CVR_OK);
        for (int i = 0; i < A->n_verts; i++) {
            const cvr_proj_vertex *pv = &A->vert[i];
            double d = (pv->z_front - pv->z_back) / cam.scale;
            if (!(d > 1e-6)) continue; /* silhouette: nothing to integrate on either side */
            double e[3], T, rgba[4], o[3], dir[3];
            cvr__vertex_integral(&a, pv->s_front, pv->s_back, d, e, &T);
            cvr_camera_ray(&cam, pv->x, pv->y, o, dir);
            assert_int_equal(cvr_raycaster_trace(ctx, rc, tf, &ro, o, dir, rgba, NULL), CVR_OK);
            for (int c = 0; c < 3; c++) {
                double err = fabs(e[c] - rgba[c]);
                worst = err > worst ? err : worst;
                if (!(err < 1e-12))
                    fail_msg("view %g/%g vertex %d channel %d: integral %.17g, oracle %.17g", views[v][0], views[v][1], i,
                             c, e[c], rgba[c]);
            }
            double ea = fabs((1.0 - T) - rgba[3]);
            worst = ea > worst ? ea : worst;
            assert_true(ea < 1e-12);
            checked++;
        }
        free(A);
    }
    print_message("vertex integrals against the oracle's rays: %d vertices, largest difference %.3g\n", checked, worst);
    assert_true(checked >= 15);
    cvr_raycaster_destroy(rc);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

/* One cell seen face-on (looking along -x: the scalar runs 1 -> 0 along every ray, across the
 * TF's breakpoint): with the integral rule every vertex pixel — the pixels at the projected
 * corners, the centre (splat's centroid) — equals the oracle, in the float buffer, for
 * faces-depth (in the exact blend, where it draws one layer), splat and incoherent projection,
 * whose polygon vertices there carry the whole chord, and in the 8-bit buffer within an 8-bit
 * step. The mean rule misses by far more. Tetra is left out: face-on, its pixels are covered by
 * several tetrahedra, each exact only at its own thick vertex (measured 0.054 at the corner
 * pixels, against the mean rule's 0.46). */
static void test_face_on_cell(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    cvr_grid *g = NULL;
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(cvr_grid_synthetic(ctx, "box:2x2x2", &g), CVR_OK);
    assert_int_equal(cvr_tf_create(ctx, box_tf, 3, 0, &tf), CVR_OK);
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    enum { S = 64 };
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = vp.height = S;
    vp.azimuth = 0.0;
    vp.elevation = 0.0;
    cvr_camera cam;
    assert_int_equal(cvr_camera_fit(ctx, &vp, lo, hi, &cam), CVR_OK);
    cvr_raycast_opts ro = CVR_RAYCAST_OPTS_INIT;
    ro.unit_distance = 0.5;
    ro.threads = 1;
    cvr_image ref = {0, 0, CVR_PIXEL_F32, NULL, NULL};
    cvr_raycaster *rc = NULL;
    assert_int_equal(cvr_raycaster_create(ctx, g, &rc), CVR_OK);
    assert_int_equal(cvr_raycaster_render(ctx, rc, tf, &cam, &ro, &ref, NULL), CVR_OK);
    /* the vertex pixels: the pixel centres nearest the projected corners, inside the square, and
     * the centre; window rows are bottom up, the image's top down */
    double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
    for (int n = 0; n < 8; n++) {
        double w[3];
        cvr_camera_project(&cam, g->xyz + 3 * n, w);
        xmin = w[0] < xmin ? w[0] : xmin;
        xmax = w[0] > xmax ? w[0] : xmax;
        ymin = w[1] < ymin ? w[1] : ymin;
        ymax = w[1] > ymax ? w[1] : ymax;
    }
    int px[5] = {(int)ceil(xmin - 0.5), (int)floor(xmax - 0.5), (int)ceil(xmin - 0.5), (int)floor(xmax - 0.5), S / 2};
    int py[5] = {(int)ceil(ymin - 0.5), (int)ceil(ymin - 0.5), (int)floor(ymax - 0.5), (int)floor(ymax - 0.5), S / 2};
    const cvr_method_id ms[3] = {CVR_METHOD_FACES_DEPTH, CVR_METHOD_SPLAT, CVR_METHOD_INCOHERENT};
    const cvr_vertex_colour rules[4] = {CVR_VERTEX_INTEGRAL, CVR_VERTEX_INTEGRAL_PREMUL, CVR_VERTEX_INTEGRAL_REFINED,
                                        CVR_VERTEX_MEAN};
    for (int m = 0; m < 3; m++)
        for (int bl = 0; bl < 2; bl++) {
            cvr_blend_mode blend = bl ? CVR_BLEND_EXACT : CVR_BLEND_LINEAR;
            if (ms[m] == CVR_METHOD_FACES_DEPTH && blend == CVR_BLEND_LINEAR) continue; /* two layers */
            cvr_renderer *r = NULL;
            assert_int_equal(cvr_renderer_create(ctx, g, ms[m], &r), CVR_OK);
            assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
            for (int k = 0; k < 4; k++) {
                int fbm = blend == CVR_BLEND_EXACT ? CVR_FB_F32 : CVR_FB_BOTH;
                cvr_fb *fb = NULL;
                cvr_raster *ra = NULL;
                assert_int_equal(cvr_fb_create(ctx, S, S, fbm, &fb), CVR_OK);
                assert_int_equal(cvr_raster_create(ctx, fb, &ra), CVR_OK);
                cvr_fb_clear(fb, 0, 0, 0, 0);
                cvr_render_opts o = CVR_RENDER_OPTS_INIT;
                o.method = ms[m];
                o.unit_distance = 0.5;
                o.blend = blend;
                o.vertex_colour = rules[k];
                assert_int_equal(cvr_renderer_draw(r, tf, &o, ra, NULL), CVR_OK);
                cvr_image img = {0, 0, CVR_PIXEL_F32, NULL, NULL}, img8 = {0, 0, CVR_PIXEL_U8, NULL, NULL};
                assert_int_equal(cvr_fb_to_image(ctx, fb, CVR_PIXEL_F32, &img), CVR_OK);
                if (fbm == CVR_FB_BOTH) assert_int_equal(cvr_fb_to_image(ctx, fb, CVR_PIXEL_U8, &img8), CVR_OK);
                double worst = 0.0, worst8 = 0.0;
                for (int q = 0; q < 5; q++) {
                    size_t at = 4 * ((size_t)(S - 1 - py[q]) * S + (size_t)px[q]);
                    for (int c = 0; c < 3; c++) {
                        double e = fabs((double)img.f32[at + (size_t)c] - (double)ref.f32[at + (size_t)c]);
                        worst = e > worst ? e : worst;
                        if (img8.u8) {
                            double e8 = fabs(img8.u8[at + (size_t)c] / 255.0 - (double)ref.f32[at + (size_t)c]);
                            worst8 = e8 > worst8 ? e8 : worst8;
                        }
                    }
                }
                print_message("face-on cell, %s %s %s: largest vertex-pixel difference f32 %.3g u8 %.3g\n",
                              cvr_method_name(ms[m]), cvr_blend_name(blend), cvr_vertex_colour_name(rules[k]), worst,
                              worst8);
                if (rules[k] == CVR_VERTEX_MEAN) {
                    assert_true(worst > 0.02); /* the paper's rule is visibly off here */
                } else {
                    assert_true(worst < 2e-6);
                    if (img8.u8) assert_true(worst8 <= 1.0 / 255.0);
                }
                cvr_image_free(&img);
                cvr_image_free(&img8);
                cvr_raster_destroy(ra);
                cvr_fb_destroy(fb);
            }
            cvr_renderer_destroy(r);
        }
    cvr_image_free(&ref);
    cvr_raycaster_destroy(rc);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

/* Names, the struct default, and the refusals: depthless has no segment, the paper's fit one
 * colour per cell; an unknown value is CVR_ERR_ARG. */
static void test_names_and_refusals(void **state)
{
    (void)state;
    cvr_render_opts o = CVR_RENDER_OPTS_INIT;
    assert_int_equal(o.vertex_colour, CVR_VERTEX_MEAN);
    assert_string_equal(cvr_vertex_colour_name(CVR_VERTEX_MEAN), "mean");
    assert_string_equal(cvr_vertex_colour_name(CVR_VERTEX_INTEGRAL), "integral");
    assert_string_equal(cvr_vertex_colour_name(CVR_VERTEX_INTEGRAL_PREMUL), "integral-premul");
    assert_string_equal(cvr_vertex_colour_name(CVR_VERTEX_INTEGRAL_REFINED), "integral-refined");
    assert_null(cvr_vertex_colour_name((cvr_vertex_colour)4));
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_vertex_colour v = CVR_VERTEX_MEAN;
    assert_int_equal(cvr_vertex_colour_from_name(ctx, "integral", &v), CVR_OK);
    assert_int_equal(v, CVR_VERTEX_INTEGRAL);
    assert_int_equal(cvr_vertex_colour_from_name(ctx, "exact", &v), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "mean, integral, integral-premul, integral-refined"));
    cvr_grid *g = NULL;
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_grid_synthetic(ctx, "box:3x3x3", &g), CVR_OK);
    assert_int_equal(cvr_tf_create(ctx, box_tf, 3, 0, &tf), CVR_OK);
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = vp.height = 16;
    cvr_camera cam;
    assert_int_equal(cvr_camera_fit(ctx, &vp, lo, hi, &cam), CVR_OK);
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    assert_int_equal(cvr_fb_create(ctx, 16, 16, CVR_FB_U8, &fb), CVR_OK);
    assert_int_equal(cvr_raster_create(ctx, fb, &ra), CVR_OK);
    for (int m = 0; m < CVR_METHOD_COUNT; m++) {
        cvr_renderer *r = NULL;
        assert_int_equal(cvr_renderer_create(ctx, g, (cvr_method_id)m, &r), CVR_OK);
        assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
        o.vertex_colour = CVR_VERTEX_INTEGRAL;
        o.blend = CVR_BLEND_LINEAR;
        cvr_status want = m == CVR_METHOD_DEPTHLESS ? CVR_ERR_UNSUPPORTED : CVR_OK;
        assert_int_equal(cvr_renderer_draw(r, tf, &o, ra, NULL), want);
        if (m == CVR_METHOD_DEPTHLESS) {
            assert_non_null(strstr(cvr_ctx_errmsg(ctx), "depthless has none"));
        } else {
            o.blend = CVR_BLEND_MULTIPASS;
            o.multipass_fit = CVR_MULTIPASS_PAPER;
            assert_int_equal(cvr_renderer_draw(r, tf, &o, ra, NULL), CVR_ERR_UNSUPPORTED);
            assert_non_null(strstr(cvr_ctx_errmsg(ctx), "consistent fit"));
            o.multipass_fit = CVR_MULTIPASS_CONSISTENT;
            assert_int_equal(cvr_renderer_draw(r, tf, &o, ra, NULL), CVR_OK);
        }
        o.blend = CVR_BLEND_LINEAR;
        o.vertex_colour = (cvr_vertex_colour)7;
        assert_int_equal(cvr_renderer_draw(r, tf, &o, ra, NULL), CVR_ERR_ARG);
        o.vertex_colour = CVR_VERTEX_MEAN;
        cvr_renderer_destroy(r);
    }
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

/* ---- accuracy on issue 15's two cases (128 x 128 here; the table is 256 x 256) ---- */

#define AS 128
static double rmse(const cvr_image *a, const cvr_image *b)
{
    double s = 0.0;
    for (size_t i = 0; i < (size_t)AS * AS; i++)
        for (int c = 0; c < 3; c++) {
            double d = (double)a->f32[4 * i + (size_t)c] - (double)b->f32[4 * i + (size_t)c];
            s += d * d;
        }
    return sqrt(s / (3.0 * AS * AS));
}

/* err[m][b][k]: method m (faces-depth, splat, incoherent, tetra), blend b (linear, exact,
 * multipass), rule k (mean, integral, integral-refined), f32 buffer. */
static void accuracy(cvr_grid *g, cvr_tf *tf, double u, double az, double el, double err[4][3][3])
{
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = vp.height = AS;
    vp.azimuth = az;
    vp.elevation = el;
    cvr_camera cam;
    assert_int_equal(cvr_camera_fit(ctx, &vp, lo, hi, &cam), CVR_OK);
    cvr_raycast_opts ro = CVR_RAYCAST_OPTS_INIT;
    ro.unit_distance = u;
    ro.threads = 1;
    cvr_image ref = {0, 0, CVR_PIXEL_F32, NULL, NULL};
    assert_int_equal(cvr_raycast_render(ctx, g, tf, &cam, &ro, &ref, NULL), CVR_OK);
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    assert_int_equal(cvr_fb_create(ctx, AS, AS, CVR_FB_F32, &fb), CVR_OK);
    assert_int_equal(cvr_raster_create(ctx, fb, &ra), CVR_OK);
    const cvr_method_id ms[4] = {CVR_METHOD_FACES_DEPTH, CVR_METHOD_SPLAT, CVR_METHOD_INCOHERENT, CVR_METHOD_TETRA};
    const cvr_blend_mode bs[3] = {CVR_BLEND_LINEAR, CVR_BLEND_EXACT, CVR_BLEND_MULTIPASS};
    for (int m = 0; m < 4; m++) {
        cvr_renderer *r = NULL;
        assert_int_equal(cvr_renderer_create(ctx, g, ms[m], &r), CVR_OK);
        assert_int_equal(cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS), CVR_OK);
        for (int b = 0; b < 3; b++)
            for (int k = 0; k < 3; k++) {
                const cvr_vertex_colour rule[3] = {CVR_VERTEX_MEAN, CVR_VERTEX_INTEGRAL, CVR_VERTEX_INTEGRAL_REFINED};
                cvr_render_opts o = CVR_RENDER_OPTS_INIT;
                o.method = ms[m];
                o.unit_distance = u;
                o.blend = bs[b];
                o.vertex_colour = rule[k];
                cvr_fb_clear(fb, 0, 0, 0, 0);
                assert_int_equal(cvr_renderer_draw(r, tf, &o, ra, NULL), CVR_OK);
                cvr_image img = {0, 0, CVR_PIXEL_F32, NULL, NULL};
                assert_int_equal(cvr_fb_to_image(ctx, fb, CVR_PIXEL_F32, &img), CVR_OK);
                err[m][b][k] = rmse(&img, &ref);
                cvr_image_free(&img);
            }
        cvr_renderer_destroy(r);
    }
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
    cvr_image_free(&ref);
    cvr_ctx_destroy(ctx);
}

static void report(const char *name, double err[4][3][3])
{
    static const char *const mn[4] = {"faces-depth", "splat", "incoherent", "tetra"};
    static const char *const bn[3] = {"linear", "exact", "multipass"};
    print_message("%s: RGB RMSE against the oracle (%dx%d, f32), mean -> integral -> refined\n", name, AS, AS);
    for (int m = 0; m < 4; m++)
        for (int b = 0; b < 3; b++)
            print_message("  %-12s %-10s %.6f -> %.6f -> %.6f\n", mn[m], bn[b], err[m][b][0], err[m][b][1],
                          err[m][b][2]);
}

/* Issue 15's box: the integral rule beats the mean rule for every method in every blend, except
 * faces-depth's linear blend, whose two layers per pixel (front and back faces, each with the
 * whole segment) double the medium under either rule: there it stays within 1 %. */
static void test_accuracy_box(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    cvr_grid *g = NULL;
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(cvr_grid_synthetic(ctx, "box:5x5x5", &g), CVR_OK);
    assert_int_equal(cvr_tf_create(ctx, box_tf, 3, 0, &tf), CVR_OK);
    double err[4][3][3];
    accuracy(g, tf, 0.5, 30.0, 20.0, err);
    report("box:5x5x5", err);
    for (int m = 0; m < 4; m++)
        for (int b = 0; b < 3; b++) {
            if (m == 0 && b == 0) {
                assert_true(err[m][b][1] < 1.01 * err[m][b][0]);
                continue;
            }
            if (!(err[m][b][1] < err[m][b][0]))
                fail_msg("method %d blend %d: integral %.6f not below mean %.6f", m, b, err[m][b][1], err[m][b][0]);
        }
    /* the best projection (incoherent, exact) gains at least a quarter */
    assert_true(err[2][1][1] < 0.75 * err[2][1][0]);
    /* refined (MS10): incoherent and tetra, whose polygons carry linear data, gain again in every
     * blend; incoherent exact at least a factor 2.5 over the unrefined integral (issue 15's
     * stretch: half VTK PT's 0.0024 at 256 x 256) */
    for (int m = 2; m < 4; m++)
        for (int b = 0; b < 3; b++) assert_true(err[m][b][2] < err[m][b][1]);
    assert_true(err[2][1][2] < 0.4 * err[2][1][1]);
    /* refined beats mean for splat, incoherent and tetra in every blend and for faces-depth's
     * linear blend; faces-depth's front faces in exact / multipass (F13) are the exception (their
     * interpolated thickness across a face is not the cell's: 0.062 against 0.040), where the
     * unrefined integral beats mean (above). So for every method and blend one of the new rules
     * beats the paper's. */
    for (int m = 0; m < 4; m++)
        for (int b = 0; b < 3; b++) {
            if (m == 0 && b > 0) continue;
            if (!(err[m][b][2] < err[m][b][0]))
                fail_msg("method %d blend %d: refined %.6f not below mean %.6f", m, b, err[m][b][2], err[m][b][0]);
        }
    for (int m = 0; m < 4; m++)
        for (int b = 0; b < 3; b++) assert_true(fmin(err[m][b][1], err[m][b][2]) < err[m][b][0]);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

/* Issue 15's blunt fin (density): its cells are thin and the TF nearly linear inside each, so the
 * two rules are within 0.2 % for every method and blend; incoherent projection, the most
 * accurate method, is better with the integral rule in every blend. Skips without the files. */
static void test_accuracy_bluntfin(void **state)
{
    (void)state;
    const char *xyz = tu_data_path(0, "bluntfinxyz.bin"), *q = tu_data_path(1, "bluntfinq.bin");
    if (!tu_file_exists(xyz) || !tu_file_exists(q)) skip();
    /* T1: a one-thread accuracy check (accuracy(): ro.threads = 1, one raster thread): under
     * make tsan (CVR_TEST_THIN) it has no race to find, and every other build runs it whole */
    if (tu_thin() > 1) skip();
    cvr_ctx *ctx = NULL;
    cvr_grid *g = NULL;
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_plot3d_opts po = CVR_PLOT3D_OPTS_INIT;
    po.function = 100;
    assert_int_equal(cvr_plot3d_load(ctx, xyz, q, &po, &g), CVR_OK);
    const cvr_tf_point pts[3] = {{0, 0.1, 0.2, 0.9, 0}, {0.3, 0.1, 0.9, 0.4, 0.3}, {1, 1, 0.2, 0.1, 1}};
    assert_int_equal(cvr_tf_create(ctx, pts, 3, 1, &tf), CVR_OK);
    double smin, smax;
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    double err[4][3][3];
    accuracy(g, tf, 3.0, 210.0, 30.0, err);
    report("bluntfin", err);
    for (int m = 0; m < 4; m++)
        for (int b = 0; b < 3; b++) assert_true(err[m][b][1] < 1.002 * err[m][b][0]);
    for (int b = 0; b < 3; b++) assert_true(err[2][b][1] < err[2][b][0]);
    /* refined: incoherent and tetra gain in every blend (incoherent exact: 0.0008 at 256 x 256,
     * below VTK PT's 0.0011) */
    for (int m = 2; m < 4; m++)
        for (int b = 0; b < 3; b++) assert_true(err[m][b][2] < err[m][b][1]);
    /* the test, on the fin: the new rule refined beats the mean rule for every method and
     * every blend (faces-depth and tetra, whose unrefined integral ties mean within 0.01 % here,
     * by 4-28 %) */
    for (int m = 0; m < 4; m++)
        for (int b = 0; b < 3; b++)
            if (!(err[m][b][2] < err[m][b][0]))
                fail_msg("fin: method %d blend %d: refined %.6f not below mean %.6f", m, b, err[m][b][2], err[m][b][0]);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_vertex_equals_oracle_ray),
        cmocka_unit_test(test_face_on_cell),
        cmocka_unit_test(test_names_and_refusals),
        cmocka_unit_test(test_accuracy_box),
        cmocka_unit_test(test_accuracy_bluntfin),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
