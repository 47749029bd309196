/** @file cvr/limits.h
 * @brief Resource limits for untrusted input, kept in the error context (cvr_ctx), like libpng's
 * png_set_user_limits and libspng's spng_set_image_limits: how much a file or a scene may make the
 * library allocate or compute.
 * @code{.unparsed}
 * cvr/limits.h — resource limits for untrusted input, kept in the error context (cvr_ctx), like
 * libpng's png_set_user_limits and libspng's spng_set_image_limits: how much a file or a scene may
 * make the library allocate or compute. A limit exceeded is CVR_ERR_LIMIT, checked before the
 * allocation, with a message naming the limit and the value asked for ("scene.txt: limit
 * max_pixels: 268435456 asked, 67108864 allowed (cvr_ctx_set_limits)").
 *
 * Every call that takes a context applies its limits; with a NULL context the defaults apply.
 * The defaults fit every real grid and image the project has seen (the LOx post: 109,744 points;
 * 8192 x 8192 images) with a wide margin and stop absurd headers before they allocate. The hard
 * caps of the format headers (CVR_IMAGE_MAX_DIM, CVR_IMAGE_MAX_PIXELS, CVR_GRID_MAX_POINTS) stay
 * in force above any limit set here. A field of 0 means "the default".
 * @endcode */
#ifndef CVR_LIMITS_H
#define CVR_LIMITS_H
#include "cvr/status.h"
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Resource limits of a context; each field 0 means its default (CVR_LIMIT_DEFAULT_*). */
typedef struct cvr_limits {
    uint64_t max_pixels;     /**< framebuffer and image width * height */
    uint64_t max_points;     /**< grid points (PLOT3D headers, synthetic sizes, cvr_grid_create) */
    uint64_t max_file_bytes; /**< bytes read from one file (PLOT3D, transfer functions, scenes, images) */
    uint64_t max_primitives; /**< primitives drawn by one raster scene (cvr_raster_script_run) */
    uint64_t max_view_bytes; /**< memory of a renderer's per-cell and per-view structures (and the oracle's) */
} cvr_limits;

#define CVR_LIMIT_DEFAULT_PIXELS ((uint64_t)1 << 26)      /**< 8192 x 8192 */
#define CVR_LIMIT_DEFAULT_POINTS ((uint64_t)1 << 26)      /**< 67 M points (1.6 GB of coordinates) */
#define CVR_LIMIT_DEFAULT_FILE_BYTES ((uint64_t)1 << 32)  /**< 4 GiB */
#define CVR_LIMIT_DEFAULT_PRIMITIVES ((uint64_t)1 << 26)  /**< 67 M primitives */
#define CVR_LIMIT_DEFAULT_VIEW_BYTES ((uint64_t)1 << 32)  /**< 4 GiB */
/** The defaults, as an initializer of cvr_limits. */
#define CVR_LIMITS_INIT                                                                                \
    {                                                                                                  \
        CVR_LIMIT_DEFAULT_PIXELS, CVR_LIMIT_DEFAULT_POINTS, CVR_LIMIT_DEFAULT_FILE_BYTES,              \
            CVR_LIMIT_DEFAULT_PRIMITIVES, CVR_LIMIT_DEFAULT_VIEW_BYTES                                 \
    }

/** Set ctx's limits (fields of 0 take the default). CVR_ERR_ARG for a NULL ctx or limits. */
cvr_status cvr_ctx_set_limits(cvr_ctx *ctx, const cvr_limits *limits);
/** The limits in force for ctx (the defaults for a NULL ctx); never fails. */
void cvr_ctx_get_limits(const cvr_ctx *ctx, cvr_limits *out);

#ifdef __cplusplus
}
#endif
#endif
