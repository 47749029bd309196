/* cvr/plot3d.h — placeholder, filled in by its module. */
#ifndef CVR_PLOT3D_H
#define CVR_PLOT3D_H
#include "cvr/status.h"
#endif
