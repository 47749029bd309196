/* test_plot3d.c — the PLOT3D reader and writer: the six NASA files (dims, ranges, IBLANK,
 * Q padding), layout detection and overrides, round trips through every layout variant,
 * truncation at many byte offsets, corrupt headers, non-finite values, Q/XYZ mismatch,
 * raw scalar files. Tests needing the NASA data skip when $CVR_DATA lacks them. */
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

typedef struct blob {
    unsigned char *p;
    size_t len;
} blob;

static int load_blob(const char *name, blob *b)
{
    const char *path = tu_data_path(0, name);
    if (!tu_file_exists(path)) return 0;
    b->p = tu_read_file(path, &b->len);
    assert_non_null(b->p);
    return 1;
}

#define NEED(name, b)                                                                                   \
    do {                                                                                                \
        if (!load_blob(name, b)) {                                                                      \
            print_message("skipping: %s not found in %s\n", name, tu_data_dir());                         \
            skip();                                                                                     \
        }                                                                                               \
    } while (0)

static void close4(double v, double want) { assert_true(fabs(v - want) <= 5e-5); }

static void test_bluntfin(void **state)
{
    (void)state;
    const char *xyz = tu_data_path(1, "bluntfinxyz.bin"), *q = tu_data_path(2, "bluntfinq.bin");
    if (!tu_file_exists(xyz) || !tu_file_exists(q)) skip();
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g;
    cvr_plot3d_layout xl, ql;
    assert_int_equal(cvr_plot3d_load_ex(ctx, xyz, q, NULL, &g, &xl, &ql), CVR_OK);
    int ni, nj, nk;
    cvr_grid_dims(g, &ni, &nj, &nk);
    assert_int_equal(ni, 40);
    assert_int_equal(nj, 32);
    assert_int_equal(nk, 32);
    assert_int_equal(cvr_grid_num_points(g), 40960);
    assert_int_equal(cvr_grid_num_cells(g), 37479);
    assert_null(cvr_grid_iblank(g));
    assert_int_equal(xl.big_endian, 1);
    assert_int_equal(xl.real_size, 4);
    assert_int_equal(xl.record_markers, 0);
    assert_int_equal(xl.iblank, 0);
    assert_int_equal(xl.multi_grid, 0);
    assert_int_equal(xl.ngrids, 1);
    assert_int_equal(ql.file_bytes - ql.data_bytes, 484); /* the trailing padding */
    assert_string_equal(cvr_grid_scalar_name(g), "density");
    assert_int_equal(cvr_grid_function(g), 100);
    double lo, hi, b0[3], b1[3], fs[4];
    cvr_grid_scalar_range(g, &lo, &hi);
    close4(lo, 0.1926);
    close4(hi, 4.9775);
    cvr_grid_bounds(g, b0, b1);
    close4(b0[0], -7.81575);
    close4(b1[0], 14.36220);
    close4(b1[1], 8.32756);
    close4(b1[2], 5.72425);
    cvr_grid_q_freestream(g, fs);
    close4(fs[0], 2.95);
    close4(fs[3], 1.3911);
    assert_true(fabs(fs[2] - 2.1e6) < 1.0);
    /* the function can change without reloading */
    assert_int_equal(cvr_grid_select_function(ctx, g, 163, 1.4, 1.0), CVR_OK);
    cvr_grid_scalar_range(g, &lo, &hi);
    close4(lo, 0.76896);
    close4(hi, 25.161);
    assert_string_equal(cvr_grid_source(g), xyz);
    cvr_grid_destroy(g);
    /* without Q: scalar "none", zero */
    assert_int_equal(cvr_plot3d_load(ctx, xyz, NULL, NULL, &g), CVR_OK);
    assert_string_equal(cvr_grid_scalar_name(g), "none");
    assert_false(cvr_grid_has_q(g));
    cvr_grid_scalar_range(g, &lo, &hi);
    assert_true(lo == 0.0 && hi == 0.0);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

static void test_post(void **state)
{
    (void)state;
    const char *xyz = tu_data_path(1, "postxyz.bin"), *q = tu_data_path(2, "postq.bin");
    if (!tu_file_exists(xyz) || !tu_file_exists(q)) skip();
    cvr_plot3d_opts o = CVR_PLOT3D_OPTS_INIT;
    o.function = 153;
    cvr_grid *g;
    cvr_plot3d_layout xl;
    assert_int_equal(cvr_plot3d_load_ex(NULL, xyz, q, &o, &g, &xl, NULL), CVR_OK);
    int ni, nj, nk;
    cvr_grid_dims(g, &ni, &nj, &nk);
    assert_true(ni == 38 && nj == 76 && nk == 38);
    assert_int_equal(xl.iblank, 1);
    const int32_t *ib = cvr_grid_iblank(g);
    assert_non_null(ib);
    size_t ones = 0, minus = 0;
    for (size_t p = 0; p < cvr_grid_num_points(g); p++) ones += ib[p] == 1, minus += ib[p] == -1;
    assert_int_equal(minus, 4332);
    assert_int_equal(ones, 105412);
    double lo, hi;
    cvr_grid_scalar_range(g, &lo, &hi);
    assert_true(lo == 0.0);
    close4(hi, 1.3914);
    assert_string_equal(cvr_grid_scalar_name(g), "velocity magnitude");
    assert_int_equal(cvr_grid_select_function(NULL, g, 100, 1.4, 1.0), CVR_OK);
    cvr_grid_scalar_range(g, &lo, &hi);
    assert_true(lo == 1.0 && hi == 1.0);
    cvr_grid_destroy(g);
}

static void test_combustor(void **state)
{
    (void)state;
    const char *xyz = tu_data_path(1, "combxyz.bin"), *q = tu_data_path(2, "combq.bin");
    if (!tu_file_exists(xyz) || !tu_file_exists(q)) skip();
    cvr_grid *g;
    assert_int_equal(cvr_plot3d_load(NULL, xyz, q, NULL, &g), CVR_OK);
    int ni, nj, nk;
    cvr_grid_dims(g, &ni, &nj, &nk);
    assert_true(ni == 57 && nj == 33 && nk == 25);
    double lo, hi;
    cvr_grid_scalar_range(g, &lo, &hi);
    close4(lo, 0.19781);
    close4(hi, 0.71042);
    cvr_grid_destroy(g);
}

static void test_mismatch(void **state)
{
    (void)state;
    const char *xyz = tu_data_path(1, "postxyz.bin"), *q = tu_data_path(2, "bluntfinq.bin");
    if (!tu_file_exists(xyz) || !tu_file_exists(q)) skip();
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = (cvr_grid *)1;
    assert_int_equal(cvr_plot3d_load(ctx, xyz, q, NULL, &g), CVR_ERR_MISMATCH);
    assert_null(g);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "bluntfinq.bin"));
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "40 x 32 x 32"));
    cvr_ctx_destroy(ctx);
}

