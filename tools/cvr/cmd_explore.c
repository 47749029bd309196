/* cmd_explore.c — `cvr explore GRID-OPTIONS [--port N] [--listen ADDR] [--open]` (issue 30, first
 * slice): a local web page for the paper's interactive exploration (§4's band, §5's box, picking,
 * the oracle beside the render), served by libmicrohttpd. Every image and JSON answer is made by
 * this same binary run as `cvr render`, `cvr pick`, `cvr info` or `cvr diff` with the grid options
 * of the command line and the request's options: the bytes are those of the CLI by construction,
 * its option parsing and messages included. Security: loopback only unless --listen, a random
 * token on every request (query or cookie), Host and Origin checked, no CORS, built-in assets only,
 * bounded requests, and per endpoint the latest request wins (an older running one is killed and
 * answered 409). Omits: holding the grid in memory between requests, the transfer-function editor,
 * the heatmap beside the oracle. */
#define _GNU_SOURCE
#include "cli_view.h"
#include "explore_assets.h"
#include <arpa/inet.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <microhttpd.h>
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
#include <unistd.h>

extern char **environ;

void help_explore(FILE *out)
{
    fprintf(out,
            "usage: cvr explore (--xyz FILE [--q FILE] [--function N] | --grid NAME[:NIxNJxNK] |\n"
            "                    --grid-file FILE [--array NAME]) [--port N] [--listen ADDR] [--open]\n"
            "                   [limits]\n\n"
            "Serves a local web page to explore the grid as the paper's users did: orbit\n"
            "and zoom; the method, blend, framebuffer and vertex colour; the band of section\n"
            "4 (centre, width, play); the box of section 5; a click for cvr pick's rows; the\n"
            "oracle beside the render with its RMSE; and the cvr render line of every image.\n"
            "Prints the page's URL (with a random token) and serves until interrupted.\n\n" CLI_GRID_HELP
            "server:\n"
            "  --port N           TCP port, 0 = any free one (default 0); the URL says which\n"
            "  --listen ADDR      listen on this one address (IPv4 or IPv6, not a wildcard)\n"
            "                     instead of 127.0.0.1 and ::1: everyone who can reach it\n"
            "                     and has the token can use the page\n"
            "  --open             open the URL with xdg-open\n\n"
            "The HTTP API (GET only; every request needs the token, ?token=T or the page's\n"
            "cookie): /api/render.png?OPTS, the PNG cvr render writes for OPTS (its long\n"
            "options as query parameters: method=incoherent&azimuth=40&origins);\n"
            "/api/pick?x=X&y=Y&OPTS, the JSON of cvr pick; /api/info, the JSON of cvr info;\n"
            "/api/oracle?OPTS, the metrics of cvr diff (RGB) of the render against the oracle\n"
            "of the same view; /api/oracle.png?OPTS, the oracle's image; /api/session, the\n"
            "grid options. Errors: 400 with {\"error\": \"<the CLI's message>\"}; 403 without\n"
            "the token or with a foreign Host or Origin; 409 for a request superseded by a\n"
            "newer one. See docs/explore.md.\n\n" CLI_LIMITS_HELP
            "\nexit status: 0 after an interrupt, 2 usage or input error\n");
}

enum { OPT_PORT = 0x5000, OPT_LISTEN, OPT_OPEN };
enum { MAX_FWD = 24, MAX_QUERY = 48, MAX_KEY = 32, MAX_VALUE = 512, MAX_HOSTS = 4, TOKEN_HEX = 32 };
enum { SLOT_RENDER, SLOT_PICK, SLOT_ORACLE, SLOT_ORACLE_PNG, SLOT_INFO, NSLOTS };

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
    char token[TOKEN_HEX + 1];
    char cookie_name[32];
    char hosts[MAX_HOSTS][80]; /* E2: the Host values accepted */
    int nhosts;
    const char *tmp;
    slot slots[NSLOTS];
} server;

/* ---- small helpers ---- */

static void json_escape(char *dst, size_t n, const char *s)
{
    size_t k = 0;
    for (const unsigned char *p = (const unsigned char *)s; *p && k + 7 < n; p++) {
        if (*p == '"' || *p == '\\') { dst[k++] = '\\'; dst[k++] = (char)*p; }
        else if (*p == '\n') { dst[k++] = '\\'; dst[k++] = 'n'; }
        else if (*p < 0x20) k += (size_t)snprintf(dst + k, n - k, "\\u%04x", *p);
        else dst[k++] = (char)*p;
    }
    dst[k] = 0;
}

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
} reply;

