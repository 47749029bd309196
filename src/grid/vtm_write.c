/* vtm_write.c — writing a cvr_multiblock: a VTK `.vtm` (vtkMultiBlockDataSet) with one `.vts` per block
 * (cvr_vtm_write, cvr/multiblock.h; issue 31), laid out as ParaView's vtkXMLMultiBlockDataWriter
 * lays it out, so that ParaView, VTK and cvr's own reader (src/grid/vtm.c) read it back.
 *   VW1  The pieces go to a folder beside the .vtm named after it without its ".vtm" (any other
 *        name: the whole name, then "_data" — cvr_vtm_pieces_folder): out.vtm -> out/, each block
 *        B (0-based) as out/out_B.vts, written by cvr_vts_write with the options given (one set
 *        for every block, or one per block). The folder is made (mode 0777 less the umask) when
 *        it is not there; a folder that exists is used (its other files are left alone).
 *   VW2  The .vtm names each piece relative to its own folder ("out/out_0.vts": MV3 of vtm.c
 *        reads it back), one <DataSet index="B" name="Block B" file="..."/> per block, in block
 *        order, XML-escaped (W3 of vtk_write.c). It is written last, through the safe writer
 *        (src/core/file_write.c), so a .vtm is never left naming pieces that failed.
 *   VW3  Refused (CVR_ERR_ARG): no blocks, a name whose pieces' folder would be empty, "." or
 *        "..", or a name holding a backslash (MV3 refuses it when read back). A piece that fails
 *        is named: "block B of N (out/out_B.vts): ...".
 *   VW4  cvr_multiblock_write_plot3d: every block, in block order, as one PLOT3D multi-grid
 *        file by cvr_plot3d_write (src/grid/plot3d.c), so block B is what `--block B` reads back
 *        (the same bits at real size 8; rounded once to float32 at 4). */
#define _POSIX_C_SOURCE 200809L
#include "grid_internal.h"
#include "core/ctx_internal.h"
#include "core/file_write.h"
#include "cvr/multiblock.h"
#include "cvr/vtk.h"
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

typedef struct sbuf {
    char *p;
    size_t n, cap;
    int oom;
} sbuf;

static void put(sbuf *b, const char *s)
{
    size_t n = strlen(s);
    if (b->oom) return;
    if (b->n + n + 1 > b->cap) {
        size_t nc = b->cap ? b->cap : 1024;
        while (nc < b->n + n + 1) nc *= 2;
        char *np = realloc(b->p, nc);
        if (!np) {
            b->oom = 1;
            return;
        }
        b->p = np, b->cap = nc;
    }
    memcpy(b->p + b->n, s, n + 1);
    b->n += n;
}

static void put_escaped(sbuf *b, const char *s) /* VW2: W3's escapes */
{
    char one[2] = {0, 0};
    for (; *s; s++) {
        switch (*s) {
        case '&': put(b, "&amp;"); break;
        case '<': put(b, "&lt;"); break;
        case '>': put(b, "&gt;"); break;
        case '"': put(b, "&quot;"); break;
        case '\'': put(b, "&apos;"); break;
        default: one[0] = *s, put(b, one);
        }
    }
}

cvr_status cvr_vtm_pieces_folder(const char *path, char *out, size_t cap)
{
    if (!path || !out || cap == 0) return CVR_ERR_ARG;
    out[0] = '\0';
    const char *slash = strrchr(path, '/');
    const char *base = slash ? slash + 1 : path;
    size_t bl = strlen(base);
    int vtm = bl >= 4 && !strcmp(base + bl - 4, ".vtm");
    size_t stem = vtm ? bl - 4 : bl;
    const char *suffix = vtm ? "" : "_data";
    if (stem == 0 || (stem == 1 && base[0] == '.') || (stem == 2 && base[0] == '.' && base[1] == '.') ||
        memchr(base, '\\', stem))
        return CVR_ERR_ARG; /* VW3 */
    int n = snprintf(out, cap, "%.*s%s", (int)stem, base, suffix);
    if (n < 0 || (size_t)n >= cap) {
        out[0] = '\0';
        return CVR_ERR_LIMIT;
    }
    return CVR_OK;
}

