/* cli_view.h — view and grid options shared by `cvr order` and `cvr render`.
 *
 * Usage in a subcommand (getopt_long with long options only):
 *   static const struct option longopts[] = { CLI_GRID_LONGOPTS, CLI_VIEW_LONGOPTS,
 *                                             {"json", no_argument, 0, 'j'}, {0, 0, 0, 0} };
 *   cvr_view_params vp = CVR_VIEW_PARAMS_INIT;   cli_grid_args ga = CLI_GRID_ARGS_INIT;
 *   while ((c = getopt_long(argc, argv, "", longopts, NULL)) != -1) {
 *       int r = cli_view_option("order", c, optarg, &vp);        // 1 handled, 0 not mine, -1 error
 *       if (!r) r = cli_grid_option("order", c, optarg, &ga);
 *       if (r < 0) return 2;
 *       if (r > 0) continue;
 *       switch (c) { ... the command's own options ... }
 *   }
 *   cvr_grid *g; if (cli_load_grid("order", ga.xyz, ga.q, ga.function, ga.grid, &g)) return 2;
 *   cvr_camera cam; if (cli_fit_camera("order", g, &vp, &cam)) return 2;
 * Option codes are CLI_OPT_* (>= 0x1000, so they never clash with a command's letters).
 * View options: --azimuth DEG --elevation DEG --roll DEG --zoom F --perspective FOVDEG
 * (0 = orthographic) --size WxH, or a placed camera (view.h V7): --eye X,Y,Z --look-at X,Y,Z
 * [--up X,Y,Z] with --perspective FOV (rule V8 of cli_view.c: --eye conflicts with --azimuth,
 * --elevation and --zoom; --look-at and --up need --eye). Grid options: --xyz FILE [--q FILE]
 * [--function N] or --grid NAME[:NIxNJxNK] or --grid-file FILE [--array NAME]. Errors are
 * printed as "cvr SUB: message". */
#ifndef CVR_CLI_VIEW_H
#define CVR_CLI_VIEW_H
#include "cli.h"

enum {
    CLI_OPT_AZIMUTH = 0x1000,
    CLI_OPT_ELEVATION,
    CLI_OPT_ROLL,
    CLI_OPT_ZOOM,
    CLI_OPT_PERSPECTIVE,
    CLI_OPT_SIZE,
    CLI_OPT_XYZ,
    CLI_OPT_Q,
    CLI_OPT_FUNCTION,
    CLI_OPT_GRID,
    CLI_OPT_GRID_FILE,
    CLI_OPT_ARRAY,
    CLI_OPT_EYE,
    CLI_OPT_LOOK_AT,
    CLI_OPT_UP
};

/* struct option entries (needs <getopt.h> and _GNU_SOURCE before it in the including file). */
#define CLI_VIEW_LONGOPTS                                                                                   \
    {"azimuth", required_argument, 0, CLI_OPT_AZIMUTH}, {"elevation", required_argument, 0, CLI_OPT_ELEVATION}, \
        {"roll", required_argument, 0, CLI_OPT_ROLL}, {"zoom", required_argument, 0, CLI_OPT_ZOOM},           \
        {"perspective", required_argument, 0, CLI_OPT_PERSPECTIVE}, {"size", required_argument, 0, CLI_OPT_SIZE}, \
        {"eye", required_argument, 0, CLI_OPT_EYE}, {"look-at", required_argument, 0, CLI_OPT_LOOK_AT},       \
        {"up", required_argument, 0, CLI_OPT_UP}
#define CLI_GRID_LONGOPTS                                                                                    \
    {"xyz", required_argument, 0, CLI_OPT_XYZ}, {"q", required_argument, 0, CLI_OPT_Q},                      \
        {"function", required_argument, 0, CLI_OPT_FUNCTION}, {"grid", required_argument, 0, CLI_OPT_GRID},   \
        {"grid-file", required_argument, 0, CLI_OPT_GRID_FILE}, {"array", required_argument, 0, CLI_OPT_ARRAY}

/* Usage text for the options above, for help_X(). */
#define CLI_VIEW_HELP                                                                                  \
    "view:\n"                                                                                          \
    "  --azimuth DEG      rotation of the viewer about world +z (default 30; 0 = looking along -x)\n" \
    "  --elevation DEG    viewer above the x-y plane (default 20; 90 = looking down -z)\n"             \
    "  --roll DEG         camera rotation about the viewing axis (default 0)\n"                        \
    "  --zoom F           1 = the bounding sphere fits the viewport (default 1)\n"                     \
    "  --perspective FOV  perspective with vertical field of view FOV degrees (default orthographic)\n" \
    "  --size WxH         viewport in pixels (default 512x512)\n"                                      \
    "  --eye X,Y,Z        a placed camera, the eye at world X,Y,Z (inside the grid\n"                \
    "                     too: a fly-through); needs --look-at and --perspective; not\n"              \
    "                     with --azimuth, --elevation or --zoom\n"                                     \
    "  --look-at X,Y,Z    with --eye: the point seen at the centre of the image\n"                    \
    "  --up X,Y,Z         with --eye: the world direction shown up (default 0,0,1)\n"
