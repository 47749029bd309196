/* test_camera.c — the camera (view.h rules V1-V6): axis conventions, project/ray round trips,
 * auto-fit keeps the bounding box inside the viewport, facing tests, argument errors. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <string.h>
#include "cvr.h"

static uint64_t rng_next(uint64_t *s)
{
    uint64_t x = *s;
    x ^= x >> 12;
    x ^= x << 25;
    x ^= x >> 27;
    *s = x;
    return x * 2685821657736338717ull;
}
static double rng_unit(uint64_t *s) { return (double)(rng_next(s) >> 11) / 9007199254740992.0; }

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void near3(const double a[3], const double b[3], double tol)
{
    for (int i = 0; i < 3; i++) assert_true(fabs(a[i] - b[i]) <= tol);
}

/* V1, V2: azimuth 0, elevation 0: viewer on +x, +y right, +z up; right-handed frame. */
static void test_axes(void **state)
{
    (void)state;
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.azimuth = 0.0;
    vp.elevation = 0.0;
    double lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
    cvr_camera c;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &c), CVR_OK);
    double bx[3] = {1, 0, 0}, ey[3] = {0, 1, 0}, ez[3] = {0, 0, 1};
    near3(c.back, bx, 1e-15);
    near3(c.right, ey, 1e-15);
    near3(c.up, ez, 1e-15);
    assert_int_equal(c.perspective, 0);
    /* the point nearer the viewer (+x) has the larger z_win */
    double pnear[3] = {1, 0, 0}, pfar[3] = {-1, 0, 0}, wn[3], wf[3];
    cvr_camera_project(&c, pnear, wn);
    cvr_camera_project(&c, pfar, wf);
    assert_true(wn[2] > wf[2]);
    /* +y is to the right, +z up on screen; centre at the viewport centre */
    double py[3] = {0, 1, 0}, pz[3] = {0, 0, 1}, o[3] = {0, 0, 0}, w[3];
    cvr_camera_project(&c, o, w);
    assert_true(fabs(w[0] - 256.0) < 1e-9 && fabs(w[1] - 256.0) < 1e-9);
    cvr_camera_project(&c, py, w);
    assert_true(w[0] > 256.0 + 1.0);
    cvr_camera_project(&c, pz, w);
    assert_true(w[1] > 256.0 + 1.0);
    /* V4: sphere radius sqrt(3) fits 512 pixels: scale = 512 / (2 sqrt 3) */
    assert_true(fabs(c.scale - 512.0 / (2.0 * sqrt(3.0))) < 1e-9);
    /* azimuth 90: viewer on +y; elevation 90: viewer on +z */
    vp.azimuth = 90.0;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &c), CVR_OK);
    near3(c.back, ey, 1e-15);
    vp.elevation = 90.0;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &c), CVR_OK);
    near3(c.back, ez, 1e-15);
    /* frames stay orthonormal and right-handed for any angles */
    uint64_t s = 5;
    for (int t = 0; t < 200; t++) {
        vp.azimuth = 720.0 * rng_unit(&s) - 360.0;
        vp.elevation = 180.0 * rng_unit(&s) - 90.0;
        vp.roll = 360.0 * rng_unit(&s);
        assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &c), CVR_OK);
        assert_true(fabs(dot3(c.right, c.right) - 1.0) < 1e-12);
        assert_true(fabs(dot3(c.up, c.up) - 1.0) < 1e-12);
        assert_true(fabs(dot3(c.back, c.back) - 1.0) < 1e-12);
        assert_true(fabs(dot3(c.right, c.up)) < 1e-12);
        assert_true(fabs(dot3(c.right, c.back)) < 1e-12);
        double x[3] = {c.right[1] * c.up[2] - c.right[2] * c.up[1], c.right[2] * c.up[0] - c.right[0] * c.up[2],
                       c.right[0] * c.up[1] - c.right[1] * c.up[0]};
        near3(x, c.back, 1e-12); /* right x up = back */
    }
}

/* V3: roll 90 turns the camera counter-clockwise: world +z (up at roll 0) appears to the right. */
static void test_roll(void **state)
{
    (void)state;
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.azimuth = 0.0;
    vp.elevation = 0.0;
    vp.roll = 90.0;
    double lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
    cvr_camera c;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &c), CVR_OK);
    double pz[3] = {0, 0, 1}, w[3];
    cvr_camera_project(&c, pz, w);
    assert_true(w[0] > 257.0);
    assert_true(fabs(w[1] - 256.0) < 1e-9);
}

