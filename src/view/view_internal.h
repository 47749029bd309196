/* view_internal.h — helpers of the view stage for the stages above it (methods, oracle). */
#ifndef CVR_VIEW_INTERNAL_H
#define CVR_VIEW_INTERNAL_H
#include "cvr/grid.h"
#include "cvr/transfer.h"

/* Rules SC1-SC2 (scalar_check.c): CVR_OK when g's scalar and tf together give a meaningful image;
 * otherwise CVR_ERR_ARG with a message naming `what` (the calling function) and the remedy. */
cvr_status cvr__check_scalar_tf(cvr_ctx *ctx, const cvr_grid *g, const cvr_tf *tf, const char *what);

#endif
