/* cmd_explore.c — `cvr explore GRID-OPTIONS [--port N] [--listen ADDR] [--open] [--verbose]`
 * (issue 30): a local web page for the paper's interactive exploration (§4's band, §5's box,
 * picking, the oracle beside the render with its error heatmap), served by libmicrohttpd.
 * Images are rendered in this process, by `cvr render`'s own code (cli_render_session_png of
 * cmd_render.c) on the grid loaded once at start (or every block of a multi-block input, M1),
 * with the renderers (warm from start, W1), their views and the band index kept between
 * requests: the bytes are those `cvr render` writes for the same options.
 * `cvr pick`, `cvr info`, `cvr diff` and `--list-cells` still run as this binary in a
 * subprocess (their output is printed text; not on the paths that must be fast). Security:
 * loopback only unless --listen, a random token on every request (query or cookie), Host and
 * Origin checked, no CORS, built-in assets only, bounded requests (explore_request.c, which a
 * fuzz harness drives), and per endpoint the latest request wins: a request still waiting when
 * a newer one of its endpoint arrives is answered 409 (a subprocess is killed; an in-process
 * render that has started runs to its end: renders take tens of milliseconds).
 * X1: libmicrohttpd (and the TLS libraries it links) is opened with dlopen when `cvr explore`
 * starts, never linked into `cvr`: every other subcommand starts without loading it (linked,
 * it doubled the start of every cvr command: `cvr --version` 2.4 -> 5.8 ms, 10 more shared
 * libraries). CVR_MHD_SONAME is the soname of the libmicrohttpd the build compiled against
 * (the Makefile reads it from the library); the functions are typed from its header. */
#define _GNU_SOURCE
#include "cli_view.h"
#include "explore_assets.h"
#include "explore_request.h"
#include <arpa/inet.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <microhttpd.h>
#include <dlfcn.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#ifndef CVR_MHD_SONAME
#define CVR_MHD_SONAME "libmicrohttpd.so.12"
#endif
/* X1: the libmicrohttpd functions this server calls, filled by mhd_open (read-only after it) */
static struct {
    __typeof__(&MHD_start_daemon) start_daemon;
    __typeof__(&MHD_stop_daemon) stop_daemon;
    __typeof__(&MHD_create_response_from_buffer) create_response_from_buffer;
    __typeof__(&MHD_destroy_response) destroy_response;
    __typeof__(&MHD_add_response_header) add_response_header;
    __typeof__(&MHD_queue_response) queue_response;
    __typeof__(&MHD_lookup_connection_value) lookup_connection_value;
    __typeof__(&MHD_get_connection_values) get_connection_values;
} mhd;

static int mhd_open(const char *sub)
{
    void *h = dlopen(CVR_MHD_SONAME, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        cli_error(sub, "cannot load %s (%s): cvr explore needs libmicrohttpd (Debian: libmicrohttpd12)", CVR_MHD_SONAME,
                  dlerror());
        return -1;
    }
    struct { const char *name; void *slot; } t[] = {
        {"MHD_start_daemon", &mhd.start_daemon},
        {"MHD_stop_daemon", &mhd.stop_daemon},
        {"MHD_create_response_from_buffer", &mhd.create_response_from_buffer},
        {"MHD_destroy_response", &mhd.destroy_response},
        {"MHD_add_response_header", &mhd.add_response_header},
        {"MHD_queue_response", &mhd.queue_response},
        {"MHD_lookup_connection_value", &mhd.lookup_connection_value},
        {"MHD_get_connection_values", &mhd.get_connection_values},
    };
    for (size_t i = 0; i < sizeof t / sizeof t[0]; i++) {
        void *f = dlsym(h, t[i].name);
        if (!f) {
            cli_error(sub, "%s lacks %s: cvr explore needs libmicrohttpd 0.9.71 or later", CVR_MHD_SONAME, t[i].name);
            return -1;
        }
        memcpy(t[i].slot, &f, sizeof f); /* POSIX: a dlsym result converts to a function pointer */
    }
    return 0;
}

extern char **environ;

void help_explore(FILE *out)
{
    fprintf(out,
            "usage: cvr explore (--xyz FILE [--q FILE] [--function N] | --grid NAME[:NIxNJxNK] |\n"
            "                    --grid-file FILE [--array NAME]) [--port N] [--listen ADDR] [--open]\n"
            "                   [--presets FILE.json] [--verbose] [limits]\n\n"
            "Serves a local web page to explore the grid as the paper's users did: orbit\n"
            "and zoom; the method, blend, framebuffer and vertex colour; the band of section\n"
            "4 (centre, width, play); the box of section 5; a click for cvr pick's rows; the\n"
            "oracle beside the render with its RMSE; and the cvr render line of every image.\n"
            "Prints the page's URL (with a random token) and serves until interrupted.\n"
            "A PLOT3D multi-grid file or a .vtm is drawn over every block as cvr render draws\n"
            "it: the band, the box (of every block's bounding box), cell origins and pick too.\n\n" CLI_GRID_HELP
            "server:\n"
            "  --port N           TCP port, 0 = any free one (default 0); the URL says which\n"
            "  --listen ADDR      listen on this one address (IPv4 or IPv6, not a wildcard)\n"
            "                     instead of 127.0.0.1 and ::1: everyone who can reach it\n"
            "                     and has the token can use the page\n"
            "  --open             open the URL with xdg-open\n"
            "  --verbose          print each request's server-side time to stderr\n"
            "  --presets FILE     a ParaView presets file (.json): the page lists its presets\n"
            "                     and renders with preset=NAME (cvr render --tf FILE --preset NAME)\n\n"
            "The HTTP API (GET only; every request needs the token, ?token=T or the page's\n"
            "cookie): /api/render.png?OPTS, the PNG cvr render writes for OPTS (its long\n"
            "options as query parameters: method=incoherent&azimuth=40&origins);\n"
            "/api/pick?x=X&y=Y&OPTS, the JSON of cvr pick; /api/info, the JSON of cvr info;\n"
            "/api/oracle?OPTS, the metrics of cvr diff (RGB) of the render against the oracle\n"
            "of the same view; /api/oracle.png?OPTS, the oracle's image; /api/session, the\n"
            "grid options; /api/histogram, the active scalar's histogram; /api/presets, the\n"
            "presets of --presets. tf=TEXT (cvr's TF text) or preset=NAME on a render gives\n"
            "its transfer function. Errors: 400 with {\"error\": \"<the CLI's message>\"};\n"
            "403 without the token or with a foreign Host or Origin; 409 for a request\n"
            "superseded by a newer one. See docs/explore.md.\n\n" CLI_LIMITS_HELP
            "\nexit status: 0 after an interrupt, 2 usage or input error\n");
}

enum { OPT_PORT = 0x5000, OPT_LISTEN, OPT_OPEN, OPT_VERBOSE, OPT_PRESETS };
enum { HIST_BINS = 64 };
enum { SLOT_RENDER, SLOT_PICK, SLOT_ORACLE, SLOT_ORACLE_PNG, SLOT_INFO, SLOT_CELLS, NSLOTS };
enum { MAX_FWD = EX_MAX_FWD };

