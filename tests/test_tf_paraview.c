/* test_tf_paraview.c — ParaView colour-map presets (src/view/tf_paraview.c rules PV1-PV7, the
 * writer tf_paraview_write.c PW1-PW4): hand-written presets (RGB, Diverging, Lab, with and
 * without Points, several presets and a name, NanColor), the 1/512 accuracy of the converted
 * colour spaces and opacities against a reference implementation of ParaView's interpolation
 * written here (vtkColorTransferFunction: sRGB -> XYZ (D65) -> CIELAB, Moreland's diverging
 * maps in Msh space; vtkPiecewiseFunction's midpoint and sharpness), export -> load round trips,
 * locale-independent bytes, and errors that name the file and what is wrong. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <locale.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cvr.h"
#include "support/testutil.h"
TU_STARTS_THREADS; /* T3: make tsan runs this file (testutil.h) */

/* ---- the reference: ParaView's colour between two RGBPoints ---- */

static double ref_lin_to_srgb_gamma(double c) { return c > 0.0031308 ? 1.055 * pow(c, 1 / 2.4) - 0.055 : 12.92 * c; }
static double ref_srgb_to_lin(double c) { return c > 0.04045 ? pow((c + 0.055) / 1.055, 2.4) : c / 12.92; }

static const double REF_WHITE[3] = {0.9505, 1.0, 1.089};
static const double TO_XYZ[3][3] = {{0.4124, 0.3576, 0.1805}, {0.2126, 0.7152, 0.0722}, {0.0193, 0.1192, 0.9505}};
static const double TO_RGB[3][3] = {{3.2406, -1.5372, -0.4986}, {-0.9689, 1.8758, 0.0415}, {0.0557, -0.2040, 1.0570}};

static double ref_f(double t) { return t > 0.008856 ? pow(t, 1.0 / 3.0) : 7.787 * t + 16.0 / 116.0; }
static double ref_finv(double t) { return t * t * t > 0.008856 ? t * t * t : (t - 16.0 / 116.0) / 7.787; }

static void ref_rgb2lab(const double rgb[3], double lab[3])
{
    double lin[3], xyz[3];
    for (int i = 0; i < 3; i++) lin[i] = ref_srgb_to_lin(rgb[i]);
    for (int i = 0; i < 3; i++) xyz[i] = TO_XYZ[i][0] * lin[0] + TO_XYZ[i][1] * lin[1] + TO_XYZ[i][2] * lin[2];
    double fx = ref_f(xyz[0] / REF_WHITE[0]), fy = ref_f(xyz[1] / REF_WHITE[1]), fz = ref_f(xyz[2] / REF_WHITE[2]);
    lab[0] = 116 * fy - 16;
    lab[1] = 500 * (fx - fy);
    lab[2] = 200 * (fy - fz);
}

static void ref_lab2rgb(const double lab[3], double rgb[3])
{
    double fy = (lab[0] + 16) / 116, fx = fy + lab[1] / 500, fz = fy - lab[2] / 200;
    double xyz[3] = {REF_WHITE[0] * ref_finv(fx), REF_WHITE[1] * ref_finv(fy), REF_WHITE[2] * ref_finv(fz)};
    double c[3], mx = -1e300;
    for (int i = 0; i < 3; i++) {
        c[i] = ref_lin_to_srgb_gamma(TO_RGB[i][0] * xyz[0] + TO_RGB[i][1] * xyz[1] + TO_RGB[i][2] * xyz[2]);
        if (c[i] > mx) mx = c[i];
    }
    for (int i = 0; i < 3; i++) {
        if (mx > 1) c[i] /= mx;
        rgb[i] = fmin(1.0, fmax(0.0, c[i]));
    }
}

/* Moreland (2009), "Diverging Color Maps for Scientific Visualization", as VTK implements it */
static void ref_diverging(double s, const double a[3], const double b[3], double out[3])
{
    const double pi = 3.14159265358979323846;
    double la[3], lb[3], ma[3], mb[3];
    ref_rgb2lab(a, la);
    ref_rgb2lab(b, lb);
    const double *ls[2] = {la, lb};
    double *ms[2] = {ma, mb};
    for (int k = 0; k < 2; k++) {
        const double *l = ls[k];
        double *m = ms[k];
        m[0] = sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
        m[1] = m[0] > 0.001 ? acos(l[0] / m[0]) : 0;
        m[2] = m[1] > 0.001 ? atan2(l[2], l[1]) : 0;
    }
    double hd = fabs(ma[2] - mb[2]);
    while (hd >= 2 * pi) hd -= 2 * pi;
    if (hd > pi) hd = 2 * pi - hd;
    if (ma[1] > 0.05 && mb[1] > 0.05 && hd > 0.33 * pi) {
        double mid = fmax(88.0, fmax(ma[0], mb[0]));
        double *w = s < 0.5 ? mb : ma;
        w[0] = mid, w[1] = 0, w[2] = 0;
        s = s < 0.5 ? 2 * s : 2 * s - 1;
    }
    for (int k = 0; k < 2; k++) {
        double *u = ms[k], *sat = ms[1 - k];
        if (u[1] < 0.05 && sat[1] > 0.05) {
            if (sat[0] >= u[0] - 0.1) u[2] = sat[2];
            else {
                double spin = sat[1] * sqrt(u[0] * u[0] - sat[0] * sat[0]) / (sat[0] * sin(sat[1]));
                u[2] = sat[2] > -0.3 * pi ? sat[2] + spin : sat[2] - spin;
            }
            break;
        }
    }
    /* the hue as VTK 9.7 moves it: h_a + s * d, d = h_b - h_a reduced to within pi (a difference
     * below -pi gains 2 pi; one above pi becomes 2 pi - d, VTK's own sign) */
    double d = mb[2] - ma[2];
    if (d > pi) d = 2 * pi - d;
    else if (d < -pi) d += 2 * pi;
    double m[3], l[3];
    for (int i = 0; i < 2; i++) m[i] = (1 - s) * ma[i] + s * mb[i];
    m[2] = ma[2] + s * d;
    l[0] = m[0] * cos(m[1]);
    l[1] = m[0] * sin(m[1]) * cos(m[2]);
    l[2] = m[0] * sin(m[1]) * sin(m[2]);
    ref_lab2rgb(l, out);
}

