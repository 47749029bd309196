/* test_camera_inside.c — fly-through views (issue 15): the placed camera (view.h V7: eye,
 * look-at, up), point location in the curvilinear grid (raycast.c E1), the oracle with the eye
 * inside the grid (E2-E4) against closed forms (a constant box), refined references (warped with
 * an analytic field), the polygonal annulus (ogrid: the exit into the hole and the re-entry), the
 * limit of an outside view as the eye approaches the boundary, blanked cells, the located start
 * (E2) against the walk from the boundary (E4), the projection methods from inside (RMSE table),
 * and the CLI's --eye / --look-at / --up (cli_view.c V8). */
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
#include "oracle/ray_internal.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

#define PI 3.14159265358979323846

static uint64_t xs64(uint64_t *s)
{
    uint64_t x = *s;
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    return *s = x;
}
static double urand(uint64_t *s) { return (double)(xs64(s) >> 11) * (1.0 / 9007199254740992.0); }
static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

typedef double (*field)(const double p[3]);

static cvr_grid *box_grid(int ni, int nj, int nk, const double *xs, const double *ys, const double *zs, field f)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_create(NULL, ni, nj, nk, &g), CVR_OK);
    double *xyz = cvr_grid_xyz(g), *s = cvr_grid_scalar(g);
    for (int k = 0; k < nk; k++)
        for (int j = 0; j < nj; j++)
            for (int i = 0; i < ni; i++) {
                size_t p = (size_t)i + (size_t)ni * ((size_t)j + (size_t)nj * (size_t)k);
                xyz[3 * p] = xs[i], xyz[3 * p + 1] = ys[j], xyz[3 * p + 2] = zs[k];
                s[p] = f(xyz + 3 * p);
            }
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    return g;
}

static double f_const(const double p[3])
{
    (void)p;
    return 0.7;
}

static cvr_tf *tf_points(const cvr_tf_point *p, size_t n)
{
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create(NULL, p, n, 0, &tf), CVR_OK);
    return tf;
}

/* Slab: the parameters t0 <= t1 where the line o + t d is inside [lo, hi]; 0 when it misses. */
static int slab(const double lo[3], const double hi[3], const double o[3], const double d[3], double *t0, double *t1)
{
    double a = -INFINITY, b = INFINITY;
    *t0 = *t1 = 0.0;
    for (int k = 0; k < 3; k++) {
        if (d[k] == 0.0) {
            if (o[k] < lo[k] || o[k] > hi[k]) return 0;
            continue;
        }
        double u = (lo[k] - o[k]) / d[k], v = (hi[k] - o[k]) / d[k];
        if (u > v) {
            double w = u;
            u = v, v = w;
        }
        if (u > a) a = u;
        if (v < b) b = v;
    }
    if (!(b > a)) return 0;
    *t0 = a, *t1 = b;
    return 1;
}

static void trace(const cvr_raycaster *rc, const cvr_tf *tf, double u, const double o[3], const double d[3], double rgba[4],
                  cvr_raycast_stats *st)
{
    cvr_raycast_opts opt = CVR_RAYCAST_OPTS_INIT;
    opt.unit_distance = u;
    opt.min_transmittance = 0.0;
    assert_int_equal(cvr_raycaster_trace(NULL, rc, tf, &opt, o, d, rgba, st), CVR_OK);
    for (int c = 0; c < 4; c++) assert_false(isnan(rgba[c]));
}

static cvr_view_params placed(int w, int h, double fov, const double eye[3], const double at[3])
{
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = w, vp.height = h, vp.fov = fov, vp.placed = 1;
    memcpy(vp.eye, eye, sizeof vp.eye);
    memcpy(vp.look_at, at, sizeof vp.look_at);
    return vp;
}

static void place_cam(const cvr_grid *g, const cvr_view_params *vp, cvr_camera *cam)
{
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    assert_int_equal(cvr_camera_fit(NULL, vp, lo, hi, cam), CVR_OK);
}

static void render(const cvr_raycaster *rc, const cvr_tf *tf, double u, const cvr_camera *cam, int threads, cvr_image *img,
                   cvr_raycast_stats *st)
{
    cvr_raycast_opts o = CVR_RAYCAST_OPTS_INIT;
    o.unit_distance = u;
    o.min_transmittance = 0.0;
    o.threads = threads;
    assert_int_equal(cvr_raycaster_render(NULL, rc, tf, cam, &o, img, st), CVR_OK);
}

/* The pixel (i, j) of an image (top row first) against the ray through its centre. */
static const float *pixel(const cvr_image *img, int i, int jw) { return img->f32 + 4 * ((size_t)(img->height - 1 - jw) * (size_t)img->width + (size_t)i); }

/* ---- V7: the placed camera ------------------------------------------------------------- */

