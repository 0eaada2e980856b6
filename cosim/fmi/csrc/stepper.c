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
 *
 * Variables that are not Float64 scalars (Float32, Int8..UInt64, Boolean,
 * Enumeration) are ports too, carried as float64 in the same port buffers: each
 * FMU record holds typed groups (one FMI setter or getter, its value references,
 * a typed scratch buffer and the position of every value in the float64 buffer),
 * converted here at the FMU boundary. Float64 scalars stay the first positions of
 * each buffer and one call, as before. Inputs to integer and Boolean variables are
 * rounded half to even (nearbyint in the default IEEE rounding mode; a Boolean is
 * true when that is nonzero); a value that is not finite or that rounds outside the
 * type's range is refused (status COSIM_RANGE, group and element reported) before
 * any call is made with it. The outputs read after the step include the extra
 * variables the run records (locals, states, ...): output groups like any other.
 */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdbool.h>
#include <stdio.h>

typedef int (*fmi2SetRealFn)(void *, const unsigned int *, size_t, const double *);
typedef int (*fmi2GetRealFn)(void *, const unsigned int *, size_t, double *);
typedef int (*fmi2DoStepFn)(void *, double, double, int);
typedef int (*fmi3SetFloat64Fn)(void *, const unsigned int *, size_t, const double *, size_t);
typedef int (*fmi3GetFloat64Fn)(void *, const unsigned int *, size_t, double *, size_t);
typedef int (*fmi3DoStepFn)(void *, double, double, bool, bool *, bool *, bool *, double *);

/* the C element type of a group's scratch buffer */
enum {
    COSIM_F64 = 0, COSIM_F32 = 1, COSIM_I8 = 2, COSIM_U8 = 3, COSIM_I16 = 4, COSIM_U16 = 5,
    COSIM_I32 = 6, COSIM_U32 = 7, COSIM_I64 = 8, COSIM_U64 = 9,
    COSIM_BOOL_INT = 10,      /* fmi2Boolean: int, 0 or 1 */
    COSIM_BOOL_BYTE = 11      /* fmi3Boolean: bool */
};

#define COSIM_RANGE 100       /* status: an input value does not fit its variable's type */
#define COSIM_TERMINATE 1     /* fmi3DoStep: terminateSimulation */
#define COSIM_EARLY_RETURN 2  /* fmi3DoStep: earlyReturn */

typedef struct {
    int32_t kind;             /* COSIM_F64 ... COSIM_BOOL_BYTE */
    int32_t pad;
    void *fn;                 /* the FMI setter or getter of that type */
    const unsigned int *vr;
    uint64_t n_vr;
    uint64_t n_values;        /* elements (an FMI 3.0 array variable has several) */
    const uint32_t *pos;      /* position of each element in the float64 port buffer */
    void *scratch;            /* n_values elements of the group's type */
} CosimGroup;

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
    const CosimGroup *in_groups;  /* inputs beyond the Float64 scalars (n_in of them) */
    uint64_t n_in_groups;
    const CosimGroup *out_groups; /* outputs beyond the Float64 scalars, and recorded variables */
    uint64_t n_out_groups;
} CosimFmu;

typedef struct {
    int32_t status;           /* FMI status of the reported call */
    int32_t flags;            /* COSIM_TERMINATE | COSIM_EARLY_RETURN */
    double last_time;         /* fmi3DoStep's lastSuccessfulTime (s) */
    int32_t group;            /* -1: the Float64 call, else the index of the typed group */
    int32_t element;          /* COSIM_RANGE: the element of that group refused */
} CosimOutcome;

static int report(CosimOutcome *out, int where, int st, int flags, double last)
{
    out->status = st;
    out->flags = flags;
    out->last_time = last;
    out->group = -1;
    out->element = -1;
    return where;
}

