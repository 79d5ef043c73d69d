/* What the kernel's lines carry, delivered: the instants at which only lines take part, in C.
 *
 * Most of a run's instants are a frame's EOF and the next arbitration, with nobody woken: on
 * the PALExo network, 9 of 10. They were the kernel's Python per instant; a Delivery does them
 * in C, with the same steps the kernel takes for every instant (bench/bus/server/kernel.py
 * calls complete_all and arbitrate_all for each instant it opens and closes itself), and
 * run_quiet takes as many of them in a row as come before the next thing that is not a line's
 * (a wake, a signal or serial byte due, the end). What is rare stays Python and is called from
 * here: a destroyed frame (Confinement.on_failure), a bus-off node's counting, an injected
 * error, a participant's overflowing backlog, a wake, and a bus log in another format than
 * BLF (a BLF log's objects are made here: bench/bus/server/_blf.c).
 *
 * Per line it keeps the participants attached (they acknowledge frames, and their error
 * counters count successes) and those that may receive, with their filters compiled to C
 * (bench.bus.server.attachments hands them over whenever a port opens, filters or leaves).
 *
 * When a frame starts (the error rules of the wire): a frame nobody else is attached to hear
 * loses its ACK (the ACK slot, 9 bits before its end, stays recessive); an injected bit error
 * destroys it mid-frame; either way the error flag and its delimiter (6 + 8 bits) follow the
 * bit in error, and the frame ends there. */

#include "core.h"

#include <structmember.h>

#define ACK_SLOT_FROM_END 9
#define ERROR_FLAG_AND_DELIMITER_BITS (6 + 8)
#define FLAG_ABORT_BIT 0x10 /* (bench/bus/protocol.py's FLAG_ABORT) */
#define FILTER_EXT 2   /* bench.bus.protocol.FILTER_EXT */

static PyObject *s_gone, *s_timed, *s_pending, *s_awaiting, *s_rx_wake, *s_ports, *s_in_flight,
    *s_deliver_pending, *s_tec, *s_rec, *s_transmit_ok, *s_receive_ok, *s_count_idle,
    *s_injected, *s_on_failure, *s_count_trailing, *s_filters, *s_wake_filters, *s_wake_on_rx, *s_wake_on_tx,
    *s_errors, *s_bus_off, *s_injections, *s_self_ack, *s_silent, *s_one_shot;

typedef struct {
    uint32_t id, mask;
    uint8_t kind;
} Filter;

typedef struct {
    PyObject *peer, *port;
    int wake_on_rx;
    Py_ssize_t n_filters; /* < 0: accepts every frame */
    Filter *filters;
    Py_ssize_t n_wake; /* < 0: every frame accepted wakes */
    Filter *wake;
} Receiver;

typedef struct {
    PyObject *peer, *errors;
    int self_ack; /* it acknowledges its own frames (external loopback) */
    int silent;   /* it acknowledges none (silent mode, internal loopback) */
} Attached;

typedef struct {
    Attached *attached;
    Py_ssize_t n_attached;
    Receiver *receivers;
    Py_ssize_t n_receivers;
} LinePeers;

typedef struct {
    PyObject_HEAD
    PyObject *lines; /* a tuple of Line */
    Py_ssize_t n_lines;
    LinePeers *peers;
    PyObject *faults, *bus_off, *injections;
    PyObject *wake_earlier, *undelivered, *backlog, *log_write, *delivered;
    PyObject *signals;
    int own_flag, max_records, error_ack, error_bit;
    AcceptRules rules;
} DeliveryObject;

/* -- the participants of a line ------------------------------------------------------------- */

static void clear_peers(LinePeers *lp)
{
    for (Py_ssize_t i = 0; i < lp->n_attached; i++) {
        Py_DECREF(lp->attached[i].peer);
        Py_DECREF(lp->attached[i].errors);
    }
    for (Py_ssize_t i = 0; i < lp->n_receivers; i++) {
        Receiver *r = &lp->receivers[i];
        Py_DECREF(r->peer);
        Py_DECREF(r->port);
        PyMem_Free(r->filters);
        PyMem_Free(r->wake);
    }
    PyMem_Free(lp->attached);
    PyMem_Free(lp->receivers);
    memset(lp, 0, sizeof(*lp));
}

