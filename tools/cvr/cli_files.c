/* cli_files.c — what the front end does so that a user's file is never lost (issue 33):
 *  - F1: before anything is written, every output is compared with every input and with every
 *    other output by device and inode (stat), so a hard link, a symbolic link or a "./" spelling
 *    of an input is caught; an output that does not exist yet is compared by its folder's device
 *    and inode and its name, so two outputs spelled differently into one new file clash too.
 *    A clash is exit status 2 with a message naming both options and the file.
 *  - F2: SIGINT and SIGTERM remove the temporary files of the writes in flight. The library
 *    writes every file to a temporary and renames it over the final name when complete
 *    (src/core/file_write.c); the contexts in use are kept in a static table here (the library
 *    has no global state, the program may), and the handler hands each to
 *    cvr_ctx_abandon_writes, then lets the signal end the process with its default action.
 *    The rule: a context is created with cli_ctx_create_tracked and destroyed with
 *    cli_ctx_destroy, which takes it out of the table before freeing it (a tracked context that
 *    is never destroyed is harmless: the table never points at freed memory).
 *  - F3: "-" for standard input or output (rule O5 of cli_opts.c). Readers that seek (PLOT3D)
 *    and writers that rename (W1-W5) need a file, so the bytes pass through one: standard input
 *    is copied, at most max_file_bytes (--max-file-bytes) of it, into a private folder made
 *    with mkdtemp under $TMPDIR (default /tmp), and the subcommand reads that copy; an output
 *    on standard output is written there as usual and copied to standard output once the
 *    subcommand has succeeded (nothing is written to it on a failure). While it runs, what the
 *    subcommand prints to stdout goes to stderr, so the data on stdout is the file's bytes and
 *    nothing else. The folder and its files are removed at the end and by the signal handler. */
#include "cli.h"
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---- F1: same-file refusal ---- */

typedef struct file_id {
    int known, exists;
    dev_t dev;
    ino_t ino;
    const char *name; /* for a file not there yet: its name in the folder (dev, ino) */
} file_id;

static file_id identify(const char *path)
{
    file_id id = {0, 0, 0, 0, NULL};
    struct stat sb;
    if (!path || !*path || !strcmp(path, "-")) return id;
    if (stat(path, &sb) == 0) {
        id.known = id.exists = 1;
        id.dev = sb.st_dev;
        id.ino = sb.st_ino;
        return id;
    }
    /* not there yet: the folder it will be made in, and its name there */
    const char *slash = strrchr(path, '/');
    char dir[4096];
    if (slash) {
        size_t n = (size_t)(slash - path);
        if (n == 0) n = 1; /* "/name" */
        if (n >= sizeof dir) return id;
        memcpy(dir, path, n);
        dir[n] = '\0';
    } else {
        strcpy(dir, ".");
    }
    if (stat(dir, &sb) != 0) return id;
    id.known = 1;
    id.dev = sb.st_dev;
    id.ino = sb.st_ino;
    id.name = slash ? slash + 1 : path;
    return id;
}

static int same(const file_id *a, const file_id *b)
{
    if (!a->known || !b->known || a->exists != b->exists || a->dev != b->dev || a->ino != b->ino) return 0;
    return a->exists || strcmp(a->name, b->name) == 0;
}

int cli_check_same_files(const char *sub, const cli_path *inputs, int nin, const cli_path *outputs, int nout)
{
    for (int o = 0; o < nout; o++) {
        if (!outputs[o].path) continue;
        file_id io = identify(outputs[o].path);
        if (!io.known) continue;
        for (int i = 0; i < nin; i++) {
            if (!inputs[i].path || !io.exists) continue; /* a new file is no input */
            file_id ii = identify(inputs[i].path);
            if (same(&io, &ii)) {
                cli_error(sub, "%s '%s' is the same file as %s '%s': refusing to overwrite an input", outputs[o].opt,
                          outputs[o].path, inputs[i].opt, inputs[i].path);
                return -1;
            }
        }
        for (int p = 0; p < o; p++) {
            if (!outputs[p].path) continue;
            file_id ip = identify(outputs[p].path);
            if (same(&io, &ip)) {
                cli_error(sub, "%s '%s' and %s '%s' are the same file: give each output its own", outputs[p].opt,
                          outputs[p].path, outputs[o].opt, outputs[o].path);
                return -1;
            }
        }
    }
    return 0;
}

