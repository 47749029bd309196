/* test_plot_svg.c — the studies' SVG plot writer (src/study/plot_svg.c): well-formed XML (expat,
 * tests/support/xmlcheck.c), the documented structure, every series with its points, nice linear
 * ticks, decades on log axes, escaping, gaps, empty and degenerate data, determinism (also under
 * a German LC_NUMERIC), IO errors and bad arguments. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <float.h>
#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cvr.h"
#include "study/plot_svg.h"
#include "support/testutil.h"
#include "support/xmlcheck.h"

#define SVGNS "http://www.w3.org/2000/svg"

static char *plot(const cvr__plot *p, const cvr__plot_series *s, size_t ns)
{
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    char *doc = NULL;
    cvr_status st = cvr__plot_svg_string(ctx, p, s, ns, &doc);
    if (st != CVR_OK) fprintf(stderr, "plot: %s\n", cvr_ctx_errmsg(ctx));
    assert_int_equal(st, CVR_OK);
    assert_non_null(doc);
    char err[256];
    int ok = xml_wellformed(doc, err, sizeof err);
    if (!ok) fprintf(stderr, "not well-formed: %s\n", err);
    assert_true(ok);
    assert_int_equal(xml_count(doc, "svg", "xmlns", SVGNS), 1);
    assert_int_equal(xml_count(doc, "svg", NULL, NULL), 1);
    assert_int_equal(xml_count(doc, "clipPath", "id", "cvr-plot-area"), 1);
    cvr_ctx_destroy(ctx);
    return doc;
}

/* Coordinate pairs in a points="..." list. */
static int count_pairs(const char *pts)
{
    int n = 0;
    for (const char *p = pts; *p;) {
        while (*p == ' ') p++;
        if (!*p) break;
        n++;
        assert_non_null(strchr(p, ',') ? "" : NULL);
        while (*p && *p != ' ') p++;
    }
    return n;
}

static void test_series_and_points(void **state)
{
    (void)state;
    double x[5] = {0, 1, 2, 3, 4}, y1[5] = {0.1, 0.4, 0.2, 0.9, 0.5}, y2[3] = {0.3, 0.35, 0.8};
    cvr__plot_series s[2] = {{"linear", 5, x, y1}, {"multipass", 3, x, y2}};
    cvr__plot p = {"RMSE against k", "k", "RMSE", "cvr study blend -o out", -1, -1, 0, 0, 0};
    char *doc = plot(&p, s, 2);
    assert_int_equal(xml_count(doc, "svg", "width", "720"), 1);
    assert_int_equal(xml_count(doc, "svg", "height", "480"), 1);
    assert_int_equal(xml_count(doc, "g", "data-series", NULL), 2);
    assert_int_equal(xml_count(doc, "g", "data-series", "linear"), 1);
    assert_int_equal(xml_count(doc, "g", "data-series", "multipass"), 1);
    assert_int_equal(xml_count(doc, "g", "data-points", "5"), 1);
    assert_int_equal(xml_count(doc, "g", "data-points", "3"), 1);
    assert_int_equal(xml_count_in(doc, "g", "data-series", "linear", NULL, "class", "marker"), 5);
    assert_int_equal(xml_count_in(doc, "g", "data-series", "multipass", NULL, "class", "marker"), 3);
    assert_int_equal(xml_count_in(doc, "g", "data-series", "linear", "title", NULL, NULL), 1);
    assert_int_equal(xml_count_in(doc, "g", "data-series", "linear", "polyline", NULL, NULL), 1);
    assert_int_equal(xml_count(doc, "g", "clip-path", "url(#cvr-plot-area)"), 2);
    /* polylines in document order: the first series' first */
    char pts[4096];
    assert_int_equal(xml_attr(doc, "polyline", NULL, NULL, 0, "points", pts, sizeof pts), 1);
    assert_int_equal(count_pairs(pts), 5);
    assert_int_equal(xml_attr(doc, "polyline", NULL, NULL, 1, "points", pts, sizeof pts), 1);
    assert_int_equal(count_pairs(pts), 3);
    /* the legend: one entry per series, the caption, title, axis labels */
    assert_int_equal(xml_count(doc, "g", "class", "legend"), 1);
    assert_int_equal(xml_count(doc, "g", "data-legend", "linear"), 1);
    assert_int_equal(xml_count(doc, "g", "data-legend", "multipass"), 1);
    assert_int_equal(xml_count(doc, "text", "class", "caption"), 1);
    char t[256];
    assert_int_equal(xml_text(doc, "title", 0, t, sizeof t), 1);
    assert_string_equal(t, "RMSE against k");
    assert_int_equal(xml_count(doc, "text", "class", "axis-label"), 2);
    assert_int_equal(xml_count(doc, "text", "class", "no-data"), 0);
    /* linear axes here (0 is in the data) */
    assert_int_equal(xml_count(doc, "g", "data-scale", "linear"), 2);
    /* each series has its own colour */
    char f0[32], f1[32];
    assert_int_equal(xml_attr(doc, "g", "class", "markers", 0, "fill", f0, sizeof f0), 1);
    assert_int_equal(xml_attr(doc, "g", "class", "markers", 1, "fill", f1, sizeof f1), 1);
    assert_string_not_equal(f0, f1);
    /* markers only: no lines */
    p.markers_only = 1;
    char *d2 = plot(&p, s, 2);
    assert_int_equal(xml_count(d2, "polyline", NULL, NULL), 0);
    assert_int_equal(xml_count(d2, NULL, "class", "marker"), 8 + 2); /* the legend's too */
    free(d2);
    free(doc);
}

