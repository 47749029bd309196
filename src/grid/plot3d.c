/* plot3d.c — PLOT3D whole binary XYZ / Q reader with layout auto-detection, and a writer for
 * every layout it reads (round-trip tests). The paper's data (§5: blunt fin, LOx post) come
 * in this format. Files are read whole into memory after a size check, then parsed with a
 * bounds check before every access. Omits: formatted (ASCII) files, 2-D files, 8-byte
 * integers and record markers, function (.f) files, the OVERFLOW Q variant. */
#include "grid_internal.h"
#include "core/ctx_internal.h"
#include "core/file_write.h"
#include "cvr/plot3d.h"
#include "cvr/multiblock.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_GRIDS 65536
/* Largest file read: enough for CVR_GRID_MAX_POINTS points of float64 + IBLANK. */
#define MAX_FILE_BYTES ((size_t)1 << 36)

typedef struct rbuf {
    const unsigned char *p;
    size_t len;
    const char *name;
} rbuf;

static uint32_t get_u32(const unsigned char *p, int big)
{
    if (big) return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | (uint32_t)p[3];
    return (uint32_t)p[3] << 24 | (uint32_t)p[2] << 16 | (uint32_t)p[1] << 8 | (uint32_t)p[0];
}

static int32_t get_i32(const unsigned char *p, int big)
{
    uint32_t u = get_u32(p, big);
    int32_t v;
    memcpy(&v, &u, 4);
    return v;
}

static double get_real(const unsigned char *p, int rs, int big)
{
    if (rs == 4) {
        uint32_t u = get_u32(p, big);
        float f;
        memcpy(&f, &u, 4);
        return (double)f;
    }
    uint64_t hi = get_u32(p + (big ? 0 : 4), big), lo = get_u32(p + (big ? 4 : 0), big);
    uint64_t u = hi << 32 | lo;
    double d;
    memcpy(&d, &u, 8);
    return d;
}

/* ---- header ---- */

enum { H_OK, H_SHORT, H_MARKER, H_BADDIMS, H_BADCOUNT, H_NOMEM };

typedef struct hdr {
    int big, markers, multi;
    int ngrids;
    int (*dims)[3]; /* ngrids entries, malloc'd */
    size_t end;     /* offset just past the header */
    /* failure details */
    size_t fail_off;
    long long bad[3];
    int bad_grid;
} hdr;

static const char *order_name(int big) { return big ? "big-endian" : "little-endian"; }

static void describe(char *out, size_t cap, int big, int markers, int multi, int rs, int ib, int is_q)
{
    snprintf(out, cap, "%s, %s, %s, float%d%s", order_name(big), markers ? "record markers" : "no record markers",
             multi ? "multi-grid" : "single grid", rs * 8, is_q ? "" : (ib ? ", IBLANK" : ", no IBLANK"));
}

/* Read a 4-byte marker at *off that must equal `want`. */
static int marker(const rbuf *b, size_t *off, int big, size_t want, hdr *h)
{
    if (b->len - *off < 4) {
        h->fail_off = *off;
        return H_SHORT;
    }
    if ((size_t)get_u32(b->p + *off, big) != want) {
        h->fail_off = *off;
        return H_MARKER;
    }
    *off += 4;
    return H_OK;
}

static int parse_header(const rbuf *b, int big, int markers, int multi, hdr *h)
{
    memset(h, 0, sizeof *h);
    h->big = big;
    h->markers = markers;
    h->multi = multi;
    size_t off = 0;
    int r, ng = 1;
    if (multi) {
        if (markers && (r = marker(b, &off, big, 4, h)) != H_OK) return r;
        if (b->len - off < 4) {
            h->fail_off = off;
            return H_SHORT;
        }
        int32_t v = get_i32(b->p + off, big);
        off += 4;
        if (v < 1 || v > MAX_GRIDS) {
            h->bad[0] = v;
            h->fail_off = off - 4;
            return H_BADCOUNT;
        }
        ng = (int)v;
        if (markers && (r = marker(b, &off, big, 4, h)) != H_OK) return r;
    }
    size_t dbytes = 12 * (size_t)ng;
    if (markers && (r = marker(b, &off, big, dbytes, h)) != H_OK) return r;
    if (b->len - off < dbytes) {
        h->fail_off = off;
        return H_SHORT;
    }
    h->dims = malloc((size_t)ng * sizeof *h->dims);
    if (!h->dims) return H_NOMEM;
    h->ngrids = ng;
    for (int g = 0; g < ng; g++) {
        long long d[3];
        size_t n = 1;
        int ok = 1;
        for (int a = 0; a < 3; a++) {
            d[a] = get_i32(b->p + off + 12 * (size_t)g + 4 * (size_t)a, big);
            if (d[a] < 1 || !cvr__mul_size(n, (size_t)d[a], &n) || n > CVR_GRID_MAX_POINTS) ok = 0;
        }
        if (!ok) {
            memcpy(h->bad, d, sizeof d);
            h->bad_grid = g;
            h->fail_off = off + 12 * (size_t)g;
            return H_BADDIMS;
        }
        for (int a = 0; a < 3; a++) h->dims[g][a] = (int)d[a];
    }
    off += dbytes;
    if (markers && (r = marker(b, &off, big, dbytes, h)) != H_OK) return r;
    h->end = off;
    return H_OK;
}

static void hdr_free(hdr *h)
{
    free(h->dims);
    h->dims = NULL;
}

static size_t grid_points(const int d[3]) { return (size_t)d[0] * (size_t)d[1] * (size_t)d[2]; }

/* ---- plans: walking the records of one layout ---- */

enum { P_FULL, P_PAD, P_TRUNC, P_BAD };

typedef struct plan_info {
    int kind;
    size_t end;        /* offset after the last record */
    /* truncation / mismatch details */
    int grid;          /* 0-based grid */
    const char *what;  /* array or marker name */
    size_t at;         /* offset where the piece starts */
    size_t need;       /* bytes it needs */
} plan_info;

static const char *const xyz_arrays[4] = {"X", "Y", "Z", "IBLANK"};
static const char *const q_arrays[5] = {"rho", "rho*u", "rho*v", "rho*w", "e0"};

