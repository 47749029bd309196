/* tf_paraview_write.c — a cvr transfer function written as a ParaView colour-map preset (JSON),
 * so the same colours and opacities can be loaded in ParaView beside a cvr render (`cvr tf
 * export`). The reader is tf_paraview.c (rules PV1-PV7).
 *
 * Rules:
 *  PW1  positions: an absolute function's points as they are ("cvrSpace": "absolute"; in
 *       ParaView load it with "use preset range"). A normalized function is written over exactly
 *       [0, 1] ("cvrSpace": "normalized"), the range ParaView rescales onto the data range when
 *       a preset is applied (PV3): points outside [0, 1] are dropped and the values at 0 and 1
 *       (cvr_tf_eval's) added where no point sits there, so the rescaled preset is cvr's
 *       function bound to the grid's scalar range.
 *  PW2  opacity: "Points" holds o = 1 - exp(-tau) (capped at 1 - 2^-20) with midpoint 0.5 and
 *       sharpness 0 — ParaView's opacity per scalar opacity unit distance, equal to cvr's when
 *       ParaView's unit distance is cvr's --unit-distance (PV5). ParaView interpolates o
 *       linearly and cvr tau: each segment is cut into 2, 4, ... 4096 equal pieces until the two
 *       differ by at most 1/4096 at the check points (cvr__pv_opacity_gap), the cuts written to
 *       both lists (their colour is the RGB interpolation, which ParaView's RGB space repeats
 *       exactly). So the preset reads back (PV5's tolerance is 1/2048) with the same points; PW2b
 *       below makes a second export of what was read the same bytes.
 *  PW3  numbers: the shortest of %.15g, %.16g, %.17g that reads back as the same double (-0 as
 *       0), with a '.' as the decimal point whatever LC_NUMERIC says: the bytes depend only on the
 *       function.
 *  PW4  one preset in a list: ColorSpace "RGB", Creator, Name (JSON-escaped), NanColor when the
 *       function has one, Points, RGBPoints, cvrSpace; tab-indented like ParaView's own files. */
#include "view/view_internal.h"
#include "core/ctx_internal.h"
#include "core/file_write.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PW_GAP (1.0 / 4096.0)
#define PW_MAX_PIECES 4096

typedef struct sbuf {
    char *p;
    size_t n, cap;
    int oom; /* 1 out of memory, 2 a number that is not finite */
} sbuf;

static void put(sbuf *b, const char *s, size_t len)
{
    if (b->oom) return;
    if (b->n + len + 1 > b->cap) {
        size_t cap = b->cap ? b->cap : 4096;
        while (cap < b->n + len + 1) cap *= 2;
        char *q = realloc(b->p, cap);
        if (!q) {
            b->oom = 1;
            return;
        }
        b->p = q;
        b->cap = cap;
    }
    memcpy(b->p + b->n, s, len);
    b->n += len;
    b->p[b->n] = '\0';
}

static void puts_(sbuf *b, const char *s) { put(b, s, strlen(s)); }

/* PW3 */
static void put_number(sbuf *b, double v)
{
    char t[64];
    if (!isfinite(v)) { /* never from a valid function; JSON has no such number */
        b->oom = 2;
        return;
    }
    if (v == 0.0) v = 0.0; /* -0 is written as 0 */
    for (int prec = 15; prec <= 17; prec++) {
        snprintf(t, sizeof t, "%.*g", prec, v);
        if (strtod(t, NULL) == v) break;
    }
    for (char *c = t; *c; c++)
        if (!((*c >= '0' && *c <= '9') || *c == '-' || *c == '+' || *c == 'e' || *c == 'E')) *c = '.';
    puts_(b, t);
}

/* PW4: a JSON string */
static void put_string(sbuf *b, const char *s)
{
    puts_(b, "\"");
    for (const unsigned char *c = (const unsigned char *)s; *c; c++) {
        char t[8];
        if (*c == '"' || *c == '\\') {
            t[0] = '\\';
            t[1] = (char)*c;
            put(b, t, 2);
        } else if (*c < 0x20) {
            snprintf(t, sizeof t, "\\u%04x", (unsigned)*c);
            puts_(b, t);
        } else {
            put(b, (const char *)c, 1);
        }
    }
    puts_(b, "\"");
}