/* space: 0 RGB, 1 Lab, 2 Diverging */
static void ref_colour(int space, double s, const double a[3], const double b[3], double out[3])
{
    if (space == 2) {
        ref_diverging(s, a, b, out);
    } else if (space == 1) {
        double la[3], lb[3], l[3];
        ref_rgb2lab(a, la);
        ref_rgb2lab(b, lb);
        for (int i = 0; i < 3; i++) l[i] = la[i] + s * (lb[i] - la[i]);
        ref_lab2rgb(l, out);
    } else {
        for (int i = 0; i < 3; i++) out[i] = a[i] + s * (b[i] - a[i]);
    }
}

/* vtkPiecewiseFunction between nodes (y1 with its midpoint and sharpness) and y2 at fraction x */
static double ref_opacity(double x, double y1, double y2, double mid, double sharp)
{
    x = x < mid ? 0.5 * x / mid : 0.5 + 0.5 * (x - mid) / (1 - mid);
    if (sharp > 0.99) return x < 0.5 ? y1 : y2;
    if (sharp < 0.01) return (1 - x) * y1 + x * y2;
    if (x < 0.5) x = 0.5 * pow(2 * x, 1 + 10 * sharp);
    else if (x > 0.5) x = 1 - 0.5 * pow(2 * (1 - x), 1 + 10 * sharp);
    double h1 = 2 * x * x * x - 3 * x * x + 1, h2 = -2 * x * x * x + 3 * x * x, h3 = x * x * x - 2 * x * x + x,
           h4 = x * x * x - x * x;
    double t = (1 - sharp) * (y2 - y1), v = h1 * y1 + h2 * y2 + (h3 + h4) * t;
    return fmin(fmax(y1, y2), fmax(fmin(y1, y2), v));
}

/* ---- helpers ---- */

static cvr_tf *parse(const char *json, const char *preset)
{
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_tf *tf = NULL;
    cvr_status st = cvr_tf_parse_preset(ctx, json, strlen(json), "t.json", preset, &tf);
    if (st) print_message("parse: %s\n", cvr_ctx_errmsg(ctx));
    assert_int_equal(st, CVR_OK);
    cvr_ctx_destroy(ctx);
    return tf;
}

/* The error of cvr's function (bound to [0, 1]) against ParaView's colours at 4096 samples per
 * segment of the quadruples c (x r g b, sorted, x from 0 to 1). */
static double colour_error(const cvr_tf *tf, int space, const double *c, int n)
{
    double worst = 0;
    for (int k = 0; k + 1 < n; k++) {
        const double *a = &c[4 * k], *b = &c[4 * k + 4];
        for (int j = 0; j <= 4096; j++) {
            /* at a node itself VTK may draw the end of the segment below it where cvr draws the
             * node's own colour (PV4a): the last sample is just below the node */
            double s = j < 4096 ? j / 4096.0 : 1 - 0x1p-30, ref[3], v[4];
            ref_colour(space, s, a + 1, b + 1, ref);
            cvr_tf_eval(tf, a[0] + s * (b[0] - a[0]), v);
            for (int i = 0; i < 3; i++) worst = fmax(worst, fabs(v[i] - ref[i]));
        }
    }
    return worst;
}

static void check_colour_space(int space, const char *name, const double *c, int n)
{
    char json[2048];
    int w = snprintf(json, sizeof json, "[{\"Name\": \"t\", \"ColorSpace\": \"%s\", \"RGBPoints\": [", name);
    for (int i = 0; i < 4 * n; i++) w += snprintf(json + w, sizeof json - (size_t)w, "%s%.17g", i ? ", " : "", c[i]);
    snprintf(json + w, sizeof json - (size_t)w, "]}]");
    cvr_tf *tf = parse(json, NULL);
    double e = colour_error(tf, space, c, n);
    print_message("%s: %zu points, max error %.3g (1/512 = %.3g)\n", name, cvr_tf_num_points(tf), e, 1.0 / 512);
    assert_true(e <= 1.0 / 512);
    if (space != 0) assert_true(cvr_tf_num_points(tf) > (size_t)n); /* converted: more points */
    else assert_true(e <= 1e-15);
    cvr_tf_destroy(tf);
}

/* ---- tests ---- */

static void test_rgb_preset(void **state)
{
    (void)state;
    /* positions rescaled from [-2, 6] onto [0, 1] (PV3); opacity tau = -ln(1 - o) (PV5) */
    const char *j = "[\n {\"Name\": \"ramp\", \"ColorSpace\": \"RGB\",\n"
                    "  \"RGBPoints\": [-2, 0, 0, 1,  2, 0, 1, 0,  6, 1, 0, 0],\n"
                    "  \"Points\": [-2, 0, 0.5, 0,  6, 0.75, 0.5, 0]}\n]\n";
    cvr_tf *tf = parse(j, NULL);
    assert_int_equal(cvr_tf_is_normalized(tf), 1);
    double v[4];
    cvr_tf_eval(tf, 0.5, v);
    assert_true(v[0] == 0 && v[1] == 1 && v[2] == 0);
    cvr_tf_eval(tf, 1.0, v);
    assert_true(v[0] == 1 && fabs(v[3] + log(0.25)) < 1e-12);
    cvr_tf_eval(tf, 0.0, v);
    assert_true(v[2] == 1 && v[3] == 0);
    /* ParaView's o is linear in x: cvr's 1 - exp(-tau) within 1/512 everywhere */
    for (int k = 0; k <= 1000; k++) {
        double s = k / 1000.0;
        cvr_tf_eval(tf, s, v);
        assert_true(fabs(-expm1(-v[3]) - 0.75 * s) <= 1.0 / 512);
        if (s < 0.5) assert_true(fabs(v[1] - 2 * s) < 1e-12);
    }
    assert_int_equal(cvr_tf_nan_color(tf, v), 0);
    cvr_tf_set_range(tf, 10, 20);
    cvr_tf_eval(tf, 15, v);
    assert_true(v[1] == 1);
    cvr_tf_destroy(tf);
}

static void test_no_points_default_ramp(void **state)
{
    (void)state;
    cvr_tf *tf = parse("[{\"Name\": \"c\", \"RGBPoints\": [0, 1, 1, 1, 10, 0, 0, 0]}]", NULL);
    double v[4];
    cvr_tf_eval(tf, 0.25, v);
    assert_true(fabs(v[0] - 0.75) < 1e-12 && fabs(v[3] - 0.25) < 1e-12);
    assert_int_equal(cvr_tf_num_points(tf), 2);
    cvr_tf_destroy(tf);
    /* a single object, not in a list; one point */
    tf = parse("{\"Name\": \"one\", \"RGBPoints\": [3, 0.5, 0.5, 0.5]}", NULL);
    cvr_tf_eval(tf, 0.7, v);
    assert_true(v[0] == 0.5);
    cvr_tf_destroy(tf);
}

