/* test_multiblock.c — multi-block grids (issue 31, src/grid/multiblock.c, vtm.c, plot3d.c M1,
 * src/oracle/raycast_multiblock.c): a grid split into point-matched blocks (along i, j and k,
 * uneven sizes; box, O-grid, the blunt fin) renders by the multi-block oracle as the single grid
 * does, to 1e-12 RMSE, orthographic, perspective and with the eye inside a block; the interfaces
 * found (and a half-matched one refused); every grid of a PLOT3D multi-grid file loaded as
 * --block B loads it, Q files that disagree in count or dimensions named by block; a .vtm with
 * nested blocks loads, and one pointing outside its folder, to a missing file or of another type
 * is refused. */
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
#include <unistd.h>
#include "support/mb_split.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* the oracle's threads (testutil.h T3) */

static cvr_grid *synth(const char *spec)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, spec, &g), CVR_OK);
    return g;
}

typedef struct view {
    int w, h;
    double az, el, fov;
    int placed;
    double eye[3], look[3];
} view;

static void camera(const cvr_grid *g, const view *v, cvr_camera *cam)
{
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    double lo[3], hi[3];
    vp.width = v->w, vp.height = v->h, vp.azimuth = v->az, vp.elevation = v->el, vp.fov = v->fov;
    if (v->placed) {
        vp.placed = 1;
        memcpy(vp.eye, v->eye, sizeof vp.eye);
        memcpy(vp.look_at, v->look, sizeof vp.look_at);
    }
    cvr_grid_bounds(g, lo, hi);
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, cam), CVR_OK);
}

/* RMSE over every RGBA value between the single-grid oracle and the multi-block one. */
static double oracle_rmse(const cvr_grid *g, const cvr_multiblock *mb, const view *v, int threads,
                          cvr_raycast_stats *sm)
{
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
    double smin, smax, mmin, mmax;
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_multiblock_scalar_range(mb, &mmin, &mmax);
    assert_true(smin == mmin && smax == mmax);
    double lo[3], hi[3], mlo[3], mhi[3];
    cvr_grid_bounds(g, lo, hi);
    cvr_multiblock_bounds(mb, mlo, mhi);
    assert_memory_equal(lo, mlo, sizeof lo);
    assert_memory_equal(hi, mhi, sizeof hi);
    cvr_tf_set_range(tf, smin, smax);
    cvr_camera cam;
    camera(g, v, &cam);
    cvr_raycast_opts o = CVR_RAYCAST_OPTS_INIT;
    o.unit_distance = 0.0;
    o.threads = threads;
    size_t n = (size_t)v->w * (size_t)v->h * 4;
    double *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b);
    assert_non_null(a);
    assert_non_null(b);
    cvr_raycast_stats ss;
    assert_int_equal(cvr_raycast_render_f64(NULL, g, tf, &cam, &o, a, n, &ss), CVR_OK);
    assert_int_equal(cvr_multiblock_raycast_render_f64(NULL, mb, tf, &cam, &o, b, n, sm), CVR_OK);
    double sum = 0.0, lit = 0.0;
    for (size_t i = 0; i < n; i++) {
        sum += (a[i] - b[i]) * (a[i] - b[i]);
        lit += a[i];
    }
    assert_true(lit > 0.01 * (double)n / 4); /* the view sees the grid: the test can fail */
    assert_int_equal(sm->lost, 0);
    assert_int_equal(sm->rays, ss.rays);
    assert_int_equal(sm->rays_hit, ss.rays_hit);
    free(a);
    free(b);
    cvr_tf_destroy(tf);
    return sqrt(sum / (double)n);
}

static const view ortho = {24, 20, 30.0, 20.0, 0.0, 0, {0, 0, 0}, {0, 0, 0}};
static const view persp = {20, 18, 210.0, 35.0, 40.0, 0, {0, 0, 0}, {0, 0, 0}};

