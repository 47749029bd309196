/* ctx_internal.h — private helpers for reporting errors into a cvr_ctx. */
#ifndef CVR_CTX_INTERNAL_H
#define CVR_CTX_INTERNAL_H
#include "cvr/status.h"
#include <stddef.h>

#define CVR__MSG_MAX 1024
struct cvr_ctx {
    cvr_status last;
    char msg[CVR__MSG_MAX];
};

/* Record `code` with a printf-style message in ctx (ctx may be NULL) and return code. */
#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
cvr_status cvr__error(cvr_ctx *ctx, cvr_status code, const char *fmt, ...);

/* Thread-safe text of an errno value (strerror is not), in buf. */
const char *cvr__strerror(int err, char *buf, size_t size);

/* Overflow-checked size arithmetic: return 0 on overflow, 1 on success. */
int cvr__mul_size(size_t a, size_t b, size_t *out);
int cvr__add_size(size_t a, size_t b, size_t *out);

#endif
