/* cli_view.c — view and grid options shared by `cvr order`, `cvr render`, `cvr raycast` and
 * `cvr pick` (cli_view.h): the fitted camera and the placed one (V8). */
#include "cli_view.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int parse_size(const char *sub, const char *s, int *w, int *h)
{
    const char *x = s ? strchr(s, 'x') : NULL;
    if (!x) {
        cli_error(sub, "--size: expected WxH (e.g. 512x512), got '%s'", s ? s : "");
        return -1;
    }
    char buf[32];
    size_t n = (size_t)(x - s);
    if (n == 0 || n >= sizeof buf) {
        cli_error(sub, "--size: expected WxH (e.g. 512x512), got '%s'", s);
        return -1;
    }
    memcpy(buf, s, n);
    buf[n] = '\0';
    if (cli_parse_int(sub, "--size width", buf, 1, 16384, w)) return -1;
    if (cli_parse_int(sub, "--size height", x + 1, 1, 16384, h)) return -1;
    return 0;
}

/* V8: a placed camera (--eye X,Y,Z --look-at X,Y,Z [--up X,Y,Z], view.h V7) replaces the fitted
 * one: --eye with --azimuth, --elevation or --zoom (which aim and size the fitted camera) is an
 * error whichever comes first, as are --look-at or --up without --eye, --eye without --look-at and
 * --eye without --perspective (no default field of view: the image's scale must be chosen).
 * --roll applies to both. What was given is remembered per cvr_view_params (one command parses
 * one; the CLI is single-threaded). */
enum { GIVEN_AZ = 1, GIVEN_EL = 2, GIVEN_ZOOM = 4, GIVEN_EYE = 8, GIVEN_LOOK = 16, GIVEN_UP = 32 };
static struct {
    const cvr_view_params *vp;
    unsigned given;
} seen;

static unsigned *given_of(const cvr_view_params *vp)
{
    if (seen.vp != vp) {
        seen.vp = vp;
        seen.given = 0;
    }
    return &seen.given;
}

static const char *fitted_names(unsigned g)
{
    return (g & GIVEN_AZ) ? "--azimuth" : (g & GIVEN_EL) ? "--elevation" : "--zoom";
}

static int parse_xyz(const char *sub, const char *opt, const char *s, double v[3])
{
    double t[3];
    if (cli_parse_list(s, t, 3) != 3) {
        cli_error(sub, "%s: expected X,Y,Z (three finite numbers separated by commas), got '%s'", opt, s ? s : "");
        return -1;
    }
    v[0] = t[0], v[1] = t[1], v[2] = t[2];
    return 0;
}

/* V8: a fitted-camera option after --eye */
static int fitted_after_eye(const char *sub, const char *opt, unsigned *g, unsigned bit)
{
    *g |= bit;
    if (!(*g & GIVEN_EYE)) return 0;
    cli_error(sub, "%s conflicts with --eye: a placed camera is aimed by --look-at (and --up) and sized "
                   "by --perspective; give one or the other", opt);
    return -1;
}

