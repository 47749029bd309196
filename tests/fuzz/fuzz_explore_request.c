/* fuzz_explore_request.c — libFuzzer harness over `cvr explore`'s request decoding (issue 30):
 * tools/cvr/explore_request.c, the part of the server between libmicrohttpd and the renders (the
 * endpoint of a path, the token/Host/Origin guard, the bounded query, the argv of E3), included
 * here so that no daemon runs. Input: four lines (path, Host, Origin, cookie token; "-" for none)
 * and a query "k=v&k&..." split as the daemon would hand it over (no percent-decoding here: that
 * is libmicrohttpd's). Checks: the guard answers 0 or 403 with a reason; a refused query keeps
 * its reason; a built argv holds only "--name[=value]" options after its head, never a grid,
 * file or limit option; every string ends. */
#include "harness.h"
#include "../../tools/cvr/explore_request.c"

static const char *line(char **p, char *end)
{
    char *s = *p;
    if (s >= end) return NULL;
    char *nl = memchr(s, '\n', (size_t)(end - s));
    if (!nl) nl = end;
    *nl = 0;
    *p = nl + 1 > end ? end : nl + 1;
    return strcmp(s, "-") ? s : NULL;
}

/* the option's name (up to '=') is a grid, file or limit option of cvr render (spelled in full,
 * rule O2 of cli_opts.c: no other name reaches them) */
static int forbidden(const char *opt)
{
    static const char *const bad[] = {"xyz",    "q",         "function", "grid",     "grid-file", "array",
                                      "tf",     "preset",    "o",        "output",   "float-out", "lost-map",
                                      "compare", "heatmap"};
    size_t n = strcspn(opt + 2, "=");
    if (!strncmp(opt + 2, "max-", 4)) return 1;
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        if (strlen(bad[i]) == n && !strncmp(opt + 2, bad[i], n)) return 1;
    return 0;
}

int cvr_fuzz_explore_request(const uint8_t *data, size_t size)
{
    if (size > 4096) return 0;
    char *buf = malloc(size + 1);
    if (!buf) return 0;
    memcpy(buf, data, size);
    buf[size] = 0;
    char *p = buf, *end = buf + strlen(buf); /* an embedded NUL ends the input, as it ends a C string */
    const char *url = line(&p, end), *host = line(&p, end), *origin = line(&p, end), *cookie = line(&p, end);
    char *query = p < end ? p : NULL;
    ex_guard g;
    memset(&g, 0, sizeof g);
    snprintf(g.token, sizeof g.token, "0123456789abcdef0123456789abcdef");
    snprintf(g.hosts[g.nhosts++], sizeof g.hosts[0], "127.0.0.1:8000");
    snprintf(g.hosts[g.nhosts++], sizeof g.hosts[0], "localhost:8000");
    ex_endpoint e = ex_endpoint_of(url);
    FZ_CHECK(e >= EX_NONE && e <= EX_CELLS, "endpoint out of range");
    ex_query q;
    memset(&q, 0, sizeof q);
    for (char *kv = query, *next; kv && *kv; kv = next) {
        next = strchr(kv, '&');
        if (next) *next++ = 0;
        char *eq = strchr(kv, '=');
        if (eq) *eq++ = 0;
        if (ex_query_add(&q, kv, eq)) {
            FZ_CHECK(q.bad && q.why[0], "a refused parameter without a reason");
            break;
        }
    }
    FZ_CHECK(q.n >= 0 && q.n <= EX_MAX_QUERY, "query count out of range");
    char why[256] = "";
    int st = ex_guard_check(&g, host, origin, q.bad ? NULL : ex_query_get(&q, "token", NULL), cookie, why, sizeof why);
    FZ_CHECK(st == 0 || (st == 403 && why[0]), "the guard answered neither 0 nor 403 with a reason");
    char *fwd[] = {"--grid=box:5x5x5"};
    for (int mode = EX_ARGS_ALL; mode <= EX_ARGS_PICK && !q.bad; mode++) {
        ex_argv a;
        why[0] = 0;
        if (ex_build_argv(&a, mode == EX_ARGS_PICK ? "cvr" : NULL, "render", fwd, 1, &q, mode, why, sizeof why) == 0) {
            int head = (mode == EX_ARGS_PICK ? 4 : 1) + 1; /* [exe] sub [x y], the forwarded grid */
            FZ_CHECK(a.n >= head - 1 && a.v[a.n] == NULL, "argv not terminated");
            for (int i = head; i < a.n; i++) {
                FZ_CHECK(a.v[i] && !strncmp(a.v[i], "--", 2), "an argv element that is not an option");
                FZ_CHECK(!forbidden(a.v[i]), "a grid, file or limit option from the request");
            }
        } else {
            FZ_CHECK(why[0] != 0, "a refused argv without a reason");
        }
        ex_argv_free(&a);
    }
    char esc[128];
    ex_json_escape(esc, sizeof esc, query ? query : "");
    FZ_CHECK(strlen(esc) < sizeof esc, "escape not terminated");
    ex_query_free(&q);
    free(buf);
    return 0;
}

#ifndef CVR_FUZZ_NO_MAIN
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) { return cvr_fuzz_explore_request(data, size); }
#endif
