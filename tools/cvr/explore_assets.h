/* explore_assets.h — the page of `cvr explore` (tools/cvr/explore/index.html), embedded into the
 * binary at build time by tools/embed_asset.sh (a generated C file in the build folder). */
#ifndef CVR_EXPLORE_ASSETS_H
#define CVR_EXPLORE_ASSETS_H
#include <stddef.h>
extern const unsigned char cvr_explore_index_html[];
extern const size_t cvr_explore_index_html_len;
#endif
