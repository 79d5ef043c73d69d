/* The kernel's bus log in BLF, object by object, in C: every frame and error frame of a run
 * becomes its BLF object here, as the kernel delivers it (bench/bus/server/_delivery.c), and
 * bench/bus/server/bus_log.py writes them to the file in log containers.
 *
 * The objects are those python-can's BLFWriter writes for the messages the kernel logs (the
 * tests compare the files byte for byte): an object header (base and version 1: "LOBJ", 32
 * bytes of header, time in nanoseconds) and a CAN_MESSAGE (channel, flags, DLC, ID with bit 31
 * for an extended one, 8 data bytes) or, for an error frame, a CAN_ERROR_EXT with nothing but
 * its channel and an extended ID of 0. The time is python-can's arithmetic on the bus time in
 * seconds (from a file start of 0.0): int(t / 1e9 * 1e9), which is not always t. */

#include "core.h"

#include <structmember.h>

#define CAN_MESSAGE 1
#define CAN_ERROR_EXT 73
#define TIME_ONE_NANS 2
#define CAN_MSG_EXT 0x80000000u
#define REMOTE_FLAG 0x80
#define HEADER_SIZE 32 /* the base object header and the version 1 header */

static void put16(unsigned char *b, unsigned v)
{
    b[0] = v & 0xFF;
    b[1] = (v >> 8) & 0xFF;
}

static void put32(unsigned char *b, uint32_t v)
{
    for (int k = 0; k < 4; k++) b[k] = (v >> (8 * k)) & 0xFF;
}

static void put64(unsigned char *b, uint64_t v)
{
    for (int k = 0; k < 8; k++) b[k] = (v >> (8 * k)) & 0xFF;
}

int bench_blf_append(BlfObjectsObject *log, int channel, long long t, FrameObject *f)
{
    Py_ssize_t data_size = f ? 16 : 32, size = HEADER_SIZE + data_size;
    Py_ssize_t at = PyByteArray_GET_SIZE(log->objects);
    if (PyByteArray_Resize(log->objects, at + size) < 0) return -1;
    unsigned char *b = (unsigned char *)PyByteArray_AS_STRING(log->objects) + at;
    memset(b, 0, size);
    long long stamp = (long long)(((double)t / 1e9 - 0.0) * 1e9);
    memcpy(b, "LOBJ", 4);
    put16(b + 4, HEADER_SIZE);
    put16(b + 6, 1);
    put32(b + 8, (uint32_t)size);
    put32(b + 12, f ? CAN_MESSAGE : CAN_ERROR_EXT);
    put32(b + 16, TIME_ONE_NANS);
    put64(b + 24, (uint64_t)(stamp > 0 ? stamp : 0));
    unsigned char *d = b + HEADER_SIZE;
    put16(d, (unsigned)channel);
    if (f == NULL) {
        put32(d + 16, CAN_MSG_EXT); /* (python-can's Message is extended unless told) */
    } else {
        d[2] = f->remote ? REMOTE_FLAG : 0;
        d[3] = (unsigned char)f->dlc;
        put32(d + 4, (uint32_t)f->can_id | (f->extended ? CAN_MSG_EXT : 0));
        if (!f->remote) {
            Py_ssize_t n = PyBytes_GET_SIZE(f->data), dlc = f->dlc;
            if (n > dlc) n = dlc;
            memcpy(d + 8, PyBytes_AS_STRING(f->data), n < 8 ? n : 8);
        }
    }
    log->count++;
    log->last_ns = t;
    return 0;
}

static PyObject *BlfObjects_new(PyTypeObject *type, PyObject *args, PyObject *kwds)
{
    if (!PyArg_ParseTuple(args, ":BlfObjects")) return NULL;
    BlfObjectsObject *self = (BlfObjectsObject *)type->tp_alloc(type, 0);
    if (self == NULL) return NULL;
    self->objects = PyByteArray_FromStringAndSize(NULL, 0);
    self->last_ns = -1;
    if (self->objects == NULL) {
        Py_DECREF(self);
        return NULL;
    }
    return (PyObject *)self;
}

