/* bench_multiblock.c — issue 31 "Speed and memory": a grid split into 8 blocks (2 x 2 x 2,
 * point-matched, cvr_grid_extract) renders within 10 % of the same cells as one block, for every
 * method and the oracle, and uses no more than 10 % more memory. The blunt fin (density; or
 * warped:40x32x32, about as many cells, when the NASA files are absent). Per case, in a child
 * process of its own (fork: a clean high-water mark per case):
 *   - new view, renderer kept: one grid — cvr_renderer_set_view + cvr_renderer_draw (the
 *     renderer made once, before), 512 x 512, u8 framebuffer, default TF; 8 blocks — the same
 *     with the multi-block renderer kept (H11 of src/methods/renderer_hooks.h:
 *     cvr__mb_renderer_set_view + cvr__mb_renderer_draw); the oracle cvr_raycast_render,
 *     256 x 256 (it makes its ray caster per call) against cvr_multiblock_raycast_render;
 *   - new view, per call (the methods only): one grid — cvr_renderer_create + set_view + draw +
 *     destroy per view; 8 blocks — cvr_renderer_draw_multiblock (the same four steps inside);
 *   - 1 thread
 *     everywhere; the median over the views of the process CPU time (CLOCK_PROCESS_CPUTIME_ID:
 *     on one thread, the least disturbed by other load on the machine); the two cases run
 *     alternately ROUNDS times (the oracle ORACLE_ROUNDS) and each keeps its fastest round (and
 *     that round's memory);
 *   - peak memory: the high-water RSS (VmHWM, reset through /proc/self/clear_refs once the grid
 *     or blocks, framebuffer and transfer function exist) minus the RSS at that point: what the
 *     renderer or oracle allocates (the grid excluded; the blocks' grids are as large as the one
 *     grid's plus the shared planes, given apart).
 * Prints, per method and the oracle: one grid, 8 blocks, the ratio, goal <= 1.10, MET / NOT MET.
 * usage: bench_multiblock [VIEWS] (default 5, at most 7); CVR_DATA: the NASA files (default
 * ../shared/data); CVR_MB_ONLY=NAME: one method (or oracle); CVR_MB_ROUNDS=N: N rounds instead of
 * 3 (the oracle 5), e.g. 1 under callgrind. Always exits 0 on a measurement
 * (a goal not met is a figure, not a failure); 1 when a case fails. */
#include "cvr.h"
#include "bench_util.h"
#include "methods/renderer_hooks.h" /* H11: the multi-block renderer kept (a static link reaches the internal hook) */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define W 512
#define H 512
#define ORACLE_W 256
#define ORACLE_H 256
#define ROUNDS 5        /* one grid, 8 blocks, one grid, ...: each case's figure is its best round (3 left
                        * the 30 ms depthless case at 1.05-1.60 from run to run on an idle machine) */
#define ORACLE_ROUNDS 5 /* the oracle's cases are short: more rounds against the machine's noise */
#define MAXVIEWS 7
#define ORACLE CVR_METHOD_COUNT
#define GOAL 1.10
/* run_case's cases: the renderer made once before the views, or made per view */
enum { ONE_KEPT = 0, EIGHT_KEPT = 1, ONE_PER_CALL = 2, EIGHT_PER_CALL = 3 };

static const double views[MAXVIEWS][2] = {{30, 20}, {-60, 35}, {120, 10}, {200, -25}, {75, 60}, {-150, 5}, {10, -50}};

typedef struct result {
    int ok;
    double cells, grid_bytes;
    double wall_s, peak_bytes;
    char err[240];
} result;

static char grid_label[128];

