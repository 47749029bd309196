/** @file cvr.h
 * @brief Umbrella header for the cvr library (Van Gelder & Wilhelms 1993, in software).
 * @code{.unparsed}
 * cvr.h — umbrella header for the cvr library (Van Gelder & Wilhelms 1993, in software).
 * @endcode */
#ifndef CVR_H
#define CVR_H
#include "cvr/version.h"
#include "cvr/status.h"
#include "cvr/limits.h"
#include "cvr/grid.h"
#include "cvr/plot3d.h"
#include "cvr/synthetic.h"
#include "cvr/vtk.h"
#include "cvr/image.h"
#include "cvr/metrics.h"
#include "cvr/raster.h"
#include "cvr/raster_script.h"
#include "cvr/view.h"
#include "cvr/transfer.h"
#include "cvr/band.h"
#include "cvr/restrict.h"
#include "cvr/order.h"
#include "cvr/method.h"
#include "cvr/raycast.h"
#include "cvr/multipass.h"
#include "cvr/arrangement.h"
#include "cvr/tet_projection.h"
#include "cvr/study.h"
#include "cvr/multiblock.h"
#endif
