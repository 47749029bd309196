/* cmd_pick.c — `cvr pick X Y`: why one pixel of a render looks like that (issue 14; paper §3.2
 * and §6: what the 8-bit blend makes of many thin layers). For one pixel of a grid render (every
 * option of `cvr render`, parsed by it: cli_render_run) or of a `cvr raster` scene (--scene), the
 * fragments that reached it in drawing order (raster trace R23-R26), each with the cell that drew
 * it (renderer MS7) or the scene line, its colour and alpha as the blender saw them, the pixel
 * after it in u8 and f32, and whether the 8-bit blend lost it; --json for scripts.
 * K4: a multi-block input (issue 31: a PLOT3D multi-grid file, a .vtm) is drawn over every block
 *     as cvr render draws it (MB8 of cmd_render.c: one order across the blocks, each run of one
 *     block's cells by that block's renderer), the record of which block and cell drew each
 *     primitive kept (MC1-MC3 of src/methods/mb_cells.c); a fragment's cell is named B:C (block
 *     B's cell C) with its global id (cvr_multiblock_cell_offset(mb, B) + C) and its place in
 *     the order across the blocks; the distinct cells are listed as B:C. In JSON a record has
 *     "block", "cell" (the block's), "global_cell", and the list "cells" holds the global ids,
 *     "block_cells" the B:C names.
 * Omits: several pixels per run, depth along the ray. */
#define _GNU_SOURCE
#include "cli.h"
#include <getopt.h>
#include <stdlib.h>
#include <string.h>

void help_pick(FILE *out)
{
    fprintf(out,
            "usage: cvr pick X Y GRID-AND-RENDER-OPTIONS [--json] [--max-records N]\n"
            "                [-o OUT.png|OUT.exr]\n"
            "       cvr pick X Y --scene FILE [--framebuffer u8|f32|both] [--threads N] [--json]\n"
            "                [--max-records N]\n\n"
            "Explains one pixel: renders exactly as cvr render (or cvr raster for --scene) and lists\n"
            "every fragment that reached pixel X, Y, in drawing order: the cell that drew it (its\n"
            "place in the visibility order, and the layer: how many of that cell's fragments reached\n"
            "the pixel so far - faces-depth's two faces, multipass's passes) or the scene line, the\n"
            "blend factors, the fragment's RGBA as the blender saw it (u8, dithered when on, and\n"
            "f32), the pixel after it (u8 and f32), and whether the 8-bit blend lost it (the pixel\n"
            "stayed the same in all four 8-bit channels while the exact blend changed it: the lost\n"
            "counter of --stats; it needs both buffers, so without --framebuffer both the count and\n"
            "each fragment's flag read n/a, in JSON null). Then the distinct cells in drawing order\n"
            "and the final pixel.\n"
            "A multi-block input (a PLOT3D multi-grid file, a .vtm) is drawn over every block as\n"
            "cvr render draws it; each cell is named B:C (block B's cell C) with its global id.\n"
            "X is the column from the left, Y the row from the top, as in the written PNG (both\n"
            "from 0). Tracing routes every fragment through the reference blend path: the same\n"
            "image and counters as cvr render, only slower.\n\n"
            "Grid renders take every option of cvr render (see cvr help render: grid, view,\n"
            "--method, --tf, --preset, --blend, --framebuffer, --dither, --product, --threads,\n"
            "--origins, --lost-map ...) except --band, --band-cycle, --box, --list-cells, --compare,\n"
            "--heatmap, --timings and --stats (and --method raycast); -o is optional.\n\n"
            "pick:\n"
            "  --scene FILE        pick in a cvr raster scene instead of a grid render ('-' for\n"
            "                      standard input); its primitives are named by line\n"
            "  --framebuffer F     with --scene: u8 (default), f32 or both\n"
            "  --threads N         with --scene: drawing threads, 0 = all cores (default 0)\n"
            "  --json              one JSON object instead of the table\n"
            "  --max-records N     list at most N fragments, 1..16777216 (default 65536); the count\n"
            "                      of all of them is printed\n"
            "  -o, --output FILE   grid renders: also write the image, as cvr render\n" CLI_LIMITS_HELP
            "\nexit status: 0 ok, 2 usage or input error (X or Y outside the image included)\n");
}

enum { OPT_JSON = 0x3000, OPT_MAXREC, OPT_SCENE, OPT_FB, OPT_THREADS, OPT_HELP };