static void test_lab_accuracy(void **state)
{
    (void)state;
    const double blue_yellow[] = {0, 0, 0, 1, 1, 1, 1, 0};
    const double three[] = {0, 0.1, 0.2, 0.9, 0.3, 0.95, 0.95, 0.2, 1, 0.8, 0.05, 0.05};
    const double black_white[] = {0, 0, 0, 0, 1, 1, 1, 1};
    check_colour_space(1, "Lab", blue_yellow, 2);
    check_colour_space(1, "Lab", three, 3);
    check_colour_space(1, "Lab", black_white, 2);
}

static void test_diverging_accuracy(void **state)
{
    (void)state;
    /* ParaView's "Cool to Warm" (its default), a 3-point version with white in the middle, and
     * pairs that take each branch of Moreland's interpolation: distinct saturated ends (a white
     * midpoint is inserted), saturated to unsaturated (hue spin), grey to grey */
    const double cool_warm[] = {0, 0.23137254902, 0.298039215686, 0.752941176471, 1, 0.705882352941, 0.0156862745098,
                                0.149019607843};
    const double cw3[] = {0, 0.231, 0.298, 0.753, 0.5, 0.865, 0.865, 0.865, 1, 0.706, 0.016, 0.149};
    const double red_green[] = {0, 1, 0, 0, 1, 0, 1, 0};
    const double blue_grey[] = {0, 0, 0, 0.6, 1, 0.2, 0.2, 0.2};
    const double grey[] = {0, 0.1, 0.1, 0.1, 1, 0.9, 0.9, 0.9};
    const double green_white[] = {0, 0.1, 0.6, 0.1, 0.4, 1, 1, 1, 1, 0.9, 0.5, 0.0};
    check_colour_space(2, "Diverging", cool_warm, 2);
    check_colour_space(2, "Diverging", cw3, 3);
    check_colour_space(2, "Diverging", red_green, 2);
    check_colour_space(2, "Diverging", blue_grey, 2);
    check_colour_space(2, "Diverging", grey, 2);
    check_colour_space(2, "Diverging", green_white, 3);
    check_colour_space(0, "RGB", green_white, 3);
}

/* Issue 28 item 4: where the hue crosses +-pi VTK 9.7 goes the short way round (ParaView 6.0's
 * "Viridis (matplotlib)" was 0.68 off at x = 0.547, a magenta band). The two colours of that
 * segment, against vtkColorTransferFunction's own values (VTK 9.7.2, printed with %.17g). */
static void test_diverging_short_hue(void **state)
{
    (void)state;
    const double seg[] = {0, 0.119512, 0.607464, 0.540218, 1, 0.119423, 0.611141, 0.538982};
    check_colour_space(2, "Diverging", seg, 2);
    cvr_tf *tf = parse("[{\"Name\": \"v\", \"ColorSpace\": \"Diverging\", \"RGBPoints\": [0, 0.119512, 0.607464, "
                       "0.540218, 1, 0.119423, 0.611141, 0.538982]}]",
                       NULL);
    static const double vtk[4][4] = {
        {0.25, 0.1140290859052569, 0.60846296107244335, 0.54198525243181472},
        {0.5, 0.10821222822319868, 0.60944993669188341, 0.54375367056434265},
        {0.9, 0.098162589583583482, 0.61102426646955421, 0.54659534701439672},
        {0.999999, 0.095484352782598897, 0.61141691096430839, 0.54730810504942606},
    };
    for (int k = 0; k < 4; k++) {
        double v[4];
        cvr_tf_eval(tf, vtk[k][0], v);
        for (int i = 0; i < 3; i++) assert_true(fabs(v[i] - vtk[k][1 + i]) <= 1.0 / 512);
    }
    /* VTK's path ends short of the last colour's hue; at the node itself cvr draws the node's own colour */
    double v[4];
    cvr_tf_eval(tf, 1.0, v);
    assert_true(v[0] == 0.119423 && v[1] == 0.611141 && v[2] == 0.538982);
    cvr_tf_destroy(tf);
}

/* HSV (PV4c): ParaView's lookup tables have HSVWrap off, so blue -> red goes through cyan, green
 * and yellow ("Blue to Red Rainbow"); "HSVWrap": 1 goes the short way, through magenta. Values
 * from vtkColorTransferFunction (VTK 9.7.2) with SetHSVWrap(0) and (1). */
static void test_hsv(void **state)
{
    (void)state;
    static const double nowrap[3][4] = {{0.25, 0, 1, 1}, {0.5, 0, 1, 0}, {0.75, 1, 1, 0}};
    static const double wrap[3][4] = {{0.25, 0.5, 0, 1}, {0.5, 1, 0, 1}, {0.75, 1, 0, 0.5}};
    const char *j[2] = {"[{\"Name\": \"r\", \"ColorSpace\": \"HSV\", \"RGBPoints\": [0, 0, 0, 1, 1, 1, 0, 0]}]",
                        "[{\"Name\": \"r\", \"ColorSpace\": \"HSV\", \"HSVWrap\": 1, \"RGBPoints\": [0, 0, 0, 1, 1, 1, 0, 0]}]"};
    for (int w = 0; w < 2; w++) {
        cvr_tf *tf = parse(j[w], NULL);
        for (int k = 0; k < 3; k++) {
            const double *r = w ? wrap[k] : nowrap[k];
            double v[4];
            cvr_tf_eval(tf, r[0], v);
            for (int i = 0; i < 3; i++) assert_true(fabs(v[i] - r[1 + i]) <= 1e-12);
        }
        /* every channel is piecewise linear in the hue: within 1/512 of the reference everywhere */
        for (int k = 0; k <= 4000; k++) {
            double x = k / 4000.0, h = w ? 2.0 / 3.0 + x / 3.0 : 2.0 / 3.0 * (1 - x), v[4], ref[3];
            double f = fmod(6 * h, 6.0);
            ref[0] = fmin(1, fmax(0, fabs(f - 3) - 1));
            ref[1] = fmin(1, fmax(0, 2 - fabs(f - 2)));
            ref[2] = fmin(1, fmax(0, 2 - fabs(f - 4)));
            cvr_tf_eval(tf, x, v);
            for (int i = 0; i < 3; i++) assert_true(fabs(v[i] - ref[i]) <= 1.0 / 512);
        }
        cvr_tf_destroy(tf);
    }
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_tf *tf = NULL;
    const char *bad = "[{\"Name\": \"r\", \"ColorSpace\": \"HSV\", \"HSVWrap\": 2, \"RGBPoints\": [0, 0, 0, 1]}]";
    assert_int_equal(cvr_tf_parse_preset(ctx, bad, strlen(bad), "h.json", NULL, &tf), CVR_ERR_PARSE);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "h.json: preset 'r': HSVWrap must be 0, 1, true or false"));
    cvr_ctx_destroy(ctx);
}

