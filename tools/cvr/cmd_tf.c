/* cmd_tf.c — `cvr tf export FILE.json`: cvr's transfer function (the default, --tf FILE with
 * --preset NAME, --band C,W[,R,G,B,A], --opacity S) written as a ParaView colour-map preset
 * (cvr_tf_write_paraview, rules PW1-PW4 of src/view/tf_paraview_write.c), so ParaView can load
 * the same colours and opacities beside a cvr render. With a grid it also prints the unit
 * distance ParaView must be given (rule X1 below) and the grid's scalar range.
 *   X2 A multi-block grid (a PLOT3D multi-grid file, a .vtm) gives the range and default unit
 *      distance of every block together, as `cvr render` draws it (MB8 of cmd_render.c): the
 *      scalar range over every block's unblanked cells, the diagonal of the union's bounds / 8. */
#define _GNU_SOURCE
#include "cli_view.h"
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void help_tf(FILE *out)
{
    fprintf(out,
            "usage: cvr tf list FILE.json\n"
            "       cvr tf export FILE.json [--tf FILE [--preset NAME]]\n"
            "           [--band C,W[,R,G,B,A]] [--opacity S] [--name NAME]\n"
            "           [--unit-distance U]\n"
            "           [--xyz FILE [--q FILE] [--function N] | --grid NAME[:NIxNJxNK]\n"
            "            | --grid-file FILE [--array NAME]]\n"
            "\n"
            "list: one line per preset of the file: the name that selects it (--preset;\n"
            "a repeated name is NAME#2, NAME#3, ...), its ColorSpace, and 'read' or\n"
            "'refused:' with the reason.\n"
            "\n"
            "export: writes the transfer function cvr render would use as a ParaView colour-map\n"
            "preset (JSON: ColorSpace RGB, RGBPoints, Points, NanColor), for ParaView's\n"
            "colour map editor (Choose Preset, Import). A normalized function (the default,\n"
            "'space normalized') is written over 0..1, which ParaView rescales to the data\n"
            "range as cvr does; an absolute one keeps its scalar values (in ParaView, load\n"
            "it with 'use preset range').\n"
            "\n"
            "Opacity: ParaView's Points give an opacity o per Scalar Opacity Unit Distance\n"
            "Up (over a thickness d: 1 - (1 - o)^(d/Up)); cvr's is an extinction tau per\n"
            "unit distance U (1 - exp(-tau d/U)). The two agree when Up = U and\n"
            "o = 1 - exp(-tau), which is what is written (o <= 1 - 2^-20); segments are cut\n"
            "where ParaView's linear o would leave cvr's by more than 1/4096. So set the\n"
            "volume's Scalar Opacity Unit Distance in ParaView to cvr's --unit-distance\n"
            "(printed when a grid is given).\n"
            "\n"
            "--tf FILE.json reads ParaView presets in every command (render, raycast, pick,\n"
            "study's tf key): RGB, Lab and Diverging colour spaces (the latter two as\n"
            "piecewise-linear RGB within 1/512 of ParaView's colours), opacity\n"
            "tau = -ln(1 - o); HSV, Step and categorical presets are refused.\n"
            "\n"
            "options:\n"
            "  --tf FILE           cvr's text format or a ParaView preset (.json) (default:\n"
            "                      blue-green-red, opacity 0..1, normalized)\n"
            CLI_TF_PRESET_HELP
            "  --band C,W[,R,G,B,A]  cvr render's band (C, W fractions of the scalar\n"
            "                      range; colour and opacity default to the TF's at C)\n"
            "  --opacity S         multiply the extinction tau by S (default 1; as raycast\n"
            "                      and --blend exact do)\n"
            "  --name NAME         the preset's Name (default: cvr)\n"
            "  --unit-distance U   the unit distance to report (default: the grid's\n"
            "                      bounding-box diagonal / 8, as cvr render; of every\n"
            "                      block of a multi-block grid)\n" CLI_GRID_HELP CLI_LIMITS_HELP
            "\nexit status: 0 ok, 2 usage or input error\n");
}

enum { OPT_TF = 0x2100, OPT_BAND, OPT_OPACITY, OPT_NAME, OPT_UNIT, OPT_HELP };

