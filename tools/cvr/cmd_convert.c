/* cmd_convert.c — `cvr convert`: write any grid cvr can load (PLOT3D with its function,
 * synthetic grids with their analytic scalar, VTK .vtk/.vts with every point array) as a VTK
 * .vts file (appended raw; --compress none, zlib, lz4 or lzma) for ParaView, or as PLOT3D for the
 * reverse trip.
 * C1: a VTK input keeps all its point, cell and field arrays (file order, their types; Float32
 *     data stay Float32 when every value is one, rule W2 of src/grid/vtk_write.c), its points'
 *     type and its extent's origin, so .vts -> cvr -> .vts keeps every coordinate, value and
 *     blanking array bit for bit. Other inputs write the active scalar and IBLANK (as IBLANK and
 *     vtkGhostType), hidden cells as a cell vtkGhostType.
 * C3: a PLOT3D function is named as VTK's vtkMultiBlockPLOT3DReader names it (Density,
 *     VelocityMagnitude, ...), so the array is the one ParaView shows for the same file.
 * C2: PLOT3D output is little-endian, no record markers, single grid, 8-byte reals (4 with
 *     --real-size 4), IBLANK when the grid has one; a Q file (--q-out) needs a grid with Q.
 * C4: --compress NAME picks the .vts compressor by VTK's name for it (none, zlib, lz4, lzma:
 *     cvr_vts_write's compress 0..3); without it the file is uncompressed. Given with PLOT3D
 *     output it is refused, even as "none" (an option that does not apply is refused).
 * C5: multi-block input (issue 31: a PLOT3D multi-grid XYZ with its Q file, a .vtm) is written
 *     whole: as a .vtm (-o OUT.vtm or --format vtm) with one .vts per block in the folder named
 *     after it (OUT/OUT_B.vts, VW1-VW2 of src/grid/vtm_write.c), --compress applying to every
 *     piece; or as a PLOT3D multi-grid XYZ (and Q with --q-out, when every block carries Q) in
 *     C2's layout with the grid count, IBLANK when any block has one (1 for blocks without).
 *     Each block is written as C1-C3 write one grid, except that a .vtm's blocks write their
 *     active scalar and blanking (as the grid of another input), not every array of its file.
 *     A .vts output of a multi-block input is refused (it holds one block): --block B picks
 *     block B (0-based) of a multi-block input and converts it as one grid; with a PLOT3D file
 *     of one grid it accepts 0 only, and other inputs (synthetic grids, single VTK files)
 *     refuse it. Any input may be written as a .vtm (one grid: one block). */
#define _GNU_SOURCE
#include "cli.h"
#include "cli_view.h"
#include <getopt.h>
#include <stdlib.h>
#include <string.h>

void help_convert(FILE *out)
{
    fprintf(out,
            "usage: cvr convert GRID -o OUT.vts [--compress none|zlib|lz4|lzma]\n"
            "       cvr convert GRID -o OUT.xyz --format plot3d [--q-out OUT.q] [--real-size 4|8]\n"
            "       cvr convert GRID -o OUT.vtm [--compress none|zlib|lz4|lzma]\n\n"
            "Write a grid as VTK XML (.vts: appended raw data, ParaView opens it) or as PLOT3D.\n"
            "A VTK input keeps every point, cell and field array, its types and its extent,\n"
            "bit for bit; other grids write their scalar (a PLOT3D function named as VTK's\n"
            "PLOT3D reader names it: Density, VelocityMagnitude, ...) and IBLANK (also as\n"
            "vtkGhostType; hidden cells as a cell vtkGhostType).\n"
            "A multi-block input (a PLOT3D multi-grid XYZ with its Q, or a .vtm) is written\n"
            "whole: as a .vtm with one .vts per block in a folder named after it (OUT.vtm\n"
            "names OUT/OUT_0.vts ...) or as a PLOT3D multi-grid file; --block B: one block.\n\n"
            "  -o FILE               the file to write\n"
            "  --format F            vts, vtm or plot3d (default: vts for a .vts name, vtm for\n"
            "                        .vtm, plot3d for .xyz, .x, .bin, .p3d)\n"
            "  --block B             multi-block input: convert block B (0-based) alone\n"
            "  --compress NAME       vts, vtm (each piece): none (default), zlib, lz4 or lzma:\n"
            "                        32 KiB blocks as vtkZLibDataCompressor (level 6),\n"
            "                        vtkLZ4DataCompressor, vtkLZMADataCompressor (preset 6)\n"
            "                        write them\n"
            "  --q-out FILE          plot3d: also write the Q file (a PLOT3D input with --q)\n"
            "  --real-size N         plot3d: 4 or 8 bytes per real (default 8)\n\n" CLI_GRID_HELP
            CLI_LIMITS_HELP "Exit status: 0 ok, 2 usage or input error.\n");
}

