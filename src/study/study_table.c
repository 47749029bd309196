/* study_table.c — what the study kinds share: option values and their parsing, the grids of a
 * study, the table of rows (numbers formatted by rule T2 of study.c), plots drawn from the table
 * and the summary. Used by study.c (the driver) and by each kind; it calls neither. */
#define _POSIX_C_SOURCE 200809L
#include "study/study_internal.h"
#include "study/plot_svg.h"
#include "core/ctx_internal.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Keys every kind has. */
const cvr__key cvr__study_common_keys[] = {
    {"xyz", CVR__KEY_TEXT, NULL, 0, 0, NULL, "a PLOT3D grid file instead of --grid (a multi-grid file: every block)"},
    {"q", CVR__KEY_TEXT, NULL, 0, 0, NULL, "its Q file (the scalar)"},
    {"function", CVR__KEY_INT, NULL, 0, 100000, NULL, "scalar function of the Q file (default 100 density)"},
    {"tf", CVR__KEY_TEXT, NULL, 0, 0, NULL,
     "transfer function file, cvr's text or a ParaView preset .json (default: cvr's default, normalized)"},
    {"preset", CVR__KEY_TEXT, NULL, 0, 0, NULL, "with tf FILE.json: the ParaView preset of that name"},
    {"unit-distance", CVR__KEY_DOUBLE, NULL, 0, 0, NULL, "U of 1 - exp(-tau d/U) (default: the grid's diagonal / 8)"},
    {"size", CVR__KEY_SIZE, "128x128", 0, 0, NULL, "image size WxH (default 128x128)"},
    {"jobs", CVR__KEY_INT, "1", 1, 256, NULL, "cases run on N threads at once; results identical (default 1)"},
    {"threads", CVR__KEY_INT, NULL, 0, 256, NULL,
     "raster and oracle threads per case, 0 = all cores (default 0 with --jobs 1, else 1)"},
    {"shard", CVR__KEY_SHARD, "1/1", 0, 0, NULL, "run the cases i with i % N == K - 1 only (default 1/1)"},
    {"command", CVR__KEY_TEXT, NULL, 0, 0, NULL, "the command line, for the plots' captions"},
    {NULL, CVR__KEY_TEXT, NULL, 0, 0, NULL, NULL},
};

