/* mb_split.c — the multi-block tests' split-grid fixture; see mb_split.h. Test support only:
 * asserts with cmocka. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdlib.h>
#include "mb_split.h"

cvr_multiblock *tu_mb_split(const cvr_grid *g, int ax, const int *cuts, int ncut, int reversed)
{
    int n[3];
    cvr_grid_dims(g, &n[0], &n[1], &n[2]);
    cvr_multiblock *mb = NULL;
    assert_int_equal(cvr_multiblock_create(NULL, &mb), CVR_OK);
    for (int k = 0; k <= ncut; k++) {
        const int c = reversed ? ncut - k : k;
        int lo[3] = {0, 0, 0}, hi[3] = {n[0] - 1, n[1] - 1, n[2] - 1};
        lo[ax] = c ? cuts[c - 1] : 0;
        hi[ax] = c < ncut ? cuts[c] : n[ax] - 1;
        cvr_grid *b = NULL;
        assert_int_equal(cvr_grid_extract(NULL, g, lo, hi, &b), CVR_OK);
        assert_int_equal(cvr_multiblock_add(NULL, mb, b), CVR_OK);
    }
    assert_int_equal(cvr_multiblock_num_blocks(mb), ncut + 1);
    return mb;
}

cvr_multiblock *tu_mb_split8(const cvr_grid *g)
{
    int n[3];
    cvr_grid_dims(g, &n[0], &n[1], &n[2]);
    cvr_multiblock *mb = NULL;
    assert_int_equal(cvr_multiblock_create(NULL, &mb), CVR_OK);
    for (int b = 0; b < 8; b++) {
        int lo[3], hi[3];
        for (int a = 0; a < 3; a++) {
            const int mid = (n[a] - 1) / 2, up = (b >> a) & 1;
            lo[a] = up ? mid : 0;
            hi[a] = up ? n[a] - 1 : mid;
        }
        cvr_grid *blk = NULL;
        assert_int_equal(cvr_grid_extract(NULL, g, lo, hi, &blk), CVR_OK);
        assert_int_equal(cvr_multiblock_add(NULL, mb, blk), CVR_OK);
    }
    return mb;
}

cvr_grid *tu_mb_synth_q(const char *spec)
{
    cvr_grid *g = NULL;
    if (cvr_grid_synthetic(NULL, spec, &g)) return NULL;
    size_t n = cvr_grid_num_points(g);
    double *q = calloc(5 * n, sizeof *q);
    int bad = !q;
    if (q) {
        const double *s = cvr_grid_scalar_const(g);
        for (size_t p = 0; p < n; p++) q[p] = s[p] + 1.0, q[4 * n + p] = 2.5;
        bad = cvr_grid_set_q(NULL, g, q, NULL) ||
              cvr_grid_select_function(NULL, g, 100, CVR_GAMMA_DEFAULT, CVR_GAS_R_DEFAULT);
    }
    free(q);
    if (bad) {
        cvr_grid_destroy(g);
        return NULL;
    }
    return g;
}