/* Tick values of one axis ("x-axis" or "y-axis"), in order. */
static int ticks(const char *doc, const char *axis_class, double *v, int max, char labels[][32])
{
    int nx = xml_count_in(doc, "g", "class", "x-axis", "line", "class", "tick");
    int n = xml_count_in(doc, "g", "class", axis_class, "line", "class", "tick");
    int first = strcmp(axis_class, "x-axis") ? nx : 0;
    assert_true(n <= max);
    for (int i = 0; i < n; i++) {
        char b[32];
        assert_int_equal(xml_attr(doc, "line", "class", "tick", first + i, "data-value", b, sizeof b), 1);
        if (labels) strcpy(labels[i], b);
        char *end;
        v[i] = strtod(b, &end);
        assert_true(*end == '\0');
    }
    return n;
}

/* A linear axis's ticks: >= 2, equally spaced by 1, 2 or 5 x 10^n, covering [lo, hi]. */
static void check_linear(const char *doc, const char *axis_class, double lo, double hi)
{
    double v[80];
    char lab[80][32];
    int n = ticks(doc, axis_class, v, 80, lab);
    assert_true(n >= 2);
    assert_true(n <= 16);
    double step = v[1] - v[0];
    assert_true(step > 0);
    double e = floor(log10(step)), m = step / pow(10, e);
    int nice = fabs(m - 1) < 1e-6 || fabs(m - 2) < 1e-6 || fabs(m - 5) < 1e-6 || fabs(m - 10) < 1e-6;
    if (!nice) fprintf(stderr, "%s: step %g (%s .. %s)\n", axis_class, step, lab[0], lab[n - 1]);
    assert_true(nice);
    for (int i = 1; i < n; i++) {
        assert_true(fabs((v[i] - v[i - 1]) - step) <= 1e-6 * step + 1e-9 * fabs(v[i]));
        assert_string_not_equal(lab[i], lab[i - 1]);
    }
    if (isfinite(lo)) {
        assert_true(v[0] <= lo + 1e-9 * fabs(lo) + 1e-300);
        assert_true(v[n - 1] >= hi - 1e-9 * fabs(hi) - 1e-300);
    }
}

static void test_linear_ticks(void **state)
{
    (void)state;
    static const double ranges[][2] = {
        {0, 1}, {0.1, 0.9}, {-3, 17}, {0, 1000}, {12345, 12399}, {-0.002, 0.013}, {1e-9, 3e-9},
        {2e7, 9e7}, {-1, 1}, {0.5, 0.5000001}, {-7.2, -7.1}, {1e-300, 2e-300}, {-1e300, 1e300},
    };
    for (size_t r = 0; r < sizeof ranges / sizeof ranges[0]; r++) {
        double x[3] = {0, 1, 2}, y[3] = {ranges[r][0], (ranges[r][0] + ranges[r][1]) / 2, ranges[r][1]};
        cvr__plot_series s = {"s", 3, x, y};
        cvr__plot p = {"t", "x", "y", NULL, 0, 0, 0, 0, 0};
        char *doc = plot(&p, &s, 1);
        check_linear(doc, "y-axis", y[0], y[2]);
        check_linear(doc, "x-axis", 0, 2);
        assert_int_equal(xml_count_in(doc, "g", "data-series", "s", NULL, "class", "marker"), 3);
        free(doc);
    }
    /* degenerate: one point, all equal, zero */
    static const double same[] = {5, 0, -3e-7, 1e9};
    for (size_t r = 0; r < sizeof same / sizeof same[0]; r++) {
        double x[2] = {same[r], same[r]}, y[2] = {same[r], same[r]};
        for (size_t n = 1; n <= 2; n++) {
            cvr__plot_series s = {"one", n, x, y};
            cvr__plot p = {0};
            p.xlog = p.ylog = -1;
            char *doc = plot(&p, &s, 1);
            check_linear(doc, "x-axis", same[r], same[r]);
            check_linear(doc, "y-axis", same[r], same[r]);
            assert_int_equal(xml_count_in(doc, "g", "data-series", "one", NULL, "class", "marker"), (int)n);
            assert_int_equal(xml_count(doc, "polyline", NULL, NULL), n == 2 ? 1 : 0);
            free(doc);
        }
    }
}