/* a port's filters: None (-1: every frame) or a list of (id, mask, kind) */
static int compile_filters(PyObject *list, Py_ssize_t *n, Filter **out)
{
    *out = NULL;
    if (list == Py_None) {
        *n = -1;
        return 0;
    }
    PyObject *seq = PySequence_Fast(list, "filters: None or a list of (id, mask, kind)");
    if (seq == NULL) return -1;
    *n = PySequence_Fast_GET_SIZE(seq);
    *out = PyMem_Calloc(*n ? *n : 1, sizeof(Filter));
    if (*out == NULL) {
        Py_DECREF(seq);
        PyErr_NoMemory();
        return -1;
    }
    for (Py_ssize_t i = 0; i < *n; i++) {
        unsigned long id, mask;
        int kind;
        if (!PyArg_ParseTuple(PySequence_Fast_GET_ITEM(seq, i), "kki", &id, &mask, &kind)) {
            Py_DECREF(seq);
            return -1;
        }
        (*out)[i] = (Filter){(uint32_t)id, (uint32_t)mask, (uint8_t)kind};
    }
    Py_DECREF(seq);
    return 0;
}

static int matches(Py_ssize_t n, const Filter *filters, uint32_t can_id, int extended)
{
    if (n < 0) return 1;
    for (Py_ssize_t i = 0; i < n; i++) {
        const Filter *f = &filters[i];
        if (f->kind && (f->kind == FILTER_EXT) != extended) continue;
        if (((f->id ^ can_id) & f->mask) == 0) return 1;
    }
    return 0;
}

static PyObject *Delivery_set_peers(DeliveryObject *self, PyObject *args)
{
    Py_ssize_t line;
    PyObject *attached, *receivers;
    if (!PyArg_ParseTuple(args, "nO!O!:set_peers", &line, &PyList_Type, &attached, &PyList_Type,
                          &receivers))
        return NULL;
    if (line < 0 || line >= self->n_lines) {
        PyErr_SetString(PyExc_IndexError, "set_peers: no such line");
        return NULL;
    }
    LinePeers lp = {0};
    int one_shot_any = 0;
    Py_ssize_t na = PyList_GET_SIZE(attached), nr = PyList_GET_SIZE(receivers);
    lp.attached = PyMem_Calloc(na ? na : 1, sizeof(Attached));
    lp.receivers = PyMem_Calloc(nr ? nr : 1, sizeof(Receiver));
    if (lp.attached == NULL || lp.receivers == NULL) {
        PyErr_NoMemory();
        goto fail;
    }
    for (Py_ssize_t i = 0; i < na; i++) {
        PyObject *peer, *port;
        if (!PyArg_ParseTuple(PyList_GET_ITEM(attached, i), "OO", &peer, &port)) goto fail;
        PyObject *errors = PyObject_GetAttr(port, s_errors);
        if (errors == NULL) goto fail;
        int acks = bench_attr_true(port, s_self_ack), silent = bench_attr_true(port, s_silent);
        int once = bench_attr_true(port, s_one_shot);
        if (acks < 0 || silent < 0 || once < 0) {
            Py_DECREF(errors);
            goto fail;
        }
        one_shot_any |= once;
        lp.attached[lp.n_attached++] = (Attached){Py_NewRef(peer), errors, acks, silent};
    }
    for (Py_ssize_t i = 0; i < nr; i++) {
        PyObject *peer, *port;
        if (!PyArg_ParseTuple(PyList_GET_ITEM(receivers, i), "OO", &peer, &port)) goto fail;
        Receiver *r = &lp.receivers[lp.n_receivers];
        PyObject *filters = PyObject_GetAttr(port, s_filters);
        PyObject *wake = filters ? PyObject_GetAttr(port, s_wake_filters) : NULL;
        PyObject *wake_on_rx = wake ? PyObject_GetAttr(port, s_wake_on_rx) : NULL;
        int ok = wake_on_rx != NULL && compile_filters(filters, &r->n_filters, &r->filters) == 0
                 && compile_filters(wake, &r->n_wake, &r->wake) == 0;
        r->wake_on_rx = ok ? PyObject_IsTrue(wake_on_rx) : -1;
        Py_XDECREF(filters);
        Py_XDECREF(wake);
        Py_XDECREF(wake_on_rx);
        r->peer = Py_NewRef(peer);
        r->port = Py_NewRef(port);
        lp.n_receivers++;
        if (!ok || r->wake_on_rx < 0) goto fail;
    }
    clear_peers(&self->peers[line]);
    self->peers[line] = lp;
    ((LineObject *)PyTuple_GET_ITEM(self->lines, line))->one_shot_any = one_shot_any;
    Py_RETURN_NONE;
fail:
    clear_peers(&lp);
    return NULL;
}

