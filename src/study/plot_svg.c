/* plot_svg.c — the studies' SVG 1.1 plot writer (plot_svg.h documents the document structure).
 * Everything is computed from the arguments: numbers go through snprintf with the calling thread
 * in the C locale (rule C1, core/locale_c.c; fix_decimal still turns any other separator into
 * '.' should the switch fail for want of memory), so the bytes do not depend on the locale, the
 * clock or the machine's libm beyond log10/pow/floor. */
#include "plot_svg.h"
#include "core/ctx_internal.h"
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define DEFAULT_W 720
#define DEFAULT_H 480
#define MIN_SIDE 120
#define MAX_SIDE 20000
#define MAX_TICKS 64
#define LIN_MAX 1e300 /* linear axes end within +-LIN_MAX */
#define LIN_MIN 1e-290 /* and tick at least LIN_MIN apart */

/* ---- a growing string ---- */
typedef struct sbuf {
    char *p;
    size_t len, cap;
    int nomem;
} sbuf;

static void sb_putn(sbuf *b, const char *s, size_t n)
{
    if (b->nomem) return;
    if (b->len + n + 1 > b->cap) {
        size_t cap = b->cap ? b->cap : 4096;
        while (cap < b->len + n + 1) {
            if (cap > SIZE_MAX / 2) { b->nomem = 1; return; }
            cap *= 2;
        }
        char *q = realloc(b->p, cap);
        if (!q) { b->nomem = 1; return; }
        b->p = q;
        b->cap = cap;
    }
    memcpy(b->p + b->len, s, n);
    b->len += n;
    b->p[b->len] = '\0';
}
static void sb_put(sbuf *b, const char *s) { sb_putn(b, s, strlen(s)); }

/* ---- numbers, independent of the locale ---- */

/* Repair snprintf's output in place: any run of bytes that are not digits, signs, 'e' or the
 * letters of inf/nan is one decimal separator (a locale's may be several bytes) and becomes '.'. */
static void fix_decimal(char *s)
{
    char *w = s;
    for (const char *r = s; *r;) {
        char c = *r;
        if ((c >= '0' && c <= '9') || c == '-' || c == '+' || c == 'e' || c == 'E') {
            *w++ = c;
            r++;
        } else {
            *w++ = '.';
            while (*r && !((*r >= '0' && *r <= '9') || *r == '-' || *r == '+' || *r == 'e' || *r == 'E')) r++;
        }
    }
    *w = '\0';
}

/* Drop trailing zeros of a fraction ("12.50" -> "12.5", "3.00" -> "3"), before any exponent,
 * and turn "-0" into "0". */
static void trim_number(char *s, size_t cap)
{
    char *e = strchr(s, 'e');
    char exp[16] = "";
    if (e) {
        snprintf(exp, sizeof exp, "%s", e);
        *e = '\0';
    }
    char *dot = strchr(s, '.');
    if (dot) {
        char *end = s + strlen(s);
        while (end > dot + 1 && end[-1] == '0') *--end = '\0';
        if (end == dot + 1) *dot = '\0';
    }
    if (!strcmp(s, "-0")) memmove(s, s + 1, 2);
    if (exp[0]) {
        /* "e+07" -> "e7", "e-05" -> "e-5" */
        const char *d = exp + 1;
        int neg = *d == '-';
        if (*d == '+' || *d == '-') d++;
        while (*d == '0' && d[1]) d++;
        size_t n = strlen(s);
        snprintf(s + n, cap - n, "e%s%s", neg ? "-" : "", d);
    }
}

/* A coordinate in pixels: at most 2 decimals, trailing zeros dropped. buf: 32 bytes. */
static const char *fmt_px(char *buf, double v)
{
    if (!(v > -1e6)) v = -1e6; /* far outside the drawing; the clip path hides it (and NaN) */
    if (v > 1e6) v = 1e6;
    snprintf(buf, 32, "%.2f", v);
    fix_decimal(buf);
    trim_number(buf, 32);
    return buf;
}

static void put_px(sbuf *b, double v)
{
    char t[32];
    sb_put(b, fmt_px(t, v));
}

static void put_int(sbuf *b, long v)
{
    char t[32];
    snprintf(t, sizeof t, "%ld", v);
    sb_put(b, t);
}

/* ---- text: valid UTF-8 and XML-escaped ---- */

/* The next code point of s (at most n bytes) in *cp; returns its length in bytes (>= 1). Invalid
 * sequences and characters XML 1.0 cannot hold come back as U+FFFD, one byte consumed. */
static size_t utf8_next(const unsigned char *s, size_t n, unsigned *cp)
{
    unsigned c = s[0];
    size_t len = c < 0x80 ? 1 : (c & 0xE0) == 0xC0 ? 2 : (c & 0xF0) == 0xE0 ? 3 : (c & 0xF8) == 0xF0 ? 4 : 0;
    if (len == 0 || len > n) { *cp = 0xFFFD; return 1; }
    unsigned v = len == 1 ? c : len == 2 ? (c & 0x1F) : len == 3 ? (c & 0x0F) : (c & 0x07);
    for (size_t i = 1; i < len; i++) {
        if ((s[i] & 0xC0) != 0x80) { *cp = 0xFFFD; return 1; }
        v = (v << 6) | (s[i] & 0x3F);
    }
    static const unsigned minv[5] = {0, 0, 0x80, 0x800, 0x10000};
    if (v < minv[len] || v > 0x10FFFF || (v >= 0xD800 && v <= 0xDFFF) || v == 0xFFFE || v == 0xFFFF ||
        (v < 0x20 && v != '\t' && v != '\n' && v != '\r')) {
        *cp = 0xFFFD;
        return len == 1 ? 1 : len;
    }
    *cp = v;
    return len;
}

static void put_cp(sbuf *b, unsigned cp)
{
    char t[8];
    switch (cp) {
    case '&': sb_put(b, "&amp;"); return;
    case '<': sb_put(b, "&lt;"); return;
    case '>': sb_put(b, "&gt;"); return;
    case '"': sb_put(b, "&quot;"); return;
    case '\'': sb_put(b, "&apos;"); return;
    case '\t': case '\n': case '\r': sb_put(b, " "); return; /* one line of text */
    default: break;
    }
    size_t n;
    if (cp < 0x80) { t[0] = (char)cp; n = 1; }
    else if (cp < 0x800) { t[0] = (char)(0xC0 | (cp >> 6)); t[1] = (char)(0x80 | (cp & 0x3F)); n = 2; }
    else if (cp < 0x10000) {
        t[0] = (char)(0xE0 | (cp >> 12)); t[1] = (char)(0x80 | ((cp >> 6) & 0x3F)); t[2] = (char)(0x80 | (cp & 0x3F)); n = 3;
    } else {
        t[0] = (char)(0xF0 | (cp >> 18)); t[1] = (char)(0x80 | ((cp >> 12) & 0x3F));
        t[2] = (char)(0x80 | ((cp >> 6) & 0x3F)); t[3] = (char)(0x80 | (cp & 0x3F)); n = 4;
    }
    sb_putn(b, t, n);
}