static void test_log_axes(void **state)
{
    (void)state;
    double x[6] = {0.01, 0.1, 1, 10, 100, 1000}, y[6] = {3, 4, 5, 6, 7, 8};
    cvr__plot_series s = {"lost fraction", 6, x, y};
    cvr__plot p = {"log", "area (px)", "fraction", NULL, -1, -1, 0, 0, 0};
    char *doc = plot(&p, &s, 1);
    /* auto: x spans 5 decades (log), y spans less than 100x (linear) */
    assert_int_equal(xml_count(doc, "g", "data-scale", "log"), 1);
    assert_int_equal(xml_count(doc, "g", "class", "x-axis"), 1);
    assert_int_equal(xml_count_in(doc, "g", "class", "x-axis", "line", "class", "tick"), 6);
    static const char *const dec[6] = {"0.01", "0.1", "1", "10", "100", "1000"};
    for (int i = 0; i < 6; i++) assert_int_equal(xml_count_in(doc, "g", "class", "x-axis", "line", "data-value", dec[i]), 1);
    /* minor ticks 2..9 in each of the 5 decades */
    assert_int_equal(xml_count_in(doc, "g", "class", "x-axis", "line", "class", "minor-tick"), 5 * 8);
    check_linear(doc, "y-axis", 3, 8);
    /* decades are equally spaced on the page */
    double px[6];
    for (int i = 0; i < 6; i++) {
        char b[32];
        assert_int_equal(xml_attr(doc, "line", "class", "tick", i, "x1", b, sizeof b), 1);
        px[i] = strtod(b, NULL);
    }
    for (int i = 2; i < 6; i++) assert_true(fabs((px[i] - px[i - 1]) - (px[1] - px[0])) < 0.02);
    free(doc);

    /* forced log on a narrow range: still two decades at least */
    double y2[3] = {2, 3, 5}, x2[3] = {1, 2, 3};
    cvr__plot_series s2 = {"n", 3, x2, y2};
    cvr__plot p2 = {"narrow", "x", "y", NULL, 0, 1, 0, 0, 0};
    doc = plot(&p2, &s2, 1);
    assert_int_equal(xml_count_in(doc, "g", "class", "y-axis", "line", "data-value", "1"), 1);
    assert_int_equal(xml_count_in(doc, "g", "class", "y-axis", "line", "data-value", "10"), 1);
    assert_int_equal(xml_count_in(doc, "g", "class", "y-axis", "line", "class", "tick"), 2);
    free(doc);

    /* many decades: labels thinned, exponents written 1eN */
    double y3[2] = {1e-30, 1e30}, x3[2] = {1, 2};
    cvr__plot_series s3 = {"wide", 2, x3, y3};
    cvr__plot p3 = {"wide", "x", "y", NULL, 0, -1, 0, 0, 0};
    doc = plot(&p3, &s3, 1);
    int nt = xml_count_in(doc, "g", "class", "y-axis", "line", "class", "tick");
    assert_true(nt >= 2 && nt <= 10);
    assert_int_equal(xml_count_in(doc, "g", "class", "y-axis", "line", "data-value", "1e-30"), 1);
    assert_int_equal(xml_count_in(doc, "g", "class", "y-axis", "line", "data-value", "1e30"), 1);
    free(doc);

    /* auto is linear where a value is <= 0, or the range is under 100x */
    double y4[3] = {0, 10, 1000}, y5[3] = {1, 10, 99};
    cvr__plot_series s4[2] = {{"a", 3, x2, y4}, {"b", 3, x2, y5}};
    cvr__plot p4 = {"auto", "x", "y", NULL, -1, -1, 0, 0, 0};
    doc = plot(&p4, &s4[0], 1);
    assert_int_equal(xml_count(doc, "g", "data-scale", "log"), 0);
    free(doc);
    doc = plot(&p4, &s4[1], 1);
    assert_int_equal(xml_count(doc, "g", "data-scale", "log"), 0);
    free(doc);
    y5[2] = 100;
    doc = plot(&p4, &s4[1], 1);
    assert_int_equal(xml_count(doc, "g", "data-scale", "log"), 1);
    assert_int_equal(xml_count_in(doc, "g", "class", "y-axis", "line", "data-value", "100"), 1);
    free(doc);
}

static void test_escaping(void **state)
{
    (void)state;
    const char *nasty = "a<b & \"c\" 'd'>e";
    double x[2] = {1, 2}, y[2] = {1, 2};
    cvr__plot_series s[2] = {{nasty, 2, x, y}, {"\xc3\xa9t\xc3\xa9 \xe2\x80\x94 ok", 2, x, y}};
    /* invalid UTF-8 and a control character in the caption become U+FFFD */
    cvr__plot p = {nasty, "<x>", "&y", "cvr study \"a\" <b> & 'c' \xff\x01 end", -1, -1, 0, 0, 0};
    char *doc = plot(&p, s, 2);
    char t[256];
    assert_int_equal(xml_text(doc, "title", 0, t, sizeof t), 1);
    assert_string_equal(t, nasty);
    assert_int_equal(xml_text(doc, "text", 0, t, sizeof t), 1); /* the first text is the title */
    assert_string_equal(t, nasty);
    assert_int_equal(xml_count(doc, "g", "data-series", nasty), 1);
    assert_int_equal(xml_count(doc, "g", "data-legend", nasty), 1);
    assert_int_equal(xml_count(doc, "g", "data-series", "\xc3\xa9t\xc3\xa9 \xe2\x80\x94 ok"), 1);
    assert_null(strstr(doc, "a<b"));
    assert_non_null(strstr(doc, "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;e"));
    assert_non_null(strstr(doc, "\xef\xbf\xbd\xef\xbf\xbd end"));
    /* a NULL name is "series N" */
    s[1].name = NULL;
    free(doc);
    doc = plot(&p, s, 2);
    assert_int_equal(xml_count(doc, "g", "data-series", "series 2"), 1);
    free(doc);
}

static void test_gaps(void **state)
{
    (void)state;
    double x[7] = {1, 2, 3, 4, 5, 6, 7};
    double y[7] = {1, 2, NAN, 3, 4, INFINITY, 5};
    cvr__plot_series s = {"gappy", 7, x, y};
    cvr__plot p = {"gaps", "x", "y", NULL, 0, 0, 0, 0, 0};
    char *doc = plot(&p, &s, 1);
    /* runs [1,2] [3,4] [5]: two polylines, the lone point a marker only */
    assert_int_equal(xml_count_in(doc, "g", "data-series", "gappy", "polyline", NULL, NULL), 2);
    assert_int_equal(xml_count_in(doc, "g", "data-series", "gappy", NULL, "class", "marker"), 5);
    assert_int_equal(xml_count(doc, "g", "data-points", "5"), 1);
    assert_null(strstr(doc, "nan"));
    assert_null(strstr(doc, "inf"));
    free(doc);
    /* on a log axis, values <= 0 are gaps too */
    double ly[7] = {1, 10, 0, 100, -1, 1000, 10000};
    cvr__plot_series ls = {"logged", 7, x, ly};
    cvr__plot lp = {"log gaps", "x", "y", NULL, 0, 1, 0, 0, 0};
    doc = plot(&lp, &ls, 1);
    assert_int_equal(xml_count_in(doc, "g", "data-series", "logged", "polyline", NULL, NULL), 2);
    assert_int_equal(xml_count_in(doc, "g", "data-series", "logged", NULL, "class", "marker"), 5);
    char pts[1024];
    assert_int_equal(xml_attr(doc, "polyline", NULL, NULL, 0, "points", pts, sizeof pts), 1);
    assert_int_equal(count_pairs(pts), 2);
    assert_int_equal(xml_attr(doc, "polyline", NULL, NULL, 1, "points", pts, sizeof pts), 1);
    assert_int_equal(count_pairs(pts), 2);
    assert_int_equal(xml_count_in(doc, "g", "class", "y-axis", "line", "data-value", "1"), 1);
    assert_int_equal(xml_count_in(doc, "g", "class", "y-axis", "line", "data-value", "10000"), 1);
    free(doc);
}

