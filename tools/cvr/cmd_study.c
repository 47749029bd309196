/* cmd_study.c — `cvr study KIND [options] -o DIR` and `cvr study merge DIR... -o DIR`: the
 * paper's trade-offs as one command each (cvr/study.h): every case against the oracle, written
 * as DIR/results.csv, DIR/study.txt and SVG plots, with a summary table on stdout and progress
 * on stderr when it is a terminal. The options are the study's keys, one to one. */
#include "cli.h"
#include "cli_view.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static const char *const kind_names[] = {"methods", "precision", "blend"};

/* "  --key ARG" then the text at column 26, wrapped at 78 columns */
static void print_key(FILE *out, const char *key, const char *arg, const char *text)
{
    char tag[128];
    snprintf(tag, sizeof tag, "  --%s %s", key, arg);
    int col = (int)strlen(tag);
    fputs(tag, out);
    if (col > 24) {
        fprintf(out, " ");
        col++;
    } else {
        fprintf(out, "%*s", 26 - col, "");
        col = 26;
    }
    const char *p = text;
    while (*p) {
        const char *sp = strchr(p, ' ');
        size_t w = sp ? (size_t)(sp - p) : strlen(p);
        if (col + (int)w > 78 && col > 26) {
            fprintf(out, "\n%*s", 28, "");
            col = 28;
        }
        fwrite(p, 1, w, out);
        col += (int)w;
        p += w;
        if (*p == ' ') {
            p++;
            if (*p) {
                fputc(' ', out);
                col++;
            }
        }
    }
    fputc('\n', out);
}

void help_study(FILE *out)
{
    fprintf(out,
            "usage: cvr study methods|precision|blend [options] -o DIR\n"
            "       cvr study merge DIR... -o DIR\n\n"
            "Runs every case of a study against the oracle (exact ray integration) and writes\n"
            "DIR/results.csv (one row per case: its parameters, a status, the numbers), DIR/study.txt\n"
            "(what defines the study) and SVG plots; prints a summary table. A case that cannot run\n"
            "is a row whose status says why. Results are the same bytes for any --jobs, --threads\n"
            "or shard split, except the timing columns (names ending in _s).\n\n");
    for (size_t k = 0; k < sizeof kind_names / sizeof kind_names[0]; k++) {
        fprintf(out, "%s", cvr_study_help(kind_names[k]));
        fprintf(out, "%s options:\n", kind_names[k]);
        const char *key, *arg;
        size_t nown = 0;
        /* the kind's own keys: those before "xyz", the first common key */
        for (size_t i = 0; (key = cvr_study_key(kind_names[k], i)) && strcmp(key, "xyz"); i++) {
            print_key(out, key, (cvr_study_key_help(kind_names[k], i, &arg), arg), cvr_study_key_help(kind_names[k], i, NULL));
            nown++;
        }
        fputc('\n', out);
        if (k + 1 == sizeof kind_names / sizeof kind_names[0]) {
            fprintf(out, "options of every study:\n");
            for (size_t i = nown; (key = cvr_study_key(kind_names[k], i)); i++)
                print_key(out, key, (cvr_study_key_help(kind_names[k], i, &arg), arg),
                          cvr_study_key_help(kind_names[k], i, NULL));
            print_key(out, "output", "DIR", "the output directory (created when missing; required)");
            fputc('\n', out);
        }
    }
    fprintf(out, "merge:\n"
                 "  cvr study merge DIR... -o DIR joins the directories of the shards of one study (--shard\n"
                 "  K/N for K = 1..N, e.g. from a cluster job array) into one, checking that they are the\n"
                 "  shards of the same study, and redraws the plots.\n\n" CLI_LIMITS_HELP
                 "\nexit status: 0 ok, 2 usage or input error (bad options, unreadable grid, shards that do\n"
                 "not match)\n");
}

typedef struct progress_state {
    struct timespec t0;
    int tty;
} progress_state;

static double since(const struct timespec *t0)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)(t.tv_sec - t0->tv_sec) + 1e-9 * (double)(t.tv_nsec - t0->tv_nsec);
}

static void progress(void *user, size_t done, size_t total)
{
    progress_state *p = user;
    if (!p->tty) return;
    double el = since(&p->t0);
    double left = done ? el * (double)(total - done) / (double)done : 0.0;
    fprintf(stderr, "\rstudy: %zu/%zu cases, %.1f s elapsed, about %.1f s left   ", done, total, el, left);
    if (done == total) fputc('\n', stderr);
}

