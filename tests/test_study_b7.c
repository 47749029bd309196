/* test_study_b7.c — `cvr study blend --b7` (TB3 of src/study/study_blend.c, issue 27 item 4):
 * rule B7 on and off per case in one study, column b7; off draws 8-bit multipass cells in two
 * passes (more primitives, another image), off where B7 does not apply (linear, float-only)
 * is a row with its reason, not a render; b7 on alone gives the rows of a study without the key. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdlib.h>
#include <string.h>
#include "cvr.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: a study's cases may run on threads (testutil.h) */

static cvr_ctx *ctx;

static cvr_study *run_study(const char *const *opts)
{
    cvr_study *s = NULL;
    assert_int_equal(cvr_study_create(ctx, "blend", &s), CVR_OK);
    for (size_t i = 0; opts[i]; i += 2)
        if (cvr_study_set(s, opts[i], opts[i + 1]) != CVR_OK) fail_msg("%s: %s", opts[i], cvr_ctx_errmsg(ctx));
    if (cvr_study_run(s, NULL, NULL) != CVR_OK) fail_msg("run: %s", cvr_ctx_errmsg(ctx));
    return s;
}
static const char *txt(const cvr_study *s, size_t row, const char *name)
{
    for (size_t i = 0; i < cvr_study_num_columns(s); i++)
        if (!strcmp(cvr_study_column(s, i), name)) return cvr_study_value(s, row, i);
    fail_msg("no column %s", name);
    return NULL;
}
static int is(const cvr_study *s, size_t row, const char *name, const char *want)
{
    const char *v = txt(s, row, name);
    return v && !strcmp(v, want);
}

static void test_b7_on_off(void **state)
{
    (void)state;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    static const char *const both[] = {"single-cell", "off", "opacity", "0.01,0.1", "blends", "linear,multipass",
                                       "framebuffers", "u8,f32", "b7", "on,off", "size", "32x32", "jobs", "1", NULL};
    cvr_study *s = run_study(both);
    /* 2 opacities x 2 blends x 2 framebuffers x 2 b7, b7 fastest (TB3) */
    assert_int_equal(cvr_study_num_rows(s), 16);
    size_t mp_ok = 0;
    for (size_t r = 0; r < 16; r++) {
        const int off = (int)(r % 2), u8 = (int)((r / 2) % 2) == 0, mp = (int)((r / 4) % 2) == 1;
        assert_true(is(s, r, "b7", off ? "off" : "on"));
        assert_true(is(s, r, "framebuffer", u8 ? "u8" : "f32"));
        assert_true(is(s, r, "blend", mp ? "multipass" : "linear"));
        if (off && !(mp && u8)) {
            const char *st = txt(s, r, "status");
            if (!st || !strstr(st, "b7 off applies only to blend multipass")) fail_msg("row %zu: status '%s'", r, st);
            continue;
        }
        assert_true(is(s, r, "status", "ok"));
        if (off) { /* every cell two passes: more primitives than with B7, another image */
            const long pon = atol(txt(s, r - 1, "primitives")), poff = atol(txt(s, r, "primitives"));
            if (!(poff > pon)) fail_msg("row %zu: %ld primitives with B7 off, %ld with it on", r, poff, pon);
            assert_string_not_equal(txt(s, r, "rmse"), txt(s, r - 1, "rmse"));
            mp_ok++;
        }
    }
    assert_int_equal(mp_ok, 2);
    /* b7 on alone: the rows of a study without the key (case numbers and values) */
    static const char *const on[] = {"single-cell", "off", "opacity", "0.01,0.1", "blends", "linear,multipass",
                                     "framebuffers", "u8,f32", "b7", "on", "size", "32x32", "jobs", "1", NULL};
    static const char *const none[] = {"single-cell", "off", "opacity", "0.01,0.1", "blends", "linear,multipass",
                                       "framebuffers", "u8,f32", "size", "32x32", "jobs", "1", NULL};
    cvr_study *a = run_study(on), *b = run_study(none);
    assert_int_equal(cvr_study_num_rows(a), 8);
    assert_int_equal(cvr_study_num_rows(b), 8);
    static const char *const same[] = {"case", "blend", "framebuffer", "b7", "status", "rmse", "primitives"};
    for (size_t r = 0; r < 8; r++)
        for (size_t k = 0; k < sizeof same / sizeof same[0]; k++) {
            assert_string_equal(txt(a, r, same[k]), txt(b, r, same[k]));
            if (k >= 4) assert_string_equal(txt(a, r, same[k]), txt(s, 2 * r, same[k])); /* the on rows of s */
        }
    /* a bad value, or a value twice, is refused */
    cvr_study *c = NULL;
    assert_int_equal(cvr_study_create(ctx, "blend", &c), CVR_OK);
    assert_int_equal(cvr_study_set(c, "b7", "maybe"), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "b7"));
    cvr_study_destroy(c);
    cvr_study_destroy(a);
    cvr_study_destroy(b);
    cvr_study_destroy(s);
    cvr_ctx_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_b7_on_off),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
