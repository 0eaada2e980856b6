/* Element-wise libm over arrays, and the paper-000 design law over a member axis.
 *
 * Why C: a vectorised block must equal its one-run counterpart bitwise, and the
 * one-run blocks compute with Python's math module, that is with this process's
 * libm (exp, cos, sin, tanh, sinh, pow). Calling the same libm functions here on
 * every element gives the same doubles; only the per-element Python overhead goes.
 * The arithmetic is written expression by expression in Python's evaluation order
 * (left to right, no reassociation): compiled with -std=c99 -ffp-contract=off and
 * without -ffast-math, every +, -, *, / is the IEEE 754 operation Python performs.
 *
 * A CPython extension module (``_member_math``): a call from Python costs well under a
 * microsecond (ctypes costs several). Loaded by cosim/blocks/member_c.py, built on first use.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

/* ------------------------------------------------------------------ element-wise */
static void cm_apply(int code, const double *a, double *out, Py_ssize_t n) {
    switch (code) {
    case 0: for (Py_ssize_t i = 0; i < n; i++) out[i] = exp(a[i]); break;
    case 1: for (Py_ssize_t i = 0; i < n; i++) out[i] = cos(a[i]); break;
    case 2: for (Py_ssize_t i = 0; i < n; i++) out[i] = sin(a[i]); break;
    case 3: for (Py_ssize_t i = 0; i < n; i++) out[i] = tanh(a[i]); break;
    default: for (Py_ssize_t i = 0; i < n; i++) out[i] = sinh(a[i]); break;
    }
}

/* a ** p of Python floats for a >= 0 (or NaN): float_pow returns 1.0 for p == 0 and
 * otherwise pow(a, p) for these bases, which is what C99 pow gives as well. */
static void cm_pow(const double *a, double p, double *out, Py_ssize_t n) {
    for (Py_ssize_t i = 0; i < n; i++) out[i] = (p == 0.0) ? 1.0 : pow(a[i], p);
}

/* ------------------------------------------------------------------ paper 000 law */
#define NB_MAX 16  /* stages; the Python side falls back above it */
static const double NB_PI = 3.141592653589793;  /* math.pi */

/* Constants of controller.nussbaum_dsc shared by every member (see members.py). */
typedef struct {
    int n, nodes, comp, literal, smooth, nussbaum; /* nussbaum: 0 exp_cos, 1 sq_cos */
    double p_ft, eps_s, mu0, iota, o, beta, lam, sigma;
    const double *c2, *dc2, *neg_k2;  /* (nodes,) */
    const double *nn;                 /* (n,) 1 = stage has its RBF term */
    const double *tau;                /* (n - 1,) */
    /* per-member gains, each (n, N) row-major: [i * N + m] */
    const double *k, *c, *gamma, *kappa, *l, *inv2a2;
} NbConst;

typedef struct {
    double x[NB_MAX], xc[NB_MAX], q[NB_MAX], xi[NB_MAX], z[NB_MAX], v[NB_MAX], v3[NB_MAX], s2[NB_MAX];
    double abar[NB_MAX], nx[NB_MAX], alpha[NB_MAX], drive[NB_MAX];
    double theta, varpi;
    int err;  /* the first error Python's math would have raised (NB_OVERFLOW, NB_DOMAIN), else 0 */
} NbLaw;

/* Errors of the one-run law, in the terms of CPython's math module (math_1 of mathmodule.c):
 * math.exp of a finite argument whose result is infinite raises OverflowError("math range
 * error"); math.cos of an infinite argument (a NaN result from a non-NaN argument) raises
 * ValueError("math domain error"). The member-axis law goes on with inf / NaN (the master's
 * non-finite check then fails the member); the one-run law raises the first one, as the
 * Python law does. tanh never raises, and the powers here never overflow (0 < p < 1). */
#define NB_OVERFLOW 1
#define NB_DOMAIN 2

static double nb_exp(NbLaw *L, double a) {
    double r = exp(a);
    if (isinf(r) && isfinite(a) && !L->err) L->err = NB_OVERFLOW;
    return r;
}

