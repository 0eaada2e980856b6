/* model.c -- Hanger: dx = v, dv = (F - c v - k x) / m; hangs at t >= t_hang. */
#include <math.h>

#include "plant.h"

enum { X, V };

void model_defaults(PlantState *s)
{
    s->r[VR_x] = 0.0;
    s->r[VR_v] = 0.0;
    s->r[VR_F] = 0.0;
    s->r[VR_m] = 1.0;
    s->r[VR_c] = 0.5;
    s->r[VR_k] = 2.0;
    s->r[VR_t_hang] = 1e300;
    s->r[VR_dt] = 1e-3;
    s->r[VR_nan_at] = 1e300;
}

void model_initialize(PlantState *s)
{
    s->x[X] = 0.0;
    s->x[V] = 0.0;
}

void model_derivatives(const PlantState *s, double t, const double *x, double *dxdt)
{
    (void)t;
    dxdt[X] = x[V];
    dxdt[V] = (s->r[VR_F] - s->r[VR_c] * x[V] - s->r[VR_k] * x[X]) / s->r[VR_m];
}

void model_outputs(PlantState *s)
{
    double t = plant_time(s);
    s->r[VR_x] = t >= s->r[VR_nan_at] ? NAN : s->x[X];
    s->r[VR_v] = s->x[V];
    if (t >= s->r[VR_t_hang]) {
        volatile int spin = 1;
        while (spin) {
            /* never returns, on purpose: only a kill ends it */
        }
    }
}
