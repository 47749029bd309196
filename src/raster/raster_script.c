/* raster_script.c — the plain-text primitive list of `cvr raster` (issue 3): parses a script
 * line by line and draws it through the emulated VGX pipeline (paper §2), so users can write
 * golden tests of the pipeline alone and compare it with other rasterizers.
 * Omits: includes, variables, loops; one primitive per line. */

/* Grammar (S1). A script is a sequence of lines separated by '\n' ("\r\n" accepted).
 * '#' starts a comment that runs to the end of the line. Tokens are separated by spaces or
 * tabs. Keywords are lower case. Empty lines are ignored.
 *
 *   line    := [command] [comment]
 *   command := "size" INT INT                  width, height in 1..16384 (S2)
 *            | "clear" NUM NUM NUM NUM         R G B A
 *            | "blend" FACTOR FACTOR           source, destination factor
 *            | "dither" ("on" | "off")
 *            | "product" ("round" | "trunc")   8-bit product rule
 *            | "tri" VERTEX VERTEX VERTEX
 *            | "quad" VERTEX VERTEX VERTEX VERTEX        drawn as the fan (v0 v1 v2) (v0 v2 v3)
 *            | "poly" INT VERTEX{INT}           3..1024 vertices of a convex polygon, one line
 *            | "point" VERTEX
 *            | "line" VERTEX VERTEX
 *   VERTEX  := NUM NUM NUM NUM NUM NUM          x y r g b a (window coordinates, colour)
 *   FACTOR  := "zero" | "one" | "sc" | "msc" | "dc" | "mdc" | "sa" | "msa" | "da" | "mda"
 *   NUM     := a finite decimal number (C strtod syntax, no "nan"/"inf", at most 63 chars)
 *   INT     := a decimal integer
 *
 * S2: "size" may appear once, before any other command; without it the framebuffer is
 * 256 x 256. The framebuffer starts cleared to (0, 0, 0, 0). Initial state: blend one zero,
 * dither off, product round. Colours outside [0, 1] are clamped (R5), except values beyond
 * float range, which make the primitive dropped (R3) like vertices beyond the guard band
 * (dropped and counted). Commands are drawn in file order; "clear" applies
 * after everything before it has been drawn. Any malformed line stops the script with
 * CVR_ERR_PARSE and the message "NAME:LINE: what is wrong".
 *
 * S3: the context's limits (cvr/limits.h): max_file_bytes for the script's text, max_pixels for
 * "size" (before the framebuffer is allocated), max_primitives for the primitive commands (tri,
 * quad, poly, point, line: one each), counted as they are read; the first over the limit stops
 * the script with CVR_ERR_LIMIT, "NAME:LINE: limit max_...". */
#include "cvr/raster_script.h"
#include "core/ctx_internal.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DEFAULT_SIZE 256

typedef struct tok {
    const char *s;
    size_t n;
} tok;

typedef struct script {
    cvr_ctx *ctx;
    const char *name;
    long line;
    cvr_fb_mode mode;
    int threads;
    cvr_fb *fb;
    cvr_raster *r;
    cvr_trace *trace; /* S4: attached from the first command, or NULL */
    int seen_command;
    uint64_t prims; /* primitive commands so far (max_primitives) */
    tok *t;
    size_t nt, cap;
    cvr_vertex *v;
} script;

static cvr_status perr(script *sc, const char *fmt, const char *a, const char *b)
{
    char msg[512];
    snprintf(msg, sizeof msg, fmt, a ? a : "", b ? b : "");
    return cvr__error(sc->ctx, CVR_ERR_PARSE, "%s:%ld: %s", sc->name, sc->line, msg);
}

/* A limit of the context (cvr/limits.h), the message naming the script's line. */
static cvr_status line_limit(script *sc, cvr__limit_id id, uint64_t asked)
{
    char where[300];
    snprintf(where, sizeof where, "%.256s:%ld", sc->name, sc->line);
    return cvr__limit(sc->ctx, id, asked, where);
}

static int tok_is(const tok *t, const char *w) { return strlen(w) == t->n && memcmp(t->s, w, t->n) == 0; }

/* a token as a printable string for messages (truncated) */
static const char *tok_str(const tok *t, char *buf, size_t cap)
{
    size_t n = t->n < cap - 1 ? t->n : cap - 1;
    memcpy(buf, t->s, n);
    buf[n] = '\0';
    return buf;
}

static cvr_status parse_num(script *sc, const tok *t, const char *what, double *out)
{
    char buf[64], shown[32];
    if (t->n >= sizeof buf) return perr(sc, "%s: number too long: '%s...'", what, tok_str(t, shown, sizeof shown));
    memcpy(buf, t->s, t->n);
    buf[t->n] = '\0';
    char *end;
    errno = 0;
    double v = strtod(buf, &end);
    if (end == buf || *end != '\0') return perr(sc, "%s: expected a number, got '%s'", what, buf);
    if (!isfinite(v) || errno == ERANGE) return perr(sc, "%s: number not finite or out of range: '%s'", what, buf);
    *out = v;
    return CVR_OK;
}