char *cvr__study_dup(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

long cvr__study_key_index(const cvr_study *s, const char *key)
{
    for (size_t i = 0; i < s->nkeys; i++)
        if (!strcmp(s->keyv[i]->name, key)) return (long)i;
    return -1;
}

/* ---- value parsing (shared by set and the kinds) ---- */

static int parse_long(const char *t, long *out)
{
    char *end;
    errno = 0;
    long v = strtol(t, &end, 10);
    if (end == t || *end || errno) return -1;
    *out = v;
    return 0;
}

/* C1 (core/locale_c.c): strtod in the C locale, so "0.5" is one half under any LC_NUMERIC */
static int parse_num(const char *t, double *out)
{
    char *end;
    cvr__c_locale loc;
    cvr__c_locale_enter(&loc);
    errno = 0;
    double v = strtod(t, &end);
    int e = errno;
    cvr__c_locale_leave(&loc);
    errno = e;
    if (end == t || *end || errno || !isfinite(v)) return -1;
    *out = v;
    return 0;
}

/* Split a comma list into items (in buf, modified); returns the count or -1 (empty item). */
static int split_list(char *buf, char **items, int max)
{
    int n = 0;
    char *p = buf;
    for (;;) {
        char *c = strchr(p, ',');
        if (c) *c = '\0';
        if (!*p || n >= max) return -1;
        items[n++] = p;
        if (!c) break;
        p = c + 1;
    }
    return n;
}

#define LIST_MAX 256
static int name_in(const char *names, const char *name)
{
    size_t len = strlen(name);
    int idx = 0;
    for (const char *p = names; *p; idx++) {
        const char *c = strchr(p, ',');
        size_t l = c ? (size_t)(c - p) : strlen(p);
        if (l == len && !strncmp(p, name, len)) return idx;
        if (!c) break;
        p = c + 1;
    }
    return -1;
}

/* Range A or A0:A1:STEP; values A0, A0+STEP, ... <= A1 (+1e-9 STEP), each computed as A0 + i STEP. */
static int parse_range(const char *t, double *out, size_t max, size_t *n)
{
    char buf[128];
    if (strlen(t) >= sizeof buf) return -1;
    strcpy(buf, t);
    char *c1 = strchr(buf, ':');
    double a0, a1, st;
    if (!c1) {
        if (parse_num(buf, &a0)) return -1;
        if (out && max) out[0] = a0;
        *n = 1;
        return 0;
    }
    *c1 = '\0';
    char *c2 = strchr(c1 + 1, ':');
    if (!c2) return -1;
    *c2 = '\0';
    if (parse_num(buf, &a0) || parse_num(c1 + 1, &a1) || parse_num(c2 + 1, &st) || !(st > 0) || a1 < a0) return -1;
    double cnt = floor((a1 - a0) / st + 1e-9) + 1.0;
    if (cnt > 10000) return -1;
    *n = (size_t)cnt;
    for (size_t i = 0; out && i < *n && i < max; i++) out[i] = a0 + (double)i * st;
    return 0;
}

cvr_status cvr__study_check_value(cvr_ctx *ctx, const char *kind, const cvr__key *k, const char *v)
{
    char buf[4096];
    char *items[LIST_MAX];
    long l;
    double d;
    size_t n;
    switch (k->type) {
    case CVR__KEY_TEXT: return CVR_OK;
    case CVR__KEY_INT:
        if (parse_long(v, &l) || l < k->lo || l > k->hi)
            return cvr__error(ctx, CVR_ERR_ARG, "study %s: --%s: expected an integer in [%ld, %ld], got '%s'", kind,
                              k->name, k->lo, k->hi, v);
        return CVR_OK;
    case CVR__KEY_NUMBER:
        if (parse_num(v, &d))
            return cvr__error(ctx, CVR_ERR_ARG, "study %s: --%s: expected a finite number, got '%s'", kind, k->name, v);
        return CVR_OK;
    case CVR__KEY_DOUBLE:
        if (parse_num(v, &d) || !(d > 0))
            return cvr__error(ctx, CVR_ERR_ARG, "study %s: --%s: expected a finite number > 0, got '%s'", kind, k->name, v);
        return CVR_OK;
    case CVR__KEY_DOUBLES:
    case CVR__KEY_INTS:
    case CVR__KEY_NAMES: {
        if (strlen(v) >= sizeof buf) return cvr__error(ctx, CVR_ERR_ARG, "study %s: --%s: list too long", kind, k->name);
        strcpy(buf, v);
        int m = split_list(buf, items, LIST_MAX);
        if (m < 0)
            return cvr__error(ctx, CVR_ERR_ARG, "study %s: --%s: expected a comma list of at most %d items, got '%s'",
                              kind, k->name, LIST_MAX, v);
        for (int i = 0; i < m; i++) {
            if (k->type == CVR__KEY_DOUBLES && (parse_num(items[i], &d) || !(d > 0)))
                return cvr__error(ctx, CVR_ERR_ARG, "study %s: --%s: '%s' is not a finite number > 0", kind, k->name,
                                  items[i]);
            if (k->type == CVR__KEY_INTS && (parse_long(items[i], &l) || l < k->lo || l > k->hi))
                return cvr__error(ctx, CVR_ERR_ARG, "study %s: --%s: '%s' is not an integer in [%ld, %ld]", kind, k->name,
                                  items[i], k->lo, k->hi);
            if (k->type == CVR__KEY_NAMES && name_in(k->names, items[i]) < 0)
                return cvr__error(ctx, CVR_ERR_ARG, "study %s: --%s: unknown '%s' (expected a comma list of %s)", kind,
                                  k->name, items[i], k->names);
        }
        return CVR_OK;
    }
    case CVR__KEY_RANGE:
        if (parse_range(v, NULL, 0, &n))
            return cvr__error(ctx, CVR_ERR_ARG,
                              "study %s: --%s: expected DEG or FROM:TO:STEP with STEP > 0, TO >= FROM, at most 10000 "
                              "values, got '%s'",
                              kind, k->name, v);
        return CVR_OK;
    case CVR__KEY_SIZE: {
        int w, h;
        char x;
        if (sscanf(v, "%d%c%d", &w, &x, &h) != 3 || x != 'x' || w < 1 || h < 1 || w > 16384 || h > 16384)
            return cvr__error(ctx, CVR_ERR_ARG, "study %s: --%s: expected WxH with 1..16384 each, got '%s'", kind, k->name, v);
        return CVR_OK;
    }
    case CVR__KEY_SHARD: {
        long a, b;
        char buf2[64];
        const char *sl = strchr(v, '/');
        if (!sl || (size_t)(sl - v) >= sizeof buf2) goto bad_shard;
        memcpy(buf2, v, (size_t)(sl - v));
        buf2[sl - v] = '\0';
        if (parse_long(buf2, &a) || parse_long(sl + 1, &b) || a < 1 || b < 1 || a > b || b > 100000) goto bad_shard;
        return CVR_OK;
    bad_shard:
        return cvr__error(ctx, CVR_ERR_ARG, "study %s: --shard: expected K/N with 1 <= K <= N <= 100000, got '%s'", kind, v);
    }
    }
    return CVR_OK;
}

/* ---- option accessors for the kinds ---- */

const char *cvr__study_opt(const cvr_study *s, const char *key)
{
    long i = cvr__study_key_index(s, key);
    return i < 0 ? NULL : s->val[i];
}

int cvr__study_opt_set(const cvr_study *s, const char *key)
{
    long i = cvr__study_key_index(s, key);
    return i >= 0 && s->set_by_user[i];
}

long cvr__study_opt_int(const cvr_study *s, const char *key)
{
    const char *v = cvr__study_opt(s, key);
    long l = 0;
    if (v && parse_long(v, &l)) l = 0;
    return l;
}

double cvr__study_opt_double(const cvr_study *s, const char *key)
{
    const char *v = cvr__study_opt(s, key);
    double d = 0.0;
    if (v && parse_num(v, &d)) d = 0.0;
    return d;
}

void cvr__study_opt_size(const cvr_study *s, int *w, int *h)
{
    const char *v = cvr__study_opt(s, "size");
    char x;
    if (!v || sscanf(v, "%d%c%d", w, &x, h) != 3) *w = *h = 128;
}

static cvr_status list_items(cvr_study *s, const char *key, char *buf, size_t bufsz, char **items, int *m)
{
    const char *v = cvr__study_opt(s, key);
    *m = 0;
    if (!v) return CVR_OK;
    if (strlen(v) >= bufsz) return cvr__error(s->ctx, CVR_ERR_ARG, "study: --%s: list too long", key);
    strcpy(buf, v);
    *m = split_list(buf, items, LIST_MAX);
    if (*m < 0) return cvr__error(s->ctx, CVR_ERR_ARG, "study: --%s: bad list '%s'", key, v);
    return CVR_OK;
}

cvr_status cvr__study_opt_doubles(cvr_study *s, const char *key, double **out, size_t *n)
{
    char buf[4096], *items[LIST_MAX];
    int m;
    *out = NULL;
    *n = 0;
    cvr_status st = list_items(s, key, buf, sizeof buf, items, &m);
    if (st || m == 0) return st;
    double *d = malloc((size_t)m * sizeof *d);
    if (!d) return cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
    for (int i = 0; i < m; i++)
        if (parse_num(items[i], &d[i])) d[i] = NAN;
    *out = d;
    *n = (size_t)m;
    return CVR_OK;
}

cvr_status cvr__study_opt_names(cvr_study *s, const char *key, int **out, size_t *n)
{
    char buf[4096], *items[LIST_MAX];
    int m;
    *out = NULL;
    *n = 0;
    long ki = cvr__study_key_index(s, key);
    if (ki < 0) return cvr__error(s->ctx, CVR_ERR_ARG, "study: no option --%s", key);
    cvr_status st = list_items(s, key, buf, sizeof buf, items, &m);
    if (st || m == 0) return st;
    int *d = malloc((size_t)m * sizeof *d);
    if (!d) return cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
    for (int i = 0; i < m; i++) {
        if (s->keyv[ki]->type == CVR__KEY_INTS) {
            long l = 0;
            parse_long(items[i], &l);
            d[i] = (int)l;
        } else {
            d[i] = name_in(s->keyv[ki]->names, items[i]);
        }
    }
    *out = d;
    *n = (size_t)m;
    return CVR_OK;
}

cvr_status cvr__study_opt_range(cvr_study *s, const char *key, double **out, size_t *n)
{
    const char *v = cvr__study_opt(s, key);
    *out = NULL;
    *n = 0;
    if (!v) return CVR_OK;
    size_t cnt = 0;
    if (parse_range(v, NULL, 0, &cnt)) return cvr__error(s->ctx, CVR_ERR_ARG, "study: --%s: bad range '%s'", key, v);
    double *d = malloc(cnt * sizeof *d);
    if (!d) return cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
    parse_range(v, d, cnt, &cnt);
    *out = d;
    *n = cnt;
    return CVR_OK;
}

/* ---- grids ---- */

/* "name:NIxNJxNK" refined by r: each dimension (n - 1) r + 1 (r times the cells per axis). */
static int refine_spec(const char *spec, int r, char *out, size_t outsz)
{
    const char *c = strchr(spec, ':');
    int ni, nj, nk;
    char x1, x2, extra;
    if (r == 1) return snprintf(out, outsz, "%s", spec) >= (int)outsz ? -1 : 0;
    if (!c || sscanf(c + 1, "%d%c%d%c%d%c", &ni, &x1, &nj, &x2, &nk, &extra) != 5 || x1 != 'x' || x2 != 'x') return -1;
    long a = (long)(ni - 1) * r + 1, b = (long)(nj - 1) * r + 1, d = (long)(nk - 1) * r + 1;
    if (ni < 2 || nj < 2 || nk < 2 || a > 4096 || b > 4096 || d > 4096) return -1;
    return snprintf(out, outsz, "%.*s:%ldx%ldx%ld", (int)(c - spec), spec, a, b, d) >= (int)outsz ? -1 : 0;
}

#include "cvr/plot3d.h"
#include "cvr/synthetic.h"

static cvr_status load_one(cvr_study *s, cvr__study_grid *G, const char *spec, int r)
{
    char label[512];
    const char *xyz = cvr__study_opt(s, "xyz");
    cvr_status st = CVR_OK;
    G->refine = r;
    if (xyz && spec == NULL) {
        const char *base = strrchr(xyz, '/');
        snprintf(label, sizeof label, "%s", base ? base + 1 : xyz);
        if (!(G->label = cvr__study_dup(label))) return cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
        if (r != 1) {
            G->error = cvr__study_dup("refine applies to synthetic grids only (a PLOT3D grid is used as given)");
            return G->error ? CVR_OK : cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
        }
        cvr_plot3d_opts o = CVR_PLOT3D_OPTS_INIT;
        if (cvr__study_opt(s, "function")) o.function = (int)cvr__study_opt_int(s, "function");
        cvr_plot3d_layout lay;
        st = cvr_plot3d_load_ex(s->ctx, xyz, cvr__study_opt(s, "q"), &o, &G->g, &lay, NULL);
        if (st == CVR_OK && lay.ngrids > 1) { /* TG1 (study_render.c): every block, never the first alone */
            cvr_grid_destroy(G->g);
            G->g = NULL;
            st = cvr_multiblock_load_plot3d(s->ctx, xyz, cvr__study_opt(s, "q"), &o, &G->mb, NULL, NULL);
            /* TG2: the interfaces found now, before any worker draws */
            if (!st) st = cvr_multiblock_find_interfaces(s->ctx, G->mb);
            if (st) {
                cvr_multiblock_destroy(G->mb);
                G->mb = NULL;
            } else {
                char lb[sizeof label + 32]; /* the label names the blocks: "mb.xyz (3 blocks)" */
                snprintf(lb, sizeof lb, "%s (%d blocks)", label, cvr_multiblock_num_blocks(G->mb));
                free(G->label);
                if (!(G->label = cvr__study_dup(lb))) return cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
            }
        }
    } else {
        if (refine_spec(spec, r, label, sizeof label)) {
            snprintf(label, sizeof label, "%s x%d", spec, r);
            G->label = cvr__study_dup(label);
            G->error = cvr__study_dup("refine needs a synthetic grid given as NAME:NIxNJxNK (refined sizes up to 4096)");
            return G->label && G->error ? CVR_OK : cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
        }
        if (!(G->label = cvr__study_dup(label))) return cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
        st = cvr_grid_synthetic(s->ctx, label, &G->g);
    }
    if (st == CVR_ERR_NOMEM) return st;
    if (st) { /* a grid that cannot be loaded makes its cases rows with the reason */
        G->error = cvr__study_dup(cvr_ctx_errmsg(s->ctx));
        return G->error ? CVR_OK : cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
    }
    /* the transfer function, bound to this grid's range; failing it stops the study */
    const char *tfp = cvr__study_opt(s, "tf"), *preset = cvr__study_opt(s, "preset");
    if (preset && !tfp) return cvr__error(s->ctx, CVR_ERR_ARG, "study: preset needs tf FILE.json (a ParaView preset file)");
    st = !tfp ? cvr_tf_create_default(s->ctx, &G->tf)
         : preset ? cvr_tf_load_preset(s->ctx, tfp, preset, &G->tf)
                  : cvr_tf_load(s->ctx, tfp, &G->tf);
    if (st) return st;
    double lo, hi;
    cvr__study_grid_range(G, &lo, &hi); /* TG1: every block's */
    cvr_tf_set_range(G->tf, lo, hi);
    return CVR_OK;
}

/* ---- what a study grid is: one grid or every block (TG1 of study_render.c) ---- */

int cvr__study_grid_loaded(const cvr__study_grid *G) { return G->g || G->mb; }

size_t cvr__study_grid_cells(const cvr__study_grid *G)
{
    return G->mb ? cvr_multiblock_num_cells(G->mb) : G->g ? cvr_grid_num_cells(G->g) : 0;
}

void cvr__study_grid_bounds(const cvr__study_grid *G, double lo[3], double hi[3])
{
    if (G->mb) cvr_multiblock_bounds(G->mb, lo, hi);
    else if (G->g) cvr_grid_bounds(G->g, lo, hi);
    else
        for (int a = 0; a < 3; a++) lo[a] = hi[a] = 0.0;
}

void cvr__study_grid_range(const cvr__study_grid *G, double *lo, double *hi)
{
    *lo = *hi = 0.0;
    if (G->mb) cvr_multiblock_scalar_range(G->mb, lo, hi);
    else if (G->g) cvr_grid_scalar_range(G->g, lo, hi);
}

/* TG1 (study_render.c): the whole grid's diagonal / 8, computed as cvr_renderer_default_unit_distance (one grid)
 * and MBO5 of src/methods/renderer_multiblock.c (every block) compute it: the same double */
double cvr__study_grid_unit(const cvr__study_grid *G)
{
    if (!G->mb) return cvr_renderer_default_unit_distance(G->g);
    double lo[3], hi[3], d2 = 0.0;
    cvr_multiblock_bounds(G->mb, lo, hi);
    for (int a = 0; a < 3; a++) d2 += (hi[a] - lo[a]) * (hi[a] - lo[a]);
    double d = sqrt(d2) / 8.0;
    return (d > 0.0 && isfinite(d)) ? d : 1.0;
}

cvr_status cvr__study_load_grids(cvr_study *s, const int *refine, size_t nrefine, int add_single_cell)
{
    size_t n = (refine ? nrefine : 1) + (add_single_cell ? 1 : 0);
    s->grids = calloc(n, sizeof *s->grids);
    if (!s->grids) return cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
    const char *xyz = cvr__study_opt(s, "xyz");
    const char *spec = xyz ? NULL : cvr__study_opt(s, "grid");
    if (add_single_cell) {
        cvr_status st = load_one(s, &s->grids[s->ngrids++], "box:2x2x2", 1);
        if (st) return st;
    }
    for (size_t i = 0; i < (refine ? nrefine : 1); i++) {
        cvr_status st = load_one(s, &s->grids[s->ngrids++], spec, refine ? refine[i] : 1);
        if (st) return st;
    }
    return CVR_OK;
}

/* ---- rows ---- */

long cvr__study_col_index(const cvr_study *s, const char *col)
{
    for (size_t i = 0; i < s->ncols; i++)
        if (!strcmp(s->kind->columns[i], col)) return (long)i;
    return -1;
}

int cvr__study_wanted(const cvr_study *s, size_t c) { return (int)(c % (size_t)s->shard_n) == s->shard_k - 1; }

void cvr__study_text(cvr_study *s, size_t c, const char *col, const char *text)
{
    long i = cvr__study_col_index(s, col);
    if (i < 0 || c >= s->ncases) return; /* a kind's programming error; tests check every column is filled */
    char **slot = &s->cell[c * s->ncols + (size_t)i];
    free(*slot);
    *slot = cvr__study_dup(text ? text : "");
    s->have[c] = 1;
}

/* T2: %.9g in the C locale (C1, core/locale_c.c), whatever thread calls it */
static void fmt_num(char *buf, size_t n, double v)
{
    if (isnan(v)) snprintf(buf, n, "nan");
    else if (isinf(v)) snprintf(buf, n, v > 0 ? "inf" : "-inf");
    else {
        cvr__c_locale loc;
        cvr__c_locale_enter(&loc);
        snprintf(buf, n, "%.9g", v);
        cvr__c_locale_leave(&loc);
    }
}

void cvr__study_num(cvr_study *s, size_t c, const char *col, double v)
{
    char buf[64];
    fmt_num(buf, sizeof buf, v);
    cvr__study_text(s, c, col, buf);
}

void cvr__study_int(cvr_study *s, size_t c, const char *col, uint64_t v)
{
    char buf[32];
    snprintf(buf, sizeof buf, "%llu", (unsigned long long)v);
    cvr__study_text(s, c, col, buf);
}

void cvr__study_fail(cvr_study *s, size_t c, const char *status) { cvr__study_text(s, c, "status", status); }

/* A table value as a number; its callers (summary, cvr__study_plot) run in the C locale (C1). */
static double to_num(const char *t)
{
    if (!t || !*t) return NAN;
    char *end;
    double v = strtod(t, &end);
    return *end ? NAN : v;
}

size_t cvr_study_num_rows(const cvr_study *s)
{
    size_t n = 0;
    for (size_t c = 0; s && s->have && c < s->ncases; c++) n += s->have[c];
    return n;
}

size_t cvr_study_num_columns(const cvr_study *s) { return s ? s->ncols : 0; }
size_t cvr_study_num_cases(const cvr_study *s) { return s ? s->ncases : 0; }

const char *cvr_study_column(const cvr_study *s, size_t col)
{
    return s && col < s->ncols ? s->kind->columns[col] : NULL;
}

const char *cvr_study_value(const cvr_study *s, size_t row, size_t col)
{
    if (!s || !s->have || col >= s->ncols) return NULL;
    for (size_t c = 0; c < s->ncases; c++) {
        if (!s->have[c]) continue;
        if (row-- == 0) {
            const char *v = s->cell[c * s->ncols + col];
            return v ? v : "";
        }
    }
    return NULL;
}

/* ---- plots from the table ---- */

typedef struct pt {
    double x, y;
    size_t order;
} pt;

static int pt_cmp(const void *a, const void *b)
{
    const pt *p = a, *q = b;
    if (p->x < q->x) return -1;
    if (p->x > q->x) return 1;
    return p->order < q->order ? -1 : p->order > q->order;
}

static cvr_status plot(cvr_study *s, const char *dir, const char *file, const char *title, const char *xcol,
                       const char *xlabel, const char *ycol, const char *ylabel, const char *const *series, int xlog,
                       int ylog, int markers_only, int sort_x, const char *only_col, const char *only_val);

/* The plot in the C locale (C1): to_num reads the table's '.' numbers under any LC_NUMERIC. */
cvr_status cvr__study_plot(cvr_study *s, const char *dir, const char *file, const char *title, const char *xcol,
                           const char *xlabel, const char *ycol, const char *ylabel, const char *const *series,
                           int xlog, int ylog, int markers_only, int sort_x, const char *only_col, const char *only_val)
{
    cvr__c_locale loc;
    cvr__c_locale_enter(&loc);
    cvr_status st = plot(s, dir, file, title, xcol, xlabel, ycol, ylabel, series, xlog, ylog, markers_only, sort_x,
                         only_col, only_val);
    cvr__c_locale_leave(&loc);
    return st;
}

static cvr_status plot(cvr_study *s, const char *dir, const char *file, const char *title, const char *xcol,
                       const char *xlabel, const char *ycol, const char *ylabel, const char *const *series, int xlog,
                       int ylog, int markers_only, int sort_x, const char *only_col, const char *only_val)
{
    long xi = cvr__study_col_index(s, xcol), yi = cvr__study_col_index(s, ycol), si = cvr__study_col_index(s, "status");
    long oi = only_col ? cvr__study_col_index(s, only_col) : -1;
    size_t nrows = cvr_study_num_rows(s);
    char **names = calloc(nrows + 1, sizeof *names);
    size_t *which = calloc(nrows + 1, sizeof *which);
    pt *pts = calloc(nrows + 1, sizeof *pts);
    size_t nser = 0, np = 0;
    cvr_status st = CVR_OK;
    if (!names || !which || !pts) {
        st = cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
        goto done;
    }
    for (size_t c = 0; c < s->ncases; c++) {
        if (!s->have[c]) continue;
        char **row = &s->cell[c * s->ncols];
        if (si >= 0 && (!row[si] || strcmp(row[si], "ok"))) continue;
        if (oi >= 0 && (!row[oi] || strcmp(row[oi], only_val))) continue;
        char key[512] = "";
        for (size_t k = 0; series && series[k]; k++) {
            long ki = cvr__study_col_index(s, series[k]);
            size_t len = strlen(key);
            /* a series is named by its values; numbers and on/off words get their column's name */
            int named = strcmp(series[k], "method") && strcmp(series[k], "blend") && strcmp(series[k], "framebuffer") &&
                        strcmp(series[k], "grid");
            snprintf(key + len, sizeof key - len, "%s%s%s%s", k ? " " : "", named ? series[k] : "", named ? "=" : "",
                     ki >= 0 && row[ki] ? row[ki] : "");
        }
        size_t j = 0;
        while (j < nser && strcmp(names[j], key)) j++;
        if (j == nser) {
            if (!(names[nser++] = cvr__study_dup(key))) {
                st = cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
                goto done;
            }
        }
        which[np] = j;
        pts[np].x = xi >= 0 ? to_num(row[xi]) : NAN;
        pts[np].y = yi >= 0 ? to_num(row[yi]) : NAN;
        pts[np].order = j * (nrows + 1) + np; /* series first, then row order */
        np++;
    }
    {
        /* gather each series' points, sorted by x when asked */
        double *xs = malloc((np + 1) * sizeof *xs), *ys = malloc((np + 1) * sizeof *ys);
        cvr__plot_series *ser = calloc(nser + 1, sizeof *ser);
        pt *tmp = malloc((np + 1) * sizeof *tmp);
        if (!xs || !ys || !ser || !tmp) {
            free(xs);
            free(ys);
            free(ser);
            free(tmp);
            st = cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
            goto done;
        }
        size_t off = 0;
        for (size_t j = 0; j < nser; j++) {
            size_t m = 0;
            for (size_t i = 0; i < np; i++)
                if (which[i] == j) tmp[m++] = pts[i];
            if (sort_x) qsort(tmp, m, sizeof *tmp, pt_cmp);
            for (size_t i = 0; i < m; i++) {
                xs[off + i] = tmp[i].x;
                ys[off + i] = tmp[i].y;
            }
            ser[j].name = names[j];
            ser[j].n = m;
            ser[j].x = xs + off;
            ser[j].y = ys + off;
            off += m;
        }
        cvr__plot p;
        memset(&p, 0, sizeof p);
        p.title = title;
        p.xlabel = xlabel;
        p.ylabel = ylabel;
        p.caption = cvr__study_opt(s, "command");
        p.xlog = xlog;
        p.ylog = ylog;
        p.markers_only = markers_only;
        char *doc = NULL; /* F3: written into the study folder by the study's safe writer */
        st = cvr__plot_svg_string(s->ctx, &p, ser, nser, &doc);
        if (st == CVR_OK) st = cvr__study_put_file(s, dir, file, doc, strlen(doc));
        free(doc);
        free(xs);
        free(ys);
        free(ser);
        free(tmp);
    }
done:
    for (size_t j = 0; names && j < nser; j++) free(names[j]);
    free(names);
    free(which);
    free(pts);
    return st;
}

/* ---- summary ---- */

/* S1 The summary gives each series (the rows of the ok cases that share the kind's `group`
 *    columns, in first-appearance order) its row count and, per measure, the spread over those
 *    rows as "min/median/max" at 4 significant digits (the median of an even count is the mean of
 *    the middle two; non-finite values are left out, "nan" when none is finite). The numbers are
 *    formatted in the C style whatever the locale, so the text is as deterministic as the
 *    columns it summarises (timing columns, ending in _s, vary from run to run). */

static int dbl_cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* "%.4g" with '.' whatever the host's locale: called only inside summary(), which
 * cvr_study_summary runs in the C locale (C1) */
static void fmt4(char *nb, size_t n, double v) { snprintf(nb, n, "%.4g", v); }

static cvr_status summary(const cvr_study *s, char **out);

/* S1 in the C locale (C1, core/locale_c.c): the numbers it reads back from the table (strtod)
 * and writes (%.4g) do not follow the host's LC_NUMERIC. */
cvr_status cvr_study_summary(const cvr_study *s, char **out)
{
    if (!s || !out) return cvr__error(s ? s->ctx : NULL, CVR_ERR_ARG, "cvr_study_summary: NULL argument");
    cvr__c_locale loc;
    cvr__c_locale_enter(&loc);
    cvr_status st = summary(s, out);
    cvr__c_locale_leave(&loc);
    return st;
}

static cvr_status summary(const cvr_study *s, char **out)
{
    *out = NULL;
    size_t cap = 4096, len = 0;
    char *buf = malloc(cap);
    double *vals = malloc((s->ncases + 1) * sizeof *vals);
    size_t *first = malloc((s->ncases + 1) * sizeof *first);
    if (!buf || !vals || !first) {
        free(buf);
        free(vals);
        free(first);
        return cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");
    }
    buf[0] = '\0';
#define APPEND(...)                                                                       \
    do {                                                                                  \
        int need_ = snprintf(NULL, 0, __VA_ARGS__);                                       \
        if (len + (size_t)need_ + 1 > cap) {                                              \
            while (len + (size_t)need_ + 1 > cap) cap *= 2;                               \
            char *nb_ = realloc(buf, cap);                                                \
            if (!nb_) {                                                                   \
                free(buf);                                                                \
                free(vals);                                                               \
                free(first);                                                              \
                return cvr__error(s->ctx, CVR_ERR_NOMEM, "study: out of memory");         \
            }                                                                             \
            buf = nb_;                                                                    \
        }                                                                                 \
        len += (size_t)snprintf(buf + len, cap - len, __VA_ARGS__);                       \
    } while (0)
    const char *const *grp = s->kind->group, *const *mea = s->kind->measures;
    long si = cvr__study_col_index(s, "status");
    size_t ok = 0, rows = cvr_study_num_rows(s);
    APPEND("study %s: %zu rows", s->kind->name, rows);
    for (size_t c = 0; c < s->ncases; c++)
        if (s->have && s->have[c] && si >= 0 && s->cell[c * s->ncols + si] && !strcmp(s->cell[c * s->ncols + si], "ok"))
            ok++;
    APPEND(" (%zu ok, %zu with a reason in 'status'); min/median/max over the ok rows of each series:\n", ok, rows - ok);
    for (size_t k = 0; grp[k]; k++) APPEND("%-16s ", grp[k]);
    APPEND("%6s", "rows");
    for (size_t k = 0; mea[k]; k++) APPEND(" %29s", mea[k]);
    APPEND("\n");
    /* groups in first-appearance order */
    size_t ng = 0;
    for (size_t c = 0; c < s->ncases; c++) {
        if (!s->have || !s->have[c]) continue;
        char **row = &s->cell[c * s->ncols];
        if (si >= 0 && (!row[si] || strcmp(row[si], "ok"))) continue;
        size_t g = 0;
        for (; g < ng; g++) {
            char **o = &s->cell[first[g] * s->ncols];
            int same = 1;
            for (size_t k = 0; grp[k] && same; k++) {
                long gi = cvr__study_col_index(s, grp[k]);
                same = gi < 0 || !strcmp(o[gi] ? o[gi] : "", row[gi] ? row[gi] : "");
            }
            if (same) break;
        }
        if (g < ng) continue;
        first[ng++] = c;
        for (size_t k = 0; grp[k]; k++) {
            long gi = cvr__study_col_index(s, grp[k]);
            APPEND("%-16s ", gi >= 0 && row[gi] ? row[gi] : "");
        }
        size_t cnt = 0;
        for (size_t k = 0; mea[k] || k == 0; k++) {
            size_t nv = 0;
            cnt = 0;
            long mi = mea[k] ? cvr__study_col_index(s, mea[k]) : -1;
            for (size_t d = c; d < s->ncases; d++) {
                if (!s->have[d]) continue;
                char **r2 = &s->cell[d * s->ncols];
                if (si >= 0 && (!r2[si] || strcmp(r2[si], "ok"))) continue;
                int same = 1;
                for (size_t q = 0; grp[q] && same; q++) {
                    long gi = cvr__study_col_index(s, grp[q]);
                    same = gi < 0 || !strcmp(row[gi] ? row[gi] : "", r2[gi] ? r2[gi] : "");
                }
                if (!same) continue;
                cnt++;
                double v = mi >= 0 ? to_num(r2[mi]) : NAN;
                if (isfinite(v)) vals[nv++] = v;
            }
            if (k == 0) APPEND("%6zu", cnt);
            if (!mea[k]) break;
            char cell[96];
            if (nv == 0) {
                snprintf(cell, sizeof cell, "nan");
            } else if (nv == 1) { /* one row: its value */
                fmt4(cell, sizeof cell, vals[0]);
            } else {
                qsort(vals, nv, sizeof *vals, dbl_cmp);
                double med = nv % 2 ? vals[nv / 2] : vals[nv / 2 - 1] / 2 + vals[nv / 2] / 2;
                char a[32], m[32], z[32];
                fmt4(a, sizeof a, vals[0]);
                fmt4(m, sizeof m, med);
                fmt4(z, sizeof z, vals[nv - 1]);
                snprintf(cell, sizeof cell, "%s/%s/%s", a, m, z);
            }
            APPEND(" %29s", cell);
        }
        APPEND("\n");
    }
    free(first);
    free(vals);
#undef APPEND
    *out = buf;
    return CVR_OK;
}
