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
 *     output it is refused, even as "none" (an option that does not apply is refused). */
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
            "       cvr convert GRID -o OUT.xyz --format plot3d [--q-out OUT.q] [--real-size 4|8]\n\n"
            "Write a grid as VTK XML (.vts: appended raw data, ParaView opens it) or as PLOT3D.\n"
            "A VTK input keeps every point, cell and field array, its types and its extent,\n"
            "bit for bit; other grids write their scalar (a PLOT3D function named as VTK's\n"
            "PLOT3D reader names it: Density, VelocityMagnitude, ...) and IBLANK (also as\n"
            "vtkGhostType; hidden cells as a cell vtkGhostType).\n\n"
            "  -o FILE               the file to write\n"
            "  --format vts|plot3d   the output format (default: vts for a .vts name, plot3d\n"
            "                        for .xyz, .x, .bin, .p3d)\n"
            "  --compress NAME       vts: none (default), zlib, lz4 or lzma: 32 KiB blocks as\n"
            "                        vtkZLibDataCompressor (level 6), vtkLZ4DataCompressor,\n"
            "                        vtkLZMADataCompressor (preset 6) write them\n"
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

int cmd_convert(int argc, char **argv)
{
    static const struct option longopts[] = {
        CLI_GRID_LONGOPTS,
        CLI_LIMITS_LONGOPTS,
        {"format", required_argument, 0, 'F'},
        {"compress", required_argument, 0, 'z'},
        {"q-out", required_argument, 0, 'Q'},
        {"real-size", required_argument, 0, 'S'},
        {"help", no_argument, 0, 'h'},
        {0, 0, 0, 0},
    };
    const char *sub = "convert", *outpath = NULL, *qout = NULL;
    int fmt = -1, compress = 0, compress_given = 0, real_size = 8; /* fmt: 0 vts, 1 plot3d */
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
        case 'S':
            if (cli_parse_int(sub, "--real-size", optarg, 4, 8, &real_size)) return 2;
            if (real_size != 4 && real_size != 8) {
                cli_error(sub, "--real-size: expected 4 or 8, got '%s'", optarg);
                return 2;
            }
            break;
        case 'F':
            if (!strcmp(optarg, "vts")) fmt = 0;
            else if (!strcmp(optarg, "plot3d")) fmt = 1;
            else {
                cli_error(sub, "--format: expected vts or plot3d, got '%s'", optarg);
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
        else if (ends_with(outpath, ".xyz") || ends_with(outpath, ".x") || ends_with(outpath, ".bin") ||
                 ends_with(outpath, ".p3d"))
            fmt = 1;
        else {
            cli_error(sub, "cannot tell the format from '%s': give --format vts or --format plot3d", outpath);
            return 2;
        }
    }
    if (fmt == 0 && qout) {
        cli_error(sub, "--q-out applies to --format plot3d only");
        return 2;
    }
    if (fmt == 1 && compress_given) { /* C4 */
        cli_error(sub, "--compress applies to --format vts only (PLOT3D files are not compressed)");
        return 2;
    }
    { /* F1 of cli_files.c: an output that is an input (or the other output) is refused */
        const cli_path in[] = {CLI_GRID_INPUTS(ga)}, out[] = {{"-o", outpath}, {"--q-out", qout}};
        if (cli_check_same_files(sub, in, 3, out, 2)) return 2;
    }
    int is_vtk = ga.grid_file && cli_is_vtk_file(ga.grid_file);
    cvr_grid *g = NULL;
    if (cli_load_grid_args(sub, &ga, &g)) return 2;
    cvr_ctx *ctx = NULL;
    if (cli_ctx_create_tracked(&ctx)) {
        cvr_grid_destroy(g);
        cli_error(sub, "out of memory");
        return 2;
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