/* C3: vtkMultiBlockPLOT3DReader's array names, by function number */
static const char *vtk_function_name(int f)
{
    static const struct {
        int n;
        const char *name;
    } names[] = {{100, "Density"},         {110, "Pressure"},       {111, "PressureCoefficient"},
                 {112, "MachNumber"},      {113, "SoundSpeed"},     {120, "Temperature"},
                 {130, "Enthalpy"},        {140, "InternalEnergy"}, {144, "KineticEnergy"},
                 {153, "VelocityMagnitude"}, {163, "StagnationEnergy"}, {170, "Entropy"}};
    for (size_t k = 0; k < sizeof names / sizeof names[0]; k++)
        if (names[k].n == f) return names[k].name;
    return NULL;
}

static int ends_with(const char *s, const char *suf)
{
    size_t a = strlen(s), b = strlen(suf);
    return a >= b && !strcmp(s + a - b, suf);
}

/* C5: --block B of the input into *g alone (a copy of the block; *mb freed). 0, or -1 printed
 * (then *g and *mb are freed and NULL). */
static int pick_block(const char *sub, cvr_ctx *ctx, const cli_grid_args *ga, int is_vtk, int block, cvr_grid **g,
                      cvr_multiblock **mb)
{
    if (!*mb) {
        if (ga->grid || is_vtk) {
            cli_error(sub, "--block applies to PLOT3D files and .vtm files only (%s is one grid)",
                      ga->grid ? ga->grid : ga->grid_file);
            cvr_grid_destroy(*g);
            *g = NULL;
            return -1;
        }
        if (block > 0) {
            cli_error(sub, "--block %d: %s holds one grid (block 0)", block, ga->grid_file ? ga->grid_file : ga->xyz);
            cvr_grid_destroy(*g);
            *g = NULL;
            return -1;
        }
        return 0;
    }
    const int nb = cvr_multiblock_num_blocks(*mb);
    if (block >= nb) {
        cli_error(sub, "--block %d: the input holds %d blocks (0..%d)", block, nb, nb - 1);
        cvr_multiblock_destroy(*mb);
        *mb = NULL;
        return -1;
    }
    const cvr_grid *b = cvr_multiblock_block(*mb, block);
    int ni, nj, nk;
    cvr_grid_dims(b, &ni, &nj, &nk);
    const int lo[3] = {0, 0, 0}, hi[3] = {ni - 1, nj - 1, nk - 1};
    cvr_status st = cvr_grid_extract(ctx, b, lo, hi, g); /* every array copied as it is */
    cvr_multiblock_destroy(*mb);
    *mb = NULL;
    if (st) {
        cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
        return -1;
    }
    return 0;
}

