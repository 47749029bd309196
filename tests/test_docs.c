/* test_docs.c — links that cannot rot: every relative Markdown link and image in README.md and
 * in the .md files of docs/ names a file that exists (relative to the .md file's folder), and
 * every #anchor, in the same file or in another .md, is made by one of that file's headings
 * under GitHub's slug rule (K1-K4 below). Links in fenced code blocks and in inline code are not links. The checker
 * is tested on in-memory documents first, good and bad, so it is seen to fail; then the
 * library examples the README shows must be there verbatim. Runs from the project root. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <ctype.h>
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include "support/testutil.h"

#define PATH_MAX_LEN 1024
#define MAX_SLUGS 1024

/* ---- the documents: a reader gives the text of a .md file and says whether a path exists ---- */
typedef struct doc_fs {
    const char *(*read_md)(void *user, const char *path); /* NUL-terminated text, or NULL */
    int (*exists)(void *user, const char *path);          /* file or folder */
    void *user;
} doc_fs;

/* ---- K1: GitHub's heading slug ----
 * The heading's text as rendered (inline code's backticks and a link's target dropped), in lower
 * case; every character removed except letters, digits, spaces, hyphens and underscores; each
 * space a hyphen. Not ASCII: letters and combining marks are kept (Latin, Greek, Cyrillic, CJK,
 * Hangul; Latin-1, Greek and Cyrillic capitals are lowered), everything else (punctuation such as
 * the em dash, symbols such as § and ×, superscripts) is removed, as GitHub's \p{Word} does. */
static unsigned utf8_next(const char **p)
{
    const unsigned char *s = (const unsigned char *)*p;
    unsigned c = s[0];
    int n = 0;
    if (c < 0x80) n = 0;
    else if ((c & 0xE0) == 0xC0) { c &= 0x1F; n = 1; }
    else if ((c & 0xF0) == 0xE0) { c &= 0x0F; n = 2; }
    else if ((c & 0xF8) == 0xF0) { c &= 0x07; n = 3; }
    else { *p += 1; return 0xFFFD; }
    for (int i = 1; i <= n; i++) {
        if ((s[i] & 0xC0) != 0x80) { *p += i; return 0xFFFD; }
        c = (c << 6) | (s[i] & 0x3F);
    }
    *p += n + 1;
    return c;
}

static size_t utf8_put(unsigned c, char *out)
{
    if (c < 0x80) { out[0] = (char)c; return 1; }
    if (c < 0x800) { out[0] = (char)(0xC0 | (c >> 6)); out[1] = (char)(0x80 | (c & 0x3F)); return 2; }
    if (c < 0x10000) {
        out[0] = (char)(0xE0 | (c >> 12));
        out[1] = (char)(0x80 | ((c >> 6) & 0x3F));
        out[2] = (char)(0x80 | (c & 0x3F));
        return 3;
    }
    out[0] = (char)(0xF0 | (c >> 18));
    out[1] = (char)(0x80 | ((c >> 12) & 0x3F));
    out[2] = (char)(0x80 | ((c >> 6) & 0x3F));
    out[3] = (char)(0x80 | (c & 0x3F));
    return 4;
}

/* a non-ASCII code point GitHub keeps in a slug (a letter or a mark), lowered; 0 when removed */
static unsigned slug_keep(unsigned c)
{
    if (c == 0xAA || c == 0xB5 || c == 0xBA) return c;
    if (c >= 0xC0 && c <= 0xFF && c != 0xD7 && c != 0xF7) return (c <= 0xDE) ? c + 0x20 : c;
    if (c >= 0x100 && c <= 0x2AF) return c;                                /* Latin extended, IPA */
    if (c >= 0x300 && c <= 0x36F) return c;                                /* combining marks */
    if (c >= 0x391 && c <= 0x3A9 && c != 0x3A2) return c + 0x20;           /* Greek capitals */
    if (c >= 0x3AA && c <= 0x3FF && c != 0x3F6) return c;
    if (c >= 0x400 && c <= 0x40F) return c + 0x50;                         /* Cyrillic capitals */
    if (c >= 0x410 && c <= 0x42F) return c + 0x20;
    if (c >= 0x430 && c <= 0x52F) return c;
    if (c >= 0x1E00 && c <= 0x1FFF) return c;                              /* Latin, Greek ext. */
    if ((c >= 0x3040 && c <= 0x30FF) || (c >= 0x3400 && c <= 0x9FFF) || (c >= 0xAC00 && c <= 0xD7AF))
        return c;                                                          /* kana, CJK, Hangul */
    return 0;
}

