/* test_explore.c — `cvr explore` end to end (issue 30): starts the server on a synthetic grid and a
 * free port, talks HTTP to it over a plain socket, and checks that /api/render.png gives the bytes
 * of `cvr render` for the same options, /api/pick and /api/info the JSON of `cvr pick` and
 * `cvr info`, /api/oracle the metrics of `cvr diff`; that a request without the token, with a
 * foreign Host or Origin is 403, a bad option 400 with the CLI's message as JSON, a grid option
 * or a file from the query refused, that a newer render makes a running older one 409, and that
 * malformed and random requests get a 4xx (or a closed connection) and leave it serving. The
 * transfer function of a request (tf= inline text, preset= of --presets) gives the bytes of
 * `printf TEXT | cvr render --tf -` and `cvr render --tf FILE --preset NAME`; /api/histogram,
 * /api/presets, /api/heatmap.png and /api/cells answer what the page draws. A multi-block input
 * (a PLOT3D multi-grid pair) gives cvr render's bytes over every block and its refusals (M1). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include "cvr.h"
#include "support/testutil.h"

TU_STARTS_THREADS; /* the server's threads, and cvr render's (--threads 0: every core) */

static pid_t server_pid;
static int port;
static char token[64];
static char host[64];

static char url_file[1024];

/* start `cvr explore ARGS... --port 0` (argv NULL-terminated, after "explore") and read its URL:
 * server_pid, port, token, host. 0, or -1 */
static int start_server(const char *const *args)
{
    snprintf(url_file, sizeof url_file, "%s/explore.out", tu_tmpdir());
    remove(url_file);
    server_pid = fork();
    if (server_pid < 0) return -1;
    if (server_pid == 0) {
        if (!freopen(url_file, "w", stdout)) _exit(127);
        const char *argv[24] = {tu_cli(), "explore"};
        int n = 2;
        while (args[n - 2] && n < 21) { argv[n] = args[n - 2]; n++; }
        argv[n++] = "--port";
        argv[n++] = "0";
        argv[n] = NULL;
        execv(tu_cli(), (char *const *)argv);
        _exit(127);
    }
    /* the URL line, within 30 s */
    for (int tries = 0; tries < 3000; tries++) {
        size_t n = 0;
        char *t = (char *)tu_read_file(url_file, &n);
        const char *u = t ? strstr(t, "http://127.0.0.1:") : NULL;
        int found = u && sscanf(u, "http://127.0.0.1:%d/?token=%63[0-9a-f]", &port, token) == 2 && strlen(token) == 32;
        free(t);
        if (found) {
            snprintf(host, sizeof host, "127.0.0.1:%d", port);
            return 0;
        }
        if (waitpid(server_pid, NULL, WNOHANG) == server_pid) return -1; /* it ended */
        struct timespec ts = {0, 10 * 1000 * 1000};
        nanosleep(&ts, NULL);
    }
    return -1;
}

/* SIGTERM to the server; an interrupt is its normal end: exit status 0. 0, or -1 */
static int stop_server(void)
{
    int st = 0;
    kill(server_pid, SIGTERM);
    waitpid(server_pid, &st, 0);
    remove(url_file);
    return WIFEXITED(st) && WEXITSTATUS(st) == 0 ? 0 : -1;
}

static int setup(void **state)
{
    (void)state;
    static const char *const args[] = {"--grid", "box:5x5x5", "--presets", "data/tf/cool-warm.json", NULL};
    return start_server(args);
}

static int teardown(void **state)
{
    (void)state;
    return stop_server();
}

typedef struct resp {
    int status;
    unsigned char *body;
    size_t len;
    char head[4096];
} resp;