static void test_placed_camera(void **state)
{
    (void)state;
    const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    double eye[3] = {1, 2, 3}, at[3] = {4, 6, 3};
    cvr_view_params vp = placed(200, 100, 60.0, eye, at);
    cvr_camera c;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &c), CVR_OK);
    assert_int_equal(c.perspective, 1);
    const double back[3] = {-0.6, -0.8, 0.0}, right[3] = {0.8, -0.6, 0.0}, up[3] = {0, 0, 1};
    for (int a = 0; a < 3; a++) {
        assert_true(fabs(c.back[a] - back[a]) < 1e-15);
        assert_true(fabs(c.right[a] - right[a]) < 1e-15);
        assert_true(fabs(c.up[a] - up[a]) < 1e-15);
        assert_true(c.eye[a] == eye[a] && c.center[a] == at[a]);
    }
    assert_true(fabs(c.focal - 50.0 / tan(PI / 6.0)) < 1e-12);
    /* the look-at point at the centre, 5 units ahead; +up above it, +right to its right */
    double w[3];
    cvr_camera_project(&c, at, w);
    assert_true(fabs(w[0] - 100.0) < 1e-12 && fabs(w[1] - 50.0) < 1e-12 && fabs(w[2] + 5.0) < 1e-12);
    double pu[3] = {4, 6, 4}, pr[3] = {4.8, 5.4, 3};
    cvr_camera_project(&c, pu, w);
    assert_true(w[1] > 60.0 && fabs(w[0] - 100.0) < 1e-9);
    cvr_camera_project(&c, pr, w);
    assert_true(w[0] > 110.0 && fabs(w[1] - 50.0) < 1e-9);
    /* zoom multiplies the focal length, the eye stays */
    vp.zoom = 2.0;
    cvr_camera c2;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &c2), CVR_OK);
    assert_true(fabs(c2.focal - 2.0 * c.focal) < 1e-9 && c2.eye[0] == 1.0);
    vp.zoom = 1.0;
    /* roll 90: right' = up, up' = -right (V3) */
    vp.roll = 90.0;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &c2), CVR_OK);
    for (int a = 0; a < 3; a++) assert_true(fabs(c2.right[a] - up[a]) < 1e-15 && fabs(c2.up[a] + right[a]) < 1e-15);
    vp.roll = 0.0;
    /* random placements: orthonormal right-handed frames; rays through projected points hit them */
    uint64_t s = 11;
    for (int t = 0; t < 200; t++) {
        double e[3], l[3], u[3];
        for (int a = 0; a < 3; a++) e[a] = 4 * urand(&s) - 2, l[a] = 4 * urand(&s) - 2, u[a] = 2 * urand(&s) - 1;
        cvr_view_params v = placed(64 + t, 48 + t / 2, 20 + 0.5 * t, e, l);
        memcpy(v.up, u, sizeof v.up);
        v.roll = 3.0 * t;
        if (cvr_camera_fit(NULL, &v, lo, hi, &c) != CVR_OK) continue; /* up parallel: tested below */
        assert_true(fabs(dot3(c.right, c.right) - 1.0) < 1e-12 && fabs(dot3(c.up, c.up) - 1.0) < 1e-12);
        assert_true(fabs(dot3(c.right, c.up)) < 1e-12 && fabs(dot3(c.right, c.back)) < 1e-12 && fabs(dot3(c.up, c.back)) < 1e-12);
        double x[3] = {c.right[1] * c.up[2] - c.right[2] * c.up[1], c.right[2] * c.up[0] - c.right[0] * c.up[2],
                       c.right[0] * c.up[1] - c.right[1] * c.up[0]};
        assert_true(fabs(dot3(x, c.back) - 1.0) < 1e-12);
        double bl = sqrt((e[0] - l[0]) * (e[0] - l[0]) + (e[1] - l[1]) * (e[1] - l[1]) + (e[2] - l[2]) * (e[2] - l[2]));
        for (int a = 0; a < 3; a++) assert_true(fabs(c.back[a] - (e[a] - l[a]) / bl) < 1e-12);
        double p[3] = {l[0] + 0.1 * u[0], l[1] + 0.2, l[2] - 0.1}, pw[3], o[3], d[3];
        cvr_camera_project(&c, p, pw);
        if (!(pw[2] < 0.0)) continue;
        cvr_camera_ray(&c, pw[0], pw[1], o, d);
        double v2[3] = {p[0] - o[0], p[1] - o[1], p[2] - o[2]}, n = sqrt(dot3(v2, v2));
        for (int a = 0; a < 3; a++) {
            assert_true(o[a] == e[a]);
            assert_true(fabs(d[a] - v2[a] / n) < 1e-9);
        }
    }
    /* errors */
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_view_params b = vp;
    b.fov = 0.0;
    assert_int_equal(cvr_camera_fit(ctx, &b, lo, hi, &c), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "perspective"));
    b = vp;
    memcpy(b.look_at, b.eye, sizeof b.eye);
    assert_int_equal(cvr_camera_fit(ctx, &b, lo, hi, &c), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "differ"));
    b = vp;
    b.up[0] = b.up[1] = b.up[2] = 0.0;
    assert_int_equal(cvr_camera_fit(ctx, &b, lo, hi, &c), CVR_ERR_ARG);
    b = vp;
    b.up[0] = 3.0, b.up[1] = 4.0, b.up[2] = 0.0; /* along the view direction */
    assert_int_equal(cvr_camera_fit(ctx, &b, lo, hi, &c), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "parallel"));
    b.up[0] = -0.6, b.up[1] = -0.8; /* against it */
    assert_int_equal(cvr_camera_fit(ctx, &b, lo, hi, &c), CVR_ERR_ARG);
    b = vp;
    b.eye[1] = NAN;
    assert_int_equal(cvr_camera_fit(ctx, &b, lo, hi, &c), CVR_ERR_ARG);
    b = vp;
    b.up[2] = INFINITY;
    assert_int_equal(cvr_camera_fit(ctx, &b, lo, hi, &c), CVR_ERR_ARG);
    b = vp;
    b.placed = 2;
    assert_int_equal(cvr_camera_fit(ctx, &b, lo, hi, &c), CVR_ERR_ARG);
    b = vp;
    b.width = 0;
    assert_int_equal(cvr_camera_fit(ctx, &b, lo, hi, &c), CVR_ERR_ARG);
    cvr_ctx_destroy(ctx);
    /* INIT: fitted (placed 0, up +z); a fitted camera ignores eye, look-at and up */
    cvr_view_params i0 = CVR_VIEW_PARAMS_INIT, i1 = CVR_VIEW_PARAMS_INIT;
    assert_int_equal(i0.placed, 0);
    assert_true(i0.up[0] == 0.0 && i0.up[1] == 0.0 && i0.up[2] == 1.0);
    i1.eye[0] = 7.0, i1.look_at[1] = 7.0, i1.up[2] = 0.0;
    cvr_camera a0, a1;
    assert_int_equal(cvr_camera_fit(NULL, &i0, lo, hi, &a0), CVR_OK);
    assert_int_equal(cvr_camera_fit(NULL, &i1, lo, hi, &a1), CVR_OK);
    assert_memory_equal(&a0, &a1, sizeof a0);
}

/* ---- E1: point location ------------------------------------------------------------------ */