static cvr_status parse_int(script *sc, const tok *t, const char *what, long lo, long hi, long *out)
{
    char buf[32], shown[32];
    if (t->n >= sizeof buf) return perr(sc, "%s: integer too long: '%s...'", what, tok_str(t, shown, sizeof shown));
    memcpy(buf, t->s, t->n);
    buf[t->n] = '\0';
    char *end;
    errno = 0;
    long v = strtol(buf, &end, 10);
    if (end == buf || *end != '\0' || errno) return perr(sc, "%s: expected an integer, got '%s'", what, buf);
    if (v < lo || v > hi) {
        char range[64];
        snprintf(range, sizeof range, "%ld..%ld", lo, hi);
        return perr(sc, "%s: outside %s", what, range);
    }
    *out = v;
    return CVR_OK;
}

static cvr_status parse_vertex(script *sc, const tok *t, cvr_vertex *v)
{
    static const char *const names[6] = {"x", "y", "r", "g", "b", "a"};
    double d[6];
    for (int i = 0; i < 6; i++) {
        cvr_status s = parse_num(sc, &t[i], names[i], &d[i]);
        if (s != CVR_OK) return s;
    }
    /* R3 applies to the float values; doubles beyond float range become inf and are dropped */
    v->x = (float)d[0];
    v->y = (float)d[1];
    v->z = 0.0f;
    v->r = (float)d[2];
    v->g = (float)d[3];
    v->b = (float)d[4];
    v->a = (float)d[5];
    return CVR_OK;
}

static int factor_of(const tok *t)
{
    static const char *const f[CVR_BF_COUNT] = {"zero", "one", "sc", "msc", "dc", "mdc", "sa", "msa", "da", "mda"};
    for (int i = 0; i < CVR_BF_COUNT; i++)
        if (tok_is(t, f[i])) return i;
    return -1;
}

static cvr_status ensure_fb(script *sc, int w, int h)
{
    if (sc->fb) return CVR_OK;
    cvr_status s = cvr_fb_create(sc->ctx, w, h, sc->mode, &sc->fb);
    if (s != CVR_OK) return s;
    cvr_fb_clear(sc->fb, 0, 0, 0, 0);
    s = cvr_raster_create(sc->ctx, sc->fb, &sc->r);
    if (s == CVR_OK) s = cvr_raster_threads(sc->r, sc->threads);
    if (s == CVR_OK && sc->trace && (s = cvr_raster_set_trace(sc->r, sc->trace)) != CVR_OK) {
        char m[CVR__MSG_MAX];
        snprintf(m, sizeof m, "%s", cvr_ctx_errmsg(sc->ctx));
        return cvr__error(sc->ctx, s, "%s:%ld: %s", sc->name, sc->line, m);
    }
    return s;
}

static cvr_status need_args(script *sc, const char *cmd, size_t have, size_t want)
{
    if (have == want) return CVR_OK;
    char a[32], b[64];
    snprintf(a, sizeof a, "%s", cmd);
    snprintf(b, sizeof b, "%zu numbers or words, got %zu", want, have);
    return perr(sc, "'%s' needs %s", a, b);
}