/* C5: a multi-block grid as a .vtm (fmt 2) or a PLOT3D multi-grid file (fmt 1); 0 or 2 */
static int convert_multiblock(const char *sub, cvr_ctx *ctx, const cvr_multiblock *mb, int fmt, const char *outpath,
                              const char *qout, int compress, int real_size)
{
    static const char *const compressors[] = {"none", "zlib", "lz4", "lzma"};
    const int nb = cvr_multiblock_num_blocks(mb);
    if (fmt == 0) {
        cli_error(sub, "the input holds %d blocks and a .vts one: write them all as a .vtm (-o OUT.vtm) or a PLOT3D "
                       "multi-grid file (--format plot3d), or one with --block B", nb);
        return 2;
    }
    if (fmt == 1) {
        cvr_plot3d_layout l;
        memset(&l, 0, sizeof l);
        l.real_size = real_size; /* C2 */
        for (int b = 0; b < nb; b++) l.iblank |= cvr_grid_iblank(cvr_multiblock_block(mb, b)) != NULL;
        for (int b = 0; qout && b < nb; b++)
            if (!cvr_grid_has_q(cvr_multiblock_block(mb, b))) {
                cli_error(sub, "--q-out: block %d of %d has no Q data (only a PLOT3D input with --q has)", b, nb);
                return 2;
            }
        if (cvr_multiblock_write_plot3d(ctx, outpath, qout, mb, &l)) {
            cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
            return 2;
        }
        printf("wrote: %s%s%s (PLOT3D multi-grid, %d grids, float%d%s)\n", cli_shown_path(outpath), qout ? " and " : "",
               qout ? cli_shown_path(qout) : "", nb, real_size * 8, l.iblank ? ", IBLANK" : "");
        return 0;
    }
    /* C3 for each block: a PLOT3D function named as VTK names it (renamed copies) */
    cvr_multiblock *named = NULL;
    int rename = 0;
    for (int b = 0; b < nb; b++) rename |= vtk_function_name(cvr_grid_function(cvr_multiblock_block(mb, b))) != NULL;
    cvr_status st = CVR_OK;
    if (rename) {
        st = cvr_multiblock_create(ctx, &named);
        for (int b = 0; st == CVR_OK && b < nb; b++) {
            const cvr_grid *src = cvr_multiblock_block(mb, b);
            int ni, nj, nk;
            cvr_grid_dims(src, &ni, &nj, &nk);
            const int lo[3] = {0, 0, 0}, hi[3] = {ni - 1, nj - 1, nk - 1};
            cvr_grid *c = NULL;
            st = cvr_grid_extract(ctx, src, lo, hi, &c);
            if (st == CVR_OK) {
                const char *vn = vtk_function_name(cvr_grid_function(c));
                if (vn) cvr_grid_set_scalar_name(c, vn);
                st = cvr_multiblock_add(ctx, named, c);
            }
        }
    }
    cvr_vts_write_opts o = CVR_VTS_WRITE_OPTS_INIT;
    o.compress = compress; /* C4, for every piece */
    if (st == CVR_OK) st = cvr_vtm_write(ctx, outpath, named ? named : mb, &o, 1);
    cvr_multiblock_destroy(named);
    if (st) {
        cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
        return 2;
    }
    char folder[512];
    if (cvr_vtm_pieces_folder(outpath, folder, sizeof folder)) folder[0] = '\0';
    printf("wrote: %s (VTK multi-block, %d block%s, one .vts each in %s/%s%s)\n", cli_shown_path(outpath), nb,
           nb == 1 ? "" : "s", folder, compress ? ", " : "", compress ? compressors[compress] : "");
    return 0;
}

