/* A participant's frames taken in, in C: the records of a YIELD or SEND that are plain CAN
 * frames for a line it has opened, released now or later, each made a Frame and queued on its
 * line (bench/bus/server/requests.py, Requests.accept_frames, says what a record may be).
 *
 * It takes records from an offset for as long as they are such frames, and stops at the first
 * one that is anything else: a serial record, an abort, a record late in real time, a line or
 * signal not opened, a full transmit queue or a malformed record. The kernel's Python takes that
 * one (or raises the protocol error it is) and hands the rest back here, so records are taken
 * in their order, and every rule has one implementation: the ones here are the plain case's. */

#include "core.h"

static PyObject *s_ports, *s_timed, *s_seq, *s_name, *s_in_flight, *s_tx_queue, *s_lead;

static int get_long(PyObject *obj, PyObject *name, long long *out)
{
    PyObject *value = PyObject_GetAttr(obj, name);
    if (value == NULL) return -1;
    *out = PyLong_AsLongLong(value);
    Py_DECREF(value);
    return *out == -1 && PyErr_Occurred() ? -1 : 0;
}

static int set_long(PyObject *obj, PyObject *name, long long v)
{
    PyObject *value = PyLong_FromLongLong(v);
    if (value == NULL) return -1;
    int rc = PyObject_SetAttr(obj, name, value);
    Py_DECREF(value);
    return rc;
}

Py_ssize_t bench_accept(PyObject *lines, SignalsObject *signals, const AcceptRules *rules,
                        PyObject *peer, const unsigned char *body, Py_ssize_t size,
                        Py_ssize_t offset, long long now, long long release_now,
                        long long late_before)
{
    PyObject *ports = PyObject_GetAttr(peer, s_ports);
    if (ports == NULL) return -1;
    PyObject *name = PyObject_GetAttr(peer, s_name);
    long long timed = 0, seq = 0, lead = 0;
    if (name == NULL || get_long(peer, s_timed, &timed) < 0 || get_long(peer, s_seq, &seq) < 0
            || get_long(peer, s_lead, &lead) < 0)
        goto fail;
    Py_ssize_t n_lines = PyTuple_GET_SIZE(lines);
    for (; offset + RECORD_SIZE <= size; offset += RECORD_SIZE) {
        const unsigned char *r = body + offset;
        long long line = (long long)bench_le(r, 2), asked = (long long)bench_le(r + 2, 8);
        uint32_t can_id = (uint32_t)bench_le(r + 10, 4);
        int flags = r[14], dlc = r[15];
        if (asked != rules->now_marker && asked <= late_before) break; /* late: Python's */
        if (line == rules->signal_line) { /* a value published, for now or later */
            long long at = asked == rules->now_marker ? release_now : asked;
            if (at < now + lead) break; /* before bus time, or its AHEAD: Python says so */
            int rc = bench_signal_publish(signals, peer, name, &seq, can_id, at, r + 16);
            if (rc < 0) goto fail;
            if (rc > 0) break; /* not one it opened: Python says so */
            if (set_long(peer, s_seq, seq) < 0) goto fail;
            continue;
        }
        if (line >= rules->serial_base || line >= n_lines) break; /* serial, or unknown */
        int extended = (flags & rules->flag_extended) != 0;
        if ((flags & ~(rules->flag_extended | rules->flag_remote)) || dlc > 8
                || (can_id >> (extended ? 29 : 11)))
            break; /* an abort, or malformed */
        long long release;
        if (asked == rules->now_marker || (asked < release_now && !timed))
            release = release_now;
        else if (asked < now)
            break; /* before bus time: Python says so */
        else
            release = asked;
        PyObject *key = PyLong_FromLongLong(line);
        if (key == NULL) goto fail;
        PyObject *port = PyDict_GetItemWithError(ports, key); /* borrowed */
        Py_DECREF(key);
        if (port == NULL) {
            if (PyErr_Occurred()) goto fail;
            break; /* not opened */
        }
        long long in_flight, tx_queue;
        if (get_long(port, s_in_flight, &in_flight) < 0
                || get_long(port, s_tx_queue, &tx_queue) < 0)
            goto fail;
        if (in_flight + 1 > tx_queue) break; /* its queue is full: Python says so */
        if (set_long(port, s_in_flight, in_flight + 1) < 0) goto fail;
        PyObject *data = PyBytes_FromStringAndSize((const char *)r + 16, 8);
        if (data == NULL) goto fail;
        seq++;
        FrameObject *frame = bench_frame_new(can_id, flags, dlc, data, extended,
                                             (flags & rules->flag_remote) != 0, release, peer,
                                             name, seq);
        Py_DECREF(data);
        if (frame == NULL) goto fail;
        Py_SETREF(frame->port, Py_NewRef(port));
        int rc = bench_submit((LineObject *)PyTuple_GET_ITEM(lines, line), frame);
        Py_DECREF(frame);
        if (rc < 0 || set_long(peer, s_seq, seq) < 0) goto fail;
    }
    Py_DECREF(ports);
    Py_DECREF(name);
    return offset;
fail:
    Py_DECREF(ports);
    Py_XDECREF(name);
    return -1;
}

int bench_accept_init(void)
{
    struct { PyObject **slot; const char *text; } names[] = {
        {&s_ports, "ports"}, {&s_timed, "timed"}, {&s_seq, "seq"}, {&s_name, "name"},
        {&s_in_flight, "in_flight"}, {&s_tx_queue, "tx_queue"}, {&s_lead, "lead_enforced"},
    };
    for (size_t i = 0; i < sizeof(names) / sizeof(names[0]); i++) {
        *names[i].slot = PyUnicode_InternFromString(names[i].text);
        if (*names[i].slot == NULL) return -1;
    }
    return 0;
}
