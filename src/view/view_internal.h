/* view_internal.h — helpers of the view stage for the stages above it (methods, oracle). */
#ifndef CVR_VIEW_INTERNAL_H
#define CVR_VIEW_INTERNAL_H
#include "cvr/grid.h"
#include "cvr/transfer.h"

/* Rules SC1-SC2 (scalar_check.c): CVR_OK when g's scalar and tf together give a meaningful image;
 * otherwise CVR_ERR_ARG with a message naming `what` (the calling function) and the remedy. */
cvr_status cvr__check_scalar_tf(cvr_ctx *ctx, const cvr_grid *g, const cvr_tf *tf, const char *what);
/* SC2 alone, for a scalar range [smin, smax] (a multi-block grid's union, MR4) named scalar. */
cvr_status cvr__check_tf_range(cvr_ctx *ctx, const cvr_tf *tf, double smin, double smax, const char *scalar,
                               const char *what);

/* ParaView colour-map presets (tf_paraview.c, rules PV1-PV11): the control points of one preset
 * of a JSON text (preset NULL: the file's only one), for cvr_tf_create; pts is malloc'd (free it). */
typedef struct cvr__tf_preset {
    cvr_tf_point *pts;
    size_t n;
    int normalized;
    int has_nan;
    double nan_rgb[3];
} cvr__tf_preset;
cvr_status cvr__tf_paraview_parse(cvr_ctx *ctx, const char *text, size_t len, const char *file, const char *preset,
                                  cvr__tf_preset *out);
/* PV10 (tf_paraview.c): every preset of a file, one line each (name to select it, colour
 * space, "read" or "refused: ..."), malloc'd in *out. */
cvr_status cvr__tf_paraview_list(cvr_ctx *ctx, const char *text, size_t len, const char *file, char **out);
/* PV1: 1 when path ends in ".json" or the text's first non-blank byte is '[' or '{'. */
int cvr__tf_is_preset(const char *path, const char *text, size_t len);
/* PV5: ParaView's opacity per unit distance o and cvr's extinction tau: tau = -ln(1 - o),
 * o = 1 - exp(-tau), o capped at 1 - 2^-20; the gap between the two interpolations of a segment. */
double cvr__pv_tau_of_opacity(double o);
double cvr__pv_opacity_of_tau(double tau);
double cvr__pv_opacity_gap(double tau_a, double tau_b);
/* transfer.c: the points as given (file space: 0..1 for a normalized function), sorted. */
const cvr_tf_point *cvr__tf_points_file(const cvr_tf *tf);

#endif
