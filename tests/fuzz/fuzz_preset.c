/* fuzz_preset.c — libFuzzer harness: cvr_tf_parse_preset (cvr/transfer.h) of ParaView
 * colour-map preset JSON (src/view/tf_paraview.c, rules PV1-PV7), then cvr_tf_export_paraview
 * of what was read and the export read back (tf_paraview_write.c, PW1-PW4).
 * Input: byte 0 picks the preset name asked for (bit 0: "a", else the file's only preset), the
 * rest is the JSON text (not NUL-terminated: the length is passed). Contract: see harness.h; on
 * success at least one point, sorted, finite, colours in [0, 1], opacity in [0, 20 ln 2] (PV5's
 * cap), cvr_tf_eval within the points' colours and opacities; the export parses back (as the only
 * preset and by its name) to the same function over [0, 1] (colour within 1e-9, opacity
 * 1 - exp(-tau) within 1/1024) and a second export gives the same bytes. */
#include "harness.h"

#define FZ_TAU_MAX 13.862943611198907 /* 20 ln 2 */

static void fz_preset_points(const cvr_tf *tf)
{
    size_t n = cvr_tf_num_points(tf);
    const cvr_tf_point *p = cvr_tf_points_abs(tf);
    FZ_CHECK(n >= 1 && p != NULL, "no points");
    for (size_t i = 0; i < n; i++) {
        FZ_CHECK(isfinite(p[i].s), "point scalar not finite");
        if (i) FZ_CHECK(p[i - 1].s <= p[i].s, "points not sorted");
        FZ_CHECK(p[i].r >= 0 && p[i].r <= 1 && p[i].g >= 0 && p[i].g <= 1 && p[i].b >= 0 && p[i].b <= 1,
                 "point colour outside [0, 1]");
        FZ_CHECK(p[i].opacity >= 0 && p[i].opacity <= FZ_TAU_MAX * (1 + 1e-12), "opacity outside [0, 20 ln 2]");
    }
    double nan[3];
    if (cvr_tf_nan_color(tf, nan))
        for (int c = 0; c < 3; c++) FZ_CHECK(nan[c] >= 0 && nan[c] <= 1, "NanColor outside [0, 1]");
}

int cvr_fuzz_preset(const uint8_t *data, size_t size)
{
    if (size == 0) return 0;
    const char *name = (data[0] & 1) ? "a" : NULL;
    const char *text = (const char *)data + 1;
    size_t len = size - 1;
    cvr_ctx *ctx = fz_ctx();
    cvr_tf *tf = (cvr_tf *)ctx; /* not NULL: the call must set it */
    cvr_status st = cvr_tf_parse_preset(ctx, text, len, "fuzz.json", name, &tf);
    if (!fz_status(ctx, st, "cvr_tf_parse_preset")) {
        FZ_CHECK(tf == NULL, "cvr_tf_parse_preset failed but left a function");
        cvr_ctx_destroy(ctx);
        return 0;
    }
    FZ_CHECK(tf != NULL, "cvr_tf_parse_preset succeeded without a function");
    fz_preset_points(tf);
    char *j1 = NULL, *j2 = NULL;
    size_t l1 = 0, l2 = 0;
    cvr_tf *back = NULL, *again = NULL;
    st = cvr_tf_export_paraview(ctx, tf, "cvr \"fuzz\"", &j1, &l1);
    if (fz_status(ctx, st, "cvr_tf_export_paraview")) {
        FZ_CHECK(j1 && strlen(j1) == l1, "export text and length");
        st = cvr_tf_parse_preset(ctx, j1, l1, "export.json", NULL, &back);
        FZ_CHECK(st == CVR_OK, "the export does not read back");
        fz_preset_points(back);
        FZ_CHECK(cvr_tf_is_normalized(back) == cvr_tf_is_normalized(tf), "normalized flag lost");
        const cvr_tf_point *p = cvr_tf_points_abs(tf);
        size_t n = cvr_tf_num_points(tf);
        double lo = cvr_tf_is_normalized(tf) ? 0.0 : p[0].s, hi = cvr_tf_is_normalized(tf) ? 1.0 : p[n - 1].s;
        for (int k = 0; k <= 64; k++) {
            double s = lo + (hi - lo) * (k / 64.0), a[4], b[4];
            if (!isfinite(s)) s = k < 32 ? lo : hi;
            cvr_tf_eval(tf, s, a);
            cvr_tf_eval(back, s, b);
            for (int c = 0; c < 3; c++) FZ_CHECK(fabs(a[c] - b[c]) <= 1e-9, "exported colour differs");
            FZ_CHECK(fabs(expm1(-a[3]) - expm1(-b[3])) <= 1.0 / 1024, "exported opacity differs");
        }
        st = cvr_tf_export_paraview(ctx, back, "cvr \"fuzz\"", &j2, &l2);
        FZ_CHECK(st == CVR_OK, "the second export failed");
        FZ_CHECK(l1 == l2 && !memcmp(j1, j2, l1), "a second export gives other bytes");
        st = cvr_tf_parse_preset(ctx, j1, l1, "export.json", "cvr \"fuzz\"", &again);
        FZ_CHECK(st == CVR_OK && cvr_tf_num_points(again) == cvr_tf_num_points(back), "the export by name");
    } else {
        FZ_CHECK(j1 == NULL, "cvr_tf_export_paraview failed but left text");
    }
    free(j1);
    free(j2);
    cvr_tf_destroy(again);
    cvr_tf_destroy(back);
    cvr_tf_destroy(tf);
    cvr_ctx_destroy(ctx);
    return 0;
}

#ifndef CVR_FUZZ_NO_MAIN
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) { return cvr_fuzz_preset(data, size); }
#endif
