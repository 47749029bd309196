/* study_precision.h — the light accounting of `cvr study precision` (study_precision.c, rules
 * TP5-TP8): how much intensity an 8-bit image lost and gained against a reference image of the
 * same primitives (the float buffer) or the oracle, and the signed error's spread. Internal; the
 * tests call it on hand-computed pixels. */
#ifndef CVR_STUDY_PRECISION_H
#define CVR_STUDY_PRECISION_H
#include "cvr/image.h"
#include "cvr/status.h"
#include <stddef.h>

/* Everything in 8-bit steps (1/255): an 8-bit value v counts as v, a float value f as 255·f. */
typedef struct cvr__precision_light {
    size_t covered;          /* TP5: pixels whose R, G or B is non-zero in a, b or `also` */
    double intensity_a;      /* sum of a's R, G, B over every pixel */
    double intensity_b;      /* the same for b */
    double lost;             /* TP6: sum over pixels and R, G, B of max(0, b - a) */
    double gained;           /* TP6: sum over pixels and R, G, B of max(0, a - b) */
    double mean[3];          /* TP7: mean of a - b per channel R, G, B over the covered pixels */
    double min, median, max; /* TP7: of a - b over the covered pixels' R, G, B samples */
} cvr__precision_light;

/* Compare image a (the 8-bit one) with b (a reference) of the same size, either pixel type;
 * `also` (may be NULL) only widens the covered set, so that two comparisons share it. With no
 * covered pixel the means and the spread are 0. CVR_ERR_DIMS for different sizes, CVR_ERR_NOMEM. */
cvr_status cvr__precision_light_of(cvr_ctx *ctx, const cvr_image *a, const cvr_image *b, const cvr_image *also,
                                   cvr__precision_light *out);

#endif