/* Code points in the first n bytes of s. */
static size_t utf8_count(const char *s, size_t n)
{
    size_t k = 0;
    unsigned cp;
    for (size_t i = 0; i < n; k++) i += utf8_next((const unsigned char *)s + i, n - i, &cp);
    return k;
}

/* Escaped text of s[0..n), at most maxcp code points: a longer text ends in "…". maxcp 0: all. */
static void put_text_n(sbuf *b, const char *s, size_t n, size_t maxcp)
{
    int cut = maxcp > 0 && utf8_count(s, n) > maxcp;
    size_t k = 0;
    unsigned cp;
    for (size_t i = 0; i < n; k++) {
        if (cut && k + 1 >= maxcp) break;
        i += utf8_next((const unsigned char *)s + i, n - i, &cp);
        put_cp(b, cp);
    }
    if (cut) put_cp(b, 0x2026);
}
static void put_text(sbuf *b, const char *s, size_t maxcp) { if (s) put_text_n(b, s, strlen(s), maxcp); }

/* ---- axes ---- */

typedef struct axis {
    int log;           /* 1: log10 */
    double lo, hi;     /* the drawn range (log: exponents of 10) */
    int nt;            /* major ticks */
    double tv[MAX_TICKS];        /* their values (log: exponents) */
    char tl[MAX_TICKS][32];      /* their labels */
    int nm;            /* minor ticks (log axes) */
    double mv[MAX_TICKS * 8];    /* their positions (log: log10 of the value) */
} axis;

static int is_fin(double v) { return isfinite(v); }
static int usable(const axis *a, double v) { return is_fin(v) && (!a->log || v > 0); }

/* The label of a linear tick v on a step of m x 10^e. */
static void linear_label(char *out, double v, int e, double maxabs)
{
    if (v == 0) { strcpy(out, "0"); return; }
    if (maxabs >= 1e7 || e < -5) {
        int digits = maxabs > 0 ? (int)floor(log10(maxabs)) - e : 0; /* significant digits a step needs */
        if (digits < 0) digits = 0;
        if (digits > 15) digits = 15;
        snprintf(out, 32, "%.*e", digits, v);
    } else {
        snprintf(out, 32, "%.*f", e < 0 ? -e : 0, v);
    }
    fix_decimal(out);
    trim_number(out, 32);
}

static void decade_label(char *out, int k)
{
    if (k >= -4 && k <= 5) {
        snprintf(out, 32, "%.*f", k < 0 ? -k : 0, pow(10.0, k));
        fix_decimal(out);
    } else {
        snprintf(out, 32, "1e%d", k);
    }
}

/* floor(log10(v)) for v > 0, made exact at powers of ten. */
static int decade_floor(double v)
{
    double l = floor(log10(v));
    if (l > 400) l = 400;
    if (l < -400) l = -400;
    int k = (int)l;
    if (k > -300 && k < 300) {
        if (pow(10.0, k) > v) k--;
        else if (pow(10.0, k + 1) <= v) k++;
    }
    return k;
}

static void linear_ticks(axis *a, double lo, double hi, int have)
{
    if (!have) { lo = 0; hi = 1; }
    /* the axis spans at most +-LIN_MAX (values beyond are drawn outside, clipped), so that no
     * tick overflows */
    if (lo < -LIN_MAX) lo = -LIN_MAX;
    if (hi > LIN_MAX) hi = LIN_MAX;
    if (lo > LIN_MAX) lo = LIN_MAX;
    if (hi < -LIN_MAX) hi = -LIN_MAX;
    double mag = fabs(lo) > fabs(hi) ? fabs(lo) : fabs(hi);
    double raw = hi / 6 - lo / 6; /* aim at about 6 intervals */
    if (!(hi - lo > mag * 1e-12) || !(raw >= LIN_MIN)) {
        /* all equal, nearly, or a range too small to tick: widen around the value */
        double mid = lo / 2 + hi / 2;
        double half = fabs(mid) < LIN_MIN * 100 ? 1 : fabs(mid) * 0.1;
        if (fabs(mid) < LIN_MIN * 100) mid = 0;
        lo = mid - half;
        hi = mid + half;
        raw = hi / 6 - lo / 6;
    }
    int e = (int)floor(log10(raw));
    double p = pow(10.0, e), step = p;
    static const double ms[4] = {1, 2, 5, 10};
    int mi = 0;
    while (mi < 3 && ms[mi] * p < raw * (1 - 1e-9)) mi++;
    step = ms[mi] * p;
    if (mi == 3) e++;
    /* the axis ends on ticks; a value a rounding error past a tick counts as on it */
    double i0 = floor(lo / step + 1e-9), i1 = ceil(hi / step - 1e-9);
    if (i1 - i0 < 1) i1 = i0 + 1;
    if (i1 - i0 > MAX_TICKS - 1) i1 = i0 + MAX_TICKS - 1;
    a->lo = i0 * step;
    a->hi = i1 * step;
    double maxabs = fabs(a->lo) > fabs(a->hi) ? fabs(a->lo) : fabs(a->hi);
    a->nt = 0;
    for (double i = i0; i <= i1 && a->nt < MAX_TICKS; i += 1) {
        double v = i == 0 ? 0 : i * step;
        a->tv[a->nt] = v;
        linear_label(a->tl[a->nt], v, e, maxabs);
        a->nt++;
    }
    a->nm = 0;
}

static void log_ticks(axis *a, double lo, double hi, int have)
{
    int k0 = 0, k1 = 1;
    if (have) {
        k0 = decade_floor(lo);
        k1 = decade_floor(hi);
        if (pow(10.0, k1) < hi || k1 == k0) k1++;
    }
    int span = k1 - k0;
    int every = 1;
    while (span / every > 8) every = every < 2 ? 2 : every < 5 ? 5 : every * 2;
    if (every > 1) { /* labelled decades on multiples of `every` */
        k0 = (int)floor((double)k0 / every) * every;
        k1 = (int)ceil((double)k1 / every) * every;
    }
    a->lo = k0;
    a->hi = k1;
    a->nt = 0;
    a->nm = 0;
    for (int k = k0; k <= k1; k++) {
        if ((k - k0) % every == 0) {
            if (a->nt < MAX_TICKS) {
                a->tv[a->nt] = k;
                decade_label(a->tl[a->nt], k);
                a->nt++;
            }
        } else if (a->nm < MAX_TICKS * 8) {
            a->mv[a->nm++] = k; /* an unlabelled decade */
        }
        if (every == 1 && k < k1 && span <= 12)
            for (int m = 2; m <= 9; m++)
                if (a->nm < MAX_TICKS * 8) a->mv[a->nm++] = k + log10((double)m);
    }
}