cvr_status cvr_vtm_write(cvr_ctx *ctx, const char *path, const cvr_multiblock *mb, const cvr_vts_write_opts *opts,
                         int nopts)
{
    if (!path || !mb) return cvr__error(ctx, CVR_ERR_ARG, "cvr_vtm_write: NULL path or multi-block grid");
    const int nb = cvr_multiblock_num_blocks(mb);
    if (nb < 1) return cvr__error(ctx, CVR_ERR_ARG, "%s: the multi-block grid has no blocks", path);
    if (nopts != 0 && nopts != 1 && nopts != nb)
        return cvr__error(ctx, CVR_ERR_ARG, "%s: %d sets of piece options for %d blocks (give 0, 1 or %d)", path, nopts,
                          nb, nb);
    if (nopts > 0 && !opts) return cvr__error(ctx, CVR_ERR_ARG, "%s: NULL piece options", path);
    char folder[512];
    cvr_status st = cvr_vtm_pieces_folder(path, folder, sizeof folder);
    if (st == CVR_ERR_LIMIT) return cvr__error(ctx, CVR_ERR_LIMIT, "%s: the name is too long", path);
    if (st)
        return cvr__error(ctx, CVR_ERR_ARG, "%s: no folder for the pieces can be named after this file (an empty name, "
                          "'.', '..' or a backslash)", path);
    /* VW1: DIR/FOLDER, DIR being the .vtm's own folder */
    const char *slash = strrchr(path, '/');
    size_t dirlen = slash ? (size_t)(slash - path) + 1 : 0;
    size_t fl = strlen(folder);
    /* the longest piece path: DIR FOLDER / STEM _4095 .vts */
    size_t cap = dirlen + 2 * fl + 32;
    char *dir = malloc(dirlen + fl + 1), *piece = malloc(cap);
    if (!dir || !piece) {
        free(dir);
        free(piece);
        return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", path);
    }
    memcpy(dir, path, dirlen);
    memcpy(dir + dirlen, folder, fl + 1);
    struct stat sb;
    if (mkdir(dir, 0777) != 0) {
        int e = errno;
        if (e != EEXIST || stat(dir, &sb) != 0 || !S_ISDIR(sb.st_mode)) {
            st = cvr__error(ctx, CVR_ERR_IO, "%s: cannot make the folder for its pieces %s: %s", path, dir,
                            e == EEXIST ? "a file of that name is there" : strerror(e));
            free(dir);
            free(piece);
            return st;
        }
    }
    sbuf x = {0};
    put(&x, "<?xml version=\"1.0\"?>\n<VTKFile type=\"vtkMultiBlockDataSet\" version=\"1.0\" "
            "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <vtkMultiBlockDataSet>\n");
    for (int b = 0; b < nb && st == CVR_OK; b++) {
        /* the piece's name relative to the .vtm (VW2) */
        char line[96]; /* two ints of up to 11 characters and 42 others */
        snprintf(piece, cap, "%.*s%s/%s_%d.vts", (int)dirlen, path, folder, folder, b);
        const char *rel = piece + dirlen;
        const cvr_vts_write_opts *o = nopts == 0 ? NULL : nopts == 1 ? opts : &opts[b];
        st = cvr_vts_write(ctx, piece, cvr_multiblock_block(mb, b), o);
        if (st) {
            char msg[CVR__MSG_MAX];
            snprintf(msg, sizeof msg, "%s", cvr_ctx_errmsg(ctx));
            st = cvr__error(ctx, st, "%s: block %d of %d (%s): %s", path, b, nb, rel, msg);
            break;
        }
        snprintf(line, sizeof line, "    <DataSet index=\"%d\" name=\"Block %d\" file=\"", b, b);
        put(&x, line);
        put_escaped(&x, rel);
        put(&x, "\"/>\n");
    }
    put(&x, "  </vtkMultiBlockDataSet>\n</VTKFile>\n");
    if (st == CVR_OK && x.oom) st = cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", path);
    if (st == CVR_OK) st = cvr__write_file(ctx, path, x.p, x.n);
    free(x.p);
    free(dir);
    free(piece);
    return st;
}

cvr_status cvr_multiblock_write_plot3d(cvr_ctx *ctx, const char *xyz_path, const char *q_path,
                                       const cvr_multiblock *mb, const cvr_plot3d_layout *layout)
{
    if (!xyz_path || !mb || !layout)
        return cvr__error(ctx, CVR_ERR_ARG, "cvr_multiblock_write_plot3d: NULL argument");
    const int nb = cvr_multiblock_num_blocks(mb);
    if (nb < 1) return cvr__error(ctx, CVR_ERR_ARG, "%s: the multi-block grid has no blocks", xyz_path);
    for (int b = 0; q_path && b < nb; b++)
        if (!cvr_grid_has_q(cvr_multiblock_block(mb, b)))
            return cvr__error(ctx, CVR_ERR_STATE, "%s: block %d of %d has no Q data", q_path, b, nb);
    const cvr_grid **gs = malloc((size_t)nb * sizeof *gs);
    if (!gs) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", xyz_path);
    for (int b = 0; b < nb; b++) gs[b] = cvr_multiblock_block(mb, b);
    cvr_plot3d_layout l = *layout;
    l.multi_grid = 1; /* VW4 */
    cvr_status st = cvr_plot3d_write(ctx, xyz_path, q_path, gs, nb, &l);
    free(gs);
    return st;
}
