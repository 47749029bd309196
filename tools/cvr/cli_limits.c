/* cli_limits.c — the resource limits of cvr/limits.h on the command line (cli.h): --max-pixels,
 * --max-points, --max-file-bytes, --max-primitives, --max-view-bytes, accepted by every
 * subcommand that reads input, and applied to every context the front end creates
 * (cli_ctx_create). One process runs one subcommand, so the limits it parsed are kept here. */
#include "cli.h"
#include <errno.h>
#include <stdlib.h>
#include <string.h>

static cvr_limits limits; /* 0 fields: the library's defaults */

static int parse_u64(const char *sub, const char *opt, const char *s, uint64_t *out)
{
    char *end;
    errno = 0;
    unsigned long long v = strtoull(s ? s : "", &end, 10);
    if (!s || *s < '0' || *s > '9' || *end || errno) {
        cli_error(sub, "%s: expected a whole number (0 = the default), got '%s'", opt, s ? s : "");
        return -1;
    }
    *out = (uint64_t)v;
    return 0;
}

int cli_limits_option(const char *sub, int opt_code, const char *arg)
{
    switch (opt_code) {
    case CLI_OPT_MAX_PIXELS: return parse_u64(sub, "--max-pixels", arg, &limits.max_pixels) ? -1 : 1;
    case CLI_OPT_MAX_POINTS: return parse_u64(sub, "--max-points", arg, &limits.max_points) ? -1 : 1;
    case CLI_OPT_MAX_FILE_BYTES: return parse_u64(sub, "--max-file-bytes", arg, &limits.max_file_bytes) ? -1 : 1;
    case CLI_OPT_MAX_PRIMITIVES: return parse_u64(sub, "--max-primitives", arg, &limits.max_primitives) ? -1 : 1;
    case CLI_OPT_MAX_VIEW_BYTES: return parse_u64(sub, "--max-view-bytes", arg, &limits.max_view_bytes) ? -1 : 1;
    default: return 0;
    }
}

cvr_status cli_ctx_create(cvr_ctx **out)
{
    cvr_status s = cvr_ctx_create(out);
    if (s != CVR_OK) return s;
    s = cvr_ctx_set_limits(*out, &limits);
    if (s != CVR_OK) {
        cvr_ctx_destroy(*out);
        *out = NULL;
    }
    return s;
}