/* Step (PV4b): each segment in its upper node's colour, as vtkColorTransferFunction's Step space
 * (red at 0, green on (0, 0.5], blue on (0.5, 1]); cvr's step is at the node (there, the next
 * colour: a single scalar value differs from VTK). */
static void test_step(void **state)
{
    (void)state;
    cvr_tf *tf = parse("[{\"Name\": \"s\", \"ColorSpace\": \"Step\", \"RGBPoints\": [0, 1, 0, 0, 5, 0, 1, 0, 10, 0, 0, 1]}]",
                       NULL);
    static const double want[6][4] = {{-1, 1, 0, 0}, {0.25, 0, 1, 0}, {0.4999999, 0, 1, 0},
                                      {0.5000001, 0, 0, 1}, {0.75, 0, 0, 1}, {1, 0, 0, 1}};
    for (int k = 0; k < 6; k++) {
        double v[4];
        cvr_tf_eval(tf, want[k][0], v);
        for (int i = 0; i < 3; i++) assert_true(v[i] == want[k][1 + i]);
    }
    cvr_tf_destroy(tf);
}

/* IndexedColors with Annotations (PV11): absolute; annotated value k takes colour k modulo the
 * colours' count; between two values the nearer one's colour; outside, the nearest's. */
static void test_indexed(void **state)
{
    (void)state;
    cvr_tf *tf = parse("[{\"Name\": \"cat\", \"IndexedColors\": [1, 0, 0, 0, 1, 0],"
                       " \"Annotations\": [4, \"four\", 0, \"zero\", 1, \"one\"]}]",
                       NULL);
    assert_int_equal(cvr_tf_is_normalized(tf), 0);
    cvr_tf_set_range(tf, 100, 200); /* absolute: the range does not move it */
    static const double want[8][4] = {{-5, 0, 1, 0}, {0, 0, 1, 0}, {0.49, 0, 1, 0}, {0.5, 1, 0, 0},
                                      {1, 1, 0, 0},  {2.49, 1, 0, 0}, {2.5, 1, 0, 0}, {4, 1, 0, 0}};
    /* 4 is annotation 0 (red), 0 annotation 1 (green), 1 annotation 2 (red again, 2 colours) */
    for (int k = 0; k < 8; k++) {
        double v[4];
        cvr_tf_eval(tf, want[k][0], v);
        for (int i = 0; i < 3; i++) assert_true(v[i] == want[k][1 + i]);
    }
    cvr_tf_destroy(tf);
    static const struct {
        const char *json, *want;
        cvr_status st;
    } cases[] = {
        {"[{\"Name\": \"c\", \"IndexedColors\": [1, 0, 0]}]",
         "i.json: preset 'c': a categorical colour map (IndexedColors) without Annotations: ParaView colours only the "
         "values annotated",
         CVR_ERR_UNSUPPORTED},
        {"[{\"Name\": \"c\", \"IndexedColors\": [1, 0, 0], \"Annotations\": [\"Xx\", \"a\"]}]",
         "preset 'c': annotated value 0 is not a finite number", CVR_ERR_UNSUPPORTED},
        {"[{\"Name\": \"c\", \"IndexedColors\": [1, 0, 0], \"Annotations\": [1, \"a\", 1, \"b\"]}]",
         "preset 'c': the value 1 is annotated twice", CVR_ERR_PARSE},
        {"[{\"Name\": \"c\", \"IndexedColors\": [1, 0], \"Annotations\": [1, \"a\"]}]",
         "IndexedColors has 2 numbers, not a positive multiple of 3", CVR_ERR_PARSE},
        {"[{\"Name\": \"c\", \"IndexedColors\": [1, 0, 2], \"Annotations\": [1, \"a\"]}]",
         "IndexedColors colour 0: 2 not in [0, 1]", CVR_ERR_PARSE},
        {"[{\"Name\": \"c\", \"IndexedColors\": [1, 0, 0], \"Annotations\": [1]}]",
         "preset 'c': Annotations is not a list of value, label pairs", CVR_ERR_PARSE},
    };
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        tf = NULL;
        cvr_status st = cvr_tf_parse_preset(ctx, cases[i].json, strlen(cases[i].json), "i.json", NULL, &tf);
        if (st != cases[i].st || !strstr(cvr_ctx_errmsg(ctx), cases[i].want))
            print_message("case %zu: %s '%s'\n", i, cvr_status_str(st), cvr_ctx_errmsg(ctx));
        assert_int_equal(st, cases[i].st);
        assert_non_null(strstr(cvr_ctx_errmsg(ctx), cases[i].want));
        assert_null(tf);
    }
    cvr_ctx_destroy(ctx);
}

static void test_opacity_midpoint_sharpness(void **state)
{
    (void)state;
    static const double cases[][2] = {{0.5, 0}, {0.3, 0}, {0.5, 0.5}, {0.8, 0.3}, {0.4, 1.0}, {0.5, 0.995}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        double mid = cases[c][0], sharp = cases[c][1];
        char j[512];
        snprintf(j, sizeof j,
                 "[{\"Name\": \"o\", \"RGBPoints\": [0, 0, 0, 0, 1, 1, 1, 1], \"Points\": [0, 0.1, %.17g, %.17g, 0.5, "
                 "0.9, 0.5, 0, 1, 0.2, 0.5, 0]}]",
                 mid, sharp);
        cvr_tf *tf = parse(j, NULL);
        double worst = 0;
        for (int k = 0; k <= 20000; k++) {
            double x = k / 20000.0, v[4], ref;
            if (x < 0.5) ref = ref_opacity(x / 0.5, 0.1, 0.9, mid, sharp);
            else ref = ref_opacity((x - 0.5) / 0.5, 0.9, 0.2, 0.5, 0);
            cvr_tf_eval(tf, x, v);
            /* a step's position itself belongs to either side */
            if (sharp > 0.99 && fabs(x - 0.5 * mid) < 1e-9) continue;
            worst = fmax(worst, fabs(-expm1(-v[3]) - ref));
        }
        print_message("midpoint %g sharpness %g: %zu points, max opacity error %.3g\n", mid, sharp,
                      cvr_tf_num_points(tf), worst);
        assert_true(worst <= 1.0 / 512);
        cvr_tf_destroy(tf);
    }
}

