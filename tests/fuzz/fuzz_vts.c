/* fuzz_vts.c — libFuzzer harness: cvr_vtk_read_mem (cvr/vtk.h) of XML .vts bytes, then
 * cvr_vtk_to_grid. Input: [selector u8] then the file. The selector picks the array: 0 the
 * default, 1 the first array by name, 2 its ":magnitude", 3 its ":1", 4 a name that is not there.
 * Contract: see harness.h; on success the extent, the points and every array agree in size, the
 * points are finite, and the grid (when made) has the file's dimensions and points bit for bit. */
#include "harness.h"

#include "fz_vtk_check.h"

int cvr_fuzz_vts(const uint8_t *data, size_t size)
{
    fz_vtk_check(data, size, "fuzz.vts", NULL);
    return 0;
}

#ifndef CVR_FUZZ_NO_MAIN
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) { return cvr_fuzz_vts(data, size); }
#endif