#define CLI_GRID_HELP                                                                       \
    "grid (one of):\n"                                                                      \
    "  --xyz FILE [--q FILE] [--function N]   a PLOT3D grid; scalar function N of the Q file\n" \
    "                                         (default 100 density)\n"                       \
    "  --grid NAME[:NIxNJxNK]                 a synthetic grid (box warped ogrid graded ...)\n" \
    "  --grid-file FILE [--array NAME]        a grid file, format told by its content: VTK\n"  \
    "                                         .vtk or .vts (point array NAME, NAME:magnitude,\n" \
    "                                         NAME:0..2; default the first scalar), else\n"     \
    "                                         PLOT3D XYZ (with --q FILE, --function N)\n"

typedef struct cli_grid_args {
    const char *xyz, *q, *grid;
    int function; /* -1 = not given */
    const char *grid_file, *array; /* --grid-file FILE (VTK or PLOT3D, by content), --array NAME */
} cli_grid_args;
#define CLI_GRID_ARGS_INIT {NULL, NULL, NULL, -1, NULL, NULL}
/* The input files of the grid options, as cli_path entries for cli_check_same_files (F1). */
#define CLI_GRID_INPUTS(ga) {"--xyz", (ga).xyz}, {"--q", (ga).q}, {"--grid-file", (ga).grid_file}

/* Handle a view option: 1 handled, 0 not a view option, -1 bad value (printed). */
int cli_view_option(const char *sub, int opt_code, const char *arg, cvr_view_params *vp);
/* Handle a grid option: 1 handled, 0 not a grid option, -1 bad value (printed). */
int cli_grid_option(const char *sub, int opt_code, const char *arg, cli_grid_args *ga);
/* Load the grid: exactly one of xyz / gridspec; q and function (-1 = default) only with xyz.
 * Returns 0, or prints the ctx's message and returns -1. */
int cli_load_grid(const char *sub, const char *xyz, const char *q, int function, const char *gridspec,
                  cvr_grid **out);
/* The same from the parsed options, --grid-file and --array included: exactly one of --xyz,
 * --grid, --grid-file; a --grid-file whose content starts like VTK (cvr_vtk_detect) is read as
 * VTK with --array (no --q / --function), any other as a PLOT3D XYZ file (no --array). */
int cli_load_grid_args(const char *sub, const cli_grid_args *ga, cvr_grid **out);
/* Is FILE a VTK file (legacy or XML)? 1 yes, 0 no (also when unreadable: the loader says why). */
int cli_is_vtk_file(const char *path);
/* Is FILE a VTK .vtm (vtkMultiBlockDataSet)? 1 yes, 0 no (also when unreadable). */
int cli_is_vtm_file(const char *path);
/* MB7: as cli_load_grid_args, but a PLOT3D multi-grid file (every grid, with its Q file) or a
 * .vtm loads into *mb (and *g stays NULL); anything else into *g. cli_load_grid_args refuses
 * multi-block input (not yet supported by the subcommands that use it). 0, or -1 printed. */
int cli_load_grid_or_blocks(const char *sub, const cli_grid_args *ga, cvr_grid **g, cvr_multiblock **mb);
/* cli_fit_camera for a bounding box (a multi-block grid's). */
int cli_fit_camera_box(const char *sub, const double lo[3], const double hi[3], const cvr_view_params *vp,
                       cvr_camera *cam);
/* Fit a camera to the grid's bounding box, or place it (--eye, V8's checks first). Returns 0, or
 * prints and returns -1. */
int cli_fit_camera(const char *sub, const cvr_grid *g, const cvr_view_params *vp, cvr_camera *cam);
/* SC3: before rendering with tf (bound to g's scalar range): exit-2 message naming what to give
 * when g has no scalar (--q FILE, --function N, a synthetic grid) or a normalized tf meets a
 * constant scalar (--tf with 'space absolute'); the library refuses both too (rules SC1-SC2 of
 * src/view/scalar_check.c). 0 ok, -1 printed. */
int cli_check_scalar(const char *sub, const cvr_grid *g, const cvr_tf *tf);
#endif