int cmd_tf(int argc, char **argv)
{
    if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        if (argc < 2) {
            help_tf(stderr);
            return 2;
        }
        help_tf(stdout);
        return 0;
    }
    if (!strcmp(argv[1], "list")) { /* PV10: every preset of a file, with the name that selects it */
        if (argc == 3 && (!strcmp(argv[2], "--help") || !strcmp(argv[2], "-h"))) {
            help_tf(stdout);
            return 0;
        }
        if (argc == 4 && !strcmp(argv[2], "--")) { /* O4 of cli_opts.c: "--" ends the options */
            argv[2] = argv[3];
            argc = 3;
        } else if (argc == 3 && argv[2][0] == '-' && argv[2][1]) {
            cli_error("tf", "list: unknown option '%s' (cvr tf list FILE.json; see cvr help tf)", argv[2]);
            return 2;
        }
        if (argc != 3) {
            cli_error("tf", "list: give one preset file (cvr tf list FILE.json)");
            return 2;
        }
        cvr_ctx *ctx = NULL;
        char *list = NULL;
        if (!strcmp(argv[2], "-")) { /* O5: standard input */
            const char *p = cli_stdin_path("tf", "list");
            if (!p || cli_stdio_begin("tf")) return 2;
            argv[2] = (char *)p;
        }
        if (cli_ctx_create_tracked(&ctx)) {
            cli_error("tf", "out of memory");
            return 2;
        }
        cvr_status st = cvr_tf_list_presets(ctx, argv[2], &list);
        if (st) cli_error("tf", "%s", cvr_ctx_errmsg(ctx));
        else fputs(list, stdout);
        free(list);
        cli_ctx_destroy(ctx);
        return st ? 2 : 0;
    }
    if (strcmp(argv[1], "export")) {
        cli_error("tf", "unknown action '%s' (cvr tf export FILE.json, cvr tf list FILE.json; see cvr help tf)", argv[1]);
        return 2;
    }
    static const struct option longopts[] = {{"tf", required_argument, 0, OPT_TF},
                                             CLI_TF_LONGOPTS,
                                             {"band", required_argument, 0, OPT_BAND},
                                             {"opacity", required_argument, 0, OPT_OPACITY},
                                             {"name", required_argument, 0, OPT_NAME},
                                             {"unit-distance", required_argument, 0, OPT_UNIT},
                                             {"help", no_argument, 0, OPT_HELP},
                                             CLI_GRID_LONGOPTS,
                                             CLI_LIMITS_LONGOPTS,
                                             {0, 0, 0, 0}};
    const char *tfpath = NULL, *preset = NULL, *name = "cvr", *outpath = NULL;
    double opacity = 1.0, unit = 0.0;
    cli_grid_args ga = CLI_GRID_ARGS_INIT;
    cli_band band = {0, 0, 1, 0.0, 0.0, {0.0, 0.0, 0.0, 0.0}};
    int c;
    optind = 1;
    opterr = 0;
    /* argv[1] is "export": options and the one file name after it, in any order */
    argc -= 1;
    argv += 1;
    while ((c = cli_getopt("tf", argc, argv, "-", longopts, NULL)) != -1) {
        int r = cli_grid_option("tf", c, optarg, &ga);
        if (!r) r = cli_limits_option("tf", c, optarg);
        if (r < 0) return 2;
        if (r > 0) continue;
        switch (c) {
        case 1:
            if (outpath) {
                cli_error("tf", "export: one output file, got '%s' and '%s'", outpath, optarg);
                return 2;
            }
            outpath = optarg;
            break;
        case OPT_TF: tfpath = optarg; break;
        case CLI_OPT_PRESET: preset = optarg; break;
        case OPT_NAME: name = optarg; break;
        case OPT_BAND:
            if (cli_parse_band("tf", optarg, &band)) return 2;
            break;
        case OPT_OPACITY:
            if (cli_parse_double("tf", "--opacity", optarg, &opacity)) return 2;
            if (opacity < 0.0) {
                cli_error("tf", "--opacity: expected a number >= 0, got '%s'", optarg);
                return 2;
            }
            break;
        case OPT_UNIT:
            if (cli_parse_double("tf", "--unit-distance", optarg, &unit)) return 2;
            if (!(unit > 0.0)) {
                cli_error("tf", "--unit-distance: expected a number > 0, got '%s'", optarg);
                return 2;
            }
            break;
        case OPT_HELP: help_tf(stdout); return 0;
        default: return cli_unhandled("tf", c);
        }
    }
    for (; optind < argc; optind++) { /* after "--" (O4 of cli_opts.c) */
        if (outpath) {
            cli_error("tf", "export: one output file, got '%s' and '%s'", outpath, argv[optind]);
            return 2;
        }
        outpath = argv[optind];
    }
    if (outpath && !strcmp(outpath, "-")) { /* O5: standard output */
        outpath = cli_stdout_path("tf", "export", ".json");
        if (!outpath || cli_stdio_begin("tf")) return 2;
    }
    if (!outpath) {
        cli_error("tf", "export: no output file (cvr tf export FILE.json)");
        return 2;
    }
    { /* F1 of cli_files.c: the preset file written may not be one read (--tf, the grid) */
        const cli_path in[] = {{"--tf", tfpath}, CLI_GRID_INPUTS(ga)}, out[] = {{"the output", outpath}};
        if (cli_check_same_files("tf", in, 4, out, 1)) return 2;
    }
    cvr_ctx *ctx = NULL;
    if (cli_ctx_create_tracked(&ctx)) {
        cli_error("tf", "out of memory");
        return 2;
    }
    int rc = 2;
    cvr_tf *tf = NULL, *t2 = NULL;
    cvr_grid *g = NULL;
    cvr_multiblock *mb = NULL;
    int nblocks = 0; /* X2: the blocks of a multi-block grid (0: one grid) */
    double smin = 0.0, smax = 0.0;
    if (cli_load_tf("tf", ctx, tfpath, preset, &tf)) goto done;
    if (band.on) {
        /* the band of cvr render --band, in the TF's 0..1 space (B3 with C and W as fractions) */
        if (!cvr_tf_is_normalized(tf)) {
            cli_error("tf", "--band needs a normalized transfer function (C and W are fractions of the range)");
            goto done;
        }
        double rgba[4];
        if (band.has_colour) memcpy(rgba, band.rgba, sizeof rgba);
        else cvr_tf_eval(tf, band.centre, rgba); /* a normalized function on its default range 0..1 */
        for (int q = 0; q < 3; q++) rgba[q] = rgba[q] < 0.0 ? 0.0 : (rgba[q] > 1.0 ? 1.0 : rgba[q]);
        if (cvr_tf_create_band(ctx, band.centre, band.half_width, rgba, rgba[3], &t2)) {
            cli_error("tf", "--band: %s", cvr_ctx_errmsg(ctx));
            goto done;
        }
        cvr_tf_destroy(tf);
        tf = NULL;
        if (cvr_tf_create(ctx, cvr_tf_points_abs(t2), cvr_tf_num_points(t2), 1, &tf)) {
            cli_error("tf", "--band: %s", cvr_ctx_errmsg(ctx));
            goto done;
        }
        cvr_tf_destroy(t2);
        t2 = NULL;
    }
    if (opacity != 1.0) {
        size_t n = cvr_tf_num_points(tf);
        cvr_tf_point *p = malloc(n * sizeof *p);
        if (!p) {
            cli_error("tf", "out of memory");
            goto done;
        }
        /* the points as given: on a normalized function's default range 0..1 they are its own */
        memcpy(p, cvr_tf_points_abs(tf), n * sizeof *p);
        for (size_t i = 0; i < n; i++) p[i].opacity *= opacity;
        double nan[3];
        int has_nan = cvr_tf_nan_color(tf, nan);
        cvr_status st = cvr_tf_create(ctx, p, n, cvr_tf_is_normalized(tf), &t2);
        free(p);
        if (st) {
            cli_error("tf", "--opacity: %s", cvr_ctx_errmsg(ctx));
            goto done;
        }
        if (has_nan) fprintf(stderr, "cvr tf: note: --opacity drops the preset's NanColor\n");
        cvr_tf_destroy(tf);
        tf = t2;
        t2 = NULL;
    }
    if (ga.xyz || ga.grid || ga.grid_file) {
        if (cli_load_grid_or_blocks("tf", &ga, &g, &mb)) goto done;
        if (mb) { /* X2: the union's range and unit distance, as cvr render draws every block (MB8) */
            double lo[3], hi[3], d2 = 0.0;
            nblocks = cvr_multiblock_num_blocks(mb);
            cvr_multiblock_scalar_range(mb, &smin, &smax);
            cvr_multiblock_bounds(mb, lo, hi);
            for (int a = 0; a < 3; a++) d2 += (hi[a] - lo[a]) * (hi[a] - lo[a]);
            double d = sqrt(d2) / 8.0; /* MBO5 of src/methods/renderer_multiblock.c: the same double */
            if (!(unit > 0.0)) unit = (d > 0.0 && isfinite(d)) ? d : 1.0;
        } else {
            cvr_grid_scalar_range(g, &smin, &smax);
            if (!(unit > 0.0)) unit = cvr_renderer_default_unit_distance(g);
        }
    }
    if (cvr_tf_write_paraview(ctx, tf, name, outpath)) {
        cli_error("tf", "%s", cvr_ctx_errmsg(ctx));
        goto done;
    }
    printf("wrote: %s (ParaView preset '%s', %s)\n", cli_shown_path(outpath), name,
           cvr_tf_is_normalized(tf) ? "normalized: ParaView rescales it to the data range"
                                    : "absolute: load it with 'use preset range'");
    if (ga.xyz || ga.grid || ga.grid_file) /* X2 */
    {
        char where[64] = "";
        if (nblocks) snprintf(where, sizeof where, " over its %d blocks", nblocks);
        printf("grid: scalar %.9g .. %.9g%s (the data range ParaView rescales a normalized preset to)\n", smin, smax,
               where);
    }
    /* X1: the one setting a preset cannot carry */
    if (unit > 0.0)
        printf("paraview: set Scalar Opacity Unit Distance to %.9g (cvr's --unit-distance)\n", unit);
    else
        printf("paraview: set Scalar Opacity Unit Distance to cvr's --unit-distance (give a grid to print "
               "its default)\n");
    rc = 0;
done:
    cvr_tf_destroy(tf);
    cvr_tf_destroy(t2);
    cvr_grid_destroy(g);
    cvr_multiblock_destroy(mb);
    cli_ctx_destroy(ctx);
    return rc;
}