/* -- a frame delivered ----------------------------------------------------------------------- */

static PyObject *pack_record(int line, long long t, FrameObject *f, int flags)
{
    PyObject *record = PyBytes_FromStringAndSize(NULL, RECORD_SIZE);
    if (record == NULL) return NULL;
    unsigned char *b = (unsigned char *)PyBytes_AS_STRING(record);
    uint64_t time = (uint64_t)t;
    uint32_t id = (uint32_t)f->can_id;
    b[0] = line & 0xFF;
    b[1] = (line >> 8) & 0xFF;
    for (int k = 0; k < 8; k++) b[2 + k] = (time >> (8 * k)) & 0xFF;
    for (int k = 0; k < 4; k++) b[10 + k] = (id >> (8 * k)) & 0xFF;
    b[14] = (unsigned char)flags;
    b[15] = (unsigned char)f->dlc;
    Py_ssize_t n = PyBytes_GET_SIZE(f->data);
    memset(b + 16, 0, 8);
    memcpy(b + 16, PyBytes_AS_STRING(f->data), n < 8 ? n : 8);
    return record;
}

static int append_pending(PyObject *peer, PyObject *record, Py_ssize_t *length)
{
    PyObject *pending = PyObject_GetAttr(peer, s_pending);
    if (pending == NULL) return -1;
    int rc = PyList_Append(pending, record);
    *length = PyList_GET_SIZE(pending);
    Py_DECREF(pending);
    return rc;
}

/* the error counters of every port attached count a success (they change only when not 0) */
static int count_success(DeliveryObject *self, LineObject *line, FrameObject *f)
{
    LinePeers *lp = &self->peers[line->index];
    for (Py_ssize_t i = 0; i < lp->n_attached; i++) {
        Attached *a = &lp->attached[i];
        PyObject *which = a->peer == f->sender ? s_tec : s_rec;
        int nonzero = bench_attr_true(a->errors, which);
        if (nonzero < 0) return -1;
        if (nonzero) {
            PyObject *r = PyObject_CallMethodNoArgs(a->errors, which == s_tec ? s_transmit_ok
                                                                              : s_receive_ok);
            if (r == NULL) return -1;
            Py_DECREF(r);
        }
    }
    if (PyList_GET_SIZE(self->bus_off)) {
        PyObject *r = PyObject_CallMethodOneArg(self->faults, s_count_trailing, (PyObject *)line);
        if (r == NULL) return -1;
        Py_DECREF(r);
    }
    return 0;
}

static int wake_receiver(DeliveryObject *self, PyObject *peer, long long t);
static int confirm_to_sender(DeliveryObject *self, LineObject *line, FrameObject *f);

/* a one-shot sender's frame that failed or was outbid: not sent again, confirmed to it as
 * aborted at ``t`` (which frees its queue slot); 1 if that woke it */
static int abandon(DeliveryObject *self, LineObject *line, FrameObject *f, long long t)
{
    f->end = t;
    f->flags |= FLAG_ABORT_BIT;
    return confirm_to_sender(self, line, f);
}

/* the transmit confirmation, which also frees a queue slot; 1 if it woke the sender (its
 * port asked for it: a controller's transmit interrupt), 0 if not, -1 on error */
static int confirm_to_sender(DeliveryObject *self, LineObject *line, FrameObject *f)
{
    PyObject *sender = f->sender;
    int gone = bench_attr_true(sender, s_gone);
    if (gone) return gone < 0 ? -1 : 0;
    PyObject *ports = PyObject_GetAttr(sender, s_ports);
    if (ports == NULL) return -1;
    PyObject *index = PyLong_FromLong(line->index);
    PyObject *port = index ? PyObject_GetItem(ports, index) : NULL;
    Py_DECREF(ports);
    Py_XDECREF(index);
    if (port == NULL) return -1;
    PyObject *in_flight = PyObject_GetAttr(port, s_in_flight);
    PyObject *less = in_flight ? PyLong_FromLongLong(PyLong_AsLongLong(in_flight) - 1) : NULL;
    int rc = less ? PyObject_SetAttr(port, s_in_flight, less) : -1;
    int wake = rc < 0 ? -1 : bench_attr_true(port, s_wake_on_tx);
    Py_DECREF(port);
    Py_XDECREF(in_flight);
    Py_XDECREF(less);
    if (rc < 0 || wake < 0) return -1;
    PyObject *own = pack_record(line->index, f->end, f, f->flags | self->own_flag);
    Py_ssize_t length;
    rc = own ? append_pending(sender, own, &length) : -1;
    Py_XDECREF(own);
    if (rc < 0) return -1;
    int timed = bench_attr_true(sender, s_timed);
    if (timed < 0) return -1;
    if (!timed) return PySet_Add(self->undelivered, sender);
    return wake ? wake_receiver(self, sender, f->end) : 0;
}

