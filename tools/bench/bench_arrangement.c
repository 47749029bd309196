/* bench_arrangement.c — per-cell cost of the section 2.4 geometry (issue 6): the sweep-line
 * arrangement of a projected hexahedron (paper mode and with diagonals) against Shirley–Tuchman
 * projection of its five tetrahedra, on 300,000 calls over 65,536 random convex hexahedra
 * (affine images of the unit cube, half of them with faces bent by up to 0.05, in pixel-sized
 * screen coordinates), fixed xorshift stream, one thread; each figure is the best of 5 runs
 * (CPU time of the process, so that other load on the machine counts less). The blunt fin has
 * 37,479 cells. */
#include "cvr.h"
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define NCELL 65536
#define NCALL 300000
#define REPS 5
#define BLUNT_FIN_CELLS 37479

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static uint64_t xs_next(uint64_t *s)
{
    uint64_t x = *s;
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    return *s = x;
}
static double sunit(uint64_t *s) { return 2.0 * (double)(xs_next(s) >> 11) * (1.0 / 9007199254740992.0) - 1.0; }

static void make_cells(double *xyz, double *sc)
{
    uint64_t st = 0x2545F4914F6CDD1Dull;
    for (int c = 0; c < NCELL; c++) {
        double M[3][3], t[3];
        for (int i = 0; i < 3; i++) {
            for (int j = 0; j < 3; j++) M[i][j] = 1.5 * ((i == j) + 0.6 * sunit(&st));
            t[i] = 256.0 + 200.0 * sunit(&st);
        }
        double pert = (c & 1) ? 0.05 : 0.0;
        for (int n = 0; n < 8; n++) {
            double q[3] = {(double)(n & 1), (double)((n >> 1) & 1), (double)((n >> 2) & 1)};
            for (int i = 0; i < 3; i++) q[i] += pert * sunit(&st);
            for (int i = 0; i < 3; i++) xyz[24 * c + 3 * n + i] = M[i][0] * q[0] + M[i][1] * q[1] + M[i][2] * q[2] + t[i];
            sc[8 * c + n] = sunit(&st);
        }
    }
}

int main(void)
{
    double *xyz = malloc(sizeof(double) * 24 * NCELL), *sc = malloc(sizeof(double) * 8 * NCELL);
    cvr_hex_arrangement *A = malloc(sizeof *A);
    if (!xyz || !sc || !A) {
        fprintf(stderr, "bench_arrangement: out of memory\n");
        return 1;
    }
    make_cells(xyz, sc);
    printf("cvr_hex_arrangement: %zu bytes (caller-owned workspace, one per thread)\n", sizeof *A);
    const unsigned modes[2] = {0, CVR_ARR_DIAGONALS};
    const char *names[2] = {"paper mode (12 edges)", "with diagonals"};
    double per_hex[2];
    for (int m = 0; m < 2; m++) {
        long polys = 0, degen = 0;
        double best = INFINITY;
        for (int rep = 0; rep < REPS; rep++) {
        polys = degen = 0;
        double t0 = now();
        for (int k = 0; k < NCALL; k++) {
            int c = k & (NCELL - 1);
            cvr_status st = cvr_hex_arrangement_build(&xyz[24 * c], &sc[8 * c], modes[m], A, NULL);
            if (st == CVR_ERR_DEGENERATE) {
                degen++;
                st = cvr_hex_arrangement_fallback(&xyz[24 * c], &sc[8 * c], modes[m], A);
            }
            if (st != CVR_OK) {
                fprintf(stderr, "bench_arrangement: cell %d: %s\n", c, cvr_status_str(st));
                return 1;
            }
            polys += A->n_polys;
        }
        double dt = now() - t0;
        if (dt < best) best = dt;
        }
        per_hex[m] = best / NCALL;
        printf("arrangement, %-22s %7.3f us/cell  %5.2f polygons/cell  %ld degenerate  "
               "-> %.1f ms per %d cells\n",
               names[m], 1e6 * per_hex[m], (double)polys / NCALL, degen, 1e3 * per_hex[m] * BLUNT_FIN_CELLS,
               BLUNT_FIN_CELLS);
    }
    cvr_tet_proj T;
    long tris = 0;
    double tbest = INFINITY;
    for (int rep = 0; rep < REPS; rep++) {
    tris = 0;
    double t0 = now();
    for (int k = 0; k < NCALL; k++) {
        int c = k & (NCELL - 1);
        int tets[5][4];
        cvr_hex_to_5tets(c & 1, tets);
        for (int t = 0; t < 5; t++) {
            double q[12], s[4];
            for (int n = 0; n < 4; n++) {
                memcpy(&q[3 * n], &xyz[24 * c + 3 * tets[t][n]], 3 * sizeof(double));
                s[n] = sc[8 * c + tets[t][n]];
            }
            if (cvr_tet_project(q, s, &T, NULL) != CVR_OK) return 1;
            tris += T.n_tris;
        }
    }
    double dt = now() - t0;
    if (dt < tbest) tbest = dt;
    }
    double tet = tbest / NCALL;
    printf("tetrahedra, 5 per hexahedron       %7.3f us/cell  %5.2f triangles/cell          "
           "-> %.1f ms per %d cells\n",
           1e6 * tet, (double)tris / NCALL, 1e3 * tet * BLUNT_FIN_CELLS, BLUNT_FIN_CELLS);
    printf("ratio arrangement / 5 tetrahedra: paper mode %.2f, with diagonals %.2f\n", per_hex[0] / tet, per_hex[1] / tet);
    free(xyz);
    free(sc);
    free(A);
    return 0;
}
