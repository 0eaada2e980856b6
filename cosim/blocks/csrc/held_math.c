/* Held integrators of one-run blocks (Block.held_integrator): a block's continuous state
 * advanced over one communication step, inputs held, in one call, with the arithmetic of
 * cosim.master.integrate.integrate (classical RK4 or explicit Euler, substeps).
 *
 * Every + - * / here is the IEEE 754 operation the Python law performs, in the same order
 * (built with -std=c99 -ffp-contract=off, no -ffast-math: no contraction into FMA). The
 * matrix products the Python law makes through numpy's BLAS (ndarray.dot: cblas_dgemv for a
 * C-contiguous matrix by a vector, cblas_ddot for two vectors) are made here by the very same
 * BLAS functions, called through pointers the caller takes from numpy's own BLAS library
 * (cosim.blocks.held_c), with the arguments numpy passes: whatever that BLAS does (FMA or
 * not, blocking), the doubles are the same.
 *
 *   reference.ode, family linear:   d' = S d                      (ref_linear)
 *   observer.nn_fault, n = 2, m = 1, g constant (obs_pair):
 *       xhat'   = f(xhat) + g (u - uf_hat) + A (x - xhat)
 *       uf_hat' = gain (g' e - c r mu),  e = xhat - x (or xhat - d)
 *     with f the model affine2's in C, or any model's f_pair (a Python callable on two
 *     floats) called back: then the law raises what f_pair raises, at the same stage.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdint.h>
#include <string.h>

/* numpy's scipy-openblas64 is ILP64: 64-bit integer arguments; the enums are C ints */
typedef int64_t blasint;
typedef void (*dgemv_fn)(int order, int trans, blasint m, blasint n, double alpha, const double *a,
                         blasint lda, const double *x, blasint incx, double beta, double *y, blasint incy);
typedef double (*ddot_fn)(blasint n, const double *x, blasint incx, const double *y, blasint incy);

enum { ROW_MAJOR = 101, NO_TRANS = 111 };
#define HELD_NMAX 64

/* A.dot(v, out) as numpy makes it for a C-contiguous (m, n) A (n > 1 columns) and a 1-D v
 * of stride incx: out zeroed, then cblas_dgemv(RowMajor, NoTrans, m, n, 1, A, n, v, incx, 0, out, 1). */
static void np_gemv(dgemv_fn gemv, long m, long n, const double *A, const double *v, long incx, double *out) {
    memset(out, 0, (size_t)m * sizeof(double));
    gemv(ROW_MAJOR, NO_TRANS, m, n, 1.0, A, n > 1 ? n : 1, v, incx, 0.0, out, 1);
}

/* a.dot(b) of two 1-D vectors as numpy makes it (DOUBLE_dot): 0.0 + cblas_ddot(...). */
static double np_dot(ddot_fn dot, long n, const double *a, long inca, const double *b, long incb) {
    double sum = 0.0;
    sum += dot(n, a, inca, b, incb);
    return sum;
}

/* ------------------------------------------------------------------ reference.ode, linear */
typedef struct {
    double *x;          /* the block's state d, n contiguous doubles */
    const double *S;    /* (n, n), C-contiguous */
    long n;
    void *gemv;         /* dgemv_fn */
    long euler;         /* 1: explicit Euler, 0: RK4 */
} RefLinear;

/* RK4 / Euler of d' = S d over h s with `substeps` steps, in place (the stage loop's order). */
static void ref_linear(const RefLinear *C, double h, long substeps) {
    int euler = C->euler != 0;
    long n = C->n;
    dgemv_fn gemv = (dgemv_fn)C->gemv;
    double *x = C->x;
    double k1[HELD_NMAX], k2[HELD_NMAX], k3[HELD_NMAX], k4[HELD_NMAX], xs[HELD_NMAX];
    double dt = h / (double)substeps;
    double half = 0.5 * dt, sixth = dt / 6.0;
    for (long i = 0; i < substeps; i++) {
        np_gemv(gemv, n, n, C->S, x, 1, k1);
        if (euler) {
            for (long j = 0; j < n; j++) x[j] = x[j] + dt * k1[j];
            continue;
        }
        for (long j = 0; j < n; j++) xs[j] = x[j] + half * k1[j];
        np_gemv(gemv, n, n, C->S, xs, 1, k2);
        for (long j = 0; j < n; j++) xs[j] = x[j] + half * k2[j];
        np_gemv(gemv, n, n, C->S, xs, 1, k3);
        for (long j = 0; j < n; j++) xs[j] = x[j] + dt * k3[j];
        np_gemv(gemv, n, n, C->S, xs, 1, k4);
        for (long j = 0; j < n; j++) x[j] = x[j] + sixth * (((k1[j] + 2.0 * k2[j]) + 2.0 * k3[j]) + k4[j]);
    }
}

