/* fmi2_instance.h -- the FMI 2.0 instance shared by the Co-Simulation
 * (fmi2_plant.c) and Model Exchange (fmi2_model_exchange.c) wrappers. */
#ifndef COSIM_FMI2_INSTANCE_H
#define COSIM_FMI2_INSTANCE_H

#include <stdarg.h>
#include <stdio.h>

#include "fmi2Functions.h"
#include "plant.h"

/* MODE_EVENT / MODE_CONTINUOUS are Model Exchange's, MODE_STEP is Co-Simulation's. */
typedef enum { MODE_INSTANTIATED, MODE_INIT, MODE_STEP, MODE_EVENT, MODE_CONTINUOUS, MODE_TERMINATED, MODE_ERROR } Mode;

typedef struct {
    PlantState s;
    fmi2CallbackFunctions cb;
    char name[256];
    int logging_on;
    Mode mode;
    fmi2Type type;
    int outputs_stale; /* ME: states, time or inputs changed since model_outputs ran */
    int terminated;    /* CS: the plant asked to stop (fmi2GetBooleanStatus(fmi2Terminated)) */
} Instance;

static void log_msg(Instance *inst, fmi2Status status, const char *category, const char *fmt, ...)
{
    char buf[512];
    va_list ap;
    if (!inst || !inst->cb.logger) return;
    if (status == fmi2OK && !inst->logging_on) return;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    inst->cb.logger(inst->cb.componentEnvironment, inst->name, status, category, "%s", buf);
}

static fmi2Status fail(Instance *inst, const char *fn, const char *what)
{
    log_msg(inst, fmi2Error, "logStatusError", "%s: %s", fn, what);
    return fmi2Error;
}

#endif
