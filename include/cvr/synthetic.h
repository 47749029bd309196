/* cvr/synthetic.h — placeholder, filled in by its module. */
#ifndef CVR_SYNTHETIC_H
#define CVR_SYNTHETIC_H
#include "cvr/status.h"
#endif
