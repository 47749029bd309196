/* info_multiblock.c — `cvr info` on a multi-block input (issue 31): a PLOT3D multi-grid file
 * without --block, or a .vtm. Prints the union (blocks, points, cells, bounds, scalar range),
 * each block (dimensions, cells, bounds, IBLANK counts, blanked cells, scalar range), the
 * point-matched interfaces found (MB2-MB4 of src/grid/multiblock.c: block a face F <-> block b
 * face G, matched points, full or partial) and the pairs of blocks whose bounding boxes overlap
 * with a volume (I2: every extent of the intersection > 1e-9 of the union's diagonal; blocks that
 * only abut share a plane and are not listed). Text, or --json with the same fields. */
#include "cli_multiblock.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct bstat {
    size_t blanked, ib0, ibneg, ibother; /* blanked cells; IBLANK 0, < 0, > 1 points */
    int has_ib;
} bstat;

static void block_stats(const cvr_grid *g, bstat *s)
{
    memset(s, 0, sizeof *s);
    size_t nc = cvr_grid_num_cells(g), np = cvr_grid_num_points(g);
    for (size_t c = 0; c < nc; c++) s->blanked += (size_t)cvr_grid_cell_blanked(g, c);
    const int32_t *ib = cvr_grid_iblank(g);
    s->has_ib = ib != NULL;
    for (size_t p = 0; ib && p < np; p++) {
        if (ib[p] == 0) s->ib0++;
        else if (ib[p] < 0) s->ibneg++;
        else if (ib[p] != 1) s->ibother++;
    }
}

/* I2 */
static int boxes_overlap(const cvr_grid *a, const cvr_grid *b, double tol)
{
    double la[3], ha[3], lb[3], hb[3];
    cvr_grid_bounds(a, la, ha);
    cvr_grid_bounds(b, lb, hb);
    for (int k = 0; k < 3; k++)
        if (!(fmin(ha[k], hb[k]) - fmax(la[k], lb[k]) > tol)) return 0;
    return 1;
}

static void json_str(const char *s)
{
    putchar('"');
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') printf("\\%c", c);
        else if (c < 0x20) printf("\\u%04x", c);
        else putchar(c);
    }
    putchar('"');
}

