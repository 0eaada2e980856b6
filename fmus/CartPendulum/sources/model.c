/* model.c -- CartPendulum equations, M(q) qdd + C(q, qd) qd + G(q) + tau(t) = u:
 *
 *   M(q) = [[M + m, s12 m l sin th], [s12 m l sin th, m l^2]]
 *   C(q, qd) q = [c12 thd^2 ... ] (only C12 non-zero)
 *   G(q) = [0, m g l cos th]
 *
 * theta is measured from the horizontal (theta = pi/2 upright).
 * model = 0 (default, Lagrangian of a point mass l from the hinge):
 *   M12 = -m l sin th, C12 = -m l thd cos th.
 * model = 1 (the matrices as printed in the paper, signs as extracted):
 *   M12 = +m l sin th, C12 = +m l thd sin th.
 * Disturbance tau(t): 0 off, 1 tau_i = A_i sin(w t) for t >= t_d,
 * 2 tau_i = A_i for t >= t_d.
 */
#include <math.h>

#include "plant.h"

enum { X, TH, XD, THD };

void model_defaults(PlantState *s)
{
    for (int k = 0; k < MODEL_NR; ++k)
        s->r[k] = 0.0;
    s->r[VR_M] = 10.0;
    s->r[VR_m] = 1.0;
    s->r[VR_l] = 1.0;
    s->r[VR_g] = 10.0;
    s->r[VR_x0] = 0.5;
    s->r[VR_theta0] = 1.0;
    s->r[VR_domega] = 1.0;
    s->r[VR_dt] = 1e-3;
    s->i[VR_model - MODEL_NR] = 0;
    s->i[VR_disturbance - MODEL_NR] = 0;
    s->i[VR_seed - MODEL_NR] = 0;
}

void model_initialize(PlantState *s)
{
    s->x[X] = s->r[VR_x0];
    s->x[TH] = s->r[VR_theta0];
    s->x[XD] = s->r[VR_xdot0];
    s->x[THD] = s->r[VR_thetadot0];
}

static void disturbance(const PlantState *s, double t, double tau[2])
{
    int kind = s->i[VR_disturbance - MODEL_NR];
    double w = 0.0;
    tau[0] = tau[1] = 0.0;
    if (kind == 0 || t < s->r[VR_dtime])
        return;
    w = (kind == 1) ? sin(s->r[VR_domega] * t) : 1.0;
    tau[0] = s->r[VR_damp1] * w;
    tau[1] = s->r[VR_damp2] * w;
}

void model_derivatives(const PlantState *s, double t, const double *x, double *dxdt)
{
    const double Mc = s->r[VR_M], m = s->r[VR_m], l = s->r[VR_l], g = s->r[VR_g];
    const double th = x[TH], xd = x[XD], thd = x[THD];
    const int literal = s->i[VR_model - MODEL_NR] == 1;
    double tau[2], m11, m12, m22, c12, rhs1, rhs2, det;
    (void)xd;
    disturbance(s, t, tau);
    m11 = Mc + m;
    m22 = m * l * l;
    if (literal) {
        m12 = m * l * sin(th);
        c12 = m * l * thd * sin(th);
    } else {
        m12 = -m * l * sin(th);
        c12 = -m * l * thd * cos(th);
    }
    rhs1 = s->r[VR_u1] - c12 * thd - tau[0];
    rhs2 = s->r[VR_u2] - m * g * l * cos(th) - tau[1];
    det = m11 * m22 - m12 * m12;
    dxdt[X] = xd;
    dxdt[TH] = thd;
    dxdt[XD] = (m22 * rhs1 - m12 * rhs2) / det;
    dxdt[THD] = (-m12 * rhs1 + m11 * rhs2) / det;
}

void model_outputs(PlantState *s)
{
    double tau[2];
    s->r[VR_q1] = s->x[X];
    s->r[VR_q2] = s->x[TH];
    s->r[VR_qd1] = s->x[XD];
    s->r[VR_qd2] = s->x[THD];
    disturbance(s, plant_time(s), tau);
    s->r[VR_tau1] = tau[0];
    s->r[VR_tau2] = tau[1];
}