static const char *MANY = "[\n"
                          " {\"Name\": \"first\", \"ColorSpace\": \"RGB\", \"RGBPoints\": [0, 1, 0, 0, 1, 1, 0, 0]},\n"
                          " {\"Name\": \"second\", \"ColorSpace\": \"RGB\", \"RGBPoints\": [0, 0, 1, 0, 1, 0, 1, 0],\n"
                          "  \"NanColor\": [1, 1, 0]},\n"
                          " {\"Name\": \"third\", \"ColorSpace\": \"Lab/CIEDE2000\", \"RGBPoints\": [0, 0, 0, 1, 1, 0, 0, 1]}\n"
                          "]\n";

static void test_several_presets(void **state)
{
    (void)state;
    cvr_tf *tf = parse(MANY, "second");
    double v[4], nan[3];
    cvr_tf_eval(tf, 0.3, v);
    assert_true(v[0] == 0 && v[1] == 1);
    assert_int_equal(cvr_tf_nan_color(tf, nan), 1);
    assert_true(nan[0] == 1 && nan[1] == 1 && nan[2] == 0);
    cvr_tf_destroy(tf);
    tf = parse(MANY, "first");
    cvr_tf_eval(tf, 0.3, v);
    assert_true(v[0] == 1);
    cvr_tf_destroy(tf);

    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    tf = (cvr_tf *)1;
    assert_int_equal(cvr_tf_parse_preset(ctx, MANY, strlen(MANY), "many.json", NULL, &tf), CVR_ERR_ARG);
    assert_null(tf);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "many.json: 3 presets"));
    assert_int_equal(cvr_tf_parse_preset(ctx, MANY, strlen(MANY), "many.json", "fourth", &tf), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "no preset named 'fourth'"));
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "'first', 'second', 'third'"));
    assert_int_equal(cvr_tf_parse_preset(ctx, MANY, strlen(MANY), "many.json", "third", &tf), CVR_ERR_UNSUPPORTED);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "preset 'third': ColorSpace 'Lab/CIEDE2000' is not supported"));
    cvr_ctx_destroy(ctx);
}

/* PV9: trailing commas, as ParaView's current ColorMaps.json has them; PV10: a repeated name */
static void test_trailing_commas_and_repeats(void **state)
{
    (void)state;
    static const char T[] = "[\n {\"Name\": \"a\", \"ColorSpace\": \"RGB\", \"RGBPoints\": [0, 1, 0, 0, 1, 1, 0, 0,],},\n"
                            " {\"Name\": \"a\", \"RGBPoints\": [0, 0, 1, 0, 1, 0, 1, 0], \"Note\": \"x,]\"},\n]\n";
    cvr_tf *tf = parse(T, "a");
    double v[4];
    cvr_tf_eval(tf, 0.5, v);
    assert_true(v[0] == 1 && v[1] == 0);
    cvr_tf_destroy(tf);
    tf = parse(T, "a#2"); /* the second 'a' */
    cvr_tf_eval(tf, 0.5, v);
    assert_true(v[0] == 0 && v[1] == 1);
    cvr_tf_destroy(tf);
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(cvr_tf_parse_preset(ctx, T, strlen(T), "t.json", "a#3", &tf), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "no preset named 'a#3'"));
    /* still not JSON: a comma with nothing before it, two commas */
    static const char B1[] = "[,]", B2[] = "[{\"Name\": \"a\", \"RGBPoints\": [0, 1, 0, 0,,]}]";
    assert_int_equal(cvr_tf_parse_preset(ctx, B1, strlen(B1), "b.json", NULL, &tf), CVR_ERR_PARSE);
    assert_int_equal(cvr_tf_parse_preset(ctx, B2, strlen(B2), "b.json", NULL, &tf), CVR_ERR_PARSE);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "b.json: byte "));
    /* ParaView's own files: 6.0's (Blues twice) and the current one (a trailing comma) */
    char *list = NULL;
    assert_int_equal(cvr_tf_list_presets(ctx, "tests/data/paraview-master-ColorMaps.json", &list), CVR_OK);
    assert_non_null(strstr(list, "Cool to Warm\tDiverging\tread\n"));
    free(list);
    assert_int_equal(cvr_tf_list_presets(ctx, "tests/data/paraview-6.0.1-ColorMaps.json", &list), CVR_OK);
    assert_non_null(strstr(list, "\nBlues\tLab\tread\n"));
    assert_non_null(strstr(list, "\nBlues#2\t"));
    free(list);
    assert_int_equal(cvr_tf_load_preset(ctx, "tests/data/paraview-master-ColorMaps.json", "Viridis", &tf), CVR_OK);
    cvr_tf_destroy(tf);
    cvr_ctx_destroy(ctx);
}

/* The same function: every point and 2000 samples within 1e-12 (opacity relative). */
static void assert_same_tf(const cvr_tf *a, const cvr_tf *b)
{
    assert_int_equal(cvr_tf_is_normalized(a), cvr_tf_is_normalized(b));
    const cvr_tf_point *pa = cvr_tf_points_abs(a);
    double lo = pa[0].s, hi = pa[cvr_tf_num_points(a) - 1].s;
    if (cvr_tf_is_normalized(a)) lo = 0, hi = 1;
    /* a normalized function is compared over the data range (PW1 clips it there) */
    int k0 = cvr_tf_is_normalized(a) ? 0 : -10, k1 = cvr_tf_is_normalized(a) ? 2000 : 2010;
    for (int k = k0; k <= k1; k++) {
        double s = lo + (hi - lo) * k / 2000.0, va[4], vb[4];
        cvr_tf_eval(a, s, va);
        cvr_tf_eval(b, s, vb);
        for (int i = 0; i < 4; i++) {
            if (fabs(va[i] - vb[i]) > 1e-12 * fmax(1.0, fabs(va[i])))
                print_message("s %.17g channel %d: %.17g against %.17g\n", s, i, va[i], vb[i]);
            assert_true(fabs(va[i] - vb[i]) <= 1e-12 * fmax(1.0, fabs(va[i])));
        }
    }
}

static char *export_tf(const cvr_tf *tf, const char *name)
{
    char *text = NULL;
    size_t len = 0;
    assert_int_equal(cvr_tf_export_paraview(NULL, tf, name, &text, &len), CVR_OK);
    assert_int_equal(strlen(text), len);
    return text;
}

