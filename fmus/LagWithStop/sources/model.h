/* model.h -- sizes and value references of the LagWithStop plant. */
#ifndef MODEL_H
#define MODEL_H

#define MODEL_NX 1 /* continuous state: y */
#define MODEL_DETERMINISTIC

enum {
    VR_y,      /* lag output (output) */
    VR_u,      /* input */
    VR_tau,    /* time constant, s */
    VR_y0,     /* initial output */
    VR_t_stop, /* time at which the plant asks to end the simulation, s */
    VR_dt,     /* internal fixed step, s */
    MODEL_NR
};

#define MODEL_DT(s) ((s)->r[VR_dt])
#define MODEL_SEED(s) 0 /* no noise */
#define MODEL_STOP_TIME(s) ((s)->r[VR_t_stop])

#endif
