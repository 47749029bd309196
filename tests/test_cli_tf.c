/* test_cli_tf.c — `cvr tf export` (tools/cvr/cmd_tf.c) and `--tf FILE.json [--preset NAME]` in
 * render and raycast (tools/cvr/cli_tf.c): the default exported and rendered back gives the
 * default's image byte for byte, text TFs, --band and --opacity exported, the unit distance
 * printed for a grid, presets picked by name, and the errors (exit status 2, the file named). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "cvr.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

static char out[65536];

/* path made absolute against the working directory (the tests run from the project root) */
static void abs_path(const char *p, char *buf, size_t size)
{
    char cwd[2048];
    if (p[0] == '/' || !getcwd(cwd, sizeof cwd)) snprintf(buf, size, "%s", p);
    else snprintf(buf, size, "%s/%s", cwd, p);
}

static int run(const char *fmt, ...)
{
    char args[4096], cmd[16384];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(args, sizeof args, fmt, ap);
    va_end(ap);
    static char cli[4096];
    if (!cli[0]) abs_path(tu_cli(), cli, sizeof cli);
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s' %s 2>&1", tu_tmpdir(), cli, args);
    return tu_run(cmd, out, sizeof out);
}

static const char *tmp(const char *name)
{
    static char buf[4][1024];
    static int k;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", tu_tmpdir(), name);
    return buf[k];
}

static int same_file(const char *a, const char *b)
{
    size_t la = 0, lb = 0;
    unsigned char *pa = tu_read_file(a, &la), *pb = tu_read_file(b, &lb);
    int same = pa && pb && la == lb && !memcmp(pa, pb, la);
    free(pa);
    free(pb);
    return same;
}

static cvr_tf *load(const char *path, const char *preset)
{
    cvr_ctx *ctx = NULL;
    cvr_ctx_create(&ctx);
    cvr_tf *tf = NULL;
    cvr_status st = cvr_tf_load_preset(ctx, path, preset, &tf);
    if (st) print_message("%s\n", cvr_ctx_errmsg(ctx));
    assert_int_equal(st, CVR_OK);
    cvr_ctx_destroy(ctx);
    return tf;
}

static void test_export_default_renders_the_same(void **state)
{
    (void)state;
    assert_int_equal(run("tf export d.json --grid warped:9x9x9"), 0);
    assert_non_null(strstr(out, "wrote: d.json (ParaView preset 'cvr', normalized"));
    /* the default unit distance of warped:9x9x9: the unit cube's diagonal / 8 */
    char want[128];
    snprintf(want, sizeof want, "Scalar Opacity Unit Distance to %.9g", sqrt(3.0) / 8);
    assert_non_null(strstr(out, want));
    const char *methods[] = {"incoherent", "faces-depth", "raycast"};
    for (int m = 0; m < 3; m++) {
        const char *ext = m == 2 ? "exr" : "png";
        assert_int_equal(run("render --grid warped:9x9x9 --method %s --size 48x48 -o a.%s", methods[m], ext), 0);
        assert_int_equal(run("render --grid warped:9x9x9 --method %s --size 48x48 --tf d.json -o b.%s", methods[m], ext), 0);
        char a[64], b[64];
        snprintf(a, sizeof a, "a.%s", ext);
        snprintf(b, sizeof b, "b.%s", ext);
        if (m < 2) assert_true(same_file(tmp(a), tmp(b)));
        else { /* the oracle in float: tau = -ln(1 - (1 - exp(-tau))) may differ in the last bits */
            assert_int_equal(run("diff a.exr b.exr --threshold 1e-6"), 0);
        }
    }
    assert_int_equal(run("raycast --grid box:4x4x4 --size 16x16 --tf d.json --preset cvr -o r.exr"), 0);
}

static void test_export_text_band_opacity(void **state)
{
    (void)state;
    char cwd_tf[4096];
    abs_path("data/tf/shock.txt", cwd_tf, sizeof cwd_tf);
    assert_int_equal(run("tf export s.json --tf '%s' --name shock", cwd_tf), 0);
    assert_non_null(strstr(out, "preset 'shock'"));
    assert_non_null(strstr(out, "give a grid to print its default"));
    cvr_ctx *ctx = NULL;
    cvr_ctx_create(&ctx);
    cvr_tf *orig = NULL;
    assert_int_equal(cvr_tf_load(ctx, "data/tf/shock.txt", &orig), CVR_OK);
    cvr_tf *back = load(tmp("s.json"), "shock");
    for (int k = 0; k <= 1000; k++) {
        double va[4], vb[4], s = k / 1000.0;
        cvr_tf_eval(orig, s, va);
        cvr_tf_eval(back, s, vb);
        for (int i = 0; i < 4; i++) assert_true(fabs(va[i] - vb[i]) <= 1e-12 * fmax(1, fabs(va[i])));
    }
    cvr_tf_destroy(back);
    /* --opacity 2 doubles tau */
    assert_int_equal(run("tf export s2.json --tf '%s' --opacity 2", cwd_tf), 0);
    back = load(tmp("s2.json"), NULL);
    for (int k = 0; k <= 100; k++) {
        double va[4], vb[4], s = k / 100.0;
        cvr_tf_eval(orig, s, va);
        cvr_tf_eval(back, s, vb);
        assert_true(fabs(2 * va[3] - vb[3]) <= 1e-12 * fmax(1, va[3]));
    }
    cvr_tf_destroy(back);
    cvr_tf_destroy(orig);
    /* --band: opacity 0 outside C +- W, A at C, the given colour */
    assert_int_equal(run("tf export b.json --band 0.4,0.1,1,0.5,0.25,3"), 0);
    back = load(tmp("b.json"), NULL);
    double v[4];
    cvr_tf_eval(back, 0.4, v);
    assert_true(fabs(v[3] - 3) < 1e-12 && v[0] == 1 && v[1] == 0.5 && v[2] == 0.25);
    cvr_tf_eval(back, 0.2, v);
    assert_true(v[3] == 0);
    cvr_tf_eval(back, 0.45, v);
    assert_true(fabs(v[3] - 1.5) < 1e-12);
    cvr_tf_destroy(back);
    /* --band with the default's colour at the centre */
    assert_int_equal(run("tf export b2.json --band 0.5,0.25"), 0);
    back = load(tmp("b2.json"), NULL);
    cvr_tf_eval(back, 0.5, v);
    assert_true(v[1] == 1 && fabs(v[3] - 0.5) < 1e-12);
    cvr_tf_destroy(back);
    cvr_ctx_destroy(ctx);
}

