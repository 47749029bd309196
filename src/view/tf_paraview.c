/* tf_paraview.c — reading ParaView colour-map presets (the JSON ParaView's "Export" writes: a
 * list of objects with Name, ColorSpace, RGBPoints, optional Points for opacity, NanColor) into
 * the control points of a cvr transfer function. JSON is parsed by cJSON (Debian libcjson-dev),
 * never by hand. The writer is tf_paraview_write.c; transfer.c calls this file (cvr_tf_load of a
 * .json file, cvr_tf_load_preset, cvr_tf_parse_preset) and makes the cvr_tf.
 *
 * Rules:
 *  PV1  a file is a preset when its name ends in ".json" or its first non-blank byte is '[' or
 *       '{'; the top level is a list of preset objects (or one object). Without a preset name a
 *       file must hold exactly one preset; with one, the first object whose Name equals it.
 *  PV2  RGBPoints: x r g b quadruples (a multiple of 4, at least one), finite, r g b in [0, 1];
 *       Points: x opacity midpoint sharpness quadruples, opacity in [0, 1], 0 < midpoint < 1,
 *       0 <= sharpness <= 1; NanColor: 3 (or 4, the 4th ignored) numbers in [0, 1]. Points are
 *       sorted by x stably (equal x make a step, as ParaView's AllowDuplicateScalars).
 *  PV3  positions: like ParaView's default when a preset is applied ("rescale to the data
 *       range"), each list is rescaled from its own [first x, last x] onto the grid's scalar
 *       range: the cvr function is normalized, x -> (x - x0) / (x1 - x0) (all 0 when x1 = x0).
 *       A preset carrying "cvrSpace": "absolute" (cvr tf export of an absolute function) keeps
 *       its x as absolute scalar values; ParaView ignores the key (load it with "use preset
 *       range" for the same meaning there).
 *  PV4  colour spaces: RGB is used as is. Lab and Diverging (Moreland 2009, in Msh space, as
 *       vtkColorTransferFunction) are converted to piecewise-linear RGB: each segment is cut into
 *       n = 1, 2, 4, ... 4096 equal pieces (Diverging from 2, so its white midpoint is a node)
 *       until, at 15 check points inside every piece, each channel of the linear interpolation
 *       is within 1/2048 of ParaView's colour (the promise is 1/512; tests/test_tf_paraview.c
 *       checks it against its own implementation; make xcheck against vtkColorTransferFunction).
 *  PV4a Diverging hue as VTK 9.7: h1 + s * d with d = h2 - h1 reduced to [-pi, pi] the way VTK
 *       does (below -pi: + 2 pi, the short way; above pi: 2 pi - d, VTK's sign kept). Where
 *       |h2 - h1| <= pi this is the (1 - s) h1 + s h2 cvr always used, kept bit for bit. Where it
 *       leaves VTK's colour at s = 1 more than the tolerance off b's own (the path ends short of
 *       b's hue: ParaView 6.0's "Viridis (matplotlib)"), the segment ends at VTK's colour and
 *       steps to b's at b (VTK draws its s = 1 colour at b itself: one scalar value differs).
 *  PV4b Step (VTK_CTF_STEP): each segment (x_k, x_k+1] in x_k+1's colour, x <= x_0 in x_0's: a
 *       step at each node; at a node itself cvr draws the next colour (T3), VTK the node's own.
 *  PV4c HSV: vtkMath's RGB <-> HSV, hue, saturation and value linear; HSVWrap (the short way
 *       round the hue circle) only when the preset has "HSVWrap": 1 or true, since ParaView's
 *       lookup tables have it off (vtkColorTransferFunction's own default is on): ParaView's
 *       "Blue to Red Rainbow" goes blue, cyan, green, yellow, red. Converted as PV4.
 *       Lab/CIEDE2000 is refused with the reason (VTK searches a shortest path through a grid of
 *       the RGB cube by CIEDE2000 distance, vtkCIEDE2000; cvr does not reproduce it), as are
 *       colour spaces ParaView does not have ("CIELAB").
 *  PV5  opacity: ParaView's Points are an opacity o per "scalar opacity unit distance" U_pv
 *       (vtkVolumeProperty's ScalarOpacityUnitDistance): over a thickness d the opacity is
 *       1 - (1 - o)^(d / U_pv). cvr's is 1 - exp(-tau d / U). With U = U_pv the two agree
 *       exactly when tau = -ln(1 - o), o = 1 - exp(-tau). o is capped at 1 - 2^-20 (tau <= 20 ln 2,
 *       13.86). ParaView interpolates o (linear, or vtkPiecewiseFunction's midpoint/sharpness
 *       curve), cvr interpolates tau linearly: each segment (split at its midpoint) is cut into
 *       n = 1, 2, 4, ... 4096 pieces until 1 - exp(-tau) is within 1/2048 of ParaView's o at the
 *       check points; sharpness > 0.99 is ParaView's step at the midpoint. Without Points the
 *       opacity is cvr's default ramp: tau 0 at the first RGBPoint to 1 at the last.
 *  PV6  the colour and opacity lists are merged at the union of their positions, each evaluated
 *       there as cvr_tf_eval would (clamped outside its own range); where either has a step, two
 *       points (the value just below, then at and above).
 *  PV7  every error names the file, the preset and what is wrong; a JSON syntax error gives the
 *       byte offset and line where cJSON stopped. cJSON keeps its last error position in a global
 *       (cJSON_GetErrorPtr), which cvr never reads but every parse writes.
 *  PV8  so that loading presets is thread-safe like the rest of the library, every cJSON parse
 *       runs under one process-wide mutex (cjson_lock): the only state it guards is cJSON's own
 *       global; cvr keeps none.
 *  PV9  trailing commas: ParaView's own ColorMaps.json ends in "},\n]" (since September 2025)
 *       and ParaView reads it (jsoncpp allows them); cJSON does not. Before cJSON parses the
 *       text, a pre-pass replaces by a space each comma that is outside a string, follows a
 *       value (the previous non-blank byte is not '[', '{', ',' or ':') and is followed by
 *       white space and ']' or '}'. It only tracks strings (a '"' opens one, a backslash escapes
 *       the next byte inside one, a '"' closes it); cJSON still parses everything else, and
 *       byte offsets in messages are unchanged.
 *  PV10 a name repeated in a file (ParaView 6.0's "Blues" appears twice) is picked by NAME for
 *       the first, NAME#2, NAME#3 ... for the later ones (a preset actually named "NAME#2"
 *       wins); cvr_tf_list_presets lists each with its selectable name.
 *  PV11 categorical presets (IndexedColors, no RGBPoints) with Annotations (value, label pairs,
 *       values JSON numbers, none twice): an absolute function in which annotated value k has
 *       IndexedColors' colour k modulo their count (vtkColorTransferFunction's indexed lookup);
 *       between two annotated values the nearer one's colour (a step at the midpoint, the upper
 *       colour at it), outside them the nearest's. VTK draws values that are not annotated in the
 *       NanColor; cvr interpolates scalars inside cells, so it draws each region in the category
 *       nearest to it. Without Annotations (ParaView's Brewer and other categorical presets: the
 *       user annotates values from the data) the preset is refused with the reason. */
#include "view/view_internal.h"
#include "core/ctx_internal.h"
#include <cJSON.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PV_TOL (1.0 / 2048.0)
#define PV_MAX_PIECES 4096
#define PV_MAX_POINTS ((size_t)1 << 22)
#define PV_CHECKS 15