/* a receiver's port asked to be woken by this frame: woken at its EOF, or (realtime, while
 * it is busy) as soon as it yields; 1 if a wake was scheduled */
static int wake_receiver(DeliveryObject *self, PyObject *peer, long long t)
{
    int awaiting = bench_attr_true(peer, s_awaiting);
    if (awaiting < 0) return -1;
    if (!awaiting) {
        PyObject *r = PyObject_CallFunction(self->wake_earlier, "OL", peer, t);
        if (r == NULL) return -1;
        Py_DECREF(r);
        return 1;
    }
    PyObject *old = PyObject_GetAttr(peer, s_rx_wake);
    if (old == NULL) return -1;
    long long earlier = t;
    if (old != Py_None) {
        long long was = PyLong_AsLongLong(old);
        if (was < earlier) earlier = was;
    }
    Py_DECREF(old);
    PyObject *value = PyLong_FromLongLong(earlier);
    int rc = value ? PyObject_SetAttr(peer, s_rx_wake, value) : -1;
    Py_XDECREF(value);
    return rc;
}

/* the bus log: BLF objects made here, or a Python writer (another format), or none */
static int log_frame(DeliveryObject *self, LineObject *line, long long t, FrameObject *f)
{
    if (self->log_write == Py_None) return 0;
    if (Py_IS_TYPE(self->log_write, bench_BlfObjectsType))
        return bench_blf_append((BlfObjectsObject *)self->log_write, line->index + 1, t, f);
    PyObject *r = PyObject_CallFunction(self->log_write, "OLO", line, t, f ? (PyObject *)f
                                                                         : Py_None);
    if (r == NULL) return -1;
    Py_DECREF(r);
    return 0;
}

/* 1 if a receiver was woken by it, 0 if not, -1 on error */
static int deliver(DeliveryObject *self, LineObject *line, FrameObject *f)
{
    long long t = f->end;
    if (f->error != Py_None) { /* destroyed: logged as an error frame, and retried */
        if (log_frame(self, line, t, NULL) < 0) return -1;
        PyObject *r = PyObject_CallMethodObjArgs(self->faults, s_on_failure, line, f, NULL);
        int abandoned = r ? PyObject_IsTrue(r) : -1;
        Py_XDECREF(r);
        if (abandoned < 0) return -1;
        if (!abandoned) return 0;
        line->accepted--; /* (one-shot: not retried, it leaves the line) */
        return abandon(self, line, f, t);
    }
    if (count_success(self, line, f) < 0) return -1;
    int woke = confirm_to_sender(self, line, f);
    if (woke < 0) return -1;
    PyObject *record = pack_record(line->index, t, f, f->flags);
    if (record == NULL) return -1;
    /* (nothing called from this loop changes a line's participants, so its table stays:
     * set_peers comes from packets and from faults applied before an instant's deliveries) */
    LinePeers *lp = &self->peers[line->index];
    uint32_t id = (uint32_t)f->can_id;
    for (Py_ssize_t i = 0; i < lp->n_receivers; i++) {
        Receiver *r = &lp->receivers[i];
        if (r->peer == f->sender || !matches(r->n_filters, r->filters, id, f->extended)) continue;
        Py_ssize_t length;
        if (append_pending(r->peer, record, &length) < 0) goto fail;
        if (r->wake_on_rx && matches(r->n_wake, r->wake, id, f->extended)) {
            int rc = wake_receiver(self, r->peer, t);
            if (rc < 0) goto fail;
            woke |= rc;
        }
        int timed = bench_attr_true(r->peer, s_timed);
        if (timed < 0) goto fail;
        if (!timed) {
            if (PySet_Add(self->undelivered, r->peer) < 0) goto fail;
        } else if (length >= self->max_records) {
            PyObject *res = PyObject_CallMethodNoArgs(r->peer, s_deliver_pending);
            if (res == NULL) goto fail;
            Py_DECREF(res);
        }
    }
    Py_DECREF(record);
    if (self->delivered != Py_None) { /* realtime: the delivery lag */
        PyObject *res = PyObject_CallFunction(self->delivered, "L", t);
        if (res == NULL) return -1;
        Py_DECREF(res);
    }
    if (log_frame(self, line, t, f) < 0) return -1;
    return woke;
fail:
    Py_DECREF(record);
    return -1;
}

