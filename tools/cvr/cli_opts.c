/* cli_opts.c — one option parser for every subcommand of cvr (issue 33 item 6), over glibc's
 * getopt_long, and the bash completion script made from the commands' help:
 *  O1 -h is --help and --version prints cvr's version, in every subcommand (added to each
 *     subcommand's table here).
 *  O2 long options are spelled in full: getopt_long's unambiguous prefixes are refused, so that a
 *     script keeps its meaning when an option is added (`cvr study`'s own parser takes none
 *     either).
 *  O3 each mistake has its message, "cvr CMD: " first, exit status 2: "unknown option '--x'",
 *     "missing argument for --size", "option '--json' takes no argument".
 *  O4 "--" ends the options (getopt's rule): what follows is positional, even "-x".
 *  O5 "-" as the argument of a file option: --xyz, --q, --grid-file, --tf, --compare read
 *     standard input, -o/--output, --heatmap, --float-out, --lost-map, --q-out write standard
 *     output (F3 of cli_files.c); --scene - and raster's FILE - read it their own way.
 *  O6 the completion script's words are the options each `cvr help CMD` names (tokens starting
 *     "--"), so a subcommand in main.c's table with a help function completes with no more work.
 *  O6b a help whose usage takes GRID-AND-RENDER-OPTIONS (cvr pick) completes every option of
 *     `cvr help render` too, less those its help names after "every option of cvr render ...
 *     except" (up to the first ';' or '('). */
#include "cli.h"
#include <getopt.h>
#include <stdlib.h>
#include <string.h>

enum { MAX_TABLE = 160 };
static struct option table[MAX_TABLE + 2]; /* the subcommand's options, --version added (O1) */
static char shorts[64];

/* -o's default suffix on standard output, per subcommand (O5) */
static const char *stdout_ext(const char *sub, const char *name)
{
    if (!strcmp(name, "float-out")) return ".exr";
    if (!strcmp(name, "heatmap") || !strcmp(name, "lost-map")) return ".png";
    if (!strcmp(name, "q-out")) return ".q";
    if (!strcmp(sub, "convert")) return ".vts";
    return ".png";
}

static int is_in(const char *name, const char *const *list)
{
    for (; *list; list++)
        if (!strcmp(name, *list)) return 1;
    return 0;
}

int cli_getopt(const char *sub, int argc, char **argv, const char *shortopts, const struct option *longopts,
               int *longindex)
{
    static const char *const inputs[] = {"xyz", "q", "grid-file", "tf", "compare", NULL};
    static const char *const outputs[] = {"output", "heatmap", "float-out", "lost-map", "q-out", NULL};
    int n = 0, help_code = 'h';
    for (; longopts[n].name && n < MAX_TABLE; n++) {
        table[n] = longopts[n];
        if (!strcmp(longopts[n].name, "help")) help_code = longopts[n].val;
    }
    table[n++] = (struct option){"version", no_argument, 0, CLI_OPT_VERSION};
    table[n] = (struct option){0, 0, 0, 0};
    /* a leading '-' or '+' (getopt's mode) stays first; ':' then: missing arguments are ':' (O3) */
    size_t k = 0;
    if (*shortopts == '-' || *shortopts == '+') shorts[k++] = *shortopts++;
    shorts[k++] = ':';
    shorts[k++] = 'h';
    snprintf(shorts + k, sizeof shorts - k, "%s", shortopts);

    int li = -1;
    opterr = 0;
    int c = getopt_long(argc, argv, shorts, table, &li);
    if (longindex) *longindex = li;
    if (c == -1) return cli_stdio_begin(sub) ? CLI_OPT_BAD : -1;
    const char *elem = optind >= 1 && optind <= argc ? argv[optind - 1] : "";
    if (c == ':') {
        if (!strncmp(elem, "--", 2)) cli_error(sub, "missing argument for %s (see cvr help %s)", elem, sub);
        else cli_error(sub, "missing argument for -%c (see cvr help %s)", optopt, sub);
        return CLI_OPT_BAD;
    }
    if (c == '?') {
        if (!strncmp(elem, "--", 2)) {
            int len = (int)strcspn(elem, "=");
            if (optopt && elem[len] == '=') /* a known option without an argument, given one */
                cli_error(sub, "option '%.*s' takes no argument (see cvr help %s)", len, elem, sub);
            else
                cli_error(sub, "unknown option '%.*s' (see cvr help %s)", len, elem, sub);
        } else {
            cli_error(sub, "unknown option '-%c' (see cvr help %s)", optopt ? optopt : '?', sub);
        }
        return CLI_OPT_BAD;
    }
    const char *name = NULL; /* the long name of the option given, for O2 and O5 */
    if (li >= 0) {
        /* the word given: the one before optind, or two before when the argument was the next word */
        const char *word = optarg && optind >= 2 && argv[optind - 1] == optarg ? argv[optind - 2] : elem;
        name = table[li].name;
        size_t len = strcspn(word + 2, "=");
        if (strncmp(word, "--", 2) || len != strlen(name) || strncmp(word + 2, name, len)) {
            cli_error(sub, "unknown option '%.*s' (options are spelled in full: --%s; see cvr help %s)",
                      (int)(len + 2), word, name, sub);
            return CLI_OPT_BAD;
        }
    } else if (c == 'h') {
        return help_code;
    } else if (c == 'o') {
        name = "output";
    }
    if (name && optarg && !strcmp(optarg, "-")) {
        const char *p = NULL;
        char opt[80];
        snprintf(opt, sizeof opt, "%s%s", li >= 0 ? "--" : "-", li >= 0 ? name : "o");
        if (is_in(name, inputs)) p = cli_stdin_path(sub, opt);
        else if (is_in(name, outputs)) p = cli_stdout_path(sub, opt, stdout_ext(sub, name));
        else return c;
        if (!p) return CLI_OPT_BAD;
        optarg = (char *)p;
    }
    return c;
}

