/* cmd_diff.c — `cvr diff A B`: compare two images (PNG or EXR, mixed allowed) with the metrics
 * of cvr/metrics.h, optionally writing an error heatmap. Exit 0 when the overall maximum absolute
 * error is <= the threshold (default 0: identical), 1 when above, 2 on usage or input errors.
 * D1: --channels rgb|rgba (default rgba) picks the channels the overall row, the verdict, the
 * heatmap and JSON's "identical" cover (rule M4 of cvr/metrics.h); the A row is always shown.
 * D3 (issue 27): after the metrics, the error's blotchiness (cvr_image_blotch, rules BL1-BL5 of
 *    cvr/metrics.h, sigma CVR_BLOTCH_SIGMA, the compared channels): text line "blotch: ...",
 *    JSON object "blotch"; n/a (JSON null) when the image has no interior (11 x 11 or smaller).
 * Used to check golden images of the emulated VGX pipeline (paper sec. 5). */
#define _GNU_SOURCE
#include "cli.h"
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

void help_diff(FILE *out)
{
    fprintf(out,
            "usage: cvr diff A B [--threshold T] [--channels rgb|rgba] [--heatmap OUT.png]\n"
            "                [--heatmap-max M] [--json]\n\n"
            "Compare two images of the same size (PNG or EXR; mixed allowed). Values compare in\n"
            "[0,1]: an 8-bit value v counts as v/255. Prints RMSE, PSNR (peak 1), maximum and mean\n"
            "absolute error per channel (R, G, B, A) and overall over the compared channels, the\n"
            "count and fraction of pixels differing by more than T, and SSIM on Rec. 709 luminance\n"
            "(11x11 Gaussian, sigma 1.5), and how blotchy the error is: the RMS of the\n"
            "signed error minus its Gaussian blur (sigma 1.5 px: spots and edges), that as\n"
            "a share of the error's RMS, and the RMS local standard deviation of the error\n"
            "over 11x11 boxes, over the compared channels, leaving out a 5-pixel border.\n\n"
            "  --threshold T     allowed absolute error in [0,1] units (default 0: identical)\n"
            "  --channels SET    rgb or rgba (default rgba): the channels the overall row, the\n"
            "                    pass rule and the heatmap cover. rgba by default so that a pass\n"
            "                    means every stored channel agrees; use rgb when the alphas mean\n"
            "                    different things (a render's framebuffer alpha against the\n"
            "                    oracle's 1 - T); the A row is printed either way\n"
            "  --heatmap OUT     write the per-pixel max error of the compared channels as a\n"
            "                    colour image (black 0, blue 1/4, green 1/2, yellow 3/4, red =\n"
            "                    the scale maximum)\n"
            "  --heatmap-max M   the heatmap's scale maximum (default: the largest error)\n"
            "  --json            print the metrics as one JSON object\n" CLI_LIMITS_HELP "\n"
            "exit status: 0 when the overall max absolute error (compared channels) <= T, 1 when\n"
            "it is above, 2 on errors (missing or unreadable file, size mismatch, bad option).\n");
}

static void json_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p == '"' || *p == '\\') fprintf(f, "\\%c", *p);
        else if (*p < 0x20) fprintf(f, "\\u%04x", *p);
        else fputc(*p, f);
    }
    fputc('"', f);
}

static void json_num(FILE *f, double v)
{
    if (isfinite(v)) fprintf(f, "%.17g", v);
    else fputs("null", f); /* PSNR of identical channels: JSON has no infinity */
}

static const char *const chan_names[5] = {"R", "G", "B", "A", "overall"};

/* D1: the compared channels as the option names them and as a list of channel names. */
static const char *chan_set(int channels) { return channels == 3 ? "rgb" : "rgba"; }
static const char *chan_list(int channels) { return channels == 3 ? "R, G, B" : "R, G, B, A"; }

/* One metrics row as a JSON object: channel k of m (4 = overall). */
static void json_row(FILE *f, const cvr_metrics *m, int k)
{
    fputs("{\"rmse\": ", f);
    json_num(f, m->rmse[k]);
    fputs(", \"psnr\": ", f);
    json_num(f, m->psnr[k]);
    fputs(", \"max_abs\": ", f);
    json_num(f, m->max_abs[k]);
    fputs(", \"mean_abs\": ", f);
    json_num(f, m->mean_abs[k]);
    fprintf(f, ", \"over_count\": %llu, \"over_fraction\": ", (unsigned long long)m->over_count[k]);
    json_num(f, m->over_fraction[k]);
    fputc('}', f);
}

