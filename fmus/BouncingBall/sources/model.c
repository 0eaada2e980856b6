/* model.c -- BouncingBall equations:
 *     dh/dt = v,  dv/dt = -g          while in flight
 *     at h = 0 with v < 0:  v := -e v  (a bounce); below v_min the ball rests.
 * Event indicator: h.  Bounce n happens at t_n = t_1 + sum_{k=1}^{n-1} 2 e^k v_1 / g
 * with t_1 = sqrt(2 h0 / g), v_1 = g t_1.
 */
#include <float.h>

#include "plant.h"

enum { H, V };

#define RESTING(s) ((s)->b[VR_resting - MODEL_VR_I_END])
#define BOUNCES(s) ((s)->i[VR_bounces - MODEL_NR])

void model_defaults(PlantState *s)
{
    s->r[VR_h] = 1.0;
    s->r[VR_v] = 0.0;
    s->r[VR_t_bounce] = 0.0;
    s->r[VR_h0] = 1.0;
    s->r[VR_g] = 9.81;
    s->r[VR_e] = 0.8;
    s->r[VR_v_min] = 0.1;
    s->r[VR_dt] = 1e-3;
    BOUNCES(s) = 0;
    RESTING(s) = 0;
}

void model_initialize(PlantState *s)
{
    s->x[H] = s->r[VR_h0];
    s->x[V] = 0.0;
    s->r[VR_t_bounce] = 0.0;
    BOUNCES(s) = 0;
    RESTING(s) = 0;
}

void model_derivatives(const PlantState *s, double t, const double *x, double *dxdt)
{
    (void)t;
    dxdt[H] = RESTING(s) ? 0.0 : x[V];
    dxdt[V] = RESTING(s) ? 0.0 : -s->r[VR_g];
}

void model_event_indicators(const PlantState *s, double t, const double *x, double *z)
{
    (void)t;
    z[0] = RESTING(s) ? 1.0 : x[H];
}

void model_event(PlantState *s, double t)
{
    if (RESTING(s) || s->x[H] > 0.0 || s->x[V] >= 0.0) return;
    BOUNCES(s)++;
    s->r[VR_t_bounce] = t;
    /* DBL_MIN, not 0: the indicator starts positive, so leaving the ground is no crossing */
    s->x[H] = DBL_MIN;
    s->x[V] = -s->r[VR_e] * s->x[V];
    if (s->x[V] < s->r[VR_v_min]) {
        RESTING(s) = 1;
        s->x[V] = 0.0;
    }
}

void model_outputs(PlantState *s)
{
    s->r[VR_h] = s->x[H];
    s->r[VR_v] = s->x[V];
}
