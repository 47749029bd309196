/* cmd_render.c — `cvr render`: volume-render a grid with one of the paper's projection methods
 * (depthless faces §2.1, faces with depth §2.2, silhouette splatting §2.3, incoherent projection
 * §2.4, projected tetrahedra for comparison) in visibility order (§3.1) through the emulated
 * VGX pipeline, to PNG or EXR; --timings prints Table 1's columns (§6), --stats the pipeline's
 * precision counters. Omits multi-pass blending (§3.2) and banding/box selection (§4, §5). */
#define _GNU_SOURCE
#include "cli_view.h"
#include "cli_mb_render.h"
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

void help_render(FILE *out)
{
    fprintf(out,
            "usage: cvr render (--xyz FILE [--q FILE] [--function N] | --grid NAME[:NIxNJxNK])\n"
            "                  --method depthless|faces-depth|splat|incoherent|tetra|raycast\n"
            "                  [view options] -o OUT.png|OUT.exr [--compare TRUTH.exr [--heatmap ERR.png]]\n"
            "                  [--tf FILE [--preset NAME]] [--unit-distance U] [--intensity S]\n"
            "                  [--opacity S]\n"
            "                  [--variant additive|opacity] [--splat-overlap F] [--framebuffer u8|f32|both]\n"
            "                  [--blend linear|multipass|exact] [--dither on|off] [--product round|trunc]\n"
            "                  [--float-out F.exr]\n"
            "                  [--order bfsdfs|centroid] [--threads N] [--background R,G,B,A]\n"
            "                  [--band C,W[,R,G,B,A] [--band-cycle N]]\n"
            "                  [--box FX0,FY0,FZ0,FX1,FY1,FZ1 [--list-cells N]] [--origins] [--timings] [--stats]\n"
            "                  [--lost-map F.png]\n\n"
            "Draws the grid's cells back to front in visibility order as Gouraud-shaded faces,\n"
            "blended by the emulated SGI VGX pipeline.\n"
            "  depthless    each cell face once, vertex colours from the transfer function (section\n"
            "               2.1); --variant additive (default: zero opacity, blend ONE,ONE, colour\n"
            "               premultiplied by the TF opacity) or opacity (blend SA,MSA).\n"
            "  faces-depth  per view, thickness and averaged value at each cell vertex (section 2.2);\n"
            "               each cell's 6 faces with alpha (1 - exp(-tau d/U)) * opacity, SA,MSA.\n"
            "               Interior faces are drawn twice (once per cell): scale --intensity and\n"
            "               --opacity to compensate.\n"
            "  splat        per view, each cell's projected silhouette (convex hull, thickness 0)\n"
            "               and its centroid with the thickness and average value along the ray\n"
            "               through it (section 2.3), drawn as a fan, SA,MSA, one layer per cell;\n"
            "               --splat-overlap F pushes the hull out from the centroid by (1 + F).\n"
            "  incoherent   per view, each cell's projection as the arrangement of convex polygons\n"
            "               of the paper's sweep line (section 2.4), every vertex with the cell's\n"
            "               thickness along its ray and the mean of the entry and exit values; fans,\n"
            "               SA,MSA, one layer per cell. --stats lists cells outside the paper's\n"
            "               assumptions (drawn by a fallback).\n"
            "  tetra        projected tetrahedra (Shirley-Tuchman, what the paper compares against):\n"
            "               5 tetrahedra per cell, each 3 or 4 triangles around its thick vertex.\n"
            "  raycast      the reference oracle (not a projection method): exact emission-absorption\n"
            "               ray integration in double precision (see cvr help raycast); float image.\n\n" CLI_GRID_HELP CLI_VIEW_HELP);
    fprintf(out,
            "rendering:\n"
            "  --method M          depthless, faces-depth, splat, incoherent, tetra or raycast (required)\n"
            "  --tf FILE           transfer function file (default: blue-green-red, opacity 0..1,\n"
            "                      normalized to the grid's scalar range), or a ParaView colour-map\n"
            "                      preset (.json; see cvr help tf)\n" CLI_TF_PRESET_HELP
            "  --unit-distance U   U in 1 - exp(-tau d/U), world units (default: the grid's\n"
            "                      bounding-box diagonal / 8)\n"
            "  --intensity S       colour scale (default 1)\n"
            "  --opacity S         opacity scale (default 1)\n"
            "  --variant V         depthless only: additive (default) or opacity\n"
            "  --splat-overlap F   splat only: hull vertex' = centroid + (1 + F)(vertex - centroid),\n"
            "                      0 <= F <= 10 (default 0: the plain silhouette)\n"
            );
    fprintf(out,
            "  --band C,W[,R,G,B,A] the banded transfer function of section 4: opacity A (default:\n"
            "                      the transfer function's at the centre) at the centre C, falling\n"
            "                      linearly to 0 at C - W and C + W (fractions of the grid's scalar\n"
            "                      range), colour R,G,B (default: the TF's); only the cells the band can\n"
            "                      reach are drawn, found by the 256 x 256 min/max cell index\n"
            "  --band-cycle N      N frames with the centre moved by 1/N of the range each (wrapping),\n"
            "                      written as OUT-000.png ... (1 <= N <= 1000)\n"
            "  --box F6            section 5: draw only the cells whose origin (grid point i,j,k of\n"
            "                      cell i,j,k) lies in the box FX0,FY0,FZ0,FX1,FY1,FZ1, given as\n"
            "                      fractions of the grid's bounding box (of every block's on multi-\n"
            "                      block input: cells listed with their block); with --band, the\n"
            "                      cells of both\n"
            "  --list-cells N      with --box: print up to N of its cells (computational indices,\n"
            "                      origin, value, range): the inverse map\n"
            "  --origins           draw the drawn cells' origins as points over the image\n"
            "  --blend B           how thickness becomes opacity (section 3.2; not depthless):\n"
            "                      linear     one pass, vertex alpha 1 - exp(-tau d/U) Gouraud-\n"
            "                                 interpolated (the hardware default)\n"
            "                      multipass  quadratics in x = d/dmax through the 8-bit blender:\n"
            "                                 by default two (SA,MSA) passes per cell with alpha\n"
            "                                 1 - exp(-t/2) (2x the primitives; with an 8-bit buffer\n"
            "                                 a cell thinner than one 8-bit step of difference is\n"
            "                                 drawn once); --multipass-fit paper: the paper's three\n"
            "                                 passes, twice (ZERO,MSA) with alpha s*x, then (SA,ONE)\n"
            "                                 adding C*q(x), q the least-squares quadratic\n"
            "                      exact      1 - exp(-tau d/U) per fragment from the interpolated\n"
            "                                 thickness: beyond what the VGX could do, float buffer\n"
            "                                 only (default framebuffer f32; u8 is an error; with\n"
            "                                 both, the u8 buffer gets the linear alpha)\n"
            "                      multipass and exact scale the extinction by --opacity (as raycast\n"
            "                      does); faces-depth then draws only its front-facing faces.\n"
            "  --order M           visibility order: bfsdfs (default) or centroid\n"
            "  --framebuffer F     u8 (the VGX's 8 bits), f32 (float shadow buffer) or both; default\n"
            "                      u8 for .png, f32 for .exr. A .png is written from the u8 buffer and\n"
            "                      an .exr from the f32 buffer when present, else from the other one.\n"
            "                      PNGs are RGB (under SA,MSA the alpha channel is not coverage);\n"
            "                      EXRs are float RGBA.\n"
            );
    fprintf(out,
            "  --float-out F.exr   also write the f32 buffer to F.exr (float RGBA), so one run gives\n"
            "                      the u8 (-o) and f32 images of the same primitives; implies\n"
            "                      --framebuffer both when --framebuffer is not given (u8 is an error)\n"
            "  --dither D          on or off (default off): the pipeline's ordered dither of the 8-bit\n"
            "                      colour (as cvr raster's 'dither'); the f32 buffer is not dithered\n"
            "  --product P         round (default: exact round-to-nearest of a*b/255) or trunc (the\n"
            "                      hardware's (c*(f+1)) >> 8): the 8-bit blender's product rule (as\n"
            "                      cvr raster's 'product'); the f32 buffer is not affected\n"
            "  --threads N         raster threads (and incoherent/tetra structure threads), 0 = all\n"
            "                      cores (default 0); output is identical\n"
            "  --background R,G,B,A  clear colour, each in [0, 1] (default 0,0,0,1)\n"
            "  -o, --output FILE   output image, .png or .exr\n"
            "  --timings           print 'timings: sort S s  structures S s  render S s' (Table 1:\n"
            "                      visibility sort, making data structures, single-pass rendering;\n"
            "                      wall-clock seconds)\n"
            "  --stats             print the pipeline's primitive, fragment and precision counters;\n"
            "                      lost (fragments that left the 8-bit pixel unchanged while the\n"
            "                      float one changed) needs both buffers, so --stats and --lost-map\n"
            "                      draw into u8 and f32 whatever --framebuffer says (the image\n"
            "                      written is the same bytes; saturated is then the 8-bit count);\n"
            "                      with --blend multipass --framebuffer f32 lost is n/a\n"
            "  --lost-map F.png    write where precision goes: per pixel the number n of fragments the\n"
            "                      8-bit blend lost (as --stats' lost), colour = heatmap (black, blue,\n"
            "                      green, yellow, red) of log(1 + n) / log(1 + max); the total and max\n"
            "                      are printed (exact but slower: every fragment takes the reference\n"
            "                      path; image and counters unchanged)\n"
            "  --compare TRUTH     print the image metrics of this render against TRUTH (an oracle\n"
            "                      image from --method raycast, or any PNG/EXR of the same size)\n"
            "  --heatmap ERR.png   with --compare: write the error map (see cvr help diff)\n"
            "  --supersample N     raycast only: N x N rays per pixel (default 1)\n"
            "  --multipass-fit F   with --blend multipass: consistent (default: emission 1 - (1 - s x)^2,\n"
            "                      the complement of the end-matched attenuation (1 - s x)^2) or paper\n"
            "                      (the paper's separately fitted least-squares quadratics)\n"
            "  --vertex-colour R   what a polygon vertex carries (faces-depth, splat, incoherent,\n"
            "                      tetra): mean (default, the paper's: TF of the mean of the entry\n"
            "                      and exit scalars, alpha from the thickness), integral (emission\n"
            "                      E and transmittance T integrated exactly along the vertex's ray\n"
            "                      segment through the cell, as raycast does: colour E/(1-T), alpha\n"
            "                      1-T, SA,MSA), integral-premul (colour E, blend ONE,MSA) or\n"
            "                      integral-refined (integral, each polygon refined at its centroid\n"
            "                      and edge midpoints: the most accurate); the integral rules scale\n"
            "                      the extinction by --opacity; not with --multipass-fit paper\n");
    fputs(CLI_LIMITS_HELP "\nexit status: 0 ok, 2 usage or input error\n", out);
}

