/* vtm.c — VTK `.vtm` (vtkMultiBlockDataSet, as vtkXMLMultiBlockDataWriter writes it) into a
 * cvr_multiblock (issue 31): the XML is parsed by expat, each DataSet's file loaded as a grid.
 *   MV1  The root is <VTKFile type="vtkMultiBlockDataSet"> holding one <vtkMultiBlockDataSet>;
 *        anything else is refused with the file and line.
 *   MV2  Blocks: every <DataSet file="..."> in document order; nested <Block> elements (and
 *        <Piece> of a vtkMultiPieceDataSet) are flattened depth first, in document order, up to
 *        64 levels; a DataSet without a file (an empty block, as VTK writes for a NULL block) is
 *        skipped. At most CVR_MULTIBLOCK_MAX_BLOCKS blocks; a .vtm with none is refused.
 *   MV3  A file is read from the .vtm's folder; refused with the .vtm's line: an empty name, an
 *        absolute path, a backslash, a `..` component (leaving the folder), a file that is itself
 *        a .vtm (nesting files), a file that cannot be read (named, with the loader's reason).
 *   MV4  Each file is loaded by cvr_vtk_load with the caller's array (a .vts, .pvts or legacy
 *        structured grid); its source becomes "VTM: block B (FILE)", B 0-based in MV2's order. */
#include "grid_internal.h"
#include "core/ctx_internal.h"
#include "cvr/multiblock.h"
#include "cvr/vtk.h"
#include <expat.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define VTM_MAX_DEPTH 64
#define VTM_MAX_FILE_BYTES ((size_t)64 << 20)

typedef struct vtm_entry {
    char *file;
    unsigned long line;
} vtm_entry;

typedef struct vtm_state {
    XML_Parser parser;
    cvr_ctx *ctx;
    const char *name;
    cvr_status st;
    int depth;      /* element depth, root = 1 */
    int root_ok, in_mb;
    vtm_entry *e;
    int n, cap;
} vtm_state;

static void vfail(vtm_state *s, cvr_status code, const char *what)
{
    if (s->st) return;
    s->st = cvr__error(s->ctx, code, "%s: line %lu: %s", s->name, (unsigned long)XML_GetCurrentLineNumber(s->parser),
                       what);
    XML_StopParser(s->parser, XML_FALSE);
}

static const char *attr(const XML_Char **a, const char *key)
{
    for (int i = 0; a[i]; i += 2)
        if (!strcmp(a[i], key)) return a[i + 1];
    return NULL;
}

static void XMLCALL vtm_start(void *ud, const XML_Char *el, const XML_Char **a)
{
    vtm_state *s = ud;
    if (s->st) return;
    s->depth++;
    if (s->depth > VTM_MAX_DEPTH) {
        vfail(s, CVR_ERR_FORMAT, "blocks nested more than 64 levels deep");
        return;
    }
    if (s->depth == 1) { /* MV1 */
        const char *t = attr(a, "type");
        if (strcmp(el, "VTKFile") || !t || strcmp(t, "vtkMultiBlockDataSet")) {
            char m[200];
            snprintf(m, sizeof m, "not a vtkMultiBlockDataSet file (root <%.40s> of type '%.60s')", el, t ? t : "");
            vfail(s, CVR_ERR_FORMAT, m);
            return;
        }
        s->root_ok = 1;
        return;
    }
    if (s->depth == 2) {
        if (!strcmp(el, "vtkMultiBlockDataSet")) s->in_mb = 1;
        return;
    }
    if (!s->in_mb) return;
    if (!strcmp(el, "DataSet")) { /* MV2 */
        const char *f = attr(a, "file");
        if (!f) return; /* an empty block */
        if (s->n >= CVR_MULTIBLOCK_MAX_BLOCKS) {
            vfail(s, CVR_ERR_LIMIT, "more than 4096 blocks");
            return;
        }
        if (s->n == s->cap) {
            int nc = s->cap ? 2 * s->cap : 8;
            vtm_entry *ne = realloc(s->e, (size_t)nc * sizeof *ne);
            if (!ne) {
                vfail(s, CVR_ERR_NOMEM, "out of memory");
                return;
            }
            s->e = ne, s->cap = nc;
        }
        size_t len = strlen(f);
        char *copy = malloc(len + 1);
        if (!copy) {
            vfail(s, CVR_ERR_NOMEM, "out of memory");
            return;
        }
        memcpy(copy, f, len + 1);
        s->e[s->n].file = copy;
        s->e[s->n].line = (unsigned long)XML_GetCurrentLineNumber(s->parser);
        s->n++;
    }
}

static void XMLCALL vtm_end(void *ud, const XML_Char *el)
{
    vtm_state *s = ud;
    (void)el;
    if (s->depth == 2) s->in_mb = 0;
    s->depth--;
}

/* MV3: why the name may not be read from the folder, or NULL */
static const char *bad_name(const char *f)
{
    if (!f[0]) return "is empty";
    if (f[0] == '/') return "is absolute";
    if (strchr(f, '\\')) return "holds a backslash";
    for (const char *p = f; *p;) {
        const char *q = strchr(p, '/');
        size_t n = q ? (size_t)(q - p) : strlen(p);
        if (n == 2 && p[0] == '.' && p[1] == '.') return "leaves the .vtm's folder ('..')";
        if (!q) break;
        p = q + 1;
    }
    return NULL;
}

