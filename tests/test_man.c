/* test_man.c — the man page $CVR_BUILD/cvr.1 (written by tools/man.sh from `cvr --help` and
 * `cvr help COMMAND`): it renders without warnings (man -l, groff -ww), every subcommand of
 * `cvr --help` has its section, every long option of `cvr help CMD` is in that section of the
 * rendered text, no rendered line is wider than 80 columns, the page is reproducible (the same
 * bytes from the same binary, the date from SOURCE_DATE_EPOCH or 1970-01-01), and the search
 * itself can fail (an option that is not there, a prefix, another command's option). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "support/testutil.h"

#define MAX_OPTS 256
#define MAX_CMDS 32

static char out[65536];

static const char *man_page(void)
{
    static char buf[1024];
    const char *b = getenv("CVR_BUILD");
    snprintf(buf, sizeof buf, "%s/cvr.1", (b && *b) ? b : "build");
    return buf;
}

static int have(const char *prog)
{
    char cmd[256];
    snprintf(cmd, sizeof cmd, "command -v %s >/dev/null 2>&1", prog);
    return tu_run(cmd, NULL, 0) == 0;
}

/* a whole file, NUL-terminated (NULL when unreadable) */
static char *slurp(const char *path)
{
    size_t len = 0;
    unsigned char *b = tu_read_file(path, &len);
    if (!b) return NULL;
    b[len] = '\0'; /* tu_read_file allocates len + 1 */
    return (char *)b;
}

/* Run cmd with stdout and stderr to files in the temp dir; *o and *e get their contents. */
static int run_split(const char *cmd, char **o, char **e)
{
    char of[512], ef[512], full[8192 + 1024];
    snprintf(of, sizeof of, "%s/man.out", tu_tmpdir());
    snprintf(ef, sizeof ef, "%s/man.err", tu_tmpdir());
    snprintf(full, sizeof full, "{ %s >'%s' 2>'%s'; }", cmd, of, ef); /* tu_run adds 2>&1 */
    int rc = tu_run(full, NULL, 0);
    *o = slurp(of);
    *e = slurp(ef);
    if (!*o) *o = calloc(1, 1);
    if (!*e) *e = calloc(1, 1);
    assert_non_null(*o);
    assert_non_null(*e);
    return rc;
}

/* The rendered text as plain ASCII for searching: overstrike (X\bX, _\bX) and SGR escapes
 * removed, and the hyphen and minus characters (U+2010, U+2011, U+2212) as '-'. In place. */
static void plain(char *s)
{
    char *w = s;
    for (const char *r = s; *r;) {
        unsigned char c = (unsigned char)*r;
        if (c == '\b') { /* drop the character before it (UTF-8: and its lead bytes) */
            while (w > s && ((unsigned char)w[-1] & 0xC0) == 0x80) w--;
            if (w > s) w--;
            r++;
        } else if (c == 0x1B && r[1] == '[') {
            r += 2;
            while (*r && !(*r >= '@' && *r <= '~')) r++;
            if (*r) r++;
        } else if (c == 0xE2 && (unsigned char)r[1] == 0x80 &&
                   ((unsigned char)r[2] == 0x90 || (unsigned char)r[2] == 0x91)) {
            *w++ = '-';
            r += 3;
        } else if (c == 0xE2 && (unsigned char)r[1] == 0x88 && (unsigned char)r[2] == 0x92) {
            *w++ = '-';
            r += 3;
        } else {
            *w++ = *r++;
        }
    }
    *w = '\0';
}

/* The man page rendered as text (plain()), once: groff when there is one (-Tutf8, line length
 * 78n, the man default), else man -l at 80 columns; NULL when neither is installed. */
static const char *rendered(void)
{
    static char *text;
    if (text) return text;
    char cmd[2048];
    if (have("groff"))
        snprintf(cmd, sizeof cmd, "groff -man -Tutf8 -rLL=78n -P-c -P-b -P-u '%s'", man_page());
    else if (have("man"))
        snprintf(cmd, sizeof cmd, "MANWIDTH=80 MANPAGER=cat PAGER=cat MAN_KEEP_FORMATTING= man -l '%s'",
                 man_page());
    else
        return NULL;
    char *e;
    int rc = run_split(cmd, &text, &e);
    if (rc != 0) fail_msg("%s: exit %d\n%s", cmd, rc, e);
    free(e);
    plain(text);
    if (!strstr(text, "NAME")) fail_msg("%s: no NAME section in the output:\n%s", cmd, text);
    return text;
}

