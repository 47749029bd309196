/* test_cli_conventions.c — the Unix conventions of every cvr subcommand (issue 33 item 6, rules
 * O1-O6 of tools/cvr/cli_opts.c): -h, --help and `cvr help CMD` print the same usage on stdout
 * (exit 0), `cvr help help`, --version; unknown options, abbreviations and missing arguments
 * refused with exit 2 and one message under one "cvr CMD: " prefix; "--" ends the options; "-"
 * reads standard input and `-o -` writes standard output, the bytes the file output has; the bash
 * completion script completes commands and options. The subcommands are read from `cvr --help`,
 * so a new one is checked with no change here (one whose first words are not options is given
 * them in `lead` below). */
#define _DEFAULT_SOURCE /* realpath */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "cvr.h"
#include "support/testutil.h"

TU_STARTS_THREADS; /* cvr render's --threads default is every core */

static char out[1 << 17];

/* the CLI by its absolute path: commands run in the test's folder (CVR_BUILD may be relative) */
static const char *cli(void)
{
    static char abs_path[4096];
    if (!abs_path[0] && !realpath(tu_cli(), abs_path)) snprintf(abs_path, sizeof abs_path, "%s", tu_cli());
    return abs_path;
}

static int run(const char *fmt, ...)
{
    char args[4096], cmd[8192];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(args, sizeof args, fmt, ap);
    va_end(ap);
    /* TMPDIR: a folder of the test's own, where cvr copies standard input and output (F3) */
    snprintf(cmd, sizeof cmd, "cd '%s' && mkdir -p sp && (export TMPDIR='%s/sp'; '%s' %s)", tu_tmpdir(), tu_tmpdir(),
             cli(), args);
    return tu_run(cmd, out, sizeof out);
}

static void has(const char *s)
{
    if (!strstr(out, s)) fail_msg("expected '%s' in output:\n%s", s, out);
}

/* the subcommands `cvr --help` lists ("  NAME  summary"), help excluded */
static int commands(char names[][32], int max)
{
    assert_int_equal(run("--help"), 0);
    int n = 0;
    for (const char *p = out; p && *p && n < max; p = strchr(p, '\n'), p = p ? p + 1 : NULL) {
        char w[32];
        if (p[0] == ' ' && p[1] == ' ' && sscanf(p + 2, "%31[a-z] ", w) == 1 && strcmp(w, "help") &&
            p[2 + strlen(w)] == ' ')
            snprintf(names[n++], 32, "%s", w);
    }
    assert_true(n >= 10);
    return n;
}

/* the words a subcommand needs before its options: an action, a kind, a pixel */
static const char *lead(const char *cmd)
{
    if (!strcmp(cmd, "pick")) return "1 2 --grid ogrid:5x5x3";
    if (!strcmp(cmd, "study")) return "methods";
    if (!strcmp(cmd, "tf")) return "export";
    return "";
}

static void test_help_everywhere(void **state)
{
    (void)state;
    static char first[sizeof out];
    char names[32][32];
    int n = commands(names, 32);
    for (int i = 0; i < n; i++) {
        const char *c = names[i];
        /* stdout only: (... 2>/dev/null) */
        assert_int_equal(run("help %s 2>/dev/null", c), 0);
        memcpy(first, out, sizeof out);
        char want[2048];
        snprintf(want, sizeof want, "usage: cvr %s", c);
        if (strncmp(first, want, strlen(want))) fail_msg("cvr help %s starts:\n%.200s", c, first);
        const char *forms[] = {"%s -h 2>/dev/null", "%s --help 2>/dev/null", "%s %s -h 2>/dev/null"};
        for (int f = 0; f < 3; f++) {
            if (f == 2 && !*lead(c)) continue;
            int rc = f == 2 ? run(forms[f], c, lead(c)) : run(forms[f], c);
            if (rc != 0 || strcmp(out, first)) fail_msg("cvr %s (form %d): rc %d, not cvr help %s's text", c, f, rc, c);
        }
        assert_int_equal(run("%s %s --version 2>/dev/null", c, lead(c)), 0);
        if (strncmp(out, "cvr ", 4) || !strstr(out, cvr_version_string())) fail_msg("%s --version: %s", c, out);
    }
    assert_int_equal(run("help help 2>/dev/null"), 0);
    has("usage: cvr help");
    assert_int_equal(run("study merge --help 2>/dev/null"), 0);
    has("usage: cvr study");
    assert_int_equal(run("tf list -h 2>/dev/null"), 0);
    has("usage: cvr tf");
    assert_int_equal(run("help frobnicate"), 2);
    has("cvr help: unknown command 'frobnicate'");
    assert_int_equal(run("frobnicate"), 2);
    assert_string_equal(out, "cvr: unknown command 'frobnicate' (try cvr --help)\n");
}

