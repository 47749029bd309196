/* test_status.c — status names and the error context. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <string.h>
#include "cvr.h"
#include "core/ctx_internal.h"

static void test_names(void **state)
{
    (void)state;
    assert_string_equal(cvr_status_str(CVR_OK), "CVR_OK");
    assert_string_equal(cvr_status_str(CVR_ERR_TRUNCATED), "CVR_ERR_TRUNCATED");
    assert_string_equal(cvr_status_str(CVR_ERR_STATE), "CVR_ERR_STATE");
    assert_string_equal(cvr_status_str(CVR_ERR_LIMIT), "CVR_ERR_LIMIT");
    assert_int_equal(CVR_ERR_LIMIT, CVR_ERR_STATE + 1);
    assert_int_equal(CVR_STATUS_COUNT, CVR_ERR_LIMIT + 1);
    assert_string_equal(cvr_status_str((cvr_status)999), "CVR_ERR_UNKNOWN");
    for (int s = 0; s < CVR_STATUS_COUNT; s++) assert_non_null(strstr(cvr_status_str((cvr_status)s), "CVR_"));
}

static void test_ctx_message(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_string_equal(cvr_ctx_errmsg(ctx), "");
    assert_int_equal(cvr__error(ctx, CVR_ERR_IO, "%s: cannot open", "a.bin"), CVR_ERR_IO);
    assert_string_equal(cvr_ctx_errmsg(ctx), "a.bin: cannot open");
    assert_int_equal(cvr_ctx_last_status(ctx), CVR_ERR_IO);
    cvr_ctx_clear(ctx);
    assert_string_equal(cvr_ctx_errmsg(ctx), "");
    /* NULL context: code still returned, nothing written */
    assert_int_equal(cvr__error(NULL, CVR_ERR_ARG, "x"), CVR_ERR_ARG);
    assert_string_equal(cvr_ctx_errmsg(NULL), "");
    cvr_ctx_destroy(ctx);
    cvr_ctx_destroy(NULL);
    assert_int_equal(cvr_ctx_create(NULL), CVR_ERR_ARG);
}

static void test_size_overflow(void **state)
{
    (void)state;
    size_t r;
    assert_int_equal(cvr__mul_size(SIZE_MAX / 2 + 1, 2, &r), 0);
    assert_int_equal(cvr__mul_size(1000, 1000, &r), 1);
    assert_int_equal(r, 1000000);
    assert_int_equal(cvr__add_size(SIZE_MAX, 1, &r), 0);
}

static void test_version(void **state)
{
    (void)state;
    char want[32];
    /* the string macro, the numbers and the run-time answers all say the same */
    snprintf(want, sizeof want, "%d.%d.%d", CVR_VERSION_MAJOR, CVR_VERSION_MINOR, CVR_VERSION_PATCH);
    assert_string_equal(CVR_VERSION_STRING, want);
    assert_string_equal(cvr_version_string(), want);
    assert_int_equal(cvr_version(), (unsigned long)CVR_VERSION_NUMBER);
    assert_int_equal(cvr_version(), CVR_VERSION_MAJOR * 10000ul + CVR_VERSION_MINOR * 100ul + CVR_VERSION_PATCH);
    /* the Makefile reads the soname and the .pc version from version.h: keep its shape */
    FILE *f = fopen("include/cvr/version.h", "r");
    assert_non_null(f);
    char line[256];
    int seen = 0;
    while (fgets(line, sizeof line, f)) {
        int v;
        if (sscanf(line, "#define CVR_VERSION_MAJOR %d", &v) == 1 && v == CVR_VERSION_MAJOR) seen |= 1;
        if (sscanf(line, "#define CVR_VERSION_MINOR %d", &v) == 1 && v == CVR_VERSION_MINOR) seen |= 2;
        if (sscanf(line, "#define CVR_VERSION_PATCH %d", &v) == 1 && v == CVR_VERSION_PATCH) seen |= 4;
    }
    fclose(f);
    assert_int_equal(seen, 7);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_names),
        cmocka_unit_test(test_ctx_message),
        cmocka_unit_test(test_size_overflow),
        cmocka_unit_test(test_version),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
