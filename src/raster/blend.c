/* blend.c — the IRIS GL blendfunction of the emulated VGX (paper §2: polygons composited by the
 * hardware blender into 8-bit RGBA): reference 8-bit and float blend equations, the two
 * 8-bit product rules, and the exact-change test behind the "lost" precision counter.
 * Omits: logic ops, blend equations other than add, alpha test. Fast SWAR paths live in
 * raster_internal.h and are proven bit-equal to these in tests/test_blend.c. */
#include "raster_internal.h"

/* R11: the blend equation, per channel c of RGBA (alpha included):
 *   out_c = min(255, P(s_c, F_src,c) + P(d_c, F_dst,c))
 * with 8-bit factor values F: ZERO 0, ONE 255, SC s_c, MSC 255-s_c, DC d_c, MDC 255-d_c,
 * SA s_a, MSA 255-s_a, DA d_a, MDA 255-d_a; P is the product rule (R12/R13).
 * R14: (SA, MSA) never saturates: P(s,a) + P(d,255-a) <= 255 since the exact sum
 * (s*a + d*(255-a))/255 <= 255 and each rounding error is < 1/2 (ROUND), or each term is
 * floored (TRUNC, (s*(a+1) + d*(256-a))/256 <= 255*257/256 < 256). */
static unsigned factor8(int f, int c, const uint8_t s[4], const uint8_t d[4])
{
    switch (f) {
    case CVR_BF_ZERO: return 0;
    case CVR_BF_ONE: return 255;
    case CVR_BF_SC: return s[c];
    case CVR_BF_MSC: return 255u - s[c];
    case CVR_BF_DC: return d[c];
    case CVR_BF_MDC: return 255u - d[c];
    case CVR_BF_SA: return s[3];
    case CVR_BF_MSA: return 255u - s[3];
    case CVR_BF_DA: return d[3];
    case CVR_BF_MDA: return 255u - d[3];
    default: return 0;
    }
}

unsigned cvr__blend8_ref(const uint8_t s[4], const uint8_t d[4], int sf, int df, int rule, uint8_t out[4])
{
    unsigned flags = 0;
    uint8_t res[4];
    for (int c = 0; c < 4; c++) {
        unsigned fs = factor8(sf, c, s, d), fd = factor8(df, c, s, d);
        unsigned v = cvr__prod8(s[c], fs, rule) + cvr__prod8(d[c], fd, rule);
        if (v > 255u) { v = 255u; flags |= CVR__B_SAT; }
        res[c] = (uint8_t)v;
        /* R16: the exact real-valued result min(1, (s*fs + d*fd)/255^2) differs from d/255
         * iff min(65025, s*fs + d*fd) != 255*d (all integers). */
        unsigned ex = (unsigned)s[c] * fs + (unsigned)d[c] * fd;
        if (ex > 65025u) ex = 65025u;
        if (ex != 255u * d[c]) flags |= CVR__B_EXACTCHG;
    }
    for (int c = 0; c < 4; c++) out[c] = res[c];
    return flags;
}

static float factorf(int f, int c, const float s[4], const float d[4])
{
    switch (f) {
    case CVR_BF_ZERO: return 0.0f;
    case CVR_BF_ONE: return 1.0f;
    case CVR_BF_SC: return s[c];
    case CVR_BF_MSC: return 1.0f - s[c];
    case CVR_BF_DC: return d[c];
    case CVR_BF_MDC: return 1.0f - d[c];
    case CVR_BF_SA: return s[3];
    case CVR_BF_MSA: return 1.0f - s[3];
    case CVR_BF_DA: return d[3];
    case CVR_BF_MDA: return 1.0f - d[3];
    default: return 0.0f;
    }
}

/* R15: float buffer: out_c = clamp(s_c*Fs + d_c*Fd, 0, 1), each product and the sum rounded
 * to float (no contraction). */
int cvr__blendf_ref(const float s[4], const float d[4], int sf, int df, float out[4])
{
    int sat = 0;
    float res[4];
    for (int c = 0; c < 4; c++) {
        float a = s[c] * factorf(sf, c, s, d);
        float b = d[c] * factorf(df, c, s, d);
        float v = a + b;
        if (v > 1.0f) { v = 1.0f; sat = 1; }
        if (!(v >= 0.0f)) v = 0.0f;
        res[c] = v;
    }
    for (int c = 0; c < 4; c++) out[c] = res[c];
    return sat;
}