static void slug_of(const char *heading, char *out, size_t size)
{
    size_t n = 0;
    const char *p = heading;
    while (*p && n + 5 < size) {
        if (*p == ']' && p[1] == '(') { /* a link in the heading: its text stays, its target goes */
            const char *e = strchr(p, ')');
            p = e ? e + 1 : p + 1;
            continue;
        }
        unsigned c = (unsigned char)*p;
        if (c < 0x80) {
            p++;
            if (isalnum((int)c)) out[n++] = (char)tolower((int)c);
            else if (c == ' ') out[n++] = '-';
            else if (c == '-' || c == '_') out[n++] = (char)c;
        } else {
            unsigned k = slug_keep(utf8_next(&p));
            if (k) n += utf8_put(k, out + n);
        }
    }
    out[n] = '\0';
}

/* ---- K2: the anchors of a document: its ATX headings outside fenced code, in order; a slug met
 * before gets -1, -2, ... (GitHub's duplicates). A closing run of #s is not part of the text. ---- */
typedef struct slug_list {
    size_t n;
    char s[MAX_SLUGS][160];   /* the anchors, suffixed */
    char raw[MAX_SLUGS][160]; /* the slugs before the suffix */
} slug_list;

/* 1 when line (up to eol) opens or closes a fenced code block: up to 3 spaces, then ``` or ~~~ */
static int is_fence(const char *line)
{
    int sp = 0;
    while (*line == ' ' && sp < 4) { line++; sp++; }
    return sp < 4 && (strncmp(line, "```", 3) == 0 || strncmp(line, "~~~", 3) == 0);
}

static void anchors_of(const char *text, slug_list *out)
{
    int fenced = 0;
    out->n = 0;
    for (const char *line = text; *line;) {
        const char *eol = strchr(line, '\n');
        size_t len = eol ? (size_t)(eol - line) : strlen(line);
        if (is_fence(line)) fenced = !fenced;
        else if (!fenced && len > 0 && line[0] == '#') {
            size_t h = 0;
            while (h < len && line[h] == '#') h++;
            if (h <= 6 && (h == len || line[h] == ' ' || line[h] == '\t')) {
                char head[512], slug[160];
                size_t a = h, b = len;
                while (a < b && (line[a] == ' ' || line[a] == '\t')) a++;
                while (b > a && (line[b - 1] == ' ' || line[b - 1] == '\t' || line[b - 1] == '\r')) b--;
                size_t c = b; /* a closing sequence: spaces then #s at the end */
                while (c > a && line[c - 1] == '#') c--;
                if (c < b && (c == a || line[c - 1] == ' ')) {
                    b = c;
                    while (b > a && line[b - 1] == ' ') b--;
                }
                if (b - a >= sizeof head) b = a + sizeof head - 1;
                memcpy(head, line + a, b - a);
                head[b - a] = '\0';
                slug_of(head, slug, sizeof slug);
                int dup = 0; /* the suffix: how many earlier headings had the same slug */
                for (size_t i = 0; i < out->n; i++)
                    if (strcmp(out->raw[i], slug) == 0) dup++;
                if (out->n < MAX_SLUGS) {
                    snprintf(out->raw[out->n], sizeof out->raw[0], "%s", slug);
                    if (dup) snprintf(out->s[out->n], sizeof out->s[0], "%.140s-%d", slug, dup);
                    else snprintf(out->s[out->n], sizeof out->s[0], "%s", slug);
                    out->n++;
                }
            }
        }
        line += len + (eol ? 1 : 0);
    }
}

