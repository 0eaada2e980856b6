/* stepper_call.c -- call the C stepper (stepper.c) from Python for a fraction of ctypes' cost.
 *
 * A ctypes call with seven arguments costs 1.5-2 us, more than the doStep of ten
 * small FMUs; a call into a CPython extension costs about 0.1 us. This module calls
 * the stepper's entry points through their addresses, with the arguments prepared
 * once per stepper in a "plan" (a bytes object of addresses, made by
 * cosim/fmi/stepper.py from the ctypes objects the stepper keeps alive), and t and h
 * as Python floats. The GIL is released during the call, as ctypes does (the FMU
 * logger callback takes it back when an FMU logs).
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <limits.h>
#include <stdint.h>

typedef int (*AdvanceFn)(void *fmus, int n, double t, double h, void *out);
typedef int (*GridFn)(void *fmus, int n, const double *t0, const double *H, int k, void *out);
typedef int (*MembersFn)(void *fmus, int n_members, int per_member, const uint8_t *active, double t, double h,
                         void *outs);

typedef struct {          /* plan of system(): cosim_advance(fmus, n, t, h, out) */
    uint64_t fn, fmus, n, out;
} SystemPlan;

typedef struct {          /* plan of grid(): cosim_advance_grid(fmus, n, t0, H, k, out) */
    uint64_t fn, fmus, n, t0, H, out;
} GridPlan;

typedef struct {          /* plan of members(): cosim_advance_members(fmus, n, per_member, active, t, h, outs) */
    uint64_t fn, fmus, n, per_member, active, outs;
} MembersPlan;

static const void *plan_of(PyObject *obj, Py_ssize_t size)
{
    if (!PyBytes_CheckExact(obj) || PyBytes_GET_SIZE(obj) != size) {
        PyErr_SetString(PyExc_ValueError, "stepper_call: not a plan of this function");
        return NULL;
    }
    return PyBytes_AS_STRING(obj);
}

static int times(PyObject *const *args, double *t, double *h)
{
    *t = PyFloat_AsDouble(args[1]);
    if (*t == -1.0 && PyErr_Occurred()) return -1;
    *h = PyFloat_AsDouble(args[2]);
    if (*h == -1.0 && PyErr_Occurred()) return -1;
    return 0;
}

/* system(plan, t, h) -> int: cosim_advance's return (-1 all OK, else the call to report). */
static PyObject *py_system(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    double t, h;
    int where;
    if (nargs != 3) {
        PyErr_SetString(PyExc_TypeError, "system(plan, t, h) takes 3 arguments");
        return NULL;
    }
    const SystemPlan *p = (const SystemPlan *)plan_of(args[0], sizeof(SystemPlan));
    if (p == NULL || times(args, &t, &h) < 0) return NULL;
    Py_BEGIN_ALLOW_THREADS
    where = ((AdvanceFn)(uintptr_t)p->fn)((void *)(uintptr_t)p->fmus, (int)p->n, t, h, (void *)(uintptr_t)p->out);
    Py_END_ALLOW_THREADS
    return PyLong_FromLong(where);
}

/* grid(plan, k) -> int: cosim_advance_grid's return for grid step k. */
static PyObject *py_grid(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    int where;
    long k;
    if (nargs != 2) {
        PyErr_SetString(PyExc_TypeError, "grid(plan, k) takes 2 arguments");
        return NULL;
    }
    const GridPlan *p = (const GridPlan *)plan_of(args[0], sizeof(GridPlan));
    if (p == NULL) return NULL;
    k = PyLong_AsLong(args[1]);
    if (k == -1 && PyErr_Occurred()) return NULL;
    if (k < INT_MIN || k > INT_MAX) {
        PyErr_SetString(PyExc_OverflowError, "grid: step index out of range");
        return NULL;
    }
    Py_BEGIN_ALLOW_THREADS
    where = ((GridFn)(uintptr_t)p->fn)((void *)(uintptr_t)p->fmus, (int)p->n, (const double *)(uintptr_t)p->t0,
                                       (const double *)(uintptr_t)p->H, (int)k, (void *)(uintptr_t)p->out);
    Py_END_ALLOW_THREADS
    return PyLong_FromLong(where);
}

/* members(plan, t, h) -> int: cosim_advance_members' return (members reported, 0 all OK). */
static PyObject *py_members(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    double t, h;
    int reported;
    if (nargs != 3) {
        PyErr_SetString(PyExc_TypeError, "members(plan, t, h) takes 3 arguments");
        return NULL;
    }
    const MembersPlan *p = (const MembersPlan *)plan_of(args[0], sizeof(MembersPlan));
    if (p == NULL || times(args, &t, &h) < 0) return NULL;
    Py_BEGIN_ALLOW_THREADS
    reported = ((MembersFn)(uintptr_t)p->fn)((void *)(uintptr_t)p->fmus, (int)p->n, (int)p->per_member,
                                             (const uint8_t *)(uintptr_t)p->active, t, h,
                                             (void *)(uintptr_t)p->outs);
    Py_END_ALLOW_THREADS
    return PyLong_FromLong(reported);
}

static PyMethodDef methods[] = {
    {"system", (PyCFunction)(void (*)(void))py_system, METH_FASTCALL,
     "system(plan, t, h): cosim_advance over [t, t + h] s through a plan of 4 addresses"},
    {"grid", (PyCFunction)(void (*)(void))py_grid, METH_FASTCALL,
     "grid(plan, k): cosim_advance_grid for grid step k through a plan of 6 addresses"},
    {"members", (PyCFunction)(void (*)(void))py_members, METH_FASTCALL,
     "members(plan, t, h): cosim_advance_members over [t, t + h] s through a plan of 6 addresses"},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_stepper_call", NULL, -1, methods};

PyMODINIT_FUNC PyInit__stepper_call(void) { return PyModule_Create(&module); }
