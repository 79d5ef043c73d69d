/* I/O signals' hot paths in C: a value published, and the values due at an instant delivered
 * to their subscribers (bench/bus/server/signals.py says what signals are; its SignalBoard is
 * this type with the cold paths: opening a signal, forgetting a participant).
 *
 * A plant publishes tens of thousands of values per bus second (PALExo's, 22,000), each one a
 * record in, a heap entry and a record out to each subscriber. Updates for the same instant
 * are delivered in the order (bus time, publisher name, publisher's sequence): a heap on those
 * keys, unique per update. */

#include "core.h"

#include <structmember.h>

static PyObject *s_pending, *s_timed, *s_gone, *s_seq, *s_name;

static int due_lt(const SignalDue *a, const SignalDue *b)
{
    if (a->at != b->at) return a->at < b->at;
    if (a->name != b->name) {
        int c = PyUnicode_Compare(a->name, b->name);
        if (c != 0) return c < 0;
    }
    return a->seq < b->seq;
}

static int push_due(SignalsObject *self, SignalDue item)
{
    if (self->n == self->cap) {
        Py_ssize_t cap = self->cap ? 2 * self->cap : 64;
        SignalDue *due = PyMem_Realloc(self->due, cap * sizeof(SignalDue));
        if (due == NULL) {
            Py_DECREF(item.name);
            PyErr_NoMemory();
            return -1;
        }
        self->due = due;
        self->cap = cap;
    }
    Py_ssize_t pos = self->n++;
    while (pos > 0) {
        Py_ssize_t parent = (pos - 1) >> 1;
        if (!due_lt(&item, &self->due[parent])) break;
        self->due[pos] = self->due[parent];
        pos = parent;
    }
    self->due[pos] = item;
    return 0;
}

static SignalDue pop_due(SignalsObject *self)
{
    SignalDue top = self->due[0], last = self->due[--self->n];
    Py_ssize_t pos = 0, n = self->n;
    while (2 * pos + 1 < n) {
        Py_ssize_t child = 2 * pos + 1;
        if (child + 1 < n && due_lt(&self->due[child + 1], &self->due[child])) child++;
        if (!due_lt(&self->due[child], &last)) break;
        self->due[pos] = self->due[child];
        pos = child;
    }
    if (n) self->due[pos] = last;
    return top;
}

int bench_signal_publish(SignalsObject *self, PyObject *peer, PyObject *name, long long *seq,
                         long long index, long long at, const unsigned char *value)
{
    if (index < 0 || index >= PyList_GET_SIZE(self->publishers)) return 1;
    int allowed = PySet_Contains(PyList_GET_ITEM(self->publishers, index), peer);
    if (allowed <= 0) return allowed < 0 ? -1 : 1;
    (*seq)++;
    SignalDue item = {at, Py_NewRef(name), *seq, index, {0}};
    memcpy(item.value, value, 8);
    return push_due(self, item);
}

static PyObject *Signals_publish(SignalsObject *self, PyObject *args)
{
    PyObject *peer;
    long long index, at;
    Py_buffer data;
    if (!PyArg_ParseTuple(args, "OLLy*:publish", &peer, &index, &at, &data)) return NULL;
    PyObject *name = NULL, *result = NULL;
    long long seq;
    if (data.len != 8) {
        PyErr_SetString(PyExc_ValueError, "publish: a value is 8 bytes");
        goto done;
    }
    PyObject *seq_obj = PyObject_GetAttr(peer, s_seq);
    if (seq_obj == NULL) goto done;
    seq = PyLong_AsLongLong(seq_obj);
    Py_DECREF(seq_obj);
    if ((seq == -1 && PyErr_Occurred()) || (name = PyObject_GetAttr(peer, s_name)) == NULL)
        goto done;
    int rc = bench_signal_publish(self, peer, name, &seq, index, at, data.buf);
    if (rc < 0) goto done;
    if (rc > 0) {
        result = Py_NewRef(Py_False); /* not one it opened to publish: the caller says so */
        goto done;
    }
    PyObject *now_seq = PyLong_FromLongLong(seq);
    if (now_seq == NULL || PyObject_SetAttr(peer, s_seq, now_seq) < 0) {
        Py_XDECREF(now_seq);
        goto done;
    }
    Py_DECREF(now_seq);
    result = Py_NewRef(Py_True);
done:
    Py_XDECREF(name);
    PyBuffer_Release(&data);
    return result;
}

static PyObject *Signals_next_event(SignalsObject *self, PyObject *unused)
{
    if (self->n) return PyLong_FromLongLong(self->due[0].at);
    Py_RETURN_NONE;
}

/* a record for a participant outside frame delivery, as the kernel's notify queues it */
static int notify(SignalsObject *self, PyObject *peer, PyObject *record)
{
    PyObject *pending = PyObject_GetAttr(peer, s_pending);
    if (pending == NULL) return -1;
    int rc = PyList_Append(pending, record);
    Py_DECREF(pending);
    if (rc < 0) return -1;
    PyObject *timed = PyObject_GetAttr(peer, s_timed);
    if (timed == NULL) return -1;
    int is_timed = PyObject_IsTrue(timed);
    Py_DECREF(timed);
    if (is_timed < 0) return -1;
    return is_timed ? 0 : PySet_Add(self->undelivered, peer);
}