/* Records of one grid: sizes of the arrays in each record. Returns the number of records. */
static int grid_records(size_t n, int rs, int ib, int is_q, size_t sizes[2][5], int counts[2],
                        const char *const *names[2])
{
    if (is_q) {
        counts[0] = 1;
        sizes[0][0] = 4 * (size_t)rs;
        names[0] = NULL; /* free-stream values */
        counts[1] = 5;
        for (int a = 0; a < 5; a++) sizes[1][a] = n * (size_t)rs;
        names[1] = q_arrays;
        return 2;
    }
    counts[0] = ib ? 4 : 3;
    for (int a = 0; a < 3; a++) sizes[0][a] = n * (size_t)rs;
    sizes[0][3] = n * 4;
    names[0] = xyz_arrays;
    return 1;
}

/* Q1 (issue 33): bytes after a Q layout's data are padding only when there are fewer than
 * Q_PAD_MAX of them and every one is zero (bluntfinq.bin ends in 484 zero bytes, to a 512-byte
 * block). Anything else does not fit the grid's Q layout: a float64 XYZ file given as Q fits the
 * float32 Q layout of its own header with 4n - 16 bytes of coordinates left over, and was read as
 * a density of +-3.7e19. */
#define Q_PAD_MAX 4096
static int q_padding(const unsigned char *p, size_t n)
{
    if (n >= Q_PAD_MAX) return 0;
    for (size_t i = 0; i < n; i++)
        if (p[i]) return 0;
    return 1;
}

/* Walk the layout; with stop_grid >= 0 return in *grid_off the offset of that grid's first record. */
static void walk(const rbuf *b, const hdr *h, int rs, int ib, int is_q, int stop_grid, size_t *grid_off,
                 plan_info *pi)
{
    size_t off = h->end, len = b->len;
    memset(pi, 0, sizeof *pi);
    for (int g = 0; g < h->ngrids; g++) {
        if (g == stop_grid && grid_off) *grid_off = off;
        size_t sizes[2][5] = {{0}};
        int counts[2] = {0, 0};
        const char *const *names[2];
        int nrec = grid_records(grid_points(h->dims[g]), rs, ib, is_q, sizes, counts, names);
        for (int r = 0; r < nrec; r++) {
            size_t reclen = 0;
            for (int a = 0; a < counts[r]; a++) reclen += sizes[r][a];
            pi->grid = g;
            if (h->markers) {
                if (len - off < 4) {
                    pi->kind = P_TRUNC, pi->what = "record marker", pi->at = off, pi->need = 4;
                    return;
                }
                if ((size_t)get_u32(b->p + off, h->big) != reclen) {
                    pi->kind = P_BAD, pi->what = "record marker", pi->at = off, pi->need = reclen;
                    return;
                }
                off += 4;
            }
            for (int a = 0; a < counts[r]; a++) {
                if (len - off < sizes[r][a]) {
                    pi->kind = P_TRUNC, pi->at = off, pi->need = sizes[r][a];
                    pi->what = names[r] ? names[r][a] : "free-stream values";
                    return;
                }
                off += sizes[r][a];
            }
            if (h->markers) {
                if (len - off < 4) {
                    pi->kind = P_TRUNC, pi->what = "record end marker", pi->at = off, pi->need = 4;
                    return;
                }
                if ((size_t)get_u32(b->p + off, h->big) != reclen) {
                    pi->kind = P_BAD, pi->what = "record end marker", pi->at = off, pi->need = reclen;
                    return;
                }
                off += 4;
            }
        }
    }
    pi->end = off;
    pi->kind = off == len ? P_FULL : (is_q && q_padding(b->p + off, len - off) ? P_PAD : P_BAD);
    if (pi->kind == P_BAD) pi->what = "trailing bytes", pi->at = off;
}

/* ---- candidates ---- */

typedef struct cand {
    int big, markers, multi, rs, ib;
    plan_info pi;
} cand;

#define MAX_CANDS 32

typedef struct detect {
    cand c[MAX_CANDS];
    int nc;
    /* first header failures, for messages */
    int have_ok_hdr;
    hdr ok_hdr;              /* first structurally valid header (dims owned) */
    int have_bad;
    hdr bad_hdr;             /* first header with bad dims / count (no dims owned) */
    int bad_code;
    int short_hdr;           /* some structure ran out of bytes in the header */
    size_t short_off;
} detect;

static void detect_free(detect *d)
{
    if (d->have_ok_hdr) hdr_free(&d->ok_hdr);
}

static int allowed(int opt, int v) { return opt == CVR_PLOT3D_AUTO || opt == v; }

static cvr_status run_detect(cvr_ctx *ctx, const rbuf *b, const cvr_plot3d_opts *o, int is_q, detect *d)
{
    static const int bigs[2] = {1, 0}, marks[2] = {1, 0}, multis[2] = {0, 1}, rss[2] = {4, 8}, ibs[2] = {0, 1};
    memset(d, 0, sizeof *d);
    for (int bi = 0; bi < 2; bi++) {
        if (!allowed(o->big_endian, bigs[bi])) continue;
        for (int mi = 0; mi < 2; mi++) {
            if (!allowed(o->record_markers, marks[mi])) continue;
            for (int gi = 0; gi < 2; gi++) {
                if (!allowed(o->multi_grid, multis[gi])) continue;
                hdr h;
                int r = parse_header(b, bigs[bi], marks[mi], multis[gi], &h);
                if (r == H_NOMEM) {
                    hdr_free(&h);
                    detect_free(d);
                    d->have_ok_hdr = 0;
                    return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", b->name);
                }
                if (r == H_SHORT && !d->short_hdr) d->short_hdr = 1, d->short_off = h.fail_off;
                if ((r == H_BADDIMS || r == H_BADCOUNT) && !d->have_bad) {
                    d->have_bad = 1;
                    d->bad_code = r;
                    d->bad_hdr = h;
                    d->bad_hdr.dims = NULL;
                }
                if (r != H_OK) {
                    hdr_free(&h);
                    continue;
                }
                for (int ri = 0; ri < 2; ri++) {
                    if (o->real_size && o->real_size != rss[ri]) continue;
                    for (int ii = 0; ii < (is_q ? 1 : 2); ii++) {
                        if (!is_q && !allowed(o->iblank, ibs[ii])) continue;
                        cand *c = &d->c[d->nc++];
                        c->big = bigs[bi], c->markers = marks[mi], c->multi = multis[gi];
                        c->rs = rss[ri], c->ib = is_q ? 0 : ibs[ii];
                        walk(b, &h, c->rs, c->ib, is_q, -1, NULL, &c->pi);
                    }
                }
                if (!d->have_ok_hdr) {
                    d->have_ok_hdr = 1;
                    d->ok_hdr = h;
                } else {
                    hdr_free(&h);
                }
            }
        }
    }
    return CVR_OK;
}

