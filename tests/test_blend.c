/* test_blend.c — the blend equation of the emulated VGX (src/raster/blend.c, raster_internal.h):
 * both 8-bit product rules exhaustively, all 10 x 10 factor pairs against the stated formula
 * on sampled inputs, the (SA, MSA) case exhaustively over source colour x source alpha x
 * destination, the SWAR fast paths bit-equal to the reference, the float equation. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <string.h>
#include "cvr.h"
#include "raster/raster_internal.h"
#include "support/testutil.h"

static uint64_t rng = 0x243F6A8885A308D3ull;
static uint32_t next(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (uint32_t)(rng >> 16);
}

/* R12 written independently: round(a*b/255) = floor((2ab + 255) / 510), never a tie. */
static unsigned round_prod(unsigned a, unsigned b) { return (2u * a * b + 255u) / 510u; }
/* R13 */
static unsigned trunc_prod(unsigned c, unsigned f) { return (c * (f + 1u)) / 256u; }

static void test_products_exhaustive(void **state)
{
    (void)state;
    for (unsigned a = 0; a < 256; a++)
        for (unsigned b = 0; b < 256; b++) {
            assert_int_equal(cvr__prod8(a, b, CVR_PRODUCT_ROUND), round_prod(a, b));
            assert_int_equal(cvr__prod8(a, b, CVR_PRODUCT_TRUNC), trunc_prod(a, b));
            /* round is within 1/2 of the exact value */
            double ex = a * (double)b / 255.0;
            assert_true(fabs(cvr__prod8(a, b, CVR_PRODUCT_ROUND) - ex) < 0.5);
            /* trunc never exceeds round by more than 0 and lags by at most 1 */
            int d = (int)cvr__prod8(a, b, CVR_PRODUCT_ROUND) - (int)cvr__prod8(a, b, CVR_PRODUCT_TRUNC);
            assert_true(d >= -1 && d <= 1);
        }
    /* the factors zero and one are exact under both rules */
    for (unsigned c = 0; c < 256; c++) {
        assert_int_equal(cvr__prod8(c, 255, CVR_PRODUCT_ROUND), c);
        assert_int_equal(cvr__prod8(c, 255, CVR_PRODUCT_TRUNC), c);
        assert_int_equal(cvr__prod8(c, 0, CVR_PRODUCT_TRUNC), 0);
    }
    assert_int_equal(cvr__prod8(255, 255, CVR_PRODUCT_TRUNC), 255);
    assert_int_equal(cvr__prod8(128, 128, CVR_PRODUCT_ROUND), 64);  /* 64.25 */
    assert_int_equal(cvr__prod8(128, 128, CVR_PRODUCT_TRUNC), 64);  /* 128*129/256 = 64.5 */
    assert_int_equal(cvr__prod8(200, 100, CVR_PRODUCT_ROUND), 78);  /* 78.43 */
    assert_int_equal(cvr__prod8(200, 100, CVR_PRODUCT_TRUNC), 78);  /* 200*101/256 = 78.9 */
    assert_int_equal(cvr__prod8(254, 2, CVR_PRODUCT_ROUND), 2);     /* 1.992 */
    assert_int_equal(cvr__prod8(254, 2, CVR_PRODUCT_TRUNC), 2);     /* 254*3/256 = 2.98 */
    assert_int_equal(cvr__prod8(100, 1, CVR_PRODUCT_TRUNC), 0);     /* 200/256 */
}

/* The stated factor table (R11), written out again. */
static unsigned factor(int f, int c, const uint8_t s[4], const uint8_t d[4])
{
    static const int kind[CVR_BF_COUNT] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9};
    switch (kind[f]) {
    case 0: return 0;
    case 1: return 255;
    case 2: return s[c];
    case 3: return 255 - s[c];
    case 4: return d[c];
    case 5: return 255 - d[c];
    case 6: return s[3];
    case 7: return 255 - s[3];
    case 8: return d[3];
    default: return 255 - d[3];
    }
}

