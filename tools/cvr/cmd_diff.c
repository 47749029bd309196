/* cmd_diff.c — `cvr diff` (being written). */
#include "cli.h"
int cmd_diff(int argc, char **argv) { (void)argc; (void)argv; cli_error("diff", "not yet implemented"); return 2; }
void help_diff(FILE *out) { fprintf(out, "cvr diff: not yet implemented\n"); }
