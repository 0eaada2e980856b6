/* model.h -- sizes and value references of the StochasticMassSpringDamper plant (generated layout).
 * Value references must match modelDescription.xml: Real variables are
 * 0 .. MODEL_NR-1, Integer variables MODEL_NR .. MODEL_NR+MODEL_NI-1.
 * The actuator parameters sat_max .. hy_b1 are contiguous, in the order of
 * actuator.h (ACT_*), starting at VR_sat_max. */
#ifndef MODEL_H
#define MODEL_H

#define MODEL_NX 2 /* continuous states: x1, x2 */

enum {
    VR_x1, /* state x1 = y (plant output) */
    VR_x2, /* state x2 */
    VR_u, /* actuator output u(v) applied over the last step */
    VR_v_applied, /* actuator input v applied over the last step */
    VR_v, /* control input v (before the actuator nonlinearity) */
    VR_h1_off, /* control direction h1(t) = h1_off + h1_amp sin(h1_freq t + h1_phase): offset */
    VR_h1_amp, /* h1: amplitude */
    VR_h1_freq, /* h1: angular frequency */
    VR_h1_phase, /* h1: phase */
    VR_h2_off, /* control direction h2(t) = h2_off + h2_amp sin(h2_freq t + h2_phase): offset */
    VR_h2_amp, /* h2: amplitude */
    VR_h2_freq, /* h2: angular frequency */
    VR_h2_phase, /* h2: phase */
    VR_m, /* mass */
    VR_k, /* spring stiffness (PLACEHOLDER) */
    VR_c, /* damping (PLACEHOLDER) */
    VR_g_a, /* diffusion on x2: g = g_a x1 x2 */
    VR_noise, /* scale of the diffusion term (0 = deterministic, RK4) */
    VR_x1_0, /* initial position (PLACEHOLDER) */
    VR_x2_0, /* initial velocity */
    VR_sat_max, /* saturation: |u| <= sat_max */
    VR_dz_br, /* dead-zone: right break point b_r */
    VR_dz_bl, /* dead-zone: left break point b_l (u = 0 for -b_l < v < b_r) */
    VR_dz_mr0, /* dead-zone: right slope m_r(v) = dz_mr0 + dz_mr1 sin(v) */
    VR_dz_mr1, /* dead-zone: right slope sine amplitude */
    VR_dz_ml0, /* dead-zone: left slope m_l(v) = dz_ml0 + dz_ml1 cos(v) */
    VR_dz_ml1, /* dead-zone: left slope cosine amplitude */
    VR_bl_m, /* backlash: slope m */
    VR_bl_br, /* backlash: right gap B_r (u = m (v - B_r) moving right) */
    VR_bl_bl, /* backlash: left gap B_l (u = m (v + B_l) moving left) */
    VR_hy_a, /* hysteresis (Su et al. 2000): du/dt = a |dv/dt| (c v - u) + B1 dv/dt, a */
    VR_hy_c, /* hysteresis: slope c (c > B1) */
    VR_hy_b1, /* hysteresis: B1 */
    VR_act_u, /* actuator memory: last output u (backlash, hysteresis) */
    VR_act_v, /* actuator memory: last input v (hysteresis) */
    VR_dt, /* internal fixed integration step (Euler-Maruyama) */
    MODEL_NR,
    VR_seed = MODEL_NR, /* noise seed (counter-based generator key) */
    VR_actuator, /* actuator model: 0 none, 1 saturation, 2 dead-zone, 3 backlash, 4 hysteresis */
    MODEL_VR_END
};
#define MODEL_NI (MODEL_VR_END - MODEL_NR)

#define MODEL_DT(s) ((s)->r[VR_dt])
#define MODEL_SEED(s) ((s)->i[VR_seed - MODEL_NR])
#define MODEL_ACTUATOR(s) ((s)->i[VR_actuator - MODEL_NR])

#endif
