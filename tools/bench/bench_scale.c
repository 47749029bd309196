/* bench_scale.c — issue 16 "Scale": how each method's new-view time and memory grow with the
 * grid. Synthetic warped grids of growing size (33^3 = 35,937 cells up to 200^3 = 8 M cells) and
 * the three NASA grids (blunt fin, LOx post, combustor; skipped with a line when absent), for the
 * five projection methods and the oracle. Per case, in a child process of its own (fork: a clean
 * peak, and a case that dies cannot take the others with it):
 *   - new view = sort + per-view structures + render (the methods at 512 x 512, default TF; the
 *     oracle's render at 128 x 128), 1 raster thread, 1 structure thread; the median over a few
 *     views of the process CPU time (CLOCK_PROCESS_CPUTIME_ID) and of the wall time;
 *   - peak memory = the high-water RSS (VmHWM, reset through /proc/self/clear_refs after the grid,
 *     framebuffer and transfer function exist) minus the RSS at that point: what the renderer (or
 *     the raycaster) allocates at creation and for its views, excluding the grid itself (given
 *     apart, as grid B/cell); "create B/cell" is the high-water mark right after creation.
 * Prints a table (the machine named), each method's growth of per-cell CPU time from the
 * smallest to the largest synthetic grid (goal <= 1.5x) and incoherent's bytes per cell (goal
 * < 400), and writes scale.csv, time_per_cell.svg and bytes_per_cell.svg (log-log, one series per
 * method) under OUTDIR (default $CVR_BUILD/bench/scale).
 *
 * usage: bench_scale [--full] [OUTDIR]
 *   without --full (what `make bench` runs): the two smallest sizes and the NASA grids only;
 *   --full (`make bench-scale`): every size up to CVR_SCALE_MAX_CELLS (default 1,000,000 cells,
 *   about 4 minutes; CVR_SCALE_MAX_CELLS=8000000 for the goal's range, about 12 minutes).
 *   CVR_SCALE_ONLY=NAME (one method, or oracle) and CVR_SCALE_MIN_CELLS=N: a subset, to rerun a case.
 *   max_view_bytes is raised to half the physical memory where that is above the default 4 GiB
 *   (incoherent's arenas at 8 M cells ask for 4.6 GB, counted by capacity).
 *   CVR_SCALE_VIEWS: views per case up to 1 M cells (default 3; one view above). CVR_DATA: the NASA files (default ../shared/data). */
#include "cvr.h"
#include "bench_util.h"
#include "study/plot_svg.h"
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define W 512
#define H 512
#define ORACLE_W 128
#define ORACLE_H 128
#define MAXVIEWS 7
#define NCASES (CVR_METHOD_COUNT + 1) /* the methods, then the oracle */
#define ORACLE CVR_METHOD_COUNT

static const double views[MAXVIEWS][2] = {{30, 20}, {-60, 35}, {120, 10}, {200, -25}, {75, 60}, {-150, 5}, {10, -50}};

/* cells per axis of the synthetic sizes: 35,937 / 125,000 / 1,000,000 / 3,375,000 / 8,000,000 */
static const int sizes[] = {33, 50, 100, 150, 200};
#define NSIZES ((int)(sizeof sizes / sizeof sizes[0]))

typedef struct grid_case {
    char label[64];
    char synth[64]; /* synthetic spec, or "" for a NASA grid */
    const char *base; /* NASA file base name */
    int function;
} grid_case;

typedef struct result {
    int ok;
    double cells;
    double cpu_s, wall_s;               /* new view, medians over the views */
    double sort_s, structures_s, render_s; /* the library's own split (wall), medians */
    double load_cpu_s;                  /* renderer / raycaster creation, CPU */
    double peak_bytes, grid_bytes;
    double inst_bytes;                  /* the part of the peak reached by creation alone */
    char err[200];
} result;

