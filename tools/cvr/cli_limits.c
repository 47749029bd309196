/* cli_limits.c — the resource limits of cvr/limits.h on the command line (cli.h): --max-pixels,
 * --max-points, --max-file-bytes, --max-primitives, --max-view-bytes, accepted by every
 * subcommand that reads input, and applied to every context the front end creates
 * (cli_ctx_create). One process runs one subcommand, so the limits it parsed are kept here.
 *
 * Issue 16 (scale): a grid too large for the machine must be a clear error before allocation,
 * never an OOM kill, and a grid that fits must render. The library never asks the machine; the
 * front end does: where an option was not given, max_view_bytes is a quarter of the physical
 * memory (lower or higher than the library's 4 GiB: incoherent projection of an 8 M-cell grid
 * asks about 4.6 GB of arena capacity, which 4 GiB refused on a 24 GiB machine) and max_points
 * is lowered to 1/256 of it in bytes (a grid takes about 56 to 104 bytes a point), so neither
 * lets the structures pass what the machine has. With the physical memory unknown the library's
 * defaults apply. The options set either limit explicitly. */
#include "cli.h"
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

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

/* The limits to apply: the options given, the others capped by the physical memory (above). */
static cvr_limits effective_limits(void)
{
    cvr_limits l = limits;
    long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
    if (pages <= 0 || page <= 0) return l; /* unknown: the library's defaults */
    uint64_t phys = (uint64_t)pages * (uint64_t)page;
    if (l.max_view_bytes == 0) l.max_view_bytes = phys / 4 ? phys / 4 : 1;
    if (l.max_points == 0 && phys / 256 < CVR_LIMIT_DEFAULT_POINTS) l.max_points = phys / 256 ? phys / 256 : 1;
    return l;
}

cvr_status cli_ctx_create(cvr_ctx **out)
{
    cvr_status s = cvr_ctx_create(out);
    if (s != CVR_OK) return s;
    cvr_limits l = effective_limits();
    s = cvr_ctx_set_limits(*out, &l);
    if (s != CVR_OK) {
        cvr_ctx_destroy(*out);
        *out = NULL;
    }
    return s;
}

uint64_t cli_max_file_bytes(void)
{
    return limits.max_file_bytes ? limits.max_file_bytes : CVR_LIMIT_DEFAULT_FILE_BYTES;
}