typedef struct pick {
    int x, y;              /* K1: image coordinates, row 0 at the top */
    int json;
    cvr_trace_opts to;     /* the probe: K1, --max-records (0: the trace's default) */
    /* --scene: the text, and per primitive command its line and keyword (K3) */
    const char *scene;
    long *line;
    char (*cmd)[8];
    size_t nprims;
} pick;

static const char *factor_name(int f)
{
    static const char *const n[CVR_BF_COUNT] = {"zero", "one", "sc", "msc", "dc", "mdc", "sa", "msa", "da", "mda"};
    return f >= 0 && f < CVR_BF_COUNT ? n[f] : "?";
}

static void put_u8(const uint8_t v[4], int json)
{
    if (json) printf("[%u,%u,%u,%u]", v[0], v[1], v[2], v[3]);
    else printf("%3u %3u %3u %3u", v[0], v[1], v[2], v[3]);
}
static void put_f32(const float v[4], int json)
{
    /* K2: floats as %.9g (they read back to the same float) in JSON; %.6g in the table */
    if (json) printf("[%.9g,%.9g,%.9g,%.9g]", (double)v[0], (double)v[1], (double)v[2], (double)v[3]);
    else printf("%.6g %.6g %.6g %.6g", (double)v[0], (double)v[1], (double)v[2], (double)v[3]);
}
/* one buffer value pair {"u8": [...] | null, "f32": [...] | null} or the table's columns */
static void put_pair(const uint8_t *u, const float *f, int json)
{
    if (json) {
        printf("{\"u8\":");
        if (u) put_u8(u, 1);
        else printf("null");
        printf(",\"f32\":");
        if (f) put_f32(f, 1);
        else printf("null");
        printf("}");
        return;
    }
    if (u) {
        printf("u8 ");
        put_u8(u, 0);
    }
    if (f) {
        printf("%sf32 ", u ? "  " : "");
        put_f32(f, 0);
    }
}

/* Where a fragment's primitive came from: a cell of the last draw (MS7) or a scene line. */
typedef struct origin {
    int kind; /* 0 none (e.g. --origins markers), 1 cell, 2 scene line, 3 a block's cell (K4) */
    cvr_cell_primitives cell;
    int block;       /* K4 */
    uint64_t global; /* K4: cvr_multiblock_cell_offset + cell */
    uint64_t layer;
    long line;
    const char *cmd;
} origin;