static void round_trip(cvr_tf *tf, int same_points)
{
    char *j1 = export_tf(tf, "round \"trip\"");
    cvr_tf *back = parse(j1, NULL);
    if (same_points) assert_int_equal(cvr_tf_num_points(back), cvr_tf_num_points(tf));
    assert_same_tf(tf, back);
    double n1[3], n2[3];
    assert_int_equal(cvr_tf_nan_color(tf, n1), cvr_tf_nan_color(back, n2));
    /* and the bytes of a second export are the first's */
    char *j2 = export_tf(back, "round \"trip\"");
    assert_string_equal(j1, j2);
    cvr_tf *again = parse(j2, "round \"trip\"");
    assert_int_equal(cvr_tf_num_points(again), cvr_tf_num_points(back));
    free(j1);
    free(j2);
    cvr_tf_destroy(back);
    cvr_tf_destroy(again);
}

static void test_round_trip(void **state)
{
    (void)state;
    cvr_tf *tf = NULL;
    /* the default (normalized, points at 0 and 1): the same points back */
    assert_int_equal(cvr_tf_create_default(NULL, &tf), CVR_OK);
    char *j = export_tf(tf, NULL);
    cvr_tf *back = parse(j, "cvr");
    print_message("default: %zu points exported as %zu\n", cvr_tf_num_points(tf), cvr_tf_num_points(back));
    free(j);
    cvr_tf_destroy(back);
    round_trip(tf, 0);
    cvr_tf_destroy(tf);
    /* absolute, with a step and constant opacity: no cut needed, the same points */
    const cvr_tf_point abs_pts[] = {{-3.5, 0, 0, 1, 2}, {1.25, 1, 1, 1, 2}, {1.25, 1, 0, 0, 0.5}, {7, 0.2, 0.4, 0.6, 0.5}};
    assert_int_equal(cvr_tf_create(NULL, abs_pts, 4, 0, &tf), CVR_OK);
    round_trip(tf, 1);
    cvr_tf_destroy(tf);
    /* normalized with points outside [0, 1] (clipped, PW1) */
    const cvr_tf_point out_pts[] = {{-0.5, 0, 0, 0, 0}, {0.4, 0.5, 0.25, 1, 3}, {1.5, 1, 1, 1, 0}};
    assert_int_equal(cvr_tf_create(NULL, out_pts, 3, 1, &tf), CVR_OK);
    round_trip(tf, 0);
    cvr_tf_destroy(tf);
    /* a preset with NanColor, Diverging */
    tf = parse("[{\"Name\": \"d\", \"ColorSpace\": \"Diverging\", \"NanColor\": [0.25, 0, 1], \"RGBPoints\": [0, 0.23, "
               "0.3, 0.75, 1, 0.7, 0.016, 0.15], \"Points\": [0, 0, 0.5, 0, 1, 1, 0.5, 0]}]",
               NULL);
    round_trip(tf, 0); /* o reaching 1: the writer's tighter tolerance cuts the last piece once more */
    cvr_tf_destroy(tf);
    /* shock.txt, the data example */
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    assert_int_equal(cvr_tf_load(ctx, "data/tf/shock.txt", &tf), CVR_OK);
    round_trip(tf, 0);
    cvr_tf_destroy(tf);
    cvr_ctx_destroy(ctx);
}

/* PW2: ParaView's linear o between the exported points against cvr's 1 - exp(-tau). */
static void test_export_opacity_convention(void **state)
{
    (void)state;
    const cvr_tf_point pts[] = {{0, 0, 0, 1, 0}, {0.5, 0, 1, 0, 4}, {1, 1, 0, 0, 0.1}};
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_create(NULL, pts, 3, 1, &tf), CVR_OK);
    char *j = NULL;
    assert_int_equal(cvr_tf_export_paraview(NULL, tf, "o", &j, NULL), CVR_OK);
    /* read the Points list back with the test's own scan (the exported layout is one point a line) */
    size_t at = (size_t)(strstr(j, "\"Points\" : [") - j);
    at += strcspn(j + at, "\n") + 1;
    static double x[8192], o[8192];
    int n = 0;
    while (n < 8192 && sscanf(j + at, " %lf, %lf, 0.5, 0", &x[n], &o[n]) == 2) {
        n++;
        at += strcspn(j + at, "\n") + 1;
    }
    print_message("exported %d opacity points\n", n);
    assert_true(n > 3);
    assert_true(x[0] == 0 && x[n - 1] == 1);
    double worst = 0;
    for (int k = 0; k + 1 < n; k++)
        for (int i = 0; i <= 64; i++) {
            double t = i / 64.0, s = x[k] + t * (x[k + 1] - x[k]), v[4];
            cvr_tf_eval(tf, s, v);
            worst = fmax(worst, fabs((o[k] + t * (o[k + 1] - o[k])) - -expm1(-v[3])));
        }
    print_message("ParaView's linear o against cvr: %.3g\n", worst);
    assert_true(worst <= 1.0 / 4096 + 1e-9);
    /* at the middle point (s = 0.5, tau 4): o = 1 - exp(-tau) */
    for (int k = 0; k < n; k++)
        if (x[k] == 0.5) assert_true(fabs(o[k] - -expm1(-4.0)) < 1e-15);
    free(j);
    cvr_tf_destroy(tf);
}

static void test_export_bytes_and_locale(void **state)
{
    (void)state;
    cvr_tf *tf = NULL;
    const cvr_tf_point pts[] = {{0, 0.1, 0.2, 0.3, 0.5}, {1, 1.0 / 3.0, 0.5, 0.75, 0.5}};
    assert_int_equal(cvr_tf_create(NULL, pts, 2, 1, &tf), CVR_OK);
    char *j = export_tf(tf, "bytes");
    const char *want = "[\n\t{\n\t\t\"ColorSpace\" : \"RGB\",\n\t\t\"Creator\" : \"cvr tf export\",\n"
                       "\t\t\"Name\" : \"bytes\",\n\t\t\"Points\" : [\n\t\t\t0, 0.3934693402873666, 0.5, 0,\n"
                       "\t\t\t1, 0.3934693402873666, 0.5, 0\n\t\t],\n\t\t\"RGBPoints\" : [\n\t\t\t0, 0.1, 0.2, 0.3,\n"
                       "\t\t\t1, 0.3333333333333333, 0.5, 0.75\n\t\t],\n\t\t\"cvrSpace\" : \"normalized\"\n\t}\n]\n";
    if (strcmp(j, want)) print_message("got:\n%s", j);
    assert_string_equal(j, want);
    const char *locs[] = {"de_DE.UTF-8", "de_DE.utf8", "fr_FR.UTF-8", "ru_RU.UTF-8"};
    int tried = 0;
    for (size_t i = 0; i < sizeof locs / sizeof locs[0]; i++) {
        if (!setlocale(LC_NUMERIC, locs[i])) continue;
        tried = 1;
        char *jl = export_tf(tf, "bytes");
        cvr_tf *back = parse(jl, NULL);
        setlocale(LC_NUMERIC, "C");
        assert_string_equal(j, jl);
        assert_same_tf(tf, back);
        free(jl);
        cvr_tf_destroy(back);
        break;
    }
    if (!tried) {
        /* none installed: build one for this test (glibc's localedef into the temp dir, LOCPATH) */
        char dir[1024], cmd[2300];
        snprintf(dir, sizeof dir, "%s/locale", tu_tmpdir());
        snprintf(cmd, sizeof cmd, "mkdir -p '%s' && localedef -i de_DE -f UTF-8 '%s/de_DE.UTF-8' >/dev/null 2>&1", dir,
                 dir);
        if (tu_run(cmd, NULL, 0) == 0 && setenv("LOCPATH", dir, 1) == 0 && setlocale(LC_NUMERIC, "de_DE.UTF-8")) {
            char probe[32];
            snprintf(probe, sizeof probe, "%.1f", 0.5);
            assert_string_equal(probe, "0,5"); /* the locale is in force for printf */
            char *jl = export_tf(tf, "bytes");
            cvr_tf *back = parse(jl, NULL);
            setlocale(LC_NUMERIC, "C");
            assert_string_equal(j, jl);
            assert_same_tf(tf, back);
            free(jl);
            cvr_tf_destroy(back);
            tried = 1;
        }
    }
    if (!tried) print_message("no decimal-comma locale (none installed, localedef failed): locale part skipped\n");
    free(j);
    cvr_tf_destroy(tf);
}

