/* actuator.h -- input nonlinearities u(v) of the paper-000 plants.
 *
 * Kinds (the plant's Integer parameter `actuator`):
 *   0 none        u = v
 *   1 saturation  u = min(max(v, -sat_max), sat_max)
 *   2 dead-zone   u = m_r(v) (v - b_r) for v >= b_r, 0 for -b_l < v < b_r,
 *                 u = m_l(v) (v + b_l) for v <= -b_l, with
 *                 m_r(v) = dz_mr0 + dz_mr1 sin v, m_l(v) = dz_ml0 + dz_ml1 cos v
 *   3 backlash    u = min(max(u_prev, m (v - B_r)), m (v + B_l))       (memory u_prev)
 *   4 hysteresis  backlash-like hysteresis of Su et al. (IEEE TAC 2000),
 *                 du/dt = a |dv/dt| (c v - u) + B1 dv/dt               (memory u_prev, v_prev)
 *
 * The plant's input v is held over a communication step, so v only jumps
 * between steps; backlash and the hysteresis are rate independent, so the
 * output after a jump v_prev -> v is the one at the end of a monotone sweep.
 * For the hysteresis that is the closed-form solution of the sweep ODE
 * du/dv = s a (c v - u) + B1, s = sign(v - v_prev):
 *   u = c v + w* + (u_prev - c v_prev - w*) exp(-a |v - v_prev|),
 *   w* = s (B1 - c) / a.
 * Both rules are idempotent (a second evaluation at the same v changes
 * nothing), which is what makes committing the memory once per step exact.
 */
#ifndef ACTUATOR_H
#define ACTUATOR_H

enum {
    ACT_NONE = 0,
    ACT_SATURATION = 1,
    ACT_DEADZONE = 2,
    ACT_BACKLASH = 3,
    ACT_HYSTERESIS = 4,
    ACT_KINDS
};

/* Offsets of the actuator parameters inside a contiguous block of Reals. */
enum {
    ACT_sat_max,
    ACT_dz_br,
    ACT_dz_bl,
    ACT_dz_mr0,
    ACT_dz_mr1,
    ACT_dz_ml0,
    ACT_dz_ml1,
    ACT_bl_m,
    ACT_bl_br,
    ACT_bl_bl,
    ACT_hy_a,
    ACT_hy_c,
    ACT_hy_b1,
    ACT_NPAR
};

/* u(v) for the given kind; p points at the ACT_NPAR parameters, u_prev and
 * v_prev are the memory (last output and last input).  Unknown kinds act as
 * ACT_NONE.  Pure: the caller commits the memory (u_prev = result, v_prev = v). */
double actuator_output(int kind, const double *p, double v, double u_prev, double v_prev);

#endif
