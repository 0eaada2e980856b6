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
#include <string.h>
#include <math.h>

enum { BISECT = 0, FINAL = 1, COMMIT = 2, RECHECK = 3, DONE = 4 };
#define MAX_P 64

/* Levels of member j's tree this round: its bisection has about L levels left (halvings of
 * hi - lo until <= tol); they are spread evenly over the fewest rounds of at most d levels
 * (10 levels, d = 4: 4, 3, 3), so that fewer probes are wasted. Only the count of probes
 * depends on it, never a probe's time or outcome. */
static int left(double tol, double lo, double hi)
{
    int L = 0;
    double w = hi - lo;
    while (w > tol && L < 64) { w *= 0.5; L++; }
    return L;
}

static int spread(int d, int L)
{
    int rounds;
    if (L <= d) return L < 1 ? 1 : L;
    rounds = (L + d - 1) / d;
    return (L + rounds - 1) / rounds;
}

static int levels(int d, double tol, double lo, double hi)
{
    return spread(d, left(tol, lo, hi));
}

/* Levels per round for this round's members: a round costs about `round_cost` jobs' worth of
 * fixed work whatever its size, a job one unit. With A members to bisect, the slowest of them
 * L levels from done, l levels per round take R(l) rounds and J(l) jobs per member (spread as
 * levels() spreads them); the l <= d with the least R(l) round_cost + J(l) A is taken (ties:
 * the smaller l). Many members: few levels (a wasted probe costs A jobs); few: many. */
static int round_levels(int K, int d, double tol, const int8_t *phase, const double *lo, const double *hi,
                        double round_cost)
{
    int j, l, A = 0, L = 0, best = d;
    double best_cost = -1.0;
    if (round_cost <= 0.0) return d;
    for (j = 0; j < K; j++) {
        if (phase[j] == BISECT) {
            int n = left(tol, lo[j], hi[j]);
            A++;
            if (n > L) L = n;
        }
    }
    if (!A) return d;
    for (l = 1; l <= d; l++) {
        int rest = L, rounds = 0;
        double jobs = 0.0, cost;
        while (rest > 0) {
            int n = spread(l, rest);
            jobs += (double)((1 << n) - 1);
            rest -= n;
            rounds++;
        }
        cost = rounds * round_cost + jobs * A;
        if (best_cost < 0.0 || cost < best_cost) { best_cost = cost; best = l; }
    }
    return best;
}

/* The nodes of one member's plain round: every node of the next l levels of its tree from
 * [lo, hi] (heap order: node n has the children 2n + 1, [lo_n, mid_n], and 2n + 2), a node
 * existing where its bracket is wider than tol. Columns from col on; returns the next column. */
static int subtree(int j, int P, int l, double tol, double lo, double hi, int col, int *nj,
                   int64_t *jk, int64_t *jc, double *te, int64_t *ji)
{
    double A[MAX_P], B[MAX_P];
    int ok[MAX_P];
    int n;
    const int last = (1 << l) - 1;  /* nodes of those levels */
    for (n = 0; n < P; n++) ok[n] = 0;
    A[0] = lo;
    B[0] = hi;
    ok[0] = B[0] - A[0] > tol;
    for (n = 0; n < last && col < P - 1; n++) {
        double mid;
        if (!ok[n]) continue;
        mid = 0.5 * (A[n] + B[n]);
        jk[*nj] = j; jc[*nj] = col; te[*nj] = mid;
        ji[(int64_t)j * P + col++] = (*nj)++;
        if (2 * n + 2 < P - 1) {
            A[2 * n + 1] = A[n]; B[2 * n + 1] = mid; ok[2 * n + 1] = mid - A[n] > tol;
            A[2 * n + 2] = mid; B[2 * n + 2] = B[n]; ok[2 * n + 2] = B[n] - mid > tol;
        }
    }
    return col;
}

/* Where the member's crossing is likely: the secant of the indicator between the bracket's
 * ends (g_lo < 0 <= g_hi, both known), else NaN. Only which nodes are probed depends on it. */