static double nb_cos(NbLaw *L, double a) {
    double r = cos(a);
    if (isnan(r) && !isnan(a) && !L->err) L->err = NB_DOMAIN;
    return r;
}

static double nb_s2(const NbConst *C, NbLaw *L, const double *x, double v) {
    double zz = v * v, zs = v, total = 0.0;
    for (int k = 0; k < C->n; k++) {
        zz = zz + x[k] * x[k];
        zs = zs + x[k];
    }
    for (int j = 0; j < C->nodes; j++)
        total = total + nb_exp(L, C->neg_k2[j] * (zz - C->c2[j] * zs + C->dc2[j]));
    return total;
}

static double nb_ft(const NbConst *C, double v) {
    double mag = (C->p_ft == 0.0) ? 1.0 : pow(fabs(v), C->p_ft);
    if (C->smooth) return mag * tanh(v / C->eps_s);
    return v != 0.0 ? copysign(mag, v) : 0.0;
}

static double nb_nussbaum(const NbConst *C, NbLaw *L, double xi) {
    if (C->nussbaum == 0) {
        double e = nb_exp(L, xi * xi);  /* Python evaluates (and may raise at) exp first */
        return e * nb_cos(L, 0.5 * NB_PI * xi);
    }
    return xi * xi * nb_cos(L, xi);
}

/* One member's law: xp (n,), s (3n,), reference yd; m indexes the per-member gains. */
static void nb_law(const NbConst *C, long N, long m, const double *xp, const double *s, double yd, NbLaw *L) {
    int n = C->n, nf = n - 1;
    L->err = 0;
    for (int i = 0; i < n; i++) {
        L->x[i] = xp[i];
        L->q[i] = C->comp ? s[nf + i] : 0.0;
        L->xi[i] = s[nf + n + 1 + i];
    }
    for (int i = 0; i < nf; i++) L->xc[i] = s[i];
    L->theta = s[nf + n];
    L->z[0] = L->x[0] - yd;
    for (int i = 1; i < n; i++) L->z[i] = L->x[i] - L->xc[i - 1];
    for (int i = 0; i < n; i++) {
        L->v[i] = L->z[i] - L->q[i];
        L->v3[i] = L->v[i] * L->v[i] * L->v[i];
    }
    for (int i = 0; i < n; i++) L->s2[i] = C->nn[i] != 0.0 ? nb_s2(C, L, L->x, L->v[i]) : 0.0;
    for (int i = 0; i < n; i++) {
        long g = (long)i * N + m;
        L->abar[i] = (C->k[g] + 0.75) * L->v[i] + L->theta * C->inv2a2[g] * L->v3[i] * L->s2[i]
                     + C->c[g] * nb_ft(C, L->v[i]);
        L->nx[i] = nb_nussbaum(C, L, L->xi[i]);
        L->alpha[i] = L->nx[i] * L->abar[i];
        L->drive[i] = L->abar[i];
    }
    double robust = C->iota * tanh(L->v3[n - 1] * C->iota / C->o);
    if (C->literal) {
        double a_n = L->alpha[n - 1];
        L->varpi = -(1.0 + C->mu0) * (a_n * tanh(L->v3[n - 1] * a_n / C->o) + robust);
    } else {
        double ab = L->abar[n - 1];
        double wbar = (1.0 + C->mu0) * (ab * tanh(L->v3[n - 1] * ab / C->o) + robust);
        L->varpi = L->nx[n - 1] * wbar;
        L->drive[n - 1] = wbar;
    }
}

/* Outputs of N members, row m at out + m * so (row strides in doubles), 6n + 2 columns:
 * ports 0 [varpi, z(n), v(n), xi(n), N(n), alpha(n), q(n), theta];
 * ports 1 the block's port order [varpi, z, vc, xi, N, theta, alpha, q] (its bus columns).
 * Returns the first member's error (NbLaw.err) that had one, else 0. */
