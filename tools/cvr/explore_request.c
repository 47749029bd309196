/* explore_request.c — the request decoding of `cvr explore` (explore_request.h): the guard of
 * E1/E2, the endpoints, the bounded query of E5 and the argv of E3. Also compiled into the
 * libFuzzer harness tests/fuzz/fuzz_explore_request.c (included there), so it needs libc only. */
#include "explore_request.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

ex_endpoint ex_endpoint_of(const char *url)
{
    static const struct { const char *path; ex_endpoint e; } table[] = {
        {"/", EX_PAGE},
        {"/index.html", EX_PAGE},
        {"/api/render.png", EX_RENDER},
        {"/api/oracle.png", EX_ORACLE_PNG},
        {"/api/oracle", EX_ORACLE},
        {"/api/heatmap.png", EX_HEATMAP},
        {"/api/pick", EX_PICK},
        {"/api/info", EX_INFO},
        {"/api/session", EX_SESSION},
        {"/api/cells", EX_CELLS},
        {"/api/histogram", EX_HISTOGRAM},
        {"/api/presets", EX_PRESETS},
    };
    if (!url) return EX_NONE;
    for (size_t i = 0; i < sizeof table / sizeof table[0]; i++)
        if (!strcmp(url, table[i].path)) return table[i].e;
    return EX_NONE;
}

/* E1: constant time, so the token cannot be guessed a character at a time */
static int token_ok(const ex_guard *g, const char *t)
{
    if (!t || strlen(t) != EX_TOKEN_HEX || strlen(g->token) != EX_TOKEN_HEX) return 0;
    unsigned char d = 0;
    for (int i = 0; i < EX_TOKEN_HEX; i++) d |= (unsigned char)(t[i] ^ g->token[i]);
    return d == 0;
}

static int host_ok(const ex_guard *g, const char *host)
{
    if (!host) return 0;
    for (int i = 0; i < g->nhosts && i < EX_MAX_HOSTS; i++)
        if (!strcasecmp(host, g->hosts[i])) return 1;
    return 0;
}

int ex_guard_check(const ex_guard *g, const char *host, const char *origin, const char *query_token,
                   const char *cookie_token, char *why, size_t nwhy)
{
    /* E2: DNS rebinding and cross-origin requests (same-origin GETs carry no Origin) */
    if (!host_ok(g, host)) {
        snprintf(why, nwhy, "Host is not this server's address");
        return 403;
    }
    if (origin && (strncasecmp(origin, "http://", 7) != 0 || !host_ok(g, origin + 7))) {
        snprintf(why, nwhy, "cross-origin requests are refused");
        return 403;
    }
    if (!token_ok(g, query_token) && !token_ok(g, cookie_token)) {
        snprintf(why, nwhy, "missing or wrong token (use the URL cvr explore printed)");
        return 403;
    }
    return 0;
}

int ex_query_add(ex_query *q, const char *key, const char *value)
{
    if (q->bad) return -1;
    if (q->n == EX_MAX_QUERY) {
        q->bad = 1;
        snprintf(q->why, sizeof q->why, "more than %d query parameters", EX_MAX_QUERY);
        return -1;
    }
    size_t kl = key ? strlen(key) : 0;
    if (kl == 0 || kl > EX_MAX_KEY) {
        q->bad = 1;
        snprintf(q->why, sizeof q->why, "a query parameter name is empty or longer than %d", EX_MAX_KEY);
        return -1;
    }
    for (size_t i = 0; i < kl; i++)
        if (!((key[i] >= 'a' && key[i] <= 'z') || (key[i] >= '0' && key[i] <= '9') || key[i] == '-' || key[i] == '_')) {
            q->bad = 1;
            snprintf(q->why, sizeof q->why, "query parameter names are cvr render's long options (a-z, 0-9, -)");
            return -1;
        }
    if (value && strlen(value) > EX_MAX_VALUE) {
        q->bad = 1;
        snprintf(q->why, sizeof q->why, "%s: value longer than %d", key, EX_MAX_VALUE);
        return -1;
    }
    memcpy(q->key[q->n], key, kl + 1);
    q->val[q->n] = NULL;
    if (value) {
        size_t vl = strlen(value) + 1;
        q->val[q->n] = malloc(vl);
        if (!q->val[q->n]) {
            q->bad = 1;
            snprintf(q->why, sizeof q->why, "out of memory");
            return -1;
        }
        memcpy(q->val[q->n], value, vl);
    }
    q->n++;
    return 0;
}

void ex_query_free(ex_query *q)
{
    for (int i = 0; i < q->n; i++) free(q->val[i]);
    q->n = 0;
}

const char *ex_query_get(const ex_query *q, const char *key, int *present)
{
    if (present) *present = 0;
    for (int i = 0; i < q->n; i++)
        if (!strcmp(q->key[i], key)) {
            if (present) *present = 1;
            return q->val[i];
        }
    return NULL;
}

/* E3: what a request may not set. Grid (and limits) come from the command line only; no path
 * from a request reaches the file system; what prints instead of drawing is not an image. */