/* p inside the closure of cell c (one of its six tets), to 1e-9 in barycentric terms. */
static int in_cell(const cvr_grid *g, size_t c, const double p[3])
{
    size_t pts[8];
    cvr_grid_cell_points(g, c, pts);
    const double *xyz = cvr_grid_xyz_const(g);
    for (int t = 0; t < 6; t++) {
        const double *v[4];
        for (int k = 0; k < 4; k++) v[k] = xyz + 3 * pts[cvr__kuhn_tets[t][k]];
        double m[3][3], r[3];
        for (int a = 0; a < 3; a++) {
            for (int k = 0; k < 3; k++) m[a][k] = v[k + 1][a] - v[0][a];
            r[a] = p[a] - v[0][a];
        }
        double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                     m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        if (fabs(det) < 1e-300) continue;
        double l[4];
        for (int k = 0; k < 3; k++) {
            double q[3][3];
            memcpy(q, m, sizeof q);
            for (int a = 0; a < 3; a++) q[a][k] = r[a];
            l[k + 1] = (q[0][0] * (q[1][1] * q[2][2] - q[1][2] * q[2][1]) - q[0][1] * (q[1][0] * q[2][2] - q[1][2] * q[2][0]) +
                        q[0][2] * (q[1][0] * q[2][1] - q[1][1] * q[2][0])) /
                       det;
        }
        l[0] = 1.0 - l[1] - l[2] - l[3];
        if (l[0] >= -1e-9 && l[1] >= -1e-9 && l[2] >= -1e-9 && l[3] >= -1e-9) return 1;
    }
    return 0;
}

static void test_locate(void **state)
{
    (void)state;
    const char *specs[] = {"warped:9x9x9", "ogrid:9x17x5", "box:5x4x3"};
    for (int gi = 0; gi < 3; gi++) {
        cvr_grid *g = NULL;
        assert_int_equal(cvr_grid_synthetic(NULL, specs[gi], &g), CVR_OK);
        cvr_raycaster *rc = NULL;
        assert_int_equal(cvr_raycaster_create(NULL, g, &rc), CVR_OK);
        double lo[3], hi[3];
        cvr_grid_bounds(g, lo, hi);
        uint64_t s = 3 + (uint64_t)gi;
        int inside = 0, outside = 0;
        for (int t = 0; t < 400; t++) {
            double p[3];
            for (int a = 0; a < 3; a++) p[a] = lo[a] - 0.1 + (hi[a] - lo[a] + 0.2) * urand(&s);
            ptrdiff_t c = -2;
            assert_int_equal(cvr_raycaster_locate(NULL, rc, p, &c), CVR_OK);
            int want; /* the domain: unit cube (box, warped), the annulus 0.5 <= r <= 1 (ogrid) */
            double r = sqrt(p[0] * p[0] + p[1] * p[1]);
            if (gi == 1) want = p[2] > 0.0 && p[2] < 1.0 && r < 0.975 && r > 0.505; /* 16-gons: edges within cos(pi/16) */
            else want = p[0] > 0 && p[0] < 1 && p[1] > 0 && p[1] < 1 && p[2] > 0 && p[2] < 1;
            if (gi == 1 && !want && (r > 1.0 || r < 0.45 || p[2] < 0.0 || p[2] > 1.0)) assert_true(c == -1);
            if (want) {
                if (c < 0) fail_msg("%s: (%.17g, %.17g, %.17g) not located", specs[gi], p[0], p[1], p[2]);
                assert_true(in_cell(g, (size_t)c, p));
                inside++;
            } else if (c == -1) outside++;
        }
        assert_true(inside > 100 && outside > 20);
        /* interior grid points (on the faces of several cells): one of the cells around */
        int ni, nj, nk;
        cvr_grid_dims(g, &ni, &nj, &nk);
        for (int t = 0; t < 30; t++) {
            int ii = 1 + (int)(urand(&s) * (ni - 2)), jj = 1 + (int)(urand(&s) * (nj - 2)), kk = 1 + (int)(urand(&s) * (nk - 2));
            if (ii > ni - 2 || jj > nj - 2 || kk > nk - 2) continue;
            size_t pi = (size_t)ii + (size_t)ni * ((size_t)jj + (size_t)nj * (size_t)kk);
            const double *q = cvr_grid_xyz_const(g) + 3 * pi;
            ptrdiff_t c = -2;
            assert_int_equal(cvr_raycaster_locate(NULL, rc, q, &c), CVR_OK);
            assert_true(c >= 0);
            assert_true(in_cell(g, (size_t)c, q));
        }
        cvr_raycaster_destroy(rc);
        cvr_grid_destroy(g);
    }
    /* blanked cells are outside the medium */
    const double xs[] = {0, 0.25, 0.5, 0.75, 1};
    cvr_grid *g = box_grid(5, 5, 5, xs, xs, xs, f_const);
    int32_t *ib = NULL;
    assert_int_equal(cvr_grid_enable_iblank(NULL, g, &ib), CVR_OK);
    ib[2 + 5 * (2 + 5 * 2)] = 0; /* the centre point: its 8 cells, the cube [0.25, 0.75]^3 */
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    cvr_raycaster *rc = NULL;
    assert_int_equal(cvr_raycaster_create(NULL, g, &rc), CVR_OK);
    const double pin[3] = {0.4, 0.55, 0.6}, pout[3] = {0.2, 0.55, 0.6}, pnan[3] = {0, NAN, 0};
    ptrdiff_t c = 0;
    assert_int_equal(cvr_raycaster_locate(NULL, rc, pin, &c), CVR_OK);
    assert_true(c == -1);
    assert_int_equal(cvr_raycaster_locate(NULL, rc, pout, &c), CVR_OK);
    assert_true(c == (ptrdiff_t)cvr_grid_cell_index(g, 0, 2, 2));
    assert_int_equal(cvr_raycaster_locate(NULL, rc, pnan, &c), CVR_ERR_ARG);
    assert_int_equal(cvr_raycaster_locate(NULL, NULL, pin, &c), CVR_ERR_ARG);
    assert_int_equal(cvr_raycaster_locate(NULL, rc, pin, NULL), CVR_ERR_ARG);
    cvr_raycaster_destroy(rc);
    cvr_grid_destroy(g);
}

/* ---- the oracle from inside: closed forms ------------------------------------------------ */

/* Constant medium in a non-uniform box, eye inside: alpha = 1 - exp(-tau d / u) with d the
 * distance from the eye to the exit, colour C alpha; single rays (E4) and whole images (E2). */
