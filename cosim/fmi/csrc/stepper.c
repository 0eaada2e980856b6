/* stepper.c -- advance every FMU of a system by one communication step in one call.
 *
 * The master calls cosim_advance() once per step instead of three ctypes calls
 * per FMU (SetReal, DoStep, GetReal): Python-to-C crossings cost about 0.3 us
 * each, the FMI calls themselves a few nanoseconds. Function pointers come from
 * the FMU libraries that FMPy loaded; nothing here allocates. This is the only
 * code in cosim that calls doStep.
 *
 * Returns -1 when every call returned OK, otherwise 4 * fmu_index + phase
 * (0 set, 1 doStep, 2 get) of the call to report, with its outcome in *out:
 * the first call above Warning stops the step at once; an FMI 3.0 doStep that
 * returned OK or Warning but asked to terminate or returned early stops it too
 * (status as returned, flags saying which); a Warning alone does not stop the
 * step and the first one is reported after the step is complete. Python
 * interprets *out in one function (cosim/fmi/status.py).
 */
#include <stddef.h>
#include <stdint.h>
#include <stdbool.h>

typedef int (*fmi2SetRealFn)(void *, const unsigned int *, size_t, const double *);
typedef int (*fmi2GetRealFn)(void *, const unsigned int *, size_t, double *);
typedef int (*fmi2DoStepFn)(void *, double, double, int);
typedef int (*fmi3SetFloat64Fn)(void *, const unsigned int *, size_t, const double *, size_t);
typedef int (*fmi3GetFloat64Fn)(void *, const unsigned int *, size_t, double *, size_t);
typedef int (*fmi3DoStepFn)(void *, double, double, bool, bool *, bool *, bool *, double *);

#define COSIM_TERMINATE 1     /* fmi3DoStep: terminateSimulation */
#define COSIM_EARLY_RETURN 2  /* fmi3DoStep: earlyReturn */

typedef struct {
    int32_t version;          /* 2 or 3 */
    int32_t pad;
    void *component;
    void *set_fn;
    void *step_fn;
    void *get_fn;
    const unsigned int *in_vr;
    const double *in_values;
    uint64_t n_in;
    const unsigned int *out_vr;
    double *out_values;
    uint64_t n_out;
    double *t_cell;           /* the adapter's record of the last step: t and h */
    double *h_cell;
} CosimFmu;

typedef struct {
    int32_t status;           /* FMI status of the reported call */
    int32_t flags;            /* COSIM_TERMINATE | COSIM_EARLY_RETURN */
    double last_time;         /* fmi3DoStep's lastSuccessfulTime (s) */
} CosimOutcome;

static int report(CosimOutcome *out, int where, int st, int flags, double last)
{
    out->status = st;
    out->flags = flags;
    out->last_time = last;
    return where;
}

int cosim_advance(CosimFmu *fmus, int n, double t, double h, CosimOutcome *out)
{
    int i, st, warned = -1;
    for (i = 0; i < n; i++) {
        CosimFmu *f = &fmus[i];
        if (f->n_in) {
            st = f->version == 2
                ? ((fmi2SetRealFn)f->set_fn)(f->component, f->in_vr, f->n_in, f->in_values)
                : ((fmi3SetFloat64Fn)f->set_fn)(f->component, f->in_vr, f->n_in, f->in_values, f->n_in);
            if (st > 1) return report(out, 4 * i + 0, st, 0, t);
            if (st == 1 && warned < 0) warned = 4 * i + 0;
        }
    }
    for (i = 0; i < n; i++) {
        CosimFmu *f = &fmus[i];
        if (f->version == 2) {
            st = ((fmi2DoStepFn)f->step_fn)(f->component, t, h, 0); /* rollback may follow */
            if (st > 1) return report(out, 4 * i + 1, st, 0, t);
        } else {
            bool event = false, terminate = false, early = false;
            double last = t + h;
            st = ((fmi3DoStepFn)f->step_fn)(f->component, t, h, false, &event, &terminate, &early, &last);
            if (st > 1) return report(out, 4 * i + 1, st, 0, last);
            if (terminate || early)
                return report(out, 4 * i + 1, st,
                              (terminate ? COSIM_TERMINATE : 0) | (early ? COSIM_EARLY_RETURN : 0), last);
        }
        if (st == 1 && warned < 0) warned = 4 * i + 1;
        *f->t_cell = t;
        *f->h_cell = h;
    }
    for (i = 0; i < n; i++) {
        CosimFmu *f = &fmus[i];
        if (f->n_out) {
            st = f->version == 2
                ? ((fmi2GetRealFn)f->get_fn)(f->component, f->out_vr, f->n_out, f->out_values)
                : ((fmi3GetFloat64Fn)f->get_fn)(f->component, f->out_vr, f->n_out, f->out_values, f->n_out);
            if (st > 1) return report(out, 4 * i + 2, st, 0, t + h);
            if (st == 1 && warned < 0) warned = 4 * i + 2;
        }
    }
    return warned < 0 ? -1 : report(out, warned, 1, 0, t + h);
}

/* The grid step k: [t0 + k H, t0 + (k + 1) H], time computed as in the master. */
int cosim_advance_grid(CosimFmu *fmus, int n, const double *t0, const double *H, int k, CosimOutcome *out)
{
    double t = *t0 + (double)k * *H;
    return cosim_advance(fmus, n, t, *H, out);
}

/* The ensemble: n_members members of per_member FMUs each, records laid out member
 * by member (record m * per_member + f). Every active member is advanced exactly as
 * cosim_advance() advances one system, so each instance sees the same calls in the
 * same order as on the one-run path; a member whose call failed is reported in
 * outs[m] and the others go on. Returns the number of members reported (0: all OK). */
typedef struct {
    int32_t where;            /* -1 OK, else 4 * fmu_index (within the member) + phase */
    int32_t status;
    int32_t flags;
    int32_t pad;
    double last_time;
} CosimMemberOutcome;

int cosim_advance_members(CosimFmu *fmus, int n_members, int per_member, const uint8_t *active,
                          double t, double h, CosimMemberOutcome *outs)
{
    int m, reported = 0;
    for (m = 0; m < n_members; m++) {
        CosimOutcome o;
        int where;
        if (!active[m]) continue;
        where = cosim_advance(fmus + (size_t)m * per_member, per_member, t, h, &o);
        outs[m].where = where;
        if (where >= 0) {
            outs[m].status = o.status;
            outs[m].flags = o.flags;
            outs[m].last_time = o.last_time;
            reported++;
        }
    }
    return reported;
}
