/* The E2E checksum for Python (bench/contract/e2e.py), from the one implementation the board
 * model uses too (e2e_crc.h). */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include "e2e_crc.h"

static PyObject *crc8_sae_j1850(PyObject *self, PyObject *arg)
{
    (void)self;
    Py_buffer data;
    if (PyObject_GetBuffer(arg, &data, PyBUF_SIMPLE) < 0) return NULL;
    uint8_t crc = hil_crc8_update(0xFFU, data.buf, (size_t)data.len) ^ 0xFFU;
    PyBuffer_Release(&data);
    return PyLong_FromLong(crc);
}

static PyObject *frame_checksum(PyObject *self, PyObject *args)
{
    (void)self;
    unsigned long id;
    Py_buffer payload;
    Py_ssize_t index;
    if (!PyArg_ParseTuple(args, "ky*n", &id, &payload, &index)) return NULL;
    uint8_t crc = hil_e2e_checksum((uint32_t)id, payload.buf, (size_t)payload.len,
                                   (size_t)index);
    PyBuffer_Release(&payload);
    return PyLong_FromLong(crc);
}

static PyObject *crc8_table(PyObject *self, PyObject *unused)
{
    (void)self;
    (void)unused;
    uint8_t table[256];
    for (int byte = 0; byte < 256; byte++) table[byte] = hil_crc8_step((uint8_t)byte);
    return PyBytes_FromStringAndSize((const char *)table, 256);
}

static PyMethodDef methods[] = {
    {"crc8_sae_j1850", crc8_sae_j1850, METH_O, "CRC-8/SAE-J1850 of a bytes-like object."},
    {"frame_checksum", frame_checksum, METH_VARARGS,
     "frame_checksum(can_id, payload, index): the checksum byte of a protected frame."},
    {"crc8_table", crc8_table, METH_NOARGS, "The CRC's 256-entry table (bytes)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_e2e", NULL, -1, methods};

PyMODINIT_FUNC PyInit__e2e(void) { return PyModule_Create(&module); }
