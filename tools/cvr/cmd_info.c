/* cmd_info.c — `cvr info` (being written). */
#include "cli.h"
int cmd_info(int argc, char **argv) { (void)argc; (void)argv; cli_error("info", "not yet implemented"); return 2; }
void help_info(FILE *out) { fprintf(out, "cvr info: not yet implemented\n"); }
