/* test_locale_c.c — issue 33 item 5: the library's numbers do not follow the host's LC_NUMERIC
 * (rule C1 of src/core/locale_c.c). A host that calls setlocale(LC_ALL, "") under a
 * decimal-comma locale (de_DE, built with localedef under the test's temp folder; skipped where
 * localedef is missing) still gets: a raster scene with "0.5" parsed and drawn exactly as in the
 * C locale, a ParaView preset written byte for byte as in the C locale, legacy VTK ASCII numbers
 * read with their fractions, an ascii XML .vts read to the same bits and a .vts written byte for
 * byte as in the C locale (rule X8 of src/grid/vtk_xml.c). Not covered yet: cvr's TF text
 * (src/view/transfer.c, not switched). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <locale.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cvr.h"
#include "support/testutil.h"

/* 1 when a decimal-comma locale is in effect for LC_ALL (from the environment, as a host does) */
static int german_host(void)
{
    char dir[512], cmd[1200];
    snprintf(dir, sizeof dir, "%s/locale", tu_tmpdir());
    snprintf(cmd, sizeof cmd, "mkdir -p '%s' && localedef -i de_DE -f UTF-8 '%s/de_DE.UTF-8' >/dev/null 2>&1", dir, dir);
    if (tu_run(cmd, NULL, 0) != 0) return 0;
    setenv("LOCPATH", dir, 1);
    setenv("LC_ALL", "de_DE.UTF-8", 1);
    if (!setlocale(LC_ALL, "")) return 0;
    char probe[16];
    snprintf(probe, sizeof probe, "%.1f", 1.5);
    return strcmp(probe, "1,5") == 0;
}

static void c_host(void) { setlocale(LC_ALL, "C"); }

static char *scene_text(void)
{
    char path[700];
    snprintf(path, sizeof path, "%s/../../data/scenes/pipeline.txt", tu_data_dir());
    size_t n = 0;
    unsigned char *t = tu_read_file("data/scenes/pipeline.txt", &n);
    if (!t) t = tu_read_file(path, &n);
    return (char *)t;
}

/* XML VTK (rule X8 of src/grid/vtk_xml.c): an ascii .vts's numbers, and cvr_vts_write's bytes */
static const char VTS[] =
    "<?xml version=\"1.0\"?>\n<VTKFile type=\"StructuredGrid\" version=\"1.0\">\n"
    "<StructuredGrid WholeExtent=\"0 1 0 1 0 1\">\n"
    "<FieldData><DataArray type=\"Float64\" Name=\"t\" NumberOfTuples=\"1\" format=\"ascii\">2.75</DataArray></FieldData>\n"
    "<Piece Extent=\"0 1 0 1 0 1\">\n<PointData>\n"
    "<DataArray type=\"Float32\" Name=\"s\" format=\"ascii\">0.5 1.25 2.5 3.75 0.125 1.5 2.0625 3.5</DataArray>\n"
    "<DataArray type=\"Float64\" Name=\"d\" format=\"ascii\">1e-1 0.2 0.3 0.4 0.5 0.6 0.7 0.8</DataArray>\n"
    "</PointData>\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n"
    "0 0 0 1.5 0 0 0 1.25 0 1.5 1.25 0 0 0 0.75 1.5 0 0.75 0 1.25 0.75 1.5 1.25 0.75\n"
    "</DataArray>\n</Points>\n</Piece>\n</StructuredGrid>\n</VTKFile>\n";

/* everything the file holds, as doubles, in one buffer (8 + 8 + 24 + 1 values) */
static void xml_vtk_read_all(cvr_ctx *ctx, double out[41])
{
    cvr_vtk *v = NULL;
    cvr_status st = cvr_vtk_read_mem(ctx, "l.vts", VTS, sizeof VTS - 1, &v);
    if (st) fprintf(stderr, "%s\n", cvr_ctx_errmsg(ctx));
    assert_int_equal(st, CVR_OK);
    cvr_vtk_array_info a;
    assert_int_equal(cvr_vtk_array(v, 0, &a), CVR_OK);
    memcpy(out, a.values, 8 * sizeof(double));
    assert_int_equal(cvr_vtk_array(v, 1, &a), CVR_OK);
    memcpy(out + 8, a.values, 8 * sizeof(double));
    memcpy(out + 16, cvr_vtk_points(v), 24 * sizeof(double));
    assert_int_equal(cvr_vtk_array_at(v, CVR_VTK_FIELD_DATA, 0, &a, NULL), CVR_OK);
    out[40] = a.values[0];
    cvr_vtk_destroy(v);
}

static unsigned char *xml_vtk_write_bytes(cvr_ctx *ctx, size_t *len)
{
    cvr_grid *g = NULL;
    assert_int_equal(cvr_grid_synthetic(ctx, "ogrid:5x9x3", &g), CVR_OK);
    char path[700];
    snprintf(path, sizeof path, "%s/w.vts", tu_tmpdir());
    cvr_vts_write_opts o = CVR_VTS_WRITE_OPTS_INIT;
    o.compress = 1;
    o.extent_origin[1] = -3;
    assert_int_equal(cvr_vts_write(ctx, path, g, &o), CVR_OK);
    unsigned char *b = tu_read_file(path, len);
    assert_non_null(b);
    remove(path);
    cvr_grid_destroy(g);
    return b;
}