static void print_pick(const pick *pk, const cvr_fb *fb, const cvr_trace *t, const cvr_renderer *ren,
                       const cvr_mb_cells *mbc, const char *what)
{
    int w, h;
    cvr_fb_size(fb, &w, &h);
    cvr_trace_probe pr;
    if (cvr_trace_get_probe(t, &pr) != CVR_OK) return;
    const uint32_t *map = cvr_trace_lost_map(t, NULL, NULL);
    const size_t pix = (size_t)pr.y * (size_t)w + (size_t)pr.x;
    const uint64_t lost = map ? map[pix] : 0; /* no map without both buffers (R25b): not counted */
    char lostn[32];
    snprintf(lostn, sizeof lostn, "%llu", (unsigned long long)lost);
    const uint8_t *u8 = cvr_fb_u8(fb) ? cvr_fb_u8(fb) + 4 * pix : NULL;
    const float *f32 = cvr_fb_f32(fb) ? cvr_fb_f32(fb) + 4 * pix : NULL;
    const char *fbname = u8 && f32 ? "both" : (u8 ? "u8" : "f32");
    uint64_t sat = 0;
    for (size_t k = 0; k < pr.kept; k++) sat += pr.frag[k].saturated;
    const int truncated = pr.kept < pr.fragments;
    /* the first record's "before" is the pixel as cleared (nothing reached it: the final value) */
    const uint8_t *b8 = u8 ? (pr.kept ? pr.frag[0].before8 : u8) : NULL;
    const float *bf = f32 ? (pr.kept ? pr.frag[0].beforef : f32) : NULL;
    /* K3: the cells, distinct, in the order of their first fragment here (K4: global ids) */
    const int grid = ren || mbc;
    uint64_t *cells = grid ? malloc((pr.kept ? pr.kept : 1) * sizeof *cells) : NULL;
    uint64_t *layer = grid ? calloc(pr.kept ? pr.kept : 1, sizeof *layer) : NULL;
    int *cblock = grid ? malloc((pr.kept ? pr.kept : 1) * sizeof *cblock) : NULL;
    uint32_t *clocal = grid ? malloc((pr.kept ? pr.kept : 1) * sizeof *clocal) : NULL;
    size_t ncells = 0;
    if (grid && (!cells || !layer || !cblock || !clocal)) {
        free(cblock);
        free(clocal);
        free(cells);
        free(layer);
        cli_error("pick", "out of memory");
        return;
    }
    origin *org = calloc(pr.kept ? pr.kept : 1, sizeof *org);
    if (!org) {
        free(cblock);
        free(clocal);
        free(cells);
        free(layer);
        cli_error("pick", "out of memory");
        return;
    }
    for (size_t k = 0; k < pr.kept; k++) {
        origin *o = &org[k];
        const uint64_t p = pr.frag[k].primitive;
        cvr_mb_cell mc;
        if (ren && cvr_renderer_cell_of_primitive(ren, p, &o->cell)) {
            o->kind = 1;
            o->global = o->cell.cell;
            o->block = 0;
        } else if (mbc && cvr_mb_cells_of_primitive(mbc, p, &mc)) { /* K4 */
            o->kind = 3;
            o->cell = (cvr_cell_primitives){mc.cell, mc.position, mc.first, mc.count};
            o->block = mc.block;
            o->global = mc.global;
        } else if (!grid && p < pk->nprims) {
            o->kind = 2;
            o->line = pk->line[p];
            o->cmd = pk->cmd[p];
        }
        if (o->kind == 1 || o->kind == 3) {
            size_t c = 0;
            while (c < ncells && cells[c] != o->global) c++; /* K3: quadratic only in this pixel's cells */
            if (c == ncells) cells[ncells] = o->global, cblock[ncells] = o->block, clocal[ncells] = o->cell.cell, ncells++;
            o->layer = ++layer[c];
        }
    }
    if (pk->json) {
        printf("{\"pixel\":{\"x\":%d,\"y\":%d,\"window_y\":%d},\"width\":%d,\"height\":%d,\"framebuffer\":\"%s\",", pk->x,
               pk->y, pr.y, w, h, fbname);
        printf("\"source\":\"%s\",\"fragments\":%llu,\"listed\":%zu,\"truncated\":%s,\"lost\":%s,"
               "\"saturated_listed\":%llu,\"before\":",
               grid ? "grid" : "scene", (unsigned long long)pr.fragments, pr.kept, truncated ? "true" : "false",
               map ? lostn : "null", (unsigned long long)sat);
        put_pair(b8, bf, 1);
        if (grid) {
            printf(",\"render\":\"%s\",\"cells\":[", what);
            for (size_t c = 0; c < ncells; c++) printf("%s%llu", c ? "," : "", (unsigned long long)cells[c]);
            printf("]");
            if (mbc) { /* K4 */
                printf(",\"block_cells\":[");
                for (size_t c = 0; c < ncells; c++) printf("%s\"%d:%u\"", c ? "," : "", cblock[c], (unsigned)clocal[c]);
                printf("]");
            }
        } else {
            printf(",\"scene\":\"");
            for (const char *q = what; *q; q++) { /* a JSON string */
                unsigned char ch = (unsigned char)*q;
                if (ch == '"' || ch == '\\') printf("\\%c", ch);
                else if (ch < 0x20) printf("\\u%04x", ch);
                else putchar(ch);
            }
            printf("\"");
        }
        printf(",\"records\":[");
        for (size_t k = 0; k < pr.kept; k++) {
            const cvr_trace_frag *f = &pr.frag[k];
            const origin *o = &org[k];
            printf("%s{\"index\":%zu,\"primitive\":%llu,", k ? "," : "", k + 1, (unsigned long long)f->primitive);
            if (o->kind == 1)
                printf("\"cell\":%u,\"order\":%llu,\"layer\":%llu,", (unsigned)o->cell.cell,
                       (unsigned long long)o->cell.position, (unsigned long long)o->layer);
            else if (o->kind == 3) /* K4 */
                printf("\"block\":%d,\"cell\":%u,\"global_cell\":%llu,\"order\":%llu,\"layer\":%llu,", o->block,
                       (unsigned)o->cell.cell, (unsigned long long)o->global, (unsigned long long)o->cell.position,
                       (unsigned long long)o->layer);
            else if (o->kind == 2) printf("\"line\":%ld,\"command\":\"%s\",", o->line, o->cmd);
            else printf("\"cell\":null,");
            printf("\"blend\":[\"%s\",\"%s\"],\"source\":", factor_name(f->src_factor), factor_name(f->dst_factor));
            put_pair(u8 ? f->src8 : NULL, f32 ? f->srcf : NULL, 1);
            printf(",\"after\":");
            put_pair(u8 ? f->after8 : NULL, f32 ? f->afterf : NULL, 1);
            printf(",\"lost\":%s,\"saturated\":%s}", f->lost == CVR_TRACE_LOST_NOT_COUNTED ? "null" : f->lost ? "true" : "false",
                   f->saturated ? "true" : "false");
        }
        printf("],\"final\":");
        put_pair(u8, f32, 1);
        printf("}\n");
    } else {
        printf("pixel %d %d (x from the left, y from the top; window row %d) of %dx%d, framebuffer %s, %s\n", pk->x, pk->y,
               pr.y, w, h, fbname, what);
        printf("fragments %llu (%zu listed%s), lost %s, saturated %llu of the listed\n",
               (unsigned long long)pr.fragments, pr.kept,
               truncated ? (pr.nomem ? ", out of memory for more" : ", --max-records reached") : "",
               map ? lostn : "n/a (needs both buffers: --framebuffer both)", (unsigned long long)sat);
        printf("before:  ");
        put_pair(b8, bf, 0);
        printf("\n");
        if (pr.kept)
            printf("%6s %10s  %-*s %-9s  %s\n", "#", "primitive", mbc ? 34 : 24,
                   mbc ? "block:cell [global] (order, layer)" : ren ? "cell (order, layer)" : "line command", "blend",
                   "source | after | lost sat");
        for (size_t k = 0; k < pr.kept; k++) {
            const cvr_trace_frag *f = &pr.frag[k];
            const origin *o = &org[k];
            char where[96], bl[16];
            if (o->kind == 3) /* K4 */
                snprintf(where, sizeof where, "%d:%u [%llu] (%llu, %llu)", o->block, (unsigned)o->cell.cell,
                         (unsigned long long)o->global, (unsigned long long)o->cell.position,
                         (unsigned long long)o->layer);
            else if (o->kind == 1)
                snprintf(where, sizeof where, "%u (%llu, %llu)", (unsigned)o->cell.cell,
                         (unsigned long long)o->cell.position, (unsigned long long)o->layer);
            else if (o->kind == 2) snprintf(where, sizeof where, "%ld %s", o->line, o->cmd);
            else snprintf(where, sizeof where, "-");
            snprintf(bl, sizeof bl, "%s,%s", factor_name(f->src_factor), factor_name(f->dst_factor));
            printf("%6zu %10llu  %-*s %-9s  ", k + 1, (unsigned long long)f->primitive, mbc ? 34 : 24, where, bl);
            put_pair(u8 ? f->src8 : NULL, f32 ? f->srcf : NULL, 0);
            printf(" | ");
            put_pair(u8 ? f->after8 : NULL, f32 ? f->afterf : NULL, 0);
            printf(" | %s %s\n", f->lost == CVR_TRACE_LOST_NOT_COUNTED ? "n/a" : f->lost ? "lost" : "-",
                   f->saturated ? "sat" : "-");
        }
        if (grid) {
            printf("cells (drawing order):");
            for (size_t c = 0; c < ncells; c++)
                if (mbc) printf(" %d:%u", cblock[c], (unsigned)clocal[c]); /* K4 */
                else printf(" %llu", (unsigned long long)cells[c]);
            printf("%s\n", ncells ? "" : " none");
        }
        printf("final:   ");
        put_pair(u8, f32, 0);
        printf("\n");
    }
    free(org);
    free(cells);
    free(layer);
    free(cblock);
    free(clocal);
}