static void test_box_split_i_j_k(void **state)
{
    (void)state;
    cvr_grid *g = synth("warped:9x9x9");
    static const int ci[2] = {3, 7}, cj[1] = {5}, ck[3] = {2, 4, 6};
    const int *cuts[3] = {ci, cj, ck};
    const int ncut[3] = {2, 1, 3};
    for (int ax = 0; ax < 3; ax++) {
        cvr_multiblock *mb = tu_mb_split(g, ax, cuts[ax], ncut[ax], 0);
        cvr_raycast_stats s;
        double e0 = oracle_rmse(g, mb, &ortho, 1, &s);
        double e1 = oracle_rmse(g, mb, &persp, 2, &s);
        print_message("warped 9x9x9 split along %c into %d blocks: rmse ortho %.3g, perspective %.3g\n", "ijk"[ax],
                      ncut[ax] + 1, e0, e1);
        assert_true(e0 <= 1e-12);
        assert_true(e1 <= 1e-12);
        /* MB2-MB4: one full interface per cut, +axis of the lower block against -axis of the next */
        assert_int_equal(cvr_multiblock_find_interfaces(NULL, mb), CVR_OK);
        assert_int_equal(cvr_multiblock_num_interfaces(mb), (size_t)ncut[ax]);
        for (int c = 0; c < ncut[ax]; c++) {
            cvr_mb_interface it;
            assert_int_equal(cvr_multiblock_interface(mb, (size_t)c, &it), CVR_OK);
            assert_int_equal(it.block_a, c);
            assert_int_equal(it.face_a, 2 * ax + 1);
            assert_int_equal(it.block_b, c + 1);
            assert_int_equal(it.face_b, 2 * ax);
            assert_int_equal(it.points, 81);
            assert_int_equal(it.matched, 81);
        }
        assert_int_equal(cvr_multiblock_check_interfaces(NULL, mb), CVR_OK);
        cvr_multiblock_destroy(mb);
    }
    cvr_grid_destroy(g);
}

static void test_ogrid_and_eye_inside(void **state)
{
    (void)state;
    cvr_grid *g = synth("ogrid:9x17x5");
    static const int cj[2] = {6, 11}, ci[1] = {3};
    cvr_multiblock *mb = tu_mb_split(g, 1, cj, 2, 0);
    cvr_raycast_stats s;
    double e0 = oracle_rmse(g, mb, &ortho, 1, &s);
    /* a fly-through: the eye inside the annulus (block 0 or 1), looking across the hole */
    const view inside = {20, 16, 0, 0, 70.0, 1, {0.75, 0.05, 0.5}, {-0.75, 0.3, 0.5}};
    double e1 = oracle_rmse(g, mb, &inside, 1, &s);
    print_message("ogrid 9x17x5 split along j into 3: rmse ortho %.3g, eye inside %.3g\n", e0, e1);
    assert_true(e0 <= 1e-12);
    assert_true(e1 <= 1e-12);
    /* the seam: block 0's -j face meets block 2's +j face (the O-grid's wrap), and the two cuts */
    assert_int_equal(cvr_multiblock_find_interfaces(NULL, mb), CVR_OK);
    assert_int_equal(cvr_multiblock_num_interfaces(mb), 3);
    cvr_mb_interface it;
    assert_int_equal(cvr_multiblock_interface(mb, 0, &it), CVR_OK);
    assert_int_equal(it.block_a, 0);
    assert_int_equal(it.face_a, 2);
    assert_int_equal(it.block_b, 2);
    assert_int_equal(it.face_b, 3);
    assert_int_equal(it.matched, 45);
    cvr_multiblock_destroy(mb);
    mb = tu_mb_split(g, 0, ci, 1, 0);
    double e2 = oracle_rmse(g, mb, &persp, 1, &s);
    print_message("ogrid split along i into 2: rmse perspective %.3g\n", e2);
    assert_true(e2 <= 1e-12);
    cvr_multiblock_destroy(mb);
    cvr_grid_destroy(g);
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
    static const int ck[2] = {9, 20};
    cvr_multiblock *mb = tu_mb_split(g, 2, ck, 2, 0);
    cvr_raycast_stats s;
    const view v = {20, 20, 210.0, 30.0, 0.0, 0, {0, 0, 0}, {0, 0, 0}};
    double e = oracle_rmse(g, mb, &v, 2, &s);
    print_message("blunt fin split along k into 3: rmse %.3g\n", e);
    assert_true(e <= 1e-12);
    cvr_multiblock_destroy(mb);
    cvr_grid_destroy(g);
}

