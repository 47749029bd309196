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
int cmd_pick(int argc, char **argv);
void help_pick(FILE *out);

/* `cvr render`'s whole run (cmd_render.c) for subcommands that render a grid exactly as it does
 * and then look at the result (`cvr pick`): the same options, parser and messages (named `sub`).
 * With a hook: -o is optional (the image is written when given, silently), the options that
 * print (--stats, --timings, --compare, --heatmap, --band, --band-cycle, --box, --list-cells)
 * and --method raycast are refused, the renderer records its cells (MS7), a trace with the hook's
 * probe (and --lost-map's map) is attached before the draw, and after the draw (and --origins)
 * `after` gets everything; its return value is the exit status. */
struct option;
typedef struct cli_render_done {
    cvr_ctx *ctx;
    const cvr_grid *grid;
    const cvr_fb *fb;
    const cvr_raster *raster;
    const cvr_renderer *renderer;
    const cvr_trace *trace;
    cvr_method_id method;
    cvr_blend_mode blend;
    const cvr_multiblock *mb;     /* a multi-block input (grid and renderer NULL then; MB8) */
    const cvr_mb_cells *mb_cells; /* with mb: which block and cell drew each primitive (MC1-MC3) */
} cli_render_done;
typedef struct cli_render_hook {
    const struct option *longopts;                       /* extra options, a zero entry last */
    int (*option)(void *user, int code, const char *arg); /* 1 taken, -1 bad (printed), 0 unknown */
    const cvr_trace_opts *probe;                          /* the pixel to trace (read after the options) */
    int (*after)(void *user, const cli_render_done *d);
    void *user;
} cli_render_hook;
int cli_render_run(const char *sub, int argc, char **argv, const cli_render_hook *hook);
/* `cvr explore`'s in-process renders (issue 30): a grid loaded once and the renderers, views and
 * band index kept between calls. cli_render_session_create takes g (destroyed with the session,
 * also on failure); 0 ok, -1 printed. cli_render_session_png runs `cvr render` over argv (argv[0]
 * the subcommand's name, then options) exactly as cli_render_run does with that grid, but the
 * image (-o is refused: no file is written) goes into *out (malloc'd; free()) as the bytes the
 * PNG file would have (the EXR's with exr = 1, --method raycast only), and nothing is printed:
 * grid, limit, file and printing options are refused (the caller's own rules say which first).
 * Returns the exit status (0, or 2 with the message through cli_error). Not re-entrant (getopt's
 * globals, the caches): the caller runs one call at a time. */
typedef struct cli_render_session cli_render_session;
int cli_render_session_create(const char *sub, cvr_grid *g, cli_render_session **out);
/* The same over the blocks of a multi-block input (taken, as g; cvr render's MB8 path, S7). */
int cli_render_session_create_blocks(const char *sub, cvr_multiblock *mb, cli_render_session **out);
void cli_render_session_destroy(cli_render_session *s);
int cli_render_session_png(cli_render_session *s, int argc, char **argv, int exr, unsigned char **out, size_t *len);
/* The transfer function of the session's following calls, from memory instead of --tf: text of len
 * bytes in cvr's TF text format (preset NULL; cvr_tf_parse) or a ParaView preset file's text with
 * preset the Name to pick (cvr_tf_parse_preset); name is used in messages. Borrowed, not copied:
 * valid until the next set_tf; text NULL: the default (or --tf) again. */
void cli_render_session_set_tf(cli_render_session *s, const char *text, size_t len, const char *name, const char *preset);
/* cvr explore: while buf is set (per thread), cli_error appends its messages there ("; " between
 * them) instead of printing them; NULL ends it (main.c). */
void cli_error_capture(char *buf, size_t cap);
/* R25 / L1: write a lost-fragment map as a PNG (heatmap colours, log scale; see cmd_render.c);
 * *total and *max receive the sum and the largest count. 0 ok, -1 error (printed). */
int cli_write_lost_map(const char *sub, cvr_ctx *ctx, const cvr_trace *t, const char *path, uint64_t *total,
                       uint32_t *max);
int cmd_study(int argc, char **argv);
void help_study(FILE *out);
int cmd_convert(int argc, char **argv);
void help_convert(FILE *out);

