/* cmd_order.c — `cvr order`: the visibility order of a grid's cells for one view (paper
 * section 3.1), BFS+DFS or the centroid sort, its time, cycles, and with --verify faces the
 * violations over every shared face (the order's own test), with --verify rays those on the
 * pixel-centre rays (an independent check, src/order/order_rays.c). */
#define _GNU_SOURCE
#include "cli_view.h"
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

void help_order(FILE *out)
{
    fprintf(out,
            "usage: cvr order (--xyz FILE [--q FILE] [--function N] | --grid NAME[:NIxNJxNK])\n"
            "                 [view options] [--order bfsdfs|centroid] [--verify [faces|rays]] [--json]\n"
            "                 [--tf FILE [--preset NAME]] [--unit-distance U] [--opacity S] [--intensity S]\n\n"
            "Orders the grid's unblanked cells back to front for the view: bfsdfs is the paper's\n"
            "breadth-first + depth-first topological sort of the 'immediately occludes' relation\n"
            "(section 3.1), centroid a cell-centre depth sort (VTK's baseline). Prints the number of\n"
            "cells, the time of the sort in milliseconds and the cycles found (bfsdfs), and with\n"
            "--verify the violations it finds.\n\n" CLI_GRID_HELP CLI_VIEW_HELP
            "other:\n"
            "  --order M        bfsdfs (default) or centroid\n"
            "  --verify faces   (or --verify alone) every shared face whose occluding cell is drawn\n"
            "                   first; fast, but it is the order's own face test, so a BFS+DFS order\n"
            "                   without cycles passes it by construction\n"
            "  --verify rays    independent of the order's code: the rays through the pixel centres\n"
            "                   (--size), each cell cut into the oracle's six tetrahedra; every pair\n"
            "                   of cells on one ray whose nearer cell is drawn first is a violation;\n"
            "                   prints pairs checked, violations, pixels affected and the largest\n"
            "                   change they can make to a pixel, |a_A a_B (c_A - c_B)| summed (with\n"
            "                   the cells' values on the ray, and as a bound over their scalar ranges)\n"
            "  --tf FILE, --preset NAME, --unit-distance U, --opacity S, --intensity S\n"
            "                   with --verify rays: the optics of those alphas and colours, as cvr\n"
            "                   render takes them (defaults as cvr render's)\n"
            "  --json           one JSON object instead of lines\n" CLI_LIMITS_HELP "\n"
            "exit status: 0 ok, 1 --verify found violations, 2 usage or input error\n");
}

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