/* The LOx post (IBLANK; closed around j) cut along j into 3 uneven blocks: the single grid's
 * oracle to 1e-12 (issue 31 names the blunt fin, the post and the O-grid). */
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
    static const int cj[2] = {25, 51};
    cvr_multiblock *mb = tu_mb_split(g, 1, cj, 2, 0);
    cvr_raycast_stats s;
    const view v = {20, 20, 120.0, 35.0, 0.0, 0, {0, 0, 0}, {0, 0, 0}};
    double e = oracle_rmse(g, mb, &v, 2, &s);
    print_message("post split along j into 3: rmse %.3g\n", e);
    assert_true(e <= 1e-12);
    cvr_multiblock_destroy(mb);
    cvr_grid_destroy(g);
}

/* Holes across an interface: IBLANK 0 points on and beside a cut blank the same cells in both
 * blocks as in the one grid (MB5), so the images agree. */
static void test_blanked_split(void **state)
{
    (void)state;
    cvr_grid *g = synth("warped:9x9x9");
    int32_t *ib = NULL;
    assert_int_equal(cvr_grid_enable_iblank(NULL, g, &ib), CVR_OK);
    ib[4 + 9 * (4 + 9 * 4)] = 0; /* on the cut at i = 4 */
    ib[6 + 9 * (2 + 9 * 5)] = 0;
    assert_int_equal(cvr_grid_finalize(NULL, g), CVR_OK);
    static const int ci[1] = {4};
    cvr_multiblock *mb = tu_mb_split(g, 0, ci, 1, 0);
    cvr_raycast_stats s;
    double e = oracle_rmse(g, mb, &ortho, 1, &s);
    print_message("blanked warped 9x9x9 split along i: rmse %.3g\n", e);
    assert_true(e <= 1e-12);
    cvr_multiblock_destroy(mb);
    cvr_grid_destroy(g);
}

/* MR3, the overset rule (finer cell wins, ties to the lower block; more in
 * tests/test_multiblock_overset.c): two coincident copies of a block count once (alpha
 * 1 - exp(-tau), not 1 - exp(-2 tau) as the first slice's rule gave), as does blanking the copy
 * (IBLANK 0 everywhere). */
