/* test_study.c — cvr/study.h: the columns and rows of a small study of each kind, rows with a
 * reason for the cases that cannot run, --jobs 2 equal to --jobs 1 and shards merging to the
 * unsharded result (timing columns excluded), the SVG plots parse as XML and hold the expected
 * series, the measured claims (smaller cells lose more fragments in 8 bits; k_max scales with
 * the opacity; exact beats linear on thick cells), and every bad option or merge refused. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "cvr.h"
#include "support/testutil.h"
#include "support/xmlcheck.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

static cvr_ctx *ctx;

static int setup(void **state)
{
    (void)state;
    return cvr_ctx_create(&ctx) == CVR_OK ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    cvr_ctx_destroy(ctx);
    return 0;
}

/* a study of `kind` with the options "key=value" (NULL-terminated), run */
static cvr_study *run_study(const char *kind, const char *const *opts)
{
    cvr_study *s = NULL;
    assert_int_equal(cvr_study_create(ctx, kind, &s), CVR_OK);
    for (size_t i = 0; opts[i]; i++) {
        char key[64];
        const char *eq = strchr(opts[i], '=');
        assert_non_null(eq);
        memcpy(key, opts[i], (size_t)(eq - opts[i]));
        key[eq - opts[i]] = '\0';
        if (cvr_study_set(s, key, eq + 1) != CVR_OK) fail_msg("%s: %s", opts[i], cvr_ctx_errmsg(ctx));
    }
    if (cvr_study_run(s, NULL, NULL) != CVR_OK) fail_msg("run: %s", cvr_ctx_errmsg(ctx));
    return s;
}

static long col(const cvr_study *s, const char *name)
{
    for (size_t i = 0; i < cvr_study_num_columns(s); i++)
        if (!strcmp(cvr_study_column(s, i), name)) return (long)i;
    fail_msg("no column %s", name);
    return -1;
}

static double num(const cvr_study *s, size_t row, const char *name)
{
    const char *v = cvr_study_value(s, row, (size_t)col(s, name));
    assert_non_null(v);
    char *end;
    double d = strtod(v, &end);
    if (*end || end == v) fail_msg("row %zu %s: '%s' is not a number", row, name, v);
    return d;
}

static const char *txt(const cvr_study *s, size_t row, const char *name)
{
    return cvr_study_value(s, row, (size_t)col(s, name));
}

/* the rows of a results.csv with the timing columns (names ending in _s) blanked */
static char *csv_without_timings(const char *path)
{
    size_t len;
    char *t = (char *)tu_read_file(path, &len);
    assert_non_null(t);
    t[len] = '\0';
    int timing[128] = {0};
    char *out = malloc(len + 1);
    size_t o = 0;
    int field = 0, header = 1;
    const char *start = t;
    for (const char *p = t;; p++) {
        if (*p == ',' || *p == '\n' || !*p) { /* the study's numbers and texts here have no quotes */
            size_t n = (size_t)(p - start);
            if (header) {
                timing[field] = n > 2 && start[n - 2] == '_' && start[n - 1] == 's';
            }
            if (!(timing[field] && !header)) {
                memcpy(out + o, start, n);
                o += n;
            }
            if (!*p) break;
            out[o++] = *p;
            field = *p == '\n' ? 0 : field + 1;
            if (*p == '\n') header = 0;
            start = p + 1;
        }
    }
    out[o] = '\0';
    free(t);
    return out;
}

static char *read_text(const char *path)
{
    size_t len;
    char *t = (char *)tu_read_file(path, &len);
    if (t) t[len] = '\0';
    return t;
}

static const char *dirpath(const char *name)
{
    static char buf[4][1024];
    static int k;
    k = (k + 1) & 3;
    snprintf(buf[k], sizeof buf[k], "%s/%s", tu_tmpdir(), name);
    return buf[k];
}

static const char *const methods_opts[] = {"grid=box:3x3x3",
                                           "azimuth=0:90:45",
                                           "size=24x24",
                                           "methods=depthless,incoherent",
                                           "blends=linear,exact",
                                           "framebuffers=u8,f32",
                                           NULL};