static void test_inside_box_closed_form(void **state)
{
    (void)state;
    const double xs[] = {0.0, 0.13, 0.5, 0.61, 1.0}, ys[] = {0.0, 0.9, 1.4, 2.0}, zs[] = {0.0, 0.2, 0.45, 1.5, 2.2, 2.9, 3.0};
    cvr_grid *g = box_grid(5, 4, 7, xs, ys, zs, f_const);
    cvr_raycaster *rc = NULL;
    assert_int_equal(cvr_raycaster_create(NULL, g, &rc), CVR_OK);
    cvr_tf_point p[1] = {{0.0, 0.25, 0.5, 0.75, 0.8}};
    cvr_tf *tf = tf_points(p, 1);
    const double lo[3] = {0, 0, 0}, hi[3] = {1, 2, 3}, u = 1.7;
    uint64_t s = 9;
    double worst = 0.0;
    for (int i = 0; i < 400; i++) {
        double o[3] = {urand(&s), 2 * urand(&s), 3 * urand(&s)};
        if (i % 4 == 1) o[0] = xs[1 + (i / 4) % 3];         /* on a grid plane */
        if (i % 4 == 2) o[0] = xs[2], o[1] = ys[1], o[2] = zs[3]; /* on a grid point */
        if (i % 8 == 3) o[2] = 0.0;                               /* on the boundary */
        double th = acos(2 * urand(&s) - 1), ph = 2 * PI * urand(&s);
        double d[3] = {sin(th) * cos(ph), sin(th) * sin(ph), cos(th)}, t0, t1, rgba[4];
        assert_true(slab(lo, hi, o, d, &t0, &t1));
        double L = t1 > 0.0 ? t1 : 0.0, alpha = -expm1(-0.8 * L / u);
        cvr_raycast_stats st;
        trace(rc, tf, u, o, d, rgba, &st);
        assert_int_equal(st.lost, 0);
        double e = fabs(rgba[3] - alpha);
        for (int c = 0; c < 3; c++) e = fmax(e, fabs(rgba[c] - (&p[0].r)[c] * alpha));
        worst = fmax(worst, e);
        assert_true(e < 1e-12);
    }
    printf("inside the box, 400 rays from inside (planes, points, boundary): max error %.3e\n", worst);
    /* images: generic eye (located, E2), eye on a grid point (not located strictly: E4 for every
     * ray), 1 and 2 threads */
    const double eyes[3][3] = {{0.31, 1.17, 1.93}, {0.5, 0.9, 1.5}, {0.31, 1.17, 1.93 + 1e-7}};
    const double at[3] = {0.9, 1.8, 0.4};
    uint64_t tets[3];
    for (int e = 0; e < 3; e++) {
        cvr_view_params vp = placed(40, 30, 75.0, eyes[e], at);
        cvr_camera cam;
        place_cam(g, &vp, &cam);
        cvr_image img = {0}, img2 = {0};
        cvr_raycast_stats st;
        render(rc, tf, u, &cam, 1, &img, &st);
        assert_int_equal(st.lost, 0);
        assert_int_equal(st.rays_hit, 40 * 30);
        tets[e] = st.tets;
        double we = 0.0;
        for (int jw = 0; jw < 30; jw++)
            for (int i = 0; i < 40; i++) {
                double o[3], d[3], t0, t1;
                cvr_camera_ray(&cam, i + 0.5, jw + 0.5, o, d);
                assert_true(slab(lo, hi, o, d, &t0, &t1));
                double alpha = -expm1(-0.8 * t1 / u);
                const float *px = pixel(&img, i, jw);
                we = fmax(we, fabs(px[3] - alpha));
                for (int c = 0; c < 3; c++) we = fmax(we, fabs(px[c] - (&p[0].r)[c] * alpha));
            }
        printf("inside the box, image from eye %d: max error %.3e, %llu tets\n", e, we, (unsigned long long)st.tets);
        assert_true(we < 1e-6);
        render(rc, tf, u, &cam, 2, &img2, NULL);
        assert_memory_equal(img.f32, img2.f32, (size_t)40 * 30 * 4 * sizeof(float));
        cvr_image_free(&img);
        cvr_image_free(&img2);
    }
    /* the located start (E2) walks only ahead of the eye; the walk from the boundary (E4) also
     * walks what lies behind it */
    assert_true((double)tets[1] > 1.3 * (double)tets[2]);
    assert_true((double)tets[0] < 1.1 * (double)tets[2] && (double)tets[2] < 1.1 * (double)tets[0]);
    cvr_tf_destroy(tf);
    cvr_raycaster_destroy(rc);
    cvr_grid_destroy(g);
}

/* E2 and E4 agree: the image with the eye inside (located start) against single traces from the
 * eye (walk from the boundary), pixel by pixel. */
static void check_image_vs_trace(const cvr_raycaster *rc, const cvr_tf *tf, double u, const cvr_camera *cam, double tol,
                                 double *worst)
{
    cvr_image img = {0};
    cvr_raycast_stats st;
    render(rc, tf, u, cam, 2, &img, &st);
    assert_int_equal(st.lost, 0);
    for (int jw = 0; jw < cam->height; jw++)
        for (int i = 0; i < cam->width; i++) {
            double o[3], d[3], rgba[4];
            cvr_camera_ray(cam, i + 0.5, jw + 0.5, o, d);
            trace(rc, tf, u, o, d, rgba, NULL);
            const float *px = pixel(&img, i, jw);
            for (int c = 0; c < 4; c++) {
                double e = fabs(px[c] - rgba[c]);
                if (e > *worst) *worst = e;
                assert_true(e < tol);
            }
        }
    cvr_image_free(&img);
}

/* ---- warped: refined references ----------------------------------------------------------- */

static double f_smooth(const double p[3]) { return sin(3.0 * p[0]) * cos(2.0 * p[1]) + p[2] * p[2]; }

static void gl20(double *x, double *w)
{
    const int n = 20;
    for (int i = 0; i < n; i++) {
        double z = cos(PI * (i + 0.75) / (n + 0.5)), pp = 0.0;
        for (int it = 0; it < 100; it++) {
            double p1 = 1.0, p2 = 0.0;
            for (int j = 1; j <= n; j++) {
                double p3 = p2;
                p2 = p1;
                p1 = ((2.0 * j - 1.0) * z * p2 - (j - 1.0) * p3) / j;
            }
            pp = n * (z * p1 - p2) / (z * z - 1.0);
            double z1 = z;
            z = z1 - p1 / pp;
            if (fabs(z - z1) < 1e-17) break;
        }
        x[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * pp * pp);
    }
}

/* The linear TF of the refinement test (no clamping over f_smooth's range [-1, 2]). */
static void tf_lin(double s, double c[4])
{
    double w = (s + 1.5) / 4.0;
    c[0] = 0.2 + w * 0.8, c[1] = 0.5 - w * 0.2, c[2] = 0.9 - w * 0.8, c[3] = 0.5 + w * 2.5;
}

