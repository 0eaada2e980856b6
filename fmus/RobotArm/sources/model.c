/* model.c -- RobotArm (paper 002, Example 2), single-link arm:
 *     J theta'' = -D theta' - M g0 L sin(theta) + (u - u_f)
 * i.e. dx1 = x2, dx2 = -(D/J) x2 - (M g0 L / J) sin x1 + (u - u_f) / J,
 * which with the defaults is -0.2 x2 - 4.905 sin x1 + 0.1 (u - u_f).
 */
#include <math.h>

#include "plant.h"

enum { X1, X2 };

void model_defaults(PlantState *s)
{
    s->r[VR_x1] = 0.52;
    s->r[VR_x2] = -0.28;
    s->r[VR_u] = 0.0;
    s->r[VR_uf] = 0.0;
    s->r[VR_D] = 2.0;
    s->r[VR_M] = 10.0;
    s->r[VR_J] = 10.0;
    s->r[VR_g0] = 9.81;
    s->r[VR_L] = 0.5;
    s->r[VR_x10] = 0.52;
    s->r[VR_x20] = -0.28;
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
    const double J = s->r[VR_J];
    dxdt[X1] = x[X2];
    dxdt[X2] = (-s->r[VR_D] * x[X2] - s->r[VR_M] * s->r[VR_g0] * s->r[VR_L] * sin(x[X1])
                + (s->r[VR_u] - s->r[VR_uf])) / J;
}

void model_outputs(PlantState *s)
{
    s->r[VR_x1] = s->x[X1];
    s->r[VR_x2] = s->x[X2];
}
