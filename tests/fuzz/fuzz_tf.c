/* fuzz_tf.c — libFuzzer harness: cvr_tf_parse (cvr/transfer.h) of transfer-function text.
 * Input: the text (a NUL is added; an embedded NUL ends it). Contract: see harness.h; on success
 * at least one point, the points sorted by scalar, finite, colours in [0, 1], opacity >= 0, and
 * cvr_tf_eval gives colours in [0, 1] and an opacity between the points' least and greatest,
 * for normalized functions bound to several ranges (reversed and empty ones included). */
#include "harness.h"

static void fz_tf_check(const cvr_tf *tf, double omin, double omax)
{
    size_t n = cvr_tf_num_points(tf);
    const cvr_tf_point *p = cvr_tf_points_abs(tf);
    FZ_CHECK(n >= 1 && p != NULL, "points");
    /* T2b: a normalized s far outside [0, 1] stays finite and ordered on any range */
    for (size_t i = 0; i < n; i++) {
        FZ_CHECK(isfinite(p[i].s), "point scalar not finite");
        if (i) FZ_CHECK(p[i - 1].s <= p[i].s, "points not sorted by scalar");
    }
    const double probe[] = {-1e300, -1.0, 0.0, 0.25, 0.5, 1.0, 2.0, 1e300, p[0].s, p[n - 1].s,
                            (p[0].s + p[n - 1].s) / 2};
    for (size_t k = 0; k < sizeof probe / sizeof probe[0]; k++) {
        double rgba[4];
        cvr_tf_eval(tf, probe[k], rgba);
        for (int c = 0; c < 3; c++) FZ_CHECK(rgba[c] >= 0.0 && rgba[c] <= 1.0, "cvr_tf_eval colour outside [0, 1]");
        /* linear between points: within their least and greatest opacity, up to the rounding of the
         * interpolation (a few ulps when a segment spans ~1e306) */
        double tol = 1e-12 * (omax + 1.0);
        FZ_CHECK(rgba[3] >= omin - tol && rgba[3] <= omax + tol, "cvr_tf_eval opacity outside the points' range");
    }
}

int cvr_fuzz_tf(const uint8_t *data, size_t size)
{
    char *text = fz_text(data, size);
    cvr_ctx *ctx = fz_ctx();
    cvr_tf *tf = (cvr_tf *)text; /* not NULL: the call must set it */
    cvr_status st = cvr_tf_parse(ctx, text, "fuzz.tf", &tf);
    if (!fz_status(ctx, st, "cvr_tf_parse")) {
        FZ_CHECK(tf == NULL, "cvr_tf_parse failed but left a function");
    } else {
        FZ_CHECK(tf != NULL, "cvr_tf_parse succeeded without a function");
        size_t n = cvr_tf_num_points(tf);
        const cvr_tf_point *p = cvr_tf_points_abs(tf);
        FZ_CHECK(n >= 1 && p != NULL, "no points");
        double omin = INFINITY, omax = -INFINITY;
        for (size_t i = 0; i < n; i++) {
            FZ_CHECK(isfinite(p[i].r) && isfinite(p[i].g) && isfinite(p[i].b) && isfinite(p[i].opacity), "finite");
            FZ_CHECK(p[i].r >= 0 && p[i].r <= 1 && p[i].g >= 0 && p[i].g <= 1 && p[i].b >= 0 && p[i].b <= 1,
                     "point colour outside [0, 1]");
            FZ_CHECK(p[i].opacity >= 0, "negative opacity");
            if (p[i].opacity < omin) omin = p[i].opacity;
            if (p[i].opacity > omax) omax = p[i].opacity;
        }
        static const double range[][2] = {{0.0, 1.0}, {-3.0, 7.0}, {5.0, 5.0}, {2.0, -1.0}, {-1e6, 1e6}};
        for (size_t r = 0; r < sizeof range / sizeof range[0]; r++) {
            cvr_tf_set_range(tf, range[r][0], range[r][1]);
            fz_tf_check(tf, omin, omax);
            if (!cvr_tf_is_normalized(tf)) break;
        }
        cvr_tf_destroy(tf);
    }
    cvr_ctx_destroy(ctx);
    free(text);
    return 0;
}

#ifndef CVR_FUZZ_NO_MAIN
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) { return cvr_fuzz_tf(data, size); }
#endif
