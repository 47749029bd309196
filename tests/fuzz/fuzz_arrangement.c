/* fuzz_arrangement.c — libFuzzer harness: the incoherent method's cell arrangement,
 * cvr_hex_arrangement_build and cvr_hex_arrangement_fallback (cvr/arrangement.h), on one fuzzed
 * hexahedron in screen space. Input: [mode byte] then 8 corners and 8 scalars, read as
 *   mode % 4 == 0  small integers (x, y, z each int8 / 4; many coincident corners and edges),
 *   mode % 4 == 1  raw doubles (NaN, inf, beyond the A2 range),
 *   mode % 4 == 2  the unit cube, each coordinate moved by int8 * 2^-(mode >> 4) (near-degenerate),
 *   mode % 4 == 3  raw floats;
 * mode bits 2, 3 are the flags CVR_ARR_DIAGONALS and CVR_ARR_NO_CHECKS. Contract: see harness.h;
 * build succeeds or fails with ARG / NONFINITE / DEGENERATE; input outside the range of rule A2 of
 * src/methods/hex_arrangement.c (corners within +-2^100, scalars within +-2^1000, finite) is
 * CVR_ERR_NONFINITE for both calls; inside it the fallback always gives CVR_OK; every arrangement made is well formed (counts within the capacities,
 * indices in range, finite vertices with z_front >= z_back, polygons of 3 or more vertices,
 * counterclockwise); D5: when cvr_hex_check_assumptions rejects a cell, a checked build does. */
#include "harness.h"

static cvr_hex_arrangement fz_arr; /* large: one per process (libFuzzer runs one input at a time) */

/* Structure first (counts within the capacities, indices in range), then the geometry. */
static void fz_arr_check(const cvr_hex_arrangement *a, const char *call)
{
    FZ_CHECK(a->n_corner_verts >= 0 && a->n_verts >= a->n_corner_verts && a->n_verts <= CVR_ARR_MAX_VERTS, call);
    FZ_CHECK(a->n_polys >= 0 && a->n_polys <= CVR_ARR_MAX_POLYS, call);
    FZ_CHECK(a->n_hull >= 0 && a->n_hull <= CVR_ARR_MAX_VERTS, call);
    FZ_CHECK(a->used_fallback == 0 || a->used_fallback == 1, call);
    for (int h = 0; h < a->n_hull; h++) FZ_CHECK(a->hull[h] >= 0 && a->hull[h] < a->n_verts, "hull index");
    FZ_CHECK(a->n_polys == 0 || a->poly_start[0] == 0, "poly_start[0] != 0");
    for (int p = 0; p < a->n_polys; p++) {
        int s = a->poly_start[p], e = a->poly_start[p + 1];
        FZ_CHECK(s >= 0 && e <= CVR_ARR_MAX_IDX && e - s >= 3, "polygon index range (3 or more vertices)");
        for (int i = s; i < e; i++) FZ_CHECK(a->poly_idx[i] >= 0 && a->poly_idx[i] < a->n_verts, "polygon vertex index");
    }
    FZ_CHECK(a->n_corner_verts <= 8, "more corner vertices than corners");
    /* corner_vertex: a corner vertex; the hull-fan fallback gives -1 to corners inside the hull */
    for (int n = 0; n < 8 && a->n_corner_verts > 0; n++)
        FZ_CHECK((a->corner_vertex[n] >= 0 && a->corner_vertex[n] < a->n_corner_verts) ||
                         (a->used_fallback && a->corner_vertex[n] == -1),
                     "corner_vertex out of range");
    /* the hull visits each vertex once; a zero-area projection (no polygons) may have a flat hull
     * walked there and back. Known finding arr-hull (harness.h) */
    if (a->n_polys > 0) {
        unsigned char seen[CVR_ARR_MAX_VERTS] = {0};
        int twice = 0;
        for (int h = 0; h < a->n_hull; h++) twice |= seen[a->hull[h]]++ != 0;
        FZ_CHECK_KNOWN("arr-hull", !twice, "the hull visits a vertex twice");
    }
    double L = 0.0;
    for (int v = 0; v < a->n_verts; v++) {
        const cvr_proj_vertex *p = &a->vert[v];
        FZ_CHECK(isfinite(p->x) && isfinite(p->y) && isfinite(p->z_front) && isfinite(p->z_back) &&
                         isfinite(p->s_front) && isfinite(p->s_back),
                     "arrangement vertex not finite");
        FZ_CHECK(p->z_front >= p->z_back, "arrangement vertex with z_front < z_back");
        double m = fabs(p->x) > fabs(p->y) ? fabs(p->x) : fabs(p->y);
        if (m > L) L = m;
    }
    for (int p = 0; p < a->n_polys; p++) {
        int s = a->poly_start[p], e = a->poly_start[p + 1];
        double area2 = 0.0, k = L > 1e-300 ? 1.0 / L : 1.0; /* in units of L (no overflow) */
        for (int i = s; i < e; i++) {
            int v = a->poly_idx[i], w = a->poly_idx[i + 1 < e ? i + 1 : s];
            area2 += (a->vert[v].x * k) * (a->vert[w].y * k) - (a->vert[w].x * k) * (a->vert[v].y * k);
        }
        /* D4 drops polygons of twice-area <= 2^-44 L^2; allow rounding of the sum at the scale L */
        FZ_CHECK(area2 > -1e-9, "clockwise polygon");
    }
}