/* one line, "cvr CMD: " once, then `rest` */
static void one_message(const char *cmd, const char *rest)
{
    char want[256];
    snprintf(want, sizeof want, "cvr %s: %s", cmd, rest);
    if (strncmp(out, want, strlen(want))) fail_msg("expected '%s...', got:\n%s", want, out);
    char twice[128];
    snprintf(twice, sizeof twice, "%s: %s:", cmd, cmd);
    if (strstr(out, twice) || strchr(out, '\n') != out + strlen(out) - 1) fail_msg("not one message:\n%s", out);
}

static void test_refusals(void **state)
{
    (void)state;
    char names[32][32];
    int n = commands(names, 32);
    for (int i = 0; i < n; i++) {
        const char *c = names[i], *l = lead(c);
        assert_int_equal(run("%s %s --frobnicate", c, l), 2);
        one_message(c, "unknown option '--frobnicate'");
        assert_int_equal(run("%s %s --frobnicate=1", c, l), 2);
        one_message(c, "unknown option '--frobnicate'");
        /* O2: no abbreviation, not even of --help */
        assert_int_equal(run("%s %s --hel", c, l), 2);
        one_message(c, "unknown option '--hel'");
        assert_int_equal(run("%s %s --max-file-bytes", c, l), 2);
        one_message(c, "missing argument for --max-file-bytes");
        /* O4: after "--" nothing is an option: --help is a word these commands do not take */
        if (strcmp(c, "diff") && strcmp(c, "raster") && strcmp(c, "tf")) {
            assert_int_equal(run("%s %s -- --help", c, l), 2);
            one_message(c, "unexpected argument '--help'");
        }
    }
    assert_int_equal(run("render --grid ogrid:5x5x3 --method incoherent -o x.png --size"), 2);
    one_message("render", "missing argument for --size");
    assert_int_equal(run("render --grid ogrid:5x5x3 --si 8x8 --method incoherent -o x.png"), 2);
    one_message("render", "unknown option '--si'");
    assert_int_equal(run("render --grid ogrid:5x5x3 --stats=yes --method incoherent -o x.png"), 2);
    one_message("render", "option '--stats' takes no argument");
    assert_int_equal(run("render --grid ogrid:5x5x3 --method incoherent -q -o x.png"), 2);
    one_message("render", "unknown option '-q'");
    assert_int_equal(run("order --grid ogrid:5x5x3 --verif faces"), 2);
    one_message("order", "unknown option '--verif'");
    assert_int_equal(run("study methods --max-frobnicate 7 -o st"), 2);
    assert_int_equal(run("study merge a b --frob -o c"), 2);
    one_message("study merge", "unknown option '--frob'");
    assert_int_equal(run("study merge a b -o"), 2);
    one_message("study merge", "missing argument for -o");
    assert_int_equal(run("study methods -o -"), 2);
    one_message("study", "-o -: a study is a folder");
    /* "--" before positional words that look like options */
    assert_int_equal(run("diff -- -a.png -b.png"), 2);
    has("-a.png");
    assert_int_equal(run("tf export -- -t.json"), 0);
    char p[4096];
    snprintf(p, sizeof p, "%s/-t.json", tu_tmpdir());
    assert_true(tu_file_exists(p));
    remove(p);
}

static unsigned char *file(const char *name, size_t *len)
{
    char p[4096];
    snprintf(p, sizeof p, "%s/%s", tu_tmpdir(), name);
    unsigned char *b = tu_read_file(p, len);
    if (!b) fail_msg("cannot read %s", p);
    return b;
}

static void rm(const char *name)
{
    char p[4096];
    snprintf(p, sizeof p, "%s/%s", tu_tmpdir(), name);
    remove(p);
}