static int grid_after(void *user, const cli_render_done *d)
{
    const pick *pk = user;
    char what[128];
    if (d->mb) /* K4 */
        snprintf(what, sizeof what, "%s, blend %s, %d blocks", cvr_method_name(d->method), cvr_blend_name(d->blend),
                 cvr_multiblock_num_blocks(d->mb));
    else snprintf(what, sizeof what, "%s, blend %s", cvr_method_name(d->method), cvr_blend_name(d->blend));
    print_pick(pk, d->fb, d->trace, d->renderer, d->mb ? d->mb_cells : NULL, what);
    return 0;
}

static int grid_option(void *user, int code, const char *arg)
{
    pick *pk = user;
    int n;
    switch (code) {
    case OPT_JSON: pk->json = 1; return 1;
    case OPT_MAXREC:
        if (cli_parse_int("pick", "--max-records", arg, 1, (int)CVR_TRACE_MAX_RECORDS, &n)) return -1;
        pk->to.probe_cap = (size_t)n;
        return 1;
    default: return 0;
    }
}

/* K3: the primitive commands of a scene (tri, quad, poly, point, line: S1 of
 * src/raster/raster_script.c, one primitive each, S3), with their line numbers, so that a
 * primitive number (R24) names its line. The script has already run without error, so its
 * lines are well formed. */