int cli_unhandled(const char *sub, int code)
{
    if (code == CLI_OPT_VERSION) {
        printf("cvr %s\n", cvr_version_string());
        return 0;
    }
    if (code != CLI_OPT_BAD) cli_error(sub, "an option this subcommand does not handle (see cvr help %s)", sub);
    return 2;
}

/* ---- O6: bash completion ---- */

/* Append the "--word" tokens of text[0..len) to w, each once. */
static void add_tokens(FILE *w, char **words, const char *text, size_t len)
{
    for (size_t i = 0; i + 3 < len; i++) {
        const char *p = text + i;
        if (p[0] != '-' || p[1] != '-' || (i && p[-1] != ' ' && p[-1] != '[' && p[-1] != '(' && p[-1] != '|')) continue;
        size_t n = 2;
        while (i + n < len && ((p[n] >= 'a' && p[n] <= 'z') || (p[n] >= '0' && p[n] <= '9') ||
                               (p[n] == '-' && p[n + 1] != '-')))
            n++;
        if (n < 3 || p[n - 1] == '-' || n > 60) continue;
        char tok[64];
        memcpy(tok, p, n);
        tok[n] = '\0';
        fflush(w); /* *words holds what was written */
        int dup = 0; /* already listed (the list is short: a linear look) */
        for (const char *q = *words; q && (q = strstr(q, tok)); q++)
            if (q[-1] == ' ' && (q[n] == ' ' || q[n] == '\0')) dup = 1;
        if (!dup) fprintf(w, " %s", tok);
        i += n - 1;
    }
}

/* The options a help text names, space-separated, into a malloc'd string: every "--word" of
 * the usage lines (from "usage:" to the first blank line) and of the option column of lines
 * that start with an option (indented "-...", up to the first gap of two spaces). Other mentions
 * ("like cvr render --blend") are not this command's. */
static char *help_options(const cli_command *c)
{
    char *text = NULL, *words = NULL;
    size_t tlen = 0, wlen = 0;
    FILE *f = open_memstream(&text, &tlen);
    if (!f) return NULL;
    c->help(f);
    fclose(f);
    FILE *w = open_memstream(&words, &wlen);
    if (!w) {
        free(text);
        return NULL;
    }
    fputs("-h --help --version", w);
    if (strstr(text, " -o ")) fputs(" -o", w);
    int usage = 0;
    for (const char *line = text; line && *line;) {
        const char *end = strchr(line, '\n');
        size_t len = end ? (size_t)(end - line) : strlen(line);
        size_t ind = strspn(line, " ");
        if (!strncmp(line, "usage:", 6)) usage = 1;
        else if (len == 0 || ind == 0) usage = 0;
        if (usage) {
            add_tokens(w, &words, line, len);
        } else if (ind > 0 && ind < len && line[ind] == '-') {
            const char *gap = strstr(line + ind, "  ");
            size_t col = gap && gap < line + len ? (size_t)(gap - line) : len;
            add_tokens(w, &words, line, col);
        }
        line = end ? end + 1 : NULL;
    }
    fclose(w);
    free(text);
    return words;
}

