/* cmd_order.c — `cvr order` (being written). */
#include "cli.h"
int cmd_order(int argc, char **argv) { (void)argc; (void)argv; cli_error("order", "not yet implemented"); return 2; }
void help_order(FILE *out) { fprintf(out, "cvr order: not yet implemented\n"); }
