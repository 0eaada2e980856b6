/* fmi2_model_exchange.c -- FMI 2.0 Model Exchange API around the plant runtime.
 *
 * The importer owns time and integration: it sets t and x, reads the drift
 * (model_derivatives) and the event indicators, and calls fmi2NewDiscreteStates
 * at events, where model_event runs.  Time is held as the runtime's start time
 * with no substep taken (t0 = t, j = 0, frac = 0), so plant_time(s) is t and the
 * FMU state (a copy of PlantState) includes it.  A plant whose noise is on has
 * no Model Exchange meaning and is refused at fmi2ExitInitializationMode and at
 * every event (its noise parameters may be tuned there).
 * MODEL_STOP_TIME, if the plant defines it, is a time event at which the plant
 * asks to terminate. */
#include <string.h>

#include "fmi2_instance.h"
#include "fmu_identity.h"

#ifdef MODEL_XML_DERIVATIVES /* written by the builder when ModelExchange is declared */
#if MODEL_XML_DERIVATIVES != MODEL_NX
#error "modelDescription.xml declares a number of state derivatives other than MODEL_NX"
#endif
#if MODEL_XML_EVENT_INDICATORS != MODEL_NZ
#error "modelDescription.xml numberOfEventIndicators differs from MODEL_NZ"
#endif
#endif

static int is_me(const Instance *inst) { return inst->type == fmi2ModelExchange; }

static void set_time(PlantState *s, double t)
{
    s->t0 = t;
    s->j = 0;
    s->frac = 0.0;
}

fmi2Status fmi2EnterEventMode(fmi2Component c)
{
    Instance *inst = (Instance *)c;
    if (!is_me(inst) || (inst->mode != MODE_CONTINUOUS && inst->mode != MODE_EVENT))
        return fail(inst, "fmi2EnterEventMode", "illegal call sequence");
    inst->mode = MODE_EVENT;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *eventInfo)
{
    Instance *inst = (Instance *)c;
    PlantState *s = &inst->s;
    const double t = plant_time(s);
    double x_before[MODEL_NX], g[MODEL_NX];
    if (!is_me(inst) || inst->mode != MODE_EVENT) return fail(inst, "fmi2NewDiscreteStates", "illegal call sequence");
    if (model_diffusion(s, t, s->x, g))
        return fail(inst, "fmi2NewDiscreteStates", "the plant's noise was turned on; Model Exchange integrates ODEs only");
    memcpy(x_before, s->x, sizeof x_before);
#if MODEL_NZ > 0
    model_event(s, t);
#endif
    inst->outputs_stale = 1;
    eventInfo->newDiscreteStatesNeeded = fmi2False; /* model_event settles in one call */
    eventInfo->terminateSimulation = plant_stop_requested(s, t) ? fmi2True : fmi2False;
    eventInfo->nominalsOfContinuousStatesChanged = fmi2False;
    eventInfo->valuesOfContinuousStatesChanged = memcmp(x_before, s->x, sizeof x_before) ? fmi2True : fmi2False;
    eventInfo->nextEventTimeDefined = fmi2False;
    eventInfo->nextEventTime = 0.0;
#ifdef MODEL_STOP_TIME
    if (!eventInfo->terminateSimulation) {
        eventInfo->nextEventTimeDefined = fmi2True;
        eventInfo->nextEventTime = MODEL_STOP_TIME(s);
    }
#endif
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c)
{
    Instance *inst = (Instance *)c;
    if (!is_me(inst) || inst->mode != MODE_EVENT) return fail(inst, "fmi2EnterContinuousTimeMode", "illegal call sequence");
    inst->mode = MODE_CONTINUOUS;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation)
{
    Instance *inst = (Instance *)c;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!is_me(inst) || inst->mode != MODE_CONTINUOUS)
        return fail(inst, "fmi2CompletedIntegratorStep", "illegal call sequence");
    *enterEventMode = fmi2False; /* no step events: state and time events say everything */
    *terminateSimulation = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time)
{
    Instance *inst = (Instance *)c;
    if (!is_me(inst)) return fail(inst, "fmi2SetTime", "not a Model Exchange instance");
    set_time(&inst->s, time);
    inst->outputs_stale = 1;
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx)
{
    Instance *inst = (Instance *)c;
    if (!is_me(inst)) return fail(inst, "fmi2SetContinuousStates", "not a Model Exchange instance");
    if (nx != MODEL_NX) return fail(inst, "fmi2SetContinuousStates", "wrong number of states");
    memcpy(inst->s.x, x, sizeof inst->s.x);
    inst->outputs_stale = 1;
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx)
{
    Instance *inst = (Instance *)c;
    if (!is_me(inst)) return fail(inst, "fmi2GetDerivatives", "not a Model Exchange instance");
    if (nx != MODEL_NX) return fail(inst, "fmi2GetDerivatives", "wrong number of states");
    model_derivatives(&inst->s, plant_time(&inst->s), inst->s.x, derivatives);
    return fmi2OK;
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni)
{
    Instance *inst = (Instance *)c;
    if (!is_me(inst)) return fail(inst, "fmi2GetEventIndicators", "not a Model Exchange instance");
    if (ni != MODEL_NZ) return fail(inst, "fmi2GetEventIndicators", "wrong number of event indicators");
#if MODEL_NZ > 0
    model_event_indicators(&inst->s, plant_time(&inst->s), inst->s.x, eventIndicators);
#else
    (void)eventIndicators;
#endif
    return fmi2OK;
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx)
{
    Instance *inst = (Instance *)c;
    if (!is_me(inst)) return fail(inst, "fmi2GetContinuousStates", "not a Model Exchange instance");
    if (nx != MODEL_NX) return fail(inst, "fmi2GetContinuousStates", "wrong number of states");
    memcpy(x, inst->s.x, sizeof inst->s.x);
    return fmi2OK;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx)
{
    Instance *inst = (Instance *)c;
    size_t n;
    if (nx != MODEL_NX) return fail(inst, "fmi2GetNominalsOfContinuousStates", "wrong number of states");
    for (n = 0; n < nx; n++) x_nominal[n] = 1.0;
    return fmi2OK;
}