static void reply_json_error(reply *r, unsigned code, const char *msg)
{
    char esc[4096];
    json_escape(esc, sizeof esc, msg);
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

/* ---- the request's options ---- */

typedef struct query {
    int n, bad;
    char key[MAX_QUERY][MAX_KEY + 1];
    char *val[MAX_QUERY]; /* NULL: given without '=' */
    char why[256];
} query;

static enum MHD_Result collect(void *cls, enum MHD_ValueKind kind, const char *key, const char *value)
{
    (void)kind;
    query *q = cls;
    if (q->bad) return MHD_NO;
    if (q->n == MAX_QUERY) { q->bad = 1; snprintf(q->why, sizeof q->why, "more than %d query parameters", MAX_QUERY); return MHD_NO; }
    size_t kl = strlen(key);
    if (kl == 0 || kl > MAX_KEY) { q->bad = 1; snprintf(q->why, sizeof q->why, "a query parameter name is empty or longer than %d", MAX_KEY); return MHD_NO; }
    for (size_t i = 0; i < kl; i++)
        if (!((key[i] >= 'a' && key[i] <= 'z') || (key[i] >= '0' && key[i] <= '9') || key[i] == '-')) {
            q->bad = 1;
            snprintf(q->why, sizeof q->why, "query parameter names are cvr render's long options (a-z, 0-9, -)");
            return MHD_NO;
        }
    if (value && strlen(value) > MAX_VALUE) { q->bad = 1; snprintf(q->why, sizeof q->why, "%s: value longer than %d", key, MAX_VALUE); return MHD_NO; }
    memcpy(q->key[q->n], key, kl + 1);
    q->val[q->n] = value ? strdup(value) : NULL;
    if (value && !q->val[q->n]) { q->bad = 1; snprintf(q->why, sizeof q->why, "out of memory"); return MHD_NO; }
    q->n++;
    return MHD_YES;
}

static void query_free(query *q)
{
    for (int i = 0; i < q->n; i++) free(q->val[i]);
}

/* E3: what a request may not set. Grid (and limits) come from the command line only; no path
 * from a request reaches the file system; what prints instead of drawing is not an image. */
static const char *refused_why(const char *k)
{
    static const char *const grid[] = {"xyz", "q", "function", "grid", "grid-file", "array"};
    static const char *const files[] = {"o", "output", "tf", "preset", "float-out", "lost-map", "compare", "heatmap"};
    static const char *const prints[] = {"help", "stats", "timings", "band-cycle", "list-cells", "json"};
    for (size_t i = 0; i < sizeof grid / sizeof grid[0]; i++)
        if (!strcmp(k, grid[i])) return "grid options come from the cvr explore command line only";
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++)
        if (!strcmp(k, files[i])) return "a request names no file (the grid and its files are the command line's)";
    for (size_t i = 0; i < sizeof prints / sizeof prints[0]; i++)
        if (!strcmp(k, prints[i])) return "it prints text rather than an image";
    if (!strncmp(k, "max-", 4)) return "limits come from the cvr explore command line only";
    return NULL;
}

/* the options of cvr render without an argument */
static int is_flag(const char *k) { return !strcmp(k, "origins"); }

/* the keys the oracle keeps (the rest describe the projection) */
static int oracle_key(const char *k)
{
    static const char *const keep[] = {"azimuth", "elevation", "roll",    "zoom",      "perspective", "size",
                                       "eye",     "look-at",   "up",      "intensity", "opacity",     "background",
                                       "threads", "unit-distance"};
    for (size_t i = 0; i < sizeof keep / sizeof keep[0]; i++)
        if (!strcmp(k, keep[i])) return 1;
    return 0;
}

typedef struct argvb {
    char *v[MAX_FWD + MAX_QUERY + 16];
    char *own[MAX_QUERY + 8]; /* what to free */
    int n, nown;
} argvb;

static void av_add(argvb *a, char *s) { if (a->n < (int)(sizeof a->v / sizeof a->v[0]) - 1) a->v[a->n++] = s; a->v[a->n] = NULL; }
static void av_own(argvb *a, char *s) { av_add(a, s); if (s && a->nown < (int)(sizeof a->own / sizeof a->own[0])) a->own[a->nown++] = s; }
static void av_free(argvb *a) { for (int i = 0; i < a->nown; i++) free(a->own[i]); a->n = a->nown = 0; }

