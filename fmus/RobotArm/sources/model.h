/* model.h -- sizes and value references of the RobotArm plant
 * (paper 002, Example 2: single-link arm).  Reals first, then Integers. */
#ifndef MODEL_H
#define MODEL_H

#define MODEL_NX 2 /* continuous states: angle x1, angular velocity x2 */
#define MODEL_DETERMINISTIC /* no noise: the runtime supplies model_diffusion */

enum {
    VR_x1,   /* angle theta, rad (output) */
    VR_x2,   /* angular velocity, rad/s (output) */
    VR_u,    /* applied torque, N.m (input) */
    VR_uf,   /* additive actuator fault, N.m, enters as u - u_f (input) */
    VR_D,    /* viscous friction, N.m.s/rad */
    VR_M,    /* payload mass, kg */
    VR_J,    /* moment of inertia, kg.m2 (the paper's "g") */
    VR_g0,   /* gravity, m/s2 */
    VR_L,    /* arm length, m */
    VR_x10,  /* initial angle, rad */
    VR_x20,  /* initial angular velocity, rad/s */
    VR_dt,   /* internal fixed step, s */
    MODEL_NR,
    VR_seed = MODEL_NR, /* unused: deterministic plant (Integer) */
    MODEL_VR_END
};
#define MODEL_NI (MODEL_VR_END - MODEL_NR)

#define MODEL_DT(s) ((s)->r[VR_dt])
#define MODEL_SEED(s) ((s)->i[VR_seed - MODEL_NR])

#endif