int cli_view_option(const char *sub, int opt_code, const char *arg, cvr_view_params *vp)
{
    double v;
    unsigned *g = given_of(vp);
    switch (opt_code) {
    case CLI_OPT_AZIMUTH:
        if (fitted_after_eye(sub, "--azimuth", g, GIVEN_AZ)) return -1;
        return cli_parse_double(sub, "--azimuth", arg, &vp->azimuth) ? -1 : 1;
    case CLI_OPT_ELEVATION:
        if (fitted_after_eye(sub, "--elevation", g, GIVEN_EL)) return -1;
        return cli_parse_double(sub, "--elevation", arg, &vp->elevation) ? -1 : 1;
    case CLI_OPT_ROLL: return cli_parse_double(sub, "--roll", arg, &vp->roll) ? -1 : 1;
    case CLI_OPT_EYE:
        if (*g & (GIVEN_AZ | GIVEN_EL | GIVEN_ZOOM)) {
            cli_error(sub, "--eye conflicts with %s: a placed camera is aimed by --look-at (and --up) and sized "
                           "by --perspective; give one or the other", fitted_names(*g));
            return -1;
        }
        *g |= GIVEN_EYE;
        if (parse_xyz(sub, "--eye", arg, vp->eye)) return -1;
        vp->placed = 1;
        return 1;
    case CLI_OPT_LOOK_AT:
        *g |= GIVEN_LOOK;
        return parse_xyz(sub, "--look-at", arg, vp->look_at) ? -1 : 1;
    case CLI_OPT_UP:
        *g |= GIVEN_UP;
        return parse_xyz(sub, "--up", arg, vp->up) ? -1 : 1;
    case CLI_OPT_ZOOM:
        if (fitted_after_eye(sub, "--zoom", g, GIVEN_ZOOM)) return -1;
        if (cli_parse_double(sub, "--zoom", arg, &v)) return -1;
        if (!(v > 0.0)) {
            cli_error(sub, "--zoom: must be > 0, got '%s'", arg);
            return -1;
        }
        vp->zoom = v;
        return 1;
    case CLI_OPT_PERSPECTIVE:
        if (cli_parse_double(sub, "--perspective", arg, &v)) return -1;
        if (v < 0.0 || v >= 170.0) {
            cli_error(sub, "--perspective: field of view must be in [0, 170) degrees, got '%s'", arg);
            return -1;
        }
        vp->fov = v;
        return 1;
    case CLI_OPT_SIZE: return parse_size(sub, arg, &vp->width, &vp->height) ? -1 : 1;
    default: return 0;
    }
}

int cli_grid_option(const char *sub, int opt_code, const char *arg, cli_grid_args *ga)
{
    switch (opt_code) {
    case CLI_OPT_XYZ: ga->xyz = arg; return 1;
    case CLI_OPT_Q: ga->q = arg; return 1;
    case CLI_OPT_GRID: ga->grid = arg; return 1;
    case CLI_OPT_GRID_FILE: ga->grid_file = arg; return 1;
    case CLI_OPT_ARRAY: ga->array = arg; return 1;
    case CLI_OPT_FUNCTION: return cli_parse_int(sub, "--function", arg, 0, 100000, &ga->function) ? -1 : 1;
    default: return 0;
    }
}

int cli_load_grid(const char *sub, const char *xyz, const char *q, int function, const char *gridspec,
                  cvr_grid **out)
{
    *out = NULL;
    if ((xyz != NULL) == (gridspec != NULL)) {
        cli_error(sub, "give exactly one of --xyz FILE or --grid NAME[:NIxNJxNK]");
        return -1;
    }
    if (gridspec && (q || function >= 0)) {
        cli_error(sub, "--q and --function apply to --xyz files only");
        return -1;
    }
    if (function >= 0 && !q) {
        cli_error(sub, "--function needs --q FILE");
        return -1;
    }
    cvr_ctx *ctx = NULL;
    if (cli_ctx_create_tracked(&ctx)) {
        cli_error(sub, "out of memory");
        return -1;
    }
    cvr_status st;
    cvr_plot3d_layout xl;
    memset(&xl, 0, sizeof xl);
    if (gridspec) {
        st = cvr_grid_synthetic(ctx, gridspec, out);
    } else {
        cvr_plot3d_opts o = CVR_PLOT3D_OPTS_INIT;
        if (function >= 0) o.function = function;
        st = cvr_plot3d_load_ex(ctx, xyz, q, &o, out, &xl, NULL);
    }
    if (st) cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
    if (!st && xl.ngrids > 1) { /* MB7: never one block of several, silently */
        cli_error(sub, "%s is a PLOT3D multi-grid file of %d grids: `cvr %s` does not read multi-block input yet "
                       "(`cvr info` lists the blocks, `cvr raycast` renders them all)",
                  xyz, xl.ngrids, sub);
        cvr_grid_destroy(*out);
        *out = NULL;
        st = CVR_ERR_UNSUPPORTED;
    }
    cli_ctx_destroy(ctx);
    return st ? -1 : 0;
}

