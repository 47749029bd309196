/* bench_cvr.c — cvr's side of issue 16's peer measurement (`make bench-peers`), through the
 * library as an application would use it: the blunt fin or the post at 512 x 512, the same view
 * sequence as tools/peers/bench_vtk.py (azimuth 30, elevation 20, then 7 turns of 2 degrees),
 * medians over the turns of
 *   new view    a turn: visibility sort + per-view structures + single-pass render
 *   tf render   the same view redrawn after a transfer-function change (structures kept)
 *   mp render   the same view redrawn with --blend multipass (faces-depth, incoherent)
 *   mp view     a turn drawn multi-pass (sort + structures + multipass render)
 * for each projection method, with 1 and 2 threads (raster and per-view structures). Times are
 * the renderer's own (cvr_renderer_timings: wall clock inside the library, no file I/O).
 * Usage: bench_cvr XYZ Q FUNCTION NAME
 * Prints "cvr-view NAME METHOD THREADS NEWVIEW TFRENDER MPRENDER MPVIEW" (seconds; -1 where a
 * method has no multi-pass), or "cvr: not measured: REASON". */
#include "cvr.h"
#include "../bench/bench_util.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define W 512
#define H 512
#define TURNS 7


static double total(const cvr_renderer *r, int with_view)
{
    cvr_render_timings t;
    cvr_renderer_timings(r, &t);
    return with_view ? t.sort_s + t.structures_s + t.render_s : t.render_s;
}

/* One draw into the cleared framebuffer: at azimuth az (elevation 20) as a new view when az is
 * not NAN (camera, set_view), else the current view redrawn; CVR_OK or the failing status. */
static cvr_status draw(cvr_ctx *ctx, cvr_renderer *r, cvr_fb *fb, cvr_raster *ra, const double lo[3],
                       const double hi[3], double az, const cvr_tf *tf, const cvr_render_opts *o)
{
    cvr_fb_clear(fb, 0, 0, 0, 0);
    if (!isnan(az)) {
        cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
        vp.width = W;
        vp.height = H;
        vp.azimuth = az;
        vp.elevation = 20.0;
        cvr_camera cam;
        cvr_status s = cvr_camera_fit(ctx, &vp, lo, hi, &cam);
        if (s == CVR_OK) s = cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS);
        if (s != CVR_OK) return s;
    }
    return cvr_renderer_draw(r, tf, o, ra, NULL);
}

int main(int argc, char **argv)
{
    if (argc != 5) {
        fprintf(stderr, "usage: bench_cvr XYZ Q FUNCTION NAME\n");
        return 2;
    }
    cvr_ctx *ctx = NULL;
    cvr_grid *g = NULL;
    if (cvr_ctx_create(&ctx) != CVR_OK) return 2;
    cvr_plot3d_opts po = CVR_PLOT3D_OPTS_INIT;
    po.function = atoi(argv[3]);
    if (cvr_plot3d_load(ctx, argv[1], argv[2], &po, &g) != CVR_OK) {
        printf("cvr: not measured: %s\n", cvr_ctx_errmsg(ctx));
        cvr_ctx_destroy(ctx);
        return 0;
    }
    double lo[3], hi[3], smin, smax;
    cvr_grid_bounds(g, lo, hi);
    cvr_grid_scalar_range(g, &smin, &smax);
    /* the default TF (blue-green-red, opacity 0..1: VTK's in bench_vtk.py) and a second ramp for
     * the transfer-function change */
    const cvr_tf_point pts2[3] = {{0, 1, 0.5, 0, 0.2}, {0.5, 0.2, 0.2, 1, 1.5}, {1, 0, 1, 0.3, 0.6}};
    cvr_tf *tf = NULL, *tf2 = NULL;
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    if (cvr_tf_create_default(ctx, &tf) != CVR_OK || cvr_tf_create(ctx, pts2, 3, 1, &tf2) != CVR_OK ||
        cvr_fb_create(ctx, W, H, CVR_FB_U8, &fb) != CVR_OK || cvr_raster_create(ctx, fb, &ra) != CVR_OK) {
        printf("cvr: not measured: %s\n", cvr_ctx_errmsg(ctx));
        return 0;
    }
    cvr_tf_set_range(tf, smin, smax);
    cvr_tf_set_range(tf2, smin, smax);
    static const cvr_method_id ms[5] = {CVR_METHOD_DEPTHLESS, CVR_METHOD_FACES_DEPTH, CVR_METHOD_SPLAT,
                                        CVR_METHOD_INCOHERENT, CVR_METHOD_TETRA};
    int rc = 0;
    for (int mi = 0; mi < 5 && rc == 0; mi++) {
        const cvr_method_id m = ms[mi];
        const int mp = m == CVR_METHOD_FACES_DEPTH || m == CVR_METHOD_INCOHERENT;
        cvr_renderer *r = NULL;
        if (cvr_renderer_create(ctx, g, m, &r) != CVR_OK) {
            printf("cvr: not measured: %s\n", cvr_ctx_errmsg(ctx));
            rc = 1;
            break;
        }
        for (int thr = 1; thr <= 2 && rc == 0; thr++) {
            cvr_raster_threads(ra, thr);
            cvr_renderer_set_threads(r, thr);
            double nv[TURNS], tfr[TURNS], mpr[TURNS], mpv[TURNS];
            cvr_render_opts o = CVR_RENDER_OPTS_INIT;
            o.method = m;
            cvr_render_opts om = o;
            om.blend = CVR_BLEND_MULTIPASS;
            /* turn -1 is the untimed first view (load-time structures, first touch of memory) */
            for (int t = -1; t < TURNS && rc == 0; t++) {
                const double az = 30.0 + 2.0 * (t + 1);
                if (draw(ctx, r, fb, ra, lo, hi, az, tf, &o) != CVR_OK) rc = 1;
                if (rc || t < 0) continue;
                nv[t] = total(r, 1);
                if (draw(ctx, r, fb, ra, lo, hi, NAN, tf2, &o) != CVR_OK) rc = 1;
                tfr[t] = total(r, 0);
                mpr[t] = mpv[t] = -1.0;
                if (mp && !rc) {
                    if (draw(ctx, r, fb, ra, lo, hi, NAN, tf, &om) != CVR_OK) rc = 1;
                    mpr[t] = total(r, 0);
                    /* a multi-pass new view: half a turn on, drawn multi-pass at once */
                    if (!rc && draw(ctx, r, fb, ra, lo, hi, az + 1.0, tf, &om) != CVR_OK) rc = 1;
                    mpv[t] = total(r, 1);
                }
            }
            if (rc) {
                printf("cvr: not measured: %s: %s\n", cvr_method_name(m), cvr_ctx_errmsg(ctx));
                break;
            }
            printf("cvr-view %s %s %d %.5f %.5f %.5f %.5f\n", argv[4], cvr_method_name(m), thr, bench_median(nv, TURNS),
                   bench_median(tfr, TURNS), mp ? bench_median(mpr, TURNS) : -1.0, mp ? bench_median(mpv, TURNS) : -1.0);
            fflush(stdout);
        }
        cvr_renderer_destroy(r);
    }
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
    cvr_tf_destroy(tf2);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
    return 0;
}