typedef int (*fmi2SetAnyFn)(void *, const unsigned int *, size_t, const void *);
typedef int (*fmi2GetAnyFn)(void *, const unsigned int *, size_t, void *);
typedef int (*fmi3SetAnyFn)(void *, const unsigned int *, size_t, const void *, size_t);
typedef int (*fmi3GetAnyFn)(void *, const unsigned int *, size_t, void *, size_t);

/* round half to even and check the range [lo, hi); NaN fails the comparison */
#define TO_INT(T, lo, hi) { \
        T *d = (T *)g->scratch; \
        for (k = 0; k < g->n_values; k++) { \
            double r = nearbyint(src[g->pos[k]]); \
            if (!(r >= (lo) && r < (hi))) { *bad = (int32_t)k; return COSIM_RANGE; } \
            d[k] = (T)r; \
        } } break;

/* Convert the group's elements of the float64 buffer src into its scratch buffer. */
static int pack(const CosimGroup *g, const double *src, int32_t *bad)
{
    uint64_t k;
    switch (g->kind) {
    case COSIM_F64: { double *d = (double *)g->scratch;
        for (k = 0; k < g->n_values; k++) d[k] = src[g->pos[k]]; } break;
    case COSIM_F32: { float *d = (float *)g->scratch;
        for (k = 0; k < g->n_values; k++) d[k] = (float)src[g->pos[k]]; } break;
    case COSIM_I8: TO_INT(int8_t, -128.0, 128.0)
    case COSIM_U8: TO_INT(uint8_t, 0.0, 256.0)
    case COSIM_I16: TO_INT(int16_t, -32768.0, 32768.0)
    case COSIM_U16: TO_INT(uint16_t, 0.0, 65536.0)
    case COSIM_I32: TO_INT(int32_t, -2147483648.0, 2147483648.0)
    case COSIM_U32: TO_INT(uint32_t, 0.0, 4294967296.0)
    case COSIM_I64: TO_INT(int64_t, -9223372036854775808.0, 9223372036854775808.0)
    case COSIM_U64: TO_INT(uint64_t, 0.0, 18446744073709551616.0)
    case COSIM_BOOL_INT: { int *d = (int *)g->scratch;
        for (k = 0; k < g->n_values; k++) {
            double r = nearbyint(src[g->pos[k]]);
            if (r != r) { *bad = (int32_t)k; return COSIM_RANGE; }
            d[k] = r != 0.0;
        } } break;
    case COSIM_BOOL_BYTE: { bool *d = (bool *)g->scratch;
        for (k = 0; k < g->n_values; k++) {
            double r = nearbyint(src[g->pos[k]]);
            if (r != r) { *bad = (int32_t)k; return COSIM_RANGE; }
            d[k] = r != 0.0;
        } } break;
    }
    return 0;
}

#define FROM(T) { const T *s = (const T *)g->scratch; \
        for (k = 0; k < g->n_values; k++) dst[g->pos[k]] = (double)s[k]; } break;

/* Convert the group's scratch buffer into its elements of the float64 buffer dst. */
static void unpack(const CosimGroup *g, double *dst)
{
    uint64_t k;
    switch (g->kind) {
    case COSIM_F64: FROM(double)
    case COSIM_F32: FROM(float)
    case COSIM_I8: FROM(int8_t)
    case COSIM_U8: FROM(uint8_t)
    case COSIM_I16: FROM(int16_t)
    case COSIM_U16: FROM(uint16_t)
    case COSIM_I32: FROM(int32_t)
    case COSIM_U32: FROM(uint32_t)
    case COSIM_I64: FROM(int64_t)
    case COSIM_U64: FROM(uint64_t)
    case COSIM_BOOL_INT: { const int *s = (const int *)g->scratch;
        for (k = 0; k < g->n_values; k++) dst[g->pos[k]] = s[k] ? 1.0 : 0.0; } break;
    case COSIM_BOOL_BYTE: { const bool *s = (const bool *)g->scratch;
        for (k = 0; k < g->n_values; k++) dst[g->pos[k]] = s[k] ? 1.0 : 0.0; } break;
    }
}