/* ---- sRGB, XYZ, Lab, Msh (vtkMath / vtkColorTransferFunction) ---- */

static void rgb_to_lab(const double rgb[3], double lab[3])
{
    double c[3];
    for (int i = 0; i < 3; i++) c[i] = rgb[i] > 0.04045 ? pow((rgb[i] + 0.055) / 1.055, 2.4) : rgb[i] / 12.92;
    double x = c[0] * 0.4124 + c[1] * 0.3576 + c[2] * 0.1805;
    double y = c[0] * 0.2126 + c[1] * 0.7152 + c[2] * 0.0722;
    double z = c[0] * 0.0193 + c[1] * 0.1192 + c[2] * 0.9505;
    double v[3] = {x / 0.9505, y / 1.0, z / 1.089};
    for (int i = 0; i < 3; i++) v[i] = v[i] > 0.008856 ? cbrt(v[i]) : 7.787 * v[i] + 16.0 / 116.0;
    lab[0] = 116.0 * v[1] - 16.0;
    lab[1] = 500.0 * (v[0] - v[1]);
    lab[2] = 200.0 * (v[1] - v[2]);
}

static void lab_to_rgb(const double lab[3], double rgb[3])
{
    double vy = (lab[0] + 16.0) / 116.0, vx = lab[1] / 500.0 + vy, vz = vy - lab[2] / 200.0;
    double v[3] = {vx, vy, vz};
    for (int i = 0; i < 3; i++) {
        double c3 = v[i] * v[i] * v[i];
        v[i] = c3 > 0.008856 ? c3 : (v[i] - 16.0 / 116.0) / 7.787;
    }
    double x = 0.9505 * v[0], y = 1.0 * v[1], z = 1.089 * v[2];
    double c[3] = {x * 3.2406 + y * -1.5372 + z * -0.4986, x * -0.9689 + y * 1.8758 + z * 0.0415,
                   x * 0.0557 + y * -0.2040 + z * 1.0570};
    for (int i = 0; i < 3; i++) c[i] = c[i] > 0.0031308 ? 1.055 * pow(c[i], 1.0 / 2.4) - 0.055 : 12.92 * c[i];
    /* vtkMath::XYZToRGB: scaled down by the largest channel when over 1, negatives to 0 */
    double m = c[0] > c[1] ? c[0] : c[1];
    if (c[2] > m) m = c[2];
    if (m > 1.0)
        for (int i = 0; i < 3; i++) c[i] /= m;
    for (int i = 0; i < 3; i++) rgb[i] = c[i] < 0.0 ? 0.0 : (c[i] > 1.0 ? 1.0 : c[i]);
}

static void lab_to_msh(const double lab[3], double msh[3])
{
    msh[0] = sqrt(lab[0] * lab[0] + lab[1] * lab[1] + lab[2] * lab[2]);
    msh[1] = msh[0] > 0.001 ? acos(lab[0] / msh[0]) : 0.0;
    msh[2] = msh[1] > 0.001 ? atan2(lab[2], lab[1]) : 0.0;
}

static void msh_to_lab(const double msh[3], double lab[3])
{
    lab[0] = msh[0] * cos(msh[1]);
    lab[1] = msh[0] * sin(msh[1]) * cos(msh[2]);
    lab[2] = msh[0] * sin(msh[1]) * sin(msh[2]);
}

static const double PV_PI = 3.14159265358979323846;

/* a1 - a2 reduced to [-pi, pi] as VTK 9.7's vtkColorTransferFunction does it (PV4a): a negative
 * difference below -pi gains 2 pi (the short way round); a positive one above pi becomes
 * 2 pi - d, the short way's length but positive (VTK's quirk, kept: cvr matches what ParaView
 * draws). */
static double angle_diff_signed(double a1, double a2)
{
    double d = a1 - a2;
    if (d >= 0.0) {
        while (d >= 2.0 * PV_PI) d -= 2.0 * PV_PI;
        if (d > PV_PI) d = 2.0 * PV_PI - d;
    } else {
        while (d <= -2.0 * PV_PI) d += 2.0 * PV_PI;
        if (d < -PV_PI) d = d + 2.0 * PV_PI;
    }
    return d;
}

static double adjust_hue(const double msh[3], double unsat_m)
{
    if (msh[0] >= unsat_m - 0.1) return msh[2];
    double spin = msh[1] * sqrt(unsat_m * unsat_m - msh[0] * msh[0]) / (msh[0] * sin(msh[1]));
    return msh[2] > -0.3 * PV_PI ? msh[2] + spin : msh[2] - spin;
}

enum { CS_RGB, CS_LAB, CS_DIVERGING, CS_HSV, CS_HSV_WRAP, CS_STEP };

/* vtkMath::RGBToHSV / HSVToRGB (hue in [0, 1]) */
static void rgb_to_hsv(const double c[3], double hsv[3])
{
    double mx = c[0], mn = c[0];
    if (c[1] > mx) mx = c[1];
    else if (c[1] < mn) mn = c[1];
    if (c[2] > mx) mx = c[2];
    else if (c[2] < mn) mn = c[2];
    hsv[2] = mx;
    hsv[1] = mx > 0.0 ? (mx - mn) / mx : 0.0;
    double h = 0.0;
    if (hsv[1] > 0.0) {
        if (c[0] == mx) h = (1.0 / 6.0) * (c[1] - c[2]) / (mx - mn);
        else if (c[1] == mx) h = 1.0 / 3.0 + (1.0 / 6.0) * (c[2] - c[0]) / (mx - mn);
        else h = 2.0 / 3.0 + (1.0 / 6.0) * (c[0] - c[1]) / (mx - mn);
        if (h < 0.0) h += 1.0;
    }
    hsv[0] = h;
}

static void hsv_to_rgb(const double hsv[3], double c[3])
{
    double h = hsv[0], r, g, b;
    if (h > 1.0 / 6.0 && h <= 1.0 / 3.0) g = 1.0, r = (1.0 / 3.0 - h) / (1.0 / 6.0), b = 0.0;
    else if (h > 1.0 / 3.0 && h <= 0.5) g = 1.0, b = (h - 1.0 / 3.0) / (1.0 / 6.0), r = 0.0;
    else if (h > 0.5 && h <= 2.0 / 3.0) b = 1.0, g = (2.0 / 3.0 - h) / (1.0 / 6.0), r = 0.0;
    else if (h > 2.0 / 3.0 && h <= 5.0 / 6.0) b = 1.0, r = (h - 2.0 / 3.0) / (1.0 / 6.0), g = 0.0;
    else if (h > 5.0 / 6.0 && h <= 1.0) r = 1.0, b = (1.0 - h) / (1.0 / 6.0), g = 0.0;
    else r = 1.0, g = h / (1.0 / 6.0), b = 0.0;
    double sat = hsv[1], v = hsv[2];
    c[0] = (sat * r + (1.0 - sat)) * v;
    c[1] = (sat * g + (1.0 - sat)) * v;
    c[2] = (sat * b + (1.0 - sat)) * v;
    for (int i = 0; i < 3; i++) c[i] = c[i] < 0.0 ? 0.0 : (c[i] > 1.0 ? 1.0 : c[i]);
}