static void machine(void)
{
    char model[256];
    bench_cpu_model(model, sizeof model);
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    double mem = (double)sysconf(_SC_PHYS_PAGES) * (double)sysconf(_SC_PAGESIZE);
    printf("machine: %s, %ld cores, %.1f GiB memory\n", model, cores, mem / (1024.0 * 1024.0 * 1024.0));
}

static cvr_status load_grid(cvr_ctx *ctx, const grid_case *gc, cvr_grid **g)
{
    if (gc->synth[0]) return cvr_grid_synthetic(ctx, gc->synth, g);
    const char *dir = getenv("CVR_DATA");
    if (!dir || !*dir) dir = "../shared/data";
    char xyz[1024], q[1024];
    snprintf(xyz, sizeof xyz, "%s/%sxyz.bin", dir, gc->base);
    snprintf(q, sizeof q, "%s/%sq.bin", dir, gc->base);
    cvr_plot3d_opts po = CVR_PLOT3D_OPTS_INIT;
    po.function = gc->function;
    return cvr_plot3d_load(ctx, xyz, q, &po, g);
}

/* max_view_bytes of the benchmark: the library's default, or half the physical memory if more */
static uint64_t bench_view_bytes(void)
{
    long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
    uint64_t half = pages > 0 && page > 0 ? (uint64_t)pages * (uint64_t)page / 2 : 0;
    return half > CVR_LIMIT_DEFAULT_VIEW_BYTES ? half : CVR_LIMIT_DEFAULT_VIEW_BYTES;
}

/* The child's work: one grid, one method (or the oracle), nviews views. */
static void run_case(const grid_case *gc, int m, int nviews, result *res)
{
    memset(res, 0, sizeof *res);
    cvr_ctx *ctx = NULL;
    cvr_grid *g = NULL;
    cvr_tf *tf = NULL;
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    cvr_renderer *r = NULL;
    cvr_raycaster *rc = NULL;
    if (cvr_ctx_create(&ctx) != CVR_OK) {
        snprintf(res->err, sizeof res->err, "no context");
        return;
    }
    /* The default max_view_bytes (4 GiB) refuses incoherent's arenas at 8 M cells; this benchmark
     * allows half the physical memory where that is more (printed at the start). */
    cvr_limits lim = {0, 0, 0, 0, bench_view_bytes()};
    cvr_ctx_set_limits(ctx, &lim);
    double rss0 = bench_status_bytes("VmRSS");
    const char *step = "grid";
    if (load_grid(ctx, gc, &g) != CVR_OK) goto fail;
    res->cells = (double)cvr_grid_num_cells(g);
    res->grid_bytes = bench_status_bytes("VmRSS") - rss0;
    double lo[3], hi[3], smin, smax;
    cvr_grid_bounds(g, lo, hi);
    cvr_grid_scalar_range(g, &smin, &smax);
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
    double c0 = bench_clock_s(CLOCK_PROCESS_CPUTIME_ID);
    step = m == ORACLE ? "raycaster" : "renderer";
    if (m == ORACLE) {
        if (cvr_raycaster_create(ctx, g, &rc) != CVR_OK) goto fail;
    } else if (cvr_renderer_create(ctx, g, (cvr_method_id)m, &r) != CVR_OK || cvr_renderer_set_threads(r, 1) != CVR_OK)
        goto fail;
    res->load_cpu_s = bench_clock_s(CLOCK_PROCESS_CPUTIME_ID) - c0;
    res->inst_bytes = bench_status_bytes("VmHWM") - base;
    double cpu[MAXVIEWS], wall[MAXVIEWS], ts[MAXVIEWS], tb[MAXVIEWS], tr[MAXVIEWS];
    step = "view";
    for (int v = 0; v < nviews; v++) {
        cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
        vp.width = m == ORACLE ? ORACLE_W : W;
        vp.height = m == ORACLE ? ORACLE_H : H;
        vp.azimuth = views[v][0];
        vp.elevation = views[v][1];
        cvr_camera cam;
        if (cvr_camera_fit(ctx, &vp, lo, hi, &cam) != CVR_OK) goto fail;
        if (m == ORACLE) {
            cvr_raycast_opts o = CVR_RAYCAST_OPTS_INIT;
            o.threads = 1;
            o.unit_distance = 0.0;
            cvr_image img = {0};
            cvr_raycast_stats st;
            double w0 = bench_clock_s(CLOCK_MONOTONIC), p0 = bench_clock_s(CLOCK_PROCESS_CPUTIME_ID);
            cvr_status s = cvr_raycaster_render(ctx, rc, tf, &cam, &o, &img, &st);
            cpu[v] = bench_clock_s(CLOCK_PROCESS_CPUTIME_ID) - p0;
            wall[v] = bench_clock_s(CLOCK_MONOTONIC) - w0;
            cvr_image_free(&img);
            if (s != CVR_OK) goto fail;
            ts[v] = tb[v] = 0.0;
            tr[v] = wall[v];
        } else {
            cvr_render_opts o = CVR_RENDER_OPTS_INIT;
            o.method = (cvr_method_id)m;
            cvr_fb_clear(fb, 0, 0, 0, 1);
            double w0 = bench_clock_s(CLOCK_MONOTONIC), p0 = bench_clock_s(CLOCK_PROCESS_CPUTIME_ID);
            if (cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS) != CVR_OK || cvr_renderer_draw(r, tf, &o, ra, NULL) != CVR_OK)
                goto fail;
            cpu[v] = bench_clock_s(CLOCK_PROCESS_CPUTIME_ID) - p0;
            wall[v] = bench_clock_s(CLOCK_MONOTONIC) - w0;
            cvr_render_timings t;
            cvr_renderer_timings(r, &t);
            ts[v] = t.sort_s;
            tb[v] = t.structures_s;
            tr[v] = t.render_s;
        }
    }
    res->peak_bytes = bench_status_bytes("VmHWM") - base;
    res->cpu_s = bench_median(cpu, nviews);
    res->wall_s = bench_median(wall, nviews);
    res->sort_s = bench_median(ts, nviews);
    res->structures_s = bench_median(tb, nviews);
    res->render_s = bench_median(tr, nviews);
    res->ok = 1;
    goto out;