/* Position of data value v along the axis, 0..1. */
static double axis_frac(const axis *a, double v)
{
    double t = a->log ? log10(v) : v;
    return (t - a->lo) / (a->hi - a->lo);
}
/* Position of a tick (already in axis units), 0..1. */
static double tick_frac(const axis *a, double t) { return (t - a->lo) / (a->hi - a->lo); }

/* Whether an axis asked as `want` (1, 0, -1) is logarithmic for these values. */
static int decide_log(int want, const cvr__plot_series *s, size_t ns, int use_y)
{
    if (want >= 0) return want;
    double mn = INFINITY, mx = -INFINITY;
    size_t count = 0;
    for (size_t i = 0; i < ns; i++)
        for (size_t j = 0; j < s[i].n; j++) {
            double v = use_y ? s[i].y[j] : s[i].x[j];
            if (!is_fin(v)) continue;
            if (v <= 0) return 0;
            if (v < mn) mn = v;
            if (v > mx) mx = v;
            count++;
        }
    return count > 0 && mx / mn >= 100;
}

/* ---- markers and palette ---- */

static const char *const palette[8] = {"#0072b2", "#d55e00", "#009e73", "#cc79a7",
                                       "#e69f00", "#56b4e9", "#8c564b", "#000000"};
enum { MK_CIRCLE, MK_SQUARE, MK_TRIANGLE, MK_DIAMOND, MK_TRIANGLE_DOWN, MK_PLUS, MK_CROSS, MK_OPEN_CIRCLE };

static int colour_of(size_t i) { return (int)(i % 8); }
static int marker_of(size_t i) { return (int)((i + i / 8) % 8); }

/* The <g> opening that styles markers of shape m in colour c. */
static void put_marker_style(sbuf *b, int m, const char *c)
{
    if (m == MK_PLUS || m == MK_CROSS) {
        sb_put(b, " fill=\"none\" stroke=\""); sb_put(b, c); sb_put(b, "\" stroke-width=\"1.5\"");
    } else if (m == MK_OPEN_CIRCLE) {
        sb_put(b, " fill=\"#ffffff\" stroke=\""); sb_put(b, c); sb_put(b, "\" stroke-width=\"1.5\"");
    } else {
        sb_put(b, " fill=\""); sb_put(b, c); sb_put(b, "\" stroke=\"none\"");
    }
}

static void put_pt(sbuf *b, double x, double y)
{
    put_px(b, x);
    sb_put(b, ",");
    put_px(b, y);
}

static void put_marker(sbuf *b, int m, double x, double y)
{
    switch (m) {
    case MK_CIRCLE: case MK_OPEN_CIRCLE:
        sb_put(b, "<circle class=\"marker\" cx=\""); put_px(b, x); sb_put(b, "\" cy=\""); put_px(b, y);
        sb_put(b, "\" r=\"3.5\"/>");
        break;
    case MK_SQUARE:
        sb_put(b, "<rect class=\"marker\" x=\""); put_px(b, x - 3); sb_put(b, "\" y=\""); put_px(b, y - 3);
        sb_put(b, "\" width=\"6\" height=\"6\"/>");
        break;
    case MK_TRIANGLE:
        sb_put(b, "<path class=\"marker\" d=\"M"); put_pt(b, x, y - 4); sb_put(b, "l3.5,6.5h-7z\"/>");
        break;
    case MK_DIAMOND:
        sb_put(b, "<path class=\"marker\" d=\"M"); put_pt(b, x, y - 4.5); sb_put(b, "l4,4.5l-4,4.5l-4,-4.5z\"/>");
        break;
    case MK_TRIANGLE_DOWN:
        sb_put(b, "<path class=\"marker\" d=\"M"); put_pt(b, x, y + 4); sb_put(b, "l3.5,-6.5h-7z\"/>");
        break;
    case MK_PLUS:
        sb_put(b, "<path class=\"marker\" d=\"M"); put_pt(b, x - 4, y); sb_put(b, "h8M"); put_pt(b, x, y - 4);
        sb_put(b, "v8\"/>");
        break;
    default: /* MK_CROSS */
        sb_put(b, "<path class=\"marker\" d=\"M"); put_pt(b, x - 3.2, y - 3.2); sb_put(b, "l6.4,6.4M");
        put_pt(b, x - 3.2, y + 3.2); sb_put(b, "l6.4,-6.4\"/>");
        break;
    }
}

/* ---- layout ---- */

/* ---- text that fits (rule P1) ----
 * P1 No drawn text is cut. A text's width is estimated as CW (CW_BOLD for bold) em per code
 *    point; a title, axis label or legend entry that is wider than its room is first set in a
 *    smaller font (down to a floor), then wrapped at spaces (a word longer than a line is broken),
 *    then set smaller still until it fits its most lines. Margins grow with the lines; a legend
 *    that does not fit the height makes the canvas taller. Only the caption (the command line)
 *    is ellipsised after 3 lines.
 * P2 Legend entries are shortened by what they share: when every name has the same number of
 *    space-separated words and some word is the same in all of them, those words become the
 *    legend's heading and each entry shows only what differs. Two entries that read the same
 *    get " (2)", " (3)"... */
#define CW 0.62      /* em per code point, regular (sans-serif digits and lower case are ~0.55) */
#define CW_BOLD 0.68
#define LEGEND_FS 11.0
#define LEGEND_MIN_FS 8.0

typedef struct layout {
    int w, h;
    double px0, px1, py0, py1;      /* plot area: x from px0 to px1, y from py0 (top) to py1 */
    double lx, ly, lw, lh;          /* legend box */
    double lfs, lline;              /* legend font size and line height */
    char **leg;                     /* per series: its legend text, lines split by '\n' */
    char *head;                     /* the legend's heading (P2), NULL when none */
    char *title, *xlab, *ylab;      /* wrapped texts ('\n' between lines), NULL when none */
    double title_fs, xlab_fs, ylab_fs;
    int title_lines, xlab_lines, ylab_lines;
    int cap_lines;
    size_t cap_start[3], cap_len[3]; /* caption lines: byte ranges of p->caption */
    int cap_cut;                     /* the last line is ellipsised */
    size_t cap_chars;                /* code points per line */
    int nomem;
} layout;

static int is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

