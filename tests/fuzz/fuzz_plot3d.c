/* fuzz_plot3d.c — libFuzzer harness: cvr_plot3d_load_mem (cvr/plot3d.h) on an XYZ and a Q buffer.
 * Input: [split u16] [options 3 bytes] then the XYZ bytes (split % (rest + 1) of them) and the Q
 * bytes (the rest, used when option bit 16 is set). The option bits choose the layout overrides
 * (byte order, real size, record markers, IBLANK, multi-grid: auto or forced), the block, the Q
 * function and, rarely, one invalid option. Contract: see harness.h; on success the grid's sizes,
 * finite values and the layouts reported agree with the buffers and the overrides. */
#include "harness.h"

static const int fz_p3_functions[16] = {100, 110, 111, 112, 113, 120, 130, 140,
                                        144, 153, 163, 170, 100, 153, 100, 100};

/* An override from 2 bits: auto, 0, 1, auto. */
static int fz_p3_tri(unsigned bits) { return bits == 1 ? 0 : bits == 2 ? 1 : CVR_PLOT3D_AUTO; }

static void fz_p3_check_layout(const cvr_plot3d_layout *l, const cvr_plot3d_opts *o, size_t len, int is_xyz)
{
    FZ_CHECK(l->real_size == 4 || l->real_size == 8, "layout real_size");
    FZ_CHECK(l->big_endian == 0 || l->big_endian == 1, "layout big_endian");
    FZ_CHECK(l->record_markers == 0 || l->record_markers == 1, "layout record_markers");
    FZ_CHECK(l->multi_grid == 0 || l->multi_grid == 1, "layout multi_grid");
    FZ_CHECK(l->ngrids >= 1 && (l->multi_grid || l->ngrids == 1), "layout ngrids");
    FZ_CHECK(o->block < l->ngrids, "block beyond the grids in the file");
    FZ_CHECK(l->file_bytes == len, "layout file_bytes != buffer size");
    FZ_CHECK(l->data_bytes <= l->file_bytes, "layout data_bytes > file_bytes");
    if (is_xyz) {
        FZ_CHECK(l->iblank == 0 || l->iblank == 1, "layout iblank");
        FZ_CHECK(l->data_bytes == l->file_bytes, "XYZ layout must use the file exactly");
        if (o->iblank != CVR_PLOT3D_AUTO) FZ_CHECK(l->iblank == o->iblank, "iblank override ignored");
    }
    if (o->big_endian != CVR_PLOT3D_AUTO) FZ_CHECK(l->big_endian == o->big_endian, "byte order override ignored");
    if (o->real_size) FZ_CHECK(l->real_size == o->real_size, "real size override ignored");
    if (o->record_markers != CVR_PLOT3D_AUTO)
        FZ_CHECK(l->record_markers == o->record_markers, "record marker override ignored");
    if (o->multi_grid != CVR_PLOT3D_AUTO) FZ_CHECK(l->multi_grid == o->multi_grid, "multi-grid override ignored");
}