static void print_json(FILE *f, const char *pa, const char *pb, const cvr_metrics *m, int channels, int within,
                       const char *heatmap, double heat_max, const cvr_blotch *bl)
{
    fputs("{\"a\": ", f);
    json_str(f, pa);
    fputs(", \"b\": ", f);
    json_str(f, pb);
    fprintf(f, ", \"width\": %d, \"height\": %d, \"threshold\": ", m->width, m->height);
    json_num(f, m->threshold);
    /* D1: "compared" names the channels that "overall", the verdict and the heatmap cover. */
    fprintf(f, ", \"compared\": \"%s\", \"compared_channels\": [%s]", chan_set(channels),
            channels == 3 ? "\"R\", \"G\", \"B\"" : "\"R\", \"G\", \"B\", \"A\"");
    /* D2 (issue 27): "overall" (over the compared channels) at the top level, beside
     * "channels", the per-channel list R, G, B, A. */
    fputs(", \"overall\": ", f);
    json_row(f, m, 4);
    fputs(", \"channels\": {", f);
    for (int c = 0; c < 4; c++) {
        fprintf(f, "%s\"%s\": ", c ? ", " : "", chan_names[c]);
        json_row(f, m, c);
    }
    fputs("}, \"ssim\": ", f);
    json_num(f, m->ssim);
    fprintf(f, ", \"identical\": %s", m->max_abs[4] == 0.0 ? "true" : "false");
    if (heatmap) {
        fputs(", \"heatmap\": ", f);
        json_str(f, heatmap);
        fputs(", \"heatmap_max\": ", f);
        json_num(f, heat_max);
    }
    fputs(", \"blotch\": ", f); /* D3 */
    if (bl->pixels == 0) fputs("null", f);
    else {
        fputs("{\"rms\": ", f);
        json_num(f, bl->hf_rms);
        fputs(", \"fraction\": ", f);
        json_num(f, bl->hf_fraction);
        fputs(", \"local_sd\": ", f);
        json_num(f, bl->local_sd);
        fprintf(f, ", \"sigma\": %g, \"pixels\": %llu}", bl->sigma, (unsigned long long)bl->pixels);
    }
    fprintf(f, ", \"within_threshold\": %s}\n", within ? "true" : "false");
}

void cli_print_metrics(FILE *f, const char *pa, const char *pb, const cvr_metrics *m, int channels, int within,
                       const char *heatmap, double heat_max)
{
    fprintf(f, "a: %s\nb: %s\nsize: %d x %d (%llu pixels)\n", pa, pb, m->width, m->height,
            (unsigned long long)m->width * (unsigned long long)m->height);
    fprintf(f, "%-8s %14s %10s %14s %14s %10s %12s\n", "channel", "rmse", "psnr_dB", "max_abs", "mean_abs", "over_T",
            "over_frac");
    for (int c = 0; c < 5; c++) {
        char psnr[32];
        if (isfinite(m->psnr[c])) snprintf(psnr, sizeof psnr, "%.4f", m->psnr[c]);
        else snprintf(psnr, sizeof psnr, "inf");
        /* D1: the overall row names the channels it covers; an uncompared A row says so. */
        char note[40] = "";
        if (c == 4) snprintf(note, sizeof note, "  (%s)", chan_list(channels));
        else if (c == 3 && channels == 3) snprintf(note, sizeof note, "  (not compared)");
        fprintf(f, "%-8s %14.8g %10s %14.8g %14.8g %10llu %12.6g%s\n", chan_names[c], m->rmse[c], psnr, m->max_abs[c],
                m->mean_abs[c], (unsigned long long)m->over_count[c], m->over_fraction[c], note);
    }
    fprintf(f, "ssim: %.10f\n", m->ssim);
    fprintf(f, "threshold: %g; %llu pixels (%.6g) have a compared channel (%s) differing by more\n", m->threshold,
            (unsigned long long)m->over_count[4], m->over_fraction[4], chan_list(channels));
    if (heatmap) fprintf(f, "heatmap: %s (scale max %.8g)\n", cli_shown_path(heatmap), heat_max);
    if (within >= 0) /* within < 0: no verdict (cvr render --compare) */
        fprintf(f, "result: %s (max abs error over %s %.8g %s threshold %g)\n", within ? "PASS" : "FAIL",
                chan_list(channels), m->max_abs[4], within ? "<=" : ">", m->threshold);
}