static cvr_status load_grid(cvr_ctx *ctx, cvr_grid **g)
{
    const char *dir = getenv("CVR_DATA");
    if (!dir || !*dir) dir = "../shared/data";
    char xyz[1024], q[1024];
    snprintf(xyz, sizeof xyz, "%s/bluntfinxyz.bin", dir);
    snprintf(q, sizeof q, "%s/bluntfinq.bin", dir);
    if (access(xyz, R_OK) == 0 && access(q, R_OK) == 0) {
        snprintf(grid_label, sizeof grid_label, "blunt fin (%s), density", dir);
        cvr_plot3d_opts po = CVR_PLOT3D_OPTS_INIT;
        return cvr_plot3d_load(ctx, xyz, q, &po, g);
    }
    snprintf(grid_label, sizeof grid_label, "warped:40x32x32 (the NASA files are not in %s)", dir);
    return cvr_grid_synthetic(ctx, "warped:40x32x32", g);
}

/* g split 2 x 2 x 2 at the middle point of each axis (neighbours share that plane of points) */
static cvr_status split8(cvr_ctx *ctx, const cvr_grid *g, cvr_multiblock **out)
{
    int n[3];
    cvr_grid_dims(g, &n[0], &n[1], &n[2]);
    cvr_status st = cvr_multiblock_create(ctx, out);
    for (int b = 0; b < 8 && !st; b++) {
        int lo[3], hi[3];
        for (int a = 0; a < 3; a++) {
            int mid = (n[a] - 1) / 2, up = (b >> a) & 1;
            lo[a] = up ? mid : 0;
            hi[a] = up ? n[a] - 1 : mid;
        }
        cvr_grid *blk = NULL;
        if ((st = cvr_grid_extract(ctx, g, lo, hi, &blk)) == CVR_OK) st = cvr_multiblock_add(ctx, *out, blk);
    }
    return st;
}

