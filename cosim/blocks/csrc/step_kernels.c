/* Small per-step operations of the one-run master as C callables (a call costs well under
 * a tenth of a microsecond, a numpy call on a few elements half a microsecond or more).
 *
 * A Kernel is called as k() or k(t) (t ignored) and does one of:
 *   GATHER   dst[i] = src[idx[i]]                       (np.take(src, idx, out=dst))
 *   SCATTER  dst[pos[i]] = src[idx[i]]                  (dst[pos] = src[idx])
 *   SUM2     y[i] = a[i] * s + b[i]   or   a[i] * s - b[i]  (block sum, two summands)
 *   COPY     dst[i] = src[i]                            (dst[:] = src)
 *   COPY_GEMV  dst[i] = src[i], then out2 = A.dot(src) as numpy makes it for a C-contiguous
 *            (m, n) A: out2 zeroed, cblas_dgemv(RowMajor, NoTrans, m, n, 1, A, n, src, 1, 0,
 *            out2, 1) through the address of numpy's own dgemv (cosim.blocks.held_c)
 *   SEQ      the kernels of a tuple, one after the other (sequence(kernels))
 * Every + - * is the IEEE 754 operation Python performs on floats (-ffp-contract=off).
 * A Kernel keeps a reference to the arrays it points to (``keep``).
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

enum { K_GATHER = 0, K_SCATTER = 1, K_SUM2 = 2, K_COPY = 3, K_COPY_GEMV = 4, K_SEQ = 5 };

/* numpy's scipy-openblas64 dgemv (ILP64) */
typedef void (*dgemv_fn)(int order, int trans, int64_t m, int64_t n, double alpha, const double *a,
                         int64_t lda, const double *x, int64_t incx, double beta, double *y, int64_t incy);

typedef struct {
    PyObject_HEAD
    vectorcallfunc vectorcall;
    int code;
    int plus;
    Py_ssize_t n;
    double *dst;
    const double *src, *b;
    const Py_ssize_t *idx, *pos;
    double s;
    dgemv_fn gemv;
    const double *A;
    double *out2;
    Py_ssize_t m;
    PyObject *keep;
} Kernel;

static PyTypeObject KernelType;

static void kernel_run(const Kernel *k) {
    Py_ssize_t n = k->n;
    double *dst = k->dst;
    const double *src = k->src;
    switch (k->code) {
    case K_GATHER: {
        const Py_ssize_t *idx = k->idx;
        for (Py_ssize_t i = 0; i < n; i++) dst[i] = src[idx[i]];
        break;
    }
    case K_SCATTER: {
        const Py_ssize_t *idx = k->idx, *pos = k->pos;
        for (Py_ssize_t i = 0; i < n; i++) dst[pos[i]] = src[idx[i]];
        break;
    }
    case K_SUM2: {
        const double *b = k->b;
        double s = k->s;
        if (k->plus) {
            for (Py_ssize_t i = 0; i < n; i++) dst[i] = src[i] * s + b[i];
        } else {
            for (Py_ssize_t i = 0; i < n; i++) dst[i] = src[i] * s - b[i];
        }
        break;
    }
    case K_COPY:
    case K_COPY_GEMV: {
        for (Py_ssize_t i = 0; i < n; i++) dst[i] = src[i];
        if (k->code == K_COPY_GEMV) {
            memset(k->out2, 0, (size_t)k->m * sizeof(double));
            k->gemv(101, 111, k->m, n, 1.0, k->A, n > 1 ? n : 1, src, 1, 0.0, k->out2, 1);
        }
        break;
    }
    case K_SEQ: {  /* keep: a tuple of Kernels (checked by sequence()) */
        for (Py_ssize_t i = 0; i < n; i++) kernel_run((const Kernel *)PyTuple_GET_ITEM(k->keep, i));
        break;
    }
    }
}

static PyObject *kernel_vectorcall(PyObject *self, PyObject *const *args, size_t nargsf, PyObject *kwnames) {
    Py_ssize_t nargs = PyVectorcall_NARGS(nargsf);
    if (nargs > 1 || (kwnames != NULL && PyTuple_GET_SIZE(kwnames))) {
        PyErr_SetString(PyExc_TypeError, "Kernel takes at most one positional argument (t)");
        return NULL;
    }
    kernel_run((const Kernel *)self);
    Py_RETURN_NONE;
}

