/* model.c -- ArrayLag3 equations: dy[k]/dt = (u[k] - y[k]) / T, k = 0, 1, 2. */
#include "plant.h"

void model_defaults(PlantState *s)
{
    int k;
    for (k = 0; k < ARRAY_N; k++) {
        s->r[VR_y + k] = 0.0;
        s->r[VR_u + k] = 0.0;
        s->i[VR_above + k - MODEL_NR] = 0;
    }
    s->r[VR_ysum] = 0.0;
    s->r[VR_T] = 0.5;
    s->r[VR_dt] = 1e-3;
    s->u64[VR_n - PLANT_VR_U64] = ARRAY_N;
}

void model_initialize(PlantState *s)
{
    int k;
    for (k = 0; k < ARRAY_N; k++) s->x[k] = 0.0;
}

void model_derivatives(const PlantState *s, double t, const double *x, double *dxdt)
{
    int k;
    (void)t;
    for (k = 0; k < ARRAY_N; k++) dxdt[k] = (s->r[VR_u + k] - x[k]) / s->r[VR_T];
}

void model_outputs(PlantState *s)
{
    int k;
    double sum = 0.0;
    for (k = 0; k < ARRAY_N; k++) {
        s->r[VR_y + k] = s->x[k];
        s->i[VR_above + k - MODEL_NR] = s->x[k] > 0.5;
        sum += s->x[k];
    }
    s->r[VR_ysum] = sum;
}