static void BlfObjects_dealloc(BlfObjectsObject *self)
{
    PyTypeObject *type = Py_TYPE(self);
    Py_CLEAR(self->objects);
    type->tp_free((PyObject *)self);
    Py_DECREF(type);
}

static PyObject *BlfObjects_take(BlfObjectsObject *self, PyObject *arg)
{
    /* the first n bytes of the objects, taken off (all of them when fewer are there) */
    Py_ssize_t n = PyLong_AsSsize_t(arg);
    if (n == -1 && PyErr_Occurred()) return NULL;
    Py_ssize_t size = PyByteArray_GET_SIZE(self->objects);
    if (n < 0 || n > size) n = size;
    PyObject *head = PyBytes_FromStringAndSize(PyByteArray_AS_STRING(self->objects), n);
    if (head == NULL) return NULL;
    char *buf = PyByteArray_AS_STRING(self->objects);
    memmove(buf, buf + n, size - n);
    if (PyByteArray_Resize(self->objects, size - n) < 0) {
        Py_DECREF(head);
        return NULL;
    }
    return head;
}

static PyObject *BlfObjects_append(BlfObjectsObject *self, PyObject *args)
{
    int channel;
    long long t;
    PyObject *frame;
    if (!PyArg_ParseTuple(args, "iLO:append", &channel, &t, &frame)) return NULL;
    FrameObject *f = NULL;
    if (frame != Py_None && (f = bench_as_frame(frame)) == NULL) return NULL;
    if (bench_blf_append(self, channel, t, f) < 0) return NULL;
    Py_RETURN_NONE;
}

static PyObject *BlfObjects_get_size(BlfObjectsObject *self, void *c)
{
    return PyLong_FromSsize_t(PyByteArray_GET_SIZE(self->objects));
}

static PyMethodDef BlfObjects_methods[] = {
    {"take", (PyCFunction)BlfObjects_take, METH_O,
     "take(n): the first n bytes of the objects, taken off"},
    {"append", (PyCFunction)BlfObjects_append, METH_VARARGS,
     "append(channel, t, frame): the object of a frame (None: an error frame) that ended at t"},
    {NULL},
};

static PyMemberDef BlfObjects_members[] = {
    {"count", T_LONGLONG, offsetof(BlfObjectsObject, count), READONLY, "objects made"},
    {"last_ns", T_LONGLONG, offsetof(BlfObjectsObject, last_ns), READONLY,
     "the bus time of the latest (-1: none yet)"},
    {NULL},
};

static PyGetSetDef BlfObjects_getset[] = {
    {"size", (getter)BlfObjects_get_size, NULL, "bytes of objects not taken yet", NULL},
    {NULL},
};

static PyType_Slot blf_slots[] = {
    {Py_tp_doc, "BlfObjects(): a run's BLF objects, made in C as frames are delivered "
                "(bench/bus/server/_blf.c)"},
    {Py_tp_new, BlfObjects_new},
    {Py_tp_dealloc, BlfObjects_dealloc},
    {Py_tp_methods, BlfObjects_methods},
    {Py_tp_members, BlfObjects_members},
    {Py_tp_getset, BlfObjects_getset},
    {0, NULL},
};

static PyType_Spec blf_spec = {
    "bench.bus.server._core.BlfObjects", sizeof(BlfObjectsObject), 0, Py_TPFLAGS_DEFAULT,
    blf_slots,
};

PyTypeObject *bench_BlfObjectsType;

int bench_blf_init(PyObject *m)
{
    bench_BlfObjectsType = (PyTypeObject *)PyType_FromSpec(&blf_spec);
    if (bench_BlfObjectsType == NULL) return -1;
    return PyModule_AddObjectRef(m, "BlfObjects", (PyObject *)bench_BlfObjectsType);
}
