/* cmd_order.c — `cvr order`: the visibility order of a grid's cells for one view (paper
 * section 3.1), BFS+DFS or the centroid sort, its time, cycles, and with --verify faces the
 * violations over every shared face (the order's own test), with --verify rays those on the
 * pixel-centre rays (an independent check, src/order/order_rays.c). A multi-block input (a
 * PLOT3D multi-grid file, a .vtm; issue 31) is ordered as one: the union order over every block
 * (cvr_mb_order), checked by rays through every block (cvr_multiblock_verify_rays), cells named
 * block:cell; --block B orders block B alone. */
#define _GNU_SOURCE
#include "cli_view.h"
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

void help_order(FILE *out)
{
    fprintf(out,
            "usage: cvr order (--xyz FILE [--q FILE] [--function N] | --grid NAME[:NIxNJxNK] |\n"
            "                  --grid-file FILE [--array NAME]) [--block B]\n"
            "                 [view options] [--order bfsdfs|centroid] [--verify [faces|rays]] [--json]\n"
            "                 [--tf FILE [--preset NAME]] [--unit-distance U] [--opacity S] [--intensity S]\n\n"
            "Orders the grid's unblanked cells back to front for the view: bfsdfs is the paper's\n"
            "breadth-first + depth-first topological sort of the 'immediately occludes' relation\n"
            "(section 3.1), centroid a cell-centre depth sort (VTK's baseline). Prints the number of\n"
            "cells, the time of the sort in milliseconds and the cycles found (bfsdfs), and with\n"
            "--verify the violations it finds.\n\n"
            "Multi-block input (a PLOT3D multi-grid file, a VTK .vtm): every block is ordered as\n"
            "one grid, the union order across the blocks' point-matched interfaces (issue 31);\n"
            "the camera fits the bounds of every block; cells are named block:cell (0-based block,\n"
            "the block's own cell index); --verify rays traces every block and checks the pairs of\n"
            "cells of different blocks too; --verify faces checks the faces inside each block (not\n"
            "those across interfaces: --verify rays does).\n"
            "  --block B        order block B (0-based) of a multi-block input alone\n\n");
    fprintf(out, CLI_GRID_HELP CLI_VIEW_HELP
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

/* Global cell id -> block b and its cell (global id = cvr_multiblock_cell_offset(b) + cell). */
static void block_cell(const cvr_multiblock *mb, uint32_t id, int *b, size_t *cell)
{
    int nb = cvr_multiblock_num_blocks(mb), lo = 0, hi = nb - 1;
    while (lo < hi) { /* the last block whose offset is <= id */
        int mid = lo + (hi - lo + 1) / 2;
        if (cvr_multiblock_cell_offset(mb, mid) <= id) lo = mid;
        else hi = mid - 1;
    }
    *b = lo;
    *cell = id - cvr_multiblock_cell_offset(mb, lo);
}

static void print_json_string(const char *s)
{
    putchar('"');
    for (const char *p = s; *p; p++) {
        if (*p == '"' || *p == '\\') putchar('\\');
        if ((unsigned char)*p >= 0x20) putchar(*p);
    }
    putchar('"');
}

/* The context and the order for the view: over every block of mb into *mo when mb is given,
 * else of g alone into *o; *ms the sort's time. 2 (message printed) on an error; *ctx and the
 * order are the caller's to destroy either way. */
static int make_order(cvr_ctx **ctx, const cvr_grid *g, cvr_multiblock *mb, const cvr_camera *cam,
                      cvr_order_method method, cvr_order **o, cvr_mb_order **mo, double *ms)
{
    if (cli_ctx_create_tracked(ctx)) {
        cli_error("order", "out of memory");
        return 2;
    }
    cvr_status s = mb ? cvr_mb_order_create(*ctx, mb, mo) : cvr_order_create(*ctx, g, o);
    if (s == CVR_OK) {
        double t0 = now_ms();
        s = mb ? cvr_mb_order_compute(*mo, cam, method) : cvr_order_compute(*o, cam, method, NULL);
        *ms = now_ms() - t0;
    }
    if (s != CVR_OK) {
        cli_error("order", "%s", cvr_ctx_errmsg(*ctx));
        return 2;
    }
    return 0;
}

/* --verify rays' figures (OC2), the same for one grid and for blocks: JSON fields (after the
 * object's others) or text lines (after the "verify:" line). */
static void print_ray_report(const cvr_order_ray_report *rr, int json)
{
    if (json) {
        printf(", \"verify\": \"rays\", \"rays\": %llu, \"crossings\": %llu, \"pairs_checked\": %llu, "
               "\"violations\": %llu, \"pixels_affected\": %llu, \"max_change\": %.9g, \"max_change_bound\": %.9g",
               (unsigned long long)rr->rays, (unsigned long long)rr->crossings, (unsigned long long)rr->pairs_checked,
               (unsigned long long)rr->violations, (unsigned long long)rr->pixels_affected, rr->max_change,
               rr->max_change_bound);
        return;
    }
    printf("rays: %llu\ncrossings: %llu\npairs_checked: %llu\nviolations: %llu\npixels_affected: %llu\n",
           (unsigned long long)rr->rays, (unsigned long long)rr->crossings, (unsigned long long)rr->pairs_checked,
           (unsigned long long)rr->violations, (unsigned long long)rr->pixels_affected);
    printf("max_change: %.6g (largest sum over one pixel's violations of |a_A a_B (c_A - c_B)|, the cells' values on "
           "the ray)\n",
           rr->max_change);
    printf("max_change_bound: %.6g (the same over each cell's scalar range: a bound for any method)\n",
           rr->max_change_bound);
}

/* OC4: `cvr order` over every block of a multi-block input (issue 31): the union order
 * (cvr_mb_order: BFS+DFS across the point-matched interfaces, or the centroid sort over all
 * cells); --verify faces: cvr_order_verify on each block with the block's cells in their union
 * order (faces inside blocks; not across interfaces); --verify rays: cvr_multiblock_verify_rays
 * (every block's crossings on each ray, pairs across blocks included). The camera fits the
 * bounds of every block, the TF spans the scalar range of every block, the default unit distance
 * is the whole grid's (the bounds' diagonal / 8, as cvr_renderer_draw_multiblock's). */
static int order_blocks(const cli_grid_args *ga, cvr_multiblock *mb, const cvr_view_params *vp,
                        cvr_order_method method, int verify, const char *tfpath, const char *preset, double unit,
                        double opacity, double intensity, int json)
{
    const int nb = cvr_multiblock_num_blocks(mb);
    double lo[3], hi[3];
    cvr_multiblock_bounds(mb, lo, hi);
    cvr_camera cam;
    if (cli_fit_camera_box("order", lo, hi, vp, &cam)) return 2;
    cvr_ctx *ctx = NULL;
    cvr_mb_order *o = NULL;
    cvr_tf *tf = NULL;
    uint32_t *sub = NULL;
    int rc = 2;
    double ms = 0.0;
    if (make_order(&ctx, NULL, mb, &cam, method, NULL, &o, &ms)) goto done;
    size_t n = 0, viol = 0, faces = 0;
    const uint32_t *cells = cvr_mb_order_cells(o, &n);
    size_t ncyc = cvr_mb_order_cycles(o), total = cvr_multiblock_num_cells(mb);
    if (verify == 1) { /* each block's cells, in the union order's order, against its faces */
        sub = malloc((n ? n : 1) * sizeof *sub);
        if (!sub) {
            cli_error("order", "out of memory");
            goto done;
        }
        for (int b = 0; b < nb; b++) {
            size_t off = cvr_multiblock_cell_offset(mb, b), nbc = cvr_grid_num_cells(cvr_multiblock_block(mb, b)), m = 0;
            size_t v = 0, f = 0;
            for (size_t t = 0; t < n; t++)
                if (cells[t] >= off && cells[t] - off < nbc) sub[m++] = (uint32_t)(cells[t] - off);
            if (cvr_order_verify(ctx, cvr_multiblock_block(mb, b), &cam, sub, m, &v, &f)) {
                cli_error("order", "block %d of %d: %s", b, nb, cvr_ctx_errmsg(ctx));
                goto done;
            }
            viol += v;
            faces += f;
        }
    }
    cvr_order_ray_report rr;
    memset(&rr, 0, sizeof rr);
    if (verify == 2) { /* OC2 over every block */
        double smin, smax, d2 = 0.0;
        for (int a = 0; a < 3; a++) d2 += (hi[a] - lo[a]) * (hi[a] - lo[a]);
        double ud = sqrt(d2) / 8.0;
        cvr_order_ray_opts ropt = {unit > 0.0 ? unit : (ud > 0.0 && isfinite(ud) ? ud : 1.0), opacity, intensity};
        if (cli_load_tf("order", ctx, tfpath, preset, &tf)) goto done;
        cvr_multiblock_scalar_range(mb, &smin, &smax);
        cvr_tf_set_range(tf, smin, smax);
        if (cvr_multiblock_verify_rays(ctx, mb, &cam, tf, &ropt, cells, n, &rr)) {
            cli_error("order", "%s", cvr_ctx_errmsg(ctx));
            goto done;
        }
        viol = (size_t)rr.violations;
    }
    const char *mname = method == CVR_ORDER_BFSDFS ? "bfsdfs" : "centroid";
    const char *src = ga->xyz ? ga->xyz : ga->grid_file;
    int eb[2] = {-1, -1};
    size_t ec[2] = {0, 0};
    if (verify == 2 && rr.violations)
        for (int k = 0; k < 2; k++) block_cell(mb, rr.example_cells[k], &eb[k], &ec[k]);
    if (json) {
        printf("{\"grid\": ");
        print_json_string(src);
        printf(", \"blocks\": %d, \"block_dims\": [", nb);
        for (int b = 0; b < nb; b++) {
            int ni, nj, nk;
            cvr_grid_dims(cvr_multiblock_block(mb, b), &ni, &nj, &nk);
            printf("%s[%d, %d, %d]", b ? ", " : "", ni, nj, nk);
        }
        printf("], \"grid_cells\": %zu, \"order\": \"%s\", \"projection\": \"%s\", \"cells\": %zu, \"time_ms\": %.3f, "
               "\"cycles\": %zu",
               total, mname, cam.perspective ? "perspective" : "orthographic", n, ms, ncyc);
        if (verify == 1)
            printf(", \"verify\": \"faces\", \"faces_checked\": %zu, \"violations\": %zu", faces, viol);
        if (verify == 2) {
            print_ray_report(&rr, 1);
            if (rr.violations)
                printf(", \"example\": {\"nearer\": \"%d:%zu\", \"farther\": \"%d:%zu\", \"pixel\": [%d, %d]}", eb[0],
                       ec[0], eb[1], ec[1], rr.example_pixel[0], rr.example_pixel[1]);
        }
        printf("}\n");
    } else {
        printf("grid: %s (%d blocks, %zu cells)\n", src, nb, total);
        printf("order: %s, %s, union of the blocks\n", mname, cam.perspective ? "perspective" : "orthographic");
        printf("cells: %zu\n", n);
        printf("time_ms: %.3f\n", ms);
        printf("cycles: %zu\n", ncyc);
        if (verify == 1) {
            printf("verify: faces inside each block (the order's own face test; faces across interfaces are not "
                   "checked: --verify rays)\n");
            printf("faces_checked: %zu\n", faces);
            printf("violations: %zu\n", viol);
        }
        if (verify == 2) {
            printf("verify: rays (pixel-centre rays, %dx%d, through every block, cells cut into tetrahedra; no code "
                   "shared with the order)\n",
                   cam.width, cam.height);
            print_ray_report(&rr, 0);
            if (rr.violations)
                printf("example: cell %d:%zu (nearer) drawn before cell %d:%zu at pixel %d,%d (block:cell; window, y up)\n",
                       eb[0], ec[0], eb[1], ec[1], rr.example_pixel[0], rr.example_pixel[1]);
        }
    }
    rc = (verify && viol > 0) ? 1 : 0;
done:
    free(sub);
    cvr_tf_destroy(tf);
    cvr_mb_order_destroy(o);
    cli_ctx_destroy(ctx);
    return rc;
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
                                             {"block", required_argument, 0, 'b'},
                                             {"help", no_argument, 0, 'h'},
                                             CLI_LIMITS_LONGOPTS,
                                             {0, 0, 0, 0}};
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    cli_grid_args ga = CLI_GRID_ARGS_INIT;
    cvr_order_method method = CVR_ORDER_BFSDFS;
    int verify = 0, json = 0, c; /* verify: 0 none, 1 faces, 2 rays */
    const char *tfpath = NULL, *preset = NULL;
    double unit = 0.0, opacity = 1.0, intensity = 1.0;
    int set_optics = 0, block = -1;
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
        case 'b':
            if (cli_parse_int("order", "--block", optarg, 0, CVR_MULTIBLOCK_MAX_BLOCKS - 1, &block)) {
                free(av);
                return 2;
            }
            break;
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
    cvr_grid *owned = NULL;
    cvr_multiblock *mb = NULL;
    if (cli_load_grid_or_blocks("order", &ga, &owned, &mb)) return 2;
    const cvr_grid *g = owned;
    if (mb && block < 0) {
        int r = order_blocks(&ga, mb, &vp, method, verify, tfpath, preset, unit, opacity, intensity, json);
        cvr_multiblock_destroy(mb);
        return r;
    }
    if (block >= 0) { /* OC3: one block of a multi-block input; a single grid is its own block 0 */
        int nb = mb ? cvr_multiblock_num_blocks(mb) : 1;
        if (!mb && (ga.grid || (ga.grid_file && cli_is_vtk_file(ga.grid_file)))) {
            cli_error("order", "--block applies to PLOT3D files and .vtm multi-block files, not to %s",
                      ga.grid ? "--grid" : "a single VTK file");
            cvr_grid_destroy(owned);
            return 2;
        }
        if (block >= nb) {
            cli_error("order", "--block %d: the input has %d block%s (0..%d)", block, nb, nb == 1 ? "" : "s", nb - 1);
            cvr_grid_destroy(owned);
            cvr_multiblock_destroy(mb);
            return 2;
        }
        if (mb) g = cvr_multiblock_block(mb, block);
    }
    cvr_camera cam;
    if (cli_fit_camera("order", g, &vp, &cam)) {
        cvr_grid_destroy(owned);
        cvr_multiblock_destroy(mb);
        return 2;
    }
    cvr_ctx *ctx = NULL;
    cvr_order *o = NULL;
    cvr_tf *tf = NULL;
    int rc = 2;
    double ms = 0.0;
    if (make_order(&ctx, g, NULL, &cam, method, &o, NULL, &ms)) goto done;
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
    const char *src = ga.grid ? ga.grid : ga.xyz ? ga.xyz : ga.grid_file;
    if (json) {
        printf("{\"grid\": ");
        print_json_string(src);
        if (mb) printf(", \"block\": %d, \"blocks\": %d", block, cvr_multiblock_num_blocks(mb));
        printf(", \"dims\": [%d, %d, %d], \"grid_cells\": %zu, \"order\": \"%s\", \"projection\": \"%s\", "
               "\"cells\": %zu, \"time_ms\": %.3f, \"cycles\": %zu, \"cycle_cells\": [",
               ni, nj, nk, nc, mname, cam.perspective ? "perspective" : "orthographic", n, ms, ncyc);
        for (size_t t = 0; t < shown; t++) printf("%s%u", t ? ", " : "", (unsigned)cyc[t]);
        printf("]");
        if (verify == 1) printf(", \"verify\": \"faces\", \"faces_checked\": %zu, \"violations\": %zu", faces, viol);
        if (verify == 2)
            print_ray_report(&rr, 1);
        printf("}\n");
    } else {
        printf("grid: %s (%dx%dx%d points, %zu cells)\n", src, ni, nj, nk, nc);
        if (mb) printf("block: %d of %d\n", block, cvr_multiblock_num_blocks(mb));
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
            print_ray_report(&rr, 0);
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
    cvr_grid_destroy(owned);
    cvr_multiblock_destroy(mb);
    return rc;
}
