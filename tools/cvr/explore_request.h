/* explore_request.h — the request decoding of `cvr explore` (issue 30), apart from the HTTP
 * daemon so that a libFuzzer harness (tests/fuzz/fuzz_explore_request.c) can drive it: the
 * guard (token, Host, Origin: E1, E2), the endpoint of a path, the query's parameters (bounded,
 * E5) and the argv of the cvr command a request stands for (E3). libc only; no I/O, no globals. */
#ifndef CVR_EXPLORE_REQUEST_H
#define CVR_EXPLORE_REQUEST_H
#include <stddef.h>

enum { EX_MAX_QUERY = 48, EX_MAX_KEY = 32, EX_MAX_VALUE = 512, EX_MAX_HOSTS = 4, EX_TOKEN_HEX = 32,
       EX_MAX_FWD = 24 };

typedef enum ex_endpoint {
    EX_NONE, EX_PAGE, EX_RENDER, EX_ORACLE_PNG, EX_ORACLE, EX_HEATMAP, EX_PICK, EX_INFO, EX_SESSION, EX_HISTOGRAM,
    EX_PRESETS, EX_CELLS /* the last (the fuzz harness checks the range) */
} ex_endpoint;

/* E1, E2: what a request must match. */
typedef struct ex_guard {
    char token[EX_TOKEN_HEX + 1];
    char hosts[EX_MAX_HOSTS][80]; /* the Host values accepted */
    int nhosts;
} ex_guard;

typedef struct ex_query {
    int n, bad;
    char key[EX_MAX_QUERY][EX_MAX_KEY + 1];
    char *val[EX_MAX_QUERY]; /* malloc'd; NULL: given without '=' */
    char why[256];
} ex_query;

/* The endpoint a path names (EX_NONE: a 404). */
ex_endpoint ex_endpoint_of(const char *url);
/* E1, E2: 0 when the request may be served, else 403 with the reason in why. Any argument may
 * be NULL (a header or parameter not given). */
int ex_guard_check(const ex_guard *g, const char *host, const char *origin, const char *query_token,
                   const char *cookie_token, char *why, size_t nwhy);
/* E5: add one decoded parameter; 0, or -1 with q->bad and q->why set (and every later add
 * refused). */
int ex_query_add(ex_query *q, const char *key, const char *value);
void ex_query_free(ex_query *q);
/* The value of key (NULL when absent or given without '='); *present says whether it was given. */
const char *ex_query_get(const ex_query *q, const char *key, int *present);

/* E3: the argv of the command a request stands for: [exe SUB] [head...] fwd... then the
 * query's options as --key=value (--key for a flag); mode EX_ARGS_ALL every option a request
 * may give, EX_ARGS_ORACLE the view's and the scales' only (the oracle's), EX_ARGS_PICK as ALL
 * with x and y taken out and put first. exe NULL: no exe and SUB (in-process). 0, or -1 with
 * the message in why. */
enum { EX_ARGS_ALL, EX_ARGS_ORACLE, EX_ARGS_PICK };
typedef struct ex_argv {
    char *v[EX_MAX_FWD + EX_MAX_QUERY + 16];
    char *own[EX_MAX_QUERY + 8]; /* what to free */
    int n, nown;
} ex_argv;
int ex_build_argv(ex_argv *a, const char *exe, const char *sub, char *const *fwd, int nfwd, const ex_query *q,
                  int mode, char *why, size_t nwhy);
void ex_argv_add(ex_argv *a, const char *s); /* not copied */
void ex_argv_free(ex_argv *a);

/* s as the inside of a JSON string into dst (always terminated; cut at n). */
void ex_json_escape(char *dst, size_t n, const char *s);
#endif