/* ---- F2: the temporaries in flight on SIGINT / SIGTERM ---- */

#define TRACKED 8
static _Atomic(cvr_ctx *) tracked[TRACKED];

void cli_ctx_track(cvr_ctx *ctx)
{
    if (!ctx) return;
    for (int i = 0; i < TRACKED; i++) {
        cvr_ctx *expect = NULL;
        if (atomic_compare_exchange_strong(&tracked[i], &expect, ctx)) return;
    }
}

cvr_status cli_ctx_create_tracked(cvr_ctx **out)
{
    cvr_status s = cli_ctx_create(out);
    if (s == CVR_OK) cli_ctx_track(*out);
    return s;
}

void cli_ctx_destroy(cvr_ctx *ctx)
{
    if (!ctx) return;
    for (int i = 0; i < TRACKED; i++) {
        cvr_ctx *expect = ctx;
        atomic_compare_exchange_strong(&tracked[i], &expect, NULL);
    }
    cvr_ctx_destroy(ctx);
}

/* ---- F3: standard input and output through a private folder ---- */

static char stdio_dir[4096], in_path[4200], out_path[4200];
static const char *in_opt, *out_opt;     /* the options given "-" (copied to in_name, out_name) */
static char in_name[96], out_name[96];
static volatile sig_atomic_t stdio_made; /* stdio_dir exists (the handler removes it) */
static int in_done, out_fd = -1;         /* standard input copied; the saved standard output */

static int make_dir(const char *sub)
{
    if (stdio_made) return 0;
    const char *t = getenv("TMPDIR");
    if (!t || !*t) t = "/tmp";
    if (snprintf(stdio_dir, sizeof stdio_dir, "%s/cvr-stdio.XXXXXX", t) >= (int)sizeof stdio_dir ||
        !mkdtemp(stdio_dir)) {
        cli_error(sub, "cannot make a temporary folder under %s for '-': %s", t, strerror(errno));
        return -1;
    }
    snprintf(in_path, sizeof in_path, "%s/stdin", stdio_dir);
    stdio_made = 1;
    return 0;
}

const char *cli_stdin_path(const char *sub, const char *opt)
{
    if (in_opt) {
        cli_error(sub, "%s - and %s -: standard input can be read once", in_opt, opt);
        return NULL;
    }
    if (make_dir(sub)) return NULL;
    snprintf(in_name, sizeof in_name, "%s", opt);
    in_opt = in_name;
    return in_path;
}

const char *cli_stdout_path(const char *sub, const char *opt, const char *ext)
{
    if (out_opt) {
        cli_error(sub, "%s - and %s -: one output can go to standard output", out_opt, opt);
        return NULL;
    }
    if (strcmp(ext, ".json") && isatty(STDOUT_FILENO)) {
        cli_error(sub, "%s -: standard output is a terminal; not writing binary data to it (redirect it)", opt);
        return NULL;
    }
    if (make_dir(sub)) return NULL;
    snprintf(out_path, sizeof out_path, "%s/stdout%s", stdio_dir, ext);
    snprintf(out_name, sizeof out_name, "%s", opt);
    out_opt = out_name;
    return out_path;
}

const char *cli_shown_path(const char *path)
{
    if (path && out_opt && !strcmp(path, out_path)) return "standard output";
    if (path && in_opt && !strcmp(path, in_path)) return "standard input";
    return path;
}