static void test_methods_table(void **state)
{
    (void)state;
    cvr_study *s = run_study("methods", methods_opts);
    /* 3 views x 2 methods x 2 blends x 2 framebuffers */
    assert_int_equal(cvr_study_num_cases(s), 24);
    assert_int_equal(cvr_study_num_rows(s), 24);
    assert_string_equal(cvr_study_column(s, 0), "case");
    assert_null(cvr_study_column(s, cvr_study_num_columns(s)));
    assert_null(cvr_study_value(s, 24, 0));
    size_t ok = 0;
    for (size_t r = 0; r < 24; r++) {
        assert_int_equal((long)num(s, r, "case"), (long)r);
        const char *m = txt(s, r, "method"), *b = txt(s, r, "blend"), *f = txt(s, r, "framebuffer");
        const char *st = txt(s, r, "status");
        int can = !(strcmp(m, "depthless") == 0 && strcmp(b, "linear") != 0) && !(strcmp(b, "exact") == 0 && !strcmp(f, "u8"));
        if (can) {
            assert_string_equal(st, "ok");
            ok++;
            double rmse = num(s, r, "rmse");
            assert_true(rmse > 0.0 && rmse < 0.5);
            assert_true(num(s, r, "fragments") > 0);
            assert_true(num(s, r, "ssim") <= 1.0);
            assert_true(fabs(num(s, r, "new_view_s") - num(s, r, "sort_s") - num(s, r, "structures_s") -
                             num(s, r, "render_s")) < 1e-6);
        } else {
            assert_non_null(strstr(st, "CVR_ERR_UNSUPPORTED")); /* a row with the reason, not a crash */
        }
    }
    assert_int_equal(ok, 3 * (2 + 3)); /* per view: depthless linear u8, f32; incoherent linear u8, f32, exact f32 */
    /* the view columns follow TM1/TM2: azimuth 0 and 90 look along an axis, 45 does not */
    assert_true(num(s, 0, "axis_angle") < 1e-9);
    assert_true(fabs(num(s, 8, "azimuth") - 45.0) < 1e-12 && fabs(num(s, 8, "axis_angle") - 45.0) < 1e-9);
    char *sum = NULL;
    assert_int_equal(cvr_study_summary(s, &sum), CVR_OK);
    assert_non_null(strstr(sum, "incoherent"));
    assert_non_null(strstr(sum, "15 ok"));
    /* S1: each series' spread, min/median/max of its rows: incoherent linear u8 over 3 views */
    assert_non_null(strstr(sum, "min/median/max"));
    {
        double v[3];
        size_t nv = 0;
        for (size_t r = 0; r < 24; r++)
            if (!strcmp(txt(s, r, "method"), "incoherent") && !strcmp(txt(s, r, "blend"), "linear") &&
                !strcmp(txt(s, r, "framebuffer"), "u8") && nv < 3)
                v[nv++] = num(s, r, "rmse");
        assert_int_equal(nv, 3);
        for (int i = 0; i < 3; i++)
            for (int j = i + 1; j < 3; j++)
                if (v[j] < v[i]) { double t = v[i]; v[i] = v[j]; v[j] = t; }
        char want[128];
        snprintf(want, sizeof want, "%.4g/%.4g/%.4g", v[0], v[1], v[2]);
        const char *line = strstr(sum, "\nincoherent       linear           u8");
        assert_non_null(line);
        const char *eol = strchr(line + 1, '\n');
        assert_non_null(eol);
        char l[512];
        snprintf(l, sizeof l, "%.*s", (int)(eol - line), line);
        if (!strstr(l, want)) fail_msg("summary line '%s' lacks '%s'", l, want);
    }
    free(sum);
    /* files: CSV, study.txt, plots that parse and name the series */
    const char *d = dirpath("methods1");
    assert_int_equal(cvr_study_write(s, d), CVR_OK);
    char p[1200];
    snprintf(p, sizeof p, "%s/results.csv", d);
    char *csv = read_text(p);
    assert_non_null(csv);
    size_t lines = 0;
    for (char *q = csv; *q; q++) lines += *q == '\n';
    assert_int_equal(lines, 25);
    static const char head[] = "case,view,azimuth,elevation,axis_angle,method,blend,framebuffer,vertex_colour,status,rmse,";
    assert_true(!strncmp(csv, head, sizeof head - 1));
    free(csv);
    snprintf(p, sizeof p, "%s/study.txt", d); /* T5: the summary after the command line */
    char *txtf = read_text(p);
    assert_non_null(txtf);
    assert_non_null(strstr(txtf, "\nsummary study methods: 24 rows"));
    assert_non_null(strstr(txtf, "min/median/max"));
    free(txtf);
    snprintf(p, sizeof p, "%s/error_vs_view_u8.svg", d);
    char *svg = read_text(p), err[256];
    assert_non_null(svg);
    if (!xml_wellformed(svg, err, sizeof err)) fail_msg("%s: %s", p, err);
    assert_int_equal(xml_count(svg, "g", "data-series", "incoherent linear"), 1);
    assert_int_equal(xml_count(svg, "g", "data-series", "depthless linear"), 1);
    assert_int_equal(xml_count(svg, "g", "data-series", "incoherent exact"), 0); /* exact has no u8 row */
    free(svg);
    snprintf(p, sizeof p, "%s/frontier.svg", d);
    svg = read_text(p);
    assert_non_null(svg);
    assert_true(xml_wellformed(svg, err, sizeof err));
    assert_int_equal(xml_count(svg, "g", "data-series", "incoherent exact f32"), 1);
    free(svg);
    for (size_t r = 0; r < 24; r++) assert_string_equal(txt(s, r, "vertex_colour"), "mean"); /* the default */
    cvr_study_destroy(s);
    /* issue 15: --vertex-colours adds a nesting level (rule TM3) and a column; the integral rule
     * is refused with depthless (a row with the reason), runs with incoherent, and the series of
     * the plots name the rule when there are several */
    static const char *const vc_opts[] = {"grid=box:3x3x3", "azimuth=30", "elevation=20", "size=24x24",
                                          "methods=depthless,incoherent", "blends=linear,exact",
                                          "framebuffers=f32", "vertex-colours=mean,integral", NULL};
    s = run_study("methods", vc_opts);
    assert_int_equal(cvr_study_num_rows(s), 8);
    for (size_t r = 0; r < 8; r++) {
        const char *m = txt(s, r, "method"), *b = txt(s, r, "blend"), *v = txt(s, r, "vertex_colour");
        assert_string_equal(v, r % 2 ? "integral" : "mean");
        int can = !strcmp(m, "incoherent") || (!strcmp(b, "linear") && !strcmp(v, "mean"));
        if (can) assert_string_equal(txt(s, r, "status"), "ok");
        else assert_non_null(strstr(txt(s, r, "status"), "CVR_ERR_UNSUPPORTED"));
    }
    /* rows 4..7: incoherent linear mean, integral, exact mean, integral */
    assert_true(num(s, 5, "rmse") != num(s, 4, "rmse"));
    assert_true(num(s, 7, "rmse") != num(s, 6, "rmse"));
    d = dirpath("methods-vc");
    assert_int_equal(cvr_study_write(s, d), CVR_OK);
    snprintf(p, sizeof p, "%s/error_vs_view_f32.svg", d);
    svg = read_text(p);
    assert_non_null(svg);
    assert_true(xml_wellformed(svg, err, sizeof err));
    assert_int_equal(xml_count(svg, "g", "data-series", "incoherent exact vertex_colour=integral"), 1);
    assert_int_equal(xml_count(svg, "g", "data-series", "incoherent linear vertex_colour=mean"), 1);
    free(svg);
    cvr_study_destroy(s);
}