static int has_anchor(const slug_list *l, const char *a)
{
    for (size_t i = 0; i < l->n; i++)
        if (strcmp(l->s[i], a) == 0) return 1;
    return 0;
}

/* ---- K3: paths. A target is taken relative to the folder of the .md file; "." and ".."
 * components are resolved in the text (so "docs/../README.md" is "README.md"), %XX decoded. ---- */
static void percent_decode(const char *in, size_t len, char *out, size_t size)
{
    size_t n = 0;
    for (size_t i = 0; i < len && n + 1 < size; i++) {
        if (in[i] == '%' && i + 2 < len && isxdigit((unsigned char)in[i + 1]) && isxdigit((unsigned char)in[i + 2])) {
            char hex[3] = {in[i + 1], in[i + 2], '\0'};
            out[n++] = (char)strtol(hex, NULL, 16);
            i += 2;
        } else {
            out[n++] = in[i];
        }
    }
    out[n] = '\0';
}

static void resolve(const char *from_md, const char *rel, char *out, size_t size)
{
    char joined[2 * PATH_MAX_LEN];
    const char *slash = strrchr(from_md, '/');
    if (rel[0] == '/') snprintf(joined, sizeof joined, "%s", rel + 1); /* repository root */
    else if (slash) snprintf(joined, sizeof joined, "%.*s/%s", (int)(slash - from_md), from_md, rel);
    else snprintf(joined, sizeof joined, "%s", rel);
    /* split on '/', drop "." and empty parts, let ".." eat the part before it (or stay at the front) */
    const char *part[256];
    size_t plen[256], np = 0;
    for (const char *p = joined; *p;) {
        const char *e = strchr(p, '/');
        size_t l = e ? (size_t)(e - p) : strlen(p);
        if (l == 0 || (l == 1 && p[0] == '.')) {
        } else if (l == 2 && p[0] == '.' && p[1] == '.' && np > 0 && !(plen[np - 1] == 2 && part[np - 1][0] == '.')) {
            np--;
        } else if (np < 256) {
            part[np] = p;
            plen[np++] = l;
        }
        p += l + (e ? 1 : 0);
    }
    size_t n = 0;
    out[0] = '\0';
    for (size_t i = 0; i < np && n + plen[i] + 2 < size; i++) {
        if (i) out[n++] = '/';
        memcpy(out + n, part[i], plen[i]);
        n += plen[i];
        out[n] = '\0';
    }
    if (np == 0) snprintf(out, size, ".");
}

static int ends_with(const char *s, const char *suffix)
{
    size_t a = strlen(s), b = strlen(suffix);
    return a >= b && strcmp(s + a - b, suffix) == 0;
}

/* ---- K4: the links of a document: `](target)` outside fenced code blocks and inline code spans
 * (a run of n backticks up to the next run of exactly n within the paragraph), for [text](target)
 * and ![alt](target) alike. A target ends at the first space (a title may follow) or at the
 * closing parenthesis (nested pairs allowed); <target> loses its brackets. http:, https: and
 * mailto: targets are not checked. check_doc returns the number of broken links and appends one
 * line per broken link to report. ---- */
static int is_external(const char *t)
{
    static const char *const schemes[] = {"http:", "https:", "mailto:"};
    for (size_t i = 0; i < sizeof schemes / sizeof schemes[0]; i++)
        if (strncasecmp(t, schemes[i], strlen(schemes[i])) == 0) return 1;
    return 0;
}

/* the text with fenced blocks blanked (each character but newlines a space), malloc'd */
static char *blank_fences(const char *text)
{
    size_t len = strlen(text);
    char *t = malloc(len + 1);
    assert_non_null(t);
    memcpy(t, text, len + 1);
    int fenced = 0;
    for (char *line = t; *line;) {
        char *eol = strchr(line, '\n');
        size_t l = eol ? (size_t)(eol - line) : strlen(line);
        int fence = is_fence(line);
        if (fence || fenced) memset(line, ' ', l);
        if (fence) fenced = !fenced;
        line += l + (eol ? 1 : 0);
    }
    return t;
}

