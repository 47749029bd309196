/* file_read.c — reading a whole file into memory for the readers of every stage (images,
 * raster scenes, transfer functions): regular files and pipes alike, the context's
 * max_file_bytes checked before reading (a regular file's size) and while reading (a pipe's
 * bytes as they come), an optional format cap of the caller's, and a NUL after the data so that
 * text readers can use the buffer as a string. PLOT3D reads its own way (it needs the size first). */
#include "ctx_internal.h"
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>

cvr_status cvr__read_file(cvr_ctx *ctx, const char *path, size_t format_max, const char *format_what,
                          unsigned char **data, size_t *len)
{
    *data = NULL;
    *len = 0;
    FILE *f = fopen(path, "rb");
    if (!f) return cvr__error(ctx, CVR_ERR_IO, "%s: cannot open: %s", path, cvr__strerror(errno, (char[128]){0}, 128));
    cvr_status s = cvr__limit_fd(ctx, fileno(f), path);
    size_t cap = 1 << 16, n = 0;
    unsigned char *buf = s == CVR_OK ? malloc(cap) : NULL;
    if (s == CVR_OK && !buf) s = cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory reading the file", path);
    while (s == CVR_OK) {
        if (n + 1 >= cap) {
            unsigned char *nb = cap < ((size_t)1 << 40) ? realloc(buf, cap * 2) : NULL;
            if (!nb) {
                s = cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory reading the file", path);
                break;
            }
            buf = nb;
            cap *= 2;
        }
        size_t got = fread(buf + n, 1, cap - 1 - n, f);
        n += got;
        if (got == 0) {
            if (ferror(f)) s = cvr__error(ctx, CVR_ERR_IO, "%s: read error", path);
            break;
        }
        /* a pipe has no size to check first: its bytes are counted as they come */
        s = cvr__limit(ctx, CVR__LIM_FILE_BYTES, (uint64_t)n, path);
        if (s == CVR_OK && format_max && n > format_max)
            s = cvr__error(ctx, CVR_ERR_FORMAT, "%s: larger than %zu MiB, not %s", path, format_max >> 20,
                           format_what ? format_what : "a file this reader takes");
    }
    fclose(f);
    if (s != CVR_OK) {
        free(buf);
        return s;
    }
    buf[n] = '\0';
    *data = buf;
    *len = n;
    return CVR_OK;
}