/* 1 if a receiver was woken at t, 0 if not, -1 on error */
static int complete_all(DeliveryObject *self, long long t)
{
    int woke = 0;
    for (Py_ssize_t i = 0; i < self->n_lines; i++) {
        LineObject *line = (LineObject *)PyTuple_GET_ITEM(self->lines, i);
        if (line->current == Py_None || ((FrameObject *)line->current)->end != t) continue;
        PyObject *frame = bench_complete(line, t);
        if (frame == NULL) return -1;
        int rc = deliver(self, line, (FrameObject *)frame);
        Py_DECREF(frame);
        if (rc < 0) return -1;
        woke |= rc;
    }
    return woke;
}

/* -- a frame starts --------------------------------------------------------------------------- */

static int started(DeliveryObject *self, LineObject *line, FrameObject *f)
{
    if (PyList_GET_SIZE(self->bus_off)) { /* bus-off nodes count the idle bits before it */
        PyObject *r = PyObject_CallMethod(self->faults, "count_idle", "OL", line, f->start);
        if (r == NULL) return -1;
        Py_DECREF(r);
    }
    LinePeers *lp = &self->peers[line->index];
    int heard = 0;
    for (Py_ssize_t i = 0; i < lp->n_attached && !heard; i++)
        heard = !lp->attached[i].silent &&
                (lp->attached[i].peer != f->sender || lp->attached[i].self_ack);
    int error_bit = -1, kind = 0;
    if (!heard) {
        error_bit = f->bits - ACK_SLOT_FROM_END, kind = self->error_ack;
    } else {
        PyObject *rules = PyList_GET_ITEM(self->injections, line->index);
        if (PyList_GET_SIZE(rules)) {
            PyObject *r = PyObject_CallMethod(self->faults, "injected", "iO", line->index, f);
            int hit = r ? PyObject_IsTrue(r) : -1;
            Py_XDECREF(r);
            if (hit < 0) return -1;
            if (hit) error_bit = f->bits / 2, kind = self->error_bit;
        }
    }
    if (error_bit >= 0) {
        PyObject *code = PyLong_FromLong(kind);
        if (code == NULL) return -1;
        Py_SETREF(f->error, code);
        f->end = f->start + bench_bits_to_ns(line, error_bit + 1 + ERROR_FLAG_AND_DELIMITER_BITS);
    }
    return 0;
}

static int arbitrate_all(DeliveryObject *self, long long t)
{
    for (Py_ssize_t i = 0; i < self->n_lines; i++) {
        LineObject *line = (LineObject *)PyTuple_GET_ITEM(self->lines, i);
        PyObject *frame = bench_arbitrate(line, t);
        if (frame == NULL) return -1;
        int rc = frame == Py_None ? 0 : started(self, line, (FrameObject *)frame);
        Py_DECREF(frame);
        if (rc < 0) return -1;
        while (PyList_GET_SIZE(line->lost)) { /* one-shot frames outbid at this SOF */
            FrameObject *lost = (FrameObject *)Py_NewRef(PyList_GET_ITEM(line->lost, 0));
            rc = PySequence_DelItem(line->lost, 0) < 0 ? -1 : abandon(self, line, lost, t);
            Py_DECREF(lost);
            if (rc < 0) return -1;
        }
    }
    return 0;
}

/* -- the methods ------------------------------------------------------------------------------ */

static PyObject *Delivery_complete_all(DeliveryObject *self, PyObject *arg)
{
    long long t;
    if (bench_ll_arg(arg, &t) < 0) return NULL;
    int woke = complete_all(self, t);
    return woke < 0 ? NULL : PyBool_FromLong(woke);
}

