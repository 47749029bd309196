/* test_abi.c — the library's binary interface as an embedder sees it: libcvr.so exports exactly
 * the public API declared in include/ (no internal cvr__ helpers, nothing else: Makefile rule
 * D3), carries the soname libcvr.so.MAJOR, and every public header compiles on its own as C11
 * and as C++. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cvr.h"
#include "support/testutil.h"

#define MAXNAMES 1024
typedef struct names {
    int n;
    char *v[MAXNAMES];
} names;

static void names_add(names *s, const char *p, size_t len)
{
    for (int i = 0; i < s->n; i++)
        if (strlen(s->v[i]) == len && !strncmp(s->v[i], p, len)) return;
    assert_true(s->n < MAXNAMES);
    s->v[s->n] = malloc(len + 1);
    assert_non_null(s->v[s->n]);
    memcpy(s->v[s->n], p, len);
    s->v[s->n][len] = '\0';
    s->n++;
}

static int names_has(const names *s, const char *p)
{
    for (int i = 0; i < s->n; i++)
        if (!strcmp(s->v[i], p)) return 1;
    return 0;
}

static void names_free(names *s)
{
    for (int i = 0; i < s->n; i++) free(s->v[i]);
    s->n = 0;
}

static const char *build_dir(void)
{
    const char *b = getenv("CVR_BUILD");
    return (b && *b) ? b : "build";
}

/* The public names a header declares: every cvr_ identifier followed by '(' (a function) and
 * every cvr_ identifier on an `extern` line (an object), outside comments and preprocessor
 * lines. Types (cvr_grid, cvr_status) are never followed by '(' in a declaration. */
static void header_names(const char *text, names *out)
{
    size_t n = strlen(text);
    char *t = malloc(n + 1);
    assert_non_null(t);
    /* blank out comments and preprocessor lines, keeping newlines */
    size_t j = 0;
    int bol = 1;
    for (size_t i = 0; i < n;) {
        if (text[i] == '/' && i + 1 < n && text[i + 1] == '*') {
            const char *e = strstr(text + i + 2, "*/");
            size_t end = e ? (size_t)(e - text) + 2 : n;
            for (; i < end; i++) t[j++] = text[i] == '\n' ? '\n' : ' ';
            continue;
        }
        if (text[i] == '/' && i + 1 < n && text[i + 1] == '/') {
            while (i < n && text[i] != '\n') { t[j++] = ' '; i++; }
            continue;
        }
        if (bol && text[i] == '#') {
            /* a directive, with its backslash continuations */
            while (i < n && !(text[i] == '\n' && text[i - 1] != '\\')) { t[j++] = text[i] == '\n' ? '\n' : ' '; i++; }
            continue;
        }
        if (text[i] == '\n') bol = 1;
        else if (!isspace((unsigned char)text[i])) bol = 0;
        t[j++] = text[i++];
    }
    t[j] = '\0';
    for (char *p = t; (p = strstr(p, "cvr_")) != NULL;) {
        if (p > t && (isalnum((unsigned char)p[-1]) || p[-1] == '_')) { p += 4; continue; }
        char *e = p;
        while (isalnum((unsigned char)*e) || *e == '_') e++;
        char *q = e;
        while (*q == ' ' || *q == '\t' || *q == '\n') q++;
        /* the line p is on, for `extern` */
        char *ls = p;
        while (ls > t && ls[-1] != '\n') ls--;
        while (*ls == ' ') ls++;
        int is_extern = !strncmp(ls, "extern ", 7) && strncmp(ls, "extern \"C\"", 10) != 0;
        if (*q == '(' || is_extern) names_add(out, p, (size_t)(e - p));
        p = e;
    }
    free(t);
}

static void public_names(names *out)
{
    char out_ls[65536];
    assert_int_equal(tu_run("ls include/cvr.h include/cvr/*.h", out_ls, sizeof out_ls), 0);
    int headers = 0;
    for (char *line = strtok(out_ls, "\n"); line; line = strtok(NULL, "\n")) {
        size_t len;
        unsigned char *txt = tu_read_file(line, &len);
        assert_non_null(txt);
        txt[len] = '\0';
        header_names((const char *)txt, out);
        free(txt);
        headers++;
    }
    assert_true(headers >= 19);
}

/* The dynamic symbols libcvr.so defines (version tags like @@CVR_0 cut; the version node
 * itself, type A, skipped). */
static void exported_names(names *out)
{
    static char buf[1 << 17];
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "nm -D --defined-only %s/libcvr.so", build_dir());
    assert_int_equal(tu_run(cmd, buf, sizeof buf), 0);
    for (char *line = strtok(buf, "\n"); line; line = strtok(NULL, "\n")) {
        char addr[64], type[8], name[512];
        if (sscanf(line, "%63s %7s %511s", addr, type, name) != 3) continue;
        if (!strcmp(type, "A")) continue;
        char *at = strchr(name, '@');
        if (at) *at = '\0';
        names_add(out, name, strlen(name));
    }
}

/* The rule: every exported symbol is cvr_ + a name declared in include/ (so never cvr__). Returns
 * the number of symbols that break it and names the first in *bad. */
