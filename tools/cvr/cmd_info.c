/* cmd_info.c — `cvr info`: describe a PLOT3D or synthetic grid: dimensions, point and cell
 * counts, bounds, IBLANK counts, scalar range, cell volume range and ratio, degenerate cells
 * (paper §2.4), and the detected file layout. Text (one "key: value" line each) or --json. */
#define _GNU_SOURCE
#include "cli.h"
#include "cli_view.h"
#include "cli_multiblock.h"
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

void help_info(FILE *out)
{
    fprintf(out,
            "usage: cvr info --xyz FILE [--q FILE] [--function N] [--gamma G] [--gas-constant R]\n"
            "                [--block B] [--byte-order big|little] [--real-size 4|8]\n"
            "                [--record-markers yes|no] [--iblank yes|no] [--multi-grid yes|no] [--json]\n"
            "       cvr info --grid NAME[:NIxNJxNK] [--json]\n"
            "       cvr info --grid-file FILE [--array NAME] [--json]\n\n"
            "  --grid-file FILE  a grid file, format told by its content: VTK .vtk, .vts or .pvts\n"
            "                    (every point array is listed), else PLOT3D XYZ (--q, ...)\n"
            "  --array NAME      the VTK point array to describe: NAME, NAME:magnitude or\n"
            "                    NAME:0..2 (default the first scalar array)\n\n"
            "Describe a grid. PLOT3D layout is detected unless overridden. Synthetic names:\n"
            "  %s\n"
            "Scalar functions (with --q; default 100): %s\n\n"
            "Text output, one line each (ranges with 5 significant digits, --json gives full precision):\n"
            "  source, layout (files only), VTK files: format, pieces (.pvts and .vts of\n"
            "  several pieces), extent, arrays (name, type,\n"
            "  components), dimensions: NI x NJ x NK, points, cells,\n"
            "  bounds: x LO .. HI, y LO .. HI, z LO .. HI, iblank: none | VALUE: COUNT, ...,\n"
            "  blanked cells, scalar: NAME MIN .. MAX, cell volume: min V max V ratio R,\n"
            "  nonpositive-volume cells, degenerate cells: zero-edge N, zero-face N, violating N\n"
            "Multi-block input (a PLOT3D multi-grid file without --block, or a .vtm with\n"
            "  --grid-file): blocks, points, cells, bounds, scalar, one line per block (dimensions,\n"
            "  cells, bounds, IBLANK counts, blanked cells), the interfaces found (block a face F <->\n"
            "  block b face G, matched points, full or partial) and overlapping bounding boxes\n"
            CLI_LIMITS_HELP
            "Exit status: 0 ok, 2 usage or input error.\n",
            cvr_synthetic_names(), cvr_q_function_list());
}

/* I1: a .pvts is told from a .vts by its VTKFile element's type, "PStructuredGrid" (the library
 * reads both as XML: cvr_vtk_file_format says CVR_VTK_XML for each): the VTKFile start tag is
 * looked for in the file's first 64 KiB (VTK writes it on line 2). Its `pieces` line is
 * cvr_vtk_num_pieces, the <Piece> elements the .pvts lists (a .vts of several pieces prints
 * them too; every VTK file has "pieces" in --json, 1 for a legacy file). */
static int is_pvts_file(const char *path)
{
    enum { HEAD = 65536 };
    char *head = malloc(HEAD + 1);
    FILE *f = head ? fopen(path, "rb") : NULL;
    if (!f) {
        free(head);
        return 0;
    }
    size_t n = fread(head, 1, HEAD, f);
    fclose(f);
    head[n] = 0;
    for (size_t k = 0; k < n; k++) /* NUL bytes (appended raw data) end no search early */
        if (!head[k]) head[k] = ' ';
    const char *t = strstr(head, "<VTKFile"), *end = t ? strchr(t, '>') : NULL;
    const char *p = end ? strstr(t, "PStructuredGrid") : NULL;
    int yes = p && p < end && (p[-1] == '"' || p[-1] == '\'') && p[15] == p[-1];
    free(head);
    return yes;
}