static PyObject *Signals_deliver_due(SignalsObject *self, PyObject *arg)
{
    long long now;
    if (bench_ll_arg(arg, &now) < 0) return NULL;
    while (self->n && self->due[0].at <= now) {
        SignalDue item = pop_due(self);
        Py_DECREF(item.name);
        self->published++;
        PyObject *record = PyBytes_FromStringAndSize(NULL, RECORD_SIZE);
        if (record == NULL) return NULL;
        unsigned char *b = (unsigned char *)PyBytes_AS_STRING(record);
        memset(b, 0, RECORD_SIZE);
        b[0] = self->signal_line & 0xFF;
        b[1] = (self->signal_line >> 8) & 0xFF;
        for (int k = 0; k < 8; k++) b[2 + k] = ((uint64_t)item.at >> (8 * k)) & 0xFF;
        for (int k = 0; k < 4; k++) b[10 + k] = ((uint64_t)item.index >> (8 * k)) & 0xFF;
        b[15] = 8;
        memcpy(b + 16, item.value, 8);
        PyObject *subscribers = PyList_GET_ITEM(self->subscribers, item.index);
        for (Py_ssize_t i = 0; i < PyList_GET_SIZE(subscribers); i++) {
            PyObject *peer = PyList_GET_ITEM(subscribers, i);
            PyObject *gone = PyObject_GetAttr(peer, s_gone);
            int is_gone = gone ? PyObject_IsTrue(gone) : -1;
            Py_XDECREF(gone);
            if (is_gone < 0 || (!is_gone && notify(self, peer, record) < 0)) {
                Py_DECREF(record);
                return NULL;
            }
        }
        Py_DECREF(record);
    }
    Py_RETURN_NONE;
}

static PyObject *Signals_new(PyTypeObject *type, PyObject *args, PyObject *kwds)
{
    PyObject *undelivered;
    int signal_line;
    if (!PyArg_ParseTuple(args, "O!i:Signals", &PySet_Type, &undelivered, &signal_line))
        return NULL;
    SignalsObject *self = (SignalsObject *)type->tp_alloc(type, 0);
    if (self == NULL) return NULL;
    self->undelivered = Py_NewRef(undelivered);
    self->signal_line = signal_line;
    self->names = PyList_New(0);
    self->subscribers = PyList_New(0);
    self->publishers = PyList_New(0);
    if (!self->names || !self->subscribers || !self->publishers) {
        Py_DECREF(self);
        return NULL;
    }
    return (PyObject *)self;
}

static int Signals_traverse(SignalsObject *self, visitproc visit, void *arg)
{
    Py_VISIT(Py_TYPE(self));
    Py_VISIT(self->undelivered);
    Py_VISIT(self->names);
    Py_VISIT(self->subscribers);
    Py_VISIT(self->publishers);
    return 0;
}

static int Signals_clear(SignalsObject *self)
{
    Py_CLEAR(self->undelivered);
    Py_CLEAR(self->names);
    Py_CLEAR(self->subscribers);
    Py_CLEAR(self->publishers);
    return 0;
}

static void Signals_dealloc(SignalsObject *self)
{
    PyTypeObject *type = Py_TYPE(self);
    PyObject_GC_UnTrack(self);
    Signals_clear(self);
    for (Py_ssize_t i = 0; i < self->n; i++) Py_DECREF(self->due[i].name);
    PyMem_Free(self->due);
    type->tp_free((PyObject *)self);
    Py_DECREF(type);
}

static PyMethodDef Signals_methods[] = {
    {"publish", (PyCFunction)Signals_publish, METH_VARARGS,
     "publish(peer, index, at, value) -> False if the peer has not opened it to publish"},
    {"next_event", (PyCFunction)Signals_next_event, METH_NOARGS,
     "the bus time of the next update due, or None"},
    {"deliver_due", (PyCFunction)Signals_deliver_due, METH_O,
     "deliver_due(now): the updates due by now, to every subscriber still here"},
    {NULL},
};

static PyMemberDef Signals_members[] = {
    {"names", T_OBJECT, offsetof(SignalsObject, names), READONLY, "signal names by index"},
    {"subscribers", T_OBJECT, offsetof(SignalsObject, subscribers), READONLY,
     "per signal: the list of its subscribers"},
    {"publishers", T_OBJECT, offsetof(SignalsObject, publishers), READONLY,
     "per signal: the set of its publishers"},
    {"published", T_LONGLONG, offsetof(SignalsObject, published), READONLY,
     "updates delivered"},
    {NULL},
};

static PyType_Slot signals_slots[] = {
    {Py_tp_doc, "Signals(undelivered, signal_line): I/O signals' updates, published and "
                "delivered (bench/bus/server/_signals.c)"},
    {Py_tp_new, Signals_new},
    {Py_tp_dealloc, Signals_dealloc},
    {Py_tp_traverse, Signals_traverse},
    {Py_tp_clear, Signals_clear},
    {Py_tp_methods, Signals_methods},
    {Py_tp_members, Signals_members},
    {0, NULL},
};

static PyType_Spec signals_spec = {
    "bench.bus.server._core.Signals", sizeof(SignalsObject), 0,
    Py_TPFLAGS_DEFAULT | Py_TPFLAGS_BASETYPE | Py_TPFLAGS_HAVE_GC, signals_slots,
};

PyTypeObject *bench_SignalsType;

int bench_signals_init(PyObject *m)
{
    struct { PyObject **slot; const char *text; } names[] = {
        {&s_pending, "pending"}, {&s_timed, "timed"}, {&s_gone, "gone"}, {&s_seq, "seq"},
        {&s_name, "name"},
    };
    for (size_t i = 0; i < sizeof(names) / sizeof(names[0]); i++) {
        *names[i].slot = PyUnicode_InternFromString(names[i].text);
        if (*names[i].slot == NULL) return -1;
    }
    bench_SignalsType = (PyTypeObject *)PyType_FromSpec(&signals_spec);
    if (bench_SignalsType == NULL) return -1;
    return PyModule_AddObjectRef(m, "Signals", (PyObject *)bench_SignalsType);
}