static void test_empty(void **state)
{
    (void)state;
    cvr__plot p = {"nothing", "x", "y", "cvr study methods", -1, -1, 0, 0, 0};
    char *doc = plot(&p, NULL, 0);
    assert_int_equal(xml_count(doc, "text", "class", "no-data"), 1);
    assert_int_equal(xml_count(doc, "g", "data-series", NULL), 0);
    assert_int_equal(xml_count(doc, "g", "class", "legend"), 0);
    assert_true(xml_count_in(doc, "g", "class", "x-axis", "line", "class", "tick") >= 2);
    assert_true(xml_count_in(doc, "g", "class", "y-axis", "line", "class", "tick") >= 2);
    free(doc);
    /* a series without points is in the legend only; all-NaN data is no data too */
    double nan2[2] = {NAN, NAN};
    cvr__plot_series s[2] = {{"empty", 0, NULL, NULL}, {"nans", 2, nan2, nan2}};
    doc = plot(&p, s, 2);
    assert_int_equal(xml_count(doc, "text", "class", "no-data"), 1);
    assert_int_equal(xml_count(doc, "g", "data-legend", "empty"), 1);
    assert_int_equal(xml_count(doc, "g", "data-series", "empty"), 1);
    assert_int_equal(xml_count(doc, "g", "data-points", "0"), 2);
    assert_int_equal(xml_count(doc, "polyline", NULL, NULL), 0);
    check_linear(doc, "x-axis", NAN, NAN);
    free(doc);
    /* a zeroed plot is valid: defaults everywhere, linear axes */
    cvr__plot z = {0};
    doc = plot(&z, NULL, 0);
    assert_int_equal(xml_count(doc, "svg", "width", "720"), 1);
    free(doc);
}

static void test_caption_and_many_series(void **state)
{
    (void)state;
    char cap[2000];
    size_t n = 0;
    for (int i = 0; n < sizeof cap - 40; i++) n += (size_t)snprintf(cap + n, sizeof cap - n, "--opt%d value%d ", i, i);
    double x[2] = {1, 2}, y[2] = {1, 2};
    cvr__plot_series s[12];
    char names[12][24];
    for (int i = 0; i < 12; i++) {
        snprintf(names[i], sizeof names[i], "method %d", i);
        s[i] = (cvr__plot_series){names[i], 2, x, y};
    }
    cvr__plot p = {"many", "x", "y", cap, 0, 0, 400, 300, 0};
    char *doc = plot(&p, s, 12);
    assert_int_equal(xml_count(doc, "svg", "width", "400"), 1);
    assert_int_equal(xml_count(doc, "text", "class", "caption"), 3);
    /* the legend of 12 entries makes the canvas taller (P1); the caption stays inside it */
    char hb[32];
    assert_int_equal(xml_attr(doc, "svg", NULL, NULL, 0, "height", hb, sizeof hb), 1);
    assert_true(atoi(hb) >= 300);
    for (int i = 0; i < 3; i++) {
        char t[512];
        assert_int_equal(xml_attr(doc, "text", "class", "caption", i, "y", t, sizeof t), 1);
        assert_true(strtod(t, NULL) < atoi(hb));
    }
    /* P2: the shared word "method" is the legend's heading, each entry its number */
    assert_int_equal(xml_count(doc, "text", "class", "legend-heading"), 1);
    assert_non_null(strstr(doc, "\xe2\x80\xa6</text>")); /* the last line ellipsised */
    for (int i = 0; i < 12; i++) assert_int_equal(xml_count(doc, "g", "data-series", names[i]), 1);
    /* the palette cycles after 8; the marker shape moves on, so series 0 and 8 differ */
    char f0[32], f8[32];
    assert_int_equal(xml_attr(doc, "g", "class", "markers", 0, "fill", f0, sizeof f0), 1);
    assert_int_equal(xml_attr(doc, "g", "class", "markers", 8, "fill", f8, sizeof f8), 1);
    assert_string_equal(f0, f8);
    assert_int_equal(xml_count_in(doc, "g", "data-series", names[0], "circle", NULL, NULL), 2);
    assert_int_equal(xml_count_in(doc, "g", "data-series", names[8], "circle", NULL, NULL), 0);
    free(doc);
}

/* Build a German locale (decimal comma) under the test's temp folder; 1 when it could be set. */
static int german_numbers(void)
{
    static const char *const have[] = {"de_DE.UTF-8", "de_DE.utf8", "fr_FR.UTF-8", NULL};
    for (int i = 0; have[i]; i++)
        if (setlocale(LC_NUMERIC, have[i])) return 1;
    char dir[512], cmd[1200];
    snprintf(dir, sizeof dir, "%s/locale", tu_tmpdir());
    snprintf(cmd, sizeof cmd, "mkdir -p '%s' && localedef -i de_DE -f UTF-8 '%s/de_DE.UTF-8' >/dev/null 2>&1", dir, dir);
    if (tu_run(cmd, NULL, 0) != 0) return 0;
    setenv("LOCPATH", dir, 1);
    return setlocale(LC_NUMERIC, "de_DE.UTF-8") != NULL;
}