/* end of the inline code span opened by the n backticks at p, or NULL (a literal backtick run) */
static const char *code_span_end(const char *p, size_t n)
{
    const char *q = p + n;
    while (*q) {
        if (q[0] == '\n') { /* a blank line ends the paragraph */
            const char *r = q + 1;
            while (*r == ' ' || *r == '\t' || *r == '\r') r++;
            if (*r == '\n' || *r == '\0') return NULL;
        }
        if (*q == '`') {
            size_t m = 0;
            while (q[m] == '`') m++;
            if (m == n) return q + m;
            q += m;
        } else {
            q++;
        }
    }
    return NULL;
}

static void add_report(char *report, size_t size, const char *fmt, ...)
{
    size_t n = strlen(report);
    if (n + 1 >= size) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(report + n, size - n, fmt, ap);
    va_end(ap);
}

/* check one target of md_path (at line `lineno`); 0 when it resolves, else 1 and a report line */
static int check_target(const doc_fs *fs, const char *md_path, const char *self_text, const char *target,
                        int lineno, char *report, size_t rsize, int *links)
{
    char file[PATH_MAX_LEN], anchor[256], path[PATH_MAX_LEN];
    const char *hash = strchr(target, '#');
    size_t flen = hash ? (size_t)(hash - target) : strlen(target);
    percent_decode(target, flen, file, sizeof file);
    percent_decode(hash ? hash + 1 : "", hash ? strlen(hash + 1) : 0, anchor, sizeof anchor);
    (*links)++;
    const char *text = self_text;
    if (file[0]) {
        resolve(md_path, file, path, sizeof path);
        if (!fs->exists(fs->user, path)) {
            add_report(report, rsize, "%s:%d: (%s): no file %s\n", md_path, lineno, target, path);
            return 1;
        }
        if (!hash) return 0;
        if (!ends_with(path, ".md")) {
            add_report(report, rsize, "%s:%d: (%s): an anchor into %s, which is not Markdown\n", md_path, lineno,
                       target, path);
            return 1;
        }
        text = fs->read_md(fs->user, path);
        if (!text) {
            add_report(report, rsize, "%s:%d: (%s): %s cannot be read\n", md_path, lineno, target, path);
            return 1;
        }
    } else {
        snprintf(path, sizeof path, "%s", md_path);
    }
    if (!hash) return 0;
    static slug_list slugs;
    anchors_of(text, &slugs);
    if (anchor[0] && has_anchor(&slugs, anchor)) return 0;
    add_report(report, rsize, "%s:%d: (%s): no heading of %s makes #%s\n", md_path, lineno, target, path, anchor);
    return 1;
}

static int check_doc(const doc_fs *fs, const char *md_path, char *report, size_t rsize, int *links)
{
    const char *text = fs->read_md(fs->user, md_path);
    if (!text) {
        add_report(report, rsize, "%s: cannot be read\n", md_path);
        return 1;
    }
    char *t = blank_fences(text);
    int broken = 0, lineno = 1;
    for (const char *p = t; *p; p++) {
        if (*p == '\n') { lineno++; continue; }
        if (*p == '`') {
            size_t n = 0;
            while (p[n] == '`') n++;
            const char *e = code_span_end(p, n);
            const char *stop = e ? e : p + n;
            for (const char *q = p; q < stop; q++) lineno += *q == '\n';
            p = stop - 1;
            continue;
        }
        if (p[0] != ']' || p[1] != '(') continue;
        const char *s = p + 2, *e = s;
        int depth = 0;
        while (*e && *e != '\n' && !(*e == ')' && depth == 0) && *e != ' ') {
            depth += (*e == '(') - (*e == ')');
            e++;
        }
        char target[PATH_MAX_LEN];
        size_t l = (size_t)(e - s);
        if (l >= sizeof target) l = sizeof target - 1;
        memcpy(target, s, l);
        target[l] = '\0';
        if (l >= 2 && target[0] == '<' && target[l - 1] == '>') {
            memmove(target, target + 1, l - 2);
            target[l - 2] = '\0';
        }
        if (!target[0]) {
            add_report(report, rsize, "%s:%d: an empty link target\n", md_path, lineno);
            broken++;
        } else if (!is_external(target)) {
            broken += check_target(fs, md_path, text, target, lineno, report, rsize, links);
        }
        p = e > p ? e - 1 : p;
    }
    free(t);
    return broken;
}