/* The child's work: method m (or the oracle), a case of the enum above, nviews views. */
static void run_case(int m, int kase, int nviews, result *res)
{
    const int multi = kase & 1, kept = kase < ONE_PER_CALL;
    memset(res, 0, sizeof *res);
    cvr_ctx *ctx = NULL;
    cvr_grid *g = NULL;
    cvr_multiblock *mb = NULL;
    cvr_tf *tf = NULL;
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    cvr_renderer *r = NULL;
    cvr__mb_renderer *mr = NULL;
    double wall[MAXVIEWS];
    if (cvr_ctx_create(&ctx) != CVR_OK) {
        snprintf(res->err, sizeof res->err, "no context");
        return;
    }
    const char *step = "grid";
    double rss0 = bench_status_bytes("VmRSS");
    if (load_grid(ctx, &g) != CVR_OK) goto fail;
    res->cells = (double)cvr_grid_num_cells(g);
    double lo[3], hi[3], smin, smax;
    cvr_grid_bounds(g, lo, hi);
    cvr_grid_scalar_range(g, &smin, &smax);
    if (multi) {
        step = "split";
        if (split8(ctx, g, &mb) != CVR_OK) goto fail;
        cvr_grid_destroy(g);
        g = NULL;
    }
    res->grid_bytes = bench_status_bytes("VmRSS") - rss0;
    step = "setup";
    if (cvr_tf_create_default(ctx, &tf) != CVR_OK) goto fail;
    cvr_tf_set_range(tf, smin, smax);
    if (m != ORACLE && (cvr_fb_create(ctx, W, H, CVR_FB_U8, &fb) != CVR_OK || cvr_raster_create(ctx, fb, &ra) != CVR_OK ||
                        cvr_raster_threads(ra, 1) != CVR_OK))
        goto fail;
    if (bench_reset_peak() != 0) {
        snprintf(res->err, sizeof res->err, "cannot reset VmHWM (/proc/self/clear_refs): %s", strerror(errno));
        goto out;
    }
    double base = bench_status_bytes("VmRSS");
    step = "renderer";
    if (m != ORACLE && kept && !multi &&
        (cvr_renderer_create(ctx, g, (cvr_method_id)m, &r) != CVR_OK || cvr_renderer_set_threads(r, 1) != CVR_OK))
        goto fail;
    if (m != ORACLE && kept && multi && cvr__mb_renderer_create(ctx, mb, (cvr_method_id)m, 1, &mr) != CVR_OK) goto fail;
    step = "view";
    for (int v = 0; v < nviews; v++) {
        cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
        vp.width = m == ORACLE ? ORACLE_W : W;
        vp.height = m == ORACLE ? ORACLE_H : H;
        vp.azimuth = views[v][0];
        vp.elevation = views[v][1];
        cvr_camera cam;
        if (cvr_camera_fit(ctx, &vp, lo, hi, &cam) != CVR_OK) goto fail;
        double w0 = bench_clock_s(CLOCK_PROCESS_CPUTIME_ID);
        cvr_status s;
        if (m == ORACLE) {
            cvr_raycast_opts o = CVR_RAYCAST_OPTS_INIT;
            o.threads = 1;
            o.unit_distance = 0.0;
            cvr_image img = {0};
            s = multi ? cvr_multiblock_raycast_render(ctx, mb, tf, &cam, &o, &img, NULL)
                      : cvr_raycast_render(ctx, g, tf, &cam, &o, &img, NULL);
            cvr_image_free(&img);
        } else {
            cvr_render_opts o = CVR_RENDER_OPTS_INIT;
            o.method = (cvr_method_id)m;
            cvr_fb_clear(fb, 0, 0, 0, 1);
            if (kase == EIGHT_PER_CALL) {
                s = cvr_renderer_draw_multiblock(ctx, mb, (cvr_method_id)m, tf, &o, &cam, 1, ra, NULL);
            } else if (kase == EIGHT_KEPT) {
                s = cvr__mb_renderer_set_view(mr, &cam, CVR_ORDER_BFSDFS);
                if (!s) s = cvr__mb_renderer_draw(mr, tf, &o, ra, NULL, NULL);
            } else {
                s = CVR_OK;
                if (kase == ONE_PER_CALL) {
                    s = cvr_renderer_create(ctx, g, (cvr_method_id)m, &r);
                    if (!s) s = cvr_renderer_set_threads(r, 1);
                }
                if (!s) s = cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS);
                if (!s) s = cvr_renderer_draw(r, tf, &o, ra, NULL);
                if (kase == ONE_PER_CALL) cvr_renderer_destroy(r), r = NULL;
            }
        }
        wall[v] = bench_clock_s(CLOCK_PROCESS_CPUTIME_ID) - w0;
        if (s != CVR_OK) goto fail;
    }
    res->peak_bytes = bench_status_bytes("VmHWM") - base;
    res->wall_s = bench_median(wall, nviews);
    res->ok = 1;
    goto out;
fail:
    snprintf(res->err, sizeof res->err, "%s: %s: %s", step, cvr_status_str(cvr_ctx_last_status(ctx)), cvr_ctx_errmsg(ctx));
out:
    cvr_renderer_destroy(r);
    cvr__mb_renderer_destroy(mr);
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
    cvr_tf_destroy(tf);
    cvr_multiblock_destroy(mb);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

/* run_case in a child (bench_forked); its result and the grid's label back; a child that dies is
 * an error row */
typedef struct mb_job {
    int m, kase, nviews;
} mb_job;

typedef struct mb_job_out {
    result r;
    char label[sizeof grid_label];
} mb_job_out;

static void run_job(void *arg, void *out)
{
    const mb_job *j = arg;
    mb_job_out *o = out;
    run_case(j->m, j->kase, j->nviews, &o->r);
    memcpy(o->label, grid_label, sizeof o->label);
}

static void run_forked(int m, int kase, int nviews, result *res)
{
    mb_job j = {m, kase, nviews};
    mb_job_out o;
    if (bench_forked(run_job, &j, &o, sizeof o, o.r.err, sizeof o.r.err) == 0)
        memcpy(grid_label, o.label, sizeof grid_label);
    *res = o.r;
}

