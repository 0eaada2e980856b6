/* rounds.c -- the bookkeeping of speculative bisection rounds (cosim/master/ensemble_rounds.py).
 *
 * Each fired member has a phase, a bracket [lo, hi] and the grid point tb. A round probes,
 * per member, the nodes of the next d levels of its bisection tree (heap order: node n has
 * the children 2n + 1, bracket [lo_n, mid_n], and 2n + 2, [mid_n, hi_n]), a node existing
 * where its bracket is wider than tol, as the one-run loop `while hi - lo > tol` decides,
 * plus a grid-point job (column P - 1, P = 2^d) for a member that re-checks the rest of the
 * step or ends at the grid point. The midpoints are 0.5 * (lo + hi), the one-run path's
 * expression (compiled with -ffp-contract=off: no fused multiply-add).
 */
#include <stdint.h>

enum { BISECT = 0, FINAL = 1, COMMIT = 2, RECHECK = 3, DONE = 4 };
#define MAX_P 64

/* The round's jobs, member-major, the grid job last: member jk, column jc, time te; ji[j * P + c]
 * the job of member j's column c, -1 none. Returns the number of jobs. */
int sr_jobs(int K, int d, double tol, double tb, const int8_t *phase, const double *lo, const double *hi,
            int64_t *jk, int64_t *jc, double *te, int64_t *ji)
{
    const int P = 1 << d;
    int j, n, nj = 0;
    double A[MAX_P], B[MAX_P];
    int ok[MAX_P];
    for (j = 0; j < K; j++) {
        const int8_t ph = phase[j];
        for (n = 0; n < P; n++) ji[(int64_t)j * P + n] = -1;
        if (ph == BISECT || ph == RECHECK) {
            for (n = 0; n < P; n++) ok[n] = 0;
            A[0] = lo[j];
            B[0] = hi[j];
            ok[0] = B[0] - A[0] > tol;
            for (n = 0; n < P - 1; n++) {
                double mid;
                if (!ok[n]) continue;
                mid = 0.5 * (A[n] + B[n]);
                jk[nj] = j; jc[nj] = n; te[nj] = mid;
                ji[(int64_t)j * P + n] = nj++;
                if (2 * n + 2 < P - 1) {
                    A[2 * n + 1] = A[n]; B[2 * n + 1] = mid; ok[2 * n + 1] = mid - A[n] > tol;
                    A[2 * n + 2] = mid; B[2 * n + 2] = B[n]; ok[2 * n + 2] = B[n] - mid > tol;
                }
            }
        }
        if (ph == RECHECK || ph == FINAL) {
            jk[nj] = j; jc[nj] = P - 1; te[nj] = tb;
            ji[(int64_t)j * P + P - 1] = nj++;
        }
    }
    return nj;
}

/* Follow every member's path through its probed nodes (fired[job] != 0: the trigger fired
 * there). A member at the grid point ends (ended 1: after its re-check probe, 2: FINAL), or
 * re-bisects when the re-check fired. hit_job / hit_col: the member's last node that fired
 * (its state is the new hi state), -1 none. A member whose bracket is done goes on to FINAL
 * (tb - hi <= tol) or COMMIT. Returns the number of members with a hit. */
int sr_walk(int K, int d, double tol, double tb, int8_t *phase, double *lo, double *hi,
            const uint8_t *fired, const int64_t *ji, int64_t *hit_job, int64_t *hit_col, int8_t *ended)
{
    const int P = 1 << d;
    int j, i, hits = 0;
    for (j = 0; j < K; j++) {
        const int64_t *row = ji + (int64_t)j * P;
        hit_job[j] = -1;
        hit_col[j] = -1;
        ended[j] = 0;
        if (phase[j] == FINAL) { ended[j] = 2; phase[j] = DONE; continue; }
        if (phase[j] == RECHECK) {
            if (!fired[row[P - 1]]) { ended[j] = 1; phase[j] = DONE; continue; }
            phase[j] = BISECT;
        }
        if (phase[j] != BISECT) continue;
        {
            int n = 0;
            double l = lo[j], h = hi[j];
            for (i = 0; i < d; i++) {
                double mid;
                if (!(h - l > tol) || row[n] < 0) break;
                mid = 0.5 * (l + h);
                if (fired[row[n]]) { h = mid; hit_job[j] = row[n]; hit_col[j] = n; n = 2 * n + 1; }
                else { l = mid; n = 2 * n + 2; }
            }
            lo[j] = l;
            hi[j] = h;
            if (hit_job[j] >= 0) hits++;
            if (!(h - l > tol)) phase[j] = (tb - h <= tol) ? FINAL : COMMIT;
        }
    }
    return hits;
}
