/* model.h -- sizes and value references of the ModeCounter plant: one variable
 * of every FMI 2.0 type (Real, Integer, Enumeration, Boolean, String). */
#ifndef MODEL_H
#define MODEL_H

#define MODEL_NX 1 /* continuous state: level */
#define MODEL_NZ 1 /* event indicator: capacity - level */
#define MODEL_DETERMINISTIC

enum {
    VR_level,    /* fill level (Real output) */
    VR_rate,     /* fill rate while enabled, 1/s (Real parameter) */
    VR_capacity, /* level at which the counter counts and the level restarts (Real parameter) */
    VR_dt,       /* internal fixed step, s */
    MODEL_NR,
    VR_count = MODEL_NR, /* counter (Integer output) */
    VR_total,            /* count + offset (Integer output, feedthrough) */
    VR_increment,        /* counter step (Integer parameter) */
    VR_offset,           /* added to the count in total (Integer input) */
    VR_mode,             /* direction: 1 up, 2 down (Enumeration parameter) */
    MODEL_VR_I_END,
    VR_enable = MODEL_VR_I_END, /* the level rises only while true (Boolean input) */
    VR_odd,                     /* count is odd (Boolean output) */
    MODEL_VR_B_END,
    VR_label = MODEL_VR_B_END, /* free text (String parameter) */
    MODEL_VR_END
};
#define MODEL_NI (MODEL_VR_I_END - MODEL_NR)
#define MODEL_NB (MODEL_VR_B_END - MODEL_VR_I_END)
#define MODEL_NS (MODEL_VR_END - MODEL_VR_B_END)

#define MODEL_DT(s) ((s)->r[VR_dt])
#define MODEL_SEED(s) 0 /* no noise */

#endif
