/* camera.c — the viewing transformation: azimuth / elevation / roll / zoom, orthographic or
 * perspective, auto-fit of a bounding box, or a placed eye / look-at / up (V7, fly-through views);
 * world → eye → window and viewing rays.
 * Paper: the views of section 6 (the VGX did this in its geometry engine). Rules V1-V6 are
 * stated in cvr/view.h. Omits clipping (callers test z) and off-axis projections. */
#include "cvr/view.h"
#include "core/ctx_internal.h"
#include <math.h>
#include <string.h>

static const double PI = 3.14159265358979323846;

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void cross3(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* V3: roll r turns right/up counter-clockwise about back. */
static void apply_roll(double rl, const double right[3], const double up[3], cvr_camera *c)
{
    double cr = cos(rl), sr = sin(rl);
    for (int a = 0; a < 3; a++) {
        c->right[a] = cr * right[a] + sr * up[a];
        c->up[a] = -sr * right[a] + cr * up[a];
    }
}

/* V7: the placed camera (params checked by the caller except the vectors). */
static cvr_status place(cvr_ctx *ctx, const cvr_view_params *p, cvr_camera *out)
{
    for (int a = 0; a < 3; a++)
        if (!isfinite(p->eye[a]) || !isfinite(p->look_at[a]) || !isfinite(p->up[a]))
            return cvr__error(ctx, CVR_ERR_ARG, "camera: eye, look-at and up must be finite");
    if (!(p->fov > 0.0))
        return cvr__error(ctx, CVR_ERR_ARG, "camera: a placed camera (eye, look-at) needs a perspective field of view "
                                            "> 0 degrees, got %g", p->fov);
    double back[3] = {p->eye[0] - p->look_at[0], p->eye[1] - p->look_at[1], p->eye[2] - p->look_at[2]};
    double bl = sqrt(dot3(back, back));
    if (!(bl > 0.0) || !isfinite(bl))
        return cvr__error(ctx, CVR_ERR_ARG, "camera: the eye (%g, %g, %g) and the look-at point must differ", p->eye[0],
                          p->eye[1], p->eye[2]);
    double ul = sqrt(dot3(p->up, p->up));
    if (!(ul > 0.0) || !isfinite(ul)) return cvr__error(ctx, CVR_ERR_ARG, "camera: the up vector must be nonzero");
    for (int a = 0; a < 3; a++) back[a] /= bl;
    double right[3], up[3];
    cross3(p->up, back, right);
    double rlen = sqrt(dot3(right, right));
    if (!(rlen > 1e-9 * ul))
        return cvr__error(ctx, CVR_ERR_ARG, "camera: the up vector (%g, %g, %g) is parallel to the view direction; "
                                            "give another up",
                          p->up[0], p->up[1], p->up[2]);
    for (int a = 0; a < 3; a++) right[a] /= rlen;
    cross3(back, right, up);
    cvr_camera c;
    memset(&c, 0, sizeof c);
    c.width = p->width;
    c.height = p->height;
    c.perspective = 1;
    apply_roll(p->roll * (PI / 180.0), right, up, &c);
    for (int a = 0; a < 3; a++) {
        c.back[a] = back[a];
        c.eye[a] = p->eye[a];
        c.center[a] = p->look_at[a];
    }
    c.cx = 0.5 * c.width;
    c.cy = 0.5 * c.height;
    c.focal = p->zoom * (0.5 * c.height / tan(0.5 * p->fov * (PI / 180.0)));
    *out = c;
    return CVR_OK;
}

cvr_status cvr_camera_fit(cvr_ctx *ctx, const cvr_view_params *params, const double lo[3],
                          const double hi[3], cvr_camera *out)
{
    if (!params || !lo || !hi || !out) return cvr__error(ctx, CVR_ERR_ARG, "camera: NULL argument");
    const cvr_view_params *p = params;
    if (p->width < 1 || p->width > 16384 || p->height < 1 || p->height > 16384)
        return cvr__error(ctx, CVR_ERR_ARG, "camera: viewport %dx%d outside 1..16384", p->width, p->height);
    if (!isfinite(p->azimuth) || !isfinite(p->elevation) || !isfinite(p->roll))
        return cvr__error(ctx, CVR_ERR_ARG, "camera: azimuth, elevation and roll must be finite");
    if (!isfinite(p->zoom) || !(p->zoom > 0.0))
        return cvr__error(ctx, CVR_ERR_ARG, "camera: zoom must be a finite number > 0, got %g", p->zoom);
    if (!isfinite(p->fov) || p->fov < 0.0 || p->fov >= 170.0)
        return cvr__error(ctx, CVR_ERR_ARG, "camera: field of view must be in [0, 170) degrees, got %g", p->fov);
    for (int a = 0; a < 3; a++) {
        if (!isfinite(lo[a]) || !isfinite(hi[a]))
            return cvr__error(ctx, CVR_ERR_ARG, "camera: bounding box is not finite");
        if (lo[a] > hi[a])
            return cvr__error(ctx, CVR_ERR_ARG, "camera: bounding box has lo > hi on axis %d", a);
    }
    if (p->fov > 0.0 && p->fov < 1e-6)
        return cvr__error(ctx, CVR_ERR_ARG, "camera: field of view %g degrees is too small", p->fov);
    if (p->placed != 0 && p->placed != 1)
        return cvr__error(ctx, CVR_ERR_ARG, "camera: placed must be 0 or 1, got %d", p->placed);
    if (p->placed) return place(ctx, p, out);

    cvr_camera c;
    memset(&c, 0, sizeof c);
    c.width = p->width;
    c.height = p->height;
    c.perspective = p->fov > 0.0;
    double az = p->azimuth * (PI / 180.0), el = p->elevation * (PI / 180.0), rl = p->roll * (PI / 180.0);
    /* V1, V2 */
    double back[3] = {cos(el) * cos(az), cos(el) * sin(az), sin(el)};
    double up[3] = {-sin(el) * cos(az), -sin(el) * sin(az), cos(el)};
    double right[3];
    cross3(up, back, right);
    /* V3 */
    apply_roll(rl, right, up, &c);
    for (int a = 0; a < 3; a++) c.back[a] = back[a];
    /* V4 */
    double d2 = 0.0;
    for (int a = 0; a < 3; a++) {
        c.center[a] = 0.5 * (lo[a] + hi[a]);
        double e = hi[a] - lo[a];
        d2 += e * e;
    }
    double R = 0.5 * sqrt(d2);
    if (!(R > 0.0) || !isfinite(R)) R = 1.0;
    c.cx = 0.5 * c.width;
    c.cy = 0.5 * c.height;
    double mindim = c.width < c.height ? c.width : c.height;
    double dist;
    if (!c.perspective) {
        c.scale = p->zoom * mindim / (2.0 * R);
        dist = 2.0 * R;
    } else {
        double f0 = 0.5 * c.height / tan(0.5 * p->fov * (PI / 180.0));
        double half = atan(mindim / (2.0 * f0));
        dist = R / sin(half);
        c.focal = p->zoom * f0;
    }
    for (int a = 0; a < 3; a++) c.eye[a] = c.center[a] + dist * c.back[a];
    *out = c;
    return CVR_OK;
}

void cvr_camera_to_eye(const cvr_camera *cam, const double world[3], double eye[3])
{
    double v[3] = {world[0] - cam->eye[0], world[1] - cam->eye[1], world[2] - cam->eye[2]};
    eye[0] = dot3(v, cam->right);
    eye[1] = dot3(v, cam->up);
    eye[2] = dot3(v, cam->back);
}

void cvr_camera_project(const cvr_camera *cam, const double world[3], double win[3])
{
    double e[3];
    cvr_camera_to_eye(cam, world, e);
    if (!cam->perspective) { /* V5 */
        win[0] = cam->cx + cam->scale * e[0];
        win[1] = cam->cy + cam->scale * e[1];
    } else if (e[2] < 0.0) { /* V5 */
        double w = -e[2];
        win[0] = cam->cx + cam->focal * e[0] / w;
        win[1] = cam->cy + cam->focal * e[1] / w;
    } else { /* V6 */
        win[0] = cam->cx;
        win[1] = cam->cy;
    }
    win[2] = e[2];
}

void cvr_camera_ray(const cvr_camera *cam, double x, double y, double origin[3], double dir[3])
{
    if (!cam->perspective) {
        double u = (x - cam->cx) / cam->scale, v = (y - cam->cy) / cam->scale;
        for (int a = 0; a < 3; a++) {
            origin[a] = cam->eye[a] + u * cam->right[a] + v * cam->up[a];
            dir[a] = -cam->back[a];
        }
        return;
    }
    double u = (x - cam->cx) / cam->focal, v = (y - cam->cy) / cam->focal;
    double d[3];
    for (int a = 0; a < 3; a++) d[a] = u * cam->right[a] + v * cam->up[a] - cam->back[a];
    double len = sqrt(dot3(d, d));
    for (int a = 0; a < 3; a++) {
        origin[a] = cam->eye[a];
        dir[a] = d[a] / len;
    }
}

double cvr_camera_facing(const cvr_camera *cam, const double p[3], const double n[3])
{
    if (!cam->perspective) return dot3(n, cam->back);
    double v[3] = {cam->eye[0] - p[0], cam->eye[1] - p[1], cam->eye[2] - p[2]};
    return dot3(n, v);
}

int cvr_camera_faces_viewer(const cvr_camera *cam, const double p[3], const double n[3])
{
    return cvr_camera_facing(cam, p, n) > 0.0;
}