/* ParaView's colour at fraction s of the segment from c1 to c2. */
static void pv_colour(int space, double s, const double c1[3], const double c2[3], double out[3])
{
    if (space == CS_RGB) {
        for (int i = 0; i < 3; i++) out[i] = (1.0 - s) * c1[i] + s * c2[i];
        return;
    }
    if (space == CS_STEP) { /* PV4b: the segment's upper colour throughout */
        for (int i = 0; i < 3; i++) out[i] = c2[i];
        return;
    }
    if (space == CS_HSV || space == CS_HSV_WRAP) { /* PV4c */
        double h1[3], h2[3], h[3];
        rgb_to_hsv(c1, h1);
        rgb_to_hsv(c2, h2);
        if (space == CS_HSV_WRAP && (h1[0] - h2[0] > 0.5 || h2[0] - h1[0] > 0.5)) {
            if (h1[0] > h2[0]) h1[0] -= 1.0;
            else h2[0] -= 1.0;
        }
        for (int i = 0; i < 3; i++) h[i] = (1.0 - s) * h1[i] + s * h2[i];
        if (h[0] < 0.0) h[0] += 1.0;
        hsv_to_rgb(h, out);
        return;
    }
    double l1[3], l2[3], l[3];
    rgb_to_lab(c1, l1);
    rgb_to_lab(c2, l2);
    if (space == CS_LAB) {
        for (int i = 0; i < 3; i++) l[i] = (1.0 - s) * l1[i] + s * l2[i];
        lab_to_rgb(l, out);
        return;
    }
    double m1[3], m2[3], m[3];
    lab_to_msh(l1, m1);
    lab_to_msh(l2, m2);
    if (m1[1] > 0.05 && m2[1] > 0.05 && fabs(angle_diff_signed(m1[2], m2[2])) > 0.33 * PV_PI) {
        double mid = m1[0] > m2[0] ? m1[0] : m2[0];
        if (mid < 88.0) mid = 88.0;
        if (s < 0.5) {
            m2[0] = mid, m2[1] = 0.0, m2[2] = 0.0;
            s = 2.0 * s;
        } else {
            m1[0] = mid, m1[1] = 0.0, m1[2] = 0.0;
            s = 2.0 * s - 1.0;
        }
    }
    if (m1[1] < 0.05 && m2[1] > 0.05) m1[2] = adjust_hue(m2, m1[0]);
    else if (m2[1] < 0.05 && m1[1] > 0.05) m2[2] = adjust_hue(m1, m2[0]);
    for (int i = 0; i < 2; i++) m[i] = (1.0 - s) * m1[i] + s * m2[i];
    /* PV4a: VTK's h1 + s * diff(h2, h1); where |h2 - h1| <= pi that is the same hue as the
     * (1 - s) h1 + s h2 cvr always used, kept bit for bit so those maps render as before */
    double dh = m2[2] - m1[2];
    m[2] = fabs(dh) <= PV_PI ? (1.0 - s) * m1[2] + s * m2[2] : m1[2] + s * angle_diff_signed(m2[2], m1[2]);
    msh_to_lab(m, l);
    lab_to_rgb(l, out);
}

/* ---- opacity (PV5) ---- */

#define PV_OPACITY_MAX (1.0 - 1.0 / 1048576.0)

double cvr__pv_tau_of_opacity(double o)
{
    if (!(o > 0.0)) return 0.0;
    if (o > PV_OPACITY_MAX) o = PV_OPACITY_MAX;
    return -log1p(-o);
}

double cvr__pv_opacity_of_tau(double tau)
{
    if (!(tau > 0.0)) return 0.0;
    double o = -expm1(-tau);
    return o > PV_OPACITY_MAX ? PV_OPACITY_MAX : o;
}

/* vtkPiecewiseFunction between (y1, midpoint, sharpness of the left node) and y2 at fraction x. */
static double pv_opacity(double x, double y1, double y2, double mid, double sharp)
{
    x = x < mid ? 0.5 * x / mid : 0.5 + 0.5 * (x - mid) / (1.0 - mid);
    if (sharp > 0.99) return x < 0.5 ? y1 : y2;
    if (sharp < 0.01) return (1.0 - x) * y1 + x * y2;
    if (x < 0.5) x = 0.5 * pow(x * 2.0, 1.0 + 10.0 * sharp);
    else if (x > 0.5) x = 1.0 - 0.5 * pow((1.0 - x) * 2.0, 1.0 + 10.0 * sharp);
    double ss = x * x, sss = ss * x;
    double h1 = 2.0 * sss - 3.0 * ss + 1.0, h2 = -2.0 * sss + 3.0 * ss, h3 = sss - 2.0 * ss + x, h4 = sss - ss;
    double t = (1.0 - sharp) * (y2 - y1);
    double v = h1 * y1 + h2 * y2 + h3 * t + h4 * t;
    double lo = y1 < y2 ? y1 : y2, hi = y1 < y2 ? y2 : y1;
    return v < lo ? lo : (v > hi ? hi : v);
}

/* ---- node lists: x and 3 values (rgb) or 1 value (tau) ---- */

typedef struct node {
    double x, v[3];
} node;

typedef struct nodes {
    node *p;
    size_t n, cap;
} nodes;

/* A position a fraction t from a to b, and the fraction of x between a < b, finite where the
 * difference of two huge positions overflows (as transfer.c's T2b, T5b). */
static double lerp_pos(double a, double b, double t)
{
    double d = b - a;
    return isfinite(d) ? a + t * d : a * (1.0 - t) + b * t;
}

static double frac_of(double x, double a, double b)
{
    double t = (x - a) / (b - a);
    if (!isfinite(t)) t = (x / 2 - a / 2) / (b / 2 - a / 2);
    return t > 0.0 ? (t < 1.0 ? t : 1.0) : 0.0;
}

static int push(nodes *l, double x, const double *v, int nv)
{
    if (l->n == l->cap) {
        size_t cap = l->cap ? 2 * l->cap : 64;
        if (cap > PV_MAX_POINTS) return -1;
        node *q = realloc(l->p, cap * sizeof *q);
        if (!q) return -2;
        l->p = q;
        l->cap = cap;
    }
    node *d = &l->p[l->n++];
    d->x = x;
    d->v[0] = d->v[1] = d->v[2] = 0.0;
    for (int i = 0; i < nv; i++) d->v[i] = v[i];
    return 0;
}

/* The first index whose x is >= x (lower = 1) or > x (lower = 0), by bisection: n if none. */
static size_t bound(const node *p, size_t n, double x, int lower)
{
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (lower ? p[mid].x < x : p[mid].x <= x) lo = mid + 1;
        else hi = mid;
    }
    return lo;
}

/* The value just below x (left = 1) or at and above x (left = 0), clamped outside (PV6). */
static void eval_nodes(const nodes *l, double x, int left, double *v, int nv)
{
    const node *p = l->p;
    size_t n = l->n;
    const node *q = NULL;
    if (left) {
        size_t k = bound(p, n, x, 1); /* the first node at or after x */
        if (k == n) q = &p[n - 1];
        else if (k == 0 || p[k].x == x) q = &p[k]; /* a node at x: its own value, not a rounded lerp */
        else {
            double t = frac_of(x, p[k - 1].x, p[k].x);
            for (int i = 0; i < nv; i++) v[i] = p[k - 1].v[i] + t * (p[k].v[i] - p[k - 1].v[i]);
            return;
        }
    } else {
        size_t k = bound(p, n, x, 0); /* one past the last node at or before x */
        if (k == 0) q = &p[0];
        else if (k == n) q = &p[n - 1];
        else {
            k--;
            double t = frac_of(x, p[k].x, p[k + 1].x);
            for (int i = 0; i < nv; i++) v[i] = p[k].v[i] + t * (p[k + 1].v[i] - p[k].v[i]);
            return;
        }
    }
    for (int i = 0; i < nv; i++) v[i] = q->v[i];
}

