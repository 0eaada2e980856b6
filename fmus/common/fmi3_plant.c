/* fmi3_plant.c -- FMI 3.0 Co-Simulation API around the plant runtime.
 * Needs fmu_identity.h (MODEL_TOKEN), written by the cosim builder.
 * Only Co-Simulation without event mode is supported; every other FMI 3.0
 * function exists (loaders require them) and returns fmi3Error. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "fmu_identity.h"
#include "plant.h"

typedef enum { MODE_INSTANTIATED, MODE_INIT, MODE_STEP, MODE_TERMINATED } Mode;

typedef struct {
    PlantState s;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback logger;
    char name[256];
    int logging_on;
    Mode mode;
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

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[])
{
    (void)nCategories;
    (void)categories;
    ((Instance *)instance)->logging_on = loggingOn;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible;
    (void)loggingOn; (void)instanceEnvironment; (void)logMessage;
    return NULL;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible,
                                         fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
                                         fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate)
{
    Instance *inst;
    (void)resourcePath; (void)visible; (void)earlyReturnAllowed;
    (void)requiredIntermediateVariables; (void)nRequiredIntermediateVariables; (void)intermediateUpdate;
    if (!instantiationToken || strcmp(instantiationToken, MODEL_TOKEN) != 0 || eventModeUsed) {
        if (logMessage)
            logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                       "fmi3InstantiateCoSimulation: wrong instantiationToken or event mode requested");
        return NULL;
    }
    inst = (Instance *)calloc(1, sizeof(Instance));
    if (!inst) return NULL;
    inst->env = instanceEnvironment;
    inst->logger = logMessage;
    snprintf(inst->name, sizeof inst->name, "%s", instanceName ? instanceName : "");
    inst->logging_on = loggingOn;
    inst->s.magic = PLANT_STATE_MAGIC;
    inst->s.size = sizeof(PlantState);
    model_defaults(&inst->s);
    plant_start(&inst->s, 0.0);
    inst->mode = MODE_INSTANTIATED;
    return inst;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible,
                                               fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    (void)instanceEnvironment; (void)logMessage; (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance) { free(instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    Instance *inst = (Instance *)instance;
    (void)toleranceDefined; (void)tolerance; (void)stopTimeDefined; (void)stopTime;
    if (inst->mode != MODE_INSTANTIATED) return fail(inst, "fmi3EnterInitializationMode", "illegal call sequence");
    plant_start(&inst->s, startTime);
    inst->mode = MODE_INIT;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    Instance *inst = (Instance *)instance;
    if (inst->mode != MODE_INIT) return fail(inst, "fmi3ExitInitializationMode", "illegal call sequence");
    if (!(MODEL_DT(&inst->s) > 0.0)) return fail(inst, "fmi3ExitInitializationMode", "dt must be > 0");
    plant_start(&inst->s, inst->s.t0);
    model_initialize(&inst->s);
    model_outputs(&inst->s);
    inst->mode = MODE_STEP;
    return fmi3OK;
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) { UNSUPPORTED(fmi3EnterEventMode); }

fmi3Status fmi3Terminate(fmi3Instance instance)
{
    ((Instance *)instance)->mode = MODE_TERMINATED;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance)
{
    Instance *inst = (Instance *)instance;
    model_defaults(&inst->s);
    plant_start(&inst->s, 0.0);
    inst->mode = MODE_INSTANTIATED;
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues)
{
    Instance *inst = (Instance *)instance;
    size_t n;
    if (nValues != nValueReferences) return fail(inst, "fmi3GetFloat64", "nValues != nValueReferences");
    for (n = 0; n < nValueReferences; n++)
        if (plant_get_real(&inst->s, valueReferences[n], &values[n])) return fail(inst, "fmi3GetFloat64", "unknown value reference");
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[], size_t nValues)
{
    Instance *inst = (Instance *)instance;
    size_t n;
    if (nValues != nValueReferences) return fail(inst, "fmi3SetFloat64", "nValues != nValueReferences");
    for (n = 0; n < nValueReferences; n++)
        if (plant_set_real(&inst->s, valueReferences[n], values[n])) return fail(inst, "fmi3SetFloat64", "unknown value reference");
    return fmi3OK;
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Int32 values[], size_t nValues)
{
    Instance *inst = (Instance *)instance;
    size_t n;
    if (nValues != nValueReferences) return fail(inst, "fmi3GetInt32", "nValues != nValueReferences");
    for (n = 0; n < nValueReferences; n++)
        if (plant_get_int(&inst->s, valueReferences[n], &values[n])) return fail(inst, "fmi3GetInt32", "unknown value reference");
    return fmi3OK;
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Int32 values[], size_t nValues)
{
    Instance *inst = (Instance *)instance;
    size_t n;
    if (nValues != nValueReferences) return fail(inst, "fmi3SetInt32", "nValues != nValueReferences");
    for (n = 0; n < nValueReferences; n++)
        if (plant_set_int(&inst->s, valueReferences[n], values[n])) return fail(inst, "fmi3SetInt32", "unknown value reference");
    return fmi3OK;
}

/* Types this plant family has no variables of: zero references is OK. */
#define NO_VARS_GET(T)                                                                            \
    fmi3Status fmi3Get##T(fmi3Instance instance, const fmi3ValueReference valueReferences[],     \
                          size_t nValueReferences, fmi3##T values[], size_t nValues)             \
    {                                                                                             \
        (void)valueReferences; (void)values; (void)nValues;                                      \
        return nValueReferences ? fail((Instance *)instance, "fmi3Get" #T, "no such variables") : fmi3OK; \
    }
#define NO_VARS_SET(T)                                                                            \
    fmi3Status fmi3Set##T(fmi3Instance instance, const fmi3ValueReference valueReferences[],     \
                          size_t nValueReferences, const fmi3##T values[], size_t nValues)       \
    {                                                                                             \
        (void)valueReferences; (void)values; (void)nValues;                                      \
        return nValueReferences ? fail((Instance *)instance, "fmi3Set" #T, "no such variables") : fmi3OK; \
    }
NO_VARS_GET(Float32) NO_VARS_SET(Float32)
NO_VARS_GET(Int8) NO_VARS_SET(Int8)
NO_VARS_GET(UInt8) NO_VARS_SET(UInt8)
NO_VARS_GET(Int16) NO_VARS_SET(Int16)
NO_VARS_GET(UInt16) NO_VARS_SET(UInt16)
NO_VARS_GET(UInt32) NO_VARS_SET(UInt32)
NO_VARS_GET(Int64) NO_VARS_SET(Int64)
NO_VARS_GET(UInt64) NO_VARS_SET(UInt64)
NO_VARS_GET(Boolean) NO_VARS_SET(Boolean)
NO_VARS_GET(String) NO_VARS_SET(String)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, size_t valueSizes[], fmi3Binary values[], size_t nValues)
{
    (void)valueReferences; (void)valueSizes; (void)values; (void)nValues;
    return nValueReferences ? fail((Instance *)instance, "fmi3GetBinary", "no such variables") : fmi3OK;
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, const size_t valueSizes[], const fmi3Binary values[],
                         size_t nValues)
{
    (void)valueReferences; (void)valueSizes; (void)values; (void)nValues;
    return nValueReferences ? fail((Instance *)instance, "fmi3SetBinary", "no such variables") : fmi3OK;
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Clock values[])
{
    (void)valueReferences; (void)nValueReferences; (void)values;
    UNSUPPORTED(fmi3GetClock);
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Clock values[])
{
    (void)valueReferences; (void)nValueReferences; (void)values;
    UNSUPPORTED(fmi3SetClock);
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference,
                                               size_t *nDependencies)
{
    (void)valueReference; (void)nDependencies;
    UNSUPPORTED(fmi3GetNumberOfVariableDependencies);
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[], size_t nDependencies)
{
    (void)dependent; (void)elementIndicesOfDependent; (void)independents;
    (void)elementIndicesOfIndependents; (void)dependencyKinds; (void)nDependencies;
    UNSUPPORTED(fmi3GetVariableDependencies);
}

/* FMU state: a heap copy of PlantState; an existing state is overwritten. */
fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    Instance *inst = (Instance *)instance;
    if (*FMUState == NULL) {
        *FMUState = malloc(sizeof(PlantState));
        if (*FMUState == NULL) return fail(inst, "fmi3GetFMUState", "out of memory");
    }
    memcpy(*FMUState, &inst->s, sizeof(PlantState));
    return fmi3OK;
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState)
{
    Instance *inst = (Instance *)instance;
    if (!FMUState) return fail(inst, "fmi3SetFMUState", "NULL state");
    memcpy(&inst->s, FMUState, sizeof(PlantState));
    return fmi3OK;
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    (void)instance;
    if (FMUState) {
        free(*FMUState);
        *FMUState = NULL;
    }
    return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size)
{
    (void)instance; (void)FMUState;
    *size = sizeof(PlantState);
    return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[],
                                 size_t size)
{
    if (size < sizeof(PlantState)) return fail((Instance *)instance, "fmi3SerializeFMUState", "buffer too small");
    memcpy(serializedState, FMUState, sizeof(PlantState));
    return fmi3OK;
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState)
{
    Instance *inst = (Instance *)instance;
    PlantState probe;
    if (size != sizeof(PlantState)) return fail(inst, "fmi3DeserializeFMUState", "wrong size");
    memcpy(&probe, serializedState, sizeof(PlantState));
    if (probe.magic != PLANT_STATE_MAGIC || probe.size != sizeof(PlantState))
        return fail(inst, "fmi3DeserializeFMUState", "not a state of this FMU");
    if (*FMUState == NULL) {
        *FMUState = malloc(sizeof(PlantState));
        if (*FMUState == NULL) return fail(inst, "fmi3DeserializeFMUState", "out of memory");
    }
    memcpy(*FMUState, &probe, sizeof(PlantState));
    return fmi3OK;
}