/* E4: per endpoint, the latest request wins. gen counts the requests; pid is the child running for
 * the newest one (0: none). A new request bumps gen and kills that child; the older request sees
 * its gen is stale and answers 409. The waiter reaps its child only after clearing pid under the
 * lock (waitid WNOWAIT first), so a killed pid is never a recycled one. */
typedef struct slot {
    pthread_mutex_t mu;
    unsigned long gen;
    pid_t pid;
} slot;

typedef struct server {
    char exe[4096];
    char *fwd[MAX_FWD]; /* the grid and limit options of the command line, as --name=value */
    int nfwd;
    ex_guard guard;     /* the token and the Host values accepted (E1, E2) */
    char cookie_name[32];
    const char *tmp;
    int verbose;        /* --verbose: each request's server-side time to stderr */
    slot slots[NSLOTS];
    /* E7: the in-process renders: one at a time (getopt's globals, the session's caches) */
    pthread_mutex_t render_mu;
    cli_render_session *session;
    /* the heatmap of the latest /api/oracle, served by /api/heatmap.png?id=N */
    pthread_mutex_t heat_mu;
    unsigned long heat_id;
    unsigned char *heat;
    size_t heat_len;
    /* --presets FILE: its text (read once at start), the names it holds, as JSON for /api/presets */
    const char *presets_path;
    char *presets_text;
    size_t presets_len;
    char *presets_json;
    /* /api/histogram: the active scalar's histogram, made once at start (H1) */
    char *hist_json;
    /* M1: a multi-block input: its block count (0: one grid) and, should cvr render refuse the
     * band on it (the warm-up's message; empty when it draws it, MB9), that refusal, for
     * /api/session */
    int blocks;
    char cells_refused[1024];
} server;

/* The transfer function of a request: tf= inline TF text, or preset= a Name of --presets FILE;
 * text NULL: neither (the default). */
typedef struct tf_sel {
    const char *text, *name, *preset;
    size_t len;
} tf_sel;

/* ---- small helpers ---- */

static unsigned char *read_all(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    size_t cap = 65536, n = 0;
    unsigned char *b = malloc(cap);
    while (b) {
        size_t r = fread(b + n, 1, cap - n, f);
        n += r;
        if (r == 0) break;
        if (n == cap) {
            unsigned char *nb = cap < ((size_t)1 << 30) ? realloc(b, cap * 2) : NULL;
            if (!nb) { free(b); b = NULL; break; }
            b = nb;
            cap *= 2;
        }
    }
    fclose(f);
    if (b) *len = n;
    return b;
}

/* a private scratch folder per request, removed with whatever is in it */
static int scratch_make(const server *s, char *dir, size_t n)
{
    snprintf(dir, n, "%s/cvr-explore-XXXXXX", s->tmp);
    return mkdtemp(dir) ? 0 : -1;
}

static void scratch_remove(const char *dir)
{
    DIR *d = opendir(dir);
    if (d) {
        struct dirent *e;
        char p[4352];
        while ((e = readdir(d)) != NULL) {
            if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
            snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
            unlink(p);
        }
        closedir(d);
    }
    rmdir(dir);
}

/* ---- running the CLI ---- */

enum { RUN_OK = 0, RUN_FAILED = 1, RUN_SUPERSEDED = 2, RUN_ERROR = 3 };

/* Run `exe argv...` with stdout to out and stderr to err, under slot s for request gen.
 * *status: the exit status (or 128 + signal). */
static int run_child(server *sv, int si, unsigned long gen, char **argv, const char *out, const char *err, int *status)
{
    slot *s = &sv->slots[si];
    posix_spawn_file_actions_t fa;
    posix_spawnattr_t at;
    sigset_t none, def;
    sigemptyset(&none);
    sigemptyset(&def);
    sigaddset(&def, SIGINT);
    sigaddset(&def, SIGTERM);
    sigaddset(&def, SIGHUP);
    sigaddset(&def, SIGPIPE);
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, out, O_WRONLY | O_CREAT | O_TRUNC, 0600);
    posix_spawn_file_actions_addopen(&fa, 2, err, O_WRONLY | O_CREAT | O_TRUNC, 0600);
    posix_spawnattr_init(&at);
    posix_spawnattr_setsigmask(&at, &none); /* the server blocks these for sigwait; the CLI must not */
    posix_spawnattr_setsigdefault(&at, &def);
    posix_spawnattr_setflags(&at, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
    pid_t pid = 0;
    int rc = RUN_OK;
    pthread_mutex_lock(&s->mu);
    if (s->gen != gen) rc = RUN_SUPERSEDED;
    else if (posix_spawn(&pid, sv->exe, &fa, &at, argv, environ) != 0) rc = RUN_ERROR;
    else s->pid = pid;
    pthread_mutex_unlock(&s->mu);
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&at);
    if (rc != RUN_OK) return rc;
    siginfo_t si_;
    while (waitid(P_PID, (id_t)pid, &si_, WEXITED | WNOWAIT) != 0 && errno == EINTR) {}
    pthread_mutex_lock(&s->mu);
    if (s->pid == pid) s->pid = 0;
    int stale = s->gen != gen;
    pthread_mutex_unlock(&s->mu);
    int st = 0;
    while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {}
    *status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
    if (stale) return RUN_SUPERSEDED;
    return *status == 0 ? RUN_OK : RUN_FAILED;
}

static unsigned long slot_begin(server *sv, int si)
{
    slot *s = &sv->slots[si];
    pthread_mutex_lock(&s->mu);
    unsigned long g = ++s->gen;
    if (s->pid > 0) kill(s->pid, SIGTERM); /* F2: the CLI removes its temporaries on SIGTERM */
    pthread_mutex_unlock(&s->mu);
    return g;
}

/* ---- responses ---- */

typedef struct reply {
    unsigned code;
    const char *type;
    unsigned char *body; /* malloc'd */
    size_t len;
    int set_cookie;
    const char *extra_name; /* one more header, or NULL */
    char extra_value[64];
    char time_ms[32]; /* X-Cvr-Time-Ms (W2), or empty */
} reply;

static void reply_json_error(reply *r, unsigned code, const char *msg)
{
    char esc[4096];
    ex_json_escape(esc, sizeof esc, msg);
    size_t n = strlen(esc) + 16;
    r->body = malloc(n);
    if (r->body) r->len = (size_t)snprintf((char *)r->body, n, "{\"error\": \"%s\"}", esc);
    r->code = code;
    r->type = "application/json";
}

/* The CLI's message: its stderr without the trailing newline (several lines joined by "; "). */
static void reply_cli_error(reply *r, const char *errpath, int status)
{
    size_t n = 0;
    unsigned char *e = read_all(errpath, &n);
    char msg[2048];
    size_t k = 0;
    for (size_t i = 0; e && i < n && k + 3 < sizeof msg; i++) {
        if (e[i] == '\n') {
            if (i + 1 < n) { msg[k++] = ';'; msg[k++] = ' '; }
        } else msg[k++] = (char)e[i];
    }
    msg[k] = 0;
    free(e);
    if (!k) snprintf(msg, sizeof msg, "the command ended with status %d", status);
    reply_json_error(r, status == 2 || status == 1 ? 400 : 500, msg);
}