static double guess(double lo, double hi, double g_lo, double g_hi)
{
    if (!(isfinite(g_lo) && isfinite(g_hi) && g_lo < 0.0 && g_hi >= 0.0 && g_hi > g_lo)) return NAN;
    return lo + (hi - lo) * (-g_lo / (g_hi - g_lo));
}

/* The round's jobs, member-major, the grid job last: member jk, column jc, time te; ji[j * P + c]
 * the job of member j's column c, -1 none; at most d levels per member (P = 2^d columns), fewer
 * where round_levels() finds that cheaper (round_cost <= 0: always d), at most recheck_levels
 * beside a re-check (the bisection that follows it if it fires). Where g_lo and g_hi are given
 * (the indicator at each member's bracket ends, NaN unknown) and the member's secant guess
 * exists, a member with more levels left than the plain round takes follows instead the guessed
 * path down, one node a level, and ends in the full subtree of `tail` levels at its end (at most
 * P - 1 nodes): where the guess is good the bisection ends in this round. The probe times are
 * the bisection's midpoints either way. Returns the number of jobs. */
int sr_jobs_g(int K, int d, double tol, double tb, const int8_t *phase, const double *lo, const double *hi,
              int64_t *jk, int64_t *jc, double *te, int64_t *ji, double round_cost, int recheck_levels,
              const double *g_lo, const double *g_hi, int tail)
{
    const int P = 1 << d;
    const int dl = round_levels(K, d, tol, phase, lo, hi, round_cost);
    int j, n, nj = 0;
    for (j = 0; j < K; j++) {
        const int8_t ph = phase[j];
        for (n = 0; n < P; n++) ji[(int64_t)j * P + n] = -1;
        if (ph == BISECT || ph == RECHECK) {
            int l = levels(dl, tol, lo[j], hi[j]);
            const int L = left(tol, lo[j], hi[j]);
            const double t = (ph == BISECT && g_lo && L > l) ? guess(lo[j], hi[j], g_lo[j], g_hi[j]) : NAN;
            if (ph == RECHECK && l > recheck_levels) l = recheck_levels;
            if (isnan(t)) {
                subtree(j, P, l, tol, lo[j], hi[j], 0, &nj, jk, jc, te, ji);
            } else {
                const int b = tail < L ? tail : L;
                int col = 0, i;
                const int a = L - b < P - (1 << b) ? L - b : P - (1 << b);  /* path nodes */
                double A = lo[j], B = hi[j];
                for (i = 0; i < a && B - A > tol; i++) {
                    const double mid = 0.5 * (A + B);
                    jk[nj] = j; jc[nj] = col; te[nj] = mid;
                    ji[(int64_t)j * P + col++] = nj++;
                    if (t <= mid) B = mid; else A = mid;
                }
                subtree(j, P, b, tol, A, B, col, &nj, jk, jc, te, ji);
            }
        }
        if (ph == RECHECK || ph == FINAL) {
            jk[nj] = j; jc[nj] = P - 1; te[nj] = tb;
            ji[(int64_t)j * P + P - 1] = nj++;
        }
    }
    return nj;
}

int sr_jobs(int K, int d, double tol, double tb, const int8_t *phase, const double *lo, const double *hi,
            int64_t *jk, int64_t *jc, double *te, int64_t *ji, double round_cost, int recheck_levels)
{
    return sr_jobs_g(K, d, tol, tb, phase, lo, hi, jk, jc, te, ji, round_cost, recheck_levels, NULL, NULL, 0);
}

/* Follow every member's path through its probed nodes (fired[job] != 0: the trigger fired
 * there): from its bracket, the node whose time is the midpoint (the member's columns are
 * searched by time: the same time is the same probe), halve, until the bracket is done or the
 * midpoint was not probed. A member at the grid point ends (ended 1: after its re-check probe,
 * 2: FINAL), or re-bisects when the re-check fired. hit_job / hit_col: the member's last node
 * that fired (its state is the new hi state), -1 none. Where g is given (the indicator of each
 * job), g_lo / g_hi follow the bracket's ends (NaN where the end was not probed). A member
 * whose bracket is done goes on to FINAL (tb - hi <= tol) or COMMIT. Returns the number of
 * members that go on to COMMIT. */
