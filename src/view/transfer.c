/* transfer.c — transfer functions: piecewise-linear scalar → (r, g, b, opacity) maps, parsed
 * from a small text file, with a default. Paper sections 2 and 4 (colour and opacity from the
 * vertex values). Omits the banded functions of section 4 (a later extension of the format).
 *
 * Text format (one item per line, '#' starts a comment anywhere, blank lines ignored):
 *   space normalized|absolute      optional, at most once, default normalized
 *   S R G B OPACITY                a control point: 5 finite numbers, R G B in [0,1], OPACITY >= 0
 * At least one point. Points may come in any order (rules T1-T5 below). */
#include "cvr/transfer.h"
#include "core/ctx_internal.h"
#include "view/view_internal.h"
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct cvr_tf {
    int normalized;
    size_t n;
    cvr_tf_point *pts; /* as given (sorted), s in file space */
    cvr_tf_point *abs; /* s mapped to absolute scalar values */
    double smin, smax;
    int has_nan;       /* a ParaView preset's NanColor (tf_paraview.c), kept for export */
    double nan_rgb[3];
};

/* T1: points are sorted by s with a stable merge sort, so points with equal s keep their file
 * order (a step: below the common s the earlier point's side applies, at and above it the
 * later point's, see T3). */
static void sort_points(cvr_tf_point *p, cvr_tf_point *tmp, size_t n)
{
    for (size_t w = 1; w < n; w *= 2) {
        for (size_t lo = 0; lo < n; lo += 2 * w) {
            size_t mid = lo + w < n ? lo + w : n, hi = lo + 2 * w < n ? lo + 2 * w : n;
            size_t a = lo, b = mid, o = lo;
            while (a < mid && b < hi) tmp[o++] = (p[b].s < p[a].s) ? p[b++] : p[a++];
            while (a < mid) tmp[o++] = p[a++];
            while (b < hi) tmp[o++] = p[b++];
        }
        memcpy(p, tmp, n * sizeof *p);
    }
}

/* T2: a normalized function maps file s in [0,1] to smin + s*(smax - smin) (smin and smax
 * swapped when given reversed); an absolute one uses s as given. T2b: where that overflows (a
 * range or a position near the doubles' limits) the position is smin (1 - s) + smax s, finite for
 * s in [0, 1], and beyond [0, 1] it is clamped to -DBL_MAX or DBL_MAX: positions stay finite and
 * in order. */
static double map_s(double s, double smin, double smax)
{
    double m = smin + s * (smax - smin);
    if (isfinite(m)) return m;
    if (s >= 0.0 && s <= 1.0) return smin * (1.0 - s) + smax * s;
    return s < 0.0 ? -DBL_MAX : DBL_MAX;
}

static void map_points(cvr_tf *tf)
{
    for (size_t i = 0; i < tf->n; i++) {
        tf->abs[i] = tf->pts[i];
        if (tf->normalized) tf->abs[i].s = map_s(tf->pts[i].s, tf->smin, tf->smax);
    }
}

static cvr_status check_point(cvr_ctx *ctx, const cvr_tf_point *p, const char *name, int line)
{
    const char *what = NULL;
    if (!isfinite(p->s) || !isfinite(p->r) || !isfinite(p->g) || !isfinite(p->b) || !isfinite(p->opacity))
        what = "values must be finite";
    else if (p->r < 0.0 || p->r > 1.0 || p->g < 0.0 || p->g > 1.0 || p->b < 0.0 || p->b > 1.0)
        what = "colour components must be in [0, 1]";
    else if (p->opacity < 0.0)
        what = "opacity must be >= 0";
    if (!what) return CVR_OK;
    if (line > 0) return cvr__error(ctx, CVR_ERR_PARSE, "%s:%d: %s", name, line, what);
    return cvr__error(ctx, CVR_ERR_ARG, "transfer function: point %s: %s", name, what);
}

