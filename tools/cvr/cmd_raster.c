/* cmd_raster.c — `cvr raster` (being written). */
#include "cli.h"
int cmd_raster(int argc, char **argv) { (void)argc; (void)argv; cli_error("raster", "not yet implemented"); return 2; }
void help_raster(FILE *out) { fprintf(out, "cvr raster: not yet implemented\n"); }
