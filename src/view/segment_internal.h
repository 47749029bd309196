/* segment_internal.h — exact emission–absorption along one ray segment (segment_integral.c),
 * for the two stages above the view that integrate rays: the oracle (every tet segment of a ray)
 * and the projection methods' integral vertex rule (the segment of a polygon vertex's ray
 * through its cell, issue 15). One implementation, so a method's vertex and the oracle's ray
 * agree to rounding when they see the same segment. */
#ifndef CVR_SEGMENT_INTERNAL_H
#define CVR_SEGMENT_INTERNAL_H
#include "cvr/transfer.h"
#include <stdint.h>

/* S1: scaled complementary error function e^{x^2} erfc(x), x >= 0, relative error ~1e-15. */
double cvr__erfcx(double x);
/* S2: Dawson's function F(x) = e^{-x^2} ∫0^x e^{t^2} dt, x >= 0, relative error ~1e-15. */
double cvr__dawson(double x);
/* I1-I4, I6: the piece weights (what cvr_ray_piece_weights of cvr/raycast.h returns):
 * for a piece whose optical depth density goes linearly from a0 to a1 (>= 0), emitted light
 * E = C0 w[0] + C1 w[1], opacity w[2] = 1 - exp(-(a0+a1)/2), transmittance w[3]. */
void cvr__piece_weights(double a0, double a1, double w[4]);

/* The transfer function as the integrator reads it: n points with absolute scalars
 * (cvr_tf_points_abs), extinction = opacity · inv_u (opacity scale / unit distance), colour =
 * rgb · gain (intensity). */
typedef struct cvr__seg_tf {
    int n;
    const cvr_tf_point *p;
    double inv_u;
    double gain;
} cvr__seg_tf;

/* What a ray has gathered so far, front to back: emitted light rgb (premultiplied, not yet over
 * any background), transmittance T; done once T < tmin (the oracle's early stop; 0 = never). */
typedef struct cvr__seg_acc {
    double rgb[3], T, tmin;
    int done;
    uint64_t pieces; /* pieces with nonzero extinction */
    /* G2b: the colour/extinction last evaluated at a segment's far end, last_c[last_i]
     * (interval last_j, scalar bits last_s, function last_tf), reused where the next segment
     * starts there (a walk's consecutive tets) instead of evaluated again; last_tf NULL: none.
     * Two slots: a segment's new far end is written beside the start it reads. */
    const cvr__seg_tf *last_tf;
    int last_j, last_i;
    uint64_t last_s;
    double last_c[2][4];
} cvr__seg_acc;
void cvr__seg_acc_init(cvr__seg_acc *a, double tmin);
/* G1-G3: composite behind a the segment of length D (world units) whose scalar goes linearly
 * from s0 (the end nearer the eye) to s1, cut at the transfer function's breakpoints, each piece
 * in closed form. Nothing when D <= 0 (or NaN) or a is done. */
void cvr__seg_integrate(cvr__seg_acc *a, const cvr__seg_tf *tf, double D, double s0, double s1);

#endif
