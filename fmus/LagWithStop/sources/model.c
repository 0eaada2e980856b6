/* model.c -- LagWithStop equations: dy/dt = (u - y) / tau; the runtime asks the
 * importer to stop at t_stop (MODEL_STOP_TIME in model.h). */
#include "plant.h"

void model_defaults(PlantState *s)
{
    s->r[VR_y] = 0.0;
    s->r[VR_u] = 1.0;
    s->r[VR_tau] = 0.5;
    s->r[VR_y0] = 0.0;
    s->r[VR_t_stop] = 1.5;
    s->r[VR_dt] = 1e-3;
}

void model_initialize(PlantState *s) { s->x[0] = s->r[VR_y0]; }

void model_derivatives(const PlantState *s, double t, const double *x, double *dxdt)
{
    (void)t;
    dxdt[0] = (s->r[VR_u] - x[0]) / s->r[VR_tau];
}

void model_outputs(PlantState *s) { s->r[VR_y] = s->x[0]; }