static int parse_yesno(const char *opt, const char *s, int *out)
{
    if (!strcmp(s, "yes")) *out = 1;
    else if (!strcmp(s, "no")) *out = 0;
    else {
        cli_error("info", "%s: expected yes or no, got '%s'", opt, s);
        return -1;
    }
    return 0;
}

static int cmp_i32(const void *a, const void *b)
{
    int32_t x = *(const int32_t *)a, y = *(const int32_t *)b;
    return (x > y) - (x < y);
}

static void layout_text(char *out, size_t cap, const cvr_plot3d_layout *l, int is_q)
{
    snprintf(out, cap, "%s, %s, %s, float%d%s", l->big_endian ? "big-endian" : "little-endian",
             l->record_markers ? "record markers" : "no record markers", l->multi_grid ? "multi-grid" : "single grid",
             l->real_size * 8, is_q ? "" : (l->iblank ? ", IBLANK" : ", no IBLANK"));
}

static void json_layout(const cvr_plot3d_layout *l, int is_q)
{
    printf("{\"big_endian\": %s, \"real_size\": %d, \"record_markers\": %s, \"multi_grid\": %s, \"ngrids\": %d, ",
           l->big_endian ? "true" : "false", l->real_size, l->record_markers ? "true" : "false",
           l->multi_grid ? "true" : "false", l->ngrids);
    if (!is_q) printf("\"iblank\": %s, ", l->iblank ? "true" : "false");
    printf("\"data_bytes\": %zu, \"file_bytes\": %zu}", l->data_bytes, l->file_bytes);
}

static void json_string(const char *s)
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

