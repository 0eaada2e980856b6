/* fmi3_instance.h -- the FMI 3.0 instance shared by the Co-Simulation
 * (fmi3_plant.c) and Model Exchange (fmi3_model_exchange.c) wrappers. */
#ifndef COSIM_FMI3_INSTANCE_H
#define COSIM_FMI3_INSTANCE_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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
    plant_defaults(&inst->s);
    inst->mode = MODE_INSTANTIATED;
    inst->outputs_stale = 0;
}

/* What fmi3InstantiateCoSimulation and fmi3InstantiateModelExchange share: check the
 * token (and `refuse`, a further reason of the caller), allocate, take the name and
 * the logger, set the defaults. On refusal `why` is logged and NULL returned. */
static Instance *instance_new(fmi3String instanceName, fmi3String instantiationToken, const char *expected,
                              int refuse, const char *why, fmi3Boolean loggingOn,
                              fmi3InstanceEnvironment instanceEnvironment, fmi3LogMessageCallback logMessage,
                              int model_exchange)
{
    Instance *inst;
    if (!instantiationToken || strcmp(instantiationToken, expected) != 0 || refuse) {
        if (logMessage) logMessage(instanceEnvironment, fmi3Error, "logStatusError", why);
        return NULL;
    }
    inst = (Instance *)calloc(1, sizeof(Instance));
    if (!inst) return NULL;
    inst->env = instanceEnvironment;
    inst->logger = logMessage;
    snprintf(inst->name, sizeof inst->name, "%s", instanceName ? instanceName : "");
    inst->logging_on = loggingOn;
    inst->model_exchange = model_exchange;
    instance_defaults(inst);
    return inst;
}

#endif