static void test_overrides_on_real(void **state)
{
    (void)state;
    const char *xyz = tu_data_path(1, "bluntfinxyz.bin");
    if (!tu_file_exists(xyz)) skip();
    cvr_grid *g = NULL;
    cvr_plot3d_opts o = CVR_PLOT3D_OPTS_INIT;
    o.big_endian = 0;
    assert_int_not_equal(cvr_plot3d_load(NULL, xyz, NULL, &o, &g), CVR_OK);
    o = (cvr_plot3d_opts)CVR_PLOT3D_OPTS_INIT;
    o.real_size = 8;
    assert_int_not_equal(cvr_plot3d_load(NULL, xyz, NULL, &o, &g), CVR_OK);
    o = (cvr_plot3d_opts)CVR_PLOT3D_OPTS_INIT;
    o.iblank = 1;
    assert_int_not_equal(cvr_plot3d_load(NULL, xyz, NULL, &o, &g), CVR_OK);
    o = (cvr_plot3d_opts)CVR_PLOT3D_OPTS_INIT;
    o.record_markers = 1;
    assert_int_not_equal(cvr_plot3d_load(NULL, xyz, NULL, &o, &g), CVR_OK);
    o = (cvr_plot3d_opts)CVR_PLOT3D_OPTS_INIT;
    o.big_endian = 1, o.real_size = 4, o.record_markers = 0, o.iblank = 0, o.multi_grid = 0;
    assert_int_equal(cvr_plot3d_load(NULL, xyz, NULL, &o, &g), CVR_OK);
    cvr_grid_destroy(g);
    o.block = 1;
    assert_int_equal(cvr_plot3d_load(NULL, xyz, NULL, &o, &g), CVR_ERR_ARG);
    o.block = -1;
    assert_int_equal(cvr_plot3d_load(NULL, xyz, NULL, &o, &g), CVR_ERR_ARG);
    o = (cvr_plot3d_opts)CVR_PLOT3D_OPTS_INIT;
    o.real_size = 5;
    assert_int_equal(cvr_plot3d_load(NULL, xyz, NULL, &o, &g), CVR_ERR_ARG);
    o = (cvr_plot3d_opts)CVR_PLOT3D_OPTS_INIT;
    o.iblank = 3;
    assert_int_equal(cvr_plot3d_load(NULL, xyz, NULL, &o, &g), CVR_ERR_ARG);
    o = (cvr_plot3d_opts)CVR_PLOT3D_OPTS_INIT;
    o.big_endian = 7;
    assert_int_equal(cvr_plot3d_load(NULL, xyz, NULL, &o, &g), CVR_ERR_ARG);
}