cvr_status cvr_tf_create(cvr_ctx *ctx, const cvr_tf_point *pts, size_t n, int normalized, cvr_tf **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "transfer function: NULL output");
    *out = NULL;
    if (!pts || n == 0) return cvr__error(ctx, CVR_ERR_ARG, "transfer function: needs at least one point");
    if (n > ((size_t)1 << 24)) return cvr__error(ctx, CVR_ERR_ARG, "transfer function: %zu points is too many", n);
    for (size_t i = 0; i < n; i++) {
        char idx[32];
        snprintf(idx, sizeof idx, "%zu", i);
        cvr_status st = check_point(ctx, &pts[i], idx, 0);
        if (st) return st;
    }
    cvr_tf *tf = calloc(1, sizeof *tf);
    cvr_tf_point *buf = calloc(3 * n, sizeof *buf);
    if (!tf || !buf) {
        free(tf);
        free(buf);
        return cvr__error(ctx, CVR_ERR_NOMEM, "transfer function: out of memory");
    }
    tf->normalized = normalized != 0;
    tf->n = n;
    tf->pts = buf;
    tf->abs = buf + n;
    memcpy(tf->pts, pts, n * sizeof *pts);
    sort_points(tf->pts, buf + 2 * n, n);
    tf->smin = 0.0;
    tf->smax = 1.0;
    map_points(tf);
    *out = tf;
    return CVR_OK;
}

cvr_status cvr_tf_create_default(cvr_ctx *ctx, cvr_tf **out)
{
    static const cvr_tf_point def[3] = {
        {0.0, 0.0, 0.0, 1.0, 0.0},
        {0.5, 0.0, 1.0, 0.0, 0.5},
        {1.0, 1.0, 0.0, 0.0, 1.0},
    };
    return cvr_tf_create(ctx, def, 3, 1, out);
}

void cvr_tf_destroy(cvr_tf *tf)
{
    if (!tf) return;
    free(tf->pts);
    free(tf);
}

/* ---- parsing ---- */

static int is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

/* Next whitespace-separated token in [p, end): sets tok and len, advances p; 0 when none. */
static int next_token(const char **p, const char *end, const char **tok, size_t *len)
{
    const char *s = *p;
    while (s < end && is_space(*s)) s++;
    if (s >= end) { *p = s; return 0; }
    const char *t = s;
    while (s < end && !is_space(*s)) s++;
    *tok = t;
    *len = (size_t)(s - t);
    *p = s;
    return 1;
}

static int tok_is(const char *tok, size_t len, const char *word)
{
    return strlen(word) == len && memcmp(tok, word, len) == 0;
}

/* 1 when the token is a whole finite-or-not number (checked for finiteness by the caller). */
static int parse_number(const char *tok, size_t len, double *out)
{
    char buf[64];
    if (len == 0 || len >= sizeof buf) return 0;
    memcpy(buf, tok, len);
    buf[len] = '\0';
    char *end;
    errno = 0;
    double v = strtod(buf, &end);
    if (*end != '\0' || end == buf) return 0;
    if (errno == ERANGE && fabs(v) > 1.0) return 0; /* overflow; underflow to ~0 is accepted */
    *out = v;
    return 1;
}

