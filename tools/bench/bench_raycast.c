/* bench_raycast.c — the reference oracle's speed: rays per second on the blunt fin (density)
 * and the LOx post (velocity magnitude) at 512 x 512, default TF, default unit distance, with 1
 * and 2 threads, median over 3 views. Synthetic grids of the same size stand in when the NASA
 * files are absent. Target (issue 5): blunt fin on 2 cores under 1 s. Then each projection
 * method's new-view time (sort + structures + render, 1 thread, same view, same TF) against the
 * oracle's 1-thread time: the paper's "a few hundred times faster than the ray-caster". */
#include "cvr.h"
#include "bench_util.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define W 512
#define H 512
#define NVIEWS 3

static const double views[NVIEWS][2] = {{30, 20}, {-60, 35}, {120, 10}};


static cvr_grid *load(cvr_ctx *ctx, int which, char *label, size_t lsz)
{
    const char *dir = getenv("CVR_DATA");
    if (!dir || !*dir) dir = "../shared/data";
    const char *base = which == 0 ? "bluntfin" : "post";
    int fn = which == 0 ? 100 : 153;
    char xyz[1024], q[1024];
    snprintf(xyz, sizeof xyz, "%s/%sxyz.bin", dir, base);
    snprintf(q, sizeof q, "%s/%sq.bin", dir, base);
    cvr_plot3d_opts po = CVR_PLOT3D_OPTS_INIT;
    po.function = fn;
    cvr_grid *g = NULL;
    if (cvr_plot3d_load(ctx, xyz, q, &po, &g) == CVR_OK) {
        snprintf(label, lsz, "%s (function %d)", which == 0 ? "blunt fin" : "LOx post", fn);
        return g;
    }
    const char *spec = which == 0 ? "warped:40x32x32" : "ogrid:38x76x38";
    printf("note: %s absent or unreadable; using synthetic %s\n", xyz, spec);
    if (cvr_grid_synthetic(ctx, spec, &g) != CVR_OK) return NULL;
    snprintf(label, lsz, "synthetic %s", spec);
    return g;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Median new-view seconds of method m over the views, single-threaded. */
static double method_new_view(cvr_ctx *ctx, const cvr_grid *g, const cvr_tf *tf, cvr_method_id m)
{
    double lo[3], hi[3], secs[NVIEWS];
    cvr_grid_bounds(g, lo, hi);
    for (int v = 0; v < NVIEWS; v++) {
        cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
        vp.width = W, vp.height = H, vp.azimuth = views[v][0], vp.elevation = views[v][1];
        cvr_camera cam;
        cvr_fb *fb = NULL;
        cvr_raster *ra = NULL;
        cvr_renderer *r = NULL;
        cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
        ro.method = m;
        secs[v] = -1.0;
        if (cvr_camera_fit(ctx, &vp, lo, hi, &cam) == CVR_OK && cvr_fb_create(ctx, W, H, CVR_FB_U8, &fb) == CVR_OK &&
            cvr_raster_create(ctx, fb, &ra) == CVR_OK && cvr_raster_threads(ra, 1) == CVR_OK &&
            cvr_renderer_create(ctx, g, m, &r) == CVR_OK && cvr_renderer_set_threads(r, 1) == CVR_OK) {
            double t0 = now_s();
            if (cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS) == CVR_OK && cvr_renderer_draw(r, tf, &ro, ra, NULL) == CVR_OK)
                secs[v] = now_s() - t0;
        }
        cvr_renderer_destroy(r);
        cvr_raster_destroy(ra);
        cvr_fb_destroy(fb);
    }
    qsort(secs, NVIEWS, sizeof secs[0], bench_cmp_d);
    return secs[NVIEWS / 2];
}

int main(void)
{
    cvr_ctx *ctx = NULL;
    if (cvr_ctx_create(&ctx)) return 1;
    printf("oracle (exact ray integration, double), %dx%d, default TF, median of %d views\n", W, H, NVIEWS);
    for (int which = 0; which < 2; which++) {
        char label[256];
        cvr_grid *g = load(ctx, which, label, sizeof label);
        if (!g) {
            fprintf(stderr, "bench_raycast: %s\n", cvr_ctx_errmsg(ctx));
            return 1;
        }
        cvr_tf *tf = NULL;
        double smin, smax, lo[3], hi[3];
        cvr_tf_create_default(ctx, &tf);
        cvr_grid_scalar_range(g, &smin, &smax);
        cvr_tf_set_range(tf, smin, smax);
        cvr_grid_bounds(g, lo, hi);
        cvr_raycaster *rc = NULL;
        if (cvr_raycaster_create(ctx, g, &rc)) {
            fprintf(stderr, "bench_raycast: %s\n", cvr_ctx_errmsg(ctx));
            return 1;
        }
        printf("%s: %zu cells, %zu boundary triangles\n", label, cvr_grid_num_cells(g), cvr_raycaster_num_boundary_tris(rc));
        double oracle1 = 0.0;
        for (int th = 1; th <= 2; th++) {
            double secs[NVIEWS];
            cvr_raycast_stats st = {0};
            for (int v = 0; v < NVIEWS; v++) {
                cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
                vp.width = W, vp.height = H, vp.azimuth = views[v][0], vp.elevation = views[v][1];
                cvr_camera cam;
                cvr_camera_fit(ctx, &vp, lo, hi, &cam);
                cvr_raycast_opts o = CVR_RAYCAST_OPTS_INIT;
                o.threads = th;
                o.unit_distance = 0.0;
                cvr_image img = {0};
                if (cvr_raycaster_render(ctx, rc, tf, &cam, &o, &img, &st)) {
                    fprintf(stderr, "bench_raycast: %s\n", cvr_ctx_errmsg(ctx));
                    return 1;
                }
                secs[v] = st.seconds;
                cvr_image_free(&img);
            }
            qsort(secs, NVIEWS, sizeof secs[0], bench_cmp_d);
            double med = secs[NVIEWS / 2];
            if (th == 1) oracle1 = med;
            printf("  %d thread%s: median %.3f s (min %.3f, max %.3f), %.2f M rays/s, last view: %.0f%% rays hit, "
                   "%.1f tets/ray hit, lost %llu\n",
                   th, th > 1 ? "s" : " ", med, secs[0], secs[NVIEWS - 1], (double)W * H / med * 1e-6,
                   st.rays ? 100.0 * (double)st.rays_hit / (double)st.rays : 0.0,
                   st.rays_hit ? (double)st.tets / (double)st.rays_hit : 0.0, (unsigned long long)st.lost);
            if (which == 0 && th == 2)
                printf("  target: blunt fin on 2 threads under 1 s: %s\n", med < 1.0 ? "met" : "NOT met");
        }
        printf("  projection methods vs the oracle (new view: sort + structures + render, 1 thread, median):\n");
        for (int m = 0; m < CVR_METHOD_COUNT; m++) {
            double t = method_new_view(ctx, g, tf, (cvr_method_id)m);
            if (t < 0) printf("    %-12s failed: %s\n", cvr_method_name((cvr_method_id)m), cvr_ctx_errmsg(ctx));
            else
                printf("    %-12s %.4f s   oracle / method = %.0fx faster\n", cvr_method_name((cvr_method_id)m), t,
                       oracle1 / t);
        }
        cvr_raycaster_destroy(rc);
        cvr_tf_destroy(tf);
        cvr_grid_destroy(g);
    }
    cvr_ctx_destroy(ctx);
    return 0;
}
