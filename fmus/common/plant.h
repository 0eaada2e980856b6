/* plant.h -- the reusable runtime shared by all cosim plants.
 *
 * A plant supplies `model.h` (sizes, value references, macros MODEL_DT and
 * MODEL_SEED) and `model.c` (the equations, see the "model interface" below).
 * The runtime supplies fixed-step integration (RK4 when the plant is
 * deterministic, Euler-Maruyama when it has noise), the integer time index,
 * counter-based noise, event location and the FMU state; fmi2_plant.c /
 * fmi3_plant.c wrap it in the FMI 2.0 / 3.0 Co-Simulation API, and
 * fmi2_model_exchange.c / fmi3_model_exchange.c in the Model Exchange API
 * (one binary offers both; modelDescription.xml says which an FMU declares).
 *
 * Value references are numbered by type, each type's block starting where
 * the previous one ends (a count a plant does not define is 0):
 *   Real / Float64     s->r    [0, MODEL_NR)
 *   Integer / Int32    s->i    from PLANT_VR_I = MODEL_NR   (FMI 2.0 Enumeration too)
 *   Boolean            s->b    from PLANT_VR_B              (MODEL_NB)
 *   String             s->str  from PLANT_VR_S              (MODEL_NS)
 *   FMI 3.0 only: Float32 f32, Int8 i8, UInt8 u8, Int16 i16, UInt16 u16,
 *   UInt32 u32, Int64 i64 (FMI 3.0 Enumeration too), UInt64 u64, in this order
 *   (MODEL_NF32, MODEL_NI8, ..., MODEL_NU64).
 * The derivative of continuous state k is the Real variable with value
 * reference PLANT_VR_DERIVATIVE + k (computed on read); a state itself is any
 * Real variable equal to x[k] after model_outputs (usually an output).
 *
 * Optional model features (all off unless model.h defines them):
 *   MODEL_DETERMINISTIC   no noise: the runtime supplies model_diffusion (RK4);
 *   MODEL_NZ              number of event indicators; the model then writes
 *                         model_event_indicators and model_event, and the
 *                         Co-Simulation step locates the crossings itself;
 *   MODEL_STOP_TIME(s)    the time (s) at which the plant asks the importer to
 *                         end the simulation (CS: at the first communication
 *                         point at or after it; ME: a time event there);
 *   MODEL_ARRAY_LENGTH(vr) FMI 3.0 arrays: the number of elements of the
 *                         variable with value reference vr (1 for a scalar).
 *                         Its elements, in row-major order, are the storage
 *                         slots vr, vr + 1, ... of its type (the value
 *                         references in between belong to no variable).
 *
 * Time is counted as (substep index j, fraction frac of substep j done), so
 * t = t0 + (j + frac) * dt and nothing ever accumulates `t += h`.
 * All state lives in PlantState, a plain struct without pointers: getting,
 * setting and serializing the FMU state is a memcpy.
 */
#ifndef COSIM_PLANT_H
#define COSIM_PLANT_H

#include <stddef.h>
#include <stdint.h>

#include "model.h"

#ifndef MODEL_NI
#define MODEL_NI 0
#endif
#ifndef MODEL_NB
#define MODEL_NB 0
#endif
#ifndef MODEL_NS
#define MODEL_NS 0
#endif
#ifndef MODEL_NF32
#define MODEL_NF32 0
#endif
#ifndef MODEL_NI8
#define MODEL_NI8 0
#endif
#ifndef MODEL_NU8
#define MODEL_NU8 0
#endif
#ifndef MODEL_NI16
#define MODEL_NI16 0
#endif
#ifndef MODEL_NU16
#define MODEL_NU16 0
#endif
#ifndef MODEL_NU32
#define MODEL_NU32 0
#endif
#ifndef MODEL_NI64
#define MODEL_NI64 0
#endif
#ifndef MODEL_NU64
#define MODEL_NU64 0
#endif
#ifndef MODEL_NZ
#define MODEL_NZ 0
#endif
#if MODEL_NZ > 0 && !defined(MODEL_DETERMINISTIC)
#error "event indicators (MODEL_NZ > 0) are located by the RK4 path: the plant must be MODEL_DETERMINISTIC"
#endif

