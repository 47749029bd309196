/* test_corruption.c — systematic corruption of real inputs (not fuzzing: exhaustive over a fixed
 * plan). Each NASA PLOT3D file truncated at 1,000 evenly spread offsets and with every byte of
 * its header flipped (all bits, the low bit, the high bit); the transfer-function (text, and the
 * ParaView preset data/tf/cool-warm.json) and raster
 * examples in data/ with each line deleted in turn, and cut at every line. Every case must end in
 * a clean error (a status other than CVR_OK, a non-empty message, no output object) or a valid
 * result (a grid whose sizes agree and whose coordinates and scalars are finite; a transfer
 * function whose colours are in [0, 1] and opacities finite and >= 0; a framebuffer of the script's size) — never a crash,
 * which would end this program. The PLOT3D part skips when the NASA files are absent; under
 * `make tsan` (CVR_TEST_THIN=8, T1 in support/testutil.h) it takes every 8th offset and header byte. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cvr.h"
#include "support/testutil.h"

#define OFFSETS 1000
#define HEADER_BYTES 64

typedef struct tally {
    int ok, err;
} tally;

/* The contract for one load: a clean error, or a grid that is whole. */
static void check_load(cvr_ctx *ctx, cvr_status st, cvr_grid *g, tally *t, const char *what, size_t at)
{
    if (st != CVR_OK) {
        if (g != NULL || cvr_ctx_errmsg(ctx)[0] == '\0' || (int)st < 0 || st >= CVR_STATUS_COUNT)
            fprintf(stderr, "%s at %zu: status %s, grid %p, message '%s'\n", what, at, cvr_status_str(st), (void *)g,
                    cvr_ctx_errmsg(ctx));
        assert_null(g);
        assert_true(cvr_ctx_errmsg(ctx)[0] != '\0');
        assert_true((int)st > 0 && st < CVR_STATUS_COUNT);
        t->err++;
        return;
    }
    assert_non_null(g);
    int ni, nj, nk;
    cvr_grid_dims(g, &ni, &nj, &nk);
    assert_true(ni >= 2 && nj >= 2 && nk >= 2);
    size_t n = cvr_grid_num_points(g);
    assert_int_equal(n, (size_t)ni * (size_t)nj * (size_t)nk);
    assert_int_equal(cvr_grid_num_cells(g), (size_t)(ni - 1) * (size_t)(nj - 1) * (size_t)(nk - 1));
    const double *xyz = cvr_grid_xyz_const(g);
    const double *s = cvr_grid_scalar_const(g);
    for (size_t p = 0; p < n; p++) {
        assert_true(isfinite(xyz[3 * p]) && isfinite(xyz[3 * p + 1]) && isfinite(xyz[3 * p + 2]));
        assert_true(isfinite(s[p]));
    }
    cvr_grid_destroy(g);
    t->ok++;
}

static unsigned char *read_data(const char *name, size_t *len)
{
    const char *path = tu_data_path(0, name);
    return tu_file_exists(path) ? tu_read_file(path, len) : NULL;
}

/* One XYZ/Q pair: the XYZ cut (Q whole), the Q cut (XYZ whole), and every header byte of each
 * flipped three ways. */
