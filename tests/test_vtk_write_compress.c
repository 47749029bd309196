/* test_vtk_write_compress.c — rule W1 of src/grid/vtk_write.c for every compressor VTK offers:
 * cvr_vts_write with compress 1 (vtkZLibDataCompressor), 2 (vtkLZ4DataCompressor) and 3
 * (vtkLZMADataCompressor) names its compressor in the header and reads back to the same points
 * and arrays as the uncompressed file, bit for bit, in several 32 KiB blocks; the same bytes on a
 * second write; any other value refused with what was given. */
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

static cvr_vtk *write_read(cvr_ctx *ctx, const cvr_grid *g, int compress, unsigned char **bytes, size_t *len)
{
    char path[700];
    snprintf(path, sizeof path, "%s/c%d.vts", tu_tmpdir(), compress);
    cvr_vts_write_opts o = CVR_VTS_WRITE_OPTS_INIT;
    o.compress = compress;
    assert_int_equal(cvr_vts_write(ctx, path, g, &o), CVR_OK);
    *bytes = tu_read_file(path, len);
    assert_non_null(*bytes);
    cvr_vtk *v = NULL;
    cvr_status st = cvr_vtk_read(ctx, path, &v);
    if (st) fprintf(stderr, "%s\n", cvr_ctx_errmsg(ctx));
    assert_int_equal(st, CVR_OK);
    remove(path);
    return v;
}

static void test_every_compressor(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = NULL;
    /* 33 x 33 x 9 points: the Points take 235 KiB as Float64, several blocks */
    assert_int_equal(cvr_grid_synthetic(ctx, "ogrid:33x33x9", &g), CVR_OK);
    unsigned char *b0 = NULL;
    size_t l0 = 0;
    cvr_vtk *v0 = write_read(ctx, g, 0, &b0, &l0);
    const size_t np = 33 * 33 * 9;
    static const char *const names[] = {"", "vtkZLibDataCompressor", "vtkLZ4DataCompressor", "vtkLZMADataCompressor"};
    for (int c = 1; c <= 3; c++) {
        unsigned char *b = NULL, *b2 = NULL;
        size_t l = 0, l2 = 0;
        cvr_vtk *v = write_read(ctx, g, c, &b, &l);
        char want[80];
        snprintf(want, sizeof want, "compressor=\"%s\"", names[c]);
        assert_non_null(strstr((const char *)b, want));
        assert_true(l < l0); /* it did compress */
        assert_memory_equal(cvr_vtk_points(v0), cvr_vtk_points(v), 3 * np * sizeof(double));
        assert_int_equal(cvr_vtk_num_arrays(v), cvr_vtk_num_arrays(v0));
        for (int k = 0; k < cvr_vtk_num_arrays(v); k++) {
            cvr_vtk_array_info a, a0;
            assert_int_equal(cvr_vtk_array(v, k, &a), CVR_OK);
            assert_int_equal(cvr_vtk_array(v0, k, &a0), CVR_OK);
            assert_string_equal(a.name, a0.name);
            assert_memory_equal(a.values, a0.values, np * (size_t)a.components * sizeof(double));
        }
        cvr_vtk_destroy(v);
        v = write_read(ctx, g, c, &b2, &l2); /* deterministic */
        assert_int_equal(l, l2);
        assert_memory_equal(b, b2, l);
        cvr_vtk_destroy(v);
        free(b);
        free(b2);
    }
    cvr_vtk_destroy(v0);
    free(b0);
    char path[700];
    snprintf(path, sizeof path, "%s/bad.vts", tu_tmpdir());
    cvr_vts_write_opts o = CVR_VTS_WRITE_OPTS_INIT;
    o.compress = 4;
    assert_int_equal(cvr_vts_write(ctx, path, g, &o), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "bad.vts: compress 4: expected 0 (none), 1 (zlib), 2 (LZ4) or 3 (LZMA)"));
    assert_false(tu_file_exists(path));
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_every_compressor)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