static void reply_file(reply *r, const char *path, const char *type)
{
    r->body = read_all(path, &r->len);
    if (!r->body) { reply_json_error(r, 500, "cannot read the command's output"); return; }
    r->code = 200;
    r->type = type;
}

/* ---- the request's options (explore_request.c) ---- */

static enum MHD_Result collect(void *cls, enum MHD_ValueKind kind, const char *key, const char *value)
{
    (void)kind;
    return ex_query_add(cls, key, value) ? MHD_NO : MHD_YES;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- the endpoints ---- */

/* run one CLI command into dir/OUT (stdout to dir/stdout); r filled on failure. RUN_* */
static int run_cli(server *sv, int si, unsigned long gen, ex_argv *a, const char *dir, const char *stdout_name, reply *r)
{
    char outp[4352], errp[4352];
    snprintf(outp, sizeof outp, "%s/%s", dir, stdout_name);
    snprintf(errp, sizeof errp, "%s/stderr", dir);
    int status = 0, rc = run_child(sv, si, gen, a->v, outp, errp, &status);
    if (rc == RUN_SUPERSEDED) reply_json_error(r, 409, "superseded by a newer request");
    else if (rc == RUN_ERROR) reply_json_error(r, 500, "cannot start the cvr command");
    else if (rc == RUN_FAILED) reply_cli_error(r, errp, status);
    return rc;
}

/* E7: one in-process render of `cvr render` options (argv from ex_build_argv with exe NULL) under
 * the render lock; a request whose slot has a newer one by the time it holds the lock is 409
 * (latest wins: dragging never builds a queue). exr: the oracle's EXR. RUN_* with r filled on
 * failure; *out, *len the image on RUN_OK. */
static int render_in_process(server *sv, int si, unsigned long gen, ex_argv *a, const tf_sel *t, int exr,
                             unsigned char **out, size_t *len, reply *r)
{
    char msg[4096];
    pthread_mutex_lock(&sv->render_mu);
    pthread_mutex_lock(&sv->slots[si].mu);
    int stale = sv->slots[si].gen != gen;
    pthread_mutex_unlock(&sv->slots[si].mu);
    if (stale) {
        pthread_mutex_unlock(&sv->render_mu);
        reply_json_error(r, 409, "superseded by a newer request");
        return RUN_SUPERSEDED;
    }
    cli_error_capture(msg, sizeof msg);
    cli_render_session_set_tf(sv->session, t->text, t->len, t->name, t->preset);
    int rc = cli_render_session_png(sv->session, a->n, a->v, exr, out, len);
    cli_render_session_set_tf(sv->session, NULL, 0, NULL, NULL);
    cli_error_capture(NULL, 0);
    pthread_mutex_unlock(&sv->render_mu);
    if (rc != 0) {
        reply_json_error(r, 400, msg[0] ? msg : "cvr render failed");
        return RUN_FAILED;
    }
    return RUN_OK;
}

/* T1: tf= and preset= of a request. tf= is cvr's TF text format (include/cvr/transfer.h, parsed by
 * cvr_tf_parse when the render runs: a malformed one is the render's 400 naming "tf="); a ParaView
 * preset's JSON is refused there (its file is given with --presets); preset= must be a Name that
 * --presets FILE listed. Both, or preset= without --presets: 400. 0, or -1 with r filled. */
static int tf_of(const server *sv, const ex_query *q, tf_sel *t, reply *r)
{
    int has_tf = 0, has_preset = 0;
    const char *tf = ex_query_get(q, "tf", &has_tf), *pr = ex_query_get(q, "preset", &has_preset);
    memset(t, 0, sizeof *t);
    if (has_tf && has_preset) { reply_json_error(r, 400, "tf= and preset= are two transfer functions: give one"); return -1; }
    if (has_tf) {
        const char *p = tf ? tf : "";
        while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n') p++;
        if (!*p || *p == '[' || *p == '{') {
            reply_json_error(r, 400, "tf=: expected cvr's transfer-function text (lines 'S R G B A'; a ParaView "
                                     "preset comes from cvr explore --presets FILE and preset=NAME)");
            return -1;
        }
        t->text = tf;
        t->len = strlen(tf);
        t->name = "tf=";
    } else if (has_preset) {
        if (!sv->presets_text) { reply_json_error(r, 400, "preset=: no presets (start cvr explore with --presets FILE.json)"); return -1; }
        if (!pr || !*pr) { reply_json_error(r, 400, "preset=: needs a preset's name"); return -1; }
        t->text = sv->presets_text;
        t->len = sv->presets_len;
        t->name = sv->presets_path;
        t->preset = pr;
    }
    return 0;
}

static void api_render(server *sv, const ex_query *q, int oracle_png, reply *r)
{
    ex_argv a;
    char why[512];
    tf_sel t;
    if (tf_of(sv, q, &t, r)) return;
    if (ex_build_argv(&a, NULL, "render", NULL, 0, q, oracle_png ? EX_ARGS_ORACLE : EX_ARGS_ALL, why, sizeof why)) {
        ex_argv_free(&a);
        reply_json_error(r, 400, why);
        return;
    }
    if (oracle_png) ex_argv_add(&a, "--method=raycast");
    const int si = oracle_png ? SLOT_ORACLE_PNG : SLOT_RENDER;
    unsigned long gen = slot_begin(sv, si);
    unsigned char *png = NULL;
    size_t len = 0;
    if (render_in_process(sv, si, gen, &a, &t, 0, &png, &len, r) == RUN_OK) {
        r->body = png;
        r->len = len;
        r->code = 200;
        r->type = "image/png";
    }
    ex_argv_free(&a);
}

static int write_file(const char *path, const unsigned char *b, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f) return -1;
    int ok = fwrite(b, 1, n, f) == n;
    return fclose(f) == 0 && ok ? 0 : -1;
}

/* The render and the oracle in-process into a scratch folder, then `cvr diff --json` of the two
 * (a subprocess: its JSON is cmd_diff's), with --heatmap kept for /api/heatmap.png. */