/* Set one FMU's inputs: the Float64 scalars, then every typed group. Returns the
 * worst status (>1 stops at once; COSIM_RANGE with *group and *bad set). */
static int set_fmu(const CosimFmu *f, int32_t *group, int32_t *bad)
{
    int st, worst = 0;
    uint64_t j;
    *group = -1;
    if (f->n_in) {
        st = f->version == 2
            ? ((fmi2SetRealFn)f->set_fn)(f->component, f->in_vr, f->n_in, f->in_values)
            : ((fmi3SetFloat64Fn)f->set_fn)(f->component, f->in_vr, f->n_in, f->in_values, f->n_in);
        if (st > 1) return st;
        worst = st;
    }
    for (j = 0; j < f->n_in_groups; j++) {
        const CosimGroup *g = &f->in_groups[j];
        if (pack(g, f->in_values, bad)) { *group = (int32_t)j; return COSIM_RANGE; }
        st = f->version == 2
            ? ((fmi2SetAnyFn)g->fn)(f->component, g->vr, g->n_vr, g->scratch)
            : ((fmi3SetAnyFn)g->fn)(f->component, g->vr, g->n_vr, g->scratch, g->n_values);
        if (st > 1) { *group = (int32_t)j; return st; }
        if (st == 1 && !worst) { worst = 1; *group = (int32_t)j; }
    }
    return worst;
}

/* Read one FMU's outputs (and recorded variables) into the float64 output buffer. */
static int get_fmu(const CosimFmu *f, int32_t *group)
{
    int st, worst = 0;
    uint64_t j;
    *group = -1;
    if (f->n_out) {
        st = f->version == 2
            ? ((fmi2GetRealFn)f->get_fn)(f->component, f->out_vr, f->n_out, f->out_values)
            : ((fmi3GetFloat64Fn)f->get_fn)(f->component, f->out_vr, f->n_out, f->out_values, f->n_out);
        if (st > 1) return st;
        worst = st;
    }
    for (j = 0; j < f->n_out_groups; j++) {
        const CosimGroup *g = &f->out_groups[j];
        st = f->version == 2
            ? ((fmi2GetAnyFn)g->fn)(f->component, g->vr, g->n_vr, g->scratch)
            : ((fmi3GetAnyFn)g->fn)(f->component, g->vr, g->n_vr, g->scratch, g->n_values);
        if (st > 1) { *group = (int32_t)j; return st; }
        if (st == 1 && !worst) { worst = 1; *group = (int32_t)j; }
        unpack(g, f->out_values);
    }
    return worst;
}

/* One FMU's set or get phase alone (the adapter's set_inputs/get_outputs, also used
 * inside a step for FMUs with direct feedthrough). Returns the status; *out says which call. */
int cosim_set_inputs(const CosimFmu *f, CosimOutcome *out)
{
    int32_t group, bad = -1;
    int st = set_fmu(f, &group, &bad);
    report(out, 0, st, 0, 0.0);
    out->group = group;
    out->element = bad;
    return st;
}

int cosim_get_outputs(const CosimFmu *f, CosimOutcome *out)
{
    int32_t group;
    int st = get_fmu(f, &group);
    report(out, 0, st, 0, 0.0);
    out->group = group;
    return st;
}