static int nb_output(const NbConst *C, long N, const double *xp, long sxp, const double *s, long ss,
               const double *yd, long syd, double *out, long so, int ports) {
    int n = C->n;
    long w = 6L * n + 2;
    NbLaw L;
    int err = 0;
    for (long m = 0; m < N; m++) {
        nb_law(C, N, m, xp + m * sxp, s + m * ss, yd[m * syd], &L);
        if (!err) err = L.err;
        double *o = out + m * so;
        const int shift = ports ? 1 : 0;  /* the ports' order has theta before alpha and q */
        o[0] = L.varpi;
        for (int i = 0; i < n; i++) {
            o[1 + i] = L.z[i];
            o[1 + n + i] = L.v[i];
            o[1 + 2 * n + i] = L.xi[i];
            o[1 + 3 * n + i] = L.nx[i];
            o[1 + 4 * n + shift + i] = L.alpha[i];
            o[1 + 5 * n + shift + i] = L.q[i];
        }
        o[ports ? 1 + 4 * n : w - 1] = L.theta;
    }
    return err;
}

/* dx/dt of member m (row s, inputs xp and yd) into o (3n); its law's error (NbLaw.err). */
static int nb_deriv_row(const NbConst *C, long N, long m, const double *xp, const double *s, double yd, double *o) {
    int n = C->n, nf = n - 1;
    long w = 3L * n;
    NbLaw L;
    nb_law(C, N, m, xp, s, yd, &L);
    for (long j = 0; j < w; j++) o[j] = 0.0;
    for (int i = 0; i < nf; i++) o[i] = (L.alpha[i] - L.xc[i]) / C->tau[i];
    if (C->comp) {
        for (int i = 0; i < n; i++) {
            long g = (long)i * N + m;
            double aq = fabs(L.q[i]);
            double pw = (C->beta == 0.0) ? 1.0 : pow(aq, C->beta);
            double dq = -C->kappa[g] * L.q[i] - C->l[g] * copysign(pw, L.q[i]);
            if (i < nf) dq = dq + ((L.xc[i] - L.alpha[i]) + L.q[i + 1]);
            o[nf + i] = dq;
        }
    }
    /* Python's sum() starts from the integer 0 */
    double th = 0.0;
    for (int i = 0; i < n; i++) {
        long g = (long)i * N + m;
        th = th + C->lam * C->inv2a2[g] * L.v3[i] * L.v3[i] * L.s2[i];
    }
    o[nf + n] = th - C->sigma * L.theta;
    for (int i = 0; i < n; i++) {
        long g = (long)i * N + m;
        o[nf + n + 1 + i] = C->gamma[g] * L.v3[i] * L.drive[i];
    }
    return L.err;
}

/* dx/dt of N members into d (N, 3n) contiguous; the first error, else 0. */
static int nb_derivatives(const NbConst *C, long N, const double *xp, long sxp, const double *s, long ss,
                    const double *yd, long syd, double *d) {
    long w = 3L * C->n;
    int err = 0;
    for (long m = 0; m < N; m++) {
        int e = nb_deriv_row(C, N, m, xp + m * sxp, s + m * ss, yd[m * syd], d + m * w);
        if (!err) err = e;
    }
    return err;
}

/* cosim.master.integrate.integrate of the N members' states x (rows, in place) over h[m] s
 * with `substeps` steps, the inputs held: the same operations in the same order per element
 * (dt = h / substeps; RK4: x + (0.5 * dt) * k1, ..., x + (dt / 6.0) * (((k1 + 2.0 * k2) + 2.0 * k3) + k4);
 * Euler: x + dt * f(x)). The law does not depend on t.
 * Only the first n_adv <= N rows are advanced (the rest are left as they are); N is the
 * member count the constants' per-member gains are laid out for.
 * strict (the one-run law): at the first stage whose law has an error, return it at once with
 * that member's row as it was before the substep, as the one-run integrator is left when a
 * derivative raises (each substep writes x only at its end). Otherwise every member is
 * advanced and the first error returned (the member-axis law goes on with inf / NaN). */
