/* model.c -- ModeCounter equations:
 *     d level/dt = rate if enable else 0
 *     when level reaches capacity: level -= capacity, count += increment (mode up)
 *                                  or count -= increment (mode down)
 *     total = count + offset, odd = count is odd.
 * With enable true from t = 0: count(t) = +-increment * floor(rate t / capacity).
 */
#include <string.h>

#include "plant.h"

#define INT(s, vr) ((s)->i[(vr) - MODEL_NR])
#define BOOL(s, vr) ((s)->b[(vr) - MODEL_VR_I_END])
enum { MODE_UP = 1, MODE_DOWN = 2 };

void model_defaults(PlantState *s)
{
    s->r[VR_level] = 0.0;
    s->r[VR_rate] = 0.7;
    s->r[VR_capacity] = 0.3;
    s->r[VR_dt] = 1e-3;
    INT(s, VR_count) = 0;
    INT(s, VR_total) = 0;
    INT(s, VR_increment) = 1;
    INT(s, VR_offset) = 0;
    INT(s, VR_mode) = MODE_UP;
    BOOL(s, VR_enable) = 1;
    BOOL(s, VR_odd) = 0;
    strcpy(s->str[VR_label - MODEL_VR_B_END], "counter");
}

void model_initialize(PlantState *s)
{
    s->x[0] = 0.0;
    INT(s, VR_count) = 0;
}

void model_derivatives(const PlantState *s, double t, const double *x, double *dxdt)
{
    (void)t;
    (void)x;
    dxdt[0] = BOOL(s, VR_enable) ? s->r[VR_rate] : 0.0;
}

void model_event_indicators(const PlantState *s, double t, const double *x, double *z)
{
    (void)t;
    z[0] = s->r[VR_capacity] - x[0];
}

void model_event(PlantState *s, double t)
{
    const double cap = s->r[VR_capacity];
    (void)t;
    /* the importer's root finder may stop a hair before the crossing */
    if (s->x[0] < cap * (1.0 - 1e-9)) return;
    s->x[0] -= cap;
    INT(s, VR_count) += INT(s, VR_mode) == MODE_DOWN ? -INT(s, VR_increment) : INT(s, VR_increment);
}

void model_outputs(PlantState *s)
{
    s->r[VR_level] = s->x[0];
    INT(s, VR_total) = INT(s, VR_count) + INT(s, VR_offset);
    BOOL(s, VR_odd) = (INT(s, VR_count) % 2) != 0;
}