/* The lines of the section titled exactly `title` (a line starting in column 0) up to the next
 * such line: [*b, *e). Returns 0 when there is no such section. */
static int section(const char *text, const char *title, const char **b, const char **e)
{
    size_t tl = strlen(title);
    for (const char *p = text; *p;) {
        const char *nl = strchr(p, '\n');
        size_t len = nl ? (size_t)(nl - p) : strlen(p);
        while (len > tl && p[len - 1] == ' ') len--;
        if (len == tl && !memcmp(p, title, tl)) {
            const char *q = nl ? nl + 1 : p + strlen(p);
            *b = q;
            while (*q && !(q[0] != ' ' && q[0] != '\n')) {
                const char *n2 = strchr(q, '\n');
                q = n2 ? n2 + 1 : q + strlen(q);
            }
            *e = q;
            return 1;
        }
        if (!nl) break;
        p = nl + 1;
    }
    return 0;
}

static int optchar(char c) { return isalnum((unsigned char)c) || c == '-'; }

/* 1 when option `opt` (e.g. "--band") occurs as a whole word in [b, e): not part of a longer
 * option ("--band-cycle") or of a word. */
static int has_option(const char *b, const char *e, const char *opt)
{
    size_t n = strlen(opt);
    for (const char *p = b; p + n <= e; p++) {
        if (memcmp(p, opt, n)) continue;
        if (p > b && optchar(p[-1])) continue;
        if (p + n < e && optchar(p[n])) continue;
        return 1;
    }
    return 0;
}

/* 1 when the section of command `cmd` ("CVR INFO" for info) of the rendered text has `opt`. */
static int section_has(const char *text, const char *cmd, const char *opt)
{
    char title[128];
    snprintf(title, sizeof title, "CVR %s", cmd);
    for (char *t = title; *t; t++) *t = (char)toupper((unsigned char)*t);
    const char *b, *e;
    if (!section(text, title, &b, &e)) return 0;
    return has_option(b, e, opt);
}

/* The distinct long options ("--name") of a help text, in order of appearance. */
static int long_options(const char *help, char opts[][64], int max)
{
    int n = 0;
    for (const char *p = help; *p; p++) {
        if (p[0] != '-' || p[1] != '-' || (p > help && optchar(p[-1]))) continue;
        if (!islower((unsigned char)p[2]) && !isdigit((unsigned char)p[2])) continue;
        size_t len = 2;
        while (optchar(p[len]) && len < 63) len++;
        while (p[len - 1] == '-') len--;
        char o[64];
        memcpy(o, p, len);
        o[len] = '\0';
        int seen = 0;
        for (int i = 0; i < n && !seen; i++) seen = !strcmp(opts[i], o);
        if (!seen && n < max) strcpy(opts[n++], o);
        p += len - 1;
    }
    return n;
}

/* The subcommands `cvr --help` lists ("  NAME   text" lines), without help itself. */
static int commands(char cmds[][32], int max)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "%s --help", tu_cli());
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    int n = 0;
    for (const char *p = out; *p;) {
        const char *nl = strchr(p, '\n');
        if (p[0] == ' ' && p[1] == ' ' && islower((unsigned char)p[2])) {
            size_t len = 0;
            while (islower((unsigned char)p[2 + len])) len++;
            if (p[2 + len] == ' ' && p[3 + len] == ' ' && len < 32 && n < max &&
                !(len == 4 && !memcmp(p + 2, "help", 4))) {
                memcpy(cmds[n], p + 2, len);
                cmds[n++][len] = '\0';
            }
        }
        if (!nl) break;
        p = nl + 1;
    }
    return n;
}

