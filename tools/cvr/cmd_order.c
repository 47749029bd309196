/* cmd_order.c — `cvr order`: the visibility order of a grid's cells for one view (paper
 * section 3.1), BFS+DFS or the centroid sort, its time, cycles, and with --verify the
 * violations over every shared face. */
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
            "                 [view options] [--order bfsdfs|centroid] [--verify] [--json]\n\n"
            "Orders the grid's unblanked cells back to front for the view: bfsdfs is the paper's\n"
            "breadth-first + depth-first topological sort of the 'immediately occludes' relation\n"
            "(section 3.1), centroid a cell-centre depth sort (VTK's baseline). Prints the number of\n"
            "cells, the time of the sort in milliseconds and the cycles found (bfsdfs), and with\n"
            "--verify the shared faces checked and the violations (faces whose occluding cell is drawn\n"
            "first).\n\n" CLI_GRID_HELP CLI_VIEW_HELP
            "other:\n"
            "  --order M   bfsdfs (default) or centroid\n"
            "  --verify    check the order against every shared face\n"
            "  --json      one JSON object instead of lines\n" CLI_LIMITS_HELP "\n"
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
                                             {"verify", no_argument, 0, 'v'},
                                             {"json", no_argument, 0, 'j'},
                                             {"help", no_argument, 0, 'h'},
                                             CLI_LIMITS_LONGOPTS,
                                             {0, 0, 0, 0}};
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    cli_grid_args ga = CLI_GRID_ARGS_INIT;
    cvr_order_method method = CVR_ORDER_BFSDFS;
    int verify = 0, json = 0, c;
    optind = 1;
    opterr = 0;
    while ((c = getopt_long(argc, argv, "", longopts, NULL)) != -1) {
        int r = cli_view_option("order", c, optarg, &vp);
        if (!r) r = cli_grid_option("order", c, optarg, &ga);
        if (!r) r = cli_limits_option("order", c, optarg);
        if (r < 0) return 2;
        if (r > 0) continue;
        switch (c) {
        case 'o':
            if (!strcmp(optarg, "bfsdfs")) method = CVR_ORDER_BFSDFS;
            else if (!strcmp(optarg, "centroid")) method = CVR_ORDER_CENTROID;
            else {
                cli_error("order", "--order: expected bfsdfs or centroid, got '%s'", optarg);
                return 2;
            }
            break;
        case 'v': verify = 1; break;
        case 'j': json = 1; break;
        case 'h': help_order(stdout); return 0;
        default:
            cli_error("order", "unknown or incomplete option '%s' (see cvr help order)", argv[optind - 1]);
            return 2;
        }
    }
    if (optind < argc) {
        cli_error("order", "unexpected argument '%s'", argv[optind]);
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
    int rc = 2;
    if (cli_ctx_create(&ctx)) {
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
    if (verify && cvr_order_verify(ctx, g, &cam, cells, n, &viol, &faces)) {
        cli_error("order", "%s", cvr_ctx_errmsg(ctx));
        goto done;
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
        if (verify) printf(", \"faces_checked\": %zu, \"violations\": %zu", faces, viol);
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
        if (verify) {
            printf("faces_checked: %zu\n", faces);
            printf("violations: %zu\n", viol);
        }
    }
    rc = (verify && viol > 0) ? 1 : 0;
done:
    cvr_order_destroy(o);
    cvr_ctx_destroy(ctx);
    cvr_grid_destroy(g);
    return rc;
}