/* The ray through a projected point passes through the point (both projections). */
static void test_round_trip(void **state)
{
    (void)state;
    uint64_t s = 17;
    double lo[3] = {-2, 0.5, 3}, hi[3] = {5, 1.5, 4};
    for (int t = 0; t < 400; t++) {
        cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
        vp.width = 16 + (int)(rng_unit(&s) * 1000);
        vp.height = 16 + (int)(rng_unit(&s) * 1000);
        vp.azimuth = 360.0 * rng_unit(&s);
        vp.elevation = 180.0 * rng_unit(&s) - 90.0;
        vp.roll = 360.0 * rng_unit(&s);
        vp.zoom = 0.3 + 3.0 * rng_unit(&s);
        vp.fov = (t & 1) ? 5.0 + 150.0 * rng_unit(&s) : 0.0;
        cvr_camera c;
        assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &c), CVR_OK);
        double p[3];
        for (int a = 0; a < 3; a++) p[a] = lo[a] + (hi[a] - lo[a]) * rng_unit(&s);
        double w[3], org[3], dir[3];
        cvr_camera_project(&c, p, w);
        assert_true(w[2] < 0.0); /* in front of the eye */
        cvr_camera_ray(&c, w[0], w[1], org, dir);
        assert_true(fabs(dot3(dir, dir) - 1.0) < 1e-12);
        /* distance from p to the ray */
        double v[3] = {p[0] - org[0], p[1] - org[1], p[2] - org[2]};
        double along = dot3(v, dir);
        assert_true(along > 0.0); /* the point lies ahead of the ray's origin */
        double perp[3] = {v[0] - along * dir[0], v[1] - along * dir[1], v[2] - along * dir[2]};
        assert_true(sqrt(dot3(perp, perp)) < 1e-9);
        /* eye coordinates agree with window z */
        double e[3];
        cvr_camera_to_eye(&c, p, e);
        assert_true(e[2] == w[2]);
        /* perspective: along the ray the depth is the distance from the eye */
        if (c.perspective) {
            double d[3] = {p[0] - c.eye[0], p[1] - c.eye[1], p[2] - c.eye[2]};
            assert_true(fabs(sqrt(dot3(d, d)) - along) < 1e-9);
        }
    }
}

/* V4: at zoom <= 1 all 8 box corners project inside the viewport, for many views and box
 * shapes; at zoom 1 the sphere touches the smaller dimension (so some corner comes within
 * the sphere-vs-box margin). Perspective eyes are outside the bounding sphere. */
static void test_autofit(void **state)
{
    (void)state;
    uint64_t s = 23;
    for (int t = 0; t < 600; t++) {
        double lo[3], hi[3];
        for (int a = 0; a < 3; a++) {
            lo[a] = 20.0 * rng_unit(&s) - 10.0;
            hi[a] = lo[a] + 0.01 + 10.0 * rng_unit(&s);
        }
        cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
        vp.width = 8 + (int)(rng_unit(&s) * 700);
        vp.height = 8 + (int)(rng_unit(&s) * 700);
        vp.azimuth = 360.0 * rng_unit(&s);
        vp.elevation = 180.0 * rng_unit(&s) - 90.0;
        vp.roll = 360.0 * rng_unit(&s);
        vp.zoom = (t % 3 == 0) ? 1.0 : 0.2 + 0.8 * rng_unit(&s);
        vp.fov = (t & 1) ? 1.0 + 160.0 * rng_unit(&s) : 0.0;
        cvr_camera c;
        assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &c), CVR_OK);
        double r2 = 0.0;
        for (int a = 0; a < 3; a++) r2 += 0.25 * (hi[a] - lo[a]) * (hi[a] - lo[a]);
        if (c.perspective) {
            double d[3] = {c.eye[0] - c.center[0], c.eye[1] - c.center[1], c.eye[2] - c.center[2]};
            assert_true(dot3(d, d) > r2);
        }
        for (int n = 0; n < 8; n++) {
            double p[3] = {(n & 1) ? hi[0] : lo[0], (n & 2) ? hi[1] : lo[1], (n & 4) ? hi[2] : lo[2]};
            double w[3];
            cvr_camera_project(&c, p, w);
            assert_true(w[2] < 0.0);
            assert_true(w[0] >= -1e-9 && w[0] <= vp.width + 1e-9);
            assert_true(w[1] >= -1e-9 && w[1] <= vp.height + 1e-9);
        }
        /* a point on the sphere along the screen's smaller axis lands on the viewport edge
         * (orthographic, zoom 1): the fit is tight, not just safe */
        if (!c.perspective && vp.zoom == 1.0) {
            const double *ax = vp.width <= vp.height ? c.right : c.up;
            double R = sqrt(r2);
            double p[3] = {c.center[0] + R * ax[0], c.center[1] + R * ax[1], c.center[2] + R * ax[2]};
            double w[3];
            cvr_camera_project(&c, p, w);
            if (vp.width <= vp.height) assert_true(fabs(w[0] - vp.width) < 1e-6);
            else assert_true(fabs(w[1] - vp.height) < 1e-6);
        }
    }
}

