/* cvr/metrics.h — placeholder, filled in by its module. */
#ifndef CVR_METRICS_H
#define CVR_METRICS_H
#include "cvr/status.h"
#endif
