/* cmd_raycast.c — `cvr raycast` (being written). */
#include "cli.h"
int cmd_raycast(int argc, char **argv) { (void)argc; (void)argv; cli_error("raycast", "not yet implemented"); return 2; }
void help_raycast(FILE *out) { fprintf(out, "cvr raycast: not yet implemented\n"); }
