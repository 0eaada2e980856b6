/* model.h -- sizes and value references of the CartPendulum plant
 * (vehicle with an inverted pendulum hinged at its centre, paper 001).
 * Real variables 0 .. MODEL_NR-1, Integer variables MODEL_NR .. */
#ifndef MODEL_H
#define MODEL_H

#define MODEL_NX 4 /* continuous states: x, theta, xdot, thetadot */
#define MODEL_DETERMINISTIC /* no noise: the runtime supplies model_diffusion */

enum {
    VR_q1,      /* cart position x, m (output q[1]) */
    VR_q2,      /* pendulum angle theta from the horizontal, rad (output q[2]) */
    VR_qd1,     /* cart velocity, m/s (output qd[1]) */
    VR_qd2,     /* pendulum angular velocity, rad/s (output qd[2]) */
    VR_u1,      /* force on the cart F, N (input u[1]) */
    VR_u2,      /* torque on the pendulum tau, N.m (input u[2]) */
    VR_tau1,    /* disturbance actually applied, N (output tau_d[1]) */
    VR_tau2,    /* disturbance actually applied, N.m (output tau_d[2]) */
    VR_M,       /* cart mass, kg */
    VR_m,       /* pendulum mass, kg */
    VR_l,       /* pendulum length, m */
    VR_g,       /* gravity, m/s2 */
    VR_x0,      /* initial x, m */
    VR_theta0,  /* initial theta, rad */
    VR_xdot0,   /* initial xdot, m/s */
    VR_thetadot0, /* initial thetadot, rad/s */
    VR_damp1,   /* disturbance amplitude on the cart, N */
    VR_damp2,   /* disturbance amplitude on the pendulum, N.m */
    VR_domega,  /* disturbance angular frequency, rad/s */
    VR_dtime,   /* disturbance onset time, s */
    VR_dt,      /* internal fixed step, s */
    MODEL_NR,
    VR_model = MODEL_NR, /* 0: Lagrangian-consistent, 1: literal printed matrices */
    VR_disturbance,      /* 0: off, 1: sinusoid, 2: step */
    VR_seed,             /* unused (deterministic plant), kept for the runtime */
    MODEL_VR_END
};
#define MODEL_NI (MODEL_VR_END - MODEL_NR)

#define MODEL_DT(s) ((s)->r[VR_dt])
#define MODEL_SEED(s) ((s)->i[VR_seed - MODEL_NR])

#endif
