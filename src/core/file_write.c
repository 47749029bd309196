/* file_write.c — the library's one way to write a file, so that a user's file is never lost
 * (issue 33): the bytes go to a temporary file in the destination's folder, are flushed to the
 * disk (fsync), and only then is the temporary renamed over the final name. A failure at any
 * step (a full disk, a file size limit, a read-only folder) removes the temporary and leaves an
 * existing file of that name byte-identical; the message names the file and the errno text.
 * The temporaries a context has open are kept in the context itself (W2), so that a program's
 * signal handler can remove them (cvr_ctx_abandon_writes) without any global state here.
 *
 * W1: the temporary is "DIR/.NAME.cvrPID-CTX-N.tmp", created with O_EXCL (a name that exists is
 *     skipped: another context or process), mode 0666 less the umask, or the existing file's
 *     mode. A destination that exists and is not a regular file (/dev/null, a FIFO, a terminal)
 *     is written directly: there is nothing to rename over. A symbolic link is written through:
 *     the file it names is replaced, and the link stays.
 * W2: a slot of ctx->tmp holds the temporary's path while it exists. The slot is filled, then
 *     made live, before the file is created, and made not live only after the file is renamed or
 *     removed — so at every moment a temporary that exists is in a live slot. (Between the two,
 *     a live slot may name a file not created yet or already renamed: unlinking it then fails
 *     with ENOENT and harms nothing; the name holds the process id, so it is no other program's.)
 * W3: close = fflush + fsync + fclose, each checked; fsync's EINVAL (a file system without it)
 *     is not a failure.
 * W4: commit = rename, then fsync of the folder (best effort: the rename has happened). */
#include "file_write.h"
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static char *dup_str(const char *s)
{
    size_t n = strlen(s) + 1;
    char *p = malloc(n);
    if (p) memcpy(p, s, n);
    return p;
}

/* W1: the file a chain of symbolic links ends at (readlink; realpath is not POSIX.1-2008 base).
 * Takes and returns a malloc'd path; NULL when out of memory. */
static char *follow_links(char *p)
{
    for (int hop = 0; p && hop < 40; hop++) {
        struct stat lsb;
        if (lstat(p, &lsb) != 0 || !S_ISLNK(lsb.st_mode)) return p;
        char buf[CVR__TMP_PATH];
        ssize_t n = readlink(p, buf, sizeof buf - 1);
        if (n <= 0) return p;
        buf[n] = '\0';
        const char *slash = strrchr(p, '/');
        size_t dirlen = (buf[0] != '/' && slash) ? (size_t)(slash - p) + 1 : 0;
        char *q = malloc(dirlen + (size_t)n + 1);
        if (q) {
            memcpy(q, p, dirlen);
            memcpy(q + dirlen, buf, (size_t)n + 1);
        }
        free(p);
        p = q;
    }
    return p;
}

static cvr_status open_error(cvr_ctx *ctx, const char *path, int err)
{
    char eb[128];
    return cvr__error(ctx, CVR_ERR_IO, "%s: cannot open for writing: %s", path, cvr__strerror(err, eb, sizeof eb));
}

static int slot_take(cvr_ctx *ctx, const char *tmp)
{
    if (!ctx || strlen(tmp) >= CVR__TMP_PATH) return -1;
    for (int i = 0; i < CVR__TMP_SLOTS; i++) {
        if (atomic_load(&ctx->tmp[i].live)) continue;
        memcpy(ctx->tmp[i].path, tmp, strlen(tmp) + 1);
        atomic_store(&ctx->tmp[i].live, 1); /* W2: the path is complete before the slot is live */
        return i;
    }
    return -1;
}

static void slot_release(cvr_ctx *ctx, cvr__wfile *w)
{
    if (ctx && w->slot >= 0) atomic_store(&ctx->tmp[w->slot].live, 0);
    w->slot = -1;
}

static void wfile_free(cvr__wfile *w)
{
    free(w->tmp);
    free(w->target);
    w->tmp = NULL;
    w->target = NULL;
}

/* The temporary's name in target's folder, attempt n. */
static char *tmp_name(const cvr_ctx *ctx, const char *target, unsigned n)
{
    const char *slash = strrchr(target, '/');
    size_t dirlen = slash ? (size_t)(slash - target) + 1 : 0;
    const char *base = slash ? slash + 1 : target;
    size_t need = dirlen + strlen(base) + 64;
    char *t = malloc(need);
    if (!t) return NULL;
    snprintf(t, need, "%.*s.%.160s.cvr%ld-%lx-%u.tmp", (int)dirlen, target, base, (long)getpid(),
             (unsigned long)((uintptr_t)ctx & 0xffffffu), n);
    return t;
}