/* Break the caption into at most 3 lines of at most L->cap_chars code points, at spaces where
 * possible; what does not fit ends the last line in "…". */
static void wrap_caption(layout *L, const char *c)
{
    L->cap_lines = 0;
    L->cap_cut = 0;
    if (!c) return;
    size_t n = strlen(c), i = 0, maxc = L->cap_chars;
    while (i < n && is_space(c[i])) i++;
    while (i < n && L->cap_lines < 3) {
        /* the byte offset after maxc code points from i, and the last space before it */
        size_t j = i, k = 0, brk = 0;
        unsigned cp;
        while (j < n && k < maxc) {
            if (is_space(c[j]) && j > i) brk = j;
            j += utf8_next((const unsigned char *)c + j, n - j, &cp);
            k++;
        }
        size_t end = j;
        if (j < n && !is_space(c[j]) && brk > i && L->cap_lines < 2) end = brk; /* break at a space */
        L->cap_start[L->cap_lines] = i;
        L->cap_len[L->cap_lines] = end - i;
        L->cap_lines++;
        i = end;
        while (i < n && is_space(c[i])) i++;
        if (i < n && L->cap_lines == 3) {
            L->cap_cut = 1;
            /* the last line runs on: give it the rest, put_text_n ellipsises at cap_chars */
            L->cap_len[2] = n - L->cap_start[2];
        }
    }
}

/* s with runs of white space as one space, trimmed; malloc'd (NULL without memory). */
static char *squeeze(const char *s)
{
    size_t n = strlen(s);
    char *o = malloc(n + 1), *w = o;
    if (!o) return NULL;
    for (const char *r = s; *r; r++) {
        if (is_space(*r)) {
            if (w > o && w[-1] != ' ') *w++ = ' ';
        } else {
            *w++ = *r;
        }
    }
    if (w > o && w[-1] == ' ') w--;
    *w = '\0';
    return o;
}

/* s wrapped into lines of at most cap code points (P1): a copy with '\n' between lines, breaking
 * at the last space that fits, else inside the word. *lines: how many; *widest: the longest
 * line's code points. NULL without memory. */
static char *wrap_text(const char *s, size_t cap, int *lines, size_t *widest)
{
    char *t = squeeze(s);
    if (!t) return NULL;
    size_t n = strlen(t);
    char *o = malloc(2 * n + 2), *w = o;
    if (!o) { free(t); return NULL; }
    if (cap < 1) cap = 1;
    *lines = 0;
    *widest = 0;
    size_t i = 0;
    while (i < n || *lines == 0) {
        size_t j = i, k = 0, brk = 0, kbrk = 0;
        unsigned cp;
        while (j < n && k < cap) {
            if (t[j] == ' ' && j > i) { brk = j; kbrk = k; }
            j += utf8_next((const unsigned char *)t + j, n - j, &cp);
            k++;
        }
        size_t end = j, kk = k;
        if (j < n && t[j] != ' ' && brk > i) { end = brk; kk = kbrk; }
        if (*lines) *w++ = '\n';
        memcpy(w, t + i, end - i);
        w += end - i;
        (*lines)++;
        if (kk > *widest) *widest = kk;
        i = end;
        while (i < n && t[i] == ' ') i++;
        if (i >= n) break;
    }
    *w = '\0';
    free(t);
    return o;
}

/* Fit s into avail pixels (P1): *fs from fs_max down to fs_min on one line, else wrapped at
 * fs_min into at most max_lines lines, else smaller. Returns the wrapped copy (NULL without
 * memory), *lines its lines. */
static char *fit_text(const char *s, double avail, double fs_max, double fs_min, double cw, int max_lines,
                      double *fs, int *lines)
{
    char *t = squeeze(s);
    if (!t) return NULL;
    size_t n = utf8_count(t, strlen(t)), widest;
    free(t);
    if (avail < 10) avail = 10;
    if (n == 0 || avail / (cw * (double)n) >= fs_max) {
        *fs = fs_max;
        return wrap_text(s, n + 1, lines, &widest);
    }
    double f = avail / (cw * (double)n);
    if (f >= fs_min) {
        *fs = f;
        return wrap_text(s, n + 1, lines, &widest);
    }
    for (f = fs_min;; f *= 0.9) {
        size_t cap = (size_t)(avail / (cw * f));
        char *o = wrap_text(s, cap, lines, &widest);
        if (!o || *lines <= max_lines || f < 2) {
            *fs = f;
            return o;
        }
        free(o);
    }
}

/* The number of '\n'-separated lines of s and its widest line in code points. */
static int text_lines(const char *s, size_t *widest)
{
    int n = 1;
    size_t k = 0;
    *widest = 0;
    for (const char *r = s; *r;) {
        if (*r == '\n') {
            n++;
            k = 0;
            r++;
            continue;
        }
        unsigned cp;
        r += utf8_next((const unsigned char *)r, strlen(r), &cp);
        if (++k > *widest) *widest = k;
    }
    return n;
}

/* The legend texts (P2): shortened names into L->leg, the shared words into L->head. */
static void legend_names(layout *L, const cvr__plot_series *s, size_t ns, char **names)
{
    char tmp[32];
    for (size_t i = 0; i < ns; i++) {
        if (s[i].name) names[i] = squeeze(s[i].name);
        else {
            snprintf(tmp, sizeof tmp, "series %zu", i + 1);
            names[i] = squeeze(tmp);
        }
        if (!names[i]) { L->nomem = 1; return; }
    }
    L->head = NULL;
    if (ns < 2) return;
    /* words of the first name; the same count in all, and which are shared */
    size_t nw = 1;
    for (const char *r = names[0]; *r; r++) nw += *r == ' ';
    for (size_t i = 1; i < ns; i++) {
        size_t k = 1;
        for (const char *r = names[i]; *r; r++) k += *r == ' ';
        if (k != nw || !names[i][0]) return;
    }
    if (nw < 2 || nw > 64 || !names[0][0]) return;
    const char *ws[64];
    size_t wl[64];
    int shared[64];
    {
        const char *r = names[0];
        for (size_t k = 0; k < nw; k++) {
            ws[k] = r;
            wl[k] = strcspn(r, " ");
            r += wl[k] + (r[wl[k]] == ' ');
            shared[k] = 1;
        }
    }
    for (size_t i = 1; i < ns; i++) {
        const char *r = names[i];
        for (size_t k = 0; k < nw; k++) {
            size_t l = strcspn(r, " ");
            if (l != wl[k] || memcmp(r, ws[k], l)) shared[k] = 0;
            r += l + (r[l] == ' ');
        }
    }
    size_t nshared = 0;
    for (size_t k = 0; k < nw; k++) nshared += (size_t)shared[k];
    if (nshared == 0 || nshared == nw) return;
    size_t hl = 0;
    for (size_t k = 0; k < nw; k++) hl += shared[k] ? wl[k] + 1 : 0;
    L->head = malloc(hl + 1);
    if (!L->head) { L->nomem = 1; return; }
    char *w = L->head;
    for (size_t k = 0; k < nw; k++)
        if (shared[k]) {
            if (w > L->head) *w++ = ' ';
            memcpy(w, ws[k], wl[k]);
            w += wl[k];
        }
    *w = '\0';
    for (size_t i = 0; i < ns; i++) { /* keep the words that differ, in place */
        char *r = names[i], *o = names[i];
        for (size_t k = 0; k < nw; k++) {
            size_t l = strcspn(r, " ");
            if (!shared[k]) {
                if (o > names[i]) *o++ = ' ';
                memmove(o, r, l);
                o += l;
            }
            r += l + (r[l] == ' ');
        }
        *o = '\0';
    }
}

