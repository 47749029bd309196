/* cli_tf.c — `--tf FILE [--preset NAME]` for every subcommand that takes a transfer function
 * (render, raycast, pick, tf export): FILE is cvr's text format or a ParaView colour-map preset
 * (.json, or text starting with '[' or '{': rule PV1 of src/view/tf_paraview.c); NAME picks
 * one preset of a file with several. */
#include "cli.h"

int cli_load_tf(const char *sub, cvr_ctx *ctx, const char *path, const char *preset, cvr_tf **out)
{
    *out = NULL;
    if (preset && !path) {
        cli_error(sub, "--preset NAME needs --tf FILE.json (a ParaView colour-map preset file)");
        return -1;
    }
    cvr_status st = !path ? cvr_tf_create_default(ctx, out)
                    : preset ? cvr_tf_load_preset(ctx, path, preset, out)
                             : cvr_tf_load(ctx, path, out);
    if (st) {
        cli_error(sub, "%s", cvr_ctx_errmsg(ctx));
        return -1;
    }
    return 0;
}