static void test_render_presets(void **state)
{
    (void)state;
    const char *many = "[{\"Name\": \"Cool to Warm\", \"ColorSpace\": \"Diverging\", \"RGBPoints\": [0, 0.23, 0.3, "
                       "0.75, 1, 0.71, 0.016, 0.15], \"Points\": [0, 0, 0.5, 0, 1, 0.8, 0.5, 0]},\n"
                       " {\"Name\": \"grey\", \"ColorSpace\": \"Lab\", \"RGBPoints\": [0, 0, 0, 0, 1, 1, 1, 1]}]\n";
    assert_int_equal(tu_write_file(tmp("many.json"), many, strlen(many)), 0);
    assert_int_equal(run("render --grid box:5x5x5 --method incoherent --size 32x32 --tf many.json -o m.png"), 2);
    assert_non_null(strstr(out, "cvr render: many.json: 2 presets in the file; pick one by name"));
    assert_int_equal(run("render --grid box:5x5x5 --method incoherent --size 32x32 --tf many.json --preset 'Cool to Warm' "
                         "-o m.png"),
                     0);
    assert_int_equal(run("render --grid box:5x5x5 --method incoherent --size 32x32 --tf many.json --preset grey -o g.png"), 0);
    assert_false(same_file(tmp("m.png"), tmp("g.png")));
    assert_int_equal(run("raycast --grid box:4x4x4 --size 16x16 --tf many.json --preset grey -o g.exr"), 0);
    /* the same preset exported again (Lab -> RGB points) renders the same */
    assert_int_equal(run("tf export g.json --tf many.json --preset grey"), 0);
    assert_int_equal(run("render --grid box:5x5x5 --method incoherent --size 32x32 --tf g.json -o g2.png"), 0);
    assert_true(same_file(tmp("g.png"), tmp("g2.png")));
    /* study's tf and preset keys */
    assert_int_equal(run("study blend --grid box:3x3x3 --opacity 1 --blends linear --size 8x8 --tf many.json "
                         "--preset grey -o st"),
                     0);
    assert_int_equal(run("study blend --grid box:3x3x3 --opacity 1 --blends linear --size 8x8 --tf many.json -o st2"), 2);
    assert_non_null(strstr(out, "2 presets in the file"));
    assert_int_equal(run("study blend --grid box:3x3x3 --size 8x8 --preset grey -o st3"), 2);
    assert_non_null(strstr(out, "preset needs tf FILE.json"));
}

static void test_errors(void **state)
{
    (void)state;
    const char *odd = "[{\"Name\": \"odd\", \"RGBPoints\": [0, 0, 0, 0, 1, 1, 1]}]";
    assert_int_equal(tu_write_file(tmp("odd.json"), odd, strlen(odd)), 0);
    assert_int_equal(run("render --grid box:3x3x3 --method incoherent --size 16x16 --tf odd.json -o x.png"), 2);
    assert_non_null(strstr(out, "odd.json: preset 'odd': RGBPoints has 7 numbers, not a positive multiple of 4"));
    assert_int_equal(run("tf export x.json --tf odd.json"), 2);
    assert_non_null(strstr(out, "RGBPoints has 7 numbers"));
    assert_int_equal(run("render --grid box:3x3x3 --method incoherent --size 16x16 --preset a -o x.png"), 2);
    assert_non_null(strstr(out, "--preset NAME needs --tf FILE.json"));
    assert_int_equal(run("tf export x.json --tf odd.json --preset nope"), 2);
    assert_non_null(strstr(out, "no preset named 'nope' (1 in the file: 'odd')"));
    assert_int_equal(run("tf"), 2);
    assert_int_equal(run("tf frob"), 2);
    assert_non_null(strstr(out, "unknown action 'frob'"));
    assert_int_equal(run("tf export"), 2);
    assert_non_null(strstr(out, "no output file"));
    assert_int_equal(run("tf export a.json b.json"), 2);
    assert_int_equal(run("tf export a.json --opacity -1"), 2);
    assert_int_equal(run("tf export a.json --band 2"), 2);
    assert_int_equal(run("tf export a.json --bogus"), 2);
    assert_int_equal(run("tf export /nonexistent-dir/a.json"), 2);
    assert_non_null(strstr(out, "/nonexistent-dir/a.json: cannot open for writing"));
    assert_int_equal(run("tf export a.json --tf missing.json"), 2);
    assert_non_null(strstr(out, "missing.json: cannot open"));
    assert_int_equal(run("help tf"), 0);
    assert_non_null(strstr(out, "Scalar Opacity Unit Distance"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_export_default_renders_the_same),
        cmocka_unit_test(test_export_text_band_opacity),
        cmocka_unit_test(test_render_presets),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