static PyObject *Delivery_arbitrate_all(DeliveryObject *self, PyObject *arg)
{
    long long t;
    if (bench_ll_arg(arg, &t) < 0) return NULL;
    if (arbitrate_all(self, t) < 0) return NULL;
    Py_RETURN_NONE;
}

static PyObject *Delivery_started(DeliveryObject *self, PyObject *args)
{
    PyObject *line, *frame;
    if (!PyArg_ParseTuple(args, "O!O!:started", bench_LineType, &line, &bench_FrameType, &frame))
        return NULL;
    if (((LineObject *)line)->index >= self->n_lines) {
        PyErr_SetString(PyExc_IndexError, "started: not one of this kernel's lines");
        return NULL;
    }
    if (started(self, (LineObject *)line, (FrameObject *)frame) < 0) return NULL;
    Py_RETURN_NONE;
}

static PyObject *Delivery_run_quiet(DeliveryObject *self, PyObject *args)
{
    /* instants at which only lines take part, from now, before horizon, at most budget of
     * them: (bus time, instants done, open). open: the last one woke somebody, its deliveries
     * are done and the kernel goes on with its wakes. It stops, too, as soon as a receiver's
     * queue backs up or a node is bus-off: the kernel's own loop looks at those. */
    long long now, horizon, budget;
    if (!PyArg_ParseTuple(args, "LLL:run_quiet", &now, &horizon, &budget)) return NULL;
    long long done = 0;
    int open = 0;
    while (done < budget && !PyList_GET_SIZE(self->bus_off) && !PySet_GET_SIZE(self->backlog)) {
        long long t = 0, at;
        int any = 0;
        for (Py_ssize_t i = 0; i < self->n_lines; i++) {
            if (bench_next_event((LineObject *)PyTuple_GET_ITEM(self->lines, i), &at)
                    && (!any || at < t)) {
                t = at;
                any = 1;
            }
        }
        if (!any) break;
        if (t < now) t = now;
        if (t >= horizon) break;
        now = t;
        int woke = complete_all(self, t);
        if (woke < 0) return NULL;
        if (woke) {
            open = 1;
            break;
        }
        if (arbitrate_all(self, t) < 0) return NULL;
        done++;
    }
    return Py_BuildValue("LLO", now, done, open ? Py_True : Py_False);
}

static PyObject *Delivery_accept(DeliveryObject *self, PyObject *args)
{
    PyObject *peer;
    Py_buffer body;
    Py_ssize_t offset;
    long long now, release_now, late_before;
    if (!PyArg_ParseTuple(args, "Oy*nLLL:accept", &peer, &body, &offset, &now, &release_now,
                          &late_before))
        return NULL;
    Py_ssize_t next = offset < 0 ? body.len
                                 : bench_accept(self->lines, (SignalsObject *)self->signals,
                                                &self->rules, peer, body.buf, body.len, offset,
                                                now, release_now, late_before);
    PyBuffer_Release(&body);
    return next < 0 ? NULL : PyLong_FromSsize_t(next);
}

Py_ssize_t bench_delivery_accept(PyObject *delivery, PyObject *peer, const unsigned char *body,
                                 Py_ssize_t size, long long now)
{
    DeliveryObject *self = (DeliveryObject *)delivery;
    return bench_accept(self->lines, (SignalsObject *)self->signals, &self->rules, peer, body,
                        size, 0, now, now, -1);
}

static PyMethodDef Delivery_methods[] = {
    {"wake", (PyCFunction)bench_delivery_wake, METH_VARARGS,
     "wake(due, now, woken_wall, advance_kind, max_records): each participant due, woken as "
     "Peer.wake wakes it (bench/bus/server/_yields.c)"},
    {"yields", (PyCFunction)bench_delivery_yields, METH_VARARGS,
     "yields(channels, dropped, plain, data, now, accept_rest, finish, no_wake, yield_kind, "
     "bundle_kind) -> the offset from which the Python takes the packet over "
     "(bench/bus/server/_yields.c)"},
    {"accept", (PyCFunction)Delivery_accept, METH_VARARGS,
     "accept(peer, body, offset, now, release_now, late_before) -> the offset of the first "
     "record that is not a plain frame (bench/bus/server/_accept.c)"},
    {"set_peers", (PyCFunction)Delivery_set_peers, METH_VARARGS,
     "set_peers(line, attached, receivers): the (peer, port) pairs on a line, and those that "
     "may receive"},
    {"complete_all", (PyCFunction)Delivery_complete_all, METH_O,
     "complete_all(t): each line's frame whose EOF ends at t, delivered; True if it woke one"},
    {"arbitrate_all", (PyCFunction)Delivery_arbitrate_all, METH_O,
     "arbitrate_all(t): each idle line starts its winning frame (with the wire's error rules)"},
    {"started", (PyCFunction)Delivery_started, METH_VARARGS,
     "started(line, frame): the wire's error rules for a frame that has just started"},
    {"run_quiet", (PyCFunction)Delivery_run_quiet, METH_VARARGS,
     "run_quiet(now, horizon, budget) -> (now, done, open): instants of lines only"},
    {NULL},
};