/* Error when no candidate fits. */
static cvr_status no_layout_error(cvr_ctx *ctx, const rbuf *b, const detect *d, int is_q)
{
    char lay[160];
    if (b->len < 12)
        return cvr__error(ctx, CVR_ERR_TRUNCATED, "%s: truncated at byte %zu: the header needs at least 12 bytes",
                          b->name, b->len);
    /* E1: record markers that matched are the strongest evidence: a truncation or a bad
     * marker in such a layout is reported first, then truncation in a layout without markers
     * (the first in detection order), then size and header problems. */
    for (int pass = 0; pass < 3; pass++) {
        for (int i = 0; i < d->nc; i++) {
            const cand *c = &d->c[i];
            int want_markers = pass < 2;
            if (c->markers != want_markers) continue;
            if (pass == 1 ? c->pi.kind != P_BAD || !strcmp(c->pi.what, "trailing bytes") : c->pi.kind != P_TRUNC)
                continue;
            describe(lay, sizeof lay, c->big, c->markers, c->multi, c->rs, c->ib, is_q);
            if (pass == 1)
                return cvr__error(ctx, CVR_ERR_FORMAT, "%s: bad %s at byte %zu: expected record length %zu, found %lu (layout %s)",
                                  b->name, c->pi.what, c->pi.at, c->pi.need, (unsigned long)get_u32(b->p + c->pi.at, c->big), lay);
            return cvr__error(ctx, CVR_ERR_TRUNCATED,
                              "%s: truncated at byte %zu: grid %d %s needs %zu bytes at offset %zu, %zu left (layout %s)",
                              b->name, b->len, c->pi.grid + 1, c->pi.what, c->pi.need, c->pi.at, b->len - c->pi.at,
                              lay);
        }
    }
    if (d->have_ok_hdr) {
        const hdr *h = &d->ok_hdr;
        const int *dm = h->dims[0];
        if (dm[0] < 2 || dm[1] < 2 || dm[2] < 2)
            return cvr__error(ctx, CVR_ERR_DIMS, "%s: grid 1 has dimensions %d x %d x %d: fewer than 2 points on an axis",
                              b->name, dm[0], dm[1], dm[2]);
        return cvr__error(ctx, CVR_ERR_FORMAT,
                          "%s: %zu bytes match no PLOT3D %s layout for the header's %d grid(s), first %d x %d x %d "
                          "(%s header); try the layout options",
                          b->name, b->len, is_q ? "Q" : "XYZ", h->ngrids, dm[0], dm[1], dm[2], order_name(h->big));
    }
    if (d->have_bad) {
        const hdr *h = &d->bad_hdr;
        if (d->bad_code == H_BADCOUNT)
            return cvr__error(ctx, CVR_ERR_DIMS, "%s: grid count %lld at byte %zu is not in [1, %d] (%s)", b->name,
                              h->bad[0], h->fail_off, MAX_GRIDS, order_name(h->big));
        return cvr__error(ctx, CVR_ERR_DIMS,
                          "%s: grid %d dimensions %lld x %lld x %lld at byte %zu (%s) are not valid: each must be >= 1 "
                          "and the grid at most %zu points",
                          b->name, h->bad_grid + 1, h->bad[0], h->bad[1], h->bad[2], h->fail_off, order_name(h->big),
                          (size_t)CVR_GRID_MAX_POINTS);
    }
    if (d->short_hdr)
        return cvr__error(ctx, CVR_ERR_TRUNCATED, "%s: truncated at byte %zu: the header is incomplete", b->name,
                          b->len);
    return cvr__error(ctx, CVR_ERR_FORMAT, "%s: not a PLOT3D file of any layout the options allow", b->name);
}

/* Q1: no Q candidate loaded. Unless a layout with record markers failed on a marker or a
 * truncation (no_layout_error's strongest evidence), a Q header read in the XYZ file's layout
 * gives the sizes its grids need: the error names the file's size and those sizes. */
static cvr_status q_fit_error(cvr_ctx *ctx, const rbuf *b, const detect *d, const cvr_plot3d_opts *o,
                              const cvr_plot3d_layout *xl)
{
    for (int i = 0; i < d->nc; i++)
        if (d->c[i].markers && (d->c[i].pi.kind == P_TRUNC ||
                                (d->c[i].pi.kind == P_BAD && strcmp(d->c[i].pi.what, "trailing bytes"))))
            return no_layout_error(ctx, b, d, 1);
    hdr h;
    if (b->len < 12) return no_layout_error(ctx, b, d, 1);
    if (parse_header(b, xl->big_endian, xl->record_markers, xl->multi_grid, &h) != H_OK) {
        hdr_free(&h);
        return no_layout_error(ctx, b, d, 1);
    }
    uint64_t need[2] = {h.end, h.end}; /* float32, float64 */
    for (int g = 0; g < h.ngrids; g++)
        for (int r = 0; r < 2; r++)
            need[r] += (h.markers ? 16u : 0u) + (uint64_t)(4 << r) * (4u + 5u * (uint64_t)grid_points(h.dims[g]));
    char lay[160], sizes[96];
    snprintf(lay, sizeof lay, "%s, %s, %s", order_name(h.big), h.markers ? "record markers" : "no record markers",
             h.multi ? "multi-grid" : "single grid");
    if (o->real_size)
        snprintf(sizes, sizeof sizes, "float%d needs %llu bytes", o->real_size * 8,
                 (unsigned long long)need[o->real_size == 8]);
    else
        snprintf(sizes, sizeof sizes, "float32 needs %llu bytes, float64 %llu", (unsigned long long)need[0],
                 (unsigned long long)need[1]);
    cvr_status st = cvr__error(ctx, CVR_ERR_FORMAT,
                               "%s: %zu bytes do not fit the Q layout of its header's %d grid(s), first %d x %d x %d "
                               "(%s): %s, then at most %d zero bytes of padding (is it a Q file?)",
                               b->name, b->len, h.ngrids, h.dims[0][0], h.dims[0][1], h.dims[0][2], lay, sizes,
                               Q_PAD_MAX - 1);
    hdr_free(&h);
    return st;
}

