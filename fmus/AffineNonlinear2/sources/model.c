/* model.c -- AffineNonlinear2 (paper 002, Example 1):
 *     dx1 = -0.5 x1 + x2 (1 + 0.5 x2^2)          + g1 (u - u_f)
 *     dx2 = -0.8 (x1 + x2) + 0.5 x2 (1 - 0.3 x2^2) + g2 (u - u_f)
 * with g = [g1, g2] = [-0.9, -0.4] by default.
 */
#include "plant.h"

enum { X1, X2 };

void model_defaults(PlantState *s)
{
    s->r[VR_x1] = 0.32;
    s->r[VR_x2] = -0.48;
    s->r[VR_u] = 0.0;
    s->r[VR_uf] = 0.0;
    s->r[VR_g1] = -0.9;
    s->r[VR_g2] = -0.4;
    s->r[VR_x10] = 0.32;
    s->r[VR_x20] = -0.48;
    s->r[VR_dt] = 1e-3;
    s->i[VR_seed - MODEL_NR] = 0;
}

void model_initialize(PlantState *s)
{
    s->x[X1] = s->r[VR_x10];
    s->x[X2] = s->r[VR_x20];
}

void model_derivatives(const PlantState *s, double t, const double *x, double *dxdt)
{
    (void)t;
    const double v = s->r[VR_u] - s->r[VR_uf];
    const double x1 = x[X1], x2 = x[X2];
    dxdt[X1] = -0.5 * x1 + x2 * (1.0 + 0.5 * x2 * x2) + s->r[VR_g1] * v;
    dxdt[X2] = -0.8 * (x1 + x2) + 0.5 * x2 * (1.0 - 0.3 * x2 * x2) + s->r[VR_g2] * v;
}

void model_outputs(PlantState *s)
{
    s->r[VR_x1] = s->x[X1];
    s->r[VR_x2] = s->x[X2];
}
