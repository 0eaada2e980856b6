/* plant.h -- the reusable runtime shared by all cosim plants.
 *
 * A plant supplies `model.h` (sizes, value references, macros MODEL_DT and
 * MODEL_SEED) and `model.c` (the equations, see the "model interface" below).
 * The runtime supplies fixed-step integration (RK4 when the plant is
 * deterministic, Euler-Maruyama when it has noise), the integer time index,
 * counter-based noise and the FMU state; fmi2_plant.c / fmi3_plant.c wrap it
 * in the FMI 2.0 / 3.0 Co-Simulation API.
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

/* ---- runtime ------------------------------------------------------------- */

/* Current time in s. */
double plant_time(const PlantState *s);

/* Reset the time index to the start time t0 (s). */
void plant_start(PlantState *s, double t0);

/* Advance by a communication step h (s) starting at tc (s).  Returns 0 on
 * success; otherwise writes a message into msg and returns non-zero. */
int plant_do_step(PlantState *s, double tc, double h, char *msg, size_t msg_size);

/* Two independent standard normals keyed on (seed, substep j, stream). */
void plant_normal_pair(uint64_t seed, uint64_t j, uint32_t stream, double *n1, double *n2);

/* Value-reference helpers shared by the FMI wrappers.  Return 0 on success. */
int plant_get_real(const PlantState *s, uint32_t vr, double *value);
int plant_set_real(PlantState *s, uint32_t vr, double value);
int plant_get_int(const PlantState *s, uint32_t vr, int32_t *value);
int plant_set_int(PlantState *s, uint32_t vr, int32_t value);

#endif