static void test_jobs_and_shards(void **state)
{
    (void)state;
    const char *opts2[16];
    size_t n = 0;
    for (; methods_opts[n]; n++) opts2[n] = methods_opts[n];
    opts2[n] = "jobs=2";
    opts2[n + 1] = "threads=2";
    opts2[n + 2] = NULL;
    cvr_study *a = run_study("methods", methods_opts), *b = run_study("methods", opts2);
    char *da = strdup(dirpath("jobs1")), *db = strdup(dirpath("jobs2"));
    assert_int_equal(cvr_study_write(a, da), CVR_OK);
    assert_int_equal(cvr_study_write(b, db), CVR_OK);
    char pa[1200], pb[1200];
    snprintf(pa, sizeof pa, "%s/results.csv", da);
    snprintf(pb, sizeof pb, "%s/results.csv", db);
    char *ca = csv_without_timings(pa), *cb = csv_without_timings(pb);
    assert_string_equal(ca, cb);
    free(cb);
    /* three shards, merged, equal the whole study */
    const char *dirs[3];
    static char names[3][64];
    for (int k = 0; k < 3; k++) {
        const char *o3[16];
        size_t m = 0;
        for (; methods_opts[m]; m++) o3[m] = methods_opts[m];
        char sh[32];
        snprintf(sh, sizeof sh, "shard=%d/3", k + 1);
        o3[m] = sh;
        o3[m + 1] = NULL;
        cvr_study *s = run_study("methods", o3);
        assert_int_equal(cvr_study_num_rows(s), 8);
        for (size_t r = 0; r < 8; r++) assert_int_equal((long)num(s, r, "case") % 3, k);
        snprintf(names[k], sizeof names[k], "shard%d", k + 1);
        dirs[k] = strdup(dirpath(names[k]));
        assert_int_equal(cvr_study_write(s, dirs[k]), CVR_OK);
        cvr_study_destroy(s);
    }
    const char *dm = dirpath("merged");
    assert_int_equal(cvr_study_merge(ctx, dirs, 3, dm), CVR_OK);
    snprintf(pb, sizeof pb, "%s/results.csv", dm);
    cb = csv_without_timings(pb);
    assert_string_equal(ca, cb);
    free(cb);
    snprintf(pb, sizeof pb, "%s/error_vs_view_f32.svg", dm);
    char *svg = read_text(pb), err[256];
    assert_non_null(svg);
    assert_true(xml_wellformed(svg, err, sizeof err));
    assert_int_equal(xml_count(svg, "g", "data-series", "incoherent exact"), 1);
    free(svg);
    /* what is not a whole set of shards of one study is refused */
    assert_int_equal(cvr_study_merge(ctx, dirs, 2, dm), CVR_ERR_MISMATCH);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "3 shards"));
    const char *twice[3] = {dirs[0], dirs[1], dirs[1]};
    assert_int_equal(cvr_study_merge(ctx, twice, 3, dm), CVR_ERR_MISMATCH);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "same shard"));
    const char *other[3] = {dirs[0], dirs[1], da}; /* da: an unsharded run (1/1) */
    assert_int_equal(cvr_study_merge(ctx, other, 3, dm), CVR_ERR_MISMATCH);
    const char *none[1] = {dirpath("no-such-dir")};
    assert_int_equal(cvr_study_merge(ctx, none, 1, dm), CVR_ERR_IO);
    /* a shard of a study with other options */
    {
        const char *o4[16];
        size_t m = 0;
        for (; methods_opts[m]; m++) o4[m] = methods_opts[m];
        o4[m] = "opacity=2";
        o4[m + 1] = "shard=3/3";
        o4[m + 2] = NULL;
        cvr_study *s = run_study("methods", o4);
        const char *d4 = dirpath("shard3-other");
        assert_int_equal(cvr_study_write(s, d4), CVR_OK);
        cvr_study_destroy(s);
        const char *mixed[3] = {dirs[0], dirs[1], d4};
        assert_int_equal(cvr_study_merge(ctx, mixed, 3, dm), CVR_ERR_MISMATCH);
        assert_non_null(strstr(cvr_ctx_errmsg(ctx), "options"));
    }
    /* a tampered row: a case of another shard */
    {
        snprintf(pa, sizeof pa, "%s/results.csv", dirs[2]);
        char *t = read_text(pa);
        char *nl = strchr(t, '\n');
        assert_non_null(nl);
        nl[1] = '0'; /* case 2 -> 0 (shard 1's) */
        assert_int_equal(tu_write_file(pa, t, strlen(t)), 0);
        free(t);
        assert_int_equal(cvr_study_merge(ctx, dirs, 3, dm), CVR_ERR_MISMATCH);
        assert_non_null(strstr(cvr_ctx_errmsg(ctx), "results.csv:2"));
    }
    for (int k = 0; k < 3; k++) free((void *)dirs[k]);
    free(ca);
    free(da);
    free(db);
    cvr_study_destroy(a);
    cvr_study_destroy(b);
}