/* ---- loading one candidate ---- */

static cvr_status load_xyz_cand(cvr_ctx *ctx, const rbuf *b, const cand *c, int block, cvr_grid **out,
                                cvr_plot3d_layout *lay)
{
    hdr h;
    if (parse_header(b, c->big, c->markers, c->multi, &h) != H_OK) {
        hdr_free(&h);
        return cvr__error(ctx, CVR_ERR_FORMAT, "%s: header changed while reading", b->name);
    }
    cvr_status st = CVR_OK;
    if (block < 0 || block >= h.ngrids) {
        st = cvr__error(ctx, CVR_ERR_ARG, "%s: block %d requested, the file has %d grid(s) (0-based)", b->name, block,
                        h.ngrids);
        hdr_free(&h);
        return st;
    }
    /* max_points: each grid of the header, then the file's total, before any allocation */
    uint64_t total = 0;
    for (int k = 0; k < h.ngrids && st == CVR_OK; k++) {
        uint64_t n = (uint64_t)grid_points(h.dims[k]);
        total += n; /* <= 65536 grids of <= 2^28 points: no overflow */
        if (h.ngrids == 1) {
            st = cvr__limit(ctx, CVR__LIM_POINTS, n, b->name);
        } else {
            char where[300];
            snprintf(where, sizeof where, "%.256s grid %d", b->name, k + 1);
            st = cvr__limit(ctx, CVR__LIM_POINTS, n, where);
        }
    }
    if (st == CVR_OK && h.ngrids > 1) {
        char where[300];
        snprintf(where, sizeof where, "%.256s (all %d grids)", b->name, h.ngrids);
        st = cvr__limit(ctx, CVR__LIM_POINTS, total, where);
    }
    if (st != CVR_OK) {
        hdr_free(&h);
        return st;
    }
    size_t off = 0;
    plan_info pi;
    walk(b, &h, c->rs, c->ib, 0, block, &off, &pi);
    int dm[3] = {h.dims[block][0], h.dims[block][1], h.dims[block][2]};
    hdr_free(&h);
    if (dm[0] < 2 || dm[1] < 2 || dm[2] < 2)
        return cvr__error(ctx, CVR_ERR_DIMS, "%s: grid %d has dimensions %d x %d x %d: fewer than 2 points on an axis",
                          b->name, block + 1, dm[0], dm[1], dm[2]);
    cvr_grid *g;
    if ((st = cvr_grid_create(ctx, dm[0], dm[1], dm[2], &g)) != CVR_OK) return st;
    const size_t n = g->npts, rs = (size_t)c->rs;
    if (c->markers) off += 4;
    for (int a = 0; a < 3; a++) {
        const unsigned char *p = b->p + off;
        for (size_t q = 0; q < n; q++) {
            double v = get_real(p + q * rs, c->rs, c->big);
            if (!isfinite(v)) {
                int i = (int)(q % (size_t)dm[0]), j = (int)(q / (size_t)dm[0] % (size_t)dm[1]),
                    k = (int)(q / ((size_t)dm[0] * (size_t)dm[1]));
                cvr_grid_destroy(g);
                return cvr__error(ctx, CVR_ERR_NONFINITE,
                                  "%s: grid %d %s coordinate of point (%d,%d,%d) at byte %zu is not finite", b->name,
                                  block + 1, xyz_arrays[a], i, j, k, off + q * rs);
            }
            g->xyz[3 * q + (size_t)a] = v;
        }
        off += n * rs;
    }
    if (c->ib) {
        int32_t *ibl;
        if ((st = cvr_grid_enable_iblank(ctx, g, &ibl)) != CVR_OK) {
            cvr_grid_destroy(g);
            return st;
        }
        for (size_t q = 0; q < n; q++) ibl[q] = get_i32(b->p + off + 4 * q, c->big);
    }
    if (lay) {
        lay->big_endian = c->big, lay->real_size = c->rs, lay->record_markers = c->markers, lay->iblank = c->ib;
        lay->multi_grid = c->multi, lay->ngrids = 0, lay->data_bytes = c->pi.end, lay->file_bytes = b->len;
    }
    *out = g;
    return CVR_OK;
}