cvr_status cvr__wfile_open(cvr_ctx *ctx, const char *path, cvr__wfile *w)
{
    memset(w, 0, sizeof *w);
    w->slot = -1;
    w->path = path;
    if (!path || !*path) return cvr__error(ctx, CVR_ERR_ARG, "write: empty output path");
    struct stat sb, lsb;
    int exists = stat(path, &sb) == 0;
    if (exists && !S_ISREG(sb.st_mode)) {
        /* W1: a device or a pipe is written directly */
        w->f = fopen(path, "wb");
        if (!w->f) return open_error(ctx, path, errno);
        return CVR_OK;
    }
    w->target = dup_str(path);
    if (exists && w->target && lstat(path, &lsb) == 0 && S_ISLNK(lsb.st_mode)) w->target = follow_links(w->target);
    if (!w->target) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", path);
    for (int attempt = 0; attempt < 100; attempt++) {
        unsigned n = ctx ? ctx->tmp_counter++ : (unsigned)attempt;
        w->tmp = tmp_name(ctx, w->target, n);
        if (!w->tmp) {
            wfile_free(w);
            return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", path);
        }
        w->slot = slot_take(ctx, w->tmp);
        if (ctx && w->slot < 0) {
            wfile_free(w);
            return cvr__error(ctx, CVR_ERR_STATE, "%s: more than %d files open for writing on one context", path,
                              CVR__TMP_SLOTS);
        }
        int fd = open(w->tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        int err = errno;
        if (fd >= 0) {
            if (exists) (void)fchmod(fd, sb.st_mode & 07777); /* keep the replaced file's mode */
            w->f = fdopen(fd, "wb");
            if (w->f) return CVR_OK;
            err = errno;
            close(fd);
            unlink(w->tmp);
        }
        slot_release(ctx, w);
        free(w->tmp);
        w->tmp = NULL;
        if (fd >= 0 || err != EEXIST) {
            wfile_free(w);
            return open_error(ctx, path, err);
        }
    }
    wfile_free(w);
    return open_error(ctx, path, EEXIST);
}

int cvr__wfile_put(cvr__wfile *w, const void *data, size_t n)
{
    if (w->err) return -1;
    if (n && fwrite(data, 1, n, w->f) != n) {
        cvr__wfile_note(w);
        return -1;
    }
    return 0;
}

void cvr__wfile_note(cvr__wfile *w)
{
    if (!w->err) w->err = errno ? errno : EIO;
}

static void remove_tmp(cvr_ctx *ctx, cvr__wfile *w)
{
    if (w->tmp) unlink(w->tmp);
    slot_release(ctx, w); /* W2: not live only once the file is gone */
}

cvr_status cvr__wfile_close(cvr_ctx *ctx, cvr__wfile *w)
{
    if (!w->f) return cvr__error(ctx, CVR_ERR_STATE, "%s: not open for writing", w->path ? w->path : "write");
    int err = w->err;
    errno = 0;
    if (fflush(w->f) != 0 && !err) err = errno ? errno : EIO;
    if (!err && w->tmp && fsync(fileno(w->f)) != 0 && errno != EINVAL) err = errno;
    errno = 0;
    if (fclose(w->f) != 0 && !err) err = errno ? errno : EIO;
    w->f = NULL;
    if (!err) return CVR_OK;
    remove_tmp(ctx, w);
    wfile_free(w);
    char eb[128];
    return cvr__error(ctx, CVR_ERR_IO, "%s: write failed: %s (%s left unchanged)", w->path, cvr__strerror(err, eb, sizeof eb),
                      w->path);
}

cvr_status cvr__wfile_commit(cvr_ctx *ctx, cvr__wfile *w)
{
    if (w->f) return cvr__error(ctx, CVR_ERR_STATE, "%s: committed before it was closed", w->path);
    if (!w->tmp) { /* a direct write, or closed with an error */
        wfile_free(w);
        return CVR_OK;
    }
    if (rename(w->tmp, w->target) != 0) {
        int err = errno;
        remove_tmp(ctx, w);
        wfile_free(w);
        char eb[128];
        return cvr__error(ctx, CVR_ERR_IO, "%s: cannot replace the file: %s", w->path, cvr__strerror(err, eb, sizeof eb));
    }
    slot_release(ctx, w);
    /* W4: the folder's entry to the disk too (best effort) */
    char *slash = strrchr(w->target, '/');
    if (slash) slash[slash == w->target ? 1 : 0] = '\0';
    int dfd = open(slash ? w->target : ".", O_RDONLY | O_CLOEXEC);
    if (dfd >= 0) {
        (void)fsync(dfd);
        close(dfd);
    }
    wfile_free(w);
    return CVR_OK;
}

void cvr__wfile_abort(cvr_ctx *ctx, cvr__wfile *w)
{
    if (w->f) fclose(w->f);
    w->f = NULL;
    remove_tmp(ctx, w);
    wfile_free(w);
}

cvr_status cvr__write_file(cvr_ctx *ctx, const char *path, const void *data, size_t len)
{
    cvr__wfile w;
    cvr_status s = cvr__wfile_open(ctx, path, &w);
    if (s != CVR_OK) return s;
    (void)cvr__wfile_put(&w, data, len);
    s = cvr__wfile_close(ctx, &w);
    if (s == CVR_OK) s = cvr__wfile_commit(ctx, &w);
    return s;
}

/* W5 (cvr/status.h): from a signal handler. Only atomic loads, reads of the slots' fixed
 * buffers and unlink(), which are async-signal-safe; nothing is freed or locked. */
void cvr_ctx_abandon_writes(cvr_ctx *ctx)
{
    if (!ctx) return;
    for (int i = 0; i < CVR__TMP_SLOTS; i++)
        if (atomic_load(&ctx->tmp[i].live)) unlink(ctx->tmp[i].path);
}
