/* cli.h — the cvr command-line front end: one function per subcommand, shared helpers. */
#ifndef CVR_CLI_H
#define CVR_CLI_H
#include "cvr.h"
#include <stdio.h>

/* Each subcommand gets argv starting at the subcommand name and returns the exit status:
 * 0 success, 1 failure of the thing checked (e.g. diff over threshold), 2 usage or input error. */
typedef struct cli_command {
    const char *name;
    const char *summary;
    int (*run)(int argc, char **argv);
    void (*help)(FILE *out);
} cli_command;

int cmd_info(int argc, char **argv);
void help_info(FILE *out);
int cmd_raster(int argc, char **argv);
void help_raster(FILE *out);
int cmd_diff(int argc, char **argv);
void help_diff(FILE *out);
int cmd_order(int argc, char **argv);
void help_order(FILE *out);
int cmd_render(int argc, char **argv);
void help_render(FILE *out);
int cmd_raycast(int argc, char **argv);
void help_raycast(FILE *out);

/* The metrics table of `cvr diff` (also printed by `cvr render --compare`); within < 0
 * prints no PASS/FAIL verdict. */
void cli_print_metrics(FILE *f, const char *pa, const char *pb, const cvr_metrics *m, int within,
                       const char *heatmap, double heat_max);
/* `cvr render --method raycast` and `--compare` (render_compare.c). */
int cli_render_raycast(const char *sub, const cvr_grid *g, const cvr_tf *tf, const cvr_camera *cam,
                       const cvr_render_opts *ro, int threads, int supersample, cvr_image *out,
                       double *seconds);
int cli_render_compare(const char *sub, const cvr_image *img, const char *truth_path, const char *heatmap_path);

/* `cvr render --band C,W[,R,G,B,A] [--band-cycle N]` (render_band.c): the centre and half width
 * as fractions of the grid's scalar range, the colour and opacity (default: the transfer
 * function's at the centre), N frames. */
typedef struct cli_band {
    int on, has_colour, frames;
    double centre, half_width, rgba[4];
} cli_band;
int cli_parse_band(const char *sub, const char *arg, cli_band *b);
/* mask: NULL, or a cell selection the band's is intersected with (--box); origins: draw the
 * drawn cells' origins as points (--origins, camera cam). */
int cli_render_band(const char *sub, cvr_ctx *ctx, const cvr_grid *g, cvr_renderer *r, cvr_raster *ra, cvr_fb *fb,
                    const cvr_tf *tf, const cvr_render_opts *ro, const cli_band *b, const char *outpath, int is_png,
                    int timings, const uint8_t *mask, int origins, const cvr_camera *cam);
/* `--box FX0,FY0,FZ0,FX1,FY1,FZ1 [--list-cells N]` (render_restrict.c): parse the box (fractions of
 * the bounding box); select its cells (select[ncells]), print the count and up to `list` cells. */
int cli_parse_box(const char *sub, const char *arg, double f[6]);
int cli_restrict(const char *sub, cvr_ctx *ctx, const cvr_grid *g, const double f[6], int list, uint8_t *select);

/* Print "cvr SUB: message" to stderr (printf-style). */
void cli_error(const char *sub, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* Parse helpers: return 0 on success, print an error and return -1 otherwise. */
int cli_parse_int(const char *sub, const char *opt, const char *s, int lo, int hi, int *out);
int cli_parse_double(const char *sub, const char *opt, const char *s, double *out);
/* Comma-separated finite numbers: their count (1..max), or -1 (nothing printed) when s is not
 * such a list or has more than max. */
int cli_parse_list(const char *s, double *v, int max);
#endif