static void test_deterministic(void **state)
{
    (void)state;
    double x[50], y[50], z[50];
    for (int i = 0; i < 50; i++) {
        x[i] = 0.37 * i + 1;
        y[i] = exp(0.3 * i) * 1e-4;
        z[i] = sin(i * 0.5) + 1.5;
    }
    cvr__plot_series s[2] = {{"exp", 50, x, y}, {"sin", 50, x, z}};
    cvr__plot p = {"determinism", "x", "y", "cvr study precision --refine 2,4,8 -o out", -1, -1, 0, 0, 0};
    char *a = plot(&p, s, 2), *b = plot(&p, s, 2);
    assert_string_equal(a, b);
    assert_int_equal(xml_count(a, "g", "data-scale", "log"), 1); /* y spans decades */
    free(b);
    if (german_numbers()) {
        char probe[32];
        snprintf(probe, sizeof probe, "%.1f", 1.5);
        b = plot(&p, s, 2);
        setlocale(LC_NUMERIC, "C");
        if (strcmp(probe, "1,5")) fprintf(stderr, "note: the locale set gives \"%s\" for 1.5\n", probe);
        assert_string_equal(a, b);
        free(b);
    } else {
        fprintf(stderr, "note: no decimal-comma locale available; locale independence not exercised\n");
    }
    /* the file holds the same bytes, and no temporary is left beside it */
    char path[600], out[4096];
    snprintf(path, sizeof path, "%s/plots", tu_tmpdir());
    snprintf(out, sizeof out, "mkdir -p '%s'", path);
    assert_int_equal(tu_run(out, NULL, 0), 0);
    snprintf(path, sizeof path, "%s/plots/det.svg", tu_tmpdir());
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(cvr__plot_svg_write(ctx, path, &p, s, 2), CVR_OK);
    assert_int_equal(cvr__plot_svg_write(ctx, path, &p, s, 2), CVR_OK); /* replaces */
    size_t len = 0;
    unsigned char *f = tu_read_file(path, &len);
    assert_non_null(f);
    assert_int_equal(len, strlen(a));
    assert_memory_equal(f, a, len);
    free(f);
    snprintf(out, sizeof out, "ls '%s/plots'", tu_tmpdir());
    char list[1024];
    assert_int_equal(tu_run(out, list, sizeof list), 0);
    assert_string_equal(list, "det.svg\n");
    cvr_ctx_destroy(ctx);
    free(a);
}

static void test_errors(void **state)
{
    (void)state;
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    double x[2] = {1, 2}, y[2] = {1, 2};
    cvr__plot_series s = {"s", 2, x, y};
    cvr__plot p = {"t", "x", "y", NULL, 0, 0, 0, 0, 0};
    char *doc = (char *)1;
    /* IO: a folder that does not exist, and a path that is a folder (the rename fails) */
    char path[600], dir[600];
    snprintf(path, sizeof path, "%s/no/such/dir/p.svg", tu_tmpdir());
    assert_int_equal(cvr__plot_svg_write(ctx, path, &p, &s, 1), CVR_ERR_IO);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), path));
    snprintf(dir, sizeof dir, "%s/a-folder", tu_tmpdir());
    char cmd[700], list[256];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s'", dir);
    assert_int_equal(tu_run(cmd, NULL, 0), 0);
    assert_int_equal(cvr__plot_svg_write(ctx, dir, &p, &s, 1), CVR_ERR_IO);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), dir));
    snprintf(cmd, sizeof cmd, "ls -a '%s' | grep -c tmp", tu_tmpdir());
    tu_run(cmd, list, sizeof list);
    assert_string_equal(list, "0\n"); /* the temporary is gone */
    /* bad arguments */
    assert_int_equal(cvr__plot_svg_string(ctx, NULL, &s, 1, &doc), CVR_ERR_ARG);
    assert_null(doc);
    assert_int_equal(cvr__plot_svg_string(ctx, &p, &s, 1, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr__plot_svg_string(ctx, &p, NULL, 1, &doc), CVR_ERR_ARG);
    assert_int_equal(cvr__plot_svg_write(ctx, NULL, &p, &s, 1), CVR_ERR_ARG);
    assert_int_equal(cvr__plot_svg_write(ctx, "", &p, &s, 1), CVR_ERR_ARG);
    assert_int_equal(cvr__plot_svg_write(ctx, path, NULL, &s, 1), CVR_ERR_ARG);
    cvr__plot q = p;
    q.xlog = 2;
    assert_int_equal(cvr__plot_svg_string(ctx, &q, &s, 1, &doc), CVR_ERR_ARG);
    q = p;
    q.ylog = -2;
    assert_int_equal(cvr__plot_svg_string(ctx, &q, &s, 1, &doc), CVR_ERR_ARG);
    q = p;
    q.width = -5;
    assert_int_equal(cvr__plot_svg_string(ctx, &q, &s, 1, &doc), CVR_ERR_ARG);
    q.width = 50;
    assert_int_equal(cvr__plot_svg_string(ctx, &q, &s, 1, &doc), CVR_ERR_ARG);
    q.width = 0;
    q.height = 1 << 20;
    assert_int_equal(cvr__plot_svg_string(ctx, &q, &s, 1, &doc), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "size"));
    cvr__plot_series bad = {"bad", 2, NULL, y};
    assert_int_equal(cvr__plot_svg_string(ctx, &p, &bad, 1, &doc), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "series 0"));
    assert_null(doc);
    /* a NULL context is fine */
    assert_int_equal(cvr__plot_svg_string(NULL, NULL, &s, 1, &doc), CVR_ERR_ARG);
    assert_int_equal(cvr__plot_svg_string(NULL, &p, &s, 1, &doc), CVR_OK);
    free(doc);
    cvr_ctx_destroy(ctx);
}

/* Odd data of every kind: always a well-formed document with >= 2 ticks per axis, and every
 * drawable point drawn. */