static cvr_status load_q_cand(cvr_ctx *ctx, const rbuf *b, const cand *c, int block, int xyz_ngrids, cvr_grid *g,
                              cvr_plot3d_layout *lay)
{
    hdr h;
    if (parse_header(b, c->big, c->markers, c->multi, &h) != H_OK) {
        hdr_free(&h);
        return cvr__error(ctx, CVR_ERR_FORMAT, "%s: header changed while reading", b->name);
    }
    cvr_status st = CVR_OK;
    if (h.ngrids != xyz_ngrids) {
        st = cvr__error(ctx, CVR_ERR_MISMATCH, "%s: Q file has %d grid(s), the XYZ file %d", b->name, h.ngrids,
                        xyz_ngrids);
    } else if (h.dims[block][0] != g->ni || h.dims[block][1] != g->nj || h.dims[block][2] != g->nk) {
        st = cvr__error(ctx, CVR_ERR_MISMATCH, "%s: Q grid %d is %d x %d x %d, the XYZ grid is %d x %d x %d", b->name,
                        block + 1, h.dims[block][0], h.dims[block][1], h.dims[block][2], g->ni, g->nj, g->nk);
    }
    if (st) {
        hdr_free(&h);
        return st;
    }
    size_t off = 0;
    plan_info pi;
    walk(b, &h, c->rs, 0, 1, block, &off, &pi);
    hdr_free(&h);
    const size_t n = g->npts, rs = (size_t)c->rs;
    double fs[4];
    if (c->markers) off += 4;
    for (int a = 0; a < 4; a++) {
        fs[a] = get_real(b->p + off + (size_t)a * rs, c->rs, c->big);
        if (!isfinite(fs[a]))
            return cvr__error(ctx, CVR_ERR_NONFINITE, "%s: grid %d free-stream value %d at byte %zu is not finite",
                              b->name, block + 1, a + 1, off + (size_t)a * rs);
    }
    off += 4 * rs;
    if (c->markers) off += 8;
    double *q = malloc(5 * n * sizeof *q);
    if (!q) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory for Q", b->name);
    for (size_t p = 0; p < 5 * n; p++) {
        q[p] = get_real(b->p + off + p * rs, c->rs, c->big);
        if (!isfinite(q[p])) {
            size_t pt = p % n;
            int i = (int)(pt % (size_t)g->ni), j = (int)(pt / (size_t)g->ni % (size_t)g->nj),
                k = (int)(pt / ((size_t)g->ni * (size_t)g->nj));
            free(q);
            return cvr__error(ctx, CVR_ERR_NONFINITE, "%s: grid %d %s at point (%d,%d,%d), byte %zu, is not finite",
                              b->name, block + 1, q_arrays[p / n], i, j, k, off + p * rs);
        }
    }
    free(g->q);
    g->q = q;
    memcpy(g->q_fs, fs, sizeof fs);
    if (lay) {
        lay->big_endian = c->big, lay->real_size = c->rs, lay->record_markers = c->markers, lay->iblank = 0;
        lay->multi_grid = c->multi, lay->ngrids = xyz_ngrids, lay->data_bytes = c->pi.end, lay->file_bytes = b->len;
    }
    return CVR_OK;
}

static cvr_status check_opts(cvr_ctx *ctx, const cvr_plot3d_opts *o)
{
    if (o->big_endian != CVR_PLOT3D_AUTO && o->big_endian != 0 && o->big_endian != 1)
        return cvr__error(ctx, CVR_ERR_ARG, "plot3d options: big_endian must be -1, 0 or 1");
    if (o->real_size != 0 && o->real_size != 4 && o->real_size != 8)
        return cvr__error(ctx, CVR_ERR_ARG, "plot3d options: real_size must be 0 (auto), 4 or 8, got %d", o->real_size);
    if ((o->record_markers < -1 || o->record_markers > 1) || (o->iblank < -1 || o->iblank > 1) ||
        (o->multi_grid < -1 || o->multi_grid > 1))
        return cvr__error(ctx, CVR_ERR_ARG, "plot3d options: record_markers, iblank, multi_grid must be -1, 0 or 1");
    if (o->block < 0) return cvr__error(ctx, CVR_ERR_ARG, "plot3d options: block must be >= 0, got %d", o->block);
    return CVR_OK;
}

/* Keep the message of the first failure while later candidates are tried. */
typedef struct first_err {
    cvr_status st;
    char msg[CVR__MSG_MAX];
} first_err;

static void remember(first_err *fe, cvr_ctx *ctx, cvr_status st)
{
    if (fe->st == CVR_OK) {
        fe->st = st;
        snprintf(fe->msg, sizeof fe->msg, "%s", ctx ? cvr_ctx_errmsg(ctx) : "");
    }
}

static cvr_status replay(cvr_ctx *ctx, const first_err *fe) { return cvr__error(ctx, fe->st, "%s", fe->msg); }

