/* linear_kernels.c -- the matrix gain y = K u, one kernel for one run and for N members.
 *
 * The gain block computes with this kernel on both paths: the one-run path (u of shape
 * (m,)) and the ensemble (u of shape (N, m), one row per member). Each member's row is
 * computed with the same operations in the same order as a single run, so the two paths
 * agree bitwise by construction (a BLAS product does not promise that: its kernels fuse
 * multiply-adds and reorder sums depending on the sizes, the CPU and the layout).
 *
 * Element i of y is the left-to-right sum K[i,0] u[0] + K[i,1] u[1] + ... + K[i,m-1] u[m-1],
 * each product and sum one IEEE 754 operation: compiled with -ffp-contract=off and no
 * -ffast-math (cosim/blocks/linear_c.py). The sum starts from the first product, not from
 * 0.0, as numpy's own sequential dot does (0.0 + -0.0 would be +0.0).
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <string.h>

/* A float64 array of 1 or 2 dimensions, any strides: address and strides in doubles. */
typedef struct {
    Py_buffer view;
    double *p;
    Py_ssize_t rows, cols, s_row, s_col;
} Mat;

static int get_mat(PyObject *obj, Mat *a, int writable)
{
    int flags = PyBUF_STRIDES | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, &a->view, flags) < 0) return -1;
    Py_buffer *v = &a->view;
    if (v->itemsize != 8 || v->format == NULL || strcmp(v->format, "d") != 0 || v->ndim < 1 || v->ndim > 2
        || v->strides[0] % 8 || (v->ndim == 2 && v->strides[1] % 8)) {
        PyBuffer_Release(v);
        PyErr_SetString(PyExc_ValueError, "linear_kernels: expected a float64 array of 1 or 2 dimensions");
        return -1;
    }
    a->p = (double *)v->buf;
    if (v->ndim == 1) {  /* one run: one row */
        a->rows = 1;
        a->cols = v->shape[0];
        a->s_row = 0;
        a->s_col = v->strides[0] / 8;
    } else {
        a->rows = v->shape[0];
        a->cols = v->shape[1];
        a->s_row = v->strides[0] / 8;
        a->s_col = v->strides[1] / 8;
    }
    return 0;
}

/* y[r, i] = sum_j K[i, j] u[r, j] for every row r; K is C-contiguous (p, m). */
static void gain_rows(const double *K, Py_ssize_t p, Py_ssize_t m, const Mat *u, Mat *y)
{
    Py_ssize_t r, i, j;
    for (r = 0; r < u->rows; r++) {
        const double *ur = u->p + r * u->s_row;
        double *yr = y->p + r * y->s_row;
        for (i = 0; i < p; i++) {
            const double *Ki = K + i * m;
            double s = Ki[0] * ur[0];
            for (j = 1; j < m; j++) s = s + Ki[j] * ur[j * u->s_col];
            yr[i * y->s_col] = s;
        }
    }
}

/* gain(K, u, y): y = K u, u and y of shape (m,) and (p,) or (N, m) and (N, p).
 * u and y must not overlap (they are different ports of the bus). */
static PyObject *py_gain(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Mat K, u, y;
    if (nargs != 3) {
        PyErr_SetString(PyExc_TypeError, "gain(K, u, y) takes 3 arguments");
        return NULL;
    }
    if (get_mat(args[0], &K, 0) < 0) return NULL;
    if (get_mat(args[1], &u, 0) < 0) { PyBuffer_Release(&K.view); return NULL; }
    if (get_mat(args[2], &y, 1) < 0) { PyBuffer_Release(&K.view); PyBuffer_Release(&u.view); return NULL; }
    Py_ssize_t p = K.view.ndim == 2 ? K.rows : 1, m = K.cols;
    if (!PyBuffer_IsContiguous(&K.view, 'C') || u.cols != m || y.cols != p || u.rows != y.rows
        || u.view.ndim != y.view.ndim || m < 1) {
        PyErr_SetString(PyExc_ValueError, "linear_kernels.gain: K (p, m) C-contiguous, u (.., m), y (.., p)");
    } else {
        gain_rows(K.p, p, m, &u, &y);
    }
    PyBuffer_Release(&K.view);
    PyBuffer_Release(&u.view);
    PyBuffer_Release(&y.view);
    if (PyErr_Occurred()) return NULL;
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"gain", (PyCFunction)(void (*)(void))py_gain, METH_FASTCALL,
     "gain(K, u, y): y = K u row by row (u (m,) or (N, m)), left-to-right sums, no fused multiply-add"},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_linear_kernels", NULL, -1, methods};

PyMODINIT_FUNC PyInit__linear_kernels(void) { return PyModule_Create(&module); }