static int scene_index(pick *pk, const char *text)
{
    static const char *const kw[5] = {"tri", "quad", "poly", "point", "line"};
    size_t cap = 0;
    long ln = 0;
    for (const char *p = text; *p;) {
        ln++;
        const char *e = strchr(p, '\n');
        if (!e) e = p + strlen(p);
        const char *q = p;
        while (q < e && (*q == ' ' || *q == '\t' || *q == '\r' || *q == '\f' || *q == '\v')) q++;
        size_t n = 0;
        while (q + n < e && q[n] != ' ' && q[n] != '\t' && q[n] != '\r' && q[n] != '\f' && q[n] != '\v' && q[n] != '#')
            n++;
        for (int k = 0; k < 5; k++) {
            if (strlen(kw[k]) != n || memcmp(q, kw[k], n) != 0) continue;
            if (pk->nprims == cap) {
                cap = cap ? 2 * cap : 256;
                long *nl = realloc(pk->line, cap * sizeof *nl);
                if (nl) pk->line = nl;
                char(*nc)[8] = realloc(pk->cmd, cap * sizeof *nc);
                if (nc) pk->cmd = nc;
                if (!nl || !nc) return -1;
            }
            pk->line[pk->nprims] = ln;
            snprintf(pk->cmd[pk->nprims], sizeof pk->cmd[0], "%s", kw[k]);
            pk->nprims++;
        }
        p = *e ? e + 1 : e;
    }
    return 0;
}

/* The whole of a file (or standard input for "-"), NUL-terminated, at most max bytes (one more
 * is read so that the script runner reports max_file_bytes). */
static char *read_text(const char *path, uint64_t max)
{
    FILE *f = strcmp(path, "-") ? fopen(path, "rb") : stdin;
    if (!f) return NULL;
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap);
    while (buf && n <= max) {
        if (n + 1 >= cap) {
            char *nb = realloc(buf, cap * 2);
            if (!nb) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb;
            cap *= 2;
        }
        size_t got = fread(buf + n, 1, cap - 1 - n, f);
        n += got;
        if (got == 0) break;
    }
    if (buf && ferror(f)) {
        free(buf);
        buf = NULL;
    }
    if (f != stdin) fclose(f);
    if (buf) buf[n] = '\0';
    return buf;
}