static void api_oracle(server *sv, const ex_query *q, reply *r)
{
    ex_argv a, b;
    char why[512], dir[4096], png[4352], exr[4352], heat[4352];
    int okb = 0;
    tf_sel t;
    if (tf_of(sv, q, &t, r)) return;
    if (ex_build_argv(&a, NULL, "render", NULL, 0, q, EX_ARGS_ALL, why, sizeof why) ||
        !(okb = 1) || ex_build_argv(&b, NULL, "render", NULL, 0, q, EX_ARGS_ORACLE, why, sizeof why)) {
        ex_argv_free(&a);
        if (okb) ex_argv_free(&b);
        reply_json_error(r, 400, why);
        return;
    }
    ex_argv_add(&b, "--method=raycast");
    if (scratch_make(sv, dir, sizeof dir)) {
        ex_argv_free(&a);
        ex_argv_free(&b);
        reply_json_error(r, 500, "cannot make a scratch folder");
        return;
    }
    snprintf(png, sizeof png, "%s/render.png", dir);
    snprintf(exr, sizeof exr, "%s/truth.exr", dir);
    snprintf(heat, sizeof heat, "%s/heatmap.png", dir);
    unsigned long gen = slot_begin(sv, SLOT_ORACLE);
    unsigned char *ib = NULL, *tb = NULL;
    size_t il = 0, tl = 0;
    if (render_in_process(sv, SLOT_ORACLE, gen, &a, &t, 0, &ib, &il, r) == RUN_OK &&
        render_in_process(sv, SLOT_ORACLE, gen, &b, &t, 1, &tb, &tl, r) == RUN_OK) {
        if (write_file(png, ib, il) || write_file(exr, tb, tl)) reply_json_error(r, 500, "cannot write the scratch images");
        else {
            /* `cvr diff` exits 1 when the images differ (threshold 0): a result, not an error */
            ex_argv d = {.n = 0, .nown = 0};
            const char *dv[] = {sv->exe, "diff", png, exr, "--channels", "rgb", "--json"};
            for (size_t i = 0; i < sizeof dv / sizeof dv[0]; i++) ex_argv_add(&d, dv[i]);
            char outp[4352], errp[4352];
            snprintf(outp, sizeof outp, "%s/diff.json", dir);
            snprintf(errp, sizeof errp, "%s/stderr", dir);
            int status = 0, rc = run_child(sv, SLOT_ORACLE, gen, d.v, outp, errp, &status);
            if (rc == RUN_SUPERSEDED) reply_json_error(r, 409, "superseded by a newer request");
            else if (rc == RUN_ERROR) reply_json_error(r, 500, "cannot start the cvr command");
            else if (status == 0 || status == 1) {
                reply_file(r, outp, "application/json");
                /* the heatmap by a second `cvr diff` (with --heatmap its JSON would name the file) */
                ex_argv_add(&d, "--heatmap");
                ex_argv_add(&d, heat);
                rc = run_child(sv, SLOT_ORACLE, gen, d.v, outp, errp, &status);
                size_t hl = 0;
                unsigned char *hb = read_all(heat, &hl);
                pthread_mutex_lock(&sv->heat_mu);
                free(sv->heat);
                sv->heat = hb;
                sv->heat_len = hb ? hl : 0;
                sv->heat_id = gen;
                pthread_mutex_unlock(&sv->heat_mu);
                if (r->code == 200) { /* the heatmap's id, for /api/heatmap.png?id=N */
                    char hdr[64];
                    snprintf(hdr, sizeof hdr, "%lu", gen);
                    snprintf(r->extra_value, sizeof r->extra_value, "%s", hdr);
                    r->extra_name = "X-Cvr-Heatmap-Id";
                }
            } else reply_cli_error(r, errp, status);
        }
    }
    free(ib);
    free(tb);
    ex_argv_free(&a);
    ex_argv_free(&b);
    scratch_remove(dir);
}

/* the heatmap of the latest /api/oracle (cvr diff --heatmap), while its id is the latest */
static void api_heatmap(server *sv, const ex_query *q, reply *r)
{
    const char *id = ex_query_get(q, "id", NULL);
    char *end = NULL;
    unsigned long want = id ? strtoul(id, &end, 10) : 0;
    pthread_mutex_lock(&sv->heat_mu);
    if (!id || !*id || *end || want != sv->heat_id || !sv->heat) reply_json_error(r, 409, "no heatmap of that id (superseded, or none made)");
    else if ((r->body = malloc(sv->heat_len)) != NULL) {
        memcpy(r->body, sv->heat, sv->heat_len);
        r->len = sv->heat_len;
        r->code = 200;
        r->type = "image/png";
    } else reply_json_error(r, 500, "out of memory");
    pthread_mutex_unlock(&sv->heat_mu);
}

/* pick (cvr pick --json), info (cvr info --json), cells (cvr render --box B --list-cells N: its
 * printed lines as a JSON array of strings) as subprocesses */
static void api_json(server *sv, const ex_query *q, ex_endpoint e, reply *r)
{
    ex_argv a;
    char why[512], dir[4096], outp[4352], img[4352], list[32], tfp[4352], tfarg[4400], prarg[600];
    ex_query empty = {.n = 0};
    tf_sel t;
    if (e == EX_INFO) {
        for (int i = 0; i < q->n; i++)
            if (strcmp(q->key[i], "token") != 0 && strcmp(q->key[i], "_") != 0) {
                reply_json_error(r, 400, "/api/info takes no options");
                return;
            }
        q = &empty;
    }
    int pick = e == EX_PICK, cells = e == EX_CELLS;
    int lc = 200;
    if (tf_of(sv, q, &t, r)) return;
    const char *lv = ex_query_get(q, "list", NULL);
    if (cells && lv && cli_parse_int("explore", "list", lv, 0, 10000, &lc)) lc = 200;
    if (ex_build_argv(&a, sv->exe, pick ? "pick" : cells ? "render" : "info", sv->fwd, sv->nfwd, q,
                      pick ? EX_ARGS_PICK : EX_ARGS_ALL, why, sizeof why)) {
        ex_argv_free(&a);
        reply_json_error(r, 400, why);
        return;
    }
    if (cells && !ex_query_get(q, "box", NULL)) {
        ex_argv_free(&a);
        reply_json_error(r, 400, "/api/cells needs box=FX0,FY0,FZ0,FX1,FY1,FZ1");
        return;
    }
    if (scratch_make(sv, dir, sizeof dir)) { ex_argv_free(&a); reply_json_error(r, 500, "cannot make a scratch folder"); return; }
    snprintf(outp, sizeof outp, "%s/out.txt", dir);
    snprintf(img, sizeof img, "%s/cells.png", dir);
    snprintf(list, sizeof list, "--list-cells=%d", lc);
    if (pick && t.text) { /* T1: cvr pick reads the request's TF from the scratch folder, or the presets file */
        snprintf(tfp, sizeof tfp, "%s/tf.txt", dir);
        if (!t.preset && write_file(tfp, (const unsigned char *)t.text, t.len)) {
            ex_argv_free(&a);
            scratch_remove(dir);
            reply_json_error(r, 500, "cannot write the scratch transfer function");
            return;
        }
        snprintf(tfarg, sizeof tfarg, "--tf=%s", t.preset ? t.name : tfp);
        ex_argv_add(&a, tfarg);
        if (t.preset) {
            snprintf(prarg, sizeof prarg, "--preset=%s", t.preset);
            ex_argv_add(&a, prarg);
        }
    }
    if (cells) {
        ex_argv_add(&a, list);
        ex_argv_add(&a, "-o");
        ex_argv_add(&a, img);
    } else ex_argv_add(&a, "--json");
    int si = pick ? SLOT_PICK : cells ? SLOT_CELLS : SLOT_INFO;
    unsigned long gen = slot_begin(sv, si);
    if (run_cli(sv, si, gen, &a, dir, "out.txt", r) == RUN_OK) {
        if (!cells) reply_file(r, outp, "application/json");
        else { /* the lines "restrict: ..." and "cell I J K ..." (and "(N more)") */
            size_t n = 0;
            unsigned char *t = read_all(outp, &n);
            size_t cap = 2 * n + 64;
            char *j = t ? malloc(cap) : NULL;
            if (!j) reply_json_error(r, 500, "cannot read the command's output");
            else {
                size_t k = (size_t)snprintf(j, cap, "{\"lines\": [");
                int first = 1;
                for (char *line = (char *)t; line < (char *)t + n;) {
                    char *nl = memchr(line, '\n', (size_t)((char *)t + n - line));
                    if (nl) *nl = 0;
                    if (strncmp(line, "wrote:", 6) != 0 && *line) {
                        char esc[1024];
                        ex_json_escape(esc, sizeof esc, line);
                        if (k + strlen(esc) + 8 < cap) k += (size_t)snprintf(j + k, cap - k, "%s\"%s\"", first ? "" : ", ", esc);
                        first = 0;
                    }
                    line = nl ? nl + 1 : (char *)t + n;
                }
                snprintf(j + k, cap - k, "]}");
                r->body = (unsigned char *)j;
                r->len = strlen(j);
                r->code = 200;
                r->type = "application/json";
            }
            free(t);
        }
    }
    ex_argv_free(&a);
    scratch_remove(dir);
}