static cvr_status run_line(script *sc)
{
    if (sc->nt == 0) return CVR_OK;
    const tok *c = &sc->t[0];
    const tok *a = sc->t + 1;
    size_t na = sc->nt - 1;
    cvr_status s;
    char buf[32];
    if (tok_is(c, "size")) {
        if (sc->seen_command) return perr(sc, "'size' must come before any other command%s%s", "", "");
        if ((s = need_args(sc, "size", na, 2)) != CVR_OK) return s;
        long w, h;
        if ((s = parse_int(sc, &a[0], "width", 1, CVR_SCRIPT_MAX_SIZE, &w)) != CVR_OK) return s;
        if ((s = parse_int(sc, &a[1], "height", 1, CVR_SCRIPT_MAX_SIZE, &h)) != CVR_OK) return s;
        if ((s = line_limit(sc, CVR__LIM_PIXELS, (uint64_t)w * (uint64_t)h)) != CVR_OK) return s;
        sc->seen_command = 1;
        return ensure_fb(sc, (int)w, (int)h);
    }
    sc->seen_command = 1;
    if ((s = ensure_fb(sc, DEFAULT_SIZE, DEFAULT_SIZE)) != CVR_OK) return s;
    if (tok_is(c, "clear")) {
        if ((s = need_args(sc, "clear", na, 4)) != CVR_OK) return s;
        double v[4];
        static const char *const names[4] = {"r", "g", "b", "a"};
        for (int i = 0; i < 4; i++)
            if ((s = parse_num(sc, &a[i], names[i], &v[i])) != CVR_OK) return s;
        if ((s = cvr_raster_flush(sc->r)) != CVR_OK) return s;
        cvr_fb_clear(sc->fb, (float)v[0], (float)v[1], (float)v[2], (float)v[3]);
        return CVR_OK;
    }
    if (tok_is(c, "blend")) {
        if ((s = need_args(sc, "blend", na, 2)) != CVR_OK) return s;
        int f0 = factor_of(&a[0]), f1 = factor_of(&a[1]);
        if (f0 < 0) return perr(sc, "unknown blend factor '%s' (zero one sc msc dc mdc sa msa da mda)%s", tok_str(&a[0], buf, sizeof buf), "");
        if (f1 < 0) return perr(sc, "unknown blend factor '%s' (zero one sc msc dc mdc sa msa da mda)%s", tok_str(&a[1], buf, sizeof buf), "");
        return cvr_raster_blend(sc->r, (cvr_blend_factor)f0, (cvr_blend_factor)f1);
    }
    if (tok_is(c, "dither")) {
        if ((s = need_args(sc, "dither", na, 1)) != CVR_OK) return s;
        if (tok_is(&a[0], "on")) return cvr_raster_dither(sc->r, 1);
        if (tok_is(&a[0], "off")) return cvr_raster_dither(sc->r, 0);
        return perr(sc, "dither: expected on or off, got '%s'%s", tok_str(&a[0], buf, sizeof buf), "");
    }
    if (tok_is(c, "product")) {
        if ((s = need_args(sc, "product", na, 1)) != CVR_OK) return s;
        if (tok_is(&a[0], "round")) return cvr_raster_product_rule(sc->r, CVR_PRODUCT_ROUND);
        if (tok_is(&a[0], "trunc")) return cvr_raster_product_rule(sc->r, CVR_PRODUCT_TRUNC);
        return perr(sc, "product: expected round or trunc, got '%s'%s", tok_str(&a[0], buf, sizeof buf), "");
    }
    struct { const char *name; int nv; } prims[] = {{"tri", 3}, {"quad", 4}, {"point", 1}, {"line", 2}, {"poly", 0}};
    for (size_t p = 0; p < sizeof prims / sizeof prims[0]; p++) {
        if (!tok_is(c, prims[p].name)) continue;
        long nv = prims[p].nv;
        const tok *vt = a;
        size_t nvt = na;
        if (nv == 0) { /* poly N ... */
            if (na < 1) return perr(sc, "'poly' needs a vertex count%s%s", "", "");
            if ((s = parse_int(sc, &a[0], "poly vertex count", 3, CVR_SCRIPT_MAX_POLY, &nv)) != CVR_OK) return s;
            vt = a + 1;
            nvt = na - 1;
        }
        if ((s = need_args(sc, prims[p].name, nvt, (size_t)nv * 6)) != CVR_OK) return s;
        if ((s = line_limit(sc, CVR__LIM_PRIMITIVES, ++sc->prims)) != CVR_OK) return s;
        for (long i = 0; i < nv; i++)
            if ((s = parse_vertex(sc, &vt[6 * i], &sc->v[i])) != CVR_OK) return s;
        switch (prims[p].nv) {
        case 3: return cvr_raster_triangle(sc->r, &sc->v[0], &sc->v[1], &sc->v[2]);
        case 4: return cvr_raster_quad(sc->r, sc->v);
        case 1: return cvr_raster_point(sc->r, &sc->v[0]);
        case 2: return cvr_raster_line(sc->r, &sc->v[0], &sc->v[1]);
        default: return cvr_raster_polygon(sc->r, (int)nv, sc->v);
        }
    }
    return perr(sc, "unknown command '%s'%s", tok_str(c, buf, sizeof buf), "");
}