int cmd_order(int argc, char **argv)
{
    static const struct option longopts[] = {CLI_GRID_LONGOPTS,
                                             CLI_VIEW_LONGOPTS,
                                             {"order", required_argument, 0, 'o'},
                                             {"verify", optional_argument, 0, 'v'},
                                             {"tf", required_argument, 0, 't'},
                                             CLI_TF_LONGOPTS,
                                             {"unit-distance", required_argument, 0, 'u'},
                                             {"opacity", required_argument, 0, 'a'},
                                             {"intensity", required_argument, 0, 'i'},
                                             {"json", no_argument, 0, 'j'},
                                             {"help", no_argument, 0, 'h'},
                                             CLI_LIMITS_LONGOPTS,
                                             {0, 0, 0, 0}};
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    cli_grid_args ga = CLI_GRID_ARGS_INIT;
    cvr_order_method method = CVR_ORDER_BFSDFS;
    int verify = 0, json = 0, c; /* verify: 0 none, 1 faces, 2 rays */
    const char *tfpath = NULL, *preset = NULL;
    double unit = 0.0, opacity = 1.0, intensity = 1.0;
    int set_optics = 0;
    /* OC1: `--verify faces|rays` as two words: the word is taken here (getopt would move it) */
    char **av = malloc(((size_t)argc + 1) * sizeof *av);
    if (!av) {
        cli_error("order", "out of memory");
        return 2;
    }
    int ac = 0, ended = 0; /* ended: past "--", where no word is an option (O4 of cli_opts.c) */
    for (int k = 0; k < argc; k++) {
        av[ac++] = argv[k];
        ended |= !strcmp(argv[k], "--");
        if (ended) continue;
        if (!strcmp(argv[k], "--verify") && k + 1 < argc && (!strcmp(argv[k + 1], "faces") || !strcmp(argv[k + 1], "rays"))) {
            verify = !strcmp(argv[k + 1], "rays") ? 2 : 1;
            k++;
        }
    }
    av[ac] = NULL;
    argc = ac;
    argv = av;
    optind = 1;
    opterr = 0;
    while ((c = cli_getopt("order", argc, argv, "", longopts, NULL)) != -1) {
        int r = cli_view_option("order", c, optarg, &vp);
        if (!r) r = cli_grid_option("order", c, optarg, &ga);
        if (!r) r = cli_limits_option("order", c, optarg);
        if (r < 0) {
            free(av);
            return 2;
        }
        if (r > 0) continue;
        switch (c) {
        case 'o':
            if (!strcmp(optarg, "bfsdfs")) method = CVR_ORDER_BFSDFS;
            else if (!strcmp(optarg, "centroid")) method = CVR_ORDER_CENTROID;
            else {
                cli_error("order", "--order: expected bfsdfs or centroid, got '%s'", optarg);
                free(av);
                return 2;
            }
            break;
        case 'v':
            if (optarg && !strcmp(optarg, "rays")) verify = 2;
            else if (optarg && !strcmp(optarg, "faces")) verify = 1;
            else if (optarg) {
                cli_error("order", "--verify: expected faces or rays, got '%s'", optarg);
                free(av);
                return 2;
            } else if (!verify) verify = 1;
            break;
        case 't': tfpath = optarg; set_optics = 1; break;
        case CLI_OPT_PRESET: preset = optarg; set_optics = 1; break;
        case 'u':
        case 'a':
        case 'i': {
            double v;
            if (cli_parse_double("order", c == 'u' ? "--unit-distance" : c == 'a' ? "--opacity" : "--intensity", optarg, &v)) {
                free(av);
                return 2;
            }
            if (c == 'u' ? !(v > 0.0) : !(v >= 0.0)) {
                cli_error("order", "%s: must be %s, got '%s'", c == 'u' ? "--unit-distance" : c == 'a' ? "--opacity" : "--intensity",
                          c == 'u' ? "> 0" : ">= 0", optarg);
                free(av);
                return 2;
            }
            *(c == 'u' ? &unit : c == 'a' ? &opacity : &intensity) = v;
            set_optics = 1;
            break;
        }
        case 'j': json = 1; break;
        case 'h':
            help_order(stdout);
            free(av);
            return 0;
        default:
            free(av);
            return cli_unhandled("order", c);
        }
    }
    if (optind < argc) {
        cli_error("order", "unexpected argument '%s'", argv[optind]);
        free(av);
        return 2;
    }
    free(av);
    if (set_optics && verify != 2) {
        cli_error("order", "--tf, --preset, --unit-distance, --opacity and --intensity apply with --verify rays only");
        return 2;
    }
    cvr_grid *g = NULL;
    if (cli_load_grid_args("order", &ga, &g)) return 2;
    cvr_camera cam;
    if (cli_fit_camera("order", g, &vp, &cam)) {
        cvr_grid_destroy(g);
        return 2;
    }
    cvr_ctx *ctx = NULL;
    cvr_order *o = NULL;
    cvr_tf *tf = NULL;
    int rc = 2;
    if (cli_ctx_create_tracked(&ctx)) {
        cli_error("order", "out of memory");
        goto done;
    }
    if (cvr_order_create(ctx, g, &o)) {
        cli_error("order", "%s", cvr_ctx_errmsg(ctx));
        goto done;
    }
    double t0 = now_ms();
    if (cvr_order_compute(o, &cam, method, NULL)) {
        cli_error("order", "%s", cvr_ctx_errmsg(ctx));
        goto done;
    }
    double ms = now_ms() - t0;
    size_t n, viol = 0, faces = 0;
    const uint32_t *cells = cvr_order_cells(o, &n);
    uint32_t cyc[16];
    size_t ncyc = cvr_order_cycles(o, cyc, 16);
    size_t shown = ncyc * 2 < 16 ? ncyc * 2 : 16;
    if (verify == 1 && cvr_order_verify(ctx, g, &cam, cells, n, &viol, &faces)) {
        cli_error("order", "%s", cvr_ctx_errmsg(ctx));
        goto done;
    }
    cvr_order_ray_report rr;
    memset(&rr, 0, sizeof rr);
    if (verify == 2) { /* OC2: the pixel-centre rays (order_rays.c), optics as cvr render's */
        double smin, smax;
        cvr_order_ray_opts ropt = {unit > 0.0 ? unit : cvr_renderer_default_unit_distance(g), opacity, intensity};
        if (cli_load_tf("order", ctx, tfpath, preset, &tf)) goto done;
        cvr_grid_scalar_range(g, &smin, &smax);
        cvr_tf_set_range(tf, smin, smax);
        if (cvr_order_verify_rays(ctx, g, &cam, tf, &ropt, cells, n, &rr)) {
            cli_error("order", "%s", cvr_ctx_errmsg(ctx));
            goto done;
        }
        viol = (size_t)rr.violations;
    }
    int ni, nj, nk;
    cvr_grid_dims(g, &ni, &nj, &nk);
    size_t nc = cvr_grid_num_cells(g);
    const char *mname = method == CVR_ORDER_BFSDFS ? "bfsdfs" : "centroid";
    const char *src = ga.grid ? ga.grid : ga.xyz;
    if (json) {
        printf("{\"grid\": \"");
        for (const char *p = src; *p; p++) {
            if (*p == '"' || *p == '\\') putchar('\\');
            if ((unsigned char)*p >= 0x20) putchar(*p);
        }
        printf("\", \"dims\": [%d, %d, %d], \"grid_cells\": %zu, \"order\": \"%s\", \"projection\": \"%s\", "
               "\"cells\": %zu, \"time_ms\": %.3f, \"cycles\": %zu, \"cycle_cells\": [",
               ni, nj, nk, nc, mname, cam.perspective ? "perspective" : "orthographic", n, ms, ncyc);
        for (size_t t = 0; t < shown; t++) printf("%s%u", t ? ", " : "", (unsigned)cyc[t]);
        printf("]");
        if (verify == 1) printf(", \"verify\": \"faces\", \"faces_checked\": %zu, \"violations\": %zu", faces, viol);
        if (verify == 2)
            printf(", \"verify\": \"rays\", \"rays\": %llu, \"crossings\": %llu, \"pairs_checked\": %llu, "
                   "\"violations\": %llu, \"pixels_affected\": %llu, \"max_change\": %.9g, \"max_change_bound\": %.9g",
                   (unsigned long long)rr.rays, (unsigned long long)rr.crossings, (unsigned long long)rr.pairs_checked,
                   (unsigned long long)rr.violations, (unsigned long long)rr.pixels_affected, rr.max_change,
                   rr.max_change_bound);
        printf("}\n");
    } else {
        printf("grid: %s (%dx%dx%d points, %zu cells)\n", src, ni, nj, nk, nc);
        printf("order: %s, %s\n", mname, cam.perspective ? "perspective" : "orthographic");
        printf("cells: %zu\n", n);
        printf("time_ms: %.3f\n", ms);
        printf("cycles: %zu\n", ncyc);
        if (shown) {
            printf("cycle_cells:");
            for (size_t t = 0; t < shown; t++) printf(" %u", (unsigned)cyc[t]);
            printf("%s\n", ncyc * 2 > shown ? " ..." : "");
        }
        if (verify == 1) {
            printf("verify: faces (the order's own face test: BFS+DFS without cycles passes it by construction)\n");
            printf("faces_checked: %zu\n", faces);
            printf("violations: %zu\n", viol);
        }
        if (verify == 2) {
            printf("verify: rays (pixel-centre rays, %dx%d, cells cut into tetrahedra; no code shared with the order)\n",
                   cam.width, cam.height);
            printf("rays: %llu\ncrossings: %llu\npairs_checked: %llu\nviolations: %llu\npixels_affected: %llu\n",
                   (unsigned long long)rr.rays, (unsigned long long)rr.crossings, (unsigned long long)rr.pairs_checked,
                   (unsigned long long)rr.violations, (unsigned long long)rr.pixels_affected);
            printf("max_change: %.6g (largest sum over one pixel's violations of |a_A a_B (c_A - c_B)|, the cells' values on "
                   "the ray)\n",
                   rr.max_change);
            printf("max_change_bound: %.6g (the same over each cell's scalar range: a bound for any method)\n",
                   rr.max_change_bound);
            if (rr.violations)
                printf("example: cell %u (nearer) drawn before cell %u at pixel %d,%d (window, y up)\n",
                       (unsigned)rr.example_cells[0], (unsigned)rr.example_cells[1], rr.example_pixel[0],
                       rr.example_pixel[1]);
        }
    }
    rc = (verify && viol > 0) ? 1 : 0;
done:
    cvr_tf_destroy(tf);
    cvr_order_destroy(o);
    cli_ctx_destroy(ctx);
    cvr_grid_destroy(g);
    return rc;
}