static void test_decimal_comma_host(void **state)
{
    (void)state;
    /* in the C locale first: the expected bytes */
    c_host();
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    char *scene = scene_text();
    assert_non_null(scene);
    cvr_fb *fb_c = NULL, *fb_de = NULL;
    assert_int_equal(cvr_raster_script_run(ctx, scene, "pipeline.txt", CVR_FB_F32, 1, &fb_c, NULL), CVR_OK);
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create_default(ctx, &tf), CVR_OK);
    char *json_c = NULL, *json_de = NULL;
    size_t len_c = 0, len_de = 0;
    assert_int_equal(cvr_tf_export_paraview(ctx, tf, "x", &json_c, &len_c), CVR_OK);
    static const char vtk[] = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_GRID\nDIMENSIONS 2 2 2\n"
                              "POINTS 8 float\n0 0 0\n1.5 0 0\n0 1.25 0\n1.5 1.25 0\n"
                              "0 0 0.75\n1.5 0 0.75\n0 1.25 0.75\n1.5 1.25 0.75\n";
    cvr_vtk *v = NULL;
    double xml_c[41], xml_de[41];
    xml_vtk_read_all(ctx, xml_c);
    assert_true(xml_c[1] == 1.25 && xml_c[5] == 1.5 && xml_c[8] == 0.1 && xml_c[19] == 1.5 && xml_c[40] == 2.75);
    size_t wlen_c = 0, wlen_de = 0;
    unsigned char *w_c = xml_vtk_write_bytes(ctx, &wlen_c);
    if (!german_host()) {
        free(w_c);
        cvr_fb_destroy(fb_c);
        cvr_tf_destroy(tf);
        free(json_c);
        free(scene);
        cvr_ctx_destroy(ctx);
        c_host();
        skip();
    }
    /* the host switched to decimal commas: the library's numbers do not change */
    assert_int_equal(cvr_raster_script_run(ctx, scene, "pipeline.txt", CVR_FB_F32, 1, &fb_de, NULL), CVR_OK);
    cvr_image a = {0, 0, CVR_PIXEL_F32, NULL, NULL}, b = {0, 0, CVR_PIXEL_F32, NULL, NULL};
    assert_int_equal(cvr_fb_to_image(ctx, fb_c, CVR_PIXEL_F32, &a), CVR_OK);
    assert_int_equal(cvr_fb_to_image(ctx, fb_de, CVR_PIXEL_F32, &b), CVR_OK);
    assert_int_equal(a.width, b.width);
    assert_memory_equal(a.f32, b.f32, (size_t)a.width * (size_t)a.height * 4 * sizeof(float));
    assert_int_equal(cvr_tf_export_paraview(ctx, tf, "x", &json_de, &len_de), CVR_OK);
    assert_int_equal(len_c, len_de);
    assert_memory_equal(json_c, json_de, len_c);
    cvr_status vs = cvr_vtk_read_mem(ctx, "t.vtk", vtk, sizeof vtk - 1, &v);
    if (vs) fail_msg("%s", cvr_ctx_errmsg(ctx));
    /* a TF text's numbers: "0.5" is one half, not 0 with the rest refused */
    static const char tft[] = "# cvr transfer function\nspace normalized\n0 0 0 0 0\n1 1 0.5 0.25 0.75\n";
    cvr_tf *tt = NULL;
    if (cvr_tf_parse(ctx, tft, "t.tf", &tt)) fail_msg("%s", cvr_ctx_errmsg(ctx));
    cvr_tf_set_range(tt, 0.0, 1.0);
    double rgba[4];
    cvr_tf_eval(tt, 1.0, rgba);
    assert_true(rgba[1] == 0.5 && rgba[2] == 0.25 && rgba[3] == 0.75);
    cvr_tf_destroy(tt);
    /* XML VTK: an ascii .vts reads to the same bits, cvr_vts_write writes the same bytes */
    xml_vtk_read_all(ctx, xml_de);
    assert_memory_equal(xml_c, xml_de, sizeof xml_c);
    unsigned char *w_de = xml_vtk_write_bytes(ctx, &wlen_de);
    assert_int_equal(wlen_c, wlen_de);
    assert_memory_equal(w_c, w_de, wlen_c);
    free(w_c);
    free(w_de);
    /* the host's own printf still has its commas: only the library's calls were switched */
    char probe[16];
    snprintf(probe, sizeof probe, "%.1f", 1.5);
    assert_string_equal(probe, "1,5");
    cvr_vtk_destroy(v);
    cvr_image_free(&a);
    cvr_image_free(&b);
    cvr_fb_destroy(fb_c);
    cvr_fb_destroy(fb_de);
    cvr_tf_destroy(tf);
    free(json_c);
    free(json_de);
    free(scene);
    cvr_ctx_destroy(ctx);
    c_host();
    unsetenv("LC_ALL");
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_decimal_comma_host)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