static int nb_integrate(const NbConst *C, long N, long n_adv, const double *xp, long sxp, double *x, long sx,
                        const double *yd, long syd, const double *h, long sh, long substeps, int euler, int strict) {
    long w = 3L * C->n;
    double k1[3 * NB_MAX], k2[3 * NB_MAX], k3[3 * NB_MAX], k4[3 * NB_MAX], y[3 * NB_MAX];
    int err = 0, e;
#define NB_STAGE(call) do { e = (call); if (e) { if (strict) return e; if (!err) err = e; } } while (0)
    for (long m = 0; m < n_adv; m++) {
        double *xm = x + m * sx;
        const double *xpm = xp + m * sxp;
        double ydm = yd[m * syd];
        double dt = h[m * sh] / (double)substeps;
        for (long i = 0; i < substeps; i++) {
            if (euler) {
                NB_STAGE(nb_deriv_row(C, N, m, xpm, xm, ydm, k1));
                for (long j = 0; j < w; j++) xm[j] = xm[j] + dt * k1[j];
                continue;
            }
            double half = 0.5 * dt, sixth = dt / 6.0;
            NB_STAGE(nb_deriv_row(C, N, m, xpm, xm, ydm, k1));
            for (long j = 0; j < w; j++) y[j] = xm[j] + half * k1[j];
            NB_STAGE(nb_deriv_row(C, N, m, xpm, y, ydm, k2));
            for (long j = 0; j < w; j++) y[j] = xm[j] + half * k2[j];
            NB_STAGE(nb_deriv_row(C, N, m, xpm, y, ydm, k3));
            for (long j = 0; j < w; j++) y[j] = xm[j] + dt * k3[j];
            NB_STAGE(nb_deriv_row(C, N, m, xpm, y, ydm, k4));
            for (long j = 0; j < w; j++) xm[j] = xm[j] + sixth * (((k1[j] + 2.0 * k2[j]) + 2.0 * k3[j]) + k4[j]);
        }
    }
#undef NB_STAGE
    return err;
}

/* ------------------------------------------------------------------ Python entry points */
/* A float64 array with contiguous rows: its address and row stride in doubles. */
static int get_rows(PyObject *obj, Py_buffer *view, const double **ptr, long *stride, long n_rows, int writable) {
    int flags = PyBUF_STRIDES | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, view, flags) < 0) return -1;
    if (view->itemsize != 8 || view->format == NULL || strcmp(view->format, "d") != 0 || view->ndim < 1
        || view->ndim > 2 || view->shape[0] < n_rows || view->strides[0] % 8
        || (view->ndim == 2 && view->shape[1] > 1 && view->strides[1] != 8)) {
        PyBuffer_Release(view);
        PyErr_SetString(PyExc_ValueError, "member_math: expected float64 rows, contiguous within a row");
        return -1;
    }
    *ptr = (const double *)view->buf;
    *stride = (long)(view->strides[0] / 8);
    return 0;
}

static PyObject *py_apply(PyObject *self, PyObject *args) {
    int code;
    Py_buffer a, out;
    if (!PyArg_ParseTuple(args, "iy*w*", &code, &a, &out)) return NULL;
    if (a.len != out.len) {
        PyBuffer_Release(&a); PyBuffer_Release(&out);
        PyErr_SetString(PyExc_ValueError, "member_math.apply: sizes differ");
        return NULL;
    }
    cm_apply(code, (const double *)a.buf, (double *)out.buf, a.len / 8);
    PyBuffer_Release(&a); PyBuffer_Release(&out);
    Py_RETURN_NONE;
}

static PyObject *py_power(PyObject *self, PyObject *args) {
    double p;
    Py_buffer a, out;
    if (!PyArg_ParseTuple(args, "y*dw*", &a, &p, &out)) return NULL;
    if (a.len != out.len) {
        PyBuffer_Release(&a); PyBuffer_Release(&out);
        PyErr_SetString(PyExc_ValueError, "member_math.power: sizes differ");
        return NULL;
    }
    cm_pow((const double *)a.buf, p, (double *)out.buf, a.len / 8);
    PyBuffer_Release(&a); PyBuffer_Release(&out);
    Py_RETURN_NONE;
}