/* The metrics table of `cvr diff` (also printed by `cvr render --compare`); channels (3 or 4)
 * is what m's overall row covers (rule M4) and is named on it; within < 0 prints no PASS/FAIL
 * verdict. */
void cli_print_metrics(FILE *f, const char *pa, const char *pb, const cvr_metrics *m, int channels, int within,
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
/* cvr explore's band (held: NULL for cvr render): the index kept by the caller, and the one
 * frame's PNG into *png, *png_len with nothing printed. */
typedef struct cli_band_held {
    const cvr_band_index *index;
    unsigned char **png;
    size_t *png_len;
} cli_band_held;
int cli_parse_band(const char *sub, const char *arg, cli_band *b);
/* mask: NULL, or a cell selection the band's is intersected with (--box); origins: draw the
 * drawn cells' origins as points (--origins, camera cam). */
int cli_render_band(const char *sub, cvr_ctx *ctx, const cvr_grid *g, cvr_renderer *r, cvr_raster *ra, cvr_fb *fb,
                    const cvr_tf *tf, const cvr_render_opts *ro, const cli_band *b, const char *outpath, int is_png,
                    int timings, const uint8_t *mask, int origins, const cvr_camera *cam, const cli_band_held *held);
/* `--box FX0,FY0,FZ0,FX1,FY1,FZ1 [--list-cells N]` (render_restrict.c): parse the box (fractions of
 * the bounding box); select its cells (select[ncells]), print the count and up to `list` cells. */
int cli_parse_box(const char *sub, const char *arg, double f[6]);
int cli_restrict(const char *sub, cvr_ctx *ctx, const cvr_grid *g, const double f[6], int list, uint8_t *select);

/* Limits for untrusted input (cli_limits.c, cvr/limits.h), for every subcommand that reads
 * input: add CLI_LIMITS_LONGOPTS to its options (needs <getopt.h>), hand every option code to
 * cli_limits_option (1 handled, 0 not a limit option, -1 bad value, printed), put CLI_LIMITS_HELP
 * in its help, and create every context with cli_ctx_create, which applies them. N = 0 means
 * the library's default; input over a limit fails with the library's message (exit status 2). */
enum {
    CLI_OPT_MAX_PIXELS = 0x1800,
    CLI_OPT_MAX_POINTS,
    CLI_OPT_MAX_FILE_BYTES,
    CLI_OPT_MAX_PRIMITIVES,
    CLI_OPT_MAX_VIEW_BYTES
};
#define CLI_LIMITS_LONGOPTS                                                                                  \
    {"max-pixels", required_argument, 0, CLI_OPT_MAX_PIXELS},                                                \
        {"max-points", required_argument, 0, CLI_OPT_MAX_POINTS},                                            \
        {"max-file-bytes", required_argument, 0, CLI_OPT_MAX_FILE_BYTES},                                    \
        {"max-primitives", required_argument, 0, CLI_OPT_MAX_PRIMITIVES},                                    \
        {"max-view-bytes", required_argument, 0, CLI_OPT_MAX_VIEW_BYTES}
#define CLI_LIMITS_HELP                                                                     \
    "limits (for untrusted input):\n"                                                   \
    "  --max-pixels N      framebuffer or image width x height (default 67108864)\n"     \
    "  --max-points N      points of a grid (default 67108864)\n"                         \
    "  --max-file-bytes N  bytes read from one input file (default 4294967296)\n"         \
    "  --max-primitives N  primitives drawn by one raster scene (default 67108864)\n"     \
    "  --max-view-bytes N  renderer memory per cell and view (default: a quarter of\n"    \
    "                      the physical memory; 4294967296 where that is unknown)\n"
int cli_limits_option(const char *sub, int opt_code, const char *arg);
/* cvr_ctx_create with the limits given on the command line. */
cvr_status cli_ctx_create(cvr_ctx **out);

/* `--tf FILE [--preset NAME]` (cli_tf.c): add CLI_TF_LONGOPTS to the options, keep
 * CLI_OPT_PRESET's argument, and load with cli_load_tf: the default without FILE, cvr's text
 * format or a ParaView preset (.json; NAME picks one of several). 0 ok, -1 error (printed). */
enum { CLI_OPT_PRESET = 0x1900 };
#define CLI_TF_LONGOPTS {"preset", required_argument, 0, CLI_OPT_PRESET}
#define CLI_TF_PRESET_HELP                                                                  \
    "  --preset NAME       with --tf FILE.json: the ParaView preset named NAME, of a\n" \
    "                      file holding several (see cvr help tf)\n"
int cli_load_tf(const char *sub, cvr_ctx *ctx, const char *path, const char *preset, cvr_tf **out);
int cmd_tf(int argc, char **argv);
void help_tf(FILE *out);
int cmd_explore(int argc, char **argv); /* cmd_explore.c: the local web page (issue 30) */
void help_explore(FILE *out);

/* Files (cli_files.c). F1: refuse, before anything is written, an output that is the same file
 * (device and inode) as an input or as another output; `opt` names the option in the message
 * ("-o", "--q"); NULL paths and "-" are skipped. 0 ok, -1 printed (exit status 2). */
typedef struct cli_path {
    const char *opt;
    const char *path;
} cli_path;
int cli_check_same_files(const char *sub, const cli_path *inputs, int nin, const cli_path *outputs, int nout);
/* F2: SIGINT/SIGTERM/SIGHUP remove the temporaries of the writes in flight on every tracked
 * context (cvr_ctx_abandon_writes). Create contexts with cli_ctx_create_tracked; destroy them
 * with cli_ctx_destroy (also fine for an untracked one), never cvr_ctx_destroy. */
void cli_install_signals(void);
void cli_ctx_track(cvr_ctx *ctx);
/* cli_ctx_create, then cli_ctx_track. */
cvr_status cli_ctx_create_tracked(cvr_ctx **out);
void cli_ctx_destroy(cvr_ctx *ctx);

/* One option parser for every subcommand (cli_opts.c, rules O1-O6 there): getopt_long with
 * -h as --help, --version everywhere, long options spelled in full (no abbreviations), "--"
 * ending the options, "-" for standard input or output as a file option's argument, and one
 * message for each mistake ("unknown option", "missing argument for --size", "option '--json'
 * takes no argument") already printed when it returns CLI_OPT_BAD. Call it exactly where
 * getopt_long was called (optind = 1 first); a switch's default hands the code to cli_unhandled,
 * which prints the version for CLI_OPT_VERSION (exit status 0) and returns 2 otherwise. */
enum { CLI_OPT_BAD = '?', CLI_OPT_VERSION = 0x1a00 };
int cli_getopt(const char *sub, int argc, char **argv, const char *shortopts, const struct option *longopts,
               int *longindex);
int cli_unhandled(const char *sub, int code);
/* The help of subcommand `name` (main.c's table) to out; 0, or -1 for no such command. */
int cli_help(const char *name, FILE *out);
/* F3 (cli_files.c): "-" as a file. cli_stdin_path: the path to read instead of standard input
 * (one option may read it; the bytes are copied there, at most max_file_bytes, by
 * cli_stdio_begin); cli_stdout_path: the path to write instead of standard output (one output
 * may be it; ext is the format's suffix, e.g. ".png"; refused for binary data on a terminal).
 * Both NULL on an error (printed). cli_stdio_begin (run by cli_getopt when the options end, and
 * again by a subcommand that takes "-" as a positional argument): read standard input now and,
 * with an output on standard output, send everything else the subcommand prints to stderr.
 * 0 ok, -1 printed. cli_stdio_finish (main.c, after the subcommand): with exit status rc == 0
 * the output is copied to standard output; the temporaries are removed; returns rc, or 2 when
 * the copy failed. */
const char *cli_stdin_path(const char *sub, const char *opt);
const char *cli_stdout_path(const char *sub, const char *opt, const char *ext);
int cli_stdio_begin(const char *sub);
/* F3: the name to print for a path ("wrote: ..."): "standard output" for the path
 * cli_stdout_path gave, "standard input" for cli_stdin_path's, else path itself. */
const char *cli_shown_path(const char *path);
int cli_stdio_finish(const char *sub, int rc);
/* The bytes one input file may have (--max-file-bytes, else the library's default). */
uint64_t cli_max_file_bytes(void);
/* `cvr --completion bash` (cli_opts.c): the bash completion script, from the commands' help. */
int cli_print_completion(FILE *out, const cli_command *cmds, size_t n);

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
