/* model.c -- Crasher: dx = v, dv = (F - c v - k x) / m; crashes at t >= crash_at. */
#include <stdlib.h>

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
    s->r[VR_crash_at] = 1e300;
    s->r[VR_dt] = 1e-3;
    s->i[VR_mode - MODEL_NR] = 0;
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
    s->r[VR_x] = s->x[X];
    s->r[VR_v] = s->x[V];
    if (plant_time(s) >= s->r[VR_crash_at]) {
        if (s->i[VR_mode - MODEL_NR] == 1) {
            abort();
        } else {
            volatile int *null = NULL;
            *null = 1; /* SIGSEGV, on purpose */
        }
    }
}
