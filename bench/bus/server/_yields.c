/* The wakes and yields of timed participants in virtual time, in C (the kernel's Python did
 * this per participant and instant: Peer.wake in bench/bus/server/peer.py, Requests.on_yield
 * in bench/bus/server/requests.py).
 *
 * A wake: the participant's pending records and the bus time as its ADVANCE packet, on its
 * socket or corked for its connection's BUNDLE, as Peer.wake and Connection.queue make them;
 * a backlog longer than one packet is Peer.wake's own (it splits it).
 *
 * A YIELD in the plain case: from a greeted, timed participant that was woken, its next wake
 * after the current bus time (or none), its records whole. Such a packet's plain frames are
 * taken by the native accept (_accept.c), any other record by the Python (accept_rest, as
 * Requests.accept_frames takes it), then the Python's finish_yield schedules its next wake and
 * tells the roster. Anything else (another packet, a participant not woken, a wake in the
 * past, a malformed BUNDLE) is left to the Python from that packet on: nothing of it is done
 * here, so every rule and error message keeps its one home there, and packets keep their
 * order. Real time is all Python (its lateness is measured per packet). */

#include "core.h"

static PyObject *s_greeted, *s_timed, *s_awaiting, *s_joined, *s_pending, *s_woken_wall,
    *s_woken_at, *s_channel, *s_conn, *s_corked, *s_corks, *s_send, *s_wake;

typedef struct {
    PyObject *delivery, *accept_rest, *finish;
    long long now, no_wake;
    int yield_kind;
} YieldRules;

/* One packet of ``peer``: 1 taken, 2 taken up to a record the Python refused (it dropped the
 * participant), 0 not the plain case (nothing done), -1 an error. */
static int take_yield(const YieldRules *y, PyObject *peer, const unsigned char *packet,
                      Py_ssize_t len)
{
    if (len < 9 || packet[0] != y->yield_kind || (len - 9) % RECORD_SIZE) return 0;
    PyObject *names[] = {s_greeted, s_timed, s_awaiting};
    for (int k = 0; k < 3; k++) {
        int truth = bench_attr_true(peer, names[k]);
        if (truth <= 0) return truth;
    }
    long long next_wake = (long long)bench_le(packet + 1, 8);
    if (next_wake != y->no_wake && next_wake <= y->now) {
        if (next_wake < y->now) return 0; /* in the past: the Python's protocol error */
        int joined = bench_attr_true(peer, s_joined);
        if (joined != 0) return joined < 0 ? -1 : 0;
    }
    const unsigned char *records = packet + 9;
    Py_ssize_t size = len - 9;
    Py_ssize_t offset = bench_delivery_accept(y->delivery, peer, records, size, y->now);
    if (offset < 0) return -1;
    if (offset < size) {
        PyObject *body = PyBytes_FromStringAndSize((const char *)records, size);
        PyObject *kept = body ? PyObject_CallFunction(y->accept_rest, "OOn", peer, body, offset)
                              : NULL;
        Py_XDECREF(body);
        if (kept == NULL) return -1;
        int truth = PyObject_IsTrue(kept);
        Py_DECREF(kept);
        if (truth <= 0) return truth < 0 ? -1 : 2;
    }
    PyObject *wake = PyLong_FromLongLong(next_wake);
    PyObject *done = wake ? PyObject_CallFunctionObjArgs(y->finish, peer, wake, NULL) : NULL;
    Py_XDECREF(wake);
    if (done == NULL) return -1;
    Py_DECREF(done);
    return 1;
}

/* A BUNDLE whose every entry is whole: 1, else 0 (the Python says what is wrong). */
static int whole(const unsigned char *data, Py_ssize_t size)
{
    Py_ssize_t at = 1;
    while (at < size) {
        if (size - at < 6) return 0;
        Py_ssize_t length = (Py_ssize_t)bench_le(data + at + 2, 4);
        at += 6;
        if (length > size - at) return 0;
        at += length;
    }
    return 1;
}