/* Perspective: the tight fit — the sphere is tangent to the view cone of the smaller side. */
static void test_perspective_fit(void **state)
{
    (void)state;
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = 300;
    vp.height = 200;
    vp.fov = 60.0;
    double lo[3] = {0, 0, 0}, hi[3] = {2, 2, 2};
    cvr_camera c;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &c), CVR_OK);
    assert_int_equal(c.perspective, 1);
    double f0 = 100.0 / tan(30.0 * 3.14159265358979323846 / 180.0);
    assert_true(fabs(c.focal - f0) < 1e-9);
    double R = sqrt(3.0), d[3] = {c.eye[0] - 1, c.eye[1] - 1, c.eye[2] - 1};
    assert_true(fabs(sqrt(dot3(d, d)) - R / sin(30.0 * 3.14159265358979323846 / 180.0)) < 1e-9);
    /* zoom 2 doubles the focal length and keeps the eye */
    cvr_camera c2;
    vp.zoom = 2.0;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &c2), CVR_OK);
    assert_true(fabs(c2.focal - 2.0 * f0) < 1e-9);
    near3(c2.eye, c.eye, 0.0);
    /* V6: a point behind the eye */
    double behind[3] = {c.eye[0] + c.back[0], c.eye[1] + c.back[1], c.eye[2] + c.back[2]}, w[3];
    cvr_camera_project(&c, behind, w);
    assert_true(w[2] > 0.0);
    assert_true(w[0] == c.cx && w[1] == c.cy);
    /* a degenerate (point) box gets R = 1 */
    double pt[3] = {1, 2, 3};
    vp.zoom = 1.0;
    vp.fov = 0.0;
    assert_int_equal(cvr_camera_fit(NULL, &vp, pt, pt, &c), CVR_OK);
    assert_true(fabs(c.scale - 100.0) < 1e-12);
}

/* faces_viewer / facing: orthographic by the normal's z in eye space, perspective by the eye
 * side of the plane. */
static void test_facing(void **state)
{
    (void)state;
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.azimuth = 0.0;
    vp.elevation = 0.0;
    double lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
    cvr_camera c;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &c), CVR_OK);
    double p[3] = {0, 0, 0}, nx[3] = {1, 0, 0}, mx[3] = {-1, 0, 0}, ny[3] = {0, 1, 0};
    assert_int_equal(cvr_camera_faces_viewer(&c, p, nx), 1);
    assert_int_equal(cvr_camera_faces_viewer(&c, p, mx), 0);
    assert_int_equal(cvr_camera_faces_viewer(&c, p, ny), 0);
    assert_true(cvr_camera_facing(&c, p, ny) == 0.0);
    assert_true(cvr_camera_facing(&c, p, mx) < 0.0);
    /* perspective: a plane with normal +y through a point at y = -3 is seen from its +y side
     * (the eye is at y = 0), although the normal is perpendicular to the view axis */
    vp.fov = 40.0;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &c), CVR_OK);
    double q[3] = {0, -3, 0};
    assert_int_equal(cvr_camera_faces_viewer(&c, q, ny), 1);
    double q2[3] = {0, 3, 0};
    assert_int_equal(cvr_camera_faces_viewer(&c, q2, ny), 0);
}

static void test_errors(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    cvr_camera c;
    cvr_view_params good = CVR_VIEW_PARAMS_INIT, vp;
    assert_int_equal(cvr_camera_fit(ctx, NULL, lo, hi, &c), CVR_ERR_ARG);
    assert_int_equal(cvr_camera_fit(ctx, &good, lo, hi, NULL), CVR_ERR_ARG);
    vp = good; vp.width = 0;
    assert_int_equal(cvr_camera_fit(ctx, &vp, lo, hi, &c), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "viewport"));
    vp = good; vp.height = 16385;
    assert_int_equal(cvr_camera_fit(ctx, &vp, lo, hi, &c), CVR_ERR_ARG);
    vp = good; vp.zoom = 0.0;
    assert_int_equal(cvr_camera_fit(ctx, &vp, lo, hi, &c), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "zoom"));
    vp = good; vp.zoom = NAN;
    assert_int_equal(cvr_camera_fit(ctx, &vp, lo, hi, &c), CVR_ERR_ARG);
    vp = good; vp.fov = 170.0;
    assert_int_equal(cvr_camera_fit(ctx, &vp, lo, hi, &c), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "field of view"));
    vp = good; vp.fov = -1.0;
    assert_int_equal(cvr_camera_fit(ctx, &vp, lo, hi, &c), CVR_ERR_ARG);
    vp = good; vp.azimuth = INFINITY;
    assert_int_equal(cvr_camera_fit(ctx, &vp, lo, hi, &c), CVR_ERR_ARG);
    double bad[3] = {0, NAN, 0};
    assert_int_equal(cvr_camera_fit(ctx, &good, bad, hi, &c), CVR_ERR_ARG);
    double rev[3] = {2, 0, 0};
    assert_int_equal(cvr_camera_fit(ctx, &good, rev, hi, &c), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "lo > hi"));
    vp = good; vp.width = 1; vp.height = 1; vp.fov = 169.9;
    assert_int_equal(cvr_camera_fit(ctx, &vp, lo, hi, &c), CVR_OK);
    cvr_ctx_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_axes),        cmocka_unit_test(test_roll),   cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_autofit),     cmocka_unit_test(test_perspective_fit),
        cmocka_unit_test(test_facing),      cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