static void check_pair(const uint8_t s[4], const uint8_t d[4], int sf, int df, int rule)
{
    uint8_t out[4];
    unsigned fl = cvr__blend8_ref(s, d, sf, df, rule, out);
    int sat = 0, chg = 0;
    for (int c = 0; c < 4; c++) {
        unsigned fs = factor(sf, c, s, d), fd = factor(df, c, s, d);
        unsigned v = rule == CVR_PRODUCT_ROUND ? round_prod(s[c], fs) + round_prod(d[c], fd)
                                               : trunc_prod(s[c], fs) + trunc_prod(d[c], fd);
        if (v > 255) { v = 255; sat = 1; }
        assert_int_equal(out[c], v);
        double exact = fmin(1.0, (s[c] / 255.0) * (fs / 255.0) + (d[c] / 255.0) * (fd / 255.0));
        if (fabs(exact - d[c] / 255.0) > 1e-12) chg = 1;
    }
    assert_int_equal((fl & CVR__B_SAT) != 0, sat);
    assert_int_equal((fl & CVR__B_EXACTCHG) != 0, chg);
}

static void test_all_factor_pairs(void **state)
{
    (void)state;
    for (int sf = 0; sf < CVR_BF_COUNT; sf++)
        for (int df = 0; df < CVR_BF_COUNT; df++)
            for (int rule = 0; rule < 2; rule++) {
                /* corner values, then random ones */
                static const uint8_t corner[] = {0, 1, 127, 128, 254, 255};
                for (int i = 0; i < 6; i++)
                    for (int k = 0; k < 6; k++) {
                        uint8_t s[4] = {corner[i], corner[k], corner[(i + k) % 6], corner[(i * k) % 6]};
                        uint8_t d[4] = {corner[k], corner[i], corner[(i + 2 * k) % 6], corner[(k + 1) % 6]};
                        check_pair(s, d, sf, df, rule);
                    }
                for (int n = 0; n < 2000; n++) {
                    uint32_t a = next(), b = next();
                    uint8_t s[4] = {(uint8_t)a, (uint8_t)(a >> 8), (uint8_t)(a >> 16), (uint8_t)(a >> 24)};
                    uint8_t d[4] = {(uint8_t)b, (uint8_t)(b >> 8), (uint8_t)(b >> 16), (uint8_t)(b >> 24)};
                    check_pair(s, d, sf, df, rule);
                }
            }
}

/* Exhaustive (SA, MSA): every source value s, source alpha a and destination d, for the
 * reference blend (channel 0) and for the SWAR kernel (all four lanes), both rules. */
static void test_sa_msa_exhaustive(void **state)
{
    (void)state;
    const unsigned thin = (unsigned)tu_thin(); /* T1: every source alpha unless thinned */
    for (int rule = 0; rule < 2; rule++)
        for (unsigned a = 0; a < 256; a += thin)
            for (unsigned s = 0; s < 256; s++) {
                uint8_t sv[4] = {(uint8_t)s, (uint8_t)(255 - s), (uint8_t)(s ^ 0x5A), (uint8_t)a};
                uint64_t s4 = cvr__spread(sv);
                for (unsigned d = 0; d < 256; d++) {
                    uint8_t dv[4] = {(uint8_t)d, (uint8_t)(d ^ 0xC3), (uint8_t)(255 - d), (uint8_t)(d * 7)};
                    unsigned want = rule == CVR_PRODUCT_ROUND ? round_prod(s, a) + round_prod(d, 255 - a)
                                                              : trunc_prod(s, a) + trunc_prod(d, 255 - a);
                    assert_true(want <= 255); /* R14: never saturates */
                    uint8_t ref[4];
                    unsigned fl = cvr__blend8_ref(sv, dv, CVR_BF_SA, CVR_BF_MSA, rule, ref);
                    if (ref[0] != want) fail_msg("ref s=%u a=%u d=%u rule %d: %u != %u", s, a, d, rule, ref[0], want);
                    uint64_t d4 = cvr__spread(dv);
                    uint64_t n4 = cvr__blend_sa_msa(s4, d4, rule);
                    uint8_t fast[4];
                    cvr__unspread(fast, n4);
                    if (memcmp(fast, ref, 4) != 0) fail_msg("fast != ref at s=%u a=%u d=%u rule %d", s, a, d, rule);
                    /* the fast lost rule (R16) equals the reference's */
                    int lost_fast = (n4 == d4) && a != 0 && s4 != d4;
                    int lost_ref = memcmp(ref, dv, 4) == 0 && (fl & CVR__B_EXACTCHG);
                    if (lost_fast != lost_ref) fail_msg("lost rule differs at s=%u a=%u d=%u", s, a, d);
                    assert_int_equal(fl & CVR__B_SAT, 0);
                }
            }
}

