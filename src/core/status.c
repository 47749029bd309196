/* status.c — status code names, the error context, and the version string. */
#include "ctx_internal.h"
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const status_names[CVR_STATUS_COUNT] = {
    "CVR_OK",          "CVR_ERR_ARG",      "CVR_ERR_NOMEM",    "CVR_ERR_IO",
    "CVR_ERR_TRUNCATED", "CVR_ERR_FORMAT", "CVR_ERR_DIMS",     "CVR_ERR_NONFINITE",
    "CVR_ERR_MISMATCH", "CVR_ERR_UNSUPPORTED", "CVR_ERR_PARSE", "CVR_ERR_CYCLE",
    "CVR_ERR_DEGENERATE", "CVR_ERR_LIB",   "CVR_ERR_STATE",
};

const char *cvr_status_str(cvr_status s)
{
    if ((int)s < 0 || s >= CVR_STATUS_COUNT) return "CVR_ERR_UNKNOWN";
    return status_names[s];
}

cvr_status cvr_ctx_create(cvr_ctx **out)
{
    if (!out) return CVR_ERR_ARG;
    *out = calloc(1, sizeof **out);
    return *out ? CVR_OK : CVR_ERR_NOMEM;
}

void cvr_ctx_destroy(cvr_ctx *ctx) { free(ctx); }

const char *cvr_ctx_errmsg(const cvr_ctx *ctx) { return ctx ? ctx->msg : ""; }

cvr_status cvr_ctx_last_status(const cvr_ctx *ctx) { return ctx ? ctx->last : CVR_OK; }

void cvr_ctx_clear(cvr_ctx *ctx)
{
    if (!ctx) return;
    ctx->last = CVR_OK;
    ctx->msg[0] = '\0';
}

cvr_status cvr__error(cvr_ctx *ctx, cvr_status code, const char *fmt, ...)
{
    if (ctx) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(ctx->msg, sizeof ctx->msg, fmt, ap);
        va_end(ap);
        ctx->last = code;
    }
    return code;
}

const char *cvr__strerror(int err, char *buf, size_t size)
{
    /* the XSI strerror_r of _POSIX_C_SOURCE 200809L: fills buf, returns 0 on success */
    if (strerror_r(err, buf, size) != 0) snprintf(buf, size, "error %d", err);
    return buf;
}

int cvr__mul_size(size_t a, size_t b, size_t *out)
{
    if (a != 0 && b > SIZE_MAX / a) return 0;
    *out = a * b;
    return 1;
}

int cvr__add_size(size_t a, size_t b, size_t *out)
{
    if (b > SIZE_MAX - a) return 0;
    *out = a + b;
    return 1;
}

unsigned long cvr_version(void)
{
    return CVR_VERSION_NUMBER;
}

const char *cvr_version_string(void)
{
    return CVR_VERSION_STRING;
}
