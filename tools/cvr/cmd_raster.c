/* cmd_raster.c — `cvr raster FILE -o OUT.png|OUT.exr`: draw a plain-text primitive list
 * (src/raster/raster_script.c) through the emulated VGX pipeline and write the image. */
#define _GNU_SOURCE
#include "cli.h"
#include <getopt.h>
#include <stdlib.h>
#include <string.h>

void help_raster(FILE *out)
{
    fprintf(out,
            "usage: cvr raster FILE -o OUT.png|OUT.exr [--framebuffer u8|f32|both] [--threads N] [--stats]\n"
            "\n"
            "Draws the primitives of FILE (one command per line: size, clear, blend, dither,\n"
            "product, tri, quad, poly, point, line; docs/pipeline.md) through the emulated SGI VGX\n"
            "pipeline.\n"
            "  -o, --output PATH     image to write; .png = 8-bit RGBA, .exr = float RGBA\n"
            "  --framebuffer MODE    u8 (default), f32 or both. A .png gets the 8-bit buffer (from\n"
            "                        f32: round(v*255)); an .exr the float buffer (from u8: v/255)\n"
            "  --threads N           drawing threads, 0 = all cores (default 0); same image for any N\n"
            "  --stats               print primitives, fragments, lost, saturated, dropped counts\n"
            CLI_LIMITS_HELP
            "FILE may be '-' for standard input. Exit status: 0 ok, 2 usage or input error.\n");
}

static int ends_with(const char *s, const char *suf)
{
    size_t n = strlen(s), m = strlen(suf);
    return n >= m && strcmp(s + n - m, suf) == 0;
}

/* Standard input whole, or its first max + 1 bytes (cvr_raster_script_run then says
 * max_file_bytes). */
static char *read_stdin(uint64_t max)
{
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap);
    while (buf && n <= max) {
        if (n + 1 >= cap) {
            char *nb = realloc(buf, cap * 2);
            if (!nb) { free(buf); return NULL; }
            buf = nb;
            cap *= 2;
        }
        size_t got = fread(buf + n, 1, cap - 1 - n, stdin);
        n += got;
        if (got == 0) break;
    }
    if (buf) buf[n] = '\0';
    return buf;
}

int cmd_raster(int argc, char **argv)
{
    static const struct option opts[] = {
        {"output", required_argument, NULL, 'o'}, {"framebuffer", required_argument, NULL, 'f'},
        {"threads", required_argument, NULL, 't'}, {"stats", no_argument, NULL, 's'},
        {"help", no_argument, NULL, 'h'},         CLI_LIMITS_LONGOPTS,
        {NULL, 0, NULL, 0},
    };
    const char *out = NULL;
    cvr_fb_mode mode = CVR_FB_U8;
    int threads = 0, stats = 0, c;
    optind = 1;
    while ((c = cli_getopt("raster", argc, argv, "o:h", opts, NULL)) != -1) {
        int r = cli_limits_option("raster", c, optarg);
        if (r < 0) return 2;
        if (r > 0) continue;
        switch (c) {
        case 'o': out = optarg; break;
        case 'f':
            if (!strcmp(optarg, "u8")) mode = CVR_FB_U8;
            else if (!strcmp(optarg, "f32")) mode = CVR_FB_F32;
            else if (!strcmp(optarg, "both")) mode = CVR_FB_BOTH;
            else { cli_error("raster", "--framebuffer: expected u8, f32 or both, got '%s'", optarg); return 2; }
            break;
        case 't':
            if (cli_parse_int("raster", "--threads", optarg, 0, 256, &threads) != 0) return 2;
            break;
        case 's': stats = 1; break;
        case 'h': help_raster(stdout); return 0;
        default: return cli_unhandled("raster", c);
        }
    }
    if (optind != argc - 1) { cli_error("raster", "expected one input FILE (try cvr help raster)"); return 2; }
    if (!out) { cli_error("raster", "missing -o OUT.png|OUT.exr"); return 2; }
    int png = ends_with(out, ".png") || ends_with(out, ".PNG"), exr = ends_with(out, ".exr") || ends_with(out, ".EXR");
    if (!png && !exr) { cli_error("raster", "%s: output must end in .png or .exr", out); return 2; }
    const char *in = argv[optind];
    { /* F1 of cli_files.c */
        const cli_path ins[] = {{"the scene", in}}, outs[] = {{"-o", out}};
        if (cli_check_same_files("raster", ins, 1, outs, 1)) return 2;
    }

    cvr_ctx *ctx = NULL;
    if (cli_ctx_create_tracked(&ctx) != CVR_OK) { cli_error("raster", "out of memory"); return 2; }
    cvr_fb *fb = NULL;
    cvr_raster_stats st;
    cvr_status s;
    if (!strcmp(in, "-")) {
        cvr_limits lim;
        cvr_ctx_get_limits(ctx, &lim);
        char *text = read_stdin(lim.max_file_bytes);
        s = text ? cvr_raster_script_run(ctx, text, "<stdin>", mode, threads, &fb, &st) : CVR_ERR_NOMEM;
        free(text);
    } else {
        s = cvr_raster_script_file(ctx, in, mode, threads, &fb, &st);
    }
    int rc = 0;
    cvr_image img = {0};
    if (s == CVR_OK) {
        int w, h;
        cvr_fb_size(fb, &w, &h);
        cvr_pixel_type want = png ? CVR_PIXEL_U8 : CVR_PIXEL_F32;
        if ((want == CVR_PIXEL_U8 && cvr_fb_u8(fb)) || (want == CVR_PIXEL_F32 && cvr_fb_f32(fb))) {
            s = cvr_fb_to_image(ctx, fb, want, &img);
        } else { /* convert the buffer we have */
            cvr_image other = {0};
            s = cvr_fb_to_image(ctx, fb, want == CVR_PIXEL_U8 ? CVR_PIXEL_F32 : CVR_PIXEL_U8, &other);
            if (s == CVR_OK) s = cvr_image_alloc(ctx, &img, w, h, want);
            if (s == CVR_OK) {
                size_t n = (size_t)w * (size_t)h * 4;
                for (size_t i = 0; i < n; i++) {
                    if (want == CVR_PIXEL_U8) {
                        float v = other.f32[i];
                        v = v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f;
                        img.u8[i] = (uint8_t)(int)((double)v * 255.0 + 0.5);
                    } else {
                        img.f32[i] = (float)other.u8[i] / 255.0f;
                    }
                }
            }
            cvr_image_free(&other);
        }
        if (s == CVR_OK) s = cvr_image_write(ctx, out, &img);
    }
    if (s != CVR_OK) {
        cli_error("raster", "%s", cvr_ctx_errmsg(ctx)[0] ? cvr_ctx_errmsg(ctx) : cvr_status_str(s));
        rc = 2;
    } else if (stats) {
        char lost[64] = "n/a (needs both buffers: --framebuffer both)"; /* R16b */
        if (st.lost != CVR_RASTER_NOT_COUNTED) snprintf(lost, sizeof lost, "%llu", (unsigned long long)st.lost);
        printf("primitives %llu\nfragments %llu\nlost %s\nsaturated %llu\ndropped %llu\n",
               (unsigned long long)st.primitives, (unsigned long long)st.fragments, lost,
               (unsigned long long)st.saturated, (unsigned long long)st.dropped);
    }
    cvr_image_free(&img);
    cvr_fb_destroy(fb);
    cli_ctx_destroy(ctx);
    return rc;
}