fail:
    snprintf(res->err, sizeof res->err, "%s: %s: %s", step, cvr_status_str(cvr_ctx_last_status(ctx)), cvr_ctx_errmsg(ctx));
out:
    cvr_renderer_destroy(r);
    cvr_raycaster_destroy(rc);
    cvr_raster_destroy(ra);
    cvr_fb_destroy(fb);
    cvr_tf_destroy(tf);
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
}

/* run_case in a child (bench_forked); a child that dies is an error row */
typedef struct scale_job {
    const grid_case *gc;
    int m, nviews;
} scale_job;

static void run_job(void *arg, void *out)
{
    const scale_job *j = arg;
    run_case(j->gc, j->m, j->nviews, out);
}

static void run_forked(const grid_case *gc, int m, int nviews, result *res)
{
    scale_job j = {gc, m, nviews};
    bench_forked(run_job, &j, res, sizeof *res, res->err, sizeof res->err);
}

/* the views of a case: nviews up to 1 M cells, one above (CPU seconds per view are then long
 * and steady, and the full run stays within minutes) */
static int views_for(const grid_case *gc, int nviews)
{
    int n = 0;
    if (gc->synth[0] && sscanf(gc->synth, "warped:%d", &n) == 1 && (double)(n - 1) * (n - 1) * (n - 1) > 1.0e6) return 1;
    return nviews;
}

static const char *case_name(int m) { return m == ORACLE ? "oracle" : cvr_method_name((cvr_method_id)m); }

static int mkdir_p(const char *path)
{
    char tmp[1024];
    snprintf(tmp, sizeof tmp, "%s", path);
    for (char *p = tmp + 1; *p; p++)
        if (*p == '/') {
            *p = '\0';
            if (mkdir(tmp, 0777) != 0 && errno != EEXIST) return -1;
            *p = '/';
        }
    return mkdir(tmp, 0777) != 0 && errno != EEXIST ? -1 : 0;
}