/* -- the object ------------------------------------------------------------------------------- */

static PyObject *Delivery_new(PyTypeObject *type, PyObject *args, PyObject *kwds)
{
    static char *names[] = {"lines", "faults", "wake_earlier", "undelivered", "backlog",
                            "log_write", "delivered", "own_flag", "max_records", "error_ack",
                            "error_bit", "now_marker", "serial_base", "signal_line",
                            "flag_extended", "flag_remote", "signals", NULL};
    PyObject *lines, *faults, *wake_earlier, *undelivered, *backlog, *log_write, *delivered;
    PyObject *signals;
    int own_flag, max_records, error_ack, error_bit;
    AcceptRules rules;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "OOOO!O!OO$iiiiLLLiiO!:Delivery", names,
                                     &lines, &faults, &wake_earlier, &PySet_Type, &undelivered,
                                     &PySet_Type, &backlog, &log_write, &delivered, &own_flag,
                                     &max_records, &error_ack, &error_bit, &rules.now_marker,
                                     &rules.serial_base, &rules.signal_line,
                                     &rules.flag_extended, &rules.flag_remote,
                                     bench_SignalsType, &signals))
        return NULL;
    DeliveryObject *self = (DeliveryObject *)type->tp_alloc(type, 0);
    if (self == NULL) return NULL;
    self->lines = PySequence_Tuple(lines);
    if (self->lines == NULL) goto fail;
    self->n_lines = PyTuple_GET_SIZE(self->lines);
    for (Py_ssize_t i = 0; i < self->n_lines; i++) {
        PyObject *line = PyTuple_GET_ITEM(self->lines, i);
        if (!PyObject_TypeCheck(line, bench_LineType) || ((LineObject *)line)->index != i) {
            PyErr_SetString(PyExc_TypeError, "Delivery: lines are Lines, each at its index");
            goto fail;
        }
    }
    self->peers = PyMem_Calloc(self->n_lines ? self->n_lines : 1, sizeof(LinePeers));
    if (self->peers == NULL) {
        PyErr_NoMemory();
        goto fail;
    }
    self->faults = Py_NewRef(faults);
    self->bus_off = PyObject_GetAttr(faults, s_bus_off);
    self->injections = PyObject_GetAttr(faults, s_injections);
    if (self->bus_off == NULL || self->injections == NULL) goto fail;
    if (!PyList_Check(self->bus_off) || !PyList_Check(self->injections)
            || PyList_GET_SIZE(self->injections) != self->n_lines) {
        PyErr_SetString(PyExc_TypeError, "Delivery: faults.bus_off a list, faults.injections "
                        "a list of one list per line");
        goto fail;
    }
    for (Py_ssize_t i = 0; i < self->n_lines; i++) {
        if (!PyList_Check(PyList_GET_ITEM(self->injections, i))) {
            PyErr_SetString(PyExc_TypeError, "Delivery: faults.injections holds lists");
            goto fail;
        }
    }
    self->wake_earlier = Py_NewRef(wake_earlier);
    self->undelivered = Py_NewRef(undelivered);
    self->backlog = Py_NewRef(backlog);
    self->log_write = Py_NewRef(log_write);
    self->delivered = Py_NewRef(delivered);
    self->own_flag = own_flag;
    self->max_records = max_records;
    self->error_ack = error_ack;
    self->error_bit = error_bit;
    self->rules = rules;
    self->signals = Py_NewRef(signals);
    return (PyObject *)self;
fail:
    Py_DECREF(self);
    return NULL;
}