#define DERIVATIVE_ARGS                                                                            \
    fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,                 \
        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[], size_t nSeed, \
        fmi3Float64 sensitivity[], size_t nSensitivity
#define DERIVATIVE_UNUSED (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; \
    (void)seed; (void)nSeed; (void)sensitivity; (void)nSensitivity
fmi3Status fmi3GetDirectionalDerivative(DERIVATIVE_ARGS) { DERIVATIVE_UNUSED; UNSUPPORTED(fmi3GetDirectionalDerivative); }
fmi3Status fmi3GetAdjointDerivative(DERIVATIVE_ARGS) { DERIVATIVE_UNUSED; UNSUPPORTED(fmi3GetAdjointDerivative); }

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) { UNSUPPORTED(fmi3EnterConfigurationMode); }
fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) { UNSUPPORTED(fmi3ExitConfigurationMode); }

#define CLOCK_ARGS fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences
#define CLOCK_UNUSED (void)valueReferences; (void)nValueReferences
fmi3Status fmi3GetIntervalDecimal(CLOCK_ARGS, fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[])
{ CLOCK_UNUSED; (void)intervals; (void)qualifiers; UNSUPPORTED(fmi3GetIntervalDecimal); }
fmi3Status fmi3GetIntervalFraction(CLOCK_ARGS, fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[])
{ CLOCK_UNUSED; (void)counters; (void)resolutions; (void)qualifiers; UNSUPPORTED(fmi3GetIntervalFraction); }
fmi3Status fmi3GetShiftDecimal(CLOCK_ARGS, fmi3Float64 shifts[])
{ CLOCK_UNUSED; (void)shifts; UNSUPPORTED(fmi3GetShiftDecimal); }
fmi3Status fmi3GetShiftFraction(CLOCK_ARGS, fmi3UInt64 counters[], fmi3UInt64 resolutions[])
{ CLOCK_UNUSED; (void)counters; (void)resolutions; UNSUPPORTED(fmi3GetShiftFraction); }
fmi3Status fmi3SetIntervalDecimal(CLOCK_ARGS, const fmi3Float64 intervals[])
{ CLOCK_UNUSED; (void)intervals; UNSUPPORTED(fmi3SetIntervalDecimal); }
fmi3Status fmi3SetIntervalFraction(CLOCK_ARGS, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
{ CLOCK_UNUSED; (void)counters; (void)resolutions; UNSUPPORTED(fmi3SetIntervalFraction); }
fmi3Status fmi3SetShiftDecimal(CLOCK_ARGS, const fmi3Float64 shifts[])
{ CLOCK_UNUSED; (void)shifts; UNSUPPORTED(fmi3SetShiftDecimal); }
fmi3Status fmi3SetShiftFraction(CLOCK_ARGS, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
{ CLOCK_UNUSED; (void)counters; (void)resolutions; UNSUPPORTED(fmi3SetShiftFraction); }

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) { UNSUPPORTED(fmi3EvaluateDiscreteStates); }

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined, fmi3Float64 *nextEventTime)
{
    (void)discreteStatesNeedUpdate; (void)terminateSimulation; (void)nominalsOfContinuousStatesChanged;
    (void)valuesOfContinuousStatesChanged; (void)nextEventTimeDefined; (void)nextEventTime;
    UNSUPPORTED(fmi3UpdateDiscreteStates);
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) { UNSUPPORTED(fmi3EnterContinuousTimeMode); }

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation)
{
    (void)noSetFMUStatePriorToCurrentPoint; (void)enterEventMode; (void)terminateSimulation;
    UNSUPPORTED(fmi3CompletedIntegratorStep);
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) { (void)time; UNSUPPORTED(fmi3SetTime); }