cvr_status cvr_plot3d_load_mem(cvr_ctx *ctx, const char *xyz_name, const void *xyz, size_t xyz_len,
                               const char *q_name, const void *qbuf, size_t q_len, const cvr_plot3d_opts *opts,
                               cvr_grid **out, cvr_plot3d_layout *xyz_layout, cvr_plot3d_layout *q_layout)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "cvr_plot3d_load: out is NULL");
    *out = NULL;
    if (!xyz && xyz_len) return cvr__error(ctx, CVR_ERR_ARG, "cvr_plot3d_load: XYZ buffer is NULL");
    if (!qbuf && q_len) return cvr__error(ctx, CVR_ERR_ARG, "cvr_plot3d_load: Q buffer is NULL");
    const cvr_plot3d_opts defaults = CVR_PLOT3D_OPTS_INIT;
    const cvr_plot3d_opts *o = opts ? opts : &defaults;
    cvr_status st = check_opts(ctx, o);
    if (st) return st;
    rbuf bx = {xyz, xyz_len, xyz_name ? xyz_name : "xyz"};
    if ((st = cvr__limit(ctx, CVR__LIM_FILE_BYTES, (uint64_t)xyz_len, bx.name)) != CVR_OK) return st;
    if ((qbuf || q_name) && (st = cvr__limit(ctx, CVR__LIM_FILE_BYTES, (uint64_t)q_len, q_name ? q_name : "q")) != CVR_OK)
        return st;
    /* E2: a VTK file (XML: .vts, .vtm, .pvts; legacy "# vtk DataFile") is not PLOT3D, which has no
     * magic of its own: say so instead of reporting absurd dimensions */
    {
        const unsigned char *h = xyz;
        size_t i = xyz_len >= 3 && h[0] == 0xEF && h[1] == 0xBB && h[2] == 0xBF ? 3 : 0;
        while (i < xyz_len && (h[i] == ' ' || h[i] == '\t' || h[i] == '\r' || h[i] == '\n')) i++;
        static const char *const magic[] = {"<?xml", "<VTKFile", "# vtk DataFile"};
        for (int m = 0; m < 3; m++) {
            size_t ml = strlen(magic[m]);
            if (xyz_len - i >= ml && !memcmp(h + i, magic[m], ml))
                return cvr__error(ctx, CVR_ERR_FORMAT, "%s: byte %zu: this is a %s file, not PLOT3D: load it with --grid-file "
                                  "(cvr_vtk_load)", bx.name, i, m < 2 ? "VTK XML" : "legacy VTK");
        }
    }
    detect *d = malloc(sizeof *d);
    if (!d) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", bx.name);
    if ((st = run_detect(ctx, &bx, o, 0, d)) != CVR_OK) {
        detect_free(d);
        free(d);
        return st;
    }
    cvr_grid *g = NULL;
    first_err fe = {CVR_OK, ""};
    int xyz_ngrids = 0;
    cvr_plot3d_layout xl = {0, 0, 0, 0, 0, 0, 0, 0};
    for (int i = 0; i < d->nc && !g; i++) {
        if (d->c[i].pi.kind != P_FULL) continue;
        st = load_xyz_cand(ctx, &bx, &d->c[i], o->block, &g, &xl);
        if (st) {
            remember(&fe, ctx, st);
            if (st == CVR_ERR_NOMEM || st == CVR_ERR_ARG || st == CVR_ERR_LIMIT) break;
        } else {
            hdr h;
            parse_header(&bx, d->c[i].big, d->c[i].markers, d->c[i].multi, &h);
            xyz_ngrids = h.ngrids;
            hdr_free(&h);
        }
    }
    if (!g) {
        st = fe.st ? replay(ctx, &fe) : no_layout_error(ctx, &bx, d, 0);
        detect_free(d);
        free(d);
        return st;
    }
    xl.ngrids = xyz_ngrids;
    detect_free(d);
    cvr_grid_set_source(g, bx.name);
    if (qbuf || q_name) {
        rbuf bq = {qbuf, q_len, q_name ? q_name : "q"};
        if (!qbuf) bq.p = (const unsigned char *)"";
        if ((st = run_detect(ctx, &bq, o, 1, d)) != CVR_OK) goto fail;
        int done = 0;
        fe.st = CVR_OK;
        /* pass 0: exact sizes; pass 1: padded with the XYZ real size; pass 2: other padded */
        for (int pass = 0; pass < 3 && !done; pass++) {
            for (int i = 0; i < d->nc && !done; i++) {
                const cand *c = &d->c[i];
                int want = pass == 0 ? c->pi.kind == P_FULL
                                     : c->pi.kind == P_PAD && ((pass == 1) == (c->rs == xl.real_size));
                if (!want) continue;
                st = load_q_cand(ctx, &bq, c, o->block, xyz_ngrids, g, q_layout);
                if (st) {
                    remember(&fe, ctx, st);
                    if (st == CVR_ERR_NOMEM) break;
                } else {
                    done = 1;
                }
            }
        }
        if (!done) {
            st = fe.st ? replay(ctx, &fe) : q_fit_error(ctx, &bq, d, o, &xl);
            detect_free(d);
            goto fail;
        }
        detect_free(d);
        if ((st = cvr_grid_select_function(ctx, g, o->function, o->gamma, o->gas_r)) != CVR_OK) goto fail;
    } else {
        cvr_grid_set_scalar_name(g, "none");
        if ((st = cvr_grid_finalize(ctx, g)) != CVR_OK) goto fail;
    }
    free(d);
    if (xyz_layout) *xyz_layout = xl;
    *out = g;
    return CVR_OK;
fail:
    free(d);
    cvr_grid_destroy(g);
    return st;
}

/* Read a whole file into memory after checking its size. */
static cvr_status read_file(cvr_ctx *ctx, const char *path, unsigned char **data, size_t *len)
{
    *data = NULL;
    *len = 0;
    FILE *f = fopen(path, "rb");
    if (!f) return cvr__error(ctx, CVR_ERR_IO, "%s: cannot open: %s", path, cvr__strerror(errno, (char[128]){0}, 128));
    int c0 = getc(f); /* a directory opens but cannot be read */
    if (c0 == EOF && ferror(f)) {
        int e = errno;
        fclose(f);
        return cvr__error(ctx, CVR_ERR_IO, "%s: cannot read: %s", path, cvr__strerror(e, (char[128]){0}, 128));
    }
    if (fseek(f, 0, SEEK_END) != 0) {
        fclose(f);
        return cvr__error(ctx, CVR_ERR_IO, "%s: cannot seek", path);
    }
    long sz = ftell(f);
    if (sz < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        return cvr__error(ctx, CVR_ERR_IO, "%s: cannot determine the size (not a regular file?)", path);
    }
    if ((unsigned long)sz > MAX_FILE_BYTES) {
        fclose(f);
        return cvr__error(ctx, CVR_ERR_DIMS, "%s: %ld bytes is larger than any grid this library reads", path, sz);
    }
    cvr_status ls = cvr__limit(ctx, CVR__LIM_FILE_BYTES, (uint64_t)sz, path);
    if (ls != CVR_OK) {
        fclose(f);
        return ls;
    }
    size_t n = (size_t)sz;
    unsigned char *p = malloc(n ? n : 1);
    if (!p) {
        fclose(f);
        return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory for %zu bytes", path, n);
    }
    size_t got = fread(p, 1, n, f);
    int err = ferror(f);
    fclose(f);
    if (got != n || err) {
        free(p);
        return cvr__error(ctx, CVR_ERR_IO, "%s: read %zu of %zu bytes", path, got, n);
    }
    *data = p;
    *len = n;
    return CVR_OK;
}

cvr_status cvr_plot3d_load_ex(cvr_ctx *ctx, const char *xyz_path, const char *q_path, const cvr_plot3d_opts *opts,
                              cvr_grid **out, cvr_plot3d_layout *xyz_layout, cvr_plot3d_layout *q_layout)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "cvr_plot3d_load: out is NULL");
    *out = NULL;
    if (!xyz_path) return cvr__error(ctx, CVR_ERR_ARG, "cvr_plot3d_load: XYZ path is NULL");
    unsigned char *xb = NULL, *qb = NULL;
    size_t xl = 0, ql = 0;
    cvr_status st = read_file(ctx, xyz_path, &xb, &xl);
    if (st) return st;
    if (q_path && (st = read_file(ctx, q_path, &qb, &ql)) != CVR_OK) {
        free(xb);
        return st;
    }
    st = cvr_plot3d_load_mem(ctx, xyz_path, xb, xl, q_path, qb, ql, opts, out, xyz_layout, q_layout);
    free(xb);
    free(qb);
    return st;
}

cvr_status cvr_plot3d_load(cvr_ctx *ctx, const char *xyz_path, const char *q_path, const cvr_plot3d_opts *opts,
                           cvr_grid **out)
{
    return cvr_plot3d_load_ex(ctx, xyz_path, q_path, opts, out, NULL, NULL);
}