/* The offset in a BUNDLE from which the Python takes over (size: none left). */
static Py_ssize_t take_bundle(const YieldRules *y, PyObject *channels, PyObject *dropped,
                              const unsigned char *data, Py_ssize_t size, int bundle_kind)
{
    if (size < 1 || data[0] != bundle_kind || !whole(data, size)) return 0;
    Py_ssize_t at = 1;
    while (at < size) {
        Py_ssize_t length = (Py_ssize_t)bench_le(data + at + 2, 4);
        if (length == 0) return at; /* a channel closed */
        PyObject *channel = PyLong_FromUnsignedLong((unsigned long)bench_le(data + at, 2));
        if (channel == NULL) return -1;
        int gone = PySet_Contains(dropped, channel);
        PyObject *peer = gone ? NULL : PyDict_GetItemWithError(channels, channel);
        Py_DECREF(channel);
        if (gone < 0 || (peer == NULL && PyErr_Occurred())) return -1;
        if (peer == NULL) return at; /* dropped, or its first packet */
        Py_INCREF(peer);
        int taken = take_yield(y, peer, data + at + 6, length);
        Py_DECREF(peer);
        if (taken < 0) return -1;
        if (taken == 0) return at;
        at += 6 + length;
        if (taken == 2) return at; /* the Python dropped it: it goes on from the next */
    }
    return size;
}

PyObject *bench_delivery_yields(PyObject *delivery, PyObject *args)
{
    YieldRules y = {delivery, NULL, NULL, 0, 0, 0};
    PyObject *channels, *dropped, *plain;
    Py_buffer data;
    int bundle_kind;
    if (!PyArg_ParseTuple(args, "OOOy*LOOLii:yields", &channels, &dropped, &plain, &data, &y.now,
                          &y.accept_rest, &y.finish, &y.no_wake, &y.yield_kind, &bundle_kind))
        return NULL;
    const unsigned char *bytes = data.buf;
    Py_ssize_t size = data.len, next;
    if (plain != Py_None) {
        int taken = take_yield(&y, plain, bytes, size);
        next = taken < 0 ? -1 : taken ? size : 0;
    } else if (PyDict_Check(channels) && PyAnySet_Check(dropped)) {
        next = take_bundle(&y, channels, dropped, bytes, size, bundle_kind);
    } else {
        next = 0;
    }
    PyBuffer_Release(&data);
    return next < 0 ? NULL : PyLong_FromSsize_t(next);
}

/* One participant woken at ``now``: Peer.wake's plain case (no backlog longer than a packet,
 * which Peer.wake itself splits), its ADVANCE on its socket or, on a shared connection, corked
 * for the BUNDLE (Connection.queue's). 0, or -1 on an error. */