static void api_session(server *sv, reply *r)
{
    size_t cap = 256 + 2200;
    for (int i = 0; i < sv->nfwd; i++) cap += 2 * strlen(sv->fwd[i]) + 16;
    char *b = malloc(cap);
    if (!b) { reply_json_error(r, 500, "out of memory"); return; }
    size_t k = (size_t)snprintf(b, cap, "{\"grid_args\": [");
    for (int i = 0; i < sv->nfwd; i++) {
        char esc[8192];
        ex_json_escape(esc, sizeof esc, sv->fwd[i]);
        k += (size_t)snprintf(b + k, cap - k, "%s\"%s\"", i ? ", " : "", esc);
    }
    /* M1: the blocks (0: one grid) and, where cvr render refused the band on the blocks, its
     * message (the page then disables the band and box controls and shows it), else null */
    char esc[2100];
    const int refused = sv->blocks && sv->cells_refused[0];
    ex_json_escape(esc, sizeof esc, sv->cells_refused);
    snprintf(b + k, cap - k, "], \"blocks\": %d, \"cells_refused\": %s%s%s}", sv->blocks, refused ? "\"" : "",
             refused ? esc : "null", refused ? "\"" : "");
    r->body = (unsigned char *)b;
    r->len = strlen(b);
    r->code = 200;
    r->type = "application/json";
}

/* /api/histogram, /api/presets: JSON made once at start */
static void api_static(const char *json, reply *r)
{
    size_t n = json ? strlen(json) : 0;
    if (!json || !(r->body = malloc(n + 1))) { reply_json_error(r, 500, "out of memory"); return; }
    memcpy(r->body, json, n);
    r->len = n;
    r->code = 200;
    r->type = "application/json";
}

/* H1: HIST_BINS bins of equal width over [min, max] of the active scalar, every point counted once:
 * bin = floor((s - min) / (max - min) * HIST_BINS), computed in double and clamped to the last
 * bin (s = max falls in it); a constant scalar puts every point in bin 0. NULL on no memory. */
/* H1 over n grids (M1: every block of a multi-block input, over the range of them all, as cvr
 * render's transfer function spans it: cvr_multiblock_scalar_range); points counted once a block */
static char *histogram_json(const cvr_grid *const *gs, int n, double lo, double hi)
{
    size_t counts[HIST_BINS] = {0}, np = 0;
    for (int k = 0; k < n; k++) {
        const cvr_grid *g = gs[k];
        const double *v = cvr_grid_scalar_const(g);
        size_t m = cvr_grid_num_points(g);
        np += m;
        for (size_t i = 0; v && i < m; i++) {
            double f = hi > lo ? (v[i] - lo) / (hi - lo) * (double)HIST_BINS : 0.0;
            int b = f >= 0.0 ? (f < (double)HIST_BINS ? (int)f : HIST_BINS - 1) : 0; /* (int) truncates: floor for f >= 0 */
            counts[b]++;
        }
    }
    char name[256];
    ex_json_escape(name, sizeof name, cvr_grid_scalar_name(gs[0]));
    size_t cap = 512 + 24 * HIST_BINS;
    char *j = malloc(cap);
    if (!j) return NULL;
    /* %.17g: the doubles exactly, as the page's JavaScript numbers read them back */
    size_t k = (size_t)snprintf(j, cap, "{\"scalar\": \"%s\", \"min\": %.17g, \"max\": %.17g, \"points\": %zu, \"bins\": [", name,
                                lo, hi, np);
    for (int b = 0; b < HIST_BINS; b++) k += (size_t)snprintf(j + k, cap - k, "%s%zu", b ? ", " : "", counts[b]);
    snprintf(j + k, cap - k, "]}");
    return j;
}

/* --presets FILE: its text and {"file": F, "presets": [names]} (the names cvr_tf_list_presets gives
 * that it can read; each selects one with preset=NAME). 0, or -1 printed. */
static int load_presets(const char *sub, server *sv, const char *path)
{
    cvr_ctx *ctx = NULL;
    char *list = NULL;
    if (cli_ctx_create(&ctx) != CVR_OK) { cli_error(sub, "out of memory"); return -1; }
    if (cvr_tf_list_presets(ctx, path, &list)) {
        cli_error(sub, "--presets: %s", cvr_ctx_errmsg(ctx));
        cvr_ctx_destroy(ctx);
        return -1;
    }
    cvr_ctx_destroy(ctx);
    size_t n = 0;
    sv->presets_text = (char *)read_all(path, &n);
    size_t cap = 2 * strlen(list) + 2 * strlen(path) + 64;
    sv->presets_json = malloc(cap);
    if (!sv->presets_text || !sv->presets_json) { free(list); cli_error(sub, "--presets: cannot read '%s'", path); return -1; }
    sv->presets_len = n;
    sv->presets_path = path;
    char esc[8192];
    ex_json_escape(esc, sizeof esc, path);
    size_t k = (size_t)snprintf(sv->presets_json, cap, "{\"file\": \"%s\", \"presets\": [", esc);
    int first = 1;
    for (char *line = list; line && *line;) { /* PV10: NAME<TAB>COLORSPACE<TAB>read|refused: ... */
        char *nl = strchr(line, '\n'), *tab = strchr(line, '\t');
        if (nl) *nl = 0;
        if (tab && strstr(tab, "\tread")) {
            *tab = 0;
            ex_json_escape(esc, sizeof esc, line);
            k += (size_t)snprintf(sv->presets_json + k, cap - k, "%s\"%s\"", first ? "" : ", ", esc);
            first = 0;
        }
        line = nl ? nl + 1 : NULL;
    }
    snprintf(sv->presets_json + k, cap - k, "]}");
    free(list);
    return 0;
}