/* Expect an error, a message naming the file. */
static void expect_error(cvr_ctx *ctx, cvr_status st, const char *name, size_t off)
{
    if (st == CVR_OK) fail_msg("%s truncated at %zu loaded", name, off);
    const char *m = cvr_ctx_errmsg(ctx);
    if (!strstr(m, name)) fail_msg("%s at %zu: message '%s' does not name the file", name, off, m);
}

/* Offsets to cut at: every offset of the header region, every array boundary +-1, and a
 * spread of others from a fixed xorshift sequence. */
static size_t cut_offsets(size_t len, const size_t *bounds, int nb, size_t *out, size_t cap)
{
    size_t n = 0;
    for (size_t o = 0; o < 64 && o < len && n < cap; o++) out[n++] = o;
    for (int b = 0; b < nb; b++)
        for (int d = -1; d <= 1; d++) {
            size_t o = bounds[b] + (size_t)(ptrdiff_t)d;
            if (bounds[b] + d >= 1 && o < len && n < cap) out[n++] = o;
        }
    uint32_t x = 2463534242u;
    while (n < cap) {
        x ^= x << 13, x ^= x >> 17, x ^= x << 5;
        out[n++] = x % len;
    }
    return n;
}

static void truncate_xyz(const char *name, size_t npts, int iblank)
{
    blob b;
    if (!load_blob(name, &b)) {
        print_message("skipping %s\n", name);
        return;
    }
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    size_t bounds[5];
    for (int a = 0; a < 5; a++) bounds[a] = 12 + (size_t)a * 4 * npts;
    size_t offs[400];
    size_t n = cut_offsets(b.len, bounds, iblank ? 5 : 4, offs, 400);
    for (size_t t = 0; t < n; t++) {
        cvr_grid *g = NULL;
        cvr_status st = cvr_plot3d_load_mem(ctx, name, b.p, offs[t], NULL, NULL, 0, NULL, &g, NULL, NULL);
        if (iblank && offs[t] == 12 + 12 * npts) {
            /* a file cut just before its IBLANK array is a valid file without IBLANK */
            assert_int_equal(st, CVR_OK);
            assert_null(cvr_grid_iblank(g));
            cvr_grid_destroy(g);
            continue;
        }
        expect_error(ctx, st, name, offs[t]);
        assert_null(g);
    }
    cvr_ctx_destroy(ctx);
    free(b.p);
}

static void truncate_q(const char *xname, const char *qname, size_t npts, size_t data_end)
{
    blob bx, bq;
    if (!load_blob(xname, &bx)) return;
    if (!load_blob(qname, &bq)) {
        free(bx.p);
        return;
    }
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    size_t bounds[7];
    bounds[0] = 12, bounds[1] = 28;
    for (int a = 0; a < 5; a++) bounds[2 + a] = 28 + (size_t)(a + 1) * 4 * npts;
    size_t offs[200];
    size_t n = cut_offsets(bq.len, bounds, 7, offs, 200);
    for (size_t t = 0; t < n; t++) {
        cvr_grid *g = NULL;
        cvr_status st = cvr_plot3d_load_mem(ctx, xname, bx.p, bx.len, qname, bq.p, offs[t], NULL, &g, NULL, NULL);
        if (offs[t] >= data_end) { /* only padding removed */
            assert_int_equal(st, CVR_OK);
            cvr_grid_destroy(g);
            continue;
        }
        expect_error(ctx, st, qname, offs[t]);
        assert_null(g);
    }
    cvr_ctx_destroy(ctx);
    free(bx.p);
    free(bq.p);
}