static void kernel_dealloc(Kernel *self) {
    Py_XDECREF(self->keep);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

/* Kernel(code, n, dst, src, b, idx, pos, s, plus, keep[, gemv, A, out2, m]): addresses as
 * ints (0 for none). */
static PyObject *kernel_new(PyTypeObject *type, PyObject *args, PyObject *kwds) {
    int code, plus;
    Py_ssize_t n, m = 0;
    unsigned long long dst, src, b, idx, pos, gemv = 0, A = 0, out2 = 0;
    double s;
    PyObject *keep;
    if (!PyArg_ParseTuple(args, "inKKKKKdiO|KKKn", &code, &n, &dst, &src, &b, &idx, &pos, &s, &plus, &keep,
                          &gemv, &A, &out2, &m))
        return NULL;
    if (code < K_GATHER || code > K_COPY_GEMV || n < 0 || !dst || !src || (code == K_SUM2 && !b)
        || ((code == K_GATHER || code == K_SCATTER) && !idx) || (code == K_SCATTER && !pos)
        || (code == K_COPY_GEMV && (!gemv || !A || !out2 || m < 1))) {
        PyErr_SetString(PyExc_ValueError, "Kernel: bad code, size or address");
        return NULL;
    }
    Kernel *self = (Kernel *)type->tp_alloc(type, 0);
    if (self == NULL) return NULL;
    self->vectorcall = kernel_vectorcall;
    self->code = code;
    self->plus = plus;
    self->n = n;
    self->dst = (double *)(uintptr_t)dst;
    self->src = (const double *)(uintptr_t)src;
    self->b = (const double *)(uintptr_t)b;
    self->idx = (const Py_ssize_t *)(uintptr_t)idx;
    self->pos = (const Py_ssize_t *)(uintptr_t)pos;
    self->s = s;
    self->gemv = (dgemv_fn)(uintptr_t)gemv;
    self->A = (const double *)(uintptr_t)A;
    self->out2 = (double *)(uintptr_t)out2;
    self->m = m;
    Py_INCREF(keep);
    self->keep = keep;
    return (PyObject *)self;
}

/* sequence(kernels): one Kernel running the Kernels of the tuple in order */
static PyObject *kernel_sequence(PyObject *module, PyObject *seq) {
    if (!PyTuple_Check(seq)) {
        PyErr_SetString(PyExc_TypeError, "sequence(kernels): a tuple of Kernels");
        return NULL;
    }
    for (Py_ssize_t i = 0; i < PyTuple_GET_SIZE(seq); i++) {
        if (!PyObject_TypeCheck(PyTuple_GET_ITEM(seq, i), &KernelType)) {
            PyErr_SetString(PyExc_TypeError, "sequence(kernels): a tuple of Kernels");
            return NULL;
        }
    }
    Kernel *self = (Kernel *)KernelType.tp_alloc(&KernelType, 0);
    if (self == NULL) return NULL;
    self->vectorcall = kernel_vectorcall;
    self->code = K_SEQ;
    self->n = PyTuple_GET_SIZE(seq);
    Py_INCREF(seq);
    self->keep = seq;
    return (PyObject *)self;
}

static PyMethodDef module_methods[] = {
    {"sequence", kernel_sequence, METH_O, "sequence(kernels): one Kernel running a tuple of Kernels in order"},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject KernelType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "_step_kernels.Kernel",
    .tp_basicsize = sizeof(Kernel),
    .tp_dealloc = (destructor)kernel_dealloc,
    .tp_vectorcall_offset = offsetof(Kernel, vectorcall),
    .tp_call = PyVectorcall_Call,
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_VECTORCALL,
    .tp_doc = "Kernel(code, n, dst, src, b, idx, pos, s, plus, keep): a per-step copy or sum, called as k() or k(t)",
    .tp_new = kernel_new,
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_step_kernels", NULL, -1, module_methods};

PyMODINIT_FUNC PyInit__step_kernels(void) {
    if (PyType_Ready(&KernelType) < 0) return NULL;
    PyObject *m = PyModule_Create(&module);
    if (m == NULL) return NULL;
    Py_INCREF(&KernelType);
    if (PyModule_AddObject(m, "Kernel", (PyObject *)&KernelType) < 0) {
        Py_DECREF(&KernelType);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