/* ------------------------------------------------------------------ observer.nn_fault, n = 2, m = 1 */
typedef struct {
    double *x;                    /* the block's state [xhat0, xhat1, uf_hat], contiguous */
    const double *in_x, *in_u, *in_mu, *in_ref;   /* input views (1-D, contiguous) */
    const double *A;              /* observer gain, (2, 2) C-contiguous */
    const double *g_col;          /* g[:, 0] */
    long g_inc;                   /* its stride in doubles */
    double g0, g1, gain, c, r;    /* g entries, sign * Theta, 2 (or 0: mu_term), R[0, 0] */
    double *v, *av, *e;           /* the Python law's work vectors (2 each) */
    void *gemv, *dot;             /* dgemv_fn, ddot_fn */
    void *f_pair;                 /* NULL: affine2's f in C; else the model's f_pair (PyObject *, borrowed) */
    long euler;                   /* 1: explicit Euler, 0: RK4 */
} ObsPair;

/* The held inputs of one step (rates_pair: u, x, the reference of e and c (R @ mu)). */
typedef struct { double u, x0, x1, r0, r1, crm; } ObsHeld;

/* f(xhat): affine2's f_pair (cosim.blocks.models.affine) in C, or the model's f_pair called
 * back (its two results as doubles). -1 with the Python exception set where it raises. */
static int obs_f(const ObsPair *C, double xh0, double xh1, double *f0, double *f1) {
    if (C->f_pair == NULL) {
        *f0 = -0.5 * xh0 + xh1 * (1.0 + 0.5 * xh1 * xh1);
        *f1 = -0.8 * (xh0 + xh1) + 0.5 * xh1 * (1.0 - 0.3 * xh1 * xh1);
        return 0;
    }
    PyObject *a = PyFloat_FromDouble(xh0), *b = a ? PyFloat_FromDouble(xh1) : NULL;
    PyObject *r = NULL;
    if (b != NULL) {
        PyObject *args[2] = {a, b};
        r = PyObject_Vectorcall((PyObject *)C->f_pair, args, 2, NULL);
    }
    Py_XDECREF(a);
    Py_XDECREF(b);
    if (r == NULL) return -1;
    /* the law unpacks two values: f0, f1 = f_pair(...) */
    PyObject *seq = PySequence_Fast(r, "cannot unpack non-iterable f_pair result");
    Py_DECREF(r);
    if (seq == NULL) return -1;
    if (PySequence_Fast_GET_SIZE(seq) != 2) {
        Py_DECREF(seq);
        PyErr_SetString(PyExc_ValueError, "f_pair must return two values");
        return -1;
    }
    PyObject *r0 = PySequence_Fast_GET_ITEM(seq, 0), *r1 = PySequence_Fast_GET_ITEM(seq, 1);
    if (!PyFloat_Check(r0) || !PyFloat_Check(r1)) {  /* float or numpy.float64: double arithmetic */
        Py_DECREF(seq);
        PyErr_SetString(PyExc_TypeError, "f_pair must return floats");
        return -1;
    }
    *f0 = PyFloat_AS_DOUBLE(r0);
    *f1 = PyFloat_AS_DOUBLE(r1);
    Py_DECREF(seq);
    return 0;
}