/* PW2b: the written o is a fixed point of reading and writing again, 1 - exp(-(-ln(1 - o))) = o
 * in doubles (the nearest such value within 4 ulps of 1 - exp(-tau), else 1 - exp(-tau)), so that
 * a preset cvr wrote, read back and written again, gives the same bytes. */
static double stable_opacity(double tau)
{
    double o = cvr__pv_opacity_of_tau(tau), up = o, down = o;
    if (cvr__pv_opacity_of_tau(cvr__pv_tau_of_opacity(o)) == o) return o;
    for (int k = 0; k < 4; k++) {
        up = nextafter(up, 2.0);
        down = nextafter(down, -1.0);
        if (up <= 1.0 && cvr__pv_opacity_of_tau(cvr__pv_tau_of_opacity(up)) == up) return up;
        if (down >= 0.0 && cvr__pv_opacity_of_tau(cvr__pv_tau_of_opacity(down)) == down) return down;
    }
    return o;
}

typedef struct plist {
    cvr_tf_point *p;
    size_t n, cap;
} plist;

static int add(plist *l, cvr_tf_point pt)
{
    if (l->n == l->cap) {
        size_t cap = l->cap ? 2 * l->cap : 64;
        if (cap > ((size_t)1 << 24)) return -1;
        cvr_tf_point *q = realloc(l->p, cap * sizeof *q);
        if (!q) return -1;
        l->p = q;
        l->cap = cap;
    }
    l->p[l->n++] = pt;
    return 0;
}

static cvr_tf_point at(const cvr_tf *tf, double s)
{
    double v[4];
    cvr_tf_eval(tf, s, v);
    cvr_tf_point p = {s, v[0], v[1], v[2], v[3]};
    return p;
}

