/* model.h -- sizes and value references of the BouncingBall plant. */
#ifndef MODEL_H
#define MODEL_H

#define MODEL_NX 2 /* continuous states: h, v */
#define MODEL_NZ 1 /* event indicator: h (ground contact) */
#define MODEL_DETERMINISTIC

enum {
    VR_h,        /* height, m (output) */
    VR_v,        /* vertical velocity, m/s (output) */
    VR_t_bounce, /* time of the last bounce, s (output; 0 before the first) */
    VR_h0,       /* initial height, m */
    VR_g,        /* gravity, m/s2 */
    VR_e,        /* coefficient of restitution */
    VR_v_min,    /* rebound speed below which the ball comes to rest, m/s */
    VR_dt,       /* internal fixed step, s */
    MODEL_NR,
    VR_bounces = MODEL_NR, /* number of bounces (Integer output) */
    MODEL_VR_I_END,
    VR_resting = MODEL_VR_I_END, /* the ball lies on the ground (Boolean output) */
    MODEL_VR_END
};
#define MODEL_NI (MODEL_VR_I_END - MODEL_NR)
#define MODEL_NB (MODEL_VR_END - MODEL_VR_I_END)

#define MODEL_DT(s) ((s)->r[VR_dt])
#define MODEL_SEED(s) 0 /* no noise */

#endif