int cli_is_vtk_file(const char *path)
{
    unsigned char head[64];
    FILE *f = fopen(path, "rb");
    if (!f) return 0;
    size_t n = fread(head, 1, sizeof head, f);
    fclose(f);
    return cvr_vtk_detect(head, n) != CVR_VTK_NONE;
}

int cli_load_grid_args(const char *sub, const cli_grid_args *ga, cvr_grid **out)
{
    *out = NULL;
    if (!ga->grid_file) {
        if (ga->array) {
            cli_error(sub, "--array applies to --grid-file VTK files only");
            return -1;
        }
        return cli_load_grid(sub, ga->xyz, ga->q, ga->function, ga->grid, out);
    }
    if (ga->xyz || ga->grid) {
        cli_error(sub, "give exactly one of --xyz FILE, --grid NAME[:NIxNJxNK] or --grid-file FILE");
        return -1;
    }
    if (!cli_is_vtk_file(ga->grid_file)) {
        if (ga->array) {
            cli_error(sub, "--array: %s is not a VTK file (read as PLOT3D XYZ: use --q FILE and --function N)",
                      ga->grid_file);
            return -1;
        }
        return cli_load_grid(sub, ga->grid_file, ga->q, ga->function, NULL, out);
    }
    if (ga->q || ga->function >= 0) {
        cli_error(sub, "--q and --function apply to PLOT3D files; %s is a VTK file: pick its array with --array NAME",
                  ga->grid_file);
        return -1;
    }
    if (cli_is_vtm_file(ga->grid_file)) { /* MB7 */
        cli_error(sub, "%s is a VTK multi-block file (.vtm): `cvr %s` does not read multi-block input yet (`cvr "
                       "info` lists the blocks, `cvr raycast` renders them all)",
                  ga->grid_file, sub);
        return -1;
    }
    cvr_ctx *ctx = NULL;
    if (cli_ctx_create_tracked(&ctx)) {
        cli_error(sub, "out of memory");
        return -1;
    }
    cvr_status st = cvr_vtk_load(ctx, ga->grid_file, ga->array, out);
    if (st) cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
    cli_ctx_destroy(ctx);
    return st ? -1 : 0;
}

int cli_is_vtm_file(const char *path)
{
    unsigned char head[1024];
    FILE *f = fopen(path, "rb");
    if (!f) return 0;
    size_t n = fread(head, 1, sizeof head, f);
    fclose(f);
    return cvr_vtm_detect(head, n);
}

/* MB7: every block of a PLOT3D multi-grid file or a .vtm (cvr raycast, cvr info); a file of one
 * grid, a synthetic grid and a single VTK file load as cli_load_grid_args loads them. */