static void test_overset_rule(void **state)
{
    (void)state;
    cvr_grid *g = synth("box:5x5x5");
    const cvr_tf_point pts[2] = {{-10.0, 0.2, 0.4, 0.6, 0.7}, {10.0, 0.2, 0.4, 0.6, 0.7}};
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create(NULL, pts, 2, 0, &tf), CVR_OK);
    cvr_camera cam;
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    vp.width = 8, vp.height = 8, vp.azimuth = 0.0, vp.elevation = 0.0, vp.zoom = 2.0;
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    assert_int_equal(cvr_camera_fit(NULL, &vp, lo, hi, &cam), CVR_OK);
    cvr_raycast_opts o = CVR_RAYCAST_OPTS_INIT;
    o.threads = 1;
    double one[256], two[256], blank[256];
    const int all_lo[3] = {0, 0, 0}, all_hi[3] = {4, 4, 4};
    cvr_multiblock *mb = NULL;
    for (int pass = 0; pass < 3; pass++) {
        assert_int_equal(cvr_multiblock_create(NULL, &mb), CVR_OK);
        for (int c = 0; c < (pass ? 2 : 1); c++) {
            cvr_grid *b = NULL;
            assert_int_equal(cvr_grid_extract(NULL, g, all_lo, all_hi, &b), CVR_OK);
            if (pass == 2 && c == 1) {
                int32_t *ib = NULL;
                assert_int_equal(cvr_grid_enable_iblank(NULL, b, &ib), CVR_OK);
                memset(ib, 0, cvr_grid_num_points(b) * sizeof *ib);
                assert_int_equal(cvr_grid_finalize(NULL, b), CVR_OK);
            }
            assert_int_equal(cvr_multiblock_add(NULL, mb, b), CVR_OK);
        }
        double *dst = pass == 0 ? one : pass == 1 ? two : blank;
        assert_int_equal(cvr_multiblock_raycast_render_f64(NULL, mb, tf, &cam, &o, dst, 256, NULL), CVR_OK);
        cvr_multiblock_destroy(mb);
    }
    /* the centre pixel crosses the cube along x: one unit of depth, tau 0.7 */
    size_t c = 4 * (size_t)(4 * 8 + 4);
    double a1 = 1.0 - exp(-0.7), a2 = 1.0 - exp(-1.4); /* a2: both counted (not the rule) */
    print_message("overset: alpha one %.15g (%.15g), two copies %.15g (%.15g; both counted %.15g), copy blanked %.15g\n",
                  one[c + 3], a1, two[c + 3], a1, a2, blank[c + 3]);
    assert_true(fabs(one[c + 3] - a1) < 1e-12);
    assert_true(fabs(two[c + 3] - a1) < 1e-12);
    assert_true(fabs(two[c + 0] - 0.2 * a1) < 1e-12);
    for (int k = 0; k < 256; k++) assert_true(fabs(two[k] - one[k]) < 1e-15);
    for (int k = 0; k < 256; k++) assert_true(fabs(blank[k] - one[k]) < 1e-15);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
}

static void test_half_matched_interface(void **state)
{
    (void)state;
    cvr_grid *g = synth("box:9x9x9");
    cvr_grid *b0 = NULL, *b1 = NULL;
    const int lo0[3] = {0, 0, 0}, hi0[3] = {4, 8, 8}, lo1[3] = {4, 0, 0}, hi1[3] = {8, 8, 8};
    assert_int_equal(cvr_grid_extract(NULL, g, lo0, hi0, &b0), CVR_OK);
    assert_int_equal(cvr_grid_extract(NULL, g, lo1, hi1, &b1), CVR_OK);
    /* move one inner point of b1's -i face off the interface by 1e-4 (the edges are 0.125) */
    double *x = cvr_grid_xyz(b1);
    int ni, nj;
    cvr_grid_dims(b1, &ni, &nj, NULL);
    x[3 * (size_t)(0 + ni * (4 + nj * 4)) + 1] += 1e-4;
    assert_int_equal(cvr_grid_finalize(NULL, b1), CVR_OK);
    cvr_multiblock *mb = NULL;
    assert_int_equal(cvr_multiblock_create(NULL, &mb), CVR_OK);
    assert_int_equal(cvr_multiblock_add(NULL, mb, b0), CVR_OK);
    assert_int_equal(cvr_multiblock_add(NULL, mb, b1), CVR_OK);
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(cvr_multiblock_check_interfaces(ctx, mb), CVR_ERR_MISMATCH);
    print_message("%s\n", cvr_ctx_errmsg(ctx));
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "block 0"));
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "face +i"));
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "face -i"));
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "80 of 81 points"));
    /* 1e-8 is within the tolerance (1e-6 of the 0.125 edge): full again */
    x[3 * (size_t)(0 + ni * (4 + nj * 4)) + 1] -= 1e-4 - 1e-8;
    assert_int_equal(cvr_multiblock_find_interfaces(NULL, mb), CVR_OK);
    assert_int_equal(cvr_multiblock_check_interfaces(ctx, mb), CVR_OK);
    /* bad ranges are refused */
    const int badlo[3] = {0, 0, 0}, badhi[3] = {9, 8, 8};
    cvr_grid *bad = NULL;
    assert_int_equal(cvr_grid_extract(ctx, g, badlo, badhi, &bad), CVR_ERR_ARG);
    assert_null(bad);
    cvr_ctx_destroy(ctx);
    cvr_multiblock_destroy(mb);
    cvr_grid_destroy(g);
}