/* ---- JSON helpers ---- */

typedef struct pv_src {
    cvr_ctx *ctx;
    const char *file, *preset;
} pv_src;

/* An array of finite numbers: its values (malloc'd) and count, or an error. */
static cvr_status get_numbers(const pv_src *s, const cJSON *arr, const char *key, double **out, size_t *n)
{
    *out = NULL;
    *n = 0;
    if (!cJSON_IsArray(arr))
        return cvr__error(s->ctx, CVR_ERR_PARSE, "%s: preset '%s': %s is not a list of numbers", s->file, s->preset, key);
    size_t cnt = (size_t)cJSON_GetArraySize(arr);
    if (cnt > PV_MAX_POINTS * 4)
        return cvr__error(s->ctx, CVR_ERR_PARSE, "%s: preset '%s': %s has %zu numbers, too many", s->file, s->preset, key, cnt);
    double *v = malloc((cnt ? cnt : 1) * sizeof *v);
    if (!v) return cvr__error(s->ctx, CVR_ERR_NOMEM, "%s: out of memory", s->file);
    size_t i = 0;
    const cJSON *e;
    cJSON_ArrayForEach(e, arr)
    {
        if (!cJSON_IsNumber(e) || !isfinite(e->valuedouble)) {
            free(v);
            return cvr__error(s->ctx, CVR_ERR_PARSE, "%s: preset '%s': %s[%zu] is not a finite number", s->file, s->preset,
                              key, i);
        }
        v[i++] = e->valuedouble;
    }
    *out = v;
    *n = i;
    return CVR_OK;
}

/* PV2: stable sort of quadruples by x (insertion into a copy: lists are short, and a merge sort
 * of the index keeps it O(n log n) for long ones). */
static void sort_quads(double *v, size_t nq, double *tmp)
{
    for (size_t w = 1; w < nq; w *= 2) {
        for (size_t lo = 0; lo < nq; lo += 2 * w) {
            size_t mid = lo + w < nq ? lo + w : nq, hi = lo + 2 * w < nq ? lo + 2 * w : nq;
            size_t a = lo, b = mid, o = lo;
            while (a < mid && b < hi) {
                size_t src = (v[4 * b] < v[4 * a]) ? b++ : a++;
                memcpy(&tmp[4 * o++], &v[4 * src], 4 * sizeof *v);
            }
            while (a < mid) memcpy(&tmp[4 * o++], &v[4 * a++], 4 * sizeof *v);
            while (b < hi) memcpy(&tmp[4 * o++], &v[4 * b++], 4 * sizeof *v);
        }
        memcpy(v, tmp, 4 * nq * sizeof *v);
    }
}

static cvr_status nomem_or_many(const pv_src *s, int r)
{
    if (r == -2) return cvr__error(s->ctx, CVR_ERR_NOMEM, "%s: out of memory", s->file);
    return cvr__error(s->ctx, CVR_ERR_PARSE, "%s: preset '%s': more than %zu points after conversion", s->file, s->preset,
                      PV_MAX_POINTS);
}

/* PV4: the colour nodes of sorted quadruples q (x r g b), positions mapped by (x - x0) * scale. */
static cvr_status colour_nodes(const pv_src *s, int space, const double *q, size_t nq, double x0, double scale,
                               nodes *out)
{
    for (size_t k = 0; k < nq; k++) {
        const double *a = &q[4 * k];
        double xa = (a[0] - x0) * scale;
        int r = push(out, xa, a + 1, 3);
        if (r) return nomem_or_many(s, r);
        if (k + 1 == nq || space == CS_RGB) continue;
        const double *b = &q[4 * (k + 1)];
        double xb = (b[0] - x0) * scale;
        if (space == CS_STEP) { /* PV4b: b's colour from just above a to b */
            r = push(out, xa, b + 1, 3);
            if (r) return nomem_or_many(s, r);
            continue;
        }
        if (!(xb > xa)) continue; /* a step */
        size_t n = space == CS_DIVERGING ? 2 : 1;
        for (; n < PV_MAX_PIECES; n *= 2) {
            double worst = 0.0;
            for (size_t j = 0; j < n && worst <= PV_TOL; j++) {
                double ca[3], cb[3];
                pv_colour(space, (double)j / (double)n, a + 1, b + 1, ca);
                pv_colour(space, (double)(j + 1) / (double)n, a + 1, b + 1, cb);
                for (int c = 1; c <= PV_CHECKS; c++) {
                    double u = (double)c / (PV_CHECKS + 1), exact[3];
                    pv_colour(space, ((double)j + u) / (double)n, a + 1, b + 1, exact);
                    for (int i = 0; i < 3; i++) {
                        double e = fabs(ca[i] + u * (cb[i] - ca[i]) - exact[i]);
                        if (e > worst) worst = e;
                    }
                }
            }
            if (worst <= PV_TOL) break;
        }
        for (size_t j = 1; j < n; j++) {
            double t = (double)j / (double)n, c[3];
            pv_colour(space, t, a + 1, b + 1, c);
            r = push(out, lerp_pos(xa, xb, t), c, 3);
            if (r) return nomem_or_many(s, r);
        }
        /* the segment's end is pushed as the next node; ParaView's colour there is b's own,
         * except where VTK's hue difference (PV4a) leaves the Diverging path short of b's hue:
         * then the segment ends at VTK's colour for s = 1 and steps to b's own colour at b (VTK
         * draws that colour at b itself, b's own just above it). Only where the two differ by more
         * than the tolerance: an unsaturated end's spun hue leaves VTK up to ~1e-4 off b's colour
         * there too ("Cool to Warm"'s grey midpoint), which cvr always drew as b's own. */
        if (space == CS_DIVERGING) {
            double end[3];
            pv_colour(space, 1.0, a + 1, b + 1, end);
            if (fabs(end[0] - b[1]) > PV_TOL || fabs(end[1] - b[2]) > PV_TOL || fabs(end[2] - b[3]) > PV_TOL) {
                r = push(out, xb, end, 3);
                if (r) return nomem_or_many(s, r);
            }
        }
    }
    return CVR_OK;
}

/* The largest gap, at the check points, between 1 - exp(-tau) with tau linear from ta to tb and
 * ParaView's opacity linear from 1 - exp(-ta) to 1 - exp(-tb) (PV5; tf_paraview_write.c cuts
 * exported segments until it is within half the reader's tolerance, so a preset cvr wrote reads
 * back without new points). */
double cvr__pv_opacity_gap(double ta, double tb)
{
    double oa = cvr__pv_opacity_of_tau(ta), ob = cvr__pv_opacity_of_tau(tb), worst = 0.0;
    for (int c = 1; c <= PV_CHECKS; c++) {
        double u = (double)c / (PV_CHECKS + 1);
        double e = fabs(cvr__pv_opacity_of_tau(ta + u * (tb - ta)) - ((1.0 - u) * oa + u * ob));
        if (e > worst) worst = e;
    }
    return worst;
}

/* PV5 for one smooth part of a Points segment: fractions [f0, f1] of the segment from node a to
 * b (the whole segment when it is linear, else one side of its midpoint). */
