/* test_order_rays.c — the ray order check (src/order/order_rays.c, issue 27), which shares no
 * code with the order: none on one cell, every pair on a reversed order, an injected swap of two
 * cells that overlap on screen reported, bad arguments refused, and through the CLI its change
 * bound holds against `cvr diff` of the BFS+DFS and centroid renders of the blunt fin (skipped
 * without the data). */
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
TU_STARTS_THREADS; /* T3: runs the CLI (render, whose --threads default is every core) */

typedef struct fixture {
    cvr_grid *g;
    cvr_tf *tf;
    cvr_camera cam;
    cvr_order *o;
} fixture;

static void setup(fixture *f, const char *spec, double az, double el, int size)
{
    memset(f, 0, sizeof *f);
    assert_int_equal(cvr_grid_synthetic(NULL, spec, &f->g), CVR_OK);
    assert_int_equal(cvr_tf_create_default(NULL, &f->tf), CVR_OK);
    double lo[3], hi[3], smin, smax;
    cvr_grid_bounds(f->g, lo, hi);
    cvr_grid_scalar_range(f->g, &smin, &smax);
    cvr_tf_set_range(f->tf, smin, smax);
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = vp.height = size;
    vp.azimuth = az;
    vp.elevation = el;
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &f->cam), CVR_OK);
    assert_int_equal(cvr_order_create(NULL, f->g, &f->o), CVR_OK);
    assert_int_equal(cvr_order_compute(f->o, &f->cam, CVR_ORDER_BFSDFS, NULL), CVR_OK);
}

static void teardown(fixture *f)
{
    cvr_order_destroy(f->o);
    cvr_tf_destroy(f->tf);
    cvr_grid_destroy(f->g);
}

static cvr_order_ray_report check(fixture *f, const uint32_t *cells, size_t n)
{
    cvr_order_ray_opts op = {0.25, 1.0, 1.0};
    cvr_order_ray_report r;
    assert_int_equal(cvr_order_verify_rays(NULL, f->g, &f->cam, f->tf, &op, cells, n, &r), CVR_OK);
    return r;
}

static void test_single_cell(void **state)
{
    (void)state;
    fixture f;
    setup(&f, "box:2x2x2", 30, 20, 32);
    size_t n;
    const uint32_t *cells = cvr_order_cells(f.o, &n);
    assert_int_equal(n, 1);
    cvr_order_ray_report r = check(&f, cells, n);
    assert_true(r.crossings > 100); /* the cell covers much of the 32 x 32 view */
    assert_int_equal(r.pairs_checked, 0);
    assert_int_equal(r.violations, 0);
    assert_int_equal(r.pixels_affected, 0);
    assert_true(r.max_change == 0.0 && r.max_change_bound == 0.0);
    assert_int_equal(r.example_cells[0], UINT32_MAX);
    teardown(&f);
}

/* A correct order of a box has no violation; reversed, every pair met on a ray is one. */
static void test_reversed(void **state)
{
    (void)state;
    fixture f;
    setup(&f, "box:5x4x3", 30, 20, 48);
    size_t n;
    const uint32_t *cells = cvr_order_cells(f.o, &n);
    cvr_order_ray_report r = check(&f, cells, n);
    assert_true(r.pairs_checked > 1000);
    assert_int_equal(r.violations, 0);
    uint32_t *rev = malloc(n * sizeof *rev);
    assert_non_null(rev);
    for (size_t t = 0; t < n; t++) rev[t] = cells[n - 1 - t];
    cvr_order_ray_report q = check(&f, rev, n);
    assert_int_equal(q.violations, q.pairs_checked);
    assert_int_equal(q.pairs_checked, r.pairs_checked);
    assert_true(q.pixels_affected > 0 && q.max_change > 0.0 && q.max_change_bound >= q.max_change);
    free(rev);
    teardown(&f);
}

/* Looking along -x (azimuth 0, elevation 0) at box:4x3x3, cells (1,0,0) and (2,0,0) overlap on
 * screen exactly; swapping them in the order is reported, with that pair as the example. */