static int merge_main(int argc, char **argv)
{
    const char *outdir = NULL;
    const char **dirs = calloc((size_t)argc + 1, sizeof *dirs);
    size_t n = 0;
    if (!dirs) {
        cli_error("study", "out of memory");
        return 2;
    }
    int ended = 0; /* past "--": every word a shard directory (O4 of cli_opts.c) */
    for (int i = 2; i < argc; i++) {
        if (ended) {
            dirs[n++] = argv[i];
        } else if (!strcmp(argv[i], "--")) {
            ended = 1;
        } else if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            help_study(stdout);
            free(dirs);
            return 0;
        } else if (!strcmp(argv[i], "--version")) {
            free(dirs);
            return cli_unhandled("study merge", CLI_OPT_VERSION);
        } else if (!strcmp(argv[i], "-o") || !strcmp(argv[i], "--output")) {
            if (i + 1 >= argc) {
                cli_error("study merge", "missing argument for %s (see cvr help study)", argv[i]);
                free(dirs);
                return 2;
            }
            outdir = argv[++i];
        } else if (!strncmp(argv[i], "--output=", 9)) {
            outdir = argv[i] + 9;
        } else if (argv[i][0] == '-' && argv[i][1]) {
            cli_error("study merge", "unknown option '%s' (see cvr help study)", argv[i]);
            free(dirs);
            return 2;
        } else {
            dirs[n++] = argv[i];
        }
    }
    if (outdir && !strcmp(outdir, "-")) {
        cli_error("study merge", "-o -: a study is a folder, not standard output (give -o DIR)");
        free(dirs);
        return 2;
    }
    if (!outdir || !n) {
        cli_error("study", "merge: give the shard directories and -o DIR");
        free(dirs);
        return 2;
    }
    cvr_ctx *ctx = NULL;
    if (cli_ctx_create(&ctx)) {
        cli_error("study", "out of memory");
        free(dirs);
        return 2;
    }
    int rc = 0;
    if (cvr_study_merge(ctx, dirs, n, outdir)) {
        cli_error("study", "merge: %s", cvr_ctx_errmsg(ctx));
        rc = 2;
    } else {
        printf("wrote: %s/results.csv (%zu shards merged)\n", outdir, n);
    }
    cvr_ctx_destroy(ctx);
    free(dirs);
    return rc;
}