static void test_truncation_real(void **state)
{
    (void)state;
    if (!tu_file_exists(tu_data_path(0, "bluntfinxyz.bin"))) skip();
    truncate_xyz("bluntfinxyz.bin", 40960, 0);
    truncate_xyz("postxyz.bin", 109744, 1);
    truncate_xyz("combxyz.bin", 47025, 0);
    truncate_q("bluntfinxyz.bin", "bluntfinq.bin", 40960, 28 + 20 * 40960);
    truncate_q("postxyz.bin", "postq.bin", 109744, 28 + 20 * 109744);
    truncate_q("combxyz.bin", "combq.bin", 47025, 28 + 20 * 47025);
}

static void put_be32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v >> 24), p[1] = (unsigned char)(v >> 16), p[2] = (unsigned char)(v >> 8),
    p[3] = (unsigned char)v;
}

static cvr_status load_patched(cvr_ctx *ctx, const blob *b, const int32_t dims[3], const char *name)
{
    unsigned char *c = malloc(b->len);
    assert_non_null(c);
    memcpy(c, b->p, b->len);
    for (int a = 0; a < 3; a++) put_be32(c + 4 * a, (uint32_t)dims[a]);
    cvr_grid *g = NULL;
    cvr_status st = cvr_plot3d_load_mem(ctx, name, c, b->len, NULL, NULL, 0, NULL, &g, NULL, NULL);
    cvr_grid_destroy(g);
    free(c);
    return st;
}

static void test_corrupt_headers(void **state)
{
    (void)state;
    blob b;
    NEED("bluntfinxyz.bin", &b);
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    const int32_t zero[3] = {0, 32, 32}, neg[3] = {40, -32, 32}, huge[3] = {100000, 100000, 100000},
                  ovf[3] = {2147483647, 2147483647, 2147483647}, flat[3] = {1, 32, 1280}, small[3] = {1, 32, 32},
                  other[3] = {32, 40, 32};
    assert_int_equal(load_patched(ctx, &b, zero, "z.bin"), CVR_ERR_DIMS);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "z.bin"));
    assert_int_equal(load_patched(ctx, &b, neg, "n.bin"), CVR_ERR_DIMS);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "-32"));
    assert_int_equal(load_patched(ctx, &b, huge, "h.bin"), CVR_ERR_DIMS);
    assert_int_equal(load_patched(ctx, &b, ovf, "o.bin"), CVR_ERR_DIMS);
    /* same point count, one axis of 1 point: the size fits, the grid does not */
    assert_int_equal(load_patched(ctx, &b, flat, "f.bin"), CVR_ERR_DIMS);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "fewer than 2"));
    assert_int_not_equal(load_patched(ctx, &b, small, "s.bin"), CVR_OK);
    /* permuted dims with the same count load (the header is all the reader knows) */
    assert_int_equal(load_patched(ctx, &b, other, "p.bin"), CVR_OK);
    /* byte-swapped header: read as little-endian dims, the big-endian data is garbage */
    unsigned char *c = malloc(b.len);
    memcpy(c, b.p, b.len);
    for (int a = 0; a < 3; a++) {
        unsigned char t0 = c[4 * a], t1 = c[4 * a + 1];
        c[4 * a] = c[4 * a + 3], c[4 * a + 1] = c[4 * a + 2], c[4 * a + 2] = t1, c[4 * a + 3] = t0;
    }
    cvr_grid *g = NULL;
    cvr_status st = cvr_plot3d_load_mem(ctx, "swap.bin", c, b.len, NULL, NULL, 0, NULL, &g, NULL, NULL);
    if (st == CVR_OK) cvr_grid_destroy(g); /* may decode as finite garbage: must at least not crash */
    /* garbage headers from a fixed xorshift sequence: always a clean error */
    uint32_t x = 88172645u;
    for (int t = 0; t < 200; t++) {
        for (int i = 0; i < 12; i++) {
            x ^= x << 13, x ^= x >> 17, x ^= x << 5;
            c[i] = (unsigned char)(x >> 24);
        }
        g = NULL;
        st = cvr_plot3d_load_mem(ctx, "junk.bin", c, b.len, NULL, NULL, 0, NULL, &g, NULL, NULL);
        if (st == CVR_OK) cvr_grid_destroy(g);
        else assert_non_null(strstr(cvr_ctx_errmsg(ctx), "junk.bin"));
    }
    free(c);
    /* empty and tiny files */
    assert_int_equal(cvr_plot3d_load_mem(ctx, "e.bin", b.p, 0, NULL, NULL, 0, NULL, &g, NULL, NULL),
                     CVR_ERR_TRUNCATED);
    assert_int_equal(cvr_plot3d_load_mem(ctx, "e.bin", b.p, 11, NULL, NULL, 0, NULL, &g, NULL, NULL),
                     CVR_ERR_TRUNCATED);
    unsigned char *longer = calloc(b.len + 1, 1);
    memcpy(longer, b.p, b.len);
    /* one byte too many: float32 has a trailing byte, float32 + IBLANK is truncated */
    assert_int_not_equal(cvr_plot3d_load_mem(ctx, "l.bin", longer, b.len + 1, NULL, NULL, 0, NULL, &g, NULL, NULL),
                         CVR_OK);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "l.bin"));
    /* between float32 + IBLANK and float64: float64 truncated is the only layout longer than the file */
    unsigned char *mid = calloc(12 + 30 * 40960, 1);
    memcpy(mid, b.p, b.len);
    assert_int_equal(cvr_plot3d_load_mem(ctx, "m.bin", mid, 12 + 20 * 40960, NULL, NULL, 0, NULL, &g, NULL, NULL),
                     CVR_ERR_TRUNCATED);
    /* longer than every layout: FORMAT */
    assert_int_equal(cvr_plot3d_load_mem(ctx, "m.bin", mid, 12 + 30 * 40960, NULL, NULL, 0, NULL, &g, NULL, NULL),
                     CVR_ERR_FORMAT);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "40 x 32 x 32"));
    free(mid);
    free(longer);
    cvr_ctx_destroy(ctx);
    free(b.p);
}

