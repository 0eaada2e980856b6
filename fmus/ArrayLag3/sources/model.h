/* model.h -- sizes and value references of ArrayLag3: three first-order lags
 * dy[k]/dt = (u[k] - y[k]) / T with FMI 3.0 array ports u[3] -> y[3]. An array's
 * elements are consecutive storage slots from its value reference on (plant.h,
 * MODEL_ARRAY_LENGTH); the value references in between belong to no variable. */
#ifndef MODEL_H
#define MODEL_H

#define MODEL_NX 3 /* continuous states: y[0], y[1], y[2] */
#define MODEL_DETERMINISTIC
#define ARRAY_N 3  /* elements of u, y and above (the structural parameter n) */

enum {
    VR_y = 0,            /* lag outputs y[3] (Float64 array output), slots 0..2 */
    VR_u = VR_y + ARRAY_N, /* lag inputs u[3] (Float64 array input), slots 3..5 */
    VR_ysum = VR_u + ARRAY_N, /* y[0] + y[1] + y[2] (Float64 output) */
    VR_T,                /* time constant, s */
    VR_dt,               /* internal fixed step, s */
    MODEL_NR,
    VR_above = MODEL_NR, /* y[k] > 0.5 as 1 / 0 (Int32 array output), slots MODEL_NR.. */
    MODEL_VR_I_END = VR_above + ARRAY_N,
    VR_n = MODEL_VR_I_END, /* number of elements (UInt64 structural parameter) */
    MODEL_VR_END
};
#define MODEL_NI (MODEL_VR_I_END - MODEL_NR)
#define MODEL_NU64 (MODEL_VR_END - MODEL_VR_I_END)
#define MODEL_ARRAY_LENGTH(vr) ((vr) == VR_y || (vr) == VR_u || (vr) == VR_above ? ARRAY_N : 1)

#define MODEL_DT(s) ((s)->r[VR_dt])
#define MODEL_SEED(s) 0 /* no noise */

#endif