/* dx/dt of the observer at state s (rates_pair_held); -1 where f raises. */
static int obs_rates(const ObsPair *C, const ObsHeld *in, const double *s, double *out) {
    double xh0 = s[0], xh1 = s[1], ufh = s[2];
    double f0, f1;
    if (obs_f(C, xh0, xh1, &f0, &f1) < 0) return -1;
    double w = in->u - ufh;
    double *v = C->v, *av = C->av, *e = C->e;
    v[0] = in->x0 - xh0;
    v[1] = in->x1 - xh1;
    np_gemv((dgemv_fn)C->gemv, 2, 2, C->A, v, 1, av);
    double a0 = av[0], a1 = av[1];
    out[0] = f0 + (0.0 + C->g0 * w) + a0;
    out[1] = f1 + (0.0 + C->g1 * w) + a1;
    e[0] = xh0 - in->r0;
    e[1] = xh1 - in->r1;
    double ge = np_dot((ddot_fn)C->dot, 2, C->g_col, C->g_inc, e, 1);
    out[2] = C->gain * (ge - in->crm);
    return 0;
}

/* The observer over h s; -1 where f raises (x then as the stage loop leaves it: the
 * substeps before the failing one applied). */
static int obs_pair(const ObsPair *C, double h, long substeps) {
    int euler = C->euler != 0;
    ObsHeld in;
    in.u = C->in_u[0];
    in.x0 = C->in_x[0];
    in.x1 = C->in_x[1];
    in.r0 = C->in_ref[0];
    in.r1 = C->in_ref[1];
    in.crm = C->c * (0.0 + C->r * C->in_mu[0]);
    double *x = C->x;
    double k1[3], k2[3], k3[3], k4[3], xs[3];
    double dt = h / (double)substeps;
    double half = 0.5 * dt, sixth = dt / 6.0;
    for (long i = 0; i < substeps; i++) {
        if (obs_rates(C, &in, x, k1) < 0) return -1;
        if (euler) {
            for (int j = 0; j < 3; j++) x[j] = x[j] + dt * k1[j];
            continue;
        }
        for (int j = 0; j < 3; j++) xs[j] = x[j] + half * k1[j];
        if (obs_rates(C, &in, xs, k2) < 0) return -1;
        for (int j = 0; j < 3; j++) xs[j] = x[j] + half * k2[j];
        if (obs_rates(C, &in, xs, k3) < 0) return -1;
        for (int j = 0; j < 3; j++) xs[j] = x[j] + dt * k3[j];
        if (obs_rates(C, &in, xs, k4) < 0) return -1;
        for (int j = 0; j < 3; j++) x[j] = x[j] + sixth * (((k1[j] + 2.0 * k2[j]) + 2.0 * k3[j]) + k4[j]);
    }
    return 0;
}

/* ------------------------------------------------------------------ Python entry points */
static int get_const(Py_buffer *cst, Py_ssize_t size, const char *what) {
    if (cst->len != size) {
        PyBuffer_Release(cst);
        PyErr_Format(PyExc_ValueError, "held_math.%s: constants of %zd bytes, expected %zd", what, cst->len, size);
        return -1;
    }
    return 0;
}

/* The arguments (consts, t, h, substeps) of a held integrator: the constants' buffer (of
 * `size` bytes; released by the caller), h (s) and substeps (>= 1); -1 with an exception set. */
static int held_args(PyObject *const *args, Py_ssize_t nargs, Py_ssize_t size, const char *what,
                     Py_buffer *cst, double *h, long *substeps) {
    if (nargs != 4) {
        PyErr_Format(PyExc_TypeError, "held_math.%s(consts, t, h, substeps)", what);
        return -1;
    }
    *h = PyFloat_AsDouble(args[2]);
    *substeps = PyLong_AsLong(args[3]);
    if (PyErr_Occurred()) return -1;
    if (PyObject_GetBuffer(args[0], cst, PyBUF_SIMPLE) < 0) return -1;
    if (get_const(cst, size, what) < 0) return -1;
    if (*substeps < 1) {
        PyBuffer_Release(cst);
        PyErr_Format(PyExc_ValueError, "held_math.%s: substeps must be >= 1", what);
        return -1;
    }
    return 0;
}