static void test_precision(void **state)
{
    (void)state;
    static const char *const opts[] = {"grid=box:3x3x3", "refine=1,4", "opacity=1", "extinction=none", "size=64x64", NULL};
    cvr_study *s = run_study("precision", opts);
    /* 2 refinements x 1 opacity x dither off,on x product round,trunc */
    assert_int_equal(cvr_study_num_rows(s), 8);
    assert_string_equal(txt(s, 0, "grid"), "box:3x3x3");
    assert_string_equal(txt(s, 4, "grid"), "box:9x9x9"); /* TP2: (3-1)*4+1 */
    assert_string_equal(txt(s, 1, "product"), "trunc");
    assert_string_equal(txt(s, 2, "dither"), "on");
    for (size_t r = 0; r < 8; r++) {
        assert_string_equal(txt(s, r, "status"), "ok");
        assert_true(fabs(num(s, r, "lost_fraction") - num(s, r, "lost") / num(s, r, "fragments")) < 1e-9);
    }
    assert_int_equal((long)num(s, 4, "cells"), 512);
    /* refining by 4 makes cells project to about 1/16 of the area (TP3) */
    double ratio = num(s, 0, "mean_cell_area_px") / num(s, 4, "mean_cell_area_px");
    assert_true(ratio > 10.0 && ratio < 20.0);
    /* the paper's remark: smaller cells lose more of what they contribute in 8 bits */
    assert_true(num(s, 4, "lost_fraction") > num(s, 0, "lost_fraction"));
    /* truncation loses more light than rounding */
    assert_true(num(s, 5, "rmse_u8_f32") > num(s, 4, "rmse_u8_f32"));
    const char *d = dirpath("precision");
    assert_int_equal(cvr_study_write(s, d), CVR_OK);
    char p[1200], err[256];
    snprintf(p, sizeof p, "%s/lost_fraction.svg", d);
    char *svg = read_text(p);
    assert_non_null(svg);
    assert_true(xml_wellformed(svg, err, sizeof err));
    assert_int_equal(xml_count(svg, "g", "data-series", "opacity_tf=ramp opacity=1 dither=off product=round"), 1);
    free(svg);
    cvr_study_destroy(s);
    /* refining a grid given without dimensions: rows with the reason */
    static const char *const bad[] = {"grid=box", "refine=2", "opacity=1", "extinction=none", "size=16x16", "dither=off", "product=round", NULL};
    s = run_study("precision", bad);
    assert_int_equal(cvr_study_num_rows(s), 1);
    assert_non_null(strstr(txt(s, 0, "status"), "NAME:NIxNJxNK"));
    cvr_study_destroy(s);
}