static cvr_status tf_parse_text(cvr_ctx *ctx, const char *text, const char *name, cvr_tf **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "transfer function: NULL output");
    *out = NULL;
    if (!text) return cvr__error(ctx, CVR_ERR_ARG, "transfer function: NULL text");
    if (!name) name = "transfer function";
    cvr_status ls = cvr__limit(ctx, CVR__LIM_FILE_BYTES, (uint64_t)strlen(text), name);
    if (ls != CVR_OK) return ls;
    size_t cap = 16, n = 0;
    cvr_tf_point *pts = malloc(cap * sizeof *pts);
    if (!pts) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", name);
    int normalized = 1, space_line = 0, line = 0;
    cvr_status st = CVR_OK;
    const char *s = text;
    while (*s && st == CVR_OK) {
        line++;
        const char *eol = strchr(s, '\n');
        if (!eol) eol = s + strlen(s);
        const char *end = memchr(s, '#', (size_t)(eol - s));
        if (!end) end = eol;
        const char *p = s, *tok[6];
        size_t len[6];
        int nt = 0;
        while (nt < 6 && next_token(&p, end, &tok[nt], &len[nt])) nt++;
        const char *extra;
        size_t elen;
        int more = next_token(&p, end, &extra, &elen);
        s = *eol ? eol + 1 : eol;
        if (nt == 0) continue;
        double v[5];
        if (tok_is(tok[0], len[0], "space")) {
            if (space_line) {
                st = cvr__error(ctx, CVR_ERR_PARSE, "%s:%d: second 'space' line (first on line %d)", name, line, space_line);
            } else if (nt != 2 || more) {
                st = cvr__error(ctx, CVR_ERR_PARSE, "%s:%d: expected 'space normalized' or 'space absolute'", name, line);
            } else if (tok_is(tok[1], len[1], "normalized")) {
                normalized = 1;
            } else if (tok_is(tok[1], len[1], "absolute")) {
                normalized = 0;
            } else {
                st = cvr__error(ctx, CVR_ERR_PARSE, "%s:%d: unknown space '%.*s' (normalized or absolute)", name,
                                line, (int)(len[1] > 40 ? 40 : len[1]), tok[1]);
            }
            if (!st) space_line = line;
            continue;
        }
        if (!parse_number(tok[0], len[0], &v[0])) {
            st = cvr__error(ctx, CVR_ERR_PARSE, "%s:%d: unknown keyword '%.*s'", name, line,
                            (int)(len[0] > 40 ? 40 : len[0]), tok[0]);
            continue;
        }
        if (nt != 5 || more) {
            st = cvr__error(ctx, CVR_ERR_PARSE, "%s:%d: expected 5 numbers (scalar r g b opacity), got %s%d", name,
                            line, more ? "more than " : "", nt);
            continue;
        }
        for (int t = 1; t < 5 && !st; t++)
            if (!parse_number(tok[t], len[t], &v[t]))
                st = cvr__error(ctx, CVR_ERR_PARSE, "%s:%d: '%.*s' is not a number", name, line,
                                (int)(len[t] > 40 ? 40 : len[t]), tok[t]);
        if (st) continue;
        cvr_tf_point pt = {v[0], v[1], v[2], v[3], v[4]};
        st = check_point(ctx, &pt, name, line);
        if (st) continue;
        if (n == cap) {
            if (cap >= ((size_t)1 << 24)) {
                st = cvr__error(ctx, CVR_ERR_PARSE, "%s:%d: too many points", name, line);
                continue;
            }
            cvr_tf_point *np = realloc(pts, 2 * cap * sizeof *pts);
            if (!np) {
                st = cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", name);
                continue;
            }
            pts = np;
            cap *= 2;
        }
        pts[n++] = pt;
    }
    if (!st && n == 0) st = cvr__error(ctx, CVR_ERR_PARSE, "%s: no control points (need 'scalar r g b opacity' lines; %d lines read)", name, line);
    if (!st) st = cvr_tf_create(ctx, pts, n, normalized, out);
    free(pts);
    return st;
}

/* C1 (src/core/locale_c.c): the text's numbers are read with strtod in the "C" locale, whatever
 * LC_NUMERIC the host program set, so "0.5" is one half under a decimal-comma locale too. */
cvr_status cvr_tf_parse(cvr_ctx *ctx, const char *text, const char *name, cvr_tf **out)
{
    cvr__c_locale cl;
    cvr__c_locale_enter(&cl);
    cvr_status st = tf_parse_text(ctx, text, name, out);
    cvr__c_locale_leave(&cl);
    return st;
}

/* A preset (tf_paraview.c) made into a function, its NanColor kept. */
static cvr_status from_preset(cvr_ctx *ctx, const char *text, size_t len, const char *name, const char *preset,
                              cvr_tf **out)
{
    cvr__tf_preset pr;
    cvr_status st = cvr__tf_paraview_parse(ctx, text, len, name, preset, &pr);
    if (!st) st = cvr_tf_create(ctx, pr.pts, pr.n, pr.normalized, out);
    if (!st && pr.has_nan) {
        (*out)->has_nan = 1;
        memcpy((*out)->nan_rgb, pr.nan_rgb, sizeof pr.nan_rgb);
    }
    free(pr.pts);
    return st;
}

/* preset_mode: 0 the text format or a preset by PV1, 1 a preset named `preset` (or the only one) */
static cvr_status load(cvr_ctx *ctx, const char *path, int preset_mode, const char *preset, cvr_tf **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "transfer function: NULL output");
    *out = NULL;
    if (!path) return cvr__error(ctx, CVR_ERR_ARG, "transfer function: NULL path");
    unsigned char *data;
    size_t len;
    /* a transfer function is a few lines: a file over 64 MiB is something else */
    cvr_status st = cvr__read_file(ctx, path, (size_t)64 << 20, "a transfer function", &data, &len);
    char *buf = (char *)data;
    if (!st) {
        if (preset_mode || cvr__tf_is_preset(path, buf, len)) st = from_preset(ctx, buf, len, path, preset, out);
        else if (memchr(buf, '\0', len)) st = cvr__error(ctx, CVR_ERR_PARSE, "%s: contains a NUL byte, not text", path);
        else st = cvr_tf_parse(ctx, buf, path, out);
    }
    free(buf);
    return st;
}