int cli_info_multiblock(cvr_ctx *ctx, const char *src, cvr_multiblock *mb, const cvr_plot3d_layout *xl,
                        const cvr_plot3d_layout *ql, int json)
{
    if (cvr_multiblock_find_interfaces(ctx, mb)) {
        cli_error("info", "%s", cvr_ctx_errmsg(ctx));
        return 2;
    }
    int nb = cvr_multiblock_num_blocks(mb);
    size_t npts = 0, ncells = cvr_multiblock_num_cells(mb), nif = cvr_multiblock_num_interfaces(mb);
    for (int b = 0; b < nb; b++) npts += cvr_grid_num_points(cvr_multiblock_block(mb, b));
    double lo[3], hi[3], smin, smax, d2 = 0.0;
    cvr_multiblock_bounds(mb, lo, hi);
    cvr_multiblock_scalar_range(mb, &smin, &smax);
    for (int k = 0; k < 3; k++) d2 += (hi[k] - lo[k]) * (hi[k] - lo[k]);
    double tol = 1e-9 * sqrt(d2);
    const char *sname = cvr_grid_scalar_name(cvr_multiblock_block(mb, 0));
    if (json) {
        printf("{\n  \"source\": ");
        json_str(src);
        printf(",\n  \"format\": \"%s\",\n", xl ? "PLOT3D multi-grid" : "VTK XML MultiBlockDataSet (.vtm)");
        if (xl)
            printf("  \"layout\": {\"xyz\": {\"big_endian\": %s, \"real_size\": %d, \"record_markers\": %s, "
                   "\"iblank\": %s, \"ngrids\": %d}%s",
                   xl->big_endian ? "true" : "false", xl->real_size, xl->record_markers ? "true" : "false",
                   xl->iblank ? "true" : "false", xl->ngrids, ql ? ", \"q\": " : "},\n");
        if (xl && ql)
            printf("{\"big_endian\": %s, \"real_size\": %d, \"record_markers\": %s, \"trailing_bytes\": %zu}},\n",
                   ql->big_endian ? "true" : "false", ql->real_size, ql->record_markers ? "true" : "false",
                   ql->file_bytes - ql->data_bytes);
        printf("  \"blocks\": %d,\n  \"points\": %zu,\n  \"cells\": %zu,\n", nb, npts, ncells);
        printf("  \"bounds\": {\"min\": [%.17g, %.17g, %.17g], \"max\": [%.17g, %.17g, %.17g]},\n", lo[0], lo[1],
               lo[2], hi[0], hi[1], hi[2]);
        printf("  \"scalar\": {\"name\": ");
        json_str(sname);
        printf(", \"min\": %.17g, \"max\": %.17g},\n  \"block_list\": [", smin, smax);
        for (int b = 0; b < nb; b++) {
            const cvr_grid *g = cvr_multiblock_block(mb, b);
            int ni, nj, nk;
            cvr_grid_dims(g, &ni, &nj, &nk);
            double bl[3], bh[3], a, z;
            cvr_grid_bounds(g, bl, bh);
            cvr_grid_scalar_range(g, &a, &z);
            bstat s;
            block_stats(g, &s);
            printf("%s\n    {\"block\": %d, \"source\": ", b ? "," : "", b);
            json_str(cvr_grid_source(g));
            printf(", \"dimensions\": [%d, %d, %d], \"cells\": %zu, \"bounds\": {\"min\": [%.17g, %.17g, %.17g], "
                   "\"max\": [%.17g, %.17g, %.17g]}, \"iblank\": ",
                   ni, nj, nk, cvr_grid_num_cells(g), bl[0], bl[1], bl[2], bh[0], bh[1], bh[2]);
            if (s.has_ib) printf("{\"zero\": %zu, \"negative\": %zu, \"other\": %zu}", s.ib0, s.ibneg, s.ibother);
            else printf("null");
            printf(", \"blanked_cells\": %zu, \"scalar\": {\"min\": %.17g, \"max\": %.17g}}", s.blanked, a, z);
        }
        printf("\n  ],\n  \"interfaces\": [");
        for (size_t i = 0; i < nif; i++) {
            cvr_mb_interface it;
            cvr_multiblock_interface(mb, i, &it);
            printf("%s\n    {\"block_a\": %d, \"face_a\": \"%s\", \"block_b\": %d, \"face_b\": \"%s\", "
                   "\"orientation\": %d, \"points\": %zu, \"matched\": %zu, \"full\": %s}",
                   i ? "," : "", it.block_a, cvr_mb_face_name(it.face_a), it.block_b, cvr_mb_face_name(it.face_b),
                   it.orientation, it.points, it.matched, it.matched == it.points ? "true" : "false");
        }
        printf("%s],\n  \"overlapping_boxes\": [", nif ? "\n  " : "");
        int first = 1;
        for (int a = 0; a < nb; a++)
            for (int b = a + 1; b < nb; b++)
                if (boxes_overlap(cvr_multiblock_block(mb, a), cvr_multiblock_block(mb, b), tol)) {
                    printf("%s[%d, %d]", first ? "" : ", ", a, b);
                    first = 0;
                }
        printf("]\n}\n");
        return 0;
    }
    printf("source: %s\n", src);
    if (xl) {
        printf("layout: %s, %s, float%d, %s; %d grid(s), all blocks\n", xl->big_endian ? "big-endian" : "little-endian",
               xl->record_markers ? "record markers" : "no record markers", xl->real_size * 8,
               xl->iblank ? "IBLANK" : "no IBLANK", xl->ngrids);
        if (ql)
            printf("q layout: %s, %s, float%d; %zu trailing bytes\n", ql->big_endian ? "big-endian" : "little-endian",
                   ql->record_markers ? "record markers" : "no record markers", ql->real_size * 8,
                   ql->file_bytes - ql->data_bytes);
    } else {
        printf("format: VTK XML MultiBlockDataSet (.vtm)\n");
    }
    printf("blocks: %d\npoints: %zu\ncells: %zu\n", nb, npts, ncells);
    printf("bounds: x %.5g .. %.5g, y %.5g .. %.5g, z %.5g .. %.5g\n", lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]);
    printf("scalar: %s %.5g .. %.5g\n", sname, smin, smax);
    for (int b = 0; b < nb; b++) {
        const cvr_grid *g = cvr_multiblock_block(mb, b);
        int ni, nj, nk;
        cvr_grid_dims(g, &ni, &nj, &nk);
        double bl[3], bh[3];
        cvr_grid_bounds(g, bl, bh);
        bstat s;
        block_stats(g, &s);
        printf("block %d: %d x %d x %d, %zu cells, bounds x %.5g .. %.5g, y %.5g .. %.5g, z %.5g .. %.5g, iblank ", b,
               ni, nj, nk, cvr_grid_num_cells(g), bl[0], bh[0], bl[1], bh[1], bl[2], bh[2]);
        if (s.has_ib) printf("0: %zu, <0: %zu, >1: %zu", s.ib0, s.ibneg, s.ibother);
        else printf("none");
        printf(", blanked cells %zu\n", s.blanked);
    }
    printf("interfaces: %zu\n", nif);
    for (size_t i = 0; i < nif; i++) {
        cvr_mb_interface it;
        cvr_multiblock_interface(mb, i, &it);
        printf("interface: block %d face %s <-> block %d face %s, %zu of %zu points match (%s)\n", it.block_a,
               cvr_mb_face_name(it.face_a), it.block_b, cvr_mb_face_name(it.face_b), it.matched, it.points,
               it.matched == it.points ? "full" : "partial");
    }
    printf("overlapping boxes:");
    int any = 0;
    for (int a = 0; a < nb; a++)
        for (int b = a + 1; b < nb; b++)
            if (boxes_overlap(cvr_multiblock_block(mb, a), cvr_multiblock_block(mb, b), tol)) {
                printf("%s blocks %d and %d", any ? "," : "", a, b);
                any = 1;
            }
    printf("%s\n", any ? "" : " none");
    return 0;
}
