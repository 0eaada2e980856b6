/* fmi3_model_exchange.c -- FMI 3.0 Model Exchange API around the plant runtime.
 *
 * Same contract as fmi2_model_exchange.c: the importer owns time and
 * integration; time is held as the runtime's start time with no substep taken
 * (t0 = t, j = 0, frac = 0); model_event runs in fmi3UpdateDiscreteStates; a
 * plant whose noise is on is refused; MODEL_STOP_TIME is a time event at which
 * the plant asks to terminate. */
#include <stdlib.h>
#include <string.h>

#include "fmi3_instance.h"
#include "fmu_identity.h"

#ifdef MODEL_XML_DERIVATIVES /* written by the builder when ModelExchange is declared */
#if MODEL_XML_DERIVATIVES != MODEL_NX
#error "modelDescription.xml declares a number of state derivatives other than MODEL_NX"
#endif
#if MODEL_XML_EVENT_INDICATORS != MODEL_NZ
#error "modelDescription.xml lists a number of EventIndicator elements other than MODEL_NZ"
#endif
#endif

#define NEED_ME(fn)                                                                     \
    do {                                                                                \
        if (!inst->model_exchange) return fail(inst, fn, "not a Model Exchange instance"); \
    } while (0)

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    (void)resourcePath;
    (void)visible;
    return instance_new(instanceName, instantiationToken, MODEL_TOKEN, 0,
                        "fmi3InstantiateModelExchange: wrong instantiationToken",
                        loggingOn, instanceEnvironment, logMessage, 1);
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance)
{
    Instance *inst = (Instance *)instance;
    NEED_ME("fmi3EnterEventMode");
    if (inst->mode != MODE_CONTINUOUS && inst->mode != MODE_EVENT)
        return fail(inst, "fmi3EnterEventMode", "illegal call sequence");
    inst->mode = MODE_EVENT;
    return fmi3OK;
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined, fmi3Float64 *nextEventTime)
{
    Instance *inst = (Instance *)instance;
    PlantState *s = &inst->s;
    const double t = plant_time(s);
    double x_before[MODEL_NX], g[MODEL_NX];
    NEED_ME("fmi3UpdateDiscreteStates");
    if (inst->mode != MODE_EVENT) return fail(inst, "fmi3UpdateDiscreteStates", "illegal call sequence");
    if (model_diffusion(s, t, s->x, g))
        return fail(inst, "fmi3UpdateDiscreteStates", "the plant's noise was turned on; Model Exchange integrates ODEs only");
    memcpy(x_before, s->x, sizeof x_before);
#if MODEL_NZ > 0
    model_event(s, t);
#endif
    inst->outputs_stale = 1;
    *discreteStatesNeedUpdate = fmi3False; /* model_event settles in one call */
    *terminateSimulation = plant_stop_requested(s, t) ? fmi3True : fmi3False;
    *nominalsOfContinuousStatesChanged = fmi3False;
    *valuesOfContinuousStatesChanged = memcmp(x_before, s->x, sizeof x_before) ? fmi3True : fmi3False;
    *nextEventTimeDefined = fmi3False;
    *nextEventTime = 0.0;
#ifdef MODEL_STOP_TIME
    if (!*terminateSimulation) {
        *nextEventTimeDefined = fmi3True;
        *nextEventTime = MODEL_STOP_TIME(s);
    }
#endif
    return fmi3OK;
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance)
{
    Instance *inst = (Instance *)instance;
    NEED_ME("fmi3EnterContinuousTimeMode");
    if (inst->mode != MODE_EVENT) return fail(inst, "fmi3EnterContinuousTimeMode", "illegal call sequence");
    inst->mode = MODE_CONTINUOUS;
    return fmi3OK;
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation)
{
    Instance *inst = (Instance *)instance;
    (void)noSetFMUStatePriorToCurrentPoint;
    NEED_ME("fmi3CompletedIntegratorStep");
    *enterEventMode = fmi3False; /* no step events: state and time events say everything */
    *terminateSimulation = fmi3False;
    return fmi3OK;
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time)
{
    Instance *inst = (Instance *)instance;
    NEED_ME("fmi3SetTime");
    inst->s.t0 = time;
    inst->s.j = 0;
    inst->s.frac = 0.0;
    inst->outputs_stale = 1;
    return fmi3OK;
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates)
{
    Instance *inst = (Instance *)instance;
    NEED_ME("fmi3SetContinuousStates");
    if (nContinuousStates != MODEL_NX) return fail(inst, "fmi3SetContinuousStates", "wrong number of states");
    memcpy(inst->s.x, continuousStates, sizeof inst->s.x);
    inst->outputs_stale = 1;
    return fmi3OK;
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates)
{
    Instance *inst = (Instance *)instance;
    NEED_ME("fmi3GetContinuousStateDerivatives");
    if (nContinuousStates != MODEL_NX) return fail(inst, "fmi3GetContinuousStateDerivatives", "wrong number of states");
    model_derivatives(&inst->s, plant_time(&inst->s), inst->s.x, derivatives);
    return fmi3OK;
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[], size_t nEventIndicators)
{
    Instance *inst = (Instance *)instance;
    NEED_ME("fmi3GetEventIndicators");
    if (nEventIndicators != MODEL_NZ) return fail(inst, "fmi3GetEventIndicators", "wrong number of event indicators");
#if MODEL_NZ > 0
    model_event_indicators(&inst->s, plant_time(&inst->s), inst->s.x, eventIndicators);
#else
    (void)eventIndicators;
#endif
    return fmi3OK;
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[], size_t nContinuousStates)
{
    Instance *inst = (Instance *)instance;
    NEED_ME("fmi3GetContinuousStates");
    if (nContinuousStates != MODEL_NX) return fail(inst, "fmi3GetContinuousStates", "wrong number of states");
    memcpy(continuousStates, inst->s.x, sizeof inst->s.x);
    return fmi3OK;
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[], size_t nContinuousStates)
{
    Instance *inst = (Instance *)instance;
    size_t n;
    if (nContinuousStates != MODEL_NX) return fail(inst, "fmi3GetNominalsOfContinuousStates", "wrong number of states");
    for (n = 0; n < nContinuousStates; n++) nominals[n] = 1.0;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators)
{
    (void)instance;
    *nEventIndicators = MODEL_NZ;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates)
{
    (void)instance;
    *nContinuousStates = MODEL_NX;
    return fmi3OK;
}