static cvr_status opacity_part(const pv_src *s, const double *a, const double *b, double xa, double xb, double f0,
                               double f1, nodes *out)
{
    size_t n = 1;
    for (; n < PV_MAX_PIECES; n *= 2) {
        double worst = 0.0;
        for (size_t j = 0; j < n && worst <= PV_TOL; j++) {
            double g0 = f0 + (f1 - f0) * (double)j / (double)n, g1 = f0 + (f1 - f0) * (double)(j + 1) / (double)n;
            double ta = cvr__pv_tau_of_opacity(pv_opacity(g0, a[1], b[1], a[2], a[3]));
            double tb = cvr__pv_tau_of_opacity(pv_opacity(g1, a[1], b[1], a[2], a[3]));
            for (int c = 1; c <= PV_CHECKS; c++) {
                double u = (double)c / (PV_CHECKS + 1);
                double exact = pv_opacity(g0 + u * (g1 - g0), a[1], b[1], a[2], a[3]);
                double e = fabs(cvr__pv_opacity_of_tau(ta + u * (tb - ta)) - exact);
                if (e > worst) worst = e;
            }
        }
        if (worst <= PV_TOL) break;
    }
    for (size_t j = 1; j < n; j++) {
        double g = f0 + (f1 - f0) * (double)j / (double)n;
        double tau = cvr__pv_tau_of_opacity(pv_opacity(g, a[1], b[1], a[2], a[3]));
        int r = push(out, lerp_pos(xa, xb, g), &tau, 1);
        if (r) return nomem_or_many(s, r);
    }
    return CVR_OK;
}

