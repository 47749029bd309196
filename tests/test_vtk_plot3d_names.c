/* test_vtk_plot3d_names.c — rule W5 of src/grid/vtk_write.c: a grid with PLOT3D Q data is
 * written with the arrays VTK's vtkMultiBlockPLOT3DReader makes (IBlank, Density, Momentum of 3
 * components, StagnationEnergy, after the scalar), values as the Q data hold them; a scalar
 * already named as a Q array is not written twice; a grid without Q keeps "IBLANK". */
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

#define NP 12 /* 3 x 2 x 2 */

static cvr_grid *q_grid(cvr_ctx *ctx, int function, const char *name, int with_q, double *q)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_create(ctx, 3, 2, 2, &g), CVR_OK);
    double *xyz = cvr_grid_xyz(g);
    for (int p = 0; p < NP; p++) {
        xyz[3 * p] = p % 3 + 0.25 * (p / 6);
        xyz[3 * p + 1] = p / 3 % 2;
        xyz[3 * p + 2] = p / 6;
        q[p] = 1.0 + 0.125 * p;                          /* rho */
        q[NP + p] = 0.5 * p;                             /* rho u */
        q[2 * NP + p] = -0.25 * p;                       /* rho v */
        q[3 * NP + p] = 0.75;                            /* rho w */
        q[4 * NP + p] = 4.0 + 0.5 * p;                   /* e0 */
    }
    int32_t *ib = NULL;
    assert_int_equal(cvr_grid_enable_iblank(ctx, g, &ib), CVR_OK);
    for (int p = 0; p < NP; p++) ib[p] = p == 4 ? 0 : p == 7 ? -1 : 1;
    if (with_q) {
        assert_int_equal(cvr_grid_set_q(ctx, g, q, NULL), CVR_OK);
        assert_int_equal(cvr_grid_select_function(ctx, g, function, 1.4, 1.0), CVR_OK);
    }
    cvr_grid_set_scalar_name(g, name);
    assert_int_equal(cvr_grid_finalize(ctx, g), CVR_OK);
    return g;
}

static cvr_vtk *write_read(cvr_ctx *ctx, const cvr_grid *g)
{
    char path[700];
    snprintf(path, sizeof path, "%s/q.vts", tu_tmpdir());
    assert_int_equal(cvr_vts_write(ctx, path, g, NULL), CVR_OK);
    cvr_vtk *v = NULL;
    assert_int_equal(cvr_vtk_read(ctx, path, &v), CVR_OK);
    remove(path);
    return v;
}

static void expect_names(const cvr_vtk *v, const char *const *names, int n)
{
    assert_int_equal(cvr_vtk_num_arrays(v), n);
    for (int k = 0; k < n; k++) {
        cvr_vtk_array_info a;
        assert_int_equal(cvr_vtk_array(v, k, &a), CVR_OK);
        assert_string_equal(a.name, names[k]);
    }
}

static void test_plot3d_reader_names(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    double q[5 * NP];
    cvr_grid *g = q_grid(ctx, 153, "VelocityMagnitude", 1, q);
    cvr_vtk *v = write_read(ctx, g);
    static const char *const all[] = {"VelocityMagnitude", "IBlank", "Density", "Momentum", "StagnationEnergy", "vtkGhostType"};
    expect_names(v, all, 6);
    cvr_vtk_array_info a;
    assert_int_equal(cvr_vtk_array(v, 1, &a), CVR_OK);
    assert_int_equal(a.type, CVR_VTK_INT32);
    assert_true(a.blanking);
    assert_true(a.values[4] == 0.0 && a.values[7] == -1.0 && a.values[0] == 1.0);
    assert_int_equal(cvr_vtk_array(v, 2, &a), CVR_OK);
    assert_memory_equal(a.values, q, NP * sizeof(double));
    assert_int_equal(cvr_vtk_array(v, 3, &a), CVR_OK);
    assert_int_equal(a.components, 3);
    for (int p = 0; p < NP; p++)
        for (int c = 0; c < 3; c++) assert_true(a.values[3 * p + c] == q[(1 + c) * NP + p]);
    assert_int_equal(cvr_vtk_array(v, 4, &a), CVR_OK);
    assert_memory_equal(a.values, q + 4 * NP, NP * sizeof(double));
    /* read back: the default scalar is still the function, IBLANK 0 and -1 as they were */
    cvr_grid *b = NULL;
    assert_int_equal(cvr_vtk_to_grid(ctx, v, NULL, &b), CVR_OK);
    assert_string_equal(cvr_grid_scalar_name(b), "VelocityMagnitude");
    assert_memory_equal(cvr_grid_iblank(b), cvr_grid_iblank(g), NP * sizeof(int32_t));
    cvr_grid_destroy(b);
    cvr_vtk_destroy(v);
    cvr_grid_destroy(g);
    /* function 100 named as VTK names it: Density once */
    g = q_grid(ctx, 100, "Density", 1, q);
    v = write_read(ctx, g);
    static const char *const dens[] = {"Density", "IBlank", "Momentum", "StagnationEnergy", "vtkGhostType"};
    expect_names(v, dens, 5);
    cvr_vtk_destroy(v);
    cvr_grid_destroy(g);
    /* no Q: the scalar and IBLANK as before */
    g = q_grid(ctx, 0, "x", 0, q);
    v = write_read(ctx, g);
    static const char *const noq[] = {"x", "IBLANK", "vtkGhostType"};
    expect_names(v, noq, 3);
    cvr_vtk_destroy(v);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_plot3d_reader_names)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