static int wake_one(PyObject *peer, long long now, PyObject *woken_wall, int advance_kind,
                    Py_ssize_t max_records)
{
    PyObject *pending = PyObject_GetAttr(peer, s_pending);
    if (pending == NULL) return -1;
    if (!PyList_CheckExact(pending) || PyList_GET_SIZE(pending) > max_records) {
        Py_DECREF(pending);
        PyObject *when = PyLong_FromLongLong(now);
        PyObject *done = when ? PyObject_CallMethodObjArgs(peer, s_wake, when, NULL) : NULL;
        Py_XDECREF(when);
        Py_XDECREF(done);
        return done == NULL ? -1 : 0;
    }
    PyObject *channel = PyObject_GetAttr(peer, s_channel);
    PyObject *conn = channel ? PyObject_GetAttr(peer, s_conn) : NULL;
    PyObject *fresh = conn ? PyList_New(0) : NULL;
    PyObject *packet = NULL;
    int rc = -1;
    if (fresh == NULL || PyObject_SetAttr(peer, s_pending, fresh) < 0) goto done;
    Py_ssize_t n = PyList_GET_SIZE(pending), size = 9, head = channel == Py_None ? 0 : 6;
    for (Py_ssize_t k = 0; k < n; k++) {
        PyObject *record = PyList_GET_ITEM(pending, k);
        if (!PyBytes_Check(record)) {
            PyErr_SetString(PyExc_TypeError, "a pending record is not bytes");
            goto done;
        }
        size += PyBytes_GET_SIZE(record);
    }
    packet = PyBytes_FromStringAndSize(NULL, head + size);
    if (packet == NULL) goto done;
    unsigned char *out = (unsigned char *)PyBytes_AS_STRING(packet);
    if (head) { /* the BUNDLE entry's header: channel, length */
        unsigned long number = PyLong_AsUnsignedLong(channel);
        if (number == (unsigned long)-1 && PyErr_Occurred()) goto done;
        out[0] = number & 0xFF, out[1] = (number >> 8) & 0xFF;
        for (int k = 0; k < 4; k++) out[2 + k] = ((uint64_t)size >> (8 * k)) & 0xFF;
    }
    out += head;
    out[0] = (unsigned char)advance_kind;
    for (int k = 0; k < 8; k++) out[1 + k] = ((uint64_t)now >> (8 * k)) & 0xFF;
    Py_ssize_t at = 9;
    for (Py_ssize_t k = 0; k < n; k++) {
        PyObject *record = PyList_GET_ITEM(pending, k);
        memcpy(out + at, PyBytes_AS_STRING(record), PyBytes_GET_SIZE(record));
        at += PyBytes_GET_SIZE(record);
    }
    PyObject *when = PyLong_FromLongLong(now);
    if (when == NULL || PyObject_SetAttr(peer, s_awaiting, Py_True) < 0 ||
        PyObject_SetAttr(peer, s_woken_wall, woken_wall) < 0 ||
        PyObject_SetAttr(peer, s_woken_at, when) < 0) {
        Py_XDECREF(when);
        goto done;
    }
    Py_DECREF(when);
    if (head == 0) { /* its own socket: Connection.send */
        PyObject *sent = PyObject_CallMethodObjArgs(conn, s_send, packet, NULL);
        if (sent == NULL) goto done;
        Py_DECREF(sent);
    } else { /* Connection.queue: corked until the multiplexer uncorks */
        PyObject *corked = PyObject_GetAttr(conn, s_corked);
        PyObject *corks = corked ? PyObject_GetAttr(conn, s_corks) : NULL;
        int bad = corks == NULL || PyList_Append(corked, packet) < 0 ||
                  (corks != Py_None && PySet_Add(corks, conn) < 0);
        Py_XDECREF(corked);
        Py_XDECREF(corks);
        if (bad) goto done;
    }
    rc = 0;
done:
    Py_XDECREF(packet);
    Py_XDECREF(fresh);
    Py_XDECREF(conn);
    Py_XDECREF(channel);
    Py_DECREF(pending);
    return rc;
}

PyObject *bench_delivery_wake(PyObject *delivery, PyObject *args)
{
    (void)delivery;
    PyObject *due, *woken_wall;
    long long now;
    int advance_kind;
    Py_ssize_t max_records;
    if (!PyArg_ParseTuple(args, "O!LOin:wake", &PyList_Type, &due, &now, &woken_wall,
                          &advance_kind, &max_records))
        return NULL;
    for (Py_ssize_t k = 0; k < PyList_GET_SIZE(due); k++) {
        PyObject *peer = PyList_GET_ITEM(due, k);
        Py_INCREF(peer);
        int rc = wake_one(peer, now, woken_wall, advance_kind, max_records);
        Py_DECREF(peer);
        if (rc < 0) return NULL;
    }
    Py_RETURN_NONE;
}

int bench_yields_init(void)
{
    struct { PyObject **slot; const char *text; } names[] = {
        {&s_greeted, "greeted"}, {&s_timed, "timed"}, {&s_awaiting, "awaiting"},
        {&s_joined, "joined"}, {&s_pending, "pending"}, {&s_woken_wall, "woken_wall"},
        {&s_woken_at, "woken_at"}, {&s_channel, "channel"}, {&s_conn, "conn"},
        {&s_corked, "corked"}, {&s_corks, "corks"}, {&s_send, "send"}, {&s_wake, "wake"},
    };
    for (size_t i = 0; i < sizeof(names) / sizeof(names[0]); i++) {
        *names[i].slot = PyUnicode_InternFromString(names[i].text);
        if (*names[i].slot == NULL) return -1;
    }
    return 0;
}
