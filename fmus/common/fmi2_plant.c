/* fmi2_plant.c -- FMI 2.0 API around the plant runtime: instantiation, variables
 * of every FMI 2.0 type, FMU state, and Co-Simulation; the Model Exchange
 * functions are in fmi2_model_exchange.c.
 * Needs fmu_identity.h (MODEL_GUID), written by the cosim builder. */
#include <stdlib.h>
#include <string.h>

#include "fmi2_instance.h"
#include "fmu_identity.h"

/* ME: outputs are computed when read, after states, time or inputs changed. */
static void refresh_outputs(Instance *inst)
{
    if (inst->type == fmi2ModelExchange && inst->outputs_stale) {
        model_outputs(&inst->s);
        inst->outputs_stale = 0;
    }
}

/* Start values, time 0, state header: what fmi2Instantiate and fmi2Reset share. */
static void instance_defaults(Instance *inst)
{
    plant_defaults(&inst->s);
    inst->mode = MODE_INSTANTIATED;
    inst->terminated = 0;
    inst->outputs_stale = 0;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    (void)nCategories;
    (void)categories;
    ((Instance *)c)->logging_on = loggingOn;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn)
{
    Instance *inst;
    (void)fmuResourceLocation;
    (void)visible;
    if (!functions || (fmuType != fmi2CoSimulation && fmuType != fmi2ModelExchange) || !fmuGUID || strcmp(fmuGUID, MODEL_GUID) != 0) {
        if (functions && functions->logger)
            functions->logger(functions->componentEnvironment, instanceName, fmi2Error,
                              "logStatusError", "fmi2Instantiate: wrong FMU type or GUID");
        return NULL;
    }
    inst = (Instance *)calloc(1, sizeof(Instance));
    if (!inst) return NULL;
    inst->cb = *functions;
    snprintf(inst->name, sizeof inst->name, "%s", instanceName ? instanceName : "");
    inst->logging_on = loggingOn;
    instance_defaults(inst);
    inst->type = fmuType;
    return inst;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    Instance *inst = (Instance *)c;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (inst->mode != MODE_INSTANTIATED) return fail(inst, "fmi2SetupExperiment", "illegal call sequence");
    plant_start(&inst->s, startTime);
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    Instance *inst = (Instance *)c;
    if (inst->mode != MODE_INSTANTIATED) return fail(inst, "fmi2EnterInitializationMode", "illegal call sequence");
    inst->mode = MODE_INIT;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    Instance *inst = (Instance *)c;
    if (inst->mode != MODE_INIT) return fail(inst, "fmi2ExitInitializationMode", "illegal call sequence");
    if (!(MODEL_DT(&inst->s) > 0.0)) return fail(inst, "fmi2ExitInitializationMode", "dt must be > 0");
    plant_start(&inst->s, inst->s.t0);
    model_initialize(&inst->s);
    model_outputs(&inst->s);
    if (inst->type == fmi2ModelExchange) {
        /* ME integrates an ODE: a plant whose noise is on cannot be one. */
        double g[MODEL_NX];
        if (model_diffusion(&inst->s, plant_time(&inst->s), inst->s.x, g))
            return fail(inst, "fmi2ExitInitializationMode",
                        "the plant's noise is on (non-zero diffusion); Model Exchange integrates the drift "
                        "only, so run it as Co-Simulation or set the noise to zero");
        inst->outputs_stale = 0;
        inst->mode = MODE_EVENT;
        return fmi2OK;
    }
    inst->mode = MODE_STEP;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    ((Instance *)c)->mode = MODE_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    instance_defaults((Instance *)c);
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    Instance *inst = (Instance *)c;
    size_t n;
    refresh_outputs(inst);
    for (n = 0; n < nvr; n++)
        if (plant_get_real(&inst->s, vr[n], &value[n])) return fail(inst, "fmi2GetReal", "unknown value reference");
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    Instance *inst = (Instance *)c;
    size_t n;
    for (n = 0; n < nvr; n++)
        if (plant_set_real(&inst->s, vr[n], value[n])) return fail(inst, "fmi2SetReal", "unknown value reference");
    inst->outputs_stale = 1;
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{
    Instance *inst = (Instance *)c;
    size_t n;
    refresh_outputs(inst);
    for (n = 0; n < nvr; n++) {
        int32_t v;
        if (plant_get_int(&inst->s, vr[n], &v)) return fail(inst, "fmi2GetInteger", "unknown value reference");
        value[n] = v;
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{
    Instance *inst = (Instance *)c;
    size_t n;
    for (n = 0; n < nvr; n++)
        if (plant_set_int(&inst->s, vr[n], (int32_t)value[n])) return fail(inst, "fmi2SetInteger", "unknown value reference");
    inst->outputs_stale = 1;
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{
    Instance *inst = (Instance *)c;
    size_t n;
    refresh_outputs(inst);
    for (n = 0; n < nvr; n++) {
        int v;
        if (plant_get_bool(&inst->s, vr[n], &v)) return fail(inst, "fmi2GetBoolean", "unknown value reference");
        value[n] = v ? fmi2True : fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{
    Instance *inst = (Instance *)c;
    size_t n;
    for (n = 0; n < nvr; n++)
        if (plant_set_bool(&inst->s, vr[n], value[n] != fmi2False)) return fail(inst, "fmi2SetBoolean", "unknown value reference");
    inst->outputs_stale = 1;
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{
    Instance *inst = (Instance *)c;
    size_t n;
    refresh_outputs(inst);
    for (n = 0; n < nvr; n++)
        if (plant_get_string(&inst->s, vr[n], &value[n])) return fail(inst, "fmi2GetString", "unknown value reference");
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    Instance *inst = (Instance *)c;
    size_t n;
    for (n = 0; n < nvr; n++) {
        int rc = plant_set_string(&inst->s, vr[n], value[n]);
        if (rc == 2) return fail(inst, "fmi2SetString", "string longer than 255 bytes");
        if (rc) return fail(inst, "fmi2SetString", "unknown value reference");
    }
    inst->outputs_stale = 1;
    return fmi2OK;
}

/* FMU state: a heap copy of PlantState; an existing state is overwritten. */
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    Instance *inst = (Instance *)c;
    if (*FMUstate == NULL) {
        *FMUstate = malloc(sizeof(PlantState));
        if (*FMUstate == NULL) return fail(inst, "fmi2GetFMUstate", "out of memory");
    }
    memcpy(*FMUstate, &inst->s, sizeof(PlantState));
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    Instance *inst = (Instance *)c;
    if (!FMUstate) return fail(inst, "fmi2SetFMUstate", "NULL state");
    memcpy(&inst->s, FMUstate, sizeof(PlantState));
    inst->outputs_stale = 1;
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    (void)c;
    if (FMUstate) {
        free(*FMUstate);
        *FMUstate = NULL;
    }
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    (void)c;
    (void)FMUstate;
    *size = sizeof(PlantState);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size)
{
    Instance *inst = (Instance *)c;
    if (size < sizeof(PlantState)) return fail(inst, "fmi2SerializeFMUstate", "buffer too small");
    memcpy(serializedState, FMUstate, sizeof(PlantState));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate)
{
    Instance *inst = (Instance *)c;
    PlantState probe;
    if (size != sizeof(PlantState)) return fail(inst, "fmi2DeSerializeFMUstate", "wrong size");
    memcpy(&probe, serializedState, sizeof(PlantState));
    if (probe.magic != PLANT_STATE_MAGIC || probe.size != sizeof(PlantState))
        return fail(inst, "fmi2DeSerializeFMUstate", "not a state of this FMU");
    if (*FMUstate == NULL) {
        *FMUstate = malloc(sizeof(PlantState));
        if (*FMUstate == NULL) return fail(inst, "fmi2DeSerializeFMUstate", "out of memory");
    }
    memcpy(*FMUstate, &probe, sizeof(PlantState));
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    return fail((Instance *)c, "fmi2GetDirectionalDerivative", "not supported");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    return fail((Instance *)c, "fmi2SetRealInputDerivatives", "not supported");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    return fail((Instance *)c, "fmi2GetRealOutputDerivatives", "not supported");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    Instance *inst = (Instance *)c;
    char msg[256];
    (void)noSetFMUStatePriorToCurrentPoint;
    if (inst->mode != MODE_STEP) return fail(inst, "fmi2DoStep", "not in step mode");
    if (inst->terminated) return fail(inst, "fmi2DoStep", "the plant has asked to stop; call fmi2Terminate");
    if (plant_do_step(&inst->s, currentCommunicationPoint, communicationStepSize, msg, sizeof msg))
        return fail(inst, "fmi2DoStep", msg);
    if (plant_stop_requested(&inst->s, plant_time(&inst->s))) {
        /* The step is complete (fmi2LastSuccessfulTime is its end); Discard with
         * fmi2Terminated is how FMI 2.0 lets a slave ask to end the simulation. */
        inst->terminated = 1;
        log_msg(inst, fmi2Discard, "logStatusDiscard", "fmi2DoStep: stop time reached at t=%.17g s; asking to terminate",
                plant_time(&inst->s));
        return fmi2Discard;
    }
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) { return fail((Instance *)c, "fmi2CancelStep", "no asynchronous steps"); }

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    (void)s; (void)value;
    return fail((Instance *)c, "fmi2GetStatus", "not supported");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    Instance *inst = (Instance *)c;
    if (s != fmi2LastSuccessfulTime) return fail(inst, "fmi2GetRealStatus", "not supported");
    *value = plant_time(&inst->s);
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    (void)s; (void)value;
    return fail((Instance *)c, "fmi2GetIntegerStatus", "not supported");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    Instance *inst = (Instance *)c;
    if (s != fmi2Terminated) return fail(inst, "fmi2GetBooleanStatus", "not supported");
    *value = inst->terminated ? fmi2True : fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    (void)s; (void)value;
    return fail((Instance *)c, "fmi2GetStringStatus", "not supported");
}