/* GET path with the headers given (each "Name: value\r\n"; Host added unless given) over HTTP/1.0 */
static void get(const char *path, const char *headers, resp *r)
{
    memset(r, 0, sizeof *r);
    int s = socket(AF_INET, SOCK_STREAM, 0);
    assert_true(s >= 0);
    struct timeval tv = {60, 0};
    setsockopt(s, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    struct sockaddr_in a;
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_port = htons((uint16_t)port);
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    assert_int_equal(connect(s, (struct sockaddr *)&a, sizeof a), 0);
    char req[16384];
    int n = snprintf(req, sizeof req, "GET %s HTTP/1.0\r\n%s%s%s%s\r\n", path, headers ? headers : "",
                     headers && strstr(headers, "Host:") ? "" : "Host: ", headers && strstr(headers, "Host:") ? "" : host,
                     headers && strstr(headers, "Host:") ? "" : "\r\n");
    assert_true(n > 0 && (size_t)n < sizeof req);
    assert_int_equal(send(s, req, (size_t)n, 0), n);
    size_t cap = 1 << 16, len = 0;
    unsigned char *buf = malloc(cap);
    assert_non_null(buf);
    for (;;) {
        if (len == cap) {
            cap *= 2;
            buf = realloc(buf, cap);
            assert_non_null(buf);
        }
        ssize_t k = recv(s, buf + len, cap - len, 0);
        if (k <= 0) break;
        len += (size_t)k;
    }
    close(s);
    unsigned char *sep = NULL;
    for (size_t i = 0; i + 3 < len; i++)
        if (!memcmp(buf + i, "\r\n\r\n", 4)) { sep = buf + i; break; }
    assert_non_null(sep);
    size_t hl = (size_t)(sep - buf);
    memcpy(r->head, buf, hl < sizeof r->head - 1 ? hl : sizeof r->head - 1);
    assert_int_equal(sscanf(r->head, "HTTP/1.%*d %d", &r->status), 1);
    r->len = len - hl - 4;
    r->body = malloc(r->len + 1);
    assert_non_null(r->body);
    memcpy(r->body, sep + 4, r->len);
    r->body[r->len] = 0;
    free(buf);
}

static void api(const char *endpoint, const char *q, resp *r)
{
    char path[8192];
    snprintf(path, sizeof path, "%s?token=%s%s%s", endpoint, token, q && *q ? "&" : "", q ? q : "");
    get(path, NULL, r);
}

/* the bytes `cvr ARGS` writes to path (the command's status must be 0 or 1) */
static unsigned char *cli_file(const char *args, const char *path, size_t *len)
{
    char cmd[8192], out[4096];
    snprintf(cmd, sizeof cmd, "%s %s", tu_cli(), args);
    int rc = tu_run(cmd, out, sizeof out);
    if (rc != 0 && rc != 1) fail_msg("%s: status %d: %s", cmd, rc, out);
    unsigned char *b = tu_read_file(path, len);
    assert_non_null(b);
    remove(path);
    return b;
}

/* the grid options of the server running (box:5x5x5, or the multi-block files of test_multiblock) */
static char grid_opts[2400] = "--grid box:5x5x5";

static void same_png(const char *q, const char *opts)
{
    resp r;
    api("/api/render.png", q, &r);
    if (r.status != 200) fail_msg("%s: status %d: %s", q, r.status, (const char *)r.body);
    assert_non_null(strstr(r.head, "Content-Type: image/png"));
    double ms = -1.0; /* W2: the server-side time of every answer */
    const char *t = strstr(r.head, "X-Cvr-Time-Ms: ");
    assert_non_null(t);
    assert_int_equal(sscanf(t, "X-Cvr-Time-Ms: %lf", &ms), 1);
    assert_true(ms >= 0.0 && ms < 60000.0);
    char args[4096], png[1024];
    snprintf(png, sizeof png, "%s/cli.png", tu_tmpdir());
    snprintf(args, sizeof args, "render %s %s -o '%s' >/dev/null", grid_opts, opts, png);
    size_t n = 0;
    unsigned char *b = cli_file(args, png, &n);
    assert_int_equal(r.len, n);
    assert_memory_equal(r.body, b, n);
    free(b);
    free(r.body);
}

static void test_render_bytes(void **state)
{
    (void)state;
    same_png("method=incoherent&size=48x40&azimuth=40", "--method incoherent --size 48x40 --azimuth 40");
    same_png("method=faces-depth&size=32x32&band=0.4,0.2&box=0,0,0,0.7,1,1&origins",
             "--method faces-depth --size 32x32 --band 0.4,0.2 --box 0,0,0,0.7,1,1 --origins");
    same_png("method=tetra&size=40x40&framebuffer=f32&blend=exact&elevation=-30",
             "--method tetra --size 40x40 --framebuffer f32 --blend exact --elevation -30");
    /* the held renderers (S2): another view, then the first one again, a band's colour, the oracle */
    same_png("method=incoherent&size=48x40&azimuth=70", "--method incoherent --size 48x40 --azimuth 70");
    same_png("method=incoherent&size=48x40&azimuth=40&band=0.5,0.3,1,0,0,0.8",
             "--method incoherent --size 48x40 --azimuth 40 --band 0.5,0.3,1,0,0,0.8");
    same_png("method=incoherent&size=48x40&azimuth=40", "--method incoherent --size 48x40 --azimuth 40");
    same_png("method=raycast&size=24x24", "--method raycast --size 24x24");
}

static void test_json_endpoints(void **state)
{
    (void)state;
    char path[1024], args[4096];
    snprintf(path, sizeof path, "%s/out.json", tu_tmpdir());
    resp r;
    size_t n = 0;
    unsigned char *b;
    api("/api/pick", "x=20&y=17&method=incoherent&size=40x40", &r);
    assert_int_equal(r.status, 200);
    snprintf(args, sizeof args, "pick 20 17 --grid box:5x5x5 --method incoherent --size 40x40 --json > '%s'", path);
    b = cli_file(args, path, &n);
    assert_int_equal(r.len, n);
    assert_memory_equal(r.body, b, n);
    assert_non_null(strstr((const char *)r.body, "\"records\""));
    free(b);
    free(r.body);
    api("/api/info", "", &r);
    assert_int_equal(r.status, 200);
    snprintf(args, sizeof args, "info --grid box:5x5x5 --json > '%s'", path);
    b = cli_file(args, path, &n);
    assert_int_equal(r.len, n);
    assert_memory_equal(r.body, b, n);
    free(b);
    free(r.body);
    /* the oracle: cvr diff's metrics of the render against cvr render --method raycast */
    api("/api/oracle", "method=incoherent&size=32x32&azimuth=50", &r);
    assert_int_equal(r.status, 200);
    char png[1024], exr[1024];
    snprintf(png, sizeof png, "%s/r.png", tu_tmpdir());
    snprintf(exr, sizeof exr, "%s/t.exr", tu_tmpdir());
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "%s render --grid box:5x5x5 --method incoherent --size 32x32 --azimuth 50 -o '%s' && "
             "%s render --grid box:5x5x5 --method raycast --size 32x32 --azimuth 50 -o '%s'", tu_cli(), png, tu_cli(), exr);
    assert_int_equal(tu_run(cmd, NULL, 0), 0);
    snprintf(args, sizeof args, "diff '%s' '%s' --channels rgb --json > '%s'", png, exr, path);
    b = cli_file(args, path, &n);
    remove(png);
    remove(exr);
    const char *o1 = strstr((const char *)r.body, "\"overall\""), *o2 = strstr((const char *)b, "\"overall\"");
    assert_non_null(o1);
    assert_non_null(o2);
    assert_string_equal(o1, o2); /* everything after the file names */
    free(b);
    free(r.body);
}

