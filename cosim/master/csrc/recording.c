/* recording.c -- the ensemble's recording copy: bus columns into the member-major table.
 *
 * Recording row r of an ensemble copies the recorded columns of the (N, bus_size) bus
 * into table[m, r, :] of the member-major table (N, rows, columns), so that member m's
 * signals are the contiguous table[m]. numpy does it as a strided copy with inner loops
 * of a few elements (several ns an element), or through a row-major chunk transposed
 * later (twice the memory traffic); here it is one plain loop, one call a row. A member's
 * cache line of the table takes 64 / (8 columns) rows before it is full, and the N lines
 * in use stay in cache in between. Values are copied, never computed: the recorded
 * numbers are the bus's bits.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <string.h>

static int get_f64(PyObject *obj, Py_buffer *v, int ndim, int writable, const char *what)
{
    int flags = PyBUF_STRIDES | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, v, flags) < 0) return -1;
    if (v->itemsize != 8 || v->format == NULL || strcmp(v->format, "d") != 0 || v->ndim != ndim) {
        PyBuffer_Release(v);
        PyErr_Format(PyExc_ValueError, "recording: %s must be a float64 array of %d dimensions", what, ndim);
        return -1;
    }
    for (int i = 0; i < ndim; i++) {
        if (v->strides[i] % 8) {
            PyBuffer_Release(v);
            PyErr_Format(PyExc_ValueError, "recording: %s has unaligned strides", what);
            return -1;
        }
    }
    return 0;
}

/* record(values, idx, table, row): table[m, row, j] = values[m, idx[j]]; values (N, size),
 * idx int64 (c,), table (N, rows, c). */
static PyObject *py_record(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Py_buffer vb, ib, tb;
    Py_ssize_t row;
    if (nargs != 4) {
        PyErr_SetString(PyExc_TypeError, "record(values, idx, table, row) takes 4 arguments");
        return NULL;
    }
    row = PyLong_AsSsize_t(args[3]);
    if (row == -1 && PyErr_Occurred()) return NULL;
    if (get_f64(args[0], &vb, 2, 0, "values") < 0) return NULL;
    if (PyObject_GetBuffer(args[1], &ib, PyBUF_ND | PyBUF_FORMAT) < 0) { PyBuffer_Release(&vb); return NULL; }
    if (get_f64(args[2], &tb, 3, 1, "table") < 0) { PyBuffer_Release(&vb); PyBuffer_Release(&ib); return NULL; }
    Py_ssize_t n = vb.shape[0], size = vb.shape[1], c = tb.shape[2];
    int ok = ib.itemsize == 8 && ib.format != NULL && (strcmp(ib.format, "l") == 0 || strcmp(ib.format, "q") == 0)
        && ib.ndim == 1 && ib.shape[0] == c && tb.shape[0] == n && row >= 0 && row < tb.shape[1];
    const long long *idx = (const long long *)ib.buf;
    for (Py_ssize_t j = 0; ok && j < c; j++) ok = idx[j] >= 0 && idx[j] < size;
    if (!ok) {
        PyErr_SetString(PyExc_ValueError,
                        "recording.record: values (N, size), idx int64 (c,) within size, table (N, rows, c), row < rows");
    } else {
        const char *vp = (const char *)vb.buf;
        char *tp = (char *)tb.buf + row * tb.strides[1];
        Py_ssize_t vs0 = vb.strides[0], vs1 = vb.strides[1] / 8, ts0 = tb.strides[0], ts2 = tb.strides[2] / 8;
        for (Py_ssize_t m = 0; m < n; m++) {
            const double *src = (const double *)(vp + m * vs0);
            double *dst = (double *)(tp + m * ts0);
            for (Py_ssize_t j = 0; j < c; j++) dst[j * ts2] = src[idx[j] * vs1];
        }
    }
    PyBuffer_Release(&vb);
    PyBuffer_Release(&ib);
    PyBuffer_Release(&tb);
    if (PyErr_Occurred()) return NULL;
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"record", (PyCFunction)(void (*)(void))py_record, METH_FASTCALL,
     "record(values, idx, table, row): table[m, row, j] = values[m, idx[j]]"},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_recording", NULL, -1, methods};

PyMODINIT_FUNC PyInit__recording(void) { return PyModule_Create(&module); }