/* nb_law(which, consts, N, xp, s, yd, out) -> int: which 0 = outputs, 1 = derivatives, 2 = outputs
 * in port order into rows of any stride (the block's columns of the bus). Returns the first
 * member's law error (NB_OVERFLOW, NB_DOMAIN), else 0. With N = 1 out may also be 1-D (width,). */
static PyObject *py_nb_law(PyObject *self, PyObject *args) {
    int which;
    long N, sxp, ss, syd, sout;
    Py_buffer cst, bxp, bs, byd, bout;
    PyObject *oxp, *os_, *oyd, *oout;
    const double *xp, *s, *yd, *out;
    if (!PyArg_ParseTuple(args, "iy*lOOOO", &which, &cst, &N, &oxp, &os_, &oyd, &oout)) return NULL;
    if (cst.len != (Py_ssize_t)sizeof(NbConst)) {
        PyBuffer_Release(&cst);
        PyErr_SetString(PyExc_ValueError, "member_math.nb_law: bad constants");
        return NULL;
    }
    const NbConst *C = (const NbConst *)cst.buf;
    if (C->n < 1 || C->n > NB_MAX) {
        PyBuffer_Release(&cst);
        PyErr_SetString(PyExc_ValueError, "member_math.nb_law: too many stages");
        return NULL;
    }
    if (get_rows(oxp, &bxp, &xp, &sxp, N, 0) < 0) { PyBuffer_Release(&cst); return NULL; }
    if (get_rows(os_, &bs, &s, &ss, N, 0) < 0) { PyBuffer_Release(&cst); PyBuffer_Release(&bxp); return NULL; }
    if (get_rows(oyd, &byd, &yd, &syd, N, 0) < 0) {
        PyBuffer_Release(&cst); PyBuffer_Release(&bxp); PyBuffer_Release(&bs); return NULL;
    }
    if (get_rows(oout, &bout, &out, &sout, N, 1) < 0) {
        PyBuffer_Release(&cst); PyBuffer_Release(&bxp); PyBuffer_Release(&bs); PyBuffer_Release(&byd); return NULL;
    }
    long want = which == 1 ? 3L * C->n : 6L * C->n + 2;
    int err = 0;
    if (bout.ndim == 1 && N == 1 && bout.shape[0] == want) sout = want;  /* one row */
    if ((bout.ndim == 2 && bout.shape[1] != want) || (bout.ndim == 1 && sout != want) ||
        (which != 2 && sout != want)) {
        PyErr_SetString(PyExc_ValueError, "member_math.nb_law: output must be (N, width), C-contiguous rows");
    } else if (which != 1) {
        err = nb_output(C, N, xp, sxp, s, ss, yd, syd, (double *)out, sout, which == 2);
    } else {
        err = nb_derivatives(C, N, xp, sxp, s, ss, yd, syd, (double *)out);
    }
    PyBuffer_Release(&cst); PyBuffer_Release(&bxp); PyBuffer_Release(&bs); PyBuffer_Release(&byd);
    PyBuffer_Release(&bout);
    if (PyErr_Occurred()) return NULL;
    return PyLong_FromLong(err);
}

/* nb_integrate(consts, N, xp, x, yd, h, substeps, euler, strict[, n_adv]) -> int: x (N, 3n)
 * advanced in place, its first n_adv rows only where n_adv is given (0 <= n_adv <= N; default N);
 * the law's first error, else 0 (strict: see nb_integrate). With N = 1 x may be 1-D. */