static void test_random_data(void **state)
{
    (void)state;
    static const double odd[] = {0, -0.0, 1, -1, 1e-310, -1e-310, 5e-324, 1e308, -1e308, DBL_MAX, -DBL_MAX,
                                 DBL_MIN, NAN, INFINITY, -INFINITY, 0.1, 3, 1e-5, 123456789, 1 + 1e-15};
    const size_t nodd = sizeof odd / sizeof odd[0];
    uint64_t r = 12345;
    for (int iter = 0; iter < 300; iter++) {
        double x[3][9], y[3][9];
        cvr__plot_series s[3];
        size_t ns = (size_t)(iter % 4);
        for (size_t k = 0; k < ns; k++) {
            size_t n = (size_t)(iter / 4 % 10);
            for (size_t j = 0; j < n && j < 9; j++) {
                r = r * 6364136223846793005u + 1442695040888963407u;
                x[k][j] = (r >> 60) < 12 ? odd[(r >> 33) % nodd] : (double)(int64_t)(r >> 20) * 1e-9;
                r = r * 6364136223846793005u + 1442695040888963407u;
                y[k][j] = (r >> 60) < 12 ? odd[(r >> 33) % nodd] : exp((double)((r >> 20) % 4000) / 100.0 - 20);
            }
            s[k] = (cvr__plot_series){k == 1 ? NULL : "r&d", n > 9 ? 9 : n, x[k], y[k]};
        }
        cvr__plot p = {"random", "x", "y", "a caption long enough to wrap at the smallest size: cvr study", iter % 3 - 1,
                       (iter / 3) % 3 - 1, iter % 7 == 0 ? 120 : 0, iter % 11 == 0 ? 120 : 0, iter % 5 == 0};
        char *doc = plot(&p, s, ns);
        assert_true(xml_count_in(doc, "g", "class", "x-axis", "line", "class", "tick") >= 2);
        assert_true(xml_count_in(doc, "g", "class", "y-axis", "line", "class", "tick") >= 2);
        assert_null(strstr(doc, "nan"));
        assert_null(strstr(doc, "inf"));
        char b[32];
        int markers = 0;
        for (size_t k = 0; k < ns; k++) {
            assert_int_equal(xml_attr(doc, "g", "class", "series", (int)k, "data-points", b, sizeof b), 1);
            markers += atoi(b);
        }
        assert_int_equal(xml_count_in(doc, "g", "class", "series", NULL, "class", "marker"), markers);
        free(doc);
    }
}

/* The checker itself can fail. */
static void test_xmlcheck(void **state)
{
    (void)state;
    char err[128];
    assert_int_equal(xml_wellformed("<a><b x='1'/></a>", err, sizeof err), 1);
    assert_int_equal(xml_wellformed("<a><b></a>", err, sizeof err), 0);
    assert_non_null(strstr(err, "line 1"));
    assert_int_equal(xml_wellformed("<a>&</a>", NULL, 0), 0);
    assert_int_equal(xml_count("<a><b/>", "b", NULL, NULL), -1);
    const char *d = "<r><g k='1'><m c='x'/><m c='y'/><g><m c='x'/></g></g><g k='2'><m c='x'/></g><m c='x'/></r>";
    assert_int_equal(xml_count(d, "m", NULL, NULL), 5);
    assert_int_equal(xml_count(d, "m", "c", "x"), 4);
    assert_int_equal(xml_count(d, NULL, "k", NULL), 2);
    assert_int_equal(xml_count_in(d, "g", "k", "1", "m", "c", "x"), 2);
    assert_int_equal(xml_count_in(d, "g", "k", "2", "m", NULL, NULL), 1);
    assert_int_equal(xml_count_in(d, "g", "k", "3", "m", NULL, NULL), 0);
    char v[16];
    assert_int_equal(xml_attr(d, "m", NULL, NULL, 1, "c", v, sizeof v), 1);
    assert_string_equal(v, "y");
    assert_int_equal(xml_attr(d, "m", NULL, NULL, 9, "c", v, sizeof v), 0);
    assert_int_equal(xml_attr(d, "g", NULL, NULL, 1, "k", v, sizeof v), 0); /* the inner g has no k */
    assert_int_equal(xml_text("<r><t>a &amp; <i>b</i></t><t>2</t></r>", "t", 0, v, sizeof v), 1);
    assert_string_equal(v, "a & b");
    assert_int_equal(xml_text("<r><t>a</t><t>2</t></r>", "t", 1, v, sizeof v), 1);
    assert_string_equal(v, "2");
    assert_int_equal(xml_text("<r/>", "t", 0, v, sizeof v), 0);
}


/* ---- readability (rule P1, P2 of plot_svg.c): what a reader sees is whole ---- */

#define RD_MAX_TEXTS 4096
#define RD_CW 0.6       /* the check's glyph width estimate, em per code point (the writer's is larger) */
#define RD_CW_BOLD 0.66

static size_t rd_cps(const char *t)
{
    size_t n = 0;
    for (const unsigned char *p = (const unsigned char *)t; *p; p++) n += (*p & 0xC0) != 0x80;
    return n;
}

/* dst (cap bytes) += s and a space, truncated. */
static void rd_append(char *dst, size_t cap, const char *s)
{
    size_t l = strlen(dst), n = strlen(s);
    if (l + 1 >= cap) return;
    if (n > cap - l - 2) n = cap - l - 2;
    memcpy(dst + l, s, n);
    dst[l + n] = ' ';
    dst[l + n + 1] = '\0';
}

/* The references a title or an axis label measures against (title and axis must agree). */
static unsigned rd_refs(const char *t)
{
    static const char *const words[] = {"oracle", "exact integral", "closed form", "float", "f32", NULL};
    static const unsigned bit[] = {1, 2, 2, 4, 4};
    unsigned m = 0;
    for (int i = 0; words[i]; i++)
        if (strstr(t, words[i])) m |= bit[i];
    return m;
}

/* Problems a reader would see in doc, each printed with `what`: cut text (an ellipsis, text
 * beyond the canvas or its legend box by the estimated glyph widths), two legend entries that
 * read the same, a title and a y-axis label naming different references. Returns how many. */