/* ---- the real files ---- */
typedef struct disk_cache {
    size_t n;
    char path[64][PATH_MAX_LEN];
    char *text[64];
} disk_cache;

static const char *disk_read_md(void *user, const char *path)
{
    disk_cache *c = user;
    for (size_t i = 0; i < c->n; i++)
        if (strcmp(c->path[i], path) == 0) return c->text[i];
    size_t len = 0;
    unsigned char *b = tu_read_file(path, &len);
    if (!b) return NULL;
    b[len] = '\0'; /* tu_read_file allocates len + 1 */
    if (c->n < 64) {
        snprintf(c->path[c->n], sizeof c->path[0], "%s", path);
        c->text[c->n++] = (char *)b;
    }
    return (const char *)b;
}

static int disk_exists(void *user, const char *path)
{
    struct stat st;
    (void)user;
    return stat(path, &st) == 0;
}

/* ---- an in-memory folder for the checker's own tests ---- */
typedef struct mem_file {
    const char *path, *text; /* text NULL: a file that is not Markdown */
} mem_file;
typedef struct mem_fs {
    const mem_file *f;
    size_t n;
} mem_fs;

static const mem_file *mem_find(const mem_fs *m, const char *path)
{
    for (size_t i = 0; i < m->n; i++)
        if (strcmp(m->f[i].path, path) == 0) return &m->f[i];
    return NULL;
}
static const char *mem_read_md(void *user, const char *path)
{
    const mem_file *f = mem_find(user, path);
    return f ? f->text : NULL;
}
static int mem_exists(void *user, const char *path)
{
    if (mem_find(user, path)) return 1;
    size_t l = strlen(path); /* a folder: some file lies under it */
    const mem_fs *m = user;
    for (size_t i = 0; i < m->n; i++)
        if (strncmp(m->f[i].path, path, l) == 0 && m->f[i].path[l] == '/') return 1;
    return 0;
}