static void test_one_one_fast(void **state)
{
    (void)state;
    for (unsigned s = 0; s < 256; s++)
        for (unsigned d = 0; d < 256; d++) {
            uint8_t sv[4] = {(uint8_t)s, (uint8_t)(255 - s), (uint8_t)(s / 2), (uint8_t)(s ^ 0x77)};
            uint8_t dv[4] = {(uint8_t)d, (uint8_t)d, (uint8_t)(255 - d), (uint8_t)(d / 3)};
            for (int rule = 0; rule < 2; rule++) {
                uint8_t ref[4], fast[4];
                unsigned fl = cvr__blend8_ref(sv, dv, CVR_BF_ONE, CVR_BF_ONE, rule, ref);
                int sat;
                cvr__unspread(fast, cvr__blend_one_one(cvr__spread(sv), cvr__spread(dv), &sat));
                assert_memory_equal(fast, ref, 4);
                assert_int_equal(sat, (fl & CVR__B_SAT) != 0);
                /* (ONE, ONE) is exact: never lost */
                assert_false(memcmp(ref, dv, 4) == 0 && (fl & CVR__B_EXACTCHG));
            }
        }
    uint8_t s[4] = {200, 10, 0, 255}, d[4] = {100, 10, 0, 1}, o[4];
    int sat;
    cvr__unspread(o, cvr__blend_one_one(cvr__spread(s), cvr__spread(d), &sat));
    assert_int_equal(o[0], 255);
    assert_int_equal(o[1], 20);
    assert_int_equal(o[2], 0);
    assert_int_equal(o[3], 255);
    assert_int_equal(sat, 1);
}

#if defined(__SSE2__) && defined(__x86_64__)
/* R22: the SSE2 blend and counting primitives against the reference blend, exhaustively over
 * source value x source alpha x destination (channel 0 of pixel 0; pixel 1 and the other
 * channels carry other values), for (SA, MSA) with both rules and for (ONE, ONE). */
static void test_sse2_primitives_exhaustive(void **state)
{
    (void)state;
    static const int kernels[3] = {CVR__K_SA_MSA_ROUND, CVR__K_SA_MSA_TRUNC, CVR__K_ONE_ONE};
    uint64_t counted = 0;
    const unsigned thin = (unsigned)tu_thin(); /* T1: every source alpha unless thinned */
    for (int kk = 0; kk < 3; kk++) {
        const int kernel = kernels[kk];
        const int rule = kernel == CVR__K_SA_MSA_TRUNC ? CVR_PRODUCT_TRUNC : CVR_PRODUCT_ROUND;
        const int sf = kernel == CVR__K_ONE_ONE ? CVR_BF_ONE : CVR_BF_SA;
        const int df = kernel == CVR__K_ONE_ONE ? CVR_BF_ONE : CVR_BF_MSA;
        for (unsigned a = 0; a < 256; a += thin)
            for (unsigned sv0 = 0; sv0 < 256; sv0++)
                for (unsigned d0 = 0; d0 < 256; d0++) {
                    const unsigned a1 = (a * 37u + sv0) & 255u;
                    uint8_t sp[2][4] = {{(uint8_t)sv0, (uint8_t)(255 - sv0), (uint8_t)(d0 ^ 0x5A), (uint8_t)a},
                                        {(uint8_t)(sv0 ^ d0), (uint8_t)d0, (uint8_t)sv0, (uint8_t)a1}};
                    uint8_t dp[2][4] = {{(uint8_t)d0, (uint8_t)(d0 * 7), (uint8_t)(255 - d0), (uint8_t)(d0 ^ a)},
                                        {(uint8_t)(d0 + sv0), (uint8_t)a, (uint8_t)(255 - a), (uint8_t)(sv0 * 3)}};
                    if (d0 & 1) memcpy(dp[1], sp[1], 4); /* s == d: never lost */
                    uint16_t s16[8], d16[8], n16[8];
                    for (int k = 0; k < 8; k++) {
                        s16[k] = sp[k / 4][k % 4];
                        d16[k] = dp[k / 4][k % 4];
                    }
                    __m128i s = _mm_loadu_si128((const __m128i *)(const void *)s16);
                    __m128i d = _mm_loadu_si128((const __m128i *)(const void *)d16);
                    __m128i n = cvr__sse2_blend(s, d, kernel);
                    __m128i c = cvr__sse2_count(s, d, n, kernel);
                    _mm_storeu_si128((__m128i *)(void *)n16, n);
                    int32_t cm[4];
                    _mm_storeu_si128((__m128i *)(void *)cm, c);
                    for (int px = 0; px < 2; px++) {
                        uint8_t ref[4];
                        unsigned fl = cvr__blend8_ref(sp[px], dp[px], sf, df, rule, ref);
                        for (int ch = 0; ch < 4; ch++) {
                            unsigned got = n16[4 * px + ch] > 255 ? 255 : n16[4 * px + ch];
                            if (got != ref[ch])
                                fail_msg("kernel %d a=%u s=%u d=%u px %d ch %d: %u != %u", kernel, a, sv0, d0, px, ch,
                                         got, ref[ch]);
                        }
                        int want = kernel == CVR__K_ONE_ONE ? (fl & CVR__B_SAT) != 0
                                                            : memcmp(ref, dp[px], 4) == 0 && (fl & CVR__B_EXACTCHG);
                        if ((cm[px] != 0) != want) fail_msg("kernel %d count differs at a=%u s=%u d=%u px %d", kernel, a, sv0, d0, px);
                        counted += (uint64_t)want;
                    }
                    if (kernel == CVR__K_ONE_ONE && a > 0) break; /* (ONE, ONE) has no alpha factor */
                }
    }
    assert_true(counted > 100000 / thin);
}
#endif