int sr_walk_g(int K, int d, double tol, double tb, int8_t *phase, double *lo, double *hi,
              const uint8_t *fired, const int64_t *ji, int64_t *hit_job, int64_t *hit_col, int8_t *ended,
              const double *te, const double *g, double *g_lo, double *g_hi)
{
    const int P = 1 << d;
    int j, c, commits = 0;
    for (j = 0; j < K; j++) {
        const int64_t *row = ji + (int64_t)j * P;
        hit_job[j] = -1;
        hit_col[j] = -1;
        ended[j] = 0;
        if (phase[j] == FINAL) { ended[j] = 2; phase[j] = DONE; continue; }
        if (phase[j] == RECHECK) {
            if (!fired[row[P - 1]]) { ended[j] = 1; phase[j] = DONE; continue; }
            phase[j] = BISECT;
            if (g) { g_lo[j] = NAN; g_hi[j] = g[row[P - 1]]; }
        }
        if (phase[j] != BISECT) continue;
        {
            double l = lo[j], h = hi[j];
            for (;;) {
                double mid;
                int64_t job = -1;
                if (!(h - l > tol)) break;
                mid = 0.5 * (l + h);
                for (c = 0; c < P - 1; c++)
                    if (row[c] >= 0 && te[row[c]] == mid) { job = row[c]; break; }
                if (job < 0) break;
                if (fired[job]) { h = mid; hit_job[j] = job; hit_col[j] = c; if (g) g_hi[j] = g[job]; }
                else { l = mid; if (g) g_lo[j] = g[job]; }
            }
            lo[j] = l;
            hi[j] = h;
            if (!(h - l > tol)) {
                phase[j] = (tb - h <= tol) ? FINAL : COMMIT;
                if (phase[j] == COMMIT) commits++;
            }
        }
    }
    return commits;
}

int sr_walk(int K, int d, double tol, double tb, int8_t *phase, double *lo, double *hi,
            const uint8_t *fired, const int64_t *ji, int64_t *hit_job, int64_t *hit_col, int8_t *ended,
            const double *te)
{
    return sr_walk_g(K, d, tol, tb, phase, lo, hi, fired, ji, hit_job, hit_col, ended, te, NULL, NULL, NULL);
}

/* After the walk, move the states the paths chose (rows of `size` / `nx` doubles):
 * a member that ended takes its grid job's bus and state (ended 1: after the probe, bus_post
 * and x_post; 2: after the advance, bus_adv and x_adv) into its snapshot rows S_bus, S_x;
 * a member whose node hit_job fired takes that job's advanced state as its hi state (bus_hi,
 * x_hi) and, where pool is not NULL, that job's FMU state handles: the entries of slot
 * hit_col and slot hi_slot[j] of pool (K, F, slots) change places. */
void sr_move(int K, int P, int F, int slots, const int8_t *ended, const int64_t *hit_job, const int64_t *hit_col,
             const int64_t *ji, const int64_t *hi_slot, uint64_t *pool, int size, int nx,
             const double *bus_adv, const double *bus_post, const double *x_adv, const double *x_post,
             double *S_bus, double *S_x, double *bus_hi, double *x_hi)
{
    int j, f, i;
    for (j = 0; j < K; j++) {
        if (ended[j]) {
            int64_t src = ji[(int64_t)j * P + P - 1];
            const double *b = (ended[j] == 1 ? bus_post : bus_adv) + src * size;
            const double *x = (ended[j] == 1 ? x_post : x_adv) + src * nx;
            for (i = 0; i < size; i++) S_bus[(int64_t)j * size + i] = b[i];
            for (i = 0; i < nx; i++) S_x[(int64_t)j * nx + i] = x[i];
        }
        if (hit_job[j] >= 0) {
            int64_t src = hit_job[j];
            for (i = 0; i < size; i++) bus_hi[(int64_t)j * size + i] = bus_adv[src * size + i];
            for (i = 0; i < nx; i++) x_hi[(int64_t)j * nx + i] = x_adv[src * nx + i];
            if (pool) {
                for (f = 0; f < F; f++) {
                    uint64_t *row = pool + ((int64_t)j * F + f) * slots;
                    uint64_t keep = row[hit_col[j]];
                    row[hit_col[j]] = row[hi_slot[j]];
                    row[hi_slot[j]] = keep;
                }
            }
        }
    }
}