#define STATES_UNSUPPORTED(fn, T)                                                   \
    fmi3Status fn(fmi3Instance instance, T values[], size_t n)                     \
    { (void)values; (void)n; UNSUPPORTED(fn); }
STATES_UNSUPPORTED(fmi3SetContinuousStates, const fmi3Float64)
STATES_UNSUPPORTED(fmi3GetContinuousStateDerivatives, fmi3Float64)
STATES_UNSUPPORTED(fmi3GetEventIndicators, fmi3Float64)
STATES_UNSUPPORTED(fmi3GetContinuousStates, fmi3Float64)
STATES_UNSUPPORTED(fmi3GetNominalsOfContinuousStates, fmi3Float64)

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators)
{ (void)nEventIndicators; UNSUPPORTED(fmi3GetNumberOfEventIndicators); }
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates)
{ (void)nContinuousStates; UNSUPPORTED(fmi3GetNumberOfContinuousStates); }

fmi3Status fmi3EnterStepMode(fmi3Instance instance) { UNSUPPORTED(fmi3EnterStepMode); }

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[], fmi3Float64 values[],
                                    size_t nValues)
{
    (void)valueReferences; (void)nValueReferences; (void)orders; (void)values; (void)nValues;
    UNSUPPORTED(fmi3GetOutputDerivatives);
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime)
{
    Instance *inst = (Instance *)instance;
    char msg[256];
    (void)noSetFMUStatePriorToCurrentPoint;
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    if (inst->mode != MODE_STEP) return fail(inst, "fmi3DoStep", "not in step mode");
    if (plant_do_step(&inst->s, currentCommunicationPoint, communicationStepSize, msg, sizeof msg)) {
        *lastSuccessfulTime = plant_time(&inst->s);
        return fail(inst, "fmi3DoStep", msg);
    }
    *lastSuccessfulTime = plant_time(&inst->s);
    return fmi3OK;
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime)
{
    (void)clockReference; (void)activationTime;
    UNSUPPORTED(fmi3ActivateModelPartition);
}