static void test_blend(void **state)
{
    (void)state;
    static const char *const opts[] = {"grid=box:3x3x3", "opacity=0.1,10", "blends=linear,exact", "size=32x32", NULL};
    cvr_study *s = run_study("blend", opts);
    /* (single cell, grid) x 2 opacities x 2 blends x f32 */
    assert_int_equal(cvr_study_num_rows(s), 8);
    assert_string_equal(txt(s, 0, "grid"), "box:2x2x2");
    assert_string_equal(txt(s, 4, "grid"), "box:3x3x3");
    for (size_t r = 0; r < 8; r++) assert_string_equal(txt(s, r, "status"), "ok");
    /* TB2: k_max is linear in the opacity scale */
    assert_true(fabs(num(s, 2, "k_max") / num(s, 0, "k_max") - 100.0) < 1e-9);
    /* on thick cells the per-fragment exponential beats the hardware's linear alpha */
    assert_true(num(s, 7, "rmse") < num(s, 6, "rmse"));
    const char *d = dirpath("blend");
    assert_int_equal(cvr_study_write(s, d), CVR_OK);
    char p[1200], err[256];
    snprintf(p, sizeof p, "%s/blend_error.svg", d);
    char *svg = read_text(p);
    assert_non_null(svg);
    assert_true(xml_wellformed(svg, err, sizeof err));
    assert_int_equal(xml_count(svg, "g", "data-series", "box:2x2x2 exact f32"), 1);
    free(svg);
    cvr_study_destroy(s);
}