static void test_lanes_helpers(void **state)
{
    (void)state;
    for (int n = 0; n < 100000; n++) {
        uint32_t a = next();
        unsigned f = next() & 255;
        uint8_t v[4] = {(uint8_t)a, (uint8_t)(a >> 8), (uint8_t)(a >> 16), (uint8_t)(a >> 24)}, back[4];
        uint64_t x = cvr__spread(v);
        cvr__unspread(back, x);
        assert_memory_equal(back, v, 4);
        uint64_t r = cvr__lanes_mul_round(x, f), t = cvr__lanes_mul_trunc(x, f);
        for (int c = 0; c < 4; c++) {
            assert_int_equal((r >> (16 * c)) & 0xFFFF, round_prod(v[c], f));
            assert_int_equal((t >> (16 * c)) & 0xFFFF, trunc_prod(v[c], f));
        }
    }
}

static void test_float_blend(void **state)
{
    (void)state;
    for (int sf = 0; sf < CVR_BF_COUNT; sf++)
        for (int df = 0; df < CVR_BF_COUNT; df++)
            for (int n = 0; n < 200; n++) {
                float s[4], d[4], out[4];
                for (int c = 0; c < 4; c++) {
                    s[c] = (float)(next() % 1001) / 1000.0f;
                    d[c] = (float)(next() % 1001) / 1000.0f;
                }
                int sat = cvr__blendf_ref(s, d, sf, df, out);
                int want_sat = 0;
                for (int c = 0; c < 4; c++) {
                    float fs, fd;
                    float tab_s[CVR_BF_COUNT] = {0, 1, s[c], 1 - s[c], d[c], 1 - d[c], s[3], 1 - s[3], d[3], 1 - d[3]};
                    fs = tab_s[sf];
                    fd = tab_s[df];
                    float a = s[c] * fs, b = d[c] * fd;
                    float v = a + b;
                    if (v > 1.0f) { v = 1.0f; want_sat = 1; }
                    assert_true(out[c] == v);
                    assert_true(out[c] >= 0.0f && out[c] <= 1.0f);
                }
                assert_int_equal(sat, want_sat);
            }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_products_exhaustive), cmocka_unit_test(test_all_factor_pairs),
        cmocka_unit_test(test_sa_msa_exhaustive),   cmocka_unit_test(test_one_one_fast),
        cmocka_unit_test(test_lanes_helpers),       cmocka_unit_test(test_float_blend),
#if defined(__SSE2__) && defined(__x86_64__)
        cmocka_unit_test(test_sse2_primitives_exhaustive),
#endif
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