/* W1: warm renderers. Before the URL is printed, the session makes the renderer of the page's
 * preview (depthless) and of its first method (incoherent, with the band index of §4) by one tiny
 * render each (16x16, thrown away), so that neither the first preview nor the first band move pays
 * for a construction; cmd_render.c keeps one renderer per method (S2), so none is made twice.
 * The renderers and the band index are pure functions of the grid (and a view is set afresh for
 * the next camera): later bytes are unchanged. A failure here is not reported: the request that
 * needs the renderer gets the same error, with the CLI's message. On a multi-block input (M1) no
 * renderer is kept (S7 of cmd_render.c), only each block's band index (MB9); should the band be
 * refused there, that message is kept as the page's reason for the controls it disables. */
static void warm_up(server *sv)
{
    static char *const dl[] = {"render", "--method=depthless", "--size=16x16", NULL};
    static char *const inc[] = {"render", "--method=incoherent", "--size=16x16", "--band=0.5,0.1", NULL};
    char *const *runs[] = {dl, inc};
    char msg[1024];
    const double t0 = now_s();
    for (size_t i = 0; i < sizeof runs / sizeof runs[0]; i++) {
        char *argv[8];
        int n = 0;
        while (runs[i][n]) { argv[n] = runs[i][n]; n++; }
        argv[n] = NULL;
        unsigned char *out = NULL;
        size_t len = 0;
        cli_error_capture(msg, sizeof msg);
        int rc = cli_render_session_png(sv->session, n, argv, 0, &out, &len);
        cli_error_capture(NULL, 0);
        free(out);
        /* M1: a band refused on a multi-block input: that message is the page's reason */
        if (rc && sv->blocks && runs[i] == inc) snprintf(sv->cells_refused, sizeof sv->cells_refused, "%s", msg);
        if (sv->verbose) fprintf(stderr, "cvr explore: warm-up %s %s\n", argv[1], rc ? msg : "made");
    }
    if (sv->verbose) fprintf(stderr, "cvr explore: warm-up %.1f ms\n", 1e3 * (now_s() - t0));
}

/* ---- the HTTP layer ---- */

static enum MHD_Result send_reply(struct MHD_Connection *c, server *sv, reply *r)
{
    struct MHD_Response *resp =
        mhd.create_response_from_buffer(r->len, r->body ? r->body : (void *)"", r->body ? MHD_RESPMEM_MUST_FREE : MHD_RESPMEM_PERSISTENT);
    if (!resp) { free(r->body); return MHD_NO; }
    mhd.add_response_header(resp, "Content-Type", r->type ? r->type : "application/json");
    mhd.add_response_header(resp, "Cache-Control", "no-store");
    mhd.add_response_header(resp, "X-Content-Type-Options", "nosniff");
    mhd.add_response_header(resp, "Referrer-Policy", "no-referrer");
    mhd.add_response_header(resp, "X-Frame-Options", "DENY");
    if (r->extra_name) mhd.add_response_header(resp, r->extra_name, r->extra_value);
    if (r->time_ms[0]) mhd.add_response_header(resp, "X-Cvr-Time-Ms", r->time_ms);
    if (r->set_cookie) {
        char ck[160];
        snprintf(ck, sizeof ck, "%s=%s; Path=/; HttpOnly; SameSite=Strict", sv->cookie_name, sv->guard.token);
        mhd.add_response_header(resp, "Set-Cookie", ck);
        mhd.add_response_header(resp, "Content-Security-Policy",
                                "default-src 'none'; img-src 'self' blob:; style-src 'unsafe-inline'; "
                                "script-src 'unsafe-inline'; connect-src 'self'; base-uri 'none'; form-action 'none'");
    }
    enum MHD_Result ret = mhd.queue_response(c, r->code, resp);
    mhd.destroy_response(resp);
    return ret;
}

static enum MHD_Result handle(void *cls, struct MHD_Connection *c, const char *url, const char *method,
                              const char *version, const char *upload_data, size_t *upload_data_size, void **con_cls)
{
    (void)version;
    (void)upload_data;
    server *sv = cls;
    static const int first = 1; /* a constant marker: the first call of a request */
    reply r = {0, NULL, NULL, 0, 0, NULL, {0}, {0}};
    /* E5: GET only, no request bodies: refused on the first call, before a body is read */
    if (strcmp(method, "GET") != 0 && strcmp(method, "HEAD") != 0) {
        reply_json_error(&r, 405, "only GET");
        return send_reply(c, sv, &r);
    }
    const char *clen = mhd.lookup_connection_value(c, MHD_HEADER_KIND, "Content-Length");
    if (*upload_data_size != 0 || (clen && strcmp(clen, "0") != 0) ||
        mhd.lookup_connection_value(c, MHD_HEADER_KIND, "Transfer-Encoding")) {
        *upload_data_size = 0;
        reply_json_error(&r, 413, "request bodies are not accepted");
        return send_reply(c, sv, &r);
    }
    if (*con_cls == NULL) {
        *con_cls = (void *)&first;
        return MHD_YES;
    }
    const double t0 = now_s();
    char why[256];
    /* E1, E2 (explore_request.c) */
    int g = ex_guard_check(&sv->guard, mhd.lookup_connection_value(c, MHD_HEADER_KIND, "Host"),
                           mhd.lookup_connection_value(c, MHD_HEADER_KIND, "Origin"),
                           mhd.lookup_connection_value(c, MHD_GET_ARGUMENT_KIND, "token"),
                           mhd.lookup_connection_value(c, MHD_COOKIE_KIND, sv->cookie_name), why, sizeof why);
    if (g) {
        reply_json_error(&r, (unsigned)g, why);
        return send_reply(c, sv, &r);
    }
    ex_query q = {.n = 0};
    mhd.get_connection_values(c, MHD_GET_ARGUMENT_KIND, collect, &q);
    ex_endpoint e = ex_endpoint_of(url);
    if (q.bad) reply_json_error(&r, 400, q.why);
    else switch (e) {
    case EX_PAGE:
        r.body = malloc(cvr_explore_index_html_len ? cvr_explore_index_html_len : 1);
        if (r.body) {
            memcpy(r.body, cvr_explore_index_html, cvr_explore_index_html_len);
            r.len = cvr_explore_index_html_len;
        }
        r.code = 200;
        r.type = "text/html; charset=utf-8";
        r.set_cookie = 1;
        break;
    case EX_RENDER: api_render(sv, &q, 0, &r); break;
    case EX_ORACLE_PNG: api_render(sv, &q, 1, &r); break;
    case EX_ORACLE: api_oracle(sv, &q, &r); break;
    case EX_HEATMAP: api_heatmap(sv, &q, &r); break;
    case EX_PICK:
    case EX_INFO:
    case EX_CELLS: api_json(sv, &q, e, &r); break;
    case EX_SESSION: api_session(sv, &r); break;
    case EX_HISTOGRAM:
    case EX_PRESETS:
        api_static(e == EX_HISTOGRAM ? sv->hist_json : sv->presets_json ? sv->presets_json : "{\"file\": null, \"presets\": []}",
                   &r);
        break;
    case EX_NONE: reply_json_error(&r, 404, "no such page (the server has only its own)"); break;
    }
    ex_query_free(&q);
    /* W2: the server-side time of the request, from its headers to its answer's bytes (the
     * response not yet sent), in the header X-Cvr-Time-Ms of every request past the guard and, with
     * --verbose, on stderr; milliseconds to one decimal (printf's %.1f: the nearest, ties as the C
     * library rounds the binary value) */
    const double ms = 1e3 * (now_s() - t0);
    snprintf(r.time_ms, sizeof r.time_ms, "%.1f", ms);
    if (sv->verbose) fprintf(stderr, "cvr explore: %s %u %.1f ms\n", url, r.code, ms);
    return send_reply(c, sv, &r);
}