/* E3: argv = exe SUB [head...] GRID-AND-LIMITS q's options as --key=value (--key for a flag).
 * mode 0: every option but the refused; 1: the oracle's; 2: as 0 with x and y taken out.
 * -1 with the message in why. */
static int build_argv(server *sv, argvb *a, const char *sub, const query *q, int mode, char *why, size_t nwhy)
{
    a->n = a->nown = 0;
    av_add(a, sv->exe);
    av_add(a, (char *)sub);
    if (mode == 2) {
        const char *x = NULL, *y = NULL;
        for (int i = 0; i < q->n; i++) {
            if (!strcmp(q->key[i], "x")) x = q->val[i];
            if (!strcmp(q->key[i], "y")) y = q->val[i];
        }
        if (!x || !y || !*x || !*y || *x == '-' || *y == '-') {
            snprintf(why, nwhy, "/api/pick needs x=X&y=Y (the pixel, from the top left)");
            return -1;
        }
        av_own(a, strdup(x));
        av_own(a, strdup(y));
    }
    for (int i = 0; i < sv->nfwd; i++) av_add(a, sv->fwd[i]);
    for (int i = 0; i < q->n; i++) {
        const char *k = q->key[i];
        if (!strcmp(k, "token") || !strcmp(k, "_")) continue; /* the server's own */
        if (mode == 2 && (!strcmp(k, "x") || !strcmp(k, "y"))) continue;
        const char *w = refused_why(k);
        if (w) { snprintf(why, nwhy, "%s: not accepted from a request (%s)", k, w); return -1; }
        if (mode == 1 && !oracle_key(k)) continue;
        char *s;
        if (is_flag(k)) {
            if (q->val[i] && *q->val[i] && strcmp(q->val[i], "1") != 0) {
                snprintf(why, nwhy, "%s: a flag takes no value but 1", k);
                return -1;
            }
            size_t n = strlen(k) + 3;
            s = malloc(n);
            if (s) snprintf(s, n, "--%s", k);
        } else {
            if (!q->val[i]) { snprintf(why, nwhy, "%s: needs a value (%s=...)", k, k); return -1; }
            size_t n = strlen(k) + strlen(q->val[i]) + 4;
            s = malloc(n);
            if (s) snprintf(s, n, "--%s=%s", k, q->val[i]);
        }
        if (!s) { snprintf(why, nwhy, "out of memory"); return -1; }
        av_own(a, s);
    }
    return 0;
}

/* ---- the endpoints ---- */

/* run one CLI command into dir/OUT (stdout to dir/stdout); r filled on failure. RUN_* */
static int run_cli(server *sv, int si, unsigned long gen, argvb *a, const char *dir, const char *stdout_name, reply *r)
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

static void api_render(server *sv, const query *q, int oracle_png, reply *r)
{
    argvb a;
    char why[512], dir[4096], png[4352];
    if (build_argv(sv, &a, "render", q, oracle_png ? 1 : 0, why, sizeof why)) {
        av_free(&a);
        reply_json_error(r, 400, why);
        return;
    }
    if (scratch_make(sv, dir, sizeof dir)) { av_free(&a); reply_json_error(r, 500, "cannot make a scratch folder"); return; }
    snprintf(png, sizeof png, "%s/image.png", dir);
    if (oracle_png) av_add(&a, "--method=raycast");
    av_add(&a, "-o");
    av_add(&a, png);
    const int si = oracle_png ? SLOT_ORACLE_PNG : SLOT_RENDER;
    unsigned long gen = slot_begin(sv, si);
    if (run_cli(sv, si, gen, &a, dir, "stdout", r) == RUN_OK)
        reply_file(r, png, "image/png");
    av_free(&a);
    scratch_remove(dir);
}