/* ---- raw scalar files ---- */

cvr_status cvr_grid_load_scalar_raw(cvr_ctx *ctx, cvr_grid *g, const char *path, int real_size, int big_endian,
                                    const char *name)
{
    if (!g || !path) return cvr__error(ctx, CVR_ERR_ARG, "cvr_grid_load_scalar_raw: NULL argument");
    if (real_size != 4 && real_size != 8)
        return cvr__error(ctx, CVR_ERR_ARG, "%s: real size must be 4 or 8, got %d", path, real_size);
    unsigned char *b;
    size_t len;
    cvr_status st = read_file(ctx, path, &b, &len);
    if (st) return st;
    if (len != g->npts * (size_t)real_size) {
        free(b);
        return cvr__error(ctx, CVR_ERR_MISMATCH, "%s: %zu bytes, expected %zu (%zu points of %d bytes)", path, len,
                          g->npts * (size_t)real_size, g->npts, real_size);
    }
    double *v = malloc(g->npts * sizeof *v);
    if (!v) {
        free(b);
        return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", path);
    }
    for (size_t p = 0; p < g->npts; p++) {
        v[p] = get_real(b + p * (size_t)real_size, real_size, big_endian != 0);
        if (!isfinite(v[p])) {
            free(v);
            free(b);
            return cvr__error(ctx, CVR_ERR_NONFINITE, "%s: value %zu at byte %zu is not finite", path, p,
                              p * (size_t)real_size);
        }
    }
    free(b);
    st = cvr_grid_set_scalar(ctx, g, v, name ? name : "raw");
    free(v);
    return st;
}

/* ---- writer ---- */

typedef struct wbuf {
    cvr__wfile *wf; /* the safe writer (core/file_write.c) */
    int big;
    int err;
} wbuf;

static void put_u32(wbuf *w, uint32_t u)
{
    unsigned char b[4];
    if (w->big) b[0] = (unsigned char)(u >> 24), b[1] = (unsigned char)(u >> 16), b[2] = (unsigned char)(u >> 8),
                b[3] = (unsigned char)u;
    else
        b[3] = (unsigned char)(u >> 24), b[2] = (unsigned char)(u >> 16), b[1] = (unsigned char)(u >> 8),
        b[0] = (unsigned char)u;
    if (!w->err && cvr__wfile_put(w->wf, b, 4) != 0) w->err = 1;
}

static void put_i32(wbuf *w, int32_t v)
{
    uint32_t u;
    memcpy(&u, &v, 4);
    put_u32(w, u);
}

static void put_real(wbuf *w, double v, int rs)
{
    if (rs == 4) {
        float f = (float)v;
        uint32_t u;
        memcpy(&u, &f, 4);
        put_u32(w, u);
        return;
    }
    uint64_t u;
    memcpy(&u, &v, 8);
    if (w->big) {
        put_u32(w, (uint32_t)(u >> 32));
        put_u32(w, (uint32_t)u);
    } else {
        put_u32(w, (uint32_t)u);
        put_u32(w, (uint32_t)(u >> 32));
    }
}

static void put_header(wbuf *w, const cvr_grid *const *grids, int ngrids, const cvr_plot3d_layout *l)
{
    if (l->multi_grid) {
        if (l->record_markers) put_u32(w, 4);
        put_i32(w, ngrids);
        if (l->record_markers) put_u32(w, 4);
    }
    uint32_t dl = (uint32_t)(12 * ngrids);
    if (l->record_markers) put_u32(w, dl);
    for (int g = 0; g < ngrids; g++) {
        put_i32(w, grids[g]->ni);
        put_i32(w, grids[g]->nj);
        put_i32(w, grids[g]->nk);
    }
    if (l->record_markers) put_u32(w, dl);
}

/* One file of the pair into the closed temporary *wf (cvr__wfile_commit makes it the file). */
static cvr_status write_one(cvr_ctx *ctx, const char *path, const cvr_grid *const *grids, int ngrids,
                            const cvr_plot3d_layout *l, int is_q, cvr__wfile *wf)
{
    cvr_status st = cvr__wfile_open(ctx, path, wf);
    if (st != CVR_OK) return st;
    wbuf w = {wf, l->big_endian != 0, 0};
    const int rs = l->real_size;
    put_header(&w, grids, ngrids, l);
    for (int gi = 0; gi < ngrids && !w.err; gi++) {
        const cvr_grid *g = grids[gi];
        const size_t n = g->npts;
        if (is_q) {
            if (l->record_markers) put_u32(&w, (uint32_t)(4 * rs));
            for (int a = 0; a < 4; a++) put_real(&w, g->q_fs[a], rs);
            if (l->record_markers) put_u32(&w, (uint32_t)(4 * rs)), put_u32(&w, (uint32_t)(5 * n * (size_t)rs));
            for (size_t p = 0; p < 5 * n; p++) put_real(&w, g->q[p], rs);
            if (l->record_markers) put_u32(&w, (uint32_t)(5 * n * (size_t)rs));
        } else {
            uint32_t rl = (uint32_t)(n * (3 * (size_t)rs + (l->iblank ? 4 : 0)));
            if (l->record_markers) put_u32(&w, rl);
            for (int a = 0; a < 3; a++)
                for (size_t p = 0; p < n; p++) put_real(&w, g->xyz[3 * p + (size_t)a], rs);
            if (l->iblank)
                for (size_t p = 0; p < n; p++) put_i32(&w, g->iblank ? g->iblank[p] : 1);
            if (l->record_markers) put_u32(&w, rl);
        }
    }
    return cvr__wfile_close(ctx, wf); /* names the errno text of a failed write */
}

