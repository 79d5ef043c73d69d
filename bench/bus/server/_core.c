/* The kernel's native core, one extension module: a CAN line and its frames
 * (bench/bus/server/_line.c), the delivery of what the lines carry, with the instants that
 * only lines take part in (bench/bus/server/_delivery.c), the bus log's BLF objects
 * (bench/bus/server/_blf.c), a participant's frames taken in (_accept.c) and I/O signals
 * (_signals.c). core.h is what they share. */

#include "core.h"

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_core",
    "The kernel's native core: CAN lines, their frames, and the instants of lines only.", -1,
    NULL,
};

PyMODINIT_FUNC PyInit__core(void)
{
    PyObject *m = PyModule_Create(&module);
    if (m == NULL) return NULL;
    if (bench_line_init(m) < 0 || bench_blf_init(m) < 0 || bench_signals_init(m) < 0
            || bench_delivery_init(m) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