static void corrupt_pair(const char *xname, const char *qname)
{
    size_t xl, ql;
    unsigned char *x = read_data(xname, &xl), *q = read_data(qname, &ql);
    if (!x || !q) {
        free(x);
        free(q);
        skip();
    }
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    tally cut_x = {0, 0}, cut_q = {0, 0}, flip_x = {0, 0}, flip_q = {0, 0};
    const int thin = tu_thin(); /* T1: every offset and header byte unless thinned */
    int cuts = 0;
    for (int i = 0; i < OFFSETS; i += thin, cuts++) {
        size_t at = (size_t)((double)xl * i / OFFSETS);
        cvr_grid *g = NULL;
        cvr_ctx_clear(ctx);
        cvr_status st = cvr_plot3d_load_mem(ctx, xname, x, at, qname, q, ql, NULL, &g, NULL, NULL);
        check_load(ctx, st, g, &cut_x, xname, at);
        at = (size_t)((double)ql * i / OFFSETS);
        g = NULL;
        cvr_ctx_clear(ctx);
        st = cvr_plot3d_load_mem(ctx, xname, x, xl, qname, q, at, NULL, &g, NULL, NULL);
        check_load(ctx, st, g, &cut_q, qname, at);
    }
    static const unsigned char masks[3] = {0xff, 0x01, 0x80};
    for (size_t b = 0; b < HEADER_BYTES; b += (size_t)thin)
        for (int m = 0; m < 3; m++) {
            cvr_grid *g = NULL;
            x[b] ^= masks[m];
            cvr_ctx_clear(ctx);
            cvr_status st = cvr_plot3d_load_mem(ctx, xname, x, xl, qname, q, ql, NULL, &g, NULL, NULL);
            x[b] ^= masks[m];
            check_load(ctx, st, g, &flip_x, xname, b);
            g = NULL;
            q[b] ^= masks[m];
            cvr_ctx_clear(ctx);
            st = cvr_plot3d_load_mem(ctx, xname, x, xl, qname, q, ql, NULL, &g, NULL, NULL);
            q[b] ^= masks[m];
            check_load(ctx, st, g, &flip_q, qname, b);
        }
    /* the plan can tell the two apart: the untouched pair loads, (nearly) every cut XYZ does not
     * (the LOx post's XYZ cut exactly before its IBLANK array is a valid IBLANK-less file) */
    cvr_grid *whole = NULL;
    cvr_status st = cvr_plot3d_load_mem(ctx, xname, x, xl, qname, q, ql, NULL, &whole, NULL, NULL);
    check_load(ctx, st, whole, &cut_x, xname, xl);
    assert_int_equal(st, CVR_OK);
    assert_true(cut_x.err >= cuts - 2);
    printf("%s + %s: XYZ cut %d ok / %d errors, Q cut %d / %d, XYZ header flips %d / %d, Q header flips %d / %d\n",
           xname, qname, cut_x.ok, cut_x.err, cut_q.ok, cut_q.err, flip_x.ok, flip_x.err, flip_q.ok, flip_q.err);
    cvr_ctx_destroy(ctx);
    free(x);
    free(q);
}

static void test_bluntfin(void **state) { (void)state; corrupt_pair("bluntfinxyz.bin", "bluntfinq.bin"); }
static void test_post(void **state) { (void)state; corrupt_pair("postxyz.bin", "postq.bin"); }
static void test_combustor(void **state) { (void)state; corrupt_pair("combxyz.bin", "combq.bin"); }

/* Text variants of a file: each line deleted, and the text cut after each line (and mid-line).
 * fn gets the NUL-terminated variant; returns 1 when it was accepted. */
typedef int (*text_fn)(cvr_ctx *ctx, const char *text, const char *name);

static void text_variants(const char *path, text_fn fn, int *accepted, int *refused)
{
    size_t len;
    unsigned char *orig = tu_read_file(path, &len);
    assert_non_null(orig);
    char *buf = malloc(len + 1);
    assert_non_null(buf);
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    size_t start = 0;
    while (start < len) {
        size_t end = start;
        while (end < len && orig[end] != '\n') end++;
        if (end < len) end++; /* the newline */
        /* line [start, end) deleted */
        memcpy(buf, orig, start);
        memcpy(buf + start, orig + end, len - end);
        buf[start + len - end] = '\0';
        cvr_ctx_clear(ctx);
        if (fn(ctx, buf, path)) (*accepted)++;
        else (*refused)++;
        /* cut in the middle of the line, and after it */
        size_t cuts[2] = {start + (end - start) / 2, end};
        for (int c = 0; c < 2; c++) {
            memcpy(buf, orig, cuts[c]);
            buf[cuts[c]] = '\0';
            cvr_ctx_clear(ctx);
            if (fn(ctx, buf, path)) (*accepted)++;
            else (*refused)++;
        }
        start = end;
    }
    cvr_ctx_destroy(ctx);
    free(buf);
    free(orig);
}