static void test_load_files(void **state)
{
    (void)state;
    char path[512], path2[512], text[512];
    snprintf(path, sizeof path, "%s/many.json", tu_tmpdir());
    snprintf(path2, sizeof path2, "%s/one.preset", tu_tmpdir());
    assert_int_equal(tu_write_file(path, MANY, strlen(MANY)), 0);
    const char *one = "  \n[{\"Name\": \"x\", \"RGBPoints\": [0, 0, 0, 0, 1, 1, 1, 1]}]";
    assert_int_equal(tu_write_file(path2, one, strlen(one)), 0);
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    cvr_tf *tf = NULL;
    /* PV1: .json by name, and by content */
    assert_int_equal(cvr_tf_load(ctx, path, &tf), CVR_ERR_ARG);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "3 presets"));
    assert_int_equal(cvr_tf_load_preset(ctx, path, "second", &tf), CVR_OK);
    cvr_tf_destroy(tf);
    assert_int_equal(cvr_tf_load(ctx, path2, &tf), CVR_OK);
    assert_int_equal(cvr_tf_num_points(tf), 2);
    /* written and read back from a file */
    snprintf(text, sizeof text, "%s/out.json", tu_tmpdir());
    assert_int_equal(cvr_tf_write_paraview(ctx, tf, "w", text), CVR_OK);
    cvr_tf *back = NULL;
    assert_int_equal(cvr_tf_load(ctx, text, &back), CVR_OK);
    assert_same_tf(tf, back);
    cvr_tf_destroy(back);
    assert_int_equal(cvr_tf_write_paraview(ctx, tf, "w", "/nonexistent-dir/x.json"), CVR_ERR_IO);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "/nonexistent-dir/x.json"));
    cvr_tf_destroy(tf);
    /* a text-format file still loads as before */
    assert_int_equal(cvr_tf_load(ctx, "data/tf/default.txt", &tf), CVR_OK);
    cvr_tf_destroy(tf);
    assert_int_equal(cvr_tf_load_preset(ctx, "data/tf/default.txt", NULL, &tf), CVR_ERR_PARSE);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "data/tf/default.txt: byte 0 (line 1): not valid JSON"));
    cvr_ctx_destroy(ctx);
}