static void test_security(void **state)
{
    (void)state;
    resp r;
    get("/api/info", NULL, &r); /* no token */
    assert_int_equal(r.status, 403);
    free(r.body);
    get("/api/info?token=0123456789abcdef0123456789abcdef", NULL, &r);
    assert_int_equal(r.status, 403);
    free(r.body);
    char path[256], hdr[256];
    snprintf(path, sizeof path, "/api/info?token=%s", token);
    get(path, "Host: evil.example:80\r\n", &r); /* DNS rebinding */
    assert_int_equal(r.status, 403);
    free(r.body);
    get(path, "Origin: http://evil.example\r\n", &r);
    assert_int_equal(r.status, 403);
    assert_null(strstr(r.head, "Access-Control-Allow"));
    free(r.body);
    snprintf(hdr, sizeof hdr, "Origin: http://%s\r\n", host); /* its own origin is fine */
    get(path, hdr, &r);
    assert_int_equal(r.status, 200);
    free(r.body);
    snprintf(hdr, sizeof hdr, "Host: localhost:%d\r\n", port);
    get(path, hdr, &r);
    assert_int_equal(r.status, 200);
    free(r.body);
    /* the page sets the cookie; the cookie alone is then enough */
    snprintf(path, sizeof path, "/?token=%s", token);
    get(path, NULL, &r);
    assert_int_equal(r.status, 200);
    assert_non_null(strstr(r.head, "Set-Cookie: cvr_explore_"));
    assert_non_null(strstr((const char *)r.body, "<html"));
    free(r.body);
    snprintf(hdr, sizeof hdr, "Cookie: cvr_explore_%d=%s\r\n", port, token);
    get("/api/info", hdr, &r);
    assert_int_equal(r.status, 200);
    free(r.body);
    /* no file system: a path is a 404, never a file */
    api("/../../etc/passwd", "", &r);
    assert_int_equal(r.status, 404);
    free(r.body);
}

static void test_bad_requests(void **state)
{
    (void)state;
    resp r;
    api("/api/render.png", "method=bogus", &r);
    assert_int_equal(r.status, 400);
    assert_non_null(strstr((const char *)r.body, "{\"error\": \"cvr render: --method"));
    free(r.body);
    api("/api/render.png", "method=incoherent&size=0x5", &r);
    assert_int_equal(r.status, 400);
    assert_non_null(strstr((const char *)r.body, "\"error\": \"cvr render: "));
    free(r.body);
    api("/api/render.png", "method=incoherent&grid=box:9x9x9", &r);
    assert_int_equal(r.status, 400);
    assert_non_null(strstr((const char *)r.body, "grid options come from the cvr explore command line only"));
    free(r.body);
    api("/api/render.png", "method=incoherent&tf=/etc/passwd", &r); /* TF text, never a path */
    assert_int_equal(r.status, 400);
    assert_non_null(strstr((const char *)r.body, "\"error\": \"cvr render: tf=:1: "));
    free(r.body);
    api("/api/render.png", "method=incoherent&max-pixels=999999999", &r);
    assert_int_equal(r.status, 400);
    free(r.body);
    api("/api/pick", "method=incoherent", &r);
    assert_int_equal(r.status, 400);
    free(r.body);
}

