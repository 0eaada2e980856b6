/* model.h -- sizes and value references of the MassSpringDamper plant.
 * Value references must match modelDescription.xml: Real variables are
 * 0 .. MODEL_NR-1, Integer variables MODEL_NR .. MODEL_NR+MODEL_NI-1. */
#ifndef MODEL_H
#define MODEL_H

#define MODEL_NX 2 /* continuous states: x, v */

enum {
    VR_x,     /* position, m (output) */
    VR_v,     /* velocity, m/s (output) */
    VR_F,     /* force, N (input) */
    VR_m,     /* mass, kg */
    VR_c,     /* damping, N.s/m */
    VR_k,     /* stiffness, N/m */
    VR_sigma, /* noise intensity on v, m/s^1.5 */
    VR_x0,    /* initial position, m */
    VR_v0,    /* initial velocity, m/s */
    VR_dt,    /* internal fixed step, s */
    MODEL_NR,
    VR_seed = MODEL_NR, /* noise seed (Integer) */
    MODEL_VR_END
};
#define MODEL_NI (MODEL_VR_END - MODEL_NR)

/* The runtime needs the internal step (s) and the noise seed. */
#define MODEL_DT(s) ((s)->r[VR_dt])
#define MODEL_SEED(s) ((s)->i[VR_seed - MODEL_NR])

#endif
