/* model.h -- Hanger: the MassSpringDamper equations plus a deliberate hang.
 * Test-only plant (tests/pipeline): once the time reaches t_hang its doStep never
 * returns (a busy loop), to check per-run time limits and interrupts; from nan_at
 * on its output x is NaN, to check where non-finite values are reported. */
#ifndef MODEL_H
#define MODEL_H

#define MODEL_NX 2
#define MODEL_DETERMINISTIC /* no noise: the runtime supplies model_diffusion */

enum {
    VR_x,      /* position, m (output) */
    VR_v,      /* velocity, m/s (output) */
    VR_F,      /* force, N (input) */
    VR_m,      /* mass, kg */
    VR_c,      /* damping, N.s/m */
    VR_k,      /* stiffness, N/m */
    VR_t_hang, /* time from which doStep spins forever, s */
    VR_dt,     /* internal fixed step, s */
    VR_nan_at, /* time from which x is NaN, s */
    MODEL_NR,
    MODEL_VR_END = MODEL_NR
};
#define MODEL_NI 0

#define MODEL_DT(s) ((s)->r[VR_dt])
#define MODEL_SEED(s) 0

#endif