static void test_nonfinite_real(void **state)
{
    (void)state;
    blob b, q;
    NEED("bluntfinxyz.bin", &b);
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = NULL;
    put_be32(b.p + 12 + 4 * 40960 + 4 * 123, 0x7fc00000u); /* a NaN in Y */
    assert_int_equal(cvr_plot3d_load_mem(ctx, "nan.bin", b.p, b.len, NULL, NULL, 0, NULL, &g, NULL, NULL),
                     CVR_ERR_NONFINITE);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "nan.bin"));
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "Y"));
    put_be32(b.p + 12 + 4 * 40960 + 4 * 123, 0x7f800000u); /* +inf */
    assert_int_equal(cvr_plot3d_load_mem(ctx, "inf.bin", b.p, b.len, NULL, NULL, 0, NULL, &g, NULL, NULL),
                     CVR_ERR_NONFINITE);
    put_be32(b.p + 12 + 4 * 40960 + 4 * 123, 0);
    if (load_blob("bluntfinq.bin", &q)) {
        put_be32(q.p + 28 + 4 * 3 * 40960 + 8, 0xff800000u); /* -inf in rho*v */
        assert_int_equal(cvr_plot3d_load_mem(ctx, "x.bin", b.p, b.len, "qq.bin", q.p, q.len, NULL, &g, NULL, NULL),
                         CVR_ERR_NONFINITE);
        assert_non_null(strstr(cvr_ctx_errmsg(ctx), "qq.bin"));
        put_be32(q.p + 28 + 4 * 3 * 40960 + 8, 0);
        put_be32(q.p + 16, 0x7fc00000u); /* NaN free-stream alpha */
        assert_int_equal(cvr_plot3d_load_mem(ctx, "x.bin", b.p, b.len, "qq.bin", q.p, q.len, NULL, &g, NULL, NULL),
                         CVR_ERR_NONFINITE);
        free(q.p);
    }
    cvr_ctx_destroy(ctx);
    free(b.p);
}

/* ---- round trips through every layout ---- */

