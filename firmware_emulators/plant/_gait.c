/* The normative gait's Fourier series and its phase derivatives (firmware_emulators/plant/gait.py)
 * in C: the KNEE plant sums four of them a step and the TRANSP plant's table 12,291 at its
 * start, six harmonics each, which in Python was a third of the KNEE plant's step and most of
 * the TRANSP plant's start-up (docs/performance.md). The arithmetic is Python's, operation for
 * operation and in its order, with libm's cos and sin, and no fused multiply-adds (setup.py:
 * -ffp-contract=off), so every value is the one the Python series gave, to the bit
 * (hil_tests/unit/test_gait_series.py). */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <math.h>
#include <string.h>

#define MAX_COEFFICIENTS 64
static const double PI = 3.141592653589793; /* math.pi */

static int odd_count(Py_ssize_t n)
{
    if (n >= 1 && n <= MAX_COEFFICIENTS && n % 2 == 1) return 1;
    PyErr_Format(PyExc_ValueError, "coefficients: a0 and pairs (a_n, b_n), 1 to %d values, "
                 "not %zd", MAX_COEFFICIENTS - 1, n);
    return 0;
}

/* the coefficients [a0, a1, b1, a2, b2, ...]: a numpy array of float64 read as it is, any
 * other sequence of floats item by item */
static Py_ssize_t read_coefficients(PyObject *sequence, double *out)
{
    if (PyObject_CheckBuffer(sequence)) {
        Py_buffer view;
        if (PyObject_GetBuffer(sequence, &view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) == 0) {
            Py_ssize_t n = view.len / (Py_ssize_t)sizeof(double);
            int doubles = view.itemsize == (Py_ssize_t)sizeof(double) && view.format != NULL &&
                          (!strcmp(view.format, "d") || !strcmp(view.format, "<d") ||
                           !strcmp(view.format, "=d"));
            if (doubles) {
                if (!odd_count(n)) {
                    PyBuffer_Release(&view);
                    return -1;
                }
                memcpy(out, view.buf, (size_t)n * sizeof(double));
            }
            PyBuffer_Release(&view);
            if (doubles) return n;
        } else {
            PyErr_Clear(); /* (not contiguous: item by item, below) */
        }
    }
    PyObject *fast = PySequence_Fast(sequence, "coefficients: a sequence of floats");
    if (fast == NULL) return -1;
    Py_ssize_t n = PySequence_Fast_GET_SIZE(fast);
    if (!odd_count(n)) {
        Py_DECREF(fast);
        return -1;
    }
    PyObject **items = PySequence_Fast_ITEMS(fast);
    for (Py_ssize_t k = 0; k < n; k++) {
        out[k] = PyFloat_AsDouble(items[k]);
        if (out[k] == -1.0 && PyErr_Occurred()) {
            Py_DECREF(fast);
            return -1;
        }
    }
    Py_DECREF(fast);
    return n;
}

static PyObject *gait_fourier_derivatives(PyObject *module, PyObject *const *args,
                                          Py_ssize_t nargs)
{
    (void)module;
    if (nargs < 2 || nargs > 3) {
        PyErr_SetString(PyExc_TypeError, "fourier_derivatives(coefficients, cycle_phase, "
                        "order=2)");
        return NULL;
    }
    double values[MAX_COEFFICIENTS];
    Py_ssize_t n = read_coefficients(args[0], values);
    if (n < 0) return NULL;
    double phase = PyFloat_AsDouble(args[1]);
    if (phase == -1.0 && PyErr_Occurred()) return NULL;
    long order = nargs == 3 ? PyLong_AsLong(args[2]) : 2;
    if (order == -1 && PyErr_Occurred()) return NULL;
    if (order < 0 || order > 2) {
        PyErr_Format(PyExc_ValueError, "order %ld: 0, 1 or 2", order);
        return NULL;
    }
    double angle = 2 * PI * phase;
    double out[3] = {values[0], 0.0, 0.0};
    for (Py_ssize_t k = 1; k <= (n - 1) / 2; k++) {
        double a = values[2 * k - 1], b = values[2 * k];
        double c = cos((double)k * angle), s = sin((double)k * angle);
        double w = 2 * PI * (double)k;
        out[0] += a * c + b * s;
        if (order >= 1) out[1] += w * (-a * s + b * c);
        if (order >= 2) out[2] += -w * w * (a * c + b * s);
    }
    PyObject *result = PyTuple_New(order + 1);
    if (result == NULL) return NULL;
    for (long k = 0; k <= order; k++) {
        PyObject *value = PyFloat_FromDouble(out[k]);
        if (value == NULL) {
            Py_DECREF(result);
            return NULL;
        }
        PyTuple_SET_ITEM(result, k, value);
    }
    return result;
}

static PyMethodDef gait_methods[] = {
    {"fourier_derivatives", (PyCFunction)(void (*)(void))gait_fourier_derivatives,
     METH_FASTCALL,
     "fourier_derivatives(coefficients, cycle_phase, order=2): the series [a0, a1, b1, ...] "
     "at the cycle phase (0..1) and its first order derivatives with respect to it"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef gait_module = {
    PyModuleDef_HEAD_INIT, "_gait", "The gait's Fourier series in C (plant/gait.py).", -1,
    gait_methods, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__gait(void) { return PyModule_Create(&gait_module); }