int cvr_fuzz_arrangement(const uint8_t *data, size_t size)
{
    fz_in f = fz_make(data, size);
    uint8_t mode = fz_u8(&f);
    unsigned flags = (mode & 4 ? CVR_ARR_DIAGONALS : 0u) | (mode & 8 ? CVR_ARR_NO_CHECKS : 0u);
    double xyz[24], s[8];
    for (int n = 0; n < 8; n++) {
        for (int d = 0; d < 3; d++) {
            double v;
            switch (mode & 3) {
            case 0: v = (int8_t)fz_u8(&f) / 4.0; break;
            case 1: v = fz_f64_raw(&f); break;
            case 2: v = ((n >> d) & 1) + (int8_t)fz_u8(&f) * ldexp(1.0, -(mode >> 4)); break;
            default: v = fz_f32_raw(&f); break;
            }
            xyz[3 * n + d] = v;
        }
    }
    int finite = 1; /* finite and within the A2 range */
    for (int i = 0; i < 24; i++) finite &= fabs(xyz[i]) <= 0x1p100;
    for (int n = 0; n < 8; n++) {
        s[n] = (mode & 3) == 1 ? fz_f64_raw(&f) : fz_u8(&f) / 255.0;
        finite &= fabs(s[n]) <= 0x1p1000;
    }

    cvr_ctx *ctx = fz_ctx();
    cvr_ctx_clear(ctx);
    cvr_status chk = cvr_hex_check_assumptions(xyz, ctx);
    if (!fz_status(ctx, chk, "cvr_hex_check_assumptions"))
        FZ_CHECK(chk == CVR_ERR_DEGENERATE || chk == CVR_ERR_NONFINITE || chk == CVR_ERR_ARG, "assumption check status");

    cvr_ctx_clear(ctx);
    cvr_status st = cvr_hex_arrangement_build(xyz, s, flags, &fz_arr, ctx);
    if (fz_status(ctx, st, "cvr_hex_arrangement_build")) {
        FZ_CHECK(finite, "build accepted input outside the A2 range");
        FZ_CHECK(fz_arr.used_fallback == 0, "build reports the fallback");
        FZ_CHECK(chk == CVR_OK || (flags & CVR_ARR_NO_CHECKS), "build accepted a cell the D5 check rejects");
        fz_arr_check(&fz_arr, "cvr_hex_arrangement_build");
    } else {
        FZ_CHECK(st == CVR_ERR_DEGENERATE || st == CVR_ERR_NONFINITE || st == CVR_ERR_ARG, "build status");
        FZ_CHECK(finite || st == CVR_ERR_NONFINITE, "input outside the A2 range must be NONFINITE");
    }

    st = cvr_hex_arrangement_fallback(xyz, s, flags, &fz_arr);
    if (finite) {
        FZ_CHECK(st == CVR_OK, "the fallback must always produce output for input in the A2 range");
        fz_arr_check(&fz_arr, "cvr_hex_arrangement_fallback");
    } else {
        FZ_CHECK(st == CVR_ERR_NONFINITE, "fallback on input outside the A2 range");
    }
    cvr_ctx_destroy(ctx);
    return 0;
}

#ifndef CVR_FUZZ_NO_MAIN
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) { return cvr_fuzz_arrangement(data, size); }
#endif