static cvr_grid *q_synth(const char *spec, int with_iblank)
{
    cvr_grid *g;
    assert_int_equal(cvr_grid_synthetic(NULL, spec, &g), CVR_OK);
    size_t n = cvr_grid_num_points(g);
    double *q = malloc(5 * n * sizeof *q);
    const double *x = cvr_grid_xyz_const(g);
    for (size_t p = 0; p < n; p++) {
        q[p] = 1.0 + 0.25 * x[3 * p];
        q[n + p] = 0.5 * x[3 * p + 1];
        q[2 * n + p] = -0.125 * x[3 * p + 2];
        q[3 * n + p] = 0.1;
        q[4 * n + p] = 3.0 + x[3 * p];
    }
    const double fs[4] = {2.5, 0.5, 1e5, 7.0};
    assert_int_equal(cvr_grid_set_q(NULL, g, q, fs), CVR_OK);
    free(q);
    if (with_iblank) {
        int32_t *ib;
        assert_int_equal(cvr_grid_enable_iblank(NULL, g, &ib), CVR_OK);
        for (size_t p = 0; p < n; p++) ib[p] = (int32_t)(p % 5) - 1; /* -1, 0, 1, 2, 3 */
    }
    return g;
}

static double as_stored(double v, int rs) { return rs == 4 ? (double)(float)v : v; }

static void same_grid(const cvr_grid *a, const cvr_grid *b, int rs, int iblank)
{
    int d0[3], d1[3];
    cvr_grid_dims(a, &d0[0], &d0[1], &d0[2]);
    cvr_grid_dims(b, &d1[0], &d1[1], &d1[2]);
    assert_memory_equal(d0, d1, sizeof d0);
    size_t n = cvr_grid_num_points(a);
    const double *xa = cvr_grid_xyz_const(a), *xb = cvr_grid_xyz_const(b);
    for (size_t p = 0; p < 3 * n; p++) assert_true(xb[p] == as_stored(xa[p], rs));
    for (int c = 0; c < 5; c++)
        for (size_t p = 0; p < n; p++) assert_true(cvr_grid_q(b, c)[p] == as_stored(cvr_grid_q(a, c)[p], rs));
    double fa[4], fb[4];
    cvr_grid_q_freestream(a, fa);
    cvr_grid_q_freestream(b, fb);
    for (int c = 0; c < 4; c++) assert_true(fb[c] == as_stored(fa[c], rs));
    if (iblank) {
        const int32_t *ia = cvr_grid_iblank(a), *ib = cvr_grid_iblank(b);
        assert_non_null(ib);
        if (ia) assert_memory_equal(ia, ib, n * sizeof *ia);
        else
            for (size_t p = 0; p < n; p++) assert_int_equal(ib[p], 1);
    } else {
        assert_null(cvr_grid_iblank(b));
    }
}

static void test_round_trip(void **state)
{
    (void)state;
    char xp[512], qp[512];
    snprintf(xp, sizeof xp, "%s/rt.xyz", tu_tmpdir());
    snprintf(qp, sizeof qp, "%s/rt.q", tu_tmpdir());
    cvr_grid *grids[2] = {q_synth("warped:5x4x3", 1), q_synth("ogrid:3x6x4", 0)};
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    int variants = 0;
    for (int big = 0; big < 2; big++)
        for (int mk = 0; mk < 2; mk++)
            for (int rs = 4; rs <= 8; rs += 4)
                for (int ib = 0; ib < 2; ib++)
                    for (int multi = 0; multi < 2; multi++) {
                        cvr_plot3d_layout l = {big, rs, mk, ib, multi, 0, 0, 0};
                        int ng = multi ? 2 : 1;
                        assert_int_equal(
                            cvr_plot3d_write(ctx, xp, qp, (const cvr_grid *const *)grids, ng, &l), CVR_OK);
                        for (int blk = 0; blk < ng; blk++) {
                            cvr_plot3d_opts o = CVR_PLOT3D_OPTS_INIT;
                            o.block = blk;
                            o.function = 153;
                            cvr_grid *r = NULL;
                            cvr_plot3d_layout xl, ql;
                            cvr_status st = cvr_plot3d_load_ex(ctx, xp, qp, &o, &r, &xl, &ql);
                            if (st) fail_msg("layout big%d mk%d rs%d ib%d multi%d: %s", big, mk, rs, ib, multi,
                                             cvr_ctx_errmsg(ctx));
                            assert_int_equal(xl.big_endian, big);
                            assert_int_equal(xl.record_markers, mk);
                            assert_int_equal(xl.real_size, rs);
                            assert_int_equal(xl.iblank, ib);
                            assert_int_equal(xl.multi_grid, multi);
                            assert_int_equal(xl.ngrids, ng);
                            assert_int_equal(ql.real_size, rs);
                            assert_int_equal(ql.data_bytes, ql.file_bytes);
                            same_grid(grids[blk], r, rs, ib);
                            assert_string_equal(cvr_grid_scalar_name(r), "velocity magnitude");
                            cvr_grid_destroy(r);
                        }
                        if (multi) {
                            cvr_plot3d_opts o = CVR_PLOT3D_OPTS_INIT;
                            o.block = 2;
                            cvr_grid *r = NULL;
                            assert_int_equal(cvr_plot3d_load(ctx, xp, NULL, &o, &r), CVR_ERR_ARG);
                        }
                        variants++;
                    }
    assert_int_equal(variants, 32);
    cvr_ctx_destroy(ctx);
    cvr_grid_destroy(grids[0]);
    cvr_grid_destroy(grids[1]);
}

