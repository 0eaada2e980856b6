/* model.h -- Crasher: the MassSpringDamper equations plus a deliberate crash.
 * Test-only plant (tests/pipeline): it kills its own process once the time
 * reaches crash_at, to check that a crashing FMU fails only its run. */
#ifndef MODEL_H
#define MODEL_H

#define MODEL_NX 2
#define MODEL_DETERMINISTIC /* no noise: the runtime supplies model_diffusion */

enum {
    VR_x,        /* position, m (output) */
    VR_v,        /* velocity, m/s (output) */
    VR_F,        /* force, N (input) */
    VR_m,        /* mass, kg */
    VR_c,        /* damping, N.s/m */
    VR_k,        /* stiffness, N/m */
    VR_crash_at, /* time at which the plant crashes its process, s */
    VR_dt,       /* internal fixed step, s */
    MODEL_NR,
    VR_mode = MODEL_NR, /* 0: dereference NULL (SIGSEGV), 1: abort() (SIGABRT) */
    MODEL_VR_END
};
#define MODEL_NI (MODEL_VR_END - MODEL_NR)

#define MODEL_DT(s) ((s)->r[VR_dt])
#define MODEL_SEED(s) 0

#endif
