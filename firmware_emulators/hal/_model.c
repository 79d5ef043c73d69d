/* The Python HAL's binding of the board model (firmware_emulators/c_board/src/model.h): the
 * one model of a part's CPU, timers and CAN modules, which C boards run natively. A Python
 * board's Cpu and CanController (cpu.py, can.py) hold a Model; the model reaches the Python
 * side through a host object: ``send(line, t, id, flags, dlc, data)``, ``filters(line,
 * entries)``, ``run_isr(index) -> cycles`` (the ISR's body and its declared cost),
 * ``isr_ended(index, end)`` and ``triggered(index)``. */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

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

#define SELF(b) ((ModelObject *)(b)->ctx)

static PyObject *call(PyObject *callable, PyObject *const *args, size_t n)
{
    PyObject *r = PyObject_Vectorcall(callable, args, n, NULL);
    for (size_t i = 0; i < n; i++) Py_XDECREF(args[i]);
    return r;
}

static void host_send(Board *b, int line, int64_t t, uint32_t id, uint8_t flags, uint8_t dlc,
                      const uint8_t *data)
{
    if (PyErr_Occurred()) return;
    PyObject *args[6] = {PyLong_FromLong(line), PyLong_FromLongLong(t),
                         PyLong_FromUnsignedLong(id), PyLong_FromLong(flags),
                         PyLong_FromLong(dlc),
                         PyBytes_FromStringAndSize((const char *)data, dlc > 8 ? 8 : dlc)};
    PyObject *r = call(SELF(b)->send, args, 6);
    if (r == NULL) b->failed = 1;
    Py_XDECREF(r);
}

static void host_filters(Board *b, int line, const uint32_t (*entries)[3], int n)
{
    if (PyErr_Occurred()) return;
    PyObject *list = PyList_New(n);
    if (list == NULL) {
        b->failed = 1;
        return;
    }
    for (int i = 0; i < n; i++)
        PyList_SET_ITEM(list, i, Py_BuildValue("(kki)", (unsigned long)entries[i][0],
                                               (unsigned long)entries[i][1], (int)entries[i][2]));
    PyObject *r = PyErr_Occurred() ? NULL
                                   : PyObject_CallFunction(SELF(b)->filters, "iO", line, list);
    if (r == NULL) b->failed = 1;
    Py_XDECREF(r);
    Py_DECREF(list);
}

static int source_index(Board *b, Source *s) { return (int)(s - b->sources); }

static int host_run_isr(Board *b, Source *s, uint64_t *cycles)
{
    PyObject *args[1] = {PyLong_FromLong(source_index(b, s))};
    PyObject *r = call(SELF(b)->run_isr, args, 1);
    if (r == NULL) return -1;
    unsigned long long declared = PyLong_AsUnsignedLongLong(r);
    Py_DECREF(r);
    if (declared == (unsigned long long)-1 && PyErr_Occurred()) return -1;
    *cycles = declared + b->charged;
    return 0;
}

static void host_isr_ended(Board *b, Source *s, int64_t end)
{
    if (PyErr_Occurred() || !SELF(b)->outputs) return; /* (no output of the host's waits) */
    SELF(b)->outputs = 0;
    PyObject *args[2] = {PyLong_FromLong(source_index(b, s)), PyLong_FromLongLong(end)};
    PyObject *r = call(SELF(b)->isr_ended, args, 2);
    if (r == NULL) b->failed = 1;
    Py_XDECREF(r);
}

static void host_triggered(Board *b, Source *s)
{
    if (PyErr_Occurred() || !SELF(b)->notify[source_index(b, s)]) return;
    PyObject *args[1] = {PyLong_FromLong(source_index(b, s))};
    PyObject *r = call(SELF(b)->triggered, args, 1);
    if (r == NULL) b->failed = 1;
    Py_XDECREF(r);
}

static const NodeOps HOST_OPS = {
    .send = host_send, .filters = host_filters, .run_isr = host_run_isr,
    .isr_ended = host_isr_ended, .triggered = host_triggered,
};

/* the result of a model call: an error the host raised, or the model's own failure */
static PyObject *done(ModelObject *self, PyObject *value)
{
    if (PyErr_Occurred() || self->board.failed) {
        Py_XDECREF(value);
        if (!PyErr_Occurred())
            PyErr_SetString(PyExc_RuntimeError, "the board model failed (too many events or "
                            "outputs at one instant)");
        return NULL;
    }
    return value;
}

