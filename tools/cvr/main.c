/* main.c — the cvr command-line front end: dispatches subcommands, --help, --version,
 * --completion bash. A new subcommand is one line in `commands` (its name, summary, run and help
 * functions): `cvr help NAME`, -h/--help/--version, the man page and the bash completion follow
 * from it, and tests/test_cli_conventions.c checks it with the others (its option loop calls
 * cli_getopt, cli_opts.c). */
#include "cli.h"
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

static const cli_command commands[] = {
    {"info", "describe a grid: dimensions, ranges, IBLANK, cell volumes, degeneracies", cmd_info, help_info},
    {"raster", "draw a text list of primitives through the emulated VGX pipeline", cmd_raster, help_raster},
    {"render", "volume-render a grid with one of the paper's methods", cmd_render, help_render},
    {"raycast", "the reference oracle: exact ray integration in double precision", cmd_raycast, help_raycast},
    {"order", "visibility order of a grid's cells for a view; --verify counts violations", cmd_order, help_order},
    {"diff", "compare two images (PNG or EXR): RMSE, PSNR, SSIM, heatmap", cmd_diff, help_diff},
    {"pick", "why one pixel looks like that: every fragment drawn there, its cell, the 8-bit loss", cmd_pick, help_pick},
    {"convert", "write a grid as VTK .vts (for ParaView) or as PLOT3D", cmd_convert, help_convert},
    {"study", "the paper's trade-offs measured: methods, precision, blend -> CSV and SVG plots", cmd_study, help_study},
    {"tf", "transfer functions: export as a ParaView colour-map preset (JSON)", cmd_tf, help_tf},
    {"explore", "a local web page: orbit, band and box sliders, pick, the oracle beside the render", cmd_explore, help_explore},
};
#define NCOMMANDS (sizeof commands / sizeof commands[0])

/* cvr explore's in-process renders (cli.h): a thread's messages into its buffer while one is set
 * (thread-local, so one request's messages never reach another's answer). */
static _Thread_local char *err_sink;
static _Thread_local size_t err_sink_cap;
void cli_error_capture(char *buf, size_t cap)
{
    err_sink = buf && cap ? buf : NULL;
    err_sink_cap = cap;
    if (err_sink) err_sink[0] = 0;
}

/* One "cvr SUB: " prefix (issue 33): a library message that names the same subcommand first
 * ("study: ...", "study merge: ...") has that name dropped. */
void cli_error(const char *sub, const char *fmt, ...)
{
    char msg[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    const char *m = msg;
    if (sub && *sub) {
        size_t first = strcspn(sub, " "), n = strlen(sub);
        for (int again = 1; again;) {
            again = 0;
            if (!strncmp(m, sub, n) && !strncmp(m + n, ": ", 2)) m += n + 2, again = 1;
            else if (!strncmp(m, sub, first) && !strncmp(m + first, ": ", 2)) m += first + 2, again = 1;
            else if (!strncmp(m, sub, first) && m[first] == ' ') { /* "study methods: " */
                size_t w = strcspn(m + first + 1, " :");
                if (w && w < 24 && !strncmp(m + first + 1 + w, ": ", 2)) m += first + 1 + w + 2, again = 1;
            }
        }
        if (err_sink) {
            size_t k = strlen(err_sink);
            snprintf(err_sink + k, err_sink_cap - k, "%scvr %s: %s", k ? "; " : "", sub, m);
        } else fprintf(stderr, "cvr %s: %s\n", sub, m);
    } else {
        fprintf(stderr, "cvr: %s\n", m);
    }
}

int cli_parse_int(const char *sub, const char *opt, const char *s, int lo, int hi, int *out)
{
    char *end;
    errno = 0;
    long v = strtol(s ? s : "", &end, 10);
    if (!s || !*s || *end || errno || v < lo || v > hi) {
        cli_error(sub, "%s: expected an integer in [%d, %d], got '%s'", opt, lo, hi, s ? s : "");
        return -1;
    }
    *out = (int)v;
    return 0;
}

int cli_parse_double(const char *sub, const char *opt, const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s ? s : "", &end);
    /* ERANGE on underflow (|v| tiny, e.g. 1e-320) is a valid number; only overflow is refused. */
    if (errno == ERANGE && fabs(v) <= 1.0) errno = 0;
    if (!s || !*s || *end || errno || !isfinite(v)) {
        cli_error(sub, "%s: expected a finite number, got '%s'", opt, s ? s : "");
        return -1;
    }
    *out = v;
    return 0;
}