/* the bytes of `printf '%s' TF | cvr SUBARGS` writing path */
static unsigned char *cli_stdin_tf(const char *tf, const char *subargs, const char *path, size_t *len)
{
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "printf '%s' | %s %s", tf, tu_cli(), subargs);
    int rc = tu_run(cmd, NULL, 0);
    if (rc != 0) fail_msg("%s: status %d", cmd, rc);
    unsigned char *b = tu_read_file(path, len);
    assert_non_null(b);
    remove(path);
    return b;
}

/* T1: a request's transfer function, inline (tf=) or a preset of --presets (preset=) */
static void test_transfer_functions(void **state)
{
    (void)state;
    /* TF is printf's format (\n newlines); Q the same text percent-encoded */
    static const char TF[] = "space normalized\\n0 0 0.2 1 0\\n0.45 0.1 0.9 0.3 0.8\\n1 1 0.4 0 2.5\\n";
    static const char Q[] = "space%20normalized%0A0%200%200.2%201%200%0A0.45%200.1%200.9%200.3%200.8%0A1%201%200.4%200%202.5%0A";
    char q[2048], args[4096], png[1024];
    snprintf(png, sizeof png, "%s/tf.png", tu_tmpdir());
    resp r;
    size_t n = 0;
    unsigned char *b;
    snprintf(q, sizeof q, "method=incoherent&size=40x40&azimuth=20&tf=%s", Q);
    api("/api/render.png", q, &r);
    if (r.status != 200) fail_msg("tf=: status %d: %s", r.status, (const char *)r.body);
    snprintf(args, sizeof args, "render --grid box:5x5x5 --method incoherent --size 40x40 --azimuth 20 --tf - -o '%s' >/dev/null", png);
    b = cli_stdin_tf(TF, args, png, &n);
    assert_int_equal(r.len, n);
    assert_memory_equal(r.body, b, n);
    free(b);
    free(r.body);
    /* the oracle keeps the TF */
    snprintf(q, sizeof q, "method=incoherent&size=24x24&tf=%s", Q);
    api("/api/oracle.png", q, &r);
    assert_int_equal(r.status, 200);
    snprintf(args, sizeof args, "render --grid box:5x5x5 --method raycast --size 24x24 --tf - -o '%s' >/dev/null", png);
    b = cli_stdin_tf(TF, args, png, &n);
    assert_int_equal(r.len, n);
    assert_memory_equal(r.body, b, n);
    free(b);
    free(r.body);
    /* and cvr pick (a subprocess: the TF goes through its scratch folder) */
    snprintf(q, sizeof q, "x=20&y=20&method=incoherent&size=40x40&tf=%s", Q);
    api("/api/pick", q, &r);
    assert_int_equal(r.status, 200);
    char js[1024];
    snprintf(js, sizeof js, "%s/pick.json", tu_tmpdir());
    snprintf(args, sizeof args, "pick 20 20 --grid box:5x5x5 --method incoherent --size 40x40 --tf - --json > '%s'", js);
    b = cli_stdin_tf(TF, args, js, &n);
    assert_int_equal(r.len, n);
    assert_memory_equal(r.body, b, n);
    free(b);
    free(r.body);
    /* a preset of --presets, and the same image from the file */
    same_png("method=incoherent&size=40x40&preset=Black-Body%20Radiation",
             "--method incoherent --size 40x40 --tf data/tf/cool-warm.json --preset 'Black-Body Radiation'");
    api("/api/presets", "", &r);
    assert_int_equal(r.status, 200);
    assert_string_equal((const char *)r.body,
                        "{\"file\": \"data/tf/cool-warm.json\", \"presets\": [\"Cool to Warm\", \"Black-Body Radiation\"]}");
    free(r.body);
    /* refused: a malformed TF, a preset's JSON inline, an unknown preset, both at once */
    static const struct { const char *q, *msg; } bad[] = {
        {"method=incoherent&tf=0%201%202", "tf=:1: expected 5 numbers"},
        {"method=incoherent&tf=%5B%7B%7D%5D", "tf=: expected cvr's transfer-function text"},
        {"method=incoherent&preset=nope", "no preset named 'nope'"},
        {"method=incoherent&preset=Cool%20to%20Warm&tf=0%200%200%200%200", "two transfer functions"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        api("/api/render.png", bad[i].q, &r);
        assert_int_equal(r.status, 400);
        if (!strstr((const char *)r.body, bad[i].msg)) fail_msg("%s: %s", bad[i].q, (const char *)r.body);
        free(r.body);
    }
    /* H1: the histogram of box:5x5x5's scalar (x = i/4: 25 points at each of 0, 1/4, 1/2, 3/4, 1) */
    api("/api/histogram", "", &r);
    assert_int_equal(r.status, 200);
    assert_non_null(strstr((const char *)r.body, "{\"scalar\": \"x\", \"min\": 0, \"max\": 1, \"points\": 125, \"bins\": [25, 0,"));
    int bins = 0, sum = 0;
    for (const char *p = strchr((const char *)r.body, '[') + 1; *p && *p != ']'; bins++) {
        char *end;
        sum += (int)strtol(p, &end, 10);
        p = end + strspn(end, ", ");
    }
    assert_int_equal(bins, 64);
    assert_int_equal(sum, 125);
    free(r.body);
}

/* the heatmap of the latest /api/oracle (its header's id) is cvr diff --heatmap's; /api/cells the
 * lines of cvr render --box --list-cells */
static void test_heatmap_cells(void **state)
{
    (void)state;
    resp r, h;
    api("/api/oracle", "method=incoherent&size=32x32&azimuth=60", &r);
    assert_int_equal(r.status, 200);
    const char *id = strstr(r.head, "X-Cvr-Heatmap-Id: ");
    assert_non_null(id);
    char q[128];
    snprintf(q, sizeof q, "id=%lu", strtoul(id + 18, NULL, 10));
    api("/api/heatmap.png", q, &h);
    assert_int_equal(h.status, 200);
    char png[1024], exr[1024], hp[1024], cmd[8192];
    snprintf(png, sizeof png, "%s/r.png", tu_tmpdir());
    snprintf(exr, sizeof exr, "%s/t.exr", tu_tmpdir());
    snprintf(hp, sizeof hp, "%s/h.png", tu_tmpdir());
    snprintf(cmd, sizeof cmd, "%s render --grid box:5x5x5 --method incoherent --size 32x32 --azimuth 60 -o '%s' && "
             "%s render --grid box:5x5x5 --method raycast --size 32x32 --azimuth 60 -o '%s' && "
             "{ %s diff '%s' '%s' --channels rgb --heatmap '%s' >/dev/null; test $? -le 1; }",
             tu_cli(), png, tu_cli(), exr, tu_cli(), png, exr, hp);
    assert_int_equal(tu_run(cmd, NULL, 0), 0);
    remove(png);
    remove(exr);
    size_t n = 0;
    unsigned char *b = tu_read_file(hp, &n);
    assert_non_null(b);
    remove(hp);
    assert_int_equal(h.len, n);
    assert_memory_equal(h.body, b, n);
    free(b);
    free(h.body);
    free(r.body);
    api("/api/heatmap.png", "id=999999", &h); /* not the latest */
    assert_int_equal(h.status, 409);
    free(h.body);
    api("/api/cells", "box=0,0,0,0.5,1,1&list=3&method=incoherent&size=16x16", &r);
    assert_int_equal(r.status, 200);
    assert_non_null(strstr((const char *)r.body, "{\"lines\": [\"restrict: "));
    assert_non_null(strstr((const char *)r.body, "\"cell 0 0 0"));
    assert_non_null(strstr((const char *)r.body, " more)\"]}"));
    free(r.body);
}

/* open a connection and send GET path (not waiting for the answer) */
static int send_get(const char *path)
{
    int s = socket(AF_INET, SOCK_STREAM, 0);
    assert_true(s >= 0);
    struct timeval tv = {60, 0};
    setsockopt(s, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    struct sockaddr_in a;
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_port = htons((uint16_t)port);
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    assert_int_equal(connect(s, (struct sockaddr *)&a, sizeof a), 0);
    char req[2048];
    int n = snprintf(req, sizeof req, "GET %s HTTP/1.0\r\nHost: %s\r\n\r\n", path, host);
    assert_int_equal(send(s, req, (size_t)n, 0), n);
    return s;
}

/* the status line's code of the answer on s (closes s) */
static int answer_status(int s)
{
    char buf[512];
    ssize_t k = recv(s, buf, sizeof buf - 1, 0);
    close(s);
    int st = 0;
    if (k > 12) {
        buf[k] = 0;
        sscanf(buf, "HTTP/1.%*d %d", &st);
    }
    return st;
}

static void sleep_ms(long ms)
{
    struct timespec ts = {ms / 1000, (ms % 1000) * 1000 * 1000};
    nanosleep(&ts, NULL);
}

/* one render at a time, latest wins (E4, E7): while a slow render A runs, B waits; C, newer,
 * makes B obsolete (409) before it starts; A and C are answered with images */
static void test_latest_wins(void **state)
{
    (void)state;
    char pa[512], pb[512];
    snprintf(pa, sizeof pa, "/api/render.png?token=%s&method=incoherent&vertex-colour=integral-refined&size=2048x2048",
             token);
    snprintf(pb, sizeof pb, "/api/render.png?token=%s&method=depthless&size=16x16&azimuth=10", token);
    int a = send_get(pa);
    sleep_ms(100);
    int b = send_get(pb);
    sleep_ms(100);
    resp r;
    api("/api/render.png", "method=depthless&size=16x16", &r);
    assert_int_equal(r.status, 200);
    free(r.body);
    int sb = answer_status(b), sa = answer_status(a);
    if (sb != 409) fail_msg("the waiting render was answered %d, not 409 (superseded)", sb);
    assert_int_equal(sa, 200);
}

/* raw bytes to the server; the status of its answer (0: none, the connection closed) */
static int raw(const unsigned char *req, size_t n)
{
    int s = socket(AF_INET, SOCK_STREAM, 0);
    assert_true(s >= 0);
    struct timeval tv = {20, 0};
    setsockopt(s, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    struct sockaddr_in a;
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_port = htons((uint16_t)port);
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    assert_int_equal(connect(s, (struct sockaddr *)&a, sizeof a), 0);
    (void)!send(s, req, n, MSG_NOSIGNAL);
    shutdown(s, SHUT_WR);
    char buf[64] = {0};
    ssize_t k = recv(s, buf, sizeof buf - 1, 0);
    close(s);
    int st = 0;
    if (k > 12) sscanf(buf, "HTTP/1.%*d %d", &st);
    return st;
}

/* malformed and random requests: each answered 4xx or dropped, and the server still serves */
static void test_malformed(void **state)
{
    (void)state;
    char req[20000];
    int n;
    static const char *const bad[] = {
        "GET /api/render.png?token=%s&method=%%zz HTTP/1.0\r\nHost: %s\r\n\r\n",
        "GET /api/render.png?token=%s&=x&&& HTTP/1.0\r\nHost: %s\r\n\r\n",
        "GET /api/render.png?token=%s&method=incoherent&size=99999x99999 HTTP/1.0\r\nHost: %s\r\n\r\n",
        "GET /api/render.png?token=%s&method HTTP/1.0\r\nHost: %s\r\n\r\n",
        "GET /api/pick?token=%s&x=-5&y=1&method=incoherent HTTP/1.0\r\nHost: %s\r\n\r\n",
        "GET /api/render.png?token=%s&method=incoherent&azimuth=1e999 HTTP/1.0\r\nHost: %s\r\n\r\n",
        "GET http://evil/?token=%s HTTP/1.1\r\nHost: %s\r\n\r\n",
        "GARBAGE %s %s\r\n\r\n",
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        n = snprintf(req, sizeof req, bad[i], token, host);
        int st = raw((const unsigned char *)req, (size_t)n);
        if (st != 0 && (st < 400 || st > 499)) fail_msg("request %zu answered %d", i, st);
    }
    n = snprintf(req, sizeof req, "GET /api/info?token=%s HTTP/1.0\r\nHost: %s\r\nX-Long: ", token, host);
    memset(req + n, 'a', sizeof req - (size_t)n - 5);
    memcpy(req + sizeof req - 5, "\r\n\r\n", 4);
    int st = raw((const unsigned char *)req, sizeof req - 1); /* headers over the 16 KiB bound */
    assert_true(st == 0 || (st >= 400 && st <= 499));
    uint32_t x = 12345;
    /* the soak: a few thousand random requests (thinned under the sanitizers), at most 3 s */
    const int count = 2000 / tu_thin() + 1;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    int sent = 0;
    for (int i = 0; i < count; i++, sent++) { /* random bytes after a plausible start */
        clock_gettime(CLOCK_MONOTONIC, &t1);
        if ((double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec) > 3.0) break;
        n = snprintf(req, sizeof req, "GET /api/render.png?token=%s&", token);
        int len = n + (int)(i * 37 % 600);
        for (int k = n; k < len; k++) {
            x = x * 1664525u + 1013904223u; /* LCG: the same requests every run */
            req[k] = (char)(x >> 24);
        }
        st = raw((const unsigned char *)req, (size_t)len);
        if (st != 0 && (st < 400 || st > 499)) fail_msg("random request %d answered %d", i, st);
    }
    print_message("soak: %d random requests\n", sent);
    assert_true(sent >= count / 10); /* the bound is time, not a server that stopped answering */
    resp r;
    api("/api/render.png", "method=depthless&size=8x8", &r);
    assert_int_equal(r.status, 200);
    free(r.body);
    same_png("method=splat&size=24x24", "--method splat --size 24x24"); /* and still the CLI's bytes */
}

/* M1: a multi-block input. warped:9x9x9 with Q (density = the scalar + 1), split along i at 3 and
 * written as a PLOT3D multi-grid XYZ + Q pair (as tests/test_multiblock_cli.c makes it); a second
 * server on it: /api/render.png and /api/oracle.png give cvr render's bytes over every block,
 * /api/oracle cvr diff's metrics, /api/info cvr info's block list, /api/session the block count
 * (and no refusal); the band (its slider and play: frames of other centres), the box and the cell
 * origins give cvr render's bytes over every block (MB9 of cmd_render.c), /api/cells its lines
 * with each cell's block, a pick cvr pick's rows with the blocks. The first server is started
 * again after it. */
static void test_multiblock(void **state)
{
    (void)state;
    char xyz[1024], qf[1024], path[1024], args[4096], cmd[8192];
    snprintf(xyz, sizeof xyz, "%s/mb.xyz", tu_tmpdir());
    snprintf(qf, sizeof qf, "%s/mb.q", tu_tmpdir());
    snprintf(path, sizeof path, "%s/out.json", tu_tmpdir());
    cvr_grid *g = NULL, *a = NULL, *b = NULL;
    assert_int_equal(cvr_grid_synthetic(NULL, "warped:9x9x9", &g), CVR_OK);
    size_t np = cvr_grid_num_points(g);
    double *q = calloc(5 * np, sizeof *q);
    assert_non_null(q);
    const double *sc = cvr_grid_scalar_const(g);
    for (size_t p = 0; p < np; p++) q[p] = sc[p] + 1.0, q[4 * np + p] = 2.5;
    int bad = cvr_grid_set_q(NULL, g, q, NULL) || cvr_grid_select_function(NULL, g, 100, 1.4, 1.0);
    free(q);
    const int lo0[3] = {0, 0, 0}, hi0[3] = {3, 8, 8}, lo1[3] = {3, 0, 0}, hi1[3] = {8, 8, 8};
    bad = bad || cvr_grid_extract(NULL, g, lo0, hi0, &a) || cvr_grid_extract(NULL, g, lo1, hi1, &b);
    const cvr_grid *two[2] = {a, b};
    cvr_plot3d_layout l = {0, 8, 0, 0, 1, 0, 0, 0};
    bad = bad || cvr_plot3d_write(NULL, xyz, qf, two, 2, &l);
    cvr_grid_destroy(a);
    cvr_grid_destroy(b);
    cvr_grid_destroy(g);
    assert_false(bad);
    assert_int_equal(stop_server(), 0);
    const char *const mbargs[] = {"--xyz", xyz, "--q", qf, NULL};
    assert_int_equal(start_server(mbargs), 0);
    snprintf(grid_opts, sizeof grid_opts, "--xyz '%s' --q '%s'", xyz, qf);
    /* every block, the bytes of cvr render (MB8) */
    same_png("method=incoherent&size=40x32&azimuth=40", "--method incoherent --size 40x32 --azimuth 40");
    same_png("method=depthless&size=32x32&framebuffer=f32&elevation=-20", "--method depthless --size 32x32 --framebuffer f32 --elevation -20");
    same_png("method=raycast&size=24x24", "--method raycast --size 24x24");
    resp r;
    size_t n = 0;
    unsigned char *cb;
    char png[1024], exr[1024];
    snprintf(png, sizeof png, "%s/r.png", tu_tmpdir());
    snprintf(exr, sizeof exr, "%s/t.exr", tu_tmpdir());
    api("/api/oracle.png", "method=incoherent&size=24x24&azimuth=20", &r);
    assert_int_equal(r.status, 200);
    snprintf(args, sizeof args, "render %s --method raycast --size 24x24 --azimuth 20 -o '%s' >/dev/null", grid_opts, png);
    cb = cli_file(args, png, &n);
    assert_int_equal(r.len, n);
    assert_memory_equal(r.body, cb, n);
    free(cb);
    free(r.body);
    /* the oracle's metrics: cvr diff of the render against cvr render --method raycast */
    api("/api/oracle", "method=splat&size=24x24&azimuth=20", &r);
    assert_int_equal(r.status, 200);
    snprintf(cmd, sizeof cmd, "%s render %s --method splat --size 24x24 --azimuth 20 -o '%s' >/dev/null && "
             "%s render %s --method raycast --size 24x24 --azimuth 20 -o '%s' >/dev/null", tu_cli(), grid_opts, png, tu_cli(),
             grid_opts, exr);
    assert_int_equal(tu_run(cmd, NULL, 0), 0);
    snprintf(args, sizeof args, "diff '%s' '%s' --channels rgb --json > '%s'", png, exr, path);
    cb = cli_file(args, path, &n);
    remove(png);
    remove(exr);
    const char *o1 = strstr((const char *)r.body, "\"overall\""), *o2 = strstr((const char *)cb, "\"overall\"");
    assert_non_null(o1);
    assert_non_null(o2);
    assert_string_equal(o1, o2);
    free(cb);
    free(r.body);
    /* /api/info: cvr info's JSON, the blocks listed */
    api("/api/info", "", &r);
    assert_int_equal(r.status, 200);
    snprintf(args, sizeof args, "info %s --json > '%s'", grid_opts, path);
    cb = cli_file(args, path, &n);
    assert_int_equal(r.len, n);
    assert_memory_equal(r.body, cb, n);
    assert_non_null(strstr((const char *)r.body, "\"blocks\": 2"));
    free(cb);
    free(r.body);
    /* §4 and §5 over every block (MB9): the band as its slider and play button send it (frames
     * of other centres: each one cvr render's bytes, and they differ), the box, the origins */
    same_png("method=incoherent&size=24x24&band=0.4,0.2", "--method incoherent --size 24x24 --band 0.4,0.2");
    same_png("method=incoherent&size=24x24&band=0.6,0.2", "--method incoherent --size 24x24 --band 0.6,0.2");
    {
        resp b1, b2;
        api("/api/render.png", "method=splat&size=24x24&band=0.3,0.1", &b1);
        api("/api/render.png", "method=splat&size=24x24&band=0.5,0.1", &b2);
        assert_int_equal(b1.status, 200);
        assert_int_equal(b2.status, 200);
        assert_false(b1.len == b2.len && memcmp(b1.body, b2.body, b1.len) == 0); /* the band moved */
        free(b1.body);
        free(b2.body);
    }
    same_png("method=faces-depth&size=24x24&band=0.4,0.2&box=0,0,0,0.6,1,1&origins",
             "--method faces-depth --size 24x24 --band 0.4,0.2 --box 0,0,0,0.6,1,1 --origins");
    same_png("method=incoherent&size=24x24&box=0.5,0,0,1,1,1", "--method incoherent --size 24x24 --box 0.5,0,0,1,1,1");
    api("/api/cells", "box=0.7,0,0,1,1,1&list=2&method=incoherent&size=16x16", &r); /* the inverse map, with blocks */
    assert_int_equal(r.status, 200);
    assert_non_null(strstr((const char *)r.body, "(2 blocks)"));
    assert_non_null(strstr((const char *)r.body, "\"block 1 cell "));
    free(r.body);
    api("/api/session", "", &r); /* nothing refused: no reason to disable the page's controls */
    assert_int_equal(r.status, 200);
    assert_non_null(strstr((const char *)r.body, "\"blocks\": 2"));
    assert_non_null(strstr((const char *)r.body, "\"cells_refused\": null"));
    free(r.body);
    api("/api/histogram", "", &r); /* every block's points: 4x9x9 + 6x9x9 */
    assert_int_equal(r.status, 200);
    assert_non_null(strstr((const char *)r.body, "\"points\": 810"));
    free(r.body);
    /* a pick: cvr pick's rows, each cell with its block */
    api("/api/pick", "x=8&y=8&method=incoherent&size=16x16", &r);
    assert_int_equal(r.status, 200);
    assert_non_null(strstr((const char *)r.body, "\"block_cells\":[\"0:"));
    free(r.body);
    assert_int_equal(stop_server(), 0);
    unlink(xyz);
    unlink(qf);
    snprintf(grid_opts, sizeof grid_opts, "--grid box:5x5x5");
    static const char *const args0[] = {"--grid", "box:5x5x5", "--presets", "data/tf/cool-warm.json", NULL};
    assert_int_equal(start_server(args0), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_render_bytes), cmocka_unit_test(test_json_endpoints), cmocka_unit_test(test_security),
        cmocka_unit_test(test_bad_requests), cmocka_unit_test(test_transfer_functions),
        cmocka_unit_test(test_heatmap_cells), cmocka_unit_test(test_latest_wins), cmocka_unit_test(test_malformed),
        cmocka_unit_test(test_multiblock),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
