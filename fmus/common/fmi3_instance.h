/* fmi3_instance.h -- the FMI 3.0 instance shared by the Co-Simulation
 * (fmi3_plant.c) and Model Exchange (fmi3_model_exchange.c) wrappers. */
#ifndef COSIM_FMI3_INSTANCE_H
#define COSIM_FMI3_INSTANCE_H

#include <stdio.h>

#include "fmi3Functions.h"
#include "plant.h"

/* MODE_EVENT / MODE_CONTINUOUS are Model Exchange's, MODE_STEP is Co-Simulation's. */
typedef enum { MODE_INSTANTIATED, MODE_INIT, MODE_STEP, MODE_EVENT, MODE_CONTINUOUS, MODE_TERMINATED } Mode;

typedef struct {
    PlantState s;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback logger;
    char name[256];
    int logging_on;
    Mode mode;
    int model_exchange; /* instantiated with fmi3InstantiateModelExchange */
    int outputs_stale;  /* ME: states, time or inputs changed since model_outputs ran */
} Instance;

static fmi3Status fail(Instance *inst, const char *fn, const char *what)
{
    char buf[512];
    if (inst && inst->logger) {
        snprintf(buf, sizeof buf, "%s: %s", fn, what);
        inst->logger(inst->env, fmi3Error, "logStatusError", buf);
    }
    return fmi3Error;
}

#define UNSUPPORTED(fn) return fail((Instance *)instance, #fn, "not supported")

/* Start values, time 0, state header: what instantiation and reset share. */
static void instance_defaults(Instance *inst)
{
    inst->s.magic = PLANT_STATE_MAGIC;
    inst->s.size = sizeof(PlantState);
    model_defaults(&inst->s);
    plant_start(&inst->s, 0.0);
    inst->mode = MODE_INSTANTIATED;
    inst->outputs_stale = 0;
}

#endif
