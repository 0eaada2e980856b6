/* model.c -- MassSpringDamper equations:
 *     dx = v dt
 *     dv = (F - c v - k x) / m dt + sigma dW
 */
#include "plant.h"

enum { X, V }; /* indices into the state vector */

void model_defaults(PlantState *s)
{
    s->r[VR_x] = 0.0;
    s->r[VR_v] = 0.0;
    s->r[VR_F] = 0.0;
    s->r[VR_m] = 1.0;
    s->r[VR_c] = 0.5;
    s->r[VR_k] = 2.0;
    s->r[VR_sigma] = 0.0;
    s->r[VR_x0] = 0.0;
    s->r[VR_v0] = 0.0;
    s->r[VR_dt] = 1e-3;
    s->i[VR_seed - MODEL_NR] = 0;
}

void model_initialize(PlantState *s)
{
    s->x[X] = s->r[VR_x0];
    s->x[V] = s->r[VR_v0];
}

void model_derivatives(const PlantState *s, double t, const double *x, double *dxdt)
{
    (void)t;
    dxdt[X] = x[V];
    dxdt[V] = (s->r[VR_F] - s->r[VR_c] * x[V] - s->r[VR_k] * x[X]) / s->r[VR_m];
}

int model_diffusion(const PlantState *s, double t, const double *x, double *g)
{
    (void)t;
    (void)x;
    g[X] = 0.0;
    g[V] = s->r[VR_sigma];
    return s->r[VR_sigma] != 0.0;
}

void model_outputs(PlantState *s)
{
    s->r[VR_x] = s->x[X];
    s->r[VR_v] = s->x[V];
}