/* The exact ray integral of f_smooth from o (t = 0) to t1 along d: composite GL20. */
static void ref_ray(const double o[3], const double d[3], double t1, double out[4])
{
    double x[20], w[20];
    gl20(x, w);
    double rgb[3] = {0, 0, 0}, Phi0 = 0.0;
    int np = 200;
    for (int q = 0; q < np; q++) {
        double a = t1 * q / np, b = t1 * (q + 1) / np;
        for (int i = 0; i < 20; i++) {
            double t = 0.5 * (a + b) + 0.5 * (b - a) * x[i], Phi = 0.0, c[4];
            for (int k = 0; k < 20; k++) {
                double v = 0.5 * (a + t) + 0.5 * (t - a) * x[k], pu[3] = {o[0] + v * d[0], o[1] + v * d[1], o[2] + v * d[2]};
                tf_lin(f_smooth(pu), c);
                Phi += 0.5 * (t - a) * w[k] * c[3];
            }
            double pt[3] = {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]};
            tf_lin(f_smooth(pt), c);
            double e = exp(-(Phi0 + Phi)) * c[3] * 0.5 * (b - a) * w[i];
            for (int ch = 0; ch < 3; ch++) rgb[ch] += e * c[ch];
        }
        double seg = 0.0, c[4];
        for (int k = 0; k < 20; k++) {
            double v = 0.5 * (a + b) + 0.5 * (b - a) * x[k], pu[3] = {o[0] + v * d[0], o[1] + v * d[1], o[2] + v * d[2]};
            tf_lin(f_smooth(pu), c);
            seg += 0.5 * (b - a) * w[k] * c[3];
        }
        Phi0 += seg;
    }
    out[0] = rgb[0], out[1] = rgb[1], out[2] = rgb[2], out[3] = -expm1(-Phi0);
}

static cvr_grid *warped_smooth(const char *spec)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, spec, &g), CVR_OK);
    double *sc = cvr_grid_scalar(g);
    const double *xyz = cvr_grid_xyz_const(g);
    for (size_t i = 0; i < cvr_grid_num_points(g); i++) sc[i] = f_smooth(xyz + 3 * i);
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    return g;
}

/* The eye inside warped (the unit cube, warped inside): the oracle at 1x, 2x, 4x refinement
 * converges to the exact integral from the eye (second order), and the image (E2) equals the
 * traces from the eye (E4). */
static void test_inside_warped_refined(void **state)
{
    (void)state;
    cvr_tf_point p[2] = {{-1.5, 0.2, 0.5, 0.9, 0.5}, {2.5, 1.0, 0.3, 0.1, 3.0}};
    cvr_tf *tf = tf_points(p, 2);
    const double eye[3] = {0.43, 0.52, 0.47}, at[3] = {0.9, 0.3, 0.8};
    const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    const int W = 9, H = 7;
    cvr_view_params vp = placed(W, H, 80.0, eye, at);
    double ref[7][9][4];
    cvr_camera cam;
    {
        cvr_grid *g0 = warped_smooth("warped:3x3x3");
        place_cam(g0, &vp, &cam);
        cvr_grid_destroy(g0);
    }
    for (int jw = 0; jw < H; jw++)
        for (int i = 0; i < W; i++) {
            double o[3], d[3], t0, t1;
            cvr_camera_ray(&cam, i + 0.5, jw + 0.5, o, d);
            assert_true(slab(lo, hi, o, d, &t0, &t1));
            ref_ray(o, d, t1, ref[jw][i]);
        }
    const char *specs[3] = {"warped:5x5x5", "warped:9x9x9", "warped:17x17x17"};
    double err[3], agree = 0.0;
    for (int lv = 0; lv < 3; lv++) {
        cvr_grid *g = warped_smooth(specs[lv]);
        cvr_raycaster *rc = NULL;
        assert_int_equal(cvr_raycaster_create(NULL, g, &rc), CVR_OK);
        cvr_image img = {0};
        cvr_raycast_stats st;
        render(rc, tf, 1.0, &cam, 1, &img, &st);
        assert_int_equal(st.lost, 0);
        err[lv] = 0.0;
        for (int jw = 0; jw < H; jw++)
            for (int i = 0; i < W; i++)
                for (int c = 0; c < 4; c++) err[lv] = fmax(err[lv], fabs(pixel(&img, i, jw)[c] - ref[jw][i][c]));
        cvr_image_free(&img);
        check_image_vs_trace(rc, tf, 1.0, &cam, 1e-6, &agree);
        cvr_raycaster_destroy(rc);
        cvr_grid_destroy(g);
    }
    printf("inside warped, f = sin3x cos2y + z^2: max abs error 1x %.3e, 2x %.3e, 4x %.3e (ratios %.2f, %.2f); "
           "image vs traces %.2e\n",
           err[0], err[1], err[2], err[0] / err[1], err[1] / err[2], agree);
    assert_true(err[1] < 0.5 * err[0]);
    assert_true(err[2] < 0.5 * err[1]);
    assert_true(err[2] < 2e-3);
    cvr_tf_destroy(tf);
}

/* ---- ogrid: the annulus from inside -------------------------------------------------------- */

static double chord_lo, chord_hi;
/* The x-interval where the line y = h crosses the closed polygon v (m vertices); 0 if none. */
static int chord(const double (*v)[2], int m, double h)
{
    double a = INFINITY, b = -INFINITY;
    for (int i = 0; i < m; i++) {
        const double *p = v[i], *q = v[(i + 1) % m];
        if ((p[1] - h) * (q[1] - h) > 0.0 || p[1] == q[1]) continue;
        double x = p[0] + (h - p[1]) / (q[1] - p[1]) * (q[0] - p[0]);
        if (x < a) a = x;
        if (x > b) b = x;
    }
    chord_lo = a, chord_hi = b;
    return b > a;
}

/* Constant medium in ogrid: from an eye in the ring, along +x and -x (in a k plane), the path
 * length is the polygonal annulus's from the eye: out into the hole and back (two walks); from
 * an eye in the hole, the far side only. Then the image from inside against the traces. */
