/* method_fixture.c — helpers shared by the method tests (scene setup, drawing, FNV-1a/64
 * golden hashes with CVR_REGEN_GOLDEN regeneration, thread-invariance loop, one-cell grids);
 * see method_fixture.h. Test support only: asserts with cmocka. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "method_fixture.h"
#include "raster/raster_internal.h"
#include "testutil.h"

cvr_view_params mf_view(int width, int height, double az, double el, double fov)
{
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = width;
    vp.height = height;
    vp.azimuth = az;
    vp.elevation = el;
    vp.fov = fov;
    return vp;
}

cvr_grid *mf_synth(const char *spec)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, spec, &g), CVR_OK);
    return g;
}

double mf_camera_fit(const cvr_grid *g, const cvr_view_params *vp, cvr_camera *cam)
{
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    assert_int_equal(cvr_camera_fit(NULL, vp, lo, hi, cam), CVR_OK);
    return sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

cvr_renderer *mf_renderer(cvr_ctx *ctx, cvr_grid *g, cvr_method_id m, const cvr_camera *cam)
{
    cvr_renderer *r = NULL;
    assert_int_equal(cvr_renderer_create(ctx, g, m, &r), CVR_OK);
    if (cam) assert_int_equal(cvr_renderer_set_view(r, cam, CVR_ORDER_BFSDFS), CVR_OK);
    return r;
}

void mf_scene_open(mf_scene *s, cvr_grid *g, const cvr_view_params *vp, cvr_fb_mode mode, cvr_method_id m,
                   int raster_threads, int threads, cvr_order_method order)
{
    memset(s, 0, sizeof *s);
    s->g = g;
    double smin, smax;
    mf_camera_fit(g, vp, &s->cam);
    assert_int_equal(cvr_tf_create_default(NULL, &s->tf), CVR_OK);
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(s->tf, smin, smax);
    assert_int_equal(cvr_fb_create(NULL, vp->width, vp->height, mode, &s->fb), CVR_OK);
    assert_int_equal(cvr_raster_create(NULL, s->fb, &s->ra), CVR_OK);
    assert_int_equal(cvr_raster_threads(s->ra, raster_threads), CVR_OK);
    assert_int_equal(cvr_renderer_create(NULL, g, m, &s->r), CVR_OK);
    if (threads >= 0) assert_int_equal(cvr_renderer_set_threads(s->r, threads), CVR_OK);
    assert_int_equal(cvr_renderer_set_view(s->r, &s->cam, order), CVR_OK);
}

uint64_t mf_scene_draw(mf_scene *s, const cvr_tf *tf, const cvr_render_opts *o, const uint8_t *sel, uint64_t *frags)
{
    cvr_fb_clear(s->fb, 0, 0, 0, 1);
    assert_int_equal(cvr_renderer_draw(s->r, tf ? tf : s->tf, o, s->ra, sel), CVR_OK);
    if (frags) {
        cvr_raster_stats last, total;
        cvr_raster_get_stats(s->ra, &last, &total);
        *frags = last.fragments;
    }
    return mf_fb_hash(s->fb);
}

void mf_scene_close(mf_scene *s)
{
    cvr_renderer_destroy(s->r);
    cvr_raster_destroy(s->ra);
    cvr_fb_destroy(s->fb);
    cvr_tf_destroy(s->tf);
    cvr_grid_destroy(s->g);
}

uint64_t mf_fnv(const uint8_t *p, size_t n)
{
    uint64_t h = 1469598103934665603ull; /* FNV-1a/64 */
    for (size_t i = 0; i < n; i++) { h ^= p[i]; h *= 1099511628211ull; }
    return h;
}

uint64_t mf_fb_hash(const cvr_fb *fb)
{
    int w, h;
    cvr_fb_size(fb, &w, &h);
    const uint8_t *p = cvr_fb_u8(fb);
    if (p) return mf_fnv(p, (size_t)w * (size_t)h * 4);
    return mf_fnv((const uint8_t *)cvr_fb_f32(fb), (size_t)w * (size_t)h * 4 * sizeof(float));
}

