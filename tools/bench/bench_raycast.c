/* bench_raycast.c — the reference oracle's speed: rays per second on the blunt fin (density)
 * and the LOx post (velocity magnitude) at 512 x 512, default TF, default unit distance, with 1
 * and 2 threads, median over 3 views. Synthetic grids of the same size stand in when the NASA
 * files are absent. Target (issue 5): blunt fin on 2 cores under 1 s. */
#include "cvr.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define W 512
#define H 512
#define NVIEWS 3

static const double views[NVIEWS][2] = {{30, 20}, {-60, 35}, {120, 10}};

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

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
            qsort(secs, NVIEWS, sizeof secs[0], cmp_d);
            double med = secs[NVIEWS / 2];
            printf("  %d thread%s: median %.3f s (min %.3f, max %.3f), %.2f M rays/s, last view: %.0f%% rays hit, "
                   "%.1f tets/ray hit, lost %llu\n",
                   th, th > 1 ? "s" : " ", med, secs[0], secs[NVIEWS - 1], (double)W * H / med * 1e-6,
                   st.rays ? 100.0 * (double)st.rays_hit / (double)st.rays : 0.0,
                   st.rays_hit ? (double)st.tets / (double)st.rays_hit : 0.0, (unsigned long long)st.lost);
            if (which == 0 && th == 2)
                printf("  target: blunt fin on 2 threads under 1 s: %s\n", med < 1.0 ? "met" : "NOT met");
        }
        cvr_raycaster_destroy(rc);
        cvr_tf_destroy(tf);
        cvr_grid_destroy(g);
    }
    cvr_ctx_destroy(ctx);
    return 0;
}