int cvr_fuzz_plot3d(const uint8_t *data, size_t size)
{
    fz_in f = fz_make(data, size);
    unsigned split = fz_u16(&f);
    uint32_t bits = fz_u8(&f);
    bits |= (uint32_t)fz_u8(&f) << 8;
    bits |= (uint32_t)fz_u8(&f) << 16;
    size_t rest = f.n;
    size_t xyz_len = rest ? split % (rest + 1) : 0;
    const uint8_t *xyz = f.p, *q = f.p + xyz_len;
    size_t q_len = rest - xyz_len;
    int with_q = (bits >> 16 & 1) != 0;

    cvr_plot3d_opts o = CVR_PLOT3D_OPTS_INIT;
    o.big_endian = fz_p3_tri(bits & 3);
    o.real_size = (bits >> 2 & 3) == 1 ? 4 : (bits >> 2 & 3) == 2 ? 8 : 0;
    o.record_markers = fz_p3_tri(bits >> 4 & 3);
    o.iblank = fz_p3_tri(bits >> 6 & 3);
    o.multi_grid = fz_p3_tri(bits >> 8 & 3);
    o.block = (int)(bits >> 10 & 3);
    o.function = fz_p3_functions[bits >> 12 & 15];
    if (bits >> 20 & 1) { /* one invalid (or unusual) option */
        switch (bits >> 21 & 7) {
        case 0: o.real_size = 5; break;
        case 1: o.big_endian = 7; break;
        case 2: o.block = -1; break;
        case 3: o.function = 101; break;
        case 4: o.gamma = 1.0; break;
        case 5: o.gas_r = 0.0; break;
        case 6: o.block = 1 << 30; break;
        default: o.gamma = NAN; break;
        }
    }

    cvr_ctx *ctx = fz_ctx();
    cvr_grid *g = (cvr_grid *)&f; /* not NULL: the call must set it */
    cvr_plot3d_layout xl, ql;
    memset(&xl, 0, sizeof xl);
    memset(&ql, 0, sizeof ql);
    cvr_status st = cvr_plot3d_load_mem(ctx, "fuzz.xyz", xyz, xyz_len, with_q ? "fuzz.q" : NULL, with_q ? q : NULL,
                                        with_q ? q_len : 0, &o, &g, &xl, &ql);
    if (!fz_status(ctx, st, "cvr_plot3d_load_mem")) {
        FZ_CHECK(g == NULL, "cvr_plot3d_load_mem failed but left a grid");
        cvr_ctx_destroy(ctx);
        return 0;
    }
    FZ_CHECK(g != NULL, "cvr_plot3d_load_mem succeeded without a grid");
    int ni, nj, nk;
    cvr_grid_dims(g, &ni, &nj, &nk);
    FZ_CHECK(ni >= 2 && nj >= 2 && nk >= 2, "grid dims < 2");
    size_t np = cvr_grid_num_points(g);
    FZ_CHECK(np == (size_t)ni * (size_t)nj * (size_t)nk, "num_points != ni*nj*nk");
    FZ_CHECK(np <= CVR_GRID_MAX_POINTS, "num_points beyond CVR_GRID_MAX_POINTS");
    FZ_LIMIT(np <= FZ_MAX_POINTS, "num_points beyond the point limit");
    FZ_CHECK(cvr_grid_num_cells(g) == (size_t)(ni - 1) * (size_t)(nj - 1) * (size_t)(nk - 1), "num_cells");
    FZ_CHECK(cvr_grid_is_finalized(g), "loaded grid not finalized");
    fz_p3_check_layout(&xl, &o, xyz_len, 1);
    FZ_CHECK(xl.data_bytes >= 3 * np * (size_t)xl.real_size, "XYZ data smaller than the points");
    const double *c = cvr_grid_xyz_const(g), *s = cvr_grid_scalar_const(g);
    FZ_CHECK(c != NULL && s != NULL, "grid arrays");
    for (size_t i = 0; i < 3 * np; i++) FZ_CHECK(isfinite(c[i]), "non-finite coordinate");
    for (size_t i = 0; i < np; i++) FZ_CHECK(isfinite(s[i]), "non-finite scalar");
    FZ_CHECK(cvr_grid_has_q(g) == with_q, "Q attached iff a Q buffer was given");
    if (with_q) {
        fz_p3_check_layout(&ql, &o, q_len, 0);
        FZ_CHECK(ql.data_bytes >= 5 * np * (size_t)ql.real_size, "Q data smaller than the points");
        FZ_CHECK(cvr_grid_function(g) == o.function, "active function != the one asked");
        for (int k = 0; k < 5; k++) {
            const double *qc = cvr_grid_q(g, k);
            FZ_CHECK(qc != NULL, "Q component missing");
            for (size_t i = 0; i < np; i++) FZ_CHECK(isfinite(qc[i]), "non-finite Q value");
        }
    }
    const int32_t *ib = cvr_grid_iblank(g);
    if (ib && xl.iblank == 0) FZ_CHECK(0, "IBLANK array without IBLANK in the layout");
    double smin, smax, lo[3], hi[3];
    cvr_grid_scalar_range(g, &smin, &smax);
    FZ_CHECK(isfinite(smin) && isfinite(smax) && smin <= smax, "scalar range");
    cvr_grid_bounds(g, lo, hi);
    for (int d = 0; d < 3; d++) FZ_CHECK(lo[d] <= hi[d], "bounds");
    cvr_grid_destroy(g);
    cvr_ctx_destroy(ctx);
    return 0;
}

#ifndef CVR_FUZZ_NO_MAIN
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) { return cvr_fuzz_plot3d(data, size); }
#endif
