/* Eq. 36 (stribeck.h) for Python: firmware_emulators.stribeck.Stribeck calls it, so the
 * firmware's compensation and the plant's true friction are one piece of code. */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include "stribeck.h"

static PyObject *friction_stribeck(PyObject *module, PyObject *const *args, Py_ssize_t nargs) {
    (void)module;
    if (nargs != 2 || !PyTuple_Check(args[0]) || PyTuple_GET_SIZE(args[0]) != 8) {
        PyErr_SetString(PyExc_TypeError, "stribeck(params: 8-tuple of floats, speed)");
        return NULL;
    }
    double params[8];
    for (Py_ssize_t k = 0; k < 8; k++) {
        params[k] = PyFloat_AsDouble(PyTuple_GET_ITEM(args[0], k));
        if (params[k] == -1.0 && PyErr_Occurred()) {
            return NULL;
        }
    }
    double speed = PyFloat_AsDouble(args[1]);
    if (speed == -1.0 && PyErr_Occurred()) {
        return NULL;
    }
    return PyFloat_FromDouble(stribeck_value(params, speed));
}

static PyMethodDef friction_methods[] = {
    {"stribeck", (PyCFunction)(void (*)(void))friction_stribeck, METH_FASTCALL,
     "stribeck(params, speed): Eq. 36 at speed (params: fc+, fs+, alpha+, vs+, fc-, fs-, "
     "alpha-, vs-)"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef friction_module = {
    PyModuleDef_HEAD_INIT, "_friction", "PALEXO Eq. 36 in C (stribeck.h).", -1,
    friction_methods, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__friction(void) { return PyModule_Create(&friction_module); }
