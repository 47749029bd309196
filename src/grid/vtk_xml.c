/* vtk_xml.c — the XML VTK StructuredGrid reader (.vts): the XML is parsed by expat, compressed
 * blocks are inflated by zlib; only base64 is decoded here (rule X4: a dozen lines, and no
 * small, maintained Debian library offers it).
 *
 * X1: the appended data section is not XML (raw bytes may hold anything), so expat sees the file
 *     up to the end of the <AppendedData ...> start tag, then "</AppendedData></VTKFile>"; the
 *     data starts after the '_' that follows the tag, and each array's offset counts from there
 *     (in bytes for raw, in base64 characters for base64 encoding).
 * X2: a binary payload is a header of UInt32 or UInt64 words (header_type; the file's
 *     byte_order), then the data. Uncompressed: [bytes]. vtkZLibDataCompressor:
 *     [nblocks][block size][last block size (0 = a full block)][compressed size]*nblocks, then
 *     the blocks, each one zlib stream. The sizes are checked against the extent before anything
 *     is allocated or inflated; a block must inflate to exactly its stated size.
 * X3: base64 decodes quartet by quartet and '=' padding may end any quartet: VTK encodes the
 *     header and the data as two separate base64 runs, so decoding the concatenation gives the
 *     header bytes followed by the data bytes.
 * X4: base64 (RFC 4648 alphabet), white space skipped; a character outside the alphabet or an
 *     incomplete last quartet is CVR_ERR_FORMAT ("truncated base64").
 * X5: ascii data are numbers separated by white space, exactly components x tuples, each stored
 *     as its declared type (A1 in vtk_array.c: Float32 through strtof, as VTK).
 * X2 also covers vtkLZ4DataCompressor (each block one raw LZ4 block, liblz4) and
 *     vtkLZMADataCompressor (each block one .xz stream, liblzma): the same header, the same checks.
 * X6 (below): several <Piece> elements merged into one extent. PointData, CellData (one tuple a
 *     cell) and FieldData (NumberOfTuples) arrays are kept; String field arrays are dropped.
 * X7: a .pvts (VTKFile type PStructuredGrid): its WholeExtent and each <Piece Extent Source>
 *     are listed in v->pvts (its own FieldData decoded as above; PPointData, PCellData and PPoints
 *     declare what the pieces hold and are not needed to read them); vtk.c loads the pieces and
 *     merges them (X6). A Source must be a relative path that stays in the .pvts's folder: not
 *     empty, not absolute, no '..' component, no backslash; at most MAX_PIECES pieces.
 * X8: numbers in the XML (ascii data, attributes) are read in the "C" locale (C1 of
 *     core/locale_c.c), whatever the host's LC_NUMERIC.
 * Omits: the Bit type, .vtm. */
#include "vtk_internal.h"
#include "core/ctx_internal.h"
#include <expat.h>
#include <lz4.h>
#include <lzma.h>
#include <zlib.h>
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { SEC_NONE, SEC_POINTS, SEC_POINTDATA, SEC_CELLDATA, SEC_FIELDDATA, SEC_OTHER };
enum { CZ_NONE, CZ_ZLIB, CZ_LZ4, CZ_LZMA };
#define MAX_PIECES 4096
enum { FMT_ASCII, FMT_BINARY, FMT_APPENDED };

typedef struct xda {
    int section;
    int piece;        /* index of its <Piece>; -1 for FieldData */
    size_t ntuples;   /* FieldData: NumberOfTuples; else set from the piece's extent */
    int skip;         /* a String array of FieldData: dropped */
    char name[CVR__VTK_NAME_MAX];
    cvr_vtk_type type;
    int ncomp;
    int format;
    uint64_t offset;
    unsigned long line;
    int depth;
    char *text;
    size_t tlen, tcap;
} xda;

typedef struct xstate {
    cvr_ctx *ctx;
    cvr_vtk *v;
    XML_Parser parser;
    cvr_status st;
    int depth, section, section_depth;
    int seen_vtkfile, seen_grid, pieces, seen_appended, pvts;
    int big_endian, header_size, compressed, app_base64;
    int whole[6], has_whole;
    int (*piece)[6];          /* the extent of each <Piece> */
    unsigned long *piece_line;
    char **piece_src;         /* X7: each <Piece>'s Source (a .pvts) */
    int piece_cap;
    xda *arrays;
    int narrays, cap;
    xda *cur; /* the DataArray whose text is being collected */
} xstate;

static unsigned long xline(const xstate *x) { return (unsigned long)XML_GetCurrentLineNumber(x->parser); }

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
static void fail(xstate *x, cvr_status code, const char *fmt, ...);