cvr_status cvr_tf_load(cvr_ctx *ctx, const char *path, cvr_tf **out) { return load(ctx, path, 0, NULL, out); }

cvr_status cvr_tf_list_presets(cvr_ctx *ctx, const char *path, char **list)
{
    if (!list) return cvr__error(ctx, CVR_ERR_ARG, "cvr_tf_list_presets: NULL output");
    *list = NULL;
    if (!path) return cvr__error(ctx, CVR_ERR_ARG, "cvr_tf_list_presets: NULL path");
    unsigned char *data;
    size_t len;
    cvr_status st = cvr__read_file(ctx, path, (size_t)64 << 20, "a preset file", &data, &len);
    if (!st) st = cvr__tf_paraview_list(ctx, (const char *)data, len, path, list);
    free(data);
    return st;
}

cvr_status cvr_tf_load_preset(cvr_ctx *ctx, const char *path, const char *preset, cvr_tf **out)
{
    return load(ctx, path, 1, preset, out);
}

cvr_status cvr_tf_parse_preset(cvr_ctx *ctx, const char *text, size_t len, const char *name, const char *preset,
                               cvr_tf **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "transfer function: NULL output");
    *out = NULL;
    if (!text) return cvr__error(ctx, CVR_ERR_ARG, "transfer function: NULL text");
    return from_preset(ctx, text, len, name, preset, out);
}

int cvr_tf_nan_color(const cvr_tf *tf, double rgb[3])
{
    if (!tf || !tf->has_nan) return 0;
    if (rgb) memcpy(rgb, tf->nan_rgb, sizeof tf->nan_rgb);
    return 1;
}

const cvr_tf_point *cvr__tf_points_file(const cvr_tf *tf) { return tf ? tf->pts : NULL; }

void cvr_tf_set_range(cvr_tf *tf, double smin, double smax)
{
    if (!tf || !isfinite(smin) || !isfinite(smax)) return;
    if (smin > smax) { double t = smin; smin = smax; smax = t; }
    tf->smin = smin;
    tf->smax = smax;
    map_points(tf);
}

int cvr_tf_is_normalized(const cvr_tf *tf) { return tf ? tf->normalized : 0; }
size_t cvr_tf_num_points(const cvr_tf *tf) { return tf ? tf->n : 0; }
const cvr_tf_point *cvr_tf_points_abs(const cvr_tf *tf) { return tf ? tf->abs : NULL; }

void cvr_tf_eval(const cvr_tf *tf, double s, double rgba[4])
{
    const cvr_tf_point *p = tf->abs;
    size_t n = tf->n;
    /* T4: clamped outside: below the first point's s (and NaN) gives the first point, at or
     * above the last point's s gives the last point. */
    const cvr_tf_point *q = NULL;
    if (!(s >= p[0].s)) q = &p[0];
    else if (s >= p[n - 1].s) q = &p[n - 1];
    if (q) {
        rgba[0] = q->r;
        rgba[1] = q->g;
        rgba[2] = q->b;
        rgba[3] = q->opacity;
        return;
    }
    /* T3: binary search for p[lo].s <= s < p[lo+1].s; with duplicated s values lo is the last
     * of them, so at a step the later point applies. */
    size_t lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        if (p[mid].s > s) hi = mid;
        else lo = mid;
    }
    const cvr_tf_point *a = &p[lo], *b = &p[hi];
    /* T5: t = (s - s0) / (s1 - s0) with s1 > s0; each channel a + t (b - a). */
    double t = (s - a->s) / (b->s - a->s);
    /* T5b: when s1 - s0 (or s - s0) overflows, the same ratio of halved operands, within [0, 1] */
    if (!isfinite(t)) {
        t = (s / 2 - a->s / 2) / (b->s / 2 - a->s / 2);
        t = t > 0.0 ? (t < 1.0 ? t : 1.0) : 0.0;
    }
    rgba[0] = a->r + t * (b->r - a->r);
    rgba[1] = a->g + t * (b->g - a->g);
    rgba[2] = a->b + t * (b->b - a->b);
    rgba[3] = a->opacity + t * (b->opacity - a->opacity);
}
