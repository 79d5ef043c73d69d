/* The Python HAL's binding of the board model: what its two files share (_model.c: the type,
 * the host's operations, the CPU's calls; _model_can.c: the CAN modules' calls). */
#ifndef HIL_MODEL_BINDING_H
#define HIL_MODEL_BINDING_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>

#include "model.h"

typedef struct {
    PyObject_HEAD
    Board board;
    PyObject *host;
    PyObject *part; /* keeps the part's name alive for the model */
    /* the host's methods, looked up once: they are called per frame and per ISR */
    PyObject *send, *filters, *run_isr, *isr_ended, *triggered;
    uint8_t notify[MAX_SOURCES]; /* sources whose triggers the host wants to hear of */
    int outputs; /* the running ISR has outputs of the host's waiting for its end */
} ModelObject;

extern PyTypeObject RandomType; /* _model_random.c */

PyObject *model_done(ModelObject *self, PyObject *value);
int model_check_module(int m, int n);

#define MODEL_CAN_METHODS                                                                   \
    {"can_attach", (PyCFunction)Model_can_attach, METH_VARARGS, "can_attach(m, line)"},     \
    {"can_setup", (PyCFunction)Model_can_setup, METH_VARARGS,                               \
     "can_setup(m, n, tx, id, extended, mask, overwrite_protect)"},                         \
    {"can_request", (PyCFunction)Model_can_request, METH_VARARGS,                           \
     "can_request(m, n, data, now) -> 1 sent, 0 busy, -1 not a transmit object"},          \
    {"can_abort", (PyCFunction)Model_can_abort, METH_VARARGS, "can_abort(m, n, now)"},      \
    {"can_take", (PyCFunction)Model_can_take, METH_VARARGS, "can_take(m, n[, take])"},      \
    {"can_record", (PyCFunction)Model_can_record, METH_VARARGS,                             \
     "can_record(line, t, id, flags, dlc, data, now) -> the next event moved"},             \
    {"can_module", (PyCFunction)Model_can_module, METH_O, "can_module(m) -> dict"},         \
    {"can_object", (PyCFunction)Model_can_object, METH_VARARGS, "can_object(m, n)"},        \
    {"can_history", (PyCFunction)Model_can_history, METH_O, "can_history(m) -> list"},     \
    {"can_set", (PyCFunction)Model_can_set, METH_VARARGS, "can_set(m, key, value)"},      \
    {"fault_at", (PyCFunction)Model_fault_at, METH_VARARGS, "fault_at(t, kind, on, param)"}, \
    {"protect", (PyCFunction)Model_protect, METH_VARARGS, "protect(m, id, checksum, bits)"}, \
    {"spi_config", (PyCFunction)Model_spi_config, METH_VARARGS, "spi_config(k, rate, width)"}, \
    {"spi_charge", (PyCFunction)Model_spi_charge, METH_VARARGS, "spi_charge(k, bits)"},   \
    {"sci_attach", (PyCFunction)Model_sci_attach, METH_VARARGS, "sci_attach(k, line, baud)"}, \
    {"sci_config", (PyCFunction)Model_sci_config, METH_VARARGS, "sci_config(k, baud)"},   \
    {"sci_write", (PyCFunction)Model_sci_write, METH_VARARGS, "sci_write(k, data, now)"}, \
    {"sci_levels", (PyCFunction)Model_sci_levels, METH_VARARGS, "sci_levels(k, now)"},    \
    {"sci_read", (PyCFunction)Model_sci_read, METH_VARARGS, "sci_read(k, limit)"},        \
    {"sci_byte", (PyCFunction)Model_sci_byte, METH_VARARGS, "sci_byte(k, byte)"},         \
    {"sci_report", (PyCFunction)Model_sci_report, METH_O, "sci_report(k) -> dict"}

PyObject *Model_can_attach(ModelObject *self, PyObject *args);
PyObject *Model_fault_at(ModelObject *self, PyObject *args);
PyObject *Model_spi_config(ModelObject *self, PyObject *args);
PyObject *Model_spi_charge(ModelObject *self, PyObject *args);
PyObject *Model_sci_attach(ModelObject *self, PyObject *args);
PyObject *Model_sci_config(ModelObject *self, PyObject *args);
PyObject *Model_sci_write(ModelObject *self, PyObject *args);
PyObject *Model_sci_levels(ModelObject *self, PyObject *args);
PyObject *Model_sci_read(ModelObject *self, PyObject *args);
PyObject *Model_sci_byte(ModelObject *self, PyObject *args);
PyObject *Model_sci_report(ModelObject *self, PyObject *arg);
PyObject *model_encoder_next(PyObject *module, PyObject *args);
PyObject *model_encode_frame(PyObject *module, PyObject *args);
PyObject *model_adc_code(PyObject *module, PyObject *arg);
PyObject *model_adc_fault_volts(PyObject *module, PyObject *args);
PyObject *Model_protect(ModelObject *self, PyObject *args);
PyObject *Model_can_setup(ModelObject *self, PyObject *args);
PyObject *Model_can_request(ModelObject *self, PyObject *args);
PyObject *Model_can_abort(ModelObject *self, PyObject *args);
PyObject *Model_can_take(ModelObject *self, PyObject *args);
PyObject *Model_can_record(ModelObject *self, PyObject *args);
PyObject *Model_can_module(ModelObject *self, PyObject *arg);
PyObject *Model_can_object(ModelObject *self, PyObject *args);
PyObject *Model_can_history(ModelObject *self, PyObject *arg);
PyObject *Model_can_set(ModelObject *self, PyObject *args);

#endif