static cvr_status export_paraview_c(cvr_ctx *ctx, const cvr_tf *tf, const char *name, char **text, size_t *len)
{
    if (!text) return cvr__error(ctx, CVR_ERR_ARG, "cvr_tf_export_paraview: NULL output");
    *text = NULL;
    if (len) *len = 0;
    if (!tf) return cvr__error(ctx, CVR_ERR_ARG, "cvr_tf_export_paraview: NULL transfer function");
    if (!name) name = "cvr";
    int normalized = cvr_tf_is_normalized(tf);
    size_t n = cvr_tf_num_points(tf);
    const cvr_tf_point *fp = cvr__tf_points_file(tf);
    /* PW1: evaluate in file space (a normalized copy on its default range 0..1) */
    cvr_tf *fs = NULL;
    cvr_status st = cvr_tf_create(ctx, fp, n, 0, &fs);
    if (st) return st;
    plist src = {NULL, 0, 0}, out = {NULL, 0, 0};
    int bad = 0;
    if (normalized) {
        size_t k = 0;
        while (k < n && fp[k].s < 0.0) k++;
        if (k == n || fp[k].s > 0.0) bad |= add(&src, at(fs, 0.0));
        for (; k < n && fp[k].s <= 1.0; k++) bad |= add(&src, fp[k]);
        if (src.p[src.n - 1].s < 1.0) bad |= add(&src, at(fs, 1.0));
    } else {
        for (size_t k = 0; k < n; k++) bad |= add(&src, fp[k]);
    }
    /* PW2: cut segments where the two opacity interpolations part */
    for (size_t k = 0; !bad && k < src.n; k++) {
        bad |= add(&out, src.p[k]);
        if (k + 1 == src.n) break;
        const cvr_tf_point *a = &src.p[k], *b = &src.p[k + 1];
        if (!(b->s > a->s)) continue;
        size_t pieces = 1;
        for (; pieces < PW_MAX_PIECES; pieces *= 2) {
            double worst = 0.0;
            for (size_t j = 0; j < pieces && worst <= PW_GAP; j++) {
                double t0 = (double)j / (double)pieces, t1 = (double)(j + 1) / (double)pieces;
                double g = cvr__pv_opacity_gap(a->opacity + t0 * (b->opacity - a->opacity),
                                               a->opacity + t1 * (b->opacity - a->opacity));
                if (g > worst) worst = g;
            }
            if (worst <= PW_GAP) break;
        }
        for (size_t j = 1; j < pieces && !bad; j++) {
            double t = (double)j / (double)pieces;
            double d = b->s - a->s;
            cvr_tf_point p = {isfinite(d) ? a->s + t * d : a->s * (1.0 - t) + b->s * t, a->r + t * (b->r - a->r), a->g + t * (b->g - a->g),
                              a->b + t * (b->b - a->b), a->opacity + t * (b->opacity - a->opacity)};
            bad |= add(&out, p);
        }
    }
    cvr_tf_destroy(fs);
    free(src.p);
    if (bad) {
        free(out.p);
        return cvr__error(ctx, CVR_ERR_NOMEM, "cvr_tf_export_paraview: out of memory");
    }
    /* PW4 */
    sbuf b = {NULL, 0, 0, 0};
    puts_(&b, "[\n\t{\n\t\t\"ColorSpace\" : \"RGB\",\n\t\t\"Creator\" : \"cvr tf export\",\n\t\t\"Name\" : ");
    put_string(&b, name);
    puts_(&b, ",\n");
    double nan[3];
    if (cvr_tf_nan_color(tf, nan)) {
        puts_(&b, "\t\t\"NanColor\" : [ ");
        for (int i = 0; i < 3; i++) {
            if (i) puts_(&b, ", ");
            put_number(&b, nan[i]);
        }
        puts_(&b, " ],\n");
    }
    puts_(&b, "\t\t\"Points\" : [\n");
    for (size_t k = 0; k < out.n; k++) {
        puts_(&b, "\t\t\t");
        put_number(&b, out.p[k].s);
        puts_(&b, ", ");
        put_number(&b, stable_opacity(out.p[k].opacity));
        puts_(&b, k + 1 < out.n ? ", 0.5, 0,\n" : ", 0.5, 0\n");
    }
    puts_(&b, "\t\t],\n\t\t\"RGBPoints\" : [\n");
    for (size_t k = 0; k < out.n; k++) {
        const double v[4] = {out.p[k].s, out.p[k].r, out.p[k].g, out.p[k].b};
        puts_(&b, "\t\t\t");
        for (int i = 0; i < 4; i++) {
            if (i) puts_(&b, ", ");
            put_number(&b, v[i]);
        }
        puts_(&b, k + 1 < out.n ? ",\n" : "\n");
    }
    puts_(&b, "\t\t],\n\t\t\"cvrSpace\" : ");
    puts_(&b, normalized ? "\"normalized\"" : "\"absolute\"");
    puts_(&b, "\n\t}\n]\n");
    free(out.p);
    if (b.oom) {
        free(b.p);
        if (b.oom == 2) return cvr__error(ctx, CVR_ERR_NONFINITE, "cvr_tf_export_paraview: a value is not finite");
        return cvr__error(ctx, CVR_ERR_NOMEM, "cvr_tf_export_paraview: out of memory");
    }
    *text = b.p;
    if (len) *len = b.n;
    return CVR_OK;
}

cvr_status cvr_tf_export_paraview(cvr_ctx *ctx, const cvr_tf *tf, const char *name, char **text, size_t *len)
{
    cvr__c_locale cl; /* C1 of core/locale_c.c: numbers with '.' whatever the host's LC_NUMERIC */
    cvr__c_locale_enter(&cl);
    cvr_status s = export_paraview_c(ctx, tf, name, text, len);
    cvr__c_locale_leave(&cl);
    return s;
}

cvr_status cvr_tf_write_paraview(cvr_ctx *ctx, const cvr_tf *tf, const char *name, const char *path)
{
    if (!path) return cvr__error(ctx, CVR_ERR_ARG, "cvr_tf_write_paraview: NULL path");
    char *text;
    size_t len;
    cvr_status st = cvr_tf_export_paraview(ctx, tf, name, &text, &len);
    if (st) return st;
    st = cvr__write_file(ctx, path, text, len);
    free(text);
    return st;
}
