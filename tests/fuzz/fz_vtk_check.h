/* fz_vtk_check.h — the check shared by the VTK harnesses fuzz_vts.c and fuzz_vtk.c: read the bytes
 * (behind `prefix` when given) with cvr_vtk_read_mem, check the contract of harness.h, and on success
 * that the extent, points and arrays agree and the grid matches the file (see fuzz_vts.c).
 * Guarded, so that tests/test_crashers.c, which includes both harnesses, gets one definition. */
#ifndef CVR_FZ_VTK_CHECK
#define CVR_FZ_VTK_CHECK
#include "harness.h"
static void fz_vtk_check(const uint8_t *data, size_t size, const char *name, const char *prefix)
{
    fz_in f = fz_make(data, size);
    unsigned sel = fz_u8(&f) % 5u;
    size_t plen = prefix ? strlen(prefix) : 0;
    uint8_t *buf = (uint8_t *)malloc(plen + f.n + 1);
    FZ_CHECK(buf != NULL, "malloc");
    if (plen) memcpy(buf, prefix, plen);
    if (f.n) memcpy(buf + plen, f.p, f.n);
    cvr_ctx *ctx = fz_ctx();
    cvr_vtk *v = (cvr_vtk *)&f; /* not NULL: the call must set it */
    cvr_status st = cvr_vtk_read_mem(ctx, name, buf, plen + f.n, &v);
    if (!fz_status(ctx, st, "cvr_vtk_read_mem")) {
        FZ_CHECK(v == NULL, "cvr_vtk_read_mem failed but left a handle");
        free(buf);
        cvr_ctx_destroy(ctx);
        return;
    }
    FZ_CHECK(v != NULL, "cvr_vtk_read_mem succeeded without a handle");
    int ni, nj, nk, e[6];
    cvr_vtk_dims(v, &ni, &nj, &nk);
    cvr_vtk_extent(v, e);
    FZ_CHECK(ni >= 2 && nj >= 2 && nk >= 2, "dims < 2");
    FZ_CHECK(e[1] - e[0] + 1 == ni && e[3] - e[2] + 1 == nj && e[5] - e[4] + 1 == nk, "extent != dims");
    size_t np = (size_t)ni * (size_t)nj * (size_t)nk;
    FZ_LIMIT(np <= FZ_MAX_POINTS, "points beyond the point limit");
    const double *pts = cvr_vtk_points(v);
    FZ_CHECK(pts != NULL, "no points");
    for (size_t i = 0; i < 3 * np; i++) FZ_CHECK(isfinite(pts[i]), "non-finite coordinate");
    int na = cvr_vtk_num_arrays(v);
    FZ_CHECK(na >= 0, "array count");
    char want[320] = "";
    for (int a = 0; a < na; a++) {
        cvr_vtk_array_info ai;
        FZ_CHECK(cvr_vtk_array(v, a, &ai) == CVR_OK, "cvr_vtk_array");
        FZ_CHECK(ai.name != NULL && ai.values != NULL && ai.components >= 1, "array info");
        FZ_CHECK(cvr_vtk_type_name(ai.type) != NULL && ai.type != CVR_VTK_AUTO, "array type");
        volatile double sum = 0.0;
        for (size_t i = 0; i < (size_t)ai.components * np; i++) sum += ai.values[i]; /* every value readable */
        (void)sum;
        if (a == 0 && sel >= 1 && sel <= 3)
            snprintf(want, sizeof want, "%s%s", ai.name, sel == 2 ? ":magnitude" : sel == 3 ? ":1" : "");
    }
    FZ_CHECK(cvr_vtk_array(v, na, NULL) == CVR_ERR_ARG, "cvr_vtk_array out of range");
    if (sel == 4) snprintf(want, sizeof want, "no such array \x01");
    cvr_grid *g = (cvr_grid *)&f;
    st = cvr_vtk_to_grid(ctx, v, want, &g);
    if (!fz_status(ctx, st, "cvr_vtk_to_grid")) {
        FZ_CHECK(g == NULL, "cvr_vtk_to_grid failed but left a grid");
        FZ_CHECK(sel != 0 || st == CVR_ERR_NONFINITE || st == CVR_ERR_FORMAT || st == CVR_ERR_LIMIT || st == CVR_ERR_NOMEM,
                 "the default array refused");
    } else {
        FZ_CHECK(g != NULL, "cvr_vtk_to_grid succeeded without a grid");
        FZ_CHECK(sel != 4, "a missing array accepted");
        int gi, gj, gk;
        cvr_grid_dims(g, &gi, &gj, &gk);
        FZ_CHECK(gi == ni && gj == nj && gk == nk, "grid dims != file dims");
        FZ_CHECK(memcmp(cvr_grid_xyz_const(g), pts, 3 * np * sizeof(double)) == 0, "grid points != file points");
        FZ_CHECK(cvr_grid_is_finalized(g), "grid not finalized");
        const double *s = cvr_grid_scalar_const(g);
        for (size_t i = 0; i < np; i++) FZ_CHECK(isfinite(s[i]), "non-finite scalar in a finalized grid");
        cvr_grid_destroy(g);
    }
    cvr_vtk_destroy(v);
    cvr_ctx_destroy(ctx);
    free(buf);
}
#endif