static void api_oracle(server *sv, const query *q, reply *r)
{
    argvb a, b;
    char why[512], dir[4096], png[4352], exr[4352];
    if (build_argv(sv, &a, "render", q, 0, why, sizeof why) || build_argv(sv, &b, "render", q, 1, why, sizeof why)) {
        av_free(&a);
        av_free(&b);
        reply_json_error(r, 400, why);
        return;
    }
    if (scratch_make(sv, dir, sizeof dir)) {
        av_free(&a);
        av_free(&b);
        reply_json_error(r, 500, "cannot make a scratch folder");
        return;
    }
    snprintf(png, sizeof png, "%s/render.png", dir);
    snprintf(exr, sizeof exr, "%s/truth.exr", dir);
    av_add(&a, "-o");
    av_add(&a, png);
    av_add(&b, "--method=raycast");
    av_add(&b, "-o");
    av_add(&b, exr);
    unsigned long gen = slot_begin(sv, SLOT_ORACLE);
    if (run_cli(sv, SLOT_ORACLE, gen, &a, dir, "stdout", r) == RUN_OK &&
        run_cli(sv, SLOT_ORACLE, gen, &b, dir, "stdout", r) == RUN_OK) {
        /* `cvr diff` exits 1 when the images differ (threshold 0): a result, not an error */
        argvb d = {.n = 0};
        av_add(&d, sv->exe);
        av_add(&d, "diff");
        av_add(&d, png);
        av_add(&d, exr);
        av_add(&d, "--channels");
        av_add(&d, "rgb");
        av_add(&d, "--json");
        char outp[4352], errp[4352];
        snprintf(outp, sizeof outp, "%s/diff.json", dir);
        snprintf(errp, sizeof errp, "%s/stderr", dir);
        int status = 0, rc = run_child(sv, SLOT_ORACLE, gen, d.v, outp, errp, &status);
        if (rc == RUN_SUPERSEDED) reply_json_error(r, 409, "superseded by a newer request");
        else if (rc == RUN_ERROR) reply_json_error(r, 500, "cannot start the cvr command");
        else if (status == 0 || status == 1) reply_file(r, outp, "application/json");
        else reply_cli_error(r, errp, status);
    }
    av_free(&a);
    av_free(&b);
    scratch_remove(dir);
}

static void api_json(server *sv, const query *q, int pick, reply *r)
{
    argvb a;
    char why[512], dir[4096], outp[4352];
    query empty = {.n = 0};
    if (!pick) {
        for (int i = 0; i < q->n; i++)
            if (strcmp(q->key[i], "token") != 0 && strcmp(q->key[i], "_") != 0) {
                reply_json_error(r, 400, "/api/info takes no options");
                return;
            }
        q = &empty;
    }
    if (build_argv(sv, &a, pick ? "pick" : "info", q, pick ? 2 : 0, why, sizeof why)) {
        av_free(&a);
        reply_json_error(r, 400, why);
        return;
    }
    if (scratch_make(sv, dir, sizeof dir)) { av_free(&a); reply_json_error(r, 500, "cannot make a scratch folder"); return; }
    av_add(&a, "--json");
    snprintf(outp, sizeof outp, "%s/out.json", dir);
    int si = pick ? SLOT_PICK : SLOT_INFO;
    unsigned long gen = slot_begin(sv, si);
    if (run_cli(sv, si, gen, &a, dir, "out.json", r) == RUN_OK) reply_file(r, outp, "application/json");
    av_free(&a);
    scratch_remove(dir);
}

static void api_session(server *sv, reply *r)
{
    size_t cap = 256;
    for (int i = 0; i < sv->nfwd; i++) cap += 2 * strlen(sv->fwd[i]) + 16;
    char *b = malloc(cap);
    if (!b) { reply_json_error(r, 500, "out of memory"); return; }
    size_t k = (size_t)snprintf(b, cap, "{\"grid_args\": [");
    for (int i = 0; i < sv->nfwd; i++) {
        char esc[8192];
        json_escape(esc, sizeof esc, sv->fwd[i]);
        k += (size_t)snprintf(b + k, cap - k, "%s\"%s\"", i ? ", " : "", esc);
    }
    snprintf(b + k, cap - k, "]}");
    r->body = (unsigned char *)b;
    r->len = strlen(b);
    r->code = 200;
    r->type = "application/json";
}

/* ---- the HTTP layer ---- */

/* E1: constant time, so the token cannot be guessed a character at a time */
static int token_ok(const server *sv, const char *t)
{
    if (!t || strlen(t) != TOKEN_HEX) return 0;
    unsigned char d = 0;
    for (int i = 0; i < TOKEN_HEX; i++) d |= (unsigned char)(t[i] ^ sv->token[i]);
    return d == 0;
}

static int host_ok(const server *sv, const char *host)
{
    if (!host) return 0;
    for (int i = 0; i < sv->nhosts; i++)
        if (!strcasecmp(host, sv->hosts[i])) return 1;
    return 0;
}

