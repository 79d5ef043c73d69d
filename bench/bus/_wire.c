/* The classic CAN wire model's bit count, in C: how many bits a frame occupies from SOF to the
 * end of EOF, stuff bits included (bench/bus/wire.py says what and why; this is its one
 * implementation). Every frame the kernel starts passes here once, and a run's timing report
 * counts the bits of every frame of its log: one frame (frame_bits) or many (frames_bits, over
 * numpy columns) at a time.
 *
 * The frame's bits from SOF to the end of the data field, MSB first: SOF (0), then standard:
 * 11-bit ID, RTR, IDE (0), r0 (0), DLC; extended: 11-bit base ID, SRR (1), IDE (1), 18-bit
 * extension, RTR, r1 (0), r0 (0), DLC; then the data bytes (none for a remote frame). CRC-15
 * (polynomial 0x4599, initial value 0) over them follows; stuffing covers SOF to the end of the
 * CRC: after five equal bits the transmitter inserts their complement, which starts a new run.
 * The CRC delimiter, ACK slot and delimiter and the 7-bit EOF (10 bits) are never stuffed. */

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdint.h>

#define TAIL_BITS 10
#define CRC_POLY 0x4599
#define MAX_BITS (39 + 64 + 15)

static int frame_bit_count(uint32_t can_id, int extended, int remote, int dlc,
                           const uint8_t *data)
{
    uint8_t bits[MAX_BITS];
    int n = 0;
    bits[n++] = 0; /* SOF */
    if (extended) {
        for (int k = 28; k >= 18; k--) bits[n++] = (can_id >> k) & 1;
        bits[n++] = 1; /* SRR */
        bits[n++] = 1; /* IDE */
        for (int k = 17; k >= 0; k--) bits[n++] = (can_id >> k) & 1;
        bits[n++] = remote ? 1 : 0;
        bits[n++] = 0; /* r1 */
        bits[n++] = 0; /* r0 */
    } else {
        for (int k = 10; k >= 0; k--) bits[n++] = (can_id >> k) & 1;
        bits[n++] = remote ? 1 : 0;
        bits[n++] = 0; /* IDE */
        bits[n++] = 0; /* r0 */
    }
    for (int k = 3; k >= 0; k--) bits[n++] = (dlc >> k) & 1;
    if (!remote) {
        for (int i = 0; i < dlc && i < 8; i++)
            for (int k = 7; k >= 0; k--) bits[n++] = (data[i] >> k) & 1;
    }
    unsigned crc = 0;
    for (int i = 0; i < n; i++) {
        unsigned feedback = bits[i] ^ ((crc >> 14) & 1);
        crc = ((crc << 1) & 0x7FFF) ^ (feedback ? CRC_POLY : 0);
    }
    for (int k = 14; k >= 0; k--) bits[n++] = (crc >> k) & 1;
    int last = 1, run = 1, stuffed = 0; /* the idle bus is recessive: SOF starts a fresh run */
    for (int i = 0; i < n; i++) {
        if (bits[i] == last) {
            run++;
        } else {
            last = bits[i];
            run = 1;
        }
        if (run == 5) { /* the complement goes in, and starts a run of its own value */
            stuffed++;
            last = 1 - last;
            run = 1;
        }
    }
    return n + stuffed + TAIL_BITS;
}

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

static PyMethodDef methods[] = {
    {"frame_bits", frame_bits, METH_VARARGS,
     "frame_bits(can_id, extended, remote, dlc, data) -> bits from SOF to the end of EOF"},
    {"frames_bits", frames_bits, METH_VARARGS,
     "frames_bits(out, can_ids, extended, remote, dlc, payloads): each frame's bits into out"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_wire",
                                    "The classic CAN wire model's bit count.", -1, methods};

PyMODINIT_FUNC PyInit__wire(void) { return PyModule_Create(&module); }