/* E6: the listening socket is made here, before the daemon and its threads start, so that the
 * port (of --port 0) and the Host values that depend on it are known and written first.
 * Close-on-exec: the commands run per request inherit no socket. -1 on failure (errno). */
static int listen_on(int family, const char *addr, unsigned port, unsigned *bound)
{
    struct sockaddr_storage ss;
    socklen_t len;
    memset(&ss, 0, sizeof ss);
    if (family == AF_INET) {
        struct sockaddr_in *a4 = (struct sockaddr_in *)&ss;
        a4->sin_family = AF_INET;
        a4->sin_port = htons((uint16_t)port);
        if (inet_pton(AF_INET, addr, &a4->sin_addr) != 1) return -1;
        len = sizeof *a4;
    } else {
        struct sockaddr_in6 *a6 = (struct sockaddr_in6 *)&ss;
        a6->sin6_family = AF_INET6;
        a6->sin6_port = htons((uint16_t)port);
        if (inet_pton(AF_INET6, addr, &a6->sin6_addr) != 1) return -1;
        len = sizeof *a6;
    }
    int fd = socket(family, SOCK_STREAM | SOCK_CLOEXEC, 0), one = 1;
    if (fd < 0) return -1;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (family == AF_INET6) setsockopt(fd, IPPROTO_IPV6, IPV6_V6ONLY, &one, sizeof one);
    if (bind(fd, (struct sockaddr *)&ss, len) != 0 || listen(fd, 64) != 0) {
        int e = errno;
        close(fd);
        errno = e;
        return -1;
    }
    len = sizeof ss;
    if (getsockname(fd, (struct sockaddr *)&ss, &len) != 0) {
        close(fd);
        return -1;
    }
    *bound = ntohs(family == AF_INET ? ((struct sockaddr_in *)&ss)->sin_port : ((struct sockaddr_in6 *)&ss)->sin6_port);
    return fd;
}

static struct MHD_Daemon *start(server *sv, int fd, int family)
{
    unsigned flags = MHD_USE_INTERNAL_POLLING_THREAD | MHD_USE_THREAD_PER_CONNECTION | (family == AF_INET6 ? MHD_USE_IPv6 : 0);
    /* E5: bounded requests: 16 KiB per connection for the request line and headers, 32
     * connections, 60 s idle */
    return mhd.start_daemon(flags, 0, NULL, NULL, handle, sv, MHD_OPTION_LISTEN_SOCKET, (MHD_socket)fd,
                            MHD_OPTION_CONNECTION_MEMORY_LIMIT, (size_t)16384, MHD_OPTION_CONNECTION_LIMIT,
                            (unsigned)32, MHD_OPTION_CONNECTION_TIMEOUT, (unsigned)60, MHD_OPTION_END);
}