/* `cvr help CMD` into out */
static void help_of(const char *c)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "%s help %s", tu_cli(), c);
    int rc = tu_run(cmd, out, sizeof out);
    if (rc != 0) fail_msg("%s: exit %d\n%s", cmd, rc, out);
}

static void test_renders_cleanly(void **state)
{
    (void)state;
    if (!tu_file_exists(man_page())) fail_msg("no man page %s (make builds it)", man_page());
    int man = have("man"), groff = have("groff");
    if (!man && !groff) {
        print_message("neither man nor groff is installed: the man page is not rendered\n");
        skip();
    }
    char cmd[2048], *o, *e;
    if (man) {
        snprintf(cmd, sizeof cmd, "MANWIDTH=80 MANPAGER=cat PAGER=cat man -l '%s'", man_page());
        int rc = run_split(cmd, &o, &e);
        if (rc != 0 || *e) fail_msg("%s: exit %d, stderr:\n%s", cmd, rc, e);
        if (!strstr(o, "NAME")) fail_msg("%s: no NAME in the output:\n%s", cmd, o);
        free(o);
        free(e);
    }
    if (groff) { /* all warnings on (-ww): what man -l may not show */
        snprintf(cmd, sizeof cmd, "groff -man -Tutf8 -ww '%s'", man_page());
        int rc = run_split(cmd, &o, &e);
        if (rc != 0 || *e) fail_msg("%s: exit %d, stderr:\n%s", cmd, rc, e);
        free(o);
        free(e);
    }
    /* the roff is ASCII: other characters go in as \[uXXXX] (groff reads bytes as Latin-1) */
    char *src = slurp(man_page());
    assert_non_null(src);
    int line = 1;
    for (const char *p = src; *p; p++) {
        if (*p == '\n') line++;
        if ((unsigned char)*p >= 0x80) fail_msg("%s:%d: a non-ASCII byte in the roff", man_page(), line);
    }
    free(src);
}

static void test_every_option_in_its_section(void **state)
{
    (void)state;
    const char *text = rendered();
    if (!text) {
        print_message("neither groff nor man is installed: the man page is not rendered\n");
        skip();
    }
    char cmds[MAX_CMDS][32];
    int nc = commands(cmds, MAX_CMDS);
    assert_true(nc >= 6); /* info raster render raycast order diff */
    static char opts[MAX_OPTS][64];
    char missing[8192] = "";
    size_t ml = 0;
    int checked = 0;
    for (int c = 0; c < nc; c++) {
        help_of(cmds[c]);
        int no = long_options(out, opts, MAX_OPTS);
        if (no == 0) fail_msg("cvr help %s: no long options found", cmds[c]);
        char title[64];
        snprintf(title, sizeof title, "CVR %.31s", cmds[c]);
        for (char *t = title; *t; t++) *t = (char)toupper((unsigned char)*t);
        const char *b, *e;
        if (!section(text, title, &b, &e)) fail_msg("no section '%s' in the rendered man page", title);
        for (int i = 0; i < no; i++, checked++)
            if (!has_option(b, e, opts[i]) && ml < sizeof missing - 128)
                ml += (size_t)snprintf(missing + ml, sizeof missing - ml, " %s %s;", cmds[c], opts[i]);
    }
    if (ml) fail_msg("long options of cvr help missing from their man page section:%s", missing);
    assert_true(checked > 50);
}

/* The search above can fail: an option that is nowhere, a prefix of one that is there, a
 * section that does not exist, and options of one command looked for in another's section. */
static void test_search_can_fail(void **state)
{
    (void)state;
    const char *text = rendered();
    if (!text) skip();
    assert_true(section_has(text, "render", "--band"));
    assert_true(section_has(text, "render", "--band-cycle"));
    assert_false(section_has(text, "render", "--ban"));
    assert_false(section_has(text, "render", "--no-such-option"));
    assert_false(section_has(text, "no-such-command", "--json"));
    /* diff's options that info's help does not have are not in info's section */
    static char dopts[MAX_OPTS][64], iopts[MAX_OPTS][64];
    help_of("diff");
    int nd = long_options(out, dopts, MAX_OPTS);
    help_of("info");
    int ni = long_options(out, iopts, MAX_OPTS);
    int foreign = 0;
    for (int d = 0; d < nd; d++) {
        int in_info = 0;
        for (int i = 0; i < ni && !in_info; i++) in_info = !strcmp(dopts[d], iopts[i]);
        if (in_info) continue;
        foreign++;
        assert_true(section_has(text, "diff", dopts[d]));
        if (section_has(text, "info", dopts[d]))
            fail_msg("%s (of cvr diff) found in the CVR INFO section", dopts[d]);
    }
    assert_true(foreign >= 2); /* --threshold, --heatmap, ... */
}