enum {
    OPT_METHOD = 0x2000,
    OPT_TF,
    OPT_UNIT,
    OPT_INTENSITY,
    OPT_OPACITY,
    OPT_VARIANT,
    OPT_SPLAT_OVERLAP,
    OPT_FB,
    OPT_ORDER,
    OPT_THREADS,
    OPT_BACKGROUND,
    OPT_TIMINGS,
    OPT_STATS,
    OPT_HELP,
    OPT_COMPARE,
    OPT_HEATMAP,
    OPT_SUPERSAMPLE,
    OPT_BLEND,
    OPT_BAND,
    OPT_BAND_CYCLE,
    OPT_BOX,
    OPT_LIST_CELLS,
    OPT_ORIGINS,
    OPT_MPFIT,
    OPT_DITHER,
    OPT_PRODUCT,
    OPT_FLOAT_OUT,
    OPT_LOST_MAP,
    OPT_VERTEX_COLOUR
};

static int ends_with(const char *s, const char *suf)
{
    size_t n = strlen(s), m = strlen(suf);
    return n >= m && strcasecmp(s + n - m, suf) == 0;
}

static int parse_background(const char *sub, const char *s, float bg[4])
{
    char buf[256];
    if (!s || strlen(s) >= sizeof buf) goto bad;
    strcpy(buf, s);
    char *save = NULL, *tok = strtok_r(buf, ",", &save);
    for (int i = 0; i < 4; i++) {
        double v;
        if (!tok || cli_parse_double(sub, "--background", tok, &v)) goto bad;
        if (v < 0.0 || v > 1.0) goto bad;
        bg[i] = (float)v;
        tok = strtok_r(NULL, ",", &save);
    }
    if (tok) goto bad;
    return 0;
bad:
    cli_error(sub, "--background: expected R,G,B,A with each in [0, 1], got '%s'", s ? s : "");
    return -1;
}

static int parse_scale(const char *sub, const char *opt, const char *arg, int strictly_positive, double *out)
{
    double v;
    if (cli_parse_double(sub, opt, arg, &v)) return -1;
    if (strictly_positive ? !(v > 0.0) : v < 0.0) {
        cli_error(sub, "%s: must be %s, got '%s'", opt, strictly_positive ? "> 0" : ">= 0", arg);
        return -1;
    }
    *out = v;
    return 0;
}

/* MB8: `cvr render` over every block of a multi-block input (issue 31): the oracle across the
 * blocks (cvr_multiblock_raycast_render) or a projection method drawn into one framebuffer
 * (cvr_renderer_draw_multiblock: the cells in one order across blocks, MBV1-MBV6, each run of one
 * block's cells drawn by that block's renderer, MBO5-MBO7). The camera fits the bounds of every block, the transfer function spans the
 * scalar range of every block, the default unit distance is the whole grid's. What a single grid
 * writes (-o, --float-out, --compare, --timings) is written the same way.
 * MB9 (§4, §5 and the counters over every block): --box is fractions of the bounding box of every
 * block (the box the camera fits), each block's cells with their origin in it selected and
 * listed with their block (--list-cells); --band's transfer function spans every block's range,
 * each block's cells chosen by its own band index (B1-B2: a superset of the cells the band
 * reaches; B3 makes the image the same as with every cell); both drawn by
 * cvr_renderer_draw_multiblock_select; --origins draws each block's selected origins after the
 * volume; --stats prints the raster's counters of the whole draw (taken before --origins' points;
 * lost counted as for one grid, L2: both buffers), the draw's cells and cycles summed over the
 * blocks and a "blocks:" line (runs, components, seconds); --lost-map is one map of the whole
 * draw. A point-matched split so gives the one grid's bytes where the order is the same
 * (tests/test_multiblock_render_options.c). */
typedef struct mb_extra {
    const cli_band *band; /* band->on: §4 */
    int use_box;          /* §5: boxf, listing list_cells (-1: silent) */
    const double *boxf;
    int list_cells, origins, stats, lost_na;
    const char *lost_map;
} mb_extra;
static int sess_load_tf(const char *sub, cvr_ctx *ctx, const cli_render_session *sess, const char *tfpath,
                        const char *preset, cvr_tf **tf);
static int sess_encode(const char *sub, cvr_ctx *ctx, cli_render_session *sess, const cvr_image *img, int channels);
static int sess_mb_bands(const char *sub, cvr_ctx *ctx, cli_render_session *sess, cvr_band_index *const **index,
                         cli_band_held *held);