static int tf_case(cvr_ctx *ctx, const char *text, const char *name)
{
    cvr_tf *tf = NULL;
    cvr_status st = cvr_tf_parse(ctx, text, name, &tf);
    if (st != CVR_OK) {
        assert_null(tf);
        assert_true(cvr_ctx_errmsg(ctx)[0] != '\0');
        return 0;
    }
    assert_non_null(tf);
    cvr_tf_set_range(tf, -1.0, 2.0);
    for (int i = 0; i <= 64; i++) {
        double rgba[4];
        cvr_tf_eval(tf, -1.5 + 4.0 * i / 64.0, rgba);
        /* colours in [0, 1]; the opacity is an extinction per unit distance, >= 0 */
        for (int c = 0; c < 3; c++) assert_true(rgba[c] >= 0.0 && rgba[c] <= 1.0);
        assert_true(isfinite(rgba[3]) && rgba[3] >= 0.0);
    }
    cvr_tf_destroy(tf);
    return 1;
}

/* A ParaView preset (data/tf/cool-warm.json, its first preset by name): the same promises. */
static int preset_case(cvr_ctx *ctx, const char *text, const char *name)
{
    cvr_tf *tf = NULL;
    cvr_status st = cvr_tf_parse_preset(ctx, text, strlen(text), name, "Cool to Warm", &tf);
    if (st != CVR_OK) {
        assert_null(tf);
        assert_true(cvr_ctx_errmsg(ctx)[0] != '\0');
        return 0;
    }
    assert_non_null(tf);
    cvr_tf_set_range(tf, -1.0, 2.0);
    for (int i = 0; i <= 64; i++) {
        double rgba[4];
        cvr_tf_eval(tf, -1.5 + 4.0 * i / 64.0, rgba);
        for (int c = 0; c < 3; c++) assert_true(rgba[c] >= 0.0 && rgba[c] <= 1.0);
        assert_true(isfinite(rgba[3]) && rgba[3] >= 0.0);
    }
    cvr_tf_destroy(tf);
    return 1;
}

static int scene_case(cvr_ctx *ctx, const char *text, const char *name)
{
    cvr_fb *fb = NULL;
    cvr_status st = cvr_raster_script_run(ctx, text, name, CVR_FB_BOTH, 1, &fb, NULL);
    if (st != CVR_OK) {
        assert_null(fb);
        assert_true(cvr_ctx_errmsg(ctx)[0] != '\0');
        return 0;
    }
    assert_non_null(fb);
    int w, h;
    cvr_fb_size(fb, &w, &h);
    assert_true(w >= 1 && h >= 1);
    assert_non_null(cvr_fb_u8(fb));
    const float *f = cvr_fb_f32(fb);
    assert_non_null(f);
    for (size_t i = 0; i < (size_t)w * (size_t)h * 4; i++) assert_true(isfinite(f[i]));
    cvr_fb_destroy(fb);
    return 1;
}

static void test_text_examples(void **state)
{
    (void)state;
    const char *tfs[] = {"data/tf/default.txt", "data/tf/shock.txt"};
    for (size_t i = 0; i < sizeof tfs / sizeof tfs[0]; i++) {
        int ok = 0, bad = 0;
        text_variants(tfs[i], tf_case, &ok, &bad);
        printf("%s: %d variants accepted, %d refused\n", tfs[i], ok, bad);
        assert_true(ok + bad >= 6);
        assert_true(ok >= 1); /* deleting a comment or one of several points leaves a valid TF */
    }
    int ok = 0, bad = 0;
    text_variants("data/tf/cool-warm.json", preset_case, &ok, &bad);
    printf("data/tf/cool-warm.json: %d variants accepted, %d refused\n", ok, bad);
    assert_true(ok >= 1 && ok + bad >= 60);
    ok = bad = 0;
    text_variants("data/scenes/pipeline.txt", scene_case, &ok, &bad);
    printf("data/scenes/pipeline.txt: %d variants accepted, %d refused\n", ok, bad);
    assert_true(ok >= 1 && ok + bad >= 10);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bluntfin),
        cmocka_unit_test(test_post),
        cmocka_unit_test(test_combustor),
        cmocka_unit_test(test_text_examples),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