/* Row copies of nf arrays (rows of bytes[f] bytes): dst_f[i] = src_f[idx[i]] for i < n
 * (scatter 0), or dst_f[idx[i]] = src_f[i] (scatter 1). The sub-ensembles' block state,
 * bus and continuous state move by this, one call for all their arrays. */
void sr_rows(int n, const int64_t *idx, int nf, char *const *src, char *const *dst, const int64_t *bytes,
             int scatter)
{
    int f, i;
    for (f = 0; f < nf; f++) {
        const int64_t b = bytes[f];
        for (i = 0; i < n; i++) {
            if (scatter) memcpy(dst[f] + idx[i] * b, src[f] + (int64_t)i * b, (size_t)b);
            else memcpy(dst[f] + (int64_t)i * b, src[f] + idx[i] * b, (size_t)b);
        }
    }
}

/* A round's job rows from sr_jobs' table (nj jobs, n_rows >= nj rows; rows past nj repeat
 * job 0, padding): jk_p, te_p the padded member and time of each row; t_col = ta[jk_p] and
 * h_col = te_p - t_col (the advance of each row, s); the rows' snapshot (bus, continuous and
 * block state: the nf arrays of the row table, from the members' rows) by sr_rows; the K
 * members' snapshot bus rows into the master's bus rows (the FMUs' inputs read them); and,
 * where job_m is not NULL, the FMU jobs' buffers: member rows[jk], start and length of the
 * advance, per FMU the member's current snapshot handle and the save handle of the job's
 * column (pool (K, F, slots)), and the source row of its outputs (jk). */
void sr_fill(int nj, int n_rows, const int64_t *jk, const int64_t *jc, const double *te, const double *ta,
             int64_t *jk_p, double *te_p, double *t_col, double *h_col,
             int nf, char *const *src, char *const *dst, const int64_t *bytes,
             int K, const int64_t *rows, double *M_bus, const double *S_bus, int64_t size,
             int F, int slots, int64_t *job_m, double *jt, double *jh, uint64_t *snap, uint64_t *save,
             int64_t *job_src, const uint64_t *snap_cur, const uint64_t *pool)
{
    int j, f;
    for (j = 0; j < n_rows; j++) {
        const int64_t src_j = j < nj ? j : 0;
        jk_p[j] = jk[src_j];
        te_p[j] = te[src_j];
        t_col[j] = ta[jk_p[j]];
        h_col[j] = te_p[j] - t_col[j];
    }
    sr_rows(n_rows, jk_p, nf, src, dst, bytes, 0);
    for (j = 0; j < K; j++) memcpy(M_bus + rows[j] * size, S_bus + (int64_t)j * size, (size_t)size * sizeof(double));
    if (!job_m) return;
    for (j = 0; j < nj; j++) {
        const int64_t m = jk[j];
        job_m[j] = rows[m];
        jt[j] = t_col[j];
        jh[j] = h_col[j];
        job_src[j] = m;
        for (f = 0; f < F; f++) {
            snap[(int64_t)j * F + f] = snap_cur[m * F + f];
            save[(int64_t)j * F + f] = pool[(m * F + f) * slots + jc[j]];
        }
    }
}

/* After the commit of the members c[0..n-1] (S rows): the FMU state handles change roles
 * (where pool is not NULL: the hi slot becomes the member's snapshot slot, the snapshot
 * slot, or the spare one when the snapshot is the member's locator handle, the next hi
 * slot; snap_cur the handles of the new snapshot), ta = hi, one more event. A member past
 * max_events or storm events is left for the caller (over[i] = 1, its phase as it was);
 * the others go on to RECHECK with the bracket [ta, tb] (its ends' indicator g_lo, g_hi unknown,
 * where given). Returns the number left over. */
