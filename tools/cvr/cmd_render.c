/* cmd_render.c — `cvr render` (being written). */
#include "cli.h"
int cmd_render(int argc, char **argv) { (void)argc; (void)argv; cli_error("render", "not yet implemented"); return 2; }
void help_render(FILE *out) { fprintf(out, "cvr render: not yet implemented\n"); }
