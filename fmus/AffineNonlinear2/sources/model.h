/* model.h -- sizes and value references of the AffineNonlinear2 plant
 * (paper 002, Example 1).  Real variables 0 .. MODEL_NR-1, then Integers. */
#ifndef MODEL_H
#define MODEL_H

#define MODEL_NX 2 /* continuous states: x1, x2 */
#define MODEL_DETERMINISTIC /* no noise: the runtime supplies model_diffusion */

enum {
    VR_x1,   /* state x1 (output) */
    VR_x2,   /* state x2 (output) */
    VR_u,    /* control input (input) */
    VR_uf,   /* additive actuator fault, enters as u - u_f (input) */
    VR_g1,   /* input gain g1 */
    VR_g2,   /* input gain g2 */
    VR_x10,  /* initial x1 */
    VR_x20,  /* initial x2 */
    VR_dt,   /* internal fixed step, s */
    MODEL_NR,
    VR_seed = MODEL_NR, /* unused: deterministic plant (Integer) */
    MODEL_VR_END
};
#define MODEL_NI (MODEL_VR_END - MODEL_NR)

#define MODEL_DT(s) ((s)->r[VR_dt])
#define MODEL_SEED(s) ((s)->i[VR_seed - MODEL_NR])

#endif
