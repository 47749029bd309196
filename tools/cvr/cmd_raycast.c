/* cmd_raycast.c — `cvr raycast`: the reference oracle (exact ray integration in double
 * precision, include/cvr/raycast.h) written as a float EXR or an 8-bit PNG, with a progress
 * line on stderr when it runs longer than a second and stderr is a terminal. */
#define _GNU_SOURCE
#include "cli.h"
#include "cli_view.h"
#include <getopt.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>
#include <unistd.h>

void help_raycast(FILE *out)
{
    fprintf(out,
            "usage: cvr raycast (--xyz FILE [--q FILE] [--function N] | --grid SPEC) [view options]\n"
            "                   [--tf FILE [--preset NAME]] [--unit-distance U] [--intensity S]\n"
            "                   [--opacity S]\n"
            "                   [--supersample N] [--threads N] [--background R,G,B,A]\n"
            "                   [--min-transmittance T] [--stats] -o OUT.exr|OUT.png\n\n"
            "The reference oracle: emission-absorption integrated exactly along each pixel's ray\n"
            "(I = ∫ C tau exp(-∫ tau) ds, C and tau from the TF of the scalar; tau = opacity/U per\n"
            "world unit) through the grid split into 6 tetrahedra per cell (scalar linear in each),\n"
            "in double precision, composited over the background. Output: premultiplied RGBA, top\n"
            "row first; .exr keeps 32-bit floats, .png rounds to 8 bits. A PLOT3D multi-grid file\n"
            "(every grid, with its Q file) or a VTK .vtm (--grid-file) is rendered as all its blocks:\n"
            "each ray's segments in every block composited in depth order (docs/formats.md).\n\n" CLI_GRID_HELP CLI_VIEW_HELP
            "oracle:\n"
            "  --tf FILE            transfer function (default blue-green-red, opacity 0..1, normalized)\n"
            "                       or a ParaView colour-map preset (.json; see cvr help tf)\n"
            "  --preset NAME        with --tf FILE.json: the preset named NAME, of a file\n"
            "                       holding several\n"
            "  --unit-distance U    world units per unit of opacity (default: bounding-box diagonal / 8)\n"
            "  --intensity S        colour scale (default 1)\n"
            "  --opacity S          extinction scale (default 1)\n"
            "  --supersample N      N x N rays per pixel, box filter (1..16, default 1)\n"
            "  --threads N          worker threads, 0 = all cores (default 0); the image does not\n"
            "                       depend on it\n"
            "  --background R,G,B,A straight RGBA in [0,1] (default 0,0,0,1 as cvr render)\n"
            "  --min-transmittance T  stop a ray below transmittance T (default 1e-12; 0 = never)\n"
            "  --stats              print rays, entries, tetrahedra, pieces and time to stdout\n"
            "  -o FILE              output image (.exr or .png)\n" CLI_LIMITS_HELP);
}

enum { OPT_TF = 1, OPT_UNIT, OPT_SS, OPT_THREADS, OPT_BG, OPT_MINT, OPT_STATS, OPT_INTENSITY, OPT_OPACITY, OPT_HELP };

typedef struct progress_state {
    double start;
    int shown, tty;
} progress_state;

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void on_progress(void *user, int done, int total)
{
    progress_state *p = user;
    if (!p->tty) return;
    if (!p->shown && now_s() - p->start < 1.0) return;
    p->shown = 1;
    fprintf(stderr, "\rcvr raycast: %3d%% (%d/%d rows)", (int)(100.0 * done / total), done, total);
    if (done == total) fputc('\n', stderr);
    fflush(stderr);
}

static int parse_bg(const char *s, double bg[4])
{
    char *end;
    const char *p = s;
    for (int i = 0; i < 4; i++) {
        bg[i] = strtod(p, &end);
        if (end == p || !(bg[i] >= 0.0 && bg[i] <= 1.0)) return -1;
        p = end;
        if (i < 3) {
            if (*p != ',') return -1;
            p++;
        }
    }
    return *p ? -1 : 0;
}