static void test_errors(void **state)
{
    (void)state;
    static const struct {
        const char *json, *want;
        cvr_status st;
    } cases[] = {
        {"[{\"Name\": \"odd\", \"RGBPoints\": [0, 0, 0, 0, 1, 1, 1]}]",
         "bad.json: preset 'odd': RGBPoints has 7 numbers, not a positive multiple of 4", CVR_ERR_PARSE},
        {"[{\"Name\": \"six\", \"RGBPoints\": [0, 0, 0, 0, 1, 1]}]", "RGBPoints has 6 numbers", CVR_ERR_PARSE},
        {"[{\"Name\": \"e\", \"RGBPoints\": []}]", "RGBPoints has 0 numbers", CVR_ERR_PARSE},
        {"[{\"Name\": \"c\", \"RGBPoints\": [0, 0, 2, 0]}]", "preset 'c': RGBPoints point 0: colour 2 not in [0, 1]",
         CVR_ERR_PARSE},
        {"[{\"Name\": \"s\", \"RGBPoints\": [0, 0, \"x\", 0]}]", "preset 's': RGBPoints[2] is not a finite number",
         CVR_ERR_PARSE},
        {"[{\"Name\": \"inf\", \"RGBPoints\": [1e999, 0, 0, 0]}]", "RGBPoints[0] is not a finite number", CVR_ERR_PARSE},
        {"[{\"Name\": \"n\", \"RGBPoints\": 5}]", "preset 'n': RGBPoints is not a list of numbers", CVR_ERR_PARSE},
        {"[{\"Name\": \"p\", \"RGBPoints\": [0, 0, 0, 0], \"Points\": [0, 0.5, 0.5]}]",
         "preset 'p': Points has 3 numbers, not a positive multiple of 4", CVR_ERR_PARSE},
        {"[{\"Name\": \"po\", \"RGBPoints\": [0, 0, 0, 0], \"Points\": [0, 1.5, 0.5, 0]}]",
         "Points point 0: opacity 1.5 not in [0, 1]", CVR_ERR_PARSE},
        {"[{\"Name\": \"pm\", \"RGBPoints\": [0, 0, 0, 0], \"Points\": [0, 0.5, 0, 0]}]",
         "Points point 0: midpoint 0 must be in (0, 1)", CVR_ERR_PARSE},
        {"[{\"Name\": \"nan\", \"RGBPoints\": [0, 0, 0, 0], \"NanColor\": [1, 1]}]",
         "preset 'nan': NanColor must be 3 numbers in [0, 1]", CVR_ERR_PARSE},
        {"[{\"Name\": \"h\", \"ColorSpace\": \"Lab/CIEDE2000\", \"RGBPoints\": [0, 0, 0, 0]}]",
         "ColorSpace 'Lab/CIEDE2000' is not supported", CVR_ERR_UNSUPPORTED},
        {"[{\"Name\": \"cat\", \"IndexedColors\": [1, 0, 0]}]", "preset 'cat': a categorical colour map (IndexedColors)",
         CVR_ERR_UNSUPPORTED},
        {"[{\"Name\": \"none\"}]", "preset 'none': no RGBPoints", CVR_ERR_PARSE},
        {"[{\"Name\": 3, \"RGBPoints\": [0, 0, 0, 0]}]", "a preset's Name is not a string", CVR_ERR_PARSE},
        {"[{\"Name\": \"cs\", \"ColorSpace\": 1, \"RGBPoints\": [0, 0, 0, 0]}]", "ColorSpace is not a string",
         CVR_ERR_PARSE},
        {"[{\"Name\": \"sp\", \"cvrSpace\": \"both\", \"RGBPoints\": [0, 0, 0, 0]}]", "cvrSpace must be", CVR_ERR_PARSE},
        {"[]", "bad.json: an empty list, no preset", CVR_ERR_PARSE},
        {"[1]", "bad.json: entry 0 of the list is not a preset object", CVR_ERR_PARSE},
        {"\"text\"", "bad.json: not a ParaView colour-map preset", CVR_ERR_PARSE},
        {"[{\"Name\": \"a\",\n \"RGBPoints\": [0, 0, 0, 0,,]}]", "bad.json: byte 41 (line 2): not valid JSON", CVR_ERR_PARSE},
        {"[{\"Name\": \"a\", \"RGBPoints\": [0, 0, 0", "bad.json: byte", CVR_ERR_PARSE},
        {"[{\"Name\": \"a\", \"RGBPoints\": [0, 0, 0, 0]}] x", "byte 43 (line 1): text after the JSON value", CVR_ERR_PARSE},
        {"", "bad.json: byte 0 (line 1): not valid JSON", CVR_ERR_PARSE},
    };
    cvr_ctx *ctx = NULL;
    assert_int_equal(cvr_ctx_create(&ctx), CVR_OK);
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        cvr_tf *tf = (cvr_tf *)1;
        cvr_status st = cvr_tf_parse_preset(ctx, cases[i].json, strlen(cases[i].json), "bad.json", NULL, &tf);
        if (st != cases[i].st || !strstr(cvr_ctx_errmsg(ctx), cases[i].want))
            print_message("case %zu: status %s, message '%s', wanted '%s'\n", i, cvr_status_str(st), cvr_ctx_errmsg(ctx),
                          cases[i].want);
        assert_int_equal(st, cases[i].st);
        assert_non_null(strstr(cvr_ctx_errmsg(ctx), cases[i].want));
        assert_null(tf);
    }
    /* a NUL byte inside; NULL arguments; the file-size limit */
    cvr_tf *tf = NULL;
    assert_int_equal(cvr_tf_parse_preset(ctx, "[\0]", 3, "z.json", NULL, &tf), CVR_ERR_PARSE);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "z.json: contains a NUL byte"));
    assert_int_equal(cvr_tf_parse_preset(ctx, NULL, 0, "z.json", NULL, &tf), CVR_ERR_ARG);
    assert_int_equal(cvr_tf_parse_preset(ctx, "[]", 2, "z.json", NULL, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_tf_export_paraview(ctx, NULL, "x", (char **)&tf, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_tf_export_paraview(ctx, NULL, "x", NULL, NULL), CVR_ERR_ARG);
    assert_int_equal(cvr_tf_nan_color(NULL, NULL), 0);
    cvr_limits lim = {0, 0, 16, 0, 0};
    assert_int_equal(cvr_ctx_set_limits(ctx, &lim), CVR_OK);
    const char *big = "[{\"Name\": \"a\", \"RGBPoints\": [0, 0, 0, 0]}]";
    assert_int_equal(cvr_tf_parse_preset(ctx, big, strlen(big), "big.json", NULL, &tf), CVR_ERR_LIMIT);
    assert_non_null(strstr(cvr_ctx_errmsg(ctx), "big.json: limit max_file_bytes"));
    cvr_ctx_destroy(ctx);
}

/* PV8: presets parsed by several threads at once (valid and malformed text, each thread its own
 * context) give what one thread gives; under ThreadSanitizer (make tsan) this also shows that
 * cJSON's global error position is only written under the lock. */
typedef struct preset_job {
    int ok, bad;
} preset_job;

static void *preset_worker(void *arg)
{
    preset_job *j = arg;
    static const char good[] = "[{\"Name\": \"g\", \"ColorSpace\": \"RGB\", \"RGBPoints\": [0, 0, 0, 1, 1, 1, 0, 0]}]";
    static const char bad[] = "[{\"Name\": \"b\", \"RGBPoints\": [0, 0, 0, 1, 1, 1, 0]";
    cvr_ctx *c = NULL;
    if (cvr_ctx_create(&c) != CVR_OK) return NULL;
    for (int i = 0; i < 200; i++) {
        cvr_tf *tf = NULL;
        if (cvr_tf_parse_preset(c, good, sizeof good - 1, "good.json", NULL, &tf) == CVR_OK) j->ok++;
        cvr_tf_destroy(tf);
        tf = NULL;
        if (cvr_tf_parse_preset(c, bad, sizeof bad - 1, "bad.json", NULL, &tf) == CVR_ERR_PARSE &&
            strstr(cvr_ctx_errmsg(c), "bad.json"))
            j->bad++;
        cvr_tf_destroy(tf);
    }
    cvr_ctx_destroy(c);
    return NULL;
}

static void test_threads(void **state)
{
    (void)state;
    pthread_t th[4];
    preset_job jobs[4];
    memset(jobs, 0, sizeof jobs);
    for (int t = 0; t < 4; t++) assert_int_equal(pthread_create(&th[t], NULL, preset_worker, &jobs[t]), 0);
    for (int t = 0; t < 4; t++) {
        assert_int_equal(pthread_join(th[t], NULL), 0);
        assert_int_equal(jobs[t].ok, 200);
        assert_int_equal(jobs[t].bad, 200);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rgb_preset),
        cmocka_unit_test(test_no_points_default_ramp),
        cmocka_unit_test(test_lab_accuracy),
        cmocka_unit_test(test_diverging_accuracy),
        cmocka_unit_test(test_diverging_short_hue),
        cmocka_unit_test(test_hsv),
        cmocka_unit_test(test_step),
        cmocka_unit_test(test_indexed),
        cmocka_unit_test(test_opacity_midpoint_sharpness),
        cmocka_unit_test(test_several_presets),
        cmocka_unit_test(test_trailing_commas_and_repeats),
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_export_opacity_convention),
        cmocka_unit_test(test_export_bytes_and_locale),
        cmocka_unit_test(test_load_files),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_threads),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
