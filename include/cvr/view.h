/** @file cvr/view.h
 * @brief The camera: azimuth / elevation / roll / zoom, orthographic or perspective, auto-fit of a
 * bounding box to the viewport, or a placed eye (V7); world → eye → window.
 * @code{.unparsed}
 * cvr/view.h — the camera: azimuth / elevation / roll / zoom, orthographic or perspective,
 * auto-fit of a bounding box to the viewport, or a placed eye (V7); world → eye → window.
 *
 * Eye space is right-handed: the camera looks down −z_eye, +y_eye is up on screen.
 * Window coordinates: x, y in pixels with the origin at the lower left (pixel (i, j) centred
 * at (i+0.5, j+0.5)); the third component returned by cvr_camera_project is z_win = z_eye
 * (linear eye-space depth, larger = nearer the viewer; the farthest point has minimum z, as in
 * the paper's section 3.1). Distances along a viewing ray (cell thickness) are world units.
 *
 * Angles (camera.c, rules V1-V6):
 *   V1 the viewer sits in direction back = (cos el cos az, cos el sin az, sin el) from the box
 *      centre: azimuth 0, elevation 0 looks along -x with +y to the right and +z up; azimuth
 *      turns the viewer counter-clockwise about +z (seen from above); elevation 90 looks down -z.
 *   V2 up = (-sin el cos az, -sin el sin az, cos el) (world +z tilted with the elevation, so no
 *      singularity at +-90), right = up x back.
 *   V3 roll r turns right/up counter-clockwise about back: right' = cos r right + sin r up,
 *      up' = -sin r right + cos r up (the image turns clockwise).
 *   V4 fit: bounding sphere centre (lo+hi)/2, radius R = |hi-lo|/2 (R = 1 when the box is a
 *      point). Orthographic: scale = zoom * min(width, height) / (2R) pixels per unit, eye at
 *      centre + 2R back. Perspective: focal f0 = (height/2) / tan(fov/2); the sphere fits the
 *      half-angle a = atan(min(width, height) / (2 f0)) from distance d = R / sin a; zoom
 *      multiplies the focal length (a zoom lens; the eye does not move), focal = zoom * f0.
 *   V5 window: x = cx + scale * x_eye, y = cy + scale * y_eye (orthographic) or
 *      x = cx + focal * x_eye / (-z_eye), ... (perspective); cx = width/2, cy = height/2.
 *   V6 a perspective point with z_eye >= 0 (at or behind the eye) projects to (cx, cy, z_eye).
 *   V7 a placed camera (placed = 1; issue 15, the paper's fly-through views): eye at params->eye,
 *      centre = params->look_at, back = (eye - look_at) / |eye - look_at|, right = up x back
 *      normalised (up = params->up), up' = back x right; roll turns right/up' as in V3.
 *      Perspective only (fov > 0); focal = zoom * (height/2) / tan(fov/2) as in V4 (zoom a zoom
 *      lens, the eye stays); azimuth, elevation and the box are not used (the box is still
 *      checked). The eye may lie anywhere, inside the grid included. CVR_ERR_ARG when fov is 0,
 *      a vector is not finite, eye == look_at, |up| = 0 or up is parallel to the view direction
 *      (|up x back| <= 1e-9 |up|).
 * @endcode */
#ifndef CVR_VIEW_H
#define CVR_VIEW_H

#include "cvr/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** How to view a grid: the viewport, and either the fitted camera (azimuth, elevation, roll,
 * zoom: V1-V4) or a placed one (eye, look_at, up: V7); start from CVR_VIEW_PARAMS_INIT. */
typedef struct cvr_view_params {
    /** @{ */
    int width, height;   /**< viewport in pixels */
    /** @} */
    double azimuth;      /**< degrees, rotation about the world +z axis */
    double elevation;    /**< degrees, rotation up from the x-y plane */
    double roll;         /**< degrees, rotation about the viewing axis */
    double zoom;         /**< 1 = the bounding sphere fits the viewport */
    double fov;          /**< 0 = orthographic; else perspective vertical field of view, degrees */
    /* since 0.3: a placed camera (V7) instead of the fitted one (V1-V4) */
    int placed;          /**< 0 = azimuth/elevation/zoom fit the box (default); 1 = eye, look_at, up */
    double eye[3];       /**< placed: the eye (world), anywhere, inside the grid included */
    double look_at[3];   /**< placed: the point on the viewing axis, seen at the viewport centre */
    double up[3];        /**< placed: world direction shown up on screen (default +z) */
} cvr_view_params;
/** 512 x 512, azimuth 30, elevation 20, no roll, zoom 1, orthographic, the fitted camera. */
#define CVR_VIEW_PARAMS_INIT {512, 512, 30.0, 20.0, 0.0, 1.0, 0.0, 0, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}}

/** A camera made by cvr_camera_fit: world to eye to window (rules V1-V7). */
typedef struct cvr_camera {
    /** @{ */
    int width, height;         /**< viewport in pixels */
    /** @} */
    int perspective;           /**< 0 orthographic, 1 perspective */
    /** @{ */
    double right[3], up[3], back[3]; /**< eye axes in world space (back = +z_eye, toward the viewer) */
    /** @} */
    double eye[3];             /**< eye position (perspective) or a point on the near side (ortho) */
    double center[3];          /**< look-at point (bounding-box centre; placed: look_at) */
    double scale;              /**< orthographic: pixels per world unit */
    double focal;              /**< perspective: pixels per unit of x_eye/(-z_eye) */
    /** @{ */
    double cx, cy;             /**< window position of the viewing axis (width/2, height/2) */
    /** @} */
} cvr_camera;

/** Build a camera that fits the box [lo, hi] (world) into the viewport as params say, or, with
 * params->placed, the placed camera of V7 (the box only checked).
 * CVR_ERR_ARG for bad params (size < 1 or > 16384, zoom <= 0, fov outside [0, 170), non-finite,
 * placed not 0 or 1, and the placed-camera errors of V7). */
cvr_status cvr_camera_fit(cvr_ctx *ctx, const cvr_view_params *params, const double lo[3],
                          const double hi[3], cvr_camera *out);

/** World point → eye coordinates. */
void cvr_camera_to_eye(const cvr_camera *cam, const double world[3], double eye[3]);
/** World point → window (x, y, z_win = z_eye). Perspective points behind the eye get
 * z_win >= 0 and x, y are not meaningful; callers test z. */
void cvr_camera_project(const cvr_camera *cam, const double world[3], double win[3]);
/** The viewing ray through window point (x, y): origin and unit direction in world space
 * (for orthographic, the origin lies on a plane in front of the whole scene). */
void cvr_camera_ray(const cvr_camera *cam, double x, double y, double origin[3], double dir[3]);
/** 1 when the eye sees the plane through p from the side its normal n points to:
 * orthographic dot(n, back) > 0, perspective dot(n, eye - p) > 0. The test behind the
 * "immediately occludes" relation of the visibility order. */
int cvr_camera_faces_viewer(const cvr_camera *cam, const double p[3], const double n[3]);
/** The signed quantity behind cvr_camera_faces_viewer: dot(n, back) (orthographic) or
 * dot(n, eye - p) (perspective). > 0 faces the viewer, < 0 faces away, 0 edge-on. */
double cvr_camera_facing(const cvr_camera *cam, const double p[3], const double n[3]);

#ifdef __cplusplus
}
#endif
#endif