/* Split [p, end) into tokens, stopping at '#'. */
static cvr_status tokenize(script *sc, const char *p, const char *end)
{
    sc->nt = 0;
    while (p < end) {
        while (p < end && (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\f' || *p == '\v')) p++;
        if (p >= end || *p == '#') break;
        const char *q = p;
        while (q < end && *q != ' ' && *q != '\t' && *q != '\r' && *q != '\f' && *q != '\v' && *q != '#') q++;
        if (sc->nt == sc->cap) {
            size_t nc = sc->cap ? sc->cap * 2 : 64;
            tok *nt = realloc(sc->t, nc * sizeof *nt);
            if (!nt) return cvr__error(sc->ctx, CVR_ERR_NOMEM, "%s:%ld: out of memory", sc->name, sc->line);
            sc->t = nt;
            sc->cap = nc;
        }
        sc->t[sc->nt].s = p;
        sc->t[sc->nt].n = (size_t)(q - p);
        sc->nt++;
        p = q;
    }
    return CVR_OK;
}

/* S4: with a trace, the script's raster has it attached from its creation, so its primitive
 * numbers (R24) are the script's primitive commands counted from 0 in file order (each command
 * submits exactly one primitive, S3); it is detached before the raster is destroyed. */
static cvr_status run_traced_c(cvr_ctx *ctx, const char *text, const char *source_name, cvr_fb_mode mode,
                               int threads, cvr_trace *trace, cvr_fb **out_fb, cvr_raster_stats *stats)
{
    if (out_fb) *out_fb = NULL;
    if (stats) memset(stats, 0, sizeof *stats);
    if (!text || !out_fb) return cvr__error(ctx, CVR_ERR_ARG, "raster script: NULL argument");
    if (mode != CVR_FB_U8 && mode != CVR_FB_F32 && mode != CVR_FB_BOTH)
        return cvr__error(ctx, CVR_ERR_ARG, "raster script: unknown framebuffer mode %d", (int)mode);
    if (threads < 0) return cvr__error(ctx, CVR_ERR_ARG, "raster script: negative thread count %d", threads);
    cvr_status s = cvr__limit(ctx, CVR__LIM_FILE_BYTES, (uint64_t)strlen(text), source_name ? source_name : "<script>");
    if (s != CVR_OK) return s;
    script sc;
    memset(&sc, 0, sizeof sc);
    sc.ctx = ctx;
    sc.name = source_name ? source_name : "<script>";
    sc.mode = mode;
    sc.threads = threads;
    sc.trace = trace;
    sc.v = malloc(sizeof *sc.v * CVR_SCRIPT_MAX_POLY);
    s = sc.v ? CVR_OK : cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", sc.name);
    const char *p = text;
    while (s == CVR_OK && *p) {
        sc.line++;
        const char *e = strchr(p, '\n');
        if (!e) e = p + strlen(p);
        s = tokenize(&sc, p, e);
        if (s == CVR_OK) s = run_line(&sc);
        p = *e ? e + 1 : e;
    }
    if (s == CVR_OK) s = ensure_fb(&sc, DEFAULT_SIZE, DEFAULT_SIZE);
    if (s == CVR_OK) s = cvr_raster_flush(sc.r);
    if (s == CVR_OK && stats) cvr_raster_get_stats(sc.r, NULL, stats);
    if (sc.r && trace) cvr_raster_set_trace(sc.r, NULL);
    cvr_raster_destroy(sc.r);
    free(sc.t);
    free(sc.v);
    if (s != CVR_OK) {
        cvr_fb_destroy(sc.fb);
        return s;
    }
    *out_fb = sc.fb;
    return CVR_OK;
}

cvr_status cvr_raster_script_run_traced(cvr_ctx *ctx, const char *text, const char *source_name, cvr_fb_mode mode,
                                        int threads, cvr_trace *trace, cvr_fb **out_fb, cvr_raster_stats *stats)
{
    cvr__c_locale cl; /* C1 of core/locale_c.c: numbers with '.' whatever the host's LC_NUMERIC */
    cvr__c_locale_enter(&cl);
    cvr_status s = run_traced_c(ctx, text, source_name, mode, threads, trace, out_fb, stats);
    cvr__c_locale_leave(&cl);
    return s;
}

cvr_status cvr_raster_script_run(cvr_ctx *ctx, const char *text, const char *source_name, cvr_fb_mode mode,
                                 int threads, cvr_fb **out_fb, cvr_raster_stats *stats)
{
    return cvr_raster_script_run_traced(ctx, text, source_name, mode, threads, NULL, out_fb, stats);
}

cvr_status cvr_raster_script_file(cvr_ctx *ctx, const char *path, cvr_fb_mode mode, int threads, cvr_fb **out_fb,
                                  cvr_raster_stats *stats)
{
    if (out_fb) *out_fb = NULL;
    if (!path || !out_fb) return cvr__error(ctx, CVR_ERR_ARG, "raster script: NULL argument");
    unsigned char *data;
    size_t n;
    cvr_status s = cvr__read_file(ctx, path, 0, NULL, &data, &n);
    if (s != CVR_OK) return s;
    char *buf = (char *)data;
    if (memchr(buf, '\0', n)) {
        free(buf);
        return cvr__error(ctx, CVR_ERR_PARSE, "%s: contains a NUL byte (not a text file)", path);
    }
    s = cvr_raster_script_run(ctx, buf, path, mode, threads, out_fb, stats);
    free(buf);
    return s;
}
