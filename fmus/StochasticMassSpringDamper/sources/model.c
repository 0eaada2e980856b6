/* model.c -- Example 2 of paper 000 (stochastic mass-spring-damper):
 *     dx1 = h1(t) x2 dt
 *     dx2 = [h2(t) u(v) - (k x1 + c x2)] / m dt + noise g_a x1 x2 dW
 *     h_i(t) = h_i_off + h_i_amp sin(h_i_freq t + h_i_phase)
 * The paper prints h1 = -2 + 0.5 sin(5); the default reads it as sin(5 t)
 * (h1_freq = 5, h1_phase = 0); h1_freq = 0, h1_phase = 5 gives the literal
 * constant.  u(v) is the actuator (actuator.h), memory committed once per
 * step in model_outputs.
 */
#include <math.h>

#include "actuator.h"
#include "plant.h"

enum { X1, X2 };

static double direction(const PlantState *s, int base, double t)
{
    return s->r[base] + s->r[base + 1] * sin(s->r[base + 2] * t + s->r[base + 3]);
}

static double actuator_now(const PlantState *s)
{
    return actuator_output(MODEL_ACTUATOR(s), &s->r[VR_sat_max], s->r[VR_v], s->r[VR_act_u], s->r[VR_act_v]);
}

void model_defaults(PlantState *s)
{
    static const double start[MODEL_NR] = {
        0.0, 0.0, 0.0, 0.0, 0.0,          /* x1 x2 u v_applied v */
        -2.0, 0.5, 5.0, 0.0,              /* h1 */
        -2.0, 0.1, 3.0, 0.0,              /* h2 */
        2.0, 1.0, 0.5, 0.6, 1.0,          /* m k c g_a noise */
        0.2, 0.0,                         /* x1_0 x2_0 */
        10.0, 0.5, 0.5, 1.0, -0.3, 0.8, -0.2, 1.0, 0.2, 0.2, 1.0, 3.1635, 0.345, /* actuator */
        0.0, 0.0,                         /* act_u act_v */
        1e-3,                             /* dt */
    };
    int n;
    for (n = 0; n < MODEL_NR; n++) s->r[n] = start[n];
    s->i[VR_seed - MODEL_NR] = 0;
    s->i[VR_actuator - MODEL_NR] = ACT_DEADZONE;
}

void model_initialize(PlantState *s)
{
    s->x[X1] = s->r[VR_x1_0];
    s->x[X2] = s->r[VR_x2_0];
    s->r[VR_act_u] = 0.0;
    s->r[VR_act_v] = 0.0;
}

void model_derivatives(const PlantState *s, double t, const double *x, double *dxdt)
{
    dxdt[X1] = direction(s, VR_h1_off, t) * x[X2];
    dxdt[X2] = (direction(s, VR_h2_off, t) * actuator_now(s)
                - (s->r[VR_k] * x[X1] + s->r[VR_c] * x[X2])) / s->r[VR_m];
}

int model_diffusion(const PlantState *s, double t, const double *x, double *g)
{
    const double k = s->r[VR_noise] * s->r[VR_g_a];
    (void)t;
    g[X1] = 0.0;
    g[X2] = k * x[X1] * x[X2];
    return k != 0.0;
}

void model_outputs(PlantState *s)
{
    double u = actuator_now(s);
    s->r[VR_act_u] = u;
    s->r[VR_act_v] = s->r[VR_v];
    s->r[VR_u] = u;
    s->r[VR_v_applied] = s->r[VR_v];
    s->r[VR_x1] = s->x[X1];
    s->r[VR_x2] = s->x[X2];
}