int cmd_study(int argc, char **argv)
{
    if (argc >= 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h"))) {
        help_study(stdout);
        return 0;
    }
    if (argc < 2) {
        cli_error("study", "expected a kind: methods, precision, blend or merge (try cvr help study)");
        return 2;
    }
    if (!strcmp(argv[1], "merge")) return merge_main(argc, argv);
    const char *kind = argv[1], *outdir = NULL;
    cvr_ctx *ctx = NULL;
    cvr_study *s = NULL;
    char *summary = NULL, *command = NULL;
    int rc = 2;
    /* first pass: --help and the limits (they set the contexts' limits, cli_limits.c) */
    static const struct {
        const char *name;
        int code;
    } lims[] = {{"max-pixels", CLI_OPT_MAX_PIXELS},
                {"max-points", CLI_OPT_MAX_POINTS},
                {"max-file-bytes", CLI_OPT_MAX_FILE_BYTES},
                {"max-primitives", CLI_OPT_MAX_PRIMITIVES},
                {"max-view-bytes", CLI_OPT_MAX_VIEW_BYTES}};
    for (int i = 2; i < argc && strcmp(argv[i], "--"); i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            help_study(stdout);
            return 0;
        }
        if (!strcmp(argv[i], "--version")) return cli_unhandled("study", CLI_OPT_VERSION);
        for (size_t l = 0; l < sizeof lims / sizeof lims[0]; l++) {
            size_t n = strlen(lims[l].name);
            const char *a = argv[i];
            if (strncmp(a, "--", 2) || strncmp(a + 2, lims[l].name, n) || (a[2 + n] && a[2 + n] != '=')) continue;
            const char *v = a[2 + n] == '=' ? a + 3 + n : i + 1 < argc ? argv[i + 1] : NULL;
            if (!v) {
                cli_error("study", "missing argument for --%s (see cvr help study)", lims[l].name);
                return 2;
            }
            if (cli_limits_option("study", lims[l].code, v) < 0) return 2;
        }
    }
    if (cli_ctx_create(&ctx)) {
        cli_error("study", "out of memory");
        return 2;
    }
    if (cvr_study_create(ctx, kind, &s)) {
        cli_error("study", "%s", cvr_ctx_errmsg(ctx));
        goto done;
    }
    size_t cmdlen = 16;
    for (int i = 0; i < argc; i++) cmdlen += strlen(argv[i]) + 1;
    command = malloc(cmdlen);
    if (!command) {
        cli_error("study", "out of memory");
        goto done;
    }
    strcpy(command, "cvr");
    for (int i = 0; i < argc; i++) {
        strcat(command, " ");
        strcat(command, argv[i]);
    }
    if (cvr_study_set(s, "command", command)) {
        cli_error("study", "%s", cvr_ctx_errmsg(ctx));
        goto done;
    }
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i], *val = NULL;
        char key[128];
        if (!strcmp(a, "--")) { /* O4 of cli_opts.c: the options end; a study takes no other word */
            if (i + 1 < argc) {
                cli_error("study", "unexpected argument '%s' (see cvr help study)", argv[i + 1]);
                goto done;
            }
            break;
        }
        if (!strcmp(a, "-o")) {
            if (i + 1 >= argc) {
                cli_error("study", "missing argument for -o (see cvr help study)");
                goto done;
            }
            outdir = argv[++i];
            continue;
        }
        if (strncmp(a, "--", 2) || strlen(a) >= sizeof key + 2) {
            cli_error("study", "unexpected argument '%s' (options are --key VALUE; try cvr help study)", a);
            goto done;
        }
        const char *eq = strchr(a, '=');
        size_t kl = eq ? (size_t)(eq - a - 2) : strlen(a + 2);
        memcpy(key, a + 2, kl);
        key[kl] = '\0';
        int known = !strcmp(key, "output"); /* O3 of cli_opts.c: an unknown option is named as one */
        for (size_t l = 0; l < sizeof lims / sizeof lims[0]; l++) known |= !strcmp(key, lims[l].name);
        for (size_t k = 0; !known && cvr_study_key(kind, k); k++) known = !strcmp(key, cvr_study_key(kind, k));
        if (!known) {
            cli_error("study", "unknown option '--%s' (see cvr help study)", key);
            goto done;
        }
        if (eq) val = eq + 1;
        else if (i + 1 < argc) val = argv[++i];
        else {
            cli_error("study", "missing argument for --%s (see cvr help study)", key);
            goto done;
        }
        if (!strcmp(key, "output")) {
            outdir = val;
            continue;
        }
        int lim = 0; /* a limit: applied in the first pass */
        for (size_t l = 0; l < sizeof lims / sizeof lims[0]; l++) lim |= !strcmp(key, lims[l].name);
        if (lim) continue;
        if (!strcmp(val, "-") && (!strcmp(key, "xyz") || !strcmp(key, "q") || !strcmp(key, "grid-file") ||
                                  !strcmp(key, "tf"))) { /* O5 of cli_opts.c: standard input */
            char opt[160];
            snprintf(opt, sizeof opt, "--%s", key);
            if (!(val = cli_stdin_path("study", opt)) || cli_stdio_begin("study")) goto done;
        }
        if (cvr_study_set(s, key, val)) {
            cli_error("study", "%s", cvr_ctx_errmsg(ctx));
            goto done;
        }
    }
    if (!outdir) {
        cli_error("study", "-o DIR is required");
        goto done;
    }
    if (!strcmp(outdir, "-")) {
        cli_error("study", "-o -: a study is a folder, not standard output (give -o DIR)");
        goto done;
    }
    progress_state ps;
    clock_gettime(CLOCK_MONOTONIC, &ps.t0);
    ps.tty = isatty(2);
    if (cvr_study_run(s, progress, &ps) || cvr_study_write(s, outdir) || cvr_study_summary(s, &summary)) {
        cli_error("study", "%s", cvr_ctx_errmsg(ctx));
        goto done;
    }
    fputs(summary, stdout);
    printf("wrote: %s/results.csv (%zu rows of %zu cases), %s/study.txt and the plots\n", outdir, cvr_study_num_rows(s),
           cvr_study_num_cases(s), outdir);
    rc = 0;
done:
    free(summary);
    free(command);
    cvr_study_destroy(s);
    cvr_ctx_destroy(ctx);
    return rc;
}
