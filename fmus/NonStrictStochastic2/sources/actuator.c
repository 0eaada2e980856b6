/* actuator.c -- input nonlinearities u(v); see actuator.h for the definitions. */
#include <math.h>

#include "actuator.h"

static double deadzone(const double *p, double v)
{
    if (v >= p[ACT_dz_br]) return (p[ACT_dz_mr0] + p[ACT_dz_mr1] * sin(v)) * (v - p[ACT_dz_br]);
    if (v <= -p[ACT_dz_bl]) return (p[ACT_dz_ml0] + p[ACT_dz_ml1] * cos(v)) * (v + p[ACT_dz_bl]);
    return 0.0;
}

static double backlash(const double *p, double v, double u_prev)
{
    double lo = p[ACT_bl_m] * (v - p[ACT_bl_br]);
    double hi = p[ACT_bl_m] * (v + p[ACT_bl_bl]);
    double u = u_prev > lo ? u_prev : lo;
    return u < hi ? u : hi;
}

static double hysteresis(const double *p, double v, double u_prev, double v_prev)
{
    double dv = v - v_prev, a = p[ACT_hy_a], c = p[ACT_hy_c], s, wstar;
    if (dv == 0.0) return u_prev;
    s = dv > 0.0 ? 1.0 : -1.0;
    wstar = s * (p[ACT_hy_b1] - c) / a;
    return c * v + wstar + (u_prev - c * v_prev - wstar) * exp(-a * fabs(dv));
}

double actuator_output(int kind, const double *p, double v, double u_prev, double v_prev)
{
    switch (kind) {
    case ACT_SATURATION: {
        double m = p[ACT_sat_max];
        return v > m ? m : (v < -m ? -m : v);
    }
    case ACT_DEADZONE: return deadzone(p, v);
    case ACT_BACKLASH: return backlash(p, v, u_prev);
    case ACT_HYSTERESIS: return hysteresis(p, v, u_prev, v_prev);
    default: return v;
    }
}
