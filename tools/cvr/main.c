/* main.c — the cvr command-line front end: dispatches subcommands, --help, --version. */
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
};
#define NCOMMANDS (sizeof commands / sizeof commands[0])

void cli_error(const char *sub, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "cvr %s: ", sub ? sub : "");
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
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
    fprintf(out, "usage: cvr [--help] [--version] COMMAND [OPTIONS]\n\n"
                 "Direct volume rendering of curvilinear grids after Van Gelder & Wilhelms (1993),\n"
                 "on an emulated SGI VGX pipeline.\n\ncommands:\n");
    for (size_t i = 0; i < NCOMMANDS; i++) fprintf(out, "  %-8s %s\n", commands[i].name, commands[i].summary);
    fprintf(out, "  help     show help for a command: cvr help COMMAND\n");
}

static const cli_command *find(const char *name)
{
    for (size_t i = 0; i < NCOMMANDS; i++)
        if (strcmp(commands[i].name, name) == 0) return &commands[i];
    return NULL;
}

int main(int argc, char **argv)
{
    if (argc < 2) { usage(stderr); return 2; }
    const char *a = argv[1];
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(stdout); return 0; }
    if (!strcmp(a, "--version") || !strcmp(a, "-V")) { printf("cvr %s\n", cvr_version_string()); return 0; }
    if (!strcmp(a, "help")) {
        if (argc < 3) { usage(stdout); return 0; }
        const cli_command *c = find(argv[2]);
        if (!c) { cli_error("help", "unknown command '%s'", argv[2]); return 2; }
        c->help(stdout);
        return 0;
    }
    const cli_command *c = find(a);
    if (!c) { cli_error(NULL, "unknown command '%s' (try cvr --help)", a); return 2; }
    cli_install_signals(); /* F2 of cli_files.c: no temporary outlives SIGINT or SIGTERM */
    int rc = c->run(argc - 1, argv + 1);
    /* Output that could not be written (a full disk, a closed pipe) is an error too. */
    if (fflush(stdout) != 0 || ferror(stdout)) {
        cli_error(a, "cannot write the output to stdout");
        return 2;
    }
    return rc;
}