static cvr_status opacity_nodes(const pv_src *s, const double *q, size_t nq, double x0, double scale, nodes *out)
{
    for (size_t k = 0; k < nq; k++) {
        const double *a = &q[4 * k];
        double xa = (a[0] - x0) * scale;
        double tau = cvr__pv_tau_of_opacity(a[1]);
        int r = push(out, xa, &tau, 1);
        if (r) return nomem_or_many(s, r);
        if (k + 1 == nq) continue;
        const double *b = &q[4 * (k + 1)];
        double xb = (b[0] - x0) * scale;
        if (!(xb > xa)) continue; /* a step */
        double mid = a[2], sharp = a[3];
        cvr_status st;
        if (sharp < 0.01 && mid == 0.5) { /* linear: the usual case */
            st = opacity_part(s, a, b, xa, xb, 0.0, 1.0, out);
            if (st) return st;
            continue;
        }
        double xm = lerp_pos(xa, xb, mid);
        if (sharp > 0.99) { /* ParaView's step at the midpoint: constant on both sides */
            double lo = cvr__pv_tau_of_opacity(a[1]), hi = cvr__pv_tau_of_opacity(b[1]);
            r = push(out, xm, &lo, 1);
            if (!r) r = push(out, xm, &hi, 1);
            if (r) return nomem_or_many(s, r);
            continue;
        }
        st = opacity_part(s, a, b, xa, xb, 0.0, mid, out);
        if (st) return st;
        double tm = cvr__pv_tau_of_opacity(pv_opacity(mid, a[1], b[1], mid, sharp));
        r = push(out, xm, &tm, 1);
        if (r) return nomem_or_many(s, r);
        st = opacity_part(s, a, b, xa, xb, mid, 1.0, out);
        if (st) return st;
    }
    return CVR_OK;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static cvr_status colour_space_of(const pv_src *s, const cJSON *obj, int *space)
{
    const cJSON *cs = cJSON_GetObjectItemCaseSensitive(obj, "ColorSpace");
    *space = CS_RGB;
    if (!cs) return CVR_OK;
    if (!cJSON_IsString(cs))
        return cvr__error(s->ctx, CVR_ERR_PARSE, "%s: preset '%s': ColorSpace is not a string", s->file, s->preset);
    const char *v = cs->valuestring;
    if (!strcmp(v, "RGB")) *space = CS_RGB;
    else if (!strcmp(v, "Lab")) *space = CS_LAB;
    else if (!strcmp(v, "Diverging")) *space = CS_DIVERGING;
    else if (!strcmp(v, "Step")) *space = CS_STEP;
    else if (!strcmp(v, "HSV")) *space = CS_HSV;
    else if (!strcmp(v, "Lab/CIEDE2000"))
        return cvr__error(s->ctx, CVR_ERR_UNSUPPORTED,
                          "%s: preset '%s': ColorSpace 'Lab/CIEDE2000' is not supported: VTK draws each segment along "
                          "the shortest path it searches through a grid of the RGB cube by CIEDE2000 colour distance "
                          "(vtkCIEDE2000), which cvr does not reproduce; re-export it from ParaView as Lab or RGB",
                          s->file, s->preset);
    else
        return cvr__error(s->ctx, CVR_ERR_UNSUPPORTED,
                          "%s: preset '%.80s': ColorSpace '%.40s' is not one of ParaView's (RGB, HSV, Lab, Diverging, "
                          "Step, Lab/CIEDE2000); re-export it from ParaView in one of those",
                          s->file, s->preset, v);
    if (*space == CS_HSV) { /* PV4c: ParaView's lookup tables have HSVWrap off unless the preset sets it */
        const cJSON *w = cJSON_GetObjectItemCaseSensitive(obj, "HSVWrap");
        if (w && !cJSON_IsBool(w) && !(cJSON_IsNumber(w) && (w->valuedouble == 0.0 || w->valuedouble == 1.0)))
            return cvr__error(s->ctx, CVR_ERR_PARSE, "%s: preset '%s': HSVWrap must be 0, 1, true or false", s->file,
                              s->preset);
        if (w && (cJSON_IsTrue(w) || (cJSON_IsNumber(w) && w->valuedouble == 1.0))) *space = CS_HSV_WRAP;
    }
    return CVR_OK;
}

/* PV11: a categorical preset (IndexedColors with Annotations) as quadruples x r g b, sorted,
 * absolute: annotated value k (the k-th value of Annotations' value, label pairs) takes
 * IndexedColors' colour k modulo their count, as vtkColorTransferFunction's indexed lookup;
 * between two annotated values the nearer one's colour (a step at the midpoint, the upper
 * colour at it), outside them the nearest's. VTK draws a value that is not annotated in the
 * NanColor; cvr, interpolating scalars inside cells, draws each region in the category it is
 * nearest to instead. */
static cvr_status indexed_points(const pv_src *s, const cJSON *obj, double **out, size_t *nout)
{
    *out = NULL;
    *nout = 0;
    const cJSON *ann = cJSON_GetObjectItemCaseSensitive(obj, "Annotations");
    if (!ann)
        return cvr__error(s->ctx, CVR_ERR_UNSUPPORTED,
                          "%s: preset '%s': a categorical colour map (IndexedColors) without Annotations: ParaView "
                          "colours only the values annotated in the colour map editor (from the data), so the preset "
                          "names no values for cvr to colour; add Annotations (value, label pairs) to the preset",
                          s->file, s->preset);
    double *col = NULL;
    size_t ncol = 0;
    cvr_status st = get_numbers(s, cJSON_GetObjectItemCaseSensitive(obj, "IndexedColors"), "IndexedColors", &col, &ncol);
    if (st) return st;
    if (ncol == 0 || ncol % 3) {
        free(col);
        return cvr__error(s->ctx, CVR_ERR_PARSE,
                          "%s: preset '%s': IndexedColors has %zu numbers, not a positive multiple of 3 (r, g, b per "
                          "colour)",
                          s->file, s->preset, ncol);
    }
    if (!cJSON_IsArray(ann) || cJSON_GetArraySize(ann) == 0 || cJSON_GetArraySize(ann) % 2) {
        free(col);
        return cvr__error(s->ctx, CVR_ERR_PARSE, "%s: preset '%s': Annotations is not a list of value, label pairs",
                          s->file, s->preset);
    }
    size_t m = (size_t)cJSON_GetArraySize(ann) / 2;
    double *v = malloc(m * 4 * sizeof *v), *tmp = malloc(m * 12 * sizeof *tmp); /* tmp: 3 m - 2 quadruples */
    if (!v || !tmp) {
        free(col);
        free(v);
        free(tmp);
        return cvr__error(s->ctx, CVR_ERR_NOMEM, "%s: out of memory", s->file);
    }
    size_t k = 0;
    for (const cJSON *e = ann->child; e && !st; e = e->next ? e->next->next : NULL, k++) {
        if (!cJSON_IsNumber(e) || !isfinite(e->valuedouble)) {
            st = cvr__error(s->ctx, CVR_ERR_UNSUPPORTED,
                            "%s: preset '%s': annotated value %zu is not a finite number (cvr colours numeric scalars)",
                            s->file, s->preset, k);
            break;
        }
        const double *c = &col[3 * (k % (ncol / 3))];
        for (int i = 0; i < 3 && !st; i++)
            if (!(c[i] >= 0.0 && c[i] <= 1.0))
                st = cvr__error(s->ctx, CVR_ERR_PARSE, "%s: preset '%s': IndexedColors colour %zu: %.17g not in [0, 1]",
                                s->file, s->preset, k % (ncol / 3), c[i]);
        double q[4] = {e->valuedouble, c[0], c[1], c[2]};
        memcpy(&v[4 * k], q, sizeof q);
    }
    free(col);
    if (!st) sort_quads(v, m, tmp);
    for (size_t i = 1; !st && i < m; i++)
        if (v[4 * i] == v[4 * (i - 1)])
            st = cvr__error(s->ctx, CVR_ERR_PARSE, "%s: preset '%s': the value %.17g is annotated twice", s->file,
                            s->preset, v[4 * i]);
    if (st) {
        free(v);
        free(tmp);
        return st;
    }
    /* each value, then the steps at the midpoints: v0, mid01 (c0), mid01 (c1), v1, ... */
    size_t n = 0;
    for (size_t i = 0; i < m; i++) {
        if (i > 0) {
            double mid = lerp_pos(v[4 * (i - 1)], v[4 * i], 0.5);
            double lo[4] = {mid, v[4 * (i - 1) + 1], v[4 * (i - 1) + 2], v[4 * (i - 1) + 3]};
            double hi[4] = {mid, v[4 * i + 1], v[4 * i + 2], v[4 * i + 3]};
            memcpy(&tmp[4 * n++], lo, sizeof lo);
            memcpy(&tmp[4 * n++], hi, sizeof hi);
        }
        memcpy(&tmp[4 * n++], &v[4 * i], 4 * sizeof *v);
    }
    free(v);
    *out = tmp;
    *nout = 4 * n;
    return CVR_OK;
}

/* One preset object to points. */
static cvr_status read_preset(const pv_src *s, const cJSON *obj, cvr__tf_preset *out)
{
    int space;
    cvr_status st = colour_space_of(s, obj, &space);
    if (st) return st;
    const cJSON *rgbp = cJSON_GetObjectItemCaseSensitive(obj, "RGBPoints");
    int indexed = !rgbp && cJSON_GetObjectItemCaseSensitive(obj, "IndexedColors");
    if (!rgbp && !indexed) return cvr__error(s->ctx, CVR_ERR_PARSE, "%s: preset '%s': no RGBPoints", s->file, s->preset);
    const cJSON *sp = cJSON_GetObjectItemCaseSensitive(obj, "cvrSpace");
    int absolute = 0;
    if (sp) {
        if (cJSON_IsString(sp) && !strcmp(sp->valuestring, "absolute")) absolute = 1;
        else if (!(cJSON_IsString(sp) && !strcmp(sp->valuestring, "normalized")))
            return cvr__error(s->ctx, CVR_ERR_PARSE, "%s: preset '%s': cvrSpace must be \"normalized\" or \"absolute\"",
                              s->file, s->preset);
    }
    /* NanColor (PV2) */
    const cJSON *nan = cJSON_GetObjectItemCaseSensitive(obj, "NanColor");
    out->has_nan = 0;
    if (nan) {
        double *v;
        size_t n;
        st = get_numbers(s, nan, "NanColor", &v, &n);
        if (st) return st;
        int ok = n == 3 || n == 4;
        for (size_t i = 0; ok && i < 3; i++) ok = v[i] >= 0.0 && v[i] <= 1.0;
        if (ok) {
            out->has_nan = 1;
            memcpy(out->nan_rgb, v, sizeof out->nan_rgb);
        }
        free(v);
        if (!ok)
            return cvr__error(s->ctx, CVR_ERR_PARSE, "%s: preset '%s': NanColor must be 3 numbers in [0, 1] (r, g, b)",
                              s->file, s->preset);
    }
    double *c = NULL, *o = NULL, *tmp = NULL;
    size_t nc = 0, no = 0;
    nodes cn = {NULL, 0, 0}, on = {NULL, 0, 0};
    double *xs = NULL;
    cvr_tf_point *pts = NULL;
    if (indexed) { /* PV11 */
        st = indexed_points(s, obj, &c, &nc);
        space = CS_RGB;
        absolute = 1;
    } else {
        st = get_numbers(s, rgbp, "RGBPoints", &c, &nc);
    }
    if (!st && (nc == 0 || nc % 4))
        st = cvr__error(s->ctx, CVR_ERR_PARSE,
                        "%s: preset '%s': RGBPoints has %zu numbers, not a positive multiple of 4 (x, r, g, b per point)",
                        s->file, s->preset, nc);
    for (size_t k = 0; !st && k < nc / 4; k++)
        for (int i = 1; i < 4 && !st; i++)
            if (!(c[4 * k + i] >= 0.0 && c[4 * k + i] <= 1.0))
                st = cvr__error(s->ctx, CVR_ERR_PARSE, "%s: preset '%s': RGBPoints point %zu: colour %.17g not in [0, 1]",
                                s->file, s->preset, k, c[4 * k + i]);
    const cJSON *op = cJSON_GetObjectItemCaseSensitive(obj, "Points");
    if (!st && op) {
        st = get_numbers(s, op, "Points", &o, &no);
        if (!st && (no == 0 || no % 4))
            st = cvr__error(s->ctx, CVR_ERR_PARSE,
                            "%s: preset '%s': Points has %zu numbers, not a positive multiple of 4 (x, opacity, midpoint, "
                            "sharpness per point)",
                            s->file, s->preset, no);
        for (size_t k = 0; !st && k < no / 4; k++) {
            const double *p = &o[4 * k];
            if (!(p[1] >= 0.0 && p[1] <= 1.0))
                st = cvr__error(s->ctx, CVR_ERR_PARSE, "%s: preset '%s': Points point %zu: opacity %.17g not in [0, 1]",
                                s->file, s->preset, k, p[1]);
            else if (!(p[2] > 0.0 && p[2] < 1.0) || !(p[3] >= 0.0 && p[3] <= 1.0))
                st = cvr__error(s->ctx, CVR_ERR_PARSE,
                                "%s: preset '%s': Points point %zu: midpoint %.17g must be in (0, 1) and sharpness %.17g "
                                "in [0, 1]",
                                s->file, s->preset, k, p[2], p[3]);
        }
    }
    size_t most = nc > no ? nc : no;
    if (!st && !(tmp = malloc((most ? most : 1) * sizeof *tmp))) st = cvr__error(s->ctx, CVR_ERR_NOMEM, "%s: out of memory", s->file);
    if (!st) {
        sort_quads(c, nc / 4, tmp);
        if (o) sort_quads(o, no / 4, tmp);
    }
    /* PV3: each list from its own range onto [0, 1], or as given */
    if (!st) {
        double x0 = 0.0, scale = 1.0;
        if (!absolute) {
            x0 = c[0];
            double w = c[nc - 4] - c[0];
            scale = w > 0.0 && isfinite(w) ? 1.0 / w : 0.0;
            if (!isfinite(w)) st = cvr__error(s->ctx, CVR_ERR_PARSE, "%s: preset '%s': RGBPoints range too wide", s->file, s->preset);
        }
        if (!st) st = colour_nodes(s, space, c, nc / 4, x0, scale, &cn);
        if (!st && o) {
            if (!absolute) {
                x0 = o[0];
                double w = o[no - 4] - o[0];
                scale = w > 0.0 && isfinite(w) ? 1.0 / w : 0.0;
                if (!isfinite(w)) st = cvr__error(s->ctx, CVR_ERR_PARSE, "%s: preset '%s': Points range too wide", s->file, s->preset);
            }
            if (!st) st = opacity_nodes(s, o, no / 4, x0, scale, &on);
        } else if (!st) {
            /* PV5: cvr's default ramp over the colour range */
            double z = 0.0, one = 1.0;
            int r = push(&on, cn.p[0].x, &z, 1);
            if (!r) r = push(&on, cn.p[cn.n - 1].x, &one, 1);
            if (r) st = nomem_or_many(s, r);
        }
    }
    /* PV6: merge at the union of positions */
    size_t nx = 0, np = 0;
    if (!st) {
        xs = malloc((cn.n + on.n) * sizeof *xs);
        pts = xs ? malloc(2 * (cn.n + on.n) * sizeof *pts) : NULL;
        if (!pts) st = cvr__error(s->ctx, CVR_ERR_NOMEM, "%s: out of memory", s->file);
    }
    if (!st) {
        for (size_t i = 0; i < cn.n; i++) xs[nx++] = cn.p[i].x;
        for (size_t i = 0; i < on.n; i++) xs[nx++] = on.p[i].x;
        qsort(xs, nx, sizeof *xs, cmp_double);
        size_t u = 0;
        for (size_t i = 0; i < nx; i++)
            if (u == 0 || xs[i] != xs[u - 1]) xs[u++] = xs[i];
        nx = u;
        for (size_t i = 0; i < nx; i++) {
            double cl[3], cr[3], tl, tr;
            eval_nodes(&cn, xs[i], 1, cl, 3);
            eval_nodes(&cn, xs[i], 0, cr, 3);
            eval_nodes(&on, xs[i], 1, &tl, 1);
            eval_nodes(&on, xs[i], 0, &tr, 1);
            int step = cl[0] != cr[0] || cl[1] != cr[1] || cl[2] != cr[2] || tl != tr; /* -0 == 0 */
            if (step) {
                cvr_tf_point p = {xs[i], cl[0], cl[1], cl[2], tl};
                pts[np++] = p;
            }
            cvr_tf_point p = {xs[i], cr[0], cr[1], cr[2], tr};
            pts[np++] = p;
        }
    }
    free(c);
    free(o);
    free(tmp);
    free(cn.p);
    free(on.p);
    free(xs);
    if (st) {
        free(pts);
        return st;
    }
    out->pts = pts;
    out->n = np;
    out->normalized = !absolute;
    return CVR_OK;
}

int cvr__tf_is_preset(const char *path, const char *text, size_t len)
{
    if (path) {
        size_t n = strlen(path);
        if (n >= 5 && !strcmp(path + n - 5, ".json")) return 1;
    }
    for (size_t i = 0; i < len; i++) {
        char ch = text[i];
        if (ch == ' ' || ch == '\t' || ch == '\r' || ch == '\n') continue;
        return ch == '[' || ch == '{';
    }
    return 0;
}

/* PV9: trailing commas to spaces, in a copy (malloc'd, NUL-terminated). */
static char *strip_trailing_commas(const char *text, size_t len)
{
    char *t = malloc(len + 1);
    if (!t) return NULL;
    memcpy(t, text, len);
    t[len] = '\0';
    int in_str = 0;
    char prev = 0; /* the previous non-blank byte outside strings ('"' after a string) */
    for (size_t i = 0; i < len; i++) {
        char c = t[i];
        if (in_str) {
            if (c == '\\') i++;
            else if (c == '"') in_str = 0, prev = '"';
            continue;
        }
        if (c == '"') {
            in_str = 1;
            continue;
        }
        if (c == ' ' || c == '\t' || c == '\r' || c == '\n') continue;
        if (c == ',' && prev && prev != '[' && prev != '{' && prev != ',' && prev != ':') {
            size_t j = i + 1;
            while (j < len && (t[j] == ' ' || t[j] == '\t' || t[j] == '\r' || t[j] == '\n')) j++;
            if (j < len && (t[j] == ']' || t[j] == '}')) {
                t[i] = ' ';
                continue;
            }
        }
        prev = c;
    }
    return t;
}

/* The text parsed by cJSON (PV7-PV9) into *root; trailing non-blank bytes are an error. */
static cvr_status parse_root(cvr_ctx *ctx, const char *text, size_t len, const char *file, cJSON **root)
{
    *root = NULL;
    cvr_status st = cvr__limit(ctx, CVR__LIM_FILE_BYTES, (uint64_t)len, file);
    if (st) return st;
    if (memchr(text, '\0', len)) return cvr__error(ctx, CVR_ERR_PARSE, "%s: contains a NUL byte, not JSON", file);
    char *t = strip_trailing_commas(text, len);
    if (!t) return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", file);
    const char *end = NULL;
    static pthread_mutex_t cjson_lock = PTHREAD_MUTEX_INITIALIZER; /* PV8 */
    pthread_mutex_lock(&cjson_lock);
    cJSON *r = cJSON_ParseWithLengthOpts(t, len, &end, 0);
    pthread_mutex_unlock(&cjson_lock);
    if (!r) {
        size_t off = end && end >= t && end <= t + len ? (size_t)(end - t) : 0, line = 1;
        for (size_t i = 0; i < off; i++) line += text[i] == '\n';
        free(t);
        return cvr__error(ctx, CVR_ERR_PARSE, "%s: byte %zu (line %zu): not valid JSON", file, off, line);
    }
    /* trailing non-blank bytes after the value are an error too */
    for (const char *p = end; p && p < t + len && !st; p++)
        if (*p != ' ' && *p != '\t' && *p != '\r' && *p != '\n') {
            size_t off = (size_t)(p - t), line = 1;
            for (size_t i = 0; i < off; i++) line += text[i] == '\n';
            st = cvr__error(ctx, CVR_ERR_PARSE, "%s: byte %zu (line %zu): text after the JSON value", file, off, line);
        }
    free(t);
    if (st) {
        cJSON_Delete(r);
        return st;
    }
    *root = r;
    return CVR_OK;
}

/* PV10: "NAME#K" (K >= 2) splits into NAME and K; else K = 0. */
static int name_and_rank(const char *preset, char *base, size_t cap)
{
    const char *h = strrchr(preset, '#');
    snprintf(base, cap, "%s", preset);
    if (!h || !h[1] || h == preset) return 0;
    int k = 0;
    for (const char *q = h + 1; *q; q++) {
        if (*q < '0' || *q > '9' || k > 100000) return 0;
        k = 10 * k + (*q - '0');
    }
    if (k < 2) return 0;
    size_t n = (size_t)(h - preset);
    if (n < cap) base[n] = '\0';
    return k;
}

cvr_status cvr__tf_paraview_parse(cvr_ctx *ctx, const char *text, size_t len, const char *file, const char *preset,
                                  cvr__tf_preset *out)
{
    memset(out, 0, sizeof *out);
    if (!file) file = "preset";
    cJSON *root = NULL;
    cvr_status st = parse_root(ctx, text, len, file, &root);
    if (st) return st;
    const cJSON *list = root, *one = NULL;
    int count = 0;
    if (!st && cJSON_IsObject(root)) {
        one = root;
        count = 1;
    } else if (!st && !cJSON_IsArray(root)) {
        st = cvr__error(ctx, CVR_ERR_PARSE, "%s: not a ParaView colour-map preset (a list of objects with Name, RGBPoints)",
                        file);
    }
    char base[256];
    int rank = preset ? name_and_rank(preset, base, sizeof base) : 0, seen = 0;
    const cJSON *ranked = NULL;
    if (!st && !one) {
        const cJSON *e;
        int idx = 0;
        cJSON_ArrayForEach(e, list)
        {
            if (!cJSON_IsObject(e)) {
                st = cvr__error(ctx, CVR_ERR_PARSE, "%s: entry %d of the list is not a preset object", file, idx);
                break;
            }
            idx++;
            const cJSON *nm = cJSON_GetObjectItemCaseSensitive(e, "Name");
            if (preset) {
                if (cJSON_IsString(nm) && !strcmp(nm->valuestring, preset) && !one) one = e;
                if (rank && cJSON_IsString(nm) && !strcmp(nm->valuestring, base) && ++seen == rank) ranked = e;
            } else if (!one) {
                one = e;
            }
        }
        count = idx;
        if (!one && ranked) one = ranked; /* PV10 */
        if (!st && count == 0) st = cvr__error(ctx, CVR_ERR_PARSE, "%s: an empty list, no preset", file);
    }
    if (!st && preset && !one) {
        char names[256];
        size_t w = 0;
        const cJSON *e;
        names[0] = '\0';
        cJSON_ArrayForEach(e, list)
        {
            const cJSON *nm = cJSON_GetObjectItemCaseSensitive(e, "Name");
            if (!cJSON_IsString(nm) || w >= sizeof names - 8) continue;
            int k = snprintf(names + w, sizeof names - w, "%s'%.60s'", w ? ", " : "", nm->valuestring);
            w = k < 0 ? w : (w + (size_t)k < sizeof names ? w + (size_t)k : sizeof names - 1);
        }
        st = cvr__error(ctx, CVR_ERR_ARG, "%s: no preset named '%.100s' (%d in the file: %s); cvr tf list FILE lists them all",
                        file, preset, count, names);
    }
    if (!st && !preset && count > 1) {
        st = cvr__error(ctx, CVR_ERR_ARG, "%s: %d presets in the file; pick one by name (--preset NAME, cvr_tf_load_preset)",
                        file, count);
    }
    if (!st) {
        const cJSON *nm = cJSON_GetObjectItemCaseSensitive(one, "Name");
        char pname[128];
        snprintf(pname, sizeof pname, "%.100s", cJSON_IsString(nm) ? nm->valuestring : "(no Name)");
        if (one == ranked && preset) snprintf(pname, sizeof pname, "%.100s", preset);
        pv_src s = {ctx, file, pname};
        if (nm && !cJSON_IsString(nm)) st = cvr__error(ctx, CVR_ERR_PARSE, "%s: a preset's Name is not a string", file);
        else st = read_preset(&s, one, out);
    }
    cJSON_Delete(root);
    return st;
}

/* PV10: one line per preset, "NAME<TAB>COLORSPACE<TAB>read" or "...<TAB>refused: REASON". */
cvr_status cvr__tf_paraview_list(cvr_ctx *ctx, const char *text, size_t len, const char *file, char **out)
{
    *out = NULL;
    if (!file) file = "preset";
    cJSON *root = NULL;
    cvr_status st = parse_root(ctx, text, len, file, &root);
    if (st) return st;
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    if (!buf) {
        cJSON_Delete(root);
        return cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", file);
    }
    buf[0] = '\0';
    const cJSON *e;
    int idx = 0;
    cvr_ctx *quiet = NULL;
    if (cvr_ctx_create(&quiet) != CVR_OK) quiet = NULL;
    const cJSON *only = cJSON_IsObject(root) ? root : NULL;
    for (e = only ? only : (cJSON_IsArray(root) ? root->child : NULL); e && !st; e = only ? NULL : e->next, idx++) {
        if (!cJSON_IsObject(e)) continue;
        const cJSON *nm = cJSON_GetObjectItemCaseSensitive(e, "Name"), *cs = cJSON_GetObjectItemCaseSensitive(e, "ColorSpace");
        const char *name = cJSON_IsString(nm) ? nm->valuestring : "(no Name)";
        int rank = 1;
        for (const cJSON *f = only ? NULL : root->child; f && f != e; f = f->next) {
            const cJSON *fn = cJSON_GetObjectItemCaseSensitive(f, "Name");
            if (cJSON_IsString(fn) && !strcmp(fn->valuestring, name)) rank++;
        }
        char sel[160];
        if (rank > 1) snprintf(sel, sizeof sel, "%.100s#%d", name, rank);
        else snprintf(sel, sizeof sel, "%.100s", name);
        cvr__tf_preset pr;
        memset(&pr, 0, sizeof pr);
        pv_src src = {quiet, file, sel};
        cvr_status r = read_preset(&src, e, &pr);
        free(pr.pts);
        char line[1024];
        const char *msg = r == CVR_OK ? "read" : quiet ? cvr_ctx_errmsg(quiet) : "refused";
        int k = snprintf(line, sizeof line, "%s\t%.40s\t%s%s\n", sel, cJSON_IsString(cs) ? cs->valuestring : "RGB",
                         r == CVR_OK ? "" : "refused: ", msg);
        size_t m = k < 0 ? 0 : (size_t)k < sizeof line ? (size_t)k : sizeof line - 1;
        if (n + m + 1 > cap) {
            while (n + m + 1 > cap) cap *= 2;
            char *nb = realloc(buf, cap);
            if (!nb) {
                st = cvr__error(ctx, CVR_ERR_NOMEM, "%s: out of memory", file);
                break;
            }
            buf = nb;
        }
        memcpy(buf + n, line, m);
        n += m;
        buf[n] = '\0';
    }
    cvr_ctx_destroy(quiet);
    cJSON_Delete(root);
    if (st) {
        free(buf);
        return st;
    }
    *out = buf;
    return CVR_OK;
}