/* Two entries that read the same get " (2)", " (3)", ... (P2). */
static void legend_unique(layout *L, char **names, size_t ns)
{
    for (size_t i = 1; i < ns; i++) {
        size_t same = 1;
        for (size_t j = 0; j < i; j++) same += !strcmp(names[i], names[j]);
        if (same == 1) continue;
        size_t n = strlen(names[i]);
        char *q = malloc(n + 32);
        if (!q) { L->nomem = 1; return; }
        snprintf(q, n + 32, "%s (%zu)", names[i], same);
        free(names[i]);
        names[i] = q;
        i--; /* check the new text again */
    }
}

static void free_layout(layout *L, size_t ns)
{
    for (size_t i = 0; L->leg && i < ns; i++) free(L->leg[i]);
    free(L->leg);
    free(L->head);
    free(L->title);
    free(L->xlab);
    free(L->ylab);
}

/* The widest tick label of an axis, in code points. */
static size_t widest_tick(const axis *a)
{
    size_t m = 0;
    for (int i = 0; i < a->nt; i++)
        if (strlen(a->tl[i]) > m) m = strlen(a->tl[i]);
    return m;
}

static void make_layout(layout *L, const cvr__plot *p, const cvr__plot_series *s, size_t ns, const axis *ay)
{
    memset(L, 0, sizeof *L);
    L->w = p->width ? p->width : DEFAULT_W;
    L->h = p->height ? p->height : DEFAULT_H;
    L->cap_chars = (size_t)((L->w - 20) / 6);
    wrap_caption(L, p->caption);
    double capband = L->cap_lines ? 6 + 12.0 * L->cap_lines : 0;
    double top = 20;
    if (p->title && p->title[0]) {
        L->title = fit_text(p->title, L->w - 20, 16, 11, CW_BOLD, 3, &L->title_fs, &L->title_lines);
        if (!L->title) { L->nomem = 1; return; }
        top = 26 + L->title_fs * 1.2 * (L->title_lines - 1) + 18;
    }
    /* left: the y label's lines, then the tick labels */
    double left = 78;
    if (p->ylabel && p->ylabel[0]) {
        double room = L->h - top - 48 - capband - 28;
        L->ylab = fit_text(p->ylabel, room, 13, 9, CW, 3, &L->ylab_fs, &L->ylab_lines);
        if (!L->ylab) { L->nomem = 1; return; }
    }
    double ticks_w = CW * 11 * (double)widest_tick(ay);
    double need_left = (L->ylab ? 8 + L->ylab_fs * (1.25 + 1.2 * (L->ylab_lines - 1)) : 8) + 6 + ticks_w + 9;
    if (need_left > left) left = need_left;
    double right = L->w - 20;
    /* the legend, right of the plot area (P1, P2): its width now, its height below */
    char **names = NULL, *head_raw = NULL;
    int total = 0;
    if (ns > 0) {
        names = calloc(ns, sizeof *names);
        L->leg = calloc(ns, sizeof *L->leg);
        if (!names || !L->leg) {
            free(names);
            L->nomem = 1;
            return;
        }
        legend_names(L, s, ns, names);
        if (!L->nomem) legend_unique(L, names, ns);
        head_raw = L->head;
        L->head = NULL;
    }
    double avail_h = 0;
    for (int pass = 0; ns > 0 && pass < 2 && !L->nomem; pass++) {
        double maxw = pass == 0 ? L->w / 3.0 : L->w / 2.0; /* the legend's widest box */
        size_t cap = (size_t)((maxw - 44) / (CW * LEGEND_FS));
        if (cap < 4) cap = 4;
        size_t widest = 0, wd;
        int nl;
        total = 0;
        for (size_t i = 0; i < ns; i++) {
            free(L->leg[i]);
            L->leg[i] = wrap_text(names[i], cap, &nl, &wd);
            if (!L->leg[i]) { L->nomem = 1; break; }
            total += nl;
            if (wd > widest) widest = wd;
        }
        if (L->nomem) break;
        free(L->head);
        L->head = NULL;
        if (head_raw) {
            L->head = wrap_text(head_raw, cap + 4, &nl, &wd); /* the heading starts 28 px further left */
            if (!L->head) { L->nomem = 1; break; }
            total += nl;
            if (wd > widest + 4) widest = wd - 4;
        }
        L->lfs = LEGEND_FS;
        L->lline = LEGEND_FS * 1.3;
        L->lw = 44 + CW * LEGEND_FS * (double)widest;
        L->lh = 8 + L->lline * total + 2.0 * (double)ns;
        avail_h = L->h - 48 - capband - top - 12;
        if (L->lh <= avail_h) break;
    }
    for (size_t i = 0; names && i < ns; i++) free(names[i]);
    free(names);
    free(head_raw);
    if (L->nomem) return;
    if (ns > 0) {
        L->lx = L->w - 10 - L->lw;
        L->ly = top;
        right = L->lx - 14;
    }
    if (right < left + 40) right = left + 40;
    /* the x label in the plot's width; its extra lines take from the bottom */
    double xextra = 0;
    if (p->xlabel && p->xlabel[0]) {
        L->xlab = fit_text(p->xlabel, right - left, 13, 9, CW, 3, &L->xlab_fs, &L->xlab_lines);
        if (!L->xlab) { L->nomem = 1; return; }
        xextra = L->xlab_fs * 1.2 * (L->xlab_lines - 1);
    }
    double bottom = L->h - 48 - xextra - capband;
    if (ns > 0 && L->lh > bottom - top - 12) { /* a taller canvas holds the legend (P1) */
        double grow = L->lh - (bottom - top - 12);
        L->h += (int)ceil(grow);
        bottom += ceil(grow);
    }
    if (bottom < top + 40) {
        L->h += (int)ceil(top + 40 - bottom);
        bottom = top + 40;
    }
    L->px0 = left;
    L->px1 = right;
    L->py0 = top;
    L->py1 = bottom;
}