static void fail(xstate *x, cvr_status code, const char *fmt, ...)
{
    if (x->st != CVR_OK) return;
    char msg[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    x->st = cvr__error(x->ctx, code, "%s: line %lu: %s", x->v->source, xline(x), msg);
    XML_StopParser(x->parser, XML_FALSE);
}

static const char *attr(const XML_Char **a, const char *name)
{
    for (; a && a[0]; a += 2)
        if (!strcmp(a[0], name)) return a[1];
    return NULL;
}

/* n integers in [-1e9, 1e9]; 0, or -1 with why[] saying what was found instead. */
static int parse_ints(const char *s, int *out, int n, char *why, size_t wcap)
{
    for (int k = 0; k < n; k++) {
        char *end;
        errno = 0;
        long long v = strtoll(s, &end, 10);
        if (end == s) {
            snprintf(why, wcap, "%d integer(s) found, 6 expected", k);
            return -1;
        }
        while (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r') s++;
        if (errno || v < -1000000000LL || v > 1000000000LL) {
            snprintf(why, wcap, "integer %d (%.*s) is outside [-1000000000, 1000000000]", k + 1,
                     (int)(end - s > 40 ? 40 : end - s), s);
            return -1;
        }
        out[k] = (int)v;
        s = end;
    }
    while (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r') s++;
    if (*s) {
        snprintf(why, wcap, "text after the %d integers ('%.20s')", n, s);
        return -1;
    }
    return 0;
}

/* X7: why a piece path may not be used (NULL when it may): it must stay in the .pvts's folder. */
static const char *piece_path_problem(const char *s)
{
    if (!*s) return "is empty";
    if (s[0] == '/') return "is absolute: a piece must be a path relative to the .pvts's folder";
    if (strchr(s, '\\')) return "holds a backslash: a piece must be a '/'-separated relative path";
    if (strlen(s) > 1024) return "is longer than 1024 characters";
    for (const char *c = s; *c;) {
        const char *e = strchr(c, '/');
        size_t n = e ? (size_t)(e - c) : strlen(c);
        if (n == 2 && c[0] == '.' && c[1] == '.') return "leaves the .pvts's folder ('..'): a piece must stay inside it";
        c += n;
        while (*c == '/') c++;
    }
    return NULL;
}

static void XMLCALL on_start(void *ud, const XML_Char *el, const XML_Char **a)
{
    xstate *x = ud;
    if (x->st != CVR_OK) return;
    x->depth++;
    if (!strcmp(el, "VTKFile")) {
        const char *t = attr(a, "type"), *bo = attr(a, "byte_order"), *ht = attr(a, "header_type"),
                   *cz = attr(a, "compressor");
        x->seen_vtkfile = 1;
        if (t && !strcmp(t, "PStructuredGrid")) x->pvts = 1;
        else if (!t || strcmp(t, "StructuredGrid")) {
            fail(x, CVR_ERR_FORMAT, "VTKFile type '%s': only StructuredGrid (.vts) and PStructuredGrid (.pvts) are read",
                 t ? t : "(none)");
            return;
        }
        if (bo && !strcmp(bo, "BigEndian")) x->big_endian = 1;
        else if (bo && strcmp(bo, "LittleEndian")) {
            fail(x, CVR_ERR_FORMAT, "byte_order '%s': expected LittleEndian or BigEndian", bo);
            return;
        }
        if (ht && !strcmp(ht, "UInt64")) x->header_size = 8;
        else if (ht && strcmp(ht, "UInt32")) {
            fail(x, CVR_ERR_FORMAT, "header_type '%s': expected UInt32 or UInt64", ht);
            return;
        }
        if (cz && !strcmp(cz, "vtkZLibDataCompressor")) x->compressed = CZ_ZLIB;
        else if (cz && !strcmp(cz, "vtkLZ4DataCompressor")) x->compressed = CZ_LZ4;
        else if (cz && !strcmp(cz, "vtkLZMADataCompressor")) x->compressed = CZ_LZMA;
        else if (cz && *cz) {
            fail(x, CVR_ERR_FORMAT,
                 "compressor '%s' is not supported (vtkZLibDataCompressor, vtkLZ4DataCompressor, vtkLZMADataCompressor are)", cz);
            return;
        }
        return;
    }
    if (!x->seen_vtkfile) {
        fail(x, CVR_ERR_FORMAT, "element <%s> before <VTKFile>", el);
        return;
    }
    if (!strcmp(el, x->pvts ? "PStructuredGrid" : "StructuredGrid")) {
        const char *we = attr(a, "WholeExtent");
        x->seen_grid = 1;
        char why[96];
        if (we) {
            if (parse_ints(we, x->whole, 6, why, sizeof why)) {
                fail(x, CVR_ERR_FORMAT, "WholeExtent '%.80s': expected 6 integers: %s", we, why);
                return;
            }
            x->has_whole = 1;
        }
    } else if (!strcmp(el, "Piece")) {
        const char *e = attr(a, "Extent");
        char why[96];
        if (x->pieces >= MAX_PIECES) {
            fail(x, CVR_ERR_LIMIT, "more than %d <Piece> elements", MAX_PIECES);
            return;
        }
        if (x->pieces == x->piece_cap) {
            int nc = x->piece_cap ? 2 * x->piece_cap : 4;
            int(*np)[6] = realloc(x->piece, (size_t)nc * sizeof *np);
            if (np) x->piece = np;
            unsigned long *nl = np ? realloc(x->piece_line, (size_t)nc * sizeof *nl) : NULL;
            if (nl) x->piece_line = nl;
            char **ns = nl ? realloc(x->piece_src, (size_t)nc * sizeof *ns) : NULL;
            if (ns) x->piece_src = ns;
            if (!np || !nl || !ns) {
                fail(x, CVR_ERR_NOMEM, "out of memory");
                return;
            }
            x->piece_cap = nc;
        }
        if (!e) {
            fail(x, CVR_ERR_FORMAT, "a <Piece> without an Extent");
            return;
        }
        if (parse_ints(e, x->piece[x->pieces], 6, why, sizeof why)) {
            fail(x, CVR_ERR_FORMAT, "Piece Extent '%.80s': expected 6 integers: %s", e, why);
            return;
        }
        x->piece_line[x->pieces] = xline(x);
        x->piece_src[x->pieces] = NULL;
        if (x->pvts) { /* X7 */
            const char *src = attr(a, "Source");
            if (!src) {
                fail(x, CVR_ERR_FORMAT, "a .pvts <Piece> without a Source (the piece file)");
                return;
            }
            const char *why = piece_path_problem(src);
            if (why) {
                fail(x, CVR_ERR_FORMAT, "Piece Source '%.200s' %s", src, why);
                return;
            }
            size_t n = strlen(src);
            x->piece_src[x->pieces] = malloc(n + 1);
            if (!x->piece_src[x->pieces]) {
                fail(x, CVR_ERR_NOMEM, "out of memory");
                return;
            }
            memcpy(x->piece_src[x->pieces], src, n + 1);
        }
        x->pieces++;
    } else if (!strcmp(el, "Points") || !strcmp(el, "PointData") || !strcmp(el, "CellData") ||
               !strcmp(el, "FieldData")) {
        if (x->section == SEC_NONE) {
            x->section = !strcmp(el, "Points") ? SEC_POINTS : !strcmp(el, "PointData") ? SEC_POINTDATA
                         : !strcmp(el, "CellData") ? SEC_CELLDATA : SEC_FIELDDATA;
            x->section_depth = x->depth;
        }
    } else if (!strcmp(el, "DataArray") || !strcmp(el, "Array")) {
        if (x->section == SEC_NONE || x->section == SEC_OTHER) return;
        if (x->depth != x->section_depth + 1) return;
        if (x->section != SEC_FIELDDATA && x->pieces == 0) {
            fail(x, CVR_ERR_FORMAT, "<%s> outside a <Piece>", el);
            return;
        }
        if (x->narrays == x->cap) {
            int nc = x->cap ? 2 * x->cap : 8;
            xda *na = nc < 65536 ? realloc(x->arrays, (size_t)nc * sizeof *na) : NULL;
            if (!na) {
                fail(x, CVR_ERR_NOMEM, "out of memory");
                return;
            }
            x->arrays = na;
            x->cap = nc;
        }
        xda *d = &x->arrays[x->narrays++];
        memset(d, 0, sizeof *d);
        d->section = x->section;
        d->piece = x->section == SEC_FIELDDATA ? -1 : x->pieces - 1;
        d->line = xline(x);
        d->depth = x->depth;
        const char *name = attr(a, "Name"), *type = attr(a, "type"), *nc = attr(a, "NumberOfComponents"),
                   *fmt = attr(a, "format"), *off = attr(a, "offset");
        snprintf(d->name, sizeof d->name, "%s", name ? name : (x->section == SEC_POINTS ? "Points" : ""));
        if (!d->name[0]) {
            fail(x, CVR_ERR_FORMAT, "a PointData DataArray without a Name");
            return;
        }
        d->type = type ? cvr__vtk_type_from_name(type) : CVR_VTK_AUTO;
        if (d->type == CVR_VTK_AUTO && x->section == SEC_FIELDDATA && type && !strcmp(type, "String")) {
            d->skip = 1; /* string field data (ParaView's own notes): not numeric, dropped */
            return;
        }
        if (d->type == CVR_VTK_AUTO) {
            fail(x, CVR_ERR_FORMAT, "DataArray '%s': type '%s' is not one of Int8..UInt64, Float32, Float64", d->name,
                 type ? type : "(none)");
            return;
        }
        d->ncomp = 1;
        if (nc) {
            char *end;
            errno = 0;
            long c = strtol(nc, &end, 10);
            if (end == nc || *end || errno || c < 1 || c > 64) {
                fail(x, CVR_ERR_FORMAT, "DataArray '%s': NumberOfComponents '%s' is not 1..64", d->name, nc);
                return;
            }
            d->ncomp = (int)c;
        }
        if (x->section == SEC_FIELDDATA) {
            const char *nt = attr(a, "NumberOfTuples");
            char *end;
            errno = 0;
            unsigned long long t = nt ? strtoull(nt, &end, 10) : 0;
            if (!nt || end == nt || *end || errno || nt[0] == '-' || t > (unsigned long long)CVR_GRID_MAX_POINTS) {
                fail(x, CVR_ERR_FORMAT, "FieldData array '%s': NumberOfTuples '%s' is not 0..%zu", d->name,
                     nt ? nt : "(none)", (size_t)CVR_GRID_MAX_POINTS);
                return;
            }
            d->ntuples = (size_t)t;
        }
        if (!fmt || !strcmp(fmt, "ascii")) d->format = FMT_ASCII;
        else if (!strcmp(fmt, "binary")) d->format = FMT_BINARY;
        else if (!strcmp(fmt, "appended")) d->format = FMT_APPENDED;
        else {
            fail(x, CVR_ERR_FORMAT, "DataArray '%s': format '%s' is not ascii, binary or appended", d->name, fmt);
            return;
        }
        if (d->format == FMT_APPENDED) {
            char *end;
            errno = 0;
            unsigned long long o = off ? strtoull(off, &end, 10) : 0;
            if (!off || end == off || *end || errno || off[0] == '-') {
                fail(x, CVR_ERR_FORMAT, "DataArray '%s': appended without a valid offset ('%s')", d->name,
                     off ? off : "(none)");
                return;
            }
            d->offset = (uint64_t)o;
        } else {
            x->cur = d;
        }
    } else if (!strcmp(el, "AppendedData")) {
        const char *enc = attr(a, "encoding");
        x->seen_appended = 1;
        if (enc && !strcmp(enc, "base64")) x->app_base64 = 1;
        else if (enc && strcmp(enc, "raw")) {
            fail(x, CVR_ERR_FORMAT, "AppendedData encoding '%s': expected raw or base64", enc);
            return;
        }
    }
}

static void XMLCALL on_end(void *ud, const XML_Char *el)
{
    xstate *x = ud;
    if (x->cur && x->depth == x->cur->depth && (!strcmp(el, "DataArray") || !strcmp(el, "Array"))) x->cur = NULL;
    if (x->section != SEC_NONE && x->depth == x->section_depth) x->section = SEC_NONE;
    x->depth--;
}

static void XMLCALL on_text(void *ud, const XML_Char *s, int len)
{
    xstate *x = ud;
    xda *d = x->cur;
    if (!d || x->st != CVR_OK || x->depth != d->depth || len <= 0) return;
    if (d->tlen + (size_t)len + 1 > d->tcap) {
        size_t nc = d->tcap ? d->tcap : 256;
        while (nc < d->tlen + (size_t)len + 1) nc *= 2;
        char *nt = realloc(d->text, nc);
        if (!nt) {
            fail(x, CVR_ERR_NOMEM, "out of memory for DataArray '%s'", d->name);
            return;
        }
        d->text = nt;
        d->tcap = nc;
    }
    memcpy(d->text + d->tlen, s, (size_t)len);
    d->tlen += (size_t)len;
    d->text[d->tlen] = '\0';
}

/* ---- base64 (X3, X4) ---- */

static int b64_value(unsigned char c)
{
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
}

/* Decode s[0..n) into out until `want` bytes are out or the text ends (a '<' or the end of s);
 * *used = characters consumed. Returns the bytes written, or -1 with *bad the index of a bad
 * character, or -2 with *bad the start of an incomplete last quartet. */
static long long b64_decode(const unsigned char *s, size_t n, unsigned char *out, size_t want, size_t *used,
                            size_t *bad)
{
    size_t i = 0, o = 0;
    int q[4], nq = 0, pad = 0;
    size_t qstart = 0;
    while (o < want) {
        while (i < n && (s[i] == ' ' || s[i] == '\t' || s[i] == '\n' || s[i] == '\r')) i++;
        if (i >= n || s[i] == '<') break;
        if (nq == 0) qstart = i;
        unsigned char c = s[i];
        if (c == '=') {
            if (nq < 2) {
                *bad = i;
                return -1;
            }
            q[nq++] = 0;
            pad++;
        } else {
            int v = b64_value(c);
            if (v < 0 || pad) {
                *bad = i;
                return -1;
            }
            q[nq++] = v;
        }
        i++;
        if (nq == 4) {
            uint32_t w = (uint32_t)q[0] << 18 | (uint32_t)q[1] << 12 | (uint32_t)q[2] << 6 | (uint32_t)q[3];
            unsigned char b[3] = {(unsigned char)(w >> 16), (unsigned char)(w >> 8), (unsigned char)w};
            for (int k = 0; k < 3 - pad && o < want; k++) out[o++] = b[k];
            nq = 0;
            pad = 0;
        }
    }
    if (nq != 0) {
        *bad = qstart;
        return -2;
    }
    *used = i;
    return (long long)o;
}

/* ---- payloads (X2) ---- */

/* The decoded byte stream of one array: raw appended bytes as they are, base64 decoded on demand. */
typedef struct stream {
    int b64;
    const unsigned char *src;
    size_t srclen;
    const unsigned char *p;
    size_t have;
    unsigned char *buf;
} stream;

static uint64_t read_word(const unsigned char *p, int size, int big)
{
    uint64_t u = 0;
    for (int b = 0; b < size; b++) u |= (uint64_t)p[big ? b : size - 1 - b] << (8 * (size - 1 - b));
    return u;
}

/* Where an array is, for messages: "line L: DataArray 'NAME'" or "byte B: DataArray 'NAME' (line L)". */
static void where_text(const xda *d, const stream *s, size_t file_off, char *buf, size_t cap)
{
    (void)s;
    if (d->format == FMT_APPENDED)
        snprintf(buf, cap, "byte %zu: DataArray '%s' (line %lu, appended offset %llu)", file_off, d->name, d->line,
                 (unsigned long long)d->offset);
    else snprintf(buf, cap, "line %lu: DataArray '%s'", d->line, d->name);
}

/* Make at least `need` bytes of the stream available. */
static cvr_status ensure(xstate *x, stream *s, size_t need, const char *where, const char *what)
{
    if (s->have >= need) return CVR_OK;
    if (s->b64 && need > s->srclen / 4 * 3 + 3)
        return cvr__error(x->ctx, CVR_ERR_TRUNCATED, "%s: %s: %zu base64 characters cannot hold the %zu bytes %s needs",
                          x->v->source, where, s->srclen, need, what);
    if (s->b64) {
        unsigned char *nb = realloc(s->buf, need ? need : 1);
        if (!nb) return cvr__error(x->ctx, CVR_ERR_NOMEM, "%s: out of memory", x->v->source);
        s->buf = nb;
        size_t used = 0, bad = 0;
        long long got = b64_decode(s->src, s->srclen, s->buf, need, &used, &bad);
        if (got < 0) {
            if (got == -2)
                return cvr__error(x->ctx, CVR_ERR_FORMAT, "%s: %s: truncated base64 (an incomplete quartet at character %zu)",
                                  x->v->source, where, bad);
            return cvr__error(x->ctx, CVR_ERR_FORMAT, "%s: %s: bad base64 character 0x%02x at character %zu",
                              x->v->source, where, s->src[bad], bad);
        }
        s->p = s->buf;
        s->have = (size_t)got;
    }
    if (s->have < need)
        return cvr__error(x->ctx, CVR_ERR_TRUNCATED, "%s: %s: the data ends after %zu bytes, %s needs %zu",
                          x->v->source, where, s->have, what, need);
    return CVR_OK;
}

static cvr_status decode_binary(xstate *x, xda *d, stream *s, size_t file_off, size_t expected, unsigned char **out)
{
    char where[CVR__VTK_NAME_MAX + 96];
    where_text(d, s, file_off, where, sizeof where);
    const int hs = x->header_size, big = x->big_endian;
    *out = NULL;
    cvr_status st;
    if (!x->compressed) {
        if ((st = ensure(x, s, (size_t)hs, where, "the header"))) return st;
        uint64_t n = read_word(s->p, hs, big);
        if (n != (uint64_t)expected)
            return cvr__error(x->ctx, CVR_ERR_MISMATCH,
                              "%s: %s: the header gives %llu bytes, the extent needs %zu (%d component(s) x %zu tuples x %zu bytes)",
                              x->v->source, where, (unsigned long long)n, expected, d->ncomp, d->ntuples,
                              cvr__vtk_type_size(d->type));
        if ((st = ensure(x, s, (size_t)hs + expected, where, "the header"))) return st;
        unsigned char *o = malloc(expected ? expected : 1);
        if (!o) return cvr__error(x->ctx, CVR_ERR_NOMEM, "%s: out of memory", x->v->source);
        memcpy(o, s->p + hs, expected);
        *out = o;
        return CVR_OK;
    }
    if ((st = ensure(x, s, 3 * (size_t)hs, where, "the compression header"))) return st;
    uint64_t nb = read_word(s->p, hs, big), bs = read_word(s->p + hs, hs, big), last = read_word(s->p + 2 * hs, hs, big);
    if (last == 0) last = bs;
    int ok = nb > 0 && bs > 0 && last <= bs && last <= (uint64_t)expected && nb <= (uint64_t)expected + 1;
    /* (nb - 1) * bs + last without overflow: the product is checked by division first */
    if (ok && nb > 1 && bs > ((uint64_t)expected - last) / (nb - 1)) ok = 0;
    uint64_t total = ok ? (nb - 1) * bs + last : 0;
    if (!ok || total != (uint64_t)expected)
        return cvr__error(x->ctx, CVR_ERR_MISMATCH,
                          "%s: %s: the compression header (%llu blocks of %llu bytes, last %llu) does not give the %zu bytes "
                          "the extent needs (%d component(s) x %zu tuples)",
                          x->v->source, where, (unsigned long long)nb, (unsigned long long)bs, (unsigned long long)last, expected,
                          d->ncomp, d->ntuples);
    size_t hdr = (size_t)(3 + nb) * (size_t)hs;
    if ((st = ensure(x, s, hdr, where, "the compression header"))) return st;
    size_t sum = hdr;
    for (uint64_t b = 0; b < nb; b++) {
        uint64_t c = read_word(s->p + (3 + b) * (size_t)hs, hs, big);
        if (c > SIZE_MAX - sum || c > (uint64_t)0x7fffffff)
            return cvr__error(x->ctx, CVR_ERR_FORMAT, "%s: %s: compressed block %llu has an absurd size %llu",
                              x->v->source, where, (unsigned long long)b, (unsigned long long)c);
        sum += (size_t)c;
    }
    if ((st = ensure(x, s, sum, where, "the compressed blocks"))) return st;
    unsigned char *o = malloc(expected ? expected : 1);
    if (!o) return cvr__error(x->ctx, CVR_ERR_NOMEM, "%s: out of memory", x->v->source);
    size_t in = hdr;
    for (uint64_t b = 0; b < nb; b++) {
        size_t c = (size_t)read_word(s->p + (3 + b) * (size_t)hs, hs, big);
        size_t want = (size_t)(b + 1 == nb ? last : bs);
        const char *why = NULL;
        unsigned char *dst = o + (size_t)b * (size_t)bs;
        if (x->compressed == CZ_ZLIB) {
            uLongf dl = (uLongf)want;
            int zr = uncompress(dst, &dl, s->p + in, (uLong)c);
            if (zr != Z_OK || dl != (uLongf)want)
                why = zr == Z_OK ? "it inflates to fewer" : zr == Z_BUF_ERROR ? "it is cut short or inflates to more" : "corrupt data";
        } else if (x->compressed == CZ_LZ4) {
            /* vtkLZ4DataCompressor: each block one LZ4 block (LZ4_compress_default), no frame */
            int got = c <= (size_t)LZ4_MAX_INPUT_SIZE && want <= (size_t)0x7fffffff
                          ? LZ4_decompress_safe((const char *)s->p + in, (char *)dst, (int)c, (int)want) : -1;
            if (got != (int)want) why = got < 0 ? "corrupt data or it decodes to more" : "it decodes to fewer";
        } else {
            /* vtkLZMADataCompressor: each block one .xz stream (lzma_easy_buffer_encode) */
            size_t in_pos = 0, out_pos = 0;
            uint64_t memlimit = UINT64_MAX;
            lzma_ret lr = lzma_stream_buffer_decode(&memlimit, 0, NULL, s->p + in, &in_pos, c, dst, &out_pos, want);
            if (lr != LZMA_OK || out_pos != want || in_pos != c)
                why = lr == LZMA_BUF_ERROR ? "it is cut short or decodes to more" : lr == LZMA_OK ? "it decodes to fewer" : "corrupt data";
        }
        if (why) {
            free(o);
            static const char *const cz_name[] = {"", "zlib", "LZ4", "LZMA"};
            return cvr__error(x->ctx, CVR_ERR_FORMAT,
                              "%s: %s: %s block %llu of %llu (%zu compressed bytes) does not %s to its stated %zu bytes (%s)",
                              x->v->source, where, cz_name[x->compressed], (unsigned long long)b, (unsigned long long)nb, c,
                              x->compressed == CZ_ZLIB ? "inflate" : "decode", want, why);
        }
        in += c;
    }
    *out = o;
    return CVR_OK;
}

static cvr_status decode_ascii(xstate *x, xda *d, cvr__vtk_array *a)
{
    size_t want = (size_t)d->ncomp * d->ntuples, n = 0;
    const char *p = d->text ? d->text : "";
    for (;;) {
        while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') p++;
        if (!*p) break;
        char *end;
        /* A1 (vtk_array.c): Float32 text read as a float, as VTK does */
        double val = d->type == CVR_VTK_FLOAT32 ? (double)strtof(p, &end) : strtod(p, &end);
        if (end == p) {
            int w = 0;
            while (w < 20 && p[w] && p[w] != ' ' && p[w] != '\t' && p[w] != '\n' && p[w] != '\r') w++;
            return cvr__error(x->ctx, CVR_ERR_FORMAT, "%s: line %lu: DataArray '%s': value %zu is not a number ('%.*s')",
                              x->v->source, d->line, d->name, n, w, p);
        }
        if (n < want && cvr__vtk_store_text_value(val, d->type, &a->v[n]))
            return cvr__error(x->ctx, CVR_ERR_FORMAT, "%s: line %lu: DataArray '%s': value %zu is '%.*s', not a %s",
                              x->v->source, d->line, d->name, n, (int)(end - p > 40 ? 40 : end - p), p,
                              cvr_vtk_type_name(d->type));
        n++;
        p = end;
    }
    if (n != want)
        return cvr__error(x->ctx, CVR_ERR_MISMATCH,
                          "%s: line %lu: DataArray '%s': %zu values, the extent needs %zu (%d component(s) x %zu %s)",
                          x->v->source, d->line, d->name, n, want, d->ncomp, d->ntuples,
                          d->section == SEC_CELLDATA ? "cells" : d->section == SEC_FIELDDATA ? "tuples" : "points");
    return CVR_OK;
}

static cvr_status decode_array(xstate *x, const unsigned char *app, size_t app_len, size_t app_file_off, xda *d,
                               cvr__vtk_array *a)
{
    snprintf(a->name, sizeof a->name, "%s", d->name);
    a->ncomp = d->ncomp;
    a->type = d->type;
    a->ntuples = d->ntuples;
    size_t file_off = 0;
    if (d->format == FMT_APPENDED) {
        file_off = app_file_off + (size_t)(d->offset < app_len ? d->offset : app_len);
        snprintf(a->where, sizeof a->where, "byte %zu", file_off);
    } else {
        snprintf(a->where, sizeof a->where, "line %lu", d->line);
    }
    size_t ts = cvr__vtk_type_size(d->type), expected, nvals = (size_t)d->ncomp * a->ntuples;
    if (!cvr__mul_size(ts, nvals, &expected))
        return cvr__error(x->ctx, CVR_ERR_DIMS, "%s: DataArray '%s' too large", x->v->source, d->name);
    /* X2: before anything is allocated, the data present must be able to hold what the extent
     * needs: ascii 2 characters a value (a digit and a separator), base64 3 bytes per 4
     * characters, zlib at most 1032 bytes out per byte in */
    size_t avail = d->format == FMT_ASCII ? d->tlen / 2 + 1
                   : d->format == FMT_BINARY ? d->tlen / 4 * 3 + 3
                   : !app || d->offset > app_len ? 0
                   : x->app_base64 ? (app_len - (size_t)d->offset) / 4 * 3 + 3 : app_len - (size_t)d->offset;
    /* the best ratios: zlib 1032:1, LZ4 255:1; LZMA's is not bounded usefully (only the stated
     * sizes, already checked against the extent, bound what is allocated) */
    size_t need = d->format == FMT_ASCII ? nvals
                  : x->compressed == CZ_ZLIB ? expected / 1032
                  : x->compressed == CZ_LZ4 ? expected / 255
                  : x->compressed == CZ_LZMA ? 0 : expected;
    if (need > avail && (d->format != FMT_APPENDED || (app && d->offset <= app_len))) {
        if (d->format == FMT_ASCII)
            return cvr__error(x->ctx, CVR_ERR_MISMATCH,
                              "%s: %s: DataArray '%s': the text holds at most %zu values, the extent needs %zu (%d "
                              "component(s) x %zu points)",
                              x->v->source, a->where, d->name, avail, nvals, d->ncomp, a->ntuples);
        return cvr__error(x->ctx, CVR_ERR_TRUNCATED,
                          "%s: %s: DataArray '%s': the data holds at most %zu bytes, the extent needs %zu (%d component(s) "
                          "x %zu points x %zu bytes%s)",
                          x->v->source, a->where, d->name, avail, expected, d->ncomp, a->ntuples, ts,
                          x->compressed == CZ_ZLIB ? ", even at zlib's best 1032:1" : x->compressed == CZ_LZ4 ? ", even at LZ4's best 255:1" : "");
    }
    cvr_status st = cvr__vtk_alloc_values(x->ctx, x->v, a);
    if (st) return st;
    if (d->format == FMT_ASCII) return decode_ascii(x, d, a);
    stream s;
    memset(&s, 0, sizeof s);
    if (d->format == FMT_BINARY) {
        s.b64 = 1;
        s.src = (const unsigned char *)(d->text ? d->text : "");
        s.srclen = d->tlen;
    } else {
        if (!app)
            return cvr__error(x->ctx, CVR_ERR_FORMAT, "%s: line %lu: DataArray '%s' is appended but the file has no <AppendedData>",
                              x->v->source, d->line, d->name);
        if (d->offset > app_len)
            return cvr__error(x->ctx, CVR_ERR_TRUNCATED,
                              "%s: line %lu: DataArray '%s': appended offset %llu is past the end of the data (%zu bytes)",
                              x->v->source, d->line, d->name, (unsigned long long)d->offset, app_len);
        s.b64 = x->app_base64;
        s.src = app + d->offset;
        s.srclen = app_len - (size_t)d->offset;
        if (!s.b64) s.p = s.src, s.have = s.srclen;
    }
    unsigned char *bytes = NULL;
    st = decode_binary(x, d, &s, file_off, expected, &bytes);
    free(s.buf);
    if (st) return st;
    size_t nv = (size_t)d->ncomp * a->ntuples;
    for (size_t k = 0; k < nv; k++) a->v[k] = cvr__vtk_decode(bytes + k * ts, d->type, x->big_endian);
    free(bytes);
    return CVR_OK;
}

/* The Points and the point and cell arrays of piece `piece` into dst, whose extent (dims, npts,
 * ncells) is the piece's. */
static cvr_status decode_piece(xstate *x, const unsigned char *app, size_t app_len, size_t app_off, int piece, cvr_vtk *dst)
{
    cvr_status st = CVR_OK;
    int npoints = 0;
    /* the Points first, then the arrays in file order */
    for (int pass = 0; pass < 2; pass++)
    for (int k = 0; st == CVR_OK && k < x->narrays; k++) {
        xda *d = &x->arrays[k];
        if (d->piece != piece || d->section == SEC_FIELDDATA || (d->section == SEC_POINTS) != (pass == 0)) continue;
        d->ntuples = d->section == SEC_CELLDATA ? dst->ncells : dst->npts;
        if (d->section == SEC_POINTS) {
            if (++npoints > 1 || d->ncomp != 3)
                st = cvr__error(x->ctx, CVR_ERR_FORMAT, "%s: line %lu: <Points> needs one DataArray of 3 components",
                                x->v->source, d->line);
            else st = decode_array(x, app, app_len, app_off, d, &dst->points);
        } else {
            cvr__vtk_array *a = cvr__vtk_add_array_at(x->ctx, dst, d->section == SEC_CELLDATA ? CVR_VTK_CELL_DATA : CVR_VTK_POINT_DATA);
            st = a ? decode_array(x, app, app_len, app_off, d, a) : CVR_ERR_NOMEM;
        }
    }
    if (st == CVR_OK && npoints == 0) {
        if (x->pieces > 1)
            st = cvr__error(x->ctx, CVR_ERR_FORMAT, "%s: line %lu: <Piece> %d has no <Points> DataArray", x->v->source,
                            x->piece_line[piece], piece);
        else st = cvr__error(x->ctx, CVR_ERR_FORMAT, "%s: no <Points> DataArray", x->v->source);
    }
    return st;
}

/* X6: several <Piece> elements are pieces of one extent (as VTK's XML writers split a grid, and
 * as a .pvts lists them): the whole extent is WholeExtent (else the pieces' bounding box); each
 * piece's points and cells go to their place in it (pieces share their boundary points; the
 * later piece's values are kept there), every point and cell must be covered by a piece, and
 * every non-empty piece must hold the same arrays (names, components, types) in the same order.
 * Empty pieces (an extent with i1 < i0 on an axis) are skipped. */
cvr_status cvr__vtk_merge_into(cvr_ctx *ctx, cvr_vtk *v, cvr_vtk *const *parts, int nparts, const int whole[6],
                               const char *where)
{
    cvr_status st = cvr__vtk_set_extent(ctx, v, whole, where);
    if (st) return st;
    const cvr_vtk *first = NULL;
    for (int p = 0; p < nparts; p++)
        if (parts[p]) {
            first = parts[p];
            break;
        }
    if (!first) return cvr__error(ctx, CVR_ERR_FORMAT, "%s: every piece is empty", v->source);
    unsigned char *pcov = calloc(v->npts ? v->npts : 1, 1), *ccov = calloc(v->ncells ? v->ncells : 1, 1);
    if (!pcov || !ccov) {
        free(pcov);
        free(ccov);
        return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", v->source);
    }
    /* the array lists, shaped by the first piece */
    v->points = first->points;
    v->points.v = NULL;
    v->points.ntuples = v->npts;
    for (int as = 0; as < 2 && st == CVR_OK; as++) {
        int n = as ? first->ncarrays : first->narrays;
        for (int k = 0; k < n && st == CVR_OK; k++) {
            cvr__vtk_array *a = cvr__vtk_add_array_at(ctx, v, as ? CVR_VTK_CELL_DATA : CVR_VTK_POINT_DATA);
            if (!a) {
                st = CVR_ERR_NOMEM;
                break;
            }
            *a = as ? first->carrays[k] : first->arrays[k];
            a->v = NULL;
            a->ntuples = as ? v->ncells : v->npts;
            st = cvr__vtk_alloc_values(ctx, v, a);
        }
    }
    if (st == CVR_OK) st = cvr__vtk_alloc_values(ctx, v, &v->points);
    for (int p = 0; p < nparts && st == CVR_OK; p++) {
        const cvr_vtk *q = parts[p];
        if (!q) continue;
        int off[3];
        for (int ax = 0; ax < 3 && st == CVR_OK; ax++) {
            off[ax] = q->ext[2 * ax] - v->ext[2 * ax];
            if (q->ext[2 * ax] < v->ext[2 * ax] || q->ext[2 * ax + 1] > v->ext[2 * ax + 1])
                st = cvr__error(ctx, CVR_ERR_MISMATCH, "%s: piece %d: extent %d %d %d %d %d %d is not inside the whole extent %d %d %d %d %d %d",
                                v->source, p, q->ext[0], q->ext[1], q->ext[2], q->ext[3], q->ext[4], q->ext[5], v->ext[0],
                                v->ext[1], v->ext[2], v->ext[3], v->ext[4], v->ext[5]);
        }
        /* a piece read from its own file (a .pvts) is named by it */
        char pname[600] = "";
        if (strcmp(q->source, v->source)) snprintf(pname, sizeof pname, " (%.500s)", q->source);
        for (int as = 0; as < 2 && st == CVR_OK; as++) {
            int n = as ? q->ncarrays : q->narrays, n0 = as ? first->ncarrays : first->narrays;
            const cvr__vtk_array *qa = as ? q->carrays : q->arrays, *fa = as ? first->carrays : first->arrays;
            /* an array one piece has and the other lacks, by name */
            for (int side = 0; side < 2 && st == CVR_OK && n != n0; side++) {
                const cvr__vtk_array *la = side ? fa : qa, *lb = side ? qa : fa;
                for (int k = 0; k < (side ? n0 : n) && st == CVR_OK; k++) {
                    int found = 0;
                    for (int m = 0; m < (side ? n : n0) && !found; m++) found = !strcmp(la[k].name, lb[m].name);
                    if (!found)
                        st = cvr__error(ctx, CVR_ERR_MISMATCH, "%s: piece %d%s %s %s array '%s' (%d %s arrays; the first piece %d)",
                                        v->source, p, pname, side ? "lacks the first piece's" : "has a", as ? "cell" : "point",
                                        la[k].name, n, as ? "cell" : "point", n0);
                }
            }
            if (st == CVR_OK && n != n0) /* the same names, one of them twice */
                st = cvr__error(ctx, CVR_ERR_MISMATCH, "%s: piece %d%s has %d %s arrays, the first piece %d", v->source, p, pname, n,
                                as ? "cell" : "point", n0);
            for (int k = 0; k < n && st == CVR_OK; k++) {
                const cvr__vtk_array *a = &qa[k], *b = &fa[k];
                if (strcmp(a->name, b->name) || a->ncomp != b->ncomp || a->type != b->type)
                    st = cvr__error(ctx, CVR_ERR_MISMATCH, "%s: piece %d%s: %s array %d is '%s' (%s, %d component(s)), the first piece's '%s' (%s, %d)",
                                    v->source, p, pname, as ? "cell" : "point", k, a->name, cvr_vtk_type_name(a->type), a->ncomp, b->name,
                                    cvr_vtk_type_name(b->type), b->ncomp);
            }
        }
        if (st != CVR_OK) break;
        /* points: (i, j, k) of the piece is point off + (i, j, k) of the whole */
        const size_t ni = (size_t)v->dims[0], nj = (size_t)v->dims[1];
        for (int k = 0; k < q->dims[2]; k++)
            for (int j = 0; j < q->dims[1]; j++)
                for (int i = 0; i < q->dims[0]; i++) {
                    size_t src = (size_t)i + (size_t)q->dims[0] * ((size_t)j + (size_t)q->dims[1] * (size_t)k);
                    size_t dst = (size_t)(i + off[0]) + ni * ((size_t)(j + off[1]) + nj * (size_t)(k + off[2]));
                    memcpy(v->points.v + 3 * dst, q->points.v + 3 * src, 3 * sizeof(double));
                    for (int a = 0; a < q->narrays; a++) {
                        size_t c = (size_t)q->arrays[a].ncomp;
                        memcpy(v->arrays[a].v + c * dst, q->arrays[a].v + c * src, c * sizeof(double));
                    }
                    pcov[dst] = 1;
                }
        const size_t ci = ni - 1, cj = nj - 1;
        for (int k = 0; k + 1 < q->dims[2]; k++)
            for (int j = 0; j + 1 < q->dims[1]; j++)
                for (int i = 0; i + 1 < q->dims[0]; i++) {
                    size_t src = (size_t)i + (size_t)(q->dims[0] - 1) * ((size_t)j + (size_t)(q->dims[1] - 1) * (size_t)k);
                    size_t dst = (size_t)(i + off[0]) + ci * ((size_t)(j + off[1]) + cj * (size_t)(k + off[2]));
                    for (int a = 0; a < q->ncarrays; a++) {
                        size_t c = (size_t)q->carrays[a].ncomp;
                        memcpy(v->carrays[a].v + c * dst, q->carrays[a].v + c * src, c * sizeof(double));
                    }
                    ccov[dst] = 1;
                }
    }
    for (size_t p = 0; st == CVR_OK && p < v->npts; p++)
        if (!pcov[p]) {
            size_t ni = (size_t)v->dims[0], nj = (size_t)v->dims[1];
            st = cvr__error(ctx, CVR_ERR_MISMATCH, "%s: the pieces do not cover the whole extent: point (%d, %d, %d) is in none",
                            v->source, v->ext[0] + (int)(p % ni), v->ext[2] + (int)(p / ni % nj), v->ext[4] + (int)(p / (ni * nj)));
        }
    for (size_t c = 0; st == CVR_OK && c < v->ncells; c++)
        if (!ccov[c]) {
            size_t ci = (size_t)v->dims[0] - 1, cj = (size_t)v->dims[1] - 1;
            st = cvr__error(ctx, CVR_ERR_MISMATCH, "%s: the pieces do not cover the whole extent: cell (%d, %d, %d) is in none",
                            v->source, v->ext[0] + (int)(c % ci), v->ext[2] + (int)(c / ci % cj), v->ext[4] + (int)(c / (ci * cj)));
        }
    free(pcov);
    free(ccov);
    return st;
}

/* A piece's own extent in a scratch cvr_vtk: 1 or more points per axis (a piece may be one
 * layer thick); 0 when the piece is empty. */
static int piece_extent(cvr_vtk *q, const int e[6])
{
    size_t n = 1;
    for (int a = 0; a < 3; a++) {
        long long d = (long long)e[2 * a + 1] - e[2 * a] + 1;
        if (d < 1) return 0;
        q->dims[a] = (int)d;
        n *= (size_t)d;
    }
    memcpy(q->ext, e, sizeof q->ext);
    q->npts = n;
    q->ncells = (size_t)(q->dims[0] > 1 ? q->dims[0] - 1 : 0) * (size_t)(q->dims[1] > 1 ? q->dims[1] - 1 : 0) *
                (size_t)(q->dims[2] > 1 ? q->dims[2] - 1 : 0);
    return 1;
}

static cvr_status merge_pieces(xstate *x, const unsigned char *app, size_t app_len, size_t app_off)
{
    cvr_vtk *v = x->v;
    int whole[6];
    if (x->has_whole) memcpy(whole, x->whole, sizeof whole);
    else {
        for (int p = 0; p < x->pieces; p++)
            for (int a = 0; a < 3; a++) {
                if (!p || x->piece[p][2 * a] < whole[2 * a]) whole[2 * a] = x->piece[p][2 * a];
                if (!p || x->piece[p][2 * a + 1] > whole[2 * a + 1]) whole[2 * a + 1] = x->piece[p][2 * a + 1];
            }
    }
    /* each piece's extent against the whole one first: nothing is decoded for a bad file */
    size_t sum = 0;
    for (int p = 0; p < x->pieces; p++) {
        size_t n = 1;
        int empty = 0;
        for (int a = 0; a < 3; a++) {
            long long d = (long long)x->piece[p][2 * a + 1] - x->piece[p][2 * a] + 1;
            if (d < 1) empty = 1;
            else if (x->piece[p][2 * a] < whole[2 * a] || x->piece[p][2 * a + 1] > whole[2 * a + 1])
                return cvr__error(x->ctx, CVR_ERR_MISMATCH, "%s: line %lu: Piece Extent %d %d %d %d %d %d is not inside the whole extent %d %d %d %d %d %d",
                                  v->source, x->piece_line[p], x->piece[p][0], x->piece[p][1], x->piece[p][2], x->piece[p][3],
                                  x->piece[p][4], x->piece[p][5], whole[0], whole[1], whole[2], whole[3], whole[4], whole[5]);
            else n *= (size_t)d;
        }
        if (!empty) sum += n;
        if (sum > 8 * (size_t)CVR_GRID_MAX_POINTS)
            return cvr__error(x->ctx, CVR_ERR_DIMS, "%s: the pieces hold more than %zu points together", v->source,
                              8 * (size_t)CVR_GRID_MAX_POINTS);
    }
    /* 2..MAX_PIECES here (the caller merges only several pieces); said again for the compiler,
     * whose range for an int cast to size_t otherwise includes the negative values */
    if (x->pieces < 2 || x->pieces > MAX_PIECES)
        return cvr__error(x->ctx, CVR_ERR_STATE, "%s: %d pieces to merge", v->source, x->pieces);
    cvr_vtk **parts = calloc((size_t)(unsigned)x->pieces, sizeof *parts);
    if (!parts) return cvr__error(x->ctx, CVR_ERR_NOMEM, "%s: out of memory", v->source);
    cvr_status st = CVR_OK;
    for (int p = 0; p < x->pieces && st == CVR_OK; p++) {
        cvr_vtk *q = calloc(1, sizeof *q);
        if (!q) {
            st = cvr__error(x->ctx, CVR_ERR_NOMEM, "%s: out of memory", v->source);
            break;
        }
        memcpy(q->source, v->source, sizeof q->source);
        if (!piece_extent(q, x->piece[p])) {
            free(q);
            continue;
        }
        parts[p] = q;
        st = decode_piece(x, app, app_len, app_off, p, q);
    }
    char where[64];
    snprintf(where, sizeof where, "line %lu: WholeExtent", x->piece_line[0]);
    if (st == CVR_OK) st = cvr__vtk_merge_into(x->ctx, v, parts, x->pieces, whole, where);
    for (int p = 0; p < x->pieces; p++) cvr_vtk_destroy(parts[p]);
    free(parts);
    return st;
}

/* X7: the .pvts's pieces into v->pvts (the Sources move there), each extent checked against the
 * whole one and the pieces' points together bounded, as merge_pieces does; nothing is loaded. */
static cvr_status list_pvts(xstate *x)
{
    cvr_vtk *v = x->v;
    int whole[6];
    if (x->has_whole) memcpy(whole, x->whole, sizeof whole);
    else
        for (int p = 0; p < x->pieces; p++)
            for (int a = 0; a < 3; a++) {
                if (!p || x->piece[p][2 * a] < whole[2 * a]) whole[2 * a] = x->piece[p][2 * a];
                if (!p || x->piece[p][2 * a + 1] > whole[2 * a + 1]) whole[2 * a + 1] = x->piece[p][2 * a + 1];
            }
    size_t sum = 0;
    for (int p = 0; p < x->pieces; p++) {
        size_t n = 1;
        int empty = 0;
        for (int a = 0; a < 3; a++) {
            long long d = (long long)x->piece[p][2 * a + 1] - x->piece[p][2 * a] + 1;
            if (d < 1) empty = 1;
            else if (x->piece[p][2 * a] < whole[2 * a] || x->piece[p][2 * a + 1] > whole[2 * a + 1])
                return cvr__error(x->ctx, CVR_ERR_MISMATCH, "%s: line %lu: Piece Extent %d %d %d %d %d %d ('%s') is not inside the whole extent %d %d %d %d %d %d",
                                  v->source, x->piece_line[p], x->piece[p][0], x->piece[p][1], x->piece[p][2], x->piece[p][3],
                                  x->piece[p][4], x->piece[p][5], x->piece_src[p], whole[0], whole[1], whole[2], whole[3],
                                  whole[4], whole[5]);
            else n *= (size_t)d;
        }
        if (!empty) sum += n;
        if (sum > 8 * (size_t)CVR_GRID_MAX_POINTS)
            return cvr__error(x->ctx, CVR_ERR_DIMS, "%s: the pieces hold more than %zu points together", v->source,
                              8 * (size_t)CVR_GRID_MAX_POINTS);
    }
    if (x->pieces < 1 || x->pieces > MAX_PIECES)
        return cvr__error(x->ctx, CVR_ERR_STATE, "%s: %d pieces to list", v->source, x->pieces);
    cvr__vtk_pvts *l = calloc(1, sizeof *l);
    if (l) {
        l->ext = calloc((size_t)(unsigned)x->pieces, sizeof *l->ext);
        l->src = calloc((size_t)(unsigned)x->pieces, sizeof *l->src);
        l->line = calloc((size_t)(unsigned)x->pieces, sizeof *l->line);
    }
    if (!l || !l->ext || !l->src || !l->line) {
        cvr__vtk_pvts_free(l);
        return cvr__error(x->ctx, CVR_ERR_NOMEM, "%s: out of memory", v->source);
    }
    memcpy(l->whole, whole, sizeof whole);
    l->npieces = x->pieces;
    for (int p = 0; p < x->pieces; p++) {
        memcpy(l->ext[p], x->piece[p], sizeof l->ext[p]);
        l->src[p] = x->piece_src[p];
        x->piece_src[p] = NULL;
        l->line[p] = x->piece_line[p];
    }
    v->pvts = l;
    return CVR_OK;
}

static const unsigned char *find_str(const unsigned char *s, size_t n, const char *pat)
{
    size_t m = strlen(pat);
    for (size_t i = 0; i + m <= n; i++)
        if (s[i] == (unsigned char)pat[0] && !memcmp(s + i, pat, m)) return s + i;
    return NULL;
}

cvr_status cvr__vtk_xml_parse(cvr_ctx *ctx, cvr_vtk *v, const unsigned char *data, size_t len)
{
    xstate x;
    memset(&x, 0, sizeof x);
    x.ctx = ctx;
    x.v = v;
    x.header_size = 4;
    /* X1: the XML part ends with the <AppendedData ...> start tag */
    size_t xml_len = len, app_off = 0;
    const unsigned char *app = NULL;
    const unsigned char *tag = find_str(data, len, "<AppendedData");
    if (tag) {
        const unsigned char *gt = memchr(tag, '>', len - (size_t)(tag - data));
        if (!gt || gt[-1] == '/')
            return cvr__error(ctx, CVR_ERR_FORMAT, "%s: byte %zu: <AppendedData> start tag not closed", v->source,
                              (size_t)(tag - data));
        xml_len = (size_t)(gt - data) + 1;
        size_t i = xml_len;
        while (i < len && (data[i] == ' ' || data[i] == '\n' || data[i] == '\r' || data[i] == '\t')) i++;
        if (i >= len || data[i] != '_')
            return cvr__error(ctx, CVR_ERR_FORMAT, "%s: byte %zu: the appended data does not start with '_'", v->source, i);
        app_off = i + 1;
        app = data + app_off;
    }
    x.parser = XML_ParserCreate(NULL);
    if (!x.parser) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory for the XML parser", v->source);
    XML_SetUserData(x.parser, &x);
    XML_SetElementHandler(x.parser, on_start, on_end);
    XML_SetCharacterDataHandler(x.parser, on_text);
    cvr__c_locale cl; /* X8 (C1 of core/locale_c.c): numbers with '.' whatever the host's LC_NUMERIC */
    cvr__c_locale_enter(&cl);
    static const char closing[] = "</AppendedData></VTKFile>";
    int ok = 1;
    for (size_t done = 0; ok && done < xml_len;) {
        size_t chunk = xml_len - done > (1u << 30) ? (1u << 30) : xml_len - done;
        ok = XML_Parse(x.parser, (const char *)data + done, (int)chunk, 0) == XML_STATUS_OK;
        done += chunk;
    }
    if (ok) ok = XML_Parse(x.parser, tag ? closing : "", tag ? (int)(sizeof closing - 1) : 0, 1) == XML_STATUS_OK;
    if (!ok && x.st == CVR_OK)
        x.st = cvr__error(ctx, CVR_ERR_FORMAT, "%s: line %lu: XML: %s", v->source,
                          (unsigned long)XML_GetCurrentLineNumber(x.parser), XML_ErrorString(XML_GetErrorCode(x.parser)));
    XML_ParserFree(x.parser);
    x.parser = NULL;
    cvr_status st = x.st;
    if (st == CVR_OK && !x.seen_grid)
        st = cvr__error(ctx, CVR_ERR_FORMAT, "%s: no <%s> element", v->source, x.pvts ? "PStructuredGrid" : "StructuredGrid");
    if (st == CVR_OK && x.pieces < 1) st = cvr__error(ctx, CVR_ERR_FORMAT, "%s: no <Piece> element", v->source);
    const size_t app_len = app ? len - app_off : 0;
    v->pieces = x.pieces;
    if (st == CVR_OK && x.pvts) {
        st = list_pvts(&x);
    } else if (st == CVR_OK && x.pieces == 1) {
        char where[64];
        snprintf(where, sizeof where, "line %lu: Piece Extent", x.piece_line[0]);
        st = cvr__vtk_set_extent(ctx, v, x.piece[0], where);
        if (st == CVR_OK) st = decode_piece(&x, app, app_len, app_off, 0, v);
    } else if (st == CVR_OK) {
        st = merge_pieces(&x, app, app_len, app_off);
    }
    for (int k = 0; st == CVR_OK && k < x.narrays; k++) {
        if (x.arrays[k].section != SEC_FIELDDATA || x.arrays[k].skip) continue;
        cvr__vtk_array *fa = cvr__vtk_add_array_at(ctx, v, CVR_VTK_FIELD_DATA);
        st = fa ? decode_array(&x, app, app_len, app_off, &x.arrays[k], fa) : CVR_ERR_NOMEM;
    }
    cvr__c_locale_leave(&cl);
    for (int k = 0; k < x.narrays; k++) free(x.arrays[k].text);
    for (int p = 0; x.piece_src && p < x.pieces; p++) free(x.piece_src[p]);
    free(x.arrays);
    free(x.piece);
    free(x.piece_line);
    free(x.piece_src);
    return st;
}