static int origin_ok(const server *sv, const char *origin)
{
    if (!origin) return 1; /* same-origin GETs carry none */
    if (strncasecmp(origin, "http://", 7) != 0) return 0;
    return host_ok(sv, origin + 7);
}

static enum MHD_Result send_reply(struct MHD_Connection *c, server *sv, reply *r)
{
    struct MHD_Response *resp =
        MHD_create_response_from_buffer(r->len, r->body ? r->body : (void *)"", r->body ? MHD_RESPMEM_MUST_FREE : MHD_RESPMEM_PERSISTENT);
    if (!resp) { free(r->body); return MHD_NO; }
    MHD_add_response_header(resp, "Content-Type", r->type ? r->type : "application/json");
    MHD_add_response_header(resp, "Cache-Control", "no-store");
    MHD_add_response_header(resp, "X-Content-Type-Options", "nosniff");
    MHD_add_response_header(resp, "Referrer-Policy", "no-referrer");
    MHD_add_response_header(resp, "X-Frame-Options", "DENY");
    if (r->set_cookie) {
        char ck[160];
        snprintf(ck, sizeof ck, "%s=%s; Path=/; HttpOnly; SameSite=Strict", sv->cookie_name, sv->token);
        MHD_add_response_header(resp, "Set-Cookie", ck);
        MHD_add_response_header(resp, "Content-Security-Policy",
                                "default-src 'none'; img-src 'self' blob:; style-src 'unsafe-inline'; "
                                "script-src 'unsafe-inline'; connect-src 'self'; base-uri 'none'; form-action 'none'");
    }
    enum MHD_Result ret = MHD_queue_response(c, r->code, resp);
    MHD_destroy_response(resp);
    return ret;
}