/* O6b: c's words (help_options), with render's added where c's usage takes render's options. */
static char *command_options(const cli_command *c, const cli_command *cmds, size_t n)
{
    char *words = help_options(c);
    if (!words || !strcmp(c->name, "render")) return words;
    char *text = NULL;
    size_t tlen = 0;
    FILE *f = open_memstream(&text, &tlen);
    if (!f) {
        free(words);
        return NULL;
    }
    c->help(f);
    fclose(f);
    const char *every = strstr(text, "every option of cvr render");
    const cli_command *render = NULL;
    for (size_t i = 0; i < n; i++)
        if (!strcmp(cmds[i].name, "render")) render = &cmds[i];
    if (!strstr(text, "GRID-AND-RENDER-OPTIONS") || !every || !render) {
        free(text);
        return words;
    }
    /* the options not taken: the "--word"s after "except", newlines read as spaces */
    char *no = NULL, *more = NULL, *all = NULL;
    size_t nlen = 0, alen = 0;
    const char *ex = strstr(every, "except ");
    size_t exlen = ex ? strcspn(ex, ";(") : 0;
    char *seg = malloc(exlen + 1);
    FILE *w = seg ? open_memstream(&no, &nlen) : NULL;
    if (!w) {
        free(seg);
        free(text);
        free(words);
        return NULL;
    }
    for (size_t i = 0; i < exlen; i++) seg[i] = ex[i] == '\n' ? ' ' : ex[i];
    seg[exlen] = '\0';
    fputc(' ', w);
    add_tokens(w, &no, seg, exlen);
    fclose(w);
    free(seg);
    free(text);
    more = help_options(render);
    FILE *a = more && no ? open_memstream(&all, &alen) : NULL;
    if (!a) {
        free(no);
        free(more);
        free(words);
        return NULL;
    }
    fputs(words, a);
    for (char *t = strtok(more, " "); t; t = strtok(NULL, " ")) {
        fflush(a); /* all holds what was written */
        char have[96]; /* already c's own, or not taken */
        snprintf(have, sizeof have, " %s", t);
        size_t hl = strlen(have);
        int dup = 0;
        for (const char *q = all; q && (q = strstr(q, have)); q++)
            if (q[hl] == ' ' || q[hl] == '\0') dup = 1;
        for (const char *q = no; !dup && (q = strstr(q, have)); q++)
            if (q[hl] == ' ' || q[hl] == '\0') dup = 1;
        if (!dup) fprintf(a, " %s", t);
    }
    fclose(a);
    free(no);
    free(more);
    free(words);
    return all;
}

int cli_print_completion(FILE *out, const cli_command *cmds, size_t n)
{
    fprintf(out, "# bash completion for cvr %s, written by `cvr --completion bash` from `cvr help`\n"
                 "_cvr() {\n"
                 "    local cur=${COMP_WORDS[COMP_CWORD]} cmd=${COMP_WORDS[1]} opts\n"
                 "    if [ \"$COMP_CWORD\" -eq 1 ]; then\n"
                 "        COMPREPLY=($(compgen -W \"",
            cvr_version_string());
    for (size_t i = 0; i < n; i++) fprintf(out, "%s ", cmds[i].name);
    fprintf(out, "help --help -h --version -V --completion\" -- \"$cur\"))\n"
                 "        return\n"
                 "    fi\n"
                 "    case $cmd in\n"
                 "    help)\n"
                 "        [ \"$COMP_CWORD\" -eq 2 ] && COMPREPLY=($(compgen -W \"");
    for (size_t i = 0; i < n; i++) fprintf(out, "%s ", cmds[i].name);
    fprintf(out, "help\" -- \"$cur\"))\n"
                 "        return ;;\n"
                 "    --completion) COMPREPLY=($(compgen -W \"bash\" -- \"$cur\")); return ;;\n");
    for (size_t i = 0; i < n; i++) {
        char *w = command_options(&cmds[i], cmds, n);
        if (!w) return -1;
        fprintf(out, "    %s) opts=\"%s\" ;;\n", cmds[i].name, w);
        free(w);
    }
    fprintf(out, "    *) return ;;\n"
                 "    esac\n"
                 "    if [[ $cur == -* ]]; then\n"
                 "        COMPREPLY=($(compgen -W \"$opts\" -- \"$cur\"))\n"
                 "    else\n"
                 "        COMPREPLY=($(compgen -f -- \"$cur\"))\n"
                 "    fi\n"
                 "}\n"
                 "complete -o filenames -F _cvr cvr\n");
    return 0;
}
