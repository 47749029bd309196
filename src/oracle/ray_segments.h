/* ray_segments.h — the oracle's walk as a segment source (issue 31): the tet segments of one ray
 * through one grid, in walk order, collected instead of integrated, so that the multi-block
 * oracle (raycast_multiblock.c) can merge the segments of several blocks by distance and
 * integrate them as one ray. Implemented in raycast.c beside the walk it reuses (rule M2). */
#ifndef CVR_RAY_SEGMENTS_H
#define CVR_RAY_SEGMENTS_H
#include "cvr/raycast.h"
#include "view/segment_internal.h"
#include <stddef.h>
#include <stdint.h>

/* One tet segment: distance t0 .. t1 along the ray (t0 <= t1), scalar s0 .. s1 linear between,
 * in cell `cell` of the block (the overset rule MR3 compares the cells' volumes). */
typedef struct cvr__ray_seg {
    double t0, s0, t1, s1;
    size_t cell;
} cvr__ray_seg;

/* A growing list of segments; nomem is set (and segments dropped) when it cannot grow. */
typedef struct cvr__seg_sink {
    cvr__ray_seg *v;
    size_t n, cap;
    int nomem;
} cvr__seg_sink;

/* The walk's counts for one ray (cvr_raycast_stats' entries, tets, lost). */
typedef struct cvr__walk_counts {
    uint64_t entries, tets, lost;
} cvr__walk_counts;

/* How the ray gathers its entries (raycast.c's CAST_ALL, CAST_POSITIVE, CAST_ORIGIN: E4 from
 * t = 0, every entry walked, without a located eye). */
enum { CVR__CAST_ALL = 0, CVR__CAST_POSITIVE = 1, CVR__CAST_ORIGIN = 2 };

/* Bytes of scratch one call needs for ncand candidate triangles. */
size_t cvr__raycaster_scratch_bytes(size_t ncand);
/* M2: append to sink the segments of the ray from o along the unit vector d through rc, as the
 * oracle's walk makes them (R9, E3 clipping at t = 0 in CVR__CAST_ORIGIN); cand[0 .. ncand) are
 * the boundary triangles to test (NULL: all, ncand = their number); scratch holds
 * cvr__raycaster_scratch_bytes(ncand) bytes. The counts are added to *wc. */
void cvr__raycaster_segments(const cvr_raycaster *rc, const double o[3], const double d[3], int mode,
                             const uint32_t *cand, size_t ncand, void *scratch, cvr__seg_sink *sink,
                             cvr__walk_counts *wc);
/* The three grid point indices of boundary triangle t (for binning). */
void cvr__raycaster_tri_points(const cvr_raycaster *rc, size_t t, size_t pts[3]);
/* The oracle's checks of cvr_raycaster_render (options; the scaled transfer function, O1). */
cvr_status cvr__raycast_check_opts(cvr_ctx *ctx, const char *fn, const cvr_raycast_opts *o);
cvr_status cvr__raycast_check_tf(cvr_ctx *ctx, const char *fn, const cvr__seg_tf *t);
/* The grid the ray caster was made for. */
const cvr_grid *cvr__raycaster_grid(const cvr_raycaster *rc);
#endif
