/* bench_order.c — timing of the visibility sorts (paper section 3.1): BFS+DFS and the
 * centroid sort on the blunt fin and the LOx post ($CVR_DATA; a synthetic grid of similar
 * size when absent) over several views, single-threaded; median milliseconds per sort,
 * cells per second, and the centroid/BFS+DFS ratio measured in the same run. Wall-clock and
 * thread CPU time are both reported (they differ on a loaded machine). The target:
 * the blunt fin's 37,479 cells by BFS+DFS in under 5 ms. */
#include "cvr.h"
#include "bench_util.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define NVIEWS 8
#define REPS 15

static double clock_ms(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}


/* Median over views of the per-view median time of one method: wall and CPU ms. */
static void time_method(cvr_order *o, const cvr_camera *cams, cvr_order_method m, double *wall, double *cpu)
{
    double pw[NVIEWS], pc[NVIEWS], tw[REPS], tc[REPS];
    for (int v = 0; v < NVIEWS; v++) {
        cvr_order_compute(o, &cams[v], m, NULL); /* warm */
        for (int r = 0; r < REPS; r++) {
            double w0 = clock_ms(CLOCK_MONOTONIC), c0 = clock_ms(CLOCK_THREAD_CPUTIME_ID);
            cvr_order_compute(o, &cams[v], m, NULL);
            tc[r] = clock_ms(CLOCK_THREAD_CPUTIME_ID) - c0;
            tw[r] = clock_ms(CLOCK_MONOTONIC) - w0;
        }
        pw[v] = bench_median(tw, REPS);
        pc[v] = bench_median(tc, REPS);
    }
    *wall = bench_median(pw, NVIEWS);
    *cpu = bench_median(pc, NVIEWS);
}

static int bench(const char *name, cvr_grid *g)
{
    static const double views[NVIEWS][4] = {{30, 20, 0, 0},  {0, 90, 0, 0},    {135, -30, 0, 0}, {250, 45, 0, 0},
                                            {80, 5, 30, 0},  {30, 20, 0, 40},  {200, 60, 0, 30}, {315, -10, 0, 60}};
    cvr_camera cams[NVIEWS];
    double lo[3], hi[3];
    cvr_grid_bounds(g, lo, hi);
    for (int v = 0; v < NVIEWS; v++) {
        cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
        vp.azimuth = views[v][0];
        vp.elevation = views[v][1];
        vp.roll = views[v][2];
        vp.fov = views[v][3];
        if (cvr_camera_fit(NULL, &vp, lo, hi, &cams[v])) return -1;
    }
    cvr_ctx *ctx = NULL;
    cvr_order *o = NULL;
    if (cvr_ctx_create(&ctx) || cvr_order_create(ctx, g, &o)) {
        fprintf(stderr, "bench_order: %s: %s\n", name, cvr_ctx_errmsg(ctx));
        cvr_ctx_destroy(ctx);
        return -1;
    }
    size_t n = 0, cyc = 0, viol[2] = {0, 0};
    for (int m = 0; m < 2; m++)
        for (int v = 0; v < NVIEWS; v++) {
            size_t vv = 0, faces = 0;
            cvr_order_compute(o, &cams[v], (cvr_order_method)m, NULL);
            const uint32_t *cells = cvr_order_cells(o, &n);
            if (!m) cyc += cvr_order_cycles(o, NULL, 0);
            cvr_order_verify(ctx, g, &cams[v], cells, n, &vv, &faces);
            viol[m] += vv;
        }
    double tb, tbc, tc, tcc;
    time_method(o, cams, CVR_ORDER_BFSDFS, &tb, &tbc);
    time_method(o, cams, CVR_ORDER_CENTROID, &tc, &tcc);
    printf("%-10s %7zu cells  bfsdfs %7.3f ms wall, %7.3f ms cpu (%5.2f Mcells/s cpu)  centroid %7.3f ms wall, "
           "%7.3f ms cpu (%5.2f Mcells/s)  centroid/bfsdfs %.2f (cpu)\n",
           name, n, tb, tbc, (double)n / tbc * 1e-3, tc, tcc, (double)n / tcc * 1e-3, tcc / tbc);
    printf("%-10s over %d views: bfsdfs %zu violations (%zu cycles), centroid %zu violations\n", name, NVIEWS,
           viol[0], cyc, viol[1]);
    cvr_order_destroy(o);
    cvr_ctx_destroy(ctx);
    return 0;
}

static cvr_grid *load(const char *dir, const char *xyz, const char *q, const char *fallback)
{
    char px[1024], pq[1024];
    snprintf(px, sizeof px, "%s/%s", dir, xyz);
    snprintf(pq, sizeof pq, "%s/%s", dir, q);
    cvr_grid *g = NULL;
    cvr_ctx *ctx = NULL;
    cvr_ctx_create(&ctx);
    if (cvr_plot3d_load(ctx, px, pq, NULL, &g)) {
        printf("(%s: %s; using synthetic %s instead)\n", xyz, cvr_ctx_errmsg(ctx), fallback);
        g = NULL;
        if (cvr_grid_synthetic(ctx, fallback, &g)) {
            fprintf(stderr, "bench_order: %s: %s\n", fallback, cvr_ctx_errmsg(ctx));
            g = NULL;
        }
    }
    cvr_ctx_destroy(ctx);
    return g;
}

int main(void)
{
    const char *dir = getenv("CVR_DATA");
    if (!dir || !*dir) dir = "../shared/data";
    printf("visibility sort, single thread, median of %d repetitions x %d views (orthographic and perspective)\n",
           REPS, NVIEWS);
    struct {
        const char *name, *xyz, *q, *fallback;
    } grids[] = {{"bluntfin", "bluntfinxyz.bin", "bluntfinq.bin", "warped:41x33x33"},
                 {"post", "postxyz.bin", "postq.bin", "ogrid:39x76x38"}};
    int rc = 0;
    for (int i = 0; i < 2; i++) {
        cvr_grid *g = load(dir, grids[i].xyz, grids[i].q, grids[i].fallback);
        if (!g) {
            rc = 1;
            continue;
        }
        if (bench(grids[i].name, g)) rc = 1;
        cvr_grid_destroy(g);
    }
    return rc;
}
