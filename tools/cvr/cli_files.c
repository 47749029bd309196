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
 *    is never destroyed is harmless: the table never points at freed memory). */
#include "cli.h"
#include <signal.h>
#include <stdatomic.h>
#include <string.h>
#include <sys/stat.h>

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

static void on_signal(int sig)
{
    /* async-signal-safe only: atomic loads, cvr_ctx_abandon_writes (unlink), raise */
    for (int i = 0; i < TRACKED; i++) cvr_ctx_abandon_writes(atomic_load(&tracked[i]));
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
