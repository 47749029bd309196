/* ctx_internal.h — private helpers for reporting errors into a cvr_ctx. */
#ifndef CVR_CTX_INTERNAL_H
#define CVR_CTX_INTERNAL_H
#include "cvr/status.h"
#include "cvr/limits.h"
#include <locale.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

#define CVR__MSG_MAX 1024
/* W2 (file_write.c): the temporary files a context's writers have open, so that a signal
 * handler can remove them (cvr_ctx_abandon_writes). A slot's path is complete before `live` is
 * set and `live` is cleared before the path changes; the handler reads only slots that are live. */
#define CVR__TMP_SLOTS 8
#define CVR__TMP_PATH 4096
typedef struct cvr__tmp_slot {
    atomic_int live;
    char path[CVR__TMP_PATH];
} cvr__tmp_slot;
struct cvr_ctx {
    cvr_status last;
    char msg[CVR__MSG_MAX];
    cvr_limits limits; /* never 0: cvr_ctx_create and cvr_ctx_set_limits fill the defaults */
    unsigned tmp_counter;            /* W1: the next temporary name's number */
    cvr__tmp_slot tmp[CVR__TMP_SLOTS];
};

/* The limits of cvr/limits.h by field. */
typedef enum cvr__limit_id {
    CVR__LIM_PIXELS,
    CVR__LIM_POINTS,
    CVR__LIM_FILE_BYTES,
    CVR__LIM_PRIMITIVES,
    CVR__LIM_VIEW_BYTES
} cvr__limit_id;
/* CVR_OK when `asked` is within ctx's limit `id` (a NULL ctx has the defaults); else
 * CVR_ERR_LIMIT with the message "WHERE: limit max_NAME: ASKED asked, ALLOWED allowed
 * (cvr_ctx_set_limits)". `where` names the file or call (e.g. "blunt.xyz" or "framebuffer"). */
cvr_status cvr__limit(cvr_ctx *ctx, cvr__limit_id id, uint64_t asked, const char *where);
/* max_file_bytes for the open file descriptor fd of `path`, before it is read: the size of a
 * regular file (fstat) against the limit. Other files (pipes, devices) pass here; their readers
 * count the bytes as they come (cvr__limit with the count so far). */
cvr_status cvr__limit_fd(cvr_ctx *ctx, int fd, const char *path);

/* The whole of file `path` in a malloc'd buffer (*data, *len; a NUL follows the data), regular
 * file or pipe, within ctx's max_file_bytes (file_read.c). format_max > 0: a file larger than
 * that is CVR_ERR_FORMAT "PATH: larger than N MiB, not FORMAT_WHAT". Errors: CVR_ERR_IO ("PATH:
 * cannot open: ...", "PATH: read error"), CVR_ERR_NOMEM, CVR_ERR_LIMIT; then *data is NULL. */
cvr_status cvr__read_file(cvr_ctx *ctx, const char *path, size_t format_max, const char *format_what,
                          unsigned char **data, size_t *len);
/* C1 (locale_c.c): the calling thread in the "C" locale between enter and leave, so strtod and
 * printf read and write '.' whatever the host's LC_NUMERIC. Pair every enter with a leave. */
typedef struct cvr__c_locale {
    locale_t c, old;
} cvr__c_locale;
void cvr__c_locale_enter(cvr__c_locale *l);
void cvr__c_locale_leave(cvr__c_locale *l);

/* a * b saturated at UINT64_MAX, for the `asked` of a limit */
uint64_t cvr__mul_sat(uint64_t a, uint64_t b);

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
