/* fmi3_plant.c -- FMI 3.0 API around the plant runtime: instantiation,
 * variables of every FMI 3.0 type but Binary and Clock, FMU state, and
 * Co-Simulation without event mode; the Model Exchange functions are in
 * fmi3_model_exchange.c.  Every other FMI 3.0 function exists (loaders
 * require them) and returns fmi3Error.
 * Needs fmu_identity.h (MODEL_TOKEN), written by the cosim builder. */
#include <stdlib.h>
#include <string.h>

#include "fmi3_instance.h"
#include "fmu_identity.h"

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[])
{
    (void)nCategories;
    (void)categories;
    ((Instance *)instance)->logging_on = loggingOn;
    return fmi3OK;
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
    (void)resourcePath; (void)visible; (void)earlyReturnAllowed;
    (void)requiredIntermediateVariables; (void)nRequiredIntermediateVariables; (void)intermediateUpdate;
    return instance_new(instanceName, instantiationToken, MODEL_TOKEN, eventModeUsed,
                        "fmi3InstantiateCoSimulation: wrong instantiationToken or event mode requested",
                        loggingOn, instanceEnvironment, logMessage, 0);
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
    if (inst->model_exchange) {
        /* ME integrates an ODE: a plant whose noise is on cannot be one. */
        double g[MODEL_NX];
        if (model_diffusion(&inst->s, plant_time(&inst->s), inst->s.x, g))
            return fail(inst, "fmi3ExitInitializationMode",
                        "the plant's noise is on (non-zero diffusion); Model Exchange integrates the drift "
                        "only, so run it as Co-Simulation or set the noise to zero");
        inst->mode = MODE_EVENT;
        return fmi3OK;
    }
    inst->mode = MODE_STEP;
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance instance)
{
    ((Instance *)instance)->mode = MODE_TERMINATED;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance)
{
    instance_defaults((Instance *)instance);
    return fmi3OK;
}

/* One getter/setter pair per FMI 3.0 type, over the runtime's typed helpers.
 * A variable with MODEL_ARRAY_LENGTH(vr) > 1 is an array: its elements are the
 * slots vr, vr + 1, ... (row-major), so nValues counts elements, not variables.
 * Getters compute ME outputs first; setters mark them stale. */
static size_t element_count(const fmi3ValueReference vrs[], size_t n_vr)
{
    size_t n, total = 0;
    (void)vrs; /* unused when the plant has no arrays */
    for (n = 0; n < n_vr; n++) total += PLANT_ARRAY_LENGTH(vrs[n]);
    return total;
}

#define TYPED_ACCESS(T, ctype, get, set)                                                          \
    fmi3Status fmi3Get##T(fmi3Instance instance, const fmi3ValueReference valueReferences[],      \
                          size_t nValueReferences, fmi3##T values[], size_t nValues)              \
    {                                                                                              \
        Instance *inst = (Instance *)instance;                                                     \
        size_t n, e, k = 0;                                                                        \
        if (nValues != element_count(valueReferences, nValueReferences))                           \
            return fail(inst, "fmi3Get" #T, "nValues is not the number of elements");              \
        if (inst->model_exchange && inst->outputs_stale) {                                         \
            model_outputs(&inst->s);                                                               \
            inst->outputs_stale = 0;                                                               \
        }                                                                                          \
        for (n = 0; n < nValueReferences; n++)                                                     \
            for (e = 0; e < PLANT_ARRAY_LENGTH(valueReferences[n]); e++) {                          \
                ctype v;                                                                           \
                if (get(&inst->s, valueReferences[n] + (uint32_t)e, &v))                           \
                    return fail(inst, "fmi3Get" #T, "unknown value reference");                    \
                values[k++] = (fmi3##T)v;                                                          \
            }                                                                                      \
        return fmi3OK;                                                                             \
    }                                                                                              \
    fmi3Status fmi3Set##T(fmi3Instance instance, const fmi3ValueReference valueReferences[],      \
                          size_t nValueReferences, const fmi3##T values[], size_t nValues)        \
    {                                                                                              \
        Instance *inst = (Instance *)instance;                                                     \
        size_t n, e, k = 0;                                                                        \
        if (nValues != element_count(valueReferences, nValueReferences))                           \
            return fail(inst, "fmi3Set" #T, "nValues is not the number of elements");              \
        for (n = 0; n < nValueReferences; n++)                                                     \
            for (e = 0; e < PLANT_ARRAY_LENGTH(valueReferences[n]); e++)                           \
                if (set(&inst->s, valueReferences[n] + (uint32_t)e, (ctype)values[k++]))           \
                    return fail(inst, "fmi3Set" #T, "unknown value reference");                    \
        inst->outputs_stale = 1;                                                                   \
        return fmi3OK;                                                                             \
    }
TYPED_ACCESS(Float64, double, plant_get_real, plant_set_real)
TYPED_ACCESS(Float32, float, plant_get_f32, plant_set_f32)
TYPED_ACCESS(Int8, int8_t, plant_get_i8, plant_set_i8)
TYPED_ACCESS(UInt8, uint8_t, plant_get_u8, plant_set_u8)
TYPED_ACCESS(Int16, int16_t, plant_get_i16, plant_set_i16)
TYPED_ACCESS(UInt16, uint16_t, plant_get_u16, plant_set_u16)
TYPED_ACCESS(Int32, int32_t, plant_get_int, plant_set_int)
TYPED_ACCESS(UInt32, uint32_t, plant_get_u32, plant_set_u32)
TYPED_ACCESS(Int64, int64_t, plant_get_i64, plant_set_i64)
TYPED_ACCESS(UInt64, uint64_t, plant_get_u64, plant_set_u64)
TYPED_ACCESS(Boolean, int, plant_get_bool, plant_set_bool)

fmi3Status fmi3GetString(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, fmi3String values[], size_t nValues)
{
    Instance *inst = (Instance *)instance;
    size_t n;
    if (nValues != nValueReferences) return fail(inst, "fmi3GetString", "nValues != nValueReferences");
    for (n = 0; n < nValueReferences; n++)
        if (plant_get_string(&inst->s, valueReferences[n], &values[n])) return fail(inst, "fmi3GetString", "unknown value reference");
    return fmi3OK;
}

fmi3Status fmi3SetString(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, const fmi3String values[], size_t nValues)
{
    Instance *inst = (Instance *)instance;
    size_t n;
    if (nValues != nValueReferences) return fail(inst, "fmi3SetString", "nValues != nValueReferences");
    for (n = 0; n < nValueReferences; n++) {
        int rc = plant_set_string(&inst->s, valueReferences[n], values[n]);
        if (rc == 2) return fail(inst, "fmi3SetString", "string longer than 255 bytes");
        if (rc) return fail(inst, "fmi3SetString", "unknown value reference");
    }
    return fmi3OK;
}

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
    inst->outputs_stale = 1;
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
    /* The step is complete; terminateSimulation is how FMI 3.0 lets the FMU ask to end. */
    *terminateSimulation = plant_stop_requested(&inst->s, plant_time(&inst->s)) ? fmi3True : fmi3False;
    return fmi3OK;
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime)
{
    (void)clockReference; (void)activationTime;
    UNSUPPORTED(fmi3ActivateModelPartition);
}