static int check_exports(const names *exported, const names *declared, const char **bad)
{
    int nbad = 0;
    for (int i = 0; i < exported->n; i++) {
        const char *s = exported->v[i];
        int ok = !strncmp(s, "cvr_", 4) && s[4] != '_' && s[4] != '\0' && names_has(declared, s);
        if (!ok && nbad++ == 0) *bad = s;
    }
    return nbad;
}

static void test_exports_only_public_api(void **state)
{
    (void)state;
    names decl = {0}, exp = {0};
    public_names(&decl);
    exported_names(&exp);
    assert_true(decl.n > 150);
    const char *bad = NULL;
    int nbad = check_exports(&exp, &decl, &bad);
    if (nbad) fprintf(stderr, "libcvr.so exports %d symbol(s) not in the public API, e.g. %s\n", nbad, bad);
    assert_int_equal(nbad, 0);
    /* and the other way round: every declared function is defined and exported */
    int missing = 0;
    for (int i = 0; i < decl.n; i++)
        if (!names_has(&exp, decl.v[i])) {
            fprintf(stderr, "declared in include/ but not exported: %s\n", decl.v[i]);
            missing++;
        }
    assert_int_equal(missing, 0);
    printf("libcvr.so: %d exported symbols, %d public declarations\n", exp.n, decl.n);
    names_free(&decl);
    names_free(&exp);
}

/* The check itself can fail: an internal helper, a foreign symbol, an undeclared cvr_ name. */
static void test_check_rejects_internal_names(void **state)
{
    (void)state;
    names decl = {0}, exp = {0};
    header_names("/* cvr_in_comment(x) */\n#define CVR_X(a) cvr_in_macro(a)\n"
                 "cvr_status cvr_public(cvr_ctx *ctx);\nextern const int cvr_table[3];\n"
                 "typedef struct cvr_thing cvr_thing;\n",
                 &decl);
    assert_int_equal(decl.n, 2);
    assert_true(names_has(&decl, "cvr_public"));
    assert_true(names_has(&decl, "cvr_table"));
    const char *bad = NULL;
    names_add(&exp, "cvr_public", 10);
    assert_int_equal(check_exports(&exp, &decl, &bad), 0);
    const char *wrong[] = {"cvr__raster_helper", "png_read_info", "cvr_undeclared", "cvr_in_comment", "cvr_in_macro"};
    for (size_t i = 0; i < sizeof wrong / sizeof wrong[0]; i++) {
        names one = {0};
        names_add(&one, wrong[i], strlen(wrong[i]));
        bad = NULL;
        assert_int_equal(check_exports(&one, &decl, &bad), 1);
        assert_string_equal(bad, wrong[i]);
        names_free(&one);
    }
    names_free(&decl);
    names_free(&exp);
}

static void test_soname(void **state)
{
    (void)state;
    char cmd[4096], out[8192], want[64];
    snprintf(cmd, sizeof cmd, "readelf -d %s/libcvr.so", build_dir());
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    snprintf(want, sizeof want, "[libcvr.so.%d]", CVR_VERSION_MAJOR);
    assert_non_null(strstr(out, want));
}

/* Each public header on its own, as strict C11 and as C++ (98 and 11): self-contained, and
 * wrapped for C++ (extern "C", no C-only syntax). */
static void test_headers_compile_alone_c_and_cxx(void **state)
{
    (void)state;
    const char *cc = getenv("CC"), *cxx = getenv("CXX");
    if (!cc || !*cc) cc = "cc";
    if (!cxx || !*cxx) cxx = "c++";
    char list[65536];
    assert_int_equal(tu_run("cd include && ls cvr.h cvr/*.h", list, sizeof list), 0);
    int n = 0;
    for (char *h = strtok(list, "\n"); h; h = strtok(NULL, "\n")) {
        const char *langs[3][2] = {{cc, "-x c -std=c11"}, {cxx, "-x c++ -std=c++98"}, {cxx, "-x c++ -std=c++11"}};
        for (int l = 0; l < 3; l++) {
            char cmd[4096], out[16384];
            snprintf(cmd, sizeof cmd,
                     "printf '#include \"%s\"\\nint cvr_abi_probe;\\n' | %s %s -Wall -Wextra -Wpedantic -Werror "
                     "-fsyntax-only -Iinclude -",
                     h, langs[l][0], langs[l][1]);
            int rc = tu_run(cmd, out, sizeof out);
            if (rc) fprintf(stderr, "%s as %s: %s\n", h, langs[l][1], out);
            assert_int_equal(rc, 0);
        }
        n++;
    }
    assert_true(n >= 19);
    /* the probe can fail: a header that is not C++ */
    char out[4096];
    assert_int_not_equal(tu_run("printf 'static int *p = (void *)0;\\n' | c++ -x c++ -fsyntax-only -Werror -", out, sizeof out), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exports_only_public_api),
        cmocka_unit_test(test_check_rejects_internal_names),
        cmocka_unit_test(test_soname),
        cmocka_unit_test(test_headers_compile_alone_c_and_cxx),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