static void test_inside_ogrid(void **state)
{
    (void)state;
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, "ogrid:5x17x3", &g), CVR_OK);
    double *sc = cvr_grid_scalar(g);
    for (size_t i = 0; i < cvr_grid_num_points(g); i++) sc[i] = 2.0;
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    int ni, nj, nk;
    cvr_grid_dims(g, &ni, &nj, &nk);
    const double *xyz = cvr_grid_xyz_const(g);
    double outer[64][2], inner[64][2];
    int m = nj - 1;
    for (int j = 0; j < m; j++) {
        size_t pi = (size_t)ni * (size_t)j, po = (size_t)(ni - 1) + (size_t)ni * (size_t)j;
        inner[j][0] = xyz[3 * pi], inner[j][1] = xyz[3 * pi + 1];
        outer[j][0] = xyz[3 * po], outer[j][1] = xyz[3 * po + 1];
    }
    cvr_raycaster *rc = NULL;
    assert_int_equal(cvr_raycaster_create(NULL, g, &rc), CVR_OK);
    cvr_tf_point p[1] = {{0.0, 0.9, 0.8, 0.7, 0.75}};
    cvr_tf *tf = tf_points(p, 1);
    const double hs[] = {0.05, 0.2, 0.33, -0.3};
    int checked = 0;
    for (size_t hi = 0; hi < sizeof hs / sizeof hs[0]; hi++) {
        double h = hs[hi];
        assert_true(chord((const double(*)[2])outer, m, h));
        double ao = chord_lo, bo = chord_hi;
        assert_true(chord((const double(*)[2])inner, m, h));
        double ai = chord_lo, bi = chord_hi;
        const double fr[] = {0.3, 0.7};
        for (int f = 0; f < 2; f++)
            for (int dir = -1; dir <= 1; dir += 2) {
                /* eye in the left part of the ring, then in the hole */
                double ex[2] = {ao + fr[f] * (ai - ao), ai + fr[f] * (bi - ai)};
                for (int w = 0; w < 2; w++) {
                    double o[3] = {ex[w], h, 0.5}, d[3] = {(double)dir, 0, 0}, rgba[4];
                    double L;
                    if (w == 0) L = dir > 0 ? (ai - ex[w]) + (bo - bi) : ex[w] - ao;
                    else L = dir > 0 ? bo - bi : ai - ao;
                    cvr_raycast_stats st;
                    trace(rc, tf, 1.0, o, d, rgba, &st);
                    assert_int_equal(st.lost, 0);
                    assert_true(fabs(rgba[3] - -expm1(-0.75 * L)) < 1e-12);
                    checked++;
                }
            }
    }
    assert_int_equal(checked, 32);
    /* images from inside the ring, looking across the hole, and from the hole */
    double agree = 0.0;
    const double eyes[2][3] = {{-0.8, 0.07, 0.45}, {0.1, -0.05, 0.55}}, at[3] = {1.0, 0.2, 0.5};
    for (int e = 0; e < 2; e++) {
        cvr_view_params vp = placed(24, 18, 90.0, eyes[e], at);
        cvr_camera cam;
        place_cam(g, &vp, &cam);
        check_image_vs_trace(rc, tf, 1.0, &cam, 1e-6, &agree);
    }
    printf("inside ogrid: 32 rays against the polygonal annulus; images vs traces %.2e\n", agree);
    cvr_tf_destroy(tf);
    cvr_raycaster_destroy(rc);
    cvr_grid_destroy(g);
}

/* ---- the limit from outside --------------------------------------------------------------- */

/* The same view from just outside the boundary (the old path: entries at t > 0) and from just
 * inside (E1-E4) agree in the limit: the difference falls with the distance (warped, ogrid). */
static void test_outside_limit(void **state)
{
    (void)state;
    const char *specs[2] = {"warped:9x9x9", "ogrid:9x17x5"};
    /* warped: the face x = 0 of the unit cube; ogrid: the outer face near (1, 0) seen inward */
    const double base[2][3] = {{0.0, 0.45, 0.55}, {0.0, 0.0, 0.5}}, at[2][3] = {{1.0, 0.5, 0.5}, {0.0, 0.0, 0.5}};
    for (int gi = 0; gi < 2; gi++) {
        cvr_grid *g = NULL;
        assert_int_equal(cvr_grid_synthetic(NULL, specs[gi], &g), CVR_OK);
        cvr_tf *tf = NULL;
        assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
        double smin, smax;
        cvr_grid_scalar_range(g, &smin, &smax);
        cvr_tf_set_range(tf, smin, smax);
        cvr_raycaster *rc = NULL;
        assert_int_equal(cvr_raycaster_create(NULL, g, &rc), CVR_OK);
        double b[3], nrm[3];
        memcpy(b, base[gi], sizeof b);
        if (gi == 1) {
            const double *xyz = cvr_grid_xyz_const(g);
            int ni, nj, nk;
            cvr_grid_dims(g, &ni, &nj, &nk);
            /* the middle of the outer edge between j = 0 and j = 1 */
            size_t p0 = (size_t)(ni - 1), p1 = (size_t)(ni - 1) + (size_t)ni;
            b[0] = 0.5 * (xyz[3 * p0] + xyz[3 * p1]), b[1] = 0.5 * (xyz[3 * p0 + 1] + xyz[3 * p1 + 1]);
        }
        for (int a = 0; a < 3; a++) nrm[a] = b[a] - at[gi][a];
        double nl = sqrt(dot3(nrm, nrm));
        for (int a = 0; a < 3; a++) nrm[a] /= nl; /* outward, toward the eye */
        double diffs[3];
        const double eps[3] = {1e-2, 1e-4, 1e-6};
        for (int k = 0; k < 3; k++) {
            cvr_image img[2] = {{0}, {0}};
            for (int side = 0; side < 2; side++) {
                double e[3];
                for (int a = 0; a < 3; a++) e[a] = b[a] + (side ? -eps[k] : eps[k]) * nrm[a];
                cvr_view_params vp = placed(16, 12, 60.0, e, at[gi]);
                cvr_camera cam;
                place_cam(g, &vp, &cam);
                cvr_raycast_stats st;
                render(rc, tf, 0.0, &cam, 2, &img[side], &st);
                assert_int_equal(st.lost, 0);
            }
            diffs[k] = 0.0;
            for (size_t q = 0; q < (size_t)16 * 12 * 4; q++) diffs[k] = fmax(diffs[k], fabs(img[0].f32[q] - img[1].f32[q]));
            cvr_image_free(&img[0]);
            cvr_image_free(&img[1]);
        }
        printf("%s: outside vs inside at distance 1e-2, 1e-4, 1e-6 from the boundary: max diff %.3e, %.3e, %.3e\n",
               specs[gi], diffs[0], diffs[1], diffs[2]);
        assert_true(diffs[1] < 0.05 * diffs[0]);
        assert_true(diffs[2] < 1e-5);
        cvr_raycaster_destroy(rc);
        cvr_tf_destroy(tf);
        cvr_grid_destroy(g);
    }
}

