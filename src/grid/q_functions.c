/* q_functions.c — PLOT3D scalar functions derived from Q (rho, rho*u, rho*v, rho*w, e0),
 * numbered and computed as VTK's vtkMultiBlockPLOT3DReader does, with free-stream
 * rho_inf = c_inf = 1, p_inf = 1/gamma and cv = R/(gamma-1). Supports the data the paper
 * renders (§5: density and velocity magnitude); omits swirl and the vector functions. */
#include "grid_internal.h"
#include "core/ctx_internal.h"
#include <math.h>
#include <string.h>

typedef struct qfunc {
    int number;
    const char *name;
} qfunc;

static const qfunc qfuncs[] = {
    {100, "density"},           {110, "pressure"},        {111, "pressure coefficient"},
    {112, "mach number"},       {113, "sound speed"},     {120, "temperature"},
    {130, "enthalpy"},          {140, "internal energy"}, {144, "kinetic energy"},
    {153, "velocity magnitude"}, {163, "stagnation energy"}, {170, "entropy"},
};
#define NQFUNCS (sizeof qfuncs / sizeof qfuncs[0])

const char *cvr_q_function_name(int function)
{
    for (size_t f = 0; f < NQFUNCS; f++)
        if (qfuncs[f].number == function) return qfuncs[f].name;
    return NULL;
}

const char *cvr_q_function_list(void)
{
    return "100 density, 110 pressure, 111 pressure coefficient, 112 mach number, 113 sound speed, "
           "120 temperature, 130 enthalpy, 140 internal energy, 144 kinetic energy, 153 velocity magnitude, "
           "163 stagnation energy, 170 entropy";
}

typedef struct qconst {
    double gamma, gas_r, fsmach;
} qconst;

static double qeval(const cvr_grid *g, const qconst *qc, int function, size_t p)
{
    const size_t n = g->npts;
    const double gamma = qc->gamma;
    const double pinf = 1.0 / gamma; /* rho_inf * c_inf^2 / gamma with rho_inf = c_inf = 1 */
    const double cv = qc->gas_r / (gamma - 1.0);
    const double rho = g->q[p], e = g->q[4 * n + p];
    /* Q1: a zero density is replaced by 1 before dividing, as VTK does. */
    double d = rho != 0.0 ? rho : 1.0;
    double rr = 1.0 / d;
    double u = g->q[n + p] * rr, v = g->q[2 * n + p] * rr, w = g->q[3 * n + p] * rr;
    double v2 = u * u + v * v + w * w;
    double pr = (gamma - 1.0) * (e - 0.5 * d * v2); /* p = (gamma-1)(e0 - rho |V|^2 / 2) */
    switch (function) {
    case 100: return rho;
    case 110: return pr;
    case 111: return (pr - pinf) / (0.5 * qc->fsmach * qc->fsmach); /* (p - p_inf) / (rho_inf V_inf^2 / 2) */
    case 112: return sqrt(v2) / sqrt(gamma * pr * rr);              /* |V| / c */
    case 113: return sqrt(gamma * pr * rr);                         /* c = sqrt(gamma p / rho) */
    case 120: return pr * rr / qc->gas_r;                           /* T = p / (rho R) */
    case 130: return gamma * (e * rr - 0.5 * v2);                   /* h = gamma (e0/rho - |V|^2/2) */
    /* Q2: 140 is the specific internal energy e0/rho - |V|^2/2 (VTK's old reader showed e0). */
    case 140: return e * rr - 0.5 * v2;
    case 144: return 0.5 * v2;
    case 153: return sqrt(v2);
    case 163: return e;
    default: return cv * log((pr / pinf) / pow(d, gamma)); /* 170: s = cv ln((p/p_inf) / (rho/rho_inf)^gamma) */
    }
}

cvr_status cvr_grid_select_function(cvr_ctx *ctx, cvr_grid *g, int function, double gamma, double gas_r)
{
    if (!g) return cvr__error(ctx, CVR_ERR_ARG, "cvr_grid_select_function: grid is NULL");
    const char *src = g->source[0] ? g->source : "grid";
    const char *name = cvr_q_function_name(function);
    if (!name)
        return cvr__error(ctx, CVR_ERR_ARG, "unknown scalar function %d; valid functions: %s", function,
                          cvr_q_function_list());
    if (!g->q) return cvr__error(ctx, CVR_ERR_STATE, "%s: scalar function %d (%s) needs a Q file", src, function, name);
    if (!(gamma > 1.0) || !isfinite(gamma))
        return cvr__error(ctx, CVR_ERR_ARG, "gamma must be a finite number > 1, got %g", gamma);
    if (!(gas_r > 0.0) || !isfinite(gas_r))
        return cvr__error(ctx, CVR_ERR_ARG, "gas constant must be a finite number > 0, got %g", gas_r);
    const double fsmach = g->q_fs[0];
    if (function == 111 && fsmach == 0.0)
        return cvr__error(ctx, CVR_ERR_ARG, "%s: pressure coefficient (111) needs a nonzero free-stream Mach number",
                          src);
    /* Two passes: check every value first, so a failure leaves the old scalar intact. */
    qconst qc = {gamma, gas_r, fsmach};
    for (size_t p = 0; p < g->npts; p++) {
        double s = qeval(g, &qc, function, p);
        if (!isfinite(s)) {
            int i = (int)(p % (size_t)g->ni), j = (int)(p / (size_t)g->ni % (size_t)g->nj),
                k = (int)(p / ((size_t)g->ni * (size_t)g->nj));
            return cvr__error(ctx, CVR_ERR_NONFINITE,
                              "%s: %s (%d) of the Q data is not finite at point (%d,%d,%d)", src, name, function, i, j,
                              k);
        }
    }
    for (size_t p = 0; p < g->npts; p++) g->scalar[p] = qeval(g, &qc, function, p);
    cvr_grid_set_scalar_name(g, name);
    g->function = function;
    g->gamma = gamma;
    g->gas_r = gas_r;
    return cvr_grid_finalize(ctx, g);
}