int cmd_diff(int argc, char **argv)
{
    static const struct option opts[] = {
        {"threshold", required_argument, 0, 't'},
        {"heatmap", required_argument, 0, 'm'},
        {"heatmap-max", required_argument, 0, 'M'},
        {"json", no_argument, 0, 'j'},
        {"channels", required_argument, 0, 'c'},
        {"help", no_argument, 0, 'h'},
        CLI_LIMITS_LONGOPTS,
        {0, 0, 0, 0},
    };
    double threshold = 0.0, heat_max = 0.0;
    const char *heatmap = NULL;
    int json = 0, c;
    int channels = 4; /* D1: default rgba — a pass means every stored channel agrees (see help) */
    optind = 1;
    opterr = 0;
    while ((c = cli_getopt("diff", argc, argv, "t:jh", opts, NULL)) != -1) {
        int r = cli_limits_option("diff", c, optarg);
        if (r < 0) return 2;
        if (r > 0) continue;
        switch (c) {
        case 't':
            if (cli_parse_double("diff", "--threshold", optarg, &threshold) != 0) return 2;
            if (threshold < 0.0) { cli_error("diff", "--threshold must be >= 0, got %s", optarg); return 2; }
            break;
        case 'm': heatmap = optarg; break;
        case 'M':
            if (cli_parse_double("diff", "--heatmap-max", optarg, &heat_max) != 0) return 2;
            if (heat_max <= 0.0) { cli_error("diff", "--heatmap-max must be > 0, got %s", optarg); return 2; }
            break;
        case 'j': json = 1; break;
        case 'c':
            if (!strcmp(optarg, "rgb")) channels = 3;
            else if (!strcmp(optarg, "rgba")) channels = 4;
            else { cli_error("diff", "--channels must be rgb or rgba, got '%s'", optarg); return 2; }
            break;
        case 'h': help_diff(stdout); return 0;
        default: return cli_unhandled("diff", c);
        }
    }
    if (argc - optind != 2) {
        cli_error("diff", "expected two image files, got %d (try cvr help diff)", argc - optind);
        return 2;
    }
    const char *pa = argv[optind], *pb = argv[optind + 1];
    const char *ra = pa, *rb = pb; /* the files read: "-" is standard input (O5 of cli_opts.c) */
    if (!strcmp(pa, "-")) ra = cli_stdin_path("diff", "the first image");
    if (ra && !strcmp(pb, "-")) rb = cli_stdin_path("diff", "the second image");
    if (!ra || !rb || cli_stdio_begin("diff")) return 2;
    { /* F1 of cli_files.c: the heatmap may not overwrite an image compared */
        const cli_path in[] = {{"the first image", pa}, {"the second image", pb}}, out[] = {{"--heatmap", heatmap}};
        if (cli_check_same_files("diff", in, 2, out, 1)) return 2;
    }
    cvr_ctx *ctx = NULL;
    if (cli_ctx_create_tracked(&ctx) != CVR_OK) { cli_error("diff", "out of memory"); return 2; }
    cvr_image a = {0}, b = {0}, heat = {0};
    cvr_metrics m;
    cvr_blotch bl;
    int rc = 2;
    double used = 0.0;
    if (cvr_image_read(ctx, ra, &a) != CVR_OK || cvr_image_read(ctx, rb, &b) != CVR_OK) {
        cli_error("diff", "%s", cvr_ctx_errmsg(ctx));
        goto done;
    }
    if (cvr_image_metrics_channels(ctx, &a, &b, threshold, channels, &m) != CVR_OK) {
        cli_error("diff", "%s vs %s: %s", pa, pb, cvr_ctx_errmsg(ctx));
        goto done;
    }
    if (cvr_image_blotch(ctx, &a, &b, channels, CVR_BLOTCH_SIGMA, &bl) != CVR_OK) { /* D3 */
        cli_error("diff", "%s vs %s: %s", pa, pb, cvr_ctx_errmsg(ctx));
        goto done;
    }
    if (heatmap) {
        if (cvr_image_heatmap_channels(ctx, &a, &b, heat_max, channels, &heat, &used) != CVR_OK ||
            cvr_image_write(ctx, heatmap, &heat) != CVR_OK) {
            cli_error("diff", "%s", cvr_ctx_errmsg(ctx));
            goto done;
        }
    }
    /* D1: the pass rule: overall max absolute error over the compared channels ([0,1] units) <= threshold. */
    int within = m.max_abs[4] <= threshold;
    if (json) print_json(stdout, pa, pb, &m, channels, within, heatmap, used, &bl);
    else {
        cli_print_metrics(stdout, pa, pb, &m, channels, within, heatmap, used);
        if (bl.pixels == 0) /* D3 */
            printf("blotch: n/a (no pixel %d from the border: the image is too small)\n", bl.radius);
        else
            printf("blotch: %.8g (error minus its %g px Gaussian blur, RMS over %s; %.4g of the error's RMS "
                   "%.8g), local sd %.8g (%dx%d boxes)\n",
                   bl.hf_rms, bl.sigma, chan_list(channels), bl.hf_fraction, bl.err_rms, bl.local_sd,
                   2 * bl.radius + 1, 2 * bl.radius + 1);
    }
    rc = within ? 0 : 1;
done:
    cvr_image_free(&a);
    cvr_image_free(&b);
    cvr_image_free(&heat);
    cli_ctx_destroy(ctx);
    return rc;
}