static PyObject *py_nb_integrate(PyObject *self, PyObject *args) {
    long N, substeps, sxp, sx, syd, sh, n_adv = -1;
    int euler, strict, err = 0;
    Py_buffer cst, bxp, bx, byd, bh;
    PyObject *oxp, *ox, *oyd, *oh;
    const double *xp, *x, *yd, *h;
    if (!PyArg_ParseTuple(args, "y*lOOOOlii|l", &cst, &N, &oxp, &ox, &oyd, &oh, &substeps, &euler, &strict,
                          &n_adv))
        return NULL;
    if (n_adv < 0) n_adv = N;
    if (cst.len != (Py_ssize_t)sizeof(NbConst) || ((const NbConst *)cst.buf)->n < 1
        || ((const NbConst *)cst.buf)->n > NB_MAX || substeps < 1 || n_adv > N) {
        PyBuffer_Release(&cst);
        PyErr_SetString(PyExc_ValueError, "member_math.nb_integrate: bad constants, substeps or row count");
        return NULL;
    }
    const NbConst *C = (const NbConst *)cst.buf;
    if (get_rows(oxp, &bxp, &xp, &sxp, N, 0) < 0) { PyBuffer_Release(&cst); return NULL; }
    if (get_rows(ox, &bx, &x, &sx, N, 1) < 0) { PyBuffer_Release(&cst); PyBuffer_Release(&bxp); return NULL; }
    if (get_rows(oyd, &byd, &yd, &syd, N, 0) < 0) {
        PyBuffer_Release(&cst); PyBuffer_Release(&bxp); PyBuffer_Release(&bx); return NULL;
    }
    if (get_rows(oh, &bh, &h, &sh, N, 0) < 0) {
        PyBuffer_Release(&cst); PyBuffer_Release(&bxp); PyBuffer_Release(&bx); PyBuffer_Release(&byd); return NULL;
    }
    if (bx.ndim == 1 && N == 1 && bx.shape[0] == 3L * C->n) sx = 3L * C->n;  /* one row */
    if ((bx.ndim == 2 && bx.shape[1] != 3L * C->n) || (bx.ndim == 1 && sx != 3L * C->n)) {
        PyErr_SetString(PyExc_ValueError, "member_math.nb_integrate: x must be (N, 3n)");
    } else {
        err = nb_integrate(C, N, n_adv, xp, sxp, (double *)x, sx, yd, syd, h, sh, substeps, euler, strict);
    }
    PyBuffer_Release(&cst); PyBuffer_Release(&bxp); PyBuffer_Release(&bx); PyBuffer_Release(&byd);
    PyBuffer_Release(&bh);
    if (PyErr_Occurred()) return NULL;
    return PyLong_FromLong(err);
}

/* ------------------------------------------------------------------ trigger.relative_csch */
/* The condition of trigger.relative_csch for N members of a scalar signal, as the one-run
 * condition computes it: |u - held| - (mu0 |held| + mu1 csch(shift + zz / z0)), csch(x) = 0 for
 * x > 700, else 1 / sinh(x) (math.sinh); zz = z'z of each member (computed by the caller). */
static void csch_condition(long N, const double *u, long su, const double *held, long sh, const double *zz,
                           long sz, double mu0, double mu1, double shift, double z0, double *out, long so) {
    for (long m = 0; m < N; m++) {
        double x = shift + zz[m * sz] / z0;
        double c = x > 700.0 ? 0.0 : 1.0 / sinh(x);
        double h = held[m * sh];
        out[m * so] = fabs(u[m * su] - h) - (mu0 * fabs(h) + mu1 * c);
    }
}

/* csch_condition(u, held, zz, mu0, mu1, shift, z0, out): u, held (N, 1) or (N,) rows, zz (N,), out (N,). */
static PyObject *py_csch_condition(PyObject *self, PyObject *args) {
    double mu0, mu1, shift, z0;
    long su, sh, sz, so;
    Py_buffer bu, bh, bz, bo;
    PyObject *ou, *oh, *oz, *oo;
    const double *u, *held, *zz, *out;
    if (!PyArg_ParseTuple(args, "OOOddddO", &ou, &oh, &oz, &mu0, &mu1, &shift, &z0, &oo)) return NULL;
    if (get_rows(oo, &bo, &out, &so, 0, 1) < 0) return NULL;
    long N = (long)bo.shape[0];
    if (get_rows(ou, &bu, &u, &su, N, 0) < 0) { PyBuffer_Release(&bo); return NULL; }
    if (get_rows(oh, &bh, &held, &sh, N, 0) < 0) { PyBuffer_Release(&bo); PyBuffer_Release(&bu); return NULL; }
    if (get_rows(oz, &bz, &zz, &sz, N, 0) < 0) {
        PyBuffer_Release(&bo); PyBuffer_Release(&bu); PyBuffer_Release(&bh); return NULL;
    }
    if ((bu.ndim == 2 && bu.shape[1] != 1) || (bh.ndim == 2 && bh.shape[1] != 1) || bz.ndim != 1 || bo.ndim != 1) {
        PyErr_SetString(PyExc_ValueError, "member_math.csch_condition: u, held (N, 1), zz and out (N,)");
    } else {
        csch_condition(N, u, su, held, sh, zz, sz, mu0, mu1, shift, z0, (double *)out, so);
    }
    PyBuffer_Release(&bo); PyBuffer_Release(&bu); PyBuffer_Release(&bh); PyBuffer_Release(&bz);
    if (PyErr_Occurred()) return NULL;
    Py_RETURN_NONE;
}