int cvr_vtm_detect(const void *head, size_t len)
{
    const char *h = head;
    if (!h) return 0;
    size_t n = len < 1024 ? len : 1024;
    const char *tag = "vtkMultiBlockDataSet";
    size_t tl = strlen(tag);
    int xml = 0;
    for (size_t i = 0; i + 8 <= n; i++)
        if (!memcmp(h + i, "<VTKFile", 8)) {
            xml = 1;
            break;
        }
    if (!xml) return 0;
    for (size_t i = 0; i + tl <= n; i++)
        if (!memcmp(h + i, tag, tl)) return 1;
    return 0;
}

cvr_status cvr_multiblock_load_vtm(cvr_ctx *ctx, const char *path, const char *array, cvr_multiblock **out)
{
    if (!out) return cvr__error(ctx, CVR_ERR_ARG, "cvr_multiblock_load_vtm: out is NULL");
    *out = NULL;
    if (!path) return cvr__error(ctx, CVR_ERR_ARG, "cvr_multiblock_load_vtm: path is NULL");
    unsigned char *data = NULL;
    size_t len = 0;
    cvr_status st = cvr__read_file(ctx, path, VTM_MAX_FILE_BYTES, "a .vtm file", &data, &len);
    if (st) return st;
    vtm_state s;
    memset(&s, 0, sizeof s);
    s.ctx = ctx, s.name = path;
    s.parser = XML_ParserCreate(NULL);
    if (!s.parser) {
        free(data);
        return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory for the XML parser", path);
    }
    XML_SetUserData(s.parser, &s);
    XML_SetElementHandler(s.parser, vtm_start, vtm_end);
    if (len > (size_t)0x7fffffff) {
        s.st = cvr__error(ctx, CVR_ERR_LIMIT, "%s: too large for a .vtm", path);
    } else if (XML_Parse(s.parser, (const char *)data, (int)len, XML_TRUE) == XML_STATUS_ERROR && !s.st) {
        s.st = cvr__error(ctx, CVR_ERR_FORMAT, "%s: line %lu: %s", path,
                          (unsigned long)XML_GetCurrentLineNumber(s.parser), XML_ErrorString(XML_GetErrorCode(s.parser)));
    }
    XML_ParserFree(s.parser);
    free(data);
    st = s.st;
    if (!st && !s.root_ok) st = cvr__error(ctx, CVR_ERR_FORMAT, "%s: not a vtkMultiBlockDataSet file", path);
    if (!st && s.n == 0) st = cvr__error(ctx, CVR_ERR_FORMAT, "%s: the multi-block data set lists no DataSet file", path);
    cvr_multiblock *mb = NULL;
    if (!st) st = cvr_multiblock_create(ctx, &mb);
    /* the folder: path up to its last '/' */
    const char *slash = strrchr(path, '/');
    size_t dirlen = slash ? (size_t)(slash - path) + 1 : 0;
    for (int b = 0; b < s.n && !st; b++) {
        const char *f = s.e[b].file, *why = bad_name(f);
        if (why) {
            st = cvr__error(ctx, CVR_ERR_FORMAT, "%s: line %lu: block %d file '%s' %s: refused", path, s.e[b].line, b, f,
                            why);
            break;
        }
        size_t fl = strlen(f);
        char *full = malloc(dirlen + fl + 1);
        if (!full) {
            st = cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", path);
            break;
        }
        memcpy(full, path, dirlen);
        memcpy(full + dirlen, f, fl + 1);
        unsigned char head[1024];
        size_t hn = 0;
        FILE *fp = fopen(full, "rb");
        if (fp) {
            hn = fread(head, 1, sizeof head, fp);
            fclose(fp);
        }
        cvr_grid *g = NULL;
        if (fp && cvr_vtm_detect(head, hn)) {
            st = cvr__error(ctx, CVR_ERR_UNSUPPORTED, "%s: line %lu: block %d file '%s' is itself a .vtm: nested "
                            "multi-block files are not read", path, s.e[b].line, b, f);
        } else if ((st = cvr_vtk_load(ctx, full, array, &g)) != CVR_OK) {
            char msg[CVR__MSG_MAX];
            snprintf(msg, sizeof msg, "%s", cvr_ctx_errmsg(ctx));
            st = cvr__error(ctx, st, "%s: line %lu: block %d '%s' cannot be read: %s", path, s.e[b].line, b, f, msg);
        }
        free(full);
        if (st) break;
        char src[CVR__GRID_SOURCE_MAX];
        snprintf(src, sizeof src, "%.250s: block %d (%.200s)", path, b, f);
        cvr_grid_set_source(g, src);
        st = cvr_multiblock_add(ctx, mb, g);
    }
    for (int b = 0; b < s.n; b++) free(s.e[b].file);
    free(s.e);
    if (st) {
        cvr_multiblock_destroy(mb);
        return st;
    }
    *out = mb;
    return CVR_OK;
}