/* A grid with Q data whose density is the synthetic scalar + 1 (momentum 0, e0 2.5). */
static cvr_grid *with_q(const char *spec)
{
    cvr_grid *g = tu_mb_synth_q(spec);
    assert_non_null(g);
    return g;
}

static void test_plot3d_multigrid(void **state)
{
    (void)state;
    char xyz[512], qf[512], q2[512];
    snprintf(xyz, sizeof xyz, "%s/mb.xyz", tu_tmpdir());
    snprintf(qf, sizeof qf, "%s/mb.q", tu_tmpdir());
    snprintf(q2, sizeof q2, "%s/mb2.q", tu_tmpdir());
    cvr_grid *g = with_q("warped:9x9x9");
    static const int ci[2] = {2, 6};
    cvr_multiblock *parts = tu_mb_split(g, 0, ci, 2, 0);
    const cvr_grid *gs[3] = {cvr_multiblock_block(parts, 0), cvr_multiblock_block(parts, 1),
                             cvr_multiblock_block(parts, 2)};
    cvr_plot3d_layout lay = {1, 8, 1, 1, 1, 0, 0, 0};
    assert_int_equal(cvr_plot3d_write(NULL, xyz, qf, gs, 3, &lay), CVR_OK);
    cvr_multiblock *mb = NULL;
    cvr_plot3d_layout xl, ql;
    assert_int_equal(cvr_multiblock_load_plot3d(NULL, xyz, qf, NULL, &mb, &xl, &ql), CVR_OK);
    assert_int_equal(cvr_multiblock_num_blocks(mb), 3);
    assert_int_equal(xl.ngrids, 3);
    for (int b = 0; b < 3; b++) { /* block b is what --block b loads */
        cvr_plot3d_opts o = CVR_PLOT3D_OPTS_INIT;
        o.block = b;
        cvr_grid *one = NULL;
        assert_int_equal(cvr_plot3d_load(NULL, xyz, qf, &o, &one), CVR_OK);
        const cvr_grid *m = cvr_multiblock_block(mb, b);
        assert_int_equal(cvr_grid_num_points(m), cvr_grid_num_points(one));
        assert_memory_equal(cvr_grid_xyz_const(m), cvr_grid_xyz_const(one), 3 * cvr_grid_num_points(m) * sizeof(double));
        assert_memory_equal(cvr_grid_scalar_const(m), cvr_grid_scalar_const(one), cvr_grid_num_points(m) * sizeof(double));
        assert_non_null(strstr(cvr_grid_source(m), "(block "));
        cvr_grid_destroy(one);
    }
    cvr_raycast_stats s;
    assert_true(oracle_rmse(g, mb, &ortho, 1, &s) <= 1e-12);
    cvr_multiblock_destroy(mb);
    /* a Q file of 2 grids for an XYZ file of 3; then one whose grid 3 has other dimensions */
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(cvr_plot3d_write(NULL, xyz, q2, gs, 2, &lay), CVR_OK);
    assert_int_equal(cvr_plot3d_write(NULL, xyz, qf, gs, 3, &lay), CVR_OK);
    assert_int_not_equal(cvr_multiblock_load_plot3d(ctx, xyz, q2, NULL, &mb, NULL, NULL), CVR_OK);
    assert_null(mb);
    print_message("%s\n", cvr_ctx_errmsg(ctx));
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "Q file has 2 grid(s), the XYZ file 3"));
    const cvr_grid *gs2[3] = {gs[0], gs[1], gs[1]};
    /* write the XYZ of (0, 1, 2) with the Q of (0, 1, 1): block 2's Q dimensions differ */
    char xyz2[512];
    snprintf(xyz2, sizeof xyz2, "%s/mb2.xyz", tu_tmpdir());
    assert_int_equal(cvr_plot3d_write(NULL, xyz2, q2, gs2, 3, &lay), CVR_OK);
    assert_int_not_equal(cvr_multiblock_load_plot3d(ctx, xyz, q2, NULL, &mb, NULL, NULL), CVR_OK);
    print_message("%s\n", cvr_ctx_errmsg(ctx));
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "block 2 of 3"));
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "Q grid 3 is"));
    cvr_ctx_destroy(ctx);
    unlink(xyz);
    unlink(qf);
    unlink(q2);
    unlink(xyz2);
    cvr_multiblock_destroy(parts);
    cvr_grid_destroy(g);
}