/* ------------------------------------------------------------------ threshold triggers */
/* The conditions of trigger.send_on_delta (relative 0: |u - held| - a) and
 * trigger.relative_threshold (relative 1: |u - held| - (a |held| + b)) for N members of a
 * scalar signal, in the one-run expression order. */
static void threshold_condition(long N, int relative, const double *u, long su, const double *held, long sh,
                                double a, double b, double *out, long so) {
    for (long m = 0; m < N; m++) {
        double h = held[m * sh];
        double e = fabs(u[m * su] - h);
        out[m * so] = relative ? e - (a * fabs(h) + b) : e - a;
    }
}

/* threshold_condition(relative, u, held, a, b, out): u, held (N, 1) or (N,) rows, out (N,). */
static PyObject *py_threshold_condition(PyObject *self, PyObject *args) {
    int relative;
    double a, b;
    long su, sh, so;
    Py_buffer bu, bh, bo;
    PyObject *ou, *oh, *oo;
    const double *u, *held, *out;
    if (!PyArg_ParseTuple(args, "iOOddO", &relative, &ou, &oh, &a, &b, &oo)) return NULL;
    if (get_rows(oo, &bo, &out, &so, 0, 1) < 0) return NULL;
    long N = (long)bo.shape[0];
    if (get_rows(ou, &bu, &u, &su, N, 0) < 0) { PyBuffer_Release(&bo); return NULL; }
    if (get_rows(oh, &bh, &held, &sh, N, 0) < 0) { PyBuffer_Release(&bo); PyBuffer_Release(&bu); return NULL; }
    if ((bu.ndim == 2 && bu.shape[1] != 1) || (bh.ndim == 2 && bh.shape[1] != 1) || bo.ndim != 1) {
        PyErr_SetString(PyExc_ValueError, "member_math.threshold_condition: u, held (N, 1), out (N,)");
    } else {
        threshold_condition(N, relative, u, su, held, sh, a, b, (double *)out, so);
    }
    PyBuffer_Release(&bo); PyBuffer_Release(&bu); PyBuffer_Release(&bh);
    if (PyErr_Occurred()) return NULL;
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"apply", py_apply, METH_VARARGS, "apply(code, a, out): libm function `code` of every element"},
    {"power", py_power, METH_VARARGS, "power(a, p, out): a ** p of every element (a >= 0)"},
    {"nb_law", py_nb_law, METH_VARARGS, "nb_law(which, consts, N, xp, s, yd, out) -> error code: paper-000 law"},
    {"nb_integrate", py_nb_integrate, METH_VARARGS,
     "nb_integrate(consts, N, xp, x, yd, h, substeps, euler, strict[, n_adv]) -> error code: the law's states (the first n_adv rows) advanced in place"},
    {"threshold_condition", py_threshold_condition, METH_VARARGS,
     "threshold_condition(relative, u, held, a, b, out): send_on_delta / relative_threshold, scalar signal"},
    {"csch_condition", py_csch_condition, METH_VARARGS,
     "csch_condition(u, held, zz, mu0, mu1, shift, z0, out): trigger.relative_csch's condition, scalar signal"},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_member_math", NULL, -1, methods};

PyMODINIT_FUNC PyInit__member_math(void) { return PyModule_Create(&module); }
