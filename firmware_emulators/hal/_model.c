/* The Python HAL's binding of the board model (firmware_emulators/c_board/src/model.h): the
 * one model of a part's CPU, timers and CAN modules, which C boards run natively. A Python
 * board's Cpu and CanController (cpu.py, can.py) hold a Model; the model reaches the Python
 * side through a host object: ``send(line, t, id, flags, dlc, data)``, ``filters(line,
 * entries)``, ``run_isr(index) -> cycles`` (the ISR's body and its declared cost),
 * ``isr_ended(index, end)`` and ``triggered(index)``. */
#include "_model.h"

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

static void host_filters(Board *b, int line, const uint32_t (*entries)[3], int n,
                         int wake_on_tx, int port_flags)
{
    (void)wake_on_tx; /* (a Python board opens its ports as it needs them) */
    (void)port_flags; /* (and has no test modes or one-shot) */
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
PyObject *model_done(ModelObject *self, PyObject *value)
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

int model_check_module(int m, int n)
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
    return model_done(self, PyLong_FromLong(source_index(b, s)));
}

static PyObject *Model_run(ModelObject *self, PyObject *arg)
{
    long long now = PyLong_AsLongLong(arg);
    if (now == -1 && PyErr_Occurred()) return NULL;
    hil_run_events(&self->board, now);
    return model_done(self, Py_NewRef(Py_None));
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
    MODEL_CAN_METHODS,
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

static PyMethodDef module_functions[] = {
    {"encoder_next", model_encoder_next, METH_VARARGS,
     "encoder_next(angle_deg, zero_counts, fault, last) -> its next frame"},
    {"encode_frame", model_encode_frame, METH_VARARGS, "encode_frame(counts, status)"},
    {"adc_code", model_adc_code, METH_O, "adc_code(volts) -> the 12-bit code"},
    {"adc_fault_volts", model_adc_fault_volts, METH_VARARGS,
     "adc_fault_volts(mode, rate, since, now, volts) -> volts (NaN: stuck)"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, .m_name = "_model", .m_size = -1,
                                    .m_methods = module_functions};

PyMODINIT_FUNC PyInit__model(void)
{
    if (PyType_Ready(&ModelType) < 0 || PyType_Ready(&RandomType) < 0) return NULL;
    PyObject *m = PyModule_Create(&module);
    if (m == NULL) return NULL;
    if (PyModule_AddObjectRef(m, "Model", (PyObject *)&ModelType) < 0 ||
        PyModule_AddObjectRef(m, "Random", (PyObject *)&RandomType) < 0 ||
        PyModule_AddIntConstant(m, "ADC_FULL_SCALE", ADC_FULL_SCALE) < 0 ||
        PyModule_AddIntConstant(m, "ADC_CONVERSION_CYCLES", ADC_CONVERSION_CYCLES) < 0 ||
        PyModule_AddObject(m, "ADC_VREF", PyFloat_FromDouble(ADC_VREF)) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