static int run_scene(pick *pk, int argc, char **argv)
{
    static const struct option opts[] = {{"scene", required_argument, 0, OPT_SCENE},
                                         {"framebuffer", required_argument, 0, OPT_FB},
                                         {"threads", required_argument, 0, OPT_THREADS},
                                         {"json", no_argument, 0, OPT_JSON},
                                         {"max-records", required_argument, 0, OPT_MAXREC},
                                         {"help", no_argument, 0, OPT_HELP},
                                         CLI_LIMITS_LONGOPTS,
                                         {0, 0, 0, 0}};
    cvr_fb_mode mode = CVR_FB_U8;
    int threads = 0, c;
    optind = 1;
    opterr = 0;
    while ((c = cli_getopt("pick", argc, argv, "", opts, NULL)) != -1) {
        int r = cli_limits_option("pick", c, optarg);
        if (!r) r = grid_option(pk, c, optarg);
        if (r < 0) return 2;
        if (r > 0) continue;
        switch (c) {
        case OPT_SCENE: pk->scene = optarg; break;
        case OPT_FB:
            if (!strcmp(optarg, "u8")) mode = CVR_FB_U8;
            else if (!strcmp(optarg, "f32")) mode = CVR_FB_F32;
            else if (!strcmp(optarg, "both")) mode = CVR_FB_BOTH;
            else {
                cli_error("pick", "--framebuffer: expected u8, f32 or both, got '%s'", optarg);
                return 2;
            }
            break;
        case OPT_THREADS:
            if (cli_parse_int("pick", "--threads", optarg, 0, 256, &threads)) return 2;
            break;
        case OPT_HELP: help_pick(stdout); return 0;
        default:
            if (c == CLI_OPT_BAD || c == CLI_OPT_VERSION) return cli_unhandled("pick", c);
            cli_error("pick", "option '%s' does not apply with --scene (see cvr help pick)", argv[optind - 1]);
            return 2;
        }
    }
    if (optind < argc) {
        cli_error("pick", "unexpected argument '%s'", argv[optind]);
        return 2;
    }
    cvr_ctx *ctx = NULL;
    if (cli_ctx_create_tracked(&ctx)) {
        cli_error("pick", "out of memory");
        return 2;
    }
    int rc = 2;
    cvr_trace *t = NULL;
    cvr_fb *fb = NULL;
    cvr_limits lim;
    cvr_ctx_get_limits(ctx, &lim);
    char *text = read_text(pk->scene, lim.max_file_bytes);
    if (!text) {
        cli_error("pick", "%s: cannot read the scene", pk->scene);
        goto done;
    }
    if (cvr_trace_create(ctx, &pk->to, &t) ||
        cvr_raster_script_run_traced(ctx, text, strcmp(pk->scene, "-") ? pk->scene : "<stdin>", mode, threads, t, &fb,
                                     NULL)) {
        cli_error("pick", "%s", cvr_ctx_errmsg(ctx));
        goto done;
    }
    if (scene_index(pk, text)) {
        cli_error("pick", "out of memory");
        goto done;
    }
    print_pick(pk, fb, t, NULL, NULL, pk->scene);
    rc = 0;
done:
    free(text);
    cvr_fb_destroy(fb);
    cvr_trace_destroy(t);
    cli_ctx_destroy(ctx);
    return rc;
}

int cmd_pick(int argc, char **argv)
{
    if (argc >= 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h"))) {
        help_pick(stdout);
        return 0;
    }
    pick pk;
    memset(&pk, 0, sizeof pk);
    if (argc < 3) {
        cli_error("pick", "expected the pixel X Y first (see cvr help pick)");
        return 2;
    }
    /* K1: X, Y in image coordinates (row 0 at the top); the upper bound is the framebuffer's */
    if (cli_parse_int("pick", "X", argv[1], 0, 16383, &pk.x) || cli_parse_int("pick", "Y", argv[2], 0, 16383, &pk.y))
        return 2;
    /* the lost map too: the pixel's exact lost count even when the records are capped */
    pk.to.lost_map = 1;
    pk.to.probe = 1;
    pk.to.probe_x = pk.x;
    pk.to.probe_y = pk.y;
    pk.to.probe_from_top = 1; /* K1 */
    /* argv without X and Y, the subcommand's name first (for getopt) */
    char **rest = malloc((size_t)(argc - 1) * sizeof *rest);
    if (!rest) {
        cli_error("pick", "out of memory");
        return 2;
    }
    rest[0] = argv[0];
    int scene = 0, ended = 0; /* ended: past "--" (O4 of cli_opts.c) */
    for (int i = 3; i < argc; i++) {
        rest[i - 2] = argv[i];
        ended |= !strcmp(argv[i], "--");
        scene |= !ended && (!strcmp(argv[i], "--scene") || !strncmp(argv[i], "--scene=", 8));
    }
    rest[argc - 2] = NULL;
    int rc;
    if (scene) {
        rc = run_scene(&pk, argc - 2, rest);
    } else {
        static const struct option extra[] = {{"json", no_argument, 0, OPT_JSON},
                                              {"max-records", required_argument, 0, OPT_MAXREC},
                                              {0, 0, 0, 0}};
        cli_render_hook hook;
        memset(&hook, 0, sizeof hook);
        hook.longopts = extra;
        hook.option = grid_option;
        hook.after = grid_after;
        hook.user = &pk;
        hook.probe = &pk.to; /* --max-records is parsed with render's options, before it is read */
        rc = cli_render_run("pick", argc - 2, rest, &hook);
    }
    free(rest);
    free(pk.line);
    free(pk.cmd);
    return rc;
}
