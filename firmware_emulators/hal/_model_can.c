/* The board model's CAN modules, bound for the Python HAL's CanController (can.py): module m
 * 0 or 1, message object n 1..32 (the HAL's mailboxes 0..31). */
#include "_model.h"

PyObject *Model_can_attach(ModelObject *self, PyObject *args)
{
    int m, line;
    if (!PyArg_ParseTuple(args, "ii", &m, &line) || model_check_module(m, 0) < 0) return NULL;
    hil_can_attach(&self->board, m, line);
    self->board.can[m].started = 1;
    Py_RETURN_NONE;
}

PyObject *Model_can_setup(ModelObject *self, PyObject *args)
{
    int m, n, tx, ext, opc;
    unsigned long id, mask;
    if (!PyArg_ParseTuple(args, "iipkpkp", &m, &n, &tx, &id, &ext, &mask, &opc) ||
        model_check_module(m, n) < 0)
        return NULL;
    hil_can_setup(&self->board, m, n, tx, (uint32_t)id, ext, (uint32_t)mask, 1, 0, 0, opc, 0);
    hil_can_flush_filters(&self->board);
    return model_done(self, Py_NewRef(Py_None));
}

PyObject *Model_can_request(ModelObject *self, PyObject *args)
{
    int m, n;
    Py_buffer data;
    long long now;
    if (!PyArg_ParseTuple(args, "iiy*L", &m, &n, &data, &now)) return NULL;
    if (model_check_module(m, n) < 0 || data.len > 8) {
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
    return model_done(self, PyLong_FromLong(sent));
}

PyObject *Model_can_abort(ModelObject *self, PyObject *args)
{
    int m, n;
    long long now;
    if (!PyArg_ParseTuple(args, "iiL", &m, &n, &now) || model_check_module(m, n) < 0) return NULL;
    if (!self->board.in_isr) self->board.now = now;
    hil_can_abort(&self->board, m, n);
    return model_done(self, Py_NewRef(Py_None));
}

/* can_take(m, n, take): (id, data, end time, extended) of the unread frame, or None; taken
 * (the object is empty then) unless ``take`` is false */
PyObject *Model_can_take(ModelObject *self, PyObject *args)
{
    int m, n, take = 1;
    if (!PyArg_ParseTuple(args, "ii|p", &m, &n, &take) || model_check_module(m, n) < 0) return NULL;
    MsgObject *o = &self->board.can[m].obj[n];
    if (!(take ? hil_can_take(&self->board, m, n) : o->newdat)) Py_RETURN_NONE;
    return Py_BuildValue("(ky#LO)", (unsigned long)o->rx_id, (const char *)o->data,
                         (Py_ssize_t)o->len, (long long)o->rx_t, o->rx_ext ? Py_True : Py_False);
}

PyObject *Model_can_record(ModelObject *self, PyObject *args)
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
    return model_done(self, PyBool_FromLong(hil_next_event(&self->board) != next));
}

/* can_module(m): its counters and state, as a dict */
PyObject *Model_can_module(ModelObject *self, PyObject *arg)
{
    long m = PyLong_AsLong(arg);
    if (model_check_module((int)m, 0) < 0) return NULL;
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
PyObject *Model_can_object(ModelObject *self, PyObject *args)
{
    int m, n;
    if (!PyArg_ParseTuple(args, "ii", &m, &n) || model_check_module(m, n) < 0) return NULL;
    MsgObject *o = &self->board.can[m].obj[n];
    return Py_BuildValue("(skkOOOKKOK)", !o->used ? "off" : o->tx ? "tx" : "rx",
                         (unsigned long)o->id, (unsigned long)o->mask,
                         o->ext ? Py_True : Py_False,
                         o->overwrite_protect ? Py_True : Py_False,
                         o->newdat ? Py_True : Py_False, (unsigned long long)o->overruns,
                         (unsigned long long)o->received, o->pending ? Py_True : Py_False,
                         (unsigned long long)o->transmitted);
}

PyObject *Model_can_history(ModelObject *self, PyObject *arg)
{
    long m = PyLong_AsLong(arg);
    if (model_check_module((int)m, 0) < 0) return NULL;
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

/* can_set(m, key, value): a counter's value (busy) */
PyObject *Model_can_set(ModelObject *self, PyObject *args)
{
    int m;
    const char *key;
    long long value;
    if (!PyArg_ParseTuple(args, "isL", &m, &key, &value) || model_check_module(m, 0) < 0) return NULL;
    CanModule *mod = &self->board.can[m];
    if (!strcmp(key, "busy")) mod->busy = (uint64_t)value;
    else return PyErr_Format(PyExc_KeyError, "%s", key);
    Py_RETURN_NONE;
}

/* fault_at(t, kind, on, param): a fault of the model's (silent, delay, bad-crc, bad-counter,
 * stale) on or off at bus time t; param: the delay in ns, the counter's step */
PyObject *Model_fault_at(ModelObject *self, PyObject *args)
{
    long long t, param;
    const char *name;
    int on;
    if (!PyArg_ParseTuple(args, "LspL", &t, &name, &on, &param)) return NULL;
    int kind = hil_fault_kind(name);
    if (kind < 0) return PyErr_Format(PyExc_ValueError, "the board model injects no %s faults", name);
    if (self->board.n_planned == MAX_PLANNED)
        return PyErr_Format(PyExc_OverflowError, "more than %d faults on one board", MAX_PLANNED);
    hil_fault_at(&self->board, t, kind, on, param);
    Py_RETURN_NONE;
}

/* protect(m, id, checksum, counter): a protected message; checksum: its byte (-1: none);
 * counter: the payload bits of its AliveCounter, LSB first (empty: none) */
PyObject *Model_protect(ModelObject *self, PyObject *args)
{
    int m, checksum;
    unsigned long id;
    PyObject *bits;
    if (!PyArg_ParseTuple(args, "ikiO", &m, &id, &checksum, &bits) || model_check_module(m, 0) < 0)
        return NULL;
    int8_t counter[4] = {-1, -1, -1, -1};
    Py_ssize_t n = PySequence_Length(bits);
    if (n < 0) return NULL;
    if (n > 4) return PyErr_Format(PyExc_ValueError, "an AliveCounter of %zd bits (4 at most)", n);
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *item = PySequence_GetItem(bits, i);
        long bit = item ? PyLong_AsLong(item) : -1;
        Py_XDECREF(item);
        if (bit < 0 || bit > 63) {
            if (!PyErr_Occurred()) PyErr_Format(PyExc_ValueError, "counter bit %ld: 0..63", bit);
            return NULL;
        }
        counter[i] = (int8_t)bit;
    }
    if (checksum < -1 || checksum > 7) return PyErr_Format(PyExc_ValueError, "checksum byte %d", checksum);
    if (self->board.n_protected == MAX_PROTECTED)
        return PyErr_Format(PyExc_OverflowError, "more than %d protected messages", MAX_PROTECTED);
    hil_protect(&self->board, m, (uint32_t)id, checksum, counter);
    Py_RETURN_NONE;
}
