/** @file cvr/status.h
 * @brief Status codes and the error context shared by the whole library.
 * @code{.unparsed}
 * cvr/status.h — status codes and the error context shared by the whole library.
 * Every fallible cvr function returns a cvr_status (CVR_OK = 0) and, when given a
 * context, leaves a human-readable message in it (file, offset, what was expected).
 * The library never prints, exits or aborts.
 * @endcode */
#ifndef CVR_STATUS_H
#define CVR_STATUS_H
#include "version.h"

#ifdef __cplusplus
extern "C" {
#endif

/** What a fallible call returns: CVR_OK (0) or the kind of failure; cvr_ctx_errmsg() says more. */
typedef enum cvr_status {
    CVR_OK = 0,          /**< success */
    CVR_ERR_ARG,         /**< bad argument or option value */
    CVR_ERR_NOMEM,       /**< allocation failed */
    CVR_ERR_IO,          /**< a file could not be opened, read or written */
    CVR_ERR_TRUNCATED,   /**< a file ends before the data its header promises */
    CVR_ERR_FORMAT,      /**< a header or layout is not recognised, or is corrupt */
    CVR_ERR_DIMS,        /**< zero, negative, absurd or overflowing dimensions */
    CVR_ERR_NONFINITE,   /**< NaN or infinity where finite numbers are required */
    CVR_ERR_MISMATCH,    /**< two inputs that must agree do not (Q vs XYZ, image sizes) */
    CVR_ERR_UNSUPPORTED, /**< valid input that this version does not handle */
    CVR_ERR_PARSE,       /**< malformed text input; the message names the line */
    CVR_ERR_CYCLE,       /**< a cycle in the visibility order */
    CVR_ERR_DEGENERATE,  /**< geometry outside the assumptions a method needs */
    CVR_ERR_LIB,         /**< an error reported by libpng or OpenEXR */
    CVR_ERR_STATE,       /**< the handle is unusable after an earlier failure */
    CVR_ERR_LIMIT,       /**< a resource limit of the context exceeded (cvr/limits.h) */
    CVR_STATUS_COUNT     /**< the number of codes (not a status) */
} cvr_status;

/** Name of a status code ("CVR_ERR_TRUNCATED"); never NULL. */
const char *cvr_status_str(cvr_status s);

/** Error context: owns the last error message. One per thread of use. */
typedef struct cvr_ctx cvr_ctx;

/** A new context with no message and the default limits (cvr/limits.h) into *out; CVR_ERR_NOMEM
 * when it cannot be allocated (then *out is NULL), CVR_ERR_ARG for a NULL out. */
cvr_status cvr_ctx_create(cvr_ctx **out);
/** Free a context; accepts NULL. */
void cvr_ctx_destroy(cvr_ctx *ctx);             /* accepts NULL */
/** Last message ("" when none); valid until the next call that uses ctx. */
const char *cvr_ctx_errmsg(const cvr_ctx *ctx);
/** The status of the last failure recorded in ctx (CVR_OK when none, or after cvr_ctx_clear). */
cvr_status cvr_ctx_last_status(const cvr_ctx *ctx);
/** Forget the last message and status (the limits stay). */
void cvr_ctx_clear(cvr_ctx *ctx);

/** Remove the temporary files of the writes in progress on ctx, for a program's SIGINT/SIGTERM
 * handler. Every file the library writes (images, heatmaps, grids, transfer functions) goes to a
 * temporary file in the destination's folder and is renamed over the final name only when it is
 * complete and on the disk, so an existing file is never left damaged; this call removes those
 * temporaries, leaving the destinations as they were before the write began.
 *
 * Async-signal-safe: it only reads the context and calls unlink(). The rule for callers: keep
 * the contexts in use where the handler can reach them (e.g. a static array of the program), take
 * a context out of it before cvr_ctx_destroy, and after this call do not use ctx again — end the
 * process (_exit, or re-raise the signal with its default action). Accepts NULL. */
void cvr_ctx_abandon_writes(cvr_ctx *ctx);

#ifdef __cplusplus
}
#endif
#endif