static int Delivery_traverse(DeliveryObject *self, visitproc visit, void *arg)
{
    Py_VISIT(Py_TYPE(self));
    Py_VISIT(self->lines);
    Py_VISIT(self->faults);
    Py_VISIT(self->bus_off);
    Py_VISIT(self->injections);
    Py_VISIT(self->wake_earlier);
    Py_VISIT(self->undelivered);
    Py_VISIT(self->backlog);
    Py_VISIT(self->log_write);
    Py_VISIT(self->delivered);
    Py_VISIT(self->signals);
    for (Py_ssize_t l = 0; self->peers && l < self->n_lines; l++) {
        LinePeers *lp = &self->peers[l];
        for (Py_ssize_t i = 0; i < lp->n_attached; i++) {
            Py_VISIT(lp->attached[i].peer);
            Py_VISIT(lp->attached[i].errors);
        }
        for (Py_ssize_t i = 0; i < lp->n_receivers; i++) {
            Py_VISIT(lp->receivers[i].peer);
            Py_VISIT(lp->receivers[i].port);
        }
    }
    return 0;
}

static int Delivery_clear(DeliveryObject *self)
{
    for (Py_ssize_t l = 0; self->peers && l < self->n_lines; l++) clear_peers(&self->peers[l]);
    Py_CLEAR(self->lines);
    Py_CLEAR(self->faults);
    Py_CLEAR(self->bus_off);
    Py_CLEAR(self->injections);
    Py_CLEAR(self->wake_earlier);
    Py_CLEAR(self->undelivered);
    Py_CLEAR(self->backlog);
    Py_CLEAR(self->log_write);
    Py_CLEAR(self->delivered);
    Py_CLEAR(self->signals);
    return 0;
}

static void Delivery_dealloc(DeliveryObject *self)
{
    PyTypeObject *type = Py_TYPE(self);
    PyObject_GC_UnTrack(self);
    Delivery_clear(self);
    PyMem_Free(self->peers);
    type->tp_free((PyObject *)self);
    Py_DECREF(type);
}

static PyType_Slot delivery_slots[] = {
    {Py_tp_doc, "Delivery(lines, faults, wake_earlier, undelivered, backlog, log_write, "
                "delivered, *, own_flag, max_records, error_ack, error_bit): the kernel's "
                "instants of lines only (bench/bus/server/_delivery.c)"},
    {Py_tp_new, Delivery_new},
    {Py_tp_dealloc, Delivery_dealloc},
    {Py_tp_traverse, Delivery_traverse},
    {Py_tp_clear, Delivery_clear},
    {Py_tp_methods, Delivery_methods},
    {0, NULL},
};

static PyType_Spec delivery_spec = {
    "bench.bus.server._core.Delivery", sizeof(DeliveryObject), 0,
    Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_GC, delivery_slots,
};

int bench_delivery_init(PyObject *m)
{
    struct { PyObject **slot; const char *text; } names[] = {
        {&s_gone, "gone"}, {&s_timed, "timed"}, {&s_pending, "pending"},
        {&s_awaiting, "awaiting"}, {&s_rx_wake, "rx_wake"}, {&s_ports, "ports"},
        {&s_in_flight, "in_flight"}, {&s_deliver_pending, "deliver_pending"}, {&s_tec, "tec"},
        {&s_rec, "rec"}, {&s_transmit_ok, "transmit_ok"}, {&s_receive_ok, "receive_ok"},
        {&s_count_idle, "count_idle"}, {&s_injected, "injected"},
        {&s_on_failure, "on_failure"}, {&s_count_trailing, "count_trailing"},
        {&s_filters, "filters"}, {&s_wake_filters, "wake_filters"},
        {&s_wake_on_rx, "wake_on_rx"}, {&s_wake_on_tx, "wake_on_tx"}, {&s_errors, "errors"}, {&s_self_ack, "self_ack"}, {&s_silent, "silent"}, {&s_one_shot, "one_shot"}, {&s_bus_off, "bus_off"},
        {&s_injections, "injections"},
    };
    for (size_t i = 0; i < sizeof(names) / sizeof(names[0]); i++) {
        *names[i].slot = PyUnicode_InternFromString(names[i].text);
        if (*names[i].slot == NULL) return -1;
    }
    if (bench_accept_init() < 0 || bench_yields_init() < 0) return -1;
    PyObject *type = PyType_FromSpec(&delivery_spec);
    if (type == NULL) return -1;
    int rc = PyModule_AddObjectRef(m, "Delivery", type);
    Py_DECREF(type);
    return rc;
}
