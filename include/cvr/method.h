/* cvr/method.h — placeholder, filled in by the methods module. */
#ifndef CVR_METHOD_H
#define CVR_METHOD_H
#include "cvr/status.h"
#endif
