/* The classic CAN wire model for Python (bench/bus/wire.py says what and why): a frame's bit
 * count, one frame (frame_bits) or many (frames_bits, over numpy columns) at a time, and its
 * arbitration key. Every frame of a run's log is counted here by its timing report; the model
 * itself is bench/bus/wire_bits.h. */

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdint.h>

#include "wire_bits.h"

static PyObject *frame_bits(PyObject *self, PyObject *args)
{
    unsigned long can_id;
    int extended, remote, dlc;
    Py_buffer data;
    if (!PyArg_ParseTuple(args, "kppiy*", &can_id, &extended, &remote, &dlc, &data))
        return NULL;
    int need = remote ? 0 : (dlc < 8 ? dlc : 8);
    if (dlc < 0 || dlc > 15 || data.len < need) {
        PyBuffer_Release(&data);
        PyErr_SetString(PyExc_ValueError, "frame_bits: DLC 0..15 and at least DLC data bytes");
        return NULL;
    }
    int bits = frame_bit_count((uint32_t)can_id, extended, remote, dlc, data.buf);
    PyBuffer_Release(&data);
    return PyLong_FromLong(bits);
}

static PyObject *frames_bits(PyObject *self, PyObject *args)
{
    Py_buffer out, ids, extended, remote, dlc, payloads;
    if (!PyArg_ParseTuple(args, "w*y*y*y*y*y*", &out, &ids, &extended, &remote, &dlc,
                          &payloads))
        return NULL;
    Py_ssize_t n = out.len / 8;
    PyObject *result = NULL;
    if (out.len % 8 || ids.len != n * 8 || extended.len != n || remote.len != n
            || dlc.len != n * 8 || payloads.len != n * 8) {
        PyErr_SetString(PyExc_ValueError, "frames_bits: columns of one length (int64 out, "
                        "ID and DLC; bool extended and remote; n x 8 uint8 payloads)");
        goto done;
    }
    const int64_t *id = ids.buf, *length = dlc.buf;
    const uint8_t *ext = extended.buf, *rtr = remote.buf, *data = payloads.buf;
    int64_t *bits = out.buf;
    for (Py_ssize_t i = 0; i < n; i++) {
        if (length[i] < 0 || length[i] > 15) {
            PyErr_SetString(PyExc_ValueError, "frames_bits: a DLC outside 0..15");
            goto done;
        }
        bits[i] = frame_bit_count((uint32_t)id[i], ext[i], rtr[i], (int)length[i],
                                  data + 8 * i);
    }
    result = Py_NewRef(Py_None);
done:
    PyBuffer_Release(&out);
    PyBuffer_Release(&ids);
    PyBuffer_Release(&extended);
    PyBuffer_Release(&remote);
    PyBuffer_Release(&dlc);
    PyBuffer_Release(&payloads);
    return result;
}

static PyObject *py_arbitration_key(PyObject *self, PyObject *args)
{
    long long can_id;
    int extended, remote;
    if (!PyArg_ParseTuple(args, "Lpp", &can_id, &extended, &remote)) return NULL;
    return PyLong_FromLongLong(arbitration_key(can_id, extended, remote));
}

static PyMethodDef methods[] = {
    {"arbitration_key", py_arbitration_key, METH_VARARGS,
     "arbitration_key(can_id, extended, remote) -> an int that orders frames as arbitration"},
    {"frame_bits", frame_bits, METH_VARARGS,
     "frame_bits(can_id, extended, remote, dlc, data) -> bits from SOF to the end of EOF"},
    {"frames_bits", frames_bits, METH_VARARGS,
     "frames_bits(out, can_ids, extended, remote, dlc, payloads): each frame's bits into out"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_wire",
                                    "The classic CAN wire model's bit count.", -1, methods};

PyMODINIT_FUNC PyInit__wire(void)
{
    PyObject *m = PyModule_Create(&module);
    if (m != NULL && PyModule_AddIntConstant(m, "INTERMISSION_BITS", INTERMISSION_BITS) < 0)
        Py_CLEAR(m);
    return m;
}