static int Model_init(ModelObject *self, PyObject *args, PyObject *kwargs)
{
    static char *names[] = {"part", "clock_hz", "search_high_first", "host", NULL};
    PyObject *part, *host;
    long long clock_hz;
    int high_first;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "ULpO", names, &part, &clock_hz, &high_first,
                                     &host))
        return -1;
    if (clock_hz <= 0) {
        PyErr_SetString(PyExc_ValueError, "clock_hz must be positive");
        return -1;
    }
    Py_INCREF(part);
    Py_INCREF(host);
    Py_XSETREF(self->part, part);
    Py_XSETREF(self->host, host);
    static const char *METHODS[] = {"send", "filters", "run_isr", "isr_ended", "triggered"};
    PyObject **slots[] = {&self->send, &self->filters, &self->run_isr, &self->isr_ended,
                          &self->triggered};
    for (int i = 0; i < 5; i++) {
        PyObject *method = PyObject_GetAttrString(host, METHODS[i]);
        if (method == NULL) return -1;
        Py_XSETREF(*slots[i], method);
    }
    hil_board_init(&self->board, &HOST_OPS, self, PyUnicode_AsUTF8(part), clock_hz, high_first);
    self->board.intm_enabled = 1; /* the Python HAL's interrupts are always enabled */
    return 0;
}

/* (a Model and its host, the Cpu, hold each other: the cycle collector frees both) */
static int Model_traverse(ModelObject *self, visitproc visit, void *arg)
{
    Py_VISIT(self->host);
    Py_VISIT(self->part);
    Py_VISIT(self->send);
    Py_VISIT(self->filters);
    Py_VISIT(self->run_isr);
    Py_VISIT(self->isr_ended);
    Py_VISIT(self->triggered);
    return 0;
}

static int Model_clear(ModelObject *self)
{
    Py_CLEAR(self->host);
    Py_CLEAR(self->part);
    Py_CLEAR(self->send);
    Py_CLEAR(self->filters);
    Py_CLEAR(self->run_isr);
    Py_CLEAR(self->isr_ended);
    Py_CLEAR(self->triggered);
    return 0;
}