static void test_q_padding_and_markers(void **state)
{
    (void)state;
    char xp[512], qp[512];
    snprintf(xp, sizeof xp, "%s/pad.xyz", tu_tmpdir());
    snprintf(qp, sizeof qp, "%s/pad.q", tu_tmpdir());
    cvr_grid *g = q_synth("box:4x3x5", 0);
    const cvr_grid *gs[1] = {g};
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    for (int rs = 4; rs <= 8; rs += 4) {
        cvr_plot3d_layout l = {0, rs, 0, 0, 0, 0, 0, 0};
        assert_int_equal(cvr_plot3d_write(ctx, xp, qp, gs, 1, &l), CVR_OK);
        size_t ql;
        unsigned char *qb = tu_read_file(qp, &ql);
        unsigned char *padded = calloc(ql + 484, 1);
        memcpy(padded, qb, ql);
        assert_int_equal(tu_write_file(qp, padded, ql + 484), 0);
        cvr_grid *r = NULL;
        cvr_plot3d_layout qlay;
        assert_int_equal(cvr_plot3d_load_ex(ctx, xp, qp, NULL, &r, NULL, &qlay), CVR_OK);
        assert_int_equal(qlay.real_size, rs); /* padded Q: the XYZ's real size is preferred */
        assert_int_equal(qlay.file_bytes - qlay.data_bytes, 484);
        same_grid(g, r, rs, 0);
        cvr_grid_destroy(r);
        free(qb);
        free(padded);
    }
    /* a corrupted record marker */
    cvr_plot3d_layout l = {1, 4, 1, 0, 0, 0, 0, 0};
    assert_int_equal(cvr_plot3d_write(ctx, xp, NULL, gs, 1, &l), CVR_OK);
    size_t xl;
    unsigned char *xb = tu_read_file(xp, &xl);
    cvr_grid *r = NULL;
    put_be32(xb + xl - 4, 12345); /* trailing marker of the coordinate record */
    cvr_status st = cvr_plot3d_load_mem(ctx, "m.bin", xb, xl, NULL, NULL, 0, NULL, &r, NULL, NULL);
    assert_int_equal(st, CVR_ERR_FORMAT);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "marker"));
    /* truncated markers file: exact reason */
    put_be32(xb + xl - 4, (uint32_t)(60 * 12));
    st = cvr_plot3d_load_mem(ctx, "m.bin", xb, xl - 100, NULL, NULL, 0, NULL, &r, NULL, NULL);
    assert_int_equal(st, CVR_ERR_TRUNCATED);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "record markers"));
    free(xb);
    /* writer errors */
    cvr_grid *plain;
    assert_int_equal(cvr_grid_synthetic(NULL, "box:2x2x2", &plain), CVR_OK);
    const cvr_grid *two[2] = {g, plain};
    cvr_plot3d_layout single = {1, 4, 0, 0, 0, 0, 0, 0};
    assert_int_equal(cvr_plot3d_write(ctx, xp, NULL, two, 2, &single), CVR_ERR_ARG);
    single.multi_grid = 1;
    assert_int_equal(cvr_plot3d_write(ctx, xp, qp, two, 2, &single), CVR_ERR_STATE);
    single.real_size = 2;
    assert_int_equal(cvr_plot3d_write(ctx, xp, NULL, two, 2, &single), CVR_ERR_ARG);
    single.real_size = 4;
    assert_int_equal(cvr_plot3d_write(ctx, "/nonexistent-dir/x.xyz", NULL, two, 2, &single), CVR_ERR_IO);
    assert_int_equal(cvr_plot3d_write(ctx, xp, NULL, NULL, 1, &single), CVR_ERR_ARG);
    cvr_grid_destroy(plain);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

