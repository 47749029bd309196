/* file_write.h — the one safe way the library writes a file (file_write.c): a temporary file
 * beside the destination, fsync, then rename over the final name. Every writer of every stage
 * (images, heatmaps, PLOT3D, VTK, transfer functions) goes through it. */
#ifndef CVR_FILE_WRITE_H
#define CVR_FILE_WRITE_H
#include "ctx_internal.h"
#include <stdio.h>

/* An output file being written. Write with cvr__wfile_put (or to f, then call
 * cvr__wfile_note on a failure); finish with cvr__wfile_close then cvr__wfile_commit, or give up
 * with cvr__wfile_abort. Every path out of the writer must end in commit or abort. */
typedef struct cvr__wfile {
    FILE *f;          /* the temporary (or, for a device or pipe, the destination itself) */
    const char *path; /* the destination as the caller named it (messages) */
    char *target;     /* what rename replaces: path, or the file a symbolic link names */
    char *tmp;        /* the temporary's path; NULL for a direct write (device, pipe) */
    int slot;         /* the ctx's temporary slot (W2), -1 when none */
    int err;          /* errno of the first failed write (0: none) */
} cvr__wfile;

/* Open a temporary for `path` (W1). CVR_ERR_IO "PATH: cannot open for writing: ERRNO TEXT",
 * CVR_ERR_NOMEM; then nothing is left open and w->f is NULL. */
cvr_status cvr__wfile_open(cvr_ctx *ctx, const char *path, cvr__wfile *w);
/* fwrite n bytes; a failure is remembered (w->err) and makes close fail. 0 ok, -1 failed. */
int cvr__wfile_put(cvr__wfile *w, const void *data, size_t n);
/* Remember a failure of a write the caller made to w->f itself (errno, or EIO when 0). */
void cvr__wfile_note(cvr__wfile *w);
/* Flush, fsync and close the temporary (W3). On any failure (a remembered one included) the
 * temporary is removed: CVR_ERR_IO "PATH: write failed: ERRNO TEXT (PATH left unchanged)". */
cvr_status cvr__wfile_close(cvr_ctx *ctx, cvr__wfile *w);
/* Rename the closed temporary over the destination (W4); on failure it is removed:
 * CVR_ERR_IO "PATH: cannot replace the file: ERRNO TEXT". */
cvr_status cvr__wfile_commit(cvr_ctx *ctx, cvr__wfile *w);
/* Close (if open) and remove the temporary; the destination is untouched. Accepts a w that
 * failed to open or was already committed. */
void cvr__wfile_abort(cvr_ctx *ctx, cvr__wfile *w);

/* The whole of data[len] as file `path`: open, put, close, commit. */
cvr_status cvr__write_file(cvr_ctx *ctx, const char *path, const void *data, size_t len);
#endif