cvr_status cvr_plot3d_write(cvr_ctx *ctx, const char *xyz_path, const char *q_path, const cvr_grid *const *grids,
                            int ngrids, const cvr_plot3d_layout *layout)
{
    if (!xyz_path || !grids || !layout || ngrids < 1)
        return cvr__error(ctx, CVR_ERR_ARG, "cvr_plot3d_write: NULL argument or no grids");
    if (layout->real_size != 4 && layout->real_size != 8)
        return cvr__error(ctx, CVR_ERR_ARG, "cvr_plot3d_write: real size must be 4 or 8, got %d", layout->real_size);
    if (!layout->multi_grid && ngrids != 1)
        return cvr__error(ctx, CVR_ERR_ARG, "cvr_plot3d_write: a single-grid file holds one grid, not %d", ngrids);
    for (int g = 0; g < ngrids; g++) {
        if (!grids[g]) return cvr__error(ctx, CVR_ERR_ARG, "cvr_plot3d_write: grid %d is NULL", g);
        /* record lengths must fit the 4-byte markers */
        if (layout->record_markers && grids[g]->npts * 28 > 0xffffffffu)
            return cvr__error(ctx, CVR_ERR_DIMS, "cvr_plot3d_write: grid %d too large for 4-byte record markers", g);
        if (q_path && !grids[g]->q)
            return cvr__error(ctx, CVR_ERR_STATE, "cvr_plot3d_write: grid %d has no Q data for %s", g, q_path);
    }
    /* Both files are complete on the disk before either replaces an existing one, so a failed
     * write leaves the old pair as it was (a rename itself failing between the two is the one
     * case that leaves a new XYZ beside an old Q). */
    cvr__wfile wx, wq;
    cvr_status st = write_one(ctx, xyz_path, grids, ngrids, layout, 0, &wx);
    if (st) return st;
    if (q_path) {
        st = write_one(ctx, q_path, grids, ngrids, layout, 1, &wq);
        if (st) {
            cvr__wfile_abort(ctx, &wx);
            return st;
        }
    }
    st = cvr__wfile_commit(ctx, &wx);
    if (q_path) {
        if (st) cvr__wfile_abort(ctx, &wq);
        else st = cvr__wfile_commit(ctx, &wq);
    }
    return st;
}

/* ---- every grid of a multi-grid file (issue 31) ----
 * M1: both files are read once; grid 0 is loaded with the options as given (detection as for
 * one grid), then the layouts detected for it are pinned for grids 1 .. n-1 (each load then walks
 * one layout), so every block is read exactly as `--block B` reads it. Each block's source is
 * "XYZ (block B)" (0-based, as --block); errors of a block's Q (count, dimensions, values) name
 * the grid as cvr_plot3d_load does (1-based "grid N") and are prefixed with the block. */
cvr_status cvr_multiblock_load_plot3d(cvr_ctx *ctx, const char *xyz_path, const char *q_path,
                                      const cvr_plot3d_opts *opts, cvr_multiblock **out,
                                      cvr_plot3d_layout *xyz_layout, cvr_plot3d_layout *q_layout)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "cvr_multiblock_load_plot3d: out is NULL");
    *out = NULL;
    if (!xyz_path) return cvr__error(ctx, CVR_ERR_ARG, "cvr_multiblock_load_plot3d: XYZ path is NULL");
    const cvr_plot3d_opts defaults = CVR_PLOT3D_OPTS_INIT;
    cvr_plot3d_opts o = opts ? *opts : defaults;
    o.block = 0;
    unsigned char *xb = NULL, *qb = NULL;
    size_t xn = 0, qn = 0;
    cvr_status st = read_file(ctx, xyz_path, &xb, &xn);
    if (st) return st;
    if (q_path && (st = read_file(ctx, q_path, &qb, &qn)) != CVR_OK) {
        free(xb);
        return st;
    }
    cvr_multiblock *mb = NULL;
    cvr_plot3d_layout xl, ql;
    memset(&xl, 0, sizeof xl);
    memset(&ql, 0, sizeof ql);
    cvr_grid *g = NULL;
    if ((st = cvr_multiblock_create(ctx, &mb)) != CVR_OK) goto done;
    if ((st = cvr_plot3d_load_mem(ctx, xyz_path, xb, xn, q_path, qb, qn, &o, &g, &xl, &ql)) != CVR_OK) goto done;
    if (xl.ngrids > CVR_MULTIBLOCK_MAX_BLOCKS) {
        cvr_grid_destroy(g);
        st = cvr__error(ctx, CVR_ERR_LIMIT, "%s: %d grids, more than the %d blocks a multi-block grid holds", xyz_path,
                        xl.ngrids, CVR_MULTIBLOCK_MAX_BLOCKS);
        goto done;
    }
    /* M1: the layouts of grid 0 pinned (the Q file's own real size and markers may differ) */
    cvr_plot3d_opts ox = o;
    ox.big_endian = xl.big_endian, ox.real_size = xl.real_size, ox.record_markers = xl.record_markers;
    ox.iblank = xl.iblank, ox.multi_grid = xl.multi_grid;
    for (int b = 0; b < xl.ngrids; b++) {
        if (b > 0) {
            ox.block = b;
            /* the Q file is detected again only when its layout differs from the XYZ file's */
            const cvr_plot3d_opts *use = &ox;
            cvr_plot3d_opts oq = o;
            if (q_path && (ql.big_endian != xl.big_endian || ql.real_size != xl.real_size ||
                           ql.record_markers != xl.record_markers || ql.multi_grid != xl.multi_grid)) {
                oq.block = b;
                use = &oq;
            }
            if ((st = cvr_plot3d_load_mem(ctx, xyz_path, xb, xn, q_path, qb, qn, use, &g, NULL, NULL)) != CVR_OK) {
                char msg[CVR__MSG_MAX];
                snprintf(msg, sizeof msg, "%s", cvr_ctx_errmsg(ctx));
                st = cvr__error(ctx, st, "block %d of %d: %s", b, xl.ngrids, msg);
                goto done;
            }
        }
        char src[CVR__GRID_SOURCE_MAX];
        snprintf(src, sizeof src, "%.480s (block %d)", xyz_path, b);
        cvr_grid_set_source(g, src);
        st = cvr_multiblock_add(ctx, mb, g);
        g = NULL;
        if (st) goto done;
    }
done:
    free(xb);
    free(qb);
    if (st) {
        cvr_multiblock_destroy(mb);
        return st;
    }
    if (xyz_layout) *xyz_layout = xl;
    if (q_layout) *q_layout = ql;
    *out = mb;
    return CVR_OK;
}