static enum MHD_Result handle(void *cls, struct MHD_Connection *c, const char *url, const char *method,
                              const char *version, const char *upload_data, size_t *upload_data_size, void **con_cls)
{
    (void)version;
    (void)upload_data;
    server *sv = cls;
    static const int first = 1; /* a constant marker: the first call of a request */
    reply r = {0, NULL, NULL, 0, 0};
    /* E5: GET only, no request bodies: refused on the first call, before a body is read */
    if (strcmp(method, "GET") != 0 && strcmp(method, "HEAD") != 0) {
        reply_json_error(&r, 405, "only GET");
        return send_reply(c, sv, &r);
    }
    const char *clen = MHD_lookup_connection_value(c, MHD_HEADER_KIND, "Content-Length");
    if (*upload_data_size != 0 || (clen && strcmp(clen, "0") != 0) ||
        MHD_lookup_connection_value(c, MHD_HEADER_KIND, "Transfer-Encoding")) {
        *upload_data_size = 0;
        reply_json_error(&r, 413, "request bodies are not accepted");
        return send_reply(c, sv, &r);
    }
    if (*con_cls == NULL) {
        *con_cls = (void *)&first;
        return MHD_YES;
    }
    /* E2: DNS rebinding and cross-origin requests */
    if (!host_ok(sv, MHD_lookup_connection_value(c, MHD_HEADER_KIND, "Host"))) {
        reply_json_error(&r, 403, "Host is not this server's address");
        return send_reply(c, sv, &r);
    }
    if (!origin_ok(sv, MHD_lookup_connection_value(c, MHD_HEADER_KIND, "Origin"))) {
        reply_json_error(&r, 403, "cross-origin requests are refused");
        return send_reply(c, sv, &r);
    }
    /* E1: the token, in the query or the cookie */
    const char *qt = MHD_lookup_connection_value(c, MHD_GET_ARGUMENT_KIND, "token");
    const char *ct = MHD_lookup_connection_value(c, MHD_COOKIE_KIND, sv->cookie_name);
    if (!token_ok(sv, qt) && !token_ok(sv, ct)) {
        reply_json_error(&r, 403, "missing or wrong token (use the URL cvr explore printed)");
        return send_reply(c, sv, &r);
    }
    query q = {.n = 0};
    MHD_get_connection_values(c, MHD_GET_ARGUMENT_KIND, collect, &q);
    if (q.bad) reply_json_error(&r, 400, q.why);
    else if (!strcmp(url, "/") || !strcmp(url, "/index.html")) {
        r.body = malloc(cvr_explore_index_html_len ? cvr_explore_index_html_len : 1);
        if (r.body) {
            memcpy(r.body, cvr_explore_index_html, cvr_explore_index_html_len);
            r.len = cvr_explore_index_html_len;
        }
        r.code = 200;
        r.type = "text/html; charset=utf-8";
        r.set_cookie = 1;
    } else if (!strcmp(url, "/api/render.png")) api_render(sv, &q, 0, &r);
    else if (!strcmp(url, "/api/oracle.png")) api_render(sv, &q, 1, &r);
    else if (!strcmp(url, "/api/oracle")) api_oracle(sv, &q, &r);
    else if (!strcmp(url, "/api/pick")) api_json(sv, &q, 1, &r);
    else if (!strcmp(url, "/api/info")) api_json(sv, &q, 0, &r);
    else if (!strcmp(url, "/api/session")) api_session(sv, &r);
    else reply_json_error(&r, 404, "no such page (the server has only its own)");
    query_free(&q);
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
    return MHD_start_daemon(flags, 0, NULL, NULL, handle, sv, MHD_OPTION_LISTEN_SOCKET, (MHD_socket)fd,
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
                                             {"help", no_argument, 0, 'h'},
                                             {0, 0, 0, 0}};
    const char *sub = "explore";
    cli_grid_args ga = CLI_GRID_ARGS_INIT;
    server *sv = calloc(1, sizeof *sv);
    int port = 0, open_it = 0, c, rc = 2;
    const char *listen_addr = NULL;
    struct MHD_Daemon *d4 = NULL, *d6 = NULL;
    if (!sv) { cli_error(sub, "out of memory"); return 2; }
    for (int i = 0; i < NSLOTS; i++) pthread_mutex_init(&sv->slots[i].mu, NULL);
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
    { /* the grid is loaded once here so that a bad one is an error now, not on every request */
        cvr_grid *g = NULL;
        if (cli_load_grid_args(sub, &ga, &g)) goto out;
        cvr_grid_destroy(g);
    }
    ssize_t n = readlink("/proc/self/exe", sv->exe, sizeof sv->exe - 1);
    if (n <= 0 || (size_t)n >= sizeof sv->exe - 1) { cli_error(sub, "cannot find the cvr binary (/proc/self/exe)"); goto out; }
    sv->exe[n] = 0;
    unsigned char rnd[TOKEN_HEX / 2];
    if (getrandom(rnd, sizeof rnd, 0) != (ssize_t)sizeof rnd) { cli_error(sub, "cannot read random bytes for the token"); goto out; }
    for (int i = 0; i < TOKEN_HEX / 2; i++) snprintf(sv->token + 2 * i, 3, "%02x", rnd[i]);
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
    if (listen_addr) {
        fd4 = listen_on(fam, listen_addr, (unsigned)port, &p);
        if (fd4 < 0) { cli_error(sub, "cannot listen on %s port %d: %s", listen_addr, port, strerror(errno)); goto out; }
        snprintf(sv->hosts[sv->nhosts++], sizeof sv->hosts[0], fam == AF_INET6 ? "[%s]:%u" : "%s:%u", listen_addr, p);
    } else {
        fam = AF_INET;
        fd4 = listen_on(AF_INET, "127.0.0.1", (unsigned)port, &p);
        if (fd4 < 0) { cli_error(sub, "cannot listen on 127.0.0.1 port %d: %s", port, strerror(errno)); goto out; }
        fd6 = listen_on(AF_INET6, "::1", p, &p6); /* the same port on ::1, where the machine has IPv6 */
        snprintf(sv->hosts[sv->nhosts++], sizeof sv->hosts[0], "127.0.0.1:%u", p);
        snprintf(sv->hosts[sv->nhosts++], sizeof sv->hosts[0], "[::1]:%u", p);
    }
    snprintf(sv->hosts[sv->nhosts++], sizeof sv->hosts[0], "localhost:%u", p);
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
    snprintf(url, sizeof url, "http://%s/?token=%s", sv->hosts[0], sv->token);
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
    if (d6) MHD_stop_daemon(d6);
    if (d4) MHD_stop_daemon(d4);
    for (int i = 0; i < sv->nfwd; i++) free(sv->fwd[i]);
    for (int i = 0; i < NSLOTS; i++) pthread_mutex_destroy(&sv->slots[i].mu);
    free(sv);
    return rc;
}