static void Model_dealloc(ModelObject *self)
{
    PyObject_GC_UnTrack(self);
    for (int m = 0; m < N_MODULES; m++) free(self->board.can[m].history);
    Model_clear(self);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static int check_module(int m, int n)
{
    if (m < 0 || m >= N_MODULES || n < 0 || n > N_OBJECTS) {
        PyErr_Format(PyExc_IndexError, "CAN module %d, object %d", m, n);
        return -1;
    }
    return 0;
}

/* timer(index, period_ns, first_ns, number): a periodic interrupt of CPU timer ``index``,
 * the source's index back */
static PyObject *Model_timer(ModelObject *self, PyObject *args)
{
    int index;
    long long period, first;
    unsigned long number;
    if (!PyArg_ParseTuple(args, "iLLk", &index, &period, &first, &number)) return NULL;
    if (index < 0 || index >= N_TIMERS || period <= 0) {
        PyErr_SetString(PyExc_ValueError, "timer 0..2 with a positive period");
        return NULL;
    }
    Board *b = &self->board;
    Source *s = hil_source(b, (uint32_t)number);
    if (s == NULL) {
        PyErr_Format(PyExc_ValueError, "no interrupt 0x%04lX", number);
        return NULL;
    }
    s->enabled = s->auto_ack = 1;
    s->body = self; /* (the host runs it: run_isr) */
    CpuTimer *t = &b->timer[index];
    t->tie = 1;
    t->source = s;
    t->period_ns = period;
    hil_timer_start(b, index, first);
    return done(self, PyLong_FromLong(source_index(b, s)));
}

static PyObject *Model_run(ModelObject *self, PyObject *arg)
{
    long long now = PyLong_AsLongLong(arg);
    if (now == -1 && PyErr_Occurred()) return NULL;
    hil_run_events(&self->board, now);
    return done(self, Py_NewRef(Py_None));
}

static PyObject *Model_next_event(ModelObject *self, PyObject *unused)
{
    (void)unused;
    return PyLong_FromLongLong(hil_next_event(&self->board));
}

static PyObject *Model_charge(ModelObject *self, PyObject *arg)
{
    long long cycles = PyLong_AsLongLong(arg);
    if (cycles == -1 && PyErr_Occurred()) return NULL;
    self->board.charged += (uint64_t)cycles;
    Py_RETURN_NONE;
}

static PyObject *Model_load(ModelObject *self, PyObject *arg)
{
    long long now = PyLong_AsLongLong(arg);
    if (now == -1 && PyErr_Occurred()) return NULL;
    long long was = self->board.now;
    self->board.now = now;
    double load = hil_cpu_load(&self->board);
    self->board.now = was;
    return PyFloat_FromDouble(load);
}

static PyObject *Model_isr(ModelObject *self, PyObject *arg)
{
    long index = PyLong_AsLong(arg);
    if (index < 0 || index >= self->board.n_sources) {
        if (!PyErr_Occurred()) PyErr_SetString(PyExc_IndexError, "no such interrupt source");
        return NULL;
    }
    Source *s = &self->board.sources[index];
    return Py_BuildValue("(KKKL)", (unsigned long long)s->runs, (unsigned long long)s->overruns,
                         (unsigned long long)s->lost, (long long)s->worst_ns);
}

static PyObject *Model_can_attach(ModelObject *self, PyObject *args)
{
    int m, line;
    if (!PyArg_ParseTuple(args, "ii", &m, &line) || check_module(m, 0) < 0) return NULL;
    hil_can_attach(&self->board, m, line);
    self->board.can[m].started = 1;
    Py_RETURN_NONE;
}

static PyObject *Model_can_setup(ModelObject *self, PyObject *args)
{
    int m, n, tx, ext, opc;
    unsigned long id, mask;
    if (!PyArg_ParseTuple(args, "iipkpkp", &m, &n, &tx, &id, &ext, &mask, &opc) ||
        check_module(m, n) < 0)
        return NULL;
    hil_can_setup(&self->board, m, n, tx, (uint32_t)id, ext, (uint32_t)mask, 1, 0, 0, opc, 0);
    hil_can_flush_filters(&self->board);
    return done(self, Py_NewRef(Py_None));
}

static PyObject *Model_can_request(ModelObject *self, PyObject *args)
{
    int m, n;
    Py_buffer data;
    long long now;
    if (!PyArg_ParseTuple(args, "iiy*L", &m, &n, &data, &now)) return NULL;
    if (check_module(m, n) < 0 || data.len > 8) {
        if (!PyErr_Occurred()) PyErr_SetString(PyExc_ValueError, "at most 8 data bytes");
        PyBuffer_Release(&data);
        return NULL;
    }
    MsgObject *o = &self->board.can[m].obj[n];
    if (!o->used || !o->tx) { /* the caller says which mailbox, in its own terms */
        PyBuffer_Release(&data);
        return PyLong_FromLong(-1);
    }
    if (!self->board.in_isr) self->board.now = now;
    int sent = hil_can_request(&self->board, m, n, data.buf, (int)data.len, 0);
    PyBuffer_Release(&data);
    return done(self, PyLong_FromLong(sent));
}

static PyObject *Model_can_abort(ModelObject *self, PyObject *args)
{
    int m, n;
    long long now;
    if (!PyArg_ParseTuple(args, "iiL", &m, &n, &now) || check_module(m, n) < 0) return NULL;
    if (!self->board.in_isr) self->board.now = now;
    hil_can_abort(&self->board, m, n);
    return done(self, Py_NewRef(Py_None));
}

/* can_take(m, n, take): (id, data, end time, extended) of the unread frame, or None; taken
 * (the object is empty then) unless ``take`` is false */
static PyObject *Model_can_take(ModelObject *self, PyObject *args)
{
    int m, n, take = 1;
    if (!PyArg_ParseTuple(args, "ii|p", &m, &n, &take) || check_module(m, n) < 0) return NULL;
    MsgObject *o = &self->board.can[m].obj[n];
    if (!(take ? hil_can_take(&self->board, m, n) : o->newdat)) Py_RETURN_NONE;
    return Py_BuildValue("(ky#LO)", (unsigned long)o->rx_id, (const char *)o->data,
                         (Py_ssize_t)o->len, (long long)o->rx_t, o->rx_ext ? Py_True : Py_False);
}

static PyObject *Model_can_record(ModelObject *self, PyObject *args)
{
    int line, flags, dlc;
    long long t, now;
    unsigned long id;
    Py_buffer data;
    if (!PyArg_ParseTuple(args, "iLkiiy*L", &line, &t, &id, &flags, &dlc, &data, &now))
        return NULL;
    uint8_t bytes[8] = {0};
    memcpy(bytes, data.buf, data.len < 8 ? (size_t)data.len : 8);
    PyBuffer_Release(&data);
    self->board.now = now;
    int64_t next = hil_next_event(&self->board);
    hil_can_record(&self->board, line, t, (uint32_t)id, (uint8_t)flags, (uint8_t)dlc, bytes);
    return done(self, PyBool_FromLong(hil_next_event(&self->board) != next));
}

/* can_module(m): its counters and state, as a dict */
static PyObject *Model_can_module(ModelObject *self, PyObject *arg)
{
    long m = PyLong_AsLong(arg);
    if (check_module((int)m, 0) < 0) return NULL;
    CanModule *mod = &self->board.can[m];
    uint64_t overruns = 0, tx = 0, rx = 0;
    for (int n = 1; n <= N_OBJECTS; n++) {
        overruns += mod->obj[n].overruns;
        tx += mod->obj[n].transmitted;
        rx += mod->obj[n].received;
    }
    return Py_BuildValue("{s:i,s:i,s:i,s:K,s:K,s:K,s:K,s:K,s:K,s:K}", "tec", mod->tec, "rec",
                         mod->rec, "state", mod->state, "rx_overruns",
                         (unsigned long long)overruns, "rx_dropped",
                         (unsigned long long)mod->dropped, "transmitted",
                         (unsigned long long)tx, "received", (unsigned long long)rx,
                         "suppressed", (unsigned long long)mod->suppressed, "aborted",
                         (unsigned long long)mod->aborted, "busy",
                         (unsigned long long)mod->busy);
}

/* can_object(m, n): (direction, id, mask, extended, overwrite_protect, unread, overruns,
 * received, pending, transmitted) */
static PyObject *Model_can_object(ModelObject *self, PyObject *args)
{
    int m, n;
    if (!PyArg_ParseTuple(args, "ii", &m, &n) || check_module(m, n) < 0) return NULL;
    MsgObject *o = &self->board.can[m].obj[n];
    return Py_BuildValue("(skkOOOKKOK)", !o->used ? "off" : o->tx ? "tx" : "rx",
                         (unsigned long)o->id, (unsigned long)o->mask,
                         o->ext ? Py_True : Py_False,
                         o->overwrite_protect ? Py_True : Py_False,
                         o->newdat ? Py_True : Py_False, (unsigned long long)o->overruns,
                         (unsigned long long)o->received, o->pending ? Py_True : Py_False,
                         (unsigned long long)o->transmitted);
}

static PyObject *Model_can_history(ModelObject *self, PyObject *arg)
{
    long m = PyLong_AsLong(arg);
    if (check_module((int)m, 0) < 0) return NULL;
    CanModule *mod = &self->board.can[m];
    PyObject *list = PyList_New((Py_ssize_t)mod->n_history);
    for (size_t i = 0; list && i < mod->n_history; i++) {
        ErrorEntry *e = &mod->history[i];
        PyObject *item = Py_BuildValue("(Liii)", (long long)e->t, e->state, e->tec, e->rec);
        if (item == NULL) {
            Py_CLEAR(list);
            break;
        }
        PyList_SET_ITEM(list, (Py_ssize_t)i, item);
    }
    return list;
}

/* can_set(m, key, value): a fault's or a counter's value (silenced, delay_ns, busy) */
static PyObject *Model_can_set(ModelObject *self, PyObject *args)
{
    int m;
    const char *key;
    long long value;
    if (!PyArg_ParseTuple(args, "isL", &m, &key, &value) || check_module(m, 0) < 0) return NULL;
    CanModule *mod = &self->board.can[m];
    if (!strcmp(key, "silenced")) mod->silenced = value != 0;
    else if (!strcmp(key, "delay_ns")) mod->delay_ns = value;
    else if (!strcmp(key, "busy")) mod->busy = (uint64_t)value;
    else return PyErr_Format(PyExc_KeyError, "%s", key);
    Py_RETURN_NONE;
}

/* notify(index): call the host's triggered(index) at each trigger of that source */
static PyObject *Model_notify(ModelObject *self, PyObject *arg)
{
    long index = PyLong_AsLong(arg);
    if (index < 0 || index >= MAX_SOURCES) {
        if (!PyErr_Occurred()) PyErr_SetString(PyExc_IndexError, "no such interrupt source");
        return NULL;
    }
    self->notify[index] = 1;
    Py_RETURN_NONE;
}

/* output(): the running ISR has an output of the host's, for isr_ended */
static PyObject *Model_output(ModelObject *self, PyObject *unused)
{
    (void)unused;
    self->outputs = 1;
    Py_RETURN_NONE;
}

static PyObject *Model_get_in_isr(ModelObject *self, void *closure)
{
    (void)closure;
    return PyBool_FromLong(self->board.in_isr);
}

static PyObject *Model_get_busy_until(ModelObject *self, void *closure)
{
    (void)closure;
    return PyLong_FromLongLong(self->board.busy_until);
}

static PyObject *Model_get_busy_ns(ModelObject *self, void *closure)
{
    (void)closure;
    return PyLong_FromLongLong(self->board.busy_ns);
}

static PyObject *Model_get_skipped(ModelObject *self, void *closure)
{
    (void)closure;
    return PyLong_FromUnsignedLongLong(self->board.skipped_periods);
}

static PyMethodDef Model_methods[] = {
    {"timer", (PyCFunction)Model_timer, METH_VARARGS, "timer(index, period_ns, first_ns, vector)"},
    {"run", (PyCFunction)Model_run, METH_O, "run(now): every event due by now"},
    {"next_event", (PyCFunction)Model_next_event, METH_NOARGS, "the next event's time, or -1"},
    {"charge", (PyCFunction)Model_charge, METH_O, "charge(cycles) to the running ISR"},
    {"load", (PyCFunction)Model_load, METH_O, "load(now): busy time over bus time"},
    {"isr", (PyCFunction)Model_isr, METH_O, "isr(index): (runs, overruns, lost, worst_ns)"},
    {"notify", (PyCFunction)Model_notify, METH_O, "notify(index): report its triggers"},
    {"output", (PyCFunction)Model_output, METH_NOARGS, "an output waits for the ISR's end"},
    {"can_attach", (PyCFunction)Model_can_attach, METH_VARARGS, "can_attach(m, line)"},
    {"can_setup", (PyCFunction)Model_can_setup, METH_VARARGS,
     "can_setup(m, n, tx, id, extended, mask, overwrite_protect)"},
    {"can_request", (PyCFunction)Model_can_request, METH_VARARGS,
     "can_request(m, n, data, now) -> bool"},
    {"can_abort", (PyCFunction)Model_can_abort, METH_VARARGS, "can_abort(m, n, now)"},
    {"can_take", (PyCFunction)Model_can_take, METH_VARARGS, "can_take(m, n)"},
    {"can_record", (PyCFunction)Model_can_record, METH_VARARGS,
     "can_record(line, t, id, flags, dlc, data, now)"},
    {"can_module", (PyCFunction)Model_can_module, METH_O, "can_module(m) -> dict"},
    {"can_object", (PyCFunction)Model_can_object, METH_VARARGS, "can_object(m, n) -> tuple"},
    {"can_history", (PyCFunction)Model_can_history, METH_O, "can_history(m) -> list"},
    {"can_set", (PyCFunction)Model_can_set, METH_VARARGS, "can_set(m, key, value)"},
    {NULL, NULL, 0, NULL},
};

static PyGetSetDef Model_getset[] = {
    {"in_isr", (getter)Model_get_in_isr, NULL, "an ISR's body is running", NULL},
    {"busy_until", (getter)Model_get_busy_until, NULL, "when the CPU is free", NULL},
    {"busy_ns", (getter)Model_get_busy_ns, NULL, "the ISRs' time so far, committed", NULL},
    {"skipped_periods", (getter)Model_get_skipped, NULL, "timer periods woken too late for",
     NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyTypeObject ModelType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "firmware_emulators.hal._model.Model",
    .tp_basicsize = sizeof(ModelObject),
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_GC,
    .tp_doc = "One board's model: CPU, interrupts, timers, CAN modules.",
    .tp_traverse = (traverseproc)Model_traverse,
    .tp_clear = (inquiry)Model_clear,
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Model_init,
    .tp_dealloc = (destructor)Model_dealloc,
    .tp_methods = Model_methods,
    .tp_getset = Model_getset,
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_model", NULL, -1, NULL};

PyMODINIT_FUNC PyInit__model(void)
{
    if (PyType_Ready(&ModelType) < 0) return NULL;
    PyObject *m = PyModule_Create(&module);
    if (m == NULL) return NULL;
    if (PyModule_AddObjectRef(m, "Model", (PyObject *)&ModelType) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