uint64_t mf_fb_rgb_sum(const cvr_fb *fb)
{
    int w, h;
    cvr_fb_size(fb, &w, &h);
    const uint8_t *u = cvr_fb_u8(fb);
    uint64_t sum = 0;
    for (size_t i = 0; i < (size_t)w * (size_t)h * 4; i += 4) sum += u[i] + u[i + 1] + u[i + 2];
    return sum;
}

cvr_tf *mf_tf_constant(const double rgb[3], double tau)
{
    cvr_tf_point pts[2] = {{0, rgb[0], rgb[1], rgb[2], tau}, {1, rgb[0], rgb[1], rgb[2], tau}};
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create(NULL, pts, 2, 0, &tf), CVR_OK);
    return tf;
}

cvr_tf *mf_tf_three(const cvr_grid *g)
{
    cvr_tf_point pts[3] = {{0, 1, 0, 0, 2}, {0.5, 0, 0, 1, 0}, {1, 0, 1, 0, 3}};
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create(NULL, pts, 3, 1, &tf), CVR_OK);
    double smin, smax;
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    return tf;
}

void mf_unit_cube(double c[8][3])
{
    for (int n = 0; n < 8; n++) {
        c[n][0] = n & 1;
        c[n][1] = (n >> 1) & 1;
        c[n][2] = (n >> 2) & 1;
    }
}

void mf_frustum(double c[8][3])
{
    for (int n = 0; n < 8; n++) {
        int i = n & 1, j = (n >> 1) & 1, k = (n >> 2) & 1;
        if (!k) { c[n][0] = 2.0 * i; c[n][1] = 2.0 * j; c[n][2] = 0.0; }
        else { c[n][0] = 0.6 + 0.8 * i; c[n][1] = 0.3 + 0.8 * j; c[n][2] = 1.3; }
    }
}

void mf_affine(double c[8][3], const double m[3][3], const double t[3])
{
    for (int n = 0; n < 8; n++) {
        double p[3] = {c[n][0], c[n][1], c[n][2]};
        for (int a = 0; a < 3; a++) c[n][a] = m[a][0] * p[0] + m[a][1] * p[1] + m[a][2] * p[2] + t[a];
    }
}

double mf_lin_scalar(const double p[3]) { return 1.0 + 2.0 * p[0] + 3.0 * p[1] - p[2]; }

cvr_grid *mf_one_cell(double c[8][3], double (*scalar)(const double p[3]), double k)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_create(NULL, 2, 2, 2, &g), CVR_OK);
    double *xyz = cvr_grid_xyz(g), *s = cvr_grid_scalar(g);
    for (int n = 0; n < 8; n++) {
        for (int a = 0; a < 3; a++) xyz[3 * n + a] = c[n][a];
        s[n] = scalar ? scalar(c[n]) : k;
    }
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    return g;
}

void mf_goldens(const char *stem, const char *label, const mf_gcase *cases, size_t ncases, cvr_method_id m,
                int raster_threads, int threads)
{
    char path[256];
    snprintf(path, sizeof path, "tests/golden/%s.txt", stem);
    int regen = getenv("CVR_REGEN_GOLDEN") && *getenv("CVR_REGEN_GOLDEN") == '1';
    size_t len = 0;
    unsigned char *text = regen ? NULL : tu_read_file(path, &len);
    if (!regen && !text) fail_msg("%s missing (regenerate: CVR_REGEN_GOLDEN=1 from the project root)", path);
    if (text) text[len] = '\0'; /* tu_read_file allocates len + 1 bytes */
    char out[4096];
    size_t o = (size_t)snprintf(out, sizeof out,
                                "# FNV-1a/64 of the 8-bit RGBA framebuffer (bottom row first), 61x47, %s.\n"
                                "# Regenerate: CVR_REGEN_GOLDEN=1 build/tests/test_method_%s (from the project root).\n",
                                label, stem);
    for (size_t i = 0; i < ncases; i++) {
        const mf_gcase *gc = &cases[i];
        cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
        ro.method = m;
        ro.opacity = gc->opacity;
        ro.intensity = gc->intensity;
        ro.variant = (cvr_depthless_variant)gc->variant;
        ro.splat_overlap = gc->overlap;
        const char *name = gc->name;
        uint64_t h = mf_golden_hash(gc->spec, gc->az, gc->el, gc->fov, &ro, m, raster_threads, threads);
        o += (size_t)snprintf(out + o, sizeof out - o, "%s %016llx\n", name, (unsigned long long)h);
        if (!regen) {
            char key[128];
            snprintf(key, sizeof key, "%s %016llx\n", name, (unsigned long long)h);
            if (!strstr((const char *)text, key)) fail_msg("golden %s: got %016llx, not in %s", name, (unsigned long long)h, path);
        }
    }
    if (regen) assert_int_equal(tu_write_file(path, out, o), 0);
    free(text);
}