/* ---- the document ---- */

/* The lines of t ('\n'-separated, from fit_text or wrap_text) as put_text_n pieces: line k of n. */
static void put_line(sbuf *b, const char *t, int k)
{
    const char *r = t;
    for (int i = 0; i < k && r; i++) {
        r = strchr(r, '\n');
        if (r) r++;
    }
    if (!r) return;
    size_t n = strcspn(r, "\n");
    put_text_n(b, r, n, 0);
}

static double xpix(const layout *L, const axis *a, double v) { return L->px0 + axis_frac(a, v) * (L->px1 - L->px0); }
static double ypix(const layout *L, const axis *a, double v) { return L->py1 - axis_frac(a, v) * (L->py1 - L->py0); }

static void put_attr_num(sbuf *b, const char *name, double v)
{
    sb_put(b, " ");
    sb_put(b, name);
    sb_put(b, "=\"");
    put_px(b, v);
    sb_put(b, "\"");
}

static void put_series_name(sbuf *b, const cvr__plot_series *s, size_t i, size_t maxcp)
{
    if (s->name) put_text(b, s->name, maxcp);
    else {
        sb_put(b, "series ");
        put_int(b, (long)i + 1);
    }
}

/* Faint lines across the plot area at the major ticks, drawn under the frame and the data. */
static void put_grid(sbuf *b, const layout *L, const axis *a, int is_y)
{
    for (int i = 0; i < a->nt; i++) {
        double f = tick_frac(a, a->tv[i]);
        double x = L->px0 + f * (L->px1 - L->px0), y = L->py1 - f * (L->py1 - L->py0);
        sb_put(b, "<line");
        if (is_y) {
            put_attr_num(b, "x1", L->px0); put_attr_num(b, "y1", y);
            put_attr_num(b, "x2", L->px1); put_attr_num(b, "y2", y);
        } else {
            put_attr_num(b, "x1", x); put_attr_num(b, "y1", L->py0);
            put_attr_num(b, "x2", x); put_attr_num(b, "y2", L->py1);
        }
        sb_put(b, "/>\n");
    }
}

static void put_axis(sbuf *b, const layout *L, const axis *a, int is_y, const char *label)
{
    char tb[32];
    sb_put(b, is_y ? "<g class=\"y-axis\"" : "<g class=\"x-axis\"");
    sb_put(b, a->log ? " data-scale=\"log\">\n" : " data-scale=\"linear\">\n");
    for (int i = 0; i < a->nm; i++) {
        double f = tick_frac(a, a->mv[i]);
        sb_put(b, "<line class=\"minor-tick\"");
        if (is_y) {
            double y = L->py1 - f * (L->py1 - L->py0);
            put_attr_num(b, "x1", L->px0); put_attr_num(b, "y1", y);
            put_attr_num(b, "x2", L->px0 - 3); put_attr_num(b, "y2", y);
        } else {
            double x = L->px0 + f * (L->px1 - L->px0);
            put_attr_num(b, "x1", x); put_attr_num(b, "y1", L->py1);
            put_attr_num(b, "x2", x); put_attr_num(b, "y2", L->py1 + 3);
        }
        sb_put(b, "/>\n");
    }
    for (int i = 0; i < a->nt; i++) {
        double f = tick_frac(a, a->tv[i]);
        double x = L->px0 + f * (L->px1 - L->px0), y = L->py1 - f * (L->py1 - L->py0);
        sb_put(b, "<line class=\"tick\" data-value=\"");
        sb_put(b, a->tl[i]);
        sb_put(b, "\"");
        if (is_y) {
            put_attr_num(b, "x1", L->px0); put_attr_num(b, "y1", y);
            put_attr_num(b, "x2", L->px0 - 6); put_attr_num(b, "y2", y);
        } else {
            put_attr_num(b, "x1", x); put_attr_num(b, "y1", L->py1);
            put_attr_num(b, "x2", x); put_attr_num(b, "y2", L->py1 + 6);
        }
        sb_put(b, "/>\n<text class=\"tick-label\"");
        if (is_y) {
            put_attr_num(b, "x", L->px0 - 9);
            put_attr_num(b, "y", y + 4);
            sb_put(b, " stroke=\"none\" text-anchor=\"end\">");
        } else {
            put_attr_num(b, "x", x);
            put_attr_num(b, "y", L->py1 + 19);
            sb_put(b, " stroke=\"none\" text-anchor=\"middle\">");
        }
        sb_put(b, a->tl[i]);
        sb_put(b, "</text>\n");
    }
    const char *t = is_y ? L->ylab : L->xlab;
    int nl = is_y ? L->ylab_lines : L->xlab_lines;
    double fs = is_y ? L->ylab_fs : L->xlab_fs;
    (void)label;
    for (int k = 0; t && k < nl; k++) { /* P1: set to fit, wrapped, never cut */
        sb_put(b, "<text class=\"axis-label\"");
        put_attr_num(b, "font-size", fs);
        sb_put(b, " stroke=\"none\" text-anchor=\"middle\"");
        if (is_y) {
            double cy = (L->py0 + L->py1) / 2;
            sb_put(b, " transform=\"translate(");
            sb_put(b, fmt_px(tb, 8 + fs + 1.2 * fs * k));
            sb_put(b, ",");
            sb_put(b, fmt_px(tb, cy));
            sb_put(b, ") rotate(-90)\" x=\"0\" y=\"0\">");
        } else {
            put_attr_num(b, "x", (L->px0 + L->px1) / 2);
            put_attr_num(b, "y", L->py1 + 25 + fs + 1.2 * fs * k);
            sb_put(b, ">");
        }
        put_line(b, t, k);
        sb_put(b, "</text>\n");
    }
    sb_put(b, "</g>\n");
}