int main(int argc, char **argv)
{
    int full = 0;
    const char *outdir = NULL;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--full") == 0) full = 1;
        else if (argv[i][0] == '-') {
            fprintf(stderr, "usage: bench_scale [--full] [OUTDIR]\n");
            return 2;
        } else outdir = argv[i];
    }
    char outbuf[1024];
    if (!outdir) {
        const char *b = getenv("CVR_BUILD");
        snprintf(outbuf, sizeof outbuf, "%s/bench/scale", b && *b ? b : "build");
        outdir = outbuf;
    }
    double max_cells = 1.0e6; /* the 8 M goal range is opt-in: about 12 minutes on a 2-core EPYC */
    const char *e = getenv("CVR_SCALE_MAX_CELLS");
    if (e && *e) max_cells = strtod(e, NULL);
    int nviews = 3;
    e = getenv("CVR_SCALE_VIEWS");
    if (e && *e) nviews = atoi(e);
    if (nviews < 1) nviews = 1;
    if (nviews > MAXVIEWS) nviews = MAXVIEWS;

    /* the grids: synthetic sizes, then the NASA grids */
    grid_case grids[NSIZES + 3];
    int ng = 0, nsynth = 0;
    for (int i = 0; i < NSIZES; i++) {
        double cells = (double)sizes[i] * sizes[i] * sizes[i];
        if (!full && i >= 2) break;
        if (full && cells > max_cells && i > 0) break;
        grid_case *gc = &grids[ng++];
        memset(gc, 0, sizeof *gc);
        snprintf(gc->label, sizeof gc->label, "warped %d^3", sizes[i]);
        snprintf(gc->synth, sizeof gc->synth, "warped:%dx%dx%d", sizes[i] + 1, sizes[i] + 1, sizes[i] + 1);
        nsynth++;
    }
    static const struct { const char *label, *base; int fn; } nasa[3] = {
        {"blunt fin", "bluntfin", 100}, {"LOx post", "post", 153}, {"combustor", "comb", 100}};
    const char *dir = getenv("CVR_DATA");
    if (!dir || !*dir) dir = "../shared/data";
    for (int i = 0; i < 3; i++) {
        char xyz[1024];
        snprintf(xyz, sizeof xyz, "%s/%sxyz.bin", dir, nasa[i].base);
        if (access(xyz, R_OK) != 0) {
            printf("skip: %s (%s absent; set CVR_DATA)\n", nasa[i].label, xyz);
            continue;
        }
        grid_case *gc = &grids[ng++];
        memset(gc, 0, sizeof *gc);
        snprintf(gc->label, sizeof gc->label, "%s", nasa[i].label);
        gc->base = nasa[i].base;
        gc->function = nasa[i].fn;
    }

    printf("Scale (issue 16): new view = sort + structures + render, methods at %dx%d, oracle at %dx%d, 1 thread,\n"
           "median of %d view%s (1 view above 1 M cells); CPU = process CPU time; sort, structs, render: the library's\n"
           "wall-clock split; peak = VmHWM - RSS before the renderer (grid excluded; grid B/cell apart).\n",
           W, H, ORACLE_W, ORACLE_H, nviews, nviews > 1 ? "s" : "");
    printf("%s run: %s\n", full ? "full" : "short", full ? "every size up to CVR_SCALE_MAX_CELLS" : "two sizes (bench_scale --full for all)");
    machine();
    printf("max_view_bytes: %.2f GiB (the library's default 4 GiB, or half the physical memory if more)\n",
           (double)bench_view_bytes() / (1024.0 * 1024.0 * 1024.0));
    const char *only = getenv("CVR_SCALE_ONLY");
    double min_cells = 0;
    e = getenv("CVR_SCALE_MIN_CELLS");
    if (e && *e) min_cells = strtod(e, NULL);
    if ((only && *only) || min_cells > 0)
        printf("subset: CVR_SCALE_ONLY=%s CVR_SCALE_MIN_CELLS=%.0f (the goal lines need the full set)\n", only ? only : "",
               min_cells);
    if (mkdir_p(outdir) != 0) {
        fprintf(stderr, "bench_scale: cannot create %s: %s\n", outdir, strerror(errno));
        return 2;
    }
    char path[1100];
    snprintf(path, sizeof path, "%s/scale.csv", outdir);
    FILE *csv = fopen(path, "w");
    if (!csv) {
        fprintf(stderr, "bench_scale: cannot write %s: %s\n", path, strerror(errno));
        return 2;
    }
    fprintf(csv, "grid,cells,method,views,new_view_cpu_s,new_view_wall_s,ns_per_cell_cpu,ns_per_cell_wall,sort_s,"
                 "structures_s,render_s,load_cpu_s,peak_bytes,bytes_per_cell,create_bytes_per_cell,grid_bytes_per_cell\n");

    static result res[NSIZES + 3][NCASES];
    printf("\n%-14s %9s %-12s %10s %9s %9s %8s %8s %8s %9s %9s %8s %8s %7s\n", "grid", "cells", "method", "new view", "ns/cell",
           "ns/cell", "sort", "structs", "render", "load", "peak", "B/cell", "create", "grid");
    printf("%-14s %9s %-12s %10s %9s %9s %8s %8s %8s %9s %9s %8s %8s %7s\n", "", "", "", "CPU s", "CPU", "wall", "wall s", "wall s", "wall s",
           "CPU s", "MB", "", "B/cell", "B/cell");
    for (int gi = 0; gi < ng; gi++) {
        for (int m = 0; m < NCASES; m++) {
            result *r = &res[gi][m];
            if (only && *only && strcmp(only, case_name(m)) != 0) continue;
            if (grids[gi].synth[0] && min_cells > 0 && (double)sizes[gi] * sizes[gi] * sizes[gi] < min_cells) continue;
            run_forked(&grids[gi], m, views_for(&grids[gi], nviews), r);
            if (!r->ok) {
                printf("%-14s %9s %-12s error: %s\n", grids[gi].label, "-", case_name(m), r->err);
                fprintf(csv, "%s,,%s,%d,,,,,,,,,,,,\n", grids[gi].label, case_name(m), views_for(&grids[gi], nviews));
                continue;
            }
            double c = r->cells;
            printf("%-14s %9.0f %-12s %10.4f %9.1f %9.1f %8.4f %8.4f %8.4f %9.4f %9.1f %8.1f %8.1f %7.1f\n", grids[gi].label, c,
                   case_name(m), r->cpu_s, 1e9 * r->cpu_s / c, 1e9 * r->wall_s / c, r->sort_s, r->structures_s, r->render_s,
                   r->load_cpu_s, r->peak_bytes / 1e6, r->peak_bytes / c, r->inst_bytes / c, r->grid_bytes / c);
            fprintf(csv, "%s,%.0f,%s,%d,%.6f,%.6f,%.3f,%.3f,%.6f,%.6f,%.6f,%.6f,%.0f,%.2f,%.2f,%.2f\n", grids[gi].label, c,
                    case_name(m), views_for(&grids[gi], nviews), r->cpu_s, r->wall_s, 1e9 * r->cpu_s / c, 1e9 * r->wall_s / c, r->sort_s,
                    r->structures_s, r->render_s, r->load_cpu_s, r->peak_bytes, r->peak_bytes / c, r->inst_bytes / c,
                    r->grid_bytes / c);
            fflush(csv);
        }
    }
    fclose(csv);
    printf("\nwrote %s\n", path);

    /* goals: per-cell CPU time growth from the smallest to the largest synthetic grid */
    int last = nsynth - 1;
    if (nsynth >= 2) {
        printf("\nper-cell CPU time, %s (%.0f cells) / %s (%.0f cells), goal <= 1.5x:\n", grids[last].label,
               (double)sizes[last] * sizes[last] * sizes[last], grids[0].label, (double)sizes[0] * sizes[0] * sizes[0]);
        for (int m = 0; m < NCASES; m++) {
            const result *a = &res[0][m], *b = &res[last][m];
            if (!a->ok || !b->ok) {
                printf("  %-12s not measured\n", case_name(m));
                continue;
            }
            double ratio = (b->cpu_s / b->cells) / (a->cpu_s / a->cells);
            printf("  %-12s %.2fx  %s\n", case_name(m), ratio, ratio <= 1.5 ? "met" : "NOT MET");
        }
        /* the same from 1 M cells, where the image's fixed per-pixel cost no longer weighs */
        if (last > 2) {
            printf("per-cell CPU time, %s / %s (fixed per-image costs negligible at both):\n", grids[last].label, grids[2].label);
            for (int m = 0; m < NCASES; m++)
                if (res[2][m].ok && res[last][m].ok)
                    printf("  %-12s %.2fx\n", case_name(m),
                           (res[last][m].cpu_s / res[last][m].cells) / (res[2][m].cpu_s / res[2][m].cells));
        }
        if (grids[last].synth[0] && sizes[last] < 200)
            printf("  (largest size below 8 M cells: CVR_SCALE_MAX_CELLS=8000000 make bench-scale for the goal's range)\n");
    }
    printf("\nincoherent peak bytes per cell, goal < 400:\n");
    for (int gi = 0; gi < ng; gi++) {
        const result *r = &res[gi][CVR_METHOD_INCOHERENT];
        if (r->ok)
            printf("  %-14s %9.0f cells  %6.1f B/cell  %s\n", grids[gi].label, r->cells, r->peak_bytes / r->cells,
                   r->peak_bytes / r->cells < 400 ? "met" : "NOT MET");
    }

    /* the log-log plots over the synthetic sizes, one series per method and the oracle */
    double xs[NCASES][NSIZES], yt[NCASES][NSIZES], ym[NCASES][NSIZES];
    cvr__plot_series st[NCASES], sm[NCASES];
    for (int m = 0; m < NCASES; m++) {
        for (int i = 0; i < nsynth; i++) {
            const result *r = &res[i][m];
            xs[m][i] = r->ok ? r->cells : NAN;
            yt[m][i] = r->ok ? 1e9 * r->cpu_s / r->cells : NAN;
            ym[m][i] = r->ok ? r->peak_bytes / r->cells : NAN;
        }
        st[m].name = sm[m].name = case_name(m);
        st[m].n = sm[m].n = (size_t)nsynth;
        st[m].x = sm[m].x = xs[m];
        st[m].y = yt[m];
        sm[m].y = ym[m];
    }
    cvr_ctx *ctx = NULL;
    if (cvr_ctx_create(&ctx) != CVR_OK) return 2;
    cvr__plot p = {0};
    p.xlog = p.ylog = 1;
    p.xlabel = "cells (warped N^3)";
    p.caption = full ? "bench_scale --full (make bench-scale); methods 512x512, oracle 128x128, 1 thread"
                     : "bench_scale (short run); methods 512x512, oracle 128x128, 1 thread";
    p.title = "New-view CPU time per cell (sort + structures + render)";
    p.ylabel = "ns per cell (CPU)";
    int bad = 0;
    snprintf(path, sizeof path, "%s/time_per_cell.svg", outdir);
    if (cvr__plot_svg_write(ctx, path, &p, st, NCASES) != CVR_OK) bad = 1, fprintf(stderr, "bench_scale: %s\n", cvr_ctx_errmsg(ctx));
    else printf("wrote %s\n", path);
    p.title = "Peak memory per cell (renderer or raycaster, grid excluded)";
    p.ylabel = "bytes per cell";
    snprintf(path, sizeof path, "%s/bytes_per_cell.svg", outdir);
    if (cvr__plot_svg_write(ctx, path, &p, sm, NCASES) != CVR_OK) bad = 1, fprintf(stderr, "bench_scale: %s\n", cvr_ctx_errmsg(ctx));
    else printf("wrote %s\n", path);
    cvr_ctx_destroy(ctx);
    return bad ? 2 : 0;
}