static void write_text(const char *path, const char *text)
{
    assert_int_equal(tu_write_file(path, text, strlen(text)), 0);
}

static void test_vtm(void **state)
{
    (void)state;
    char dir[512], sub[600], path[700], vtm[700];
    snprintf(dir, sizeof dir, "%s/vtm", tu_tmpdir());
    snprintf(sub, sizeof sub, "%s/parts", dir);
    char cmd[1400];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s'", sub);
    assert_int_equal(tu_run(cmd, NULL, 0), 0);
    cvr_grid *g = synth("ogrid:9x17x5");
    static const int cj[2] = {5, 12};
    cvr_multiblock *parts = tu_mb_split(g, 1, cj, 2, 0);
    for (int b = 0; b < 3; b++) {
        snprintf(path, sizeof path, "%s/b_%d.vts", sub, b);
        assert_int_equal(cvr_vts_write(NULL, path, cvr_multiblock_block(parts, b), NULL), CVR_OK);
    }
    /* as vtkXMLMultiBlockDataWriter writes it, with a nested block and an empty one */
    snprintf(vtm, sizeof vtm, "%s/all.vtm", dir);
    write_text(vtm, "<?xml version=\"1.0\"?>\n"
                    "<VTKFile type=\"vtkMultiBlockDataSet\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
                    "  <vtkMultiBlockDataSet>\n"
                    "    <DataSet index=\"0\" name=\"a\" file=\"parts/b_0.vts\"/>\n"
                    "    <Block index=\"1\" name=\"nested\">\n"
                    "      <DataSet index=\"0\" file=\"parts/b_1.vts\"/>\n"
                    "      <DataSet index=\"1\"/>\n"
                    "      <Block index=\"2\"><DataSet index=\"0\" file=\"./parts/b_2.vts\"/></Block>\n"
                    "    </Block>\n"
                    "  </vtkMultiBlockDataSet>\n"
                    "</VTKFile>\n");
    size_t hl = 0;
    unsigned char *head = tu_read_file(vtm, &hl);
    assert_non_null(head);
    assert_int_equal(cvr_vtm_detect(head, hl), 1);
    free(head);
    cvr_multiblock *mb = NULL;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(cvr_multiblock_load_vtm(ctx, vtm, NULL, &mb), CVR_OK);
    assert_int_equal(cvr_multiblock_num_blocks(mb), 3);
    cvr_raycast_stats s;
    double e = oracle_rmse(g, mb, &ortho, 1, &s);
    print_message(".vtm of 3 ogrid blocks: rmse %.3g\n", e);
    assert_true(e <= 1e-12); /* the ogrid's coordinates are written as they are (float64) */
    assert_non_null(strstr(cvr_grid_source(cvr_multiblock_block(mb, 1)), "block 1 (parts/b_1.vts)"));
    cvr_multiblock_destroy(mb);
    /* refused: outside the folder, absolute, missing (named), another root type */
    static const struct {
        const char *file, *want;
    } bad[] = {
        {"../vtm/parts/b_0.vts", "leaves the .vtm's folder"},
        {"/etc/passwd", "is absolute"},
        {"parts\\\\b_0.vts", "backslash"},
        {"parts/gone.vts", "block 1 'parts/gone.vts' cannot be read"},
        {"all.vtm", "is itself a .vtm"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char text[1024], bpath[700];
        snprintf(bpath, sizeof bpath, "%s/bad.vtm", dir);
        snprintf(text, sizeof text,
                 "<VTKFile type=\"vtkMultiBlockDataSet\"><vtkMultiBlockDataSet>\n"
                 "<DataSet index=\"0\" file=\"parts/b_0.vts\"/>\n<DataSet index=\"1\" file=\"%s\"/>\n"
                 "</vtkMultiBlockDataSet></VTKFile>\n",
                 bad[i].file);
        write_text(bpath, text);
        assert_int_not_equal(cvr_multiblock_load_vtm(ctx, bpath, NULL, &mb), CVR_OK);
        assert_null(mb);
        print_message("%s\n", cvr_ctx_errmsg(ctx));
        assert_non_null(strstr(cvr_ctx_errmsg(ctx), bad[i].want));
        assert_non_null(strstr(cvr_ctx_errmsg(ctx), "line 3"));
        unlink(bpath);
    }
    snprintf(path, sizeof path, "%s/parts/b_0.vts", dir);
    assert_int_equal(cvr_multiblock_load_vtm(ctx, path, NULL, &mb), CVR_ERR_FORMAT);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "not a vtkMultiBlockDataSet file"));
    cvr_ctx_destroy(ctx);
    for (int b = 0; b < 3; b++) {
        snprintf(path, sizeof path, "%s/b_%d.vts", sub, b);
        unlink(path);
    }
    unlink(vtm);
    rmdir(sub);
    rmdir(dir);
    cvr_multiblock_destroy(parts);
    cvr_grid_destroy(g);
}