int sr_commit(int n, const int64_t *c, int P, int F, int slots, int64_t *snap_slot, int64_t *hi_slot,
              uint64_t *snap_cur, const uint64_t *pool, double *ta, double *lo, double *hi, int64_t *commits,
              int8_t *phase, double tb, int64_t max_events, int64_t storm, uint8_t *over, double *g_lo, double *g_hi)
{
    int i, f, left = 0;
    for (i = 0; i < n; i++) {
        const int64_t j = c[i];
        if (pool) {
            const int64_t new_hi = snap_slot[j] < 0 ? 2 * P + 1 - hi_slot[j] : snap_slot[j];
            snap_slot[j] = hi_slot[j];
            hi_slot[j] = new_hi;
            for (f = 0; f < F; f++) snap_cur[j * F + f] = pool[(j * F + f) * slots + snap_slot[j]];
        }
        ta[j] = hi[j];
        commits[j]++;
        over[i] = commits[j] > max_events || commits[j] > storm;
        if (over[i]) { left++; continue; }
        phase[j] = RECHECK;
        lo[j] = ta[j];
        hi[j] = tb;
        if (g_lo) { g_lo[j] = NAN; g_hi[j] = NAN; }
    }
    return left;
}

/* The calls of a round with their arguments packed (one pointer each instead of tens of
 * converted arguments): integers and addresses in a[], doubles in d[], in the order of the
 * unpacked function's parameters (without its first ones given here). */
#define P_(i) ((void *)(intptr_t)a[i])

int sr_jobs_p(const int64_t *a, const double *d)
{   /* a: K, depth, phase, lo, hi, jk, jc, te, ji, recheck_levels, g_lo, g_hi, tail; d: tol, tb, round_cost */
    return sr_jobs_g((int)a[0], (int)a[1], d[0], d[1], P_(2), P_(3), P_(4), P_(5), P_(6), P_(7), P_(8), d[2],
                     (int)a[9], P_(10), P_(11), (int)a[12]);
}

void sr_fill_p(int nj, const int64_t *a)
{   /* a: sr_fill's parameters from n_rows on */
    sr_fill(nj, (int)a[0], P_(1), P_(2), P_(3), P_(4), P_(5), P_(6), P_(7), P_(8), (int)a[9], P_(10), P_(11),
            P_(12), (int)a[13], P_(14), P_(15), P_(16), a[17], (int)a[18], (int)a[19], P_(20), P_(21), P_(22),
            P_(23), P_(24), P_(25), P_(26), P_(27));
}

int sr_end_p(const int64_t *w, const double *d, const int64_t *a, const int64_t *j)
{   /* w: K, depth, phase, lo, hi, fired, ji, hit_job, hit_col, ended, te, g, g_lo, g_hi (sr_walk_g, d: tol, tb);
     * a: sr_move's K .. nx (12), then its S_bus, S_x, bus_hi, x_hi; j: the job rows' bus_adv,
     * bus_post, x_adv, x_post. Walk, then move; returns sr_walk's commits. */
    const int64_t *x = a + 12;
    int commits = sr_walk_g((int)w[0], (int)w[1], d[0], d[1], (void *)(intptr_t)w[2], (void *)(intptr_t)w[3],
                            (void *)(intptr_t)w[4], (void *)(intptr_t)w[5], (void *)(intptr_t)w[6],
                            (void *)(intptr_t)w[7], (void *)(intptr_t)w[8], (void *)(intptr_t)w[9],
                            (void *)(intptr_t)w[10], (void *)(intptr_t)w[11], (void *)(intptr_t)w[12],
                            (void *)(intptr_t)w[13]);
    sr_move((int)a[0], (int)a[1], (int)a[2], (int)a[3], P_(4), P_(5), P_(6), P_(7), P_(8), P_(9), (int)a[10],
            (int)a[11], (void *)(intptr_t)j[0], (void *)(intptr_t)j[1], (void *)(intptr_t)j[2],
            (void *)(intptr_t)j[3], (void *)(intptr_t)x[0], (void *)(intptr_t)x[1], (void *)(intptr_t)x[2],
            (void *)(intptr_t)x[3]);
    return commits;
}
#undef P_
