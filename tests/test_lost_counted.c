/* test_lost_counted.c — one lost count (issue 27 item 3, rule R16b of src/raster/raster.c): a
 * raster counts lost fragments only with both buffers and otherwise reports
 * CVR_RASTER_NOT_COUNTED, never the smaller single-buffer number; `cvr raster --stats` says
 * "lost n/a" for it; `cvr render --stats` and `--lost-map` give the same count with
 * --framebuffer u8, f32 and both (rule L2 draws both buffers for them). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cvr.h"
#include "raster/raster_internal.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: runs the CLI (its --threads default is every core) */

/* 1000 points of white at alpha 1/1024 over black on one pixel: the 8-bit alpha rounds to 0, so
 * every fragment is lost (the float pixel grows each time), and the 8-bit path alone cannot see
 * it (its exact blend of the same 8-bit inputs does not change the pixel either). */
static void draw(cvr_fb_mode mode, cvr_raster_stats *st, cvr_raster_stats *raw)
{
    cvr_ctx *ctx = NULL;
    cvr_fb *fb = NULL;
    cvr_raster *r = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(cvr_fb_create(ctx, 4, 4, mode, &fb), CVR_OK);
    assert_int_equal(cvr_raster_create(ctx, fb, &r), CVR_OK);
    assert_int_equal(cvr_raster_threads(r, 1), CVR_OK);
    assert_int_equal(cvr_raster_blend(r, CVR_BF_SA, CVR_BF_MSA), CVR_OK);
    cvr_vertex p = {1.5f, 1.5f, 0.0f, 1.0f, 1.0f, 1.0f, 1.0f / 1024};
    for (int k = 0; k < 1000; k++) assert_int_equal(cvr_raster_point(r, &p), CVR_OK);
    assert_int_equal(cvr_raster_flush(r), CVR_OK);
    cvr_raster_stats total;
    cvr_raster_get_stats(r, st, &total);
    assert_int_equal(total.lost, st->lost); /* last and total agree after one flush */
    cvr__raster_stats_raw(r, raw, NULL);
    cvr_raster_destroy(r);
    cvr_fb_destroy(fb);
    cvr_ctx_destroy(ctx);
}

static void test_library_flag(void **state)
{
    (void)state;
    cvr_raster_stats st, raw;
    draw(CVR_FB_BOTH, &st, &raw);
    assert_int_equal(st.fragments, 1000);
    assert_int_equal(st.lost, 1000);
    draw(CVR_FB_U8, &st, &raw);
    assert_int_equal(st.fragments, 1000);
    assert_true(st.lost == CVR_RASTER_NOT_COUNTED);
    assert_int_equal(raw.lost, 0); /* what it would have said: the wrong number */
    draw(CVR_FB_F32, &st, &raw);
    assert_true(st.lost == CVR_RASTER_NOT_COUNTED);
    assert_int_equal(st.saturated, 0);
    /* a NULL raster: zeroed, nothing claimed */
    cvr_raster_get_stats(NULL, &st, NULL);
    assert_true(st.lost == CVR_RASTER_NOT_COUNTED && st.fragments == 0);
}

static char out[65536];

static void test_cli_raster(void **state)
{
    (void)state;
    char scene[1200], cmd[4096];
    snprintf(scene, sizeof scene, "%s/lost.txt", tu_tmpdir());
    FILE *f = fopen(scene, "w");
    assert_non_null(f);
    fprintf(f, "size 4 4\nblend sa msa\n");
    for (int k = 0; k < 1000; k++) fprintf(f, "point 1.5 1.5 1 1 1 0.0009765625\n");
    fclose(f);
    static const char *const fbs[3] = {"u8", "f32", "both"};
    for (int m = 0; m < 3; m++) {
        snprintf(cmd, sizeof cmd, "'%s' raster '%s' --framebuffer %s --stats -o '%s/lost.%s'", tu_cli(), scene, fbs[m],
                 tu_tmpdir(), m == 1 ? "exr" : "png");
        assert_int_equal(tu_run(cmd, out, sizeof out), 0);
        assert_non_null(strstr(out, "fragments 1000\n"));
        if (m == 2) assert_non_null(strstr(out, "lost 1000\n"));
        else assert_non_null(strstr(out, "lost n/a (needs both buffers: --framebuffer both)\n"));
        snprintf(cmd, sizeof cmd, "%s/lost.%s", tu_tmpdir(), m == 1 ? "exr" : "png");
        assert_int_equal(remove(cmd), 0);
    }
    assert_int_equal(remove(scene), 0);
}

static unsigned long long after(const char *s, const char *key)
{
    const char *p = strstr(s, key);
    if (!p) fail_msg("no '%s' in: %s", key, s);
    return strtoull(p + strlen(key), NULL, 10);
}

static void test_cli_render_modes(void **state)
{
    (void)state;
    static const char *const fbs[3] = {"u8", "f32", "both"};
    unsigned long long lost[3], map[3];
    char cmd[4096];
    for (int m = 0; m < 3; m++) {
        snprintf(cmd, sizeof cmd,
                 "'%s' render --grid graded:6x6x6 --method incoherent --size 48x48 --opacity 0.05 --threads 1 "
                 "--framebuffer %s --stats --lost-map '%s/map.png' -o '%s/img.%s'",
                 tu_cli(), fbs[m], tu_tmpdir(), tu_tmpdir(), m == 1 ? "exr" : "png");
        if (tu_run(cmd, out, sizeof out) != 0) fail_msg("%s: %s", cmd, out);
        lost[m] = after(out, "lost ");
        map[m] = after(out, "lost-fragment map: ");
        snprintf(cmd, sizeof cmd, "%s/img.%s", tu_tmpdir(), m == 1 ? "exr" : "png");
        assert_int_equal(remove(cmd), 0);
        snprintf(cmd, sizeof cmd, "%s/map.png", tu_tmpdir());
        assert_int_equal(remove(cmd), 0);
    }
    assert_true(lost[0] > 100);
    for (int m = 0; m < 3; m++) {
        assert_int_equal(lost[m], lost[0]);
        assert_int_equal(map[m], lost[0]);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_library_flag),
        cmocka_unit_test(test_cli_raster),
        cmocka_unit_test(test_cli_render_modes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