int cmd_convert(int argc, char **argv)
{
    static const struct option longopts[] = {
        CLI_GRID_LONGOPTS,
        CLI_LIMITS_LONGOPTS,
        {"format", required_argument, 0, 'F'},
        {"compress", required_argument, 0, 'z'},
        {"q-out", required_argument, 0, 'Q'},
        {"real-size", required_argument, 0, 'S'},
        {"block", required_argument, 0, 'B'},
        {"help", no_argument, 0, 'h'},
        {0, 0, 0, 0},
    };
    const char *sub = "convert", *outpath = NULL, *qout = NULL;
    int fmt = -1, compress = 0, compress_given = 0, real_size = 8; /* fmt: 0 vts, 1 plot3d, 2 vtm (C5) */
    int block = -1, real_size_given = 0;                             /* --block B (C5) */
    static const char *const compressors[] = {"none", "zlib", "lz4", "lzma"}; /* C4: cvr_vts_write's 0..3 */
    cli_grid_args ga = CLI_GRID_ARGS_INIT;
    optind = 1;
    opterr = 0;
    int c;
    while ((c = cli_getopt(sub, argc, argv, "o:", longopts, NULL)) != -1) {
        int r = cli_grid_option(sub, c, optarg, &ga);
        if (!r) r = cli_limits_option(sub, c, optarg);
        if (r < 0) return 2;
        if (r > 0) continue;
        switch (c) {
        case 'o': outpath = optarg; break;
        case 'z': /* C4 */
            compress = -1;
            for (int k = 0; k < 4; k++)
                if (!strcmp(optarg, compressors[k])) compress = k;
            if (compress < 0) {
                cli_error(sub, "--compress: expected none, zlib, lz4 or lzma, got '%s'", optarg);
                return 2;
            }
            compress_given = 1;
            break;
        case 'Q': qout = optarg; break;
        case 'B':
            if (cli_parse_int(sub, "--block", optarg, 0, CVR_MULTIBLOCK_MAX_BLOCKS - 1, &block)) return 2;
            break;
        case 'S':
            if (cli_parse_int(sub, "--real-size", optarg, 4, 8, &real_size)) return 2;
            real_size_given = 1;
            if (real_size != 4 && real_size != 8) {
                cli_error(sub, "--real-size: expected 4 or 8, got '%s'", optarg);
                return 2;
            }
            break;
        case 'F':
            if (!strcmp(optarg, "vts")) fmt = 0;
            else if (!strcmp(optarg, "plot3d")) fmt = 1;
            else if (!strcmp(optarg, "vtm")) fmt = 2;
            else {
                cli_error(sub, "--format: expected vts, vtm or plot3d, got '%s'", optarg);
                return 2;
            }
            break;
        case 'h': help_convert(stdout); return 0;
        default: return cli_unhandled(sub, c);
        }
    }
    if (optind < argc) {
        cli_error(sub, "unexpected argument '%s'", argv[optind]);
        return 2;
    }
    if (!outpath) {
        cli_error(sub, "give -o FILE (see cvr help convert)");
        return 2;
    }
    if (fmt < 0) {
        if (ends_with(outpath, ".vts")) fmt = 0;
        else if (ends_with(outpath, ".vtm")) fmt = 2;
        else if (ends_with(outpath, ".xyz") || ends_with(outpath, ".x") || ends_with(outpath, ".bin") ||
                 ends_with(outpath, ".p3d"))
            fmt = 1;
        else {
            cli_error(sub, "cannot tell the format from '%s': give --format vts, vtm or plot3d", outpath);
            return 2;
        }
    }
    if (fmt != 1 && (qout || real_size_given)) {
        cli_error(sub, "%s applies to --format plot3d only", qout ? "--q-out" : "--real-size");
        return 2;
    }
    if (fmt == 1 && compress_given) { /* C4 */
        cli_error(sub, "--compress applies to --format vts and vtm only (PLOT3D files are not compressed)");
        return 2;
    }
    { /* F1 of cli_files.c: an output that is an input (or the other output) is refused */
        const cli_path in[] = {CLI_GRID_INPUTS(ga)}, out[] = {{"-o", outpath}, {"--q-out", qout}};
        if (cli_check_same_files(sub, in, 3, out, 2)) return 2;
    }
    int is_vtk = ga.grid_file && cli_is_vtk_file(ga.grid_file);
    cvr_grid *g = NULL;
    cvr_multiblock *mb = NULL;
    if (cli_load_grid_or_blocks(sub, &ga, &g, &mb)) return 2;
    cvr_ctx *ctx = NULL;
    if (cli_ctx_create_tracked(&ctx)) {
        cvr_grid_destroy(g);
        cvr_multiblock_destroy(mb);
        cli_error(sub, "out of memory");
        return 2;
    }
    if (block >= 0 && pick_block(sub, ctx, &ga, is_vtk, block, &g, &mb)) {
        cli_ctx_destroy(ctx);
        return 2;
    }
    if (block >= 0) is_vtk = 0; /* a block of a .vtm: written as a grid (C5) */
    if (mb) {
        int rc = convert_multiblock(sub, ctx, mb, fmt, outpath, qout, compress, real_size);
        cvr_multiblock_destroy(mb);
        cli_ctx_destroy(ctx);
        return rc;
    }
    if (fmt == 2) { /* C5: one grid as a one-block .vtm */
        int rc = 2;
        if (cvr_multiblock_create(ctx, &mb) || cvr_multiblock_add(ctx, mb, g)) cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
        else rc = convert_multiblock(sub, ctx, mb, fmt, outpath, qout, compress, real_size);
        if (!mb) cvr_grid_destroy(g); /* add takes the grid also when it fails */
        cvr_multiblock_destroy(mb);
        cli_ctx_destroy(ctx);
        return rc;
    }
    cvr_status st = CVR_OK;
    cvr_vtk *vtk = NULL;
    cvr_vts_array *arrays = NULL, *carrays = NULL, *farrays = NULL;
    if (fmt == 0) {
        cvr_vts_write_opts o = CVR_VTS_WRITE_OPTS_INIT;
        o.compress = compress;
        if (is_vtk) { /* C1 */
            st = cvr_vtk_read(ctx, ga.grid_file, &vtk);
            if (st == CVR_OK) {
                int n = cvr_vtk_num_arrays(vtk), ext[6];
                arrays = calloc((size_t)(n > 0 ? n : 1), sizeof *arrays);
                if (!arrays) st = CVR_ERR_NOMEM;
                for (int a = 0; arrays && a < n; a++) {
                    cvr_vtk_array_info ai;
                    cvr_vtk_array(vtk, a, &ai);
                    arrays[a].name = ai.name;
                    arrays[a].components = ai.components;
                    arrays[a].type = ai.type == CVR_VTK_FLOAT32 ? CVR_VTK_AUTO : ai.type;
                    arrays[a].values = ai.values;
                }
                cvr_vtk_extent(vtk, ext);
                for (int a = 0; a < 3; a++) o.extent_origin[a] = ext[2 * a];
                o.points_type = cvr_vtk_points_type(vtk) == CVR_VTK_FLOAT64 ? CVR_VTK_FLOAT64 : CVR_VTK_AUTO;
                o.arrays = arrays;
                o.narrays = n;
                /* an empty list would mean "the grid's arrays": a file without arrays writes none */
                if (n == 0) o.narrays = 0, o.arrays = arrays;
                int nc = cvr_vtk_num_arrays_at(vtk, CVR_VTK_CELL_DATA), nf = cvr_vtk_num_arrays_at(vtk, CVR_VTK_FIELD_DATA);
                carrays = calloc((size_t)(nc > 0 ? nc : 1), sizeof *carrays);
                farrays = calloc((size_t)(nf > 0 ? nf : 1), sizeof *farrays);
                if (!carrays || !farrays) st = CVR_ERR_NOMEM;
                for (int set = 0; st == CVR_OK && set < 2; set++) {
                    cvr_vts_array *l = set ? farrays : carrays;
                    for (int a = 0; a < (set ? nf : nc); a++) {
                        cvr_vtk_array_info ai;
                        size_t tuples = 0;
                        cvr_vtk_array_at(vtk, set ? CVR_VTK_FIELD_DATA : CVR_VTK_CELL_DATA, a, &ai, &tuples);
                        l[a] = (cvr_vts_array){ai.name, ai.components, ai.type == CVR_VTK_FLOAT32 ? CVR_VTK_AUTO : ai.type,
                                               ai.values, tuples};
                    }
                }
                o.cell_arrays = carrays; /* an empty list: the file's cells carry nothing */
                o.ncell_arrays = nc;
                o.field_arrays = farrays;
                o.nfield_arrays = nf;
            }
        } else if (vtk_function_name(cvr_grid_function(g))) { /* C3 */
            cvr_grid_set_scalar_name(g, vtk_function_name(cvr_grid_function(g)));
        }
        if (st == CVR_OK) st = cvr_vts_write(ctx, outpath, g, &o);
    } else {
        cvr_plot3d_layout l;
        memset(&l, 0, sizeof l);
        l.big_endian = 0;
        l.real_size = real_size;
        l.record_markers = 0;
        l.iblank = cvr_grid_iblank(g) != NULL;
        l.multi_grid = 0;
        const cvr_grid *const gs[1] = {g};
        if (qout && !cvr_grid_has_q(g)) {
            cli_error(sub, "--q-out: the grid has no Q data (only a PLOT3D input with --q has)");
            st = CVR_ERR_STATE;
        } else {
            st = cvr_plot3d_write(ctx, outpath, qout, gs, 1, &l);
        }
        if (st != CVR_OK && st != CVR_ERR_STATE) cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
        else if (st == CVR_OK) printf("wrote: %s%s%s (PLOT3D, float%d%s)\n", cli_shown_path(outpath), qout ? " and " : "", qout ? cli_shown_path(qout) : "",
                                      real_size * 8, l.iblank ? ", IBLANK" : "");
        free(arrays);
        cvr_vtk_destroy(vtk);
        cvr_grid_destroy(g);
        cli_ctx_destroy(ctx);
        return st ? 2 : 0;
    }
    if (st != CVR_OK) cli_error(sub, "%s", st == CVR_ERR_NOMEM && !arrays ? "out of memory" : cvr_ctx_errmsg(ctx));
    else {
        int ni, nj, nk;
        cvr_grid_dims(g, &ni, &nj, &nk);
        printf("wrote: %s (VTK XML StructuredGrid, %d x %d x %d points%s%s)\n", cli_shown_path(outpath), ni, nj, nk,
               compress ? ", " : "", compress ? compressors[compress] : "");
    }
    free(arrays);
    free(carrays);
    free(farrays);
    cvr_vtk_destroy(vtk);
    cvr_grid_destroy(g);
    cli_ctx_destroy(ctx);
    return st ? 2 : 0;
}