/* Usage lines are broken to fit, option texts filled: nothing wider than 80 columns. */
static void test_fits_80_columns(void **state)
{
    (void)state;
    const char *text = rendered();
    if (!text) skip();
    int line = 1;
    for (const char *p = text; *p; line++) {
        const char *nl = strchr(p, '\n');
        size_t len = nl ? (size_t)(nl - p) : strlen(p), cols = 0;
        for (size_t i = 0; i < len; i++) cols += ((unsigned char)p[i] & 0xC0) != 0x80;
        if (cols > 80) fail_msg("rendered line %d is %zu columns:\n%.*s", line, cols, (int)len, p);
        if (!nl) break;
        p = nl + 1;
    }
}

/* tools/man.sh gives the same bytes from the same binary, dated by SOURCE_DATE_EPOCH (never
 * today), and the built page is what it gives now (apart from the date). */
static void test_reproducible(void **state)
{
    (void)state;
    if (!tu_file_exists("tools/man.sh")) {
        print_message("tools/man.sh not found (tests run from the project root)\n");
        skip();
    }
    char *built = slurp(man_page());
    assert_non_null(built);
    /* the version from the built page's .TH line: "cvr X.Y.Z" */
    const char *v = strstr(built, "\"cvr ");
    assert_non_null(v);
    char version[64];
    assert_int_equal(sscanf(v + 5, "%63[^\"]", version), 1);
    char cmd[8192], *a, *b, *e;
    snprintf(cmd, sizeof cmd, "SOURCE_DATE_EPOCH=0 sh tools/man.sh '%s' '%s'", tu_cli(), version);
    assert_int_equal(run_split(cmd, &a, &e), 0);
    free(e);
    snprintf(cmd, sizeof cmd, "SOURCE_DATE_EPOCH=0 sh tools/man.sh '%s' '%s'", tu_cli(), version);
    assert_int_equal(run_split(cmd, &b, &e), 0);
    free(e);
    assert_string_equal(a, b);
    if (!strstr(a, "\n.TH CVR 1 \"1970-01-01\" ")) fail_msg("SOURCE_DATE_EPOCH=0 but:\n%.200s", a);
    free(b);
    snprintf(cmd, sizeof cmd, "SOURCE_DATE_EPOCH=1000000000 sh tools/man.sh '%s' '%s'", tu_cli(), version);
    assert_int_equal(run_split(cmd, &b, &e), 0);
    free(e);
    if (!strstr(b, "\n.TH CVR 1 \"2001-09-09\" ")) fail_msg("SOURCE_DATE_EPOCH=1000000000 but:\n%.200s", b);
    free(b);
    /* the built page, its .TH line aside */
    const char *ta = strstr(a, "\n.TH "), *tb = strstr(built, "\n.TH ");
    assert_non_null(ta);
    assert_non_null(tb);
    const char *ra = strchr(ta + 1, '\n'), *rb = strchr(tb + 1, '\n');
    assert_non_null(ra);
    assert_non_null(rb);
    if ((ta - a) != (tb - built) || memcmp(a, built, (size_t)(ta - a)) || strcmp(ra, rb))
        fail_msg("%s is not what tools/man.sh writes from %s now (rebuild it)", man_page(), tu_cli());
    free(a);
    free(built);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_renders_cleanly), cmocka_unit_test(test_every_option_in_its_section),
        cmocka_unit_test(test_search_can_fail), cmocka_unit_test(test_fits_80_columns),
        cmocka_unit_test(test_reproducible),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
