/* bench_table1.c — the paper's Table 1 (section 6) for the depthless (2.1), faces-with-depth
 * (2.2), silhouette-splat (2.3) and incoherent-projection (2.4) methods, plus projected tetrahedra
 * (Shirley-Tuchman, no row in the paper; Williams reports about 15 s for a blunt-fin-sized grid): visibility sort, making data structures, single-pass rendering, on the blunt fin
 * (density) and LOx post (velocity magnitude) at 512 × 512, median over several views (each the
 * best of 3), with 1 and 2 raster threads, beside the paper's SGI VGX seconds. Synthetic grids of the same cell counts
 * stand in when the NASA files are absent. The multi-pass rows (section 3.2, --blend multipass)
 * for faces-depth and incoherent projection, each as render seconds, primitives and the ratio to
 * the single pass (the paper: three to four times), in three forms: cvr's default, the consistent
 * fit with rule B7 (two (SA, MSA) passes per cell, but ONE linear pass for a cell whose largest
 * vertex beta is below 0.125 in the 8-bit buffer: most thin cells, so about the primitives of
 * linear); the same fit with B7 switched off (the internal hook cvr__renderer_set_b7, rule H7 of
 * src/methods/renderer_hooks.h: two passes for every cell); and the paper's fit
 * (--multipass-fit paper: three passes per cell, two (ZERO, MSA) and one (SA, ONE)). */
#include "cvr.h"
#include "bench_util.h"
#include "methods/renderer_hooks.h" /* H7: B7 off (a static link reaches the internal hook) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/utsname.h>

#define W 512
#define H 512
#define NVIEWS 7

static const double views[NVIEWS][2] = {{30, 20}, {-60, 35}, {120, 10}, {200, -25}, {75, 60}, {-150, 5}, {10, -50}};

typedef struct paper_row { double sort, structures, render; } paper_row;
/* Table 1, CPU seconds on a uniprocessor SGI VGX: [grid][method]; structures < 0 means "—".
 * The paper never split splatting's structures from its rendering: its render column is both,
 * so our splat ratio for render divides by structures + render. */
#define NMETHODS 5
static const paper_row paper[2][NMETHODS] = {
    {{0.64, -1.0, 1.14}, {0.64, 6.63, 2.94}, {0.64, -1.0, 7.74}, {0.64, 37.56, 3.52}, {-1.0, -1.0, -1.0}},     /* blunt fin */
    {{1.65, -1.0, 3.02}, {1.65, 21.76, 10.99}, {1.65, -1.0, 22.98}, {1.65, 104.48, 13.70}, {-1.0, -1.0, -1.0}}, /* post */
};

/* Table 1's multi-pass rendering column: [grid][faces-depth, incoherent]. */
static const double paper_mp[2][2] = {{11.72, 12.05}, {39.76, 37.38}};

#define REPS 3 /* each view measured REPS times, the best kept, then the median over views */
#define MIN(a, b) ((a) < (b) ? (a) : (b))


static void machine(void)
{
    struct utsname u;
    char model[256];
    bench_cpu_model(model, sizeof model);
    if (uname(&u) == 0) printf("machine: %s %s, %s\n", u.sysname, u.machine, model);
    else printf("machine: %s\n", model);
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
    printf("note: %s absent or unreadable (%s); using synthetic %s (same cell count)\n", xyz,
           cvr_ctx_errmsg(ctx), spec);
    if (cvr_grid_synthetic(ctx, spec, &g) != CVR_OK) return NULL;
    snprintf(label, lsz, "%s [synthetic stand-in]", spec);
    return g;
}