static void test_io_errors(void **state)
{
    (void)state;
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g = (cvr_grid *)1;
    assert_int_equal(cvr_plot3d_load(ctx, "/nonexistent/file.xyz", NULL, NULL, &g), CVR_ERR_IO);
    assert_null(g);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "/nonexistent/file.xyz"));
    assert_int_equal(cvr_plot3d_load(ctx, tu_tmpdir(), NULL, NULL, &g), CVR_ERR_IO); /* a directory */
    assert_int_equal(cvr_plot3d_load(ctx, NULL, NULL, NULL, &g), CVR_ERR_ARG);
    assert_int_equal(cvr_plot3d_load(ctx, "x", NULL, NULL, NULL), CVR_ERR_ARG);
    /* a Q path that does not exist */
    char xp[512];
    snprintf(xp, sizeof xp, "%s/io.xyz", tu_tmpdir());
    cvr_grid *b;
    assert_int_equal(cvr_grid_synthetic(NULL, "box:3x3x3", &b), CVR_OK);
    const cvr_grid *gs[1] = {b};
    cvr_plot3d_layout l = {1, 4, 0, 0, 0, 0, 0, 0};
    assert_int_equal(cvr_plot3d_write(ctx, xp, NULL, gs, 1, &l), CVR_OK);
    assert_int_equal(cvr_plot3d_load(ctx, xp, "/nonexistent/q", NULL, &g), CVR_ERR_IO);
    /* a function that needs Q data: without Q it is not applied */
    cvr_plot3d_opts o = CVR_PLOT3D_OPTS_INIT;
    o.function = 999;
    assert_int_equal(cvr_plot3d_load(ctx, xp, NULL, &o, &g), CVR_OK);
    cvr_grid_destroy(g);
    cvr_grid_destroy(b);
    cvr_ctx_destroy(ctx);
}

static void test_raw_scalar(void **state)
{
    (void)state;
    cvr_ctx *ctx;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_grid *g;
    assert_int_equal(cvr_grid_synthetic(NULL, "box:2x2x3", &g), CVR_OK);
    char path[512];
    snprintf(path, sizeof path, "%s/raw.bin", tu_tmpdir());
    unsigned char buf[12 * 4];
    for (int p = 0; p < 12; p++) {
        float f = (float)p * 0.5f;
        uint32_t u;
        memcpy(&u, &f, 4);
        put_be32(buf + 4 * p, u);
    }
    assert_int_equal(tu_write_file(path, buf, sizeof buf), 0);
    assert_int_equal(cvr_grid_load_scalar_raw(ctx, g, path, 4, 1, "ramp"), CVR_OK);
    assert_string_equal(cvr_grid_scalar_name(g), "ramp");
    assert_true(cvr_grid_scalar_const(g)[11] == 5.5);
    assert_int_equal(cvr_grid_load_scalar_raw(ctx, g, path, 8, 1, "ramp"), CVR_ERR_MISMATCH);
    assert_int_equal(cvr_grid_load_scalar_raw(ctx, g, path, 3, 1, "ramp"), CVR_ERR_ARG);
    put_be32(buf + 8, 0x7fc00000u);
    assert_int_equal(tu_write_file(path, buf, sizeof buf), 0);
    assert_int_equal(cvr_grid_load_scalar_raw(ctx, g, path, 4, 1, NULL), CVR_ERR_NONFINITE);
    assert_int_equal(cvr_grid_load_scalar_raw(ctx, g, "/nonexistent/raw", 4, 1, NULL), CVR_ERR_IO);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bluntfin),          cmocka_unit_test(test_post),
        cmocka_unit_test(test_combustor),         cmocka_unit_test(test_mismatch),
        cmocka_unit_test(test_overrides_on_real), cmocka_unit_test(test_truncation_real),
        cmocka_unit_test(test_corrupt_headers),   cmocka_unit_test(test_nonfinite_real),
        cmocka_unit_test(test_round_trip),        cmocka_unit_test(test_q_padding_and_markers),
        cmocka_unit_test(test_io_errors),         cmocka_unit_test(test_raw_scalar),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