static const char *refused_why(const char *k)
{
    static const char *const grid[] = {"xyz", "q", "function", "grid", "grid-file", "array"};
    static const char *const files[] = {"o", "output", "float-out", "lost-map", "compare", "heatmap"};
    static const char *const prints[] = {"help", "stats", "timings", "band-cycle", "list-cells", "json", "version"};
    for (size_t i = 0; i < sizeof grid / sizeof grid[0]; i++)
        if (!strcmp(k, grid[i])) return "grid options come from the cvr explore command line only";
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++)
        if (!strcmp(k, files[i])) return "a request names no file (the grid and its files are the command line's)";
    for (size_t i = 0; i < sizeof prints / sizeof prints[0]; i++)
        if (!strcmp(k, prints[i])) return "it prints text rather than an image";
    if (!strncmp(k, "max-", 4)) return "limits come from the cvr explore command line only";
    return NULL;
}

/* the server's own parameters, never passed on: tf= (inline TF text) and preset= (a preset of the
 * command line's --presets file) are given to the renders from memory by the server, not as --tf */
static int own_key(const char *k)
{
    return !strcmp(k, "token") || !strcmp(k, "_") || !strcmp(k, "list") || !strcmp(k, "tf") || !strcmp(k, "preset");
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

void ex_argv_add(ex_argv *a, const char *s)
{
    if (a->n < (int)(sizeof a->v / sizeof a->v[0]) - 1) a->v[a->n++] = (char *)s;
    a->v[a->n] = NULL;
}

static int av_own(ex_argv *a, char *s)
{
    if (!s) return -1;
    if (a->nown == (int)(sizeof a->own / sizeof a->own[0]) || a->n >= (int)(sizeof a->v / sizeof a->v[0]) - 1) {
        free(s);
        return -1;
    }
    a->own[a->nown++] = s;
    ex_argv_add(a, s);
    return 0;
}

void ex_argv_free(ex_argv *a)
{
    for (int i = 0; i < a->nown; i++) free(a->own[i]);
    a->n = a->nown = 0;
    a->v[0] = NULL;
}

static char *dup_opt(const char *k, const char *v)
{
    size_t n = strlen(k) + (v ? strlen(v) : 0) + 4;
    char *s = malloc(n);
    if (s) {
        if (v) snprintf(s, n, "--%s=%s", k, v);
        else snprintf(s, n, "--%s", k);
    }
    return s;
}

static char *dup_str(const char *v)
{
    size_t n = strlen(v) + 1;
    char *s = malloc(n);
    if (s) memcpy(s, v, n);
    return s;
}

int ex_build_argv(ex_argv *a, const char *exe, const char *sub, char *const *fwd, int nfwd, const ex_query *q,
                  int mode, char *why, size_t nwhy)
{
    a->n = a->nown = 0;
    a->v[0] = NULL;
    if (exe) ex_argv_add(a, exe);
    ex_argv_add(a, sub);
    if (mode == EX_ARGS_PICK) {
        const char *x = ex_query_get(q, "x", NULL), *y = ex_query_get(q, "y", NULL);
        if (!x || !y || !*x || !*y || *x == '-' || *y == '-') {
            snprintf(why, nwhy, "/api/pick needs x=X&y=Y (the pixel, from the top left)");
            return -1;
        }
        if (av_own(a, dup_str(x)) || av_own(a, dup_str(y))) goto nomem;
    }
    for (int i = 0; i < nfwd && i < EX_MAX_FWD; i++) ex_argv_add(a, fwd[i]);
    for (int i = 0; i < q->n; i++) {
        const char *k = q->key[i];
        if (own_key(k)) continue;
        if (mode == EX_ARGS_PICK && (!strcmp(k, "x") || !strcmp(k, "y"))) continue;
        const char *w = refused_why(k);
        if (w) {
            snprintf(why, nwhy, "%s: not accepted from a request (%s)", k, w);
            return -1;
        }
        if (mode == EX_ARGS_ORACLE && !oracle_key(k)) continue;
        if (is_flag(k)) {
            if (q->val[i] && *q->val[i] && strcmp(q->val[i], "1") != 0) {
                snprintf(why, nwhy, "%s: a flag takes no value but 1", k);
                return -1;
            }
            if (av_own(a, dup_opt(k, NULL))) goto nomem;
        } else {
            if (!q->val[i]) {
                snprintf(why, nwhy, "%s: needs a value (%s=...)", k, k);
                return -1;
            }
            if (av_own(a, dup_opt(k, q->val[i]))) goto nomem;
        }
    }
    return 0;
nomem:
    snprintf(why, nwhy, "out of memory or too many options");
    return -1;
}

void ex_json_escape(char *dst, size_t n, const char *s)
{
    size_t k = 0;
    if (!n) return;
    for (const unsigned char *p = (const unsigned char *)s; p && *p && k + 7 < n; p++) {
        if (*p == '"' || *p == '\\') {
            dst[k++] = '\\';
            dst[k++] = (char)*p;
        } else if (*p == '\n') {
            dst[k++] = '\\';
            dst[k++] = 'n';
        } else if (*p < 0x20) k += (size_t)snprintf(dst + k, n - k, "\\u%04x", *p);
        else dst[k++] = (char)*p;
    }
    dst[k] = 0;
}
