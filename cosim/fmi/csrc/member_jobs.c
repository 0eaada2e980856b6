/* member_jobs.c -- many "restore, advance, save" jobs on the FMU instances of an ensemble, one call.
 *
 * Event location probes a member again and again from the same snapshot: roll the FMU
 * back, advance it over [t, t + h], read its outputs. Speculative bisection probes
 * several times of one member in one round, each from the same snapshot, on the same
 * instance, one after the other. Here every job of a round is made in one crossing:
 *
 *   for each job j (member m = job_m[j]):
 *     put each FMU's output buffer back to its values in row job_src[j] of src (the member's
 *       snapshot bus row: an input that is a view of another FMU's outputs reads those)
 *     SetFMUState(each FMU of m, *snap[j][f])
 *     cosim_advance(m's F records, t[j], h[j])      (stepper.c's step: set, doStep, get)
 *     copy each FMU's output buffer into row j of dst (at dst_off[f])
 *     GetFMUState(each FMU of m, save[j][f])        (save[j][f] NULL: not saved)
 *
 * cosim_advance is called through its address (the stepper library owns it), so each
 * instance sees exactly the calls the one-run path makes. The jobs of one member run in
 * job order: the last one leaves the instance in its state. Nothing here allocates
 * (a state handle given non-NULL is overwritten in place by the FMU).
 *
 * Outcome per job: where[j] = -1 all went well; >= 0 as cosim_advance reports (its
 * outcome in outs[j]); -2 SetFMUState, -3 GetFMUState failed (FMU index in fmu[j],
 * status in outs[j].status). A job that failed does not copy or save; the member's later
 * jobs still run (each starts from its snapshot). Returns the number of jobs reported.
 */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

typedef struct {
    int32_t status;
    int32_t flags;
    double last_time;
    int32_t group;
    int32_t element;
} CosimOutcome;   /* as in stepper.c */

typedef int (*AdvanceFn)(void *fmus, int n, double t, double h, CosimOutcome *out);
typedef int (*SetStateFn)(void *component, void *state);
typedef int (*GetStateFn)(void *component, void **state);

int cosim_member_jobs(int n_jobs, int per_member, const int64_t *job_m, const double *t, const double *h,
                      char *records, int64_t stride, void *advance,
                      void *const *comps, void *const *set_fn, void *const *get_fn,
                      void **const *snap, void **const *save,
                      double *const *outp, const int64_t *out_n,
                      double *dst, int64_t dst_stride, const int64_t *dst_off,
                      const double *src, const int64_t *job_src,
                      int32_t *where, int32_t *fmu, CosimOutcome *outs)
{
    int j, f, reported = 0;
    const int F = per_member;
    for (j = 0; j < n_jobs; j++) {
        const int64_t m = job_m[j];
        const int64_t base = m * F;
        int w = -1, st;
        where[j] = -1;
        fmu[j] = -1;
        for (f = 0; f < F; f++)
            memcpy(outp[base + f], src + job_src[j] * dst_stride + dst_off[f], (size_t)out_n[base + f] * sizeof(double));
        for (f = 0; f < F; f++) {
            st = ((SetStateFn)set_fn[base + f])(comps[base + f], *snap[(int64_t)j * F + f]);
            if (st > 1) { w = -2; fmu[j] = f; outs[j].status = st; break; }
        }
        if (w == -1) {
            w = ((AdvanceFn)advance)(records + base * stride, F, t[j], h[j], &outs[j]);
            if (w >= 0 && outs[j].status <= 1 && !outs[j].flags) {
                where[j] = w;   /* a Warning: reported, the job goes on */
                reported++;
                w = -1;
            }
        }
        if (w != -1) {
            where[j] = w;
            reported++;
            continue;
        }
        for (f = 0; f < F; f++) {
            memcpy(dst + (int64_t)j * dst_stride + dst_off[f], outp[base + f], (size_t)out_n[base + f] * sizeof(double));
            if (save[(int64_t)j * F + f]) {
                st = ((GetStateFn)get_fn[base + f])(comps[base + f], save[(int64_t)j * F + f]);
                if (st > 1) { where[j] = -3; fmu[j] = f; outs[j].status = st; reported++; break; }
            }
        }
    }
    return reported;
}

/* cosim_member_jobs with its arguments packed in one int64 array, in the order of its
 * parameters (integers as they are, pointers as their addresses): a call from Python then
 * converts one argument instead of 24. */
int cosim_member_jobs_p(const int64_t *a)
{
    return cosim_member_jobs((int)a[0], (int)a[1], (const int64_t *)(intptr_t)a[2], (const double *)(intptr_t)a[3],
                             (const double *)(intptr_t)a[4], (char *)(intptr_t)a[5], a[6], (void *)(intptr_t)a[7],
                             (void *const *)(intptr_t)a[8], (void *const *)(intptr_t)a[9],
                             (void *const *)(intptr_t)a[10], (void **const *)(intptr_t)a[11],
                             (void **const *)(intptr_t)a[12], (double *const *)(intptr_t)a[13],
                             (const int64_t *)(intptr_t)a[14], (double *)(intptr_t)a[15], a[16],
                             (const int64_t *)(intptr_t)a[17], (const double *)(intptr_t)a[18],
                             (const int64_t *)(intptr_t)a[19], (int32_t *)(intptr_t)a[20],
                             (int32_t *)(intptr_t)a[21], (CosimOutcome *)(intptr_t)a[22]);
}

/* The per-step snapshot of many members: GetFMUState of each FMU of each member m with
 * take[m] set, into its handle (*handles[m * F + f], allocated: overwritten in place), in
 * member order, FMU order. status[m * F + f] gets each call's status (0 where not called);
 * a member whose FMU returned more than Warning is left there (its later FMUs are not
 * called, as the one-run snapshot stops at the call that raised). Returns the number of
 * calls that did not return OK. */
int cosim_get_states(int n, int per_member, const uint8_t *take, void *const *comps, void *const *get_fn,
                     void **const *handles, int32_t *status)
{
    int m, f, reported = 0;
    const int F = per_member;
    for (m = 0; m < n; m++) {
        const int64_t base = (int64_t)m * F;
        for (f = 0; f < F; f++) status[base + f] = 0;
        if (!take[m]) continue;
        for (f = 0; f < F; f++) {
            int st = ((GetStateFn)get_fn[base + f])(comps[base + f], handles[base + f]);
            status[base + f] = st;
            if (st) reported++;
            if (st > 1) break;
        }
    }
    return reported;
}
