/* fuzz_vtk.c — libFuzzer harness: cvr_vtk_read_mem (cvr/vtk.h) of legacy .vtk bytes, then
 * cvr_vtk_to_grid. Input: [selector u8] then the file after its first line: the harness puts
 * "# vtk DataFile Version 3.0\n" in front, so every input is read as a legacy file. The selector
 * and the contract are fuzz_vts.c's (the same check function). */
#include "harness.h"

#include "fz_vtk_check.h"

int cvr_fuzz_vtk(const uint8_t *data, size_t size)
{
    fz_vtk_check(data, size, "fuzz.vtk", "# vtk DataFile Version 3.0\n");
    return 0;
}

#ifndef CVR_FUZZ_NO_MAIN
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) { return cvr_fuzz_vtk(data, size); }
#endif