static void put_series(sbuf *b, const layout *L, const axis *ax, const axis *ay, const cvr__plot *p,
                       const cvr__plot_series *s, size_t i, size_t *drawn)
{
    const char *c = palette[colour_of(i)];
    int m = marker_of(i);
    size_t np = 0;
    for (size_t j = 0; j < s->n; j++) np += usable(ax, s->x[j]) && usable(ay, s->y[j]);
    *drawn += np;
    sb_put(b, "<g class=\"series\" data-series=\"");
    put_series_name(b, s, i, 0);
    sb_put(b, "\" data-points=\"");
    put_int(b, (long)np);
    sb_put(b, "\" clip-path=\"url(#cvr-plot-area)\">\n<title>");
    put_series_name(b, s, i, 0);
    sb_put(b, "</title>\n");
    if (!p->markers_only) {
        size_t j = 0;
        while (j < s->n) {
            while (j < s->n && !(usable(ax, s->x[j]) && usable(ay, s->y[j]))) j++;
            size_t k = j;
            while (k < s->n && usable(ax, s->x[k]) && usable(ay, s->y[k])) k++;
            if (k - j >= 2) {
                sb_put(b, "<polyline class=\"line\" fill=\"none\" stroke=\"");
                sb_put(b, c);
                sb_put(b, "\" stroke-width=\"1.5\" stroke-linejoin=\"round\" points=\"");
                for (size_t q = j; q < k; q++) {
                    if (q > j) sb_put(b, " ");
                    put_pt(b, xpix(L, ax, s->x[q]), ypix(L, ay, s->y[q]));
                }
                sb_put(b, "\"/>\n");
            }
            j = k;
        }
    }
    sb_put(b, "<g class=\"markers\"");
    put_marker_style(b, m, c);
    sb_put(b, ">\n");
    for (size_t j = 0; j < s->n; j++) {
        if (!(usable(ax, s->x[j]) && usable(ay, s->y[j]))) continue;
        put_marker(b, m, xpix(L, ax, s->x[j]), ypix(L, ay, s->y[j]));
        sb_put(b, "\n");
    }
    sb_put(b, "</g>\n</g>\n");
}

static void put_legend(sbuf *b, const layout *L, const cvr__plot *p, const cvr__plot_series *s, size_t ns)
{
    sb_put(b, "<g class=\"legend\">\n<rect class=\"legend-box\" fill=\"#ffffff\" stroke=\"#999999\"");
    put_attr_num(b, "x", L->lx); put_attr_num(b, "y", L->ly);
    put_attr_num(b, "width", L->lw); put_attr_num(b, "height", L->lh);
    sb_put(b, "/>\n");
    double fs = L->lfs, y0 = L->ly + 4;
    size_t widest;
    if (L->head) { /* P2: what every entry shares */
        int nl = text_lines(L->head, &widest);
        for (int k = 0; k < nl; k++) {
            sb_put(b, "<text class=\"legend-heading\" font-style=\"italic\"");
            put_attr_num(b, "x", L->lx + 8);
            put_attr_num(b, "y", y0 + L->lline * (k + 0.5) + fs * 0.36);
            put_attr_num(b, "font-size", fs);
            sb_put(b, ">");
            put_line(b, L->head, k);
            sb_put(b, "</text>\n");
        }
        y0 += L->lline * nl;
    }
    for (size_t i = 0; i < ns; i++) {
        const char *c = palette[colour_of(i)];
        int nl = text_lines(L->leg[i], &widest);
        double y = y0 + L->lline * 0.5;
        sb_put(b, "<g class=\"legend-entry\" data-legend=\"");
        put_series_name(b, &s[i], i, 0);
        sb_put(b, "\">");
        if (!p->markers_only) {
            sb_put(b, "<line stroke=\"");
            sb_put(b, c);
            sb_put(b, "\" stroke-width=\"1.5\"");
            put_attr_num(b, "x1", L->lx + 6); put_attr_num(b, "y1", y);
            put_attr_num(b, "x2", L->lx + 30); put_attr_num(b, "y2", y);
            sb_put(b, "/>");
        }
        sb_put(b, "<g");
        put_marker_style(b, marker_of(i), c);
        sb_put(b, ">");
        put_marker(b, marker_of(i), L->lx + 18, y);
        sb_put(b, "</g>");
        for (int k = 0; k < nl; k++) {
            sb_put(b, "<text");
            put_attr_num(b, "x", L->lx + 36);
            put_attr_num(b, "y", y + L->lline * k + fs * 0.36);
            put_attr_num(b, "font-size", fs);
            sb_put(b, ">");
            put_line(b, L->leg[i], k);
            sb_put(b, "</text>");
        }
        sb_put(b, "</g>\n");
        y0 += L->lline * nl + 2;
    }
    sb_put(b, "</g>\n");
}

static cvr_status check_args(cvr_ctx *ctx, const cvr__plot *p, const cvr__plot_series *s, size_t ns)
{
    if (!p) return cvr__error(ctx, CVR_ERR_ARG, "plot: NULL plot");
    if (ns > 0 && !s) return cvr__error(ctx, CVR_ERR_ARG, "plot: %zu series but NULL series array", ns);
    if (p->xlog < -1 || p->xlog > 1 || p->ylog < -1 || p->ylog > 1)
        return cvr__error(ctx, CVR_ERR_ARG, "plot: xlog/ylog must be -1 (auto), 0 or 1, not %d/%d", p->xlog, p->ylog);
    if ((p->width && (p->width < MIN_SIDE || p->width > MAX_SIDE)) ||
        (p->height && (p->height < MIN_SIDE || p->height > MAX_SIDE)))
        return cvr__error(ctx, CVR_ERR_ARG, "plot: size %d x %d outside %d..%d pixels (0: %d x %d)", p->width,
                          p->height, MIN_SIDE, MAX_SIDE, DEFAULT_W, DEFAULT_H);
    for (size_t i = 0; i < ns; i++)
        if (s[i].n > 0 && (!s[i].x || !s[i].y))
            return cvr__error(ctx, CVR_ERR_ARG, "plot: series %zu has %zu points but NULL x or y", i, s[i].n);
    return CVR_OK;
}

static void range_of(const axis *ax, const axis *ay, const cvr__plot_series *s, size_t ns, int use_y,
                     double *lo, double *hi, int *have)
{
    *lo = INFINITY;
    *hi = -INFINITY;
    *have = 0;
    for (size_t i = 0; i < ns; i++)
        for (size_t j = 0; j < s[i].n; j++) {
            if (!(usable(ax, s[i].x[j]) && usable(ay, s[i].y[j]))) continue;
            double v = use_y ? s[i].y[j] : s[i].x[j];
            if (v < *lo) *lo = v;
            if (v > *hi) *hi = v;
            *have = 1;
        }
}