static int readability_problems(const char *doc, const char *what)
{
    static xml_text_item it[RD_MAX_TEXTS];
    int n = xml_text_items(doc, it, RD_MAX_TEXTS);
    if (n < 0 || n > RD_MAX_TEXTS) {
        fprintf(stderr, "%s: %d text items\n", what, n);
        return 1;
    }
    char b[64];
    double W = 0, H = 0, lx = 0, ly = 0, lw = 0, lh = 0;
    if (xml_attr(doc, "svg", NULL, NULL, 0, "width", b, sizeof b) == 1) W = strtod(b, NULL);
    if (xml_attr(doc, "svg", NULL, NULL, 0, "height", b, sizeof b) == 1) H = strtod(b, NULL);
    int have_legend = xml_attr(doc, "rect", "class", "legend-box", 0, "x", b, sizeof b) == 1;
    if (have_legend) {
        lx = strtod(b, NULL);
        xml_attr(doc, "rect", "class", "legend-box", 0, "y", b, sizeof b);
        ly = strtod(b, NULL);
        xml_attr(doc, "rect", "class", "legend-box", 0, "width", b, sizeof b);
        lw = strtod(b, NULL);
        xml_attr(doc, "rect", "class", "legend-box", 0, "height", b, sizeof b);
        lh = strtod(b, NULL);
    }
    int bad = 0;
    static char entry[512][1024];
    int nentries = 0;
    char title[1024] = "", ylab[1024] = "";
    for (int i = 0; i < n; i++) {
        const xml_text_item *t = &it[i];
        if (strstr(t->text, "\xe2\x80\xa6")) {
            fprintf(stderr, "%s: cut text (ellipsis): '%s'\n", what, t->text);
            bad++;
        }
        double len = (t->bold ? RD_CW_BOLD : RD_CW) * t->font_size * (double)rd_cps(t->text);
        double x0, x1, y0, y1;
        if (t->rotated == 1) { /* translate(tx,ty) rotate(-90): the text runs upwards */
            double a0 = t->anchor == 0 ? 0 : t->anchor == 1 ? -len / 2 : -len;
            x0 = t->tx + t->y - 0.8 * t->font_size;
            x1 = t->tx + t->y + 0.25 * t->font_size;
            y0 = t->ty - t->x - a0 - len;
            y1 = t->ty - t->x - a0;
        } else {
            x0 = t->x - (t->anchor == 0 ? 0 : t->anchor == 1 ? len / 2 : len);
            x1 = x0 + len;
            y0 = t->y - 0.8 * t->font_size;
            y1 = t->y + 0.25 * t->font_size;
        }
        if (t->rotated == -1 || x0 < -0.01 || x1 > W + 0.01 || y0 < -0.01 || y1 > H + 0.01) {
            fprintf(stderr, "%s: text beyond the canvas %gx%g: '%s' at [%g,%g]x[%g,%g]\n", what, W, H, t->text, x0, x1,
                    y0, y1);
            bad++;
        }
        if (t->in_legend && have_legend &&
            (x0 < lx - 0.01 || x1 > lx + lw + 0.01 || y0 < ly - 0.01 || y1 > ly + lh + 0.01)) {
            fprintf(stderr, "%s: legend text beyond its box: '%s'\n", what, t->text);
            bad++;
        }
        if (t->legend_entry >= 0 && t->legend_entry < 512) {
            if (t->legend_entry >= nentries) {
                for (int k = nentries; k <= t->legend_entry; k++) entry[k][0] = '\0';
                nentries = t->legend_entry + 1;
            }
            rd_append(entry[t->legend_entry], sizeof entry[0], t->text);
        }
        if (!strcmp(t->cls, "title")) rd_append(title, sizeof title, t->text);
        if (!strcmp(t->cls, "axis-label") && t->rotated == 1) rd_append(ylab, sizeof ylab, t->text);
    }
    for (int i = 0; i < nentries; i++)
        for (int j = 0; j < i; j++)
            if (!strcmp(entry[i], entry[j])) {
                fprintf(stderr, "%s: two legend entries read '%s'\n", what, entry[i]);
                bad++;
            }
    unsigned rt = rd_refs(title), ry = rd_refs(ylab);
    if (rt && ry && rt != ry) {
        fprintf(stderr, "%s: the title '%s' and the axis '%s' name different references\n", what, title, ylab);
        bad++;
    }
    return bad;
}

/* The check fails where it should: an ellipsis, text past the right edge, two entries that
 * read the same, a title and an axis that disagree. */
static void test_readability_check_fails(void **state)
{
    (void)state;
    static const char *const badv[] = {
        "<svg width='100' height='100' font-size='10'><text x='5' y='20'>cut\xe2\x80\xa6</text></svg>",
        "<svg width='100' height='100' font-size='10'><text x='60' y='20'>far too long a text</text></svg>",
        "<svg width='100' height='100' font-size='10'><text x='5' y='4'>high</text></svg>",
        "<svg width='100' height='100' font-size='10'><g transform='translate(5,5) rotate(-90)'>"
        "<text transform='translate(9,50) rotate(-90)' x='0' y='0' text-anchor='middle'>a rotated label much too long</text></g></svg>",
        "<svg width='300' height='100' font-size='10'><g class='legend'><rect class='legend-box' x='0' y='0' width='300' "
        "height='90'/><g class='legend-entry'><text x='5' y='20'>a b</text></g><g class='legend-entry'><text x='5' "
        "y='40'>a b</text></g></g></svg>",
        "<svg width='300' height='100' font-size='10'><g class='legend'><rect class='legend-box' x='0' y='0' width='30' "
        "height='90'/><g class='legend-entry'><text x='5' y='20'>longer than the box</text></g></g></svg>",
        "<svg width='300' height='100' font-size='10'><text class='title' x='5' y='20'>error against the exact "
        "integral</text><text class='axis-label' transform='translate(20,50) rotate(-90)' x='0' y='0' "
        "text-anchor='middle'>RMSE against the oracle</text></svg>",
    };
    for (size_t i = 0; i < sizeof badv / sizeof badv[0]; i++) {
        if (readability_problems(badv[i], "negative case") < 1) fail_msg("case %zu passed the check", i);
    }
    assert_int_equal(readability_problems("<svg width='300' height='100' font-size='10'><g class='legend'><rect "
                                          "class='legend-box' x='0' y='0' width='300' height='90'/><g "
                                          "class='legend-entry'><text x='5' y='20'>a b</text></g><g "
                                          "class='legend-entry'><text x='5' y='40'>a c</text></g></g></svg>",
                                          "positive case"),
                 0);
}