int cmd_raycast(int argc, char **argv)
{
    static const struct option longopts[] = {CLI_GRID_LONGOPTS,
                                             CLI_VIEW_LONGOPTS,
                                             {"tf", required_argument, 0, OPT_TF},
                                             CLI_TF_LONGOPTS,
                                             {"unit-distance", required_argument, 0, OPT_UNIT},
                                             {"intensity", required_argument, 0, OPT_INTENSITY},
                                             {"opacity", required_argument, 0, OPT_OPACITY},
                                             {"supersample", required_argument, 0, OPT_SS},
                                             {"threads", required_argument, 0, OPT_THREADS},
                                             {"background", required_argument, 0, OPT_BG},
                                             {"min-transmittance", required_argument, 0, OPT_MINT},
                                             {"stats", no_argument, 0, OPT_STATS},
                                             {"help", no_argument, 0, OPT_HELP},
                                             CLI_LIMITS_LONGOPTS,
                                             {"output", required_argument, 0, 'o'},
                                             {0, 0, 0, 0}};
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    cli_grid_args ga = CLI_GRID_ARGS_INIT;
    cvr_raycast_opts ro = CVR_RAYCAST_OPTS_INIT;
    ro.unit_distance = 0.0;
    ro.background[3] = 1.0;
    const char *tfpath = NULL, *outpath = NULL, *preset = NULL; /* --preset: cli_tf.c */
    int stats = 0, c;
    optind = 1;
    opterr = 0;
    while ((c = cli_getopt("raycast", argc, argv, "o:h", longopts, NULL)) != -1) {
        int r = cli_view_option("raycast", c, optarg, &vp);
        if (!r) r = cli_grid_option("raycast", c, optarg, &ga);
        if (!r) r = cli_limits_option("raycast", c, optarg);
        if (r < 0) return 2;
        if (r > 0) continue;
        switch (c) {
        case OPT_TF: tfpath = optarg; break;
        case CLI_OPT_PRESET: preset = optarg; break;
        case OPT_UNIT:
            if (cli_parse_double("raycast", "--unit-distance", optarg, &ro.unit_distance)) return 2;
            if (!(ro.unit_distance > 0.0)) {
                cli_error("raycast", "--unit-distance: expected a number > 0, got '%s'", optarg);
                return 2;
            }
            break;
        case OPT_INTENSITY:
            if (cli_parse_double("raycast", "--intensity", optarg, &ro.intensity)) return 2;
            break;
        case OPT_OPACITY:
            if (cli_parse_double("raycast", "--opacity", optarg, &ro.opacity)) return 2;
            break;
        case OPT_SS:
            if (cli_parse_int("raycast", "--supersample", optarg, 1, 16, &ro.supersample)) return 2;
            break;
        case OPT_THREADS:
            if (cli_parse_int("raycast", "--threads", optarg, 0, 256, &ro.threads)) return 2;
            break;
        case OPT_BG:
            if (parse_bg(optarg, ro.background)) {
                cli_error("raycast", "--background: expected R,G,B,A with each in [0, 1], got '%s'", optarg);
                return 2;
            }
            break;
        case OPT_MINT:
            if (cli_parse_double("raycast", "--min-transmittance", optarg, &ro.min_transmittance)) return 2;
            break;
        case OPT_STATS: stats = 1; break;
        case 'o': outpath = optarg; break;
        case 'h':
        case OPT_HELP: help_raycast(stdout); return 0;
        default: return cli_unhandled("raycast", c);
        }
    }
    if (optind < argc) {
        cli_error("raycast", "unexpected argument '%s'", argv[optind]);
        return 2;
    }
    if (!outpath) {
        cli_error("raycast", "missing -o OUT.exr|OUT.png");
        return 2;
    }
    size_t len = strlen(outpath);
    if (len < 4 || (strcasecmp(outpath + len - 4, ".exr") && strcasecmp(outpath + len - 4, ".png"))) {
        cli_error("raycast", "-o %s: the output must end in .exr or .png", outpath);
        return 2;
    }
    { /* F1 of cli_files.c */
        const cli_path in[] = {{"--tf", tfpath}, CLI_GRID_INPUTS(ga)}, out[] = {{"-o", outpath}};
        if (cli_check_same_files("raycast", in, 4, out, 1)) return 2;
    }
    cvr_ctx *ctx = NULL;
    if (cli_ctx_create_tracked(&ctx)) {
        cli_error("raycast", "out of memory");
        return 2;
    }
    int rc = 2;
    cvr_grid *g = NULL;
    cvr_tf *tf = NULL;
    cvr_image img = {0, 0, CVR_PIXEL_F32, NULL, NULL};
    cvr_camera cam;
    cvr_multiblock *mb = NULL; /* MB7: every block of a multi-grid PLOT3D file or a .vtm */
    if (cli_load_grid_or_blocks("raycast", &ga, &g, &mb)) goto done;
    double smin, smax;
    if (mb) {
        double lo[3], hi[3];
        cvr_multiblock_bounds(mb, lo, hi);
        if (cli_fit_camera_box("raycast", lo, hi, &vp, &cam)) goto done;
    } else if (cli_fit_camera("raycast", g, &vp, &cam)) {
        goto done;
    }
    if (cli_load_tf("raycast", ctx, tfpath, preset, &tf)) goto done;
    if (mb) cvr_multiblock_scalar_range(mb, &smin, &smax);
    else cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    for (int b = 0; mb && b < cvr_multiblock_num_blocks(mb); b++) /* SC3 for each block */
        if (cli_check_scalar("raycast", cvr_multiblock_block(mb, b), tf)) goto done;
    if (!mb && cli_check_scalar("raycast", g, tf)) goto done; /* SC3 */
    progress_state ps = {now_s(), 0, isatty(2)};
    ro.progress = on_progress;
    ro.progress_user = &ps;
    cvr_raycast_stats st;
    if (mb ? cvr_multiblock_raycast_render(ctx, mb, tf, &cam, &ro, &img, &st)
           : cvr_raycast_render(ctx, g, tf, &cam, &ro, &img, &st)) {
        cli_error("raycast", "%s", cvr_ctx_errmsg(ctx));
        goto done;
    }
    if (cvr_image_write(ctx, outpath, &img)) {
        cli_error("raycast", "%s", cvr_ctx_errmsg(ctx));
        goto done;
    }
    if (stats)
        printf("rays %llu  hit %llu  entries %llu  tets %llu  pieces %llu  lost %llu  time %.3f s\n",
               (unsigned long long)st.rays, (unsigned long long)st.rays_hit, (unsigned long long)st.entries,
               (unsigned long long)st.tets, (unsigned long long)st.pieces, (unsigned long long)st.lost, st.seconds);
    rc = st.lost ? 1 : 0;
    if (st.lost) cli_error("raycast", "%llu ray walks were lost (a bug: please report)", (unsigned long long)st.lost);
done:
    cvr_image_free(&img);
    cvr_tf_destroy(tf);
    cvr_multiblock_destroy(mb);
    cvr_grid_destroy(g);
    cli_ctx_destroy(ctx);
    return rc;
}