int main(void)
{
    printf("Table 1 (Van Gelder & Wilhelms 1993): %dx%d, 8-bit framebuffer, default TF, median over %d views of the best of 3;\n"
           "wall-clock seconds here vs CPU seconds on the SGI VGX; 'x' = VGX time / ours (splat: the VGX\n"
           "render column is structures + render, so its render x divides by our structs + render).\n", W, H, NVIEWS);
    machine();
    cvr_ctx *ctx = NULL;
    if (cvr_ctx_create(&ctx) != CVR_OK) return 2;
    int fails = 0;
    for (int which = 0; which < 2; which++) {
        char label[256];
        cvr_grid *g = load(ctx, which, label, sizeof label);
        if (!g) {
            printf("skip: %s\n", cvr_ctx_errmsg(ctx));
            continue;
        }
        double lo[3], hi[3], smin, smax;
        cvr_grid_bounds(g, lo, hi);
        cvr_grid_scalar_range(g, &smin, &smax);
        cvr_tf *tf = NULL, *tf2 = NULL;
        /* the second transfer function of the re-render row: another ramp, normalized */
        const cvr_tf_point pts2[3] = {{0, 1, 0.5, 0, 0.2}, {0.5, 0.2, 0.2, 1, 1.5}, {1, 0, 1, 0.3, 0.6}};
        cvr_fb *fb = NULL;
        cvr_raster *ra = NULL;
        if (cvr_tf_create_default(ctx, &tf) != CVR_OK || cvr_tf_create(ctx, pts2, 3, 1, &tf2) != CVR_OK ||
            cvr_fb_create(ctx, W, H, CVR_FB_U8, &fb) != CVR_OK ||
            cvr_raster_create(ctx, fb, &ra) != CVR_OK) {
            printf("error: %s\n", cvr_ctx_errmsg(ctx));
            return 2;
        }
        cvr_tf_set_range(tf, smin, smax);
        printf("\n%s: %zu cells\n", label, cvr_grid_num_cells(g));
        printf("  %-12s %3s  %9s %9s %9s %9s   %-26s %s\n", "method", "thr", "sort", "structs", "render",
               "new view", "VGX sort/structs/render", "x (sort, structs, render)");
        for (int m = 0; m < NMETHODS; m++) {
            cvr_renderer *r = NULL;
            if (cvr_renderer_create(ctx, g, (cvr_method_id)m, &r) != CVR_OK) {
                printf("error: %s\n", cvr_ctx_errmsg(ctx));
                return 2;
            }
            for (int thr = 1; thr <= 2; thr++) {
                cvr_raster_threads(ra, thr);
                cvr_renderer_set_threads(r, thr); /* incoherent, tetra: per-view structure threads */
                double ts[NVIEWS], tb[NVIEWS], tr[NVIEWS], tn[NVIEWS], tt[NVIEWS], tm[3][NVIEWS];
                uint64_t prim1 = 0, primm[3] = {0, 0, 0}; /* primitives of the first view: single pass, MP1-MP3 */
                const int mp = m == CVR_METHOD_FACES_DEPTH || m == CVR_METHOD_INCOHERENT;
                for (int v = 0; v < NVIEWS; v++) {
                    ts[v] = tb[v] = tr[v] = tn[v] = tt[v] = tm[0][v] = tm[1][v] = tm[2][v] = 1e30;
                    for (int rep = 0; rep < REPS; rep++) { /* best of REPS per view (a noisy machine) */
                        cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
                        vp.width = W;
                        vp.height = H;
                        vp.azimuth = views[v][0];
                        vp.elevation = views[v][1];
                        cvr_camera cam;
                        cvr_camera_fit(ctx, &vp, lo, hi, &cam);
                        cvr_render_opts o = CVR_RENDER_OPTS_INIT;
                        o.method = (cvr_method_id)m;
                        o.variant = CVR_DEPTHLESS_ADDITIVE;
                        cvr_fb_clear(fb, 0, 0, 0, 1);
                        if (cvr_renderer_set_view(r, &cam, CVR_ORDER_BFSDFS) != CVR_OK ||
                            cvr_renderer_draw(r, tf, &o, ra, NULL) != CVR_OK) {
                            printf("error: %s\n", cvr_ctx_errmsg(ctx));
                            return 2;
                        }
                        cvr_render_timings t;
                        cvr_renderer_timings(r, &t);
                        ts[v] = MIN(ts[v], t.sort_s);
                        tb[v] = MIN(tb[v], t.structures_s);
                        tr[v] = MIN(tr[v], t.render_s);
                        tn[v] = MIN(tn[v], t.sort_s + t.structures_s + t.render_s);
                        if (v == 0) {
                            cvr_render_counters rc;
                            cvr_renderer_counters(r, &rc);
                            prim1 = rc.primitives;
                        }
                        /* the multi-pass rows: the same view redrawn as MP1 the consistent fit
                         * with rule B7 (the default), MP2 the same with B7 off (hook H7), MP3 the
                         * paper's fit (three passes per cell) */
                        for (int k = 0; k < 3 && mp; k++) {
                            cvr_render_opts om = o;
                            om.blend = CVR_BLEND_MULTIPASS;
                            om.multipass_fit = k == 2 ? CVR_MULTIPASS_PAPER : CVR_MULTIPASS_CONSISTENT;
                            cvr_fb_clear(fb, 0, 0, 0, 1);
                            cvr_status ds = cvr__renderer_set_b7(r, k != 1);
                            if (ds == CVR_OK) ds = cvr_renderer_draw(r, tf, &om, ra, NULL);
                            cvr_status bs = cvr__renderer_set_b7(r, 1);
                            if (ds != CVR_OK || bs != CVR_OK) {
                                printf("error: %s\n", cvr_ctx_errmsg(ctx));
                                return 2;
                            }
                            cvr_renderer_timings(r, &t);
                            tm[k][v] = MIN(tm[k][v], t.render_s);
                            if (v == 0) {
                                cvr_render_counters rc;
                                cvr_renderer_counters(r, &rc);
                                primm[k] = rc.primitives;
                            }
                        }
                        /* a transfer-function change: redraw without a new view (incoherent row) */
                        if (m == CVR_METHOD_INCOHERENT) {
                            cvr_tf_set_range(tf2, smin, smax);
                            cvr_fb_clear(fb, 0, 0, 0, 1);
                            if (cvr_renderer_draw(r, tf2, &o, ra, NULL) != CVR_OK) {
                                printf("error: %s\n", cvr_ctx_errmsg(ctx));
                                return 2;
                            }
                            cvr_renderer_timings(r, &t);
                            tt[v] = MIN(tt[v], t.render_s);
                        }
                    }
                }
                double ms = bench_median(ts, NVIEWS), mb = bench_median(tb, NVIEWS), mr = bench_median(tr, NVIEWS), mn = bench_median(tn, NVIEWS);
                const paper_row *p = &paper[which][m];
                char vgx[64], ratio[96];
                if (p->sort < 0) {
                    snprintf(vgx, sizeof vgx, "-");
                    snprintf(ratio, sizeof ratio, "-");
                } else if (p->structures < 0) {
                    /* splat: the paper's render includes its structures */
                    double ours = m == CVR_METHOD_SPLAT ? mb + mr : mr;
                    snprintf(vgx, sizeof vgx, "%.2f / - / %.2f", p->sort, p->render);
                    snprintf(ratio, sizeof ratio, "%.0fx, -, %.0fx", p->sort / ms, p->render / ours);
                } else {
                    snprintf(vgx, sizeof vgx, "%.2f / %.2f / %.2f", p->sort, p->structures, p->render);
                    snprintf(ratio, sizeof ratio, "%.0fx, %.0fx, %.0fx", p->sort / ms, p->structures / mb, p->render / mr);
                }
                printf("  %-12s %3d  %9.4f %9.4f %9.4f %9.4f   %-26s %s\n", cvr_method_name((cvr_method_id)m), thr,
                       ms, mb, mr, mn, vgx, ratio);
                if (mp) {
                    static const char *const mp_name[3] = {"consistent, B7 (default)", "consistent, B7 off",
                                                           "paper's fit"};
                    const double vgx_mp = paper_mp[which][m == CVR_METHOD_INCOHERENT];
                    printf("  %-12s %3d  multi-pass (VGX %.2f s, multi/single %.2f); primitives: single pass %llu\n",
                           cvr_method_name((cvr_method_id)m), thr, vgx_mp, vgx_mp / p->render,
                           (unsigned long long)prim1);
                    for (int k = 0; k < 3; k++) {
                        double mm = bench_median(tm[k], NVIEWS);
                        printf("  %-12s %3d    %-26s render %9.4f s  multi/single %.2f  primitives %llu (x%.2f)\n", "",
                               thr, mp_name[k], mm, mm / mr, (unsigned long long)primm[k],
                               prim1 ? (double)primm[k] / (double)prim1 : 0.0);
                    }
                }
                /* The targets, blunt fin, single-threaded. */
                if (m == CVR_METHOD_INCOHERENT) {
                    double mt = bench_median(tt, NVIEWS);
                    printf("  %-12s %3d  re-render after a transfer-function change %.4f s\n", "incoherent", thr, mt);
                    /* The targets, blunt fin, both cores. */
                    if (which == 0 && thr == 2 && strstr(label, "synthetic") == NULL) {
                        int ok1 = mn < 0.090, ok2 = mt < 0.040;
                        fails += !ok1 + !ok2;
                        printf("  target: incoherent new view (sort + structures + render) %.4f s < 0.090 s: %s\n", mn,
                               ok1 ? "met" : "NOT MET");
                        printf("  target: incoherent re-render after a TF change %.4f s < 0.040 s: %s\n", mt,
                               ok2 ? "met" : "NOT MET");
                    }
                }
                if (which == 0 && thr == 1 && m <= CVR_METHOD_FACES_DEPTH && strstr(label, "synthetic") == NULL) {
                    double lim = m == 0 ? 0.033 : 0.150;
                    int ok = mn < lim;
                    fails += !ok;
                    printf("  target: %s new view (sort%s + render) %.4f s < %.3f s: %s\n",
                           cvr_method_name((cvr_method_id)m), m ? " + structures" : "", mn, lim, ok ? "met" : "NOT MET");
                    if (m == 0) printf("  target: visibility sort %.4f s < 0.005 s: %s\n", ms, ms < 0.005 ? "met" : "NOT MET");
                }
            }
            cvr_renderer_destroy(r);
        }
        cvr_raster_destroy(ra);
        cvr_fb_destroy(fb);
        cvr_tf_destroy(tf);
        cvr_tf_destroy(tf2);
        cvr_grid_destroy(g);
    }
    if (fails) printf("\n%d target(s) not met (reported, not a failure of the benchmark)\n", fails);
    cvr_ctx_destroy(ctx);
    return 0;
}