int main(int argc, char **argv)
{
    int nviews = argc > 1 ? atoi(argv[1]) : 5;
    if (nviews < 1 || nviews > MAXVIEWS) {
        fprintf(stderr, "bench_multiblock: VIEWS must be 1..%d\n", MAXVIEWS);
        return 2;
    }
    const char *only = getenv("CVR_MB_ONLY");
    const char *rs = getenv("CVR_MB_ROUNDS"); /* e.g. 1 under callgrind */
    const int rounds = rs && *rs ? atoi(rs) : 0;
    if (rs && *rs && (rounds < 1 || rounds > 100)) {
        fprintf(stderr, "bench_multiblock: CVR_MB_ROUNDS must be 1..100\n");
        return 2;
    }
    char model[256];
    bench_cpu_model(model, sizeof model);
    printf("machine: %s, %ld cores\n", model, sysconf(_SC_NPROCESSORS_ONLN));
    printf("bench_multiblock: one grid vs the same cells as 8 blocks (2 x 2 x 2, point-matched); new view = median "
           "CPU time over %d views, 1 thread, best of %d rounds (the oracle %d); methods %dx%d u8, oracle %dx%d; peak = VmHWM - RSS after the grid "
           "(grid excluded); goal: 8 blocks <= %.2fx one grid in time and in memory\n",
           nviews, rounds > 0 ? rounds : ROUNDS, rounds > 0 ? rounds : ORACLE_ROUNDS, W, H, ORACLE_W, ORACLE_H, GOAL);
    int failed = 0, header = 0;
    /* the renderers kept (the goal's like for like: a cvr_renderer made once), then per call */
    for (int per_call = 0; per_call < 2; per_call++)
        for (int m = 0; m <= ORACLE; m++) {
            const char *name = m == ORACLE ? "oracle" : cvr_method_name((cvr_method_id)m);
            if (only && *only && strcmp(only, name)) continue;
            if (per_call && m == ORACLE) continue; /* the oracle has nothing to keep: one row */
            const int k1 = per_call ? ONE_PER_CALL : ONE_KEPT, k8 = per_call ? EIGHT_PER_CALL : EIGHT_KEPT;
            result one, eight;
            for (int round = 0; round < (rounds > 0 ? rounds : m == ORACLE ? ORACLE_ROUNDS : ROUNDS); round++) {
                result r1, r8;
                run_forked(m, k1, nviews, &r1);
                run_forked(m, k8, nviews, &r8);
                if (round == 0 || !r1.ok || (one.ok && r1.wall_s < one.wall_s)) one = r1;
                if (round == 0 || !r8.ok || (eight.ok && r8.wall_s < eight.wall_s)) eight = r8;
            }
            if (!header) {
                printf("grid: %s, %.0f cells; grid RSS one %.1f MB, 8 blocks %.1f MB\n", grid_label, one.cells,
                       one.grid_bytes / 1e6, eight.grid_bytes / 1e6);
                printf("%-12s %-8s %10s %10s %7s %-8s %10s %10s %7s %-8s\n", "method", "renderer", "one s", "8 blk s",
                       "ratio", "time", "one MB", "8 blk MB", "ratio", "memory");
                header = 1;
            }
            const char *how = m == ORACLE ? "-" : per_call ? "per call" : "kept";
            if (!one.ok || !eight.ok) {
                printf("%-12s %-8s FAILED: %s\n", name, how, !one.ok ? one.err : eight.err);
                failed = 1;
                continue;
            }
            double rt = eight.wall_s / one.wall_s, rm = eight.peak_bytes / (one.peak_bytes > 0 ? one.peak_bytes : 1.0);
            printf("%-12s %-8s %10.4f %10.4f %7.3f %-8s %10.2f %10.2f %7.3f %-8s\n", name, how, one.wall_s,
                   eight.wall_s, rt, rt <= GOAL ? "MET" : "NOT MET", one.peak_bytes / 1e6, eight.peak_bytes / 1e6, rm,
                   rm <= GOAL ? "MET" : "NOT MET");
        }
    return failed;
}