static void same_bytes(const char *a, const char *b)
{
    size_t la, lb;
    unsigned char *x = file(a, &la), *y = file(b, &lb);
    if (la != lb || memcmp(x, y, la)) fail_msg("%s (%zu bytes) and %s (%zu bytes) differ", a, la, b, lb);
    free(x);
    free(y);
}

static void test_standard_streams(void **state)
{
    (void)state;
    const char *g = "--grid ogrid:9x17x5 --size 64x48 --method incoherent --threads 1";
    /* -o - is the file's bytes, and a PNG (its signature and IHDR; decoded by cvr diff) */
    assert_int_equal(run("render %s -o f.png", g), 0);
    assert_int_equal(run("render %s --stats -o - > s.png", g), 0);
    has("stats:"); /* what render prints went to stderr */
    has("wrote: standard output (64x48, incoherent, u8 buffer)"); /* not the private copy's name (F3) */
    assert_null(strstr(out, "cvr-stdio"));
    same_bytes("f.png", "s.png");
    size_t len;
    unsigned char *png = file("s.png", &len);
    assert_true(len > 33);
    assert_memory_equal(png, "\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR", 16);
    assert_int_equal((png[16] << 24 | png[17] << 16 | png[18] << 8 | png[19]), 64);
    free(png);
    assert_int_equal(run("render %s -o - | %s diff - f.png --threshold 0", g, cli()), 0);
    has("result: PASS");
    assert_int_equal(run("diff f.png - < s.png"), 0);
    /* a failed render writes nothing to stdout */
    assert_int_equal(run("render --grid ogrid:9x17x5 --method frob -o - 2>/dev/null > bad.png"), 0 + 2);
    free(file("bad.png", &len));
    assert_int_equal((int)len, 0);
    /* one stdin, one stdout */
    assert_int_equal(run("render %s -o - --heatmap - --compare f.png", g), 2);
    has("one output can go to standard output");
    assert_int_equal(run("diff - -"), 2);
    has("standard input can be read once");
    /* PLOT3D from standard input (the reader seeks: a copy, under --max-file-bytes) */
    assert_int_equal(run("convert --grid ogrid:9x17x5 --format plot3d -o g.x"), 0);
    assert_int_equal(run("info --xyz g.x > a.txt"), 0);
    assert_int_equal(run("info --xyz - < g.x > b.txt"), 0);
    size_t la, lb;
    char *ta = (char *)file("a.txt", &la), *tb = (char *)file("b.txt", &lb);
    /* the same report but for its first line, the source's name */
    assert_true(strchr(ta, '\n') && strchr(tb, '\n'));
    assert_string_equal(strchr(ta, '\n'), strchr(tb, '\n'));
    assert_non_null(strstr(ta, "dimensions: 9 x 17 x 5"));
    free(ta);
    free(tb);
    assert_int_equal(run("info --xyz - --max-file-bytes 100 < g.x"), 2);
    has("max_file_bytes");
    assert_int_equal(run("info --grid-file - < g.x"), 0);
    has("dimensions: 9 x 17 x 5");
    /* convert, tf export to stdout: the file's bytes */
    assert_int_equal(run("convert --grid ogrid:9x17x5 -o c.vts"), 0);
    assert_int_equal(run("convert --grid ogrid:9x17x5 -o - > d.vts"), 0);
    has("wrote: standard output (VTK XML");
    same_bytes("c.vts", "d.vts");
    assert_int_equal(run("tf export t.json"), 0);
    assert_int_equal(run("tf export - > u.json"), 0);
    has("wrote: standard output (ParaView preset");
    assert_null(strstr(out, "cvr-stdio"));
    same_bytes("t.json", "u.json");
    assert_int_equal(run("render %s --lost-map - -o w.png > m.png", g), 0);
    has("wrote: w.png (64x48");
    has("wrote: standard output (64x48, lost-fragment map:");
    assert_int_equal(run("render %s --float-out - -o x.png > x.exr", g), 0);
    has("wrote: standard output (64x48, incoherent, f32 buffer)");
    assert_int_equal(run("tf list - < t.json"), 0);
    has("cvr");
    assert_int_equal(run("render %s --tf - -o v.png < t.json", g), 0);
    same_bytes("f.png", "v.png");
    const char *made[] = {"f.png", "s.png", "bad.png", "g.x", "a.txt", "b.txt", "c.vts", "d.vts",
                          "t.json", "u.json", "v.png", "w.png", "m.png", "x.png", "x.exr"};
    for (size_t k = 0; k < sizeof made / sizeof made[0]; k++) rm(made[k]);
    /* the copies of standard input and output are gone, after successes and failures alike */
    char sp[4096];
    snprintf(sp, sizeof sp, "%s/sp", tu_tmpdir());
    DIR *d = opendir(sp);
    assert_non_null(d);
    for (struct dirent *e; (e = readdir(d));)
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) fail_msg("left in TMPDIR: %s", e->d_name);
    closedir(d);
    rmdir(sp);
}