int cmd_explore(int argc, char **argv)
{
    static const struct option longopts[] = {CLI_GRID_LONGOPTS,
                                             CLI_LIMITS_LONGOPTS,
                                             {"port", required_argument, 0, OPT_PORT},
                                             {"listen", required_argument, 0, OPT_LISTEN},
                                             {"open", no_argument, 0, OPT_OPEN},
                                             {"verbose", no_argument, 0, OPT_VERBOSE},
                                             {"presets", required_argument, 0, OPT_PRESETS},
                                             {"help", no_argument, 0, 'h'},
                                             {0, 0, 0, 0}};
    const char *sub = "explore";
    cli_grid_args ga = CLI_GRID_ARGS_INIT;
    server *sv = calloc(1, sizeof *sv);
    int port = 0, open_it = 0, c, rc = 2;
    const char *listen_addr = NULL, *presets = NULL;
    struct MHD_Daemon *d4 = NULL, *d6 = NULL;
    if (!sv) { cli_error(sub, "out of memory"); return 2; }
    for (int i = 0; i < NSLOTS; i++) pthread_mutex_init(&sv->slots[i].mu, NULL);
    pthread_mutex_init(&sv->render_mu, NULL);
    pthread_mutex_init(&sv->heat_mu, NULL);
    optind = 1;
    opterr = 0;
    while ((c = cli_getopt(sub, argc, argv, "", longopts, NULL)) != -1) {
        int r = cli_grid_option(sub, c, optarg, &ga);
        if (!r) r = cli_limits_option(sub, c, optarg);
        if (r < 0) goto out;
        if (r > 0) { /* kept for the commands run per request, as --name=value */
            const char *name = NULL;
            for (int k = 0; longopts[k].name; k++)
                if (longopts[k].val == c) name = longopts[k].name;
            size_t n = strlen(name ? name : "") + strlen(optarg) + 4;
            char *s = name && sv->nfwd < MAX_FWD ? malloc(n) : NULL;
            if (!s) { cli_error(sub, "too many options"); goto out; }
            snprintf(s, n, "--%s=%s", name, optarg);
            sv->fwd[sv->nfwd++] = s;
            continue;
        }
        switch (c) {
        case OPT_PORT:
            if (cli_parse_int(sub, "--port", optarg, 0, 65535, &port)) goto out;
            break;
        case OPT_LISTEN: listen_addr = optarg; break;
        case OPT_OPEN: open_it = 1; break;
        case OPT_VERBOSE: sv->verbose = 1; break;
        case OPT_PRESETS: presets = optarg; break;
        case 'h': help_explore(stdout); rc = 0; goto out;
        default: rc = cli_unhandled(sub, c); goto out;
        }
    }
    if (optind < argc) { cli_error(sub, "unexpected argument '%s'", argv[optind]); goto out; }
    int fam = 0;
    if (listen_addr) {
        unsigned char buf[16];
        fam = inet_pton(AF_INET, listen_addr, buf) == 1 ? AF_INET : inet_pton(AF_INET6, listen_addr, buf) == 1 ? AF_INET6 : 0;
        if (!fam) { cli_error(sub, "--listen: expected an IPv4 or IPv6 address, got '%s'", listen_addr); goto out; }
        if (!strcmp(listen_addr, "0.0.0.0") || (fam == AF_INET6 && !memcmp(buf, in6addr_any.s6_addr, 16))) {
            cli_error(sub, "--listen %s: a wildcard address is refused (the Host check needs the one address the "
                           "page is reached by): name the interface's address", listen_addr);
            goto out;
        }
    }
    { /* the grid is loaded once, here (a bad one is an error now), and held for every render (E7) */
        cvr_grid *g = NULL;
        cvr_multiblock *mb = NULL; /* M1: a PLOT3D multi-grid file or a .vtm: every block */
        if (cli_load_grid_or_blocks(sub, &ga, &g, &mb)) goto out;
        if (mb) {
            const int nb = cvr_multiblock_num_blocks(mb);
            const cvr_grid **gs = malloc((size_t)nb * sizeof *gs);
            double lo, hi;
            cvr_multiblock_scalar_range(mb, &lo, &hi);
            for (int b = 0; gs && b < nb; b++) gs[b] = cvr_multiblock_block(mb, b);
            sv->hist_json = gs ? histogram_json(gs, nb, lo, hi) : NULL;
            free(gs);
            if (!sv->hist_json) { cvr_multiblock_destroy(mb); cli_error(sub, "out of memory"); goto out; }
            sv->blocks = nb;
            if (cli_render_session_create_blocks(sub, mb, &sv->session)) goto out;
        } else {
            double lo, hi;
            cvr_grid_scalar_range(g, &lo, &hi);
            const cvr_grid *one[1] = {g};
            if (!(sv->hist_json = histogram_json(one, 1, lo, hi))) { cvr_grid_destroy(g); cli_error(sub, "out of memory"); goto out; }
            if (cli_render_session_create(sub, g, &sv->session)) goto out;
        }
        warm_up(sv);
    }
    if (presets && load_presets(sub, sv, presets)) goto out;
    ssize_t n = readlink("/proc/self/exe", sv->exe, sizeof sv->exe - 1);
    if (n <= 0 || (size_t)n >= sizeof sv->exe - 1) { cli_error(sub, "cannot find the cvr binary (/proc/self/exe)"); goto out; }
    sv->exe[n] = 0;
    unsigned char rnd[EX_TOKEN_HEX / 2];
    if (getrandom(rnd, sizeof rnd, 0) != (ssize_t)sizeof rnd) { cli_error(sub, "cannot read random bytes for the token"); goto out; }
    for (int i = 0; i < EX_TOKEN_HEX / 2; i++) snprintf(sv->guard.token + 2 * i, 3, "%02x", rnd[i]);
    sv->tmp = getenv("TMPDIR");
    if (!sv->tmp || !*sv->tmp) sv->tmp = "/tmp";

    /* E6: SIGINT/SIGTERM/SIGHUP are taken by sigwait below: blocked here, before any thread */
    sigset_t stop;
    sigemptyset(&stop);
    sigaddset(&stop, SIGINT);
    sigaddset(&stop, SIGTERM);
    sigaddset(&stop, SIGHUP);
    pthread_sigmask(SIG_BLOCK, &stop, NULL);
    unsigned p = 0, p6 = 0;
    int fd4 = -1, fd6 = -1;
    if (mhd_open(sub)) goto out;
    if (listen_addr) {
        fd4 = listen_on(fam, listen_addr, (unsigned)port, &p);
        if (fd4 < 0) { cli_error(sub, "cannot listen on %s port %d: %s", listen_addr, port, strerror(errno)); goto out; }
        snprintf(sv->guard.hosts[sv->guard.nhosts++], sizeof sv->guard.hosts[0], fam == AF_INET6 ? "[%s]:%u" : "%s:%u", listen_addr, p);
    } else {
        fam = AF_INET;
        fd4 = listen_on(AF_INET, "127.0.0.1", (unsigned)port, &p);
        if (fd4 < 0) { cli_error(sub, "cannot listen on 127.0.0.1 port %d: %s", port, strerror(errno)); goto out; }
        fd6 = listen_on(AF_INET6, "::1", p, &p6); /* the same port on ::1, where the machine has IPv6 */
        snprintf(sv->guard.hosts[sv->guard.nhosts++], sizeof sv->guard.hosts[0], "127.0.0.1:%u", p);
        snprintf(sv->guard.hosts[sv->guard.nhosts++], sizeof sv->guard.hosts[0], "[::1]:%u", p);
    }
    snprintf(sv->guard.hosts[sv->guard.nhosts++], sizeof sv->guard.hosts[0], "localhost:%u", p);
    snprintf(sv->cookie_name, sizeof sv->cookie_name, "cvr_explore_%u", p);
    d4 = start(sv, fd4, fam);
    if (!d4) {
        close(fd4);
        if (fd6 >= 0) close(fd6);
        cli_error(sub, "cannot start the HTTP server");
        goto out;
    }
    if (fd6 >= 0 && !(d6 = start(sv, fd6, AF_INET6))) close(fd6);
    char url[256];
    snprintf(url, sizeof url, "http://%s/?token=%s", sv->guard.hosts[0], sv->guard.token);
    if (listen_addr)
        printf("cvr explore: listening on %s port %u: anyone who can reach that address and has the token can use "
               "the page and read its images\n", listen_addr, p);
    else
        printf("cvr explore: listening on 127.0.0.1%s port %u (this machine only)\n", d6 ? " and ::1" : "", p);
    printf("cvr explore: open %s\n", url);
    printf("cvr explore: Ctrl-C stops it\n");
    fflush(stdout);
    if (open_it) {
        pid_t op;
        char *oargv[] = {"xdg-open", url, NULL};
        posix_spawnattr_t at;
        sigset_t none;
        sigemptyset(&none);
        posix_spawnattr_init(&at);
        posix_spawnattr_setsigmask(&at, &none);
        posix_spawnattr_setflags(&at, POSIX_SPAWN_SETSIGMASK);
        if (posix_spawnp(&op, "xdg-open", NULL, &at, oargv, environ) != 0)
            cli_error(sub, "--open: cannot run xdg-open; open the URL above yourself");
        else {
            int st;
            waitpid(op, &st, 0);
        }
        posix_spawnattr_destroy(&at);
    }
    int sig = 0;
    sigwait(&stop, &sig);
    printf("cvr explore: stopped (signal %d)\n", sig);
    for (int i = 0; i < NSLOTS; i++) slot_begin(sv, i); /* no render outlives the server */
    rc = 0;
out:
    if (d6) mhd.stop_daemon(d6);
    if (d4) mhd.stop_daemon(d4);
    for (int i = 0; i < sv->nfwd; i++) free(sv->fwd[i]);
    for (int i = 0; i < NSLOTS; i++) pthread_mutex_destroy(&sv->slots[i].mu);
    cli_render_session_destroy(sv->session);
    free(sv->heat);
    free(sv->presets_text);
    free(sv->presets_json);
    free(sv->hist_json);
    pthread_mutex_destroy(&sv->render_mu);
    pthread_mutex_destroy(&sv->heat_mu);
    free(sv);
    return rc;
}