/* ref_linear(consts, t, h, substeps): the state over [t, t + h] (phi does not depend on t) */
static PyObject *py_ref_linear(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    Py_buffer cst;
    double h;
    long substeps;
    if (held_args(args, nargs, (Py_ssize_t)sizeof(RefLinear), "ref_linear", &cst, &h, &substeps) < 0) return NULL;
    const RefLinear *C = (const RefLinear *)cst.buf;
    if (C->n < 1 || C->n > HELD_NMAX) {
        PyBuffer_Release(&cst);
        PyErr_SetString(PyExc_ValueError, "held_math.ref_linear: bad size");
        return NULL;
    }
    ref_linear(C, h, substeps);
    PyBuffer_Release(&cst);
    Py_RETURN_NONE;
}

/* obs_pair(consts, t, h, substeps): the state over [t, t + h] (the law does not depend on t) */
static PyObject *py_obs_pair(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    Py_buffer cst;
    double h;
    long substeps;
    if (held_args(args, nargs, (Py_ssize_t)sizeof(ObsPair), "obs_pair", &cst, &h, &substeps) < 0) return NULL;
    int err = obs_pair((const ObsPair *)cst.buf, h, substeps);
    PyBuffer_Release(&cst);
    if (err < 0) return NULL;
    Py_RETURN_NONE;
}

/* gemv(gemv_addr, A, v, out) and dot(dot_addr, a, b) -> float: numpy's products through the
 * pointers, for the check that they are numpy's (cosim.blocks.held_c.numpy_blas). */
static PyObject *py_gemv(PyObject *self, PyObject *args) {
    unsigned long long addr;
    long m, n;
    Py_buffer a, v, out;
    if (!PyArg_ParseTuple(args, "Klly*y*w*", &addr, &m, &n, &a, &v, &out)) return NULL;
    if (a.len != (Py_ssize_t)(m * n * 8) || v.len != (Py_ssize_t)(n * 8) || out.len != (Py_ssize_t)(m * 8)) {
        PyErr_SetString(PyExc_ValueError, "held_math.gemv: sizes differ");
    } else {
        np_gemv((dgemv_fn)(uintptr_t)addr, m, n, (const double *)a.buf, (const double *)v.buf, 1,
                (double *)out.buf);
    }
    PyBuffer_Release(&a); PyBuffer_Release(&v); PyBuffer_Release(&out);
    if (PyErr_Occurred()) return NULL;
    Py_RETURN_NONE;
}

static PyObject *py_dot(PyObject *self, PyObject *args) {
    unsigned long long addr;
    Py_buffer a, b;
    double r = 0.0;
    if (!PyArg_ParseTuple(args, "Ky*y*", &addr, &a, &b)) return NULL;
    if (a.len != b.len) {
        PyErr_SetString(PyExc_ValueError, "held_math.dot: sizes differ");
    } else {
        r = np_dot((ddot_fn)(uintptr_t)addr, (long)(a.len / 8), (const double *)a.buf, 1, (const double *)b.buf, 1);
    }
    PyBuffer_Release(&a); PyBuffer_Release(&b);
    if (PyErr_Occurred()) return NULL;
    return PyFloat_FromDouble(r);
}

static PyObject *py_sizes(PyObject *self, PyObject *args) {
    return Py_BuildValue("nn", (Py_ssize_t)sizeof(RefLinear), (Py_ssize_t)sizeof(ObsPair));
}

static PyMethodDef methods[] = {
    {"ref_linear", (PyCFunction)(void (*)(void))py_ref_linear, METH_FASTCALL,
     "ref_linear(consts, t, h, substeps): d' = S d over [t, t + h]"},
    {"obs_pair", (PyCFunction)(void (*)(void))py_obs_pair, METH_FASTCALL,
     "obs_pair(consts, t, h, substeps): the observer over [t, t + h]"},
    {"gemv", py_gemv, METH_VARARGS, "gemv(addr, m, n, A, v, out): A.dot(v, out) through the dgemv at addr"},
    {"dot", py_dot, METH_VARARGS, "dot(addr, a, b) -> float: a.dot(b) through the ddot at addr"},
    {"sizes", py_sizes, METH_NOARGS, "sizes() -> (sizeof RefLinear, sizeof ObsPair)"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_held_math", NULL, -1, methods};

PyMODINIT_FUNC PyInit__held_math(void) { return PyModule_Create(&module); }
