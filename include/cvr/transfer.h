/** @file cvr/transfer.h
 * @brief Transfer functions: scalar → colour (r, g, b) and opacity through piecewise-linear maps,
 * loaded from a small text file (format in docs/formats.md and transfer.c).
 * @code{.unparsed}
 * cvr/transfer.h — transfer functions: scalar → colour (r, g, b) and opacity through
 * piecewise-linear maps, loaded from a small text file (format in docs/formats.md and transfer.c).
 * Opacity is an extinction coefficient per unit distance u (VTK's ScalarOpacityUnitDistance):
 * over a thickness d the opacity is 1 − exp(−τ·d/u). Points sorted by scalar, linear between
 * them, clamped outside; "space normalized" maps 0..1 onto the grid's scalar range.
 * @endcode */
#ifndef CVR_TRANSFER_H
#define CVR_TRANSFER_H

#include "cvr/status.h"
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/** A transfer function (opaque): sorted points, normalized or absolute, and its bound range. */
typedef struct cvr_tf cvr_tf;

/** One point of a transfer function. */
typedef struct cvr_tf_point {
    double s;          /**< scalar (absolute, or 0..1 when normalized) */
    /** @{ */
    double r, g, b;    /**< colour in [0, 1] */
    /** @} */
    double opacity;    /**< >= 0: extinction per unit distance (depth methods) / alpha (depthless) */
} cvr_tf_point;

/** The default: blue → green → red with opacity rising 0 → 1, normalized space. */
cvr_status cvr_tf_create_default(cvr_ctx *ctx, cvr_tf **out);
/** From explicit points (copied; sorted by s; at least 1). */
cvr_status cvr_tf_create(cvr_ctx *ctx, const cvr_tf_point *pts, size_t n, int normalized, cvr_tf **out);
/** Parse text; `name` is used in messages ("tf.txt:7: expected 5 numbers"). The text, or the
 * file of cvr_tf_load, over the context's max_file_bytes is CVR_ERR_LIMIT (cvr/limits.h). */
cvr_status cvr_tf_parse(cvr_ctx *ctx, const char *text, const char *name, cvr_tf **out);
/** Read a file and parse it as cvr_tf_parse does, or, for a ParaView preset file (`.json`, or a
 * first non-blank byte `[` or `{`), as cvr_tf_load_preset with no preset name. CVR_ERR_IO when it
 * cannot be read. */
cvr_status cvr_tf_load(cvr_ctx *ctx, const char *path, cvr_tf **out);
/** Free a transfer function; accepts NULL. */
void cvr_tf_destroy(cvr_tf *tf);

/** Bind a normalized function to a scalar range (no effect on absolute ones). smin == smax ok. */
void cvr_tf_set_range(cvr_tf *tf, double smin, double smax);
/** 1 for a normalized function (scalars 0..1 over the bound range), 0 for an absolute one. */
int cvr_tf_is_normalized(const cvr_tf *tf);
/** The number of points. */
size_t cvr_tf_num_points(const cvr_tf *tf);
/** Points with s mapped to absolute scalar values (after cvr_tf_set_range). */
const cvr_tf_point *cvr_tf_points_abs(const cvr_tf *tf);

/** Evaluate at absolute scalar s: rgb in [0,1], opacity as in the file. */
void cvr_tf_eval(const cvr_tf *tf, double s, double rgba[4]);

/** ParaView colour-map presets: the JSON ParaView exports, a list of objects with Name,
 * ColorSpace, RGBPoints, optional Points (opacity) and NanColor (rules PV1-PV7 of
 * src/view/tf_paraview.c, docs/formats.md "ParaView colour maps"). cvr_tf_load reads a file whose name
 * ends in .json, or whose first non-blank byte is '[' or '{', as a preset file that must hold
 * one preset; these pick one of several by its Name (preset NULL: the file's only one). RGB,
 * Step, HSV, Lab and Diverging colour spaces (HSV, Lab and Diverging as piecewise-linear RGB
 * within 1/512 of ParaView's colours) and categorical presets with Annotations (rule PV11:
 * absolute, each annotated value its colour, between two the nearer one's); Lab/CIEDE2000 is
 * refused; opacity o per ParaView's scalar opacity unit distance becomes the
 * extinction tau = -ln(1 - o) per cvr's unit distance. The result is normalized (ParaView's
 * "rescale to data range"), or absolute for a preset with "cvrSpace": "absolute". */
cvr_status cvr_tf_load_preset(cvr_ctx *ctx, const char *path, const char *preset, cvr_tf **out);
/** Every preset of a ParaView preset file, one line each: the name that selects it (a repeated
 * name is NAME#2, NAME#3, ... after its first; rule PV10 of src/view/tf_paraview.c), a tab, its
 * ColorSpace, a tab, and "read" or "refused: " with the reason. *list is a NUL-terminated malloc'd
 * string, freed with free(). Trailing commas are accepted as ParaView accepts them (PV9). */
cvr_status cvr_tf_list_presets(cvr_ctx *ctx, const char *path, char **list);
/** cvr_tf_load_preset from len bytes of text; name is used in messages. */
cvr_status cvr_tf_parse_preset(cvr_ctx *ctx, const char *text, size_t len, const char *name, const char *preset,
                               cvr_tf **out);
/** A preset's NanColor: 1 with rgb filled when the function has one, else 0. cvr's grids hold no
 * NaN scalars; the colour is kept so that cvr_tf_export_paraview writes it back. */
int cvr_tf_nan_color(const cvr_tf *tf, double rgb[3]);
/** tf as a ParaView preset named `name` (NULL: "cvr") in a list of one (rules PW1-PW5 of
 * src/view/tf_paraview_write.c): ColorSpace RGB, RGBPoints, Points with opacity
 * o = 1 - exp(-tau) per unit distance (cut where ParaView's linear o would differ from cvr's by
 * more than 1/4096), NanColor when tf has one, "cvrSpace". *text is a NUL-terminated malloc'd
 * string of *len bytes (len may be NULL), freed with free(); the bytes do not depend on the
 * locale. */
cvr_status cvr_tf_export_paraview(cvr_ctx *ctx, const cvr_tf *tf, const char *name, char **text, size_t *len);
/** The same written to a file (CVR_ERR_IO naming it when it cannot be written). */
cvr_status cvr_tf_write_paraview(cvr_ctx *ctx, const cvr_tf *tf, const char *name, const char *path);

#ifdef __cplusplus
}
#endif
#endif