/* First value reference of each type block (see the table above). */
#define PLANT_VR_I (MODEL_NR)
#define PLANT_VR_B (PLANT_VR_I + MODEL_NI)
#define PLANT_VR_S (PLANT_VR_B + MODEL_NB)
#define PLANT_VR_F32 (PLANT_VR_S + MODEL_NS)
#define PLANT_VR_I8 (PLANT_VR_F32 + MODEL_NF32)
#define PLANT_VR_U8 (PLANT_VR_I8 + MODEL_NI8)
#define PLANT_VR_I16 (PLANT_VR_U8 + MODEL_NU8)
#define PLANT_VR_U16 (PLANT_VR_I16 + MODEL_NI16)
#define PLANT_VR_U32 (PLANT_VR_U16 + MODEL_NU16)
#define PLANT_VR_I64 (PLANT_VR_U32 + MODEL_NU32)
#define PLANT_VR_U64 (PLANT_VR_I64 + MODEL_NI64)
#define PLANT_VR_END (PLANT_VR_U64 + MODEL_NU64)
/* Derivative of state k: value reference PLANT_VR_DERIVATIVE + k. */
#define PLANT_VR_DERIVATIVE 100000u
/* Event indicator k (MODEL_NZ > 0): value reference PLANT_VR_EVENT_INDICATOR + k, read-only;
 * FMI 3.0 names each indicator by a variable (<EventIndicator valueReference=.../>). */
#define PLANT_VR_EVENT_INDICATOR 200000u
/* Strings live inside the state (pointer-free): at most this many bytes with the NUL. */
#define PLANT_STRING_SIZE 256

#define PLANT_DIM(n) ((n) > 0 ? (n) : 1)

#ifdef MODEL_ARRAY_LENGTH
#define PLANT_ARRAY_LENGTH(vr) ((size_t)(MODEL_ARRAY_LENGTH(vr)))
#else
#define PLANT_ARRAY_LENGTH(vr) ((size_t)1)
#endif

#define PLANT_STATE_MAGIC 0x636f73696d535431ULL /* "cosimST1" */

typedef struct {
    uint64_t magic;     /* PLANT_STATE_MAGIC, checked on deserialize */
    uint64_t size;      /* sizeof(PlantState), checked on deserialize */
    int64_t j;          /* index of the current internal substep since start */
    double frac;        /* fraction in [0, 1) of substep j already integrated */
    double t0;          /* start time, s */
    double x[MODEL_NX]; /* continuous state vector */
    double r[MODEL_NR]; /* Real / Float64 variables, indexed by value reference */
    int32_t i[MODEL_NI > 0 ? MODEL_NI : 1]; /* Integer / Int32 variables, index vr - MODEL_NR */
    /* The other types, index vr - PLANT_VR_<type>; after r and i so that the
     * layout of a Real/Integer-only plant starts as it always did. */
    int32_t b[PLANT_DIM(MODEL_NB)];                       /* Boolean, 0 or 1 */
    char str[PLANT_DIM(MODEL_NS)][PLANT_STRING_SIZE];     /* String, NUL-terminated */
    float f32[PLANT_DIM(MODEL_NF32)];
    int8_t i8[PLANT_DIM(MODEL_NI8)];
    uint8_t u8[PLANT_DIM(MODEL_NU8)];
    int16_t i16[PLANT_DIM(MODEL_NI16)];
    uint16_t u16[PLANT_DIM(MODEL_NU16)];
    uint32_t u32[PLANT_DIM(MODEL_NU32)];
    int64_t i64[PLANT_DIM(MODEL_NI64)];
    uint64_t u64[PLANT_DIM(MODEL_NU64)];
} PlantState;

/* ---- model interface: implemented by each plant's model.c ---------------- */