/* The writer keeps long names, labels and titles whole (P1) and shortens the legend by the words
 * every entry shares (P2); names that read the same after that are numbered. */
static void test_long_text_fits(void **state)
{
    (void)state;
    double x[2] = {1, 2}, y[2] = {1, 3};
    cvr__plot_series s[4] = {{"bluntfinxyz.bin multipass-paper u8", 2, x, y},
                             {"bluntfinxyz.bin multipass-paper f32", 2, x, y},
                             {"box:2x2x2 multipass-paper u8", 2, x, y},
                             {"opacity=0.25 dither=off product=round and a very long tail", 2, x, y}};
    cvr__plot p = {"a title that is long enough that it cannot be set in one line at sixteen pixels, bold",
                   "an x label that is long enough to need a smaller font and even two lines: k = tau * d_max",
                   "a y label that runs on and on, RGB RMSE against the oracle for every case",
                   "cvr study blend -o out", 1, 1, 400, 300, 0};
    for (size_t ns = 1; ns <= 4; ns++) {
        char *doc = plot(&p, s, ns);
        if (readability_problems(doc, "long texts")) fail_msg("%zu series:\n%s", ns, doc);
        free(doc);
    }
    /* every name shares "multipass-paper": the heading */
    char *doc = plot(&p, s, 3);
    char t[256];
    assert_int_equal(xml_text(doc, "text", 0, t, sizeof t), 1);
    assert_int_equal(xml_count(doc, "text", "class", "legend-heading"), 1);
    assert_int_equal(xml_attr(doc, "g", "class", "legend-entry", 0, "data-legend", t, sizeof t), 1);
    assert_string_equal(t, "bluntfinxyz.bin multipass-paper u8"); /* the data keeps the whole name */
    free(doc);
    /* two equal names are told apart */
    cvr__plot_series d[2] = {{"same", 2, x, y}, {"same", 2, x, y}};
    doc = plot(&p, d, 2);
    assert_int_equal(readability_problems(doc, "equal names"), 0);
    assert_non_null(strstr(doc, "same (2)"));
    free(doc);
}

/* Every plot each study writes reads (P1, P2, title and axis agree). */
static void run_study_plots(const char *kind, const char *const *opts, const char *const *files)
{
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_study *st = NULL;
    assert_int_equal(cvr_study_create(ctx, kind, &st), CVR_OK);
    for (size_t i = 0; opts[i]; i++) {
        char key[64];
        const char *eq = strchr(opts[i], '=');
        snprintf(key, sizeof key, "%.*s", (int)(eq - opts[i]), opts[i]);
        if (cvr_study_set(st, key, eq + 1) != CVR_OK) fail_msg("%s: %s", opts[i], cvr_ctx_errmsg(ctx));
    }
    char dir[1200];
    snprintf(dir, sizeof dir, "%s/study-%s", tu_tmpdir(), kind);
    if (cvr_study_run(st, NULL, NULL) != CVR_OK || cvr_study_write(st, dir) != CVR_OK)
        fail_msg("study %s: %s", kind, cvr_ctx_errmsg(ctx));
    int bad = 0;
    for (size_t i = 0; files[i]; i++) {
        char path[1400];
        snprintf(path, sizeof path, "%s/%s", dir, files[i]);
        size_t len;
        char *doc = (char *)tu_read_file(path, &len);
        if (!doc) fail_msg("%s: not written", path);
        doc[len] = '\0';
        bad += readability_problems(doc, files[i]);
        free(doc);
        remove(path);
    }
    static const char *const other[] = {"results.csv", "study.txt", NULL};
    for (size_t i = 0; other[i]; i++) {
        char path[1400];
        snprintf(path, sizeof path, "%s/%s", dir, other[i]);
        remove(path);
    }
    remove(dir);
    cvr_study_destroy(st);
    cvr_ctx_destroy(ctx);
    assert_int_equal(bad, 0);
}

static void test_study_plots_read(void **state)
{
    (void)state;
    static const char *const m_opts[] = {"grid=box:3x3x3", "azimuth=0:90:45", "size=16x16", "threads=1", "jobs=1",
                                         "methods=depthless,faces-depth,splat,incoherent,tetra",
                                         "blends=linear,multipass,multipass-paper,exact", "framebuffers=u8,f32",
                                         "command=cvr study methods --grid box:3x3x3 --azimuth 0:90:45 --size 16x16 -o m",
                                         NULL};
    static const char *const m_files[] = {"error_vs_view_u8.svg", "error_vs_view_f32.svg", "frontier.svg", NULL};
    run_study_plots("methods", m_opts, m_files);
    static const char *const p_opts[] = {"refine=1,2", "size=16x16", "threads=1", "jobs=1",
                                         "command=cvr study precision --refine 1,2 --size 16x16 -o p", NULL};
    static const char *const p_files[] = {"lost_fraction.svg", "u8_error.svg", NULL};
    run_study_plots("precision", p_opts, p_files);
    static const char *const b_opts[] = {"grid=box:3x3x3", "size=16x16", "threads=1", "jobs=1",
                                         "framebuffers=u8,f32",
                                         "command=cvr study blend --grid box:3x3x3 --framebuffers u8,f32 --size 16x16 -o b",
                                         NULL};
    static const char *const b_files[] = {"blend_error.svg", NULL};
    run_study_plots("blend", b_opts, b_files);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_xmlcheck),
        cmocka_unit_test(test_series_and_points),
        cmocka_unit_test(test_linear_ticks),
        cmocka_unit_test(test_log_axes),
        cmocka_unit_test(test_escaping),
        cmocka_unit_test(test_gaps),
        cmocka_unit_test(test_empty),
        cmocka_unit_test(test_caption_and_many_series),
        cmocka_unit_test(test_deterministic),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_random_data),
        cmocka_unit_test(test_readability_check_fails),
        cmocka_unit_test(test_long_text_fits),
        cmocka_unit_test(test_study_plots_read),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
