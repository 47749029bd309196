/* ray_integrate.c — the oracle's public closed-form piece integral. The closed forms (I1-I4,
 * S1-S4) and the segment integration (R2, I5) live in src/view/segment_integral.c since issue 15,
 * where the projection methods' integral vertex rule shares them with the oracle. */
#include "cvr/raycast.h"
#include "view/segment_internal.h"

void cvr_ray_piece_weights(double a0, double a1, double w[4]) { cvr__piece_weights(a0, a1, w); }