/* Set the start values of all variables (called at instantiation and reset). */
void model_defaults(PlantState *s);
/* Set the continuous state x from the parameters (called when leaving
 * initialization mode, after all parameters have been set). */
void model_initialize(PlantState *s);
/* Drift: dxdt = f(t, x, inputs, parameters). */
void model_derivatives(const PlantState *s, double t, const double *x, double *dxdt);
/* Diagonal diffusion: state k receives g[k] dW_k with independent Wiener
 * processes W_k.  Return 0 when every g[k] is zero (the plant is deterministic
 * and RK4 is used), non-zero otherwise (Euler-Maruyama). */
int model_diffusion(const PlantState *s, double t, const double *x, double *g);
/* Compute the output variables in s->r from s->x and the inputs. */
void model_outputs(PlantState *s);
/* Only with MODEL_NZ > 0.  Event indicators z[0..MODEL_NZ-1] at (t, x): an
 * event is a crossing of zero (from > 0 to <= 0 or from < 0 to >= 0). */
void model_event_indicators(const PlantState *s, double t, const double *x, double *z);
/* Only with MODEL_NZ > 0.  Called at every event instant t (a located crossing
 * in CS; any event the importer signals in ME, also time and step events): it
 * checks its own conditions, updates discrete variables and may reset s->x. */
void model_event(PlantState *s, double t);

/* ---- runtime ------------------------------------------------------------- */

/* State header, start values (model_defaults), time 0: what instantiation and reset do. */
void plant_defaults(PlantState *s);

/* Current time in s. */
double plant_time(const PlantState *s);

/* Reset the time index to the start time t0 (s). */
void plant_start(PlantState *s, double t0);

/* Advance by a communication step h (s) starting at tc (s).  Returns 0 on
 * success; otherwise writes a message into msg and returns non-zero. */
int plant_do_step(PlantState *s, double tc, double h, char *msg, size_t msg_size);

/* Two independent standard normals keyed on (seed, substep j, stream). */
void plant_normal_pair(uint64_t seed, uint64_t j, uint32_t stream, double *n1, double *n2);

/* Non-zero when the plant asks to stop at time t (MODEL_STOP_TIME reached). */
int plant_stop_requested(const PlantState *s, double t);

/* Value-reference helpers shared by the FMI wrappers.  Return 0 on success.
 * plant_get_real also serves the derivatives (PLANT_VR_DERIVATIVE + k) and the event
 * indicators (PLANT_VR_EVENT_INDICATOR + k). */
int plant_get_real(const PlantState *s, uint32_t vr, double *value);
int plant_set_real(PlantState *s, uint32_t vr, double value);
int plant_get_int(const PlantState *s, uint32_t vr, int32_t *value);
int plant_set_int(PlantState *s, uint32_t vr, int32_t value);
int plant_get_bool(const PlantState *s, uint32_t vr, int *value);
int plant_set_bool(PlantState *s, uint32_t vr, int value);
/* The returned string lives in the state (valid until the next set or state change). */
int plant_get_string(const PlantState *s, uint32_t vr, const char **value);
/* Returns 2 when the string does not fit in PLANT_STRING_SIZE. */
int plant_set_string(PlantState *s, uint32_t vr, const char *value);

/* FMI 3.0 types: typed getters/setters, one pair per storage array. */
#define PLANT_TYPED_DECL(name, ctype)                                        \
    int plant_get_##name(const PlantState *s, uint32_t vr, ctype *value);   \
    int plant_set_##name(PlantState *s, uint32_t vr, ctype value);
PLANT_TYPED_DECL(f32, float)
PLANT_TYPED_DECL(i8, int8_t)
PLANT_TYPED_DECL(u8, uint8_t)
PLANT_TYPED_DECL(i16, int16_t)
PLANT_TYPED_DECL(u16, uint16_t)
PLANT_TYPED_DECL(u32, uint32_t)
PLANT_TYPED_DECL(i64, int64_t)
PLANT_TYPED_DECL(u64, uint64_t)

#endif