static void test_bad_options(void **state)
{
    (void)state;
    cvr_study *s = NULL;
    assert_int_equal(cvr_study_create(ctx, "bogus", &s), CVR_ERR_ARG);
    assert_null(s);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "methods, precision or blend"));
    assert_int_equal(cvr_study_create(ctx, NULL, &s), CVR_ERR_ARG);
    assert_int_equal(cvr_study_create(ctx, "methods", NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_study_create(ctx, "methods", &s), CVR_OK);
    static const char *const bad[][2] = {
        {"nope", "1"},          {"views", "-1"},          {"views", "x"},      {"azimuth", "0:90"},
        {"azimuth", "0:90:0"},  {"azimuth", "90:0:10"},   {"azimuth", "0:1e9:1e-3"}, {"methods", "incoherent,foo"},
        {"methods", ""},        {"methods", "incoherent,"}, {"blends", "cubic"}, {"framebuffers", "u16"},
        {"opacity", "0"},       {"opacity", "nan"},       {"size", "0x10"},    {"size", "10"},
        {"shard", "0/2"},       {"shard", "3/2"},         {"shard", "1"},      {"jobs", "0"},
        {"jobs", "1000"},       {"threads", "-1"},        {"unit-distance", "-2"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        cvr_status st = cvr_study_set(s, bad[i][0], bad[i][1]);
        if (st != CVR_ERR_ARG) fail_msg("--%s %s: accepted", bad[i][0], bad[i][1]);
        assert_non_null(strstr(cvr_ctx_errmsg(ctx), bad[i][0]));
    }
    assert_int_equal(cvr_study_set(s, NULL, "1"), CVR_ERR_ARG);
    assert_int_equal(cvr_study_write(s, dirpath("early")), CVR_ERR_STATE);
    /* both a synthetic and a PLOT3D grid */
    assert_int_equal(cvr_study_set(s, "xyz", "/nonexistent.xyz"), CVR_OK);
    assert_int_equal(cvr_study_set(s, "grid", "box:3x3x3"), CVR_OK);
    assert_int_equal(cvr_study_run(s, NULL, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_study_run(s, NULL, NULL), CVR_ERR_STATE);
    assert_int_equal(cvr_study_set(s, "views", "2"), CVR_ERR_STATE);
    cvr_study_destroy(s);
    /* a PLOT3D file that is not there: one row per case with the reason */
    assert_int_equal(cvr_study_create(ctx, "methods", &s), CVR_OK);
    assert_int_equal(cvr_study_set(s, "xyz", "/nonexistent.xyz"), CVR_OK);
    assert_int_equal(cvr_study_set(s, "azimuth", "10"), CVR_OK);
    assert_int_equal(cvr_study_set(s, "methods", "incoherent"), CVR_OK);
    assert_int_equal(cvr_study_set(s, "blends", "linear"), CVR_OK);
    assert_int_equal(cvr_study_set(s, "framebuffers", "u8"), CVR_OK);
    assert_int_equal(cvr_study_run(s, NULL, NULL), CVR_OK);
    assert_int_equal(cvr_study_num_rows(s), 1);
    assert_non_null(strstr(txt(s, 0, "status"), "nonexistent.xyz"));
    cvr_study_destroy(s);
    /* a transfer function that cannot be read stops the study */
    assert_int_equal(cvr_study_create(ctx, "blend", &s), CVR_OK);
    assert_int_equal(cvr_study_set(s, "tf", "/nonexistent.tf"), CVR_OK);
    assert_int_equal(cvr_study_run(s, NULL, NULL), CVR_ERR_IO);
    cvr_study_destroy(s);
    /* help and keys */
    assert_non_null(cvr_study_help("precision"));
    assert_null(cvr_study_help("bogus"));
    assert_string_equal(cvr_study_key("methods", 0), "grid");
    size_t k = 0;
    int have_shard = 0;
    for (const char *key; (key = cvr_study_key("blend", k)); k++) {
        have_shard |= !strcmp(key, "shard");
        const char *arg = NULL;
        assert_non_null(cvr_study_key_help("blend", k, &arg));
        assert_non_null(arg);
    }
    assert_true(have_shard);
    assert_null(cvr_study_key_help("blend", k, NULL));
    cvr_study_destroy(NULL);
}

static void count_progress(void *user, size_t done, size_t total)
{
    size_t *seen = user;
    assert_true(done <= total);
    assert_true(done > seen[0] || seen[0] == 0);
    seen[0] = done;
    seen[1] = total;
}

static void test_progress(void **state)
{
    (void)state;
    cvr_study *s = NULL;
    assert_int_equal(cvr_study_create(ctx, "blend", &s), CVR_OK);
    assert_int_equal(cvr_study_set(s, "opacity", "1,2,3"), CVR_OK);
    assert_int_equal(cvr_study_set(s, "size", "8x8"), CVR_OK);
    assert_int_equal(cvr_study_set(s, "jobs", "2"), CVR_OK);
    size_t seen[2] = {0, 0};
    assert_int_equal(cvr_study_run(s, count_progress, seen), CVR_OK);
    assert_int_equal(seen[1], 24); /* 2 grids x 3 opacities x 4 blends */
    assert_int_equal(seen[0], 24);
    cvr_study_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_methods_table), cmocka_unit_test(test_jobs_and_shards), cmocka_unit_test(test_precision),
        cmocka_unit_test(test_blend),         cmocka_unit_test(test_bad_options),     cmocka_unit_test(test_progress),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
