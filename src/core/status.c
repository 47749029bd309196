/* status.c — status code names, the error context, and the version string. */
#include "ctx_internal.h"
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static const char *const status_names[CVR_STATUS_COUNT] = {
    "CVR_OK",          "CVR_ERR_ARG",      "CVR_ERR_NOMEM",    "CVR_ERR_IO",
    "CVR_ERR_TRUNCATED", "CVR_ERR_FORMAT", "CVR_ERR_DIMS",     "CVR_ERR_NONFINITE",
    "CVR_ERR_MISMATCH", "CVR_ERR_UNSUPPORTED", "CVR_ERR_PARSE", "CVR_ERR_CYCLE",
    "CVR_ERR_DEGENERATE", "CVR_ERR_LIB",   "CVR_ERR_STATE",    "CVR_ERR_LIMIT",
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
    if (!*out) return CVR_ERR_NOMEM;
    cvr_limits d = CVR_LIMITS_INIT;
    (*out)->limits = d;
    for (int i = 0; i < CVR__TMP_SLOTS; i++) atomic_init(&(*out)->tmp[i].live, 0);
    return CVR_OK;
}

/* ---- limits (cvr/limits.h) ---- */

static uint64_t or_default(uint64_t v, uint64_t d) { return v ? v : d; }

cvr_status cvr_ctx_set_limits(cvr_ctx *ctx, const cvr_limits *limits)
{
    if (!ctx || !limits) return cvr__error(ctx, CVR_ERR_ARG, "limits: NULL context or limits");
    ctx->limits.max_pixels = or_default(limits->max_pixels, CVR_LIMIT_DEFAULT_PIXELS);
    ctx->limits.max_points = or_default(limits->max_points, CVR_LIMIT_DEFAULT_POINTS);
    ctx->limits.max_file_bytes = or_default(limits->max_file_bytes, CVR_LIMIT_DEFAULT_FILE_BYTES);
    ctx->limits.max_primitives = or_default(limits->max_primitives, CVR_LIMIT_DEFAULT_PRIMITIVES);
    ctx->limits.max_view_bytes = or_default(limits->max_view_bytes, CVR_LIMIT_DEFAULT_VIEW_BYTES);
    return CVR_OK;
}

void cvr_ctx_get_limits(const cvr_ctx *ctx, cvr_limits *out)
{
    if (!out) return;
    if (ctx) {
        *out = ctx->limits;
    } else {
        cvr_limits d = CVR_LIMITS_INIT;
        *out = d;
    }
}

cvr_status cvr__limit(cvr_ctx *ctx, cvr__limit_id id, uint64_t asked, const char *where)
{
    static const char *const names[] = {"max_pixels", "max_points", "max_file_bytes", "max_primitives",
                                        "max_view_bytes"};
    cvr_limits l;
    cvr_ctx_get_limits(ctx, &l);
    const uint64_t allowed[] = {l.max_pixels, l.max_points, l.max_file_bytes, l.max_primitives, l.max_view_bytes};
    if (asked <= allowed[id]) return CVR_OK;
    return cvr__error(ctx, CVR_ERR_LIMIT, "%s: limit %s: %llu asked, %llu allowed (cvr_ctx_set_limits)",
                      where ? where : "cvr", names[id], (unsigned long long)asked, (unsigned long long)allowed[id]);
}

cvr_status cvr__limit_fd(cvr_ctx *ctx, int fd, const char *path)
{
    struct stat sb;
    if (fd < 0 || fstat(fd, &sb) != 0 || !S_ISREG(sb.st_mode) || sb.st_size < 0) return CVR_OK;
    return cvr__limit(ctx, CVR__LIM_FILE_BYTES, (uint64_t)sb.st_size, path);
}

uint64_t cvr__mul_sat(uint64_t a, uint64_t b)
{
    if (a != 0 && b > UINT64_MAX / a) return UINT64_MAX;
    return a * b;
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
        cvr__c_locale cl; /* C1: numbers in messages with '.', whatever the host's locale */
        cvr__c_locale_enter(&cl);
        va_start(ap, fmt);
        vsnprintf(ctx->msg, sizeof ctx->msg, fmt, ap);
        va_end(ap);
        cvr__c_locale_leave(&cl);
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