int cli_load_grid_or_blocks(const char *sub, const cli_grid_args *ga, cvr_grid **g, cvr_multiblock **mb)
{
    *g = NULL;
    *mb = NULL;
    const char *xyz = ga->grid_file ? ga->grid_file : ga->xyz;
    int vtm = ga->grid_file && !ga->xyz && !ga->grid && cli_is_vtm_file(ga->grid_file);
    int plot3d = xyz && !ga->grid && !(ga->grid_file && ga->xyz) && !ga->array && !vtm &&
                 !(ga->grid_file && cli_is_vtk_file(ga->grid_file)) && !(ga->function >= 0 && !ga->q);
    if (!vtm && !plot3d) return cli_load_grid_args(sub, ga, g);
    if (vtm && (ga->q || ga->function >= 0)) {
        cli_error(sub, "--q and --function apply to PLOT3D files; %s is a VTK multi-block file: pick its array "
                       "with --array NAME", ga->grid_file);
        return -1;
    }
    cvr_ctx *ctx = NULL;
    if (cli_ctx_create_tracked(&ctx)) {
        cli_error(sub, "out of memory");
        return -1;
    }
    cvr_plot3d_opts o = CVR_PLOT3D_OPTS_INIT;
    if (ga->function >= 0) o.function = ga->function;
    cvr_status st = vtm ? cvr_multiblock_load_vtm(ctx, ga->grid_file, ga->array, mb)
                        : cvr_multiblock_load_plot3d(ctx, xyz, ga->q, &o, mb, NULL, NULL);
    if (st) cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
    cli_ctx_destroy(ctx);
    if (st) return -1;
    if (!vtm && cvr_multiblock_num_blocks(*mb) == 1) { /* one grid: read as it always was */
        cvr_multiblock_destroy(*mb);
        *mb = NULL;
        return cli_load_grid_args(sub, ga, g);
    }
    return 0;
}

int cli_fit_camera(const char *sub, const cvr_grid *g, const cvr_view_params *vp, cvr_camera *cam)
{
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    return cli_fit_camera_box(sub, lo, hi, vp, cam);
}

int cli_fit_camera_box(const char *sub, const double lo[3], const double hi[3], const cvr_view_params *vp,
                       cvr_camera *cam)
{
    unsigned given = *given_of(vp);
    if ((given & (GIVEN_LOOK | GIVEN_UP)) && !(given & GIVEN_EYE)) { /* V8 */
        cli_error(sub, "%s needs --eye X,Y,Z (a placed camera)", (given & GIVEN_LOOK) ? "--look-at" : "--up");
        return -1;
    }
    if ((given & GIVEN_EYE) && !(given & GIVEN_LOOK)) {
        cli_error(sub, "--eye needs --look-at X,Y,Z (the point seen at the centre of the image)");
        return -1;
    }
    if ((given & GIVEN_EYE) && !(vp->fov > 0.0)) {
        cli_error(sub, "--eye needs --perspective FOV (a placed camera is a perspective camera; e.g. 60)");
        return -1;
    }
    cvr_ctx *ctx = NULL;
    if (cli_ctx_create_tracked(&ctx)) {
        cli_error(sub, "out of memory");
        return -1;
    }
    cvr_status st = cvr_camera_fit(ctx, vp, lo, hi, cam);
    if (st) cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
    cli_ctx_destroy(ctx);
    return st ? -1 : 0;
}

int cli_check_scalar(const char *sub, const cvr_grid *g, const cvr_tf *tf)
{
    /* SC3: the CLI's words for the library's rules SC1 (no scalar) and SC2 (normalized TF over a
     * zero-width range); checked here first so that the message names the options. */
    if (!strcmp(cvr_grid_scalar_name(g), "none")) {
        cli_error(sub, "%s has no scalar field (a PLOT3D XYZ file without a Q file): give --q FILE (and "
                       "--function N to pick the PLOT3D function, default density), or use a synthetic grid "
                       "(--grid NAME), which has its own scalar",
                  cvr_grid_source(g)[0] ? cvr_grid_source(g) : "the grid");
        return -1;
    }
    double smin = 0.0, smax = 0.0;
    cvr_grid_scalar_range(g, &smin, &smax);
    size_t n = cvr_tf_num_points(tf);
    const cvr_tf_point *p = cvr_tf_points_abs(tf);
    if (smin == smax && cvr_tf_is_normalized(tf) && n >= 2 && p && p[0].s == p[n - 1].s) {
        cli_error(sub, "the scalar '%s' is constant (%.17g) over the grid: a normalized transfer function "
                       "(the default, or 'space normalized') has no range to map onto; give --tf FILE with "
                       "'space absolute', another --function N, or a grid whose scalar varies",
                  cvr_grid_scalar_name(g), smin);
        return -1;
    }
    return 0;
}
