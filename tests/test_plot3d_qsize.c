/* test_plot3d_qsize.c — issue 33 item 4, rule Q1 of src/grid/plot3d.c: a Q file whose size does
 * not fit the grid's Q layout is an error naming both sizes. The case found: the XYZ file of a
 * float64 grid given as its Q file fits the float32 Q layout of its own header with 4n - 16 bytes
 * left over, and was read as a density of +-3.7e19 (exit 0). Padding is still accepted when it
 * is what real files carry: fewer than 4096 zero bytes (bluntfinq.bin ends in 484). */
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

#define NI 8
#define NJ 8
#define NK 4
#define NPTS (NI * NJ * NK) /* > 204: a float32 Q with 4095 bytes of padding is too short for float64 */

static void put_le32(unsigned char *p, uint32_t v)
{
    for (int i = 0; i < 4; i++) p[i] = (unsigned char)(v >> (8 * i));
}

static void put_le64(unsigned char *p, double d)
{
    uint64_t u;
    memcpy(&u, &d, 8);
    for (int i = 0; i < 8; i++) p[i] = (unsigned char)(u >> (8 * i));
}

static void put_lef(unsigned char *p, float f)
{
    uint32_t u;
    memcpy(&u, &f, 4);
    put_le32(p, u);
}

/* A little-endian single-grid float64 XYZ file without markers: 12 + 24 n bytes. */
static size_t xyz64(unsigned char *b)
{
    put_le32(b, NI), put_le32(b + 4, NJ), put_le32(b + 8, NK);
    size_t off = 12;
    for (int a = 0; a < 3; a++)
        for (int q = 0; q < NPTS; q++, off += 8) {
            int i = q % NI, j = q / NI % NJ, k = q / (NI * NJ);
            put_le64(b + off, (a == 0 ? i : a == 1 ? j : k) * 1.25 + 0.5);
        }
    return off;
}

/* Its float32 Q file: 12 + 16 + 20 n bytes, then pad zero bytes. */
static size_t q32(unsigned char *b, size_t pad)
{
    put_le32(b, NI), put_le32(b + 4, NJ), put_le32(b + 8, NK);
    size_t off = 12;
    for (int f = 0; f < 4; f++, off += 4) put_lef(b + off, 1.0f);
    for (int a = 0; a < 5; a++)
        for (int q = 0; q < NPTS; q++, off += 4) put_lef(b + off, a == 0 ? 1.0f + 0.01f * (float)q : 0.5f);
    memset(b + off, 0, pad);
    return off + pad;
}

static void test_xyz_given_as_q(void **state)
{
    (void)state;
    static unsigned char x[12 + 24 * NPTS];
    size_t xl = xyz64(x);
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = NULL;
    cvr_status st = cvr_plot3d_load_mem(ctx, "x.xyz", x, xl, "x.xyz", x, xl, NULL, &g, NULL, NULL);
    assert_int_equal(st, CVR_ERR_FORMAT);
    assert_null(g);
    const char *m = cvr_ctx_errmsg(ctx);
    char want[128];
    snprintf(want, sizeof want, "x.xyz: %zu bytes do not fit the Q layout", xl); /* the file's size */
    if (!strstr(m, want)) fail_msg("%s", m);
    snprintf(want, sizeof want, "float32 needs %d bytes, float64 %d", 28 + 20 * NPTS, 44 + 40 * NPTS);
    if (!strstr(m, want)) fail_msg("%s", m); /* the sizes the layout needs */
    /* the XYZ alone still loads */
    assert_int_equal(cvr_plot3d_load_mem(ctx, "x.xyz", x, xl, NULL, NULL, 0, NULL, &g, NULL, NULL), CVR_OK);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

static void test_padding(void **state)
{
    (void)state;
    static unsigned char x[12 + 24 * NPTS], q[28 + 20 * NPTS + 5000];
    size_t xl = xyz64(x);
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    static const size_t pads[] = {0, 1, 484, 4095, 4096, 5000};
    for (size_t t = 0; t < sizeof pads / sizeof pads[0]; t++) {
        size_t ql = q32(q, pads[t]);
        cvr_grid *g = NULL;
        cvr_plot3d_layout lay;
        cvr_status st = cvr_plot3d_load_mem(ctx, "x.xyz", x, xl, "q.q", q, ql, NULL, &g, NULL, &lay);
        if (pads[t] < 4096) { /* Q1: fewer than 4096 zero bytes are padding */
            if (st) fail_msg("pad %zu: %s", pads[t], cvr_ctx_errmsg(ctx));
            if (lay.real_size != 4) fail_msg("pad %zu: real size %d, big %d, multi %d", pads[t], lay.real_size, lay.big_endian, lay.multi_grid);
            assert_int_equal(lay.file_bytes - lay.data_bytes, pads[t]);
            cvr_grid_destroy(g);
        } else {
            assert_int_equal(st, CVR_ERR_FORMAT);
            assert_null(g);
            assert_non_null(strstr(cvr_ctx_errmsg(ctx), "do not fit the Q layout"));
        }
        if (pads[t] > 0 && pads[t] < 4096) { /* a non-zero byte in the padding: not padding */
            q[ql - 1] = 7;
            st = cvr_plot3d_load_mem(ctx, "x.xyz", x, xl, "q.q", q, ql, NULL, &g, NULL, NULL);
            assert_int_equal(st, CVR_ERR_FORMAT);
            assert_null(g);
            char want[64];
            snprintf(want, sizeof want, "q.q: %zu bytes do not fit", ql);
            if (!strstr(cvr_ctx_errmsg(ctx), want)) fail_msg("%s", cvr_ctx_errmsg(ctx));
        }
    }
    cvr_ctx_destroy(ctx);
}

/* The CLI: the float64 XYZ file of a converted blunt fin given as --q (skipped without the data). */
static void test_cli_bluntfin(void **state)
{
    (void)state;
    if (!tu_file_exists(tu_data_path(0, "bluntfinxyz.bin"))) skip();
    char cmd[4096], out[8192], x[1100];
    snprintf(x, sizeof x, "%s/fin64.xyz", tu_tmpdir());
    snprintf(cmd, sizeof cmd, "'%s' convert --xyz '%s' -o '%s' --format plot3d --real-size 8", tu_cli(),
             tu_data_path(0, "bluntfinxyz.bin"), x);
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    snprintf(cmd, sizeof cmd, "'%s' info --xyz '%s' --q '%s'", tu_cli(), x, x);
    assert_int_equal(tu_run(cmd, out, sizeof out), 2);
    if (!strstr(out, "983052 bytes do not fit the Q layout") || !strstr(out, "float32 needs 819228 bytes"))
        fail_msg("%s", out);
    remove(x);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_xyz_given_as_q), cmocka_unit_test(test_padding),
                                       cmocka_unit_test(test_cli_bluntfin)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