static void build(sbuf *b, const cvr__plot *p, const cvr__plot_series *s, size_t ns)
{
    axis *ax = calloc(2, sizeof *ax);
    if (!ax) { b->nomem = 1; return; }
    axis *ay = ax + 1;
    ax->log = decide_log(p->xlog, s, ns, 0);
    ay->log = decide_log(p->ylog, s, ns, 1);
    double lo, hi;
    int have;
    range_of(ax, ay, s, ns, 0, &lo, &hi, &have);
    if (ax->log) log_ticks(ax, lo, hi, have); else linear_ticks(ax, lo, hi, have);
    range_of(ax, ay, s, ns, 1, &lo, &hi, &have);
    if (ay->log) log_ticks(ay, lo, hi, have); else linear_ticks(ay, lo, hi, have);

    layout L;
    make_layout(&L, p, s, ns, ay);
    if (L.nomem) {
        free_layout(&L, ns);
        free(ax);
        b->nomem = 1;
        return;
    }
    sb_put(b, "<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"no\"?>\n"
              "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"");
    put_int(b, L.w);
    sb_put(b, "\" height=\"");
    put_int(b, L.h);
    sb_put(b, "\" viewBox=\"0 0 ");
    put_int(b, L.w);
    sb_put(b, " ");
    put_int(b, L.h);
    sb_put(b, "\" font-family=\"sans-serif\" font-size=\"11\">\n<title>");
    put_text(b, p->title, 0);
    sb_put(b, "</title>\n<desc>written by cvr (cvr study)</desc>\n<defs><clipPath id=\"cvr-plot-area\"><rect");
    /* a little slack so markers on the frame stay whole */
    put_attr_num(b, "x", L.px0 - 4); put_attr_num(b, "y", L.py0 - 4);
    put_attr_num(b, "width", L.px1 - L.px0 + 8); put_attr_num(b, "height", L.py1 - L.py0 + 8);
    sb_put(b, "/></clipPath></defs>\n<rect class=\"background\" x=\"0\" y=\"0\" width=\"");
    put_int(b, L.w);
    sb_put(b, "\" height=\"");
    put_int(b, L.h);
    sb_put(b, "\" fill=\"#ffffff\"/>\n");
    for (int k = 0; L.title && k < L.title_lines; k++) { /* P1 */
        sb_put(b, "<text class=\"title\" font-weight=\"bold\" text-anchor=\"middle\"");
        put_attr_num(b, "font-size", L.title_fs);
        put_attr_num(b, "x", L.w / 2.0);
        put_attr_num(b, "y", 26 + 1.2 * L.title_fs * k);
        sb_put(b, ">");
        put_line(b, L.title, k);
        sb_put(b, "</text>\n");
    }
    sb_put(b, "<g class=\"grid\" stroke=\"#e5e5e5\">\n");
    put_grid(b, &L, ax, 0);
    put_grid(b, &L, ay, 1);
    sb_put(b, "</g>\n<g class=\"axes\" stroke=\"#333333\" fill=\"#333333\">\n<rect class=\"frame\" fill=\"none\"");
    put_attr_num(b, "x", L.px0); put_attr_num(b, "y", L.py0);
    put_attr_num(b, "width", L.px1 - L.px0); put_attr_num(b, "height", L.py1 - L.py0);
    sb_put(b, "/>\n");
    put_axis(b, &L, ax, 0, p->xlabel);
    put_axis(b, &L, ay, 1, p->ylabel);
    sb_put(b, "</g>\n");
    size_t drawn = 0;
    for (size_t i = 0; i < ns; i++) put_series(b, &L, ax, ay, p, &s[i], i, &drawn);
    if (drawn == 0) {
        sb_put(b, "<text class=\"no-data\" font-size=\"14\" fill=\"#777777\" text-anchor=\"middle\"");
        put_attr_num(b, "x", (L.px0 + L.px1) / 2);
        put_attr_num(b, "y", (L.py0 + L.py1) / 2);
        sb_put(b, ">no data</text>\n");
    }
    if (ns > 0) put_legend(b, &L, p, s, ns);
    for (int i = 0; i < L.cap_lines; i++) {
        sb_put(b, "<text class=\"caption\" font-family=\"monospace\" font-size=\"10\" fill=\"#555555\" x=\"10\"");
        put_attr_num(b, "y", L.h - 8 - 12.0 * (L.cap_lines - 1 - i));
        sb_put(b, ">");
        put_text_n(b, p->caption + L.cap_start[i], L.cap_len[i], L.cap_chars);
        sb_put(b, "</text>\n");
    }
    sb_put(b, "</svg>\n");
    free_layout(&L, ns);
    free(ax);
}

cvr_status cvr__plot_svg_string(cvr_ctx *ctx, const cvr__plot *p, const cvr__plot_series *s, size_t ns, char **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "plot: NULL output");
    *out = NULL;
    cvr_status st = check_args(ctx, p, s, ns);
    if (st != CVR_OK) return st;
    sbuf b = {0};
    cvr__c_locale loc; /* C1 (core/locale_c.c): snprintf writes '.' under any LC_NUMERIC */
    cvr__c_locale_enter(&loc);
    build(&b, p, s, ns);
    cvr__c_locale_leave(&loc);
    if (b.nomem) {
        free(b.p);
        return cvr__error(ctx, CVR_ERR_NOMEM, "plot: out of memory");
    }
    *out = b.p;
    return CVR_OK;
}

cvr_status cvr__plot_svg_write(cvr_ctx *ctx, const char *path, const cvr__plot *p, const cvr__plot_series *s, size_t ns)
{
    if (!path || !path[0]) return cvr__error(ctx, CVR_ERR_ARG, "plot: NULL or empty path");
    char *doc = NULL;
    cvr_status st = cvr__plot_svg_string(ctx, p, s, ns, &doc);
    if (st != CVR_OK) return st;
    size_t plen = strlen(path), dlen = strlen(doc);
    char *tmp = malloc(plen + 32);
    if (!tmp) {
        free(doc);
        return cvr__error(ctx, CVR_ERR_NOMEM, "plot: out of memory");
    }
    snprintf(tmp, plen + 32, "%s.%ld.tmp", path, (long)getpid());
    char eb[128];
    FILE *f = fopen(tmp, "wb");
    if (!f) {
        int e = errno;
        free(tmp);
        free(doc);
        return cvr__error(ctx, CVR_ERR_IO, "%s: cannot create: %s", path, cvr__strerror(e, eb, sizeof eb));
    }
    size_t w = fwrite(doc, 1, dlen, f);
    int err = w != dlen ? (errno ? errno : EIO) : 0;
    if (fclose(f) != 0 && !err) err = errno ? errno : EIO;
    free(doc);
    if (err) {
        remove(tmp);
        free(tmp);
        return cvr__error(ctx, CVR_ERR_IO, "%s: write failed: %s", path, cvr__strerror(err, eb, sizeof eb));
    }
    if (rename(tmp, path) != 0) {
        int e = errno;
        remove(tmp);
        free(tmp);
        return cvr__error(ctx, CVR_ERR_IO, "%s: cannot replace: %s", path, cvr__strerror(e, eb, sizeof eb));
    }
    free(tmp);
    return CVR_OK;
}