static int render_multiblock(const char *sub, cvr_ctx *ctx, const cvr_multiblock *mb, const cvr_view_params *vp,
                             const char *tfpath, const char *preset, const cvr_render_opts *ro, int raycast,
                             int threads, int supersample, int fb_draw, int fbmode, int dither, int product,
                             const char *outpath, int is_png, const char *float_out, const char *compare,
                             const char *heatmap, int timings, cli_render_session *sess, const cli_render_hook *hook,
                             const mb_extra *x)
{
    int rc = 2;
    uint8_t *sel = NULL;        /* MB9: --box's cells, every block's at its cell offset */
    const uint8_t **bsel = NULL; /* and per block */
    cvr_tf *tf = NULL;
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    cvr_trace *trace = NULL;    /* a hook's probe (cvr pick) */
    cvr_mb_cells *cells = NULL; /* and which block and cell drew each primitive (MC1-MC3) */
    cvr_image img = {0, 0, CVR_PIXEL_U8, NULL, NULL};
    cvr_camera cam;
    double lo[3], hi[3], smin, smax;
    cvr_multiblock_bounds(mb, lo, hi);
    if (cli_fit_camera_box(sub, lo, hi, vp, &cam)) goto done;
    if (sess_load_tf(sub, ctx, sess, tfpath, preset, &tf)) goto done; /* S6 in a session, else --tf */
    cvr_multiblock_scalar_range(mb, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    for (int b = 0; b < cvr_multiblock_num_blocks(mb); b++) /* SC3 for each block */
        if (cli_check_scalar(sub, cvr_multiblock_block(mb, b), tf)) goto done;
    const int nb = cvr_multiblock_num_blocks(mb);
    if (raycast) {
        cvr_raycast_opts o = CVR_RAYCAST_OPTS_INIT;
        o.unit_distance = ro->unit_distance; /* <= 0: the whole grid's default */
        o.intensity = ro->intensity;
        o.opacity = ro->opacity;
        o.threads = threads;
        o.supersample = supersample;
        for (int c = 0; c < 4; c++) o.background[c] = ro->background[c];
        cvr_raycast_stats st;
        if (cvr_multiblock_raycast_render(ctx, mb, tf, &cam, &o, &img, &st)) {
            cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
            goto done;
        }
        if (sess) { /* S7: the bytes cvr_image_write gives the file (RGBA PNG, float EXR), in memory */
            rc = sess_encode(sub, ctx, sess, &img, 4) ? 2 : 0;
            goto done;
        }
        if (cvr_image_write(ctx, outpath, &img)) {
            cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
            goto done;
        }
        if (timings) printf("timings: raycast %.4f s\n", st.seconds);
        if (compare && cli_render_compare(sub, &img, compare, heatmap)) goto done;
        printf("wrote: %s (%dx%d, raycast, %d blocks, f32 image)\n", cli_shown_path(outpath), vp->width, vp->height, nb);
        rc = 0;
        goto done;
    }
    if (cvr_fb_create(ctx, vp->width, vp->height, (cvr_fb_mode)fb_draw, &fb) || cvr_raster_create(ctx, fb, &ra) ||
        cvr_raster_threads(ra, threads) || (dither >= 0 && cvr_raster_dither(ra, dither)) ||
        (product >= 0 && cvr_raster_product_rule(ra, (cvr_product_rule)product))) {
        cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
        goto done;
    }
    cvr_fb_clear(fb, ro->background[0], ro->background[1], ro->background[2], ro->background[3]);
    if (x->use_box) { /* MB9: §5 over every block */
        const size_t nc = cvr_multiblock_num_cells(mb);
        sel = malloc(nc ? nc : 1);
        bsel = malloc((size_t)nb * sizeof *bsel);
        if (!sel || !bsel) {
            cli_error(sub, "out of memory");
            goto done;
        }
        for (int b = 0; b < nb; b++) bsel[b] = sel + cvr_multiblock_cell_offset(mb, b);
        if (cli_restrict_blocks(sub, ctx, mb, x->boxf, sess ? -1 : x->list_cells, sel)) goto done;
    }
    if (x->band->on) { /* MB9: §4 over every block, an index per block (a session keeps them, S3) */
        cli_band_held held = {NULL, NULL, NULL};
        cvr_band_index *const *index = NULL;
        if (sess && sess_mb_bands(sub, ctx, sess, &index, &held)) goto done;
        rc = cli_render_band_blocks(sub, ctx, mb, ra, fb, tf, ro, threads, x->band, outpath, is_png, timings, sel,
                                    x->origins, &cam, index, sess ? &held : NULL);
        goto done;
    }
    cvr_mb_draw_info info;
    /* R23: a hook's probe (cvr pick) and --lost-map trace the draw */
    if ((hook && hook->probe) || x->lost_map) {
        cvr_trace_opts to = CVR_TRACE_OPTS_INIT;
        if (hook && hook->probe) to = *hook->probe;
        to.lost_map = to.lost_map || x->lost_map != NULL;
        if (cvr_trace_create(ctx, &to, &trace) || cvr_raster_set_trace(ra, trace)) {
            cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
            goto done;
        }
    }
    if (hook && hook->probe) { /* cvr pick: the probe traces the draw, every block's cells recorded */
        if (cvr_mb_cells_create(ctx, &cells) ||
            cvr_renderer_draw_multiblock_recorded(ctx, mb, ro->method, tf, ro, &cam, threads, ra, &info, cells)) {
            cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
            goto done;
        }
    } else if (cvr_renderer_draw_multiblock_select(ctx, mb, ro->method, tf, ro, &cam, threads, ra, bsel, &info)) {
        cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
        goto done;
    }
    cvr_raster_stats last, drawn; /* MB9: the whole draw's counters, before --origins' points */
    cvr_raster_get_stats(ra, &last, &drawn);
    if (x->origins && cli_draw_origins_blocks(sub, ctx, mb, &cam, tf, sel, ra)) goto done;
    uint64_t lost_total = 0;
    uint32_t lost_max = 0;
    if (x->lost_map && cli_write_lost_map(sub, ctx, trace, x->lost_map, &lost_total, &lost_max)) goto done;
    if (hook && !outpath) { /* cvr pick without an image */
        cli_render_done d = {ctx, NULL, fb, ra, NULL, trace, ro->method, ro->blend, mb, cells};
        rc = hook->after(hook->user, &d);
        goto done;
    }
    /* O1 */
    cvr_pixel_type which = is_png ? CVR_PIXEL_U8 : CVR_PIXEL_F32;
    if (which == CVR_PIXEL_U8 && fbmode == CVR_FB_F32) which = CVR_PIXEL_F32;
    if (which == CVR_PIXEL_F32 && fbmode == CVR_FB_U8) which = CVR_PIXEL_U8;
    cvr_status st = cvr_fb_to_image(ctx, fb, which, &img);
    if (st == CVR_OK && sess) { /* S7: the PNG's bytes in memory (a session's EXR is the oracle's only) */
        rc = sess_encode(sub, ctx, sess, &img, 3) ? 2 : 0;
        goto done;
    }
    if (st == CVR_OK) st = is_png ? cvr_image_write_png(ctx, outpath, &img, 3) : cvr_image_write_exr(ctx, outpath, &img, 0);
    if (st == CVR_OK && float_out) { /* O2 */
        cvr_image fimg = {0, 0, CVR_PIXEL_U8, NULL, NULL};
        st = cvr_fb_to_image(ctx, fb, CVR_PIXEL_F32, &fimg);
        if (st == CVR_OK) st = cvr_image_write_exr(ctx, float_out, &fimg, 0);
        cvr_image_free(&fimg);
    }
    if (st) {
        cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
        goto done;
    }
    if (hook) {
        cli_render_done d = {ctx, NULL, fb, ra, NULL, trace, ro->method, ro->blend, mb, cells};
        rc = hook->after(hook->user, &d);
        goto done;
    }
    if (timings) /* summed over the blocks */
        printf("timings: sort %.4f s  structures %.4f s  render %.4f s\n", info.sort_s, info.structures_s, info.render_s);
    if (x->stats) { /* MB9: one grid's lines (the arrangement's is per renderer: not printed), then the blocks' */
        printf("cells: drawn %llu  skipped %llu  cycles %zu\n", (unsigned long long)info.cells_drawn,
               (unsigned long long)info.cells_skipped, info.cycles);
        if (x->lost_na || drawn.lost == CVR_RASTER_NOT_COUNTED) /* L2; R16b */
            printf("stats: primitives %llu  fragments %llu  lost n/a (needs an 8-bit buffer: --framebuffer both)  "
                   "saturated %llu\n",
                   (unsigned long long)drawn.primitives, (unsigned long long)drawn.fragments,
                   (unsigned long long)drawn.saturated);
        else
            printf("stats: primitives %llu  fragments %llu  lost %llu  saturated %llu\n",
                   (unsigned long long)drawn.primitives, (unsigned long long)drawn.fragments,
                   (unsigned long long)drawn.lost, (unsigned long long)drawn.saturated);
        printf("blocks: %d  runs %zu  components %zu  sort %.4f s  structures %.4f s  render %.4f s", info.blocks,
               info.runs, info.components, info.sort_s, info.structures_s, info.render_s);
        if (ro->method == CVR_METHOD_TETRA) printf("  tet_nonconforming %zu", info.tet_nonconforming); /* MBO10 */
        printf("\n");
    }
    if (compare && cli_render_compare(sub, &img, compare, heatmap)) goto done;
    printf("wrote: %s (%dx%d, %s, %d blocks, %s buffer)\n", cli_shown_path(outpath), vp->width, vp->height,
           cvr_method_name(ro->method), nb, which == CVR_PIXEL_U8 ? "u8" : "f32");
    if (float_out)
        printf("wrote: %s (%dx%d, %s, %d blocks, f32 buffer)\n", cli_shown_path(float_out), vp->width, vp->height,
               cvr_method_name(ro->method), nb);
    if (x->lost_map) /* L1 */
        printf("wrote: %s (%dx%d, lost-fragment map: %llu lost in all, at most %lu at one pixel; colour = heatmap of "
               "log(1 + n) / log(1 + %lu))\n",
               cli_shown_path(x->lost_map), vp->width, vp->height, (unsigned long long)lost_total,
               (unsigned long)lost_max, (unsigned long)(lost_max ? lost_max : 1));
    rc = 0;
done:
    free(sel);
    free(bsel);
    cvr_image_free(&img);
    cvr_raster_destroy(ra);
    cvr_trace_destroy(trace);
    cvr_mb_cells_destroy(cells);
    cvr_fb_destroy(fb);
    cvr_tf_destroy(tf);
    return rc;
}

/* O3: where each option acts (issue 27: every option either acts or is refused, exit 2 with a
 * message). An option given with a method, blend or framebuffer outside its row is refused by
 * check_applies. Options without a row act with every method, blend and framebuffer (grid,
 * view, transfer function, --intensity, --opacity, --background, --threads, --timings,
 * --compare, the limits) or are checked by their own rule below or in the library (--variant,
 * --splat-overlap, --vertex-colour, --band-cycle, --list-cells, --heatmap, --float-out). tests/test_cli_render_options.c runs
 * every option of `cvr help render` against every method x blend x framebuffer and checks that
 * each is refused or changes the output. */
enum { AM_DL = 1, AM_FD = 2, AM_SP = 4, AM_IN = 8, AM_TE = 16, AM_RC = 32 };
enum { AM_PROJ = AM_DL | AM_FD | AM_SP | AM_IN | AM_TE, AM_DEPTH = AM_FD | AM_SP | AM_IN | AM_TE, AM_ALL = 63 };
enum { AB_LIN = 1, AB_MP = 2, AB_EX = 4, AB_ANY = 7 };
enum { AF_U8 = 1, AF_F32 = 2, AF_BOTH = 4, AF_ANY = 7, AF_HAS8 = AF_U8 | AF_BOTH };
typedef struct opt_rule {
    const char *name;               /* the long option, without -- */
    unsigned methods, blends, fbs;  /* AM_*, AB_* (projection methods only), AF_* */
    const char *why;                /* said when refused */
} opt_rule;
static const opt_rule opt_rules[] = {
    {"supersample", AM_RC, AB_ANY, AF_ANY, "it sets the oracle's rays per pixel"},
    {"unit-distance", AM_DEPTH | AM_RC, AB_ANY, AF_ANY, "depthless projection has no thickness"},
    {"blend", AM_PROJ, AB_ANY, AF_ANY, "the oracle integrates exactly; it has no blend"},
    {"framebuffer", AM_PROJ, AB_ANY, AF_ANY, "the oracle writes a float image; it has no framebuffer"},
    {"order", AM_PROJ, AB_ANY, AF_ANY, "the oracle walks rays; it draws no cells in order"},
    {"stats", AM_PROJ, AB_ANY, AF_ANY, "the oracle draws no primitives or fragments"},
    {"multipass-fit", AM_DEPTH, AB_MP, AF_ANY, "it picks the quadratics of --blend multipass"},
    {"dither", AM_PROJ, AB_ANY, AF_HAS8, "the ordered dither acts on the 8-bit buffer only"},
    {"product", AM_PROJ, AB_ANY, AF_HAS8, "the product rule is the 8-bit blender's"},
    {"lost-map", AM_PROJ, AB_ANY, AF_ANY, "the oracle draws no fragments"},
    {"box", AM_PROJ, AB_ANY, AF_ANY, "the oracle draws every cell"},
    {"origins", AM_PROJ, AB_ANY, AF_ANY, "the oracle draws no points"},
    {"band", AM_PROJ, AB_ANY, AF_ANY, "the oracle draws every cell"},
};

static void mask_names(char *buf, size_t n, unsigned mask, const char *const *names, int count)
{
    size_t used = 0;
    buf[0] = 0;
    for (int i = 0, k = 0; i < count; i++)
        if (mask & (1u << i)) {
            int w = snprintf(buf + used, n - used, "%s%s", k++ ? ", " : "", names[i]);
            if (w < 0 || (size_t)w >= n - used) return;
            used += (size_t)w;
        }
}

/* O3: refuse the first given option whose row excludes the method, blend or framebuffer.
 * method_bit: AM_*; blend: cvr_blend_mode; fb: CVR_FB_*; fb_given: --framebuffer was given. */
static int check_applies(const char *sub, const char *const *given, int ngiven, unsigned method_bit,
                         const char *method, cvr_blend_mode blend, int fb, int fb_given)
{
    static const char *const mnames[] = {"depthless", "faces-depth", "splat", "incoherent", "tetra", "raycast"};
    static const char *const bnames[] = {"linear", "multipass", "exact"};
    static const char *const fnames[] = {"u8", "f32", "both"};
    const unsigned bbit = blend == CVR_BLEND_MULTIPASS ? AB_MP : blend == CVR_BLEND_EXACT ? AB_EX : AB_LIN;
    const unsigned fbit = fb == CVR_FB_U8 ? AF_U8 : fb == CVR_FB_F32 ? AF_F32 : AF_BOTH;
    char list[128];
    for (int g = 0; g < ngiven; g++)
        for (size_t k = 0; k < sizeof opt_rules / sizeof opt_rules[0]; k++) {
            const opt_rule *ru = &opt_rules[k];
            if (strcmp(ru->name, given[g]) != 0) continue;
            if (!(ru->methods & method_bit)) {
                mask_names(list, sizeof list, ru->methods, mnames, 6);
                cli_error(sub, "--%s applies to --method %s only (got --method %s: %s)", ru->name, list, method, ru->why);
                return -1;
            }
            if (method_bit == AM_RC) continue;
            if (!(ru->blends & bbit)) {
                mask_names(list, sizeof list, ru->blends, bnames, 3);
                cli_error(sub, "--%s needs --blend %s (got --blend %s: %s)", ru->name, list, bnames[bbit == AB_LIN ? 0 : bbit == AB_MP ? 1 : 2],
                          ru->why);
                return -1;
            }
            if (!(ru->fbs & fbit)) {
                mask_names(list, sizeof list, ru->fbs, fnames, 3);
                cli_error(sub, "--%s needs --framebuffer %s (got %s%s: %s)", ru->name, list,
                          fnames[fbit == AF_U8 ? 0 : fbit == AF_F32 ? 1 : 2], fb_given ? "" : ", the default for the output",
                          ru->why);
                return -1;
            }
        }
    return 0;
}

/* ---- S1-S4: the session of cvr explore (cli.h) ----
 * S1 one grid, loaded once; one context (the command line's limits, cli_ctx_create) for it all.
 * S2 one renderer per method (SESS_RENDERERS = CVR_METHOD_COUNT), made at its first use (cvr
 *    explore makes the preview's and the page's first method's at start) and kept: none is
 *    replaced, so a method change or the preview after it never pays for a construction (with
 *    two kept, the least recently used replaced, the first depthless preview after a method
 *    change cost a new renderer: 54 ms against 26-30 ms on the blunt fin). Each keeps
 *    the camera and order of its last set_view, and a request with the same (every field equal)
 *    draws without a new set_view: the sort and per-view structures are a pure function of grid,
 *    camera and order (the library's determinism rule), so the bytes are those of a fresh run.
 * S3 the band index (§4) made at the first --band and kept: it depends on the grid only.
 * S4 framebuffer, raster and transfer function are made per request, as cvr render makes them.
 * S7 a multi-block input (cli_render_session_create_blocks): every call runs cvr render's MB8
 *    path (render_multiblock) on the blocks held, with the same refusals and messages; it keeps no
 *    renderer between calls (cvr_renderer_draw_multiblock makes each block's per draw), only
 *    the band index of each block (S3, MB9), and its image goes into memory as the file's bytes
 *    (sess_encode). */
enum { SESS_RENDERERS = CVR_METHOD_COUNT };
typedef struct sess_renderer {
    cvr_renderer *r;
    cvr_method_id method;
    int have_view;
    cvr_camera cam;
    cvr_order_method order;
} sess_renderer;
struct cli_render_session {
    cvr_ctx *ctx;
    cvr_grid *grid;
    cvr_multiblock *mb; /* S7: the blocks of a multi-block input (grid NULL then) */
    cvr_band_index *band;
    cvr_band_index **bands; /* S3 with S7: one index per block, made at the first --band (MB9) */
    sess_renderer rs[SESS_RENDERERS]; /* S2: rs[m] is method m's */
    /* one call's output */
    int exr;
    unsigned char *out;
    size_t len;
    /* S6: the next call's transfer function from memory (cli_render_session_set_tf), or none */
    const char *tf_text, *tf_name, *tf_preset;
    size_t tf_len;
};

void cli_render_session_set_tf(cli_render_session *s, const char *text, size_t len, const char *name, const char *preset)
{
    s->tf_text = text;
    s->tf_len = len;
    s->tf_name = name;
    s->tf_preset = preset;
}

int cli_render_session_create(const char *sub, cvr_grid *g, cli_render_session **out)
{
    *out = NULL;
    cli_render_session *s = calloc(1, sizeof *s);
    if (!s || cli_ctx_create(&s->ctx) != CVR_OK) {
        cli_error(sub, "out of memory");
        free(s);
        cvr_grid_destroy(g);
        return -1;
    }
    s->grid = g;
    *out = s;
    return 0;
}

int cli_render_session_create_blocks(const char *sub, cvr_multiblock *mb, cli_render_session **out)
{
    *out = NULL;
    cli_render_session *s = calloc(1, sizeof *s);
    if (!s || cli_ctx_create(&s->ctx) != CVR_OK) {
        cli_error(sub, "out of memory");
        free(s);
        cvr_multiblock_destroy(mb);
        return -1;
    }
    s->mb = mb;
    *out = s;
    return 0;
}

/* S6: the transfer function of a call: the session's text from memory, else cli_load_tf's --tf */
static int sess_load_tf(const char *sub, cvr_ctx *ctx, const cli_render_session *sess, const char *tfpath,
                        const char *preset, cvr_tf **tf)
{
    if (sess && sess->tf_text) {
        if (sess->tf_preset ? cvr_tf_parse_preset(ctx, sess->tf_text, sess->tf_len, sess->tf_name, sess->tf_preset, tf)
                            : cvr_tf_parse(ctx, sess->tf_text, sess->tf_name, tf)) {
            cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
            return -1;
        }
        return 0;
    }
    return cli_load_tf(sub, ctx, tfpath, preset, tf);
}

/* S3 with S7 (MB9): the session's band index of every block (made at the first --band) into
 * *index, and where the frame's PNG goes into *held. 0, or -1 printed. */
static int sess_mb_bands(const char *sub, cvr_ctx *ctx, cli_render_session *sess, cvr_band_index *const **index,
                         cli_band_held *held)
{
    const int nb = cvr_multiblock_num_blocks(sess->mb);
    if (!sess->bands) {
        if (!(sess->bands = calloc((size_t)nb, sizeof *sess->bands))) {
            cli_error(sub, "out of memory");
            return -1;
        }
        for (int b = 0; b < nb; b++)
            if (cvr_band_index_create(ctx, cvr_multiblock_block(sess->mb, b), &sess->bands[b])) {
                cli_error(sub, "block %d of %d: %s", b, nb, cvr_ctx_errmsg(ctx));
                for (int k = 0; k < b; k++) cvr_band_index_destroy(sess->bands[k]);
                free(sess->bands);
                sess->bands = NULL;
                return -1;
            }
    }
    *index = sess->bands;
    held->index = NULL;
    held->png = &sess->out;
    held->png_len = &sess->len;
    return 0;
}

/* S7: a call's image into memory as the bytes its file would hold: the EXR (sess->exr) or the PNG
 * of channels 3 or 4, as cvr_image_write_png / cvr_image_write give them. 0, or -1 printed. */
static int sess_encode(const char *sub, cvr_ctx *ctx, cli_render_session *sess, const cvr_image *img, int channels)
{
    if (sess->exr ? cvr_image_encode_exr(ctx, img, 0, &sess->out, &sess->len)
                  : cvr_image_encode_png(ctx, img, channels, &sess->out, &sess->len)) {
        cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
        return -1;
    }
    return 0;
}

void cli_render_session_destroy(cli_render_session *s)
{
    if (!s) return;
    for (int b = 0; s->bands && b < cvr_multiblock_num_blocks(s->mb); b++) cvr_band_index_destroy(s->bands[b]);
    free(s->bands);
    cvr_multiblock_destroy(s->mb);
    for (int i = 0; i < SESS_RENDERERS; i++) cvr_renderer_destroy(s->rs[i].r);
    cvr_band_index_destroy(s->band);
    cvr_grid_destroy(s->grid);
    cvr_ctx_destroy(s->ctx);
    free(s->out);
    free(s);
}

static int cam_equal(const cvr_camera *a, const cvr_camera *b)
{
    int eq = a->width == b->width && a->height == b->height && a->perspective == b->perspective &&
             a->scale == b->scale && a->focal == b->focal && a->cx == b->cx && a->cy == b->cy;
    for (int k = 0; k < 3; k++)
        eq &= a->right[k] == b->right[k] && a->up[k] == b->up[k] && a->back[k] == b->back[k] && a->eye[k] == b->eye[k] &&
              a->center[k] == b->center[k];
    return eq;
}

/* S2: the session's renderer of method m (made when there is none); NULL on an error (ctx's message) */
static sess_renderer *sess_renderer_get(cli_render_session *s, cvr_method_id m)
{
    if ((int)m < 0 || (int)m >= (int)SESS_RENDERERS) { /* cvr_method_from_name gave it: not reached; the library's message */
        cvr_renderer *none = NULL;
        cvr_renderer_create(s->ctx, s->grid, m, &none);
        cvr_renderer_destroy(none);
        return NULL;
    }
    sess_renderer *h = &s->rs[m]; /* S2: slot m holds method m's renderer, once made */
    if (!h->r) {
        memset(h, 0, sizeof *h);
        if (cvr_renderer_create(s->ctx, s->grid, m, &h->r)) return NULL;
        h->method = m;
    }
    return h;
}

static int render_run(const char *sub, int argc, char **argv, const cli_render_hook *hook, cli_render_session *sess);

int cli_render_session_png(cli_render_session *s, int argc, char **argv, int exr, unsigned char **out, size_t *len)
{
    s->exr = exr;
    free(s->out);
    s->out = NULL;
    s->len = 0;
    int rc = render_run("render", argc, argv, NULL, s);
    if (rc == 0 && !s->out) {
        cli_error("render", "no image was made");
        rc = 2;
    }
    *out = rc == 0 ? s->out : NULL;
    *len = rc == 0 ? s->len : 0;
    if (rc == 0) s->out = NULL;
    return rc;
}

int cmd_render(int argc, char **argv) { return render_run("render", argc, argv, NULL, NULL); }

int cli_render_run(const char *sub, int argc, char **argv, const cli_render_hook *hook)
{
    return render_run(sub, argc, argv, hook, NULL);
}

static int render_run(const char *sub, int argc, char **argv, const cli_render_hook *hook, cli_render_session *sess)
{
    static const struct option longopts[] = {CLI_GRID_LONGOPTS,
                                             CLI_VIEW_LONGOPTS,
                                             {"method", required_argument, 0, OPT_METHOD},
                                             {"tf", required_argument, 0, OPT_TF},
                                             CLI_TF_LONGOPTS,
                                             {"unit-distance", required_argument, 0, OPT_UNIT},
                                             {"intensity", required_argument, 0, OPT_INTENSITY},
                                             {"opacity", required_argument, 0, OPT_OPACITY},
                                             {"variant", required_argument, 0, OPT_VARIANT},
                                             {"splat-overlap", required_argument, 0, OPT_SPLAT_OVERLAP},
                                             {"framebuffer", required_argument, 0, OPT_FB},
                                             {"order", required_argument, 0, OPT_ORDER},
                                             {"threads", required_argument, 0, OPT_THREADS},
                                             {"background", required_argument, 0, OPT_BACKGROUND},
                                             {"output", required_argument, 0, 'o'},
                                             {"timings", no_argument, 0, OPT_TIMINGS},
                                             {"stats", no_argument, 0, OPT_STATS},
                                             {"help", no_argument, 0, OPT_HELP},
                                             {"compare", required_argument, 0, OPT_COMPARE},
                                             {"heatmap", required_argument, 0, OPT_HEATMAP},
                                             {"supersample", required_argument, 0, OPT_SUPERSAMPLE},
                                             {"multipass-fit", required_argument, 0, OPT_MPFIT},
                                             {"blend", required_argument, 0, OPT_BLEND},
                                             {"band", required_argument, 0, OPT_BAND},
                                             {"band-cycle", required_argument, 0, OPT_BAND_CYCLE},
                                             {"box", required_argument, 0, OPT_BOX},
                                             {"list-cells", required_argument, 0, OPT_LIST_CELLS},
                                             {"origins", no_argument, 0, OPT_ORIGINS},
                                             {"dither", required_argument, 0, OPT_DITHER},
                                             {"product", required_argument, 0, OPT_PRODUCT},
                                             {"float-out", required_argument, 0, OPT_FLOAT_OUT},
                                             {"lost-map", required_argument, 0, OPT_LOST_MAP},
                                             {"vertex-colour", required_argument, 0, OPT_VERTEX_COLOUR},
                                             CLI_LIMITS_LONGOPTS,
                                             {0, 0, 0, 0}};
    cvr_view_params vp = CVR_VIEW_PARAMS_INIT;
    cli_grid_args ga = CLI_GRID_ARGS_INIT;
    cvr_render_opts ro = CVR_RENDER_OPTS_INIT;
    const char *method = NULL, *tfpath = NULL, *outpath = NULL, *compare = NULL, *heatmap = NULL;
    const char *preset = NULL; /* --preset NAME of a --tf FILE.json (cli_tf.c) */
    int fbmode = 0, threads = 0, timings = 0, stats = 0, supersample = 1, c;
    int set_variant = 0, set_overlap = 0, set_vcolour = 0; /* given on the command line */
    cli_band band = {0, 0, 1, 0.0, 0.0, {0.0, 0.0, 0.0, 0.0}};
    int set_cycle = 0, use_box = 0, list_cells = 0, set_list = 0, origins = 0;
    double boxf[6] = {0, 0, 0, 1, 1, 1};
    uint8_t *sel = NULL;
    /* P1: the pipeline's 8-bit state, named as cvr raster's script names it (dither on|off,
     * product round|trunc); -1 = not given (the pipeline's defaults: dither off, round). */
    int dither = -1, product = -1;
    const char *float_out = NULL;
    const char *lost_map = NULL; /* L1: --lost-map F.png */
    /* a hook's options after render's own (cli.h) */
    enum { NOPTS = sizeof longopts / sizeof longopts[0] - 1, MAX_HOOK_OPTS = 16 };
    struct option allopts[NOPTS + MAX_HOOK_OPTS + 1];
    memcpy(allopts, longopts, sizeof longopts);
    for (int k = 0; hook && hook->longopts && hook->longopts[k].name && k < MAX_HOOK_OPTS; k++) {
        allopts[NOPTS + k] = hook->longopts[k];
        allopts[NOPTS + k + 1] = longopts[NOPTS];
    }
    optind = sess ? 0 : 1; /* S5: 0 makes glibc's getopt start afresh (no state of an earlier argv) */
    opterr = 0;
    const char *given[64]; /* O3: the long options given, by name */
    int ngiven = 0, li = -1;
    while ((c = cli_getopt(sub, argc, argv, "o:", allopts, &li)) != -1) {
        if (li >= 0 && c != '?' && ngiven < (int)(sizeof given / sizeof given[0])) given[ngiven++] = allopts[li].name;
        li = -1;
        int r = cli_view_option(sub, c, optarg, &vp), grid_opt = 0;
        if (!r) grid_opt = r = cli_grid_option(sub, c, optarg, &ga);
        if (!r && !sess) r = cli_limits_option(sub, c, optarg);
        if (r < 0) return 2;
        if (r > 0 && !(sess && grid_opt)) continue;
        /* S5: a session's grid and limits are the command line's; it writes and prints nothing */
        if (sess && (grid_opt || c == OPT_TF || c == CLI_OPT_PRESET || c == 'o' || c == OPT_TIMINGS || c == OPT_STATS ||
                     c == OPT_HELP || c == OPT_COMPARE || c == OPT_HEATMAP || c == OPT_BAND_CYCLE || c == OPT_LIST_CELLS ||
                     c == OPT_FLOAT_OUT || c == OPT_LOST_MAP || (c >= CLI_OPT_MAX_PIXELS && c <= CLI_OPT_MAX_VIEW_BYTES))) {
            cli_error(sub, "this option names a file, a grid or a limit, or prints: not for an in-process render");
            return 2;
        }
        switch (c) {
        case OPT_METHOD: method = optarg; break;
        case OPT_TF: tfpath = optarg; break;
        case CLI_OPT_PRESET: preset = optarg; break;
        case OPT_UNIT:
            if (parse_scale(sub, "--unit-distance", optarg, 1, &ro.unit_distance)) return 2;
            break;
        case OPT_INTENSITY:
            if (parse_scale(sub, "--intensity", optarg, 0, &ro.intensity)) return 2;
            break;
        case OPT_OPACITY:
            if (parse_scale(sub, "--opacity", optarg, 0, &ro.opacity)) return 2;
            break;
        case OPT_VARIANT:
            set_variant = 1;
            if (!strcmp(optarg, "additive")) ro.variant = CVR_DEPTHLESS_ADDITIVE;
            else if (!strcmp(optarg, "opacity")) ro.variant = CVR_DEPTHLESS_OPACITY;
            else {
                cli_error(sub, "--variant: expected additive or opacity, got '%s'", optarg);
                return 2;
            }
            break;
        case OPT_SPLAT_OVERLAP:
            set_overlap = 1;
            if (cli_parse_double(sub, "--splat-overlap", optarg, &ro.splat_overlap)) return 2;
            if (!(ro.splat_overlap >= 0.0 && ro.splat_overlap <= 10.0)) {
                cli_error(sub, "--splat-overlap: must be in [0, 10], got '%s'", optarg);
                return 2;
            }
            break;
        case OPT_FB:
            if (!strcmp(optarg, "u8")) fbmode = CVR_FB_U8;
            else if (!strcmp(optarg, "f32")) fbmode = CVR_FB_F32;
            else if (!strcmp(optarg, "both")) fbmode = CVR_FB_BOTH;
            else {
                cli_error(sub, "--framebuffer: expected u8, f32 or both, got '%s'", optarg);
                return 2;
            }
            break;
        case OPT_ORDER:
            if (!strcmp(optarg, "bfsdfs")) ro.order = CVR_ORDER_BFSDFS;
            else if (!strcmp(optarg, "centroid")) ro.order = CVR_ORDER_CENTROID;
            else {
                cli_error(sub, "--order: expected bfsdfs or centroid, got '%s'", optarg);
                return 2;
            }
            break;
        case OPT_THREADS:
            if (cli_parse_int(sub, "--threads", optarg, 0, 256, &threads)) return 2;
            break;
        case OPT_BACKGROUND:
            if (parse_background(sub, optarg, ro.background)) return 2;
            break;
        case 'o': outpath = optarg; break;
        case OPT_TIMINGS: timings = 1; break;
        case OPT_STATS: stats = 1; break;
        case OPT_HELP: cli_help(sub, stdout); return 0;
        case OPT_COMPARE: compare = optarg; break;
        case OPT_MPFIT:
            if (!strcmp(optarg, "consistent")) ro.multipass_fit = CVR_MULTIPASS_CONSISTENT;
            else if (!strcmp(optarg, "paper")) ro.multipass_fit = CVR_MULTIPASS_PAPER;
            else {
                cli_error(sub, "--multipass-fit: expected consistent or paper, got '%s'", optarg);
                return 2;
            }
            break;
        case OPT_HEATMAP: heatmap = optarg; break;
        case OPT_SUPERSAMPLE:
            if (cli_parse_int(sub, "--supersample", optarg, 1, 16, &supersample)) return 2;
            break;
        case OPT_BAND:
            if (cli_parse_band(sub, optarg, &band)) return 2;
            break;
        case OPT_BOX:
            if (cli_parse_box(sub, optarg, boxf)) return 2;
            use_box = 1;
            break;
        case OPT_LIST_CELLS:
            if (cli_parse_int(sub, "--list-cells", optarg, 0, 1000000, &list_cells)) return 2;
            set_list = 1;
            break;
        case OPT_ORIGINS:
            origins = 1;
            break;
        case OPT_BAND_CYCLE:
            if (cli_parse_int(sub, "--band-cycle", optarg, 1, 1000, &band.frames)) return 2;
            set_cycle = 1;
            break;
        case OPT_DITHER:
            if (!strcmp(optarg, "on")) dither = 1;
            else if (!strcmp(optarg, "off")) dither = 0;
            else {
                cli_error(sub, "--dither: expected on or off, got '%s'", optarg);
                return 2;
            }
            break;
        case OPT_PRODUCT:
            if (!strcmp(optarg, "round")) product = CVR_PRODUCT_ROUND;
            else if (!strcmp(optarg, "trunc")) product = CVR_PRODUCT_TRUNC;
            else {
                cli_error(sub, "--product: expected round or trunc, got '%s'", optarg);
                return 2;
            }
            break;
        case OPT_FLOAT_OUT: float_out = optarg; break;
        case OPT_LOST_MAP: lost_map = optarg; break;
        case OPT_VERTEX_COLOUR:
            if (cvr_vertex_colour_from_name(NULL, optarg, &ro.vertex_colour)) {
                cli_error(sub, "--vertex-colour: expected mean, integral, integral-premul or integral-refined, got '%s'",
                          optarg);
                return 2;
            }
            set_vcolour = 1;
            break;
        case OPT_BLEND:
            if (cvr_blend_from_name(NULL, optarg, &ro.blend)) {
                cli_error(sub, "--blend: expected linear, multipass or exact, got '%s'", optarg);
                return 2;
            }
            break;
        default: {
            int h = hook && hook->option ? hook->option(hook->user, c, optarg) : 0;
            if (h < 0) return 2;
            if (h > 0) break;
            return cli_unhandled(sub, c);
        }
        }
    }
    if (optind < argc) {
        cli_error(sub, "unexpected argument '%s'", argv[optind]);
        return 2;
    }
    if (!method) {
        cli_error(sub, "--method depthless|faces-depth|splat|incoherent|tetra|raycast is required");
        return 2;
    }
    if (!outpath && !hook && !sess) {
        cli_error(sub, "-o OUT.png|OUT.exr is required");
        return 2;
    }
    /* a session's image is the PNG (or, with exr, the EXR) the file would hold */
    int is_png = sess ? !sess->exr : !outpath || ends_with(outpath, ".png");
    int is_exr = sess ? sess->exr : outpath && ends_with(outpath, ".exr");
    if (!is_png && !is_exr) {
        cli_error(sub, "-o %s: the output must end in .png or .exr", outpath);
        return 2;
    }
    /* O2: --float-out F.exr writes the f32 buffer too; it implies --framebuffer both when none
     * is given, needs a buffer with f32 (not u8), a projection method and no --band. */
    if (float_out) {
        if (!ends_with(float_out, ".exr")) {
            cli_error(sub, "--float-out %s: the float output must end in .exr", float_out);
            return 2;
        }
        if (fbmode == CVR_FB_U8) {
            cli_error(sub, "--float-out needs an f32 buffer: --framebuffer both or f32 (got u8)");
            return 2;
        }
        if (!fbmode) fbmode = CVR_FB_BOTH;
    }
    if (!fbmode) fbmode = (is_png && ro.blend != CVR_BLEND_EXACT) ? CVR_FB_U8 : CVR_FB_F32;
    if (heatmap && !compare) {
        cli_error(sub, "--heatmap needs --compare TRUTH");
        return 2;
    }
    int raycast = !strcmp(method, "raycast");
    /* options of one method only are an error with another (never silently ignored) */
    if (set_variant && strcmp(method, "depthless") != 0) {
        cli_error(sub, "--variant applies to --method depthless only (got --method %s)", method);
        return 2;
    }
    if (set_overlap && strcmp(method, "splat") != 0) {
        cli_error(sub, "--splat-overlap applies to --method splat only (got --method %s)", method);
        return 2;
    }
    if (set_cycle && !band.on) {
        cli_error(sub, "--band-cycle needs --band C,W");
        return 2;
    }
    if (set_list && !use_box) {
        cli_error(sub, "--list-cells needs --box");
        return 2;
    }
    if ((use_box || origins) && raycast) {
        cli_error(sub, "--box and --origins need a projection method (got --method raycast)");
        return 2;
    }
    if (set_vcolour && raycast) {
        cli_error(sub, "--vertex-colour needs a projection method (got --method raycast)");
        return 2;
    }
    if ((dither >= 0 || product >= 0 || float_out) && raycast) {
        cli_error(sub, "--dither, --product and --float-out need a projection method (got --method raycast)");
        return 2;
    }
    if (float_out && band.on) {
        cli_error(sub, "--float-out is not available with --band (each frame is one file)");
        return 2;
    }
    if (stats && band.on) { /* the band path prints its frames, not the raster's counters: refused, never ignored */
        cli_error(sub, "--stats is not available with --band (a band's frames are drawn through the min/max "
                       "cell index, whose draws keep no counters to print)");
        return 2;
    }
    if (lost_map && (!ends_with(lost_map, ".png") || raycast || band.on)) {
        cli_error(sub, "--lost-map F.png needs a .png name, a projection method and no --band (got %s, --method %s)",
                  lost_map, method);
        return 2;
    }
    if (hook && raycast) {
        cli_error(sub, "needs a projection method (--method raycast, the oracle, draws no fragments)");
        return 2;
    }
    if (hook && (band.on || set_cycle || compare || heatmap || timings || stats || use_box || set_list)) {
        cli_error(sub, "--band, --band-cycle, --box, --list-cells, --compare, --heatmap, --timings and --stats are "
                       "cvr render's only");
        return 2;
    }
    if (band.on && (raycast || compare)) {
        cli_error(sub, "--band needs a projection method and no --compare (got --method %s)", method);
        return 2;
    }

    {
        static const char *const mnames[] = {"depthless", "faces-depth", "splat", "incoherent", "tetra", "raycast"};
        unsigned mbit = 0;
        for (int k = 0; k < 6; k++)
            if (!strcmp(method, mnames[k])) mbit = 1u << k;
        int fb_given = 0;
        for (int k = 0; k < ngiven; k++) fb_given |= !strcmp(given[k], "framebuffer") || !strcmp(given[k], "float-out");
        if (mbit && check_applies(sub, given, ngiven, mbit, method, ro.blend, fbmode, fb_given)) return 2;
        /* O3: under depthless's additive variant (ONE, ONE) both product rules are exact */
        if (mbit == AM_DL && product >= 0 && ro.variant == CVR_DEPTHLESS_ADDITIVE) {
            cli_error(sub, "--product has no effect with --method depthless --variant additive (blend ONE,ONE: both "
                           "product rules are exact); use --variant opacity");
            return 2;
        }
    }
    /* L2: one lost count (issue 27). The lost counter (R16) compares the 8-bit pixel with the
     * float one, so --stats and --lost-map draw into both buffers whatever --framebuffer says:
     * the buffer asked for gets the same bytes as without its twin (tests/test_cli_render_options.c),
     * except multipass into f32 alone, whose thin cells an 8-bit buffer would draw in one pass
     * (B7): there the count is not made (--stats says so, --lost-map is refused). */
    int fb_draw = fbmode, lost_na = 0;
    if ((stats || lost_map) && !raycast && fbmode != CVR_FB_BOTH) {
        if (fbmode == CVR_FB_F32 && ro.blend == CVR_BLEND_MULTIPASS) {
            if (lost_map) {
                cli_error(sub, "--lost-map with --blend multipass needs --framebuffer u8 or both (an 8-bit buffer "
                               "changes which cells multipass draws in one pass, rule B7)");
                return 2;
            }
            lost_na = 1;
        } else fb_draw = CVR_FB_BOTH;
    }

    { /* F1 of cli_files.c: no output may be an input (the truth of --compare above all) or
       * another output */
        const cli_path in[] = {CLI_GRID_INPUTS(ga), {"--tf", tfpath}, {"--compare", compare}};
        const cli_path out[] = {{"-o", outpath}, {"--heatmap", heatmap}, {"--float-out", float_out},
                                {"--lost-map", lost_map}};
        if (cli_check_same_files(sub, in, 5, out, 4)) return 2;
    }
    if (sess && sess->exr && strcmp(method, "raycast") != 0) {
        cli_error(sub, "an in-process EXR is the oracle's (--method raycast) only");
        return 2;
    }
    cvr_ctx *ctx = sess ? sess->ctx : NULL;
    if (!sess && cli_ctx_create_tracked(&ctx)) {
        cli_error(sub, "out of memory");
        return 2;
    }
    int rc = 2;
    cvr_grid *g = NULL;
    cvr_multiblock *mb = NULL; /* MB8 */
    cvr_tf *tf = NULL;
    cvr_fb *fb = NULL;
    cvr_raster *ra = NULL;
    cvr_renderer *r = NULL;
    cvr_trace *trace = NULL;
    cvr_image img = {0, 0, CVR_PIXEL_U8, NULL, NULL};
    cvr_camera cam;
    if (!raycast && cvr_method_from_name(ctx, method, &ro.method)) {
        cli_error(sub, "--method: %s", cvr_ctx_errmsg(ctx));
        goto done;
    }
    if (sess) { /* S1, S7 */
        g = sess->grid;
        mb = sess->mb;
    } else if (cli_load_grid_or_blocks(sub, &ga, &g, &mb)) goto done; /* MB8; cvr pick too */
    if (mb) { /* MB8: every block (render_multiblock); MB9: --band, --box, --origins, --stats, --lost-map */
        const mb_extra x = {&band, use_box, boxf, list_cells, origins, stats, lost_na, lost_map};
        rc = render_multiblock(sub, ctx, mb, &vp, tfpath, preset, &ro, raycast, threads, supersample, fb_draw, fbmode,
                               dither, product, outpath, is_png, float_out, compare, heatmap, timings, sess, hook, &x);
        goto done;
    }
    if (cli_fit_camera(sub, g, &vp, &cam)) goto done;
    if (sess && sess->tf_text) { /* S6: as cli_load_tf parses the same text read from a file */
        if (sess->tf_preset ? cvr_tf_parse_preset(ctx, sess->tf_text, sess->tf_len, sess->tf_name, sess->tf_preset, &tf)
                            : cvr_tf_parse(ctx, sess->tf_text, sess->tf_name, &tf)) {
            cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
            goto done;
        }
    } else if (cli_load_tf(sub, ctx, tfpath, preset, &tf)) goto done;
    double smin, smax;
    cvr_grid_scalar_range(g, &smin, &smax);
    cvr_tf_set_range(tf, smin, smax);
    if (cli_check_scalar(sub, g, tf)) goto done; /* SC3 */
    if (raycast) { /* the oracle: no pipeline, a float image (render_compare.c) */
        double secs = 0.0;
        if (cli_render_raycast(sub, g, tf, &cam, &ro, threads, supersample, &img, &secs)) goto done;
        if (sess) { /* the bytes cvr_image_write gives the file: RGBA PNG, float EXR */
            if (sess->exr ? cvr_image_encode_exr(ctx, &img, 0, &sess->out, &sess->len)
                          : cvr_image_encode_png(ctx, &img, 4, &sess->out, &sess->len)) {
                cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
                goto done;
            }
            rc = 0;
            goto done;
        }
        if (cvr_image_write(ctx, outpath, &img)) {
            cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
            goto done;
        }
        if (timings) printf("timings: raycast %.4f s\n", secs);
        if (compare && cli_render_compare(sub, &img, compare, heatmap)) goto done;
        printf("wrote: %s (%dx%d, raycast, f32 image)\n", cli_shown_path(outpath), vp.width, vp.height);
        rc = 0;
        goto done;
    }
    if (cvr_fb_create(ctx, vp.width, vp.height, (cvr_fb_mode)fb_draw, &fb) || cvr_raster_create(ctx, fb, &ra) ||
        cvr_raster_threads(ra, threads) || (dither >= 0 && cvr_raster_dither(ra, dither)) ||
        (product >= 0 && cvr_raster_product_rule(ra, (cvr_product_rule)product))) {
        cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
        goto done;
    }
    sess_renderer *held = NULL; /* S2 */
    if (sess) {
        held = sess_renderer_get(sess, ro.method);
        if (held) r = held->r;
    } else if (cvr_renderer_create(ctx, g, ro.method, &r) != CVR_OK) r = NULL;
    if (!r || cvr_renderer_set_threads(r, threads)) {
        cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
        goto done;
    }
    cvr_fb_clear(fb, ro.background[0], ro.background[1], ro.background[2], ro.background[3]);
    if (held && held->have_view && held->order == ro.order && cam_equal(&held->cam, &cam)) {
        /* S2: the view this renderer already has */
    } else {
        if (held) held->have_view = 0;
        if (cvr_renderer_set_view(r, &cam, ro.order)) {
            cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
            goto done;
        }
        if (held) {
            held->have_view = 1;
            held->cam = cam;
            held->order = ro.order;
        }
    }
    if (use_box) { /* §5: restriction to the cells whose origins lie in the box */
        sel = malloc(cvr_grid_num_cells(g));
        if (!sel) {
            cli_error(sub, "out of memory");
            goto done;
        }
        if (cli_restrict(sub, ctx, g, boxf, sess ? -1 : list_cells, sel)) goto done;
    }
    if (band.on && sess) { /* S3, and the frame into memory */
        if (!sess->band && cvr_band_index_create(ctx, g, &sess->band)) {
            cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
            goto done;
        }
    }
    const cli_band_held held_band = {sess ? sess->band : NULL, sess ? &sess->out : NULL, sess ? &sess->len : NULL};
    if (band.on) { /* §4: the banded transfer function through the min/max cell index */
        rc = cli_render_band(sub, ctx, g, r, ra, fb, tf, &ro, &band, outpath, is_png, timings, sel, origins, &cam, sess ? &held_band : NULL);
        goto done;
    }
    /* R23: the lost-fragment map (--lost-map) and a hook's probe trace the draw (and --origins) */
    cvr_trace_opts to = CVR_TRACE_OPTS_INIT;
    if (hook && hook->probe) to = *hook->probe;
    to.lost_map = to.lost_map || lost_map != NULL;
    if ((to.lost_map || to.probe) &&
        (cvr_trace_create(ctx, &to, &trace) || cvr_raster_set_trace(ra, trace) || (hook && cvr_renderer_record_cells(r, 1)))) {
        cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
        goto done;
    }
    if (cvr_renderer_draw(r, tf, &ro, ra, sel) ||
        (origins && (cvr_draw_cell_origins(ctx, g, &cam, tf, sel, ra, NULL) || cvr_raster_flush(ra)))) {
        cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
        goto done;
    }
    uint64_t lost_total = 0;
    uint32_t lost_max = 0;
    if (lost_map && cli_write_lost_map(sub, ctx, trace, lost_map, &lost_total, &lost_max)) goto done;
    if (hook && !outpath) { /* cvr pick without an image */
        cli_render_done d = {ctx, g, fb, ra, r, trace, ro.method, ro.blend, NULL, NULL};
        rc = hook->after(hook->user, &d);
        goto done;
    }
    /* O1: .png from the u8 buffer, .exr from the f32 buffer, else from the buffer there is. */
    cvr_pixel_type which = is_png ? CVR_PIXEL_U8 : CVR_PIXEL_F32;
    if (which == CVR_PIXEL_U8 && fbmode == CVR_FB_F32) which = CVR_PIXEL_F32; /* the buffer asked for (L2) */
    if (which == CVR_PIXEL_F32 && fbmode == CVR_FB_U8) which = CVR_PIXEL_U8;
    cvr_status st = cvr_fb_to_image(ctx, fb, which, &img);
    if (st == CVR_OK && sess) { /* the PNG's bytes into memory, nothing printed */
        st = cvr_image_encode_png(ctx, &img, 3, &sess->out, &sess->len);
        if (st) cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
        else rc = 0;
        goto done;
    }
    if (st == CVR_OK) st = is_png ? cvr_image_write_png(ctx, outpath, &img, 3) : cvr_image_write_exr(ctx, outpath, &img, 0);
    if (st == CVR_OK && float_out) { /* O2: the f32 buffer of the same primitives */
        cvr_image fimg = {0, 0, CVR_PIXEL_U8, NULL, NULL};
        st = cvr_fb_to_image(ctx, fb, CVR_PIXEL_F32, &fimg);
        if (st == CVR_OK) st = cvr_image_write_exr(ctx, float_out, &fimg, 0);
        cvr_image_free(&fimg);
    }
    if (st) {
        cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
        goto done;
    }
    if (hook) {
        cli_render_done d = {ctx, g, fb, ra, r, trace, ro.method, ro.blend, NULL, NULL};
        rc = hook->after(hook->user, &d);
        goto done;
    }
    if (timings) {
        cvr_render_timings t;
        cvr_renderer_timings(r, &t);
        printf("timings: sort %.4f s  structures %.4f s  render %.4f s\n", t.sort_s, t.structures_s, t.render_s);
    }
    if (stats) {
        cvr_raster_stats last, total;
        cvr_render_counters cn;
        size_t cycles = 0;
        cvr_raster_get_stats(ra, &last, &total);
        cvr_renderer_counters(r, &cn);
        cvr_renderer_order(r, NULL, &cycles);
        printf("cells: drawn %llu  skipped %llu  cycles %zu\n", (unsigned long long)cn.cells_drawn,
               (unsigned long long)cn.cells_skipped, cycles);
        if (lost_na || last.lost == CVR_RASTER_NOT_COUNTED) /* L2; R16b */
            printf("stats: primitives %llu  fragments %llu  lost n/a (needs an 8-bit buffer: --framebuffer both)  "
                   "saturated %llu\n",
                   (unsigned long long)last.primitives, (unsigned long long)last.fragments,
                   (unsigned long long)last.saturated);
        else
            printf("stats: primitives %llu  fragments %llu  lost %llu  saturated %llu\n",
                   (unsigned long long)last.primitives, (unsigned long long)last.fragments,
                   (unsigned long long)last.lost, (unsigned long long)last.saturated);
        cvr_degenerate_report dr;
        if (cvr_renderer_degenerate(r, &dr) == CVR_OK) {
            printf("arrangement: polygons %llu  vertices %llu  degenerate cells %llu (hull fan %llu)",
                   (unsigned long long)dr.polygons, (unsigned long long)dr.vertices, (unsigned long long)dr.degenerate,
                   (unsigned long long)dr.hull_fan);
            for (size_t i = 0; i < dr.listed; i++) printf("%s%u", i ? "," : ": ", (unsigned)dr.cell[i]);
            printf("%s\n", dr.degenerate > dr.listed ? ",..." : "");
        }
    }
    if (compare && cli_render_compare(sub, &img, compare, heatmap)) goto done;
    printf("wrote: %s (%dx%d, %s, %s buffer)\n", cli_shown_path(outpath), vp.width, vp.height, cvr_method_name(ro.method),
           which == CVR_PIXEL_U8 ? "u8" : "f32");
    if (float_out) printf("wrote: %s (%dx%d, %s, f32 buffer)\n", cli_shown_path(float_out), vp.width, vp.height, cvr_method_name(ro.method));
    if (lost_map) /* L1 */
        printf("wrote: %s (%dx%d, lost-fragment map: %llu lost in all, at most %lu at one pixel; colour = heatmap of "
               "log(1 + n) / log(1 + %lu))\n",
               cli_shown_path(lost_map), vp.width, vp.height, (unsigned long long)lost_total, (unsigned long)lost_max,
               (unsigned long)(lost_max ? lost_max : 1));
    rc = 0;
done:
    free(sel);
    cvr_image_free(&img);
    if (!sess) cvr_renderer_destroy(r); /* a session keeps its renderers, grid and context (S1, S2) */
    cvr_raster_destroy(ra);
    cvr_trace_destroy(trace);
    cvr_fb_destroy(fb);
    cvr_tf_destroy(tf);
    if (!sess) cvr_grid_destroy(g);
    if (!sess) cvr_multiblock_destroy(mb); /* a session's blocks are kept (S7) */
    if (!sess) cli_ctx_destroy(ctx);
    return rc;
}

/* L1: the lost-fragment map (R25) as an RGB PNG, image row 0 at the top (like every image the
 * CLI writes): pixel colour = cvr_heatmap_colour(log(1 + n) / log(1 + max)), n the pixel's lost
 * fragments, max the largest n (1 when none is lost): black where nothing was lost, red at the
 * maximum; the log scale keeps single losses visible beside pixels that lose thousands. */
int cli_write_lost_map(const char *sub, cvr_ctx *ctx, const cvr_trace *t, const char *path, uint64_t *total,
                       uint32_t *max)
{
    int w = 0, h = 0;
    const uint32_t *m = cvr_trace_lost_map(t, &w, &h);
    if (!m) {
        cli_error(sub, "--lost-map: no map was recorded");
        return -1;
    }
    uint64_t sum = 0;
    uint32_t mx = 0;
    for (size_t i = 0; i < (size_t)w * (size_t)h; i++) {
        sum += m[i];
        mx = m[i] > mx ? m[i] : mx;
    }
    cvr_image img = {0, 0, CVR_PIXEL_U8, NULL, NULL};
    if (cvr_image_alloc(ctx, &img, w, h, CVR_PIXEL_U8)) {
        cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
        return -1;
    }
    const double scale = 1.0 / log1p((double)(mx ? mx : 1));
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            uint8_t *p = img.u8 + 4 * ((size_t)y * (size_t)w + (size_t)x);
            cvr_heatmap_colour(log1p((double)m[(size_t)(h - 1 - y) * (size_t)w + (size_t)x]) * scale, p);
            p[3] = 255;
        }
    cvr_status st = cvr_image_write_png(ctx, path, &img, 3);
    cvr_image_free(&img);
    if (st) {
        cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
        return -1;
    }
    *total = sum;
    *max = mx;
    return 0;
}