/* ---- blanked cells ------------------------------------------------------------------------- */

/* A box with its central cube [0.25, 0.75]^3 blanked: the eye in it starts outside the medium
 * (the light is that of the shell beyond the hole); the eye in the shell looking through the hole
 * sees both pieces. Constant medium: closed forms from two slabs. */
static void test_blanked(void **state)
{
    (void)state;
    const double xs[] = {0, 0.25, 0.5, 0.75, 1};
    cvr_grid *g = box_grid(5, 5, 5, xs, xs, xs, f_const);
    int32_t *ib = NULL;
    assert_int_equal(cvr_grid_enable_iblank(NULL, g, &ib), CVR_OK);
    ib[2 + 5 * (2 + 5 * 2)] = 0;
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    cvr_raycaster *rc = NULL;
    assert_int_equal(cvr_raycaster_create(NULL, g, &rc), CVR_OK);
    cvr_tf_point p[1] = {{0.0, 0.25, 0.5, 0.75, 0.8}};
    cvr_tf *tf = tf_points(p, 1);
    const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1}, hlo[3] = {0.25, 0.25, 0.25}, hhi[3] = {0.75, 0.75, 0.75};
    const double eyes[2][3] = {{0.47, 0.53, 0.51}, {0.12, 0.43, 0.56}}, at[3] = {0.9, 0.6, 0.5};
    for (int e = 0; e < 2; e++) {
        cvr_view_params vp = placed(30, 20, 70.0, eyes[e], at);
        cvr_camera cam;
        place_cam(g, &vp, &cam);
        cvr_image img = {0};
        cvr_raycast_stats st;
        render(rc, tf, 1.0, &cam, 2, &img, &st);
        assert_int_equal(st.lost, 0);
        double we = 0.0;
        for (int jw = 0; jw < 20; jw++)
            for (int i = 0; i < 30; i++) {
                double o[3], d[3], t0, t1, h0, h1, rgba[4];
                cvr_camera_ray(&cam, i + 0.5, jw + 0.5, o, d);
                assert_true(slab(lo, hi, o, d, &t0, &t1));
                double L = t1;
                if (slab(hlo, hhi, o, d, &h0, &h1) && h1 > 0.0) L -= h1 - (h0 > 0.0 ? h0 : 0.0);
                double alpha = -expm1(-0.8 * L);
                const float *px = pixel(&img, i, jw);
                we = fmax(we, fabs(px[3] - alpha));
                for (int c = 0; c < 3; c++) we = fmax(we, fabs(px[c] - (&p[0].r)[c] * alpha));
                trace(rc, tf, 1.0, o, d, rgba, NULL);
                assert_true(fabs(rgba[3] - alpha) < 1e-12);
            }
        printf("blanked centre, eye %s: max error %.3e\n", e ? "in the shell" : "in the blanked hole", we);
        assert_true(we < 1e-6);
        cvr_image_free(&img);
    }
    cvr_tf_destroy(tf);
    cvr_raycaster_destroy(rc);
    cvr_grid_destroy(g);
}

/* ---- the CLI (cli_view.c V8) and the projection methods from inside -------------------------- */

static char out[16384];

static int run(const char *sub, const char *args)
{
    static char cmd[16384];
    snprintf(cmd, sizeof cmd, "%s %s %s 2>&1", tu_cli(), sub, args);
    return tu_run(cmd, out, sizeof out);
}

static const char *tmp(const char *name)
{
    static char buf[4][1024];
    static int slot;
    slot = (slot + 1) & 3;
    snprintf(buf[slot], sizeof buf[slot], "%s/%s", tu_tmpdir(), name);
    return buf[slot];
}

static void read_image(const char *path, cvr_image *img)
{
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    if (cvr_image_read(ctx, path, img) != CVR_OK) fail_msg("read %s: %s", path, cvr_ctx_errmsg(ctx));
    cvr_ctx_destroy(ctx);
}

static void expect_error(const char *sub, const char *args, const char *msg)
{
    int rc = run(sub, args);
    if (rc != 2 || !strstr(out, msg)) fail_msg("cvr %s %s: exit %d, want 2 and '%s'; got:\n%s", sub, args, rc, msg, out);
}