static void test_injected_swap(void **state)
{
    (void)state;
    fixture f;
    setup(&f, "box:4x3x3", 0, 0, 40);
    size_t n;
    const uint32_t *cells = cvr_order_cells(f.o, &n);
    uint32_t *sw = malloc(n * sizeof *sw);
    assert_non_null(sw);
    memcpy(sw, cells, n * sizeof *sw);
    const uint32_t a = 1, b = 2; /* cells (1,0,0) and (2,0,0) of the 3x2x2 cells */
    size_t pa = n, pb = n;
    for (size_t t = 0; t < n; t++) {
        if (sw[t] == a) pa = t;
        if (sw[t] == b) pb = t;
    }
    assert_true(pa < n && pb < n);
    assert_int_equal(check(&f, sw, n).violations, 0);
    sw[pa] = b;
    sw[pb] = a;
    cvr_order_ray_report r = check(&f, sw, n);
    assert_true(r.violations > 0);
    assert_true(r.pixels_affected > 0 && r.pixels_affected <= r.violations);
    assert_true(r.max_change > 0.0 && r.max_change_bound >= r.max_change);
    uint32_t e0 = r.example_cells[0], e1 = r.example_cells[1];
    assert_true((e0 == a && e1 == b) || (e0 == b && e1 == a));
    free(sw);
    teardown(&f);
}

static void test_errors(void **state)
{
    (void)state;
    fixture f;
    setup(&f, "box:3x3x3", 30, 20, 16);
    size_t n;
    const uint32_t *cells = cvr_order_cells(f.o, &n);
    cvr_order_ray_opts op = {0.25, 1.0, 1.0}, bad = {0.0, 1.0, 1.0};
    cvr_order_ray_report r;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(cvr_order_verify_rays(ctx, NULL, &f.cam, f.tf, &op, cells, n, &r), CVR_ERR_ARG);
    assert_int_equal(cvr_order_verify_rays(ctx, f.g, &f.cam, f.tf, &bad, cells, n, &r), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "unit distance"));
    uint32_t twice[2] = {cells[0], cells[0]};
    assert_int_equal(cvr_order_verify_rays(ctx, f.g, &f.cam, f.tf, &op, twice, 2, &r), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "repeated"));
    cvr_ctx_destroy(ctx);
    teardown(&f);
}

static char out[16384];

static double field(const char *text, const char *key)
{
    const char *p = strstr(text, key);
    if (!p) fail_msg("no '%s' in: %s", key, text);
    return strtod(p + strlen(key), NULL);
}

/* The bound against the images: the fin at azimuth 275, elevation 22, 256 x 256, where the
 * centroid order has violations and BFS+DFS none: the largest pixel difference of the two
 * incoherent f32 renders is at most the reported change (and its bound). */
static void test_bound_against_diff(void **state)
{
    (void)state;
    const char *xyz = tu_data_path(0, "bluntfinxyz.bin"), *q = tu_data_path(1, "bluntfinq.bin");
    if (!tu_file_exists(xyz) || !tu_file_exists(q)) skip();
    static char cmd[8192], img[2][1100];
    const char *view = "--azimuth 275 --elevation 22 --size 256x256";
    double viol[2], chg[2], bnd[2];
    for (int k = 0; k < 2; k++) {
        const char *ord = k ? "centroid" : "bfsdfs";
        snprintf(cmd, sizeof cmd, "%s order --xyz %s --q %s %s --order %s --verify rays", tu_cli(), xyz, q, view, ord);
        int rc = tu_run(cmd, out, sizeof out);
        assert_true(rc == 0 || rc == 1);
        viol[k] = field(out, "\nviolations: ");
        chg[k] = field(out, "\nmax_change: ");
        bnd[k] = field(out, "\nmax_change_bound: ");
        assert_int_equal(rc, viol[k] > 0 ? 1 : 0);
        snprintf(img[k], sizeof img[k], "%s/fin_%s.exr", tu_tmpdir(), ord);
        snprintf(cmd, sizeof cmd, "%s render --xyz %s --q %s %s --order %s --method incoherent --framebuffer f32 -o %s",
                 tu_cli(), xyz, q, view, ord, img[k]);
        if (tu_run(cmd, out, sizeof out) != 0) fail_msg("%s", out);
    }
    assert_true(viol[0] == 0.0 && chg[0] == 0.0);
    assert_true(viol[1] > 0.0 && chg[1] > 0.0 && bnd[1] >= chg[1]);
    snprintf(cmd, sizeof cmd, "%s diff %s %s --channels rgb --json", tu_cli(), img[0], img[1]);
    tu_run(cmd, out, sizeof out);
    const char *ov = strstr(out, "\"overall\": {");
    assert_non_null(ov);
    double dmax = field(ov, "\"max_abs\": ");
    print_message("fin 275/22: centroid %.0f violations, change %.3g (bound %.3g); images differ by %.3g\n", viol[1],
                  chg[1], bnd[1], dmax);
    assert_true(dmax > 0.0);
    assert_true(dmax <= chg[1]);
    assert_true(dmax <= bnd[1]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_single_cell),     cmocka_unit_test(test_reversed),
        cmocka_unit_test(test_injected_swap),   cmocka_unit_test(test_errors),
        cmocka_unit_test(test_bound_against_diff),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