int cli_parse_list(const char *s, double *v, int max)
{
    int n = 0;
    const char *p = s ? s : "";
    for (;;) {
        char *end;
        errno = 0;
        double x = strtod(p, &end);
        if (errno == ERANGE && fabs(x) <= 1.0) errno = 0; /* underflow is a number */
        if (end == p || errno || !isfinite(x) || n == max) return -1;
        v[n++] = x;
        if (*end == '\0') return n;
        if (*end != ',') return -1;
        p = end + 1;
    }
}

static void usage(FILE *out)
{
    fprintf(out, "usage: cvr [--help] [--version] [--completion bash] COMMAND [OPTIONS]\n\n"
                 "Direct volume rendering of curvilinear grids after Van Gelder & Wilhelms (1993),\n"
                 "on an emulated SGI VGX pipeline.\n\ncommands:\n");
    for (size_t i = 0; i < NCOMMANDS; i++) fprintf(out, "  %-8s %s\n", commands[i].name, commands[i].summary);
    fprintf(out, "  help     show help for a command: cvr help COMMAND\n\n"
                 "Every command takes -h or --help (and cvr help COMMAND), --version, and \"--\" to end\n"
                 "its options. Long options are spelled in full. A file option given \"-\" reads\n"
                 "standard input (--xyz, --q, --grid-file, --tf, --compare) or writes standard\n"
                 "output (-o, --heatmap, --float-out, --lost-map, --q-out): cvr render ... -o - |\n"
                 "display. cvr --completion bash prints a bash completion script.\n");
}

static void help_help(FILE *out)
{
    fprintf(out, "usage: cvr help [COMMAND]\n\n"
                 "Prints the help of COMMAND (the same as cvr COMMAND --help), or without one the\n"
                 "list of commands (cvr --help).\n");
}

static const cli_command *find(const char *name)
{
    for (size_t i = 0; i < NCOMMANDS; i++)
        if (strcmp(commands[i].name, name) == 0) return &commands[i];
    return NULL;
}

int cli_help(const char *name, FILE *out)
{
    const cli_command *c = find(name);
    if (!c) return -1;
    c->help(out);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 2) { usage(stderr); return 2; }
    const char *a = argv[1];
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(stdout); return 0; }
    if (!strcmp(a, "--version") || !strcmp(a, "-V")) { printf("cvr %s\n", cvr_version_string()); return 0; }
    if (!strcmp(a, "--completion")) {
        if (argc != 3 || strcmp(argv[2], "bash")) { cli_error(NULL, "--completion: expected bash"); return 2; }
        return cli_print_completion(stdout, commands, NCOMMANDS) ? 2 : 0;
    }
    if (!strcmp(a, "help")) {
        if (argc < 3) { usage(stdout); return 0; }
        if (argc > 3) { cli_error("help", "one command at a time (cvr help COMMAND)"); return 2; }
        if (!strcmp(argv[2], "help") || !strcmp(argv[2], "-h") || !strcmp(argv[2], "--help")) {
            help_help(stdout);
            return 0;
        }
        if (cli_help(argv[2], stdout)) { cli_error("help", "unknown command '%s' (try cvr --help)", argv[2]); return 2; }
        return 0;
    }
    const cli_command *c = find(a);
    if (!c) { cli_error(NULL, "unknown command '%s' (try cvr --help)", a); return 2; }
    cli_install_signals(); /* F2 of cli_files.c: no temporary outlives SIGINT or SIGTERM */
    int rc = cli_stdio_finish(a, c->run(argc - 1, argv + 1)); /* F3: an output on stdout */
    /* Output that could not be written (a full disk, a closed pipe) is an error too. */
    if (fflush(stdout) != 0 || ferror(stdout)) {
        cli_error(a, "cannot write the output to stdout");
        return 2;
    }
    return rc;
}