static void test_completion(void **state)
{
    (void)state;
    if (run("--version") || system("command -v bash >/dev/null 2>&1")) skip();
    assert_int_equal(run("--completion bash > cvr.bash"), 0);
    const char *cases[][2] = {{"cvr ren", "render"},       {"cvr render --si", "--size"},
                              {"cvr help ord", "order"},   {"cvr study methods --xy", "--xyz"},
                              {"cvr diff --heatmap-m", "--heatmap-max"}, {"cvr tf export --pre", "--preset"},
                              /* O6b: pick takes render's options, less those it refuses */
                              {"cvr pick 3 3 --si", "--size"},  {"cvr pick 3 3 --max-r", "--max-records"},
                              {"cvr pick 3 3 --stat", ""},      {"cvr pick 3 3 --band-c", ""}};
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        char script[1024];
        snprintf(script, sizeof script,
                 "bash -c 'source ./cvr.bash; COMP_WORDS=(%s); COMP_CWORD=$((${#COMP_WORDS[@]}-1)); _cvr; "
                 "printf \"%%s\\n\" \"${COMPREPLY[@]}\"'",
                 cases[k][0]);
        char cmd[4096];
        snprintf(cmd, sizeof cmd, "cd '%s' && %s", tu_tmpdir(), script);
        assert_int_equal(tu_run(cmd, out, sizeof out), 0);
        char want[64];
        snprintf(want, sizeof want, "%s\n", cases[k][1]);
        if (strcmp(out, want)) fail_msg("completing '%s': got '%s', want '%s'", cases[k][0], out, cases[k][1]);
    }
    /* every option the script offers is one the subcommand takes (not "unknown option") */
    char names[32][32];
    int n = commands(names, 32);
    size_t len;
    char *text = (char *)file("cvr.bash", &len);
    static char seen[8192] = " ";
    for (int i = 0; i < n; i += tu_thin()) {
        char key[64];
        snprintf(key, sizeof key, "\n    %s) opts=\"", names[i]);
        char *p = strstr(text, key);
        if (!p) fail_msg("no completion for %s", names[i]);
        p += strlen(key);
        char *end = strchr(p, '"'), words[4096];
        assert_non_null(end);
        assert_true(end - p < (long)sizeof words);
        memcpy(words, p, (size_t)(end - p));
        words[end - p] = '\0';
        for (char *w = strtok(words, " "); w; w = strtok(NULL, " ")) {
            /* study: an option of one of its kinds */
            const char *kinds[] = {lead(names[i]), "precision", "blend"};
            int nk = strcmp(names[i], "study") ? 1 : 3, refused = 0;
            char bad[128];
            snprintf(bad, sizeof bad, "unknown option '%s'", w);
            /* an option shared by several commands (limits, grid, view) is run once */
            char seen_key[80];
            snprintf(seen_key, sizeof seen_key, " %s ", w);
            if (strstr(seen, seen_key)) continue;
            if (strlen(seen) + strlen(seen_key) < sizeof seen) strcat(seen, seen_key + 1);
            for (int k = 0; k < nk && refused == k; k++) {
                run("%s %s %s </dev/null 2>&1 >/dev/null | head -1", names[i], kinds[k], w);
                refused += strstr(out, bad) != NULL;
            }
            if (refused == nk) fail_msg("completion offers %s %s, which it refuses: %s", names[i], w, out);
        }
    }
    free(text);
    rm("cvr.bash");
    char sp[4096];
    snprintf(sp, sizeof sp, "%s/sp", tu_tmpdir());
    rmdir(sp);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_help_everywhere),
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_standard_streams),
        cmocka_unit_test(test_completion),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