static void test_threads_and_errors(void **state)
{
    (void)state;
    cvr_grid *g = synth("graded:7x6x5");
    static const int ck[1] = {2};
    cvr_multiblock *mb = tu_mb_split(g, 2, ck, 1, 0);
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
    double smin, smax;
    cvr_multiblock_scalar_range(mb, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    cvr_camera cam;
    camera(g, &ortho, &cam);
    cvr_raycast_opts o = CVR_RAYCAST_OPTS_INIT;
    cvr_image a = {0, 0, CVR_PIXEL_F32, NULL, NULL}, b = {0, 0, CVR_PIXEL_F32, NULL, NULL};
    o.threads = 1;
    assert_int_equal(cvr_multiblock_raycast_render(NULL, mb, tf, &cam, &o, &a, NULL), CVR_OK);
    o.threads = 3;
    assert_int_equal(cvr_multiblock_raycast_render(NULL, mb, tf, &cam, &o, &b, NULL), CVR_OK);
    assert_memory_equal(a.f32, b.f32, (size_t)cam.width * (size_t)cam.height * 4 * sizeof(float));
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    o.supersample = 0;
    assert_int_equal(cvr_multiblock_raycast_render(ctx, mb, tf, &cam, &o, &b, NULL), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "supersample"));
    o.supersample = 1;
    double tiny[4];
    assert_int_equal(cvr_multiblock_raycast_render_f64(ctx, mb, tf, &cam, &o, tiny, 4, NULL), CVR_ERR_ARG);
    cvr_multiblock *empty = NULL;
    assert_int_equal(cvr_multiblock_create(NULL, &empty), CVR_OK);
    assert_int_equal(cvr_multiblock_raycast_render_f64(ctx, empty, tf, &cam, &o, tiny, 4, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_multiblock_add(ctx, empty, NULL), CVR_ERR_ARG);
    cvr_multiblock_destroy(empty);
    cvr_ctx_destroy(ctx);
    cvr_image_free(&a);
    cvr_image_free(&b);
    cvr_tf_destroy(tf);
    cvr_multiblock_destroy(mb);
    cvr_grid_destroy(g);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_box_split_i_j_k),     cmocka_unit_test(test_ogrid_and_eye_inside),
        cmocka_unit_test(test_bluntfin_split), cmocka_unit_test(test_post_split),      cmocka_unit_test(test_half_matched_interface),
        cmocka_unit_test(test_plot3d_multigrid),    cmocka_unit_test(test_vtm),
        cmocka_unit_test(test_threads_and_errors), cmocka_unit_test(test_blanked_split),
        cmocka_unit_test(test_overset_rule),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