int cmd_info(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"xyz", required_argument, 0, 'x'},          {"q", required_argument, 0, 'q'},
        {"function", required_argument, 0, 'f'},     {"gamma", required_argument, 0, 'g'},
        {"gas-constant", required_argument, 0, 'R'}, {"block", required_argument, 0, 'b'},
        {"byte-order", required_argument, 0, 'E'},   {"real-size", required_argument, 0, 'S'},
        {"record-markers", required_argument, 0, 'M'}, {"iblank", required_argument, 0, 'I'},
        {"multi-grid", required_argument, 0, 'G'},   {"grid", required_argument, 0, 'n'},
        {"grid-file", required_argument, 0, 'F'},    {"array", required_argument, 0, 'A'},
        {"json", no_argument, 0, 'j'},               {"help", no_argument, 0, 'h'},
        CLI_LIMITS_LONGOPTS,                         {0, 0, 0, 0},
    };
    const char *xyz = NULL, *qf = NULL, *spec = NULL, *gfile = NULL, *array = NULL;
    int json = 0, function_set = 0, block_set = 0; /* block_set: MB8 */
    cvr_plot3d_opts o = CVR_PLOT3D_OPTS_INIT;
    optind = 1;
    opterr = 0;
    int c;
    while ((c = cli_getopt("info", argc, argv, "", longopts, NULL)) != -1) {
        int r = cli_limits_option("info", c, optarg);
        if (r < 0) return 2;
        if (r > 0) continue;
        switch (c) {
        case 'x': xyz = optarg; break;
        case 'q': qf = optarg; break;
        case 'n': spec = optarg; break;
        case 'F': gfile = optarg; break;
        case 'A': array = optarg; break;
        case 'j': json = 1; break;
        case 'f':
            if (cli_parse_int("info", "--function", optarg, 0, 100000, &o.function)) return 2;
            function_set = 1;
            break;
        case 'g':
            if (cli_parse_double("info", "--gamma", optarg, &o.gamma)) return 2;
            break;
        case 'R':
            if (cli_parse_double("info", "--gas-constant", optarg, &o.gas_r)) return 2;
            break;
        case 'b':
            if (cli_parse_int("info", "--block", optarg, 0, 65535, &o.block)) return 2;
            block_set = 1;
            break;
        case 'E':
            if (!strcmp(optarg, "big")) o.big_endian = 1;
            else if (!strcmp(optarg, "little")) o.big_endian = 0;
            else {
                cli_error("info", "--byte-order: expected big or little, got '%s'", optarg);
                return 2;
            }
            break;
        case 'S':
            if (cli_parse_int("info", "--real-size", optarg, 4, 8, &o.real_size)) return 2;
            if (o.real_size != 4 && o.real_size != 8) {
                cli_error("info", "--real-size: expected 4 or 8, got '%s'", optarg);
                return 2;
            }
            break;
        case 'M':
            if (parse_yesno("--record-markers", optarg, &o.record_markers)) return 2;
            break;
        case 'I':
            if (parse_yesno("--iblank", optarg, &o.iblank)) return 2;
            break;
        case 'G':
            if (parse_yesno("--multi-grid", optarg, &o.multi_grid)) return 2;
            break;
        case 'h': help_info(stdout); return 0;
        default: return cli_unhandled("info", c);
        }
    }
    if (optind < argc) {
        cli_error("info", "unexpected argument '%s'", argv[optind]);
        return 2;
    }
    if ((xyz != NULL) + (spec != NULL) + (gfile != NULL) != 1) {
        cli_error("info", "give exactly one of --xyz FILE, --grid NAME or --grid-file FILE (see cvr help info)");
        return 2;
    }
    int is_vtk = gfile && cli_is_vtk_file(gfile);
    if (gfile && !is_vtk) xyz = gfile; /* no VTK header: a PLOT3D XYZ file */
    if (array && !is_vtk) {
        cli_error("info", "--array applies to VTK files (--grid-file) only");
        return 2;
    }
    if (is_vtk && (qf || function_set)) {
        cli_error("info", "--q and --function apply to PLOT3D files; %s is a VTK file: use --array NAME", gfile);
        return 2;
    }
    if (spec && (qf || function_set)) {
        cli_error("info", "--q and --function apply to --xyz files only");
        return 2;
    }
    if (function_set && !qf) {
        cli_error("info", "--function needs --q FILE");
        return 2;
    }

    cvr_ctx *ctx = NULL;
    if (cli_ctx_create_tracked(&ctx) != CVR_OK) {
        cli_error("info", "out of memory");
        return 2;
    }
    cvr_grid *g = NULL;
    cvr_plot3d_layout xl, ql;
    memset(&xl, 0, sizeof xl);
    memset(&ql, 0, sizeof ql);
    { /* MB8 (issue 31): a .vtm, or a PLOT3D file of several grids without --block, lists its blocks */
        int vtm = is_vtk && cli_is_vtm_file(gfile), multi = 0;
        if (!vtm && !spec && !is_vtk && !block_set) { /* one XYZ read tells the grid count */
            cvr_plot3d_opts op = o;
            if (cvr_plot3d_load_ex(ctx, xyz, NULL, &op, &g, &xl, NULL) == CVR_OK) multi = xl.ngrids > 1;
            cvr_grid_destroy(g);
            g = NULL;
            memset(&xl, 0, sizeof xl);
        }
        if (vtm || multi) {
            cvr_multiblock *mb = NULL;
            cvr_status ms = vtm ? cvr_multiblock_load_vtm(ctx, gfile, array, &mb)
                                : cvr_multiblock_load_plot3d(ctx, xyz, qf, &o, &mb, &xl, &ql);
            int rc = 2;
            if (ms != CVR_OK) cli_error("info", "%s (%s)", cvr_ctx_errmsg(ctx), cvr_status_str(ms));
            else rc = cli_info_multiblock(ctx, vtm ? gfile : xyz, mb, vtm ? NULL : &xl, vtm || !qf ? NULL : &ql, json);
            cvr_multiblock_destroy(mb);
            cli_ctx_destroy(ctx);
            return rc;
        }
    }
    cvr_vtk *vtk = NULL;
    cvr_status st = spec     ? cvr_grid_synthetic(ctx, spec, &g)
                    : is_vtk ? cvr_vtk_read(ctx, gfile, &vtk)
                             : cvr_plot3d_load_ex(ctx, xyz, qf, &o, &g, &xl, &ql);
    if (st == CVR_OK && is_vtk) st = cvr_vtk_to_grid(ctx, vtk, array, &g);
    if (st != CVR_OK) {
        cli_error("info", "%s (%s)", cvr_ctx_errmsg(ctx), cvr_status_str(st));
        cvr_vtk_destroy(vtk);
        cli_ctx_destroy(ctx);
        return 2;
    }

    int ni, nj, nk;
    cvr_grid_dims(g, &ni, &nj, &nk);
    size_t npts = cvr_grid_num_points(g), ncells = cvr_grid_num_cells(g);
    double lo[3], hi[3], smin, smax;
    cvr_grid_bounds(g, lo, hi);
    cvr_grid_scalar_range(g, &smin, &smax);
    size_t blanked = 0, nonpos = 0, zedge = 0, zface = 0, viol = 0;
    double vmin = 0.0, vmax = 0.0;
    for (size_t cell = 0; cell < ncells; cell++) {
        double v = cvr_grid_cell_volume(g, cell);
        if (cell == 0 || v < vmin) vmin = v;
        if (cell == 0 || v > vmax) vmax = v;
        if (!(v > 0.0)) nonpos++;
        blanked += (size_t)cvr_grid_cell_blanked(g, cell);
        cvr_cell_degeneracy d;
        cvr_grid_cell_degeneracy(g, cell, &d);
        zedge += d.zero_edges > 0;
        zface += d.zero_faces > 0;
        viol += d.violates != 0;
    }
    int ratio_finite = vmin > 0.0;
    double ratio = ratio_finite ? vmax / vmin : INFINITY;

    /* IBLANK: counts per distinct value, ascending by value */
    const int32_t *ib = cvr_grid_iblank(g);
    int32_t *vals = NULL;
    size_t *counts = NULL, ndist = 0;
    if (ib) {
        int32_t *sorted = malloc(npts * sizeof *sorted);
        vals = malloc(npts * sizeof *vals);
        counts = malloc(npts * sizeof *counts);
        if (!sorted || !vals || !counts) {
            free(sorted);
            free(vals);
            free(counts);
            cvr_grid_destroy(g);
            cvr_vtk_destroy(vtk);
            cli_ctx_destroy(ctx);
            cli_error("info", "out of memory");
            return 2;
        }
        memcpy(sorted, ib, npts * sizeof *sorted);
        qsort(sorted, npts, sizeof *sorted, cmp_i32);
        for (size_t p = 0; p < npts; p++) {
            if (ndist == 0 || vals[ndist - 1] != sorted[p]) vals[ndist] = sorted[p], counts[ndist++] = 0;
            counts[ndist - 1]++;
        }
        free(sorted);
    }
    const char *src = spec ? spec : is_vtk ? gfile : xyz;
    int ext[6] = {0, 0, 0, 0, 0, 0}, narr = vtk ? cvr_vtk_num_arrays(vtk) : 0;
    if (vtk) cvr_vtk_extent(vtk, ext);
    const char *vfmt = vtk && cvr_vtk_file_format(vtk) == CVR_VTK_XML ? "VTK XML StructuredGrid (.vts)"
                                                                         : "VTK legacy STRUCTURED_GRID (.vtk)";
    int pvts = vtk && cvr_vtk_file_format(vtk) == CVR_VTK_XML && is_pvts_file(gfile), /* I1 */
        npieces = vtk ? cvr_vtk_num_pieces(vtk) : 0;
    if (pvts) vfmt = "VTK XML PStructuredGrid (.pvts)";

    if (json) {
        printf("{\n  \"source\": ");
        json_string(src);
        printf(",\n");
        if (vtk) {
            printf("  \"format\": ");
            json_string(vfmt);
            printf(",\n  \"pieces\": %d", npieces); /* I1 */
            printf(",\n  \"extent\": [%d, %d, %d, %d, %d, %d],\n  \"points_type\": \"%s\",\n  \"arrays\": [", ext[0],
                   ext[1], ext[2], ext[3], ext[4], ext[5], cvr_vtk_type_name(cvr_vtk_points_type(vtk)));
            for (int a = 0; a < narr; a++) {
                cvr_vtk_array_info ai;
                cvr_vtk_array(vtk, a, &ai);
                printf("%s{\"name\": ", a ? ", " : "");
                json_string(ai.name);
                printf(", \"type\": \"%s\", \"components\": %d, \"blanking\": %s}", cvr_vtk_type_name(ai.type),
                       ai.components, ai.blanking ? "true" : "false");
            }
            printf("],\n");
        } else if (!spec) {
            printf("  \"layout\": {\"xyz\": ");
            json_layout(&xl, 0);
            if (qf) {
                printf(", \"q\": ");
                json_layout(&ql, 1);
            }
            printf("},\n  \"block\": %d,\n", o.block);
        }
        printf("  \"dimensions\": [%d, %d, %d],\n  \"points\": %zu,\n  \"cells\": %zu,\n", ni, nj, nk, npts, ncells);
        printf("  \"bounds\": {\"min\": [%.17g, %.17g, %.17g], \"max\": [%.17g, %.17g, %.17g]},\n", lo[0], lo[1],
               lo[2], hi[0], hi[1], hi[2]);
        printf("  \"iblank\": ");
        if (!ib) printf("null");
        else {
            printf("{");
            for (size_t v = 0; v < ndist; v++) printf("%s\"%d\": %zu", v ? ", " : "", (int)vals[v], counts[v]);
            printf("}");
        }
        printf(",\n  \"blanked_cells\": %zu,\n  \"scalar\": {\"name\": ", blanked);
        json_string(cvr_grid_scalar_name(g));
        printf(", \"function\": %d, \"min\": %.17g, \"max\": %.17g},\n", cvr_grid_function(g), smin, smax);
        printf("  \"cell_volume\": {\"min\": %.17g, \"max\": %.17g, \"ratio\": ", vmin, vmax);
        if (ratio_finite) printf("%.17g", ratio);
        else printf("null");
        printf("},\n  \"nonpositive_volume_cells\": %zu,\n", nonpos);
        printf("  \"degenerate\": {\"zero_edge_cells\": %zu, \"zero_face_cells\": %zu, \"violating_cells\": %zu}\n}\n",
               zedge, zface, viol);
    } else {
        char lay[200];
        printf("source: %s\n", src);
        if (vtk) {
            printf("format: %s, points %s\n", vfmt, cvr_vtk_type_name(cvr_vtk_points_type(vtk)));
            if (pvts || npieces > 1) printf("pieces: %d\n", npieces); /* I1 */
            printf("extent: %d %d %d %d %d %d\narrays: %s", ext[0], ext[1], ext[2], ext[3], ext[4], ext[5],
                   narr ? "" : "none");
            for (int a = 0; a < narr; a++) {
                cvr_vtk_array_info ai;
                cvr_vtk_array(vtk, a, &ai);
                printf("%s%s (%s, %d component%s%s)", a ? ", " : "", ai.name, cvr_vtk_type_name(ai.type),
                       ai.components, ai.components == 1 ? "" : "s", ai.blanking ? ", blanking" : "");
            }
            printf("\n");
        } else if (!spec) {
            layout_text(lay, sizeof lay, &xl, 0);
            printf("layout: %s; %d grid(s), block %d\n", lay, xl.ngrids, o.block);
            if (qf) {
                layout_text(lay, sizeof lay, &ql, 1);
                printf("q layout: %s; %zu trailing bytes\n", lay, ql.file_bytes - ql.data_bytes);
            }
        }
        printf("dimensions: %d x %d x %d\npoints: %zu\ncells: %zu\n", ni, nj, nk, npts, ncells);
        printf("bounds: x %.5g .. %.5g, y %.5g .. %.5g, z %.5g .. %.5g\n", lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]);
        printf("iblank: ");
        if (!ib) printf("none");
        for (size_t v = 0; v < ndist; v++) printf("%s%d: %zu", v ? ", " : "", (int)vals[v], counts[v]);
        printf("\nblanked cells: %zu\n", blanked);
        printf("scalar: %s %.5g .. %.5g\n", cvr_grid_scalar_name(g), smin, smax);
        printf("cell volume: min %.4e max %.4e ratio ", vmin, vmax);
        if (ratio_finite) printf("%.4g\n", ratio);
        else printf("inf\n");
        printf("nonpositive-volume cells: %zu\n", nonpos);
        printf("degenerate cells: zero-edge %zu, zero-face %zu, violating %zu\n", zedge, zface, viol);
    }
    free(vals);
    free(counts);
    cvr_vtk_destroy(vtk);
    cvr_grid_destroy(g);
    cli_ctx_destroy(ctx);
    return 0;
}