static void test_cli_placed(void **state)
{
    (void)state;
    char args[4096];
    const char *exr = tmp("in.exr");
    const char *view = "--eye 0.4,0.55,0.45 --look-at 1,0.8,0.6 --up 0,0.2,1 --perspective 65";
    snprintf(args, sizeof args, "--grid warped:9x9x9 --size 32x24 %s --threads 2 --stats -o %s", view, exr);
    assert_int_equal(run("raycast", args), 0);
    assert_non_null(strstr(out, "lost 0"));
    assert_non_null(strstr(out, "hit 768"));
    cvr_image a = {0}, b = {0};
    read_image(exr, &a);
    /* the same through the library */
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, "warped:9x9x9", &g), CVR_OK);
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
    double smin, smax;
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    const double eye[3] = {0.4, 0.55, 0.45}, at[3] = {1, 0.8, 0.6};
    cvr_view_params vp = placed(32, 24, 65.0, eye, at);
    vp.up[1] = 0.2;
    cvr_camera cam;
    place_cam(g, &vp, &cam);
    cvr_raycast_opts o = CVR_RAYCAST_OPTS_INIT;
    o.unit_distance = 0.0;
    o.background[3] = 1.0;
    assert_int_equal(cvr_raycast_render(NULL, g, tf, &cam, &o, &b, NULL), CVR_OK);
    assert_memory_equal(a.f32, b.f32, (size_t)32 * 24 * 4 * sizeof(float));
    cvr_image_free(&a);
    cvr_image_free(&b);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    /* every subcommand takes the placed camera */
    snprintf(args, sizeof args, "--grid warped:9x9x9 --size 32x24 %s --method incoherent -o %s", view, tmp("in.png"));
    assert_int_equal(run("render", args), 0);
    snprintf(args, sizeof args, "--grid warped:9x9x9 --size 32x24 %s --verify", view);
    assert_int_equal(run("order", args), 0);
    assert_non_null(strstr(out, "cycles:"));
    snprintf(args, sizeof args, "16 12 --grid warped:9x9x9 --size 32x24 %s --method tetra", view);
    assert_int_equal(run("pick", args), 0);
    assert_int_equal(run("help", "render"), 0);
    assert_non_null(strstr(out, "  --eye X,Y,Z "));
    assert_non_null(strstr(out, "  --look-at X,Y,Z "));
    assert_non_null(strstr(out, "  --up X,Y,Z "));
    /* V8: errors, exit 2 with a message */
    const char *o2 = tmp("x.exr");
    snprintf(args, sizeof args, "--grid box:5x5x5 --eye 0.5,0.5,0.5 --look-at 1,1,1 -o %s", o2);
    expect_error("raycast", args, "--eye needs --perspective");
    snprintf(args, sizeof args, "--grid box:5x5x5 --azimuth 10 --eye 0.5,0.5,0.5 --look-at 1,1,1 --perspective 50 -o %s", o2);
    expect_error("raycast", args, "--eye conflicts with --azimuth");
    snprintf(args, sizeof args, "--grid box:5x5x5 --eye 0.5,0.5,0.5 --elevation 10 --look-at 1,1,1 --perspective 50 -o %s", o2);
    expect_error("raycast", args, "--elevation conflicts with --eye");
    snprintf(args, sizeof args, "--grid box:5x5x5 --eye 0.5,0.5,0.5 --look-at 1,1,1 --zoom 2 --perspective 50 -o %s", o2);
    expect_error("render", args, "--zoom conflicts with --eye");
    snprintf(args, sizeof args, "--grid box:5x5x5 --look-at 1,1,1 --perspective 50 -o %s", o2);
    expect_error("raycast", args, "--look-at needs --eye");
    snprintf(args, sizeof args, "--grid box:5x5x5 --up 0,1,0 --perspective 50 -o %s", o2);
    expect_error("raycast", args, "--up needs --eye");
    snprintf(args, sizeof args, "--grid box:5x5x5 --eye 0.5,0.5,0.5 --perspective 50 -o %s", o2);
    expect_error("raycast", args, "--eye needs --look-at");
    snprintf(args, sizeof args, "--grid box:5x5x5 --eye 0.5,0.5 --look-at 1,1,1 --perspective 50 -o %s", o2);
    expect_error("raycast", args, "--eye: expected X,Y,Z");
    snprintf(args, sizeof args, "--grid box:5x5x5 --eye 0.5,0.5,0.5 --look-at 1,1,nan --perspective 50 -o %s", o2);
    expect_error("raycast", args, "--look-at: expected X,Y,Z");
    snprintf(args, sizeof args, "--grid box:5x5x5 --eye 0.5,0.5,0.5 --look-at 0.5,0.5,1 --perspective 50 -o %s", o2);
    expect_error("raycast", args, "parallel to the view direction");
    snprintf(args, sizeof args, "--grid box:5x5x5 --eye 0.5,0.5,0.5 --look-at 0.5,0.5,0.5 --perspective 50 --method tetra -o %s",
             tmp("x.png"));
    expect_error("render", args, "must differ");
    snprintf(args, sizeof args, "--grid box:5x5x5 --eye 1,2,3,4 --look-at 0,0,0 --perspective 50");
    expect_error("order", args, "--eye: expected X,Y,Z");
}

/* RGB RMSE of `cvr render --compare` (the overall row). */
static double compare_rmse(const char *args)
{
    int rc = run("render", args);
    if (rc != 0) fail_msg("cvr render %s: exit %d\n%s", args, rc, out);
    const char *p = strstr(out, "\noverall");
    assert_non_null(p);
    return strtod(p + 8, NULL);
}

/* The projection methods from inside (they skip cells with a corner nearer than the near
 * distance, docs/views.md): RGB RMSE against the oracle, f32, for an inside view and an outside
 * perspective view of box and warped. The near cells are missing from inside, so the inside
 * errors are larger; every method must still render and stay within sane bounds. */
static void test_methods_inside(void **state)
{
    (void)state;
    const char *grids[2] = {"box:9x9x9", "warped:9x9x9"};
    const char *views[2] = {"--eye 0.5,0.5,0.5 --look-at 1,0.8,0.6 --perspective 60",
                            "--eye -0.9,-0.4,0.9 --look-at 0.5,0.5,0.5 --perspective 60"};
    const char *methods[5] = {"depthless", "faces-depth", "splat", "incoherent", "tetra"};
    char args[4096];
    printf("RGB RMSE against the oracle, 64x64, f32, linear blend:\n");
    printf("%-14s %-8s %10s %10s %10s %10s %10s\n", "grid", "view", methods[0], methods[1], methods[2], methods[3], methods[4]);
    for (int gi = 0; gi < 2; gi++)
        for (int v = 0; v < 2; v++) {
            char truth[1024];
            snprintf(truth, sizeof truth, "%s", tmp("truth.exr"));
            snprintf(args, sizeof args, "--grid %s --size 64x64 %s --method raycast -o %s", grids[gi], views[v], truth);
            assert_int_equal(run("render", args), 0);
            double e[5];
            for (int m = 0; m < 5; m++) {
                snprintf(args, sizeof args, "--grid %s --size 64x64 %s --method %s --framebuffer f32 -o %s --compare %s",
                         grids[gi], views[v], methods[m], tmp("m.exr"), truth);
                e[m] = compare_rmse(args);
                assert_true(isfinite(e[m]) && e[m] >= 0.0 && e[m] < 0.6);
            }
            printf("%-14s %-8s %10.4f %10.4f %10.4f %10.4f %10.4f\n", grids[gi], v ? "outside" : "inside", e[0], e[1], e[2],
                   e[3], e[4]);
        }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_placed_camera),     cmocka_unit_test(test_locate),
        cmocka_unit_test(test_inside_box_closed_form), cmocka_unit_test(test_inside_warped_refined),
        cmocka_unit_test(test_inside_ogrid),      cmocka_unit_test(test_outside_limit),
        cmocka_unit_test(test_blanked),           cmocka_unit_test(test_cli_placed),
        cmocka_unit_test(test_methods_inside),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