uint64_t mf_golden_hash(const char *spec, double az, double el, double fov, const cvr_render_opts *ro, cvr_method_id m,
                        int raster_threads, int threads)
{
    cvr_view_params vp = mf_view(61, 47, az, el, fov);
    mf_scene s;
    mf_scene_open(&s, mf_synth(spec), &vp, CVR_FB_U8, m, raster_threads, threads, CVR_ORDER_BFSDFS);
    uint64_t h = mf_scene_draw(&s, NULL, ro, NULL, NULL);
    mf_scene_close(&s);
    return h;
}

void mf_threads_invariant(const char *const *specs, size_t nspecs, mf_threads_fn fn, void *ud)
{
    for (size_t k = 0; k < nspecs; k++)
        for (int alt = 0; alt < 2; alt++) {
            uint64_t ref = 0;
            for (int t = 1; t <= 4; t++) {
                uint64_t hsh = fn(specs[k], alt, t, ud);
                if (t == 1) ref = hsh;
                else if (hsh != ref) fail_msg("%s variant %d: %d threads give %016llx, 1 thread %016llx", specs[k], alt, t,
                                              (unsigned long long)hsh, (unsigned long long)ref);
            }
        }
}

cvr_grid *mf_nasa_grid(int k, const char **name)
{
    const char *names[2][2] = {{"bluntfinxyz.bin", "bluntfinq.bin"}, {"postxyz.bin", "postq.bin"}};
    const char *xyz = tu_data_path(0, names[k][0]), *q = tu_data_path(1, names[k][1]);
    if (name) *name = names[k][0];
    if (!tu_file_exists(xyz) || !tu_file_exists(q)) return NULL;
    cvr_plot3d_opts po = CVR_PLOT3D_OPTS_INIT;
    /* The post's density is constant (1 .. 1), refused under the normalized default transfer
     * function (rule SC2 of src/view/scalar_check.c): the post uses velocity magnitude. */
    po.function = k ? 153 : 100;
    cvr_grid *g = NULL;
    assert_int_equal(cvr_plot3d_load(NULL, xyz, q, &po, &g), CVR_OK);
    return g;
}

mf_drawn mf_draw_copy(cvr_renderer *r, const cvr_tf *tf, const cvr_render_opts *o, int w, int h, cvr_fb_mode mode,
                      int raster_threads, unsigned debug)
{
    mf_drawn d;
    memset(&d, 0, sizeof d);
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    assert_int_equal(cvr_fb_create(NULL, w, h, mode, &fb), CVR_OK);
    assert_int_equal(cvr_raster_create(NULL, fb, &ra), CVR_OK);
    assert_int_equal(cvr_raster_threads(ra, raster_threads), CVR_OK);
    cvr__raster_debug(ra, debug);
    cvr_fb_clear(fb, 0.05f, 0.1f, 0.0f, 0.0f);
    assert_int_equal(cvr_renderer_draw(r, tf, o, ra, NULL), CVR_OK);
    cvr_raster_get_stats(ra, &d.st, NULL);
    cvr_renderer_counters(r, &d.rc);
    const size_t n = (size_t)w * (size_t)h * 4;
    if (cvr_fb_u8(fb)) {
        d.u8 = malloc(n);
        assert_non_null(d.u8);
        memcpy(d.u8, cvr_fb_u8(fb), n);
    }
    if (cvr_fb_f32(fb)) {
        d.f32 = malloc(n * sizeof(float));
        assert_non_null(d.f32);
        memcpy(d.f32, cvr_fb_f32(fb), n * sizeof(float));
    }
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
    return d;
}

void mf_drawn_free(mf_drawn *d)
{
    free(d->u8);
    free(d->f32);
    d->u8 = NULL;
    d->f32 = NULL;
}