int cosim_advance(CosimFmu *fmus, int n, double t, double h, CosimOutcome *out)
{
    int i, st, warned = -1;
    int32_t group, bad, warn_group = -1;
    for (i = 0; i < n; i++) {
        CosimFmu *f = &fmus[i];
        if (f->n_in_groups) {
            bad = -1;
            st = set_fmu(f, &group, &bad);
            if (st > 1) {
                report(out, 4 * i + 0, st, 0, t);
                out->group = group;
                out->element = bad;
                return 4 * i + 0;
            }
            if (st == 1 && warned < 0) { warned = 4 * i + 0; warn_group = group; }
        } else if (f->n_in) {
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
        if (f->n_out_groups) {
            st = get_fmu(f, &group);
            if (st > 1) {
                report(out, 4 * i + 2, st, 0, t + h);
                out->group = group;
                return 4 * i + 2;
            }
            if (st == 1 && warned < 0) { warned = 4 * i + 2; warn_group = group; }
        } else if (f->n_out) {
            st = f->version == 2
                ? ((fmi2GetRealFn)f->get_fn)(f->component, f->out_vr, f->n_out, f->out_values)
                : ((fmi3GetFloat64Fn)f->get_fn)(f->component, f->out_vr, f->n_out, f->out_values, f->n_out);
            if (st > 1) return report(out, 4 * i + 2, st, 0, t + h);
            if (st == 1 && warned < 0) warned = 4 * i + 2;
        }
    }
    if (warned < 0) return -1;
    report(out, warned, 1, 0, t + h);
    out->group = warn_group;
    return warned;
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
 * outs[m] and the others go on. Returns the number of members reported (0: all OK).
 * outs[m] is written only for a reported member (a member that went on leaves its
 * record as it was: -1, which the caller puts back after reading a report), so that a
 * step of N members writes no N records. */
typedef struct {
    int32_t where;            /* -1 OK (set by the caller), else 4 * fmu_index (within the member) + phase */
    int32_t status;
    int32_t flags;
    int32_t group;            /* as in CosimOutcome */
    double last_time;
    int32_t element;
    int32_t pad;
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
        if (where >= 0) {
            outs[m].where = where;
            outs[m].status = o.status;
            outs[m].flags = o.flags;
            outs[m].last_time = o.last_time;
            outs[m].group = o.group;
            outs[m].element = o.element;
            reported++;
        }
    }
    return reported;
}

/* The ensemble with a time and step length per member (grouped event location:
 * every member bisects its own bracket). Member m is advanced over [t[m], t[m] + h[m]]
 * exactly as cosim_advance_members() advances it, when both active[m] and
 * select[m] are nonzero; the others are not called. Returns the number reported. */
int cosim_advance_members_at(CosimFmu *fmus, int n_members, int per_member, const uint8_t *active,
                             const uint8_t *select, const double *t, const double *h,
                             CosimMemberOutcome *outs)
{
    int m, reported = 0;
    for (m = 0; m < n_members; m++) {
        CosimOutcome o;
        int where;
        if (!active[m] || !select[m]) continue;
        where = cosim_advance(fmus + (size_t)m * per_member, per_member, t[m], h[m], &o);
        if (where >= 0) {
            outs[m].where = where;
            outs[m].status = o.status;
            outs[m].flags = o.flags;
            outs[m].last_time = o.last_time;
            outs[m].group = o.group;
            outs[m].element = o.element;
            reported++;
        }
    }
    return reported;
}

/* The FMI 2.0 logger every instance of this process shares (cosim/fmi/callbacks.py): the
 * variadic message is formatted here and handed to one Python function with the
 * instance's environment (which names the instance). FMPy's own proxy keeps one Python
 * logger per process in a global that every new callback struct overwrites, so an
 * instance whose struct was made earlier would call a logger that may be gone. */
typedef void (*CosimLogFn)(void *env, const char *name, int status, const char *category, const char *message);
static CosimLogFn cosim_log_target = NULL;

void cosim_set_log_target(CosimLogFn fn) { cosim_log_target = fn; }

void cosim_fmi2_logger(void *env, const char *name, int status, const char *category, const char *message, ...)
{
    char text[2048];
    va_list ap;
    if (!cosim_log_target) return;
    va_start(ap, message);
    vsnprintf(text, sizeof text, message ? message : "", ap);
    va_end(ap);
    cosim_log_target(env, name, status, category, text);
}