/* Copy fd `from` to fd `to`; at most max bytes (0: any). 0 ok, -1 read or write error (errno),
 * 1 more than max. */
static int copy_fd(int from, int to, uint64_t max)
{
    char buf[1 << 16];
    uint64_t total = 0;
    for (;;) {
        ssize_t got = read(from, buf, sizeof buf);
        if (got < 0 && errno == EINTR) continue;
        if (got < 0) return -1;
        if (got == 0) return 0;
        total += (uint64_t)got;
        if (max && total > max) return 1;
        for (ssize_t off = 0; off < got;) {
            ssize_t w = write(to, buf + off, (size_t)(got - off));
            if (w < 0 && errno == EINTR) continue;
            if (w < 0) return -1;
            off += w;
        }
    }
}

int cli_stdio_begin(const char *sub)
{
    if (in_opt && !in_done) {
        in_done = 1;
        int fd = open(in_path, O_WRONLY | O_CREAT | O_EXCL, 0600);
        uint64_t max = cli_max_file_bytes();
        int r = fd < 0 ? -1 : copy_fd(STDIN_FILENO, fd, max);
        int e = errno;
        if (fd >= 0 && close(fd) != 0 && r == 0) r = -1, e = errno;
        if (r) {
            if (r > 0)
                cli_error(sub, "%s -: standard input has more than %llu bytes (the max_file_bytes limit; see "
                               "--max-file-bytes)", in_opt, (unsigned long long)max);
            else cli_error(sub, "%s -: cannot copy standard input: %s", in_opt, strerror(e));
            return -1;
        }
    }
    if (out_opt && out_fd < 0) {
        fflush(stdout);
        out_fd = dup(STDOUT_FILENO);
        if (out_fd < 0 || dup2(STDERR_FILENO, STDOUT_FILENO) < 0) {
            cli_error(sub, "%s -: cannot set standard output aside: %s", out_opt, strerror(errno));
            return -1;
        }
    }
    return 0;
}

int cli_stdio_finish(const char *sub, int rc)
{
    if (!stdio_made) return rc;
    if (out_fd >= 0) {
        fflush(stdout);
        int fd = rc == 0 ? open(out_path, O_RDONLY) : -1;
        if (rc == 0 && (fd < 0 || copy_fd(fd, out_fd, 0) != 0)) {
            cli_error(sub, "%s -: cannot write to standard output: %s", out_opt, strerror(errno));
            rc = 2;
        }
        if (fd >= 0) close(fd);
        dup2(out_fd, STDOUT_FILENO);
        close(out_fd);
        out_fd = -1;
    }
    unlink(in_path);
    if (out_opt) unlink(out_path);
    rmdir(stdio_dir);
    stdio_made = 0;
    return rc;
}

static void on_signal(int sig)
{
    /* async-signal-safe only: atomic loads, cvr_ctx_abandon_writes (unlink), unlink, rmdir, raise */
    for (int i = 0; i < TRACKED; i++) cvr_ctx_abandon_writes(atomic_load(&tracked[i]));
    if (stdio_made) {
        unlink(in_path);
        if (out_path[0]) unlink(out_path);
        rmdir(stdio_dir);
    }
    raise(sig); /* SA_RESETHAND: the default action now, once this handler returns */
}

void cli_install_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaddset(&sa.sa_mask, SIGINT);
    sigaddset(&sa.sa_mask, SIGTERM);
    sa.sa_flags = SA_RESETHAND;
    int sigs[] = {SIGINT, SIGTERM, SIGHUP};
    for (size_t k = 0; k < sizeof sigs / sizeof sigs[0]; k++) {
        struct sigaction old;
        /* a signal the shell ignores (nohup, a background job's SIGINT) stays ignored */
        if (sigaction(sigs[k], NULL, &old) == 0 && old.sa_handler == SIG_IGN) continue;
        sigaction(sigs[k], &sa, NULL);
    }
}