/* ---- tests of the checker ---- */
static void test_slug_rule(void **state)
{
    (void)state;
    static const char *const cases[][2] = {
        {"Results — the paper's claims, measured", "results--the-papers-claims-measured"},
        {"`cvr raster` — the pipeline alone", "cvr-raster--the-pipeline-alone"},
        {"Multi-pass blending (§3.2): `--blend linear|multipass|exact`",
         "multi-pass-blending-32---blend-linearmultipassexact"},
        {"Quick start (fresh Debian 12)", "quick-start-fresh-debian-12"},
        {"cvr_study_run and CVR_OK", "cvr_study_run-and-cvr_ok"},
        {"Größe × Ölwert ²", "größe--ölwert-"},
        {"Links: [the oracle](oracle.md#x) here", "links-the-oracle-here"},
        {"ΑΒΓ and Жук", "αβγ-and-жук"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char s[160];
        slug_of(cases[i][0], s, sizeof s);
        if (strcmp(s, cases[i][1]) != 0) fail_msg("slug of '%s': '%s', expected '%s'", cases[i][0], s, cases[i][1]);
    }
    /* duplicates, closing #s, fenced "headings" that are not headings, #s that are not headings */
    static slug_list l;
    anchors_of("# Title\n\n## Usage ##\ntext\n```\n# not a heading\n```\n## Usage\n#hashtag\n### Usage\n"
               "####### seven\n## Usage\n",
               &l);
    assert_int_equal(l.n, 5);
    assert_string_equal(l.s[0], "title");
    assert_string_equal(l.s[1], "usage");
    assert_string_equal(l.s[2], "usage-1");
    assert_string_equal(l.s[3], "usage-2");
    assert_string_equal(l.s[4], "usage-3");
}

static void test_resolve(void **state)
{
    (void)state;
    char p[PATH_MAX_LEN];
    resolve("docs/a.md", "../README.md", p, sizeof p);
    assert_string_equal(p, "README.md");
    resolve("docs/a.md", "./b.md", p, sizeof p);
    assert_string_equal(p, "docs/b.md");
    resolve("README.md", "docs/x/../b.md", p, sizeof p);
    assert_string_equal(p, "docs/b.md");
    resolve("docs/a.md", "../../outside.md", p, sizeof p);
    assert_string_equal(p, "../outside.md");
    resolve("README.md", "data/readme/", p, sizeof p);
    assert_string_equal(p, "data/readme");
}

/* Two small documents in memory: every kind of good link passes; then each kind of bad one fails,
 * counted one by one, with a line that names it. */
static const char good_readme[] =
    "# Front\n\nSee [the manual](docs/index.md), [a section](docs/index.md#second-part), "
    "[here](#front), [again](#notes-1),\n"
    "an image ![pic](data/pic.png), a folder [data](data/), [web](https://example.com/x#y),\n"
    "[mail](mailto:a@b.c), [title](docs/index.md \"the index\"), [angle](<docs/index.md>),\n"
    "[space](docs/my%20file.md), `[not a link](nowhere.md)` and ``code with ` [x](gone.md)``.\n\n"
    "```\n[inside a fence](missing.md) and [x](#nothing)\n```\n\n"
    "## Notes\n\n## Notes\n";
static const char good_index[] =
    "# Index\n\nBack to [the front](../README.md#front) and [a picture](../data/pic.png).\n\n"
    "## Second part\n\nA span that wraps `over\n[a line](nowhere.md)` is code.\n";

static void test_checker_passes_good_links(void **state)
{
    (void)state;
    const mem_file files[] = {{"README.md", good_readme}, {"docs/index.md", good_index},
                              {"docs/my file.md", "# My file\n"}, {"data/pic.png", NULL}};
    mem_fs m = {files, sizeof files / sizeof files[0]};
    doc_fs fs = {mem_read_md, mem_exists, &m};
    char report[4096] = "";
    int links = 0;
    int broken = check_doc(&fs, "README.md", report, sizeof report, &links) +
                 check_doc(&fs, "docs/index.md", report, sizeof report, &links);
    if (broken) fail_msg("good links reported broken:\n%s", report);
    assert_int_equal(links, 11); /* 13 links written, 2 external; fenced and code ones are none */
}

static void test_checker_fails_bad_links(void **state)
{
    (void)state;
    static const char bad_readme[] =
        "# Front\n\n"
        "[gone](docs/gone.md)\n"                   /* 1: no such file */
        "[wrong section](docs/index.md#third)\n"   /* 2: no such heading there */
        "[wrong here](#back)\n"                    /* 3: no such heading here */
        "[too many](#notes-2)\n"                   /* 4: only notes and notes-1 exist */
        "![missing picture](data/none.png)\n"      /* 5: images too */
        "[case](#Front)\n"                         /* 6: anchors are lower case */
        "[anchor in a picture](data/pic.png#x)\n"  /* 7: no anchors outside Markdown */
        "[empty]()\n"                              /* 8: an empty target */
        "[ok](docs/index.md#second-part) [ok](https://x.org/#nothing)\n\n"
        "## Notes\n\n## Notes\n";
    static const char bad_index[] = "# Index\n\n## Second part\n\n[up too far](../../README.md)\n"; /* 9 */
    const mem_file files[] = {{"README.md", bad_readme}, {"docs/index.md", bad_index}, {"data/pic.png", NULL}};
    mem_fs m = {files, sizeof files / sizeof files[0]};
    doc_fs fs = {mem_read_md, mem_exists, &m};
    char report[4096] = "";
    int links = 0;
    int broken = check_doc(&fs, "README.md", report, sizeof report, &links);
    assert_int_equal(broken, 8);
    broken += check_doc(&fs, "docs/index.md", report, sizeof report, &links);
    assert_int_equal(broken, 9);
    static const char *const expect[] = {
        "README.md:3: (docs/gone.md): no file docs/gone.md",
        "README.md:4: (docs/index.md#third): no heading of docs/index.md makes #third",
        "README.md:5: (#back): no heading of README.md makes #back",
        "README.md:6: (#notes-2): no heading",
        "README.md:7: (data/none.png): no file",
        "README.md:8: (#Front): no heading",
        "README.md:9: (data/pic.png#x): an anchor into data/pic.png, which is not Markdown",
        "README.md:10: an empty link target",
        "docs/index.md:5: (../../README.md): no file ../README.md",
    };
    for (size_t i = 0; i < sizeof expect / sizeof expect[0]; i++)
        if (!strstr(report, expect[i])) fail_msg("report lacks '%s':\n%s", expect[i], report);
}

/* ---- the project's own documents ---- */
static void test_links_resolve(void **state)
{
    (void)state;
    static disk_cache cache;
    doc_fs fs = {disk_read_md, disk_exists, &cache};
    static char report[65536];
    report[0] = '\0';
    char docs[64][PATH_MAX_LEN];
    size_t nd = 0;
    snprintf(docs[nd++], sizeof docs[0], "README.md");
    DIR *d = opendir("docs");
    assert_non_null(d);
    for (struct dirent *e; (e = readdir(d)) != NULL;)
        if (e->d_name[0] != '.' && ends_with(e->d_name, ".md") && nd < 64)
            snprintf(docs[nd++], sizeof docs[0], "docs/%s", e->d_name);
    closedir(d);
    assert_true(nd >= 3); /* README.md, docs/README.md and at least one topic */
    int broken = 0, links = 0;
    for (size_t i = 0; i < nd; i++) broken += check_doc(&fs, docs[i], report, sizeof report, &links);
    print_message("checked %d relative links in %zu files\n", links, nd);
    if (broken) fail_msg("%d broken link(s):\n%s", broken, report);
    assert_true(links > 50);
    assert_non_null(disk_read_md(&cache, "docs/README.md")); /* the index exists */
    for (size_t i = 0; i < cache.n; i++) free(cache.text[i]);
    cache.n = 0;
}

/* The C example README and docs/architecture.md show is data/examples/oracle.c, verbatim, in a
 * ```c block (the Python examples are held to the same by python/tests/test_examples.py). */
static void test_examples_verbatim(void **state)
{
    (void)state;
    static const char *const holders[] = {"README.md", "docs/architecture.md"};
    size_t len = 0;
    unsigned char *ex = tu_read_file("data/examples/oracle.c", &len);
    assert_non_null(ex);
    while (len > 0 && ex[len - 1] == '\n') len--;
    ex[len] = '\0';
    size_t need = len + 16;
    char *block = malloc(need);
    assert_non_null(block);
    snprintf(block, need, "```c\n%s\n```", (const char *)ex);
    for (size_t i = 0; i < sizeof holders / sizeof holders[0]; i++) {
        size_t hl = 0;
        unsigned char *h = tu_read_file(holders[i], &hl);
        assert_non_null(h);
        h[hl] = '\0';
        if (!strstr((const char *)h, block)) fail_msg("%s does not hold data/examples/oracle.c verbatim", holders[i]);
        free(h);
    }
    free(block);
    free(ex);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_slug_rule),
        cmocka_unit_test(test_resolve),
        cmocka_unit_test(test_checker_passes_good_links),
        cmocka_unit_test(test_checker_fails_bad_links),
        cmocka_unit_test(test_links_resolve),
        cmocka_unit_test(test_examples_verbatim),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
